//! Wavefront OBJ + MTL loading: the OBJ is parsed here, MTL files by the `tobj` crate.
//!
//! The bytes are read here, decoded as UTF-8 **lossily** (a file that is not valid UTF-8, such
//! as one with Latin-1 material names, loads with a warning; each invalid byte sequence becomes
//! U+FFFD, the same way in the OBJ and its MTL, so names still match), and checked line by line.
//! Loading is total: every input gives a model or a one-line error, never a panic.
//! - every `v`, `vt`, `vn` line is parsed (numbers end at an inline `#` comment); `v` with `w`
//!   has `w` divided out, colours are dropped, and every coordinate of `v` must be finite;
//! - every face index is resolved to an in-range element (negative indices count back from the
//!   last element read so far; an index must refer to an element on an earlier line; 0 is an
//!   error); vt/vn indices in a file that has no `vt`/`vn` line at all are dropped with a
//!   warning (some exporters write `v/vt/vn` anyway);
//! - faces with fewer than 3 vertices, `l` and `p` lines are dropped (with a warning);
//! - comments and unknown statements are left out.
//!
//! The parts are then built as `tobj` builds its `single_index` models (vkshade handed the
//! checked file to `tobj` before; this builder gave the same parts, bit for bit, on every test
//! mesh and 300 random files when it replaced that, at a third of the time): faces are triangulated as fans (a face v0, v1,
//! …, vn gives (v0, vᵢ, vᵢ₊₁)); an `o` or `g` line, and a `usemtl` that changes the material,
//! starts a new part; each part has one vertex per distinct `v/vt/vn` corner, in order of first
//! use. `mtllib` files are read when their line is reached, so a `usemtl` finds the materials of
//! the files named above it (a later file's material of the same name wins).
//!
//! MTL files get a check of their own before `tobj` parses them: colour, scalar and `illum`
//! statements that do not parse are dropped with a warning (`Kd r` means `Kd r r r`, as the MTL
//! format says), since `tobj` 4.0 panics on some of them (an MTL colour with fewer than three
//! numbers, `Kd 1 2`, hits an `unwrap`). No `catch_unwind` is used: the checks are the guard,
//! and property tests feed random and mutated files through them.

use std::collections::{HashMap, HashSet};
use std::fmt::Write as _;
use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use super::Mesh;
use super::normals::{NormalOptions, smooth_normals};

/// A failure to load an OBJ. `Display` is one line that starts with the file's path, followed by
/// `:line` where the line is known.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: is a directory, not an OBJ file", path.display())]
    Directory { path: PathBuf },
    #[error("{}: has no faces (an OBJ needs at least one face of 3 or more vertices)", path.display())]
    NoFaces { path: PathBuf },
    #[error("{}:{line}: {message}", path.display())]
    Syntax {
        path: PathBuf,
        line: usize,
        message: String,
    },
    /// An error reported by `tobj` itself, which gives no line number.
    #[error("{}: {message}", path.display())]
    Invalid { path: PathBuf, message: String },
}

/// A material from an MTL file, as the Phong model of the notes uses it.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjMaterial {
    pub name: String,
    /// `Ka`, (0, 0, 0) when the MTL has none.
    pub ka: [f32; 3],
    /// `Kd`, (0, 0, 0) when the MTL has none.
    pub kd: [f32; 3],
    /// `Ks`, (0, 0, 0) when the MTL has none.
    pub ks: [f32; 3],
    /// `Ns`, the Phong exponent.
    pub shininess: Option<f32>,
    /// `Ke`, the emitted colour (tobj's `Material::emissive`).
    pub emission: Option<[f32; 3]>,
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
}

