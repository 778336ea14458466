//! `vkshade gallery` regenerates every picture of `docs/`: run it (the binary, on lavapipe with
//! validation on) into a temporary folder and compare each picture with the committed one in
//! `docs/images/` within the golden tolerance for 8-bit images (`Tolerance::SRGB8`).

mod common;

use std::process::Command;

use common::{LAVAPIPE_ICD, repo_path};
use vkshade::gallery::{FIGURES, IMAGES_DIR};
use vkshade::image::compare::{self, Tolerance};
use vkshade::image::{read_png, write_png};

#[test]
fn the_gallery_remakes_every_committed_picture() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("images");
    let result = Command::new(env!("CARGO_BIN_EXE_vkshade"))
        .env("VK_ICD_FILENAMES", LAVAPIPE_ICD)
        .env("VKSHADE_VALIDATION", "1")
        .args(["gallery", "--quiet", "--root"])
        .arg(repo_path(""))
        .arg("-o")
        .arg(&out)
        .output()
        .expect("run vkshade");
    assert!(
        result.status.success(),
        "vkshade gallery failed: {}",
        String::from_utf8_lossy(&result.stderr)
    );
    assert!(result.stderr.is_empty(), "--quiet printed something");

    let failures_dir = repo_path("target/golden-failures");
    let mut failures = Vec::new();
    for figure in FIGURES {
        let name = figure.image;
        let committed = repo_path(&format!("{IMAGES_DIR}/{name}"));
        let Ok(expected) = read_png(&committed) else {
            failures.push(format!(
                "{name}: no committed picture {} (run `vkshade gallery -o {IMAGES_DIR}`)",
                committed.display()
            ));
            continue;
        };
        let actual = read_png(&out.join(name)).expect("the gallery wrote it");
        let (expected, actual_unit) = (expected.to_unit_float(), actual.to_unit_float());
        let tolerance = Tolerance::SRGB8;
        match compare::compare(&expected, &actual_unit, tolerance.threshold, |_, _| true) {
            Ok(stats) if tolerance.accepts(&stats) => {}
            Ok(stats) => {
                std::fs::create_dir_all(&failures_dir).unwrap();
                let stem = name.trim_end_matches(".png");
                let actual_path = failures_dir.join(format!("gallery-{stem}-actual.png"));
                let diff_path = failures_dir.join(format!("gallery-{stem}-difference.png"));
                write_png(&actual_path, &actual, &[]).unwrap();
                let heatmap = compare::heatmap(&expected, &actual_unit, 0.1).unwrap();
                write_png(&diff_path, &heatmap, &[]).unwrap();
                failures.push(format!(
                    "{name} ({}): differs from the committed picture: {stats}\n  actual: {}\n  difference: {}",
                    figure.scene,
                    actual_path.display(),
                    diff_path.display()
                ));
            }
            Err(mismatch) => failures.push(format!("{name} ({}): {mismatch}", figure.scene)),
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} pictures differ (tolerance {:?}; if the change is intended, run `vkshade gallery -o {IMAGES_DIR}` and look at them):\n{}",
        failures.len(),
        FIGURES.len(),
        Tolerance::SRGB8,
        failures.join("\n")
    );
}

#[test]
fn outside_a_checkout_the_gallery_fails_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("images");
    let result = Command::new(env!("CARGO_BIN_EXE_vkshade"))
        .env("VK_ICD_FILENAMES", LAVAPIPE_ICD)
        .args(["gallery", "--root"])
        .arg(dir.path())
        .arg("-o")
        .arg(&out)
        .output()
        .expect("run vkshade");
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("vkshade: error: ") && stderr.contains("not a vkshade checkout"),
        "{stderr}"
    );
    assert!(!out.exists(), "nothing should be written");
}
