//! The graded exercises beyond Phong and Gouraud (`vkshade grade --exercise NAME`): each one's
//! solution passes, its template and every shader of its wrong-shader corpus fail the scenes built
//! to catch them; the references agree with vkshade's own shading where they must; and an
//! instructor's folder of scenes with a reference solution grades against that reference.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::{
    max_channel_difference, render_float_all_effects, render_float_with, repo_path, vkshade,
};
use vkshade::grade::exercise::Builtin;
use vkshade::render::{RenderOptions, TargetFormat};
use vkshade::scene::Scene;
use vkshade::shading::ShadingMethod;

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn student(relative: &str) -> PathBuf {
    repo_path(&format!("tests/data/student/{relative}"))
}

/// `vkshade grade --exercise EXERCISE --frag FILE --out DIR/out` plus `extra`.
fn grade(dir: &Path, exercise: &str, frag: &Path, extra: &[&str]) -> Output {
    vkshade()
        .arg("grade")
        .args(["--exercise", exercise, "--frag"])
        .arg(frag)
        .arg("--out")
        .arg(dir.join("out"))
        .args(extra)
        .output()
        .unwrap()
}

/// The scenes that failed, in the order printed.
fn failed(stdout: &str) -> Vec<String> {
    stdout
        .lines()
        .filter_map(|l| l.strip_prefix("FAIL "))
        .filter_map(|l| l.split(':').next())
        .map(str::to_string)
        .collect()
}

/// An exercise: its name, its folder of wrong shaders (and solution) under tests/data/student/,
/// its template, its scenes, and each wrong shader with exactly the scenes it fails.
struct Corpus {
    exercise: &'static str,
    folder: &'static str,
    template: &'static str,
    scenes: &'static [&'static str],
    wrong: &'static [(&'static str, &'static [&'static str])],
}

const CORPORA: &[Corpus] = &[
    Corpus {
        exercise: "flat",
        folder: "flat",
        template: "docs/templates/flat.frag",
        scenes: &["faceted", "point_light", "stretched"],
        wrong: &[
            ("smooth_normal", &["faceted", "point_light", "stretched"]),
            (
                "away_from_the_eye",
                &["faceted", "point_light", "stretched"],
            ),
            ("not_normalized", &["faceted", "point_light", "stretched"]),
            (
                "through_the_normal_matrix",
                &["faceted", "point_light", "stretched"],
            ),
            ("window_space", &["faceted", "point_light", "stretched"]),
            (
                "normal_derivatives",
                &["faceted", "point_light", "stretched"],
            ),
        ],
    },
    Corpus {
        exercise: "two-sided",
        folder: "two_sided",
        template: "docs/templates/two_sided.frag",
        scenes: &["sheets", "one_sided"],
        wrong: &[
            ("no_flip", &["sheets", "one_sided"]),
            ("every_object", &["one_sided"]),
            ("front_faces_flipped", &["sheets", "one_sided"]),
            ("abs_n_dot_l", &["sheets", "one_sided"]),
            ("diffuse_only", &["sheets"]),
        ],
    },
    Corpus {
        exercise: "spot",
        folder: "spot",
        template: "docs/templates/spot.frag",
        scenes: &["soft_edge", "hard_edge", "narrow"],
        wrong: &[
            ("f_ang_one", &["soft_edge", "hard_edge", "narrow"]),
            ("smoothstep_edge", &["soft_edge", "narrow"]),
            ("no_exponent", &["soft_edge", "hard_edge", "narrow"]),
            ("no_cutoff", &["hard_edge"]),
            ("plus_l", &["soft_edge", "hard_edge", "narrow"]),
            ("edge_reversed", &["soft_edge", "narrow"]),
            ("angles_as_cosines", &["hard_edge"]),
        ],
    },
    Corpus {
        exercise: "toon",
        folder: "toon",
        template: "docs/templates/toon.frag",
        scenes: &["two_lights", "attenuated"],
        wrong: &[
            ("dark_tone_only", &["two_lights", "attenuated"]),
            ("rgb_average", &["two_lights", "attenuated"]),
            ("diffuse_step_first", &["two_lights", "attenuated"]),
            ("strongest_light", &["two_lights", "attenuated"]),
            ("no_attenuation", &["attenuated"]),
            ("thresholds_swapped", &["two_lights", "attenuated"]),
            ("unclamped_n_dot_l", &["two_lights", "attenuated"]),
            ("phong_colour", &["two_lights", "attenuated"]),
        ],
    },
];

