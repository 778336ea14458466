//! Wavefront OBJ + MTL loading, both parsed here.
//!
//! The OBJ is read **line by line** from the file (through [`crate::files`]: a regular file of
//! at most [`crate::files::OBJ`], lines of at most [`MAX_LINE_BYTES`]), so memory follows the
//! mesh data, not the file's size. Each line is decoded as UTF-8 **lossily** (a file that is not
//! valid UTF-8, such as one with Latin-1 material names, loads with a warning; each invalid byte
//! sequence becomes U+FFFD, the same way in the OBJ and its MTL, so names still match), and
//! checked. Loading is total: every input gives a model or a one-line error, never a panic.
//! - every `v`, `vt`, `vn` line is parsed (numbers end at an inline `#` comment); `v` with `w`
//!   has `w` divided out, colours are dropped, and every coordinate of `v` must be finite in f32;
//!   `vn` has exactly 3 numbers and `vt` 1 to 3 (more is an error, as fewer is);
//! - every face index is resolved to an in-range element (negative indices count back from the
//!   last element read so far; an index must refer to an element on an earlier line; 0 is an
//!   error); vt/vn indices in a file that has no `vt`/`vn` line at all are dropped with a
//!   warning (some exporters write `v/vt/vn` anyway). (A first pass over the file, which keeps
//!   nothing, finds whether it has `vt` and `vn` lines.)
//! - faces with fewer than 3 vertices, `l` and `p` lines are dropped (with a warning);
//! - comments and unknown statements are left out.
//!
//! The parts are built as `tobj` builds its `single_index` models (vkshade handed the checked
//! file to `tobj` before; this builder gave the same parts, bit for bit, on every test mesh and
//! 300 random files when it replaced that, at a third of the time): faces are triangulated as
//! fans (a face v0, v1, …, vn gives (v0, vᵢ, vᵢ₊₁)); an `o` or `g` line, and a `usemtl` that
//! changes the material, starts a new part; each part has one vertex per distinct `v/vt/vn`
//! corner, in order of first use. `mtllib` files are read when their line is reached, so a
//! `usemtl` finds the materials of the files named above it (a later file's material of the
//! same name wins). Each MTL file is read and parsed once, however many `mtllib` lines name it.
//!
//! MTL files are checked as strictly as scenes: `Ka`, `Kd`, `Ks`, `Ke` take 1 or 3 numbers
//! (`Kd r` means `Kd r r r`, as the MTL format says), each a colour as the scene format accepts
//! it (finite in f32, 0 to 1e30, see [`crate::scene::limits`]), `Ns` a number ≥ 0, `illum` a
//! whole number 0 to 10; anything else there is an error naming the MTL file and line. The
//! spectral and CIE XYZ colour forms, and statements vkshade does not use (`Ni`, `d`, texture
//! maps, …), are ignored (with a warning for the colour forms).

use std::borrow::Cow;
use std::collections::{HashMap, HashSet};
use std::io::{BufRead, BufReader, Cursor, Read, Seek};
use std::path::{Path, PathBuf};
use std::str::FromStr;

use crate::escape;
use crate::files::{self, ReadError};

use super::Mesh;
use super::normals::{NormalOptions, smooth_normals};

/// The longest line an OBJ may have: 16 MiB (a face of about a million corners).
pub const MAX_LINE_BYTES: usize = 16 << 20;

/// The most triangles an OBJ may have (after fan triangulation): 2²⁸, about 3 GB of indices
/// alone. A file within [`crate::files::OBJ`] can describe more (`f 1 1 1 1 …` costs two bytes a
/// triangle); the first pass counts them before anything is kept.
pub const MAX_OBJ_TRIANGLES: u64 = 1 << 28;

/// A failure to load an OBJ. `Display` is one line that starts with the file's path (the OBJ's,
/// or an MTL's it names), followed by `:line` where the line is known; control characters in
/// paths are escaped.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    #[error("{}: {source}", escape::path(path))]
    Read { path: PathBuf, source: ReadError },
    #[error("{}: is a directory, not an OBJ file", escape::path(path))]
    Directory { path: PathBuf },
    #[error(
        "{}: has no faces (an OBJ needs at least one face of 3 or more vertices)",
        escape::path(path)
    )]
    NoFaces { path: PathBuf },
    #[error("{}:{line}: {}", escape::path(path), escape::text(message))]
    Syntax {
        path: PathBuf,
        line: usize,
        message: String,
    },
}

/// A material from an MTL file, as the Phong model of the notes uses it.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjMaterial {
    pub name: String,
    /// `Ka`, (0, 0, 0) when the MTL has none.
    pub ka: [f64; 3],
    /// `Kd`, (0, 0, 0) when the MTL has none.
    pub kd: [f64; 3],
    /// `Ks`, (0, 0, 0) when the MTL has none.
    pub ks: [f64; 3],
    /// `Ns`, the Phong exponent.
    pub shininess: Option<f64>,
    /// `Ke`, the emitted colour (tobj's `Material::emissive`).
    pub emission: Option<[f64; 3]>,
    /// `illum`, the MTL illumination model number.
    pub illum: Option<u8>,
}

/// One object, group or material run of an OBJ, triangulated.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjPart {
    /// The `o`/`g` name, `unnamed_object` when there is none. Several parts can share a name
    /// (an object that changes material is split into one part per material run).
    pub name: String,
    /// One position per distinct `v/vt/vn` corner of this part.
    pub positions: Vec<[f32; 3]>,
    /// Three indices per triangle, every one < `positions.len()`, in the file's winding
    /// (counter-clockwise from outside, if the file follows the convention).
    pub indices: Vec<u32>,
    /// The file's normals, one per vertex, when every corner of the part has a `vn`; `None`
    /// otherwise. As in the file: not necessarily of unit length.
    pub file_normals: Option<Vec<[f32; 3]>>,
    /// The `usemtl` material, when it was found in a loaded MTL.
    pub material: Option<ObjMaterial>,
}

impl ObjPart {
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// This part as a [`Mesh`] with unit normals.
    ///
    /// With `use_file_normals` and [`ObjPart::file_normals`] present, those are normalized and
    /// used (the crease angle of `options` is then ignored, the vertex list is kept), and a file
    /// normal that is zero or not finite is replaced by the computed one. Otherwise the normals
    /// are computed by [`smooth_normals`] with `options`.
    pub fn to_mesh(&self, options: &NormalOptions, use_file_normals: bool) -> Mesh {
        let file = self.file_normals.as_ref().filter(|_| use_file_normals);
        let Some(file) = file else {
            return smooth_normals(&self.positions, &self.indices, options);
        };
        let options = NormalOptions {
            crease_deg: None,
            ..*options
        };
        let mut mesh = smooth_normals(&self.positions, &self.indices, &options);
        for (out, n) in mesh.normals.iter_mut().zip(file) {
            let v = glam::DVec3::from(n.map(f64::from));
            let len = v.length();
            if v.is_finite() && len > 0.0 && len.is_finite() {
                *out = (v / len).as_vec3().to_array();
            }
        }
        mesh
    }
}

