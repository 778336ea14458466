//! Property-based fuzzing of the scene parser (`cargo fuzz` needs nightly; this runs on stable
//! and in CI): random text, TOML-shaped token soup, and random mutations of the real scenes in
//! `scenes/`. `Scene::from_toml` must never panic, and its errors must be one line naming the
//! file. The OBJ parser has the same kind of harness in `src/mesh/obj.rs`.
//!
//! CI runs few cases; `PROPTEST_CASES=20000 cargo test --release --test fuzz` is a real run.

mod common;

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use vkshade::scene::Scene;

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(64)
}

/// The real scenes, with their paths (meshes load relative to them).
fn real_scenes() -> &'static [(PathBuf, String)] {
    static SCENES: std::sync::OnceLock<Vec<(PathBuf, String)>> = std::sync::OnceLock::new();
    SCENES.get_or_init(|| {
        let mut out = Vec::new();
        for dir in ["scenes", "scenes/grade"] {
            for entry in std::fs::read_dir(common::repo_path(dir)).unwrap() {
                let path = entry.unwrap().path();
                if path.extension().is_some_and(|e| e == "toml") {
                    let text = std::fs::read_to_string(&path).unwrap();
                    out.push((path, text));
                }
            }
        }
        out.sort();
        out
    })
}

/// Parses and checks the outcome: a scene that passed validation is sane, an error is one line
/// that names the file.
fn check(text: &str, file: &Path) -> Result<(), TestCaseError> {
    match Scene::from_toml(text, file) {
        Ok(scene) => {
            prop_assert!(scene.image.width >= 1 && scene.image.height >= 1);
            prop_assert!(scene.camera.near > 0.0 && scene.camera.far > scene.camera.near);
            prop_assert!(scene.camera.fov_y_deg.is_finite());
            for light in &scene.lights {
                prop_assert!(light.intensity.is_finite());
            }
        }
        Err(e) => {
            let message = e.to_string();
            prop_assert!(!message.contains('\n'), "two lines: {message:?}");
            let name = file.file_name().unwrap().to_string_lossy();
            prop_assert!(message.contains(name.as_ref()), "no file name: {message:?}");
        }
    }
    Ok(())
}

/// Pieces of scene files: keys, values (bad ones too) and table headers.
fn token() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![
        "[image]",
        "[camera]",
        "[ambient]",
        "[[lights]]",
        "[[objects]]",
        "[materials.m]",
        "width",
        "height",
        "msaa",
        "eye",
        "target",
        "up",
        "fov_y_deg",
        "near",
        "far",
        "kind",
        "position",
        "direction",
        "intensity",
        "attenuation",
        "cutoff_deg",
        "mesh",
        "material",
        "shading",
        "transform",
        "shininess",
        "kd",
        "ks",
        "ka",
        " = ",
        "\n",
        " ",
        "[",
        "]",
        "{",
        "}",
        ",",
        "\"",
        "'",
        "#",
        ".",
        "=",
        "0",
        "1",
        "-1",
        "3",
        "1e308",
        "-0.0",
        "nan",
        "inf",
        "-inf",
        "4294967296",
        "\"point\"",
        "\"spot\"",
        "\"phong\"",
        "\"m\"",
        "\"nope\"",
        "true",
        "[0, 0, 3]",
        "[1, 1]",
        "[nan, 0, 0]",
        "{ sphere = {} }",
        "{ obj = \"x.obj\" }",
        "{ cube = { size = -1 } }",
        "{ icosphere = { subdivisions = 99 } }",
        "\u{0}",
        "é",
    ])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    #[test]
    fn random_text_never_panics(text in ".{0,300}") {
        check(&text, Path::new("random.toml"))?;
    }

    #[test]
    fn token_soup_never_panics(tokens in prop::collection::vec(token(), 0..60)) {
        check(&tokens.concat(), Path::new("soup.toml"))?;
    }

    #[test]
    fn mutated_real_scenes_never_panic(
        which in any::<prop::sample::Index>(),
        edits in prop::collection::vec(
            (any::<prop::sample::Index>(), token(), 0..3u8), 1..6
        ),
    ) {
        let scenes = real_scenes();
        let (path, text) = &scenes[which.index(scenes.len())];
        let mut text = text.clone();
        for (at, piece, op) in edits {
            // Edit at a character boundary.
            let mut i = at.index(text.len() + 1);
            while !text.is_char_boundary(i) {
                i -= 1;
            }
            match op {
                0 => text.insert_str(i, piece),
                1 => {
                    let end = text[i..].char_indices().nth(piece.len()).map_or(text.len(), |(j, _)| i + j);
                    text.replace_range(i..end, piece);
                }
                _ => {
                    let end = text[i..].char_indices().nth(8).map_or(text.len(), |(j, _)| i + j);
                    text.replace_range(i..end, "");
                }
            }
        }
        check(&text, path)?;
    }
}

#[test]
fn every_real_scene_parses_unmutated() {
    for (path, text) in real_scenes() {
        if let Err(e) = Scene::from_toml(text, path) {
            panic!("{e}");
        }
    }
}
