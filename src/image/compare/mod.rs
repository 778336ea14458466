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
mod edges;
mod flip;
mod ssim;
mod triptych;

pub use blobs::Blob;
pub use flip::FlipStats;
pub use ssim::ssim;
pub use triptych::{
    BLOB_COLOUR, DRIFT_COLOUR, NON_FINITE_COLOUR, difference_map, difference_panel_x, triptych,
};

use super::FloatImage;

/// The two images do not have the same size.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the images differ in size: {0}x{1} against {2}x{3}")]
pub struct SizeMismatch(pub u32, pub u32, pub u32, pub u32);

impl SizeMismatch {
    /// An error unless `a` and `b` have the same size.
    pub fn check(a: &FloatImage, b: &FloatImage) -> Result<(), SizeMismatch> {
        if (a.width, a.height) == (b.width, b.height) {
            Ok(())
        } else {
            Err(SizeMismatch(a.width, a.height, b.width, b.height))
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
    values.sort_unstable_by(f64::total_cmp);
    let rank =
        |p: f64| values[((p * values.len() as f64).ceil() as usize).clamp(1, values.len()) - 1];
    Percentiles {
        p50: rank(0.50),
        p95: rank(0.95),
        p99: rank(0.99),
        max: values[values.len() - 1],
    }
}

/// The largest signed local mean difference found, and where.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Drift {
    /// The mean of actual − expected over the window's counted pixels.
    pub value: f64,
    /// Which channel: "R", "G" or "B".
    pub channel: &'static str,
    /// The window's top-left corner.
    pub x: u32,
    pub y: u32,
}

/// How many pixels of either image hold a NaN or infinite channel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct NonFinite {
    pub expected: usize,
    pub actual: usize,
}

/// The side of the drift window, in pixels; a window counts when at least half its pixels are
/// off the edges and not over.
pub const DRIFT_WINDOW: u32 = 8;
/// About how many bytes a pixel [`compare`] allocates besides the two images (the per-pixel
/// differences and masks, SSIM's blurred planes, FLIP's), for a caller to check before comparing
/// very large images.
pub const BYTES_PER_PIXEL: u64 = 8 + 4 + 7 * 8 + 2 * 8 + 3 * 4;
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
    /// FLIP, for sRGB-encoded images.
    pub flip: Option<FlipStats>,
    /// Why the images do not match; empty when they do.
    pub failures: Vec<String>,
}

/// The largest channel difference (RGBA) of two pixels; `None` when either has a non-finite
/// channel.
pub fn pixel_difference(p: [f32; 4], q: [f32; 4]) -> Option<f64> {
    if p.iter().chain(&q).any(|c| !c.is_finite()) {
        return None;
    }
    Some(
        (0..4)
            .map(|c| (f64::from(p[c]) - f64::from(q[c])).abs())
            .fold(0.0, f64::max),
    )
}

