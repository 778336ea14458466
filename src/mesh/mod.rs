//! Triangle meshes with per-vertex normals, the primitives vkshade generates, normals computed
//! as the notes define them, and OBJ/MTL loading.

mod draw_order;
pub mod layout;
mod normals;
mod obj;
mod primitives;
mod sphere;

use std::collections::HashMap;

pub use layout::VertexLayout;
pub use normals::{
    FALLBACK_NORMAL, FlatFaces, FlatMesh, NormalMode, NormalOptions, face_normal, face_normal_f32,
    flat_faces, flat_shaded, smooth_normals,
};
pub use obj::{
    MAX_LINE_BYTES, MeshError, ObjMaterial, ObjModel, ObjPart, load_obj, parse_mtl, parse_obj_bytes,
};
pub use primitives::{ICOSPHERE_MAX_SUBDIVISIONS, cube, icosphere, plane, torus};
pub use sphere::uv_sphere;

/// An indexed triangle mesh. Triangles are counter-clockwise seen from outside.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<[f32; 3]>,
    /// One unit normal per vertex.
    pub normals: Vec<[f32; 3]>,
    /// Three indices per triangle.
    pub indices: Vec<u32>,
}

/// What [`Mesh::validate`] found wrong with a mesh.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum InvalidMesh {
    #[error("{positions} positions but {normals} normals")]
    NormalCount { positions: usize, normals: usize },
    #[error("{0} indices is not a whole number of triangles")]
    PartialTriangle(usize),
    #[error("triangle {triangle} uses vertex {index}, but there are only {vertices} vertices")]
    IndexOutOfRange {
        triangle: usize,
        index: u32,
        vertices: usize,
    },
}

/// An axis-aligned bounding box in model space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// The lowest corner.
    pub min: glam::DVec3,
    /// The highest corner.
    pub max: glam::DVec3,
}

impl Mesh {
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// The box around every position; `None` without positions.
    pub fn bounds(&self) -> Option<Bounds> {
        let corner = |p: &[f32; 3]| glam::DVec3::from_array(p.map(f64::from));
        let first = corner(self.positions.first()?);
        let (min, max) = self.positions.iter().fold((first, first), |(lo, hi), p| {
            (lo.min(corner(p)), hi.max(corner(p)))
        });
        Some(Bounds { min, max })
    }

    /// The vertex buffer of a draw that reads positions and normals, in `layout`
    /// ([`VertexLayout::PositionNormal`], or [`VertexLayout::Outline`] whose normal is the
    /// smoothed one).
    pub fn interleaved(&self, layout: VertexLayout) -> Vec<f32> {
        match layout {
            VertexLayout::Position => layout::interleave(layout, &[&self.positions]),
            _ => layout::interleave(layout, &[&self.positions, &self.normals]),
        }
    }

    /// Checks what the rest of vkshade relies on: one normal per position, whole triangles, and
    /// every index < the number of vertices. (Normals are not checked for unit length.)
    pub fn validate(&self) -> Result<(), InvalidMesh> {
        if self.positions.len() != self.normals.len() {
            return Err(InvalidMesh::NormalCount {
                positions: self.positions.len(),
                normals: self.normals.len(),
            });
        }
        if !self.indices.len().is_multiple_of(3) {
            return Err(InvalidMesh::PartialTriangle(self.indices.len()));
        }
        let vertices = self.positions.len();
        match self.indices.iter().position(|&i| i as usize >= vertices) {
            Some(k) => Err(InvalidMesh::IndexOutOfRange {
                triangle: k / 3,
                index: self.indices[k],
                vertices,
            }),
            None => Ok(()),
        }
    }

    /// Whether the surface is closed: every undirected edge, with vertices identified by welded
    /// position (bit-identical, −0.0 = +0.0, as in [`NormalOptions::weld`]), is used by exactly two
    /// triangles. Edges whose two ends weld to the same position (zero length) are ignored.
    /// `false` for a mesh without triangles, or with an index out of range or a partial triangle.
    /// A closed mesh can have its back faces culled.
    pub fn is_closed(&self) -> bool {
        if self.indices.is_empty()
            || !self.indices.len().is_multiple_of(3)
            || self
                .indices
                .iter()
                .any(|&i| i as usize >= self.positions.len())
        {
            return false;
        }
        let group = normals::weld_groups(&self.positions, true);
        let mut uses: HashMap<(u32, u32), u32> = HashMap::with_capacity(self.indices.len());
        for t in self.indices.chunks_exact(3) {
            for k in 0..3 {
                let (a, b) = (group[t[k] as usize], group[t[(k + 1) % 3] as usize]);
                if a != b {
                    *uses.entry((a.min(b), a.max(b))).or_insert(0) += 1;
                }
            }
        }
        uses.values().all(|&n| n == 2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validate_finds_each_problem() {
        let mut m = plane(1.0);
        assert_eq!(m.validate(), Ok(()));
        m.indices.push(0);
        assert_eq!(m.validate(), Err(InvalidMesh::PartialTriangle(7)));
        m.indices.extend([1, 4]);
        assert_eq!(
            m.validate(),
            Err(InvalidMesh::IndexOutOfRange {
                triangle: 2,
                index: 4,
                vertices: 4
            })
        );
        m.normals.pop();
        assert!(matches!(m.validate(), Err(InvalidMesh::NormalCount { .. })));
    }

    #[test]
    fn closed_or_open() {
        assert!(cube(1.0).is_closed(), "welded by position");
        assert!(icosphere(1, 1.0).is_closed());
        assert!(uv_sphere(12, 6, 1.0).is_closed(), "seam and poles weld");
        assert!(!plane(1.0).is_closed());
        let mut open = icosphere(1, 1.0);
        open.indices.truncate(open.indices.len() - 3);
        assert!(!open.is_closed());
        // An edge used by three triangles is not closed either.
        let mut fin = cube(1.0);
        fin.positions.push([5.0, 5.0, 5.0]);
        fin.normals.push([0.0, 0.0, 1.0]);
        fin.indices.extend([0, 1, 24]);
        assert!(!fin.is_closed());
        assert!(!Mesh::default().is_closed());
    }
}
