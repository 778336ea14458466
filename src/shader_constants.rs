//! The numbers the shaders and the Rust code share, each defined once, here.
//!
//! build.rs includes this file and writes two GLSL headers from [`INTERFACE_DEFINES`] and
//! [`PASS_DEFINES`]: `constants.glsl` (included by `shaders/interface.glsl`, so every shader and
//! every student's shader sees it) and `passes.glsl` (included by the compute stages). Both are
//! built-in sources of the shader compiler, in build.rs and for students' shaders at run time
//! alike (`user_shader::BUILTIN_SOURCES`); neither exists in `shaders/`. What cannot be a
//! `#define` (a push-constant block's size, a workgroup size, the storage buffers a compute stage
//! binds) build.rs reads back from the module naga compiled and checks against
//! [`COMPUTE_STAGES`]: a mismatch fails `cargo build`, naming the stage and the constant.
//! (This file uses nothing outside itself, so that build.rs can include it.)

/// How many lights one scene may have: the size of `frame.lights` (`MAX_LIGHTS`).
pub const MAX_LIGHTS: usize = 16;

/// `Light.kind` of a directional light (`LIGHT_DIRECTIONAL`).
pub const LIGHT_DIRECTIONAL: i32 = 0;
/// `Light.kind` of a point light (`LIGHT_POINT`).
pub const LIGHT_POINT: i32 = 1;
/// `Light.kind` of a spot light (`LIGHT_SPOT`).
pub const LIGHT_SPOT: i32 = 2;

/// `Material.specular_model` for (R·V)^n (`SPECULAR_PHONG`).
pub const SPECULAR_PHONG: i32 = 0;
/// `Material.specular_model` for (N·H)^n (`SPECULAR_BLINN`).
pub const SPECULAR_BLINN: i32 = 1;

/// Below this distance a point or spot light is "on" the surface: no direction, no light
/// (`MIN_LIGHT_DISTANCE`; f32 in the shaders, f64 in the reference).
pub const MIN_LIGHT_DISTANCE: f64 = 1e-6;

/// The smallest denominator of the radial attenuation, which keeps f_rad finite in f32 when
/// c = 0 and a light is very close (`MIN_ATTENUATION_DENOMINATOR`).
pub const MIN_ATTENUATION_DENOMINATOR: f64 = 1e-20;

/// The workgroup size of the passes that light (or push) one vertex or triangle per invocation:
/// `vertex_lighting.comp`, `face_lighting.comp` and `outline_push.comp` (`PRELIGHT_GROUP`).
pub const PRELIGHT_GROUP: u32 = 64;

/// Bytes of the prelight passes' push constants: the count and the floats of one vertex (or
/// triangle) in and of one vertex out, three `uint`s.
pub const PRELIGHT_PUSH_BYTES: u32 = 12;

/// The prelight passes' storage buffers (set 2): what they read, what they write.
pub const PRELIGHT_STORAGE_BUFFERS: u32 = 2;
/// The binding of what a prelight pass reads (`PRELIGHT_IN_BINDING`).
pub const PRELIGHT_IN_BINDING: u32 = 0;
/// The binding of what a prelight pass writes (`PRELIGHT_OUT_BINDING`).
pub const PRELIGHT_OUT_BINDING: u32 = 1;

/// The pixels along each side of a block of the frame's depth copy, whose farthest depth
/// `outline_depth_tiles.comp` finds and `outline_cull.comp` reads (`DEPTH_TILE`).
pub const DEPTH_TILE: u32 = 8;

/// The workgroup size of `outline_depth_tiles.comp`, one invocation per block
/// (`OUTLINE_TILES_GROUP`).
pub const OUTLINE_TILES_GROUP: u32 = 64;

/// The workgroup size of `outline_cull.comp` (`OUTLINE_CULL_GROUP`).
pub const OUTLINE_CULL_GROUP: u32 = 64;

/// The triangles one invocation of `outline_cull.comp` tests, a run (`OUTLINE_CULL_RUN`).
pub const OUTLINE_CULL_RUN: u32 = 64;

