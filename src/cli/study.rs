//! `vkshade study`: what accuracy costs in time.

use std::path::PathBuf;

use anyhow::{Context as _, bail};

use vkshade::render::Renderer;
use vkshade::scene::Scene;
use vkshade::shading::ShadingMethod;

use super::{
    RunReport, SCHEMA, Written, check_validation, json_failure, note, open_device, out_json,
};

/// The most frames --frames and --warmup take per configuration: a thousand 1024² frames of the
/// full plan's 63 configurations are already hours on lavapipe.
const MAX_FRAMES: u32 = 1000;

/// The largest strip.png --merge copies (shard 0's strip of a full study is under 1 MiB).
const STRIP_LIMIT: vkshade::files::Limit = vkshade::files::Limit {
    bytes: 256 << 20,
    what: "image strips",
};

/// The example scene, built in: `vkshade study` works from any folder.
const EXAMPLE_SPHERE: &str = include_str!("../../scenes/sphere.toml");

#[derive(clap::Args)]
pub struct StudyArgs {
    /// The scene: one sphere object (`mesh = { sphere = ... }`, uniform scale), whose segments,
    /// image size, background and MSAA the study sets. Default: the example scenes/sphere.toml
    /// (built in).
    #[arg(long, value_name = "FILE")]
    scene: Option<PathBuf>,
    /// The folder to write study.csv, study.md, accuracy_vs_time.png and strip.png into
    /// (created if missing).
    #[arg(
        short,
        long,
        visible_alias = "out",
        value_name = "DIR",
        default_value = "study"
    )]
    output: PathBuf,
    /// Shading methods, comma-separated. Default: flat,gouraud,phong.
    #[arg(long, value_enum, value_delimiter = ',', value_name = "LIST")]
    shading: Vec<ShadingMethod>,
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
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_FRAMES as i64))]
    frames: Option<u32>,
    /// Frames drawn first and not timed (lavapipe compiles shaders at the first draw).
    /// Default: 3 (--quick: 2).
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=MAX_FRAMES as i64))]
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
    /// Print the files written (with their sizes), the configurations, the time and the device
    /// as JSON on stdout instead of the summary (on failure: `"ok": false` and the error).
    #[arg(long)]
    json: bool,
    /// Measure only shard I of N of the configurations (configuration k, sizes × segments ×
    /// methods, goes to shard k mod N; shard 0 also makes the image strip): I/N, env/N or env;
    /// merge the shards' folders with --merge (docs/cluster.md).
    #[arg(long, value_name = "I/N", value_parser = super::parse_shard)]
    shard: Option<vkshade::shard::Shard>,
    /// Merge the study.csv of these shards' folders into one study in -o (its CSV, report and
    /// chart; the strip is copied from shard 0's folder) instead of measuring.
    #[arg(long, value_name = "DIR", num_args = 1.., conflicts_with = "shard")]
    merge: Vec<PathBuf>,
}

