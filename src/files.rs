//! Reading the user's files: regular files only, and no more than a limit per kind of file.
//!
//! A FIFO named as a mesh would block `open` until a writer appears, `/dev/zero` would be read
//! until memory runs out, and a sparse file can claim gigabytes it does not hold. So every file
//! vkshade reads on the user's behalf (scenes, OBJ and MTL files, students' shaders and their
//! includes, images) is opened here: without blocking (`O_NONBLOCK`), then checked on the open handle
//! (`fstat`, so a path swapped after a check cannot slip through) to be a regular file no larger
//! than its [`Limit`]; the read itself stops at the limit too (a file that grows while it is read).
//! Allocation failures are errors, never an abort.
//!
//! This file depends on nothing but std and libc: `build.rs` includes it too (through
//! `src/shader_compiler.rs`).

use std::fmt;
use std::fs::File;
use std::io::Read;
use std::path::Path;

/// The largest file of one kind vkshade reads, and what to call that kind in a message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limit {
    pub bytes: u64,
    /// "scene files", "OBJ files", …
    pub what: &'static str,
}

/// Scene files (TOML): 16 MiB, some 150 000 objects. The toml crate holds a whole document
/// while it reads it (its tokens, events and tables: about 50 bytes per byte of text), so this
/// bounds the parse at about 800 MB.
pub const SCENE: Limit = Limit {
    bytes: 16 << 20,
    what: "scene files",
};
/// OBJ files: 2 GiB (about 40 million triangles of text). They are read line by line, so memory
/// follows the mesh data, not the file.
pub const OBJ: Limit = Limit {
    bytes: 2 << 30,
    what: "OBJ files",
};
/// MTL files: 64 MiB.
pub const MTL: Limit = Limit {
    bytes: 64 << 20,
    what: "MTL files",
};
/// GLSL files (a student's stage and each file it includes): 4 MiB.
pub const GLSL: Limit = Limit {
    bytes: 4 << 20,
    what: "GLSL files",
};

/// Image files (`vkshade diff`'s inputs, goldens): 5 GiB, room for the largest image vkshade
/// decodes stored uncompressed (16384² float RGBA, 4 GiB) and its header. They are decoded as a
/// stream, with their header's size checked first (`image::read`).
pub const IMAGE: Limit = Limit {
    bytes: 5 << 30,
    what: "image files",
};

/// Why a file was not read. `Display` is the part of a message after the file's path.
#[derive(Debug)]
pub enum ReadError {
    /// Not a regular file: "a directory", "a FIFO (named pipe)", …
    NotRegular(&'static str),
    TooLarge {
        size: u64,
        limit: Limit,
    },
    Io(std::io::Error),
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            ReadError::NotRegular(kind) => write!(f, "is {kind}, not a regular file"),
            ReadError::TooLarge { size, limit } => write!(
                f,
                "is {}, larger than the {} vkshade reads for {}",
                bytes(*size),
                bytes(limit.bytes),
                limit.what
            ),
            ReadError::Io(e) => write!(f, "cannot read: {e}"),
        }
    }
}

impl std::error::Error for ReadError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ReadError::Io(e) => Some(e),
            _ => None,
        }
    }
}

/// A byte count for a message: "2 GiB", "4.3 GB (4294967297 bytes)", "512 bytes".
pub fn bytes(n: u64) -> String {
    const UNITS: [(u64, &str); 3] = [(1 << 30, "GiB"), (1 << 20, "MiB"), (1 << 10, "KiB")];
    for (unit, name) in UNITS {
        if n >= unit {
            return if n.is_multiple_of(unit) {
                format!("{} {name}", n / unit)
            } else {
                format!("{:.1} {name} ({n} bytes)", n as f64 / unit as f64)
            };
        }
    }
    format!("{n} bytes")
}

/// What kind of file `t` is, in words, when it is not a regular file.
fn irregular(t: std::fs::FileType) -> Option<&'static str> {
    if t.is_file() {
        return None;
    }
    if t.is_dir() {
        return Some("a directory");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return Some("a FIFO (named pipe)");
        }
        if t.is_char_device() {
            return Some("a character device");
        }
        if t.is_block_device() {
            return Some("a block device");
        }
        if t.is_socket() {
            return Some("a socket");
        }
    }
    Some("not a file")
}

/// Opens `path` for reading if it is a regular file of at most `limit` bytes; returns the file
/// and its size. Never blocks on a FIFO or a device.
pub fn open(path: &Path, limit: Limit) -> Result<(File, u64), ReadError> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path).map_err(ReadError::Io)?;
    let metadata = file.metadata().map_err(ReadError::Io)?;
    if let Some(kind) = irregular(metadata.file_type()) {
        return Err(ReadError::NotRegular(kind));
    }
    if metadata.len() > limit.bytes {
        return Err(ReadError::TooLarge {
            size: metadata.len(),
            limit,
        });
    }
    Ok((file, metadata.len()))
}

/// The bytes of `path`, a regular file of at most `limit` bytes (see [`open`]).
pub fn read(path: &Path, limit: Limit) -> Result<Vec<u8>, ReadError> {
    let (file, size) = open(path, limit)?;
    let mut bytes = Vec::new();
    let too_large = |size| ReadError::TooLarge { size, limit };
    bytes
        .try_reserve_exact(size as usize)
        .map_err(|e| ReadError::Io(std::io::Error::other(e)))?;
    file.take(limit.bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(ReadError::Io)?;
    if bytes.len() as u64 > limit.bytes {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// The text of `path` (see [`read`]); `Err(ReadError::Io)` of kind `InvalidData` when it is not
/// UTF-8.
pub fn read_to_string(path: &Path, limit: Limit) -> Result<String, ReadError> {
    String::from_utf8(read(path, limit)?).map_err(|e| {
        ReadError::Io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (byte {} is not)",
                e.utf8_error().valid_up_to()
            ),
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const TINY: Limit = Limit {
        bytes: 8,
        what: "test files",
    };

    #[test]
    fn regular_files_within_the_limit_are_read() {
        let dir = tempfile::tempdir().unwrap();
        let small = dir.path().join("small");
        std::fs::write(&small, b"12345678").unwrap();
        assert_eq!(read(&small, TINY).unwrap(), b"12345678");
        let big = dir.path().join("big");
        std::fs::write(&big, b"123456789").unwrap();
        let e = read(&big, TINY).unwrap_err().to_string();
        assert_eq!(
            e,
            "is 9 bytes, larger than the 8 bytes vkshade reads for test files"
        );
        let e = read(dir.path(), TINY).unwrap_err().to_string();
        assert_eq!(e, "is a directory, not a regular file");
    }

    #[cfg(unix)]
    #[test]
    fn devices_and_fifos_are_refused_without_blocking() {
        let e = read(Path::new("/dev/zero"), OBJ).unwrap_err().to_string();
        assert_eq!(e, "is a character device, not a regular file");
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("fifo");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        assert!(made.is_ok_and(|s| s.success()), "mkfifo");
        let e = read(&fifo, OBJ).unwrap_err().to_string();
        assert_eq!(e, "is a FIFO (named pipe), not a regular file");
    }

    #[test]
    fn sizes_read_as_people_write_them() {
        assert_eq!(bytes(2 << 30), "2 GiB");
        assert_eq!(bytes(512), "512 bytes");
        assert_eq!(bytes((4 << 30) + 1), "4.0 GiB (4294967297 bytes)");
    }
}
