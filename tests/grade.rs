//! Students' shaders: `vkshade render --frag/--vert` and `vkshade grade`, as a student meets them
//! (exit codes, messages, files written or not).

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::{repo_path, vkshade};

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
    for scene in ["directional", "coarse_point", "spot", "backlight"] {
        assert!(stdout.contains(&format!("PASS {scene}: RMSE")), "{stdout}");
    }
    assert!(stdout.contains("all 4 scenes pass"), "{stdout}");
    assert!(!stdout.contains("FAIL"), "{stdout}");
    assert!(!out_dir.exists(), "no heatmaps when everything passes");
}

/// Each classic mistake fails the scenes built to catch it, with a message that says what the
/// scene tests, the figures, and a heatmap; the other scenes may pass.
#[test]
fn each_wrong_shader_fails_with_a_useful_message() {
    let cases: &[(&str, &[&str], &str)] = &[
        (
            "specular_without_n_dot_l.frag",
            &["backlight"],
            "where N·L <= 0 a light adds nothing",
        ),
        (
            "no_normalize.frag",
            &["coarse_point"],
            "must be renormalized",
        ),
        (
            "no_ambient.frag",
            &["directional", "coarse_point", "spot", "backlight"],
            "ambient",
        ),
        (
            "reflect_wrong_vector.frag",
            &["directional", "backlight"],
            "highlight",
        ),
    ];
    for (file, failing, hint) in cases {
        let dir = tempfile::tempdir().unwrap();
        let (out, out_dir) = grade(dir.path(), "--frag", &student(file), &[]);
        let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
        assert_eq!(out.status.code(), Some(1), "{file}: {stdout}{stderr}");
        assert!(stderr.contains("scene(s) failed"), "{file}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        for scene in *failing {
            let line = stdout
                .lines()
                .find(|l| l.starts_with(&format!("FAIL {scene}: ")))
                .unwrap_or_else(|| panic!("{file} should fail {scene}:\n{stdout}"));
            assert!(
                line.contains("RMSE") && line.contains("max |Δ|") && line.contains(" at ("),
                "{line}"
            );
            assert!(
                line.contains("reference (") && line.contains("yours ("),
                "{line}"
            );
            let heatmap = out_dir.join(format!("{scene}-difference.png"));
            assert!(heatmap.exists(), "{}", heatmap.display());
            let image = vkshade::image::read_png(&heatmap).unwrap();
            assert!(
                image.pixels.iter().any(|p| p[0] > 0),
                "the heatmap shows the error"
            );
        }
        assert!(stdout.contains(hint), "{file}: {stdout}");
        // The failing scenes fail clearly: far outside the tolerance.
        let json = vkshade()
            .arg("grade")
            .arg("--frag")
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
            }
        }
    }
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
    assert_eq!(scenes.len(), 4);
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
    let stats = vkshade::image::compare::compare(&reference, &mine, 1e-3, |_, _| true).unwrap();
    assert!(stats.max_abs <= 1e-3, "{stats}");
    let wrong = render(
        "wrong.exr",
        &["--frag", student("no_ambient.frag").to_str().unwrap()],
    );
    let stats = vkshade::image::compare::compare(&reference, &wrong, 1e-3, |_, _| true).unwrap();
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
         void main() { out_color = vec4(shade(v_position, normalize(v_normal)), 1.0); }\n",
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
        v_shade = phong_illumination(P.xyz, N);\n    v_back_shade = vec3(0.0);\n\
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
            .replace("    v_back_shade = vec3(0.0);\n", ""),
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
        layout(location = 0) out vec4 out_color;\nvoid main() {\n    out_color = vec4(v_shade, 1.0);\n}\n";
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
