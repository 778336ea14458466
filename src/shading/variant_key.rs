// The shader variants ("each scene runs only the effects it calls for"): which `#define`s a
// scene's object needs. One key, one function from it to the GLSL switches, and one rule for the
// combinations that are compiled. build.rs includes this file to compile the variants and the
// library uses it to pick them, so the two cannot disagree; the GLSL side is
// shaders/features.glsl. (It uses nothing outside itself, so that build.rs can include it.)

/// One effect of the lighting equation that a variant may leave out: a `WITH_*` switch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Effect {
    /// Directional lights.
    Directional,
    /// Point and spot lights: a position and a distance.
    Positional,
    /// Spot lights' angular attenuation.
    Spot,
    /// Radial attenuation other than none, 1 / (1 + 0 d + 0 d²).
    Attenuation,
    /// A specular term with R·V.
    PhongSpecular,
    /// A specular term with N·H.
    BlinnSpecular,
    /// I_emit other than 0.
    Emission,
    /// Two-sided lighting.
    TwoSided,
}

impl Effect {
    pub const ALL: [Effect; 8] = [
        Effect::Directional,
        Effect::Positional,
        Effect::Spot,
        Effect::Attenuation,
        Effect::PhongSpecular,
        Effect::BlinnSpecular,
        Effect::Emission,
        Effect::TwoSided,
    ];

    /// The GLSL switch (shaders/features.glsl), defined 1 or 0.
    pub const fn define(self) -> &'static str {
        match self {
            Effect::Directional => "WITH_DIRECTIONAL",
            Effect::Positional => "WITH_POSITIONAL",
            Effect::Spot => "WITH_SPOT",
            Effect::Attenuation => "WITH_ATTENUATION",
            Effect::PhongSpecular => "WITH_PHONG_SPECULAR",
            Effect::BlinnSpecular => "WITH_BLINN_SPECULAR",
            Effect::Emission => "WITH_EMISSION",
            Effect::TwoSided => "WITH_TWO_SIDED",
        }
    }

    const fn bit(self) -> u8 {
        1 << self as u8
    }
}

/// A set of [`Effect`]s.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Effects(u8);

impl Effects {
    pub const NONE: Effects = Effects(0);
    pub const ALL: Effects = Effects(u8::MAX);

    /// The set with `effect` added.
    pub const fn with(self, effect: Effect) -> Effects {
        Effects(self.0 | effect.bit())
    }

    pub const fn contains(self, effect: Effect) -> bool {
        self.0 & effect.bit() != 0
    }

    pub const fn union(self, other: Effects) -> Effects {
        Effects(self.0 | other.0)
    }

    pub const fn intersection(self, other: Effects) -> Effects {
        Effects(self.0 & other.0)
    }

    pub const fn len(self) -> u32 {
        self.0.count_ones()
    }

    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The effects of the set, in [`Effect::ALL`]'s order.
    pub fn iter(self) -> impl Iterator<Item = Effect> {
        Effect::ALL.into_iter().filter(move |&e| self.contains(e))
    }
}

impl FromIterator<Effect> for Effects {
    fn from_iter<I: IntoIterator<Item = Effect>>(effects: I) -> Effects {
        effects.into_iter().fold(Effects::NONE, Effects::with)
    }
}

/// How many times the shaders' light loops run (`LIGHT_LOOP_LENGTH` in shaders/features.glsl):
/// a constant, so that the shader compiler can unroll the loop (much faster on a CPU rasterizer
/// such as lavapipe; the lights past `frame.light_count` are skipped), or `frame.light_count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LightLoop {
    One,
    Two,
    Four,
    /// `frame.light_count` times: any number of lights, up to `MAX_LIGHTS`.
    Counted,
}

impl LightLoop {
    pub const ALL: [LightLoop; 4] = [
        LightLoop::One,
        LightLoop::Two,
        LightLoop::Four,
        LightLoop::Counted,
    ];

    /// The smallest loop that holds `count` lights.
    pub const fn for_lights(count: usize) -> LightLoop {
        match count {
            0 | 1 => LightLoop::One,
            2 => LightLoop::Two,
            3 | 4 => LightLoop::Four,
            _ => LightLoop::Counted,
        }
    }

    /// Its constant length, or `None` for `frame.light_count`.
    pub const fn bound(self) -> Option<usize> {
        match self {
            LightLoop::One => Some(1),
            LightLoop::Two => Some(2),
            LightLoop::Four => Some(4),
            LightLoop::Counted => None,
        }
    }
}

/// Which variant of a shader stage an object needs: the effects compiled in, the light loop, and
/// how many of the frame's leading lights the shader knows to be directional.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct VariantKey {
    pub effects: Effects,
    pub light_loop: LightLoop,
    /// How many leading lights are directional, known to the shader (1 to 3: `DIRECTIONAL_SLOTS`
    /// in shaders/features.glsl), so that it tests no light's kind at run time (a CPU rasterizer
    /// runs both sides of such a test); 0: the shader tests each light's kind.
    pub directional_slots: u8,
}

