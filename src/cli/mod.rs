//! What every command shares: opening the device, checking validation, printing warnings, errors
//! and progress, usage errors in the words of the command that was run, and signals.

pub mod bench;
pub mod class;
pub mod explore;
pub mod grade;
pub mod render;
pub mod shell;
pub mod students;
pub mod study;
pub mod test;
pub mod tools;

use std::io::{IsTerminal as _, Read as _, Write as _};
use std::path::Path;
use std::sync::Arc;

use anyhow::{Context as _, bail};

use vkshade::gpu::{Device, Instance, InstanceOptions};
use vkshade::render::RenderError;
use vkshade::scene::Scene;

/// The version of the layout of every `--json` report of the command line (check, info, grade,
/// bench, render, turntable, gallery, study; `diff` has its own, `schema` 2).
pub const SCHEMA: u32 = 1;

/// Prints `line` on stderr. A closed or full stderr is ignored: the product of a command (its
/// image, its report on stdout) matters more than its diagnostics.
pub fn note(line: &str) {
    // What a message quotes of the user's is escaped where it is quoted (`vkshade::escape`); this
    // catches the rest, line by line (a compiler message keeps its source line and caret).
    let shown: Vec<_> = line.split('\n').map(vkshade::escape::escaped).collect();
    let _ = writeln!(std::io::stderr(), "vkshade: {}", shown.join("\n"));
}

/// A warning, on stderr, as every command prints them.
pub fn warn(message: &str) {
    note(&format!("warning: {message}"));
}

/// Prints `text` on stdout (the command's product: a verdict, a report, a table).
pub fn out(text: &str) {
    // Names and paths in a product line (`wrote …`, `PASS student`) are the user's: escaped.
    let shown: Vec<_> = text.split('\n').map(vkshade::escape::escaped).collect();
    let _ = writeln!(std::io::stdout(), "{}", shown.join("\n"));
}

/// Prints `value` as pretty JSON on stdout.
pub fn out_json(value: &impl serde::Serialize) -> anyhow::Result<()> {
    out(&serde_json::to_string_pretty(value)?);
    Ok(())
}

/// What a command's `--json` report says of each file it wrote.
#[derive(serde::Serialize)]
pub struct Written {
    pub path: String,
    /// Its size on disk in bytes (absent when it could not be read back).
    pub bytes: Option<u64>,
    /// The image's size in pixels, for images.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub width: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub height: Option<u32>,
}

impl Written {
    /// A file, with its size from the file system.
    pub fn file(path: &Path) -> Written {
        Written {
            path: path.display().to_string(),
            bytes: std::fs::metadata(path).ok().map(|m| m.len()),
            width: None,
            height: None,
        }
    }

    /// An image of `width` × `height` pixels.
    pub fn image(path: &Path, width: u32, height: u32) -> Written {
        Written {
            width: Some(width),
            height: Some(height),
            ..Written::file(path)
        }
    }
}

/// What `render`, `turntable`, `gallery` and `study` print with `--json` when they succeed:
/// `schema`, `ok`, the device, every file written, the seconds the command took, the scene's
/// warnings, and the command's own figures (`details`, flattened into the object).
#[derive(serde::Serialize)]
pub struct RunReport {
    pub schema: u32,
    pub ok: bool,
    pub device: String,
    pub written: Vec<Written>,
    pub seconds: f64,
    pub warnings: Vec<String>,
    #[serde(flatten)]
    pub details: serde_json::Value,
}

impl RunReport {
    pub fn new(
        device: &Device,
        written: Vec<Written>,
        started: std::time::Instant,
        warnings: Vec<String>,
        details: serde_json::Value,
    ) -> RunReport {
        RunReport {
            schema: SCHEMA,
            ok: true,
            device: device.description(),
            written,
            seconds: started.elapsed().as_secs_f64(),
            warnings,
            details,
        }
    }
}

/// How messages and the PNG `Scene` chunk name the scene at `path` (`(stdin)` for `-`).
pub fn scene_label(path: &Path) -> String {
    if is_stdio(path) {
        STDIN_LABEL.to_string()
    } else {
        path.display().to_string()
    }
}

