//! The Vulkan backend, on raw `ash`: headless instance and device selection, validation,
//! buffers and images, pipelines, command submission, and the offscreen frame (attachments,
//! barriers, recording, readback). Every object is owned by a type whose `Drop` destroys it;
//! resources hold an `Arc<Device>`, so the device goes last.
//!
//! This module knows nothing of scenes, meshes or shading, nor which passes a frame has: it
//! records any list of steps it is given (`steps.rs`), deriving the barriers between them. It is
//! the only place with `unsafe` code and raw Vulkan handles.

mod arena;
mod commands;
mod device;
mod error;
mod fault;
mod instance;
mod pipeline;
mod resources;
pub mod shaders;
mod steps;
mod targets;

// What users of the library see: devices, their limits, errors, validation, statistics.
pub use commands::{GPU_TIMEOUT, PipelineStatistics};
pub use device::{DRIVER_FAMILIES, Device, DeviceInfo, Limits, list_devices};
pub use error::{GpuError, VulkanResult};
pub use instance::{Instance, InstanceOptions, ValidationLog};

// What the renderer draws with.
pub(crate) use commands::CommandRecorder;
pub(crate) use pipeline::{
    Cull, DescriptorAllocator, DescriptorSet, DescriptorSetLayout, FrontFace, Pipeline,
    PipelineDesc, PipelineLayout, VertexAttribute, VertexInput,
};
pub(crate) use resources::{Buffer, Format};
pub(crate) use steps::{Access, Dispatch, Draw, Indices, Step};
pub(crate) use targets::{Attachments, OffscreenTargets, TargetDesc};