/// Checks one exercise: the solution passes every scene, the template fails every scene, and
/// each wrong shader fails exactly its scenes (exit 1, a difference image for each).
fn check_corpus(corpus: &Corpus) {
    let dir = tempfile::tempdir().unwrap();
    let solution = student(&format!("{}/solution.frag", corpus.folder));
    let out = grade(dir.path(), corpus.exercise, &solution, &[]);
    let stdout = text(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}: {stdout}{}",
        corpus.exercise,
        text(&out.stderr)
    );
    for scene in corpus.scenes {
        assert!(stdout.contains(&format!("PASS {scene}: ")), "{stdout}");
    }
    assert!(
        stdout.contains(&format!("all {} scenes pass", corpus.scenes.len())),
        "{stdout}"
    );

    let out = grade(
        dir.path(),
        corpus.exercise,
        &repo_path(corpus.template),
        &[],
    );
    let stdout = text(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(1),
        "the template must fail: {stdout}"
    );
    assert_eq!(failed(&stdout), corpus.scenes, "the template: {stdout}");
    // The template is a known mistake: every failing scene names it (with any other that renders
    // alike in that scene).
    let hints: Vec<&str> = stdout
        .lines()
        .filter_map(|l| l.trim().strip_prefix("likely: "))
        .collect();
    assert_eq!(hints.len(), corpus.scenes.len(), "the template: {stdout}");
    assert!(
        hints.iter().all(|h| h.contains("as the template has it")
            || h.contains("(the template)")
            || h.contains("no flip:")
            || h.contains("f_ang left at 1")),
        "the template: {stdout}"
    );

    let mistakes = repo_path(&format!("scenes/grade/{}/mistakes", corpus.folder));
    let mut wrong_files: Vec<String> = std::fs::read_dir(&mistakes)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    wrong_files.sort();
    let mut listed: Vec<String> = corpus
        .wrong
        .iter()
        .map(|(n, _)| format!("{n}.frag"))
        .collect();
    listed.sort();
    assert_eq!(
        wrong_files, listed,
        "every wrong shader of the folder is checked"
    );

    for (name, scenes) in corpus.wrong {
        let file = mistakes.join(format!("{name}.frag"));
        let source = std::fs::read_to_string(&file).unwrap();
        let what = source
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("// WRONG: "))
            .unwrap_or_else(|| panic!("{name}: its first line says what is wrong"));
        let out = grade(dir.path(), corpus.exercise, &file, &[]);
        let stdout = text(&out.stdout);
        assert_eq!(
            out.status.code(),
            Some(1),
            "{name} must fail: {stdout}{}",
            text(&out.stderr)
        );
        assert_eq!(failed(&stdout), *scenes, "{name}: {stdout}");
        for scene in *scenes {
            let heatmap = dir
                .path()
                .join("out")
                .join(format!("{scene}-difference.png"));
            assert!(heatmap.exists(), "{name}: {}", heatmap.display());
        }
        // Each failing scene names the known mistakes that render as this shader does: itself
        // among them (two mistakes that both leave a face dark render the same image).
        let hints: Vec<&str> = stdout
            .lines()
            .filter_map(|l| l.trim().strip_prefix("likely: "))
            .collect();
        assert_eq!(hints.len(), scenes.len(), "{name}: {stdout}");
        for hint in hints {
            assert!(
                hint.starts_with("yours renders as ") && hint.contains(what.trim_end_matches('.')),
                "{name}: {hint}"
            );
        }
    }
}

#[test]
fn the_flat_exercise_passes_its_solution_and_fails_each_wrong_shader() {
    check_corpus(&CORPORA[0]);
}

