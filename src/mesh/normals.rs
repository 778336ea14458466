//! Face and vertex normals as the notes' slides "Normal for Triangle", "Flat Shading",
//! "Smooth Shading" and "Vertex Normal Vector" define them, made total: every function here
//! returns finite unit normals for any input, degenerate or not.
//!
//! Conventions, used throughout:
//! - **Face normal** of a triangle (p0, p1, p2): n = normalize((p1 − p0) × (p2 − p0)), in f64.
//!   Right-hand rule: a triangle that is counter-clockwise seen from outside has an outward normal.
//! - **Degenerate triangle**: one whose f64 cross product is exactly zero or not finite (see
//!   [`face_normal`]). It has no normal, and contributes nothing to any vertex normal.
//! - **Welding**: vertices with bit-identical positions (after mapping −0.0 to +0.0) are one
//!   vertex for the purpose of averaging (see [`NormalOptions::weld`]), so the seams of a closed
//!   mesh (UV-sphere seams, OBJ files that repeat a position) get no crease.
//! - **Fallback**: a vertex normal whose weighted sum vanishes, |Σ wᵢNᵢ| ≤ 1e-10 · Σ wᵢ (faces that
//!   cancel, as on a two-sided sheet), is the normal of its first non-degenerate incident face, in
//!   index order; a vertex with no non-degenerate incident face (unused, or only on needles and
//!   other zero-area triangles) gets [`FALLBACK_NORMAL`], +Z.

use std::collections::HashMap;

use glam::DVec3;

use super::Mesh;
use super::layout::VertexLayout;

/// The normal given to a vertex that no non-degenerate triangle uses, and to degenerate
/// triangles in [`flat_shaded`]: +Z.
pub const FALLBACK_NORMAL: [f32; 3] = [0.0, 0.0, 1.0];

/// A sum of weighted unit normals shorter than this fraction of the sum of the weights counts
/// as zero (the faces cancel) and takes the fallback.
const CANCEL_TOLERANCE: f64 = 1e-10;

/// Normalizes a finite, non-zero vector without overflow or underflow: it is first divided by
/// its largest absolute component. `None` for a zero or non-finite vector.
fn robust_normalize(v: DVec3) -> Option<DVec3> {
    if !v.is_finite() {
        return None;
    }
    let m = v.abs().max_element();
    if m == 0.0 {
        return None;
    }
    let u = v / m;
    Some(u / u.length())
}

/// The unit normal of the triangle (p0, p1, p2): normalize((p1 − p0) × (p2 − p0)), in f64.
///
/// Right-hand rule: the normal points to the side from which p0 → p1 → p2 is counter-clockwise,
/// so counter-clockwise seen from outside means outward. The notes write
/// n = (p2 − p0) × (p1 − p0): the same rule stated for vertices listed clockwise (that product is
/// the negative of this one for the same vertex order).
///
/// Returns `None` for a degenerate triangle: one whose cross product is exactly zero (in f64) or
/// has a non-finite component (a NaN or infinite coordinate, or an overflow). There is no
/// tolerance: a sliver of area 1e-12 with finite edges still has a finite unit normal, because the
/// cross product is normalized after dividing by its largest component. For `f32` positions of
/// comparable magnitude, converted to f64, the differences and the products in the cross product
/// are exact, so "exactly zero" is exactly "the three points are collinear".
pub fn face_normal(p0: DVec3, p1: DVec3, p2: DVec3) -> Option<DVec3> {
    robust_normalize((p1 - p0).cross(p2 - p0))
}

/// The face normal of three `f32` positions, computed in f64 (see [`face_normal`]).
pub fn face_normal_f32(p0: [f32; 3], p1: [f32; 3], p2: [f32; 3]) -> Option<DVec3> {
    face_normal(to_d(p0), to_d(p1), to_d(p2))
}

fn to_d(p: [f32; 3]) -> DVec3 {
    DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]))
}

fn to_f(n: DVec3) -> [f32; 3] {
    [n.x as f32, n.y as f32, n.z as f32]
}

/// How the unit face normals Nᵢ of the faces around a vertex are weighted before the sum is
/// normalized: N_v = Σ wᵢNᵢ / |Σ wᵢNᵢ|.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NormalMode {
    /// wᵢ = 1: exactly the notes' N_v = (N₁ + N₂ + …) / |N₁ + N₂ + …| over the unit face normals.
    #[default]
    Average,
    /// wᵢ = area of face i, |(p1 − p0) × (p2 − p0)| / 2.
    Area,
    /// wᵢ = the interior angle of face i at this vertex, atan2(|e₁ × e₂|, e₁ · e₂) for the two
    /// edges e₁, e₂ leaving the vertex.
    Angle,
}

