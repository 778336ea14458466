//! Students' shaders: `vkshade render --frag/--vert` and `vkshade grade`, as a student meets them
//! (exit codes, messages, files written or not).

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::{repo_path, vkshade};
use vkshade::image::compare::Units;

fn student(name: &str) -> PathBuf {
    repo_path(&format!("tests/data/student/{name}"))
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Runs `vkshade grade --frag FILE --out DIR/out` (plus `extra`) and returns the output and the
/// folder of heatmaps.
fn grade(dir: &Path, stage: &str, file: &Path, extra: &[&str]) -> (Output, PathBuf) {
    let out_dir = dir.join("out");
    let out = vkshade()
        .arg("grade")
        .arg(stage)
        .arg(file)
        .arg("--out")
        .arg(&out_dir)
        .args(extra)
        .output()
        .unwrap();
    (out, out_dir)
}

/// The built-in grading scenes.
const SCENES: [&str; 7] = [
    "directional",
    "coarse_point",
    "spot",
    "backlight",
    "blinn",
    "two_sided",
    "squashed",
];

/// Asserts that `vkshade grade` passed (exit 0), showing what it printed otherwise.
fn assert_passed(out: &Output) {
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}{}",
        text(&out.stdout),
        text(&out.stderr)
    );
}

#[test]
fn the_correct_shader_passes_every_scene_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (out, out_dir) = grade(dir.path(), "--frag", &student("correct.frag"), &[]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    for scene in SCENES {
        assert!(stdout.contains(&format!("PASS {scene}: RMSE")), "{stdout}");
    }
    assert!(stdout.contains("all 7 scenes pass"), "{stdout}");
    assert!(!stdout.contains("FAIL"), "{stdout}");
    assert!(!out_dir.exists(), "no heatmaps when everything passes");
}

