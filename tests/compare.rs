//! What the comparison catches and what it lets pass, on pairs made here from vkshade's own
//! renders: every defect class of the README's table must be a mismatch and every legitimate
//! variation a match, and the table in the README ("What the comparison catches") must show the
//! figures measured here (`VKSHADE_BLESS=1` rewrites it).

mod common;

use common::{example_sphere, render_float, render_srgb8, repo_path};
use glam::DVec3;
use vkshade::image::compare::{Comparison, Tolerance, Units, compare};
use vkshade::image::{FloatImage, Srgb8Image};
use vkshade::scene::Scene;
use vkshade::shading::ShadingMethod;

const SIZE: u32 = 128;
const STEP: f32 = 1.0 / 255.0;

/// The example sphere (S = 64, Phong, both lights) at 128².
fn sphere() -> Scene {
    example_sphere(64, ShadingMethod::Phong, SIZE)
}

/// World units per pixel at the sphere's centre (3 units from the eye, 45° field of view).
fn pixel() -> f64 {
    2.0 * 3.0 * (22.5f64).to_radians().tan() / f64::from(SIZE)
}

/// `scene` with its objects and lights moved sideways by `pixels` pixels (at the sphere's depth).
fn moved(mut scene: Scene, pixels: f64) -> Scene {
    let offset = DVec3::X * pixels * pixel();
    for object in &mut scene.objects {
        object.transform.translate += offset;
    }
    for light in &mut scene.lights {
        light.position += offset;
    }
    scene
}

fn unit(image: &Srgb8Image) -> FloatImage {
    image.to_unit_float()
}

/// `image` with `paint` applied to the pixels of the rectangle.
fn painted(image: &FloatImage, x0: u32, y0: u32, w: u32, h: u32, value: [f32; 4]) -> FloatImage {
    let mut out = image.clone();
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            out.pixels[(y * out.width + x) as usize] = value;
        }
    }
    out
}

/// `image` with `f` applied to every pixel (and its index).
fn mapped(image: &FloatImage, f: impl Fn(usize, [f32; 4]) -> [f32; 4]) -> FloatImage {
    let mut out = image.clone();
    for (i, p) in out.pixels.iter_mut().enumerate() {
        *p = f(i, *p);
    }
    out
}

struct Case {
    what: &'static str,
    /// Whether it must be caught (a mismatch) or pass.
    defect: bool,
    comparison: Comparison,
}

fn case(
    what: &'static str,
    defect: bool,
    expected: &FloatImage,
    actual: &FloatImage,
    units: Units,
) -> Case {
    Case {
        what,
        defect,
        // FLIP's mean is a column of the table: asked for here.
        comparison: compare(expected, actual, units, &Tolerance::for_units(units))
            .and_then(|c| c.with_flip(expected, actual))
            .unwrap(),
    }
}

