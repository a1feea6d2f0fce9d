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
    let mut driver = Driver::start(sim, observers)?;
    while !driver.is_over(sim) {
        driver.step(sim, observers)?;
    }
    driver.finish(sim, observers)
}

/// [`run`] one step at a time, for a caller that steps when it likes (the explorer's
/// worker): [`Driver::start`], [`Driver::step`] until [`Driver::is_over`], then
/// [`Driver::finish`]. The observers see what [`run`] would show them, step for step.
#[derive(Debug, Default)]
pub struct Driver {
    /// The snapshot lent to the observers (its storage reused from step to step).
    snapshot: Snapshot,
    /// Wall time inside [`Simulation::step`] so far, s.
    solver_seconds: f64,
    /// The solver's stop, once it stopped.
    stop: Option<SolverError>,
}

impl Driver {
    /// Shows every observer the current state of `sim` (step 0 for a new simulation).
    pub fn start(sim: &Simulation, observers: &mut [&mut dyn Observer]) -> std::io::Result<Self> {
        let mut driver = Self::default();
        notify(sim, observers, true, &mut driver.snapshot)?;
        Ok(driver)
    }

    /// True once the run reached `time.end_days` or the solver stopped.
    pub fn is_over(&self, sim: &Simulation) -> bool {
        self.stop.is_some() || sim.is_finished()
    }

    /// Takes one step (none once the run is over) and shows it to the observers that
    /// want it (the last one to all); a solver stop is kept ([`Self::stop`]) and the last
    /// accepted state shown to those that did not want it.
    pub fn step(
        &mut self,
        sim: &mut Simulation,
        observers: &mut [&mut dyn Observer],
    ) -> std::io::Result<()> {
        if self.is_over(sim) {
            return Ok(());
        }
        let start = Instant::now();
        let stepped = sim.step();
        self.solver_seconds += start.elapsed().as_secs_f64();
        match stepped {
            Ok(_) => notify(sim, observers, sim.is_finished(), &mut self.snapshot),
            Err(e) => {
                // The last accepted state, for those that did not want it.
                let step = sim.steps();
                if observers.iter().any(|o| !o.wants(step)) {
                    sim.snapshot_into(&mut self.snapshot);
                    for o in observers.iter_mut().filter(|o| !o.wants(step)) {
                        o.observe(&self.snapshot)?;
                    }
                }
                self.stop = Some(e);
                Ok(())
            }
        }
    }

    /// Why the solver stopped, if it did.
    pub fn stop(&self) -> Option<&SolverError> {
        self.stop.as_ref()
    }

    /// How the run stands: where it is, its solver time, its stop (of a run not over
    /// yet: the run so far).
    pub fn end(&self, sim: &Simulation) -> RunEnd {
        RunEnd {
            steps: sim.steps(),
            t_days: sim.time_days(),
            solver_seconds: self.solver_seconds,
            stop: self.stop.clone(),
        }
    }

    /// Ends the run: [`Observer::finish`] for every observer, with how it ended (once: the
    /// driver does not remember that it ended).
    pub fn finish(
        &self,
        sim: &Simulation,
        observers: &mut [&mut dyn Observer],
    ) -> std::io::Result<RunEnd> {
        let end = self.end(sim);
        for o in observers.iter_mut() {
            o.finish(&end)?;
        }
        Ok(end)
    }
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
    pub(crate) fn iteration_stats(&self) -> (f64, usize) {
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
