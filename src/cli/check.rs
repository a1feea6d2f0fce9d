//! `poromix check FILE|PRESET [--explain]`: validate, estimate the cost against the limits of
//! [`crate::sim::cost`], and print the resolved parameters.

use super::{CheckArgs, CliError, EXIT_OK, load_target};
use crate::model::overrides;
use crate::model::schema;
use crate::sim::cost;

/// Validates `args.target` (with any `--set`) and prints the resolved TOML.
pub fn run(args: &CheckArgs) -> Result<u8, CliError> {
    let preset = load_target(&args.target)?;
    let sets = args.overrides.parse()?;
    let params = overrides::apply(&preset.params, &sets)?;
    let estimate = cost::estimate(&params);
    estimate.check_run().map_err(|over| {
        CliError::input(format!("{}: refused: {over} ({estimate})", args.target))
    })?;
    let body = toml::to_string(&params)
        .map_err(|e| CliError::input(format!("cannot print the parameters: {e}")))?;
    crate::cli::say!("# {}: valid", args.target);
    crate::cli::say!("# cost: {estimate}");
    let mut meta = toml::Table::new();
    meta.insert("name".into(), preset.name.clone().into());
    meta.insert("description".into(), preset.description.clone().into());
    meta.insert(
        "figures".into(),
        toml::Value::Array(preset.figures.iter().map(|f| f.clone().into()).collect()),
    );
    let meta = toml::to_string(&meta)
        .map_err(|e| CliError::input(format!("cannot print the parameters: {e}")))?;
    crate::cli::say!("{meta}");
    crate::cli::say_raw!("{body}");
    if args.explain {
        crate::cli::say!();
        for line in schema::explain().lines() {
            crate::cli::say!("# {line}");
        }
    }
    Ok(EXIT_OK)
}
