//! Comparing two images the way a person looking at them would, and tolerating only what
//! drivers really vary. The one comparison of vkshade: its golden tests, `vkshade diff`, the
//! gallery check and `vkshade grade` all judge through [`compare`] and a [`Tolerance`].
//!
//! # The rules
//! Each pixel's difference is the largest |expected − actual| of its four channels (RGBA). A
//! pixel is *over* when that exceeds the tolerance's threshold T. The expected image's **edge
//! mask** holds the pixels within two pixels of a jump of more than T between neighbours: a kink
//! filter (how far a pixel departs from the line through its two neighbours, in four directions)
//! with threshold T / 2, dilated by one pixel. See `edges.rs` for why: a coverage flip can move a
//! pixel by more than T only next to such a jump, and smooth shading of any slope is no edge.
//! Then:
//! - an over pixel on an edge whose value the expected image holds within a pixel of it (each
//!   channel within the 3 × 3 neighbourhood's range ± T: a coverage flip, or a multisampled
//!   blend) is an **edge difference**; at most [`Tolerance::max_edge_fraction`] of the edge
//!   pixels may be one (a silhouette shifted by a pixel along its length makes 14–44 % of them
//!   differ, real flips a few in a hundred);
//! - every other over pixel is a **defect**: at most [`Tolerance::max_over_fraction`] of the
//!   pixels, and no 8-connected region of defects larger than [`Tolerance::max_blob`] pixels (a
//!   9-pixel blob or a 12-pixel line fails, wherever it is);
//! - below the threshold, the **drift** (the mean signed difference of one channel over the
//!   non-edge pixels of any 8 × 8 window, over pixels excepted) must stay within
//!   [`Tolerance::max_drift`]: rounding moves a pixel by one step, a wrong colour moves a whole
//!   region by two;
//! - the mean |Δ| off the edges at most [`Tolerance::max_mean_abs`], and optionally an RMSE, an
//!   SSIM and FLIP's mean and 95th percentile bound;
//! - a NaN or infinite value in either image, or images of different sizes, never match.

mod blobs;
mod drift;
mod edges;
mod flip;
mod pixels;
mod ssim;
mod triptych;

pub use blobs::Blob;
pub use drift::{DRIFT_WINDOW, Drift};
pub use flip::{FLIP_BYTES_PER_PIXEL, FlipStats, flip};
pub use pixels::{Channel, CompareImage};
pub use ssim::ssim;
pub use triptych::{
    BLOB_COLOUR, DRIFT_COLOUR, NON_FINITE_COLOUR, difference_map, difference_panel_x, triptych,
};

use std::sync::atomic::{AtomicU32, Ordering};

use drift::drift;
use pixels::Rows;
use rayon::prelude::*;

/// The two images do not have the same size.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the images differ in size: {0}x{1} against {2}x{3}")]
pub struct SizeMismatch(pub u32, pub u32, pub u32, pub u32);

impl SizeMismatch {
    /// An error unless `a` and `b` have the same size.
    pub fn check<A: CompareImage, B: CompareImage>(a: &A, b: &B) -> Result<(), SizeMismatch> {
        let (sa, sb) = ((a.width(), a.height()), (b.width(), b.height()));
        if sa == sb {
            Ok(())
        } else {
            Err(SizeMismatch(sa.0, sa.1, sb.0, sb.1))
        }
    }
}

/// How the channel values of both images are to be read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Units {
    /// Encoded values (8-bit sRGB files, or 16-bit ones) scaled to [0, 1]: an 8-bit step is 1/255.
    SrgbEncoded,
    /// Linear light, as float renders (EXR) hold it.
    Linear,
}

