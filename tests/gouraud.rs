//! The vertex-lit (Gouraud) pipeline, checked where its value is known exactly: at pixels that sit
//! on vertices the interpolated shade is the vertex's own shade, which the f64 reference gives.
//! And the notes' other per-vertex route, `vertex-colors` (shades computed on the CPU and sent as an
//! attribute), must match the GPU's vertex lighting on every pixel.

mod common;

use std::sync::Arc;

use common::render_float;
use glam::{DVec3, Vec3};
use vkshade::mesh::Mesh;
use vkshade::scene::{MeshSource, Object, Scene, Transform};
use vkshade::shading::{Light, LightKind, Material, ShadingMethod, ViewLight, reference};

const SIZE: u32 = 128;
/// Vertices sit on the centres of pixels (4 + 8i, 4 + 8j).
const STEP: u32 = 8;

/// A wavy sheet facing the camera whose vertices project exactly onto pixel centres, with
/// normals that vary from vertex to vertex; and the pixels of its vertices that the rasterizer's
/// top-left rule draws (not those on the sheet's right and bottom borders).
fn pixel_grid_mesh(scene: &Scene) -> (Mesh, Vec<(usize, u32, u32)>) {
    let view = scene.camera.view();
    let world = view.inverse();
    let count = (SIZE - 2 * 4) / STEP + 1;
    let mut mesh = Mesh::default();
    let mut pixels = Vec::new();
    for j in 0..count {
        for i in 0..count {
            let (px, py) = (4 + STEP * i, 4 + STEP * j);
            let ray = scene.camera.pixel_ray(px, py, SIZE, SIZE);
            let depth = 2.6 + 0.3 * (f64::from(i) * 0.7).sin() * (f64::from(j) * 0.5).cos();
            let p_view = ray * (depth / -ray.z);
            let p = world.transform_point3(p_view);
            let n = DVec3::new(
                0.6 * (f64::from(i) * 0.9).sin(),
                0.5 * (f64::from(j) * 1.3).cos(),
                1.0,
            )
            .normalize();
            mesh.positions.push(p.as_vec3().to_array());
            mesh.normals.push(n.as_vec3().to_array());
            if i + 1 < count && j + 1 < count {
                pixels.push((mesh.positions.len() - 1, px, py));
            }
        }
    }
    for j in 0..count - 1 {
        for i in 0..count - 1 {
            let a = j * count + i;
            let (b, c, d) = (a + 1, a + count + 1, a + count);
            mesh.indices.extend([a, d, c, a, c, b]);
        }
    }
    (mesh, pixels)
}

fn lit_scene() -> Scene {
    let text = format!(
        "[image]\nwidth = {SIZE}\nheight = {SIZE}\n[ambient]\nintensity = [0.3, 0.3, 0.3]\n\
         [[lights]]\nkind = \"point\"\nposition = [1.0, 1.5, 2.0]\nintensity = [1.5, 1.4, 1.2]\nattenuation = [1.0, 0.2, 0.1]\n\
         [[lights]]\nkind = \"directional\"\ndirection = [-0.5, -0.2, -1.0]\nintensity = [0.3, 0.3, 0.4]\n\
         [[lights]]\nkind = \"spot\"\nposition = [-1.0, 0.0, 3.0]\ndirection = [0.3, 0.0, -1.0]\nintensity = [1.0, 0.6, 0.3]\n\
         cutoff_deg = 35.0\ninner_deg = 10.0\nexponent = 3.0\n"
    );
    Scene::from_toml(&text, "gouraud.toml").expect("scene")
}

fn material() -> Material {
    let mut material = Material::default();
    material.ka = DVec3::new(0.1, 0.1, 0.12);
    material.kd = DVec3::new(0.5, 0.4, 0.3);
    material.ks = DVec3::new(0.4, 0.4, 0.4);
    material.emission = DVec3::new(0.01, 0.0, 0.02);
    material.shininess = 12.0;
    material
}

fn object(mesh: MeshSource, shading: ShadingMethod) -> Object {
    let mut object = Object::new("test", mesh);
    object.material = material();
    object.shading = shading;
    object
}

#[test]
fn gouraud_pixels_on_vertices_equal_the_f64_vertex_shade() {
    let mut scene = lit_scene();
    let (mesh, pixels) = pixel_grid_mesh(&scene);
    scene.objects.push(object(
        MeshSource::Inline(Arc::new(mesh.clone())),
        ShadingMethod::Gouraud,
    ));
    let image = render_float(&scene);
    let view = scene.camera.view();
    let lights: Vec<ViewLight> = scene.lights.iter().map(|l| l.to_view(&view)).collect();
    let normal_matrix = view.inverse().transpose();
    let mut worst: f64 = 0.0;
    for &(k, px, py) in &pixels {
        let p = view.transform_point3(Vec3::from_array(mesh.positions[k]).as_dvec3());
        let n = normal_matrix
            .transform_vector3(Vec3::from_array(mesh.normals[k]).as_dvec3())
            .normalize();
        let expected = reference::phong_illumination(&material(), scene.ambient, &lights, p, n);
        let got = image.at(px, py);
        let got = DVec3::new(got[0].into(), got[1].into(), got[2].into());
        let error = (got - expected).abs().max_element() / expected.abs().max_element().max(1.0);
        worst = worst.max(error);
        assert!(
            error <= 1e-4,
            "pixel ({px}, {py}): GPU {got}, f64 {expected}, error {error:.2e}"
        );
    }
    assert!(pixels.len() >= 200, "{} vertices checked", pixels.len());
    eprintln!(
        "worst relative error over {} vertex pixels: {worst:.2e}",
        pixels.len()
    );
}

