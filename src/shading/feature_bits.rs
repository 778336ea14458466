// The switches of the shader variants, as bits. This file is included by build.rs (which compiles
// the variants) and by the library (which picks them), so the two cannot disagree; the GLSL side
// is shaders/features.glsl.

/// Directional lights (`WITH_DIRECTIONAL`).
pub const DIRECTIONAL: u32 = 1 << 0;
/// Point and spot lights: a position and a distance (`WITH_POSITIONAL`).
pub const POSITIONAL: u32 = 1 << 1;
/// Spot lights' angular attenuation (`WITH_SPOT`).
pub const SPOT: u32 = 1 << 2;
/// Radial attenuation other than none (`WITH_ATTENUATION`).
pub const ATTENUATION: u32 = 1 << 3;
/// A specular term with R·V (`WITH_PHONG_SPECULAR`).
pub const PHONG_SPECULAR: u32 = 1 << 4;
/// A specular term with N·H (`WITH_BLINN_SPECULAR`).
pub const BLINN_SPECULAR: u32 = 1 << 5;
/// Emission other than 0 (`WITH_EMISSION`).
pub const EMISSION: u32 = 1 << 6;
/// Two-sided lighting (`WITH_TWO_SIDED`).
pub const TWO_SIDED: u32 = 1 << 7;
/// Room for a second light in the light loop (`WITH_2_LIGHTS`).
pub const LIGHTS_2: u32 = 1 << 8;
/// Room for a third and fourth light (`WITH_4_LIGHTS`).
pub const LIGHTS_4: u32 = 1 << 9;
/// Room for any number of lights, up to MAX_LIGHTS (`WITH_16_LIGHTS`).
pub const LIGHTS_16: u32 = 1 << 10;
/// With `KIND_CHECK_HI`: the shaders test each light's kind at run time (`WITH_KIND_CHECK_LO`).
/// Without both, the variant knows which lights are directional: vkshade puts a scene's
/// directional lights first, and the two bits say how many lead (`DIRECTIONAL_SLOTS` in
/// shaders/features.glsl: `kind_split_bits`).
pub const KIND_CHECK_LO: u32 = 1 << 11;
/// See `KIND_CHECK_LO` (`WITH_KIND_CHECK_HI`).
pub const KIND_CHECK_HI: u32 = 1 << 12;
/// Both: each light's kind tested at run time, any lights in any order.
pub const KIND_CHECK: u32 = KIND_CHECK_LO | KIND_CHECK_HI;
/// The light-count bits, which go together: none (a loop of 1), `LIGHTS_2` (2), `LIGHTS_2 |
/// LIGHTS_4` (4), all three (a loop of `frame.light_count`, any number).
pub const LIGHT_COUNT: u32 = LIGHTS_2 | LIGHTS_4 | LIGHTS_16;
/// Every feature: the uber shader.
pub const ALL: u32 = (1 << 13) - 1;

/// Each bit and the GLSL switch it sets.
pub const DEFINES: [(u32, &str); 13] = [
    (DIRECTIONAL, "WITH_DIRECTIONAL"),
    (POSITIONAL, "WITH_POSITIONAL"),
    (SPOT, "WITH_SPOT"),
    (ATTENUATION, "WITH_ATTENUATION"),
    (PHONG_SPECULAR, "WITH_PHONG_SPECULAR"),
    (BLINN_SPECULAR, "WITH_BLINN_SPECULAR"),
    (EMISSION, "WITH_EMISSION"),
    (TWO_SIDED, "WITH_TWO_SIDED"),
    (LIGHTS_2, "WITH_2_LIGHTS"),
    (LIGHTS_4, "WITH_4_LIGHTS"),
    (LIGHTS_16, "WITH_16_LIGHTS"),
    (KIND_CHECK_LO, "WITH_KIND_CHECK_LO"),
    (KIND_CHECK_HI, "WITH_KIND_CHECK_HI"),
];

/// The light-count bits for a scene of `count` lights: the smallest loop that holds them.
pub const fn light_count_bits(count: usize) -> u32 {
    match count {
        0 | 1 => 0,
        2 => LIGHTS_2,
        3 | 4 => LIGHTS_2 | LIGHTS_4,
        _ => LIGHT_COUNT,
    }
}

/// The kind-check bits for a scene of `directional` directional and `positional` point or spot
/// lights, sorted directional first, under the light-count bits `count_bits`: where the scene
/// has both kinds and the loop is unrolled (a constant bound), the number of leading directional
/// lights (1, 2 or 3) so that no light's kind is tested at run time; else `KIND_CHECK`.
pub const fn kind_split_bits(directional: usize, positional: usize, count_bits: u32) -> u32 {
    let unrolled = light_loop_bound(count_bits).is_some();
    if directional == 0 || positional == 0 || !unrolled {
        return KIND_CHECK;
    }
    match directional {
        1 => KIND_CHECK_HI,
        2 => KIND_CHECK_LO,
        _ => 0,
    }
}

/// How many leading lights a module with `bits` knows are directional; 0: it tests each light's
/// kind at run time (`DIRECTIONAL_SLOTS`, shaders/features.glsl).
pub const fn directional_slots(bits: u32) -> usize {
    match bits & KIND_CHECK {
        KIND_CHECK => 0,
        KIND_CHECK_HI => 1,
        KIND_CHECK_LO => 2,
        _ => 3,
    }
}

/// How many times the light loops of a module with `bits` run: a constant (the loop is
/// unrolled), or `None` for `frame.light_count` times (`LIGHT_LOOP_BOUND`, shaders/features.glsl).
pub const fn light_loop_bound(bits: u32) -> Option<usize> {
    match bits & LIGHT_COUNT {
        0 => Some(1),
        LIGHTS_2 => Some(2),
        b if b == LIGHTS_2 | LIGHTS_4 => Some(4),
        _ => None,
    }
}

/// The combinations build.rs compiles: every one that a single object can need (spot lights and
/// attenuation come with positional lights; one material has one specular model; the light-count
/// bits come as `light_count_bits` gives them), plus the uber shader with both specular models
/// behind a run-time switch.
pub const fn is_compiled(bits: u32) -> bool {
    if bits == ALL {
        return true;
    }
    let needs_positional = bits & (SPOT | ATTENUATION) != 0;
    let both_speculars = bits & PHONG_SPECULAR != 0 && bits & BLINN_SPECULAR != 0;
    let count = bits & LIGHT_COUNT;
    let count_is_a_loop =
        count == 0 || count == LIGHTS_2 || count == LIGHTS_2 | LIGHTS_4 || count == LIGHT_COUNT;
    // With both kinds and an unrolled loop the split is always known (`kind_split_bits`), and a
    // positional light follows the directional ones; otherwise kinds are tested at run time.
    let slots = directional_slots(bits);
    let split_fits = match light_loop_bound(bits) {
        Some(bound) if bits & DIRECTIONAL != 0 && bits & POSITIONAL != 0 => {
            slots > 0 && slots < bound
        }
        _ => slots == 0,
    };
    bits & !ALL == 0
        && !(needs_positional && bits & POSITIONAL == 0)
        && !both_speculars
        && count_is_a_loop
        && split_fits
}
