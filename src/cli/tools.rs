//! The tools for CI users and teachers: `vkshade diff`, `check`, `gallery` and `info`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context as _, bail};

use vkshade::gpu::{DeviceInfo, Instance, InstanceOptions, list_devices};
use vkshade::image::compare::{Comparison, Tolerance, Units};
use vkshade::image::write_png;
use vkshade::render::{RenderOptions, Renderer, TargetFormat};

use super::{
    SCHEMA, check_validation, note, open_device, out, out_json, print_warnings, progress_bar, warn,
};

// ---- `vkshade diff` ---------------------------------------------------------------------

pub const DIFF_HELP: &str = "\
How images are judged (src/image/compare/, README \"Comparing images\"):
  Each pixel's difference is its largest channel difference (R, G, B and A). A pixel is over when
  that exceeds the threshold. The expected image's edges are the pixels within two pixels of a jump
  of more than the threshold between neighbours (a kink filter: how far a pixel departs from the
  line through its two neighbours, in four directions, over half the threshold; smooth shading of
  any slope is no edge): only there can a coverage flip (a sample on the other side of an edge)
  move a pixel by more than the threshold.
  - Over pixels on an edge whose value the expected image holds within one pixel (a flip, or a
    multisampled blend) are edge differences: at most --max-edge-share of the edge pixels
    (default 5 %: sub-pixel moves flip 0.8-4.9 % of them, a silhouette shifted by one pixel
    14-44 %).
  - Every other over pixel is a defect: at most --max-over of all pixels (default 0.1 %), and no
    8-connected blob of more than --max-blob pixels (default 8: a 9-pixel blob or a 12-pixel line
    fails anywhere).
  - Below the threshold, the mean signed difference of a channel over the non-edge pixels of any
    8 x 8 window is the drift: at most --max-drift, so one step of rounding everywhere passes and
    the two-step shift of a wrong colour fails.
  - The mean |diff| off the edges at most --max-mean; optionally --max-rmse, --min-ssim, and FLIP's
    mean and 95th percentile (--max-flip-mean, --max-flip-p95; 8-bit images). FLIP is computed
    only when one of those or --flip asks for it.
  - NaN or infinite values, different sizes: never a match.
Defaults for 8-bit images (units of the encoded value): threshold 2.5/255, drift and mean
1.5/255. For float images (OpenEXR, Radiance HDR, float TIFF; linear units): threshold 0.01,
drift and mean 1e-3. An 8-bit image against a float one compares the float one sRGB-encoded.

