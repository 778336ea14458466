//! The layers of the house (README, "Architecture"), held by the code's own `crate::` paths: each
//! module names only the modules its layer may know, nothing above `gpu/` holds `unsafe` code or
//! a Vulkan type, and no library error names a command-line flag (the CLI words those). Inside
//! a module folder the files use each other without a circle, and no file grows past
//! [`MAX_CODE_LINES`].

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Below every layer: escaping text for messages, reading files within a limit, numbers as f32
/// holds them and the numbers the shaders share, which any module may use (but
/// `shading/variant_key.rs`, which may use nothing).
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
        // shading/variant_key.rs is included by build.rs: it may use nothing of the crate at all.
        let rules_of = if path.ends_with("shading/variant_key.rs") {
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
            file("src/shading/variant_key.rs", "use crate::shading::Light;\n"),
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

/// The most code lines a file of `src/` may have: lines with code on them, not counting
/// comments, blank lines, `#[cfg(test)]` items and `tests.rs` files. A file that outgrows it
/// holds more than one concern and becomes a folder.
const MAX_CODE_LINES: usize = 700;

/// `text` with its `#[cfg(test)]` items blanked (each line kept, emptied, so line numbers hold):
/// the attribute, and the item after it up to its `;` or the `}` that closes it at its own
/// indentation.
fn without_tests(text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let mut kept = Vec::with_capacity(lines.len());
    let mut i = 0;
    while i < lines.len() {
        if lines[i].trim() != "#[cfg(test)]" {
            kept.push(lines[i]);
            i += 1;
            continue;
        }
        let indent = |l: &str| l.len() - l.trim_start().len();
        let start = i;
        let item = i + 1;
        let mut end = item;
        let opens = lines.get(item).is_some_and(|l| {
            let code = l.split("//").next().unwrap_or("").trim_end();
            code.ends_with('{')
        });
        if opens {
            let at = indent(lines[item]);
            end = item + 1;
            while end < lines.len()
                && !(indent(lines[end]) == at && lines[end].trim_start().starts_with('}'))
            {
                end += 1;
            }
        }
        let end = end.min(lines.len() - 1);
        kept.extend(std::iter::repeat_n("", end + 1 - start));
        i = end + 1;
    }
    kept.join("\n")
}

/// How many code lines `path`'s `text` has (see [`MAX_CODE_LINES`]); 0 for a `tests.rs`.
fn code_line_count(path: &str, text: &str) -> usize {
    if path.ends_with("/tests.rs") {
        return 0;
    }
    let code = without_tests(text);
    let mut count = 0;
    let mut in_block_comment = false;
    for line in code.lines() {
        let mut line = line.trim();
        if in_block_comment {
            match line.find("*/") {
                Some(at) => {
                    line = line[at + 2..].trim();
                    in_block_comment = false;
                }
                None => continue,
            }
        }
        if let Some(rest) = line.strip_prefix("/*") {
            in_block_comment = !rest.contains("*/");
            continue;
        }
        let code = line.split("//").next().unwrap_or("");
        if !code.trim().is_empty() {
            count += 1;
        }
    }
    count
}

/// Every file of `files` over [`MAX_CODE_LINES`], one line each.
fn oversized(files: &[(String, String)]) -> Vec<String> {
    let mut problems: Vec<String> = files
        .iter()
        .filter(|(path, _)| path.starts_with("src/"))
        .filter_map(|(path, text)| {
            let count = code_line_count(path, text);
            (count > MAX_CODE_LINES).then(|| {
                format!(
                    "{path}: {count} code lines, more than {MAX_CODE_LINES}: split it by concern"
                )
            })
        })
        .collect();
    problems.sort();
    problems
}

/// The module path of a source file (`src/render/frame.rs` → `["render", "frame"]`,
/// `src/image/compare/mod.rs` → `["image", "compare"]`), `None` for the crate roots.
fn module_path(relative: &str) -> Option<Vec<String>> {
    let rest = relative.strip_prefix("src/")?.strip_suffix(".rs")?;
    let mut segments: Vec<String> = rest.split('/').map(str::to_string).collect();
    if segments.last().is_some_and(|s| s == "mod") {
        segments.pop();
    }
    if segments.is_empty() || (segments.len() == 1 && matches!(&*segments[0], "lib" | "main")) {
        return None;
    }
    Some(segments)
}

/// The first segment of each path a `use` tree or path names after `prefix` (`super::`,
/// `crate::render::`) in `code`, with the byte offset of the match: `super::{a::X, b}` names
/// `a` and `b`, `super::c::Y` names `c`.
fn first_segments(code: &str, prefix: &str) -> Vec<(usize, String)> {
    let word = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    let mut found = Vec::new();
    for (at, _) in code.match_indices(prefix) {
        let before = code[..at].chars().next_back();
        if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_' || c == ':') {
            continue; // `super::super::`, or a longer name ending in the prefix
        }
        let rest = code[at + prefix.len()..].trim_start();
        if let Some(group) = rest.strip_prefix('{') {
            // The items of the group at its top level, up to the brace that closes it.
            let (mut depth, mut item_start) = (0usize, true);
            for (i, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => item_start = true,
                    c if c.is_whitespace() => {}
                    _ => {
                        if item_start && depth == 0 {
                            found.push((at, word(&group[i..])));
                        }
                        item_start = false;
                    }
                }
            }
        } else {
            found.push((at, word(rest)));
        }
    }
    found.retain(|(_, name)| !name.is_empty());
    found
}

