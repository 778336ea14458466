//! What a study reads back: the shards' parts (`study.csv` and [`PLAN_FILE`] of each) merged into
//! one study, and a study's report (`study.md`) read to draw its chart again.

use super::{Row, Study, StudyPlan};
use crate::shading::ShadingMethod;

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

/// The rows of a `study.csv` (as [`csv`](super::csv) writes it), and the frames and warm-up they were timed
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

/// A study read back from its report (`study.md`, as [`markdown`](super::markdown) writes it): the settings, the
/// device and every row of the per-size tables, enough to draw its chart again
/// ([`chart_png`](super::chart_png)); the image strip and the timings of the analytic images are not in the report.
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
    use crate::study::{csv, plan_toml};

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
}
