//! The docs' figures that are drawn rather than rendered from a scene: SVG diagrams of vectors
//! and normals ([`diagrams`]), charts ([`charts`], and the study's chart redrawn from its report),
//! and difference images of two rendered pictures. `vkshade gallery` writes them after the
//! rendered ones ([`write_all`]); `tests/gallery_drawn.rs` draws them again and compares them with
//! the committed files. Every number on them is computed by vkshade's code.

pub mod charts;
pub mod diagrams;
pub mod svg;

use std::path::Path;

use crate::image::{ImageIoError, Srgb8Image, read_png, write_file, write_png};

/// Where a drawn figure comes from.
#[derive(Clone, Copy, Debug)]
pub enum Source {
    /// An SVG diagram.
    Svg(fn() -> String),
    /// A chart, as a PNG.
    Chart(fn() -> Result<Srgb8Image, String>),
    /// The chart of a study report (`vkshade study`'s `study.md`, relative to the root), redrawn
    /// from the report's tables.
    StudyReport(&'static str),
    /// The chart of one image size of a study report (the report's other sizes left out).
    StudyReportAt { report: &'static str, size: u32 },
    /// The signed difference of two rendered pictures (names in the same folder):
    /// `grade::signed_difference(first, second)`, orange where the second is brighter, blue
    /// where the first is, full strength at `full_scale` (in 8-bit encoded units / 255).
    Difference {
        first: &'static str,
        second: &'static str,
        full_scale: f64,
    },
}

/// One drawn figure of `docs/images/`.
#[derive(Clone, Copy, Debug)]
pub struct Drawn {
    /// Its file name (`.svg` or `.png`).
    pub image: &'static str,
    pub source: Source,
}

/// Every drawn figure, in the order of the pages that show them.
pub const DRAWN: &[Drawn] = &[
    // README.md
    Drawn {
        image: "accuracy_vs_time.png",
        source: Source::StudyReport("docs/study-lavapipe.md"),
    },
    // docs/comparison.md (which shows accuracy_vs_time.png too)
    Drawn {
        image: "accuracy_vs_time_256.png",
        source: Source::StudyReportAt {
            report: "docs/study-lavapipe.md",
            size: 256,
        },
    },
    // docs/phong-model.md
    Drawn {
        image: "vectors.svg",
        source: Source::Svg(diagrams::vectors),
    },
    // docs/lights.md
    Drawn {
        image: "spot_cone.svg",
        source: Source::Svg(diagrams::spot_cone),
    },
    Drawn {
        image: "attenuation.png",
        source: Source::Chart(charts::attenuation_chart),
    },
    // docs/triangle-normals.md
    Drawn {
        image: "triangle_normal.svg",
        source: Source::Svg(diagrams::triangle_normal),
    },
    // docs/vertex-normals.md
    Drawn {
        image: "vertex_normal.svg",
        source: Source::Svg(diagrams::vertex_normal),
    },
    Drawn {
        image: "spot_closeup_difference.png",
        source: Source::Difference {
            first: "spot_closeup_average.png",
            second: "spot_closeup_angle.png",
            full_scale: 0.1,
        },
    },
];

/// A drawn figure, ready to write.
#[derive(Clone, Debug, PartialEq)]
pub enum Picture {
    Svg(String),
    Png(Srgb8Image),
}

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FigureError {
    #[error("{image}: {message}")]
    Draw { image: String, message: String },
    #[error(transparent)]
    Io(#[from] ImageIoError),
}

/// Draws `drawn`: a study report is read from the checkout at `root`, the pictures of a
/// difference from `images` (where the rendered figures are).
pub fn draw(drawn: &Drawn, root: &Path, images: &Path) -> Result<Picture, FigureError> {
    let failed = |message: String| FigureError::Draw {
        image: drawn.image.to_string(),
        message,
    };
    Ok(match drawn.source {
        Source::Svg(draw) => Picture::Svg(draw()),
        Source::Chart(draw) => Picture::Png(draw().map_err(failed)?),
        Source::StudyReport(report) => {
            let study = read_study(root, report).map_err(failed)?;
            Picture::Png(crate::study::chart_png(&study).map_err(failed)?)
        }
        Source::StudyReportAt { report, size } => {
            let mut study = read_study(root, report).map_err(failed)?;
            if !study.plan.sizes.contains(&size) {
                return Err(failed(format!("{report} has no {size} × {size} rows")));
            }
            // The chart draws the largest size of the plan: make it this one.
            study.plan.sizes = vec![size];
            study.rows.retain(|r| r.size == size);
            Picture::Png(crate::study::chart_png(&study).map_err(failed)?)
        }
        Source::Difference {
            first,
            second,
            full_scale,
        } => {
            let a = read_png(&images.join(first))?.to_unit_float();
            let b = read_png(&images.join(second))?.to_unit_float();
            if (a.width, a.height) != (b.width, b.height) {
                return Err(failed(format!("{first} and {second} differ in size")));
            }
            Picture::Png(crate::grade::signed_difference(&a, &b, full_scale))
        }
    })
}

/// A study report of the checkout at `root`, read back from its Markdown.
fn read_study(root: &Path, report: &str) -> Result<crate::study::Study, String> {
    let path = root.join(report);
    let text = crate::files::read_to_string(&path, crate::files::SCENE)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    crate::study::from_markdown(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Draws one figure into `out` (a difference figure reads its pictures from there).
pub fn write(drawn: &Drawn, root: &Path, out: &Path) -> Result<(), FigureError> {
    let path = out.join(drawn.image);
    match draw(drawn, root, out)? {
        Picture::Svg(text) => write_file(&path, text.as_bytes())?,
        Picture::Png(image) => write_png(
            &path,
            &image,
            &[("Software", format!("vkshade {}", env!("CARGO_PKG_VERSION")))],
        )?,
    }
    Ok(())
}