/// When two images count as the same. The limits are documented on the constants and in the
/// README ("Comparing images").
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Tolerance {
    /// A pixel is over when its largest channel difference exceeds this (and the expected
    /// image's edges are its jumps of more than this).
    pub threshold: f64,
    /// At most this share of all pixels may be defects (over, and not an edge difference).
    pub max_over_fraction: f64,
    /// No 8-connected region of defects may have more pixels than this.
    pub max_blob: usize,
    /// At most this share of the edge pixels may be over.
    pub max_edge_fraction: f64,
    /// The mean signed difference of a channel over any 8 × 8 window's non-edge pixels (those
    /// not over) may be at most this.
    pub max_drift: f64,
    /// The mean |Δ| of the RGB channels over the non-edge pixels may be at most this.
    pub max_mean_abs: f64,
    /// If set, the RMSE of the RGB channels over all pixels may be at most this.
    pub max_rmse: Option<f64>,
    /// If set, the SSIM of the luminances must be at least this.
    pub min_ssim: Option<f64>,
    /// If set, FLIP's mean may be at most this (8-bit images only).
    pub max_flip_mean: Option<f64>,
    /// If set, FLIP's 95th percentile may be at most this (8-bit images only).
    pub max_flip_p95: Option<f64>,
}

impl Tolerance {
    /// 8-bit sRGB images, in units of the encoded value (1/255 a step). The threshold is 2.5
    /// steps (rounding moves a pixel by one); 0.1 % of the pixels may be scattered defects (no
    /// blob over 8 pixels: 9 is the smallest a person picks out); 5 % of the edge pixels may flip
    /// (measured: sub-pixel moves of the geometry flip 0.8–4.9 %, a one-pixel shift of the
    /// silhouette 14–44 %); drift and mean off the edges 1.5 steps (one step everywhere
    /// passes, the two-step shift of a wrong colour fails).
    pub const SRGB8: Tolerance = Tolerance {
        threshold: 2.5 / 255.0,
        max_over_fraction: 0.001,
        max_blob: 8,
        max_edge_fraction: 0.05,
        max_drift: 1.5 / 255.0,
        max_mean_abs: 1.5 / 255.0,
        max_rmse: None,
        min_ssim: None,
        max_flip_mean: None,
        max_flip_p95: None,
    };
    /// Float renders, in linear units: the threshold 0.01 (about 2.5 steps of an 8-bit file at
    /// mid grey), drift and mean off the edges 1e-3 (rounding between drivers is 1e-4 to 1e-6);
    /// the same counts and shares as [`Tolerance::SRGB8`].
    pub const FLOAT: Tolerance = Tolerance {
        threshold: 0.01,
        max_drift: 1e-3,
        max_mean_abs: 1e-3,
        ..Tolerance::SRGB8
    };

    /// The tolerance for images in `units`.
    pub fn for_units(units: Units) -> Tolerance {
        match units {
            Units::SrgbEncoded => Tolerance::SRGB8,
            Units::Linear => Tolerance::FLOAT,
        }
    }

    /// No pixel over `max_abs` anywhere, edges included, and an RMSE of at most `max_rmse`:
    /// `vkshade grade`'s bar, where both images come from the same driver and geometry.
    pub fn exact(max_abs: f64, max_rmse: f64) -> Tolerance {
        Tolerance {
            threshold: max_abs,
            max_over_fraction: 0.0,
            max_blob: 0,
            max_edge_fraction: 0.0,
            max_drift: f64::INFINITY,
            max_mean_abs: f64::INFINITY,
            max_rmse: Some(max_rmse),
            ..Tolerance::SRGB8
        }
    }

