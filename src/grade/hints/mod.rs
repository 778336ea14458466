//! The likely mistake behind a failing grading scene, named from evidence the grader measures:
//! values that are not numbers, the coverage of the two images, the sign of the output, and how
//! the error follows the reference's own per-term images (ambient, diffuse, specular) and its
//! geometry (N·L, R·V, the view vector) at each pixel.
//!
//! Each pattern is a test of one mistake against that evidence, most specific first
//! (`ErrorPattern::patterns`); the first that fits names its concept ([`Concept`]) and, where
//! the mistake sits on a line a student writes, which line to look at ([`Focus`], found in the
//! student's files by [`Hint::locate`]). When none fits, the hint says so — "no known pattern"
//! — rather than guess: a hint that points the wrong way is worse than none.

mod shape;
mod simulated;

use glam::DVec3;

use crate::image::FloatImage;
use crate::render::AovImages;
use crate::scene::Scene;
use crate::shading::reference as phong;

/// What a hint says the mistake is about: one name per mistake the patterns know. The names
/// ([`Concept::name`]) are what `grade --json` reports beside the hint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Concept {
    /// NaN or infinite values: pow of a negative base, normalize of a zero vector, a division by
    /// zero.
    NotFinite,
    /// The shader covers other pixels than the reference: `gl_Position` is wrong.
    Coverage,
    /// The output is gamma-encoded in the shader (`pow(I, 1/2.2)`).
    Gamma,
    /// The light loop adds nothing: yours is I_emit + k_a I_a.
    EmptyLightLoop,
    /// The diffuse term where N·L < 0 is not clamped to 0.
    NDotLUnclamped,
    /// A back face of a two-sided object is lit with N, not −N.
    TwoSided,
    /// The ambient term k_a I_a is missing.
    Ambient,
    /// A constant offset (ambient or emission wrong).
    ConstantOffset,
    /// The spot light's soft edge.
    SpotEdge,
    /// Normals through `model_view`, not the normal matrix.
    NormalMatrix,
    /// A Blinn material shaded with R·V.
    Blinn,
    /// The interpolated normal not renormalized.
    Renormalize,
    /// The view vector V is wrong (constant, or from an eye not at the view-space origin).
    ViewVector,
    /// The specular term is missing.
    SpecularMissing,
    /// The reflection direction R is wrong.
    Reflection,
    /// The highlight moves: R or V is wrong (the evidence does not tell which).
    HighlightDirection,
    /// L points the wrong way (a directional light's travel direction, not toward the light).
    LightVector,
    /// The radial attenuation f_rad is wrong or missing.
    Attenuation,
    /// The specular term is added where N·L ≤ 0.
    SpecularNDotL,
    /// The positions, normals or lights in the wrong space.
    Spaces,
    /// The reference times a constant: a factor missing or extra.
    Factor,
    /// Yours renders as one of the exercise's known mistakes does (`grade::exercise`).
    KnownMistake,
    /// No known pattern fits.
    NoPattern,
}

impl Concept {
    /// The concept's name, as `grade --json` reports it.
    pub fn name(self) -> &'static str {
        match self {
            Concept::NotFinite => "not_finite",
            Concept::Coverage => "coverage",
            Concept::Gamma => "gamma",
            Concept::EmptyLightLoop => "empty_light_loop",
            Concept::NDotLUnclamped => "n_dot_l_unclamped",
            Concept::TwoSided => "two_sided",
            Concept::Ambient => "ambient",
            Concept::ConstantOffset => "constant_offset",
            Concept::SpotEdge => "spot_edge",
            Concept::NormalMatrix => "normal_matrix",
            Concept::Blinn => "blinn",
            Concept::Renormalize => "renormalize",
            Concept::ViewVector => "view_vector",
            Concept::SpecularMissing => "specular_missing",
            Concept::Reflection => "reflection",
            Concept::HighlightDirection => "highlight_direction",
            Concept::LightVector => "light_vector",
            Concept::Attenuation => "attenuation",
            Concept::SpecularNDotL => "specular_n_dot_l",
            Concept::Spaces => "spaces",
            Concept::Factor => "factor",
            Concept::KnownMistake => "known_mistake",
            Concept::NoPattern => "no_pattern",
        }
    }
}

