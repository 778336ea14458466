//! The renderer process's side (`vkshade explore --worker`): it reads its options (the first
//! message on stdin), loads the scene, opens the device, says hello on stdout, then answers the
//! server's requests from stdin, one at a time, until stdin ends. See [`super::process`].

use std::io::Write;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Duration;

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::document::StartScene;
use super::engine::Engine;
use super::process::{read_message, write_message};
use super::scenes::{SceneFolder, Scenes};
use super::{ExploreError, WorkerState, api};
use crate::gpu::InstanceOptions;

/// What a renderer process opens: the server's first message.
#[derive(Serialize, Deserialize)]
pub struct WorkerOptions {
    /// The start scene (`None`: the example sphere).
    pub scene: Option<PathBuf>,
    /// The folders whose scenes a request may name.
    pub scene_folders: Vec<SceneFolder>,
    /// Where the probe's links to the course pages lead.
    pub docs: Option<String>,
    /// The device whose name contains this.
    pub device: Option<String>,
    /// How long a GPU submission may take, in seconds.
    pub gpu_timeout_s: u64,
    /// Bytes of compiled students' shaders after which this process asks to be replaced.
    pub shader_memory: u64,
}

impl WorkerOptions {
    pub fn to_json(&self) -> Value {
        serde_json::to_value(self).expect("plain data")
    }
}

/// Serves the server's requests on stdin and stdout. A scene or device that cannot be opened is
/// reported to the server (which reports it to the user), and is an error here only when even
/// that cannot be done.
pub fn run() -> Result<(), ExploreError> {
    let mut stdout = std::io::stdout().lock();
    let mut stdin = std::io::stdin().lock();
    let options = match read_message(&mut stdin) {
        Ok(Some((header, _))) => serde_json::from_value::<WorkerOptions>(header)
            .map_err(|e| ExploreError::Renderer(format!("the renderer's options: {e}"))),
        _ => Err(ExploreError::Renderer(
            "the renderer process was given no options".into(),
        )),
    };
    let opened = options.and_then(|options| open(&options).map(|state| (options, state)));
    let (options, state) = match opened {
        Ok(opened) => opened,
        // The server says why (with its own exit code); this process need not say it again.
        Err(e) => match write_message(&mut stdout, json!({ "failed": e.to_string() }), &[]) {
            Ok(()) => return Ok(()),
            Err(_) => return Err(e),
        },
    };
    let device = lock_engine(&state).description().to_string();
    let hello = json!({ "hello": { "label": state.start.label, "device": device } });
    if write_message(&mut stdout, hello, &[]).is_err() {
        return Ok(());
    }
    // The server ends this process when it wants another; the end of stdin ends it too.
    while let Ok(Some((header, body))) = read_message(&mut stdin) {
        let method = header["method"].as_str().unwrap_or_default();
        let path = header["path"].as_str().unwrap_or_default();
        let mut reply = api::handle(&state, method, path, &body);
        let engine = lock_engine(&state);
        reply.abandon = engine.abandoned();
        let held = engine.compiled_bytes();
        drop(engine);
        if held >= options.shader_memory {
            reply.retire = Some(held);
        }
        let (header, body) = reply.into_message();
        if write_message(&mut stdout, header, &body).is_err() {
            break;
        }
    }
    let _ = stdout.flush();
    Ok(())
}

fn open(options: &WorkerOptions) -> Result<WorkerState, ExploreError> {
    let start = match &options.scene {
        Some(path) => StartScene::load(path).map_err(ExploreError::Scene)?,
        None => StartScene::example(),
    };
    let engine = Engine::open(
        InstanceOptions::from_env(),
        options.device.clone(),
        Duration::from_secs(options.gpu_timeout_s),
    )?;
    Ok(WorkerState {
        start: std::sync::Arc::new(start),
        scenes: Scenes::new(options.scene_folders.clone()),
        docs: options.docs.clone(),
        engine: Mutex::new(engine),
    })
}

fn lock_engine(state: &WorkerState) -> std::sync::MutexGuard<'_, Engine> {
    state.engine.lock().unwrap_or_else(|e| e.into_inner())
}
