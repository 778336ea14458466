//! Students' own shaders: GLSL compiled **at run time** with naga against vkshade's frozen shader
//! interface (`docs/shader-interface.md`), then used in place of a reference stage.
//!
//! * Compiled by [`crate::shader_compiler`], the same code build.rs uses, with every `WITH_*`
//!   switch of `features.glsl` on (the uber shader). Errors read like a compiler's:
//!   `my.frag:12:5: error: …` with the source line.
//! * `#include "lighting.glsl"` (or `interface.glsl`, `features.glsl`) is looked for beside the
//!   student's file first, then among vkshade's own shader sources, embedded in the binary
//!   ([`BUILTIN_SOURCES`]), so that an installed `vkshade` needs no copy of the repository.
//! * Before a pipeline is built, [`StageOverrides::new`] checks the stage against the interface
//!   it will meet: vertex inputs, the varyings between the two stages, the colour output and the
//!   uniform blocks. A mismatch is an error naming the file, not a validation message.
//!
//! A compiled module lives until the process ends (leaked, a few tens of KiB; a 470 KB source
//! makes about 0.9 MB): pipelines refer to modules as `&'static`, like build.rs's. Compile once,
//! render many scenes with it. [`UserShader::held_bytes`] says what a module holds: a process
//! that compiles without end (`vkshade explore`'s renderer process) is replaced once its modules
//! pass a share (64 MiB by default), which is what frees them. (Owning the modules instead, an
//! `Arc`, would make `RenderOptions` and the renderer's pipeline keys, which are `Copy` and hold
//! the stages, non-`Copy`: a change across the renderer and its callers.)

#[cfg(feature = "student-shaders")]
use std::path::Path;
use std::path::PathBuf;

use crate::gpu::shaders::{CompiledShader, ShaderStage};
#[cfg(feature = "student-shaders")]
use crate::shader_compiler;
use crate::shading::ShadingMethod;
#[cfg(feature = "student-shaders")]
use crate::shading::variant_key::VariantKey;

/// vkshade's shader headers, embedded: what a student's `#include` finds when the file is not
/// beside the student's shader.
pub const BUILTIN_SOURCES: &[(&str, &str)] = &[
    ("interface.glsl", include_str!("../shaders/interface.glsl")),
    ("lighting.glsl", include_str!("../shaders/lighting.glsl")),
    ("features.glsl", include_str!("../shaders/features.glsl")),
    (
        "vertex_shade.glsl",
        include_str!("../shaders/vertex_shade.glsl"),
    ),
    (
        "aov_outputs.glsl",
        include_str!("../shaders/aov_outputs.glsl"),
    ),
    ("toon.glsl", include_str!("../shaders/toon.glsl")),
    // Written by build.rs from src/shader_constants.rs (interface.glsl includes it).
    (
        "constants.glsl",
        include_str!(concat!(env!("OUT_DIR"), "/constants.glsl")),
    ),
];

/// Why a student's shader cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum UserShaderError {
    /// The compiler's messages, `file:line:col: error: …` each followed by the source line.
    #[error("{0}")]
    Compile(String),
    /// The shader compiled but does not fit the interface of the pipeline it is put into.
    #[error(
        "{}: error: {}",
        crate::escape::path(file),
        crate::escape::text(message)
    )]
    Interface { file: PathBuf, message: String },
}

/// One user-defined input or output of a stage: location, GLSL type, name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Slot {
    pub location: u32,
    pub ty: String,
    pub name: String,
}

/// A student's stage, compiled.
#[derive(Clone, Debug)]
pub struct UserShader {
    pub file: PathBuf,
    pub module: &'static CompiledShader,
    /// Inputs and outputs with a `location`, sorted by location.
    pub inputs: Vec<Slot>,
    pub outputs: Vec<Slot>,
    /// Uniform, storage and push-constant variables: (set, binding or None for push constants,
    /// byte size, name).
    resources: Vec<Resource>,
    /// The stage's own text (its includes not expanded), for messages that name its lines.
    source: String,
}

