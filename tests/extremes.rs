//! Every numeric key of the scene format at its extremes: for each key, the largest and the
//! smallest value the scene format accepts (positive and negative, and 0) are found by
//! bisection on the f64 bit patterns, the value just beyond each is refused with one line that
//! names the file and line, and each accepted value is rendered with every shading method into
//! a float target in which every pixel must be finite.
//!
//! Whole-number keys (sizes, counts) are checked at their limits by the parser only, and
//! rendered at their smallest: their largest accepted values are a question of memory, which
//! `tests/bad/` and the renderer's size checks cover.

mod common;

use std::path::Path;

use vkshade::image::FloatImage;
use vkshade::render::{RenderOptions, TargetFormat};
use vkshade::scene::Scene;
use vkshade::shading::ShadingMethod;

/// The scene every key is tried in: each light kind, a material with everything, an outline.
/// Each `{name}` is a place a key's value goes; [`DEFAULTS`] fills the others.
const BASE: &str = r#"
[image]
width = {width}
height = {height}
msaa = {msaa}
background = [{background}, 0.1, 0.1]

[camera]
eye = [0, {eye}, 3]
target = [{target}, 0, 0]
up = [{up}, 1, 0]
fov_y_deg = {fov}
near = {near}
far = {far}
{ortho}

[ambient]
intensity = [{ambient}, 0.2, 0.2]

[[lights]]
kind = "point"
position = [{position}, 2, 2]
intensity = [{intensity}, 1, 1]
attenuation = [{c}, {l}, {q}]

[[lights]]
kind = "spot"
position = [0, 3, 1]
direction = [{spot_direction}, -1, -0.3]
cutoff_deg = {cutoff}
inner_deg = {inner}
exponent = {exponent}
intensity = [1, {spot_intensity}, 1]

[[lights]]
kind = "directional"
direction = [-1, -1, {direction}]
intensity = [1, 1, {directional_intensity}]

[materials.m]
{coefficients}
emission = [0, 0, {emission}]
shininess = {shininess}
{specular}
toon_colors = [[{toon}, 0.1, 0.1], [0.8, 0.8, 0.8]]
highlight_color = [1, {highlight}, 1]
toon_threshold = {toon_threshold}
highlight_threshold = {highlight_threshold}

[[objects]]
material = "m"
normals = "average"
crease_deg = {crease}
mesh = {mesh}
outline = { width_px = {width_px}, color = [{outline}, 0, 0] }
transform = { translate = [{translate}, 0, 0], rotate_deg = [0, {rotate}, 0], scale = [1, {scale}, 1] }
"#;

/// Each place of [`BASE`] and what it holds when no key is tried there.
const DEFAULTS: &[(&str, &str)] = &[
    ("width", "16"),
    ("height", "16"),
    ("msaa", "1"),
    ("background", "0.1"),
    ("eye", "0"),
    ("target", "0"),
    ("up", "0"),
    ("fov", "45"),
    ("near", "0.1"),
    ("far", "100"),
    ("ortho", ""),
    ("ambient", "0.2"),
    ("position", "2"),
    ("intensity", "1"),
    ("c", "1"),
    ("l", "0.1"),
    ("q", "0.01"),
    ("spot_direction", "0"),
    ("cutoff", "40"),
    ("inner", "30"),
    ("exponent", "2"),
    ("spot_intensity", "1"),
    ("direction", "-1"),
    ("directional_intensity", "1"),
    // Before the three it holds by default; a preset's colour replaces them.
    (
        "coefficients",
        "ka = [{ka}, 0.1, 0.1]\nkd = [{kd}, 0.5, 0.5]\nks = [0.5, {ks}, 0.5]",
    ),
    ("ka", "0.1"),
    ("kd", "0.5"),
    ("ks", "0.5"),
    ("emission", "0.1"),
    ("shininess", "20"),
    ("specular", ""),
    ("toon", "0.1"),
    ("highlight", "1"),
    ("toon_threshold", "0.4"),
    ("highlight_threshold", "0.6"),
    ("crease", "30"),
    ("mesh", "{ sphere = { segments = 12 } }"),
    ("width_px", "1"),
    ("outline", "0"),
    ("translate", "0"),
    ("rotate", "10"),
    ("scale", "1"),
];

/// A key: the place in [`BASE`], what goes there (`V` stands for the value), and a value that
/// is accepted.
struct Key {
    place: &'static str,
    text: &'static str,
    accepted: f64,
}

