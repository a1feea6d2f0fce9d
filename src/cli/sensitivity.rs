//! `poromix sensitivity`: global sensitivity of a run's outcomes to its parameters
//! ([`crate::stats`]), on this machine or, with `--emit-jobs K`, as K slices
//! for other machines that `poromix collect` merges.

use super::progress::Progress;
use super::sweep::shell_quote;
use super::{CliError, EXIT_OK, load_target, workers};
use crate::artifacts;
use crate::artifacts::atomic::write_atomic;
use crate::artifacts::lock::Lock;
use crate::artifacts::names::{
    DATAPACKAGE_JSON, DESIGN_JSON, REPORT_DIR, RUNS_DIR, SAMPLES_CSV, SENSITIVITY_MD, SLICES_DIR,
    slice_name,
};
use crate::model::overrides;
use crate::report::sensitivity::{self as report, ReportError};
use crate::stats::indices::Ranked;
use crate::stats::runs::{Rows, RunsError, Timing};
use crate::stats::{DESIGN_VERSION, Design, Factor, Method, Samples, parse_factor};
use clap::Args;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Arguments of `sensitivity`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:
  poromix sensitivity static-ic1-kg2-csat --vary cells.k_g=1e-7:1e-5:log \\
      --vary cells.beta=5e-6:2e-5 --method sobol --samples 256 --out out/sa
  poromix sensitivity static-ic1-kg2-csat --vary cells.k_g=1e-7:1e-5:log --vary cells.beta=5e-6:2e-5 \\
      --out out/sa --emit-jobs 8 | parallel -j 8 && poromix collect out/sa")]
pub struct SensitivityArgs {
    /// Preset name or TOML file (not with --design).
    #[arg(required_unless_present = "design")]
    pub target: Option<String>,
    /// A varied parameter and its range, uniform (`KEY=LO:HI`, or `:lin`) or log-uniform
    /// (`KEY=LO:HI:log`), e.g. `cells.k_g=1e-7:1e-5:log` (repeatable).
    #[arg(long = "vary", value_name = "KEY=LO:HI[:log]")]
    pub vary: Vec<String>,
    /// Morris elementary effects (screening, few runs) or Sobol indices.
    #[arg(long, value_enum, default_value = "sobol")]
    pub method: Method,
    /// Sobol: base samples N, N(d + 2) runs (N(2d + 2) with --second-order); Morris:
    /// trajectories r, r(d + 1) runs.
    #[arg(long, default_value_t = 256)]
    pub samples: usize,
    /// Sobol: also the second-order indices S_ij of every pair (the design adds the BA rows:
    /// N(2d + 2) runs), written to indices2.csv.
    #[arg(long)]
    pub second_order: bool,
    /// Seed of the sample points and of the bootstrap.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// `--outcome-days` (not with --design: a saved design has its days).
    #[command(flatten)]
    pub outcome_days: super::sweep::OutcomeDaysArg,
    /// The `--set`s.
    #[command(flatten)]
    pub overrides: super::SetArgs,
    /// Output directory: design.json, samples.csv and the report set report/ (indices.csv,
    /// charts/, SENSITIVITY.md).
    #[arg(long, required_unless_present = "design")]
    pub out: Option<PathBuf>,
    /// `--jobs`.
    #[command(flatten)]
    pub jobs: super::JobsArg,
    /// Also write each run's probe.csv, fields.csv and summary.json to DIR/runs/NNNNN.
    #[arg(long)]
    pub keep_runs: bool,
    /// Write the design and print K commands, each running one slice of the runs
    /// (for GNU parallel or a Slurm array); then `poromix collect DIR`.
    #[arg(long, value_name = "K", conflicts_with = "design")]
    pub emit_jobs: Option<usize>,
    /// Run one slice of a saved design: `--design DIR/design.json --slice I/K`.
    #[arg(long, value_name = "FILE", requires = "slice", conflicts_with_all = ["target", "vary", "out", "second_order"])]
    pub design: Option<PathBuf>,
    /// The slice to run, I of K (1 <= I <= K), with --design.
    #[arg(long, value_name = "I/K", requires = "design")]
    pub slice: Option<String>,
}

