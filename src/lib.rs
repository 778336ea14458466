//! vkshade: an offscreen Vulkan renderer of classic shading, as the course notes teach it.
//!
//! # Rendering from another crate's tests
//!
//! [`render_scene`] opens a Vulkan device once per process (a GPU if there is one, else
//! lavapipe; `VKSHADE_VALIDATION=1` turns the validation layer on) and renders a scene into a
//! linear float image in memory; [`image::compare`] holds the metrics and tolerances vkshade's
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
//! For more control (8-bit targets, per-term images, a chosen device, students' shaders) use
//! [`gpu::Device::open`] and [`render::Renderer`] directly, as [`render_scene`] does.

// The layers, bottom up (README, "Architecture"): each knows only those below it.
pub mod escape;
pub mod files;
pub mod gpu;
pub mod host;
pub mod image;
pub mod mesh;
pub mod numbers;
pub mod render;
pub mod scene;
#[cfg(feature = "student-shaders")]
pub mod shader_compiler;
#[cfg(feature = "student-shaders")]
pub mod shader_messages;
pub mod shading;
pub mod tiles;
pub mod user_shader;

// The tools of the command line (feature `cli`, on by default).
#[cfg(feature = "cli")]
pub mod batch;
#[cfg(feature = "cli")]
pub mod bench;
#[cfg(feature = "explore")]
pub mod explore;
#[cfg(all(feature = "cli", feature = "study"))]
pub mod figures;
#[cfg(all(feature = "cli", feature = "study"))]
pub mod gallery;
#[cfg(feature = "cli")]
pub mod grade;
#[cfg(feature = "cli")]
pub mod interrupt;
#[cfg(feature = "cli")]
pub mod shard;
#[cfg(feature = "study")]
pub mod study;
#[cfg(all(feature = "cli", feature = "student-shaders"))]
pub mod suite;

use std::sync::Mutex;

/// Why [`render_scene`] failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    #[error(transparent)]
    Gpu(#[from] gpu::GpuError),
    #[error(transparent)]
    Render(#[from] render::RenderError),
}

/// Renders `scene` into a linear float image (`R32G32B32A32_SFLOAT`, RGBA, row 0 at the top) with
/// vkshade's own shaders, on a device opened at the first call and kept for the process
/// (calls from several threads take turns). A device that cannot be opened is an error each call.
pub fn render_scene(scene: &scene::Scene) -> Result<image::FloatImage, Error> {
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
    Ok(renderer.render_float(scene)?)
}
