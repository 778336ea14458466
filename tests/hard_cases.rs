//! Hard cases stay numerically stable (docs/hard-cases.md): every case renders to a float
//! target with no NaN or infinity in any pixel, and agrees with the f64 reference where the
//! reference is defined, to a tolerance written next to the case.

mod common;

use std::sync::Arc;

use common::{compare_with_reference, render_float, render_srgb8, render_with_aovs};
use glam::DVec3;
use vkshade::image::FloatImage;
use vkshade::image::compare::{self, Tolerance, Units};
use vkshade::mesh::Mesh;
use vkshade::scene::{MeshSource, Object, Scene, Transform};

/// f32 inputs alone cost about n·2⁻²⁴ relative error in the highlight at shininess n.
fn highlight_tolerance(n: f64) -> f64 {
    (8.0 * n * 2f64.powi(-24)).max(1e-4)
}

fn sphere(lights: &str, material: &str) -> Scene {
    let text = format!(
        "[image]\nwidth = 96\nheight = 96\n{lights}\n[materials.m]\n{material}\n\
         [[objects]]\nmesh = {{ sphere = {{ segments = 48 }} }}\nmaterial = \"m\"\n"
    );
    Scene::from_toml(&text, "hard.toml").expect("scene")
}

const POINT: &str = "[[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\n";

fn assert_finite(name: &str, image: &FloatImage) {
    assert!(!image.has_non_finite(), "{name}: a NaN or infinite pixel");
}

fn assert_reference(name: &str, scene: &Scene, tolerance: f64) {
    let report = compare_with_reference(scene, tolerance);
    assert!(
        report.failures.is_empty(),
        "{name} (tolerance {tolerance:.1e}):\n{}",
        report.failures.join("\n")
    );
    assert!(
        report.near_discontinuity * 1000 <= report.covered.max(1),
        "{name}: {report:?}"
    );
}

#[test]
fn shininess_zero_fractional_and_huge() {
    // n = 0: the specular term is exactly k_s I_l wherever N·L > 0 (pow(0, 0) is never called).
    let scene = sphere(POINT, "ks = [0.5, 0.25, 0.125]\nshininess = 0.0");
    assert_reference("n = 0", &scene, 1e-4);
    let (color, aovs) = render_with_aovs(&scene);
    assert_finite("n = 0", &color);
    for (s, c) in aovs.specular.pixels.iter().zip(&aovs.cosines.pixels) {
        if s[3] == 1.0 && c[0] > 1e-5 {
            assert_eq!([s[0], s[1], s[2]], [0.5, 0.25, 0.125]);
        }
    }
    for n in [0.5, 1.5, 100.0, 10_000.0] {
        let scene = sphere(POINT, &format!("ks = [0.5, 0.5, 0.5]\nshininess = {n}"));
        assert_finite(&format!("n = {n}"), &render_float(&scene));
        assert_reference(&format!("n = {n}"), &scene, highlight_tolerance(n));
    }
    // The highlight narrows as n grows, and never overflows.
    let lit = |n: f64| {
        let (_, aovs) = render_with_aovs(&sphere(
            POINT,
            &format!("ks = [1.0, 1.0, 1.0]\nshininess = {n}"),
        ));
        aovs.specular.pixels.iter().filter(|p| p[0] > 0.01).count()
    };
    let (wide, narrow) = (lit(100.0), lit(10_000.0));
    assert!(
        narrow < wide && wide > 0,
        "n = 100: {wide} highlight pixels, n = 10000: {narrow}"
    );
}

#[test]
fn no_specular_on_the_dark_side() {
    // R·V < 0 and N·L < 0 somewhere on the sphere: wherever N·L ≤ 0 the specular term is 0.
    let lights = "[[lights]]\nkind = \"point\"\nposition = [0.0, 0.0, -4.0]\n[[lights]]\nkind = \"directional\"\ndirection = [1.0, 0.0, 0.2]\n";
    let scene = sphere(lights, "ks = [1.0, 1.0, 1.0]\nshininess = 0.0");
    let (color, aovs) = render_with_aovs(&scene);
    assert_finite("dark side", &color);
    let mut dark = 0;
    for (s, c) in aovs.specular.pixels.iter().zip(&aovs.cosines.pixels) {
        if s[3] == 1.0 && c[0] <= 0.0 && s[0] == 0.0 {
            dark += 1;
        }
    }
    assert!(dark > 100, "{dark} dark-side pixels without specular");
    assert_reference("dark side", &scene, 1e-4);
}

