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

use naga::front::glsl::{ErrorKind, ExpectedToken, TokenValue};
use naga::proc::{ResolveContext, TypeResolution};
use naga::valid::{CallError, EntryPointError, FunctionError, ValidationError};
use naga::{Handle, Module, Span, TypeInner};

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

// ---- Parse errors ----------------------------------------------------------------------------

fn token_text(token: &TokenValue) -> String {
    use TokenValue::*;
    let text = match token {
        Identifier(name) => return format!("'{name}'"),
        TypeName(ty) => {
            return match &ty.name {
                Some(name) => format!("'{name}'"),
                None => format!("'{}'", simple_type(&ty.inner)),
            };
        }
        FloatConstant(f) => return format!("the number {}", f.value),
        IntConstant(i) => return format!("the number {}", i.value),
        BoolConstant(b) => return format!("'{b}'"),
        Layout => "layout",
        In => "in",
        Out => "out",
        InOut => "inout",
        Uniform => "uniform",
        Const => "const",
        Continue => "continue",
        Break => "break",
        Return => "return",
        Discard => "discard",
        If => "if",
        Else => "else",
        Switch => "switch",
        Case => "case",
        Default => "default",
        While => "while",
        Do => "do",
        For => "for",
        Void => "void",
        Struct => "struct",
        Assign => "=",
        AddAssign => "+=",
        SubAssign => "-=",
        MulAssign => "*=",
        DivAssign => "/=",
        Increment => "++",
        Decrement => "--",
        LogicalOr => "||",
        LogicalAnd => "&&",
        LessEqual => "<=",
        GreaterEqual => ">=",
        Equal => "==",
        NotEqual => "!=",
        LeftBrace => "{",
        RightBrace => "}",
        LeftParen => "(",
        RightParen => ")",
        LeftBracket => "[",
        RightBracket => "]",
        LeftAngle => "<",
        RightAngle => ">",
        Comma => ",",
        Semicolon => ";",
        Colon => ":",
        Dot => ".",
        Bang => "!",
        Dash => "-",
        Plus => "+",
        Star => "*",
        Slash => "/",
        Question => "?",
        other => return format!("{other:?}"),
    };
    format!("'{text}'")
}

/// A type without a module (a parse error's token): the common cases.
fn simple_type(inner: &TypeInner) -> String {
    match inner {
        TypeInner::Scalar(s) => scalar_name(*s).to_string(),
        TypeInner::Vector { size, scalar } if scalar.kind == naga::ScalarKind::Float => {
            format!("vec{}", size_number(*size))
        }
        TypeInner::Matrix { columns, rows, .. } if columns == rows => {
            format!("mat{}", size_number(*columns))
        }
        _ => "a type".to_string(),
    }
}

fn expected_text(expected: &ExpectedToken) -> String {
    match expected {
        ExpectedToken::Token(token) => token_text(token),
        ExpectedToken::TypeName => "a type".into(),
        ExpectedToken::Identifier => "a name".into(),
        ExpectedToken::IntLiteral => "an integer".into(),
        ExpectedToken::FloatLiteral => "a number".into(),
        ExpectedToken::BoolLiteral => "true or false".into(),
        ExpectedToken::Eof => "the end of the file".into(),
    }
}

fn one_of(items: &[String]) -> String {
    match items {
        [] => "something else".into(),
        [one] => one.clone(),
        [rest @ .., last] => format!("{} or {last}", rest.join(", ")),
    }
}

