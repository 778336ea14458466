//! build.rs as a shader compiler: run the compiled build script on copies of `shaders/` with
//! deliberate mistakes and check that it fails like a compiler (exit 1, `file:line:col: error:`
//! naming the original file, also through an include), not with a panic.

use std::path::{Path, PathBuf};
use std::process::Output;

/// The newest compiled build script of this package (target/<profile>/build/vkshade-*/).
fn build_script() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let profile_dir = exe.parent().and_then(Path::parent).unwrap();
    std::fs::read_dir(profile_dir.join("build"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with("vkshade-"))
        .map(|e| e.path().join("build-script-build"))
        .filter(|p| p.exists())
        .max_by_key(|p| p.metadata().and_then(|m| m.modified()).ok())
        .expect("the compiled build script")
}

/// A copy of `shaders/` in a temporary folder, with `edit` applied to file `name`.
fn broken_copy(name: &str, edit: impl Fn(&str) -> String) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let shaders = dir.path().join("shaders");
    std::fs::create_dir(&shaders).unwrap();
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    for entry in std::fs::read_dir(source).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let file = path.file_name().unwrap().to_string_lossy().into_owned();
        let text = if file == name { edit(&text) } else { text };
        std::fs::write(shaders.join(file), text).unwrap();
    }
    std::fs::create_dir(dir.path().join("out")).unwrap();
    dir
}

fn compile(dir: &Path) -> Output {
    std::process::Command::new(build_script())
        .current_dir(dir)
        .env("OUT_DIR", dir.join("out"))
        .env("VKSHADE_SHADER_DIR", "shaders")
        .output()
        .unwrap()
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .expect("needle")
        + 1
}

#[test]
fn intact_shaders_compile() {
    let dir = broken_copy("none", str::to_string);
    let out = compile(dir.path());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.path().join("out/shaders.rs").exists());
}

#[test]
fn an_error_in_an_included_file_names_that_file_and_line() {
    let needle = "return material.ka.rgb * frame.ambient.rgb;";
    let original = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders/lighting.glsl"),
    )
    .unwrap();
    let line = line_of(&original, needle);
    let dir = broken_copy("lighting.glsl", |t| {
        t.replace(needle, "return material.ka.rgb * frame.ambiant.rgb;")
    });
    let out = compile(dir.path());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!("shaders/lighting.glsl:{line}:")),
        "{err}"
    );
    assert!(
        err.contains("error: 'frame' has no member 'ambiant' (did you mean 'ambient'?)"),
        "{err}"
    );
    assert!(
        err.contains("frame.ambiant.rgb"),
        "the source line is quoted: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    // Reported once, although two stages include the file.
    assert_eq!(err.matches("has no member 'ambiant'").count(), 1, "{err}");
}

#[test]
fn an_error_in_a_stage_file_names_it() {
    let dir = broken_copy("vertex_lit.frag", |t| {
        t.replace("out_color = vec4(v_shade, 1.0);", "out_color = v_shade;")
    });
    let out = compile(dir.path());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("shaders/vertex_lit.frag:"), "{err}");
}

#[test]
fn a_missing_include_names_the_including_line() {
    let dir = broken_copy("fragment_lit.frag", |t| {
        t.replace("#include \"lighting.glsl\"", "#include \"lightning.glsl\"")
    });
    let out = compile(dir.path());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("shaders/fragment_lit.frag:4:1: error: cannot include"),
        "{err}"
    );
}

/// A file of `shaders/` and how to change it.
type Edit<'a> = (&'a str, &'a dyn Fn(&str) -> String);

/// A copy of `shaders/` with several files edited.
fn broken_copies(edits: &[Edit]) -> tempfile::TempDir {
    let dir = broken_copy("none", str::to_string);
    for (name, edit) in edits {
        let path = dir.path().join("shaders").join(name);
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::write(&path, edit(&text)).unwrap();
    }
    dir
}

#[test]
fn a_compute_stage_that_differs_from_the_rust_side_fails_the_build() {
    // Each a number written on the GLSL side alone: a workgroup the renderer does not dispatch,
    // push constants it does not push, a binding outside the set it makes.
    let dir = broken_copies(&[
        ("vertex_lighting.comp", &|t: &str| {
            t.replace(
                "layout(local_size_x = PRELIGHT_GROUP) in;",
                "layout(local_size_x = 128) in;",
            )
        }),
        ("outline_cull.comp", &|t: &str| {
            t.replace(
                "    uint triangle_count;\n",
                "    uint triangle_count;\n    uint extra;\n",
            )
        }),
        ("outline_pack.comp", &|t: &str| {
            t.replace("binding = OUTLINE_COMMAND_BINDING", "binding = 8")
        }),
        // The per-pixel path's tag, pushed to vertex and fragment stages.
        ("surface.glsl", &|t: &str| {
            t.replace("    uint tag;", "    uint tag;\n    uint extra;")
        }),
    ]);
    let out = compile(dir.path());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    for expected in [
        "shaders/vertex_lighting.comp: error: the workgroup size is [128, 1, 1], the Rust side dispatches groups of [64, 1, 1]",
        "shaders/outline_cull.comp: error: the push constants `pass` are 16 bytes, the Rust side pushes 12",
        "shaders/outline_pack.comp: error: the storage buffer `draw` is at set 2, binding 8; the Rust side binds 8 storage buffers at set 2",
        "(src/shader_constants.rs, COMPUTE_STAGES: change both sides)",
        "shaders/per_pixel_lit.frag: error: the push constants `part` are 8 bytes, the Rust side pushes 4",
        "(src/shader_constants.rs, DRAW_PUSH_CONSTANTS: change both sides)",
    ] {
        assert!(err.contains(expected), "{expected}\nnot in:\n{err}");
    }
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn the_shared_numbers_come_from_the_rust_side_alone() {
    use vkshade::shader_constants::{INTERFACE_DEFINES, PASS_DEFINES};
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut twice = Vec::new();
    for entry in std::fs::read_dir(&source).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        for (name, _) in INTERFACE_DEFINES.iter().chain(PASS_DEFINES) {
            if text
                .lines()
                .any(|l| l.split_whitespace().take(2).eq(["#define", name]))
            {
                twice.push(format!("{}: {name}", path.display()));
            }
        }
        // No compute stage names a workgroup size or a binding of set 2 by a literal number.
        if path.extension().is_none_or(|e| e != "comp") {
            continue;
        }
        for line in text
            .lines()
            .filter(|l| l.trim_start().starts_with("layout("))
        {
            let literal = |key: &str| {
                line.split(key).nth(1).is_some_and(|rest| {
                    rest.trim_start_matches([' ', '='])
                        .starts_with(|c: char| c.is_ascii_digit())
                })
            };
            if literal("local_size_x") || (line.contains("set = 2") && literal("binding")) {
                twice.push(format!("{}: {line}", path.display()));
            }
        }
    }
    assert!(
        twice.is_empty(),
        "defined in src/shader_constants.rs and again in shaders/: {twice:#?}"
    );
    // The header a student's shader includes is what build.rs wrote from them.
    let (_, header) = vkshade::user_shader::BUILTIN_SOURCES
        .iter()
        .find(|(name, _)| *name == "constants.glsl")
        .expect("constants.glsl is built in");
    assert!(header.contains("#define MAX_LIGHTS 16\n"), "{header}");
    assert!(
        header.contains("#define MIN_LIGHT_DISTANCE 1e-6\n"),
        "{header}"
    );
}
