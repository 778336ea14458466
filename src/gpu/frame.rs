//! One offscreen frame on the GPU: its attachments (colour, multisampled colour, depth) and the
//! buffer they are read back through, and the recording of a frame into them: compute passes,
//! a barrier, dynamic rendering of indexed draws (interrupted before a draw whose triangles a
//! compute pass chooses from the depth drawn so far), the copy into the readback buffer.

use std::sync::Arc;

use ash::vk;

use super::commands::CommandRecorder;
use super::device::Device;
use super::error::GpuError;
use super::pipeline::{DescriptorSet, Pipeline};
use super::resources::{Buffer, DEPTH_FORMAT, Format, Image, subresource_range};

/// The pixels along each side of a block of the depth copy (shared with the shaders).
pub(crate) use crate::shader_constants::DEPTH_TILE;

/// What a frame renders into.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetDesc {
    pub width: u32,
    pub height: u32,
    /// Each colour attachment's format and the colour it is cleared to (location 0, 1, …).
    pub colors: Vec<(Format, [f32; 4])>,
    /// Samples per pixel: 1, or a count the device supports (the samples are averaged into the
    /// attachments that are read back).
    pub samples: u32,
    /// A copy of the depth that compute passes between draws read ([`CulledIndices`]; single
    /// sampled only).
    pub depth_copy: bool,
}

impl TargetDesc {
    /// About how many bytes of device memory the targets take: each attachment and its readback,
    /// with multisampling the multisampled images too, and depth.
    pub fn bytes(&self) -> u64 {
        let pixels = u64::from(self.width) * u64::from(self.height);
        let samples = u64::from(self.samples.max(1));
        let multisampled = |bytes: u64| if samples > 1 { bytes * samples } else { 0 };
        let colors: u64 = self
            .colors
            .iter()
            .map(|(format, _)| {
                let bytes = format.bytes_per_pixel() as u64;
                2 * bytes + multisampled(bytes)
            })
            .sum();
        let depth = super::resources::DEPTH_BYTES as u64;
        // The copy, and its blocks' farthest depths (`DEPTH_TILE`).
        let depth_copy = if self.depth_copy && samples == 1 {
            let blocks = u64::from(self.width.div_ceil(DEPTH_TILE))
                * u64::from(self.height.div_ceil(DEPTH_TILE));
            (pixels + blocks) * depth
        } else {
            0
        };
        pixels * (colors + depth * samples) + depth_copy
    }
}

/// The attachments of an offscreen frame and its readback buffer.
pub struct OffscreenTargets {
    /// The single-sampled colour attachments that are read back.
    colors: Vec<Image>,
    /// With multisampling: the multisampled attachments that resolve into `colors`.
    multisampled: Vec<Image>,
    depth: Image,
    /// The depth as compute passes between draws read it (`TargetDesc::depth_copy`), and the
    /// farthest depth of each block of [`DEPTH_TILE`] × [`DEPTH_TILE`] pixels, which they write.
    depth_copy: Option<(Buffer, Buffer)>,
    readback: Buffer,
    /// Where each colour attachment's pixels start in `readback`, and how many bytes they take.
    ranges: Vec<(usize, usize)>,
    clears: Vec<[f32; 4]>,
    width: u32,
    height: u32,
}

