//! Where a difference may be a coverage flip: the edge mask of the expected image, and whether an
//! actual pixel's value is one that the expected image holds within a pixel of it.
//!
//! A rasterizer decides per sample which triangle covers it. Two drivers (or a tile seam, or a
//! different rounding of a vertex) can decide differently for a sample that lies almost on an
//! edge, and that pixel then takes the colour of the surface on the other side of the edge. Such a
//! flip changes a pixel by at most the jump across the edge next to it, so it can exceed a
//! comparison threshold T only where the expected image jumps by more than T between neighbours.
//! A jump shows as a kink (a pixel off the line through its two neighbours by half the jump),
//! while smooth shading, however steep, is a line to first order: so the mask marks kinks of more
//! than T / 2, and a defect painted on steep smooth shading is never excused as an edge.

use rayon::prelude::*;

use super::pixels::{Channel, Cut, Rows};

/// Whether any channel of `p` departs from the line through `a` and `b` by more than `half`:
/// |a + b − 2p| / 2 > `half` (non-finite departures never count).
#[inline(always)]
fn departs<C: Channel>(a: [C; 4], b: [C; 4], p: [C; 4], half: f64, cut: Cut) -> bool {
    (0..4).any(|c| {
        if C::EIGHT_BIT {
            let k = (a[c].step() + b[c].step() - 2 * p[c].step()).abs();
            if k >= cut.yes {
                return true;
            }
            if k <= cut.no {
                return false;
            }
        }
        let departure = (a[c].value() + b[c].value() - 2.0 * p[c].value()).abs() / 2.0;
        departure.is_finite() && departure > half
    })
}

/// The kinks of row `y`: whether pixel (x, y) departs from a straight line through its
/// neighbours by more than `half` in one of the four directions through it that have a neighbour
/// on both sides (over the four channels, RGBA), as |E(p − d) + E(p + d) − 2 E(p)| / 2. A step
/// of C between two pixels gives C / 2 on both sides of it (at the image's border, on the inner
/// side: the dilation reaches the border pixel); a ramp of any slope gives 0, so smooth shading
/// is no edge however steep.
fn kink_row<C: Channel>(image: Rows<C>, y: usize, half: f64, cut: Cut, out: &mut [bool]) {
    let w = image.width;
    let cur = image.row(y);
    let above = (y > 0).then(|| image.row(y - 1));
    let below = (y + 1 < image.height).then(|| image.row(y + 1));
    for (x, kink) in out.iter_mut().enumerate() {
        let p = cur[x];
        let inner_x = x > 0 && x + 1 < w;
        let mut found = inner_x && departs(cur[x - 1], cur[x + 1], p, half, cut);
        if let (false, Some(above), Some(below)) = (found, above, below) {
            found = departs(above[x], below[x], p, half, cut)
                || (inner_x
                    && (departs(above[x - 1], below[x + 1], p, half, cut)
                        || departs(below[x - 1], above[x + 1], p, half, cut)));
        }
        *kink = found;
    }
}

/// The pixels with a kink of more than half of `threshold` (a jump of more than `threshold`
/// between neighbours, or an edge blurred by multisampling); a pixel is on an edge when one of
/// its 3 × 3 neighbourhood is.
pub(crate) fn kinks<C: Channel>(expected: Rows<C>, threshold: f64) -> Vec<bool> {
    let (w, h) = (expected.width, expected.height);
    let half = threshold / 2.0;
    let cut = Cut::new(half, 510.0, 510);
    let mut kinks = vec![false; w * h];
    if w > 0 {
        kinks
            .par_chunks_mut(w)
            .enumerate()
            .for_each(|(y, row)| kink_row(expected, y, half, cut, row));
    }
    kinks
}

