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
/// … and only when the host has the memory decoding takes ([`ImageHeader::decode_bytes`]; for
/// [`read_png`] and [`read_exr`], this many bytes a pixel: the decoder's buffer and the copy).
pub const DECODE_BYTES_PER_PIXEL: u64 = 8 + 16;

/// An error unless a header's `width` × `height` is within [`MAX_DECODE_PIXELS`].
fn check_pixel_count(path: &Path, width: u32, height: u32) -> Result<(), ImageIoError> {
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
    Ok(())
}

/// An error unless the host has `needed` bytes available ([`crate::host::available_memory`])
/// to decode a `width` × `height` image.
fn check_decode_memory(
    path: &Path,
    width: u32,
    height: u32,
    needed: u64,
) -> Result<(), ImageIoError> {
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

/// An error unless a header's `width` × `height` is within the decoding limits (the pixel count,
/// and [`DECODE_BYTES_PER_PIXEL`] a pixel of the host's memory).
fn check_decode_size(path: &Path, width: u32, height: u32) -> Result<(), ImageIoError> {
    check_pixel_count(path, width, height)?;
    let needed = u64::from(width) * u64::from(height) * DECODE_BYTES_PER_PIXEL;
    check_decode_memory(path, width, height, needed)
}

/// Opens `path` for reading through the one bounded reader ([`crate::files::open`]): a regular
/// file (checked on the open handle, never blocking on a FIFO or a device) of at most
/// [`crate::files::IMAGE`] bytes.
fn open_regular(path: &Path) -> Result<File, ImageIoError> {
    crate::files::open(path, crate::files::IMAGE)
        .map(|(file, _)| file)
        .map_err(|e| io_error(path, e))
}

/// The pixels of an image file, in the compact form that holds them exactly.
#[derive(Clone, Debug, PartialEq)]
pub enum Decoded {
    /// 8-bit files (PNG, JPEG, WebP, 8-bit TIFF): the encoded values as they are.
    Srgb8(Srgb8Image),
    /// 16-bit files (values / 65535) and float files (linear).
    Float(FloatImage),
}

impl Decoded {
    pub fn width(&self) -> u32 {
        match self {
            Decoded::Srgb8(i) => i.width,
            Decoded::Float(i) => i.width,
        }
    }

    pub fn height(&self) -> u32 {
        match self {
            Decoded::Srgb8(i) => i.height,
            Decoded::Float(i) => i.height,
        }
    }

    /// The pixels as floats (8-bit values / 255).
    pub fn into_float(self) -> FloatImage {
        match self {
            Decoded::Srgb8(i) => i.to_unit_float(),
            Decoded::Float(i) => i,
        }
    }
}

/// An image file read by [`read_image`]: its pixels, what they mean, and its format.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct ImageFile {
    pub pixels: Decoded,
    /// [`Units::Linear`] for float files (OpenEXR, Radiance HDR, float TIFF), else
    /// [`Units::SrgbEncoded`]: the stored values scaled to [0, 1] (8-bit / 255, 16-bit / 65535).
    pub units: Units,
    /// The file's format, as a word ("PNG", "OpenEXR", …).
    pub format: &'static str,
}

/// An image file whose header has been read and checked, not yet decoded ([`ImageHeader::open`]):
/// its size and the memory decoding it takes are known before anything large is allocated.
pub struct ImageHeader {
    path: std::path::PathBuf,
    /// The open file, and what its header says.
    file: File,
    found: image::ImageFormat,
    color: image::ColorType,
    format: &'static str,
    pub width: u32,
    pub height: u32,
}

/// The end of a JPEG's marker structure: whether its end-of-image marker comes before the file
/// ends (a file cut short decodes with its missing rows made up, so it is refused instead).
/// Walks the segments from the start (each header segment's length skips its bytes, which may
/// hold anything: EXIF thumbnails are JPEGs themselves) and the entropy-coded data after each
/// start of scan (where 0xFF is followed by 0 or a restart marker); data after the end-of-image
/// marker is ignored.
/// Reads a segment's two length bytes and skips the bytes they count (the length includes
/// itself); false when the file ends first.
fn skip_segment(next: &mut impl FnMut() -> std::io::Result<Option<u8>>) -> std::io::Result<bool> {
    let (Some(hi), Some(lo)) = (next()?, next()?) else {
        return Ok(false);
    };
    let length = usize::from(hi) << 8 | usize::from(lo);
    for _ in 0..length.saturating_sub(2) {
        if next()?.is_none() {
            return Ok(false);
        }
    }
    Ok(true)
}