impl OffscreenTargets {
    pub fn new(device: &Arc<Device>, desc: &TargetDesc) -> Result<OffscreenTargets, GpuError> {
        let (width, height) = (desc.width, desc.height);
        let samples = vk::SampleCountFlags::from_raw(desc.samples.max(1));
        let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        let colors = desc
            .colors
            .iter()
            .map(|(f, _)| Image::new_attachment(device, f.vk(), width, height, usage))
            .collect::<Result<Vec<_>, _>>()?;
        let multisampled = if samples == vk::SampleCountFlags::TYPE_1 {
            Vec::new()
        } else {
            desc.colors
                .iter()
                .map(|(f, _)| {
                    let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT;
                    Image::new_multisampled(device, f.vk(), width, height, usage, samples)
                })
                .collect::<Result<Vec<_>, _>>()?
        };
        // Single-sampled depth may be copied for compute passes between draws (`CulledIndices`).
        let copied = desc.depth_copy && samples == vk::SampleCountFlags::TYPE_1;
        let depth_usage = if copied {
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC
        } else {
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
        };
        let depth =
            Image::new_multisampled(device, DEPTH_FORMAT, width, height, depth_usage, samples)?;
        let pixels = width as usize * height as usize;
        let depth_copy = if copied {
            let blocks = width.div_ceil(DEPTH_TILE) as usize * height.div_ceil(DEPTH_TILE) as usize;
            Some((
                Buffer::depth_copy(device, pixels * super::resources::DEPTH_BYTES)?,
                Buffer::depth_copy(device, blocks * super::resources::DEPTH_BYTES)?,
            ))
        } else {
            None
        };
        let mut ranges = Vec::new();
        let mut size = 0;
        for (format, _) in &desc.colors {
            let bytes = pixels * format.bytes_per_pixel();
            ranges.push((size, bytes));
            size += bytes;
        }
        Ok(OffscreenTargets {
            colors,
            multisampled,
            depth,
            depth_copy,
            readback: Buffer::readback(device, size)?,
            ranges,
            clears: desc.colors.iter().map(|(_, clear)| *clear).collect(),
            width,
            height,
        })
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// The copy of the depth that compute passes between draws read (one f32 per pixel, row
    /// after row) and the buffer for its blocks' farthest depths (one f32 per block of
    /// [`DEPTH_TILE`] × [`DEPTH_TILE`] pixels); with `TargetDesc::depth_copy`.
    pub(crate) fn depth_copy(&self) -> Option<(&Buffer, &Buffer)> {
        self.depth_copy.as_ref().map(|(copy, tiles)| (copy, tiles))
    }

    /// The pixels of colour attachment `index` as the last frame recorded into these targets
    /// left them (row-major, row 0 at the top).
    pub fn read(&self, index: usize) -> &[u8] {
        let (start, len) = self.ranges[index];
        &self.readback.bytes()[start..start + len]
    }
}

/// An indexed draw of one mesh with one pipeline.
pub struct Draw<'a> {
    pub pipeline: &'a Pipeline,
    /// Bound at sets 0, 1, …
    pub sets: &'a [&'a DescriptorSet],
    pub vertices: &'a Buffer,
    pub indices: &'a Buffer,
    pub index_count: u32,
    /// Draw only the triangles a compute pass chooses just before (instead of `indices`).
    pub culled: Option<CulledIndices<'a>>,
}

/// The indices of a draw chosen by compute passes that run between the draws before it and
/// this one: the rendering stops, the depth drawn so far is copied into the targets' depth copy,
/// `passes` run one after the other (each sees what the one before wrote, and the copy), the
/// last having written `indices` and their number in `command` (a
/// `VkDrawIndexedIndirectCommand`), and the rendering goes on with the draw. Single-sampled
/// frames with a depth copy only.
pub struct CulledIndices<'a> {
    pub passes: [Dispatch<'a>; 3],
    pub indices: &'a Buffer,
    pub command: &'a Buffer,
}

/// A compute dispatch, run before the frame's draws (which see what it wrote to their vertex
/// buffers).
pub struct Dispatch<'a> {
    pub pipeline: &'a Pipeline,
    /// Bound at sets 0, 1, …
    pub sets: &'a [&'a DescriptorSet],
    /// The push constants (as many bytes as the pipeline's layout has).
    pub push_constants: &'a [u8],
    /// Workgroups along x.
    pub groups: u32,
}

impl CommandRecorder {
    /// Records and runs one frame: `dispatches`, then `draws` into `targets` (colours cleared,
    /// depth cleared to 0 for reversed-Z), then the copy of every colour attachment into the
    /// readback buffer; waits for it (see [`CommandRecorder::submit_and_wait`]).
    pub fn render(
        &mut self,
        targets: &OffscreenTargets,
        dispatches: &[Dispatch],
        draws: &[Draw],
    ) -> Result<(), GpuError> {
        for dispatch in dispatches {
            let expected = dispatch.pipeline.layout.push_constant_bytes as usize;
            if dispatch.push_constants.len() != expected {
                return Err(GpuError::Invalid(format!(
                    "a dispatch pushes {} bytes of constants to a layout of {expected}",
                    dispatch.push_constants.len()
                )));
            }
        }
        let culled: Vec<&CulledIndices> = draws.iter().filter_map(|d| d.culled.as_ref()).collect();
        if !culled.is_empty() && (!targets.multisampled.is_empty() || targets.depth_copy.is_none())
        {
            return Err(GpuError::Invalid(
                "a draw's triangles chosen between draws in a multisampled frame or one without \
                 a depth copy"
                    .into(),
            ));
        }
        for pass in culled.iter().flat_map(|c| &c.passes) {
            let expected = pass.pipeline.layout.push_constant_bytes as usize;
            if pass.push_constants.len() != expected {
                return Err(GpuError::Invalid(format!(
                    "a culling dispatch pushes {} bytes of constants to a layout of {expected}",
                    pass.push_constants.len()
                )));
            }
        }
        self.submit_and_wait(|d, cb| {
            // SAFETY: `cb` is recording; every object used below is borrowed for the call, and
            // `submit_and_wait` waits for the GPU before returning (a timeout leaks them instead).
            unsafe {
                record_dispatches(d, cb, dispatches);
                record_draws(d, cb, targets, draws);
            }
        })
    }
}

