//! A frame as data: a list of [`Step`]s — compute dispatches, draws, copies of the depth — that
//! [`CommandRecorder::record`] records into one command buffer.
//!
//! Each step says what it reads and writes (buffers with an [`Access`], the attachments a draw
//! renders into, the surface images it reads); the recorder derives every barrier and layout
//! transition from those accesses, as kajiya's `barrier.rs` derives them from access types: a
//! barrier only where a step must see what an earlier one wrote, or must not overwrite what an
//! earlier one still reads. Consecutive draws into the same attachments share one dynamic
//! rendering; a non-draw step between draws ends it, and the next draw resumes it (its
//! attachments loaded, not cleared). The recorder knows no pass by name: which steps a frame has,
//! and in which order, is the renderer's business.

use std::collections::HashMap;

use ash::vk;
use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};

use super::error::GpuError;
use super::pipeline::{DescriptorSet, Pipeline};
use super::resources::{Buffer, Image, subresource_range};
use super::targets::{Attachments, OffscreenTargets};

/// One piece of a frame's work.
pub enum Step<'a> {
    Dispatch(Dispatch<'a>),
    Draw(Draw<'a>),
    /// The depth drawn so far, copied into the buffer (one f32 per pixel, row after row) for
    /// later steps to read; the targets must have been made with `depth_copyable`.
    CopyDepth(&'a Buffer),
}

/// How a step's shader uses a storage buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    Read,
    Write,
}

/// A compute dispatch.
pub struct Dispatch<'a> {
    pub pipeline: &'a Pipeline,
    /// Bound at sets 0, 1, …
    pub sets: Vec<&'a DescriptorSet>,
    /// The push constants (as many bytes as the pipeline's layout has).
    pub push_constants: Vec<u8>,
    /// Workgroups along x.
    pub groups: u32,
    /// The storage buffers its shader reads and writes through `sets`.
    pub buffers: Vec<(&'a Buffer, Access)>,
    /// Whether its shader reads the surface images (as storage images, through `sets`).
    pub reads_surfaces: bool,
}

/// Where a draw's vertices come from.
pub enum Indices<'a> {
    /// The first `count` indices of `buffer`.
    Buffer { buffer: &'a Buffer, count: u32 },
    /// The indices of `buffer`, as many as `command` says: a `VkDrawIndexedIndirectCommand`
    /// that an earlier step wrote.
    Indirect {
        buffer: &'a Buffer,
        command: &'a Buffer,
    },
    /// No index buffer: vertices 0 … `vertex_count` − 1, and no vertex buffer either (the
    /// vertex shader makes them from `gl_VertexIndex`).
    Generated { vertex_count: u32 },
}

/// A draw of triangles with one pipeline.
pub struct Draw<'a> {
    pub pipeline: &'a Pipeline,
    /// Bound at sets 0, 1, …
    pub sets: Vec<&'a DescriptorSet>,
    /// What it renders into (with the frame's depth attachment).
    pub into: Attachments,
    /// The vertex buffer (binding 0); none with [`Indices::Generated`].
    pub vertices: Option<&'a Buffer>,
    pub indices: Indices<'a>,
    /// Whether its fragment shader reads the surface images (as storage images, through `sets`).
    pub reads_surfaces: bool,
    /// The push constants (as many bytes as the pipeline's layout has).
    pub push_constants: Vec<u8>,
    /// The only pixels it may change (the scissor: x, y, width, height); `None`: all of them.
    pub area: Option<[u32; 4]>,
}

/// A pipeline stage and the memory accesses it makes.
#[derive(Clone, Copy, Default)]
struct Use {
    stage: S,
    access: A,
}

impl Use {
    const fn new(stage: S, access: A) -> Use {
        Use { stage, access }
    }
}