/// A loaded OBJ: its parts, and what was tolerated while loading it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjModel {
    pub parts: Vec<ObjPart>,
    /// One line each, starting with the file's path: lossy UTF-8 decoding, a missing or broken
    /// MTL, unknown materials, dropped statements.
    pub warnings: Vec<String>,
}

impl ObjModel {
    pub fn triangle_count(&self) -> usize {
        self.parts.iter().map(ObjPart::triangle_count).sum()
    }

    /// How far from the origin the model reaches (the longest position vector).
    pub fn radius(&self) -> f64 {
        self.parts
            .iter()
            .flat_map(|p| &p.positions)
            .map(|p| glam::DVec3::from_array(p.map(f64::from)).length())
            .fold(0.0, f64::max)
    }
}

/// Loads an OBJ file and the MTL files it names (relative to the OBJ's folder).
///
/// Errors: the path is not a regular file (a directory, a FIFO, a device), is larger than
/// [`files::OBJ`] or cannot be read, a line is longer than [`MAX_LINE_BYTES`], the file has no
/// face, a face index is 0, out of range or not a number, a `v`/`vt`/`vn` statement is
/// malformed, or an MTL it names has a malformed or out-of-range value (see the module
/// documentation for exactly what is checked). A missing MTL, or an unknown material, is only a
/// warning.
pub fn load_obj(path: &Path) -> Result<ObjModel, MeshError> {
    let (file, _) = files::open(path, files::OBJ).map_err(|source| match source {
        ReadError::NotRegular("a directory") => MeshError::Directory {
            path: path.to_owned(),
        },
        source => MeshError::Read {
            path: path.to_owned(),
            source,
        },
    })?;
    let dir = path.parent().unwrap_or(Path::new(""));
    parse_obj_reader(BufReader::with_capacity(1 << 16, file), path, Some(dir))
}

/// Parses OBJ bytes as [`load_obj`] does; `path` is only used in messages. MTL files are read
/// from `mtl_dir`, or not at all (with a warning) when it is `None`. Never panics.
pub fn parse_obj_bytes(
    bytes: &[u8],
    path: &Path,
    mtl_dir: Option<&Path>,
) -> Result<ObjModel, MeshError> {
    parse_obj_reader(Cursor::new(bytes), path, mtl_dir)
}

/// [`parse_obj_bytes`] from a reader, which is read twice (see the module documentation).
fn parse_obj_reader(
    mut reader: impl BufRead + Seek,
    path: &Path,
    mtl_dir: Option<&Path>,
) -> Result<ObjModel, MeshError> {
    let mut warnings = Vec::new();
    let mut mtl_warnings = Vec::new();
    let loader = |mtl: &Path, w: &mut Vec<String>| -> Result<Option<Vec<ObjMaterial>>, MeshError> {
        let Some(dir) = mtl_dir else {
            w.push(format!(
                "{}: MTL {} not loaded (no folder to read it from)",
                escape::path(path),
                escape::path(mtl)
            ));
            return Ok(None);
        };
        load_mtl(&dir.join(mtl), w)
    };
    let built = build_obj(
        &mut reader,
        path,
        mtl_dir,
        &mut warnings,
        &mut mtl_warnings,
        loader,
    )?;
    // The MTL files' warnings follow the OBJ's own, whatever line named them.
    warnings.append(&mut mtl_warnings);
    let materials = built.materials;
    for name in &built.used_materials {
        if !materials.by_name.contains_key(name.as_str()) {
            warnings.push(format!(
                "{}: material {} is not defined in any loaded MTL",
                escape::path(path),
                show(name)
            ));
        }
    }

    let mut parts = Vec::new();
    for part in built.parts {
        let file_normals = if part.normals.len() == part.positions.len() {
            Some(part.normals)
        } else {
            if !part.normals.is_empty() {
                warnings.push(format!(
                    "{}: part {}: only some corners have normals; the file's normals are ignored",
                    escape::path(path),
                    show(&part.name)
                ));
            }
            None
        };
        let material = part
            .material_id
            .and_then(|id| materials.list.get(id))
            .cloned();
        parts.push(ObjPart {
            name: part.name,
            positions: part.positions,
            indices: part.indices,
            file_normals,
            material,
        });
    }
    if parts.is_empty() {
        return Err(MeshError::NoFaces {
            path: path.to_owned(),
        });
    }
    Ok(ObjModel { parts, warnings })
}

/// A string from the file, quoted and escaped for a one-line message, at most 40 characters.
fn show(s: &str) -> String {
    let mut t: String = s.chars().take(40).collect();
    if t.len() < s.len() {
        t.push('…');
    }
    format!("{t:?}")
}

/// An OBJ or MTL read a line at a time: each line lossily decoded (with a warning at the first
/// line that is not valid UTF-8), without its line ending and, on the first line, without a
/// byte-order mark.
struct Lines<'p, R> {
    reader: R,
    path: &'p Path,
    buffer: Vec<u8>,
    /// The 1-based number of the line last read.
    number: usize,
    warned: bool,
}

impl<'p, R: BufRead> Lines<'p, R> {
    fn new(reader: R, path: &'p Path) -> Self {
        Lines {
            reader,
            path,
            buffer: Vec::new(),
            number: 0,
            warned: false,
        }
    }

    /// The next line (`None` at the end of the file); an error for a line longer than
    /// [`MAX_LINE_BYTES`] or a read error. `warnings` gets the UTF-8 warning, if any.
    fn next(
        &mut self,
        warnings: Option<&mut Vec<String>>,
    ) -> Result<Option<(usize, Cow<'_, str>)>, MeshError> {
        self.buffer.clear();
        let read = (&mut self.reader)
            .take(MAX_LINE_BYTES as u64 + 1)
            .read_until(b'\n', &mut self.buffer)
            .map_err(|e| MeshError::Read {
                path: self.path.to_owned(),
                source: ReadError::Io(e),
            })?;
        if read == 0 {
            return Ok(None);
        }
        self.number += 1;
        if self.buffer.len() > MAX_LINE_BYTES {
            return Err(MeshError::Syntax {
                path: self.path.to_owned(),
                line: self.number,
                message: format!(
                    "the line is longer than {}, the longest vkshade reads",
                    files::bytes(MAX_LINE_BYTES as u64)
                ),
            });
        }
        let mut bytes = &self.buffer[..];
        if let Some(b) = bytes.strip_suffix(b"\n") {
            bytes = b.strip_suffix(b"\r").unwrap_or(b);
        }
        if self.number == 1 {
            bytes = bytes.strip_prefix("\u{feff}".as_bytes()).unwrap_or(bytes);
        }
        // `from_utf8` is the fast check; the lossy decoder only for a line that needs it.
        let text = match std::str::from_utf8(bytes) {
            Ok(text) => Cow::Borrowed(text),
            Err(_) => String::from_utf8_lossy(bytes),
        };
        if let (Cow::Owned(_), false, Some(warnings)) = (&text, self.warned, warnings) {
            self.warned = true;
            warnings.push(format!(
                "{}:{}: not valid UTF-8; decoded lossily (invalid bytes became U+FFFD)",
                escape::path(self.path),
                self.number
            ));
        }
        Ok(Some((self.number, text)))
    }
}