#[test]
fn the_two_sided_exercise_passes_its_solution_and_fails_each_wrong_shader() {
    check_corpus(&CORPORA[1]);
}

#[test]
fn the_spot_exercise_passes_its_solution_and_fails_each_wrong_shader() {
    check_corpus(&CORPORA[2]);
}

#[test]
fn the_toon_exercise_passes_its_solution_and_fails_each_wrong_shader() {
    check_corpus(&CORPORA[3]);
}

/// The built-in exercise's reference stages (a reference solution) rendered on `scene`.
fn reference_render(exercise: &str, scene: &Scene) -> vkshade::image::FloatImage {
    let loaded = Builtin::named(exercise).unwrap().load().unwrap();
    let stages = loaded.reference.expect("a reference solution");
    let mut forced = scene.clone();
    forced.override_with(Some(ShadingMethod::Phong), None, None);
    render_float_with(
        &forced,
        RenderOptions::new(TargetFormat::Float32)
            .with_all_effects(true)
            .with_user_stages(Some(stages)),
    )
}

/// The flat exercise's face normal (from dFdx/dFdy in the fragment stage) is vkshade's face
/// normal (the CPU's cross product of the triangle's edges): with no highlight and a directional
/// light, where nothing changes across a face but the normal could, the reference and vkshade's
/// flat shading (lit once per triangle at its centroid) agree.
#[test]
fn the_flat_reference_is_vkshades_flat_shading_where_lighting_is_constant_per_face() {
    let mut scene = Scene::load(repo_path("scenes/grade/flat/faceted.toml")).unwrap();
    for object in &mut scene.objects {
        object.material.ks = glam::DVec3::ZERO;
    }
    let reference = reference_render("flat", &scene);
    let mut flat = scene.clone();
    flat.override_with(Some(ShadingMethod::Flat), None, None);
    let vkshade_flat = render_float_all_effects(&flat);
    let worst = max_channel_difference(&reference, &vkshade_flat);
    // Measured on lavapipe: 6.7e-6 (float rounding); a normal off by a degree costs ~1e-2.
    assert!(
        worst <= 1e-4,
        "the face normals differ: max |Δ| {worst:.2e}"
    );
    // … and the scene shows faces: more than a handful of distinct shades on the objects.
    let mut shades: Vec<u32> = reference.pixels.iter().map(|p| p[0].to_bits()).collect();
    shades.sort_unstable();
    shades.dedup();
    assert!(shades.len() > 20, "{} shades", shades.len());
}

/// The toon exercise's reference is vkshade's toon.frag in the phong pipeline: the same image as
/// vkshade's toon shading (no outline in the grading scenes).
#[test]
fn the_toon_reference_is_vkshades_toon_shading() {
    for name in ["two_lights", "attenuated"] {
        let scene = Scene::load(repo_path(&format!("scenes/grade/toon/{name}.toml"))).unwrap();
        let reference = reference_render("toon", &scene);
        let mut toon = scene.clone();
        toon.override_with(Some(ShadingMethod::Toon), None, None);
        let vkshade_toon = render_float_all_effects(&toon);
        let worst = max_channel_difference(&reference, &vkshade_toon);
        assert!(worst <= 1e-6, "{name}: max |Δ| {worst:.2e}");
    }
}

