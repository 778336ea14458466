//! GLSL → naga → validated SPIR-V, with `#include` expansion and compiler-style error messages.
//!
//! One copy of this logic serves two users: `build.rs` includes this file
//! (`#[path = "src/shader_compiler.rs"] mod shader_compiler;`) to compile vkshade's own shaders at
//! build time, and the library exposes it as [`crate::shader_compiler`] to compile students'
//! shaders at run time ([`crate::user_shader`]). It depends on nothing but naga, std,
//! `shader_messages` (compiler messages in plain words; strsim for its suggestions) and
//! two small files build.rs includes too (`crate::files`, `crate::escape`: std and libc).
//!
//! * `#include "file.glsl"` is expanded here (naga's GLSL front end has none). Each file is
//!   included once per stage. An include is looked for beside the including file first, then
//!   among the *built-in* sources given to [`compile_with`] (vkshade's headers, embedded into the
//!   binary); a built-in file's own includes are built-ins.
//! * Includes stay inside the folder of the stage being compiled (the *root*): a relative name
//!   whose `..` would climb above it, an absolute name, or a symbolic link that leads out of it
//!   is refused, and every file is read through [`crate::files`] (regular files only, at most
//!   [`crate::files::GLSL`]). Messages quote lines of the root's files and of the built-ins only,
//!   with control characters escaped ([`crate::escape`]).
//! * A line map remembers where every expanded line came from, so that errors name the original
//!   file and line: `shaders/lighting.glsl:42:9: error: …`, then the source line and a caret.
//! * Each module is validated with all of naga's validation flags, then written as SPIR-V 1.3
//!   *without* naga's Y flip (vkshade's projection matrix does that itself), with debug names.

use std::path::{Path, PathBuf};

use naga::front::glsl;
use naga::valid::{Capabilities, ValidationFlags, Validator};

use crate::shader_messages;

/// Built-in sources are named `<vkshade>/shaders/NAME` in messages.
pub const BUILTIN_ROOT: &str = "<vkshade>/shaders";

/// One line of the expanded source: which file and line it came from.
#[derive(Clone)]
struct Origin {
    file: PathBuf,
    line: usize,
}

/// A stage's source after `#include` expansion.
struct Expanded {
    text: String,
    origins: Vec<Origin>,
}

/// Expands includes, parses, validates and writes one stage; includes are found beside the
/// including file only.
pub fn compile(
    path: &Path,
    stage: naga::ShaderStage,
    defines: &[(String, String)],
) -> Result<(Vec<u32>, naga::Module), String> {
    compile_with(path, stage, defines, &[])
}

/// Like [`compile`], with `builtins` — (file name, text) pairs — as the fallback for includes
/// not found beside the including file.
pub fn compile_with(
    path: &Path,
    stage: naga::ShaderStage,
    defines: &[(String, String)],
    builtins: &[(&str, &str)],
) -> Result<(Vec<u32>, naga::Module), String> {
    let text = crate::files::read_to_string(path, crate::files::GLSL)
        .map_err(|e| format!("{}: error: {e}", shown(path)))?;
    compile_text(path, &text, stage, defines, builtins, Disk::Beside)
}

/// Like [`compile_with`] for source text that is not a file (a shader sent to a server): `name`
/// names it in messages, and its `#include`s are looked for among `builtins` only, so nothing is
/// read from disk.
pub fn compile_source(
    name: &str,
    text: &str,
    stage: naga::ShaderStage,
    defines: &[(String, String)],
    builtins: &[(&str, &str)],
) -> Result<(Vec<u32>, naga::Module), String> {
    compile_text(Path::new(name), text, stage, defines, builtins, Disk::Never)
}

/// Where includes of a file that is not built in are looked for.
#[derive(Clone, Copy, PartialEq)]
enum Disk {
    /// Beside the including file first, then among the built-ins.
    Beside,
    /// Among the built-ins only.
    Never,
}

