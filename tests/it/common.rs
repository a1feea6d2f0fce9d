//! Helpers shared by several test modules.

use assert_cmd::Command;
use poromix::{Params, presets};

/// The poromix binary, ready for arguments.
pub fn poromix() -> Command {
    Command::cargo_bin("poromix").expect("binary builds")
}

/// The parameters of the built-in preset `name`.
pub fn scenario(name: &str) -> Params {
    presets::builtin(name).unwrap().params
}
