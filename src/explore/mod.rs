//! `vkshade explore`: the lighting equation live in a browser.
//!
//! A local HTTP server (hyper) serves one page — plain HTML, CSS and JavaScript embedded in
//! the binary ([`page`]), nothing fetched from elsewhere — and a small JSON interface that the
//! page, tests and scripts use:
//!
//! | request | answer |
//! |---|---|
//! | `GET /` (`/?scene=NAME`) | the page (which then loads that scene of the scene folders) |
//! | `GET /docs/PAGE.md` | a course page, the Markdown embedded in the binary (the probe links to them) |
//! | `GET /api/scene` (`?scene=NAME`) | the start scene (or that one): its TOML as JSON, every value resolved, the shaders to start from |
//! | `POST /api/render` | scene overrides (the TOML's keys) → `image/png`, the frame time in `X-Frame-Time-Ms` |
//! | `POST /api/probe` | `{"x", "y"}` and overrides → the equation at that pixel, term by term |
//! | `POST /api/compile` | `{"stage", "source"}` → `{"ok": true}` or the diagnostics with their lines |
//! | `POST /api/grade` | `{"frag", "vert", "pipeline"}` → `vkshade grade`'s verdicts and difference images |
//! | `POST /api/save` | overrides → the scene as TOML that `vkshade render` renders the same |
//!
//! Bad requests get a 4xx status and `{"error": "one line"}`; every request is logged on one
//! line on stderr. Since it is a server: it binds 127.0.0.1 unless told otherwise, refuses a
//! `Host` that is not one of its names (DNS rebinding) and a `POST` from another origin, bounds
//! what and how long each client may send (`http.rs`), reads no file because of a request
//! (`document.rs`), and survives a shader that never ends (`engine.rs`).

mod api;
mod diagnostics;
mod document;
mod engine;
mod http;
mod images;
pub mod page;
mod probe;
mod process;
mod scenes;
mod worker;

use std::ffi::OsString;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

pub use document::{MAX_IMAGE_SIZE, MAX_OBJECTS, MAX_TRIANGLES, key_path_at};

/// The largest request body, in bytes; a larger one is refused with 413.
pub const MAX_BODY: usize = 1 << 20;

/// How long a GPU submission may take by default before the request fails and the device is
/// reopened.
pub const DEFAULT_GPU_TIMEOUT: Duration = Duration::from_secs(10);

/// How long a client may take by default to send a request's head, its body, or to go on
/// reading an answer; and how long a connection may sit idle between requests.
pub const DEFAULT_CLIENT_TIMEOUT: Duration = Duration::from_secs(30);

/// How many connections are served at once by default (browsers open at most 6 to a server).
pub const DEFAULT_MAX_CONNECTIONS: usize = 128;

/// How many bytes of compiled students' shaders a renderer process holds before the server
/// replaces it (by default): a compiled module lives as long as its process (pipelines refer to
/// modules as `&'static`, see `user_shader`), so a new process is what frees them.
pub const DEFAULT_SHADER_MEMORY: u64 = 64 << 20;

/// What `vkshade explore` was asked for.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct ExploreOptions {
    /// The scene to start from; `None`: the example sphere (`scenes/sphere.toml`, built in).
    pub scene: Option<PathBuf>,
    /// The address to listen on (`127.0.0.1` by default), optionally with a port.
    pub listen: Option<String>,
    /// The port (0: any free one), unless `listen` names one.
    pub port: u16,
    /// The Vulkan device whose name contains this.
    pub device: Option<String>,
    /// How long one GPU submission may take.
    pub gpu_timeout: Duration,
    /// Names (or addresses) that the `Host` and `Origin` checks accept besides the loopback
    /// names, the listening address and, listening on every address, this machine's own.
    pub allow_hosts: Vec<String>,
    /// How long a client may take for a request's head, its body, a stalled write of the
    /// answer, or sit idle between requests.
    pub client_timeout: Duration,
    /// Connections served at once.
    pub max_connections: usize,
    /// Bytes of compiled students' shaders after which the renderer process is replaced.
    pub shader_memory: u64,
    /// The program run as the renderer process, as `PROGRAM explore --worker`, which then reads
    /// its options and requests on stdin ([`run_worker`]; default: this executable, vkshade's
    /// command line).
    pub program: Option<PathBuf>,
    /// Print one line on stderr per request answered (`vkshade explore --quiet` turns it off).
    pub log_requests: bool,
    /// The folders whose scenes the page may load by name (`/?scene=gallery/X.toml`); empty:
    /// the start scene's folder and `scenes/` of the current directory, where they exist.
    pub scene_folders: Vec<PathBuf>,
    /// Where the probe's links to the course pages lead: a URL prefix that a page's file name
    /// (`specular.md`) and its anchor follow; `None`: the pages this server serves at `/docs/`.
    pub docs: Option<String>,
}

