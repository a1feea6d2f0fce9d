//! The simulation: backward Euler (or BDF2, MODEL.md §11) in time with the fixed point of
//! MODEL.md §6, step halving on failure, and owned snapshots. Deterministic: the same parameters give
//! the same bits.

pub mod cost;
pub mod error;
pub(crate) mod extrapolation;
pub mod field;
pub mod observe;
pub mod snapshot;
pub mod state;
pub mod stepper;

pub use error::{Cause, PoreState, ProtocolError, SetupError, SolverError};
pub use field::Field;
pub use observe::{Observer, RunEnd, StepStats};
pub use snapshot::{
    AppliedChange, OutsideModel, Probe, SMALL_STRAIN_LIMIT, Snapshot, StepReport, aniso_share,
};
pub use state::State;

use crate::model::laws;
use crate::model::params::{Acceleration, Kinematics, SwitchTiming};
use crate::model::params::{Params, SECONDS_PER_DAY};
use crate::numerics::Mesh;
use stepper::{Mixing, Stepper};

/// A running simulation of one parameter set, and of its protocol's changes
/// ([`crate::model::protocol`]).
#[derive(Debug)]
pub struct Simulation {
    /// The parameters in force (those of the last protocol step applied), with the whole
    /// protocol.
    params: Params,
    /// The parameters without a protocol: what the run starts with.
    base: Params,
    /// The parameters after each protocol step ([`crate::model::protocol::resolve`]).
    resolved: Vec<Params>,
    /// Protocol steps applied so far (the next one is `params.protocol[applied.len()]`).
    applied: Vec<AppliedChange>,
    /// The time and the step count at the last change of Δt (0 and 0 without one): the
    /// step grid runs from there in steps of the current Δt.
    segment_start_s: f64,
    segment_start_step: u64,
    mesh: Mesh,
    state: State,
    /// The start of the current substep within [`Self::step`] (kept to reuse its storage).
    substep_start: State,
    stepper: Stepper,
    steps: u64,
    last_report: Option<StepReport>,
    /// Current adaptive substep, s (Δt unless recent steps needed less).
    substep_s: f64,
    /// Easy substeps in a row since the substep last changed.
    easy_substeps: u32,
    /// Set once a small-strain run leaves its model (kept from then on).
    outside_model: Option<OutsideModel>,
    /// The largest O₂ cell Péclet number of the accepted substeps so far.
    max_oxygen_peclet: f64,
    /// J(0) and J(L) of the last accepted substep's O₂ solve (0 before the first step).
    oxygen_end_fluxes: [f64; 2],
    /// Steps to `time.end_days`: ⌈T_end/Δt⌉, the last one shortened to land on T_end.
    total_steps: u64,
    /// Per node, the time spent anisotropic since t = 0, s: the sum over the accepted
    /// substeps of their length times the H_r in force during them (MODEL.md §6.5).
    anisotropic_s: Vec<f64>,
    /// The same over the substeps of the step under way, added to `anisotropic_s` once the
    /// whole step is accepted (a step that fails leaves the state, and this, as they were).
    step_anisotropic_s: Vec<f64>,
    /// The mixing the next substep starts with when not the cautious default: the
    /// persistent one once a substep needed it to converge.
    start_mixing: Option<Mixing>,
    /// Accepted substeps so far taken by backward Euler and by BDF2 (MODEL.md §11).
    substeps_by_scheme: [u64; 2],
    /// Every accepted substep: its length, s, whether it was BDF2, and whether a halving
    /// came before it (since the last accepted substep) (the restart tests).
    #[cfg(test)]
    scheme_log: Vec<(f64, bool, bool)>,
}

/// H_r and H_c of `state`'s own r and c under the thresholds of `params`: the switches
/// that drive the next step of lagged timing (MODEL.md §6.5).
fn lagged_switches(params: &Params, state: &mut State) {
    let (r_bar, c_thr) = (params.isotropy_threshold_strain(), params.oxygen.c_thr);
    for (a, &r) in state.anisotropic.iter_mut().zip(&state.r) {
        *a = laws::anisotropy_switch(r, r_bar);
    }
    for (o, &c) in state.oxygenated.iter_mut().zip(&state.c) {
        *o = laws::oxygen_switch(c, c_thr);
    }
}

/// The number of steps of a run of `end_s` seconds at Δt = `dt_s` (the model's rule, which
/// `check` counts by too).
pub use crate::model::protocol::step_count;

