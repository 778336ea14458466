//! `#[repr(C)]` mirrors of the uniform blocks in `shaders/interface.glsl` (std140 layout).
//!
//! The offsets are checked twice: at compile time below against the std140 rules written out by
//! hand, and in `tests/interface.rs` against the layout naga computed from the shaders themselves.

use std::mem::{offset_of, size_of};

use bytemuck::{Pod, Zeroable};
use glam::{DMat4, DVec3};

use super::{LightKind, MAX_LIGHTS, Material, SpecularModel, ViewLight};
use crate::shader_constants;

/// `Light` in `interface.glsl`: 96 bytes per array element.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct LightBlock {
    pub position: [f32; 4],
    pub direction: [f32; 4],
    pub intensity: [f32; 4],
    pub attenuation: [f32; 4],
    /// cos(cutoff), cos(inner edge), exponent, unused.
    pub spot: [f32; 4],
    pub kind: i32,
    pub _pad: [i32; 3],
}

/// The `Frame` block (set 0, binding 0).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FrameBlock {
    /// Column-major view → clip matrix.
    pub projection: [f32; 16],
    pub ambient: [f32; 4],
    pub light_count: i32,
    pub orthographic: i32,
    /// Width and height of the image in pixels.
    pub viewport: [f32; 2],
    pub lights: [LightBlock; MAX_LIGHTS],
}

/// The `Object` block (set 1, binding 0).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct ObjectBlock {
    pub model_view: [f32; 16],
    pub normal_matrix: [f32; 16],
    pub clamp_vertex_shades: i32,
    pub two_sided: i32,
    pub id: i32,
    pub outline_width: f32,
    pub outline_color: [f32; 4],
}

/// The `Material` block (set 1, binding 1).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct MaterialBlock {
    pub ka: [f32; 4],
    pub kd: [f32; 4],
    pub ks: [f32; 4],
    pub emission: [f32; 4],
    pub shininess: f32,
    pub specular_model: i32,
    pub _pad: [i32; 2],
    pub toon_dark: [f32; 4],
    pub toon_light: [f32; 4],
    pub toon_highlight: [f32; 4],
    /// x: the diffuse step, y: the highlight step.
    pub toon_thresholds: [f32; 4],
}

// std140 by hand: vec4 and mat4 columns align to 16, an array of structs has a 16-aligned stride,
// scalars align to 4, and a block's size rounds up to 16.
const _: () = {
    assert!(offset_of!(LightBlock, direction) == 16);
    assert!(offset_of!(LightBlock, spot) == 64);
    assert!(offset_of!(LightBlock, kind) == 80);
    assert!(size_of::<LightBlock>() == 96);
    assert!(offset_of!(FrameBlock, ambient) == 64);
    assert!(offset_of!(FrameBlock, light_count) == 80);
    assert!(offset_of!(FrameBlock, orthographic) == 84);
    assert!(offset_of!(FrameBlock, viewport) == 88);
    assert!(offset_of!(FrameBlock, lights) == 96);
    assert!(size_of::<FrameBlock>() == 96 + 96 * MAX_LIGHTS);
    assert!(offset_of!(ObjectBlock, normal_matrix) == 64);
    assert!(offset_of!(ObjectBlock, clamp_vertex_shades) == 128);
    assert!(offset_of!(ObjectBlock, two_sided) == 132);
    assert!(offset_of!(ObjectBlock, id) == 136);
    assert!(offset_of!(ObjectBlock, outline_width) == 140);
    assert!(offset_of!(ObjectBlock, outline_color) == 144);
    assert!(size_of::<ObjectBlock>() == 160);
    assert!(offset_of!(MaterialBlock, emission) == 48);
    assert!(offset_of!(MaterialBlock, shininess) == 64);
    assert!(offset_of!(MaterialBlock, specular_model) == 68);
    assert!(offset_of!(MaterialBlock, toon_dark) == 80);
    assert!(offset_of!(MaterialBlock, toon_thresholds) == 128);
    assert!(size_of::<MaterialBlock>() == 144);
};

