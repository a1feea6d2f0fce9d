//! A sweep: the Cartesian product of a few keys' values ([`Vary`], [`combinations`]), one
//! run per combination in its own folder ([`folder`]), and `index.csv`, one row of headline
//! results per run ([`Headline`]). The index is a journal
//! ([`crate::artifacts::journal`]): a row is appended once its run's files are committed,
//! so a killed sweep resumes with the runs it had not finished ([`Sweep::open`],
//! [`Sweep::run`]). [`SweepPlan`] (`sweep.json`) is what a resume, a sweep into an old
//! folder and `collect` check.

use crate::artifacts;
use crate::artifacts::journal::{self, JournalError};
use crate::artifacts::lock::Lock;
use crate::artifacts::names::{INDEX_CSV, safe_name};
use crate::artifacts::rows::{self, Bound, IndexTail, TableError};
use crate::artifacts::summary::Summary;
use crate::model::Params;
use crate::study::outcomes::{AtDays, OutcomeDays, TIMED};
use crate::study::plan::{Entry, Plan};
use crate::study::runner::{self, RunOptions, RunOutcome, StudyError};
use std::path::{Path, PathBuf};

/// One varied key and its values, as typed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Vary {
    /// Dotted key.
    pub key: String,
    /// The values as typed, in order.
    pub values: Vec<String>,
}

/// Every combination, as lists of (key, value) (first key slowest).
pub fn combinations(varies: &[Vary]) -> Vec<Vec<(String, String)>> {
    let mut out: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for v in varies {
        out = out
            .into_iter()
            .flat_map(|combo| {
                v.values.iter().map(move |value| {
                    let mut c = combo.clone();
                    c.push((v.key.clone(), value.clone()));
                    c
                })
            })
            .collect();
    }
    out
}

/// Folder name of combination `i`: its number and its `key=value`s, made safe.
pub fn folder(i: usize, combo: &[(String, String)]) -> String {
    let parts: Vec<String> = combo.iter().map(|(k, v)| format!("{k}={v}")).collect();
    safe_name(&format!("{i:03}_{}", parts.join("_")))
}

/// Version of `sweep.json`. 2: the plan's identity, the preset, the base parameters'
/// identity, the field spacing and each run's overrides (what a resume and `collect` check).
pub const PLAN_VERSION: u32 = 2;

/// The largest `sweep.json` read.
pub(crate) const MAX_PLAN_BYTES: u64 = 64 << 20;

/// The longest `index.csv` line read.
pub const MAX_INDEX_ROW_BYTES: usize = 64 << 10;

/// What every sweep saves as `DIR/sweep.json`: what `poromix collect DIR` needs to build
/// `index.csv` from the folders, and what a resume or a sweep into an old folder compares.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepPlan {
    /// Format version ([`PLAN_VERSION`]).
    pub version: u32,
    /// The plan's identity ([`SweepPlan::identity`]), the last field of every `index.csv`
    /// row.
    pub study: String,
    /// The preset's name.
    pub preset: String,
    /// The identity of the parameters every combination starts from (the preset with the
    /// `--set` overrides).
    pub base: String,
    /// Hours between full-field rows.
    pub field_every_hours: f64,
    /// The header of `index.csv` ([`rows::index_columns`], then the per-day columns of
    /// [`SweepPlan::outcome_days`] after the varied keys).
    pub header: String,
    /// The days of `--outcome-days`, as given (ascending): each [`TIMED`] quantity has a
    /// column `NAME@DAY` a day. Absent when none, so that the plan of a sweep without
    /// them, and its identity, are what they were.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub outcome_days: Vec<String>,
    /// Every run's folder (under DIR), its varied values and all its overrides.
    pub folders: Vec<PlannedRun>,
}

/// One run of a [`SweepPlan`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlannedRun {
    /// Its folder under DIR.
    pub folder: String,
    /// The values of the varied keys, as typed.
    pub values: Vec<String>,
    /// Every `--set` of the run (the fixed ones, then the varied), as its `summary.json`
    /// lists them.
    pub overrides: Vec<String>,
}

impl SweepPlan {
    /// The plan of a sweep of `preset` from `base` varying `keys`, its identity filled in.
    pub fn new(
        preset: &str,
        base: &Params,
        field_every_hours: f64,
        keys: &[String],
        days: &OutcomeDays,
        folders: Vec<PlannedRun>,
    ) -> Self {
        let mut header = rows::index_columns(keys);
        let names: Vec<&str> = TIMED.iter().map(|o| o.name).collect();
        header.splice(1 + keys.len()..1 + keys.len(), days.columns(&names));
        let mut plan = Self {
            version: PLAN_VERSION,
            study: String::new(),
            preset: preset.to_string(),
            base: artifacts::identity(serde_json::to_string(base).unwrap_or_default().as_bytes()),
            field_every_hours,
            header: header.join(","),
            outcome_days: days.texts(),
            folders,
        };
        plan.study = plan.identity();
        plan
    }

