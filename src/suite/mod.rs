//! `vkshade test`: another project's golden-image tests in one command.
//!
//! Every scene file (`*.toml`) given, or found under a folder given, is a test. Its golden is the
//! image of the same name beside it (`NAME.png` or `NAME.exr`, or under `--goldens DIR` at the
//! same relative path), or the driver family's own (`NAME.swiftshader.png`) where there is one.
//! All tests render in one process on one device; each is compared with its golden by
//! [`crate::image::compare`] under the tolerance of `vkshade diff`, changed by the scene's
//! `[test]` table ([`expect`]). A scene names its own shader stages in `[shaders]`.
//!
//! Blessing writes the goldens that are missing or whose pixels differ beyond the tolerance,
//! with the bytes `vkshade render` writes for the scene (so a golden made either way is the
//! same file), and leaves every other golden untouched.

pub mod expect;
mod junit;
mod report;

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::batch::{png_text, scene_chunk};
use crate::image::compare::{self, Comparison, Units};
use crate::image::{FloatImage, PngCompression, Rendered, write_exr, write_png_with};
use crate::render::{RenderOptions, Renderer, TargetFormat};
use crate::scene::Scene;
use crate::shard::Shard;

pub use expect::Expectations;

/// Why a suite could not run at all (a test that fails is a [`Verdict`], not this).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SuiteError {
    #[error("{}: {message}", crate::escape::path(path))]
    Input { path: PathBuf, message: String },
    #[error("no tests: no scene file (*.toml) in {0}")]
    Empty(String),
    #[error(
        "two tests are named \"{}\" ({} and {}): give them different names or test them separately",
        crate::escape::text(name),
        crate::escape::path(first),
        crate::escape::path(second)
    )]
    SameName {
        name: String,
        first: PathBuf,
        second: PathBuf,
    },
    #[error("{}: {message}", crate::escape::path(path))]
    Output { path: PathBuf, message: String },
}

/// A test: a scene file, its name, and where its golden lives.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct TestCase {
    /// The scene's path relative to the folder it was found in, without `.toml`, with `/`
    /// between folders (`shading/toon`); a scene named directly: its file stem.
    pub name: String,
    pub scene: PathBuf,
    /// The golden's path without its extension: `stem.png`, `stem.exr`, `stem.FAMILY.png`, …
    pub golden_stem: PathBuf,
}

/// How a suite runs.
#[derive(Clone, Debug, Default)]
#[non_exhaustive]
pub struct SuiteOptions {
    /// Write the goldens that are missing or that the render no longer matches.
    pub bless: bool,
    /// Where the HTML report goes (`index.html` and each failure's images), if anywhere.
    pub report: Option<PathBuf>,
    /// Where the JUnit XML goes, if anywhere.
    pub junit: Option<PathBuf>,
    /// Only the tests whose names contain one of these.
    pub filters: Vec<String>,
    /// Only this shard of the tests (after filtering).
    pub shard: Option<Shard>,
}

impl SuiteOptions {
    pub fn new() -> SuiteOptions {
        SuiteOptions::default()
    }
}

/// What became of a test.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// The render matches the golden.
    Pass,
    /// It does not, or there is no golden.
    Fail,
    /// The test could not run: a bad scene or `[test]` table, a shader that does not compile,
    /// a render error, an unreadable golden.
    Error,
    /// Skipped by its `[test]` table on this driver.
    Skipped,
    /// Its golden was missing or did not match, and `--bless` wrote it.
    Blessed,
}

impl Verdict {
    /// The word a progress line and the report show.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Pass => "PASS",
            Verdict::Fail => "FAIL",
            Verdict::Error => "ERROR",
            Verdict::Skipped => "SKIP",
            Verdict::Blessed => "BLESSED",
        }
    }

    /// Whether the suite fails because of this test.
    pub fn fails(self) -> bool {
        matches!(self, Verdict::Fail | Verdict::Error)
    }
}

