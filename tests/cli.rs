//! The command line as a user meets it: successful renders, `info`, and every kind of bad input
//! (one line on stderr, the right exit code, no output file created or clobbered).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::{repo_path, vkshade};

fn run(command: &mut Command) -> Output {
    command.output().expect("run vkshade")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn example() -> PathBuf {
    repo_path("scenes/sphere.toml")
}

/// A scene file with `text` in a fresh temporary folder, and a path for the output beside it.
fn scene_file(text: &str) -> (tempfile::TempDir, PathBuf, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("bad.toml");
    std::fs::write(&scene, text).unwrap();
    let out = dir.path().join("out.png");
    (dir, scene, out)
}

/// Asserts exit code 1, exactly one line on stderr containing every one of `expected`, and no
/// output file.
fn assert_fails(out: &Output, output_file: &Path, expected: &[&str]) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(1), "exit code; stderr: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "one line expected, got:\n{err}"
    );
    for e in expected {
        assert!(err.contains(e), "stderr should contain {e:?}: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        !output_file.exists(),
        "{} should not exist",
        output_file.display()
    );
}

#[test]
fn renders_a_png_with_metadata() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sphere.png");
    let result = run(vkshade()
        .arg("render")
        .arg(example())
        .arg("-o")
        .arg(&out)
        .args(["--width", "96", "--height", "64"]));
    assert!(result.status.success(), "{}", stderr(&result));
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&out).unwrap()));
    let reader = decoder.read_info().unwrap();
    let info = reader.info();
    assert_eq!((info.width, info.height), (96, 64));
    let text: Vec<(String, String)> = info
        .uncompressed_latin1_text
        .iter()
        .map(|t| (t.keyword.clone(), t.text.clone()))
        .collect();
    let get = |k: &str| {
        text.iter()
            .find(|t| t.0 == k)
            .map(|t| t.1.clone())
            .unwrap_or_default()
    };
    assert_eq!(
        get("Software"),
        format!("vkshade {}", env!("CARGO_PKG_VERSION"))
    );
    assert!(get("Device").contains("llvmpipe"), "{text:?}");
    assert!(get("Scene").ends_with("sphere.toml"), "{text:?}");
    // The centre pixel is the lit sphere, not the black background.
    let image = vkshade::image::read_png(&out).unwrap();
    assert!(image.at(48, 32)[0] > 100, "{:?}", image.at(48, 32));
}

#[test]
fn renders_a_linear_float_exr_with_gouraud_and_the_size_given() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sphere.exr");
    let result = run(vkshade()
        .arg("render")
        .arg(example())
        .arg("-o")
        .arg(&out)
        .args([
            "--shading",
            "gouraud",
            "--width",
            "80",
            "--height",
            "60",
            "--quiet",
        ]));
    assert!(result.status.success(), "{}", stderr(&result));
    assert!(
        result.stderr.is_empty(),
        "--quiet prints nothing: {}",
        stderr(&result)
    );
    let image = vkshade::image::read_exr(&out).unwrap();
    assert_eq!((image.width, image.height), (80, 60));
    assert!(!image.has_non_finite());
    let centre = image.at(40, 30);
    assert!(
        centre[0] > 0.1 && centre[0] < 2.0 && centre[3] == 1.0,
        "{centre:?}"
    );
    // The vertex shader lights the vertices as the default compute pass does.
    let in_vertex_shader = dir.path().join("vertex_shader.exr");
    let result = run(vkshade()
        .arg("render")
        .arg(example())
        .arg("-o")
        .arg(&in_vertex_shader)
        .args(["--shading", "gouraud", "--width", "80", "--height", "60"])
        .args(["--quiet", "--vertex-shader-lighting"]));
    assert!(result.status.success(), "{}", stderr(&result));
    let other = vkshade::image::read_exr(&in_vertex_shader).unwrap();
    let worst = common::max_channel_difference(&image, &other);
    assert!(worst <= 1e-5, "the two paths differ by {worst:.2e}");
}

