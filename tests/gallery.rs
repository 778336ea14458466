//! `vkshade gallery` regenerates every picture of `docs/`: run it (the binary, on lavapipe with
//! validation on) into a temporary folder and compare each picture with the committed one in
//! `docs/images/` as the 8-bit goldens are compared (`Tolerance::SRGB8`, the golden harness).

mod common;

use common::{judge_srgb8, repo_path, vkshade};
use vkshade::gallery::{FIGURES, IMAGES_DIR};
use vkshade::image::compare::Tolerance;
use vkshade::image::read_png;

#[test]
fn the_gallery_remakes_every_committed_picture() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("images");
    let result = vkshade()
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
        let stem = format!("gallery-{}", name.trim_end_matches(".png"));
        if let Err(message) = judge_srgb8(&stem, &expected, &actual) {
            failures.push(format!("{name} ({}): {message}", figure.scene));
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
    let result = vkshade()
        .env_remove("VKSHADE_VALIDATION")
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