fn jpeg_is_complete(file: &File) -> std::io::Result<bool> {
    use std::io::{Read, Seek};
    let mut reader = BufReader::new(file);
    reader.seek(std::io::SeekFrom::Start(0))?;
    let mut bytes = reader.bytes();
    let mut next = move || bytes.next().transpose();
    if (next()?, next()?) != (Some(0xFF), Some(0xD8)) {
        return Ok(false);
    }
    loop {
        // A marker: 0xFF (any number of fill bytes), then its code.
        let Some(mut byte) = next()? else {
            return Ok(false);
        };
        // Stray bytes between segments, which decoders skip.
        while byte != 0xFF {
            let Some(b) = next()? else { return Ok(false) };
            byte = b;
        }
        while byte == 0xFF {
            let Some(b) = next()? else { return Ok(false) };
            byte = b;
        }
        match byte {
            0xD9 => return Ok(true),
            // Markers without a length: TEM, restarts.
            0x01 | 0xD0..=0xD7 => continue,
            _ => {}
        }
        if !skip_segment(&mut next)? {
            return Ok(false);
        }
        if byte != 0xDA {
            continue;
        }
        // Entropy-coded data up to the next marker that is not stuffing or a restart.
        loop {
            let Some(b) = next()? else { return Ok(false) };
            if b != 0xFF {
                continue;
            }
            let mut code = 0xFF;
            while code == 0xFF {
                let Some(c) = next()? else { return Ok(false) };
                code = c;
            }
            match code {
                0x00 | 0xD0..=0xD7 => continue,
                0xD9 => return Ok(true),
                _ => {
                    // Another segment (a progressive JPEG's next table or scan): its length.
                    if !skip_segment(&mut next)? {
                        return Ok(false);
                    }
                    if code != 0xDA {
                        // Back to the segment loop: the next byte starts a marker.
                        break;
                    }
                }
            }
        }
    }
}

/// The windows of every layer of an OpenEXR file, checked against the decoding limits: the data
/// window is what is decoded (a 1 × 1 display window can hide a huge one), the display window
/// what the image crate allocates.
fn check_exr_windows(path: &Path, file: &File) -> Result<(), ImageIoError> {
    use std::io::Seek;
    let mut reader = BufReader::new(file);
    reader
        .seek(std::io::SeekFrom::Start(0))
        .map_err(|e| io_error(path, e))?;
    let meta =
        exr::meta::MetaData::read_from_buffered(reader, false).map_err(|e| io_error(path, e))?;
    for layer in &meta.headers {
        let too_big = |w: usize| u32::try_from(w).unwrap_or(u32::MAX);
        let data = layer.layer_size;
        check_pixel_count(path, too_big(data.width()), too_big(data.height()))
            .map_err(|e| io_error(path, format!("the data window: {}", message(e))))?;
        let display = layer.shared_attributes.display_window.size;
        check_pixel_count(path, too_big(display.width()), too_big(display.height()))
            .map_err(|e| io_error(path, format!("the display window: {}", message(e))))?;
    }
    Ok(())
}

/// The message of `error` without the path in front.
fn message(error: ImageIoError) -> String {
    let ImageIoError::Io { message, .. } = error;
    message
}

/// Bytes a pixel the decoder's own buffer takes for `color`.
fn native_bytes(color: image::ColorType) -> u64 {
    u64::from(color.bytes_per_pixel())
}

impl ImageHeader {
    /// Opens `path` (a regular file, through [`crate::files`]), tells its format by its content
    /// and reads its header, checking the size against [`MAX_DECODE_PIXELS`] (and, for OpenEXR,
    /// every layer's data and display window) — before anything is decoded.
    pub fn open(path: &Path) -> Result<ImageHeader, ImageIoError> {
        use image::ImageFormat;
        let file = open_regular(path)?;
        let mut buffered = BufReader::new(file);
        let reader = image::ImageReader::new(&mut buffered)
            .with_guessed_format()
            .map_err(|e| io_error(path, e))?;
        let found = reader.format();
        drop(reader);
        let format = match found {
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
        let file = buffered.into_inner();
        if format == "OpenEXR" {
            check_exr_windows(path, &file)?;
        }
        if format == "JPEG" && !jpeg_is_complete(&file).map_err(|e| io_error(path, e))? {
            return Err(io_error(
                path,
                "the JPEG is cut short (it ends before its end-of-image marker)",
            ));
        }
        let found = found.unwrap_or(ImageFormat::Png);
        let (decoder, file) = Self::decoder(path, file, found)?;
        let (width, height) = image::ImageDecoder::dimensions(&decoder);
        let color = image::ImageDecoder::color_type(&decoder);
        drop(decoder);
        check_pixel_count(path, width, height)?;
        Ok(ImageHeader {
            path: path.to_path_buf(),
            file,
            found,
            color,
            format,
            width,
            height,
        })
    }

    /// A decoder of `file` from its start, with the allocation limit set (and a second handle
    /// on the file).
    fn decoder(
        path: &Path,
        file: File,
        format: image::ImageFormat,
    ) -> Result<(impl image::ImageDecoder, File), ImageIoError> {
        use std::io::Seek;
        let again = file.try_clone().map_err(|e| io_error(path, e))?;
        let mut buffered = BufReader::new(file);
        buffered
            .seek(std::io::SeekFrom::Start(0))
            .map_err(|e| io_error(path, e))?;
        let mut reader = image::ImageReader::new(buffered);
        reader.set_format(format);
        let mut limits = image::Limits::no_limits();
        // The decoded image and its float copy, with room for the decoder's own buffers.
        limits.max_alloc = Some(MAX_DECODE_PIXELS * DECODE_BYTES_PER_PIXEL);
        let mut decoder = reader.into_decoder().map_err(|e| io_error(path, e))?;
        image::ImageDecoder::set_limits(&mut decoder, limits).map_err(|e| io_error(path, e))?;
        Ok((decoder, again))
    }

    /// The file's format, as a word ("PNG", "OpenEXR", …).
    pub fn format(&self) -> &'static str {
        self.format
    }

