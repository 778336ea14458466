use super::*;
use crate::image::{FloatImage, Srgb8Image};

const STEP: f32 = 1.0 / 255.0;

fn row(values: &[f32]) -> FloatImage {
    FloatImage {
        width: values.len() as u32,
        height: 1,
        pixels: values.iter().map(|&v| [v, v, v, 1.0]).collect(),
    }
}

/// A `size`² grey image with a bright disc of radius `size / 3` in the middle, offset by `dx`.
fn disc(size: u32, dx: f32) -> FloatImage {
    let c = size as f32 / 2.0;
    let r = size as f32 / 3.0;
    let pixels = (0..size * size)
        .map(|i| {
            let (x, y) = ((i % size) as f32 + 0.5 - dx, (i / size) as f32 + 0.5);
            let inside = (x - c).powi(2) + (y - c).powi(2) <= r * r;
            // A gentle gradient inside, so the interior is not an edge.
            let v = if inside {
                0.6 + 0.1 * y / size as f32
            } else {
                0.1
            };
            [v, v, v, 1.0]
        })
        .collect();
    FloatImage {
        width: size,
        height: size,
        pixels,
    }
}

fn srgb8(expected: &FloatImage, actual: &FloatImage) -> Comparison {
    compare(expected, actual, Units::SrgbEncoded, &Tolerance::SRGB8).unwrap()
}

fn paint(image: &mut FloatImage, x0: u32, y0: u32, w: u32, h: u32, value: [f32; 4]) {
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            image.pixels[(y * image.width + x) as usize] = value;
        }
    }
}

#[test]
fn statistics_of_a_known_difference() {
    let c = compare(
        &row(&[0.0, 0.5, 1.0, 1.0]),
        &row(&[0.0, 0.5, 0.9, 0.0]),
        Units::Linear,
        &Tolerance::FLOAT,
    )
    .unwrap();
    assert_eq!(c.pixels, 4);
    assert_eq!(c.over_threshold, 2);
    assert_eq!(c.worst, [3, 0]);
    assert!((c.max_abs - 1.0).abs() < 1e-9);
    assert!((c.mean_abs - 1.1 / 4.0).abs() < 1e-6);
    assert!((c.rmse - ((0.01 + 1.0) / 4.0f64).sqrt()).abs() < 1e-6);
    assert_eq!(c.percentiles.max, c.max_abs);
    assert_eq!(c.percentiles.p50, 0.0);
    assert!(!c.passed());
}

#[test]
fn percentiles_are_nearest_rank() {
    let mut values: Vec<f64> = (1..=100).rev().map(f64::from).collect();
    let p = percentiles(&mut values);
    assert_eq!((p.p50, p.p95, p.p99, p.max), (50.0, 95.0, 99.0, 100.0));
    assert_eq!(percentiles(&mut []), Percentiles::default());
}

#[test]
fn equal_images_match_with_zero_figures() {
    let a = disc(64, 0.0);
    let c = srgb8(&a, &a);
    assert!(c.passed(), "{}", c.verdict());
    assert_eq!((c.max_abs, c.over_threshold, c.blob_count), (0.0, 0, 0));
    assert!(c.edge_pixels > 0, "the disc has a silhouette");
    assert_eq!(c.flip, None, "FLIP is computed only when asked for");
    let c = c.with_flip(&a, &a).unwrap();
    assert_eq!(c.flip.unwrap().mean, 0.0);
    assert!(
        c.verdict().starts_with("match: mean |Δ| 0.000e0"),
        "{}",
        c.verdict()
    );
}

#[test]
fn one_step_everywhere_passes_in_either_direction() {
    let a = disc(64, 0.0);
    for pattern in [
        |_: usize| 1.0f32,
        |i: usize| if i.is_multiple_of(2) { 1.0 } else { -1.0 },
    ] {
        let mut b = a.clone();
        for (i, p) in b.pixels.iter_mut().enumerate() {
            for c in &mut p[..3] {
                *c += pattern(i) * STEP;
            }
        }
        let c = srgb8(&a, &b);
        assert!(c.passed(), "{}", c.verdict());
    }
}

