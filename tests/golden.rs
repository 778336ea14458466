//! Golden images of the example sphere: both pipelines, a coarse (S = 12) and a fine (S = 128)
//! tessellation, each as a float render and as the 8-bit sRGB image a user gets as PNG.
//! Tolerances: `Tolerance::FLOAT` and `Tolerance::SRGB8` (README, "Golden images").

mod common;

use common::{check_golden_float, check_golden_srgb8, example_sphere, render_float, render_srgb8};
use vkshade::shading::ShadingMethod;

const SIZE: u32 = 128;

fn golden(method: ShadingMethod, segments: u32) {
    let scene = example_sphere(segments, method, SIZE);
    let name = format!("sphere_{}_s{segments}", method.name());
    check_golden_float(&name, &render_float(&scene));
    check_golden_srgb8(&name, &render_srgb8(&scene));
}

#[test]
fn gouraud_coarse() {
    golden(ShadingMethod::Gouraud, 12);
}

#[test]
fn gouraud_fine() {
    golden(ShadingMethod::Gouraud, 128);
}

#[test]
fn phong_coarse() {
    golden(ShadingMethod::Phong, 12);
}

#[test]
fn phong_fine() {
    golden(ShadingMethod::Phong, 128);
}

#[test]
fn the_srgb_image_is_the_encoded_float_image() {
    // The 8-bit target's hardware sRGB store must agree with encoding the float render on the CPU.
    let scene = example_sphere(32, ShadingMethod::Phong, 64);
    let float = render_float(&scene);
    let srgb = render_srgb8(&scene);
    let mut worst: f64 = 0.0;
    for (f, s) in float.pixels.iter().zip(&srgb.pixels) {
        for c in 0..3 {
            let encoded = 255.0 * vkshade::image::srgb_encode(f64::from(f[c]));
            worst = worst.max((encoded - f64::from(s[c])).abs());
        }
    }
    assert!(worst <= 1.0, "the sRGB store is off by {worst} steps");
}

#[test]
fn material_figure() {
    // The notes' figure (a)–(d): metal preset, then n, ks and kd varied (scenes/materials.toml).
    let mut scene =
        vkshade::scene::Scene::load(common::repo_path("scenes/materials.toml")).unwrap();
    scene.override_with(None, Some(256), Some(64));
    check_golden_float("materials", &render_float(&scene));
    check_golden_srgb8("materials", &render_srgb8(&scene));
}

#[test]
fn flat_sphere_coarse() {
    // Flat against smooth on the same coarse sphere (`sphere_phong_s12` is the smooth one).
    let scene = example_sphere(12, ShadingMethod::Flat, SIZE);
    check_golden_srgb8("sphere_flat_s12", &render_srgb8(&scene));
}

#[test]
fn real_mesh_with_each_vertex_normal_mode() {
    // Keenan Crane's Spot (tests/data/spot, public domain): the notes' averaging, then area and
    // angle weights, then angle weights keeping edges sharper than 30° hard.
    for (name, keys) in [
        ("average", "normals = \"average\""),
        ("area", "normals = \"area\""),
        ("angle", "normals = \"angle\""),
        ("angle_crease30", "normals = \"angle\"\ncrease_deg = 30.0"),
    ] {
        let text = format!(
            "[image]\nwidth = 128\nheight = 128\n[camera]\neye = [1.6, 0.8, 2.0]\ntarget = [0.0, 0.1, 0.0]\nfov_y_deg = 40.0\n\
             [[lights]]\nkind = \"point\"\nposition = [2.0, 3.0, 3.0]\n[[lights]]\nkind = \"directional\"\ndirection = [-1.0, -0.2, -0.5]\nintensity = [0.3, 0.3, 0.3]\n\
             [materials.m]\npreset = \"plastic\"\ncolor = [0.9, 0.6, 0.4]\n\
             [[objects]]\nmesh = {{ obj = \"tests/data/spot/spot_triangulated.obj\" }}\nmaterial = \"m\"\n{keys}\n"
        );
        let scene =
            vkshade::scene::Scene::from_toml(&text, common::repo_path("spot.toml")).unwrap();
        check_golden_srgb8(&format!("spot_normals_{name}"), &render_srgb8(&scene));
    }
}

#[test]
fn several_objects_materials_and_methods_with_and_without_msaa() {
    let mut scene = vkshade::scene::Scene::load(common::repo_path("scenes/meshes.toml")).unwrap();
    scene.override_with(None, Some(256), Some(160));
    assert_eq!(scene.image.msaa, 4);
    check_golden_srgb8("meshes_msaa4", &render_srgb8(&scene));
    scene.image.msaa = 1;
    check_golden_srgb8("meshes", &render_srgb8(&scene));
}

#[test]
fn the_device_is_the_driver_ci_asked_for() {
    // CI runs the goldens once more on a second Mesa; this makes sure that run really used it.
    let Ok(expected) = std::env::var("VKSHADE_EXPECT_DRIVER") else {
        return;
    };
    let description = common::renderer().device().description();
    assert!(
        description.contains(&expected),
        "VKSHADE_EXPECT_DRIVER={expected}, but the device is {description}"
    );
}
