use clap::Parser;
use poromix::Simulation;
use poromix::cli::{self, Cli, CliError, Command};
use poromix::presets::{self, Preset};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        None => explore_target(None),
        Some(Command::Explore(a)) => explore_target(a.target.as_deref()),
        Some(command) => cli::dispatch(command),
    }
}

/// Loads the explorer's preset (the default one when none is given) and opens it.
fn explore_target(target: Option<&str>) -> ExitCode {
    match cli::load_target(target.unwrap_or(presets::DEFAULT_PRESET)) {
        Ok(preset) => explore(preset),
        Err(e) => cli::fail(&e),
    }
}

/// The interactive explorer. Placeholder until `poromix::explorer::run(preset)` lands:
/// runs the preset headless to the end and prints the final probe.
fn explore(preset: Preset) -> ExitCode {
    let mut sim = match Simulation::new(preset.params) {
        Ok(s) => s,
        Err(e) => return cli::fail(&CliError::input(e.to_string())),
    };
    let result = sim.run_to_end();
    poromix::say!(
        "{}: t = {:.2} days, probe {:?}",
        preset.name,
        sim.time_days(),
        sim.probe()
    );
    poromix::say!("explorer not built yet (use `poromix run` / `poromix --help`)");
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => cli::fail(&CliError {
            code: cli::EXIT_SOLVER,
            message: e.to_string(),
        }),
    }
}