Formats: PNG (every bit depth and colour type), JPEG, TIFF, WebP, Radiance HDR, OpenEXR, told
apart by content; regular files only (a FIFO or a device is refused); at most 268 M pixels
(16384 x 16384; for OpenEXR, every layer's data window too), and only as much as the host's
available memory allows (the smaller of MemAvailable and the cgroup's limit), both checked in
the headers before either image is decoded. A JPEG cut short is unreadable.
--heatmap writes a regular file atomically, or into a device or FIFO (/dev/null, /dev/stdout).

Exit codes:
  0  the images match (within the tolerance)
  1  they do not
  2  they could not be compared (unreadable file, not an image, different sizes) or a usage error";

#[derive(clap::Args)]
pub struct DiffArgs {
    /// The expected image (PNG, JPEG, TIFF, WebP, HDR or EXR).
    expected: PathBuf,
    /// The actual image.
    actual: PathBuf,
    /// A pixel is over when its largest channel difference exceeds this, and the expected image's
    /// edges are its jumps of more than this (default: 2.5/255 for 8-bit images, 0.01 for float).
    #[arg(long, value_name = "T")]
    threshold: Option<f64>,
    /// At most this share of all pixels may be over the threshold off the edges (default 0.001).
    #[arg(long, value_name = "FRACTION")]
    max_over: Option<f64>,
    /// No 8-connected blob of differing pixels off the edges may be larger (default 8).
    #[arg(long, value_name = "PIXELS")]
    max_blob: Option<usize>,
    /// At most this share of the edge pixels may be over the threshold (default 0.05).
    #[arg(long, value_name = "FRACTION")]
    max_edge_share: Option<f64>,
    /// The largest mean signed difference of a channel over an 8 x 8 window off the edges
    /// (default: 1.5/255 for 8-bit images, 1e-3 for float).
    #[arg(long, value_name = "D")]
    max_drift: Option<f64>,
    /// The mean channel difference off the edges may be at most this (default: 1.5/255 for 8-bit
    /// images, 1e-3 for float).
    #[arg(long, value_name = "M")]
    max_mean: Option<f64>,
    /// Also fail when the RMSE over all pixels is above this.
    #[arg(long, value_name = "R")]
    max_rmse: Option<f64>,
    /// Also fail when the SSIM of the luminances is below this (1 = identical).
    #[arg(long, value_name = "S")]
    min_ssim: Option<f64>,
    /// Also fail when FLIP's mean is above this (0 = identical, 1 = white against black; 8-bit
    /// images).
    #[arg(long, value_name = "F")]
    max_flip_mean: Option<f64>,
    /// Also fail when FLIP's 95th percentile is above this (8-bit images).
    #[arg(long, value_name = "F")]
    max_flip_p95: Option<f64>,
    /// Write expected | actual | difference side by side (difference in the magma colour map,
    /// black = equal, pale yellow = 10 x the threshold; failing blobs framed in cyan, NaN green).
    #[arg(long, value_name = "FILE.png")]
    heatmap: Option<PathBuf>,
    /// Also compute FLIP's figures (its mean and percentiles; 8-bit images) without a limit on
    /// them. A limit (--max-flip-mean, --max-flip-p95) computes them too; otherwise FLIP is not
    /// computed.
    #[arg(long)]
    flip: bool,
    /// Print the figures as JSON.
    #[arg(long)]
    json: bool,
    /// Print nothing but errors (no verdict line; the exit code tells the verdict). With --json,
    /// the JSON is still printed.
    #[arg(short, long)]
    quiet: bool,
}

impl DiffArgs {
    /// The defaults for `units`, with the limits the flags give.
    fn tolerance(&self, units: Units) -> anyhow::Result<Tolerance> {
        let base = Tolerance::for_units(units);
        let tolerance = Tolerance {
            threshold: self.threshold.unwrap_or(base.threshold),
            max_over_fraction: self.max_over.unwrap_or(base.max_over_fraction),
            max_blob: self.max_blob.unwrap_or(base.max_blob),
            max_edge_fraction: self.max_edge_share.unwrap_or(base.max_edge_fraction),
            max_drift: self.max_drift.unwrap_or(base.max_drift),
            max_mean_abs: self.max_mean.unwrap_or(base.max_mean_abs),
            max_rmse: self.max_rmse,
            min_ssim: self.min_ssim,
            max_flip_mean: self.max_flip_mean,
            max_flip_p95: self.max_flip_p95,
        };
        let flag = |name: &str| match name {
            "threshold" => "--threshold",
            "max_over_fraction" => "--max-over",
            "max_edge_fraction" => "--max-edge-share",
            "max_drift" => "--max-drift",
            "max_mean_abs" => "--max-mean",
            "max_rmse" => "--max-rmse",
            "min_ssim" => "--min-ssim",
            "max_flip_mean" => "--max-flip-mean",
            _ => "--max-flip-p95",
        };
        match tolerance.invalid() {
            Some((
                name @ ("max_over_fraction" | "max_edge_fraction" | "min_ssim" | "max_flip_mean"
                | "max_flip_p95"),
                value,
            )) => bail!("{} must be a number from 0 to 1, not {value}", flag(name)),
            Some((name, value)) => bail!("{} must be a finite number ≥ 0, not {value}", flag(name)),
            None => Ok(tolerance),
        }
    }
}

/// What `vkshade diff --json` prints.
#[derive(serde::Serialize)]
struct DiffReport<'a> {
    /// The version of this layout: 2 since the edge-aware comparison.
    schema: u32,
    verdict: &'static str,
    expected: String,
    actual: String,
    expected_format: &'static str,
    actual_format: &'static str,
    heatmap: Option<String>,
    #[serde(flatten)]
    comparison: &'a Comparison,
}

const DIFF_SCHEMA: u32 = 2;

pub fn diff(args: DiffArgs) -> ExitCode {
    match diff_images(&args) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(error) => {
            let message: Vec<String> = error.chain().map(|e| e.to_string()).collect();
            let message = message.join(": ");
            if args.json {
                out(&serde_json::json!({ "schema": DIFF_SCHEMA, "verdict": "error", "error": message })
                    .to_string());
            }
            note(&format!("error: {message}"));
            ExitCode::from(2)
        }
    }
}

/// An error when `output` is the same file as one of `inputs` (it would be overwritten).
fn refuse_overwriting_inputs(output: &Path, inputs: &[&Path]) -> anyhow::Result<()> {
    let Ok(written) = std::fs::canonicalize(output) else {
        return Ok(()); // Not there yet: it cannot be an input.
    };
    for input in inputs {
        if std::fs::canonicalize(input).is_ok_and(|read| read == written) {
            bail!(
                "{}: the output would overwrite the input {}",
                output.display(),
                input.display()
            );
        }
    }
    Ok(())
}