/// Options for [`smooth_normals`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalOptions {
    pub mode: NormalMode,
    /// Hard-edge angle in degrees, or `None` to average all faces around a vertex.
    ///
    /// With `Some(c)`, each corner (a face f at a vertex v) gets its own normal, the weighted
    /// average over only those faces g around v whose unit normal is within c of f's:
    /// N_f · N_g ≥ cos(c) − 1e-12 (the rule "average only the incident faces whose normal is
    /// within the crease angle of this face's normal"; f itself always counts). Faces that meet at
    /// a sharper angle than c thus keep a hard edge. The rule is per face and not transitive.
    /// c is clamped to [0°, 180°]; NaN means `None`. Corners of degenerate faces take the
    /// crease-free normal of their vertex, and a crease-limited sum that cancels takes the
    /// corner's own face normal.
    pub crease_deg: Option<f64>,
    /// Weld bit-identical positions (−0.0 = +0.0) for averaging; default `true`. Welding never
    /// changes the vertex list: duplicated vertices stay separate, but get the same normal.
    pub weld: bool,
}

impl Default for NormalOptions {
    fn default() -> Self {
        Self {
            mode: NormalMode::Average,
            crease_deg: None,
            weld: true,
        }
    }
}

/// Bit pattern of a position, with −0.0 mapped to +0.0 (−0.0 + 0.0 = +0.0 in IEEE 754).
fn weld_key(p: [f32; 3]) -> [u32; 3] {
    p.map(|c| (c + 0.0).to_bits())
}

/// For each vertex, the index of the first vertex with a bit-identical position (−0.0 = +0.0).
/// With `weld == false`, every vertex is its own group.
pub(crate) fn weld_groups(positions: &[[f32; 3]], weld: bool) -> Vec<u32> {
    if !weld {
        return (0..positions.len() as u32).collect();
    }
    let mut first: HashMap<[u32; 3], u32> = HashMap::with_capacity(positions.len());
    positions
        .iter()
        .enumerate()
        .map(|(i, &p)| *first.entry(weld_key(p)).or_insert(i as u32))
        .collect()
}

/// Per-triangle data: the unit normal (`None` when degenerate), the area and the corner angles
/// (computed only for [`NormalMode::Angle`], which alone weighs by them; 0 otherwise).
struct Face {
    normal: Option<DVec3>,
    area: f64,
    angles: [f64; 3],
}

fn face_data(p: [DVec3; 3], mode: NormalMode) -> Face {
    let cross = (p[1] - p[0]).cross(p[2] - p[0]);
    let normal = robust_normalize(cross);
    let mut angles = [0.0; 3];
    let corners = if mode == NormalMode::Angle { 3 } else { 0 };
    for (k, angle) in angles.iter_mut().enumerate().take(corners) {
        let e1 = p[(k + 1) % 3] - p[k];
        let e2 = p[(k + 2) % 3] - p[k];
        *angle = e1.cross(e2).length().atan2(e1.dot(e2));
    }
    Face {
        normal,
        area: if normal.is_some() {
            cross.length() / 2.0
        } else {
            0.0
        },
        angles,
    }
}

impl Face {
    fn weight(&self, mode: NormalMode, corner: usize) -> f64 {
        match mode {
            NormalMode::Average => 1.0,
            NormalMode::Area => self.area,
            NormalMode::Angle => self.angles[corner],
        }
    }
}

/// Σ wᵢNᵢ normalized, or `None` when it cancels (|Σ wᵢNᵢ| ≤ 1e-10 · Σ wᵢ) or nothing counted.
fn weighted_mean(terms: impl Iterator<Item = (f64, DVec3)>) -> Option<DVec3> {
    let (mut sum, mut weight) = (DVec3::ZERO, 0.0);
    for (w, n) in terms {
        if w.is_finite() && w > 0.0 {
            sum += w * n;
            weight += w;
        }
    }
    if weight <= 0.0 || !sum.is_finite() || sum.length() <= CANCEL_TOLERANCE * weight {
        return None;
    }
    robust_normalize(sum)
}

