//! The HTML report of a suite: `index.html` (every test: name, verdict, reason, figures) and,
//! for each failure, the actual image and expected | actual | difference, in one folder that
//! opens from disk (no script, no network) and uploads as a CI artefact.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::{SuiteError, SuiteRun, TestResult, Verdict};
use crate::image::compare::{self, Comparison};
use crate::image::{FloatImage, PngCompression, Rendered, write_exr, write_file, write_png_with};

/// What marks a folder as a report of vkshade's: only such a folder is emptied for a new one.
const MARK: &str = "<meta name=\"generator\" content=\"vkshade test\">";

/// A report's folder, emptied of the previous report.
pub struct Folder {
    dir: PathBuf,
}

impl Folder {
    /// Creates `dir`, or empties it when it holds a previous report; refuses a folder that holds
    /// anything else (a report never deletes what it did not write).
    pub fn create(dir: &Path) -> Result<Folder, SuiteError> {
        let error = |message: String| SuiteError::Output {
            path: dir.to_path_buf(),
            message,
        };
        if dir.exists() {
            let index = dir.join("index.html");
            // Read bounded (a report's index is small): a huge or odd file there is not ours.
            let ours = crate::files::read_to_string(&index, crate::files::SCENE)
                .is_ok_and(|t| t.contains(MARK));
            let empty = std::fs::read_dir(dir)
                .map_err(|e| error(format!("cannot list the report folder: {e}")))?
                .next()
                .is_none();
            if !ours && !empty {
                return Err(error(
                    "exists and is not a report of vkshade test's (no index.html of one): choose another --report folder, or remove it".into(),
                ));
            }
            if ours {
                std::fs::remove_dir_all(dir)
                    .map_err(|e| error(format!("cannot remove the previous report: {e}")))?;
            }
        }
        std::fs::create_dir_all(dir)
            .map_err(|e| error(format!("cannot create the report folder: {e}")))?;
        Ok(Folder {
            dir: dir.to_path_buf(),
        })
    }

    /// The report's path of `name` + `suffix`, its folders created; and that path relative to
    /// the report.
    fn place(&self, name: &str, suffix: &str) -> Option<(PathBuf, String)> {
        let relative = format!("{name}{suffix}");
        let path = self.dir.join(&relative);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).ok()?;
        }
        Some((path, relative))
    }

    /// Writes the rendered image of test `name`; its path relative to the report.
    pub fn actual(
        &self,
        name: &str,
        rendered: &Rendered,
        text: &[(&'static str, String)],
    ) -> Option<String> {
        match rendered {
            Rendered::Srgb8(image) => {
                let (path, relative) = self.place(name, ".actual.png")?;
                write_png_with(&path, image, text, PngCompression::default()).ok()?;
                Some(relative)
            }
            Rendered::Float(image) => {
                let (path, relative) = self.place(name, ".actual.exr")?;
                write_exr(&path, image).ok()?;
                Some(relative)
            }
        }
    }

    /// Writes expected | actual | difference of test `name`; its path relative to the report.
    pub fn triptych(
        &self,
        name: &str,
        expected: &FloatImage,
        actual: &FloatImage,
        comparison: &Comparison,
    ) -> Option<String> {
        let scale = match comparison.tolerance.threshold {
            t if t > 0.0 => 10.0 * t,
            _ => 0.1,
        };
        let picture = compare::triptych(expected, actual, comparison, scale).ok()?;
        let (path, relative) = self.place(name, ".diff.png")?;
        write_png_with(&path, &picture, &[], PngCompression::Fast).ok()?;
        Some(relative)
    }

    /// Writes `index.html`.
    pub fn write_index(&self, run: &SuiteRun) -> Result<(), SuiteError> {
        let path = self.dir.join("index.html");
        write_file(&path, page(run).as_bytes()).map_err(|e| SuiteError::Output {
            path,
            message: e.to_string(),
        })
    }
}

/// `text` safe inside HTML text and attribute values.
fn html(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c if c.is_control() && c != '\n' => {
                let _ = write!(out, "\\u{{{:x}}}", c as u32);
            }
            c => out.push(c),
        }
    }
    out
}

/// A path inside the report as an `href`: each segment percent-encoded where HTML or a URL
/// would misread it.
fn href(relative: &str) -> String {
    let mut out = String::new();
    for byte in relative.bytes() {
        match byte {
            b'a'..=b'z' | b'A'..=b'Z' | b'0'..=b'9' | b'-' | b'_' | b'.' | b'/' | b'~' => {
                out.push(byte as char)
            }
            _ => {
                let _ = write!(out, "%{byte:02X}");
            }
        }
    }
    out
}

/// The figures of a comparison, in a line.
fn figures(c: &Comparison) -> String {
    let mut line = format!(
        "max |Δ| {:.4} at ({}, {}); {} px over ({} on edges = {:.2} % of {}, {} off them, largest blob {}); SSIM {:.5}",
        c.max_abs,
        c.worst[0],
        c.worst[1],
        c.over_threshold,
        c.edge_over,
        100.0 * c.edge_fraction(),
        c.edge_pixels,
        c.off_edge_over,
        c.largest_blob.map_or(0, |b| b.pixels),
        c.ssim,
    );
    if let Some(d) = c.drift {
        let _ = write!(
            line,
            "; drift {:+.2e} ({}) at ({}, {})",
            d.value, d.channel, d.x, d.y
        );
    }
    line
}

