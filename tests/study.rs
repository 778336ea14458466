//! `vkshade study` on small images: the errors behave as the notes say they should, the analytic
//! reference agrees with a very fine render, and the CSV has every configuration.

mod common;

use std::sync::OnceLock;

use common::{renderer, repo_path, vkshade};
use vkshade::scene::Scene;
use vkshade::shading::ShadingMethod;
use vkshade::shard::Shard;
use vkshade::study::{self, Study, StudyPlan};

const METHODS: [ShadingMethod; 3] = [
    ShadingMethod::Flat,
    ShadingMethod::Gouraud,
    ShadingMethod::Phong,
];
const SEGMENTS: [u32; 7] = [8, 16, 32, 64, 128, 256, 512];
/// The study's smallest default size. At fine tessellations Phong's remaining error is mostly a
/// handful of grazing pixels at the silhouette, where the ~2e-5 gap between the mesh and the
/// sphere (S = 512) moves the hit point far along the surface; how many there are depends on
/// where pixel centres fall, so on some sizes S = 512 measures worse than S = 256 (by 29 % at
/// 160²). At 128², 192², 256² and above it does not.
const SIZE: u32 = 256;

fn example() -> Scene {
    Scene::load(repo_path("scenes/sphere.toml")).expect("example scene")
}

/// Runs `plan` on the shared lavapipe renderer, failing on any validation message.
fn run(plan: &StudyPlan) -> Study {
    let mut r = renderer();
    let before = r.device().instance.validation_log().messages().len();
    let study =
        study::run(&mut r, &example(), "scenes/sphere.toml", plan, |_, _, _| {}).expect("study");
    let messages = r.device().instance.validation_log().messages();
    assert!(
        messages.len() == before,
        "validation reported:\n{}",
        messages[before..].join("\n")
    );
    study
}

/// Every method and tessellation at one small size, one timed frame each (timing is not tested).
fn the_study() -> &'static Study {
    static STUDY: OnceLock<Study> = OnceLock::new();
    STUDY.get_or_init(|| {
        run(&StudyPlan {
            methods: METHODS.to_vec(),
            segments: SEGMENTS.to_vec(),
            sizes: vec![SIZE],
            frames: 1,
            warmup: 0,
            shard: Shard::ALL,
        })
    })
}

fn rmse(method: ShadingMethod, segments: u32) -> f64 {
    the_study()
        .row(method, segments, SIZE)
        .expect("every configuration has a row")
        .accuracy
        .rmse
}

#[test]
fn error_falls_as_segments_grow_then_stays_down() {
    for method in METHODS {
        let errors: Vec<(u32, f64)> = SEGMENTS.iter().map(|&s| (s, rmse(method, s))).collect();
        eprintln!("{}: {errors:?}", method.name());
        for pair in errors.windows(2) {
            let ((s0, e0), (s1, e1)) = (pair[0], pair[1]);
            if s1 <= 64 {
                assert!(
                    e1 < e0,
                    "{}: RMSE should fall from S = {s0} to {s1}: {errors:?}",
                    method.name()
                );
            } else {
                assert!(
                    e1 <= 1.1 * e0,
                    "{}: RMSE should not rise by more than 10 % from S = {s0} to {s1}: {errors:?}",
                    method.name()
                );
            }
        }
    }
}

#[test]
fn phong_is_at_most_gouraud_is_at_most_flat_at_equal_segments() {
    for s in SEGMENTS {
        let (f, g, p) = (
            rmse(ShadingMethod::Flat, s),
            rmse(ShadingMethod::Gouraud, s),
            rmse(ShadingMethod::Phong, s),
        );
        assert!(
            p <= g && g <= f,
            "S = {s}: RMSE phong {p:.3e}, gouraud {g:.3e}, flat {f:.3e}"
        );
    }
}

#[test]
fn analytic_reference_agrees_with_a_very_fine_phong_render() {
    let row = the_study()
        .row(ShadingMethod::Phong, 512, SIZE)
        .expect("row");
    let a = row.accuracy;
    assert!(a.compared > 10_000, "only {} pixels compared", a.compared);
    assert!(
        a.rmse <= 2e-3,
        "RMSE {:.3e} (max {:.3e})",
        a.rmse,
        a.max_abs
    );
    // At S = 512 the silhouettes agree but for a handful of pixels.
    assert!(
        a.silhouette * 1000 < a.covered_reference,
        "{} silhouette pixels of {}",
        a.silhouette,
        a.covered_reference
    );
}

