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

use crate::gpu::{Attachments, DescriptorSet, Draw, Format, Indices, Pipeline};
use crate::scene::{Object, Scene};
use crate::shading::ShadingMethod;

use super::options::{LightingPass, RenderError, RenderOptions};

/// The surface images' formats and clear values: the view-space position and the part's tag
/// (0: no surface), the unit normal (`shaders/surface.glsl`).
pub(crate) const SURFACES: [(Format, [f32; 4]); 2] = [
    (Format::Rgba32Float, [0.0; 4]),
    (Format::Rgba32Float, [0.0; 4]),
];

/// Bytes of the push constants of the surface draws and the lighting passes: the part's tag.
pub(crate) const TAG_PUSH_BYTES: u32 = 4;

/// Per pixel wins where triangles are small on screen: where a frame has at least one
/// triangle of its per-pixel objects for this many pixels of the image. (Measured with
/// `vkshade study`'s lighting-path dimension: see the README's "Lighting each pixel once".)
pub(crate) const PIXELS_PER_TRIANGLE: u64 = 16;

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
        self.tag.to_ne_bytes().to_vec()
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

    /// The pass that lights the part's pixels: one triangle over the whole image, its fragments
    /// outside the part discarded. `sets`: the frame's, the part's and the surface images'.
    pub fn lighting_draw<'a>(&'a self, sets: [&'a DescriptorSet; 3]) -> Draw<'a> {
        Draw {
            pipeline: &self.pipeline,
            sets: sets.to_vec(),
            into: Attachments::Colors,
            vertices: None,
            indices: Indices::Generated { vertex_count: 3 },
            reads_surfaces: true,
            push_constants: self.tag_bytes(),
        }
    }
}
