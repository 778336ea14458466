//! Physical device selection and the logical device with its graphics queue.

use std::sync::Arc;

use ash::vk;

use super::error::{GpuError, VkResultExt};
use super::instance::{Instance, InstanceOptions};

/// What `vkshade info` shows about one physical device.
#[derive(Clone, Debug, serde::Serialize)]
#[non_exhaustive]
pub struct DeviceInfo {
    pub name: String,
    pub kind: &'static str,
    pub api_version: String,
    pub driver: String,
    /// The driver's family, from its `VkDriverId`: one of [`DRIVER_FAMILIES`] (`lavapipe`,
    /// `swiftshader`, `nvidia`, …). `vkshade test` picks a per-driver golden by it.
    pub driver_family: &'static str,
    /// Why vkshade cannot use it, if it cannot.
    pub unsuitable: Option<String>,
    pub limits: Limits,
    #[serde(skip)]
    graphics_family: Option<u32>,
    /// Valid bits of the graphics queue's timestamps (0: the queue has none).
    #[serde(skip)]
    pub(crate) timestamp_bits: u32,
    /// Whether the device counts shader invocations (pipeline statistics queries).
    #[serde(skip)]
    pub(crate) pipeline_statistics: bool,
    #[serde(skip)]
    rank: u32,
    #[serde(skip)]
    handle: vk::PhysicalDevice,
}

/// The device limits vkshade relies on (and `vkshade info` shows), in plain numbers.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct Limits {
    /// The largest width or height of an image.
    pub max_image_dimension_2d: u32,
    pub max_push_constants_size: u32,
    pub max_uniform_buffer_range: u32,
    pub max_bound_descriptor_sets: u32,
    pub max_vertex_input_attributes: u32,
    pub max_fragment_output_attachments: u32,
    /// The rasterizer snaps window coordinates to 1 / 2^bits of a pixel.
    pub sub_pixel_precision_bits: u32,
    /// The sample counts colour and depth attachments may both have.
    pub color_sample_counts: Vec<u32>,
    pub depth_sample_counts: Vec<u32>,
    /// Whether every graphics and compute queue has timestamps, and their period.
    pub timestamps: bool,
    pub timestamp_period_ns: f32,
}

impl Limits {
    fn of(limits: &vk::PhysicalDeviceLimits) -> Limits {
        let counts = |flags: vk::SampleCountFlags| {
            (0..7)
                .map(|bit| 1u32 << bit)
                .filter(|&n| flags.contains(vk::SampleCountFlags::from_raw(n)))
                .collect()
        };
        Limits {
            max_image_dimension_2d: limits.max_image_dimension2_d,
            max_push_constants_size: limits.max_push_constants_size,
            max_uniform_buffer_range: limits.max_uniform_buffer_range,
            max_bound_descriptor_sets: limits.max_bound_descriptor_sets,
            max_vertex_input_attributes: limits.max_vertex_input_attributes,
            max_fragment_output_attachments: limits.max_fragment_output_attachments,
            sub_pixel_precision_bits: limits.sub_pixel_precision_bits,
            color_sample_counts: counts(limits.framebuffer_color_sample_counts),
            depth_sample_counts: counts(limits.framebuffer_depth_sample_counts),
            timestamps: limits.timestamp_compute_and_graphics == vk::TRUE,
            timestamp_period_ns: limits.timestamp_period,
        }
    }

    /// Whether colour and depth attachments may have `samples` samples per pixel.
    pub fn supports_samples(&self, samples: u32) -> bool {
        self.color_sample_counts.contains(&samples) && self.depth_sample_counts.contains(&samples)
    }
}

fn kind_name(kind: vk::PhysicalDeviceType) -> (&'static str, u32) {
    match kind {
        vk::PhysicalDeviceType::DISCRETE_GPU => ("discrete GPU", 0),
        vk::PhysicalDeviceType::INTEGRATED_GPU => ("integrated GPU", 1),
        vk::PhysicalDeviceType::VIRTUAL_GPU => ("virtual GPU", 2),
        vk::PhysicalDeviceType::CPU => ("CPU", 3),
        _ => ("other", 4),
    }
}

