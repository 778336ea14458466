//! The Vulkan backend, on raw `ash`: headless instance and device selection, validation,
//! buffers and images, pipelines, command submission, and the offscreen frame (attachments,
//! barriers, recording, readback). Every object is owned by a type whose `Drop` destroys it;
//! resources hold an `Arc<Device>`, so the device goes last.
//!
//! This module knows nothing of scenes, meshes or shading: it draws what it is given. It is the
//! only place with `unsafe` code and raw Vulkan handles.

mod arena;
mod commands;
mod device;
mod error;
mod fault;
mod frame;
mod instance;
mod pipeline;
mod resources;
pub mod shaders;

// What users of the library see: devices, their limits, errors, validation, statistics.
pub use commands::{GPU_TIMEOUT, PipelineStatistics};
pub use device::{DRIVER_FAMILIES, Device, DeviceInfo, Limits, list_devices};
pub use error::{GpuError, VulkanResult};
pub use instance::{Instance, InstanceOptions, ValidationLog};

// What the renderer draws with.
pub(crate) use commands::CommandRecorder;
pub(crate) use frame::{CulledIndices, DEPTH_TILE, Dispatch, Draw, OffscreenTargets, TargetDesc};
pub(crate) use pipeline::{
    Cull, DescriptorPool, DescriptorSet, DescriptorSetLayout, FrontFace, Pipeline, PipelineDesc,
    PipelineLayout, VertexAttribute, VertexInput,
};
pub(crate) use resources::{Buffer, Format};
