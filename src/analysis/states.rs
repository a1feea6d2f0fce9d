//! The well-mixed system of one parameter set, its steady states in every switch regime
//! (damped Newton from many starts), their linear stability, and the RK4 integration of
//! its ODEs (see [the module](super) for the system).

use crate::model::Params;
use crate::model::laws::{self, ECM, GrowthLaw, N, Q, V};
use crate::model::params::{Cells, Kinematics};
use crate::numerics::ode;
use nalgebra::{Complex, Matrix4, Schur, Vector4};

/// Relative size, against [`WellMixed::rate_scale`], below which a real part counts as
/// zero: such an eigenvalue makes a state [`Stability::Marginal`].
pub const ZERO_EIGENVALUE_TOL: f64 = 1e-9;

/// Number of Newton starts (besides φ = 0) of [`steady_states`].
pub const NEWTON_STARTS: usize = 160;

/// A switch regime: H_r (anisotropic) and H_c (oxygenated) held fixed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Regime {
    /// H_r = 1: the anisotropic regime (r > r̄).
    pub anisotropic: bool,
    /// H_c = 1: oxygenated (c > c_thr), no quiescence losses.
    pub oxygenated: bool,
}

impl Regime {
    /// The four regimes, in the order of the printed table: (H_r, H_c) = (0, 1), (1, 1),
    /// (0, 0), (1, 0).
    pub const ALL: [Regime; 4] = [
        Regime {
            anisotropic: false,
            oxygenated: true,
        },
        Regime {
            anisotropic: true,
            oxygenated: true,
        },
        Regime {
            anisotropic: false,
            oxygenated: false,
        },
        Regime {
            anisotropic: true,
            oxygenated: false,
        },
    ];

    /// `H_r=1 H_c=0` and so on.
    pub fn label(&self) -> String {
        format!(
            "H_r={} H_c={}",
            u8::from(self.anisotropic),
            u8::from(self.oxygenated)
        )
    }

    /// `Hr1_Hc0` and so on: the label without spaces, for CSV files.
    pub(crate) fn tag(&self) -> String {
        format!(
            "Hr{}_Hc{}",
            u8::from(self.anisotropic),
            u8::from(self.oxygenated)
        )
    }

    /// In words: `anisotropic, hypoxic` and so on.
    pub fn words(&self) -> &'static str {
        match (self.anisotropic, self.oxygenated) {
            (false, true) => "isotropic, oxygenated",
            (true, true) => "anisotropic, oxygenated",
            (false, false) => "isotropic, hypoxic",
            (true, false) => "anisotropic, hypoxic",
        }
    }
}

/// The well-mixed system of one parameter set: everything the ODEs and the switches need.
#[derive(Debug, Clone, PartialEq)]
pub struct WellMixed {
    /// The population kinetics, `[cells]`.
    pub cells: Cells,
    /// c = c_ext, g/cm³.
    pub c_ext: f64,
    /// c_thr, g/cm³.
    pub c_thr: f64,
    /// The growth-strain law.
    pub growth: GrowthLaw,
    /// H_A = λ + 2μ, dyne/cm².
    pub h_a: f64,
    /// H_B = 3λ + 2μ, dyne/cm².
    pub h_b: f64,
    /// T_b, the load on the construct, dyne/cm² (0 in static culture).
    pub traction: f64,
    /// r̄, the dimensionless threshold of the isotropy switch.
    pub r_bar: f64,
    /// Small or finite strain (changes the reported strain, not r: see the module docs).
    pub kinematics: Kinematics,
}

impl WellMixed {
    /// The well-mixed system of `p`.
    pub fn new(p: &Params) -> Self {
        Self {
            cells: p.cells.clone(),
            c_ext: p.culture.c_ext,
            c_thr: p.oxygen.c_thr,
            growth: GrowthLaw::from_mechanics(&p.mechanics),
            h_a: laws::oedometric_modulus(&p.mechanics),
            h_b: laws::growth_modulus(&p.mechanics),
            traction: p.culture.traction,
            r_bar: p.isotropy_threshold_strain(),
            kinematics: p.mechanics.kinematics,
        }
    }