/// One test's result.
#[derive(Clone, Debug, serde::Serialize)]
#[non_exhaustive]
pub struct TestResult {
    pub name: String,
    pub scene: PathBuf,
    /// The golden compared with (or written, or missing).
    pub golden: Option<PathBuf>,
    pub verdict: Verdict,
    /// Why, in one line (empty for a pass).
    pub reason: String,
    /// More than a line can hold: a compiler's messages.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub details: Option<String>,
    /// The figures of the comparison, when there was one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub comparison: Option<Comparison>,
    /// The rendered image and expected | actual | difference, in the report, relative to it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actual: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub triptych: Option<String>,
    /// The scene's advice (the notes' parameter tips).
    pub warnings: Vec<String>,
    pub seconds: f64,
}

impl TestResult {
    fn new(test: &TestCase) -> TestResult {
        TestResult {
            name: test.name.clone(),
            scene: test.scene.clone(),
            golden: None,
            verdict: Verdict::Error,
            reason: String::new(),
            details: None,
            comparison: None,
            actual: None,
            triptych: None,
            warnings: Vec::new(),
            seconds: 0.0,
        }
    }

    fn verdict(mut self, verdict: Verdict, reason: impl Into<String>) -> TestResult {
        self.verdict = verdict;
        self.reason = reason.into();
        self
    }
}

/// What a suite did.
#[derive(Clone, Debug, serde::Serialize)]
#[non_exhaustive]
pub struct SuiteRun {
    /// The device, and its driver family (which per-driver goldens and tables apply).
    pub device: String,
    pub driver_family: &'static str,
    pub results: Vec<TestResult>,
    /// The goldens `--bless` wrote.
    pub blessed: Vec<PathBuf>,
    /// Stopped by a signal before every test ran.
    pub interrupted: bool,
    pub seconds: f64,
}

impl SuiteRun {
    /// How many tests ended with `verdict`.
    pub fn count(&self, verdict: Verdict) -> usize {
        self.results.iter().filter(|r| r.verdict == verdict).count()
    }

    /// Whether every test passed (or was skipped, or blessed).
    pub fn passed(&self) -> bool {
        !self.interrupted && !self.results.iter().any(|r| r.verdict.fails())
    }

    /// `12 passed, 1 failed, 0 errors, 2 skipped` (and `, 1 blessed` when any was).
    pub fn summary(&self) -> String {
        let mut line = format!(
            "{} passed, {} failed, {} errors, {} skipped",
            self.count(Verdict::Pass),
            self.count(Verdict::Fail),
            self.count(Verdict::Error),
            self.count(Verdict::Skipped)
        );
        if !self.blessed.is_empty() {
            line += &format!(", {} blessed", self.blessed.len());
        }
        line
    }
}

/// Every test the inputs name: scene files as they are, folders searched for `*.toml` (sub-
/// folders too, but not hidden ones nor `skip`, the report's folder), sorted by name; golden
/// stems beside the scenes, or under `goldens` at the same relative path.
pub fn discover(
    inputs: &[PathBuf],
    goldens: Option<&Path>,
    skip: Option<&Path>,
) -> Result<Vec<TestCase>, SuiteError> {
    let skip = skip.and_then(|s| std::fs::canonicalize(s).ok());
    let mut tests: Vec<TestCase> = Vec::new();
    for input in inputs {
        let meta = std::fs::metadata(input).map_err(|e| SuiteError::Input {
            path: input.clone(),
            message: format!("cannot read: {e}"),
        })?;
        let found = if meta.is_dir() {
            let mut scenes = Vec::new();
            walk(input, input, skip.as_deref(), &mut scenes)?;
            if scenes.is_empty() {
                return Err(SuiteError::Empty(crate::escape::path(input).to_string()));
            }
            scenes
        } else if meta.is_file() {
            let stem = input
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            vec![(stem, input.clone())]
        } else {
            return Err(SuiteError::Input {
                path: input.clone(),
                message: "neither a scene file nor a folder".into(),
            });
        };
        for (name, scene) in found {
            let golden_stem = match goldens {
                Some(dir) => dir.join(&name),
                None => scene.with_extension(""),
            };
            if let Some(other) = tests.iter().find(|t| t.name == name) {
                if other.scene == scene {
                    continue; // named twice
                }
                return Err(SuiteError::SameName {
                    name,
                    first: other.scene.clone(),
                    second: scene,
                });
            }
            tests.push(TestCase {
                name,
                scene,
                golden_stem,
            });
        }
    }
    tests.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(tests)
}

