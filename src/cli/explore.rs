//! `vkshade explore`: the arguments, and the lines printed when the server is up.

use std::path::PathBuf;

use vkshade::explore::{
    DEFAULT_CLIENT_TIMEOUT, DEFAULT_GPU_TIMEOUT, DEFAULT_SHADER_MEMORY, ExploreError,
    ExploreOptions, Server,
};

pub const EXPLORE_HELP: &str = "\
The server prints its URL: open it in a browser on the same machine. The page has sliders for
the material, the lights, the ambient light, the mesh and the shading method, a split view of two
methods, the per-term images, a pixel probe (click the image) that shows the equation's numbers
from the f64 reference beside the GPU's, and a GLSL editor whose shader can shade the view and be
graded. Its JSON interface (README, \"vkshade explore\"): GET /api/scene; POST /api/render (scene
overrides with the TOML's keys -> PNG, the frame time in X-Frame-Time-Ms), /api/probe,
/api/compile, /api/grade, /api/save. /?scene=NAME opens the page on a scene of the scene folders
(--scenes; by default the start scene's folder and scenes/ of the current directory).

Safety: it listens on 127.0.0.1 unless --listen says otherwise, answers only requests whose Host
is one of its names (localhost, 127.0.0.1, [::1], the address it listens on; on 0.0.0.0 also this
machine's addresses and host name; and each --allow-host), refuses POSTs from other origins,
closes connections whose client is slower than --client-timeout, reads no file because of a
request, and gives up on a GPU submission after --gpu-timeout seconds: that request fails, and the
server replaces its renderer process (which stops the shader) so that the next request works.
Ctrl-C stops it.

Examples:
  vkshade explore                                 the example sphere, on a free port
  vkshade explore scenes/meshes.toml --port 8080
  vkshade explore --port 8080    then http://127.0.0.1:8080/?scene=gallery/toon_sphere.toml
                                 loads that scene of scenes/ (the course pages link there)
  vkshade explore --listen 0.0.0.0 --port 8080    reachable from other machines (trusted networks)
  vkshade explore --listen 0.0.0.0 --allow-host lab-pc.example.org    … by that name too";

#[derive(clap::Args)]
pub struct ExploreArgs {
    /// The scene to start from (default: the example sphere, scenes/sphere.toml, built in).
    scene: Option<PathBuf>,
    /// The port to listen on (default: a free one, printed with the URL).
    #[arg(long)]
    port: Option<u16>,
    /// The address to listen on, with or without a port (default: 127.0.0.1, this machine only).
    #[arg(long, value_name = "ADDR")]
    listen: Option<String>,
    /// Give up on a GPU submission after this many seconds (a shader with an endless loop): that
    /// request fails, and a new renderer process opens the device for the next.
    #[arg(long, value_name = "SECONDS", default_value_t = DEFAULT_GPU_TIMEOUT.as_secs(),
          value_parser = clap::value_parser!(u64).range(1..=600))]
    gpu_timeout: u64,
    /// Also answer requests whose Host (and POSTs whose Origin) is NAME, a host name or an IP
    /// address (repeatable): the name other machines reach this one by, behind a proxy say.
    #[arg(long = "allow-host", value_name = "NAME")]
    allow_host: Vec<String>,
    /// Close a connection whose client takes longer than this for a request's header, for its
    /// body, or to read the answer, or that sits idle between requests this long.
    #[arg(long, value_name = "SECONDS", default_value_t = DEFAULT_CLIENT_TIMEOUT.as_secs(),
          value_parser = clap::value_parser!(u64).range(1..=3600))]
    client_timeout: u64,
    /// Replace the renderer process once students' shaders compiled in it hold this many MiB
    /// (a compiled module lives as long as its process).
    #[arg(long, value_name = "MIB", hide = true,
          default_value_t = DEFAULT_SHADER_MEMORY >> 20,
          value_parser = clap::value_parser!(u64).range(1..=65536))]
    shader_memory_mib: u64,
    /// A folder whose scene files the page may load while the server runs, by their name
    /// relative to it: `http://127.0.0.1:PORT/?scene=gallery/toon_sphere.toml` (repeatable;
    /// default: the start scene's folder and scenes/ of the current directory). Nothing outside
    /// these folders can be loaded.
    #[arg(long = "scenes", value_name = "DIR")]
    scenes: Vec<PathBuf>,
    /// Where the probe's links to the course pages lead: a URL that a page's file name
    /// (specular.md) follows (default: the pages this server serves, at /docs/).
    #[arg(long, value_name = "URL")]
    docs: Option<String>,
    /// Pick the Vulkan device whose name contains this (case-insensitive).
    #[arg(long, value_name = "NAME")]
    device: Option<String>,
    /// Print only the page's URL (one line on stdout, for scripts) and errors: no banner, no line
    /// per request.
    #[arg(short, long)]
    quiet: bool,
    /// Run as the server's renderer process (its options and requests on stdin; the server starts
    /// it).
    #[arg(long, hide = true)]
    worker: bool,
}

pub fn explore(args: ExploreArgs) -> anyhow::Result<()> {
    let mut options = ExploreOptions::default();
    options.scene = args.scene;
    options.listen = args.listen;
    options.port = args.port.unwrap_or(0);
    options.device = args.device;
    options.gpu_timeout = std::time::Duration::from_secs(args.gpu_timeout);
    options.allow_hosts = args.allow_host;
    options.client_timeout = std::time::Duration::from_secs(args.client_timeout);
    options.shader_memory = args.shader_memory_mib << 20;
    options.log_requests = !args.quiet;
    options.scene_folders = args.scenes;
    options.docs = args.docs;
    if args.worker {
        return Ok(vkshade::explore::run_worker()?);
    }
    let server = Server::start(&options).map_err(|e| match e {
        ExploreError::BadAddress(_) => anyhow::anyhow!("--listen {e}"),
        e => e.into(),
    })?;
    if args.quiet {
        super::out(&server.url());
    } else {
        super::out(&format!(
            "vkshade explore: {} on {}",
            server.scene_label(),
            server.device()
        ));
        super::out(&format!(
            "open {} in a browser (Ctrl-C stops the server)",
            server.url()
        ));
    }
    server.serve()?;
    Ok(())
}
