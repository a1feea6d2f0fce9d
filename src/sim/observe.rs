//! Watching a run: the [`Observer`] trait and the one driver, [`run`], that steps a
//! [`Simulation`] to its end and hands every observer the states it asks for.
//!
//! What watches a run is an observer: the probe series and the claims' frames
//! (`study::Series`), the CSV recorder (`study::output::Recorder`), the step statistics
//! ([`StepStats`]), a progress bar, the explorer's history. Each says which steps it wants
//! ([`Observer::wants`]); the driver builds one [`Snapshot`] per step that someone wants and
//! lends it to each of them, so adding an observer adds no stepping code.

use super::{Simulation, Snapshot, SolverError};
use std::time::Instant;

/// Something that watches a run.
pub trait Observer {
    /// Whether this observer wants the state after accepted step `step` (0 is the initial
    /// state). Every step by default; an observer with an interval of k steps says
    /// `step % k == 0`. The last step of a run is always observed.
    fn wants(&self, step: u64) -> bool {
        let _ = step;
        true
    }

    /// Looks at one state. An error (an output that cannot be written) ends the run.
    fn observe(&mut self, snapshot: &Snapshot) -> std::io::Result<()>;

    /// Called once when the run ends, completed or stopped by the solver.
    fn finish(&mut self, end: &RunEnd) -> std::io::Result<()> {
        let _ = end;
        Ok(())
    }
}

/// How a run driven by [`run`] ended.
#[derive(Debug, Clone)]
pub struct RunEnd {
    /// Accepted steps.
    pub steps: u64,
    /// Simulated time reached, days.
    pub t_days: f64,
    /// Wall time inside [`Simulation::step`], s (the rest is snapshots and observers).
    pub solver_seconds: f64,
    /// Why the run stopped before `time.end_days`, if it did.
    pub stop: Option<SolverError>,
}

impl RunEnd {
    /// True when the run reached `time.end_days`.
    pub fn completed(&self) -> bool {
        self.stop.is_none()
    }
}

/// Steps `sim` to `time.end_days` or to the solver's stop. Every observer sees the current
/// state first (step 0 for a new simulation), then each accepted step it
/// [wants](Observer::wants), and the last accepted one in any case (the end, or the state
/// before the solver's stop); then [`Observer::finish`].
/// A solver stop is an outcome ([`RunEnd::stop`]); only an observer's error is an `Err`.
pub fn run(sim: &mut Simulation, observers: &mut [&mut dyn Observer]) -> std::io::Result<RunEnd> {
    let mut snapshot = Snapshot::default();
    notify(sim, observers, true, &mut snapshot)?;
    let mut solver_seconds = 0.0;
    let mut stop = None;
    while !sim.is_finished() {
        let start = Instant::now();
        let stepped = sim.step();
        solver_seconds += start.elapsed().as_secs_f64();
        match stepped {
            Ok(_) => notify(sim, observers, sim.is_finished(), &mut snapshot)?,
            Err(e) => {
                // The last accepted state, for those that did not want it.
                let step = sim.steps();
                if observers.iter().any(|o| !o.wants(step)) {
                    sim.snapshot_into(&mut snapshot);
                    for o in observers.iter_mut().filter(|o| !o.wants(step)) {
                        o.observe(&snapshot)?;
                    }
                }
                stop = Some(e);
                break;
            }
        }
    }
    let end = RunEnd {
        steps: sim.steps(),
        t_days: sim.time_days(),
        solver_seconds,
        stop,
    };
    for o in observers.iter_mut() {
        o.finish(&end)?;
    }
    Ok(end)
}

/// Lends one snapshot of `sim` to every observer that wants it (to all when `all`), taken
/// into `snapshot` (its storage reused from step to step).
fn notify(
    sim: &Simulation,
    observers: &mut [&mut dyn Observer],
    all: bool,
    snapshot: &mut Snapshot,
) -> std::io::Result<()> {
    let step = sim.steps();
    if !all && !observers.iter().any(|o| o.wants(step)) {
        return Ok(());
    }
    sim.snapshot_into(snapshot);
    for o in observers.iter_mut() {
        if all || o.wants(step) {
            o.observe(snapshot)?;
        }
    }
    Ok(())
}

