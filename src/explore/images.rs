//! Images as the page receives them: PNG bytes, and per-term images mapped to colours.

use super::ApiError;
use crate::image::{FloatImage, Srgb8Image, srgb_encode};
use crate::render::Aov;

/// The colours of the object-id image, object by object (the page's legend shows them too); the
/// byte stored is 255 × the value, rounded.
pub const OBJECT_PALETTE: [[f64; 3]; 8] = [
    [0.90, 0.35, 0.25],
    [0.30, 0.65, 0.95],
    [0.40, 0.80, 0.35],
    [0.95, 0.80, 0.25],
    [0.70, 0.45, 0.90],
    [0.25, 0.85, 0.80],
    [0.95, 0.55, 0.75],
    [0.65, 0.65, 0.65],
];

/// A per-term image as the page shows it: colour terms sRGB-encoded as the colour image is;
/// position and normal as 0.5 + 0.5·v (position scaled by its largest coordinate); the cosines
/// as grey where positive and blue where negative; object ids in distinct colours. Alpha:
/// coverage.
pub fn aov_for_display(aov: Aov, image: &FloatImage) -> Srgb8Image {
    let byte = |v: f64| (255.0 * v.clamp(0.0, 1.0)).round() as u8;
    let largest = image
        .pixels
        .iter()
        .filter(|p| p[3] > 0.0)
        .flat_map(|p| p[..3].iter().map(|c| c.abs()))
        .fold(0.0f32, f32::max)
        .max(f32::MIN_POSITIVE);
    let pixels = image
        .pixels
        .iter()
        .map(|p| {
            if p[3] == 0.0 {
                return [0, 0, 0, 0];
            }
            let c = p.map(f64::from);
            let rgb = match aov {
                Aov::Emission | Aov::Ambient | Aov::Diffuse | Aov::Specular => [
                    srgb_encode(c[0].clamp(0.0, 1.0)),
                    srgb_encode(c[1].clamp(0.0, 1.0)),
                    srgb_encode(c[2].clamp(0.0, 1.0)),
                ],
                Aov::Normal => [0.5 + 0.5 * c[0], 0.5 + 0.5 * c[1], 0.5 + 0.5 * c[2]],
                Aov::Position => {
                    let s = 0.5 / f64::from(largest);
                    [0.5 + s * c[0], 0.5 + s * c[1], 0.5 + s * c[2]]
                }
                Aov::NDotL | Aov::RDotV if c[0] >= 0.0 => [c[0], c[0], c[0]],
                Aov::NDotL | Aov::RDotV => [0.0, 0.0, -c[0]],
                Aov::ObjectId => OBJECT_PALETTE[(c[0].max(0.0) as usize) % OBJECT_PALETTE.len()],
            };
            [byte(rgb[0]), byte(rgb[1]), byte(rgb[2]), 255]
        })
        .collect();
    Srgb8Image {
        width: image.width,
        height: image.height,
        pixels,
    }
}

/// An 8-bit image as PNG bytes (fast compression: a slider wants the frame now).
pub fn encode_png(image: &Srgb8Image) -> Result<Vec<u8>, ApiError> {
    crate::image::png_bytes(image, crate::image::PngCompression::Fast)
        .map_err(|e| ApiError::internal(format!("PNG encoding: {e}")))
}
