//! `vkshade gallery` regenerates every picture of `docs/`: run it (the binary, on lavapipe with
//! validation on, or the driver `VK_ICD_FILENAMES` names) into a temporary folder and compare
//! each rendered picture with the committed one in `docs/images/` as the 8-bit goldens are
//! compared (`Tolerance::SRGB8`, the golden harness). The drawn figures it writes have rules of
//! their own ([`judge_drawn`]).

mod common;

use std::path::Path;

use common::{judge_srgb8, repo_path, vkshade};
use vkshade::figures::{DRAWN, Drawn, Picture, Source, draw};
use vkshade::gallery::{FIGURES, IMAGES_DIR};
use vkshade::image::compare::Tolerance;
use vkshade::image::read_png;

/// The rule for a drawn figure the gallery wrote into `out`.
///
/// * Diagrams and charts depend on no render, hence on no driver: the gallery's file must be
///   the committed one exactly (SVG text, or PNG pixels).
/// * A **difference image** (`Source::Difference`, `spot_closeup_difference.png`) is *derived*
///   from two rendered pictures and amplifies their differences by design: it reaches full
///   strength at `full_scale` (0.1 of the 8-bit range, a gain of 10), so a rounding step or a
///   coverage flip of another driver that the default rule forgives in its inputs shows in it
///   ten times as large, off the edges too (on SwiftShader: 1.8 % of its pixels off the edges
///   differ from lavapipe's, while both inputs match). Comparing it with the committed file by
///   the default rule would judge the drivers' harmless rounding, amplified. It is judged through
///   its inputs instead: both must be rendered figures of this same gallery (which the default
///   rule judges against the committed ones, in the test below), and the gallery's picture must
///   be exactly what `figures::draw` makes from the gallery's own inputs. Since
///   `tests/gallery_drawn.rs` holds the committed difference to the committed inputs the same
///   way, a difference image is right on a driver exactly when its inputs are.
fn judge_drawn(drawn: &Drawn, out: &Path) -> Result<(), String> {
    let written = out.join(drawn.image);
    let expected = match drawn.source {
        Source::Difference { first, second, .. } => {
            for input in [first, second] {
                if !FIGURES.iter().any(|f| f.image == input) {
                    return Err(format!("its input {input} is not a rendered figure"));
                }
            }
            // Drawn again from the pictures this run rendered.
            draw(drawn, &repo_path(""), out).map_err(|e| e.to_string())?
        }
        _ => {
            let committed = repo_path(&format!("{IMAGES_DIR}/{}", drawn.image));
            match draw(drawn, &repo_path(""), &repo_path(IMAGES_DIR)) {
                Ok(Picture::Svg(_)) => Picture::Svg(
                    std::fs::read_to_string(&committed)
                        .map_err(|e| format!("{}: {e}", committed.display()))?
                        .replace('\r', ""),
                ),
                Ok(Picture::Png(_)) => Picture::Png(
                    read_png(&committed).map_err(|e| format!("{}: {e}", committed.display()))?,
                ),
                Err(e) => return Err(e.to_string()),
            }
        }
    };
    let same = match &expected {
        Picture::Svg(text) => std::fs::read_to_string(&written).is_ok_and(|w| w == *text),
        Picture::Png(image) => read_png(&written).is_ok_and(|w| w == *image),
    };
    if same {
        Ok(())
    } else if matches!(drawn.source, Source::Difference { .. }) {
        Err("not the difference of the pictures this gallery rendered".to_string())
    } else {
        Err("not the committed file (a drawn figure depends on no driver)".to_string())
    }
}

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
    for drawn in DRAWN {
        if let Err(message) = judge_drawn(drawn, &out) {
            failures.push(format!("{} (drawn): {message}", drawn.image));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} pictures differ (tolerance {:?}; if the change is intended, run `vkshade gallery -o {IMAGES_DIR}` and look at them):\n{}",
        failures.len(),
        FIGURES.len() + DRAWN.len(),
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

/// The drawn figures' rules can fail: a difference image that is not the difference of the
/// gallery's own inputs, and a diagram that is not the committed one.
#[test]
fn a_difference_image_is_judged_by_the_pictures_it_is_drawn_from() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path();
    let images = repo_path(IMAGES_DIR);
    let difference = DRAWN
        .iter()
        .find(|d| matches!(d.source, Source::Difference { .. }))
        .expect("a difference figure");
    let Source::Difference { first, second, .. } = difference.source else {
        unreachable!()
    };
    // Another driver's inputs: the first picture a little brighter everywhere.
    let mut brighter = read_png(&images.join(first)).unwrap();
    for pixel in &mut brighter.pixels {
        pixel[0] = pixel[0].saturating_add(2);
    }
    vkshade::image::write_png(&out.join(first), &brighter, &[]).unwrap();
    std::fs::copy(images.join(second), out.join(second)).unwrap();
    // The committed difference is not theirs.
    std::fs::copy(images.join(difference.image), out.join(difference.image)).unwrap();
    let wrong = judge_drawn(difference, out);
    assert!(wrong.is_err(), "{wrong:?}");
    // Drawn from them, it passes, though it differs from the committed file.
    vkshade::figures::write(difference, &repo_path(""), out).unwrap();
    assert_eq!(judge_drawn(difference, out), Ok(()));
    assert_ne!(
        read_png(&out.join(difference.image)).unwrap(),
        read_png(&images.join(difference.image)).unwrap()
    );

    let diagram = DRAWN
        .iter()
        .find(|d| matches!(d.source, Source::Svg(_)))
        .expect("a diagram");
    vkshade::figures::write(diagram, &repo_path(""), out).unwrap();
    assert_eq!(judge_drawn(diagram, out), Ok(()));
    std::fs::write(out.join(diagram.image), "<svg/>").unwrap();
    assert!(judge_drawn(diagram, out).is_err());
}
