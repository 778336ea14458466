//! Many frames in one process: turntables and lists of scenes. Rendering and encoding overlap:
//! the renderer draws frame n + 1 while an encoder thread compresses and writes frame n.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{SyncSender, sync_channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use glam::DQuat;

use crate::image::{ImageIoError, PngCompression, Rendered, write_exr, write_png_with};
use crate::render::{RenderError, RenderOptions, Renderer, TargetFormat};
use crate::scene::{Camera, Scene};
use crate::shard::Shard;

/// Why a batch stopped.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BatchError {
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error(transparent)]
    Write(#[from] ImageIoError),
    #[error("{}: cannot create the output folder: {error}", crate::escape::path(.folder))]
    Folder {
        folder: PathBuf,
        error: std::io::Error,
    },
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
    /// Stopped by a signal (`crate::interrupt`): the images before it were written completely.
    #[error("interrupted: {written} of {total} image(s) written, each complete")]
    Interrupted { written: usize, total: usize },
}

/// One image to write, and the text chunks of its PNG.
pub struct Output {
    pub path: PathBuf,
    pub text: Vec<(&'static str, String)>,
}

/// What a batch did and where its time went.
#[derive(Clone, Copy, Debug, Default)]
#[non_exhaustive]
pub struct BatchStats {
    pub frames: usize,
    /// Wall time of the whole batch.
    pub elapsed: Duration,
    /// Time the renderer spent (draw, wait, readback), summed.
    pub render: Duration,
    /// Time the encoder thread spent compressing and writing, summed.
    pub encode: Duration,
}

impl BatchStats {
    pub fn frames_per_second(&self) -> f64 {
        self.frames as f64 / self.elapsed.as_secs_f64().max(1e-9)
    }
}

/// A thread that writes images as they come, at most two waiting.
pub struct Encoder {
    sender: Option<SyncSender<(Rendered, Output)>>,
    handle: Option<JoinHandle<Result<Duration, ImageIoError>>>,
}

impl Encoder {
    pub fn spawn(compression: PngCompression) -> Encoder {
        let (sender, receiver) = sync_channel::<(Rendered, Output)>(2);
        let handle = std::thread::spawn(move || {
            let mut busy = Duration::ZERO;
            for (image, output) in receiver {
                let started = Instant::now();
                match &image {
                    Rendered::Srgb8(image) => {
                        write_png_with(&output.path, image, &output.text, compression)?
                    }
                    Rendered::Float(image) => write_exr(&output.path, image)?,
                }
                busy += started.elapsed();
            }
            Ok(busy)
        });
        Encoder {
            sender: Some(sender),
            handle: Some(handle),
        }
    }

    /// Hands an image to the thread; blocks while two are waiting. Returns false when the thread
    /// has stopped (after a write error: [`Encoder::finish`] says which).
    pub fn submit(&self, image: Rendered, output: Output) -> bool {
        self.sender
            .as_ref()
            .is_some_and(|s| s.send((image, output)).is_ok())
    }