/// Easy substeps in a row after which the adaptive substep doubles (up to Δt).
pub const GROW_AFTER_EASY_SUBSTEPS: u32 = 2;

impl Simulation {
    /// Validates `params` and sets up the initial state of MODEL.md §3.
    pub fn new(params: Params) -> Result<Self, SetupError> {
        params.validate()?;
        let resolved = crate::model::protocol::resolve(&params)?;
        let base = params.without_protocol();
        let mesh = Mesh::uniform(params.domain.length_cm, params.domain.elements);
        let state = State::initial(&params, &mesh);
        let total_steps = step_count(params.end_seconds(), params.dt_seconds());
        let mesh_nodes = mesh.nodes();
        let stepper =
            Stepper::new(&params, &mesh, &state).map_err(|cause| SetupError::LinearSolver {
                solver: params.solver.linear,
                cause,
            })?;
        Ok(Self {
            params,
            base,
            resolved,
            applied: Vec::new(),
            segment_start_s: 0.0,
            segment_start_step: 0,
            mesh,
            substep_start: state.clone(),
            state,
            stepper,
            steps: 0,
            last_report: None,
            substep_s: f64::INFINITY,
            easy_substeps: 0,
            outside_model: None,
            max_oxygen_peclet: 0.0,
            oxygen_end_fluxes: [0.0; 2],
            total_steps,
            anisotropic_s: vec![0.0; mesh_nodes],
            step_anisotropic_s: vec![0.0; mesh_nodes],
            start_mixing: None,
            substeps_by_scheme: [0, 0],
            #[cfg(test)]
            scheme_log: Vec::new(),
        })
    }

    /// The parameters this simulation runs.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The protocol steps applied so far, in order.
    pub fn applied_changes(&self) -> &[AppliedChange] {
        &self.applied
    }

    /// Applies every protocol step due at the current step boundary: those whose day is at
    /// or before the current time (to 1e-9 Δt). A step that changes nothing is recorded
    /// and leaves the simulation exactly as it was. One that does takes effect at once:
    /// the stepper's constants follow it, the state stays (u and p are not reset: a change
    /// of T_b or V_b is a load step from the current state), the switches of lagged timing
    /// are those of the new thresholds, and a new Δt starts a new step grid here.
    fn apply_due_changes(&mut self) {
        let now = self.time_s();
        let slack = 1e-9 * self.params.dt_seconds();
        while let Some(step) = self.params.protocol.get(self.applied.len()) {
            if step.day * SECONDS_PER_DAY > now + slack {
                break;
            }
            let (day, keys) = (step.day, step.set.keys().cloned().collect());
            let protocol = std::mem::take(&mut self.params.protocol);
            let mut next = self.resolved[self.applied.len()].clone();
            // Both without their protocol here.
            let changed = next != self.params;
            next.protocol = protocol;
            self.applied.push(AppliedChange {
                day,
                step: self.steps,
                t_days: now / SECONDS_PER_DAY,
                keys,
                changed,
            });
            if next.time.dt_hours != self.params.time.dt_hours {
                self.segment_start_s = now;
                self.segment_start_step = self.steps;
                self.total_steps =
                    self.steps + step_count(next.end_seconds() - now, next.dt_seconds());
                self.substep_s = self.substep_s.min(next.dt_seconds());
                // BDF2 restarts with a backward-Euler step on the new grid (MODEL.md §11).
                self.stepper.restart_scheme();
            }
            self.params = next;
            if changed {
                self.stepper.set_params(&self.params);
                if self.params.solver.switch_timing == SwitchTiming::Lagged && self.steps > 0 {
                    lagged_switches(&self.params, &mut self.state);
                }
            }
        }
    }

    /// Continues with the protocol of `params` in place of this run's: what the explorer's
    /// live apply does (a step at the current day added to the protocol). `params` must be
    /// this run's parameters but for the protocol, and its protocol must keep the steps
    /// already applied as they were (the past cannot change); the steps after them,
    /// including one due now, apply from the next step on.
    pub fn adopt_protocol(&mut self, params: Params) -> Result<(), ProtocolError> {
        params.validate()?;
        let base = params.without_protocol();
        if base != self.base {
            return Err(ProtocolError::NotOnlyTheProtocol);
        }
        let done = self.applied.len();
        if params.protocol.get(..done) != self.params.protocol.get(..done) {
            return Err(ProtocolError::PastChanged(done));
        }
        if let Some(step) = params.protocol.get(done)
            && step.day * SECONDS_PER_DAY < self.time_s() - 1e-9 * self.params.dt_seconds()
        {
            return Err(ProtocolError::BeforeNow {
                step: done + 1,
                day: step.day,
                now: self.time_days(),
            });
        }
        self.resolved = crate::model::protocol::resolve(&params)?;
        self.params.protocol = params.protocol;
        Ok(())
    }

