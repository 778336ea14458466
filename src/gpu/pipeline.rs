//! Shader modules, descriptor layouts and graphics pipelines (dynamic rendering, no render pass).

use std::io::Cursor;
use std::sync::Arc;

use ash::vk;

use super::device::Device;
use super::error::{GpuError, VkResultExt};
use super::resources::Buffer;
use super::resources::{DEPTH_FORMAT, Format};
use super::shaders::CompiledShader;
use super::targets::OffscreenTargets;

/// A `VkShaderModule`.
pub struct ShaderModule {
    pub(crate) raw: vk::ShaderModule,
    device: Arc<Device>,
}

impl ShaderModule {
    pub fn new(device: &Arc<Device>, shader: &CompiledShader) -> Result<ShaderModule, GpuError> {
        // `include_bytes!` is not 4-byte aligned: read_spv copies into u32 words.
        let words = ash::util::read_spv(&mut Cursor::new(shader.spirv()))
            .map_err(|e| GpuError::BadSpirv(shader.name, e.to_string()))?;
        let info = vk::ShaderModuleCreateInfo::default().code(&words);
        // SAFETY: `words` is SPIR-V validated by naga at build time.
        let raw =
            unsafe { device.raw.create_shader_module(&info, None) }.vk("vkCreateShaderModule")?;
        Ok(ShaderModule {
            raw,
            device: device.clone(),
        })
    }
}

impl Drop for ShaderModule {
    fn drop(&mut self) {
        // SAFETY: pipelines made from the module do not need it any more.
        unsafe { self.device.raw.destroy_shader_module(self.raw, None) };
    }
}

/// A `VkDescriptorSetLayout`: `count` descriptors of one kind at bindings 0..count, visible to
/// every stage.
pub struct DescriptorSetLayout {
    pub(crate) raw: vk::DescriptorSetLayout,
    kind: vk::DescriptorType,
    count: u32,
    device: Arc<Device>,
}

impl DescriptorSetLayout {
    /// Uniform buffers at bindings 0..count.
    pub fn uniform_buffers(
        device: &Arc<Device>,
        count: u32,
    ) -> Result<DescriptorSetLayout, GpuError> {
        DescriptorSetLayout::of(device, count, vk::DescriptorType::UNIFORM_BUFFER)
    }

    /// Storage buffers at bindings 0..count.
    pub fn storage_buffers(
        device: &Arc<Device>,
        count: u32,
    ) -> Result<DescriptorSetLayout, GpuError> {
        DescriptorSetLayout::of(device, count, vk::DescriptorType::STORAGE_BUFFER)
    }

    /// Storage images at bindings 0..count: a frame's surfaces, read by a later step.
    pub fn storage_images(
        device: &Arc<Device>,
        count: u32,
    ) -> Result<DescriptorSetLayout, GpuError> {
        DescriptorSetLayout::of(device, count, vk::DescriptorType::STORAGE_IMAGE)
    }

    fn of(
        device: &Arc<Device>,
        count: u32,
        kind: vk::DescriptorType,
    ) -> Result<DescriptorSetLayout, GpuError> {
        let stages = vk::ShaderStageFlags::VERTEX
            | vk::ShaderStageFlags::FRAGMENT
            | vk::ShaderStageFlags::COMPUTE;
        let bindings: Vec<_> = (0..count)
            .map(|binding| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(binding)
                    .descriptor_type(kind)
                    .descriptor_count(1)
                    .stage_flags(stages)
            })
            .collect();
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY: valid device and create info.
        let raw = unsafe { device.raw.create_descriptor_set_layout(&info, None) }
            .vk("vkCreateDescriptorSetLayout")?;
        Ok(DescriptorSetLayout {
            raw,
            kind,
            count,
            device: device.clone(),
        })
    }
}

impl Drop for DescriptorSetLayout {
    fn drop(&mut self) {
        // SAFETY: pipeline layouts and pools that used it hold no reference to it after creation.
        unsafe {
            self.device
                .raw
                .destroy_descriptor_set_layout(self.raw, None)
        };
    }
}

