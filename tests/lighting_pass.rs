//! The per-pixel lighting path (surfaces drawn, then each covered pixel lit once) against the
//! forward path (each fragment lit in its draw): the same bits on every scene of the repository,
//! the f64 reference on both, and the choice between them named by `--explain`.

mod common;

use common::{
    compare_with_reference_using, frame_bits as bits, renderer, repo_path, validated, vkshade,
};
use vkshade::render::{Frame, LightingPass, RenderError, RenderOptions, TargetFormat};
use vkshade::scene::{MeshSource, Scene};
use vkshade::shading::ShadingMethod;

const FORWARD: LightingPass = LightingPass::Forward;
const PER_PIXEL: LightingPass = LightingPass::PerPixel;

/// How many channels of two frames differ.
fn differing(a: &Frame, b: &Frame) -> usize {
    let (a, b) = (bits(a), bits(b));
    assert_eq!(a.len(), b.len());
    a.iter().zip(&b).filter(|(x, y)| x != y).count()
}

fn render(scene: &Scene, options: RenderOptions) -> Result<Frame, RenderError> {
    let mut r = renderer();
    validated(&mut r, |r| r.render_frame(scene, options))
}

/// Renders `scene` through both paths and requires the same bits.
fn assert_same_bits(name: &str, scene: &Scene, options: RenderOptions) {
    let forward = render(scene, options.with_lighting_pass(FORWARD)).expect(name);
    let per_pixel = render(scene, options.with_lighting_pass(PER_PIXEL)).expect(name);
    let differing = differing(&forward, &per_pixel);
    assert_eq!(differing, 0, "{name}: {differing} channels differ");
}

/// Every scene file of the repository's scenes/ and scenes/gallery/ (the course's figures).
fn repository_scenes() -> Vec<(String, Scene)> {
    let mut scenes = Vec::new();
    for folder in ["scenes", "scenes/gallery", "scenes/grade"] {
        let mut paths: Vec<_> = std::fs::read_dir(repo_path(folder))
            .expect(folder)
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        paths.sort();
        for path in paths {
            let name = path.display().to_string();
            let Ok(mut scene) = Scene::load(&path) else {
                continue; // not a scene (a grading folder's own table), checked elsewhere
            };
            // Small, so that the whole set stays quick; the triangles stay as they are.
            let (w, h) = (scene.image.width.min(160), scene.image.height.min(160));
            scene.override_with(None, Some(w), Some(h));
            scenes.push((name, scene));
        }
    }
    scenes
}

#[test]
fn every_scene_of_the_repository_is_the_same_through_both_paths() {
    let float = RenderOptions::new(TargetFormat::Float32);
    let srgb = RenderOptions::new(TargetFormat::Srgb8);
    let scenes = repository_scenes();
    assert!(scenes.len() > 30, "{} scenes", scenes.len());
    let mut lit_per_pixel = 0;
    for (name, mut scene) in scenes {
        if scene.image.msaa > 1 {
            // Per pixel needs one sample; forward is what such a scene gets.
            let error = render(&scene, float.with_lighting_pass(PER_PIXEL)).unwrap_err();
            assert!(
                error.to_string().contains("single-sampled"),
                "{name}: {error}"
            );
            scene.image.msaa = 1;
        }
        if scene
            .objects
            .iter()
            .any(|o| matches!(o.shading, ShadingMethod::Phong | ShadingMethod::Toon))
        {
            lit_per_pixel += 1;
        }
        assert_same_bits(&name, &scene, float);
        assert_same_bits(&name, &scene, srgb);
    }
    assert!(
        lit_per_pixel > 20,
        "{lit_per_pixel} scenes with a per-pixel object"
    );
}

