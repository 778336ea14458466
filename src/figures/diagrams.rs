//! The diagrams every shading course draws, as SVG, from vectors and normals vkshade computes
//! with its own functions (`shading::reference`, `mesh::face_normal`, `mesh::smooth_normals`): the
//! numbers printed on a diagram are the ones the code gives.

use glam::DVec3;

use super::svg::{Point, Svg, colour};
use crate::mesh::{NormalMode, NormalOptions, face_normal, smooth_normals};
use crate::shading::reference;
use crate::shading::{LightKind, ViewLight};

/// A 2D direction at `degrees` from the normal (+y), positive to the right.
fn from_normal(degrees: f64) -> DVec3 {
    let a = degrees.to_radians();
    DVec3::new(a.sin(), a.cos(), 0.0)
}

/// The angle of `v` from +y, positive to the right, in degrees.
fn angle_from_normal(v: DVec3) -> f64 {
    v.x.atan2(v.y).to_degrees()
}

/// The screen point `length` pixels from `origin` along the 2D direction `v` (y up).
fn along(origin: Point, v: DVec3, length: f64) -> Point {
    (origin.0 + length * v.x, origin.1 - length * v.y)
}

/// The SVG arc angle (from +x, counter-clockwise) of a direction given from the normal.
fn arc_angle(degrees_from_normal: f64) -> f64 {
    (90.0 - degrees_from_normal).to_radians()
}

/// N, L, V, R and H at a surface point, with the angles between them and the half vector's
/// derivation: the angle between N and H is half the angle between R and V.
pub fn vectors() -> String {
    let (theta, phi) = (45.0, 25.0); // L at θ to the left of N, V at φ to the right
    let n = DVec3::Y;
    let l = from_normal(-theta);
    let v = from_normal(phi);
    let r = reference::reflect(-l, n);
    let h = (l + v).normalize();
    let r_dot_v_angle = r.dot(v).clamp(-1.0, 1.0).acos().to_degrees();
    let n_dot_h_angle = n.dot(h).clamp(-1.0, 1.0).acos().to_degrees();

    let mut svg = Svg::new(780, 330);
    let p = (190.0, 250.0);
    // The surface: a gentle arc through P, tangent to the x axis there.
    let surface: Vec<Point> = (0..=40)
        .map(|i| {
            let x = -150.0 + 7.5 * f64::from(i);
            (p.0 + x, p.1 + x * x / 1400.0)
        })
        .collect();
    svg.polyline(&surface, colour::SURFACE, 2.5, false);
    svg.circle(p, 3.5, colour::TEXT, colour::TEXT);
    svg.text((p.0 + 6.0, p.1 + 20.0), "P", 15.0, colour::TEXT, "start");
    let length = 140.0;
    for (vector, name, c) in [
        (n, "N", colour::NORMAL),
        (l, "L", colour::LIGHT),
        (v, "V", colour::VIEW),
        (r, "R", colour::REFLECTION),
        (h, "H", colour::HALF),
    ] {
        let tip = along(p, vector, length);
        svg.arrow(p, tip, c, 2.5);
        let label = along(p, vector, length + 16.0);
        svg.text((label.0, label.1 + 5.0), name, 16.0, c, "middle");
    }
    // The light and the eye, beyond L and V.
    let sun = along(p, l, length + 42.0);
    svg.circle(sun, 10.0, "#ffd35c", colour::LIGHT);
    let eye = along(p, v, length + 44.0);
    svg.polygon(
        &[
            (eye.0 - 13.0, eye.1),
            (eye.0, eye.1 - 7.0),
            (eye.0 + 13.0, eye.1),
            (eye.0, eye.1 + 7.0),
        ],
        "#ffffff",
        colour::VIEW,
    );
    svg.circle(eye, 3.5, colour::VIEW, colour::VIEW);
    // The angles: θ between L and N and between N and R (mirror), and α = ∠(R, V), β = ∠(N, H).
    let arcs = [
        (angle_from_normal(l), 0.0, 52.0, colour::LIGHT, "θ"),
        (0.0, angle_from_normal(r), 60.0, colour::REFLECTION, "θ"),
        (
            angle_from_normal(v),
            angle_from_normal(r),
            92.0,
            colour::VIEW,
            "α",
        ),
        (angle_from_normal(h), 0.0, 112.0, colour::HALF, "β"),
    ];
    for (from, to, radius, c, label) in arcs {
        svg.arc(p, radius, arc_angle(from), arc_angle(to), c);
        let middle = from_normal((from + to) / 2.0);
        let at = along(p, middle, radius + 11.0);
        svg.text((at.0, at.1 + 4.0), label, 13.0, c, "middle");
    }
    let x = 360.0;
    let lines = [
        ("At P, every vector of unit length:", colour::TEXT),
        ("N  the surface normal", colour::NORMAL),
        ("L  towards the light", colour::LIGHT),
        ("V  towards the eye", colour::VIEW),
        ("R = 2(N·L)N − L  = reflect(−L, N)", colour::REFLECTION),
        ("H = (L + V) / |L + V|, the half vector", colour::HALF),
        ("", colour::TEXT),
        (
            "Phong's highlight: (R·V)^n;  Blinn's: (N·H)^n.",
            colour::TEXT,
        ),
        (
            "With L at −θ and V at +φ from N (in their plane),",
            colour::TEXT,
        ),
        ("R is at +θ and H at (φ − θ)/2, so", colour::TEXT),
        ("α = ∠(R, V) = θ − φ = 2 ∠(N, H) = 2β.", colour::TEXT),
    ];
    for (i, (line, c)) in lines.iter().enumerate() {
        svg.text((x, 40.0 + 20.0 * i as f64), line, 13.0, c, "start");
    }
    svg.text(
        (x, 40.0 + 20.0 * lines.len() as f64 + 6.0),
        &format!(
            "Here (computed): θ = {theta:.0}°, φ = {phi:.0}°, α = {r_dot_v_angle:.1}°, β = {n_dot_h_angle:.1}°."
        ),
        13.0,
        colour::TEXT,
        "start",
    );
    svg.finish()
}

