//! The `poromix` program: the command line, and the explorer when no command is given.

use clap::Parser;
use poromix::cli::{self, Cli, ExploreArgs};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        None => cli::explore(&ExploreArgs::default()),
        Some(command) => cli::dispatch(command),
    }
}