/// The kind of line of the student's file a hint most likely concerns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Focus {
    /// A `pow(` whose base is not clamped (else any `pow(`).
    Pow,
    /// The `pow(` with a 2.2 (else the line writing the output).
    GammaPow,
    /// The line writing the output: `out_color =` (fragment) or `v_shade =` (vertex).
    Output,
    /// `gl_Position =`.
    GlPosition,
    /// The `dot(` of N and L.
    NDotL,
    /// The line computing V.
    ViewVector,
    /// The light loop, `for (`.
    LightLoop,
    /// The line computing a directional light's L.
    LightVector,
    /// The line computing the radial attenuation.
    Attenuation,
    /// The `reflect(`.
    Reflect,
}

impl Focus {
    /// The first line of `source` (1-based) this focus points at, with its text trimmed.
    pub fn find(self, source: &str) -> Option<(usize, String)> {
        let lines: Vec<(usize, &str)> = source
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, code_part(l)))
            .filter(|(_, l)| !l.trim().is_empty())
            .collect();
        let first = |test: &dyn Fn(&str) -> bool| {
            lines
                .iter()
                .find(|(_, l)| test(l))
                .map(|(n, l)| (*n, l.trim().to_string()))
        };
        let last = |test: &dyn Fn(&str) -> bool| {
            lines
                .iter()
                .rev()
                .find(|(_, l)| test(l))
                .map(|(n, l)| (*n, l.trim().to_string()))
        };
        let compact = |l: &str| l.split_whitespace().collect::<String>();
        let assigns = |l: &str, name: &str| {
            let c = compact(l);
            c.contains(&format!("{name}=")) && !c.contains(&format!("{name}=="))
        };
        match self {
            Focus::Pow => {
                first(&|l| l.contains("pow(") && !l.contains("max(") && !l.contains("clamp("))
                    .or_else(|| first(&|l| l.contains("pow(")))
            }
            Focus::GammaPow => first(&|l| {
                l.contains("pow(") && ["2.2", "0.4545", "0.454"].iter().any(|g| l.contains(g))
            })
            .or_else(|| first(&|l| ["2.2", "0.4545"].iter().any(|g| l.contains(g))))
            .or_else(|| Focus::Output.find(source)),
            Focus::Output => {
                last(&|l| assigns(l, "out_color")).or_else(|| last(&|l| assigns(l, "v_shade")))
            }
            Focus::GlPosition => last(&|l| assigns(l, "gl_Position")),
            Focus::NDotL => first(&|l| {
                let c = compact(l);
                c.contains("dot(N,L)") || c.contains("dot(L,N)")
            })
            .or_else(|| first(&|l| l.contains("dot(") && l.contains('L'))),
            Focus::ViewVector => first(&|l| {
                let c = compact(l);
                c.starts_with("vec3V=") || c.starts_with("V=")
            }),
            Focus::LightLoop => first(&|l| compact(l).starts_with("for(")),
            Focus::Reflect => first(&|l| l.contains("reflect(")),
            Focus::LightVector => first(&|l| {
                let c = compact(l);
                (c.starts_with("L=") || c.starts_with("vec3L=")) && c.contains("direction")
            }),
            Focus::Attenuation => first(&|l| {
                let c = compact(l);
                c.contains("1.0/(")
                    && (c.contains("d*d") || c.contains("clq") || c.contains("attenuation"))
            })
            .or_else(|| first(&|l| l.contains("attenuation") && l.contains('='))),
        }
    }
}

/// A line without its `//` comment.
fn code_part(line: &str) -> &str {
    line.find("//").map_or(line, |at| &line[..at])
}

