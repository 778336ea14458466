//! The layers of the house (README, "Architecture"), held by the code's own `crate::` paths: each
//! module names only the modules its layer may know, nothing above `gpu/` holds `unsafe` code or
//! a Vulkan type, and no library error names a command-line flag (the CLI words those).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Below every layer: escaping text for messages, reading files within a limit, numbers as f32
/// holds them and the numbers the shaders share, which any module may use (but
/// `shading/variant.rs`, which may use nothing).
const FOUNDATION: &[&str] = &["escape", "files", "numbers", "shader_constants"];

/// Which top-level modules each module may use (besides itself, and the [`FOUNDATION`]). The tools may use each other,
/// without cycles (checked separately).
fn allowed(module: &str) -> Option<&'static [&'static str]> {
    const TOOLS: &[&str] = &[
        "host",
        "image",
        "mesh",
        "shading",
        "scene",
        "gpu",
        "shader_compiler",
        "shader_messages",
        "user_shader",
        "render",
        "tiles",
        "batch",
        "bench",
        "figures",
        "gallery",
        "grade",
        "interrupt",
        "shard",
        "study",
        "explore",
        "suite",
    ];
    Some(match module {
        "host" | "interrupt" | "shard" | "shading_variant" | "escape" | "files" | "numbers"
        | "shader_constants" => &[],
        "image" | "mesh" | "gpu" => &["host"],
        "shader_messages" | "shader_compiler" => &["shader_compiler", "shader_messages"],
        "shading" => &["mesh", "host"],
        "scene" => &["shading", "mesh", "host"],
        "user_shader" => &[
            "gpu",
            "shading",
            "mesh",
            "shader_compiler",
            "shader_messages",
            "host",
        ],
        "render" => &[
            "gpu",
            "shading",
            "mesh",
            "scene",
            "image",
            "user_shader",
            "host",
        ],
        "tiles" | "batch" | "bench" | "figures" | "gallery" | "grade" | "study" | "explore"
        | "suite" => TOOLS,
        _ => return None,
    })
}

/// The top-level module a source file belongs to (`src/render/frame.rs` → `render`).
fn module_of(relative: &str) -> Option<String> {
    let rest = relative.strip_prefix("src/")?;
    let first = rest.split('/').next()?;
    Some(first.trim_end_matches(".rs").to_string())
}

/// The code of a file without its comments (line comments and doc comments).
fn code_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines().enumerate().filter_map(|(i, line)| {
        let code = line.split("//").next().unwrap_or("");
        (!code.trim().is_empty()).then_some((i + 1, code))
    })
}

/// Whether `code` names the path `prefix` (`vk::`, `ash::`) as a whole word.
fn names_path(code: &str, prefix: &str) -> bool {
    code.match_indices(prefix).any(|(at, _)| {
        code[..at]
            .chars()
            .next_back()
            .is_none_or(|c| !(c.is_ascii_alphanumeric() || c == '_'))
    })
}

/// The top-level modules a file's code names through `crate::`.
fn uses(text: &str) -> BTreeMap<String, usize> {
    let mut found = BTreeMap::new();
    for (line, code) in code_lines(text) {
        for (at, _) in code.match_indices("crate::") {
            let name: String = code[at + 7..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                found.entry(name).or_insert(line);
            }
        }
    }
    found
}