const COMPUTE_READ: Use = Use::new(S::COMPUTE_SHADER, A::SHADER_STORAGE_READ);
const COMPUTE_WRITE: Use = Use::new(S::COMPUTE_SHADER, A::SHADER_STORAGE_WRITE);
const VERTEX_INPUT: Use = Use::new(S::VERTEX_ATTRIBUTE_INPUT, A::VERTEX_ATTRIBUTE_READ);
const INDEX_INPUT: Use = Use::new(S::INDEX_INPUT, A::INDEX_READ);
const INDIRECT_INPUT: Use = Use::new(S::DRAW_INDIRECT, A::INDIRECT_COMMAND_READ);
const COPY_READ: Use = Use::new(S::COPY, A::TRANSFER_READ);
const COPY_WRITE: Use = Use::new(S::COPY, A::TRANSFER_WRITE);
const COLOR_ATTACHMENT: Use = Use::new(
    S::COLOR_ATTACHMENT_OUTPUT,
    A::from_raw(A::COLOR_ATTACHMENT_READ.as_raw() | A::COLOR_ATTACHMENT_WRITE.as_raw()),
);
const DEPTH_ATTACHMENT: Use = Use::new(
    S::from_raw(S::EARLY_FRAGMENT_TESTS.as_raw() | S::LATE_FRAGMENT_TESTS.as_raw()),
    A::from_raw(
        A::DEPTH_STENCIL_ATTACHMENT_READ.as_raw() | A::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw(),
    ),
);

/// What the steps so far did to a buffer.
#[derive(Default)]
struct BufferState {
    /// The last write, if a step wrote it.
    write: Option<Use>,
    /// The stages that read it since (a later write must wait for them).
    read_stages: S,
    /// The stages and accesses that a barrier has made the last write visible to.
    visible: Use,
}

/// What the steps so far did to an image.
struct ImageState {
    layout: L,
    /// The last use, and whether it wrote.
    last: Use,
    written: bool,
    /// Whether a rendering has used it (a later one loads it instead of clearing it).
    rendered: bool,
}

impl Default for ImageState {
    fn default() -> ImageState {
        ImageState {
            layout: L::UNDEFINED,
            last: Use::default(),
            written: false,
            rendered: false,
        }
    }
}

/// One of the targets' images.
#[derive(Clone, Copy)]
enum ImageRef {
    Color(usize),
    Multisampled(usize),
    Surface(usize),
    Depth,
}

/// The barriers that must come before the next command.
#[derive(Default)]
struct Barriers {
    memory: Option<(Use, Use)>,
    images: Vec<vk::ImageMemoryBarrier2<'static>>,
}

impl Barriers {
    fn memory(&mut self, src: Use, dst: Use) {
        let (s, d) = self.memory.get_or_insert((Use::default(), Use::default()));
        s.stage |= src.stage;
        s.access |= src.access;
        d.stage |= dst.stage;
        d.access |= dst.access;
    }
}

/// The state of a recording: what each buffer and image went through.
struct Recording<'t> {
    targets: &'t OffscreenTargets,
    buffers: HashMap<vk::Buffer, BufferState>,
    colors: Vec<ImageState>,
    multisampled: Vec<ImageState>,
    surfaces: Vec<ImageState>,
    depth: ImageState,
    pending: Barriers,
}

impl<'t> Recording<'t> {
    fn new(targets: &'t OffscreenTargets) -> Recording<'t> {
        let states = |n: usize| (0..n).map(|_| ImageState::default()).collect();
        Recording {
            targets,
            buffers: HashMap::new(),
            colors: states(targets.colors.len()),
            multisampled: states(targets.multisampled.len()),
            surfaces: states(targets.surfaces.len()),
            depth: ImageState::default(),
            pending: Barriers::default(),
        }
    }

    /// A step's use of `buffer`: the barrier it needs after what earlier steps did.
    fn use_buffer(&mut self, buffer: &Buffer, used: Use, writes: bool) {
        let state = self.buffers.entry(buffer.raw).or_default();
        if writes {
            // After the last write and every read since: no write overtakes them.
            let mut src = state.write.unwrap_or_default();
            src.stage |= state.read_stages;
            if !src.stage.is_empty() {
                self.pending.memory(src, used);
            }
            *state = BufferState {
                write: Some(used),
                ..BufferState::default()
            };
        } else {
            if let Some(write) = state.write {
                let seen = state.visible.stage.contains(used.stage)
                    && state.visible.access.contains(used.access);
                if !seen {
                    self.pending.memory(write, used);
                    state.visible.stage |= used.stage;
                    state.visible.access |= used.access;
                }
            }
            state.read_stages |= used.stage;
        }
    }

    fn image(&self, which: ImageRef) -> &'t Image {
        let t = self.targets;
        match which {
            ImageRef::Color(i) => &t.colors[i],
            ImageRef::Multisampled(i) => &t.multisampled[i],
            ImageRef::Surface(i) => &t.surfaces[i],
            ImageRef::Depth => &t.depth,
        }
    }