/// A resource variable: (set, binding), or `None` for push constants; byte size; name.
type Resource = (Option<(u32, u32)>, u32, String);

#[cfg(feature = "student-shaders")]
fn naga_stage(stage: ShaderStage) -> naga::ShaderStage {
    match stage {
        ShaderStage::Vertex => naga::ShaderStage::Vertex,
        ShaderStage::Fragment => naga::ShaderStage::Fragment,
        ShaderStage::Compute => naga::ShaderStage::Compute,
    }
}

/// Every switch of `features.glsl` on: a student's stage is compiled as the uber shader.
#[cfg(feature = "student-shaders")]
fn uber_defines() -> Vec<(String, String)> {
    VariantKey::UBER
        .defines()
        .into_iter()
        .map(|(name, value)| (name.to_string(), value))
        .collect()
}

#[cfg(feature = "student-shaders")]
impl UserShader {
    /// Compiles the GLSL stage at `path` (every `WITH_*` switch on).
    pub fn compile(path: &Path, stage: ShaderStage) -> Result<UserShader, UserShaderError> {
        let (words, module) = shader_compiler::compile_with(
            path,
            naga_stage(stage),
            &uber_defines(),
            BUILTIN_SOURCES,
        )
        .map_err(UserShaderError::Compile)?;
        let mut shader = UserShader::from_module(path, stage, &words, &module)?;
        shader.source = crate::files::read_to_string(path, crate::files::GLSL).unwrap_or_default();
        Ok(shader)
    }

    /// Compiles GLSL source text that is no file (a shader sent to `vkshade explore`): `name`
    /// names it in messages, and its `#include`s find vkshade's embedded shaders only
    /// ([`BUILTIN_SOURCES`]); nothing is read from disk.
    pub fn compile_source(
        name: &str,
        text: &str,
        stage: ShaderStage,
    ) -> Result<UserShader, UserShaderError> {
        let (words, module) = shader_compiler::compile_source(
            name,
            text,
            naga_stage(stage),
            &uber_defines(),
            BUILTIN_SOURCES,
        )
        .map_err(UserShaderError::Compile)?;
        let mut shader = UserShader::from_module(Path::new(name), stage, &words, &module)?;
        shader.source = text.to_string();
        Ok(shader)
    }

    /// Whether source text compiles, and its first compile error if not, without keeping a
    /// module (nothing is leaked: for an editor that looks for the errors after the first).
    pub fn check_source(name: &str, text: &str, stage: ShaderStage) -> Result<(), String> {
        shader_compiler::compile_source(
            name,
            text,
            naga_stage(stage),
            &uber_defines(),
            BUILTIN_SOURCES,
        )
        .map(|_| ())
    }

