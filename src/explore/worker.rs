//! The renderer process's side (`vkshade explore --worker`): it loads the scene, opens the
//! device, says hello on stdout, then answers the server's requests from stdin, one at a time,
//! until stdin ends. See [`super::process`].

use std::io::Write;
use std::sync::Mutex;

use serde_json::json;

use super::document::StartScene;
use super::engine::Engine;
use super::process::{read_message, write_message};
use super::{ExploreError, ExploreOptions, WorkerState, api};
use crate::gpu::InstanceOptions;

/// Serves the server's requests on stdin and stdout. A scene or device that cannot be opened is
/// reported to the server (which reports it to the user), and is an error here only when even
/// that cannot be done.
pub fn run(options: &ExploreOptions) -> Result<(), ExploreError> {
    let mut stdout = std::io::stdout().lock();
    let state = match open(options) {
        Ok(state) => state,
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
    let mut stdin = std::io::stdin().lock();
    // The server ends this process when it wants another; the end of stdin ends it too.
    while let Ok(Some((header, body))) = read_message(&mut stdin) {
        let method = header["method"].as_str().unwrap_or_default();
        let path = header["path"].as_str().unwrap_or_default();
        let mut reply = api::handle(&state, method, path, &body);
        reply.abandon = lock_engine(&state).abandoned();
        let (header, body) = reply.into_message();
        if write_message(&mut stdout, header, &body).is_err() {
            break;
        }
    }
    let _ = stdout.flush();
    Ok(())
}

fn open(options: &ExploreOptions) -> Result<WorkerState, ExploreError> {
    let start = match &options.scene {
        Some(path) => StartScene::load(path).map_err(ExploreError::Scene)?,
        None => StartScene::example(),
    };
    let engine = Engine::open(
        InstanceOptions::from_env(),
        options.device.clone(),
        options.gpu_timeout,
    )?;
    Ok(WorkerState {
        start,
        engine: Mutex::new(engine),
    })
}

fn lock_engine(state: &WorkerState) -> std::sync::MutexGuard<'_, Engine> {
    state.engine.lock().unwrap_or_else(|e| e.into_inner())
}
