//! Sizes a scene can ask for: whatever would exhaust memory is refused in one line before
//! anything is allocated, and an image whose attachments do not fit the device is rendered in
//! tiles by itself, with the pixels of a direct render.

mod common;

use std::time::Duration;

use common::process::run;
use common::{repo_path, vkshade};
use vkshade::image::compare::{Tolerance, Units, compare};

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A scene file of the example sphere's lights with `object` as its one object.
fn scene_with(dir: &std::path::Path, image: &str, object: &str) -> std::path::PathBuf {
    let path = dir.join("big.toml");
    std::fs::write(
        &path,
        format!(
            "[image]\n{image}\n[[lights]]\nkind = \"directional\"\ndirection = [-1.0, -1.0, -1.0]\n\
             [[objects]]\n{object}\n"
        ),
    )
    .unwrap();
    path
}

#[test]
fn sizes_that_cannot_fit_are_refused_at_once_in_one_line_with_nothing_written() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "width = 64\nheight = 64",
            "mesh = { sphere = { segments = 60000, rings = 30000 } }",
            "a sphere of 1800.090 M vertices",
        ),
        (
            "width = 64\nheight = 64",
            "mesh = { torus = { segments = 100000, sides = 60000 } }",
            "32-bit indices",
        ),
        (
            "width = 4000000000\nheight = 1",
            "mesh = { sphere = {} }",
            "MiB of host memory",
        ),
    ];
    for (image, object, says) in cases {
        let scene = scene_with(dir.path(), image, object);
        for command in ["render", "check"] {
            let out_file = dir.path().join("out.png");
            let mut command_line = vkshade();
            command_line.arg(command).arg(&scene);
            if command == "render" {
                command_line.arg("-o").arg(&out_file);
            }
            // The ceiling only guards against a hang; what proves that the refusal came before
            // any allocation is the child's peak memory (the meshes asked for need tens of GiB).
            let done = run(command_line, Duration::from_secs(300));
            let err = &done.stderr;
            assert_eq!(done.code, Some(1), "{command} {object}: {err}");
            assert_eq!(err.trim_end().lines().count(), 1, "{command}: {err}");
            assert!(err.contains(says), "{command} {object}: {err}");
            assert!(
                done.peak < 512 << 20,
                "{command} {object}: peak RSS {} MiB",
                done.peak >> 20
            );
            assert!(!out_file.exists(), "{command} wrote something");
        }
    }
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(left.len(), 1, "only the scene file: {left:?}");
}

#[test]
fn an_image_whose_attachments_exceed_the_device_memory_is_tiled_by_itself() {
    let dir = tempfile::tempdir().unwrap();
    let scene = repo_path("scenes/sphere.toml");
    for ext in ["png", "exr"] {
        let direct = dir.path().join(format!("direct.{ext}"));
        let tiled = dir.path().join(format!("tiled.{ext}"));
        let size = ["--width", "600", "--height", "400"];
        let out = vkshade()
            .arg("render")
            .arg(&scene)
            .arg("-o")
            .arg(&direct)
            .args(size)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", text(&out.stderr));
        // A device of 1 MiB: the 600 × 400 frame's attachments (2.7 MiB with their readback,
        // 8.2 MiB for float) no longer fit in one piece.
        let out = vkshade()
            .env("VKSHADE_HEAP_LIMIT_MIB", "1")
            .arg("render")
            .arg(&scene)
            .arg("-o")
            .arg(&tiled)
            .args(size)
            .output()
            .unwrap();
        let err = text(&out.stderr);
        assert!(out.status.success(), "{ext}: {err}");
        if ext == "png" {
            assert!(err.contains("in tiles of"), "{err}");
        }
        let (a, b, units) = if ext == "png" {
            (
                vkshade::image::read_png(&direct).unwrap().to_unit_float(),
                vkshade::image::read_png(&tiled).unwrap().to_unit_float(),
                Units::SrgbEncoded,
            )
        } else {
            (
                vkshade::image::read_exr(&direct).unwrap(),
                vkshade::image::read_exr(&tiled).unwrap(),
                Units::Linear,
            )
        };
        let c = compare(&a, &b, units, &Tolerance::for_units(units)).unwrap();
        assert!(c.passed(), "{ext}: {}", c.verdict());
        assert_eq!(c.over_threshold, 0, "{ext}: a seam? {c}");
    }
}
