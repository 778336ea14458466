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

use crate::image::FloatImage;

/// The 3 × 3 neighbourhood of (x, y) clipped to the image, as (x, y) pairs.
fn neighbourhood(width: usize, height: usize, x: usize, y: usize) -> impl Iterator<Item = usize> {
    let (x0, x1) = (x.saturating_sub(1), (x + 1).min(width - 1));
    let (y0, y1) = (y.saturating_sub(1), (y + 1).min(height - 1));
    (y0..=y1).flat_map(move |ny| (x0..=x1).map(move |nx| ny * width + nx))
}

/// How far pixel (x, y) departs from a straight line through its neighbours: the largest, over
/// the four directions through it with a neighbour on both sides and the four channels (RGBA), of
/// |E(p − d) + E(p + d) − 2 E(p)| / 2. A step of C between two pixels gives C / 2 on both sides of
/// it (at the image's border, on the inner side: the dilation reaches the border pixel); a ramp
/// of any slope gives 0, so smooth shading is no edge however steep.
fn kink(image: &FloatImage, x: usize, y: usize) -> f64 {
    let (w, h) = (image.width as i64, image.height as i64);
    let at = |x: i64, y: i64| -> Option<[f32; 4]> {
        (x >= 0 && y >= 0 && x < w && y < h).then(|| image.pixels[(y * w + x) as usize])
    };
    let (x, y) = (x as i64, y as i64);
    let Some(p) = at(x, y) else { return 0.0 };
    let mut largest: f64 = 0.0;
    for (dx, dy) in [(1, 0), (0, 1), (1, 1), (1, -1)] {
        let (before, after) = (at(x - dx, y - dy), at(x + dx, y + dy));
        let (Some(a), Some(b)) = (before, after) else {
            continue;
        };
        for c in 0..4 {
            let departure = (f64::from(a[c]) + f64::from(b[c]) - 2.0 * f64::from(p[c])).abs() / 2.0;
            if departure.is_finite() {
                largest = largest.max(departure);
            }
        }
    }
    largest
}

/// The edge mask of `expected`: a pixel is on an edge when some pixel of its 3 × 3 neighbourhood
/// has a [`kink`] of more than half of `threshold` (a jump of more than `threshold` between
/// neighbours, or an edge blurred by multisampling), dilated by one pixel.
pub fn edge_mask(expected: &FloatImage, threshold: f64) -> Vec<bool> {
    let (w, h) = (expected.width as usize, expected.height as usize);
    let kinks: Vec<bool> = (0..w * h)
        .map(|i| kink(expected, i % w, i / w) > threshold / 2.0)
        .collect();
    (0..w * h)
        .map(|i| neighbourhood(w, h, i % w, i / w).any(|j| kinks[j]))
        .collect()
}

/// Whether every channel of `actual`'s pixel `i` lies within the range that `expected` holds in
/// the pixel's 3 × 3 neighbourhood, widened by `threshold`: the value of a surface that is
/// within a pixel, or a blend of such values (a multisampled pixel partly covered).
pub fn explained(expected: &FloatImage, actual: &FloatImage, i: usize, threshold: f64) -> bool {
    let (w, h) = (expected.width as usize, expected.height as usize);
    let a = actual.pixels[i];
    (0..4).all(|c| {
        let (lo, hi) = neighbourhood(w, h, i % w, i / w)
            .map(|j| f64::from(expected.pixels[j][c]))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        let v = f64::from(a[c]);
        v >= lo - threshold && v <= hi + threshold
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let mask = edge_mask(&image(14, &row), 0.01);
        let on: Vec<usize> = (0..14).filter(|&x| mask[x]).collect();
        // The step, and where the ramp starts (a kink); not the ramp itself.
        assert_eq!(on, vec![2, 3, 4, 5, 6, 7, 8]);
        // A step right at the border is an edge on both sides.
        let mask = edge_mask(&image(4, &[1.0, 0.0, 0.0, 0.0]), 0.01);
        assert_eq!(mask, vec![true, true, true, false]);
    }

    #[test]
    fn a_value_from_across_the_edge_is_explained_and_a_new_one_is_not() {
        let expected = image(3, &[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
        let mut actual = expected.clone();
        actual.pixels[4] = [1.0, 1.0, 1.0, 1.0];
        assert!(explained(&expected, &actual, 4, 0.01));
        actual.pixels[4] = [0.5, 0.5, 0.5, 1.0];
        assert!(
            explained(&expected, &actual, 4, 0.01),
            "a blend of both sides"
        );
        actual.pixels[4] = [0.0, 1.0, 0.0, 1.0];
        assert!(
            explained(&expected, &actual, 4, 0.01),
            "each channel in its range"
        );
        actual.pixels[3] = [2.0, 2.0, 2.0, 1.0];
        assert!(
            !explained(&expected, &actual, 3, 0.01),
            "brighter than anything near"
        );
    }
}
