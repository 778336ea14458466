//! The SPIR-V that build.rs compiled from `shaders/`, and the uniform-block layouts naga computed.

/// The pipeline stage a module is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShaderStage {
    Vertex,
    Fragment,
}

/// One compiled stage: its source file name in `shaders/` and its SPIR-V bytes.
#[derive(Clone, Copy, Debug)]
pub struct CompiledShader {
    pub name: &'static str,
    pub stage: ShaderStage,
    pub spirv: &'static [u8],
}

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));

/// The compiled module built from `shaders/<name>`, if there is one.
pub fn find(name: &str) -> Option<&'static CompiledShader> {
    SHADERS.iter().find(|s| s.name == name)
}
