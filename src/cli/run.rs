//! `poromix run PRESET|FILE [--out DIR] [--set key=value]... [--field-every-hours H]`.

use super::progress::Progress;
use super::{CliError, RunArgs, load_target};
use crate::artifacts::{self, names::safe_name};
use crate::model::overrides;
use crate::study::runner::{self, RunOptions};
use std::io::Write as _;
use std::path::PathBuf;

/// Runs headless and writes DIR/probe.csv, DIR/fields.csv and DIR/summary.json.
/// Exit 0 when complete, 1 when the solver stopped (files up to the stop are written).
pub fn run(args: &RunArgs) -> Result<u8, CliError> {
    runner::check_field_every(args.fields.field_every_hours)?;
    let preset = load_target(&args.target)?;
    let sets = args.overrides.parse()?;
    let params = overrides::apply(&preset.params, &sets)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(safe_name(&preset.name)));
    // An --out that is a link to a folder is followed.
    let files = artifacts::follow_out(&dir);
    let opts = RunOptions {
        field_every_hours: args.fields.field_every_hours,
        files: Some(files.clone()),
        history: false,
    };
    let days = params.time.end_days;
    let mut progress = Progress::new(&preset.name, days);
    let mut outcome = runner::execute_with(&preset.name, params, &opts, &mut [&mut progress])?;
    outcome.write(&files, &args.target, &args.overrides.texts())?;
    let (mean, max) = outcome.stats.iteration_stats();
    let s = &outcome.series;
    let phi = s.phi.last().copied().unwrap_or_default();
    let status = match &outcome.error {
        None => "completed".to_string(),
        Some(e) => format!("STOPPED: {e}"),
    };
    crate::cli::say!(
        "{}: {status}; {} steps to day {:.2} in {:.2} s (iterations mean {mean:.1}, max {max}; {} retried)",
        super::escape(&preset.name),
        outcome.steps,
        s.last_t(),
        outcome.wall_s,
        outcome.stats.retried
    );
    crate::cli::say!(
        "probe x = L/2: φ_n {:.4e}  φ_v {:.4e}  φ_q {:.4e}  φ_ECM {:.4e}  c {:.4e}  p {:.4e}",
        phi[0],
        phi[1],
        phi[2],
        phi[3],
        s.c.last().copied().unwrap_or(0.0),
        s.p.last().copied().unwrap_or(0.0)
    );
    for w in outcome.warnings() {
        let _ = writeln!(std::io::stderr(), "poromix: warning: {}", super::escape(&w));
    }
    crate::cli::say!(
        "wrote {}/{{probe.csv, fields.csv, summary.json, datapackage.json}}",
        dir.display()
    );
    Ok(if outcome.completed() {
        super::EXIT_OK
    } else {
        super::EXIT_SOLVER
    })
}
