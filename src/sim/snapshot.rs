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

/// Fields at the probe node nearest x = L/2 (MODEL.md §6).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Probe {
    /// Node index and position (cm) of the probe.
    pub node: usize,
    pub x_cm: f64,
    /// (φ_n, φ_v, φ_q, φ_ECM).
    pub phi: [f64; 4],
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

/// Strains above this are beyond the small-strain model and reported as warnings.
pub const SMALL_STRAIN_LIMIT: f64 = 1.0;

impl Snapshot {
    /// A warning when the strain exceeds [`SMALL_STRAIN_LIMIT`], naming time and place.
    pub fn strain_warning(&self) -> Option<String> {
        (self.max_strain > SMALL_STRAIN_LIMIT).then(|| {
            format!(
                "strain |du/dx| = {:.2} > {SMALL_STRAIN_LIMIT} at x = {:.4} cm, t = {:.2} days: beyond the small-strain model",
                self.max_strain, self.max_strain_x_cm, self.t_days
            )
        })
    }
}

/// Every nodal field at one time, with the probe values and the last step report.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Snapshot {
    /// Simulated time, days.
    pub t_days: f64,
    /// Accepted steps so far.
    pub step: u64,
    /// Node positions, cm.
    pub x: Vec<f64>,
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
    pub probe: Probe,
    /// Largest |∂u/∂x| over the elements and the midpoint (cm) of that element. Above 1 the
    /// small-strain model is out of its range (MODEL.md §8): a warning, not an error.
    pub max_strain: f64,
    pub max_strain_x_cm: f64,
    /// Report of the step that produced this state (`None` at t = 0).
    pub report: Option<StepReport>,
}
