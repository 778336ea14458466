//! Typed errors of the Vulkan backend.

use ash::vk;

/// Something the Vulkan backend could not do.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GpuError {
    #[error(
        "the Vulkan loader could not be loaded ({0}); install it (Debian/Ubuntu: apt-get install libvulkan1 mesa-vulkan-drivers)"
    )]
    NoLoader(String),
    #[error(
        "no Vulkan device found; for a CPU device install lavapipe (Debian/Ubuntu: apt-get install mesa-vulkan-drivers)"
    )]
    NoDevice,
    #[error("no Vulkan device's name contains \"{wanted}\" (devices: {available})")]
    NoMatchingDevice { wanted: String, available: String },
    #[error("device \"{0}\" cannot be used: {1}")]
    Unsuitable(String, String),
    /// A Vulkan call returned an error.
    #[error("{call} failed: {result}")]
    Vk {
        /// The Vulkan function, e.g. `vkQueueSubmit2`.
        call: &'static str,
        result: VulkanResult,
    },
    #[error("no memory type on this device is suitable for {0}")]
    NoMemoryType(&'static str),
    #[error("the GPU did not finish within {0} s ({1}); the frame was abandoned")]
    Timeout(u64, &'static str),
    /// The wait for a submission was given up because its caller asked to stop
    /// ([`Device::abandon_waits_when`](super::Device::abandon_waits_when)).
    #[error("the frame was abandoned on the GPU: asked to stop")]
    Abandoned,
    #[error("{0}")]
    Environment(String),
    #[error("shader module {0}: {1}")]
    BadSpirv(&'static str, String),
    /// The backend was asked for something it cannot do (a programming error above it).
    #[error("{0}")]
    Invalid(String),
}

impl GpuError {
    /// Whether the device is gone for good (the render cannot be retried on it).
    pub fn is_device_lost(&self) -> bool {
        matches!(self, GpuError::Vk { result, .. } if result.is_device_lost())
    }

    /// The error of the Vulkan function `call` that returned `result`.
    pub(crate) fn vk(call: &'static str, result: vk::Result) -> GpuError {
        GpuError::Vk {
            call,
            result: VulkanResult(result),
        }
    }
}

/// The result code (`VkResult`) a Vulkan call returned. `Display` words it, with its name in
/// the Vulkan specification (`VK_ERROR_DEVICE_LOST`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VulkanResult(vk::Result);

impl VulkanResult {
    /// The code as the Vulkan specification numbers it (`VK_ERROR_DEVICE_LOST` is −4).
    pub fn code(self) -> i32 {
        self.0.as_raw()
    }

    /// Whether this is `VK_ERROR_DEVICE_LOST`: the device is gone for good.
    pub fn is_device_lost(self) -> bool {
        self.0 == vk::Result::ERROR_DEVICE_LOST
    }
}

impl std::fmt::Display for VulkanResult {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&explain(self.0))
    }
}

/// A `VkResult` in words, with its name: the two that end a render get a plain explanation.
fn explain(result: vk::Result) -> String {
    match result {
        vk::Result::ERROR_DEVICE_LOST => {
            "the device was lost (VK_ERROR_DEVICE_LOST: the driver or GPU crashed or was reset)"
                .to_string()
        }
        vk::Result::ERROR_OUT_OF_DEVICE_MEMORY => {
            "out of device memory (VK_ERROR_OUT_OF_DEVICE_MEMORY)".to_string()
        }
        vk::Result::ERROR_OUT_OF_HOST_MEMORY => {
            "out of host memory (VK_ERROR_OUT_OF_HOST_MEMORY)".to_string()
        }
        result => format!("{result}"),
    }
}

/// Turns a `VkResult` into a [`GpuError`] that names the call that failed.
pub(crate) trait VkResultExt<T> {
    fn vk(self, call: &'static str) -> Result<T, GpuError>;
}

impl<T> VkResultExt<T> for Result<T, vk::Result> {
    fn vk(self, call: &'static str) -> Result<T, GpuError> {
        self.map_err(|result| GpuError::vk(call, result))
    }
}