/// Recomputes per-vertex normals of a triangle mesh; returns a new [`Mesh`].
///
/// Input: positions and three indices per triangle, counter-clockwise from outside. A triangle
/// with an index ≥ `positions.len()` is dropped (it is not in the output and contributes
/// nothing), and so are trailing indices that do not make a whole triangle: this function never
/// panics. Use [`Mesh::validate`] first to reject such input instead.
///
/// Each vertex normal is N_v = Σ wᵢNᵢ / |Σ wᵢNᵢ| over the unit face normals Nᵢ of the
/// non-degenerate triangles around the vertex (around its welded position when
/// [`NormalOptions::weld`]), weighted as [`NormalMode`] says, with the fallbacks of the module
/// documentation. Every output normal is finite and of unit length (to f32 rounding).
///
/// Output vertices: without a crease angle, the input vertices in the same order. With
/// [`NormalOptions::crease_deg`], a vertex whose corners get different normals is split: the
/// first normal (in triangle order) keeps the input index, and each further distinct normal gets
/// a new vertex (a copy of the position) appended after the input vertices, in the order first
/// used; the triangles are re-indexed to match. Unused vertices are kept, with the fallback.
pub fn smooth_normals(positions: &[[f32; 3]], indices: &[u32], options: &NormalOptions) -> Mesh {
    let n = positions.len();
    let triangles: Vec<[u32; 3]> = indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .filter(|t| t.iter().all(|&i| (i as usize) < n))
        .collect();
    let faces: Vec<Face> = triangles
        .iter()
        .map(|t| face_data(t.map(|i| to_d(positions[i as usize])), options.mode))
        .collect();
    let group = weld_groups(positions, options.weld);

    // Corners (triangle, corner) around each group, in triangle order (CSR layout).
    let mut start = vec![0usize; n + 1];
    for t in &triangles {
        for &i in t {
            start[group[i as usize] as usize + 1] += 1;
        }
    }
    for g in 0..n {
        start[g + 1] += start[g];
    }
    let mut fill = start.clone();
    let mut corners = vec![(0u32, 0u8); start[n]];
    for (ti, t) in triangles.iter().enumerate() {
        for (k, &i) in t.iter().enumerate() {
            let g = group[i as usize] as usize;
            corners[fill[g]] = (ti as u32, k as u8);
            fill[g] += 1;
        }
    }
    let around = |g: usize| corners[start[g]..start[g + 1]].iter();

    let mode = options.mode;
    let group_normal: Vec<DVec3> = (0..n)
        .map(|g| {
            let valid = around(g).filter_map(|&(t, k)| {
                let f = &faces[t as usize];
                f.normal.map(|nf| (f.weight(mode, usize::from(k)), nf))
            });
            weighted_mean(valid)
                .or_else(|| around(g).find_map(|&(t, _)| faces[t as usize].normal))
                .unwrap_or(DVec3::Z)
        })
        .collect();

    let crease_cos = options
        .crease_deg
        .filter(|c| !c.is_nan())
        .map(|c| c.clamp(0.0, 180.0).to_radians().cos() - 1e-12);
    let mut mesh = Mesh {
        positions: positions.to_vec(),
        normals: (0..n)
            .map(|v| to_f(group_normal[group[v] as usize]))
            .collect(),
        indices: Vec::with_capacity(triangles.len() * 3),
    };
    let Some(crease_cos) = crease_cos else {
        mesh.indices.extend(triangles.iter().flatten());
        return mesh;
    };

    // With a crease angle: one normal per corner, then one output vertex per distinct
    // (input vertex, normal) pair.
    let mut assigned: Vec<Option<[u32; 3]>> = vec![None; n];
    let mut extra: HashMap<(u32, [u32; 3]), u32> = HashMap::new();
    for (ti, t) in triangles.iter().enumerate() {
        for &v in t {
            let g = group[v as usize] as usize;
            let normal = match faces[ti].normal {
                None => group_normal[g],
                Some(nf) => {
                    let near = around(g).filter_map(|&(t2, k2)| {
                        let f2 = &faces[t2 as usize];
                        f2.normal
                            .filter(|n2| n2.dot(nf) >= crease_cos)
                            .map(|n2| (f2.weight(mode, usize::from(k2)), n2))
                    });
                    weighted_mean(near).unwrap_or(nf)
                }
            };
            let normal = to_f(normal);
            let bits = normal.map(f32::to_bits);
            let out = match assigned[v as usize] {
                None => {
                    assigned[v as usize] = Some(bits);
                    mesh.normals[v as usize] = normal;
                    v
                }
                Some(b) if b == bits => v,
                Some(_) => *extra.entry((v, bits)).or_insert_with(|| {
                    mesh.positions.push(positions[v as usize]);
                    mesh.normals.push(normal);
                    (mesh.positions.len() - 1) as u32
                }),
            };
            mesh.indices.push(out);
        }
    }
    mesh
}