/// The `*.toml` files under `dir`, named relative to `root`.
fn walk(
    root: &Path,
    dir: &Path,
    skip: Option<&Path>,
    found: &mut Vec<(String, PathBuf)>,
) -> Result<(), SuiteError> {
    let entries = std::fs::read_dir(dir).map_err(|e| SuiteError::Input {
        path: dir.to_path_buf(),
        message: format!("cannot list the folder: {e}"),
    })?;
    let mut entries: Vec<_> = entries.filter_map(Result::ok).collect();
    entries.sort_by_key(|e| e.file_name());
    for entry in entries {
        let path = entry.path();
        let name = entry.file_name();
        let hidden = name.to_string_lossy().starts_with('.');
        // Links are not followed: a test is a file of the project.
        let Ok(kind) = entry.file_type() else {
            continue;
        };
        if kind.is_dir() {
            let skipped = skip.is_some_and(|s| std::fs::canonicalize(&path).is_ok_and(|p| p == s));
            if !hidden && !skipped {
                walk(root, &path, skip, found)?;
            }
        } else if kind.is_file() && !hidden && path.extension().is_some_and(|e| e == "toml") {
            let relative = path.strip_prefix(root).unwrap_or(&path).with_extension("");
            let name = relative
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect::<Vec<_>>()
                .join("/");
            found.push((name, path));
        }
    }
    Ok(())
}

/// The tests `options` select: those whose names contain a filter, then the shard's.
pub fn select(tests: Vec<TestCase>, options: &SuiteOptions) -> Vec<TestCase> {
    let filtered: Vec<TestCase> = tests
        .into_iter()
        .filter(|t| {
            options.filters.is_empty() || options.filters.iter().any(|f| t.name.contains(f))
        })
        .collect();
    let shard = options.shard.unwrap_or(Shard::ALL);
    shard
        .select(&filtered)
        .into_iter()
        .map(|(_, t)| t.clone())
        .collect()
}

/// Runs `tests` on `renderer`'s device: `progress(done, total, result)` after each. Writes the
/// report and the JUnit file when `options` ask for them.
pub fn run(
    renderer: &mut Renderer,
    tests: &[TestCase],
    options: &SuiteOptions,
    mut progress: impl FnMut(usize, usize, &TestResult),
) -> Result<SuiteRun, SuiteError> {
    let started = Instant::now();
    let report = match &options.report {
        Some(dir) => Some(report::Folder::create(dir)?),
        None => None,
    };
    let device = renderer.device().description();
    let driver_family = renderer.device().info.driver_family;
    let mut run = SuiteRun {
        device,
        driver_family,
        results: Vec::new(),
        blessed: Vec::new(),
        interrupted: false,
        seconds: 0.0,
    };
    for (index, test) in tests.iter().enumerate() {
        if crate::interrupt::requested() {
            run.interrupted = true;
            break;
        }
        let test_started = Instant::now();
        let mut result = run_one(renderer, test, options.bless, report.as_ref());
        result.seconds = test_started.elapsed().as_secs_f64();
        if result.verdict == Verdict::Blessed
            && let Some(golden) = &result.golden
        {
            run.blessed.push(golden.clone());
        }
        progress(index + 1, tests.len(), &result);
        run.results.push(result);
    }
    run.seconds = started.elapsed().as_secs_f64();
    if let Some(report) = &report {
        report.write_index(&run)?;
    }
    if let Some(path) = &options.junit {
        junit::write(path, &run)?;
    }
    Ok(run)
}

/// Where a test's golden is, or would be written, and in which format.
struct Golden {
    path: PathBuf,
    format: TargetFormat,
    exists: bool,
}

const EXTENSIONS: [(&str, TargetFormat); 2] =
    [("png", TargetFormat::Srgb8), ("exr", TargetFormat::Float32)];

