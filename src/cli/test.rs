//! `vkshade test`: a project's golden-image tests in one command (`vkshade::suite`).

use std::path::PathBuf;
use std::process::ExitCode;

use vkshade::render::Renderer;
use vkshade::shard::Shard;
use vkshade::suite::{self, SuiteOptions, SuiteRun, TestResult, Verdict};

use super::{SCHEMA, install_signal_handlers, note, open_device, out, out_json, warn};

pub const TEST_HELP: &str = "\
A test is a scene file. Its golden is the image of the same name beside it (NAME.png, or NAME.exr
for a float golden), or under --goldens DIR at the same relative path; where the device's driver
family has a golden of its own (NAME.swiftshader.png, NAME.lavapipe.png, …) that one is used.
The scene may name its own shader stages and its tolerance:

  [shaders]                     # compiled at run time, as render --frag/--vert do
  frag = \"my.frag\"              # paths relative to the scene
  [test]                        # the limits of `vkshade diff`, by the flags' names
  max_blob = 12                 # threshold, max_over, max_blob, max_edge_share, max_drift,
                                # max_mean, max_rmse, min_ssim, max_flip_mean, max_flip_p95
  format = \"exr\"                # the golden's format while there is none (default png)
  [test.drivers.swiftshader]    # only on that driver family (lavapipe, swiftshader, nvidia,
  max_edge_share = 0.08         #   amd, intel, apple, qualcomm, arm, …)
  golden = \"own\"                # it has a golden of its own: NAME.swiftshader.png
  skip = \"why\"                  # not run there

A missing golden fails its test (the render goes to the report); --bless writes it. --bless
writes only the goldens that are missing or whose pixels differ beyond the tolerance, with the
bytes `vkshade render SCENE -o NAME.png` writes, and leaves every other golden untouched.

Exit codes:
  0  every test passed (or was skipped, or blessed)
  1  a test failed or could not run
  2  the suite could not run (no tests, no device, an unwritable report) or a usage error
  128+N  stopped by signal N (130: Ctrl-C; 143: SIGTERM); the report holds the tests that ran";

#[derive(clap::Args)]
pub struct TestArgs {
    /// Scene files, and folders searched for *.toml (sub-folders too, not hidden ones).
    #[arg(required = true, num_args = 1.., value_name = "DIR|SCENE")]
    paths: Vec<PathBuf>,
    /// Look for each golden under DIR at the scene's relative path, instead of beside the scene.
    #[arg(long, value_name = "DIR")]
    goldens: Option<PathBuf>,
    /// Write the goldens that are missing or no longer match; leave the others untouched.
    #[arg(long, visible_alias = "update")]
    bless: bool,
    /// The HTML report's folder: index.html, and each failure's render and expected | actual |
    /// difference. Emptied first when it holds a previous report; refused when it holds
    /// anything else.
    #[arg(long, value_name = "DIR", default_value = "vkshade-report")]
    report: PathBuf,
    /// Write no HTML report.
    #[arg(long, conflicts_with = "report")]
    no_report: bool,
    /// Also write the results as JUnit XML (one testcase per scene) to FILE.
    #[arg(long, value_name = "FILE")]
    junit: Option<PathBuf>,
    /// Only the tests whose names (the scene's path under its folder, without .toml) contain
    /// TEXT; repeat for several.
    #[arg(long, value_name = "TEXT")]
    filter: Vec<String>,
    #[arg(long, value_name = "I/N", value_parser = super::parse_shard, help = super::SHARD_HELP)]
    shard: Option<Shard>,
    /// Pick the Vulkan device whose name contains this (case-insensitive).
    #[arg(long, value_name = "NAME")]
    device: Option<String>,
    /// Print the whole suite as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Print only the tests that fail and errors (no progress, no warnings).
    #[arg(short, long)]
    quiet: bool,
}

/// What `vkshade test --json` prints.
#[derive(serde::Serialize)]
struct TestReport<'a> {
    schema: u32,
    passed: bool,
    summary: String,
    report: Option<String>,
    junit: Option<String>,
    #[serde(flatten)]
    run: &'a SuiteRun,
}

pub fn test(args: TestArgs) -> ExitCode {
    match run(&args) {
        Ok(run) if run.interrupted => ExitCode::from(vkshade::interrupt::exit_code()),
        Ok(run) if run.passed() => ExitCode::SUCCESS,
        Ok(_) => ExitCode::from(1),
        Err(error) => {
            let message = super::one_line(&error);
            if args.json {
                out(
                    &serde_json::json!({ "schema": SCHEMA, "passed": false, "error": message })
                        .to_string(),
                );
            }
            note(&format!("error: {message}"));
            ExitCode::from(2)
        }
    }
}

fn run(args: &TestArgs) -> anyhow::Result<SuiteRun> {
    let report = (!args.no_report).then(|| args.report.clone());
    let tests = suite::discover(&args.paths, args.goldens.as_deref(), report.as_deref())?;
    let mut options = SuiteOptions::new();
    options.bless = args.bless;
    options.report = report.clone();
    options.junit = args.junit.clone();
    options.filters = args.filter.clone();
    options.shard = args.shard;
    let tests = suite::select(tests, &options);
    if tests.is_empty() {
        anyhow::bail!("no tests left after --filter and --shard");
    }
    install_signal_handlers();
    let device = open_device(args.device.as_deref())?;
    let mut renderer = Renderer::new(&device)?;
    if !args.quiet {
        note(&format!(
            "running {} test(s) on {} (driver family {})",
            tests.len(),
            device.info.name,
            device.info.driver_family
        ));
    }
    let run = suite::run(&mut renderer, &tests, &options, |done, total, result| {
        progress(args.quiet, done, total, result)
    })?;
    if args.json {
        out_json(&TestReport {
            schema: SCHEMA,
            passed: run.passed(),
            summary: run.summary(),
            report: report
                .as_ref()
                .map(|r| r.join("index.html").display().to_string()),
            junit: args.junit.as_ref().map(|j| j.display().to_string()),
            run: &run,
        })?;
    } else {
        out(&run.summary());
        if let Some(dir) = &report
            && (!args.quiet || !run.passed())
        {
            out(&format!("report: {}", dir.join("index.html").display()));
        }
    }
    if run.interrupted {
        note(&format!(
            "interrupted: {} of {} test(s) ran",
            run.results.len(),
            tests.len()
        ));
    }
    Ok(run)
}

/// A line on stderr per test: every one, or with --quiet those that fail.
fn progress(quiet: bool, done: usize, total: usize, result: &TestResult) {
    if quiet && !result.verdict.fails() {
        return;
    }
    let reason = if result.reason.is_empty() {
        String::new()
    } else {
        format!(": {}", result.reason)
    };
    note(&format!(
        "[{done}/{total}] {} {}{reason} ({:.2} s)",
        result.verdict.word(),
        result.name,
        result.seconds
    ));
    if let Some(details) = &result.details {
        let _ =
            std::io::Write::write_all(&mut std::io::stderr(), format!("{details}\n").as_bytes());
    }
    if !quiet && result.verdict != Verdict::Error {
        for warning in &result.warnings {
            warn(&format!("{}: {warning}", result.name));
        }
    }
}
