//! The GPU side of the renderer process: one device and renderer, and students' shaders compiled
//! from the request's text.
//!
//! Every submission waits at most the server's GPU timeout. A wait that times out (a shader with
//! an endless loop) or a lost device fails that request and marks the engine
//! [`abandoned`](Engine::abandoned): its device may still be running the shader (lavapipe cannot
//! cancel a draw), so the server ends this process, which stops that work, and starts another,
//! which opens the device anew ([`super::process`]).

use std::collections::HashMap;
use std::time::Duration;

use super::ApiError;
use crate::gpu::shaders::ShaderStage;
use crate::gpu::{Device, GpuError, InstanceOptions};
use crate::render::{Frame, RenderError, RenderOptions, Renderer};
use crate::scene::Scene;
use crate::user_shader::{StageOverrides, UserShader, UserShaderError};

/// At most this many compiled shaders are remembered (by their text) …
const SHADER_CACHE: usize = 64;
/// … holding at most this many bytes of source text, modules and messages.
const SHADER_CACHE_BYTES: usize = 16 << 20;
/// After this many different sets of students' stages the renderer is made anew, which frees
/// their pipelines (vkshade's own are made again on first use).
const USER_PIPELINE_SETS: usize = 16;

/// The device, the renderer and what was compiled for it.
pub struct Engine {
    instance: InstanceOptions,
    device_name: Option<String>,
    timeout: Duration,
    renderer: Option<Renderer>,
    /// "llvmpipe (…)": the device in words.
    description: String,
    /// Compiled shaders by their text.
    shaders: ShaderCache,
    /// Bytes of the modules compiled in this process, which stay until it ends.
    compiled: u64,
    /// Students' stage sets the current renderer has pipelines for.
    user_sets: Vec<StageOverrides>,
    /// A submission did not finish (or the device was lost): this device cannot be used again.
    abandoned: bool,
}

impl Engine {
    /// Opens the device (`device_name`: the one whose name contains it); submissions wait at most
    /// `timeout`.
    pub fn open(
        instance: InstanceOptions,
        device_name: Option<String>,
        timeout: Duration,
    ) -> Result<Engine, GpuError> {
        let mut engine = Engine {
            instance,
            device_name,
            timeout,
            renderer: None,
            description: String::new(),
            shaders: ShaderCache::default(),
            compiled: 0,
            user_sets: Vec::new(),
            abandoned: false,
        };
        engine.reopen()?;
        Ok(engine)
    }

    /// Whether a submission timed out or the device was lost: the process must end, and a new
    /// one open the device.
    pub fn abandoned(&self) -> bool {
        self.abandoned
    }

    /// Bytes of the students' modules compiled in this process (see `user_shader`: they stay
    /// until the process ends).
    pub fn compiled_bytes(&self) -> u64 {
        self.compiled
    }

    /// The device in words.
    pub fn description(&self) -> &str {
        &self.description
    }

    fn reopen(&mut self) -> Result<(), GpuError> {
        // A hung device's objects stay alive (leaked) when the renderer goes: see gpu::Device.
        self.renderer = None;
        self.user_sets.clear();
        let device = Device::open(&self.instance, self.device_name.as_deref())?;
        device.set_submit_timeout(self.timeout);
        self.description = device.description();
        self.renderer = Some(Renderer::new(&device)?);
        Ok(())
    }

    /// Runs `work` on the renderer. A failed GPU wait or a lost device abandons the engine; a
    /// validation message (with `VKSHADE_VALIDATION=1`) fails the request.
    fn run<T>(
        &mut self,
        work: impl FnOnce(&mut Renderer) -> Result<T, RenderError>,
    ) -> Result<T, ApiError> {
        if self.abandoned {
            return Err(ApiError::unavailable(
                "the device was abandoned after a GPU failure",
            ));
        }
        if self.renderer.is_none() {
            self.reopen()
                .map_err(|e| ApiError::unavailable(format!("no Vulkan device: {e}")))?;
        }
        let renderer = self.renderer.as_mut().expect("opened above");
        let log = renderer.device().instance.validation_log_handle();
        let before = log.messages().len();
        let result = work(renderer);
        let messages = log.messages();
        if messages.len() > before {
            for message in &messages[before..] {
                eprintln!("vkshade explore: validation: {}", one_line(message));
            }
            return Err(ApiError::internal(format!(
                "the Vulkan validation layer reported {} message(s), the first: {}",
                messages.len() - before,
                one_line(&messages[before])
            )));
        }
        match result {
            Ok(value) => Ok(value),
            Err(RenderError::Gpu(error)) if abandons_device(&error) => {
                self.abandoned = true;
                Err(ApiError::gpu_failed(error.to_string()))
            }
            Err(error) => Err(render_error(error)),
        }
    }

