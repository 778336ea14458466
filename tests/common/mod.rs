//! Shared by the integration tests: one renderer on lavapipe with validation on, scene helpers,
//! and the golden-image harness.
#![allow(dead_code)]

pub mod process;

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, OnceLock};

use vkshade::gpu::{Device, InstanceOptions};
use vkshade::image::compare::{self, Tolerance, Units};
use vkshade::image::{FloatImage, Srgb8Image, read_exr, read_png, write_exr, write_png};
use vkshade::render::Renderer;
use vkshade::scene::Scene;
use vkshade::shading::ShadingMethod;

/// The Vulkan driver manifest the subprocess tests hand to `vkshade`: the caller's
/// `VK_ICD_FILENAMES` when it is set (CI runs the tests once more on a second Mesa that way),
/// else the system's lavapipe (`/usr/share/vulkan/icd.d/lvp_icd.<arch>.json`), whatever else
/// the machine has.
pub fn vulkan_icd() -> std::ffi::OsString {
    if let Some(chosen) = std::env::var_os("VK_ICD_FILENAMES").filter(|v| !v.is_empty()) {
        return chosen;
    }
    let dir = Path::new("/usr/share/vulkan/icd.d");
    let mut manifests: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|entry| entry.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("lvp_icd") && n.ends_with(".json"))
        })
        .collect();
    manifests.sort();
    manifests
        .into_iter()
        .next()
        .expect(
            "lavapipe's manifest in /usr/share/vulkan/icd.d (apt-get install mesa-vulkan-drivers)",
        )
        .into_os_string()
}

pub fn repo_path(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(relative)
}

/// The device the in-process tests render on: `VKSHADE_TEST_DEVICE` (a part of its name; CI
/// runs some tests once more on SwiftShader that way), else lavapipe ("llvmpipe").
pub fn test_device_name() -> String {
    std::env::var("VKSHADE_TEST_DEVICE")
        .ok()
        .filter(|v| !v.is_empty())
        .unwrap_or_else(|| "llvmpipe".to_string())
}

/// The value the subprocess tests give `VKSHADE_VALIDATION`: the caller's `gpu` (the layer's
/// GPU-assisted validation too), else `1`.
pub fn validation_setting() -> &'static str {
    match std::env::var("VKSHADE_VALIDATION").as_deref() {
        Ok("gpu") => "gpu",
        _ => "1",
    }
}

/// The test binary's renderer: lavapipe (or `VKSHADE_TEST_DEVICE`), validation on (messages
/// kept, not printed; GPU-assisted too with `VKSHADE_VALIDATION=gpu`, and robustBufferAccess2
/// with `VKSHADE_ROBUST_BUFFERS=1`). Tests share it; lavapipe already spreads one frame over
/// every core.
pub fn renderer() -> MutexGuard<'static, Renderer> {
    static RENDERER: OnceLock<Mutex<Renderer>> = OnceLock::new();
    let renderer = RENDERER.get_or_init(|| {
        let from_env = InstanceOptions::from_env();
        let options = from_env.with_validation(true).with_echo_validation(false);
        let name = test_device_name();
        let device = Device::open(&options, Some(&name)).unwrap_or_else(|e| {
            panic!("the tests need the device {name:?} (lavapipe: mesa-vulkan-drivers): {e}")
        });
        assert!(
            device.instance.validating(),
            "the tests need the validation layer (apt-get install vulkan-validationlayers)"
        );
        Mutex::new(Renderer::new(&device).expect("renderer"))
    });
    // A test that panicked while holding the lock left the renderer intact.
    renderer.lock().unwrap_or_else(|e| e.into_inner())
}

/// Fails the calling test if the validation layer said anything during `work`.
pub fn validated<T>(renderer: &mut Renderer, work: impl FnOnce(&mut Renderer) -> T) -> T {
    let before = renderer.device().instance.validation_log().messages().len();
    let result = work(renderer);
    let messages = renderer.device().instance.validation_log().messages();
    let new: Vec<_> = messages[before..].to_vec();
    assert!(new.is_empty(), "validation reported:\n{}", new.join("\n"));
    result
}

pub fn render_float(scene: &Scene) -> FloatImage {
    let mut r = renderer();
    validated(&mut r, |r| r.render_float(scene).expect("render"))
}