/// The two images of a diff, in the form they are compared in: both 8-bit when both files are,
/// else both float (an 8-bit image against a float one: the float one sRGB-encoded).
enum Pair {
    Srgb8(vkshade::image::Srgb8Image, vkshade::image::Srgb8Image),
    Float(vkshade::image::FloatImage, vkshade::image::FloatImage),
}

/// Whether the images match; an error when they cannot be compared.
fn diff_images(args: &DiffArgs) -> anyhow::Result<bool> {
    use vkshade::image::{Decoded, ImageHeader, compare};
    if let Some(heatmap) = &args.heatmap {
        refuse_overwriting_inputs(heatmap, &[&args.expected, &args.actual])?;
    }
    // Limits are checked before reading, so that a bad flag is not hidden by a bad file.
    args.tolerance(Units::SrgbEncoded)?;
    // Both headers first: the sizes, and the memory the whole comparison needs, are checked
    // before either image is decoded.
    let expected = ImageHeader::open(&args.expected)?;
    let actual = ImageHeader::open(&args.actual)?;
    if (expected.width, expected.height) != (actual.width, actual.height) {
        bail!(compare::SizeMismatch(
            expected.width,
            expected.height,
            actual.width,
            actual.height
        ));
    }
    let pixels = u64::from(expected.width) * u64::from(expected.height);
    let eight_bit = expected.is_eight_bit() && actual.is_eight_bit();
    let asks_flip = args.flip || args.max_flip_mean.is_some() || args.max_flip_p95.is_some();
    let (w, h) = (expected.width, expected.height);
    let comparing = if eight_bit {
        compare::bytes_needed::<u8>(w, h)
    } else {
        // An 8-bit image compared with a float one gets a float copy.
        compare::bytes_needed::<f32>(w, h) + 16 * pixels
    } + if asks_flip {
        pixels * compare::FLIP_BYTES_PER_PIXEL
    } else {
        0
    };
    // The triptych (three panels, RGBA), its difference panel and the PNG encoder's RGB copy.
    let drawing = if args.heatmap.is_some() {
        pixels * (3 * 4 + 4 + 3 * 3)
    } else {
        0
    };
    let needed = expected.decode_bytes() + actual.decode_bytes() + comparing + drawing;
    if let Some(available) = vkshade::host::available_memory().filter(|&a| needed > a) {
        bail!(
            "comparing {}x{} images needs about {} MiB (decoding both and comparing), and the host \
             has {} MiB available",
            expected.width,
            expected.height,
            vkshade::host::mib(needed),
            vkshade::host::mib(available)
        );
    }
    let (expected_format, actual_format) = (expected.format(), actual.format());
    let (expected, actual) = rayon::join(|| expected.decode(), || actual.decode());
    let (expected, actual) = (expected?, actual?);
    let float = |d: Decoded, units: Units, other: Units| match (d, units, other) {
        (Decoded::Float(i), Units::Linear, Units::SrgbEncoded) => i.srgb_encoded(),
        (d, _, _) => d.into_float(),
    };
    let (units, pair) = match (expected.pixels, actual.pixels) {
        (Decoded::Srgb8(e), Decoded::Srgb8(a)) => (Units::SrgbEncoded, Pair::Srgb8(e, a)),
        (e, a) => {
            let units = if expected.units == actual.units {
                expected.units
            } else {
                Units::SrgbEncoded
            };
            (
                units,
                Pair::Float(
                    float(e, expected.units, actual.units),
                    float(a, actual.units, expected.units),
                ),
            )
        }
    };
    let tolerance = args.tolerance(units)?;
    let scale = if tolerance.threshold > 0.0 {
        10.0 * tolerance.threshold
    } else {
        0.1
    };
    /// Compares, adds FLIP's figures when asked, and draws the heatmap.
    fn judge<I: compare::CompareImage>(
        e: &I,
        a: &I,
        units: Units,
        tolerance: &Tolerance,
        flip: bool,
        heatmap: Option<(&Path, f64)>,
    ) -> anyhow::Result<Comparison> {
        let mut comparison = compare::compare(e, a, units, tolerance)?;
        if flip {
            comparison = comparison.with_flip(e, a)?;
        }
        if let Some((path, scale)) = heatmap {
            let picture = compare::triptych(e, a, &comparison, scale)?;
            write_png(path, &picture, &[])?;
        }
        Ok(comparison)
    }
    let heatmap = args.heatmap.as_deref().map(|p| (p, scale));
    let comparison = match &pair {
        Pair::Srgb8(e, a) => judge(e, a, units, &tolerance, args.flip, heatmap)?,
        Pair::Float(e, a) => judge(e, a, units, &tolerance, args.flip, heatmap)?,
    };
    if args.json {
        let report = DiffReport {
            schema: DIFF_SCHEMA,
            verdict: if comparison.passed() {
                "match"
            } else {
                "mismatch"
            },
            expected: args.expected.display().to_string(),
            actual: args.actual.display().to_string(),
            expected_format,
            actual_format,
            heatmap: args.heatmap.as_ref().map(|p| p.display().to_string()),
            comparison: &comparison,
        };
        out_json(&report)?;
    } else if !args.quiet {
        out(&comparison.verdict());
    }
    Ok(comparison.passed())
}

