//! A class graded with `grade --submissions`: one endless, huge or crashing submission costs only
//! its own rows; submissions are read as the student's own files; a folder's name cannot forge
//! a verdict, a formula or another student's pictures, nor destroy the run's outputs. And the
//! single-student paths (`render --frag`, `grade --frag`) give one line where naga's recursion
//! would overflow the stack.
#![cfg(unix)]

mod common;

use std::path::{Path, PathBuf};

use common::{repo_path, vkshade};

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn data(name: &str) -> PathBuf {
    repo_path(&format!("tests/data/student/{name}"))
}

/// `folder/s.frag` with `source` (the folder created).
fn hand_in(folder: &Path, source: &str) {
    std::fs::create_dir_all(folder).unwrap();
    std::fs::write(folder.join("s.frag"), source).unwrap();
}

fn read(name: &str) -> String {
    std::fs::read_to_string(data(name)).unwrap()
}

/// The correct shader with a function whose expression is a chain of `terms` additions: naga's
/// recursion over it overflows even the compiler's large stack at 400 000.
fn chained(terms: usize) -> String {
    let chain = format!("float chain() {{ return 1.0{}; }}\n", "+1.0".repeat(terms));
    read("correct.frag").replacen("void main()", &format!("{chain}void main()"), 1)
}

/// The rows of one student in a grades.json report.
fn rows_of<'a>(report: &'a serde_json::Value, student: &str) -> Vec<&'a serde_json::Value> {
    report["rows"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["student"] == student)
        .collect()
}

fn run_class(class: &Path, out: &Path, extra: &[&str]) -> (serde_json::Value, String) {
    let output = vkshade()
        .args(["grade", "--submissions"])
        .arg(class)
        .arg("-o")
        .arg(out)
        .args(["--json"])
        .args(extra)
        .output()
        .unwrap();
    let stderr = text(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    (serde_json::from_slice(&output.stdout).unwrap(), stderr)
}

#[test]
fn one_endless_huge_or_crashing_submission_costs_only_its_own_rows() {
    let dir = tempfile::tempdir().unwrap();
    let class = dir.path().join("class");
    hand_in(&class.join("a_endless"), &read("class/endless.frag"));
    hand_in(&class.join("b_correct"), &read("correct.frag"));
    hand_in(&class.join("c_big_array"), &read("class/big_array.frag"));
    hand_in(&class.join("d_chain"), &chained(400_000));
    hand_in(&class.join("e_no_ambient"), &read("no_ambient.frag"));
    let out = dir.path().join("out");
    // A small budget keeps the test short; it only has to finish, with these rows.
    let (report, stderr) = run_class(&class, &out, &["--time-limit", "10"]);
    let only_error = |student: &str| -> String {
        let rows = rows_of(&report, student);
        assert_eq!(rows.len(), 7, "{student}: a row per scene\n{report}");
        let errors: Vec<&str> = rows.iter().map(|r| r["error"].as_str().unwrap()).collect();
        assert!(errors.iter().all(|e| *e == errors[0]), "{errors:?}");
        assert!(rows.iter().all(|r| r["passed"] == false));
        errors[0].to_string()
    };
    assert_eq!(only_error("a_endless"), "the GPU did not finish in 10 s");
    assert_eq!(only_error("c_big_array"), "did not compile in 10 s");
    assert_eq!(only_error("d_chain"), "the compiler ran out of stack");
    assert!(!stderr.contains("overflowed its stack"), "{stderr}");
    // The students after each of them are graded as if alone.
    let correct = rows_of(&report, "b_correct");
    assert!(correct.iter().all(|r| r["passed"] == true), "{report}");
    let no_ambient = rows_of(&report, "e_no_ambient");
    assert!(
        no_ambient.iter().all(|r| r["passed"] == false
            && r["error"].is_null()
            && r["rmse"].as_f64() > Some(0.0)),
        "{report}"
    );
    assert_eq!(report["passed"], 1);
    // The first process, and a new one after each of the three.
    assert_eq!(report["processes"], 4, "{report}");
    assert!(
        out.join("pictures/e_no_ambient/directional-difference.png")
            .is_file()
    );
}

#[test]
fn a_renderer_process_grades_a_limited_number_of_students() {
    let dir = tempfile::tempdir().unwrap();
    let class = dir.path().join("class");
    for name in ["a", "b", "c"] {
        hand_in(&class.join(name), &read("correct.frag"));
    }
    let out = dir.path().join("out");
    // Each process's students' modules and pipelines go with it.
    let (report, _) = run_class(&class, &out, &["--students-per-process", "2"]);
    assert_eq!(report["passed"], 3, "{report}");
    assert_eq!(report["processes"], 2, "{report}");
}

#[test]
fn submissions_are_the_students_own_files_and_names_stay_names() {
    use std::ffi::OsStr;
    use std::os::unix::ffi::OsStrExt;
    use std::os::unix::fs::symlink;
    let dir = tempfile::tempdir().unwrap();
    let class = dir.path().join("class");
    let correct = read("correct.frag");
    let wrong = read("no_ambient.frag");
    hand_in(&class.join("alice"), &correct);
    // Links to another student's file, to another student's folder, out of the class.
    std::fs::create_dir_all(class.join("bob")).unwrap();
    symlink(class.join("alice/s.frag"), class.join("bob/s.frag")).unwrap();
    symlink(class.join("alice"), class.join("carol")).unwrap();
    std::fs::write(dir.path().join("secret.frag"), "TOPSECRET token\n").unwrap();
    std::fs::create_dir_all(class.join("dan")).unwrap();
    symlink(dir.path().join("secret.frag"), class.join("dan/s.frag")).unwrap();
    // A newline that would forge a verdict, a formula, two names that differ in bytes that are
    // not UTF-8, and a folder named like the run's own output.
    hand_in(&class.join("mallory\nPASS alice"), &wrong);
    hand_in(&class.join("=SUM(A1:A9)"), &correct);
    hand_in(&class.join(OsStr::from_bytes(b"s\xff")), &wrong);
    hand_in(&class.join(OsStr::from_bytes(b"s\xfe")), &wrong);
    hand_in(&class.join("grades.csv"), &wrong);
    let out = dir.path().join("out");
    let output = vkshade()
        .args(["grade", "--submissions"])
        .arg(&class)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = text(&output.stdout);
    assert!(output.status.success(), "{}", text(&output.stderr));
    let lines: Vec<&str> = stdout.lines().collect();
    assert!(lines.contains(&"FAIL mallory\\nPASS alice"), "{stdout}");
    assert_eq!(
        lines.iter().filter(|l| l.starts_with("PASS")).count(),
        2,
        "alice and the formula only\n{stdout}"
    );
    for linked in ["bob", "carol", "dan"] {
        assert!(
            lines
                .iter()
                .any(|l| l.starts_with(&format!("{linked}: not graded:"))),
            "{linked}\n{stdout}"
        );
    }
    let csv = std::fs::read_to_string(out.join("grades.csv")).unwrap();
    assert!(!csv.contains("TOPSECRET"), "{csv}");
    assert!(csv.contains("out of the student's folder"), "{csv}");
    assert!(csv.contains("\"'=SUM(A1:A9)\","), "{csv}");
    assert!(!csv.lines().any(|l| l.starts_with("\"=")), "{csv}");
    assert!(csv.contains("\"mallory\\nPASS alice\""), "{csv}");
    let rows = |name: &str| {
        csv.lines()
            .filter(|l| l.starts_with(&format!("\"{name}\",")))
            .count()
    };
    assert_eq!(rows("s\\xFF"), 7, "{csv}");
    assert_eq!(rows("s\\xFE"), 7, "{csv}");
    for pictures in ["s\\xFF", "s\\xFE", "grades.csv", "mallory\\nPASS alice"] {
        let folder = out.join("pictures").join(pictures);
        assert!(
            folder.join("directional-difference.png").is_file(),
            "{pictures}"
        );
    }
    assert!(out.join("grades.csv").is_file() && out.join("grades.json").is_file());
}

#[test]
fn an_output_folder_in_the_class_is_not_a_student_and_a_folder_in_the_way_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let class = dir.path().join("class");
    hand_in(&class.join("alice"), &read("correct.frag"));
    let out = class.join("out");
    let (report, _) = run_class(&class, &out, &[]);
    assert_eq!(report["students"], 1, "{report}");
    // A second run reads the class again: its own output is still not a student.
    let (report, _) = run_class(&class, &out, &[]);
    assert_eq!(report["students"], 1, "{report}");
    // A folder where grades.json goes: refused before any grading, in one line.
    let blocked = dir.path().join("blocked");
    std::fs::create_dir_all(blocked.join("grades.json")).unwrap();
    let output = vkshade()
        .args(["grade", "--submissions"])
        .arg(&class)
        .arg("-o")
        .arg(&blocked)
        .output()
        .unwrap();
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("grades.json: exists and is not a regular file"),
        "{stderr}"
    );
    assert!(
        output.stdout.is_empty(),
        "nothing graded: {}",
        text(&output.stdout)
    );
}

