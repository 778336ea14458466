//! What a command leaves on disk and says, when the world around it is careless: closed or full
//! output streams, a full disk in the middle of several files, temporaries of a killed run, an
//! output that is a file where a folder is wanted, and JSON promised on failure.

mod common;

use std::path::Path;
use std::process::{Command, Output, Stdio};

use common::{repo_path, vkshade};

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// `vkshade ARGS` run by `sh -c` with `shell` before it (limits, traps) and the redirections in
/// `args`, in `dir`. The exit status comes back on fd 3, past the redirections.
fn in_shell(dir: &Path, shell: &str, args: &str) -> Output {
    let mut command = vkshade();
    let exe = command.get_program().to_owned();
    command
        .current_dir(dir)
        .stdin(Stdio::null())
        .env("VKSHADE_EXE", exe);
    let script = format!("exec 3>&1; {shell} \"$VKSHADE_EXE\" {args}; echo \"exit=$?\" >&3");
    let mut sh = Command::new("sh");
    sh.arg("-c")
        .arg(script)
        .current_dir(dir)
        .stdin(Stdio::null());
    for (key, value) in command.get_envs() {
        match value {
            Some(value) => sh.env(key, value),
            None => sh.env_remove(key),
        };
    }
    sh.output().unwrap()
}

/// The exit status the shell reported on fd 3.
fn status_of(out: &Output) -> Option<i32> {
    text(&out.stdout)
        .lines()
        .filter_map(|l| l.strip_prefix("exit="))
        .next_back()
        .and_then(|s| s.trim().parse().ok())
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn a_closed_or_full_stream_never_loses_the_image_or_panics() {
    let dir = tempfile::tempdir().unwrap();
    let scene = repo_path("scenes/materials.toml"); // its parameter tips are warnings
    let args = |out: &str| {
        format!(
            "render '{}' -o {out} --width 48 --height 24",
            scene.display()
        )
    };
    for (shell, out, what) in [
        ("", "full.png 2>/dev/full", "stderr full"),
        ("", "closed.png 2>&-", "stderr closed"),
        ("", "piped.png 2>&1 | true", "stderr a broken pipe"),
    ] {
        let result = in_shell(dir.path(), shell, &args(out));
        let name = out.split(' ').next().unwrap();
        assert!(
            dir.path().join(name).is_file(),
            "{what}: no image ({})",
            text(&result.stderr)
        );
        // A pipe's status is `true`'s; otherwise the render's.
        if !out.contains('|') {
            assert_eq!(
                status_of(&result),
                Some(0),
                "{what}: {}",
                text(&result.stderr)
            );
        }
        assert!(!text(&result.stderr).contains("panicked"), "{what}");
    }
    // Reports on stdout into a closed pipe: no panic (exit 0, or the conventional SIGPIPE end).
    for args in [
        "info".to_string(),
        format!("check '{}'", scene.display()),
        format!("check '{}' --json", scene.display()),
        format!(
            "diff '{}' '{}' --json",
            repo_path("tests/data/images/rgb8.png").display(),
            repo_path("tests/data/images/rgb8.png").display()
        ),
    ] {
        let result = in_shell(dir.path(), "", &format!("{args} >&- 2>/dev/full"));
        let status = status_of(&result);
        assert!(
            matches!(status, Some(0) | Some(141)),
            "{args}: {status:?} {}",
            text(&result.stderr)
        );
    }
}

#[test]
fn per_term_images_and_the_image_are_written_all_or_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let scene = repo_path("scenes/sphere.toml");
    // A file-size limit of 12 KiB that the first three images fit (flat ones, 1–4 KiB) and the
    // normal image (about 65 KiB) exceeds: a disk that fills up on the way. SIGXFSZ ignored, so
    // that the write fails instead of the process dying.
    let aovs = "--aov emission,ambient,object_id,normal";
    let result = in_shell(
        dir.path(),
        "trap '' XFSZ; ulimit -f 24;",
        &format!(
            "render '{}' -o out.png --width 96 --height 96 {aovs} -q",
            scene.display()
        ),
    );
    assert_eq!(status_of(&result), Some(1), "{}", text(&result.stderr));
    let err = text(&result.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        files_in(dir.path()).is_empty(),
        "left behind: {:?}",
        files_in(dir.path())
    );
    // Without the limit every file is written.
    let result = in_shell(
        dir.path(),
        "",
        &format!(
            "render '{}' -o out.png --width 96 --height 96 {aovs} -q",
            scene.display()
        ),
    );
    assert_eq!(status_of(&result), Some(0), "{}", text(&result.stderr));
    assert_eq!(files_in(dir.path()).len(), 5, "{:?}", files_in(dir.path()));
}

#[test]
fn a_killed_runs_temporary_is_named_after_its_target_and_removed_next_time() {
    let dir = tempfile::tempdir().unwrap();
    // What a process that no longer runs left while writing out.png (pid 2³¹ − 2 cannot exist).
    let stale = dir.path().join(".out.png.2147483646-AbCdEf.vkshade-tmp");
    std::fs::write(&stale, b"half an image").unwrap();
    // Another target's temporary and an unrelated dot-file stay.
    let other = dir.path().join(".other.png.2147483646-AbCdEf.vkshade-tmp");
    std::fs::write(&other, b"x").unwrap();
    let out = vkshade()
        .arg("render")
        .arg(repo_path("scenes/sphere.toml"))
        .args(["-o"])
        .arg(dir.path().join("out.png"))
        .args(["--width", "32", "--height", "32", "-q"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(!stale.exists(), "the stale temporary is still there");
    assert!(other.exists(), "another target's temporary was removed");
    assert_eq!(
        files_in(dir.path()),
        vec![".other.png.2147483646-AbCdEf.vkshade-tmp", "out.png"]
    );
}

#[test]
fn a_turntable_into_a_file_blames_the_output_not_the_scene() {
    let dir = tempfile::tempdir().unwrap();
    let existing = dir.path().join("existing.png");
    std::fs::write(&existing, b"not a folder").unwrap();
    let out = vkshade()
        .arg("turntable")
        .arg(repo_path("scenes/sphere.toml"))
        .arg("-o")
        .arg(&existing)
        .args(["--frames", "2", "-q"])
        .output()
        .unwrap();
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("existing.png: cannot create the output folder"),
        "{err}"
    );
    assert!(
        !err.contains("sphere.toml"),
        "the scene is not to blame: {err}"
    );
    assert_eq!(std::fs::read(&existing).unwrap(), b"not a folder");
}

#[test]
fn grade_prints_json_for_every_failure() {
    let dir = tempfile::tempdir().unwrap();
    let broken = |name: &str| repo_path(&format!("tests/data/student/broken/{name}"));
    for (frag, says) in [
        (broken("missing_semicolon.frag"), "did not compile"),
        (broken("colour_as_vec3.frag"), "must write the colour"),
        (dir.path().join("missing.frag"), "missing.frag"),
    ] {
        let out = vkshade()
            .arg("grade")
            .arg("--frag")
            .arg(&frag)
            .arg("-o")
            .arg(dir.path().join("out"))
            .arg("--json")
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
        let report: serde_json::Value = serde_json::from_slice(&out.stdout)
            .unwrap_or_else(|e| panic!("{e}: {}", text(&out.stdout)));
        assert_eq!(report["passed"], false);
        assert_eq!(report["schema"], 1);
        assert!(report["error"].as_str().unwrap().contains(says), "{report}");
    }
}
