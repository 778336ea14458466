//! `grade --submissions`: a whole class, each student graded in a renderer process of its own
//! time budget, so that one student never spoils the others.
//!
//! The parent (this process) opens no device. It starts `vkshade grade --worker` (the renderer
//! process), hands it one submission at a time and waits at most `--time-limit` seconds for the
//! student's part of the work: compiling the GLSL, building the pipelines (lavapipe can take
//! minutes over a `float big[100000];`) and rendering the scenes (an endless loop never
//! finishes). Past the limit, or when the process dies (naga's recursion out of stack, a driver
//! crash), the process is killed — which stops the work, as lavapipe cannot cancel a draw —
//! that student's rows say why, and a new process grades the next student. vkshade's reference
//! renders do not count against a student's budget: a process renders each scene's reference
//! once, at its first student of that method, and keeps it. A process is also replaced after
//! `STUDENTS_PER_PROCESS` students, which frees the students' pipelines and modules (memory no
//! longer grows with the class).
//!
//! Messages are JSON lines: one [`Job`] per submission on the process's stdin, [`Report`]s on its
//! stdout (`Phase` as the work moves on, then `Done`). Its stderr is passed through, but for
//! the Rust runtime's stack-overflow lines, which become that student's "the compiler ran out of
//! stack".

use std::collections::HashMap;
use std::ffi::OsString;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::{Duration, Instant};

use anyhow::Context as _;
use serde::{Deserialize, Serialize};

use vkshade::grade::{self as g, GradeScene, HEATMAP_SCALE, Reference, Submission, csv_cell};
use vkshade::image::write_png;
use vkshade::render::Renderer;
use vkshade::shading::ShadingMethod;

use super::students::{GradeArgs, compile_stages, is_overflow_line};
use super::{SCHEMA, open_device, out, out_json};

/// How long vkshade's own reference renders of the scenes may take in a renderer process (not
/// counted against a student's budget; a backstop, not a budget).
const REFERENCE_BACKSTOP: Duration = Duration::from_secs(600);

/// How long a new renderer process may take to open the device and say it is ready.
const START_BACKSTOP: Duration = Duration::from_secs(300);

/// One student's result on one scene, a row of `grades.csv`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ClassRow {
    pub student: String,
    pub scene: String,
    pub passed: bool,
    pub rmse: Option<f64>,
    pub max_abs: Option<f64>,
    pub hint: Option<String>,
    /// Why the student's stages could not be graded at all (compile or interface errors, a
    /// budget spent, a crash).
    pub error: Option<String>,
}

/// What `grade --submissions` writes as grades.json.
#[derive(Serialize)]
struct ClassReport<'a> {
    schema: u32,
    shard: String,
    students: usize,
    passed: usize,
    /// Each student's time budget, seconds.
    time_limit_s: u64,
    /// Renderer processes started (one more after each student that spent its budget or
    /// crashed one, and every `STUDENTS_PER_PROCESS` students).
    processes: usize,
    rows: &'a [ClassRow],
}

/// A path on the pipe: its bytes, whatever they are (a folder name need not be UTF-8).
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Wire(Vec<u8>);

impl Wire {
    fn of(path: &Path) -> Wire {
        Wire(path.as_os_str().as_encoded_bytes().to_vec())
    }

    #[cfg(unix)]
    fn path(&self) -> PathBuf {
        use std::os::unix::ffi::OsStringExt;
        PathBuf::from(OsString::from_vec(self.0.clone()))
    }

    #[cfg(not(unix))]
    fn path(&self) -> PathBuf {
        PathBuf::from(String::from_utf8_lossy(&self.0).into_owned())
    }
}

/// One submission, handed to a renderer process.
#[derive(Serialize, Deserialize)]
struct Job {
    student: String,
    vertex: Option<Wire>,
    fragment: Option<Wire>,
    /// Where a failing scene's picture goes.
    pictures: Wire,
}