    fn from_module(
        path: &Path,
        stage: ShaderStage,
        words: &[u32],
        module: &naga::Module,
    ) -> Result<UserShader, UserShaderError> {
        let naga_stage = naga_stage(stage);
        let interface_error = |message: String| UserShaderError::Interface {
            file: path.to_path_buf(),
            message,
        };
        let entry = module
            .entry_points
            .iter()
            .find(|e| e.stage == naga_stage && e.name == "main")
            .ok_or_else(|| interface_error("no main() entry point".into()))?;
        let mut inputs = Vec::new();
        for argument in &entry.function.arguments {
            slots(
                module,
                argument.ty,
                argument.binding.as_ref(),
                argument.name.as_deref(),
                &mut inputs,
            );
        }
        let mut outputs = Vec::new();
        if let Some(result) = &entry.function.result {
            slots(
                module,
                result.ty,
                result.binding.as_ref(),
                None,
                &mut outputs,
            );
        }
        inputs.sort_by_key(|s| s.location);
        outputs.sort_by_key(|s| s.location);
        let resources = module
            .global_variables
            .iter()
            .filter_map(|(_, g)| {
                let kind = match g.space {
                    naga::AddressSpace::Uniform
                    | naga::AddressSpace::Storage { .. }
                    | naga::AddressSpace::Handle => {
                        g.binding.as_ref().map(|b| (b.group, b.binding))
                    }
                    naga::AddressSpace::Immediate => None,
                    _ => return None,
                };
                let size = module.types[g.ty].inner.size(module.to_ctx());
                let name = g
                    .name
                    .clone()
                    .or_else(|| module.types[g.ty].name.clone())
                    .unwrap_or_default();
                let kind = if g.space == naga::AddressSpace::Uniform {
                    kind
                } else {
                    // Anything but a uniform block: reported by the check.
                    Some((u32::MAX, kind.map_or(u32::MAX, |k| k.1)))
                };
                Some((kind, size, name))
            })
            .collect();
        let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
        let name = path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        let module: &'static CompiledShader = Box::leak(Box::new(CompiledShader {
            name: Box::leak(name.into_boxed_str()),
            stage,
            deflated_spirv: Box::leak(
                miniz_oxide::deflate::compress_to_vec(&bytes, 1).into_boxed_slice(),
            ),
        }));
        Ok(UserShader {
            file: path.to_path_buf(),
            module,
            inputs,
            outputs,
            resources,
            source: String::new(),
        })
    }
}

impl UserShader {
    /// Where the stage declares the varying `name` and where it first uses it, for a message:
    /// `; declared on line 3 (…), used on line 6 (…)`, or empty when the text does not show.
    fn declared_and_used(&self, name: &str) -> String {
        let is_name = |c: char| c.is_ascii_alphanumeric() || c == '_';
        let mentions = |line: &str| {
            let code = line.split("//").next().unwrap_or_default();
            code.match_indices(name).any(|(at, _)| {
                !code[..at].ends_with(is_name) && !code[at + name.len()..].starts_with(is_name)
            })
        };
        let mut lines = self.source.lines().enumerate().filter(|(_, l)| mentions(l));
        let Some((declared, declaration)) = lines.find(|(_, l)| l.contains(" in ")) else {
            return String::new();
        };
        let show = |n: usize, l: &str| {
            let code = l.split("//").next().unwrap_or_default();
            format!("line {} ({})", n + 1, crate::escape::text(code.trim()))
        };
        let mut said = format!("; declared on {}", show(declared, declaration));
        if let Some((used, use_line)) = lines.next() {
            said.push_str(&format!(", used on {}", show(used, use_line)));
        }
        said
    }

    /// The bytes its compiled module holds (for as long as the process lives): the deflated
    /// SPIR-V, the name and the module's record.
    pub fn held_bytes(&self) -> usize {
        std::mem::size_of::<CompiledShader>()
            + self.module.name.len()
            + self.module.deflated_spirv.len()
    }

    fn error(&self, message: String) -> UserShaderError {
        UserShaderError::Interface {
            file: self.file.clone(),
            message,
        }
    }
}

#[cfg(feature = "student-shaders")]
fn type_name(module: &naga::Module, ty: naga::Handle<naga::Type>) -> String {
    use naga::{ScalarKind, TypeInner, VectorSize};
    let scalar = |s: naga::Scalar| match (s.kind, s.width) {
        (ScalarKind::Float, 4) => "float",
        (ScalarKind::Sint, 4) => "int",
        (ScalarKind::Uint, 4) => "uint",
        (ScalarKind::Bool, _) => "bool",
        _ => "?",
    };
    match &module.types[ty].inner {
        TypeInner::Scalar(s) => scalar(*s).to_string(),
        TypeInner::Vector { size, scalar: s } => {
            let n = match size {
                VectorSize::Bi => 2,
                VectorSize::Tri => 3,
                VectorSize::Quad => 4,
            };
            let prefix = match scalar(*s) {
                "float" => "",
                "int" => "i",
                "uint" => "u",
                _ => "b",
            };
            format!("{prefix}vec{n}")
        }
        other => format!("{other:?}"),
    }
}

