//! A compiled shader module, as the pipelines take it: SPIR-V, deflated, with its stage.

/// The pipeline stage a module is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShaderStage {
    Vertex,
    Fragment,
    Compute,
}

/// One compiled module: a name to report it by (its stage file in `shaders/`, or a student's
/// file), its stage, and its SPIR-V bytes.
#[derive(Clone, Copy, Debug)]
pub struct CompiledShader {
    pub name: &'static str,
    pub stage: ShaderStage,
    /// The SPIR-V, deflated (`spirv` inflates it).
    pub deflated_spirv: &'static [u8],
}

impl CompiledShader {
    /// The SPIR-V bytes (little-endian words).
    pub fn spirv(&self) -> Vec<u8> {
        // The bytes come from build.rs or `UserShader::compile`, which deflated them in-process:
        // inflating cannot fail short of memory corruption, and an empty module fails loudly
        // at `read_spv` / vkCreateShaderModule.
        miniz_oxide::inflate::decompress_to_vec(self.deflated_spirv).unwrap_or_default()
    }
}