/// The message for a parse error of naga's GLSL front end, `kind` at `span` of `source` (the
/// stage after `#include` expansion); `main_file_has_interface` says whether interface.glsl was
/// included.
pub fn parse_error(source: &str, kind: &ErrorKind, span: Span, has_interface: bool) -> Explained {
    let at = |message: String| Explained { span, message };
    let start = span.to_range().map_or(0, |r| r.start);
    match kind {
        ErrorKind::InvalidToken(found, expected) => {
            let wants = |t: TokenValue| expected.contains(&ExpectedToken::Token(t));
            let found_text = span_text(source, span)
                .map(|t| format!("'{t}'"))
                .unwrap_or_else(|| token_text(found));
            if wants(TokenValue::Semicolon)
                && let Some(end) = end_of_previous_code(source, start)
                && line_of(source, end) < line_of(source, start)
            {
                return Explained {
                    span: Span::new(end as u32, end as u32 + 1),
                    message: "missing ';' at the end of this line".into(),
                };
            }
            if wants(TokenValue::RightParen) && *found == TokenValue::Semicolon {
                return at("a '(' is not closed: ')' is missing before ';'".into());
            }
            if wants(TokenValue::RightBracket) && *found == TokenValue::Semicolon {
                return at("a '[' is not closed: ']' is missing before ';'".into());
            }
            let wanted: Vec<String> = expected.iter().map(expected_text).collect();
            at(format!("expected {}, found {found_text}", one_of(&wanted)))
        }
        ErrorKind::EndOfFile => unclosed_brace(source).unwrap_or_else(|| {
            at("the file ends in the middle of a declaration or statement".into())
        }),
        ErrorKind::UnknownVariable(name) => {
            if INTERFACE_NAMES.contains(&name.as_str()) && !has_interface {
                return at(format!(
                    "'{name}' is not declared: it is declared by interface.glsl; add #include \"interface.glsl\" at the top"
                ));
            }
            let mut candidates = identifiers(source);
            candidates.extend(["gl_Position", "gl_FragCoord", "gl_FrontFacing"]);
            at(format!(
                "'{name}' is not declared{}",
                did_you_mean(closest(name, candidates))
            ))
        }
        ErrorKind::UnknownField(name) => {
            // naga's span starts at the value whose member is asked for, or at the member.
            let member = format!(".{name}");
            let base = source
                .get(start..)
                .and_then(|rest| rest.find(&member).map(|i| rest[..i].trim()))
                .filter(|b| {
                    !b.is_empty()
                        && b.chars()
                            .all(|c| c.is_ascii_alphanumeric() || "_.[]".contains(c))
                })
                .or_else(|| identifier_before_dot(source, start));
            let candidates = identifiers(source);
            let suggestion = did_you_mean(closest(name, candidates));
            at(match base {
                Some(base) => format!("'{base}' has no member '{name}'{suggestion}"),
                None => format!("no member '{name}' here{suggestion}"),
            })
        }
        ErrorKind::UnknownType(name) => at(format!(
            "unknown type '{name}'{}",
            did_you_mean(closest(name, TYPE_NAMES.iter().copied()))
        )),
        ErrorKind::VariableAlreadyDeclared(name) => at(format!(
            "'{name}' is already declared in this block: declare it once, then assign it with '{name} = …'"
        )),
        ErrorKind::SemanticError(text) => semantic_error(source, text, span, start),
        other => at(other.to_string()),
    }
}

/// The value before the `.` at `at`, or before the member that starts at `at` (`frame` of
/// `frame.ambiant`).
fn identifier_before_dot(source: &str, at: usize) -> Option<&str> {
    let at = boundary(source, at);
    let dot = if source[at..].starts_with('.') {
        at
    } else {
        let member_start = source[..at]
            .trim_end_matches(|c: char| c.is_ascii_alphanumeric() || c == '_')
            .len();
        source[..member_start].strip_suffix('.')?.len()
    };
    let before = &source[..dot];
    let start = before
        .rfind(|c: char| !(c.is_ascii_alphanumeric() || "_.[]".contains(c)))
        .map_or(0, |i| i + 1);
    Some(&before[start..]).filter(|b| !b.is_empty())
}

/// naga's semantic errors (its own words in a string): the ones students meet, translated.
fn semantic_error(source: &str, text: &str, span: Span, start: usize) -> Explained {
    let at = |message: String| Explained { span, message };
    if let Some(name) = text
        .strip_prefix("Unknown function '")
        .and_then(|t| t.strip_suffix('\''))
    {
        let known = BUILTIN_FUNCTIONS.iter().find(|(n, _)| *n == name);
        let user_function =
            declared_type(source, name).is_some() || source.contains(&format!("void {name}("));
        let call = call_text(source, start);
        return at(match (known, user_function) {
            (Some((_, usage)), _) => format!(
                "'{name}' cannot be called like this{}: it takes {usage}",
                call.map_or(String::new(), |c| format!(" ({c})"))
            ),
            (None, true) => format!(
                "no function '{name}' takes these arguments{}: check their number and types against its declaration",
                call.map_or(String::new(), |c| format!(" ({c})"))
            ),
            (None, false) => {
                let mut candidates: Vec<&str> = BUILTIN_FUNCTIONS.iter().map(|(n, _)| *n).collect();
                candidates.extend(identifiers(source));
                format!(
                    "there is no function '{name}'{}",
                    did_you_mean(closest(name, candidates))
                )
            }
        });
    }
    if let Some(components) = text
        .strip_prefix("Invalid swizzle for vector \"")
        .and_then(|t| t.strip_suffix('"'))
    {
        let base = identifier_before_dot(source, start + 1);
        let declared = base.and_then(|b| declared_type(source, b));
        return at(match (base, declared) {
            (Some(base), Some(ty)) => {
                let n = ty.trim_start_matches(|c: char| c.is_ascii_alphabetic());
                let names = match n {
                    "2" => "x, y (or r, g)",
                    "3" => "x, y, z (or r, g, b)",
                    _ => "x, y, z, w (or r, g, b, a)",
                };
                format!("'{base}' is a {ty}: its components are {names}, not '{components}'")
            }
            _ => format!("'.{components}' picks components this vector does not have"),
        });
    }
    if text == "Missing entry point" {
        let names = identifiers(source);
        return at(format!(
            "there is no 'void main()': a stage's entry point must be called main{}",
            did_you_mean(closest("main", names))
        ));
    }
    at(text.to_string())
}