/// The invocations of `outline_pack.comp`'s one workgroup, each packing a slice of the runs
/// (`OUTLINE_PACK_SLICES`).
pub const OUTLINE_PACK_SLICES: u32 = 64;

/// Bytes of the outline passes' push constants: the triangle count, the winding of the front
/// and the rasterizer's snapping (`uint`, `uint`, `float`).
pub const OUTLINE_PUSH_BYTES: u32 = 12;

/// The outline passes' storage buffers (set 2), the bindings below.
pub const OUTLINE_STORAGE_BUFFERS: u32 = 8;
/// The hull's vertices, pushed (`OUTLINE_PUSHED_BINDING`).
pub const OUTLINE_PUSHED_BINDING: u32 = 0;
/// The hull's triangles (`OUTLINE_TRIANGLES_BINDING`).
pub const OUTLINE_TRIANGLES_BINDING: u32 = 1;
/// Each run's kept triangles (`OUTLINE_CHOSEN_BINDING`).
pub const OUTLINE_CHOSEN_BINDING: u32 = 2;
/// How many triangles each run keeps (`OUTLINE_COUNTS_BINDING`).
pub const OUTLINE_COUNTS_BINDING: u32 = 3;
/// The draw's index buffer, packed (`OUTLINE_KEPT_BINDING`).
pub const OUTLINE_KEPT_BINDING: u32 = 4;
/// The draw's parameters (`OUTLINE_COMMAND_BINDING`).
pub const OUTLINE_COMMAND_BINDING: u32 = 5;
/// The frame's depth copy (`OUTLINE_DEPTH_BINDING`).
pub const OUTLINE_DEPTH_BINDING: u32 = 6;
/// Each block's farthest depth (`OUTLINE_TILES_BINDING`).
pub const OUTLINE_TILES_BINDING: u32 = 7;

/// The outline passes' bindings, in the order of their storage buffers.
pub const OUTLINE_BINDINGS: [u32; OUTLINE_STORAGE_BUFFERS as usize] = [
    OUTLINE_PUSHED_BINDING,
    OUTLINE_TRIANGLES_BINDING,
    OUTLINE_CHOSEN_BINDING,
    OUTLINE_COUNTS_BINDING,
    OUTLINE_KEPT_BINDING,
    OUTLINE_COMMAND_BINDING,
    OUTLINE_DEPTH_BINDING,
    OUTLINE_TILES_BINDING,
];

/// The per-pixel lighting pass's storage images (set 2), which the surface draws wrote: the
/// view-space position and tag (`SURFACE_POSITIONS_BINDING`), the normal
/// (`SURFACE_NORMALS_BINDING`).
pub const SURFACE_IMAGES: u32 = 2;
/// Bytes of the push constants of the per-pixel path's surface draws and lighting passes: the
/// part's tag, one `uint` (`Part` in `shaders/surface.glsl`).
pub const SURFACE_TAG_PUSH_BYTES: u32 = 4;

/// The vertex and fragment stages that read push constants, and how many bytes the Rust side
/// pushes to them; build.rs checks each module's push-constant block against it (a stage not
/// listed may have none).
pub const DRAW_PUSH_CONSTANTS: &[(&str, u32)] = &[
    ("surface.frag", SURFACE_TAG_PUSH_BYTES),
    ("per_pixel_lit.frag", SURFACE_TAG_PUSH_BYTES),
    ("per_pixel_toon.frag", SURFACE_TAG_PUSH_BYTES),
];

/// The binding of the surface positions (`SURFACE_POSITIONS_BINDING`).
pub const SURFACE_POSITIONS_BINDING: u32 = 0;
/// The binding of the surface normals (`SURFACE_NORMALS_BINDING`).
pub const SURFACE_NORMALS_BINDING: u32 = 1;

// Each set's bindings are 0, 1, … in order: a set is made from its buffers in binding order.
const _: () = {
    assert!(PRELIGHT_IN_BINDING == 0 && PRELIGHT_OUT_BINDING == 1);
    assert!(PRELIGHT_STORAGE_BUFFERS == 2);
    assert!(SURFACE_POSITIONS_BINDING == 0 && SURFACE_NORMALS_BINDING == 1);
    assert!(SURFACE_IMAGES == 2);
    let mut i = 0;
    while i < OUTLINE_BINDINGS.len() {
        assert!(OUTLINE_BINDINGS[i] == i as u32);
        i += 1;
    }
};

