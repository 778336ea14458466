//! `vkshade bench`: the benchmark suites' tables, or their reports as JSON.

use std::path::PathBuf;

use vkshade::bench::{self, BenchSettings, FrameMode, FrameRow};
use vkshade::gpu::Device;
use vkshade::render::Renderer;

use super::{check_validation, open_device, out, out_json, progress_bar, usage_error};

#[derive(clap::Args)]
pub struct BenchArgs {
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
    /// Print the results as JSON (one report per suite; `all`: a list of them).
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
    /// No progress bar.
    #[arg(short, long)]
    quiet: bool,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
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

impl BenchSuite {
    fn name(self) -> &'static str {
        match self {
            BenchSuite::Variants => "variants",
            BenchSuite::Frames => "frames",
            BenchSuite::Startup => "startup",
            BenchSuite::Loading => "loading",
            BenchSuite::Batch => "batch",
            BenchSuite::All => "all",
        }
    }
}

/// One suite's JSON report.
#[derive(serde::Serialize)]
struct Report<T: serde::Serialize> {
    schema: u32,
    suite: &'static str,
    device: String,
    settings: BenchSettings,
    /// The largest resident set of this process during the suite (`startup`: of the benchmark
    /// process, not the renders it starts), in MiB.
    peak_rss_mib: Option<u64>,
    rows: T,
}

pub fn bench(args: BenchArgs) -> anyhow::Result<()> {
    if !args.obj.is_empty() && !matches!(args.suite, BenchSuite::Loading | BenchSuite::All) {
        usage_error("bench", "--obj is for `bench loading` (or `bench all`)");
    }
    let device = open_device(args.device.as_deref())?;
    let mut renderer = Renderer::new(&device)?;
    let settings = BenchSettings {
        size: args.size,
        segments: args.segments,
        warmup: args.warmup,
        frames: args.frames,
    };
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
    let mut reports = Vec::new();
    for suite in suites {
        let report = run_suite(suite, &mut renderer, &settings, &device, &args)?;
        if args.json {
            reports.push(report);
        } else {
            out("");
        }
    }
    check_validation(&device)?;
    match (args.json, reports.len()) {
        (false, _) => Ok(()),
        (true, 1) => out_json(&reports[0]),
        (true, _) => out_json(&reports),
    }
}