    /// The first limit that is not a number ≥ 0 (or, for SSIM, in [0, 1]), as (name, value).
    pub fn invalid(&self) -> Option<(&'static str, f64)> {
        let ratio = |v: f64| (0.0..=1.0).contains(&v);
        let amount = |v: f64| v.is_finite() && v >= 0.0;
        [
            ("threshold", self.threshold, amount(self.threshold)),
            (
                "max_over_fraction",
                self.max_over_fraction,
                ratio(self.max_over_fraction),
            ),
            (
                "max_edge_fraction",
                self.max_edge_fraction,
                ratio(self.max_edge_fraction),
            ),
            (
                "max_drift",
                self.max_drift,
                self.max_drift >= 0.0 && !self.max_drift.is_nan(),
            ),
            (
                "max_mean_abs",
                self.max_mean_abs,
                self.max_mean_abs >= 0.0 && !self.max_mean_abs.is_nan(),
            ),
            (
                "max_rmse",
                self.max_rmse.unwrap_or(0.0),
                self.max_rmse.is_none_or(amount),
            ),
            (
                "min_ssim",
                self.min_ssim.unwrap_or(0.0),
                self.min_ssim.is_none_or(ratio),
            ),
            (
                "max_flip_mean",
                self.max_flip_mean.unwrap_or(0.0),
                self.max_flip_mean.is_none_or(ratio),
            ),
            (
                "max_flip_p95",
                self.max_flip_p95.unwrap_or(0.0),
                self.max_flip_p95.is_none_or(ratio),
            ),
        ]
        .into_iter()
        .find(|(_, _, valid)| !valid)
        .map(|(name, value, _)| (name, value))
    }
}

/// The median, 95th and 99th percentiles and the largest of a set of values (nearest rank).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Percentiles {
    pub p50: f64,
    pub p95: f64,
    pub p99: f64,
    pub max: f64,
}

/// The percentiles of `values` (reordered); all zero for none.
pub(crate) fn percentiles(values: &mut [f64]) -> Percentiles {
    if values.is_empty() {
        return Percentiles::default();
    }
    let n = values.len();
    let mut rank = |p: f64| {
        let i = ((p * n as f64).ceil() as usize).clamp(1, n) - 1;
        *values.select_nth_unstable_by(i, f64::total_cmp).1
    };
    Percentiles {
        p50: rank(0.50),
        p95: rank(0.95),
        p99: rank(0.99),
        max: rank(1.0),
    }
}

/// How many pixels of either image hold a NaN or infinite channel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct NonFinite {
    pub expected: usize,
    pub actual: usize,
}

/// About how many bytes a pixel [`compare`] allocates besides the two images, at most (float
/// images: a byte each for the edge mask and the pixels' classes, and each pixel's difference for
/// the percentiles; 8-bit images need only the two bytes), for a caller to check before comparing
/// very large images. SSIM works in bands of rows (its memory grows with the width); FLIP, when
/// asked for, needs [`FLIP_BYTES_PER_PIXEL`] more.
pub const BYTES_PER_PIXEL: u64 = 1 + 1 + 8;

/// [`BYTES_PER_PIXEL`] for images of `C` channels: 2 for 8-bit ones.
pub fn bytes_per_pixel<C: Channel>() -> u64 {
    if C::EIGHT_BIT { 2 } else { BYTES_PER_PIXEL }
}

/// About how many bytes [`compare`] allocates besides the two images for `width` × `height`
/// images of `C` channels (without FLIP): [`bytes_per_pixel`] a pixel, and what each of rayon's
/// threads works in (a band of SSIM's blurred rows, a histogram, a row of column sums).
pub fn bytes_needed<C: Channel>(width: u32, height: u32) -> u64 {
    let (w, h) = (u64::from(width), u64::from(height));
    let per_thread = ssim::band_bytes(width) + (1 << 18) + 4 * 8 * w + w;
    w * h * bytes_per_pixel::<C>() + rayon::current_num_threads() as u64 * per_thread
}
/// At most this many failing blobs are listed (largest first) and framed in the triptych.
const LISTED_BLOBS: usize = 32;

