//! The `vkshade` command line. Parsing arguments and printing errors only; the work is in the library.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context as _, bail};
use clap::{Parser, Subcommand, ValueEnum};

use vkshade::batch::png_text;
use vkshade::gpu::{Device, Instance, InstanceOptions, list_devices, vk};
use vkshade::image::{PngCompression, Rendered, write_exr, write_png, write_png_with};
use vkshade::render::{Aov, RenderOptions, Renderer, TargetFormat, explain};
use vkshade::scene::Scene;
use vkshade::shading::ShadingMethod;

const EXIT_CODES: &str = "\
Exit codes:
  0  success
  1  a render or input error (bad scene, no Vulkan device, GPU failure)
  2  a usage error (unknown flag, missing argument, bad value)
  130  interrupted (Ctrl-C) during a batch; images already written are complete

Environment:
  VKSHADE_VALIDATION=1     enable VK_LAYER_KHRONOS_validation; any validation error or warning
                           then fails the command (exit 1)
  VK_ICD_FILENAMES=FILE    the Vulkan loader's choice of drivers, e.g. lavapipe's
                           /usr/share/vulkan/icd.d/lvp_icd.x86_64.json
  VKSHADE_VULKAN_LIBRARY   load this Vulkan loader instead of the system's libvulkan.so.1
  VKSHADE_FAULT=CALL:RESULT  inject a Vulkan failure, for testing error paths (README, Reliability)";

#[derive(Parser)]
#[command(
    name = "vkshade",
    version,
    about = "Offscreen Vulkan renderer of classic shading (Phong's lighting model, Gouraud and Phong shading)",
    long_about = "vkshade renders scenes described in TOML files to PNG (8-bit sRGB) or EXR (linear float32), \
                  implementing the lighting model of the course notes \"Shading in OpenGL\": \
                  I = I_emit + k_a I_a + Σ_l f_rad f_ang (k_d I_l (N·L) + k_s I_l (R·V)^n), \
                  with flat, Gouraud (per vertex), Phong (per fragment) and toon shading. \
                  Start with: vkshade render scenes/sphere.toml -o sphere.png",
    after_help = EXIT_CODES
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene file to an image.
    #[command(after_help = EXIT_CODES)]
    Render(RenderArgs),
    /// Measure frame times (median of fence-waited frames after warm-up) and print ratios.
    #[command(after_help = EXIT_CODES)]
    Bench(BenchArgs),
    /// Render a turntable: the camera orbits its target, one PNG per frame, with a progress bar.
    #[command(after_help = EXIT_CODES)]
    Turntable(TurntableArgs),
    /// Validate a scene file completely (syntax, keys, references, mesh files) without a device.
    #[command(after_help = EXIT_CODES)]
    Check(CheckArgs),
    /// Compare two images (PNG or EXR) with the golden-test metrics; exit 0 match, 1 mismatch,
    /// 2 could not compare.
    #[command(after_help = DIFF_EXIT_CODES)]
    Diff(DiffArgs),
    /// Grade a student's shader: render the grading scenes with it and with vkshade's reference,
    /// and compare; exit 0 only when every scene passes.
    #[command(after_help = EXIT_CODES)]
    Grade(GradeArgs),
    /// Measure what accuracy costs in time: every shading method at many tessellations and
    /// image sizes, timed and compared with the analytic sphere; writes a CSV, a Markdown report,
    /// a chart and an image strip.
    #[command(after_help = EXIT_CODES)]
    Study(StudyArgs),
    /// Render every picture of docs/ from its scene (src/gallery.rs lists them), with a progress
    /// bar: `vkshade gallery -o docs/images` regenerates the committed pictures.
    #[command(after_help = EXIT_CODES)]
    Gallery(GalleryArgs),
    /// List the Vulkan devices, which one vkshade uses, and its key limits.
    #[command(after_help = EXIT_CODES)]
    Info {
        /// Pick the device whose name contains this (case-insensitive).
        #[arg(long, value_name = "NAME")]
        device: Option<String>,
    },
}

#[derive(clap::Args)]
struct RenderArgs {
    /// The scene file(s) (TOML). See README.md for the format; scenes/sphere.toml is an example.
    /// With several scenes, -o names a folder and each image is named after its scene.
    #[arg(required = true, num_args = 1..)]
    scenes: Vec<PathBuf>,
    /// Output image: .png (8-bit sRGB) or .exr (linear float32 RGBA, no tone mapping); or, for
    /// several scenes, a folder (created if missing) that receives SCENE.png for each.
    #[arg(short, long, value_name = "FILE|DIR")]
    output: PathBuf,
    /// PNG compression: fast (default for several scenes), default, or best.
    #[arg(long, value_enum)]
    png_compression: Option<CompressionArg>,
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
    /// Light Gouraud objects in the vertex shader (shaders/vertex_lit.vert) instead of the compute
    /// pass that lights each vertex once before the draw (shaders/vertex_lighting.comp); the
    /// image is the same.
    #[arg(long)]
    vertex_shader_lighting: bool,
    /// Print, per object, what the scene uses and which shader variant it got.
    #[arg(long)]
    explain: bool,
    /// Print nothing but errors (no warnings, no progress).
    #[arg(short, long)]
    quiet: bool,
    /// Render in tiles of at most N × N pixels and stitch them (automatic, in tiles of 4096,
    /// for images larger than the device's largest 2D image).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(16..))]
    tile: Option<u32>,
    #[command(flatten)]
    student: StudentShaderArgs,
}

/// What `render` and `turntable` may change in a scene from the command line.
#[derive(clap::Args)]
struct SceneOverrides {
    /// Shading method for every object, overriding the scene.
    #[arg(long, value_enum)]
    shading: Option<ShadingArg>,
    /// Image width in pixels, overriding the scene.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    width: Option<u32>,
    /// Image height in pixels, overriding the scene.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    height: Option<u32>,
}

impl SceneOverrides {
    fn apply(&self, scene: &mut Scene) {
        scene.override_with(self.shading.map(Into::into), self.width, self.height);
    }
}