/// A value as a GLSL `#define` writes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GlslValue {
    /// An `int` literal (`16`).
    Int(i64),
    /// A `uint` literal (`64u`).
    Uint(u32),
    /// A `float` literal, written as Rust writes the f64 (`1e-6`).
    Float(f64),
}

impl GlslValue {
    /// The literal's text.
    pub fn literal(self) -> String {
        match self {
            GlslValue::Int(v) => v.to_string(),
            GlslValue::Uint(v) => format!("{v}u"),
            GlslValue::Float(v) => {
                let text = format!("{v:?}");
                if text.contains(['.', 'e', 'E']) {
                    text
                } else {
                    format!("{text}.0")
                }
            }
        }
    }
}

/// The `#define`s of `constants.glsl` (included by `interface.glsl`).
pub const INTERFACE_DEFINES: &[(&str, GlslValue)] = &[
    ("MAX_LIGHTS", GlslValue::Int(MAX_LIGHTS as i64)),
    (
        "LIGHT_DIRECTIONAL",
        GlslValue::Int(LIGHT_DIRECTIONAL as i64),
    ),
    ("LIGHT_POINT", GlslValue::Int(LIGHT_POINT as i64)),
    ("LIGHT_SPOT", GlslValue::Int(LIGHT_SPOT as i64)),
    ("SPECULAR_PHONG", GlslValue::Int(SPECULAR_PHONG as i64)),
    ("SPECULAR_BLINN", GlslValue::Int(SPECULAR_BLINN as i64)),
    ("MIN_LIGHT_DISTANCE", GlslValue::Float(MIN_LIGHT_DISTANCE)),
    (
        "MIN_ATTENUATION_DENOMINATOR",
        GlslValue::Float(MIN_ATTENUATION_DENOMINATOR),
    ),
];

/// The `#define`s of `passes.glsl` (included by the compute stages): workgroup sizes, bindings
/// and `DEPTH_TILE` as `int`s (as `layout(…)` has always been written, so the modules stay the
/// same; a pass that computes with a workgroup size in `uint`s writes `uint(…)`), the run's
/// length as a `uint`.
pub const PASS_DEFINES: &[(&str, GlslValue)] = &[
    ("PRELIGHT_GROUP", GlslValue::Int(PRELIGHT_GROUP as i64)),
    (
        "PRELIGHT_IN_BINDING",
        GlslValue::Int(PRELIGHT_IN_BINDING as i64),
    ),
    (
        "PRELIGHT_OUT_BINDING",
        GlslValue::Int(PRELIGHT_OUT_BINDING as i64),
    ),
    ("DEPTH_TILE", GlslValue::Int(DEPTH_TILE as i64)),
    (
        "OUTLINE_TILES_GROUP",
        GlslValue::Int(OUTLINE_TILES_GROUP as i64),
    ),
    (
        "OUTLINE_CULL_GROUP",
        GlslValue::Int(OUTLINE_CULL_GROUP as i64),
    ),
    ("OUTLINE_CULL_RUN", GlslValue::Uint(OUTLINE_CULL_RUN)),
    (
        "OUTLINE_PACK_SLICES",
        GlslValue::Int(OUTLINE_PACK_SLICES as i64),
    ),
    (
        "OUTLINE_PUSHED_BINDING",
        GlslValue::Int(OUTLINE_PUSHED_BINDING as i64),
    ),
    (
        "OUTLINE_TRIANGLES_BINDING",
        GlslValue::Int(OUTLINE_TRIANGLES_BINDING as i64),
    ),
    (
        "OUTLINE_CHOSEN_BINDING",
        GlslValue::Int(OUTLINE_CHOSEN_BINDING as i64),
    ),
    (
        "OUTLINE_COUNTS_BINDING",
        GlslValue::Int(OUTLINE_COUNTS_BINDING as i64),
    ),
    (
        "OUTLINE_KEPT_BINDING",
        GlslValue::Int(OUTLINE_KEPT_BINDING as i64),
    ),
    (
        "OUTLINE_COMMAND_BINDING",
        GlslValue::Int(OUTLINE_COMMAND_BINDING as i64),
    ),
    (
        "OUTLINE_DEPTH_BINDING",
        GlslValue::Int(OUTLINE_DEPTH_BINDING as i64),
    ),
    (
        "OUTLINE_TILES_BINDING",
        GlslValue::Int(OUTLINE_TILES_BINDING as i64),
    ),
    (
        "SURFACE_POSITIONS_BINDING",
        GlslValue::Int(SURFACE_POSITIONS_BINDING as i64),
    ),
    (
        "SURFACE_NORMALS_BINDING",
        GlslValue::Int(SURFACE_NORMALS_BINDING as i64),
    ),
];

