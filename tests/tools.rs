//! The tools for CI users: `vkshade diff`, `vkshade check` and `--json` (also on `bench`), as a
//! CI step meets them: exit codes, one-line verdicts and errors, machine-readable output.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::{repo_path, vkshade};
use vkshade::image::{FloatImage, Srgb8Image, write_exr, write_png};

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn gradient(width: u32, height: u32, spot: Option<(u32, u32, u8)>) -> Srgb8Image {
    let mut pixels = Vec::new();
    for y in 0..height {
        for x in 0..width {
            let v = ((x + y) * 4) as u8;
            pixels.push([v, v / 2, 255 - v, 255]);
        }
    }
    let mut image = Srgb8Image {
        width,
        height,
        pixels,
    };
    if let Some((x, y, v)) = spot {
        image.pixels[(y * width + x) as usize] = [v, v, v, 255];
    }
    image
}

fn png(dir: &Path, name: &str, image: &Srgb8Image) -> PathBuf {
    let path = dir.join(name);
    write_png(&path, image, &[]).unwrap();
    path
}

fn diff(args: &[&Path], extra: &[&str]) -> Output {
    vkshade()
        .arg("diff")
        .args(args)
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn diff_of_equal_images_is_a_match() {
    let dir = tempfile::tempdir().unwrap();
    let a = png(dir.path(), "a.png", &gradient(32, 24, None));
    let b = png(dir.path(), "b.png", &gradient(32, 24, None));
    let out = diff(&[&a, &b], &[]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    assert_eq!(stdout.lines().count(), 1, "one-line verdict: {stdout}");
    assert!(stdout.starts_with("match: mean |Δ| 0.000e0"), "{stdout}");
    assert!(stdout.contains("SSIM 1.00000"), "{stdout}");
}

#[test]
fn diff_of_different_images_is_a_mismatch_with_figures_and_a_heatmap() {
    let dir = tempfile::tempdir().unwrap();
    let a = png(dir.path(), "a.png", &gradient(16, 12, None));
    let b = png(dir.path(), "b.png", &gradient(16, 12, Some((5, 7, 0))));
    let heatmap = dir.path().join("heat.png");
    let out = diff(&[&a, &b], &["--heatmap", heatmap.to_str().unwrap()]);
    let stdout = text(&out.stdout);
    // One pixel of 192 is 0.52 %: more than the 0.5 % the golden tests allow.
    assert_eq!(out.status.code(), Some(1), "{stdout}{}", text(&out.stderr));
    assert!(stdout.starts_with("mismatch: "), "{stdout}");
    assert!(stdout.contains("at (5, 7)"), "the worst pixel: {stdout}");
    assert!(stdout.contains("1 of 192 pixels"), "{stdout}");
    // Expected | actual | difference: the difference panel is pale at full scale, black where
    // the images are equal, and the panels show the images themselves.
    let map = vkshade::image::read_png(&heatmap).unwrap();
    let panel = vkshade::image::compare::difference_panel_x(16);
    assert_eq!((map.width, map.height), (panel + 16, 12));
    let pale = map.at(panel + 5, 7);
    assert!(pale[0] > 240 && pale[1] > 240 && pale[2] > 150, "{pale:?}");
    assert_eq!(map.at(panel, 0), [0, 0, 0, 255]);
    assert_eq!(map.at(5, 7), gradient(16, 12, None).at(5, 7));
    assert_eq!(
        map.at(16 + 2 + 5, 7),
        [0, 0, 0, 255],
        "the actual image's spot"
    );
    // A looser tolerance accepts it; a required SSIM can still refuse it.
    let loose = ["--max-over", "0.01", "--max-mean", "0.01"];
    assert_eq!(diff(&[&a, &b], &loose).status.code(), Some(0));
    let strict = [
        "--max-over",
        "0.01",
        "--max-mean",
        "0.01",
        "--min-ssim",
        "0.99999",
    ];
    assert_eq!(diff(&[&a, &b], &strict).status.code(), Some(1));
    // --json: the same figures, machine-readable.
    let out = diff(&[&a, &b], &["--json"]);
    assert_eq!(out.status.code(), Some(1));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["verdict"], "mismatch");
    assert_eq!(report["worst"], serde_json::json!([5, 7]));
    assert_eq!(report["over_threshold"], 1);
    assert_eq!(report["units"], "srgb-encoded");
    assert!(report["ssim"].as_f64().unwrap() < 1.0);
    assert!((report["tolerance"]["threshold"].as_f64().unwrap() - 2.5 / 255.0).abs() < 1e-12);
}

#[test]
fn diff_compares_exr_in_linear_units_and_mixed_inputs_encoded() {
    let dir = tempfile::tempdir().unwrap();
    let float = |v: f32| FloatImage {
        width: 8,
        height: 8,
        pixels: vec![[v, v, v, 1.0]; 64],
    };
    let a = dir.path().join("a.exr");
    let b = dir.path().join("b.exr");
    write_exr(&a, &float(0.5)).unwrap();
    write_exr(&b, &float(0.5005)).unwrap();
    let out = diff(&[&a, &b], &["--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["units"], "linear");
    assert!((report["max_abs"].as_f64().unwrap() - 5e-4).abs() < 1e-6);
    // 0.5 linear is 188/255 encoded: a PNG of that matches the EXR.
    let p = png(
        dir.path(),
        "a.png",
        &Srgb8Image {
            width: 8,
            height: 8,
            pixels: vec![[188, 188, 188, 255]; 64],
        },
    );
    assert_eq!(diff(&[&p, &a], &[]).status.code(), Some(0));
}

#[test]
fn diff_that_cannot_compare_exits_2_with_one_line_and_writes_no_heatmap() {
    let dir = tempfile::tempdir().unwrap();
    let a = png(dir.path(), "a.png", &gradient(32, 24, None));
    let small = png(dir.path(), "small.png", &gradient(16, 24, None));
    let garbage = dir.path().join("garbage.png");
    std::fs::write(&garbage, b"not a png").unwrap();
    let words = dir.path().join("a.txt");
    std::fs::write(&words, b"a few words, not an image").unwrap();
    let heatmap = dir.path().join("heat.png");
    let cases: [(&Path, &str); 5] = [
        (&small, "the images differ in size: 32x24 against 16x24"),
        (&garbage, "garbage.png"),
        (&dir.path().join("missing.png"), "missing.png"),
        (&words, "not an image vkshade reads"),
        (dir.path(), "not a regular file"),
    ];
    for (other, expected) in cases {
        let out = diff(&[&a, other], &["--heatmap", heatmap.to_str().unwrap()]);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        assert!(stderr.starts_with("vkshade: error: "), "{stderr}");
        assert!(stderr.contains(expected), "{expected}: {stderr}");
        assert!(!heatmap.exists());
    }
    let out = diff(&[&a, &small], &["--json"]);
    assert_eq!(out.status.code(), Some(2));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["verdict"], "error");
    // A bad number is refused too.
    assert_eq!(
        diff(&[&a, &a], &["--threshold", "nan"]).status.code(),
        Some(2)
    );
}

#[test]
fn check_validates_a_scene_without_a_device() {
    // No Vulkan driver at all: check still works.
    let no_vulkan = |command: &mut Command| {
        command.env("VK_ICD_FILENAMES", "/nonexistent/icd.json");
    };
    let mut command = vkshade();
    no_vulkan(&mut command);
    let out = command
        .arg("check")
        .arg(repo_path("scenes/gallery/shininess.toml")) // breaks a tip on purpose
        .output()
        .unwrap();
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    assert!(
        stdout.starts_with("ok: 9 object(s), 1 light(s), 2 warning(s)"),
        "{stdout}"
    );
    // Warnings go to stderr with every command's prefix (the verdict stays alone on stdout).
    assert_eq!(stdout.lines().count(), 1, "{stdout}");
    assert!(
        text(&out.stderr).starts_with("vkshade: warning: "),
        "{}",
        text(&out.stderr)
    );
    let mut command = vkshade();
    no_vulkan(&mut command);
    let out = command
        .arg("check")
        .arg(repo_path("scenes/meshes.toml"))
        .arg("--json")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["ok"], true);
    assert!(report["objects"].as_u64().unwrap() > 1);
    assert!(report["warnings"].is_array());
}

#[test]
fn check_fails_a_bad_scene_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("bad.toml");
    std::fs::write(&scene, "[[objects]]\nmesh = { obj = \"missing.obj\" }\n").unwrap();
    let out = vkshade().arg("check").arg(&scene).output().unwrap();
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("vkshade: error: ") && stderr.contains("bad.toml"),
        "{stderr}"
    );
    assert!(stderr.contains("missing.obj"), "{stderr}");
    std::fs::write(&scene, "[camera]\neye = [0.0, 0.0]\n").unwrap();
    let out = vkshade()
        .arg("check")
        .arg(&scene)
        .arg("--json")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["ok"], false);
    assert!(
        report["error"].as_str().unwrap().contains("bad.toml:2:"),
        "{report}"
    );
}

