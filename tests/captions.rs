//! The numbers the docs' captions state, measured from the committed pictures (`docs/images/`)
//! and the scenes they are rendered from: each caption must contain, verbatim, the sentence this
//! test builds from its measurement, so a caption cannot drift from its picture. No device is
//! needed (`tests/gallery.rs` checks that the pictures are what vkshade renders).
//!
//! Run with `--nocapture` to see every measured sentence.

mod common;

use common::repo_path;
use glam::DVec3;
use vkshade::image::{Srgb8Image, read_png};
use vkshade::mesh::{NormalMode, NormalOptions, smooth_normals};
use vkshade::scene::Scene;

fn picture(name: &str) -> Srgb8Image {
    read_png(&repo_path(&format!("docs/images/{name}")))
        .unwrap_or_else(|e| panic!("docs/images/{name}: {e}"))
}

/// A page's text with every run of white space (line breaks included) as one space, so that a
/// sentence may wrap.
fn page(name: &str) -> String {
    let text = std::fs::read_to_string(repo_path(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The sRGB decoding of an 8-bit value: linear, in [0, 1].
fn linear(value: u8) -> f64 {
    let c = f64::from(value) / 255.0;
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The largest channel difference of each pixel, in 8-bit levels.
fn level_differences(a: &Srgb8Image, b: &Srgb8Image) -> Vec<u8> {
    assert_eq!((a.width, a.height), (b.width, b.height));
    a.pixels
        .iter()
        .zip(&b.pixels)
        .map(|(p, q)| (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0))
        .collect()
}

/// "N pixels differ by more than 8 levels (at most M)".
fn differing(a: &str, b: &str) -> (usize, u8) {
    let d = level_differences(&picture(a), &picture(b));
    (
        d.iter().filter(|&&x| x > 8).count(),
        d.iter().copied().max().unwrap_or(0),
    )
}

/// The columns `index` of `count` equal columns of an image (a strip of spheres), as pixel
/// indices.
fn column(image: &Srgb8Image, index: u32, count: u32, row: u32, rows: u32) -> Vec<usize> {
    let (w, h) = (image.width / count, image.height / rows);
    (row * h..(row + 1) * h)
        .flat_map(|y| (index * w..(index + 1) * w).map(move |x| (y * image.width + x) as usize))
        .collect()
}

/// In one cell of a strip or grid of spheres whose material has no red but in k_s: the peak of
/// the specular term (the red channel, linear) and the pixels where it is at least half of that.
fn highlight(image: &Srgb8Image, cell: &[usize]) -> (f64, usize) {
    let red: Vec<f64> = cell.iter().map(|&i| linear(image.pixels[i][0])).collect();
    let peak = red.iter().copied().fold(0.0, f64::max);
    (peak, red.iter().filter(|&&r| r >= 0.5 * peak).count())
}

/// Each caption: (page, the sentence it must contain).
fn captions() -> Vec<(&'static str, String)> {
    let mut out = Vec::new();

    // Gouraud against Phong, coarse and fine.
    for s in [12, 64] {
        let (n, max) = differing(
            &format!("sphere_s{s}_gouraud.png"),
            &format!("sphere_s{s}_phong.png"),
        );
        out.push((
            "docs/gouraud-vs-phong.md",
            format!("S = {s}: {n} pixels differ by more than 8 levels of 255 (at most {max})"),
        ));
    }

    // Flat shading: the two triangles of one quad (coplanar: the same face normal) get two
    // shades, each lit at its own centroid. Read at each triangle's centroid, projected.
    let flat = picture("sphere_s12_flat.png");
    let scene = Scene::load(repo_path("scenes/gallery/sphere_s12_flat.toml")).unwrap();
    let to_clip = scene
        .camera
        .projection(f64::from(flat.width) / f64::from(flat.height))
        * scene.camera.view();
    let (segments, rings) = (12u32, 6u32);
    let mesh = vkshade::mesh::uv_sphere(segments, rings, 1.0);
    let position = |i: u32| DVec3::from_array(mesh.positions[i as usize].map(f64::from));
    let eye = scene.camera.eye;
    // The colour at the centroid of triangle (a, b, c), if it faces the eye.
    let shade = |[a, b, c]: [u32; 3]| {
        let (pa, pb, pc) = (position(a), position(b), position(c));
        let centroid = (pa + pb + pc) / 3.0;
        if (pb - pa).cross(pc - pa).dot(eye - centroid) <= 0.0 {
            return None;
        }
        let clip = to_clip * centroid.extend(1.0);
        let (x, y) = (clip.x / clip.w, clip.y / clip.w);
        let px = ((x + 1.0) / 2.0 * f64::from(flat.width)) as u32;
        let py = ((y + 1.0) / 2.0 * f64::from(flat.height)) as u32;
        Some(flat.at(px.min(flat.width - 1), py.min(flat.height - 1)))
    };
    let (mut quads, mut two_shades, mut most) = (0, 0, 0u8);
    for i in 1..rings - 1 {
        for j in 0..segments {
            let a = i * (segments + 1) + j;
            let (b, c, d) = (a + segments + 1, a + segments + 2, a + 1);
            if let (Some(first), Some(second)) = (shade([a, b, d]), shade([d, b, c])) {
                quads += 1;
                let diff = (0..3)
                    .map(|k| first[k].abs_diff(second[k]))
                    .max()
                    .unwrap_or(0);
                if diff > 0 {
                    two_shades += 1;
                }
                most = most.max(diff);
            }
        }
    }
    out.push((
        "docs/flat-vs-smooth.md",
        format!(
            "of the {quads} quads that face the eye, {two_shades} show two shades, up to {most} levels of 255 apart"
        ),
    ));

    // The cube: where the highlight is, against the corner on the view axis (the image centre).
    for mode in ["average", "angle"] {
        let image = picture(&format!("cube_{mode}.png"));
        let (mut best, mut at) = (0u32, (0, 0));
        for y in 0..image.height {
            for x in 0..image.width {
                let p = image.at(x, y);
                let v = u32::from(p[0]) + u32::from(p[1]) + u32::from(p[2]);
                if v > best {
                    (best, at) = (v, (x, y));
                }
            }
        }
        let centre = (f64::from(image.width) / 2.0, f64::from(image.height) / 2.0);
        let off =
            ((f64::from(at.0) + 0.5 - centre.0).hypot(f64::from(at.1) + 0.5 - centre.1)).round();
        out.push((
            "docs/vertex-normals.md",
            format!("`{mode}`: the brightest pixel is {off:.0} px from the corner"),
        ));
    }
    // The crease: the three sides around the corner each have their own shade (read at the
    // middle of each side's rhombus, the corner at the image centre).
    let crease = picture("cube_crease30.png");
    let (cx, cy) = (crease.width / 2, crease.height / 2);
    let side = |dx: i32, dy: i32| crease.at((cx as i32 + dx) as u32, (cy as i32 + dy) as u32)[1];
    let (top, left, right) = (side(0, -70), side(-70, 45), side(70, 45));
    for (a, b) in [(top, left), (left, right), (right, top)] {
        assert!(
            a.abs_diff(b) > 8,
            "the crease's sides look alike: {top}, {left}, {right}"
        );
    }
    out.push((
        "docs/vertex-normals.md",
        format!("the three sides show {top}, {left} and {right} levels of 255 (top, left, right)"),
    ));
    let cube = vkshade::mesh::cube(2.0);
    for (mode, name) in [
        (NormalMode::Average, "average"),
        (NormalMode::Angle, "angle"),
    ] {
        let options = NormalOptions {
            mode,
            ..NormalOptions::default()
        };
        let normals = smooth_normals(&cube.positions, &cube.indices, &options);
        let corner = normals
            .positions
            .iter()
            .position(|p| *p == [1.0, 1.0, -1.0])
            .expect("the corner (1, 1, -1)");
        let n = DVec3::from_array(normals.normals[corner].map(f64::from)).normalize();
        let tilt = n
            .dot(DVec3::new(1.0, 1.0, -1.0).normalize())
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees();
        out.push((
            "docs/vertex-normals.md",
            format!("`{name}` gives the corner the normal ({:.3}, {:.3}, {:.3}), {tilt:.1}° from the diagonal", n.x, n.y, n.z),
        ));
    }

    // Spot: the close-ups of average and angle.
    let (n, max) = differing("spot_closeup_average.png", "spot_closeup_angle.png");
    out.push((
        "docs/vertex-normals.md",
        format!("{n} pixels of the close-up differ by more than 8 levels of 255 (at most {max})"),
    ));

    // The spot light: no longer burnt out.
    let spot = picture("spot.png");
    let saturated = spot.pixels.iter().filter(|p| p[..3].contains(&255)).count();
    let share = 100.0 * saturated as f64 / spot.pixels.len() as f64;
    out.push((
        "docs/phong-model.md",
        format!("{share:.2} % of its pixels have a channel at 255"),
    ));

    // The terms: the diffuse sphere has a dark side.
    let terms = picture("terms.png");
    let lit = |index: u32| {
        column(&terms, index, 4, 0, 1)
            .iter()
            .filter(|&&i| terms.pixels[i][..3] != [0, 0, 0])
            .count()
    };
    let (disc, diffuse_lit) = (lit(0), lit(1));
    out.push((
        "docs/phong-model.md",
        format!(
            "the light reaches {:.0} % of the diffuse sphere's disc",
            100.0 * diffuse_lit as f64 / disc as f64
        ),
    ));

    // The shininess strip.
    let strip = picture("shininess.png");
    let ns = [1, 2, 4, 8, 16, 32, 64, 128, 256];
    let areas: Vec<usize> = (0..9)
        .map(|i| highlight(&strip, &column(&strip, i, 9, 0, 1)).1)
        .collect();
    let ratios: Vec<f64> = areas
        .windows(2)
        .map(|w| w[0] as f64 / w[1] as f64)
        .collect();
    let (lo, hi) = (
        ratios.iter().copied().fold(f64::MAX, f64::min),
        ratios.iter().copied().fold(0.0, f64::max),
    );
    let list = areas
        .iter()
        .map(|a| a.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    out.push((
        "docs/specular.md",
        format!(
            "for n = {}: {list} pixels; each doubling of n divides it by {lo:.2} to {hi:.2}",
            ns.map(|n| n.to_string()).join(", ")
        ),
    ));

    // k_s against n: the peak is k_s I_l.
    let grid = picture("ks_n.png");
    for (row, ks) in [0.1, 0.3, 0.5].iter().enumerate() {
        let peaks: Vec<String> = (0..4)
            .map(|c| {
                format!(
                    "{:.3}",
                    highlight(&grid, &column(&grid, c, 4, row as u32, 3)).0
                )
            })
            .collect();
        out.push((
            "docs/specular.md",
            format!("k_s = {ks}: peaks {}", peaks.join(", ")),
        ));
    }

    // Phong against Blinn: the Blinn exponent that gives Phong's highlight, measured.
    let pb = picture("phong_blinn.png");
    let area = |i: u32| highlight(&pb, &column(&pb, i, 5, 0, 1)).1 as f64;
    let phong = area(0);
    let blinn: Vec<(f64, f64)> = [32.0, 64.0, 128.0, 256.0]
        .iter()
        .enumerate()
        .map(|(k, &n)| (n, area(k as u32 + 1)))
        .collect();
    // log(area) is close to linear in log(n): interpolate between the two that bracket Phong's.
    let matched = blinn
        .windows(2)
        .find(|w| w[0].1 >= phong && phong >= w[1].1)
        .map(|w| {
            let t = (phong.ln() - w[0].1.ln()) / (w[1].1.ln() - w[0].1.ln());
            (w[0].0.ln() + t * (w[1].0.ln() - w[0].0.ln())).exp()
        })
        .expect("Phong's highlight lies between two of Blinn's");
    out.push((
        "docs/specular.md",
        format!(
            "Phong at n = 32: {phong:.0} pixels; Blinn at n = 32, 64, 128, 256: {} pixels; Blinn matches Phong at n ≈ {matched:.0}, {:.1} × Phong's",
            blinn
                .iter()
                .map(|(_, a)| format!("{a:.0}"))
                .collect::<Vec<_>>()
                .join(", "),
            matched / 32.0
        ),
    ));

    // The cut-off: where the specular term is exactly 0 on the lit floor.
    for model in ["phong", "blinn"] {
        let image = picture(&format!("cutoff_{model}.png"));
        let floor: Vec<&[u8; 4]> = image.pixels.iter().filter(|p| p[2] > 0).collect();
        let zero = floor.iter().filter(|p| p[0] == 0).count();
        out.push((
            "docs/specular.md",
            format!(
                "{model}: {:.1} % of the floor has no highlight at all",
                100.0 * zero as f64 / floor.len() as f64
            ),
        ));
    }

    // The cut-off pictures' camera: how steeply it looks down at the floor (the plane y = 0).
    for model in ["phong", "blinn"] {
        let scene = Scene::load(repo_path(&format!("scenes/gallery/cutoff_{model}.toml"))).unwrap();
        let down = (scene.camera.target - scene.camera.eye).normalize();
        let elevation = (-down.y).asin().to_degrees();
        out.push((
            "docs/specular.md",
            format!("seen obliquely from the front: the eye looks down at {elevation:.0}° from the floor's plane"),
        ));
    }

    // Normals under a non-uniform scale.
    let right = picture("squash_normal_matrix.png");
    let wrong = picture("squash_model_matrix.png");
    let covered = right.pixels.iter().filter(|p| p[..3] != [0, 0, 0]).count();
    let d = level_differences(&right, &wrong);
    let over = d.iter().filter(|&&x| x > 8).count();
    out.push((
        "docs/triangle-normals.md",
        format!(
            "{:.0} % of the ellipsoid's pixels differ by more than 8 levels of 255 (at most {})",
            100.0 * over as f64 / covered as f64,
            d.iter().copied().max().unwrap_or(0)
        ),
    ));

    // Which way the two matrices turn the normals: on top of the ellipsoid, halfway along its long
    // axis (the unit sphere's point (0.5, √0.75, 0), whose own normal is itself), the angle of
    // each from the ellipsoid's short axis (the model's +y, turned with it).
    let squashed = Scene::load(repo_path("scenes/gallery/squash_normal_matrix.toml")).unwrap();
    let model = squashed.objects[0].transform.matrix();
    let p = DVec3::new(0.5, 0.75f64.sqrt(), 0.0);
    let right = vkshade::shading::uniforms::normal_matrix(&model)
        .transform_vector3(p)
        .normalize();
    let wrong = model.transform_vector3(p).normalize();
    let short_axis = model.transform_vector3(DVec3::Y).normalize();
    let from_axis = |n: DVec3| n.dot(short_axis).clamp(-1.0, 1.0).acos().to_degrees();
    out.push((
        "docs/triangle-normals.md",
        format!(
            "the normal matrix leans the normal {:.0}° from the short axis, the model-view matrix {:.0}° (the unsquashed sphere's normal there: {:.0}°)",
            from_axis(right),
            from_axis(wrong),
            p.dot(DVec3::Y).acos().to_degrees()
        ),
    ));

    // The parameter tips on the notes' figure.
    let materials = Scene::load(repo_path("scenes/materials.toml")).unwrap();
    let sums: Vec<String> = materials
        .objects
        .iter()
        .map(|o| {
            let m = &o.material;
            format!("{:.2}", (m.ka + m.kd + m.ks).max_element())
        })
        .collect();
    out.push((
        "docs/parameters.md",
        format!(
            "k_a + k_d + k_s (in red, the largest channel) = {}",
            sums.join(", ")
        ),
    ));

    // The table of (c, l, q) for light ranges.
    for row in vkshade::figures::charts::range_table_rows() {
        out.push(("docs/lights.md", row));
    }
    out.push((
        "docs/lights.md",
        vkshade::figures::charts::range_rule_sentence(),
    ));
    let (_, l, q) = vkshade::figures::charts::coefficients_for_range(1.0);
    out.push(("docs/lights.md", format!("(q·R² ≈ {q:.0}, l·R ≈ {l:.1})")));

    // The spot's edge at 20°, as the diagram (drawn by the reference) prints it.
    let cone = std::fs::read_to_string(repo_path("docs/images/spot_cone.svg")).unwrap();
    let at_20 = cone
        .split("f_ang(20°) = ")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .expect("the diagram states f_ang at 20°");
    out.push(("docs/lights.md", format!("(at 20° it is {at_20})")));

    // The vectors diagram's angles, as it prints them ("Here (computed): … α = 20.0°, β = 10.0°.").
    let vectors = std::fs::read_to_string(repo_path("docs/images/vectors.svg")).unwrap();
    let computed = vectors
        .split("Here (computed): ")
        .nth(1)
        .expect("vectors.svg states the computed angles");
    let angle = |name: &str| {
        computed
            .split(&format!("{name} = "))
            .nth(1)
            .and_then(|rest| rest.split('°').next())
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or_else(|| panic!("vectors.svg states {name}"))
    };
    out.push((
        "docs/phong-model.md",
        format!(
            "α = ∠(R, V) = {:.0}° and β = ∠(N, H) = {:.0}°",
            angle("α"),
            angle("β")
        ),
    ));
    out
}

#[test]
fn every_caption_states_what_its_picture_shows() {
    let mut missing = Vec::new();
    for (page_name, sentence) in captions() {
        println!("{page_name}: {sentence}");
        if !page(page_name).contains(&sentence.split_whitespace().collect::<Vec<_>>().join(" ")) {
            missing.push(format!("{page_name} should say, verbatim: {sentence}"));
        }
    }
    assert!(missing.is_empty(), "{}", missing.join("\n"));
}

/// The figures' materials keep the notes' tip k_a + k_d + k_s ≤ 1 (so does the example scene
/// `scenes/sphere.toml`: `tests/docs.rs` checks every scene).
#[test]
fn the_parameter_figures_keep_the_tips() {
    for scene in ["scenes/materials.toml", "scenes/gallery/presets.toml"] {
        let scene = Scene::load(repo_path(scene)).unwrap();
        assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    }
}