fn raw_sets(sets: &[&DescriptorSet]) -> Vec<vk::DescriptorSet> {
    sets.iter().map(|s| s.raw).collect()
}

/// Records the compute passes, then a barrier that makes what they wrote visible to the draws'
/// vertex input.
///
/// # Safety
/// `cb` must be recording outside a render pass, and every handle must stay alive until the
/// submission completes.
unsafe fn record_dispatches(d: &ash::Device, cb: vk::CommandBuffer, dispatches: &[Dispatch]) {
    use vk::{AccessFlags2 as A, PipelineStageFlags2 as S};
    if dispatches.is_empty() {
        return;
    }
    for dispatch in dispatches {
        // SAFETY: guaranteed by the caller; the push constants' size was checked.
        unsafe { record_dispatch(d, cb, dispatch) };
    }
    // The draws read what the passes wrote as vertices, and so may a culling pass.
    let barrier = [vk::MemoryBarrier2::default()
        .src_stage_mask(S::COMPUTE_SHADER)
        .src_access_mask(A::SHADER_STORAGE_WRITE)
        .dst_stage_mask(S::VERTEX_ATTRIBUTE_INPUT | S::COMPUTE_SHADER)
        .dst_access_mask(A::VERTEX_ATTRIBUTE_READ | A::SHADER_STORAGE_READ)];
    // SAFETY: guaranteed by the caller.
    unsafe {
        d.cmd_pipeline_barrier2(cb, &vk::DependencyInfo::default().memory_barriers(&barrier))
    };
}

/// Records one dispatch.
///
/// # Safety
/// As [`record_dispatches`]; the push constants' size must match the pipeline's layout.
unsafe fn record_dispatch(d: &ash::Device, cb: vk::CommandBuffer, dispatch: &Dispatch) {
    let layout = dispatch.pipeline.layout.raw;
    // SAFETY: guaranteed by the caller.
    unsafe {
        d.cmd_bind_pipeline(cb, vk::PipelineBindPoint::COMPUTE, dispatch.pipeline.raw);
        d.cmd_bind_descriptor_sets(
            cb,
            vk::PipelineBindPoint::COMPUTE,
            layout,
            0,
            &raw_sets(dispatch.sets),
            &[],
        );
        if !dispatch.push_constants.is_empty() {
            d.cmd_push_constants(
                cb,
                layout,
                vk::ShaderStageFlags::COMPUTE,
                0,
                dispatch.push_constants,
            );
        }
        d.cmd_dispatch(cb, dispatch.groups, 1, 1);
    }
}

