//! What a study writes: `study.csv`, `study.md`, the chart `accuracy_vs_time.png` and the image
//! strip `strip.png`. Text is drawn with the embedded DejaVu Sans (`assets/fonts/`), so no system
//! font is needed.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::FontStyle;

use super::{Row, Study, StudyError, StudyPlan};
use crate::image::{FloatImage, Srgb8Image, compare, srgb_encode, write_file, write_png};
use crate::shading::ShadingMethod;

/// DejaVu Sans 2.37 (Bitstream Vera licence: `assets/fonts/LICENSE-DejaVu.txt`).
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
pub(crate) const FONT_NAME: &str = "vkshade-sans";

/// Error heatmaps of the strip go from black (no error) through the magma colour map to pale yellow
/// at this linear error.
pub const HEATMAP_FULL_SCALE: f64 = 0.1;

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // A bad font would show as an error where text is drawn.
        let _ = plotters::style::register_font(FONT_NAME, FontStyle::Normal, FONT);
    });
}

/// Writes `study.csv`, `study.md`, `accuracy_vs_time.png`, [`PLAN_FILE`] and, when the study has
/// its strip, `strip.png` into `dir` (which must exist), each atomically; the paths written.
pub fn write_outputs(study: &Study, dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
    let csv_path = dir.join("study.csv");
    write_file(&csv_path, csv(study).as_bytes())?;
    let md_path = dir.join("study.md");
    write_file(&md_path, markdown(study).as_bytes())?;
    let chart_path = dir.join("accuracy_vs_time.png");
    let text = [
        ("Software", format!("vkshade {}", env!("CARGO_PKG_VERSION"))),
        ("Device", study.device.clone()),
        ("Scene", study.scene_name.clone()),
    ];
    write_png(
        &chart_path,
        &chart_png(study).map_err(|e| StudyError::Plot(chart_path.display().to_string(), e))?,
        &text,
    )?;
    let plan_path = dir.join(PLAN_FILE);
    write_file(&plan_path, plan_toml(study).as_bytes())?;
    let mut written = vec![csv_path, md_path, chart_path, plan_path];
    if !study.strip.is_empty() {
        let strip_path = dir.join("strip.png");
        write_png(
            &strip_path,
            &strip_png(study).map_err(|e| StudyError::Plot(strip_path.display().to_string(), e))?,
            &text,
        )?;
        written.push(strip_path);
    }
    Ok(written)
}

/// One line per configuration, every column filled (gpu_ms is empty where the device has no
/// timestamps).
pub fn csv(study: &Study) -> String {
    let mut out = String::from(
        "shading,segments,rings,triangles,size,frames,warmup,wall_ms,gpu_ms,\
         covered_reference,covered_render,compared,rmse,max_abs,visible_fraction,silhouette_pixels\n",
    );
    for r in &study.rows {
        let a = &r.accuracy;
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{:.4},{},{},{},{},{:.6e},{:.6e},{:.6},{}",
            r.method.name(),
            r.segments,
            r.rings,
            r.triangles,
            r.size,
            study.plan.frames,
            study.plan.warmup,
            r.wall_ms,
            r.gpu_ms.map_or(String::new(), |g| format!("{g:.4}")),
            a.covered_reference,
            a.covered_render,
            a.compared,
            a.rmse,
            a.max_abs,
            a.visible_fraction,
            a.silhouette
        );
    }
    out
}

/// The fastest configuration of `method` at `size` whose RMSE is at most `target`.
fn fastest_within(study: &Study, method: ShadingMethod, size: u32, target: f64) -> Option<&Row> {
    study
        .rows
        .iter()
        .filter(|r| r.method == method && r.size == size && r.accuracy.rmse <= target)
        .min_by(|a, b| a.wall_ms.total_cmp(&b.wall_ms))
}

/// RMSE targets of the "cheapest for a given error" table.
const TARGETS: [f64; 7] = [3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5];

