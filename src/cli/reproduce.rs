//! `poromix reproduce [--out DIR]`: the 16 scenario presets in parallel, every claim of
//! MODEL.md §7 evaluated from the runs, the visco-elastic comparison
//! ([`crate::study::viscosity`]), and DIR/REPORT.md with SVG figures, written as one set
//! ([`Reproduction`]); here the arguments are parsed and the results printed.

use super::{CliError, EXIT_OK, EXIT_SOLVER, ReproduceArgs, workers};
use crate::artifacts::names::REPORT_MD;
use crate::report::reproduction::{ReproduceError, Reproduction};
use crate::study::claims::{self, Runs};
use std::time::Instant;

/// `reproduce`'s errors as the command line's: each keeps its meaning.
impl From<ReproduceError> for CliError {
    fn from(e: ReproduceError) -> Self {
        match e {
            ReproduceError::Preset(e) => e.into(),
            ReproduceError::Set(e) => e.into(),
            ReproduceError::Run(e) => e.into(),
            ReproduceError::Io { path, source } => CliError::io(&path, source),
        }
    }
}

/// Runs the scenarios, prints one line per claim, writes the report.
pub fn run(args: &ReproduceArgs) -> Result<u8, CliError> {
    let start = Instant::now();
    args.overrides
        .refuse_at("reproduce (the paper's scenarios as published)")?;
    let sets = args.overrides.parse()?;
    let out = crate::artifacts::follow_out(&args.out);
    let threads = workers(args.jobs.jobs);
    let reproduction = Reproduction::open(&out, sets, threads)?;
    let done = reproduction.scenarios()?;
    let wall = start.elapsed().as_secs_f64();
    let stopped = done.iter().filter(|o| !o.completed()).count();
    crate::cli::say!(
        "ran {} presets on {threads} threads in {wall:.2} s: {} completed, {stopped} stopped",
        done.len(),
        done.len() - stopped
    );
    for o in &done {
        match &o.error {
            None => crate::cli::say!(
                "  {:<24} completed day {:.2}, {} steps, {:.2} s",
                o.preset,
                o.series.last_t(),
                o.steps,
                o.wall_s
            ),
            Some(e) => crate::cli::say!("  {:<24} {e}", o.preset),
        }
    }
    let runs: Runs = done
        .iter()
        .map(|o| (o.preset.clone(), o.series.clone()))
        .collect();
    let results = claims::evaluate(&runs);
    for c in &results {
        crate::cli::say!(
            "{} claim {:>2} [{}] {}",
            if c.pass { "PASS" } else { "FAIL" },
            c.id,
            c.figure,
            c.measured_with_validity()
        );
    }
    let passed = results.iter().filter(|c| c.pass).count();
    crate::cli::say!(
        "{passed}/{} claims pass ({})",
        results.len(),
        reproduction.model()
    );

    // The visco-elastic comparison (issue: the paper's next steps) on the same overrides.
    let visco = reproduction.viscosity()?;
    for r in &visco {
        let o = r.outcomes.outcomes();
        crate::cli::say!(
            "viscosity {:>8.1e}: {}",
            r.eta,
            match &r.run.error {
                None => format!(
                    "{} switching episodes at the probe ({} with Δt/2), anisotropic share {:.3}, {} φ_n peaks, final φ_n {:.3e}",
                    r.outcomes.probe_switching_episodes(),
                    r.half_step.probe_switching_episodes(),
                    o.aniso_share,
                    r.outcomes.probe_phi_n_peaks(),
                    o.phi_n
                ),
                Some(e) => format!("STOPPED: {e}"),
            }
        );
    }
    let wall = start.elapsed().as_secs_f64();
    reproduction.write(&done, &results, &args.overrides.set, wall, &visco)?;
    crate::cli::say!("wrote {}", args.out.join(REPORT_MD).display());
    if args.strict && passed < results.len() {
        return Ok(EXIT_SOLVER);
    }
    Ok(EXIT_OK)
}
