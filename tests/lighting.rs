//! The whole lighting equation of the notes, checked pixel by pixel: every covered pixel of a
//! fragment-lit float render, and each of its terms, against the f64 reference evaluated at that
//! pixel's own view-space position and normal. Tolerance: 1e-4 · max(1, |reference|) in linear
//! units; pixels within 1e-5 (in cosine) of a discontinuity (N·L = 0, a spot cone's edge) are counted, not
//! compared, and must stay under 0.1 % of the covered pixels.

mod common;

use common::{compare_with_reference, render_float, repo_path};
use glam::DVec3;
use vkshade::scene::Scene;
use vkshade::shading::{MAX_LIGHTS, Preset, ShadingMethod};

const TOLERANCE: f64 = 1e-4;

/// A scene: a sphere (radius 1 at the origin) under the given lights, seen from z = 3.
fn sphere_scene(lights: &str, material: &str) -> Scene {
    let text = format!(
        "[image]\nwidth = 128\nheight = 128\n\n{lights}\n[materials.m]\n{material}\n\n\
         [[objects]]\nmesh = {{ sphere = {{ segments = 48 }} }}\nmaterial = \"m\"\nshading = \"phong\"\n"
    );
    Scene::from_toml(&text, "test.toml").expect("test scene")
}

fn assert_matches_reference(scene: &Scene) {
    let report = compare_with_reference(scene, TOLERANCE);
    assert!(report.covered > 1000, "too few covered pixels: {report:?}");
    assert!(
        report.failures.is_empty(),
        "worst relative error {:.2e}:\n{}",
        report.worst,
        report.failures.join("\n")
    );
    let share = report.near_discontinuity as f64 / report.covered as f64;
    assert!(
        share < 1e-3,
        "{} of {} pixels near a discontinuity",
        report.near_discontinuity,
        report.covered
    );
}

const PLASTIC: &str =
    "ka = [0.1, 0.05, 0.02]\nkd = [0.6, 0.3, 0.12]\nks = [0.5, 0.5, 0.5]\nshininess = 32.0";

#[test]
fn directional_light() {
    let lights = "[[lights]]\nkind = \"directional\"\ndirection = [1.0, -0.5, -1.0]\nintensity = [0.9, 1.0, 1.1]\n";
    assert_matches_reference(&sphere_scene(lights, PLASTIC));
}

#[test]
fn point_light_with_radial_attenuation() {
    let lights = "[[lights]]\nkind = \"point\"\nposition = [1.5, 1.0, 2.0]\nintensity = [4.0, 4.0, 4.0]\nattenuation = [0.5, 0.4, 0.3]\n";
    assert_matches_reference(&sphere_scene(lights, PLASTIC));
}

#[test]
fn spot_light_inside_on_the_edge_and_outside_the_cone() {
    // The cone (20°, soft from 12°) covers part of the sphere only: inside, edge and outside.
    let lights = "[[lights]]\nkind = \"spot\"\nposition = [0.0, 0.0, 4.0]\ndirection = [0.1, 0.1, -1.0]\n\
                  intensity = [2.0, 2.0, 2.0]\ncutoff_deg = 20.0\ninner_deg = 12.0\nexponent = 8.0\nattenuation = [1.0, 0.0, 0.05]\n\
                  [[lights]]\nkind = \"spot\"\nposition = [3.0, 0.0, 3.0]\ndirection = [-1.0, 0.0, -1.0]\n\
                  intensity = [1.0, 0.5, 0.2]\ncutoff_deg = 10.0\n";
    let scene = sphere_scene(lights, PLASTIC);
    assert_matches_reference(&scene);
    // The cone really cuts the sphere: some covered pixels are dark, some lit by the spot.
    let image = render_float(&scene);
    let lit = image.pixels.iter().filter(|p| p[0] > 0.3).count();
    let ambient_only = image
        .pixels
        .iter()
        .filter(|p| p[0] > 0.0 && p[0] < 0.03)
        .count();
    assert!(
        lit > 100 && ambient_only > 100,
        "lit {lit}, dark {ambient_only}"
    );
}

#[test]
fn emission_is_added_once_and_unlit() {
    let lights = "[[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\n";
    let material = format!("{PLASTIC}\nemission = [0.3, 0.1, 0.0]");
    let scene = sphere_scene(lights, &material);
    assert_matches_reference(&scene);
    // With no lights and no ambient the sphere shows exactly its emission.
    let mut dark = scene.clone();
    dark.lights.clear();
    dark.ambient = DVec3::ZERO;
    let image = render_float(&dark);
    let centre = image.at(64, 64);
    assert_eq!(centre, [0.3, 0.1, 0.0, 1.0]);
}