/// A mesh prepared for flat shading (the notes' "Flat Shading": one normal per triangle).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FlatMesh {
    /// Three vertices per triangle: vertex 3t + k is corner k of input triangle t, and its
    /// normal is triangle t's face normal ([`FALLBACK_NORMAL`] for a degenerate triangle).
    /// The indices are 0, 1, 2, … .
    pub mesh: Mesh,
    /// Per vertex: the centroid (p0 + p1 + p2) / 3 of its triangle, computed in f64.
    pub centroids: Vec<[f32; 3]>,
}

impl FlatMesh {
    /// The vertex buffer of a flat draw ([`VertexLayout::Flat`]): position, face normal, centroid.
    pub fn interleaved(&self) -> Vec<f32> {
        super::layout::interleave(
            VertexLayout::Flat,
            &[&self.mesh.positions, &self.mesh.normals, &self.centroids],
        )
    }
}

/// "Unshares" a triangle mesh for flat shading: every triangle gets its own three vertices,
/// which carry its face normal and its centroid. Degenerate triangles are kept (they cover no
/// pixels) with [`FALLBACK_NORMAL`]. As in [`smooth_normals`], a triangle with an out-of-range
/// index, and trailing indices, are dropped.
pub fn flat_shaded(positions: &[[f32; 3]], indices: &[u32]) -> FlatMesh {
    let n = positions.len();
    let mut flat = FlatMesh::default();
    for t in indices.chunks_exact(3) {
        if t.iter().any(|&i| i as usize >= n) {
            continue;
        }
        let p = [0, 1, 2].map(|k| positions[t[k] as usize]);
        let (centroid, normal) = face(p);
        for pk in p {
            flat.mesh.indices.push(flat.mesh.positions.len() as u32);
            flat.mesh.positions.push(pk);
            flat.mesh.normals.push(normal);
            flat.centroids.push(centroid);
        }
    }
    flat
}

/// A triangle's centroid (p0 + p1 + p2) / 3, computed in f64, and its face normal
/// ([`FALLBACK_NORMAL`] for a degenerate triangle): what flat shading lights it with.
fn face(p: [[f32; 3]; 3]) -> ([f32; 3], [f32; 3]) {
    let normal = face_normal_f32(p[0], p[1], p[2]).map_or(FALLBACK_NORMAL, to_f);
    let centroid = to_f((to_d(p[0]) + to_d(p[1]) + to_d(p[2])) / 3.0);
    (centroid, normal)
}

/// A mesh for flat shading that keeps its vertices shared: every triangle has a first
/// ("provoking") vertex of its own, whose value a `flat` varying gives the whole triangle, so the
/// triangle's one shade can be written there (`shaders/face_lighting.comp`). A corner shared by
/// several triangles can come first in only one of them, so about as many vertices as triangles
/// (a closed mesh has about twice as many triangles as vertices), where [`flat_shaded`] gives
/// three per triangle.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FlatFaces {
    /// Vertex t (t < the triangle count) is triangle t's first vertex and no other triangle's
    /// first; the vertices after them are corners that come first in no triangle.
    pub positions: Vec<[f32; 3]>,
    /// The triangles of the input, in its order, each rotated so that its first index is its
    /// own vertex (a rotation keeps the winding, so the front side stays the front).
    pub indices: Vec<u32>,
    /// Per triangle: its centroid and face normal, six floats (the numbers [`flat_shaded`]
    /// gives its corners).
    pub faces: Vec<f32>,
}

/// [`FlatFaces`] of a triangle mesh. Each triangle's first vertex is a corner that no earlier
/// triangle took first, where it has one, else a copy of its first corner. Triangles with an
/// out-of-range index, and trailing indices, are dropped (as in [`flat_shaded`]).
pub fn flat_faces(positions: &[[f32; 3]], indices: &[u32]) -> FlatFaces {
    let n = positions.len();
    let triangles: Vec<[u32; 3]> = indices
        .chunks_exact(3)
        .filter(|t| t.iter().all(|&i| (i as usize) < n))
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    // `slot[v]`: the new vertex that stands for input vertex v (the triangle that took it first).
    let mut slot: Vec<Option<u32>> = vec![None; n];
    let mut flat = FlatFaces::default();
    let mut first_corner = Vec::with_capacity(triangles.len());
    for (t, corners) in triangles.iter().enumerate() {
        let k = (0..3)
            .find(|&k| slot[corners[k] as usize].is_none())
            .unwrap_or(0);
        let v = corners[k] as usize;
        if slot[v].is_none() {
            slot[v] = Some(t as u32);
        }
        first_corner.push(k);
        flat.positions.push(positions[v]);
        let (centroid, normal) = face(corners.map(|i| positions[i as usize]));
        flat.faces.extend(centroid.into_iter().chain(normal));
    }
    for corners in &triangles {
        for &i in corners {
            if slot[i as usize].is_none() {
                slot[i as usize] = Some(flat.positions.len() as u32);
                flat.positions.push(positions[i as usize]);
            }
        }
    }
    for (t, (corners, &k)) in triangles.iter().zip(&first_corner).enumerate() {
        let of = |j: usize| slot[corners[(k + j) % 3] as usize].unwrap_or_default();
        flat.indices.extend([t as u32, of(1), of(2)]);
    }
    flat
}

