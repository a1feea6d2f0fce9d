//! Owned, self-contained pictures of the simulation, cheap to send across a thread.

/// What the last accepted step took.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepReport {
    /// Fixed-point iterations of the last (sub)step.
    pub iterations: usize,
    /// Fixed-point iterations summed over every attempt of this step, failed ones included.
    pub total_iterations: usize,
    /// Whether the step converged and was accepted (always true for a returned report).
    pub converged: bool,
    /// Relative increment of the final iteration.
    pub increment: f64,
    /// Substeps the step was split into (1 when Δt was not reduced).
    pub substeps: usize,
    /// Times Δt was halved within the step.
    pub halvings: u32,
    /// Attempts at a substep that failed and were retried (with persistent mixing or a
    /// halved substep).
    pub failed_attempts: u32,
    /// Smallest substep used, s.
    pub min_dt_s: f64,
}

/// Fields at the probe node nearest x = L/2 (MODEL.md §6); with finite strain the material
/// point X = L/2 (MODEL.md §9), `x_cm` its current position.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Probe {
    /// Node index of the probe.
    pub node: usize,
    /// Its position, cm (finite strain: the current position of X = L/2).
    pub x_cm: f64,
    /// (φ_n, φ_v, φ_q, φ_ECM).
    pub phi: [f64; 4],
    /// Fluid fraction φ_fl = 1 − φ_s.
    pub phi_fl: f64,
    /// O₂, g/cm³.
    pub c: f64,
    /// Pressure, dyne/cm².
    pub p: f64,
    /// Displacement, cm.
    pub u: f64,
    /// Isotropy indicator r.
    pub r: f64,
    /// ξ: 1 isotropic, 0 anisotropic.
    pub xi: u8,
    /// Time spent anisotropic since t = 0, days (see [`Snapshot::anisotropic_days`]).
    pub anisotropic_days: f64,
}

/// The small-strain model's limit on |∂u/∂x| (MODEL.md §8): at ∂u/∂x = 1 the map
/// X = x − u from the mesh to the material folds (∂X/∂x = 1 − ∂u/∂x = 0), so a run whose
/// strain reaches it is outside its model from then on.
pub const SMALL_STRAIN_LIMIT: f64 = 1.0;

/// The verdict that a small-strain run left its model: the first step at which the
/// largest strain |∂u/∂x| reached [`SMALL_STRAIN_LIMIT`]. Once set it stays for the rest
/// of the run (the results after it are not converged results, MODEL.md §8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutsideModel {
    /// Simulated time of the first such step, days.
    pub t_days: f64,
    /// Midpoint of the element, cm.
    pub x_cm: f64,
    /// Its strain |∂u/∂x|.
    pub strain: f64,
}

impl OutsideModel {
    /// One sentence for people: what, where, when, and the remedy.
    pub fn message(&self) -> String {
        format!(
            "outside the small-strain model since day {:.2}: strain |du/dx| = {:.2} >= {SMALL_STRAIN_LIMIT} at x = {:.4} cm (MODEL.md §8); mechanics.kinematics = \"finite\" is valid there",
            self.t_days, self.strain, self.x_cm
        )
    }
}

/// The anisotropic time share of the interval from an earlier time (`t0_days`, with the
/// cumulative anisotropic time `a0_days` then) to a later one (`t1_days`, `a1_days`): the
/// mean of 1 − ξ over it (MODEL.md §6.5), in [0, 1]. An empty interval (t1 ≤ t0, e.g. the
/// row at t = 0) has no share: it is `fallback`, the instantaneous 1 − ξ.
pub fn aniso_share(t0_days: f64, a0_days: f64, t1_days: f64, a1_days: f64, fallback: f64) -> f64 {
    let span = t1_days - t0_days;
    if span > 0.0 {
        ((a1_days - a0_days) / span).clamp(0.0, 1.0)
    } else {
        fallback
    }
}

/// Every nodal field at one time, with the probe values and the last step report.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Snapshot {
    /// Simulated time, days.
    pub t_days: f64,
    /// Accepted steps so far.
    pub step: u64,
    /// Whether the run is finite-strain (MODEL.md §9): its mesh is then material.
    pub finite: bool,
    /// Current node positions x, cm: the mesh for small strain, X + u for finite strain.
    pub x: Vec<f64>,
    /// Material coordinates X of the nodes, cm: x − u for small strain, the mesh for
    /// finite strain.
    pub x_material: Vec<f64>,
    /// Displacement, cm.
    pub u: Vec<f64>,
    /// Pressure, dyne/cm².
    pub p: Vec<f64>,
    /// O₂, g/cm³.
    pub c: Vec<f64>,
    /// (φ_n, φ_v, φ_q, φ_ECM) per node.
    pub phi: [Vec<f64>; 4],
    /// φ_fl = 1 − φ_s per node.
    pub phi_fl: Vec<f64>,
    /// Isotropy indicator r per node.
    pub r: Vec<f64>,
    /// ξ per node: 1 isotropic, 0 anisotropic. It is the indicator of this state's own r,
    /// ξ = 1 − H(r − r̄): with lagged timing (MODEL.md §6.5) the switch that drives the
    /// next step; with implicit timing the one the last step converged with.
    pub xi: Vec<u8>,
    /// Per node, the time spent anisotropic since t = 0, days: every accepted (sub)step
    /// adds its length where the H_r in force during it was 1. The difference of two
    /// snapshots over their time difference is the anisotropic time share of that
    /// interval ([`aniso_share`]), time-weighted by construction.
    pub anisotropic_days: Vec<f64>,
    /// The probe values.
    pub probe: Probe,
    /// Largest |∂u/∂x| (finite strain: |∂u/∂X| = |J − 1|) over the elements and the
    /// midpoint (cm, mesh coordinate) of that element.
    pub max_strain: f64,
    /// Where the largest strain is, cm.
    pub max_strain_x_cm: f64,
    /// Set, and kept, once a small-strain run has left its model (never for finite strain).
    pub outside_model: Option<OutsideModel>,
    /// Report of the step that produced this state (`None` at t = 0).
    pub report: Option<StepReport>,
    /// The protocol steps applied at the start of the step that led here (at the previous
    /// step's time); empty for most steps.
    pub changes: Vec<AppliedChange>,
    /// The O₂ fluxes [J(0), J(L)], g/(cm² s), positive towards +x, from the O₂ solve of
    /// the step that led here ([`crate::Simulation::oxygen_end_fluxes`]; 0 at t = 0).
    pub oxygen_end_fluxes: [f64; 2],
}

/// A protocol step as applied ([`crate::model::protocol`]): when, and what it changed.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AppliedChange {
    /// The day the step was due.
    pub day: f64,
    /// The steps done when it was applied: it holds from step `step + 1` on.
    pub step: u64,
    /// The time it was applied, days: the first step boundary at or after `day`.
    pub t_days: f64,
    /// The keys it set.
    pub keys: Vec<String>,
    /// False when every key already had its value (nothing in the run changed).
    pub changed: bool,
}
