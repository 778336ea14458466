//! Each scene runs only the effects it calls for: the variant an object gets contains no code for
//! features it does not use, and renders exactly what the uber shader (`--all-effects`) renders.

mod common;

use common::{render_float, render_float_all_effects};
use vkshade::gpu::shaders::CompiledShader;
use vkshade::image::FloatImage;
use vkshade::render::variant::select;
use vkshade::render::{RenderOptions, TargetFormat, chosen_keys, chosen_modules};
use vkshade::scene::Scene;
use vkshade::shading::variant_key::VariantKey;

/// Whether a function of this name survives in the module (naga keeps the names of functions).
fn has_function(module: &CompiledShader, name: &str) -> bool {
    let needle = format!("{name}\0");
    module
        .spirv()
        .windows(needle.len())
        .any(|w| w == needle.as_bytes())
}

/// A sphere under `lights` with material `material` (TOML fragments), shaded by `method`.
fn scene(lights: &str, material: &str, method: &str, two_sided: bool) -> Scene {
    let text = format!(
        "[image]\nwidth = 40\nheight = 40\n{lights}\n[materials.m]\n{material}\n\
         [[objects]]\nmesh = {{ sphere = {{ segments = 16 }} }}\nmaterial = \"m\"\nshading = \"{method}\"\ntwo_sided = {two_sided}\n"
    );
    Scene::from_toml(&text, "variant.toml").expect("scene")
}

const DIRECTIONAL: &str = "[[lights]]\nkind = \"directional\"\ndirection = [-1.0, -1.0, -1.0]\nintensity = [0.7, 0.7, 0.6]\n";
const POINT: &str =
    "[[lights]]\nkind = \"point\"\nposition = [2.0, 1.0, 3.0]\nintensity = [0.8, 0.6, 0.5]\n";
const POINT_ATTENUATED: &str = "[[lights]]\nkind = \"point\"\nposition = [-2.0, 1.0, 2.0]\nintensity = [2.0, 2.0, 2.0]\nattenuation = [1.0, 0.3, 0.2]\n";
const SPOT: &str = "[[lights]]\nkind = \"spot\"\nposition = [0.0, 3.0, 2.0]\ndirection = [0.0, -1.0, -0.7]\n\
                    intensity = [1.5, 1.5, 1.5]\ncutoff_deg = 30.0\ninner_deg = 20.0\nexponent = 2.0\n";

/// A variant's image against the uber shader's: every channel of every pixel within 1e-5
/// (relative above 1).
fn assert_same_image(specialized: &FloatImage, uber: &FloatImage, what: &str) {
    for (a, b) in specialized.pixels.iter().zip(&uber.pixels) {
        for k in 0..4 {
            let (a, b) = (f64::from(a[k]), f64::from(b[k]));
            assert!(
                (a - b).abs() <= 1e-5 * b.abs().max(1.0),
                "{what}: {a} against {b}"
            );
        }
    }
}

fn fragment_module(scene: &Scene) -> &'static CompiledShader {
    chosen_modules(scene, RenderOptions::new(TargetFormat::Float32)).unwrap()[0].1
}

/// The variant key the scene's first object gets.
fn key_of(scene: &Scene) -> VariantKey {
    chosen_keys(scene, RenderOptions::new(TargetFormat::Float32))[0]
}

/// The key `module` was compiled with, for an object of key `key` (as its stage sees it).
fn module_key(module: &CompiledShader, key: VariantKey) -> VariantKey {
    select(module.name, key).expect("a compiled module").key()
}

#[test]
fn the_chosen_module_lacks_what_the_scene_does_not_use() {
    let matte = "kd = [0.6, 0.6, 0.6]\nks = [0.0, 0.0, 0.0]";
    let shiny = "ks = [0.5, 0.5, 0.5]";
    // One directional light, no specular, no emission: none of those functions exist.
    let s = scene(DIRECTIONAL, matte, "phong", false);
    let m = fragment_module(&s);
    for absent in [
        "angular_attenuation",
        "radial_attenuation",
        "specular_term",
        "specular_cosine",
        "emission_term",
    ] {
        assert!(
            !has_function(m, absent),
            "{absent} in {}[{:03x}]",
            m.name,
            module_key(m, key_of(&s)).code()
        );
    }
    assert!(has_function(m, "diffuse_term") && has_function(m, "ambient_term"));
    // No spot light ⇒ no spot code; attenuation only where a light attenuates.
    let m = fragment_module(&scene(POINT, shiny, "phong", false));
    assert!(!has_function(m, "angular_attenuation") && !has_function(m, "radial_attenuation"));
    assert!(has_function(m, "specular_term"));
    let m = fragment_module(&scene(POINT_ATTENUATED, shiny, "phong", false));
    assert!(has_function(m, "radial_attenuation") && !has_function(m, "angular_attenuation"));
    let m = fragment_module(&scene(SPOT, "emission = [0.1, 0.0, 0.0]", "phong", false));
    assert!(has_function(m, "angular_attenuation") && has_function(m, "emission_term"));
    // Gouraud: the same in the vertex stage; the fragment stage only interpolates.
    let s = scene(DIRECTIONAL, matte, "gouraud", false);
    let (vert, frag) = chosen_modules(&s, RenderOptions::new(TargetFormat::Float32)).unwrap()[0];
    assert!(!has_function(vert, "specular_term") && has_function(vert, "diffuse_term"));
    assert!(!has_function(frag, "diffuse_term"));
    // --all-effects gets everything.
    let all = RenderOptions::new(TargetFormat::Float32).with_all_effects(true);
    let m = chosen_modules(&scene(DIRECTIONAL, matte, "phong", false), all).unwrap()[0].1;
    for present in [
        "angular_attenuation",
        "radial_attenuation",
        "specular_term",
        "emission_term",
    ] {
        assert!(has_function(m, present), "{present}");
    }
}