/// Records: attachments into their layouts, dynamic rendering of `draws` (stopped before each
/// culled draw for its compute pass, then resumed), then the copy of every colour attachment
/// into the readback buffer, made visible to the host.
///
/// # Safety
/// `cb` must be recording, and every handle must stay alive until the submission completes.
unsafe fn record_draws(
    d: &ash::Device,
    cb: vk::CommandBuffer,
    targets: &OffscreenTargets,
    draws: &[Draw],
) {
    use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
    let OffscreenTargets {
        colors,
        multisampled,
        clears,
        depth,
        depth_copy,
        readback,
        ranges,
        ..
    } = targets;
    let color_range = subresource_range(vk::ImageAspectFlags::COLOR);
    let depth_range = subresource_range(vk::ImageAspectFlags::DEPTH);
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
    // A culled draw interrupts the rendering: what was drawn is stored, then loaded again.
    let interrupted = draws.iter().any(|draw| draw.culled.is_some());
    let color_attachments = |load: vk::AttachmentLoadOp| -> Vec<vk::RenderingAttachmentInfo> {
        colors
            .iter()
            .zip(clears)
            .enumerate()
            .map(|(i, (color, clear))| {
                let attachment = vk::RenderingAttachmentInfo::default()
                    .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
                    .load_op(load)
                    .clear_value(vk::ClearValue {
                        color: vk::ClearColorValue { float32: *clear },
                    });
                match multisampled.get(i) {
                    // Multisampling: draw into the multisampled image, average it into `color`.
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
            .collect()
    };
    let depth_attachment = |load: vk::AttachmentLoadOp| {
        vk::RenderingAttachmentInfo::default()
            .image_view(depth.view)
            .image_layout(L::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(load)
            .store_op(if interrupted {
                vk::AttachmentStoreOp::STORE
            } else {
                vk::AttachmentStoreOp::DONT_CARE
            })
            .clear_value(vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue {
                    depth: 0.0,
                    stencil: 0,
                },
            })
    };
    let (first_colors, first_depth) = (
        color_attachments(vk::AttachmentLoadOp::CLEAR),
        depth_attachment(vk::AttachmentLoadOp::CLEAR),
    );
    let (resumed_colors, resumed_depth) = (
        color_attachments(vk::AttachmentLoadOp::LOAD),
        depth_attachment(vk::AttachmentLoadOp::LOAD),
    );
    let area = vk::Rect2D {
        offset: vk::Offset2D { x: 0, y: 0 },
        extent,
    };
    let rendering = vk::RenderingInfo::default()
        .render_area(area)
        .layer_count(1)
        .color_attachments(&first_colors)
        .depth_attachment(&first_depth);
    let resumed = vk::RenderingInfo::default()
        .render_area(area)
        .layer_count(1)
        .color_attachments(&resumed_colors)
        .depth_attachment(&resumed_depth);
    let viewport = vk::Viewport {
        x: 0.0,
        y: 0.0,
        width: extent.width as f32,
        height: extent.height as f32,
        min_depth: 0.0,
        max_depth: 1.0,
    };
    // Around a culled draw's compute passes: the depth drawn so far is copied for them (once an
    // earlier culled draw's passes have read the copy) and goes back to being the attachment;
    // the passes see the copy; the colours are loaded again after them; the draw reads the
    // indices they wrote.
    let tests = S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS;
    let depth_barrier = |to_copy: bool| {
        let attachment_access =
            A::DEPTH_STENCIL_ATTACHMENT_READ | A::DEPTH_STENCIL_ATTACHMENT_WRITE;
        let barrier = vk::ImageMemoryBarrier2::default()
            .image(depth.raw)
            .subresource_range(depth_range);
        if to_copy {
            barrier
                .src_stage_mask(tests)
                .src_access_mask(A::DEPTH_STENCIL_ATTACHMENT_WRITE)
                .dst_stage_mask(S::COPY)
                .dst_access_mask(A::TRANSFER_READ)
                .old_layout(L::DEPTH_ATTACHMENT_OPTIMAL)
                .new_layout(L::TRANSFER_SRC_OPTIMAL)
        } else {
            barrier
                .src_stage_mask(S::COPY)
                .src_access_mask(A::NONE)
                .dst_stage_mask(tests)
                .dst_access_mask(attachment_access)
                .old_layout(L::TRANSFER_SRC_OPTIMAL)
                .new_layout(L::DEPTH_ATTACHMENT_OPTIMAL)
        }
    };
    let before_copy = [depth_barrier(true)];
    let copy_read_before = [vk::MemoryBarrier2::default()
        .src_stage_mask(S::COMPUTE_SHADER)
        .src_access_mask(A::SHADER_STORAGE_READ)
        .dst_stage_mask(S::COPY)
        .dst_access_mask(A::TRANSFER_WRITE)];
    let after_copy = [depth_barrier(false)];
    let copy_written = [vk::MemoryBarrier2::default()
        .src_stage_mask(S::COPY)
        .src_access_mask(A::TRANSFER_WRITE)
        .dst_stage_mask(S::COMPUTE_SHADER)
        .dst_access_mask(A::SHADER_STORAGE_READ)];
    // The whole image's `aspect` into a buffer from byte `offset` on.
    let whole_image = |aspect, offset| {
        vk::BufferImageCopy::default()
            .buffer_offset(offset)
            .image_subresource(
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(aspect)
                    .layer_count(1),
            )
            .image_extent(vk::Extent3D {
                width: extent.width,
                height: extent.height,
                depth: 1,
            })
    };
    let depth_copy_region = whole_image(vk::ImageAspectFlags::DEPTH, 0);
    // Before the rendering resumes: the colours drawn so far are loaded again, and the culled
    // draw reads the indices and the command the passes wrote.
    let before_resume = [
        vk::MemoryBarrier2::default()
            .src_stage_mask(S::COLOR_ATTACHMENT_OUTPUT)
            .src_access_mask(A::COLOR_ATTACHMENT_WRITE)
            .dst_stage_mask(S::COLOR_ATTACHMENT_OUTPUT)
            .dst_access_mask(A::COLOR_ATTACHMENT_READ | A::COLOR_ATTACHMENT_WRITE),
        vk::MemoryBarrier2::default()
            .src_stage_mask(S::COMPUTE_SHADER)
            .src_access_mask(A::SHADER_STORAGE_WRITE)
            .dst_stage_mask(S::DRAW_INDIRECT | S::INDEX_INPUT)
            .dst_access_mask(A::INDIRECT_COMMAND_READ | A::INDEX_READ),
    ];
    let pass_to_pass = [vk::MemoryBarrier2::default()
        .src_stage_mask(S::COMPUTE_SHADER)
        .src_access_mask(A::SHADER_STORAGE_WRITE)
        .dst_stage_mask(S::COMPUTE_SHADER)
        .dst_access_mask(A::SHADER_STORAGE_READ)];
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
        for draw in draws {
            if let Some(culled) = &draw.culled {
                d.cmd_end_rendering(cb);
                if let Some((copy, _)) = depth_copy {
                    d.cmd_pipeline_barrier2(
                        cb,
                        &vk::DependencyInfo::default()
                            .memory_barriers(&copy_read_before)
                            .image_memory_barriers(&before_copy),
                    );
                    d.cmd_copy_image_to_buffer(
                        cb,
                        depth.raw,
                        L::TRANSFER_SRC_OPTIMAL,
                        copy.raw,
                        &[depth_copy_region],
                    );
                    d.cmd_pipeline_barrier2(
                        cb,
                        &vk::DependencyInfo::default()
                            .memory_barriers(&copy_written)
                            .image_memory_barriers(&after_copy),
                    );
                }
                for (i, pass) in culled.passes.iter().enumerate() {
                    if i > 0 {
                        d.cmd_pipeline_barrier2(
                            cb,
                            &vk::DependencyInfo::default().memory_barriers(&pass_to_pass),
                        );
                    }
                    record_dispatch(d, cb, pass);
                }
                d.cmd_pipeline_barrier2(
                    cb,
                    &vk::DependencyInfo::default().memory_barriers(&before_resume),
                );
                d.cmd_begin_rendering(cb, &resumed);
                d.cmd_set_viewport(cb, 0, &[viewport]);
                d.cmd_set_scissor(cb, 0, &[area]);
            }
            d.cmd_bind_pipeline(cb, vk::PipelineBindPoint::GRAPHICS, draw.pipeline.raw);
            d.cmd_bind_descriptor_sets(
                cb,
                vk::PipelineBindPoint::GRAPHICS,
                draw.pipeline.layout.raw,
                0,
                &raw_sets(draw.sets),
                &[],
            );
            d.cmd_bind_vertex_buffers(cb, 0, &[draw.vertices.raw], &[0]);
            match &draw.culled {
                Some(culled) => {
                    d.cmd_bind_index_buffer(cb, culled.indices.raw, 0, vk::IndexType::UINT32);
                    let stride = std::mem::size_of::<vk::DrawIndexedIndirectCommand>() as u32;
                    d.cmd_draw_indexed_indirect(cb, culled.command.raw, 0, 1, stride);
                }
                None => {
                    d.cmd_bind_index_buffer(cb, draw.indices.raw, 0, vk::IndexType::UINT32);
                    d.cmd_draw_indexed(cb, draw.index_count, 1, 0, 0, 0);
                }
            }
        }
        d.cmd_end_rendering(cb);
        d.cmd_pipeline_barrier2(
            cb,
            &vk::DependencyInfo::default().image_memory_barriers(&to_transfer),
        );
        for (color, &(offset, _)) in colors.iter().zip(ranges) {
            let copy = whole_image(vk::ImageAspectFlags::COLOR, offset as u64);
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