    fn state(&mut self, which: ImageRef) -> &mut ImageState {
        match which {
            ImageRef::Color(i) => &mut self.colors[i],
            ImageRef::Multisampled(i) => &mut self.multisampled[i],
            ImageRef::Surface(i) => &mut self.surfaces[i],
            ImageRef::Depth => &mut self.depth,
        }
    }

    /// A step's use of an image in `layout`: the transition or barrier it needs.
    fn use_image(&mut self, which: ImageRef, layout: L, used: Use, writes: bool) {
        let image = self.image(which);
        let state = self.state(which);
        let needed = state.layout != layout || state.written || writes;
        let first = state.layout == L::UNDEFINED;
        let src = Use {
            stage: state.last.stage,
            access: if state.written {
                state.last.access
            } else {
                A::NONE
            },
        };
        let old_layout = state.layout;
        state.layout = layout;
        state.last = used;
        state.written = writes;
        if !needed {
            return;
        }
        let aspect = if matches!(which, ImageRef::Depth) {
            vk::ImageAspectFlags::DEPTH
        } else {
            vk::ImageAspectFlags::COLOR
        };
        self.pending.images.push(
            vk::ImageMemoryBarrier2::default()
                .src_stage_mask(if first { S::NONE } else { src.stage })
                .src_access_mask(src.access)
                .dst_stage_mask(used.stage)
                .dst_access_mask(used.access)
                .old_layout(old_layout)
                .new_layout(layout)
                .image(image.raw)
                .subresource_range(subresource_range(aspect)),
        );
    }

    /// A use of every surface image by a shader that reads them.
    fn read_surfaces(&mut self, stage: S) {
        for i in 0..self.surfaces.len() {
            let read = Use::new(stage, A::SHADER_STORAGE_READ);
            self.use_image(ImageRef::Surface(i), L::GENERAL, read, false);
        }
    }

    /// Records the barriers gathered so far.
    ///
    /// # Safety
    /// `cb` must be recording outside a rendering.
    unsafe fn flush(&mut self, d: &ash::Device, cb: vk::CommandBuffer) {
        let pending = std::mem::take(&mut self.pending);
        let memory: Vec<_> = pending
            .memory
            .iter()
            .map(|(src, dst)| {
                vk::MemoryBarrier2::default()
                    .src_stage_mask(src.stage)
                    .src_access_mask(src.access)
                    .dst_stage_mask(dst.stage)
                    .dst_access_mask(dst.access)
            })
            .collect();
        if memory.is_empty() && pending.images.is_empty() {
            return;
        }
        let info = vk::DependencyInfo::default()
            .memory_barriers(&memory)
            .image_memory_barriers(&pending.images);
        // SAFETY: guaranteed by the caller.
        unsafe { d.cmd_pipeline_barrier2(cb, &info) };
    }