/// A wrong shader, the scenes it must fail, and a phrase of the hint each of those failures gets.
type Case = (&'static str, &'static [&'static str], &'static str);

/// The wrong fragment stages (Phong shading): each classic mistake, the scenes built to catch it.
const WRONG_FRAGMENT_STAGES: &[Case] = &[
    (
        "specular_without_n_dot_l.frag",
        &["backlight"],
        "the specular term needs the N·L > 0 test",
    ),
    (
        "no_normalize.frag",
        &["coarse_point"],
        "renormalize the interpolated normal",
    ),
    ("no_ambient.frag", &SCENES, "the ambient term"),
    (
        "reflect_wrong_vector.frag",
        &["directional", "backlight"],
        "check R = reflect(-L, N)",
    ),
    (
        "spot_smoothstep.frag",
        &["spot"],
        "the edge is a linear ramp in cos θ",
    ),
    (
        "always_phong_specular.frag",
        &["blinn"],
        "the error is on the Blinn material only",
    ),
    ("one_sided.frag", &["two_sided"], "the normal is −N"),
];

/// The wrong vertex stages of the Gouraud exercise.
const WRONG_VERTEX_STAGES: &[Case] = &[
    (
        "gouraud/model_matrix_normals.vert",
        &["squashed"],
        "through the normal matrix",
    ),
    (
        "gouraud/no_normalize.vert",
        &["squashed"],
        "a vector that must be unit length is not",
    ),
    ("gouraud/no_ambient.vert", &SCENES, "the ambient term"),
    (
        "gouraud/model_space_position.vert",
        &["coarse_point", "spot", "backlight"],
        "check the spaces",
    ),
    (
        "gouraud/specular_without_n_dot_l.vert",
        &["backlight"],
        "the specular term needs the N·L > 0 test",
    ),
    ("gouraud/no_back_shade.vert", &["two_sided"], "v_back_shade"),
];

/// Each classic mistake fails the scenes built to catch it, with a message that says what the
/// scene tests, the figures, the likely mistake, a heatmap and a signed difference image; the
/// other scenes may pass.
fn each_fails_with_a_useful_message(stage: &str, cases: &[Case]) {
    for (file, failing, hint) in cases {
        let dir = tempfile::tempdir().unwrap();
        let (out, out_dir) = grade(dir.path(), stage, &student(file), &[]);
        let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
        assert_eq!(out.status.code(), Some(1), "{file}: {stdout}{stderr}");
        assert!(stderr.contains("scene(s) failed"), "{file}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        let lines: Vec<&str> = stdout.lines().collect();
        for scene in *failing {
            let at = lines
                .iter()
                .position(|l| l.starts_with(&format!("FAIL {scene}: ")))
                .unwrap_or_else(|| panic!("{file} should fail {scene}:\n{stdout}"));
            let line = lines[at];
            assert!(
                line.contains("RMSE") && line.contains("max |Δ|") && line.contains(" at ("),
                "{line}"
            );
            assert!(
                line.contains("reference (") && line.contains("yours ("),
                "{line}"
            );
            // The lines under the FAIL line, up to the next scene's.
            let details: Vec<&str> = lines[at + 1..]
                .iter()
                .take_while(|l| l.starts_with("     "))
                .copied()
                .collect();
            let likely = details
                .iter()
                .find(|l| l.trim_start().starts_with("likely: "))
                .unwrap_or_else(|| panic!("{file}, {scene}: no hint:\n{stdout}"));
            assert!(likely.contains(hint), "{file}, {scene}: {likely}");
            let heatmap = out_dir.join(format!("{scene}-difference.png"));
            assert!(heatmap.exists(), "{}", heatmap.display());
            let image = vkshade::image::read_png(&heatmap).unwrap();
            assert!(
                image.pixels.iter().any(|p| p[0] > 0),
                "the heatmap shows the error"
            );
            let signed = vkshade::image::read_png(&out_dir.join(format!("{scene}-signed.png")))
                .expect("a signed difference image");
            // The difference image is reference | yours | difference, each the scene's size.
            let panel = vkshade::image::compare::difference_panel_x(signed.width);
            assert_eq!(
                (panel + signed.width, signed.height),
                (image.width, image.height)
            );
            assert!(signed.pixels.iter().any(|p| p[..3] != [0, 0, 0]));
        }
        // The failing scenes fail clearly: far outside the tolerance.
        let json = vkshade()
            .arg("grade")
            .arg(stage)
            .arg(student(file))
            .arg("--out")
            .arg(dir.path().join("json-out"))
            .arg("--json")
            .output()
            .unwrap();
        assert_eq!(json.status.code(), Some(1));
        let report: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
        assert_eq!(report["passed"], false);
        for scene in report["scenes"].as_array().unwrap() {
            if failing.contains(&scene["scene"].as_str().unwrap()) {
                assert_eq!(scene["passed"], false, "{scene}");
                assert!(scene["max_abs"].as_f64().unwrap() > 5e-3, "{file}: {scene}");
                assert!(
                    scene["hint"].as_str().is_some_and(|h| h.contains(hint)),
                    "{file}: {scene}"
                );
                assert!(scene["signed_difference"].is_string(), "{scene}");
            }
        }
    }
}

#[test]
fn each_wrong_fragment_shader_fails_with_a_useful_message() {
    each_fails_with_a_useful_message("--frag", WRONG_FRAGMENT_STAGES);
}

#[test]
fn each_wrong_gouraud_vertex_shader_fails_with_a_useful_message() {
    each_fails_with_a_useful_message("--vert", WRONG_VERTEX_STAGES);
}

/// The signed difference image tells the two signs apart: forgetting the ambient term makes
/// yours darker everywhere (blue only); the highlight on the dark side makes yours brighter
/// (orange).
#[test]
fn the_signed_difference_shows_which_image_is_brighter() {
    let colours = |file: &str, scene: &str| {
        let dir = tempfile::tempdir().unwrap();
        let (out, out_dir) = grade(dir.path(), "--frag", &student(file), &[]);
        assert_eq!(out.status.code(), Some(1));
        let image = vkshade::image::read_png(&out_dir.join(format!("{scene}-signed.png"))).unwrap();
        // Blue: the reference is brighter; orange: yours is (red above blue).
        let blue = image.pixels.iter().filter(|p| p[2] > p[0]).count();
        let orange = image.pixels.iter().filter(|p| p[0] > p[2]).count();
        (blue, orange)
    };
    let (blue, orange) = colours("no_ambient.frag", "directional");
    assert!(blue > 1000 && orange == 0, "{blue} blue, {orange} orange");
    let (blue, orange) = colours("specular_without_n_dot_l.frag", "backlight");
    assert!(orange > 10 && orange > blue, "{blue} blue, {orange} orange");
}

/// The Gouraud exercise: the correct vertex stage passes every scene; the template compiles,
/// renders and is not finished.
#[test]
fn the_gouraud_exercise_passes_when_done_and_the_template_does_not() {
    let dir = tempfile::tempdir().unwrap();
    let (out, _) = grade(dir.path(), "--vert", &student("gouraud/correct.vert"), &[]);
    let stdout = text(&out.stdout);
    assert_passed(&out);
    assert!(
        stdout.contains("Grading against vertex_lit.vert (gouraud shading)"),
        "{stdout}"
    );
    assert!(stdout.contains("all 7 scenes pass"), "{stdout}");
    let (out, _) = grade(
        dir.path(),
        "--vert",
        &repo_path("docs/student-template.vert"),
        &[],
    );
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("FAIL directional"), "{stdout}");
    let image = dir.path().join("template.png");
    let out = vkshade()
        .arg("render")
        .arg(repo_path("scenes/sphere.toml"))
        .arg("-o")
        .arg(&image)
        .arg("--vert")
        .arg(repo_path("docs/student-template.vert"))
        .args(["--width", "32", "--height", "32", "--quiet"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(image.exists());
}

#[test]
fn grade_json_reports_the_tolerance_and_every_scene() {
    let dir = tempfile::tempdir().unwrap();
    let (out, _) = grade(dir.path(), "--frag", &student("correct.frag"), &["--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["passed"], true);
    assert_eq!(report["method"], "phong");
    assert_eq!(report["tolerance"]["max_abs"], 1e-3);
    assert_eq!(report["tolerance"]["rmse"], 1e-4);
    let scenes = report["scenes"].as_array().unwrap();
    assert_eq!(scenes.len(), SCENES.len());
    for scene in scenes {
        assert!(scene["max_abs"].as_f64().unwrap() <= 1e-3, "{scene}");
        assert!(scene["heatmap"].is_null());
    }
}

#[test]
fn a_compile_error_reads_like_a_compiler_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let file = student("syntax_error.frag");
    let (out, out_dir) = grade(dir.path(), "--frag", &file, &[]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(
            "syntax_error.frag:10:61: error: 'frame' has no member 'ambiant' (did you mean 'ambient'?)"
        ),
        "{stderr}"
    );
    assert!(
        stderr.contains("   10 |     out_color = vec4("),
        "the source line: {stderr}"
    );
    assert!(stderr.contains('^'), "a caret: {stderr}");
    assert!(
        stderr
            .trim_end()
            .ends_with("syntax_error.frag: the shader did not compile"),
        "{stderr}"
    );
    assert!(!out_dir.exists());
    // The same from `render`: no image.
    let image = dir.path().join("x.png");
    let out = vkshade()
        .arg("render")
        .arg(repo_path("scenes/sphere.toml"))
        .arg("-o")
        .arg(&image)
        .arg("--frag")
        .arg(&file)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("syntax_error.frag:10:61: error:"));
    assert!(!image.exists());
}

#[test]
fn an_interface_mismatch_is_one_line_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let (out, _) = grade(dir.path(), "--frag", &student("wrong_varying.frag"), &[]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.starts_with("vkshade: error: "), "{stderr}");
    assert!(stderr.contains("wrong_varying.frag: this shader reads vec3 v_tangent at location 2, but fragment_lit.vert does not write it"), "{stderr}");
    // A missing file.
    let (out, _) = grade(dir.path(), "--frag", &dir.path().join("none.frag"), &[]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("none.frag: error:"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn render_with_the_students_shader_writes_what_the_reference_writes() {
    let dir = tempfile::tempdir().unwrap();
    let render = |name: &str, extra: &[&str]| {
        let path = dir.path().join(name);
        let out = vkshade()
            .arg("render")
            .arg(repo_path("scenes/meshes.toml"))
            .arg("-o")
            .arg(&path)
            .args(["--width", "64", "--height", "48", "--quiet"])
            .args(extra)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", text(&out.stderr));
        vkshade::image::read_exr(&path).unwrap()
    };
    let correct = student("correct.frag");
    let mine = render("mine.exr", &["--frag", correct.to_str().unwrap()]);
    // --frag draws every object with Phong shading.
    let reference = render("reference.exr", &["--shading", "phong"]);
    let compare = |a, b| {
        let tolerance = vkshade::grade::tolerance();
        vkshade::image::compare::compare(a, b, Units::Linear, &tolerance).unwrap()
    };
    let stats = compare(&reference, &mine);
    assert!(stats.max_abs <= 1e-3, "{stats}");
    let wrong = render(
        "wrong.exr",
        &["--frag", student("no_ambient.frag").to_str().unwrap()],
    );
    let stats = compare(&reference, &wrong);
    assert!(stats.max_abs > 1e-2, "{stats}");
}

#[test]
fn usage_errors_exit_2() {
    let frag = student("correct.frag");
    // (the arguments, a word the message must contain)
    for (args, says) in [
        (vec!["grade"], "--frag"),
        (
            vec![
                "render",
                "scenes/sphere.toml",
                "-o",
                "x.png",
                "--frag",
                frag.to_str().unwrap(),
                "--aov",
                "normal",
            ],
            "--aov",
        ),
        (
            vec![
                "render",
                "scenes/sphere.toml",
                "-o",
                "x.png",
                "--frag",
                frag.to_str().unwrap(),
                "--shading",
                "gouraud",
            ],
            "--shading",
        ),
        // --pipeline names the pipeline of a student's stages: alone it is a mistake.
        (
            vec![
                "render",
                "scenes/sphere.toml",
                "-o",
                "x.png",
                "--pipeline",
                "gouraud",
            ],
            "--pipeline",
        ),
    ] {
        let out = vkshade()
            .current_dir(repo_path(""))
            .args(&args)
            .output()
            .unwrap();
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(says), "{args:?}: {stderr}");
        assert!(!repo_path("x.png").exists());
    }
}

/// Includes come from beside the student's file first, then from vkshade's embedded sources.
#[test]
fn includes_resolve_beside_the_file_then_from_vkshade() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("helpers.glsl"),
        "vec3 shade(vec3 P, vec3 N) { return phong_illumination(P, N); }\n",
    )
    .unwrap();
    let frag = dir.path().join("uses_lighting.frag");
    std::fs::write(
        &frag,
        "#include \"interface.glsl\"\n#include \"lighting.glsl\"\n#include \"helpers.glsl\"\n\
         layout(location = 0) in vec3 v_position;\nlayout(location = 1) in vec3 v_normal;\n\
         layout(location = 0) out vec4 out_color;\n\
         void main() {\n\
             vec3 N = normalize(v_normal);\n\
             if (object.two_sided != 0 && !gl_FrontFacing) { N = -N; }\n\
             out_color = vec4(shade(v_position, N), 1.0);\n\
         }\n",
    )
    .unwrap();
    let (out, _) = grade(dir.path(), "--frag", &frag, &[]);
    assert_passed(&out);
    // An include found nowhere names the including line.
    std::fs::write(&frag, "#include \"lightning.glsl\"\nvoid main() {}\n").unwrap();
    let (out, _) = grade(dir.path(), "--frag", &frag, &[]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("uses_lighting.frag:1:1: error: cannot include"),
        "{stderr}"
    );
}

/// A student's own light loop built from lighting.glsl's helpers as the template names them
/// (`light_vector(light, P, d)`, `radial_attenuation(light, d)`: the kind tested at run time,
/// whatever order vkshade stores the lights in) passes every grading scene.
#[test]
fn a_loop_over_the_lights_with_the_helpers_passes() {
    let dir = tempfile::tempdir().unwrap();
    let frag = dir.path().join("helpers.frag");
    std::fs::write(
        &frag,
        "#include \"interface.glsl\"\n#include \"lighting.glsl\"\n\
         layout(location = 0) in vec3 v_position;\nlayout(location = 1) in vec3 v_normal;\n\
         layout(location = 0) out vec4 out_color;\n\
         void main() {\n\
             vec3 P = v_position;\n\
             vec3 N = surface_normal(v_normal, P);\n\
             if (object.two_sided != 0 && !gl_FrontFacing) { N = -N; }\n\
             vec3 V = view_vector(P);\n\
             vec3 I = emission_term() + ambient_term();\n\
             for (int l = 0; l < frame.light_count; l++) {\n\
                 Light light = frame.lights[l];\n\
                 float d;\n\
                 vec3 L = light_vector(light, P, d);\n\
                 float N_dot_L = dot(N, L);\n\
                 float f = radial_attenuation(light, d) * angular_attenuation(light, L);\n\
                 I += f * (diffuse_term(light.intensity.rgb, N_dot_L)\n\
                       + specular_term(light.intensity.rgb, N, L, V, N_dot_L));\n\
             }\n\
             out_color = vec4(I, 1.0);\n\
         }\n",
    )
    .unwrap();
    let (out, _) = grade(dir.path(), "--frag", &frag, &[]);
    assert_passed(&out);
}

/// `--vert` alone replaces the vertex stage of the Gouraud pipeline.
#[test]
fn a_gouraud_vertex_shader_is_graded_against_vertex_lit() {
    let dir = tempfile::tempdir().unwrap();
    let vert = dir.path().join("gouraud.vert");
    let source = "#include \"interface.glsl\"\n#include \"lighting.glsl\"\n\
        layout(location = 0) in vec3 in_position;\nlayout(location = 1) in vec3 in_normal;\n\
        layout(location = 0) out vec3 v_shade;\nlayout(location = 1) out vec3 v_back_shade;\n\
        void main() {\n    vec4 P = object.model_view * vec4(in_position, 1.0);\n\
        vec3 N = normalize(mat3(object.normal_matrix) * in_normal);\n\
        v_shade = phong_illumination(P.xyz, N);\n    v_back_shade = object.two_sided != 0 ? phong_illumination(P.xyz, -N) : vec3(0.0);\n\
        gl_Position = frame.projection * P;\n}\n";
    std::fs::write(&vert, source).unwrap();
    let (out, _) = grade(dir.path(), "--vert", &vert, &["--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["method"], "gouraud");
    assert_eq!(report["replaces"][0], "vertex_lit.vert");
    // Forgetting v_back_shade, which vertex_lit.frag reads, is an interface error.
    std::fs::write(
        &vert,
        source
            .replace("layout(location = 1) out vec3 v_back_shade;\n", "")
            .replace(
                "    v_back_shade = object.two_sided != 0 ? phong_illumination(P.xyz, -N) : vec3(0.0);\n",
                "",
            ),
    )
    .unwrap();
    let (out, _) = grade(dir.path(), "--vert", &vert, &[]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("vertex_lit.frag reads vec3 v_back_shade at location 1, but this shader does not write it"), "{stderr}");
}

/// `--pipeline gouraud --frag` replaces the fragment stage of the Gouraud pipeline: the vertex
/// shade as the colour passes; the shade's channels swapped fail, with a heatmap.
#[test]
fn a_gouraud_fragment_shader_is_graded_against_vertex_lit() {
    let dir = tempfile::tempdir().unwrap();
    let frag = dir.path().join("gouraud.frag");
    let source = "#include \"interface.glsl\"\nlayout(location = 0) in vec3 v_shade;\n\
        layout(location = 1) in vec3 v_back_shade;\nlayout(location = 0) out vec4 out_color;\n\
        void main() {\n    out_color = vec4(v_shade, 1.0);\n\
        if (object.two_sided != 0 && !gl_FrontFacing) { out_color = vec4(v_back_shade, 1.0); }\n}\n";
    std::fs::write(&frag, source).unwrap();
    let (out, out_dir) = grade(
        dir.path(),
        "--frag",
        &frag,
        &["--pipeline", "gouraud", "--json"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["method"], "gouraud");
    assert_eq!(report["replaces"][0], "vertex_lit.frag");
    assert!(!out_dir.exists(), "a passing shader writes no heatmap");
    std::fs::write(
        &frag,
        source.replace("vec4(v_shade, 1.0)", "vec4(v_shade.bgr, 1.0)"),
    )
    .unwrap();
    let (out, out_dir) = grade(dir.path(), "--frag", &frag, &["--pipeline", "gouraud"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(out_dir.exists(), "a failing shader writes its heatmaps");
    // Without --pipeline, --frag means Phong: location 0 is then v_position, which the names
    // tell apart from v_shade (both are vec3).
    let (out, _) = grade(dir.path(), "--frag", &frag, &[]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains(
            "reads vec3 v_shade at location 0, but fragment_lit.vert writes vec3 v_position there"
        ),
        "{stderr}"
    );
}

#[test]
fn the_template_compiles_and_is_not_finished() {
    let dir = tempfile::tempdir().unwrap();
    let (out, _) = grade(
        dir.path(),
        "--frag",
        &repo_path("docs/student-template.frag"),
        &[],
    );
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}{}", text(&out.stderr));
    assert!(
        stdout.contains("FAIL directional"),
        "no specular yet: {stdout}"
    );
}

#[test]
fn grade_on_a_folder_of_scenes() {
    let dir = tempfile::tempdir().unwrap();
    let scenes = dir.path().join("scenes");
    std::fs::create_dir(&scenes).unwrap();
    std::fs::copy(repo_path("scenes/sphere.toml"), scenes.join("sphere.toml")).unwrap();
    let (out, _) = grade(
        dir.path(),
        "--frag",
        &student("correct.frag"),
        &["--scenes", scenes.to_str().unwrap()],
    );
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    assert!(
        stdout.contains("PASS sphere:") && stdout.contains("all 1 scenes pass"),
        "{stdout}"
    );
    let (out, _) = grade(
        dir.path(),
        "--frag",
        &student("correct.frag"),
        &["--scenes", dir.path().join("none").to_str().unwrap()],
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("cannot read the folder"));
}

/// A `--scenes` folder whose scene has no objects, or whose objects cover no pixel, is an error:
/// any shader would pass it.
#[test]
fn a_grading_scene_without_a_covered_pixel_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "empty.toml",
            "",
            "empty.toml: no object of the scene covers a pixel (it has no objects)",
        ),
        (
            "no_objects.toml",
            "[image]\nwidth = 16\nheight = 16\n[[lights]]\nkind = \"directional\"\ndirection = [0, 0, -1]\n",
            "no_objects.toml: no object of the scene covers a pixel (it has no objects)",
        ),
        (
            "out_of_view.toml",
            "[image]\nwidth = 16\nheight = 16\n[[objects]]\nmesh = { sphere = { segments = 8 } }\n\
             transform = { translate = [0, 0, 10] }\n",
            "out_of_view: no object of the scene covers a pixel (the reference shows the background everywhere)",
        ),
    ];
    for (file, scene, says) in cases {
        let scenes = dir.path().join(file.replace('.', "_"));
        std::fs::create_dir(&scenes).unwrap();
        std::fs::write(scenes.join(file), scene).unwrap();
        let (out, out_dir) = grade(
            dir.path(),
            "--frag",
            &student("correct.frag"),
            &["--scenes", scenes.to_str().unwrap()],
        );
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{file}: {stderr}");
        assert!(stderr.contains(says), "{file}: {stderr}");
        assert!(!text(&out.stdout).contains("PASS"), "{file}");
        assert!(!out_dir.exists());
    }
}

/// `#include` stays inside the shader's folder: no absolute path, no `..` above it, no link out
/// of it, no FIFO or device; and no message quotes a line of a file outside it.
#[cfg(unix)]
#[test]
fn includes_cannot_leave_the_shaders_folder_or_echo_other_files() {
    let dir = tempfile::tempdir().unwrap();
    let secret = dir.path().join("secret.txt");
    std::fs::write(&secret, "the secret first line\nvoid main() {}\n").unwrap();
    let folder = dir.path().join("student");
    std::fs::create_dir_all(folder.join("sub")).unwrap();
    std::os::unix::fs::symlink(&secret, folder.join("link.glsl")).unwrap();
    let fifo = folder.join("fifo.glsl");
    let c = std::ffi::CString::new(fifo.as_os_str().as_encoded_bytes()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    std::fs::write(
        folder.join("sub/inner.glsl"),
        "#include \"../../secret.txt\"\n",
    )
    .unwrap();
    let frag = folder.join("my.frag");
    let cases = [
        ("../secret.txt", "it leads out of the shader's folder"),
        (
            "sub/../../secret.txt",
            "it leads out of the shader's folder",
        ),
        (
            secret.to_str().unwrap(),
            "an include is a path relative to the including file",
        ),
        (
            "/etc/passwd",
            "an include is a path relative to the including file",
        ),
        (
            "link.glsl",
            "it is a link that leads out of the shader's folder",
        ),
        ("fifo.glsl", "is a FIFO (named pipe), not a regular file"),
        (
            "/dev/zero",
            "an include is a path relative to the including file",
        ),
        (
            "sub/inner.glsl",
            "inner.glsl:1:1: error: cannot include \"../../secret.txt\"",
        ),
    ];
    for (name, says) in cases {
        std::fs::write(&frag, format!("#include \"{name}\"\nvoid main() {{}}\n")).unwrap();
        let started = std::time::Instant::now();
        let (out, _) = grade(dir.path(), "--frag", &frag, &[]);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{name}: {stderr}");
        assert!(stderr.contains(says), "{name}: {stderr}");
        assert!(!stderr.contains("secret first line"), "{name}: {stderr}");
        // Generous: a FIFO must not block (it would hang forever).
        assert!(started.elapsed().as_secs() < 60, "{name}");
    }
    // A file in a subfolder, reached through `..` that stays inside, is fine.
    std::fs::write(
        folder.join("sub/inner.glsl"),
        "#include \"../helpers.glsl\"\n",
    )
    .unwrap();
    std::fs::write(
        folder.join("helpers.glsl"),
        "vec3 helper() { return vec3(1.0); }\n",
    )
    .unwrap();
    std::fs::write(
        &frag,
        "#include \"sub/inner.glsl\"\nlayout(location = 0) out vec4 out_color;\n\
         void main() { out_color = vec4(helper(), 1.0); }\n",
    )
    .unwrap();
    let out = vkshade()
        .args(["render", "scenes/sphere.toml", "-o"])
        .arg(dir.path().join("x.png"))
        .arg("--frag")
        .arg(&frag)
        .args(["--width", "16", "--height", "16"])
        .current_dir(repo_path(""))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
}
