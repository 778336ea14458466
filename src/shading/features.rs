//! Which parts of the lighting equation an object needs: the scene analysis behind the shader
//! variants (`variant.rs`), so that each scene runs only the effects it calls for. The frame's
//! lights are put in order here too, in the one function that also says what the order lets a
//! variant know, so that the two cannot disagree.

use super::variant_key::{Effect, Effects, LightLoop, VariantKey};
use super::{Light, LightKind, Material, SpecularModel, ViewLight};

/// The radial attenuation that is no attenuation at all: 1 / (1 + 0 d + 0 d²).
const NO_ATTENUATION: [f64; 3] = [1.0, 0.0, 0.0];

/// The effects an object with `material` (two-sided or not) needs under `lights`.
pub fn effects_of(lights: &[Light], material: &Material, two_sided: bool) -> Effects {
    let mut effects = Effects::NONE;
    for light in lights {
        effects = match light.kind {
            LightKind::Directional => effects.with(Effect::Directional),
            LightKind::Point => effects.with(Effect::Positional),
            LightKind::Spot => effects.with(Effect::Positional).with(Effect::Spot),
        };
        if light.kind != LightKind::Directional && light.attenuation.to_array() != NO_ATTENUATION {
            effects = effects.with(Effect::Attenuation);
        }
    }
    if material.ks.max_element() > 0.0 {
        effects = effects.union(specular_effect(material.specular));
    }
    if material.emission.max_element() > 0.0 {
        effects = effects.with(Effect::Emission);
    }
    if two_sided {
        effects = effects.with(Effect::TwoSided);
    }
    effects
}

/// The effect of a specular model's term.
pub fn specular_effect(model: SpecularModel) -> Effects {
    Effects::NONE.with(match model {
        SpecularModel::Phong => Effect::PhongSpecular,
        SpecularModel::Blinn => Effect::BlinnSpecular,
    })
}

/// In which order a frame's uniform buffer holds the lights.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightOrder {
    /// Directional lights first (otherwise in the scene's order), so that a variant can know
    /// which lights are directional.
    DirectionalFirst,
    /// The scene's order (the per-term images: their N·L image is of the scene's first light).
    Scene,
}

/// A frame's lights in view space, in the order of its uniform buffer, with the light loop and
/// the knowledge of kinds that this order gives a variant.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameLights {
    pub lights: Vec<ViewLight>,
    pub light_loop: LightLoop,
    /// How many leading lights a variant may take to be directional (see
    /// [`VariantKey::directional_slots`]): with both kinds, an unrolled loop and
    /// [`LightOrder::DirectionalFirst`], the number of directional lights; else 0.
    pub directional_slots: u8,
}

impl FrameLights {
    /// `lights` through `view`, in `order`.
    pub fn new(lights: &[Light], view: &glam::DMat4, order: LightOrder) -> FrameLights {
        let mut in_view: Vec<ViewLight> = lights.iter().map(|l| l.to_view(view)).collect();
        if order == LightOrder::DirectionalFirst {
            // A stable sort: each kind keeps its order.
            in_view.sort_by_key(|l| l.kind != LightKind::Directional);
        }
        let light_loop = LightLoop::for_lights(lights.len());
        let directional = lights
            .iter()
            .filter(|l| l.kind == LightKind::Directional)
            .count();
        let both_kinds = directional > 0 && directional < lights.len();
        let directional_slots = match order {
            LightOrder::DirectionalFirst if both_kinds && light_loop.bound().is_some() => {
                directional as u8
            }
            _ => 0,
        };
        FrameLights {
            lights: in_view,
            light_loop,
            directional_slots,
        }
    }

    /// The variant key of an object that needs `effects` under these lights.
    pub fn key(&self, effects: Effects) -> VariantKey {
        VariantKey {
            effects,
            light_loop: self.light_loop,
            directional_slots: self.directional_slots,
        }
    }
}