/// The smallest |N·L| over every vertex of every object and every light, in view space.
fn closest_to_a_terminator(scene: &Scene) -> f64 {
    let view = scene.camera.view();
    let lights: Vec<ViewLight> = scene.lights.iter().map(|l| l.to_view(&view)).collect();
    let mut closest = f64::INFINITY;
    for object in &scene.objects {
        let model_view = view * object.transform.matrix();
        let normal_matrix = model_view.inverse().transpose();
        let mesh = object.mesh.build();
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            let p = model_view.transform_point3(Vec3::from_array(*p).as_dvec3());
            let n = normal_matrix
                .transform_vector3(Vec3::from_array(*n).as_dvec3())
                .normalize();
            for light in &lights {
                let (l, _) = reference::light_vector(light, p);
                closest = closest.min(n.dot(l).abs());
            }
        }
    }
    closest
}

#[test]
fn vertex_colors_match_the_vertex_lit_pipeline_on_every_pixel() {
    let mut base = lit_scene();
    let (mesh, _) = pixel_grid_mesh(&base);
    base.objects.push(object(
        MeshSource::Inline(Arc::new(mesh)),
        ShadingMethod::Gouraud,
    ));
    let mut ball = object(
        MeshSource::Sphere {
            segments: 24,
            rings: 12,
            radius: 0.35,
        },
        ShadingMethod::Gouraud,
    );
    ball.transform = Transform {
        translate: DVec3::new(0.3, -0.2, 1.3),
        rotate_deg: DVec3::new(20.0, 40.0, 0.0),
        scale: DVec3::new(1.0, 1.5, 0.8),
    };
    ball.clamp_vertex_shades = true;
    base.objects.push(ball);
    let mut extra = Light::new(LightKind::Point);
    extra.position = DVec3::new(0.0, -2.0, 2.0);
    extra.intensity = DVec3::splat(2.5);
    base.lights.push(extra);

    // Where a vertex sits on a terminator (N·L = 0) the specular term jumps, and f32 and f64 may
    // legitimately decide differently: the scene is chosen so that no vertex is that close.
    // The ball floats in front of the sheet: where two surfaces intersect, either may win the
    // depth test by a rounding error, and the two pipelines round their positions independently.
    let closest = closest_to_a_terminator(&base);
    assert!(
        closest > 1e-4,
        "a vertex is {closest:.1e} from a terminator: move the lights"
    );

    let mut vertex_colors = base.clone();
    vertex_colors.override_with(Some(ShadingMethod::VertexColors), None, None);
    let gpu = render_float(&base);
    let cpu = render_float(&vertex_colors);
    let mut covered = 0;
    let mut worst = (0.0, 0, 0.0, 0.0);
    for (i, (g, c)) in gpu.pixels.iter().zip(&cpu.pixels).enumerate() {
        for k in 0..3 {
            let (g, c) = (f64::from(g[k]), f64::from(c[k]));
            let error = (g - c).abs() / c.abs().max(1.0);
            if error > worst.0 {
                worst = (error, i, g, c);
            }
        }
        covered += usize::from(g[0] > 0.0);
    }
    let (error, i, g, c) = worst;
    let (x, y) = (i as u32 % SIZE, i as u32 / SIZE);
    assert!(
        error <= 1e-5,
        "pixel ({x}, {y}): vertex-lit {g} against vertex-colors {c}: {error:.2e}"
    );
    assert!(covered > 5000, "{covered}");
    // Clamping really happened on the ball (its shades exceed 1 without it).
    let mut unclamped = base.clone();
    unclamped.objects[1].clamp_vertex_shades = false;
    let hdr = render_float(&unclamped);
    assert!(
        hdr.pixels.iter().any(|p| p[0] > 1.0)
            && gpu.pixels.iter().filter(|p| p[0] > 1.0).count()
                < hdr.pixels.iter().filter(|p| p[0] > 1.0).count()
    );
}

/// The compute pass that lights Gouraud vertices before the draw (the default) and the vertex
/// shader (`--vertex-shader-lighting`) run the same `vertex_shade` on the same inputs: the images
/// agree on every pixel, one-sided and two-sided, mirrored, clamped, with every kind of light.
#[test]
fn the_compute_pass_lights_vertices_as_the_vertex_shader_does() {
    use vkshade::render::{RenderOptions, TargetFormat};
    let compute = RenderOptions::new(TargetFormat::Float32);
    let vertex_shader = compute.with_vertex_shader_lighting(true);
    let mut sphere = common::example_sphere(48, ShadingMethod::Gouraud, SIZE);
    let mut spot = Light::new(LightKind::Spot);
    spot.position = DVec3::new(0.0, 0.0, 3.0);
    spot.direction = DVec3::new(0.0, 0.0, -1.0);
    spot.attenuation = DVec3::new(1.0, 0.1, 0.05);
    sphere.lights.push(spot);
    let mut mirrored = sphere.clone();
    mirrored.objects[0].transform.scale = DVec3::new(-1.0, 1.0, 1.0);
    mirrored.objects[0].clamp_vertex_shades = true;
    // An open, two-sided sheet seen from both sides (it is tilted past edge-on at one end).
    let mut sheet = sphere.clone();
    let (mesh, _) = pixel_grid_mesh(&sheet);
    let mut two_sided = object(MeshSource::Inline(Arc::new(mesh)), ShadingMethod::Gouraud);
    two_sided.two_sided = true;
    two_sided.transform.rotate_deg = DVec3::new(0.0, 100.0, 0.0);
    sheet.objects = vec![two_sided];
    let scenes = [
        ("sphere", &sphere),
        ("mirrored, clamped", &mirrored),
        ("two-sided sheet", &sheet),
    ];
    common::assert_paths_agree(&scenes, compute, vertex_shader, "vertex_lighting.comp");
}
