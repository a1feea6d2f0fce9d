//! One headless run, shared by `run`, `sweep`, `reproduce` and `converge`: steps the
//! simulation to its end (or to the solver's stop), recording the CSV rows and the
//! [`Series`], and builds `summary.json`.

use super::CliError;
use super::progress::Progress;
use crate::model::Params;
use crate::output::{self, FieldGrid, Recorder, RunFiles};
use crate::series::{Series, Stop};
use crate::sim::{Simulation, SolverError};
use serde_json::json;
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
    /// Draw a progress bar on stderr (only if it is a terminal).
    pub progress: bool,
    /// Keep the whole probe history and the field frames in the [`Series`] (for claims,
    /// figures and convergence orders); without it memory does not grow with the run.
    pub history: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            field_every_hours: 6.0,
            files: None,
            progress: false,
            history: true,
        }
    }
}

/// CSV text held in memory before it is drained to the run's files, bytes.
const CSV_BUFFER_BYTES: usize = 1 << 20;

/// The result of one run, complete or stopped.
#[derive(Debug)]
pub struct RunOutcome {
    pub preset: String,
    pub params: Params,
    pub series: Series,
    /// The run's output set, streamed and not yet committed.
    pub files: Option<RunFiles>,
    pub steps: u64,
    /// Fixed-point iterations of each step, failed attempts included.
    pub iterations: Vec<usize>,
    /// Steps with a failed attempt that was retried (persistent mixing or Δt halving).
    pub retried: u64,
    /// Smallest substep used, s.
    pub min_dt_s: f64,
    pub wall_s: f64,
    /// Of which inside [`Simulation::step`] (the rest: snapshots, recording, output), s.
    pub solver_s: f64,
    pub error: Option<SolverError>,
    /// The field spacing asked for, hours.
    pub field_every_hours: f64,
    /// The largest O₂ cell Péclet number of the run ([`crate::Simulation::max_oxygen_peclet`]).
    pub max_oxygen_peclet: f64,
}

/// Checks an hours-between-fields value.
pub fn check_field_every(h: f64) -> Result<(), CliError> {
    if h.is_finite() && h > 0.0 {
        Ok(())
    } else {
        Err(CliError::input(format!(
            "--field-every-hours {h}: out of range (allowed: > 0)"
        )))
    }
}

/// Runs `params` (named `preset`) to its end time or the solver's stop.
pub fn execute(preset: &str, params: Params, opts: &RunOptions) -> Result<RunOutcome, CliError> {
    check_field_every(opts.field_every_hours)?;
    let start = Instant::now();
    let mut sim = Simulation::new(params.clone())?;
    let grid = FieldGrid::new(opts.field_every_hours, params.time.dt_hours);
    let mut series = Series::new(preset, params.time.end_days, params.culture.c_ext, grid);
    if !opts.history {
        series = series.bounded();
    }
    let mut files = match &opts.files {
        Some(dir) => Some(RunFiles::create(dir).map_err(|e| CliError::io(dir, e))?),
        None => None,
    };
    let mut recorder = Recorder::new(grid);
    let first = sim.snapshot();
    series.record(&first);
    if files.is_some() {
        recorder.record(&first);
    }
    let mut progress = if opts.progress {
        Progress::new(preset, params.time.end_days)
    } else {
        Progress::hidden()
    };
    let mut iterations = Vec::new();
    let mut retried = 0;
    let mut min_dt_s = params.dt_seconds();
    let mut error = None;
    let mut solver_s = 0.0;
    while !sim.is_finished() {
        let step_start = Instant::now();
        let stepped = sim.step();
        solver_s += step_start.elapsed().as_secs_f64();
        match stepped {
            Ok(report) => {
                iterations.push(report.total_iterations);
                if report.failed_attempts > 0 {
                    retried += 1;
                }
                min_dt_s = min_dt_s.min(report.min_dt_s);
                let snap = sim.snapshot();
                series.record(&snap);
                if let Some(f) = files.as_mut() {
                    recorder.record(&snap);
                    if recorder.buffered_bytes() > CSV_BUFFER_BYTES {
                        f.drain(&mut recorder)
                            .map_err(|e| CliError::io(f.dir(), e))?;
                    }
                }
                progress.update(snap.t_days);
            }
            Err(e) => {
                series.stop = Some(Stop::from(&e));
                error = Some(e);
                break;
            }
        }
    }
    progress.finish();
    if let Some(f) = files.as_mut() {
        f.drain(&mut recorder)
            .map_err(|e| CliError::io(f.dir(), e))?;
    }
    Ok(RunOutcome {
        preset: preset.to_string(),
        params,
        series,
        files,
        steps: sim.steps(),
        iterations,
        retried,
        min_dt_s,
        wall_s: start.elapsed().as_secs_f64(),
        solver_s,
        error,
        field_every_hours: opts.field_every_hours,
        max_oxygen_peclet: sim.max_oxygen_peclet(),
    })
}

