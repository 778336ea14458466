//! Comparing two images: error statistics over the RGB channels, a pass/fail tolerance, and a
//! heatmap of where they differ. Used by the golden-image tests (and later `vkshade diff`).

use super::{FloatImage, Srgb8Image, srgb_encode};

/// How two images differ, over the pixels that were compared.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stats {
    /// Pixels compared.
    pub pixels: usize,
    /// Mean of |a − b| over every RGB channel of every compared pixel.
    pub mean_abs: f64,
    /// Root mean square of a − b over every RGB channel.
    pub rmse: f64,
    /// The largest |a − b| of any channel.
    pub max_abs: f64,
    /// Where `max_abs` is (x, y).
    pub worst: (u32, u32),
    /// Pixels whose largest channel difference exceeds the threshold given to [`compare`].
    pub over_threshold: usize,
}

impl Stats {
    pub fn over_fraction(&self) -> f64 {
        if self.pixels == 0 {
            0.0
        } else {
            self.over_threshold as f64 / self.pixels as f64
        }
    }
}

impl std::fmt::Display for Stats {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "mean |Δ| {:.3e}, RMSE {:.3e}, max |Δ| {:.3e} at ({}, {}), {} of {} pixels ({:.3} %) over the threshold",
            self.mean_abs,
            self.rmse,
            self.max_abs,
            self.worst.0,
            self.worst.1,
            self.over_threshold,
            self.pixels,
            100.0 * self.over_fraction()
        )
    }
}

/// The two images do not have the same size.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the images differ in size: {0}x{1} against {2}x{3}")]
pub struct SizeMismatch(pub u32, pub u32, pub u32, pub u32);

/// Compares the RGB channels of every pixel for which `include(x, y)` holds. `threshold` is the
/// channel difference above which a pixel counts in [`Stats::over_threshold`].
pub fn compare(
    a: &FloatImage,
    b: &FloatImage,
    threshold: f64,
    include: impl Fn(u32, u32) -> bool,
) -> Result<Stats, SizeMismatch> {
    if (a.width, a.height) != (b.width, b.height) {
        return Err(SizeMismatch(a.width, a.height, b.width, b.height));
    }
    let mut stats = Stats {
        pixels: 0,
        mean_abs: 0.0,
        rmse: 0.0,
        max_abs: 0.0,
        worst: (0, 0),
        over_threshold: 0,
    };
    let (mut sum_abs, mut sum_sq) = (0.0, 0.0);
    for y in 0..a.height {
        for x in 0..a.width {
            if !include(x, y) {
                continue;
            }
            let (pa, pb) = (a.at(x, y), b.at(x, y));
            let mut pixel_max: f64 = 0.0;
            for c in 0..3 {
                let d = (f64::from(pa[c]) - f64::from(pb[c])).abs();
                // A NaN on either side is as different as it gets.
                let d = if d.is_nan() { f64::INFINITY } else { d };
                sum_abs += d;
                sum_sq += d * d;
                pixel_max = pixel_max.max(d);
            }
            if pixel_max > stats.max_abs || stats.pixels == 0 {
                stats.max_abs = pixel_max;
                stats.worst = (x, y);
            }
            if pixel_max > threshold {
                stats.over_threshold += 1;
            }
            stats.pixels += 1;
        }
    }
    if stats.pixels > 0 {
        let n = (3 * stats.pixels) as f64;
        stats.mean_abs = sum_abs / n;
        stats.rmse = (sum_sq / n).sqrt();
    }
    Ok(stats)
}

/// When two images count as the same.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// A pixel whose largest channel difference is above this counts as different.
    pub threshold: f64,
    /// At most this fraction of the pixels may be different.
    pub max_over_fraction: f64,
    /// The mean channel difference may be at most this.
    pub max_mean_abs: f64,
}

impl Tolerance {
    /// Float renders, in linear units: drift between lavapipe versions stays far below 1e-3 on
    /// average, while silhouette pixels may flip coverage (a handful per image).
    pub const FLOAT: Tolerance = Tolerance {
        threshold: 0.01,
        max_over_fraction: 0.005,
        max_mean_abs: 1e-3,
    };
    /// 8-bit sRGB images, in units of the encoded value (1/255 per step): rounding may move any
    /// pixel by a step, and silhouettes may flip.
    pub const SRGB8: Tolerance = Tolerance {
        threshold: 2.5 / 255.0,
        max_over_fraction: 0.005,
        max_mean_abs: 0.5 / 255.0,
    };

