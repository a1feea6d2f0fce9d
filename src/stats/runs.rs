//! The runs of a sensitivity [`Design`]: a [`Plan`] of its rows, journaled to `samples.csv`
//! (or to a slice's file) so that a killed study resumes with the rows it had not finished
//! ([`Rows::open`]), each row run with only an [`OutcomeObserver`] watching, or with its
//! files kept ([`Rows::run`]).

use super::design::{Design, DesignError};
use super::samples::Samples;
use crate::artifacts::journal::JournalError;
use crate::artifacts::lock::Lock;
use crate::study::outcomes::{self, AtDays, OutcomeObserver, Outcomes};
use crate::study::plan::{Entry, Plan};
use crate::study::runner::{self, RunOptions, StudyError};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// What a finished study took.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Timing {
    /// Wall time of the study (this invocation), s.
    pub wall_s: f64,
    /// Sum of its runs' own wall times, s.
    pub runs_s: f64,
    /// Runs it carried out (the others were already in `samples.csv`).
    pub runs: usize,
    /// Worker threads.
    pub threads: usize,
}

/// Why the rows of a study could not be run.
#[derive(Debug, thiserror::Error)]
pub enum RunsError {
    /// The samples file is not this study's or cannot be read (bad input).
    #[error("{}: {why}; choose another --out", path.display())]
    Samples {
        /// The file.
        path: PathBuf,
        /// Why, in words.
        why: DesignError,
    },
    /// A run's files could not be written, or a row not appended.
    #[error(transparent)]
    Run(#[from] StudyError),
}

/// The rows of a design still to run, and those done already.
#[derive(Debug)]
pub struct Rows<'a> {
    design: &'a Design,
    plan: Plan<usize>,
    /// The study folder's lock, held as long as the rows (the report is written under it).
    lock: Lock,
    done: Samples,
    start: Instant,
}

impl<'a> Rows<'a> {
    /// Opens `file` (creating it with its header) as the journal of the plan of the rows of
    /// `range` not yet in it, on `threads` workers, holding `lock`.
    pub fn open(
        design: &'a Design,
        range: std::ops::Range<usize>,
        file: &Path,
        lock: Lock,
        threads: usize,
    ) -> Result<Self, RunsError> {
        let start = Instant::now();
        let plan = Plan::new(range.collect(), threads);
        let (plan, records) = plan.resume(file, &design.journal()).map_err(|e| match e {
            JournalError::Read { path, source } => RunsError::Samples {
                path,
                why: Samples::refusal(design, source),
            },
            JournalError::Write { path, source } => StudyError::io(&path, source).into(),
        })?;
        let done = Samples::from_records(design, &records);
        let plan = plan.retain(|r| !done.rows.contains_key(r));
        Ok(Self {
            design,
            plan,
            lock,
            done,
            start,
        })
    }

    /// The rows the file holds already.
    pub fn already(&self) -> usize {
        self.done.rows.len()
    }

    /// The rows still to run.
    pub fn todo(&self) -> usize {
        self.plan.runs().len()
    }

    /// The lock held.
    pub fn lock(&self) -> &Lock {
        &self.lock
    }

    /// Runs every row still to run, appending each to the file as it finishes, and returns
    /// every complete row of the file with the timing; `keep` keeps each run's files in
    /// `keep/NNNNN`. `on_run` hears how many rows are done after each.
    pub fn run(
        &self,
        keep: Option<&Path>,
        on_run: impl Fn(usize) + Sync,
    ) -> Result<(Samples, Timing), RunsError> {
        let design = self.design;
        let study_id = design.identity();
        let points = design.points();
        let days = design.days().days();
        let finished = AtomicUsize::new(0);
        let results = self.plan.execute(
            |&r| {
                let t0 = Instant::now();
                let point = &points[r];
                let values = design.values(point);
                let mut at = AtDays::new(&days);
                let (outcome, stop) = match design.params(point) {
                    Err(e) => (
                        Outcomes::not_run(),
                        Some(format!("invalid parameters: {e}")),
                    ),
                    Ok(params) => match keep {
                        None => {
                            let (obs, stop) = outcomes::run_with(params, &mut at);
                            (obs.outcomes(), stop)
                        }
                        Some(dir) => kept_run(design, r, point, params, dir, &mut at)?,
                    },
                };
                let at_days = if days.is_empty() {
                    Vec::new()
                } else {
                    at.values()
                };
                let line = design.row(r, &values, &outcome, &at_days, stop.as_deref(), &study_id);
                Ok::<_, RunsError>(Entry {
                    value: (r, outcome, at_days, line.clone(), t0),
                    line: line.into_bytes(),
                })
            },
            |_, (r, outcome, at_days, line, t0)| {
                on_run(finished.fetch_add(1, Ordering::Relaxed) + 1);
                (r, outcome, at_days, line, t0.elapsed().as_secs_f64())
            },
        );
        let mut done = self.done.clone();
        let mut runs_s = 0.0;
        let results = results?;
        let ran = results.len();
        for (r, o, at_days, line, secs) in results {
            runs_s += secs;
            done.rows.insert(r, o);
            if !at_days.is_empty() {
                done.at_days.insert(r, at_days);
            }
            done.lines.insert(r, line);
        }
        let timing = Timing {
            wall_s: self.start.elapsed().as_secs_f64(),
            runs_s,
            runs: ran,
            threads: self.plan.threads(),
        };
        Ok((done, timing))
    }
}

/// One run (row `r`, at `point`) with its files kept in `dir/NNNNN`, outcomes from the
/// same run.
fn kept_run(
    design: &Design,
    r: usize,
    point: &[f64],
    params: crate::Params,
    dir: &Path,
    at: &mut AtDays,
) -> Result<(Outcomes, Option<String>), StudyError> {
    let run_dir = dir.join(format!("{r:05}"));
    let opts = RunOptions {
        field_every_hours: 6.0,
        files: Some(run_dir.clone()),
        history: false,
    };
    let mut obs = OutcomeObserver::new(params.time.end_days);
    let mut o = runner::execute_with(&design.preset, params, &opts, &mut [&mut obs, at])?;
    let sets: Vec<String> = design
        .sets
        .iter()
        .cloned()
        .chain(
            design
                .factors
                .iter()
                .zip(design.values(point))
                .map(|(f, v)| format!("{}={v:e}", f.key)),
        )
        .collect();
    o.write(&run_dir, &design.target, &sets)?;
    Ok((obs.outcomes(), o.error.map(|e| e.to_string())))
}