fn version(v: u32) -> String {
    format!(
        "{}.{}.{}",
        vk::api_version_major(v),
        vk::api_version_minor(v),
        vk::api_version_patch(v)
    )
}

/// The names of the driver families [`DeviceInfo::driver_family`] tells apart; `other` for a
/// driver none of them names.
pub const DRIVER_FAMILIES: &[&str] = &[
    "lavapipe",
    "swiftshader",
    "nvidia",
    "amd",
    "intel",
    "apple",
    "qualcomm",
    "arm",
    "imagination",
    "broadcom",
    "other",
];

/// The family of a driver: Mesa's CPU driver, Google's, each GPU vendor's (proprietary and open
/// drivers of one vendor together: they share the hardware's rasterization rules).
fn driver_family(id: vk::DriverId) -> &'static str {
    use vk::DriverId as D;
    match id {
        D::MESA_LLVMPIPE => "lavapipe",
        D::GOOGLE_SWIFTSHADER => "swiftshader",
        D::NVIDIA_PROPRIETARY | D::MESA_NVK => "nvidia",
        D::AMD_PROPRIETARY | D::AMD_OPEN_SOURCE | D::MESA_RADV => "amd",
        D::INTEL_PROPRIETARY_WINDOWS | D::INTEL_OPEN_SOURCE_MESA => "intel",
        D::MOLTENVK => "apple",
        D::QUALCOMM_PROPRIETARY | D::MESA_TURNIP => "qualcomm",
        D::ARM_PROPRIETARY | D::MESA_PANVK => "arm",
        D::IMAGINATION_PROPRIETARY | D::IMAGINATION_OPEN_SOURCE_MESA => "imagination",
        D::BROADCOM_PROPRIETARY | D::MESA_V3DV => "broadcom",
        _ => "other",
    }
}

fn describe(instance: &Instance, handle: vk::PhysicalDevice) -> DeviceInfo {
    let raw = &instance.raw;
    let mut driver = vk::PhysicalDeviceDriverProperties::default();
    let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
    let mut features13 = vk::PhysicalDeviceVulkan13Features::default();
    let mut features2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut features13);
    // SAFETY: `handle` came from this instance; the chained structs outlive the calls.
    let families = unsafe {
        raw.get_physical_device_properties2(handle, &mut props2);
        raw.get_physical_device_features2(handle, &mut features2);
        raw.get_physical_device_queue_family_properties(handle)
    };
    let props = props2.properties;
    let pipeline_statistics = features2.features.pipeline_statistics_query == vk::TRUE;
    let name = props
        .device_name_as_c_str()
        .unwrap_or(c"?")
        .to_string_lossy()
        .into_owned();
    let driver_name = driver
        .driver_name_as_c_str()
        .unwrap_or(c"")
        .to_string_lossy();
    let driver_info = driver
        .driver_info_as_c_str()
        .unwrap_or(c"")
        .to_string_lossy();
    let (kind, rank) = kind_name(props.device_type);
    let graphics_family = families
        .iter()
        .position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS))
        .map(|i| i as u32);
    let timestamp_bits = graphics_family.map_or(0, |i| families[i as usize].timestamp_valid_bits);
    let unsuitable = if props.api_version < vk::API_VERSION_1_3 {
        Some(format!(
            "it offers Vulkan {}, vkshade needs 1.3",
            version(props.api_version)
        ))
    } else if features13.dynamic_rendering == vk::FALSE || features13.synchronization2 == vk::FALSE
    {
        Some("it lacks dynamic rendering or synchronization2".to_string())
    } else if graphics_family.is_none() {
        Some("it has no graphics queue".to_string())
    } else {
        None
    };
    DeviceInfo {
        name,
        kind,
        api_version: version(props.api_version),
        driver: format!("{driver_name} {driver_info}").trim().to_string(),
        driver_family: driver_family(driver.driver_id),
        unsuitable,
        limits: Limits::of(&props.limits),
        graphics_family,
        timestamp_bits,
        pipeline_statistics,
        rank,
        handle,
    }
}

