//! The simulation: backward Euler in time with the fixed point of MODEL.md §6, step
//! halving on failure, and owned snapshots. Deterministic: the same parameters give
//! the same bits.

pub mod error;
pub mod snapshot;
pub mod stepper;

pub use error::{Cause, SolverError};
pub use snapshot::{Probe, Snapshot, StepReport};
pub use stepper::State;

use crate::model::params::{ParamError, Params, SECONDS_PER_DAY};
use crate::numerics::Mesh;
use stepper::Stepper;

/// A running simulation of one parameter set.
#[derive(Debug)]
pub struct Simulation {
    params: Params,
    mesh: Mesh,
    state: State,
    stepper: Stepper,
    steps: u64,
    last_report: Option<StepReport>,
}

impl Simulation {
    /// Validates `params` and sets up the initial state of MODEL.md §3.
    pub fn new(params: Params) -> Result<Self, ParamError> {
        params.validate()?;
        let mesh = Mesh::uniform(params.domain.length_cm, params.domain.elements);
        let state = State::initial(&params, &mesh);
        let stepper = Stepper::new(&params, &mesh, &state).map_err(|cause| ParamError {
            key: "solver.linear".into(),
            value: format!("{:?}", params.solver.linear),
            allowed: format!("a solver that can be set up ({cause})"),
        })?;
        Ok(Self {
            params,
            mesh,
            state,
            stepper,
            steps: 0,
            last_report: None,
        })
    }

    /// The parameters this simulation runs.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// The current state.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Accepted steps so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Simulated time, s (steps × Δt, so it never drifts).
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * self.params.dt_seconds()
    }

    /// Simulated time, days.
    pub fn time_days(&self) -> f64 {
        self.time_s() / SECONDS_PER_DAY
    }

    /// Report of the last accepted step.
    pub fn last_report(&self) -> Option<StepReport> {
        self.last_report
    }

    /// True once `time.end_days` is reached.
    pub fn is_finished(&self) -> bool {
        self.time_s() >= self.params.end_seconds() * (1.0 - 1e-12)
    }

    /// Advances by one step Δt. A step whose fixed point fails is retried as two steps of
    /// Δt/2 (then four of Δt/4, …) up to `solver.max_halvings` times; after that the
    /// simulation stops with a [`SolverError`] and its state stays at the last accepted
    /// time. A step is never accepted unconverged, non-finite or negative.
    pub fn step(&mut self) -> Result<StepReport, SolverError> {
        let dt = self.params.dt_seconds();
        let max_halvings = self.params.solver.max_halvings;
        let mut start = self.state.clone();
        let mut done = 0.0;
        let mut sub = dt;
        let mut report = StepReport {
            substeps: 0,
            min_dt_s: dt,
            ..StepReport::default()
        };
        while dt - done > 1e-9 * dt {
            let this = sub.min(dt - done);
            match self.stepper.solve_step(&start, this) {
                Ok(conv) => {
                    report.iterations = conv.iterations;
                    report.total_iterations += conv.iterations;
                    report.increment = conv.increment;
                    report.substeps += 1;
                    report.min_dt_s = report.min_dt_s.min(this);
                    start.clone_from(self.stepper.result());
                    done += this;
                }
                Err(fail) => {
                    report.total_iterations += fail.iterations;
                    if report.halvings >= max_halvings {
                        return Err(SolverError {
                            t_days: self.time_days(),
                            node: fail.node,
                            x_cm: self.mesh.x(fail.node.min(self.mesh.elements)),
                            cause: fail.cause,
                        });
                    }
                    report.halvings += 1;
                    sub *= 0.5;
                }
            }
        }
        report.converged = true;
        self.state = start;
        self.steps += 1;
        self.last_report = Some(report);
        Ok(report)
    }

    /// Steps until `t_days` (or `time.end_days`, whichever is first), calling `on_step`
    /// after each accepted step.
    pub fn run_until(
        &mut self,
        t_days: f64,
        mut on_step: impl FnMut(&Simulation, &StepReport),
    ) -> Result<(), SolverError> {
        let target = t_days.min(self.params.time.end_days) * SECONDS_PER_DAY;
        while self.time_s() < target * (1.0 - 1e-12) && !self.is_finished() {
            let r = self.step()?;
            on_step(self, &r);
        }
        Ok(())
    }

    /// Runs to `time.end_days`.
    pub fn run_to_end(&mut self) -> Result<(), SolverError> {
        self.run_until(self.params.time.end_days, |_, _| {})
    }

    /// Runs to `time.end_days`, calling `on_step` with the simulation after each step.
    pub fn run_to_end_with(
        &mut self,
        mut on_step: impl FnMut(&Simulation),
    ) -> Result<(), SolverError> {
        self.run_until(self.params.time.end_days, |s, _| on_step(s))
    }

    /// The probe values at the node nearest x = L/2.
    pub fn probe(&self) -> Probe {
        let i = self.mesh.probe_node();
        let st = &self.state;
        Probe {
            node: i,
            x_cm: self.mesh.x(i),
            phi: [st.phi[0][i], st.phi[1][i], st.phi[2][i], st.phi[3][i]],
            phi_fl: st.fluid_fraction(i),
            c: st.c[i],
            p: st.p[i],
            u: st.u[i],
            r: st.r[i],
            xi: u8::from(!st.anisotropic[i]),
        }
    }

    /// An owned copy of every field, the probe and the last report.
    pub fn snapshot(&self) -> Snapshot {
        let st = &self.state;
        let nodes = self.mesh.nodes();
        Snapshot {
            t_days: self.time_days(),
            step: self.steps,
            x: (0..nodes).map(|i| self.mesh.x(i)).collect(),
            u: st.u.clone(),
            p: st.p.clone(),
            c: st.c.clone(),
            phi: st.phi.clone(),
            phi_fl: (0..nodes).map(|i| st.fluid_fraction(i)).collect(),
            r: st.r.clone(),
            xi: st.anisotropic.iter().map(|&a| u8::from(!a)).collect(),
            probe: self.probe(),
            report: self.last_report,
        }
    }
}