/// How many whitespace-separated words `text` has before one that starts a comment (`#`), as
/// `split_whitespace` counts them; ASCII text without decoding it.
fn word_count(text: &str) -> usize {
    if !text.is_ascii() {
        return text
            .split_whitespace()
            .take_while(|w| !w.starts_with('#'))
            .count();
    }
    // The ASCII white space of `char::is_whitespace`: tab to carriage return, and space.
    let space = |b: u8| b == b' ' || (b'\t'..=b'\r').contains(&b);
    let (mut count, mut in_word) = (0, false);
    for &b in text.as_bytes() {
        if space(b) {
            in_word = false;
        } else if !in_word {
            if b == b'#' {
                break;
            }
            in_word = true;
            count += 1;
        }
    }
    count
}

/// The rest of a line after its first word, trimmed.
fn rest_of<'a>(line: &'a str, keyword: &str) -> &'a str {
    line.trim_start().get(keyword.len()..).unwrap_or("").trim()
}

/// The first `n` words parsed as f32, or `None` if there are fewer or one does not parse.
fn floats<'a>(words: &mut impl Iterator<Item = &'a str>, n: usize) -> Option<Vec<f32>> {
    let v: Vec<f32> = words
        .take(n)
        .map(f32::from_str)
        .collect::<Result<_, _>>()
        .ok()?;
    (v.len() == n).then_some(v)
}

/// One part as the builder leaves it: vertices in order of first use, and the corners that had
/// a `vn` (all of them, or the part's file normals are dropped).
struct BuiltPart {
    name: String,
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    indices: Vec<u32>,
    material_id: Option<usize>,
}

struct BuiltObj {
    parts: Vec<BuiltPart>,
    materials: Materials,
    /// Each `usemtl` name once, in order of first use.
    used_materials: Vec<String>,
}

/// A face corner: 0-based indices of its position, texcoord and normal (`NONE`: absent).
#[derive(Clone, Copy, PartialEq)]
struct Corner {
    v: u32,
    vt: u32,
    vn: u32,
}

const NONE: u32 = u32::MAX;

/// The part being built: one vertex per distinct corner (position, texcoord, normal), as
/// `tobj`'s `single_index` makes them, found through a chain per position instead of a hash.
struct PartBuilder {
    name: String,
    material_id: Option<usize>,
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    indices: Vec<u32>,
    /// Per file position: the first of its vertices in `vertices`, or `NONE`.
    first: Vec<u32>,
    /// (corner, next vertex of the same position or `NONE`), by vertex index.
    vertices: Vec<(Corner, u32)>,
}

impl PartBuilder {
    fn new() -> PartBuilder {
        PartBuilder {
            name: "unnamed_object".to_owned(),
            material_id: None,
            positions: Vec::new(),
            normals: Vec::new(),
            indices: Vec::new(),
            first: Vec::new(),
            vertices: Vec::new(),
        }
    }

    /// Room for what the part can hold at most: `triangles` more triangles and (when that is
    /// fewer) `positions` distinct corners. Counted by the first pass, so that the vectors of a
    /// file's first part (most large files have one) are allocated once instead of growing by
    /// doubling, which held up to three times their final size while copying; a failed
    /// reservation only falls back to growing.
    fn reserve(&mut self, triangles: usize, positions: usize) {
        let corners = positions.min(triangles.saturating_mul(3));
        let _ = self.indices.try_reserve_exact(triangles.saturating_mul(3));
        let _ = self.positions.try_reserve_exact(corners);
        let _ = self.vertices.try_reserve_exact(corners);
    }

    fn add(&mut self, c: Corner, positions: &[[f32; 3]], normals: &[[f32; 3]]) {
        let v = c.v as usize;
        if self.first.len() <= v {
            self.first.resize(positions.len().max(v + 1), NONE);
        }
        let mut at = self.first[v];
        while at != NONE {
            let (known, next) = self.vertices[at as usize];
            if known == c {
                self.indices.push(at);
                return;
            }
            at = next;
        }
        let index = self.vertices.len() as u32;
        self.vertices.push((c, self.first[v]));
        self.first[v] = index;
        self.positions.push(positions[v]);
        if c.vn != NONE {
            self.normals.push(normals[c.vn as usize]);
        }
        self.indices.push(index);
    }

    /// Ends the part (when it has faces) and starts the next with the same name and material.
    fn finish(&mut self, parts: &mut Vec<BuiltPart>) {
        if self.indices.is_empty() {
            return;
        }
        for (c, _) in &self.vertices {
            self.first[c.v as usize] = NONE;
        }
        self.vertices.clear();
        // A part reserved for the rest of the file but followed by others gives the room back.
        for v in [&mut self.positions, &mut self.normals] {
            if v.capacity() > v.len() + v.len() / 8 {
                v.shrink_to_fit();
            }
        }
        if self.indices.capacity() > self.indices.len() + self.indices.len() / 8 {
            self.indices.shrink_to_fit();
        }
        parts.push(BuiltPart {
            name: self.name.clone(),
            positions: std::mem::take(&mut self.positions),
            normals: std::mem::take(&mut self.normals),
            indices: std::mem::take(&mut self.indices),
            material_id: self.material_id,
        });
    }
}

/// The loaded MTL files' materials, merged as `tobj` merges them: a later file's material of the
/// same name takes over the name.
#[derive(Default)]
struct Materials {
    list: Vec<ObjMaterial>,
    by_name: HashMap<String, usize>,
    /// Each MTL file read so far (by canonical path): the index of its first material in
    /// `list`, and how many it has (`None`: it could not be read).
    files: HashMap<PathBuf, Option<(usize, usize)>>,
}