/// A sphere of `segments` lit by `lights`, fragment-lit.
fn sphere(size: u32, segments: u32, lights: &str, material: &str) -> Scene {
    let text = format!(
        "[image]\nwidth = {size}\nheight = {size}\n\n{lights}\n[materials.m]\n{material}\n\n\
         [[objects]]\nmesh = {{ sphere = {{ segments = {segments} }} }}\nmaterial = \"m\"\nshading = \"phong\"\n"
    );
    Scene::from_toml(&text, "test.toml").expect("test scene")
}

const PLASTIC: &str =
    "ka = [0.1, 0.05, 0.02]\nkd = [0.6, 0.3, 0.12]\nks = [0.5, 0.5, 0.5]\nshininess = 32.0";

#[test]
fn the_per_term_images_and_two_sided_objects_are_the_same_through_both_paths() {
    let float = RenderOptions::new(TargetFormat::Float32).with_aovs(true);
    let lights = "[[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\n\
                  [[lights]]\nkind = \"spot\"\nposition = [0.0, 0.0, 3.0]\ndirection = [0.0, 0.0, -1.0]\ncutoff_deg = 20.0\n";
    assert_same_bits("terms", &sphere(128, 48, lights, PLASTIC), float);
    let blinn = format!("{PLASTIC}\nspecular = \"blinn\"");
    assert_same_bits("blinn terms", &sphere(96, 32, lights, &blinn), float);
    // Inside a two-sided sphere: every pixel shows a back face, lit with the flipped normal.
    let mut inside = sphere(96, 64, lights, PLASTIC);
    inside.camera.eye = glam::DVec3::new(0.0, 0.0, 0.5);
    inside.camera.target = glam::DVec3::new(0.0, 0.0, -1.0);
    inside.objects[0].mesh = MeshSource::Sphere {
        segments: 64,
        rings: 32,
        radius: 2.0,
    };
    for two_sided in [false, true] {
        inside.objects[0].two_sided = two_sided;
        for method in [ShadingMethod::Phong, ShadingMethod::Toon] {
            inside.objects[0].shading = method;
            let options = match method {
                ShadingMethod::Toon => RenderOptions::new(TargetFormat::Float32),
                _ => float,
            };
            assert_same_bits(&format!("inside {method:?} {two_sided}"), &inside, options);
        }
    }
}

#[test]
fn the_per_pixel_path_matches_the_f64_reference() {
    let options = RenderOptions::new(TargetFormat::Float32).with_lighting_pass(PER_PIXEL);
    let cases = [
        (
            "directional",
            "[[lights]]\nkind = \"directional\"\ndirection = [-1.0, -1.0, -1.0]\n",
        ),
        (
            "point, attenuated",
            "[[lights]]\nkind = \"point\"\nposition = [1.5, 1.0, 2.0]\nattenuation = [1.0, 0.2, 0.05]\n",
        ),
        (
            "spot",
            "[[lights]]\nkind = \"spot\"\nposition = [0.0, 0.0, 3.0]\ndirection = [0.0, 0.0, -1.0]\ncutoff_deg = 15.0\nexponent = 4.0\n",
        ),
    ];
    for (name, lights) in cases {
        let scene = sphere(128, 48, lights, PLASTIC);
        let report = compare_with_reference_using(&scene, 1e-4, options);
        assert!(report.covered > 1000, "{name}: {report:?}");
        assert!(
            report.failures.is_empty(),
            "{name}: worst {:.2e}\n{}",
            report.worst,
            report.failures.join("\n")
        );
    }
}

