//! Scene → image: builds meshes and uniforms, records one frame, submits it and reads it back.

use std::collections::HashMap;
use std::sync::Arc;

use ash::vk;
use glam::{DMat4, DVec3};
use rayon::prelude::*;

use crate::gpu::shaders::CompiledShader;
use crate::gpu::{
    self, Buffer, CommandRecorder, DescriptorPool, DescriptorSetLayout, Device, GpuError, Image,
    Pipeline, PipelineDesc, PipelineLayout, shaders,
};
use crate::image::{FloatImage, Rendered, Srgb8Image};
use crate::mesh::Mesh;
use crate::mesh::NormalOptions;
use crate::scene::{Object, Scene};
use crate::shading::features::Features;
use crate::shading::uniforms::{FrameBlock, MaterialBlock, ObjectBlock};
use crate::shading::{Material, ShadingMethod, SpecularModel, ViewLight, feature_bits, reference};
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
    fn vk_format(self) -> vk::Format {
        match self {
            TargetFormat::Srgb8 => vk::Format::R8G8B8A8_SRGB,
            TargetFormat::Float32 => vk::Format::R32G32B32A32_SFLOAT,
        }
    }

    fn bytes_per_pixel(self) -> usize {
        match self {
            TargetFormat::Srgb8 => 4,
            TargetFormat::Float32 => 16,
        }
    }
}

const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
const AOV_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
/// Float attachments 1..=7 of an AOV frame (`shaders/aov_outputs.glsl`).
const AOV_ATTACHMENTS: usize = 7;

/// One per-term image ("arbitrary output value") a frame can write besides its colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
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
}

/// What a frame renders.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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
    /// Light Gouraud objects in their vertex shader (`vertex_lit.vert`) instead of the compute
    /// pass that lights each vertex once before the draw (`vertex_lighting.comp`); the image is
    /// the same.
    pub vertex_shader_lighting: bool,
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
        }
    }
}

/// The scene's lights in view space, in the order of the frame's uniform buffer: directional
/// lights first (otherwise in the scene's order), so that a shader variant can know which lights
/// are directional (`DIRECTIONAL_SLOTS`, shaders/features.glsl); in the scene's order for the
/// per-term images, whose N·L image is of the scene's first light.
fn frame_lights(scene: &Scene, view: &DMat4, options: RenderOptions) -> Vec<ViewLight> {
    let mut lights: Vec<ViewLight> = scene.lights.iter().map(|l| l.to_view(view)).collect();
    if !options.aovs {
        // A stable sort: each kind keeps its order.
        lights.sort_by_key(|l| l.kind != crate::shading::LightKind::Directional);
    }
    lights
}

/// Whether all of `mesh` lies beyond the near plane (its bounding sphere, in view space). Then
/// the eye is outside it and no clipping opens it up: a closed mesh shows front faces only.
fn beyond_near_plane(bounds: Bounds, model_view: &DMat4, near: f64) -> bool {
    let (lo, hi) = bounds;
    let centre = model_view.transform_point3((lo + hi) / 2.0);
    let scale = [model_view.x_axis, model_view.y_axis, model_view.z_axis]
        .iter()
        .map(|c| c.truncate().length())
        .fold(0.0, f64::max);
    let radius = (hi - lo).length() / 2.0 * scale;
    centre.z + radius < -near
}

/// A mesh's axis-aligned bounding box in model space (lowest and highest corner).
type Bounds = (DVec3, DVec3);

fn bounds(mesh: &crate::mesh::Mesh) -> Option<Bounds> {
    let first = DVec3::from_array(mesh.positions.first()?.map(f64::from));
    Some(mesh.positions.iter().fold((first, first), |(lo, hi), p| {
        let p = DVec3::from_array(p.map(f64::from));
        (lo.min(p), hi.max(p))
    }))
}

/// Which faces a draw may skip without changing the image. Back faces of a closed, one-sided
/// mesh that lies beyond the near plane are always hidden behind its front faces, so they are
/// culled (`cullable`); open meshes, two-sided objects and meshes the eye may be inside draw
/// both sides. The outline's inverted hull culls its front faces. (A mirroring transform
/// changes which winding is the front: see `PipelineKey::mirrored`.)
fn cull_mode(cullable: bool, outline: bool) -> vk::CullModeFlags {
    match (outline, cullable) {
        (true, _) => vk::CullModeFlags::FRONT,
        (false, true) => vk::CullModeFlags::BACK,
        (false, false) => vk::CullModeFlags::NONE,
    }
}

/// What an object needs: the union over the materials of its parts. Toon shading's highlight
/// needs the specular cosine whatever k_s is.
fn object_features(scene: &Scene, object: &Object) -> Features {
    object
        .part_materials()
        .iter()
        .fold(Features(0), |all, material| {
            let mut needed = Features::of(&scene.lights, material, object.two_sided).0;
            if object.shading == ShadingMethod::Toon {
                needed |= match material.specular {
                    SpecularModel::Phong => feature_bits::PHONG_SPECULAR,
                    SpecularModel::Blinn => feature_bits::BLINN_SPECULAR,
                };
            }
            Features(all.0 | needed)
        })
}

/// The vertex and fragment modules each object of `scene` gets under `options`.
pub fn chosen_modules(
    scene: &Scene,
    options: RenderOptions,
) -> Result<Vec<(&'static CompiledShader, &'static CompiledShader)>, RenderError> {
    scene
        .objects
        .iter()
        .map(|object| {
            PipelineKey::new(scene, object, options, scene.image.msaa)
                .lighting_modules(&object.name)
        })
        .collect()
}

