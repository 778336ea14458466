//! Scene → image: builds meshes and uniforms, records one frame, submits it and reads it back.

use std::collections::HashMap;
use std::sync::Arc;

use ash::vk;

use crate::gpu::{
    self, Buffer, CommandRecorder, DescriptorPool, DescriptorSetLayout, Device, GpuError, Image,
    Pipeline, PipelineDesc, PipelineLayout, shaders,
};
use crate::image::{FloatImage, Rendered, Srgb8Image};
use crate::scene::Scene;
use crate::shading::uniforms::{FrameBlock, MaterialBlock, ObjectBlock};
use crate::shading::{ShadingMethod, ViewLight};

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
}

/// Which shader files make up a shading method's pipeline.
fn stage_files(method: ShadingMethod) -> (&'static str, &'static str) {
    match method {
        ShadingMethod::Gouraud => ("vertex_lit.vert", "vertex_lit.frag"),
        ShadingMethod::Phong => ("fragment_lit.vert", "fragment_lit.frag"),
    }
}

/// Renders scenes on one device. Pipelines are created on first use and kept.
///
/// Fields drop in declaration order, pipelines before their layouts; every object holds the
/// device, which is destroyed last.
pub struct Renderer {
    pipelines: HashMap<(ShadingMethod, TargetFormat), Pipeline>,
    recorder: CommandRecorder,
    pipeline_layout: PipelineLayout,
    frame_layout: DescriptorSetLayout,
    object_layout: DescriptorSetLayout,
    device: Arc<Device>,
}

/// What one object needs on the GPU during a frame.
struct ObjectResources {
    vertices: Buffer,
    indices: Buffer,
    index_count: u32,
    _uniforms: [Buffer; 2],
    set: vk::DescriptorSet,
    method: ShadingMethod,
}

impl Renderer {
    pub fn new(device: &Arc<Device>) -> Result<Renderer, GpuError> {
        let frame_layout = DescriptorSetLayout::uniform_buffers(device, 1)?;
        let object_layout = DescriptorSetLayout::uniform_buffers(device, 2)?;
        let pipeline_layout = PipelineLayout::new(device, &[&frame_layout, &object_layout])?;
        Ok(Renderer {
            pipelines: HashMap::new(),
            recorder: CommandRecorder::new(device)?,
            pipeline_layout,
            frame_layout,
            object_layout,
            device: device.clone(),
        })
    }

    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    fn pipeline(
        &mut self,
        method: ShadingMethod,
        format: TargetFormat,
    ) -> Result<vk::Pipeline, GpuError> {
        if let Some(p) = self.pipelines.get(&(method, format)) {
            return Ok(p.raw);
        }
        let (vert, frag) = stage_files(method);
        let missing =
            |name: &'static str| GpuError::BadSpirv(name, "not compiled by build.rs".into());
        let desc = PipelineDesc {
            vertex: shaders::find(vert).ok_or_else(|| missing(vert))?,
            fragment: shaders::find(frag).ok_or_else(|| missing(frag))?,
            layout: &self.pipeline_layout,
            color_format: format.vk_format(),
            depth_format: DEPTH_FORMAT,
            vertex_stride: 24,
            vertex_attributes: 2,
        };
        let pipeline = Pipeline::new_graphics(&self.device, &desc)?;
        let raw = pipeline.raw;
        self.pipelines.insert((method, format), pipeline);
        Ok(raw)
    }