/// Runs the study, a slice of it, or prints its slices.
pub fn run(args: &SensitivityArgs) -> Result<u8, CliError> {
    if let Some(path) = &args.design {
        return run_slice(args, path);
    }
    let (Some(target), Some(out)) = (&args.target, &args.out) else {
        return Err(CliError::input("sensitivity: give PRESET and --out DIR"));
    };
    let design = make_design(args, target)?;
    let out = &artifacts::follow_out(out);
    if let Some(k) = args.emit_jobs
        && (k == 0 || k > design.samples)
    {
        return Err(CliError::input(format!(
            "--emit-jobs {k}: out of range (allowed: 1..={}, the number of {})",
            design.samples,
            match design.method {
                Method::Sobol => "base samples",
                Method::Morris => "trajectories",
            }
        )));
    }
    let lock = super::lock_folder(out)?;
    // A study of an older format is refused with the reason, whatever it holds; one that is
    // still read is compared as read. Rows without their design could be another study's.
    super::save_or_check(
        &out.join(DESIGN_JSON),
        &design,
        "study",
        load_design,
        &[out.join(SAMPLES_CSV), out.join(SLICES_DIR)],
    )?;
    if let Some(k) = args.emit_jobs {
        let file = out.join(DESIGN_JSON);
        for i in 1..=k {
            let mut line = format!(
                "poromix sensitivity --design {} --slice {i}/{k} --jobs 1",
                shell_quote(&file.to_string_lossy())
            );
            if args.keep_runs {
                line.push_str(" --keep-runs");
            }
            super::say!("{line}");
        }
        return Ok(EXIT_OK);
    }
    let path = out.join(SAMPLES_CSV);
    let rows = Rows::open(
        &design,
        0..design.rows(),
        &path,
        lock,
        workers(args.jobs.jobs),
    )?;
    write_package(out, &design)?;
    let (samples, timing) = run_rows(&rows, &path, out, args)?;
    // Every run is in: the file in run order.
    write_atomic(&path, samples.to_csv(&design).as_bytes()).map_err(|e| CliError::io(&path, e))?;
    let command = command_line(args, target);
    finish(out, rows.lock(), &design, &samples, &command, Some(timing))
}

/// Writes the `datapackage.json` of the study's folder (the units and meanings of
/// `samples.csv`'s columns).
pub(super) fn write_package(out: &Path, design: &Design) -> Result<(), CliError> {
    let path = out.join(DATAPACKAGE_JSON);
    design
        .package()
        .and_then(|text| write_atomic(&path, &text))
        .map_err(|e| CliError::io(&path, e))
}

fn make_design(args: &SensitivityArgs, target: &str) -> Result<Design, CliError> {
    if args.vary.is_empty() {
        return Err(CliError::input(
            "sensitivity: give at least one --vary KEY=LO:HI[:log]",
        ));
    }
    let preset = load_target(target)?;
    let sets = args.overrides.parse()?;
    let base = overrides::apply(&preset.params, &sets)?;
    let mut factors = Vec::new();
    for raw in &args.vary {
        let f = parse_factor(raw, &base).map_err(|e| CliError::input(e.0))?;
        if factors.iter().any(|g: &Factor| g.key == f.key) {
            return Err(CliError::input(format!(
                "--vary {}: the key is varied twice",
                f.key
            )));
        }
        if sets.iter().any(|s| s.key == f.key) {
            return Err(CliError::input(format!(
                "--vary {}: the key is also fixed by --set",
                f.key
            )));
        }
        factors.push(f);
    }
    let days = args.outcome_days.parse()?;
    // Every run ends at the base's time.end_days, or, varied, at least at its range's low end.
    let end = factors
        .iter()
        .find(|f| f.key == "time.end_days")
        .map_or(base.time.end_days, |f| f.lo);
    days.check_end(end).map_err(CliError::input)?;
    let method = args.method;
    if args.second_order && method == Method::Morris {
        return Err(CliError::input(
            "--second-order: only with --method sobol (Morris screens main effects only)",
        ));
    }
    let design = Design {
        version: DESIGN_VERSION,
        target: target.to_string(),
        preset: preset.name,
        sets: args.overrides.texts(),
        base,
        factors,
        method,
        second_order: args.second_order,
        samples: args.samples,
        seed: args.seed,
        outcome_days: days.texts(),
    };
    // The factors and the method are checked above: what is left is `samples`.
    design
        .validate()
        .map_err(|e| CliError::input(format!("--{e}")))?;
    Ok(design)
}

