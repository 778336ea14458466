//! Scene → image. The renderer keeps the pipelines; a frame is prepared from a scene
//! ([`prepare`]: meshes in the layout of their pipelines, uniforms, attachments), drawn by the
//! GPU layer ([`Renderer::draw`]: the steps of [`schedule`]) and read back
//! ([`PreparedFrame::read`]).
//!
//! - [`options`]: what a frame renders (format, per-term images, variants) and its errors;
//! - [`variant`]: which shader modules and pipeline each object gets;
//! - [`prepare`]: the uploads of one frame;
//! - [`prelight`]: vertices lit before the draw (on the CPU, or in a compute pass);
//! - [`outline`]: the outline's hull, pushed and culled in compute passes;
//! - [`schedule`]: the steps of a frame, in order, for the GPU layer to record;
//! - [`frame`]: the prepared frame, a new camera for it, its readback;
//! - [`budget`]: what a render needs, in bytes, before anything is allocated.

pub mod budget;
mod frame;
mod options;
mod outline;
mod per_pixel;
mod prelight;
mod prepare;
mod schedule;
pub mod variant;

use std::collections::HashMap;
use std::sync::Arc;

use crate::gpu::shaders::CompiledShader;
use crate::gpu::{
    self, CommandRecorder, DescriptorSetLayout, Device, GpuError, Pipeline, PipelineDesc,
    PipelineLayout, VertexInput,
};
use crate::image::{FloatImage, Rendered, Srgb8Image};
use crate::scene::Scene;

pub use frame::PreparedFrame;
#[cfg(feature = "student-shaders")]
pub use options::scene_stages;
pub use options::{
    Aov, AovImages, Frame, FramePlan, LightingPass, RenderError, RenderOptions, TargetFormat,
};
pub use variant::{UberReason, chosen_keys, chosen_modules, explain, explain_with};

use variant::{PipelineKey, PipelineRole, VariantModule};

/// Bytes of the compute pass's push constants: the vertex count and two strides.
const PRELIGHT_PUSH_BYTES: u32 = 12;

