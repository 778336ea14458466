//! Compiler messages a student can read: naga's parse and validation errors said in plain words,
//! with types written as GLSL writes them (`vec4`, `mat4`), and placed on the line of the mistake.
//!
//! naga reports what its parser or validator saw: `Expected Comma or Semicolon, found
//! TypeName(Type { … })` with the caret on the token *after* a missing `;`, or `Expression [206]
//! is invalid: Operation Multiply can't work with [202] (of type Vector { size: Quad, … })` with
//! the caret on `void main()`. This module turns each error it knows into a sentence about the
//! source (`missing ';' at the end of the line`, `'*' cannot combine a vec4 and a vec3`), and
//! moves the location to where the mistake is: the end of the line that lacks the `;`, the
//! expression that does not type-check. Errors it does not know keep naga's words.
//!
//! Like [`crate::shader_compiler`], which calls it, this file is shared with `build.rs` and
//! depends on naga, strsim and std only.

mod parse;
mod validation;

pub use parse::{missing_location, parse_error};
pub use validation::validation_error;

use naga::{Module, Span, TypeInner};

/// A reference to line `line` (1-based) of the expanded source inside a message: the compiler
/// writes it as the file and line the student wrote ([`resolve_line_refs`]).
pub fn line_ref(line: usize) -> String {
    format!("\u{1}{line}\u{1}")
}

/// `message` with each [`line_ref`] replaced by `place(line)`.
pub fn resolve_line_refs(message: &str, place: impl Fn(usize) -> String) -> String {
    let mut parts = message.split('\u{1}');
    let mut out = parts.next().unwrap_or_default().to_string();
    let mut inside = true;
    for part in parts {
        match part.parse::<usize>() {
            Ok(line) if inside => out.push_str(&place(line)),
            _ => out.push_str(part),
        }
        inside = !inside;
    }
    out
}

/// A message and where in the (expanded) source it points.
pub struct Explained {
    pub span: Span,
    pub message: String,
}

/// GLSL's built-in functions a shading student meets, with how they are called: the suggestions
/// for a misspelt name, and what to write when an overload does not exist.
const BUILTIN_FUNCTIONS: &[(&str, &str)] = &[
    ("abs", "abs(x)"),
    ("acos", "acos(x)"),
    ("asin", "asin(x)"),
    ("atan", "atan(y, x) or atan(y_over_x)"),
    ("ceil", "ceil(x)"),
    ("clamp", "clamp(x, min, max)"),
    ("cos", "cos(x)"),
    ("cross", "cross(x, y), two vec3"),
    ("degrees", "degrees(radians)"),
    ("dFdx", "dFdx(p)"),
    ("dFdy", "dFdy(p)"),
    ("distance", "distance(p0, p1), two vectors of the same size"),
    ("dot", "dot(x, y), two vectors of the same size"),
    ("exp", "exp(x)"),
    ("exp2", "exp2(x)"),
    ("floor", "floor(x)"),
    ("fract", "fract(x)"),
    ("inverse", "inverse(m), a square matrix"),
    ("inversesqrt", "inversesqrt(x)"),
    ("length", "length(x), one vector"),
    ("log", "log(x)"),
    ("log2", "log2(x)"),
    (
        "max",
        "max(x, y), two values of the same type (or a vector and a float)",
    ),
    (
        "min",
        "min(x, y), two values of the same type (or a vector and a float)",
    ),
    ("mix", "mix(x, y, a)"),
    ("mod", "mod(x, y)"),
    ("normalize", "normalize(x), one vector"),
    ("pow", "pow(x, y), two values of the same type"),
    ("radians", "radians(degrees)"),
    (
        "reflect",
        "reflect(I, N), two vectors of the same size: I the incident direction",
    ),
    ("refract", "refract(I, N, eta)"),
    ("sign", "sign(x)"),
    ("sin", "sin(x)"),
    ("smoothstep", "smoothstep(edge0, edge1, x)"),
    ("sqrt", "sqrt(x)"),
    ("step", "step(edge, x)"),
    ("tan", "tan(x)"),
    ("transpose", "transpose(m)"),
];

/// GLSL's type names, for a misspelt type.
const TYPE_NAMES: &[&str] = &[
    "void", "bool", "int", "uint", "float", "vec2", "vec3", "vec4", "ivec2", "ivec3", "ivec4",
    "uvec2", "uvec3", "uvec4", "bvec2", "bvec3", "bvec4", "mat2", "mat3", "mat4",
];

/// The names interface.glsl declares that a shader without `#include "interface.glsl"` misses.
const INTERFACE_NAMES: &[&str] = &[
    "frame",
    "object",
    "material",
    "Light",
    "LIGHT_DIRECTIONAL",
    "LIGHT_POINT",
    "LIGHT_SPOT",
    "SPECULAR_PHONG",
    "SPECULAR_BLINN",
    "MAX_LIGHTS",
];

// ---- The source as a student sees it ---------------------------------------------------------

