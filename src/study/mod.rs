//! `vkshade study`: what accuracy costs in time. The notes say "Gouraud shading is faster than
//! Phong shading" and "Phong shading is more accurate"; this measures both.
//!
//! For each shading method × sphere tessellation × image size: the median frame time (8-bit
//! sRGB target, as `vkshade render` draws a PNG; the frames of every configuration of one size
//! interleaved), and
//! the error of a float render against the analytic sphere ([`analytic`]) over
//! the pixels both cover, plus the number of silhouette pixels whose coverage differs.

pub mod analytic;
mod output;

use std::time::{Duration, Instant};

use glam::DVec3;
use rayon::prelude::*;

#[cfg(feature = "cli")]
pub(crate) use output::{FONT_NAME, register_font};
pub use output::{
    PART_LIMIT, PLAN_FILE, Part, PartPlan, chart_png, csv, from_csv, from_markdown, markdown,
    merge, plan_toml, strip_png, write_outputs,
};

use crate::bench::{BenchSettings, time_frames_interleaved};
use crate::image::{FloatImage, ImageIoError, srgb_encode};
use crate::render::{RenderError, RenderOptions, Renderer, TargetFormat};
use crate::scene::{MeshSource, Scene};
use crate::shading::ShadingMethod;
use crate::shard::Shard;
use analytic::{AnalyticImage, AnalyticSphere, NotASphere};

/// The background of every study render: no lit pixel of a sphere with ordinary materials is
/// exactly this colour, so a pixel is covered by the render exactly when it differs from it.
pub const BACKGROUND: DVec3 = DVec3::new(5.0, 0.0, 5.0);

/// A pixel counts as visibly wrong when a channel differs by more than one 8-bit step after
/// sRGB encoding.
pub const VISIBLE_STEP: f64 = 1.0 / 255.0;

/// What to measure.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyPlan {
    pub methods: Vec<ShadingMethod>,
    /// Sphere segments; rings = segments / 2 (at least 2).
    pub segments: Vec<u32>,
    /// Square image sizes.
    pub sizes: Vec<u32>,
    /// Frames timed per configuration.
    pub frames: u32,
    /// Frames drawn first and not timed (lavapipe compiles a pipeline's shaders lazily).
    pub warmup: u32,
    /// Which configurations this process measures (configuration k, in the order sizes ×
    /// segments × methods, is shard k mod N's); shard 0 also renders the image strip.
    pub shard: Shard,
}

impl StudyPlan {
    /// flat, gouraud, phong × S ∈ {8, …, 512} × {256, 512, 1024}², median of 21 frames after 3.
    pub fn full() -> StudyPlan {
        StudyPlan {
            methods: vec![
                ShadingMethod::Flat,
                ShadingMethod::Gouraud,
                ShadingMethod::Phong,
            ],
            segments: vec![8, 16, 32, 64, 128, 256, 512],
            sizes: vec![256, 512, 1024],
            frames: 21,
            warmup: 3,
            shard: Shard::ALL,
        }
    }

    /// About a minute on two cores: fewer sizes, tessellations and frames.
    pub fn quick() -> StudyPlan {
        StudyPlan {
            segments: vec![8, 32, 128, 512],
            sizes: vec![256, 512],
            frames: 5,
            warmup: 2,
            ..StudyPlan::full()
        }
    }

    /// How many rows the study will have (this shard's).
    pub fn configurations(&self) -> usize {
        let all = self.methods.len() * self.segments.len() * self.sizes.len();
        self.shard.select(0..all).len()
    }
}

/// How far a render is from the analytic image.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Accuracy {
    /// Pixels the analytic sphere covers.
    pub covered_reference: usize,
    /// Pixels the render covers.
    pub covered_render: usize,
    /// Pixels both cover: the errors below are over these.
    pub compared: usize,
    /// Root mean square of the error over every RGB channel, linear units.
    pub rmse: f64,
    /// The largest error of any channel, linear units.
    pub max_abs: f64,
    /// Fraction of the compared pixels with a channel off by more than [`VISIBLE_STEP`] after
    /// sRGB encoding.
    pub visible_fraction: f64,
    /// Pixels covered by one and not the other (the silhouette).
    pub silhouette: usize,
}