/// What the renderer will run for each object of `scene`, in words a student understands:
/// "ball: fragment-lit (Phong shading), 1 directional light, no attenuation, no spot,
/// specular: phong, no emission, one-sided; modules fragment_lit.vert + fragment_lit.frag [13]".
pub fn explain(scene: &Scene, options: RenderOptions) -> Vec<String> {
    scene
        .objects
        .iter()
        .map(|object| {
            let key = PipelineKey::new(scene, object, options, scene.image.msaa);
            let pipeline = match object.shading {
                ShadingMethod::Phong => "fragment-lit (Phong shading)",
                ShadingMethod::Gouraud => "vertex-lit (Gouraud shading)",
                ShadingMethod::VertexColors => "vertex colours lit on the CPU",
                ShadingMethod::Flat => "flat (one shade per triangle, at its centroid)",
                ShadingMethod::Toon => "toon (two tones and a highlight)",
                ShadingMethod::Unlit => "unlit (k_d, no lighting)",
            };
            let modules = match (key.modules(&object.name), key.prelight_module()) {
                (Ok((v, f)), Some(Ok(c))) => format!(
                    "lit once per vertex by {} [{:03x}] before the draw, then modules {} [{:03x}] + {} [{:03x}]",
                    c.name, c.features, v.name, v.features, f.name, f.features
                ),
                (Ok((v, f)), _) => format!(
                    "modules {} [{:03x}] + {} [{:03x}]",
                    v.name, v.features, f.name, f.features
                ),
                (Err(e), _) => e.to_string(),
            };
            let needed = object_features(scene, object);
            let why = if options.aovs {
                " (the uber shaders, for the per-term images)"
            } else if options.all_effects {
                " (the uber shaders: --all-effects)"
            } else {
                ""
            };
            let outline = match &object.outline {
                Some(o) => format!(", with a {} px outline pass", o.width_px),
                None => String::new(),
            };
            format!(
                "{}: {pipeline}{outline}, {}; {modules}{why}",
                object.name,
                needed.describe(&scene.lights)
            )
        })
        .collect()
}

/// A rendered frame: the colour image and, when asked for, the per-term images.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub color: Rendered,
    pub aovs: Option<AovImages>,
}

/// Why a frame could not be rendered.
#[derive(Debug, thiserror::Error)]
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
        "{}: per-term images (--aov) come from the phong and gouraud pipelines only (flat and vertex-colors shading have none)",
        crate::escape::text(.0)
    )]
    AovUnsupported(String),
    #[error("{0}x multisampling is not supported by this device")]
    SamplesUnsupported(u32),
    #[error(
        "{}: per-term images (--aov) need vkshade's own shaders, not a student's (--frag/--vert)",
        crate::escape::text(.0)
    )]
    AovWithUserShader(String),
}

/// A pipeline as the renderer keeps it: which stages, and for which attachments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct PipelineKey {
    method: ShadingMethod,
    format: TargetFormat,
    aovs: bool,
    /// The variant switches the object needs (`shading::feature_bits`).
    features: u32,
    /// Samples per pixel.
    samples: u32,
    /// Gouraud shading lit before the draw, once per vertex, by `vertex_lighting.comp`; the
    /// draw then interpolates the shades like the vertex-colors pipeline.
    prelit: bool,
    /// The silhouette outline pass (inverted hull) instead of the object's own shading.
    outline: bool,
    /// Which faces are culled (`vk::CullModeFlags` as raw bits): see [`cull_mode`].
    cull: u32,
    /// The object's transform mirrors it (negative determinant): its counter-clockwise triangles
    /// appear clockwise on screen, so clockwise is its front (for culling and `gl_FrontFacing`).
    mirrored: bool,
    /// A student's stages, when they replace this pipeline's.
    user: Option<StageOverrides>,
}

impl PipelineKey {
    fn new(scene: &Scene, object: &Object, options: RenderOptions, samples: u32) -> PipelineKey {
        let needed = object_features(scene, object);
        let user = options
            .user_stages
            .filter(|stages| stages.method == object.shading);
        // The per-term images come from the uber shaders only; a student's stage is compiled
        // with every switch on, so vkshade's other stage is the uber one too (the interface of
        // docs/shader-interface.md, every varying included).
        let features = if options.all_effects || options.aovs || user.is_some() {
            Features::ALL
        } else {
            needed
        };
        PipelineKey {
            method: object.shading,
            format: options.format,
            aovs: options.aovs,
            features: features.0,
            samples,
            prelit: object.shading == ShadingMethod::Gouraud
                && !options.aovs
                && !options.vertex_shader_lighting
                && user.is_none(),
            outline: false,
            cull: 0,
            mirrored: object.transform.matrix().determinant() < 0.0,
            user,
        }
    }

    fn with_cull(self, cull: vk::CullModeFlags) -> PipelineKey {
        PipelineKey {
            cull: cull.as_raw(),
            ..self
        }
    }

    /// The object's silhouette outline pass.
    fn outline(self) -> PipelineKey {
        PipelineKey {
            outline: true,
            prelit: false,
            ..self
        }
    }

