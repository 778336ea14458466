//! The graded exercises, one per topic of the notes (docs/exercises.md), and an instructor's own
//! exercise read from a folder.
//!
//! An exercise is a stage the student writes (the fragment or the vertex stage of the phong or
//! gouraud pipeline), its grading scenes, and what the student's render is compared with: vkshade's
//! own stages of that pipeline (`fragment_lit.frag`, `vertex_lit.vert`: the uber shader, every
//! effect on), or a **reference solution** in GLSL that takes the student's place in the same
//! pipeline and renders the same scenes. Everything else — the tolerance, the figures, the
//! difference images — is [`grade_against`](super::grade_against)'s, the same for every exercise.
//!
//! A built-in exercise's scenes and reference are files of the repository embedded into the
//! binary (`scenes/grade/` and `scenes/grade/EXERCISE/`); an instructor's is a folder laid out the
//! same way ([`Exercise::from_folder`]): its `*.toml` scenes, and optionally `reference.frag`
//! and/or `reference.vert`.
//!
//! Each new exercise has known mistakes (`scenes/grade/EXERCISE/mistakes/`): a failing scene is
//! rendered with each, and one that renders the student's image names the mistake
//! ([`Exercise::grade`]). The hints of [`super::hints::hint`] read the per-term images of vkshade's
//! Phong model. They name a
//! mistake only where the reference *is* that model: against a reference solution (toon steps,
//! face normals, a course's own shader) their patterns would describe the wrong shading, so a
//! failure there gets no hint, and the scene's description says what it tests.

use std::path::{Path, PathBuf};

use crate::gpu::shaders::ShaderStage;
use crate::render::Renderer;
use crate::shading::ShadingMethod;
use crate::user_shader::{StageOverrides, StudentPipeline, UserShader, UserShaderError};

use super::{GradeError, GradeScene, Reference, SceneGrade};

/// A built-in exercise's scene or reference: (file name, text).
type Embedded = (&'static str, &'static str);

macro_rules! embedded {
    ($dir:literal: $($file:literal),+ $(,)?) => {
        &[$(($file, include_str!(concat!("../../scenes/grade/", $dir, $file)))),+]
    };
}

/// The flat exercise's scenes: coarse closed meshes whose faces the student's normals must show.
/// Each exercise's known mistakes: one wrong shader per classic mistake, its first line
/// `// WRONG: what is wrong`.
const FLAT_MISTAKES: &[Embedded] = embedded!("flat/mistakes/": "smooth_normal.frag", "away_from_the_eye.frag",
    "not_normalized.frag", "through_the_normal_matrix.frag", "window_space.frag",
    "normal_derivatives.frag");
const TWO_SIDED_MISTAKES: &[Embedded] = embedded!("two_sided/mistakes/": "no_flip.frag", "every_object.frag",
    "front_faces_flipped.frag", "abs_n_dot_l.frag", "diffuse_only.frag");
const SPOT_MISTAKES: &[Embedded] = embedded!("spot/mistakes/": "f_ang_one.frag", "smoothstep_edge.frag",
    "no_exponent.frag", "no_cutoff.frag", "plus_l.frag", "edge_reversed.frag",
    "angles_as_cosines.frag");
const TOON_MISTAKES: &[Embedded] = embedded!("toon/mistakes/": "dark_tone_only.frag", "rgb_average.frag",
    "diffuse_step_first.frag", "strongest_light.frag", "no_attenuation.frag",
    "thresholds_swapped.frag", "unclamped_n_dot_l.frag", "phong_colour.frag");

const FLAT_SCENES: &[Embedded] =
    embedded!("flat/": "faceted.toml", "point_light.toml", "stretched.toml");
const TWO_SIDED_SCENES: &[Embedded] = embedded!("two_sided/": "sheets.toml", "one_sided.toml");
const SPOT_SCENES: &[Embedded] =
    embedded!("spot/": "soft_edge.toml", "hard_edge.toml", "narrow.toml");
