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
pub mod normals;

use std::path::Path;

pub use class::{Submission, csv_cell, student_label, submissions_in};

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
    /// For a failure: the likely mistake, named from the pattern of the error ([`hint`]).
    pub hint: Option<String>,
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
    // The reference's terms, position and normal at every pixel show what the error follows.
    let hint = if passed {
        None
    } else {
        if reference.terms.is_none() {
            let with_terms = reference_options().with_aovs(true);
            reference.terms = renderer.render_frame(&reference.scene, with_terms)?.aovs;
        }
        reference
            .terms
            .as_ref()
            .and_then(|terms| self::hint(expected, &actual, terms, &reference.scene))
    };
    let rgb = |p: [f32; 4]| [p[0], p[1], p[2]];
    Ok(SceneGrade {
        name: scene.name.clone(),
        description: scene.description.clone(),
        passed,
        hint,
        expected_at_worst: rgb(expected.at(stats.worst[0], stats.worst[1])),
        actual_at_worst: rgb(actual.at(stats.worst[0], stats.worst[1])),
        stats,
        expected: expected.clone(),
        actual,
    })
}

/// The mean of the RGB channels.
fn grey(p: [f32; 4]) -> f64 {
    (f64::from(p[0]) + f64::from(p[1]) + f64::from(p[2])) / 3.0
}

/// The likely mistake behind a failing scene, from where and how the student's image differs
/// from the reference's (`expected`), read against the reference's own terms and geometry at each
/// pixel (`terms`, the per-term images) and the scene's objects and lights: one sentence, or
/// `None` when no known pattern fits. The patterns are tried most specific first (`ErrorPattern::patterns`).
pub fn hint(
    expected: &FloatImage,
    actual: &FloatImage,
    terms: &AovImages,
    scene: &Scene,
) -> Option<String> {
    let error = ErrorPattern::new(expected, actual, terms, scene)?;
    ErrorPattern::patterns()
        .iter()
        .find_map(|pattern| pattern(&error))
}

/// The error of one failing scene, pixel by pixel, over the pixels a surface covers.
struct ErrorPattern<'a> {
    expected: &'a FloatImage,
    actual: &'a FloatImage,
    terms: &'a AovImages,
    scene: &'a Scene,
    /// The covered pixels' indices.
    covered: Vec<usize>,
    /// d = yours − reference (the mean of the RGB channels) at each covered pixel.
    d: Vec<f64>,
    /// Σ d².
    energy: f64,
}

impl<'a> ErrorPattern<'a> {
    /// The patterns, most specific first; each names the likely mistake if the error fits it.
    fn patterns() -> [fn(&Self) -> Option<String>; 13] {
        [
            Self::not_finite,
            Self::unlit_where_lit,
            Self::ambient_missing,
            Self::constant_offset,
            Self::spot_edge,
            Self::stretched_objects_only,
            Self::blinn_objects_only,
            Self::shorter_normal,
            Self::specular_missing,
            Self::highlight,
            Self::toward_the_silhouette,
            Self::constant_factor,
            Self::wrong_everywhere,
        ]
    }

    fn new(
        expected: &'a FloatImage,
        actual: &'a FloatImage,
        terms: &'a AovImages,
        scene: &'a Scene,
    ) -> Option<Self> {
        let covered: Vec<usize> = (0..expected.pixels.len())
            .filter(|&i| terms.position.pixels[i][3] > 0.0)
            .collect();
        let d: Vec<f64> = covered
            .iter()
            .map(|&i| grey(actual.pixels[i]) - grey(expected.pixels[i]))
            .collect();
        let energy: f64 = d.iter().map(|x| x * x).sum();
        (!covered.is_empty() && energy > 0.0).then_some(ErrorPattern {
            expected,
            actual,
            terms,
            scene,
            covered,
            d,
            energy,
        })
    }

