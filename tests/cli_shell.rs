//! The command line as a shell user meets it: `--version`, completions and man pages generated
//! from the clap definitions, `-` for stdin and stdout, `--json` reports of the commands that
//! write files, `explore --quiet`; and the library's 8-bit render against the CLI's PNG.

mod common;
mod explore_server;

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use common::{repo_path, vkshade};

fn run(command: &mut Command) -> Output {
    command.output().expect("run vkshade")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// `vkshade ARGS` with `input` on stdin.
fn run_with_stdin(command: &mut Command, input: &[u8]) -> Output {
    let mut child = command
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start vkshade");
    let mut stdin = child.stdin.take().expect("stdin");
    stdin.write_all(input).expect("write the scene to stdin");
    drop(stdin);
    child.wait_with_output().expect("wait for vkshade")
}

/// The commands `vkshade --help` lists (the words at the start of its "Commands:" lines).
fn subcommands() -> Vec<String> {
    let out = run(vkshade().arg("--help"));
    assert!(out.status.success(), "{}", stderr(&out));
    let help = stdout(&out);
    let listed: Vec<String> = help
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        // A command's line, not the continuation of a description.
        .filter(|l| !l.starts_with("   "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|name| *name != "help")
        .map(str::to_string)
        .collect();
    for known in ["render", "check", "diff", "explore", "completions", "man"] {
        assert!(listed.iter().any(|n| n == known), "{known} in {listed:?}");
    }
    listed
}

/// The PNG's tEXt chunks.
fn png_text(path: &Path) -> Vec<(String, String)> {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let reader = decoder.read_info().unwrap();
    reader
        .info()
        .uncompressed_latin1_text
        .iter()
        .map(|t| (t.keyword.clone(), t.text.clone()))
        .collect()
}

fn text_chunk(path: &Path, key: &str) -> String {
    png_text(path)
        .into_iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v)
        .unwrap_or_else(|| panic!("{}: no {key} chunk", path.display()))
}

/// A small scene with an OBJ mesh at `mesh` (as written in the scene).
fn obj_scene(mesh: &str) -> String {
    format!(
        "[image]\nwidth = 48\nheight = 40\n[[lights]]\nkind = \"directional\"\n\
         direction = [-1.0, -1.0, -1.0]\n[[objects]]\nmesh = {{ obj = \"{mesh}\" }}\n\
         transform = {{ translate = [-0.5, -0.5, -0.5], scale = [0.5, 0.5, 0.5], \
         rotate_deg = [20.0, 30.0, 0.0] }}\n"
    )
}

/// A folder holding `cube.obj` (with its material file), for scenes that name it relatively.
fn folder_with_a_cube() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for file in ["cube.obj", "cube.mtl"] {
        std::fs::copy(
            repo_path(&format!("tests/data/cube_tinyobj/{file}")),
            dir.path().join(file),
        )
        .unwrap();
    }
    dir
}

#[test]
fn version_names_the_package_version_and_the_git_build() {
    let out = run(vkshade().arg("--version"));
    assert!(out.status.success(), "{}", stderr(&out));
    let line = stdout(&out);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let described = Command::new("git")
        .args(["describe", "--tags", "--always"])
        .current_dir(root)
        .output()
        .ok()
        .filter(|o| o.status.success() && root.join(".git").exists())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    let expected = match described {
        Some(described) => format!("vkshade {} ({described})\n", env!("CARGO_PKG_VERSION")),
        None => format!("vkshade {}\n", env!("CARGO_PKG_VERSION")),
    };
    assert_eq!(line, expected);
}

#[test]
fn completions_for_every_shell_name_every_command() {
    let commands = subcommands();
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let out = run(vkshade().args(["completions", shell]));
        assert!(out.status.success(), "{shell}: {}", stderr(&out));
        let script = stdout(&out);
        for command in &commands {
            assert!(script.contains(command.as_str()), "{shell}: no {command}");
        }
        // The flags of the commands are completed too.
        assert!(
            script.contains("png-compression"),
            "{shell}: no render flags"
        );
    }
    let out = run(vkshade().args(["completions", "tcsh"]));
    assert_eq!(
        out.status.code(),
        Some(2),
        "an unknown shell is a usage error"
    );
}