    /// f(φ) = P φ − C φ in `regime`, 1/s.
    pub fn rhs(&self, phi: &Vector4<f64>, regime: Regime) -> Vector4<f64> {
        let phi_fl = 1.0 - laws::solid_fraction(phi);
        let production =
            laws::production_rates(&self.cells, phi, phi_fl, self.c_ext, regime.anisotropic);
        let consumption =
            laws::consumption_diagonal(&self.cells, regime.anisotropic, regime.oxygenated);
        production - consumption.component_mul(phi)
    }

    /// The analytic Jacobian ∂f/∂φ in `regime`, 1/s: P(φ) − C plus the two terms that P's
    /// dependence on φ adds,
    ///
    /// - row n, every column: −φ_n k_g c/(K_sat + c) (P_nn ∝ φ_fl = 1 − Σφ);
    /// - (ECM, ECM): −φ_v (c E k_GAG/V_cell)/φ_ECM,max where φ_ECM < φ_ECM,max, 0 above.
    ///
    /// At the kink φ_ECM = φ_ECM,max itself the derivative from above (0) is used; with
    /// k_deg > 0 no steady state lies there (f_ECM = −k_deg φ_ECM,max < 0).
    pub fn jacobian(&self, phi: &Vector4<f64>, regime: Regime) -> Matrix4<f64> {
        let k = &self.cells;
        let c = self.c_ext;
        let phi_fl = 1.0 - laws::solid_fraction(phi);
        let mut j = laws::production_matrix(k, phi, phi_fl, c, regime.anisotropic);
        let consumption = laws::consumption_diagonal(k, regime.anisotropic, regime.oxygenated);
        for i in 0..4 {
            j[(i, i)] -= consumption[i];
        }
        // P_nn is linear in φ_fl: ∂P_nn/∂φ_fl = P_nn at φ_fl = 1.
        let d_growth = laws::mitotic_rate(k, 1.0, c) * phi[N];
        for col in 0..4 {
            j[(N, col)] -= d_growth;
        }
        if phi[ECM] < k.phi_ecm_max {
            j[(ECM, ECM)] -= laws::matrix_synthesis_rate(k, 0.0, c) / k.phi_ecm_max * phi[V];
        }
        j
    }

    /// The load T_b + G the solid carries in the drained steady state, dyne/cm².
    pub fn load(&self, phi: &Vector4<f64>) -> f64 {
        let g = self.growth.strains(phi);
        self.traction + laws::growth_stress(self.h_a, self.h_b, phi, &g)
    }

    /// The strain of the steady state: ε = ∂u/∂x (small strain) or E = (J² − 1)/2 (finite
    /// strain); both equal (T_b + G)/(H_A φ_s). Infinite or NaN when φ_s = 0.
    pub fn strain(&self, phi: &Vector4<f64>) -> f64 {
        self.load(phi) / (self.h_a * laws::solid_fraction(phi))
    }

    /// The stretch J of the steady state: 1 + ε (small strain) or the J > 0 with
    /// (J² − 1)/2 = E (finite strain; the root of [`laws::finite_stretch`]`(T_b + G, H_A J φ_s)`
    /// = J). None when φ_s = 0 or no such J exists.
    pub fn stretch(&self, phi: &Vector4<f64>) -> Option<f64> {
        let e = self.strain(phi);
        let j = match self.kinematics {
            Kinematics::Small => 1.0 + e,
            Kinematics::Finite => (2.0 * e + 1.0).sqrt(),
        };
        (j.is_finite() && j > 0.0).then_some(j)
    }

    /// r, the isotropy indicator of the steady state.
    pub fn isotropy(&self, phi: &Vector4<f64>) -> f64 {
        let g_n = self.growth.strains(phi)[N];
        // φ_s ε = (T_b + G)/H_A is what the equilibrium fixes, for either kinematics; passed
        // as (φ_s, ε) = (1, φ_s ε) so that φ_s = 0 needs no division.
        laws::isotropy_indicator(1.0, self.load(phi) / self.h_a, g_n, phi[N])
    }

