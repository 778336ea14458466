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
//! The hints of [`super::hint`] read the per-term images of vkshade's Phong model. They name a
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
    },
    Builtin {
        name: "phong",
        topic: "Phong shading: the whole lighting equation at each fragment",
        pipeline: StudentPipeline::Phong,
        stage: ShaderStage::Fragment,
        template: "docs/student-template.frag",
        scenes: super::BUILTIN_SCENES,
        reference: None,
    },
    Builtin {
        name: "gouraud",
        topic: "Gouraud shading: the lighting equation at each vertex, the shades interpolated",
        pipeline: StudentPipeline::Gouraud,
        stage: ShaderStage::Vertex,
        template: "docs/student-template.vert",
        scenes: super::BUILTIN_SCENES,
        reference: None,
    },
    Builtin {
        name: "two-sided",
        topic: "two-sided lighting: a back face of a two-sided object lit with −N, of a one-sided one with N",
        pipeline: StudentPipeline::Phong,
        stage: ShaderStage::Fragment,
        template: "docs/templates/two_sided.frag",
        scenes: TWO_SIDED_SCENES,
        reference: None,
    },
    Builtin {
        name: "spot",
        topic: "spot lights: the angular attenuation f_ang, its cut-off, exponent and soft edge",
        pipeline: StudentPipeline::Phong,
        stage: ShaderStage::Fragment,
        template: "docs/templates/spot.frag",
        scenes: SPOT_SCENES,
        reference: None,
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
        Ok(Exercise { scenes, reference })
    }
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
        Ok(Exercise { scenes, reference })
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

    /// Grades `stages` on `scene` against this exercise's reference ([`super::grade_against`]);
    /// against a reference solution a failure gets no hint (see the module's comment).
    pub fn grade(
        &self,
        renderer: &mut Renderer,
        scene: &GradeScene,
        stages: StageOverrides,
    ) -> Result<SceneGrade, GradeError> {
        let mut reference = self.reference(renderer, scene, stages.method)?;
        let mut grade = super::grade_against(renderer, scene, &mut reference, stages)?;
        if self.reference.is_some() {
            grade.hint = None;
        }
        Ok(grade)
    }
}
