//! Grading a student's shader: a fixed set of scenes rendered with the student's stages and with
//! vkshade's reference stages of the same method, into float targets, and compared.
//!
//! The scenes (`scenes/grade/`, embedded into the binary) cover directional, point and spot
//! lights, radial and angular attenuation, ambient, emission, a coarse mesh whose interpolated
//! normals must be renormalized, and a light behind the surface. Every object is drawn with the
//! method the student's stages replace (phong or gouraud), the reference with the uber shader.
//!
//! A scene passes when the largest channel difference of any pixel is at most [`PASS_MAX_ABS`]
//! and the RMSE over all pixels and RGB channels at most [`PASS_RMSE`] (linear units). A correct
//! shader differs from the reference by float rounding only (measured: 0 to a few 1e-7); each
//! classic mistake costs at least a few 1e-2 somewhere in some scene.

pub mod class;
#[cfg(feature = "student-shaders")]
pub mod exercise;
pub mod hints;
pub mod normals;

use std::path::Path;

pub use class::{Submission, csv_cell, student_label, submissions_in};
pub use hints::{Concept, Hint, NotFinite};

use hints::grey;

use crate::image::FloatImage;
use crate::image::Srgb8Image;
use crate::image::compare::{self, Comparison, Tolerance, Units};
use crate::render::{AovImages, RenderError, RenderOptions, Renderer, TargetFormat};
use crate::scene::{Scene, SceneError};
use crate::user_shader::StageOverrides;

/// A scene passes when no channel of any pixel is further than this from the reference.
pub const PASS_MAX_ABS: f64 = 1e-3;
/// … and the RMSE over every pixel and RGB channel is at most this.
pub const PASS_RMSE: f64 = 1e-4;
/// Full scale of the difference heatmaps (white = this far off).
pub const HEATMAP_SCALE: f64 = 0.1;

/// The built-in grading scenes: (file name, TOML text).
pub const BUILTIN_SCENES: &[(&str, &str)] = &[
    (
        "directional.toml",
        include_str!("../scenes/grade/directional.toml"),
    ),
    (
        "coarse_point.toml",
        include_str!("../scenes/grade/coarse_point.toml"),
    ),
    ("spot.toml", include_str!("../scenes/grade/spot.toml")),
    (
        "backlight.toml",
        include_str!("../scenes/grade/backlight.toml"),
    ),
    ("blinn.toml", include_str!("../scenes/grade/blinn.toml")),
    (
        "two_sided.toml",
        include_str!("../scenes/grade/two_sided.toml"),
    ),
    (
        "squashed.toml",
        include_str!("../scenes/grade/squashed.toml"),
    ),
];

/// One grading scene.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct GradeScene {
    /// The file name without `.toml`.
    pub name: String,
    /// What the scene tests: its first line, `# grade: …`.
    pub description: String,
    pub scene: Scene,
}

fn grade_scene(file: &str, text: &str, scene: Scene) -> GradeScene {
    let description = text
        .lines()
        .next()
        .and_then(|l| l.trim().strip_prefix("# grade:"))
        .map(|d| d.trim().to_string())
        .unwrap_or_default();
    GradeScene {
        name: file.strip_suffix(".toml").unwrap_or(file).to_string(),
        description,
        scene,
    }
}

/// The built-in scenes, parsed.
pub fn builtin_scenes() -> Vec<GradeScene> {
    BUILTIN_SCENES
        .iter()
        .map(|(file, text)| {
            let scene =
                Scene::from_toml(text, file).expect("the built-in grading scenes are valid");
            grade_scene(file, text, scene)
        })
        .collect()
}

/// Why the scenes of a folder cannot be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GradeError {
    #[error("{}: cannot read the folder: {message}", crate::escape::path(dir))]
    Folder {
        dir: std::path::PathBuf,
        message: String,
    },
    #[error("{}: no .toml scenes in the folder", crate::escape::path(.0))]
    NoScenes(std::path::PathBuf),
    #[error("{}: no sub-folders (one per student) in the folder", .0.display())]
    NoSubmissions(std::path::PathBuf),
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A grading scene in which no object covers a pixel: any shader would pass it.
    #[error(
        "{}: no object of the scene covers a pixel ({why}): it grades nothing, and any shader would pass it",
        crate::escape::text(scene)
    )]
    NothingCovered { scene: String, why: &'static str },
    #[error(transparent)]
    Render(#[from] RenderError),
}

/// Every `*.toml` in `dir`, in name order.
pub fn scenes_in(dir: &Path) -> Result<Vec<GradeScene>, GradeError> {
    let folder_error = |e: std::io::Error| GradeError::Folder {
        dir: dir.to_path_buf(),
        message: e.to_string(),
    };
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .map_err(folder_error)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(GradeError::NoScenes(dir.to_path_buf()));
    }
    files
        .iter()
        .map(|path| {
            let scene = Scene::load(path)?;
            if scene.objects.is_empty() {
                return Err(GradeError::NothingCovered {
                    scene: path.display().to_string(),
                    why: "it has no objects",
                });
            }
            let text = crate::files::read_to_string(path, crate::files::SCENE).unwrap_or_default();
            let file = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            Ok(grade_scene(&file, &text, scene))
        })
        .collect()
}

