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

/// The 8-connected regions of the pixels whose flags have the bit `marked`, in a `width`-wide
/// row-major grid, largest first (ties: the first in scan order first). The bit `seen` is set on
/// every marked pixel.
pub fn blobs(flags: &mut [u8], width: usize, marked: u8, seen: u8) -> Vec<Blob> {
    if width == 0 {
        return Vec::new();
    }
    let height = flags.len() / width;
    let mut found = Vec::new();
    let mut stack = Vec::new();
    let unseen = |f: u8| f & (marked | seen) == marked;
    for start in 0..flags.len() {
        if !unseen(flags[start]) {
            continue;
        }
        flags[start] |= seen;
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
                    if unseen(flags[j]) {
                        flags[j] |= seen;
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
        let mut marked = [
            1, 0, 0, 0, 0,
            0, 1, 0, 0, 0,
            0, 0, 1, 0, 1,
        ];
        let found = blobs(&mut marked, 5, 1, 4);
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
        assert!(blobs(&mut [0; 6], 3, 1, 4).is_empty());
        assert_eq!(marked, [5, 0, 0, 0, 0, 0, 5, 0, 0, 0, 0, 0, 5, 0, 5]);
    }
}