/// `--merge`: the shards' rows as one study.
fn merge(args: &StudyArgs) -> anyhow::Result<()> {
    use vkshade::files::{read, read_to_string};
    use vkshade::study::{PART_LIMIT, PLAN_FILE, Part};
    let started = std::time::Instant::now();
    let mut parts = Vec::new();
    let mut strip = None;
    for dir in &args.merge {
        let text = |name: &str| -> anyhow::Result<String> {
            let path = dir.join(name);
            read_to_string(&path, PART_LIMIT)
                .map_err(|e| anyhow::anyhow!("{}: {e}", vkshade::escape::path(&path)))
        };
        parts.push(Part {
            name: dir.display().to_string(),
            plan: text(PLAN_FILE)?,
            csv: text("study.csv")?,
        });
        if dir.join("strip.png").is_file() {
            strip.get_or_insert_with(|| dir.join("strip.png"));
        }
    }
    // The scene the parts name, unless --scene names it.
    let scene_name = args
        .scene
        .as_ref()
        .map_or(String::new(), |p| p.display().to_string());
    let device = format!(
        "the devices of {} shards (each shard's study.md names its own)",
        parts.len()
    );
    let merged = vkshade::study::merge(&parts, &scene_name, &device)
        .map_err(|e| anyhow::anyhow!("--merge: {e}"))?;
    let strip = match strip {
        Some(path) => Some((
            read(&path, STRIP_LIMIT)
                .map_err(|e| anyhow::anyhow!("{}: {e}", vkshade::escape::path(&path)))?,
            path,
        )),
        None => None,
    };
    std::fs::create_dir_all(&args.output)
        .with_context(|| format!("{}: cannot create the folder", args.output.display()))?;
    let mut written = vkshade::study::write_outputs(&merged, &args.output)?;
    if let Some((bytes, strip)) = strip {
        let to = args.output.join("strip.png");
        if std::fs::canonicalize(&strip).ok() != std::fs::canonicalize(&to).ok() {
            vkshade::image::write_file(&to, &bytes)?;
        }
        written.push(to);
    }
    if args.json {
        return out_json(&RunReport {
            schema: SCHEMA,
            ok: true,
            device,
            written: written.iter().map(|p| Written::file(p)).collect(),
            seconds: started.elapsed().as_secs_f64(),
            warnings: Vec::new(),
            details: serde_json::json!({ "configurations": merged.rows.len(), "merged": args.merge.len() }),
        });
    }
    if !args.quiet {
        note(&format!("merged {} configurations", merged.rows.len()));
        for path in written {
            note(&format!("wrote {}", path.display()));
        }
    }
    Ok(())
}

pub fn study(args: StudyArgs) -> anyhow::Result<()> {
    json_failure(args.json, run_study(&args))
}

fn run_study(args: &StudyArgs) -> anyhow::Result<()> {
    use std::io::IsTerminal as _;
    use vkshade::study::{self, StudyPlan};
    if !args.merge.is_empty() {
        return merge(args);
    }
    let started = std::time::Instant::now();

    let (scene, scene_name) = match &args.scene {
        Some(path) => (Scene::load(path)?, path.display().to_string()),
        None => (
            Scene::from_toml(EXAMPLE_SPHERE, "scenes/sphere.toml")?,
            "scenes/sphere.toml".to_string(),
        ),
    };
    // Refuse a scene without an analytic image before opening Vulkan.
    vkshade::study::analytic::AnalyticSphere::from_scene(&scene)
        .with_context(|| scene_name.clone())?;
    let mut plan = if args.quick {
        StudyPlan::quick()
    } else {
        StudyPlan::full()
    };
    if !args.shading.is_empty() {
        plan.methods = args.shading.clone();
        plan.methods.dedup();
    }
    if !args.segments.is_empty() {
        plan.segments = args.segments.clone();
    }
    if !args.sizes.is_empty() {
        plan.sizes = args.sizes.clone();
    }
    plan.frames = args.frames.unwrap_or(plan.frames);
    plan.shard = args.shard.unwrap_or(vkshade::shard::Shard::ALL);
    plan.warmup = args.warmup.unwrap_or(plan.warmup);
    if args.output.exists() && !args.output.is_dir() {
        bail!("{}: not a folder", args.output.display());
    }
    std::fs::create_dir_all(&args.output)
        .with_context(|| format!("{}: cannot create the folder", args.output.display()))?;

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
    let written = study::write_outputs(&result, &args.output)?;
    if args.json {
        let details = serde_json::json!({
            "configurations": result.rows.len(),
            "measured_seconds": result.total.as_secs_f64(),
        });
        let written = written.iter().map(|p| Written::file(p)).collect();
        let warnings = scene.warnings.clone();
        return out_json(&RunReport::new(
            &device, written, started, warnings, details,
        ));
    }
    if !args.quiet {
        note(&format!(
            "{} configurations in {:.1} s on {}",
            result.rows.len(),
            result.total.as_secs_f64(),
            device.info.name
        ));
        for path in written {
            note(&format!("wrote {}", path.display()));
        }
    }
    Ok(())
}
