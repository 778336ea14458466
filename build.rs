//! Compiles every shader in `shaders/` to SPIR-V with naga, at build time.
//!
//! * `*.vert`, `*.frag` and `*.comp` are pipeline stages; `*.glsl` files are only included.
//! * `#include "file.glsl"` is expanded, each module validated and written as SPIR-V 1.3 without
//!   naga's Y flip by `src/shader_compiler.rs`, which the library shares to compile students'
//!   shaders at run time. Errors name the original file and line:
//!   `shaders/lighting.glsl:42:9: error: …` with the source line.
//! * `$OUT_DIR/shaders.rs` lists the modules with their variant keys (`src/shading/variant_key.rs`),
//!   and `$OUT_DIR/block_layouts.rs` the std140 layout naga computed for every uniform block, so
//!   that a test can check the Rust mirrors against the shaders themselves.
//!
//! A broken shader fails `cargo build` with the message above and exit code 1, not a panic.
//!
//! It also names the build for `vkshade --version`: `VKSHADE_VERSION` is the package's version
//! and, in a git checkout, `git describe --tags --always` in brackets (`0.1.0 (2d1e972)`); it is
//! worked out again only when `HEAD` or the branch it points to moves.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What `shader_compiler` reads files and escapes messages with (shared with the library too).
#[allow(dead_code)]
#[path = "src/escape.rs"]
mod escape;
#[allow(dead_code)]
#[path = "src/files.rs"]
mod files;
/// Include expansion, compilation and error messages: shared with the library, which compiles
/// students' shaders with it at run time.
#[allow(dead_code)]
#[path = "src/shader_compiler.rs"]
mod shader_compiler;
#[allow(dead_code)] // build.rs uses the compiler; the library also uses the messages alone
#[path = "src/shader_messages/mod.rs"]
mod shader_messages;
use shader_compiler::compile_with;

/// The variant keys and their `#define`s: shared with the library, so the two cannot disagree.
mod variant_key {
    #![allow(dead_code)]
    include!("src/shading/variant_key.rs");
}
use variant_key::{Effect, LightLoop, Relevance, VariantKey};

/// The numbers the shaders and the Rust code share: written into the built-in headers
/// `constants.glsl` and `passes.glsl`, and checked against the compute stages' modules.
#[allow(dead_code)]
#[path = "src/shader_constants.rs"]
mod shader_constants;
use shader_constants::{
    COMPUTE_STAGES, DRAW_PUSH_CONSTANTS, INTERFACE_DEFINES, PASS_DEFINES, glsl_header,
};

