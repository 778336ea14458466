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

/// One row of the frame-time benchmark.
#[derive(Clone, Debug)]
pub struct FrameRow {
    pub mesh: &'static str,
    pub triangles: usize,
    pub size: u32,
    pub lights: usize,
    pub mode: &'static str,
    pub ms: f64,
    /// Where the time goes, from one frame with the device's pipeline statistics on (`None`
    /// where it has none).
    pub invocations: Option<crate::gpu::PipelineStatistics>,
    /// The mesh's vertices (each shared vertex once).
    pub vertices: usize,
    /// Pixels the object covers in the image.
    pub covered_pixels: usize,
}

/// The frame benchmark's meshes: the example's UV sphere at S = 256 (rings S/2, as the peer
/// renderer in shared/peers builds it: 65,024 triangles) and an icosphere of 7 subdivisions
/// (327,680 triangles), both generated, nothing read from outside the repository.
pub const FRAME_MESHES: [(&str, MeshSource); 2] = [
    (
        "uv sphere S=256",
        MeshSource::Sphere {
            segments: 256,
            rings: 128,
            radius: 1.0,
        },
    ),
    (
        "icosphere 7",
        MeshSource::Icosphere {
            subdivisions: 7,
            radius: 1.0,
        },
    ),
];

/// The modes compared: the raster floor (no lighting), then the notes' methods.
pub const FRAME_MODES: [&str; 5] = [
    "unlit (floor)",
    "flat",
    "gouraud",
    "phong",
    "toon + outline",
];

/// The first `lights` of: the example scene's point and directional lights, then another point
/// and another directional light.
fn frame_scene(mesh: &MeshSource, size: u32, lights: usize, mode: &str) -> Scene {
    let mut text = String::from(
        "[[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\n\
         [[lights]]\nkind = \"directional\"\ndirection = [1.0, 0.5, -1.0]\nintensity = [0.2, 0.2, 0.2]\n",
    );
    if lights > 2 {
        text += "[[lights]]\nkind = \"point\"\nposition = [-2.0, 1.0, 2.0]\nintensity = [0.3, 0.3, 0.4]\n\
                 [[lights]]\nkind = \"directional\"\ndirection = [-1.0, -1.0, -0.5]\nintensity = [0.2, 0.2, 0.2]\n";
    }
    text += "[materials.orange]\nka = [0.1, 0.05, 0.02]\nkd = [0.6, 0.3, 0.12]\nks = [0.5, 0.5, 0.5]\nshininess = 32.0\n\
             [[objects]]\nmesh = { sphere = {} }\nmaterial = \"orange\"\n";
    let mut scene = Scene::from_toml(&text, "bench.toml").expect("the benchmark scenes are valid");
    scene.lights.truncate(lights);
    scene.override_with(None, Some(size), Some(size));
    let object = &mut scene.objects[0];
    object.mesh = mesh.clone();
    object.shading = match mode {
        "unlit (floor)" => ShadingMethod::Unlit,
        "flat" => ShadingMethod::Flat,
        "gouraud" => ShadingMethod::Gouraud,
        "toon + outline" => ShadingMethod::Toon,
        _ => ShadingMethod::Phong,
    };
    if mode == "toon + outline" {
        object.outline = Some(crate::scene::Outline::default());
    }
    scene
}