impl Materials {
    /// Makes the materials of the MTL `name` known (reading it the first time it is named; a file
    /// named again only takes its names back).
    fn library(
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

/// Checks an OBJ line by line (see the module documentation) and builds its parts: fan
/// triangulation, a new part at each `o`/`g` and each change of material, one vertex per
/// distinct corner. `load_mtl` is called for each MTL file the first time a `mtllib` names it,
/// with its own warning list; its errors end the load.
fn build_obj<R: BufRead + Seek>(
    reader: &mut R,
    path: &Path,
    mtl_dir: Option<&Path>,
    warnings: &mut Vec<String>,
    mtl_warnings: &mut Vec<String>,
    mut load_mtl: impl FnMut(&Path, &mut Vec<String>) -> Result<Option<Vec<ObjMaterial>>, MeshError>,
) -> Result<BuiltObj, MeshError> {
    // The first pass: whether there are vt and vn lines, and how many positions, normals and
    // triangles to make room for.
    let (mut has_vt, mut has_vn) = (false, false);
    let (mut count_v, mut count_vn, mut count_triangles) = (0usize, 0usize, 0u64);
    {
        let mut lines = Lines::new(&mut *reader, path);
        while let Some((ln, line)) = lines.next(None)? {
            let mut words = line.split_whitespace();
            match words.next() {
                Some("v") => count_v += 1,
                Some("vt") => has_vt = true,
                Some("vn") => {
                    has_vn = true;
                    count_vn += 1;
                }
                Some("f") => {
                    count_triangles += (word_count(rest_of(&line, "f")) as u64).saturating_sub(2);
                    if count_triangles > MAX_OBJ_TRIANGLES {
                        return Err(MeshError::Syntax {
                            path: path.to_owned(),
                            line: ln,
                            message: format!(
                                "the faces so far make more than {MAX_OBJ_TRIANGLES} triangles, the most vkshade loads from one OBJ"
                            ),
                        });
                    }
                }
                _ => {}
            }
        }
    }
    reader.rewind().map_err(|e| MeshError::Read {
        path: path.to_owned(),
        source: ReadError::Io(e),
    })?;
    let mut lines = Lines::new(reader, path);
    let mut positions: Vec<[f32; 3]> = Vec::new();
    let mut normals: Vec<[f32; 3]> = Vec::new();
    let _ = positions.try_reserve_exact(count_v);
    let _ = normals.try_reserve_exact(count_vn);
    let mut triangles_left = count_triangles as usize;
    let mut reserved = false;
    let mut nvt = 0usize;
    let (mut short_faces, mut polylines, mut dangling) = (0usize, 0usize, false);
    let mut used_materials: Vec<String> = Vec::new();
    let mut used: HashSet<String> = HashSet::new();
    let mut materials = Materials::default();
    let mut parts = Vec::new();
    let mut part = PartBuilder::new();
    let mut face: Vec<Corner> = Vec::new();
    while let Some((ln, line)) = lines.next(Some(warnings))? {
        let line = line.as_ref();
        let err = |message: String| MeshError::Syntax {
            path: path.to_owned(),
            line: ln,
            message,
        };
        // Numbers end at an inline comment.
        let mut words = line.split_whitespace().take_while(|w| !w.starts_with('#'));
        let Some(keyword) = words.next() else {
            continue;
        };
        match keyword {
            "v" => {
                let mut args = [""; 7];
                let mut count = 0;
                for w in words {
                    if count < args.len() {
                        args[count] = w;
                    }
                    count += 1;
                }
                let xyz = floats(&mut args[..count.min(3)].iter().copied(), 3)
                    .ok_or_else(|| err("a vertex position needs 3 numbers".into()))?;
                let w = match count {
                    3 | 6 => 1.0,
                    4 => f32::from_str(args[3])
                        .map_err(|_| err(format!("bad w {}", show(args[3]))))?,
                    _ => {
                        return Err(err(format!(
                            "a vertex has 3, 4 (x y z w) or 6 (x y z r g b) numbers, not {count}"
                        )));
                    }
                };
                let p = [xyz[0] / w, xyz[1] / w, xyz[2] / w];
                if !p.iter().all(|c| c.is_finite()) {
                    return Err(err("vertex position is not finite (in f32)".into()));
                }
                positions.push(p);
            }
            "vt" => {
                let mut n = 0;
                for w in words {
                    f32::from_str(w).map_err(|_| err("bad texture coordinate".into()))?;
                    n += 1;
                }
                if !(1..=3).contains(&n) {
                    return Err(err(format!(
                        "a texture coordinate needs 1 to 3 numbers, not {n}"
                    )));
                }
                nvt += 1;
            }
            "vn" => {
                let count = words.clone().count();
                let n = floats(&mut words, 3)
                    .filter(|_| count == 3)
                    .ok_or_else(|| {
                        err(if count == 3 {
                            "a normal needs 3 numbers".into()
                        } else {
                            format!("a normal needs 3 numbers, not {count}")
                        })
                    })?;
                normals.push([n[0], n[1], n[2]]);
            }
            "f" => {
                if words.clone().count() < 3 {
                    short_faces += 1;
                    continue;
                }
                face.clear();
                for r in words {
                    if r.split('/').count() > 3 {
                        return Err(err(format!("bad face vertex {}", show(r))));
                    }
                    let mut fields = r.split('/');
                    let mut resolved = [NONE; 3];
                    let kinds = [
                        ("vertex", "vertices", positions.len(), true),
                        ("texcoord", "texcoords", nvt, has_vt),
                        ("normal", "normals", normals.len(), has_vn),
                    ];
                    for (slot, &(what, plural, count, present)) in kinds.iter().enumerate() {
                        let Some(field) = fields.next() else {
                            break;
                        };
                        if field.is_empty() {
                            if slot == 0 {
                                return Err(err(format!(
                                    "face vertex {} has no position index",
                                    show(r)
                                )));
                            }
                            continue;
                        }
                        let x = isize::from_str(field)
                            .map_err(|_| err(format!("bad index {}", show(field))))?;
                        if !present {
                            dangling = true;
                            continue;
                        }
                        let index = resolve(x, count).ok_or_else(|| {
                            err(format!(
                                "{what} index {x} out of range ({count} {plural} defined so far; \
                                 OBJ indices start at 1, negative ones count back)"
                            ))
                        })?;
                        resolved[slot] = (index - 1) as u32;
                    }
                    face.push(Corner {
                        v: resolved[0],
                        vt: resolved[1],
                        vn: resolved[2],
                    });
                }
                // The first part with faces gets room for all of them: most large files are one
                // part. (Reserving for every part would allocate the rest of the file again and
                // again when there are many.)
                if !reserved {
                    part.reserve(triangles_left, count_v);
                    reserved = true;
                }
                triangles_left = triangles_left.saturating_sub(face.len() - 2);
                // Fan triangulation: (v0, vi, vi+1).
                for i in 1..face.len() - 1 {
                    for c in [face[0], face[i], face[i + 1]] {
                        part.add(c, &positions, &normals);
                    }
                }
            }
            "l" | "p" => polylines += 1,
            "o" | "g" | "mtllib" | "usemtl" => {
                let name = rest_of(line, keyword);
                if name.is_empty() && matches!(keyword, "mtllib" | "usemtl") {
                    warnings.push(format!(
                        "{}:{ln}: {keyword} without a name ignored",
                        escape::path(path)
                    ));
                    continue;
                }
                match keyword {
                    "mtllib" => {
                        materials.library(Path::new(name), mtl_dir, mtl_warnings, &mut load_mtl)?;
                    }
                    "usemtl" => {
                        if !used.contains(name) {
                            used.insert(name.to_owned());
                            used_materials.push(name.to_owned());
                        }
                        let id = materials.by_name.get(name).copied();
                        if id != part.material_id {
                            part.finish(&mut parts);
                        }
                        part.material_id = id;
                    }
                    _ => {
                        part.finish(&mut parts);
                        part.name = if name.is_empty() {
                            "unnamed_object".to_owned()
                        } else {
                            name.to_owned()
                        };
                    }
                }
            }
            _ => {}
        }
    }
    part.finish(&mut parts);
    if short_faces > 0 {
        warnings.push(format!(
            "{}: {short_faces} face(s) with fewer than 3 vertices ignored",
            escape::path(path)
        ));
    }
    if polylines > 0 {
        warnings.push(format!(
            "{}: {polylines} line/point element(s) (l, p) ignored",
            escape::path(path)
        ));
    }
    if dangling {
        warnings.push(format!(
            "{}: faces give texcoord or normal indices but the file has no vt or vn lines; ignored",
            escape::path(path)
        ));
    }
    Ok(BuiltObj {
        parts,
        materials,
        used_materials,
    })
}

/// The 1-based absolute index of OBJ index `x` when `count` elements are defined so far:
/// 1..=count as is, −1..=−count counting back from the last; `None` for 0 or out of range.
fn resolve(x: isize, count: usize) -> Option<usize> {
    let count = isize::try_from(count).ok()?;
    let abs = if x < 0 { count.checked_add(x)? + 1 } else { x };
    (1..=count).contains(&abs).then_some(abs as usize)
}

/// Reads one MTL file (through [`crate::files`], at most [`files::MTL`]) and parses it
/// ([`parse_mtl`]): `Ok(None)`, with a warning, when it cannot be read (a missing MTL only loses
/// its materials); an error for a malformed or out-of-range value.
fn load_mtl(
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn data(rel: &str) -> PathBuf {
        Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data")).join(rel)
    }

    fn load(rel: &str) -> ObjModel {
        match load_obj(&data(rel)) {
            Ok(m) => m,
            Err(e) => panic!("{e}"),
        }
    }

    fn parse(text: &str) -> Result<ObjModel, MeshError> {
        parse_obj_bytes(text.as_bytes(), Path::new("test.obj"), None)
    }

    fn part<'a>(m: &'a ObjModel, name: &str) -> &'a ObjPart {
        match m.parts.iter().find(|p| p.name == name) {
            Some(p) => p,
            None => panic!("no part {name}"),
        }
    }

