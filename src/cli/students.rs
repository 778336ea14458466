//! Students' shaders: `render --frag/--vert`, and `vkshade grade` of one student's shaders.

use std::path::{Path, PathBuf};

use anyhow::Context as _;

use std::io::Write as _;
use vkshade::grade::{self as g, HEATMAP_SCALE, PASS_MAX_ABS, PASS_RMSE};
use vkshade::image::write_png;
use vkshade::render::Renderer;
use vkshade::scene::Scene;

use vkshade::gpu::shaders::ShaderStage;
use vkshade::user_shader::{StageOverrides, StudentPipeline, UserShader, UserShaderError};

use super::{SCHEMA, check_validation, open_device, out, out_json, usage_error};

/// `--frag` / `--vert`: a student's stages in place of vkshade's.
#[derive(clap::Args)]
pub struct StudentShaderArgs {
    /// Your fragment shader (GLSL), compiled at run time against docs/shader-interface.md. It
    /// replaces fragment_lit.frag, and every object is drawn with Phong shading (fragment-lit);
    /// with --pipeline gouraud it replaces vertex_lit.frag instead.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["shading", "aov"])]
    frag: Option<PathBuf>,
    /// Your vertex shader (GLSL). With --frag it replaces fragment_lit.vert (Phong shading);
    /// alone it replaces vertex_lit.vert and every object is drawn with Gouraud shading.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["shading", "aov"])]
    vert: Option<PathBuf>,
    /// Which pipeline --frag/--vert replace stages of: phong (fragment_lit.vert + .frag) or
    /// gouraud (vertex_lit.vert + .frag). Default: phong with --frag, gouraud with --vert alone.
    #[arg(long, value_enum, value_name = "PIPELINE")]
    pipeline: Option<StudentPipeline>,
}

/// Compiles the student's stages (or, without `--frag`/`--vert`, the scene's own `[shaders]`)
/// and forces every object of `scene` to their method.
pub fn student_stages(
    subcommand: &str,
    args: &StudentShaderArgs,
    scene: &mut Scene,
) -> anyhow::Result<Option<StageOverrides>> {
    let stages = compile_student(
        subcommand,
        args.vert.as_deref(),
        args.frag.as_deref(),
        args.pipeline,
    )?;
    match &stages {
        Some(stages) => scene.override_with(Some(stages.method), None, None),
        None => return scene_stages(scene),
    }
    Ok(stages)
}

/// Compiles the scene's own stages (its `[shaders]` table), if it names any, and forces every
/// object to their method; a compile error prints as a compiler's before the one-line error.
pub fn scene_stages(scene: &mut Scene) -> anyhow::Result<Option<StageOverrides>> {
    vkshade::render::scene_stages(scene).map_err(|e| match e {
        UserShaderError::Compile(message) => {
            let _ = writeln!(std::io::stderr(), "{message}");
            anyhow::anyhow!("{}: its [shaders] did not compile", scene.label())
        }
        other => anyhow::anyhow!("{}", other.to_string().replacen(": error: ", ": ", 1)),
    })
}

/// Compiles `vert` and `frag`; a compile error prints as a compiler's (`file:line:col: error: …`
/// with the source line) before the one-line error.
fn compile_student(
    subcommand: &str,
    vert: Option<&Path>,
    frag: Option<&Path>,
    pipeline: Option<StudentPipeline>,
) -> anyhow::Result<Option<StageOverrides>> {
    if vert.is_none() && frag.is_none() && pipeline.is_some() {
        usage_error(
            subcommand,
            "--pipeline says which pipeline --frag/--vert replace: name a shader too",
        );
    }
    if vert.is_none() && frag.is_none() {
        return Ok(None);
    }
    for (path, stage) in [(vert, "--vert"), (frag, "--frag")] {
        if let Some(path) = path {
            compiles_without_crashing(path, stage)?;
        }
    }
    let stages = compile_stages(vert, frag, pipeline, |path, message| {
        let _ = writeln!(std::io::stderr(), "{message}");
        anyhow::anyhow!("{}: the shader did not compile", path.display())
    })?;
    Ok(Some(stages))
}