/// The report a person reads: the settings, one table per image size, the ratios between the
/// methods at equal tessellation, and the cheapest configuration for each error target.
pub fn markdown(study: &Study) -> String {
    let plan = &study.plan;
    let gpu = study.rows.iter().any(|r| r.gpu_ms.is_some());
    let mut out = String::new();
    let _ = writeln!(out, "# Accuracy against time\n");
    let _ = writeln!(
        out,
        "Scene `{}`, on {}. Each time is the median of {} frames after {} warm-up frames, into an \
         8-bit sRGB target (as `vkshade render` draws a PNG), the frames of every configuration of one size interleaved. \
         *wall ms*: fence-waited wall time of one submission (recording, rasterization, the copy \
         into the readback buffer, the wait).{} Errors: a float render (MSAA off) against the \
         analytic sphere (exact ray–sphere hit per pixel centre, f64 lighting), over the pixels \
         both cover, in linear units; *visible*: pixels with a channel more than one 8-bit step \
         off after sRGB encoding; *silhouette*: pixels covered by one and not the other. \
         The study took {:.1} s; the analytic images took {}.\n",
        study.scene_name,
        study.device,
        plan.frames,
        plan.warmup,
        if gpu {
            " *GPU ms*: the same submission between timestamps at the start and the end of its \
             command buffer (no recording, submission or wait)."
        } else {
            ""
        },
        study.total.as_secs_f64(),
        study
            .reference_ms
            .iter()
            .map(|(s, ms)| format!("{ms:.0} ms at {s}²"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for note in &study.notes {
        let _ = writeln!(out, "**Note:** {note}.\n");
    }
    for &size in &plan.sizes {
        let _ = writeln!(out, "## {size} × {size}\n");
        let _ = writeln!(
            out,
            "| shading | S | triangles | wall ms | {}RMSE | max abs | visible | silhouette px |",
            if gpu { "GPU ms | " } else { "" }
        );
        let _ = writeln!(
            out,
            "|---|---:|---:|---:|{}---:|---:|---:|---:|",
            if gpu { "---:|" } else { "" }
        );
        for r in study.rows.iter().filter(|r| r.size == size) {
            let a = &r.accuracy;
            let gpu_cell = if gpu {
                format!(
                    "{} | ",
                    r.gpu_ms.map_or("—".to_string(), |g| format!("{g:.2}"))
                )
            } else {
                String::new()
            };
            let _ = writeln!(
                out,
                "| {} | {} | {} | {:.2} | {gpu_cell}{:.2e} | {:.2e} | {:.2} % | {} |",
                r.method.name(),
                r.segments,
                r.triangles,
                r.wall_ms,
                a.rmse,
                a.max_abs,
                100.0 * a.visible_fraction,
                a.silhouette
            );
        }
        let _ = writeln!(out);
    }
    let largest = plan.sizes.iter().copied().max().unwrap_or(0);
    let (g, p, f) = (
        ShadingMethod::Gouraud,
        ShadingMethod::Phong,
        ShadingMethod::Flat,
    );
    if [g, p].iter().all(|m| plan.methods.contains(m)) {
        let with_flat = plan.methods.contains(&f);
        let _ = writeln!(
            out,
            "## Ratios at equal tessellation, {largest} × {largest}\n"
        );
        let _ = writeln!(
            out,
            "| S | wall time gouraud / phong | RMSE phong / gouraud |{}",
            if with_flat {
                " wall time flat / phong | RMSE phong / flat |"
            } else {
                ""
            }
        );
        let _ = writeln!(
            out,
            "|---:|---:|---:|{}",
            if with_flat { "---:|---:|" } else { "" }
        );
        for &s in &plan.segments {
            let (Some(rg), Some(rp)) = (study.row(g, s, largest), study.row(p, s, largest)) else {
                continue;
            };
            let flat = match study.row(f, s, largest) {
                Some(rf) if with_flat => format!(
                    " {:.2} | {:.3} |",
                    rf.wall_ms / rp.wall_ms,
                    rp.accuracy.rmse / rf.accuracy.rmse
                ),
                _ => String::new(),
            };
            let _ = writeln!(
                out,
                "| {s} | {:.2} | {:.3} |{flat}",
                rg.wall_ms / rp.wall_ms,
                rp.accuracy.rmse / rg.accuracy.rmse
            );
        }
        let _ = writeln!(out);
    }
    let _ = writeln!(
        out,
        "## The fastest way to an error, {largest} × {largest}\n\n\
         For each RMSE target, each method's fastest configuration that reaches it (— : none \
         in this study).\n"
    );
    let header: Vec<&str> = plan.methods.iter().map(|m| m.name()).collect();
    let _ = writeln!(out, "| RMSE ≤ | {} | fastest |", header.join(" | "));
    let _ = writeln!(out, "|---:|{}---|", "---|".repeat(plan.methods.len()));
    for target in TARGETS {
        let best: Vec<Option<&Row>> = plan
            .methods
            .iter()
            .map(|&m| fastest_within(study, m, largest, target))
            .collect();
        let cells: Vec<String> = best
            .iter()
            .map(|r| {
                r.map_or("—".to_string(), |r| {
                    format!("S = {}, {:.2} ms", r.segments, r.wall_ms)
                })
            })
            .collect();
        let fastest = best
            .iter()
            .flatten()
            .min_by(|a, b| a.wall_ms.total_cmp(&b.wall_ms))
            .map_or("—", |r| r.method.name());
        let _ = writeln!(out, "| {target:.0e} | {} | {fastest} |", cells.join(" | "));
    }
    let _ = writeln!(out);
    if [g, p].iter().all(|m| plan.methods.contains(m)) {
        let _ = writeln!(
            out,
            "## Where Gouraud at a finer tessellation beats Phong at a coarser one, {largest} × {largest}\n\n\
             Pairs where Gouraud is both more accurate (lower RMSE) and no slower (wall time).\n"
        );
        let mut any = false;
        for rp in study
            .rows
            .iter()
            .filter(|r| r.method == p && r.size == largest)
        {
            let better: Vec<String> = study
                .rows
                .iter()
                .filter(|rg| {
                    rg.method == g
                        && rg.size == largest
                        && rg.segments > rp.segments
                        && rg.accuracy.rmse < rp.accuracy.rmse
                        && rg.wall_ms <= rp.wall_ms
                })
                .map(|rg| {
                    format!(
                        "gouraud S = {} ({:.2e}, {:.2} ms)",
                        rg.segments, rg.accuracy.rmse, rg.wall_ms
                    )
                })
                .collect();
            if !better.is_empty() {
                any = true;
                let _ = writeln!(
                    out,
                    "- phong S = {} ({:.2e}, {:.2} ms) is beaten by {}",
                    rp.segments,
                    rp.accuracy.rmse,
                    rp.wall_ms,
                    better.join(", ")
                );
            }
        }
        if !any {
            let _ = writeln!(out, "- none in this study");
        }
        let _ = writeln!(out);
    }
    out
}

fn method_color(method: ShadingMethod) -> RGBColor {
    match method {
        ShadingMethod::Flat => RGBColor(0x99, 0x99, 0x99),
        ShadingMethod::Gouraud => RGBColor(0xd9, 0x5f, 0x02),
        ShadingMethod::Phong => RGBColor(0x1b, 0x6a, 0xc9),
        ShadingMethod::VertexColors => RGBColor(0x75, 0x70, 0xb3),
        ShadingMethod::Toon => RGBColor(0x1b, 0x9e, 0x77),
        ShadingMethod::Unlit => RGBColor(0x33, 0x33, 0x33),
    }
}

fn rgb_to_image(width: u32, height: u32, rgb: &[u8]) -> Srgb8Image {
    Srgb8Image {
        width,
        height,
        pixels: rgb
            .chunks_exact(3)
            .map(|p| [p[0], p[1], p[2], 255])
            .collect(),
    }
}

/// RMSE against median wall time, log–log, at the largest size of the study: one line per
/// method, each point labelled with its segments.
pub fn chart_png(study: &Study) -> Result<Srgb8Image, String> {
    register_font();
    let (width, height) = (900u32, 600u32);
    let size = study.plan.sizes.iter().copied().max().unwrap_or(0);
    // A log–log chart shows positive, finite figures only (a study's own are; a row read from a
    // file is checked by [`from_csv`], and this holds for any other).
    let rows: Vec<&Row> = study
        .rows
        .iter()
        .filter(|r| r.size == size)
        .filter(|r| r.wall_ms > 0.0 && r.wall_ms.is_finite() && r.accuracy.rmse.is_finite())
        .collect();
    let rmse = |r: &Row| r.accuracy.rmse.max(1e-9);
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for r in &rows {
        x0 = x0.min(r.wall_ms);
        x1 = x1.max(r.wall_ms);
        y0 = y0.min(rmse(r));
        y1 = y1.max(rmse(r));
    }
    if rows.is_empty() {
        (x0, x1, y0, y1) = (1.0, 10.0, 1e-4, 1e-1);
    }
    // Margins in log space, so that labels fit.
    let (x0, x1, y0, y1) = (x0 / 1.25, x1 * 1.25, y0 / 1.6, y1 * 1.6);
    let x_axis = (x0..x1)
        .log_scale()
        .with_key_points(log_ticks(x0, x1, &[1.0, 2.0, 5.0]))
        .with_light_points(log_ticks(
            x0,
            x1,
            &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0],
        ));
    let y_axis = (y0..y1)
        .log_scale()
        .with_key_points(log_ticks(y0, y1, &[1.0]))
        .with_light_points(log_ticks(y0, y1, &[1.0, 2.0, 3.0, 5.0]));
    let mut buffer = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "Accuracy against time, {size} × {size}, {}",
                    short_device(&study.device)
                ),
                (FONT_NAME, 20),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x_axis, y_axis)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("median frame time, ms (fence-waited wall time)")
            .y_desc("RMSE against the analytic sphere (linear)")
            .label_style((FONT_NAME, 14))
            .axis_desc_style((FONT_NAME, 15))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .x_label_formatter(&|v| format!("{v}"))
            .draw()
            .map_err(|e| e.to_string())?;
        for &method in &study.plan.methods {
            let color = method_color(method);
            let points: Vec<&Row> = rows
                .iter()
                .copied()
                .filter(|r| r.method == method)
                .collect();
            chart
                .draw_series(LineSeries::new(
                    points.iter().map(|r| (r.wall_ms, rmse(r))),
                    color.stroke_width(2),
                ))
                .map_err(|e| e.to_string())?
                .label(method.name())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
                });
            let label_style = TextStyle::from((FONT_NAME, 13).into_font()).color(&color);
            chart
                .draw_series(points.iter().map(|r| {
                    EmptyElement::at((r.wall_ms, rmse(r)))
                        + Circle::new((0, 0), 4, color.filled())
                        + Text::new(format!("{}", r.segments), (6, -14), label_style.clone())
                }))
                .map_err(|e| e.to_string())?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font((FONT_NAME, 15))
            .draw()
            .map_err(|e| e.to_string())?;
        root.draw(&Text::new(
            "point labels: sphere segments S (rings S/2)",
            (80, height as i32 - 18),
            (FONT_NAME, 13).into_font(),
        ))
        .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(rgb_to_image(width, height, &buffer))
}

