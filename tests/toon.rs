//! The notes' simple non-photorealistic rendering: only two colours for diffuse, one for
//! highlights, and a black line at the silhouette.

mod common;

use std::collections::BTreeSet;

use common::{check_golden_srgb8, render_float, render_srgb8, repo_path};
use glam::DVec3;
use vkshade::image::FloatImage;
use vkshade::scene::Scene;

fn key(p: [f32; 4]) -> [u32; 3] {
    [p[0].to_bits(), p[1].to_bits(), p[2].to_bits()]
}

fn rgb(c: DVec3) -> [u32; 3] {
    key([c.x as f32, c.y as f32, c.z as f32, 1.0])
}

/// The toon scene (three objects, white background, black outlines), optionally without outlines.
fn toon_scene(outlines: bool, size: (u32, u32)) -> Scene {
    let mut scene = Scene::load(repo_path("scenes/toon.toml")).unwrap();
    scene.override_with(None, Some(size.0), Some(size.1));
    if !outlines {
        for object in &mut scene.objects {
            object.outline = None;
        }
    }
    scene
}

/// Every pixel is the background, an outline, or one of each object's three toon colours; and
/// each object shows both of its tones.
#[test]
fn a_toon_image_has_only_its_few_colours() {
    let scene = toon_scene(true, (320, 160));
    let image = render_float(&scene);
    let mut allowed: BTreeSet<[u32; 3]> = BTreeSet::new();
    allowed.insert(rgb(scene.image.background));
    allowed.insert(rgb(DVec3::ZERO));
    for object in &scene.objects {
        let t = object.material.toon;
        allowed.extend([rgb(t.dark), rgb(t.light), rgb(t.highlight)]);
    }
    let seen: BTreeSet<[u32; 3]> = image.pixels.iter().map(|p| key(*p)).collect();
    let stray: Vec<_> = seen.difference(&allowed).collect();
    assert!(
        stray.is_empty(),
        "{} colours that are no toon colour, e.g. {:?}",
        stray.len(),
        &stray[..stray.len().min(3)]
    );
    for object in &scene.objects {
        let t = object.material.toon;
        assert!(
            seen.contains(&rgb(t.dark)) && seen.contains(&rgb(t.light)),
            "{}: both tones",
            object.name
        );
    }
    let highlight = scene.objects[0].material.toon.highlight;
    assert!(
        seen.contains(&rgb(highlight)),
        "the sphere has its highlight"
    );
}

#[test]
fn every_light_kind_and_several_lights_keep_the_steps_hard() {
    let text = "[image]\nwidth = 96\nheight = 96\n\
                [[lights]]\nkind = \"spot\"\nposition = [0.0, 2.0, 3.0]\ndirection = [0.0, -0.6, -1.0]\ncutoff_deg = 25.0\ninner_deg = 15.0\nexponent = 2.0\nattenuation = [1.0, 0.1, 0.05]\n\
                [[lights]]\nkind = \"point\"\nposition = [-2.0, 0.0, 2.0]\nintensity = [0.5, 0.5, 0.5]\nattenuation = [1.0, 0.0, 0.2]\n\
                [[lights]]\nkind = \"directional\"\ndirection = [1.0, 0.0, -0.3]\nintensity = [0.4, 0.4, 0.4]\n\
                [materials.m]\nkd = [0.2, 0.5, 0.9]\nspecular = \"blinn\"\n\
                [[objects]]\nmesh = { sphere = { segments = 48 } }\nmaterial = \"m\"\nshading = \"toon\"\n";
    let scene = Scene::from_toml(text, "lights.toml").unwrap();
    let image = render_float(&scene);
    let t = scene.objects[0].material.toon;
    let allowed: BTreeSet<[u32; 3]> = [
        rgb(DVec3::ZERO),
        rgb(t.dark),
        rgb(t.light),
        rgb(t.highlight),
    ]
    .into();
    let seen: BTreeSet<[u32; 3]> = image.pixels.iter().map(|p| key(*p)).collect();
    assert!(seen.is_subset(&allowed), "{} colours", seen.len());
    assert!(
        seen.len() >= 3,
        "dark, light and background at least: {}",
        seen.len()
    );
}

/// Whether `mask` holds within `radius` pixels (a square window) of (x, y).
fn near(mask: &[bool], width: u32, height: u32, x: u32, y: u32, radius: i64) -> bool {
    for dy in -radius..=radius {
        for dx in -radius..=radius {
            let (nx, ny) = (i64::from(x) + dx, i64::from(y) + dy);
            if nx >= 0
                && ny >= 0
                && nx < i64::from(width)
                && ny < i64::from(height)
                && mask[(ny * i64::from(width) + nx) as usize]
            {
                return true;
            }
        }
    }
    false
}