    /// Whether the file holds 8-bit values (decoded as an [`Srgb8Image`]).
    pub fn is_eight_bit(&self) -> bool {
        native_bytes(self.color) <= 4
            && !matches!(self.color, image::ColorType::L16 | image::ColorType::La16)
    }

    /// The most bytes decoding takes at once: the decoder's buffer and the compact copy
    /// ([`Decoded`]: 4 bytes a pixel for 8-bit files, 16 for the others) when one is needed.
    pub fn decode_bytes(&self) -> u64 {
        let pixels = u64::from(self.width) * u64::from(self.height);
        let color = self.color;
        let native = native_bytes(color);
        let kept = self.kept_bytes_per_pixel();
        let moved = matches!(color, image::ColorType::Rgba8 | image::ColorType::Rgba32F);
        pixels * if moved { kept } else { native + kept }
    }

    /// The bytes a pixel of the decoded image keeps.
    pub fn kept_bytes_per_pixel(&self) -> u64 {
        if self.is_eight_bit() { 4 } else { 16 }
    }

    /// Decodes the image (a truncated or corrupt file is an error).
    pub fn decode(self) -> Result<ImageFile, ImageIoError> {
        let eight_bit = self.is_eight_bit();
        let path = self.path;
        let (width, height) = (self.width, self.height);
        let (decoder, _) = Self::decoder(&path, self.file, self.found)?;
        let decoded = image::DynamicImage::from_decoder(decoder).map_err(|e| io_error(&path, e))?;
        let units = match decoded.color() {
            image::ColorType::Rgb32F | image::ColorType::Rgba32F => Units::Linear,
            _ => Units::SrgbEncoded,
        };
        let pixels = if eight_bit {
            let raw = decoded.into_rgba8().into_raw();
            Decoded::Srgb8(Srgb8Image {
                width,
                height,
                pixels: bytemuck::allocation::try_cast_vec(raw)
                    .unwrap_or_else(|(_, raw)| bytemuck::cast_slice(&raw).to_vec()),
            })
        } else {
            let raw = decoded.into_rgba32f().into_raw();
            Decoded::Float(FloatImage {
                width,
                height,
                pixels: bytemuck::allocation::try_cast_vec(raw)
                    .unwrap_or_else(|(_, raw)| bytemuck::cast_slice(&raw).to_vec()),
            })
        };
        Ok(ImageFile {
            pixels,
            units,
            format: self.format,
        })
    }
}

/// Reads an image in any format other renderers write and CI users meet — PNG of every bit depth
/// and colour type, JPEG, TIFF, WebP, Radiance HDR, OpenEXR — told apart by their content, not
/// their names, into the compact form that holds it ([`Decoded`]: 8-bit files as 8-bit). The
/// header's size is checked against [`MAX_DECODE_PIXELS`] and the host's memory before decoding;
/// a JPEG cut short is refused.
pub fn read_image(path: &Path) -> Result<ImageFile, ImageIoError> {
    let header = ImageHeader::open(path)?;
    check_decode_memory(path, header.width, header.height, header.decode_bytes())?;
    header.decode()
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

/// [`read_image`] with the pixels as floats (8-bit values / 255); the host's memory is checked
/// for the float copy too.
pub fn read_any(path: &Path) -> Result<AnyImage, ImageIoError> {
    let header = ImageHeader::open(path)?;
    let pixels = u64::from(header.width) * u64::from(header.height);
    let copy = if header.is_eight_bit() {
        16 * pixels
    } else {
        0
    };
    check_decode_memory(
        path,
        header.width,
        header.height,
        header.decode_bytes() + copy,
    )?;
    let file = header.decode()?;
    Ok(AnyImage {
        image: file.pixels.into_float(),
        units: file.units,
        format: file.format,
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
    use std::io::Seek;
    let file = open_regular(path)?;
    let header = exr::meta::MetaData::read_from_buffered(BufReader::new(&file), false)
        .map_err(|e| io_error(path, e))?;
    for layer in &header.headers {
        let size = layer.layer_size;
        let side = |v: usize| u32::try_from(v).unwrap_or(u32::MAX);
        check_decode_size(path, side(size.width()), side(size.height()))?;
    }
    let mut reader = BufReader::new(file);
    reader
        .seek(std::io::SeekFrom::Start(0))
        .map_err(|e| io_error(path, e))?;
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .rgba_channels(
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
        .first_valid_layer()
        .all_attributes()
        .from_buffered(reader)
        .map_err(|e| io_error(path, e))?;
    Ok(image.layer_data.channel_data.pixels)
}