#[derive(clap::Args)]
struct TurntableArgs {
    /// The scene file (TOML).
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
    png_compression: CompressionArg,
    #[command(flatten)]
    overrides: SceneOverrides,
    /// Pick the Vulkan device whose name contains this (case-insensitive).
    #[arg(long, value_name = "NAME")]
    device: Option<String>,
    /// Print nothing but errors (no progress bar).
    #[arg(short, long)]
    quiet: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum CompressionArg {
    /// Several times faster than default, files a few percent larger.
    Fast,
    Default,
    /// Slowest, smallest.
    Best,
}

impl From<CompressionArg> for PngCompression {
    fn from(arg: CompressionArg) -> Self {
        match arg {
            CompressionArg::Fast => PngCompression::Fast,
            CompressionArg::Default => PngCompression::Default,
            CompressionArg::Best => PngCompression::Best,
        }
    }
}

#[derive(clap::Args)]
struct BenchArgs {
    /// What to measure. variants: the smallest shader variant against the uber shader
    /// (--all-effects), for one directional light and for two attenuated point lights.
    #[arg(value_enum, default_value = "variants")]
    suite: BenchSuite,
    /// Image width and height.
    #[arg(long, default_value_t = 1024, value_parser = clap::value_parser!(u32).range(1..=16384))]
    size: u32,
    /// Sphere segments (320: 101,760 triangles).
    #[arg(long, default_value_t = 320, value_parser = clap::value_parser!(u32).range(3..=4096))]
    segments: u32,
    /// Frames timed per configuration.
    #[arg(long, default_value_t = 15, value_parser = clap::value_parser!(u32).range(1..))]
    frames: u32,
    /// Frames drawn first and not timed (lavapipe compiles shaders at the first draw).
    #[arg(long, default_value_t = 3)]
    warmup: u32,
    /// Pick the Vulkan device whose name contains this (case-insensitive).
    #[arg(long, value_name = "NAME")]
    device: Option<String>,
    /// Print the results as JSON.
    #[arg(long)]
    json: bool,
    /// frames: the light counts to measure (1: a point light; 2: the example scene's point and
    /// directional lights; 4: two of each).
    #[arg(long, value_delimiter = ',', default_value = "1,4", value_parser = clap::value_parser!(u32).range(1..=4))]
    lights: Vec<u32>,
    /// loading: time these OBJ files (load + averaged vertex normals) instead of the generated
    /// icospheres; repeat for several files.
    #[arg(long = "obj", value_name = "FILE")]
    obj: Vec<PathBuf>,
}

#[derive(Clone, Copy, ValueEnum)]
enum BenchSuite {
    /// The smallest shader variant against the uber shader.
    Variants,
    /// Median frame times of the raster floor (unlit), flat, Gouraud, Phong and toon with outline
    /// on a 65k- and a 328k-triangle sphere at 512² and 1024² with 1 and 4 lights.
    Frames,
    /// Process start to PNG written, with Mesa's shader cache cold and warm.
    Startup,
    /// OBJ loading and vertex normals at 4 mesh sizes (or of the `--obj` files).
    Loading,
    /// A 60-frame turntable: render only, encode only, and the two overlapped.
    Batch,
    /// Everything above.
    All,
}

#[derive(Clone, Copy, ValueEnum)]
enum ShadingArg {
    /// Vertex-lit: the lighting equation per vertex, shades interpolated.
    Gouraud,
    /// Fragment-lit: normals interpolated, the lighting equation per fragment.
    Phong,
    /// Vertex shades computed on the CPU (f64 reference), sent as a vertex attribute.
    VertexColors,
    /// One shade per triangle: the face normal, lit at the triangle's centroid.
    Flat,
    /// Two diffuse tones and a highlight (the notes' simple non-photorealistic rendering).
    Toon,
    /// No lighting, k_d as the colour (the benchmarks' raster floor).
    Unlit,
}

impl From<ShadingArg> for ShadingMethod {
    fn from(arg: ShadingArg) -> Self {
        match arg {
            ShadingArg::Gouraud => ShadingMethod::Gouraud,
            ShadingArg::Phong => ShadingMethod::Phong,
            ShadingArg::VertexColors => ShadingMethod::VertexColors,
            ShadingArg::Flat => ShadingMethod::Flat,
            ShadingArg::Toon => ShadingMethod::Toon,
            ShadingArg::Unlit => ShadingMethod::Unlit,
        }
    }
}

fn output_format(path: &Path) -> Option<TargetFormat> {
    let ext = path.extension()?.to_str()?.to_ascii_lowercase();
    match ext.as_str() {
        "png" => Some(TargetFormat::Srgb8),
        "exr" => Some(TargetFormat::Float32),
        _ => None,
    }
}

fn main() -> ExitCode {
    // clap exits with 2 on usage errors and 0 for --help/--version.
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => render(args),
        Command::Info { device } => info(device.as_deref()),
        Command::Bench(args) => bench(args),
        Command::Turntable(args) => turntable(args),
        Command::Check(args) => check(args),
        Command::Grade(args) => grade(args),
        Command::Gallery(args) => gallery(args),
        Command::Diff(args) => return diff(args),
        Command::Study(args) => study(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) if is_interrupted(&error) => {
            eprintln!("vkshade: {error}");
            ExitCode::from(vkshade::interrupt::EXIT_CODE)
        }
        Err(error) => {
            eprintln!("vkshade: error: {}", one_line(&error));
            ExitCode::from(1)
        }
    }
}

/// Whether a batch stopped for Ctrl-C (exit code 130).
fn is_interrupted(error: &anyhow::Error) -> bool {
    matches!(
        error.downcast_ref::<vkshade::batch::BatchError>(),
        Some(vkshade::batch::BatchError::Interrupted { .. })
    )
}

fn open_device(wanted: Option<&str>) -> anyhow::Result<std::sync::Arc<Device>> {
    let instance = Instance::new(&InstanceOptions::from_env())?;
    if let Some(warning) = &instance.warning {
        eprintln!("vkshade: warning: {warning}");
    }
    Ok(Device::new(std::sync::Arc::new(instance), wanted)?)
}