    /// Checks that a `width` × `height` frame fits the device before anything is allocated.
    pub fn check_size(
        &self,
        width: u32,
        height: u32,
        format: TargetFormat,
    ) -> Result<(), RenderError> {
        let max = self.device.limits().max_image_dimension2_d;
        if width > max || height > max {
            return Err(RenderError::ImageTooLarge { width, height, max });
        }
        // Colour + depth + readback.
        let pixels = u64::from(width) * u64::from(height);
        let needed = pixels * (2 * format.bytes_per_pixel() as u64 + 4);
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

    /// Renders `scene` at its image size into `format` and reads the pixels back.
    pub fn render(&mut self, scene: &Scene, format: TargetFormat) -> Result<Rendered, RenderError> {
        let (width, height) = (scene.image.width, scene.image.height);
        self.check_size(width, height, format)?;
        let device = self.device.clone();

        // Uniforms of the frame: projection, ambient and the lights, in view space.
        let view = scene.camera.view();
        let projection = scene
            .camera
            .projection(f64::from(width) / f64::from(height));
        let lights: Vec<ViewLight> = scene.lights.iter().map(|l| l.to_view(&view)).collect();
        let frame_block = FrameBlock::new(&projection, scene.ambient, &lights);
        let frame_buffer = Buffer::with_data(
            &device,
            bytemuck::bytes_of(&frame_block),
            vk::BufferUsageFlags::UNIFORM_BUFFER,
        )?;

        let object_count = scene.objects.len() as u32;
        let pool = DescriptorPool::new(&device, 1 + object_count, 1 + 2 * object_count)?;
        let frame_set = pool.allocate(&self.frame_layout, &[&frame_buffer])?;

        let mut objects = Vec::with_capacity(scene.objects.len());
        for object in &scene.objects {
            let mesh = object.mesh.build();
            let vertices = Buffer::with_data(
                &device,
                bytemuck::cast_slice(&mesh.interleaved()),
                vk::BufferUsageFlags::VERTEX_BUFFER,
            )?;
            let indices = Buffer::with_data(
                &device,
                bytemuck::cast_slice(&mesh.indices),
                vk::BufferUsageFlags::INDEX_BUFFER,
            )?;
            // The model matrix is the identity for now, so model-view is the view matrix (f64).
            let object_block =
                ObjectBlock::new(&view, object.clamp_vertex_shades, object.two_sided);
            let material_block = MaterialBlock::new(&object.material);
            let uniforms = [
                Buffer::with_data(
                    &device,
                    bytemuck::bytes_of(&object_block),
                    vk::BufferUsageFlags::UNIFORM_BUFFER,
                )?,
                Buffer::with_data(
                    &device,
                    bytemuck::bytes_of(&material_block),
                    vk::BufferUsageFlags::UNIFORM_BUFFER,
                )?,
            ];
            let set = pool.allocate(&self.object_layout, &[&uniforms[0], &uniforms[1]])?;
            objects.push(ObjectResources {
                vertices,
                indices,
                index_count: mesh.indices.len() as u32,
                _uniforms: uniforms,
                set,
                method: object.shading,
            });
        }
        let pipelines = objects
            .iter()
            .map(|o| self.pipeline(o.method, format))
            .collect::<Result<Vec<_>, _>>()?;

        let color_usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        let color = Image::new_attachment(&device, format.vk_format(), width, height, color_usage)?;
        let depth = Image::new_attachment(
            &device,
            DEPTH_FORMAT,
            width,
            height,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
        )?;
        let readback_size = width as usize * height as usize * format.bytes_per_pixel();
        let readback =
            Buffer::new_mapped(&device, readback_size, vk::BufferUsageFlags::TRANSFER_DST)?;

        let background = scene.image.background.as_vec3();
        let layout = self.pipeline_layout.raw;
        self.recorder.submit_and_wait(|d, cb| {
            // SAFETY: every handle used below lives until after the fence wait.
            unsafe {
                record_frame(
                    d,
                    cb,
                    FrameTargets {
                        color: &color,
                        depth: &depth,
                        readback: &readback,
                    },
                    [background.x, background.y, background.z, 1.0],
                    |d, cb| {
                        for (object, &pipeline) in objects.iter().zip(&pipelines) {
                            d.cmd_bind_pipeline(cb, vk::PipelineBindPoint::GRAPHICS, pipeline);
                            d.cmd_bind_descriptor_sets(
                                cb,
                                vk::PipelineBindPoint::GRAPHICS,
                                layout,
                                0,
                                &[frame_set, object.set],
                                &[],
                            );
                            d.cmd_bind_vertex_buffers(cb, 0, &[object.vertices.raw], &[0]);
                            d.cmd_bind_index_buffer(
                                cb,
                                object.indices.raw,
                                0,
                                vk::IndexType::UINT32,
                            );
                            d.cmd_draw_indexed(cb, object.index_count, 1, 0, 0, 0);
                        }
                    },
                );
            }
        })?;

        let bytes = &readback.bytes()[..readback_size];
        Ok(match format {
            TargetFormat::Srgb8 => Rendered::Srgb8(Srgb8Image {
                width,
                height,
                pixels: bytemuck::cast_slice::<u8, [u8; 4]>(bytes).to_vec(),
            }),
            TargetFormat::Float32 => Rendered::Float(FloatImage {
                width,
                height,
                pixels: bytes
                    .chunks_exact(16)
                    .map(|c| {
                        let f = |i: usize| f32::from_le_bytes([c[i], c[i + 1], c[i + 2], c[i + 3]]);
                        [f(0), f(4), f(8), f(12)]
                    })
                    .collect(),
            }),
        })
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

struct FrameTargets<'a> {
    color: &'a Image,
    depth: &'a Image,
    readback: &'a Buffer,
}

/// Records: attachments into their layouts, one dynamic-rendering pass (cleared to `clear`,
/// depth cleared to 0 for reversed-Z) in which `draw` records the draws, then the copy of the
/// colour attachment into the readback buffer, made visible to the host.
///
/// # Safety
/// `cb` must be recording, and every handle must stay alive until the submission completes.
unsafe fn record_frame(
    d: &ash::Device,
    cb: vk::CommandBuffer,
    targets: FrameTargets,
    clear: [f32; 4],
    draw: impl FnOnce(&ash::Device, vk::CommandBuffer),
) {
    use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
    let FrameTargets {
        color,
        depth,
        readback,
    } = targets;
    let color_range = gpu::subresource_range(vk::ImageAspectFlags::COLOR);
    let depth_range = gpu::subresource_range(vk::ImageAspectFlags::DEPTH);
    let to_attachments = [
        vk::ImageMemoryBarrier2::default()
            .src_stage_mask(S::NONE)
            .dst_stage_mask(S::COLOR_ATTACHMENT_OUTPUT)
            .dst_access_mask(A::COLOR_ATTACHMENT_WRITE)
            .old_layout(L::UNDEFINED)
            .new_layout(L::COLOR_ATTACHMENT_OPTIMAL)
            .image(color.raw)
            .subresource_range(color_range),
        vk::ImageMemoryBarrier2::default()
            .src_stage_mask(S::NONE)
            .dst_stage_mask(S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS)
            .dst_access_mask(A::DEPTH_STENCIL_ATTACHMENT_READ | A::DEPTH_STENCIL_ATTACHMENT_WRITE)
            .old_layout(L::UNDEFINED)
            .new_layout(L::DEPTH_ATTACHMENT_OPTIMAL)
            .image(depth.raw)
            .subresource_range(depth_range),
    ];
    let extent = color.extent;
    let color_attachments = [vk::RenderingAttachmentInfo::default()
        .image_view(color.view)
        .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::STORE)
        .clear_value(vk::ClearValue {
            color: vk::ClearColorValue { float32: clear },
        })];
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
    let to_transfer = [vk::ImageMemoryBarrier2::default()
        .src_stage_mask(S::COLOR_ATTACHMENT_OUTPUT)
        .src_access_mask(A::COLOR_ATTACHMENT_WRITE)
        .dst_stage_mask(S::COPY)
        .dst_access_mask(A::TRANSFER_READ)
        .old_layout(L::COLOR_ATTACHMENT_OPTIMAL)
        .new_layout(L::TRANSFER_SRC_OPTIMAL)
        .image(color.raw)
        .subresource_range(color_range)];
    let copy = vk::BufferImageCopy::default()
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
        d.cmd_copy_image_to_buffer(
            cb,
            color.raw,
            L::TRANSFER_SRC_OPTIMAL,
            readback.raw,
            &[copy],
        );
        d.cmd_pipeline_barrier2(
            cb,
            &vk::DependencyInfo::default().buffer_memory_barriers(&to_host),
        );
    }
}