fn compile_text(
    path: &Path,
    text: &str,
    stage: naga::ShaderStage,
    defines: &[(String, String)],
    builtins: &[(&str, &str)],
    disk: Disk,
) -> Result<(Vec<u32>, naga::Module), String> {
    let mut expanded = Expanded {
        text: String::new(),
        origins: Vec::new(),
    };
    let mut included = Vec::new();
    let root = Root::of(path);
    expand(
        path,
        text,
        &root,
        &mut expanded,
        &mut included,
        builtins,
        disk,
    )?;

    if let Some(missing) = shader_messages::missing_location(&expanded.text) {
        return Err(format_error(&expanded, missing.span, &missing.message));
    }
    if let Some(at) = too_deep(&expanded.text) {
        let span = naga::Span::new(at as u32, at as u32 + 1);
        let message = format!(
            "brackets nested more than {MAX_NESTING} deep: the compiler's recursion would run out of stack (split the expression with local variables)"
        );
        return Err(format_error(&expanded, span, &message));
    }
    let has_interface = included
        .iter()
        .any(|p| p.file_name().is_some_and(|n| n == "interface.glsl"));
    // naga's parser recurses once (or more) per level of an expression: it runs on a thread of
    // its own with a large stack, so a deep expression within MAX_NESTING fits whatever stack
    // the caller has (a test thread's 2 MiB, say).
    std::thread::scope(|scope| {
        std::thread::Builder::new()
            .name("glsl-compile".into())
            .stack_size(COMPILE_STACK)
            .spawn_scoped(scope, || {
                compile_expanded(path, &expanded, stage, defines, has_interface)
            })
            .map_err(|e| {
                format!(
                    "{}: error: cannot start the compiler's thread: {e}",
                    shown(path)
                )
            })?
            .join()
            .unwrap_or_else(|_| {
                Err(format!(
                    "{}: error: the compiler failed (a panic in naga)",
                    shown(path)
                ))
            })
    })
}

/// The most brackets (`(`, `[`, `{`) a stage may nest, outside comments.
pub const MAX_NESTING: usize = 1000;

/// The stack of the compiler's thread: enough for [`MAX_NESTING`] levels of naga's recursion
/// with room to spare (measured: about 4 KiB per parenthesis in naga 30's front end). Only the
/// pages used are ever touched.
const COMPILE_STACK: usize = 256 << 20;

/// The byte offset of the first bracket nested more than [`MAX_NESTING`] deep in `text`, outside
/// `//` and `/* */` comments, if any.
fn too_deep(text: &str) -> Option<usize> {
    let bytes = text.as_bytes();
    let (mut depth, mut i) = (0usize, 0);
    while i < bytes.len() {
        match bytes[i] {
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if bytes.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i < bytes.len() && !(bytes[i] == b'*' && bytes.get(i + 1) == Some(&b'/')) {
                    i += 1;
                }
                i += 1;
            }
            b'(' | b'[' | b'{' => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Some(i);
                }
            }
            b')' | b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
        i += 1;
    }
    None
}

/// Parses, validates and writes one expanded stage.
fn compile_expanded(
    path: &Path,
    expanded: &Expanded,
    stage: naga::ShaderStage,
    defines: &[(String, String)],
    has_interface: bool,
) -> Result<(Vec<u32>, naga::Module), String> {
    let mut options = glsl::Options::from(stage);
    for (key, value) in defines {
        options.defines.insert(key.clone(), value.clone());
    }
    let module = glsl::Frontend::default()
        .parse(&options, &expanded.text)
        .map_err(|errors| {
            // The first error is the mistake; what naga reports after it mostly follows from it.
            let first = errors.errors.first();
            first.map_or_else(
                || format!("{}: error: the shader did not parse", path.display()),
                |e| {
                    let explained = shader_messages::parse_error(
                        &expanded.text,
                        &e.kind,
                        e.meta,
                        has_interface,
                    );
                    format_error(expanded, explained.span, &explained.message)
                },
            )
        })?;

    let info = Validator::new(ValidationFlags::all(), Capabilities::IMMEDIATES)
        .validate(&module)
        .map_err(|error| {
            if let Some(explained) =
                shader_messages::validation_error(&expanded.text, &module, &error)
            {
                return format_error(expanded, explained.span, &explained.message);
            }
            let mut message = error.as_inner().to_string();
            let mut source: &dyn std::error::Error = error.as_inner();
            while let Some(next) = source.source() {
                message.push_str(": ");
                message.push_str(&next.to_string());
                source = next;
            }
            // The innermost span is where the mistake is (the first is the whole function).
            let span = error
                .spans()
                .last()
                .map(|(span, _)| *span)
                .unwrap_or_default();
            format_error(expanded, span, &message)
        })?;

    let mut spv_options = naga::back::spv::Options {
        lang_version: (1, 3),
        ..Default::default()
    };
    // vkshade flips Y in its projection matrix; naga's flip would turn the image upside down.
    spv_options
        .flags
        .remove(naga::back::spv::WriterFlags::ADJUST_COORDINATE_SPACE);
    // Names of functions and variables stay in the module, whatever the build profile: a test
    // reads them to see which parts of the lighting equation a variant contains.
    spv_options
        .flags
        .insert(naga::back::spv::WriterFlags::DEBUG);
    let words = naga::back::spv::write_vec(&module, &info, &spv_options, None)
        .map_err(|e| format!("{}: error: SPIR-V output: {e}", shown(path)))?;
    Ok((words, module))
}