#[test]
fn man_writes_a_page_per_command_and_the_main_page_lists_them_all() {
    let commands = subcommands();
    let dir = tempfile::tempdir().unwrap();
    let pages = dir.path().join("man1");
    let out = run(vkshade().arg("man").arg("-o").arg(&pages));
    assert!(out.status.success(), "{}", stderr(&out));
    let main = std::fs::read_to_string(pages.join("vkshade.1")).unwrap();
    assert!(
        main.starts_with(".ie") || main.contains(".TH"),
        "roff: {main:.200}"
    );
    assert!(main.contains(env!("CARGO_PKG_VERSION")), "the version");
    for command in &commands {
        assert!(main.contains(command.as_str()), "vkshade.1 lists {command}");
        let page = pages.join(format!("vkshade-{command}.1"));
        let text =
            std::fs::read_to_string(&page).unwrap_or_else(|e| panic!("{}: {e}", page.display()));
        assert!(text.contains(".TH"), "{}", page.display());
        assert!(
            text.contains(&format!("vkshade\\-{command}")),
            "{}",
            page.display()
        );
    }
    let render = std::fs::read_to_string(pages.join("vkshade-render.1")).unwrap();
    assert!(
        render.contains("png\\-compression"),
        "the render page has its flags"
    );
    let written = std::fs::read_dir(&pages).unwrap().count();
    assert_eq!(
        written,
        commands.len() + 1,
        "one page per command and vkshade.1"
    );
}

