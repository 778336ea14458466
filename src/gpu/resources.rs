//! Buffers and images, each owning its memory and destroyed in `Drop`.

use std::sync::Arc;

use ash::vk;

use super::arena::{self, Chunk};
use super::device::Device;
use super::error::{GpuError, VkResultExt};

/// The format of a colour attachment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// `R8G8B8A8_SRGB`: the linear result is sRGB-encoded (and saturated) by the store.
    Srgb8,
    /// `R32G32B32A32_SFLOAT`: the linear result as computed, values above 1 kept.
    Rgba32Float,
}

impl Format {
    pub(crate) fn vk(self) -> vk::Format {
        match self {
            Format::Srgb8 => vk::Format::R8G8B8A8_SRGB,
            Format::Rgba32Float => vk::Format::R32G32B32A32_SFLOAT,
        }
    }

    /// Bytes per pixel.
    pub fn bytes_per_pixel(self) -> usize {
        match self {
            Format::Srgb8 => 4,
            Format::Rgba32Float => 16,
        }
    }
}

/// The depth attachment's format (reversed-Z, cleared to 0).
pub(crate) const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// Bytes per depth sample.
pub const DEPTH_BYTES: usize = 4;

/// An indexed indirect draw's parameters before a compute pass counts its indices: no index,
/// one instance (index count, instance count, first index, vertex offset, first instance).
const INDIRECT_START: [u32; 5] = [0, 1, 0, 0, 0];

/// A buffer in host-visible, host-coherent memory, mapped for its whole life.
///
/// vkshade's uniforms, meshes and readbacks are small enough that one kind of buffer serves them
/// all; on lavapipe (and on GPUs with resizable BAR) this memory is also device-local. Buffers of
/// at most [`arena::SHARED_MAX`] bytes share chunks of memory ([`super::arena`]).
pub struct Buffer {
    pub(crate) raw: vk::Buffer,
    memory: Memory,
    mapped: *mut u8,
    size: usize,
    device: Arc<Device>,
}

/// Where a buffer's memory is.
enum Memory {
    Own(vk::DeviceMemory),
    /// In a shared chunk (which the buffer keeps alive).
    Shared(Arc<Chunk>),
}

// SAFETY: the mapped pointer is only accessed through &self/&mut self methods.
unsafe impl Send for Buffer {}

impl Buffer {
    /// A uniform buffer holding `data`.
    pub fn uniform(device: &Arc<Device>, data: &[u8]) -> Result<Buffer, GpuError> {
        Buffer::with_data(device, data, vk::BufferUsageFlags::UNIFORM_BUFFER)
    }

    /// A mesh's vertex buffer holding `data`, which a compute pass may also read.
    pub fn vertices(device: &Arc<Device>, data: &[u8]) -> Result<Buffer, GpuError> {
        Buffer::with_data(
            device,
            data,
            vk::BufferUsageFlags::VERTEX_BUFFER | vk::BufferUsageFlags::STORAGE_BUFFER,
        )
    }

    /// A vertex buffer of `size` bytes that a compute pass writes before the draw reads it.
    pub fn computed_vertices(device: &Arc<Device>, size: usize) -> Result<Buffer, GpuError> {
        Buffer::new_mapped(
            device,
            size,
            vk::BufferUsageFlags::VERTEX_BUFFER | vk::BufferUsageFlags::STORAGE_BUFFER,
        )
    }

    /// A storage buffer holding `data`, which a compute pass reads.
    pub fn storage(device: &Arc<Device>, data: &[u8]) -> Result<Buffer, GpuError> {
        Buffer::with_data(device, data, vk::BufferUsageFlags::STORAGE_BUFFER)
    }

    /// An index buffer holding `indices`, which a compute pass may also read.
    pub fn indices(device: &Arc<Device>, indices: &[u32]) -> Result<Buffer, GpuError> {
        Buffer::with_data(
            device,
            bytemuck::cast_slice(indices),
            vk::BufferUsageFlags::INDEX_BUFFER | vk::BufferUsageFlags::STORAGE_BUFFER,
        )
    }

    /// An index buffer of `count` indices that a compute pass writes before the draw reads it.
    pub fn computed_indices(device: &Arc<Device>, count: usize) -> Result<Buffer, GpuError> {
        Buffer::new_mapped(
            device,
            4 * count,
            vk::BufferUsageFlags::INDEX_BUFFER | vk::BufferUsageFlags::STORAGE_BUFFER,
        )
    }

    /// A copy of a frame's depth (`size` bytes) that compute passes read between draws.
    pub fn depth_copy(device: &Arc<Device>, size: usize) -> Result<Buffer, GpuError> {
        Buffer::new_mapped(
            device,
            size,
            vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_DST,
        )
    }