/// An instructor's folder: its scenes, and its reference.frag as what the students' stages are
/// compared with. The folder here is the toon exercise's scenes with the toon solution as the
/// course's reference: the solution passes, a Phong shader fails; without reference.frag the same
/// Phong shader passes (vkshade's Phong reference); a reference that does not compile is an error
/// naming it.
#[test]
fn an_instructors_folder_grades_against_its_own_reference_solution() {
    let dir = tempfile::tempdir().unwrap();
    let course = dir.path().join("course");
    std::fs::create_dir(&course).unwrap();
    for name in ["two_lights", "attenuated"] {
        std::fs::copy(
            repo_path(&format!("scenes/grade/toon/{name}.toml")),
            course.join(format!("{name}.toml")),
        )
        .unwrap();
    }
    let run = |frag: &Path| {
        vkshade()
            .args(["grade", "--scenes"])
            .arg(&course)
            .arg("--frag")
            .arg(frag)
            .arg("--out")
            .arg(dir.path().join("out"))
            .output()
            .unwrap()
    };
    let phong = student("correct.frag");
    let out = run(&phong);
    assert_eq!(
        out.status.code(),
        Some(0),
        "no reference.frag: vkshade's Phong: {}",
        text(&out.stdout)
    );

    std::fs::copy(student("toon/solution.frag"), course.join("reference.frag")).unwrap();
    let out = run(&student("toon/solution.frag"));
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    assert!(
        stdout.contains("Grading against the reference solution reference.frag"),
        "{stdout}"
    );
    assert!(stdout.contains("all 2 scenes pass"), "{stdout}");
    let out = run(&phong);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert_eq!(failed(&stdout), ["attenuated", "two_lights"], "{stdout}");
    assert!(!stdout.contains("likely:"), "{stdout}");
    // The folder's known mistakes name a failure that renders alike.
    std::fs::create_dir(course.join("mistakes")).unwrap();
    std::fs::copy(
        repo_path("scenes/grade/toon/mistakes/rgb_average.frag"),
        course.join("mistakes/rgb.frag"),
    )
    .unwrap();
    let out = run(&repo_path("scenes/grade/toon/mistakes/rgb_average.frag"));
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert_eq!(
        stdout.matches("likely: yours renders as a known mistake does: the light's amount as the mean of its RGB").count(),
        2,
        "{stdout}"
    );

    std::fs::write(
        course.join("reference.frag"),
        "#include \"interface.glsl\"\nvoid main() {\n",
    )
    .unwrap();
    let out = run(&phong);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("reference.frag:"), "{stderr}");
    assert!(
        stderr
            .lines()
            .last()
            .unwrap()
            .contains("the reference solution did not compile"),
        "{stderr}"
    );
    assert!(!text(&out.stdout).contains("PASS"));

    // A class is graded against vkshade's stages only: with a reference in the folder, an error.
    let alice = dir.path().join("class").join("alice");
    std::fs::create_dir_all(&alice).unwrap();
    std::fs::copy(&phong, alice.join("shader.frag")).unwrap();
    let out = vkshade()
        .args(["grade", "--submissions"])
        .arg(dir.path().join("class"))
        .arg("--scenes")
        .arg(&course)
        .arg("--out")
        .arg(dir.path().join("grades"))
        .output()
        .unwrap();
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("reference.frag: --submissions grades against vkshade's own stages"),
        "{stderr}"
    );
    assert!(!dir.path().join("grades").exists());
}

/// `--exercise` names the stage it grades: another stage is a usage error (exit 2) naming the
/// template; an unknown exercise lists the known ones.
#[test]
fn an_exercise_graded_with_the_wrong_stage_is_a_usage_error() {
    let out = vkshade()
        .args(["grade", "--exercise", "flat", "--vert"])
        .arg(student("gouraud/correct.vert"))
        .output()
        .unwrap();
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("the flat exercise grades your fragment stage alone"),
        "{stderr}"
    );
    assert!(stderr.contains("docs/templates/flat.frag"), "{stderr}");
    let out = vkshade()
        .args(["grade", "--exercise", "shadows", "--frag"])
        .arg(student("correct.frag"))
        .output()
        .unwrap();
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("flat") && stderr.contains("toon"),
        "{stderr}"
    );
}

/// `--exercise phong` and `--exercise gouraud` are what `grade` does without it.
#[test]
fn the_phong_and_gouraud_exercises_are_the_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let out = grade(dir.path(), "phong", &student("correct.frag"), &[]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    assert!(
        stdout.contains("Grading against fragment_lit.frag")
            && stdout.contains("all 7 scenes pass"),
        "{stdout}"
    );
    let out = vkshade()
        .args(["grade", "--exercise", "gouraud", "--vert"])
        .arg(student("gouraud/correct.vert"))
        .output()
        .unwrap();
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    assert!(
        stdout.contains("Grading against vertex_lit.vert") && stdout.contains("all 7 scenes pass"),
        "{stdout}"
    );
}

