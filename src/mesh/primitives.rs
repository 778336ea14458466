//! Generated primitives: cube, plane, torus and icosphere, defined so that anyone can rebuild
//! them exactly.
//!
//! All are centred at the origin, every triangle is counter-clockwise seen from outside (from
//! the side its normal points to), and the normals are exact where the surface has one: per-face
//! normals on the flat primitives (hard edges), n = p/|p| on the icosphere, and the analytic tube
//! normal on the torus. Math is in f64, cast to f32 at the end.

use std::collections::HashMap;

use glam::DVec3;

use super::Mesh;

fn to_f(v: DVec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// Appends the square with centre `c`, outward normal n = u × v and half-edge vectors u, v:
/// corners c − u − v, c + u − v, c + u + v, c − u + v (counter-clockwise seen from n), then the
/// triangles (0, 1, 2) and (0, 2, 3) of those four.
fn push_quad(mesh: &mut Mesh, c: DVec3, u: DVec3, v: DVec3) {
    let base = mesh.positions.len() as u32;
    let n = u.cross(v).normalize();
    for p in [c - u - v, c + u - v, c + u + v, c - u + v] {
        mesh.positions.push(to_f(p));
        mesh.normals.push(to_f(n));
    }
    mesh.indices
        .extend([base, base + 1, base + 2, base, base + 2, base + 3]);
}

/// The axis-aligned cube with edge length `size`, from −size/2 to +size/2 on each axis.
///
/// 24 vertices, 12 triangles: four vertices per face, each carrying the face's normal, so the
/// edges are hard. Faces in the order +X, −X, +Y, −Y, +Z, −Z; face f has vertices 4f..4f+3 and
/// triangles (4f, 4f+1, 4f+2), (4f, 4f+2, 4f+3). With h = size/2, the face with normal n and
/// axes (u, v) such that u × v = n has corners h·(n − u − v), h·(n + u − v), h·(n + u + v),
/// h·(n − u + v), where (u, v) is (Y, Z) for +X, (Z, Y) for −X, (Z, X) for +Y, (X, Z) for −Y,
/// (X, Y) for +Z and (Y, X) for −Z.
pub fn cube(size: f64) -> Mesh {
    let h = size / 2.0;
    let mut mesh = Mesh::default();
    let (x, y, z) = (DVec3::X, DVec3::Y, DVec3::Z);
    for (n, u, v) in [
        (x, y, z),
        (-x, z, y),
        (y, z, x),
        (-y, x, z),
        (z, x, y),
        (-z, y, x),
    ] {
        push_quad(&mut mesh, h * n, h * u, h * v);
    }
    mesh
}

/// The square `size` × `size` in the XZ plane (y = 0), centred at the origin, facing +Y.
///
/// 4 vertices with normal (0, 1, 0): 0 = (−h, 0, −h), 1 = (−h, 0, +h), 2 = (+h, 0, +h),
/// 3 = (+h, 0, −h) with h = size/2, and the 2 triangles (0, 1, 2), (0, 2, 3), counter-clockwise
/// seen from above (+Y).
pub fn plane(size: f64) -> Mesh {
    let h = size / 2.0;
    let mut mesh = Mesh::default();
    push_quad(&mut mesh, DVec3::ZERO, h * DVec3::Z, h * DVec3::X);
    mesh
}

/// sin and cos of 2π·k/n, with k taken mod n so that k = n repeats k = 0 exactly.
fn turn(k: u32, n: u32) -> (f64, f64) {
    (2.0 * std::f64::consts::PI * f64::from(k % n) / f64::from(n)).sin_cos()
}

/// The torus around the Y axis: a tube of radius `minor` swept along the circle of radius
/// `major` in the XZ plane.
///
/// Vertex (i, j), for i = 0..=S around the major circle (`segments` S ≥ 3) and j = 0..=T around
/// the tube (`sides` T ≥ 3), has index a = i·(T+1) + j; the seam column i = S repeats i = 0 and
/// the row j = T repeats j = 0, bit for bit. With φ = 2π·i/S and θ = 2π·j/T, its normal is
/// n = (cos θ sin φ, sin θ, cos θ cos φ), exactly the unit vector from the tube's centre
/// `major`·(sin φ, 0, cos φ), and its position is that centre + `minor`·n. φ = 0 is on +Z and
/// grows towards +X (as on the UV sphere); θ = 0 is the outer equator, θ = π/2 the top.
/// Each quad a, b = a + T + 1, c = b + 1, d = a + 1 gives the triangles (a, b, c) and (a, c, d),
/// counter-clockwise seen from outside. Triangles: 2·S·T. A `minor` ≥ `major` self-intersects;
/// that is not checked.
pub fn torus(major: f64, minor: f64, segments: u32, sides: u32) -> Mesh {
    let (s, t) = (segments.max(3), sides.max(3));
    let mut mesh = Mesh::default();
    for i in 0..=s {
        let (sin_phi, cos_phi) = turn(i, s);
        let centre = major * DVec3::new(sin_phi, 0.0, cos_phi);
        for j in 0..=t {
            let (sin_theta, cos_theta) = turn(j, t);
            let n = DVec3::new(cos_theta * sin_phi, sin_theta, cos_theta * cos_phi);
            mesh.positions.push(to_f(centre + minor * n));
            mesh.normals.push(to_f(n));
        }
    }
    for i in 0..s {
        for j in 0..t {
            let a = i * (t + 1) + j;
            let (b, d) = (a + t + 1, a + 1);
            let c = b + 1;
            mesh.indices.extend([a, b, c, a, c, d]);
        }
    }
    mesh
}

/// The largest `subdivisions` that [`icosphere`] honours (20·4⁸ = 1,310,720 triangles).
pub const ICOSPHERE_MAX_SUBDIVISIONS: u32 = 8;

/// The icosahedron subdivided `subdivisions` times (clamped to
/// [`ICOSPHERE_MAX_SUBDIVISIONS`]), every vertex on the sphere of `radius`.
///
/// Level 0 is the icosahedron with vertices (±1, ±t, 0), (0, ±1, ±t), (±t, 0, ±1),
/// t = (1 + √5)/2, in the order 0 (−1, t, 0), 1 (1, t, 0), 2 (−1, −t, 0), 3 (1, −t, 0),
/// 4 (0, −1, t), 5 (0, 1, t), 6 (0, −1, −t), 7 (0, 1, −t), 8 (t, 0, −1), 9 (t, 0, 1),
/// 10 (−t, 0, −1), 11 (−t, 0, 1), projected onto the unit sphere, with 20 faces
/// counter-clockwise from outside. Each level splits every triangle (a, b, c) into
/// (a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca), where ab is the midpoint of a and b
/// projected onto the unit sphere; each edge's midpoint is made once and shared (new vertices
/// are appended in the order their edges are first met). Finally p = `radius`·u and n = u for
/// each unit vector u: n = p/|p|, the notes' "if centred at origin n = p".
/// Level k has 20·4ᵏ triangles and 10·4ᵏ + 2 vertices; no vertex is repeated.
pub fn icosphere(subdivisions: u32, radius: f64) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut units: Vec<DVec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| DVec3::new(x, y, z).normalize())
    .collect();
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions.min(ICOSPHERE_MAX_SUBDIVISIONS) {
        let mut midpoints: HashMap<u64, u32> = HashMap::with_capacity(triangles.len() * 3 / 2);
        let mut midpoint = |a: u32, b: u32, units: &mut Vec<DVec3>| -> u32 {
            let key = (u64::from(a.min(b)) << 32) | u64::from(a.max(b));
            *midpoints.entry(key).or_insert_with(|| {
                units.push((units[a as usize] + units[b as usize]).normalize());
                (units.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(triangles.len() * 4);
        for &[a, b, c] in &triangles {
            let ab = midpoint(a, b, &mut units);
            let bc = midpoint(b, c, &mut units);
            let ca = midpoint(c, a, &mut units);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = next;
    }
    Mesh {
        positions: units.iter().map(|&u| to_f(radius * u)).collect(),
        normals: units.iter().map(|&u| to_f(u)).collect(),
        indices: triangles.into_iter().flatten().collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::normals::face_normal_f32;

    fn d(p: [f32; 3]) -> DVec3 {
        DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]))
    }

    /// Every triangle is non-degenerate and its face normal agrees with its vertex normals
    /// (dot > `min_dot`), i.e. it is counter-clockwise seen from where the normals point.
    fn assert_ccw_outward(m: &Mesh, min_dot: f64) {
        assert_eq!(m.positions.len(), m.normals.len());
        for t in m.indices.chunks(3) {
            let p = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
            let n = face_normal_f32(p[0], p[1], p[2]).expect("non-degenerate");
            for &v in t {
                let dot = n.dot(d(m.normals[v as usize]));
                assert!(dot > min_dot, "triangle {t:?}: dot {dot}");
            }
        }
        for n in &m.normals {
            assert!((d(*n).length() - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn cube_layout() {
        let m = cube(2.0);
        assert_eq!((m.positions.len(), m.triangle_count()), (24, 12));
        assert_ccw_outward(&m, 1.0 - 1e-12);
        // Face +X, first corner h·(n − u − v) = (1, −1, −1).
        assert_eq!(m.positions[0], [1.0, -1.0, -1.0]);
        assert_eq!(m.normals[4], [-1.0, 0.0, 0.0]);
        for p in &m.positions {
            assert!(p.iter().all(|c| c.abs() == 1.0));
        }
        assert!(m.is_closed());
    }

    #[test]
    fn plane_layout() {
        let m = plane(4.0);
        assert_eq!(
            m.positions,
            vec![
                [-2.0, 0.0, -2.0],
                [-2.0, 0.0, 2.0],
                [2.0, 0.0, 2.0],
                [2.0, 0.0, -2.0]
            ]
        );
        assert_eq!(m.normals, vec![[0.0, 1.0, 0.0]; 4]);
        assert_eq!(m.indices, vec![0, 1, 2, 0, 2, 3]);
        assert_ccw_outward(&m, 1.0 - 1e-12);
        assert!(!m.is_closed());
    }

    #[test]
    fn torus_layout_and_normals() {
        let (major, minor) = (2.0, 0.5);
        let m = torus(major, minor, 24, 12);
        assert_eq!(m.positions.len(), 25 * 13);
        assert_eq!(m.triangle_count(), 2 * 24 * 12);
        assert_ccw_outward(&m, 0.8);
        // Vertex (0, 0): outer equator on +Z. Vertex (0, 3): top of the tube.
        assert_eq!(m.positions[0], [0.0, 0.0, 2.5]);
        assert!((d(m.positions[3]) - DVec3::new(0.0, 0.5, 2.0)).length() < 1e-6);
        for (p, n) in m.positions.iter().zip(&m.normals) {
            let (p, n) = (d(*p), d(*n));
            let centre = major * DVec3::new(p.x, 0.0, p.z).normalize();
            assert!(((p - centre) / minor - n).length() < 1e-6);
        }
        // Seams repeat bit for bit.
        assert_eq!(m.positions[24 * 13 + 5], m.positions[5]);
        assert_eq!(m.positions[12], m.positions[0]);
        assert!(m.is_closed());
    }

    #[test]
    fn icosphere_counts_and_normals() {
        for k in 0..=3u32 {
            let m = icosphere(k, 1.5);
            assert_eq!(m.triangle_count(), 20 * 4usize.pow(k));
            assert_eq!(m.positions.len(), 10 * 4usize.pow(k) + 2);
            assert_ccw_outward(&m, 0.7);
            for (p, n) in m.positions.iter().zip(&m.normals) {
                assert!((d(*p).length() - 1.5).abs() < 1e-6);
                assert!((d(*p) / 1.5 - d(*n)).length() < 1e-6);
            }
            assert!(m.is_closed());
        }
    }

    #[test]
    fn icosphere_level_7_is_fast_enough_and_valid() {
        let start = std::time::Instant::now();
        let m = icosphere(7, 1.0);
        assert_eq!(m.triangle_count(), 327_680);
        assert_eq!(m.positions.len(), 163_842);
        assert!(m.validate().is_ok());
        assert!(start.elapsed().as_secs() < 20, "{:?}", start.elapsed());
    }
}
