//! What [`compare`](super::compare) reads: images of 8-bit or float channels, without a copy.
//!
//! An 8-bit channel value `c` counts as `c / 255` (computed in `f32`, as
//! [`Srgb8Image::to_unit_float`] does, then widened), so an 8-bit image and its
//! [`to_unit_float`](Srgb8Image::to_unit_float) copy give the same figures and verdicts; the
//! 8-bit form is only faster (integer steps decide most tests, the rest are decided exactly) and
//! a quarter of the memory.

use crate::image::{FloatImage, Srgb8Image};

mod sealed {
    pub trait Sealed {}
    impl Sealed for u8 {}
    impl Sealed for f32 {}
}

/// One channel of a pixel: `u8` (an encoded value, read as value / 255) or `f32`.
pub trait Channel: Copy + Send + Sync + sealed::Sealed + 'static {
    /// Whether the channel is an 8-bit integer (its differences come in whole steps).
    #[doc(hidden)]
    const EIGHT_BIT: bool;
    /// The value the comparison reads.
    fn value(self) -> f64;
    /// Whether the value is a finite number (always, for 8-bit channels).
    fn is_finite(self) -> bool;
    /// The 8-bit value (0 for float channels).
    #[doc(hidden)]
    fn step(self) -> i32;
}

/// `c / 255` for every 8-bit value, computed as `to_unit_float` does (in `f32`).
const UNIT: [f64; 256] = {
    let mut table = [0.0; 256];
    let mut i = 0;
    while i < 256 {
        table[i] = (i as f32 / 255.0) as f64;
        i += 1;
    }
    table
};

impl Channel for u8 {
    const EIGHT_BIT: bool = true;
    #[inline(always)]
    fn value(self) -> f64 {
        UNIT[self as usize]
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        true
    }
    #[inline(always)]
    fn step(self) -> i32 {
        i32::from(self)
    }
}

impl Channel for f32 {
    const EIGHT_BIT: bool = false;
    #[inline(always)]
    fn value(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
    #[inline(always)]
    fn step(self) -> i32 {
        0
    }
}

/// An RGBA image that [`compare`](super::compare) (and the triptych and difference map) can
/// read: row-major pixels, row 0 at the top, `width × height` of them. Implemented for vkshade's
/// [`FloatImage`] and [`Srgb8Image`] and for the `image` crate's `RgbaImage` and
/// `Rgba32FImage`, so that what a user has decoded or rendered is compared without a copy.
///
/// # Panics
/// The comparison functions panic when the pixels are fewer than `width × height`
/// (a [`FloatImage`] or [`Srgb8Image`] built by hand with the wrong length).
pub trait CompareImage: Sync {
    /// `u8` for 8-bit images, `f32` for float ones.
    type Channel: Channel;
    fn width(&self) -> u32;
    fn height(&self) -> u32;
    /// The pixels, RGBA, row-major.
    fn rgba(&self) -> &[[Self::Channel; 4]];
}

impl CompareImage for FloatImage {
    type Channel = f32;
    fn width(&self) -> u32 {
        self.width
    }
    fn height(&self) -> u32 {
        self.height
    }
    fn rgba(&self) -> &[[f32; 4]] {
        &self.pixels
    }
}

impl CompareImage for Srgb8Image {
    type Channel = u8;
    fn width(&self) -> u32 {
        self.width
    }
    fn height(&self) -> u32 {
        self.height
    }
    fn rgba(&self) -> &[[u8; 4]] {
        &self.pixels
    }
}

impl CompareImage for image::RgbaImage {
    type Channel = u8;
    fn width(&self) -> u32 {
        self.dimensions().0
    }
    fn height(&self) -> u32 {
        self.dimensions().1
    }
    fn rgba(&self) -> &[[u8; 4]] {
        bytemuck::cast_slice(&self.as_raw()[..4 * self.pixels().len()])
    }
}

impl CompareImage for image::Rgba32FImage {
    type Channel = f32;
    fn width(&self) -> u32 {
        self.dimensions().0
    }
    fn height(&self) -> u32 {
        self.dimensions().1
    }
    fn rgba(&self) -> &[[f32; 4]] {
        bytemuck::cast_slice(&self.as_raw()[..4 * self.pixels().len()])
    }
}

/// The rows of an image, `width` pixels each.
#[derive(Clone, Copy)]
pub(crate) struct Rows<'a, C> {
    pub pixels: &'a [[C; 4]],
    pub width: usize,
    pub height: usize,
}

impl<'a, C: Channel> Rows<'a, C> {
    pub fn of<I: CompareImage<Channel = C>>(image: &'a I) -> Rows<'a, C> {
        let (width, height) = (image.width() as usize, image.height() as usize);
        let pixels = &image.rgba()[..width * height];
        Rows {
            pixels,
            width,
            height,
        }
    }

    #[inline(always)]
    pub fn row(&self, y: usize) -> &'a [[C; 4]] {
        &self.pixels[y * self.width..(y + 1) * self.width]
    }
}

/// How far an 8-bit value's `f64` reading can be from the exact `c / 255` (the `f32` division
/// rounds by at most 2⁻²⁵; sums of a few are well within this).
const SLACK: f64 = 1e-6;

/// For a test "a sum of 8-bit steps `k`, read as `k / divisor`, exceeds `limit`": every `k`
/// up to `no` is certainly not over, every `k` from `yes` certainly is, and those between are
/// decided by computing the readings exactly.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Cut {
    pub no: i32,
    pub yes: i32,
}

impl Cut {
    pub fn new(limit: f64, divisor: f64, largest: i32) -> Cut {
        let mut no = -1;
        let mut yes = largest + 1;
        for k in 0..=largest {
            let v = f64::from(k) / divisor;
            if v + SLACK < limit {
                no = k;
            }
            if v - SLACK > limit && yes > largest {
                yes = k;
            }
        }
        Cut { no, yes }
    }
}
