//! MTL files: read once each, parsed and checked, their materials merged by name.

use std::collections::HashMap;
use std::io::{BufRead, Cursor};
use std::path::{Path, PathBuf};
use std::str::FromStr;

use crate::escape;
use crate::files::{self, ReadError};

use super::parse::{Lines, rest_of, show};
use super::{MeshError, ObjMaterial};

/// The loaded MTL files' materials, merged as `tobj` merges them: a later file's material of the
/// same name takes over the name.
#[derive(Default)]
pub(super) struct Materials {
    pub(super) list: Vec<ObjMaterial>,
    pub(super) by_name: HashMap<String, usize>,
    /// Each MTL file read so far (by canonical path): the index of its first material in
    /// `list`, and how many it has (`None`: it could not be read).
    files: HashMap<PathBuf, Option<(usize, usize)>>,
}

impl Materials {
    /// Makes the materials of the MTL `name` known (reading it the first time it is named; a file
    /// named again only takes its names back).
    pub(super) fn library(
        &mut self,
        name: &Path,
        dir: Option<&Path>,
        warnings: &mut Vec<String>,
        load: &mut impl FnMut(&Path, &mut Vec<String>) -> Result<Option<Vec<ObjMaterial>>, MeshError>,
    ) -> Result<(), MeshError> {
        let at = dir.map_or_else(|| name.to_path_buf(), |d| d.join(name));
        let key = at.canonicalize().unwrap_or(at);
        let range = match self.files.get(&key) {
            Some(known) => *known,
            None => {
                let range = load(name, warnings)?.map(|list| {
                    let start = self.list.len();
                    let count = list.len();
                    self.list.extend(list);
                    (start, count)
                });
                self.files.insert(key, range);
                range
            }
        };
        if let Some((start, count)) = range {
            for i in start..start + count {
                self.by_name.insert(self.list[i].name.clone(), i);
            }
        }
        Ok(())
    }
}

/// Reads one MTL file (through [`crate::files`], at most [`files::MTL`]) and parses it
/// ([`parse_mtl`]): `Ok(None)`, with a warning, when it cannot be read (a missing MTL only loses
/// its materials); an error for a malformed or out-of-range value.
pub(super) fn load_mtl(
    path: &Path,
    warnings: &mut Vec<String>,
) -> Result<Option<Vec<ObjMaterial>>, MeshError> {
    match files::read(path, files::MTL) {
        Ok(bytes) => parse_mtl(Cursor::new(bytes), path, warnings).map(Some),
        Err(ReadError::Io(e)) if e.kind() == std::io::ErrorKind::NotFound => {
            warnings.push(format!(
                "{}: MTL not found; its materials are missing",
                escape::path(path)
            ));
            Ok(None)
        }
        Err(e) => {
            warnings.push(format!(
                "{}: MTL not read: it {e}; its materials are missing",
                escape::path(path)
            ));
            Ok(None)
        }
    }
}

/// Parses an MTL file (see the module documentation for what is checked): its materials in file
/// order. `path` only names it in messages. Never panics.
pub fn parse_mtl(
    reader: impl BufRead,
    path: &Path,
    warnings: &mut Vec<String>,
) -> Result<Vec<ObjMaterial>, MeshError> {
    use crate::numbers as limits;
    let mut lines = Lines::new(reader, path);
    let mut list = Vec::new();
    // Statements before the first `newmtl` are checked, then dropped (as tobj did).
    let mut current: Option<ObjMaterial> = None;
    while let Some((ln, line)) = lines.next(Some(warnings))? {
        let line = line.as_ref();
        let err = |message: String| MeshError::Syntax {
            path: path.to_owned(),
            line: ln,
            message,
        };
        let mut words = line.split_whitespace().take_while(|w| !w.starts_with('#'));
        let Some(keyword) = words.next() else {
            continue;
        };
        let number = |word: &str, check: fn(f64) -> Result<(), String>| {
            let v = f64::from_str(word)
                .map_err(|_| err(format!("{keyword}: {} is not a number", show(word))))?;
            check(v).map_err(|m| err(format!("{keyword}: {m}")))?;
            Ok::<f64, MeshError>(v)
        };
        match keyword {
            "newmtl" => {
                let name = match rest_of(line, keyword) {
                    "" => {
                        warnings.push(format!(
                            "{}:{ln}: newmtl without a name; named \"(unnamed, line {ln})\"",
                            escape::path(path)
                        ));
                        format!("(unnamed, line {ln})")
                    }
                    name => name.to_owned(),
                };
                list.extend(current.take());
                current = Some(ObjMaterial {
                    name,
                    ka: [0.0; 3],
                    kd: [0.0; 3],
                    ks: [0.0; 3],
                    shininess: None,
                    emission: None,
                    illum: None,
                });
            }
            "Ka" | "Kd" | "Ks" | "Ke" => {
                let args: Vec<&str> = words.collect();
                if let Some(form @ ("spectral" | "xyz")) = args.first().copied() {
                    warnings.push(format!(
                        "{}:{ln}: {keyword} {form}: spectral and CIE XYZ colours are not read; statement ignored",
                        escape::path(path)
                    ));
                    continue;
                }
                let rgb = match args[..] {
                    [r] => [number(r, limits::colour)?; 3],
                    [r, g, b] => [
                        number(r, limits::colour)?,
                        number(g, limits::colour)?,
                        number(b, limits::colour)?,
                    ],
                    _ => {
                        return Err(err(format!(
                            "{keyword} needs 3 numbers (r g b) or 1 (for all three), not {}",
                            args.len()
                        )));
                    }
                };
                if let Some(m) = &mut current {
                    match keyword {
                        "Ka" => m.ka = rgb,
                        "Kd" => m.kd = rgb,
                        "Ks" => m.ks = rgb,
                        _ => m.emission = Some(rgb),
                    }
                }
            }
            "Ns" | "illum" => {
                let args: Vec<&str> = words.collect();
                let [word] = args[..] else {
                    return Err(err(format!(
                        "{keyword} needs one number, not {}",
                        args.len()
                    )));
                };
                if keyword == "Ns" {
                    let n = number(word, limits::non_negative)?;
                    if let Some(m) = &mut current {
                        m.shininess = Some(n);
                    }
                } else {
                    let illum = u8::from_str(word)
                        .ok()
                        .filter(|i| *i <= 10)
                        .ok_or_else(|| {
                            err(format!(
                                "illum must be a whole number from 0 to 10 (got {})",
                                show(word)
                            ))
                        })?;
                    if let Some(m) = &mut current {
                        m.illum = Some(illum);
                    }
                }
            }
            _ => {}
        }
    }
    list.extend(current);
    Ok(list)
}