/// Fails when compiling `path` (as the stage `flag` names) would end the process: naga's parser
/// and lowering recurse once per level of an expression, so a chain of 400 000 `+` or `-`, or
/// brackets nested past what the compiler's 256 MiB stack holds, overflow it, and a stack
/// overflow aborts a Rust process whatever its threads do. So the stage is compiled first in a
/// child process (`grade --compile-only`, no device), and only when that ends normally here:
/// the same compile on the same stack never overflows here then.
fn compiles_without_crashing(path: &Path, flag: &str) -> anyhow::Result<()> {
    let program = std::env::current_exe().context("cannot find vkshade's own program")?;
    let output = std::process::Command::new(program)
        .args(["grade", "--compile-only", flag])
        .arg(path)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .output()
        .context("cannot start the compiler's process")?;
    if output.status.code().is_some() {
        return Ok(());
    }
    let overflowed = output.stderr.split(|b| *b == b'\n').any(is_overflow_line);
    if overflowed {
        anyhow::bail!(
            "{}: the compiler ran out of stack (an expression nested or chained too deep: split it with local variables)",
            vkshade::escape::path(path)
        );
    }
    anyhow::bail!(
        "{}: the compiler crashed ({})",
        vkshade::escape::path(path),
        output.status
    )
}

/// `grade --compile-only`: compiles the stages and says nothing; only whether the process ends
/// normally matters ([`compiles_without_crashing`]).
pub(super) fn compile_only(args: &GradeArgs) {
    if let Some(vert) = &args.vert {
        let _ = UserShader::compile(vert, ShaderStage::Vertex);
    }
    if let Some(frag) = &args.frag {
        let _ = UserShader::compile(frag, ShaderStage::Fragment);
    }
}

/// Compiles `vert` and/or `frag` and checks them against the pipeline
/// [`StudentPipeline::of`] picks; a compile error becomes `compile_error(file, messages)`, an
/// interface error one line naming the file.
pub(super) fn compile_stages(
    vert: Option<&Path>,
    frag: Option<&Path>,
    pipeline: Option<StudentPipeline>,
    compile_error: impl Fn(&Path, String) -> anyhow::Error,
) -> anyhow::Result<StageOverrides> {
    let compile = |path: &Path, stage| {
        UserShader::compile(path, stage).map_err(|e| match e {
            UserShaderError::Compile(message) => compile_error(path, message),
            other => anyhow::anyhow!("{other}"),
        })
    };
    let vertex = vert.map(|p| compile(p, ShaderStage::Vertex)).transpose()?;
    let fragment = frag
        .map(|p| compile(p, ShaderStage::Fragment))
        .transpose()?;
    let method = StudentPipeline::of(pipeline, fragment.is_some()).method();
    // An interface error already names the file: no "vkshade: error: file: error:" twice.
    StageOverrides::new(method, vertex.as_ref(), fragment.as_ref())
        .map_err(|e| anyhow::anyhow!("{}", e.to_string().replacen(": error: ", ": ", 1)))
}

/// Students graded by one renderer process before a new one takes over (default).
pub const STUDENTS_PER_PROCESS: usize = 32;

/// Whether a line of a renderer process's stderr is the Rust runtime's report of a stack
/// overflow.
pub fn is_overflow_line(line: &[u8]) -> bool {
    let line = String::from_utf8_lossy(line);
    line.contains("has overflowed its stack")
        || line.contains("fatal runtime error: stack overflow")
}