/// Whether `handle` offers `VK_EXT_robustness2` with `robustBufferAccess2`.
fn offers_robust_buffer_access2(instance: &Instance, handle: vk::PhysicalDevice) -> bool {
    let raw = &instance.raw;
    // SAFETY: `handle` came from this instance.
    let extensions =
        unsafe { raw.enumerate_device_extension_properties(handle) }.unwrap_or_default();
    if !extensions
        .iter()
        .any(|e| e.extension_name_as_c_str() == Ok(ash::ext::robustness2::NAME))
    {
        return false;
    }
    let mut robustness2 = vk::PhysicalDeviceRobustness2FeaturesEXT::default();
    let mut features2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut robustness2);
    // SAFETY: as above; the chained struct (of an extension the device offers) outlives the call.
    unsafe { raw.get_physical_device_features2(handle, &mut features2) };
    let base = features2.features.robust_buffer_access == vk::TRUE;
    base && robustness2.robust_buffer_access2 == vk::TRUE
}

/// Every physical device, and the index of the one [`Device::open`] would pick.
pub fn list_devices(
    instance: &Instance,
    wanted: Option<&str>,
) -> Result<(Vec<DeviceInfo>, usize), GpuError> {
    let devices: Vec<DeviceInfo> = instance
        .physical_devices()?
        .into_iter()
        .map(|h| describe(instance, h))
        .collect();
    if devices.is_empty() {
        return Err(GpuError::NoDevice);
    }
    let names = || {
        devices
            .iter()
            .map(|d| d.name.clone())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let chosen = match wanted {
        Some(wanted) => {
            let lower = wanted.to_lowercase();
            let index = devices
                .iter()
                .position(|d| d.name.to_lowercase().contains(&lower))
                .ok_or_else(|| GpuError::NoMatchingDevice {
                    wanted: wanted.to_string(),
                    available: names(),
                })?;
            if let Some(why) = &devices[index].unsuitable {
                return Err(GpuError::Unsuitable(
                    devices[index].name.clone(),
                    why.clone(),
                ));
            }
            index
        }
        // A discrete GPU first, then integrated, virtual, and the CPU (lavapipe) last.
        None => devices
            .iter()
            .enumerate()
            .filter(|(_, d)| d.unsuitable.is_none())
            .min_by_key(|(_, d)| d.rank)
            .map(|(i, _)| i)
            .ok_or_else(|| {
                let d = &devices[0];
                GpuError::Unsuitable(d.name.clone(), d.unsuitable.clone().unwrap_or_default())
            })?,
    };
    Ok((devices, chosen))
}

/// The logical device: one graphics queue, Vulkan 1.3 with dynamic rendering and synchronization2.
///
/// Every resource holds an `Arc<Device>`, so the device outlives all of them, and the instance
/// (held here) outlives the device.
pub struct Device {
    pub(crate) raw: ash::Device,
    pub(crate) queue: vk::Queue,
    pub(crate) queue_family: u32,
    pub(crate) memory: vk::PhysicalDeviceMemoryProperties,
    pub info: DeviceInfo,
    pub instance: Arc<Instance>,
    /// A submission did not finish in time: the GPU may still use what it refers to, so the
    /// objects that a command buffer can use, and the device itself, are no longer destroyed.
    hung: std::sync::atomic::AtomicBool,
    /// The memory chunks small buffers share (`super::arena`).
    pub(crate) arena: super::arena::Arena,
    /// How long a submission may take, in nanoseconds ([`Device::set_submit_timeout`]).
    submit_timeout_ns: std::sync::atomic::AtomicU64,
    /// Set when waits are to be given up ([`Device::abandon_waits_when`]).
    abandon: std::sync::OnceLock<Arc<std::sync::atomic::AtomicBool>>,
}

impl Device {
    /// Opens Vulkan and the device whose name contains `wanted` (or the best one).
    pub fn open(options: &InstanceOptions, wanted: Option<&str>) -> Result<Arc<Device>, GpuError> {
        let instance = Arc::new(Instance::new(options)?);
        Device::new(instance, wanted)
    }

    pub fn new(instance: Arc<Instance>, wanted: Option<&str>) -> Result<Arc<Device>, GpuError> {
        let (devices, chosen) = list_devices(&instance, wanted)?;
        let info = devices[chosen].clone();
        let queue_family = info.graphics_family.ok_or(GpuError::NoDevice)?;
        let priorities = [1.0];
        let queue_info = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        // maintenance4 (required of every Vulkan 1.3 device) relaxes interface matching.
        let mut features13 = vk::PhysicalDeviceVulkan13Features::default()
            .dynamic_rendering(true)
            .synchronization2(true)
            .maintenance4(true);
        // Pipeline statistics (optional) let the benchmark count shader invocations.
        let mut features = vk::PhysicalDeviceFeatures::default()
            .pipeline_statistics_query(info.pipeline_statistics);
        // robustBufferAccess2 where the instance's options ask for it (a check, not a need).
        let mut robustness2 = vk::PhysicalDeviceRobustness2FeaturesEXT::default();
        let robustness2_name = [ash::ext::robustness2::NAME.as_ptr()];
        let mut create_info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queue_info)
            .push_next(&mut features13);
        if instance.robust_buffers {
            if !offers_robust_buffer_access2(&instance, info.handle) {
                return Err(GpuError::Environment(format!(
                    "VKSHADE_ROBUST_BUFFERS asks for robustBufferAccess2 (VK_EXT_robustness2), \
                     which {} does not offer",
                    info.name
                )));
            }
            // robustBufferAccess2 requires robustBufferAccess.
            features = features.robust_buffer_access(true);
            robustness2 = robustness2.robust_buffer_access2(true);
            create_info = create_info
                .enabled_extension_names(&robustness2_name)
                .push_next(&mut robustness2);
        }
        let create_info = create_info.enabled_features(&features);
        // SAFETY: the physical device belongs to `instance`; pointers outlive the call.
        let raw = unsafe { instance.raw.create_device(info.handle, &create_info, None) }
            .vk("vkCreateDevice")?;
        // SAFETY: queue 0 of the family was requested above.
        let queue = unsafe { raw.get_device_queue(queue_family, 0) };
        let memory = unsafe {
            instance
                .raw
                .get_physical_device_memory_properties(info.handle)
        };
        Ok(Arc::new(Device {
            raw,
            queue,
            queue_family,
            memory,
            info,
            instance,
            hung: std::sync::atomic::AtomicBool::new(false),
            arena: super::arena::Arena::default(),
            submit_timeout_ns: std::sync::atomic::AtomicU64::new(
                super::GPU_TIMEOUT.as_nanos() as u64
            ),
            abandon: std::sync::OnceLock::new(),
        }))
    }

    pub fn limits(&self) -> &Limits {
        &self.info.limits
    }

    /// Whether the device was made with `robustBufferAccess2` (`InstanceOptions::robust_buffers`).
    pub fn robust_buffers(&self) -> bool {
        self.instance.robust_buffers
    }

    /// "llvmpipe (LLVM 15.0.6, 256 bits) — Mesa 22.3.6" and the like.
    pub fn description(&self) -> String {
        format!(
            "{} ({}; {})",
            self.info.name, self.info.kind, self.info.driver
        )
    }

    /// A memory type allowed by `type_bits` with all of `required`, preferring one that also has
    /// `preferred`.
    pub(crate) fn memory_type(
        &self,
        type_bits: u32,
        required: vk::MemoryPropertyFlags,
        preferred: vk::MemoryPropertyFlags,
        what: &'static str,
    ) -> Result<u32, GpuError> {
        let types = &self.memory.memory_types[..self.memory.memory_type_count as usize];
        let fits = |i: usize, flags: vk::MemoryPropertyFlags| {
            type_bits & (1 << i) != 0 && types[i].property_flags.contains(flags)
        };
        (0..types.len())
            .find(|&i| fits(i, required | preferred))
            .or_else(|| (0..types.len()).find(|&i| fits(i, required)))
            .map(|i| i as u32)
            .ok_or(GpuError::NoMemoryType(what))
    }

    /// Whether a submission timed out (its objects are then leaked rather than destroyed in use).
    pub fn is_hung(&self) -> bool {
        self.hung.load(std::sync::atomic::Ordering::SeqCst)
    }

    /// Records that the GPU did not finish a submission: from then on the objects it may use
    /// are leaked rather than destroyed while in use.
    pub(crate) fn mark_hung(&self) {
        self.hung.store(true, std::sync::atomic::Ordering::SeqCst);
    }

    /// How long a submission may run before its wait gives up ([`super::GPU_TIMEOUT`] unless
    /// [`set_submit_timeout`](Self::set_submit_timeout) changed it).
    pub fn submit_timeout(&self) -> std::time::Duration {
        std::time::Duration::from_nanos(
            self.submit_timeout_ns
                .load(std::sync::atomic::Ordering::Relaxed),
        )
    }

    /// Sets how long later submissions may run: a server that runs shaders it was sent
    /// (`vkshade explore`) gives up on an endless one in seconds rather than minutes.
    pub fn set_submit_timeout(&self, timeout: std::time::Duration) {
        let nanos = u64::try_from(timeout.as_nanos()).unwrap_or(u64::MAX);
        self.submit_timeout_ns
            .store(nanos, std::sync::atomic::Ordering::Relaxed);
    }

    /// From now on a wait for a submission checks `flag` every 50 ms and, once it is set (a
    /// signal asked the command to stop), gives up: the submission is abandoned as a timed-out
    /// one is (the device counts as hung, [`is_hung`](Self::is_hung), and what the GPU may still
    /// use is left to the end of the process, which should come at once). Set once; later calls
    /// are ignored.
    pub fn abandon_waits_when(&self, flag: Arc<std::sync::atomic::AtomicBool>) {
        let _ = self.abandon.set(flag);
    }

    /// Whether waits are to be given up now.
    pub(crate) fn abandoning(&self) -> bool {
        self.abandon
            .get()
            .is_some_and(|flag| flag.load(std::sync::atomic::Ordering::SeqCst))
    }

    /// Whether waits are sliced to watch an abandon flag.
    pub(crate) fn watches_abandon(&self) -> bool {
        self.abandon.get().is_some()
    }

    /// The largest heap's size in bytes: an upper bound for what one render can allocate. For
    /// tests of what a smaller device does, `VKSHADE_HEAP_LIMIT_MIB=N` caps it at N MiB.
    pub fn largest_heap(&self) -> u64 {
        let heap = self.memory.memory_heaps[..self.memory.memory_heap_count as usize]
            .iter()
            .map(|h| h.size)
            .max()
            .unwrap_or(0);
        let limit = std::env::var("VKSHADE_HEAP_LIMIT_MIB")
            .ok()
            .and_then(|v| v.parse::<u64>().ok())
            .map_or(u64::MAX, |mib| mib << 20);
        heap.min(limit)
    }
}