const TOON_SCENES: &[Embedded] = embedded!("toon/": "two_lights.toml", "attenuated.toml");

/// The built-in exercises, in the order of the notes.
pub const BUILTIN: &[Builtin] = &[
    Builtin {
        name: "flat",
        topic: "flat shading: the triangle's face normal in the fragment stage, from dFdx/dFdy of the view-space position",
        pipeline: StudentPipeline::Phong,
        stage: ShaderStage::Fragment,
        template: "docs/templates/flat.frag",
        scenes: FLAT_SCENES,
        reference: Some((
            "flat/reference.frag",
            include_str!("../../scenes/grade/flat/reference.frag"),
        )),
        mistakes: FLAT_MISTAKES,
    },
    Builtin {
        name: "phong",
        topic: "Phong shading: the whole lighting equation at each fragment",
        pipeline: StudentPipeline::Phong,
        stage: ShaderStage::Fragment,
        template: "docs/student-template.frag",
        scenes: super::BUILTIN_SCENES,
        reference: None,
        mistakes: &[],
    },
    Builtin {
        name: "gouraud",
        topic: "Gouraud shading: the lighting equation at each vertex, the shades interpolated",
        pipeline: StudentPipeline::Gouraud,
        stage: ShaderStage::Vertex,
        template: "docs/student-template.vert",
        scenes: super::BUILTIN_SCENES,
        reference: None,
        mistakes: &[],
    },
    Builtin {
        name: "two-sided",
        topic: "two-sided lighting: a back face of a two-sided object lit with −N, of a one-sided one with N",
        pipeline: StudentPipeline::Phong,
        stage: ShaderStage::Fragment,
        template: "docs/templates/two_sided.frag",
        scenes: TWO_SIDED_SCENES,
        reference: None,
        mistakes: TWO_SIDED_MISTAKES,
    },
    Builtin {
        name: "spot",
        topic: "spot lights: the angular attenuation f_ang, its cut-off, exponent and soft edge",
        pipeline: StudentPipeline::Phong,
        stage: ShaderStage::Fragment,
        template: "docs/templates/spot.frag",
        scenes: SPOT_SCENES,
        reference: None,
        mistakes: SPOT_MISTAKES,
    },
    Builtin {
        name: "toon",
        topic: "toon shading: N·L and the highlight quantized into two tones and a highlight colour",
        pipeline: StudentPipeline::Phong,
        stage: ShaderStage::Fragment,
        template: "docs/templates/toon.frag",
        scenes: TOON_SCENES,
        // vkshade's own toon shader is the reference: it reads the phong pipeline's varyings.
        reference: Some(("toon.frag", include_str!("../../shaders/toon.frag"))),
        mistakes: TOON_MISTAKES,
    },
];

/// A built-in exercise (see [`BUILTIN`]).
#[derive(Debug)]
#[non_exhaustive]
pub struct Builtin {
    /// What `grade --exercise NAME` names.
    pub name: &'static str,
    /// The topic of the notes it grades, in a line.
    pub topic: &'static str,
    /// The pipeline the student's stage goes into.
    pub pipeline: StudentPipeline,
    /// The stage the student writes.
    pub stage: ShaderStage,
    /// The file the student starts from (relative to the repository).
    pub template: &'static str,
    scenes: &'static [Embedded],
    /// A reference solution (its name and GLSL) in place of vkshade's own stages.
    reference: Option<Embedded>,
    /// The known mistakes, each a wrong stage (see [`Exercise::grade`]).
    mistakes: &'static [Embedded],
}

