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
    /// ξ per node: 1 isotropic, 0 anisotropic.
    pub xi: Vec<u8>,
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
}