/// `name(…)` as written at `at`, if a call starts there.
fn call_text(source: &str, at: usize) -> Option<String> {
    let rest = source.get(at..)?;
    let open = rest.find('(')?;
    let mut depth = 0;
    for (i, c) in rest.char_indices().skip(open) {
        match c {
            '(' => depth += 1,
            ')' => {
                depth -= 1;
                if depth == 0 {
                    return Some(rest[..=i].split_whitespace().collect::<Vec<_>>().join(" "));
                }
            }
            '\n' | ';' => return None,
            _ => {}
        }
    }
    None
}

/// The GLSL type `name` is declared with in the source (`vec3` of `in vec3 v_position;`).
fn declared_type<'a>(source: &'a str, name: &str) -> Option<&'a str> {
    let words: Vec<&str> = source
        .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .filter(|w| !w.is_empty())
        .collect();
    words
        .windows(2)
        .find(|w| w[1] == name && TYPE_NAMES.contains(&w[0]))
        .map(|w| w[0])
}

/// Where a `}` is missing: the `{` whose block's indentation does not match the `}` that closes
/// it (the usual sign of the missing one), else the outermost `{` left open.
fn unclosed_brace(source: &str) -> Option<Explained> {
    let mask = code_mask(source);
    let indent_at = |i: usize| {
        let line_start = source[..i].rfind('\n').map_or(0, |n| n + 1);
        source[line_start..]
            .chars()
            .take_while(|c| *c == ' ' || *c == '\t')
            .count()
    };
    let mut open: Vec<usize> = Vec::new();
    let mut mismatch = None;
    for (i, c) in source.char_indices() {
        if !mask[i] {
            continue;
        }
        match c {
            '{' => open.push(i),
            '}' => {
                if let Some(o) = open.pop()
                    && mismatch.is_none()
                    && line_of(source, o) != line_of(source, i)
                    && indent_at(o) != indent_at(i)
                {
                    mismatch = Some(o);
                }
            }
            _ => {}
        }
    }
    let brace = mismatch.or_else(|| open.first().copied())?;
    if open.is_empty() {
        return None;
    }
    Some(Explained {
        span: Span::new(brace as u32, brace as u32 + 1),
        message: "this '{' is never closed: a '}' is missing (the file ends first)".into(),
    })
}

/// A global `in` or `out` declared without `layout(location = N)`, which naga would place at a
/// location of its own choosing, blaming another variable for the clash.
pub fn missing_location(source: &str) -> Option<Explained> {
    let mask = code_mask(source);
    let mut depth = 0usize;
    let mut offset = 0;
    for line in source.split_inclusive('\n') {
        let code: String = line
            .char_indices()
            .filter(|(i, _)| mask[offset + i])
            .map(|(_, c)| c)
            .collect();
        if depth == 0 {
            let words: Vec<&str> = code
                .split(|c: char| c.is_whitespace() || c == ';')
                .filter(|w| !w.is_empty())
                .collect();
            let qualifiers = ["flat", "smooth", "noperspective", "centroid"];
            let first = words.iter().position(|w| !qualifiers.contains(w));
            if let Some(f) = first
                && (words[f] == "in" || words[f] == "out")
                && words.len() == f + 3
                && code.trim_end().ends_with(';')
                && !code.contains("layout")
            {
                let (direction, ty, name) = (words[f], words[f + 1], words[f + 2]);
                let column = line.find(direction).unwrap_or(0);
                let at = offset + column;
                return Some(Explained {
                    span: Span::new(at as u32, (at + direction.len()) as u32),
                    message: format!(
                        "'{direction} {ty} {name}' has no location: write layout(location = N) {direction} {ty} {name}; with N from docs/shader-interface.md"
                    ),
                });
            }
        }
        depth += code.matches('{').count();
        depth = depth.saturating_sub(code.matches('}').count());
        offset += line.len();
    }
    None
}