/// The outcome of one scene.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct SceneGrade {
    pub name: String,
    pub description: String,
    pub stats: Comparison,
    pub passed: bool,
    /// For a failure: the likely mistake, named from the evidence of the error ([`hints::hint`]):
    /// a pattern's concept, or [`Concept::NoPattern`].
    pub hint: Option<Hint>,
    /// The NaN and infinite pixels of the student's image, if any.
    pub non_finite: Option<NotFinite>,
    /// The reference's and the student's pixel at the worst place.
    pub expected_at_worst: [f32; 3],
    pub actual_at_worst: [f32; 3],
    pub expected: FloatImage,
    pub actual: FloatImage,
}

/// The grading tolerance: no pixel over [`PASS_MAX_ABS`] and an RMSE of at most [`PASS_RMSE`].
pub fn tolerance() -> Tolerance {
    Tolerance::exact(PASS_MAX_ABS, PASS_RMSE)
}

/// What a scene's grading compares with: the scene with every object forced to one method, and
/// vkshade's own render of it. The same for every student of that method, so a class renders it
/// once ([`Reference::new`]) and grades each student against it ([`grade_against`]).
pub struct Reference {
    pub method: crate::shading::ShadingMethod,
    /// The scene, every object shaded with `method`.
    pub scene: Scene,
    pub expected: FloatImage,
    /// The reference's per-term images, rendered when a failure first needs a hint.
    terms: Option<AovImages>,
}

/// The options of the reference's renders: float, every effect on, lit forward as a student's
/// fragment stage is.
fn reference_options() -> RenderOptions {
    RenderOptions::new(TargetFormat::Float32)
        .with_all_effects(true)
        .with_lighting_pass(crate::render::LightingPass::Forward)
}

fn float(frame: crate::render::Frame) -> FloatImage {
    match frame.color {
        crate::image::Rendered::Float(image) => image,
        crate::image::Rendered::Srgb8(_) => unreachable!("a float target reads back floats"),
    }
}

impl Reference {
    /// Renders `scene` with vkshade's reference stages of `method`. A scene in which no object
    /// covers a pixel is an error ([`GradeError::NothingCovered`]): the reference is rendered a
    /// second time over another background, and a pixel is covered where the two renders agree.
    pub fn new(
        renderer: &mut Renderer,
        scene: &GradeScene,
        method: crate::shading::ShadingMethod,
    ) -> Result<Reference, GradeError> {
        Self::rendered(renderer, scene, method, reference_options())
    }

    /// [`Reference::new`] rendered with `options` (a reference solution's stages: see
    /// [`exercise`]).
    fn rendered(
        renderer: &mut Renderer,
        scene: &GradeScene,
        method: crate::shading::ShadingMethod,
        options: RenderOptions,
    ) -> Result<Reference, GradeError> {
        let mut forced = scene.scene.clone();
        forced.override_with(Some(method), None, None);
        let expected = float(renderer.render_frame(&forced, options)?);
        let mut probe = forced.clone();
        probe.image.background = forced
            .image
            .background
            .map(|c| if c < 0.5 { 1.0 } else { 0.0 });
        let other_background = float(renderer.render_frame(&probe, options)?);
        let covered = expected
            .pixels
            .iter()
            .zip(&other_background.pixels)
            .any(|(a, b)| a[..3] == b[..3]);
        if !covered {
            return Err(GradeError::NothingCovered {
                scene: scene.name.clone(),
                why: "the reference shows the background everywhere",
            });
        }
        Ok(Reference {
            method,
            scene: forced,
            expected,
            terms: None,
        })
    }

    /// The options of the student's render of this reference's scene.
    pub fn student_options(stages: StageOverrides) -> RenderOptions {
        reference_options().with_user_stages(Some(stages))
    }
}

/// Renders `scene` with vkshade's reference stages and with `stages`, every object shaded with
/// `stages.method`, and compares the two float images (see [`Reference::new`] and
/// [`grade_against`]).
pub fn grade(
    renderer: &mut Renderer,
    scene: &GradeScene,
    stages: StageOverrides,
) -> Result<SceneGrade, GradeError> {
    let mut reference = Reference::new(renderer, scene, stages.method)?;
    grade_against(renderer, scene, &mut reference, stages)
}

