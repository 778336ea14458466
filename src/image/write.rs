//! Writing images and reports. Every write is atomic: the file goes to a temporary beside its
//! target, named after it (`.frame_0042.png.<pid>-<random>.vkshade-tmp`), renamed over the
//! target only once it is complete; a temporary a killed process left is removed the next time
//! its target is written. Several files go all or nothing ([`write_images`]). The temporaries
//! being written are listed ([`remove_temporaries`]), so that a process told to end at once (a
//! second Ctrl-C) can remove them first.
//!
//! An output that exists and is not a regular file is never replaced: a character device
//! (`/dev/null`, a terminal) or a FIFO or pipe (`/dev/stdout` into a pipe) is written into
//! directly, as a shell redirection would (no temporary, nothing to rename; a FIFO that no process
//! reads is refused rather than waited for); a directory, a block device or a socket is refused.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::{FloatImage, ImageIoError, Srgb8Image, io_error};

/// The suffix of vkshade's temporary files.
pub const TEMP_SUFFIX: &str = ".vkshade-tmp";

/// A file being written: a temporary beside its target, renamed over it by [`Pending::commit`]
/// (and removed if dropped before); or, for a target that is a device or a FIFO, the target
/// itself.
struct Pending {
    sink: Sink,
    target: PathBuf,
    /// Keeps the temporary in [`live`] while it exists (none for a device or a FIFO).
    _listed: Option<Listed>,
}

/// The temporaries this process is writing now.
fn live() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    static LIVE: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());
    // A panic elsewhere while the list was held leaves it as valid as before.
    LIVE.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// A temporary's place in [`live`], given up when it is renamed or removed.
struct Listed(PathBuf);

impl Drop for Listed {
    fn drop(&mut self) {
        let mut live = live();
        if let Some(at) = live.iter().position(|p| *p == self.0) {
            live.swap_remove(at);
        }
    }
}

/// Removes every temporary this process is writing now, and keeps the list held so that no other
/// is created until the returned guard is dropped: for a process that is about to end without
/// unwinding (`_exit` after a second signal), which then never drops it. A temporary renamed
/// over its target in the meantime is complete, and stays.
pub fn remove_temporaries() -> impl Drop {
    let live = live();
    for path in live.iter() {
        let _ = std::fs::remove_file(path);
    }
    live
}

enum Sink {
    Temporary(tempfile::NamedTempFile),
    /// A character device or a FIFO, opened for writing.
    Stream(File),
}

impl Sink {
    fn file(&self) -> &File {
        match self {
            Sink::Temporary(t) => t.as_file(),
            Sink::Stream(f) => f,
        }
    }

    fn file_mut(&mut self) -> &mut File {
        match self {
            Sink::Temporary(t) => t.as_file_mut(),
            Sink::Stream(f) => f,
        }
    }
}

/// What is at `path` now, when it is something an output may not replace: `Ok(Some(file))` for a
/// character device or a FIFO (opened for writing: written into), an error for a directory, a
/// block device or a socket; `Ok(None)` for a regular file or nothing.
fn existing_stream(path: &Path) -> Result<Option<File>, ImageIoError> {
    // Following links: /dev/stdout is one.
    let Ok(metadata) = std::fs::metadata(path) else {
        return Ok(None);
    };
    let kind = metadata.file_type();
    if kind.is_file() {
        return Ok(None);
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_fifo() {
            // A FIFO with no reader would block `open` for ever: a non-blocking open fails at
            // once then (ENXIO). With a reader there, the file is opened again, blocking, so
            // that writes wait for the reader instead of failing when the pipe is full. The
            // probe stays open until that open has returned: were it closed first, the reader
            // would see a moment with no writer, which is its end of file, and go, and the
            // blocking open would then wait for a reader for ever.
            use std::os::unix::fs::OpenOptionsExt;
            let probe = std::fs::OpenOptions::new()
                .write(true)
                .custom_flags(libc::O_NONBLOCK)
                .open(path)
                .map_err(|e| {
                    if e.raw_os_error() == Some(libc::ENXIO) {
                        io_error(path, "is a FIFO that no process reads")
                    } else {
                        io_error(path, e)
                    }
                })?;
            let file = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(|e| io_error(path, e))?;
            drop(probe);
            return Ok(Some(file));
        }
        if kind.is_char_device() {
            let file = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(|e| io_error(path, e))?;
            return Ok(Some(file));
        }
    }
    let what = if kind.is_dir() {
        "a directory"
    } else {
        "not a regular file, a character device or a FIFO"
    };
    Err(io_error(
        path,
        format!("is {what}; an output is written to a regular file (or into a device or a FIFO)"),
    ))
}

