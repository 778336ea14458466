//! Charts for the docs, drawn with plotters (as the study's): the radial attenuation
//! f_rad = 1 / (c + l·d + q·d²) against the distance, evaluated by vkshade's own
//! `shading::reference::radial_attenuation`; and the table of (c, l, q) for light ranges.

use plotters::prelude::*;

use crate::image::Srgb8Image;
use crate::shading::reference;
use crate::shading::{LightKind, ViewLight};
use crate::study::{FONT_NAME, register_font};

/// The rule of the range table: at the range R a light is down to [`AT_RANGE`] of its intensity,
/// and at R / 10 to [`AT_TENTH`]; c = 1, so f_rad(0) = 1 (no brightening near the light).
pub const AT_RANGE: f64 = 0.01;
pub const AT_TENTH: f64 = 0.5;

/// The ranges of the table, in scene units.
pub const RANGES: [f64; 8] = [5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0];

/// (c, l, q) for a light of range `range` under the table's rule: with a = l R and b = q R²,
/// f_rad(R) = 1 / (1 + a + b) = AT_RANGE and f_rad(R/10) = 1 / (1 + a/10 + b/100) = AT_TENTH.
pub fn coefficients_for_range(range: f64) -> (f64, f64, f64) {
    let far = 1.0 / AT_RANGE - 1.0; // a + b
    let near = 1.0 / AT_TENTH - 1.0; // a/10 + b/100
    // From a/10 + b/100 = near and a + b = far: a (1/10 − 1/100) = near − far/100.
    let a = (near - far / 100.0) / (0.1 - 0.01);
    let b = far - a;
    (1.0, a / range, b / (range * range))
}

/// A point light at the origin with the attenuation (c, l, q).
fn light(clq: (f64, f64, f64)) -> ViewLight {
    ViewLight {
        kind: LightKind::Point,
        position: glam::DVec3::ZERO,
        direction: glam::DVec3::NEG_Z,
        intensity: glam::DVec3::ONE,
        attenuation: glam::DVec3::new(clq.0, clq.1, clq.2),
        cos_cutoff: -1.0,
        cos_inner: -1.0,
        exponent: 0.0,
    }
}

/// f_rad at distance `d` for (c, l, q), by vkshade's reference.
pub fn f_rad(clq: (f64, f64, f64), d: f64) -> f64 {
    reference::radial_attenuation(&light(clq), d)
}

/// The table's rows as Markdown: `| R | c | l | q |`, numbers as the page shows them
/// (`tests/captions.rs` checks the page against this).
pub fn range_table_rows() -> Vec<String> {
    RANGES
        .iter()
        .map(|&r| {
            let clq = coefficients_for_range(r);
            format!(
                "| {r:.0} | {:.1} | {} | {} |",
                clq.0,
                significant(clq.1),
                significant(clq.2)
            )
        })
        .collect()
}

/// What every row of the table gives, evaluated by the reference at the first range: the rule
/// makes the rows one curve at different scales (l ∝ 1/R, q ∝ 1/R²).
pub fn range_rule_sentence() -> String {
    let r = RANGES[0];
    let clq = coefficients_for_range(r);
    format!(
        "f_rad = {:.3} at R/10, {:.3} at R/2 and {:.3} at R, whatever R",
        f_rad(clq, r / 10.0),
        f_rad(clq, r / 2.0),
        f_rad(clq, r)
    )
}

/// Three significant digits, plainly (0.0222, 0.000989).
fn significant(v: f64) -> String {
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

/// The curves of the chart: a label and (c, l, q).
pub fn chart_curves() -> Vec<(String, (f64, f64, f64))> {
    let mut curves = vec![
        ("(1, 0, 0): none".to_string(), (1.0, 0.0, 0.0)),
        (
            "(0, 0, 1): 1/d², the physical law".to_string(),
            (0.0, 0.0, 1.0),
        ),
        ("(1, 0.5, 0): linear".to_string(), (1.0, 0.5, 0.0)),
    ];
    for range in [10.0, 20.0, 50.0] {
        let clq = coefficients_for_range(range);
        curves.push((
            format!(
                "range {range:.0}: ({:.0}, {}, {})",
                clq.0,
                significant(clq.1),
                significant(clq.2)
            ),
            clq,
        ));
    }
    curves
}

/// f_rad against d from 0 to 60 for [`chart_curves`].
pub fn attenuation_chart() -> Result<Srgb8Image, String> {
    register_font();
    let (width, height) = (800u32, 440u32);
    let mut buffer = vec![255u8; (width * height * 3) as usize];
    let colours = [
        RGBColor(120, 120, 120),
        RGBColor(192, 57, 43),
        RGBColor(142, 68, 173),
        RGBColor(31, 111, 209),
        RGBColor(46, 139, 58),
        RGBColor(209, 138, 0),
    ];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "Radial attenuation f_rad = 1 / (c + l·d + q·d²)",
                (FONT_NAME, 20),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..60.0, 0.0..1.05)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("distance d to the light (scene units)")
            .y_desc("f_rad")
            .label_style((FONT_NAME, 14))
            .axis_desc_style((FONT_NAME, 15))
            .draw()
            .map_err(|e| e.to_string())?;
        for ((label, clq), colour) in chart_curves().into_iter().zip(colours) {
            // 1/d² is infinite at the light: the curve starts where it enters the chart.
            let points = (0..=600)
                .map(|i| {
                    let d = f64::from(i) * 0.1;
                    (d, f_rad(clq, d))
                })
                .filter(|(_, f)| *f <= 1.05);
            chart
                .draw_series(LineSeries::new(points, colour.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font((FONT_NAME, 14))
            .draw()
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(Srgb8Image {
        width,
        height,
        pixels: buffer
            .chunks_exact(3)
            .map(|p| [p[0], p[1], p[2], 255])
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_range_rule_holds() {
        for range in RANGES {
            let clq = coefficients_for_range(range);
            assert!((f_rad(clq, range) - AT_RANGE).abs() < 1e-12);
            assert!((f_rad(clq, range / 10.0) - AT_TENTH).abs() < 1e-12);
            assert!(clq.1 > 0.0 && clq.2 > 0.0, "{clq:?}");
        }
        assert_eq!(significant(0.02222), "0.0222");
        assert_eq!(significant(0.000989), "0.000989");
        assert_eq!(significant(1.11), "1.11");
    }
}
