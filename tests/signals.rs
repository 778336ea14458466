//! Signals and long work in a single render: SIGTERM or Ctrl-C stops a big streamed render
//! between tiles and slices of a band, a second signal still removes the temporary file, a long
//! render says what it will cost before it starts (and refuses when its file cannot fit), and
//! `check` plans a scene as `render` does.
#![cfg(unix)]

mod common;

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::{repo_path, vkshade};
use vkshade::image::compare::{Tolerance, Units, compare};

/// How long a stopped render may take to exit: a guard against a hang on a loaded machine, not
/// a timing threshold (the time taken is printed).
const EXIT_GUARD: Duration = Duration::from_secs(20);

/// The names in `dir`.
fn names(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

/// Whether `dir` holds a temporary of vkshade's (`.NAME.PID-XXXXXX.vkshade-tmp`).
fn has_temporary(dir: &Path) -> bool {
    names(dir)
        .iter()
        .any(|n| n.ends_with(vkshade::image::TEMP_SUFFIX))
}

fn kill(signal: &str, child: &Child) {
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success(), "kill -{signal}");
}

/// Waits for `child` at most `limit`; kills it and fails after.
fn wait_at_most(child: &mut Child, limit: Duration, what: &str) -> (Option<i32>, Duration) {
    let started = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return (status.code(), started.elapsed());
        }
        if started.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: still running {limit:?} after the signal");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Starts a 20000 × 20000 render of the example sphere (streamed in 25 tiles of 4096, about 4 s
