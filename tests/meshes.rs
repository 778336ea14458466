//! The mesh half of the notes: real OBJ files, primitives, flat shading (one shade per triangle,
//! at its centroid, with the face normal), MTL materials on the GPU, non-uniform scale through the
//! inverse transpose, the orthographic camera, and MSAA.

mod common;

use common::{compare_with_reference, render_float, render_with_aovs, repo_path};
use glam::{DMat4, DVec3, DVec4, Vec3};
use vkshade::image::FloatImage;
use vkshade::mesh::face_normal_f32;
use vkshade::scene::{MeshSource, Scene, Transform};
use vkshade::shading::{ShadingMethod, ViewLight, reference};

const LIGHTS: &str = "[[lights]]\nkind = \"point\"\nposition = [3.0, 4.0, 5.0]\n\
                      [[lights]]\nkind = \"directional\"\ndirection = [1.0, -0.3, -1.0]\nintensity = [0.3, 0.3, 0.3]\n";

/// A scene around an OBJ file, with the camera framing its bounding box.
fn obj_scene(relative: &str, extra: &str, size: u32) -> Scene {
    let path = repo_path(relative);
    let text = format!(
        "[image]\nwidth = {size}\nheight = {size}\n{LIGHTS}\n[[objects]]\nmesh = {{ obj = {:?} }}\n{extra}\n",
        path.display().to_string()
    );
    let mut scene =
        Scene::from_toml(&text, "obj.toml").unwrap_or_else(|e| panic!("{relative}: {e}"));
    let mesh = scene.objects[0].mesh.build();
    let (mut lo, mut hi) = (DVec3::splat(f64::MAX), DVec3::splat(f64::MIN));
    for p in &mesh.positions {
        let p = Vec3::from_array(*p).as_dvec3();
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let centre = (lo + hi) / 2.0;
    let radius = ((hi - lo).length() / 2.0).max(1e-6);
    scene.camera.target = centre;
    scene.camera.eye = centre + DVec3::new(0.4, 0.5, 2.6).normalize() * radius * 2.8;
    scene.camera.near = radius * 0.1;
    scene.camera.far = radius * 10.0;
    for light in &mut scene.lights {
        light.position = centre + (light.position - DVec3::ZERO) * radius;
    }
    scene
}

#[test]
fn every_test_mesh_loads_and_renders_without_a_non_finite_pixel() {
    let files = [
        "tests/data/cube_tinyobj/cube.obj",
        "tests/data/cornell_mcguire/CornellBox-Original.obj",
        "tests/data/cornell_tobj/cornell_box.obj",
        "tests/data/hard/regr01.obj",
        "tests/data/hard/concave_polygon.obj",
        "tests/data/hard/issue-319-002.obj",
        "tests/data/hard/catmark_torus_creases0.obj",
        "tests/data/spot/spot_triangulated.obj",
    ];
    for file in files {
        for (shading, normals) in [
            ("phong", "file"),
            ("gouraud", "average"),
            ("flat", "area"),
            ("phong", "angle"),
        ] {
            let extra =
                format!("shading = \"{shading}\"\nnormals = \"{normals}\"\ntwo_sided = true");
            let scene = obj_scene(file, &extra, 64);
            let image = render_float(&scene);
            assert!(
                !image.has_non_finite(),
                "{file} ({shading}, {normals}): a non-finite pixel"
            );
            let lit = image.pixels.iter().filter(|p| p[0] > 0.0).count();
            assert!(lit > 0, "{file} ({shading}, {normals}): nothing drawn");
        }
    }
    // The non-UTF-8 file loads with a warning.
    let scene = obj_scene("tests/data/hard/regr01.obj", "", 32);
    assert!(
        scene.warnings.iter().any(|w| w.contains("UTF-8")),
        "{:?}",
        scene.warnings
    );
}

/// Projects a view-space point to pixel coordinates (x right, y down), and its clip w.
fn to_pixel(projection: &DMat4, p: DVec3, width: u32, height: u32) -> (f64, f64) {
    let clip = *projection * DVec4::new(p.x, p.y, p.z, 1.0);
    (
        (clip.x / clip.w + 1.0) / 2.0 * f64::from(width),
        (clip.y / clip.w + 1.0) / 2.0 * f64::from(height),
    )
}

/// For every front-facing triangle of a convex object shaded `flat`: the pixel at its centroid
/// equals the f64 lighting equation at the centroid with the face normal, and every pixel well
/// inside the triangle has exactly that value. Returns how many triangles were checked.
fn check_flat_triangles(scene: &Scene, image: &FloatImage) -> usize {
    let (w, h) = (scene.image.width, scene.image.height);
    let view = scene.camera.view();
    let projection = scene.camera.projection(f64::from(w) / f64::from(h));
    let lights: Vec<ViewLight> = scene.lights.iter().map(|l| l.to_view(&view)).collect();
    let object = &scene.objects[0];
    let model_view = view * object.transform.matrix();
    let normal_matrix = model_view.inverse().transpose();
    let mut checked = 0;
    for part in object.parts() {
        let mesh = &part.mesh;
        for t in mesh.indices.chunks(3) {
            let corners = [0, 1, 2].map(|k| mesh.positions[t[k] as usize]);
            let Some(n) = face_normal_f32(corners[0], corners[1], corners[2]) else {
                continue;
            };
            let view_corners =
                corners.map(|c| model_view.transform_point3(Vec3::from_array(c).as_dvec3()));
            let centroid = (view_corners[0] + view_corners[1] + view_corners[2]) / 3.0;
            let n = normal_matrix
                .transform_vector3(n.as_vec3().as_dvec3())
                .normalize();
            if n.dot(-centroid) <= 1e-3 {
                continue; // facing away (or edge-on)
            }
            let pixels = view_corners.map(|c| to_pixel(&projection, c, w, h));
            // Pixel centres at least 1.5 px inside every edge.
            let inside = |x: f64, y: f64| {
                (0..3).all(|k| {
                    let (a, b) = (pixels[k], pixels[(k + 1) % 3]);
                    let (ex, ey) = (b.0 - a.0, b.1 - a.1);
                    let side = (ex * (y - a.1) - ey * (x - a.0)) / (ex * ex + ey * ey).sqrt();
                    side.abs() >= 1.5
                        && side.signum()
                            == (ex * (pixels[(k + 2) % 3].1 - a.1)
                                - ey * (pixels[(k + 2) % 3].0 - a.0))
                                .signum()
                })
            };
            let expected =
                reference::phong_illumination(&part.material, scene.ambient, &lights, centroid, n);
            let mut value = None;
            let (x0, x1) = (
                pixels.iter().map(|p| p.0).fold(f64::MAX, f64::min),
                pixels.iter().map(|p| p.0).fold(f64::MIN, f64::max),
            );
            let (y0, y1) = (
                pixels.iter().map(|p| p.1).fold(f64::MAX, f64::min),
                pixels.iter().map(|p| p.1).fold(f64::MIN, f64::max),
            );
            for py in (y0.max(0.0) as u32)..(y1.min(f64::from(h)) as u32) {
                for px in (x0.max(0.0) as u32)..(x1.min(f64::from(w)) as u32) {
                    if !inside(f64::from(px) + 0.5, f64::from(py) + 0.5) {
                        continue;
                    }
                    let got = image.at(px, py);
                    match value {
                        None => {
                            let g = DVec3::new(got[0].into(), got[1].into(), got[2].into());
                            let error = (g - expected).abs().max_element()
                                / expected.abs().max_element().max(1.0);
                            assert!(
                                error <= 1e-4,
                                "triangle {t:?} at ({px}, {py}): GPU {g}, f64 {expected}"
                            );
                            value = Some(got);
                        }
                        Some(v) => {
                            assert_eq!(v, got, "triangle {t:?}: not one shade at ({px}, {py})")
                        }
                    }
                }
            }
            checked += usize::from(value.is_some());
        }
    }
    checked
}

#[test]
fn flat_shading_is_one_shade_per_triangle_lit_at_the_centroid() {
    let text = format!(
        "[image]\nwidth = 192\nheight = 192\n{LIGHTS}\n[[objects]]\nmesh = {{ sphere = {{ segments = 12 }} }}\nshading = \"flat\"\n"
    );
    let mut scene = Scene::from_toml(&text, "flat.toml").unwrap();
    scene.objects[0].transform = Transform {
        rotate_deg: DVec3::new(10.0, 20.0, 0.0),
        ..Transform::default()
    };
    let image = render_float(&scene);
    let checked = check_flat_triangles(&scene, &image);
    assert!(checked > 25, "only {checked} triangles checked");
}

#[test]
fn mtl_materials_reach_the_gpu() {
    // The tinyobjloader cube has a material per face pair (Ka, Kd, Ks from its MTL).
    let mut scene = obj_scene(
        "tests/data/cube_tinyobj/cube.obj",
        "shading = \"flat\"",
        160,
    );
    // Three faces in view, none at a grazing angle.
    scene.camera.eye = scene.camera.target + DVec3::new(1.0, 0.9, 1.1).normalize() * 5.0;
    let materials: std::collections::BTreeSet<String> = scene.objects[0]
        .part_materials()
        .iter()
        .map(|m| format!("{:?}", m.kd))
        .collect();
    assert!(materials.len() >= 3, "{materials:?}");
    let image = render_float(&scene);
    let checked = check_flat_triangles(&scene, &image);
    assert!(checked >= 3, "only {checked} faces checked");
}

#[test]
fn the_cornell_box_light_emits_its_ke() {
    let mut scene = obj_scene(
        "tests/data/cornell_mcguire/CornellBox-Original.obj",
        "two_sided = true",
        96,
    );
    scene.lights.clear();
    scene.ambient = DVec3::ZERO;
    // Look up at the ceiling light from inside the box.
    scene.camera.eye = DVec3::new(0.0, 1.0, 0.5);
    scene.camera.target = DVec3::new(0.0, 2.0, 0.0);
    scene.camera.up = DVec3::Z;
    scene.camera.near = 0.01;
    let image = render_float(&scene);
    let brightest = image
        .pixels
        .iter()
        .map(|p| [p[0], p[1], p[2]])
        .fold([0.0f32; 3], |a, p| if p[0] > a[0] { p } else { a });
    assert_eq!(
        brightest,
        [17.0, 12.0, 4.0],
        "the light's Ke, unlit and unclamped in the float target"
    );
}

#[test]
fn non_uniform_scale_lights_with_the_inverse_transpose_normal() {
    let text = format!(
        "[image]\nwidth = 128\nheight = 128\n{LIGHTS}\n[[objects]]\nmesh = {{ sphere = {{ segments = 128 }} }}\n"
    );
    let mut scene = Scene::from_toml(&text, "scaled.toml").unwrap();
    let scale = DVec3::new(1.2, 0.6, 0.8);
    scene.objects[0].transform = Transform {
        scale,
        rotate_deg: DVec3::new(0.0, 30.0, 20.0),
        ..Transform::default()
    };
    // Every pixel agrees with the f64 equation at its own position and normal…
    let report = compare_with_reference(&scene, 1e-4);
    assert!(report.failures.is_empty(), "{}", report.failures.join("\n"));
    // …and that normal is the ellipsoid's true normal, which the inverse transpose gives (the
    // model matrix itself would tilt it visibly).
    let (_, aovs) = render_with_aovs(&scene);
    let model_view = scene.camera.view() * scene.objects[0].transform.matrix();
    let to_model = model_view.inverse();
    let mut worst: f64 = 0.0;
    for (p, n) in aovs.position.pixels.iter().zip(&aovs.normal.pixels) {
        if p[3] == 0.0 {
            continue;
        }
        let p_model = to_model.transform_point3(DVec3::new(p[0].into(), p[1].into(), p[2].into()));
        // The model-space mesh is the unit sphere (the scale is in the model matrix), whose
        // normal is the point itself; the ellipsoid's normal in view space is M⁻ᵀ of it.
        let n_model = p_model;
        let n_view = to_model.transpose().transform_vector3(n_model).normalize();
        let got = DVec3::new(n[0].into(), n[1].into(), n[2].into());
        worst = worst.max((got - n_view).length());
    }
    assert!(worst < 0.01, "normals off by up to {worst}");
}

#[test]
fn orthographic_camera_matches_the_reference_with_v_along_z() {
    let text = format!(
        "[image]\nwidth = 96\nheight = 64\n[camera]\nprojection = \"orthographic\"\northo_height = 2.5\n{LIGHTS}\n\
         [[objects]]\nmesh = {{ torus = {{}} }}\ntransform = {{ rotate_deg = [50.0, 0.0, 0.0] }}\n"
    );
    let scene = Scene::from_toml(&text, "ortho.toml").unwrap();
    let report = compare_with_reference(&scene, 1e-4);
    assert!(
        report.covered > 1000 && report.failures.is_empty(),
        "{report:?}"
    );
}

#[test]
fn msaa_blends_silhouette_pixels_and_single_sampling_does_not() {
    let text = format!(
        "[image]\nwidth = 64\nheight = 64\nbackground = [5.0, 0.0, 5.0]\n{LIGHTS}\n[[objects]]\nmesh = {{ icosphere = {{}} }}\n"
    );
    let mut scene = Scene::from_toml(&text, "msaa.toml").unwrap();
    let blended = |image: &FloatImage| {
        image
            .pixels
            .iter()
            .filter(|p| p[0] > 2.0 && p[0] < 4.9)
            .count()
    };
    let single = render_float(&scene);
    scene.image.msaa = 4;
    let multi = render_float(&scene);
    assert_eq!(blended(&single), 0);
    assert!(
        blended(&multi) > 50,
        "{} blended edge pixels",
        blended(&multi)
    );
    assert!(!multi.has_non_finite());
}

#[test]
fn primitives_render_in_every_pipeline() {
    for mesh in [
        "cube = {}",
        "plane = {}",
        "torus = {}",
        "icosphere = { subdivisions = 2 }",
    ] {
        for method in ShadingMethod::ALL {
            let text = format!(
                "[image]\nwidth = 48\nheight = 48\n[camera]\neye = [1.5, 2.0, 3.0]\n{LIGHTS}\n[[objects]]\nmesh = {{ {mesh} }}\nshading = \"{}\"\n",
                method.name()
            );
            let scene = Scene::from_toml(&text, "primitive.toml").unwrap();
            let image = render_float(&scene);
            let lit = image.pixels.iter().filter(|p| p[0] > 0.05).count();
            assert!(
                lit > 100 && !image.has_non_finite(),
                "{mesh} with {method:?}: {lit} lit pixels"
            );
        }
    }
    let _ = MeshSource::Cube { size: 1.0 };
}

#[test]
fn back_face_culling_never_changes_an_image() {
    // A one-sided closed mesh seen from outside is culled; the same object two-sided is not
    // (and lights back faces, which are hidden anyway): the images must be identical. Also with
    // a mirroring transform, which swaps which faces are "back".
    for (mesh, scale) in [
        ("sphere = { segments = 24 }", [1.0, 1.0, 1.0]),
        ("torus = {}", [-1.0, 1.0, 1.0]),
        ("cube = {}", [1.0, -1.0, 1.0]),
        ("icosphere = { subdivisions = 2 }", [-1.0, -1.0, -1.0]),
    ] {
        for method in ["phong", "gouraud", "flat", "toon"] {
            let text = format!(
                "[image]\nwidth = 64\nheight = 64\n[camera]\neye = [1.0, 1.5, 3.0]\n{LIGHTS}\n\
                 [[objects]]\nmesh = {{ {mesh} }}\nshading = \"{method}\"\ntransform = {{ scale = {scale:?}, rotate_deg = [10.0, 20.0, 30.0] }}\n"
            );
            let culled = Scene::from_toml(&text, "cull.toml").unwrap();
            let mut both_sides = culled.clone();
            both_sides.objects[0].two_sided = true;
            let (a, b) = (render_float(&culled), render_float(&both_sides));
            assert!(
                a == b,
                "{mesh} {scale:?} {method}: culling changed the image"
            );
            assert!(
                a.pixels.iter().filter(|p| p[0] > 0.0).count() > 200,
                "{mesh}: drawn"
            );
        }
    }
}

#[test]
fn moving_the_camera_inside_a_culled_mesh_asks_for_a_new_prepare() {
    let text = format!(
        "[image]\nwidth = 32\nheight = 32\n{LIGHTS}\n[[objects]]\nmesh = {{ sphere = {{ segments = 16 }} }}\n"
    );
    let scene = Scene::from_toml(&text, "inside.toml").unwrap();
    let mut r = common::renderer();
    let options = vkshade::render::RenderOptions::new(vkshade::render::TargetFormat::Float32);
    let mut frame = r.prepare(&scene, options).unwrap();
    let mut orbit = scene.camera;
    orbit.eye = DVec3::new(3.0, 0.0, 0.0);
    assert!(
        frame.set_camera(&orbit),
        "outside the sphere: the uniforms suffice"
    );
    let mut inside = scene.camera;
    inside.eye = DVec3::new(0.0, 0.0, 0.2);
    assert!(
        !frame.set_camera(&inside),
        "inside the culled sphere: prepare again"
    );
}

/// The pipeline statistics the benchmark reports: lavapipe counts them, and they add up. The
/// sphere's shared vertices, drawn in `Mesh::in_draw_order`, are each shaded well under twice
/// (an unordered triangle list would shade up to three times per triangle).
#[test]
fn pipeline_statistics_count_the_shaders_work() {
    let scene = common::example_sphere(64, ShadingMethod::Gouraud, 128);
    let mesh = scene.objects[0].mesh.build();
    let mut r = common::renderer();
    let options = vkshade::render::RenderOptions::new(vkshade::render::TargetFormat::Srgb8);
    let (counted, uncounted, image) = common::validated(&mut r, |r| {
        let frame = r.prepare(&scene, options).expect("prepare");
        assert!(
            r.count_invocations(true),
            "lavapipe has pipeline statistics"
        );
        r.draw(&frame).expect("draw");
        let counted = r.last_statistics().expect("counted");
        r.count_invocations(false);
        r.draw(&frame).expect("draw");
        (counted, r.last_statistics(), frame.read().color)
    });
    assert_eq!(uncounted, None, "not counted once counting is off");
    assert_eq!(counted.clipping_invocations, mesh.triangle_count() as u64);
    let vertices = mesh.positions.len() as u64;
    assert!(
        (vertices..2 * vertices).contains(&counted.vertex_invocations),
        "{} vertex shader runs for {vertices} vertices",
        counted.vertex_invocations
    );
    let vkshade::image::Rendered::Srgb8(image) = image else {
        panic!("an 8-bit target")
    };
    let covered = image
        .pixels
        .iter()
        .filter(|&&p| p != image.pixels[0])
        .count() as u64;
    assert!(covered > 1000, "the sphere covers {covered} pixels");
    assert!(
        counted.fragment_invocations >= covered,
        "{} fragment shader runs for {covered} covered pixels",
        counted.fragment_invocations
    );
}

/// A scene built in code goes through the file format's checks when it is rendered: an inline
/// mesh whose triangle names a vertex that does not exist is an error naming the object, not a
/// panic, and so is a light no file could describe.
#[test]
fn a_code_built_scene_with_a_bad_mesh_or_light_is_refused_by_the_renderer() {
    use std::sync::Arc;
    use vkshade::mesh::Mesh;
    use vkshade::scene::{MeshSource, Object, Scene};
    use vkshade::shading::{Light, LightKind};
    let mut scene = Scene::default();
    scene.image.width = 32;
    scene.image.height = 32;
    scene.lights.push(Light::new(LightKind::Directional));
    let bad = Mesh {
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        normals: vec![[0.0, 0.0, 1.0]; 3],
        indices: vec![0, 1, 9],
    };
    scene
        .objects
        .push(Object::new("broken", MeshSource::Inline(Arc::new(bad))));
    let mut renderer = common::renderer();
    let error = renderer.render_float(&scene).expect_err("a bad index");
    assert!(
        error
            .to_string()
            .contains("objects[0].mesh: object \"broken\""),
        "{error}"
    );
    scene.objects.clear();
    scene.lights[0].intensity.x = f64::NAN;
    let error = renderer.render_float(&scene).expect_err("a NaN light");
    assert!(error.to_string().contains("lights[0].intensity"), "{error}");
}