impl VariantKey {
    /// Every effect, any number of lights, kinds tested at run time: the uber shader.
    pub const UBER: VariantKey = VariantKey {
        effects: Effects::ALL,
        light_loop: LightLoop::Counted,
        directional_slots: 0,
    };

    /// The `#define`s that compile this variant: every `WITH_*` switch 1 or 0,
    /// `LIGHT_LOOP_LENGTH` (1, 2, 4, or 0 for `frame.light_count`) and `DIRECTIONAL_SLOTS`.
    pub fn defines(&self) -> Vec<(&'static str, String)> {
        let mut defines: Vec<(&'static str, String)> = Effect::ALL
            .iter()
            .map(|&e| (e.define(), u8::from(self.effects.contains(e)).to_string()))
            .collect();
        let length = self.light_loop.bound().unwrap_or(0);
        defines.push(("LIGHT_LOOP_LENGTH", length.to_string()));
        defines.push(("DIRECTIONAL_SLOTS", self.directional_slots.to_string()));
        defines
    }

    /// Whether build.rs compiles this combination: every one that a single object can need (spot
    /// lights and attenuation come with positional lights; one material has one specular model;
    /// with both kinds of light and an unrolled loop the directional ones lead, 1 to the loop's
    /// length − 1 of them, and with fewer kinds or a counted loop no kind is known), plus the uber
    /// shader with both specular models behind a run-time switch.
    pub fn is_compiled(&self) -> bool {
        use Effect::*;
        if *self == VariantKey::UBER {
            return true;
        }
        let e = self.effects;
        let positional_parts = e.contains(Spot) || e.contains(Attenuation);
        let both_speculars = e.contains(PhongSpecular) && e.contains(BlinnSpecular);
        let slots = usize::from(self.directional_slots);
        let slots_fit = match self.light_loop.bound() {
            Some(bound) if e.contains(Directional) && e.contains(Positional) => {
                slots > 0 && slots < bound
            }
            _ => slots == 0,
        };
        let positional_fits = e.contains(Positional) || !positional_parts;
        positional_fits && !both_speculars && slots_fit
    }

    /// Every key [`is_compiled`](Self::is_compiled) accepts.
    pub fn compiled() -> Vec<VariantKey> {
        let mut keys = Vec::new();
        for effects in 0..=u8::MAX {
            for light_loop in LightLoop::ALL {
                for directional_slots in 0..=3 {
                    let key = VariantKey {
                        effects: Effects(effects),
                        light_loop,
                        directional_slots,
                    };
                    if key.is_compiled() {
                        keys.push(key);
                    }
                }
            }
        }
        keys
    }

    /// The key as a stage that depends only on `relevant` sees it: the other effects off, and an
    /// irrelevant loop or kind knowledge as the uber shader has it.
    pub fn restricted_to(&self, relevant: Relevance) -> VariantKey {
        VariantKey {
            effects: self.effects.intersection(relevant.effects),
            light_loop: if relevant.light_loop {
                self.light_loop
            } else {
                LightLoop::Counted
            },
            directional_slots: if relevant.directional_slots {
                self.directional_slots
            } else {
                0
            },
        }
    }

    /// A number naming the key (module file names, `--explain`): the effects in bits 0–7, the
    /// light loop in bits 8–9, the directional slots in bits 10–11.
    pub const fn code(&self) -> u32 {
        self.effects.0 as u32
            | (self.light_loop as u32) << 8
            | (self.directional_slots as u32) << 10
    }

    /// The key a [`code`](Self::code) names.
    pub const fn from_code(code: u32) -> VariantKey {
        VariantKey {
            effects: Effects(code as u8),
            light_loop: LightLoop::ALL[(code >> 8) as usize & 3],
            directional_slots: (code >> 10) as u8 & 3,
        }
    }
}

/// Which parts of a [`VariantKey`] change a stage at all (build.rs finds out by compiling the
/// stage with each part changed); a stage is compiled once per distinct key restricted to them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Relevance {
    pub effects: Effects,
    pub light_loop: bool,
    pub directional_slots: bool,
}

impl Relevance {
    /// Everything matters.
    pub const ALL: Relevance = Relevance {
        effects: Effects::ALL,
        light_loop: true,
        directional_slots: true,
    };

    /// A number naming it, laid out as [`VariantKey::code`] (bit 8: the loop, bit 10: the slots).
    pub const fn code(&self) -> u32 {
        self.effects.0 as u32
            | (self.light_loop as u32) << 8
            | (self.directional_slots as u32) << 10
    }

    pub const fn from_code(code: u32) -> Relevance {
        Relevance {
            effects: Effects(code as u8),
            light_loop: code & 1 << 8 != 0,
            directional_slots: code & 1 << 10 != 0,
        }
    }
}
