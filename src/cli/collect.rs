//! `poromix collect DIR`: gathers the results of jobs printed by `--emit-jobs` and run
//! elsewhere (GNU parallel, a Slurm array, other machines sharing DIR):
//!
//! - a sensitivity study (`DIR/design.json`): merges `DIR/slices/*.csv` (and any
//!   `DIR/samples.csv`) into `DIR/samples.csv`, then writes the indices, charts and
//!   `SENSITIVITY.md`; it refuses while a run is missing and says which slices are short;
//! - a sweep (`DIR/sweep.json`): builds `DIR/index.csv` from each folder's `summary.json`,
//!   listing the folders not done.

use super::sensitivity::{self, load_design};
use super::{CliError, EXIT_OK, EXIT_SOLVER};
use crate::artifacts::atomic::write_atomic;
use crate::artifacts::lock::Lock;
use crate::artifacts::names::{
    DATAPACKAGE_JSON, DESIGN_JSON, INDEX_CSV, SAMPLES_CSV, SLICES_DIR, SUMMARY_JSON, SWEEP_JSON,
    parse_slice_name,
};
use crate::artifacts::rows::IndexTail;
use crate::artifacts::schema::Described as _;
use crate::artifacts::summary::Summary;
use crate::stats::{Design, Samples};
use crate::study::sweep::{Headline, SweepPlan};
use clap::Args;
use std::path::{Path, PathBuf};

/// Arguments of `collect`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:
  poromix collect out/sa-farm               # after every `sensitivity --slice` job has run
  poromix collect out/dt                    # after every `poromix run` of `sweep --emit-jobs`")]
pub struct CollectArgs {
    /// The `--out` folder of `sensitivity --emit-jobs K` or `sweep --emit-jobs`.
    pub dir: PathBuf,
}

/// Collects a study or a sweep, holding the folder's lock (a study or a sweep writing
/// there, or another collect, is refused).
pub fn run(args: &CollectArgs) -> Result<u8, CliError> {
    let dir = &crate::artifacts::follow_out(&args.dir);
    let found = |name: &str| dir.join(name).is_file();
    let (study, sweep) = (found(DESIGN_JSON), found(SWEEP_JSON));
    if study {
        let lock = super::lock_folder(dir)?;
        collect_study(dir, &lock)
    } else if sweep {
        let _lock = super::lock_folder(dir)?;
        collect_sweep(dir)
    } else {
        Err(CliError::input(format!(
            "{}: neither design.json (sensitivity --emit-jobs) nor sweep.json (sweep --emit-jobs) is there",
            dir.display()
        )))
    }
}

fn collect_study(dir: &Path, lock: &Lock) -> Result<u8, CliError> {
    let design = load_design(&dir.join(DESIGN_JSON))?;
    let mut samples = Samples::default();
    let mut files = Vec::new();
    let main = dir.join(SAMPLES_CSV);
    if main.is_file() {
        files.push(main.clone());
    }
    let slices = dir.join(SLICES_DIR);
    if slices.is_dir() {
        let mut found: Vec<PathBuf> = std::fs::read_dir(&slices)
            .map_err(|e| CliError::input(format!("cannot read {}: {e}", slices.display())))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "csv"))
            .collect();
        found.sort();
        files.extend(found);
    }
    for f in &files {
        let file = std::fs::File::open(f)
            .map_err(|e| CliError::input(format!("cannot read {}: {e}", f.display())))?;
        let part = Samples::read(&design, file)
            .map_err(|e| CliError::input(format!("{}: {e}", f.display())))?;
        samples
            .merge(part)
            .map_err(|e| CliError::input(format!("{}: {e}", f.display())))?;
    }
    let missing = samples.missing(&design);
    if !missing.is_empty() {
        let short = short_slices(&design, &samples, &missing, &files);
        return Err(CliError::input(format!(
            "{}: {} of {} runs are not done yet ({short}); run those jobs (they resume) and collect again",
            dir.display(),
            missing.len(),
            design.rows()
        )));
    }
    write_atomic(&main, samples.to_csv(&design).as_bytes()).map_err(|e| CliError::io(&main, e))?;
    sensitivity::write_package(dir, &design)?;
    super::say!(
        "collected {} runs from {} file(s) into {}",
        design.rows(),
        files.len(),
        main.display()
    );
    let command = format!(
        "poromix collect {}",
        super::sweep::shell_quote(&dir.to_string_lossy())
    );
    sensitivity::finish(dir, lock, &design, &samples, &command, None)
}

