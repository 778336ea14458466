//! Work spread over machines: with `--shard I/N` each process takes item k where k mod N = I,
//! and the shards' outputs together are one unsharded run's, file for file (N = 1, 2, 3); the
//! index may come from Kubernetes' or Slurm's environment.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use common::{repo_path, vkshade};

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Every file under `dir` (relative name → bytes).
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let name = path.strip_prefix(dir).unwrap().display().to_string();
                out.insert(name, std::fs::read(&path).unwrap());
            }
        }
    }
    out
}

fn run(args: &[&str], out: &Path, env: &[(&str, &str)]) {
    let mut command = vkshade();
    command.args(args).arg("-o").arg(out).arg("-q");
    for (k, v) in env {
        command.env(k, v);
    }
    let result = command.output().unwrap();
    assert!(
        result.status.success(),
        "{args:?}: {}",
        text(&result.stderr)
    );
}

/// The union of `count` shards' outputs of `args` equals the unsharded run's.
fn shards_make_one_run(args: &[&str], count: usize, whole: &BTreeMap<String, Vec<u8>>) {
    let dir = tempfile::tempdir().unwrap();
    let mut union = BTreeMap::new();
    for index in 0..count {
        let out = dir.path().join(format!("shard{index}"));
        let shard = format!("{index}/{count}");
        let mut with_shard = args.to_vec();
        with_shard.extend(["--shard", &shard]);
        run(&with_shard, &out, &[]);
        for (name, bytes) in files(&out) {
            if let Some(before) = union.insert(name.clone(), bytes.clone()) {
                assert_eq!(before, bytes, "{name} differs between two shards");
            }
        }
    }
    assert_eq!(
        union.keys().collect::<Vec<_>>(),
        whole.keys().collect::<Vec<_>>(),
        "{args:?} in {count} shards"
    );
    for (name, bytes) in whole {
        assert!(
            union[name] == *bytes,
            "{name} differs from the unsharded run's"
        );
    }
}

#[test]
fn a_sharded_turntable_and_scene_list_are_one_run_file_for_file() {
    let dir = tempfile::tempdir().unwrap();
    let sphere = repo_path("scenes/sphere.toml");
    let sphere = sphere.to_str().unwrap();
    let turntable = [
        "turntable",
        sphere,
        "--frames",
        "7",
        "--width",
        "48",
        "--height",
        "48",
    ];
    let whole_dir = dir.path().join("whole");
    run(&turntable, &whole_dir, &[]);
    let whole = files(&whole_dir);
    assert_eq!(whole.len(), 7);
    for count in 1..=3 {
        shards_make_one_run(&turntable, count, &whole);
    }

    let scenes: Vec<PathBuf> = ["sphere", "spot", "toon", "materials"]
        .iter()
        .map(|s| repo_path(&format!("scenes/{s}.toml")))
        .collect();
    let mut list: Vec<&str> = vec!["render"];
    list.extend(scenes.iter().map(|p| p.to_str().unwrap()));
    list.extend(["--width", "40", "--height", "32"]);
    let whole_dir = dir.path().join("list");
    run(&list, &whole_dir, &[]);
    let whole = files(&whole_dir);
    assert_eq!(whole.len(), 4);
    for count in 1..=3 {
        shards_make_one_run(&list, count, &whole);
    }
}