/// Compares `actual` with `expected` under `tolerance`; FLIP is computed for sRGB-encoded units.
pub fn compare(
    expected: &FloatImage,
    actual: &FloatImage,
    units: Units,
    tolerance: &Tolerance,
) -> Result<Comparison, SizeMismatch> {
    SizeMismatch::check(expected, actual)?;
    let (w, h) = (expected.width as usize, expected.height as usize);
    let t = tolerance.threshold;
    let edges = edges::edge_mask(expected, t);

    let mut non_finite = NonFinite::default();
    let (mut sum_abs, mut sum_sq, mut pixels) = (0.0, 0.0, 0usize);
    let (mut off_edge_sum, mut off_edge_pixels) = (0.0, 0usize);
    let (mut max_abs, mut worst) = (0.0, [0, 0]);
    let mut differences = Vec::with_capacity(w * h);
    let mut defect = vec![false; w * h];
    // The pixels the drift counts: finite, off the edges, not over.
    let mut counted = vec![false; w * h];
    let (mut edge_pixels, mut edge_over, mut off_edge_over) = (0, 0, 0);
    for i in 0..w * h {
        let (e, a) = (expected.pixels[i], actual.pixels[i]);
        let Some(d) = pixel_difference(e, a) else {
            non_finite.expected += usize::from(e.iter().any(|c| !c.is_finite()));
            non_finite.actual += usize::from(a.iter().any(|c| !c.is_finite()));
            continue;
        };
        pixels += 1;
        differences.push(d);
        let signed = [0, 1, 2].map(|c| f64::from(a[c]) - f64::from(e[c]));
        let abs: f64 = signed.iter().map(|s| s.abs()).sum();
        sum_abs += abs;
        sum_sq += signed.iter().map(|s| s * s).sum::<f64>();
        if d > max_abs || pixels == 1 {
            max_abs = d;
            worst = [(i % w) as u32, (i / w) as u32];
        }
        if edges[i] {
            edge_pixels += 1;
        } else {
            off_edge_sum += abs;
            off_edge_pixels += 1;
        }
        if d > t {
            if edges[i] && edges::explained(expected, actual, i, t) {
                edge_over += 1;
            } else {
                off_edge_over += 1;
                defect[i] = true;
            }
        } else if !edges[i] {
            counted[i] = true;
        }
    }
    let found = blobs::blobs(&defect, w);
    let failing_blobs: Vec<Blob> = found
        .iter()
        .filter(|b| b.pixels > tolerance.max_blob)
        .take(LISTED_BLOBS)
        .copied()
        .collect();
    let channels = 3.0 * pixels as f64;
    let ssim = ssim::ssim(expected, actual)?;
    let flip = match units {
        Units::SrgbEncoded => Some(flip::flip(expected, actual)?),
        Units::Linear => None,
    };
    let mut comparison = Comparison {
        width: expected.width,
        height: expected.height,
        units,
        tolerance: *tolerance,
        pixels,
        mean_abs: if pixels > 0 { sum_abs / channels } else { 0.0 },
        rmse: if pixels > 0 {
            (sum_sq / channels).sqrt()
        } else {
            0.0
        },
        max_abs,
        worst,
        percentiles: percentiles(&mut differences),
        over_threshold: edge_over + off_edge_over,
        edge_pixels,
        edge_over,
        off_edge_over,
        blob_count: found.len(),
        largest_blob: found.first().copied(),
        failing_blobs,
        drift: drift(expected, actual, &counted),
        off_edge_mean_abs: if off_edge_pixels > 0 {
            off_edge_sum / (3.0 * off_edge_pixels as f64)
        } else {
            0.0
        },
        non_finite,
        ssim,
        flip,
        failures: Vec::new(),
    };
    comparison.failures = comparison.judge();
    Ok(comparison)
}

/// The largest |mean signed difference| of a channel over the `counted` pixels of any window of
/// [`DRIFT_WINDOW`]² pixels (smaller images: the whole width or height) holding at least half
/// its area of counted pixels. One pass down the rows, keeping each column's sums over the
/// window's rows, so memory grows with the width only.
fn drift(expected: &FloatImage, actual: &FloatImage, counted: &[bool]) -> Option<Drift> {
    let (w, h) = (expected.width as usize, expected.height as usize);
    if w == 0 || h == 0 {
        return None;
    }
    let (ww, wh) = (
        (DRIFT_WINDOW as usize).min(w),
        (DRIFT_WINDOW as usize).min(h),
    );
    // Pixel i's contribution: its signed RGB difference and 1, or nothing.
    let term = |i: usize| -> [f64; 4] {
        if !counted[i] {
            return [0.0; 4];
        }
        let (e, a) = (expected.pixels[i], actual.pixels[i]);
        let d = |c: usize| f64::from(a[c]) - f64::from(e[c]);
        [d(0), d(1), d(2), 1.0]
    };
    let add = |s: &mut [f64; 4], t: [f64; 4], sign: f64| {
        for k in 0..4 {
            s[k] += sign * t[k];
        }
    };
    let minimum = (ww * wh) as f64 / 2.0;
    let mut columns = vec![[0.0f64; 4]; w];
    let mut best: Option<Drift> = None;
    for y in 0..h {
        for (x, column) in columns.iter_mut().enumerate() {
            add(column, term(y * w + x), 1.0);
            if y >= wh {
                add(column, term((y - wh) * w + x), -1.0);
            }
        }
        if y + 1 < wh {
            continue;
        }
        let top = (y + 1 - wh) as u32;
        let mut window = [0.0f64; 4];
        for x in 0..w {
            add(&mut window, columns[x], 1.0);
            if x >= ww {
                add(&mut window, columns[x - ww], -1.0);
            }
            if x + 1 < ww || window[3] < minimum {
                continue;
            }
            for (k, channel) in ["R", "G", "B"].into_iter().enumerate() {
                let value = window[k] / window[3];
                if best.is_none_or(|b| value.abs() > b.value.abs()) {
                    best = Some(Drift {
                        value,
                        channel,
                        x: (x + 1 - ww) as u32,
                        y: top,
                    });
                }
            }
        }
    }
    best
}

impl Comparison {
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
