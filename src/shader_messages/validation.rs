//! naga's validation errors (a type mismatch, a wrong call, an entry point's interface), said in
//! plain words on the expression that is wrong.

use naga::proc::{ResolveContext, TypeResolution};
use naga::valid::{CallError, EntryPointError, FunctionError, ValidationError};
use naga::{Handle, Module, Span, TypeInner};

use super::*;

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
        ValidationError::EntryPoint {
            source: EntryPointError::BindingCollision(handle),
            ..
        } => return binding_collision(module, *handle, error),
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
            // naga may have made a float of a bare integer literal already: the source says
            // what the student wrote.
            let declaration = function.local_variables.get_span(*handle).to_range();
            // The declaration as written, read on to its ';'.
            let literal = declaration
                .and_then(|range| {
                    let rest = source.get(range.start..)?;
                    let statement = &rest[..rest.find(';')?];
                    Some(statement.split_once('=')?.1.to_string())
                })
                .map(|t| t.trim().to_string())
                .filter(|t| {
                    !t.is_empty()
                        && t.trim_start_matches('-')
                            .chars()
                            .all(|c| c.is_ascii_digit())
                });
            let initial = match &literal {
                Some(_) => Some("int".to_string()),
                None => variable.init.and_then(type_of),
            };
            let vector_hint;
            let hint = match (declared.as_str(), initial.as_deref()) {
                ("int", Some("float")) => ": write an integer (2, not 2.0), or declare it float",
                ("float", Some("int")) => ": write 2.0, not 2",
                (vector, Some("int" | "float"))
                    if vector.starts_with("vec") || vector.starts_with("mat") =>
                {
                    let value = literal
                        .as_deref()
                        .map_or("0.0".to_string(), |l| format!("{l}.0"));
                    vector_hint =
                        format!(": a {vector} is built from floats, e.g. {vector}({value})");
                    vector_hint.as_str()
                }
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

/// A student's own uniform block at the binding of one of interface.glsl's (its own `Material`
/// block, say): which block is there already, and the name to use instead.
fn binding_collision(
    module: &Module,
    handle: Handle<naga::GlobalVariable>,
    error: &naga::WithSpan<ValidationError>,
) -> Option<Explained> {
    let theirs = &module.global_variables[handle];
    let binding = theirs.binding.as_ref()?;
    let block_name = |g: &naga::GlobalVariable| module.types[g.ty].name.clone().unwrap_or_default();
    let (_, ours) = module
        .global_variables
        .iter()
        .find(|(h, g)| *h != handle && g.binding.as_ref() == Some(binding))?;
    // The interface's block is the one interface.glsl names: Frame, Object or Material.
    let (interface, student) =
        if ["Frame", "Object", "Material"].contains(&block_name(ours).as_str()) {
            (ours, theirs)
        } else {
            (theirs, ours)
        };
    let instance = interface.name.clone().unwrap_or_default();
    let span = error.spans().last().map(|(s, _)| *s).unwrap_or_default();
    Some(Explained {
        span,
        message: format!(
            "the uniform block {} ({}) is at set {}, binding {}, where interface.glsl already declares the block {} as '{instance}': remove your block and use {instance}.… (e.g. {})",
            block_name(student),
            student.name.as_deref().unwrap_or("no instance name"),
            binding.group,
            binding.binding,
            block_name(interface),
            match instance.as_str() {
                "material" => "material.kd.rgb, material.ks.rgb, material.shininess",
                "frame" => "frame.lights[l], frame.ambient.rgb, frame.projection",
                "object" => "object.model_view, object.normal_matrix",
                _ => "its members",
            }
        ),
    })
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
