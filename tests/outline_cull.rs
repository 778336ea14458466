//! The outline's hull pushed and culled in compute passes (outline_push.comp, outline_cull.comp,
//! outline_pack.comp) draws the same pixels, bit for bit, as the hull pushed in the vertex shader
//! with every triangle drawn (outline.vert, `--outline-vertex-shader`).

mod common;

use common::{frame_bits as bits, renderer, repo_path, validated};
use glam::DVec3;
use vkshade::image::Rendered;
use vkshade::render::{Frame, RenderOptions, TargetFormat};
use vkshade::scene::{MeshSource, Outline, Scene};

/// The toon scene (sphere, torus, cube; the sphere and the cube partly outside the image).
fn toon(width: u32, height: u32) -> Scene {
    let mut scene = Scene::load(repo_path("scenes/toon.toml")).expect("toon scene");
    scene.override_with(None, Some(width), Some(height));
    scene
}

/// How many pixels have the outline's colour (black) in an sRGB frame.
fn outline_pixels(frame: &Frame) -> usize {
    match &frame.color {
        Rendered::Srgb8(image) => image.pixels.iter().filter(|p| p[..3] == [0, 0, 0]).count(),
        Rendered::Float(image) => image
            .pixels
            .iter()
            .filter(|p| p[..3] == [0.0, 0.0, 0.0])
            .count(),
    }
}

/// The frame of `scene` with `options`, tiled when `tile` is given.
fn render(scene: &Scene, options: RenderOptions, tile: Option<u32>) -> Frame {
    let mut r = renderer();
    validated(&mut r, |r| match tile {
        Some(tile) => vkshade::tiles::render_tiled(r, scene, options, tile).expect("tiled render"),
        None => r.render_frame(scene, options).expect("render"),
    })
}

/// Renders `scene` through both paths and requires the same bits and a visible outline; the
/// culled path must be the one `explain` names.
fn assert_same(name: &str, scene: &Scene, options: RenderOptions, tile: Option<u32>) {
    let culled = options.with_outline_vertex_shader(false);
    let vertex_shader = options.with_outline_vertex_shader(true);
    let explanation = vkshade::render::explain(scene, culled).join("\n");
    assert!(
        explanation.contains("outline_cull.comp"),
        "{name}: {explanation}"
    );
    let a = render(scene, culled, tile);
    let b = render(scene, vertex_shader, tile);
    let outline = outline_pixels(&b);
    assert!(outline > 50, "{name}: {outline} outline pixels");
    let (a, b) = (bits(&a), bits(&b));
    assert_eq!(a.len(), b.len(), "{name}");
    let differing = a.iter().zip(&b).filter(|(x, y)| x != y).count();
    assert_eq!(differing, 0, "{name}: {differing} channels differ");
}

#[test]
fn the_toon_scene_is_the_same_through_both_paths() {
    let srgb = RenderOptions::new(TargetFormat::Srgb8);
    let float = RenderOptions::new(TargetFormat::Float32);
    assert_same("toon 320x160", &toon(320, 160), srgb, None);
    assert_same("toon 211x97 float", &toon(211, 97), float, None);
    assert_same("toon 640x320", &toon(640, 320), srgb, None);
}

#[test]
fn mirrored_overlapping_and_wide_outlines_are_the_same() {
    let srgb = RenderOptions::new(TargetFormat::Srgb8);
    // Mirroring transforms: the hull's front faces wind clockwise.
    let mut mirrored = toon(256, 128);
    mirrored.objects[0].transform.scale = DVec3::new(-1.0, 1.0, 1.2);
    mirrored.objects[1].transform.scale = DVec3::new(1.0, -1.0, 1.0);
    assert_same("mirrored", &mirrored, srgb, None);
    // The torus in front of the sphere, overlapping it; wide outlines.
    let mut overlapping = toon(256, 128);
    overlapping.objects[1].transform.translate = DVec3::new(-1.6, 0.3, 1.0);
    overlapping.objects[2].transform.translate = DVec3::new(-0.6, -0.2, -1.5);
    for object in &mut overlapping.objects {
        object.outline = Some(Outline {
            width_px: 7.5,
            color: DVec3::ZERO,
        });
    }
    assert_same("overlapping", &overlapping, srgb, None);
    // A finely tessellated torus filling the image, cut by the near plane (its hull's vertices
    // behind the eye are clipped: those triangles are kept).
    let mut close = toon(160, 160);
    close.objects.truncate(2);
    close.objects.remove(0);
    close.objects[0].mesh = MeshSource::Torus {
        major: 1.0,
        minor: 0.4,
        segments: 96,
        sides: 48,
    };
    close.objects[0].two_sided = true;
    close.camera.eye = DVec3::new(0.0, 0.9, 1.3);
    assert_same("torus near the eye", &close, srgb, None);
    // Many small triangles (an icosphere), partly outside the image.
    let mut fine = toon(200, 150);
    fine.objects[0].mesh = MeshSource::Icosphere {
        subdivisions: 5,
        radius: 1.0,
    };
    fine.objects[0].transform.translate = DVec3::new(-2.9, 0.8, 0.0);
    assert_same("icosphere", &fine, srgb, None);
}

#[test]
fn tiles_and_per_term_images_are_the_same() {
    let srgb = RenderOptions::new(TargetFormat::Srgb8);
    let scene = toon(300, 150);
    assert_same("tiles of 64", &scene, srgb, Some(64));
    assert_same("tiles of 100", &scene, srgb, Some(100));
    let aovs = RenderOptions::new(TargetFormat::Float32).with_aovs(true);
    assert_same("per-term images", &toon(160, 80), aovs, None);
}

#[test]
fn a_moved_camera_culls_for_the_new_view() {
    let options = RenderOptions::new(TargetFormat::Srgb8);
    let scene = toon(200, 100);
    let mut r = renderer();
    validated(&mut r, |r| {
        let mut culled = r.prepare(&scene, options).expect("prepare");
        let mut vertex_shader = r
            .prepare(&scene, options.with_outline_vertex_shader(true))
            .expect("prepare");
        for step in 0..4 {
            let angle = f64::from(step) * 0.7;
            let mut camera = scene.camera;
            camera.eye = DVec3::new(7.5 * angle.sin(), 1.2 + f64::from(step), 7.5 * angle.cos());
            assert!(culled.set_camera(&camera) && vertex_shader.set_camera(&camera));
            r.draw(&culled).expect("draw");
            let a = bits(&culled.read());
            r.draw(&vertex_shader).expect("draw");
            let b = bits(&vertex_shader.read());
            let differing = a.iter().zip(&b).filter(|(x, y)| x != y).count();
            assert_eq!(differing, 0, "camera {step}: {differing} channels differ");
        }
    });
}

#[test]
fn multisampled_outlines_keep_the_vertex_shader() {
    let options = RenderOptions::new(TargetFormat::Srgb8);
    let mut scene = toon(160, 80);
    scene.image.msaa = 4;
    let explanation = vkshade::render::explain(&scene, options).join("\n");
    assert!(
        !explanation.contains("outline_cull.comp") && explanation.contains("outline pass"),
        "{explanation}"
    );
    let a = render(&scene, options, None);
    let b = render(&scene, options.with_outline_vertex_shader(true), None);
    assert!(
        bits(&a) == bits(&b),
        "the option changed a multisampled image"
    );
    let dark = match &a.color {
        Rendered::Srgb8(image) => image.pixels.iter().filter(|p| p[0] < 40).count(),
        Rendered::Float(_) => unreachable!("an sRGB frame was asked for"),
    };
    assert!(dark > 50, "{dark} dark (outline) pixels");
}
