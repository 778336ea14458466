//! Benchmarks: measured frame times, reported as ratios measured in one run. Never a test (the
//! machines are shared and noisy); `vkshade bench` prints them.
//!
//! - `variants.rs`: the smallest shader variant against the uber shader;
//! - `frames.rs`: every method against the unlit raster floor;
//! - `batch.rs`: a turntable's rendering and encoding, alone and overlapped; process start-up;
//! - `loading.rs`: OBJ loading and vertex normals.
//!
//! Every suite's report is `Serialize` (`vkshade bench --json`), with [`SCHEMA`].

#[cfg(feature = "cli")]
mod batch;
mod frames;
mod loading;
mod variants;

use std::time::Duration;

use crate::render::{PreparedFrame, RenderError, RenderOptions, Renderer};
use crate::scene::Scene;

#[cfg(feature = "cli")]
pub use batch::{BatchReport, StartupReport, batch, startup};
pub use frames::{FRAME_MESHES, FrameMode, FrameRow, frames};
pub use loading::{LoadRow, load_timing, loading};
pub use variants::{VariantRow, variant_scenes, variants};

/// The version of the layout of the benchmarks' JSON reports.
pub const SCHEMA: u32 = 1;

/// How a benchmark runs.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct BenchSettings {
    /// Image width and height.
    pub size: u32,
    /// Sphere segments (rings = segments / 2): 320 gives 101,760 triangles.
    pub segments: u32,
    /// Frames drawn and thrown away first: lavapipe compiles a pipeline's shaders at its first
    /// draw, and the caches settle.
    pub warmup: u32,
    /// Frames timed.
    pub frames: u32,
}

impl Default for BenchSettings {
    fn default() -> Self {
        BenchSettings {
            size: 1024,
            segments: 320,
            warmup: 3,
            frames: 15,
        }
    }
}

/// The median of `times`, in milliseconds.
pub fn median_ms(times: &mut [Duration]) -> f64 {
    times.sort();
    match times.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => times[n / 2].as_secs_f64() * 1e3,
        n => (times[n / 2 - 1] + times[n / 2]).as_secs_f64() * 1e3 / 2.0,
    }
}

/// The median frame times of one prepared frame, in ms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameTiming {
    /// Fence-waited wall time: recording, submission, the GPU's work (drawing and the copy into
    /// the readback buffer) and the wait ([`Renderer::draw`]).
    pub wall_ms: f64,
    /// The GPU's work alone, between timestamps ([`Renderer::last_gpu_time`]); `None` where the
    /// device has no timestamps.
    pub gpu_ms: Option<f64>,
}

/// Times `scene` under several option sets, interleaving their frames so that drift on a shared
/// machine affects all of them alike. Returns the median fence-waited frame time of each, in ms.
pub fn time_interleaved(
    renderer: &mut Renderer,
    scene: &Scene,
    variants: &[RenderOptions],
    settings: &BenchSettings,
) -> Result<Vec<f64>, RenderError> {
    let frames: Vec<_> = variants
        .iter()
        .map(|o| renderer.prepare(scene, *o))
        .collect::<Result<_, _>>()?;
    let timings = time_frames_interleaved(renderer, &frames, settings)?;
    Ok(timings.iter().map(|t| t.wall_ms).collect())
}

/// Draws each prepared frame `settings.warmup` times untimed, then `settings.frames` times
/// timed, the frames interleaved (one of each in turn). Returns the medians of each.
pub fn time_frames_interleaved(
    renderer: &mut Renderer,
    frames: &[PreparedFrame],
    settings: &BenchSettings,
) -> Result<Vec<FrameTiming>, RenderError> {
    for frame in frames {
        for _ in 0..settings.warmup {
            renderer.draw(frame)?;
        }
    }
    let mut wall = vec![Vec::new(); frames.len()];
    let mut gpu = vec![Vec::new(); frames.len()];
    for _ in 0..settings.frames {
        for (i, frame) in frames.iter().enumerate() {
            wall[i].push(renderer.draw(frame)?);
            if let Some(t) = renderer.last_gpu_time() {
                gpu[i].push(t);
            }
        }
    }
    Ok(wall
        .iter_mut()
        .zip(&mut gpu)
        .map(|(wall, gpu)| FrameTiming {
            wall_ms: median_ms(wall),
            gpu_ms: (!gpu.is_empty() && gpu.len() == wall.len()).then(|| median_ms(gpu)),
        })
        .collect())
}