/// A GLSL header of `defines`, one `#define` a line.
pub fn glsl_header(about: &str, defines: &[(&str, GlslValue)]) -> String {
    let mut text = format!(
        "// {about}\n// Generated by build.rs from src/shader_constants.rs: change the numbers there.\n"
    );
    for (name, value) in defines {
        text.push_str(&format!("#define {name} {}\n", value.literal()));
    }
    text
}

/// What the Rust side assumes of one compute stage, which build.rs checks against the module.
#[derive(Clone, Copy, Debug)]
pub struct ComputeStage {
    /// The stage file in `shaders/`.
    pub file: &'static str,
    /// `local_size_x` (y and z are 1): the Rust side divides the work into groups of it.
    pub workgroup_size: u32,
    /// The pipeline layout's push-constant bytes: the stage's push-constant block may not be
    /// larger, and a stage that has one must fill them exactly.
    pub push_constant_bytes: u32,
    /// The storage buffers of set 2: every binding the stage uses lies below.
    pub storage_buffers: u32,
}

/// Every compute stage of `shaders/`, as the renderer dispatches it.
pub const COMPUTE_STAGES: &[ComputeStage] = &[
    ComputeStage {
        file: "vertex_lighting.comp",
        workgroup_size: PRELIGHT_GROUP,
        push_constant_bytes: PRELIGHT_PUSH_BYTES,
        storage_buffers: PRELIGHT_STORAGE_BUFFERS,
    },
    ComputeStage {
        file: "face_lighting.comp",
        workgroup_size: PRELIGHT_GROUP,
        push_constant_bytes: PRELIGHT_PUSH_BYTES,
        storage_buffers: PRELIGHT_STORAGE_BUFFERS,
    },
    ComputeStage {
        file: "outline_push.comp",
        workgroup_size: PRELIGHT_GROUP,
        push_constant_bytes: PRELIGHT_PUSH_BYTES,
        storage_buffers: PRELIGHT_STORAGE_BUFFERS,
    },
    ComputeStage {
        file: "outline_depth_tiles.comp",
        workgroup_size: OUTLINE_TILES_GROUP,
        push_constant_bytes: OUTLINE_PUSH_BYTES,
        storage_buffers: OUTLINE_STORAGE_BUFFERS,
    },
    ComputeStage {
        file: "outline_cull.comp",
        workgroup_size: OUTLINE_CULL_GROUP,
        push_constant_bytes: OUTLINE_PUSH_BYTES,
        storage_buffers: OUTLINE_STORAGE_BUFFERS,
    },
    ComputeStage {
        file: "outline_pack.comp",
        workgroup_size: OUTLINE_PACK_SLICES,
        push_constant_bytes: OUTLINE_PUSH_BYTES,
        storage_buffers: OUTLINE_STORAGE_BUFFERS,
    },
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_are_glsls() {
        assert_eq!(GlslValue::Int(16).literal(), "16");
        assert_eq!(GlslValue::Uint(64).literal(), "64u");
        assert_eq!(GlslValue::Float(1e-6).literal(), "1e-6");
        assert_eq!(GlslValue::Float(1e-20).literal(), "1e-20");
        assert_eq!(GlslValue::Float(2.0).literal(), "2.0");
        assert_eq!(GlslValue::Float(0.5).literal(), "0.5");
    }
}