// ---- Validation errors -----------------------------------------------------------------------

/// The type of expression `target` of `function`, resolved in order up to it.
fn expression_type(
    module: &Module,
    function: &naga::Function,
    target: Handle<naga::Expression>,
) -> Option<String> {
    let context =
        ResolveContext::with_locals(module, &function.local_variables, &function.arguments);
    let mut resolved: Vec<TypeResolution> = Vec::new();
    for (handle, expression) in function.expressions.iter() {
        let resolution = {
            let past = |h: Handle<naga::Expression>| {
                resolved
                    .get(h.index())
                    .ok_or(naga::proc::ResolveError::InvalidPointer(h))
            };
            context.resolve(expression, past).ok()?
        };
        if handle == target {
            return Some(glsl_type(module, resolution.inner_with(&module.types)));
        }
        resolved.push(resolution);
    }
    None
}

/// `span` widened to the left over the names and dots before it: naga's span of `a.b * c` starts
/// at `.b`, a student reads `a.b * c`.
fn widen(source: &str, span: Span) -> Span {
    let Some(range) = span.to_range() else {
        return span;
    };
    let bytes = source.as_bytes();
    let mut start = range.start.min(bytes.len());
    while start > 0
        && (bytes[start - 1].is_ascii_alphanumeric() || matches!(bytes[start - 1], b'_' | b'.'))
    {
        start -= 1;
    }
    Span::new(start as u32, range.end as u32)
}

