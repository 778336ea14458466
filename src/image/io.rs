//! PNG and EXR files. Writes are atomic: the image goes to a temporary file in the same folder,
//! which is renamed over the target only once it is complete.

use std::fs::File;
use std::io::{BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

use super::{FloatImage, Srgb8Image};

#[derive(Debug, thiserror::Error)]
pub enum ImageIoError {
    #[error("{}: {message}", path.display())]
    Io { path: PathBuf, message: String },
}

fn io_error(path: &Path, e: impl std::fmt::Display) -> ImageIoError {
    ImageIoError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Writes through `write` into a temporary file beside `path`, then renames it to `path`.
fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut File) -> Result<(), String>,
) -> Result<(), ImageIoError> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut temp = tempfile::Builder::new()
        .prefix(".vkshade-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| {
            io_error(
                path,
                format!("cannot create a file in {}: {e}", dir.display()),
            )
        })?;
    write(temp.as_file_mut()).map_err(|e| io_error(path, e))?;
    temp.as_file_mut()
        .sync_all()
        .map_err(|e| io_error(path, e))?;
    // Temporary files are private (0600); an image is an ordinary file, so it keeps the mode of
    // the file it replaces, or gets 0644.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(path).map_or(0o644, |m| m.permissions().mode());
        temp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(mode))
            .map_err(|e| io_error(path, e))?;
    }
    temp.persist(path).map_err(|e| io_error(path, e.error))?;
    Ok(())
}

/// How hard the PNG encoder works: `Fast` is several times quicker than `Default` for files a few
/// percent larger, `Best` is slowest and smallest.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PngCompression {
    Fast,
    #[default]
    Default,
    Best,
}

/// Writes `bytes` to `path` atomically (a text report, say).
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), ImageIoError> {
    write_atomically(path, |file| {
        file.write_all(bytes).map_err(|e| e.to_string())
    })
}

/// Writes an 8-bit sRGB PNG (RGB, alpha dropped when it is opaque everywhere) with `text`
/// key/value pairs as tEXt chunks, default compression.
pub fn write_png(
    path: &Path,
    image: &Srgb8Image,
    text: &[(&str, String)],
) -> Result<(), ImageIoError> {
    write_png_with(path, image, text, PngCompression::Default)
}

/// [`write_png`] with a choice of compression.
pub fn write_png_with(
    path: &Path,
    image: &Srgb8Image,
    text: &[(&str, String)],
    compression: PngCompression,
) -> Result<(), ImageIoError> {
    write_atomically(path, |file| {
        let opaque = image.pixels.iter().all(|p| p[3] == 255);
        let mut encoder = png::Encoder::new(BufWriter::new(file), image.width, image.height);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(match compression {
            PngCompression::Fast => png::Compression::Fast,
            PngCompression::Default => png::Compression::Balanced,
            PngCompression::Best => png::Compression::High,
        });
        encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        if opaque {
            encoder.set_color(png::ColorType::Rgb);
        } else {
            encoder.set_color(png::ColorType::Rgba);
        }
        for (key, value) in text {
            encoder
                .add_text_chunk(key.to_string(), value.clone())
                .map_err(|e| e.to_string())?;
        }
        let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
        let data: Vec<u8> = if opaque {
            image
                .pixels
                .iter()
                .flat_map(|p| [p[0], p[1], p[2]])
                .collect()
        } else {
            image.pixels.iter().flatten().copied().collect()
        };
        writer.write_image_data(&data).map_err(|e| e.to_string())?;
        writer.finish().map_err(|e| e.to_string())
    })
}

/// Reads an 8-bit RGB or RGBA PNG.
pub fn read_png(path: &Path) -> Result<Srgb8Image, ImageIoError> {
    let file = File::open(path).map_err(|e| io_error(path, e))?;
    let mut decoder = png::Decoder::new(BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().map_err(|e| io_error(path, e))?;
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

/// Writes a linear float32 RGBA OpenEXR file (lossless ZIP compression, no tone mapping).
pub fn write_exr(path: &Path, image: &FloatImage) -> Result<(), ImageIoError> {
    use exr::prelude::*;
    write_atomically(path, |file| {
        let width = image.width as usize;
        let channels = SpecificChannels::rgba(|Vec2(x, y): Vec2<usize>| {
            let p = image.pixels[y * width + x];
            (p[0], p[1], p[2], p[3])
        });
        let layer = Layer::new(
            (width, image.height as usize),
            LayerAttributes::named("rgba"),
            Encoding::SMALL_LOSSLESS,
            channels,
        );
        let mut writer = BufWriter::new(file);
        exr::prelude::Image::from_layer(layer)
            .write()
            .to_buffered(&mut writer)
            .map_err(|e| e.to_string())?;
        writer.flush().map_err(|e| e.to_string())
    })
}

/// Reads the first RGBA layer of an OpenEXR file as float32 (alpha 1 where there is none).
pub fn read_exr(path: &Path) -> Result<FloatImage, ImageIoError> {
    use exr::prelude::*;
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