// ---- `vkshade check` --------------------------------------------------------------------

#[derive(clap::Args)]
pub struct CheckArgs {
    /// The scene file (TOML), or `-` to read it from stdin (its mesh paths then relative to the
    /// current folder).
    scene: PathBuf,
    /// Print the result as JSON (also on failure, on stdout; the exit code is the same).
    #[arg(long)]
    json: bool,
    /// Print nothing but errors (no warnings, no verdict line).
    #[arg(short, long)]
    quiet: bool,
}

/// What `vkshade check --json` prints.
#[derive(serde::Serialize)]
struct CheckReport<'a> {
    schema: u32,
    ok: bool,
    scene: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    objects: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    lights: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    warnings: Option<&'a [String]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<String>,
}

/// `Scene::load` reads and validates everything (mesh files included) without a device; the
/// render's plan is made and checked by the function `render` calls (`vkshade::tiles::plan`: one
/// frame, or tiles streamed into a PNG; the host memory either needs), for `render -o x.png`.
pub fn check(args: CheckArgs) -> anyhow::Result<()> {
    let label = super::scene_label(&args.scene);
    let result = super::load_scene(&args.scene).and_then(|scene| {
        let options = RenderOptions::new(TargetFormat::Srgb8);
        vkshade::tiles::plan(None, &scene, options, None, true).with_context(|| label.clone())?;
        Ok(scene)
    });
    if args.json {
        let scene = label.clone();
        let report = match &result {
            Ok(s) => CheckReport {
                schema: SCHEMA,
                ok: true,
                scene,
                objects: Some(s.objects.len()),
                lights: Some(s.lights.len()),
                warnings: Some(&s.warnings),
                error: None,
            },
            Err(e) => CheckReport {
                schema: SCHEMA,
                ok: false,
                scene,
                objects: None,
                lights: None,
                warnings: None,
                error: Some(super::one_line(e)),
            },
        };
        out_json(&report)?;
    }
    let scene = result?;
    if !args.json && !args.quiet {
        let warnings = match scene.warnings.len() {
            0 => "no warnings".to_string(),
            n => format!("{n} warning(s)"),
        };
        out(&format!(
            "ok: {} object(s), {} light(s), {warnings}",
            scene.objects.len(),
            scene.lights.len()
        ));
        print_warnings(&scene);
    }
    Ok(())
}

// ---- `vkshade gallery` -------------------------------------------------------------------

#[derive(clap::Args)]
pub struct GalleryArgs {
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
    /// Print every file written (with its size), the time, the warnings and the device as JSON
    /// on stdout instead of the summary line (on failure: `"ok": false` and the error).
    #[arg(long)]
    json: bool,
    #[arg(long, value_name = "I/N", value_parser = super::parse_shard, help = super::SHARD_HELP)]
    shard: Option<vkshade::shard::Shard>,
}

/// Every figure of `vkshade::gallery::FIGURES` rendered, and every one of
/// `vkshade::figures::DRAWN` drawn (`vkshade::gallery::render`).
pub fn gallery(args: GalleryArgs) -> anyhow::Result<()> {
    super::json_failure(args.json, render_gallery(&args))
}