    /// The parameters of an indexed indirect draw (`VkDrawIndexedIndirectCommand`): one
    /// instance of no index, until a compute pass writes the index count.
    pub fn indirect_draw(device: &Arc<Device>) -> Result<Buffer, GpuError> {
        Buffer::with_data(
            device,
            bytemuck::cast_slice(&INDIRECT_START),
            vk::BufferUsageFlags::INDIRECT_BUFFER | vk::BufferUsageFlags::STORAGE_BUFFER,
        )
    }

    /// A buffer of `size` bytes that attachments are copied into for the host to read.
    pub(crate) fn readback(device: &Arc<Device>, size: usize) -> Result<Buffer, GpuError> {
        Buffer::new_mapped(device, size, vk::BufferUsageFlags::TRANSFER_DST)
    }

    /// A mapped buffer of `size` bytes (at least 1) for `usage`.
    fn new_mapped(
        device: &Arc<Device>,
        size: usize,
        usage: vk::BufferUsageFlags,
    ) -> Result<Buffer, GpuError> {
        let size = size.max(4);
        let info = vk::BufferCreateInfo::default()
            .size(size as u64)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        let d = &device.raw;
        // SAFETY: valid device and create info; on each failure what was made so far is destroyed.
        unsafe {
            let raw = d.create_buffer(&info, None).vk("vkCreateBuffer")?;
            let requirements = d.get_buffer_memory_requirements(raw);
            let flags =
                vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT;
            // Each buffer counts as one vkAllocateMemory for VKSHADE_FAULT, shared or not.
            let memory = if requirements.size <= arena::SHARED_MAX {
                device
                    .memory_type(
                        requirements.memory_type_bits,
                        flags,
                        vk::MemoryPropertyFlags::DEVICE_LOCAL,
                        "a mapped buffer",
                    )
                    .and_then(|type_index| {
                        super::fault::check("vkAllocateMemory").vk("vkAllocateMemory")?;
                        let (chunk, offset) = device.arena.place(d, &requirements, type_index)?;
                        Ok((Memory::Shared(chunk), offset))
                    })
            } else {
                allocate(device, requirements, flags, "a mapped buffer")
                    .map(|m| (Memory::Own(m), 0))
            };
            let (memory, offset) = match memory {
                Ok(m) => m,
                Err(e) => {
                    d.destroy_buffer(raw, None);
                    return Err(e);
                }
            };
            let mapped = match &memory {
                Memory::Shared(chunk) => d
                    .bind_buffer_memory(raw, chunk.memory, offset)
                    .vk("vkBindBufferMemory")
                    .map(|()| chunk.mapped.add(offset as usize)),
                Memory::Own(own) => d
                    .bind_buffer_memory(raw, *own, 0)
                    .vk("vkBindBufferMemory")
                    .and_then(|()| {
                        d.map_memory(*own, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty())
                            .vk("vkMapMemory")
                    })
                    .map(|p| p as *mut u8),
            };
            match mapped {
                Ok(mapped) => Ok(Buffer {
                    raw,
                    memory,
                    mapped,
                    size,
                    device: device.clone(),
                }),
                Err(e) => {
                    d.destroy_buffer(raw, None);
                    if let Memory::Own(own) = memory {
                        d.free_memory(own, None);
                    }
                    Err(e)
                }
            }
        }
    }

    /// A mapped buffer holding `data`.
    fn with_data(
        device: &Arc<Device>,
        data: &[u8],
        usage: vk::BufferUsageFlags,
    ) -> Result<Buffer, GpuError> {
        let mut buffer = Buffer::new_mapped(device, data.len(), usage)?;
        buffer.write(0, data);
        Ok(buffer)
    }

    /// Copies `data` into the buffer at `offset`. Panics if it does not fit (a programming error).
    pub fn write(&mut self, offset: usize, data: &[u8]) {
        assert!(
            offset + data.len() <= self.size,
            "buffer write out of bounds"
        );
        // SAFETY: the range is inside the mapping, and `&mut self` excludes other access.
        unsafe {
            std::ptr::copy_nonoverlapping(data.as_ptr(), self.mapped.add(offset), data.len())
        };
    }

    /// The buffer's contents (after the GPU work that wrote them has been waited for).
    pub fn bytes(&self) -> &[u8] {
        // SAFETY: the mapping is `size` bytes long and lives as long as `self`.
        unsafe { std::slice::from_raw_parts(self.mapped, self.size) }
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        let memory = std::mem::replace(&mut self.memory, Memory::Own(vk::DeviceMemory::null()));
        if self.device.is_hung() {
            // The GPU may still use it (see `Device::mark_hung`): leave its chunk too.
            std::mem::forget(memory);
            return;
        }
        // SAFETY: no command buffer that uses the buffer is pending (renders wait on their fence).
        unsafe {
            self.device.raw.destroy_buffer(self.raw, None);
            if let Memory::Own(own) = memory {
                self.device.raw.unmap_memory(own);
                self.device.raw.free_memory(own, None);
            }
        }
        // A shared chunk goes with its last buffer.
    }
}

