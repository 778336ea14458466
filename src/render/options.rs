//! What a render is asked for, what it gives back, and why it can fail.

use crate::gpu::{Format, GpuError, TargetDesc};
use crate::image::{FloatImage, Rendered};
use crate::scene::SceneError;
use crate::shading::ShadingMethod;
use crate::user_shader::StageOverrides;

/// The colour attachment a frame is rendered into.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TargetFormat {
    /// `R8G8B8A8_SRGB`: the linear result is sRGB-encoded (and saturated) by the hardware store.
    Srgb8,
    /// `R32G32B32A32_SFLOAT`: the linear result as computed, values above 1 kept.
    Float32,
}

impl TargetFormat {
    pub(crate) fn gpu(self) -> Format {
        match self {
            TargetFormat::Srgb8 => Format::Srgb8,
            TargetFormat::Float32 => Format::Rgba32Float,
        }
    }

    /// The format of a file name's extension: `.png` is 8-bit sRGB, `.exr` linear float.
    pub fn of_path(path: &std::path::Path) -> Option<TargetFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "png" => Some(TargetFormat::Srgb8),
            "exr" => Some(TargetFormat::Float32),
            _ => None,
        }
    }
}

/// Float attachments 1..=7 of an AOV frame (`shaders/aov_outputs.glsl`).
pub(crate) const AOV_ATTACHMENTS: usize = 7;

/// The colour attachments' formats: the colour, then with per-term images seven float ones.
pub(crate) fn attachment_formats(format: TargetFormat, aovs: bool) -> Vec<Format> {
    let mut formats = vec![format.gpu()];
    if aovs {
        formats.extend([Format::Rgba32Float; AOV_ATTACHMENTS]);
    }
    formats
}

/// What a frame of a scene needs besides its colours and depth, decided once from the scene and
/// the options ([`budget::frame_plan`](super::budget::frame_plan)) and used by the budget, the
/// size check, the preparation and the schedule alike.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FramePlan {
    /// A copy of the depth, for the culled outlines' passes.
    pub copies_depth: bool,
    /// Fragment-lit and toon objects lit once per pixel, from surface images.
    pub per_pixel: bool,
}

/// The attachments of a `width` × `height` frame with `msaa` samples per pixel under `options`:
/// colour (cleared to `background`), and with per-term images seven float attachments (cleared
/// to 0); the depth copy and the surface images as `plan` says.
pub(crate) fn target_desc(
    width: u32,
    height: u32,
    options: RenderOptions,
    msaa: u32,
    background: glam::DVec3,
    plan: FramePlan,
) -> TargetDesc {
    let b = background.as_vec3();
    let background = [b.x, b.y, b.z, 1.0];
    let colors = attachment_formats(options.format, options.aovs)
        .into_iter()
        .enumerate()
        .map(|(i, format)| (format, if i == 0 { background } else { [0.0; 4] }))
        .collect();
    TargetDesc {
        width,
        height,
        colors,
        samples: msaa,
        surfaces: match plan.per_pixel {
            true => super::per_pixel::SURFACES.to_vec(),
            false => Vec::new(),
        },
        depth_copyable: plan.copies_depth,
    }
}

/// One per-term image ("arbitrary output value") a frame can write besides its colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Aov {
    /// View-space position (xyz).
    Position,
    /// View-space unit normal as lit (flipped on the back of two-sided objects).
    Normal,
    /// I_emit.
    Emission,
    /// k_a I_a.
    Ambient,
    /// Σ_l f_rad f_ang k_d I_l (N·L).
    Diffuse,
    /// Σ_l f_rad f_ang k_s I_l (R·V)^n.
    Specular,
    /// N·L of the first light (grey).
    NDotL,
    /// R·V of the first light, N·H for Blinn materials (grey).
    RDotV,
    /// The index of the object in the scene (grey; alpha 0 where no object covers the pixel).
    ObjectId,
}

impl Aov {
    pub const ALL: [Aov; 9] = [
        Aov::Position,
        Aov::Normal,
        Aov::Emission,
        Aov::Ambient,
        Aov::Diffuse,
        Aov::Specular,
        Aov::NDotL,
        Aov::RDotV,
        Aov::ObjectId,
    ];

    /// The name on the command line and in file names (`out.<name>.exr`).
    pub fn name(self) -> &'static str {
        match self {
            Aov::Position => "position",
            Aov::Normal => "normal",
            Aov::Emission => "emission",
            Aov::Ambient => "ambient",
            Aov::Diffuse => "diffuse",
            Aov::Specular => "specular",
            Aov::NDotL => "n_dot_l",
            Aov::RDotV => "r_dot_v",
            Aov::ObjectId => "object_id",
        }
    }

    pub fn from_name(name: &str) -> Option<Aov> {
        Aov::ALL.into_iter().find(|a| a.name() == name)
    }
}