/// The golden of `test` on driver `family`: the family's own (`stem.FAMILY.png`) where one exists
/// or the table asks for one, else the shared one (`stem.png`); its format from the file found,
/// else the table's `format`, else PNG.
fn find_golden(
    test: &TestCase,
    family: &str,
    expectations: &Expectations,
) -> Result<Golden, String> {
    let with = |suffix: &str, ext: &str| {
        let mut name = test
            .golden_stem
            .file_name()
            .map(|n| n.to_os_string())
            .unwrap_or_default();
        name.push(format!("{suffix}.{ext}"));
        test.golden_stem.with_file_name(name)
    };
    let existing = |suffix: &str| -> Vec<(PathBuf, TargetFormat)> {
        EXTENSIONS
            .iter()
            .map(|&(ext, format)| (with(suffix, ext), format))
            .filter(|(path, _)| path.is_file())
            .collect()
    };
    let own_suffix = format!(".{family}");
    let own = existing(&own_suffix);
    let (suffix, found) = if expectations.own_golden || !own.is_empty() {
        (own_suffix.as_str(), own)
    } else {
        ("", existing(""))
    };
    match found.as_slice() {
        [] => {
            let format = expectations.format.unwrap_or(TargetFormat::Srgb8);
            let ext = if format == TargetFormat::Float32 {
                "exr"
            } else {
                "png"
            };
            Ok(Golden {
                path: with(suffix, ext),
                format,
                exists: false,
            })
        }
        [(path, format)] => {
            if expectations.format.is_some_and(|f| f != *format) {
                return Err(format!(
                    "the golden {} is not in the format the [test] table names",
                    crate::escape::path(path)
                ));
            }
            Ok(Golden {
                path: path.clone(),
                format: *format,
                exists: true,
            })
        }
        [(a, _), (b, _), ..] => Err(format!(
            "two goldens, {} and {}: keep one",
            crate::escape::path(a),
            crate::escape::path(b)
        )),
    }
}

