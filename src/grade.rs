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

use std::path::Path;

use crate::image::FloatImage;
use crate::image::compare::{self, Comparison, Tolerance, Units};
use crate::render::{RenderError, RenderOptions, Renderer, TargetFormat};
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
];

/// One grading scene.
#[derive(Clone, Debug)]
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
pub enum GradeError {
    #[error("{}: cannot read the folder: {message}", dir.display())]
    Folder {
        dir: std::path::PathBuf,
        message: String,
    },
    #[error("{}: no .toml scenes in the folder", .0.display())]
    NoScenes(std::path::PathBuf),
    #[error(transparent)]
    Scene(#[from] SceneError),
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
            let text = std::fs::read_to_string(path).unwrap_or_default();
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
pub struct SceneGrade {
    pub name: String,
    pub description: String,
    pub stats: Comparison,
    pub passed: bool,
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

/// Renders `scene` with vkshade's reference stages and with `stages`, every object shaded with
/// `stages.method`, and compares the two float images.
pub fn grade(
    renderer: &mut Renderer,
    scene: &GradeScene,
    stages: StageOverrides,
) -> Result<SceneGrade, RenderError> {
    let mut forced = scene.scene.clone();
    forced.override_with(Some(stages.method), None, None);
    let reference = RenderOptions::new(TargetFormat::Float32).with_all_effects(true);
    let student = reference.with_user_stages(Some(stages));
    let float = |frame: crate::render::Frame| match frame.color {
        crate::image::Rendered::Float(image) => image,
        crate::image::Rendered::Srgb8(_) => unreachable!("a float target reads back floats"),
    };
    let expected = float(renderer.render_frame(&forced, reference)?);
    let actual = float(renderer.render_frame(&forced, student)?);
    let stats = compare::compare(&expected, &actual, Units::Linear, &tolerance())
        .expect("both renders have the scene's size");
    let rgb = |p: [f32; 4]| [p[0], p[1], p[2]];
    Ok(SceneGrade {
        name: scene.name.clone(),
        description: scene.description.clone(),
        passed: stats.passed(),
        expected_at_worst: rgb(expected.at(stats.worst[0], stats.worst[1])),
        actual_at_worst: rgb(actual.at(stats.worst[0], stats.worst[1])),
        stats,
        expected,
        actual,
    })
}