/// Where a renderer process is in a student's work.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Phase {
    /// vkshade's reference renders (not the student's budget).
    Reference,
    /// The student's GLSL and pipelines.
    Compile,
    /// The student's renders.
    Gpu,
}

/// A renderer process's result for one student.
#[derive(Serialize, Deserialize)]
struct Outcome {
    rows: Vec<ClassRow>,
    /// The device may still run the student's work (a GPU timeout, a lost device): end this
    /// process.
    replace: bool,
    /// The validation layer reported something during this student's work.
    validation: Option<String>,
}

/// What a renderer process says on stdout.
#[derive(Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Report {
    Ready { device: String },
    Failed { error: String },
    Phase { phase: Phase },
    Done { outcome: Outcome },
}

fn failed_rows(student: &str, scenes: &[GradeScene], error: &str) -> Vec<ClassRow> {
    scenes
        .iter()
        .map(|s| ClassRow {
            student: student.to_string(),
            scene: s.name.clone(),
            passed: false,
            rmse: None,
            max_abs: None,
            hint: None,
            error: Some(error.to_string()),
        })
        .collect()
}

/// The scenes `--scenes` names, or the built-in ones.
fn scenes(args: &GradeArgs) -> anyhow::Result<Vec<GradeScene>> {
    Ok(match &args.scenes {
        Some(dir) => g::scenes_in(dir)?,
        None => g::builtin_scenes(),
    })
}

// ---------------------------------------------------------------- the renderer process's side

/// `vkshade grade --worker`: grades the submissions handed in on stdin, one at a time.
pub fn worker(args: &GradeArgs) -> anyhow::Result<()> {
    let mut stdout = std::io::stdout().lock();
    let mut send = |report: &Report| -> bool {
        let Ok(mut line) = serde_json::to_vec(report) else {
            return false;
        };
        line.push(b'\n');
        stdout
            .write_all(&line)
            .and_then(|()| stdout.flush())
            .is_ok()
    };
    let opened = (|| -> anyhow::Result<_> {
        let scenes = scenes(args)?;
        let device = open_device(args.device.as_deref())?;
        // The parent's budget decides; this is the same limit, one second later.
        device.set_submit_timeout(Duration::from_secs(args.time_limit + 1));
        let renderer = Renderer::new(&device)?;
        Ok((scenes, renderer))
    })();
    let (scenes, mut renderer) = match opened {
        Ok(opened) => opened,
        Err(error) => {
            send(&Report::Failed {
                error: super::one_line(&error),
            });
            return Ok(());
        }
    };
    let device = renderer.device().clone();
    if !send(&Report::Ready {
        device: device.description(),
    }) {
        return Ok(());
    }
    let mut references: HashMap<(usize, ShadingMethod), Result<Reference, String>> = HashMap::new();
    for line in std::io::stdin().lock().lines() {
        let Ok(line) = line else { break };
        let Ok(job) = serde_json::from_str::<Job>(&line) else {
            break;
        };
        let problems_before = device.instance.validation_log().problem_count();
        let outcome = grade_one(
            args,
            &job,
            &scenes,
            &mut renderer,
            &mut references,
            &mut send,
        );
        let log = device.instance.validation_log();
        let validation = (log.problem_count() > problems_before).then(|| {
            format!(
                "the Vulkan validation layer reported {} problem(s) while grading {} (see above)",
                log.problem_count() - problems_before,
                job.student
            )
        });
        let (rows, replace) = outcome;
        if !send(&Report::Done {
            outcome: Outcome {
                rows,
                replace,
                validation,
            },
        }) {
            break;
        }
    }
    Ok(())
}

