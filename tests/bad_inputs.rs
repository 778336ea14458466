//! The bad-input corpus, `tests/bad/`: every `NAME.toml` there (scenes, some of them naming the
//! broken OBJ/MTL files of `tests/bad/meshes/`) must make `vkshade render` fail with exit code 1
//! and one line on stderr that contains every line of `NAME.expected` (a line `args: …` gives
//! extra command-line arguments instead), without a panic, without creating an output file, and
//! without touching an existing one.

mod common;

use std::path::Path;

use common::{repo_path, vkshade};

struct Case {
    scene: std::path::PathBuf,
    args: Vec<String>,
    expected: Vec<String>,
}

fn cases() -> Vec<Case> {
    let dir = repo_path("tests/bad");
    let mut cases = Vec::new();
    for entry in std::fs::read_dir(&dir).expect("tests/bad") {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let sidecar = path.with_extension("expected");
        let text = std::fs::read_to_string(&sidecar)
            .unwrap_or_else(|e| panic!("{}: {e}", sidecar.display()));
        let mut case = Case {
            scene: path,
            args: Vec::new(),
            expected: Vec::new(),
        };
        for line in text.lines().filter(|l| !l.trim().is_empty()) {
            match line.strip_prefix("args:") {
                Some(args) => case.args = args.split_whitespace().map(String::from).collect(),
                None => case.expected.push(line.to_string()),
            }
        }
        assert!(
            !case.expected.is_empty(),
            "{}: no expectation",
            sidecar.display()
        );
        cases.push(case);
    }
    cases.sort_by(|a, b| a.scene.cmp(&b.scene));
    cases
}

fn run(case: &Case, output: &Path) -> std::process::Output {
    vkshade()
        .current_dir(repo_path(""))
        .arg("render")
        .arg(
            case.scene
                .strip_prefix(repo_path(""))
                .unwrap_or(&case.scene),
        )
        .arg("-o")
        .arg(output)
        .args(&case.args)
        .output()
        .expect("run vkshade")
}

#[test]
fn the_corpus_is_large_enough() {
    let cases = cases();
    assert!(cases.len() >= 30, "{} cases", cases.len());
    let meshes = std::fs::read_dir(repo_path("tests/bad/meshes"))
        .unwrap()
        .count();
    assert!(meshes >= 10, "{meshes} OBJ/MTL files");
}

#[test]
fn every_bad_input_fails_with_its_one_line_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let fresh = dir.path().join("fresh.png");
    let existing = dir.path().join("existing.png");
    let sentinel = b"an earlier render, not to be touched".to_vec();
    let mut failures = Vec::new();
    for case in cases() {
        let name = case
            .scene
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        std::fs::write(&existing, &sentinel).unwrap();
        for output in [&fresh, &existing] {
            let out = run(&case, output);
            let err = String::from_utf8_lossy(&out.stderr).into_owned();
            let mut problems = Vec::new();
            if out.status.code() != Some(1) {
                problems.push(format!("exit code {:?}", out.status.code()));
            }
            if err.trim_end().lines().count() != 1 {
                problems.push("not exactly one line".to_string());
            }
            if !err.starts_with("vkshade: error: ") || err.contains("panicked") {
                problems.push("not a `vkshade: error:` line".to_string());
            }
            for e in &case.expected {
                if !err.contains(e.as_str()) {
                    problems.push(format!("no {e:?}"));
                }
            }
            if fresh.exists() {
                problems.push("created the output".to_string());
                let _ = std::fs::remove_file(&fresh);
            }
            if std::fs::read(&existing).ok().as_ref() != Some(&sentinel) {
                problems.push("touched the existing output".to_string());
            }
            let leftovers: Vec<_> = std::fs::read_dir(dir.path())
                .unwrap()
                .filter_map(|e| e.ok())
                .filter(|e| e.path() != existing)
                .collect();
            if !leftovers.is_empty() {
                problems.push(format!("left {} file(s) behind", leftovers.len()));
            }
            if !problems.is_empty() {
                failures.push(format!("{name}: {}\n  stderr: {err}", problems.join(", ")));
                break;
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
