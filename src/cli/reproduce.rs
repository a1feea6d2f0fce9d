//! `poromix reproduce [--out DIR]`: the 16 scenario presets in parallel, every claim of
//! MODEL.md §7 evaluated from the runs, the visco-elastic comparison
//! ([`crate::study::viscosity`]), and DIR/REPORT.md with SVG figures.
//!
//! DIR is one set ([`Staged`]): REPORT.md, figures/ and runs/ are written into a fresh
//! sibling folder and swapped in as a whole once every file is there, so a reader sees the
//! previous complete report or this one, never a mix. The lock is beside DIR
//! (`.DIR.poromix-lock` in its parent), since DIR itself is swapped.

use super::{CliError, EXIT_OK, EXIT_SOLVER, ReproduceArgs, parallel_map, workers};
use crate::artifacts::atomic::Staged;
use crate::artifacts::lock::Lock;
use crate::artifacts::names::{
    FIGURES_DIR, REPORT_MD, RUNS_DIR, SUMMARY_JSON, VISCOSITY_PROBE_SVG, VISCOSITY_SWITCHES_SVG,
    safe_name,
};
use crate::model::overrides;
use crate::presets;
use crate::study::claims::{self, Runs};
use crate::study::outcomes::ANISO_SHARE;
use crate::study::report::{self, Field, RunInfo};
use crate::study::runner::{self, RunOptions, RunOutcome, StudyError};
use crate::study::viscosity;
use std::time::Instant;

/// Hours between the profiles of the kymographs.
pub const FRAME_HOURS: f64 = 6.0;

/// Runs the scenarios, prints one line per claim, writes the report.
pub fn run(args: &ReproduceArgs) -> Result<u8, CliError> {
    let start = Instant::now();
    args.overrides
        .refuse_at("reproduce (the paper's scenarios as published)")?;
    let sets = args.overrides.parse()?;
    // The folder is locked and its set staged (an unwritable one refused) before anything
    // computes.
    let out = crate::artifacts::follow_out(&args.out);
    let io = |e: std::io::Error| CliError::io(&out, e);
    let lock = Lock::beside(&out).map_err(io)?;
    let staged =
        Staged::create(&out, &lock)
            .map_err(io)?
            .owning(&[REPORT_MD, FIGURES_DIR, RUNS_DIR]);
    let mut jobs = Vec::new();
    for name in presets::scenario_names() {
        let preset = presets::load(name)?;
        let params = overrides::apply(&preset.params, &sets)?;
        jobs.push((preset, params));
    }
    let opts = RunOptions {
        field_every_hours: FRAME_HOURS,
        files: None,
        history: true,
    };
    let threads = workers(args.jobs.jobs);
    let outcomes: Vec<Result<RunOutcome, StudyError>> =
        parallel_map(&jobs, threads, |(p, params)| {
            runner::execute(&p.name, params.clone(), &opts)
        });
    let mut done = Vec::new();
    for r in outcomes {
        done.push(r?);
    }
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
        jobs.first()
            .map_or_else(String::new, |(_, p)| p.model_summary())
    );

    // The visco-elastic comparison (issue: the paper's next steps) on the same overrides.
    let base = overrides::apply(&presets::load(viscosity::VISCOSITY_PRESET)?.params, &sets)?;
    let visco = viscosity::compare(&base, threads)?;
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
                    o.values[ANISO_SHARE],
                    r.outcomes.probe_phi_n_peaks(),
                    o.values[0]
                ),
                Some(e) => format!("STOPPED: {e}"),
            }
        );
    }
    let wall = start.elapsed().as_secs_f64();
    write_report(
        &staged,
        &jobs,
        &done,
        &results,
        &args.overrides.set,
        wall,
        &visco,
    )?;
    staged.commit().map_err(io)?;
    crate::cli::say!("wrote {}", args.out.join(REPORT_MD).display());
    if args.strict && passed < results.len() {
        return Ok(EXIT_SOLVER);
    }
    Ok(EXIT_OK)
}

/// Writes the report, its figures and every run's summary into the set.
fn write_report(
    set: &Staged,
    jobs: &[(presets::Preset, crate::Params)],
    done: &[RunOutcome],
    results: &[claims::ClaimResult],
    sets: &[String],
    wall: f64,
    visco: &[viscosity::ViscosityRun],
) -> Result<(), CliError> {
    let dir = set.target();
    let write = |path: String, bytes: &[u8]| {
        set.write(&path, bytes)
            .map_err(|e| CliError::io(&dir.join(&path), e))
    };
    let mut infos = Vec::new();
    for ((preset, _), o) in jobs.iter().zip(done.iter()) {
        let s = &o.series;
        let name = safe_name(&o.preset);
        write(
            format!("{FIGURES_DIR}/{name}-probe.svg"),
            report::probe_svg(s).as_bytes(),
        )?;
        for (field, tag) in [
            (Field::Xi, "xi"),
            (Field::Pressure, "p"),
            (Field::Oxygen, "c"),
        ] {
            let svg = report::kymograph_svg(&o.preset, &s.frames, field, s.end_days);
            write(format!("{FIGURES_DIR}/{name}-{tag}.svg"), svg.as_bytes())?;
        }
        let summary = o
            .summary(&o.preset, sets)
            .to_json()
            .map_err(|e| CliError::io(&dir.join(RUNS_DIR), std::io::Error::other(e)))?;
        write(
            format!("{RUNS_DIR}/{name}/{SUMMARY_JSON}"),
            summary.as_bytes(),
        )?;
        infos.push(RunInfo {
            name: o.preset.clone(),
            description: preset.description.clone(),
            figures: preset.figures.clone(),
            steps: o.steps,
            wall_s: o.wall_s,
            warnings: o.warnings(),
        });
    }
    let mut command = String::from("poromix reproduce");
    for s in sets {
        command.push_str(&format!(" --set {s}"));
    }
    let pairs: Vec<_> = done.iter().map(|o| &o.series).zip(infos.iter()).collect();
    // Every scenario runs with the same overrides, so with the same model choices.
    let model = jobs
        .first()
        .map_or_else(String::new, |(_, p)| p.model_summary());
    let mut md = report::markdown(results, &pairs, &command, &model, wall);
    md.push('\n');
    md.push_str(&viscosity::markdown(visco, &command));
    write(
        format!("{FIGURES_DIR}/{VISCOSITY_SWITCHES_SVG}"),
        viscosity::switches_svg(visco).as_bytes(),
    )?;
    write(
        format!("{FIGURES_DIR}/{VISCOSITY_PROBE_SVG}"),
        viscosity::probe_svg(visco).as_bytes(),
    )?;
    write(REPORT_MD.to_string(), md.as_bytes())
}