    /// The images a rendering into `into` uses, and their states' uses.
    fn attach(&mut self, into: Attachments) {
        match into {
            Attachments::Colors => {
                for i in 0..self.colors.len() {
                    let layout = L::COLOR_ATTACHMENT_OPTIMAL;
                    self.use_image(ImageRef::Color(i), layout, COLOR_ATTACHMENT, true);
                    if i < self.multisampled.len() {
                        let which = ImageRef::Multisampled(i);
                        self.use_image(which, layout, COLOR_ATTACHMENT, true);
                    }
                }
            }
            Attachments::Surfaces => {
                for i in 0..self.surfaces.len() {
                    let layout = L::COLOR_ATTACHMENT_OPTIMAL;
                    self.use_image(ImageRef::Surface(i), layout, COLOR_ATTACHMENT, true);
                }
            }
        }
        self.use_image(
            ImageRef::Depth,
            L::DEPTH_ATTACHMENT_OPTIMAL,
            DEPTH_ATTACHMENT,
            true,
        );
    }

    /// Begins a dynamic rendering into `into`: each attachment cleared the first time a
    /// rendering uses it, loaded after that; everything stored.
    ///
    /// # Safety
    /// `cb` must be recording outside a rendering, the attachments in their layouts.
    unsafe fn begin_rendering(
        &mut self,
        d: &ash::Device,
        cb: vk::CommandBuffer,
        into: Attachments,
    ) {
        let t = self.targets;
        let load = |state: &mut ImageState| {
            let op = if state.rendered {
                vk::AttachmentLoadOp::LOAD
            } else {
                vk::AttachmentLoadOp::CLEAR
            };
            state.rendered = true;
            op
        };
        let color_value = |clear: &[f32; 4]| vk::ClearValue {
            color: vk::ClearColorValue { float32: *clear },
        };
        let colors: Vec<vk::RenderingAttachmentInfo> = match into {
            Attachments::Colors => (0..t.colors.len())
                .map(|i| {
                    let attachment = vk::RenderingAttachmentInfo::default()
                        .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
                        .store_op(vk::AttachmentStoreOp::STORE)
                        .clear_value(color_value(&t.clears[i]));
                    match t.multisampled.get(i) {
                        // Multisampling: draw into the multisampled image, average it into the
                        // read-back one.
                        Some(ms) => {
                            let op = load(&mut self.multisampled[i]);
                            self.colors[i].rendered = true;
                            attachment
                                .load_op(op)
                                .image_view(ms.view)
                                .resolve_mode(vk::ResolveModeFlags::AVERAGE)
                                .resolve_image_view(t.colors[i].view)
                                .resolve_image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
                        }
                        None => attachment
                            .load_op(load(&mut self.colors[i]))
                            .image_view(t.colors[i].view),
                    }
                })
                .collect(),
            Attachments::Surfaces => (0..t.surfaces.len())
                .map(|i| {
                    let op = match (load(&mut self.surfaces[i]), t.surface_clears[i]) {
                        (vk::AttachmentLoadOp::CLEAR, None) => vk::AttachmentLoadOp::DONT_CARE,
                        (op, _) => op,
                    };
                    vk::RenderingAttachmentInfo::default()
                        .image_view(t.surfaces[i].view)
                        .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
                        .load_op(op)
                        .store_op(vk::AttachmentStoreOp::STORE)
                        .clear_value(color_value(&t.surface_clears[i].unwrap_or_default()))
                })
                .collect(),
        };
        let depth = vk::RenderingAttachmentInfo::default()
            .image_view(t.depth.view)
            .image_layout(L::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(load(&mut self.depth))
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue {
                // Reversed-Z: the far plane is 0.
                depth_stencil: vk::ClearDepthStencilValue {
                    depth: 0.0,
                    stencil: 0,
                },
            });
        let extent = t.depth.extent;
        let area = vk::Rect2D {
            offset: vk::Offset2D { x: 0, y: 0 },
            extent,
        };
        let rendering = vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .color_attachments(&colors)
            .depth_attachment(&depth);
        let viewport = vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: extent.width as f32,
            height: extent.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        // SAFETY: guaranteed by the caller.
        unsafe {
            d.cmd_begin_rendering(cb, &rendering);
            d.cmd_set_viewport(cb, 0, &[viewport]);
            d.cmd_set_scissor(cb, 0, &[area]);
        }
    }
}

