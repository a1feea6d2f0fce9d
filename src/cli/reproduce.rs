//! `poromix reproduce [--out DIR]`: the 16 scenario presets in parallel, every claim of
//! MODEL.md §7 evaluated from the runs, the visco-elastic comparison
//! ([`crate::study::viscosity`]), and DIR/REPORT.md with SVG figures.

use super::{CliError, EXIT_OK, EXIT_SOLVER, ReproduceArgs, parallel_map, workers};
use crate::artifacts::atomic::write_atomic;
use crate::artifacts::names::{
    FIGURES_DIR, REPORT_MD, RUNS_DIR, VISCOSITY_PROBE_SVG, VISCOSITY_SWITCHES_SVG, safe_name,
};
use crate::model::overrides;
use crate::presets;
use crate::study::claims::{self, Runs};
use crate::study::outcomes::ANISO_SHARE;
use crate::study::report::{self, Field, RunInfo};
use crate::study::runner::{self, RunOptions, RunOutcome, StudyError};
use crate::study::viscosity;
use std::path::Path;
use std::time::Instant;

/// Hours between the profiles of the kymographs.
pub const FRAME_HOURS: f64 = 6.0;

/// Runs the scenarios, prints one line per claim, writes the report.
pub fn run(args: &ReproduceArgs) -> Result<u8, CliError> {
    let start = Instant::now();
    let sets = args.overrides.parse()?;
    // The folder is locked (and an unwritable one refused) before anything computes.
    let out = crate::artifacts::follow_out(&args.out);
    let _lock = super::lock_folder(&out)?;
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
        &out,
        &jobs,
        &mut done,
        &results,
        &args.overrides.set,
        wall,
        &visco,
    )?;
    crate::cli::say!("wrote {}", args.out.join(REPORT_MD).display());
    if args.strict && passed < results.len() {
        return Ok(EXIT_SOLVER);
    }
    Ok(EXIT_OK)
}

fn write_report(
    dir: &Path,
    jobs: &[(presets::Preset, crate::Params)],
    done: &mut [RunOutcome],
    results: &[claims::ClaimResult],
    sets: &[String],
    wall: f64,
    visco: &[viscosity::ViscosityRun],
) -> Result<(), CliError> {
    let io = |e: std::io::Error| CliError::io(dir, e);
    let figs = dir.join(FIGURES_DIR);
    std::fs::create_dir_all(&figs).map_err(io)?;
    let mut infos = Vec::new();
    for ((preset, _), o) in jobs.iter().zip(done.iter_mut()) {
        let s = &o.series;
        let name = safe_name(&o.preset);
        write_atomic(
            &figs.join(format!("{name}-probe.svg")),
            report::probe_svg(s).as_bytes(),
        )
        .map_err(io)?;
        for (field, tag) in [
            (Field::Xi, "xi"),
            (Field::Pressure, "p"),
            (Field::Oxygen, "c"),
        ] {
            let svg = report::kymograph_svg(&o.preset, &s.frames, field, s.end_days);
            write_atomic(&figs.join(format!("{name}-{tag}.svg")), svg.as_bytes()).map_err(io)?;
        }
        let run_dir = dir.join(RUNS_DIR).join(&name);
        let name = o.preset.clone();
        o.write(&run_dir, &name, sets)?;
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
    write_atomic(
        &figs.join(VISCOSITY_SWITCHES_SVG),
        viscosity::switches_svg(visco).as_bytes(),
    )
    .map_err(io)?;
    write_atomic(
        &figs.join(VISCOSITY_PROBE_SVG),
        viscosity::probe_svg(visco).as_bytes(),
    )
    .map_err(io)?;
    write_atomic(&dir.join(REPORT_MD), md.as_bytes()).map_err(io)
}
