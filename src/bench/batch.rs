//! A turntable's rendering and encoding, alone and overlapped; and a whole process, start to PNG.

use std::path::Path;
use std::time::{Duration, Instant};

use crate::batch::{self, BatchError};
use crate::image::{PngCompression, Rendered, write_png_with};
use crate::render::{RenderOptions, Renderer, TargetFormat};
use crate::scene::Scene;

use super::median_ms;

/// The example scene, built in, so that the benchmarks run from any folder.
pub(crate) const EXAMPLE_SPHERE: &str = include_str!("../../scenes/sphere.toml");

/// A batch's time per frame, split.
#[derive(Clone, Debug, serde::Serialize)]
pub struct BatchReport {
    pub frames: usize,
    pub size: u32,
    /// Draw and readback only, no files.
    pub render_ms_per_frame: f64,
    /// The same frames encoded, PNG fast, one thread.
    pub encode_ms_per_frame: f64,
    /// One frame encoded with the default PNG compression.
    pub encode_default_ms: f64,
    /// `vkshade turntable`: rendering and encoding overlapped.
    pub batch_ms_per_frame: f64,
    /// The batch's frames per second against 1 / (t_render + t_encode).
    pub overlap_ratio: f64,
}

/// A `frames`-frame turntable of the example sphere at `size`²: render only (no files), encode
/// only (the same frames, PNG fast, one thread), and the batch with both overlapped.
pub fn batch(
    renderer: &mut Renderer,
    frames: usize,
    size: u32,
    dir: &Path,
) -> Result<BatchReport, BatchError> {
    let mut scene = Scene::from_toml(EXAMPLE_SPHERE, "sphere.toml")?;
    scene.override_with(None, Some(size), Some(size));
    let mut prepared = renderer.prepare(&scene, RenderOptions::new(TargetFormat::Srgb8))?;
    renderer.draw(&prepared)?;
    let mut images = Vec::new();
    let started = Instant::now();
    for i in 0..frames {
        prepared.set_camera(&batch::orbit(&scene.camera, i, frames));
        renderer.draw(&prepared)?;
        images.push(prepared.read().color);
    }
    let render = started.elapsed();
    let started = Instant::now();
    for (i, image) in images.iter().enumerate() {
        if let Rendered::Srgb8(image) = image {
            let path = dir.join(format!("e{i}.png"));
            write_png_with(&path, image, &[], PngCompression::Fast)?;
        }
    }
    let encode = started.elapsed();
    let started = Instant::now();
    if let Some(Rendered::Srgb8(image)) = images.first() {
        write_png_with(
            &dir.join("default.png"),
            image,
            &[],
            PngCompression::Default,
        )?;
    }
    let encode_default = started.elapsed();
    let stats = batch::turntable(
        renderer,
        &scene,
        &dir.join("batch"),
        frames,
        crate::shard::Shard::ALL,
        crate::render::RenderOptions::new(TargetFormat::Srgb8),
        PngCompression::Fast,
        |_, _| {},
    )?;
    let per = |d: Duration| d.as_secs_f64() * 1e3 / frames as f64;
    let sequential = 1e3 / (per(render) + per(encode));
    Ok(BatchReport {
        frames,
        size,
        render_ms_per_frame: per(render),
        encode_ms_per_frame: per(encode),
        encode_default_ms: encode_default.as_secs_f64() * 1e3,
        batch_ms_per_frame: 1e3 / stats.frames_per_second(),
        overlap_ratio: stats.frames_per_second() / sequential,
    })
}

/// Process start to PNG written, with Mesa's shader cache cold and warm.
#[derive(Clone, Debug, serde::Serialize)]
pub struct StartupReport {
    pub runs: usize,
    /// A fresh cache folder each run.
    pub cold_ms: f64,
    /// One warmed folder.
    pub warm_ms: f64,
}

/// Process start → PNG written, median of `runs` runs of `exe render` (this very binary) on the
/// example scene at 512², with Mesa's shader cache in a fresh folder each run (cold) and in one
/// warmed folder (warm). `dir` holds the scene, the images and the caches.
pub fn startup(exe: &Path, runs: usize, dir: &Path) -> std::io::Result<StartupReport> {
    let scene = dir.join("sphere.toml");
    std::fs::write(&scene, EXAMPLE_SPHERE)?;
    let out = dir.join("sphere.png");
    let run = |cache: &Path| -> std::io::Result<Duration> {
        let started = Instant::now();
        let status = std::process::Command::new(exe)
            .args(["render", "-q", "--width", "512", "--height", "512", "-o"])
            .arg(&out)
            .arg(&scene)
            .env("MESA_SHADER_CACHE_DIR", cache)
            .env_remove("MESA_SHADER_CACHE_DISABLE")
            .status()?;
        if !status.success() {
            return Err(std::io::Error::other(format!(
                "{} render failed ({status})",
                exe.display()
            )));
        }
        Ok(started.elapsed())
    };
    let mut cold = Vec::new();
    for i in 0..runs {
        cold.push(run(&dir.join(format!("cold-cache-{i}")))?);
    }
    let warm_cache = dir.join("warm-cache");
    run(&warm_cache)?;
    let mut warm = Vec::new();
    for _ in 0..runs {
        warm.push(run(&warm_cache)?);
    }
    Ok(StartupReport {
        runs,
        cold_ms: median_ms(&mut cold),
        warm_ms: median_ms(&mut warm),
    })
}