    pub fn accepts(&self, stats: &Stats) -> bool {
        stats.over_fraction() <= self.max_over_fraction && stats.mean_abs <= self.max_mean_abs
    }
}

/// A heatmap of the largest channel difference per pixel: black (equal) through red and yellow to
/// white (a difference of `full_scale` or more).
pub fn heatmap(
    a: &FloatImage,
    b: &FloatImage,
    full_scale: f64,
) -> Result<Srgb8Image, SizeMismatch> {
    if (a.width, a.height) != (b.width, b.height) {
        return Err(SizeMismatch(a.width, a.height, b.width, b.height));
    }
    let pixels = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .map(|(pa, pb)| {
            let d = (0..3)
                .map(|c| (f64::from(pa[c]) - f64::from(pb[c])).abs())
                .fold(0.0, f64::max);
            let t = if d.is_nan() {
                1.0
            } else {
                (d / full_scale).clamp(0.0, 1.0)
            };
            // Three ramps: red rises, then green, then blue.
            let channel = |start: f64| {
                (255.0 * srgb_encode(((t - start) * 3.0).clamp(0.0, 1.0))).round() as u8
            };
            [channel(0.0), channel(1.0 / 3.0), channel(2.0 / 3.0), 255]
        })
        .collect();
    Ok(Srgb8Image {
        width: a.width,
        height: a.height,
        pixels,
    })
}