/// Runs one suite and prints its table (without `--json`); returns its report.
fn run_suite(
    suite: BenchSuite,
    renderer: &mut Renderer,
    settings: &BenchSettings,
    device: &Device,
    args: &BenchArgs,
) -> anyhow::Result<serde_json::Value> {
    vkshade::host::reset_peak_memory();
    let report = |rows: serde_json::Value| {
        let peak = vkshade::host::peak_memory().map(vkshade::host::mib);
        if !args.json
            && let Some(mib) = peak
        {
            out(&format!(
                "\nPeak RSS during the `{}` suite: {mib} MiB",
                suite.name()
            ));
        }
        serde_json::to_value(Report {
            schema: bench::SCHEMA,
            suite: suite.name(),
            device: device.description(),
            settings: *settings,
            peak_rss_mib: peak,
            rows,
        })
    };
    let table = !args.json;
    Ok(match suite {
        BenchSuite::All => unreachable!("`all` runs the others"),
        BenchSuite::Frames => {
            let lights: Vec<usize> = args.lights.iter().map(|&l| l as usize).collect();
            let bar = progress_bar(4 * lights.len(), "configurations", args.quiet || !table);
            let rows = bench::frames(renderer, settings, &[512, 1024], &lights, |done, _| {
                bar.set_position(done as u64)
            })?;
            bar.finish_and_clear();
            if table {
                print_frames(settings, device, &rows);
            }
            report(serde_json::to_value(&rows)?)?
        }
        BenchSuite::Startup => {
            let dir = tempfile::tempdir()?;
            let runs = settings.frames.clamp(3, 9) as usize;
            let startup = bench::startup(&std::env::current_exe()?, runs, dir.path())?;
            if table {
                out(&format!(
                    "Cold start: process start to a 512² PNG of scenes/sphere.toml, median of {runs} runs:\n\n\
                     | Mesa shader cache | ms |\n|---|---|\n\
                     | cold (a fresh cache folder each run) | {:.0} |\n| warm | {:.0} |",
                    startup.cold_ms, startup.warm_ms
                ));
            }
            report(serde_json::to_value(&startup)?)?
        }
        BenchSuite::Loading => {
            let (rows, what) = if args.obj.is_empty() {
                let dir = tempfile::tempdir()?;
                (bench::loading(dir.path(), 3)?, " (generated icospheres)")
            } else {
                let rows = args
                    .obj
                    .iter()
                    .map(|path| bench::load_timing(path, 3))
                    .collect::<Result<Vec<_>, _>>()?;
                (rows, "")
            };
            if table {
                out(&format!(
                    "Loading OBJ files{what} and computing averaged vertex normals, median of 3 runs:\n\n\
                     | mesh | triangles | file MiB | load ms | normals ms | total ms per 100k triangles |\n\
                     |---|---|---|---|---|---|"
                ));
                for row in &rows {
                    out(&format!(
                        "| {} | {} | {:.1} | {:.1} | {:.1} | {:.1} |",
                        row.mesh,
                        row.triangles,
                        row.bytes as f64 / (1 << 20) as f64,
                        row.load_ms,
                        row.normals_ms,
                        (row.load_ms + row.normals_ms) * 1e5 / row.triangles as f64
                    ));
                }
            }
            report(serde_json::to_value(&rows)?)?
        }
        BenchSuite::Batch => {
            let dir = tempfile::tempdir()?;
            let b = bench::batch(renderer, 60, 512, dir.path())?;
            if table {
                out(&format!(
                    "Batch: a {}-frame turntable of scenes/sphere.toml at {}² on {}:\n\n\
                     | | ms per frame | frames/s |\n|---|---|---|\n\
                     | render only (draw + readback) | {:.1} | {:.1} |\n\
                     | encode only (PNG fast, one thread) | {:.1} | {:.1} |\n\
                     | encode one frame with PNG default | {:.1} | |\n\
                     | batch (`vkshade turntable`, overlapped) | {:.1} | {:.1} |\n\n\
                     batch / (1 / (t_render + t_encode)) = {:.2}",
                    b.frames,
                    b.size,
                    device.description(),
                    b.render_ms_per_frame,
                    1e3 / b.render_ms_per_frame,
                    b.encode_ms_per_frame,
                    1e3 / b.encode_ms_per_frame,
                    b.encode_default_ms,
                    b.batch_ms_per_frame,
                    1e3 / b.batch_ms_per_frame,
                    b.overlap_ratio
                ));
            }
            report(serde_json::to_value(&b)?)?
        }
        BenchSuite::Variants => {
            let rows = bench::variants(renderer, settings)?;
            if table {
                out(&format!(
                    "Shader variants against the uber shader: {0}x{0}, Phong shading, 8-bit target, median of {1} \
                     frames after {2} warm-up frames, fence-waited wall time, on {3}\n\n\
                     | scene | triangles | specialized (ms) | all effects (ms) | ratio |\n|---|---|---|---|---|",
                    settings.size,
                    settings.frames,
                    settings.warmup,
                    device.description()
                ));
                for row in &rows {
                    out(&format!(
                        "| {} | {} | {:.1} | {:.1} | {:.2} |",
                        row.scene, row.triangles, row.specialized_ms, row.all_effects_ms, row.ratio
                    ));
                }
            }
            report(serde_json::to_value(&rows)?)?
        }
    })
}

