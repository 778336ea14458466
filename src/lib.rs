//! vkshade: an offscreen Vulkan renderer of classic shading, as the course notes teach it.
//!
//! # Rendering from another crate's tests
//!
//! [`render_scene`] opens a Vulkan device once per process (a GPU if there is one, else
//! lavapipe; `VKSHADE_VALIDATION=1` turns the validation layer on) and renders a scene into a
//! linear float image in memory, [`render_scene_srgb8`] into the 8-bit sRGB image that
//! `vkshade render … -o OUT.png` writes (the same pixels, on the same device); [`image::compare`] holds the metrics and tolerances vkshade's
//! own golden tests use. Load a scene with [`scene::Scene::load`], or write one in code:
//!
//! ```
//! use vkshade::image::compare::{Tolerance, Units, compare};
//! use vkshade::scene::Scene;
//!
//! let scene = Scene::from_toml(
//!     r#"
//!     [image]
//!     width = 32
//!     height = 32
//!     [[lights]]
//!     kind = "directional"
//!     direction = [-1.0, -1.0, -1.0]
//!     [[objects]]
//!     mesh = { sphere = { segments = 24 } }
//!     "#,
//!     "inline.toml",
//! )?;
//! let image = vkshade::render_scene(&scene)?;
//! assert_eq!((image.width, image.height), (32, 32));
//! assert!(image.at(16, 16)[0] > 0.1, "the lit sphere covers the centre");
//!
//! // A golden would come from a file: vkshade::image::read_exr("tests/golden/x.exr")?
//! let golden = vkshade::render_scene(&scene)?;
//! let comparison = compare(&golden, &image, Units::Linear, &Tolerance::FLOAT)?;
//! assert!(comparison.passed(), "{}", comparison.verdict());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! For more control (per-term images, a chosen device, students' shaders) use
//! [`gpu::Device::open`] and [`render::Renderer`] directly, as [`render_scene`] does. The
//! vectors of the public fields are [`glam`]'s, re-exported as `vkshade::glam`. Structs that
//! will grow are `#[non_exhaustive]`: start from `Default` or their `new` and set fields.

// The layers, bottom up (README, "Architecture"): each knows only those below it.
//
// The library: what a caller renders, compares and loads with.
pub mod gpu;
pub mod image;
pub mod interrupt;
pub mod mesh;
pub mod render;
pub mod scene;
#[cfg(feature = "student-shaders")]
pub mod shader_compiler;
pub mod shader_constants;
pub mod shading;
pub mod tiles;
pub mod user_shader;

// Helpers of the library's own (their types that callers meet are re-exported where they do:
// `scene::limits` holds the number checks).
mod numbers;
#[cfg(feature = "student-shaders")]
mod shader_messages;

// The `vkshade` command line's tools and the helpers it shares with them. They are public only
// because the command line (src/main.rs, src/cli/) is a binary of its own that reaches them
// through this crate, as vkshade's tests do; hidden from the documentation, they are no API
// and change with the command line.
#[cfg(feature = "cli")]
#[doc(hidden)]
pub mod batch;
// The study times frames with the benchmarks' loop.
#[cfg(any(feature = "cli", feature = "study"))]
#[doc(hidden)]
pub mod bench;
#[doc(hidden)]
pub mod escape;
#[cfg(feature = "explore")]
#[doc(hidden)]
pub mod explore;
#[cfg(all(feature = "cli", feature = "study"))]
#[doc(hidden)]
pub mod figures;
#[doc(hidden)]
pub mod files;
// One picture is rendered with a vertex shader of docs/, compiled at run time.
#[cfg(all(feature = "cli", feature = "study", feature = "student-shaders"))]
#[doc(hidden)]
pub mod gallery;
#[cfg(feature = "cli")]
#[doc(hidden)]
pub mod grade;
#[doc(hidden)]
pub mod host;
#[doc(hidden)]
pub mod shard;
#[cfg(feature = "study")]
#[doc(hidden)]
pub mod study;
#[cfg(all(feature = "cli", feature = "student-shaders"))]
#[doc(hidden)]
pub mod suite;

use std::sync::Mutex;

/// The vector and matrix types of the public fields (`DVec3` colours and positions, `DMat4`
/// transforms): the same `glam` vkshade is built with, so a caller needs no version of its own.
pub use glam;

/// Why [`render_scene`] or [`render_scene_srgb8`] failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    #[error(transparent)]
    Gpu(#[from] gpu::GpuError),
    #[error(transparent)]
    Render(#[from] render::RenderError),
    /// An image could not be written (not raised by the in-memory renders here).
    #[error(transparent)]
    Write(#[from] image::ImageIoError),
    /// A tiled render stopped for another reason (a signal, no room for a streamed image).
    #[error(transparent)]
    Tiles(tiles::TileError),
}

impl From<tiles::TileError> for Error {
    fn from(error: tiles::TileError) -> Self {
        match error {
            tiles::TileError::Render(e) => Error::Render(e),
            tiles::TileError::Write(e) => Error::Write(e),
            other => Error::Tiles(other),
        }
    }
}

/// Renders `scene` into a linear float image (`R32G32B32A32_SFLOAT`, RGBA, row 0 at the top) with
/// vkshade's own shaders, on a device opened at the first call and kept for the process
/// (calls from several threads take turns). A device that cannot be opened is an error each call.
/// An image larger than the device allows is rendered in tiles, as `vkshade render` does.
pub fn render_scene(scene: &scene::Scene) -> Result<image::FloatImage, Error> {
    match render_with_shared_renderer(scene, render::TargetFormat::Float32)? {
        image::Rendered::Float(image) => Ok(image),
        image::Rendered::Srgb8(_) => unreachable!("a float target reads back floats"),
    }
}

/// Renders `scene` into the 8-bit sRGB image (RGBA, row 0 at the top) that `vkshade render
/// SCENE -o OUT.png` writes: the same pixels (the PNG drops the alpha channel when it is opaque
/// everywhere), on the same device as [`render_scene`].
pub fn render_scene_srgb8(scene: &scene::Scene) -> Result<image::Srgb8Image, Error> {
    match render_with_shared_renderer(scene, render::TargetFormat::Srgb8)? {
        image::Rendered::Srgb8(image) => Ok(image),
        image::Rendered::Float(_) => unreachable!("an sRGB target reads back bytes"),
    }
}

/// Renders `scene` into `format` as the command line does (tiled when it must be), on the
/// process's renderer, opened at the first call.
fn render_with_shared_renderer(
    scene: &scene::Scene,
    format: render::TargetFormat,
) -> Result<image::Rendered, Error> {
    static RENDERER: Mutex<Option<render::Renderer>> = Mutex::new(None);
    // A panic while rendering leaves the renderer usable.
    let mut guard = RENDERER.lock().unwrap_or_else(|e| e.into_inner());
    let renderer = match &mut *guard {
        Some(renderer) => renderer,
        empty => {
            let device = gpu::Device::open(&gpu::InstanceOptions::from_env(), None)?;
            empty.insert(render::Renderer::new(&device)?)
        }
    };
    let options = render::RenderOptions::new(format);
    Ok(tiles::render(renderer, scene, options, None)?.color)
}
