//! Scene → image. The renderer keeps the pipelines; a frame is prepared from a scene
//! (`prepare.rs`: meshes in the layout of their pipelines, uniforms, attachments), drawn by the
//! GPU layer ([`Renderer::draw`]: the compute passes, then the draws) and read back
//! ([`PreparedFrame::read`]).
//!
//! - `options.rs`: what a frame renders (format, per-term images, variants) and its errors;
//! - [`variant`]: which shader modules and pipeline each object gets;
//! - `prepare.rs`: the uploads of one frame;
//! - `prelight.rs`: vertices lit before the draw (on the CPU, or in a compute pass);
//! - `frame.rs`: the prepared frame, a new camera for it, its readback.

pub mod budget;
mod frame;
mod options;
mod outline;
mod prelight;
mod prepare;
pub mod variant;

use std::collections::HashMap;
use std::sync::Arc;

use crate::gpu::shaders::CompiledShader;
use crate::gpu::{
    self, CommandRecorder, DescriptorSet, DescriptorSetLayout, Device, Draw, GpuError, Pipeline,
    PipelineDesc, PipelineLayout, VertexAttribute, VertexInput,
};
use crate::image::{FloatImage, Rendered, Srgb8Image};
use crate::scene::Scene;

pub use frame::PreparedFrame;
#[cfg(feature = "student-shaders")]
pub use options::scene_stages;
pub use options::{Aov, AovImages, Frame, RenderError, RenderOptions, TargetFormat};
pub use variant::{UberReason, chosen_keys, chosen_modules, explain, explain_with};

use variant::{PipelineKey, VariantModule};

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
    frame_layout: DescriptorSetLayout,
    object_layout: DescriptorSetLayout,
    storage_layout: DescriptorSetLayout,
    cull_set_layout: DescriptorSetLayout,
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
        Ok(Renderer {
            pipelines: HashMap::new(),
            prelight_pipelines: HashMap::new(),
            cull_pipelines: HashMap::new(),
            recorder: CommandRecorder::new(device)?,
            pipeline_layout,
            prelight_layout,
            cull_layout,
            frame_layout,
            object_layout,
            storage_layout,
            cull_set_layout,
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
        let color_formats = options::attachment_formats(key.format, key.aovs);
        let layout = key.vertex_layout();
        let desc = PipelineDesc {
            vertex,
            fragment,
            layout: &self.pipeline_layout,
            color_formats: &color_formats,
            vertex_input: &VertexInput {
                stride: layout.stride(),
                attributes: layout
                    .offsets()
                    .into_iter()
                    .map(|a| VertexAttribute {
                        location: a.location,
                        offset: a.offset,
                        components: a.components,
                    })
                    .collect(),
            },
            samples: key.samples,
            cull: key.cull,
            front_face: key.front_face(),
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
        let draw_sets: Vec<[&DescriptorSet; 2]> = frame
            .parts
            .iter()
            .map(|part| [&frame.frame_set, &part.set])
            .collect();
        let prelit: Vec<_> = frame
            .parts
            .iter()
            .filter_map(|part| part.prelight.as_ref().map(|p| (part, p)))
            .collect();
        let pass_sets: Vec<[&DescriptorSet; 3]> = prelit
            .iter()
            .map(|(part, prelight)| [&frame.frame_set, &part.set, &prelight.set])
            .collect();
        let pushes: Vec<[u8; 12]> = prelit.iter().map(|(_, p)| p.push_constants()).collect();
        let dispatches: Vec<gpu::Dispatch> = prelit
            .iter()
            .zip(&pass_sets)
            .zip(&pushes)
            .map(|(((_, prelight), sets), push)| prelight.dispatch(sets, push))
            .collect();
        // Outline draws whose triangles a pass chooses just before them.
        let cull_sets: Vec<Option<[&DescriptorSet; 3]>> = frame
            .parts
            .iter()
            .map(|part| {
                part.cull
                    .as_ref()
                    .map(|cull| [&frame.frame_set, &part.set, &cull.set])
            })
            .collect();
        let cull_pushes: Vec<Option<[u8; outline::CULL_PUSH_BYTES as usize]>> = frame
            .parts
            .iter()
            .map(|part| part.cull.as_ref().map(|cull| cull.push_constants()))
            .collect();
        let draws: Vec<Draw> = frame
            .parts
            .iter()
            .zip(&draw_sets)
            .zip(cull_sets.iter().zip(&cull_pushes))
            .map(|((part, sets), (cull_sets, push))| Draw {
                pipeline: &part.pipeline,
                sets,
                // A prelit Gouraud draw's vertices are what its pass wrote.
                vertices: part
                    .prelight
                    .as_ref()
                    .and_then(|p| p.shaded.as_ref())
                    .unwrap_or(&part.vertices),
                indices: &part.indices,
                index_count: part.index_count,
                culled: match (&part.cull, cull_sets, push) {
                    (Some(cull), Some(sets), Some(push)) => Some(cull.indices(sets, push)),
                    _ => None,
                },
            })
            .collect();
        self.recorder.render(&frame.targets, &dispatches, &draws)?;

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