fn cases() -> Vec<Case> {
    let e8 = Units::SrgbEncoded;
    let base = unit(&render_srgb8(&sphere()));
    let mut cases = Vec::new();

    // ---- Defects: each must be a mismatch.
    let green = [0.0, 1.0, 0.0, 1.0];
    cases.push(case(
        "a green 6×6 square pasted on the sphere",
        true,
        &base,
        &painted(&base, 50, 50, 6, 6, green),
        e8,
    ));
    let brighter = |v: [f32; 4], steps: f32| [v[0] + steps * STEP, v[1], v[2], v[3]];
    let blob3 = {
        let mut out = base.clone();
        for y in 70..73 {
            for x in 60..63 {
                let i = (y * SIZE + x) as usize;
                out.pixels[i] = brighter(out.pixels[i], 4.0);
            }
        }
        out
    };
    cases.push(case(
        "a 3×3 blob 4 steps brighter (red)",
        true,
        &base,
        &blob3,
        e8,
    ));
    cases.push(case(
        "a white line 60 pixels long across the sphere",
        true,
        &base,
        &painted(&base, 34, 64, 60, 1, [1.0; 4]),
        e8,
    ));
    let line12 = mapped(&base, |i, p| {
        let (x, y) = (i as u32 % SIZE, i as u32 / SIZE);
        if y == 80 && (58..70).contains(&x) {
            brighter(p, 4.0)
        } else {
            p
        }
    });
    cases.push(case(
        "a line of 12 pixels, 1 wide, 4 steps brighter",
        true,
        &base,
        &line12,
        e8,
    ));
    let mut no_specular = sphere();
    no_specular.objects[0].material.ks = DVec3::ZERO;
    cases.push(case(
        "the highlight missing (k_s = 0)",
        true,
        &base,
        &unit(&render_srgb8(&no_specular)),
        e8,
    ));
    let mut moved_light = sphere();
    moved_light.lights[0].position += DVec3::new(0.3, 0.0, 0.0);
    cases.push(case(
        "the highlight moved (point light 0.3 to the side)",
        true,
        &base,
        &unit(&render_srgb8(&moved_light)),
        e8,
    ));
    let mut one_light = sphere();
    one_light.lights.truncate(1);
    cases.push(case(
        "the weak directional light missing",
        true,
        &base,
        &unit(&render_srgb8(&one_light)),
        e8,
    ));
    let covered = |p: [f32; 4]| p[0] + p[1] + p[2] > 0.0;
    cases.push(case(
        "the material 2 steps redder over the object",
        true,
        &base,
        &mapped(&base, |_, p| if covered(p) { brighter(p, 2.0) } else { p }),
        e8,
    ));
    // An emitting sphere is one flat colour: every pixel that differs lies on the silhouette.
    let mut glowing = sphere();
    let material = &mut glowing.objects[0].material;
    (material.ka, material.kd, material.ks) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
    material.emission = DVec3::new(0.8, 0.5, 0.2);
    cases.push(case(
        "an emitting sphere's silhouette shifted by one pixel",
        true,
        &unit(&render_srgb8(&glowing)),
        &unit(&render_srgb8(&moved(glowing.clone(), 1.0))),
        e8,
    ));
    cases.push(case(
        "the silhouette shifted by one pixel (a wrong projection)",
        true,
        &base,
        &unit(&render_srgb8(&moved(sphere(), 1.0))),
        e8,
    ));
    let float = render_float(&sphere());
    let transparent_background = mapped(&float, |_, p| {
        if covered(p) {
            p
        } else {
            [p[0], p[1], p[2], 0.0]
        }
    });
    cases.push(case(
        "alpha 0 instead of 1 around the object (EXR)",
        true,
        &float,
        &transparent_background,
        Units::Linear,
    ));
    cases.push(case(
        "one NaN pixel (EXR)",
        true,
        &float,
        &painted(&float, 64, 64, 1, 1, [f32::NAN, 0.0, 0.0, 1.0]),
        Units::Linear,
    ));

    // ---- Legitimate variation: each must match.
    cases.push(case(
        "every pixel one step brighter",
        false,
        &base,
        &mapped(&base, |_, p| [p[0] + STEP, p[1] + STEP, p[2] + STEP, p[3]]),
        e8,
    ));
    cases.push(case(
        "every pixel one step off, alternating up and down",
        false,
        &base,
        &mapped(&base, |i, p| {
            let s = if i % 2 == 0 { STEP } else { -STEP };
            [p[0] + s, p[1] + s, p[2] + s, p[3]]
        }),
        e8,
    ));
    cases.push(case(
        "every channel 1e-4 off (EXR)",
        false,
        &float,
        &mapped(&float, |_, p| [p[0] + 1e-4, p[1] - 1e-4, p[2] + 1e-4, p[3]]),
        Units::Linear,
    ));
    for (what, pixels) in [
        ("the sphere moved by 0.05 pixel (silhouette flips)", 0.05),
        ("the sphere moved by 0.1 pixel (silhouette flips)", 0.1),
    ] {
        cases.push(case(
            what,
            false,
            &base,
            &unit(&render_srgb8(&moved(sphere(), pixels))),
            e8,
        ));
    }
    let flat = example_sphere(24, ShadingMethod::Flat, SIZE);
    cases.push(case(
        "flat S = 24 moved by 0.2 pixel (flips at the triangles' edges)",
        false,
        &unit(&render_srgb8(&flat)),
        &unit(&render_srgb8(&moved(flat.clone(), 0.2))),
        e8,
    ));
    let mut meshes = Scene::load(repo_path("scenes/meshes.toml")).unwrap();
    meshes.override_with(None, Some(256), Some(160));
    cases.push(case(
        "scenes/meshes.toml, MSAA 4, moved by 0.1 pixel",
        false,
        &unit(&render_srgb8(&meshes)),
        &unit(&render_srgb8(&moved(meshes.clone(), 0.1))),
        e8,
    ));
    let tiled = {
        let mut renderer = common::renderer();
        let options = vkshade::render::RenderOptions::new(vkshade::render::TargetFormat::Srgb8);
        let frame = common::validated(&mut renderer, |r| {
            vkshade::tiles::render(r, &sphere(), options, Some(48)).expect("tiled render")
        });
        match frame.color {
            vkshade::image::Rendered::Srgb8(image) => unit(&image),
            vkshade::image::Rendered::Float(_) => unreachable!("an 8-bit frame was asked for"),
        }
    };
    cases.push(case(
        "rendered in 48-pixel tiles (seams)",
        false,
        &base,
        &tiled,
        e8,
    ));
    cases
}

fn figure(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v:.1e}")
    }
}