    /// The regime φ itself implies: H_r from its r, H_c from c_ext.
    pub(crate) fn implied_regime(&self, phi: &Vector4<f64>) -> Regime {
        Regime {
            anisotropic: laws::anisotropy_switch(self.isotropy(phi), self.r_bar),
            oxygenated: self.implied_oxygenation(),
        }
    }

    /// H_c = 1 when c_ext > c_thr.
    pub(crate) fn implied_oxygenation(&self) -> bool {
        laws::oxygen_switch(self.c_ext, self.c_thr)
    }

    /// The switched right side: f in the regime φ implies.
    pub(crate) fn switched_rhs(&self, phi: &Vector4<f64>) -> Vector4<f64> {
        self.rhs(phi, self.implied_regime(phi))
    }

    /// The largest rate constant of the kinetics, 1/s: max(k_g c/(K_sat + c), 1/τ_m, β,
    /// k_apo, k_qui, k_deg, c E k_GAG/V_cell). The scale of "zero" for eigenvalues and of
    /// the residuals.
    pub fn rate_scale(&self) -> f64 {
        let k = &self.cells;
        [
            laws::mitotic_rate(k, 1.0, self.c_ext),
            1.0 / k.tau_m,
            k.beta,
            k.k_apo,
            k.k_qui,
            k.k_deg,
            laws::matrix_synthesis_rate(k, 0.0, self.c_ext),
        ]
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(f64::MIN_POSITIVE, f64::max)
    }

    /// The eigenvalues of the trivial state φ = 0 in closed form. There φ_fl = 1 and the
    /// Jacobian is the linear part, g = k_g c/(K_sat + c), C the consumption diagonal:
    ///
    /// - H_r = 0: triangular, λ = g − C_n, −C_v, −C_q, −k_deg;
    /// - H_r = 1: λ = −C_v (row v has only its diagonal), −k_deg (column ECM likewise), and
    ///   the (n, q) block [[g − C_n, β], [1/τ_m, −C_q]]:
    ///   λ± = ½ [(g − C_n − C_q) ± √((g − C_n + C_q)² + 4β/τ_m)], always real.
    ///
    /// Sorted as [`eigenvalues`] sorts.
    pub fn trivial_eigenvalues(&self, regime: Regime) -> [Complex<f64>; 4] {
        let k = &self.cells;
        let g = laws::mitotic_rate(k, 1.0, self.c_ext);
        let c = laws::consumption_diagonal(k, regime.anisotropic, regime.oxygenated);
        let mut l = if regime.anisotropic {
            let root = ((g - c[N] + c[Q]).powi(2) + 4.0 * k.beta / k.tau_m).sqrt();
            let half = 0.5 * (g - c[N] - c[Q]);
            [half + 0.5 * root, half - 0.5 * root, -c[V], -k.k_deg]
        } else {
            [g - c[N], -c[V], -c[Q], -k.k_deg]
        }
        .map(|re| Complex::new(re, 0.0));
        sort_eigenvalues(&mut l);
        l
    }
}

/// Whether φ is an admissible state: every fraction ≥ 0 (to −1e-12) and Σφ < 1.
pub(crate) fn admissible(phi: &Vector4<f64>) -> bool {
    phi.iter().all(|&v| v.is_finite() && v >= -1e-12) && laws::solid_fraction(phi) < 1.0
}

/// Linear stability of a steady state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stability {
    /// Every eigenvalue has real part < −tol: perturbations decay.
    Stable,
    /// An eigenvalue has real part > +tol: perturbations along it grow.
    Unstable,
    /// The largest real part is within ±tol of 0 (a zero eigenvalue: the linearisation
    /// does not decide; a bifurcation point or a continuum of states).
    Marginal,
    /// The eigenvalues could not be computed (a non-finite Jacobian).
    Undetermined,
}

impl Stability {
    /// `stable`, `unstable`, `marginal`, `undetermined`.
    pub fn word(&self) -> &'static str {
        match self {
            Stability::Stable => "stable",
            Stability::Unstable => "unstable",
            Stability::Marginal => "marginal",
            Stability::Undetermined => "undetermined",
        }
    }
}

/// Sorts by real part, largest first, then by imaginary part, largest first.
fn sort_eigenvalues(l: &mut [Complex<f64>; 4]) {
    l.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
}