#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("stages").required(true).multiple(true).args(["frag", "vert", "submissions", "worker", "normals"])))]
pub struct GradeArgs {
    /// Your fragment shader: graded against fragment_lit.frag (Phong shading), or with
    /// --pipeline gouraud against vertex_lit.frag.
    #[arg(long, value_name = "FILE")]
    frag: Option<PathBuf>,
    /// Your vertex shader: with --frag against fragment_lit.vert; alone against vertex_lit.vert
    /// (Gouraud shading).
    #[arg(long, value_name = "FILE")]
    vert: Option<PathBuf>,
    /// Which pipeline your stages replace stages of: phong or gouraud (default: phong with
    /// --frag, gouraud with --vert alone).
    #[arg(long, value_enum, value_name = "PIPELINE")]
    pub(super) pipeline: Option<StudentPipeline>,
    /// Grade on the *.toml scenes of this folder instead of the built-in ones (scenes/grade/);
    /// a reference.frag and/or reference.vert in it (a course's reference solution) is then
    /// what your stages are compared with, in place of vkshade's (docs/exercises.md).
    #[arg(long, value_name = "DIR")]
    pub(super) scenes: Option<PathBuf>,
    /// The exercise to grade (docs/exercises.md): flat, phong, gouraud, two-sided, spot or
    /// toon. Default: phong with --frag, gouraud with --vert alone.
    #[arg(long, value_name = "NAME", conflicts_with_all = ["scenes", "submissions", "pipeline"],
          value_parser = clap::builder::PossibleValuesParser::new(g::exercise::BUILTIN.iter().map(|e| e.name)))]
    exercise: Option<String>,
    /// The vertex-normals exercise: an OBJ with your vertex normals (its vn lines), graded against
    /// the notes' average of the unit face normals (docs/exercises.md, "Vertex normals").
    #[arg(long, value_name = "OBJ", conflicts_with_all = ["frag", "vert", "scenes", "submissions", "exercise", "pipeline"])]
    pub(super) normals: Option<PathBuf>,
    /// Where the difference images of failing scenes go (created when needed).
    #[arg(
        short,
        long,
        visible_alias = "out",
        value_name = "DIR",
        default_value = "grade-out"
    )]
    pub(super) output: PathBuf,
    /// Pick the Vulkan device whose name contains this (case-insensitive).
    #[arg(long, value_name = "NAME")]
    pub(super) device: Option<String>,
    /// Print the results as JSON.
    #[arg(long)]
    pub(super) json: bool,
    /// Print nothing but the verdicts' failures and errors.
    #[arg(short, long)]
    pub(super) quiet: bool,
    /// Grade a whole class: every sub-folder of DIR is one student's submission (its .frag
    /// and/or .vert: the student's own regular files, no link out of the folder), each graded
    /// in a renderer process within --time-limit; writes -o DIR/grades.csv and grades.json
    /// (with --shard I/N: grades-I-of-N.csv and .json) with every student's result per scene,
    /// and a failing student's pictures in DIR/pictures/STUDENT/. A broken, endless or crashing
    /// submission is that student's rows, and the others go on.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["frag", "vert"])]
    pub(super) submissions: Option<PathBuf>,
    /// With --submissions: grade only shard I of N of them (submission k goes to shard k mod
    /// N): I/N, env/N or env (docs/cluster.md).
    #[arg(long, value_name = "I/N", value_parser = super::parse_shard, requires = "submissions")]
    pub(super) shard: Option<vkshade::shard::Shard>,
    /// With --submissions: the seconds each student's compile, pipelines and renders may take
    /// (vkshade's reference renders not counted); past it the student's rows say "did not
    /// compile in N s" or "the GPU did not finish in N s", and the next student is graded by a
    /// new renderer process.
    #[arg(long, value_name = "SECONDS", default_value_t = 120,
          value_parser = clap::value_parser!(u64).range(1..=3600))]
    pub(super) time_limit: u64,
    /// Run as the renderer process of --submissions (its submissions on stdin; grade starts it).
    #[arg(long, hide = true, conflicts_with_all = ["frag", "vert", "submissions"])]
    pub(super) worker: bool,
    /// Compile --frag and --vert and say nothing (whether it crashes is what matters).
    #[arg(long, hide = true, conflicts_with_all = ["submissions", "worker"])]
    pub(super) compile_only: bool,
    /// Students graded by one renderer process before a new one takes over.
    #[arg(long, hide = true, default_value_t = STUDENTS_PER_PROCESS)]
    pub(super) students_per_process: usize,
}

/// What `vkshade grade --json` prints.
#[derive(serde::Serialize)]
struct GradeReport<'a> {
    schema: u32,
    passed: bool,
    method: &'static str,
    replaces: Vec<&'static str>,
    tolerance: Tolerance,
    scenes: Vec<SceneReport<'a>>,
}

#[derive(serde::Serialize)]
struct Tolerance {
    max_abs: f64,
    rmse: f64,
}