/// Reads a saved design ([`Design::load`]); any failure is bad input.
pub(crate) fn load_design(path: &Path) -> Result<Design, CliError> {
    Design::load(path).map_err(|e| CliError::input(e.to_string()))
}

fn run_slice(args: &SensitivityArgs, path: &Path) -> Result<u8, CliError> {
    if args.outcome_days.outcome_days.is_some() {
        return Err(CliError::input(
            "--outcome-days: not with --design (the design holds the study's days)",
        ));
    }
    let design = load_design(path)?;
    let raw = args.slice.as_deref().unwrap_or("");
    let parsed = raw
        .split_once('/')
        .and_then(|(i, k)| {
            Some((
                i.trim().parse::<usize>().ok()?,
                k.trim().parse::<usize>().ok()?,
            ))
        })
        .filter(|&(i, k)| 1 <= i && i <= k && k <= design.samples);
    let Some((i, k)) = parsed else {
        return Err(CliError::input(format!(
            "--slice {raw}: expected I/K with 1 <= I <= K <= {}",
            design.samples
        )));
    };
    let dir = path.parent().unwrap_or(Path::new("."));
    let slices = dir.join(SLICES_DIR);
    let file = slices.join(slice_name(i, k));
    let lock = Lock::beside(&file).map_err(|e| CliError::io(&file, e))?;
    let rows = Rows::open(
        &design,
        design.slice_rows(i, k),
        &file,
        lock,
        workers(args.jobs.jobs),
    )?;
    let (samples, timing) = run_rows(&rows, &file, dir, args)?;
    let want = design.slice_rows(i, k).len();
    let have = design
        .slice_rows(i, k)
        .filter(|r| samples.rows.contains_key(r))
        .count();
    super::say!(
        "slice {i}/{k}: {have} of {want} runs in {} ({} this time, {:.2} s); `poromix collect {}` when every slice is done",
        file.display(),
        timing.runs,
        timing.wall_s,
        shell_quote(&dir.to_string_lossy())
    );
    Ok(EXIT_OK)
}

/// Runs the rows not yet in `file` (saying so when some are), with a progress bar, and
/// returns every complete row of the file; `--keep-runs` keeps each run in
/// `study/runs/NNNNN`.
fn run_rows(
    rows: &Rows,
    file: &Path,
    study: &Path,
    args: &SensitivityArgs,
) -> Result<(Samples, Timing), CliError> {
    let already = rows.already();
    if already > 0 {
        super::say!(
            "resuming {}: {already} runs already done, {} to go",
            file.display(),
            rows.todo()
        );
    }
    let progress = Mutex::new(Progress::runs("sensitivity", rows.todo()));
    let keep = args.keep_runs.then(|| study.join(RUNS_DIR));
    let ran = rows.run(keep.as_deref(), |n| {
        if let Ok(mut p) = progress.lock() {
            p.update(n as f64);
        }
    });
    if let Ok(mut p) = progress.lock() {
        p.finish();
    }
    Ok(ran?)
}

/// The rows' errors keep their meaning: a foreign samples file is bad input.
impl From<RunsError> for CliError {
    fn from(e: RunsError) -> Self {
        match e {
            RunsError::Samples { .. } => CliError::input(e.to_string()),
            RunsError::Run(e) => e.into(),
        }
    }
}

/// The command that reproduces the study, for the report.
fn command_line(args: &SensitivityArgs, target: &str) -> String {
    let mut c = format!("poromix sensitivity {}", shell_quote(target));
    for v in &args.vary {
        c.push_str(&format!(" --vary {}", shell_quote(v)));
    }
    c.push_str(&format!(
        " --method {} --samples {} --seed {}",
        args.method.name(),
        args.samples,
        args.seed
    ));
    if args.second_order {
        c.push_str(" --second-order");
    }
    c.push_str(&args.overrides.shell_words());
    if let Some(out) = &args.out {
        c.push_str(&format!(" --out {}", shell_quote(&out.to_string_lossy())));
    }
    c
}

