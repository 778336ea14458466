//! Files that are not what they claim, and inputs built to cost time or memory (issue #23): a
//! FIFO or a device where a file is expected, a sparse file of gigabytes, a large OBJ, many MTL
//! libraries and material runs, an OBJ part per triangle, a scene of 60 000 objects. Each command
//! must end (a FIFO must not block it), refuse what it cannot take in one line, and use memory
//! in proportion to the data; peaks are measured per child process (`wait4`'s resource usage).
//!
//! Time bounds here are generous ceilings for a refusal or for work that was quadratic, never
//! measurements.
#![cfg(unix)]

mod common;

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

use common::process::{Run, run};
use common::{repo_path, vkshade};

const MIB: u64 = 1 << 20;

/// `vkshade check SCENE` (no Vulkan device).
fn check(scene: &Path) -> Run {
    let mut command = vkshade();
    command.arg("check").arg(scene);
    run(command, Duration::from_secs(600))
}

/// `vkshade render SCENE -o OUT.png`, without the validation layer (which keeps a record of
/// every object and would be what is measured).
fn render(scene: &Path, out: &Path) -> Run {
    let mut command = vkshade();
    command
        .env_remove("VKSHADE_VALIDATION")
        .arg("render")
        .arg(scene)
        .arg("-o")
        .arg(out);
    run(command, Duration::from_secs(600))
}

fn scene_with_obj(dir: &Path, name: &str, obj: &str) -> PathBuf {
    let scene = dir.join(format!("{name}.toml"));
    std::fs::write(
        &scene,
        format!(
            "[image]\nwidth = 64\nheight = 64\n[[lights]]\nkind = \"directional\"\n\
             direction = [0, 0, -1]\n[[objects]]\nmesh = {{ obj = \"{obj}\" }}\ntwo_sided = true\n"
        ),
    )
    .unwrap();
    scene
}

fn mkfifo(path: &Path) {
    let c = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
}

fn assert_refused(run: &Run, says: &str) {
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert_eq!(run.stderr.trim_end().lines().count(), 1, "{}", run.stderr);
    assert!(run.stderr.contains(says), "{}", run.stderr);
    assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
}

/// A FIFO or a device as a scene, an OBJ, an MTL or a student's shader: refused at once (a FIFO
/// blocked `open` for ever, /dev/zero was read until memory ran out).
#[test]
fn fifos_and_devices_are_refused_without_blocking() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    mkfifo(&fifo);
    let out = dir.path().join("out.png");
    let says = "is a FIFO (named pipe), not a regular file";
    for mesh in [fifo.to_str().unwrap(), "/dev/zero"] {
        let scene = scene_with_obj(dir.path(), "fifo_obj", mesh);
        let expected = if mesh == "/dev/zero" {
            "is a character device, not a regular file"
        } else {
            says
        };
        let checked = check(&scene);
        assert_refused(&checked, expected);
        let rendered = render(&scene, &out);
        assert_refused(&rendered, expected);
        assert!(!out.exists());
        assert!(checked.took < Duration::from_secs(60));
    }
    // The scene itself.
    assert_refused(&check(&fifo), says);
    // An MTL that is a FIFO only loses its materials, with a warning.
    let obj = dir.path().join("with_fifo_mtl.obj");
    std::fs::write(&obj, "mtllib pipe\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let scene = scene_with_obj(dir.path(), "fifo_mtl", "with_fifo_mtl.obj");
    let checked = check(&scene);
    assert_eq!(checked.code, Some(0), "{}", checked.stderr);
    let said = format!("{}{}", checked.stdout, checked.stderr);
    assert!(said.contains("MTL not read: it is a FIFO"), "{said}");
    // A student's shader.
    for shader in [fifo.as_path(), Path::new("/dev/zero")] {
        let mut command = vkshade();
        command
            .current_dir(repo_path(""))
            .args(["render", "scenes/sphere.toml", "-o"])
            .arg(&out)
            .arg("--frag")
            .arg(shader);
        let rendered = run(command, Duration::from_secs(120));
        assert_eq!(rendered.code, Some(1), "{}", rendered.stderr);
        assert!(
            rendered.stderr.contains("not a regular file"),
            "{}",
            rendered.stderr
        );
    }
}