/// The eigenvalues of `j` from its real Schur form, sorted by real part (largest first);
/// None when `j` is not finite or the iteration does not converge.
pub fn eigenvalues(j: &Matrix4<f64>) -> Option<[Complex<f64>; 4]> {
    if !j.iter().all(|v| v.is_finite()) {
        return None;
    }
    let schur = Schur::try_new(*j, f64::EPSILON, 10_000)?;
    let v = schur.complex_eigenvalues();
    let mut l = [v[0], v[1], v[2], v[3]];
    sort_eigenvalues(&mut l);
    Some(l)
}

/// The stability the eigenvalues `l` imply, zero meaning |Re λ| ≤ [`ZERO_EIGENVALUE_TOL`]
/// · `rate_scale`.
pub(crate) fn classify(l: Option<&[Complex<f64>; 4]>, rate_scale: f64) -> Stability {
    let Some(l) = l else {
        return Stability::Undetermined;
    };
    let tol = ZERO_EIGENVALUE_TOL * rate_scale;
    let max_re = l.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    if !max_re.is_finite() {
        Stability::Undetermined
    } else if max_re > tol {
        Stability::Unstable
    } else if max_re < -tol {
        Stability::Stable
    } else {
        Stability::Marginal
    }
}

/// One steady state of one regime.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyState {
    /// The regime whose ODEs it solves.
    pub regime: Regime,
    /// (φ_n, φ_v, φ_q, φ_ECM).
    pub phi: Vector4<f64>,
    /// The Jacobian's eigenvalues, 1/s, largest real part first (NaN when not computable).
    pub eigenvalues: [Complex<f64>; 4],
    /// Linear stability within its regime.
    pub stability: Stability,
    /// Its isotropy indicator r.
    pub r: f64,
    /// Whether the regime its own r and c_ext imply is `regime`.
    pub self_consistent: bool,
    /// ‖f(φ)‖∞, 1/s.
    pub residual: f64,
    /// An eigenvalue is zero (|λ| ≤ [`ZERO_EIGENVALUE_TOL`] · rate scale): the state is
    /// not isolated (it lies on a continuum of steady states, e.g. with k_deg = 0 every
    /// (0, 0, 0, φ_ECM) is one) or is a bifurcation point.
    pub degenerate: bool,
}

impl SteadyState {
    /// The state φ of `regime` with its eigenvalues (for φ = 0 the closed form of
    /// [`WellMixed::trivial_eigenvalues`]), stability and self-consistency.
    pub fn at(sys: &WellMixed, regime: Regime, phi: Vector4<f64>) -> Self {
        let l = if phi.iter().all(|&v| v == 0.0) {
            Some(sys.trivial_eigenvalues(regime))
        } else {
            eigenvalues(&sys.jacobian(&phi, regime))
        };
        let stability = classify(l.as_ref(), sys.rate_scale());
        let zero = ZERO_EIGENVALUE_TOL * sys.rate_scale();
        Self {
            regime,
            phi,
            eigenvalues: l.unwrap_or([Complex::new(f64::NAN, f64::NAN); 4]),
            stability,
            r: sys.isotropy(&phi),
            self_consistent: sys.implied_regime(&phi) == regime,
            residual: sys.rhs(&phi, regime).amax(),
            degenerate: l.is_some_and(|l| l.iter().any(|z| z.norm() <= zero)),
        }
    }

    /// φ_fl = 1 − Σφ.
    pub fn phi_fl(&self) -> f64 {
        1.0 - laws::solid_fraction(&self.phi)
    }

    /// Whether this is the trivial state φ = 0.
    pub fn is_trivial(&self) -> bool {
        self.phi.iter().all(|&v| v == 0.0)
    }

    /// The largest real part of the eigenvalues, 1/s.
    pub fn max_real(&self) -> f64 {
        self.eigenvalues[0].re
    }
}