    /// The identity of everything but [`SweepPlan::study`].
    pub fn identity(&self) -> String {
        let bare = Self {
            study: String::new(),
            ..self.clone()
        };
        artifacts::identity(serde_json::to_string(&bare).unwrap_or_default().as_bytes())
    }

    /// Reads `path`, refusing another version and an edited plan (the reason in words).
    pub fn load(path: &Path) -> Result<Self, artifacts::ReadError> {
        use artifacts::ReadError;
        let text = artifacts::read_text_bounded(path, MAX_PLAN_BYTES)
            .map_err(|e| ReadError::unreadable(path, &e))?;
        let version = serde_json::from_str::<serde_json::Value>(&text)
            .ok()
            .and_then(|v| v["version"].as_u64());
        if let Some(found) = version.filter(|&v| v != u64::from(PLAN_VERSION)) {
            return Err(ReadError::Version {
                path: path.to_path_buf(),
                found,
                reads: u64::from(PLAN_VERSION),
            });
        }
        let plan: Self = serde_json::from_str(&text).map_err(|e| ReadError::NotA {
            path: path.to_path_buf(),
            what: "sweep plan",
            reason: e.to_string(),
        })?;
        if plan.identity() != plan.study {
            return Err(ReadError::Edited {
                path: path.to_path_buf(),
                identity: plan.study.clone(),
            });
        }
        Ok(plan)
    }

    /// What `index.csv` holds, as a journal: the plan's header, its identity, and at most
    /// twice as many rows as runs of at most [`MAX_INDEX_ROW_BYTES`].
    pub fn journal(&self) -> journal::Layout {
        journal::Layout {
            columns: self.header.split(',').map(str::to_string).collect(),
            identity: self.study.clone(),
            bound: Bound {
                row_bytes: MAX_INDEX_ROW_BYTES,
                lines: self.folders.len().saturating_mul(2).saturating_add(1),
            },
        }
    }

    /// `index.csv` as `collect` builds it: the header and the row of each run in `runs`.
    pub fn index_text(&self, runs: &[(&PlannedRun, Headline)]) -> std::io::Result<Vec<u8>> {
        let mut text = rows::header_line(&self.journal().columns)?;
        for (run, h) in runs {
            text.extend(h.line(&run.folder, &run.values, &self.study)?);
        }
        Ok(text)
    }
}

/// A run's headline results: one `index.csv` row, from the run itself or from the
/// `summary.json` it wrote (a run made elsewhere).
#[derive(Debug, Clone, PartialEq)]
pub struct Headline {
    /// Reached time.end_days.
    pub completed: bool,
    /// Time reached, days.
    pub t_days: f64,
    /// Final probe fractions.
    pub phi: [f64; 4],
    /// First time the probe is anisotropic, days.
    pub onset: Option<f64>,
    /// Largest |p|, dyne/cm².
    pub peak_pressure: f64,
    /// The solver's stop, in words ("" when completed).
    pub stop: String,
    /// The [`TIMED`] values on each day of the plan's `outcome_days` ([`AtDays::values`];
    /// NaN, an empty field: the run did not reach the day).
    pub at_days: Vec<f64>,
}

impl Headline {
    /// From a run just made.
    pub fn of(o: &RunOutcome) -> Self {
        let s = &o.series;
        Self {
            completed: o.completed(),
            t_days: s.last_t(),
            phi: s.phi.last().copied().unwrap_or_default(),
            onset: s.probe_anisotropy_onset(),
            peak_pressure: o.peak_pressure(),
            stop: o.error.as_ref().map_or(String::new(), |e| e.to_string()),
            at_days: Vec::new(),
        }
    }

    /// From a run's `summary.json` ([`RunOutcome::summary`]).
    pub fn from_summary(s: &Summary) -> Self {
        let phi = s
            .final_probe
            .map_or([f64::NAN; 4], |f| [f.phi_n, f.phi_v, f.phi_q, f.phi_ecm]);
        Self {
            completed: s.completed,
            t_days: s.t_days,
            phi,
            onset: s.anisotropy_onset_probe_days,
            peak_pressure: s.peak_pressure,
            stop: s.stop.as_ref().map_or(String::new(), |e| e.message.clone()),
            at_days: Vec::new(),
        }
    }