#[test]
fn outline_vertex_shader_draws_the_same_png_without_the_culling_passes() {
    let dir = tempfile::tempdir().unwrap();
    let toon = common::repo_path("scenes/toon.toml");
    let render = |name: &str, flags: &[&str]| {
        let out = dir.path().join(name);
        let result = run(vkshade()
            .arg("render")
            .arg(&toon)
            .arg("-o")
            .arg(&out)
            .args(["--width", "160", "--height", "80", "--explain"])
            .args(flags));
        assert!(result.status.success(), "{}", stderr(&result));
        (
            std::fs::read(&out).unwrap(),
            String::from_utf8_lossy(&result.stdout).into_owned(),
        )
    };
    let (culled, culled_explained) = render("culled.png", &[]);
    let (whole, whole_explained) = render("whole.png", &["--outline-vertex-shader"]);
    assert!(
        culled_explained.contains("outline_cull.comp"),
        "{culled_explained}"
    );
    assert!(
        !whole_explained.contains("outline_cull.comp") && whole_explained.contains("outline pass"),
        "{whole_explained}"
    );
    assert!(
        culled == whole,
        "the two outline paths wrote different PNGs"
    );
}

#[test]
fn info_lists_lavapipe_and_its_limits() {
    let out = run(vkshade().arg("info"));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        text.contains("llvmpipe") && text.contains("<- used"),
        "{text}"
    );
    assert!(
        text.contains("maxImageDimension2D") && text.contains("maxPushConstantsSize"),
        "{text}"
    );
    assert!(text.contains("Validation layer: on"), "{text}");
}

#[test]
fn help_explains_the_exit_codes() {
    let out = run(vkshade().args(["render", "--help"]));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    assert!(
        text.contains("Exit codes") && text.contains(".exr") && text.contains("--shading"),
        "{text}"
    );
}

#[test]
fn missing_and_unreadable_scenes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png");
    let missing = dir.path().join("nope.toml");
    let result = run(vkshade().arg("render").arg(&missing).arg("-o").arg(&out));
    assert_fails(
        &result,
        &out,
        &["nope.toml", "cannot read the scene", "No such file"],
    );
    let result = run(vkshade().arg("render").arg(dir.path()).arg("-o").arg(&out));
    assert_fails(&result, &out, &["cannot read the scene"]);
    std::fs::write(dir.path().join("binary.toml"), [0xff, 0xfe, 0x00]).unwrap();
    let result = run(vkshade()
        .arg("render")
        .arg(dir.path().join("binary.toml"))
        .arg("-o")
        .arg(&out));
    assert_fails(&result, &out, &["binary.toml", "not UTF-8"]);
}