/// A `VkPipelineLayout`: its sets, and `push_constant_bytes` of push constants (0: none) for
/// compute shaders or for a draw's vertex and fragment shaders.
pub struct PipelineLayout {
    pub(crate) raw: vk::PipelineLayout,
    pub(crate) push_constant_bytes: u32,
    pub(crate) push_stages: vk::ShaderStageFlags,
    device: Arc<Device>,
}

impl PipelineLayout {
    /// A layout for compute pipelines.
    pub fn new(
        device: &Arc<Device>,
        sets: &[&DescriptorSetLayout],
        push_constant_bytes: u32,
    ) -> Result<Arc<PipelineLayout>, GpuError> {
        let stages = vk::ShaderStageFlags::COMPUTE;
        PipelineLayout::with_push_stages(device, sets, push_constant_bytes, stages)
    }

    /// A layout for graphics pipelines whose vertex and fragment shaders read
    /// `push_constant_bytes` of push constants.
    pub fn for_draws(
        device: &Arc<Device>,
        sets: &[&DescriptorSetLayout],
        push_constant_bytes: u32,
    ) -> Result<Arc<PipelineLayout>, GpuError> {
        let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        PipelineLayout::with_push_stages(device, sets, push_constant_bytes, stages)
    }

    fn with_push_stages(
        device: &Arc<Device>,
        sets: &[&DescriptorSetLayout],
        push_constant_bytes: u32,
        push_stages: vk::ShaderStageFlags,
    ) -> Result<Arc<PipelineLayout>, GpuError> {
        let raw_sets: Vec<_> = sets.iter().map(|s| s.raw).collect();
        let ranges = [vk::PushConstantRange::default()
            .stage_flags(push_stages)
            .size(push_constant_bytes)];
        let used = usize::from(push_constant_bytes > 0);
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&raw_sets)
            .push_constant_ranges(&ranges[..used]);
        // SAFETY: valid device and create info.
        let raw = unsafe { device.raw.create_pipeline_layout(&info, None) }
            .vk("vkCreatePipelineLayout")?;
        Ok(Arc::new(PipelineLayout {
            raw,
            push_constant_bytes,
            push_stages,
            device: device.clone(),
        }))
    }
}

impl Drop for PipelineLayout {
    fn drop(&mut self) {
        if self.device.is_hung() {
            return; // the GPU may still use it (see `Device::mark_hung`)
        }
        // SAFETY: no pending command buffer uses it.
        unsafe { self.device.raw.destroy_pipeline_layout(self.raw, None) };
    }
}

/// Which faces a draw leaves out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Cull {
    None,
    Back,
    Front,
}

/// Which winding of a triangle on screen makes it a front face.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FrontFace {
    CounterClockwise,
    Clockwise,
}

/// One vertex binding: `stride` bytes a vertex, with a vector of f32 at each (shader location,
/// byte offset, components: 3 or 4).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct VertexInput {
    pub stride: u32,
    pub attributes: Vec<(u32, u32, u32)>,
}

/// What a graphics pipeline draws into and how.
pub struct PipelineDesc<'a> {
    pub vertex: &'a CompiledShader,
    pub fragment: &'a CompiledShader,
    pub layout: &'a Arc<PipelineLayout>,
    /// One format per colour attachment (location 0, 1, …); depth is `D32_SFLOAT`.
    pub color_formats: &'a [Format],
    /// The vertex buffer's layout; `None` for a draw whose vertex shader makes its vertices
    /// from `gl_VertexIndex`.
    pub vertex_input: Option<&'a VertexInput>,
    /// Samples per pixel of the attachments (1, or a count the device supports).
    pub samples: u32,
    pub cull: Cull,
    pub front_face: FrontFace,
    /// Whether fragments are tested against the depth and write it (reversed-Z: GREATER
    /// passes); off, every fragment is drawn and the depth is left as it is.
    pub depth_test: bool,
}

/// A graphics `VkPipeline` for dynamic rendering (triangle lists, reversed-Z depth test GREATER,
/// no blending; viewport and scissor dynamic), or a compute one; with the layout it binds with.
pub struct Pipeline {
    pub(crate) raw: vk::Pipeline,
    pub(crate) layout: Arc<PipelineLayout>,
    device: Arc<Device>,
}