    /// The `index.csv` line (with its newline) of the run in `folder` with the varied
    /// `values`, the sweep's identity `sweep` last.
    pub fn line(&self, folder: &str, values: &[String], sweep: &str) -> std::io::Result<Vec<u8>> {
        let tail = IndexTail {
            completed: self.completed,
            t_days: self.t_days,
            phi_n: self.phi[0],
            phi_v: self.phi[1],
            phi_q: self.phi[2],
            phi_ecm: self.phi[3],
            anisotropy_onset_probe_days: self.onset,
            peak_pressure: self.peak_pressure,
            stop: self.stop.clone(),
            sweep: sweep.to_string(),
        };
        let leading: Vec<String> = values
            .iter()
            .cloned()
            .chain(self.at_days.iter().map(|v| {
                if v.is_finite() {
                    format!("{v:e}")
                } else {
                    String::new()
                }
            }))
            .collect();
        rows::index_line(folder, &leading, &tail)
    }
}

/// Why a sweep stopped before its runs were done.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// `index.csv` is not this sweep's or cannot be read (bad input).
    #[error("{}: {why}; choose another --out", path.display())]
    Index {
        /// The index.
        path: PathBuf,
        /// Why, in words.
        why: String,
    },
    /// A run could not be carried out or its files not written.
    #[error(transparent)]
    Run(#[from] StudyError),
}

/// A sweep ready to run: its plan and each planned run's parameters.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The preset's name (what each run reports).
    pub preset: String,
    /// The preset name or file as given (each `summary.json`'s source).
    pub target: String,
    /// The plan; its runs in order.
    pub plan: SweepPlan,
    /// The parameters of each run of the plan, in its order.
    pub params: Vec<Params>,
}

/// A sweep's `index.csv`, open: what it holds already, and the plan of the runs not in it
/// (journaled to it, holding the sweep folder's lock).
#[derive(Debug)]
pub struct Index {
    plan: Plan<usize>,
    path: PathBuf,
    /// The folders listed already and whether each run completed.
    pub done: Vec<(String, bool)>,
}

impl Index {
    /// The index's file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// How many runs of the sweep are still to make.
    pub fn todo(&self) -> usize {
        self.plan.runs().len()
    }
}

/// One run a sweep made.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRun {
    /// Its folder under the sweep's.
    pub folder: String,
    /// Its headline results (the row appended).
    pub headline: Headline,
}

/// What a sweep did.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepReport {
    /// The index written.
    pub index: PathBuf,
    /// Runs listed in the index before (a resume).
    pub already: usize,
    /// The runs made this time, in plan order.
    pub ran: Vec<SweepRun>,
    /// Every run of the index, before and now, completed.
    pub completed: bool,
}

impl Sweep {
    /// Opens `out/index.csv` (creating it with its header) as the journal of the plan of
    /// the runs not listed there (a killed sweep's finished runs are not run again), on
    /// `threads` workers, holding `lock` (the folder's). Rows of another sweep are refused.
    pub fn open(&self, out: &Path, lock: Lock, threads: usize) -> Result<Index, SweepError> {
        let path = out.join(INDEX_CSV);
        let layout = self.plan.journal();
        let keys = (layout.columns.len()).saturating_sub(1 + rows::columns::<IndexTail>().len());
        let runs = Plan::new((0..self.plan.folders.len()).collect(), threads).with_lock(lock);
        let (plan, records) = runs.resume(&path, &layout).map_err(|e| match e {
            JournalError::Read { path, source } => SweepError::Index {
                path,
                why: match source {
                    TableError::Header { expected, .. } => {
                        format!("it belongs to another sweep (its header is not `{expected}`)")
                    }
                    TableError::Foreign {
                        row,
                        found,
                        expected,
                    } => format!(
                        "the row of {row} is of sweep {found}, not of this sweep {expected}"
                    ),
                    e => e.to_string(),
                },
            },
            JournalError::Write { path, source } => StudyError::io(&path, source).into(),
        })?;
        let done: Vec<(String, bool)> = records
            .iter()
            .map(|r| {
                let field = |k: usize| String::from_utf8_lossy(&r[k]).into_owned();
                (field(0), field(1 + keys) == "true")
            })
            .collect();
        let folders = &self.plan.folders;
        let plan = plan.retain(|&i| !done.iter().any(|(f, _)| *f == folders[i].folder));
        Ok(Index { plan, path, done })
    }