/// The largest difference of any channel (alpha included) of any pixel of two images, as the
/// comparison measures it per pixel; infinite where a value is NaN or infinite.
pub fn max_channel_difference(a: &FloatImage, b: &FloatImage) -> f32 {
    a.pixels
        .iter()
        .zip(&b.pixels)
        .map(|(&p, &q)| compare::pixel_difference(p, q).unwrap_or(f64::INFINITY) as f32)
        .fold(0.0f32, f32::max)
}

/// A float render with `options` (its format must be `Float32`).
pub fn render_float_with(scene: &Scene, options: vkshade::render::RenderOptions) -> FloatImage {
    let mut r = renderer();
    let frame = validated(&mut r, |r| r.render_frame(scene, options).expect("render"));
    match frame.color {
        vkshade::image::Rendered::Float(image) => image,
        other => panic!("expected a float image, got {other:?}"),
    }
}

/// Renders each named scene with `a` and with `b` (float targets) and checks that both light
/// the scene (more than 500 lit pixels) and agree on every pixel within 1e-5; `explained` must
/// appear in `a`'s explanation of each scene (the path that `a` takes).
pub fn assert_paths_agree(
    scenes: &[(&str, &Scene)],
    a: vkshade::render::RenderOptions,
    b: vkshade::render::RenderOptions,
    explained: &str,
) {
    for (name, scene) in scenes {
        let explanation = vkshade::render::explain(scene, a).join("\n");
        assert!(explanation.contains(explained), "{explanation}");
        let first = render_float_with(scene, a);
        let second = render_float_with(scene, b);
        let lit = second.pixels.iter().filter(|p| p[0] > 0.0).count();
        assert!(lit > 500, "{name}: {lit} lit pixels");
        let worst = max_channel_difference(&first, &second);
        assert!(worst <= 1e-5, "{name}: the two paths differ by {worst:.2e}");
    }
}

/// A float render with the uber shaders (`--all-effects`).
pub fn render_float_all_effects(scene: &Scene) -> FloatImage {
    let mut r = renderer();
    let options = vkshade::render::RenderOptions::new(vkshade::render::TargetFormat::Float32)
        .with_all_effects(true);
    let frame = validated(&mut r, |r| r.render_frame(scene, options).expect("render"));
    match frame.color {
        vkshade::image::Rendered::Float(image) => image,
        vkshade::image::Rendered::Srgb8(_) => panic!("a float frame was asked for"),
    }
}

pub fn render_srgb8(scene: &Scene) -> Srgb8Image {
    let mut r = renderer();
    validated(&mut r, |r| r.render_srgb8(scene).expect("render"))
}

/// The example scene (scenes/sphere.toml) with the given tessellation, method and size.
pub fn example_sphere(segments: u32, method: ShadingMethod, size: u32) -> Scene {
    let mut scene = Scene::load(repo_path("scenes/sphere.toml")).expect("example scene");
    scene.override_with(Some(method), Some(size), Some(size));
    for object in &mut scene.objects {
        object.mesh = vkshade::scene::MeshSource::Sphere {
            segments,
            rings: (segments / 2).max(2),
            radius: 1.0,
        };
    }
    scene
}

/// Rec. 709 luminance of a linear pixel.
pub fn luminance(p: [f32; 4]) -> f64 {
    0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])
}

/// Where the harness writes what a failing comparison produced.
fn failure_dir() -> PathBuf {
    let dir = repo_path("target/golden-failures");
    std::fs::create_dir_all(&dir).expect("create target/golden-failures");
    dir
}

fn blessing() -> bool {
    std::env::var("VKSHADE_BLESS").is_ok_and(|v| v == "1")
}

/// Compares `actual` with `tests/golden/<name>.exr` (a missing golden fails; `VKSHADE_BLESS=1`
/// writes it). On a mismatch, writes `<name>-actual.exr` and `<name>-difference.png` (expected |
/// actual | difference) under `target/golden-failures/` and fails with the figures.
pub fn check_golden_float(name: &str, actual: &FloatImage) {
    let golden = repo_path(&format!("tests/golden/{name}.exr"));
    if blessing() {
        write_exr(&golden, actual).expect("bless");
        return;
    }
    assert!(
        golden.exists(),
        "missing golden {} (run with VKSHADE_BLESS=1 to create it)",
        golden.display()
    );
    let expected = read_exr(&golden).expect("read golden");
    judge(name, &expected, actual, Units::Linear, || {
        let path = failure_dir().join(format!("{name}-actual.exr"));
        write_exr(&path, actual).expect("write actual");
        path
    })
    .unwrap_or_else(|message| panic!("{message}"));
}