impl Drop for Device {
    fn drop(&mut self) {
        if self.is_hung() {
            // Destroying a device that may be busy, or its instance, is undefined behaviour:
            // leave both to the end of the process (and the memory it may still use).
            std::mem::forget(self.instance.clone());
            std::mem::forget(self.arena.take_all());
            return;
        }
        // Every buffer holds an Arc<Device>, so none is left: the chunks being filled are the
        // last users of theirs.
        drop(self.arena.take_all());
        // SAFETY: every resource holds an Arc<Device>, so none is left; wait for pending work.
        unsafe {
            let _ = self.raw.device_wait_idle();
            self.raw.destroy_device(None);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The leak check of the suite (`tests/validation.rs`) relies on this: an object that is
    /// never destroyed is reported by the layer when its device is destroyed, and the log says so
    /// after the instance is gone.
    #[test]
    fn the_validation_layer_reports_a_leaked_object_at_device_destruction() {
        let options = InstanceOptions {
            validation: true,
            echo_validation: false,
            ..InstanceOptions::default()
        };
        let device = Device::open(&options, Some("llvmpipe")).expect("lavapipe");
        assert!(
            device.instance.validating(),
            "the validation layer is needed"
        );
        let log = device.instance.validation_log_handle();
        // SAFETY: a valid device; the fence is leaked on purpose.
        let fence = unsafe {
            device
                .raw
                .create_fence(&vk::FenceCreateInfo::default(), None)
        };
        assert!(fence.is_ok());
        assert_eq!(log.problem_count(), 0, "{:?}", log.messages());
        drop(device);
        let messages = log.messages().join("\n");
        assert!(
            messages.contains("VkFence") && messages.contains("not been destroyed"),
            "expected a leak report, got: {messages:?}"
        );
    }
}
