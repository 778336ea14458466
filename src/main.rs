//! The `vkshade` command line. Parsing arguments and printing errors only; the work is in the library.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context as _, bail};
use clap::{Parser, Subcommand, ValueEnum};

use vkshade::gpu::{Device, Instance, InstanceOptions, list_devices, vk};
use vkshade::image::{Rendered, write_exr, write_png};
use vkshade::render::{Aov, RenderOptions, Renderer, TargetFormat, explain};
use vkshade::scene::Scene;
use vkshade::shading::ShadingMethod;

const EXIT_CODES: &str = "\
Exit codes:
  0  success
  1  a render or input error (bad scene, no Vulkan device, GPU failure)
  2  a usage error (unknown flag, missing argument, bad value)

Environment:
  VKSHADE_VALIDATION=1     enable VK_LAYER_KHRONOS_validation; any validation error or warning
                           then fails the command (exit 1)
  VK_ICD_FILENAMES=FILE    the Vulkan loader's choice of drivers, e.g. lavapipe's
                           /usr/share/vulkan/icd.d/lvp_icd.x86_64.json
  VKSHADE_VULKAN_LIBRARY   load this Vulkan loader instead of the system's libvulkan.so.1";

#[derive(Parser)]
#[command(
    name = "vkshade",
    version,
    about = "Offscreen Vulkan renderer of classic shading (Phong's lighting model, Gouraud and Phong shading)",
    long_about = "vkshade renders scenes described in TOML files to PNG (8-bit sRGB) or EXR (linear float32), \
                  implementing the lighting model of the course notes \"Shading in OpenGL\": \
                  I = k_a I_a + Σ_l k_d I_l (N·L) + k_s I_l (R·V)^n, per vertex (Gouraud) or per fragment (Phong).",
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
    /// Measure what accuracy costs in time: every shading method at many tessellations and
    /// image sizes, timed and compared with the analytic sphere; writes a CSV, a Markdown report,
    /// a chart and an image strip.
    #[command(after_help = EXIT_CODES)]
    Study(StudyArgs),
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
    /// The scene file (TOML). See README.md for the format; scenes/sphere.toml is an example.
    scene: PathBuf,
    /// Output image: .png (8-bit sRGB) or .exr (linear float32 RGBA, no tone mapping).
    #[arg(short, long, value_name = "FILE", value_parser = parse_output)]
    output: PathBuf,
    /// Shading method for every object, overriding the scene.
    #[arg(long, value_enum)]
    shading: Option<ShadingArg>,
    /// Image width in pixels, overriding the scene.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    width: Option<u32>,
    /// Image height in pixels, overriding the scene.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    height: Option<u32>,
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
    /// Print, per object, what the scene uses and which shader variant it got.
    #[arg(long)]
    explain: bool,
    /// Print nothing but errors (no warnings, no progress).
    #[arg(short, long)]
    quiet: bool,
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
}

#[derive(Clone, Copy, ValueEnum)]
enum BenchSuite {
    Variants,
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
}

impl From<ShadingArg> for ShadingMethod {
    fn from(arg: ShadingArg) -> Self {
        match arg {
            ShadingArg::Gouraud => ShadingMethod::Gouraud,
            ShadingArg::Phong => ShadingMethod::Phong,
            ShadingArg::VertexColors => ShadingMethod::VertexColors,
            ShadingArg::Flat => ShadingMethod::Flat,
        }
    }
}

fn parse_output(value: &str) -> Result<PathBuf, String> {
    let path = PathBuf::from(value);
    match output_format(&path) {
        Some(_) => Ok(path),
        None => Err("the output must end in .png or .exr".to_string()),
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
        Command::Study(args) => study(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            // One line: the context chain, outermost first.
            let message: Vec<String> = error.chain().map(|e| e.to_string()).collect();
            eprintln!("vkshade: error: {}", message.join(": "));
            ExitCode::from(1)
        }
    }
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

fn render(args: RenderArgs) -> anyhow::Result<()> {
    let mut scene = Scene::load(&args.scene)?;
    scene.override_with(args.shading.map(Into::into), args.width, args.height);
    let format = output_format(&args.output).context("the output must end in .png or .exr")?;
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
    };
    if args.explain {
        for line in explain(&scene, options) {
            println!("{line}");
        }
    }

    let device = open_device(args.device.as_deref())?;
    let mut renderer = Renderer::new(&device)?;
    let frame = renderer.render_frame(&scene, options)?;
    check_validation(&device)?;
    // Advice (the notes' parameter tips) once the picture exists; an error stays one line.
    if !args.quiet {
        for warning in &scene.warnings {
            eprintln!("vkshade: warning: {warning}");
        }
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
            let text = [
                ("Software", format!("vkshade {}", env!("CARGO_PKG_VERSION"))),
                ("Device", device.description()),
                ("Scene", args.scene.display().to_string()),
            ];
            write_png(&args.output, image, &text)?;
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
    match args.suite {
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
            for row in vkshade::bench::variants(&mut renderer, &settings)? {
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
    check_validation(&device)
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