/// Every combination of light kinds, attenuation, specular model, emission and sides, in both
/// lighting pipelines: the chosen variant renders what the uber shader renders, to 1e-5.
#[test]
fn every_variant_renders_what_the_uber_shader_renders() {
    let light_options = [DIRECTIONAL, POINT, POINT_ATTENUATED, SPOT];
    let materials = [
        "ks = [0.0, 0.0, 0.0]",
        "ks = [0.5, 0.4, 0.3]\nshininess = 20.0",
        "ks = [0.5, 0.4, 0.3]\nshininess = 40.0\nspecular = \"blinn\"",
    ];
    let mut seen = std::collections::BTreeSet::new();
    for mask in 0..16 {
        let lights: String = light_options
            .iter()
            .enumerate()
            .filter(|(i, _)| mask & (1 << i) != 0)
            .map(|(_, l)| *l)
            .collect();
        for material in materials {
            for emission in ["", "\nemission = [0.05, 0.1, 0.0]"] {
                for two_sided in [false, true] {
                    for method in ["phong", "gouraud"] {
                        let s = scene(&lights, &format!("{material}{emission}"), method, two_sided);
                        let (vert, frag) =
                            chosen_modules(&s, RenderOptions::new(TargetFormat::Float32)).unwrap()
                                [0];
                        let key = key_of(&s);
                        let frag_key = module_key(frag, key).code();
                        seen.insert((vert.name, module_key(vert, key).code(), frag.name, frag_key));
                        assert_same_image(
                            &render_float(&s),
                            &render_float_all_effects(&s),
                            &format!(
                                "{method} [{frag_key:03x}] lights {mask:04b}, {material}{emission}, two-sided {two_sided}",
                            ),
                        );
                    }
                }
            }
        }
    }
    assert!(
        seen.len() >= 150,
        "{} distinct pipelines exercised",
        seen.len()
    );
}

/// Every light-loop bound (1, 2, 4, or `light_count` past 4 lights) in every lit pipeline, with
/// each count a bound holds (3 lights in the loop of 4, 5 in the loop of `light_count`): the same
/// image as the uber shader, to 1e-5, and each light counts (one light fewer changes the image).
#[test]
fn every_light_loop_bound_renders_what_the_uber_shader_renders() {
    let lights = [
        DIRECTIONAL,
        POINT,
        POINT_ATTENUATED,
        SPOT,
        DIRECTIONAL,
        POINT,
    ];
    let material = "ks = [0.5, 0.4, 0.3]\nshininess = 20.0";
    for method in ["phong", "gouraud", "flat", "toon"] {
        let mut previous: Option<FloatImage> = None;
        for count in 0..=lights.len() {
            let s = scene(&lights[..count].concat(), material, method, false);
            let (_, frag) =
                chosen_modules(&s, RenderOptions::new(TargetFormat::Float32)).unwrap()[0];
            let specialized = render_float(&s);
            assert_same_image(
                &specialized,
                &render_float_all_effects(&s),
                &format!(
                    "{method}, {count} lights, {}[{:03x}]",
                    frag.name,
                    module_key(frag, key_of(&s)).code()
                ),
            );
            if let Some(previous) = &previous {
                assert!(
                    previous.pixels != specialized.pixels,
                    "{method}: light {count} changed nothing"
                );
            }
            previous = Some(specialized);
        }
    }
}

/// Scenes with both kinds of lights, in any order: vkshade puts the directional ones first and
/// the variant knows how many lead (1, 2 or 3), so that no light's kind is tested in the shader;
/// the image is the uber shader's (which tests each kind), in every lit pipeline.
#[test]
fn variants_that_know_which_lights_are_directional_render_what_the_uber_shader_renders() {
    let material = "ks = [0.5, 0.4, 0.3]\nshininess = 20.0";
    let cases = [
        (vec![SPOT, DIRECTIONAL], 1),
        (vec![POINT, DIRECTIONAL, POINT_ATTENUATED], 1),
        (vec![POINT, DIRECTIONAL, DIRECTIONAL], 2),
        (
            vec![DIRECTIONAL, POINT_ATTENUATED, DIRECTIONAL, DIRECTIONAL],
            3,
        ),
        // Past 4 lights the loop is not unrolled: the kinds are tested at run time.
        (vec![POINT, DIRECTIONAL, POINT, DIRECTIONAL, SPOT], 0),
    ];
    for method in ["phong", "gouraud", "flat", "toon"] {
        for (lights, slots) in &cases {
            let s = scene(&lights.concat(), material, method, false);
            let (lighting, _) =
                chosen_modules(&s, RenderOptions::new(TargetFormat::Float32)).unwrap()[0];
            let (_, frag) =
                chosen_modules(&s, RenderOptions::new(TargetFormat::Float32)).unwrap()[0];
            let module = if method == "phong" || method == "toon" {
                frag
            } else {
                lighting
            };
            let key = module_key(module, key_of(&s));
            assert_eq!(
                usize::from(key.directional_slots),
                *slots,
                "{method}, {} lights: {}[{:04x}]",
                lights.len(),
                module.name,
                key.code()
            );
            assert_same_image(
                &render_float(&s),
                &render_float_all_effects(&s),
                &format!(
                    "{method}, {} lights, {}[{:04x}]",
                    lights.len(),
                    module.name,
                    key.code()
                ),
            );
        }
    }
}
