//! The Vulkan instance: loader, headless instance, and the validation messenger.

use std::ffi::{CStr, c_void};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex};

use ash::vk;

use super::error::{GpuError, VkResultExt};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// What the validation layer said: counts of errors and warnings, and the messages themselves.
#[derive(Debug, Default)]
pub struct ValidationLog {
    errors: AtomicU32,
    warnings: AtomicU32,
    messages: Mutex<Vec<String>>,
    /// Print each message to stderr as it arrives.
    echo: bool,
}

impl ValidationLog {
    /// Errors plus warnings reported so far.
    pub fn problem_count(&self) -> u32 {
        self.errors.load(Ordering::SeqCst) + self.warnings.load(Ordering::SeqCst)
    }

    pub fn error_count(&self) -> u32 {
        self.errors.load(Ordering::SeqCst)
    }

    pub fn warning_count(&self) -> u32 {
        self.warnings.load(Ordering::SeqCst)
    }

    /// The messages so far (errors and warnings).
    pub fn messages(&self) -> Vec<String> {
        self.messages.lock().map(|m| m.clone()).unwrap_or_default()
    }

    fn record(&self, severity: vk::DebugUtilsMessageSeverityFlagsEXT, message: String) {
        let label = if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
            self.errors.fetch_add(1, Ordering::SeqCst);
            "error"
        } else {
            self.warnings.fetch_add(1, Ordering::SeqCst);
            "warning"
        };
        let line = format!("validation {label}: {message}");
        if self.echo {
            eprintln!("vkshade: {line}");
        }
        if let Ok(mut messages) = self.messages.lock() {
            messages.push(line);
        }
    }
}

unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // Only what the validation layer checks counts; the loader's general chatter does not.
    let counted = vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
        | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE;
    if user.is_null() || data.is_null() || !types.intersects(counted) {
        return vk::FALSE;
    }
    // SAFETY: `user` is the `ValidationLog` shared by `Instance`, which outlives the messenger;
    // `data` and its message are valid for the duration of the callback.
    let (log, message) = unsafe {
        let log = &*(user as *const ValidationLog);
        let p = (*data).p_message;
        let message = if p.is_null() {
            String::new()
        } else {
            CStr::from_ptr(p).to_string_lossy().into_owned()
        };
        (log, message)
    };
    log.record(severity, message);
    vk::FALSE
}

/// Options for opening Vulkan.
#[derive(Clone, Debug, Default)]
#[non_exhaustive]
pub struct InstanceOptions {
    /// Enable `VK_LAYER_KHRONOS_validation` (with synchronization validation) if installed.
    pub validation: bool,
    /// Print validation messages to stderr as they arrive.
    pub echo_validation: bool,
    /// With `validation`: the layer's GPU-assisted validation too (`VK_EXT_validation_features`'
    /// `GPU_ASSISTED`, where the layer offers it): every shader is instrumented, and an access
    /// past the end of a descriptor's buffer is reported (`VUID-vkCmdDispatch-None-02706` and
    /// the like) after the submission that made it. Slower: pipelines take longer to build.
    pub gpu_assisted: bool,
    /// Devices made from this instance enable `robustBufferAccess2` (`VK_EXT_robustness2`): an
    /// out-of-bounds read of a buffer gives zero and an out-of-bounds write is dropped, on every
    /// driver alike. For checking that nothing depends on such accesses (the renders must not
    /// change); opening a device that does not offer it fails.
    pub robust_buffers: bool,
}

impl InstanceOptions {
    /// With the validation layer on or off (`validation`).
    pub fn with_validation(mut self, validation: bool) -> Self {
        self.validation = validation;
        self
    }

    /// With the validation layer's messages printed to stderr as they arrive, or only kept.
    pub fn with_echo_validation(mut self, echo: bool) -> Self {
        self.echo_validation = echo;
        self
    }

    /// With the layer's GPU-assisted validation on or off ([`InstanceOptions::gpu_assisted`]).
    pub fn with_gpu_assisted(mut self, gpu_assisted: bool) -> Self {
        self.gpu_assisted = gpu_assisted;
        self
    }