/// Grades one submission: its rows, and whether this process must end after it.
fn grade_one(
    args: &GradeArgs,
    job: &Job,
    scenes: &[GradeScene],
    renderer: &mut Renderer,
    references: &mut HashMap<(usize, ShadingMethod), Result<Reference, String>>,
    send: &mut dyn FnMut(&Report) -> bool,
) -> (Vec<ClassRow>, bool) {
    send(&Report::Phase {
        phase: Phase::Compile,
    });
    // The compiler's first message goes into the report, not onto the terminal.
    let vertex = job.vertex.as_ref().map(Wire::path);
    let fragment = job.fragment.as_ref().map(Wire::path);
    let stages = compile_stages(
        vertex.as_deref(),
        fragment.as_deref(),
        args.pipeline,
        |path, message| {
            let first = message.lines().next().unwrap_or_default().to_string();
            anyhow::anyhow!(
                "{}: the shader did not compile: {first}",
                vkshade::escape::path(path)
            )
        },
    );
    let stages = match stages {
        Ok(stages) => stages,
        Err(error) => {
            return (
                failed_rows(&job.student, scenes, &super::one_line(&error)),
                false,
            );
        }
    };
    let method = stages.method;
    if (0..scenes.len()).any(|i| !references.contains_key(&(i, method))) {
        send(&Report::Phase {
            phase: Phase::Reference,
        });
        for (i, scene) in scenes.iter().enumerate() {
            references.entry((i, method)).or_insert_with(|| {
                Reference::new(renderer, scene, method).map_err(|e| e.to_string())
            });
        }
    }
    // Building the student's pipelines is compiling (lavapipe compiles at pipeline creation).
    send(&Report::Phase {
        phase: Phase::Compile,
    });
    for i in 0..scenes.len() {
        if let Some(Ok(reference)) = references.get(&(i, method)) {
            // An error here is the scene's, and is met again below.
            let _ = renderer.prepare(&reference.scene, Reference::student_options(stages));
        }
    }
    send(&Report::Phase { phase: Phase::Gpu });
    // The student's files, for the line a hint points at (the lighting stage first).
    let mut files: Vec<PathBuf> = fragment.iter().chain(&vertex).cloned().collect();
    if method == vkshade::shading::ShadingMethod::Gouraud {
        files.reverse();
    }
    let sources: Vec<(String, String)> = files
        .iter()
        .filter_map(|p| {
            let text = vkshade::files::read_to_string(p, vkshade::files::GLSL).ok()?;
            let name = p.file_name()?.to_string_lossy().into_owned();
            Some((name, text))
        })
        .collect();
    let sources: Vec<(&str, &str)> = sources
        .iter()
        .map(|(n, t)| (n.as_str(), t.as_str()))
        .collect();
    let mut rows = Vec::new();
    let mut replace = false;
    let pictures = job.pictures.path();
    for (i, scene) in scenes.iter().enumerate() {
        let reference = match references.get_mut(&(i, method)) {
            Some(Ok(reference)) => reference,
            Some(Err(error)) => {
                rows.extend(failed_rows(
                    &job.student,
                    std::slice::from_ref(scene),
                    error,
                ));
                continue;
            }
            None => unreachable!("every scene's reference was made above"),
        };
        match g::grade_against(renderer, scene, reference, stages) {
            Ok(mut result) => {
                if let Some(hint) = &mut result.hint {
                    hint.locate(&sources);
                }
                let mut error = None;
                if !result.passed
                    && let Err(e) = write_picture(&pictures, &result)
                {
                    error = Some(format!("the difference picture was not written: {e:#}"));
                }
                rows.push(ClassRow {
                    student: job.student.clone(),
                    scene: result.name.clone(),
                    passed: result.passed,
                    rmse: Some(result.stats.rmse),
                    max_abs: Some(result.stats.max_abs),
                    hint: result.hint.as_ref().map(|h| h.to_string()),
                    error,
                });
            }
            Err(error) => {
                // A GPU fault on one student's shader is that student's result; the device may
                // still be busy with it, so this process ends after it.
                replace = true;
                rows.extend(failed_rows(
                    &job.student,
                    std::slice::from_ref(scene),
                    &error.to_string(),
                ));
            }
        }
    }
    (rows, replace)
}