    /// The compute module that lights a prelit object's vertices.
    fn prelight_module(self) -> Option<Result<&'static CompiledShader, RenderError>> {
        self.prelit.then(|| {
            shaders::select(PRELIGHT_SHADER, self.features).ok_or_else(|| {
                RenderError::Gpu(GpuError::BadSpirv(
                    PRELIGHT_SHADER,
                    "not compiled by build.rs".into(),
                ))
            })
        })
    }

    /// The module that lights the object (the compute pass's, for a prelit one) and the
    /// fragment module.
    fn lighting_modules(
        self,
        object: &str,
    ) -> Result<(&'static CompiledShader, &'static CompiledShader), RenderError> {
        let (vertex, fragment) = self.modules(object)?;
        match self.prelight_module() {
            Some(compute) => Ok((compute?, fragment)),
            None => Ok((vertex, fragment)),
        }
    }

    /// Whether the variant is two-sided: vertex-lit pipelines then pass a back shade too.
    fn has_back_shades(self) -> bool {
        self.features & feature_bits::TWO_SIDED != 0
    }

    /// The compiled vertex and fragment modules of the pipeline: the smallest variants that
    /// cover the object's features.
    fn modules(
        self,
        object: &str,
    ) -> Result<(&'static CompiledShader, &'static CompiledShader), RenderError> {
        let (vert, frag) = self
            .stage_files()
            .ok_or_else(|| RenderError::AovUnsupported(object.to_string()))?;
        let pick = |name: &'static str| {
            shaders::select(name, self.features).ok_or_else(|| {
                RenderError::Gpu(GpuError::BadSpirv(name, "not compiled by build.rs".into()))
            })
        };
        let (mut vertex, mut fragment) = (pick(vert)?, pick(frag)?);
        if let Some(user) = self.user.filter(|_| !self.outline) {
            if self.aovs {
                return Err(RenderError::AovWithUserShader(object.to_string()));
            }
            if let Some(stage) = user.vertex {
                vertex = stage.0;
            }
            if let Some(stage) = user.fragment {
                fragment = stage.0;
            }
        }
        Ok((vertex, fragment))
    }

    /// The stage files (`shaders/`) of the pipeline, or `None` for a combination that has none.
    fn stage_files(self) -> Option<(&'static str, &'static str)> {
        if self.outline {
            return Some((
                "outline.vert",
                if self.aovs {
                    "outline_aov.frag"
                } else {
                    "outline.frag"
                },
            ));
        }
        Some(match (self.method, self.aovs) {
            (ShadingMethod::Gouraud, false) if self.prelit => {
                ("vertex_colors.vert", "vertex_lit.frag")
            }
            (ShadingMethod::Gouraud, false) => ("vertex_lit.vert", "vertex_lit.frag"),
            (ShadingMethod::Gouraud, true) => ("vertex_lit_aov.vert", "vertex_lit_aov.frag"),
            (ShadingMethod::Phong, false) => ("fragment_lit.vert", "fragment_lit.frag"),
            (ShadingMethod::Phong, true) => ("fragment_lit.vert", "fragment_lit_aov.frag"),
            (ShadingMethod::VertexColors, false) => ("vertex_colors.vert", "vertex_lit.frag"),
            (ShadingMethod::VertexColors, true) => return None,
            (ShadingMethod::Flat, false) => ("flat.vert", "flat.frag"),
            (ShadingMethod::Flat, true) => return None,
            (ShadingMethod::Toon, false) => ("fragment_lit.vert", "toon.frag"),
            (ShadingMethod::Toon, true) => ("fragment_lit.vert", "toon_aov.frag"),
            (ShadingMethod::Unlit, false) => ("unlit.vert", "unlit.frag"),
            (ShadingMethod::Unlit, true) => return None,
        })
    }

    /// The vertex attributes (`docs/shader-interface.md`): position and normal at locations 0 and
    /// 1; a vertex-colors object has its position and its front shade (0, 2) instead, and its back
    /// shade (3) where the variant is two-sided.
    fn vertex_locations(self) -> &'static [u32] {
        if self.outline {
            return &[0, 5]; // position and the smoothed outline normal
        }
        let shades_in = self.method == ShadingMethod::VertexColors || self.prelit;
        match self.method {
            _ if shades_in && self.has_back_shades() => &[0, 2, 3],
            _ if shades_in => &[0, 2],
            ShadingMethod::Flat => &[0, 1, 4],
            ShadingMethod::Unlit => &[0],
            _ => &[0, 1],
        }
    }
}

/// Renders scenes on one device. Pipelines are created on first use and kept.
///
/// Fields drop in declaration order, pipelines before their layouts; every object holds the
/// device, which is destroyed last.
pub struct Renderer {
    pipelines: HashMap<PipelineKey, Pipeline>,
    /// The compute pipelines that light Gouraud objects' vertices, by module features.
    prelight_pipelines: HashMap<u32, Pipeline>,
    recorder: CommandRecorder,
    pipeline_layout: PipelineLayout,
    /// Sets 0 and 1 as for drawing, 2: the mesh and its shades; the vertex count pushed.
    prelight_layout: PipelineLayout,
    frame_layout: DescriptorSetLayout,
    object_layout: DescriptorSetLayout,
    storage_layout: DescriptorSetLayout,
    device: Arc<Device>,
}

/// The compute stage that lights Gouraud objects' vertices before the draw.
const PRELIGHT_SHADER: &str = "vertex_lighting.comp";
/// Its workgroup size (`local_size_x`).
const PRELIGHT_GROUP: u32 = 64;

/// A prelit Gouraud draw's compute pass: its output (the draw's vertex buffer) and its inputs.
struct Prelight {
    /// Position, front shade and (two-sided variants) back shade per vertex.
    shaded: Buffer,
    set: vk::DescriptorSet,
    pipeline: vk::Pipeline,
    vertex_count: u32,
}

/// What one object needs on the GPU during a frame.
struct PartResources {
    vertices: Buffer,
    indices: Buffer,
    index_count: u32,
    /// The `Object` and `Material` blocks.
    uniforms: [Buffer; 2],
    set: vk::DescriptorSet,
    pipeline: vk::Pipeline,
    /// For a prelit Gouraud draw, the compute pass that lights its vertices.
    prelight: Option<Prelight>,
    /// The object's `Object` block and model matrix, to redo its model-view for a new camera.
    block: ObjectBlock,
    model: DMat4,
    /// For a draw whose back faces are culled: the mesh's bounds, to check that a new camera
    /// still sees it from outside.
    culled_bounds: Option<Bounds>,
}

impl PartResources {
    /// Uploads one draw's vertices, indices and uniforms (its descriptor set comes later).
    fn new(
        device: &Arc<Device>,
        vertex_data: &[u8],
        indices: &[u32],
        (object, model): (&ObjectBlock, DMat4),
        material: &Material,
        pipeline: vk::Pipeline,
    ) -> Result<PartResources, GpuError> {
        let uniform =
            |bytes: &[u8]| Buffer::with_data(device, bytes, vk::BufferUsageFlags::UNIFORM_BUFFER);
        Ok(PartResources {
            // A storage buffer too: a prelit object's compute pass reads it.
            vertices: Buffer::with_data(
                device,
                vertex_data,
                vk::BufferUsageFlags::VERTEX_BUFFER | vk::BufferUsageFlags::STORAGE_BUFFER,
            )?,
            indices: Buffer::with_data(
                device,
                bytemuck::cast_slice(indices),
                vk::BufferUsageFlags::INDEX_BUFFER,
            )?,
            index_count: indices.len() as u32,
            uniforms: [
                uniform(bytemuck::bytes_of(object))?,
                uniform(bytemuck::bytes_of(&MaterialBlock::new(material)))?,
            ],
            set: vk::DescriptorSet::null(),
            pipeline,
            prelight: None,
            block: *object,
            model,
            culled_bounds: None,
        })
    }
}