    /// Accepted substeps so far by scheme: (backward Euler, BDF2). With `time.scheme =
    /// "euler"` every one is Euler; with `"bdf2"` the Euler ones are the restarts of
    /// MODEL.md §11 (the first step, halved substeps, a change of Δt, a shortened last step).
    pub fn substeps_by_scheme(&self) -> (u64, u64) {
        (self.substeps_by_scheme[0], self.substeps_by_scheme[1])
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

    /// Simulated time after `steps` steps, s: steps × Δt (so it never drifts), and exactly
    /// T_end after the last step, which is shortened to land there. After a protocol step
    /// that changed Δt: the time of that change plus the steps since times the new Δt
    /// (for `steps` from that change on).
    pub(crate) fn time_after_s(&self, steps: u64) -> f64 {
        if steps >= self.total_steps {
            self.params.end_seconds()
        } else {
            let since = steps.saturating_sub(self.segment_start_step);
            self.segment_start_s + since as f64 * self.params.dt_seconds()
        }
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.time_after_s(self.steps)
    }

    /// Steps of the whole run: ⌈T_end/Δt⌉ (a T_end/Δt within 1e-9 of a whole number k
    /// counts as k); after a change of Δt, the steps so far plus those of the new Δt to
    /// T_end.
    pub fn total_steps(&self) -> u64 {
        self.total_steps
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
        self.steps >= self.total_steps
    }

    /// The smallest substep the adaptive stepping may take: Δt / 2^`solver.max_halvings`, s.
    pub fn min_substep_s(&self) -> f64 {
        self.params.dt_seconds() / f64::from(1u32 << self.params.solver.max_halvings)
    }

    /// Advances by one output step Δt (`time.dt_hours`), in adaptive substeps.
    ///
    /// A substep whose fixed point fails (no convergence, a non-finite or negative field,
    /// closed pores) is rejected, retried with the other Anderson mixing (cautious or
    /// persistent; the one that last converged goes first) and then at half the size; after
    /// [`GROW_AFTER_EASY_SUBSTEPS`] easy substeps in a row (converged before the switches
    /// had to be frozen) the substep doubles again, up to Δt. The substep size carries over
    /// from one output step to the next, and substeps never straddle an output time, so the
    /// outputs stay on the preset's grid. Below [`Self::min_substep_s`] the simulation stops
    /// with a [`SolverError`] and its state stays at the last output time.
    pub fn step(&mut self) -> Result<StepReport, SolverError> {
        self.apply_due_changes();
        // Δt (exactly), or the shorter last step that lands on T_end.
        let dt = if self.steps + 1 >= self.total_steps {
            self.params.end_seconds() - self.time_s()
        } else {
            self.params.dt_seconds()
        };
        if dt < self.params.dt_seconds() * (1.0 - 1e-9) {
            // The shortened last step: BDF2 restarts with backward Euler (MODEL.md §11).
            self.stepper.restart_scheme();
        }
        let min_dt = self.min_substep_s();
        let freeze_after = self.params.solver.freeze_after;
        let mut start = std::mem::take(&mut self.substep_start);
        start.clone_from(&self.state);
        let mut done = 0.0;
        let mut sub = self.substep_s.min(dt);
        let mut report = StepReport {
            substeps: 0,
            min_dt_s: dt,
            ..StepReport::default()
        };
        // Each substep starts with the mixing the last accepted one converged with (the
        // cautious default, or the persistent variant once a substep needed it) and on
        // failure is retried once with the other before it is halved.
        let cautious = Mixing::cautious(self.params.solver.anderson_depth);
        let mut first = self.start_mixing.unwrap_or(cautious);
        let mut mixing = first;
        // Lagged timing (MODEL.md §6.5): every substep holds the switches of the step's
        // start, which `start` carries through the step (a substep's result keeps the
        // switches it used); the first step of a run is implicit.
        let lagged = self.params.solver.switch_timing == SwitchTiming::Lagged;
        let hold = lagged && self.steps > 0;
        self.step_anisotropic_s.fill(0.0);
        #[cfg(test)]
        let mut halved_since_accept = false;
        while dt - done > 1e-9 * dt {
            let this = sub.min(dt - done);
            match self.stepper.solve_step(&start, this, mixing, hold) {
                Ok(conv) => {
                    self.start_mixing = (mixing != cautious).then_some(mixing);
                    (first, mixing) = (mixing, mixing);
                    report.iterations = conv.iterations;
                    report.total_iterations += conv.iterations;
                    report.increment = conv.increment;
                    report.substeps += 1;
                    report.min_dt_s = report.min_dt_s.min(this);
                    self.substeps_by_scheme[usize::from(self.stepper.last_was_bdf2())] += 1;
                    #[cfg(test)]
                    self.scheme_log.push((
                        this,
                        self.stepper.last_was_bdf2(),
                        std::mem::take(&mut halved_since_accept),
                    ));
                    self.stepper.accept(&mut start, this);
                    for (t, &a) in self.step_anisotropic_s.iter_mut().zip(&start.anisotropic) {
                        *t += if a { this } else { 0.0 };
                    }
                    self.max_oxygen_peclet = self
                        .max_oxygen_peclet
                        .max(self.stepper.oxygen_cell_peclet());
                    self.oxygen_end_fluxes = self.stepper.oxygen_end_fluxes();
                    done += this;
                    if conv.iterations <= freeze_after {
                        self.easy_substeps += 1;
                        if self.easy_substeps >= GROW_AFTER_EASY_SUBSTEPS && sub < dt {
                            sub = (2.0 * sub).min(dt);
                            self.easy_substeps = 0;
                        }
                    } else {
                        self.easy_substeps = 0;
                    }
                }
                Err(fail) => {
                    report.total_iterations += fail.iterations;
                    report.failed_attempts += 1;
                    self.easy_substeps = 0;
                    // First retry the same substep with the other mixing, then halve it.
                    if self.params.solver.acceleration == Acceleration::Anderson && mixing == first
                    {
                        mixing = if first == cautious {
                            Mixing::PERSISTENT
                        } else {
                            cautious
                        };
                        continue;
                    }
                    mixing = first;
                    if this <= min_dt * (1.0 + 1e-9) {
                        self.substep_s = dt;
                        self.substep_start = start;
                        return Err(SolverError {
                            t_days: self.time_days(),
                            node: fail.node,
                            x_cm: self.mesh.x(fail.node.min(self.mesh.elements)),
                            hint: self.stop_hint(&fail.cause),
                            cause: fail.cause,
                            pores: self.pore_state(),
                        });
                    }
                    report.halvings += 1;
                    sub = 0.5 * this;
                    // The halved substep is backward Euler; BDF2 resumes after it (§11).
                    self.stepper.restart_scheme();
                    #[cfg(test)]
                    {
                        halved_since_accept = true;
                    }
                }
            }
        }
        report.converged = true;
        for (t, &d) in self.anisotropic_s.iter_mut().zip(&self.step_anisotropic_s) {
            *t += d;
        }
        if lagged {
            // ξⁿ⁺¹ and H_c are those of the new state's own r and c: the switches that
            // drive the next step.
            lagged_switches(&self.params, &mut start);
        }
        self.substep_s = sub;
        self.substep_start = std::mem::replace(&mut self.state, start);
        self.steps += 1;
        self.last_report = Some(report);
        if self.outside_model.is_none() && !self.is_finite_strain() {
            let (strain, x_cm) = self.max_strain();
            if strain >= SMALL_STRAIN_LIMIT {
                self.outside_model = Some(OutsideModel {
                    t_days: self.time_days(),
                    x_cm,
                    strain,
                });
            }
        }
        Ok(report)
    }

    /// The setting that would help a run stopping with `cause` now, when one is known:
    /// finite strain for a small-strain run at strains of order 1 (MODEL.md §8), lagged
    /// switches for an implicit fixed point that did not converge (§6.5), Anderson mixing
    /// for a plain one.
    fn stop_hint(&self, cause: &Cause) -> Option<&'static str> {
        let s = &self.params.solver;
        if !self.is_finite_strain()
            && (self.outside_model.is_some() || self.max_strain().0 >= 0.5 * SMALL_STRAIN_LIMIT)
        {
            Some(error::HINT_FINITE_STRAIN)
        } else if !matches!(cause, Cause::NotConverged { .. }) {
            None
        } else if s.switch_timing == SwitchTiming::Implicit {
            Some(error::HINT_LAGGED_SWITCHES)
        } else if s.acceleration == Acceleration::None {
            Some(error::HINT_ANDERSON)
        } else {
            None
        }
    }