/// The values m·10^k (m in `mantissas`) within [lo, hi]: the ticks of a log axis.
fn log_ticks(lo: f64, hi: f64, mantissas: &[f64]) -> Vec<f64> {
    let mut ticks = Vec::new();
    // A log axis needs 0 < lo ≤ hi < ∞: anything else has no decades to walk (a zero would never
    // reach hi, an infinity never end).
    if !(lo > 0.0 && lo <= hi && hi.is_finite()) {
        return ticks;
    }
    let mut decade = 10f64.powf(lo.log10().floor());
    while decade <= hi && decade > 0.0 {
        for m in mantissas {
            let v = m * decade;
            if (lo..=hi).contains(&v) {
                // 2·10⁻³ and the like, as printed.
                ticks.push(format!("{v:.0e}").parse().unwrap_or(v));
            }
        }
        decade *= 10.0;
    }
    ticks
}

/// "llvmpipe (LLVM 15.0.7, 256 bits)" of a device description.
fn short_device(description: &str) -> &str {
    description.split(" (").next().unwrap_or(description)
}

/// A render for the eye: sRGB-encoded, black where the study's background is.
fn tile_of_render(image: &FloatImage) -> FloatImage {
    let bg = super::BACKGROUND.as_vec3().to_array();
    FloatImage {
        width: image.width,
        height: image.height,
        pixels: image
            .pixels
            .iter()
            .map(|p| {
                if p[..3] == bg[..] {
                    [0.0, 0.0, 0.0, 1.0]
                } else {
                    *p
                }
            })
            .collect(),
    }
}