fn write_picture(dir: &Path, result: &g::SceneGrade) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot create the folder", vkshade::escape::path(dir)))?;
    let picture = vkshade::image::compare::triptych(
        &result.expected,
        &result.actual,
        &result.stats,
        HEATMAP_SCALE,
    )?;
    write_png(
        &dir.join(format!("{}-difference.png", result.name)),
        &picture,
        &[],
    )?;
    Ok(())
}

// ---------------------------------------------------------------------------- the parent's side

/// A running renderer process.
struct Running {
    child: Child,
    stdin: ChildStdin,
    reports: Receiver<Option<Report>>,
    /// Its stderr said that a thread overflowed its stack.
    overflowed: Arc<AtomicBool>,
    stderr: Option<std::thread::JoinHandle<()>>,
    /// Students it has graded.
    graded: usize,
}

impl Running {
    /// Ends the process (killed if it still runs) and waits for it and its stderr; how it ended.
    fn end(mut self) -> String {
        drop(self.stdin);
        let _ = self.child.kill();
        let status = self.child.wait();
        if let Some(stderr) = self.stderr.take() {
            let _ = stderr.join();
        }
        match status {
            Ok(status) => status.to_string(),
            Err(e) => e.to_string(),
        }
    }
}

/// The renderer processes of a class: one at a time, replaced as the module's doc says.
struct Pool {
    program: PathBuf,
    args: Vec<OsString>,
    limit: Duration,
    per_process: usize,
    running: Option<Running>,
    /// Processes started.
    started: usize,
}

impl Pool {
    fn spawn(&mut self) -> anyhow::Result<Running> {
        let mut child = Command::new(&self.program)
            .args(&self.args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .with_context(|| {
                format!(
                    "cannot start a renderer process ({})",
                    self.program.display()
                )
            })?;
        self.started += 1;
        let (Some(stdin), Some(stdout), Some(stderr)) =
            (child.stdin.take(), child.stdout.take(), child.stderr.take())
        else {
            let _ = child.kill();
            let _ = child.wait();
            anyhow::bail!("a renderer process started without its pipes");
        };
        let (sender, reports) = channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let report = line.ok().and_then(|l| serde_json::from_str(&l).ok());
                let last = report.is_none();
                if sender.send(report).is_err() || last {
                    break;
                }
            }
            let _ = sender.send(None);
        });
        let overflowed = Arc::new(AtomicBool::new(false));
        let flag = overflowed.clone();
        let stderr = std::thread::spawn(move || {
            let mut stderr = BufReader::new(stderr);
            let mut line = Vec::new();
            while let Ok(n) = stderr.read_until(b'\n', &mut line) {
                if n == 0 {
                    break;
                }
                if is_overflow_line(&line) {
                    flag.store(true, Ordering::SeqCst);
                } else if !line.trim_ascii().is_empty() {
                    let _ = std::io::stderr().write_all(&line);
                }
                line.clear();
            }
        });
        let running = Running {
            child,
            stdin,
            reports,
            overflowed,
            stderr: Some(stderr),
            graded: 0,
        };
        match running.reports.recv_timeout(START_BACKSTOP) {
            Ok(Some(Report::Ready { .. })) => Ok(running),
            Ok(Some(Report::Failed { error })) => {
                running.end();
                anyhow::bail!("{error}")
            }
            _ => {
                let how = running.end();
                anyhow::bail!("a renderer process ended before it was ready ({how}; see above)")
            }
        }
    }

    /// Grades `job` in the running process (a new one if none runs): the student's rows, or why
    /// the student could not be graded (the budget spent, a crash). An error is the whole run's
    /// (no renderer process can start).
    fn grade(&mut self, job: &Job) -> anyhow::Result<Result<Outcome, String>> {
        let mut running = match self.running.take() {
            Some(running) => running,
            None => self.spawn()?,
        };
        let mut line = serde_json::to_vec(job)?;
        line.push(b'\n');
        if running
            .stdin
            .write_all(&line)
            .and_then(|()| running.stdin.flush())
            .is_err()
        {
            // It had ended: once more with a new one.
            running.end();
            running = self.spawn()?;
            running.stdin.write_all(&line)?;
            running.stdin.flush()?;
        }
        let seconds = self.limit.as_secs();
        let mut phase = Phase::Compile;
        let mut spent = Duration::ZERO;
        let mut since = Instant::now();
        loop {
            let wait = match phase {
                Phase::Reference => REFERENCE_BACKSTOP.saturating_sub(since.elapsed()),
                _ => self.limit.saturating_sub(spent + since.elapsed()),
            };
            match running.reports.recv_timeout(wait) {
                Ok(Some(Report::Phase { phase: next })) => {
                    if phase != Phase::Reference {
                        spent += since.elapsed();
                    }
                    (phase, since) = (next, Instant::now());
                }
                Ok(Some(Report::Done { outcome })) => {
                    running.graded += 1;
                    if outcome.replace || running.graded >= self.per_process {
                        running.end();
                    } else {
                        self.running = Some(running);
                    }
                    return Ok(Ok(outcome));
                }
                Err(RecvTimeoutError::Timeout) => {
                    running.end();
                    return Ok(Err(match phase {
                        Phase::Compile => format!("did not compile in {seconds} s"),
                        Phase::Gpu => format!("the GPU did not finish in {seconds} s"),
                        Phase::Reference => format!(
                            "vkshade's reference renders did not finish in {} s",
                            REFERENCE_BACKSTOP.as_secs()
                        ),
                    }));
                }
                Ok(_) | Err(RecvTimeoutError::Disconnected) => {
                    let overflowed = running.overflowed.clone();
                    let how = running.end();
                    return Ok(Err(if overflowed.load(Ordering::SeqCst) {
                        "the compiler ran out of stack".to_string()
                    } else {
                        match phase {
                            Phase::Compile => format!("the compiler crashed ({how})"),
                            _ => format!("the renderer process crashed while rendering ({how})"),
                        }
                    }));
                }
            }
        }
    }
}