    /// With `robustBufferAccess2` on or off ([`InstanceOptions::robust_buffers`]).
    pub fn with_robust_buffers(mut self, robust_buffers: bool) -> Self {
        self.robust_buffers = robust_buffers;
        self
    }

    /// Validation as the environment asks: `VKSHADE_VALIDATION=1` (or `true`) for the layer,
    /// `VKSHADE_VALIDATION=gpu` for the layer with GPU-assisted validation;
    /// `VKSHADE_ROBUST_BUFFERS=1` for [`InstanceOptions::robust_buffers`].
    pub fn from_env() -> Self {
        let (validation, gpu_assisted) = validation_from_env();
        InstanceOptions {
            validation,
            echo_validation: true,
            gpu_assisted,
            robust_buffers: robust_buffers_from_env(),
        }
    }
}

/// `VKSHADE_VALIDATION`: (the layer, its GPU-assisted validation).
pub fn validation_from_env() -> (bool, bool) {
    match std::env::var("VKSHADE_VALIDATION").as_deref() {
        Ok("1" | "true") => (true, false),
        Ok("gpu") => (true, true),
        _ => (false, false),
    }
}

/// `VKSHADE_ROBUST_BUFFERS=1` (or `true`).
pub fn robust_buffers_from_env() -> bool {
    std::env::var("VKSHADE_ROBUST_BUFFERS").is_ok_and(|v| v == "1" || v == "true")
}

/// The loader and a headless instance (no surface, no window system).
pub struct Instance {
    /// Keeps the loader library loaded for as long as the instance lives.
    _entry: ash::Entry,
    pub(crate) raw: ash::Instance,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    /// Shared so that its address, handed to the messenger, never moves, and so that a caller can
    /// keep it past the instance's end (the layer reports leaked objects while the device and the
    /// instance are destroyed): see [`Instance::validation_log_handle`].
    log: Arc<ValidationLog>,
    /// A warning for the user (the validation layer, or its GPU-assisted mode, was asked for
    /// but is missing).
    pub warning: Option<String>,
    /// The layer's GPU-assisted validation is on.
    gpu_assisted: bool,
    /// Devices enable `robustBufferAccess2` ([`InstanceOptions::robust_buffers`]).
    pub(crate) robust_buffers: bool,
}

