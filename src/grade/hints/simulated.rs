//! Hints from simulated mistakes: the reference's points and normals shaded again in f64 with
//! one classic mistake made, and the mistake named when the difference explains the student's
//! error.

use super::*;

impl<'a> ErrorPattern<'a> {
    /// Yours is the reference shaded with one classic mistake: the reference's points and
    /// normals shaded both ways with the notes' equation in f64 ([`shade`]), and the difference
    /// asked whether it explains yours (at least three quarters of the error's energy).
    pub(super) fn simulated_lighting(&self) -> Option<Hint> {
        self.simulated_mistake(&[
            Mistake::NDotLUnclamped,
            Mistake::SpecularWithoutNDotL,
            Mistake::DirectionalTowardTravel,
            Mistake::NoRadialAttenuation,
            Mistake::InverseSquare,
        ])
    }

    /// [`Self::simulated_mistake`] with the mistakes that move the highlight.
    pub(super) fn simulated_highlight(&self) -> Option<Hint> {
        self.simulated_mistake(&[Mistake::ConstantV, Mistake::WorldEyeV, Mistake::ReflectL])
    }

    fn simulated_mistake(&self, mistakes: &[Mistake]) -> Option<Hint> {
        let view = self.scene.camera.view();
        let lights: Vec<_> = self.scene.lights.iter().map(|l| l.to_view(&view)).collect();
        let eye = self.scene.camera.eye;
        let material = |i: usize| {
            let id = self.terms.cosines.pixels[i][2].round();
            (id >= 0.0)
                .then(|| self.scene.objects.get(id as usize))
                .flatten()
                .map(|o| o.material)
        };
        let explains = |mistake: Mistake| {
            let mut changes = 0.0;
            let rest = self.unexplained(|i| {
                let e = rgb(self.expected.pixels[i]);
                let Some(m) = material(i) else { return e };
                let p = rgb(self.terms.position.pixels[i]);
                let n = rgb(self.terms.normal.pixels[i]).normalize_or_zero();
                let ambient = self.scene.ambient;
                let right = shade(&m, ambient, &lights, p, n, Mistake::None, eye);
                let wrong = shade(&m, ambient, &lights, p, n, mistake, eye);
                changes += (wrong - right).length_squared();
                e + (wrong - right)
            });
            // Phong shading is the equation at each pixel, so yours is the simulation up to
            // rounding; Gouraud's interpolated vertex shades only approximate it.
            let gouraud = self
                .scene
                .objects
                .iter()
                .any(|o| o.shading == crate::shading::ShadingMethod::Gouraud);
            changes > 0.0 && rest <= if gouraud { 0.01 } else { 0.02 }
        };
        let (concept, text, focus) = [
            (
                Mistake::NDotLUnclamped,
                Concept::NDotLUnclamped,
                "yours is the reference with N·L unclamped (darker, even negative, where the surface faces away from a light): a light behind the surface adds nothing, so the diffuse term is k_d I_l max(N·L, 0.0) (or skip the light where N·L <= 0)",
                Focus::NDotL,
            ),
            (
                Mistake::SpecularWithoutNDotL,
                Concept::SpecularNDotL,
                "yours is the reference with a highlight where the surface faces away from the light: the specular term needs the N·L > 0 test (where N·L <= 0 a light adds nothing, no highlight either)",
                Focus::NDotL,
            ),
            (
                Mistake::ConstantV,
                Concept::ViewVector,
                "yours is the reference with the view vector V the constant (0, 0, 1): only the highlight moves; V is the unit vector from the point to the eye, which sits at the view-space origin: V = normalize(-P)",
                Focus::ViewVector,
            ),
            (
                Mistake::WorldEyeV,
                Concept::ViewVector,
                "yours is the reference with V toward the camera's world-space position: only the highlight moves; P is in view space, where the eye sits at the origin: V = normalize(-P)",
                Focus::ViewVector,
            ),
            (
                Mistake::DirectionalTowardTravel,
                Concept::LightVector,
                "yours is the reference with a directional light's L reversed: light.direction is the way the light travels, and L points from the surface toward the light: L = -light.direction.xyz",
                Focus::LightVector,
            ),
            (
                Mistake::ReflectL,
                Concept::Reflection,
                "yours is the reference with R = reflect(L, N), which points away from the eye: check R = reflect(-L, N) = 2(N·L)N − L",
                Focus::Reflect,
            ),
            (
                Mistake::NoRadialAttenuation,
                Concept::Attenuation,
                "yours is the reference without the radial attenuation: a point or spot light's share is divided by f = c + l d + q d² (light.attenuation.xyz = (c, l, q), d the distance to the light)",
                Focus::Attenuation,
            ),
            (
                Mistake::InverseSquare,
                Concept::Attenuation,
                "yours is the reference with f_rad = 1 / d²: the notes' radial attenuation is 1 / (c + l d + q d²) with light.attenuation.xyz = (c, l, q) (and 1 for directional lights)",
                Focus::Attenuation,
            ),
        ]
        .into_iter()
        .filter(|(mistake, ..)| mistakes.contains(mistake))
        .find(|(mistake, ..)| explains(*mistake))
        .map(|(_, concept, text, focus)| (concept, text, focus))?;
        Some(Hint::new(concept, text, Some(focus)))
    }
}

/// A classic mistake [`ErrorPattern::simulated_mistake`] tests by shading with it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mistake {
    None,
    NDotLUnclamped,
    SpecularWithoutNDotL,
    ConstantV,
    WorldEyeV,
    DirectionalTowardTravel,
    ReflectL,
    NoRadialAttenuation,
    InverseSquare,
}

/// The notes' equation at the view-space point `p` with unit normal `n`, as
/// [`phong::phong_terms`] computes it, or with `mistake` made (`eye`: the camera's world-space
/// position, for [`Mistake::WorldEyeV`]).
fn shade(
    m: &crate::shading::Material,
    ambient: DVec3,
    lights: &[crate::shading::ViewLight],
    p: DVec3,
    n: DVec3,
    mistake: Mistake,
    eye: DVec3,
) -> DVec3 {
    use crate::shading::{LightKind, SpecularModel};
    let v = match mistake {
        Mistake::ConstantV => DVec3::Z,
        Mistake::WorldEyeV => (eye - p).normalize_or_zero(),
        _ => phong::view_vector(p),
    };
    let mut i = phong::emission_term(m) + phong::ambient_term(m, ambient);
    for light in lights {
        let (mut l, d) = phong::light_vector(light, p);
        if mistake == Mistake::DirectionalTowardTravel && light.kind == LightKind::Directional {
            l = -l;
        }
        if l == DVec3::ZERO {
            continue;
        }
        let n_dot_l = n.dot(l);
        let radial = match mistake {
            Mistake::NoRadialAttenuation => 1.0,
            Mistake::InverseSquare if light.kind != LightKind::Directional => 1.0 / (d * d),
            _ => phong::radial_attenuation(light, d),
        };
        let attenuation = radial * phong::angular_attenuation(light, l);
        if n_dot_l <= 0.0 && mistake != Mistake::SpecularWithoutNDotL {
            if mistake == Mistake::NDotLUnclamped {
                i += attenuation * m.kd * light.intensity * n_dot_l;
            }
            continue;
        }
        i += attenuation * phong::diffuse_term(m, light.intensity, n_dot_l);
        let cosine = if mistake == Mistake::ReflectL && m.specular == SpecularModel::Phong {
            phong::reflect(l, n).dot(v)
        } else {
            phong::specular_cosine(m, n, l, v)
        };
        i += attenuation * m.ks * light.intensity * phong::specular_power(cosine, m.shininess);
    }
    i
}