/// The structural similarity index (SSIM, Wang et al. 2004) of the Rec. 709 luminance of `a` and
/// `b`: the mean over every pixel of the local SSIM in an 11 × 11 Gaussian window (σ = 1.5,
/// edges clamped), with the usual constants C1 = (0.01 L)², C2 = (0.03 L)² for a range L = 1.
/// 1 means identical structure; it is a perceptual companion to the per-channel figures above,
/// meant for images in [0, 1] (8-bit PNGs, or tone-mapped floats). NaN counts as 0.
pub fn ssim(a: &FloatImage, b: &FloatImage) -> Result<f64, SizeMismatch> {
    if (a.width, a.height) != (b.width, b.height) {
        return Err(SizeMismatch(a.width, a.height, b.width, b.height));
    }
    let (w, h) = (a.width as usize, a.height as usize);
    if w == 0 || h == 0 {
        return Ok(1.0);
    }
    let luminance = |image: &FloatImage| -> Vec<f64> {
        image
            .pixels
            .iter()
            .map(|p| {
                let y =
                    0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2]);
                if y.is_finite() { y } else { 0.0 }
            })
            .collect()
    };
    let (la, lb) = (luminance(a), luminance(b));
    let kernel: Vec<f64> = {
        let k: Vec<f64> = (-5i32..=5)
            .map(|i| (-f64::from(i * i) / (2.0 * 1.5 * 1.5)).exp())
            .collect();
        let sum: f64 = k.iter().sum();
        k.iter().map(|v| v / sum).collect()
    };
    // Separable Gaussian blur with clamped edges: a pass along x, then one along y.
    let pass = |values: &[f64], along_x: bool| -> Vec<f64> {
        let mut out = vec![0.0; w * h];
        for y in 0..h {
            for x in 0..w {
                let (at, len) = if along_x { (x, w) } else { (y, h) };
                out[y * w + x] = kernel
                    .iter()
                    .enumerate()
                    .map(|(i, k)| {
                        let j = (at as i64 + i as i64 - 5).clamp(0, len as i64 - 1) as usize;
                        k * values[if along_x { y * w + j } else { j * w + x }]
                    })
                    .sum();
            }
        }
        out
    };
    let blur = |values: &[f64]| pass(&pass(values, true), false);
    let product =
        |p: &[f64], q: &[f64]| -> Vec<f64> { p.iter().zip(q).map(|(x, y)| x * y).collect() };
    let (mu_a, mu_b) = (blur(&la), blur(&lb));
    let (aa, bb, ab) = (
        blur(&product(&la, &la)),
        blur(&product(&lb, &lb)),
        blur(&product(&la, &lb)),
    );
    let (c1, c2) = (0.01f64.powi(2), 0.03f64.powi(2));
    let total: f64 = (0..w * h)
        .map(|i| {
            let (ma, mb) = (mu_a[i], mu_b[i]);
            let va = aa[i] - ma * ma;
            let vb = bb[i] - mb * mb;
            let cov = ab[i] - ma * mb;
            ((2.0 * ma * mb + c1) * (2.0 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2))
        })
        .sum();
    Ok(total / (w * h) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(values: &[f32]) -> FloatImage {
        FloatImage {
            width: values.len() as u32,
            height: 1,
            pixels: values.iter().map(|&v| [v, v, v, 1.0]).collect(),
        }
    }

    #[test]
    fn statistics_of_a_known_difference() {
        let s = compare(
            &image(&[0.0, 0.5, 1.0, 1.0]),
            &image(&[0.0, 0.5, 0.9, 0.0]),
            0.05,
            |_, _| true,
        )
        .unwrap();
        assert_eq!(s.pixels, 4);
        assert_eq!(s.over_threshold, 2);
        assert_eq!(s.worst, (3, 0));
        assert!((s.max_abs - 1.0).abs() < 1e-9);
        assert!((s.mean_abs - 1.1 / 4.0).abs() < 1e-6);
        assert!((s.rmse - ((0.01 + 1.0) / 4.0f64).sqrt()).abs() < 1e-6);
    }

    #[test]
    fn nan_counts_as_a_full_difference_and_masks_skip_pixels() {
        let s = compare(
            &image(&[f32::NAN, 0.0]),
            &image(&[0.0, 0.0]),
            0.1,
            |_, _| true,
        )
        .unwrap();
        assert!(s.max_abs.is_infinite() && s.over_threshold == 1);
        let s = compare(
            &image(&[f32::NAN, 0.0]),
            &image(&[0.0, 0.0]),
            0.1,
            |x, _| x == 1,
        )
        .unwrap();
        assert_eq!((s.pixels, s.over_threshold), (1, 0));
    }

    #[test]
    fn tolerance_and_size_mismatch() {
        let same = compare(&image(&[0.2; 100]), &image(&[0.2; 100]), 0.01, |_, _| true).unwrap();
        assert!(Tolerance::FLOAT.accepts(&same));
        let mut b = vec![0.2; 100];
        b[0] = 1.0;
        let one_off = compare(&image(&[0.2; 100]), &image(&b), 0.01, |_, _| true).unwrap();
        assert!(!Tolerance::FLOAT.accepts(&one_off), "{one_off}");
        assert!(compare(&image(&[0.0]), &image(&[0.0, 0.0]), 0.1, |_, _| true).is_err());
    }

    #[test]
    fn heatmap_is_black_where_equal_and_white_at_full_scale() {
        let h = heatmap(&image(&[0.0, 0.0]), &image(&[0.0, 2.0]), 1.0).unwrap();
        assert_eq!(h.pixels[0], [0, 0, 0, 255]);
        assert_eq!(h.pixels[1], [255, 255, 255, 255]);
    }
    #[test]
    fn ssim_is_one_for_equal_images_and_drops_with_noise() {
        let a = FloatImage {
            width: 16,
            height: 16,
            pixels: (0..256)
                .map(|i| {
                    let v = (i % 16) as f32 / 16.0;
                    [v, v, v, 1.0]
                })
                .collect(),
        };
        assert!((ssim(&a, &a).unwrap() - 1.0).abs() < 1e-12);
        let mut b = a.clone();
        for (i, p) in b.pixels.iter_mut().enumerate() {
            if i % 3 == 0 {
                *p = [1.0 - p[0], 1.0 - p[1], 1.0 - p[2], 1.0];
            }
        }
        let s = ssim(&a, &b).unwrap();
        assert!(s < 0.9, "{s}");
        assert!(ssim(&a, &image(&[0.0])).is_err());
    }
}