#[test]
fn check_and_render_read_a_scene_from_stdin_with_mesh_paths_from_the_current_folder() {
    let dir = folder_with_a_cube();
    let scene = obj_scene("cube.obj");
    let out = run_with_stdin(
        vkshade().args(["check", "-"]).current_dir(dir.path()),
        scene.as_bytes(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stdout(&out).starts_with("ok: 1 object(s), 1 light(s)"),
        "{}",
        stdout(&out)
    );

    let png = dir.path().join("cube.png");
    let out = run_with_stdin(
        vkshade()
            .args(["render", "-", "-o", "cube.png"])
            .current_dir(dir.path()),
        scene.as_bytes(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(text_chunk(&png, "Scene"), "(stdin)");
    // The same scene from a file in that folder draws the same pixels.
    std::fs::write(dir.path().join("cube.toml"), &scene).unwrap();
    let from_file = dir.path().join("from_file.png");
    let out = run(vkshade()
        .args(["render", "cube.toml", "-o", "from_file.png"])
        .current_dir(dir.path()));
    assert!(out.status.success(), "{}", stderr(&out));
    let (a, b) = (
        vkshade::image::read_png(&png).unwrap(),
        vkshade::image::read_png(&from_file).unwrap(),
    );
    assert_eq!(a, b);
    assert!(
        a.pixels.iter().any(|p| p[..3].iter().any(|&c| c > 40)),
        "the cube is drawn"
    );

    // Mesh paths are the current folder's, not the scene folder's: elsewhere the OBJ is missing,
    // and the error names stdin and the line.
    let elsewhere = tempfile::tempdir().unwrap();
    let out = run_with_stdin(
        vkshade().args(["check", "-"]).current_dir(elsewhere.path()),
        scene.as_bytes(),
    );
    assert_eq!(out.status.code(), Some(1));
    let message = stderr(&out);
    assert!(message.starts_with("vkshade: error: (stdin):"), "{message}");
    assert!(message.contains("cube.obj"), "{message}");
    assert_eq!(message.lines().count(), 1, "{message}");

    // --json names stdin too.
    let out = run_with_stdin(
        vkshade()
            .args(["check", "-", "--json"])
            .current_dir(dir.path()),
        scene.as_bytes(),
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["scene"], "(stdin)");
    assert_eq!(report["ok"], true);
}

#[test]
fn a_scene_on_stdin_that_is_not_utf8_or_too_large_is_one_error_line() {
    let out = run_with_stdin(vkshade().args(["check", "-"]), b"[image]\nwidth = \xff\n");
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        stderr(&out),
        "vkshade: error: (stdin): the scene is not UTF-8 text (byte 16)\n"
    );
    let huge = vec![b'#'; (16 << 20) + 1];
    let out = run_with_stdin(vkshade().args(["check", "-"]), &huge);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("larger than the 16 MiB"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn render_to_stdout_writes_the_bytes_render_to_a_file_writes() {
    let dir = tempfile::tempdir().unwrap();
    let scene = repo_path("scenes/sphere.toml");
    let file = dir.path().join("sphere.png");
    let out = run(vkshade()
        .arg("render")
        .arg(&scene)
        .args(["--width", "64", "--height", "48", "-o"])
        .arg(&file));
    assert!(out.status.success(), "{}", stderr(&out));
    let out = run(vkshade()
        .arg("render")
        .arg(&scene)
        .args(["--width", "64", "--height", "48", "-o", "-"])
        .stdout(Stdio::piped()));
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(out.stdout, std::fs::read(&file).unwrap(), "the same PNG");
    assert!(
        stderr(&out).contains("wrote (stdout) (64x48"),
        "{}",
        stderr(&out)
    );

    // A PNG and the JSON report cannot share stdout.
    let out = run(vkshade()
        .arg("render")
        .arg(&scene)
        .args(["-o", "-", "--json"]));
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(out.stdout.is_empty());
}

#[test]
fn render_to_stdout_refuses_a_terminal() {
    // A pseudo-terminal as stdout.
    let (mut leader, mut follower) = (0, 0);
    // SAFETY: openpty writes the two descriptors it opens; the name and settings are not asked.
    let rc = unsafe {
        libc::openpty(
            &mut leader,
            &mut follower,
            std::ptr::null_mut(),
            std::ptr::null(),
            std::ptr::null(),
        )
    };
    assert_eq!(rc, 0, "openpty");
    // SAFETY: both descriptors were just opened by openpty and are owned here alone.
    let (leader, follower) = unsafe {
        use std::os::fd::FromRawFd as _;
        (
            std::os::fd::OwnedFd::from_raw_fd(leader),
            std::os::fd::OwnedFd::from_raw_fd(follower),
        )
    };
    let out = vkshade()
        .arg("render")
        .arg(repo_path("scenes/sphere.toml"))
        .args(["-o", "-"])
        .stdout(Stdio::from(follower))
        .stderr(Stdio::piped())
        .output()
        .expect("run vkshade");
    drop(leader);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        stderr(&out),
        "vkshade: error: -o -: refusing to write a PNG to a terminal (redirect stdout, or name a file)\n"
    );
}

/// The `--json` report of a command that wrote files: `schema`, `ok`, the device, the files
/// with their sizes on disk, the time.
fn assert_report(out: &Output, files: usize) -> serde_json::Value {
    assert!(out.status.success(), "{}", stderr(out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("not JSON ({e}): {}", stdout(out)));
    assert_eq!(report["schema"], 1);
    assert_eq!(report["ok"], true);
    assert!(
        report["device"].as_str().unwrap().contains("llvmpipe"),
        "{report}"
    );
    assert!(report["seconds"].as_f64().unwrap() > 0.0, "{report}");
    assert!(report["warnings"].is_array(), "{report}");
    let written = report["written"].as_array().unwrap();
    assert_eq!(written.len(), files, "{report}");
    for file in written {
        let path = PathBuf::from(file["path"].as_str().unwrap());
        assert_eq!(
            file["bytes"].as_u64(),
            Some(std::fs::metadata(&path).unwrap().len()),
            "{report}"
        );
    }
    assert!(
        !String::from_utf8_lossy(&out.stderr).contains("wrote"),
        "the summary line is replaced: {}",
        stderr(out)
    );
    report
}

#[test]
fn render_and_turntable_report_what_they_wrote_as_json() {
    let dir = tempfile::tempdir().unwrap();
    let scene = repo_path("scenes/sphere.toml");
    let png = dir.path().join("a.png");
    let out = run(vkshade()
        .arg("render")
        .arg(&scene)
        .args([
            "--width", "40", "--height", "30", "--aov", "normal", "--json", "-o",
        ])
        .arg(&png));
    let report = assert_report(&out, 2);
    let written = report["written"].as_array().unwrap();
    assert_eq!(written[1]["path"], png.display().to_string());
    assert_eq!(
        (written[1]["width"].as_u64(), written[1]["height"].as_u64()),
        (Some(40), Some(30))
    );
    assert!(
        written[0]["path"]
            .as_str()
            .unwrap()
            .ends_with("a.normal.exr")
    );
    assert_eq!(report["scene"], scene.display().to_string());

    let folder = dir.path().join("several");
    let out = run(vkshade()
        .arg("render")
        .arg(&scene)
        .arg(repo_path("scenes/meshes.toml"))
        .args(["--width", "32", "--height", "32", "--json", "-o"])
        .arg(&folder));
    let report = assert_report(&out, 2);
    assert_eq!(report["images"], 2);

    let frames = dir.path().join("frames");
    let out = run(vkshade()
        .arg("turntable")
        .arg(&scene)
        .args([
            "--frames", "3", "--width", "24", "--height", "24", "--json", "-o",
        ])
        .arg(&frames));
    let report = assert_report(&out, 3);
    assert_eq!(report["frames"], 3);
    assert!(
        report["written"][2]["path"]
            .as_str()
            .unwrap()
            .ends_with("frame_0002.png")
    );

    // A failure is a report too, with the error; the exit code is the same.
    let out = run(vkshade()
        .args(["render", "no-such.toml", "--json", "-o"])
        .arg(dir.path().join("x.png")));
    assert_eq!(out.status.code(), Some(1));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["ok"], false);
    assert!(
        report["error"].as_str().unwrap().contains("no-such.toml"),
        "{report}"
    );
}

#[test]
fn study_reports_what_it_wrote_as_json() {
    let dir = tempfile::tempdir().unwrap();
    let out = run(vkshade()
        .args([
            "study",
            "--shading",
            "phong",
            "--segments",
            "8",
            "--sizes",
            "32",
            "--frames",
            "1",
            "--warmup",
            "0",
            "--json",
            "-o",
        ])
        .arg(dir.path()));
    // Every file of the folder (the CSV, the report, the chart, the strip, the plan).
    let files = std::fs::read_dir(dir.path()).unwrap().count();
    assert!(files >= 4, "{files} files");
    let report = assert_report(&out, files);
    assert_eq!(report["configurations"], 1);
}

#[test]
fn explore_quiet_prints_only_the_url_and_logs_no_request() {
    let server = explore_server::Server::start(&["--quiet"]);
    assert_eq!(server.get("/").status, 200);
    assert_eq!(server.get("/api/scene").status, 200);
    // The log of a request is written before the answer goes out: none was written.
    let log = server.log();
    assert!(!log.contains("GET /"), "{log}");
}

#[test]
fn the_library_renders_the_pixels_the_cli_writes() {
    for name in ["sphere", "toon", "meshes"] {
        let scene_path = repo_path(&format!("scenes/{name}.toml"));
        let dir = tempfile::tempdir().unwrap();
        let png = dir.path().join("cli.png");
        let mut command = vkshade();
        // The library opens the device this process's environment names: so does the CLI here.
        if std::env::var_os("VK_ICD_FILENAMES").is_none() {
            command.env_remove("VK_ICD_FILENAMES");
        }
        let out = run(command
            .arg("render")
            .arg(&scene_path)
            .args(["--width", "80", "--height", "60", "-o"])
            .arg(&png));
        assert!(out.status.success(), "{}", stderr(&out));
        let mut scene = vkshade::scene::Scene::load(&scene_path).unwrap();
        scene.override_with(None, Some(80), Some(60));
        let image = vkshade::render_scene_srgb8(&scene).unwrap();
        let written = vkshade::image::read_png(&png).unwrap();
        assert_eq!(
            image, written,
            "{name}: the library's pixels and the CLI's PNG"
        );
    }
}

#[test]
fn gallery_reports_every_file_it_wrote_as_json() {
    let dir = tempfile::tempdir().unwrap();
    let out = run(vkshade()
        .arg("gallery")
        .arg("--root")
        .arg(repo_path(""))
        .args(["--shard", "1/24", "--json", "-o"])
        .arg(dir.path()));
    let files = std::fs::read_dir(dir.path()).unwrap().count();
    assert!(files > 0, "the shard draws something");
    // A difference figure's shard renders its inputs too: every file is in the report.
    let report = assert_report(&out, files);
    let (rendered, drawn) = (report["rendered"].as_u64(), report["drawn"].as_u64());
    assert_eq!(rendered.unwrap() + drawn.unwrap(), files as u64, "{report}");
}