/// The text of built-in `name`, if there is one.
fn builtin<'a>(builtins: &[(&str, &'a str)], name: &str) -> Option<&'a str> {
    builtins.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

fn is_builtin(path: &Path) -> bool {
    path.starts_with(BUILTIN_ROOT)
}

/// `path` for a message, control characters escaped.
fn shown(path: &Path) -> crate::escape::Shown<'_> {
    crate::escape::path(path)
}

/// The folder includes may not leave: the top-level stage's, as written and canonical.
struct Root {
    dir: PathBuf,
    canonical: Option<PathBuf>,
}

impl Root {
    fn of(stage: &Path) -> Root {
        let dir = stage.parent().unwrap_or(Path::new("")).to_path_buf();
        let canonical = if dir.as_os_str().is_empty() {
            Path::new(".").canonicalize().ok()
        } else {
            dir.canonicalize().ok()
        };
        Root { dir, canonical }
    }

    /// Where `name`, included from a file in folder `from` (inside the root), is: `Err` with the
    /// reason when the name may not be included (absolute, or it climbs above the root).
    fn resolve(&self, from: &Path, name: &str) -> Result<PathBuf, &'static str> {
        use std::path::Component;
        let relative = from.strip_prefix(&self.dir).unwrap_or(Path::new(""));
        let mut inside: Vec<std::ffi::OsString> = relative
            .components()
            .filter_map(|c| match c {
                Component::Normal(n) => Some(n.to_os_string()),
                _ => None,
            })
            .collect();
        for component in Path::new(name).components() {
            match component {
                Component::Normal(n) => inside.push(n.to_os_string()),
                Component::CurDir => {}
                Component::ParentDir => {
                    if inside.pop().is_none() {
                        return Err("it leads out of the shader's folder");
                    }
                }
                Component::RootDir | Component::Prefix(_) => {
                    return Err("an include is a path relative to the including file");
                }
            }
        }
        Ok(inside.iter().fold(self.dir.clone(), |p, c| p.join(c)))
    }

    /// Whether the existing file `path` really is inside the root (no symbolic link out of it).
    fn contains(&self, path: &Path) -> bool {
        match (&self.canonical, path.canonicalize()) {
            (Some(root), Ok(file)) => file.starts_with(root),
            _ => false,
        }
    }
}

/// Appends `text` (the contents of `path`) to `out`, replacing each `#include "x"` line with the
/// file `x`. A file already included in this stage is skipped, so headers need no guards.
fn expand(
    path: &Path,
    text: &str,
    root: &Root,
    out: &mut Expanded,
    included: &mut Vec<PathBuf>,
    builtins: &[(&str, &str)],
    disk: Disk,
) -> Result<(), String> {
    let canonical = if is_builtin(path) || disk == Disk::Never {
        path.to_path_buf()
    } else {
        path.canonicalize().unwrap_or_else(|_| path.to_path_buf())
    };
    if included.contains(&canonical) {
        return Ok(());
    }
    included.push(canonical);
    for (index, line) in text.lines().enumerate() {
        let origin = Origin {
            file: path.to_path_buf(),
            line: index + 1,
        };
        let Some(rest) = line.trim_start().strip_prefix("#include") else {
            out.text.push_str(line);
            out.text.push('\n');
            out.origins.push(origin);
            continue;
        };
        // A comment may follow the file name.
        let rest = rest.split_once("//").map_or(rest, |(before, _)| before);
        let name = rest
            .trim()
            .trim_matches(|c| c == '"' || c == '<' || c == '>');
        let source_line = format!(
            "{:>5} | {}\n      | ^",
            index + 1,
            crate::escape::text(line)
        );
        if name.is_empty() || !rest.trim().starts_with('"') || !rest.trim().ends_with('"') {
            return Err(format!(
                "{}:{}:1: error: write #include \"{}\": the file name goes in double quotes\n{source_line}",
                shown(path),
                index + 1,
                crate::escape::text(if name.is_empty() { "file.glsl" } else { name }),
            ));
        }
        let cannot = |why: &dyn std::fmt::Display| {
            format!(
                "{}:{}:1: error: cannot include \"{}\": {why}\n{source_line}",
                shown(path),
                index + 1,
                crate::escape::text(name),
            )
        };
        let as_builtin = builtin(builtins, name);
        if is_builtin(path) {
            let text =
                as_builtin.ok_or_else(|| cannot(&"no such file among vkshade's shader sources"))?;
            let at = Path::new(BUILTIN_ROOT).join(name);
            expand(&at, text, root, out, included, builtins, disk)?;
            continue;
        }
        if disk == Disk::Never {
            // Source sent as text: its includes are vkshade's own only; nothing is read.
            let text =
                as_builtin.ok_or_else(|| cannot(&"no such file among vkshade's shader sources"))?;
            let at = Path::new(BUILTIN_ROOT).join(name);
            expand(&at, text, root, out, included, builtins, disk)?;
            continue;
        }
        let from = path.parent().unwrap_or(Path::new(""));
        let beside = root.resolve(from, name).map_err(|why| {
            cannot(&format_args!(
                "{why} (includes are looked for beside the shader, inside its folder, and \
                 among vkshade's shader sources)"
            ))
        })?;
        let exists = std::fs::symlink_metadata(&beside).is_ok();
        match as_builtin {
            Some(text) if !exists => {
                let at = Path::new(BUILTIN_ROOT).join(name);
                expand(&at, text, root, out, included, builtins, disk)?;
            }
            None if !exists => return Err(cannot(&not_found(path, name, builtins))),
            _ => {
                if !root.contains(&beside) {
                    return Err(cannot(
                        &"it is a link that leads out of the shader's folder",
                    ));
                }
                let text = crate::files::read_to_string(&beside, crate::files::GLSL)
                    .map_err(|e| cannot(&e))?;
                expand(&beside, &text, root, out, included, builtins, disk)?;
            }
        }
    }
    Ok(())
}