/// With every row done: the report set DIR/report/ ([`report::write`], under the study
/// folder's `lock`), and a summary on stdout.
pub fn finish(
    dir: &Path,
    lock: &Lock,
    design: &Design,
    samples: &Samples,
    command: &str,
    timing: Option<Timing>,
) -> Result<u8, CliError> {
    let all = report::write(
        dir,
        lock,
        design,
        samples,
        command,
        timing,
        |path, report| {
            super::say!(
                "removed {} (an earlier poromix's; the report is now in {})",
                path.display(),
                report.display()
            );
        },
    )
    .map_err(|e| match e {
        ReportError::Missing { .. } => CliError::input(e.to_string()),
        ReportError::Io { path, source } => CliError::io(&path, source),
    })?;
    let report_dir = dir.join(REPORT_DIR);
    let stopped = samples.rows.values().filter(|o| !o.completed()).count();
    if let Some(t) = timing {
        super::say!(
            "{} runs ({} this time) in {:.2} s on {} threads: {} completed, {stopped} stopped",
            design.rows(),
            t.runs,
            t.wall_s,
            t.threads,
            design.rows() - stopped
        );
    }
    for o in &all {
        let (strong, weak) = o.ranking(design);
        let verdict = if o.factors.is_empty() {
            "undefined in too many runs".to_string()
        } else if o.variance == 0.0 {
            "constant over the runs".to_string()
        } else if strong.is_empty() && weak.is_empty() {
            "no parameter matters on its own".to_string()
        } else {
            let names = |v: &[Ranked]| {
                v.iter()
                    .map(|r| r.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let mut t = names(&strong);
            if !weak.is_empty() {
                t.push_str(&format!(
                    "{}may matter: {}",
                    if strong.is_empty() { "" } else { "; " },
                    names(&weak)
                ));
            }
            if let Some(w) = o.too_wide() {
                t.push_str(&format!(" (not converged: an S_T interval {w:.2} wide)"));
            }
            let (pairs, _) = o.interactions(design);
            if !pairs.is_empty() {
                t.push_str(&format!("; interacting: {}", names(&pairs)));
            }
            if let Some(w) = o.too_wide_second() {
                t.push_str(&format!(
                    " (second order not converged: an S_ij interval {w:.2} wide)"
                ));
            }
            t
        };
        super::say!("  {:<22} {verdict}", o.outcome);
    }
    super::say!("wrote {}", report_dir.join(SENSITIVITY_MD).display());
    Ok(EXIT_OK)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::design::POINTS_GENERATED;
    use clap::Parser;

    /// `--keep-runs` takes each run's point from the points generated once for the study
    /// (it once regenerated the whole design for every run: quadratic in the runs). Two
    /// studies, of 4 and of 16 runs, each with a seed of this test's own, generate their
    /// points equally often, and rarely.
    #[test]
    fn a_kept_study_generates_its_design_a_fixed_number_of_times() {
        let dir = tempfile::tempdir().unwrap();
        let mut generated = Vec::new();
        for (seed, samples) in [(0x6b65_6570_0004_u64, "2"), (0x6b65_6570_0016, "8")] {
            let out = dir.path().join(samples);
            let cli = crate::cli::Cli::try_parse_from([
                "poromix",
                "sensitivity",
                "static-ic1-kg1-csat",
                "--vary",
                "cells.k_g=1e-7:1e-6:log",
                "--method",
                "morris",
                "--samples",
                samples,
                "--seed",
                &seed.to_string(),
                "--keep-runs",
                "--jobs",
                "1",
                "--out",
                &out.to_string_lossy(),
                "--set",
                "time.end_days=0.25",
                "--set",
                "domain.elements=10",
            ])
            .unwrap();
            let Some(crate::cli::Command::Sensitivity(args)) = cli.command else {
                unreachable!("parsed as sensitivity")
            };
            assert_eq!(run(&args).unwrap(), EXIT_OK);
            let runs = std::fs::read_dir(out.join(RUNS_DIR))
                .unwrap()
                .filter(|e| {
                    !e.as_ref()
                        .unwrap()
                        .file_name()
                        .to_string_lossy()
                        .starts_with('.')
                })
                .count();
            assert_eq!(runs, 2 * samples.parse::<usize>().unwrap());
            generated.push(POINTS_GENERATED.lock().unwrap()[&seed]);
        }
        assert_eq!(generated[0], generated[1], "{generated:?}");
        assert!(generated[0] <= 3, "{generated:?}");
    }
}