impl RunOutcome {
    /// True when the run reached `time.end_days`.
    pub fn completed(&self) -> bool {
        self.error.is_none()
    }

    /// Exit code of this run: 0 complete, 1 stopped.
    pub fn exit_code(&self) -> u8 {
        if self.completed() {
            super::EXIT_OK
        } else {
            super::EXIT_SOLVER
        }
    }

    /// (mean, max) fixed-point iterations per step.
    pub fn iteration_stats(&self) -> (f64, usize) {
        let n = self.iterations.len();
        let sum: usize = self.iterations.iter().sum();
        let mean = if n == 0 { 0.0 } else { sum as f64 / n as f64 };
        (mean, self.iterations.iter().copied().max().unwrap_or(0))
    }

    /// Things the user should know about the run.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if let Some(e) = &self.error {
            w.push(e.to_string());
        }
        if self.retried > 0 {
            w.push(format!(
                "{} of {} steps were retried after a failed attempt (smallest substep {:.4} h)",
                self.retried,
                self.steps,
                self.min_dt_s / 3600.0
            ));
        }
        if let Some(o) = &self.series.outside_model {
            w.push(o.message());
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

    /// The final probe values as JSON.
    fn final_probe(&self) -> serde_json::Value {
        let s = &self.series;
        let i = s.t.len().saturating_sub(1);
        match s.phi.get(i) {
            Some(phi) => json!({
                "t_days": s.t[i],
                "phi_n": phi[0], "phi_v": phi[1], "phi_q": phi[2], "phi_ecm": phi[3],
                "c": s.c[i], "p": s.p[i], "xi": s.xi[i],
            }),
            None => serde_json::Value::Null,
        }
    }

    /// `summary.json`.
    pub fn summary(&self, source: &str, overrides: &[String]) -> serde_json::Value {
        let (mean, max) = self.iteration_stats();
        let stop = self.error.as_ref().map(|e| {
            json!({
                "t_days": e.t_days,
                "x_cm": e.x_cm,
                "node": e.node,
                "cause": e.cause.to_string(),
                "message": e.to_string(),
            })
        });
        json!({
            "preset": self.preset,
            "source": source,
            "overrides": overrides,
            "parameters": serde_json::to_value(&self.params).unwrap_or(serde_json::Value::Null),
            "steps": self.steps,
            "t_days": self.series.last_t(),
            "iterations": { "mean": mean, "max": max },
            "retried_steps": self.retried,
            "wall_seconds": self.wall_s,
            "solver_seconds": self.solver_s,
            "completed": self.completed(),
            "stop": stop,
            "validity": self.validity(),
            "final_probe": self.final_probe(),
            "anisotropy_onset_probe_days": self.series.probe_anisotropy_onset(),
            "peak_pressure": self.peak_pressure(),
            "warnings": self.warnings(),
        })
    }

    /// `summary.json`'s verdict on the model: `{"valid": true}`, or for a small-strain run
    /// that left its model the time, place and reason (MODEL.md §8).
    fn validity(&self) -> serde_json::Value {
        match &self.series.outside_model {
            None => json!({ "valid": true }),
            Some(o) => json!({
                "valid": false,
                "t_days": o.t_days,
                "x_cm": o.x_cm,
                "strain": o.strain,
                "reason": o.message(),
            }),
        }
    }

    /// Largest |p| anywhere at any time.
    pub fn peak_pressure(&self) -> f64 {
        self.series.peak_pressure()
    }

    /// Writes `summary.json`: with the run's streamed files ([`RunOptions::files`]) as the
    /// last part of their all-or-nothing commit, otherwise alone into `dir`.
    pub fn write(
        &mut self,
        dir: &Path,
        source: &str,
        overrides: &[String],
    ) -> Result<(), CliError> {
        let text = serde_json::to_string_pretty(&self.summary(source, overrides))
            .map_err(|e| CliError::input(format!("cannot encode summary.json: {e}")))?;
        let io = |e: std::io::Error| CliError::io(dir, e);
        match self.files.take() {
            Some(files) => files.commit(text.as_bytes()).map_err(io),
            None => {
                std::fs::create_dir_all(dir).map_err(io)?;
                output::write_atomic(&dir.join("summary.json"), text.as_bytes()).map_err(io)
            }
        }
    }
}