include!(concat!(env!("OUT_DIR"), "/block_layouts.rs"));

/// (member path, offset, size) of every mirror, written like build.rs's [`BLOCK_LAYOUTS`].
pub fn mirror_layouts() -> Vec<(&'static str, &'static str, u32, u32)> {
    macro_rules! member {
        ($block:literal, $ty:ty, $field:ident, $fty:ty) => {
            (
                $block,
                stringify!($field),
                offset_of!($ty, $field) as u32,
                size_of::<$fty>() as u32,
            )
        };
    }
    vec![
        ("Frame", "", 0, size_of::<FrameBlock>() as u32),
        member!("Frame", FrameBlock, projection, [f32; 16]),
        member!("Frame", FrameBlock, ambient, [f32; 4]),
        member!("Frame", FrameBlock, light_count, i32),
        member!("Frame", FrameBlock, orthographic, i32),
        member!("Frame", FrameBlock, viewport, [f32; 2]),
        member!("Frame", FrameBlock, lights, [LightBlock; MAX_LIGHTS]),
        (
            "Frame",
            "lights[].position",
            offset_of!(LightBlock, position) as u32,
            16,
        ),
        (
            "Frame",
            "lights[].direction",
            offset_of!(LightBlock, direction) as u32,
            16,
        ),
        (
            "Frame",
            "lights[].intensity",
            offset_of!(LightBlock, intensity) as u32,
            16,
        ),
        (
            "Frame",
            "lights[].attenuation",
            offset_of!(LightBlock, attenuation) as u32,
            16,
        ),
        (
            "Frame",
            "lights[].spot",
            offset_of!(LightBlock, spot) as u32,
            16,
        ),
        (
            "Frame",
            "lights[].kind",
            offset_of!(LightBlock, kind) as u32,
            4,
        ),
        ("Material", "", 0, size_of::<MaterialBlock>() as u32),
        member!("Material", MaterialBlock, ka, [f32; 4]),
        member!("Material", MaterialBlock, kd, [f32; 4]),
        member!("Material", MaterialBlock, ks, [f32; 4]),
        member!("Material", MaterialBlock, emission, [f32; 4]),
        member!("Material", MaterialBlock, shininess, f32),
        member!("Material", MaterialBlock, specular_model, i32),
        member!("Material", MaterialBlock, toon_dark, [f32; 4]),
        member!("Material", MaterialBlock, toon_light, [f32; 4]),
        member!("Material", MaterialBlock, toon_highlight, [f32; 4]),
        member!("Material", MaterialBlock, toon_thresholds, [f32; 4]),
        ("Object", "", 0, size_of::<ObjectBlock>() as u32),
        member!("Object", ObjectBlock, model_view, [f32; 16]),
        member!("Object", ObjectBlock, normal_matrix, [f32; 16]),
        member!("Object", ObjectBlock, clamp_vertex_shades, i32),
        member!("Object", ObjectBlock, two_sided, i32),
        member!("Object", ObjectBlock, id, i32),
        member!("Object", ObjectBlock, outline_width, f32),
        member!("Object", ObjectBlock, outline_color, [f32; 4]),
    ]
}

fn vec4(v: DVec3, w: f32) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, w]
}

fn mat4(m: &DMat4) -> [f32; 16] {
    m.as_mat4().to_cols_array()
}

/// The inverse transpose of `model_view`, for normals, scaled by a power of two so that its
/// largest entry is between 2⁻³² and 2³² when it is not already. The shaders normalize what it
/// gives, so a scale does not change a normal's direction; but a scale of 1e-25 on one axis
/// gives entries of 1e25, whose squares overflow f32 in `length()` (the normal would become 0).
/// A power of two is exact, and matrices of ordinary scenes are left as they are.
pub fn normal_matrix(model_view: &DMat4) -> DMat4 {
    let m = model_view.inverse().transpose();
    let largest = [m.x_axis, m.y_axis, m.z_axis]
        .iter()
        .map(|c| c.truncate().abs().max_element())
        .fold(0.0, f64::max);
    if largest == 0.0 || !largest.is_finite() || (2f64.powi(-32)..=2f64.powi(32)).contains(&largest)
    {
        return m;
    }
    m * 2f64.powi(-largest.log2().round() as i32)
}