/// The vertex-normals exercise (`grade --normals OBJ`, no device): the solution passes; each
/// wrong OBJ fails with the hint that names its mistake; the template, with no normals yet, is an
/// error naming the file.
#[test]
fn the_vertex_normals_exercise_names_each_mistake() {
    let run = |file: &Path, extra: &[&str]| {
        vkshade()
            .args(["grade", "--normals"])
            .arg(file)
            .args(extra)
            .output()
            .unwrap()
    };
    let out = run(&student("normals/solution.obj"), &[]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("PASS: all 8 vertex normals"), "{stdout}");
    let cases = [
        ("area_weighted", "yours are area-weighted"),
        ("angle_weighted", "yours are angle-weighted"),
        ("inward", "yours point inward"),
        (
            "not_normalized",
            "every direction is right but |N| runs from",
        ),
        ("seam_not_welded", "vertices at the same position"),
        ("one_face", "each of yours is the normal of one face"),
    ];
    let mut files: Vec<String> = std::fs::read_dir(student("normals"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "solution.obj")
        .collect();
    files.sort();
    let mut listed: Vec<String> = cases.iter().map(|(n, _)| format!("{n}.obj")).collect();
    listed.sort();
    assert_eq!(files, listed, "every wrong OBJ of the folder is checked");
    for (name, says) in cases {
        let out = run(&student(&format!("normals/{name}.obj")), &[]);
        let stdout = text(&out.stdout);
        assert_eq!(out.status.code(), Some(1), "{name}: {stdout}");
        assert!(stdout.contains("FAIL: "), "{name}: {stdout}");
        let likely = stdout
            .lines()
            .find_map(|l| l.trim().strip_prefix("likely: "))
            .unwrap_or_default();
        assert!(likely.starts_with(says), "{name}: {stdout}");
        // No other known mistake is named.
        for (other, phrase) in cases {
            assert!(
                other == name || !likely.contains(phrase),
                "{name}: {likely}"
            );
        }
    }
    let out = run(&student("normals/inward.obj"), &["--json"]);
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["passed"], false);
    assert_eq!(report["wrong"], 8);
    assert!(report["worst"]["angle_deg"].as_f64().unwrap() > 179.0);

    // Normals that follow no known mistake: the hint says so.
    let dir = tempfile::tempdir().unwrap();
    let solution = std::fs::read_to_string(student("normals/solution.obj")).unwrap();
    let arbitrary: String = solution
        .lines()
        .map(|l| if l.starts_with("vn ") { "vn 0 0 1" } else { l })
        .map(|l| format!("{l}\n"))
        .collect();
    let file = dir.path().join("arbitrary.obj");
    std::fs::write(&file, arbitrary).unwrap();
    let stdout = text(&run(&file, &[]).stdout);
    assert!(stdout.contains("likely: no known pattern"), "{stdout}");

    let out = run(&repo_path("docs/templates/vertex_normals.obj"), &[]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(
            "vertex_normals.obj: unnamed_object: not every corner of a face has a normal"
        ),
        "{stderr}"
    );
}

/// The text between the first `(` and `)` after `[…]`, for each Markdown link of `cell`.
fn link_targets(cell: &str) -> Vec<String> {
    cell.match_indices("](")
        .filter_map(|(i, _)| {
            let rest = &cell[i + 2..];
            rest.find(')').map(|end| rest[..end].to_string())
        })
        .collect()
}

/// The `code` spans of `cell`.
fn code_spans(cell: &str) -> Vec<String> {
    cell.split('`')
        .enumerate()
        .filter(|(i, _)| i % 2 == 1)
        .map(|(_, s)| s.to_string())
        .collect()
}