/// Collects the `location` slots of an entry point argument or result (a struct's members).
#[cfg(feature = "student-shaders")]
fn slots(
    module: &naga::Module,
    ty: naga::Handle<naga::Type>,
    binding: Option<&naga::Binding>,
    name: Option<&str>,
    out: &mut Vec<Slot>,
) {
    match binding {
        Some(naga::Binding::Location { location, .. }) => out.push(Slot {
            location: *location,
            ty: type_name(module, ty),
            name: name.unwrap_or("?").to_string(),
        }),
        Some(naga::Binding::BuiltIn(_)) => {}
        None => {
            if let naga::TypeInner::Struct { members, .. } = &module.types[ty].inner {
                for m in members {
                    slots(module, m.ty, m.binding.as_ref(), m.name.as_deref(), out);
                }
            }
        }
    }
}

/// The reference interface of a pipeline (`docs/shader-interface.md`).
struct Reference {
    vertex: &'static str,
    fragment: &'static str,
    /// What the vertex stage writes for the fragment stage.
    varyings: &'static [(u32, &'static str, &'static str)],
}

/// The vertex attributes the phong and gouraud pipelines provide (`mesh::layout`): vec3s.
fn vertex_inputs() -> Vec<(u32, &'static str, &'static str)> {
    crate::mesh::VertexLayout::PositionNormal
        .attributes()
        .iter()
        .map(|a| (a.location, "vec3", a.name))
        .collect()
}
const FRAGMENT_OUTPUT: (u32, &str, &str) = (0, "vec4", "out_color");
/// (set, binding, block, std140 size) of the interface's uniform blocks: the sizes of the Rust
/// mirrors, which `tests/interface.rs` checks against the shaders.
const BLOCKS: &[(u32, u32, &str, u32)] = &[
    (
        0,
        0,
        "Frame",
        std::mem::size_of::<crate::shading::uniforms::FrameBlock>() as u32,
    ),
    (
        1,
        0,
        "Object",
        std::mem::size_of::<crate::shading::uniforms::ObjectBlock>() as u32,
    ),
    (
        1,
        1,
        "Material",
        std::mem::size_of::<crate::shading::uniforms::MaterialBlock>() as u32,
    ),
];

fn reference(method: ShadingMethod) -> Option<Reference> {
    match method {
        ShadingMethod::Phong => Some(Reference {
            vertex: "fragment_lit.vert",
            fragment: "fragment_lit.frag",
            varyings: &[(0, "vec3", "v_position"), (1, "vec3", "v_normal")],
        }),
        ShadingMethod::Gouraud => Some(Reference {
            vertex: "vertex_lit.vert",
            fragment: "vertex_lit.frag",
            varyings: &[(0, "vec3", "v_shade"), (1, "vec3", "v_back_shade")],
        }),
        _ => None,
    }
}

/// A stage of vkshade's in a pipeline: identity is the module's address.
#[derive(Clone, Copy, Debug)]
pub struct UserStage(pub &'static CompiledShader);

impl PartialEq for UserStage {
    fn eq(&self, other: &Self) -> bool {
        std::ptr::eq(self.0, other.0)
    }
}
impl Eq for UserStage {}
impl std::hash::Hash for UserStage {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        std::ptr::hash(self.0, state)
    }
}

/// Students' stages in place of vkshade's, for the objects shaded with `method` (`phong`: the
/// fragment-lit pipeline, `fragment_lit.vert` + `fragment_lit.frag`; `gouraud`: the vertex-lit
/// pipeline, `vertex_lit.vert` + `vertex_lit.frag`). A stage left `None` stays vkshade's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct StageOverrides {
    pub method: ShadingMethod,
    pub vertex: Option<UserStage>,
    pub fragment: Option<UserStage>,
}