impl Default for ExploreOptions {
    fn default() -> Self {
        ExploreOptions {
            scene: None,
            listen: None,
            port: 0,
            device: None,
            gpu_timeout: DEFAULT_GPU_TIMEOUT,
            allow_hosts: Vec::new(),
            client_timeout: DEFAULT_CLIENT_TIMEOUT,
            max_connections: DEFAULT_MAX_CONNECTIONS,
            shader_memory: DEFAULT_SHADER_MEMORY,
            program: None,
            log_requests: true,
            scene_folders: Vec::new(),
            docs: None,
        }
    }
}

/// Why the server could not start.
#[derive(Debug, thiserror::Error)]
pub enum ExploreError {
    #[error("{0}")]
    Scene(String),
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
    #[error("{0}: not an IP address (such as 127.0.0.1, 0.0.0.0 or ::1), with or without a port")]
    BadAddress(String),
    #[error("cannot listen on {address}: {message}")]
    Listen {
        address: SocketAddr,
        message: String,
    },
    /// The renderer process could not start (its own words: the scene's error, say).
    #[error("{0}")]
    Renderer(String),
}

/// A request that cannot be answered: an HTTP status and a one-line message.
#[derive(Debug, Clone, PartialEq)]
pub struct ApiError {
    pub status: u16,
    pub message: String,
}

impl ApiError {
    pub fn new(status: u16, message: impl Into<String>) -> ApiError {
        let message: String = message.into();
        // One line, whatever the cause wrote.
        let message = message.split_whitespace().collect::<Vec<_>>().join(" ");
        ApiError { status, message }
    }
    pub fn bad_request(message: impl Into<String>) -> ApiError {
        ApiError::new(400, message)
    }
    pub fn forbidden(message: impl Into<String>) -> ApiError {
        ApiError::new(403, message)
    }
    pub fn not_found(message: impl Into<String>) -> ApiError {
        ApiError::new(404, message)
    }
    pub fn method_not_allowed(message: impl Into<String>) -> ApiError {
        ApiError::new(405, message)
    }
    pub fn too_large(message: impl Into<String>) -> ApiError {
        ApiError::new(413, message)
    }
    /// A shader that failed on the GPU (did not finish in time): the request's fault.
    pub fn unprocessable(message: impl Into<String>) -> ApiError {
        ApiError::new(422, message)
    }
    pub fn internal(message: impl Into<String>) -> ApiError {
        ApiError::new(500, message)
    }
    /// The GPU failed (a wait timed out, or the device was lost); the device has been reopened.
    pub fn gpu_failed(message: impl Into<String>) -> ApiError {
        ApiError::new(504, message)
    }
    pub fn unavailable(message: impl Into<String>) -> ApiError {
        ApiError::new(503, message)
    }

    /// The body of the answer: `{"error": "…"}`.
    pub fn json(&self) -> String {
        serde_json::json!({ "error": self.message }).to_string()
    }
}

/// What the renderer process's request handlers share.
struct WorkerState {
    start: Arc<document::StartScene>,
    /// The scenes of the scene folders, which a request may name instead.
    scenes: scenes::Scenes,
    /// [`ExploreOptions::docs`].
    docs: Option<String>,
    engine: Mutex<engine::Engine>,
}

/// What the server's threads share.
struct State {
    renderer: process::RenderProcess,
    /// `Host` values (and origins, after `http://`) that are this server.
    hosts: http::Hosts,
    /// [`ExploreOptions::log_requests`].
    log_requests: bool,
}

/// A started server: bound, with its renderer process ready (the scene loaded, the device open).
pub struct Server {
    listener: std::net::TcpListener,
    state: Arc<State>,
    address: SocketAddr,
    limits: http::Limits,
    hello: process::Hello,
}