/// Each method (rows) at the coarsest and the finest tessellation (columns), each beside its
/// error heatmap against the analytic sphere (black 0 → pale yellow ≥ [`HEATMAP_FULL_SCALE`]; where
/// coverage differs the whole pixel value is the error).
pub fn strip_png(study: &Study) -> Result<Srgb8Image, String> {
    register_font();
    let tile = study.strip.first().map_or(64, |t| t.render.width);
    let mut segments: Vec<u32> = study.strip.iter().map(|t| t.segments).collect();
    segments.sort_unstable();
    segments.dedup();
    let methods: Vec<ShadingMethod> = study
        .plan
        .methods
        .iter()
        .copied()
        .filter(|m| study.strip.iter().any(|t| t.method == *m))
        .collect();
    let (left, top, bottom, gap) = (90u32, 30u32, 30u32, 4u32);
    let columns = 2 * segments.len() as u32;
    let width = left + columns * (tile + gap);
    let height = top + methods.len() as u32 * (tile + gap) + bottom;
    let mut buffer = vec![255u8; (width * height * 3) as usize];
    let mut blit = |image: &Srgb8Image, x0: u32, y0: u32| {
        for y in 0..image.height.min(tile) {
            for x in 0..image.width.min(tile) {
                let p = image.at(x, y);
                let i = (((y0 + y) * width + x0 + x) * 3) as usize;
                buffer[i..i + 3].copy_from_slice(&p[..3]);
            }
        }
    };
    let encode = |image: &FloatImage| Srgb8Image {
        width: image.width,
        height: image.height,
        pixels: image
            .pixels
            .iter()
            .map(|p| {
                let c = |v: f32| (255.0 * srgb_encode(f64::from(v))).round() as u8;
                [c(p[0]), c(p[1]), c(p[2]), 255]
            })
            .collect(),
    };
    for (row, &method) in methods.iter().enumerate() {
        for (col, &s) in segments.iter().enumerate() {
            let Some(t) = study
                .strip
                .iter()
                .find(|t| t.method == method && t.segments == s)
            else {
                continue;
            };
            let render = tile_of_render(&t.render);
            let reference = t.reference.to_float(glam::DVec3::ZERO);
            let heat = compare::difference_map(&render, &reference, HEATMAP_FULL_SCALE)
                .map_err(|e| e.to_string())?;
            let y = top + row as u32 * (tile + gap);
            let x = left + 2 * col as u32 * (tile + gap);
            blit(&encode(&render), x, y);
            blit(&heat, x + tile + gap, y);
        }
    }
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
        let font = (FONT_NAME, 15).into_font();
        for (col, &s) in segments.iter().enumerate() {
            let x = (left + 2 * col as u32 * (tile + gap)) as i32;
            let step = (tile + gap) as i32;
            let draw = |text: String, x: i32| {
                root.draw(&Text::new(text, (x + 4, 8), font.clone()))
                    .map_err(|e| e.to_string())
            };
            draw(format!("S = {s}"), x)?;
            draw(format!("S = {s}: error"), x + step)?;
        }
        for (row, method) in methods.iter().enumerate() {
            let y = (top + row as u32 * (tile + gap) + tile / 2) as i32 - 8;
            root.draw(&Text::new(method.name(), (8, y), font.clone()))
                .map_err(|e| e.to_string())?;
        }
        root.draw(&Text::new(
            format!(
                "error: largest channel |render − analytic sphere|, black 0 → pale yellow ≥ {HEATMAP_FULL_SCALE} (linear, magma); {tile} × {tile}"
            ),
            (8, height as i32 - 22),
            (FONT_NAME, 13).into_font(),
        ))
        .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(rgb_to_image(width, height, &buffer))
}