#[derive(serde::Serialize)]
struct SceneReport<'a> {
    scene: &'a str,
    tests: &'a str,
    passed: bool,
    rmse: f64,
    max_abs: f64,
    mean_abs: f64,
    worst: [u32; 2],
    expected_at_worst: [f32; 3],
    actual_at_worst: [f32; 3],
    heatmap: Option<String>,
    signed_difference: Option<String>,
    hint: Option<String>,
    /// The hint's concept (`grade::Concept::name`).
    concept: Option<&'static str>,
    /// NaN or infinite pixels of yours: how many, and the first.
    non_finite: Option<NonFiniteReport>,
}

#[derive(serde::Serialize)]
struct NonFiniteReport {
    count: usize,
    first: [u32; 2],
}

/// Where a failing scene's signed difference image goes.
fn signed_path(dir: &Path, scene: &str) -> PathBuf {
    dir.join(format!("{scene}-signed.png"))
}

/// What `vkshade grade --json` prints when grading could not run (a shader that does not
/// compile or fit the interface, a missing file, a GPU fault).
#[derive(serde::Serialize)]
pub(super) struct GradeErrorReport {
    pub(super) schema: u32,
    pub(super) passed: bool,
    pub(super) error: String,
}

/// Some vertex normals are wrong (the report is printed).
#[derive(Debug, thiserror::Error)]
#[error("{wrong} of {vertices} vertex normal(s) are wrong")]
pub(super) struct NormalsFailed {
    wrong: usize,
    vertices: usize,
}

/// What `vkshade grade --normals OBJ --json` prints.
#[derive(serde::Serialize)]
struct NormalsReport<'a> {
    schema: u32,
    passed: bool,
    file: String,
    tolerance_deg: f64,
    tolerance_length: f64,
    vertices: usize,
    wrong: usize,
    worst: Option<WorstReport>,
    hint: Option<&'a str>,
}

#[derive(serde::Serialize)]
struct WorstReport {
    position: [f32; 3],
    expected: [f32; 3],
    yours: [f32; 3],
    angle_deg: f64,
    length: f64,
}

/// `grade --normals OBJ`: the vertex-normals exercise (no device).
pub(super) fn grade_normals(args: &GradeArgs, obj: &Path) -> anyhow::Result<()> {
    use g::normals::{ANGLE_DEG, LENGTH};
    let grade = g::normals::grade_file(obj)?;
    let file = vkshade::escape::path(obj).to_string();
    if args.json {
        out_json(&NormalsReport {
            schema: SCHEMA,
            passed: grade.passed(),
            file,
            tolerance_deg: ANGLE_DEG,
            tolerance_length: LENGTH,
            vertices: grade.vertices,
            wrong: grade.wrong,
            worst: grade.worst.as_ref().map(|w| WorstReport {
                position: w.position,
                expected: w.expected,
                yours: w.yours,
                angle_deg: w.angle_deg,
                length: w.length,
            }),
            hint: grade.hint.as_deref(),
        })?;
    } else {
        if !args.quiet {
            out(&format!(
                "Grading the vertex normals of {file} against the notes' average of the unit face normals (normals = \"average\"); a vertex passes within {ANGLE_DEG}° and with |N| within {LENGTH:e} of 1"
            ));
        }
        let v = |c: [f32; 3]| format!("({:.4}, {:.4}, {:.4})", c[0], c[1], c[2]);
        match &grade.worst {
            None => {
                if !args.quiet {
                    out(&format!("PASS: all {} vertex normals", grade.vertices));
                }
            }
            Some(w) => {
                out(&format!(
                    "FAIL: {} of {} vertex normals; the worst at {}: expected {}, yours {} ({:.2}° off, |N| = {:.4})",
                    grade.wrong,
                    grade.vertices,
                    v(w.position),
                    v(w.expected),
                    v(w.yours),
                    w.angle_deg,
                    w.length
                ));
                out(&format!(
                    "     likely: {}",
                    grade.hint.as_deref().unwrap_or(
                        "no known pattern: compare yours with the expected normal at the worst vertex, face by face"
                    )
                ));
            }
        }
    }
    if !grade.passed() {
        return Err(NormalsFailed {
            wrong: grade.wrong,
            vertices: grade.vertices,
        }
        .into());
    }
    Ok(())
}

/// Some scenes failed (their report is printed).
#[derive(Debug, thiserror::Error)]
#[error("{failed} of {total} scene(s) failed")]
pub(super) struct ScenesFailed {
    failed: usize,
    total: usize,
}

