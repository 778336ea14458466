//! The mistake corpus: wrong shaders a student writes (fragment and vertex stage, mistakes that
//! compile and run), each graded on the built-in scenes through `vkshade grade --json` on
//! lavapipe. Every failing scene's hint must name one of the concepts the mistake allows, or say
//! honestly that no known pattern fits; and the mistake's own concept must be named on at least
//! one scene. A hint that names a wrong concept fails the test.

mod common;

use common::{repo_path, vkshade};

/// A wrong shader (relative to the repository), the concept its hints must name, and the other
/// concepts a scene may name instead where the evidence of that scene is the same (said why).
struct Mistake {
    file: &'static str,
    concept: &'static str,
    also: &'static [&'static str],
}

const fn m(file: &'static str, concept: &'static str) -> Mistake {
    Mistake {
        file,
        concept,
        also: &[],
    }
}

const CORPUS: &[Mistake] = &[
    // Fragment stages (the Phong exercise).
    m("tests/mistakes/pow_without_max.frag", "not_finite"),
    Mistake {
        file: "tests/mistakes/inverse_square_everywhere.frag",
        concept: "not_finite",
        // With point lights only, 1 / d² is finite and a wrong attenuation.
        also: &["attenuation"],
    },
    m("tests/mistakes/n_dot_l_unclamped.frag", "n_dot_l_unclamped"),
    m("tests/mistakes/gamma_in_fragment.frag", "gamma"),
    Mistake {
        file: "tests/mistakes/v_constant.frag",
        concept: "view_vector",
        also: &["highlight_direction"],
    },
    Mistake {
        file: "tests/mistakes/v_world_eye.frag",
        concept: "view_vector",
        // A moved highlight, where the scene's camera is not at (0, 0, 3): R or V.
        also: &["highlight_direction"],
    },
    m("tests/mistakes/no_specular.frag", "specular_missing"),
    m(
        "tests/mistakes/light_direction_not_negated.frag",
        "light_vector",
    ),
    m("tests/data/student/no_ambient.frag", "ambient"),
    m("tests/data/student/no_normalize.frag", "renormalize"),
    Mistake {
        file: "tests/data/student/reflect_wrong_vector.frag",
        concept: "reflection",
        // reflect(L, N) mostly points away from the eye: no highlight at all, and the hint
        // that says so names R = reflect(-L, N).
        also: &["specular_missing", "highlight_direction"],
    },
    m(
        "tests/data/student/specular_without_n_dot_l.frag",
        "specular_n_dot_l",
    ),
    m("tests/data/student/spot_smoothstep.frag", "spot_edge"),
    m("tests/data/student/always_phong_specular.frag", "blinn"),
    m("tests/data/student/one_sided.frag", "two_sided"),
    // Vertex stages (the Gouraud exercise).
    m("docs/student-template.vert", "empty_light_loop"),
    m("tests/mistakes/gamma_in_vertex.vert", "gamma"),
    m("tests/mistakes/no_projection.vert", "coverage"),
    m("tests/mistakes/no_model_view.vert", "coverage"),
    m("tests/mistakes/n_dot_l_unclamped.vert", "n_dot_l_unclamped"),
    m("tests/mistakes/pow_without_max.vert", "not_finite"),
    Mistake {
        file: "tests/mistakes/v_constant.vert",
        concept: "highlight_direction",
        // Interpolated vertex shades only approximate the per-pixel simulation of V = (0, 0, 1).
        also: &["view_vector"],
    },
    m(
        "tests/data/student/gouraud/model_matrix_normals.vert",
        "normal_matrix",
    ),
    m(
        "tests/data/student/gouraud/no_normalize.vert",
        "renormalize",
    ),
    m("tests/data/student/gouraud/no_ambient.vert", "ambient"),
    Mistake {
        file: "tests/data/student/gouraud/model_space_position.vert",
        concept: "spaces",
        // With model-space positions the spot light misses the scene (yours is I_emit + k_a I_a,
        // which that hint says may be the spaces) and the directional highlight vanishes.
        also: &["empty_light_loop", "specular_missing"],
    },
    m(
        "tests/data/student/gouraud/specular_without_n_dot_l.vert",
        "specular_n_dot_l",
    ),
    m("tests/data/student/gouraud/no_back_shade.vert", "two_sided"),
];