/// Compares a float render (background [`BACKGROUND`]) with the analytic image.
pub fn measure(render: &FloatImage, reference: &AnalyticImage) -> Accuracy {
    #[derive(Default)]
    struct Sums {
        reference: usize,
        render: usize,
        compared: usize,
        sum_sq: f64,
        max_abs: f64,
        visible: usize,
        silhouette: usize,
    }
    let bg = BACKGROUND.as_vec3().to_array();
    let sums = render
        .pixels
        .par_iter()
        .zip(&reference.pixels)
        .fold(Sums::default, |mut s, (g, r)| {
            let covered = g[..3] != bg[..];
            s.render += usize::from(covered);
            s.reference += usize::from(r.is_some());
            match (covered, r) {
                (true, Some(r)) => {
                    s.compared += 1;
                    let mut visible = false;
                    for (k, &c) in g.iter().take(3).enumerate() {
                        let g = f64::from(c);
                        let d = if (g - r[k]).is_nan() {
                            f64::INFINITY
                        } else {
                            (g - r[k]).abs()
                        };
                        s.sum_sq += d * d;
                        s.max_abs = s.max_abs.max(d);
                        visible |= (srgb_encode(g) - srgb_encode(r[k])).abs() > VISIBLE_STEP;
                    }
                    s.visible += usize::from(visible);
                }
                (false, None) => {}
                _ => s.silhouette += 1,
            }
            s
        })
        .reduce(Sums::default, |a, b| Sums {
            reference: a.reference + b.reference,
            render: a.render + b.render,
            compared: a.compared + b.compared,
            sum_sq: a.sum_sq + b.sum_sq,
            max_abs: a.max_abs.max(b.max_abs),
            visible: a.visible + b.visible,
            silhouette: a.silhouette + b.silhouette,
        });
    let n = sums.compared.max(1) as f64;
    Accuracy {
        covered_reference: sums.reference,
        covered_render: sums.render,
        compared: sums.compared,
        rmse: (sums.sum_sq / (3.0 * n)).sqrt(),
        max_abs: sums.max_abs,
        visible_fraction: sums.visible as f64 / n,
        silhouette: sums.silhouette,
    }
}

/// One configuration's figures.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub method: ShadingMethod,
    pub segments: u32,
    pub rings: u32,
    pub triangles: usize,
    /// Width and height.
    pub size: u32,
    /// Median fence-waited wall time of a frame, ms.
    pub wall_ms: f64,
    /// Median GPU time of a frame between timestamps, ms (`None`: the device has none).
    pub gpu_ms: Option<f64>,
    pub accuracy: Accuracy,
}

/// A render kept for the image strip, with its analytic image.
#[derive(Clone, Debug)]
pub struct StripTile {
    pub method: ShadingMethod,
    pub segments: u32,
    pub render: FloatImage,
    pub reference: AnalyticImage,
}

/// Everything a study measured.
#[derive(Clone, Debug)]
pub struct Study {
    pub plan: StudyPlan,
    /// Where the scene came from, for the reports.
    pub scene_name: String,
    /// The device, in words.
    pub device: String,
    pub rows: Vec<Row>,
    /// Each method at the coarsest and the finest tessellation, at the smallest size.
    pub strip: Vec<StripTile>,
    /// The time the analytic images took, per size (size, ms).
    pub reference_ms: Vec<(u32, f64)>,
    /// The whole study's time.
    pub total: Duration,
    /// Conditions that change the figures (Mesa's shader cache switched off, say).
    pub notes: Vec<String>,
}

impl Study {
    /// The row of one configuration.
    pub fn row(&self, method: ShadingMethod, segments: u32, size: u32) -> Option<&Row> {
        self.rows
            .iter()
            .find(|r| r.method == method && r.segments == segments && r.size == size)
    }
}

/// Why a study failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    #[error("{0}")]
    Scene(#[from] NotASphere),
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error(transparent)]
    Io(#[from] ImageIoError),
    #[error("the study needs at least one shading method, tessellation and image size")]
    EmptyPlan,
    #[error("{0}: cannot draw the chart: {1}")]
    Plot(String, String),
}

/// The scene of one configuration: `scene` with the sphere re-tessellated, the shading method
/// and the image size set, the study's background and no MSAA.
pub fn configure(scene: &Scene, method: ShadingMethod, segments: u32, size: u32) -> Scene {
    let mut scene = scene.clone();
    scene.override_with(Some(method), Some(size), Some(size));
    scene.image.background = BACKGROUND;
    scene.image.msaa = 1;
    for object in &mut scene.objects {
        if let MeshSource::Sphere { radius, .. } = object.mesh {
            object.mesh = MeshSource::Sphere {
                segments,
                rings: (segments / 2).max(2),
                radius,
            };
        }
    }
    scene
}

/// What in the environment changes the figures: on lavapipe (Mesa 22.3) every draw of the
/// vertex-lit and flat pipelines pays for a shader compilation, about 1 ms with Mesa's shader
/// cache and 50 ms or more without it (measured at 16², where drawing costs nothing).
fn conditions() -> Vec<String> {
    let off = std::env::var("MESA_SHADER_CACHE_DISABLE")
        .is_ok_and(|v| matches!(v.to_ascii_lowercase().as_str(), "1" | "true" | "yes"));
    if off {
        vec![
            "Mesa's shader cache was off (MESA_SHADER_CACHE_DISABLE): on lavapipe every Gouraud \
             and flat frame then pays for a shader compilation"
                .to_string(),
        ]
    } else {
        Vec::new()
    }
}