const fn key(place: &'static str, text: &'static str, accepted: f64) -> Key {
    Key {
        place,
        text,
        accepted,
    }
}

/// Every numeric key of the scene format (one element of each vector).
fn keys() -> Vec<Key> {
    let mut keys: Vec<Key> = DEFAULTS
        .iter()
        .filter(|(place, _)| {
            !matches!(
                *place,
                "ortho" | "specular" | "mesh" | "width" | "height" | "msaa" | "coefficients"
            )
        })
        .map(|(place, default)| key(place, "V", default.parse().expect("a number")))
        .collect();
    keys.extend([
        key(
            "ortho",
            "projection = \"orthographic\"\northo_height = V",
            3.0,
        ),
        key("specular", "specular = \"blinn\"\n", 0.0),
        key(
            "coefficients",
            "preset = \"metal\"\ncolor = [V, 0.5, 0.3]",
            0.8,
        ),
        key("mesh", "{ sphere = { segments = 12, radius = V } }", 1.0),
        key("mesh", "{ cube = { size = V } }", 1.0),
        key("mesh", "{ plane = { size = V } }", 2.0),
        key(
            "mesh",
            "{ torus = { major = V, minor = 0.3, segments = 8, sides = 6 } }",
            1.0,
        ),
        key(
            "mesh",
            "{ torus = { major = 1, minor = V, segments = 8, sides = 6 } }",
            0.3,
        ),
        key(
            "mesh",
            "{ icosphere = { subdivisions = 1, radius = V } }",
            1.0,
        ),
    ]);
    // Blinn's specular with the shininess at its extremes.
    keys.push(key("shininess", "V\nspecular = \"blinn\"", 20.0));
    keys.retain(|k| k.text.contains('V'));
    keys
}

/// [`BASE`] with `text` (its `V` replaced by `value`) at `place`.
fn scene_text(place: &str, text: &str, value: &str) -> String {
    let mut scene = BASE.to_string();
    for (p, default) in DEFAULTS {
        let filling = if *p == place {
            text.replace('V', value)
        } else {
            default.to_string()
        };
        scene = scene.replace(&format!("{{{p}}}"), &filling);
    }
    scene
}

/// A value as TOML writes it (round-trips exactly).
fn toml_number(v: f64) -> String {
    if v.is_infinite() {
        return if v > 0.0 { "inf".into() } else { "-inf".into() };
    }
    let s = format!("{v:?}");
    if s.contains(['.', 'e', 'E']) {
        s
    } else {
        format!("{s}.0")
    }
}

fn parse(k: &Key, v: f64) -> Result<Scene, String> {
    Scene::from_toml(
        &scene_text(k.place, k.text, &toml_number(v)),
        "extremes.toml",
    )
    .map_err(|e| e.to_string())
}

/// The next f64 away from 0 (`up`) or towards it.
fn step(v: f64, up: bool) -> f64 {
    let bits = v.to_bits();
    let bits = if up { bits + 1 } else { bits - 1 };
    f64::from_bits(bits)
}

/// The boundary between `accepted` (accepted) and `refused` (refused), both of one sign: the
/// last accepted value on the way from one to the other.
fn bisect(k: &Key, accepted: f64, refused: f64) -> f64 {
    let (mut a, mut r) = (accepted.to_bits(), refused.to_bits());
    while a.abs_diff(r) > 1 {
        let mid = if a < r {
            a + (r - a) / 2
        } else {
            r + (a - r) / 2
        };
        if parse(k, f64::from_bits(mid)).is_ok() {
            a = mid;
        } else {
            r = mid;
        }
    }
    f64::from_bits(a)
}

/// Walks from an accepted `start` by factors of 10 (`outward`: away from 0) to the first refused
/// value, then bisects: the extreme accepted value in that direction, and the first refused one
/// (`None` when every value up to f64's limit is accepted: beyond it is only ±inf).
fn extreme(k: &Key, start: f64, outward: bool) -> (f64, Option<f64>) {
    let mut accepted = start;
    loop {
        let next = if outward {
            accepted * 10.0
        } else {
            accepted / 10.0
        };
        let next = if outward && next.is_infinite() {
            f64::MAX.copysign(start)
        } else if !outward && next == 0.0 {
            f64::from_bits(1).copysign(start)
        } else {
            next
        };
        if next == accepted {
            return (accepted, None);
        }
        if parse(k, next).is_err() {
            let boundary = bisect(k, accepted, next);
            return (boundary, Some(step(boundary, outward)));
        }
        accepted = next;
    }
}

