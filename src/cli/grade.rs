//! `vkshade grade`: one student's shaders (`students.rs`), or a whole class, each student in a
//! renderer process (`class.rs`, which is also that process).

use super::students::{
    GradeArgs, GradeErrorReport, NormalsFailed, ScenesFailed, compile_only, grade_normals,
    grade_scenes,
};
use super::{SCHEMA, class, out_json};

/// Runs `vkshade grade`: as the renderer process of a class (`--worker`), as a compiler only
/// (`--compile-only`), over a class (`--submissions`), or over one student's shaders.
pub fn grade(args: GradeArgs) -> anyhow::Result<()> {
    if args.worker {
        return class::worker(&args);
    }
    if args.compile_only {
        compile_only(&args);
        return Ok(());
    }
    if let Some(dir) = &args.submissions {
        return class::grade_class(&args, dir);
    }
    let result = match &args.normals {
        Some(obj) => grade_normals(&args, obj),
        None => grade_scenes(&args),
    };
    if args.json
        && let Err(error) = &result
        && error.downcast_ref::<ScenesFailed>().is_none()
        && error.downcast_ref::<NormalsFailed>().is_none()
    {
        out_json(&GradeErrorReport {
            schema: SCHEMA,
            passed: false,
            error: super::one_line(error),
        })?;
    }
    result
}