/// The file beside `study.csv` that says what it measured: the plan (methods, segments, sizes,
/// frames, warm-up) and the shard, so that `study --merge` can tell a whole set of shards from
/// an incomplete or mixed one.
pub const PLAN_FILE: &str = "study-plan.toml";

/// The largest `study.csv` or [`PLAN_FILE`] `study --merge` reads (a full study's CSV is a few KiB).
pub const PART_LIMIT: crate::files::Limit = crate::files::Limit {
    bytes: 16 << 20,
    what: "study files",
};

/// What [`PLAN_FILE`] holds.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartPlan {
    /// This part's shard: configuration k (sizes × segments × methods) is shard k mod `shards`'s.
    pub shard: usize,
    pub shards: usize,
    pub frames: u32,
    pub warmup: u32,
    pub methods: Vec<String>,
    pub segments: Vec<u32>,
    pub sizes: Vec<u32>,
    /// The rows this part's study.csv holds.
    pub rows: usize,
    pub scene: String,
}

/// The [`PLAN_FILE`] of `study`.
pub fn plan_toml(study: &Study) -> String {
    let plan = &study.plan;
    let part = PartPlan {
        shard: plan.shard.index,
        shards: plan.shard.count,
        frames: plan.frames,
        warmup: plan.warmup,
        methods: plan.methods.iter().map(|m| m.name().to_string()).collect(),
        segments: plan.segments.clone(),
        sizes: plan.sizes.clone(),
        rows: study.rows.len(),
        scene: study.scene_name.clone(),
    };
    let body = toml::to_string(&part).unwrap_or_default();
    format!("# What study.csv beside this file measured (read by vkshade study --merge).\n{body}")
}

/// The rows of a `study.csv` (as [`csv`] writes it), and the frames and warm-up they were timed
/// with (every row must say the same). Every number is checked: whole numbers must fit their
/// column's type, times must be positive and finite, errors finite and not negative.
pub fn from_csv(text: &str) -> Result<(Vec<Row>, u32, u32), String> {
    let mut lines = text.lines();
    let header = lines.next().ok_or("an empty file")?;
    if !header.starts_with("shading,segments,rings,triangles,size,frames,warmup,wall_ms,gpu_ms,") {
        return Err("not a study.csv (its header differs)".into());
    }
    let mut settings: Option<(u32, u32)> = None;
    let mut rows = Vec::new();
    for (n, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let at = |what: &str| format!("line {}: {what}", n + 2);
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != 16 {
            return Err(at(&format!("{} columns, not 16", cells.len())));
        }
        let u32_at = |i: usize| -> Result<u32, String> {
            cells[i].parse().map_err(|_| {
                at(&format!(
                    "column {} ({}) is not a whole number from 0 to {}",
                    i + 1,
                    crate::escape::text(cells[i]),
                    u32::MAX
                ))
            })
        };
        let count_at = |i: usize| -> Result<usize, String> {
            cells[i].parse().map_err(|_| {
                at(&format!(
                    "column {} ({}) is not a whole number",
                    i + 1,
                    crate::escape::text(cells[i])
                ))
            })
        };
        // `positive`: a time (> 0); otherwise an error or a fraction (≥ 0).
        let float_at = |i: usize, positive: bool| -> Result<f64, String> {
            let v: f64 = cells[i].parse().map_err(|_| {
                at(&format!(
                    "column {} ({}) is not a number",
                    i + 1,
                    crate::escape::text(cells[i])
                ))
            })?;
            let fits = v.is_finite() && if positive { v > 0.0 } else { v >= 0.0 };
            if !fits {
                let want = if positive {
                    "a positive finite number"
                } else {
                    "a finite number, not negative"
                };
                return Err(at(&format!("column {} is {v}, not {want}", i + 1)));
            }
            Ok(v)
        };
        let method = ShadingMethod::from_name(cells[0]).ok_or_else(|| {
            at(&format!(
                "{} is not a shading method",
                crate::escape::text(cells[0])
            ))
        })?;
        let these = (u32_at(5)?, u32_at(6)?);
        match settings {
            Some(first) if first != these => {
                return Err(at(&format!(
                    "{} frames after {} warm-up, where the rows above say {} after {}",
                    these.0, these.1, first.0, first.1
                )));
            }
            _ => settings = Some(these),
        }
        let visible_fraction = float_at(14, false)?;
        if visible_fraction > 1.0 {
            return Err(at(&format!(
                "column 15 is {visible_fraction}, not a fraction from 0 to 1"
            )));
        }
        rows.push(Row {
            method,
            segments: u32_at(1)?,
            rings: u32_at(2)?,
            triangles: count_at(3)?,
            size: u32_at(4)?,
            wall_ms: float_at(7, true)?,
            gpu_ms: if cells[8].is_empty() {
                None
            } else {
                Some(float_at(8, true)?)
            },
            accuracy: crate::study::Accuracy {
                covered_reference: count_at(9)?,
                covered_render: count_at(10)?,
                compared: count_at(11)?,
                rmse: float_at(12, false)?,
                max_abs: float_at(13, false)?,
                visible_fraction,
                silhouette: count_at(15)?,
            },
        });
    }
    let (frames, warmup) = settings.unwrap_or((0, 0));
    Ok((rows, frames, warmup))
}