impl Renderer {
    pub fn new(device: &Arc<Device>) -> Result<Renderer, GpuError> {
        let frame_layout = DescriptorSetLayout::uniform_buffers(device, 1)?;
        let object_layout = DescriptorSetLayout::uniform_buffers(device, 2)?;
        let storage_layout = DescriptorSetLayout::storage_buffers(device, 2)?;
        let pipeline_layout = PipelineLayout::new(device, &[&frame_layout, &object_layout], 0)?;
        let prelight_layout =
            PipelineLayout::new(device, &[&frame_layout, &object_layout, &storage_layout], 4)?;
        Ok(Renderer {
            pipelines: HashMap::new(),
            prelight_pipelines: HashMap::new(),
            recorder: CommandRecorder::new(device)?,
            pipeline_layout,
            prelight_layout,
            frame_layout,
            object_layout,
            storage_layout,
            device: device.clone(),
        })
    }

    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    fn pipeline(&mut self, key: PipelineKey, object: &str) -> Result<vk::Pipeline, RenderError> {
        if let Some(p) = self.pipelines.get(&key) {
            return Ok(p.raw);
        }
        let (vertex, fragment) = key.modules(object)?;
        let mut color_formats = vec![key.format.vk_format()];
        if key.aovs {
            color_formats.extend([AOV_FORMAT; AOV_ATTACHMENTS]);
        }
        let desc = PipelineDesc {
            vertex,
            fragment,
            layout: &self.pipeline_layout,
            color_formats: &color_formats,
            depth_format: DEPTH_FORMAT,
            vertex_locations: key.vertex_locations(),
            samples: vk::SampleCountFlags::from_raw(key.samples),
            cull_mode: vk::CullModeFlags::from_raw(key.cull),
            front_face: if key.mirrored {
                vk::FrontFace::CLOCKWISE
            } else {
                vk::FrontFace::COUNTER_CLOCKWISE
            },
        };
        let pipeline = Pipeline::new_graphics(&self.device, &desc)?;
        let raw = pipeline.raw;
        self.pipelines.insert(key, pipeline);
        Ok(raw)
    }

    fn prelight_pipeline(
        &mut self,
        shader: &'static CompiledShader,
    ) -> Result<vk::Pipeline, RenderError> {
        if let Some(p) = self.prelight_pipelines.get(&shader.features) {
            return Ok(p.raw);
        }
        let pipeline = Pipeline::new_compute(&self.device, shader, &self.prelight_layout)?;
        let raw = pipeline.raw;
        self.prelight_pipelines.insert(shader.features, pipeline);
        Ok(raw)
    }

    /// Checks that a `width` × `height` frame with `msaa` samples per pixel fits the device
    /// before anything is allocated.
    pub fn check_size(
        &self,
        width: u32,
        height: u32,
        options: RenderOptions,
        msaa: u32,
    ) -> Result<(), RenderError> {
        let max = self.device.limits().max_image_dimension2_d;
        if width > max || height > max {
            return Err(RenderError::ImageTooLarge { width, height, max });
        }
        // Colour, depth and their readback.
        let pixels = u64::from(width) * u64::from(height);
        // Colour and its readback, depth; each multisampled attachment `msaa` times over.
        let samples = u64::from(msaa.max(1));
        let ms = |bytes: u64| {
            if samples > 1 {
                bytes * (samples + 1)
            } else {
                bytes
            }
        };
        let mut per_pixel = ms(options.format.bytes_per_pixel() as u64)
            + options.format.bytes_per_pixel() as u64
            + 4 * samples;
        if options.aovs {
            per_pixel += (ms(16) + 16) * AOV_ATTACHMENTS as u64;
        }
        let needed = pixels * per_pixel;
        let heap = self.device.largest_heap();
        if needed > heap {
            return Err(RenderError::OutOfMemory {
                width,
                height,
                needed_mib: needed >> 20,
                heap_mib: heap >> 20,
            });
        }
        Ok(())
    }

    /// Builds everything `scene` needs on the GPU (meshes, uniforms, attachments, pipelines), so
    /// that [`draw`](Self::draw) can render it, once or many times. The frame belongs to this
    /// renderer: draw it with no other.
    pub fn prepare(
        &mut self,
        scene: &Scene,
        options: RenderOptions,
    ) -> Result<PreparedFrame, RenderError> {
        self.prepare_region(scene, options, None)
    }