    /// True for `mechanics.kinematics = "finite"` (MODEL.md §9).
    pub(crate) fn is_finite_strain(&self) -> bool {
        self.params.mechanics.kinematics == Kinematics::Finite
    }

    /// The largest O₂ cell Péclet number |v| h/D of the run so far (see
    /// the stepper's `oxygen_cell_peclet`): where it is above ~1, c converges at first
    /// order in h (MODEL.md §6.2's exponential fitting turns into upwinding).
    pub fn max_oxygen_peclet(&self) -> f64 {
        self.max_oxygen_peclet
    }

    /// The O₂ fluxes [J(0), J(L)] at the wall and at the supply, g/(cm² s), positive
    /// towards +x, computed by the last accepted substep's O₂ solve from its end nodes'
    /// balances (MODEL.md §6.8; under finite strain per unit reference area); 0 before the
    /// first step.
    pub fn oxygen_end_fluxes(&self) -> [f64; 2] {
        self.oxygen_end_fluxes
    }

    /// The verdict that this small-strain run has left its model, once it has (then kept).
    pub fn outside_model(&self) -> Option<OutsideModel> {
        self.outside_model
    }

    /// The largest |u_{e+1} − u_e|/h over the elements and the midpoint of that element, cm.
    fn max_strain(&self) -> (f64, f64) {
        let (u, h) = (&self.state.u, self.mesh.h);
        // The largest |Δu| first, divided once: x ↦ x/h keeps the order (h > 0), and a
        // correctly rounded division of the largest is the largest of the divisions.
        let (jump, e) = (0..self.mesh.elements)
            .map(|e| ((u[e + 1] - u[e]).abs(), e))
            .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
        (jump / h, (e as f64 + 0.5) * h)
    }