/// docs/README.md's coverage table: every topic with an explanation, a figure, a line of code
/// and a graded exercise; every link exists, every quoted line is in its file, every exercise
/// and scene named exists, and every topic page appears.
#[test]
fn the_coverage_table_has_no_empty_cell() {
    let readme = std::fs::read_to_string(repo_path("docs/README.md")).unwrap();
    let section = readme
        .split("\n## Coverage")
        .nth(1)
        .expect("docs/README.md has a Coverage section");
    let section = section.split("\n## ").next().unwrap();
    let rows: Vec<Vec<String>> = section
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| topic |"))
        .map(|l| {
            l.trim_matches('|')
                .split(" | ")
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect();
    assert!(rows.len() >= 10, "{} rows", rows.len());
    let mut names: Vec<String> = Vec::new();
    for exercise in vkshade::grade::exercise::BUILTIN {
        names.push(exercise.name.to_string());
        for scene in exercise.load().unwrap().scenes {
            names.push(scene.name);
        }
    }
    let commands = ["grade --normals OBJ", "vkshade check SCENE"];
    let docs = repo_path("docs");
    let mut pages = std::collections::BTreeSet::new();
    for row in &rows {
        assert_eq!(row.len(), 5, "five cells: {row:?}");
        assert!(row.iter().all(|c| !c.is_empty()), "an empty cell: {row:?}");
        let [topic, explanation, figure, code, graded] = [0, 1, 2, 3, 4].map(|k| &row[k]);
        for cell in [explanation, figure, code] {
            let targets = link_targets(cell);
            assert!(!targets.is_empty(), "{topic}: no link in {cell}");
            for target in targets {
                assert!(
                    docs.join(&target).exists(),
                    "{topic}: {target} does not exist"
                );
            }
        }
        pages.insert(link_targets(explanation)[0].clone());
        assert!(
            link_targets(figure)[0].starts_with("images/"),
            "{topic}: {figure}"
        );
        let file = std::fs::read_to_string(docs.join(&link_targets(code)[0])).unwrap();
        let quoted = code_spans(code.split_once(": ").map_or("", |(_, q)| q));
        assert_eq!(quoted.len(), 1, "{topic}: one quoted line in {code}");
        assert!(
            file.lines().any(|l| l.trim() == quoted[0]),
            "{topic}: {:?} is not a line of {}",
            quoted[0],
            link_targets(code)[0]
        );
        let spans = code_spans(graded);
        assert!(
            spans.iter().any(|s| commands.contains(&s.as_str())
                || vkshade::grade::exercise::Builtin::named(s).is_some()),
            "{topic}: no exercise in {graded}"
        );
        for span in spans {
            assert!(
                commands.contains(&span.as_str()) || names.contains(&span),
                "{topic}: {span} is no exercise or grading scene"
            );
        }
    }
    for page in [
        "phong-model.md",
        "lights.md",
        "specular.md",
        "parameters.md",
        "triangle-normals.md",
        "flat-vs-smooth.md",
        "vertex-normals.md",
        "gouraud-vs-phong.md",
        "comparison.md",
        "toon.md",
    ] {
        assert!(pages.contains(page), "{page} has no row");
    }
}

/// A known mistake is recognised by its image, not its text: the flat reference with its cross
/// product written the other way round (not the corpus' wording) gets the known mistake's hint.
#[test]
fn a_mistake_written_another_way_is_recognised_by_its_image() {
    let dir = tempfile::tempdir().unwrap();
    let reference = std::fs::read_to_string(repo_path("scenes/grade/flat/reference.frag")).unwrap();
    let swapped = reference.replace(
        "normalize(cross(dFdy(v_position), dFdx(v_position)))",
        "normalize(cross(dFdx(v_position), dFdy(v_position)))",
    );
    assert_ne!(swapped, reference);
    let file = dir.path().join("mine.frag");
    std::fs::write(&file, swapped).unwrap();
    let out = grade(dir.path(), "flat", &file, &[]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    let hints: Vec<&str> = stdout
        .lines()
        .filter_map(|l| l.trim().strip_prefix("likely: "))
        .collect();
    assert_eq!(hints.len(), 3, "{stdout}");
    assert!(
        hints
            .iter()
            .all(|h| h.contains("the normal points away from the eye")),
        "{stdout}"
    );
}