/// The built-in headers made from `src/shader_constants.rs`: (file name, text). `shaders/` has
/// no file of these names; its stages include them like any other.
fn generated_headers() -> [(&'static str, String); 2] {
    [
        (
            "constants.glsl",
            glsl_header(
                "The numbers of vkshade's shader interface (interface.glsl includes this file).",
                INTERFACE_DEFINES,
            ),
        ),
        (
            "passes.glsl",
            glsl_header(
                "The compute passes' workgroup sizes, bindings and counts.",
                PASS_DEFINES,
            ),
        ),
    ]
}

/// Per-term image (AOV) variants: (module name, stage file). They are compiled with every
/// feature on and `VKSHADE_AOV` defined.
const AOV_VARIANTS: &[(&str, &str)] = &[
    ("vertex_lit_aov.vert", "vertex_lit.vert"),
    ("vertex_lit_aov.frag", "vertex_lit.frag"),
    ("fragment_lit_aov.frag", "fragment_lit.frag"),
    ("toon_aov.frag", "toon.frag"),
    ("per_pixel_lit_aov.frag", "per_pixel_lit.frag"),
    ("per_pixel_toon_aov.frag", "per_pixel_toon.frag"),
    ("outline_aov.frag", "outline.frag"),
];

fn main() {
    describe_build();
    // VKSHADE_SHADER_DIR lets a test run this script on a folder of broken shaders.
    println!("cargo:rerun-if-env-changed=VKSHADE_SHADER_DIR");
    println!("cargo:rerun-if-changed=src/shading/variant_key.rs");
    println!("cargo:rerun-if-changed=src/shader_constants.rs");
    println!("cargo:rerun-if-changed=src/shader_compiler.rs");
    println!("cargo:rerun-if-changed=src/escape.rs");
    println!("cargo:rerun-if-changed=src/files.rs");
    println!("cargo:rerun-if-changed=src/shader_messages");
    let shader_dir =
        PathBuf::from(std::env::var_os("VKSHADE_SHADER_DIR").unwrap_or_else(|| "shaders".into()));
    println!("cargo:rerun-if-changed={}", shader_dir.display());
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    match build_all(&shader_dir, &out_dir) {
        Ok(()) => {}
        Err(message) => {
            eprintln!("{message}");
            std::process::exit(1);
        }
    }
}

/// Sets `VKSHADE_VERSION`: the version, with `git describe --tags --always` where this is a git
/// checkout (its own `.git`, not an enclosing repository's: a packaged crate unpacked inside
/// another checkout is not one) and git runs; asks to rerun when HEAD or the branch it names moves.
fn describe_build() {
    let root = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let git = |args: &[&str]| -> Option<String> {
        let out = std::process::Command::new("git")
            .args(args)
            .current_dir(&root)
            .output()
            .ok()?;
        let text = String::from_utf8(out.stdout).ok()?;
        (out.status.success() && !text.trim().is_empty()).then(|| text.trim().to_string())
    };
    let described = if root.join(".git").exists() {
        git(&["describe", "--tags", "--always"])
    } else {
        None
    };
    if described.is_some() {
        // `.git` may be a file (a worktree's): ask git where HEAD and the refs are. Only files
        // that exist are named (cargo reruns every time for a missing one).
        let mut watched = Vec::new();
        let path = |p: String| root.join(p);
        if let Some(git_dir) = git(&["rev-parse", "--git-dir"]).map(path) {
            watched.push(git_dir.join("HEAD"));
        }
        if let Some(common) = git(&["rev-parse", "--git-common-dir"]).map(path) {
            if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
                watched.push(common.join(branch));
            }
            // A branch's ref moves into packed-refs on `git pack-refs`; tags are there or in
            // refs/tags.
            watched.push(common.join("packed-refs"));
            watched.push(common.join("refs/tags"));
        }
        for file in watched.iter().filter(|p| p.exists()) {
            println!("cargo:rerun-if-changed={}", file.display());
        }
    }
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
    let version = match described {
        Some(described) => format!("{version} ({described})"),
        None => version,
    };
    println!("cargo:rustc-env=VKSHADE_VERSION={version}");
}

/// One module to compile: a stage file with a variant key.
#[derive(Clone)]
struct Job {
    /// The name the renderer looks it up by (the stage file's, or an AOV variant's).
    name: String,
    path: PathBuf,
    stage: naga::ShaderStage,
    key: VariantKey,
    aov: bool,
}

impl Job {
    fn defines(&self) -> Vec<(String, String)> {
        let mut defines: Vec<(String, String)> = self
            .key
            .defines()
            .into_iter()
            .map(|(name, value)| (name.to_string(), value))
            .collect();
        if self.aov {
            defines.push(("VKSHADE_AOV".into(), "1".into()));
        }
        defines
    }
}

/// The keys that probe which parts of a key a stage depends on: the uber shader, then the uber
/// shader with one part changed (each effect off, an unrolled loop, one known directional light).
fn probe_keys() -> Vec<VariantKey> {
    let uber = VariantKey::UBER;
    let mut keys = vec![uber];
    for effect in Effect::ALL {
        keys.push(VariantKey {
            effects: Effect::ALL.into_iter().filter(|&e| e != effect).collect(),
            ..uber
        });
    }
    keys.push(VariantKey {
        light_loop: LightLoop::One,
        ..uber
    });
    keys.push(VariantKey {
        directional_slots: 1,
        ..uber
    });
    keys
}

/// Compiles `jobs` on every core, with `headers` as built-in includes; results in the order of
/// `jobs`.
fn compile_all(
    jobs: &[Job],
    headers: &[(&str, &str)],
) -> Vec<Result<(Vec<u32>, naga::Module), String>> {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results = std::sync::Mutex::new(Vec::new());
    let threads = std::thread::available_parallelism()
        .map_or(2, |n| n.get())
        .min(jobs.len().max(1));
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| {
                loop {
                    let index = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                    let Some(job) = jobs.get(index) else { break };
                    let result = compile_with(&job.path, job.stage, &job.defines(), headers);
                    if let Ok(mut results) = results.lock() {
                        results.push((index, result));
                    }
                }
            });
        }
    });
    let mut results = results.into_inner().unwrap_or_default();
    results.sort_by_key(|(index, _)| *index);
    results.into_iter().map(|(_, result)| result).collect()
}