#[test]
fn blinn_specular() {
    let lights = "[[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\n[[lights]]\nkind = \"directional\"\ndirection = [-1.0, -1.0, -1.0]\nintensity = [0.3, 0.3, 0.3]\n";
    let material =
        "kd = [0.5, 0.5, 0.6]\nks = [0.4, 0.4, 0.4]\nspecular = \"blinn\"\nshininess = 80.0";
    assert_matches_reference(&sphere_scene(lights, material));
}

#[test]
fn the_metal_preset_is_the_notes_example_exactly() {
    let metal = Preset::Metal.material(DVec3::ONE);
    assert_eq!(
        (metal.ka, metal.kd, metal.ks, metal.shininess),
        (
            DVec3::splat(0.1),
            DVec3::splat(0.2),
            DVec3::splat(0.5),
            90.0
        )
    );
    let scene = sphere_scene(
        "[[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\n",
        "preset = \"metal\"\ncolor = [1.0, 0.8, 0.4]\nkd = [0.3, 0.3, 0.3]",
    );
    let m = scene.objects[0].material;
    assert_eq!(
        m.ks,
        DVec3::new(0.5, 0.4, 0.2),
        "metal highlights take the colour"
    );
    assert_eq!(
        m.kd,
        DVec3::splat(0.3),
        "a field given overrides the preset"
    );
    assert_eq!(m.shininess, 90.0);
    assert_matches_reference(&scene);
    let plastic = Preset::Plastic.material(DVec3::new(1.0, 0.0, 0.0));
    assert_eq!(
        plastic.ks,
        DVec3::splat(0.3),
        "plastic highlights stay white"
    );
}

#[test]
fn sixteen_lights_of_every_kind() {
    let mut lights = String::new();
    for i in 0..MAX_LIGHTS {
        let a = i as f64 * std::f64::consts::TAU / MAX_LIGHTS as f64;
        let (x, y) = (2.5 * a.cos(), 2.5 * a.sin());
        lights += &match i % 3 {
            0 => format!(
                "[[lights]]\nkind = \"point\"\nposition = [{x}, {y}, 2.0]\nintensity = [0.2, 0.15, 0.1]\nattenuation = [1.0, 0.1, 0.0]\n"
            ),
            1 => format!(
                "[[lights]]\nkind = \"directional\"\ndirection = [{}, {}, -1.0]\nintensity = [0.05, 0.1, 0.1]\n",
                -x, -y
            ),
            _ => format!(
                "[[lights]]\nkind = \"spot\"\nposition = [{x}, {y}, 3.0]\ndirection = [{}, {}, -3.0]\nintensity = [0.3, 0.3, 0.3]\ncutoff_deg = 30.0\nexponent = 2.0\n",
                -x, -y
            ),
        };
    }
    let scene = sphere_scene(&lights, PLASTIC);
    assert_eq!(scene.lights.len(), 16);
    assert_matches_reference(&scene);
}

#[test]
fn several_materials_in_one_scene() {
    let scene = Scene::load(repo_path("scenes/materials.toml")).unwrap();
    let mut small = scene.clone();
    small.override_with(None, Some(256), Some(64));
    assert_matches_reference(&small);
}

/// Seen from inside a sphere lit from its centre: one-sided lighting leaves only ambient (the
/// normals face away), two-sided lighting lights the inside with the flipped normal.
fn inside_the_sphere(two_sided: bool, method: ShadingMethod) -> Scene {
    let text = "[image]\nwidth = 96\nheight = 96\n[camera]\neye = [0.0, 0.0, 0.5]\ntarget = [0.0, 0.0, -1.0]\n\
                [[lights]]\nkind = \"point\"\nposition = [0.0, 0.3, 0.0]\n\
                [[objects]]\nmesh = { sphere = { segments = 64, radius = 2.0 } }\n";
    let mut scene = Scene::from_toml(text, "inside.toml").unwrap();
    scene.objects[0].two_sided = two_sided;
    scene.objects[0].shading = method;
    scene
}

#[test]
fn two_sided_lighting_lights_back_faces_with_the_flipped_normal() {
    for method in [
        ShadingMethod::Phong,
        ShadingMethod::Gouraud,
        ShadingMethod::VertexColors,
    ] {
        let one = render_float(&inside_the_sphere(false, method));
        let two = render_float(&inside_the_sphere(true, method));
        let ambient = 0.1 * 0.2; // default material k_a times default I_a
        let centre = |img: &vkshade::image::FloatImage| f64::from(img.at(48, 48)[0]);
        assert!(
            (centre(&one) - ambient).abs() < 1e-6,
            "{method:?} one-sided: {}",
            centre(&one)
        );
        assert!(centre(&two) > 0.1, "{method:?} two-sided: {}", centre(&two));
    }
    assert_matches_reference(&inside_the_sphere(true, ShadingMethod::Phong));
}