/// Each bad scene with the error it must produce (file:line:col and the words of the message).
#[test]
fn bad_scenes_name_file_line_and_problem() {
    let cases: &[(&str, &[&str])] = &[
        ("[image\nwidth = 4\n", &["bad.toml:1:", "unclosed table"]),
        (
            "[image]\nwidth = 64\nwidht = 64\n",
            &["bad.toml:3:1", "unknown field `widht`"],
        ),
        (
            "[image]\nwidth = \"big\"\n",
            &["bad.toml:2:9", "invalid type"],
        ),
        ("[image]\nwidth = 0\n", &["bad.toml:2:9", "at least 1"]),
        ("[image]\nheight = -3\n", &["bad.toml:2:10", "at least 1"]),
        ("[camera]\nfov_y_deg = nan\n", &["bad.toml:2:13", "finite"]),
        (
            "[camera]\neye = [0.0, 0.0, inf]\n",
            &["bad.toml:2:", "finite"],
        ),
        (
            "[camera]\neye = [0.0, 0.0]\n",
            &["bad.toml:2:", "invalid length 2"],
        ),
        (
            "[[objects]]\nmesh = { sphere = {} }\nmaterial = \"gold\"\n",
            &["bad.toml:3:12", "unknown material \"gold\""],
        ),
        (
            "[[objects]]\nmesh = { sphere = { segments = 2 } }\n",
            &["bad.toml:2:", "at least 3"],
        ),
        (
            "[[objects]]\nmesh = { cone = {} }\n",
            &["bad.toml:2:", "unknown variant `cone`"],
        ),
        (
            "[[objects]]\nmesh = { sphere = {} }\nshading = \"cel\"\n",
            &["bad.toml:3:", "unknown variant `cel`"],
        ),
        (
            "[[lights]]\nkind = \"point\"\n",
            &["bad.toml:2:8", "needs a `position`"],
        ),
        (
            "[[lights]]\nkind = \"directional\"\ndirection = [0, 0, 0]\n",
            &["bad.toml:3:", "zero vector"],
        ),
        (
            "[[lights]]\nkind = \"point\"\nposition = [0, 0, 1]\nintensity = [-1, 0, 0]\n",
            &["bad.toml:4:", "negative"],
        ),
        (
            "[materials.m]\nshininess = -1\n",
            &["bad.toml:2:", "negative"],
        ),
        (
            "[camera]\nnear = 2.0\nfar = 1.0\n",
            &["bad.toml:3:", "far (1) must be greater than near (2)"],
        ),
        (
            "[camera]\neye = [1, 1, 1]\ntarget = [1, 1, 1]\n",
            &["bad.toml", "same point"],
        ),
        (
            "[[objects]]\nmesh = { sphere = {} }\ntransform = { scale = [1, 0, 1] }\n",
            &["bad.toml:3:23", "scale must not be zero"],
        ),
        (
            "[[objects]]\nmesh = { sphere = {} }\ntransform = { shear = 1 }\n",
            &["bad.toml:3:", "unknown field `shear`"],
        ),
        (
            "[materials.m]\npreset = \"gold\"\n",
            &["bad.toml:2:10", "unknown variant `gold`"],
        ),
        (
            "[[lights]]\nkind = \"spot\"\nposition = [0, 0, 1]\ndirection = [0, 0, -1]\ncutoff_deg = 95\n",
            &["bad.toml:5:14", "between 0 and 90"],
        ),
        (
            "[[lights]]\nkind = \"directional\"\ndirection = [0, 0, -1]\nattenuation = [1, 0, 0]\n",
            &["bad.toml:4:", "directional light has no `attenuation`"],
        ),
        (
            "[[objects]]\nmesh = { obj = \"missing.obj\" }\n",
            &[
                "bad.toml:2:16",
                "cannot load the mesh",
                "missing.obj",
                "No such file",
            ],
        ),
        (
            "[[objects]]\nmesh = { obj = \".\" }\n",
            &["bad.toml:2:16", "is a directory"],
        ),
        (
            "[[objects]]\nmesh = { sphere = {} }\nnormals = \"smooth\"\n",
            &["bad.toml:3:11", "unknown variant `smooth`"],
        ),
        (
            "[[objects]]\nmesh = { sphere = {} }\ncrease_deg = 200\n",
            &["bad.toml:3:14", "between 0 and 180"],
        ),
        (
            "[[objects]]\nmesh = { sphere = {} }\nnormals = \"file\"\ncrease_deg = 30\n",
            &["bad.toml:3:", "computed normals"],
        ),
        (
            "[image]\nmsaa = 2\n",
            &["bad.toml:2:8", "msaa must be 1 or 4"],
        ),
        (
            "[[objects]]\nmesh = { icosphere = { subdivisions = 9 } }\n",
            &["bad.toml:2:", "at most 8"],
        ),
        (
            "[camera]\northo_height = 3.0\n",
            &["bad.toml:2:", "needs projection"],
        ),
    ];
    for (text, expected) in cases {
        let (_dir, scene, out) = scene_file(text);
        let result = run(vkshade().arg("render").arg(&scene).arg("-o").arg(&out));
        assert_fails(&result, &out, expected);
    }
}

#[test]
fn an_image_beyond_the_device_limit_and_memory_is_refused() {
    // Beyond the device's 16384 an image is tiled (tests/reliability.rs); this one's stitched
    // result would need terabytes.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("huge.png");
    let result = run(vkshade()
        .arg("render")
        .arg(example())
        .arg("-o")
        .arg(&out)
        .args(["--width", "1000000", "--height", "1000000"]));
    assert_fails(
        &result,
        &out,
        &["sphere.toml", "1000000x1000000", "host memory"],
    );
}