fn render_gallery(args: &GalleryArgs) -> anyhow::Result<()> {
    use vkshade::gallery::FIGURES;
    let started = std::time::Instant::now();
    let first = args.root.join(FIGURES[0].scene);
    if !first.is_file() {
        bail!(
            "{}: not a vkshade checkout (no {}); run from one or pass --root",
            args.root.display(),
            FIGURES[0].scene
        );
    }
    std::fs::create_dir_all(&args.output)
        .with_context(|| format!("{}: cannot create the folder", args.output.display()))?;
    let device = open_device(args.device.as_deref())?;
    let mut renderer = Renderer::new(&device)?;
    let shard = args.shard.unwrap_or(vkshade::shard::Shard::ALL);
    let bar = progress_bar(0, "pictures", args.quiet);
    let stats = vkshade::gallery::render(
        &mut renderer,
        &args.root,
        &args.output,
        shard,
        |done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64)
        },
    )?;
    bar.finish_and_clear();
    check_validation(&device)?;
    if args.json {
        let written = stats
            .written
            .iter()
            .map(|p| super::Written::file(p))
            .collect();
        let details = serde_json::json!({ "rendered": stats.rendered, "drawn": stats.drawn });
        let report =
            super::RunReport::new(&device, written, started, stats.warnings.clone(), details);
        return out_json(&report);
    }
    if !args.quiet {
        for warning in &stats.warnings {
            warn(warning);
        }
        note(&format!(
            "wrote {} picture(s) and {} drawn figure(s) to {} in {:.2} s on {}",
            stats.rendered,
            stats.drawn,
            args.output.display(),
            stats.elapsed.as_secs_f64(),
            device.info.name
        ));
    }
    Ok(())
}

// ---- `vkshade info` ----------------------------------------------------------------------

#[derive(clap::Args)]
pub struct InfoArgs {
    /// Pick the device whose name contains this (case-insensitive).
    #[arg(long, value_name = "NAME")]
    device: Option<String>,
    /// Print the devices and limits as JSON.
    #[arg(long)]
    json: bool,
    /// Print nothing but errors (the exit code says whether a device can be used).
    #[arg(short, long)]
    quiet: bool,
}

/// What `vkshade info --json` prints.
#[derive(serde::Serialize)]
struct InfoReport<'a> {
    schema: u32,
    devices: &'a [DeviceInfo],
    /// The index of the device vkshade uses.
    used: usize,
    validation: bool,
}

pub fn info(args: InfoArgs) -> anyhow::Result<()> {
    let instance = Instance::new(&InstanceOptions::from_env())?;
    if let Some(warning) = &instance.warning {
        warn(warning);
    }
    let (devices, chosen) = list_devices(&instance, args.device.as_deref())?;
    if args.json {
        return out_json(&InfoReport {
            schema: SCHEMA,
            devices: &devices,
            used: chosen,
            validation: instance.validating(),
        });
    }
    if args.quiet {
        return Ok(());
    }
    out("Vulkan devices:");
    for (i, d) in devices.iter().enumerate() {
        let mark = if i == chosen { "  <- used" } else { "" };
        out(&format!(
            "  [{i}] {} ({}, Vulkan {}, driver: {}){mark}",
            d.name, d.kind, d.api_version, d.driver
        ));
        if let Some(why) = &d.unsuitable {
            out(&format!("      not usable: {why}"));
        }
    }
    let d = &devices[chosen];
    let l = &d.limits;
    let counts = |c: &[u32]| c.iter().map(u32::to_string).collect::<Vec<_>>().join(", ");
    out(&format!("Used: {}", d.name));
    out("Key limits:");
    for (name, value) in [
        ("maxImageDimension2D", l.max_image_dimension_2d.to_string()),
        (
            "maxPushConstantsSize",
            format!("{} bytes", l.max_push_constants_size),
        ),
        (
            "maxUniformBufferRange",
            format!("{} bytes", l.max_uniform_buffer_range),
        ),
        (
            "maxBoundDescriptorSets",
            l.max_bound_descriptor_sets.to_string(),
        ),
        (
            "maxVertexInputAttributes",
            l.max_vertex_input_attributes.to_string(),
        ),
        (
            "maxFragmentOutputAttachments",
            l.max_fragment_output_attachments.to_string(),
        ),
        (
            "framebufferColorSampleCounts",
            counts(&l.color_sample_counts),
        ),
        (
            "framebufferDepthSampleCounts",
            counts(&l.depth_sample_counts),
        ),
        (
            "timestamps",
            format!(
                "{} (period {} ns)",
                if l.timestamps { "yes" } else { "no" },
                l.timestamp_period_ns
            ),
        ),
    ] {
        out(&format!("  {name:<29} {value}"));
    }
    out(&format!(
        "Validation layer: {}",
        if instance.gpu_assisted() {
            "on, GPU-assisted"
        } else if instance.validating() {
            "on"
        } else {
            "off (set VKSHADE_VALIDATION=1 to enable)"
        }
    ));
    Ok(())
}