impl Pipeline {
    pub fn new_graphics(device: &Arc<Device>, desc: &PipelineDesc) -> Result<Pipeline, GpuError> {
        let vertex = ShaderModule::new(device, desc.vertex)?;
        let fragment = ShaderModule::new(device, desc.fragment)?;
        let stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(vertex.raw)
                .name(c"main"),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(fragment.raw)
                .name(c"main"),
        ];
        let bindings: Vec<_> = desc
            .vertex_input
            .iter()
            .map(|input| {
                vk::VertexInputBindingDescription::default()
                    .binding(0)
                    .stride(input.stride)
                    .input_rate(vk::VertexInputRate::VERTEX)
            })
            .collect();
        let attributes: Vec<_> = desc
            .vertex_input
            .iter()
            .flat_map(|input| &input.attributes)
            .map(|&(location, offset, components)| {
                vk::VertexInputAttributeDescription::default()
                    .location(location)
                    .binding(0)
                    .format(if components == 4 {
                        vk::Format::R32G32B32A32_SFLOAT
                    } else {
                        vk::Format::R32G32B32_SFLOAT
                    })
                    .offset(offset)
            })
            .collect();
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(&attributes);
        let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
            .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
        let viewport = vk::PipelineViewportStateCreateInfo::default()
            .viewport_count(1)
            .scissor_count(1);
        let rasterization = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(match desc.cull {
                Cull::None => vk::CullModeFlags::NONE,
                Cull::Back => vk::CullModeFlags::BACK,
                Cull::Front => vk::CullModeFlags::FRONT,
            })
            .front_face(match desc.front_face {
                FrontFace::CounterClockwise => vk::FrontFace::COUNTER_CLOCKWISE,
                FrontFace::Clockwise => vk::FrontFace::CLOCKWISE,
            })
            .line_width(1.0);
        let multisample = vk::PipelineMultisampleStateCreateInfo::default()
            .rasterization_samples(vk::SampleCountFlags::from_raw(desc.samples));
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(desc.depth_test)
            .depth_write_enable(desc.depth_test)
            .depth_compare_op(vk::CompareOp::GREATER);
        let blend_attachments: Vec<_> = desc
            .color_formats
            .iter()
            .map(|_| {
                vk::PipelineColorBlendAttachmentState::default()
                    .blend_enable(false)
                    .color_write_mask(vk::ColorComponentFlags::RGBA)
            })
            .collect();
        let blend =
            vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
        let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let formats: Vec<vk::Format> = desc.color_formats.iter().map(|f| f.vk()).collect();
        let mut rendering = vk::PipelineRenderingCreateInfo::default()
            .color_attachment_formats(&formats)
            .depth_attachment_format(DEPTH_FORMAT);
        let info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&input_assembly)
            .viewport_state(&viewport)
            .rasterization_state(&rasterization)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth)
            .color_blend_state(&blend)
            .dynamic_state(&dynamic)
            .layout(desc.layout.raw)
            .push_next(&mut rendering);
        // SAFETY: every pointer in `info` outlives the call.
        let made = unsafe {
            device
                .raw
                .create_graphics_pipelines(vk::PipelineCache::null(), &[info], None)
        };
        Pipeline::from_created(device, made, desc.layout, "vkCreateGraphicsPipelines")
    }

    /// A compute `VkPipeline` running `shader`'s `main`.
    pub fn new_compute(
        device: &Arc<Device>,
        shader: &CompiledShader,
        layout: &Arc<PipelineLayout>,
    ) -> Result<Pipeline, GpuError> {
        let module = ShaderModule::new(device, shader)?;
        let stage = vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::COMPUTE)
            .module(module.raw)
            .name(c"main");
        let info = vk::ComputePipelineCreateInfo::default()
            .stage(stage)
            .layout(layout.raw);
        // SAFETY: every pointer in `info` outlives the call.
        let made = unsafe {
            device
                .raw
                .create_compute_pipelines(vk::PipelineCache::null(), &[info], None)
        };
        Pipeline::from_created(device, made, layout, "vkCreateComputePipelines")
    }

    /// The one pipeline a `vkCreate*Pipelines` call made, or its error.
    fn from_created(
        device: &Arc<Device>,
        made: Result<Vec<vk::Pipeline>, (Vec<vk::Pipeline>, vk::Result)>,
        layout: &Arc<PipelineLayout>,
        call: &'static str,
    ) -> Result<Pipeline, GpuError> {
        let raw = made.map_err(|(_, result)| GpuError::Vk { call, result })?;
        Ok(Pipeline {
            raw: raw[0],
            layout: layout.clone(),
            device: device.clone(),
        })
    }
}

