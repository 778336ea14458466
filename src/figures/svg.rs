//! A small SVG writer for the docs' diagrams: lines, arrows, arcs, polygons and text, with every
//! number written to one decimal so that the same figure is the same text on every machine.

use std::fmt::Write as _;

/// A point in the picture, in pixels, y downwards.
pub type Point = (f64, f64);

/// The colours of the diagrams, one per meaning, the same in every figure.
pub mod colour {
    pub const SURFACE: &str = "#555555";
    pub const NORMAL: &str = "#1f6fd1";
    pub const LIGHT: &str = "#d18a00";
    pub const VIEW: &str = "#2e8b3a";
    pub const REFLECTION: &str = "#c0392b";
    pub const HALF: &str = "#8e44ad";
    pub const TEXT: &str = "#222222";
    pub const FAINT: &str = "#bbbbbb";
}

/// An SVG document being written.
pub struct Svg {
    width: u32,
    height: u32,
    body: String,
}

fn n(v: f64) -> String {
    // One decimal; never "-0.0".
    let s = format!("{v:.1}");
    if s == "-0.0" { "0.0".into() } else { s }
}

/// `&`, `<` and `>` escaped for SVG text.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

impl Svg {
    pub fn new(width: u32, height: u32) -> Svg {
        Svg {
            width,
            height,
            body: String::new(),
        }
    }

    pub fn line(&mut self, a: Point, b: Point, colour: &str, width: f64) {
        let _ = writeln!(
            self.body,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{colour}" stroke-width="{}"/>"#,
            n(a.0),
            n(a.1),
            n(b.0),
            n(b.1),
            n(width)
        );
    }

    pub fn dashed(&mut self, a: Point, b: Point, colour: &str, width: f64) {
        let _ = writeln!(
            self.body,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{colour}" stroke-width="{}" stroke-dasharray="6 4"/>"#,
            n(a.0),
            n(a.1),
            n(b.0),
            n(b.1),
            n(width)
        );
    }

    /// A line from `a` to `b` with an arrowhead at `b`.
    pub fn arrow(&mut self, a: Point, b: Point, colour: &str, width: f64) {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let length = (dx * dx + dy * dy).sqrt().max(1e-9);
        let (ux, uy) = (dx / length, dy / length);
        let head = 5.0 + 2.5 * width;
        let base = (b.0 - ux * head, b.1 - uy * head);
        self.line(a, base, colour, width);
        let left = (base.0 - uy * head * 0.45, base.1 + ux * head * 0.45);
        let right = (base.0 + uy * head * 0.45, base.1 - ux * head * 0.45);
        self.polygon(&[b, left, right], colour, colour);
    }

    pub fn polygon(&mut self, points: &[Point], fill: &str, stroke: &str) {
        let list: Vec<String> = points
            .iter()
            .map(|p| format!("{},{}", n(p.0), n(p.1)))
            .collect();
        let _ = writeln!(
            self.body,
            r#"<polygon points="{}" fill="{fill}" stroke="{stroke}" stroke-width="1.0" stroke-linejoin="round"/>"#,
            list.join(" ")
        );
    }

    pub fn polyline(&mut self, points: &[Point], colour: &str, width: f64, dashed: bool) {
        let list: Vec<String> = points
            .iter()
            .map(|p| format!("{},{}", n(p.0), n(p.1)))
            .collect();
        let dash = if dashed {
            r#" stroke-dasharray="6 4""#
        } else {
            ""
        };
        let _ = writeln!(
            self.body,
            r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="{}"{dash}/>"#,
            list.join(" "),
            n(width)
        );
    }

    pub fn circle(&mut self, centre: Point, radius: f64, fill: &str, stroke: &str) {
        let _ = writeln!(
            self.body,
            r#"<circle cx="{}" cy="{}" r="{}" fill="{fill}" stroke="{stroke}" stroke-width="1.5"/>"#,
            n(centre.0),
            n(centre.1),
            n(radius)
        );
    }

    /// The arc of radius `radius` around `centre` from angle `from` to `to` (radians, measured
    /// from +x towards −y, i.e. counter-clockwise on screen).
    pub fn arc(&mut self, centre: Point, radius: f64, from: f64, to: f64, colour: &str) {
        let at = |a: f64| (centre.0 + radius * a.cos(), centre.1 - radius * a.sin());
        let (start, end) = (at(from), at(to));
        let large = if (to - from).abs() > std::f64::consts::PI {
            1
        } else {
            0
        };
        let sweep = if to > from { 0 } else { 1 };
        let _ = writeln!(
            self.body,
            r#"<path d="M {} {} A {} {} 0 {large} {sweep} {} {}" fill="none" stroke="{colour}" stroke-width="1.5"/>"#,
            n(start.0),
            n(start.1),
            n(radius),
            n(radius),
            n(end.0),
            n(end.1)
        );
    }

    /// Text with its left end (`anchor` "start"), centre ("middle") or right end ("end") at `at`.
    pub fn text(&mut self, at: Point, text: &str, size: f64, colour: &str, anchor: &str) {
        let _ = writeln!(
            self.body,
            r#"<text x="{}" y="{}" font-family="DejaVu Sans, Verdana, sans-serif" font-size="{}" fill="{colour}" text-anchor="{anchor}">{}</text>"#,
            n(at.0),
            n(at.1),
            n(size),
            escape(text)
        );
    }

    /// The finished document.
    pub fn finish(self) -> String {
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n<rect width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/>\n{}</svg>\n",
            self.body,
            w = self.width,
            h = self.height
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_one_decimal_and_text_is_escaped() {
        let mut svg = Svg::new(10, 10);
        svg.line((0.04, -0.04), (1.26, 2.0), "#000", 1.0);
        svg.text((1.0, 2.0), "a < b & c", 10.0, "#000", "start");
        let text = svg.finish();
        assert!(
            text.contains(r#"x1="0.0" y1="0.0" x2="1.3" y2="2.0""#),
            "{text}"
        );
        assert!(text.contains("a &lt; b &amp; c"), "{text}");
        assert!(text.starts_with("<svg ") && text.ends_with("</svg>\n"));
    }
}