impl Mesh {
    /// This mesh with a first vertex of its own for each triangle ([`flat_faces`]).
    pub fn flat_faces(&self) -> FlatFaces {
        flat_faces(&self.positions, &self.indices)
    }

    /// This mesh with its normals recomputed by [`smooth_normals`].
    pub fn with_smooth_normals(&self, options: &NormalOptions) -> Mesh {
        smooth_normals(&self.positions, &self.indices, options)
    }

    /// This mesh unshared for flat shading by [`flat_shaded`].
    pub fn flat_shaded(&self) -> FlatMesh {
        flat_shaded(&self.positions, &self.indices)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn every_triangle_gets_a_first_vertex_of_its_own() {
        let sphere = crate::mesh::uv_sphere(16, 8, 1.0).in_draw_order();
        let flat = sphere.flat_faces();
        let triangles = sphere.triangle_count();
        assert_eq!(flat.indices.len(), sphere.indices.len());
        // About one vertex per triangle (a closed mesh: about two triangles per vertex).
        assert!(
            flat.positions.len() < triangles + triangles / 8,
            "{}",
            flat.positions.len()
        );
        let unshared = sphere.flat_shaded();
        for t in 0..triangles {
            let got = [0, 1, 2].map(|k| flat.indices[3 * t + k]);
            assert_eq!(got[0] as usize, t, "triangle {t} starts at its own vertex");
            let corners = got.map(|i| flat.positions[i as usize]);
            let original = [0, 1, 2].map(|k| unshared.mesh.positions[3 * t + k]);
            // The same corners, rotated (which keeps the winding).
            let rotations = [0, 1, 2].map(|r| [0, 1, 2].map(|k| original[(k + r) % 3]));
            assert!(rotations.contains(&corners), "triangle {t}");
            assert_eq!(flat.faces[6 * t..6 * t + 3], unshared.centroids[3 * t]);
            assert_eq!(
                flat.faces[6 * t + 3..6 * t + 6],
                unshared.mesh.normals[3 * t]
            );
        }
        // No triangle starts at another's first vertex.
        let firsts: std::collections::HashSet<u32> = flat.indices.chunks(3).map(|t| t[0]).collect();
        assert_eq!(firsts.len(), triangles);
    }

    fn close(a: [f32; 3], b: DVec3, tol: f64) -> bool {
        (to_d(a) - b).length() <= tol
    }

    fn unit(n: [f32; 3]) -> bool {
        n.iter().all(|c| c.is_finite()) && (to_d(n).length() - 1.0).abs() <= 1e-5
    }

    fn opts(mode: NormalMode) -> NormalOptions {
        NormalOptions {
            mode,
            ..Default::default()
        }
    }

    #[test]
    fn face_normal_is_outward_for_counter_clockwise() {
        let n = face_normal(DVec3::ZERO, DVec3::X, DVec3::Y).unwrap();
        assert_eq!(n, DVec3::Z);
        // The notes' product (p2 − p0) × (p1 − p0) is the same rule for clockwise order.
        let (p0, p1, p2) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        assert_eq!((p1 - p0).cross(p2 - p0), -(p2 - p0).cross(p1 - p0));
        assert_eq!(face_normal(p0, p2, p1).unwrap(), -DVec3::Z);
    }

    #[test]
    fn degenerate_triangles_have_no_normal() {
        let (a, b) = (DVec3::new(1.0, 2.0, 3.0), DVec3::new(2.0, 4.0, 6.0));
        assert_eq!(face_normal(a, a, a), None);
        assert_eq!(face_normal(a, b, a), None);
        assert_eq!(face_normal(DVec3::ZERO, a, b), None, "collinear");
        assert_eq!(face_normal(DVec3::NAN, a, b), None);
        assert_eq!(face_normal(DVec3::INFINITY, a, DVec3::Y), None);
    }

    #[test]
    fn slivers_and_extreme_scales_still_have_unit_normals() {
        // Area 1e-12 with unit edges.
        let n = face_normal(DVec3::ZERO, DVec3::X, DVec3::new(0.5, 2e-12, 0.0)).unwrap();
        assert!((n - DVec3::Z).length() < 1e-12);
        // Cross products (1e-300, 1e300) whose squared length underflows or overflows.
        for s in [1e-150, 1e150] {
            let n = face_normal(DVec3::ZERO, s * DVec3::X, s * DVec3::Y).unwrap();
            assert!((n - DVec3::Z).length() < 1e-15, "{s}: {n}");
        }
    }

    /// The corner P = (1,1,1) of a box, with one triangle on each of the faces x = 1 (legs 1,
    /// angle 45° at P), y = 1 (legs 2, right angle) and z = 1 (legs 3, right angle).
    fn cube_corner() -> (Vec<[f32; 3]>, Vec<u32>) {
        let positions = vec![
            [1.0, 1.0, 1.0],
            [1.0, 0.0, 1.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, -1.0],
            [-1.0, 1.0, 1.0],
            [-2.0, 1.0, 1.0],
            [1.0, -2.0, 1.0],
        ];
        (positions, vec![0, 1, 2, 0, 3, 4, 0, 5, 6])
    }

    #[test]
    fn cube_corner_in_every_mode() {
        let (p, i) = cube_corner();
        let avg = smooth_normals(&p, &i, &opts(NormalMode::Average));
        assert!(close(avg.normals[0], DVec3::ONE / 3f64.sqrt(), 1e-7));
        // Areas 0.5, 2, 4.5.
        let area = smooth_normals(&p, &i, &opts(NormalMode::Area));
        assert!(close(
            area.normals[0],
            DVec3::new(0.5, 2.0, 4.5).normalize(),
            1e-7
        ));
        // Angles π/4, π/2, π/2 → (1, 2, 2)/3.
        let angle = smooth_normals(&p, &i, &opts(NormalMode::Angle));
        assert!(close(
            angle.normals[0],
            DVec3::new(1.0, 2.0, 2.0) / 3.0,
            1e-7
        ));
        // Vertices on one face only get that face's normal.
        assert!(close(avg.normals[1], DVec3::X, 0.0));
        assert!(close(avg.normals[5], DVec3::Z, 0.0));
        assert_eq!(avg.indices, i);
    }

    #[test]
    fn fan_around_a_vertex_averages_the_faces() {
        // A square pyramid apex at (0,0,1) over (±1, ±1, 0): four faces.
        let p = vec![
            [0.0, 0.0, 1.0],
            [1.0, -1.0, 0.0],
            [1.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
            [-1.0, -1.0, 0.0],
        ];
        let i = vec![0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1];
        for mode in [NormalMode::Average, NormalMode::Area, NormalMode::Angle] {
            let m = smooth_normals(&p, &i, &opts(mode));
            assert!(close(m.normals[0], DVec3::Z, 1e-7), "{mode:?}");
            // A base corner sees two faces: normals (1,0,1)/√2 and (0,-1,1)/√2 for vertex 1.
            assert!(
                close(m.normals[1], DVec3::new(1.0, -1.0, 2.0).normalize(), 1e-7),
                "{mode:?}"
            );
        }
    }

    #[test]
    fn zero_area_faces_change_nothing() {
        let (mut p, mut i) = cube_corner();
        let before: Vec<Mesh> = [NormalMode::Average, NormalMode::Area, NormalMode::Angle]
            .iter()
            .map(|&m| smooth_normals(&p, &i, &opts(m)))
            .collect();
        // A collinear triangle and a repeated-vertex one at the corner.
        p.push([2.0, 2.0, 2.0]);
        p.push([3.0, 3.0, 3.0]);
        i.extend([0, 7, 8, 0, 0, 3]);
        for (k, &mode) in [NormalMode::Average, NormalMode::Area, NormalMode::Angle]
            .iter()
            .enumerate()
        {
            let after = smooth_normals(&p, &i, &opts(mode));
            assert_eq!(after.normals[..7], before[k].normals[..], "{mode:?}");
            // Vertices only on the collinear triangle fall back to +Z.
            assert_eq!(after.normals[7], FALLBACK_NORMAL);
        }
    }

    #[test]
    fn two_sided_sheet_falls_back_to_the_first_face() {
        // The same triangle twice, once each way round: the normals cancel.
        let p = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let i = vec![0, 2, 1, 0, 1, 2];
        for mode in [NormalMode::Average, NormalMode::Area, NormalMode::Angle] {
            let m = smooth_normals(&p, &i, &opts(mode));
            for n in &m.normals {
                assert_eq!(*n, [0.0, 0.0, -1.0], "{mode:?}: first face is (0, 2, 1)");
            }
        }
    }

    #[test]
    fn needle_and_unused_vertices_get_plus_z() {
        let p = vec![[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 5.0], [1.0; 3]];
        let m = smooth_normals(&p, &[0, 1, 2], &opts(NormalMode::Area));
        assert_eq!(m.normals, vec![FALLBACK_NORMAL; 4]);
    }

    #[test]
    fn out_of_range_triangles_are_dropped_not_a_panic() {
        let p = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let m = smooth_normals(&p, &[0, 1, 2, 0, 1, 99, 0], &NormalOptions::default());
        assert_eq!(m.indices, vec![0, 1, 2]);
        let f = flat_shaded(&p, &[0, 1, 99, 0, 1, 2]);
        assert_eq!(f.mesh.triangle_count(), 1);
    }

    #[test]
    fn welding_hides_seams() {
        // Two triangles folded along x = 0, the shared edge duplicated (one copy with −0.0).
        let p = vec![
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 0.0, -1.0],
            [-0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 0.0, -1.0],
        ];
        let i = vec![0, 2, 1, 3, 4, 5];
        let welded = smooth_normals(&p, &i, &NormalOptions::default());
        assert_eq!(welded.normals[0], welded.normals[3]);
        assert!(close(welded.normals[0], DVec3::Z, 1e-7));
        let apart = smooth_normals(
            &p,
            &i,
            &NormalOptions {
                weld: false,
                ..Default::default()
            },
        );
        assert_ne!(apart.normals[0], apart.normals[3]);
    }

    #[test]
    fn crease_keeps_cube_edges_hard_or_merges_them() {
        let cube = crate::mesh::cube(2.0);
        let distinct = |m: &Mesh| {
            let mut v: Vec<_> = m
                .positions
                .iter()
                .zip(&m.normals)
                .map(|(p, n)| (p.map(f32::to_bits), n.map(f32::to_bits)))
                .collect();
            v.sort();
            v.dedup();
            v.len()
        };
        let hard = cube.with_smooth_normals(&NormalOptions {
            crease_deg: Some(30.0),
            ..Default::default()
        });
        assert_eq!(hard.positions.len(), 24);
        assert_eq!(distinct(&hard), 24, "3 distinct normals at each corner");
        assert_eq!(hard.normals, cube.normals);
        let soft = cube.with_smooth_normals(&NormalOptions {
            mode: NormalMode::Angle,
            crease_deg: Some(100.0),
            weld: true,
        });
        assert_eq!(distinct(&soft), 8, "one normal per corner");
        for (p, n) in soft.positions.iter().zip(&soft.normals) {
            assert!(close(*n, to_d(*p).normalize(), 1e-7));
        }
        // Without welding, the 24 vertices are unrelated and stay hard.
        let unwelded = cube.with_smooth_normals(&NormalOptions {
            weld: false,
            ..Default::default()
        });
        assert_eq!(unwelded.normals, cube.normals);
    }

    #[test]
    fn crease_splits_a_shared_vertex() {
        // A roof: two faces sharing the ridge vertices 0 and 1, meeting at 90°.
        let p = vec![
            [0.0, 1.0, 0.0],
            [0.0, 1.0, 1.0],
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
        ];
        let i = vec![0, 1, 2, 0, 3, 1];
        let soft = smooth_normals(&p, &i, &NormalOptions::default());
        assert_eq!(soft.positions.len(), 4);
        assert!(close(soft.normals[0], DVec3::Y, 1e-7));
        let hard = smooth_normals(
            &p,
            &i,
            &NormalOptions {
                crease_deg: Some(60.0),
                ..Default::default()
            },
        );
        assert_eq!(hard.positions.len(), 6, "both ridge vertices split");
        assert_eq!(hard.indices, vec![0, 1, 2, 4, 3, 5]);
        assert_eq!(hard.positions[4], p[0]);
        assert!(close(
            hard.normals[0],
            DVec3::new(1.0, 1.0, 0.0).normalize(),
            1e-7
        ));
        assert!(close(
            hard.normals[4],
            DVec3::new(-1.0, 1.0, 0.0).normalize(),
            1e-7
        ));
    }

    #[test]
    fn uv_sphere_seams_and_poles_weld() {
        let s = crate::mesh::uv_sphere(16, 8, 1.0);
        let m = s.with_smooth_normals(&NormalOptions::default());
        for (k, (a, b)) in m.normals.iter().zip(&s.normals).enumerate() {
            assert!(
                (to_d(*a) - to_d(*b)).length() < 0.05,
                "vertex {k}: {a:?} vs analytic {b:?}"
            );
        }
        for i in 0..=8 {
            assert_eq!(
                m.normals[i * 17],
                m.normals[i * 17 + 16],
                "seam on ring {i}"
            );
        }
    }

    #[test]
    fn flat_shading_unshares_with_face_normals_and_centroids() {
        let p = vec![
            [0.0, 0.0, 0.0],
            [3.0, 0.0, 0.0],
            [0.0, 3.0, 0.0],
            [0.0, 0.0, 0.0],
        ];
        let f = flat_shaded(&p, &[0, 1, 2, 0, 2, 1, 0, 3, 1]);
        assert_eq!(f.mesh.positions.len(), 9);
        assert_eq!(f.mesh.indices, (0..9).collect::<Vec<u32>>());
        assert_eq!(f.mesh.normals[..3], [[0.0, 0.0, 1.0]; 3]);
        assert_eq!(f.mesh.normals[3..6], [[0.0, 0.0, -1.0]; 3]);
        assert_eq!(f.mesh.normals[6..], [FALLBACK_NORMAL; 3], "degenerate");
        assert_eq!(f.centroids[..3], [[1.0, 1.0, 0.0]; 3]);
        assert_eq!(
            f.interleaved()[4 * 9..5 * 9],
            [0.0, 3.0, 0.0, 0.0, 0.0, -1.0, 1.0, 1.0, 0.0]
        );
    }

    /// Coordinates from a small set that makes repeated and collinear points likely, mixed with
    /// arbitrary finite values, huge and tiny.
    fn coord() -> impl Strategy<Value = f32> {
        prop_oneof![
            prop::sample::select(vec![
                0.0f32, -0.0, 1.0, -1.0, 2.0, 1e-30, 3e38, -3e38, 1e-45
            ]),
            -1e3f32..1e3,
            prop::num::f32::NORMAL,
        ]
    }

    fn random_mesh() -> impl Strategy<Value = (Vec<[f32; 3]>, Vec<u32>)> {
        prop::collection::vec([coord(), coord(), coord()], 1..12).prop_flat_map(|p| {
            let n = p.len() as u32;
            (Just(p), prop::collection::vec(0..n, 0..40))
        })
    }

    fn mode() -> impl Strategy<Value = NormalOptions> {
        (
            prop::sample::select(vec![
                NormalMode::Average,
                NormalMode::Area,
                NormalMode::Angle,
            ]),
            prop::option::of(0.0f64..200.0),
            any::<bool>(),
        )
            .prop_map(|(mode, crease_deg, weld)| NormalOptions {
                mode,
                crease_deg,
                weld,
            })
    }

    proptest! {
        #[test]
        fn face_normals_are_unit_or_none(
            a in [coord(), coord(), coord()],
            b in [coord(), coord(), coord()],
            c in [coord(), coord(), coord()],
        ) {
            if let Some(n) = face_normal_f32(a, b, c) {
                prop_assert!(n.is_finite() && (n.length() - 1.0).abs() < 1e-12);
                // Pointing to the side the cross product says (checked where it is finite).
                let cross = (to_d(b) - to_d(a)).cross(to_d(c) - to_d(a));
                prop_assert!(cross.dot(n) > 0.0);
            }
        }

        #[test]
        fn vertex_normals_are_always_unit((p, i) in random_mesh(), options in mode()) {
            let m = smooth_normals(&p, &i, &options);
            prop_assert_eq!(m.positions.len(), m.normals.len());
            prop_assert!(m.positions.len() >= p.len());
            prop_assert_eq!(m.indices.len(), i.len() / 3 * 3);
            for (k, n) in m.normals.iter().enumerate() {
                prop_assert!(unit(*n), "vertex {}: {:?}", k, n);
            }
            for (k, &v) in m.indices.iter().enumerate() {
                prop_assert!((v as usize) < m.positions.len());
                prop_assert_eq!(m.positions[v as usize], p[i[k] as usize]);
            }
            let f = flat_shaded(&p, &i);
            for n in &f.mesh.normals {
                prop_assert!(unit(*n));
            }
        }
    }
}
