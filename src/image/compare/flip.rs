//! ꟻLIP (Andersson et al., "FLIP: A Difference Evaluator for Alternating Images", HPG 2020), the
//! perceptual difference that wgpu's image tests use: per pixel a number in [0, 1] for how
//! visible the difference is when a viewer flips between the two images, from colour differences
//! (filtered by the eye's contrast sensitivity) and edge and point features. It is computed by
//! NVIDIA's reference implementation through the `nv-flip` crate, for low-dynamic-range
//! sRGB-encoded images, as seen at 67 pixels per degree (a 0.7 m view of a 24-inch 4K monitor,
//! the paper's default).

use super::pixels::{Channel, CompareImage};
use super::{Percentiles, SizeMismatch, percentiles};

/// FLIP's per-pixel values summarized: their mean and percentiles.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct FlipStats {
    pub mean: f64,
    #[serde(flatten)]
    pub percentiles: Percentiles,
}

/// About how many bytes a pixel FLIP allocates, at most (its input copies and the reference
/// implementation's filtered planes: 74 measured at 2048²), for a caller to check before asking
/// for it on a very large image.
pub const FLIP_BYTES_PER_PIXEL: u64 = 96;

/// An encoded image as FLIP's 8-bit RGB input (alpha dropped; float values × 255, clamped to
/// [0, 255] and rounded, NaN as 0).
fn rgb8<I: CompareImage>(image: &I) -> nv_flip::FlipImageRgb8 {
    let bytes: Vec<u8> = image
        .rgba()
        .iter()
        .take(image.width() as usize * image.height() as usize)
        .flat_map(|p| [p[0], p[1], p[2]])
        .map(|c| {
            if <I::Channel as Channel>::EIGHT_BIT {
                c.step() as u8
            } else {
                (255.0 * c.value().clamp(0.0, 1.0) as f32).round() as u8
            }
        })
        .collect();
    nv_flip::FlipImageRgb8::with_data(image.width(), image.height(), &bytes)
}

/// The FLIP values of `expected` against `actual`, both sRGB-encoded (8-bit, or floats in
/// [0, 1]: values outside are clamped, NaN counts as 0), summarized.
pub fn flip<I: CompareImage>(expected: &I, actual: &I) -> Result<FlipStats, SizeMismatch> {
    SizeMismatch::check(expected, actual)?;
    if expected.width() == 0 || expected.height() == 0 {
        return Ok(FlipStats {
            mean: 0.0,
            percentiles: Percentiles::default(),
        });
    }
    let map = nv_flip::flip(
        rgb8(expected),
        rgb8(actual),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    let mut values: Vec<f64> = map.to_vec().into_iter().map(f64::from).collect();
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    Ok(FlipStats {
        mean,
        percentiles: percentiles(&mut values),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::FloatImage;

    fn flat(value: f32, size: u32) -> FloatImage {
        FloatImage {
            width: size,
            height: size,
            pixels: vec![[value, value, value, 1.0]; (size * size) as usize],
        }
    }

    #[test]
    fn equal_images_are_zero_and_white_against_black_is_near_one() {
        let same = flip(&flat(0.5, 32), &flat(0.5, 32)).unwrap();
        assert_eq!((same.mean, same.percentiles.max), (0.0, 0.0));
        // The paper's largest difference: white against black is about as visible as it gets.
        let opposite = flip(&flat(1.0, 32), &flat(0.0, 32)).unwrap();
        assert!(opposite.mean > 0.9 && opposite.mean <= 1.0, "{opposite:?}");
        // One step of an 8-bit file is faint (FLIP rates a uniform step of mid grey 0.03).
        let step = flip(&flat(128.0 / 255.0, 32), &flat(129.0 / 255.0, 32)).unwrap();
        assert!(step.mean > 0.0 && step.mean < 0.05, "{step:?}");
        assert!(flip(&flat(0.0, 2), &flat(0.0, 3)).is_err());
    }
}