/// An oblique projection for the 3D diagrams: turned `yaw` about y, tilted `pitch` towards the
/// viewer, `scale` pixels per unit, centred at `centre`.
struct Projection {
    centre: Point,
    scale: f64,
    yaw: f64,
    pitch: f64,
}

impl Projection {
    fn at(&self, p: DVec3) -> Point {
        let (sy, cy) = self.yaw.to_radians().sin_cos();
        let (sp, cp) = self.pitch.to_radians().sin_cos();
        // x to the right, y up, z towards the viewer (right-handed), then tilted so that the
        // viewer looks down on the xz plane: nearer points lower on the page.
        let x = p.x * cy - p.z * sy;
        let z = p.x * sy + p.z * cy;
        let y = p.y * cp - z * sp;
        (
            self.centre.0 + self.scale * x,
            self.centre.1 - self.scale * y,
        )
    }

    /// How squarely a unit normal `n` faces the viewer: the cosine of its angle to the direction
    /// towards the viewer (0: edge-on, below 0: facing away).
    #[cfg(test)]
    fn facing(&self, n: DVec3) -> f64 {
        let (sy, cy) = self.yaw.to_radians().sin_cos();
        let (sp, cp) = self.pitch.to_radians().sin_cos();
        n.dot(DVec3::new(sy * cp, sp, cy * cp))
    }

    /// Depth towards the viewer (larger is nearer).
    fn depth(&self, p: DVec3) -> f64 {
        let (sy, cy) = self.yaw.to_radians().sin_cos();
        let (sp, cp) = self.pitch.to_radians().sin_cos();
        let z = p.x * sy + p.z * cy;
        z * cp + p.y * sp
    }
}

fn vector_text(v: DVec3) -> String {
    // Rounded first, so that −0.001 shows as 0.00, not −0.00.
    let c = |x: f64| (x * 100.0).round() / 100.0 + 0.0;
    format!("({:.2}, {:.2}, {:.2})", c(v.x), c(v.y), c(v.z))
}