impl StageOverrides {
    /// Checks `vertex` and `fragment` against the interface of `method`'s pipeline and against
    /// each other.
    pub fn new(
        method: ShadingMethod,
        vertex: Option<&UserShader>,
        fragment: Option<&UserShader>,
    ) -> Result<StageOverrides, UserShaderError> {
        let reference = reference(method).ok_or_else(|| UserShaderError::Interface {
            file: vertex
                .or(fragment)
                .map(|s| s.file.clone())
                .unwrap_or_default(),
            message: format!(
                "students' shaders replace the stages of the phong or gouraud pipeline, not {}",
                method.name()
            ),
        })?;
        let describe = |s: &[(u32, &str, &str)]| {
            s.iter()
                .map(|(l, t, n)| format!("{t} {n} at location {l}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let reference_varyings: Vec<Slot> = reference
            .varyings
            .iter()
            .map(|&(location, ty, name)| Slot {
                location,
                ty: ty.into(),
                name: name.into(),
            })
            .collect();
        for shader in [vertex, fragment].into_iter().flatten() {
            check_resources(shader)?;
        }
        if let Some(v) = vertex {
            if v.module.stage != ShaderStage::Vertex {
                return Err(v.error("this is not a vertex shader".into()));
            }
            let vertex_inputs = vertex_inputs();
            for input in &v.inputs {
                let ok = vertex_inputs.iter().any(|&(l, t, n)| {
                    l == input.location && n == input.name && (t == input.ty || input.ty == "vec4")
                });
                if !ok {
                    return Err(v.error(format!(
                        "input {} {} at location {} is not a vertex attribute vkshade provides ({})",
                        input.ty,
                        input.name,
                        input.location,
                        describe(&vertex_inputs)
                    )));
                }
            }
        }
        if let Some(f) = fragment {
            if f.module.stage != ShaderStage::Fragment {
                return Err(f.error("this is not a fragment shader".into()));
            }
            let (ty, name) = (FRAGMENT_OUTPUT.1, FRAGMENT_OUTPUT.2);
            if !f.outputs.iter().any(|o| o.location == 0 && o.ty == ty) {
                return Err(f.error(format!(
                    "the shader must write the colour: layout(location = 0) out {ty} {name}"
                )));
            }
        }
        // The varyings: what the fragment stage reads, the vertex stage must write.
        let (written, writer) = match vertex {
            Some(v) => (v.outputs.clone(), v.file.display().to_string()),
            None => (reference_varyings.clone(), reference.vertex.to_string()),
        };
        let (read, reader, reader_file) = match fragment {
            Some(f) => (f.inputs.clone(), f.file.display().to_string(), Some(f)),
            None => (
                reference_varyings.clone(),
                reference.fragment.to_string(),
                None,
            ),
        };
        // Locations, types and names: a varying that lands at another varying's location (its
        // name elsewhere) would be read as the wrong quantity, which no type check can see.
        for input in &read {
            match written.iter().find(|o| o.location == input.location) {
                Some(o) if o.ty == input.ty && o.name == input.name => {}
                found => {
                    let what = match found {
                        Some(o) => format!("writes {} {} there", o.ty, o.name),
                        None => "does not write it".to_string(),
                    };
                    let passes = describe(reference.varyings);
                    let slot =
                        format!("{} {} at location {}", input.ty, input.name, input.location);
                    let method = method.name();
                    return Err(match (reader_file, vertex) {
                        (Some(f), None) => f.error(format!(
                            "this shader reads {slot}, but {writer} {what} (the {method} pipeline passes {passes}){}",
                            f.declared_and_used(&input.name)
                        )),
                        (_, Some(v)) => v.error(format!(
                            "{reader} reads {slot}, but this shader {what} (the {method} pipeline passes {passes})"
                        )),
                        (None, None) => unreachable!("nothing to check without a user stage"),
                    });
                }
            }
        }
        Ok(StageOverrides {
            method,
            vertex: vertex.map(|v| UserStage(v.module)),
            fragment: fragment.map(|f| UserStage(f.module)),
        })
    }

    /// The stage files these replace (for messages).
    pub fn replaced(&self) -> Vec<&'static str> {
        let Some(reference) = reference(self.method) else {
            return Vec::new();
        };
        let mut names = Vec::new();
        if self.vertex.is_some() {
            names.push(reference.vertex);
        }
        if self.fragment.is_some() {
            names.push(reference.fragment);
        }
        names
    }
}

#[cfg(feature = "student-shaders")]
impl StageOverrides {
    /// Compiles the stage files (`vertex`, `fragment`; at least one) and checks them against
    /// the pipeline [`StudentPipeline::of`] picks: what `render --frag/--vert` and a scene's
    /// `[shaders]` table do.
    pub fn compile_files(
        vertex: Option<&Path>,
        fragment: Option<&Path>,
        pipeline: Option<StudentPipeline>,
    ) -> Result<StageOverrides, UserShaderError> {
        let vertex = vertex
            .map(|p| UserShader::compile(p, ShaderStage::Vertex))
            .transpose()?;
        let fragment = fragment
            .map(|p| UserShader::compile(p, ShaderStage::Fragment))
            .transpose()?;
        let method = StudentPipeline::of(pipeline, fragment.is_some()).method();
        StageOverrides::new(method, vertex.as_ref(), fragment.as_ref())
    }
}

/// The pipelines whose stages students may replace.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum StudentPipeline {
    /// Phong shading: fragment_lit.vert + fragment_lit.frag.
    Phong,
    /// Gouraud shading: vertex_lit.vert + vertex_lit.frag.
    Gouraud,
}

impl StudentPipeline {
    pub fn method(self) -> ShadingMethod {
        match self {
            StudentPipeline::Phong => ShadingMethod::Phong,
            StudentPipeline::Gouraud => ShadingMethod::Gouraud,
        }
    }

