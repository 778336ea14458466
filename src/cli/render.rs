//! `vkshade render` (one scene, or several into a folder) and `vkshade turntable`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context as _, bail};

use vkshade::batch::{BatchError, Job, png_text, scene_chunk};
use vkshade::image::{Encoded, FloatImage, PngCompression, Rendered, write_images};
use vkshade::render::{
    Aov, LightingPass, RenderOptions, Renderer, TargetFormat, UberReason, explain_with,
};
use vkshade::scene::Scene;
use vkshade::shading::ShadingMethod;
use vkshade::shard::Shard;
use vkshade::tiles::TileError;

use super::students::{StudentShaderArgs, scene_stages, student_stages};
use super::{
    RunReport, Written, check_validation, install_signal_handlers, is_stdio, json_failure,
    load_scene, note, open_device, out, out_json, print_warnings, progress_bar, scene_label,
    usage_error,
};

#[derive(clap::Args)]
pub struct RenderArgs {
    /// The scene file(s) (TOML). See README.md for the format; scenes/sphere.toml is an example.
    /// With several scenes, -o names a folder and each image is named after its scene. `-`: one
    /// scene read from stdin (its mesh paths relative to the current folder).
    #[arg(required = true, num_args = 1..)]
    scenes: Vec<PathBuf>,
    /// Output image: .png (8-bit sRGB) or .exr (linear float32 RGBA, no tone mapping), or `-`
    /// for a PNG on stdout; or, for several scenes, a folder (created if missing) that receives
    /// SCENE.png for each.
    #[arg(short, long, value_name = "FILE|DIR|-")]
    output: PathBuf,
    /// PNG compression: fast, default, or best (the same default for one scene and several, so
    /// that a scene's PNG has the same bytes either way).
    #[arg(long, value_enum)]
    png_compression: Option<PngCompression>,
    #[command(flatten)]
    overrides: SceneOverrides,
    /// Pick the Vulkan device whose name contains this (case-insensitive); default: a GPU if
    /// there is one, else the CPU (lavapipe).
    #[arg(long, value_name = "NAME")]
    device: Option<String>,
    /// Also write per-term images beside the output as linear float EXR (OUT.<name>.exr):
    /// a comma-separated list of position, normal, emission, ambient, diffuse, specular,
    /// n_dot_l, r_dot_v (N·H for Blinn materials), object_id, or all.
    #[arg(long, value_name = "LIST", value_parser = parse_aov_list)]
    aov: Option<AovList>,
    /// Use the shaders with every effect compiled in (the "uber shader") instead of the smallest
    /// variant that covers each object; the image is the same.
    #[arg(long)]
    all_effects: bool,
    /// Light Gouraud and flat objects in the vertex shader (shaders/vertex_lit.vert, flat.vert)
    /// instead of the compute pass that lights each vertex, or each triangle, once before the
    /// draw (shaders/vertex_lighting.comp, face_lighting.comp); the image is the same.
    #[arg(long)]
    vertex_shader_lighting: bool,
    /// Push the outline's hull in the vertex shader (shaders/outline.vert) and draw all of its
    /// triangles, instead of pushing each vertex once in a compute pass and drawing only the
    /// triangles that can show (shaders/outline_push.comp, shaders/outline_cull.comp); the image
    /// is the same.
    #[arg(long)]
    outline_vertex_shader: bool,
    /// Where fragment-lit (phong) and toon objects are lit: `forward` (in each triangle's
    /// fragment shader; small triangles are lit several times per pixel, in whole 2x2 quads),
    /// `per-pixel` (the draws write each pixel's surface, then one pass lights every covered
    /// pixel once; single-sampled images), or `auto` (per pixel where triangles are small on
    /// screen, see --explain). The images agree within the f64 reference's tolerance.
    #[arg(long, value_name = "PATH", default_value = "auto", value_parser = parse_lighting_pass)]
    lighting_pass: LightingPass,
    /// Print, per object, what the scene uses and which shader variant it got.
    #[arg(long)]
    explain: bool,
    /// Print nothing but errors (no warnings, no progress), and a streamed render's estimate
    /// when it is a minute or longer.
    #[arg(short, long)]
    quiet: bool,
    /// Print what was written (files, sizes), the time, the warnings and the device as JSON on
    /// stdout instead of the summary line (on failure: `"ok": false` and the error).
    #[arg(long)]
    json: bool,
    /// Render in tiles of at most N × N pixels and stitch them (automatic, in tiles of 4096,
    /// for images larger than the device's largest 2D image).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(16..))]
    tile: Option<u32>,
    #[command(flatten)]
    student: StudentShaderArgs,
    /// With several scenes: do only shard I of N of them (scene k goes to shard k mod N): I/N,
    /// env/N (I from JOB_COMPLETION_INDEX or SLURM_ARRAY_TASK_ID) or env (Slurm's index and
    /// count); docs/cluster.md.
    #[arg(long, value_name = "I/N", value_parser = super::parse_shard)]
    shard: Option<Shard>,
}