#[test]
fn outline_pixels_lie_on_the_silhouette_and_only_near_it() {
    let (w, h) = (320, 160);
    let with = render_float(&toon_scene(true, (w, h)));
    let without = render_float(&toon_scene(false, (w, h)));
    let background = key(without.pixels[0]);
    let covered: Vec<bool> = without
        .pixels
        .iter()
        .map(|p| key(*p) != background)
        .collect();
    let is_outline = |img: &FloatImage, i: usize| key(img.pixels[i]) == rgb(DVec3::ZERO);
    // The silhouette: covered pixels next to an uncovered one.
    let uncovered: Vec<bool> = covered.iter().map(|c| !c).collect();
    let silhouette: Vec<bool> = (0..covered.len())
        .map(|i| covered[i] && near(&uncovered, w, h, i as u32 % w, i as u32 / w, 1))
        .collect();
    let outline: Vec<bool> = (0..covered.len()).map(|i| is_outline(&with, i)).collect();
    let width_px = 3;
    let far = (0..outline.len())
        .filter(|&i| {
            outline[i] && !near(&silhouette, w, h, i as u32 % w, i as u32 / w, width_px + 1)
        })
        .count();
    assert_eq!(far, 0, "outline pixels away from the silhouette");
    let silhouette_count = silhouette.iter().filter(|s| **s).count();
    let outlined = (0..silhouette.len())
        .filter(|&i| silhouette[i] && near(&outline, w, h, i as u32 % w, i as u32 / w, 2))
        .count();
    assert!(silhouette_count > 500, "{silhouette_count}");
    // The convex sphere and the hard-edged cube (left and right thirds) have no gaps at all; the
    // torus, whose inner silhouette meets itself at grazing angles, nearly none.
    let outlined_in = |keep: &dyn Fn(u32) -> bool| {
        let sil: Vec<usize> = (0..silhouette.len())
            .filter(|&i| silhouette[i] && keep(i as u32 % w))
            .collect();
        let done = sil
            .iter()
            .filter(|&&i| near(&outline, w, h, i as u32 % w, i as u32 / w, 2))
            .count();
        (done, sil.len())
    };
    for (name, keep) in [
        ("sphere", &(|x: u32| x < w / 3) as &dyn Fn(u32) -> bool),
        ("cube", &|x: u32| x > 2 * w / 3),
    ] {
        let (done, all) = outlined_in(keep);
        assert!(
            done as f64 >= 0.99 * all as f64,
            "{name}: only {done} of {all} silhouette pixels outlined"
        );
    }
    assert!(
        outlined as f64 >= 0.9 * silhouette_count as f64,
        "only {outlined} of {silhouette_count} silhouette pixels have an outline beside them (gaps)"
    );
    // And the outline is drawn only when asked for: no outline colour without it.
    assert!(!(0..covered.len()).any(|i| is_outline(&without, i)));
}

#[test]
fn goldens_at_two_resolutions() {
    // Each of the toon scene's objects alone, and Spot from tests/data, with outlines.
    let full = toon_scene(true, (128, 128));
    for (name, index) in [("sphere", 0), ("torus", 1), ("cube", 2)] {
        for size in [96, 192] {
            let mut scene = full.clone();
            scene.objects = vec![full.objects[index].clone()];
            scene.objects[0].transform.translate = DVec3::ZERO;
            scene.camera.eye = DVec3::new(0.0, 1.0, 4.5);
            scene.override_with(None, Some(size), Some(size));
            check_golden_srgb8(&format!("toon_{name}_{size}"), &render_srgb8(&scene));
        }
    }
    for size in [96, 192] {
        let text = format!(
            "[image]\nwidth = {size}\nheight = {size}\nbackground = [1.0, 1.0, 1.0]\n[camera]\neye = [1.6, 0.8, 2.0]\ntarget = [0.0, 0.1, 0.0]\nfov_y_deg = 40.0\n\
             [[lights]]\nkind = \"directional\"\ndirection = [-1.0, -1.0, -1.0]\n\
             [materials.cow]\nkd = [0.95, 0.9, 0.8]\nks = [0.0, 0.0, 0.0]\n\
             [[objects]]\nmesh = {{ obj = \"tests/data/spot/spot_triangulated.obj\" }}\nmaterial = \"cow\"\nshading = \"toon\"\noutline = {{ width_px = 2.0 }}\n"
        );
        let scene = Scene::from_toml(&text, repo_path("toon-spot.toml")).unwrap();
        check_golden_srgb8(&format!("toon_spot_{size}"), &render_srgb8(&scene));
    }
}
