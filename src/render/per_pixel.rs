//! Lighting each covered pixel once: the per-pixel lighting path of fragment-lit (Phong) and toon
//! objects, and the choice between it and the forward path.
//!
//! Forward, a fragment-lit object runs the whole lighting equation in its draw's fragment stage,
//! for every fragment of every triangle; triangles of a few pixels are shaded in whole 2×2 quads
//! (and a CPU rasterizer's wider blocks), so a covered pixel is lit several times
//! (`vkshade bench frames` counts it: 2.6–10 times on the benchmark's meshes). Per pixel, the
//! draws only write down the surface each pixel sees (`shaders/surface.frag`: the view-space
//! position, the normal as lit, and which part it is) into two float images, and one full-screen
//! pass per part lights every pixel of it once (`shaders/per_pixel_lit.frag`,
//! `shaders/per_pixel_toon.frag`), with the same functions on the same values.
//!
//! The schedule of such a frame (render/schedule.rs): the compute passes, the surface draws into
//! the surface images, then into the colours the lighting pass of each part, then every other
//! draw (they depth-test against the surfaces), outlines included.

use std::sync::Arc;

use glam::{DMat4, DVec2, DVec3};

use crate::gpu::{Attachments, DescriptorSet, Draw, Format, Indices, Pipeline};
use crate::mesh::Bounds;
use crate::scene::{Object, Scene};
use crate::shader_constants::SURFACE_IMAGES;
use crate::shading::ShadingMethod;

use super::options::{LightingPass, RenderError, RenderOptions};

/// The surface images' formats and clear values: the view-space position and the part's tag
/// (cleared to 0: no surface), the unit normal (read only where a tag says a surface was
/// drawn, so never cleared) (`shaders/surface.glsl`).
pub(crate) const SURFACES: [(Format, Option<[f32; 4]>); SURFACE_IMAGES as usize] = [
    (Format::Rgba32Float, Some([0.0; 4])),
    (Format::Rgba32Float, None),
];

/// Bytes of the push constants of the surface draws and the lighting passes: the part's tag.
pub(crate) const TAG_PUSH_BYTES: u32 = crate::shader_constants::SURFACE_TAG_PUSH_BYTES;

/// Per pixel wins where triangles are small on screen: where a frame has at least one
/// triangle of its per-pixel objects for this many pixels of the image. Measured with
/// `vkshade bench frames --lights 4` on lavapipe (README, "Lighting each covered pixel once"):
/// the 328k-triangle icosphere (1.25 and 0.31 triangles per pixel at 512² and 1024²) is lit
/// faster per pixel, the 65k-triangle UV sphere (0.25 and 0.06) faster forward.
pub(crate) const PIXELS_PER_TRIANGLE: u64 = 4;

/// Whether `object` can be lit per pixel: vkshade's own fragment-lit or toon shaders (a
/// student's fragment stage does its own lighting, so it is drawn forward).
pub(crate) fn can_light_per_pixel(object: &Object, options: RenderOptions) -> bool {
    let method = object.shading;
    let own_shaders = options
        .user_stages
        .is_none_or(|stages| stages.method != method);
    matches!(method, ShadingMethod::Phong | ShadingMethod::Toon) && own_shaders
}

/// Why a frame of `scene` is lit per pixel or forward under `options`: `Ok(true)` per pixel,
/// `Ok(false)` forward, an error where per pixel was asked for and cannot be.
pub(crate) fn lights_per_pixel(scene: &Scene, options: RenderOptions) -> Result<bool, RenderError> {
    Ok(choose(scene, options)?.0)
}

/// [`lights_per_pixel`], and in words why (for `--explain`).
pub(crate) fn choose(scene: &Scene, options: RenderOptions) -> Result<(bool, String), RenderError> {
    let eligible: Vec<&Object> = scene
        .objects
        .iter()
        .filter(|o| can_light_per_pixel(o, options))
        .collect();
    let msaa = scene.image.msaa;
    match options.lighting_pass {
        LightingPass::Forward => Ok((false, "forward, as asked".into())),
        LightingPass::PerPixel if msaa > 1 => Err(RenderError::PerPixelMultisampled(msaa)),
        LightingPass::PerPixel => Ok((true, "per pixel, as asked".into())),
        LightingPass::Auto => {
            if eligible.is_empty() {
                return Ok((false, "forward (no fragment-lit or toon object)".into()));
            }
            if msaa > 1 {
                return Ok((false, format!("forward ({msaa} samples per pixel)")));
            }
            let triangles: u64 = eligible
                .iter()
                .map(|o| o.mesh.size().1)
                .fold(0, u64::saturating_add);
            let pixels = u64::from(scene.image.width) * u64::from(scene.image.height);
            let per_pixel = triangles.saturating_mul(PIXELS_PER_TRIANGLE) >= pixels;
            let why = format!(
                "{} triangles for {pixels} pixels: {} one per {PIXELS_PER_TRIANGLE} pixels",
                triangles,
                if per_pixel { "at least" } else { "fewer than" },
            );
            Ok(match per_pixel {
                true => (true, format!("per pixel ({why})")),
                false => (false, format!("forward ({why})")),
            })
        }
    }
}