/// A line of the student's file a hint points at.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SourceLine {
    /// The file's name as the student gave it.
    pub file: String,
    /// 1-based.
    pub line: usize,
    /// The line's code, trimmed.
    pub code: String,
}

/// The likely mistake behind a failing scene.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Hint {
    pub concept: Concept,
    /// The sentence: what the evidence shows and what to check.
    pub text: String,
    /// The kind of line it concerns, if any.
    pub focus: Option<Focus>,
    /// That line in the student's file, once [`Hint::locate`] has found it.
    pub line: Option<SourceLine>,
}

impl Hint {
    fn new(concept: Concept, text: impl Into<String>, focus: Option<Focus>) -> Hint {
        Hint {
            concept,
            text: text.into(),
            focus,
            line: None,
        }
    }

    /// The hint that a failure renders as a known mistake does (`text` says which).
    pub fn known_mistake(text: String) -> Hint {
        Hint::new(Concept::KnownMistake, text, None)
    }

    /// The hint for a failure no pattern explains.
    pub fn no_pattern() -> Hint {
        Hint::new(
            Concept::NoPattern,
            "no known pattern — compare the per-term images (vkshade render SCENE --aov ambient, diffuse, specular, n_dot_l, r_dot_v) with yours and the signed difference",
            None,
        )
    }

    /// Finds the line the hint's focus points at in the student's files, `(name, text)`, tried
    /// in order.
    pub fn locate(&mut self, sources: &[(&str, &str)]) {
        let Some(focus) = self.focus else { return };
        self.line = sources.iter().find_map(|(file, text)| {
            focus.find(text).map(|(line, code)| SourceLine {
                file: (*file).to_string(),
                line,
                code,
            })
        });
    }
}

impl std::fmt::Display for Hint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)?;
        if let Some(at) = &self.line {
            write!(
                f,
                " (look at {}:{}: {})",
                crate::escape::text(&at.file),
                at.line,
                crate::escape::text(&at.code)
            )?;
        }
        Ok(())
    }
}

/// The NaN and infinite pixels of an image: how many, and the first in row order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NotFinite {
    pub count: usize,
    /// (x, y) of the first.
    pub first: [u32; 2],
}

impl NotFinite {
    /// The NaN or infinite pixels of `image` (any RGB channel), or `None` when there are none.
    pub fn of(image: &FloatImage) -> Option<NotFinite> {
        let bad = |p: &[f32; 4]| p[..3].iter().any(|c| !c.is_finite());
        let first = image.pixels.iter().position(bad)?;
        let width = image.width.max(1) as usize;
        Some(NotFinite {
            count: image.pixels.iter().filter(|p| bad(p)).count(),
            first: [(first % width) as u32, (first / width) as u32],
        })
    }
}

/// The mean of the RGB channels.
pub(super) fn grey(p: [f32; 4]) -> f64 {
    (f64::from(p[0]) + f64::from(p[1]) + f64::from(p[2])) / 3.0
}

fn rgb(p: [f32; 4]) -> DVec3 {
    DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]))
}

/// The likely mistake behind a failing scene, from where and how the student's image (`actual`)
/// differs from the reference's (`expected`), read against the reference's own terms and
/// geometry at each pixel (`terms`, the per-term images), the scene's objects and lights, and,
/// when known, which pixels the student's render covers (`covered`, one flag a pixel). The
/// patterns are tried most specific first; [`Hint::no_pattern`] when none fits.
pub fn hint(
    expected: &FloatImage,
    actual: &FloatImage,
    terms: &AovImages,
    scene: &Scene,
    covered: Option<&[bool]>,
) -> Hint {
    if let Some(bad) = NotFinite::of(actual) {
        return not_finite(bad);
    }
    if let Some(hint) = covered.and_then(|c| coverage(terms, c)) {
        return hint;
    }
    let Some(error) = ErrorPattern::new(expected, actual, terms, scene) else {
        return Hint::no_pattern();
    };
    ErrorPattern::patterns()
        .iter()
        .find_map(|pattern| pattern(&error))
        .unwrap_or_else(Hint::no_pattern)
}

