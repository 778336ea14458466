//! The picture a person reads a comparison from: expected | actual | difference, side by side.

use rayon::prelude::*;

use super::pixels::{Channel, CompareImage, Rows};
use super::{Comparison, Units};
use crate::image::{Srgb8Image, srgb_encode};

/// Columns of mid grey between the panels.
const GUTTER: u32 = 2;
const GUTTER_COLOUR: [u8; 4] = [96, 96, 96, 255];
/// Pixels that are NaN or infinite in either image, in the difference panel (a colour the
/// difference's colour map never uses).
pub const NON_FINITE_COLOUR: [u8; 4] = [0, 255, 0, 255];
/// The frame drawn around each blob that fails the comparison, in every panel.
pub const BLOB_COLOUR: [u8; 4] = [0, 255, 255, 255];
/// The frame drawn around the drift window when the drift fails the comparison, in every panel.
pub const DRIFT_COLOUR: [u8; 4] = [255, 0, 255, 255];

/// Where the difference panel starts in a triptych of images `width` wide.
pub fn difference_panel_x(width: u32) -> u32 {
    2 * (width + GUTTER)
}

/// Each pixel's largest channel difference in the magma colour map: black where equal, then
/// purple for the smallest differences to pale yellow at `full_scale` or more; pixels with a
/// NaN or infinite channel in either image are green.
pub fn difference_map<I: CompareImage>(
    expected: &I,
    actual: &I,
    full_scale: f64,
) -> Result<Srgb8Image, super::SizeMismatch> {
    super::SizeMismatch::check(expected, actual)?;
    let scale = if full_scale > 0.0 { full_scale } else { 1.0 };
    let pixels = Rows::of(expected)
        .pixels
        .par_iter()
        .zip(Rows::of(actual).pixels)
        .map(|(&e, &a)| match super::difference(e, a) {
            Some(0.0) => [0, 0, 0, 255],
            Some(d) => {
                let c = colorous::MAGMA.eval_continuous((d / scale).clamp(0.0, 1.0));
                [c.r, c.g, c.b, 255]
            }
            None => NON_FINITE_COLOUR,
        })
        .collect();
    Ok(Srgb8Image {
        width: expected.width(),
        height: expected.height(),
        pixels,
    })
}

/// Expected, actual and their [`difference_map`] side by side: the images as a viewer sees them
/// (linear ones sRGB-encoded), then the difference; the blobs that fail the comparison are
/// framed in cyan in all three panels, and the window of a failing drift in magenta.
pub fn triptych<I: CompareImage>(
    expected: &I,
    actual: &I,
    comparison: &Comparison,
    full_scale: f64,
) -> Result<Srgb8Image, super::SizeMismatch> {
    let difference = difference_map(expected, actual, full_scale)?;
    let (w, h) = (expected.width(), expected.height());
    let (shown_expected, shown_actual) = (Rows::of(expected), Rows::of(actual));
    let width = 3 * w + 2 * GUTTER;
    let mut out = Srgb8Image {
        width,
        height: h,
        pixels: vec![GUTTER_COLOUR; (width * h) as usize],
    };
    let shown = |p: [I::Channel; 4]| -> [u8; 4] {
        let encode = |c: I::Channel| {
            if <I::Channel as Channel>::EIGHT_BIT && comparison.units == Units::SrgbEncoded {
                return c.step() as u8;
            }
            let c = c.value();
            let c = if c.is_finite() { c } else { 0.0 };
            let v = match comparison.units {
                Units::Linear => srgb_encode(c),
                Units::SrgbEncoded => c.clamp(0.0, 1.0),
            };
            (255.0 * v).round() as u8
        };
        [encode(p[0]), encode(p[1]), encode(p[2]), 255]
    };
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let row = (y * width) as usize;
            out.pixels[row + x as usize] = shown(shown_expected.pixels[i]);
            out.pixels[row + (w + GUTTER + x) as usize] = shown(shown_actual.pixels[i]);
            out.pixels[row + (difference_panel_x(w) + x) as usize] = difference.pixels[i];
        }
    }
    let blobs = comparison
        .failing_blobs
        .iter()
        .map(|b| (b.x0, b.y0, b.x1, b.y1, BLOB_COLOUR));
    let window = super::DRIFT_WINDOW;
    let drift = comparison
        .drift
        .filter(|d| d.value.abs() > comparison.tolerance.max_drift)
        .map(|d| (d.x, d.y, d.x + window - 1, d.y + window - 1, DRIFT_COLOUR));
    for (bx0, by0, bx1, by1, colour) in blobs.chain(drift) {
        // One pixel outside the region, clipped to the panel.
        let x0 = bx0.saturating_sub(1);
        let y0 = by0.saturating_sub(1);
        let x1 = (bx1 + 1).min(w - 1);
        let y1 = (by1 + 1).min(h - 1);
        for panel in [0, w + GUTTER, difference_panel_x(w)] {
            let mut set = |x: u32, y: u32| out.pixels[(y * width + panel + x) as usize] = colour;
            for x in x0..=x1 {
                set(x, y0);
                set(x, y1);
            }
            for y in y0..=y1 {
                set(x0, y);
                set(x1, y);
            }
        }
    }
    Ok(out)
}