/// Everything a comparison measured, and its verdict against the tolerance it was made with.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct Comparison {
    pub width: u32,
    pub height: u32,
    pub units: Units,
    pub tolerance: Tolerance,
    /// Pixels with finite values in both images (the others are in `non_finite`).
    pub pixels: usize,
    /// Mean of |Δ| over the RGB channels of every compared pixel.
    pub mean_abs: f64,
    /// Root mean square of Δ over the RGB channels.
    pub rmse: f64,
    /// The largest channel difference (RGBA) of any pixel, and where it is.
    pub max_abs: f64,
    pub worst: [u32; 2],
    /// Of the per-pixel largest channel differences.
    pub percentiles: Percentiles,
    /// Pixels over the threshold, edge differences and defects together.
    pub over_threshold: usize,
    /// Pixels on the expected image's edges.
    pub edge_pixels: usize,
    /// Edge differences: over, on an edge, with a value from within a pixel.
    pub edge_over: usize,
    /// Defects: every other over pixel.
    pub off_edge_over: usize,
    /// How many 8-connected regions the defects form, and the largest.
    pub blob_count: usize,
    pub largest_blob: Option<Blob>,
    /// The regions larger than the tolerance allows (at most 32, largest first).
    pub failing_blobs: Vec<Blob>,
    /// The largest local mean signed difference below the threshold off the edges (none when no
    /// window has enough such pixels).
    pub drift: Option<Drift>,
    /// Mean |Δ| of the RGB channels over the non-edge pixels.
    pub off_edge_mean_abs: f64,
    pub non_finite: NonFinite,
    pub ssim: f64,
    /// FLIP, for sRGB-encoded images, when asked for: by a limit of the tolerance, or by
    /// [`Comparison::with_flip`].
    pub flip: Option<FlipStats>,
    /// Why the images do not match; empty when they do.
    pub failures: Vec<String>,
}

/// The largest channel difference (RGBA) of two pixels; `None` when either has a non-finite
/// channel.
pub fn pixel_difference(p: [f32; 4], q: [f32; 4]) -> Option<f64> {
    difference(p, q)
}

/// [`pixel_difference`] for pixels of either kind of channel.
#[inline(always)]
pub(crate) fn difference<C: Channel>(p: [C; 4], q: [C; 4]) -> Option<f64> {
    if !C::EIGHT_BIT && p.iter().chain(&q).any(|c| !c.is_finite()) {
        return None;
    }
    Some(
        (0..4)
            .map(|c| (p[c].value() - q[c].value()).abs())
            .fold(0.0, f64::max),
    )
}

/// A pixel's class, for the blobs and the drift.
const DEFECT: u8 = 1;
const COUNTED: u8 = 2;
const SEEN: u8 = 4;

/// What one band of rows measured.
struct Sums {
    non_finite: NonFinite,
    sum_abs: f64,
    sum_sq: f64,
    pixels: usize,
    off_edge_sum: f64,
    off_edge_pixels: usize,
    /// The largest difference and the first pixel (in scan order) that has it.
    max_abs: f64,
    worst: Option<usize>,
    edge_pixels: usize,
    edge_over: usize,
    off_edge_over: usize,
}

impl Sums {
    fn new() -> Sums {
        Sums {
            non_finite: NonFinite::default(),
            sum_abs: 0.0,
            sum_sq: 0.0,
            pixels: 0,
            off_edge_sum: 0.0,
            off_edge_pixels: 0,
            max_abs: 0.0,
            worst: None,
            edge_pixels: 0,
            edge_over: 0,
            off_edge_over: 0,
        }
    }

    /// Adds `other`, the band after this one.
    fn merge(&mut self, other: Sums) {
        self.non_finite.expected += other.non_finite.expected;
        self.non_finite.actual += other.non_finite.actual;
        self.sum_abs += other.sum_abs;
        self.sum_sq += other.sum_sq;
        self.pixels += other.pixels;
        self.off_edge_sum += other.off_edge_sum;
        self.off_edge_pixels += other.off_edge_pixels;
        if other.worst.is_some() && (self.worst.is_none() || other.max_abs > self.max_abs) {
            (self.max_abs, self.worst) = (other.max_abs, other.worst);
        }
        self.edge_pixels += other.edge_pixels;
        self.edge_over += other.edge_over;
        self.off_edge_over += other.off_edge_over;
    }
}

/// What the percentiles of the pixels' differences are taken from: for 8-bit images, how many
/// pixels have their largest difference between expected value `k >> 8` and actual value
/// `k & 255` (the difference is a function of the pair), filled by the bands in parallel; for
/// float images, every pixel's difference (NaN for the pixels not compared).
enum Differences {
    Histogram(Vec<AtomicU32>),
    Values(Vec<f64>),
}

