//! What a study writes: `study.csv`, `study.md`, the chart `accuracy_vs_time.png` and the image
//! strip `strip.png`. Text is drawn with the embedded DejaVu Sans (`assets/fonts/`), so no system
//! font is needed.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::FontStyle;

use super::merge::{PLAN_FILE, PartPlan};
use super::{Row, Study, StudyError};
use crate::image::{FloatImage, Srgb8Image, compare, srgb_encode, write_file, write_png};
use crate::shading::ShadingMethod;

/// DejaVu Sans 2.37 (Bitstream Vera licence: `assets/fonts/LICENSE-DejaVu.txt`).
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
pub(crate) const FONT_NAME: &str = "vkshade-sans";

/// Error heatmaps of the strip go from black (no error) through the magma colour map to pale yellow
/// at this linear error.
pub(crate) const HEATMAP_FULL_SCALE: f64 = 0.1;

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
/// error heatmap against the analytic sphere (black 0 → pale yellow ≥ `HEATMAP_FULL_SCALE`, 0.1; where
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

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn log_ticks_end_for_any_range() {
        assert!(log_ticks(0.0, 10.0, &[1.0]).is_empty());
        assert!(log_ticks(1.0, f64::INFINITY, &[1.0]).is_empty());
        assert!(log_ticks(f64::NAN, 1.0, &[1.0]).is_empty());
        assert_eq!(log_ticks(0.5, 20.0, &[1.0]), [1.0, 10.0]);
    }
}