/// The fixed-point statistics of a run, from each step's [`super::StepReport`], kept as
/// running figures so that a run's memory does not grow with its length.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StepStats {
    /// Steps observed.
    pub steps: u64,
    /// Fixed-point iterations of all steps, failed attempts included.
    pub total_iterations: u64,
    /// The most fixed-point iterations of one step, failed attempts included.
    pub max_iterations: usize,
    /// Steps with a failed attempt that was retried (persistent mixing or Δt halving).
    pub retried: u64,
    /// Smallest substep used, s (infinite before the first step).
    pub min_dt_s: f64,
}

impl StepStats {
    /// Empty statistics.
    pub fn new() -> Self {
        Self {
            min_dt_s: f64::INFINITY,
            ..Self::default()
        }
    }

    /// (mean, max) fixed-point iterations per step.
    pub fn iteration_stats(&self) -> (f64, usize) {
        let n = self.steps;
        let mean = if n == 0 {
            0.0
        } else {
            self.total_iterations as f64 / n as f64
        };
        (mean, self.max_iterations)
    }
}

impl Observer for StepStats {
    fn observe(&mut self, s: &Snapshot) -> std::io::Result<()> {
        if let (Some(r), true) = (&s.report, s.step > 0) {
            self.steps += 1;
            self.total_iterations += r.total_iterations as u64;
            self.max_iterations = self.max_iterations.max(r.total_iterations);
            if r.failed_attempts > 0 {
                self.retried += 1;
            }
            self.min_dt_s = self.min_dt_s.min(r.min_dt_s);
        }
        Ok(())
    }
}

/// A closure is an observer of every step.
impl<F: FnMut(&Snapshot)> Observer for F {
    fn observe(&mut self, s: &Snapshot) -> std::io::Result<()> {
        self(s);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets;

    fn sim(end_days: f64) -> Simulation {
        let mut p = presets::builtin("static-ic1-kg1-csat").unwrap().params;
        p.domain.elements = 10;
        p.time.end_days = end_days;
        Simulation::new(p).unwrap()
    }

    /// Every 5th step, as an interval observer would ask.
    struct Every5(Vec<u64>);

    impl Observer for Every5 {
        fn wants(&self, step: u64) -> bool {
            step.is_multiple_of(5)
        }
        fn observe(&mut self, s: &Snapshot) -> std::io::Result<()> {
            self.0.push(s.step);
            Ok(())
        }
    }

    #[test]
    fn each_observer_gets_its_own_steps_and_the_last_one() {
        let mut every = Vec::new();
        let mut all = |s: &Snapshot| every.push(s.step);
        let mut fifth = Every5(Vec::new());
        let mut stats = StepStats::new();
        let end = run(&mut sim(0.5), &mut [&mut all, &mut fifth, &mut stats]).unwrap();
        assert_eq!((end.steps, end.completed()), (12, true));
        assert_eq!(every, (0..=12).collect::<Vec<_>>());
        assert_eq!(fifth.0, [0, 5, 10, 12]);
        assert_eq!(stats.steps, 12);
        assert!(stats.min_dt_s <= 3600.0 && end.solver_seconds > 0.0);
    }

    #[test]
    fn the_driver_gives_the_same_state_as_stepping_by_hand() {
        let mut by_hand = sim(0.5);
        by_hand.run_to_end().unwrap();
        let mut last = None;
        let mut keep = |s: &Snapshot| last = Some(s.clone());
        run(&mut sim(0.5), &mut [&mut keep]).unwrap();
        let last = last.unwrap();
        assert_eq!(last.phi, by_hand.snapshot().phi);
        assert_eq!(last.c, by_hand.snapshot().c);
    }

    /// An observer that cannot write ends the run with its error.
    struct Broken;

    impl Observer for Broken {
        fn observe(&mut self, s: &Snapshot) -> std::io::Result<()> {
            if s.step == 3 {
                return Err(std::io::Error::other("disk full"));
            }
            Ok(())
        }
    }

    #[test]
    fn an_observer_error_ends_the_run() {
        let mut s = sim(0.5);
        let e = run(&mut s, &mut [&mut Broken]).unwrap_err();
        assert_eq!((e.to_string().as_str(), s.steps()), ("disk full", 3));
    }
}