impl Differences {
    fn new<C: Channel>(pixels: usize) -> Differences {
        if C::EIGHT_BIT {
            Differences::Histogram((0..1 << 16).map(|_| AtomicU32::new(0)).collect())
        } else {
            Differences::Values(vec![f64::NAN; pixels])
        }
    }

    /// The percentiles of the pixels' differences.
    fn percentiles(self) -> Percentiles {
        let histogram = match self {
            Differences::Values(mut values) => {
                values.retain(|v| !v.is_nan());
                return percentiles(&mut values);
            }
            Differences::Histogram(h) => h,
        };
        let mut values: Vec<(f64, u64)> = histogram
            .into_iter()
            .map(AtomicU32::into_inner)
            .enumerate()
            .filter(|(_, n)| *n > 0)
            .map(|(key, n)| {
                let (e, a) = ((key >> 8) as u8, (key & 255) as u8);
                ((e.value() - a.value()).abs(), u64::from(n))
            })
            .collect();
        let total: u64 = values.iter().map(|v| v.1).sum();
        if total == 0 {
            return Percentiles::default();
        }
        values.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        // The value at 0-based rank r of the sorted differences.
        let at = |r: u64| {
            let mut seen = 0;
            for &(v, n) in &values {
                seen += n;
                if r < seen {
                    return v;
                }
            }
            values[values.len() - 1].0
        };
        let rank = |p: f64| at(((p * total as f64).ceil() as u64).clamp(1, total) - 1);
        Percentiles {
            p50: rank(0.50),
            p95: rank(0.95),
            p99: rank(0.99),
            max: values[values.len() - 1].0,
        }
    }
}

/// Rows per band of the sweeps that run in parallel: at most about 64 bands.
fn band_rows(height: usize) -> usize {
    height.div_ceil(64).max(8)
}

/// Measures the rows from `y0` that `flags` (the band's part) holds, classifying each pixel
/// there; each pixel's difference goes into `values` (float images: the band's part) or
/// `histogram` (8-bit images).
#[allow(clippy::too_many_arguments)]
fn measure_band<C: Channel>(
    expected: Rows<C>,
    actual: Rows<C>,
    kinks: &[bool],
    t: f64,
    y0: usize,
    flags: &mut [u8],
    values: &mut [f64],
    histogram: Option<&[AtomicU32]>,
) -> Sums {
    let (w, h) = (expected.width, expected.height);
    let mut sums = Sums::new();
    let mut counts = if C::EIGHT_BIT {
        vec![0u32; 1 << 16]
    } else {
        Vec::new()
    };
    // Whether a kink is in column x of rows y - 1 ..= y + 1.
    let mut column = vec![false; w];
    for (r, row_flags) in flags.chunks_mut(w).enumerate() {
        let y = y0 + r;
        let (k0, k1) = (y.saturating_sub(1), (y + 1).min(h - 1));
        column.copy_from_slice(&kinks[k0 * w..(k0 + 1) * w]);
        for ky in k0 + 1..=k1 {
            for (c, &k) in column.iter_mut().zip(&kinks[ky * w..(ky + 1) * w]) {
                *c |= k;
            }
        }
        let (e_row, a_row) = (expected.row(y), actual.row(y));
        for x in 0..w {
            let (e, a) = (e_row[x], a_row[x]);
            if !C::EIGHT_BIT && e.iter().chain(&a).any(|c| !c.is_finite()) {
                sums.non_finite.expected += usize::from(e.iter().any(|c| !c.is_finite()));
                sums.non_finite.actual += usize::from(a.iter().any(|c| !c.is_finite()));
                continue;
            }
            let mut signed = [0.0; 4];
            for c in 0..4 {
                signed[c] = a[c].value() - e[c].value();
            }
            let (mut d, mut largest) = (signed[0].abs(), 0);
            for (c, s) in signed.iter().enumerate().skip(1) {
                if s.abs() > d {
                    (d, largest) = (s.abs(), c);
                }
            }
            if C::EIGHT_BIT {
                let key = (e[largest].step() as usize) << 8 | a[largest].step() as usize;
                counts[key] += 1;
            } else {
                values[r * w + x] = d;
            }
            sums.pixels += 1;
            let abs = signed[0].abs() + signed[1].abs() + signed[2].abs();
            sums.sum_abs += abs;
            sums.sum_sq += signed[0] * signed[0] + signed[1] * signed[1] + signed[2] * signed[2];
            if sums.worst.is_none() || d > sums.max_abs {
                (sums.max_abs, sums.worst) = (d, Some(y * w + x));
            }
            let edge = column[x.saturating_sub(1)] || column[x] || column[(x + 1).min(w - 1)];
            if edge {
                sums.edge_pixels += 1;
            } else {
                sums.off_edge_sum += abs;
                sums.off_edge_pixels += 1;
            }
            if d > t {
                if edge && edges::explained(expected, actual, x, y, t) {
                    sums.edge_over += 1;
                } else {
                    sums.off_edge_over += 1;
                    row_flags[x] = DEFECT;
                }
            } else if !edge {
                row_flags[x] = COUNTED;
            }
        }
    }
    if let Some(histogram) = histogram {
        for (total, &n) in histogram.iter().zip(&counts) {
            if n > 0 {
                total.fetch_add(n, Ordering::Relaxed);
            }
        }
    }
    sums
}

