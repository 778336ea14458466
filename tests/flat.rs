//! Flat shading lit before the draw (the default: `face_lighting.comp` lights each triangle once
//! and writes the shade into the triangle's own first vertex) against flat shading lit in the
//! vertex shader (`--vertex-shader-lighting`: `flat.vert` on unshared triangles): the same
//! centroid, face normal and equation, so the same pixels, one-sided and two-sided, mirrored,
//! with every kind of light, on smooth and on hard-edged meshes.

mod common;

use glam::DVec3;
use vkshade::render::{RenderOptions, TargetFormat};
use vkshade::scene::MeshSource;
use vkshade::shading::{Light, LightKind, ShadingMethod};

#[test]
fn the_compute_pass_lights_triangles_as_the_vertex_shader_does() {
    let compute = RenderOptions::new(TargetFormat::Float32);
    let vertex_shader = compute.with_vertex_shader_lighting(true);
    let mut sphere = common::example_sphere(20, ShadingMethod::Flat, 96);
    let mut spot = Light::new(LightKind::Spot);
    spot.position = DVec3::new(0.0, 0.5, 3.0);
    spot.direction = DVec3::new(0.0, -0.1, -1.0);
    spot.attenuation = DVec3::new(1.0, 0.1, 0.05);
    spot.cutoff_deg = 30.0;
    spot.inner_deg = 20.0;
    sphere.lights.push(spot);
    let mut mirrored = sphere.clone();
    mirrored.objects[0].transform.scale = DVec3::new(-1.0, 1.0, 1.2);
    let mut cube = sphere.clone();
    cube.objects[0].mesh = MeshSource::Cube { size: 1.4 };
    cube.objects[0].transform.rotate_deg = DVec3::new(30.0, 40.0, 0.0);
    // A two-sided torus cut by the near plane shows its inside (its back faces) too.
    let mut torus = sphere.clone();
    torus.objects[0].mesh = MeshSource::Torus {
        major: 1.0,
        minor: 0.4,
        segments: 24,
        sides: 12,
    };
    torus.objects[0].two_sided = true;
    torus.objects[0].transform.rotate_deg = DVec3::new(70.0, 0.0, 0.0);
    torus.camera.eye = DVec3::new(0.0, 0.3, 1.1);
    let scenes = [
        ("sphere", &sphere),
        ("mirrored", &mirrored),
        ("cube", &cube),
        ("two-sided torus", &torus),
    ];
    common::assert_paths_agree(&scenes, compute, vertex_shader, "face_lighting.comp");
}