impl Builtin {
    /// The built-in exercise called `name`.
    pub fn named(name: &str) -> Option<&'static Builtin> {
        BUILTIN.iter().find(|e| e.name == name)
    }

    /// The exercise, its scenes parsed and its reference compiled.
    pub fn load(&self) -> Result<Exercise, UserShaderError> {
        let scenes = self
            .scenes
            .iter()
            .map(|(file, text)| {
                let scene = crate::scene::Scene::from_toml(text, file)
                    .expect("the built-in grading scenes are valid");
                super::grade_scene(file, text, scene)
            })
            .collect();
        let reference = match self.reference {
            None => None,
            Some((name, text)) => {
                let shader = UserShader::compile_source(name, text, self.stage)?;
                Some(reference_stages(self.pipeline, self.stage, &shader)?)
            }
        };
        let mistakes = self
            .mistakes
            .iter()
            .map(|(name, text)| {
                let shader = UserShader::compile_source(name, text, self.stage)?;
                Ok(Mistake {
                    what: what_is_wrong(text),
                    stages: reference_stages(self.pipeline, self.stage, &shader)?,
                })
            })
            .collect::<Result<_, UserShaderError>>()?;
        Ok(Exercise {
            scenes,
            reference,
            mistakes,
        })
    }
}

/// The first line of a known mistake, without its `// WRONG: `.
fn what_is_wrong(text: &str) -> String {
    let first = text.lines().next().unwrap_or_default();
    first
        .strip_prefix("// WRONG: ")
        .unwrap_or(first)
        .trim()
        .trim_end_matches('.')
        .to_string()
}

/// A known mistake of an exercise: what is wrong, and the wrong stage.
#[derive(Debug)]
struct Mistake {
    what: String,
    stages: StageOverrides,
}

fn reference_stages(
    pipeline: StudentPipeline,
    stage: ShaderStage,
    shader: &UserShader,
) -> Result<StageOverrides, UserShaderError> {
    match stage {
        ShaderStage::Vertex => StageOverrides::new(pipeline.method(), Some(shader), None),
        _ => StageOverrides::new(pipeline.method(), None, Some(shader)),
    }
}

/// An exercise ready to grade: its scenes, and the reference solution's stages if it has one
/// (`None`: vkshade's own stages of the student's pipeline).
#[derive(Debug)]
#[non_exhaustive]
pub struct Exercise {
    pub scenes: Vec<GradeScene>,
    pub reference: Option<StageOverrides>,
    mistakes: Vec<Mistake>,
}

/// Why an instructor's folder cannot be graded with.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FolderError {
    #[error(transparent)]
    Scenes(#[from] GradeError),
    #[error(transparent)]
    Shader(#[from] UserShaderError),
}

/// The sub-folder of an instructor's folder that holds its known mistakes (`*.frag`, `*.vert`).
pub const MISTAKES: &str = "mistakes";

/// The known mistakes of an instructor's folder: every `*.frag` and `*.vert` of `dir` (none when
/// there is no such folder), in name order; what each gets wrong is its first line after
/// `// WRONG: `, else its file name.
fn folder_mistakes(dir: &Path, pipeline: StudentPipeline) -> Result<Vec<Mistake>, FolderError> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(Vec::new());
    };
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "frag" || e == "vert"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|path| {
            let stage = match path.extension().is_some_and(|e| e == "vert") {
                true => ShaderStage::Vertex,
                false => ShaderStage::Fragment,
            };
            let shader = UserShader::compile(path, stage)?;
            let text = crate::files::read_to_string(path, crate::files::GLSL).unwrap_or_default();
            let what = match text.starts_with("// WRONG: ") {
                true => what_is_wrong(&text),
                false => path
                    .file_name()
                    .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
            };
            Ok(Mistake {
                what,
                stages: reference_stages(pipeline, stage, &shader)?,
            })
        })
        .collect()
}

/// The names of an instructor's reference stages in a folder of scenes.
pub const REFERENCE_FRAGMENT: &str = "reference.frag";
pub const REFERENCE_VERTEX: &str = "reference.vert";