impl Instance {
    pub fn new(options: &InstanceOptions) -> Result<Instance, GpuError> {
        if let Some(message) = super::fault::configuration_error() {
            return Err(GpuError::Environment(message));
        }
        // SAFETY: loading the system's Vulkan loader runs its initialisation code; that is the
        // documented way to use it. `VKSHADE_VULKAN_LIBRARY` names another loader file.
        let entry = unsafe {
            match std::env::var_os("VKSHADE_VULKAN_LIBRARY") {
                Some(path) => ash::Entry::load_from(&path),
                None => ash::Entry::load(),
            }
        }
        .map_err(|e| GpuError::NoLoader(e.to_string()))?;

        let mut warning = None;
        let mut layers: Vec<*const i8> = Vec::new();
        let mut extensions: Vec<*const i8> = Vec::new();
        if options.validation {
            // SAFETY: plain queries of the loader.
            let available =
                unsafe { entry.enumerate_instance_layer_properties() }.unwrap_or_default();
            let has_layer = available
                .iter()
                .any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER));
            if has_layer {
                layers.push(VALIDATION_LAYER.as_ptr());
                extensions.push(ash::ext::debug_utils::NAME.as_ptr());
            } else {
                warning = Some(
                    "validation was requested but VK_LAYER_KHRONOS_validation is not installed \
                     (Debian/Ubuntu: apt-get install vulkan-validationlayers); continuing without it"
                        .to_string(),
                );
            }
        }
        let validating = !layers.is_empty();
        // GPU-assisted validation is one of VK_EXT_validation_features' features, an extension
        // the layer itself provides.
        let offers_features = validating && {
            // SAFETY: a plain query of the loader.
            unsafe { entry.enumerate_instance_extension_properties(Some(VALIDATION_LAYER)) }
                .unwrap_or_default()
                .iter()
                .any(|e| e.extension_name_as_c_str() == Ok(ash::ext::validation_features::NAME))
        };
        if offers_features {
            extensions.push(ash::ext::validation_features::NAME.as_ptr());
        }
        let gpu_assisted = options.gpu_assisted && offers_features;
        if options.gpu_assisted && validating && !offers_features {
            warning = Some(
                "GPU-assisted validation was requested but the validation layer does not offer \
                 VK_EXT_validation_features; continuing with its other checks"
                    .to_string(),
            );
        }

        let log = Arc::new(ValidationLog {
            echo: options.echo_validation,
            ..Default::default()
        });
        let mut debug_info = vk::DebugUtilsMessengerCreateInfoEXT::default()
            .message_severity(
                vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                    | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
            )
            .message_type(
                vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                    | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                    | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
            )
            .pfn_user_callback(Some(debug_callback))
            .user_data(Arc::as_ptr(&log) as *mut c_void);
        let mut enabled_features = vec![vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        if gpu_assisted {
            // The reserved slot: the layer binds its own descriptor set at the last index.
            enabled_features.extend([
                vk::ValidationFeatureEnableEXT::GPU_ASSISTED,
                vk::ValidationFeatureEnableEXT::GPU_ASSISTED_RESERVE_BINDING_SLOT,
            ]);
        }
        let mut validation_features =
            vk::ValidationFeaturesEXT::default().enabled_validation_features(&enabled_features);

        let app = vk::ApplicationInfo::default()
            .application_name(c"vkshade")
            .engine_name(c"vkshade")
            .api_version(vk::API_VERSION_1_3);
        let mut create_info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layers)
            .enabled_extension_names(&extensions);
        if validating {
            // Also catches problems in vkCreateInstance/vkDestroyInstance themselves.
            create_info = create_info
                .push_next(&mut debug_info)
                .push_next(&mut validation_features);
        }
        // SAFETY: every pointer in `create_info` outlives the call.
        let raw =
            unsafe { entry.create_instance(&create_info, None) }.map_err(
                |result| match result {
                    vk::Result::ERROR_INCOMPATIBLE_DRIVER => GpuError::NoDevice,
                    result => GpuError::vk("vkCreateInstance", result),
                },
            )?;

        let debug = if validating {
            let loader = ash::ext::debug_utils::Instance::new(&entry, &raw);
            // SAFETY: the instance is valid and `log` outlives the messenger (see Drop).
            match unsafe { loader.create_debug_utils_messenger(&debug_info, None) } {
                Ok(messenger) => Some((loader, messenger)),
                Err(result) => {
                    // SAFETY: nothing else was created from the instance yet.
                    unsafe { raw.destroy_instance(None) };
                    return Err(GpuError::vk("vkCreateDebugUtilsMessengerEXT", result));
                }
            }
        } else {
            None
        };
        Ok(Instance {
            _entry: entry,
            raw,
            debug,
            log,
            warning,
            gpu_assisted,
            robust_buffers: options.robust_buffers,
        })
    }

    /// Whether the validation layer is active.
    pub fn validating(&self) -> bool {
        self.debug.is_some()
    }

    /// Whether the layer's GPU-assisted validation is on ([`InstanceOptions::gpu_assisted`]).
    pub fn gpu_assisted(&self) -> bool {
        self.debug.is_some() && self.gpu_assisted
    }

    /// What the validation layer reported so far.
    pub fn validation_log(&self) -> &ValidationLog {
        &self.log
    }

    /// The validation log, to read after the instance is gone: what the layer said while the
    /// device and the instance were destroyed (objects that were never destroyed: leaks) is only
    /// there then.
    pub fn validation_log_handle(&self) -> Arc<ValidationLog> {
        self.log.clone()
    }

    pub(crate) fn physical_devices(&self) -> Result<Vec<vk::PhysicalDevice>, GpuError> {
        // SAFETY: the instance is valid.
        unsafe { self.raw.enumerate_physical_devices() }.vk("vkEnumeratePhysicalDevices")
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: every device made from this instance holds an `Arc<Instance>` and is gone.
        unsafe {
            if let Some((loader, messenger)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            self.raw.destroy_instance(None);
        }
    }
}