fn build_all(shader_dir: &Path, out_dir: &Path) -> Result<(), String> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(shader_dir)
        .map_err(|e| {
            format!(
                "{}: cannot read the shader folder: {e}",
                shader_dir.display()
            )
        })?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .collect();
    entries.sort();
    for path in &entries {
        println!("cargo:rerun-if-changed={}", path.display());
    }
    // A rerun for another reason (a commit moved the version) with the same inputs keeps the
    // modules already compiled into OUT_DIR.
    let stamp = out_dir.join("shaders.stamp");
    let digest = inputs_digest(&entries);
    let headers = generated_headers();
    let outputs_exist = ["shaders.rs", "block_layouts.rs"]
        .iter()
        .chain(headers.iter().map(|(name, _)| name))
        .all(|f| out_dir.join(f).is_file());
    if let Some(digest) = &digest
        && outputs_exist
        && std::fs::read_to_string(&stamp).is_ok_and(|s| s == *digest)
    {
        return Ok(());
    }
    let _ = std::fs::remove_file(&stamp);
    // The headers, for the library (students' shaders include constants.glsl too).
    for (name, text) in &headers {
        let path = out_dir.join(name);
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    let headers: Vec<(&str, &str)> = headers
        .iter()
        .map(|(name, text)| (*name, text.as_str()))
        .collect();
    let spv_dir = out_dir.join("shaders");
    std::fs::create_dir_all(&spv_dir).map_err(|e| format!("{}: {e}", spv_dir.display()))?;

    // Phase 1: every stage file as the uber shader, and with each part of the key changed in
    // turn, to learn which parts change the stage at all (its "relevant" parts).
    let probe = probe_keys();
    let mut probes = Vec::new();
    for path in &entries {
        let stage = match path.extension().and_then(|e| e.to_str()) {
            Some("vert") => naga::ShaderStage::Vertex,
            Some("frag") => naga::ShaderStage::Fragment,
            Some("comp") => naga::ShaderStage::Compute,
            _ => continue,
        };
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default()
            .to_string();
        for &key in &probe {
            probes.push(Job {
                name: name.clone(),
                path: path.clone(),
                stage,
                key,
                aov: false,
            });
        }
    }
    let probe_results = compile_all(&probes, &headers);
    let mut errors: Vec<String> = Vec::new();
    let mut jobs = Vec::new();
    let compiled = VariantKey::compiled();
    for (chunk, results) in probes
        .chunks(probe.len())
        .zip(probe_results.chunks(probe.len()))
    {
        // A compute stage as the Rust side dispatches it (every variant has the same workgroup,
        // push constants and bindings as the uber shader).
        if let Ok((_, module)) = &results[0]
            && chunk[0].stage == naga::ShaderStage::Compute
            && let Err(message) = check_compute_stage(&chunk[0], module)
        {
            errors.push(message);
            continue;
        }
        // A vertex or fragment stage's push constants as the Rust side pushes them.
        if let Ok((_, module)) = &results[0]
            && chunk[0].stage != naga::ShaderStage::Compute
            && let Err(message) = check_draw_push_constants(&chunk[0], module)
        {
            errors.push(message);
            continue;
        }
        let uber = match &results[0] {
            Ok((words, _)) => words,
            Err(message) => {
                // Stages include the same files: report each error once.
                if !errors.contains(message) {
                    errors.push(message.clone());
                }
                continue;
            }
        };
        let changes = |i: usize| !matches!(&results[i], Ok((words, _)) if words == uber);
        let effects = Effect::ALL
            .into_iter()
            .enumerate()
            .filter(|&(i, _)| changes(1 + i))
            .map(|(_, e)| e)
            .collect();
        let relevant = Relevance {
            effects,
            light_loop: changes(1 + Effect::ALL.len()),
            directional_slots: changes(2 + Effect::ALL.len()),
        };
        let base = &chunk[0];
        // Phase 2's jobs: every compiled key as this stage sees it (the uber shader among them),
        // once each, and the AOV variant.
        let keys: BTreeSet<u32> = compiled
            .iter()
            .map(|key| key.restricted_to(relevant).code())
            .collect();
        for code in keys {
            jobs.push((
                Job {
                    key: VariantKey::from_code(code),
                    ..base.clone()
                },
                relevant,
            ));
        }
        for (aov_name, source) in AOV_VARIANTS {
            if *source == base.name {
                let job = Job {
                    name: aov_name.to_string(),
                    key: VariantKey::UBER,
                    aov: true,
                    ..base.clone()
                };
                jobs.push((job, relevant));
            }
        }
    }
    if !errors.is_empty() {
        return Err(format!(
            "{}\nvkshade: {} shader error(s)",
            errors.join("\n"),
            errors.len()
        ));
    }

    // Phase 2: compile them all, in parallel.
    let job_list: Vec<Job> = jobs.iter().map(|(job, _)| job.clone()).collect();
    let results = compile_all(&job_list, &headers);
    let mut table = String::new();
    let mut layouts: BTreeMap<String, Vec<(String, u32, u32)>> = BTreeMap::new();
    writeln!(
        table,
        "/// Every compiled shader module, generated by build.rs ({} modules).",
        jobs.len()
    )
    .unwrap();
    writeln!(table, "pub const SHADERS: &[VariantModule] = &[").unwrap();
    for ((job, relevant), result) in jobs.iter().zip(results) {
        let (words, module) = result?;
        // A module's key as its stage sees it (the AOV variants: the uber shader's).
        let key = job.key.restricted_to(*relevant);
        // Deflated: the modules take ~30 MB as they are, about a third of that deflated.
        let file = format!("{}.{:03x}.spv.deflate", job.name, key.code());
        let spv_path = spv_dir.join(&file);
        let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
        let deflated = miniz_oxide::deflate::compress_to_vec(&bytes, 6);
        std::fs::write(&spv_path, deflated).map_err(|e| format!("{}: {e}", spv_path.display()))?;
        let stage_name = match job.stage {
            naga::ShaderStage::Vertex => "Vertex",
            naga::ShaderStage::Compute => "Compute",
            _ => "Fragment",
        };
        writeln!(
            table,
            "    VariantModule {{ shader: CompiledShader {{ name: {:?}, stage: ShaderStage::{stage_name}, \
             deflated_spirv: include_bytes!(concat!(env!(\"OUT_DIR\"), \"/shaders/{file}\")) }}, \
             key: {:#05x}, relevant: {:#05x} }},",
            job.name,
            key.code(),
            relevant.code()
        )
        .unwrap();
        collect_block_layouts(&module, &mut layouts);
    }
    writeln!(table, "];\n").unwrap();
    let mut blocks = String::new();
    writeln!(blocks, "/// The std140 layout naga computed for every uniform block: (block, member path, offset, size).").unwrap();
    writeln!(blocks, "/// Members of an array of structs are written `array[].member`, with offsets inside one element.").unwrap();
    writeln!(
        blocks,
        "pub const BLOCK_LAYOUTS: &[(&str, &str, u32, u32)] = &["
    )
    .unwrap();
    for (block, members) in &layouts {
        for (member, offset, size) in members {
            writeln!(blocks, "    ({block:?}, {member:?}, {offset}, {size}),").unwrap();
        }
    }
    writeln!(blocks, "];").unwrap();
    for (file, text) in [("shaders.rs", table), ("block_layouts.rs", blocks)] {
        let path = out_dir.join(file);
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    if let Some(digest) = digest {
        std::fs::write(&stamp, digest).map_err(|e| format!("{}: {e}", stamp.display()))?;
    }
    Ok(())
}

/// A digest of everything the modules are made from: this build script's own executable (which
/// holds build.rs, the files of src/ it includes, and naga) and every file of the shader folder,
/// names and bytes; `None` when one cannot be read (then everything is compiled).
fn inputs_digest(entries: &[PathBuf]) -> Option<String> {
    use std::hash::{Hash, Hasher};
    // `DefaultHasher::new()` has fixed keys: the same inputs give the same digest in every run.
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    std::fs::read(std::env::current_exe().ok()?)
        .ok()?
        .hash(&mut hasher);
    for path in entries {
        path.hash(&mut hasher);
        std::fs::read(path).ok()?.hash(&mut hasher);
    }
    Some(format!("{:016x}", hasher.finish()))
}

/// Checks a compute stage's module against what the Rust side assumes of it
/// (`src/shader_constants.rs`, `COMPUTE_STAGES`): its workgroup size, its push-constant block's
/// size and the bindings of its storage buffers.
fn check_compute_stage(job: &Job, module: &naga::Module) -> Result<(), String> {
    let path = job.path.display();
    let error = |what: String| {
        Err(format!(
            "{path}: error: {what} (src/shader_constants.rs, COMPUTE_STAGES: change both sides)"
        ))
    };
    let file = job.path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    let Some(expected) = COMPUTE_STAGES.iter().find(|s| s.file == file) else {
        return error("a compute stage the renderer does not know".into());
    };
    for entry in &module.entry_points {
        let size = entry.workgroup_size;
        if size != [expected.workgroup_size, 1, 1] {
            return error(format!(
                "the workgroup size is {size:?}, the Rust side dispatches groups of [{}, 1, 1]",
                expected.workgroup_size
            ));
        }
    }
    for (_, global) in module.global_variables.iter() {
        let name = global.name.as_deref().unwrap_or("?");
        match global.space {
            naga::AddressSpace::Immediate => {
                let bytes = module.types[global.ty].inner.size(module.to_ctx());
                if bytes != expected.push_constant_bytes {
                    return error(format!(
                        "the push constants `{name}` are {bytes} bytes, the Rust side pushes {}",
                        expected.push_constant_bytes
                    ));
                }
            }
            naga::AddressSpace::Storage { .. } => {
                let Some(binding) = &global.binding else {
                    continue;
                };
                if binding.group != 2 || binding.binding >= expected.storage_buffers {
                    return error(format!(
                        "the storage buffer `{name}` is at set {}, binding {}; the Rust side binds {} storage buffers at set 2",
                        binding.group, binding.binding, expected.storage_buffers
                    ));
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// Checks a vertex or fragment stage's push-constant block against the bytes the Rust side
/// pushes to it (`src/shader_constants.rs`, `DRAW_PUSH_CONSTANTS`; none where it is not listed).
fn check_draw_push_constants(job: &Job, module: &naga::Module) -> Result<(), String> {
    let file = job.path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    let expected = DRAW_PUSH_CONSTANTS
        .iter()
        .find(|(name, _)| *name == file)
        .map_or(0, |&(_, bytes)| bytes);
    let block = module
        .global_variables
        .iter()
        .find(|(_, g)| g.space == naga::AddressSpace::Immediate);
    let (name, bytes) = match block {
        Some((_, g)) => (
            g.name.as_deref().unwrap_or("?"),
            module.types[g.ty].inner.size(module.to_ctx()),
        ),
        None => ("", 0),
    };
    if bytes == expected {
        return Ok(());
    }
    Err(format!(
        "{}: error: the push constants `{name}` are {bytes} bytes, the Rust side pushes {expected} \
         (src/shader_constants.rs, DRAW_PUSH_CONSTANTS: change both sides)",
        job.path.display()
    ))
}

/// Records (member path, offset, size) of every uniform block in `module`.
fn collect_block_layouts(
    module: &naga::Module,
    layouts: &mut BTreeMap<String, Vec<(String, u32, u32)>>,
) {
    for (_, global) in module.global_variables.iter() {
        if global.space != naga::AddressSpace::Uniform {
            continue;
        }
        let ty = &module.types[global.ty];
        let Some(block) = ty.name.clone() else {
            continue;
        };
        if layouts.contains_key(&block) {
            continue;
        }
        let mut members = Vec::new();
        members.push((String::new(), 0, ty.inner.size(module.to_ctx())));
        struct_members(module, global.ty, "", &mut members);
        layouts.insert(block, members);
    }
}

fn struct_members(
    module: &naga::Module,
    ty: naga::Handle<naga::Type>,
    prefix: &str,
    out: &mut Vec<(String, u32, u32)>,
) {
    let naga::TypeInner::Struct { members, .. } = &module.types[ty].inner else {
        return;
    };
    for member in members {
        let name = format!("{prefix}{}", member.name.as_deref().unwrap_or("?"));
        let inner = &module.types[member.ty].inner;
        out.push((name.clone(), member.offset, inner.size(module.to_ctx())));
        match inner {
            naga::TypeInner::Struct { .. } => {
                struct_members(module, member.ty, &format!("{name}."), out)
            }
            naga::TypeInner::Array { base, .. } => {
                struct_members(module, *base, &format!("{name}[]."), out)
            }
            _ => {}
        }
    }
}
