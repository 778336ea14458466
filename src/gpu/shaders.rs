//! The SPIR-V that build.rs compiled from `shaders/`, and the uniform-block layouts naga computed.

/// The pipeline stage a module is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShaderStage {
    Vertex,
    Fragment,
    Compute,
}

/// One compiled module: the stage file in `shaders/` it comes from (or its AOV variant's name),
/// which variant switches (`shading::feature_bits`) are on, and its SPIR-V bytes.
#[derive(Clone, Copy, Debug)]
pub struct CompiledShader {
    pub name: &'static str,
    pub stage: ShaderStage,
    /// The switches compiled in (only relevant ones: see `relevant`).
    pub features: u32,
    /// The switches that change this stage at all; the others make no difference to it.
    pub relevant: u32,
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

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));

/// The uber module of `shaders/<name>`: every feature compiled in.
pub fn find(name: &str) -> Option<&'static CompiledShader> {
    select(name, crate::shading::feature_bits::ALL)
}

/// The smallest module of `shaders/<name>` whose features cover `wanted` (a superset, on the
/// switches that matter to it). Every useful combination is compiled, so this is normally an
/// exact match; the uber module covers everything. The kind-check bits are a number, not a set
/// (`feature_bits::directional_slots`): a module covers only that number, or, with both bits,
/// any.
pub fn select(name: &str, wanted: u32) -> Option<&'static CompiledShader> {
    use crate::shading::feature_bits::KIND_CHECK;
    SHADERS
        .iter()
        .filter(|s| s.name == name && (wanted & s.relevant) & !s.features == 0)
        .filter(|s| {
            let split = s.features & KIND_CHECK;
            s.relevant & KIND_CHECK == 0 || split == KIND_CHECK || split == wanted & KIND_CHECK
        })
        .min_by_key(|s| s.features.count_ones())
}
