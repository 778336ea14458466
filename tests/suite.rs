//! `vkshade test` as another project's CI uses it, on a copy of `examples/golden-ci`: the suite
//! passes with the committed goldens; a planted defect fails exactly its test in the exit code,
//! the JUnit file and the HTML report; `--bless` writes only what changed, with the bytes
//! `vkshade render` writes; a missing golden, a broken scene and a shader that does not compile
//! are each their own test's failure while the others still run; per-driver goldens and tables.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::{repo_path, vkshade};

/// A fresh copy of the example project's scenes, goldens and shader.
fn project() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let scenes = dir.path().join("scenes");
    copy_dir(&repo_path("examples/golden-ci/scenes"), &scenes);
    (dir, scenes)
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}

/// `vkshade test ARGS` in `dir`.
fn test(dir: &Path, args: &[&str]) -> Output {
    vkshade()
        .current_dir(dir)
        .arg("test")
        .args(args)
        .output()
        .expect("run vkshade test")
}

/// `vkshade render ARGS -o OUT` in `dir`.
fn render(dir: &Path, args: &[&str], out: &Path) -> Output {
    vkshade()
        .current_dir(dir)
        .arg("render")
        .args(args)
        .arg("-o")
        .arg(out)
        .output()
        .expect("run vkshade render")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Every file under `dir` with its bytes.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files.extend(snapshot(&path));
        } else {
            let bytes = std::fs::read(&path).unwrap();
            files.push((path, bytes));
        }
    }
    files.sort();
    files
}

/// Replaces `from` by `to` in the file at `path`.
fn edit(path: &Path, from: &str, to: &str) {
    let before = std::fs::read_to_string(path).unwrap();
    assert!(before.contains(from), "{} has no {from:?}", path.display());
    std::fs::write(path, before.replacen(from, to, 1)).unwrap();
}