/// The folder a file at `path` is written in.
fn folder(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Whether the process `pid` is gone (Linux: no `/proc/<pid>`); false where that cannot be told.
fn process_gone(pid: u32) -> bool {
    cfg!(target_os = "linux")
        && Path::new("/proc/self").exists()
        && !Path::new(&format!("/proc/{pid}")).exists()
}

/// Removes the temporaries of `target` that processes which no longer run left behind.
fn remove_stale_temporaries(dir: &Path, name: &str) {
    let prefix = format!(".{name}.");
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(file) = file.to_str() else { continue };
        let Some(rest) = file
            .strip_prefix(&prefix)
            .and_then(|r| r.strip_suffix(TEMP_SUFFIX))
        else {
            continue;
        };
        let pid = rest.split('-').next().and_then(|p| p.parse::<u32>().ok());
        if pid.is_some_and(process_gone) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

impl Pending {
    fn begin(path: &Path) -> Result<Pending, ImageIoError> {
        if let Some(file) = existing_stream(path)? {
            return Ok(Pending {
                sink: Sink::Stream(file),
                target: path.to_path_buf(),
                _listed: None,
            });
        }
        let dir = folder(path);
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "output".into());
        remove_stale_temporaries(dir, &name);
        // Listed as it is created, so that [`remove_temporaries`] cannot miss it.
        let mut live = live();
        let temp = tempfile::Builder::new()
            .prefix(&format!(".{name}.{}-", std::process::id()))
            .suffix(TEMP_SUFFIX)
            .rand_bytes(6)
            .tempfile_in(dir)
            .map_err(|e| {
                io_error(
                    path,
                    format!("cannot create a file in {}: {e}", dir.display()),
                )
            })?;
        live.push(temp.path().to_path_buf());
        drop(live);
        Ok(Pending {
            _listed: Some(Listed(temp.path().to_path_buf())),
            sink: Sink::Temporary(temp),
            target: path.to_path_buf(),
        })
    }

    /// Writes through `write` and flushes to the disk.
    fn fill(
        &mut self,
        write: impl FnOnce(&mut File) -> Result<(), String>,
    ) -> Result<(), ImageIoError> {
        write(self.sink.file_mut()).map_err(|e| io_error(&self.target, e))?;
        self.seal()
    }

    /// Flushes what was written to the disk and gives the file its final mode.
    fn seal(&mut self) -> Result<(), ImageIoError> {
        let path = &self.target;
        let Sink::Temporary(temp) = &mut self.sink else {
            return Ok(()); // A device or a FIFO: nothing to sync or to give a mode.
        };
        temp.as_file_mut()
            .sync_all()
            .map_err(|e| io_error(path, e))?;
        // Temporary files are private (0600); an image is an ordinary file, so it keeps the mode
        // of the file it replaces, or gets 0644.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(path).map_or(0o644, |m| m.permissions().mode());
            temp.as_file()
                .set_permissions(std::fs::Permissions::from_mode(mode))
                .map_err(|e| io_error(path, e))?;
        }
        Ok(())
    }

    /// Renames the temporary over the target (a device or a FIFO has had its bytes).
    fn commit(self) -> Result<(), ImageIoError> {
        let target = self.target;
        if let Sink::Temporary(temp) = self.sink {
            temp.persist(&target)
                .map_err(|e| io_error(&target, e.error))?;
        }
        Ok(())
    }
}

/// Writes through `write` into a temporary file beside `path`, then renames it to `path`.
fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut File) -> Result<(), String>,
) -> Result<(), ImageIoError> {
    let mut pending = Pending::begin(path)?;
    pending.fill(write)?;
    pending.commit()
}

/// A PNG written band by band as a tiled render produces its rows (8-bit RGBA), so that host
/// memory holds one band, not the image; atomic like every write ([`PngStream::finish`] renames).
pub struct PngStream {
    writer: png::StreamWriter<'static, File>,
    pending: Pending,
    width: u32,
}

impl PngStream {
    /// Starts `path`: a `width` × `height` PNG with `text` chunks.
    pub fn begin(
        path: &Path,
        width: u32,
        height: u32,
        text: &[(&str, String)],
        compression: PngCompression,
    ) -> Result<PngStream, ImageIoError> {
        let pending = Pending::begin(path)?;
        let file = pending
            .sink
            .file()
            .try_clone()
            .map_err(|e| io_error(path, e))?;
        let mut encoder = png::Encoder::new(file, width, height);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_compression(png_compression(compression));
        encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        for (key, value) in text {
            encoder
                .add_text_chunk(key.to_string(), value.clone())
                .map_err(|e| io_error(path, e))?;
        }
        let writer = encoder
            .write_header()
            .and_then(|w| w.into_stream_writer())
            .map_err(|e| io_error(path, e))?;
        Ok(PngStream {
            writer,
            pending,
            width,
        })
    }