/// Fails if the validation layer reported anything.
fn check_validation(device: &Device) -> anyhow::Result<()> {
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
fn print_warnings(scene: &Scene) {
    for warning in &scene.warnings {
        eprintln!("vkshade: warning: {warning}");
    }
}

/// An error and its causes in one line, outermost first; a cause its error already quotes
/// (`file: cannot read: No such file …` over the I/O error) is not repeated.
fn one_line(error: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in error.chain() {
        let text = cause.to_string();
        if line.contains(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

/// Exits with a usage error (code 2), as clap does for bad flags.
fn usage_error(message: &str) -> ! {
    use clap::CommandFactory;
    Cli::command()
        .error(clap::error::ErrorKind::InvalidValue, message)
        .exit()
}

/// A progress bar on stderr (drawn only on a terminal), or none with --quiet.
fn progress_bar(total: usize, what: &str, quiet: bool) -> indicatif::ProgressBar {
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

fn render(args: RenderArgs) -> anyhow::Result<()> {
    if args.scenes.len() > 1 || args.output.is_dir() {
        return render_several(args);
    }
    let scene_path = &args.scenes[0];
    let Some(format) = output_format(&args.output) else {
        usage_error("the output must end in .png or .exr (or be a folder, for several scenes)")
    };
    let mut scene = Scene::load(scene_path)?;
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

    let aovs: Vec<Aov> = args.aov.map(|list| list.0).unwrap_or_default();

    let options = RenderOptions {
        format,
        aovs: !aovs.is_empty(),
        all_effects: args.all_effects,
        user_stages: student_stages(&args.student, &mut scene)?,
        vertex_shader_lighting: args.vertex_shader_lighting,
    };
    if args.explain {
        for line in explain(&scene, options) {
            println!("{line}");
        }
    }

    let device = open_device(args.device.as_deref())?;
    let mut renderer = Renderer::new(&device)?;
    let frame = vkshade::tiles::render(&mut renderer, &scene, options, args.tile)
        .with_context(|| scene_path.display().to_string())?;
    check_validation(&device)?;
    // Advice (the notes' parameter tips) once the picture exists; an error stays one line.
    if !args.quiet {
        print_warnings(&scene);
    }

    if let Some(images) = &frame.aovs {
        for &aov in &aovs {
            let path = aov_path(&args.output, aov);
            write_exr(&path, &images.get(aov))?;
            if !args.quiet {
                eprintln!("vkshade: wrote {}", path.display());
            }
        }
    }
    match &frame.color {
        Rendered::Srgb8(image) => {
            let text = png_text(&renderer, &scene_path.display().to_string());
            let compression = args
                .png_compression
                .map_or(PngCompression::Default, Into::into);
            write_png_with(&args.output, image, &text, compression)?;
        }
        Rendered::Float(image) => write_exr(&args.output, image)?,
    }
    if !args.quiet {
        eprintln!(
            "vkshade: wrote {} ({}x{}, {} object(s), {} light(s)) on {}",
            args.output.display(),
            scene.image.width,
            scene.image.height,
            scene.objects.len(),
            scene.lights.len(),
            device.info.name
        );
    }
    Ok(())
}

/// `vkshade render a.toml b.toml -o DIR`: every scene into DIR/<scene>.png, rendering one while
/// the previous is encoded.
fn render_several(args: RenderArgs) -> anyhow::Result<()> {
    if args.aov.is_some() {
        usage_error("--aov needs a single scene and an image file as the output");
    }
    let mut jobs = Vec::new();
    let mut names = std::collections::BTreeSet::new();
    for path in &args.scenes {
        let mut scene = Scene::load(path)?;
        args.overrides.apply(&mut scene);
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
            for line in explain(&scene, RenderOptions::new(TargetFormat::Srgb8)) {
                println!("{}: {line}", path.display());
            }
        }
        jobs.push((scene, args.output.join(format!("{stem}.png"))));
    }
    std::fs::create_dir_all(&args.output)
        .with_context(|| format!("{}: cannot create the folder", args.output.display()))?;
    vkshade::interrupt::install();
    let device = open_device(args.device.as_deref())?;
    let mut renderer = Renderer::new(&device)?;
    let bar = progress_bar(jobs.len(), "scenes", args.quiet);
    let compression = args
        .png_compression
        .map_or(PngCompression::Fast, Into::into);
    let stats = vkshade::batch::render_all(&mut renderer, &jobs, compression, |done, _| {
        bar.set_position(done as u64)
    });
    bar.finish_and_clear();
    let stats = stats?;
    check_validation(&device)?;
    if !args.quiet {
        for (scene, _) in &jobs {
            print_warnings(scene);
        }
        eprintln!(
            "vkshade: wrote {} image(s) to {} in {:.2} s ({:.1} images/s) on {}",
            stats.frames,
            args.output.display(),
            stats.elapsed.as_secs_f64(),
            stats.frames_per_second(),
            device.info.name
        );
    }
    Ok(())
}

fn turntable(args: TurntableArgs) -> anyhow::Result<()> {
    let mut scene = Scene::load(&args.scene)?;
    args.overrides.apply(&mut scene);
    vkshade::interrupt::install();
    let device = open_device(args.device.as_deref())?;
    let mut renderer = Renderer::new(&device)?;
    let frames = args.frames as usize;
    let bar = progress_bar(frames, "frames", args.quiet);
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
        format,
        args.png_compression.into(),
        |done, _| bar.set_position(done as u64),
    );
    bar.finish_and_clear();
    let stats = stats.map_err(|e| match e {
        e @ vkshade::batch::BatchError::Interrupted { .. } => anyhow::Error::new(e),
        e => anyhow::Error::new(e).context(args.scene.display().to_string()),
    })?;
    check_validation(&device)?;
    if !args.quiet {
        eprintln!(
            "vkshade: wrote {} frames to {} in {:.2} s ({:.1} frames/s; rendering {:.2} s, encoding {:.2} s, overlapped) on {}",
            stats.frames,
            args.output.display(),
            stats.elapsed.as_secs_f64(),
            stats.frames_per_second(),
            stats.render.as_secs_f64(),
            stats.encode.as_secs_f64(),
            device.info.name
        );
    }
    Ok(())
}

/// The images `--aov` asks for.
#[derive(Clone, Debug)]
struct AovList(Vec<Aov>);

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

fn bench(args: BenchArgs) -> anyhow::Result<()> {
    let device = open_device(args.device.as_deref())?;
    let mut renderer = Renderer::new(&device)?;
    let settings = vkshade::bench::BenchSettings {
        size: args.size,
        segments: args.segments,
        warmup: args.warmup,
        frames: args.frames,
    };
    if !args.obj.is_empty() && !matches!(args.suite, BenchSuite::Loading | BenchSuite::All) {
        usage_error("--obj is for `bench loading` (or `bench all`)");
    }
    if args.json {
        if !matches!(args.suite, BenchSuite::Variants) {
            usage_error("--json is available for `bench variants`");
        }
        let rows = vkshade::bench::variants(&mut renderer, &settings)?;
        check_validation(&device)?;
        return bench_json(&settings, &device, &rows);
    }
    let suites: Vec<BenchSuite> = match args.suite {
        BenchSuite::All => vec![
            BenchSuite::Frames,
            BenchSuite::Variants,
            BenchSuite::Batch,
            BenchSuite::Startup,
            BenchSuite::Loading,
        ],
        one => vec![one],
    };
    for suite in suites {
        let lights: Vec<usize> = args.lights.iter().map(|&l| l as usize).collect();
        bench_suite(suite, &mut renderer, &settings, &device, &lights, &args.obj)?;
        println!();
    }
    check_validation(&device)
}

/// The frame benchmark's second table: what the device's own counters say the shaders did.
fn print_invocations(rows: &[vkshade::bench::FrameRow]) {
    let modes = vkshade::bench::FRAME_MODES.len();
    if rows.iter().all(|r| r.invocations.is_none()) {
        return; // the device has no pipeline statistics
    }
    println!();
    println!(
        "Where the time goes (the device's pipeline statistics, one frame each; the light count \
         changes nothing here). Vertex shader runs against the mesh's vertices: how often the \
         rasterizer shades a shared vertex again (why Gouraud lights its vertices once each, in \
         a compute pass before the draw). Fragment shader runs against the covered \
         pixels: lanes spent per pixel (lavapipe shades pixel groups per triangle, so small \
         triangles waste lanes)."
    );
    println!();
    println!(
        "| mesh | size | vertices | vertex shader runs | runs / vertex | covered pixels | fragment shader runs (phong) | runs / pixel |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut seen = std::collections::HashSet::new();
    for chunk in rows.chunks(modes) {
        let r = &chunk[0];
        if !seen.insert((r.mesh, r.size)) {
            continue;
        }
        let of = |mode: &str| {
            chunk
                .iter()
                .find(|row| row.mode == mode)
                .and_then(|row| row.invocations)
        };
        let (Some(floor), Some(phong)) = (of("unlit (floor)"), of("phong")) else {
            continue;
        };
        println!(
            "| {} | {}² | {} | {} | {:.2} | {} | {} | {:.2} |",
            r.mesh,
            r.size,
            r.vertices,
            floor.vertex_invocations,
            floor.vertex_invocations as f64 / r.vertices.max(1) as f64,
            r.covered_pixels,
            phong.fragment_invocations,
            phong.fragment_invocations as f64 / r.covered_pixels.max(1) as f64,
        );
    }
}

fn bench_suite(
    suite: BenchSuite,
    renderer: &mut Renderer,
    settings: &vkshade::bench::BenchSettings,
    device: &Device,
    lights: &[usize],
    obj_files: &[PathBuf],
) -> anyhow::Result<()> {
    match suite {
        BenchSuite::All => {}
        BenchSuite::Frames => {
            println!(
                "Frame times: 8-bit target, median of {} frames after {} warm-up frames, fence-waited wall time \
                 (recording, drawing, copy to the readback buffer), on {}",
                settings.frames,
                settings.warmup,
                device.description()
            );
            let bar = progress_bar(4 * lights.len(), "configurations", false);
            let rows =
                vkshade::bench::frames(renderer, settings, &[512, 1024], lights, |done, _| {
                    bar.set_position(done as u64)
                })?;
            bar.finish_and_clear();
            println!();
            println!(
                "| mesh | triangles | size | lights | unlit (floor) ms | flat ms | gouraud ms | phong ms | toon + outline ms | gouraud / floor | phong / floor |"
            );
            println!("|---|---|---|---|---|---|---|---|---|---|---|");
            for chunk in rows.chunks(vkshade::bench::FRAME_MODES.len()) {
                let ms: Vec<f64> = chunk.iter().map(|r| r.ms).collect();
                let r = &chunk[0];
                println!(
                    "| {} | {} | {}² | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.2} | {:.2} |",
                    r.mesh,
                    r.triangles,
                    r.size,
                    r.lights,
                    ms[0],
                    ms[1],
                    ms[2],
                    ms[3],
                    ms[4],
                    ms[2] / ms[0],
                    ms[3] / ms[0]
                );
            }
            print_invocations(&rows);
        }
        BenchSuite::Startup => bench_startup(settings)?,
        BenchSuite::Loading => {
            let (rows, what) = if obj_files.is_empty() {
                let dir = tempfile::tempdir()?;
                (
                    vkshade::bench::loading(dir.path(), 3)?,
                    " (generated icospheres)",
                )
            } else {
                let rows = obj_files
                    .iter()
                    .map(|path| vkshade::bench::load_timing(path, 3))
                    .collect::<Result<Vec<_>, _>>()?;
                (rows, "")
            };
            println!(
                "Loading OBJ files{what} and computing averaged vertex normals, median of 3 runs:"
            );
            println!();
            println!(
                "| mesh | triangles | file MiB | load ms | normals ms | total ms per 100k triangles |"
            );
            println!("|---|---|---|---|---|---|");
            for row in rows {
                println!(
                    "| {} | {} | {:.1} | {:.1} | {:.1} | {:.1} |",
                    row.mesh,
                    row.triangles,
                    row.bytes as f64 / (1 << 20) as f64,
                    row.load_ms,
                    row.normals_ms,
                    (row.load_ms + row.normals_ms) * 1e5 / row.triangles as f64
                );
            }
        }
        BenchSuite::Batch => bench_batch(renderer, device)?,
        BenchSuite::Variants => {
            println!(
                "Shader variants against the uber shader: {0}x{0}, Phong shading, 8-bit target, median of {1} \
                 frames after {2} warm-up frames, fence-waited wall time, on {3}",
                settings.size,
                settings.frames,
                settings.warmup,
                device.description()
            );
            println!();
            println!("| scene | triangles | specialized (ms) | all effects (ms) | ratio |");
            println!("|---|---|---|---|---|");
            for row in vkshade::bench::variants(renderer, settings)? {
                println!(
                    "| {} | {} | {:.1} | {:.1} | {:.2} |",
                    row.scene,
                    row.triangles,
                    row.specialized_ms,
                    row.all_effects_ms,
                    row.ratio()
                );
            }
        }
    }
    Ok(())
}

/// Process start → PNG written, median of 5 runs of this very binary, on the example scene at
/// 512², with Mesa's shader cache in a fresh folder each run (cold) and in one warmed folder (warm).
fn bench_startup(settings: &vkshade::bench::BenchSettings) -> anyhow::Result<()> {
    let exe = std::env::current_exe()?;
    let dir = tempfile::tempdir()?;
    let scene = dir.path().join("sphere.toml");
    std::fs::write(&scene, include_str!("../scenes/sphere.toml"))?;
    let out = dir.path().join("sphere.png");
    let run = |cache: &Path| -> anyhow::Result<std::time::Duration> {
        let started = std::time::Instant::now();
        let status = std::process::Command::new(&exe)
            .args(["render", "-q", "--width", "512", "--height", "512", "-o"])
            .arg(&out)
            .arg(&scene)
            .env("MESA_SHADER_CACHE_DIR", cache)
            .env_remove("MESA_SHADER_CACHE_DISABLE")
            .status()?;
        anyhow::ensure!(status.success(), "the render failed");
        Ok(started.elapsed())
    };
    let runs = settings.frames.clamp(3, 9) as usize;
    let mut cold = Vec::new();
    for i in 0..runs {
        cold.push(run(&dir.path().join(format!("cold-cache-{i}")))?);
    }
    let warm_cache = dir.path().join("warm-cache");
    run(&warm_cache)?;
    let mut warm = Vec::new();
    for _ in 0..runs {
        warm.push(run(&warm_cache)?);
    }
    println!(
        "Cold start: process start to a 512² PNG of scenes/sphere.toml, median of {runs} runs:"
    );
    println!();
    println!("| Mesa shader cache | ms |");
    println!("|---|---|");
    println!(
        "| cold (a fresh cache folder each run) | {:.0} |",
        vkshade::bench::median_ms(&mut cold)
    );
    println!("| warm | {:.0} |", vkshade::bench::median_ms(&mut warm));
    Ok(())
}

/// A 60-frame turntable of the example sphere at 512²: render only (no files), encode only (the
/// same frames, PNG fast, one thread), and the batch with both overlapped.
fn bench_batch(renderer: &mut Renderer, device: &Device) -> anyhow::Result<()> {
    let frames = 60;
    let mut scene = Scene::from_toml(include_str!("../scenes/sphere.toml"), "sphere.toml")?;
    scene.override_with(None, Some(512), Some(512));
    let mut prepared = renderer.prepare(&scene, RenderOptions::new(TargetFormat::Srgb8))?;
    renderer.draw(&prepared)?;
    let mut images = Vec::new();
    let started = std::time::Instant::now();
    for i in 0..frames {
        prepared.set_camera(&scene, &vkshade::batch::orbit(&scene.camera, i, frames));
        renderer.draw(&prepared)?;
        images.push(prepared.read().color);
    }
    let render = started.elapsed();
    let dir = tempfile::tempdir()?;
    let started = std::time::Instant::now();
    for (i, image) in images.iter().enumerate() {
        if let Rendered::Srgb8(image) = image {
            write_png_with(
                &dir.path().join(format!("e{i}.png")),
                image,
                &[],
                PngCompression::Fast,
            )?;
        }
    }
    let encode = started.elapsed();
    let default_started = std::time::Instant::now();
    if let Some(Rendered::Srgb8(image)) = images.first() {
        write_png_with(
            &dir.path().join("default.png"),
            image,
            &[],
            PngCompression::Default,
        )?;
    }
    let default_one = default_started.elapsed();
    let stats = vkshade::batch::turntable(
        renderer,
        &scene,
        &dir.path().join("batch"),
        frames,
        TargetFormat::Srgb8,
        PngCompression::Fast,
        |_, _| {},
    )?;
    let per = |d: std::time::Duration| d.as_secs_f64() * 1e3 / frames as f64;
    let sequential = 1e3 / (per(render) + per(encode));
    println!(
        "Batch: a {frames}-frame turntable of scenes/sphere.toml at 512² on {}:",
        device.description()
    );
    println!();
    println!("| | ms per frame | frames/s |");
    println!("|---|---|---|");
    println!(
        "| render only (draw + readback) | {:.1} | {:.1} |",
        per(render),
        1e3 / per(render)
    );
    println!(
        "| encode only (PNG fast, one thread) | {:.1} | {:.1} |",
        per(encode),
        1e3 / per(encode)
    );
    println!(
        "| encode one frame with PNG default | {:.1} | |",
        default_one.as_secs_f64() * 1e3
    );
    println!(
        "| batch (`vkshade turntable`, overlapped) | {:.1} | {:.1} |",
        1e3 / stats.frames_per_second(),
        stats.frames_per_second()
    );
    println!();
    println!(
        "batch / (1 / (t_render + t_encode)) = {:.2}",
        stats.frames_per_second() / sequential
    );
    Ok(())
}

fn sample_counts(flags: vk::SampleCountFlags) -> String {
    (0..7)
        .map(|bit| 1u32 << bit)
        .filter(|&n| flags.contains(vk::SampleCountFlags::from_raw(n)))
        .map(|n| n.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

fn info(wanted: Option<&str>) -> anyhow::Result<()> {
    let instance = Instance::new(&InstanceOptions::from_env())?;
    if let Some(warning) = &instance.warning {
        eprintln!("vkshade: warning: {warning}");
    }
    let (devices, chosen) = list_devices(&instance, wanted)?;
    println!("Vulkan devices:");
    for (i, d) in devices.iter().enumerate() {
        let mark = if i == chosen { "  <- used" } else { "" };
        println!(
            "  [{i}] {} ({}, Vulkan {}, driver: {}){mark}",
            d.name, d.kind, d.api_version, d.driver
        );
        if let Some(why) = &d.unsuitable {
            println!("      not usable: {why}");
        }
    }
    let d = &devices[chosen];
    let l = &d.limits;
    println!("Used: {}", d.name);
    println!("Key limits:");
    println!(
        "  maxImageDimension2D           {}",
        l.max_image_dimension2_d
    );
    println!(
        "  maxPushConstantsSize          {} bytes",
        l.max_push_constants_size
    );
    println!(
        "  maxUniformBufferRange         {} bytes",
        l.max_uniform_buffer_range
    );
    println!(
        "  maxBoundDescriptorSets        {}",
        l.max_bound_descriptor_sets
    );
    println!(
        "  maxVertexInputAttributes      {}",
        l.max_vertex_input_attributes
    );
    println!(
        "  maxFragmentOutputAttachments  {}",
        l.max_fragment_output_attachments
    );
    println!(
        "  framebufferColorSampleCounts  {}",
        sample_counts(l.framebuffer_color_sample_counts)
    );
    println!(
        "  framebufferDepthSampleCounts  {}",
        sample_counts(l.framebuffer_depth_sample_counts)
    );
    println!(
        "  timestamps                    {} (period {} ns)",
        if l.timestamp_compute_and_graphics == vk::TRUE {
            "yes"
        } else {
            "no"
        },
        l.timestamp_period
    );
    println!(
        "Validation layer: {}",
        if instance.validating() {
            "on"
        } else {
            "off (set VKSHADE_VALIDATION=1 to enable)"
        }
    );
    Ok(())
}

// ---- Students' shaders: `render --frag/--vert` and `vkshade grade` -------------------------

/// `--frag` / `--vert`: a student's stages in place of vkshade's.
#[derive(clap::Args)]
struct StudentShaderArgs {
    /// Your fragment shader (GLSL), compiled at run time against docs/shader-interface.md. It
    /// replaces fragment_lit.frag, and every object is drawn with Phong shading (fragment-lit);
    /// with --pipeline gouraud it replaces vertex_lit.frag instead.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["shading", "aov"])]
    frag: Option<PathBuf>,
    /// Your vertex shader (GLSL). With --frag it replaces fragment_lit.vert (Phong shading);
    /// alone it replaces vertex_lit.vert and every object is drawn with Gouraud shading.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["shading", "aov"])]
    vert: Option<PathBuf>,
    /// Which pipeline --frag/--vert replace stages of: phong (fragment_lit.vert + .frag) or
    /// gouraud (vertex_lit.vert + .frag). Default: phong with --frag, gouraud with --vert alone.
    #[arg(long, value_enum, value_name = "PIPELINE")]
    pipeline: Option<StudentPipeline>,
}

/// The pipelines whose stages students may replace.
#[derive(Clone, Copy, ValueEnum)]
enum StudentPipeline {
    /// Phong shading: fragment_lit.vert + fragment_lit.frag.
    Phong,
    /// Gouraud shading: vertex_lit.vert + vertex_lit.frag.
    Gouraud,
}

impl StudentPipeline {
    fn method(self) -> ShadingMethod {
        match self {
            StudentPipeline::Phong => ShadingMethod::Phong,
            StudentPipeline::Gouraud => ShadingMethod::Gouraud,
        }
    }
}

/// Compiles the student's stages, prints compiler errors as a compiler does (`file:line:col:
/// error: …` and the source line), and forces every object of `scene` to their method.
fn student_stages(
    args: &StudentShaderArgs,
    scene: &mut Scene,
) -> anyhow::Result<Option<vkshade::user_shader::StageOverrides>> {
    let Some(stages) = compile_student(args.vert.as_deref(), args.frag.as_deref(), args.pipeline)?
    else {
        return Ok(None);
    };
    scene.override_with(Some(stages.method), None, None);
    Ok(Some(stages))
}

/// `--frag` (and `--vert`): Phong shading; `--vert` alone: Gouraud shading; `--pipeline` says
/// which explicitly.
fn compile_student(
    vert: Option<&Path>,
    frag: Option<&Path>,
    pipeline: Option<StudentPipeline>,
) -> anyhow::Result<Option<vkshade::user_shader::StageOverrides>> {
    use vkshade::gpu::shaders::ShaderStage;
    use vkshade::user_shader::{StageOverrides, UserShader, UserShaderError};
    if vert.is_none() && frag.is_none() {
        if pipeline.is_some() {
            usage_error("--pipeline says which pipeline --frag/--vert replace: name a shader too");
        }
        return Ok(None);
    }
    let compile = |path: &Path, stage| {
        UserShader::compile(path, stage).map_err(|e| match e {
            UserShaderError::Compile(message) => {
                eprintln!("{message}");
                anyhow::anyhow!("{}: the shader did not compile", path.display())
            }
            other => anyhow::anyhow!("{other}"),
        })
    };
    let vertex = vert.map(|p| compile(p, ShaderStage::Vertex)).transpose()?;
    let fragment = frag
        .map(|p| compile(p, ShaderStage::Fragment))
        .transpose()?;
    let method = match pipeline {
        Some(pipeline) => pipeline.method(),
        None if fragment.is_some() => ShadingMethod::Phong,
        None => ShadingMethod::Gouraud,
    };
    // An interface error already names the file: no "vkshade: error: file: error:" twice.
    let stages = StageOverrides::new(method, vertex.as_ref(), fragment.as_ref())
        .map_err(|e| anyhow::anyhow!("{}", e.to_string().replacen(": error: ", ": ", 1)))?;
    Ok(Some(stages))
}

#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("stages").required(true).multiple(true).args(["frag", "vert"])))]
struct GradeArgs {
    /// Your fragment shader: graded against fragment_lit.frag (Phong shading), or with
    /// --pipeline gouraud against vertex_lit.frag.
    #[arg(long, value_name = "FILE")]
    frag: Option<PathBuf>,
    /// Your vertex shader: with --frag against fragment_lit.vert; alone against vertex_lit.vert
    /// (Gouraud shading).
    #[arg(long, value_name = "FILE")]
    vert: Option<PathBuf>,
    /// Which pipeline your stages replace stages of: phong or gouraud (default: phong with
    /// --frag, gouraud with --vert alone).
    #[arg(long, value_enum, value_name = "PIPELINE")]
    pipeline: Option<StudentPipeline>,
    /// Grade on the *.toml scenes of this folder instead of the built-in ones (scenes/grade/).
    #[arg(long, value_name = "DIR")]
    scenes: Option<PathBuf>,
    /// Where the difference heatmaps of failing scenes go (created when needed).
    #[arg(long, value_name = "DIR", default_value = "grade-out")]
    out: PathBuf,
    /// Pick the Vulkan device whose name contains this (case-insensitive).
    #[arg(long, value_name = "NAME")]
    device: Option<String>,
    /// Print the results as JSON.
    #[arg(long)]
    json: bool,
}

fn grade(args: GradeArgs) -> anyhow::Result<()> {
    use vkshade::grade::{self as g, HEATMAP_SCALE, PASS_MAX_ABS, PASS_RMSE};
    let stages = compile_student(args.vert.as_deref(), args.frag.as_deref(), args.pipeline)?
        .context("name a shader with --frag or --vert")?;
    let scenes = match &args.scenes {
        Some(dir) => g::scenes_in(dir)?,
        None => g::builtin_scenes(),
    };
    let device = open_device(args.device.as_deref())?;
    let mut renderer = Renderer::new(&device)?;
    let mut results = Vec::new();
    for scene in &scenes {
        let result = g::grade(&mut renderer, scene, stages)
            .with_context(|| format!("grading scene {}", scene.name))?;
        let heatmap = if result.passed {
            None
        } else {
            std::fs::create_dir_all(&args.out)
                .with_context(|| format!("{}: cannot create the folder", args.out.display()))?;
            let path = args.out.join(format!("{}-difference.png", result.name));
            let image =
                vkshade::image::compare::heatmap(&result.expected, &result.actual, HEATMAP_SCALE)?;
            write_png(&path, &image, &[])?;
            let signed = g::signed_difference(&result.expected, &result.actual, HEATMAP_SCALE);
            write_png(
                &args.out.join(format!("{}-signed.png", result.name)),
                &signed,
                &[],
            )?;
            Some(path)
        };
        results.push((result, heatmap));
    }
    check_validation(&device)?;
    let failed = results.iter().filter(|(r, _)| !r.passed).count();
    let replaced = stages.replaced().join(" + ");
    if args.json {
        let scenes: Vec<serde_json::Value> = results
            .iter()
            .map(|(r, heatmap)| {
                serde_json::json!({
                    "scene": r.name,
                    "tests": r.description,
                    "passed": r.passed,
                    "rmse": r.stats.rmse,
                    "max_abs": r.stats.max_abs,
                    "mean_abs": r.stats.mean_abs,
                    "worst": [r.stats.worst.0, r.stats.worst.1],
                    "expected_at_worst": r.expected_at_worst,
                    "actual_at_worst": r.actual_at_worst,
                    "heatmap": heatmap.as_ref().map(|p| p.display().to_string()),
                    "signed_difference": heatmap.as_ref().map(|_| {
                        args.out.join(format!("{}-signed.png", r.name)).display().to_string()
                    }),
                    "hint": r.hint,
                })
            })
            .collect();
        let report = serde_json::json!({
            "passed": failed == 0,
            "method": stages.method.name(),
            "replaces": stages.replaced(),
            "tolerance": { "max_abs": PASS_MAX_ABS, "rmse": PASS_RMSE },
            "scenes": scenes,
        });
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "Grading against {replaced} ({} shading); a scene passes with max |Δ| ≤ {PASS_MAX_ABS:e} and RMSE ≤ {PASS_RMSE:e} (linear float)",
            stages.method.name()
        );
        for (r, heatmap) in &results {
            let figures = format!(
                "RMSE {:.2e}, max |Δ| {:.2e} at ({}, {})",
                r.stats.rmse, r.stats.max_abs, r.stats.worst.0, r.stats.worst.1
            );
            if r.passed {
                println!("PASS {}: {figures}", r.name);
            } else {
                let rgb = |c: [f32; 3]| format!("({:.4}, {:.4}, {:.4})", c[0], c[1], c[2]);
                println!(
                    "FAIL {}: {figures}: reference {}, yours {}",
                    r.name,
                    rgb(r.expected_at_worst),
                    rgb(r.actual_at_worst)
                );
                if !r.description.is_empty() {
                    println!("     this scene tests: {}", r.description);
                }
                if let Some(hint) = &r.hint {
                    println!("     likely: {hint}");
                }
                if let Some(path) = heatmap {
                    println!(
                        "     difference: {} (white = {HEATMAP_SCALE} off); signed: {} (blue: the reference is brighter, orange: yours is)",
                        path.display(),
                        args.out.join(format!("{}-signed.png", r.name)).display()
                    );
                }
            }
        }
    }
    if failed > 0 {
        bail!("{failed} of {} scene(s) failed", results.len());
    }
    if !args.json {
        println!("all {} scenes pass", results.len());
    }
    Ok(())
}

// ---- `vkshade gallery` -------------------------------------------------------------------

#[derive(clap::Args)]
struct GalleryArgs {
    /// The folder (created if missing) that receives every picture, under the names docs/ links.
    #[arg(short, long, value_name = "DIR")]
    output: PathBuf,
    /// The vkshade checkout whose scenes/ and tests/data/ the pictures are rendered from.
    #[arg(long, value_name = "DIR", default_value = ".")]
    root: PathBuf,
    /// Pick the Vulkan device whose name contains this (case-insensitive).
    #[arg(long, value_name = "NAME")]
    device: Option<String>,
    /// Print nothing but errors (no progress bar, no warnings).
    #[arg(short, long)]
    quiet: bool,
}

/// Every figure of `vkshade::gallery::FIGURES` rendered, and every one of
/// `vkshade::figures::DRAWN` drawn (`vkshade::gallery::render`).
fn gallery(args: GalleryArgs) -> anyhow::Result<()> {
    use vkshade::gallery::{FIGURES, jobs};
    let first = args.root.join(FIGURES[0].scene);
    if !first.is_file() {
        bail!(
            "{}: not a vkshade checkout (no {}); run from one or pass --root",
            args.root.display(),
            FIGURES[0].scene
        );
    }
    let jobs = jobs(&args.root, &args.output)?;
    std::fs::create_dir_all(&args.output)
        .with_context(|| format!("{}: cannot create the folder", args.output.display()))?;
    let device = open_device(args.device.as_deref())?;
    let mut renderer = Renderer::new(&device)?;
    let total = FIGURES.len() + vkshade::figures::DRAWN.len();
    let bar = progress_bar(total, "pictures", args.quiet);
    let stats = vkshade::gallery::render(&mut renderer, &args.root, &args.output, |done, _| {
        bar.set_position(done as u64)
    })?;
    bar.finish_and_clear();
    check_validation(&device)?;
    if !args.quiet {
        for (scene, _) in &jobs {
            print_warnings(scene);
        }
        eprintln!(
            "vkshade: wrote {} picture(s) and {} drawn figure(s) to {} in {:.2} s on {}",
            stats.rendered,
            stats.drawn,
            args.output.display(),
            stats.elapsed.as_secs_f64(),
            device.info.name
        );
    }
    Ok(())
}

// ---- `vkshade check` --------------------------------------------------------------------

#[derive(clap::Args)]
struct CheckArgs {
    /// The scene file (TOML).
    scene: PathBuf,
    /// Print the result as JSON (also on failure, on stdout; the exit code is the same).
    #[arg(long)]
    json: bool,
}

/// `Scene::load` reads and validates everything (mesh files included) without a device.
fn check(args: CheckArgs) -> anyhow::Result<()> {
    let result = Scene::load(&args.scene);
    match (result, args.json) {
        (Ok(scene), false) => {
            let mut line = format!(
                "ok: {} object(s), {} light(s)",
                scene.objects.len(),
                scene.lights.len()
            );
            if scene.warnings.is_empty() {
                line += ", no warnings";
            } else {
                line += &format!(", {} warning(s)", scene.warnings.len());
            }
            println!("{line}");
            for warning in &scene.warnings {
                println!("warning: {warning}");
            }
            Ok(())
        }
        (Ok(scene), true) => {
            let report = serde_json::json!({
                "ok": true,
                "scene": args.scene.display().to_string(),
                "objects": scene.objects.len(),
                "lights": scene.lights.len(),
                "warnings": scene.warnings,
            });
            println!("{}", serde_json::to_string_pretty(&report)?);
            Ok(())
        }
        (Err(e), false) => Err(e.into()),
        (Err(e), true) => {
            let report = serde_json::json!({
                "ok": false,
                "scene": args.scene.display().to_string(),
                "error": e.to_string(),
            });
            println!("{}", serde_json::to_string_pretty(&report)?);
            Err(e.into())
        }
    }
}

// ---- `vkshade diff` ---------------------------------------------------------------------

const DIFF_EXIT_CODES: &str = "\
Exit codes:
  0  the images match (within the tolerance)
  1  they do not
  2  they could not be compared (unreadable file, different sizes) or a usage error

PNGs are compared in units of the 8-bit sRGB-encoded value, EXRs in linear units; a PNG against
an EXR compares the EXR sRGB-encoded (clamped to [0, 1]). RGB channels only.";

#[derive(clap::Args)]
struct DiffArgs {
    /// The expected image (.png or .exr).
    expected: PathBuf,
    /// The actual image (.png or .exr).
    actual: PathBuf,
    /// A pixel differs when its largest channel difference exceeds this (default: 2.5/255 for
    /// PNGs, 0.01 for EXRs, as the golden tests).
    #[arg(long, value_name = "T")]
    threshold: Option<f64>,
    /// At most this share of the pixels may differ (default 0.005).
    #[arg(long, value_name = "FRACTION")]
    max_over: Option<f64>,
    /// The mean channel difference may be at most this (default: 0.5/255 for PNGs, 1e-3 for EXRs).
    #[arg(long, value_name = "M")]
    max_mean: Option<f64>,
    /// Also fail when the SSIM of the luminances is below this (1 = identical).
    #[arg(long, value_name = "S")]
    min_ssim: Option<f64>,
    /// Write a heatmap of the differences (black = equal, white = 10 × the threshold).
    #[arg(long, value_name = "FILE.png")]
    heatmap: Option<PathBuf>,
    /// Print the figures as JSON.
    #[arg(long)]
    json: bool,
}

/// Reads a PNG (as encoded units in [0, 1]) or an EXR (linear); `true` for a PNG.
fn read_image(path: &Path) -> anyhow::Result<(vkshade::image::FloatImage, bool)> {
    match output_format(path) {
        Some(TargetFormat::Srgb8) => Ok((vkshade::image::read_png(path)?.to_unit_float(), true)),
        Some(TargetFormat::Float32) => Ok((vkshade::image::read_exr(path)?, false)),
        None => bail!("{}: not a .png or .exr file", path.display()),
    }
}

fn srgb_encoded(image: &vkshade::image::FloatImage) -> vkshade::image::FloatImage {
    let encode = |c: f32| vkshade::image::srgb_encode(f64::from(c)) as f32;
    vkshade::image::FloatImage {
        width: image.width,
        height: image.height,
        pixels: image
            .pixels
            .iter()
            .map(|p| [encode(p[0]), encode(p[1]), encode(p[2]), p[3]])
            .collect(),
    }
}

fn diff(args: DiffArgs) -> ExitCode {
    match diff_images(&args) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(error) => {
            let message: Vec<String> = error.chain().map(|e| e.to_string()).collect();
            let message = message.join(": ");
            if args.json {
                println!(
                    "{}",
                    serde_json::json!({ "verdict": "error", "error": message })
                );
            }
            eprintln!("vkshade: error: {message}");
            ExitCode::from(2)
        }
    }
}

/// Whether the images match; an error when they cannot be compared.
fn diff_images(args: &DiffArgs) -> anyhow::Result<bool> {
    use vkshade::image::compare::{self, Tolerance};
    let (expected, expected_png) = read_image(&args.expected)?;
    let (actual, actual_png) = read_image(&args.actual)?;
    let png = expected_png || actual_png;
    let (expected, actual) = match (expected_png, actual_png) {
        (true, false) => (expected, srgb_encoded(&actual)),
        (false, true) => (srgb_encoded(&expected), actual),
        _ => (expected, actual),
    };
    let base = if png {
        Tolerance::SRGB8
    } else {
        Tolerance::FLOAT
    };
    let tolerance = Tolerance {
        threshold: args.threshold.unwrap_or(base.threshold),
        max_over_fraction: args.max_over.unwrap_or(base.max_over_fraction),
        max_mean_abs: args.max_mean.unwrap_or(base.max_mean_abs),
    };
    for (name, value) in [
        ("--threshold", tolerance.threshold),
        ("--max-over", tolerance.max_over_fraction),
        ("--max-mean", tolerance.max_mean_abs),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            bail!("{name} must be a finite number ≥ 0, not {value}");
        }
    }
    let stats = compare::compare(&expected, &actual, tolerance.threshold, |_, _| true)?;
    let ssim = compare::ssim(&expected, &actual)?;
    let matches = tolerance.accepts(&stats) && args.min_ssim.is_none_or(|min| ssim >= min);
    if let Some(path) = &args.heatmap {
        let scale = if tolerance.threshold > 0.0 {
            10.0 * tolerance.threshold
        } else {
            0.1
        };
        write_png(path, &compare::heatmap(&expected, &actual, scale)?, &[])?;
    }
    let verdict = if matches { "match" } else { "mismatch" };
    if args.json {
        let report = serde_json::json!({
            "verdict": verdict,
            "expected": args.expected.display().to_string(),
            "actual": args.actual.display().to_string(),
            "units": if png { "srgb-encoded" } else { "linear" },
            "pixels": stats.pixels,
            "mean_abs": stats.mean_abs,
            "rmse": stats.rmse,
            "max_abs": stats.max_abs,
            "worst": [stats.worst.0, stats.worst.1],
            "over_threshold": stats.over_threshold,
            "over_fraction": stats.over_fraction(),
            "ssim": ssim,
            "tolerance": {
                "threshold": tolerance.threshold,
                "max_over_fraction": tolerance.max_over_fraction,
                "max_mean_abs": tolerance.max_mean_abs,
                "min_ssim": args.min_ssim,
            },
            "heatmap": args.heatmap.as_ref().map(|p| p.display().to_string()),
        });
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("{verdict}: {stats}, SSIM {ssim:.5}");
    }
    Ok(matches)
}

// ---- `vkshade bench --json` -------------------------------------------------------------

fn bench_json(
    settings: &vkshade::bench::BenchSettings,
    device: &Device,
    rows: &[vkshade::bench::VariantRow],
) -> anyhow::Result<()> {
    let rows: Vec<serde_json::Value> = rows
        .iter()
        .map(|row| {
            serde_json::json!({
                "scene": row.scene,
                "triangles": row.triangles,
                "specialized_ms": row.specialized_ms,
                "all_effects_ms": row.all_effects_ms,
                "ratio": row.ratio(),
            })
        })
        .collect();
    let report = serde_json::json!({
        "suite": "variants",
        "device": device.description(),
        "size": settings.size,
        "segments": settings.segments,
        "frames": settings.frames,
        "warmup": settings.warmup,
        "rows": rows,
    });
    println!("{}", serde_json::to_string_pretty(&report)?);
    Ok(())
}

// ---- vkshade study ------------------------------------------------------------------------

/// The example scene, built in: `vkshade study` works from any folder.
const EXAMPLE_SPHERE: &str = include_str!("../scenes/sphere.toml");

#[derive(clap::Args)]
struct StudyArgs {
    /// The scene: one sphere object (`mesh = { sphere = ... }`, uniform scale), whose segments,
    /// image size, background and MSAA the study sets. Default: the example scenes/sphere.toml
    /// (built in).
    #[arg(long, value_name = "FILE")]
    scene: Option<PathBuf>,
    /// The folder to write study.csv, study.md, accuracy_vs_time.png and strip.png into
    /// (created if missing).
    #[arg(long, value_name = "DIR", default_value = "study")]
    out: PathBuf,
    /// Shading methods, comma-separated. Default: flat,gouraud,phong.
    #[arg(long, value_enum, value_delimiter = ',', value_name = "LIST")]
    shading: Vec<ShadingArg>,
    /// Sphere segments, comma-separated (rings = segments / 2). Default: 8,16,32,64,128,256,512
    /// (--quick: 8,32,128,512).
    #[arg(long, value_delimiter = ',', value_name = "LIST",
          value_parser = clap::value_parser!(u32).range(3..=4096))]
    segments: Vec<u32>,
    /// Square image sizes, comma-separated. Default: 256,512,1024 (--quick: 256,512).
    #[arg(long, value_delimiter = ',', value_name = "LIST",
          value_parser = clap::value_parser!(u32).range(1..=16384))]
    sizes: Vec<u32>,
    /// Frames timed per configuration (the median is reported). Default: 15 (--quick: 5).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    frames: Option<u32>,
    /// Frames drawn first and not timed (lavapipe compiles shaders at the first draw).
    /// Default: 3 (--quick: 2).
    #[arg(long)]
    warmup: Option<u32>,
    /// A one-minute version: fewer sizes, tessellations and frames (flags given still win).
    #[arg(long)]
    quick: bool,
    /// Pick the Vulkan device whose name contains this (case-insensitive).
    #[arg(long, value_name = "NAME")]
    device: Option<String>,
    /// No progress bar and no summary, only errors.
    #[arg(short, long)]
    quiet: bool,
}