/// A part lit per pixel: its lighting pass, and the tag its surface draw writes and its
/// lighting pass looks for.
pub(crate) struct PartLighting {
    /// The full-screen pass (`full_screen.vert` + `per_pixel_lit.frag` or
    /// `per_pixel_toon.frag`).
    pub pipeline: Arc<Pipeline>,
    /// 1, 2, …: which part of the frame (0 is the background).
    pub tag: u32,
}

impl PartLighting {
    fn tag_bytes(&self) -> Vec<u8> {
        let bytes = self.tag.to_ne_bytes();
        const _: () = assert!(std::mem::size_of::<u32>() == TAG_PUSH_BYTES as usize);
        bytes.to_vec()
    }

    /// The part's draw, made to write its surface into the surface images instead of its
    /// colour.
    pub fn surface_draw<'a>(&self, draw: Draw<'a>) -> Draw<'a> {
        Draw {
            into: Attachments::Surfaces,
            push_constants: self.tag_bytes(),
            ..draw
        }
    }

    /// The pass that lights the part's pixels: one triangle over the whole image, cut to `area`
    /// (the part's box on screen, where it is known), its fragments outside the part discarded.
    /// `sets`: the frame's, the part's and the surface images'.
    pub fn lighting_draw<'a>(
        &'a self,
        sets: [&'a DescriptorSet; 3],
        area: Option<[u32; 4]>,
    ) -> Draw<'a> {
        Draw {
            pipeline: &self.pipeline,
            sets: sets.to_vec(),
            into: Attachments::Colors,
            vertices: None,
            indices: Indices::Generated { vertex_count: 3 },
            reads_surfaces: true,
            push_constants: self.tag_bytes(),
            area,
        }
    }
}

/// The pixels of a `width` × `height` frame that a mesh with `bounds` may cover through
/// `model_view_projection` (x, y, width, height; a pixel of margin all round), or `None` where a
/// corner of its box is behind the eye (the box on screen is then unbounded).
pub(crate) fn screen_area(
    bounds: Bounds,
    model_view_projection: &DMat4,
    width: u32,
    height: u32,
) -> Option<[u32; 4]> {
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for i in 0..8 {
        let pick = |bit: usize, min: f64, max: f64| if i & bit == 0 { min } else { max };
        let corner = DVec3::new(
            pick(1, bounds.min.x, bounds.max.x),
            pick(2, bounds.min.y, bounds.max.y),
            pick(4, bounds.min.z, bounds.max.z),
        );
        let clip = *model_view_projection * corner.extend(1.0);
        if clip.w <= 1e-9 || !clip.is_finite() {
            return None;
        }
        // Vulkan's viewport: NDC −1 … 1 to pixels 0 … size, y down as NDC's.
        let ndc = DVec2::new(clip.x, clip.y) / clip.w;
        let pixel = (ndc + 1.0) * 0.5 * DVec2::new(f64::from(width), f64::from(height));
        lo = lo.min(pixel);
        hi = hi.max(pixel);
    }
    let size = DVec2::new(f64::from(width), f64::from(height));
    let lo = (lo - 1.0).floor().clamp(DVec2::ZERO, size);
    let hi = (hi + 1.0).ceil().clamp(DVec2::ZERO, size);
    Some([
        lo.x as u32,
        lo.y as u32,
        (hi.x - lo.x) as u32,
        (hi.y - lo.y) as u32,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_screen_area_is_the_projected_box_with_a_margin_or_unbounded_behind_the_eye() {
        let cube = Bounds {
            min: DVec3::splat(-0.5),
            max: DVec3::splat(0.5),
        };
        // NDC −0.5 … 0.5 of 100 pixels: 25 … 75, and a pixel of margin.
        assert_eq!(
            screen_area(cube, &DMat4::IDENTITY, 100, 100),
            Some([24, 24, 52, 52])
        );
        // Clamped to the image.
        let big = Bounds {
            min: DVec3::splat(-3.0),
            max: DVec3::splat(3.0),
        };
        assert_eq!(
            screen_area(big, &DMat4::IDENTITY, 64, 32),
            Some([0, 0, 64, 32])
        );
        // Straddling the eye's plane: unbounded on screen.
        // w = −z, as a perspective projection has it.
        let projection = DMat4::from_cols_array(&[
            1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0,
        ]);
        assert_eq!(screen_area(cube, &projection, 100, 100), None);
    }
}
