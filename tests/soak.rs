//! Soak: 1000 frames in one process, alternating scenes, sizes and formats, every frame prepared
//! from scratch (allocations and frees each time). Ignored by default; run it with
//! `cargo test --release --test soak -- --ignored --nocapture` (CI runs it once, see `.ci/run`).
//! Asserts that the resident memory grows less than 2 % from after the warm-up to the end and
//! that the validation layer saw no leak when everything is destroyed; reports the frame-time
//! trend.

mod common;

use std::time::{Duration, Instant};

use vkshade::gpu::{Device, InstanceOptions};
use vkshade::render::{RenderOptions, Renderer, TargetFormat};
use vkshade::scene::Scene;

const FRAMES: usize = 1000;
const WARMUP: usize = 100;

/// VmRSS of this process in KiB.
fn rss_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .expect("VmRSS")
}

fn mean_ms(times: &[Duration]) -> f64 {
    times.iter().map(Duration::as_secs_f64).sum::<f64>() * 1e3 / times.len().max(1) as f64
}

#[test]
#[ignore = "1000 frames; run with --ignored"]
fn soak() {
    let options = InstanceOptions::default().with_validation(true);
    let device = Device::open(&options, Some("llvmpipe")).expect("lavapipe");
    let log = device.instance.validation_log_handle();
    let mut renderer = Renderer::new(&device).expect("renderer");
    let scenes: Vec<Scene> = [
        "scenes/sphere.toml",
        "scenes/toon.toml",
        "scenes/materials.toml",
        "scenes/spot.toml",
    ]
    .iter()
    .map(|p| Scene::load(common::repo_path(p)).expect(p))
    .collect();
    let sizes = [(64, 48), (96, 96), (128, 80), (80, 120)];
    let started = Instant::now();
    let mut times = Vec::with_capacity(FRAMES);
    let mut rss_after_warmup = 0;
    for i in 0..FRAMES {
        let mut scene = scenes[i % scenes.len()].clone();
        let (w, h) = sizes[(i / scenes.len()) % sizes.len()];
        scene.override_with(None, Some(w), Some(h));
        let format = if i % 3 == 0 {
            TargetFormat::Float32
        } else {
            TargetFormat::Srgb8
        };
        let frame_started = Instant::now();
        let frame = renderer
            .render_frame(&scene, RenderOptions::new(format))
            .expect("render");
        times.push(frame_started.elapsed());
        drop(frame);
        if i + 1 == WARMUP {
            rss_after_warmup = rss_kib();
        }
    }
    let rss_end = rss_kib();
    let growth = (rss_end as f64 - rss_after_warmup as f64) / rss_after_warmup as f64;
    let chunk = FRAMES / 10;
    let trend: Vec<String> = times
        .chunks(chunk)
        .map(|c| format!("{:.2}", mean_ms(c)))
        .collect();
    println!(
        "soak: {FRAMES} frames in {:.1} s; VmRSS {rss_after_warmup} KiB after {WARMUP} frames, \
         {rss_end} KiB at the end ({:+.2} %); mean frame ms per {chunk} frames: {}",
        started.elapsed().as_secs_f64(),
        growth * 100.0,
        trend.join(" ")
    );
    assert_eq!(log.problem_count(), 0, "{:#?}", log.messages());
    drop(renderer);
    drop(device);
    assert_eq!(log.problem_count(), 0, "leaks: {:#?}", log.messages());
    assert!(growth < 0.02, "VmRSS grew {:.2} %", growth * 100.0);
}