    /// The one rule of which pipeline a student's stages replace stages of: `chosen` when given;
    /// else with a fragment stage the Phong pipeline, with a vertex stage alone the Gouraud one.
    pub fn of(chosen: Option<StudentPipeline>, has_fragment: bool) -> StudentPipeline {
        match chosen {
            Some(pipeline) => pipeline,
            None if has_fragment => StudentPipeline::Phong,
            None => StudentPipeline::Gouraud,
        }
    }
}

/// Uniform blocks only, at the interface's sets and bindings, no larger than the interface's.
fn check_resources(shader: &UserShader) -> Result<(), UserShaderError> {
    for (binding, size, name) in &shader.resources {
        let Some((set, binding)) = *binding else {
            return Err(shader.error(format!(
                "{name}: push constants are not part of vkshade's shader interface"
            )));
        };
        match BLOCKS.iter().find(|b| b.0 == set && b.1 == binding) {
            // interface.glsl's instance names are its blocks' in lower case.
            Some(&(_, _, block, _)) if *name != block.to_lowercase() => {
                let instance = block.to_lowercase();
                return Err(shader.error(format!(
                    "{name}: your own uniform block at set {set}, binding {binding}, where interface.glsl already declares the block {block} as '{instance}': remove your block and use {instance}.… (docs/shader-interface.md lists its members)"
                )));
            }
            Some(&(_, _, _, max)) if *size <= max => {}
            Some(&(_, _, block, max)) => {
                return Err(shader.error(format!(
                    "uniform block {name} at set {set}, binding {binding} is {size} bytes, larger than vkshade's {block} block ({max} bytes): #include \"interface.glsl\" instead of declaring it"
                )));
            }
            None => {
                return Err(shader.error(format!(
                    "{name}: only the uniform blocks of interface.glsl exist (Frame at set 0, binding 0; Object and Material at set 1, bindings 0 and 1)"
                )));
            }
        }
    }
    Ok(())
}