/// Compares `actual` with `expected` under `tolerance`. The images are vkshade's
/// [`FloatImage`](crate::image::FloatImage)s or [`Srgb8Image`](crate::image::Srgb8Image)s, or
/// the `image` crate's `RgbaImage`s or `Rgba32FImage`s ([`CompareImage`]); `units` says how their
/// values are to be read ([`Units::SrgbEncoded`] for 8-bit files). An 8-bit image gives the same
/// figures as its [`to_unit_float`](crate::image::Srgb8Image::to_unit_float) copy, faster.
///
/// SSIM is always measured; FLIP only when the tolerance sets one of its limits (see
/// [`Comparison::with_flip`] for its figures without a limit). The work runs on rayon's threads,
/// in bands of rows.
///
/// ```
/// use vkshade::image::Srgb8Image;
/// use vkshade::image::compare::{Tolerance, Units, compare};
///
/// let grey = Srgb8Image { width: 4, height: 4, pixels: vec![[128, 128, 128, 255]; 16] };
/// let mut brighter = grey.clone();
/// brighter.pixels.iter_mut().for_each(|p| p[0] += 1); // one step of rounding: a match
/// let comparison = compare(&grey, &brighter, Units::SrgbEncoded, &Tolerance::SRGB8)?;
/// assert!(comparison.passed(), "{}", comparison.verdict());
/// # Ok::<(), vkshade::image::compare::SizeMismatch>(())
/// ```
pub fn compare<I: CompareImage>(
    expected: &I,
    actual: &I,
    units: Units,
    tolerance: &Tolerance,
) -> Result<Comparison, SizeMismatch> {
    SizeMismatch::check(expected, actual)?;
    let (e, a) = (Rows::of(expected), Rows::of(actual));
    let (w, h) = (e.width, e.height);
    let t = tolerance.threshold;
    let kinks = edges::kinks(e, t);
    let mut flags = vec![0u8; w * h];
    let mut differences = Differences::new::<I::Channel>(w * h);
    let mut sums = Sums::new();
    if w > 0 && h > 0 {
        let rows = band_rows(h);
        let bands = h.div_ceil(rows);
        let (values, histogram): (Vec<&mut [f64]>, _) = match &mut differences {
            Differences::Values(v) => (v.chunks_mut(rows * w).collect(), None),
            Differences::Histogram(h) => ((0..bands).map(|_| &mut [][..]).collect(), Some(&h[..])),
        };
        let measured: Vec<Sums> = flags
            .par_chunks_mut(rows * w)
            .zip(values)
            .enumerate()
            .map(|(band, (chunk, values))| {
                measure_band(e, a, &kinks, t, band * rows, chunk, values, histogram)
            })
            .collect();
        drop(kinks);
        for band in measured {
            sums.merge(band);
        }
    }
    let percentiles = differences.percentiles();
    let drift = drift(e, a, &flags);
    let found = blobs::blobs(&mut flags, w, DEFECT, SEEN);
    drop(flags);
    let failing_blobs: Vec<Blob> = found
        .iter()
        .filter(|b| b.pixels > tolerance.max_blob)
        .take(LISTED_BLOBS)
        .copied()
        .collect();
    let pixels = sums.pixels;
    let channels = 3.0 * pixels as f64;
    let ssim = ssim::ssim(expected, actual)?;
    let asks_flip = tolerance.max_flip_mean.is_some() || tolerance.max_flip_p95.is_some();
    let flip = match units {
        Units::SrgbEncoded if asks_flip => Some(flip::flip(expected, actual)?),
        _ => None,
    };
    let worst = sums.worst.unwrap_or(0);
    let mut comparison = Comparison {
        width: expected.width(),
        height: expected.height(),
        units,
        tolerance: *tolerance,
        pixels,
        mean_abs: if pixels > 0 {
            sums.sum_abs / channels
        } else {
            0.0
        },
        rmse: if pixels > 0 {
            (sums.sum_sq / channels).sqrt()
        } else {
            0.0
        },
        max_abs: sums.max_abs,
        worst: [(worst % w.max(1)) as u32, (worst / w.max(1)) as u32],
        percentiles,
        over_threshold: sums.edge_over + sums.off_edge_over,
        edge_pixels: sums.edge_pixels,
        edge_over: sums.edge_over,
        off_edge_over: sums.off_edge_over,
        blob_count: found.len(),
        largest_blob: found.first().copied(),
        failing_blobs,
        drift,
        off_edge_mean_abs: if sums.off_edge_pixels > 0 {
            sums.off_edge_sum / (3.0 * sums.off_edge_pixels as f64)
        } else {
            0.0
        },
        non_finite: sums.non_finite,
        ssim,
        flip,
        failures: Vec::new(),
    };
    comparison.failures = comparison.judge();
    Ok(comparison)
}