    /// Like [`prepare`](Self::prepare), for only `region` of the scene's image when it is given
    /// (a tile: `crate::tiles`): the frame is the region's size, and its projection shows just
    /// that part of the full image's view.
    pub fn prepare_region(
        &mut self,
        scene: &Scene,
        options: RenderOptions,
        region: Option<crate::tiles::Region>,
    ) -> Result<PreparedFrame, RenderError> {
        let (width, height) = region.map_or((scene.image.width, scene.image.height), |r| {
            (r.width, r.height)
        });
        self.check_size(width, height, options, scene.image.msaa)?;
        let samples = self.sample_count(scene.image.msaa)?;
        let device = self.device.clone();

        // Uniforms of the frame: projection, ambient and the lights, in view space.
        let view = scene.camera.view();
        let projection = crate::tiles::projection(&scene.camera, width, height, region);
        let lights = frame_lights(scene, &view, options);
        let frame_block = FrameBlock::new(
            &projection,
            scene.ambient,
            &lights,
            scene.camera.is_orthographic(),
            [width, height],
        );
        let frame_buffer = Buffer::with_data(
            &device,
            bytemuck::bytes_of(&frame_block),
            vk::BufferUsageFlags::UNIFORM_BUFFER,
        )?;

        let mut parts = Vec::new();
        for (id, object) in scene.objects.iter().enumerate() {
            let key = PipelineKey::new(scene, object, options, scene.image.msaa);
            // The model-view matrix is composed in f64: camera-relative, so far-away scenes keep
            // their precision in f32.
            let model = object.transform.matrix();
            let model_view = view * model;
            let object_block = ObjectBlock::new(
                &model_view,
                object.clamp_vertex_shades,
                object.two_sided,
                id,
            );
            let object_parts = object.parts();
            for part in &object_parts {
                let part_bounds = bounds(&part.mesh);
                let cullable = !object.two_sided
                    && part_bounds
                        .is_some_and(|b| beyond_near_plane(b, &model_view, scene.camera.near))
                    && part.mesh.is_closed();
                let cull = cull_mode(cullable, false);
                let pipeline = self.pipeline(key.with_cull(cull), &object.name)?;
                // Flat shading draws unshared triangles carrying their face normal and centroid;
                // the others draw shared vertices, in an order that shades each about once.
                let (vertex_data, indices) = if object.shading == ShadingMethod::Flat {
                    let flat = part.mesh.flat_shaded();
                    (
                        bytemuck::cast_slice(&flat.interleaved()).to_vec(),
                        flat.mesh.indices,
                    )
                } else {
                    let mesh = part.mesh.in_draw_order();
                    let data = match object.shading {
                        ShadingMethod::VertexColors => vertex_colors(
                            &mesh,
                            key.has_back_shades(),
                            &part.material,
                            object,
                            &model_view,
                            scene.ambient,
                            &lights,
                        ),
                        ShadingMethod::Unlit => bytemuck::cast_slice(&mesh.positions).to_vec(),
                        _ => bytemuck::cast_slice(&mesh.interleaved()).to_vec(),
                    };
                    (data, mesh.indices)
                };
                let mut resources = PartResources::new(
                    &device,
                    &vertex_data,
                    &indices,
                    (&object_block, model),
                    &part.material,
                    pipeline,
                )?;
                resources.culled_bounds = part_bounds.filter(|_| cullable);
                if let Some(shader) = key.prelight_module() {
                    // In: position and normal (6 floats); out: the draw's vertices (a vec3 per
                    // vertex attribute of the pipeline).
                    let vertex_count = (vertex_data.len() / 24) as u32;
                    let out_bytes = 12 * key.vertex_locations().len();
                    resources.prelight = Some(Prelight {
                        shaded: Buffer::new_mapped(
                            &device,
                            vertex_count as usize * out_bytes,
                            vk::BufferUsageFlags::VERTEX_BUFFER
                                | vk::BufferUsageFlags::STORAGE_BUFFER,
                        )?,
                        set: vk::DescriptorSet::null(),
                        pipeline: self.prelight_pipeline(shader?)?,
                        vertex_count,
                    });
                }
                parts.push(resources);
            }
            // The outline pass, drawn after the object: the same triangles with normals averaged
            // over welded positions, so that hard edges (a cube's) leave no gaps in the hull.
            if let Some(outline) = &object.outline {
                let outline_key = key.outline().with_cull(cull_mode(true, true));
                let pipeline = self.pipeline(outline_key, &object.name)?;
                let block = object_block.with_outline(outline.width_px, outline.color);
                for part in &object_parts {
                    let smooth = part
                        .mesh
                        .with_smooth_normals(&NormalOptions::default())
                        .in_draw_order();
                    let vertex_data = bytemuck::cast_slice(&smooth.interleaved()).to_vec();
                    parts.push(PartResources::new(
                        &device,
                        &vertex_data,
                        &smooth.indices,
                        (&block, model),
                        &part.material,
                        pipeline,
                    )?);
                }
            }
        }
        let part_count = parts.len() as u32;
        let prelit = parts.iter().filter(|p| p.prelight.is_some()).count() as u32;
        let pool = DescriptorPool::new(
            &device,
            1 + part_count + prelit,
            1 + 2 * part_count,
            2 * prelit,
        )?;
        let frame_set = pool.allocate(&self.frame_layout, &[&frame_buffer])?;
        for part in &mut parts {
            part.set =
                pool.allocate(&self.object_layout, &[&part.uniforms[0], &part.uniforms[1]])?;
            if let Some(prelight) = &mut part.prelight {
                prelight.set = pool
                    .allocate_storage(&self.storage_layout, &[&part.vertices, &prelight.shaded])?;
            }
        }

        // The images read back, then (with MSAA) the multisampled images that resolve into them.
        let color_usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        let mut formats = vec![options.format.vk_format()];
        if options.aovs {
            formats.extend([AOV_FORMAT; AOV_ATTACHMENTS]);
        }
        let colors = formats
            .iter()
            .map(|&f| Image::new_attachment(&device, f, width, height, color_usage))
            .collect::<Result<Vec<_>, _>>()?;
        let multisampled = if samples == vk::SampleCountFlags::TYPE_1 {
            Vec::new()
        } else {
            formats
                .iter()
                .map(|&f| {
                    Image::new_multisampled(
                        &device,
                        f,
                        width,
                        height,
                        vk::ImageUsageFlags::COLOR_ATTACHMENT,
                        samples,
                    )
                })
                .collect::<Result<Vec<_>, _>>()?
        };
        let depth = Image::new_multisampled(
            &device,
            DEPTH_FORMAT,
            width,
            height,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
            samples,
        )?;
        let pixel_count = width as usize * height as usize;
        let mut offsets = vec![0usize];
        let mut readback_size = pixel_count * options.format.bytes_per_pixel();
        for _ in 1..colors.len() {
            offsets.push(readback_size);
            readback_size += pixel_count * 16;
        }
        let readback =
            Buffer::new_mapped(&device, readback_size, vk::BufferUsageFlags::TRANSFER_DST)?;

        let background = scene.image.background.as_vec3();
        let mut clears = vec![[background.x, background.y, background.z, 1.0]];
        clears.extend([[0.0; 4]; AOV_ATTACHMENTS].iter().take(colors.len() - 1));
        Ok(PreparedFrame {
            parts,
            frame_set,
            colors,
            multisampled,
            depth,
            readback,
            offsets,
            clears,
            width,
            height,
            options,
            frame_buffer,
            view_dependent_vertices: scene
                .objects
                .iter()
                .any(|o| o.shading == ShadingMethod::VertexColors),
            region,
            _pool: pool,
        })
    }