/// A sparse OBJ of 4 GiB is refused by its size before anything is read (it aborted on a 4 GB
/// allocation); one of 1.5 GiB, under the limit, is refused at its first line, the longest
/// vkshade reads, having read 16 MiB of it.
#[test]
fn sparse_gigabyte_objs_are_refused_cleanly_and_cheaply() {
    let dir = tempfile::tempdir().unwrap();
    let huge = dir.path().join("huge.obj");
    std::fs::File::create(&huge)
        .unwrap()
        .set_len(4 << 30)
        .unwrap();
    let checked = check(&scene_with_obj(dir.path(), "huge", "huge.obj"));
    assert_refused(
        &checked,
        "huge.obj: is 4 GiB, larger than the 2 GiB vkshade reads for OBJ files",
    );
    assert!(checked.peak < 256 * MIB, "{} MiB", checked.peak / MIB);

    let zeros = dir.path().join("zeros.obj");
    std::fs::File::create(&zeros)
        .unwrap()
        .set_len(3 << 29)
        .unwrap();
    let checked = check(&scene_with_obj(dir.path(), "zeros", "zeros.obj"));
    assert_refused(
        &checked,
        "zeros.obj:1: the line is longer than 16 MiB, the longest vkshade reads",
    );
    assert!(checked.peak < 256 * MIB, "{} MiB", checked.peak / MIB);
}

/// Writes an OBJ of about `target` bytes: an n × n grid of vertices, two triangles per cell.
fn grid_obj(path: &Path, target: u64) -> u64 {
    // About 30 bytes per vertex and 2 × 25 per cell.
    let n = ((target as f64 / 80.0).sqrt()) as usize;
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    for j in 0..n {
        for i in 0..n {
            writeln!(
                f,
                "v {:.6} {:.6} {:.6}",
                i as f64 / n as f64,
                j as f64 / n as f64,
                ((i * 7 + j * 13) % 100) as f64 / 1000.0
            )
            .unwrap();
        }
    }
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let a = j * n + i + 1;
            let (b, c) = (a + 1, a + n);
            writeln!(f, "f {a} {b} {}\nf {a} {} {c}", c + 1, c + 1).unwrap();
        }
    }
    f.flush().unwrap();
    drop(f);
    std::fs::metadata(path).unwrap().len()
}

/// Loading an OBJ takes memory in proportion to its mesh, less than the file's size (reading it
/// whole and decoding it held the file two to three times over).
#[test]
fn an_obj_loads_in_less_memory_than_its_size() {
    let dir = tempfile::tempdir().unwrap();
    let tiny = scene_with_obj(dir.path(), "tiny", "tiny.obj");
    grid_obj(&dir.path().join("tiny.obj"), 1000);
    let baseline = check(&tiny);
    assert_eq!(baseline.code, Some(0), "{}", baseline.stderr);
    let size = grid_obj(&dir.path().join("big.obj"), 96 * MIB);
    let checked = check(&scene_with_obj(dir.path(), "big", "big.obj"));
    assert_eq!(checked.code, Some(0), "{}", checked.stderr);
    let used = checked.peak.saturating_sub(baseline.peak);
    assert!(
        used < size,
        "{} MiB for an OBJ of {} MiB",
        used / MIB,
        size / MIB
    );
}

/// 1000 `mtllib` lines of one MTL read it once (it was parsed 1000 times, gigabytes); 300 000
/// `usemtl` runs of distinct names load in linear time (a list of the names was searched for each).
#[test]
fn many_mtllib_and_usemtl_lines_cost_what_one_does() {
    let dir = tempfile::tempdir().unwrap();
    let mut mtl = String::new();
    let mut i = 0;
    while mtl.len() < 449 << 10 {
        mtl.push_str(&format!(
            "newmtl m{i}\nKa 0.1 0.1 0.1\nKd 0.5 0.5 0.5\nKs 0.2 0.2 0.2\nNs 20\nillum 2\n"
        ));
        i += 1;
    }
    std::fs::write(dir.path().join("big.mtl"), &mtl).unwrap();
    let mut obj = "mtllib big.mtl\n".repeat(1000);
    obj.push_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m1\nf 1 2 3\n");
    std::fs::write(dir.path().join("libs.obj"), obj).unwrap();
    let checked = check(&scene_with_obj(dir.path(), "libs", "libs.obj"));
    assert_eq!(checked.code, Some(0), "{}", checked.stderr);
    assert!(checked.peak < 256 * MIB, "{} MiB", checked.peak / MIB);

    let mut obj = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    for i in 0..300_000 {
        obj.push_str(&format!("usemtl m{i}\nf 1 2 3\n"));
    }
    std::fs::write(dir.path().join("runs.obj"), obj).unwrap();
    let checked = check(&scene_with_obj(dir.path(), "runs", "runs.obj"));
    assert_eq!(checked.code, Some(0), "{}", checked.stderr);
    // Quadratic, this was 4.5e10 string comparisons: many minutes.
    assert!(
        checked.took < Duration::from_secs(120),
        "{:?}",
        checked.took
    );
}