#[test]
fn bench_json_is_machine_readable() {
    let out = vkshade()
        .args([
            "bench",
            "--size",
            "16",
            "--segments",
            "8",
            "--frames",
            "1",
            "--warmup",
            "0",
            "--json",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["suite"], "variants");
    let rows = report["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for row in rows {
        assert!(row["specialized_ms"].as_f64().unwrap() > 0.0, "{row}");
        assert!(row["ratio"].as_f64().unwrap() > 0.0, "{row}");
    }
}

#[test]
fn bench_loading_times_the_users_obj_files() {
    let mesh = repo_path("tests/data/spot/spot_triangulated.obj");
    let out = vkshade()
        .args(["bench", "loading", "--obj"])
        .arg(&mesh)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    let row = stdout
        .lines()
        .find(|l| l.starts_with("| spot_triangulated.obj |"))
        .unwrap_or_else(|| panic!("no row for the file:\n{stdout}"));
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    assert_eq!(cells[2], "5856", "{row}"); // its triangles, as the models README counts them
    let load_ms: f64 = cells[4].parse().unwrap();
    assert!(load_ms > 0.0, "{row}");
    assert!(
        !stdout.contains("icosphere"),
        "only the given file is timed:\n{stdout}"
    );

    // A file that is not there: one line naming it (its cause not repeated), exit 1, no table.
    let out = vkshade()
        .args(["bench", "loading", "--obj", "no-such-mesh.obj"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("no-such-mesh.obj: cannot read"), "{stderr}");
    assert_eq!(stderr.matches("os error").count(), 1, "{stderr}");
    assert!(out.stdout.is_empty(), "{}", text(&out.stdout));

    // --obj belongs to the loading suite.
    let out = vkshade()
        .args(["bench", "frames", "--obj"])
        .arg(&mesh)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("--obj is for `bench loading`"));
}

/// The pattern of `tests/data/images/` (see its README): encoded 8-bit RGB and alpha.
fn pattern(x: u32, y: u32) -> [u8; 4] {
    [
        (x * 16) as u8,
        (y * 20) as u8,
        (255 - x * 8) as u8,
        (128 + x * 8) as u8,
    ]
}

#[test]
fn every_image_format_ci_users_meet_reads_with_its_values() {
    use vkshade::image::compare::Units;
    let linear = |v: u8| vkshade::image::srgb_decode(f64::from(v) / 255.0);
    // (file, format, units, has alpha, grey, the largest error allowed in its units)
    let cases = [
        ("rgb8.png", "PNG", Units::SrgbEncoded, false, false, 1e-6),
        ("rgba8.png", "PNG", Units::SrgbEncoded, true, false, 1e-6),
        ("grey8.png", "PNG", Units::SrgbEncoded, false, true, 1e-6),
        (
            "grey_alpha8.png",
            "PNG",
            Units::SrgbEncoded,
            true,
            true,
            1e-6,
        ),
        (
            "palette8.png",
            "PNG",
            Units::SrgbEncoded,
            false,
            false,
            1e-6,
        ),
        ("rgb16.png", "PNG", Units::SrgbEncoded, false, false, 1e-6),
        ("rgba16.png", "PNG", Units::SrgbEncoded, true, false, 1e-6),
        ("grey16.png", "PNG", Units::SrgbEncoded, false, true, 1e-6),
        (
            "rgb8.jpg",
            "JPEG",
            Units::SrgbEncoded,
            false,
            false,
            12.0 / 255.0,
        ),
        ("rgb8.tif", "TIFF", Units::SrgbEncoded, false, false, 1e-6),
        ("rgb16.tif", "TIFF", Units::SrgbEncoded, false, false, 1e-6),
        ("rgb32f.tif", "TIFF", Units::Linear, false, false, 1e-6),
        ("rgb8.webp", "WebP", Units::SrgbEncoded, false, false, 1e-6),
        // RGBE: the channels share an exponent and 8-bit mantissas: each is within 1/128 of the
        // largest (1 here).
        (
            "rgb.hdr",
            "Radiance HDR",
            Units::Linear,
            false,
            false,
            1.0 / 128.0,
        ),
        ("rgba.exr", "OpenEXR", Units::Linear, true, false, 1e-6),
    ];
    for (file, format, units, alpha, grey, allowed) in cases {
        let path = repo_path(&format!("tests/data/images/{file}"));
        let read = vkshade::image::read_any(&path).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!((read.format, read.units), (format, units), "{file}");
        assert_eq!((read.image.width, read.image.height), (16, 12), "{file}");
        for y in 0..12 {
            for x in 0..16 {
                let p = pattern(x, y);
                let rgb = if grey { [p[0]; 3] } else { [p[0], p[1], p[2]] };
                let want = |v: u8| match units {
                    Units::SrgbEncoded => f64::from(v) / 255.0,
                    Units::Linear => linear(v),
                };
                let got = read.image.at(x, y);
                for c in 0..3 {
                    let error = (f64::from(got[c]) - want(rgb[c])).abs();
                    assert!(error <= allowed, "{file} ({x}, {y}) channel {c}: {got:?}");
                }
                let a = if alpha { f64::from(p[3]) / 255.0 } else { 1.0 };
                assert!(
                    (f64::from(got[3]) - a).abs() < 1e-6,
                    "{file} alpha: {got:?}"
                );
            }
        }
    }
    let one_bit = vkshade::image::read_any(&repo_path("tests/data/images/grey1.png")).unwrap();
    assert_eq!(one_bit.image.at(0, 3), [0.0, 0.0, 0.0, 1.0]);
    assert_eq!(one_bit.image.at(1, 3), [1.0, 1.0, 1.0, 1.0]);

    // `vkshade diff` takes them all: the lossless ones match the 8-bit PNG, float ones compared
    // sRGB-encoded.
    let reference = repo_path("tests/data/images/rgb8.png");
    for file in [
        "palette8.png",
        "rgb16.png",
        "rgb8.tif",
        "rgb16.tif",
        "rgb32f.tif",
        "rgb8.webp",
        "rgb.hdr",
        "rgb8.jpg",
    ] {
        let other = repo_path(&format!("tests/data/images/{file}"));
        let out = diff(&[&reference, &other], &["--json"]);
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(report["schema"], 2, "{file}");
        assert_eq!(report["units"], "srgb-encoded", "{file}");
        // JPEG and RGBE lose precision: compared, whatever the verdict.
        let lossy = file.ends_with(".jpg") || file.ends_with(".hdr");
        if !lossy {
            assert_eq!(out.status.code(), Some(0), "{file}: {report}");
        } else {
            assert!(matches!(out.status.code(), Some(0 | 1)), "{file}: {report}");
        }
    }
}

#[test]
fn a_header_claiming_a_huge_image_is_refused_before_decoding() {
    // A valid 1×1 PNG whose IHDR says 65535 × 65535: refused from the header, at once.
    let dir = tempfile::tempdir().unwrap();
    let small = png(dir.path(), "small.png", &gradient(1, 1, None));
    let mut bytes = std::fs::read(&small).unwrap();
    // IHDR's width and height follow the 8-byte signature, the chunk length and "IHDR".
    bytes[16..24].copy_from_slice(&[0, 0, 0xff, 0xff, 0, 0, 0xff, 0xff]);
    let crc = png_crc(&bytes[12..29]);
    bytes[29..33].copy_from_slice(&crc.to_be_bytes());
    let huge = dir.path().join("huge.png");
    std::fs::write(&huge, &bytes).unwrap();
    let started = std::time::Instant::now();
    let out = diff(&[&small, &huge], &[]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("65535x65535"), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(started.elapsed().as_secs() < 10, "it decoded first");
}

/// The CRC-32 of PNG chunks (ISO 3309).
fn png_crc(bytes: &[u8]) -> u32 {
    let mut crc = 0xffff_ffffu32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                0xedb8_8320 ^ (crc >> 1)
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

#[test]
fn diff_refuses_a_heatmap_that_would_overwrite_an_input_and_bad_limits() {
    let dir = tempfile::tempdir().unwrap();
    let a = png(dir.path(), "a.png", &gradient(8, 8, None));
    let b = png(dir.path(), "b.png", &gradient(8, 8, Some((2, 2, 0))));
    let before = std::fs::read(&a).unwrap();
    // The same file under another name still counts.
    let alias = dir.path().join("sub/../a.png");
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    let out = diff(&[&a, &b], &["--heatmap", alias.to_str().unwrap()]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("would overwrite the input"), "{stderr}");
    assert_eq!(
        std::fs::read(&a).unwrap(),
        before,
        "the golden is untouched"
    );
    for (flag, value) in [
        ("--min-ssim", "nan"),
        ("--min-ssim", "inf"),
        ("--min-ssim", "2"),
        ("--max-edge-share", "1.5"),
        ("--max-drift", "-0.5"),
        ("--max-flip-p95", "nan"),
    ] {
        let out = diff(&[&a, &a], &[&format!("{flag}={value}")]);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{flag} {value}: {stderr}");
        assert!(stderr.contains(flag), "{flag} {value}: {stderr}");
        assert!(out.stdout.is_empty(), "{flag} {value}: no verdict");
    }
}

#[test]
fn diff_reports_nan_as_nan_in_the_verdict_the_json_and_the_triptych() {
    let dir = tempfile::tempdir().unwrap();
    let mut image = FloatImage {
        width: 8,
        height: 8,
        pixels: vec![[0.5, 0.5, 0.5, 1.0]; 64],
    };
    image.pixels[9] = [f32::NAN, 0.5, 0.5, 1.0];
    let a = dir.path().join("nan.exr");
    write_exr(&a, &image).unwrap();
    let heatmap = dir.path().join("heat.png");
    let out = diff(&[&a, &a], &["--heatmap", heatmap.to_str().unwrap()]);
    let stdout = text(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(1),
        "the same NaN file is no match: {stdout}"
    );
    assert!(
        stdout.contains("NaN or infinite values in 1 pixel(s)"),
        "{stdout}"
    );
    assert!(
        !stdout.contains("max |Δ| inf"),
        "NaN is no infinite difference: {stdout}"
    );
    assert!(stdout.contains("SSIM NaN"), "{stdout}");
    let map = vkshade::image::read_png(&heatmap).unwrap();
    let panel = vkshade::image::compare::difference_panel_x(8);
    assert_eq!(
        map.at(panel + 1, 1),
        vkshade::image::compare::NON_FINITE_COLOUR
    );
    let out = diff(&[&a, &a], &["--json"]);
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        report["non_finite"],
        serde_json::json!({"expected": 1, "actual": 1})
    );
}