/// For each byte of `source`, whether it is code (not inside a `//` or `/* */` comment).
fn code_mask(source: &str) -> Vec<bool> {
    let bytes = source.as_bytes();
    let mut mask = vec![true; bytes.len()];
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'/' && bytes.get(i + 1) == Some(&b'/') {
            while i < bytes.len() && bytes[i] != b'\n' {
                mask[i] = false;
                i += 1;
            }
        } else if bytes[i] == b'/' && bytes.get(i + 1) == Some(&b'*') {
            let end = source[i + 2..]
                .find("*/")
                .map_or(bytes.len(), |e| i + 2 + e + 2);
            mask[i..end].iter_mut().for_each(|m| *m = false);
            i = end;
        } else {
            i += 1;
        }
    }
    mask
}

/// The byte offset just past the last code character before `at`, if there is one.
fn end_of_previous_code(source: &str, at: usize) -> Option<usize> {
    let mask = code_mask(source);
    let bytes = source.as_bytes();
    (0..at.min(bytes.len()))
        .rev()
        .find(|&i| mask[i] && !bytes[i].is_ascii_whitespace())
        .map(|i| {
            let mut end = i + 1;
            while !source.is_char_boundary(end) {
                end += 1;
            }
            end
        })
}

/// `at`, moved back to the start of the character it falls in (and into the text).
fn boundary(source: &str, at: usize) -> usize {
    let mut at = at.min(source.len());
    while !source.is_char_boundary(at) {
        at -= 1;
    }
    at
}

fn line_of(source: &str, at: usize) -> usize {
    source[..boundary(source, at)].matches('\n').count()
}

/// The text a span covers, trimmed.
fn span_text(source: &str, span: Span) -> Option<&str> {
    let range = span.to_range()?;
    source.get(range).map(str::trim).filter(|t| !t.is_empty())
}

/// Every identifier of the code (comments left out), each once.
fn identifiers(source: &str) -> Vec<&str> {
    let mask = code_mask(source);
    let mut names = Vec::new();
    let mut start = None;
    for (i, c) in source.char_indices() {
        let word = c.is_ascii_alphanumeric() || c == '_';
        match (start, word && mask[i]) {
            (None, true) => start = Some(i),
            (Some(s), false) => {
                let name = &source[s..i];
                if !name.as_bytes()[0].is_ascii_digit() && !names.contains(&name) {
                    names.push(name);
                }
                start = None;
            }
            _ => {}
        }
    }
    names
}

/// The candidate closest to `name` (case-insensitive equality first, then at most two edits,
/// fewer for short names), if one is close enough to be the likely intent.
fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = if name.len() <= 3 { 1 } else { 2 };
    candidates
        .into_iter()
        .filter(|c| *c != name)
        .map(|c| {
            let distance = if c.eq_ignore_ascii_case(name) {
                0
            } else {
                strsim::damerau_levenshtein(c, name)
            };
            (distance, c)
        })
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, c)| (*d, c.len()))
        .map(|(_, c)| c)
}

fn did_you_mean(suggestion: Option<&str>) -> String {
    suggestion.map_or(String::new(), |s| format!(" (did you mean '{s}'?)"))
}

// ---- Types, as GLSL writes them ---------------------------------------------------------------

fn scalar_name(scalar: naga::Scalar) -> &'static str {
    use naga::ScalarKind::*;
    match (scalar.kind, scalar.width) {
        (Float, 8) => "double",
        (Float, _) => "float",
        (Sint, _) => "int",
        (Uint, _) => "uint",
        (Bool, _) => "bool",
        _ => "scalar",
    }
}

fn size_number(size: naga::VectorSize) -> u32 {
    match size {
        naga::VectorSize::Bi => 2,
        naga::VectorSize::Tri => 3,
        naga::VectorSize::Quad => 4,
    }
}

/// `vec3`, `mat4`, `float`, `Light`, … for a type of `module`.
pub fn glsl_type(module: &Module, inner: &TypeInner) -> String {
    match inner {
        TypeInner::Scalar(s) => scalar_name(*s).to_string(),
        TypeInner::Vector { size, scalar } => {
            let prefix = match scalar_name(*scalar) {
                "float" => "",
                "double" => "d",
                "int" => "i",
                "uint" => "u",
                _ => "b",
            };
            format!("{prefix}vec{}", size_number(*size))
        }
        TypeInner::Matrix { columns, rows, .. } => {
            let (c, r) = (size_number(*columns), size_number(*rows));
            if c == r {
                format!("mat{c}")
            } else {
                format!("mat{c}x{r}")
            }
        }
        TypeInner::Pointer { base, .. } => glsl_type(module, &module.types[*base].inner),
        TypeInner::ValuePointer {
            size: Some(size),
            scalar,
            ..
        } => glsl_type(
            module,
            &TypeInner::Vector {
                size: *size,
                scalar: *scalar,
            },
        ),
        TypeInner::ValuePointer { scalar, .. } => scalar_name(*scalar).to_string(),
        TypeInner::Array { base, size, .. } => {
            let base = glsl_type(module, &module.types[*base].inner);
            match size {
                naga::ArraySize::Constant(n) => format!("{base}[{n}]"),
                _ => format!("{base}[]"),
            }
        }
        TypeInner::Struct { .. } => module
            .types
            .iter()
            .find(|(_, t)| &t.inner == inner)
            .and_then(|(_, t)| t.name.clone())
            .unwrap_or_else(|| "struct".to_string()),
        _ => "value".to_string(),
    }
}

/// "a vec3", "an int".
fn with_article(type_name: &str) -> String {
    let article = if type_name.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    };
    format!("{article} {type_name}")
}