/// Like [`check_golden_float`] for 8-bit sRGB images and `tests/golden/<name>.png`, compared in
/// units of the encoded value.
pub fn check_golden_srgb8(name: &str, actual: &Srgb8Image) {
    let golden = repo_path(&format!("tests/golden/{name}.png"));
    if blessing() {
        write_png(&golden, actual, &[]).expect("bless");
        return;
    }
    assert!(
        golden.exists(),
        "missing golden {} (run with VKSHADE_BLESS=1 to create it)",
        golden.display()
    );
    let expected = read_png(&golden).expect("read golden");
    judge_srgb8(name, &expected, actual).unwrap_or_else(|message| panic!("{message}"));
}

/// Compares two 8-bit images as the goldens are compared; on a mismatch writes
/// `<name>-actual.png` and `<name>-difference.png` under `target/golden-failures/` and returns
/// the message.
pub fn judge_srgb8(name: &str, expected: &Srgb8Image, actual: &Srgb8Image) -> Result<(), String> {
    judge(
        name,
        &expected.to_unit_float(),
        &actual.to_unit_float(),
        Units::SrgbEncoded,
        || {
            let path = failure_dir().join(format!("{name}-actual.png"));
            write_png(&path, actual, &[]).expect("write actual");
            path
        },
    )
}

/// The golden comparison: `vkshade::image::compare` with the default tolerance of `units`.
fn judge(
    name: &str,
    expected: &FloatImage,
    actual: &FloatImage,
    units: Units,
    write_actual: impl FnOnce() -> PathBuf,
) -> Result<(), String> {
    let tolerance = Tolerance::for_units(units);
    let comparison = compare::compare(expected, actual, units, &tolerance);
    if comparison.as_ref().is_ok_and(|c| c.passed()) {
        return Ok(());
    }
    let actual_path = write_actual();
    let mut message = format!(
        "{name}: the image differs from its golden\n  actual: {}",
        actual_path.display()
    );
    match comparison {
        Ok(comparison) => {
            let diff_path = failure_dir().join(format!("{name}-difference.png"));
            let picture =
                compare::triptych(expected, actual, &comparison, 10.0 * tolerance.threshold)
                    .expect("same size");
            write_png(&diff_path, &picture, &[]).expect("write the difference");
            message += &format!(
                "\n  expected | actual | difference: {}\n  {}",
                diff_path.display(),
                comparison.verdict()
            );
        }
        Err(mismatch) => message += &format!("\n  {mismatch}"),
    }
    Err(message)
}

/// Renders `scene` (float colour and per-term images) with validation checked.
pub fn render_with_aovs(scene: &Scene) -> (FloatImage, vkshade::render::AovImages) {
    let options = vkshade::render::RenderOptions::new(vkshade::render::TargetFormat::Float32);
    render_with_aovs_using(scene, options)
}

/// [`render_with_aovs`] with `options` (their format and per-term images set here).
pub fn render_with_aovs_using(
    scene: &Scene,
    options: vkshade::render::RenderOptions,
) -> (FloatImage, vkshade::render::AovImages) {
    let mut r = renderer();
    let mut options = options.with_aovs(true);
    options.format = vkshade::render::TargetFormat::Float32;
    let frame = validated(&mut r, |r| r.render_frame(scene, options).expect("render"));
    match (frame.color, frame.aovs) {
        (vkshade::image::Rendered::Float(color), Some(aovs)) => (color, aovs),
        _ => panic!("a float frame with AOVs was asked for"),
    }
}

/// How a render compares with the f64 reference, pixel by pixel.
#[derive(Debug, Default)]
pub struct ReferenceReport {
    /// Pixels covered by an object.
    pub covered: usize,
    /// Covered pixels within `ε` of a discontinuity of the equation, not compared.
    pub near_discontinuity: usize,
    /// Compared pixels whose colour or any term is off by more than the tolerance.
    pub failures: Vec<String>,
    /// The largest error relative to max(1, |reference|).
    pub worst: f64,
}

/// Within this of N·L = 0 (where the specular term switches on) or of a spot light's cone edge, a
/// pixel may legitimately differ between f32 and f64: it is counted, not compared.
pub const DISCONTINUITY_EPSILON: f64 = 1e-5;