/// `--json` on failure: `{"schema": 1, "ok": false, "error": …}` on stdout, and the error
/// returned as it was (its one line then goes to stderr, as without `--json`).
pub fn json_failure<T>(json: bool, result: anyhow::Result<T>) -> anyhow::Result<T> {
    if json && let Err(error) = &result {
        out_json(&serde_json::json!({ "schema": SCHEMA, "ok": false, "error": one_line(error) }))?;
    }
    result
}

/// The path that stands for stdin or stdout.
pub fn is_stdio(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// How messages and the PNG `Scene` chunk name a scene read from stdin.
pub const STDIN_LABEL: &str = "(stdin)";

/// Reads and validates the scene at `path`, or, for `-`, from stdin (its mesh paths then relative
/// to the current folder, its errors naming `(stdin)`); at most as large as a scene file may be.
pub fn load_scene(path: &Path) -> anyhow::Result<Scene> {
    if !is_stdio(path) {
        return Ok(Scene::load(path)?);
    }
    let limit = vkshade::files::SCENE;
    let mut bytes = Vec::new();
    std::io::stdin()
        .lock()
        .take(limit.bytes + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("{STDIN_LABEL}: cannot read the scene"))?;
    if bytes.len() as u64 > limit.bytes {
        bail!(
            "{STDIN_LABEL}: cannot read the scene: it is larger than the {} vkshade reads for {}",
            vkshade::files::bytes(limit.bytes),
            limit.what
        );
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        anyhow::anyhow!(
            "{STDIN_LABEL}: the scene is not UTF-8 text (byte {})",
            e.utf8_error().valid_up_to()
        )
    })?;
    let mut scene = Scene::from_toml(&text, STDIN_LABEL)?;
    // What the scene names (meshes, its [shaders]) is relative to the folder of "(stdin)": the
    // current one; the PNG's `Scene` chunk says "(stdin)".
    scene.path = Some(STDIN_LABEL.into());
    Ok(scene)
}

/// Writes `bytes` (an image) to stdout in one piece, refusing a terminal.
pub fn write_stdout(bytes: &[u8]) -> anyhow::Result<()> {
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(bytes)
        .and_then(|()| stdout.flush())
        .context("cannot write to stdout")
}

/// Refuses to write binary data to a terminal (`-o -` without a redirection).
pub fn refuse_terminal_stdout(what: &str) -> anyhow::Result<()> {
    if std::io::stdout().is_terminal() {
        bail!("-o -: refusing to write {what} to a terminal (redirect stdout, or name a file)");
    }
    Ok(())
}

pub fn open_device(wanted: Option<&str>) -> anyhow::Result<Arc<Device>> {
    let instance = Instance::new(&InstanceOptions::from_env())?;
    if let Some(warning) = &instance.warning {
        warn(warning);
    }
    Ok(Device::new(Arc::new(instance), wanted)?)
}

/// Fails if the validation layer reported anything.
pub fn check_validation(device: &Device) -> anyhow::Result<()> {
    let log = device.instance.validation_log();
    if log.problem_count() > 0 {
        bail!(
            "the Vulkan validation layer reported {} error(s) and {} warning(s) (see above)",
            log.error_count(),
            log.warning_count()
        );
    }
    Ok(())
}

/// The scene's advice (the notes' parameter tips, lossy mesh decoding), one line each on stderr.
pub fn print_warnings(scene: &Scene) {
    for warning in &scene.warnings {
        warn(warning);
    }
}