/// A variant key in words, for `vkshade render --explain`: "1 directional light, no attenuation,
/// no spot, specular: phong, no emission, one-sided, light loop: 1 iteration, unrolled".
pub fn describe(key: &VariantKey, lights: &[Light]) -> String {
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
    let e = key.effects;
    let yes_no =
        |effect: Effect, yes: &str, no: &str| if e.contains(effect) { yes } else { no }.to_string();
    words.push(yes_no(
        Effect::Attenuation,
        "distance attenuation",
        "no attenuation",
    ));
    words.push(yes_no(Effect::Spot, "spot cones", "no spot"));
    words.push(
        match (
            e.contains(Effect::PhongSpecular),
            e.contains(Effect::BlinnSpecular),
        ) {
            (true, true) => "specular: phong or blinn (chosen at run time)".into(),
            (true, false) => "specular: phong".into(),
            (false, true) => "specular: blinn".into(),
            (false, false) => "no specular".into(),
        },
    );
    words.push(yes_no(Effect::Emission, "emission", "no emission"));
    words.push(yes_no(Effect::TwoSided, "two-sided", "one-sided"));
    if !lights.is_empty() {
        words.push(match key.light_loop.bound() {
            Some(1) => "light loop: 1 iteration, unrolled".into(),
            Some(n) => format!("light loop: {n} iterations, unrolled"),
            None => "light loop: light_count iterations".into(),
        });
    }
    match key.directional_slots {
        0 => {}
        1 => words.push("the directional light first, its kind known to the shader".into()),
        n => words.push(format!(
            "the {n} directional lights first, their kind known to the shader"
        )),
    }
    words.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DMat4, DVec3};

    fn key(lights: &[Light], material: &Material, two_sided: bool) -> VariantKey {
        FrameLights::new(lights, &DMat4::IDENTITY, LightOrder::DirectionalFirst)
            .key(effects_of(lights, material, two_sided))
    }

    #[test]
    fn one_directional_light_and_a_matte_material_need_almost_nothing() {
        let light = Light::new(LightKind::Directional);
        let matte = Material {
            ks: DVec3::ZERO,
            ..Material::default()
        };
        assert_eq!(
            key(&[light], &matte, false),
            VariantKey {
                effects: Effects::NONE.with(Effect::Directional),
                light_loop: LightLoop::One,
                directional_slots: 0, // (one kind: nothing to split)
            }
        );
    }

    #[test]
    fn with_both_kinds_the_variant_knows_how_many_directional_lights_lead() {
        let d = Light::new(LightKind::Directional);
        let p = Light::new(LightKind::Point);
        let m = Material::default();
        let slots = |lights: &[Light]| {
            let k = key(lights, &m, false);
            assert!(k.is_compiled(), "{lights:?}");
            k.directional_slots
        };
        assert_eq!(slots(&[p, d]), 1);
        assert_eq!(slots(&[p, d, p]), 1);
        assert_eq!(slots(&[d, p, d]), 2);
        assert_eq!(slots(&[d, d, p, d]), 3);
        assert_eq!(slots(&[d, d]), 0, "one kind");
        assert_eq!(slots(&[p, d, p, d, p]), 0, "a loop of light_count");
        assert_eq!(
            VariantKey::UBER.directional_slots,
            0,
            "the uber shader tests kinds"
        );
        // The scene's own order lets the variant know nothing, and keeps the order.
        let scene_order = FrameLights::new(&[p, d], &DMat4::IDENTITY, LightOrder::Scene);
        assert_eq!(scene_order.directional_slots, 0);
        assert_eq!(scene_order.lights[0].kind, LightKind::Point);
        let sorted = FrameLights::new(&[p, d], &DMat4::IDENTITY, LightOrder::DirectionalFirst);
        assert_eq!(sorted.lights[0].kind, LightKind::Directional);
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
        let k = key(&[point, spot], &glowing, true);
        use Effect::*;
        let expected: Effects = [
            Positional,
            Spot,
            Attenuation,
            BlinnSpecular,
            Emission,
            TwoSided,
        ]
        .into_iter()
        .collect();
        assert_eq!(k.effects, expected);
        assert_eq!((k.light_loop, k.directional_slots), (LightLoop::Two, 0));
        assert!(k.is_compiled());
        // A point light with the default attenuation needs no attenuation code.
        let plain = key(&[Light::new(LightKind::Point)], &Material::default(), false);
        assert_eq!(
            plain.effects,
            [Positional, PhongSpecular].into_iter().collect()
        );
    }

    #[test]
    fn the_light_loop_holds_every_light() {
        let light = Light::new(LightKind::Directional);
        for count in 0..=16 {
            let k = key(&vec![light; count], &Material::default(), false);
            assert!(k.is_compiled(), "{count} lights");
            match k.light_loop.bound() {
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
        assert_eq!(VariantKey::UBER.light_loop.bound(), None);
    }

    #[test]
    fn every_analysed_key_is_a_compiled_variant() {
        // Whatever the scene, the analysis yields a combination build.rs compiles.
        let kinds = [LightKind::Directional, LightKind::Point, LightKind::Spot];
        for mask in 0..64u32 {
            let lights: Vec<Light> = (0..6)
                .filter(|i| mask & (1 << i) != 0)
                .map(|i| Light::new(kinds[i % 3]))
                .collect();
            for specular in [SpecularModel::Phong, SpecularModel::Blinn] {
                let m = Material {
                    specular,
                    ..Material::default()
                };
                let k = key(&lights, &m, mask % 2 == 0);
                assert!(k.is_compiled(), "{k:?}");
                assert!(VariantKey::compiled().contains(&k));
            }
        }
    }

    #[test]
    fn keys_and_their_codes_and_defines_agree() {
        for k in VariantKey::compiled() {
            assert_eq!(VariantKey::from_code(k.code()), k);
        }
        let defines = VariantKey {
            effects: Effects::NONE.with(Effect::Directional),
            light_loop: LightLoop::Four,
            directional_slots: 2,
        }
        .defines();
        assert!(defines.contains(&("WITH_DIRECTIONAL", "1".into())));
        assert!(defines.contains(&("WITH_SPOT", "0".into())));
        assert!(defines.contains(&("LIGHT_LOOP_LENGTH", "4".into())));
        assert!(defines.contains(&("DIRECTIONAL_SLOTS", "2".into())));
        assert!(
            VariantKey::UBER
                .defines()
                .contains(&("LIGHT_LOOP_LENGTH", "0".into()))
        );
    }

    #[test]
    fn description_reads_like_the_issue() {
        let light = Light::new(LightKind::Directional);
        let k = key(&[light], &Material::default(), false);
        assert_eq!(
            describe(&k, &[light]),
            "1 directional light, no attenuation, no spot, specular: phong, no emission, one-sided, \
             light loop: 1 iteration, unrolled"
        );
    }
}
