//! `vkshade diff`'s inputs and outputs as a hostile or careless user meets them (issue #31): a
//! FIFO or a device as an image, a JPEG cut short, an OpenEXR whose data window is huge behind a
//! 1 × 1 display window, outputs that are devices or FIFOs, `--quiet`, and memory in line with
//! what the comparison says it needs.
#![cfg(unix)]

mod common;

use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

use common::process::{Run, run};
use common::vkshade;
use vkshade::image::{Srgb8Image, write_png};

fn diff(args: &[&Path], extra: &[&str]) -> Run {
    let mut command = vkshade();
    command.arg("diff").args(args).args(extra);
    run(command, Duration::from_secs(300))
}

fn picture(size: u32, spot: bool) -> Srgb8Image {
    let mut pixels: Vec<[u8; 4]> = (0..size * size)
        .map(|i| {
            let (x, y) = (i % size, i / size);
            let v = ((x * 255) / size) as u8;
            [v, ((y * 255) / size) as u8, 255 - v, 255]
        })
        .collect();
    if spot {
        for y in size / 2..size / 2 + 4 {
            for x in size / 2..size / 2 + 4 {
                pixels[(y * size + x) as usize] = [255, 255, 255, 255];
            }
        }
    }
    Srgb8Image {
        width: size,
        height: size,
        pixels,
    }
}

fn png(dir: &Path, name: &str, image: &Srgb8Image) -> PathBuf {
    let path = dir.join(name);
    write_png(&path, image, &[]).unwrap();
    path
}

fn mkfifo(path: &Path) {
    let c = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
}

fn assert_unreadable(run: &Run, says: &str) {
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert_eq!(run.stderr.trim_end().lines().count(), 1, "{}", run.stderr);
    assert!(run.stderr.contains(says), "{says}: {}", run.stderr);
    assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
}

/// A FIFO blocked `diff` for ever (the file was opened before it was checked to be regular);
/// /dev/zero is a device, not an image.
#[test]
fn a_fifo_or_a_device_as_an_image_is_refused_without_blocking() {
    let dir = tempfile::tempdir().unwrap();
    let a = png(dir.path(), "a.png", &picture(16, false));
    let fifo = dir.path().join("pipe.png");
    mkfifo(&fifo);
    for (other, says) in [
        (fifo.as_path(), "is a FIFO (named pipe), not a regular file"),
        (
            Path::new("/dev/zero"),
            "is a character device, not a regular file",
        ),
    ] {
        let done = diff(&[&a, other], &[]);
        assert_unreadable(&done, says);
        assert!(done.took < Duration::from_secs(60), "it blocked");
        assert_unreadable(&diff(&[other, &a], &[]), says);
    }
}

/// A JPEG of `image` (quality 90).
fn jpeg(image: &Srgb8Image) -> Vec<u8> {
    let mut bytes = Vec::new();
    let rgb: Vec<u8> = image
        .pixels
        .iter()
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, 90)
        .encode(
            &rgb,
            image.width,
            image.height,
            image::ExtendedColorType::Rgb8,
        )
        .unwrap();
    bytes
}

/// A JPEG cut in half decoded with its missing rows made up, and two such files "matched";
/// it is unreadable, as a truncated PNG is. Bytes after the end-of-image marker (trailers some
/// cameras append) are no truncation.
#[test]
fn a_jpeg_cut_short_is_unreadable_and_one_with_a_trailer_reads() {
    let dir = tempfile::tempdir().unwrap();
    let whole = jpeg(&picture(64, false));
    let full = dir.path().join("full.jpg");
    std::fs::write(&full, &whole).unwrap();
    let half = dir.path().join("half.jpg");
    std::fs::write(&half, &whole[..whole.len() / 2]).unwrap();
    let other_half = dir.path().join("other_half.jpg");
    std::fs::write(&other_half, &jpeg(&picture(64, true))[..whole.len() / 2]).unwrap();
    let says = "the JPEG is cut short";
    assert_unreadable(&diff(&[&full, &half], &[]), says);
    assert_unreadable(&diff(&[&half, &other_half], &[]), says);
    // Cut just before the end-of-image marker.
    std::fs::write(&half, &whole[..whole.len() - 2]).unwrap();
    assert_unreadable(&diff(&[&full, &half], &[]), says);
    let mut trailer = whole.clone();
    trailer.extend_from_slice(b"\xff\xda trailing bytes \xff\xd8");
    let with_trailer = dir.path().join("trailer.jpg");
    std::fs::write(&with_trailer, &trailer).unwrap();
    let same = diff(&[&full, &with_trailer], &[]);
    assert_eq!(same.code, Some(0), "{}", same.stderr);
    assert!(vkshade::image::read_any(&half).is_err());
}

/// A 1 × 1 OpenEXR whose header's data window is patched to 100000 × 100000: the size check
/// looked at the display window (1 × 1) and the decoder allocated for the data window.
#[test]
fn an_exr_with_a_huge_data_window_behind_a_tiny_display_window_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let small = dir.path().join("small.exr");
    let one = vkshade::image::FloatImage {
        width: 1,
        height: 1,
        pixels: vec![[0.5, 0.5, 0.5, 1.0]],
    };
    vkshade::image::write_exr(&small, &one).unwrap();
    let mut bytes = std::fs::read(&small).unwrap();
    let name = b"dataWindow\0box2i\0";
    let at = bytes
        .windows(name.len())
        .position(|w| w == name)
        .expect("a dataWindow attribute")
        + name.len()
        + 4;
    // xMin, yMin, xMax, yMax.
    for (i, v) in [0i32, 0, 99_999, 99_999].into_iter().enumerate() {
        bytes[at + 4 * i..at + 4 * i + 4].copy_from_slice(&v.to_le_bytes());
    }
    let bomb = dir.path().join("bomb.exr");
    std::fs::write(&bomb, &bytes).unwrap();
    let done = diff(&[&small, &bomb], &[]);
    assert_unreadable(&done, "the data window");
    assert!(done.stderr.contains("100000x100000"), "{}", done.stderr);
    assert!(done.peak < 512 << 20, "{} bytes", done.peak);
    let read = vkshade::image::read_exr(&bomb).unwrap_err().to_string();
    assert!(read.contains("100000x100000"), "{read}");
}