/// splitmix64: the deterministic sequence of the Newton starts.
fn splitmix(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// The Newton starts: φ = 0 and [`NEWTON_STARTS`] points spread over the admissible set,
/// total solid log-uniform in [1e-4, 0.999], compositions random (deterministic).
pub fn newton_starts() -> Vec<Vector4<f64>> {
    let mut seed = 0x5EED_0F57_EAD1_u64;
    let mut starts = vec![Vector4::zeros()];
    for _ in 0..NEWTON_STARTS {
        let total = 10f64.powf(-4.0 + 4.0 * splitmix(&mut seed)).min(0.999);
        // Squared uniforms: compositions that favour one or two species as often as even ones.
        let w = Vector4::from_fn(|_, _| splitmix(&mut seed).powi(2) + 1e-6);
        starts.push(w * (total / w.sum()));
    }
    starts
}

/// Damped Newton iteration for f(φ) = 0 in `regime` from `start`: the analytic Jacobian,
/// a backtracking line search on ‖f‖₂, converged when the step is below 1e-13 ‖φ‖∞ (or f
/// vanishes) with ‖f‖∞ ≤ 1e-10 ‖φ‖∞ [`WellMixed::rate_scale`]. None when it fails to
/// converge in 100 iterations, the Jacobian is singular, or the iterate runs off.
pub(crate) fn newton(sys: &WellMixed, regime: Regime, start: Vector4<f64>) -> Option<Vector4<f64>> {
    newton_with(
        |p| sys.rhs(p, regime),
        |p| sys.jacobian(p, regime),
        sys.rate_scale(),
        start,
    )
}

/// The most states with a zero eigenvalue (besides φ = 0) that [`steady_states`] keeps in
/// one regime: more means a continuum of steady states, of which Newton finds a new point
/// from every start.
pub const MAX_DEGENERATE: usize = 3;

/// The steady states of one regime.
#[derive(Debug, Clone, PartialEq)]
pub struct RegimeStates {
    /// The regime.
    pub regime: Regime,
    /// Its admissible steady states, the trivial one first, then by Σφ.
    pub states: Vec<SteadyState>,
    /// How many more [`SteadyState::degenerate`] states were found and left out (beyond
    /// [`MAX_DEGENERATE`]): nonzero means a continuum of steady states.
    pub more_degenerate: usize,
}

/// Every admissible steady state of `regime`: Newton from [`newton_starts`], tiny negative
/// fractions (> −1e-12, rounding) set to 0, deduplicated, sorted by Σφ. The trivial state
/// φ = 0 is always the first. Of the states with a zero eigenvalue only the first
/// [`MAX_DEGENERATE`] besides φ = 0 are kept.
pub fn steady_states(sys: &WellMixed, regime: Regime) -> RegimeStates {
    let mut roots: Vec<Vector4<f64>> = vec![Vector4::zeros()];
    for start in newton_starts() {
        let Some(mut phi) = newton(sys, regime, start) else {
            continue;
        };
        if !admissible(&phi) {
            continue;
        }
        phi.apply(|v| *v = v.max(0.0));
        let same = |a: &Vector4<f64>| (a - phi).amax() <= 1e-9 * phi.amax().max(a.amax());
        if phi.amax() < 1e-14 || roots.iter().any(same) {
            continue;
        }
        roots.push(phi);
    }
    roots.sort_by(|a, b| a.sum().total_cmp(&b.sum()));
    let mut states = Vec::new();
    let (mut degenerate, mut more_degenerate) = (0, 0);
    for phi in roots {
        let s = SteadyState::at(sys, regime, phi);
        if s.degenerate && !s.is_trivial() {
            degenerate += 1;
            if degenerate > MAX_DEGENERATE {
                more_degenerate += 1;
                continue;
            }
        }
        states.push(s);
    }
    RegimeStates {
        regime,
        states,
        more_degenerate,
    }
}

/// The steady states of every regime of a parameter set.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// The well-mixed system.
    pub system: WellMixed,
    /// Each regime of [`Regime::ALL`] with its steady states.
    pub regimes: Vec<RegimeStates>,
}

impl Analysis {
    /// The self-consistent states, regime by regime.
    pub fn self_consistent(&self) -> impl Iterator<Item = &SteadyState> {
        self.regimes
            .iter()
            .flat_map(|r| r.states.iter())
            .filter(|s| s.self_consistent)
    }
}