#[test]
fn csv_has_every_configuration_and_no_nan() {
    let plan = StudyPlan {
        methods: METHODS.to_vec(),
        segments: vec![8, 24],
        sizes: vec![32, 48],
        frames: 2,
        warmup: 1,
        shard: Shard::ALL,
    };
    let study = run(&plan);
    let dir = tempfile::tempdir().expect("temp dir");
    let written = study::write_outputs(&study, dir.path()).expect("write the study");
    for name in ["study.csv", "study.md", "accuracy_vs_time.png", "strip.png"] {
        let path = dir.path().join(name);
        assert!(written.contains(&path), "{name} not reported written");
        assert!(
            std::fs::metadata(&path).is_ok_and(|m| m.len() > 0),
            "{name} missing"
        );
    }
    let csv = std::fs::read_to_string(dir.path().join("study.csv")).expect("read the CSV");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), plan.configurations(), "{csv}");
    for &method in &plan.methods {
        for &s in &plan.segments {
            for &size in &plan.sizes {
                let found = rows.iter().any(|r| {
                    r[0] == method.name() && r[1] == s.to_string() && r[4] == size.to_string()
                });
                assert!(found, "no row for {} S={s} {size}²:\n{csv}", method.name());
            }
        }
    }
    for row in &rows {
        assert_eq!(row.len(), header.len(), "{row:?}");
        for (name, value) in header.iter().zip(row) {
            assert!(
                !value.is_empty() && !value.to_ascii_lowercase().contains("nan"),
                "{name} = {value:?} in {row:?}"
            );
        }
    }
    // The chart and the strip are PNGs that read back.
    let strip = vkshade::image::read_png(&dir.path().join("strip.png")).expect("strip");
    assert!(strip.width > 4 * 48 && strip.height > 3 * 32);
}

#[test]
fn a_scene_that_is_not_one_sphere_is_refused() {
    let scene = Scene::load(repo_path("scenes/meshes.toml")).expect("scene");
    let mut r = renderer();
    let e = study::run(
        &mut r,
        &scene,
        "scenes/meshes.toml",
        &StudyPlan::quick(),
        |_, _, _| {},
    )
    .expect_err("not a sphere");
    assert!(e.to_string().contains("sphere"), "{e}");
}

#[test]
fn the_command_writes_its_four_files() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("new-folder");
    let result = vkshade()
        .args([
            "study",
            "--sizes",
            "32",
            "--segments",
            "8,16",
            "--frames",
            "1",
        ])
        .args(["--warmup", "0", "--quiet", "--out"])
        .arg(&out)
        .output()
        .expect("run vkshade");
    let err = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(0), "{err}");
    assert!(err.is_empty(), "--quiet prints nothing: {err}");
    for name in ["study.csv", "study.md", "accuracy_vs_time.png", "strip.png"] {
        assert!(out.join(name).is_file(), "{name} missing");
    }
    let csv = std::fs::read_to_string(out.join("study.csv")).expect("CSV");
    assert_eq!(csv.lines().count(), 1 + 3 * 2, "{csv}");
}

#[test]
fn the_command_refuses_bad_input_in_one_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("a-file");
    std::fs::write(&file, "").expect("write");
    let meshes = repo_path("scenes/meshes.toml");
    let cases: Vec<(Vec<std::ffi::OsString>, i32, &str)> = vec![
        (vec!["--scene".into(), meshes.into_os_string()], 1, "sphere"),
        (
            vec!["--scene".into(), dir.path().join("missing.toml").into()],
            1,
            "missing.toml",
        ),
        (vec!["--out".into(), file.clone().into()], 1, "not a folder"),
        (vec!["--segments".into(), "2".into()], 2, "segments"),
        (vec!["--shading".into(), "smooth".into()], 2, "smooth"),
        (vec!["--frames".into(), "0".into()], 2, "frames"),
    ];
    for (args, code, expected) in cases {
        let result = vkshade()
            .arg("study")
            .args(&args)
            .output()
            .expect("run vkshade");
        let err = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(code), "{args:?}: {err}");
        assert!(err.contains(expected), "{args:?}: {err}");
        if code == 1 {
            assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
            assert!(err.starts_with("vkshade: error: "), "{err}");
        }
    }
}