    /// Appends whole rows (a multiple of the width of pixels), top to bottom.
    pub fn write_rows(&mut self, pixels: &[[u8; 4]]) -> Result<(), ImageIoError> {
        debug_assert!(pixels.len().is_multiple_of(self.width as usize));
        self.writer
            .write_all(bytemuck::cast_slice(pixels))
            .map_err(|e| io_error(&self.pending.target, e))
    }

    /// Ends the PNG and renames it over its target (every row must have been written).
    pub fn finish(mut self) -> Result<(), ImageIoError> {
        self.writer
            .finish()
            .map_err(|e| io_error(&self.pending.target, e))?;
        self.pending.seal()?;
        self.pending.commit()
    }
}

/// The bytes `image` takes as the image data of an RGBA PNG as [`PngStream`] writes it (for an
/// estimate of a streamed image's size from some of its tiles): encoded, counted, not kept.
pub fn rgba_png_size(image: &Srgb8Image, compression: PngCompression) -> Result<u64, String> {
    /// Counts what is written.
    struct Count(u64);
    impl Write for Count {
        fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
            self.0 += bytes.len() as u64;
            Ok(bytes.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let mut count = Count(0);
    let mut encoder = png::Encoder::new(&mut count, image.width, image.height);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_compression(png_compression(compression));
    let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
    writer
        .write_image_data(bytemuck::cast_slice(&image.pixels))
        .map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())?;
    Ok(count.0)
}

fn png_compression(compression: PngCompression) -> png::Compression {
    match compression {
        PngCompression::Fast => png::Compression::Fast,
        PngCompression::Default => png::Compression::Balanced,
        PngCompression::Best => png::Compression::High,
    }
}

/// One image for [`write_images`].
pub enum Encoded<'a> {
    /// An 8-bit sRGB PNG with its text chunks.
    Png {
        image: &'a Srgb8Image,
        text: &'a [(&'a str, String)],
        compression: PngCompression,
    },
    /// A linear float EXR.
    Exr(&'a FloatImage),
}

/// Writes every image, all or nothing: each into its temporary first, and only when all are
/// complete are they renamed over their targets. A failure (a full disk, say) leaves no new
/// file and no temporary.
pub fn write_images(outputs: &[(&Path, Encoded)]) -> Result<(), ImageIoError> {
    let mut pending = Vec::with_capacity(outputs.len());
    for (path, image) in outputs {
        let mut file = Pending::begin(path)?;
        file.fill(|f| match image {
            Encoded::Png {
                image,
                text,
                compression,
            } => encode_png(f, image, text, *compression),
            Encoded::Exr(image) => encode_exr(f, image),
        })?;
        pending.push(file);
    }
    for file in pending {
        file.commit()?;
    }
    Ok(())
}

/// How hard the PNG encoder works: `Fast` is several times quicker than `Default` for files a few
/// percent larger, `Best` is slowest and smallest.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum PngCompression {
    /// Several times faster than default, files a few percent larger.
    Fast,
    #[default]
    Default,
    /// Slowest, smallest.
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
    write_atomically(path, |file| encode_png(file, image, text, compression))
}

/// `image` as the bytes of an 8-bit sRGB PNG (as [`write_png_with`] writes it, without text
/// chunks), for a reply that is not a file.
pub fn png_bytes(image: &Srgb8Image, compression: PngCompression) -> Result<Vec<u8>, String> {
    png_bytes_with(image, &[], compression)
}

/// [`png_bytes`] with `text` chunks: the bytes [`write_png_with`] writes (`render -o -`).
pub fn png_bytes_with(
    image: &Srgb8Image,
    text: &[(&str, String)],
    compression: PngCompression,
) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    encode_png(&mut out, image, text, compression)?;
    Ok(out)
}

/// Encodes `image` as an 8-bit sRGB PNG into `file` (RGB, alpha dropped when it is opaque
/// everywhere) with `text` key/value pairs as tEXt chunks.
fn encode_png(
    file: impl std::io::Write,
    image: &Srgb8Image,
    text: &[(&str, String)],
    compression: PngCompression,
) -> Result<(), String> {
    let opaque = image.pixels.iter().all(|p| p[3] == 255);
    // Unbuffered: the encoder writes whole chunks, and a failed write (a full disk) is an error
    // here rather than lost in a buffer's drop.
    let mut encoder = png::Encoder::new(file, image.width, image.height);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png_compression(compression));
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
}

/// Writes a linear float32 RGBA OpenEXR file (lossless ZIP compression, no tone mapping).
pub fn write_exr(path: &Path, image: &FloatImage) -> Result<(), ImageIoError> {
    write_atomically(path, |file| encode_exr(file, image))
}

/// Encodes `image` as a linear float32 RGBA OpenEXR file into `file` (lossless ZIP).
fn encode_exr(file: &mut File, image: &FloatImage) -> Result<(), String> {
    use exr::prelude::*;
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
}