    /// Makes every run of `index`'s plan into `out`, appending each one's row to the index
    /// once its files are committed; `on_run` hears of each run as it ends.
    pub fn run(
        &self,
        out: &Path,
        index: &Index,
        on_run: impl Fn(&str, &RunOutcome) + Sync,
    ) -> Result<SweepReport, SweepError> {
        let ran = index.plan.execute(
            |&i| {
                let (run, params) = (&self.plan.folders[i], &self.params[i]);
                let dir = out.join(&run.folder);
                let opts = RunOptions {
                    field_every_hours: self.plan.field_every_hours,
                    files: Some(dir.clone()),
                    history: false,
                };
                let days: Vec<f64> = self
                    .plan
                    .outcome_days
                    .iter()
                    .map(|d| d.parse().unwrap_or(f64::NAN))
                    .collect();
                let mut at = AtDays::new(&days);
                let mut outcome =
                    runner::execute_with(&self.preset, params.clone(), &opts, &mut [&mut at])?;
                outcome.write(&dir, &self.target, &run.overrides)?;
                let mut headline = Headline::of(&outcome);
                if !days.is_empty() {
                    headline.at_days = at.values();
                }
                let line = headline
                    .line(&run.folder, &run.values, &self.plan.study)
                    .map_err(|e| StudyError::io(index.path(), e))?;
                Ok::<_, SweepError>(Entry {
                    value: (headline, outcome),
                    line,
                })
            },
            |&i, (headline, outcome)| {
                let folder = &self.plan.folders[i].folder;
                on_run(folder, &outcome);
                SweepRun {
                    folder: folder.clone(),
                    headline,
                }
            },
        )?;
        let completed =
            index.done.iter().all(|(_, c)| *c) && ran.iter().all(|r| r.headline.completed);
        Ok(SweepReport {
            index: index.path().to_path_buf(),
            already: index.done.len(),
            ran,
            completed,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn product_and_names() {
        let v = vec![
            Vary {
                key: "cells.k_g".into(),
                values: vec!["1e-7".into(), "1e-5".into()],
            },
            Vary {
                key: "time.dt_hours".into(),
                values: vec!["1".into(), "0.5".into(), "0.25".into()],
            },
        ];
        let c = combinations(&v);
        assert_eq!(c.len(), 6);
        assert_eq!(c[1][1].1, "0.5");
        assert_eq!(folder(1, &c[1]), "001_cells.k_g=1e-7_time.dt_hours=0.5");
    }

    /// A sweep made through the library: its report lists each run with its headline, and
    /// a second call finds every run done in the index and runs none.
    #[test]
    fn a_sweep_reports_its_runs_and_resumes_from_its_index() {
        let mut base = crate::presets::builtin("static-ic1-kg1-csat")
            .unwrap()
            .params;
        base.domain.elements = 10;
        base.time.end_days = 0.25;
        let varies = [Vary {
            key: "cells.k_g".into(),
            values: vec!["1e-7".into(), "1e-5".into()],
        }];
        let mut folders = Vec::new();
        let mut params = Vec::new();
        for (i, combo) in combinations(&varies).iter().enumerate() {
            let mut p = base.clone();
            p.cells.k_g = combo[0].1.parse().unwrap();
            folders.push(PlannedRun {
                folder: folder(i, combo),
                values: vec![combo[0].1.clone()],
                overrides: vec![format!("cells.k_g={}", combo[0].1)],
            });
            params.push(p);
        }
        let sweep = Sweep {
            preset: "static-ic1-kg1-csat".into(),
            target: "static-ic1-kg1-csat".into(),
            plan: SweepPlan::new(
                "static-ic1-kg1-csat",
                &base,
                6.0,
                &["cells.k_g".into()],
                &OutcomeDays::default(),
                folders,
            ),
            params,
        };
        let tmp = tempfile::tempdir().unwrap();
        let lock = || Lock::inside(tmp.path()).unwrap();
        let index = sweep.open(tmp.path(), lock(), 2).unwrap();
        assert!(index.done.is_empty());
        let report = sweep.run(tmp.path(), &index, |_, _| {}).unwrap();
        assert_eq!(report.already, 0);
        assert_eq!(report.ran.len(), 2);
        assert!(report.completed);
        assert!(report.ran.iter().all(|r| r.headline.t_days == 0.25));
        drop(index);
        let index = sweep.open(tmp.path(), lock(), 1).unwrap();
        assert_eq!(index.done.len(), 2);
        assert_eq!(index.todo(), 0);
        let again = sweep.run(tmp.path(), &index, |_, _| {}).unwrap();
        assert_eq!((again.already, again.ran.len()), (2, 0));
        let text = std::fs::read_to_string(tmp.path().join(INDEX_CSV)).unwrap();
        assert_eq!(text.lines().next(), Some(sweep.plan.header.as_str()));
        assert_eq!(text.lines().count(), 3);
    }
}
