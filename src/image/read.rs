//! Reading images: vkshade's own PNG and EXR files, and any format other renderers write, each
//! checked against a size limit (and the host's memory) before it is decoded.

use std::fs::File;
use std::io::BufReader;
use std::path::Path;

use super::compare::Units;
use super::{FloatImage, ImageIoError, Srgb8Image, io_error};

/// The largest image vkshade decodes: this many pixels (2²⁸, 16384², the largest a Vulkan device
/// commonly renders in one piece), checked against the file's header before anything is
/// allocated …
pub const MAX_DECODE_PIXELS: u64 = 1 << 28;
/// … and only when the host has this many bytes a pixel available (the decoded file, up to 16-bit
/// RGBA, and its float copy).
pub const DECODE_BYTES_PER_PIXEL: u64 = 8 + 16;

/// An error unless a header's `width` × `height` is within the decoding limits.
fn check_decode_size(path: &Path, width: u32, height: u32) -> Result<(), ImageIoError> {
    let pixels = u64::from(width) * u64::from(height);
    if pixels > MAX_DECODE_PIXELS {
        return Err(io_error(
            path,
            format!(
                "the header says {width}x{height} ({:.1} M pixels), more than the {:.1} M pixels \
                 vkshade decodes",
                pixels as f64 / 1e6,
                MAX_DECODE_PIXELS as f64 / 1e6
            ),
        ));
    }
    let needed = pixels * DECODE_BYTES_PER_PIXEL;
    if let Some(available) = crate::host::available_memory().filter(|&a| needed > a) {
        return Err(io_error(
            path,
            format!(
                "{width}x{height} needs {} MiB to decode, and the host has {} MiB available",
                crate::host::mib(needed),
                crate::host::mib(available)
            ),
        ));
    }
    Ok(())
}

/// Opens `path` for reading if it is a regular file (not a folder, a FIFO or a device).
fn open_regular(path: &Path) -> Result<File, ImageIoError> {
    let file = File::open(path).map_err(|e| io_error(path, e))?;
    let metadata = file.metadata().map_err(|e| io_error(path, e))?;
    if !metadata.is_file() {
        return Err(io_error(path, "not a regular file"));
    }
    Ok(file)
}

/// An image read by [`read_any`]: its pixels as floats, and what they mean.
#[derive(Clone, Debug, PartialEq)]
pub struct AnyImage {
    /// RGBA, row 0 at the top; grey is spread over R, G and B, and alpha is 1 where the file has
    /// none.
    pub image: FloatImage,
    /// [`Units::Linear`] for float files (OpenEXR, Radiance HDR, float TIFF), else
    /// [`Units::SrgbEncoded`]: the stored values scaled to [0, 1] (8-bit / 255, 16-bit / 65535).
    pub units: Units,
    /// The file's format, as a word ("PNG", "OpenEXR", …).
    pub format: &'static str,
}

/// Reads an image in any format other renderers write and CI users meet — PNG of every bit depth
/// and colour type, JPEG, TIFF, WebP, Radiance HDR, OpenEXR — told apart by their content, not
/// their names. The header's size is checked against [`MAX_DECODE_PIXELS`] before decoding.
pub fn read_any(path: &Path) -> Result<AnyImage, ImageIoError> {
    use image::ImageFormat;
    let file = open_regular(path)?;
    let reader = image::ImageReader::new(BufReader::new(file))
        .with_guessed_format()
        .map_err(|e| io_error(path, e))?;
    let format = match reader.format() {
        Some(ImageFormat::Png) => "PNG",
        Some(ImageFormat::Jpeg) => "JPEG",
        Some(ImageFormat::Tiff) => "TIFF",
        Some(ImageFormat::WebP) => "WebP",
        Some(ImageFormat::Hdr) => "Radiance HDR",
        Some(ImageFormat::OpenExr) => "OpenEXR",
        _ => {
            return Err(io_error(
                path,
                "not an image vkshade reads (PNG, JPEG, TIFF, WebP, Radiance HDR or OpenEXR)",
            ));
        }
    };
    let mut limits = image::Limits::no_limits();
    // The decoded image and its float copy, with room for the decoder's own buffers.
    limits.max_alloc = Some(MAX_DECODE_PIXELS * DECODE_BYTES_PER_PIXEL);
    let mut decoder = reader.into_decoder().map_err(|e| io_error(path, e))?;
    let (width, height) = image::ImageDecoder::dimensions(&decoder);
    check_decode_size(path, width, height)?;
    image::ImageDecoder::set_limits(&mut decoder, limits).map_err(|e| io_error(path, e))?;
    let decoded = image::DynamicImage::from_decoder(decoder).map_err(|e| io_error(path, e))?;
    let units = match decoded.color() {
        image::ColorType::Rgb32F | image::ColorType::Rgba32F => Units::Linear,
        _ => Units::SrgbEncoded,
    };
    let rgba = decoded.into_rgba32f();
    Ok(AnyImage {
        image: FloatImage {
            width,
            height,
            pixels: rgba
                .pixels()
                .map(|p| [p.0[0], p.0[1], p.0[2], p.0[3]])
                .collect(),
        },
        units,
        format,
    })
}

/// Reads an 8-bit RGB or RGBA PNG.
pub fn read_png(path: &Path) -> Result<Srgb8Image, ImageIoError> {
    let file = open_regular(path)?;
    let mut decoder = png::Decoder::new(BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().map_err(|e| io_error(path, e))?;
    check_decode_size(path, reader.info().width, reader.info().height)?;
    let mut data = vec![
        0;
        reader
            .output_buffer_size()
            .ok_or_else(|| io_error(path, "image too large"))?
    ];
    let info = reader
        .next_frame(&mut data)
        .map_err(|e| io_error(path, e))?;
    let data = &data[..info.buffer_size()];
    let pixels = match info.color_type {
        png::ColorType::Rgb => data
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2], 255])
            .collect(),
        png::ColorType::Rgba => data
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect(),
        png::ColorType::Grayscale => data.iter().map(|&g| [g, g, g, 255]).collect(),
        png::ColorType::GrayscaleAlpha => data
            .chunks_exact(2)
            .map(|c| [c[0], c[0], c[0], c[1]])
            .collect(),
        other => {
            return Err(io_error(
                path,
                format!("unsupported PNG colour type {other:?}"),
            ));
        }
    };
    Ok(Srgb8Image {
        width: info.width,
        height: info.height,
        pixels,
    })
}

/// Reads the first RGBA layer of an OpenEXR file as float32 (alpha 1 where there is none).
pub fn read_exr(path: &Path) -> Result<FloatImage, ImageIoError> {
    use exr::prelude::*;
    let header =
        exr::meta::MetaData::read_from_buffered(BufReader::new(open_regular(path)?), false)
            .map_err(|e| io_error(path, e))?;
    for layer in &header.headers {
        let size = layer.layer_size;
        check_decode_size(path, size.width() as u32, size.height() as u32)?;
    }
    let image = read_first_rgba_layer_from_file(
        path,
        |resolution, _| FloatImage {
            width: resolution.width() as u32,
            height: resolution.height() as u32,
            pixels: vec![[0.0; 4]; resolution.width() * resolution.height()],
        },
        |image: &mut FloatImage, position, (r, g, b, a): (f32, f32, f32, f32)| {
            let index = position.y() * image.width as usize + position.x();
            image.pixels[index] = [r, g, b, a];
        },
    )
    .map_err(|e| io_error(path, e))?;
    Ok(image.layer_data.channel_data.pixels)
}
