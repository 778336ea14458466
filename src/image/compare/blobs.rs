//! Connected regions of differing pixels (8-connected), with their sizes and bounding boxes.

/// A connected region of differing pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Blob {
    /// How many pixels it has.
    pub pixels: usize,
    /// Its bounding box, inclusive: the smallest and largest x and y of its pixels.
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

/// The 8-connected regions of the pixels where `marked` holds, in a `width`-wide row-major grid,
/// largest first (ties: the first in scan order first).
pub fn blobs(marked: &[bool], width: usize) -> Vec<Blob> {
    if width == 0 {
        return Vec::new();
    }
    let height = marked.len() / width;
    let mut seen = vec![false; marked.len()];
    let mut found = Vec::new();
    let mut stack = Vec::new();
    for start in 0..marked.len() {
        if !marked[start] || seen[start] {
            continue;
        }
        seen[start] = true;
        stack.push(start);
        let (x, y) = ((start % width) as u32, (start / width) as u32);
        let mut blob = Blob {
            pixels: 0,
            x0: x,
            y0: y,
            x1: x,
            y1: y,
        };
        while let Some(i) = stack.pop() {
            let (x, y) = (i % width, i / width);
            blob.pixels += 1;
            blob.x0 = blob.x0.min(x as u32);
            blob.x1 = blob.x1.max(x as u32);
            blob.y0 = blob.y0.min(y as u32);
            blob.y1 = blob.y1.max(y as u32);
            for ny in y.saturating_sub(1)..=(y + 1).min(height - 1) {
                for nx in x.saturating_sub(1)..=(x + 1).min(width - 1) {
                    let j = ny * width + nx;
                    if marked[j] && !seen[j] {
                        seen[j] = true;
                        stack.push(j);
                    }
                }
            }
        }
        found.push(blob);
    }
    // A stable sort keeps scan order among equal sizes.
    found.sort_by_key(|b| std::cmp::Reverse(b.pixels));
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diagonal_neighbours_join_and_separate_regions_stay_apart() {
        // 5 wide: a diagonal of three, and a lone pixel in the corner.
        #[rustfmt::skip]
        let marked = [
            true,  false, false, false, false,
            false, true,  false, false, false,
            false, false, true,  false, true,
        ];
        let found = blobs(&marked, 5);
        assert_eq!(found.len(), 2);
        assert_eq!(
            found[0],
            Blob {
                pixels: 3,
                x0: 0,
                y0: 0,
                x1: 2,
                y1: 2
            }
        );
        assert_eq!((found[1].pixels, found[1].x0, found[1].y0), (1, 4, 2));
        assert!(blobs(&[false; 6], 3).is_empty());
    }
}
