//! Correctness, not only regression: the fragment-lit render against the lighting equation
//! evaluated in f64 at the exact sphere point seen through each pixel centre; and the notes'
//! "Gouraud shading problem", measured.

mod common;

use common::{example_sphere, luminance, render_float};
use glam::DVec3;
use vkshade::image::FloatImage;
use vkshade::scene::Scene;
use vkshade::shading::ShadingMethod;
use vkshade::study::analytic::AnalyticSphere;

/// A background no lit pixel can have, so that coverage is known exactly.
const BACKGROUND: DVec3 = DVec3::new(5.0, 0.0, 5.0);

fn covered(p: [f32; 4]) -> bool {
    p[0] != BACKGROUND.x as f32 || p[1] != 0.0 || p[2] != BACKGROUND.z as f32
}

/// The analytic image (`study::analytic`): per pixel centre, the exact ray–sphere hit, exact
/// normal and the f64 lighting equation; `None` where the ray misses the sphere.
fn analytic(scene: &Scene) -> Vec<Option<DVec3>> {
    AnalyticSphere::from_scene(scene)
        .expect("a sphere scene")
        .image(scene.image.width, scene.image.height)
        .pixels
}

#[test]
fn fragment_lit_fine_sphere_matches_the_exact_sphere_in_f64() {
    let mut scene = example_sphere(128, ShadingMethod::Phong, 256);
    scene.image.background = BACKGROUND;
    let gpu = render_float(&scene);
    let cpu = analytic(&scene);
    let (mut sum_sq, mut n, mut worst) = (0.0, 0usize, 0.0f64);
    for (g, c) in gpu.pixels.iter().zip(&cpu) {
        if let (true, Some(c)) = (covered(*g), c) {
            for k in 0..3 {
                let d = f64::from(g[k]) - c[k];
                sum_sq += d * d;
                worst = worst.max(d.abs());
            }
            n += 1;
        }
    }
    let rmse = (sum_sq / (3 * n) as f64).sqrt();
    assert!(n > 20_000, "only {n} pixels covered");
    assert!(
        rmse <= 2e-3,
        "RMSE {rmse:.3e} against the analytic sphere (max {worst:.3e}) over {n} pixels"
    );
}

fn peak_luminance(image: &FloatImage) -> f64 {
    image
        .pixels
        .iter()
        .map(|&p| luminance(p))
        .fold(0.0, f64::max)
}

/// (Phong peak − Gouraud peak) / Phong peak for the example sphere with S segments, averaged over
/// a few positions of the point light: where the highlight falls relative to the vertices is
/// luck, its average is not (the loss shrinks roughly as n·(2π/S)²).
fn highlight_gap(segments: u32) -> f64 {
    let positions = [
        [2.0, 2.0, 3.0],
        [1.7, 2.3, 3.0],
        [2.3, 1.6, 3.2],
        [-1.5, 2.1, 2.8],
        [0.4, -2.2, 3.1],
        [-2.4, -0.3, 2.9],
    ];
    let mut sum = 0.0;
    for position in positions {
        let peak = |method| {
            let mut scene = example_sphere(segments, method, 128);
            scene.lights[0].position = DVec3::from_array(position);
            peak_luminance(&render_float(&scene))
        };
        let (gouraud, phong) = (peak(ShadingMethod::Gouraud), peak(ShadingMethod::Phong));
        sum += (phong - gouraud) / phong;
    }
    sum / positions.len() as f64
}

#[test]
fn gouraud_highlight_is_dimmer_on_a_coarse_sphere_and_the_gap_shrinks() {
    let gaps: Vec<(u32, f64)> = [12, 24, 48, 96, 192]
        .into_iter()
        .map(|s| (s, highlight_gap(s)))
        .collect();
    eprintln!("mean highlight gap (Phong − Gouraud) / Phong: {gaps:?}");
    assert!(
        gaps[0].1 > 0.05,
        "the coarse Gouraud highlight should be clearly dimmer: {gaps:?}"
    );
    for pair in gaps.windows(2) {
        assert!(
            pair[1].1 < pair[0].1,
            "the gap should shrink as S grows: {gaps:?}"
        );
    }
    assert!(
        gaps.iter().all(|g| g.1 >= -1e-3),
        "Gouraud never brightens the peak: {gaps:?}"
    );
}