#[test]
fn no_loader_and_no_device_say_how_to_install_lavapipe() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png");
    let result = run(vkshade()
        .env(
            "VKSHADE_VULKAN_LIBRARY",
            dir.path().join("libvulkan-missing.so"),
        )
        .arg("render")
        .arg(example())
        .arg("-o")
        .arg(&out));
    assert_fails(
        &result,
        &out,
        &[
            "Vulkan loader",
            "apt-get install libvulkan1 mesa-vulkan-drivers",
        ],
    );
    let result = run(vkshade()
        .env("VK_ICD_FILENAMES", dir.path().join("no-driver.json"))
        .env_remove("VKSHADE_VALIDATION")
        .arg("render")
        .arg(example())
        .arg("-o")
        .arg(&out));
    assert_fails(
        &result,
        &out,
        &["no Vulkan device", "apt-get install mesa-vulkan-drivers"],
    );
    let result = run(vkshade()
        .arg("render")
        .arg(example())
        .arg("-o")
        .arg(&out)
        .args(["--device", "voodoo"]));
    assert_fails(&result, &out, &["\"voodoo\"", "llvmpipe"]);
}

#[test]
fn a_failed_render_leaves_an_existing_output_untouched() {
    let (_dir, scene, out) = scene_file("[image]\nwidth = 0\n");
    std::fs::write(&out, b"precious").unwrap();
    let result = run(vkshade().arg("render").arg(&scene).arg("-o").arg(&out));
    assert_eq!(result.status.code(), Some(1));
    assert_eq!(std::fs::read(&out).unwrap(), b"precious");
    let leftovers: Vec<_> = std::fs::read_dir(out.parent().unwrap())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(
        leftovers.is_empty(),
        "temporary files left behind: {leftovers:?}"
    );
}

#[test]
fn a_missing_output_folder_is_an_error_before_rendering() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("no/such/folder/out.png");
    let result = run(vkshade().arg("render").arg(example()).arg("-o").arg(&out));
    assert_fails(&result, &out, &["does not exist"]);
}

#[test]
fn usage_errors_exit_with_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png");
    let cases: Vec<Vec<String>> = vec![
        vec!["render".into(), "--frobnicate".into()],
        vec!["render".into(), example().display().to_string()],
        vec![
            "render".into(),
            example().display().to_string(),
            "-o".into(),
            dir.path().join("out.jpg").display().to_string(),
        ],
        vec![
            "render".into(),
            example().display().to_string(),
            "-o".into(),
            out.display().to_string(),
            "--width".into(),
            "0".into(),
        ],
        vec![
            "render".into(),
            example().display().to_string(),
            "-o".into(),
            out.display().to_string(),
            "--shading".into(),
            "smooth".into(),
        ],
        vec!["paint".into()],
    ];
    for args in cases {
        let result = run(vkshade().args(&args));
        assert_eq!(
            result.status.code(),
            Some(2),
            "{args:?}: {}",
            stderr(&result)
        );
        assert!(!out.exists());
    }
}

#[test]
fn aov_images_are_written_beside_the_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ball.png");
    let result = run(vkshade()
        .arg("render")
        .arg(repo_path("scenes/spot.toml"))
        .arg("-o")
        .arg(&out)
        .args([
            "--width",
            "64",
            "--height",
            "64",
            "--aov",
            "normal,diffuse,r_dot_v",
        ]));
    assert!(result.status.success(), "{}", stderr(&result));
    for name in ["normal", "diffuse", "r_dot_v"] {
        let image = vkshade::image::read_exr(&dir.path().join(format!("ball.{name}.exr"))).unwrap();
        assert_eq!((image.width, image.height), (64, 64));
        assert!(!image.has_non_finite());
    }
    assert!(!dir.path().join("ball.specular.exr").exists());
    let normal = vkshade::image::read_exr(&dir.path().join("ball.normal.exr")).unwrap();
    let n = normal.at(32, 32);
    let length = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    assert!((length - 1.0).abs() < 1e-5 && n[3] == 1.0, "{n:?}");

    let result = run(vkshade()
        .arg("render")
        .arg(example())
        .arg("-o")
        .arg(&out)
        .args(["--aov", "albedo"]));
    assert_eq!(result.status.code(), Some(2), "{}", stderr(&result));
    assert!(stderr(&result).contains("unknown image \"albedo\""));
    let out = dir.path().join("vc.png");
    let result = run(vkshade()
        .arg("render")
        .arg(example())
        .arg("-o")
        .arg(&out)
        .args(["--shading", "vertex-colors", "--aov", "normal"]));
    assert_fails(&result, &out, &["vertex-colors"]);
}

