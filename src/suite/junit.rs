//! The suite as JUnit XML (quick-junit), which GitHub Actions, GitLab and Jenkins read: one
//! `testsuite`, one `testcase` per scene; a mismatch or missing golden is a `failure`, a test
//! that could not run an `error`, both with the reason as their message.

use std::path::Path;
use std::time::Duration;

use quick_junit::{NonSuccessKind, Report, TestCase, TestCaseStatus, TestSuite};

use super::{SuiteError, SuiteRun, Verdict};

/// The report's XML.
pub fn xml(run: &SuiteRun) -> Result<String, String> {
    let mut suite = TestSuite::new("vkshade test");
    suite.set_time(Duration::from_secs_f64(run.seconds));
    suite.add_property(("device", run.device.as_str()));
    suite.add_property(("driver_family", run.driver_family));
    for r in &run.results {
        let mut status = match r.verdict {
            Verdict::Pass | Verdict::Blessed => TestCaseStatus::success(),
            Verdict::Skipped => {
                let mut s = TestCaseStatus::skipped();
                s.set_message(r.reason.as_str());
                s
            }
            Verdict::Fail | Verdict::Error => {
                let kind = if r.verdict == Verdict::Fail {
                    NonSuccessKind::Failure
                } else {
                    NonSuccessKind::Error
                };
                let mut s = TestCaseStatus::non_success(kind);
                s.set_message(r.reason.as_str());
                s.set_type(if r.verdict == Verdict::Fail {
                    "mismatch"
                } else {
                    "error"
                });
                let mut description = r.reason.clone();
                if let Some(c) = &r.comparison {
                    description += &format!("\n{c}");
                }
                if let Some(details) = &r.details {
                    description += &format!("\n{details}");
                }
                if let Some(golden) = &r.golden {
                    description += &format!("\ngolden: {}", golden.display());
                }
                for (what, file) in [("actual", &r.actual), ("difference", &r.triptych)] {
                    if let Some(file) = file {
                        description += &format!("\n{what}: {file} (in the report)");
                    }
                }
                s.set_description(description);
                s
            }
        };
        if r.verdict == Verdict::Blessed {
            status = TestCaseStatus::success();
        }
        let mut case = TestCase::new(r.name.as_str(), status);
        case.set_classname(classname(&r.name));
        case.set_time(Duration::from_secs_f64(r.seconds));
        if !r.warnings.is_empty() {
            case.set_system_err(r.warnings.join("\n"));
        }
        suite.add_test_case(case);
    }
    let mut report = Report::new("vkshade");
    report.set_time(Duration::from_secs_f64(run.seconds));
    report.add_test_suite(suite);
    report.to_string().map_err(|e| e.to_string())
}

/// `vkshade.shading` for the test `shading/toon`, `vkshade` for `sphere`: CI front ends group
/// test cases by class name.
fn classname(name: &str) -> String {
    match name.rsplit_once('/') {
        Some((folder, _)) => format!("vkshade.{}", folder.replace('/', ".")),
        None => "vkshade".to_string(),
    }
}

/// Writes the report to `path`, atomically.
pub fn write(path: &Path, run: &SuiteRun) -> Result<(), SuiteError> {
    let error = |message: String| SuiteError::Output {
        path: path.to_path_buf(),
        message,
    };
    let text = xml(run).map_err(error)?;
    crate::image::write_file(path, text.as_bytes()).map_err(|e| error(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::super::{TestResult, Verdict};
    use super::*;
    use std::path::PathBuf;

    fn result(name: &str, verdict: Verdict, reason: &str) -> TestResult {
        TestResult {
            name: name.into(),
            scene: PathBuf::from(format!("{name}.toml")),
            golden: Some(PathBuf::from(format!("{name}.png"))),
            verdict,
            reason: reason.into(),
            details: None,
            comparison: None,
            actual: None,
            triptych: None,
            warnings: Vec::new(),
            seconds: 0.25,
        }
    }

    #[test]
    fn one_testcase_per_test_with_the_reason_as_the_message() {
        let run = SuiteRun {
            device: "llvmpipe".into(),
            driver_family: "lavapipe",
            results: vec![
                result("a", Verdict::Pass, ""),
                result("sub/b", Verdict::Fail, "a blob of 9 <differing> pixels"),
                result("c", Verdict::Error, "did not compile"),
                result("d", Verdict::Skipped, "skipped on lavapipe: why"),
            ],
            blessed: Vec::new(),
            interrupted: false,
            seconds: 1.0,
        };
        let xml = xml(&run).unwrap();
        assert_eq!(xml.matches("<testcase ").count(), 4, "{xml}");
        assert!(xml.contains("tests=\"4\""), "{xml}");
        assert!(xml.contains("failures=\"1\""), "{xml}");
        assert!(xml.contains("errors=\"1\""), "{xml}");
        assert!(xml.contains("skipped=\"1\""), "{xml}");
        assert!(xml.contains("classname=\"vkshade.sub\""), "{xml}");
        assert!(
            xml.contains("message=\"a blob of 9 &lt;differing&gt; pixels\""),
            "{xml}"
        );
    }
}