    /// Current position x and material coordinate X of node i, cm.
    fn positions(&self, i: usize) -> (f64, f64) {
        let (mesh_x, u) = (self.mesh.x(i), self.state.u[i]);
        if self.is_finite_strain() {
            (mesh_x + u, mesh_x)
        } else {
            (mesh_x, mesh_x - u)
        }
    }

    /// The smallest fluid fraction of the current state and its permeability collapse.
    pub(crate) fn pore_state(&self) -> PoreState {
        let st = &self.state;
        let (i, min_phi_fl) = (0..self.mesh.nodes())
            .map(|i| (i, st.fluid_fraction(i)))
            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        let x = self.mesh.x(i);
        let initial = 1.0 - laws::solid_fraction(&laws::initial_fractions(&self.params, x));
        let k_ref = self.params.mechanics.k_ref;
        PoreState {
            min_phi_fl,
            x_cm: x,
            permeability_ratio: laws::permeability(k_ref, min_phi_fl)
                / laws::permeability(k_ref, initial),
        }
    }

    /// Steps until `t_days` (or `time.end_days`, whichever is first), calling `on_step`
    /// after each accepted step. Stepping past the end does nothing.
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

    /// The probe values at the node nearest x = L/2 (finite strain: X = L/2).
    pub fn probe(&self) -> Probe {
        let i = self.mesh.probe_node();
        let st = &self.state;
        Probe {
            node: i,
            x_cm: self.positions(i).0,
            phi: [st.phi[0][i], st.phi[1][i], st.phi[2][i], st.phi[3][i]],
            phi_fl: st.fluid_fraction(i),
            c: st.c[i],
            p: st.p[i],
            u: st.u[i],
            r: st.r[i],
            xi: u8::from(!st.anisotropic[i]),
            anisotropic_days: self.anisotropic_s[i] / SECONDS_PER_DAY,
        }
    }

    /// An owned copy of every field, the probe and the last report.
    pub fn snapshot(&self) -> Snapshot {
        let mut snapshot = Snapshot::default();
        self.snapshot_into(&mut snapshot);
        snapshot
    }