#[test]
fn a_light_on_the_surface_or_closer_than_a_micrometre() {
    // The sphere's point nearest the camera is (0, 0, 1): a light there, and one 1e-7 away, with
    // c = 0 (so f_rad = 1 / (q d²) grows without bound near it).
    for z in [1.0, 1.0 + 1e-7, 1.05] {
        let lights = format!(
            "[[lights]]\nkind = \"point\"\nposition = [0.0, 0.0, {z}]\nattenuation = [0.0, 0.0, 1.0]\n"
        );
        let scene = sphere(&lights, "ks = [0.5, 0.5, 0.5]");
        let image = render_float(&scene);
        assert_finite(&format!("light at z = {z}"), &image);
    }
    // Away from the singularity the reference agrees (f_rad's relative error is 2·Δd/d).
    let scene = sphere(
        "[[lights]]\nkind = \"point\"\nposition = [0.0, 0.0, 1.3]\nattenuation = [0.0, 0.0, 1.0]\n",
        "ks = [0.5, 0.5, 0.5]",
    );
    assert_reference("light 0.3 from the surface", &scene, 1e-3);
}

#[test]
fn spot_edges_and_extremes() {
    for (cutoff, inner, exponent) in [
        (0.0, 0.0, 0.0f64),
        (90.0, 90.0, 0.0),
        (90.0, 45.0, 128.0),
        (30.0, 30.0, 128.0),
        (45.0, 0.0, 1.0),
    ] {
        let lights = format!(
            "[[lights]]\nkind = \"spot\"\nposition = [0.0, 0.0, 3.0]\ndirection = [0.0, 0.0, -1.0]\n\
             cutoff_deg = {cutoff}\ninner_deg = {inner}\nexponent = {exponent}\n"
        );
        let scene = sphere(&lights, "ks = [0.5, 0.5, 0.5]");
        let name = format!("spot cutoff {cutoff}, inner {inner}, exponent {exponent}");
        assert_finite(&name, &render_float(&scene));
        assert_reference(&name, &scene, highlight_tolerance(exponent.max(32.0)));
    }
    // The surface exactly on the cone: a spot aimed so that the sphere's centre pixel sits on it.
    let lights = "[[lights]]\nkind = \"spot\"\nposition = [0.0, 0.0, 3.0]\ndirection = [0.0, 0.3, -1.0]\ncutoff_deg = 16.69924423399362\n";
    let scene = sphere(lights, "ks = [0.5, 0.5, 0.5]");
    assert_finite("surface on the cone", &render_float(&scene));
}

fn inline_object(mesh: Mesh, two_sided: bool) -> Scene {
    let mut scene = sphere(POINT, "ks = [0.5, 0.5, 0.5]");
    let mut object = Object::new("hard mesh", MeshSource::Inline(Arc::new(mesh)));
    object.two_sided = two_sided;
    scene.objects = vec![object];
    scene
}

fn mesh(positions: &[[f32; 3]], normals: &[[f32; 3]], indices: &[u32]) -> Mesh {
    Mesh {
        positions: positions.to_vec(),
        normals: normals.to_vec(),
        indices: indices.to_vec(),
    }
}

