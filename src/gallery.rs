//! The pictures of `docs/`: which scene makes each one. `vkshade gallery -o DIR` renders them all
//! (`vkshade gallery -o docs/images` regenerates the committed ones), and `tests/gallery.rs`
//! renders them again and compares them with the committed files. This list is the only place
//! that pairs a picture with its scene.

use std::path::{Path, PathBuf};

use crate::batch::{BatchError, png_text};
use crate::figures::{self, FigureError};
use crate::gpu::shaders::ShaderStage;
use crate::image::{ImageIoError, PngCompression, Rendered, write_png_with};
use crate::render::{RenderError, RenderOptions, Renderer, TargetFormat};
use crate::scene::{Scene, SceneError};
use crate::shading::ShadingMethod;
use crate::shard::Shard;
use crate::user_shader::{StageOverrides, UserShader, UserShaderError};

/// Where the pictures live, relative to the repository root.
pub const IMAGES_DIR: &str = "docs/images";

/// One picture of the docs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Figure {
    /// Its file name in `docs/images/` (a PNG).
    pub image: &'static str,
    /// The scene it is rendered from, relative to the repository root.
    pub scene: &'static str,
    /// Width and height in place of the scene's own (for scenes shared with other uses).
    pub size: Option<(u32, u32)>,
    /// Samples per pixel: 4 (multisample anti-aliasing, smooth edges) for the pictures shown,
    /// 1 where a page measures the pixels themselves (exact per-pixel values).
    pub msaa: u32,
    /// A vertex stage (GLSL, relative to the root) in place of `fragment_lit.vert`, for a picture
    /// that shows what a mistake does; every object is then drawn with Phong shading.
    pub vertex_stage: Option<&'static str>,
}

const fn figure(image: &'static str, scene: &'static str) -> Figure {
    Figure {
        image,
        scene,
        size: None,
        msaa: 4,
        vertex_stage: None,
    }
}

const fn sized(image: &'static str, scene: &'static str, width: u32, height: u32) -> Figure {
    Figure {
        size: Some((width, height)),
        ..figure(image, scene)
    }
}

/// A picture whose pixels a page measures: rendered single-sampled, each pixel exact.
const fn exact(image: &'static str, scene: &'static str) -> Figure {
    Figure {
        msaa: 1,
        ..figure(image, scene)
    }
}

/// A picture drawn with a vertex stage of its own (see [`Figure::vertex_stage`]).
const fn with_vertex_stage(
    image: &'static str,
    scene: &'static str,
    stage: &'static str,
) -> Figure {
    Figure {
        vertex_stage: Some(stage),
        ..figure(image, scene)
    }
}

