//! The OBJ's statements checked and its parts built: fan triangulation, a new part at each
//! `o`/`g` and each change of material, one vertex per distinct corner.

use std::collections::HashSet;
use std::io::{BufRead, Seek};
use std::path::Path;
use std::str::FromStr;

use crate::escape;
use crate::files::ReadError;

use super::mtl::Materials;
use super::parse::{Lines, floats, resolve, rest_of, show, word_count};
use super::{MAX_OBJ_TRIANGLES, MeshError, ObjMaterial};

/// One part as the builder leaves it: vertices in order of first use, and the corners that had
/// a `vn` (all of them, or the part's file normals are dropped).
pub(super) struct BuiltPart {
    pub(super) name: String,
    pub(super) positions: Vec<[f32; 3]>,
    pub(super) normals: Vec<[f32; 3]>,
    pub(super) indices: Vec<u32>,
    pub(super) material_id: Option<usize>,
}

pub(super) struct BuiltObj {
    pub(super) parts: Vec<BuiltPart>,
    pub(super) materials: Materials,
    /// Each `usemtl` name once, in order of first use.
    pub(super) used_materials: Vec<String>,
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

/// Checks an OBJ line by line (see the module documentation) and builds its parts: fan
/// triangulation, a new part at each `o`/`g` and each change of material, one vertex per
/// distinct corner. `load_mtl` is called for each MTL file the first time a `mtllib` names it,
/// with its own warning list; its errors end the load.
pub(super) fn build_obj<R: BufRead + Seek>(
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
