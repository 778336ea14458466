//! The messages a student's broken shader gets: every shader of `tests/data/student/broken/`
//! (the classic syntax, type, interface and include mistakes) is compiled and checked against the
//! interface as `vkshade render --frag/--vert` and `vkshade grade` do, and its message must be
//! exactly `NAME.EXT.expected` (paths shown relative to that folder). No device is needed.
//!
//! `VKSHADE_BLESS=1 cargo test --test student_messages` rewrites the expectations (read them
//! before committing: each is what a student will see).
//!
//! Which pipeline a shader is put into: a line `// pipeline: phong|gouraud`, else Phong for a
//! fragment stage and Gouraud for a vertex stage alone, as on the command line.

mod common;

use std::path::{Path, PathBuf};

use common::repo_path;
use vkshade::gpu::shaders::ShaderStage;
use vkshade::shading::ShadingMethod;
use vkshade::user_shader::{StageOverrides, UserShader};

const DIR: &str = "tests/data/student/broken";

/// The broken shaders, sorted.
fn cases() -> Vec<PathBuf> {
    let mut cases: Vec<PathBuf> = std::fs::read_dir(repo_path(DIR))
        .expect("the corpus folder")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "frag" || e == "vert"))
        .collect();
    cases.sort();
    cases
}

/// What vkshade says about the shader at `path` (relative to the root): the compiler's message,
/// else the interface check's, else `accepted`.
fn message_for(path: &Path) -> String {
    let text = std::fs::read_to_string(path).expect("read the shader");
    let fragment = path.extension().is_some_and(|e| e == "frag");
    let method = match text
        .lines()
        .find_map(|l| l.trim().strip_prefix("// pipeline:"))
        .map(str::trim)
    {
        Some("gouraud") => ShadingMethod::Gouraud,
        Some("phong") => ShadingMethod::Phong,
        Some(other) => panic!("{}: unknown pipeline {other}", path.display()),
        None if fragment => ShadingMethod::Phong,
        None => ShadingMethod::Gouraud,
    };
    let stage = if fragment {
        ShaderStage::Fragment
    } else {
        ShaderStage::Vertex
    };
    let message = match UserShader::compile(path, stage) {
        Err(e) => e.to_string(),
        Ok(shader) => {
            let (vertex, fragment) = if fragment {
                (None, Some(&shader))
            } else {
                (Some(&shader), None)
            };
            match StageOverrides::new(method, vertex, fragment) {
                Err(e) => e.to_string(),
                Ok(_) => "accepted".to_string(),
            }
        }
    };
    message.replace(&format!("{DIR}/"), "")
}

#[test]
fn every_broken_shader_gets_its_message() {
    // Paths in messages are as given: relative to the root, as a student in a checkout types them.
    std::env::set_current_dir(repo_path("")).expect("the repository root");
    let cases = cases();
    let mut problems = Vec::new();
    for path in &cases {
        let relative = Path::new(DIR).join(path.file_name().expect("a file name"));
        let actual = message_for(&relative);
        let expected_path = path.with_extension(format!(
            "{}.expected",
            path.extension().unwrap().to_string_lossy()
        ));
        let name = relative.display();
        if std::env::var_os("VKSHADE_BLESS").is_some() {
            std::fs::write(&expected_path, format!("{actual}\n")).expect("write the expectation");
            continue;
        }
        match std::fs::read_to_string(&expected_path) {
            Ok(expected) if expected.trim_end() == actual.trim_end() => {}
            Ok(expected) => problems.push(format!(
                "{name}:\n  expected:\n{}\n  actual:\n{actual}",
                expected.trim_end()
            )),
            Err(_) => problems.push(format!(
                "{name}: no {} (actual message:\n{actual})",
                expected_path.display()
            )),
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n\n"));
    assert!(cases.len() >= 12, "only {} broken shaders", cases.len());
}

/// The words of naga's own messages that a student cannot read: none is left in any message.
#[test]
fn no_message_speaks_nagas_language() {
    std::env::set_current_dir(repo_path("")).expect("the repository root");
    let internal = [
        "Expression [",
        "TypeName(",
        "Scalar {",
        "Vector {",
        "Handle",
        "Function [",
        "[0]",
        "Semicolon",
        "RightParen",
        "validation:",
    ];
    for path in cases() {
        let relative = Path::new(DIR).join(path.file_name().unwrap());
        let message = message_for(&relative);
        assert_ne!(message, "accepted", "{}", relative.display());
        for word in internal {
            assert!(
                !message.contains(word),
                "{}: {word:?} in {message}",
                relative.display()
            );
        }
        // A compiler message points at a line of the shader: `file:line:col: error: …`, the
        // source line and a caret; an interface message is one line naming the file.
        let first = message.lines().next().unwrap();
        assert!(first.contains(": error: "), "{first}");
    }
}

/// Each kind of mistake is in the corpus: syntax, types, the interface, includes.
#[test]
fn the_corpus_covers_each_kind_of_mistake() {
    let mut kinds = std::collections::BTreeMap::new();
    for path in cases() {
        let text = std::fs::read_to_string(&path).unwrap();
        let kind = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("// "))
            .and_then(|l| l.split(':').next())
            .unwrap_or_default()
            .to_string();
        *kinds.entry(kind).or_insert(0) += 1;
    }
    for kind in ["Syntax", "Types", "Interface", "Includes"] {
        assert!(
            kinds.get(kind).copied().unwrap_or(0) >= 3,
            "fewer than 3 {kind} mistakes: {kinds:?}"
        );
    }
}

/// Comments in any script after the code change nothing: the same first line (file, line,
/// column, message) for every broken shader, and no panic on the multi-byte characters.
#[test]
fn non_ascii_comments_change_no_message() {
    std::env::set_current_dir(repo_path("")).expect("the repository root");
    let dir = tempfile::tempdir().unwrap();
    for entry in std::fs::read_dir(repo_path(DIR)).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if name.ends_with(".expected") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let commented: String = text
            .lines()
            .map(|l| {
                let t = l.trim_start();
                if t.starts_with('#') || t.starts_with("//") || t.is_empty() {
                    format!("{l}\n")
                } else {
                    format!("{l} // é ü ✓ 日本\n")
                }
            })
            .collect();
        std::fs::write(dir.path().join(&name), commented).unwrap();
    }
    for path in cases() {
        let name = path.file_name().unwrap();
        let original = message_for(&Path::new(DIR).join(name));
        let commented =
            message_for(&dir.path().join(name)).replace(&format!("{}/", dir.path().display()), "");
        assert_eq!(
            original.lines().next(),
            commented.lines().next(),
            "{}",
            name.to_string_lossy()
        );
    }
}