/// Why `name`, included by `path`, was found nowhere: where it was looked for, and the likely
/// intended file.
fn not_found(path: &Path, name: &str, builtins: &[(&str, &str)]) -> String {
    let folder = path.parent().unwrap_or(Path::new("."));
    let mut candidates: Vec<String> = builtins.iter().map(|(n, _)| n.to_string()).collect();
    if let Ok(entries) = std::fs::read_dir(if folder.as_os_str().is_empty() {
        Path::new(".")
    } else {
        folder
    }) {
        candidates.extend(
            entries
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".glsl")),
        );
    }
    let mut message = format!("no such file beside {}", shown(path));
    if !builtins.is_empty() {
        message.push_str(", nor among vkshade's shaders (");
        message.push_str(
            &builtins
                .iter()
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(", "),
        );
        message.push(')');
    }
    if let Some(best) = candidates
        .iter()
        .filter(|c| strsim::damerau_levenshtein(c, name) <= 2)
        .min_by_key(|c| strsim::damerau_levenshtein(c, name))
    {
        message.push_str(&format!(" (did you mean '{}'?)", crate::escape::text(best)));
    }
    message
}

/// `file:line:col: error: message`, then the original source line and a caret under the column.
fn format_error(expanded: &Expanded, span: naga::Span, message: &str) -> String {
    let message = shader_messages::resolve_line_refs(message, |line| {
        expanded.origins.get(line.wrapping_sub(1)).map_or_else(
            || format!("line {line}"),
            |o| format!("{}:{}", shown(&o.file), o.line),
        )
    });
    let message = crate::escape::text(&message);
    let in_range = span
        .to_range()
        .is_some_and(|r| r.end <= expanded.text.len());
    if !in_range {
        // No place in the source: the message is about the stage, named by its own file.
        let file = expanded
            .origins
            .iter()
            .find(|o| !is_builtin(&o.file))
            .or(expanded.origins.first())
            .map(|o| shown(&o.file).to_string());
        return format!(
            "{}: error: {message}",
            file.unwrap_or_else(|| "shader".into())
        );
    }
    let location = span.location(&expanded.text);
    let line_index = location.line_number as usize - 1;
    let Some(origin) = expanded.origins.get(line_index) else {
        return format!("shader: error: {message}");
    };
    let source_line = expanded.text.lines().nth(line_index).unwrap_or_default();
    let source_line = crate::escape::text(source_line);
    let column = location.line_position as usize;
    let caret = " ".repeat(column.saturating_sub(1));
    format!(
        "{}:{}:{}: error: {message}\n{:>5} | {source_line}\n      | {caret}^",
        shown(&origin.file),
        origin.line,
        column,
        origin.line
    )
}