    /// The share of the error's energy at the covered pixels (by position in `covered`) that
    /// `select` picks.
    fn share(&self, select: impl Fn(usize, f64) -> bool) -> f64 {
        let picked: f64 = (0..self.covered.len())
            .filter(|&k| select(k, self.d[k]))
            .map(|k| self.d[k] * self.d[k])
            .sum();
        picked / self.energy
    }

    fn unlit(&self, i: usize) -> f64 {
        grey(self.terms.ambient.pixels[i]) + grey(self.terms.emission.pixels[i])
    }

    /// Values that are not finite, or far brighter than the reference anywhere.
    fn not_finite(&self) -> Option<String> {
        let peak_reference = self
            .covered
            .iter()
            .map(|&i| grey(self.expected.pixels[i]))
            .fold(0.0, f64::max);
        let peak = self
            .covered
            .iter()
            .map(|&i| grey(self.actual.pixels[i]))
            .fold(
                0.0,
                |m: f64, v| if v.is_nan() { f64::INFINITY } else { m.max(v) },
            );
        (!peak.is_finite() || peak > 100.0 * peak_reference.max(1.0)).then(|| {
            format!(
                "yours reaches {peak:.3e} where the reference stays below {peak_reference:.2}: a vector that must be unit length is not (normalize the normal, L, V and H), or something is divided by zero"
            )
        })
    }

    /// Where the reference is lit, yours shows only the unlit terms: a back side lit with N.
    fn unlit_where_lit(&self) -> Option<String> {
        let wrong = |k: usize, d: f64| {
            let i = self.covered[k];
            d.abs() > 0.02 && grey(self.expected.pixels[i]) > self.unlit(i) + 0.02
        };
        let only_unlit = self.share(|k, d| {
            wrong(k, d)
                && grey(self.actual.pixels[self.covered[k]]) <= self.unlit(self.covered[k]) + 1e-3
        });
        let any_two_sided = self.scene.objects.iter().any(|o| o.two_sided);
        (any_two_sided && only_unlit >= 0.8 * self.share(wrong)).then(|| {
            "where the reference is lit, yours has no light at all (only k_a I_a, or black): on the back faces of a two-sided object the normal is −N (a fragment stage flips N where !gl_FrontFacing; Gouraud's vertex stage writes v_back_shade, the shade for −N)".into()
        }).filter(|_: &String| self.share(wrong) > 0.5)
    }

    /// d = −k_a I_a everywhere.
    fn ambient_missing(&self) -> Option<String> {
        let rest: f64 = self
            .covered
            .iter()
            .zip(&self.d)
            .map(|(&i, x)| {
                let r = x + grey(self.terms.ambient.pixels[i]);
                r * r
            })
            .sum();
        (rest <= 0.01 * self.energy).then(|| {
            "yours is darker by exactly k_a I_a everywhere: the ambient term (material.ka.rgb * frame.ambient.rgb) is missing".into()
        })
    }

    /// d nearly the same everywhere.
    fn constant_offset(&self) -> Option<String> {
        let n = self.d.len() as f64;
        let mean = self.d.iter().sum::<f64>() / n;
        let spread = (self.d.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n).sqrt();
        (spread <= 0.2 * mean.abs()).then(|| {
            format!(
                "yours differs by a nearly constant {mean:+.4} over the whole surface: a constant offset, so check the ambient term k_a I_a (and the emission I_emit)"
            )
        })
    }

    /// The error lies in a spot light's soft edge, between its inner angle and its cutoff.
    fn spot_edge(&self) -> Option<String> {
        let view = self.scene.camera.view();
        let spots: Vec<_> = self
            .scene
            .lights
            .iter()
            .map(|l| l.to_view(&view))
            .filter(|l| l.kind == crate::shading::LightKind::Spot && l.cos_inner > l.cos_cutoff)
            .collect();
        if spots.is_empty() {
            return None;
        }
        let in_edge = self.share(|k, _| {
            let p = self.terms.position.pixels[self.covered[k]];
            let p = glam::DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
            spots.iter().any(|s| {
                let cos_angle = (p - s.position).normalize_or_zero().dot(s.direction);
                cos_angle > s.cos_cutoff && cos_angle < s.cos_inner
            })
        });
        (in_edge >= 0.8).then(|| {
            "the error lies in the spot light's soft edge (between inner_deg and cutoff_deg): the edge is a linear ramp in cos θ, clamp((cos θ − cos cutoff) / (cos inner − cos cutoff), 0, 1), not smoothstep".into()
        })
    }

