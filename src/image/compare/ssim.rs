//! The structural similarity index of two images' luminances: a perceptual companion figure.

use super::SizeMismatch;
use crate::image::FloatImage;

/// The structural similarity index (SSIM, Wang et al. 2004) of the Rec. 709 luminance of `a` and
/// `b`: the mean over every pixel of the local SSIM in an 11 × 11 Gaussian window (σ = 1.5,
/// edges clamped), with the usual constants C1 = (0.01 L)², C2 = (0.03 L)² for a range L = 1.
/// 1 means identical structure; it is a perceptual companion to the per-channel figures above,
/// meant for images in [0, 1] (8-bit PNGs, or tone-mapped floats). NaN when either image has a
/// NaN or infinite RGB value: no structure is "similar" to a broken pixel.
pub fn ssim(a: &FloatImage, b: &FloatImage) -> Result<f64, SizeMismatch> {
    SizeMismatch::check(a, b)?;
    if [a, b].iter().any(|image| {
        image
            .pixels
            .iter()
            .any(|p| p[..3].iter().any(|c| !c.is_finite()))
    }) {
        return Ok(f64::NAN);
    }
    let (w, h) = (a.width as usize, a.height as usize);
    if w == 0 || h == 0 {
        return Ok(1.0);
    }
    let luminance = |image: &FloatImage| -> Vec<f64> {
        image
            .pixels
            .iter()
            .map(|p| 0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2]))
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