/// The triangle p0 p1 p2, its two edges from p0 and the normal their cross product gives, with
/// the right-hand rule.
pub fn triangle_normal() -> String {
    let p = [
        DVec3::new(-1.0, 0.0, 0.6),
        DVec3::new(1.2, 0.0, 0.9),
        DVec3::new(0.1, 0.0, -1.1),
    ];
    let normal = face_normal(p[0], p[1], p[2]).unwrap_or(DVec3::Y);
    let centroid = (p[0] + p[1] + p[2]) / 3.0;
    let view = Projection {
        centre: (170.0, 190.0),
        scale: 95.0,
        yaw: 20.0,
        pitch: 25.0,
    };
    let mut svg = Svg::new(780, 320);
    let corners: Vec<Point> = p.iter().map(|&q| view.at(q)).collect();
    svg.polygon(&corners, "#e8eef7", colour::SURFACE);
    for (i, name) in ["p0", "p1", "p2"].iter().enumerate() {
        let away = view.at(p[i] + (p[i] - centroid) * 0.18);
        svg.text((away.0, away.1 + 5.0), name, 15.0, colour::TEXT, "middle");
    }
    svg.arrow(view.at(p[0]), view.at(p[1]), colour::LIGHT, 2.0);
    svg.arrow(view.at(p[0]), view.at(p[2]), colour::VIEW, 2.0);
    let e1 = view.at((p[0] + p[1]) / 2.0 - DVec3::new(0.0, 0.0, -0.18));
    svg.text(e1, "p1 − p0", 13.0, colour::LIGHT, "middle");
    let e2 = view.at((p[0] + p[2]) / 2.0 + DVec3::new(-0.35, 0.0, 0.0));
    svg.text(e2, "p2 − p0", 13.0, colour::VIEW, "middle");
    svg.arrow(
        view.at(centroid),
        view.at(centroid + 1.3 * normal),
        colour::NORMAL,
        2.5,
    );
    let tip = view.at(centroid + 1.42 * normal);
    svg.text((tip.0, tip.1), "n", 16.0, colour::NORMAL, "middle");
    // The order p0 → p1 → p2 around the centroid: counter-clockwise seen from where n points.
    let ring: Vec<Point> = (0..=28)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * f64::from(i) / 36.0 + 2.3;
            view.at(centroid + 0.32 * DVec3::new(a.cos(), 0.0, -a.sin()))
        })
        .collect();
    svg.polyline(&ring, colour::HALF, 1.5, false);
    if let [.., before, last] = ring.as_slice() {
        svg.arrow(*before, *last, colour::HALF, 1.5);
    }
    let x = 360.0;
    let lines = [
        "The plane of p0, p1, p2: n · (p − p0) = 0, with",
        "n = (p1 − p0) × (p2 − p0), then n ← n / |n|.",
        "",
        "Right-hand rule: the fingers curl p0 → p1 → p2,",
        "the thumb points along n, out of the side from",
        "which the corners run counter-clockwise (vkshade's",
        "meshes and OBJ files list them so, seen from outside).",
        "",
        "The notes write n = (p2 − p0) × (p1 − p0): the",
        "same rule for corners listed clockwise from outside.",
    ];
    for (i, line) in lines.iter().enumerate() {
        svg.text(
            (x, 40.0 + 20.0 * i as f64),
            line,
            13.0,
            colour::TEXT,
            "start",
        );
    }
    svg.text(
        (x, 40.0 + 20.0 * lines.len() as f64 + 8.0),
        &format!("Here (mesh::face_normal): n = {}", vector_text(normal)),
        13.0,
        colour::NORMAL,
        "start",
    );
    svg.finish()
}