/// Loads an OBJ file and the MTL files it names (relative to the OBJ's folder).
///
/// Errors: the path is a directory or cannot be read, the file has no face, a face index is 0,
/// out of range or not a number, or a `v`/`vt`/`vn` statement is malformed (see the module
/// documentation for exactly what is checked). A missing or malformed MTL, or an unknown
/// material, is only a warning.
pub fn load_obj(path: &Path) -> Result<ObjModel, MeshError> {
    if path.is_dir() {
        return Err(MeshError::Directory {
            path: path.to_owned(),
        });
    }
    let bytes = std::fs::read(path).map_err(|source| MeshError::Read {
        path: path.to_owned(),
        source,
    })?;
    let dir = path.parent().unwrap_or(Path::new(""));
    parse_obj_bytes(&bytes, path, Some(dir))
}

/// Parses OBJ bytes as [`load_obj`] does; `path` is only used in messages. MTL files are read
/// from `mtl_dir`, or not at all (with a warning) when it is `None`. Never panics.
pub fn parse_obj_bytes(
    bytes: &[u8],
    path: &Path,
    mtl_dir: Option<&Path>,
) -> Result<ObjModel, MeshError> {
    let mut warnings = Vec::new();
    let text = decode(bytes, path, &mut warnings);
    let mut mtl_warnings = Vec::new();
    let loader = |mtl: &Path, w: &mut Vec<String>| -> tobj::MTLLoadResult {
        let Some(dir) = mtl_dir else {
            w.push(format!(
                "{}: MTL {} not loaded (no folder to read it from)",
                path.display(),
                mtl.display()
            ));
            return Err(tobj::LoadError::OpenFileFailed);
        };
        load_mtl(&dir.join(mtl), w)
    };
    let built = build_obj(&text, path, &mut warnings, &mut mtl_warnings, loader)?;
    // The MTL files' warnings follow the OBJ's own, whatever line named them.
    warnings.append(&mut mtl_warnings);
    let materials = built.materials;
    let known: HashSet<&str> = materials.iter().map(|m| m.name.as_str()).collect();
    for name in &built.used_materials {
        if !known.contains(name.as_str()) {
            warnings.push(format!(
                "{}: material {} is not defined in any loaded MTL",
                path.display(),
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
                    path.display(),
                    show(&part.name)
                ));
            }
            None
        };
        let material = part
            .material_id
            .and_then(|id| materials.get(id))
            .map(|m| ObjMaterial {
                name: m.name.clone(),
                ka: m.ambient.unwrap_or_default(),
                kd: m.diffuse.unwrap_or_default(),
                ks: m.specular.unwrap_or_default(),
                shininess: m.shininess,
                emission: m.emissive,
                illum: m.illumination_model,
            });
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

/// Lossy UTF-8 decoding, with a warning naming the first line that is not valid UTF-8, and
/// without a leading byte-order mark.
fn decode(bytes: &[u8], path: &Path, warnings: &mut Vec<String>) -> String {
    if let Err(e) = std::str::from_utf8(bytes) {
        let line = 1 + bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        warnings.push(format!(
            "{}:{line}: not valid UTF-8; decoded lossily (invalid bytes became U+FFFD)",
            path.display()
        ));
    }
    let text = String::from_utf8_lossy(bytes);
    text.strip_prefix('\u{feff}').unwrap_or(&text).to_owned()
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
    materials: Vec<tobj::Material>,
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
    list: Vec<tobj::Material>,
    by_name: HashMap<String, usize>,
}

/// Checks an OBJ line by line (see the module documentation) and builds its parts: fan
/// triangulation, a new part at each `o`/`g` and each change of material, one vertex per
/// distinct corner. `load_mtl` is called for each `mtllib`, in file order, with its own
/// warning list.
fn build_obj(
    text: &str,
    path: &Path,
    warnings: &mut Vec<String>,
    mtl_warnings: &mut Vec<String>,
    load_mtl: impl Fn(&Path, &mut Vec<String>) -> tobj::MTLLoadResult,
) -> Result<BuiltObj, MeshError> {
    let (mut has_vt, mut has_vn) = (false, false);
    for l in text.lines() {
        match l.split_whitespace().next() {
            Some("vt") => has_vt = true,
            Some("vn") => has_vn = true,
            _ => {}
        }
    }
    let mut positions: Vec<[f32; 3]> = Vec::new();
    let mut normals: Vec<[f32; 3]> = Vec::new();
    let mut nvt = 0usize;
    let (mut short_faces, mut polylines, mut dangling) = (0usize, 0usize, false);
    let mut used_materials: Vec<String> = Vec::new();
    let mut materials = Materials::default();
    let mut parts = Vec::new();
    let mut part = PartBuilder::new();
    let mut face: Vec<Corner> = Vec::new();
    let mut refs: Vec<&str> = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let ln = k + 1;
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
                for w in words.take(2) {
                    f32::from_str(w).map_err(|_| err("bad texture coordinate".into()))?;
                    n += 1;
                }
                if n == 0 {
                    return Err(err("a texture coordinate needs 1 to 3 numbers".into()));
                }
                nvt += 1;
            }
            "vn" => {
                let n =
                    floats(&mut words, 3).ok_or_else(|| err("a normal needs 3 numbers".into()))?;
                normals.push([n[0], n[1], n[2]]);
            }
            "f" => {
                refs.clear();
                refs.extend(words);
                if refs.len() < 3 {
                    short_faces += 1;
                    continue;
                }
                face.clear();
                for &r in &refs {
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
                        path.display()
                    ));
                    continue;
                }
                match keyword {
                    "mtllib" => {
                        if let Ok((list, by_name)) = load_mtl(Path::new(name), mtl_warnings) {
                            let offset = materials.list.len();
                            materials.list.extend(list);
                            for (n, i) in by_name {
                                materials.by_name.insert(n, i + offset);
                            }
                        }
                    }
                    "usemtl" => {
                        if !used_materials.iter().any(|m| m == name) {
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
            path.display()
        ));
    }
    if polylines > 0 {
        warnings.push(format!(
            "{}: {polylines} line/point element(s) (l, p) ignored",
            path.display()
        ));
    }
    if dangling {
        warnings.push(format!(
            "{}: faces give texcoord or normal indices but the file has no vt or vn lines; ignored",
            path.display()
        ));
    }
    Ok(BuiltObj {
        parts,
        materials: materials.list,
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

/// Reads one MTL file, lossily decoded and checked; an error (with a warning) when it cannot be
/// read or `tobj` rejects it.
fn load_mtl(path: &Path, warnings: &mut Vec<String>) -> tobj::MTLLoadResult {
    if !path.is_file() {
        warnings.push(format!(
            "{}: MTL not found (or not a file); its materials are missing",
            path.display()
        ));
        return Err(tobj::LoadError::OpenFileFailed);
    }
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) => {
            warnings.push(format!("{}: cannot read MTL: {e}", path.display()));
            return Err(tobj::LoadError::ReadError);
        }
    };
    let text = decode(&bytes, path, warnings);
    parse_mtl_text(&text, path, warnings)
}

