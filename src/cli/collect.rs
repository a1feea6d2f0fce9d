//! `poromix collect DIR`: gathers the results of jobs printed by `--emit-jobs` and run
//! elsewhere (GNU parallel, a Slurm array, other machines sharing DIR):
//!
//! - a sensitivity study (`DIR/design.json`): merges `DIR/slices/*.csv` (and any
//!   `DIR/samples.csv`) into `DIR/samples.csv`, then writes the indices, charts and
//!   `SENSITIVITY.md`; it refuses while a run is missing and says which slices are short;
//! - a sweep (`DIR/sweep.json`): builds `DIR/index.csv` from each folder's `summary.json`,
//!   listing the folders not done.

use super::sensitivity::{self, load_design, slice_name};
use super::sweep::{Headline, SweepPlan};
use super::{CliError, EXIT_OK, EXIT_SOLVER};
use crate::study::output::write_atomic;
use crate::study::sensitivity::{Design, Samples};
use clap::Args;
use std::path::{Path, PathBuf};

/// Arguments of `collect`.
#[derive(Debug, Args)]
pub struct CollectArgs {
    /// The `--out` folder of `sensitivity --emit-jobs K` or `sweep --emit-jobs`.
    pub dir: PathBuf,
}

/// Collects a study or a sweep.
pub fn run(args: &CollectArgs) -> Result<u8, CliError> {
    let dir = &args.dir;
    if dir.join("design.json").is_file() {
        collect_study(dir)
    } else if dir.join("sweep.json").is_file() {
        collect_sweep(dir)
    } else {
        Err(CliError::input(format!(
            "{}: neither design.json (sensitivity --emit-jobs) nor sweep.json (sweep --emit-jobs) is there",
            dir.display()
        )))
    }
}

fn read(path: &Path) -> Result<String, CliError> {
    std::fs::read_to_string(path)
        .map_err(|e| CliError::input(format!("cannot read {}: {e}", path.display())))
}

fn collect_study(dir: &Path) -> Result<u8, CliError> {
    let design = load_design(&dir.join("design.json"))?;
    let mut samples = Samples::default();
    let mut files = Vec::new();
    let main = dir.join("samples.csv");
    if main.is_file() {
        files.push(main.clone());
    }
    let slices = dir.join("slices");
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
        let part = Samples::read(&design, &read(f)?)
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
    sensitivity::finish(dir, &design, &samples, &command, None)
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
            let name = f.file_name()?.to_str()?;
            let (i, k) = name
                .strip_prefix("slice-")?
                .strip_suffix(".csv")?
                .split_once("-of-")?;
            let (i, k) = (i.parse::<usize>().ok()?, k.parse::<usize>().ok()?);
            (slice_name(i, k) == name && 1 <= i && i <= k && k <= design.samples).then_some(k)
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
    let path = dir.join("sweep.json");
    let plan: SweepPlan = serde_json::from_str(&read(&path)?).map_err(|e| {
        CliError::input(format!("{}: not a poromix sweep plan: {e}", path.display()))
    })?;
    let mut index = format!("{}\n", plan.header);
    let mut missing = Vec::new();
    let mut all_completed = true;
    for run in &plan.folders {
        let summary = dir.join(&run.folder).join("summary.json");
        let headline = std::fs::read_to_string(&summary)
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| Headline::from_summary(&v));
        match headline {
            Some(h) => {
                all_completed &= h.completed;
                index.push_str(&h.row(&run.folder, &run.values));
            }
            None => missing.push(run.folder.as_str()),
        }
    }
    let out = dir.join("index.csv");
    write_atomic(&out, index.as_bytes()).map_err(|e| CliError::io(&out, e))?;
    super::say!(
        "wrote {}: {} of {} runs",
        out.display(),
        plan.folders.len() - missing.len(),
        plan.folders.len()
    );
    if !missing.is_empty() {
        super::say!("not done yet ({}): {}", missing.len(), missing.join(", "));
        return Ok(EXIT_SOLVER);
    }
    Ok(if all_completed { EXIT_OK } else { EXIT_SOLVER })
}