impl LightBlock {
    pub fn new(light: &ViewLight) -> Self {
        LightBlock {
            position: vec4(light.position, 1.0),
            direction: vec4(light.direction, 0.0),
            intensity: vec4(light.intensity, 0.0),
            attenuation: vec4(light.attenuation, 0.0),
            spot: [
                light.cos_cutoff as f32,
                light.cos_inner as f32,
                light.exponent as f32,
                0.0,
            ],
            kind: match light.kind {
                LightKind::Directional => shader_constants::LIGHT_DIRECTIONAL,
                LightKind::Point => shader_constants::LIGHT_POINT,
                LightKind::Spot => shader_constants::LIGHT_SPOT,
            },
            _pad: [0; 3],
        }
    }
}

impl FrameBlock {
    /// The frame's uniforms; `lights` must hold at most [`MAX_LIGHTS`] (the scene checks it).
    /// `orthographic`: the camera's projection is orthographic (V = +z everywhere).
    pub fn new(
        projection: &DMat4,
        ambient: DVec3,
        lights: &[ViewLight],
        orthographic: bool,
        viewport: [u32; 2],
    ) -> Self {
        let mut blocks = [LightBlock::default(); MAX_LIGHTS];
        for (block, light) in blocks.iter_mut().zip(lights) {
            *block = LightBlock::new(light);
        }
        FrameBlock {
            projection: mat4(projection),
            ambient: vec4(ambient, 0.0),
            light_count: lights.len().min(MAX_LIGHTS) as i32,
            orthographic: orthographic as i32,
            viewport: viewport.map(|v| v as f32),
            lights: blocks,
        }
    }
}

impl ObjectBlock {
    /// `model_view` in f64; the normal matrix is its inverse transpose, also computed in f64.
    /// `id` is the object's index in its scene.
    pub fn new(model_view: &DMat4, clamp_vertex_shades: bool, two_sided: bool, id: usize) -> Self {
        ObjectBlock {
            model_view: mat4(model_view),
            normal_matrix: mat4(&normal_matrix(model_view)),
            clamp_vertex_shades: clamp_vertex_shades as i32,
            two_sided: two_sided as i32,
            id: id as i32,
            outline_width: 0.0,
            outline_color: [0.0, 0.0, 0.0, 1.0],
        }
    }

    /// The same block with a silhouette outline `width` pixels wide in `color`.
    pub fn with_outline(self, width: f64, color: DVec3) -> Self {
        ObjectBlock {
            outline_width: width as f32,
            outline_color: vec4(color, 1.0),
            ..self
        }
    }
}

impl MaterialBlock {
    pub fn new(material: &Material) -> Self {
        MaterialBlock {
            ka: vec4(material.ka, 0.0),
            kd: vec4(material.kd, 0.0),
            ks: vec4(material.ks, 0.0),
            emission: vec4(material.emission, 0.0),
            shininess: material.shininess as f32,
            specular_model: match material.specular {
                SpecularModel::Phong => shader_constants::SPECULAR_PHONG,
                SpecularModel::Blinn => shader_constants::SPECULAR_BLINN,
            },
            _pad: [0; 2],
            toon_dark: vec4(material.toon.dark, 0.0),
            toon_light: vec4(material.toon.light, 0.0),
            toon_highlight: vec4(material.toon.highlight, 0.0),
            toon_thresholds: [
                material.toon.threshold as f32,
                material.toon.highlight_threshold as f32,
                0.0,
                0.0,
            ],
        }
    }
}
