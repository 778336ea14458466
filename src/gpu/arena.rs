//! Small buffers share chunks of device memory.
//!
//! One `vkAllocateMemory` per buffer costs more than the buffer: lavapipe maps every allocation
//! on its own (whole pages) and keeps bookkeeping for it, so a scene of 60 000 small objects (four
//! buffers each: vertices, indices and two uniform blocks) took about 850 MB in allocations of a
//! few hundred bytes. Buffers of at most [`SHARED_MAX`] bytes are therefore placed in chunks of
//! [`CHUNK_BYTES`], one allocation each, bound at an offset that meets the buffer's alignment.
//! A chunk is freed when the last buffer in it goes (each buffer holds it by an `Arc`); the
//! arena keeps only the chunk it is filling, per memory type.

use std::sync::{Arc, Mutex};

use ash::vk;

use super::error::{GpuError, VkResultExt};

/// The size of one shared chunk.
pub(crate) const CHUNK_BYTES: u64 = 4 << 20;
/// The largest buffer placed in a shared chunk; larger ones get an allocation of their own.
pub(crate) const SHARED_MAX: u64 = 256 << 10;

/// One allocation of host-visible memory, mapped whole, shared by the buffers placed in it.
pub(crate) struct Chunk {
    pub(crate) memory: vk::DeviceMemory,
    pub(crate) mapped: *mut u8,
    device: ash::Device,
}

// SAFETY: the mapping is only written through the buffers placed in it, each its own range.
unsafe impl Send for Chunk {}
// SAFETY: as above; the chunk itself never touches the mapping.
unsafe impl Sync for Chunk {}

impl Drop for Chunk {
    fn drop(&mut self) {
        // SAFETY: no buffer bound to it is left (they hold it), so nothing uses the memory. A hung
        // device never gets here: its buffers and arena leak their chunks (`Arena::take_all`).
        unsafe {
            self.device.unmap_memory(self.memory);
            self.device.free_memory(self.memory, None);
        }
    }
}

/// The chunk being filled, for one memory type.
struct Filling {
    type_index: u32,
    chunk: Arc<Chunk>,
    used: u64,
}

/// The chunks being filled (see the module documentation); one per [`super::Device`].
#[derive(Default)]
pub(crate) struct Arena {
    filling: Mutex<Vec<Filling>>,
}

impl Arena {
    /// A place for a buffer with `requirements` in memory type `type_index`: a chunk and the
    /// offset to bind at. Allocates a new chunk when the one being filled has no room.
    pub(crate) fn place(
        &self,
        device: &ash::Device,
        requirements: &vk::MemoryRequirements,
        type_index: u32,
    ) -> Result<(Arc<Chunk>, u64), GpuError> {
        let mut filling = self.filling.lock().unwrap_or_else(|e| e.into_inner());
        let alignment = requirements.alignment.max(1);
        let at = filling.iter().position(|f| f.type_index == type_index);
        if let Some(i) = at {
            let f = &mut filling[i];
            let offset = f.used.div_ceil(alignment) * alignment;
            if offset + requirements.size <= CHUNK_BYTES {
                f.used = offset + requirements.size;
                return Ok((f.chunk.clone(), offset));
            }
        }
        let alloc = vk::MemoryAllocateInfo::default()
            .allocation_size(CHUNK_BYTES)
            .memory_type_index(type_index);
        // SAFETY: valid device and allocate info; the memory is freed if it cannot be mapped, and
        // the mapping covers the whole allocation of CHUNK_BYTES that is written.
        let chunk = unsafe {
            let memory = device
                .allocate_memory(&alloc, None)
                .vk("vkAllocateMemory")?;
            match device
                .map_memory(memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty())
                .vk("vkMapMemory")
            {
                Ok(mapped) => {
                    // Written once whole, so that all of the chunk's pages are the process's
                    // from the start: its memory then moves by whole chunks, not a page at a
                    // time as buffers fill the chunk (which a leak check cannot tell from a
                    // leak).
                    std::ptr::write_bytes(mapped as *mut u8, 0, CHUNK_BYTES as usize);
                    Arc::new(Chunk {
                        memory,
                        mapped: mapped as *mut u8,
                        device: device.clone(),
                    })
                }
                Err(e) => {
                    device.free_memory(memory, None);
                    return Err(e);
                }
            }
        };
        let fresh = Filling {
            type_index,
            chunk: chunk.clone(),
            used: requirements.size,
        };
        match at {
            Some(i) => filling[i] = fresh,
            None => filling.push(fresh),
        }
        Ok((chunk, 0))
    }

    /// The chunks being filled, taken out (when the device goes: dropped before it is destroyed,
    /// or leaked if it is hung).
    pub(crate) fn take_all(&self) -> Vec<Arc<Chunk>> {
        let mut filling = self.filling.lock().unwrap_or_else(|e| e.into_inner());
        filling.drain(..).map(|f| f.chunk).collect()
    }
}