    /// The share of the error on the objects `pick` selects (by their index in the scene, which
    /// the per-term images record at each pixel), or `None` when it selects all or none.
    fn share_on_objects(&self, pick: impl Fn(&crate::scene::Object) -> bool) -> Option<f64> {
        let picked: Vec<bool> = self.scene.objects.iter().map(pick).collect();
        if !picked.iter().any(|p| *p) || picked.iter().all(|p| *p) {
            return None;
        }
        Some(self.share(|k, _| {
            let id = self.terms.cosines.pixels[self.covered[k]][2];
            picked.get(id.round() as usize).copied().unwrap_or(false)
        }))
    }

    /// The error is on the objects scaled differently along their axes alone.
    fn stretched_objects_only(&self) -> Option<String> {
        let stretched = |o: &crate::scene::Object| {
            let s = o.transform.scale.abs();
            s.max_element() - s.min_element() > 1e-9 * s.max_element()
        };
        (self.share_on_objects(stretched)? >= 0.9).then(|| {
            "the error is on the objects scaled unevenly only: a normal goes to view space through the normal matrix, mat3(object.normal_matrix) (the inverse transpose of model_view, which keeps it perpendicular to the stretched surface), not through model_view, and is then renormalized".into()
        })
    }

    /// The error is on the Blinn materials alone.
    fn blinn_objects_only(&self) -> Option<String> {
        let blinn =
            |o: &crate::scene::Object| o.material.specular == crate::shading::SpecularModel::Blinn;
        (self.share_on_objects(blinn)? >= 0.9).then(|| {
            "the error is on the Blinn material only (specular = \"blinn\", material.specular_model == SPECULAR_BLINN): its highlight is (N·H)^n with the half vector H = normalize(L + V), not (R·V)^n".into()
        })
    }

    /// Yours is the reference without its specular term.
    fn specular_missing(&self) -> Option<String> {
        let rest: f64 = self
            .covered
            .iter()
            .zip(&self.d)
            .map(|(&i, x)| {
                let r = x + grey(self.terms.specular.pixels[i]);
                r * r
            })
            .sum();
        (rest <= 0.02 * self.energy).then(|| {
            "yours has no highlight where the reference has one (it is the reference without its specular term): check R = reflect(-L, N) — reflect(L, N) points away from the eye — and that k_s I_l (R·V)^n is added".into()
        })
    }

    /// The highlight missing where the reference has one, or present where it has none.
    fn highlight(&self) -> Option<String> {
        let specular: Vec<f64> = self
            .covered
            .iter()
            .map(|&i| grey(self.terms.specular.pixels[i]))
            .collect();
        let peak = specular.iter().copied().fold(0.0, f64::max);
        let missing = self.share(|k, d| peak > 0.0 && specular[k] > 0.1 * peak && d < 0.0);
        let extra = self.share(|k, d| specular[k] <= 1e-6 && d > 0.0);
        if missing >= 0.2 && extra >= 0.2 {
            return Some("the highlight is missing where the reference has one and appears where it has none: check the reflection direction, R = reflect(-L, N) = 2(N·L)N − L (or H = normalize(L + V) for Blinn)".into());
        }
        if peak > 0.0 && extra >= 0.5 {
            return Some("yours is brighter where the reference has no highlight: the specular term needs the N·L > 0 test (where N·L <= 0 a light adds nothing, no highlight either)".into());
        }
        (missing >= 0.5 && self.share(|_, d| d > 0.0) > 0.02).then(|| {
            "the highlight is missing or dimmer where the reference has one: check the reflection direction R = reflect(-L, N) (or N·H for a Blinn material), and the N·L test".into()
        })
    }

