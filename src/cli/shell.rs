//! `vkshade completions SHELL` and `vkshade man -o DIR`: generated from the clap definitions, so
//! they cannot fall behind the commands.

use std::path::PathBuf;

use anyhow::Context as _;
use clap::CommandFactory as _;

use super::{note, write_stdout};

#[derive(clap::Args)]
pub struct CompletionsArgs {
    /// The shell to complete in: bash, zsh, fish, elvish or powershell.
    #[arg(value_enum)]
    shell: clap_complete::Shell,
}

/// Prints the completion script for `args.shell` on stdout.
pub fn completions(args: CompletionsArgs) -> anyhow::Result<()> {
    let mut command = crate::Cli::command();
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut command, "vkshade", &mut script);
    write_stdout(&script)
}

#[derive(clap::Args)]
pub struct ManArgs {
    /// The folder (created if missing) that receives vkshade.1 and one vkshade-COMMAND.1 per
    /// command.
    #[arg(short, long, value_name = "DIR")]
    output: PathBuf,
    /// Print nothing but errors.
    #[arg(short, long)]
    quiet: bool,
}

/// Writes the man pages: `vkshade.1` and `vkshade-COMMAND.1` for every command that is not
/// hidden, each with the version this build names.
pub fn man(args: ManArgs) -> anyhow::Result<()> {
    // Built, each command's display name is `vkshade-render` and its usage `vkshade render`;
    // every page names the version.
    let mut command = crate::Cli::command()
        .disable_help_subcommand(true)
        .propagate_version(true);
    command.build();
    std::fs::create_dir_all(&args.output)
        .with_context(|| format!("{}: cannot create the folder", args.output.display()))?;
    let mut pages = vec![command.clone()];
    pages.extend(
        command
            .get_subcommands()
            .filter(|s| !s.is_hide_set())
            .cloned(),
    );
    for page in pages {
        let man = clap_mangen::Man::new(page);
        let name = man.get_filename();
        let mut text = Vec::new();
        man.render(&mut text)
            .with_context(|| format!("{name}: cannot render the man page"))?;
        let path = args.output.join(&name);
        vkshade::image::write_file(&path, &text)?;
        if !args.quiet {
            note(&format!("wrote {}", path.display()));
        }
    }
    Ok(())
}
