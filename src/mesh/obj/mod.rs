//! Wavefront OBJ + MTL loading.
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
//! The parts are those of `tobj`'s `single_index` models: faces are triangulated as fans (a face
//! v0, v1, …, vn gives (v0, vᵢ, vᵢ₊₁)); an `o` or `g` line, and a `usemtl` that changes the
//! material, starts a new part; each part has one vertex per distinct `v/vt/vn` corner, in order
//! of first use. `mtllib` files are read when their line is reached, so a `usemtl` finds the
//! materials of the files named above it (a later file's material of the same name wins). Each
//! MTL file is read and parsed once, however many `mtllib` lines name it.
//!
//! MTL files are checked as strictly as scenes: `Ka`, `Kd`, `Ks`, `Ke` take 1 or 3 numbers
//! (`Kd r` means `Kd r r r`, as the MTL format says), each a colour as the scene format accepts
//! it (finite in f32, 0 to 1e30, see [`crate::scene::limits`]), `Ns` a number ≥ 0, `illum` a
//! whole number 0 to 10; anything else there is an error naming the MTL file and line. The
//! spectral and CIE XYZ colour forms, and statements vkshade does not use (`Ni`, `d`, texture
//! maps, …), are ignored (with a warning for the colour forms).
//!
//! The files: `parse.rs` reads lines and words (for both formats), `mtl.rs` reads MTL files,
//! `build.rs` checks the OBJ's statements and builds its parts, this file puts the model together.

mod build;
mod mtl;
mod parse;
#[cfg(test)]
mod tests;

use std::io::{BufRead, BufReader, Cursor, Seek};
use std::path::{Path, PathBuf};

use crate::escape;
use crate::files::{self, ReadError};

use super::Mesh;
use super::normals::{NormalOptions, smooth_normals};
use build::build_obj;
use mtl::load_mtl;
pub use mtl::parse_mtl;
use parse::show;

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