    fn material<'a>(m: &'a ObjModel, name: &str) -> &'a ObjMaterial {
        let found = m
            .parts
            .iter()
            .filter_map(|p| p.material.as_ref())
            .find(|mat| mat.name == name);
        match found {
            Some(mat) => mat,
            None => panic!("no material {name}"),
        }
    }

    /// Every part is well formed, and its smooth normals are unit length in every mode.
    fn check_parts(m: &ObjModel) {
        for p in &m.parts {
            assert!(p.triangle_count() > 0);
            assert!(p.indices.iter().all(|&i| (i as usize) < p.positions.len()));
            if let Some(n) = &p.file_normals {
                assert_eq!(n.len(), p.positions.len());
            }
            for mode in [NormalMode::Average, NormalMode::Area, NormalMode::Angle] {
                let options = NormalOptions {
                    mode,
                    ..Default::default()
                };
                let mesh = p.to_mesh(&options, true);
                assert_eq!(mesh.validate(), Ok(()));
                for n in &mesh.normals {
                    let len = n.iter().map(|c| c * c).sum::<f32>().sqrt();
                    assert!((len - 1.0).abs() < 1e-5, "{}: {n:?}", p.name);
                }
            }
        }
    }

    use crate::mesh::NormalMode;

    #[test]
    fn triangle_counts_match_the_shared_table() {
        for (file, tris) in [
            ("cube_tinyobj/cube.obj", 12),
            ("cornell_tobj/cornell_box.obj", 36),
            ("cornell_mcguire/CornellBox-Original.obj", 36),
            ("spot/spot_triangulated.obj", 5856),
            ("hard/regr01.obj", 2710),
            ("hard/concave_polygon.obj", 64),
            ("hard/issue-319-002.obj", 14),
            ("hard/catmark_torus_creases0.obj", 64),
        ] {
            let m = load(file);
            assert_eq!(m.triangle_count(), tris, "{file}");
            check_parts(&m);
        }
    }

    #[test]
    fn cube_groups_and_materials() {
        let m = load("cube_tinyobj/cube.obj");
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        let names: Vec<&str> = m.parts.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "front cube",
                "back  cube",
                "right cube",
                "top cube",
                "left cube",
                "bottom cube"
            ]
        );
        // `g back  cube` has no usemtl: it keeps white.
        let back = part(&m, "back  cube")
            .material
            .as_ref()
            .map(|m| m.name.as_str());
        assert_eq!(back, Some("white"));
        let red = material(&m, "red");
        assert_eq!(
            (red.ka, red.kd, red.ks),
            ([0.0; 3], [1.0, 0.0, 0.0], [0.0; 3])
        );
        assert_eq!((red.shininess, red.emission, red.illum), (None, None, None));
        // Quad f 4 3 7 8 → (4, 3, 7), (4, 7, 8): 4 vertices, 2 triangles.
        let right = part(&m, "right cube");
        assert_eq!(right.positions.len(), 4);
        assert_eq!(right.indices, vec![0, 1, 2, 0, 2, 3]);
        assert_eq!(right.positions[0], [2.0, 2.0, 2.0]);
        assert_eq!(right.file_normals, None);
    }

    #[test]
    fn cornell_light_has_its_ke() {
        let m = load("cornell_mcguire/CornellBox-Original.obj");
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        let light = material(&m, "light");
        assert_eq!(light.emission, Some([17.0, 12.0, 4.0]));
        assert_eq!(light.ka, [0.78; 3]);
        assert_eq!(light.kd, [0.78; 3]);
        assert_eq!(light.ks, [0.0; 3]);
        assert_eq!(light.shininess, Some(10.0));
        assert_eq!(light.illum, Some(2));
        assert_eq!(material(&m, "floor").emission, Some([0.0; 3]));
        let used: HashSet<&str> = m
            .parts
            .iter()
            .filter_map(|p| p.material.as_ref().map(|m| m.name.as_str()))
            .collect();
        assert_eq!(used.len(), 8);
    }

    #[test]
    fn tobj_cornell_box_reads_both_mtllibs() {
        let m = load("cornell_tobj/cornell_box.obj");
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        assert_eq!(
            material(&m, "white").emission,
            Some([1.0; 3]),
            "inline comment"
        );
        assert_eq!(material(&m, "light").ka, [20.0; 3]);
        // Blue is only on the front wall, whose face is commented out.
        assert!(m.parts.iter().all(|p| p.name != "front_wall"));
        let mut w = Vec::new();
        let mtl2 = load_mtl(&data("cornell_tobj/cornell_box2.mtl"), &mut w)
            .ok()
            .flatten();
        let blue = mtl2.and_then(|mats| mats.into_iter().find(|m| m.name == "blue"));
        assert_eq!(blue.and_then(|b| b.shininess), Some(10.0));
        assert!(w.is_empty(), "{w:?}");
        assert_eq!(material(&m, "red").illum, Some(2));
        assert_eq!(material(&m, "green").kd, [0.0, 1.0, 0.0]);
        assert_eq!(part(&m, "light").triangle_count(), 2);
    }

    #[test]
    fn latin1_file_loads_with_a_warning() {
        let m = load("hard/regr01.obj");
        let utf8: Vec<&String> = m
            .warnings
            .iter()
            .filter(|w| w.contains("not valid UTF-8"))
            .collect();
        assert_eq!(utf8.len(), 2, "OBJ and MTL: {:?}", m.warnings);
        assert!(utf8[0].starts_with(&data("hard/regr01.obj").display().to_string()));
        assert!(
            !m.warnings.iter().any(|w| w.contains("not defined")),
            "{:?}",
            m.warnings
        );
        // Terraindæk, with æ (0xE6 in ISO-8859-1) replaced the same way in OBJ and MTL.
        let terrain = material(&m, "Terraind\u{FFFD}k");
        assert_eq!(terrain.kd, [0.4, 0.3, 0.3]);
        assert_eq!(terrain.shininess, Some(0.0));
    }

    #[test]
    fn concave_polygon_keeps_its_single_normal() {
        let m = load("hard/concave_polygon.obj");
        assert_eq!(m.parts.len(), 1);
        let p = &m.parts[0];
        let normals = p.file_normals.as_deref();
        assert!(normals.is_some_and(|n| n.iter().all(|&v| v == [1.0, 0.0, -0.0])));
        let mat = material(&m, "test");
        assert_eq!(mat.shininess, Some(400.0));
        assert_eq!(mat.kd, [0.141176, 0.184314, 0.411765]);
        let mesh = p.to_mesh(&NormalOptions::default(), true);
        assert!(mesh.normals.iter().all(|&n| n == [1.0, 0.0, 0.0]));
    }

    #[test]
    fn dangling_normal_indices_are_ignored_with_a_warning() {
        let m = load("hard/catmark_torus_creases0.obj");
        assert!(m.warnings.iter().any(|w| w.contains("no vt or vn")));
        assert!(m.parts.iter().all(|p| p.file_normals.is_none()));
    }

    #[test]
    fn spot_is_closed_and_issue_319_is_not() {
        let spot = load("spot/spot_triangulated.obj");
        assert_eq!(spot.parts.len(), 1);
        let mesh = spot.parts[0].to_mesh(&NormalOptions::default(), true);
        assert!(mesh.is_closed());
        let ngons = load("hard/issue-319-002.obj");
        assert!(ngons.warnings.is_empty(), "{:?}", ngons.warnings);
        assert!(
            !ngons.parts[0]
                .to_mesh(&NormalOptions::default(), false)
                .is_closed()
        );
    }

    #[test]
    fn errors_name_the_file_and_line() {
        let e = load_obj(&data("hard")).map(|_| ()).unwrap_err();
        assert!(matches!(e, MeshError::Directory { .. }));
        assert!(
            e.to_string()
                .ends_with("hard: is a directory, not an OBJ file"),
            "{e}"
        );
        let e = load_obj(&data("nope.obj")).map(|_| ()).unwrap_err();
        assert!(matches!(e, MeshError::Read { .. }), "{e}");
        assert!(
            e.to_string()
                .starts_with(&data("nope.obj").display().to_string())
        );
        assert!(!e.to_string().contains('\n'));

        let v3 = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        let cases = [
            ("", "test.obj: has no faces"),
            ("v 1 2 3\n# no faces\n", "test.obj: has no faces"),
            ("f 1 2 3\n", "test.obj:1: vertex index 1 out of range"),
            (
                &format!("{v3}f 1 2 4\n"),
                "test.obj:4: vertex index 4 out of range",
            ),
            (
                &format!("{v3}f 0 1 2\n"),
                "test.obj:4: vertex index 0 out of range",
            ),
            (
                &format!("{v3}f -1 -2 -4\n"),
                "test.obj:4: vertex index -4 out of range",
            ),
            (
                &format!("{v3}vn 0 0 1\nf 1//1 2//2 3//1\n"),
                "test.obj:5: normal index 2",
            ),
            (&format!("{v3}f 1 2 x\n"), "test.obj:4: bad index \"x\""),
            (
                &format!("{v3}f 1/2/3/4 2 3\n"),
                "test.obj:4: bad face vertex",
            ),
            (
                &format!("{v3}f //1 2 3\n"),
                "test.obj:4: face vertex \"//1\" has no position",
            ),
            ("v 1 2\n", "test.obj:1: a vertex position needs 3 numbers"),
            ("v 1 2 3 0\n", "test.obj:1: vertex position is not finite"),
            ("v 1 2 1e39\n", "test.obj:1: vertex position is not finite"),
            ("v 1 2 3 4 5\n", "test.obj:1: a vertex has 3, 4"),
            ("vt x\n", "test.obj:1: bad texture coordinate"),
            ("vn 1 0\n", "test.obj:1: a normal needs 3 numbers"),
            (
                &format!("{v3}f 1 2 99999999999999999999999\n"),
                "test.obj:4: bad index",
            ),
            (
                &format!("{v3}vt 0 0\nf 1/-9223372036854775808 2/1 3/1\n"),
                "test.obj:5: texcoord index",
            ),
        ];
        for (text, want) in cases {
            match parse(text) {
                Ok(m) => panic!("{text:?} loaded: {m:?}"),
                Err(e) => assert!(e.to_string().starts_with(want), "{text:?}: {e}"),
            }
        }
    }

    #[test]
    fn indices_relative_polygons_and_dropped_elements() {
        let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -0.5 1 0 2\n\
                    f -5 -4 -3 -2 -1 # pentagon, relative, w = 2 on the last\n\
                    f 1 2\nl 1 2 3\np 1\ns off\n";
        let m = match parse(text) {
            Ok(m) => m,
            Err(e) => panic!("{e}"),
        };
        let p = &m.parts[0];
        assert_eq!(p.name, "unnamed_object");
        // Fan (0, 1, 2), (0, 2, 3), (0, 3, 4).
        assert_eq!(p.indices, vec![0, 1, 2, 0, 2, 3, 0, 3, 4]);
        assert_eq!(p.positions[4], [-0.25, 0.5, 0.0]);
        assert_eq!(m.warnings.len(), 2, "{:?}", m.warnings);
        let mesh = p.to_mesh(&NormalOptions::default(), true);
        assert!(mesh.normals.iter().all(|&n| n == [0.0, 0.0, 1.0]));
    }

    #[test]
    fn one_vertex_per_distinct_corner_and_parts_at_objects() {
        let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvn 0 0 1\n\
                    f 1/1 2/1 3/1 4/1\n\
                    f 1/2 2/1 3/1 # the same position, another texcoord: a vertex of its own\n\
                    f 1/1/1 2/1 3/1 # a normal makes another corner too\n\
                    o second\nf 3/1 2/1 1/1\n";
        let m = match parse(text) {
            Ok(m) => m,
            Err(e) => panic!("{e}"),
        };
        assert_eq!(m.parts.len(), 2);
        let p = &m.parts[0];
        assert_eq!(p.name, "unnamed_object");
        assert_eq!(p.indices, vec![0, 1, 2, 0, 2, 3, 4, 1, 2, 5, 1, 2]);
        assert_eq!(p.positions.len(), 6);
        assert_eq!((p.positions[4], p.positions[5]), ([0.0; 3], [0.0; 3]));
        // One corner of six has a normal: the part's file normals are dropped, with a warning.
        assert_eq!(p.file_normals, None);
        assert!(
            m.warnings.iter().any(|w| w.contains("only some corners")),
            "{:?}",
            m.warnings
        );
        // A new part numbers its vertices from 0, in order of first use.
        let q = &m.parts[1];
        assert_eq!(q.name, "second");
        assert_eq!(q.indices, vec![0, 1, 2]);
        assert_eq!(
            q.positions,
            vec![[1.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0; 3]]
        );
    }

    #[test]
    fn objects_groups_and_missing_mtl() {
        let dir = match tempfile::tempdir() {
            Ok(d) => d,
            Err(e) => panic!("{e}"),
        };
        let text = "mtllib missing.mtl\nmtllib real.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n\
                    o first\nusemtl nowhere\nf 1 2 3\ng   second part  \nusemtl shiny\nf 3 2 1\n\
                    usemtl dull\nf 1 3 2\n";
        let mtl = "newmtl shiny\nKd 0.5\nKs 1 1 1\nNs 64\nKe xyz 1 2 3\nd 0.5\n\
                   newmtl dull\nKa 0.1 0.2 0.3\n";
        assert!(std::fs::write(dir.path().join("real.mtl"), mtl).is_ok());
        let m = match parse_obj_bytes(text.as_bytes(), Path::new("x.obj"), Some(dir.path())) {
            Ok(m) => m,
            Err(e) => panic!("{e}"),
        };
        let names: Vec<&str> = m.parts.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["first", "second part", "second part"]);
        assert_eq!(m.parts[0].material, None);
        let shiny = m.parts[1].material.as_ref();
        assert_eq!(shiny.map(|s| s.kd), Some([0.5; 3]), "Kd r means r r r");
        assert_eq!(
            shiny.map(|s| (s.shininess, s.emission, s.illum)),
            Some((Some(64.0), None, None))
        );
        assert_eq!(
            m.parts[2].material.as_ref().map(|d| d.ka),
            Some([0.1, 0.2, 0.3])
        );
        let w = m.warnings.join("\n");
        assert!(w.contains("missing.mtl: MTL not found"), "{w}");
        assert!(w.contains("material \"nowhere\" is not defined"), "{w}");
        assert!(
            w.contains("real.mtl:5: Ke xyz: spectral and CIE XYZ colours are not read"),
            "{w}"
        );
        assert_eq!(m.warnings.len(), 3, "{w}");
    }

    #[test]
    fn word_count_counts_as_split_whitespace_does() {
        for text in [
            "",
            " 1 2 3",
            "1\t2\x0b3\x0c4\r5",
            "1 2 # 3 4",
            "1 2 #3",
            "1/2/3 4//5 -1",
            "  \u{a0}1\u{2003}2 é 3 ",
            "1 2\u{85}3#x 4",
        ] {
            let want = text
                .split_whitespace()
                .take_while(|w| !w.starts_with('#'))
                .count();
            assert_eq!(word_count(text), want, "{text:?}");
        }
    }

    fn mtl(text: &str) -> Result<Vec<ObjMaterial>, MeshError> {
        parse_mtl(
            Cursor::new(text.as_bytes()),
            Path::new("a.mtl"),
            &mut Vec::new(),
        )
    }

    #[test]
    fn mtl_values_are_checked_as_the_scene_format_checks_them() {
        let cases = [
            (
                "Kd nan 0 0",
                "a.mtl:2: Kd: NaN is not allowed here: numbers must be finite",
            ),
            ("Ka nan 1 1", "a.mtl:2: Ka: NaN is not allowed"),
            ("Ke inf 0 0", "a.mtl:2: Ke: inf is not allowed"),
            ("Kd 1e39 0 0", "a.mtl:2: Kd: 1e39 is beyond f32"),
            ("Kd 1e31", "a.mtl:2: Kd: 1e31 is too large"),
            ("Kd 1e-40 0 0", "a.mtl:2: Kd: 1e-40 is too small for f32"),
            ("Kd -1 0 0", "a.mtl:2: Kd: must not be negative (got -1)"),
            ("Ns -5", "a.mtl:2: Ns: must not be negative (got -5)"),
            ("Ns nan", "a.mtl:2: Ns: NaN is not allowed"),
            ("Ns 10 20", "a.mtl:2: Ns needs one number, not 2"),
            ("Ns", "a.mtl:2: Ns needs one number, not 0"),
            (
                "Kd 1 0 0 1",
                "a.mtl:2: Kd needs 3 numbers (r g b) or 1 (for all three), not 4",
            ),
            (
                "Kd 1 2",
                "a.mtl:2: Kd needs 3 numbers (r g b) or 1 (for all three), not 2",
            ),
            ("Ks", "a.mtl:2: Ks needs 3 numbers"),
            ("Kd 1 x 0", "a.mtl:2: Kd: \"x\" is not a number"),
            (
                "illum 300",
                "a.mtl:2: illum must be a whole number from 0 to 10 (got \"300\")",
            ),
            (
                "illum 11",
                "a.mtl:2: illum must be a whole number from 0 to 10",
            ),
            (
                "illum -1",
                "a.mtl:2: illum must be a whole number from 0 to 10",
            ),
        ];
        for (line, want) in cases {
            match mtl(&format!("newmtl m\n{line}\n")) {
                Ok(m) => panic!("{line:?} was accepted: {m:?}"),
                Err(e) => assert!(e.to_string().starts_with(want), "{line:?}: {e}"),
            }
        }
        // A statement before any newmtl is checked too.
        assert!(mtl("Kd nan 0 0\nnewmtl m\n").is_err());
        let ok = mtl(
            "newmtl m\nKd 0.5\nKs 1 1 1 # white\nNs 0\nillum 10\nKe 0 0 0\nKd -0 1e30 1.2e-38\n",
        );
        let m = match ok {
            Ok(mut list) => list.remove(0),
            Err(e) => panic!("{e}"),
        };
        assert_eq!(m.kd, [0.0, 1e30, 1.2e-38]);
        assert_eq!(
            (m.ks, m.shininess, m.illum),
            ([1.0; 3], Some(0.0), Some(10))
        );
        assert_eq!(m.emission, Some([0.0; 3]));
    }

    #[test]
    fn an_mtl_named_a_thousand_times_is_read_once() {
        let dir = match tempfile::tempdir() {
            Ok(d) => d,
            Err(e) => panic!("{e}"),
        };
        assert!(std::fs::write(dir.path().join("a.mtl"), "newmtl red\nKd 1 0 0\n").is_ok());
        let mut text = "mtllib a.mtl\nmtllib ./a.mtl\n".repeat(500);
        text.push_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n");
        let reads = std::cell::Cell::new(0);
        let loader = |p: &Path, w: &mut Vec<String>| {
            reads.set(reads.get() + 1);
            load_mtl(&dir.path().join(p), w)
        };
        let (mut warnings, mut mtl_warnings) = (Vec::new(), Vec::new());
        let built = build_obj(
            &mut Cursor::new(text.as_bytes()),
            Path::new("x.obj"),
            Some(dir.path()),
            &mut warnings,
            &mut mtl_warnings,
            loader,
        );
        let built = match built {
            Ok(b) => b,
            Err(e) => panic!("{e}"),
        };
        assert_eq!(reads.get(), 1);
        assert_eq!(built.materials.list.len(), 1);
        assert_eq!(built.parts[0].material_id, Some(0));
    }

    #[test]
    fn a_later_mtl_takes_a_name_back_when_named_again() {
        let dir = match tempfile::tempdir() {
            Ok(d) => d,
            Err(e) => panic!("{e}"),
        };
        let write = |name: &str, kd: &str| {
            assert!(std::fs::write(dir.path().join(name), format!("newmtl m\nKd {kd}\n")).is_ok())
        };
        write("a.mtl", "1 0 0");
        write("b.mtl", "0 1 0");
        let text = "mtllib a.mtl\nmtllib b.mtl\nmtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n\
                    usemtl m\nf 1 2 3\n";
        let m = match parse_obj_bytes(text.as_bytes(), Path::new("x.obj"), Some(dir.path())) {
            Ok(m) => m,
            Err(e) => panic!("{e}"),
        };
        assert_eq!(
            m.parts[0].material.as_ref().map(|m| m.kd),
            Some([1.0, 0.0, 0.0])
        );
    }

    const SMALL_OBJ: &str = "mtllib a.mtl\n# comment\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 1\n\
        vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\no quad\nusemtl m\nf 1/1/1 2/2/1 3/3/1 4//1\n\
        g tri\nf -4 -3 -2\nf 1 3 4 2\n";

    /// Lines built from OBJ and MTL words, to reach deeper than random bytes do.
    fn token_soup() -> impl Strategy<Value = String> {
        let word = prop::sample::select(vec![
            "v",
            "vt",
            "vn",
            "f",
            "l",
            "p",
            "o",
            "g",
            "s",
            "usemtl",
            "mtllib",
            "newmtl",
            "Kd",
            "Ka",
            "Ke",
            "Ns",
            "illum",
            "map_Kd",
            "d",
            "#",
            "0",
            "1",
            "2",
            "-1",
            "-2",
            "3",
            "1.5",
            "-0",
            "nan",
            "inf",
            "1e39",
            "1/1",
            "1//1",
            "1/1/1",
            "-1/-1/-1",
            "//",
            "/",
            "1/",
            "9223372036854775807",
            "-9223372036854775808",
            "4294967296",
            "1/2/3/4",
            "é",
            "\t",
        ]);
        prop::collection::vec(prop::collection::vec(word, 0..8), 0..30).prop_map(|lines| {
            lines
                .iter()
                .map(|l| l.join(" "))
                .collect::<Vec<_>>()
                .join("\n")
        })
    }

    fn check_ok(result: Result<ObjModel, MeshError>) -> Result<(), TestCaseError> {
        match result {
            Ok(m) => {
                prop_assert!(!m.parts.is_empty());
                for p in &m.parts {
                    prop_assert!(p.triangle_count() > 0);
                    prop_assert!(p.indices.iter().all(|&i| (i as usize) < p.positions.len()));
                    let mesh = p.to_mesh(&NormalOptions::default(), true);
                    prop_assert!(mesh.validate().is_ok());
                }
            }
            Err(e) => prop_assert!(!e.to_string().contains('\n')),
        }
        Ok(())
    }

    /// An MTL parses, or fails with one line naming the file; every accepted value is one the
    /// scene format accepts.
    fn check_mtl(bytes: &[u8]) -> Result<(), TestCaseError> {
        let mut w = Vec::new();
        match parse_mtl(Cursor::new(bytes), Path::new("r.mtl"), &mut w) {
            Ok(list) => {
                for m in list {
                    let colours = [m.ka, m.kd, m.ks, m.emission.unwrap_or_default()];
                    for c in colours.iter().flatten() {
                        prop_assert!(crate::numbers::colour(*c).is_ok(), "{c}");
                    }
                    prop_assert!(m.shininess.is_none_or(|n| n.is_finite() && n >= 0.0));
                    prop_assert!(m.illum.is_none_or(|i| i <= 10));
                }
            }
            Err(e) => {
                let e = e.to_string();
                prop_assert!(e.starts_with("r.mtl:") && !e.contains('\n'), "{e}");
            }
        }
        prop_assert!(w.iter().all(|w| !w.contains('\n')));
        Ok(())
    }

    proptest! {
        // PROPTEST_CASES=N runs N cases instead (a long fuzzing run; see the README).
        #![proptest_config(ProptestConfig::with_cases(
            std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(512)
        ))]

        #[test]
        fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
            check_ok(parse_obj_bytes(&bytes, Path::new("r.obj"), None))?;
            check_mtl(&bytes)?;
        }

        #[test]
        fn mutated_obj_never_panics(
            edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>(), 0..3u8), 1..8)
        ) {
            let mut bytes = SMALL_OBJ.as_bytes().to_vec();
            for (at, byte, op) in edits {
                let i = at.index(bytes.len() + 1);
                match op {
                    0 if i < bytes.len() => bytes[i] = byte,
                    1 => bytes.insert(i, byte),
                    _ if i < bytes.len() => { bytes.remove(i); }
                    _ => bytes.push(byte),
                }
            }
            check_ok(parse_obj_bytes(&bytes, Path::new("m.obj"), None))?;
        }

        #[test]
        fn token_soup_never_panics(text in token_soup()) {
            check_ok(parse(&text))?;
            check_mtl(text.as_bytes())?;
        }
    }

    #[test]
    fn the_unmutated_small_obj_loads() {
        let m = match parse(SMALL_OBJ) {
            Ok(m) => m,
            Err(e) => panic!("{e}"),
        };
        assert_eq!(m.triangle_count(), 2 + 1 + 2);
        assert_eq!(m.parts[0].file_normals.as_ref().map(Vec::len), Some(4));
    }
}
