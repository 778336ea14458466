//! Which parts of the lighting equation an object needs: the scene analysis behind the shader
//! variants, so that each scene runs only the effects it calls for.

use super::feature_bits as bits;
use super::{Light, LightKind, Material, SpecularModel};

/// A set of variant switches (`feature_bits`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Features(pub u32);

/// The radial attenuation that is no attenuation at all: 1 / (1 + 0 d + 0 d²).
const NO_ATTENUATION: [f64; 3] = [1.0, 0.0, 0.0];

impl Features {
    /// Everything: the uber shader.
    pub const ALL: Features = Features(bits::ALL);

    /// What an object with `material` (two-sided or not) needs under `lights`.
    pub fn of(lights: &[Light], material: &Material, two_sided: bool) -> Features {
        let mut f = 0;
        for light in lights {
            match light.kind {
                LightKind::Directional => f |= bits::DIRECTIONAL,
                LightKind::Point => f |= bits::POSITIONAL,
                LightKind::Spot => f |= bits::POSITIONAL | bits::SPOT,
            }
            if light.kind != LightKind::Directional
                && light.attenuation.to_array() != NO_ATTENUATION
            {
                f |= bits::ATTENUATION;
            }
        }
        if material.ks.max_element() > 0.0 {
            f |= match material.specular {
                SpecularModel::Phong => bits::PHONG_SPECULAR,
                SpecularModel::Blinn => bits::BLINN_SPECULAR,
            };
        }
        if material.emission.max_element() > 0.0 {
            f |= bits::EMISSION;
        }
        if two_sided {
            f |= bits::TWO_SIDED;
        }
        let count_bits = bits::light_count_bits(lights.len());
        let directional = lights
            .iter()
            .filter(|l| l.kind == LightKind::Directional)
            .count();
        f |=
            count_bits | bits::kind_split_bits(directional, lights.len() - directional, count_bits);
        Features(f)
    }

    pub fn contains(self, bit: u32) -> bool {
        self.0 & bit == bit
    }

    /// In words, for `vkshade render --explain`: "1 directional light, no attenuation, no spot,
    /// specular: phong, no emission, one-sided".
    pub fn describe(self, lights: &[Light]) -> String {
        let count = |kind: LightKind| lights.iter().filter(|l| l.kind == kind).count();
        let mut words = Vec::new();
        for kind in [LightKind::Directional, LightKind::Point, LightKind::Spot] {
            let n = count(kind);
            if n > 0 {
                words.push(format!(
                    "{n} {} light{}",
                    kind.name(),
                    if n == 1 { "" } else { "s" }
                ));
            }
        }
        if lights.is_empty() {
            words.push("no lights (ambient and emission only)".into());
        }
        let yes_no = |bit: u32, yes: &str, no: &str| {
            if self.contains(bit) {
                yes.to_string()
            } else {
                no.to_string()
            }
        };
        words.push(yes_no(
            bits::ATTENUATION,
            "distance attenuation",
            "no attenuation",
        ));
        words.push(yes_no(bits::SPOT, "spot cones", "no spot"));
        words.push(
            match (
                self.contains(bits::PHONG_SPECULAR),
                self.contains(bits::BLINN_SPECULAR),
            ) {
                (true, true) => "specular: phong or blinn (chosen at run time)".into(),
                (true, false) => "specular: phong".into(),
                (false, true) => "specular: blinn".into(),
                (false, false) => "no specular".into(),
            },
        );
        words.push(yes_no(bits::EMISSION, "emission", "no emission"));
        words.push(yes_no(bits::TWO_SIDED, "two-sided", "one-sided"));
        if !lights.is_empty() {
            words.push(match self.light_loop_bound() {
                Some(1) => "light loop: 1 iteration, unrolled".into(),
                Some(n) => format!("light loop: {n} iterations, unrolled"),
                None => "light loop: light_count iterations".into(),
            });
        }
        match bits::directional_slots(self.0) {
            0 => {}
            1 => words.push("the directional light first, its kind known to the shader".into()),
            n => words.push(format!(
                "the {n} directional lights first, their kind known to the shader"
            )),
        }
        words.join(", ")
    }