impl Comparison {
    /// The comparison with FLIP's figures (computed now unless they were; sRGB-encoded images
    /// only), judged again. `expected` and `actual` must be the images it compared.
    pub fn with_flip<I: CompareImage>(
        mut self,
        expected: &I,
        actual: &I,
    ) -> Result<Comparison, SizeMismatch> {
        if self.flip.is_none() && self.units == Units::SrgbEncoded {
            self.flip = Some(flip::flip(expected, actual)?);
            self.failures = self.judge();
        }
        Ok(self)
    }

    /// Whether the images match under the tolerance.
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }

    /// The share of the edge pixels that are over.
    pub fn edge_fraction(&self) -> f64 {
        ratio(self.edge_over, self.edge_pixels)
    }

    /// The share of all compared pixels that are defects.
    pub fn off_edge_fraction(&self) -> f64 {
        ratio(self.off_edge_over, self.pixels)
    }

    /// Every limit of the tolerance the comparison breaks, in words.
    fn judge(&self) -> Vec<String> {
        let t = &self.tolerance;
        let mut failures = Vec::new();
        let NonFinite { expected, actual } = self.non_finite;
        if expected + actual > 0 {
            failures.push(format!(
                "NaN or infinite values in {expected} pixel(s) of the expected image and {actual} of the actual one"
            ));
        }
        if let Some(blob) = self.failing_blobs.first() {
            failures.push(format!(
                "a blob of {} differing pixels off the edges at ({}, {})–({}, {}), more than {}",
                blob.pixels, blob.x0, blob.y0, blob.x1, blob.y1, t.max_blob
            ));
        }
        if self.off_edge_fraction() > t.max_over_fraction {
            failures.push(format!(
                "{} pixel(s) ({:.3} %) differ off the edges, more than {} %",
                self.off_edge_over,
                100.0 * self.off_edge_fraction(),
                100.0 * t.max_over_fraction
            ));
        }
        if self.edge_fraction() > t.max_edge_fraction {
            failures.push(format!(
                "{} of {} edge pixels ({:.2} %) differ, more than {} %",
                self.edge_over,
                self.edge_pixels,
                100.0 * self.edge_fraction(),
                100.0 * t.max_edge_fraction
            ));
        }
        if let Some(drift) = self.drift.filter(|d| d.value.abs() > t.max_drift) {
            failures.push(format!(
                "{} is off by {:+.3e} on average around ({}, {}), more than {:.3e}",
                drift.channel, drift.value, drift.x, drift.y, t.max_drift
            ));
        }
        if self.off_edge_mean_abs > t.max_mean_abs {
            failures.push(format!(
                "mean |Δ| off the edges {:.3e}, more than {:.3e}",
                self.off_edge_mean_abs, t.max_mean_abs
            ));
        }
        if let Some(max) = t.max_rmse.filter(|&max| self.rmse > max) {
            failures.push(format!("RMSE {:.3e}, more than {max:.3e}", self.rmse));
        }
        if let Some(min) = t
            .min_ssim
            .filter(|&min| self.ssim.is_nan() || self.ssim < min)
        {
            failures.push(format!("SSIM {:.5}, less than {min}", self.ssim));
        }
        let flip = self.flip.as_ref();
        for (limit, value, what) in [
            (t.max_flip_mean, flip.map(|f| f.mean), "FLIP mean"),
            (t.max_flip_p95, flip.map(|f| f.percentiles.p95), "FLIP p95"),
        ] {
            match (limit, value) {
                (Some(max), Some(v)) if v > max => {
                    failures.push(format!("{what} {v:.4}, more than {max}"))
                }
                (Some(_), None) => failures.push(format!(
                    "{what} was asked for, but FLIP compares 8-bit (sRGB-encoded) images only"
                )),
                _ => {}
            }
        }
        failures
    }

    /// One line: `match: figures` or `mismatch: reasons — figures`.
    pub fn verdict(&self) -> String {
        if self.passed() {
            format!("match: {self}")
        } else {
            format!("mismatch: {} — {self}", self.failures.join("; "))
        }
    }
}