impl Server {
    /// Binds the address and starts the renderer process, which loads the scene and opens the
    /// device.
    pub fn start(options: &ExploreOptions) -> Result<Server, ExploreError> {
        let address = listen_address(options.listen.as_deref(), options.port)?;
        let listen_error = |e: std::io::Error| ExploreError::Listen {
            address,
            message: e.to_string(),
        };
        let listener = std::net::TcpListener::bind(address).map_err(listen_error)?;
        listener.set_nonblocking(true).map_err(listen_error)?;
        let address = listener.local_addr().unwrap_or(address);
        let program = match &options.program {
            Some(program) => program.clone(),
            None => std::env::current_exe()
                .map_err(|e| ExploreError::Renderer(format!("cannot find this program: {e}")))?,
        };
        let args: Vec<OsString> = vec!["explore".into(), "--worker".into()];
        let seconds = options.gpu_timeout.as_secs().max(1);
        let scene_folders = if options.scene_folders.is_empty() {
            scenes::default_folders(options.scene.as_deref())
        } else {
            options
                .scene_folders
                .iter()
                .map(|f| {
                    scenes::SceneFolder::new(f)
                        .map_err(|e| ExploreError::Scene(format!("--scenes {e}")))
                })
                .collect::<Result<Vec<_>, _>>()?
        };
        let worker = worker::WorkerOptions {
            scene: options.scene.clone(),
            scene_folders,
            docs: options.docs.clone(),
            device: options.device.clone(),
            gpu_timeout_s: seconds,
            shader_memory: options.shader_memory,
        };
        // A grade is eight renders; beyond this the renderer process is taken for stuck (in a
        // shader compiler, say) and replaced.
        let backstop = Duration::from_secs(seconds * 10 + 60);
        let (renderer, hello) =
            process::RenderProcess::start(program, args, worker.to_json(), backstop)
                .map_err(ExploreError::Renderer)?;
        Ok(Server {
            listener,
            state: Arc::new(State {
                renderer,
                hosts: http::Hosts::of_this_machine(address, &options.allow_hosts),
                log_requests: options.log_requests,
            }),
            address,
            limits: http::Limits {
                client_timeout: options.client_timeout,
                max_connections: options.max_connections,
            },
            hello,
        })
    }

    /// The address the server listens on (with the port it got).
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    /// The page's URL.
    pub fn url(&self) -> String {
        let ip = self.address.ip();
        let host = match ip {
            _ if ip.is_unspecified() => "127.0.0.1".to_string(),
            IpAddr::V6(v6) => format!("[{v6}]"),
            IpAddr::V4(v4) => v4.to_string(),
        };
        format!("http://{host}:{}/", self.address.port())
    }

    /// The scene served, as named on the command line.
    pub fn scene_label(&self) -> &str {
        &self.hello.label
    }

    /// The Vulkan device in words.
    pub fn device(&self) -> &str {
        &self.hello.device
    }

    /// Answers requests until the process ends (or fails to start serving: no runtime).
    pub fn serve(self) -> Result<(), ExploreError> {
        let address = self.address;
        let failed = move |e: std::io::Error| ExploreError::Listen {
            address,
            message: e.to_string(),
        };
        // One thread for every connection's I/O; the requests to the renderer process, which
        // block, run on the runtime's blocking threads.
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_io()
            .enable_time()
            .build()
            .map_err(failed)?;
        let Server {
            listener,
            state,
            limits,
            ..
        } = self;
        runtime.block_on(async move {
            let listener = tokio::net::TcpListener::from_std(listener).map_err(failed)?;
            http::serve(listener, state, limits).await;
            Ok(())
        })
    }
}

/// The renderer process (`vkshade explore --worker`): reads what to open from stdin, then answers
/// the server's requests on stdin and stdout until stdin ends.
pub fn run_worker() -> Result<(), ExploreError> {
    worker::run()
}

/// `--listen` and `--port` as a socket address: 127.0.0.1 unless told otherwise.
fn listen_address(listen: Option<&str>, port: u16) -> Result<SocketAddr, ExploreError> {
    let Some(listen) = listen else {
        return Ok(SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), port));
    };
    if let Ok(address) = listen.parse::<SocketAddr>() {
        return Ok(address);
    }
    let bare = listen.trim_start_matches('[').trim_end_matches(']');
    bare.parse::<IpAddr>()
        .map(|ip| SocketAddr::new(ip, port))
        .map_err(|_| ExploreError::BadAddress(listen.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn listen_addresses() {
        assert_eq!(
            listen_address(None, 8080).unwrap(),
            "127.0.0.1:8080".parse().unwrap()
        );
        assert_eq!(
            listen_address(Some("0.0.0.0"), 5).unwrap(),
            "0.0.0.0:5".parse().unwrap()
        );
        assert_eq!(
            listen_address(Some("::1"), 5).unwrap(),
            "[::1]:5".parse().unwrap()
        );
        assert_eq!(
            listen_address(Some("127.0.0.1:9"), 5).unwrap(),
            "127.0.0.1:9".parse().unwrap()
        );
        assert!(matches!(
            listen_address(Some("example.com"), 5),
            Err(ExploreError::BadAddress(_))
        ));
    }

    #[test]
    fn errors_are_one_line_json() {
        let e = ApiError::bad_request("a\nb  c");
        assert_eq!(e.json(), r#"{"error":"a b c"}"#);
    }
}