#[test]
fn a_nine_pixel_blob_or_a_twelve_pixel_line_fails_where_eight_pixels_pass() {
    let a = disc(128, 0.0);
    let green = [0.0, 1.0, 0.0, 1.0];
    for (w, h, fails) in [
        (3, 3, true),
        (12, 1, true),
        (1, 12, true),
        (4, 2, false),
        (8, 1, false),
    ] {
        let mut b = a.clone();
        // Inside the disc, away from its silhouette.
        paint(&mut b, 60, 60, w, h, green);
        let c = srgb8(&a, &b);
        assert_eq!(!c.passed(), fails, "{w}x{h}: {}", c.verdict());
        assert_eq!(c.largest_blob.unwrap().pixels, (w * h) as usize);
        if fails {
            assert!(c.failures[0].starts_with("a blob of"), "{:?}", c.failures);
            assert_eq!(c.failing_blobs[0].x0, 60);
        }
    }
}

#[test]
fn a_blob_on_an_edge_with_a_value_from_nowhere_near_is_a_defect() {
    let a = disc(128, 0.0);
    let mut b = a.clone();
    // Straddling the disc's left silhouette (x ≈ 21): white is on neither side.
    paint(&mut b, 19, 60, 4, 3, [1.0, 1.0, 1.0, 1.0]);
    let c = srgb8(&a, &b);
    assert!(!c.passed(), "{}", c.verdict());
    assert_eq!(c.off_edge_over, 12);
}

#[test]
fn coverage_flips_on_the_silhouette_pass_and_a_one_pixel_shift_does_not() {
    let a = disc(128, 0.0);
    // A sub-pixel move flips the pixels whose centres the silhouette crosses.
    let c = srgb8(&a, &disc(128, 0.1));
    assert!(c.edge_over > 0 && c.off_edge_over == 0, "{}", c.verdict());
    assert!(c.passed(), "{}", c.verdict());
    let c = srgb8(&a, &disc(128, 1.0));
    assert!(!c.passed(), "{}", c.verdict());
    assert!(c.edge_fraction() > 0.1, "{}", c.verdict());
    assert!(c.failures[0].contains("edge pixels"), "{:?}", c.failures);
}

#[test]
fn a_two_step_shift_of_a_region_drifts_and_one_step_does_not() {
    let a = disc(64, 0.0);
    for (steps, fails) in [(2.0, true), (1.0, false)] {
        let mut b = a.clone();
        for y in 24..40 {
            for x in 24..40 {
                b.pixels[y * 64 + x][0] += steps * STEP;
            }
        }
        let c = srgb8(&a, &b);
        assert_eq!(!c.passed(), fails, "{steps} steps: {}", c.verdict());
        let drift = c.drift.unwrap();
        assert_eq!(drift.channel, "R");
        assert!(
            (drift.value - f64::from(steps * STEP)).abs() < 1e-6,
            "{drift:?}"
        );
    }
}

#[test]
fn nan_and_infinity_never_match_not_even_themselves() {
    let mut a = disc(32, 0.0);
    a.pixels[5] = [f32::NAN, 0.0, 0.0, 1.0];
    a.pixels[6] = [f32::INFINITY, 0.0, 0.0, 1.0];
    let c = compare(&a, &a, Units::Linear, &Tolerance::FLOAT).unwrap();
    assert!(!c.passed());
    assert_eq!(
        c.non_finite,
        NonFinite {
            expected: 2,
            actual: 2
        }
    );
    assert_eq!(c.pixels, 32 * 32 - 2);
    assert_eq!(c.max_abs, 0.0, "the finite pixels are equal");
    assert!(c.failures[0].contains("NaN"), "{:?}", c.failures);
}

#[test]
fn different_alpha_coverage_is_a_mismatch() {
    let a = disc(64, 0.0);
    let mut b = a.clone();
    for p in &mut b.pixels[..64 * 16] {
        p[3] = 0.0;
    }
    let c = srgb8(&a, &b);
    assert!(!c.passed(), "{}", c.verdict());
}