fn study(args: StudyArgs) -> anyhow::Result<()> {
    use std::io::IsTerminal as _;
    use vkshade::study::{self, StudyPlan};

    let (scene, scene_name) = match &args.scene {
        Some(path) => (Scene::load(path)?, path.display().to_string()),
        None => (
            Scene::from_toml(EXAMPLE_SPHERE, "scenes/sphere.toml")?,
            "scenes/sphere.toml".to_string(),
        ),
    };
    // Refuse a scene without an analytic image before opening Vulkan.
    vkshade::shading::analytic::AnalyticSphere::from_scene(&scene)
        .with_context(|| scene_name.clone())?;
    let mut plan = if args.quick {
        StudyPlan::quick()
    } else {
        StudyPlan::full()
    };
    if !args.shading.is_empty() {
        plan.methods = args.shading.iter().map(|&s| s.into()).collect();
        plan.methods.dedup();
    }
    if !args.segments.is_empty() {
        plan.segments = args.segments.clone();
    }
    if !args.sizes.is_empty() {
        plan.sizes = args.sizes.clone();
    }
    plan.frames = args.frames.unwrap_or(plan.frames);
    plan.warmup = args.warmup.unwrap_or(plan.warmup);
    if args.out.exists() && !args.out.is_dir() {
        bail!("{}: not a folder", args.out.display());
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create the folder", args.out.display()))?;

    let device = open_device(args.device.as_deref())?;
    let mut renderer = Renderer::new(&device)?;
    let bar = if args.quiet || !std::io::stderr().is_terminal() {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(plan.configurations() as u64)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:32}] {pos}/{len} {msg} (about {eta} left)",
        )
        .map(|s| s.progress_chars("=> "))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let result = study::run(
        &mut renderer,
        &scene,
        &scene_name,
        &plan,
        |done, _, what| {
            bar.set_position(done as u64);
            bar.set_message(what.to_string());
        },
    );
    bar.finish_and_clear();
    let result = result?;
    check_validation(&device)?;
    let written = study::write_outputs(&result, &args.out)?;
    if !args.quiet {
        eprintln!(
            "vkshade: {} configurations in {:.1} s on {}",
            result.rows.len(),
            result.total.as_secs_f64(),
            device.info.name
        );
        for path in written {
            eprintln!("vkshade: wrote {}", path.display());
        }
    }
    Ok(())
}