/// What `render` and `turntable` may change in a scene from the command line.
#[derive(clap::Args)]
pub struct SceneOverrides {
    /// Shading method for every object, overriding the scene.
    #[arg(long, value_enum)]
    shading: Option<ShadingMethod>,
    /// Image width in pixels, overriding the scene.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    width: Option<u32>,
    /// Image height in pixels, overriding the scene.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    height: Option<u32>,
}

impl SceneOverrides {
    fn apply(&self, scene: &mut Scene) {
        scene.override_with(self.shading, self.width, self.height);
    }
}

/// `--explain`'s words for why an object gets the uber shaders.
fn uber_words(reason: UberReason) -> String {
    match reason {
        UberReason::PerTermImages => "the uber shaders, for the per-term images".into(),
        UberReason::AllEffects => "the uber shaders: --all-effects".into(),
    }
}

/// The summary line of a render: "wrote out.png (512x512, 1 object(s), 2 light(s)) on …", with
/// `how` after the size (" in tiles of 4096").
fn wrote(output: &Path, scene: &Scene, how: &str, device: &vkshade::gpu::Device) -> String {
    let shown = match is_stdio(output) {
        true => "(stdout)".to_string(),
        false => output.display().to_string(),
    };
    format!(
        "wrote {shown} ({}x{}{how}, {} object(s), {} light(s)) on {}",
        scene.image.width,
        scene.image.height,
        scene.objects.len(),
        scene.lights.len(),
        device.info.name
    )
}

/// `--lighting-pass`'s value.
pub(crate) fn parse_lighting_pass(name: &str) -> Result<LightingPass, String> {
    LightingPass::from_name(name)
        .ok_or_else(|| format!("\"{name}\" is not a lighting path (auto, forward or per-pixel)"))
}

pub fn render(args: RenderArgs) -> anyhow::Result<()> {
    let json = args.json;
    json_failure(json, render_scenes(args))
}

/// `-o -`: what cannot go with a PNG on stdout; refuses a terminal.
fn check_stdout_output(args: &RenderArgs) -> anyhow::Result<()> {
    if args.scenes.len() > 1 {
        usage_error("render", "-o - writes one image: name one scene");
    }
    if args.aov.is_some() {
        usage_error(
            "render",
            "--aov writes files beside the output: name a file with -o",
        );
    }
    if args.explain || args.json {
        usage_error(
            "render",
            "--explain and --json print on stdout, which -o - fills with the PNG",
        );
    }
    super::refuse_terminal_stdout("a PNG")
}

