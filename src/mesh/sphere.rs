//! The UV sphere, defined so that anyone can rebuild it exactly.
//!
//! Vertex (i, j), for rings i = 0..=R and segments j = 0..=S (the seam column j = S repeats j = 0),
//! has index a = i·(S+1) + j and sits at θ = π·i/R, φ = 2π·j/S:
//! p = radius · (sin θ sin φ, cos θ, sin θ cos φ), with the normal n = p/|p| exactly
//! (the notes' "Smooth Shading": if centred at the origin, n = p). The seam is computed with
//! φ = 2π·(j mod S)/S and the poles with sin θ = 0, so that the seam column repeats j = 0 and
//! each pole's vertices coincide bit for bit (f64 gives sin 2π ≈ −2.4e-16 and sin π ≈ 1.2e-16):
//! welding by position then closes the mesh.
//! Each quad a, b = a+S+1, c = a+S+2, d = a+1 gives the triangles (a, b, d), left out on the top
//! ring i = 0, and (d, b, c), left out on the bottom ring i = R−1: both would have zero area at a
//! pole. Seen from outside, every triangle is counter-clockwise.

use super::Mesh;

/// A UV sphere with `segments` ≥ 3 columns of longitude and `rings` ≥ 2 rows of latitude.
pub fn uv_sphere(segments: u32, rings: u32, radius: f64) -> Mesh {
    let (s, r) = (segments.max(3), rings.max(2));
    let mut mesh = Mesh::default();
    for i in 0..=r {
        let theta = std::f64::consts::PI * f64::from(i) / f64::from(r);
        let sin_theta = if i == 0 || i == r { 0.0 } else { theta.sin() };
        for j in 0..=s {
            let phi = 2.0 * std::f64::consts::PI * f64::from(j % s) / f64::from(s);
            let n = [sin_theta * phi.sin(), theta.cos(), sin_theta * phi.cos()];
            mesh.normals.push(n.map(|c| c as f32));
            mesh.positions.push(n.map(|c| (c * radius) as f32));
        }
    }
    for i in 0..r {
        for j in 0..s {
            let a = i * (s + 1) + j;
            let (b, c, d) = (a + s + 1, a + s + 2, a + 1);
            if i != 0 {
                mesh.indices.extend([a, b, d]);
            }
            if i != r - 1 {
                mesh.indices.extend([d, b, c]);
            }
        }
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sub(a: [f32; 3], b: [f32; 3]) -> [f64; 3] {
        [0, 1, 2].map(|k| f64::from(a[k]) - f64::from(b[k]))
    }

    #[test]
    fn counts_follow_the_definition() {
        let m = uv_sphere(12, 6, 1.0);
        assert_eq!(m.positions.len(), 7 * 13);
        // 2 triangles per quad, minus one per quad on each pole ring.
        assert_eq!(m.triangle_count(), 2 * 12 * 6 - 2 * 12);
    }

    #[test]
    fn triangles_are_counter_clockwise_seen_from_outside_and_none_is_degenerate() {
        let m = uv_sphere(16, 8, 2.0);
        for t in m.indices.chunks(3) {
            let [p0, p1, p2] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
            let (e1, e2) = (sub(p1, p0), sub(p2, p0));
            let n = [
                e1[1] * e2[2] - e1[2] * e2[1],
                e1[2] * e2[0] - e1[0] * e2[2],
                e1[0] * e2[1] - e1[1] * e2[0],
            ];
            let centroid: [f64; 3] = [0, 1, 2].map(|k| f64::from(p0[k] + p1[k] + p2[k]) / 3.0);
            let outward = n[0] * centroid[0] + n[1] * centroid[1] + n[2] * centroid[2];
            assert!(
                outward > 1e-6,
                "triangle {t:?} is not counter-clockwise from outside"
            );
        }
    }

    #[test]
    fn normals_are_the_unit_positions() {
        let m = uv_sphere(7, 3, 3.0);
        for (p, n) in m.positions.iter().zip(&m.normals) {
            let len = n.iter().map(|c| c * c).sum::<f32>().sqrt();
            assert!((len - 1.0).abs() < 1e-6);
            for k in 0..3 {
                assert!((p[k] / 3.0 - n[k]).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn seam_and_poles_repeat_bit_for_bit() {
        let m = uv_sphere(9, 5, 2.0);
        for i in 0..=5 {
            assert_eq!(m.positions[i * 10 + 9], m.positions[i * 10], "ring {i}");
        }
        for j in 0..=9 {
            assert_eq!(m.positions[j].map(|c| c + 0.0), [0.0, 2.0, 0.0]);
            assert_eq!(m.positions[50 + j].map(|c| c + 0.0), [0.0, -2.0, 0.0]);
        }
    }

    #[test]
    fn vertex_one_is_where_the_formula_puts_it() {
        // i = 1, j = 1 on S = 4, R = 2: a = 1·5 + 1 = 6, θ = π/2, φ = π/2 → (1, 0, 0).
        let m = uv_sphere(4, 2, 1.0);
        let p = m.positions[6];
        assert!((p[0] - 1.0).abs() < 1e-6 && p[1].abs() < 1e-6 && p[2].abs() < 1e-6);
    }
}