#[test]
fn every_mistake_of_the_corpus_gets_its_concept_or_no_known_pattern() {
    let dir = tempfile::tempdir().unwrap();
    let mut wrong = Vec::new();
    for mistake in CORPUS {
        let stage = if mistake.file.ends_with(".frag") {
            "--frag"
        } else {
            "--vert"
        };
        let out = vkshade()
            .args(["grade", stage])
            .arg(repo_path(mistake.file))
            .arg("--out")
            .arg(dir.path().join("out"))
            .arg("--json")
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(1),
            "{}: {}",
            mistake.file,
            String::from_utf8_lossy(&out.stderr)
        );
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let mut named = false;
        for scene in report["scenes"].as_array().unwrap() {
            if scene["passed"] == true {
                continue;
            }
            let concept = scene["concept"].as_str().unwrap_or("(none)");
            let hint = scene["hint"].as_str().unwrap_or("(none)");
            named |= concept == mistake.concept;
            let allowed = concept == mistake.concept
                || concept == "no_pattern"
                || mistake.also.contains(&concept);
            if !allowed {
                wrong.push(format!(
                    "{} on {}: names {concept}, not {}: {hint}",
                    mistake.file, scene["scene"], mistake.concept
                ));
            }
            if concept == "no_pattern" {
                assert!(hint.starts_with("no known pattern"), "{hint}");
            }
        }
        if !named {
            wrong.push(format!(
                "{}: no scene names {}",
                mistake.file, mistake.concept
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// A NaN is no zero error: the verdict line counts the NaN pixels and says where the first is,
/// and the hint names the usual causes and the line of the `pow`.
#[test]
fn nan_pixels_are_reported_with_their_place_and_cause() {
    let dir = tempfile::tempdir().unwrap();
    let file = repo_path("tests/mistakes/pow_without_max.frag");
    let out = vkshade()
        .args(["grade", "--frag"])
        .arg(&file)
        .arg("--out")
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    let fail = stdout
        .lines()
        .find(|l| l.starts_with("FAIL directional: "))
        .unwrap_or_else(|| panic!("{stdout}"));
    assert!(fail.contains("NaN/Inf pixel(s), the first at ("), "{fail}");
    let likely = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("likely: ") && l.contains("NaN"))
        .unwrap_or_else(|| panic!("{stdout}"));
    assert!(likely.contains("pow of a negative base"), "{likely}");
    assert!(likely.contains("normalize of a zero vector"), "{likely}");
    assert!(likely.contains("a division by zero"), "{likely}");
    // The line of the pow without max: `return pow(c, n);`.
    let source = std::fs::read_to_string(&file).unwrap();
    let line = source
        .lines()
        .position(|l| l.contains("return pow(c, n);"))
        .unwrap()
        + 1;
    assert!(
        likely.contains(&format!("pow_without_max.frag:{line}: return pow(c, n);")),
        "{likely}"
    );
}

/// A hint points at the line it concerns: gl_Position's for a coverage that differs, the
/// gamma pow's for an encoded output.
#[test]
fn hints_name_the_students_line() {
    let dir = tempfile::tempdir().unwrap();
    for (file, stage, code) in [
        (
            "tests/mistakes/no_projection.vert",
            "--vert",
            "gl_Position = P;",
        ),
        (
            "tests/mistakes/gamma_in_fragment.frag",
            "--frag",
            "out_color = vec4(pow(I, vec3(1.0 / 2.2)), 1.0);",
        ),
    ] {
        let out = vkshade()
            .args(["grade", stage])
            .arg(repo_path(file))
            .arg("--out")
            .arg(dir.path().join("out"))
            .arg("--json")
            .output()
            .unwrap();
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let hint = report["scenes"][0]["hint"].as_str().unwrap_or_default();
        assert!(hint.contains(code), "{file}: {hint}");
    }
}