    /// Yours is never brighter, a little darker in the diffuse light and most in the highlight: a
    /// normal shorter than 1.
    fn shorter_normal(&self) -> Option<String> {
        let mut ratios: Vec<f64> = self
            .covered
            .iter()
            .filter(|&&i| grey(self.expected.pixels[i]) > 0.05)
            .map(|&i| grey(self.actual.pixels[i]) / grey(self.expected.pixels[i]))
            .collect();
        ratios.sort_by(f64::total_cmp);
        let median = ratios.get(ratios.len() / 2).copied().unwrap_or(0.0);
        // Away from any highlight a short normal still dims the diffuse light a little (where a
        // wrong R would change nothing).
        let diffuse_only: Vec<f64> = self
            .covered
            .iter()
            .zip(&self.d)
            .filter(|(i, _)| grey(self.terms.specular.pixels[**i]) <= 1e-6)
            .map(|(_, d)| *d)
            .collect();
        let dimmed = diffuse_only.iter().filter(|d| **d < -1e-4).count();
        let dims_diffuse = dimmed > 0 && dimmed as f64 >= 0.05 * diffuse_only.len() as f64;
        (self.share(|_, d| d > 1e-4) <= 1e-3 && median >= 0.9 && dims_diffuse).then(|| {
            "yours is darker wherever it differs, slightly in the diffuse light and most in the highlight: a normal shorter than 1 — renormalize the interpolated normal, N = normalize(v_normal)".into()
        })
    }

    /// The error grows as N·V goes to 0.
    fn toward_the_silhouette(&self) -> Option<String> {
        let mut bins = [(0.0, 0.0); 4]; // N·V in [0, 0.25), [0.25, 0.5), [0.5, 0.75), [0.75, 1]
        for (&i, x) in self.covered.iter().zip(&self.d) {
            let p = self.terms.position.pixels[i];
            let m = self.terms.normal.pixels[i];
            let to_eye = -glam::DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
            let normal = glam::DVec3::new(f64::from(m[0]), f64::from(m[1]), f64::from(m[2]));
            let n_dot_v = to_eye.normalize_or_zero().dot(normal.normalize_or_zero());
            let bin = ((n_dot_v.clamp(0.0, 0.999)) * 4.0) as usize;
            bins[bin].0 += x.abs();
            bins[bin].1 += 1.0;
        }
        let means: Vec<f64> = bins
            .iter()
            .filter(|b| b.1 > 0.0)
            .map(|b| b.0 / b.1)
            .collect();
        let grows = means.len() == 4 && means.windows(2).all(|w| w[0] >= w[1]);
        (grows && means[0] > 3.0 * means[3].max(1e-4)).then(|| {
            "the error grows toward the silhouette: the normal is not renormalized, or not in view space (turn it with mat3(object.normal_matrix), the inverse transpose, and normalize; positions go through object.model_view)".into()
        })
    }

    /// Yours is the reference times a constant.
    fn constant_factor(&self) -> Option<String> {
        let ratios: Vec<f64> = self
            .covered
            .iter()
            .filter(|&&i| grey(self.expected.pixels[i]) > 0.05)
            .map(|&i| grey(self.actual.pixels[i]) / grey(self.expected.pixels[i]))
            .collect();
        if ratios.is_empty() {
            return None;
        }
        let n = ratios.len() as f64;
        let r = ratios.iter().sum::<f64>() / n;
        let spread = (ratios.iter().map(|x| (x - r) * (x - r)).sum::<f64>() / n).sqrt();
        (spread <= 0.02 * r && (r - 1.0).abs() > 0.01).then(|| {
            format!(
                "yours is the reference times {r:.3} everywhere: a factor is missing or extra (an intensity I_l, k_d, or an attenuation)"
            )
        })
    }