/// The message for a validation error of a module that parsed.
pub fn validation_error(
    source: &str,
    module: &Module,
    error: &naga::WithSpan<ValidationError>,
) -> Option<Explained> {
    let (function, function_name, function_error) = match error.as_inner() {
        ValidationError::Function {
            handle,
            name,
            source,
        } => (&module.functions[*handle], name.clone(), source),
        ValidationError::EntryPoint {
            name,
            source: EntryPointError::Function(source),
            ..
        } => {
            let entry = module.entry_points.iter().find(|e| &e.name == name)?;
            (&entry.function, name.clone(), source)
        }
        ValidationError::EntryPoint {
            source:
                EntryPointError::Argument(_, naga::valid::VaryingError::BindingCollision { location })
                | EntryPointError::Result(naga::valid::VaryingError::BindingCollision { location }),
            ..
        } => {
            let span = error.spans().last().map(|(s, _)| *s).unwrap_or_default();
            return Some(Explained {
                span,
                message: format!(
                    "two inputs or two outputs of this stage are at location {location}: each needs its own"
                ),
            });
        }
        _ => return None,
    };
    let expression_span =
        |h: Handle<naga::Expression>| widen(source, function.expressions.get_span(h));
    let text_of = |h: Handle<naga::Expression>| {
        span_text(source, expression_span(h)).map(|t| format!("'{t}'"))
    };
    let type_of = |h: Handle<naga::Expression>| expression_type(module, function, h);
    match function_error {
        FunctionError::Expression {
            handle,
            source:
                naga::valid::ExpressionError::InvalidBinaryOperandTypes {
                    op,
                    lhs_type,
                    rhs_type,
                    ..
                },
        } => {
            let (lhs, rhs) = (glsl_type(module, lhs_type), glsl_type(module, rhs_type));
            let symbol = binary_symbol(*op);
            let hint = binary_hint(lhs_type, rhs_type);
            Some(Explained {
                span: expression_span(*handle),
                message: format!(
                    "'{symbol}' cannot combine {} and {}{}{hint}",
                    with_article(&lhs),
                    with_article(&rhs),
                    text_of(*handle).map_or(String::new(), |t| format!(" in {t}")),
                ),
            })
        }
        FunctionError::InvalidStoreTypes { pointer, value } => {
            let (target, value_type) = (type_of(*pointer)?, type_of(*value)?);
            let name = text_of(*pointer).unwrap_or_else(|| "the variable".into());
            let hint = if target == "vec4" && value_type == "vec3" {
                ": write vec4(…, 1.0)"
            } else if target == "vec3" && value_type == "vec4" {
                ": take .rgb or .xyz"
            } else {
                ""
            };
            Some(Explained {
                span: expression_span(*value),
                message: format!(
                    "cannot assign {} to {name}, which is {}{hint}",
                    with_article(&value_type),
                    with_article(&target)
                ),
            })
        }
        FunctionError::LocalVariable {
            handle,
            name,
            source: naga::valid::LocalVariableError::InitializerType,
        } => {
            let variable = &function.local_variables[*handle];
            let declared = glsl_type(module, &module.types[variable.ty].inner);
            let initial = variable.init.and_then(type_of);
            let hint = match (declared.as_str(), initial.as_deref()) {
                ("int", Some("float")) => ": write an integer (2, not 2.0), or declare it float",
                ("float", Some("int")) => ": write 2.0, not 2",
                _ => "",
            };
            Some(Explained {
                span: function.local_variables.get_span(*handle),
                message: format!(
                    "'{name}' is declared {declared} but its initial value is {}{hint}",
                    initial.map_or("another type".into(), |t| with_article(&t))
                ),
            })
        }
        FunctionError::InvalidIfType(condition) => Some(Explained {
            span: expression_span(*condition),
            message: format!(
                "the condition of 'if' must be a bool, but {} is {}: compare it, e.g. '> 0.0'",
                text_of(*condition).unwrap_or_else(|| "it".into()),
                type_of(*condition).map_or("not".into(), |t| with_article(&t))
            ),
        }),
        FunctionError::InvalidReturnType {
            expression,
            expected_ty,
        } => {
            let expected = expected_ty.map_or("nothing".into(), |t| {
                with_article(&glsl_type(module, &module.types[t].inner))
            });
            let span = error.spans().next().map(|(s, _)| *s).unwrap_or_default();
            Some(match expression {
                None => Explained {
                    span,
                    message: format!(
                        "function '{function_name}' must return {expected}, but it can end without 'return'"
                    ),
                },
                Some(e) => Explained {
                    span: expression_span(*e),
                    message: format!(
                        "function '{function_name}' must return {expected}, but this returns {}",
                        type_of(*e).map_or("another type".into(), |t| with_article(&t))
                    ),
                },
            })
        }
        FunctionError::InvalidCall {
            function: callee,
            error:
                CallError::ArgumentType {
                    index,
                    required,
                    seen_expression,
                },
        } => {
            let callee = module.functions[*callee].name.clone().unwrap_or_default();
            Some(Explained {
                span: expression_span(*seen_expression),
                message: format!(
                    "argument {} of '{callee}' must be {}, but {} is {}",
                    index + 1,
                    with_article(&glsl_type(module, &module.types[*required].inner)),
                    text_of(*seen_expression).unwrap_or_else(|| "it".into()),
                    type_of(*seen_expression).map_or("not".into(), |t| with_article(&t))
                ),
            })
        }
        _ => None,
    }
}

fn binary_symbol(op: naga::BinaryOperator) -> &'static str {
    use naga::BinaryOperator::*;
    match op {
        Add => "+",
        Subtract => "-",
        Multiply => "*",
        Divide => "/",
        Modulo => "%",
        Equal => "==",
        NotEqual => "!=",
        Less => "<",
        LessEqual => "<=",
        Greater => ">",
        GreaterEqual => ">=",
        And => "&",
        ExclusiveOr => "^",
        InclusiveOr => "|",
        LogicalAnd => "&&",
        LogicalOr => "||",
        ShiftLeft => "<<",
        ShiftRight => ">>",
    }
}

/// What to write instead, for the mismatches of vector sizes that shading code meets.
fn binary_hint(lhs: &TypeInner, rhs: &TypeInner) -> &'static str {
    match (lhs, rhs) {
        (TypeInner::Vector { size: a, .. }, TypeInner::Vector { size: b, .. }) if a != b => {
            ": make both the same size (.rgb or .xyz of the vec4, or vec4(…, 1.0) of the vec3)"
        }
        (TypeInner::Matrix { columns, .. }, TypeInner::Vector { size, .. }) if columns != size => {
            ": use mat3(…) of the matrix for a direction, or vec4(…, 1.0) of the vector for a point"
        }
        (TypeInner::Scalar(a), TypeInner::Scalar(b))
        | (TypeInner::Vector { scalar: a, .. }, TypeInner::Scalar(b))
        | (TypeInner::Scalar(a), TypeInner::Vector { scalar: b, .. })
            if a.kind != b.kind =>
        {
            ": GLSL does not mix int and float here; write 2.0, not 2, or convert with float(…)"
        }
        _ => "",
    }
}
