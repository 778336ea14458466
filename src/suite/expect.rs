//! What a test expects of its scene: the scene file's `[test]` table, read by `vkshade test`
//! (the renderer ignores it).
//!
//! ```toml
//! [test]
//! max_blob = 12                  # any of `vkshade diff`'s limits, by the flag's name
//! format = "exr"                 # the golden's format while there is none yet (default png)
//!
//! [test.drivers.swiftshader]     # applies on that driver family only (reftest's fuzzy-if)
//! max_edge_share = 0.08
//! golden = "own"                 # this driver has a golden of its own: NAME.swiftshader.png
//! # skip = "why"                 # not run on this driver
//! ```

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use crate::gpu::DRIVER_FAMILIES;
use crate::image::compare::{Tolerance, Units};
use crate::render::TargetFormat;

/// The `[test]` table, or one of its `[test.drivers.NAME]` tables: the same keys, but `format`
/// and `drivers` only at the top and `golden` only in a driver's.
#[derive(Deserialize, Default, Clone)]
#[serde(deny_unknown_fields)]
struct ExpectFile {
    threshold: Option<f64>,
    max_over: Option<f64>,
    max_blob: Option<u32>,
    max_edge_share: Option<f64>,
    max_drift: Option<f64>,
    max_mean: Option<f64>,
    max_rmse: Option<f64>,
    min_ssim: Option<f64>,
    max_flip_mean: Option<f64>,
    max_flip_p95: Option<f64>,
    skip: Option<String>,
    format: Option<Spanned<String>>,
    golden: Option<Spanned<String>>,
    drivers: Option<BTreeMap<String, Spanned<ExpectFile>>>,
}

/// The part of a scene file `vkshade test` reads: its `[test]` table; the rest is the scene's.
#[derive(Deserialize)]
struct SceneWithTest {
    test: Option<Spanned<ExpectFile>>,
}

/// What one test expects on the device it runs on.
#[derive(Clone, Debug, PartialEq)]
pub struct Expectations {
    /// The format of the golden while there is none (`format = "png" | "exr"`).
    pub format: Option<TargetFormat>,
    /// Why the test is skipped on this driver (or everywhere), if it is.
    pub skip: Option<String>,
    /// Whether this driver family has a golden of its own (`golden = "own"`).
    pub own_golden: bool,
    /// The limits given, over the defaults of the golden's units: see [`Expectations::tolerance`].
    overrides: Vec<Override>,
}

/// One limit of the table, with the table it came from (for messages).
#[derive(Clone, Debug, PartialEq)]
struct Override {
    key: &'static str,
    value: f64,
    table: String,
}

impl Expectations {
    /// The tolerance for a golden in `units`: the defaults of `vkshade diff` for those units,
    /// with the `[test]` table's limits and then the driver's own. An error names the key.
    pub fn tolerance(&self, units: Units) -> Result<Tolerance, String> {
        let mut t = Tolerance::for_units(units);
        for o in &self.overrides {
            let v = o.value;
            match o.key {
                "threshold" => t.threshold = v,
                "max_over" => t.max_over_fraction = v,
                "max_blob" => t.max_blob = v as usize,
                "max_edge_share" => t.max_edge_fraction = v,
                "max_drift" => t.max_drift = v,
                "max_mean" => t.max_mean_abs = v,
                "max_rmse" => t.max_rmse = Some(v),
                "min_ssim" => t.min_ssim = Some(v),
                "max_flip_mean" => t.max_flip_mean = Some(v),
                _ => t.max_flip_p95 = Some(v),
            }
        }
        match t.invalid() {
            None => Ok(t),
            Some((name, value)) => {
                let key = key_of_limit(name);
                let table = self
                    .overrides
                    .iter()
                    .rev()
                    .find(|o| o.key == key)
                    .map_or("[test]", |o| o.table.as_str());
                let range = match name {
                    "max_over_fraction" | "max_edge_fraction" | "min_ssim" | "max_flip_mean"
                    | "max_flip_p95" => "a number from 0 to 1",
                    _ => "a finite number ≥ 0",
                };
                Err(format!("{table} {key} must be {range}, not {value}"))
            }
        }
    }
}