/// The frame benchmark's tables: frame times by mode, then what the device's counters say.
fn print_frames(settings: &BenchSettings, device: &Device, rows: &[FrameRow]) {
    use FrameMode::{Flat, Floor, Gouraud, Phong, PhongForward, ToonOutline, ToonOutlineForward};
    out(&format!(
        "Frame times: 8-bit target, median of {} frames after {} warm-up frames, fence-waited wall time \
         (recording, drawing, copy to the readback buffer), on {}. Phong and toon lit once per pixel, \
         and (forward) in their draws' fragment stage.\n\n\
         | mesh | triangles | size | lights | unlit (floor) ms | flat ms | gouraud ms | phong ms | phong forward ms | toon + outline ms | toon + outline forward ms | flat / floor | gouraud / floor | phong / floor | forward | toon + outline / floor | forward |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        settings.frames,
        settings.warmup,
        device.description()
    ));
    let of = |chunk: &[FrameRow], mode: FrameMode| {
        chunk
            .iter()
            .find(|row| row.mode == mode)
            .map_or(f64::NAN, |row| row.ms)
    };
    for chunk in rows.chunks(FrameMode::ALL.len()) {
        let ms = |mode| of(chunk, mode);
        let floor = ms(Floor);
        let r = &chunk[0];
        out(&format!(
            "| {} | {} | {}² | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
            r.mesh,
            r.triangles,
            r.size,
            r.lights,
            floor,
            ms(Flat),
            ms(Gouraud),
            ms(Phong),
            ms(PhongForward),
            ms(ToonOutline),
            ms(ToonOutlineForward),
            ms(Flat) / floor,
            ms(Gouraud) / floor,
            ms(Phong) / floor,
            ms(PhongForward) / floor,
            ms(ToonOutline) / floor,
            ms(ToonOutlineForward) / floor,
        ));
    }
    out(
        "\nThe lighting's own cost (the frame minus the floor), per pixel against forward:\n\n\
         | mesh | size | lights | phong − floor ms | forward | ratio | toon + outline − floor ms | forward | ratio |\n\
         |---|---|---|---|---|---|---|---|---|",
    );
    for chunk in rows.chunks(FrameMode::ALL.len()) {
        let ms = |mode| of(chunk, mode) - of(chunk, Floor);
        let r = &chunk[0];
        out(&format!(
            "| {} | {}² | {} | {:.1} | {:.1} | {:.2} | {:.1} | {:.1} | {:.2} |",
            r.mesh,
            r.size,
            r.lights,
            ms(Phong),
            ms(PhongForward),
            ms(Phong) / ms(PhongForward),
            ms(ToonOutline),
            ms(ToonOutlineForward),
            ms(ToonOutline) / ms(ToonOutlineForward),
        ));
    }
    if rows.iter().all(|r| r.invocations.is_none()) {
        return; // the device has no pipeline statistics
    }
    out(
        "\nWhere the time goes (the device's pipeline statistics, one frame each; the light count \
         changes nothing here). Vertex shader runs against the mesh's vertices: how often the \
         rasterizer shades a shared vertex again (why Gouraud lights its vertices once each, in \
         a compute pass before the draw). Fragment shader runs against the covered \
         pixels: lanes spent per pixel (lavapipe shades pixel groups per triangle, so small \
         triangles waste lanes); per pixel, the surface draw's runs (which light nothing) and \
         the lighting pass's (one per pixel of the image) together.\n\n\
         | mesh | size | vertices | vertex shader runs | runs / vertex | vertex shader runs (flat) | covered pixels | fragment shader runs (phong forward) | runs / pixel | fragment shader runs (phong per pixel) | runs / pixel |\n\
         |---|---|---|---|---|---|---|---|---|---|---|",
    );
    let mut seen = std::collections::HashSet::new();
    for chunk in rows.chunks(FrameMode::ALL.len()) {
        let r = &chunk[0];
        if !seen.insert((r.mesh, r.size)) {
            continue;
        }
        let of = |mode: FrameMode| {
            chunk
                .iter()
                .find(|row| row.mode == mode)
                .and_then(|row| row.invocations)
        };
        let (Some(floor), Some(flat), Some(forward), Some(per_pixel)) =
            (of(Floor), of(Flat), of(PhongForward), of(Phong))
        else {
            continue;
        };
        let pixels = r.covered_pixels.max(1) as f64;
        out(&format!(
            "| {} | {}² | {} | {} | {:.2} | {} | {} | {} | {:.2} | {} | {:.2} |",
            r.mesh,
            r.size,
            r.vertices,
            floor.vertex_invocations,
            floor.vertex_invocations as f64 / r.vertices.max(1) as f64,
            flat.vertex_invocations,
            r.covered_pixels,
            forward.fragment_invocations,
            forward.fragment_invocations as f64 / pixels,
            per_pixel.fragment_invocations,
            per_pixel.fragment_invocations as f64 / pixels,
        ));
    }
}
