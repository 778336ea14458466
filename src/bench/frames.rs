//! Every shading method against the raster floor: frame times, and where the time goes.

use crate::render::{LightingPass, RenderError, RenderOptions, Renderer, TargetFormat};
use crate::scene::{MeshSource, Scene};
use crate::shading::ShadingMethod;

use super::{BenchSettings, median_ms};

/// One row of the frame-time benchmark.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FrameRow {
    pub mesh: &'static str,
    pub triangles: usize,
    pub size: u32,
    pub lights: usize,
    pub mode: FrameMode,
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

/// The modes compared: the raster floor (no lighting), then the notes' methods; Phong and toon
/// lit once per pixel, and (`…-forward`) in their draws' fragment stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FrameMode {
    /// Unlit: the raster floor every method is measured against.
    Floor,
    Flat,
    Gouraud,
    /// Phong shading lit once per pixel.
    Phong,
    /// Phong shading lit in the draw's fragment stage.
    PhongForward,
    /// Toon shading with its outline pass, lit once per pixel.
    ToonOutline,
    /// Toon shading with its outline pass, lit in the draw's fragment stage.
    ToonOutlineForward,
}

impl FrameMode {
    pub const ALL: [FrameMode; 7] = [
        FrameMode::Floor,
        FrameMode::Flat,
        FrameMode::Gouraud,
        FrameMode::Phong,
        FrameMode::PhongForward,
        FrameMode::ToonOutline,
        FrameMode::ToonOutlineForward,
    ];

    /// Its name in the printed table.
    pub fn name(self) -> &'static str {
        match self {
            FrameMode::Floor => "unlit (floor)",
            FrameMode::Flat => "flat",
            FrameMode::Gouraud => "gouraud",
            FrameMode::Phong => "phong",
            FrameMode::PhongForward => "phong forward",
            FrameMode::ToonOutline => "toon + outline",
            FrameMode::ToonOutlineForward => "toon + outline forward",
        }
    }

    fn method(self) -> ShadingMethod {
        match self {
            FrameMode::Floor => ShadingMethod::Unlit,
            FrameMode::Flat => ShadingMethod::Flat,
            FrameMode::Gouraud => ShadingMethod::Gouraud,
            FrameMode::Phong | FrameMode::PhongForward => ShadingMethod::Phong,
            FrameMode::ToonOutline | FrameMode::ToonOutlineForward => ShadingMethod::Toon,
        }
    }

    /// Where the mode lights its pixels.
    pub fn lighting_pass(self) -> LightingPass {
        match self {
            FrameMode::Phong | FrameMode::ToonOutline => LightingPass::PerPixel,
            _ => LightingPass::Forward,
        }
    }
}

/// The first `lights` of: the example scene's point and directional lights, then another point
/// and another directional light.
fn frame_scene(mesh: &MeshSource, size: u32, lights: usize, mode: FrameMode) -> Scene {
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
    object.shading = mode.method();
    if object.shading == ShadingMethod::Toon {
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
                let scenes: Vec<Scene> = FrameMode::ALL
                    .iter()
                    .map(|&m| frame_scene(mesh, size, lights, m))
                    .collect();
                let options = RenderOptions::new(TargetFormat::Srgb8);
                let prepared = scenes
                    .iter()
                    .zip(FrameMode::ALL)
                    .map(|(s, mode)| {
                        renderer.prepare(s, options.with_lighting_pass(mode.lighting_pass()))
                    })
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
                for ((&mode, t), invocations) in FrameMode::ALL.iter().zip(&mut times).zip(counts) {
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