fn render_scenes(args: RenderArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let to_stdout = is_stdio(&args.output);
    if to_stdout {
        check_stdout_output(&args)?;
    }
    if args.scenes.len() > 1 || args.output.is_dir() {
        return render_several(args);
    }
    if args.shard.is_some() {
        usage_error(
            "render",
            "--shard splits several scenes: name several, and a folder as the output",
        );
    }
    let scene_path = &args.scenes[0];
    let label = scene_label(scene_path);
    let format = match to_stdout {
        true => Some(TargetFormat::Srgb8),
        false => TargetFormat::of_path(&args.output),
    };
    let Some(format) = format else {
        usage_error(
            "render",
            "the output must end in .png or .exr, or be - for a PNG on stdout (or a folder, for \
             several scenes)",
        )
    };
    let mut scene = load_scene(scene_path)?;
    args.overrides.apply(&mut scene);
    if let Some(dir) = args.output.parent().filter(|d| !d.as_os_str().is_empty())
        && !dir.is_dir()
    {
        bail!(
            "{}: the output folder {} does not exist",
            args.output.display(),
            dir.display()
        );
    }

    let aovs: Vec<Aov> = args
        .aov
        .as_ref()
        .map(|list| list.0.clone())
        .unwrap_or_default();
    refuse_overrides_of_scene_stages(&args.overrides, &scene);
    let options = RenderOptions::new(format)
        .with_aovs(!aovs.is_empty())
        .with_all_effects(args.all_effects)
        .with_user_stages(student_stages("render", &args.student, &mut scene)?)
        .with_vertex_shader_lighting(args.vertex_shader_lighting)
        .with_outline_vertex_shader(args.outline_vertex_shader)
        .with_lighting_pass(args.lighting_pass);
    if args.explain {
        for line in explain_with(&scene, options, uber_words) {
            out(&line);
        }
    }

    install_signal_handlers();
    let device = open_device(args.device.as_deref())?;
    // A signal gives the frame on the GPU up rather than wait for it to finish.
    device.abandon_waits_when(vkshade::interrupt::flag());
    let single = Single {
        args: &args,
        scene: &scene,
        options,
        aovs: &aovs,
        label: &label,
        to_stdout,
        started,
    };
    let result = render_one(&device, &single);
    if vkshade::interrupt::requested() && device.is_hung() {
        // The GPU may still draw the abandoned frame: the process ends without destroying what
        // it uses or running the driver's exit handlers under it (the temporary file, if there
        // was one, went with the error).
        exit_interrupted();
    }
    result
}

/// Ends a single render that a signal stopped, at once and without unwinding: the temporaries
/// being written are removed first (and no other is begun), then `_exit` with 128 + the signal.
fn exit_interrupted() -> ! {
    let _held = vkshade::image::remove_temporaries();
    note(
        &BatchError::Interrupted {
            written: 0,
            total: 1,
        }
        .to_string(),
    );
    signal_hook::low_level::exit(i32::from(vkshade::interrupt::exit_code()))
}

/// What the single render of `render` draws, and how it reports.
struct Single<'a> {
    args: &'a RenderArgs,
    scene: &'a Scene,
    options: RenderOptions,
    aovs: &'a [Aov],
    label: &'a str,
    to_stdout: bool,
    started: Instant,
}