#[test]
fn sizes_must_agree() {
    let e = compare(
        &row(&[0.0]),
        &row(&[0.0, 0.0]),
        Units::Linear,
        &Tolerance::FLOAT,
    );
    assert_eq!(e.unwrap_err(), SizeMismatch(1, 1, 2, 1));
}

#[test]
fn the_exact_tolerance_allows_no_pixel_over_even_on_an_edge() {
    let a = disc(64, 0.0);
    let c = compare(
        &a,
        &disc(64, 0.1),
        Units::Linear,
        &Tolerance::exact(1e-3, 1e-4),
    )
    .unwrap();
    assert!(!c.passed(), "{}", c.verdict());
    let c = compare(&a, &a, Units::Linear, &Tolerance::exact(1e-3, 1e-4)).unwrap();
    assert!(c.passed());
}

#[test]
fn optional_limits_ssim_and_flip() {
    let a = disc(64, 0.0);
    let mut b = a.clone();
    paint(&mut b, 30, 30, 2, 2, [0.0, 0.0, 0.0, 1.0]);
    assert!(srgb8(&a, &b).passed(), "four pixels pass by default");
    let strict = Tolerance {
        min_ssim: Some(0.99999),
        ..Tolerance::SRGB8
    };
    let c = compare(&a, &b, Units::SrgbEncoded, &strict).unwrap();
    assert!(
        !c.passed() && c.failures[0].starts_with("SSIM"),
        "{:?}",
        c.failures
    );
    let flip = Tolerance {
        max_flip_mean: Some(0.0),
        ..Tolerance::SRGB8
    };
    let c = compare(&a, &b, Units::SrgbEncoded, &flip).unwrap();
    assert!(
        !c.passed() && c.failures[0].starts_with("FLIP mean"),
        "{:?}",
        c.failures
    );
    let c = compare(&a, &b, Units::Linear, &flip).unwrap();
    assert!(c.failures[0].contains("8-bit"), "{:?}", c.failures);
    // Four pixels of 4096 leave the 95th percentile at 0; a step everywhere does not.
    let p95 = Tolerance {
        max_flip_p95: Some(0.0),
        ..Tolerance::SRGB8
    };
    assert!(compare(&a, &b, Units::SrgbEncoded, &p95).unwrap().passed());
    let mut stepped = a.clone();
    stepped.pixels.iter_mut().for_each(|p| p[1] += STEP);
    let c = compare(&a, &stepped, Units::SrgbEncoded, &p95).unwrap();
    assert!(
        !c.passed() && c.failures[0].starts_with("FLIP p95"),
        "{:?}",
        c.failures
    );
}

#[test]
fn limits_that_are_not_numbers_in_range_are_named() {
    assert_eq!(Tolerance::SRGB8.invalid(), None);
    assert_eq!(Tolerance::exact(1e-3, 1e-4).invalid(), None);
    let bad = Tolerance {
        min_ssim: Some(f64::NAN),
        ..Tolerance::SRGB8
    };
    assert_eq!(bad.invalid().map(|(name, _)| name), Some("min_ssim"));
    let bad = Tolerance {
        min_ssim: Some(2.0),
        ..Tolerance::SRGB8
    };
    assert_eq!(bad.invalid(), Some(("min_ssim", 2.0)));
    let bad = Tolerance {
        threshold: f64::INFINITY,
        ..Tolerance::SRGB8
    };
    assert_eq!(bad.invalid().map(|(name, _)| name), Some("threshold"));
}

#[test]
fn the_triptych_shows_both_images_and_frames_the_failing_blob() {
    let a = disc(64, 0.0);
    let mut b = a.clone();
    paint(&mut b, 30, 30, 4, 4, [0.0, 1.0, 0.0, 1.0]);
    b.pixels[0] = [f32::NAN, 0.0, 0.0, 1.0];
    let c = srgb8(&a, &b);
    let t = triptych(&a, &b, &c, 0.1).unwrap();
    assert_eq!((t.width, t.height), (3 * 64 + 4, 64));
    let d = difference_panel_x(64);
    assert_eq!(t.at(d + 10, 10), [0, 0, 0, 255], "equal is black");
    assert_eq!(t.at(d, 0), NON_FINITE_COLOUR);
    assert_eq!(t.at(29, 29), BLOB_COLOUR, "framed in the expected panel");
    assert_eq!(t.at(d + 34, 34), BLOB_COLOUR, "and in the difference panel");
    let inside = t.at(d + 31, 31);
    assert!(
        inside[0] > 200 && inside[1] > 200,
        "a full-scale difference is pale: {inside:?}"
    );
    assert_eq!(
        t.at(64 + 2 + 31, 31),
        [0, 255, 0, 255],
        "the actual panel shows the paint"
    );
}

