//! The Vulkan backend, on raw `ash`: headless instance and device selection, validation,
//! buffers and images, pipelines, and command submission. Every object is owned by a type whose
//! `Drop` destroys it; resources hold an `Arc<Device>`, so the device goes last.
//!
//! This module knows nothing of scenes or TOML.

mod arena;
mod commands;
mod device;
mod error;
pub mod fault;
mod instance;
mod pipeline;
mod resources;
pub mod shaders;

pub use commands::{CommandRecorder, GPU_TIMEOUT, PipelineStatistics};
pub use device::{Device, DeviceInfo, list_devices};
pub use error::GpuError;
pub use instance::{Instance, InstanceOptions, ValidationLog};
pub use pipeline::{
    DescriptorPool, DescriptorSetLayout, Pipeline, PipelineDesc, PipelineLayout, ShaderModule,
};
pub(crate) use resources::subresource_range;
pub use resources::{Buffer, Image};

pub use ash::vk;