/// The single render of `render`, on `device`.
fn render_one(device: &std::sync::Arc<vkshade::gpu::Device>, job: &Single) -> anyhow::Result<()> {
    let Single {
        args,
        scene,
        options,
        aovs,
        label,
        to_stdout,
        started,
    } = *job;
    let format = options.format;
    let mut renderer = Renderer::new(device)?;
    let text = png_text(&renderer, &scene_chunk(scene));
    // A render error belongs to the scene; an interruption or an output problem does not.
    let in_scene = |e: TileError| match e {
        // An error on the way out of an interruption (an abandoned frame) is the interruption.
        _ if vkshade::interrupt::requested() => anyhow::Error::new(BatchError::Interrupted {
            written: 0,
            total: 1,
        }),
        e @ (TileError::Write(_) | TileError::DiskFull { .. }) => anyhow::Error::new(e),
        e => anyhow::Error::new(e).context(label.to_string()),
    };
    // The checks `check` runs too; a tiled PNG goes to the file band by band (on stdout, the
    // image is written whole once it is complete).
    let stream = format == TargetFormat::Srgb8 && aovs.is_empty() && !to_stdout;
    let plan = vkshade::tiles::plan(Some(&renderer), scene, options, args.tile, stream)
        .with_context(|| label.to_string())?;
    let how = plan
        .tile
        .map(|tile| format!(" in tiles of {tile}"))
        .unwrap_or_default();
    let report = |written: Vec<Written>| {
        let details = serde_json::json!({ "scene": label, "tile": plan.tile });
        out_json(&RunReport::new(
            device,
            written,
            started,
            scene.warnings.clone(),
            details,
        ))
    };
    let (width, height) = (scene.image.width, scene.image.height);
    if plan.streamed {
        let compression = args.png_compression.unwrap_or_default();
        let streamed = vkshade::tiles::StreamedPng::sample(
            &mut renderer,
            scene,
            options,
            &plan,
            &args.output,
            compression,
        )
        .map_err(in_scene)?;
        let forecast = streamed.forecast();
        let long = forecast.seconds.is_some_and(|s| s >= LONG_SECONDS);
        if !args.quiet || long {
            note(&forecast_line(&plan, forecast));
        }
        let mut shown = BandProgress::new(plan.bands(), args.quiet);
        streamed
            .write(&mut renderer, &args.output, &text, |p| shown.band(p))
            .map_err(in_scene)?;
        shown.finish();
        check_validation(device)?;
        stop_if_asked(1)?;
        if args.json {
            return report(vec![Written::image(&args.output, width, height)]);
        }
        if !args.quiet {
            print_warnings(scene);
            note(&wrote(&args.output, scene, &how, device));
        }
        return Ok(());
    }
    let frame =
        vkshade::tiles::render_planned(&mut renderer, scene, options, &plan).map_err(in_scene)?;
    check_validation(device)?;
    stop_if_asked(0)?;

    // The image and its per-term images, all or nothing.
    let aov_images: Vec<(PathBuf, FloatImage)> = match &frame.aovs {
        Some(images) => aovs
            .iter()
            .map(|&aov| (aov_path(&args.output, aov), images.get(aov)))
            .collect(),
        None => Vec::new(),
    };
    let mut outputs: Vec<(&Path, Encoded)> = aov_images
        .iter()
        .map(|(path, image)| (path.as_path(), Encoded::Exr(image)))
        .collect();
    outputs.push((
        &args.output,
        match &frame.color {
            Rendered::Srgb8(image) => Encoded::Png {
                image,
                text: &text,
                compression: args.png_compression.unwrap_or_default(),
            },
            Rendered::Float(image) => Encoded::Exr(image),
        },
    ));
    if to_stdout {
        let Rendered::Srgb8(image) = &frame.color else {
            bail!("-o -: only a PNG goes to stdout");
        };
        let compression = args.png_compression.unwrap_or_default();
        let bytes = vkshade::image::png_bytes_with(image, &text, compression)
            .map_err(|e| anyhow::anyhow!("cannot encode the PNG: {e}"))?;
        super::write_stdout(&bytes)?;
    } else {
        // The encoding runs on a thread of its own, so that a signal ends it at once: the
        // temporaries are removed and the process exits, nothing written (the encoder, which cannot
        // be stopped halfway, is not waited for).
        std::thread::scope(|scope| {
            let writer = scope.spawn(|| write_images(&outputs));
            while !writer.is_finished() {
                if vkshade::interrupt::requested() {
                    exit_interrupted();
                }
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            writer
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
        })?;
    }
    stop_if_asked(1)?;
    if args.json {
        let mut written: Vec<Written> = aov_images
            .iter()
            .map(|(path, _)| Written::image(path, width, height))
            .collect();
        written.push(Written::image(&args.output, width, height));
        return report(written);
    }
    // Advice (the notes' parameter tips) once the picture exists; an error stays one line.
    if !args.quiet {
        for (path, _) in &aov_images {
            note(&format!("wrote {}", path.display()));
        }
        print_warnings(scene);
        note(&wrote(&args.output, scene, &how, device));
    }
    Ok(())
}

/// A render forecast to take at least this long says so also under `--quiet`.
const LONG_SECONDS: f64 = 60.0;

/// "100000x100000 in 625 tiles of 4096 (25 bands): about 9 min 40 s and 1.4 GiB (from 4 sample
/// tiles; at most 37.3 GiB uncompressed); 79.0 GiB free there".
fn forecast_line(plan: &vkshade::tiles::Plan, forecast: &vkshade::tiles::Forecast) -> String {
    let mut line = format!(
        "rendering {}x{} in {} tiles of {} ({} band(s))",
        plan.width,
        plan.height,
        forecast.tiles,
        plan.tile.unwrap_or(plan.width),
        forecast.bands
    );
    match (forecast.seconds, forecast.bytes) {
        (Some(seconds), Some(bytes)) => {
            line += &format!(
                ": about {} and {} (estimated from {} sample tile(s); at most {} uncompressed)",
                duration(seconds),
                size(bytes),
                forecast.sampled,
                size(forecast.raw_bytes)
            )
        }
        _ => {
            line += &format!(
                ": at most {} (too few tiles to sample for an estimate)",
                size(forecast.raw_bytes)
            )
        }
    }
    match forecast.free {
        Some(free) => line += &format!("; {} free there", size(free)),
        None => line += "; the free space there cannot be read",
    }
    line
}

/// Seconds in words: "42 s", "9 min 40 s", "2 h 5 min".
fn duration(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    match s {
        0..60 => format!("{s} s"),
        60..3600 => format!("{} min {} s", s / 60, s % 60),
        _ => format!("{} h {} min", s / 3600, s % 3600 / 60),
    }
}

/// Bytes in words: "812 MiB", "1.4 GiB".
fn size(bytes: u64) -> String {
    if bytes >= 1 << 30 {
        format!("{:.1} GiB", bytes as f64 / f64::from(1u32 << 30))
    } else {
        format!("{} MiB", vkshade::host::mib(bytes))
    }
}

/// A streamed render's progress on stderr, per band: a bar on a terminal, else a line per band;
/// nothing with --quiet.
struct BandProgress {
    bar: Option<indicatif::ProgressBar>,
    lines: bool,
}

impl BandProgress {
    fn new(bands: u64, quiet: bool) -> BandProgress {
        use std::io::IsTerminal as _;
        let terminal = std::io::stderr().is_terminal();
        BandProgress {
            bar: (!quiet && terminal).then(|| progress_bar(bands as usize, "bands", false)),
            lines: !quiet && !terminal,
        }
    }

    fn band(&mut self, p: vkshade::tiles::Progress) {
        if let Some(bar) = &self.bar {
            bar.set_position(p.bands_done);
        }
        if self.lines {
            let elapsed = p.elapsed.as_secs_f64();
            let left = elapsed / p.tiles_done.max(1) as f64 * (p.tiles - p.tiles_done) as f64;
            note(&format!(
                "band {}/{} written ({}/{} tiles) in {}, about {} left",
                p.bands_done,
                p.bands,
                p.tiles_done,
                p.tiles,
                duration(elapsed),
                duration(left)
            ));
        }
    }

    fn finish(self) {
        if let Some(bar) = self.bar {
            bar.finish_and_clear();
        }
    }
}

/// `--shading` cannot change the method of a scene that names its own stages (`[shaders]`):
/// its objects are drawn with the pipeline those stages belong to.
fn refuse_overrides_of_scene_stages(overrides: &SceneOverrides, scene: &Scene) {
    if overrides.shading.is_some() && scene.shaders.is_some() {
        usage_error(
            "render", // the same flag of `render` and `turntable`
            &format!(
                "--shading cannot be combined with {}, whose [shaders] table names its own stages",
                scene.label()
            ),
        );
    }
}

/// Stops with [`BatchError::Interrupted`] when a signal asked for it (`written` of one image).
fn stop_if_asked(written: usize) -> Result<(), BatchError> {
    if vkshade::interrupt::requested() {
        return Err(BatchError::Interrupted { written, total: 1 });
    }
    Ok(())
}

/// `vkshade render a.toml b.toml … -o DIR`: every scene into DIR/<scene>.png, rendering one
/// while the previous is encoded.
fn render_several(args: RenderArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    if args.scenes.iter().any(|p| is_stdio(p)) {
        usage_error(
            "render",
            "a scene from stdin (-) renders alone: name one scene and an image file",
        );
    }
    if args.aov.is_some() {
        usage_error(
            "render",
            "--aov needs a single scene and an image file as the output",
        );
    }
    let mut jobs = Vec::new();
    let mut names = std::collections::BTreeSet::new();
    let shard = args.shard.unwrap_or(Shard::ALL);
    for (_, path) in shard.select(&args.scenes) {
        let mut scene = Scene::load(path)?;
        args.overrides.apply(&mut scene);
        refuse_overrides_of_scene_stages(&args.overrides, &scene);
        let stages = student_stages("render", &args.student, &mut scene)?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scene".into());
        if !names.insert(stem.clone()) {
            bail!(
                "{}: two scenes would both be written to {stem}.png",
                path.display()
            );
        }
        if args.explain {
            let options = RenderOptions::new(TargetFormat::Srgb8);
            for line in explain_with(&scene, options, uber_words) {
                out(&format!("{}: {line}", path.display()));
            }
        }
        jobs.push(Job {
            scene,
            stages,
            path: args.output.join(format!("{stem}.png")),
        });
    }
    std::fs::create_dir_all(&args.output)
        .with_context(|| format!("{}: cannot create the folder", args.output.display()))?;
    install_signal_handlers();
    let device = open_device(args.device.as_deref())?;
    let mut renderer = Renderer::new(&device)?;
    let bar = progress_bar(jobs.len(), "scenes", args.quiet);
    let compression = args.png_compression.unwrap_or_default();
    let stats = vkshade::batch::render_all(&mut renderer, &jobs, compression, |done, _| {
        bar.set_position(done as u64)
    });
    bar.finish_and_clear();
    let stats = stats?;
    check_validation(&device)?;
    if args.json {
        let written = jobs
            .iter()
            .map(|job| Written::image(&job.path, job.scene.image.width, job.scene.image.height))
            .collect();
        let warnings = jobs.iter().flat_map(|j| j.scene.warnings.clone()).collect();
        let details = serde_json::json!({
            "images": stats.frames,
            "images_per_second": stats.frames_per_second(),
        });
        return out_json(&RunReport::new(
            &device, written, started, warnings, details,
        ));
    }
    if !args.quiet {
        for job in &jobs {
            print_warnings(&job.scene);
        }
        note(&format!(
            "wrote {} image(s) to {} in {:.2} s ({:.1} images/s) on {}",
            stats.frames,
            args.output.display(),
            stats.elapsed.as_secs_f64(),
            stats.frames_per_second(),
            device.info.name
        ));
    }
    Ok(())
}

#[derive(clap::Args)]
pub struct TurntableArgs {
    /// The scene file (TOML), or `-` to read it from stdin.
    scene: PathBuf,
    /// The folder (created if missing) that receives frame_0000.png, frame_0001.png, …
    #[arg(short, long, value_name = "DIR")]
    output: PathBuf,
    /// Frames in one full turn of the camera about the `up` axis through its target.
    #[arg(long, default_value_t = 120, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    frames: u32,
    /// Write linear float EXR frames instead of PNG.
    #[arg(long)]
    exr: bool,
    /// PNG compression.
    #[arg(long, value_enum, default_value = "fast")]
    png_compression: PngCompression,
    #[command(flatten)]
    overrides: SceneOverrides,
    /// Pick the Vulkan device whose name contains this (case-insensitive).
    #[arg(long, value_name = "NAME")]
    device: Option<String>,
    /// Print nothing but errors (no progress bar).
    #[arg(short, long)]
    quiet: bool,
    /// Print the frames written (files, sizes), the times and the device as JSON on stdout
    /// instead of the summary line (on failure: `"ok": false` and the error).
    #[arg(long)]
    json: bool,
    /// Render only shard I of N of the frames (frame k goes to shard k mod N): I/N, env/N (I from
    /// JOB_COMPLETION_INDEX or SLURM_ARRAY_TASK_ID) or env (Slurm's index and count);
    /// docs/cluster.md.
    #[arg(long, value_name = "I/N", value_parser = super::parse_shard)]
    shard: Option<Shard>,
}

pub fn turntable(args: TurntableArgs) -> anyhow::Result<()> {
    json_failure(args.json, render_turntable(&args))
}

fn render_turntable(args: &TurntableArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let mut scene = load_scene(&args.scene)?;
    args.overrides.apply(&mut scene);
    refuse_overrides_of_scene_stages(&args.overrides, &scene);
    let stages = scene_stages(&mut scene)?;
    install_signal_handlers();
    let device = open_device(args.device.as_deref())?;
    let mut renderer = Renderer::new(&device)?;
    let frames = args.frames as usize;
    let shard = args.shard.unwrap_or(Shard::ALL);
    let bar = progress_bar(shard.select(0..frames).len(), "frames", args.quiet);
    let format = if args.exr {
        TargetFormat::Float32
    } else {
        TargetFormat::Srgb8
    };
    let stats = vkshade::batch::turntable(
        &mut renderer,
        &scene,
        &args.output,
        frames,
        shard,
        RenderOptions::new(format).with_user_stages(stages),
        args.png_compression,
        |done, _| bar.set_position(done as u64),
    );
    bar.finish_and_clear();
    // A render error belongs to the scene; an interruption or an output problem does not.
    let stats = stats.map_err(|e| match e {
        e @ BatchError::Render(_) => anyhow::Error::new(e).context(scene_label(&args.scene)),
        e => anyhow::Error::new(e),
    })?;
    check_validation(&device)?;
    if args.json {
        let extension = if args.exr { "exr" } else { "png" };
        let written = shard
            .select(0..frames)
            .into_iter()
            .map(|(_, index)| {
                let path = args
                    .output
                    .join(vkshade::batch::frame_name(index, frames, extension));
                Written::image(&path, scene.image.width, scene.image.height)
            })
            .collect();
        let details = serde_json::json!({
            "frames": stats.frames,
            "frames_per_second": stats.frames_per_second(),
            "render_seconds": stats.render.as_secs_f64(),
            "encode_seconds": stats.encode.as_secs_f64(),
        });
        let warnings = scene.warnings.clone();
        return out_json(&RunReport::new(
            &device, written, started, warnings, details,
        ));
    }
    if !args.quiet {
        note(&format!(
            "wrote {} frames to {} in {:.2} s ({:.1} frames/s; rendering {:.2} s, encoding {:.2} s, overlapped) on {}",
            stats.frames,
            args.output.display(),
            stats.elapsed.as_secs_f64(),
            stats.frames_per_second(),
            stats.render.as_secs_f64(),
            stats.encode.as_secs_f64(),
            device.info.name
        ));
    }
    Ok(())
}

/// The images `--aov` asks for.
#[derive(Clone, Debug)]
pub struct AovList(Vec<Aov>);

/// `normal,diffuse` → [Normal, Diffuse]; `all` → every AOV.
fn parse_aov_list(list: &str) -> Result<AovList, String> {
    if list.trim() == "all" {
        return Ok(AovList(Aov::ALL.to_vec()));
    }
    let mut aovs = Vec::new();
    for name in list.split(',').map(str::trim).filter(|n| !n.is_empty()) {
        let aov = Aov::from_name(name).ok_or_else(|| {
            let names: Vec<&str> = Aov::ALL.iter().map(|a| a.name()).collect();
            format!(
                "unknown image \"{name}\" (known: {}, or all)",
                names.join(", ")
            )
        })?;
        if !aovs.contains(&aov) {
            aovs.push(aov);
        }
    }
    if aovs.is_empty() {
        return Err("name at least one image".to_string());
    }
    Ok(AovList(aovs))
}

/// `out.png` + normal → `out.normal.exr`, beside the output.
fn aov_path(output: &Path, aov: Aov) -> PathBuf {
    let stem = output
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    output.with_file_name(format!("{stem}.{}.exr", aov.name()))
}