    /// Renders one frame of `scene`.
    pub fn render(&mut self, scene: &Scene, options: RenderOptions) -> Result<Frame, ApiError> {
        if let Some(stages) = options.user_stages {
            self.note_user_stages(stages);
        }
        self.run(|renderer| renderer.render_frame(scene, options))
    }

    /// Runs `work` (several renders, say) on the renderer, with the same recovery as
    /// [`render`](Self::render).
    pub fn with_renderer<T>(
        &mut self,
        stages: Option<StageOverrides>,
        work: impl FnOnce(&mut Renderer) -> Result<T, RenderError>,
    ) -> Result<T, ApiError> {
        if let Some(stages) = stages {
            self.note_user_stages(stages);
        }
        self.run(work)
    }

    /// Makes the renderer anew when it holds pipelines for too many students' shaders.
    fn note_user_stages(&mut self, stages: StageOverrides) {
        if self.user_sets.contains(&stages) {
            return;
        }
        if self.user_sets.len() >= USER_PIPELINE_SETS
            && let Some(renderer) = self.renderer.take()
        {
            let device = renderer.device().clone();
            drop(renderer);
            self.user_sets.clear();
            // A renderer that cannot be made now is made (with a new device) by the next run.
            self.renderer = Renderer::new(&device).ok();
        }
        self.user_sets.push(stages);
    }

    /// A student's stage compiled from `source` (remembered by its text: compiling the same text
    /// again costs nothing).
    pub fn compile(
        &mut self,
        stage: ShaderStage,
        source: &str,
    ) -> Result<UserShader, UserShaderError> {
        if let Some(compiled) = self.shaders.get(stage, source) {
            return compiled;
        }
        let name = match stage {
            ShaderStage::Vertex => SOURCE_NAMES.0,
            _ => SOURCE_NAMES.1,
        };
        let compiled = UserShader::compile_source(name, source, stage);
        if let Ok(shader) = &compiled {
            self.compiled = self.compiled.saturating_add(shader.held_bytes() as u64);
        }
        self.shaders.insert(stage, source, compiled.clone());
        compiled
    }
}

/// Compile results by (is a vertex stage, source text), at most [`SHADER_CACHE`] of them and
/// [`SHADER_CACHE_BYTES`] in all (forgotten all at once beyond).
#[derive(Default)]
struct ShaderCache {
    entries: HashMap<(bool, String), Result<UserShader, UserShaderError>>,
    bytes: usize,
}

impl ShaderCache {
    fn get(&self, stage: ShaderStage, source: &str) -> Option<Result<UserShader, UserShaderError>> {
        self.entries
            .get(&(stage == ShaderStage::Vertex, source.to_string()))
            .cloned()
    }

    fn insert(
        &mut self,
        stage: ShaderStage,
        source: &str,
        compiled: Result<UserShader, UserShaderError>,
    ) {
        let size = source.len()
            + match &compiled {
                Ok(shader) => shader.held_bytes(),
                Err(e) => e.to_string().len(),
            };
        if self.entries.len() >= SHADER_CACHE
            || self.bytes.saturating_add(size) > SHADER_CACHE_BYTES
        {
            self.entries.clear();
            self.bytes = 0;
        }
        // One larger than the whole cache is not remembered.
        if size <= SHADER_CACHE_BYTES {
            self.bytes += size;
            self.entries
                .insert((stage == ShaderStage::Vertex, source.to_string()), compiled);
        }
    }
}

/// What a submitted vertex and fragment stage are called in messages.
pub const SOURCE_NAMES: (&str, &str) = ("shader.vert", "shader.frag");

/// Whether a failure leaves the device unusable: a wait that timed out (the GPU may still be
/// running it) or a lost device.
fn abandons_device(error: &GpuError) -> bool {
    matches!(error, GpuError::Timeout(..)) || error.is_device_lost()
}

/// A render error as a request's answer: the request's fault (400) or the server's (500).
fn render_error(error: RenderError) -> ApiError {
    match error {
        e @ (RenderError::AovUnsupported { .. } | RenderError::AovWithUserShader(_)) => {
            ApiError::bad_request(format!("aov: {e}"))
        }
        e @ (RenderError::ImageTooLarge { .. }
        | RenderError::TooLarge { .. }
        | RenderError::OutOfMemory { .. }
        | RenderError::SamplesUnsupported(_)
        | RenderError::InvalidScene(_)) => ApiError::bad_request(e.to_string()),
        other => ApiError::internal(other.to_string()),
    }
}

/// A validation message on one line.
fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}