/// A vertex shared by four faces, each face's normal, and the vertex normal as their normalized
/// sum (the notes' "Vertex Normal Vector"), computed by `mesh::smooth_normals`.
pub fn vertex_normal() -> String {
    let (apex, ring) = VERTEX_NORMAL_CORNERS;
    // Four triangles (apex, ring[i], ring[i+1]), counter-clockwise seen from above.
    let mut positions = vec![apex.as_vec3().to_array()];
    positions.extend(ring.iter().map(|p| p.as_vec3().to_array()));
    let indices: Vec<u32> = (0..4u32)
        .flat_map(|i| [0, 1 + i, 1 + (i + 1) % 4])
        .collect();
    let options = NormalOptions {
        mode: NormalMode::Average,
        ..NormalOptions::default()
    };
    let mesh = smooth_normals(&positions, &indices, &options);
    let vertex = DVec3::from_array(mesh.normals[0].map(f64::from)).normalize();
    let faces: Vec<(usize, DVec3, DVec3)> = (0..4)
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % 4]);
            let normal = face_normal(apex, a, b).unwrap_or(DVec3::Y);
            (i, (apex + a + b) / 3.0, normal)
        })
        .collect();
    let view = VERTEX_NORMAL_VIEW;
    let mut svg = Svg::new(780, 330);
    let mut order = faces.clone();
    order.sort_by(|a, b| view.depth(a.1).total_cmp(&view.depth(b.1)));
    for &(i, centroid, normal) in &order {
        let (a, b) = (ring[i], ring[(i + 1) % 4]);
        svg.polygon(
            &[view.at(apex), view.at(a), view.at(b)],
            "#e8eef7",
            colour::SURFACE,
        );
        svg.arrow(
            view.at(centroid),
            view.at(centroid + 0.55 * normal),
            colour::LIGHT,
            1.8,
        );
        let label = view.at(centroid + 0.66 * normal);
        svg.text(
            (label.0, label.1 + 4.0),
            &format!("N{}", i + 1),
            13.0,
            colour::LIGHT,
            "middle",
        );
    }
    svg.arrow(
        view.at(apex),
        view.at(apex + 1.1 * vertex),
        colour::NORMAL,
        3.0,
    );
    let tip = view.at(apex + 1.25 * vertex);
    svg.text((tip.0, tip.1 + 4.0), "N_v", 15.0, colour::NORMAL, "middle");
    let x = 360.0;
    svg.text(
        (x, 40.0),
        "N_v = (N1 + N2 + N3 + N4) / |N1 + N2 + N3 + N4|",
        13.0,
        colour::TEXT,
        "start",
    );
    for &(i, _, normal) in &faces {
        svg.text(
            (x, 72.0 + 20.0 * i as f64),
            &format!("N{} = {}", i + 1, vector_text(normal)),
            13.0,
            colour::LIGHT,
            "start",
        );
    }
    svg.text(
        (x, 72.0 + 20.0 * 4.0 + 8.0),
        &format!("N_v = {}", vector_text(vertex)),
        13.0,
        colour::NORMAL,
        "start",
    );
    let lines = [
        "computed by mesh::smooth_normals with",
        "normals = \"average\": each face counts once.",
        "The faces are unit normals first, so a large",
        "face weighs no more than a small one.",
    ];
    for (i, line) in lines.iter().enumerate() {
        svg.text(
            (x, 200.0 + 20.0 * i as f64),
            line,
            13.0,
            colour::TEXT,
            "start",
        );
    }
    svg.finish()
}

/// The vertex of [`vertex_normal`] and the ring of corners around it (four triangles).
const VERTEX_NORMAL_CORNERS: (DVec3, [DVec3; 4]) = (
    DVec3::new(0.1, 0.85, 0.05),
    [
        DVec3::new(1.1, 0.0, 0.1),
        DVec3::new(0.1, 0.15, -1.0),
        DVec3::new(-1.0, -0.1, 0.0),
        DVec3::new(0.0, 0.05, 1.05),
    ],
);

/// How [`vertex_normal`] looks at its faces: from high enough that all four face the viewer, and
/// from a side where no face normal points at the viewer (its arrow would be a dot).
const VERTEX_NORMAL_VIEW: Projection = Projection {
    centre: (175.0, 200.0),
    scale: 120.0,
    yaw: 0.0,
    pitch: 60.0,
};

