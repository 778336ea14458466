//! Property-based fuzzing (`cargo fuzz` needs nightly; this runs on stable and in CI):
//! - the scene parser: random text, TOML-shaped token soup, and random mutations of the real
//!   scenes in `scenes/`. `Scene::from_toml` must never panic, its errors must be one line naming
//!   the file, and a scene it accepts must pass `Scene::validate` with every number finite in f32;
//! - the MTL parser (`vkshade::mesh::parse_mtl`): random bytes, MTL token soup and mutations of
//!   the real MTL files in `tests/data/`; an accepted material holds only values the scene format
//!   accepts, an error is one line naming the MTL file;
//! - include resolution of students' shaders: random `#include` names (climbing out with `..`,
//!   absolute, through a link out, a FIFO, NUL bytes, control characters) in a shader and in the
//!   files it includes; compiling never panics or blocks, never reads the file outside the
//!   shader's folder (its marker never shows in a message), and every message line is free of
//!   control characters.
//!
//! The OBJ parser has the same kind of harness in `src/mesh/obj.rs`.
//!
//! CI runs few cases; `PROPTEST_CASES=20000 cargo test --release --test fuzz` is a real run.

mod common;

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use vkshade::scene::{Scene, limits};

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
                for c in light.intensity.to_array() {
                    prop_assert!(limits::colour(c).is_ok(), "{c}");
                }
            }
            prop_assert!(scene.validate().is_ok(), "{:?}", scene.validate());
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
        "1e39",
        "1e-39",
        "1e30",
        "1e300",
        "[0, 0, 0, 1]",
        "[0, 0, \"x\", 4]",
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

/// The real MTL files, with their paths.
fn real_mtls() -> &'static [(PathBuf, Vec<u8>)] {
    static MTLS: std::sync::OnceLock<Vec<(PathBuf, Vec<u8>)>> = std::sync::OnceLock::new();
    MTLS.get_or_init(|| {
        let mut out = Vec::new();
        for entry in std::fs::read_dir(common::repo_path("tests/data")).unwrap() {
            for file in std::fs::read_dir(entry.unwrap().path())
                .into_iter()
                .flatten()
            {
                let path = file.unwrap().path();
                if path.extension().is_some_and(|e| e == "mtl") {
                    let bytes = std::fs::read(&path).unwrap();
                    out.push((path, bytes));
                }
            }
        }
        out.sort();
        assert!(out.len() >= 5, "{} MTL files", out.len());
        out
    })
}

/// An MTL parses to materials whose every value the scene format accepts, or fails with one
/// line naming the file and line; warnings are one line each.
fn check_mtl(bytes: &[u8], file: &Path) -> Result<(), TestCaseError> {
    let mut warnings = Vec::new();
    match vkshade::mesh::parse_mtl(std::io::Cursor::new(bytes), file, &mut warnings) {
        Ok(materials) => {
            for m in materials {
                let colours = [m.ka, m.kd, m.ks, m.emission.unwrap_or_default()];
                for c in colours.iter().flatten() {
                    prop_assert!(limits::colour(*c).is_ok(), "{}: {c}", m.name);
                }
                if let Some(n) = m.shininess {
                    prop_assert!(limits::non_negative(n).is_ok(), "{n}");
                }
                prop_assert!(m.illum.is_none_or(|i| i <= 10));
                // What the scene makes of it is valid too.
                let material = vkshade::scene::material_from_mtl(&m);
                prop_assert!(material.shininess >= 0.0 && material.kd.is_finite());
            }
        }
        Err(e) => {
            let e = e.to_string();
            prop_assert!(!e.contains('\n'), "two lines: {e:?}");
            let name = file.file_name().unwrap().to_string_lossy();
            prop_assert!(e.contains(&format!("{name}:")), "no file and line: {e:?}");
        }
    }
    for w in &warnings {
        prop_assert!(!w.contains('\n'), "a warning of two lines: {w:?}");
    }
    Ok(())
}

/// Pieces of MTL files.
fn mtl_token() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![
        "newmtl",
        "Ka",
        "Kd",
        "Ks",
        "Ke",
        "Ns",
        "Ni",
        "d",
        "Tr",
        "illum",
        "map_Kd",
        "spectral",
        "xyz",
        "#",
        " ",
        "\t",
        "\n",
        "\r\n",
        "0",
        "1",
        "-1",
        "0.5",
        "1e30",
        "1e31",
        "1e39",
        "1e-39",
        "1.2e-38",
        "-0",
        "nan",
        "NaN",
        "inf",
        "-inf",
        "infinity",
        "255",
        "256",
        "10",
        "11",
        "x",
        "1 0 0",
        "1 0 0 1",
        "é",
        "\u{feff}",
        "\u{1b}[2J",
        "\u{0}",
        "\u{202e}",
    ])
}

/// A fixed folder for the include fuzzer: the student's folder with nested files, a link and a
/// FIFO, and beside it a file whose content must never show.
struct IncludeTree {
    _dir: tempfile::TempDir,
    student: PathBuf,
}

const SECRET: &str = "SECRET_MARKER_LINE outside the shader's folder";