#[test]
fn parameter_tips_are_warnings_once_each_and_quiet_silences_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.png");
    let text = "[materials.hot]\nka = [0.5, 0.5, 0.5]\nkd = [0.6, 0.6, 0.6]\nshininess = 150\n\
                [[objects]]\nmesh = { sphere = {} }\nmaterial = \"hot\"\n\
                [[objects]]\nmesh = { sphere = {} }\nmaterial = \"hot\"\n";
    let (_d, scene, _) = scene_file(text);
    let result = run(vkshade()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .args(["--width", "32", "--height", "32"]));
    assert!(result.status.success(), "{}", stderr(&result));
    let err = stderr(&result);
    let warnings: Vec<&str> = err.lines().filter(|l| l.contains("warning:")).collect();
    assert_eq!(warnings.len(), 3, "{err}");
    assert!(
        warnings[0].contains("bad.toml:1:1") && warnings[0].contains("exceeds 1"),
        "{err}"
    );
    assert!(
        warnings[1].contains("outside [0, 100]") && warnings[2].contains("far above 0.1"),
        "{err}"
    );
    let result = run(vkshade()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .args(["--width", "32", "--height", "32", "--quiet"]));
    assert!(
        result.status.success() && result.stderr.is_empty(),
        "{}",
        stderr(&result)
    );
}

#[test]
fn several_scenes_go_to_a_folder_named_after_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("frames");
    let result = run(vkshade()
        .arg("render")
        .arg(example())
        .arg(repo_path("scenes/toon.toml"))
        .arg("-o")
        .arg(&out)
        .args([
            "--width",
            "48",
            "--height",
            "32",
            "--png-compression",
            "best",
        ]));
    assert!(result.status.success(), "{}", stderr(&result));
    for name in ["sphere.png", "toon.png"] {
        let image = vkshade::image::read_png(&out.join(name)).unwrap();
        assert_eq!((image.width, image.height), (48, 32));
    }
    // Two scenes with the same name would overwrite each other: refused before rendering.
    let result = run(vkshade()
        .arg("render")
        .arg(example())
        .arg(example())
        .arg("-o")
        .arg(&out));
    assert_fails(
        &result,
        &out.join("never.png"),
        &["both be written to sphere.png"],
    );
}

#[test]
fn a_turntable_writes_every_frame_and_turns_the_camera() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("turn");
    let result = run(vkshade()
        .arg("turntable")
        .arg(repo_path("scenes/toon.toml"))
        .arg("-o")
        .arg(&out)
        .args(["--frames", "8", "--width", "64", "--height", "32"]));
    assert!(result.status.success(), "{}", stderr(&result));
    let frames: Vec<_> = (0..8)
        .map(|i| vkshade::image::read_png(&out.join(format!("frame_{i:04}.png"))).unwrap())
        .collect();
    assert!(!out.join("frame_0008.png").exists());
    assert_ne!(frames[0], frames[2], "the camera moved");
    // The turntable's first frame is the scene's own view.
    let single = dir.path().join("single.png");
    let result = run(vkshade()
        .arg("render")
        .arg(repo_path("scenes/toon.toml"))
        .arg("-o")
        .arg(&single)
        .args(["--width", "64", "--height", "32", "-q"]));
    assert!(result.status.success(), "{}", stderr(&result));
    assert_eq!(vkshade::image::read_png(&single).unwrap(), frames[0]);
}