/// Runs one test; never fails (what goes wrong is the test's verdict).
fn run_one(
    renderer: &mut Renderer,
    test: &TestCase,
    bless: bool,
    report: Option<&report::Folder>,
) -> TestResult {
    let result = TestResult::new(test);
    let family = renderer.device().info.driver_family;
    let mut scene = match Scene::load(&test.scene) {
        Ok(scene) => scene,
        Err(e) => return result.verdict(Verdict::Error, e.to_string()),
    };
    let mut result = TestResult {
        warnings: scene.warnings.clone(),
        ..result
    };
    // The [test] table, read from the file the scene came from.
    let expectations = match crate::files::read(&test.scene, crate::files::SCENE)
        .map_err(|e| format!("{}: {e}", crate::escape::path(&test.scene)))
        .and_then(|bytes| {
            let text = String::from_utf8_lossy(&bytes);
            expect::read(&text, &test.scene, family)
        }) {
        Ok(e) => e,
        Err(e) => return result.verdict(Verdict::Error, e),
    };
    if let Some(why) = &expectations.skip {
        return result.verdict(Verdict::Skipped, format!("skipped on {family}: {why}"));
    }
    let stages = match crate::render::scene_stages(&mut scene) {
        Ok(stages) => stages,
        Err(crate::user_shader::UserShaderError::Compile(messages)) => {
            result.details = Some(messages);
            return result.verdict(
                Verdict::Error,
                format!(
                    "{}: its [shaders] did not compile (the messages are in the details)",
                    crate::escape::path(&test.scene)
                ),
            );
        }
        Err(other) => return result.verdict(Verdict::Error, other.to_string()),
    };
    let golden = match find_golden(test, family, &expectations) {
        Ok(golden) => golden,
        Err(e) => return result.verdict(Verdict::Error, e),
    };
    result.golden = Some(golden.path.clone());

    let options = RenderOptions::new(golden.format).with_user_stages(stages);
    let problems_before = renderer.device().instance.validation_log().problem_count();
    let rendered = match crate::tiles::render(renderer, &scene, options, None) {
        Ok(frame) => frame.color,
        Err(e) => return result.verdict(Verdict::Error, e.to_string()),
    };
    let problems = renderer.device().instance.validation_log().problem_count() - problems_before;
    if problems > 0 {
        return result.verdict(
            Verdict::Error,
            format!("the Vulkan validation layer reported {problems} message(s) while rendering it (on stderr)"),
        );
    }
    let text = png_text(renderer, &scene_chunk(&scene));
    let actual = match &rendered {
        Rendered::Srgb8(image) => (image.to_unit_float(), Units::SrgbEncoded),
        Rendered::Float(image) => (image.clone(), Units::Linear),
    };

    if !golden.exists {
        if bless {
            return blessed(result, &golden.path, &rendered, &text, "it had no golden");
        }
        if let Some(report) = report {
            result.actual = report.actual(&test.name, &rendered, &text);
        }
        let how = format!("vkshade test --bless {}", crate::escape::path(&test.scene));
        return result.verdict(
            Verdict::Fail,
            format!(
                "no golden: {} does not exist; `{how}` writes it from this render",
                crate::escape::path(&golden.path)
            ),
        );
    }
    let expected = match crate::image::read_any(&golden.path) {
        Ok(read) => read,
        Err(e) => return result.verdict(Verdict::Error, format!("the golden: {e}")),
    };
    let (expected_image, units) = match (expected.units, actual.1) {
        (Units::SrgbEncoded, Units::SrgbEncoded) | (Units::Linear, Units::Linear) => {
            (expected.image, actual.1)
        }
        _ => {
            return result.verdict(
                Verdict::Error,
                format!(
                    "the golden {} holds {} values but the render is {}",
                    crate::escape::path(&golden.path),
                    if expected.units == Units::Linear {
                        "linear float"
                    } else {
                        "8-bit"
                    },
                    if actual.1 == Units::Linear {
                        "linear float"
                    } else {
                        "8-bit"
                    },
                ),
            );
        }
    };
    let tolerance = match expectations.tolerance(units) {
        Ok(t) => t,
        Err(e) => return result.verdict(Verdict::Error, e),
    };
    let actual_image: FloatImage = actual.0;
    if (expected_image.width, expected_image.height) != (actual_image.width, actual_image.height) {
        let why = format!(
            "the golden is {}x{}, the render {}x{}",
            expected_image.width, expected_image.height, actual_image.width, actual_image.height
        );
        if bless {
            return blessed(result, &golden.path, &rendered, &text, &why);
        }
        if let Some(report) = report {
            result.actual = report.actual(&test.name, &rendered, &text);
        }
        return result.verdict(Verdict::Fail, why);
    }
    let comparison = match compare::compare(&expected_image, &actual_image, units, &tolerance) {
        Ok(c) => c,
        Err(e) => return result.verdict(Verdict::Error, e.to_string()),
    };
    let passed = comparison.passed();
    let reason = comparison.failures.join("; ");
    if !passed
        && !bless
        && let Some(report) = report
    {
        result.actual = report.actual(&test.name, &rendered, &text);
        result.triptych = report.triptych(&test.name, &expected_image, &actual_image, &comparison);
    }
    result.comparison = Some(comparison);
    if passed {
        return result.verdict(Verdict::Pass, "");
    }
    if bless {
        return blessed(result, &golden.path, &rendered, &text, &reason);
    }
    let reason = format!(
        "differs from {}: {reason}",
        crate::escape::path(&golden.path)
    );
    result.verdict(Verdict::Fail, reason)
}

/// Writes `rendered` over the golden at `path`, as `vkshade render` writes it.
fn blessed(
    result: TestResult,
    path: &Path,
    rendered: &Rendered,
    text: &[(&'static str, String)],
    why: &str,
) -> TestResult {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty())
        && let Err(e) = std::fs::create_dir_all(dir)
    {
        return result.verdict(
            Verdict::Error,
            format!(
                "{}: cannot create the folder: {e}",
                crate::escape::path(dir)
            ),
        );
    }
    let written = match rendered {
        Rendered::Srgb8(image) => write_png_with(path, image, text, PngCompression::default()),
        Rendered::Float(image) => write_exr(path, image),
    };
    match written {
        Ok(()) => result.verdict(
            Verdict::Blessed,
            format!("wrote {} ({why})", crate::escape::path(path)),
        ),
        Err(e) => result.verdict(Verdict::Error, e.to_string()),
    }
}