/// The per-term images of a frame: alpha is 1 where a surface covers the pixel, 0 elsewhere
/// (where every channel is 0).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct AovImages {
    pub position: FloatImage,
    pub normal: FloatImage,
    pub emission: FloatImage,
    pub ambient: FloatImage,
    pub diffuse: FloatImage,
    pub specular: FloatImage,
    /// x: N·L, y: R·V (or N·H) of the first light, z: the index of the object in the scene.
    pub cosines: FloatImage,
}

impl AovImages {
    /// The image of one AOV (the cosines split into grey images).
    pub fn get(&self, aov: Aov) -> FloatImage {
        let grey = |channel: usize| FloatImage {
            width: self.cosines.width,
            height: self.cosines.height,
            pixels: self
                .cosines
                .pixels
                .iter()
                .map(|p| [p[channel], p[channel], p[channel], p[3]])
                .collect(),
        };
        match aov {
            Aov::Position => self.position.clone(),
            Aov::Normal => self.normal.clone(),
            Aov::Emission => self.emission.clone(),
            Aov::Ambient => self.ambient.clone(),
            Aov::Diffuse => self.diffuse.clone(),
            Aov::Specular => self.specular.clone(),
            Aov::NDotL => grey(0),
            Aov::RDotV => grey(1),
            Aov::ObjectId => grey(2),
        }
    }

    /// The seven images, in attachment order (1..=7).
    pub(crate) fn images(&self) -> [&FloatImage; AOV_ATTACHMENTS] {
        [
            &self.position,
            &self.normal,
            &self.emission,
            &self.ambient,
            &self.diffuse,
            &self.specular,
            &self.cosines,
        ]
    }

    /// [`images`](Self::images), to write.
    pub(crate) fn images_mut(&mut self) -> [&mut FloatImage; AOV_ATTACHMENTS] {
        [
            &mut self.position,
            &mut self.normal,
            &mut self.emission,
            &mut self.ambient,
            &mut self.diffuse,
            &mut self.specular,
            &mut self.cosines,
        ]
    }
}

/// What a frame renders. Build it with [`RenderOptions::new`] and the `with_*` methods.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct RenderOptions {
    pub format: TargetFormat,
    /// Also write the per-term images (float attachments 1..=7).
    pub aovs: bool,
    /// Use the shaders with every effect compiled in (the "uber shader") instead of the smallest
    /// variant that covers each object.
    pub all_effects: bool,
    /// Students' stages in place of vkshade's, for the objects shaded with their method
    /// (`crate::user_shader`); `None`: vkshade's own shaders everywhere.
    pub user_stages: Option<StageOverrides>,
    /// Light Gouraud and flat objects in their vertex shader (`vertex_lit.vert`, `flat.vert`)
    /// instead of the compute pass that lights each vertex, or each triangle, once before the
    /// draw (`vertex_lighting.comp`, `face_lighting.comp`); the image is the same.
    pub vertex_shader_lighting: bool,
    /// Push the outline's inverted hull in the draw's vertex shader (`outline.vert`) and draw all
    /// of its triangles, instead of pushing each vertex once in a compute pass
    /// (`outline_push.comp`) and drawing only the triangles that can show
    /// (`outline_cull.comp`); the image is the same. (Multisampled images always do this.)
    pub outline_vertex_shader: bool,
    /// Where fragment-lit (Phong) and toon objects are lit: in their draw's fragment stage, or
    /// once per covered pixel after every draw ([`LightingPass`]).
    pub lighting_pass: LightingPass,
}

/// Where a frame lights its fragment-lit (Phong) and toon objects.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LightingPass {
    /// vkshade chooses per frame: per pixel where that is faster (a single-sampled image,
    /// vkshade's own shaders, triangles small on screen), forward elsewhere.
    #[default]
    Auto,
    /// In the draw's fragment stage: every fragment of every triangle is lit (small triangles
    /// are shaded in whole 2×2 quads, so a covered pixel may be lit several times).
    Forward,
    /// Once per covered pixel: the draws write each pixel's surface (position and normal) into
    /// two float images, then one pass lights every pixel from them (single-sampled images).
    PerPixel,
}

impl LightingPass {
    /// The name on the command line (`--lighting-pass`).
    pub fn name(self) -> &'static str {
        match self {
            LightingPass::Auto => "auto",
            LightingPass::Forward => "forward",
            LightingPass::PerPixel => "per-pixel",
        }
    }

    /// The path a command-line name stands for.
    pub fn from_name(name: &str) -> Option<LightingPass> {
        [
            LightingPass::Auto,
            LightingPass::Forward,
            LightingPass::PerPixel,
        ]
        .into_iter()
        .find(|pass| pass.name() == name)
    }
}