fn raw_sets(sets: &[&DescriptorSet]) -> Vec<vk::DescriptorSet> {
    sets.iter().map(|s| s.raw).collect()
}

/// Checks what the recorder cannot: push constants of the layout's size, surfaces and a depth
/// copy only where the targets have them, no draw reading the surfaces it renders into.
pub(super) fn check(targets: &OffscreenTargets, steps: &[Step]) -> Result<(), GpuError> {
    let invalid = |what: String| Err(GpuError::Invalid(what));
    let no_surfaces = targets.surfaces.is_empty();
    for step in steps {
        match step {
            Step::Dispatch(dispatch) => {
                let expected = dispatch.pipeline.layout.push_constant_bytes as usize;
                if dispatch.push_constants.len() != expected {
                    return invalid(format!(
                        "a dispatch pushes {} bytes of constants to a layout of {expected}",
                        dispatch.push_constants.len()
                    ));
                }
                if dispatch.reads_surfaces && no_surfaces {
                    return invalid("a dispatch reads surfaces a frame does not have".into());
                }
            }
            Step::Draw(draw) => {
                let surfaces = draw.into == Attachments::Surfaces;
                if (surfaces || draw.reads_surfaces) && no_surfaces {
                    return invalid("a draw uses surfaces a frame does not have".into());
                }
                if surfaces && draw.reads_surfaces {
                    return invalid("a draw reads the surfaces it renders into".into());
                }
                let expected = draw.pipeline.layout.push_constant_bytes as usize;
                if draw.push_constants.len() != expected {
                    return invalid(format!(
                        "a draw pushes {} bytes of constants to a layout of {expected}",
                        draw.push_constants.len()
                    ));
                }
                let generated = matches!(draw.indices, Indices::Generated { .. });
                if generated != draw.vertices.is_none() {
                    return invalid("a draw's vertices and indices do not match".into());
                }
            }
            Step::CopyDepth(buffer) => {
                if !targets.depth_copyable {
                    return invalid("a depth copy in a frame whose depth cannot be copied".into());
                }
                if buffer.bytes().len() < targets.depth_copy_bytes() {
                    return invalid("a depth copy into a buffer too small for it".into());
                }
            }
        }
    }
    Ok(())
}

/// Records `steps` into `targets`, then the readback (see
/// [`CommandRecorder::record`](super::CommandRecorder::record)).
///
/// # Safety
/// `cb` must be recording outside a rendering, and every handle must stay alive until the
/// submission completes; `steps` passed [`check`].
pub(super) unsafe fn record_checked(
    d: &ash::Device,
    cb: vk::CommandBuffer,
    targets: &OffscreenTargets,
    steps: &[Step],
) {
    let mut recording = Recording::new(targets);
    // SAFETY: guaranteed by the caller.
    unsafe { record_steps(d, cb, &mut recording, steps) };
}