impl Drop for Pipeline {
    fn drop(&mut self) {
        if self.device.is_hung() {
            return; // the GPU may still use it (see `Device::mark_hung`)
        }
        // SAFETY: no pending command buffer uses it.
        unsafe { self.device.raw.destroy_pipeline(self.raw, None) };
    }
}

/// A descriptor pool, shared by the sets allocated from it (each holds the pool, so that none
/// outlives it).
pub(crate) struct DescriptorPool {
    raw: vk::DescriptorPool,
    device: Arc<Device>,
}

/// A descriptor set: which buffers or images a step's shaders see at each binding.
pub struct DescriptorSet {
    pub(crate) raw: vk::DescriptorSet,
    _pool: Arc<DescriptorPool>,
}

/// Room in a descriptor pool: sets, and descriptors of each kind.
#[derive(Clone, Copy, Debug, Default)]
struct Room {
    sets: u32,
    uniform_buffers: u32,
    storage_buffers: u32,
    storage_images: u32,
}

impl Room {
    /// The room one set of `layout` takes.
    fn of(layout: &DescriptorSetLayout) -> Room {
        let mut room = Room {
            sets: 1,
            ..Room::default()
        };
        match layout.kind {
            vk::DescriptorType::UNIFORM_BUFFER => room.uniform_buffers = layout.count,
            vk::DescriptorType::STORAGE_BUFFER => room.storage_buffers = layout.count,
            _ => room.storage_images = layout.count,
        }
        room
    }

    fn holds(&self, needed: &Room) -> bool {
        self.sets >= needed.sets
            && self.uniform_buffers >= needed.uniform_buffers
            && self.storage_buffers >= needed.storage_buffers
            && self.storage_images >= needed.storage_images
    }

    fn take(&mut self, needed: &Room) {
        self.sets -= needed.sets;
        self.uniform_buffers -= needed.uniform_buffers;
        self.storage_buffers -= needed.storage_buffers;
        self.storage_images -= needed.storage_images;
    }

    fn max(self, other: Room) -> Room {
        Room {
            sets: self.sets.max(other.sets),
            uniform_buffers: self.uniform_buffers.max(other.uniform_buffers),
            storage_buffers: self.storage_buffers.max(other.storage_buffers),
            storage_images: self.storage_images.max(other.storage_images),
        }
    }
}

/// The room of each pool a [`DescriptorAllocator`] makes (more if one set needs more).
const POOL_ROOM: Room = Room {
    sets: 64,
    uniform_buffers: 128,
    storage_buffers: 128,
    storage_images: 16,
};

impl DescriptorPool {
    fn new(device: &Arc<Device>, room: Room) -> Result<Arc<DescriptorPool>, GpuError> {
        let size = |ty, count: u32| {
            vk::DescriptorPoolSize::default()
                .ty(ty)
                .descriptor_count(count.max(1))
        };
        let sizes = [
            size(vk::DescriptorType::UNIFORM_BUFFER, room.uniform_buffers),
            size(vk::DescriptorType::STORAGE_BUFFER, room.storage_buffers),
            size(vk::DescriptorType::STORAGE_IMAGE, room.storage_images),
        ];
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(room.sets.max(1))
            .pool_sizes(&sizes);
        // SAFETY: valid device and create info.
        let raw = unsafe { device.raw.create_descriptor_pool(&info, None) }
            .vk("vkCreateDescriptorPool")?;
        Ok(Arc::new(DescriptorPool {
            raw,
            device: device.clone(),
        }))
    }
}

/// Hands out descriptor sets as they are needed, from a chain of pools: a new pool when the
/// last one is full (pools go with the last set allocated from them).
pub struct DescriptorAllocator {
    current: Option<(Arc<DescriptorPool>, Room)>,
    device: Arc<Device>,
}

impl DescriptorAllocator {
    pub fn new(device: &Arc<Device>) -> DescriptorAllocator {
        DescriptorAllocator {
            current: None,
            device: device.clone(),
        }
    }

