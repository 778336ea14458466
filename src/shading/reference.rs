//! The lighting equation of the notes in f64: the readable reference every GPU path is checked
//! against. It mirrors `shaders/lighting.glsl` function by function (same names, same order):
//!
//! ```text
//! I = I_emit + k_a I_a + Σ_l f_rad_atten · f_ang_atten · ( k_d I_l (N·L) + k_s I_l (R·V)^n )
//! ```
//!
//! All vectors are in view space: the eye sits at the origin, so V = normalize(−P).

use glam::DVec3;

use super::{LightKind, Material, SpecularModel, ViewLight};

/// Emission: I_emit, added once, not lit.
pub fn emission_term(material: &Material) -> DVec3 {
    material.emission
}

/// Ambient: k_a I_a.
pub fn ambient_term(material: &Material, ambient: DVec3) -> DVec3 {
    material.ka * ambient
}

/// Diffuse: k_d I_l max(N·L, 0).
pub fn diffuse_term(material: &Material, intensity: DVec3, n_dot_l: f64) -> DVec3 {
    material.kd * intensity * n_dot_l.max(0.0)
}

/// max(cos, 0)^n, defined as 1 for n = 0 (where `pow(0, 0)` is undefined in GLSL).
pub fn specular_power(cos_angle: f64, n: f64) -> f64 {
    if n == 0.0 {
        return 1.0;
    }
    cos_angle.max(0.0).powf(n)
}

/// The cosine the specular term raises to the power n: R·V (Phong) or N·H (Blinn, H the unit
/// half vector of L and V; 0 when L = −V and there is none).
pub fn specular_cosine(material: &Material, n: DVec3, l: DVec3, v: DVec3) -> f64 {
    match material.specular {
        SpecularModel::Blinn => {
            let h = l + v;
            let length = h.length();
            if length == 0.0 {
                0.0
            } else {
                n.dot(h / length)
            }
        }
        SpecularModel::Phong => reflect(-l, n).dot(v),
    }
}

/// Specular: k_s I_l (R·V)^n (or (N·H)^n for Blinn), zero where N·L ≤ 0.
pub fn specular_term(
    material: &Material,
    intensity: DVec3,
    n: DVec3,
    l: DVec3,
    v: DVec3,
    n_dot_l: f64,
) -> DVec3 {
    if n_dot_l <= 0.0 {
        return DVec3::ZERO;
    }
    material.ks * intensity * specular_power(specular_cosine(material, n, l, v), material.shininess)
}

/// V, the unit vector from `p` to a perspective eye at the view-space origin (+z for a point at
/// the eye itself, which has no direction to it).
pub fn view_vector(p: DVec3) -> DVec3 {
    let distance = p.length();
    if distance == 0.0 {
        DVec3::Z
    } else {
        -p / distance
    }
}

/// GLSL's `reflect(I, N) = I − 2 (N·I) N`; with I = −L this is R = 2 (N·L) N − L.
pub fn reflect(i: DVec3, n: DVec3) -> DVec3 {
    i - 2.0 * n.dot(i) * n
}

/// Radial attenuation 1 / (c + l·d + q·d²); 1 for directional lights.
pub fn radial_attenuation(light: &ViewLight, d: f64) -> f64 {
    if light.kind == LightKind::Directional {
        return 1.0;
    }
    let [c, l, q] = light.attenuation.to_array();
    1.0 / (c + l * d + q * d * d).max(MIN_ATTENUATION_DENOMINATOR)
}

/// Below this distance a point or spot light is "on" the surface: no direction, no light
/// (`MIN_LIGHT_DISTANCE`, shared with `shaders/lighting.glsl`).
pub const MIN_LIGHT_DISTANCE: f64 = crate::shader_constants::MIN_LIGHT_DISTANCE;

/// The smallest denominator of the radial attenuation, which keeps f_rad finite in f32 when
/// c = 0 and a light is very close (shared with `shaders/lighting.glsl`).
pub const MIN_ATTENUATION_DENOMINATOR: f64 = crate::shader_constants::MIN_ATTENUATION_DENOMINATOR;

/// Angular attenuation of a spot light: max(−L·D, 0)^exponent inside the cone (times the soft
/// edge between `cos_cutoff` and `cos_inner`), 0 outside; 1 for other lights.
pub fn angular_attenuation(light: &ViewLight, l: DVec3) -> f64 {
    if light.kind != LightKind::Spot {
        return 1.0;
    }
    let cos_angle = (-l).dot(light.direction);
    if cos_angle < light.cos_cutoff {
        return 0.0;
    }
    let mut edge = 1.0;
    if light.cos_inner > light.cos_cutoff {
        edge =
            ((cos_angle - light.cos_cutoff) / (light.cos_inner - light.cos_cutoff)).clamp(0.0, 1.0);
    }
    specular_power(cos_angle, light.exponent) * edge
}

/// The unit vector L from the surface point `p` to the light, and the distance d (0 for
/// directional lights). A light exactly at `p` has no direction: L = 0, so N·L = 0.
pub fn light_vector(light: &ViewLight, p: DVec3) -> (DVec3, f64) {
    if light.kind == LightKind::Directional {
        return (-light.direction, 0.0);
    }
    let to_light = light.position - p;
    let d = to_light.length();
    if d < MIN_LIGHT_DISTANCE {
        return (DVec3::ZERO, d);
    }
    (to_light / d, d)
}

/// The terms of the equation at one point; their sum is I.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhongTerms {
    /// I_emit.
    pub emission: DVec3,
    /// k_a I_a.
    pub ambient: DVec3,
    /// Σ_l f_rad f_ang k_d I_l (N·L).
    pub diffuse: DVec3,
    /// Σ_l f_rad f_ang k_s I_l (R·V)^n.
    pub specular: DVec3,
}