/// Records `steps`, then the readback.
///
/// # Safety
/// As [`record_checked`].
unsafe fn record_steps(
    d: &ash::Device,
    cb: vk::CommandBuffer,
    recording: &mut Recording,
    steps: &[Step],
) {
    let mut rest = steps;
    while let Some(step) = rest.first() {
        match step {
            Step::Dispatch(dispatch) => {
                for &(buffer, access) in &dispatch.buffers {
                    let (used, writes) = match access {
                        Access::Read => (COMPUTE_READ, false),
                        Access::Write => (COMPUTE_WRITE, true),
                    };
                    recording.use_buffer(buffer, used, writes);
                }
                if dispatch.reads_surfaces {
                    recording.read_surfaces(S::COMPUTE_SHADER);
                }
                // SAFETY: guaranteed by the caller.
                unsafe {
                    recording.flush(d, cb);
                    record_dispatch(d, cb, dispatch);
                }
                rest = &rest[1..];
            }
            Step::CopyDepth(buffer) => {
                recording.use_image(ImageRef::Depth, L::TRANSFER_SRC_OPTIMAL, COPY_READ, false);
                recording.use_buffer(buffer, COPY_WRITE, true);
                let t = recording.targets;
                let region = whole_image(t, vk::ImageAspectFlags::DEPTH, 0);
                // SAFETY: guaranteed by the caller.
                unsafe {
                    recording.flush(d, cb);
                    let layout = L::TRANSFER_SRC_OPTIMAL;
                    d.cmd_copy_image_to_buffer(cb, t.depth.raw, layout, buffer.raw, &[region]);
                }
                rest = &rest[1..];
            }
            Step::Draw(first) => {
                // The draws into the same attachments that follow: one rendering, after the
                // barriers all of them need.
                let run = rest
                    .iter()
                    .take_while(|s| matches!(s, Step::Draw(draw) if draw.into == first.into))
                    .count();
                let draws = rest[..run].iter().filter_map(|step| match step {
                    Step::Draw(draw) => Some(draw),
                    _ => None,
                });
                for draw in draws.clone() {
                    use_draw_inputs(recording, draw);
                }
                recording.attach(first.into);
                // SAFETY: guaranteed by the caller.
                unsafe {
                    recording.flush(d, cb);
                    recording.begin_rendering(d, cb, first.into);
                    for draw in draws {
                        record_draw(d, cb, draw, recording.targets.depth.extent);
                    }
                    d.cmd_end_rendering(cb);
                }
                rest = &rest[run..];
            }
        }
    }
    // SAFETY: guaranteed by the caller.
    unsafe { record_readback(d, cb, recording) };
}

/// A draw's uses of its vertices, indices and surfaces.
fn use_draw_inputs(recording: &mut Recording, draw: &Draw) {
    if let Some(vertices) = draw.vertices {
        recording.use_buffer(vertices, VERTEX_INPUT, false);
    }
    match draw.indices {
        Indices::Buffer { buffer, .. } => recording.use_buffer(buffer, INDEX_INPUT, false),
        Indices::Indirect { buffer, command } => {
            recording.use_buffer(buffer, INDEX_INPUT, false);
            recording.use_buffer(command, INDIRECT_INPUT, false);
        }
        Indices::Generated { .. } => {}
    }
    if draw.reads_surfaces {
        recording.read_surfaces(S::FRAGMENT_SHADER);
    }
}

/// Records one dispatch.
///
/// # Safety
/// As [`record_steps`]; the push constants' size must match the pipeline's layout.
unsafe fn record_dispatch(d: &ash::Device, cb: vk::CommandBuffer, dispatch: &Dispatch) {
    let layout = dispatch.pipeline.layout.raw;
    let compute = vk::PipelineBindPoint::COMPUTE;
    // SAFETY: guaranteed by the caller.
    unsafe {
        d.cmd_bind_pipeline(cb, compute, dispatch.pipeline.raw);
        d.cmd_bind_descriptor_sets(cb, compute, layout, 0, &raw_sets(&dispatch.sets), &[]);
        if !dispatch.push_constants.is_empty() {
            let stages = dispatch.pipeline.layout.push_stages;
            d.cmd_push_constants(cb, layout, stages, 0, &dispatch.push_constants);
        }
        d.cmd_dispatch(cb, dispatch.groups, 1, 1);
    }
}

