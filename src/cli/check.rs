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
    if !params.protocol.is_empty() {
        crate::cli::say!(
            "# protocol: {} steps, each from the first step boundary at or after its day",
            params.protocol.len()
        );
        let at = crate::model::protocol::boundaries(&params);
        for (k, (step, (t, n))) in params.protocol.iter().zip(at).enumerate() {
            let sets: Vec<String> = step.set.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            crate::cli::say!(
                "#   step {}: day {} (applied at day {t:.4}, after step {n}): {}",
                k + 1,
                step.day,
                sets.join(", ")
            );
        }
        crate::cli::say!();
    }
    crate::cli::say_raw!("{body}");
    if args.explain {
        crate::cli::say!();
        for line in schema::explain().lines() {
            crate::cli::say!("# {line}");
        }
    }
    Ok(EXIT_OK)
}