const STYLE: &str = "body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;color:#222}\
table{border-collapse:collapse;width:100%}td,th{border-bottom:1px solid #ddd;padding:4px 8px;\
text-align:left;vertical-align:top}.pass{color:#176f2c}.fail,.error{color:#b3261e;font-weight:bold}\
.skipped{color:#777}.blessed{color:#6a3fb5}.fig{color:#555;font-size:12px}\
section{margin:1.5em 0;padding-top:.5em;border-top:2px solid #b3261e}img{max-width:100%;\
image-rendering:pixelated;border:1px solid #ccc}pre{background:#f6f6f6;padding:.5em;overflow:auto}";

/// The whole page.
fn page(run: &SuiteRun) -> String {
    let mut p = String::new();
    let _ = write!(
        p,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">{MARK}\
         <title>vkshade test: {}</title><style>{STYLE}</style></head><body>\n\
         <h1>vkshade test</h1><p><b>{}</b> on {} (driver family <code>{}</code>) in {:.1} s{}</p>\n",
        html(&run.summary()),
        html(&run.summary()),
        html(&run.device),
        html(run.driver_family),
        run.seconds,
        if run.interrupted {
            " — <b>interrupted</b>: the tests below are those that ran"
        } else {
            ""
        },
    );
    p.push_str(
        "<p class=\"fig\">Expected | actual | difference: the difference in the magma colour map \
         (black = equal, pale yellow = 10 × the threshold), failing blobs framed in cyan, a failing \
         drift's 8 × 8 window in magenta, NaN or infinite pixels green.</p>\n",
    );
    let failures: Vec<&TestResult> = run.results.iter().filter(|r| r.verdict.fails()).collect();
    for r in &failures {
        let _ = write!(
            p,
            "<section id=\"{id}\"><h2><span class=\"{class}\">{word}</span> {name}</h2><p>{reason}</p>",
            id = html(&r.name),
            class = class(r.verdict),
            word = r.verdict.word(),
            name = html(&r.name),
            reason = html(&r.reason),
        );
        if let Some(c) = &r.comparison {
            let _ = write!(p, "<p class=\"fig\">{}</p>", html(&figures(c)));
        }
        if let Some(details) = &r.details {
            let _ = write!(p, "<pre>{}</pre>", html(details));
        }
        if let Some(t) = &r.triptych {
            let _ = write!(
                p,
                "<p><a href=\"{0}\"><img src=\"{0}\" alt=\"expected | actual | difference of {1}\"></a></p>",
                href(t),
                html(&r.name)
            );
        }
        if let Some(a) = &r.actual {
            let shown = if a.ends_with(".png") {
                format!(
                    "<img src=\"{}\" alt=\"the render of {}\">",
                    href(a),
                    html(&r.name)
                )
            } else {
                String::new()
            };
            let _ = write!(
                p,
                "<p>The render: <a href=\"{}\">{}</a></p><p>{shown}</p>",
                href(a),
                html(a)
            );
        }
        p.push_str("</section>\n");
    }
    p.push_str(
        "<h2>All tests</h2><table><tr><th>test</th><th>verdict</th><th>reason and figures</th>\
         <th>golden</th><th>s</th></tr>\n",
    );
    for r in &run.results {
        let name = if r.verdict.fails() {
            format!("<a href=\"#{}\">{}</a>", html(&r.name), html(&r.name))
        } else {
            html(&r.name)
        };
        let mut why = html(&r.reason);
        if let Some(c) = &r.comparison {
            let _ = write!(why, "<div class=\"fig\">{}</div>", html(&figures(c)));
        }
        let _ = writeln!(
            p,
            "<tr><td>{name}</td><td class=\"{}\">{}</td><td>{why}</td><td>{}</td><td>{:.2}</td></tr>",
            class(r.verdict),
            r.verdict.word(),
            r.golden
                .as_ref()
                .map_or(String::new(), |g| html(&g.display().to_string())),
            r.seconds
        );
    }
    p.push_str("</table></body></html>\n");
    p
}

fn class(verdict: Verdict) -> &'static str {
    match verdict {
        Verdict::Pass => "pass",
        Verdict::Fail => "fail",
        Verdict::Error => "error",
        Verdict::Skipped => "skipped",
        Verdict::Blessed => "blessed",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_and_links_are_escaped() {
        assert_eq!(
            html("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
        assert_eq!(html("a\u{1b}[31m"), "a\\u{1b}[31m");
        assert_eq!(href("sub dir/x#1.png"), "sub%20dir/x%231.png");
    }

    #[test]
    fn a_folder_that_is_not_a_report_is_not_emptied() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("precious.txt"), "keep").unwrap();
        assert!(Folder::create(dir.path()).is_err());
        assert!(dir.path().join("precious.txt").exists());
        // An empty folder and a previous report are fine.
        let empty = dir.path().join("empty");
        std::fs::create_dir(&empty).unwrap();
        Folder::create(&empty).unwrap();
        std::fs::write(empty.join("index.html"), MARK).unwrap();
        std::fs::write(empty.join("old.actual.png"), "x").unwrap();
        Folder::create(&empty).unwrap();
        assert!(!empty.join("old.actual.png").exists());
    }
}
