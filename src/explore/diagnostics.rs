//! A student's compile errors as the explorer's editor marks them: each error's file, line,
//! column and message, and every error of a source the compiler stops at the first of.

use serde_json::{Value, json};

use super::engine::SOURCE_NAMES;
use crate::gpu::shaders::ShaderStage;
use crate::user_shader::UserShaderError;

/// A compile or interface error as the page marks it: per error, its file, line, column and
/// message (line and column null where the error has no place, as an interface mismatch).
pub fn diagnostics(error: &UserShaderError) -> Vec<Value> {
    match error {
        UserShaderError::Compile(text) => {
            let mut found: Vec<Value> = text.lines().filter_map(diagnostic_line).collect();
            if found.is_empty() {
                found.push(json!({ "file": null, "line": null, "column": null, "message": text }));
            }
            found
        }
        UserShaderError::Interface { file, message } => vec![json!({
            "file": file.display().to_string(),
            "line": null,
            "column": null,
            "message": message,
        })],
    }
}

/// At most this many errors are looked for in one compile request.
const MAX_ERRORS: usize = 10;

/// Every error of `source` as far as the compiler can tell them apart: the compiler stops at the
/// first, so the line of each error is set aside in turn (a declaration keeps its name and loses
/// its initial value, any other line is emptied, line numbers unchanged) and the text compiled
/// again, until it compiles, an error has no line of its own, or [`MAX_ERRORS`]. The first
/// error is the compiler's; each later one is marked `"after"` (found with the lines before it
/// set aside, so it may follow from them).
pub(super) fn every_diagnostic(
    error: &UserShaderError,
    stage: ShaderStage,
    source: &str,
) -> Vec<Value> {
    let mut found = diagnostics(error);
    let name = match stage {
        ShaderStage::Vertex => SOURCE_NAMES.0,
        _ => SOURCE_NAMES.1,
    };
    let mut lines: Vec<String> = source.split('\n').map(str::to_string).collect();
    let mut set_aside: Vec<u64> = Vec::new();
    while found.len() < MAX_ERRORS {
        let Some(line) = found
            .last()
            .filter(|d| d["file"] == name)
            .and_then(|d| d["line"].as_u64())
        else {
            break;
        };
        let Some(text) = usize::try_from(line)
            .ok()
            .and_then(|l| lines.get_mut(l.wrapping_sub(1)))
        else {
            break;
        };
        if set_aside.contains(&line) {
            break;
        }
        set_aside.push(line);
        *text = without_initializer(text).unwrap_or_default();
        let Err(message) =
            crate::user_shader::UserShader::check_source(name, &lines.join("\n"), stage)
        else {
            break;
        };
        let next: Vec<Value> = message.lines().filter_map(diagnostic_line).collect();
        let Some(mut first) = next.into_iter().next() else {
            break;
        };
        if found
            .iter()
            .any(|d| d["line"] == first["line"] && d["message"] == first["message"])
        {
            break;
        }
        first["after"] = json!(set_aside);
        found.push(first);
    }
    found
}

/// `TYPE NAME = …;` (one declaration on one line) as `TYPE NAME;`, which keeps the name declared.
fn without_initializer(line: &str) -> Option<String> {
    let (head, rest) = line.split_once('=')?;
    if !rest.trim_end().ends_with(';')
        || rest.starts_with('=')
        || head.ends_with(['!', '<', '>', '+', '-', '*', '/'])
    {
        return None;
    }
    let words: Vec<&str> = head.split_whitespace().collect();
    let is_name = |w: &str| !w.is_empty() && w.chars().all(|c| c.is_alphanumeric() || c == '_');
    match words.as_slice() {
        [.., ty, name]
            if words.len() <= 3
                && words[0] != "const"
                && is_name(ty)
                && is_name(name)
                && *ty != "return" =>
        {
            let indent: String = line.chars().take_while(|c| c.is_whitespace()).collect();
            Some(format!(
                "{indent}{} {name};",
                words[..words.len() - 1].join(" ")
            ))
        }
        _ => None,
    }
}

/// `file:line:col: error: message` (or `file:line: error:`, `file: error:`) as a diagnostic;
/// the source line and caret lines that follow each error are not diagnostics.
fn diagnostic_line(line: &str) -> Option<Value> {
    let (place, message) = line.split_once(": error: ")?;
    let mut parts = place.rsplitn(3, ':');
    let last = parts.next()?;
    let (file, line_number, column) = match (last.parse::<u64>(), parts.next(), parts.next()) {
        (Ok(column), Some(line), Some(file)) if line.parse::<u64>().is_ok() => {
            (file, line.parse::<u64>().ok(), Some(column))
        }
        (Ok(line), Some(file), None) => (file, Some(line), None),
        (Ok(line), Some(first), Some(rest)) => {
            // "file:with:colons:line"
            return Some(json!({
                "file": format!("{rest}:{first}"),
                "line": line,
                "column": null,
                "message": message,
            }));
        }
        _ => (place, None, None),
    };
    Some(json!({ "file": file, "line": line_number, "column": column, "message": message }))
}