    /// The Vulkan sample count for `msaa` samples per pixel, if the device has it.
    fn sample_count(&self, msaa: u32) -> Result<vk::SampleCountFlags, RenderError> {
        let flags = vk::SampleCountFlags::from_raw(msaa);
        let limits = self.device.limits();
        let supported =
            limits.framebuffer_color_sample_counts & limits.framebuffer_depth_sample_counts;
        if msaa.is_power_of_two() && supported.contains(flags) {
            Ok(flags)
        } else {
            Err(RenderError::SamplesUnsupported(msaa))
        }
    }

    /// Renders a prepared frame and waits for it; returns the fence-waited wall time of the
    /// submission (recording, drawing, the copy into the readback buffer).
    pub fn draw(&mut self, frame: &PreparedFrame) -> Result<std::time::Duration, RenderError> {
        let layout = self.pipeline_layout.raw;
        let prelight_layout = self.prelight_layout.raw;
        let started = std::time::Instant::now();
        self.recorder.submit_and_wait(|d, cb| {
            // SAFETY: every handle used below lives as long as `frame`, past the fence wait.
            unsafe { record_prelights(d, cb, prelight_layout, frame) };
            let targets = FrameTargets {
                colors: &frame.colors,
                multisampled: &frame.multisampled,
                clears: &frame.clears,
                depth: &frame.depth,
                readback: &frame.readback,
                offsets: &frame.offsets,
            };
            // SAFETY: every handle used below lives as long as `frame`, past the fence wait.
            unsafe {
                record_frame(d, cb, targets, |d, cb| {
                    for object in &frame.parts {
                        d.cmd_bind_pipeline(cb, vk::PipelineBindPoint::GRAPHICS, object.pipeline);
                        d.cmd_bind_descriptor_sets(
                            cb,
                            vk::PipelineBindPoint::GRAPHICS,
                            layout,
                            0,
                            &[frame.frame_set, object.set],
                            &[],
                        );
                        let vertices = object
                            .prelight
                            .as_ref()
                            .map_or(&object.vertices, |p| &p.shaded);
                        d.cmd_bind_vertex_buffers(cb, 0, &[vertices.raw], &[0]);
                        d.cmd_bind_index_buffer(cb, object.indices.raw, 0, vk::IndexType::UINT32);
                        d.cmd_draw_indexed(cb, object.index_count, 1, 0, 0, 0);
                    }
                });
            }
        })?;
        Ok(started.elapsed())
    }

    /// The GPU time of the last [`draw`](Self::draw), between timestamps written at the start and
    /// the end of its command buffer (the rendering and the copy into the readback buffer, not
    /// the recording, submission or wait); `None` where the device has no timestamps.
    pub fn last_gpu_time(&self) -> Option<std::time::Duration> {
        self.recorder.last_gpu_time()
    }

    /// Counts shader invocations in the following [`draw`](Self::draw)s (or stops counting);
    /// false where the device cannot count them.
    pub fn count_invocations(&mut self, on: bool) -> bool {
        self.recorder.count_invocations(on)
    }

    /// The shader invocations of the last [`draw`](Self::draw), while they are counted.
    pub fn last_statistics(&self) -> Option<gpu::PipelineStatistics> {
        self.recorder.last_statistics()
    }

    /// Renders `scene` at its image size and reads the pixels back.
    pub fn render_frame(
        &mut self,
        scene: &Scene,
        options: RenderOptions,
    ) -> Result<Frame, RenderError> {
        let frame = self.prepare(scene, options)?;
        self.draw(&frame)?;
        Ok(frame.read())
    }

    /// Renders `scene` into `format` (no per-term images).
    pub fn render(&mut self, scene: &Scene, format: TargetFormat) -> Result<Rendered, RenderError> {
        Ok(self.render_frame(scene, RenderOptions::new(format))?.color)
    }

    /// Renders to a float target.
    pub fn render_float(&mut self, scene: &Scene) -> Result<FloatImage, RenderError> {
        match self.render(scene, TargetFormat::Float32)? {
            Rendered::Float(image) => Ok(image),
            Rendered::Srgb8(_) => unreachable!("a float target reads back floats"),
        }
    }

    /// Renders to an 8-bit sRGB target.
    pub fn render_srgb8(&mut self, scene: &Scene) -> Result<Srgb8Image, RenderError> {
        match self.render(scene, TargetFormat::Srgb8)? {
            Rendered::Srgb8(image) => Ok(image),
            Rendered::Float(_) => unreachable!("an sRGB target reads back bytes"),
        }
    }
}

/// Everything one scene needs on the GPU, ready to be drawn again and again (see
/// [`Renderer::prepare`]).
pub struct PreparedFrame {
    parts: Vec<PartResources>,
    frame_set: vk::DescriptorSet,
    /// The single-sampled colour attachments that are read back.
    colors: Vec<Image>,
    /// With MSAA: the multisampled attachments that resolve into `colors`; empty otherwise.
    multisampled: Vec<Image>,
    depth: Image,
    readback: Buffer,
    /// Where each colour attachment's pixels go in `readback`.
    offsets: Vec<usize>,
    clears: Vec<[f32; 4]>,
    width: u32,
    height: u32,
    options: RenderOptions,
    frame_buffer: Buffer,
    /// Vertex data depends on the camera (vertex colours are lit in view space on the CPU).
    view_dependent_vertices: bool,
    /// The tile of the full image this frame renders, if it renders one.
    region: Option<crate::tiles::Region>,
    _pool: DescriptorPool,
}