#[test]
fn a_chain_or_nesting_too_deep_for_naga_is_one_line_for_render_and_grade() {
    let dir = tempfile::tempdir().unwrap();
    let chain = dir.path().join("chain.frag");
    std::fs::write(&chain, chained(400_000)).unwrap();
    let nested = dir.path().join("nested.frag");
    let parens = format!(
        "float nested() {{ return {}1.0{}; }}\n",
        "(".repeat(10_000),
        ")".repeat(10_000)
    );
    std::fs::write(
        &nested,
        read("correct.frag").replacen("void main()", &format!("{parens}void main()"), 1),
    )
    .unwrap();
    let png = dir.path().join("out.png");
    for (file, says) in [
        (&chain, "the compiler ran out of stack"),
        (&nested, "brackets nested more than 1000 deep"),
    ] {
        let runs = [
            vec![
                "render".into(),
                repo_path("scenes/sphere.toml").into_os_string(),
                "-o".into(),
                png.clone().into_os_string(),
                "--frag".into(),
                file.clone().into_os_string(),
            ],
            vec![
                "grade".into(),
                "--frag".into(),
                file.clone().into_os_string(),
            ],
        ];
        for args in runs {
            let output = vkshade().args(&args).output().unwrap();
            let stderr = text(&output.stderr);
            assert_eq!(output.status.code(), Some(1), "{args:?}: {stderr}");
            assert!(stderr.contains(says), "{args:?}: {stderr}");
            assert!(!stderr.contains("overflowed"), "{stderr}");
            assert!(!png.exists());
        }
    }
}