fn include_tree() -> &'static IncludeTree {
    static TREE: std::sync::OnceLock<IncludeTree> = std::sync::OnceLock::new();
    TREE.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("secret.glsl"), format!("{SECRET}\n")).unwrap();
        let student = dir.path().join("student");
        std::fs::create_dir_all(student.join("sub/deeper")).unwrap();
        std::fs::write(
            student.join("ok.glsl"),
            "vec3 ok_helper() { return vec3(1.0); }\n",
        )
        .unwrap();
        std::fs::write(
            student.join("sub/up.glsl"),
            "#include \"../../secret.glsl\"\n",
        )
        .unwrap();
        std::fs::write(student.join("sub/ok.glsl"), "#include \"../ok.glsl\"\n").unwrap();
        std::fs::write(
            student.join("sub/deeper/loop.glsl"),
            "#include \"../../sub/deeper/loop.glsl\"\n#include \"../up.glsl\"\n",
        )
        .unwrap();
        std::fs::write(student.join("junk.glsl"), "not glsl at all \u{1b}[2J\n").unwrap();
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(dir.path().join("secret.glsl"), student.join("link.glsl"))
                .unwrap();
            std::os::unix::fs::symlink(dir.path(), student.join("parent")).unwrap();
            let fifo = student.join("fifo.glsl");
            let c = std::ffi::CString::new(fifo.as_os_str().as_encoded_bytes()).unwrap();
            // SAFETY: a valid NUL-terminated path.
            assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        }
        IncludeTree { _dir: dir, student }
    })
}

/// Include names: pieces joined into paths.
fn include_name() -> impl Strategy<Value = String> {
    let piece = prop::sample::select(vec![
        "..",
        ".",
        "",
        "sub",
        "deeper",
        "ok.glsl",
        "up.glsl",
        "loop.glsl",
        "junk.glsl",
        "secret.glsl",
        "link.glsl",
        "fifo.glsl",
        "parent",
        "student",
        "interface.glsl",
        "lighting.glsl",
        "/",
        "/etc/passwd",
        "/dev/zero",
        "\u{0}",
        "\u{1b}[2J",
        "\n",
        "é",
        "~",
    ]);
    prop::collection::vec(piece, 1..6).prop_map(|p| p.join("/"))
}

/// Compiles a shader that includes each of `names`; checks what the include rules promise.
fn check_includes(names: &[String], case: u64) -> Result<(), TestCaseError> {
    let tree = include_tree();
    let mut source = String::new();
    for name in names {
        source.push_str(&format!("#include \"{name}\"\n"));
    }
    source.push_str(
        "layout(location = 0) out vec4 out_color;\nvoid main() { out_color = vec4(1.0); }\n",
    );
    let frag = tree.student.join(format!("fuzz{case}.frag"));
    std::fs::write(&frag, &source).unwrap();
    let result = vkshade::shader_compiler::compile_with(
        &frag,
        naga::ShaderStage::Fragment,
        &[],
        vkshade::user_shader::BUILTIN_SOURCES,
    );
    let _ = std::fs::remove_file(&frag);
    if let Err(message) = result {
        prop_assert!(!message.contains("SECRET_MARKER"), "leaked: {message}");
        for line in message.lines() {
            prop_assert!(
                !line.chars().any(vkshade::escape::is_unsafe),
                "a control character: {line:?}"
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    #[test]
    fn mtl_random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        check_mtl(&bytes, Path::new("random.mtl"))?;
    }

    #[test]
    fn mtl_token_soup_never_panics(tokens in prop::collection::vec(mtl_token(), 0..60)) {
        check_mtl(tokens.join(" ").as_bytes(), Path::new("soup.mtl"))?;
    }

    #[test]
    fn mutated_real_mtls_never_panic(
        which in any::<prop::sample::Index>(),
        edits in prop::collection::vec((any::<prop::sample::Index>(), mtl_token(), 0..3u8), 1..6),
    ) {
        let mtls = real_mtls();
        let (path, bytes) = &mtls[which.index(mtls.len())];
        let mut bytes = bytes.clone();
        for (at, piece, op) in edits {
            let i = at.index(bytes.len() + 1);
            match op {
                0 => { bytes.splice(i..i, piece.bytes()); }
                1 => {
                    let end = (i + piece.len()).min(bytes.len());
                    bytes.splice(i..end, piece.bytes());
                }
                _ => {
                    let end = (i + 8).min(bytes.len());
                    bytes.drain(i..end);
                }
            }
        }
        check_mtl(&bytes, path)?;
    }

    #[test]
    fn includes_never_leave_the_folder_or_leak(
        names in prop::collection::vec(include_name(), 1..4),
        case in any::<u64>(),
    ) {
        check_includes(&names, case)?;
    }
}

#[test]
fn every_real_mtl_parses_unmutated() {
    for (path, bytes) in real_mtls() {
        let mut warnings = Vec::new();
        if let Err(e) = vkshade::mesh::parse_mtl(std::io::Cursor::new(bytes), path, &mut warnings) {
            panic!("{e}");
        }
    }
}

/// The include fuzzer's folder is what it means to be: the inside files compile, the secret is
/// reachable only by leaving.
#[test]
fn the_include_fuzzers_folder_works() {
    let tree = include_tree();
    let ok = check_includes(&["sub/ok.glsl".to_string()], 1);
    assert!(ok.is_ok());
    let frag = tree.student.join("plain.frag");
    std::fs::write(
        &frag,
        "#include \"sub/ok.glsl\"\nlayout(location = 0) out vec4 out_color;\n\
         void main() { out_color = vec4(ok_helper(), 1.0); }\n",
    )
    .unwrap();
    let compiled = vkshade::shader_compiler::compile_with(
        &frag,
        naga::ShaderStage::Fragment,
        &[],
        vkshade::user_shader::BUILTIN_SOURCES,
    );
    assert!(compiled.is_ok(), "{:?}", compiled.err());
    std::fs::write(&frag, "#include \"parent/secret.glsl\"\nvoid main() {}\n").unwrap();
    let refused =
        vkshade::shader_compiler::compile_with(&frag, naga::ShaderStage::Fragment, &[], &[]);
    let message = refused.err().unwrap_or_default();
    assert!(
        message.contains("leads out of the shader's folder"),
        "{message}"
    );
    assert!(!message.contains("SECRET_MARKER"), "{message}");
}