impl Drop for Pool {
    fn drop(&mut self) {
        if let Some(running) = self.running.take() {
            running.end();
        }
    }
}

/// The arguments of a renderer process for `args`.
fn worker_args(args: &GradeArgs) -> Vec<OsString> {
    let mut list: Vec<OsString> = vec!["grade".into(), "--worker".into()];
    list.push("--time-limit".into());
    list.push(args.time_limit.to_string().into());
    if let Some(device) = &args.device {
        list.push("--device".into());
        list.push(device.into());
    }
    if let Some(pipeline) = args.pipeline {
        use clap::ValueEnum as _;
        if let Some(value) = pipeline.to_possible_value() {
            list.push("--pipeline".into());
            list.push(value.get_name().into());
        }
    }
    if let Some(scenes) = &args.scenes {
        list.push("--scenes".into());
        list.push(scenes.into());
    }
    list
}

/// `grade --submissions DIR`: every student's stages on every scene, each student in a renderer
/// process within its time budget.
pub fn grade_class(args: &GradeArgs, dir: &Path) -> anyhow::Result<()> {
    // A course's reference solution is graded against by a single student's `grade` only: the
    // renderer processes grade against vkshade's stages.
    if let Some(scenes) = &args.scenes {
        for name in [
            g::exercise::REFERENCE_FRAGMENT,
            g::exercise::REFERENCE_VERTEX,
        ] {
            let reference = scenes.join(name);
            if reference.exists() {
                anyhow::bail!(
                    "{}: --submissions grades against vkshade's own stages, not a reference solution (grade one student with --scenes and --frag/--vert, or move {name} out of the folder)",
                    vkshade::escape::path(&reference)
                );
            }
        }
    }
    let submissions = g::submissions_in(dir, Some(&args.output))?;
    let shard = args.shard.unwrap_or(vkshade::shard::Shard::ALL);
    let scenes = scenes(args)?;
    let (json_name, csv_name) = (
        shard.file_name("grades", "json"),
        shard.file_name("grades", "csv"),
    );
    // The summaries are written after all the grading: a folder in their place is refused now.
    for name in [&json_name, &csv_name] {
        let path = args.output.join(name);
        if std::fs::symlink_metadata(&path).is_ok_and(|m| !m.is_file()) {
            anyhow::bail!(
                "{}: exists and is not a regular file, so the grades cannot be written there",
                vkshade::escape::path(&path)
            );
        }
    }
    let pictures = args.output.join("pictures");
    let mut pool = Pool {
        program: std::env::current_exe().context("cannot find vkshade's own program")?,
        args: worker_args(args),
        limit: Duration::from_secs(args.time_limit),
        per_process: args.students_per_process.max(1),
        running: None,
        started: 0,
    };
    let mut rows = Vec::new();
    let mut validation = Vec::new();
    let mut passed_students = 0;
    let mine: Vec<(usize, &Submission)> = shard.select(&submissions);
    for (_, submission) in &mine {
        let student = &submission.student;
        let outcome = match &submission.problem {
            Some(problem) => Err(problem.clone()),
            None => pool.grade(&Job {
                student: student.clone(),
                vertex: submission.vertex.as_deref().map(Wire::of),
                fragment: submission.fragment.as_deref().map(Wire::of),
                pictures: Wire::of(&pictures.join(student)),
            })?,
        };
        let all = match outcome {
            Ok(outcome) => {
                validation.extend(outcome.validation);
                // Stages that did not compile or fit the interface: no scene was rendered.
                let not_graded = outcome
                    .rows
                    .iter()
                    .all(|r| r.rmse.is_none())
                    .then(|| outcome.rows.first().and_then(|r| r.error.clone()))
                    .flatten();
                let all = !outcome.rows.is_empty() && outcome.rows.iter().all(|r| r.passed);
                rows.extend(outcome.rows);
                if let Some(error) = not_graded {
                    if !args.json {
                        out(&format!("{student}: not graded: {error}"));
                    }
                    continue;
                }
                all
            }
            Err(error) => {
                if !args.json {
                    out(&format!("{student}: not graded: {error}"));
                }
                rows.extend(failed_rows(student, &scenes, &error));
                continue;
            }
        };
        passed_students += usize::from(all);
        if !args.json && !args.quiet {
            let verdict = if all { "PASS" } else { "FAIL" };
            out(&format!("{verdict} {student}"));
        }
    }
    drop(pool.running.take().map(Running::end));
    if let Some(first) = validation.first() {
        anyhow::bail!("{first}");
    }
    std::fs::create_dir_all(&args.output)
        .with_context(|| format!("{}: cannot create the folder", args.output.display()))?;
    let report = ClassReport {
        schema: SCHEMA,
        shard: shard.to_string(),
        students: mine.len(),
        passed: passed_students,
        time_limit_s: args.time_limit,
        processes: pool.started,
        rows: &rows,
    };
    vkshade::image::write_file(
        &args.output.join(&json_name),
        serde_json::to_string_pretty(&report)?.as_bytes(),
    )?;
    vkshade::image::write_file(&args.output.join(&csv_name), class_csv(&rows).as_bytes())?;
    if args.json {
        out_json(&report)?;
    } else if !args.quiet {
        out(&format!(
            "{passed_students} of {} student(s) pass every scene; {csv_name} and {json_name} in {}",
            mine.len(),
            args.output.display()
        ));
    }
    Ok(())
}

/// `grades.csv`: one line per student and scene; text fields quoted, and kept from being read
/// as formulas ([`csv_cell`]).
fn class_csv(rows: &[ClassRow]) -> String {
    let number = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.6e}"));
    let mut out = String::from("student,scene,passed,rmse,max_abs,hint,error\n");
    for r in rows {
        out += &format!(
            "{},{},{},{},{},{},{}\n",
            csv_cell(&r.student),
            csv_cell(&r.scene),
            r.passed,
            number(r.rmse),
            number(r.max_abs),
            csv_cell(r.hint.as_deref().unwrap_or("")),
            csv_cell(r.error.as_deref().unwrap_or(""))
        );
    }
    out
}