/// The README's table of `cases`.
fn table(cases: &[Case]) -> String {
    let mut out = String::from(
        "| pair | verdict | max \\|Δ\\| | p99 | edge pixels over | defects (largest blob) | drift | FLIP mean |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    for case in cases {
        let c = &case.comparison;
        let verdict = if c.passed() {
            "match".to_string()
        } else {
            // The first reason, in short.
            let reason = &c.failures[0];
            let short = if reason.starts_with("NaN") {
                "NaN/Inf"
            } else if reason.starts_with("a blob") {
                "blob"
            } else if reason.contains("off the edges, more") {
                "defects"
            } else if reason.contains("edge pixels") {
                "edges"
            } else if reason.contains("on average") {
                "drift"
            } else {
                "mean"
            };
            format!("**mismatch** ({short})")
        };
        let units = if c.units == Units::Linear {
            " (linear)"
        } else {
            ""
        };
        out += &format!(
            "| {} | {verdict} | {}{units} | {} | {:.1} % | {} ({}) | {} | {} |\n",
            case.what,
            figure(c.max_abs),
            figure(c.percentiles.p99),
            100.0 * c.edge_fraction(),
            c.off_edge_over,
            c.largest_blob.map_or(0, |b| b.pixels),
            c.drift.map_or("–".into(), |d| format!("{:+.1e}", d.value)),
            c.flip.map_or("–".into(), |f| format!("{:.3}", f.mean)),
        );
    }
    out
}

const BEGIN: &str = "<!-- comparison table: made by tests/compare.rs -->\n";
const END: &str = "<!-- end of the comparison table -->";

#[test]
fn defects_are_caught_and_legitimate_variation_passes_as_the_readme_says() {
    let cases = cases();
    let wrong: Vec<String> = cases
        .iter()
        .filter(|case| case.comparison.passed() == case.defect)
        .map(|case| {
            format!(
                "{} ({}): {}",
                case.what,
                if case.defect {
                    "a defect"
                } else {
                    "legitimate"
                },
                case.comparison.verdict()
            )
        })
        .collect();
    assert!(wrong.is_empty(), "wrong verdicts:\n{}", wrong.join("\n"));

    let readme_path = repo_path("README.md");
    let readme = std::fs::read_to_string(&readme_path).unwrap();
    let made = table(&cases);
    let start = readme
        .find(BEGIN)
        .expect("the README has the comparison table")
        + BEGIN.len();
    let end = start + readme[start..].find(END).expect("the table's end marker");
    if std::env::var("VKSHADE_BLESS").is_ok_and(|v| v == "1") {
        let updated = format!("{}{made}{}", &readme[..start], &readme[end..]);
        std::fs::write(&readme_path, updated).unwrap();
        return;
    }
    assert!(
        tables_agree(&readme[start..end], &made),
        "the README's comparison table is not what this test measures \
         (VKSHADE_BLESS=1 cargo test --test compare rewrites it); it should be:\n{made}"
    );
}

/// Whether two comparison tables have the same rows and verdicts, and figures that agree
/// within 5 % (or one unit of their last digit): the renders behind the pairs differ by a
/// rounding between CPUs (llvmpipe compiles for the host's vector units), which moves a count
/// by a few pixels, never a verdict.
fn tables_agree(committed: &str, made: &str) -> bool {
    let rows = |t: &str| -> Vec<Vec<String>> {
        t.lines()
            .map(|l| l.split(" | ").map(str::to_string).collect())
            .collect()
    };
    let (a, b) = (rows(committed), rows(made));
    a.len() == b.len()
        && a.iter().zip(&b).all(|(ra, rb)| {
            ra.len() == rb.len()
                && ra
                    .iter()
                    .zip(rb)
                    .enumerate()
                    .all(|(column, (ca, cb))| ca == cb || (column >= 2 && figures_agree(ca, cb)))
        })
}

/// `2.8 %` against `2.9 %`, `1037 (545)` against `1030 (545)`, `-4.8e-3` against `-4.7e-3`.
fn figures_agree(a: &str, b: &str) -> bool {
    let numbers = |s: &str| -> Vec<f64> {
        s.split(|c: char| !(c.is_ascii_digit() || "+-.e".contains(c)))
            .filter_map(|t| t.parse().ok())
            .collect()
    };
    let (na, nb) = (numbers(a), numbers(b));
    !na.is_empty()
        && na.len() == nb.len()
        && na.iter().zip(&nb).all(|(x, y)| {
            let scale = x.abs().max(y.abs());
            (x - y).abs() <= 0.05 * scale || (x - y).abs() <= 0.1 + 1e-9 * scale
        })
}

#[test]
fn the_table_check_tolerates_rounding_but_not_a_verdict() {
    let row = "| a | **mismatch** (blob) | 4.3e-1 | 2.8 % | 1037 (545) | -4.8e-3 |";
    let near = "| a | **mismatch** (blob) | 4.3e-1 | 2.9 % | 1030 (545) | -4.7e-3 |";
    let verdict = "| a | match | 4.3e-1 | 2.8 % | 1037 (545) | -4.8e-3 |";
    let far = "| a | **mismatch** (blob) | 4.3e-1 | 2.8 % | 1337 (545) | -4.8e-3 |";
    assert!(tables_agree(row, near));
    assert!(!tables_agree(row, verdict));
    assert!(!tables_agree(row, far));
}
