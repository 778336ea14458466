//! The order the GPU draws a mesh's triangles in: nearby triangles together, so that a vertex is
//! shaded once rather than once per batch of triangles that uses it.
//!
//! A rasterizer shades each vertex of a batch of triangles once and keeps the results only for
//! that batch (lavapipe: about 340 triangles, remembered in a 256-entry table indexed by the
//! vertex number modulo 256). A UV sphere in ring order touches ~1 new vertex per triangle, and
//! every vertex is shaded again by the next ring's batch; triangles sorted along a space-filling
//! (Morton) curve form compact patches that share most of their vertices, and vertices numbered
//! in order of first use keep each batch's numbers apart in that table. The image does not
//! change: each triangle keeps its own vertex order (its front face and provoking vertex), and
//! only triangles at exactly equal depth could ever depend on the order.

use super::Mesh;

/// Bits per axis of the Morton code (3 × 10 = 30 bits).
const BITS: u32 = 10;

/// Spreads the low 10 bits of `v` so that two zero bits follow each.
fn spread(v: u32) -> u32 {
    let mut x = v & 0x3ff;
    x = (x | (x << 16)) & 0x0300_00ff;
    x = (x | (x << 8)) & 0x0300_f00f;
    x = (x | (x << 4)) & 0x030c_30c3;
    (x | (x << 2)) & 0x0924_9249
}

impl Mesh {
    /// The same triangles and vertices, reordered for drawing: triangles along a Morton curve
    /// through their centroids, vertices numbered in order of first use (unused ones dropped).
    pub fn in_draw_order(&self) -> Mesh {
        if self.indices.len() < 3 {
            return self.clone();
        }
        let centroids: Vec<[f32; 3]> = self
            .indices
            .chunks_exact(3)
            .map(|t| {
                let mut c = [0.0f32; 3];
                for &i in t {
                    let p = self.positions[i as usize];
                    for k in 0..3 {
                        c[k] += p[k] / 3.0;
                    }
                }
                c
            })
            .collect();
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for c in &centroids {
            for k in 0..3 {
                lo[k] = lo[k].min(c[k]);
                hi[k] = hi[k].max(c[k]);
            }
        }
        let scale = ((1u32 << BITS) - 1) as f32;
        let key = |c: &[f32; 3]| -> u32 {
            let mut code = 0;
            for k in 0..3 {
                let extent = hi[k] - lo[k];
                let unit = if extent > 0.0 {
                    (c[k] - lo[k]) / extent
                } else {
                    0.0
                };
                // NaN (a non-finite position) becomes 0 in the cast: still a valid order.
                code |= spread((unit * scale) as u32) << k;
            }
            code
        };
        let mut order: Vec<(u32, usize)> = centroids.iter().map(key).zip(0..).collect();
        order.sort_unstable();

        let mut renumbered = vec![u32::MAX; self.positions.len()];
        let mut mesh = Mesh {
            positions: Vec::with_capacity(self.positions.len()),
            normals: Vec::with_capacity(self.normals.len()),
            indices: Vec::with_capacity(self.indices.len()),
        };
        for (_, t) in order {
            for &i in &self.indices[3 * t..3 * t + 3] {
                let new = &mut renumbered[i as usize];
                if *new == u32::MAX {
                    *new = mesh.positions.len() as u32;
                    mesh.positions.push(self.positions[i as usize]);
                    mesh.normals.push(self.normals[i as usize]);
                }
                mesh.indices.push(*new);
            }
        }
        mesh
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::uv_sphere;

    /// The (position, normal) triples of every triangle, in a canonical order.
    fn triangles(mesh: &Mesh) -> Vec<[[u32; 6]; 3]> {
        let vertex = |i: u32| {
            let (p, n) = (mesh.positions[i as usize], mesh.normals[i as usize]);
            [p[0], p[1], p[2], n[0], n[1], n[2]].map(f32::to_bits)
        };
        let mut all: Vec<_> = mesh
            .indices
            .chunks(3)
            .map(|t| [vertex(t[0]), vertex(t[1]), vertex(t[2])])
            .collect();
        all.sort();
        all
    }

    /// How many vertices a batch-local vertex cache like lavapipe's shades: per batch of 1024
    /// indices, each index whose entry (number modulo 256) does not already hold it.
    fn shaded_vertices(indices: &[u32]) -> usize {
        let mut shaded = 0;
        for batch in indices.chunks(1024) {
            let mut table = [u32::MAX; 256];
            for &i in batch {
                if table[i as usize % 256] != i {
                    table[i as usize % 256] = i;
                    shaded += 1;
                }
            }
        }
        shaded
    }

    #[test]
    fn the_same_triangles_with_their_own_vertex_order() {
        let sphere = uv_sphere(32, 16, 1.0);
        let ordered = sphere.in_draw_order();
        assert_eq!(ordered.validate(), Ok(()));
        assert_eq!(ordered.indices.len(), sphere.indices.len());
        let used: std::collections::BTreeSet<u32> = sphere.indices.iter().copied().collect();
        assert_eq!(
            ordered.positions.len(),
            used.len(),
            "every used vertex, once"
        );
        // Each triangle appears with its vertices in the same cyclic order (same winding and
        // first vertex): compare them as written, not as sets.
        assert_eq!(triangles(&ordered), triangles(&sphere));
        let first_vertices = |m: &Mesh| {
            let mut v: Vec<_> = m
                .indices
                .chunks(3)
                .map(|t| m.positions[t[0] as usize].map(f32::to_bits))
                .collect();
            v.sort();
            v
        };
        assert_eq!(first_vertices(&ordered), first_vertices(&sphere));
    }

    #[test]
    fn a_uv_sphere_shades_far_fewer_vertices() {
        let sphere = uv_sphere(256, 128, 1.0);
        let before = shaded_vertices(&sphere.indices);
        let after = shaded_vertices(&sphere.in_draw_order().indices);
        eprintln!("{before} vertex shadings in ring order, {after} in draw order");
        assert!(
            (after as f64) < 0.75 * before as f64,
            "{before} vertex shadings in ring order, {after} in draw order ({} vertices)",
            sphere.positions.len()
        );
    }

    #[test]
    fn empty_and_degenerate_meshes_stay_valid() {
        assert_eq!(Mesh::default().in_draw_order(), Mesh::default());
        let flat = Mesh {
            positions: vec![[0.0; 3], [0.0; 3], [0.0; 3]],
            normals: vec![[0.0, 0.0, 1.0]; 3],
            indices: vec![0, 1, 2, 2, 1, 0],
        };
        let ordered = flat.in_draw_order();
        assert_eq!(ordered.validate(), Ok(()));
        assert_eq!(ordered.indices.len(), 6);
    }
}