/// The built-in exercise `--exercise` names, after checking that the student's stage is the one
/// it grades.
fn chosen_exercise(args: &GradeArgs) -> Option<&'static g::exercise::Builtin> {
    let builtin = g::exercise::Builtin::named(args.exercise.as_deref()?)?;
    let (wanted, given, other) = match builtin.stage {
        ShaderStage::Vertex => ("--vert", args.vert.is_some(), args.frag.is_some()),
        _ => ("--frag", args.frag.is_some(), args.vert.is_some()),
    };
    if !given || other {
        usage_error(
            "grade",
            &format!(
                "the {} exercise grades your {} stage alone: name it with {wanted} FILE (its template is {})",
                builtin.name,
                if builtin.stage == ShaderStage::Vertex {
                    "vertex"
                } else {
                    "fragment"
                },
                builtin.template
            ),
        );
    }
    Some(builtin)
}

/// The exercise graded: `--scenes DIR` (an instructor's folder), `--exercise NAME`, or the
/// exercise of the student's pipeline (phong or gouraud).
fn load_exercise(
    args: &GradeArgs,
    builtin: Option<&'static g::exercise::Builtin>,
    pipeline: StudentPipeline,
) -> anyhow::Result<g::exercise::Exercise> {
    let shader_error = |e: UserShaderError| match e {
        UserShaderError::Compile(message) => {
            let _ = writeln!(std::io::stderr(), "{message}");
            anyhow::anyhow!("the reference solution did not compile")
        }
        other => anyhow::anyhow!("{}", other.to_string().replacen(": error: ", ": ", 1)),
    };
    if let Some(dir) = &args.scenes {
        return g::exercise::Exercise::from_folder(dir, pipeline).map_err(|e| match e {
            g::exercise::FolderError::Shader(e) => shader_error(e),
            other => anyhow::anyhow!("{other}"),
        });
    }
    let name = match pipeline {
        StudentPipeline::Phong => "phong",
        StudentPipeline::Gouraud => "gouraud",
    };
    let builtin = builtin
        .or_else(|| g::exercise::Builtin::named(name))
        .context("no such exercise")?;
    builtin.load().map_err(shader_error)
}