/// The steady states of every regime of `p`.
pub fn analyse(p: &Params) -> Analysis {
    let system = WellMixed::new(p);
    let regimes = Regime::ALL
        .iter()
        .map(|&r| steady_states(&system, r))
        .collect();
    Analysis { system, regimes }
}

/// Which right side [`integrate`] follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    /// The ODEs of one regime, switches held.
    Fixed(Regime),
    /// The switched system: H_r and H_c from the state at every evaluation.
    Switched,
}

/// Integrates dφ/dt = f(φ) from `phi0` over `t_end` seconds with the classical fourth-order
/// Runge–Kutta method ([`ode::rk4`]) and steps of at most `dt` seconds; returns φ(t_end).
pub fn integrate(
    sys: &WellMixed,
    flow: Flow,
    phi0: Vector4<f64>,
    t_end: f64,
    dt: f64,
) -> Vector4<f64> {
    let f = |phi: &Vector4<f64>| match flow {
        Flow::Fixed(r) => sys.rhs(phi, r),
        Flow::Switched => sys.switched_rhs(phi),
    };
    let steps = (t_end / dt).ceil().max(1.0) as u64;
    ode::rk4(|phi| f(&phi), phi0, t_end, steps)
}

/// Damped Newton iteration on `f` = 0 with Jacobian `jac` from `start`, residuals measured
/// against `scale` (see [`newton`]).
pub(super) fn newton_with(
    f: impl Fn(&Vector4<f64>) -> Vector4<f64>,
    jac: impl Fn(&Vector4<f64>) -> Matrix4<f64>,
    scale: f64,
    start: Vector4<f64>,
) -> Option<Vector4<f64>> {
    let mut phi = start;
    let mut r = f(&phi);
    for _ in 0..100 {
        let step = jac(&phi).lu().solve(&(-r))?;
        if !step.iter().all(|v| v.is_finite()) {
            return None;
        }
        let norm = r.norm();
        let mut lambda = 1.0;
        let (mut trial, mut r_trial);
        loop {
            trial = phi + step * lambda;
            r_trial = f(&trial);
            if r_trial.norm() <= (1.0 - 1e-4 * lambda) * norm || lambda < 1e-6 {
                break;
            }
            lambda *= 0.5;
        }
        let moved = (trial - phi).amax();
        phi = trial;
        r = r_trial;
        if !phi.iter().all(|v| v.is_finite()) || phi.amax() > 1e6 {
            return None;
        }
        let size = phi.amax();
        if moved <= 1e-13 * size || r.amax() <= 1e-15 * scale * size || r.amax() == 0.0 {
            return (r.amax() <= 1e-10 * scale * size.max(1e-12)).then_some(phi);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::steady::{eigenvalues_text, states_csv, table};

    #[test]
    fn jacobian_matches_central_differences() {
        let mut seed = 7u64;
        for regime in Regime::ALL {
            for params in [Params::default(), {
                let mut p = Params::default();
                p.culture.c_ext = 1e-6;
                p.cells.k_g = 3e-6;
                p
            }] {
                let sys = WellMixed::new(&params);
                for _ in 0..50 {
                    let w = Vector4::from_fn(|_, _| splitmix(&mut seed));
                    let phi = w * (0.9 * splitmix(&mut seed) / w.sum());
                    // Off the kink of max(0, 1 − φ_ECM/φ_ECM,max).
                    if (phi[ECM] - sys.cells.phi_ecm_max).abs() < 1e-3 {
                        continue;
                    }
                    let j = sys.jacobian(&phi, regime);
                    for col in 0..4 {
                        let h = 1e-7;
                        let mut up = phi;
                        let mut down = phi;
                        up[col] += h;
                        down[col] -= h;
                        let fd = (sys.rhs(&up, regime) - sys.rhs(&down, regime)) / (2.0 * h);
                        for row in 0..4 {
                            let err = (fd[row] - j[(row, col)]).abs();
                            assert!(
                                err <= 1e-7 * sys.rate_scale(),
                                "{regime:?} φ {phi:?} ({row},{col}): fd {} vs {}",
                                fd[row],
                                j[(row, col)]
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn trivial_state_eigenvalues_match_their_closed_form() {
        for c_ext in [6.4e-6, 1.6e-6, 1e-7] {
            for k_g in [1e-7, 1e-5, 1e-4] {
                let mut p = Params::default();
                p.culture.c_ext = c_ext;
                p.cells.k_g = k_g;
                let sys = WellMixed::new(&p);
                for regime in Regime::ALL {
                    let zero = Vector4::zeros();
                    assert_eq!(sys.rhs(&zero, regime), zero);
                    let numeric = eigenvalues(&sys.jacobian(&zero, regime)).unwrap();
                    let closed = sys.trivial_eigenvalues(regime);
                    for (a, b) in numeric.iter().zip(&closed) {
                        assert!(
                            // Two of them are 1.6e-9 apart: the Schur form resolves
                            // them to ~1e-12 of the rate scale.
                            (a - b).norm() <= 1e-10 * sys.rate_scale(),
                            "{regime:?} {c_ext} {k_g}: {numeric:?} vs {closed:?}"
                        );
                    }
                }
            }
        }
    }

    /// The nontrivial states in closed form. H_r = 0: φ_fl = C_n/g, φ_q = φ_n/(τ_m C_q),
    /// φ_v = β φ_q/C_v, φ_ECM = a φ_v/(k_deg + a φ_v/φ_max), Σφ = 1 − φ_fl fixes φ_n.
    /// H_r = 1: φ_v = φ_ECM = 0, φ_fl = (C_n − β/(τ_m C_q))/g, φ_q = φ_n/(τ_m C_q).
    fn closed_form(sys: &WellMixed, regime: Regime) -> Option<Vector4<f64>> {
        let k = &sys.cells;
        let g = laws::mitotic_rate(k, 1.0, sys.c_ext);
        let c = laws::consumption_diagonal(k, regime.anisotropic, regime.oxygenated);
        let a = laws::matrix_synthesis_rate(k, 0.0, sys.c_ext);
        let q_per_n = 1.0 / (k.tau_m * c[Q]);
        if regime.anisotropic {
            let phi_fl = (c[N] - k.beta * q_per_n) / g;
            if !(0.0..1.0).contains(&phi_fl) {
                return None;
            }
            let n = (1.0 - phi_fl) / (1.0 + q_per_n);
            Some(Vector4::new(n, 0.0, n * q_per_n, 0.0))
        } else {
            let phi_fl = c[N] / g;
            if !(0.0..1.0).contains(&phi_fl) {
                return None;
            }
            let state = |n: f64| {
                let q = n * q_per_n;
                let v = k.beta * q / c[V];
                let e = a * v / (k.k_deg + a * v / k.phi_ecm_max);
                Vector4::new(n, v, q, e)
            };
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if state(mid).sum() < 1.0 - phi_fl {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            Some(state(0.5 * (lo + hi)))
        }
    }

    #[test]
    fn newton_finds_exactly_the_closed_form_states() {
        for c_ext in [6.4e-6, 1.6e-6] {
            for k_g in [1e-7, 1e-6, 1e-5, 1e-4] {
                let mut p = Params::default();
                p.culture.c_ext = c_ext;
                p.cells.k_g = k_g;
                let sys = WellMixed::new(&p);
                for regime in Regime::ALL {
                    let states = steady_states(&sys, regime).states;
                    assert!(states[0].is_trivial());
                    let expected = closed_form(&sys, regime);
                    assert_eq!(
                        states.len(),
                        1 + usize::from(expected.is_some()),
                        "{regime:?} {c_ext} {k_g}: {states:?}"
                    );
                    if let Some(e) = expected {
                        let err = (states[1].phi - e).amax();
                        assert!(
                            err <= 1e-10 * e.amax(),
                            "{regime:?}: {:?} vs {e:?}",
                            states[1].phi
                        );
                        assert!(states[1].residual <= 1e-12 * sys.rate_scale());
                    }
                }
            }
        }
    }

    #[test]
    fn isotropy_indicator_is_the_closed_form_and_the_same_for_both_kinematics() {
        let mut p = Params::default();
        p.mechanics.kinematics = Kinematics::Small;
        let small = WellMixed::new(&p);
        p.mechanics.kinematics = Kinematics::Finite;
        let finite = WellMixed::new(&p);
        let g_star = p.mechanics.g_star;
        let phi = Vector4::new(0.02, 0.05, 0.01, 0.03);
        let expected = g_star * small.h_b / small.h_a * (phi[V] + phi[Q] + phi[ECM]);
        assert!((small.isotropy(&phi) - expected).abs() <= 1e-15 * expected);
        assert_eq!(small.isotropy(&phi), finite.isotropy(&phi));
        // The finite stretch carries the load with the solver's stress law.
        let j = finite.stretch(&phi).unwrap();
        let phi_s = phi.sum();
        let again = laws::finite_stretch(finite.load(&phi), finite.h_a * phi_s * j);
        assert!((again - j).abs() <= 1e-12, "{again} vs {j}");
        let e = laws::green_strain(j);
        assert!(
            (laws::isotropy_indicator(phi_s, e, g_star, phi[N]) - expected).abs()
                <= 1e-9 * expected
        );
        // The small strain likewise: H_A φ_s ε = G.
        let eps = small.stretch(&phi).unwrap() - 1.0;
        assert!(
            (laws::isotropy_indicator(phi_s, eps, g_star, phi[N]) - expected).abs()
                <= 1e-12 * expected
        );
        // The threshold is the solver's.
        assert_eq!(small.r_bar, Params::default().isotropy_threshold_strain());
    }

    #[test]
    fn the_default_scenario_has_the_expected_states() {
        let a = analyse(&Params::default());
        let sc: Vec<&SteadyState> = a.self_consistent().collect();
        // The trivial state (isotropic, unstable: k_g c/(K_sat + c) > 1/τ_m) and the
        // anisotropic large state (stable).
        assert_eq!(sc.len(), 2, "{sc:?}");
        assert!(sc[0].is_trivial() && sc[0].stability == Stability::Unstable);
        assert!(!sc[0].regime.anisotropic && sc[0].regime.oxygenated);
        assert!(sc[1].regime.anisotropic && sc[1].stability == Stability::Stable);
        assert!(sc[1].phi[N] > 0.5 && sc[1].phi_fl() < 0.05);
        let text = table("default", &a);
        assert!(text.contains("regime H_r=1 H_c=0"));
        assert!(text.contains("self-consistent steady states"));
        let csv = states_csv(&a);
        assert_eq!(
            csv.lines().count(),
            1 + a.regimes.iter().map(|r| r.states.len()).sum::<usize>()
        );
    }

    #[test]
    fn classification_treats_near_zero_as_marginal() {
        let z = |re: f64, im: f64| Complex::new(re, im);
        let l = [z(1e-20, 0.0), z(-1.0, 0.0), z(-2.0, 0.0), z(-3.0, 0.0)];
        assert_eq!(classify(Some(&l), 1.0), Stability::Marginal);
        let l = [z(-1e-3, 2.0), z(-1e-3, -2.0), z(-2.0, 0.0), z(-3.0, 0.0)];
        assert_eq!(classify(Some(&l), 1.0), Stability::Stable);
        let l = [z(1e-3, 0.0), z(-1.0, 0.0), z(-2.0, 0.0), z(-3.0, 0.0)];
        assert_eq!(classify(Some(&l), 1.0), Stability::Unstable);
        assert_eq!(classify(None, 1.0), Stability::Undetermined);
        assert_eq!(
            eigenvalues_text(&[z(-1.0, 2.0), z(-1.0, -2.0), z(-3.0, 0.0), z(0.0, 0.0)]),
            "-1.0000e0±2.0000e0i, -3.0000e0, 0"
        );
        // With k_deg = 0 the trivial state has the eigenvalue −k_deg = 0 exactly; it is
        // unstable all the same, through g − C_n > 0.
        let mut p = Params::default();
        p.cells.k_deg = 0.0;
        let sys = WellMixed::new(&p);
        let l = sys.trivial_eigenvalues(Regime::ALL[0]);
        assert_eq!(classify(Some(&l), sys.rate_scale()), Stability::Unstable);
        assert!(l.iter().any(|z| z.re == 0.0));
    }
}