impl PhongTerms {
    /// I, the sum of the terms.
    pub fn total(&self) -> DVec3 {
        self.emission + self.ambient + self.diffuse + self.specular
    }
}

/// Every term at the view-space point `p` with unit normal `n`. A light that the surface faces
/// away from (N·L ≤ 0, also when the light sits on the surface) adds nothing.
pub fn phong_terms(
    material: &Material,
    ambient: DVec3,
    lights: &[ViewLight],
    p: DVec3,
    n: DVec3,
) -> PhongTerms {
    phong_terms_seen_from(material, ambient, lights, p, n, view_vector(p))
}

/// [`phong_terms`] with the unit vector `v` to the eye given: +z for an orthographic camera,
/// whose eye is infinitely far away.
pub fn phong_terms_seen_from(
    material: &Material,
    ambient: DVec3,
    lights: &[ViewLight],
    p: DVec3,
    n: DVec3,
    v: DVec3,
) -> PhongTerms {
    let mut terms = PhongTerms {
        emission: emission_term(material),
        ambient: ambient_term(material, ambient),
        ..PhongTerms::default()
    };
    for light in lights {
        let (l, d) = light_vector(light, p);
        let n_dot_l = n.dot(l);
        if n_dot_l <= 0.0 {
            continue;
        }
        let attenuation = radial_attenuation(light, d) * angular_attenuation(light, l);
        terms.diffuse += attenuation * diffuse_term(material, light.intensity, n_dot_l);
        terms.specular += attenuation * specular_term(material, light.intensity, n, l, v, n_dot_l);
    }
    terms
}

/// One light's share: f_rad f_ang (k_d I_l (N·L) + k_s I_l (R·V)^n).
pub fn light_contribution(material: &Material, light: &ViewLight, p: DVec3, n: DVec3) -> DVec3 {
    let terms = phong_terms(
        &Material {
            ka: DVec3::ZERO,
            emission: DVec3::ZERO,
            ..*material
        },
        DVec3::ZERO,
        &[*light],
        p,
        n,
    );
    terms.diffuse + terms.specular
}

/// The whole equation, I = I_emit + k_a I_a + Σ_l f_rad f_ang (k_d I_l (N·L) + k_s I_l (R·V)^n),
/// at the view-space point `p` with unit normal `n`.
pub fn phong_illumination(
    material: &Material,
    ambient: DVec3,
    lights: &[ViewLight],
    p: DVec3,
    n: DVec3,
) -> DVec3 {
    phong_terms(material, ambient, lights, p, n).total()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shading::Light;
    use glam::DMat4;

    fn white_plastic() -> Material {
        Material {
            ka: DVec3::splat(0.1),
            kd: DVec3::splat(0.5),
            ks: DVec3::splat(0.4),
            emission: DVec3::ZERO,
            shininess: 10.0,
            specular: SpecularModel::Phong,
            toon: crate::shading::Toon::from_kd(DVec3::splat(0.5)),
        }
    }

    fn point_light_at(position: DVec3) -> ViewLight {
        let mut light = Light::new(LightKind::Point);
        light.position = position;
        light.to_view(&DMat4::IDENTITY)
    }

    #[test]
    fn head_on_light_gives_ambient_plus_diffuse_plus_full_specular() {
        // Eye and light both straight above the point: N·L = 1, R = V, so (R·V)^n = 1.
        let m = white_plastic();
        let p = DVec3::new(0.0, 0.0, -2.0);
        let light = point_light_at(DVec3::ZERO);
        let i = phong_illumination(&m, DVec3::splat(0.2), &[light], p, DVec3::Z);
        let expected = 0.1 * 0.2 + 0.5 + 0.4;
        assert!((i.x - expected).abs() < 1e-12, "{i}");
    }

    #[test]
    fn no_specular_where_the_light_is_behind_the_surface() {
        let m = white_plastic();
        let p = DVec3::new(0.0, 0.0, -2.0);
        let light = point_light_at(DVec3::new(0.0, 0.0, -5.0));
        let i = light_contribution(&m, &light, p, DVec3::Z);
        assert_eq!(i, DVec3::ZERO);
    }

    #[test]
    fn specular_falls_with_the_angle_between_r_and_v() {
        let m = white_plastic();
        let n = DVec3::Z;
        let l = DVec3::new(1.0, 0.0, 1.0).normalize();
        // R = (−1, 0, 1)/√2; with V = (0, 0, 1) the cosine is 1/√2.
        let s = specular_term(&m, DVec3::ONE, n, l, DVec3::Z, n.dot(l));
        assert!((s.x - 0.4 * (0.5f64.sqrt()).powf(10.0)).abs() < 1e-12);
    }

    #[test]
    fn shininess_zero_gives_exactly_ks_il_on_the_lit_side() {
        let mut m = white_plastic();
        m.shininess = 0.0;
        let n = DVec3::Z;
        let l = DVec3::new(0.0, 1.0, 0.01).normalize();
        let v = DVec3::new(0.0, 1.0, 0.0); // R·V < 0 here
        assert_eq!(
            specular_term(&m, DVec3::ONE, n, l, -v, n.dot(l)),
            DVec3::splat(0.4)
        );
    }

    #[test]
    fn radial_attenuation_follows_c_l_q() {
        let mut light = point_light_at(DVec3::ZERO);
        light.attenuation = DVec3::new(1.0, 0.5, 0.25);
        assert!((radial_attenuation(&light, 2.0) - 1.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn light_on_the_surface_has_no_direction_and_no_nan() {
        let m = white_plastic();
        let p = DVec3::new(0.0, 0.0, -1.0);
        let i = light_contribution(&m, &point_light_at(p), p, DVec3::Z);
        assert!(i.is_finite());
    }
}
