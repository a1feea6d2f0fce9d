//! One headless run, shared by `run`, `sweep`, `reproduce` and `converge`: drives the
//! simulation with [`crate::sim::observe::run`] to its end (or to the solver's stop),
//! with the [`Series`], the step statistics and the CSV stream as observers, and builds
//! `summary.json` ([`Summary`]).

use crate::artifacts::atomic::Staged;
use crate::artifacts::lock::Lock;
use crate::artifacts::names::SUMMARY_JSON;
use crate::artifacts::summary::{FinalProbe, Iterations, Stop, Summary, Validity};
use crate::model::Params;
use crate::sim::observe::{self, Observer, StepStats};
use crate::sim::{SetupError, Simulation, SolverError};
use crate::study::output::{CsvStream, FieldGrid, RunFiles};
use crate::study::series::Series;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What to record.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Hours between full-field rows (fields.csv and the series' frames).
    pub field_every_hours: f64,
    /// Stream `probe.csv` and `fields.csv` into this folder ([`RunFiles`], opened before
    /// the run computes; committed with `summary.json` by [`RunOutcome::write`]).
    pub files: Option<PathBuf>,
    /// Keep the whole probe history and the field frames in the [`Series`] (for claims,
    /// figures and convergence orders); without it memory does not grow with the run.
    pub history: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            field_every_hours: 6.0,
            files: None,
            history: true,
        }
    }
}

