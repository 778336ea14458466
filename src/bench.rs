//! Benchmarks: measured frame times, reported as ratios measured in one run. Never a test (the
//! machines are shared and noisy); `vkshade bench` prints them.

use std::time::Duration;

use crate::render::{PreparedFrame, RenderError, RenderOptions, Renderer, TargetFormat};
use crate::scene::{MeshSource, Scene};
use crate::shading::ShadingMethod;

/// How a benchmark runs.
#[derive(Clone, Copy, Debug)]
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

/// One row of the variant benchmark.
#[derive(Clone, Debug)]
pub struct VariantRow {
    pub scene: &'static str,
    pub triangles: usize,
    pub specialized_ms: f64,
    pub all_effects_ms: f64,
}

impl VariantRow {
    pub fn ratio(&self) -> f64 {
        self.specialized_ms / self.all_effects_ms
    }
}

/// The two scenes of the variant benchmark: (a) one directional light, no attenuation, no
/// emission; (b) two point lights with distance attenuation, no spot, no emission. Plastic
/// sphere, Phong shading (fragment-lit).
pub fn variant_scenes(settings: &BenchSettings) -> Vec<(&'static str, Scene)> {
    let base = "[[objects]]\nmesh = { sphere = {} }\nshading = \"phong\"\n";
    let a = format!("[[lights]]\nkind = \"directional\"\ndirection = [-1.0, -1.0, -1.0]\n{base}");
    let b = format!(
        "[[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\nattenuation = [1.0, 0.1, 0.02]\n\
         [[lights]]\nkind = \"point\"\nposition = [-2.0, 1.0, 2.0]\nintensity = [0.5, 0.5, 0.8]\nattenuation = [1.0, 0.0, 0.1]\n{base}"
    );
    [
        ("(a) 1 directional light", a),
        ("(b) 2 point lights, attenuation", b),
    ]
    .into_iter()
    .map(|(name, text)| {
        let mut scene =
            Scene::from_toml(&text, "bench.toml").expect("the benchmark scenes are valid");
        scene.override_with(
            Some(ShadingMethod::Phong),
            Some(settings.size),
            Some(settings.size),
        );
        scene.objects[0].mesh = MeshSource::Sphere {
            segments: settings.segments,
            rings: settings.segments / 2,
            radius: 1.0,
        };
        (name, scene)
    })
    .collect()
}

/// Specialized variants against the uber shader (`--all-effects`) on the scenes of
/// [`variant_scenes`], colour into an 8-bit target as `vkshade render` does for PNG.
pub fn variants(
    renderer: &mut Renderer,
    settings: &BenchSettings,
) -> Result<Vec<VariantRow>, RenderError> {
    let specialized = RenderOptions::new(TargetFormat::Srgb8);
    let uber = RenderOptions {
        all_effects: true,
        ..specialized
    };
    let mut rows = Vec::new();
    for (name, scene) in variant_scenes(settings) {
        let times = time_interleaved(renderer, &scene, &[specialized, uber], settings)?;
        rows.push(VariantRow {
            scene: name,
            triangles: scene.objects[0].mesh.build().triangle_count(),
            specialized_ms: times[0],
            all_effects_ms: times[1],
        });
    }
    Ok(rows)
}