/// The `[test]` key of a [`Tolerance`] field (the name of `vkshade diff`'s flag).
fn key_of_limit(field: &str) -> &'static str {
    match field {
        "threshold" => "threshold",
        "max_over_fraction" => "max_over",
        "max_edge_fraction" => "max_edge_share",
        "max_drift" => "max_drift",
        "max_mean_abs" => "max_mean",
        "max_rmse" => "max_rmse",
        "min_ssim" => "min_ssim",
        "max_flip_mean" => "max_flip_mean",
        _ => "max_flip_p95",
    }
}

/// Reads the `[test]` table of the scene file `path` (text `text`) for a device of driver
/// family `family`. An error is one line: `file:line:col: what is wrong`.
pub fn read(text: &str, path: &Path, family: &str) -> Result<Expectations, String> {
    let at = |span: Option<Range<usize>>, message: String| {
        let place = span.map_or(String::new(), |s| {
            let (line, col) = line_col(text, s.start);
            format!(":{line}:{col}")
        });
        format!("{}{place}: {message}", crate::escape::path(path))
    };
    let parsed: SceneWithTest =
        toml::from_str(text).map_err(|e| at(e.span(), e.message().trim().replace('\n', "; ")))?;
    let Some(table) = parsed.test else {
        return Ok(Expectations {
            format: None,
            skip: None,
            own_golden: false,
            overrides: Vec::new(),
        });
    };
    let top = table.get_ref();
    if let Some(golden) = &top.golden {
        return Err(at(
            Some(golden.span()),
            "golden belongs in a driver's table ([test.drivers.NAME] golden = \"own\")".into(),
        ));
    }
    let format = match &top.format {
        None => None,
        Some(f) => Some(match f.get_ref().as_str() {
            "png" => TargetFormat::Srgb8,
            "exr" => TargetFormat::Float32,
            other => {
                return Err(at(
                    Some(f.span()),
                    format!("format must be \"png\" or \"exr\", not \"{other}\""),
                ));
            }
        }),
    };
    let mut overrides = limits(top, "[test]");
    let mut skip = top.skip.clone();
    let mut own_golden = false;
    for (name, driver) in top.drivers.iter().flatten() {
        if !DRIVER_FAMILIES.contains(&name.as_str()) {
            return Err(at(
                Some(driver.span()),
                format!(
                    "[test.drivers.{name}]: no such driver family (known: {})",
                    DRIVER_FAMILIES.join(", ")
                ),
            ));
        }
        let d = driver.get_ref();
        if let Some(f) = &d.format {
            return Err(at(
                Some(f.span()),
                "format belongs in [test], for every driver".into(),
            ));
        }
        if d.drivers.is_some() {
            return Err(at(
                Some(driver.span()),
                "a driver's table holds no drivers of its own".into(),
            ));
        }
        let own = match &d.golden {
            None => false,
            Some(g) => match g.get_ref().as_str() {
                "own" => true,
                "shared" => false,
                other => {
                    return Err(at(
                        Some(g.span()),
                        format!("golden must be \"own\" or \"shared\", not \"{other}\""),
                    ));
                }
            },
        };
        if name == family {
            overrides.extend(limits(d, &format!("[test.drivers.{name}]")));
            skip = d.skip.clone().or(skip);
            own_golden = own;
        }
    }
    let expectations = Expectations {
        format,
        skip,
        own_golden,
        overrides,
    };
    // Every limit checked now, in both units, so that a bad value is an error before rendering.
    for units in [Units::SrgbEncoded, Units::Linear] {
        expectations
            .tolerance(units)
            .map_err(|e| at(Some(table.span()), e))?;
    }
    Ok(expectations)
}