/// Runs the study of `scene` (one sphere: see [`AnalyticSphere::from_scene`]). `progress` is
/// called after each configuration with (done, total, what was measured).
pub fn run(
    renderer: &mut Renderer,
    scene: &Scene,
    scene_name: &str,
    plan: &StudyPlan,
    mut progress: impl FnMut(usize, usize, &str),
) -> Result<Study, StudyError> {
    if plan.methods.is_empty() || plan.segments.is_empty() || plan.sizes.is_empty() {
        return Err(StudyError::EmptyPlan);
    }
    let started = Instant::now();
    let sphere = AnalyticSphere::from_scene(scene)?;
    // Every size is checked before the first frame: one the device cannot do fails now, not
    // after minutes.
    for &size in &plan.sizes {
        // The study's frames have no outline, so no depth copy; their per-pixel lighting
        // needs surface images.
        let plan = crate::render::FramePlan {
            copies_depth: false,
            per_pixel: true,
        };
        renderer.check_size(
            size,
            size,
            RenderOptions::new(TargetFormat::Float32),
            1,
            plan,
        )?;
    }
    let settings = BenchSettings {
        size: 0,
        segments: 0,
        warmup: plan.warmup,
        frames: plan.frames,
    };
    let strip_size = plan.sizes.iter().copied().min().unwrap_or(0);
    let coarse = plan.segments.iter().copied().min().unwrap_or(0);
    let fine = plan.segments.iter().copied().max().unwrap_or(0);
    let total = plan.configurations();
    let mut rows = Vec::with_capacity(total);
    let mut strip = Vec::new();
    let mut reference_ms = Vec::new();
    let strip_config =
        |size: u32, segments: u32| size == strip_size && (segments == coarse || segments == fine);
    let mut k = 0;
    for &size in &plan.sizes {
        let all: Vec<(u32, ShadingMethod)> = plan
            .segments
            .iter()
            .flat_map(|&s| plan.methods.iter().map(move |&m| (s, m)))
            .collect();
        let configs: Vec<(u32, ShadingMethod)> = all
            .iter()
            .enumerate()
            .filter(|&(i, _)| plan.shard.takes(k + i))
            .map(|(_, &c)| c)
            .collect();
        // The strip's renders that other shards measure (shard 0 makes the whole strip).
        let strip_extra: Vec<(u32, ShadingMethod)> = all
            .iter()
            .enumerate()
            .filter(|&(i, &(s, _))| {
                plan.shard.index == 0 && !plan.shard.takes(k + i) && strip_config(size, s)
            })
            .map(|(_, &c)| c)
            .collect();
        k += all.len();
        if configs.is_empty() && strip_extra.is_empty() {
            continue;
        }
        let t = Instant::now();
        let reference = sphere.image(size, size);
        reference_ms.push((size, t.elapsed().as_secs_f64() * 1e3));
        for &(segments, method) in &strip_extra {
            let render = renderer.render_float(&configure(scene, method, segments, size))?;
            strip.push(StripTile {
                method,
                segments,
                render,
                reference: reference.clone(),
            });
        }
        // Timing: the 8-bit target, every configuration of this size interleaved (so that drift
        // on a shared machine affects them alike), in groups whose attachments (colour, depth,
        // readback: 12 bytes a pixel) stay within 1 GiB.
        let per_group = ((1usize << 30) / (size as usize * size as usize * 12)).max(1);
        let mut timings = Vec::with_capacity(configs.len());
        for group in configs.chunks(per_group) {
            progress(
                rows.len(),
                total,
                &format!("timing {} configurations at {size}²", group.len()),
            );
            let frames = group
                .iter()
                .map(|&(s, m)| {
                    let scene = configure(scene, m, s, size);
                    renderer.prepare(&scene, RenderOptions::new(TargetFormat::Srgb8))
                })
                .collect::<Result<Vec<_>, _>>()?;
            timings.extend(time_frames_interleaved(renderer, &frames, &settings)?);
        }
        // Accuracy: a float render of each.
        for (&(segments, method), timing) in configs.iter().zip(timings) {
            let scene = configure(scene, method, segments, size);
            let render = renderer.render_float(&scene)?;
            let accuracy = measure(&render, &reference);
            let mesh = &scene.objects[0].mesh;
            let rings = match mesh {
                MeshSource::Sphere { rings, .. } => *rings,
                _ => 0,
            };
            rows.push(Row {
                method,
                segments,
                rings,
                triangles: mesh.build().triangle_count(),
                size,
                wall_ms: timing.wall_ms,
                gpu_ms: timing.gpu_ms,
                accuracy,
            });
            if strip_config(size, segments) && plan.shard.index == 0 {
                strip.push(StripTile {
                    method,
                    segments,
                    render,
                    reference: reference.clone(),
                });
            }
            progress(
                rows.len(),
                total,
                &format!("{} S={segments} at {size}²", method.name()),
            );
        }
    }
    Ok(Study {
        plan: plan.clone(),
        scene_name: scene_name.to_string(),
        device: renderer.device().description(),
        rows,
        strip,
        reference_ms,
        total: started.elapsed(),
        notes: conditions(),
    })
}