/// `--quiet` prints nothing but errors; the exit code still tells the verdict.
#[test]
fn quiet_diff_prints_nothing_and_exits_with_the_verdict() {
    let dir = tempfile::tempdir().unwrap();
    let a = png(dir.path(), "a.png", &picture(32, false));
    let b = png(dir.path(), "b.png", &picture(32, true));
    for (other, code) in [(&a, 0), (&b, 1)] {
        let done = diff(&[&a, other], &["--quiet"]);
        assert_eq!(done.code, Some(code), "{}", done.stderr);
        assert_eq!((done.stdout.as_str(), done.stderr.as_str()), ("", ""));
        let loud = diff(&[&a, other], &[]);
        assert_eq!(loud.code, Some(code));
        assert!(!loud.stdout.is_empty());
    }
    let missing = dir.path().join("missing.png");
    let done = diff(&[&a, &missing], &["-q"]);
    assert_unreadable(&done, "missing.png");
    assert!(done.stdout.is_empty());
}

/// An output that exists and is not a regular file was replaced by one (a temporary renamed over
/// it: as root, `--heatmap /dev/null` replaced /dev/null). A device or a FIFO is written into; a
/// directory is refused.
#[test]
fn a_heatmap_into_a_device_or_a_fifo_is_written_into_and_a_directory_is_refused() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let a = png(dir.path(), "a.png", &picture(16, false));
    let b = png(dir.path(), "b.png", &picture(16, true));
    let done = diff(&[&a, &b], &["--heatmap", "/dev/null"]);
    assert_eq!(done.code, Some(1), "{}", done.stderr);
    let null = std::fs::metadata("/dev/null").unwrap().file_type();
    assert!(null.is_char_device(), "/dev/null is still a device");
    // A FIFO with a reader gets the PNG's bytes, and stays a FIFO.
    let fifo = dir.path().join("heat.png");
    mkfifo(&fifo);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            std::fs::File::open(&fifo)
                .unwrap()
                .read_to_end(&mut bytes)
                .unwrap();
            bytes
        })
    };
    let done = diff(&[&a, &b], &["--heatmap", fifo.to_str().unwrap()]);
    assert_eq!(done.code, Some(1), "{}", done.stderr);
    let bytes = reader.join().unwrap();
    assert!(
        bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
        "{} bytes",
        bytes.len()
    );
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    // With no reader it would block for ever: refused.
    let done = diff(&[&a, &b], &["--heatmap", fifo.to_str().unwrap()]);
    assert_unreadable(&done, "is a FIFO that no process reads");
    assert!(done.took < Duration::from_secs(60));
    let folder = dir.path().join("folder.png");
    std::fs::create_dir(&folder).unwrap();
    let done = diff(&[&a, &b], &["--heatmap", folder.to_str().unwrap()]);
    assert_unreadable(&done, "is a directory");
    assert!(folder.is_dir());
}

/// The memory `diff` says it needs (decoding both images and comparing) bounds what it takes:
/// two 1024² PNGs, measured as a child process.
#[test]
fn diff_takes_no_more_memory_than_it_estimates() {
    let dir = tempfile::tempdir().unwrap();
    let a = png(dir.path(), "a.png", &picture(1024, false));
    let b = png(dir.path(), "b.png", &picture(1024, true));
    let (ea, eb) = (
        vkshade::image::ImageHeader::open(&a).unwrap(),
        vkshade::image::ImageHeader::open(&b).unwrap(),
    );
    let estimate = ea.decode_bytes()
        + eb.decode_bytes()
        + vkshade::image::compare::bytes_needed::<u8>(1024, 1024);
    // The process itself (the binary, its libraries, rayon's threads) before any image.
    let baseline = diff(&[Path::new("/nonexistent.png"), &a], &[]).peak;
    let done = diff(&[&a, &b], &[]);
    assert_eq!(done.code, Some(1), "{}", done.stderr);
    eprintln!(
        "peak {} KiB, baseline {} KiB, estimate {} KiB",
        done.peak >> 10,
        baseline >> 10,
        estimate >> 10
    );
    assert!(
        done.peak <= baseline + estimate + (8 << 20),
        "peak {} MiB, baseline {} MiB, estimate {} MiB",
        done.peak >> 20,
        baseline >> 20,
        estimate >> 20
    );
}

/// `render -o NODE.png` replaced a FIFO with a regular file too (the same writer): a FIFO with a
/// reader gets the PNG and stays a FIFO. (A directory is `render`'s output folder.)
#[test]
fn a_render_into_a_fifo_is_written_into() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("frame.png");
    mkfifo(&fifo);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            std::fs::File::open(&fifo)
                .unwrap()
                .read_to_end(&mut bytes)
                .unwrap();
            bytes
        })
    };
    let render = |out: &Path| {
        let mut command = vkshade();
        command
            .arg("render")
            .arg(common::repo_path("scenes/sphere.toml"))
            .args(["--width", "24", "--height", "16", "-o"])
            .arg(out);
        run(command, Duration::from_secs(300))
    };
    let done = render(&fifo);
    assert_eq!(done.code, Some(0), "{}", done.stderr);
    let bytes = reader.join().unwrap();
    assert!(
        bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
        "{} bytes",
        bytes.len()
    );
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
}