fn not_finite(bad: NotFinite) -> Hint {
    let [x, y] = bad.first;
    Hint::new(
        Concept::NotFinite,
        format!(
            "{} pixel(s) of yours are NaN or infinite (the first at ({x}, {y}); green in the difference image): the usual causes are pow of a negative base (pow(R·V, n) needs max(R·V, 0.0)), normalize of a zero vector, and a division by zero",
            bad.count
        ),
        Some(Focus::Pow),
    )
}

/// The reference covers pixels yours does not, or yours covers pixels it does not.
fn coverage(terms: &AovImages, covered: &[bool]) -> Option<Hint> {
    let reference: Vec<bool> = terms.position.pixels.iter().map(|p| p[3] > 0.0).collect();
    if reference.len() != covered.len() {
        return None;
    }
    let width = terms.position.width.max(1) as usize;
    let at = |i: usize| format!("({}, {})", i % width, i / width);
    let only_reference: Vec<usize> = (0..covered.len())
        .filter(|&i| reference[i] && !covered[i])
        .collect();
    let only_yours: Vec<usize> = (0..covered.len())
        .filter(|&i| !reference[i] && covered[i])
        .collect();
    let total = reference.iter().filter(|c| **c).count().max(1);
    let differ = only_reference.len() + only_yours.len();
    // A few pixels along a silhouette may differ by rounding; a wrong gl_Position moves many.
    if differ < 8 || (differ as f64) < 0.01 * total as f64 {
        return None;
    }
    let mut parts = Vec::new();
    if let Some(&first) = only_reference.first() {
        parts.push(format!(
            "{} pixel(s) the reference covers are background in yours (the first at {})",
            only_reference.len(),
            at(first)
        ));
    }
    if let Some(&first) = only_yours.first() {
        parts.push(format!(
            "{} pixel(s) yours covers are background in the reference (the first at {})",
            only_yours.len(),
            at(first)
        ));
    }
    Some(Hint::new(
        Concept::Coverage,
        format!(
            "the surfaces cover other pixels than the reference's: {}. Where a triangle lands is gl_Position's: gl_Position = frame.projection * object.model_view * vec4(in_position, 1.0) (model → view → clip space)",
            parts.join("; ")
        ),
        Some(Focus::GlPosition),
    ))
}

/// The error of one failing scene, pixel by pixel, over the pixels a surface covers.
pub(super) struct ErrorPattern<'a> {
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

type Pattern<'a> = fn(&ErrorPattern<'a>) -> Option<Hint>;

