//! naga's parse errors (and the mistakes they come from: a missing `;`, an unclosed brace, a
//! varying without a location), said in plain words.

use naga::front::glsl::{ErrorKind, ExpectedToken, TokenValue};
use naga::{Span, TypeInner};

use super::*;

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
            let suggestion = closest(name, candidates);
            // A renamed varying: the use and the declaration, both.
            let declaration = suggestion
                .and_then(|s| varying_declaration(source, s))
                .map_or(String::new(), |(line, text)| {
                    format!(
                        "; the varying is declared at {}: {text}",
                        super::line_ref(line)
                    )
                });
            at(format!(
                "'{name}' is not declared{}{declaration}",
                did_you_mean(suggestion)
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
    if text.contains("require layout(binding") {
        // A loose `uniform vec3 lightPos;`, OpenGL's habit.
        let name = source
            .get(start..)
            .map(|rest| {
                rest.chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect::<String>()
            })
            .filter(|n| !n.is_empty());
        let name = name.map_or(String::new(), |n| format!("'{n}' "));
        return at(format!(
            "{name}is a loose uniform, as OpenGL has them: in Vulkan every uniform lives in a block with a binding, and vkshade's blocks are declared by interface.glsl — the lights are frame.lights[l] for l < frame.light_count (light.position.xyz, light.direction.xyz, light.intensity.rgb, in view space), the material is material (material.kd.rgb, …), the object is object (object.model_view, …)"
        ));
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

/// The line (1-based) and text of the `in`/`out` declaration of `name`, if the source has one.
fn varying_declaration(source: &str, name: &str) -> Option<(usize, String)> {
    source.lines().enumerate().find_map(|(i, line)| {
        let code = line.split("//").next().unwrap_or_default();
        let words: Vec<&str> = code
            .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .filter(|w| !w.is_empty())
            .collect();
        let declares =
            words.iter().any(|w| *w == "in" || *w == "out") && words.last() == Some(&name);
        declares.then(|| (i + 1, code.trim().to_string()))
    })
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
