//! The drift: the largest mean signed difference of one channel over a window of pixels off
//! the edges, which finds a region shaded a little wrong where no pixel is over the threshold.

use rayon::prelude::*;

use super::pixels::{Channel, Rows};
use super::{COUNTED, band_rows};

/// The side of the drift window, in pixels; a window counts when at least half its pixels are
/// off the edges and not over.
pub const DRIFT_WINDOW: u32 = 8;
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

/// The largest |mean signed difference| of a channel over the `COUNTED` pixels of any window of
/// [`DRIFT_WINDOW`]² pixels (smaller images: the whole width or height) holding at least half
/// its area of counted pixels; the first such window in scan order among equals. Bands of window
/// rows in parallel, each going down its rows keeping each column's sums over the window's rows,
/// so memory grows with the width only.
pub(super) fn drift<C: Channel>(expected: Rows<C>, actual: Rows<C>, flags: &[u8]) -> Option<Drift> {
    let (w, h) = (expected.width, expected.height);
    if w == 0 || h == 0 {
        return None;
    }
    let (ww, wh) = (
        (DRIFT_WINDOW as usize).min(w),
        (DRIFT_WINDOW as usize).min(h),
    );
    // Pixel i's contribution: its signed RGB difference and 1, or nothing.
    let term = |i: usize| -> [f64; 4] {
        if flags[i] & COUNTED == 0 {
            return [0.0; 4];
        }
        let (e, a) = (expected.pixels[i], actual.pixels[i]);
        let d = |c: usize| a[c].value() - e[c].value();
        [d(0), d(1), d(2), 1.0]
    };
    let add = |s: &mut [f64; 4], t: [f64; 4], sign: f64| {
        for k in 0..4 {
            s[k] += sign * t[k];
        }
    };
    let minimum = (ww * wh) as f64 / 2.0;
    let tops = h - wh + 1;
    let per_band = band_rows(tops);
    let bands: Vec<Option<Drift>> = (0..tops.div_ceil(per_band))
        .into_par_iter()
        .map(|band| {
            let (t0, t1) = (band * per_band, ((band + 1) * per_band).min(tops));
            let mut columns = vec![[0.0f64; 4]; w];
            for y in t0..t0 + wh - 1 {
                for (x, column) in columns.iter_mut().enumerate() {
                    add(column, term(y * w + x), 1.0);
                }
            }
            let mut best: Option<Drift> = None;
            for top in t0..t1 {
                let y = top + wh - 1;
                for (x, column) in columns.iter_mut().enumerate() {
                    add(column, term(y * w + x), 1.0);
                    if top > t0 {
                        add(column, term((top - 1) * w + x), -1.0);
                    }
                }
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
                                y: top as u32,
                            });
                        }
                    }
                }
            }
            best
        })
        .collect();
    bands.into_iter().flatten().fold(None, |best, d| {
        if best.is_none_or(|b: Drift| d.value.abs() > b.value.abs()) {
            Some(d)
        } else {
            best
        }
    })
}