    /// Waits for every image to be written; the encoder's busy time, or the first write error.
    pub fn finish(mut self) -> Result<Duration, ImageIoError> {
        self.sender.take();
        match self.handle.take().map(JoinHandle::join) {
            Some(Ok(result)) => result,
            _ => Err(ImageIoError::Io {
                path: PathBuf::new(),
                message: "the encoder thread panicked".into(),
            }),
        }
    }
}

impl Drop for Encoder {
    fn drop(&mut self) {
        self.sender.take();
        if let Some(handle) = self.handle.take() {
            let _ = handle.join();
        }
    }
}

/// The camera of frame `index` of `frames` of a turntable: the eye orbits the target about the
/// `up` axis through it, keeping its distance and height; frame 0 is the scene's own camera.
pub fn orbit(camera: &Camera, index: usize, frames: usize) -> Camera {
    let angle = std::f64::consts::TAU * index as f64 / frames.max(1) as f64;
    let rotation = DQuat::from_axis_angle(camera.up.normalize(), angle);
    Camera {
        eye: camera.target + rotation * (camera.eye - camera.target),
        ..*camera
    }
}

/// The file name of frame `index` of `frames`: `frame_0042.png`, the number padded to the digits
/// of the last frame's (at least 4), so that the names sort in frame order.
pub fn frame_name(index: usize, frames: usize, extension: &str) -> String {
    let digits = frames.saturating_sub(1).to_string().len().max(4);
    format!("frame_{index:0digits$}.{extension}")
}

/// The PNG text chunks vkshade writes.
///
/// The text is the same however the scene's path was typed and whether the image was rendered
/// alone or in a batch (`scene_label` from [`scene_chunk`]), so that the same scene on the same
/// device gives the same PNG bytes: a golden written by `vkshade test --bless` or copied from
/// `vkshade render` does not churn.
pub fn png_text(renderer: &Renderer, scene_label: &str) -> Vec<(&'static str, String)> {
    vec![
        ("Software", format!("vkshade {}", env!("CARGO_PKG_VERSION"))),
        ("Device", renderer.device().description()),
        ("Scene", scene_label.to_string()),
    ]
}

/// The PNG `Scene` chunk of a scene: its file's name (`sphere.toml`), not the path as typed
/// (`./scenes/../scenes/sphere.toml` and `scenes/sphere.toml` give the same bytes); "(scene)"
/// for one built in code.
pub fn scene_chunk(scene: &Scene) -> String {
    scene
        .path
        .as_ref()
        .and_then(|p| p.file_name())
        .map_or("(scene)".to_string(), |name| {
            name.to_string_lossy().into_owned()
        })
}

fn ensure_folder(dir: &Path) -> Result<(), BatchError> {
    std::fs::create_dir_all(dir).map_err(|error| BatchError::Folder {
        folder: dir.to_path_buf(),
        error,
    })
}

/// Renders the frames of a `frames`-frame turntable of `scene` that are `shard`'s into
/// `dir/frame_0000.png` (or `.exr`), the scene prepared once and only its camera uniforms
/// changed per frame. `progress(done, total)` after each frame (of this shard's).
#[allow(clippy::too_many_arguments)]
pub fn turntable(
    renderer: &mut Renderer,
    scene: &Scene,
    dir: &Path,
    frames: usize,
    shard: Shard,
    options: RenderOptions,
    compression: PngCompression,
    mut progress: impl FnMut(usize, usize),
) -> Result<BatchStats, BatchError> {
    ensure_folder(dir)?;
    let started = Instant::now();
    let format = options.format;
    let mut frame = renderer.prepare(scene, options)?;
    let encoder = Encoder::spawn(compression);
    let text = png_text(renderer, &scene_chunk(scene));
    let extension = if format == TargetFormat::Float32 {
        "exr"
    } else {
        "png"
    };
    let mine = shard.select(0..frames);
    let mut stats = BatchStats {
        frames: mine.len(),
        ..BatchStats::default()
    };
    for (done, (_, index)) in mine.iter().copied().enumerate() {
        if crate::interrupt::requested() {
            encoder.finish()?;
            return Err(BatchError::Interrupted {
                written: done,
                total: mine.len(),
            });
        }
        let camera = orbit(&scene.camera, index, frames);
        let render_started = Instant::now();
        if !frame.set_camera(&camera) {
            let mut moved = scene.clone();
            moved.camera = camera;
            frame = renderer.prepare(&moved, options)?;
        }
        renderer.draw(&frame)?;
        let image = frame.read().color;
        stats.render += render_started.elapsed();
        let output = Output {
            path: dir.join(frame_name(index, frames, extension)),
            text: text.clone(),
        };
        if !encoder.submit(image, output) {
            break;
        }
        progress(done + 1, mine.len());
    }
    stats.encode = encoder.finish()?;
    stats.elapsed = started.elapsed();
    Ok(stats)
}

/// One scene of [`render_all`]: what to render, with which stages, into which file (PNG or
/// EXR by its extension).
#[derive(Clone, Debug)]
pub struct Job {
    pub scene: Scene,
    /// A student's (or the scene's own) stages in place of vkshade's.
    pub stages: Option<crate::user_shader::StageOverrides>,
    pub path: PathBuf,
}

impl Job {
    /// `scene` with vkshade's own stages into `path`.
    pub fn new(scene: Scene, path: PathBuf) -> Job {
        Job {
            scene,
            stages: None,
            path,
        }
    }
}

/// Renders each scene to its output (PNG or EXR by extension), encoding the previous while
/// drawing the next.
pub fn render_all(
    renderer: &mut Renderer,
    jobs: &[Job],
    compression: PngCompression,
    mut progress: impl FnMut(usize, usize),
) -> Result<BatchStats, BatchError> {
    let started = Instant::now();
    let encoder = Encoder::spawn(compression);
    let mut stats = BatchStats {
        frames: jobs.len(),
        ..BatchStats::default()
    };
    for (
        index,
        Job {
            scene,
            stages,
            path,
        },
    ) in jobs.iter().enumerate()
    {
        if crate::interrupt::requested() {
            encoder.finish()?;
            return Err(BatchError::Interrupted {
                written: index,
                total: jobs.len(),
            });
        }
        let format = TargetFormat::of_path(path).unwrap_or(TargetFormat::Srgb8);
        let render_started = Instant::now();
        let options = RenderOptions::new(format).with_user_stages(*stages);
        let image = renderer.render_frame(scene, options)?.color;
        stats.render += render_started.elapsed();
        if !encoder.submit(
            image,
            Output {
                path: path.clone(),
                text: png_text(renderer, &scene_chunk(scene)),
            },
        ) {
            break;
        }
        progress(index + 1, jobs.len());
    }
    stats.encode = encoder.finish()?;
    stats.elapsed = started.elapsed();
    Ok(stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn the_orbit_keeps_distance_and_height_and_comes_round() {
        let camera = Camera {
            eye: DVec3::new(0.0, 1.0, 3.0),
            ..Camera::default()
        };
        for i in 0..8 {
            let c = orbit(&camera, i, 8);
            assert!(
                ((c.eye - c.target).length() - (camera.eye - camera.target).length()).abs() < 1e-12
            );
            assert!((c.eye.y - 1.0).abs() < 1e-12);
        }
        assert!((orbit(&camera, 2, 8).eye - DVec3::new(3.0, 1.0, 0.0)).length() < 1e-12);
        assert!((orbit(&camera, 8, 8).eye - camera.eye).length() < 1e-9);
    }

    #[test]
    fn frame_names_sort_in_frame_order_whatever_the_count() {
        assert_eq!(frame_name(42, 120, "png"), "frame_0042.png");
        assert_eq!(frame_name(9999, 10_000, "png"), "frame_9999.png");
        assert_eq!(frame_name(42, 100_000, "exr"), "frame_00042.exr");
        let names: Vec<String> = [9, 10, 99_999]
            .iter()
            .map(|&i| frame_name(i, 100_000, "png"))
            .collect();
        let mut sorted = names.clone();
        sorted.sort();
        assert_eq!(names, sorted);
    }
}