impl<'a> ErrorPattern<'a> {
    /// The patterns, most specific first; each names the likely mistake if the error fits it.
    fn patterns() -> [Pattern<'a>; 18] {
        [
            Self::too_bright,
            Self::gamma,
            Self::empty_light_loop,
            Self::unlit_where_lit,
            Self::ambient_missing,
            Self::simulated_lighting,
            Self::n_dot_l_unclamped,
            Self::constant_offset,
            Self::spot_edge,
            Self::stretched_objects_only,
            Self::blinn_objects_only,
            Self::shorter_normal,
            Self::specular_missing,
            Self::simulated_highlight,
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
        if expected.pixels.len() != actual.pixels.len()
            || terms.position.pixels.len() != expected.pixels.len()
        {
            return None;
        }
        let covered: Vec<usize> = (0..expected.pixels.len())
            .filter(|&i| terms.position.pixels[i][3] > 0.0)
            .collect();
        let d: Vec<f64> = covered
            .iter()
            .map(|&i| grey(actual.pixels[i]) - grey(expected.pixels[i]))
            .collect();
        let energy: f64 = d.iter().map(|x| x * x).sum();
        (!covered.is_empty() && energy > 0.0 && energy.is_finite()).then_some(ErrorPattern {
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

    /// Σ over the covered pixels of |yours − model|² (RGB) over Σ |yours − reference|²: how much
    /// of the error the model leaves unexplained (0: yours is the model).
    fn unexplained(&self, mut model: impl FnMut(usize) -> DVec3) -> f64 {
        let mut rest = 0.0;
        let mut error = 0.0;
        for &i in &self.covered {
            let a = rgb(self.actual.pixels[i]);
            rest += (a - model(i)).length_squared();
            error += (a - rgb(self.expected.pixels[i])).length_squared();
        }
        if error > 0.0 { rest / error } else { 1.0 }
    }

    fn unlit(&self, i: usize) -> f64 {
        grey(self.terms.ambient.pixels[i]) + grey(self.terms.emission.pixels[i])
    }

    /// N·L of the first light at pixel `i` (the reference's cosine image).
    fn n_dot_l(&self, i: usize) -> f64 {
        f64::from(self.terms.cosines.pixels[i][0])
    }

    /// Far brighter than the reference anywhere.
    fn too_bright(&self) -> Option<Hint> {
        let peak_reference = self
            .covered
            .iter()
            .map(|&i| grey(self.expected.pixels[i]))
            .fold(0.0, f64::max);
        let peak = self
            .covered
            .iter()
            .map(|&i| grey(self.actual.pixels[i]))
            .fold(0.0, f64::max);
        (peak > 100.0 * peak_reference.max(1.0)).then(|| {
            Hint::new(
                Concept::Renormalize,
                format!(
                    "yours reaches {peak:.3e} where the reference stays below {peak_reference:.2}: a vector that must be unit length is not (normalize the normal, L, V and H), or something is divided by a number near zero"
                ),
                None,
            )
        })
    }

    /// Yours is the reference gamma-encoded: pow(I, 1/γ) per channel, or the sRGB curve.
    fn gamma(&self) -> Option<Hint> {
        // 1/2.2, 1/2.0, 1/2.4 and the sRGB curve.
        let encodings: [fn(f64) -> f64; 4] = [
            |c| c.max(0.0).powf(1.0 / 2.2),
            |c| c.max(0.0).sqrt(),
            |c| c.max(0.0).powf(1.0 / 2.4),
            crate::image::srgb_encode,
        ];
        let fits = encodings.iter().any(|encode| {
            self.unexplained(|i| {
                let e = rgb(self.expected.pixels[i]);
                DVec3::new(encode(e.x), encode(e.y), encode(e.z))
            }) <= 0.05
        });
        fits.then(|| {
            Hint::new(
                Concept::Gamma,
                "yours is the reference gamma-encoded (each channel raised to about 1/2.2): the shader's output is linear — the render target's sRGB encoding is applied after the shader, so no pow(I, 1/2.2) in the shader",
                Some(Focus::GammaPow),
            )
        })
    }

    /// Yours is I_emit + k_a I_a: no light adds anything.
    fn empty_light_loop(&self) -> Option<Hint> {
        let lit = self
            .covered
            .iter()
            .filter(|&&i| grey(self.terms.diffuse.pixels[i]) > 1e-3)
            .count();
        if lit == 0 {
            return None;
        }
        let rest = self.unexplained(|i| {
            rgb(self.terms.emission.pixels[i]) + rgb(self.terms.ambient.pixels[i])
        });
        (rest <= 0.01).then(|| {
            Hint::new(
                Concept::EmptyLightLoop,
                "yours is I_emit + k_a I_a everywhere: no light reaches any point — either the light loop adds nothing (each light's share f_rad f_ang (k_d I_l (N·L) + k_s I_l (R·V)^n) must be added to I), or every light misses (check the spaces: P and N in view space, where the lights are)",
                Some(Focus::LightLoop),
            )
        })
    }

    /// Where the reference is lit, yours shows only the unlit terms: a back side lit with N.
    fn unlit_where_lit(&self) -> Option<Hint> {
        let wrong = |k: usize, d: f64| {
            let i = self.covered[k];
            d.abs() > 0.02 && grey(self.expected.pixels[i]) > self.unlit(i) + 0.02
        };
        let only_unlit = self.share(|k, d| {
            wrong(k, d)
                && grey(self.actual.pixels[self.covered[k]]) <= self.unlit(self.covered[k]) + 1e-3
        });
        let any_two_sided = self.scene.objects.iter().any(|o| o.two_sided);
        (any_two_sided && only_unlit >= 0.8 * self.share(wrong) && self.share(wrong) > 0.5).then(|| {
            Hint::new(
                Concept::TwoSided,
                "where the reference is lit, yours has no light at all (only k_a I_a, or black): on the back faces of a two-sided object the normal is −N (a fragment stage flips N where !gl_FrontFacing; Gouraud's vertex stage writes v_back_shade, the shade for −N)",
                None,
            )
        })
    }

    /// d = −k_a I_a everywhere.
    fn ambient_missing(&self) -> Option<Hint> {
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
            Hint::new(
                Concept::Ambient,
                "yours is darker by exactly k_a I_a everywhere: the ambient term (material.ka.rgb * frame.ambient.rgb) is missing",
                None,
            )
        })
    }

    /// Yours is darker where the surface faces away from the light (N·L < 0), down to negative
    /// values: the diffuse term not clamped.
    fn n_dot_l_unclamped(&self) -> Option<Hint> {
        let away = |k: usize| self.n_dot_l(self.covered[k]) < 0.0;
        let darker_away = self.share(|k, d| away(k) && d < 0.0);
        if darker_away < 0.8 {
            return None;
        }
        let width = self.actual.width.max(1) as usize;
        let lowest = self
            .covered
            .iter()
            .map(|&i| (i, grey(self.actual.pixels[i])))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let negative = match lowest {
            Some((i, v)) if v < 0.0 => format!(
                ", down to negative values ({v:.3} at ({}, {}))",
                i % width,
                i / width
            ),
            _ => String::new(),
        };
        Some(Hint::new(
            Concept::NDotLUnclamped,
            format!(
                "yours is darker than the reference where the surface faces away from the light (N·L < 0){negative}: a light behind the surface adds nothing, so the diffuse term is k_d I_l max(N·L, 0.0) (or skip the light where N·L <= 0)"
            ),
            Some(Focus::NDotL),
        ))
    }

    /// d nearly the same everywhere.
    fn constant_offset(&self) -> Option<Hint> {
        let n = self.d.len() as f64;
        let mean = self.d.iter().sum::<f64>() / n;
        let spread = (self.d.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n).sqrt();
        (spread <= 0.2 * mean.abs()).then(|| {
            Hint::new(
                Concept::ConstantOffset,
                format!(
                    "yours differs by a nearly constant {mean:+.4} over the whole surface: a constant offset, so check the ambient term k_a I_a (and the emission I_emit)"
                ),
                None,
            )
        })
    }

    /// The error lies in a spot light's soft edge, between its inner angle and its cutoff.
    fn spot_edge(&self) -> Option<Hint> {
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
            let p = rgb(self.terms.position.pixels[self.covered[k]]);
            spots.iter().any(|s| {
                let cos_angle = (p - s.position).normalize_or_zero().dot(s.direction);
                cos_angle > s.cos_cutoff && cos_angle < s.cos_inner
            })
        });
        (in_edge >= 0.8).then(|| {
            Hint::new(
                Concept::SpotEdge,
                "the error lies in the spot light's soft edge (between inner_deg and cutoff_deg): the edge is a linear ramp in cos θ, clamp((cos θ − cos cutoff) / (cos inner − cos cutoff), 0, 1), not smoothstep",
                None,
            )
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
    fn stretched_objects_only(&self) -> Option<Hint> {
        let stretched = |o: &crate::scene::Object| {
            let s = o.transform.scale.abs();
            s.max_element() - s.min_element() > 1e-9 * s.max_element()
        };
        (self.share_on_objects(stretched)? >= 0.9).then(|| {
            Hint::new(
                Concept::NormalMatrix,
                "the error is on the objects scaled unevenly only: a normal goes to view space through the normal matrix, mat3(object.normal_matrix) (the inverse transpose of model_view, which keeps it perpendicular to the stretched surface), not through model_view, and is then renormalized",
                None,
            )
        })
    }

    /// The error is on the Blinn materials alone.
    fn blinn_objects_only(&self) -> Option<Hint> {
        let blinn =
            |o: &crate::scene::Object| o.material.specular == crate::shading::SpecularModel::Blinn;
        (self.share_on_objects(blinn)? >= 0.9).then(|| {
            Hint::new(
                Concept::Blinn,
                "the error is on the Blinn material only (specular = \"blinn\", material.specular_model == SPECULAR_BLINN): its highlight is (N·H)^n with the half vector H = normalize(L + V), not (R·V)^n",
                None,
            )
        })
    }

    /// Yours is the reference without its specular term.
    fn specular_missing(&self) -> Option<Hint> {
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
            Hint::new(
                Concept::SpecularMissing,
                "yours has no highlight where the reference has one (it is the reference without its specular term): check R = reflect(-L, N) — reflect(L, N) points away from the eye — and that k_s I_l (R·V)^n is added",
                None,
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::grade::tests::{SIZE, image};

    /// A unit disc facing the eye along +z, seen from (0, 0, 0) at depth 5: N·V is the disc's
    /// z, 1 at its centre and 0 at its rim; no ambient, emission or highlight; N·L = 0.5.
    fn disc_terms() -> AovImages {
        let inside = |u: f64, v: f64| u * u + v * v < 0.95;
        let w = |u, v| if inside(u, v) { 1.0 } else { 0.0 };
        let zero = image(|u, v| [0.0, 0.0, 0.0, w(u, v)]);
        AovImages {
            position: image(|u, v| [0.0, 0.0, -5.0, w(u, v)]),
            normal: image(|u, v| {
                let z = (1.0 - u * u - v * v).max(0.0).sqrt();
                [u as f32, v as f32, z as f32, w(u, v)]
            }),
            emission: zero.clone(),
            ambient: zero.clone(),
            diffuse: zero.clone(),
            specular: zero,
            cosines: image(|u, v| [0.5, 0.0, 0.0, w(u, v)]),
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

    fn hint_of(expected: &FloatImage, actual: &FloatImage) -> Hint {
        hint(expected, actual, &disc_terms(), &one_sphere(), None)
    }

    #[test]
    fn an_error_that_grows_toward_the_silhouette_is_named() {
        let expected = grey_image(|_, _| 0.5);
        let actual = grey_image(|u, v| 0.5 + 0.2 * (u * u + v * v).min(1.0));
        let hint = hint_of(&expected, &actual);
        assert_eq!(hint.concept, Concept::Spaces, "{hint}");
        assert!(hint.text.contains("grows toward the silhouette"), "{hint}");
    }

    #[test]
    fn a_constant_offset_and_a_constant_factor_are_named() {
        let expected = grey_image(|u, _| 0.4 + 0.3 * u);
        let offset = grey_image(|u, _| 0.43 + 0.3 * u);
        let hint_offset = hint_of(&expected, &offset);
        assert!(
            hint_offset.text.contains("nearly constant +0.0300"),
            "{hint_offset}"
        );
        let scaled = grey_image(|u, _| 0.8 * (0.4 + 0.3 * u));
        let hint_factor = hint_of(&expected, &scaled);
        assert!(hint_factor.text.contains("times 0.800"), "{hint_factor}");
    }

    #[test]
    fn no_pattern_says_so_and_guesses_nothing() {
        // Noise that follows nothing the patterns know.
        let expected = grey_image(|_, _| 0.5);
        let actual = grey_image(|u, v| 0.5 + 0.05 * ((17.0 * u).sin() * (23.0 * v).cos()));
        let hint = hint_of(&expected, &actual);
        assert_eq!(hint.concept, Concept::NoPattern);
        assert!(
            hint.text
                .starts_with("no known pattern — compare the per-term images")
        );
    }

    /// A NaN makes every sum NaN: it is counted and placed, not reported as no error.
    #[test]
    fn nan_and_infinite_pixels_are_counted_and_placed() {
        let expected = grey_image(|_, _| 0.5);
        let mut actual = expected.clone();
        actual.pixels[3 * SIZE as usize + 7] = [f32::NAN, 0.5, 0.5, 1.0];
        actual.pixels[5 * SIZE as usize + 1] = [0.5, f32::INFINITY, 0.5, 1.0];
        assert_eq!(
            NotFinite::of(&actual),
            Some(NotFinite {
                count: 2,
                first: [7, 3]
            })
        );
        assert_eq!(NotFinite::of(&expected), None);
        let hint = hint_of(&expected, &actual);
        assert_eq!(hint.concept, Concept::NotFinite);
        assert!(
            hint.text
                .starts_with("2 pixel(s) of yours are NaN or infinite (the first at (7, 3)"),
            "{hint}"
        );
        assert!(hint.text.contains("pow of a negative base"), "{hint}");
    }

    /// Yours everywhere the reference's own pixel raised to 1/2.2.
    #[test]
    fn a_gamma_encoded_output_is_named() {
        let expected = grey_image(|u, _| 0.2 + 0.3 * u.abs());
        let actual = grey_image(|u, _| (0.2 + 0.3 * u.abs()).powf(1.0 / 2.2));
        assert_eq!(hint_of(&expected, &actual).concept, Concept::Gamma);
    }

    /// Darker where N·L < 0, down to negative values.
    #[test]
    fn an_unclamped_n_dot_l_is_named_from_the_sign() {
        let mut terms = disc_terms();
        for p in &mut terms.cosines.pixels {
            p[0] = -0.5;
        }
        let expected = grey_image(|_, _| 0.1);
        let actual = grey_image(|u, _| 0.1 - 0.2 * (1.0 + u));
        let hint = hint(&expected, &actual, &terms, &one_sphere(), None);
        assert_eq!(hint.concept, Concept::NDotLUnclamped, "{hint}");
        assert!(hint.text.contains("down to negative values"), "{hint}");
    }

    /// Pixels the student covers that the reference does not: gl_Position.
    #[test]
    fn a_coverage_that_differs_names_gl_position() {
        let expected = grey_image(|_, _| 0.5);
        let covered: Vec<bool> = (0..SIZE * SIZE).map(|i| i % SIZE < SIZE / 4).collect();
        let hint = hint(
            &expected,
            &expected,
            &disc_terms(),
            &one_sphere(),
            Some(&covered),
        );
        assert_eq!(hint.concept, Concept::Coverage, "{hint}");
        assert!(hint.text.contains("background in yours"), "{hint}");
        assert_eq!(hint.focus, Some(Focus::GlPosition));
    }

    #[test]
    fn a_hint_names_the_line_it_concerns() {
        let source = "void main() {\n    // out_color = vec4(0.0);\n    vec3 I = vec3(1.0);\n    float s = pow(max(c, 0.0), n);\n    float t = pow(c, n); // no max\n    out_color = vec4(pow(I, vec3(1.0 / 2.2)), 1.0);\n}\n";
        assert_eq!(
            Focus::Output.find(source),
            Some((6, "out_color = vec4(pow(I, vec3(1.0 / 2.2)), 1.0);".into()))
        );
        assert_eq!(Focus::Pow.find(source).map(|l| l.0), Some(5));
        assert_eq!(Focus::GammaPow.find(source).map(|l| l.0), Some(6));
        assert_eq!(Focus::GlPosition.find(source), None);
        let mut hint = Hint::new(Concept::Gamma, "gamma", Some(Focus::GammaPow));
        hint.locate(&[("my.frag", source)]);
        assert_eq!(
            hint.to_string(),
            "gamma (look at my.frag:6: out_color = vec4(pow(I, vec3(1.0 / 2.2)), 1.0);)"
        );
    }
}