    /// How many times the shaders' light loops run: a constant (the loop is unrolled), or `None`
    /// for `frame.light_count` times (`LIGHT_LOOP_BOUND` in shaders/features.glsl).
    pub fn light_loop_bound(self) -> Option<usize> {
        bits::light_loop_bound(self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn one_directional_light_and_a_matte_material_need_almost_nothing() {
        let light = Light::new(LightKind::Directional);
        let matte = Material {
            ks: DVec3::ZERO,
            ..Material::default()
        };
        assert_eq!(
            Features::of(&[light], &matte, false),
            Features(bits::DIRECTIONAL | bits::KIND_CHECK) // (one kind: nothing to split)
        );
    }

    #[test]
    fn with_both_kinds_the_variant_knows_how_many_directional_lights_lead() {
        let d = Light::new(LightKind::Directional);
        let p = Light::new(LightKind::Point);
        let m = Material::default();
        let slots = |lights: &[Light]| {
            let f = Features::of(lights, &m, false);
            assert!(bits::is_compiled(f.0), "{lights:?}");
            bits::directional_slots(f.0)
        };
        assert_eq!(slots(&[p, d]), 1);
        assert_eq!(slots(&[p, d, p]), 1);
        assert_eq!(slots(&[d, p, d]), 2);
        assert_eq!(slots(&[d, d, p, d]), 3);
        assert_eq!(slots(&[d, d]), 0, "one kind");
        assert_eq!(slots(&[p, d, p, d, p]), 0, "a loop of light_count");
        assert_eq!(
            bits::directional_slots(bits::ALL),
            0,
            "the uber shader tests kinds"
        );
    }

    #[test]
    fn attenuation_spot_specular_emission_and_sides_are_found() {
        let mut point = Light::new(LightKind::Point);
        point.attenuation = DVec3::new(1.0, 0.1, 0.0);
        let spot = Light::new(LightKind::Spot);
        let glowing = Material {
            emission: DVec3::splat(0.1),
            specular: SpecularModel::Blinn,
            ..Material::default()
        };
        let f = Features::of(&[point, spot], &glowing, true);
        let expected = bits::LIGHTS_2
            | bits::POSITIONAL
            | bits::SPOT
            | bits::ATTENUATION
            | bits::BLINN_SPECULAR
            | bits::EMISSION
            | bits::TWO_SIDED
            | bits::KIND_CHECK;
        assert_eq!(f, Features(expected));
        assert!(bits::is_compiled(f.0));
        // A point light with the default attenuation needs no attenuation code.
        assert_eq!(
            Features::of(&[Light::new(LightKind::Point)], &Material::default(), false),
            Features(bits::POSITIONAL | bits::PHONG_SPECULAR | bits::KIND_CHECK)
        );
    }

    #[test]
    fn the_light_loop_holds_every_light() {
        let light = Light::new(LightKind::Directional);
        for count in 0..=16 {
            let f = Features::of(&vec![light; count], &Material::default(), false);
            assert!(bits::is_compiled(f.0), "{count} lights");
            match f.light_loop_bound() {
                Some(bound) => {
                    assert!(
                        count <= bound && bound <= 4,
                        "{count} lights, a loop of {bound}"
                    );
                    assert!(
                        bound < 2 * count.max(1),
                        "{count} lights, a loop of {bound}"
                    );
                }
                None => assert!(count > 4, "{count} lights in a loop of light_count"),
            }
        }
        assert_eq!(Features::ALL.light_loop_bound(), None);
    }

    #[test]
    fn every_analysed_set_is_a_compiled_variant() {
        // Whatever the scene, the analysis yields a combination build.rs compiles.
        let kinds = [LightKind::Directional, LightKind::Point, LightKind::Spot];
        for mask in 0..8u32 {
            let lights: Vec<Light> = kinds
                .iter()
                .enumerate()
                .filter(|(i, _)| mask & (1 << i) != 0)
                .map(|(_, k)| Light::new(*k))
                .collect();
            for specular in [SpecularModel::Phong, SpecularModel::Blinn] {
                let m = Material {
                    specular,
                    ..Material::default()
                };
                assert!(bits::is_compiled(
                    Features::of(&lights, &m, mask % 2 == 0).0
                ));
            }
        }
    }

    #[test]
    fn description_reads_like_the_issue() {
        let light = Light::new(LightKind::Directional);
        let f = Features::of(&[light], &Material::default(), false);
        assert_eq!(
            f.describe(&[light]),
            "1 directional light, no attenuation, no spot, specular: phong, no emission, one-sided, \
             light loop: 1 iteration, unrolled"
        );
    }
}