    /// [`Self::snapshot`] into `out`, reusing its storage (an observer loop then allocates
    /// nothing per step).
    pub(crate) fn snapshot_into(&self, out: &mut Snapshot) {
        let st = &self.state;
        let nodes = self.mesh.nodes();
        let (max_strain, max_strain_x_cm) = self.max_strain();
        let Snapshot {
            t_days,
            step,
            finite,
            x,
            x_material,
            u,
            p,
            c,
            phi,
            phi_fl,
            r,
            xi,
            anisotropic_days,
            probe,
            max_strain: strain,
            max_strain_x_cm: strain_x_cm,
            outside_model,
            report,
            changes,
            oxygen_end_fluxes,
        } = out;
        *t_days = self.time_days();
        *step = self.steps;
        *finite = self.is_finite_strain();
        // Sized first, then filled by loops without pushes (they vectorise).
        for v in [
            &mut *x,
            &mut *x_material,
            &mut *phi_fl,
            &mut *anisotropic_days,
        ] {
            v.resize(nodes, 0.0);
        }
        xi.resize(nodes, 0);
        // The mesh's node positions, then the displacement added (finite strain: x = X + u)
        // or subtracted (small strain: X = x − u).
        let (mesh, moved) = if *finite {
            (&mut *x_material, &mut *x)
        } else {
            (&mut *x, &mut *x_material)
        };
        for (i, m) in mesh.iter_mut().enumerate() {
            *m = self.mesh.x(i);
        }
        let sign = if *finite { 1.0 } else { -1.0 };
        for ((o, &m), &ui) in moved.iter_mut().zip(&*mesh).zip(&st.u) {
            *o = m + sign * ui;
        }
        u.clone_from(&st.u);
        p.clone_from(&st.p);
        c.clone_from(&st.c);
        for (mine, theirs) in phi.iter_mut().zip(&st.phi) {
            mine.clone_from(theirs);
        }
        for (i, f) in phi_fl.iter_mut().enumerate() {
            *f = st.fluid_fraction(i);
        }
        r.clone_from(&st.r);
        for (v, &a) in xi.iter_mut().zip(&st.anisotropic) {
            *v = u8::from(!a);
        }
        for (d, &t) in anisotropic_days.iter_mut().zip(&self.anisotropic_s) {
            *d = t / SECONDS_PER_DAY;
        }
        *probe = self.probe();
        (*strain, *strain_x_cm) = (max_strain, max_strain_x_cm);
        *outside_model = self.outside_model;
        *report = self.last_report;
        *oxygen_end_fluxes = self.oxygen_end_fluxes;
        changes.clear();
        // The changes of the last step: the tail of those applied, in order.
        let last = self.steps.checked_sub(1);
        let of_last = self
            .applied
            .iter()
            .rev()
            .take_while(|a| Some(a.step) == last)
            .count();
        changes.extend_from_slice(&self.applied[self.applied.len() - of_last..]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::TimeScheme;

    /// A small BDF2 run of `preset`: N = 10, `days` days.
    fn bdf2(preset: &str, days: f64) -> Params {
        let mut p = crate::presets::builtin(preset).unwrap().params;
        p.domain.elements = 10;
        p.time.end_days = days;
        p.time.scheme = TimeScheme::Bdf2;
        p
    }

    fn log(p: Params) -> Vec<(f64, bool, bool)> {
        let mut sim = Simulation::new(p).unwrap();
        sim.run_to_end().unwrap();
        let (euler, bdf2) = sim.substeps_by_scheme();
        assert_eq!((euler + bdf2) as usize, sim.scheme_log.len());
        sim.scheme_log
    }

    #[test]
    fn the_first_step_is_euler_and_the_others_bdf2() {
        let l = log(bdf2("static-ic1-kg1-csat", 0.25));
        assert_eq!(l.len(), 6);
        assert_eq!(
            l.iter().map(|s| s.1).collect::<Vec<_>>(),
            [false, true, true, true, true, true]
        );
        let mut p = bdf2("static-ic1-kg1-csat", 0.25);
        p.time.scheme = TimeScheme::Euler;
        assert!(log(p).iter().all(|s| !s.1));
    }

    /// 2.4 h at Δt = 1 h: 1 h (Euler), 1 h (BDF2), then the shortened 0.4 h, Euler.
    #[test]
    fn the_shortened_last_step_is_euler() {
        let l = log(bdf2("static-ic1-kg1-csat", 0.1));
        assert!(l.iter().all(|s| !s.2));
        assert_eq!(
            l.iter().map(|s| s.1).collect::<Vec<_>>(),
            [false, true, false]
        );
        assert!((l[2].0 - 0.4 * 3600.0).abs() < 1e-6, "{l:?}");
    }

    /// A protocol step that changes Δt restarts BDF2 with one Euler step; one that changes
    /// something else (c_ext here) does not.
    #[test]
    fn a_change_of_dt_restarts_bdf2_and_other_changes_do_not() {
        let at = |key: &str, value: toml::Value| {
            let mut p = bdf2("static-ic1-kg1-csat", 0.5);
            crate::model::protocol::add_step(&mut p.protocol, 0.25, [(key.to_string(), value)]);
            log(p)
        };
        let dt = at("time.dt_hours", toml::Value::Float(0.5));
        // 6 steps of 1 h, then 12 of ½ h: Euler at the start and at the change.
        let euler: Vec<usize> = (0..dt.len()).filter(|&j| !dt[j].1).collect();
        assert_eq!(euler, [0, 6], "{dt:?}");
        let c = at("culture.c_ext", toml::Value::Float(3e-6));
        assert_eq!(c.iter().filter(|s| !s.1).count(), 1, "{c:?}");
    }

    /// Where a substep is halved (too few iterations allowed for some full steps), the halved
    /// substep is Euler and BDF2 resumes after it (with ω = 2 where the substep grows back);
    /// every Euler substep but the first is such a restart.
    #[test]
    fn a_halved_substep_is_euler_and_bdf2_resumes_after_it() {
        let mut p = bdf2("static-ic2-kg1-csat", 4.0);
        p.domain.elements = 100;
        p.solver.max_iter = 4;
        let l = log(p);
        assert!(!l[0].1);
        for j in 1..l.len() {
            assert_eq!(l[j].1, !l[j].2, "substep {j}: {:?}", &l[j - 1..=j]);
        }
        assert!(
            l.iter().filter(|s| s.2).count() > 0,
            "no substep was halved: the test tests nothing"
        );
        assert!(l.windows(2).any(|w| w[1].1 && w[1].0 > 1.5 * w[0].0));
    }

    /// The explorer's `a` continues the same simulation with a protocol step at the current
    /// day ([`Simulation::adopt_protocol`]): the previous time level is kept, so BDF2 goes on
    /// (no restart), and the run equals, bit for bit, the one with that step from t = 0.
    #[test]
    fn continuing_from_now_keeps_both_time_levels() {
        let p = bdf2("static-ic1-kg1-csat", 0.5);
        let mut with = p.clone();
        let set = [("culture.c_ext".to_string(), toml::Value::Float(3e-6))];
        crate::model::protocol::add_step(&mut with.protocol, 0.25, set.clone());
        let mut from_start = Simulation::new(with.clone()).unwrap();
        from_start.run_to_end().unwrap();
        let mut live = Simulation::new(p).unwrap();
        live.run_until(0.25, |_, _| {}).unwrap();
        live.adopt_protocol(with).unwrap();
        live.run_to_end().unwrap();
        assert_eq!(live.state(), from_start.state());
        assert_eq!(live.substeps_by_scheme(), (1, 11));
        assert_eq!(from_start.scheme_log, live.scheme_log);
    }

    /// The coefficients reproduce y′ of every quadratic exactly for uneven steps, and
    /// ω = 1 gives (3/2, −2, ½).
    #[test]
    fn bdf2_coefficients_are_exact_for_quadratics() {
        assert_eq!(stepper::bdf2_coefficients(1.0), [1.5, -2.0, 0.5]);
        for omega in [0.5, 1.0, 2.0, 0.3] {
            let (dt, dt_prev) = (omega * 0.7, 0.7);
            let y = |t: f64| 2.0 - 3.0 * t + 5.0 * t * t;
            let dy = |t: f64| -3.0 + 10.0 * t;
            let [a0, a1, a2] = stepper::bdf2_coefficients(omega);
            let d = (a0 * y(dt) + a1 * y(0.0) + a2 * y(-dt_prev)) / dt;
            assert!((d - dy(dt)).abs() < 1e-12, "ω = {omega}: {d} vs {}", dy(dt));
            let (dt_eff, wn, wp) = stepper::bdf2_as_euler(dt, omega);
            let star = wn * y(0.0) + wp * y(-dt_prev);
            assert!(((y(dt) - star) / dt_eff - dy(dt)).abs() < 1e-12);
        }
    }
}
