//! One offscreen frame on the GPU: its attachments (colour, multisampled colour, depth) and the
//! buffer they are read back through, and the recording of a frame into them: compute passes,
//! a barrier, one dynamic-rendering pass of indexed draws, the copy into the readback buffer.

use std::sync::Arc;

use ash::vk;

use super::commands::CommandRecorder;
use super::device::Device;
use super::error::GpuError;
use super::pipeline::{DescriptorSet, Pipeline};
use super::resources::{Buffer, DEPTH_FORMAT, Format, Image, subresource_range};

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
        pixels * (colors + super::resources::DEPTH_BYTES as u64 * samples)
    }
}

/// The attachments of an offscreen frame and its readback buffer.
pub struct OffscreenTargets {
    /// The single-sampled colour attachments that are read back.
    colors: Vec<Image>,
    /// With multisampling: the multisampled attachments that resolve into `colors`.
    multisampled: Vec<Image>,
    depth: Image,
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
        let depth_usage = vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT;
        let depth =
            Image::new_multisampled(device, DEPTH_FORMAT, width, height, depth_usage, samples)?;
        let pixels = width as usize * height as usize;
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
        let layout = dispatch.pipeline.layout.raw;
        // SAFETY: guaranteed by the caller; the push constants' size was checked.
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

/// Records: attachments into their layouts, one dynamic-rendering pass with `draws`, then the
/// copy of every colour attachment into the readback buffer, made visible to the host.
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
        for draw in draws {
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
            d.cmd_bind_index_buffer(cb, draw.indices.raw, 0, vk::IndexType::UINT32);
            d.cmd_draw_indexed(cb, draw.index_count, 1, 0, 0, 0);
        }
        d.cmd_end_rendering(cb);
        d.cmd_pipeline_barrier2(
            cb,
            &vk::DependencyInfo::default().image_memory_barriers(&to_transfer),
        );
        for (color, &(offset, _)) in colors.iter().zip(ranges) {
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