    /// A set of a buffer `layout` whose binding i is the whole of `buffers[i]`.
    pub fn buffers(
        &mut self,
        layout: &DescriptorSetLayout,
        buffers: &[&Buffer],
    ) -> Result<DescriptorSet, GpuError> {
        if layout.kind == vk::DescriptorType::STORAGE_IMAGE
            || buffers.len() != layout.count as usize
        {
            return Err(GpuError::Invalid(format!(
                "{} buffers for a set of {} descriptors",
                buffers.len(),
                layout.count
            )));
        }
        let (set, pool) = self.allocate(layout)?;
        let infos: Vec<[vk::DescriptorBufferInfo; 1]> = buffers
            .iter()
            .map(|b| {
                [vk::DescriptorBufferInfo::default()
                    .buffer(b.raw)
                    .offset(0)
                    .range(vk::WHOLE_SIZE)]
            })
            .collect();
        let writes: Vec<_> = infos
            .iter()
            .enumerate()
            .map(|(binding, info)| {
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(binding as u32)
                    .descriptor_type(layout.kind)
                    .buffer_info(info)
            })
            .collect();
        // SAFETY: the set and buffers are valid; the set is not in use yet.
        unsafe { self.device.raw.update_descriptor_sets(&writes, &[]) };
        Ok(DescriptorSet {
            raw: set,
            _pool: pool,
        })
    }

    /// A set of a storage-image `layout` whose binding i is surface i of `targets`, in the
    /// layout a step that reads it finds it in.
    pub fn surfaces(
        &mut self,
        layout: &DescriptorSetLayout,
        targets: &OffscreenTargets,
    ) -> Result<DescriptorSet, GpuError> {
        if layout.kind != vk::DescriptorType::STORAGE_IMAGE
            || targets.surfaces.len() != layout.count as usize
        {
            return Err(GpuError::Invalid(format!(
                "{} surfaces for a set of {} descriptors",
                targets.surfaces.len(),
                layout.count
            )));
        }
        let (set, pool) = self.allocate(layout)?;
        let infos: Vec<[vk::DescriptorImageInfo; 1]> = targets
            .surfaces
            .iter()
            .map(|image| {
                [vk::DescriptorImageInfo::default()
                    .image_view(image.view)
                    .image_layout(vk::ImageLayout::GENERAL)]
            })
            .collect();
        let writes: Vec<_> = infos
            .iter()
            .enumerate()
            .map(|(binding, info)| {
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(binding as u32)
                    .descriptor_type(vk::DescriptorType::STORAGE_IMAGE)
                    .image_info(info)
            })
            .collect();
        // SAFETY: the set and views are valid; the set is not in use yet.
        unsafe { self.device.raw.update_descriptor_sets(&writes, &[]) };
        Ok(DescriptorSet {
            raw: set,
            _pool: pool,
        })
    }

    /// An unwritten set of `layout`, from the current pool or a new one.
    fn allocate(
        &mut self,
        layout: &DescriptorSetLayout,
    ) -> Result<(vk::DescriptorSet, Arc<DescriptorPool>), GpuError> {
        let needed = Room::of(layout);
        if !self
            .current
            .as_ref()
            .is_some_and(|(_, room)| room.holds(&needed))
        {
            let room = POOL_ROOM.max(needed);
            self.current = Some((DescriptorPool::new(&self.device, room)?, room));
        }
        let Some((pool, room)) = self.current.as_mut() else {
            unreachable!("a pool was just made");
        };
        let layouts = [layout.raw];
        let info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(pool.raw)
            .set_layouts(&layouts);
        // SAFETY: the pool has room for the set (counted in `room`).
        let set = unsafe { self.device.raw.allocate_descriptor_sets(&info) }
            .vk("vkAllocateDescriptorSets")?[0];
        room.take(&needed);
        Ok((set, pool.clone()))
    }
}

impl Drop for DescriptorPool {
    fn drop(&mut self) {
        if self.device.is_hung() {
            return; // the GPU may still use it (see `Device::mark_hung`)
        }
        // SAFETY: no pending command buffer uses its sets; destroying the pool frees them.
        unsafe { self.device.raw.destroy_descriptor_pool(self.raw, None) };
    }
}