/// The limits a table gives, in the order of `vkshade diff`'s flags.
fn limits(file: &ExpectFile, table: &str) -> Vec<Override> {
    [
        ("threshold", file.threshold),
        ("max_over", file.max_over),
        ("max_blob", file.max_blob.map(f64::from)),
        ("max_edge_share", file.max_edge_share),
        ("max_drift", file.max_drift),
        ("max_mean", file.max_mean),
        ("max_rmse", file.max_rmse),
        ("min_ssim", file.min_ssim),
        ("max_flip_mean", file.max_flip_mean),
        ("max_flip_p95", file.max_flip_p95),
    ]
    .into_iter()
    .filter_map(|(key, value)| {
        value.map(|value| Override {
            key,
            value,
            table: table.to_string(),
        })
    })
    .collect()
}

/// The 1-based line and column of byte `offset` of `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let prefix = &text[..offset.min(text.len())];
    let line = prefix.matches('\n').count() + 1;
    let start = prefix.rfind('\n').map_or(0, |p| p + 1);
    (line, prefix[start..].chars().count() + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read_for(text: &str, family: &str) -> Result<Expectations, String> {
        read(text, Path::new("t.toml"), family)
    }

    #[test]
    fn no_table_gives_the_defaults() {
        let e = read_for("[image]\nwidth = 8\n", "lavapipe").unwrap();
        assert_eq!(e.tolerance(Units::SrgbEncoded).unwrap(), Tolerance::SRGB8);
        assert_eq!(e.tolerance(Units::Linear).unwrap(), Tolerance::FLOAT);
        assert!(e.skip.is_none() && !e.own_golden && e.format.is_none());
    }

    #[test]
    fn the_drivers_table_applies_on_its_driver_only() {
        let text = "[test]\nmax_blob = 12\nthreshold = 0.02\n\
                    [test.drivers.swiftshader]\nmax_blob = 20\ngolden = \"own\"\n";
        let lavapipe = read_for(text, "lavapipe").unwrap();
        let t = lavapipe.tolerance(Units::SrgbEncoded).unwrap();
        assert_eq!((t.max_blob, t.threshold), (12, 0.02));
        assert!(!lavapipe.own_golden);
        let swiftshader = read_for(text, "swiftshader").unwrap();
        let t = swiftshader.tolerance(Units::SrgbEncoded).unwrap();
        assert_eq!((t.max_blob, t.threshold), (20, 0.02));
        assert!(swiftshader.own_golden);
    }

    #[test]
    fn bad_keys_and_values_name_their_line() {
        let e = read_for("[image]\nwidth = 8\n[test]\nmax_blobs = 3\n", "lavapipe").unwrap_err();
        assert!(
            e.starts_with("t.toml:4:1:") && e.contains("max_blobs"),
            "{e}"
        );
        let e = read_for("[test]\nmax_over = 2.0\n", "lavapipe").unwrap_err();
        assert!(
            e.contains("max_over must be a number from 0 to 1, not 2"),
            "{e}"
        );
        let e = read_for("[test.drivers.swiftshadr]\nmax_blob = 1\n", "x").unwrap_err();
        assert!(
            e.contains("no such driver family") && e.contains("swiftshader"),
            "{e}"
        );
        let e = read_for("[test]\nformat = \"jpg\"\n", "x").unwrap_err();
        assert!(e.starts_with("t.toml:2:10:"), "{e}");
        let e = read_for("[test.drivers.lavapipe]\nthreshold = -1\n", "lavapipe").unwrap_err();
        assert!(e.contains("[test.drivers.lavapipe] threshold"), "{e}");
    }

    #[test]
    fn skip_on_one_driver() {
        let text = "[test.drivers.swiftshader]\nskip = \"no outline there\"\n";
        assert_eq!(read_for(text, "lavapipe").unwrap().skip, None);
        assert_eq!(
            read_for(text, "swiftshader").unwrap().skip.as_deref(),
            Some("no outline there")
        );
    }
}