/// Why a run could not be carried out (a solver stop is not an error: it is an outcome,
/// [`RunOutcome::error`]).
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A run option out of range (bad input).
    #[error("{0}")]
    Option(String),
    /// The simulation cannot start ([`SetupError`]).
    #[error(transparent)]
    Setup(#[from] SetupError),
    /// The run's output folder or files cannot be written.
    #[error("cannot write to {}: {source}", path.display())]
    Io {
        /// The folder or file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
}

impl StudyError {
    /// An output that cannot be written.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// The result of one run, complete or stopped.
#[derive(Debug)]
pub struct RunOutcome {
    /// The preset's (or file's) name.
    pub preset: String,
    /// The parameters run.
    pub params: Params,
    /// The recorded history.
    pub series: Series,
    /// The run's output set, streamed and not yet committed.
    pub files: Option<RunFiles>,
    /// Accepted steps.
    pub steps: u64,
    /// The fixed-point statistics.
    pub stats: StepStats,
    /// Wall time of the whole run, s.
    pub wall_s: f64,
    /// Of which inside [`Simulation::step`] (the rest: snapshots, recording, output), s.
    pub solver_s: f64,
    /// The solver's stop, if the run did not reach its end.
    pub error: Option<SolverError>,
    /// The field spacing asked for, hours.
    pub field_every_hours: f64,
    /// The largest O₂ cell Péclet number of the run ([`crate::Simulation::max_oxygen_peclet`]).
    pub max_oxygen_peclet: f64,
    /// The protocol steps the run applied, in order ([`crate::model::protocol`]).
    pub protocol: Vec<crate::sim::AppliedChange>,
}

/// Checks an hours-between-fields value.
pub(crate) fn check_field_every(h: f64) -> Result<(), StudyError> {
    if h.is_finite() && h > 0.0 {
        Ok(())
    } else {
        Err(StudyError::Option(format!(
            "--field-every-hours {h}: out of range (allowed: > 0)"
        )))
    }
}

/// Runs `params` (named `preset`) to its end time or the solver's stop.
pub fn execute(preset: &str, params: Params, opts: &RunOptions) -> Result<RunOutcome, StudyError> {
    execute_with(preset, params, opts, &mut [])
}

/// [`execute`] with more observers watching (a progress bar, say).
pub(crate) fn execute_with(
    preset: &str,
    params: Params,
    opts: &RunOptions,
    extra: &mut [&mut dyn Observer],
) -> Result<RunOutcome, StudyError> {
    check_field_every(opts.field_every_hours)?;
    let start = Instant::now();
    let mut sim = Simulation::new(params.clone())?;
    let grid = FieldGrid::new(opts.field_every_hours, params.time.dt_hours);
    let mut series = Series::new(preset, params.time.end_days, params.culture.c_ext, grid);
    if !opts.history {
        series = series.bounded();
    }
    let mut stats = StepStats::new();
    let mut stream = match &opts.files {
        Some(dir) => Some(CsvStream::new(
            RunFiles::create(dir).map_err(|e| StudyError::io(dir, e))?,
            grid,
        )),
        None => None,
    };
    let end = {
        let mut observers: Vec<&mut dyn Observer> = vec![&mut series, &mut stats];
        if let Some(s) = stream.as_mut() {
            observers.push(s);
        }
        observers.extend(extra.iter_mut().map(|o| &mut **o as &mut dyn Observer));
        observe::run(&mut sim, &mut observers)
    };
    let out_dir = || opts.files.clone().unwrap_or_default();
    let end = end.map_err(|e| StudyError::io(&out_dir(), e))?;
    let files = match stream {
        Some(s) => Some(s.into_files().map_err(|e| StudyError::io(&out_dir(), e))?),
        None => None,
    };
    stats.min_dt_s = stats.min_dt_s.min(params.dt_seconds());
    let mut outcome = RunOutcome::driven(
        preset,
        params,
        &sim,
        (series, stats),
        end,
        opts.field_every_hours,
    );
    outcome.files = files;
    outcome.wall_s = start.elapsed().as_secs_f64();
    Ok(outcome)
}

impl RunOutcome {
    /// The outcome of `sim` (running `params`, named `preset`) driven by
    /// [`observe::run`] or an [`observe::Driver`] to `end` (or to where it is), with
    /// `series` and `stats` as its observers: no files, the wall time the solver's.
    pub(crate) fn driven(
        preset: &str,
        params: Params,
        sim: &Simulation,
        (series, stats): (Series, StepStats),
        end: observe::RunEnd,
        field_every_hours: f64,
    ) -> Self {
        Self {
            preset: preset.to_string(),
            params,
            series,
            files: None,
            steps: end.steps,
            stats,
            wall_s: end.solver_seconds,
            solver_s: end.solver_seconds,
            error: end.stop,
            field_every_hours,
            max_oxygen_peclet: sim.max_oxygen_peclet(),
            protocol: sim.applied_changes().to_vec(),
        }
    }

    /// True when the run reached `time.end_days`.
    pub fn completed(&self) -> bool {
        self.error.is_none()
    }

    /// Things the user should know about the run.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if let Some(e) = &self.error {
            w.push(e.to_string());
        }
        if self.stats.retried > 0 {
            w.push(format!(
                "{} of {} steps were retried after a failed attempt (smallest substep {:.4} h)",
                self.stats.retried,
                self.steps,
                self.stats.min_dt_s / 3600.0
            ));
        }
        if let Some(o) = &self.series.outside_model {
            w.push(o.message());
        }
        for a in self.protocol.iter().filter(|a| a.changed) {
            if a.keys.iter().any(|k| k == "time.dt_hours") {
                w.push(format!(
                    "time.dt_hours changed at day {}: fields.csv keeps its stride of {} steps, so its spacing in hours changed with Δt",
                    a.t_days, self.series.frame_grid.stride
                ));
            }
        }
        let dt_hours = self.params.time.dt_hours;
        let spacing = self.series.frame_grid.spacing_hours(dt_hours);
        if (spacing - self.field_every_hours).abs() > 1e-9 * self.field_every_hours {
            w.push(format!(
                "fields every {} steps ({spacing} h): {} h is not a multiple of time.dt_hours = {dt_hours} h",
                self.series.frame_grid.stride, self.field_every_hours
            ));
        }
        w
    }

    /// The final probe values.
    fn final_probe(&self) -> Option<FinalProbe> {
        let s = &self.series;
        let i = s.t.len().checked_sub(1)?;
        let phi = s.phi.get(i)?;
        Some(FinalProbe {
            c: s.c[i],
            p: s.p[i],
            phi_ecm: phi[3],
            phi_n: phi[0],
            phi_q: phi[2],
            phi_v: phi[1],
            t_days: s.t[i],
            xi: s.xi[i],
        })
    }

    /// `summary.json`.
    pub fn summary(&self, source: &str, overrides: &[String]) -> Summary {
        let (mean, max) = self.stats.iteration_stats();
        let stop = self.error.as_ref().map(|e| Stop {
            cause: e.cause.to_string(),
            message: e.to_string(),
            node: e.node,
            t_days: e.t_days,
            x_cm: e.x_cm,
        });
        Summary {
            anisotropy_onset_probe_days: self.series.probe_anisotropy_onset(),
            completed: self.completed(),
            final_probe: self.final_probe(),
            format_version: crate::artifacts::summary::FORMAT_VERSION,
            iterations: Iterations { max, mean },
            overrides: overrides.to_vec(),
            parameters: self.params.clone(),
            peak_pressure: self.peak_pressure(),
            preset: self.preset.clone(),
            protocol: self.protocol.clone(),
            retried_steps: self.stats.retried,
            solver_seconds: self.solver_s,
            source: source.to_string(),
            steps: self.steps,
            stop,
            t_days: self.series.last_t(),
            validity: self.validity(),
            wall_seconds: self.wall_s,
            warnings: self.warnings(),
        }
    }

    /// `summary.json`'s verdict on the model: valid, or for a small-strain run that left
    /// its model the time, place and reason (MODEL.md §8).
    fn validity(&self) -> Validity {
        let o = self.series.outside_model.as_ref();
        Validity {
            reason: o.map(|o| o.message()),
            strain: o.map(|o| o.strain),
            t_days: o.map(|o| o.t_days),
            valid: o.is_none(),
            x_cm: o.map(|o| o.x_cm),
        }
    }

    /// Largest |p| anywhere at any time.
    pub fn peak_pressure(&self) -> f64 {
        self.series.peak_pressure()
    }

    /// Writes `summary.json`: with the run's streamed files ([`RunOptions::files`]) as the
    /// last part of their all-or-nothing commit, otherwise alone into `dir` (committed as
    /// a set of one, under the folder's lock, its other files kept).
    pub fn write(
        &mut self,
        dir: &Path,
        source: &str,
        overrides: &[String],
    ) -> Result<(), StudyError> {
        let text = self
            .summary(source, overrides)
            .to_json()
            .map_err(|e| StudyError::io(dir, std::io::Error::other(e)))?;
        let io = |e: std::io::Error| StudyError::io(dir, e);
        match self.files.take() {
            Some(files) => files.commit(text.as_bytes()).map_err(io),
            None => {
                let lock = Lock::beside(dir).map_err(io)?;
                let staged = Staged::create(dir, &lock).map_err(io)?;
                staged.write(SUMMARY_JSON, text.as_bytes()).map_err(io)?;
                staged.commit().map_err(io)
            }
        }
    }
}