/// Which slices hold the missing runs (for each K of the slice files found), else the
/// first missing runs.
fn short_slices(
    design: &Design,
    samples: &Samples,
    missing: &[usize],
    files: &[PathBuf],
) -> String {
    let mut ks: Vec<usize> = files
        .iter()
        .filter_map(|f| {
            let (i, k) = parse_slice_name(f.file_name()?.to_str()?)?;
            (1 <= i && i <= k && k <= design.samples).then_some(k)
        })
        .collect();
    ks.sort_unstable();
    ks.dedup();
    let mut parts = Vec::new();
    for k in ks {
        let short: Vec<String> = (1..=k)
            .filter(|&i| {
                design
                    .slice_rows(i, k)
                    .any(|r| !samples.rows.contains_key(&r))
            })
            .map(|i| format!("{i}/{k}"))
            .collect();
        if !short.is_empty() {
            parts.push(format!("slices {} short", short.join(", ")));
        }
    }
    if parts.is_empty() {
        let shown: Vec<String> = missing.iter().take(5).map(usize::to_string).collect();
        parts.push(format!(
            "runs {}{}",
            shown.join(", "),
            if missing.len() > 5 { ", …" } else { "" }
        ));
    }
    parts.join("; ")
}

fn collect_sweep(dir: &Path) -> Result<u8, CliError> {
    let plan =
        SweepPlan::load(&dir.join(SWEEP_JSON)).map_err(|e| CliError::input(e.to_string()))?;
    if !plan.outcome_days.is_empty() {
        return Err(CliError::input(format!(
            "{}: a sweep with --outcome-days: collect cannot rebuild its per-day columns from the runs' summaries; run the sweep's command again to resume it",
            dir.display()
        )));
    }
    let mut rows = Vec::new();
    let mut missing = Vec::new();
    // Every folder that cannot be collected, each with why: all of them are said at once.
    let mut bad = Vec::new();
    let mut all_completed = true;
    for run in &plan.folders {
        let path = dir.join(&run.folder).join(SUMMARY_JSON);
        if !path.exists() {
            missing.push(run.folder.as_str());
            continue;
        }
        let summary = match Summary::read(&path) {
            Ok(s) => s,
            Err(e) => {
                bad.push(e.to_string());
                continue;
            }
        };
        if summary.preset != plan.preset || summary.overrides != run.overrides {
            bad.push(format!(
                "{} is another run's (preset {}, overrides {:?}; this sweep's run there: preset {}, overrides {:?})",
                path.display(),
                summary.preset,
                summary.overrides,
                plan.preset,
                run.overrides
            ));
            continue;
        }
        let h = Headline::from_summary(&summary);
        all_completed &= h.completed;
        rows.push((run, h));
    }
    let out = dir.join(INDEX_CSV);
    let index = plan.index_text(&rows).map_err(|e| CliError::io(&out, e))?;
    write_atomic(&out, &index).map_err(|e| CliError::io(&out, e))?;
    let columns = plan.journal().columns;
    let keys = &columns[1..columns
        .len()
        .saturating_sub(IndexTail::COLUMNS.len())
        .max(1)];
    let package = dir.join(DATAPACKAGE_JSON);
    crate::artifacts::schema::sweep_package(keys, Vec::new())
        .and_then(|text| write_atomic(&package, &text))
        .map_err(|e| CliError::io(&package, e))?;
    super::say!(
        "wrote {}: {} of {} runs",
        out.display(),
        rows.len(),
        plan.folders.len()
    );
    if !missing.is_empty() {
        super::say!("not done yet ({}): {}", missing.len(), missing.join(", "));
    }
    if !bad.is_empty() {
        return Err(CliError::input(format!(
            "{} folder(s) hold no summary of this sweep's run: {}; remove each and run its job again",
            bad.len(),
            bad.join("; ")
        )));
    }
    if !missing.is_empty() {
        return Ok(EXIT_SOLVER);
    }
    Ok(if all_completed { EXIT_OK } else { EXIT_SOLVER })
}