/// The uses between the files of one module folder: (folder, from, to, line) for each file that
/// names a sibling file or folder through `super::` or `crate::` (a folder's `mod.rs` is its
/// face, which declares its files; what it names of them is not counted).
fn sibling_uses(files: &[(String, String)]) -> Vec<(String, String, String, usize)> {
    let modules: BTreeSet<Vec<String>> = files.iter().filter_map(|(p, _)| module_path(p)).collect();
    let mut uses = Vec::new();
    for (path, text) in files {
        let Some(module) = module_path(path) else {
            continue;
        };
        if module.len() < 2 {
            continue; // the top-level modules: `violations` checks those
        }
        let parent = &module[..module.len() - 1];
        let code: String = without_tests(text)
            .lines()
            .map(|l| l.split("//").next().unwrap_or(""))
            .collect::<Vec<_>>()
            .join("\n");
        let line_of = |at: usize| code[..at].matches('\n').count() + 1;
        let mut named = first_segments(&code, "super::");
        let crate_prefix = format!("crate::{}::", parent.join("::"));
        named.extend(first_segments(&code, &crate_prefix));
        for (at, name) in named {
            let mut target = parent.to_vec();
            target.push(name.clone());
            if target != module && modules.contains(&target) {
                uses.push((
                    parent.join("/"),
                    module[module.len() - 1].clone(),
                    name,
                    line_of(at),
                ));
            }
        }
    }
    uses.sort();
    uses.dedup_by(|a, b| (&a.0, &a.1, &a.2) == (&b.0, &b.1, &b.2));
    uses
}

/// Uses between the files of a folder that close a circle and are known, each with what ends
/// it. Each entry goes when its use does (the test fails on an entry that no longer matches).
/// None today.
const KNOWN_FILE_CIRCLES: &[(&str, &str, &str)] = &[];

/// Every circle of uses between the files of one folder (beyond the `allowed` uses), one line
/// each, and each allowed use that is no longer there.
fn file_circles(files: &[(String, String)], allowed: &[(&str, &str, &str)]) -> Vec<String> {
    let uses = sibling_uses(files);
    let mut problems = Vec::new();
    for (folder, from, to) in allowed {
        if !uses.iter().any(|(f, a, b, _)| {
            (f, a, b) == (&folder.to_string(), &from.to_string(), &to.to_string())
        }) {
            problems.push(format!(
                "src/{folder}/{from}.rs no longer uses {to}: remove its entry from KNOWN_FILE_CIRCLES"
            ));
        }
    }
    let mut graph: BTreeMap<(&str, &str), BTreeMap<&str, usize>> = BTreeMap::new();
    for (folder, from, to, line) in &uses {
        if allowed.contains(&(folder.as_str(), from.as_str(), to.as_str())) {
            continue;
        }
        graph.entry((folder, from)).or_default().insert(to, *line);
    }
    for &(folder, start) in graph.keys() {
        let mut stack: Vec<Vec<&str>> = vec![vec![start]];
        while let Some(path) = stack.pop() {
            let at = path[path.len() - 1];
            for (&next, _) in graph.get(&(folder, at)).into_iter().flatten() {
                if next == start {
                    let line = graph[&(folder, start)][path.get(1).copied().unwrap_or(start)];
                    problems.push(format!(
                        "src/{folder}/{start}.rs:{line}: a circle between the files of src/{folder}/: {} -> {start}",
                        path.join(" -> ")
                    ));
                } else if !path.contains(&next) && path.len() < 12 {
                    let mut longer = path.clone();
                    longer.push(next);
                    stack.push(longer);
                }
            }
        }
    }
    problems.sort();
    problems.dedup();
    problems
}

