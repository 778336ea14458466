//! Reliability through the command line and the library: injected GPU faults, leaks at exit,
//! tiles against a direct render, determinism across lavapipe's thread counts, and Ctrl-C
//! during a turntable.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::{repo_path, vkshade};
use vkshade::image::compare::{self, Tolerance, Units};

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn render(scene: &str, out: &Path, extra: &[&str]) -> Output {
    vkshade()
        .arg("render")
        .arg(repo_path(scene))
        .arg("-o")
        .arg(out)
        .arg("--quiet")
        .args(extra)
        .output()
        .expect("run vkshade")
}

/// Every fault: exit 1, one line naming the scene and the failure, the existing output untouched,
/// no temporary file left, and no validation message (nothing destroyed while in use, no leak).
#[test]
fn injected_gpu_faults_are_one_line_errors_that_leave_the_output_alone() {
    let cases = [
        ("vkQueueSubmit2:device-lost", "VK_ERROR_DEVICE_LOST"),
        ("vkWaitForFences:device-lost", "VK_ERROR_DEVICE_LOST"),
        (
            "vkAllocateMemory:out-of-device-memory",
            "VK_ERROR_OUT_OF_DEVICE_MEMORY",
        ),
        // A later allocation: some objects exist already and must be cleaned up.
        (
            "vkAllocateMemory:out-of-device-memory@4",
            "VK_ERROR_OUT_OF_DEVICE_MEMORY",
        ),
        (
            "vkAllocateMemory:out-of-host-memory",
            "VK_ERROR_OUT_OF_HOST_MEMORY",
        ),
        ("vkWaitForFences:timeout", "did not finish within 120 s"),
    ];
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("frame.png");
    std::fs::write(&out, b"the previous frame").unwrap();
    for (fault, words) in cases {
        let result = vkshade()
            .env("VKSHADE_FAULT", fault)
            .arg("render")
            .arg(repo_path("scenes/sphere.toml"))
            .arg("-o")
            .arg(&out)
            .args(["--width", "64", "--height", "64"])
            .output()
            .unwrap();
        let err = stderr(&result);
        assert_eq!(result.status.code(), Some(1), "{fault}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{fault}: {err}");
        assert!(err.starts_with("vkshade: error: "), "{fault}: {err}");
        assert!(
            err.contains("sphere.toml") && err.contains(words),
            "{fault}: {err}"
        );
        assert_eq!(
            std::fs::read(&out).unwrap(),
            b"the previous frame",
            "{fault}"
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "{fault}");
    }
    // A malformed variable is an error too, not silently ignored.
    let result = vkshade()
        .env("VKSHADE_FAULT", "vkCreateBuffer:device-lost")
        .args(["render"])
        .arg(repo_path("scenes/sphere.toml"))
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(result.status.code(), Some(1));
    assert!(
        stderr(&result).contains("VKSHADE_FAULT"),
        "{}",
        stderr(&result)
    );
}

/// A device and renderer of its own: render scenes of every kind, drop everything, and the
/// layer (which reports undestroyed objects while the device and instance are destroyed) has
/// said nothing.
#[test]
fn nothing_is_leaked_when_the_device_and_instance_are_destroyed() {
    use vkshade::gpu::{Device, InstanceOptions};
    use vkshade::render::{RenderOptions, Renderer, TargetFormat};
    let options = InstanceOptions::default().with_validation(true);
    let device = Device::open(&options, Some("llvmpipe")).expect("lavapipe");
    assert!(device.instance.validating());
    let log = device.instance.validation_log_handle();
    let mut renderer = Renderer::new(&device).expect("renderer");
    for (name, format) in [
        ("scenes/sphere.toml", TargetFormat::Srgb8),
        ("scenes/toon.toml", TargetFormat::Float32),
        ("scenes/materials.toml", TargetFormat::Srgb8),
    ] {
        let mut scene = vkshade::scene::Scene::load(repo_path(name)).unwrap();
        scene.override_with(None, Some(48), Some(40));
        renderer
            .render_frame(&scene, RenderOptions::new(format))
            .unwrap();
        vkshade::tiles::render_tiled(&mut renderer, &scene, RenderOptions::new(format), 16)
            .unwrap();
    }
    drop(renderer);
    drop(device);
    assert_eq!(log.problem_count(), 0, "{:#?}", log.messages());
}

/// The CLI's own teardown: with VKSHADE_VALIDATION=1 every message is echoed to stderr, also
/// those at exit (leaks); a render, a batch and a failed render print none.
#[test]
fn the_command_line_exits_validation_clean() {
    let dir = tempfile::tempdir().unwrap();
    let runs = [
        render(
            "scenes/toon.toml",
            &dir.path().join("a.png"),
            &["--width", "96"],
        ),
        render(
            "scenes/spot.toml",
            &dir.path().join("b.exr"),
            &["--width", "96", "--aov", "all"],
        ),
        vkshade()
            .env("VKSHADE_FAULT", "vkAllocateMemory:out-of-device-memory@6")
            .arg("render")
            .arg(repo_path("scenes/materials.toml"))
            .arg("-o")
            .arg(dir.path().join("c.png"))
            .output()
            .unwrap(),
        vkshade()
            .args([
                "turntable",
                "--frames",
                "3",
                "--width",
                "32",
                "--height",
                "32",
                "-q",
            ])
            .arg(repo_path("scenes/sphere.toml"))
            .arg("-o")
            .arg(dir.path().join("turn"))
            .output()
            .unwrap(),
    ];
    for out in runs {
        let err = stderr(&out);
        assert!(!err.contains("validation"), "{err}");
    }
}