/// Every rule `files` (path relative to the repository, text) break, one line each.
fn violations(files: &[(String, String)]) -> Vec<String> {
    let mut problems = Vec::new();
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (path, text) in files {
        let Some(module) = module_of(path) else {
            continue;
        };
        if matches!(module.as_str(), "main" | "cli" | "lib") {
            continue; // the command line knows everything; lib.rs lists the modules
        }
        // shading/variant.rs is included by build.rs: it may use nothing of the crate at all.
        let rules_of = if path.ends_with("shading/variant.rs") {
            "shading_variant"
        } else {
            &module
        };
        let Some(may) = allowed(rules_of) else {
            problems.push(format!(
                "{path}: module `{module}` is in no layer (tests/layers.rs)"
            ));
            continue;
        };
        for (used, line) in uses(text) {
            if used == module && rules_of != "shading_variant" {
                continue;
            }
            graph
                .entry(module.clone())
                .or_default()
                .insert(used.clone());
            let foundation = FOUNDATION.contains(&used.as_str()) && rules_of != "shading_variant";
            if !may.contains(&used.as_str()) && !foundation {
                problems.push(format!(
                    "{path}:{line}: `{module}` uses `crate::{used}`, which its layer may not know"
                ));
            }
        }
        if module != "gpu" {
            for (line, code) in code_lines(text) {
                let words: Vec<&str> = code
                    .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == ':'))
                    .collect();
                if words.contains(&"unsafe")
                    || names_path(code, "vk::")
                    || names_path(code, "ash::")
                {
                    problems.push(format!(
                        "{path}:{line}: unsafe code or a Vulkan type above gpu/: {}",
                        code.trim()
                    ));
                }
            }
        }
        for (line, code) in code_lines(text) {
            if code.trim_start().starts_with("#[error(") && code.contains("--") {
                problems.push(format!(
                    "{path}:{line}: a library error names a command-line flag: {}",
                    code.trim()
                ));
            }
        }
    }
    // No cycles between modules (the tools may use each other, in one direction).
    for start in graph.keys() {
        let mut stack: Vec<(String, Vec<String>)> = vec![(start.clone(), vec![start.clone()])];
        while let Some((at, path)) = stack.pop() {
            for next in graph.get(&at).into_iter().flatten() {
                if next == start {
                    problems.push(format!("a cycle: {} -> {start}", path.join(" -> ")));
                } else if !path.contains(next) && path.len() < 12 {
                    let mut longer = path.clone();
                    longer.push(next.clone());
                    stack.push((next.clone(), longer));
                }
            }
        }
    }
    problems.sort();
    problems.dedup();
    problems
}

fn sources(dir: &Path, root: &Path, out: &mut Vec<(String, String)>) {
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            sources(&path, root, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let relative = path.strip_prefix(root).unwrap().display().to_string();
            out.push((relative, std::fs::read_to_string(&path).unwrap()));
        }
    }
}

#[test]
fn every_module_knows_only_the_layers_below_it() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    sources(&root.join("src"), root, &mut files);
    assert!(files.len() > 40, "{} files", files.len());
    let problems = violations(&files);
    assert!(
        problems.is_empty(),
        "the layers are broken:\n{}",
        problems.join("\n")
    );
}

#[test]
fn a_forbidden_import_a_vulkan_type_a_flag_or_a_cycle_is_caught() {
    let file = |path: &str, text: &str| (path.to_string(), text.to_string());
    let clean = [file(
        "src/gpu/frame.rs",
        "use super::device::Device;\nunsafe fn f() {}\n",
    )];
    assert!(violations(&clean).is_empty(), "{:?}", violations(&clean));
    let cases = [
        (
            file("src/gpu/frame.rs", "use crate::scene::Scene;\n"),
            "`gpu` uses `crate::scene`",
        ),
        (
            file("src/shading/reference.rs", "use crate::scene::Scene;\n"),
            "`shading` uses `crate::scene`",
        ),
        (
            file(
                "src/render/mod.rs",
                "let r = crate::tiles::regions(1, 1, 1);\n",
            ),
            "`render` uses `crate::tiles`",
        ),
        (
            file("src/mesh/obj.rs", "    let x = unsafe { y() };\n"),
            "unsafe code or a Vulkan type above gpu/",
        ),
        (
            file("src/render/frame.rs", "fn f(p: vk::Pipeline) {}\n"),
            "unsafe code or a Vulkan type above gpu/",
        ),
        (
            file("src/render/frame.rs", "use ash::vk;\n"),
            "unsafe code or a Vulkan type above gpu/",
        ),
        (
            file("src/render/options.rs", "    #[error(\"use --aov\")]\n"),
            "names a command-line flag",
        ),
        (
            file("src/shading/variant.rs", "use crate::shading::Light;\n"),
            "`shading` uses `crate::shading`",
        ),
    ];
    for (bad, says) in cases {
        let problems = violations(&[bad]);
        assert!(
            problems.iter().any(|p| p.contains(says)),
            "{says}: {problems:?}"
        );
    }
    // Comments do not count, nor names that merely end in the letters.
    assert!(violations(&[file("src/gpu/mod.rs", "// crate::scene::Scene\n")]).is_empty());
    let hash = file("src/render/mod.rs", "impl std::hash::Hash for Key {}\n");
    assert!(violations(&[hash]).is_empty());
    // Two tools that use each other make a cycle.
    let cycle = [
        file("src/batch.rs", "use crate::bench::x;\n"),
        file("src/bench/mod.rs", "use crate::batch::y;\n"),
    ];
    assert!(violations(&cycle).iter().any(|p| p.contains("a cycle")));
}
