//! The structural similarity index of two images' luminances: a perceptual companion figure.

use rayon::prelude::*;

use super::SizeMismatch;
use super::pixels::{Channel, CompareImage, Rows};

/// The Gaussian window's radius (11 × 11 pixels, σ = 1.5).
const RADIUS: usize = 5;
/// Rows of output per band: the bands are computed in parallel, each with its own
/// `RADIUS` rows above and below, so memory follows the width, not the image.
const BAND: usize = 64;

/// The bytes one band works in, for images `width` wide: its blurred rows (5 planes) and the
/// vertical pass's row, in `f64`.
pub(crate) fn band_bytes(width: u32) -> u64 {
    let w = u64::from(width);
    ((BAND + 2 * RADIUS) as u64 * 5 + 5 + 2) * w * 8
}

fn kernel() -> [f64; 2 * RADIUS + 1] {
    let mut k = [0.0; 2 * RADIUS + 1];
    for (i, v) in k.iter_mut().enumerate() {
        let d = i as f64 - RADIUS as f64;
        *v = (-(d * d) / (2.0 * 1.5 * 1.5)).exp();
    }
    let sum: f64 = k.iter().sum();
    k.map(|v| v / sum)
}

/// The Rec. 709 luminance of a pixel.
#[inline(always)]
fn luminance<C: Channel>(p: [C; 4]) -> f64 {
    0.2126 * p[0].value() + 0.7152 * p[1].value() + 0.0722 * p[2].value()
}

/// The five horizontally blurred planes of one row (μa, μb, a², b², ab), edges clamped;
/// `scratch` holds the two luminance rows, padded.
fn blur_row<C: Channel>(
    a: &[[C; 4]],
    b: &[[C; 4]],
    kernel: &[f64; 2 * RADIUS + 1],
    scratch: &mut [Vec<f64>; 2],
    out: &mut [f64],
) {
    let w = a.len();
    let [la, lb] = scratch;
    for (values, image) in [(&mut *la, a), (&mut *lb, b)] {
        values.clear();
        values.extend(
            (0..w + 2 * RADIUS).map(|j| luminance(image[j.saturating_sub(RADIUS).min(w - 1)])),
        );
    }
    let (la, lb) = (&la[..], &lb[..]);
    let (mu_a, rest) = out.split_at_mut(w);
    let (mu_b, rest) = rest.split_at_mut(w);
    let (aa, rest) = rest.split_at_mut(w);
    let (bb, ab) = rest.split_at_mut(w);
    for row in [&mut *mu_a, &mut *mu_b, &mut *aa, &mut *bb, &mut *ab] {
        row.fill(0.0);
    }
    for (i, &k) in kernel.iter().enumerate() {
        let (pa, pb) = (&la[i..i + w], &lb[i..i + w]);
        for x in 0..w {
            let (va, vb) = (pa[x], pb[x]);
            mu_a[x] += k * va;
            mu_b[x] += k * vb;
            aa[x] += k * (va * va);
            bb[x] += k * (vb * vb);
            ab[x] += k * (va * vb);
        }
    }
}

/// The structural similarity index (SSIM, Wang et al. 2004) of the Rec. 709 luminance of `a` and
/// `b`: the mean over every pixel of the local SSIM in an 11 × 11 Gaussian window (σ = 1.5,
/// edges clamped), with the usual constants C1 = (0.01 L)², C2 = (0.03 L)² for a range L = 1.
/// 1 means identical structure; it is a perceptual companion to the per-channel figures above,
/// meant for images in [0, 1] (8-bit PNGs, or tone-mapped floats). NaN when either image has a
/// NaN or infinite RGB value: no structure is "similar" to a broken pixel.
///
/// Computed in bands of rows in parallel (a separable blur: along x, then along y), so its memory
/// grows with the width only.
pub fn ssim<I: CompareImage>(a: &I, b: &I) -> Result<f64, SizeMismatch> {
    SizeMismatch::check(a, b)?;
    let (ra, rb) = (Rows::of(a), Rows::of(b));
    let (w, h) = (ra.width, ra.height);
    if w == 0 || h == 0 {
        return Ok(1.0);
    }
    let broken = |rows: Rows<I::Channel>| {
        rows.pixels
            .par_iter()
            .any(|p| p[..3].iter().any(|c| !c.is_finite()))
    };
    if !<I::Channel as Channel>::EIGHT_BIT && (broken(ra) || broken(rb)) {
        return Ok(f64::NAN);
    }
    let kernel = kernel();
    let (c1, c2) = (0.01f64.powi(2), 0.03f64.powi(2));
    let bands = h.div_ceil(BAND);
    let total: f64 = (0..bands)
        .into_par_iter()
        .map(|band| {
            let (y0, y1) = (band * BAND, ((band + 1) * BAND).min(h));
            // The blurred rows y0 - RADIUS ..= y1 - 1 + RADIUS (clamped), 5 planes each.
            let first = y0 as isize - RADIUS as isize;
            let count = y1 - y0 + 2 * RADIUS;
            let mut rows = vec![0.0; count * 5 * w];
            let mut scratch: [Vec<f64>; 2] = Default::default();
            for (r, out) in rows.chunks_mut(5 * w).enumerate() {
                let y = (first + r as isize).clamp(0, h as isize - 1) as usize;
                blur_row(ra.row(y), rb.row(y), &kernel, &mut scratch, out);
            }
            let mut column = vec![0.0; 5 * w];
            let mut sum = 0.0;
            for y in y0..y1 {
                column.fill(0.0);
                for (i, k) in kernel.iter().enumerate() {
                    let r = y - y0 + i;
                    let source = &rows[r * 5 * w..(r + 1) * 5 * w];
                    for (o, v) in column.iter_mut().zip(source) {
                        *o += k * v;
                    }
                }
                let (mu_a, rest) = column.split_at(w);
                let (mu_b, rest) = rest.split_at(w);
                let (aa, rest) = rest.split_at(w);
                let (bb, ab) = rest.split_at(w);
                for x in 0..w {
                    let (ma, mb) = (mu_a[x], mu_b[x]);
                    let va = aa[x] - ma * ma;
                    let vb = bb[x] - mb * mb;
                    let cov = ab[x] - ma * mb;
                    sum += ((2.0 * ma * mb + c1) * (2.0 * cov + c2))
                        / ((ma * ma + mb * mb + c1) * (va + vb + c2));
                }
            }
            sum
        })
        .collect::<Vec<f64>>()
        .into_iter()
        .sum();
    Ok(total / (w * h) as f64)
}