fn all_finite(image: &FloatImage) -> bool {
    image.pixels.iter().all(|p| p.iter().all(|c| c.is_finite()))
}

const METHODS: [ShadingMethod; 5] = [
    ShadingMethod::Phong,
    ShadingMethod::Gouraud,
    ShadingMethod::Flat,
    ShadingMethod::Toon,
    ShadingMethod::VertexColors,
];

#[test]
fn every_numeric_key_at_its_extremes_is_refused_in_one_line_or_renders_finite() {
    let mut problems = Vec::new();
    let mut renderer = common::renderer();
    let mut rendered = 0;
    for k in keys() {
        let name = format!("{}: {}", k.place, k.text.replace('\n', "; "));
        if let Err(e) = parse(&k, k.accepted) {
            problems.push(format!(
                "{name}: the accepted value {} is refused: {e}",
                k.accepted
            ));
            continue;
        }
        let mut accepted = vec![k.accepted];
        let mut refused = Vec::new();
        let start = k.accepted;
        for sign in [1.0, -1.0] {
            let start = if start == 0.0 {
                sign
            } else {
                start.abs() * sign
            };
            if parse(&k, start).is_err() {
                // Nothing of this sign near the accepted value: only its first value is refused.
                refused.push(start);
                continue;
            }
            for outward in [true, false] {
                let (extreme, beyond) = extreme(&k, start, outward);
                accepted.push(extreme);
                refused.extend(beyond);
            }
        }
        if parse(&k, 0.0).is_ok() {
            accepted.push(0.0);
        } else {
            refused.push(0.0);
        }
        refused.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
        for v in &refused {
            let text = scene_text(k.place, k.text, &toml_number(*v).replace("NaN", "nan"));
            match Scene::from_toml(&text, "extremes.toml") {
                Ok(_) => problems.push(format!("{name}: {v:e} was expected to be refused")),
                Err(e) => {
                    let e = e.to_string();
                    if e.contains('\n') || !e.starts_with("extremes.toml:") {
                        problems.push(format!("{name}: {v:e}: not one line naming the file: {e}"));
                    }
                }
            }
        }
        for v in accepted {
            let Ok(scene) = parse(&k, v) else {
                problems.push(format!("{name}: {v:e} was accepted, then refused"));
                continue;
            };
            for method in METHODS {
                let mut scene = scene.clone();
                scene.override_with(Some(method), None, None);
                let frame = common::validated(&mut renderer, |r| {
                    r.render_frame(&scene, RenderOptions::new(TargetFormat::Float32))
                });
                rendered += 1;
                match frame.map(|f| f.color) {
                    Ok(vkshade::image::Rendered::Float(image)) if all_finite(&image) => {}
                    Ok(_) => problems.push(format!(
                        "{name} = {v:e}, {}: a pixel is not finite",
                        method.name()
                    )),
                    Err(e) => problems.push(format!("{name} = {v:e}, {}: {e}", method.name())),
                }
            }
        }
    }
    assert!(rendered > 500, "{rendered} renders");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Whole-number keys: their limits are where the format says, each refusal is one line.
#[test]
fn whole_number_keys_at_their_limits() {
    let cases: &[(&str, &str, &[i64], &[i64])] = &[
        ("width", "V", &[1, 4096], &[0, -1, 4294967296]),
        ("height", "V", &[1, 4096], &[0, -1, 4294967296]),
        ("msaa", "V", &[1, 4], &[0, 2, 3, 8, -1]),
        (
            "mesh",
            "{ sphere = { segments = V } }",
            &[3, 8192, 100_000],
            &[2, 0, 4294967296],
        ),
        (
            "mesh",
            "{ sphere = { segments = 3, rings = V } }",
            &[2, 1000],
            &[1, -3],
        ),
        (
            "mesh",
            "{ torus = { segments = V, sides = 3 } }",
            &[3, 11184810, 11184811],
            &[2, 4294967296],
        ),
        (
            "mesh",
            "{ torus = { segments = 3, sides = V } }",
            &[3],
            &[2, -1],
        ),
        (
            "mesh",
            "{ icosphere = { subdivisions = V } }",
            &[0, 8],
            &[9, -1],
        ),
    ];
    let mut problems = Vec::new();
    for (section, line, ok, bad) in cases {
        for v in *ok {
            let text = scene_text(section, line, &v.to_string());
            if let Err(e) = Scene::from_toml(&text, "counts.toml") {
                problems.push(format!("{line} with {v}: refused: {e}"));
            }
        }
        for v in *bad {
            let text = scene_text(section, line, &v.to_string());
            match Scene::from_toml(&text, "counts.toml") {
                Ok(_) => problems.push(format!("{line} with {v}: accepted")),
                Err(e) if e.to_string().contains('\n') => {
                    problems.push(format!("{line} with {v}: two lines: {e}"))
                }
                Err(_) => {}
            }
        }
    }
    // The smallest of each renders.
    let mut renderer = common::renderer();
    for (section, line, ok, _) in cases {
        let text = scene_text(section, line, &ok[0].to_string());
        let scene = Scene::from_toml(&text, Path::new("counts.toml")).expect("accepted above");
        let image = common::validated(&mut renderer, |r| r.render_float(&scene));
        match image {
            Ok(image) if all_finite(&image) => {}
            Ok(_) => problems.push(format!("{line} with {}: a pixel is not finite", ok[0])),
            Err(e) => problems.push(format!("{line} with {}: {e}", ok[0])),
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

fn render(text: &str) -> FloatImage {
    let scene = Scene::from_toml(text, "tiny.toml").unwrap_or_else(|e| panic!("{e}"));
    let mut renderer = common::renderer();
    common::validated(&mut renderer, |r| r.render_float(&scene)).expect("render")
}

const LIT_SPHERE: &str = "[image]\nwidth = 24\nheight = 24\n[camera]\nnear = NEAR\nup = UP\n\
    [[lights]]\nkind = \"directional\"\ndirection = DIRECTION\n\
    [[objects]]\nmesh = { sphere = { segments = 16 } }\ntransform = { scale = SCALE }\n";

fn lit_sphere(near: &str, up: &str, direction: &str, scale: &str) -> FloatImage {
    render(
        &LIT_SPHERE
            .replace("NEAR", near)
            .replace("UP", up)
            .replace("DIRECTION", direction)
            .replace("SCALE", scale),
    )
}

/// Numbers tiny or huge in f64 are normalized there before they become f32: a sphere squashed to
/// 1e-25 along the view axis is still lit (its normals were 0 in f32), a direction or an `up` of
/// length 1e300 is a direction (the light was dropped), and the smallest near plane accepted
/// (near / far = 1e-30) still draws (near = 1e-38 gave an empty image; it is refused now).
#[test]
fn tiny_and_huge_numbers_are_normalized_before_f32() {
    let unit = lit_sphere("0.1", "[0, 1, 0]", "[0, 0, -1]", "[1, 1, 1]");
    let huge = lit_sphere("0.1", "[0, 1e300, 0]", "[0, 0, -1e300]", "[1, 1, 1]");
    assert_eq!(unit.pixels, huge.pixels);
    let tiny_direction = lit_sphere("0.1", "[0, 1e-300, 0]", "[0, 0, -1e-300]", "[1, 1, 1]");
    assert_eq!(unit.pixels, tiny_direction.pixels);

    // Squashed along z: a disc facing the eye, its normals ±z, lit head-on by the light.
    let thin = lit_sphere("0.1", "[0, 1, 0]", "[0, 0, -1]", "[1, 1, 1e-6]");
    let thinnest = lit_sphere("0.1", "[0, 1, 0]", "[0, 0, -1]", "[1, 1, 1e-25]");
    let centre = |i: &FloatImage| i.at(12, 12);
    let lit = centre(&thin)[0];
    assert!(lit > 0.5, "the disc is lit: {lit}");
    let difference = common::max_channel_difference(&thin, &thinnest);
    assert!(difference < 1e-3, "1e-25 lights as 1e-6 does: {difference}");

    let nearest = lit_sphere("1.1e-28", "[0, 1, 0]", "[0, 0, -1]", "[1, 1, 1]");
    let covered = |i: &FloatImage| i.pixels.iter().filter(|p| p[0] > 0.15).count();
    assert!(covered(&unit) > 100);
    assert_eq!(covered(&nearest), covered(&unit));
    assert!(common::max_channel_difference(&unit, &nearest) < 1e-5);
}