/// a band on lavapipe) into `dir`/big.png, and returns once its temporary file exists (the
/// streaming has begun), with the file that receives its stderr.
fn start_big_render(dir: &Path, logs: &Path) -> (Child, std::path::PathBuf) {
    let err = logs.join(format!("stderr-{}", names(logs).len()));
    let mut child = vkshade()
        .arg("render")
        .arg(repo_path("scenes/sphere.toml"))
        .arg("-o")
        .arg(dir.join("big.png"))
        .args(["--width", "20000", "--height", "20000"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&err).unwrap())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while !has_temporary(dir) {
        if let Some(status) = child.try_wait().unwrap() {
            panic!(
                "the render ended before writing: {status}: {}",
                std::fs::read_to_string(&err).unwrap()
            );
        }
        if started.elapsed() > Duration::from_secs(300) {
            let _ = child.kill();
            panic!("no temporary file appeared");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    (child, err)
}

/// One SIGTERM (as `timeout`, `docker stop` and a CI's cancel send) or Ctrl-C ends a big
/// streamed render at once: exit 128 + the signal, no output and no temporary file left.
#[test]
fn a_signal_stops_a_big_streamed_render_with_nothing_left() {
    let logs = tempfile::tempdir().unwrap();
    for (signal, code) in [("TERM", 143), ("INT", 130)] {
        let dir = tempfile::tempdir().unwrap();
        let (mut child, err) = start_big_render(dir.path(), logs.path());
        kill(signal, &child);
        let (exit, took) = wait_at_most(&mut child, EXIT_GUARD, signal);
        let err = std::fs::read_to_string(err).unwrap();
        eprintln!("SIG{signal}: exited {took:.2?} after the signal");
        assert_eq!(exit, Some(code), "SIG{signal}: {err}");
        assert!(
            err.contains("rendering 20000x20000 in 25 tiles of 4096 (5 band(s))"),
            "the estimate comes first: {err}"
        );
        assert!(err.contains("interrupted"), "{err}");
        assert!(!err.contains("wrote"), "{err}");
        assert_eq!(names(dir.path()), Vec::<String>::new(), "{err}");
    }
}

/// Two signals at once (the second one exits without waiting for the render): the half-written
/// temporary file is removed all the same.
#[test]
fn a_second_signal_still_removes_the_temporary_file() {
    let logs = tempfile::tempdir().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let (mut child, err) = start_big_render(dir.path(), logs.path());
    // Both arrive before the process can act on the first: stopped, they wait, and they are
    // delivered together when it continues.
    kill("STOP", &child);
    kill("HUP", &child);
    kill("TERM", &child);
    kill("CONT", &child);
    let (exit, took) = wait_at_most(&mut child, EXIT_GUARD, "two signals");
    let err = std::fs::read_to_string(err).unwrap();
    eprintln!("two signals: exited {took:.2?} after them");
    assert!(matches!(exit, Some(129 | 143)), "{exit:?}: {err}");
    assert!(
        err.contains("interrupted again") && err.contains("temporary files removed"),
        "{err}"
    );
    assert_eq!(names(dir.path()), Vec::<String>::new(), "{err}");
}

/// A scene file of the example sphere's lights with one sphere, at `width` × `height`.
fn sphere_scene(dir: &Path, width: u64, height: u64) -> std::path::PathBuf {
    let path = dir.join("scene.toml");
    std::fs::write(
        &path,
        format!(
            "[image]\nwidth = {width}\nheight = {height}\n[[lights]]\nkind = \"directional\"\n\
             direction = [-1.0, -1.0, -1.0]\n[[objects]]\nmesh = {{ sphere = {{}} }}\n"
        ),
    )
    .unwrap();
    path
}

/// `check` plans as `render` does: a PNG too large for host memory as one frame is streamed in
/// tiles, so it fits (it refused a whole float frame: "needs about 27467 MiB of host memory").
#[test]
fn check_accepts_what_render_streams() {
    let dir = tempfile::tempdir().unwrap();
    // 60000² (27 GiB as one frame), and 4096 × 10⁹ (32 TB as one frame; 128 MiB a band), which
    // no machine holds whole.
    for (width, height) in [(60000, 60000), (4096, 1_000_000_000)] {
        let scene = sphere_scene(dir.path(), width, height);
        let out = vkshade().arg("check").arg(&scene).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{width}x{height}: {err}");
        assert!(
            String::from_utf8_lossy(&out.stdout).starts_with("ok: 1 object(s)"),
            "{err}"
        );
    }
}

/// A render whose file cannot fit the free space is refused in one line after its sample tiles,
/// before the file is begun.
#[test]
fn a_render_whose_file_cannot_fit_the_disk_is_refused_before_it_starts() {
    let dir = tempfile::tempdir().unwrap();
    let (width, height) = (250_000u64, u64::from(u32::MAX));
    // Deflate compresses 1032:1 at best: the file needs at least this, more than the disk has.
    let least = width * 4 * height / 1032;
    let free = vkshade::host::free_space(dir.path()).expect("statvfs");
    assert!(free < least, "this disk holds even that: {free} bytes free");
    let scene = sphere_scene(dir.path(), width, height);
    let out_file = dir.path().join("out.png");
    let started = Instant::now();
    let out = vkshade()
        .args(["render", "-q", "--tile", "256"])
        .arg(&scene)
        .arg("-o")
        .arg(&out_file)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    eprintln!("refused in {:.2?}", started.elapsed());
    assert_eq!(out.status.code(), Some(1), "{err}");
    let lines: Vec<&str> = err.trim_end().lines().collect();
    // Under -q, the estimate of a render this long still comes first.
    assert_eq!(lines.len(), 2, "{err}");
    assert!(lines[0].contains("sample tile(s)"), "{err}");
    assert!(
        lines[1].contains("out.png: the image needs about") && lines[1].contains("MiB are free"),
        "{err}"
    );
    assert_eq!(names(dir.path()), vec!["scene.toml".to_string()]);
}

/// A streamed render says what it will cost first and writes a line per band when stderr is not
/// a terminal, nothing of either under -q when it is short; the sample tiles it rendered for the
/// estimate are pasted where they belong (the direct render's pixels).
#[test]
fn a_streamed_render_estimates_first_and_reports_each_band() {
    let dir = tempfile::tempdir().unwrap();
    let scene = repo_path("scenes/sphere.toml");
    let size = ["--width", "600", "--height", "400"];
    let render = |out: &Path, extra: &[&str]| {
        let done = vkshade()
            .arg("render")
            .arg(&scene)
            .arg("-o")
            .arg(out)
            .args(size)
            .args(extra)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&done.stderr).into_owned();
        assert!(done.status.success(), "{err}");
        err
    };
    let direct = dir.path().join("direct.png");
    render(&direct, &[]);
    let tiled = dir.path().join("tiled.png");
    // 5 × 4 tiles of 128: 4 bands, one sample tile.
    let err = render(&tiled, &["--tile", "128"]);
    let lines: Vec<&str> = err.lines().collect();
    assert!(
        lines[0].contains("rendering 600x400 in 20 tiles of 128 (4 band(s)): about")
            && lines[0].contains("estimated from 1 sample tile(s)")
            && lines[0].contains("free there"),
        "{err}"
    );
    for band in 1..=4 {
        assert!(
            err.contains(&format!("band {band}/4 written ({}/20 tiles)", band * 5)),
            "{err}"
        );
    }
    let a = vkshade::image::read_png(&direct).unwrap().to_unit_float();
    let b = vkshade::image::read_png(&tiled).unwrap().to_unit_float();
    let c = compare(
        &a,
        &b,
        Units::SrgbEncoded,
        &Tolerance::for_units(Units::SrgbEncoded),
    )
    .unwrap();
    assert_eq!(c.over_threshold, 0, "a misplaced tile? {c}");
    let quiet = render(&dir.path().join("quiet.png"), &["--tile", "128", "-q"]);
    assert_eq!(quiet, "", "a short render under -q says nothing");
}

/// A frame whose draw would take many minutes (a student's shader with a loop that does not
/// end) is given up on the GPU at the signal: exit 143 at once, not after the 120 s fence
/// timeout, nothing written.
#[test]
fn a_signal_abandons_a_frame_the_gpu_is_still_drawing() {
    let dir = tempfile::tempdir().unwrap();
    // lavapipe's loop limiter ends a loop after 65535 rounds per group of pixels, so the body is
    // long enough that the frame would still take many minutes.
    let frag = dir.path().join("endless.frag");
    std::fs::write(
        &frag,
        "#include \"interface.glsl\"\n\
         layout(location = 0) in vec3 v_position;\n\
         layout(location = 0) out vec4 out_color;\n\
         #define STEP x = sin(x) * cos(x + 1.0) + sqrt(abs(x) + 1.0);\n\
         #define STEP8 STEP STEP STEP STEP STEP STEP STEP STEP\n\
         void main() {\n\
             float x = v_position.x;\n\
             while (x < 1.0e30) {\n\
                 STEP8 STEP8 STEP8 STEP8 STEP8 STEP8 STEP8 STEP8\n\
             }\n\
             out_color = vec4(x, 0.0, 0.0, 1.0);\n\
         }\n",
    )
    .unwrap();
    let out_file = dir.path().join("out.png");
    let err_file = dir.path().join("stderr");
    let mut child = vkshade()
        .arg("render")
        .arg(repo_path("scenes/sphere.toml"))
        .arg("--frag")
        .arg(&frag)
        .args(["--width", "256", "--height", "256", "-o"])
        .arg(&out_file)
        .stdin(Stdio::null())
        .stderr(std::fs::File::create(&err_file).unwrap())
        .spawn()
        .unwrap();
    // Whether the draw has begun or not, the frame must not be waited for.
    std::thread::sleep(Duration::from_secs(3));
    kill("TERM", &child);
    let (exit, took) = wait_at_most(&mut child, EXIT_GUARD, "an endless frame");
    let err = std::fs::read_to_string(&err_file).unwrap();
    eprintln!("endless frame: exited {took:.2?} after SIGTERM");
    assert_eq!(exit, Some(143), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    assert!(!out_file.exists());
    let left: Vec<String> = names(dir.path());
    assert_eq!(left.len(), 2, "only the shader and stderr: {left:?}");
}

/// A whole image being compressed (one frame, 6144², below the device's limits) stops between
/// slices at the signal: nothing written, no temporary left (it used to finish the file first).
#[test]
fn a_signal_stops_the_encoding_of_a_whole_image() {
    let dir = tempfile::tempdir().unwrap();
    let logs = tempfile::tempdir().unwrap();
    let err_file = logs.path().join("stderr");
    let mut child = vkshade()
        .arg("render")
        .arg(repo_path("scenes/sphere.toml"))
        .args([
            "--width",
            "6144",
            "--height",
            "6144",
            "--png-compression",
            "best",
        ])
        .arg("-o")
        .arg(dir.path().join("whole.png"))
        .stdin(Stdio::null())
        .stderr(std::fs::File::create(&err_file).unwrap())
        .spawn()
        .unwrap();
    // The temporary appears when the encoding begins.
    let started = Instant::now();
    while !has_temporary(dir.path()) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "ended first: {}",
            std::fs::read_to_string(&err_file).unwrap()
        );
        assert!(started.elapsed() < Duration::from_secs(300), "no encoding");
        std::thread::sleep(Duration::from_millis(5));
    }
    kill("TERM", &child);
    let (exit, took) = wait_at_most(&mut child, EXIT_GUARD, "an encoding");
    let err = std::fs::read_to_string(&err_file).unwrap();
    eprintln!("encoding: exited {took:.2?} after SIGTERM");
    assert_eq!(exit, Some(143), "{err}");
    assert!(!err.contains("wrote"), "{err}");
    assert_eq!(names(dir.path()), Vec::<String>::new(), "{err}");
}
