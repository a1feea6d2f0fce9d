//! The `poromix` program: the command line, and the explorer when no command is given.

use clap::Parser;
use poromix::cli::{self, Cli, CliError, Command, ThemeArg};
use poromix::explorer::Theme;
use poromix::presets::{self, Preset};
use std::io::{self, IsTerminal};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        None => explore_target(None, None, false, true),
        Some(Command::Explore(a)) => {
            explore_target(a.target.as_deref(), a.theme, a.ascii, !a.no_mouse)
        }
        Some(command) => cli::dispatch(command),
    }
}

/// Loads the explorer's preset (the default one when none is given) and opens it.
fn explore_target(
    target: Option<&str>,
    theme: Option<ThemeArg>,
    ascii: bool,
    mouse: bool,
) -> ExitCode {
    let target = target.unwrap_or(presets::DEFAULT_PRESET);
    let theme = theme.map(|t| match t {
        ThemeArg::Dark => Theme::Dark,
        ThemeArg::Light => Theme::Light,
    });
    match cli::load_target(target) {
        Ok(preset) => explore(preset, target, theme, ascii, mouse),
        Err(e) => cli::fail(&e),
    }
}

/// The interactive explorer over a running simulation of `preset` (loaded from `target`,
/// a builtin name or a path).
fn explore(
    preset: Preset,
    target: &str,
    theme: Option<Theme>,
    ascii: bool,
    mouse: bool,
) -> ExitCode {
    if let Some(refused) = poromix::explorer::app::refusal(&preset.params) {
        return cli::fail(&CliError::input(format!("{}: {refused}", preset.name)));
    }
    if !(io::stdin().is_terminal() && io::stdout().is_terminal()) {
        return cli::fail(&CliError::input(format!(
            "the explorer needs an interactive terminal; for a headless run use `poromix run {target}`"
        )));
    }
    match poromix::explorer::run(preset, theme, ascii, mouse) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => cli::fail(&CliError::Explorer(e.to_string())),
    }
}