/// An error and its causes in one line, outermost first; a cause its error already quotes
/// (`file: cannot read: No such file …` over the I/O error) is not repeated. Errors of the
/// library that a flag asked for say which.
pub fn one_line(error: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in error.chain() {
        let mut text = cause.to_string();
        if line.contains(&text) {
            continue;
        }
        if let Some(flag) = cause.downcast_ref::<RenderError>().and_then(asked_by) {
            text += &format!(" (asked for by {flag})");
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

/// The flag behind a render error, where one is.
fn asked_by(error: &RenderError) -> Option<&'static str> {
    match error {
        RenderError::AovUnsupported { .. } => Some("--aov"),
        RenderError::AovWithUserShader(_) => Some("--aov with --frag/--vert"),
        _ => None,
    }
}

/// Exits with a usage error (code 2) in clap's words, with `subcommand`'s usage.
pub fn usage_error(subcommand: &str, message: &str) -> ! {
    use clap::CommandFactory;
    let mut command = crate::Cli::command();
    let command = match command.find_subcommand_mut(subcommand) {
        Some(sub) => sub.clone().bin_name(format!("vkshade {subcommand}")),
        None => command,
    };
    command
        .clone()
        .error(clap::error::ErrorKind::InvalidValue, message)
        .exit()
}

/// `--shard I/N`, `env/N` or `env` (the index, and the count, from Kubernetes' or Slurm's
/// environment), for clap.
pub fn parse_shard(spec: &str) -> Result<vkshade::shard::Shard, String> {
    vkshade::shard::Shard::parse(spec, |name| std::env::var(name).ok()).map_err(|e| e.to_string())
}

/// The help of every `--shard` flag.
pub const SHARD_HELP: &str = "Do only shard I of N of the work (item k goes to shard k mod N; the \
shards' outputs together are one run's): I/N, env/N (I from JOB_COMPLETION_INDEX or \
SLURM_ARRAY_TASK_ID) or env (both from Slurm's array variables); docs/cluster.md";

/// A progress bar on stderr (drawn only on a terminal), or none with --quiet.
pub fn progress_bar(total: usize, what: &str, quiet: bool) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(total as u64);
    let template = format!("{{bar:40}} {{pos}}/{{len}} {what} {{per_sec}} ETA {{eta}}");
    if let Ok(style) = indicatif::ProgressStyle::with_template(&template) {
        bar.set_style(style);
    }
    bar
}

/// Ctrl-C, SIGTERM and SIGHUP stop a render between tiles and a batch between frames
/// (`vkshade::interrupt`): the first sets the library's flag, a second of any of them removes the
/// temporary files being written and ends the process at once with 128 + its number.
///
/// The second signal is acted on by a thread of its own, woken by a byte the handler sends down
/// a socket (signal-hook's self-pipe, one byte per signal): there, unlike in a signal handler,
/// removing files is safe, and `_exit` then ends the process without running the driver's
/// destructors under the render still going on.
pub fn install_signal_handlers() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    use signal_hook::flag;
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        let (stop, which) = (vkshade::interrupt::flag(), vkshade::interrupt::signal());
        let pair = std::os::unix::net::UnixStream::pair();
        for signal in [SIGINT, SIGTERM, SIGHUP] {
            // The flags are set first, so that the thread reads the signal's number.
            let _ = flag::register_usize(signal, which.clone(), signal as usize);
            let _ = flag::register(signal, stop.clone());
            let woken = match &pair {
                Ok((_, wake)) => wake
                    .try_clone()
                    .and_then(|wake| signal_hook::low_level::pipe::register(signal, wake)),
                Err(e) => Err(std::io::Error::new(e.kind(), e.to_string())),
            };
            if woken.is_err() {
                // Without the thread, a second signal still ends the process at once.
                let _ = flag::register_conditional_shutdown(signal, 128 + signal, stop.clone());
            }
        }
        if let Ok((signals, _)) = pair {
            let _ = std::thread::Builder::new()
                .name("vkshade-signals".into())
                .spawn(move || exit_on_second_signal(signals, which));
        }
    });
}

/// Waits for the second signal's byte, then removes the temporaries and exits with 128 + the
/// number of the last signal.
fn exit_on_second_signal(
    mut signals: std::os::unix::net::UnixStream,
    which: Arc<std::sync::atomic::AtomicUsize>,
) {
    use std::io::Read as _;
    let mut seen = 0;
    let mut byte = [0u8; 1];
    loop {
        match signals.read(&mut byte) {
            Ok(1) => seen += 1,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            _ => return,
        }
        if seen >= 2 {
            // Held until the end: no temporary is created after this.
            let _held = vkshade::image::remove_temporaries();
            let signal = which.load(std::sync::atomic::Ordering::SeqCst).min(127);
            // Said on a thread of its own: a stderr nobody reads must not keep the process.
            let (said, waited) = std::sync::mpsc::channel();
            let _ = std::thread::Builder::new().spawn(move || {
                note(&format!(
                    "interrupted again (signal {signal}): stopped at once, temporary files removed"
                ));
                let _ = said.send(());
            });
            let _ = waited.recv_timeout(std::time::Duration::from_millis(500));
            signal_hook::low_level::exit(128 + signal as i32);
        }
    }
}