fn read_png_pixels(path: &Path) -> vkshade::image::Srgb8Image {
    vkshade::image::read_png(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `--tile 64` (tiles with a ragged last row and column) against a direct render of the same
/// size: within the golden tolerance, PNG and EXR, no seams.
#[test]
fn tiles_stitch_into_the_direct_render() {
    let dir = tempfile::tempdir().unwrap();
    for scene in [
        "scenes/sphere.toml",
        "scenes/spot.toml",
        "scenes/meshes.toml",
        "scenes/toon.toml",
    ] {
        for (ext, units) in [("png", Units::SrgbEncoded), ("exr", Units::Linear)] {
            let direct = dir.path().join(format!("direct.{ext}"));
            let tiled = dir.path().join(format!("tiled.{ext}"));
            let size = ["--width", "203", "--height", "150"];
            let a = render(scene, &direct, &size);
            assert!(a.status.success(), "{}", stderr(&a));
            let b = render(scene, &tiled, &[&size[..], &["--tile", "64"]].concat());
            assert!(b.status.success(), "{}", stderr(&b));
            let (a, b) = if ext == "png" {
                (
                    read_png_pixels(&direct).to_unit_float(),
                    read_png_pixels(&tiled).to_unit_float(),
                )
            } else {
                (
                    vkshade::image::read_exr(&direct).unwrap(),
                    vkshade::image::read_exr(&tiled).unwrap(),
                )
            };
            assert_eq!((b.width, b.height), (203, 150));
            let tolerance = Tolerance::for_units(units);
            let stats = compare::compare(&a, &b, units, &tolerance).unwrap();
            assert!(stats.passed(), "{scene} {ext}: {}", stats.verdict());
            assert_eq!(stats.over_threshold, 0, "{scene} {ext}: a seam? {stats}");
        }
    }
}

/// Wider than the device's largest image (16384 on lavapipe): tiled automatically.
#[test]
fn an_image_wider_than_the_device_allows_is_tiled() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("wide.png");
    let result = vkshade()
        .arg("render")
        .arg(repo_path("scenes/sphere.toml"))
        .arg("-o")
        .arg(&out)
        .args(["--width", "17000", "--height", "8", "--quiet"])
        .output()
        .unwrap();
    assert!(result.status.success(), "{}", stderr(&result));
    let image = read_png_pixels(&out);
    assert_eq!((image.width, image.height), (17000, 8));
}

/// The same scene renders to the same pixels every time, with 1 or 2 lavapipe threads.
#[test]
fn renders_are_bit_identical_across_runs_and_thread_counts() {
    let dir = tempfile::tempdir().unwrap();
    for scene in ["scenes/materials.toml", "scenes/toon.toml"] {
        let mut images = Vec::new();
        for (i, threads) in ["1", "2", "2"].into_iter().enumerate() {
            let out = dir.path().join(format!("{i}.png"));
            let result = vkshade()
                .env("LP_NUM_THREADS", threads)
                .arg("render")
                .arg(repo_path(scene))
                .arg("-o")
                .arg(&out)
                .args(["--width", "160", "--height", "120", "--quiet"])
                .output()
                .unwrap();
            assert!(result.status.success(), "{}", stderr(&result));
            images.push(read_png_pixels(&out));
        }
        assert!(
            images[0] == images[1],
            "{scene}: LP_NUM_THREADS=1 and =2 differ"
        );
        assert!(images[1] == images[2], "{scene}: two runs differ");
    }
}

/// SIGINT after a few frames of a long turntable: exit 130, every frame written decodes, no
/// temporary file is left, and it stopped early.
#[cfg(unix)]
#[test]
fn ctrl_c_stops_a_turntable_between_frames() {
    stop_a_turntable_with("INT", 130);
}

/// SIGTERM (a service manager, `kill`) and SIGHUP (a closed terminal) stop a turntable as Ctrl-C
/// does: exit 128 + the signal, every frame written complete, no temporary left.
#[test]
fn sigterm_and_sighup_stop_a_turntable_as_ctrl_c_does() {
    stop_a_turntable_with("TERM", 143);
    stop_a_turntable_with("HUP", 129);
}

fn stop_a_turntable_with(signal: &str, code: i32) {
    let dir = tempfile::tempdir().unwrap();
    let frames_dir = dir.path().join("frames");
    let child = vkshade()
        .args([
            "turntable",
            "--frames",
            "5000",
            "--width",
            "64",
            "--height",
            "64",
            "-q",
        ])
        .arg(repo_path("scenes/sphere.toml"))
        .arg("-o")
        .arg(&frames_dir)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    let count = || std::fs::read_dir(&frames_dir).map_or(0, |d| d.count());
    while count() < 5 {
        assert!(started.elapsed().as_secs() < 60, "no frames appeared");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(code), "SIG{signal}: {err}");
    assert!(
        err.contains("interrupted") && err.trim_end().lines().count() == 1,
        "{err}"
    );
    let names: Vec<String> = std::fs::read_dir(&frames_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names.len() >= 5 && names.len() < 5000,
        "{} frames",
        names.len()
    );
    for name in &names {
        assert!(
            name.starts_with("frame_") && name.ends_with(".png"),
            "left behind: {name}"
        );
        let image = read_png_pixels(&frames_dir.join(name));
        assert_eq!((image.width, image.height), (64, 64));
    }
}