/// Records one draw inside a rendering.
///
/// # Safety
/// As [`record_steps`], inside a rendering into the draw's attachments.
unsafe fn record_draw(d: &ash::Device, cb: vk::CommandBuffer, draw: &Draw, extent: vk::Extent2D) {
    let graphics = vk::PipelineBindPoint::GRAPHICS;
    let layout = draw.pipeline.layout.raw;
    let scissor = match draw.area {
        Some([x, y, width, height]) => vk::Rect2D {
            offset: vk::Offset2D {
                x: x.min(extent.width) as i32,
                y: y.min(extent.height) as i32,
            },
            extent: vk::Extent2D {
                width: width.min(extent.width - x.min(extent.width)),
                height: height.min(extent.height - y.min(extent.height)),
            },
        },
        None => vk::Rect2D {
            offset: vk::Offset2D { x: 0, y: 0 },
            extent,
        },
    };
    // SAFETY: guaranteed by the caller.
    unsafe {
        d.cmd_set_scissor(cb, 0, &[scissor]);
        d.cmd_bind_pipeline(cb, graphics, draw.pipeline.raw);
        d.cmd_bind_descriptor_sets(cb, graphics, layout, 0, &raw_sets(&draw.sets), &[]);
        if !draw.push_constants.is_empty() {
            let stages = draw.pipeline.layout.push_stages;
            d.cmd_push_constants(cb, layout, stages, 0, &draw.push_constants);
        }
        if let Some(vertices) = draw.vertices {
            d.cmd_bind_vertex_buffers(cb, 0, &[vertices.raw], &[0]);
        }
        match draw.indices {
            Indices::Buffer { buffer, count } => {
                d.cmd_bind_index_buffer(cb, buffer.raw, 0, vk::IndexType::UINT32);
                d.cmd_draw_indexed(cb, count, 1, 0, 0, 0);
            }
            Indices::Indirect { buffer, command } => {
                d.cmd_bind_index_buffer(cb, buffer.raw, 0, vk::IndexType::UINT32);
                let stride = std::mem::size_of::<vk::DrawIndexedIndirectCommand>() as u32;
                d.cmd_draw_indexed_indirect(cb, command.raw, 0, 1, stride);
            }
            Indices::Generated { vertex_count } => d.cmd_draw(cb, vertex_count, 1, 0, 0),
        }
    }
}

/// The whole image's `aspect` into a buffer from byte `offset` on.
fn whole_image(
    targets: &OffscreenTargets,
    aspect: vk::ImageAspectFlags,
    offset: u64,
) -> vk::BufferImageCopy {
    let extent = targets.depth.extent;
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
}

/// Records the copy of every colour attachment into the readback buffer, made visible to the
/// host; colours no draw rendered into are cleared first (an empty rendering).
///
/// # Safety
/// As [`record_steps`].
unsafe fn record_readback(d: &ash::Device, cb: vk::CommandBuffer, recording: &mut Recording) {
    let t = recording.targets;
    if !recording.colors.iter().all(|c| c.rendered) {
        recording.attach(Attachments::Colors);
        // SAFETY: guaranteed by the caller.
        unsafe {
            recording.flush(d, cb);
            recording.begin_rendering(d, cb, Attachments::Colors);
            d.cmd_end_rendering(cb);
        }
    }
    for i in 0..t.colors.len() {
        recording.use_image(
            ImageRef::Color(i),
            L::TRANSFER_SRC_OPTIMAL,
            COPY_READ,
            false,
        );
    }
    recording.use_buffer(&t.readback, COPY_WRITE, true);
    // SAFETY: guaranteed by the caller.
    unsafe {
        recording.flush(d, cb);
        for (color, &(offset, _)) in t.colors.iter().zip(&t.ranges) {
            let copy = whole_image(t, vk::ImageAspectFlags::COLOR, offset as u64);
            let layout = L::TRANSFER_SRC_OPTIMAL;
            d.cmd_copy_image_to_buffer(cb, color.raw, layout, t.readback.raw, &[copy]);
        }
        let to_host = [vk::BufferMemoryBarrier2::default()
            .src_stage_mask(S::COPY)
            .src_access_mask(A::TRANSFER_WRITE)
            .dst_stage_mask(S::HOST)
            .dst_access_mask(A::HOST_READ)
            .buffer(t.readback.raw)
            .size(vk::WHOLE_SIZE)];
        let info = vk::DependencyInfo::default().buffer_memory_barriers(&to_host);
        d.cmd_pipeline_barrier2(cb, &info);
    }
}
