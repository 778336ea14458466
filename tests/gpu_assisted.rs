//! The validation layer's GPU-assisted mode (`VKSHADE_VALIDATION=gpu`; `InstanceOptions::
//! gpu_assisted`) on the scenes whose compute passes index buffers themselves: the culled
//! outline (`outline_push.comp`, `outline_depth_tiles.comp`, `outline_cull.comp`,
//! `outline_pack.comp`), flat shading's per-face pass (`face_lighting.comp`) and Gouraud's
//! prelight (`vertex_lighting.comp`), and the draws around them. Every shader is instrumented,
//! and a read or write past the end of a descriptor's buffer is reported after the submission
//! that made it (`VUID-vkCmdDispatch-None-02706`, "Descriptor size is N and highest byte
//! accessed was M"); any message fails the test. Such an access is undefined behaviour that one
//! driver survives and another does not: `outline_cull.comp` read past the hull's last triangle
//! (naga does not short-circuit `&&`), lavapipe drew the right image, SwiftShader crashed.
//!
//! The renderer is this file's own (the layer instruments the pipelines of its device only), on
//! lavapipe or `VKSHADE_TEST_DEVICE`.

mod common;

use std::sync::{Mutex, MutexGuard, OnceLock};

use common::{repo_path, test_device_name, validated};
use vkshade::gpu::{Device, InstanceOptions};
use vkshade::render::{RenderOptions, Renderer, TargetFormat};
use vkshade::scene::Scene;

fn renderer() -> MutexGuard<'static, Renderer> {
    static RENDERER: OnceLock<Mutex<Renderer>> = OnceLock::new();
    let renderer = RENDERER.get_or_init(|| {
        let options = InstanceOptions::default()
            .with_validation(true)
            .with_gpu_assisted(true);
        let name = test_device_name();
        let device = Device::open(&options, Some(&name))
            .unwrap_or_else(|e| panic!("the device {name:?}: {e}"));
        assert!(
            device.instance.gpu_assisted(),
            "the validation layer's GPU-assisted mode is needed (vulkan-validationlayers): {:?}",
            device.instance.warning
        );
        Mutex::new(Renderer::new(&device).expect("renderer"))
    });
    renderer.lock().unwrap_or_else(|e| e.into_inner())
}

fn scene(relative: &str) -> Scene {
    Scene::load(repo_path(relative)).unwrap_or_else(|e| panic!("{relative}: {e}"))
}

/// Renders `scene` with `options` under GPU-assisted validation, after checking that the
/// explanation names `pass` (the path under test is the one taken); any message fails.
fn render_checked(scene: &Scene, options: RenderOptions, pass: &str) {
    let explanation = vkshade::render::explain(scene, options).join("\n");
    assert!(explanation.contains(pass), "{explanation}");
    let mut r = renderer();
    validated(&mut r, |r| r.render_frame(scene, options).expect("render"));
}

fn srgb8() -> RenderOptions {
    RenderOptions::new(TargetFormat::Srgb8)
}

#[test]
fn the_toon_scenes_culled_outlines_stay_inside_their_buffers() {
    // Three objects of 12 to 3968 triangles: the failure was one read past each hull's last.
    render_checked(&scene("scenes/toon.toml"), srgb8(), "outline_cull.comp");
}

#[test]
fn a_single_outline_stays_inside_its_buffers() {
    let mut scene = scene("scenes/gallery/toon_sphere.toml");
    scene.image.msaa = 1;
    render_checked(&scene, srgb8(), "outline_cull.comp");
    // A size whose depth blocks do not fill the last row and column (`outline_depth_tiles`).
    scene.override_with(None, Some(61), Some(37));
    render_checked(&scene, srgb8(), "outline_cull.comp");
}

#[test]
fn the_vertex_shaders_outline_stays_inside_its_buffers() {
    let mut scene = scene("scenes/toon.toml");
    scene.image.msaa = 4;
    let explanation = vkshade::render::explain(&scene, srgb8()).join("\n");
    assert!(!explanation.contains("outline_cull.comp"), "{explanation}");
    render_checked(&scene, srgb8(), "px outline pass");
}

#[test]
fn flat_shadings_face_pass_stays_inside_its_buffers() {
    render_checked(
        &scene("scenes/gallery/sphere_s12_flat.toml"),
        srgb8(),
        "face_lighting.comp",
    );
}

#[test]
fn gouraud_prelight_stays_inside_its_buffers() {
    render_checked(
        &scene("scenes/gallery/sphere_s12_gouraud.toml"),
        srgb8(),
        "vertex_lighting.comp",
    );
}

#[test]
fn several_methods_in_one_frame_stay_inside_their_buffers() {
    // Flat, Gouraud and per-fragment objects together, multisampled as the scene is, and single
    // sampled into float targets.
    let mut scene = scene("scenes/meshes.toml");
    scene.override_with(None, Some(128), Some(80));
    render_checked(&scene, srgb8(), "face_lighting.comp");
    scene.image.msaa = 1;
    let float = RenderOptions::new(TargetFormat::Float32);
    render_checked(&scene, float, "vertex_lighting.comp");
}

#[test]
fn the_per_term_images_stay_inside_their_buffers() {
    // The uber shaders' AOV variants, per fragment and per vertex.
    let mut scene = scene("scenes/gallery/torus_gouraud.toml");
    scene.image.msaa = 1;
    let aovs = RenderOptions::new(TargetFormat::Float32).with_aovs(true);
    render_checked(&scene, aovs, "per-term images");
    render_checked(
        &common::example_sphere(24, vkshade::shading::ShadingMethod::Phong, 64),
        aovs,
        "per-term images",
    );
}

/// `robustBufferAccess2` (`VKSHADE_ROBUST_BUFFERS=1`) makes an out-of-bounds read give zero: a
/// frame that reads nothing out of bounds is the same with it, bit for bit. (SwiftShader does
/// not offer it: there the device is refused, in words.)
#[test]
fn robust_buffer_access_changes_no_image() {
    let options = InstanceOptions::default()
        .with_validation(true)
        .with_echo_validation(false)
        .with_gpu_assisted(false)
        .with_robust_buffers(true);
    let name = test_device_name();
    let device = match Device::open(&options, Some(&name)) {
        Ok(device) => device,
        Err(e) if name != "llvmpipe" && e.to_string().contains("robustBufferAccess2") => {
            eprintln!("skipped: {e}");
            return;
        }
        Err(e) => panic!("the device {name:?} with robustBufferAccess2: {e}"),
    };
    assert!(device.robust_buffers());
    let mut robust = Renderer::new(&device).expect("renderer");
    let scene = scene("scenes/toon.toml");
    let with = validated(&mut robust, |r| r.render_srgb8(&scene).expect("render"));
    let without = validated(&mut renderer(), |r| r.render_srgb8(&scene).expect("render"));
    assert!(
        with == without,
        "robustBufferAccess2 changed the toon scene"
    );
}
