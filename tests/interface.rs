//! The Rust mirrors of the uniform blocks against the std140 layout naga computed from the
//! shaders (build.rs writes it), and every compiled module through `spirv-val`.

use std::collections::BTreeSet;

use vkshade::render::variant::SHADERS;
use vkshade::shading::uniforms::{BLOCK_LAYOUTS, mirror_layouts};

#[test]
fn rust_mirrors_match_the_shader_blocks() {
    let shader: BTreeSet<_> = BLOCK_LAYOUTS.iter().copied().collect();
    let rust: BTreeSet<_> = mirror_layouts().into_iter().collect();
    let missing: Vec<_> = shader.difference(&rust).collect();
    let extra: Vec<_> = rust.difference(&shader).collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "uniform layouts differ.\n in the shaders, not in Rust: {missing:?}\n in Rust, not in the shaders: {extra:?}"
    );
}

#[test]
fn every_module_passes_spirv_val() {
    let dir = tempfile::tempdir().unwrap();
    for module in SHADERS {
        let shader = &module.shader;
        let path = dir.path().join(format!("{}.spv", shader.name));
        std::fs::write(&path, shader.spirv()).unwrap();
        let out = std::process::Command::new("spirv-val")
            .args(["--target-env", "vulkan1.3"])
            .arg(&path)
            .output()
            .expect("spirv-val is needed (apt-get install spirv-tools)");
        assert!(
            out.status.success(),
            "{}: {}",
            shader.name,
            String::from_utf8_lossy(&out.stderr)
        );
    }
    assert!(SHADERS.len() >= 4);
}