/// Every rendered picture in `docs/`, in the order of the pages that show them (the drawn ones,
/// diagrams and charts, are [`crate::figures::DRAWN`]).
pub const FIGURES: &[Figure] = &[
    // README.md
    sized("sphere.png", "scenes/sphere.toml", 256, 256),
    exact(
        "sphere_s12_gouraud.png",
        "scenes/gallery/sphere_s12_gouraud.toml",
    ),
    exact(
        "sphere_s12_phong.png",
        "scenes/gallery/sphere_s12_phong.toml",
    ),
    // docs/phong-model.md
    figure("terms.png", "scenes/gallery/terms.toml"),
    sized("spot.png", "scenes/spot.toml", 512, 512),
    // docs/parameters.md
    sized("materials.png", "scenes/materials.toml", 1024, 256),
    figure("presets.png", "scenes/gallery/presets.toml"),
    // docs/specular.md
    figure("shininess.png", "scenes/gallery/shininess.toml"),
    figure("ks_n.png", "scenes/gallery/ks_n.toml"),
    figure("phong_blinn.png", "scenes/gallery/phong_blinn.toml"),
    figure("cutoff_phong.png", "scenes/gallery/cutoff_phong.toml"),
    figure("cutoff_blinn.png", "scenes/gallery/cutoff_blinn.toml"),
    // docs/triangle-normals.md
    figure("icosphere_flat.png", "scenes/gallery/icosphere_flat.toml"),
    with_vertex_stage(
        "squash_model_matrix.png",
        "scenes/gallery/squash_model_matrix.toml",
        "scenes/gallery/model_matrix_normals.vert",
    ),
    figure(
        "squash_normal_matrix.png",
        "scenes/gallery/squash_normal_matrix.toml",
    ),
    // docs/flat-vs-smooth.md
    exact("sphere_s12_flat.png", "scenes/gallery/sphere_s12_flat.toml"),
    figure("silhouette_s8.png", "scenes/gallery/silhouette_s8.toml"),
    // docs/vertex-normals.md
    figure("cube_average.png", "scenes/gallery/cube_average.toml"),
    figure("cube_area.png", "scenes/gallery/cube_area.toml"),
    figure("cube_angle.png", "scenes/gallery/cube_angle.toml"),
    figure("cube_crease30.png", "scenes/gallery/cube_crease30.toml"),
    figure("spot_average.png", "scenes/gallery/spot_average.toml"),
    figure("spot_area.png", "scenes/gallery/spot_area.toml"),
    figure("spot_angle.png", "scenes/gallery/spot_angle.toml"),
    figure("spot_crease30.png", "scenes/gallery/spot_crease30.toml"),
    figure(
        "spot_closeup_average.png",
        "scenes/gallery/spot_closeup_average.toml",
    ),
    figure(
        "spot_closeup_angle.png",
        "scenes/gallery/spot_closeup_angle.toml",
    ),
    // docs/gouraud-vs-phong.md
    exact(
        "sphere_s64_gouraud.png",
        "scenes/gallery/sphere_s64_gouraud.toml",
    ),
    exact(
        "sphere_s64_phong.png",
        "scenes/gallery/sphere_s64_phong.toml",
    ),
    // docs/comparison.md
    figure("torus_gouraud.png", "scenes/gallery/torus_gouraud.toml"),
    figure("torus_phong.png", "scenes/gallery/torus_phong.toml"),
    // docs/toon.md
    sized("toon.png", "scenes/toon.toml", 256, 128),
    figure("toon_sphere.png", "scenes/gallery/toon_sphere.toml"),
    figure(
        "toon_sphere_no_outline.png",
        "scenes/gallery/toon_sphere_no_outline.toml",
    ),
];

/// Loads every figure's scene from the checkout at `root` and pairs it with `out/<image>`, with
/// the figure's size and samples per pixel. The scenes' warnings (the notes' parameter tips) are
/// kept in each scene.
pub fn jobs(root: &Path, out: &Path) -> Result<Vec<(Scene, PathBuf)>, SceneError> {
    FIGURES
        .iter()
        .map(|figure| {
            let mut scene = Scene::load(root.join(figure.scene))?;
            // The PNG's `Scene` text chunk names the scene as the list does, wherever `root` is.
            scene.path = Some(PathBuf::from(figure.scene));
            if let Some((width, height)) = figure.size {
                scene.override_with(None, Some(width), Some(height));
            }
            scene.image.msaa = figure.msaa;
            if figure.vertex_stage.is_some() {
                scene.override_with(Some(ShadingMethod::Phong), None, None);
            }
            Ok((scene, out.join(figure.image)))
        })
        .collect()
}