/// GLSL's smoothstep, for the comparison the spot diagram draws (vkshade does not use it).
fn smoothstep(edge0: f64, edge1: f64, x: f64) -> f64 {
    let t = ((x - edge0) / (edge1 - edge0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The spot light's cone, its cutoff and inner angles, and f_ang against the angle θ from the
/// spot's axis, evaluated by `shading::reference::angular_attenuation` (the soft edge, a linear
/// ramp in cos θ), beside GLSL's smoothstep.
pub fn spot_cone() -> String {
    let (cutoff, inner) = (25.0f64, 15.0f64);
    let spot = ViewLight {
        kind: LightKind::Spot,
        position: DVec3::ZERO,
        direction: DVec3::NEG_Y,
        intensity: DVec3::ONE,
        attenuation: DVec3::X,
        cos_cutoff: cutoff.to_radians().cos(),
        cos_inner: inner.to_radians().cos(),
        exponent: 0.0,
    };
    let mut svg = Svg::new(680, 340);
    // Left: the cone seen from the side.
    let apex = (150.0, 40.0);
    let depth = 240.0;
    let edge = |degrees: f64| (apex.0 + depth * degrees.to_radians().tan(), apex.1 + depth);
    svg.polygon(&[apex, edge(-cutoff), edge(cutoff)], "#fff1cf", "#fff1cf");
    svg.polygon(&[apex, edge(-inner), edge(inner)], "#ffd98a", "#ffd98a");
    for degrees in [-cutoff, cutoff] {
        svg.line(apex, edge(degrees), colour::LIGHT, 1.5);
    }
    for degrees in [-inner, inner] {
        svg.dashed(apex, edge(degrees), colour::LIGHT, 1.2);
    }
    svg.line(
        (20.0, apex.1 + depth),
        (290.0, apex.1 + depth),
        colour::SURFACE,
        2.0,
    );
    svg.arrow(apex, (apex.0, apex.1 + 110.0), colour::NORMAL, 2.5);
    svg.text(
        (apex.0 - 10.0, apex.1 + 110.0),
        "D",
        15.0,
        colour::NORMAL,
        "end",
    );
    svg.circle(apex, 8.0, "#ffd35c", colour::LIGHT);
    // A point on the floor in the ramp, with L back to the light and θ.
    let theta_p = 20.0;
    let p = edge(theta_p);
    svg.circle(p, 3.5, colour::TEXT, colour::TEXT);
    svg.text((p.0 + 8.0, p.1 - 6.0), "P", 14.0, colour::TEXT, "start");
    let back = (
        apex.0 + (p.0 - apex.0) * 0.45,
        apex.1 + (p.1 - apex.1) * 0.45,
    );
    svg.arrow(p, back, colour::LIGHT, 2.0);
    svg.text(
        (back.0 - 10.0, back.1 + 4.0),
        "L",
        14.0,
        colour::LIGHT,
        "end",
    );
    // θ between its two legs: the axis D and the ray from the spot to P.
    svg.line(apex, p, colour::TEXT, 0.8);
    svg.arc(
        apex,
        70.0,
        (-90.0f64).to_radians(),
        (-90.0 + theta_p).to_radians(),
        colour::TEXT,
    );
    // θ_i and θ_c on the other side, from the axis to the inner (dashed) and the cutoff edge.
    for (degrees, radius, label) in [(inner, 150.0, "θ_i"), (cutoff, 196.0, "θ_c")] {
        svg.arc(
            apex,
            radius,
            (-90.0 - degrees).to_radians(),
            (-90.0f64).to_radians(),
            colour::TEXT,
        );
        // Just beyond the edge the arc ends on.
        let beyond = (-90.0 - degrees - 6.0).to_radians();
        svg.text(
            (
                apex.0 + radius * beyond.cos(),
                apex.1 - radius * beyond.sin() + 4.0,
            ),
            label,
            12.0,
            colour::TEXT,
            "middle",
        );
    }
    svg.text(
        (apex.0 + 14.0, apex.1 + 86.0),
        "θ",
        13.0,
        colour::TEXT,
        "middle",
    );
    svg.text(
        (apex.0, apex.1 + depth + 30.0),
        &format!("inner θ_i = {inner:.0}°, cutoff θ_c = {cutoff:.0}°"),
        12.0,
        colour::TEXT,
        "middle",
    );
    svg.text(
        (apex.0, apex.1 + depth + 48.0),
        "cos θ = −L·D",
        12.0,
        colour::TEXT,
        "middle",
    );
    // Right: f_ang(θ).
    let (x0, y0, w, h) = (380.0, 260.0, 270.0, 180.0);
    let to_screen = |degrees: f64, f: f64| (x0 + w * degrees / 30.0, y0 - h * f);
    svg.line((x0, y0), (x0 + w, y0), colour::TEXT, 1.2);
    svg.line((x0, y0), (x0, y0 - h - 10.0), colour::TEXT, 1.2);
    for degrees in [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0] {
        let (x, _) = to_screen(degrees, 0.0);
        svg.line((x, y0), (x, y0 + 5.0), colour::TEXT, 1.0);
        svg.text(
            (x, y0 + 19.0),
            &format!("{degrees:.0}°"),
            11.0,
            colour::TEXT,
            "middle",
        );
    }
    for f in [0.0, 0.5, 1.0] {
        let (_, y) = to_screen(0.0, f);
        svg.line((x0 - 5.0, y), (x0, y), colour::TEXT, 1.0);
        svg.text(
            (x0 - 9.0, y + 4.0),
            &format!("{f:.1}"),
            11.0,
            colour::TEXT,
            "end",
        );
    }
    let samples: Vec<f64> = (0..=120).map(|i| f64::from(i) * 0.25).collect();
    let f_ang: Vec<Point> = samples
        .iter()
        .map(|&d| {
            let l = -from_direction(d);
            to_screen(d, reference::angular_attenuation(&spot, l))
        })
        .collect();
    let smooth: Vec<Point> = samples
        .iter()
        .map(|&d| {
            let c = d.to_radians().cos();
            to_screen(d, smoothstep(spot.cos_cutoff, spot.cos_inner, c))
        })
        .collect();
    svg.polyline(&smooth, colour::FAINT, 2.0, true);
    svg.polyline(&f_ang, colour::LIGHT, 2.5, false);
    svg.text(
        (x0 + w / 2.0, y0 + 38.0),
        "θ, the angle from the spot's axis",
        12.0,
        colour::TEXT,
        "middle",
    );
    svg.text(
        (x0 + 8.0, 40.0),
        "f_ang (exponent 0: the edge alone)",
        12.0,
        colour::LIGHT,
        "start",
    );
    svg.text(
        (x0 + 8.0, 58.0),
        "- - GLSL smoothstep, another curve",
        12.0,
        "#888888",
        "start",
    );
    let at_20 = reference::angular_attenuation(&spot, -from_direction(theta_p));
    svg.text(
        (x0 + 8.0, 76.0),
        &format!("f_ang({theta_p:.0}°) = {at_20:.3} (shading::reference)"),
        12.0,
        colour::TEXT,
        "start",
    );
    svg.finish()
}

/// The unit direction `degrees` from the spot's axis (−y), in the xy plane.
fn from_direction(degrees: f64) -> DVec3 {
    let a = degrees.to_radians();
    DVec3::new(a.sin(), -a.cos(), 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_half_vector_halves_the_angle_in_the_plane() {
        let text = vectors();
        assert!(text.contains("α = 20.0°, β = 10.0°"), "{text}");
    }

    #[test]
    fn the_diagrams_state_the_computed_numbers() {
        assert!(
            triangle_normal().contains("n = (0.00, 1.00, 0."),
            "{}",
            triangle_normal()
        );
        assert!(vertex_normal().contains("N_v = ("));
        // All four faces are seen from their front, none edge-on.
        let (apex, ring) = VERTEX_NORMAL_CORNERS;
        for i in 0..4 {
            let n = face_normal(apex, ring[i], ring[(i + 1) % 4]).unwrap();
            let facing = VERTEX_NORMAL_VIEW.facing(n);
            assert!(
                facing > 0.3,
                "face {} is nearly edge-on: {facing:.2}",
                i + 1
            );
            // … and its normal's arrow is not foreshortened to a dot.
            assert!(facing < 0.9, "N{} points at the viewer: {facing:.2}", i + 1);
        }
        // The cone's angles are labelled where they are drawn.
        let cone = spot_cone();
        for label in [">θ<", ">θ_i<", ">θ_c<"] {
            assert!(cone.contains(label), "{label}");
        }
        // f_ang at 20°, halfway in cos between the inner edge (15°) and the cutoff (25°).
        let expected = (20f64.to_radians().cos() - 25f64.to_radians().cos())
            / (15f64.to_radians().cos() - 25f64.to_radians().cos());
        assert!(spot_cone().contains(&format!("f_ang(20°) = {expected:.3}")));
    }
}