#[test]
fn the_example_project_passes_and_a_planted_defect_fails_exactly_its_test() {
    let (dir, scenes) = project();
    let out = test(dir.path(), &["scenes", "--junit", "junit.xml"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("6 passed, 0 failed, 0 errors, 0 skipped"),
        "{}",
        text(&out.stdout)
    );
    let junit = std::fs::read_to_string(dir.path().join("junit.xml")).unwrap();
    assert_eq!(junit.matches("<testcase ").count(), 6, "{junit}");
    assert!(junit.contains("failures=\"0\""), "{junit}");
    let index = std::fs::read_to_string(dir.path().join("vkshade-report/index.html")).unwrap();
    assert!(index.contains("6 passed"), "{index}");

    // The defect: the sphere's diffuse red a little darker (the kind of change a refactor makes
    // by mistake), too small to see at a glance, but a drift over the whole sphere.
    edit(
        &scenes.join("phong_sphere.toml"),
        "kd = [0.6, 0.15, 0.1]",
        "kd = [0.57, 0.15, 0.1]",
    );
    let goldens_before = snapshot(&scenes);
    let out = test(dir.path(), &["scenes", "--junit", "junit.xml"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let stderr = text(&out.stderr);
    assert!(stderr.contains("FAIL phong_sphere: "), "{stderr}");
    assert_eq!(stderr.matches(" FAIL ").count(), 1, "{stderr}");
    assert!(
        text(&out.stdout).contains("5 passed, 1 failed"),
        "{}",
        text(&out.stdout)
    );
    let junit = std::fs::read_to_string(dir.path().join("junit.xml")).unwrap();
    assert!(junit.contains("failures=\"1\""), "{junit}");
    let failure = junit.find("<failure").expect("a failure element");
    let case = junit[..failure].rfind("<testcase ").unwrap();
    assert!(
        junit[case..failure].contains("name=\"phong_sphere\""),
        "the failure is not phong_sphere's: {junit}"
    );
    // The report: the failure's triptych and render exist and are linked; the passing tests
    // have no images.
    let report = dir.path().join("vkshade-report");
    let index = std::fs::read_to_string(report.join("index.html")).unwrap();
    for file in ["phong_sphere.diff.png", "phong_sphere.actual.png"] {
        assert!(report.join(file).is_file(), "no {file} in the report");
        assert!(index.contains(file), "index.html does not link {file}");
    }
    let images = std::fs::read_dir(&report).unwrap().count();
    assert_eq!(images, 3, "index.html and the failure's two images only");
    // Running the tests never touches a golden.
    assert_eq!(snapshot(&scenes), goldens_before);

    // --bless writes only the changed golden, and then the suite passes.
    let out = test(dir.path(), &["scenes", "--bless"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("BLESSED phong_sphere: wrote"));
    let after = snapshot(&scenes);
    let changed: Vec<_> = goldens_before
        .iter()
        .zip(&after)
        .filter(|(a, b)| a != b)
        .map(|(a, _)| a.0.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(changed, ["phong_sphere.png"]);
    let out = test(dir.path(), &["scenes"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));

    // The blessed golden is the PNG `vkshade render` writes, byte for byte.
    let rendered = dir.path().join("rendered.png");
    let out = render(
        dir.path(),
        &["./scenes/../scenes/phong_sphere.toml"],
        &rendered,
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(
        std::fs::read(&rendered).unwrap(),
        std::fs::read(scenes.join("phong_sphere.png")).unwrap(),
        "bless and render wrote different bytes"
    );
    // `vkshade render` of a scene with [shaders] draws with its own stages, as the test does.
    let out = render(dir.path(), &["scenes/banded.toml"], &rendered);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(
        std::fs::read(&rendered).unwrap(),
        std::fs::read(scenes.join("banded.png")).unwrap(),
        "render did not use the scene's [shaders]"
    );
    let out = render(
        dir.path(),
        &["scenes/banded.toml", "--shading", "flat"],
        &rendered,
    );
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("[shaders]"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn a_missing_golden_a_broken_scene_and_a_broken_shader_fail_their_tests_only() {
    let (dir, scenes) = project();
    std::fs::remove_file(scenes.join("gouraud_coarse.png")).unwrap();
    edit(
        &scenes.join("flat_cube.toml"),
        "cutoff_deg = 35.0",
        "cutoff_deg = \"wide\"",
    );
    edit(
        &scenes.join("shaders/banded.frag"),
        "out_color = vec4(I, 1.0);",
        "out_color = vec4(I, 1.0)",
    );
    let out = test(dir.path(), &["scenes", "--junit", "junit.xml", "--json"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("FAIL gouraud_coarse: no golden:") && stderr.contains("--bless"),
        "{stderr}"
    );
    assert!(
        stderr.contains("ERROR flat_cube: ") && stderr.contains("flat_cube.toml:"),
        "{stderr}"
    );
    assert!(stderr.contains("ERROR banded: "), "{stderr}");
    // The compiler's message, on its line, is in the output and in the JUnit file.
    assert!(stderr.contains("banded.frag:"), "{stderr}");
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["schema"], 1);
    assert_eq!(json["passed"], false);
    let verdicts: Vec<(String, String)> = json["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["name"].as_str().unwrap().to_string(),
                r["verdict"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    assert_eq!(
        verdicts,
        [
            ("banded", "error"),
            ("flat_cube", "error"),
            ("float_sphere", "pass"),
            ("gouraud_coarse", "fail"),
            ("phong_sphere", "pass"),
            ("toon_outline", "pass"),
        ]
        .map(|(a, b)| (a.to_string(), b.to_string()))
    );
    let junit = std::fs::read_to_string(dir.path().join("junit.xml")).unwrap();
    assert!(
        junit.contains("errors=\"2\"") && junit.contains("failures=\"1\""),
        "{junit}"
    );
    // The missing golden's render is in the report, ready to be looked at and blessed.
    assert!(
        dir.path()
            .join("vkshade-report/gouraud_coarse.actual.png")
            .is_file()
    );
    assert!(!scenes.join("gouraud_coarse.png").exists());
}

#[test]
fn per_driver_goldens_and_tables() {
    let (dir, scenes) = project();
    // A golden of the driver's own family wins over the shared one: a wrong one fails.
    std::fs::copy(
        scenes.join("banded.png"),
        scenes.join("gouraud_coarse.lavapipe.png"),
    )
    .unwrap();
    let family = driver_family();
    if family != "lavapipe" {
        std::fs::rename(
            scenes.join("gouraud_coarse.lavapipe.png"),
            scenes.join(format!("gouraud_coarse.{family}.png")),
        )
        .unwrap();
    }
    let out = test(dir.path(), &["scenes", "--filter", "gouraud"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains(&format!("gouraud_coarse.{family}.png")));
    assert!(text(&out.stdout).contains("0 passed, 1 failed"));

    // A table can skip a test on this driver, and loosen its tolerance there only.
    let scene = scenes.join("gouraud_coarse.toml");
    let original = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(
        &scene,
        format!("{original}\n[test.drivers.{family}]\nskip = \"a reason\"\n"),
    )
    .unwrap();
    let out = test(dir.path(), &["scenes", "--filter", "gouraud"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains(&format!(
        "SKIP gouraud_coarse: skipped on {family}: a reason"
    )));

    // `golden = "own"` without such a golden is a missing golden; --bless writes it there.
    std::fs::remove_file(scenes.join(format!("gouraud_coarse.{family}.png"))).unwrap();
    std::fs::write(
        &scene,
        format!("{original}\n[test.drivers.{family}]\ngolden = \"own\"\n"),
    )
    .unwrap();
    let out = test(dir.path(), &["scenes", "--filter", "gouraud"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let out = test(dir.path(), &["scenes", "--filter", "gouraud", "--bless"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(
        std::fs::read(scenes.join(format!("gouraud_coarse.{family}.png"))).unwrap(),
        std::fs::read(scenes.join("gouraud_coarse.png")).unwrap(),
        "the driver's own golden is the same render"
    );
}

/// The driver family of the device the tests render on (as `vkshade info --json` says).
fn driver_family() -> String {
    let out = vkshade().args(["info", "--json"]).output().unwrap();
    let info: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let used = info["used"].as_u64().unwrap() as usize;
    info["devices"][used]["driver_family"]
        .as_str()
        .unwrap()
        .to_string()
}

#[test]
fn goldens_elsewhere_shards_and_the_suite_that_cannot_run() {
    let (dir, scenes) = project();
    // --goldens: the same relative names under another folder.
    let goldens = dir.path().join("goldens");
    std::fs::create_dir(&goldens).unwrap();
    for entry in std::fs::read_dir(&scenes).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "png" || e == "exr") {
            std::fs::rename(&path, goldens.join(path.file_name().unwrap())).unwrap();
        }
    }
    let out = test(
        dir.path(),
        &["scenes", "--goldens", "goldens", "--no-report"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(!dir.path().join("vkshade-report").exists());
    // Two shards run every test once.
    let mut names = Vec::new();
    for shard in ["0/2", "1/2"] {
        let out = test(
            dir.path(),
            &[
                "scenes",
                "--goldens",
                "goldens",
                "--shard",
                shard,
                "--json",
                "--no-report",
            ],
        );
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        for r in json["results"].as_array().unwrap() {
            names.push(r["name"].as_str().unwrap().to_string());
        }
    }
    names.sort();
    assert_eq!(names.len(), 6, "{names:?}");
    names.dedup();
    assert_eq!(names.len(), 6, "{names:?}");

    // Exit 2: nothing to test, a path that is not there, a report folder that is not a report.
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let out = test(dir.path(), &["empty"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("no tests"),
        "{}",
        text(&out.stderr)
    );
    let out = test(dir.path(), &["missing"]);
    assert_eq!(out.status.code(), Some(2));
    let precious = dir.path().join("precious");
    std::fs::create_dir(&precious).unwrap();
    std::fs::write(precious.join("notes.txt"), "mine").unwrap();
    let out = test(
        dir.path(),
        &["scenes", "--goldens", "goldens", "--report", "precious"],
    );
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert_eq!(
        std::fs::read_to_string(precious.join("notes.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn a_drift_failure_marks_its_window_in_the_report() {
    let (dir, scenes) = project();
    // A shift too small for a blob but over the whole sphere: the drift names a window.
    edit(
        &scenes.join("phong_sphere.toml"),
        "kd = [0.6, 0.15, 0.1]",
        "kd = [0.585, 0.15, 0.1]",
    );
    let out = test(dir.path(), &["scenes", "--filter", "phong", "--json"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let result = &json["results"][0];
    assert!(
        result["reason"]
            .as_str()
            .unwrap()
            .contains("on average around"),
        "{result}"
    );
    let drift = &result["comparison"]["drift"];
    let (x, y) = (
        drift["x"].as_u64().unwrap() as u32,
        drift["y"].as_u64().unwrap() as u32,
    );
    let triptych = dir
        .path()
        .join("vkshade-report")
        .join(result["triptych"].as_str().unwrap());
    let picture = vkshade::image::read_png(&triptych).unwrap();
    let magenta = vkshade::image::compare::DRIFT_COLOUR;
    // The window's frame is one pixel outside it, in the expected panel.
    let at = |px: u32, py: u32| picture.pixels[(py * picture.width + px) as usize];
    assert_eq!(at(x.saturating_sub(1), y.saturating_sub(1)), magenta);
    assert_eq!(at(x + 8, y + 8), magenta);
    assert_ne!(
        at(x + 3, y + 3),
        magenta,
        "the window's inside is the image"
    );
}