#[test]
fn the_shard_index_comes_from_kubernetes_or_slurm() {
    let dir = tempfile::tempdir().unwrap();
    let sphere = repo_path("scenes/sphere.toml");
    let args = [
        "turntable",
        sphere.to_str().unwrap(),
        "--frames",
        "5",
        "--width",
        "16",
        "--height",
        "16",
    ];
    let names = |out: &Path| files(out).into_keys().collect::<Vec<_>>();
    let k8s = dir.path().join("k8s");
    let mut with = args.to_vec();
    with.extend(["--shard", "env/2"]);
    run(&with, &k8s, &[("JOB_COMPLETION_INDEX", "1")]);
    assert_eq!(names(&k8s), vec!["frame_0001.png", "frame_0003.png"]);
    // A Slurm array --array=1-3: task 3 is shard 2 of 3.
    let slurm = dir.path().join("slurm");
    let mut with = args.to_vec();
    with.extend(["--shard", "env"]);
    run(
        &with,
        &slurm,
        &[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ],
    );
    assert_eq!(names(&slurm), vec!["frame_0002.png"]);
    // Without the variables: a usage error naming what is missing.
    let out = vkshade()
        .args(args)
        .args(["--shard", "env/2", "-o"])
        .arg(dir.path().join("none"))
        .env_remove("JOB_COMPLETION_INDEX")
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("SLURM_ARRAY_TASK_ID"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn a_sharded_study_merges_into_the_unsharded_study() {
    let dir = tempfile::tempdir().unwrap();
    let plan = [
        "study",
        "--shading",
        "flat,phong",
        "--segments",
        "8,16,32",
        "--sizes",
        "32,48",
        "--frames",
        "1",
        "--warmup",
        "0",
    ];
    let whole = dir.path().join("whole");
    run(&plan, &whole, &[]);
    let mut parts = Vec::new();
    for index in 0..3 {
        let out = dir.path().join(format!("part{index}"));
        let shard = format!("{index}/3");
        let mut args = plan.to_vec();
        args.extend(["--shard", &shard]);
        run(&args, &out, &[]);
        assert_eq!(
            out.join("strip.png").exists(),
            index == 0,
            "the strip is shard 0's"
        );
        parts.push(out);
    }
    let merged = dir.path().join("merged");
    let mut args = vec!["study", "--merge"];
    args.extend(parts.iter().map(|p| p.to_str().unwrap()));
    run(&args, &merged, &[]);
    // The same configurations with the same accuracy; the timings are each machine's.
    let rows = |dir: &Path| -> Vec<String> {
        std::fs::read_to_string(dir.join("study.csv"))
            .unwrap()
            .lines()
            .map(|l| {
                let cells: Vec<&str> = l.split(',').collect();
                [&cells[..7], &cells[9..]].concat().join(",")
            })
            .collect()
    };
    assert_eq!(rows(&merged), rows(&whole));
    assert_eq!(rows(&whole).len(), 1 + 2 * 3 * 2);
    assert_eq!(
        std::fs::read(merged.join("strip.png")).unwrap(),
        std::fs::read(whole.join("strip.png")).unwrap()
    );
    assert!(merged.join("study.md").is_file() && merged.join("accuracy_vs_time.png").is_file());
}

#[test]
fn a_class_is_graded_one_submission_at_a_time_and_in_shards() {
    let dir = tempfile::tempdir().unwrap();
    let class = dir.path().join("class");
    let student = |name: &str, files: &[(&str, &Path)]| {
        let folder = class.join(name);
        std::fs::create_dir_all(&folder).unwrap();
        for (file, from) in files {
            std::fs::copy(from, folder.join(file)).unwrap();
        }
    };
    let data = |name: &str| repo_path(&format!("tests/data/student/{name}"));
    student("ada", &[("mine.frag", &data("correct.frag"))]);
    student("bob", &[("mine.frag", &data("no_ambient.frag"))]);
    student(
        "cy",
        &[("mine.frag", &data("broken/missing_semicolon.frag"))],
    );
    std::fs::create_dir_all(class.join("dee")).unwrap(); // handed in nothing
    let whole = dir.path().join("whole");
    let class_arg = class.to_str().unwrap();
    let out = vkshade()
        .args(["grade", "--submissions", class_arg, "--json", "-o"])
        .arg(&whole)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["students"], 4);
    assert_eq!(report["passed"], 1, "{report}");
    let csv = std::fs::read_to_string(whole.join("grades.csv")).unwrap();
    let rows_of = |who: &str| {
        csv.lines()
            .filter(|l| l.starts_with(&format!("\"{who}\"")))
            .count()
    };
    let scenes = rows_of("ada");
    assert!(scenes >= 4, "{csv}");
    for who in ["bob", "cy", "dee"] {
        assert_eq!(rows_of(who), scenes, "{who}: every scene has a row\n{csv}");
    }
    assert!(csv.contains("did not compile"), "{csv}");
    assert!(csv.contains("no .frag or .vert file"), "{csv}");
    assert!(
        whole.join("pictures/bob").is_dir(),
        "bob's difference images"
    );
    // Two shards into one folder: their rows together are the whole class's.
    let mut lines: Vec<String> = Vec::new();
    let out_dir = dir.path().join("shared");
    for index in 0..2 {
        run(
            &[
                "grade",
                "--submissions",
                class_arg,
                "--shard",
                &format!("{index}/2"),
            ],
            &out_dir,
            &[],
        );
        let name = format!("grades-{index}-of-2.csv");
        let part = std::fs::read_to_string(out_dir.join(name)).unwrap();
        lines.extend(part.lines().skip(1).map(String::from));
    }
    lines.sort();
    let mut expected: Vec<String> = csv.lines().skip(1).map(String::from).collect();
    expected.sort();
    assert_eq!(lines, expected);
}

#[test]
fn a_sharded_gallery_is_the_whole_gallery_file_for_file() {
    let dir = tempfile::tempdir().unwrap();
    let root = repo_path("");
    let args = ["gallery", "--root", root.to_str().unwrap()];
    let whole_dir = dir.path().join("whole");
    run(&args, &whole_dir, &[]);
    let whole = files(&whole_dir);
    assert!(whole.len() > 30, "{} pictures", whole.len());
    for count in [2, 3] {
        shards_make_one_run(&args, count, &whole);
    }
}