/// A deterministic 8-bit test picture: a disc on a ramp with noise of a few steps, and
/// `defects` bright squares.
fn picture(size: u32, seed: u32, defects: u32) -> Srgb8Image {
    let mut state = seed.wrapping_mul(2_654_435_761) | 1;
    let mut noise = move || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        state
    };
    let c = size as f32 / 2.0;
    let mut pixels: Vec<[u8; 4]> = (0..size * size)
        .map(|i| {
            let (x, y) = ((i % size) as f32, (i / size) as f32);
            let inside = (x - c).powi(2) + (y - c).powi(2) <= (size as f32 / 3.0).powi(2);
            let base = if inside {
                150.0 + 40.0 * y / size as f32
            } else {
                30.0 + x / 8.0
            };
            let n = (noise() % 5) as f32 - 2.0;
            let v = (base + n).clamp(0.0, 255.0) as u8;
            [
                v,
                v.saturating_add((noise() % 3) as u8),
                v / 2,
                255 - (noise() % 2) as u8,
            ]
        })
        .collect();
    for d in 0..defects {
        let (x0, y0) = (5 + 13 * d % (size - 8), 7 + 29 * d % (size - 8));
        for y in y0..y0 + 3 {
            for x in x0..x0 + 3 {
                pixels[(y * size + x) as usize][0] = 250;
            }
        }
    }
    Srgb8Image {
        width: size,
        height: size,
        pixels,
    }
}

#[test]
fn an_8_bit_image_gives_the_figures_of_its_float_copy_at_every_threshold() {
    // Thresholds at whole steps (where the f32 readings decide), between them, and extreme.
    let thresholds = [
        0.0,
        1.0 / 255.0,
        2.0 / 255.0,
        2.5 / 255.0,
        3.0 / 255.0,
        0.5,
        1.0,
    ];
    for (seed, defects) in [(1, 0), (2, 3), (3, 12)] {
        let expected = picture(70, seed, 0);
        let actual = picture(70, seed + 10, defects);
        for threshold in thresholds {
            let tolerance = Tolerance {
                threshold,
                min_ssim: Some(0.5),
                ..Tolerance::SRGB8
            };
            let eight = compare(&expected, &actual, Units::SrgbEncoded, &tolerance).unwrap();
            let float = compare(
                &expected.to_unit_float(),
                &actual.to_unit_float(),
                Units::SrgbEncoded,
                &tolerance,
            )
            .unwrap();
            assert_eq!(eight, float, "seed {seed}, threshold {threshold}");
        }
    }
}

#[test]
fn the_image_crate_s_buffers_compare_as_vkshade_s_images() {
    let expected = picture(40, 5, 0);
    let actual = picture(40, 6, 2);
    let buffer =
        |i: &Srgb8Image| image::RgbaImage::from_raw(i.width, i.height, i.pixels.concat()).unwrap();
    let ours = compare(&expected, &actual, Units::SrgbEncoded, &Tolerance::SRGB8).unwrap();
    let theirs = compare(
        &buffer(&expected),
        &buffer(&actual),
        Units::SrgbEncoded,
        &Tolerance::SRGB8,
    )
    .unwrap();
    assert_eq!(ours, theirs);
    let float = |i: &Srgb8Image| image::DynamicImage::ImageRgba8(buffer(i)).into_rgba32f();
    let floats = compare(
        &float(&expected),
        &float(&actual),
        Units::SrgbEncoded,
        &Tolerance::SRGB8,
    )
    .unwrap();
    assert_eq!(ours, floats);
}