/// The same 100 000 triangles with an `o` line before each, and in one part: the parts of one
/// material are drawn as one, so the first takes less than twice the memory of the second (it
/// was 12 times as much; measured in a release build: 1.5 times).
#[test]
fn a_part_per_triangle_costs_what_one_part_does() {
    let dir = tempfile::tempdir().unwrap();
    let mut vertices = String::new();
    for i in 0..100_000 {
        let (x, y) = (
            (i % 316) as f64 / 158.0 - 1.0,
            (i / 316) as f64 / 158.0 - 1.0,
        );
        vertices.push_str(&format!(
            "v {x} {y} 0\nv {} {y} 0\nv {x} {} 0\n",
            x + 0.005,
            y + 0.005
        ));
    }
    let mut split = vertices.clone();
    let mut whole = vertices;
    for i in 0..100_000 {
        let (a, b, c) = (3 * i + 1, 3 * i + 2, 3 * i + 3);
        split.push_str(&format!("o t{i}\nf {a} {b} {c}\n"));
        whole.push_str(&format!("f {a} {b} {c}\n"));
    }
    std::fs::write(dir.path().join("split.obj"), split).unwrap();
    std::fs::write(dir.path().join("whole.obj"), whole).unwrap();
    let out = dir.path().join("out.png");
    let one = render(&scene_with_obj(dir.path(), "whole", "whole.obj"), &out);
    assert_eq!(one.code, Some(0), "{}", one.stderr);
    let many = render(&scene_with_obj(dir.path(), "split", "split.obj"), &out);
    assert_eq!(many.code, Some(0), "{}", many.stderr);
    eprintln!(
        "a part per triangle: {} MiB, {:?}; one part: {} MiB, {:?}",
        many.peak / MIB,
        many.took,
        one.peak / MIB,
        one.took
    );
    assert!(
        many.peak < one.peak * 2,
        "{} MiB with a part per triangle, {} MiB in one part",
        many.peak / MIB,
        one.peak / MIB
    );
}

/// A scene of 60 000 small objects (7 MB of TOML): each object's buffers share memory blocks,
/// and its tables are read into ordered maps (about 20 KB an object went to allocations of a
/// page each and to B-tree nodes; 1.2 GB in all).
#[test]
fn a_scene_of_sixty_thousand_objects_renders_in_bounded_memory() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from(
        "[image]\nwidth = 128\nheight = 128\n[camera]\neye = [0, 0, 60]\nfar = 1000\n\
         [[lights]]\nkind = \"directional\"\ndirection = [-1, -1, -1]\n",
    );
    for i in 0..60_000u32 {
        let at = |k: u32| (i.wrapping_mul(2654435761).rotate_left(k) % 4000) as f64 / 100.0 - 20.0;
        text.push_str(&format!(
            "[[objects]]\nname = \"o{i}\"\nmesh = {{ cube = {{ size = 0.5 }} }}\n\
             transform = {{ translate = [{:.3}, {:.3}, {:.3}] }}\n",
            at(0),
            at(11),
            at(22)
        ));
    }
    let scene = dir.path().join("many.toml");
    std::fs::write(&scene, &text).unwrap();
    let rendered = render(&scene, &dir.path().join("many.png"));
    assert_eq!(rendered.code, Some(0), "{}", rendered.stderr);
    assert!(
        rendered.peak < 700 * MIB,
        "{} MiB for 60 000 objects",
        rendered.peak / MIB
    );
}