fn ratio(part: usize, whole: usize) -> f64 {
    if whole == 0 {
        0.0
    } else {
        part as f64 / whole as f64
    }
}

impl std::fmt::Display for Comparison {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        let p = &self.percentiles;
        write!(
            f,
            "mean |Δ| {:.3e}, RMSE {:.3e}, max |Δ| {:.3e} at ({}, {}), p50 {:.3e} p95 {:.3e} p99 {:.3e}; \
             {} of {} pixels over the threshold: {} on edges ({:.2} % of {} edge pixels), {} off them (largest blob {})",
            self.mean_abs,
            self.rmse,
            self.max_abs,
            self.worst[0],
            self.worst[1],
            p.p50,
            p.p95,
            p.p99,
            self.over_threshold,
            self.pixels,
            self.edge_over,
            100.0 * self.edge_fraction(),
            self.edge_pixels,
            self.off_edge_over,
            self.largest_blob.map_or(0, |b| b.pixels),
        )?;
        if let Some(drift) = self.drift {
            write!(f, "; drift {:+.2e} ({})", drift.value, drift.channel)?;
        }
        if self.non_finite != NonFinite::default() {
            write!(
                f,
                "; NaN/Inf pixels {} expected, {} actual",
                self.non_finite.expected, self.non_finite.actual
            )?;
        }
        write!(f, "; SSIM {:.5}", self.ssim)?;
        if let Some(flip) = &self.flip {
            write!(
                f,
                "; FLIP mean {:.4} p95 {:.4}",
                flip.mean, flip.percentiles.p95
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