/// A 2D image in device memory with one view, used as a render attachment.
pub(crate) struct Image {
    pub(crate) raw: vk::Image,
    pub(crate) view: vk::ImageView,
    memory: vk::DeviceMemory,
    pub(crate) extent: vk::Extent2D,
    device: Arc<Device>,
}

impl Image {
    /// An attachment image of `format`, `width` × `height`, with `usage` (a depth format gets a
    /// depth view, anything else a colour view), single-sampled.
    pub(crate) fn new_attachment(
        device: &Arc<Device>,
        format: vk::Format,
        width: u32,
        height: u32,
        usage: vk::ImageUsageFlags,
    ) -> Result<Image, GpuError> {
        Image::new_multisampled(
            device,
            format,
            width,
            height,
            usage,
            vk::SampleCountFlags::TYPE_1,
        )
    }

    /// Like [`Image::new_attachment`], with `samples` samples per pixel.
    pub(crate) fn new_multisampled(
        device: &Arc<Device>,
        format: vk::Format,
        width: u32,
        height: u32,
        usage: vk::ImageUsageFlags,
        samples: vk::SampleCountFlags,
    ) -> Result<Image, GpuError> {
        let extent = vk::Extent2D { width, height };
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D {
                width,
                height,
                depth: 1,
            })
            .mip_levels(1)
            .array_layers(1)
            .samples(samples)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        let aspect = if format == vk::Format::D32_SFLOAT {
            vk::ImageAspectFlags::DEPTH
        } else {
            vk::ImageAspectFlags::COLOR
        };
        let d = &device.raw;
        // SAFETY: valid device and create infos; on each failure what was made so far is destroyed.
        unsafe {
            let raw = d.create_image(&info, None).vk("vkCreateImage")?;
            let requirements = d.get_image_memory_requirements(raw);
            let memory = allocate(
                device,
                requirements,
                vk::MemoryPropertyFlags::empty(),
                "an attachment image",
            );
            let memory = match memory {
                Ok(m) => m,
                Err(e) => {
                    d.destroy_image(raw, None);
                    return Err(e);
                }
            };
            let view = d
                .bind_image_memory(raw, memory, 0)
                .vk("vkBindImageMemory")
                .and_then(|()| {
                    let view_info = vk::ImageViewCreateInfo::default()
                        .image(raw)
                        .view_type(vk::ImageViewType::TYPE_2D)
                        .format(format)
                        .subresource_range(subresource_range(aspect));
                    d.create_image_view(&view_info, None)
                        .vk("vkCreateImageView")
                });
            match view {
                Ok(view) => Ok(Image {
                    raw,
                    view,
                    memory,
                    extent,
                    device: device.clone(),
                }),
                Err(e) => {
                    d.destroy_image(raw, None);
                    d.free_memory(memory, None);
                    Err(e)
                }
            }
        }
    }
}

/// Memory for `requirements` with all of `required` (device-local where possible).
fn allocate(
    device: &Device,
    requirements: vk::MemoryRequirements,
    required: vk::MemoryPropertyFlags,
    what: &'static str,
) -> Result<vk::DeviceMemory, GpuError> {
    let type_index = device.memory_type(
        requirements.memory_type_bits,
        required,
        vk::MemoryPropertyFlags::DEVICE_LOCAL,
        what,
    )?;
    let alloc = vk::MemoryAllocateInfo::default()
        .allocation_size(requirements.size)
        .memory_type_index(type_index);
    // SAFETY: a valid device and allocate info; the caller binds and frees the memory.
    super::fault::check("vkAllocateMemory")
        .and_then(|()| unsafe { device.raw.allocate_memory(&alloc, None) })
        .vk("vkAllocateMemory")
}

/// The whole of a one-level, one-layer image.
pub(crate) fn subresource_range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default()
        .aspect_mask(aspect)
        .level_count(1)
        .layer_count(1)
}

impl Drop for Image {
    fn drop(&mut self) {
        if self.device.is_hung() {
            return; // the GPU may still use it (see `Device::mark_hung`)
        }
        // SAFETY: no pending command buffer uses the image (renders wait on their fence).
        unsafe {
            self.device.raw.destroy_image_view(self.view, None);
            self.device.raw.destroy_image(self.raw, None);
            self.device.raw.free_memory(self.memory, None);
        }
    }
}