/// Why the gallery could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GalleryError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Batch(#[from] BatchError),
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error(transparent)]
    Shader(#[from] UserShaderError),
    #[error(transparent)]
    Write(#[from] ImageIoError),
    #[error(transparent)]
    Figure(#[from] FigureError),
}

/// What [`render`] made.
#[derive(Clone, Debug, Default)]
#[non_exhaustive]
pub struct GalleryStats {
    /// Pictures rendered from scenes.
    pub rendered: usize,
    /// Figures drawn (diagrams, charts, differences).
    pub drawn: usize,
    /// The rendered scenes' warnings (the notes' parameter tips), one line each.
    pub warnings: Vec<String>,
    pub elapsed: std::time::Duration,
    /// Every file written, in the order written.
    pub written: Vec<PathBuf>,
}

/// Renders the figures of [`FIGURES`] that are `shard`'s from the checkout at `root` into `out`
/// (which must exist), one while the previous is encoded, then draws its figures of
/// [`figures::DRAWN`] (item k of the two lists, one after the other, is shard k mod N's); the
/// PNGs are compressed hardest (they are committed). A difference figure's shard also renders
/// the two pictures it is made from, so that every shard stands alone. The scenes' warnings are
/// returned with the stats; `progress(done, total)` after each picture.
pub fn render(
    renderer: &mut Renderer,
    root: &Path,
    out: &Path,
    shard: Shard,
    mut progress: impl FnMut(usize, usize),
) -> Result<GalleryStats, GalleryError> {
    let started = std::time::Instant::now();
    let drawn: Vec<&figures::Drawn> = figures::DRAWN
        .iter()
        .enumerate()
        .filter(|(k, _)| shard.takes(FIGURES.len() + k))
        .map(|(_, d)| d)
        .collect();
    // The rendered pictures this shard needs: its own, and the inputs of its differences.
    let inputs: Vec<&str> = drawn
        .iter()
        .filter_map(|d| match d.source {
            figures::Source::Difference { first, second, .. } => Some([first, second]),
            _ => None,
        })
        .flatten()
        .collect();
    let wanted: Vec<bool> = FIGURES
        .iter()
        .enumerate()
        .map(|(k, f)| shard.takes(k) || inputs.contains(&f.image))
        .collect();
    let total = wanted.iter().filter(|&&w| w).count() + drawn.len();
    let jobs = jobs(root, out)?;
    let mut warnings = Vec::new();
    let (plain, staged): (Vec<_>, Vec<_>) = FIGURES
        .iter()
        .zip(jobs)
        .zip(&wanted)
        .filter(|(_, wanted)| **wanted)
        .map(|(job, _)| job)
        .partition(|(figure, _)| figure.vertex_stage.is_none());
    let plain: Vec<crate::batch::Job> = plain
        .into_iter()
        .map(|(_, (scene, path))| crate::batch::Job::new(scene, path))
        .collect();
    let mut written = Vec::new();
    for job in &plain {
        warnings.extend(job.scene.warnings.iter().cloned());
        written.push(job.path.clone());
    }
    let batch = crate::batch::render_all(renderer, &plain, PngCompression::Best, |done, _| {
        progress(done, total)
    })?;
    let mut done = batch.frames;
    for (figure, (scene, path)) in staged {
        let Some(stage) = figure.vertex_stage else {
            continue;
        };
        warnings.extend(scene.warnings.iter().cloned());
        let shader = UserShader::compile(&root.join(stage), ShaderStage::Vertex)?;
        let stages = StageOverrides::new(ShadingMethod::Phong, Some(&shader), None)?;
        let options = RenderOptions::new(TargetFormat::Srgb8).with_user_stages(Some(stages));
        let frame = renderer.render_frame(&scene, options)?;
        let Rendered::Srgb8(image) = frame.color else {
            unreachable!("an sRGB target reads back bytes");
        };
        let label = format!("{} with {stage}", figure.scene);
        write_png_with(
            &path,
            &image,
            &png_text(renderer, &label),
            PngCompression::Best,
        )?;
        written.push(path);
        done += 1;
        progress(done, total);
    }
    for figure in &drawn {
        figures::write(figure, root, out)?;
        written.push(out.join(figure.image));
        done += 1;
        progress(done, total);
    }
    Ok(GalleryStats {
        rendered: done - drawn.len(),
        drawn: drawn.len(),
        warnings,
        elapsed: started.elapsed(),
        written,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_pngs_and_the_scenes_exist() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut names = std::collections::BTreeSet::new();
        for figure in FIGURES {
            assert!(names.insert(figure.image), "{} twice", figure.image);
            assert!(figure.image.ends_with(".png"), "{}", figure.image);
            assert!(!figure.image.contains('/'), "{}", figure.image);
            assert!(root.join(figure.scene).is_file(), "{}", figure.scene);
            assert!(matches!(figure.msaa, 1 | 4), "{}", figure.image);
            if let Some(stage) = figure.vertex_stage {
                assert!(root.join(stage).is_file(), "{stage}");
            }
        }
        for drawn in figures::DRAWN {
            assert!(names.insert(drawn.image), "{} twice", drawn.image);
            assert!(
                drawn.image.ends_with(".png") || drawn.image.ends_with(".svg"),
                "{}",
                drawn.image
            );
        }
    }
}
