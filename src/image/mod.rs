//! Images on the CPU side: what a render reads back, how it is written (PNG, EXR), and how two
//! images are compared ([`compare`]).

pub mod compare;
mod read;
mod write;

pub use read::{
    AnyImage, Decoded, ImageFile, ImageHeader, MAX_DECODE_PIXELS, read_any, read_exr, read_image,
    read_png,
};
pub use write::{
    Encoded, PngCompression, PngStream, TEMP_SUFFIX, png_bytes, png_bytes_with, remove_temporaries,
    rgba_png_size, write_exr, write_file, write_images, write_png, write_png_with,
};

use std::path::{Path, PathBuf};

/// A file that could not be read or written, and why.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ImageIoError {
    #[error("{}: {}", crate::escape::path(path), crate::escape::text(message))]
    Io { path: PathBuf, message: String },
}

fn io_error(path: &Path, e: impl std::fmt::Display) -> ImageIoError {
    ImageIoError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// A linear float RGBA image, as the lighting computed it (no tone mapping, no clamping).
#[derive(Clone, Debug, PartialEq)]
pub struct FloatImage {
    pub width: u32,
    pub height: u32,
    /// Row-major, row 0 at the top.
    pub pixels: Vec<[f32; 4]>,
}

/// An 8-bit RGBA image whose RGB is sRGB-encoded, as a PNG holds it.
#[derive(Clone, Debug, PartialEq)]
pub struct Srgb8Image {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[u8; 4]>,
}

impl FloatImage {
    pub fn at(&self, x: u32, y: u32) -> [f32; 4] {
        self.pixels[(y * self.width + x) as usize]
    }

    /// The image with its RGB sRGB-encoded (clamped to [0, 1]; alpha, NaN and infinities as they
    /// are), to compare a linear image with an 8-bit one.
    pub fn srgb_encoded(&self) -> FloatImage {
        let encode = |c: f32| {
            if c.is_finite() {
                srgb_encode(f64::from(c)) as f32
            } else {
                c
            }
        };
        FloatImage {
            width: self.width,
            height: self.height,
            pixels: self
                .pixels
                .iter()
                .map(|p| [encode(p[0]), encode(p[1]), encode(p[2]), p[3]])
                .collect(),
        }
    }

    /// Whether any channel of any pixel is NaN or infinite.
    pub fn has_non_finite(&self) -> bool {
        self.pixels.iter().flatten().any(|c| !c.is_finite())
    }
}

impl Srgb8Image {
    pub fn at(&self, x: u32, y: u32) -> [u8; 4] {
        self.pixels[(y * self.width + x) as usize]
    }

    /// The encoded values scaled to [0, 1] (still sRGB-encoded), for comparisons.
    pub fn to_unit_float(&self) -> FloatImage {
        FloatImage {
            width: self.width,
            height: self.height,
            pixels: self
                .pixels
                .iter()
                .map(|p| p.map(|c| f32::from(c) / 255.0))
                .collect(),
        }
    }
}

/// The sRGB transfer function (linear → encoded), both in [0, 1].
pub fn srgb_encode(linear: f64) -> f64 {
    let c = linear.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse of [`srgb_encode`] (encoded → linear), both in [0, 1].
pub fn srgb_decode(encoded: f64) -> f64 {
    let c = encoded.clamp(0.0, 1.0);
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A rendered image, in the format it was rendered to.
#[derive(Clone, Debug, PartialEq)]
pub enum Rendered {
    Float(FloatImage),
    Srgb8(Srgb8Image),
}