/// Renders scenes on one device. Pipelines are created on first use and kept; frames hold the
/// ones they use.
///
/// Fields drop in declaration order, pipelines before their layouts; every object holds the
/// device, which is destroyed last.
pub struct Renderer {
    pipelines: HashMap<PipelineKey, Arc<Pipeline>>,
    /// The compute pipelines that light Gouraud objects' vertices and flat objects' triangles,
    /// by module (stage file and key), and the outlines' hull pushes.
    prelight_pipelines: HashMap<(&'static str, u32), Arc<Pipeline>>,
    /// The compute pipelines that find the depth's blocks, choose outlines' triangles and pack
    /// them, by stage file.
    cull_pipelines: HashMap<&'static str, Arc<Pipeline>>,
    recorder: CommandRecorder,
    pipeline_layout: Arc<PipelineLayout>,
    /// Sets 0 and 1 as for drawing, 2: the mesh (or its triangles) and the shaded vertices; push
    /// constants for the pass.
    prelight_layout: Arc<PipelineLayout>,
    /// Sets 0 and 1 as for drawing, 2: the outline culling passes' buffers and the frame's depth
    /// copy; push constants for the passes.
    cull_layout: Arc<PipelineLayout>,
    /// Sets 0 and 1 as for drawing; the part's tag pushed (the per-pixel path's surface draws).
    surface_layout: Arc<PipelineLayout>,
    /// Sets 0 and 1 as for drawing, 2: the surface images; the part's tag pushed (the per-pixel
    /// lighting passes).
    lighting_layout: Arc<PipelineLayout>,
    frame_layout: DescriptorSetLayout,
    object_layout: DescriptorSetLayout,
    storage_layout: DescriptorSetLayout,
    cull_set_layout: DescriptorSetLayout,
    surfaces_set_layout: DescriptorSetLayout,
    device: Arc<Device>,
}

impl Renderer {
    pub fn new(device: &Arc<Device>) -> Result<Renderer, GpuError> {
        let frame_layout = DescriptorSetLayout::uniform_buffers(device, 1)?;
        let object_layout = DescriptorSetLayout::uniform_buffers(device, 2)?;
        let storage_layout = DescriptorSetLayout::storage_buffers(device, 2)?;
        let cull_set_layout =
            DescriptorSetLayout::storage_buffers(device, outline::CULL_STORAGE_BUFFERS)?;
        let pipeline_layout = PipelineLayout::new(device, &[&frame_layout, &object_layout], 0)?;
        let prelight_layout = PipelineLayout::new(
            device,
            &[&frame_layout, &object_layout, &storage_layout],
            PRELIGHT_PUSH_BYTES,
        )?;
        let cull_layout = PipelineLayout::new(
            device,
            &[&frame_layout, &object_layout, &cull_set_layout],
            outline::CULL_PUSH_BYTES,
        )?;
        let surfaces_set_layout =
            DescriptorSetLayout::storage_images(device, per_pixel::SURFACES.len() as u32)?;
        let tag = per_pixel::TAG_PUSH_BYTES;
        let surface_layout =
            PipelineLayout::for_draws(device, &[&frame_layout, &object_layout], tag)?;
        let lighting_layout = PipelineLayout::for_draws(
            device,
            &[&frame_layout, &object_layout, &surfaces_set_layout],
            tag,
        )?;
        Ok(Renderer {
            pipelines: HashMap::new(),
            prelight_pipelines: HashMap::new(),
            cull_pipelines: HashMap::new(),
            recorder: CommandRecorder::new(device)?,
            pipeline_layout,
            prelight_layout,
            cull_layout,
            surface_layout,
            lighting_layout,
            frame_layout,
            object_layout,
            storage_layout,
            cull_set_layout,
            surfaces_set_layout,
            device: device.clone(),
        })
    }

    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    /// The graphics pipeline of `key`, made on first use.
    pub(crate) fn pipeline(
        &mut self,
        key: PipelineKey,
        object: &str,
    ) -> Result<Arc<Pipeline>, RenderError> {
        if let Some(p) = self.pipelines.get(&key) {
            return Ok(p.clone());
        }
        let (vertex, fragment): (&CompiledShader, &CompiledShader) = key.modules(object)?;
        let (layout, color_formats) = match key.role {
            PipelineRole::Forward => (
                &self.pipeline_layout,
                options::attachment_formats(key.format, key.aovs),
            ),
            PipelineRole::Surface => (
                &self.surface_layout,
                per_pixel::SURFACES
                    .iter()
                    .map(|(format, _)| *format)
                    .collect(),
            ),
            PipelineRole::Lighting => (
                &self.lighting_layout,
                options::attachment_formats(key.format, key.aovs),
            ),
        };
        let vertices = key.vertex_layout();
        let vertex_input = VertexInput {
            stride: vertices.stride(),
            attributes: vertices.offsets(),
        };
        // The lighting pass draws one full-screen triangle over what the surfaces' depth test
        // kept.
        let lighting = key.role == PipelineRole::Lighting;
        let desc = PipelineDesc {
            vertex,
            fragment,
            layout,
            color_formats: &color_formats,
            vertex_input: (!lighting).then_some(&vertex_input),
            samples: key.samples,
            cull: key.cull,
            front_face: key.front_face(),
            depth_test: !lighting,
        };
        let pipeline = Arc::new(Pipeline::new_graphics(&self.device, &desc)?);
        self.pipelines.insert(key, pipeline.clone());
        Ok(pipeline)
    }

    /// The compute pipeline of a prelight module (or the outline's push), made on first use.
    pub(crate) fn prelight_pipeline(
        &mut self,
        module: &'static VariantModule,
    ) -> Result<Arc<Pipeline>, RenderError> {
        let id = (module.shader.name, module.key);
        if let Some(p) = self.prelight_pipelines.get(&id) {
            return Ok(p.clone());
        }
        let pipeline = Arc::new(Pipeline::new_compute(
            &self.device,
            &module.shader,
            &self.prelight_layout,
        )?);
        self.prelight_pipelines.insert(id, pipeline.clone());
        Ok(pipeline)
    }

    /// A compute pipeline of the outline's culling (`name`: [`variant::OUTLINE_TILES_SHADER`],
    /// [`variant::OUTLINE_CULL_SHADER`] or [`variant::OUTLINE_PACK_SHADER`]), made on first use.
    pub(crate) fn cull_pipeline(
        &mut self,
        name: &'static str,
    ) -> Result<Arc<Pipeline>, RenderError> {
        if let Some(p) = self.cull_pipelines.get(name) {
            return Ok(p.clone());
        }
        let shader = variant::find(name).ok_or(RenderError::MissingModule(name))?;
        let pipeline = Arc::new(Pipeline::new_compute(
            &self.device,
            shader,
            &self.cull_layout,
        )?);
        self.cull_pipelines.insert(name, pipeline.clone());
        Ok(pipeline)
    }

    /// Renders a prepared frame and waits for it; returns the fence-waited wall time of the
    /// submission (recording, drawing, the copy into the readback buffer).
    pub fn draw(&mut self, frame: &PreparedFrame) -> Result<std::time::Duration, RenderError> {
        if !Arc::ptr_eq(&frame.device, &self.device) {
            return Err(RenderError::OtherDevice);
        }
        let started = std::time::Instant::now();
        let steps = schedule::steps(frame);
        self.recorder.record(&frame.targets, &steps)?;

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
