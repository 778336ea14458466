//! The `vkshade` command line: parsing arguments, wording results and errors, exit codes. The
//! work is in the library; `cli/` holds each command's arguments and output.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use cli::bench::BenchArgs;
use cli::explore::{EXPLORE_HELP, ExploreArgs};
use cli::render::{RenderArgs, TurntableArgs};
use cli::shell::{CompletionsArgs, ManArgs};
use cli::students::GradeArgs;
use cli::study::StudyArgs;
use cli::test::{TEST_HELP, TestArgs};
use cli::tools::{CheckArgs, DIFF_HELP, DiffArgs, GalleryArgs, InfoArgs};

const EXIT_CODES: &str = "\
Exit codes:
  0  success
  1  a render or input error (bad scene, no Vulkan device, GPU failure)
  2  a usage error (unknown flag, missing argument, bad value)
  128+N  stopped by signal N during a batch (130: Ctrl-C; 143: SIGTERM; 129: SIGHUP); images
     already written are complete

Environment:
  VKSHADE_VALIDATION=1     enable VK_LAYER_KHRONOS_validation; any validation error or warning
                           then fails the command (exit 1); =gpu adds the layer's GPU-assisted
                           validation (out-of-bounds accesses in shaders)
  VKSHADE_ROBUST_BUFFERS=1 make the device with robustBufferAccess2 (VK_EXT_robustness2)
  VK_ICD_FILENAMES=FILE    the Vulkan loader's choice of drivers, e.g. lavapipe's
                           /usr/share/vulkan/icd.d/lvp_icd.x86_64.json
  VKSHADE_VULKAN_LIBRARY   load this Vulkan loader instead of the system's libvulkan.so.1
  VKSHADE_FAULT=CALL:RESULT  inject a Vulkan failure, for testing error paths (README, Reliability)";

#[derive(Parser)]
#[command(
    name = "vkshade",
    // The version and, built from a git checkout, `git describe` (build.rs).
    version = env!("VKSHADE_VERSION"),
    about = "Offscreen Vulkan renderer of classic shading (Phong's lighting model, Gouraud and Phong shading)",
    long_about = "vkshade renders scenes described in TOML files to PNG (8-bit sRGB) or EXR (linear float32), \
                  implementing the lighting model of the course notes \"Shading in OpenGL\": \
                  I = I_emit + k_a I_a + Σ_l f_rad f_ang (k_d I_l (N·L) + k_s I_l (R·V)^n), \
                  with flat, Gouraud (per vertex), Phong (per fragment) and toon shading. \
                  Start with: vkshade render scenes/sphere.toml -o sphere.png",
    after_help = EXIT_CODES
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene file to an image.
    #[command(after_help = EXIT_CODES)]
    Render(RenderArgs),
    /// Measure frame times (median of fence-waited frames after warm-up) and print ratios.
    #[command(after_help = EXIT_CODES)]
    Bench(BenchArgs),
    /// Render a turntable: the camera orbits its target, one PNG per frame, with a progress bar.
    #[command(after_help = EXIT_CODES)]
    Turntable(TurntableArgs),
    /// Run a project's golden-image tests: render every scene, compare each with its golden as
    /// `vkshade diff` does, report (HTML, JUnit, JSON) and bless; exit 0 all pass, 1 a failure.
    #[command(after_help = TEST_HELP)]
    Test(TestArgs),
    /// Validate a scene file completely (syntax, keys, references, mesh files) without a device.
    #[command(after_help = EXIT_CODES)]
    Check(CheckArgs),
    /// Compare two images (PNG, JPEG, TIFF, WebP, HDR or EXR) as vkshade's goldens are compared;
    /// exit 0 match, 1 mismatch, 2 could not compare.
    #[command(after_help = DIFF_HELP)]
    Diff(DiffArgs),
    /// Grade a student's shader: render the grading scenes with it and with vkshade's reference,
    /// and compare; exit 0 only when every scene passes.
    #[command(after_help = EXIT_CODES)]
    Grade(GradeArgs),
    /// Measure what accuracy costs in time: every shading method at many tessellations and
    /// image sizes, timed and compared with the analytic sphere; writes a CSV, a Markdown report,
    /// a chart and an image strip.
    #[command(after_help = EXIT_CODES)]
    Study(StudyArgs),
    /// Render every picture of docs/ from its scene (src/gallery.rs lists them), with a progress
    /// bar: `vkshade gallery -o docs/images` regenerates the committed pictures.
    #[command(after_help = EXIT_CODES)]
    Gallery(GalleryArgs),
    /// Explore the lighting equation in a browser: a local web page with sliders, a split view,
    /// per-term images, a pixel probe that shows the equation's numbers, and a GLSL editor.
    #[command(after_help = EXPLORE_HELP)]
    Explore(ExploreArgs),
    /// List the Vulkan devices, which one vkshade uses, and its key limits.
    #[command(after_help = EXIT_CODES)]
    Info(InfoArgs),
    /// Print a shell completion script on stdout, e.g. `vkshade completions bash >
    /// ~/.local/share/bash-completion/completions/vkshade`.
    Completions(CompletionsArgs),
    /// Write the man pages (vkshade.1 and vkshade-COMMAND.1) into a folder, e.g. `vkshade man -o
    /// ~/.local/share/man/man1`.
    Man(ManArgs),
}

fn main() -> ExitCode {
    // clap exits with 2 on usage errors and 0 for --help/--version.
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => cli::render::render(args),
        Command::Info(args) => cli::tools::info(args),
        Command::Bench(args) => cli::bench::bench(args),
        Command::Turntable(args) => cli::render::turntable(args),
        Command::Check(args) => cli::tools::check(args),
        Command::Grade(args) => cli::grade::grade(args),
        Command::Gallery(args) => cli::tools::gallery(args),
        Command::Diff(args) => return cli::tools::diff(args),
        Command::Test(args) => return cli::test::test(args),
        Command::Study(args) => cli::study::study(args),
        Command::Explore(args) => cli::explore::explore(args),
        Command::Completions(args) => cli::shell::completions(args),
        Command::Man(args) => cli::shell::man(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) if is_interrupted(&error) => {
            cli::note(&error.to_string());
            ExitCode::from(vkshade::interrupt::exit_code())
        }
        Err(error) => {
            cli::note(&format!("error: {}", cli::one_line(&error)));
            ExitCode::from(1)
        }
    }
}

/// Whether a batch stopped for a signal (exit code 128 + its number).
fn is_interrupted(error: &anyhow::Error) -> bool {
    matches!(
        error.downcast_ref::<vkshade::batch::BatchError>(),
        Some(vkshade::batch::BatchError::Interrupted { .. })
    )
}