/// Renders `reference`'s scene with `stages` (of the reference's method) and compares it with
/// the reference's image; a failure's hint reads the reference's per-term images, rendered at the
/// first failure and kept.
pub fn grade_against(
    renderer: &mut Renderer,
    scene: &GradeScene,
    reference: &mut Reference,
    stages: StageOverrides,
) -> Result<SceneGrade, GradeError> {
    debug_assert_eq!(stages.method, reference.method);
    let expected = &reference.expected;
    let actual =
        float(renderer.render_frame(&reference.scene, Reference::student_options(stages))?);
    let stats = compare::compare(expected, &actual, Units::Linear, &tolerance())
        .expect("both renders have the scene's size");
    let passed = stats.passed();
    // The reference's terms, position and normal at every pixel show what the error follows;
    // the student's render over another background shows which pixels it covers.
    let hint = if passed {
        None
    } else {
        if reference.terms.is_none() {
            let with_terms = reference_options().with_aovs(true);
            reference.terms = renderer.render_frame(&reference.scene, with_terms)?.aovs;
        }
        let mut probe = reference.scene.clone();
        probe.image.background = probe
            .image
            .background
            .map(|c| if c < 0.5 { 1.0 } else { 0.0 });
        let other_background =
            float(renderer.render_frame(&probe, Reference::student_options(stages))?);
        let covered: Vec<bool> = actual
            .pixels
            .iter()
            .zip(&other_background.pixels)
            .map(|(a, b)| {
                let not_finite = |p: &[f32; 4]| p[..3].iter().any(|c| !c.is_finite());
                a[..3] == b[..3] || (not_finite(a) && not_finite(b))
            })
            .collect();
        reference
            .terms
            .as_ref()
            .map(|terms| hints::hint(expected, &actual, terms, &reference.scene, Some(&covered)))
    };
    let rgb = |p: [f32; 4]| [p[0], p[1], p[2]];
    Ok(SceneGrade {
        name: scene.name.clone(),
        description: scene.description.clone(),
        passed,
        hint,
        non_finite: NotFinite::of(&actual),
        expected_at_worst: rgb(expected.at(stats.worst[0], stats.worst[1])),
        actual_at_worst: rgb(actual.at(stats.worst[0], stats.worst[1])),
        stats,
        expected: expected.clone(),
        actual,
    })
}

/// Where the reference is brighter and where yours is, in two colours: blue where the reference
/// is brighter (yours too dark), orange where yours is brighter, black where they agree; the
/// colour's strength is |d| / `full_scale` (d the mean of the RGB channels' differences), so the
/// sign of an error shows as well as its place. The sizes must match (as [`grade`] makes them).
pub fn signed_difference(
    expected: &FloatImage,
    actual: &FloatImage,
    full_scale: f64,
) -> Srgb8Image {
    const YOURS_BRIGHTER: [f64; 3] = [1.0, 0.55, 0.1];
    const REFERENCE_BRIGHTER: [f64; 3] = [0.15, 0.55, 1.0];
    let pixels = expected
        .pixels
        .iter()
        .zip(&actual.pixels)
        .map(|(e, a)| {
            let d = grey(*a) - grey(*e);
            let t = if d.is_nan() {
                1.0
            } else {
                (d.abs() / full_scale).clamp(0.0, 1.0)
            };
            let colour = if d >= 0.0 || d.is_nan() {
                YOURS_BRIGHTER
            } else {
                REFERENCE_BRIGHTER
            };
            let c = |k: usize| (255.0 * crate::image::srgb_encode(colour[k] * t)).round() as u8;
            [c(0), c(1), c(2), 255]
        })
        .collect();
    Srgb8Image {
        width: expected.width,
        height: expected.height,
        pixels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The side of the test images (shared with `hints`' tests).
    pub(super) const SIZE: u32 = 32;

    /// A `SIZE` × `SIZE` image of `f` over (u, v) ∈ [−1, 1]², at pixel centres.
    pub(super) fn image(f: impl Fn(f64, f64) -> [f32; 4]) -> FloatImage {
        let pixels = (0..SIZE * SIZE)
            .map(|i| {
                let (x, y) = (i % SIZE, i / SIZE);
                let u = (f64::from(x) + 0.5) / f64::from(SIZE) * 2.0 - 1.0;
                let v = (f64::from(y) + 0.5) / f64::from(SIZE) * 2.0 - 1.0;
                f(u, v)
            })
            .collect();
        FloatImage {
            width: SIZE,
            height: SIZE,
            pixels,
        }
    }

    fn grey_image(f: impl Fn(f64, f64) -> f64) -> FloatImage {
        image(|u, v| {
            let g = f(u, v) as f32;
            [g, g, g, 1.0]
        })
    }

    #[test]
    fn the_signed_difference_has_one_colour_per_sign() {
        let expected = grey_image(|_, _| 0.5);
        let actual = grey_image(|u, _| 0.5 + 0.1 * u.signum());
        let signed = signed_difference(&expected, &actual, 0.1);
        let left = signed.at(0, 0);
        let right = signed.at(SIZE - 1, 0);
        assert!(left[2] > left[0], "reference brighter: blue {left:?}");
        assert!(right[0] > right[2], "yours brighter: orange {right:?}");
        let same = signed_difference(&expected, &expected, 0.1);
        assert!(same.pixels.iter().all(|p| p[..3] == [0, 0, 0]));
    }
}