impl PreparedFrame {
    /// Points the frame's camera at `camera` (same image size), rewriting only the uniforms:
    /// the projection, the lights in view space and each object's model-view and normal matrices.
    /// `scene` is the scene the frame was prepared from. Returns false, changing nothing, when the
    /// frame must be prepared again instead: its vertex colours were lit for the old camera, or the
    /// new camera could see the inside of a mesh whose back faces were culled.
    pub fn set_camera(&mut self, scene: &Scene, camera: &crate::scene::Camera) -> bool {
        let view = camera.view();
        // Culling stays right only while every culled mesh is still wholly beyond the near plane.
        let culling_holds = self.parts.iter().all(|part| {
            part.culled_bounds
                .is_none_or(|b| beyond_near_plane(b, &(view * part.model), camera.near))
        });
        if self.view_dependent_vertices || !culling_holds {
            return false;
        }
        let projection = crate::tiles::projection(camera, self.width, self.height, self.region);
        let lights = frame_lights(scene, &view, self.options);
        let block = FrameBlock::new(
            &projection,
            scene.ambient,
            &lights,
            camera.is_orthographic(),
            [self.width, self.height],
        );
        self.frame_buffer.write(0, bytemuck::bytes_of(&block));
        for part in &mut self.parts {
            let model_view = view * part.model;
            let fresh = ObjectBlock::new(&model_view, false, false, 0);
            let block = ObjectBlock {
                model_view: fresh.model_view,
                normal_matrix: fresh.normal_matrix,
                ..part.block
            };
            part.uniforms[0].write(0, bytemuck::bytes_of(&block));
        }
        true
    }

    /// The pixels of the last [`Renderer::draw`] of this frame.
    pub fn read(&self) -> Frame {
        let (width, height, options, offsets) =
            (self.width, self.height, self.options, &self.offsets);
        let pixel_count = width as usize * height as usize;
        let bytes = self.readback.bytes();
        let color_bytes = &bytes[..pixel_count * options.format.bytes_per_pixel()];
        let color = match options.format {
            TargetFormat::Srgb8 => Rendered::Srgb8(Srgb8Image {
                width,
                height,
                pixels: bytemuck::cast_slice::<u8, [u8; 4]>(color_bytes).to_vec(),
            }),
            TargetFormat::Float32 => Rendered::Float(float_image(width, height, color_bytes)),
        };
        let aovs = options.aovs.then(|| {
            let image = |i: usize| {
                float_image(
                    width,
                    height,
                    &bytes[offsets[i]..offsets[i] + pixel_count * 16],
                )
            };
            AovImages {
                position: image(1),
                normal: image(2),
                emission: image(3),
                ambient: image(4),
                diffuse: image(5),
                specular: image(6),
                cosines: image(7),
            }
        });
        Frame { color, aovs }
    }
}

fn float_image(width: u32, height: u32, bytes: &[u8]) -> FloatImage {
    FloatImage {
        width,
        height,
        pixels: bytemuck::pod_collect_to_vec::<u8, [f32; 4]>(bytes),
    }
}

/// The vertex buffer of a vertex-colors object: position, the front vertex shade and (with
/// `with_back_shades`, for a two-sided variant) the back one, computed by the f64 reference
/// (`shading::reference`) in view space, interleaved.
fn vertex_colors(
    mesh: &Mesh,
    with_back_shades: bool,
    material: &Material,
    object: &Object,
    model_view: &DMat4,
    ambient: DVec3,
    lights: &[ViewLight],
) -> Vec<u8> {
    let normal_matrix = model_view.inverse().transpose();
    let shade = |p: DVec3, n: DVec3| {
        let s = reference::phong_illumination(material, ambient, lights, p, n);
        let s = if object.clamp_vertex_shades {
            s.clamp(DVec3::ZERO, DVec3::ONE)
        } else {
            s
        };
        s.as_vec3().to_array()
    };
    // Per vertex: position, front shade and (for a two-sided variant) back shade.
    let vertices: Vec<f32> = mesh
        .positions
        .par_iter()
        .zip(&mesh.normals)
        .flat_map_iter(|(position, normal)| {
            let p = model_view.transform_point3(DVec3::from_array(position.map(f64::from)));
            let n = normal_matrix
                .transform_vector3(DVec3::from_array(normal.map(f64::from)))
                .normalize();
            let back = if object.two_sided {
                shade(p, -n)
            } else {
                [0.0; 3]
            };
            let attributes = [*position, shade(p, n), back];
            let used = if with_back_shades { 3 } else { 2 };
            attributes.into_iter().take(used).flatten()
        })
        .collect();
    bytemuck::cast_slice(&vertices).to_vec()
}

/// Records the compute passes that light prelit Gouraud draws' vertices, then a barrier that
/// makes their shades visible to the draws' vertex input.
///
/// # Safety
/// `cb` must be recording outside a render pass, and `frame`'s handles must stay alive until
/// the submission completes.
unsafe fn record_prelights(
    d: &ash::Device,
    cb: vk::CommandBuffer,
    layout: vk::PipelineLayout,
    frame: &PreparedFrame,
) {
    use vk::{AccessFlags2 as A, PipelineStageFlags2 as S};
    let mut any = false;
    for part in &frame.parts {
        let Some(prelight) = &part.prelight else {
            continue;
        };
        any = true;
        // SAFETY: guaranteed by the caller; the layout has 4 bytes of compute push constants.
        unsafe {
            d.cmd_bind_pipeline(cb, vk::PipelineBindPoint::COMPUTE, prelight.pipeline);
            d.cmd_bind_descriptor_sets(
                cb,
                vk::PipelineBindPoint::COMPUTE,
                layout,
                0,
                &[frame.frame_set, part.set, prelight.set],
                &[],
            );
            d.cmd_push_constants(
                cb,
                layout,
                vk::ShaderStageFlags::COMPUTE,
                0,
                &prelight.vertex_count.to_ne_bytes(),
            );
            d.cmd_dispatch(cb, prelight.vertex_count.div_ceil(PRELIGHT_GROUP), 1, 1);
        }
    }
    if any {
        let barrier = [vk::MemoryBarrier2::default()
            .src_stage_mask(S::COMPUTE_SHADER)
            .src_access_mask(A::SHADER_STORAGE_WRITE)
            .dst_stage_mask(S::VERTEX_ATTRIBUTE_INPUT)
            .dst_access_mask(A::VERTEX_ATTRIBUTE_READ)];
        // SAFETY: guaranteed by the caller.
        unsafe {
            d.cmd_pipeline_barrier2(cb, &vk::DependencyInfo::default().memory_barriers(&barrier))
        };
    }
}

struct FrameTargets<'a> {
    colors: &'a [Image],
    multisampled: &'a [Image],
    clears: &'a [[f32; 4]],
    depth: &'a Image,
    readback: &'a Buffer,
    /// Where each colour attachment's pixels go in `readback`.
    offsets: &'a [usize],
}