impl Exercise {
    /// An instructor's exercise: the `*.toml` scenes of `dir` ([`super::scenes_in`]) and, if
    /// the folder has them, `reference.frag` and/or `reference.vert`, compiled like a student's
    /// stages (includes beside them first) for `pipeline`: the student's renders are compared
    /// with the reference's, in the same pipeline. Without either file the reference is
    /// vkshade's own stages of `pipeline`.
    pub fn from_folder(dir: &Path, pipeline: StudentPipeline) -> Result<Exercise, FolderError> {
        let scenes = super::scenes_in(dir)?;
        let existing = |name: &str| -> Option<PathBuf> {
            let path = dir.join(name);
            path.exists().then_some(path)
        };
        let vertex = existing(REFERENCE_VERTEX)
            .map(|p| UserShader::compile(&p, ShaderStage::Vertex))
            .transpose()?;
        let fragment = existing(REFERENCE_FRAGMENT)
            .map(|p| UserShader::compile(&p, ShaderStage::Fragment))
            .transpose()?;
        let reference = if vertex.is_none() && fragment.is_none() {
            None
        } else {
            Some(StageOverrides::new(
                pipeline.method(),
                vertex.as_ref(),
                fragment.as_ref(),
            )?)
        };
        let mistakes = folder_mistakes(&dir.join(MISTAKES), pipeline)?;
        Ok(Exercise {
            scenes,
            reference,
            mistakes,
        })
    }

    /// What `scene` is graded against: the reference solution's render, or vkshade's.
    pub fn reference(
        &self,
        renderer: &mut Renderer,
        scene: &GradeScene,
        method: ShadingMethod,
    ) -> Result<Reference, GradeError> {
        match self.reference {
            None => Reference::new(renderer, scene, method),
            Some(stages) => {
                Reference::rendered(renderer, scene, method, Reference::student_options(stages))
            }
        }
    }

    /// Grades `stages` on `scene` against this exercise's reference ([`super::grade_against`]).
    /// A failing render that one of the exercise's known mistakes renders too (within the
    /// grading tolerance) gets that mistake as its hint: the evidence is the image itself.
    /// Otherwise, against a reference solution, a failure gets no hint (see the module's comment).
    pub fn grade(
        &self,
        renderer: &mut Renderer,
        scene: &GradeScene,
        stages: StageOverrides,
    ) -> Result<SceneGrade, GradeError> {
        let mut reference = self.reference(renderer, scene, stages.method)?;
        let mut grade = super::grade_against(renderer, scene, &mut reference, stages)?;
        if grade.passed {
            return Ok(grade);
        }
        let known = self.known_mistakes(renderer, &reference, &grade.actual)?;
        match known.as_slice() {
            [] if self.reference.is_some() => grade.hint = None,
            [] => {}
            [what] => {
                grade.hint = Some(super::Hint::known_mistake(format!(
                    "yours renders as a known mistake does: {what}"
                )))
            }
            several => {
                grade.hint = Some(super::Hint::known_mistake(format!(
                    "yours renders as each of these known mistakes does (this scene cannot tell them apart): {}",
                    several.join("; or: ")
                )))
            }
        }
        Ok(grade)
    }

    /// The known mistakes whose render of `reference`'s scene is `actual` within the grading
    /// tolerance.
    fn known_mistakes(
        &self,
        renderer: &mut Renderer,
        reference: &Reference,
        actual: &crate::image::FloatImage,
    ) -> Result<Vec<&str>, GradeError> {
        let mut known = Vec::new();
        for mistake in &self.mistakes {
            if mistake.stages.method != reference.method {
                continue;
            }
            let options = Reference::student_options(mistake.stages);
            let image = super::float(renderer.render_frame(&reference.scene, options)?);
            let same = crate::image::compare::compare(
                &image,
                actual,
                crate::image::compare::Units::Linear,
                &super::tolerance(),
            )
            .is_ok_and(|c| c.passed());
            if same {
                known.push(mistake.what.as_str());
            }
        }
        Ok(known)
    }
}