pub(super) fn grade_scenes(args: &GradeArgs) -> anyhow::Result<()> {
    let builtin = chosen_exercise(args);
    let pipeline = builtin.map(|b| b.pipeline).or(args.pipeline);
    let stages = compile_student(
        "grade",
        args.vert.as_deref(),
        args.frag.as_deref(),
        pipeline,
    )?
    .context("name a shader with --frag or --vert")?;
    let student_pipeline = match stages.method {
        vkshade::shading::ShadingMethod::Gouraud => StudentPipeline::Gouraud,
        _ => StudentPipeline::Phong,
    };
    let exercise = load_exercise(args, builtin, student_pipeline)?;
    let scenes = &exercise.scenes;
    let device = open_device(args.device.as_deref())?;
    let mut renderer = Renderer::new(&device)?;
    // The student's files, for the line a hint points at (the fragment stage first for Phong,
    // where the lighting is; the vertex stage first for Gouraud).
    let mut files: Vec<&Path> = args
        .frag
        .iter()
        .chain(&args.vert)
        .map(|p| p.as_path())
        .collect();
    if stages.method == vkshade::shading::ShadingMethod::Gouraud {
        files.reverse();
    }
    let sources: Vec<(String, String)> = files
        .iter()
        .filter_map(|p| {
            let text = vkshade::files::read_to_string(p, vkshade::files::GLSL).ok()?;
            Some((p.display().to_string(), text))
        })
        .collect();
    let sources: Vec<(&str, &str)> = sources
        .iter()
        .map(|(n, t)| (n.as_str(), t.as_str()))
        .collect();
    let mut results = Vec::new();
    for scene in scenes {
        let mut result = exercise
            .grade(&mut renderer, scene, stages)
            .with_context(|| format!("grading scene {}", scene.name))?;
        if let Some(hint) = &mut result.hint {
            hint.locate(&sources);
        }
        let heatmap = if result.passed {
            None
        } else {
            std::fs::create_dir_all(&args.output)
                .with_context(|| format!("{}: cannot create the folder", args.output.display()))?;
            let path = args.output.join(format!("{}-difference.png", result.name));
            let image = vkshade::image::compare::triptych(
                &result.expected,
                &result.actual,
                &result.stats,
                HEATMAP_SCALE,
            )?;
            write_png(&path, &image, &[])?;
            let signed = g::signed_difference(&result.expected, &result.actual, HEATMAP_SCALE);
            write_png(&signed_path(&args.output, &result.name), &signed, &[])?;
            Some(path)
        };
        results.push((result, heatmap));
    }
    check_validation(&device)?;
    let failed = results.iter().filter(|(r, _)| !r.passed).count();
    let replaced = match exercise.reference {
        // The reference solution's stages take the place of the student's.
        Some(reference) => [reference.vertex, reference.fragment]
            .into_iter()
            .flatten()
            .map(|s| format!("the reference solution {}", s.0.name))
            .collect::<Vec<_>>()
            .join(" + "),
        None => stages.replaced().join(" + "),
    };
    if args.json {
        out_json(&GradeReport {
            schema: SCHEMA,
            passed: failed == 0,
            method: stages.method.name(),
            replaces: stages.replaced(),
            tolerance: Tolerance {
                max_abs: PASS_MAX_ABS,
                rmse: PASS_RMSE,
            },
            scenes: results
                .iter()
                .map(|(r, heatmap)| SceneReport {
                    scene: &r.name,
                    tests: &r.description,
                    passed: r.passed,
                    rmse: r.stats.rmse,
                    max_abs: r.stats.max_abs,
                    mean_abs: r.stats.mean_abs,
                    worst: r.stats.worst,
                    expected_at_worst: r.expected_at_worst,
                    actual_at_worst: r.actual_at_worst,
                    heatmap: heatmap.as_ref().map(|p| p.display().to_string()),
                    signed_difference: heatmap
                        .as_ref()
                        .map(|_| signed_path(&args.output, &r.name).display().to_string()),
                    hint: r.hint.as_ref().map(|h| h.to_string()),
                    concept: r.hint.as_ref().map(|h| h.concept.name()),
                    non_finite: r.non_finite.map(|n| NonFiniteReport {
                        count: n.count,
                        first: n.first,
                    }),
                })
                .collect(),
        })?;
    } else {
        if !args.quiet {
            out(&format!(
                "Grading against {replaced} ({} shading); a scene passes with max |Δ| ≤ {PASS_MAX_ABS:e} and RMSE ≤ {PASS_RMSE:e} (linear float)",
                stages.method.name()
            ));
        }
        for (r, heatmap) in &results {
            let mut figures = format!(
                "RMSE {:.2e}, max |Δ| {:.2e} at ({}, {})",
                r.stats.rmse, r.stats.max_abs, r.stats.worst[0], r.stats.worst[1]
            );
            if let Some(bad) = r.non_finite {
                // A NaN is no difference the sums can hold: said apart, and first.
                figures = format!(
                    "{} NaN/Inf pixel(s), the first at ({}, {}); over the finite pixels {figures}",
                    bad.count, bad.first[0], bad.first[1]
                );
            }
            if r.passed {
                if !args.quiet {
                    out(&format!("PASS {}: {figures}", r.name));
                }
                continue;
            }
            let rgb = |c: [f32; 3]| format!("({:.4}, {:.4}, {:.4})", c[0], c[1], c[2]);
            out(&format!(
                "FAIL {}: {figures}: reference {}, yours {}",
                r.name,
                rgb(r.expected_at_worst),
                rgb(r.actual_at_worst)
            ));
            if !r.description.is_empty() {
                out(&format!("     this scene tests: {}", r.description));
            }
            if let Some(hint) = &r.hint {
                out(&format!("     likely: {hint}"));
            }
            if let Some(path) = heatmap {
                out(&format!(
                    "     reference | yours | difference: {} (pale yellow = {HEATMAP_SCALE} off); signed: {} (blue: the reference is brighter, orange: yours is)",
                    path.display(),
                    signed_path(&args.output, &r.name).display()
                ));
            }
        }
    }
    if failed > 0 {
        return Err(ScenesFailed {
            failed,
            total: results.len(),
        }
        .into());
    }
    if !args.json && !args.quiet {
        out(&format!("all {} scenes pass", results.len()));
    }
    Ok(())
}