/// Whether (x, y) is on an edge: some pixel of its 3 × 3 neighbourhood (clipped to the image)
/// is a kink.
#[cfg(test)]
fn on_edge(kinks: &[bool], w: usize, h: usize, x: usize, y: usize) -> bool {
    let (x0, x1) = (x.saturating_sub(1), (x + 1).min(w - 1));
    let (y0, y1) = (y.saturating_sub(1), (y + 1).min(h - 1));
    (y0..=y1).any(|ny| kinks[ny * w + x0..=ny * w + x1].iter().any(|&k| k))
}

/// Whether every channel of `actual`'s pixel (x, y) lies within the range that `expected` holds
/// in the pixel's 3 × 3 neighbourhood, widened by `threshold`: the value of a surface that is
/// within a pixel, or a blend of such values (a multisampled pixel partly covered).
pub(crate) fn explained<C: Channel>(
    expected: Rows<C>,
    actual: Rows<C>,
    x: usize,
    y: usize,
    threshold: f64,
) -> bool {
    let (w, h) = (expected.width, expected.height);
    let a = actual.pixels[y * w + x];
    let (x0, x1) = (x.saturating_sub(1), (x + 1).min(w - 1));
    let (y0, y1) = (y.saturating_sub(1), (y + 1).min(h - 1));
    (0..4).all(|c| {
        let (lo, hi) = (y0..=y1)
            .flat_map(|ny| (x0..=x1).map(move |nx| ny * w + nx))
            .map(|j| expected.pixels[j][c].value())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        let v = a[c].value();
        v >= lo - threshold && v <= hi + threshold
    })
}

/// The edge mask of `expected`: [`on_edge`] for every pixel.
#[cfg(test)]
fn edge_mask<C: Channel>(expected: Rows<C>, threshold: f64) -> Vec<bool> {
    let (w, h) = (expected.width, expected.height);
    let kinks = kinks(expected, threshold);
    (0..w * h)
        .map(|i| on_edge(&kinks, w, h, i % w, i / w))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::FloatImage;

    fn image(width: u32, values: &[f32]) -> FloatImage {
        FloatImage {
            width,
            height: values.len() as u32 / width,
            pixels: values.iter().map(|&v| [v, v, v, 1.0]).collect(),
        }
    }

    #[test]
    fn a_step_is_an_edge_two_pixels_wide_each_side_and_a_steep_ramp_is_not() {
        // One row: a step between x = 3 and x = 4, then a ramp of 0.1 a pixel (ten times the
        // threshold) that runs to the image's border.
        let row = [
            0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6,
        ];
        let mask = edge_mask(Rows::of(&image(14, &row)), 0.01);
        let on: Vec<usize> = (0..14).filter(|&x| mask[x]).collect();
        // The step, and where the ramp starts (a kink); not the ramp itself.
        assert_eq!(on, vec![2, 3, 4, 5, 6, 7, 8]);
        // A step right at the border is an edge on both sides.
        let mask = edge_mask(Rows::of(&image(4, &[1.0, 0.0, 0.0, 0.0])), 0.01);
        assert_eq!(mask, vec![true, true, true, false]);
    }

    #[test]
    fn a_value_from_across_the_edge_is_explained_and_a_new_one_is_not() {
        let expected = image(3, &[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
        let mut actual = expected.clone();
        actual.pixels[4] = [1.0, 1.0, 1.0, 1.0];
        assert!(explained(
            Rows::of(&expected),
            Rows::of(&actual),
            1,
            1,
            0.01
        ));
        actual.pixels[4] = [0.5, 0.5, 0.5, 1.0];
        assert!(
            explained(Rows::of(&expected), Rows::of(&actual), 1, 1, 0.01),
            "a blend of both sides"
        );
        actual.pixels[4] = [0.0, 1.0, 0.0, 1.0];
        assert!(
            explained(Rows::of(&expected), Rows::of(&actual), 1, 1, 0.01),
            "each channel in its range"
        );
        actual.pixels[3] = [2.0, 2.0, 2.0, 1.0];
        assert!(
            !explained(Rows::of(&expected), Rows::of(&actual), 0, 1, 0.01),
            "brighter than anything near"
        );
    }
}