/// Evaluates the f64 lighting equation at every covered pixel's own view-space position and
/// normal (read back from the AOVs) and compares colour and terms with tolerance
/// `relative` · max(1, |reference|).
pub fn compare_with_reference(scene: &Scene, relative: f64) -> ReferenceReport {
    let options = vkshade::render::RenderOptions::new(vkshade::render::TargetFormat::Float32);
    compare_with_reference_using(scene, relative, options)
}

/// [`compare_with_reference`], rendered with `options`.
pub fn compare_with_reference_using(
    scene: &Scene,
    relative: f64,
    options: vkshade::render::RenderOptions,
) -> ReferenceReport {
    use glam::DVec3;
    use vkshade::shading::{LightKind, reference};
    let (color, aovs) = render_with_aovs_using(scene, options);
    let view = scene.camera.view();
    let lights: Vec<vkshade::shading::ViewLight> =
        scene.lights.iter().map(|l| l.to_view(&view)).collect();
    let mut report = ReferenceReport::default();
    let d3 = |p: [f32; 4]| DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
    for (i, position) in aovs.position.pixels.iter().enumerate() {
        if position[3] == 0.0 {
            continue;
        }
        report.covered += 1;
        let p = d3(*position);
        let n = d3(aovs.normal.pixels[i]);
        let id = aovs.cosines.pixels[i][2] as usize;
        let material = &scene.objects[id].material;
        let near_edge = lights.iter().any(|light| {
            let (l, _) = reference::light_vector(light, p);
            let terminator = n.dot(l).abs() < DISCONTINUITY_EPSILON;
            let cone = light.kind == LightKind::Spot
                && ((-l).dot(light.direction) - light.cos_cutoff).abs() < DISCONTINUITY_EPSILON;
            terminator || cone
        });
        if near_edge {
            report.near_discontinuity += 1;
            continue;
        }
        let v = if scene.camera.is_orthographic() {
            DVec3::Z
        } else {
            (-p).normalize()
        };
        let terms = reference::phong_terms_seen_from(material, scene.ambient, &lights, p, n, v);
        let checks = [
            ("colour", d3(color.pixels[i]), terms.total()),
            ("emission", d3(aovs.emission.pixels[i]), terms.emission),
            ("ambient", d3(aovs.ambient.pixels[i]), terms.ambient),
            ("diffuse", d3(aovs.diffuse.pixels[i]), terms.diffuse),
            ("specular", d3(aovs.specular.pixels[i]), terms.specular),
        ];
        for (what, gpu, cpu) in checks {
            let error = (gpu - cpu).abs().max_element() / cpu.abs().max_element().max(1.0);
            report.worst = report.worst.max(error);
            if error > relative && report.failures.len() < 10 {
                let (x, y) = (i as u32 % color.width, i as u32 / color.width);
                report.failures.push(format!(
                    "pixel ({x}, {y}) {what}: GPU {gpu}, f64 {cpu}, error {error:.2e}"
                ));
            }
        }
    }
    report
}

/// The `vkshade` binary under test, on lavapipe with validation on (any validation message then
/// fails the command), with no fault injected.
pub fn vkshade() -> std::process::Command {
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_vkshade"));
    command
        .env("VK_ICD_FILENAMES", vulkan_icd())
        .env("VKSHADE_VALIDATION", validation_setting())
        .env_remove("VKSHADE_FAULT");
    command
}

/// Every channel of every pixel as bits, the per-term images' too.
pub fn frame_bits(frame: &vkshade::render::Frame) -> Vec<u32> {
    let mut out: Vec<u32> = match &frame.color {
        vkshade::image::Rendered::Srgb8(image) => image
            .pixels
            .iter()
            .flatten()
            .map(|&c| u32::from(c))
            .collect(),
        vkshade::image::Rendered::Float(image) => {
            image.pixels.iter().flatten().map(|c| c.to_bits()).collect()
        }
    };
    if let Some(aovs) = &frame.aovs {
        for image in [
            &aovs.position,
            &aovs.normal,
            &aovs.emission,
            &aovs.ambient,
            &aovs.diffuse,
            &aovs.specular,
            &aovs.cosines,
        ] {
            out.extend(image.pixels.iter().flatten().map(|c| c.to_bits()));
        }
    }
    out
}