#[test]
fn no_source_file_is_over_the_code_line_limit() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    sources(&root.join("src"), root, &mut files);
    let problems = oversized(&files);
    assert!(
        problems.is_empty(),
        "files too long:\n{}",
        problems.join("\n")
    );
}

#[test]
fn the_files_of_a_module_folder_use_each_other_without_a_circle() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    sources(&root.join("src"), root, &mut files);
    let problems = file_circles(&files, KNOWN_FILE_CIRCLES);
    assert!(
        problems.is_empty(),
        "circles inside folders:\n{}",
        problems.join("\n")
    );
}

#[test]
fn a_long_file_or_a_circle_between_the_files_of_a_folder_is_caught() {
    let file = |path: &str, text: &str| (path.to_string(), text.to_string());
    // Code lines: comments, blank lines and test items do not count.
    let code = "fn f() {\n    let x = 1; // one\n}\n";
    let body = code.repeat(MAX_CODE_LINES / 3);
    let tests = "#[cfg(test)]\nmod tests {\n    fn t() {}\n}\n".repeat(50);
    let at_limit = format!("// a comment\n\n/* a\n block */\n{body}{tests}");
    assert_eq!(
        code_line_count("src/a.rs", &at_limit),
        MAX_CODE_LINES / 3 * 3
    );
    assert!(oversized(&[file("src/a.rs", &at_limit)]).is_empty());
    let over = format!("{body}fn g() {{}}\nfn h() {{}}\n");
    let problems = oversized(&[file("src/mesh/big.rs", &over)]);
    assert!(
        problems
            .iter()
            .any(|p| p.starts_with("src/mesh/big.rs: 701 code lines")),
        "{problems:?}"
    );
    assert!(oversized(&[file("src/mesh/obj/tests.rs", &over)]).is_empty());

    // Two files of one folder that use each other, through `super::` or `crate::`.
    let circle = [
        file("src/mesh/mod.rs", "mod a;\nmod b;\npub use a::A;\n"),
        file("src/mesh/a.rs", "use super::{Mesh, b::B};\n"),
        file("src/mesh/b.rs", "fn f() -> crate::mesh::a::A { todo!() }\n"),
    ];
    let problems = file_circles(&circle, &[]);
    assert!(
        problems
            .iter()
            .any(|p| p.contains("a circle between the files of src/mesh/: a -> b -> a")),
        "{problems:?}"
    );
    // A circle through a third file, with a use written across lines.
    let three = [
        file("src/render/a.rs", "use super::{\n    b::B,\n};\n"),
        file("src/render/b.rs", "use super::c::C;\n"),
        file("src/render/c.rs", "fn f() { super::a::g() }\n"),
    ];
    assert!(
        file_circles(&three, &[])
            .iter()
            .any(|p| p.contains("a -> b -> c -> a"))
    );
    // One direction only, the folder's mod.rs, a test module and a comment are no circle.
    let fine = [
        file("src/mesh/mod.rs", "mod a;\nmod b;\nuse a::A;\nuse b::B;\n"),
        file(
            "src/mesh/a.rs",
            "use super::b::B;\nuse super::Mesh;\n// super::b::x\n",
        ),
        file(
            "src/mesh/b.rs",
            "use super::Mesh;\n#[cfg(test)]\nmod tests {\n    use super::super::a::A;\n    use crate::mesh::a::A;\n}\n",
        ),
    ];
    assert!(
        file_circles(&fine, &[]).is_empty(),
        "{:?}",
        file_circles(&fine, &[])
    );
    // An allowed use closes no circle, and an allowed use that is gone is reported.
    assert!(file_circles(&circle, &[("mesh", "b", "a")]).is_empty());
    let gone = file_circles(&fine, &[("mesh", "b", "a")]);
    assert!(
        gone.iter().any(|p| p.contains("no longer uses a")),
        "{gone:?}"
    );
}