/// One shard's folder as `study --merge` reads it: its [`PLAN_FILE`] and its `study.csv`.
#[derive(Clone, Debug)]
pub struct Part {
    /// Where it came from, for messages.
    pub name: String,
    pub plan: String,
    pub csv: String,
}

/// The configurations of a plan in the run's order (sizes × segments × methods).
fn configurations(plan: &PartPlan, methods: &[ShadingMethod]) -> Vec<(ShadingMethod, u32, u32)> {
    let mut all = Vec::new();
    for &size in &plan.sizes {
        for &segments in &plan.segments {
            for &method in methods {
                all.push((method, segments, size));
            }
        }
    }
    all
}

/// The study of the shards' parts, as one run measures it: every row once, in the run's order.
/// The parts must be one whole set: the same plan and settings (frames, warm-up), each shard
/// 0 … N − 1 once, and each part holding exactly the configurations its shard measures. Their
/// timings come from the machines that measured them (`device` says which); the image strip is
/// not in a CSV (shard 0 writes it).
pub fn merge(parts: &[Part], scene_name: &str, device: &str) -> Result<Study, String> {
    let mut read = Vec::new();
    for part in parts {
        let name = crate::escape::text(&part.name);
        let plan: PartPlan = toml::from_str(&part.plan).map_err(|e| {
            let first = e.to_string();
            let first = first.lines().next().unwrap_or_default().to_string();
            format!("{name}: {PLAN_FILE}: {}", crate::escape::text(&first))
        })?;
        let (rows, frames, warmup) =
            from_csv(&part.csv).map_err(|e| format!("{name}: study.csv: {e}"))?;
        read.push((name.to_string(), plan, rows, frames, warmup));
    }
    let Some((first_name, first, ..)) = read.first() else {
        return Err("no parts to merge".into());
    };
    let (first_name, first) = (first_name.clone(), first.clone());
    let methods = first
        .methods
        .iter()
        .map(|m| {
            ShadingMethod::from_name(m).ok_or_else(|| {
                format!(
                    "{first_name}: {PLAN_FILE}: {} is not a shading method",
                    crate::escape::text(m)
                )
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    if first.shards == 0 || first.frames == 0 {
        return Err(format!(
            "{first_name}: {PLAN_FILE}: {} shards and {} frames: not a study",
            first.shards, first.frames
        ));
    }
    let all = configurations(&first, &methods);
    let mut by_shard: Vec<Option<(String, Vec<Row>)>> = vec![None; first.shards.min(all.len())];
    if by_shard.len() != first.shards {
        return Err(format!(
            "{first_name}: {} shards for {} configurations: some shards would have none",
            first.shards,
            all.len()
        ));
    }
    for (name, plan, rows, frames, warmup) in read {
        let same = |a: &PartPlan, b: &PartPlan| {
            (
                a.shards,
                a.frames,
                a.warmup,
                &a.methods,
                &a.segments,
                &a.sizes,
            ) == (
                b.shards,
                b.frames,
                b.warmup,
                &b.methods,
                &b.segments,
                &b.sizes,
            )
        };
        if !same(&plan, &first) {
            return Err(format!(
                "{name} measured another study than {first_name}: {} shard(s), {} frames after {} warm-up, methods {:?}, segments {:?}, sizes {:?} against {} shard(s), {} frames after {} warm-up, methods {:?}, segments {:?}, sizes {:?}",
                plan.shards,
                plan.frames,
                plan.warmup,
                plan.methods,
                plan.segments,
                plan.sizes,
                first.shards,
                first.frames,
                first.warmup,
                first.methods,
                first.segments,
                first.sizes
            ));
        }
        if !rows.is_empty() && (frames, warmup) != (plan.frames, plan.warmup) {
            return Err(format!(
                "{name}: study.csv says {frames} frames after {warmup} warm-up, {PLAN_FILE} {} after {}",
                plan.frames, plan.warmup
            ));
        }
        let Some(slot) = by_shard.get_mut(plan.shard) else {
            return Err(format!(
                "{name}: shard {} of {} does not exist",
                plan.shard, plan.shards
            ));
        };
        if let Some((other, _)) = slot {
            return Err(format!(
                "{name} and {other} are both shard {} of {}",
                plan.shard, plan.shards
            ));
        }
        let expected: Vec<_> = all
            .iter()
            .enumerate()
            .filter(|(k, _)| k % plan.shards == plan.shard)
            .map(|(_, c)| *c)
            .collect();
        let got: Vec<_> = rows
            .iter()
            .map(|r| (r.method, r.segments, r.size))
            .collect();
        if got != expected || plan.rows != rows.len() {
            return Err(format!(
                "{name}: study.csv holds {} row(s), not the {} configuration(s) shard {} of {} measures (a part cut short or edited?)",
                rows.len(),
                expected.len(),
                plan.shard,
                plan.shards
            ));
        }
        *slot = Some((name, rows));
    }
    let missing: Vec<String> = by_shard
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_none())
        .map(|(i, _)| i.to_string())
        .collect();
    if !missing.is_empty() {
        let have: usize = by_shard.iter().flatten().map(|(_, r)| r.len()).sum();
        return Err(format!(
            "shard(s) {} of {} missing: the parts hold {have} of the study's {} configurations",
            missing.join(", "),
            first.shards,
            all.len()
        ));
    }
    // Configuration k is row k / N of shard k mod N.
    let mut shards: Vec<_> = by_shard
        .into_iter()
        .flatten()
        .map(|(_, rows)| rows.into_iter())
        .collect();
    let count = shards.len();
    let mut rows = Vec::with_capacity(all.len());
    for k in 0..all.len() {
        rows.extend(shards[k % count].next());
    }
    let plan = StudyPlan {
        methods,
        segments: first.segments.clone(),
        sizes: first.sizes.clone(),
        frames: first.frames,
        warmup: first.warmup,
        shard: crate::shard::Shard::ALL,
    };
    let scene_name = if scene_name.is_empty() {
        first.scene.clone()
    } else {
        scene_name.to_string()
    };
    Ok(Study {
        plan,
        scene_name,
        device: device.to_string(),
        rows,
        strip: Vec::new(),
        reference_ms: Vec::new(),
        total: std::time::Duration::ZERO,
        notes: vec![format!("merged from {} shards' study.csv", parts.len())],
    })
}

/// A study read back from its report (`study.md`, as [`markdown`] writes it): the settings, the
/// device and every row of the per-size tables, enough to draw its chart again
/// ([`chart_png`]); the image strip and the timings of the analytic images are not in the report.
/// Numbers are as the report rounds them.
pub fn from_markdown(text: &str) -> Result<Study, String> {
    let intro = text
        .lines()
        .find(|l| l.starts_with("Scene `"))
        .ok_or("no line 'Scene `…`, on …' (not a study report)")?;
    let between = |after: &str, before: &str| {
        intro
            .split_once(after)
            .and_then(|(_, rest)| rest.split_once(before))
            .map(|(inside, _)| inside.to_string())
            .ok_or(format!("the report's first line has no '{after}…{before}'"))
    };
    let scene_name = between("Scene `", "`")?;
    let device = between("`, on ", ". Each time is the median")?;
    let number = |text: String| {
        text.trim()
            .parse::<u32>()
            .map_err(|e| format!("{text}: {e}"))
    };
    let frames = number(between("the median of ", " frames after")?)?;
    let warmup = number(between("frames after ", " warm-up")?)?;
    let mut plan = StudyPlan {
        methods: Vec::new(),
        segments: Vec::new(),
        sizes: Vec::new(),
        frames,
        warmup,
        shard: crate::shard::Shard::ALL,
    };
    let mut rows = Vec::new();
    let mut size = None;
    for line in text.lines() {
        if let Some(heading) = line.strip_prefix("## ") {
            // "## 256 × 256" starts a table of one size; other sections are derived figures.
            size = heading
                .split_once(" × ")
                .filter(|(a, b)| a == b)
                .and_then(|(a, _)| a.parse::<u32>().ok());
            if let Some(s) = size {
                plan.sizes.push(s);
            }
            continue;
        }
        let (Some(size), Some(cells)) = (size, line.strip_prefix('|')) else {
            continue;
        };
        let cells: Vec<&str> = cells.split('|').map(str::trim).collect();
        let Some(method) = cells.first().and_then(|c| ShadingMethod::from_name(c)) else {
            continue; // the header and the rule
        };
        let field = |i: usize| cells.get(i).copied().unwrap_or_default();
        let float = |i: usize| {
            let v = field(i)
                .trim_end_matches('%')
                .trim()
                .parse::<f64>()
                .map_err(|e| format!("{line}: column {}: {e}", i + 1))?;
            // Times and errors are finite and not negative (the chart's log axes need it).
            if v.is_finite() && v >= 0.0 {
                Ok(v)
            } else {
                Err(format!(
                    "{line}: column {}: {v} is not a finite number of at least 0",
                    i + 1
                ))
            }
        };
        let segments = number(field(1).to_string())?;
        if !plan.methods.contains(&method) {
            plan.methods.push(method);
        }
        if !plan.segments.contains(&segments) {
            plan.segments.push(segments);
        }
        rows.push(Row {
            method,
            segments,
            rings: (segments / 2).max(2),
            triangles: number(field(2).to_string())? as usize,
            size,
            wall_ms: float(3)?,
            gpu_ms: float(4).ok(),
            accuracy: super::Accuracy {
                rmse: float(5)?,
                max_abs: float(6)?,
                visible_fraction: float(7)? / 100.0,
                silhouette: number(field(8).to_string())? as usize,
                ..super::Accuracy::default()
            },
        });
    }
    if rows.is_empty() {
        return Err("the report has no table of measurements".into());
    }
    Ok(Study {
        plan,
        scene_name,
        device,
        rows,
        strip: Vec::new(),
        reference_ms: Vec::new(),
        total: std::time::Duration::ZERO,
        notes: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "shading,segments,rings,triangles,size,frames,warmup,wall_ms,gpu_ms,covered_reference,covered_render,compared,rmse,max_abs,visible_fraction,silhouette_pixels\n";

    fn row(method: &str, segments: &str, size: u32, wall_ms: &str, frames: u32) -> String {
        format!(
            "{method},{segments},4,64,{size},{frames},2,{wall_ms},,100,100,100,1.0e-3,2.0e-3,0.5,3\n"
        )
    }

    /// The parts of a study of flat and phong × S ∈ {8, 16} at 64², in `shards` shards.
    fn parts(shards: usize, frames_of: impl Fn(usize) -> u32) -> Vec<Part> {
        let configs = [("flat", 8), ("phong", 8), ("flat", 16), ("phong", 16)];
        (0..shards)
            .map(|shard| {
                let mine: Vec<_> = configs
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| k % shards == shard)
                    .collect();
                let mut csv = HEADER.to_string();
                for (_, (m, s)) in &mine {
                    csv += &row(m, &s.to_string(), 64, "1.5", frames_of(shard));
                }
                let plan = format!(
                    "shard = {shard}\nshards = {shards}\nframes = {}\nwarmup = 2\nmethods = [\"flat\", \"phong\"]\nsegments = [8, 16]\nsizes = [64]\nrows = {}\nscene = \"s.toml\"\n",
                    frames_of(shard),
                    mine.len()
                );
                Part {
                    name: format!("part{shard}"),
                    plan,
                    csv,
                }
            })
            .collect()
    }

    #[test]
    fn a_whole_set_of_shards_merges_in_the_runs_order() {
        let merged = merge(&parts(3, |_| 5), "", "d").unwrap();
        let order: Vec<_> = merged
            .rows
            .iter()
            .map(|r| (r.method.name(), r.segments))
            .collect();
        assert_eq!(
            order,
            [("flat", 8), ("phong", 8), ("flat", 16), ("phong", 16)]
        );
        assert_eq!(
            (merged.plan.frames, merged.scene_name.as_str()),
            (5, "s.toml")
        );
        // A merged study is itself one whole part.
        let again = Part {
            name: "merged".into(),
            plan: plan_toml(&merged),
            csv: csv(&merged),
        };
        assert_eq!(merge(&[again], "", "d").unwrap().rows, merged.rows);
    }

    #[test]
    fn an_incomplete_or_mixed_set_is_refused() {
        let mut some = parts(4, |_| 5);
        some.remove(2);
        let e = merge(&some, "", "d").unwrap_err();
        assert!(
            e.contains("shard(s) 2 of 4 missing: the parts hold 3 of the study's 4"),
            "{e}"
        );
        let e = merge(&parts(2, |i| 5 + i as u32), "", "d").unwrap_err();
        assert!(e.contains("measured another study"), "{e}");
        let mut twice = parts(2, |_| 5);
        twice[1] = twice[0].clone();
        assert!(merge(&twice, "", "d").unwrap_err().contains("both shard 0"));
        let mut cut = parts(2, |_| 5);
        cut[1].csv = cut[1].csv.lines().take(2).collect::<Vec<_>>().join("\n");
        let e = merge(&cut, "", "d").unwrap_err();
        assert!(
            e.contains("part1: study.csv holds 1 row(s), not the 2"),
            "{e}"
        );
    }

    #[test]
    fn every_number_is_checked() {
        for (segments, wall, says) in [
            (
                "4294967304",
                "1.5",
                "column 2 (4294967304) is not a whole number from 0 to 4294967295",
            ),
            ("8", "0", "column 8 is 0, not a positive finite number"),
            ("8", "inf", "column 8 is inf, not a positive finite number"),
            ("8", "NaN", "column 8 is NaN, not a positive finite number"),
            ("8", "-1", "column 8 is -1, not a positive finite number"),
        ] {
            let text = HEADER.to_string() + &row("flat", segments, 64, wall, 5);
            let e = from_csv(&text).unwrap_err();
            assert!(e.contains(says), "{e}");
        }
        let mixed =
            HEADER.to_string() + &row("flat", "8", 64, "1", 5) + &row("flat", "16", 64, "1", 9);
        assert!(
            from_csv(&mixed)
                .unwrap_err()
                .contains("9 frames after 2 warm-up")
        );
    }

    #[test]
    fn log_ticks_end_for_any_range() {
        assert!(log_ticks(0.0, 10.0, &[1.0]).is_empty());
        assert!(log_ticks(1.0, f64::INFINITY, &[1.0]).is_empty());
        assert!(log_ticks(f64::NAN, 1.0, &[1.0]).is_empty());
        assert_eq!(log_ticks(0.5, 20.0, &[1.0]), [1.0, 10.0]);
    }
}