/// Median frame times of every mode on every mesh, size and light count. `progress` is called
/// after each configuration with (done, total).
pub fn frames(
    renderer: &mut Renderer,
    settings: &BenchSettings,
    sizes: &[u32],
    light_counts: &[usize],
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<FrameRow>, RenderError> {
    let total = FRAME_MESHES.len() * sizes.len() * light_counts.len();
    let mut rows = Vec::new();
    let mut done = 0;
    for (mesh_name, mesh) in &FRAME_MESHES {
        let built = mesh.build();
        let (triangles, vertices) = (built.triangle_count(), built.positions.len());
        for &size in sizes {
            for &lights in light_counts {
                // All modes of one configuration interleaved, so drift hits them alike.
                let scenes: Vec<Scene> = FRAME_MODES
                    .iter()
                    .map(|m| frame_scene(mesh, size, lights, m))
                    .collect();
                let options = RenderOptions::new(TargetFormat::Srgb8);
                let prepared = scenes
                    .iter()
                    .map(|s| renderer.prepare(s, options))
                    .collect::<Result<Vec<_>, _>>()?;
                for frame in &prepared {
                    for _ in 0..settings.warmup {
                        renderer.draw(frame)?;
                    }
                }
                let mut times = vec![Vec::new(); prepared.len()];
                for _ in 0..settings.frames {
                    for (frame, t) in prepared.iter().zip(&mut times) {
                        t.push(renderer.draw(frame)?);
                    }
                }
                // One more frame of each, counted (not timed: counting may cost a little).
                // (Where the device cannot count, `last_statistics` stays `None`.)
                renderer.count_invocations(true);
                let mut counts = Vec::new();
                for frame in &prepared {
                    renderer.draw(frame)?;
                    counts.push(renderer.last_statistics());
                }
                renderer.count_invocations(false);
                // The sphere leaves the image's corners to the background.
                let covered_pixels = match prepared[0].read().color {
                    crate::image::Rendered::Srgb8(image) => {
                        let clear = image.pixels.first().copied().unwrap_or_default();
                        image.pixels.iter().filter(|&&p| p != clear).count()
                    }
                    crate::image::Rendered::Float(_) => 0,
                };
                for ((mode, t), invocations) in FRAME_MODES.iter().zip(&mut times).zip(counts) {
                    rows.push(FrameRow {
                        mesh: mesh_name,
                        triangles,
                        size,
                        lights,
                        mode,
                        ms: median_ms(t),
                        invocations,
                        vertices,
                        covered_pixels,
                    });
                }
                done += 1;
                progress(done, total);
            }
        }
    }
    Ok(rows)
}

/// Loading an OBJ and computing its vertex normals (the notes' average): one file's timing.
#[derive(Clone, Debug)]
pub struct LoadRow {
    /// The file's name (a generated icosphere's, or the user's file as given).
    pub mesh: String,
    pub triangles: usize,
    pub bytes: u64,
    pub load_ms: f64,
    pub normals_ms: f64,
}

/// Writes icospheres of 4 sizes (up to 327,680 triangles, like the 375k-triangle meshes users
/// load) as OBJ files into `dir`, then times each with [`load_timing`], median of `runs`.
pub fn loading(dir: &std::path::Path, runs: usize) -> Result<Vec<LoadRow>, crate::mesh::MeshError> {
    use std::fmt::Write as _;
    let mut rows = Vec::new();
    for subdivisions in 4..=7 {
        let mesh = crate::mesh::icosphere(subdivisions, 1.0);
        let mut text = String::with_capacity(mesh.positions.len() * 40 + mesh.indices.len() * 10);
        for p in &mesh.positions {
            let _ = writeln!(text, "v {} {} {}", p[0], p[1], p[2]);
        }
        for t in mesh.indices.chunks(3) {
            let _ = writeln!(text, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
        }
        let path = dir.join(format!("icosphere{subdivisions}.obj"));
        std::fs::write(&path, &text).map_err(|e| crate::mesh::MeshError::Read {
            path: path.clone(),
            source: crate::files::ReadError::Io(e),
        })?;
        rows.push(load_timing(&path, runs)?);
    }
    Ok(rows)
}

/// Times `mesh::load_obj` of the OBJ file at `path` and the averaged vertex normals of all its
/// parts, median of `runs` (at least 1).
pub fn load_timing(path: &std::path::Path, runs: usize) -> Result<LoadRow, crate::mesh::MeshError> {
    use std::time::Instant;
    let (mut load, mut normals) = (Vec::new(), Vec::new());
    let mut triangles = 0;
    for _ in 0..runs.max(1) {
        let started = Instant::now();
        let model = crate::mesh::load_obj(path)?;
        load.push(started.elapsed());
        let started = Instant::now();
        for part in &model.parts {
            std::hint::black_box(part.to_mesh(&crate::mesh::NormalOptions::default(), false));
        }
        normals.push(started.elapsed());
        triangles = model.triangle_count();
    }
    Ok(LoadRow {
        mesh: path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        triangles,
        bytes: std::fs::metadata(path).map(|m| m.len()).unwrap_or(0),
        load_ms: median_ms(&mut load),
        normals_ms: median_ms(&mut normals),
    })
}