impl RenderOptions {
    /// Colour only, into `format`, with the smallest shader variants.
    pub fn new(format: TargetFormat) -> Self {
        RenderOptions {
            format,
            aovs: false,
            all_effects: false,
            user_stages: None,
            vertex_shader_lighting: false,
            outline_vertex_shader: false,
            lighting_pass: LightingPass::Auto,
        }
    }

    /// With the lighting of fragment-lit and toon objects where `lighting_pass` says.
    pub fn with_lighting_pass(self, lighting_pass: LightingPass) -> Self {
        RenderOptions {
            lighting_pass,
            ..self
        }
    }

    /// With (or without) the per-term images.
    pub fn with_aovs(self, aovs: bool) -> Self {
        RenderOptions { aovs, ..self }
    }

    /// With the uber shaders (or the smallest variants).
    pub fn with_all_effects(self, all_effects: bool) -> Self {
        RenderOptions {
            all_effects,
            ..self
        }
    }

    /// With a student's stages in place of vkshade's.
    pub fn with_user_stages(self, user_stages: Option<StageOverrides>) -> Self {
        RenderOptions {
            user_stages,
            ..self
        }
    }

    /// With the outline's hull pushed in the vertex shader, all of its triangles drawn.
    pub fn with_outline_vertex_shader(self, outline_vertex_shader: bool) -> Self {
        RenderOptions {
            outline_vertex_shader,
            ..self
        }
    }

    /// With Gouraud and flat objects lit in the vertex shader instead of the compute pass.
    pub fn with_vertex_shader_lighting(self, vertex_shader_lighting: bool) -> Self {
        RenderOptions {
            vertex_shader_lighting,
            ..self
        }
    }
}

/// Compiles the scene's own stages (its `[shaders]` table, [`crate::scene::ShaderFiles`]) and
/// shades every object with the pipeline they replace stages of, as `render --frag/--vert` do;
/// `Ok(None)` when the scene names none.
#[cfg(feature = "student-shaders")]
pub fn scene_stages(
    scene: &mut crate::scene::Scene,
) -> Result<Option<StageOverrides>, crate::user_shader::UserShaderError> {
    use crate::user_shader::StudentPipeline;
    let Some(files) = &scene.shaders else {
        return Ok(None);
    };
    let pipeline = files.pipeline.map(|method| match method {
        ShadingMethod::Gouraud => StudentPipeline::Gouraud,
        _ => StudentPipeline::Phong,
    });
    let stages = StageOverrides::compile_files(
        files.vertex.as_deref(),
        files.fragment.as_deref(),
        pipeline,
    )?;
    scene.override_with(Some(stages.method), None, None);
    Ok(Some(stages))
}

/// A rendered frame: the colour image and, when asked for, the per-term images.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Frame {
    pub color: Rendered,
    pub aovs: Option<AovImages>,
}

/// Why a frame could not be rendered. The messages say what was asked and what stands in the
/// way; the command line adds which of its flags asked for it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error("a {width}x{height} image is larger than this device allows ({max}x{max} at most)")]
    ImageTooLarge { width: u32, height: u32, max: u32 },
    #[error(
        "a {width}x{height} image needs about {needed_mib} MiB, more than this device's {heap_mib} MiB"
    )]
    OutOfMemory {
        width: u32,
        height: u32,
        needed_mib: u64,
        heap_mib: u64,
    },
    #[error(
        "{}: per-term images come from the phong and gouraud pipelines only ({} shading has none)",
        crate::escape::text(object),
        method.name()
    )]
    AovUnsupported {
        object: String,
        method: ShadingMethod,
    },
    #[error("{0}x multisampling is not supported by this device")]
    SamplesUnsupported(u32),
    #[error(
        "{}: per-term images need vkshade's own shaders, not a student's",
        crate::escape::text(.0)
    )]
    AovWithUserShader(String),
    #[error(
        "per-pixel lighting needs a single-sampled image, and this one has {0} samples per pixel (use --lighting-pass forward, or msaa = 1)"
    )]
    PerPixelMultisampled(u32),
    #[error(transparent)]
    InvalidScene(#[from] SceneError),
    /// More than the device, the host or the index type can hold, found before allocating.
    #[error("{what} needs {needed}; {limit}")]
    TooLarge {
        what: String,
        needed: String,
        limit: String,
    },
    #[error("the frame was prepared on another device than this renderer's")]
    OtherDevice,
    #[error("shader module {0} was not compiled by build.rs")]
    MissingModule(&'static str),
}