    /// Most lit pixels are far off: the lighting is computed in the wrong space.
    fn wrong_everywhere(&self) -> Option<String> {
        let lit: Vec<(usize, f64)> = self
            .covered
            .iter()
            .zip(&self.d)
            .filter(|(i, _)| grey(self.expected.pixels[**i]) > self.unlit(**i) + 0.02)
            .map(|(i, d)| (*i, *d))
            .collect();
        let far = lit
            .iter()
            .filter(|(i, d)| d.abs() > 0.2 * grey(self.expected.pixels[*i]))
            .count();
        (!lit.is_empty() && far as f64 >= 0.7 * lit.len() as f64).then(|| {
            "the light is wrong nearly everywhere: check the spaces — the lights and the eye are in view space, so P = (object.model_view * vec4(in_position, 1.0)).xyz and N = normalize(mat3(object.normal_matrix) * in_normal)".into()
        })
    }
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

    const SIZE: u32 = 32;

    fn image(f: impl Fn(f64, f64) -> [f32; 4]) -> FloatImage {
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

    /// A unit disc facing the eye along +z, seen from (0, 0, 0) at depth 5: N·V is the disc's
    /// z, 1 at its centre and 0 at its rim; no ambient, emission or highlight.
    fn disc_terms() -> AovImages {
        let inside = |u: f64, v: f64| u * u + v * v < 0.95;
        let zero = image(|u, v| [0.0, 0.0, 0.0, if inside(u, v) { 1.0 } else { 0.0 }]);
        AovImages {
            position: image(|u, v| [0.0, 0.0, -5.0, if inside(u, v) { 1.0 } else { 0.0 }]),
            normal: image(|u, v| {
                let z = (1.0 - u * u - v * v).max(0.0).sqrt();
                [
                    u as f32,
                    v as f32,
                    z as f32,
                    if inside(u, v) { 1.0 } else { 0.0 },
                ]
            }),
            emission: zero.clone(),
            ambient: zero.clone(),
            diffuse: zero.clone(),
            specular: zero.clone(),
            cosines: zero,
        }
    }

    fn grey_image(f: impl Fn(f64, f64) -> f64) -> FloatImage {
        image(|u, v| {
            let g = f(u, v) as f32;
            [g, g, g, 1.0]
        })
    }

    fn one_sphere() -> Scene {
        Scene::from_toml("[[objects]]\nmesh = { sphere = {} }\n", "test.toml").unwrap()
    }

    #[test]
    fn an_error_that_grows_toward_the_silhouette_is_named() {
        let expected = grey_image(|_, _| 0.5);
        let actual = grey_image(|u, v| 0.5 + 0.2 * (u * u + v * v).min(1.0));
        let hint = hint(&expected, &actual, &disc_terms(), &one_sphere()).unwrap();
        assert!(hint.contains("grows toward the silhouette"), "{hint}");
    }

    #[test]
    fn a_constant_offset_and_a_constant_factor_are_named() {
        let expected = grey_image(|u, _| 0.4 + 0.3 * u);
        let offset = grey_image(|u, _| 0.43 + 0.3 * u);
        let hint_offset = hint(&expected, &offset, &disc_terms(), &one_sphere()).unwrap();
        assert!(
            hint_offset.contains("nearly constant +0.0300"),
            "{hint_offset}"
        );
        let scaled = grey_image(|u, _| 0.8 * (0.4 + 0.3 * u));
        let hint_factor = hint(&expected, &scaled, &disc_terms(), &one_sphere()).unwrap();
        assert!(hint_factor.contains("times 0.800"), "{hint_factor}");
    }

    #[test]
    fn no_pattern_no_hint() {
        // Noise that follows nothing the patterns know.
        let expected = grey_image(|_, _| 0.5);
        let actual = grey_image(|u, v| 0.5 + 0.05 * ((17.0 * u).sin() * (23.0 * v).cos()));
        assert_eq!(hint(&expected, &actual, &disc_terms(), &one_sphere()), None);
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