/// Checks an MTL line by line, rewrites it for `tobj` (see the module documentation) and parses
/// it; a `tobj` error is also pushed as a warning. Never panics.
fn parse_mtl_text(text: &str, path: &Path, warnings: &mut Vec<String>) -> tobj::MTLLoadResult {
    let mut out = String::with_capacity(text.len());
    for (k, line) in text.lines().enumerate() {
        let ln = k + 1;
        let mut words = line.split_whitespace().take_while(|w| !w.starts_with('#'));
        let Some(keyword) = words.next() else {
            continue;
        };
        let mut dropped = |what: &str| {
            warnings.push(format!(
                "{}:{ln}: {keyword} {what}; statement ignored",
                path.display()
            ));
        };
        match keyword {
            "newmtl" => match rest_of(line, keyword) {
                "" => {
                    dropped("without a name");
                    let _ = writeln!(out, "newmtl (unnamed, line {ln})");
                }
                name => _ = writeln!(out, "newmtl {name}"),
            },
            "Ka" | "Kd" | "Ks" | "Ke" => {
                let args: Vec<&str> = words.take(3).collect();
                let rgb: Option<Vec<f32>> = args.iter().map(|s| f32::from_str(s).ok()).collect();
                match rgb.as_deref() {
                    Some(&[r]) => _ = writeln!(out, "{keyword} {r} {r} {r}"),
                    Some(&[r, g, b]) => _ = writeln!(out, "{keyword} {r} {g} {b}"),
                    _ => dropped("needs 1 or 3 numbers (spectral and xyz forms are not read)"),
                }
            }
            "Ns" | "Ni" | "d" => match words.next().map(f32::from_str) {
                Some(Ok(x)) => _ = writeln!(out, "{keyword} {x}"),
                _ => dropped("needs a number"),
            },
            "illum" => match words.next().map(u8::from_str) {
                Some(Ok(x)) => _ = writeln!(out, "illum {x}"),
                _ => dropped("needs a number 0 to 255"),
            },
            "map_Ka" | "map_Kd" | "map_Ks" | "map_Bump" | "map_bump" | "map_Ns" | "map_ns"
            | "map_NS" | "bump" | "map_d" => match rest_of(line, keyword) {
                "" => dropped("without a file name"),
                name => _ = writeln!(out, "{keyword} {name}"),
            },
            _ => {}
        }
    }
    let result = tobj::load_mtl_buf(&mut Cursor::new(out));
    if let Err(e) = &result {
        warnings.push(format!(
            "{}: MTL rejected by tobj ({e}); its materials are missing",
            path.display()
        ));
    }
    result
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
        let mtl2 = load_mtl(&data("cornell_tobj/cornell_box2.mtl"), &mut w).ok();
        let blue = mtl2.and_then(|(mats, _)| mats.into_iter().find(|m| m.name == "blue"));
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
        let mtl = "newmtl shiny\nKd 0.5\nKs 1 1 1\nNs 64\nKe 1 2\nillum 300\n\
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
        assert!(w.contains("real.mtl:5: Ke needs 1 or 3 numbers"), "{w}");
        assert!(w.contains("real.mtl:6: illum needs a number"), "{w}");
        assert_eq!(m.warnings.len(), 4, "{w}");
    }

    #[test]
    fn tobj_panics_on_a_short_colour_and_our_check_does_not() {
        // The reason for checking MTL lines before tobj sees them (tobj 4.0.5, parse_float3).
        let raw = std::panic::catch_unwind(|| {
            tobj::load_mtl_buf(&mut Cursor::new("newmtl a\nKd 1 2\n")).map(|_| ())
        });
        assert!(raw.is_err(), "tobj no longer panics here: {raw:?}");
        let mut warnings = Vec::new();
        let ours = parse_mtl_text(
            "newmtl a\nKd 1 2\nKs 1\n",
            Path::new("a.mtl"),
            &mut warnings,
        );
        let ks = ours
            .ok()
            .and_then(|(m, _)| m.first().and_then(|m| m.specular));
        assert_eq!(ks, Some([1.0; 3]));
        assert_eq!(warnings.len(), 1);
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

    proptest! {
        // PROPTEST_CASES=N runs N cases instead (a long fuzzing run; see the README).
        #![proptest_config(ProptestConfig::with_cases(
            std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(512)
        ))]

        #[test]
        fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
            check_ok(parse_obj_bytes(&bytes, Path::new("r.obj"), None))?;
            let mut w = Vec::new();
            let _ = parse_mtl_text(&String::from_utf8_lossy(&bytes), Path::new("r.mtl"), &mut w);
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
            let mut w = Vec::new();
            let _ = parse_mtl_text(&text, Path::new("s.mtl"), &mut w);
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