#[test]
fn tiles_and_a_new_camera_are_lit_per_pixel_as_forward() {
    let lights = "[[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\n";
    let scene = sphere(200, 64, lights, PLASTIC);
    let options = RenderOptions::new(TargetFormat::Srgb8).with_lighting_pass(PER_PIXEL);
    let mut r = renderer();
    // (A tile's projection rounds a little differently from the whole image's: compare tiles
    // with tiles.)
    let mut tiled = |options: RenderOptions| {
        validated(&mut r, |r| {
            vkshade::tiles::render_tiled(r, &scene, options, 64).expect("tiled")
        })
    };
    let per_pixel = tiled(options);
    let forward = tiled(options.with_lighting_pass(FORWARD));
    assert_eq!(differing(&per_pixel, &forward), 0, "tiles lit per pixel");
    // One frame prepared, pointed at another camera, drawn again.
    let mut moved = scene.clone();
    moved.camera.eye = glam::DVec3::new(1.0, 0.5, 2.8);
    let fresh = validated(&mut r, |r| r.render_frame(&moved, options).expect("render"));
    let again = validated(&mut r, |r| {
        let mut frame = r.prepare(&scene, options).expect("prepare");
        r.draw(&frame).expect("draw");
        assert!(frame.set_camera(&moved.camera), "uniforms only");
        r.draw(&frame).expect("draw");
        frame.read()
    });
    assert_eq!(
        differing(&fresh, &again),
        0,
        "a new camera for a prepared frame"
    );
}

#[test]
fn the_path_is_chosen_from_the_triangles_on_screen_and_explained() {
    let lights = "[[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\n";
    let auto = RenderOptions::new(TargetFormat::Srgb8);
    let explain = |scene: &Scene, options| vkshade::render::explain(scene, options).join("\n");
    // Small triangles: 65,024 of them on 256² pixels.
    let fine = sphere(256, 256, lights, PLASTIC);
    let words = explain(&fine, auto);
    assert!(words.contains("lit once per pixel"), "{words}");
    assert!(words.contains("per_pixel_lit.frag"), "{words}");
    // A cube: 12 triangles.
    let mut cube = fine.clone();
    cube.objects[0].mesh = MeshSource::Cube { size: 1.0 };
    let words = explain(&cube, auto);
    assert!(words.contains("lit in its draw: forward"), "{words}");
    // Multisampled: forward, and per pixel refused when asked for.
    let mut msaa = fine.clone();
    msaa.image.msaa = 4;
    assert!(explain(&msaa, auto).contains("forward (4 samples per pixel)"));
    let error = render(&msaa, auto.with_lighting_pass(PER_PIXEL)).unwrap_err();
    assert!(
        error.to_string().contains("--lighting-pass forward"),
        "{error}"
    );
    // Asked for: either path, whatever the triangles.
    assert!(explain(&cube, auto.with_lighting_pass(PER_PIXEL)).contains("per pixel, as asked"));
    assert!(explain(&fine, auto.with_lighting_pass(FORWARD)).contains("forward, as asked"));
    // Gouraud objects are lit in their draw whatever the path.
    let mut gouraud = fine.clone();
    gouraud.objects[0].shading = ShadingMethod::Gouraud;
    assert!(!explain(&gouraud, auto).contains("per pixel"));
}

#[test]
fn the_command_line_takes_the_path_and_refuses_an_unknown_one() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scene = repo_path("scenes/sphere.toml");
    let mut outputs = Vec::new();
    for path in ["forward", "per-pixel", "auto"] {
        let out = dir.path().join(format!("{path}.png"));
        let run = vkshade()
            .arg("render")
            .arg(&scene)
            .args([
                "--width",
                "96",
                "--height",
                "96",
                "--lighting-pass",
                path,
                "--explain",
            ])
            .arg("-o")
            .arg(&out)
            .output()
            .expect("vkshade");
        let stdout = String::from_utf8_lossy(&run.stdout);
        assert!(
            run.status.success(),
            "{path}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        if path == "per-pixel" {
            assert!(stdout.contains("lit once per pixel"), "{stdout}");
        }
        outputs.push(std::fs::read(&out).expect("output"));
    }
    assert_eq!(outputs[0], outputs[1], "the same PNG through both paths");
    let run = vkshade()
        .arg("render")
        .arg(&scene)
        .args(["--lighting-pass", "deferred", "-o"])
        .arg(dir.path().join("x.png"))
        .output()
        .expect("vkshade");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("auto, forward or per-pixel"), "{stderr}");
    assert!(!dir.path().join("x.png").exists());
}