#[test]
fn degenerate_meshes_and_normals_that_cancel() {
    let quad = [
        [-1.0, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ];
    let cases: Vec<(&str, Mesh, bool)> = vec![
        // Opposite vertex normals: their interpolation passes through zero inside the triangles.
        (
            "normals that cancel",
            mesh(
                &quad,
                &[
                    [0.0, 0.0, 1.0],
                    [0.0, 0.0, -1.0],
                    [0.0, 0.0, -1.0],
                    [0.0, 0.0, 1.0],
                ],
                &[0, 1, 2, 0, 2, 3],
            ),
            false,
        ),
        (
            "normals that cancel, two-sided",
            mesh(
                &quad,
                &[
                    [1.0, 0.0, 0.0],
                    [-1.0, 0.0, 0.0],
                    [-1.0, 0.0, 0.0],
                    [1.0, 0.0, 0.0],
                ],
                &[0, 1, 2, 0, 2, 3],
            ),
            true,
        ),
        // A two-sided sheet: the same triangles in both windings, normals from averaging.
        (
            "two-sided sheet",
            Mesh {
                positions: quad.to_vec(),
                normals: vec![],
                indices: vec![0, 1, 2, 0, 2, 3, 0, 2, 1, 0, 3, 2],
            }
            .with_smooth_normals(&Default::default()),
            true,
        ),
        // Zero-area and sliver triangles, duplicate vertices.
        (
            "zero area and slivers",
            Mesh {
                positions: vec![
                    [0.0, 0.0, 0.0],
                    [1.0, 0.0, 0.0],
                    [2.0, 0.0, 0.0],
                    [0.0, 1e-12, 0.0],
                    [0.0, 0.0, 0.0],
                    [0.0, 1.0, 0.0],
                ],
                normals: vec![],
                indices: vec![0, 1, 2, 0, 1, 3, 0, 4, 5, 0, 1, 5],
            }
            .with_smooth_normals(&Default::default()),
            false,
        ),
        // A mesh that is one point.
        (
            "one point",
            Mesh {
                positions: vec![[0.3, 0.3, 0.3]; 3],
                normals: vec![],
                indices: vec![0, 1, 2],
            }
            .with_smooth_normals(&Default::default()),
            false,
        ),
    ];
    for (name, mesh, two_sided) in cases {
        assert!(
            mesh.normals.iter().all(|n| n.iter().all(|c| c.is_finite())),
            "{name}: normals"
        );
        let scene = inline_object(mesh, two_sided);
        for method in vkshade::shading::ShadingMethod::ALL {
            let mut s = scene.clone();
            s.override_with(Some(method), None, None);
            assert_finite(&format!("{name} ({method:?})"), &render_float(&s));
        }
        let (_, aovs) = render_with_aovs(&scene);
        assert!(
            !aovs.normal.has_non_finite() && !aovs.specular.has_non_finite(),
            "{name}: AOVs"
        );
    }
}

#[test]
fn extreme_non_uniform_scale() {
    let mut scene = sphere(POINT, "ks = [0.5, 0.5, 0.5]");
    scene.objects[0].mesh = MeshSource::Sphere {
        segments: 96,
        rings: 48,
        radius: 1.0,
    };
    scene.objects[0].transform = Transform {
        scale: DVec3::new(1000.0, 1.0, 0.001),
        ..Transform::default()
    };
    scene.camera.eye = DVec3::new(0.0, 0.6, 3.0);
    assert_finite("scale (1000, 1, 0.001)", &render_float(&scene));
    assert_reference("scale (1000, 1, 0.001)", &scene, 1e-4);
}

/// The example sphere, with everything (object, camera, lights) moved by `offset`.
fn moved(offset: DVec3) -> Scene {
    let mut scene = sphere(POINT, "ks = [0.5, 0.5, 0.5]\nshininess = 60.0");
    scene.objects[0].transform.translate += offset;
    scene.camera.eye += offset;
    scene.camera.target += offset;
    for light in &mut scene.lights {
        light.position += offset;
    }
    scene
}

#[test]
fn far_from_the_origin_the_highlight_stays_where_it_is() {
    let home = render_float(&moved(DVec3::ZERO));
    for offset in [1e6, 1e7] {
        let away = render_float(&moved(DVec3::splat(offset)));
        let comparison = compare::compare(&home, &away, Units::Linear, &Tolerance::FLOAT).unwrap();
        assert!(
            comparison.passed(),
            "at {offset:e}: {}",
            comparison.verdict()
        );
        assert!(comparison.max_abs < 1e-3, "at {offset:e}: {comparison}");
    }
}

#[test]
fn reversed_z_separates_planes_a_millimetre_apart_a_kilometre_away() {
    let text = "[image]\nwidth = 64\nheight = 64\n[camera]\neye = [0.0, 0.0, 0.0]\ntarget = [0.0, 0.0, -1.0]\nnear = 1e-4\nfar = 1e6\n\
                [ambient]\nintensity = [0.0, 0.0, 0.0]\n\
                [materials.front]\nka = [0, 0, 0]\nkd = [0, 0, 0]\nks = [0, 0, 0]\nemission = [1.0, 0.0, 0.0]\n\
                [materials.back]\nka = [0, 0, 0]\nkd = [0, 0, 0]\nks = [0, 0, 0]\nemission = [0.0, 1.0, 0.0]\n\
                [[objects]]\nmesh = { plane = { size = 2000.0 } }\nmaterial = \"back\"\ntransform = { translate = [0.0, 0.0, -1000.001], rotate_deg = [90.0, 0.0, 0.0] }\n\
                [[objects]]\nmesh = { plane = { size = 2000.0 } }\nmaterial = \"front\"\ntransform = { translate = [0.0, 0.0, -1000.0], rotate_deg = [90.0, 0.0, 0.0] }\n";
    let mut scene = Scene::from_toml(text, "planes.toml").unwrap();
    let image = render_float(&scene);
    assert!(
        image.pixels.iter().all(|p| p[..3] == [1.0, 0.0, 0.0]),
        "the far plane shows through"
    );
    // Drawn in the other order, the result is the same.
    scene.objects.reverse();
    let image = render_float(&scene);
    assert!(
        image.pixels.iter().all(|p| p[..3] == [1.0, 0.0, 0.0]),
        "the far plane shows through"
    );
}

#[test]
fn hdr_in_the_float_output_and_clean_clamping_in_png() {
    let lights = "[[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\nintensity = [1000.0, 1000.0, 1000.0]\n";
    let scene = sphere(
        lights,
        "ka = [0.5, 0.5, 0.5]\nkd = [0.8, 0.8, 0.8]\nks = [0.9, 0.9, 0.9]",
    );
    let float = render_float(&scene);
    assert_finite("HDR", &float);
    let brightest = float.pixels.iter().map(|p| p[0]).fold(0.0, f32::max);
    assert!(brightest > 100.0, "HDR values are kept: {brightest}");
    let png = render_srgb8(&scene);
    for (f, s) in float.pixels.iter().zip(&png.pixels) {
        for c in 0..3 {
            if f[c] >= 1.0 {
                assert_eq!(s[c], 255, "a value above 1 saturates, never wraps");
            }
        }
    }
    assert_reference("HDR", &scene, 1e-4);
}