/// Records: attachments into their layouts, one dynamic-rendering pass (colours cleared to
/// `clears`, depth cleared to 0 for reversed-Z) in which `draw` records the draws, then the copy
/// of every colour attachment into the readback buffer, made visible to the host.
///
/// # Safety
/// `cb` must be recording, and every handle must stay alive until the submission completes.
unsafe fn record_frame(
    d: &ash::Device,
    cb: vk::CommandBuffer,
    targets: FrameTargets,
    draw: impl FnOnce(&ash::Device, vk::CommandBuffer),
) {
    use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
    let FrameTargets {
        colors,
        multisampled,
        clears,
        depth,
        readback,
        offsets,
    } = targets;
    let color_range = gpu::subresource_range(vk::ImageAspectFlags::COLOR);
    let depth_range = gpu::subresource_range(vk::ImageAspectFlags::DEPTH);
    let mut to_attachments: Vec<_> = colors
        .iter()
        .chain(multisampled)
        .map(|color| {
            vk::ImageMemoryBarrier2::default()
                .src_stage_mask(S::NONE)
                .dst_stage_mask(S::COLOR_ATTACHMENT_OUTPUT)
                .dst_access_mask(A::COLOR_ATTACHMENT_WRITE)
                .old_layout(L::UNDEFINED)
                .new_layout(L::COLOR_ATTACHMENT_OPTIMAL)
                .image(color.raw)
                .subresource_range(color_range)
        })
        .collect();
    to_attachments.push(
        vk::ImageMemoryBarrier2::default()
            .src_stage_mask(S::NONE)
            .dst_stage_mask(S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS)
            .dst_access_mask(A::DEPTH_STENCIL_ATTACHMENT_READ | A::DEPTH_STENCIL_ATTACHMENT_WRITE)
            .old_layout(L::UNDEFINED)
            .new_layout(L::DEPTH_ATTACHMENT_OPTIMAL)
            .image(depth.raw)
            .subresource_range(depth_range),
    );
    let extent = colors[0].extent;
    let color_attachments: Vec<_> = colors
        .iter()
        .zip(clears)
        .enumerate()
        .map(|(i, (color, clear))| {
            let attachment = vk::RenderingAttachmentInfo::default()
                .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .clear_value(vk::ClearValue {
                    color: vk::ClearColorValue { float32: *clear },
                });
            match multisampled.get(i) {
                // MSAA: draw into the multisampled image, average its samples into `color`.
                Some(ms) => attachment
                    .image_view(ms.view)
                    .store_op(vk::AttachmentStoreOp::DONT_CARE)
                    .resolve_mode(vk::ResolveModeFlags::AVERAGE)
                    .resolve_image_view(color.view)
                    .resolve_image_layout(L::COLOR_ATTACHMENT_OPTIMAL),
                None => attachment
                    .image_view(color.view)
                    .store_op(vk::AttachmentStoreOp::STORE),
            }
        })
        .collect();
    let depth_attachment = vk::RenderingAttachmentInfo::default()
        .image_view(depth.view)
        .image_layout(L::DEPTH_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::DONT_CARE)
        .clear_value(vk::ClearValue {
            depth_stencil: vk::ClearDepthStencilValue {
                depth: 0.0,
                stencil: 0,
            },
        });
    let area = vk::Rect2D {
        offset: vk::Offset2D { x: 0, y: 0 },
        extent,
    };
    let rendering = vk::RenderingInfo::default()
        .render_area(area)
        .layer_count(1)
        .color_attachments(&color_attachments)
        .depth_attachment(&depth_attachment);
    let viewport = vk::Viewport {
        x: 0.0,
        y: 0.0,
        width: extent.width as f32,
        height: extent.height as f32,
        min_depth: 0.0,
        max_depth: 1.0,
    };
    let to_transfer: Vec<_> = colors
        .iter()
        .map(|color| {
            vk::ImageMemoryBarrier2::default()
                .src_stage_mask(S::COLOR_ATTACHMENT_OUTPUT)
                .src_access_mask(A::COLOR_ATTACHMENT_WRITE)
                .dst_stage_mask(S::COPY)
                .dst_access_mask(A::TRANSFER_READ)
                .old_layout(L::COLOR_ATTACHMENT_OPTIMAL)
                .new_layout(L::TRANSFER_SRC_OPTIMAL)
                .image(color.raw)
                .subresource_range(color_range)
        })
        .collect();
    let to_host = [vk::BufferMemoryBarrier2::default()
        .src_stage_mask(S::COPY)
        .src_access_mask(A::TRANSFER_WRITE)
        .dst_stage_mask(S::HOST)
        .dst_access_mask(A::HOST_READ)
        .buffer(readback.raw)
        .size(vk::WHOLE_SIZE)];
    // SAFETY: guaranteed by the caller.
    unsafe {
        d.cmd_pipeline_barrier2(
            cb,
            &vk::DependencyInfo::default().image_memory_barriers(&to_attachments),
        );
        d.cmd_begin_rendering(cb, &rendering);
        d.cmd_set_viewport(cb, 0, &[viewport]);
        d.cmd_set_scissor(cb, 0, &[area]);
        draw(d, cb);
        d.cmd_end_rendering(cb);
        d.cmd_pipeline_barrier2(
            cb,
            &vk::DependencyInfo::default().image_memory_barriers(&to_transfer),
        );
        for (color, &offset) in colors.iter().zip(offsets) {
            let copy = vk::BufferImageCopy::default()
                .buffer_offset(offset as u64)
                .image_subresource(
                    vk::ImageSubresourceLayers::default()
                        .aspect_mask(vk::ImageAspectFlags::COLOR)
                        .layer_count(1),
                )
                .image_extent(vk::Extent3D {
                    width: extent.width,
                    height: extent.height,
                    depth: 1,
                });
            d.cmd_copy_image_to_buffer(
                cb,
                color.raw,
                L::TRANSFER_SRC_OPTIMAL,
                readback.raw,
                &[copy],
            );
        }
        d.cmd_pipeline_barrier2(
            cb,
            &vk::DependencyInfo::default().buffer_memory_barriers(&to_host),
        );
    }
}
