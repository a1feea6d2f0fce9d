//! The `poromix` program: the command line, and the explorer when no command is given.

use clap::Parser;
use poromix::cli::{self, Cli};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        #[cfg(feature = "tui")]
        None => cli::explore::explore(&cli::explore::ExploreArgs::default()),
        #[cfg(not(feature = "tui"))]
        None => cli::no_command(),
        Some(command) => cli::dispatch(command),
    }
}
