//! Homogeneous steady states of the model and their stability: the well-mixed limit of
//! MODEL.md §2, behind `poromix steady`.
//!
//! # The system
//!
//! Uniform fields, no transport, c held at c_ext. The four solid fractions
//! φ = (φ_n, φ_v, φ_q, φ_ECM) then obey the ODEs
//!
//! ```text
//! dφ/dt = f(φ) = P(φ, c_ext, H_r) φ − C(H_r, H_c) φ,    φ_fl = 1 − Σφ
//! ```
//!
//! with P and C evaluated by [`laws::production_rates`] and [`laws::consumption_diagonal`]
//! (the solver's own physics, not a copy). The mechanics is the drained steady state of the
//! poroelastic system: with uniform fields the Darcy flux vanishes, so p = p(0) = 0, and the
//! stress balance T = T_b gives H_A φ_s ε = T_b + G ([`laws::growth_stress`] with the growth
//! law's strains). The small-strain solver's ε = ∂u/∂x and the finite-strain solver's
//! E = (J² − 1)/2 with J = [`laws::finite_stretch`]`(T_b + G, H_A ψ_s)`, ψ_s = J φ_s, obey the
//! same relation, φ_s ε = (T_b + G)/H_A (the finite stress law is H_A φ_s E), so the isotropy
//! indicator of [`laws::isotropy_indicator`] is the same for both kinematics:
//!
//! ```text
//! r = |(T_b + G)/H_A − g_n φ_n|,   with the constant law and T_b = 0:  r = g* (H_B/H_A)(φ_v + φ_q + φ_ECM)
//! ```
//!
//! and H_r = [`laws::anisotropy_switch`]`(r, r̄)` with r̄ = [`Params::isotropy_threshold_strain`]
//! (= `mechanics.isotropy_threshold`/μ, as in the solver), H_c = [`laws::oxygen_switch`]`(c_ext,
//! c_thr)`. The perfusion speed V_b is transport and drops out; T_b stays as a load.
//!
//! # Regimes
//!
//! For each switch regime (H_r, H_c) ∈ {0, 1}² the right side is smooth (but for the kink of
//! max(0, 1 − φ_ECM/φ_ECM,max)). A steady state of a regime is **self-consistent** when the
//! regime its own r and c_ext imply is that regime; the self-consistent states are the
//! steady states of the switched system. States exactly on the switching surface r = r̄
//! (sliding, Filippov, modes) are not searched.
//!
//! # Steady states and stability
//!
//! [`steady_states`] runs a damped Newton iteration with the analytic Jacobian
//! ([`WellMixed::jacobian`]) from many starts, keeps the admissible roots (every fraction
//! in [0, 1), Σφ < 1), deduplicated, and always includes the trivial state φ = 0. Stability
//! is linear: the eigenvalues of the Jacobian (nalgebra's real Schur form), [`Stability`].
//! A state is stable when every real part is below −[`ZERO_EIGENVALUE_TOL`] times the
//! rate scale [`WellMixed::rate_scale`], unstable when one is above +that, and marginal in
//! between (a zero eigenvalue: the linearisation cannot decide).
//!
//! # Continuation
//!
//! [`continue_branches`] traces every branch over one parameter with pseudo-arclength
//! continuation (tangent predictor, Newton corrector on the system bordered by the
//! arclength condition), marking folds, stability changes (Hopf when a complex pair
//! crosses), switching events and the end of a branch at the admissible boundary.
//! [`branches_csv`] and [`bifurcation_svg`] write the result.

use crate::model::Params;
use crate::model::laws::{self, ECM, GrowthLaw, N, Q, V};
use crate::model::params::{Cells, Kinematics};
use crate::model::schema;
use crate::study::report::esc;
use nalgebra::{Complex, Matrix4, SMatrix, SVector, Schur, Vector4};
use std::fmt::Write as _;

/// The unknowns of the continuation: (φ_n, φ_v, φ_q, φ_ECM, s), s the scaled parameter.
type Vector5 = SVector<f64, 5>;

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
    pub fn tag(&self) -> String {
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
    pub fn implied_regime(&self, phi: &Vector4<f64>) -> Regime {
        Regime {
            anisotropic: laws::anisotropy_switch(self.isotropy(phi), self.r_bar),
            oxygenated: self.implied_oxygenation(),
        }
    }

    /// H_c = 1 when c_ext > c_thr.
    pub fn implied_oxygenation(&self) -> bool {
        laws::oxygen_switch(self.c_ext, self.c_thr)
    }

    /// The switched right side: f in the regime φ implies.
    pub fn switched_rhs(&self, phi: &Vector4<f64>) -> Vector4<f64> {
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
pub fn admissible(phi: &Vector4<f64>) -> bool {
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
pub fn classify(l: Option<&[Complex<f64>; 4]>, rate_scale: f64) -> Stability {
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
pub fn newton(sys: &WellMixed, regime: Regime, start: Vector4<f64>) -> Option<Vector4<f64>> {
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
/// Runge–Kutta method and steps of at most `dt` seconds; returns φ(t_end).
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
    let h = t_end / steps as f64;
    let mut phi = phi0;
    for _ in 0..steps {
        let k1 = f(&phi);
        let k2 = f(&(phi + k1 * (0.5 * h)));
        let k3 = f(&(phi + k2 * (0.5 * h)));
        let k4 = f(&(phi + k3 * h));
        phi += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }
    phi
}

/// How the continuation parameter is spaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// s = (k − lo)/(hi − lo).
    Linear,
    /// s = log(k/lo)/log(hi/lo): the arclength sees decades (lo > 0).
    Log,
}

/// What `--continue KEY=LO:HI[:log]` asks for: one number key of the schema over [lo, hi].
#[derive(Debug, Clone, PartialEq)]
pub struct Continuation {
    /// The dotted key, e.g. `cells.k_g`.
    pub key: String,
    /// The range's lower end.
    pub lo: f64,
    /// The range's upper end (> lo).
    pub hi: f64,
    /// Linear or logarithmic spacing.
    pub scale: Scale,
}

impl Continuation {
    /// The parameter value at the scaled coordinate s (s ∈ [0, 1] spans [lo, hi]).
    pub fn value(&self, s: f64) -> f64 {
        match self.scale {
            Scale::Linear => self.lo + s * (self.hi - self.lo),
            Scale::Log => self.lo * (self.hi / self.lo).powf(s),
        }
    }

    /// The scaled coordinate of the parameter value `v`.
    pub fn coordinate(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => (v - self.lo) / (self.hi - self.lo),
            Scale::Log => (v / self.lo).ln() / (self.hi / self.lo).ln(),
        }
    }

    /// `base` with the key set to the value at s (not validated: the corrector may look
    /// just outside [lo, hi]).
    pub fn params(&self, base: &Params, s: f64) -> Params {
        let mut p = base.clone();
        if let Some(doc) = schema::doc(&self.key) {
            doc.set(&mut p, self.value(s));
        }
        p
    }

    /// The well-mixed system at s.
    pub fn system(&self, base: &Params, s: f64) -> WellMixed {
        WellMixed::new(&self.params(base, s))
    }
}

/// Why a point of a branch is marked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Event {
    /// A fold (turning point): the parameter component of the tangent changes sign.
    Fold,
    /// A complex pair of eigenvalues crosses the imaginary axis.
    Hopf,
    /// A real eigenvalue crosses zero away from a fold: a branch point (transcritical or
    /// pitchfork), where another branch crosses this one.
    Branch,
    /// r crosses r̄: the state enters or leaves the regime it implies (H_r).
    SwitchAnisotropy,
    /// c_ext crosses c_thr (H_c); only when the parameter moves one of them.
    SwitchOxygen,
    /// The branch leaves the admissible set here: it meets the trivial state φ = 0.
    BoundaryTrivial,
    /// The branch leaves the admissible set here: the fraction with this index reaches 0.
    BoundaryFraction(usize),
    /// The branch leaves the admissible set here: φ_fl reaches 0.
    BoundaryFluid,
    /// The continuation could not go on (the step fell below its minimum, or the step
    /// budget ran out).
    Stuck,
}

impl Event {
    /// The CSV word: `fold`, `hopf`, `branch`, `switch(H_r)`, `switch(H_c)`,
    /// `boundary(trivial)`, `boundary(phi_v=0)`, `boundary(phi_fl=0)`, `stuck`.
    pub fn tag(&self) -> String {
        match self {
            Event::Fold => "fold".into(),
            Event::Hopf => "hopf".into(),
            Event::Branch => "branch".into(),
            Event::SwitchAnisotropy => "switch(H_r)".into(),
            Event::SwitchOxygen => "switch(H_c)".into(),
            Event::BoundaryTrivial => "boundary(trivial)".into(),
            Event::BoundaryFraction(i) => format!("boundary({}=0)", laws::SPECIES[*i]),
            Event::BoundaryFluid => "boundary(phi_fl=0)".into(),
            Event::Stuck => "stuck".into(),
        }
    }

    /// Whether the event changes the stability (folds, Hopf and branch points).
    pub fn is_bifurcation(&self) -> bool {
        matches!(self, Event::Fold | Event::Hopf | Event::Branch)
    }
}

/// One point of a branch.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchPoint {
    /// The parameter's value.
    pub value: f64,
    /// Its scaled coordinate s.
    pub s: f64,
    /// (φ_n, φ_v, φ_q, φ_ECM).
    pub phi: Vector4<f64>,
    /// The eigenvalue of largest real part, 1/s.
    pub leading: Complex<f64>,
    /// Stability within the branch's regime.
    pub stability: Stability,
    /// Whether the state implies the branch's regime.
    pub self_consistent: bool,
    /// r − r̄.
    pub r_margin: f64,
    /// The event marked here, if any.
    pub event: Option<Event>,
}

/// A branch of steady states of one regime, in order of arclength.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// 1, 2, … in the order of [`continue_branches`]'s result.
    pub id: usize,
    /// The regime whose ODEs its states solve.
    pub regime: Regime,
    /// Whether it is the trivial branch φ = 0.
    pub trivial: bool,
    /// The points.
    pub points: Vec<BranchPoint>,
}

impl Branch {
    /// The marked points.
    pub fn events(&self) -> impl Iterator<Item = (&BranchPoint, Event)> {
        self.points.iter().filter_map(|p| p.event.map(|e| (p, e)))
    }

    /// Whether any point is self-consistent.
    pub fn ever_self_consistent(&self) -> bool {
        self.points.iter().any(|p| p.self_consistent)
    }
}

/// Continuation settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracing {
    /// Parameter values at which steady states are seeded (spread evenly in s).
    pub seeds: usize,
    /// Largest arclength step (in the scaled (φ, s) space).
    pub max_step: f64,
    /// Smallest arclength step before the branch is given up ([`Event::Stuck`]).
    pub min_step: f64,
    /// Most steps in each direction from a seed.
    pub max_steps: usize,
    /// Points of the trivial branch φ = 0 (evenly spread in s, events added).
    pub trivial_samples: usize,
}

impl Default for Tracing {
    fn default() -> Self {
        Self {
            seeds: 9,
            max_step: 0.01,
            min_step: 1e-9,
            max_steps: 5_000,
            trivial_samples: 100,
        }
    }
}

/// A one-parameter family of right sides, as the continuation sees it (s the scaled
/// parameter).
trait Family {
    /// f(φ; s), 1/s.
    fn rhs(&self, phi: &Vector4<f64>, s: f64) -> Vector4<f64>;
    /// ∂f/∂φ at (φ; s), 1/s.
    fn jacobian(&self, phi: &Vector4<f64>, s: f64) -> Matrix4<f64>;
    /// The scale of zero eigenvalues at s, 1/s.
    fn rate_scale(&self, s: f64) -> f64;
    /// [r − r̄, c_ext − c_thr] at (φ; s).
    fn margins(&self, phi: &Vector4<f64>, s: f64) -> [f64; 2];
    /// Whether φ implies the family's regime at s.
    fn self_consistent(&self, phi: &Vector4<f64>, s: f64) -> bool;
    /// The parameter value at s.
    fn value(&self, s: f64) -> f64;
}

/// The well-mixed ODEs of one regime along a [`Continuation`].
struct RegimeFamily<'a> {
    base: &'a Params,
    spec: &'a Continuation,
    regime: Regime,
}

impl Family for RegimeFamily<'_> {
    fn rhs(&self, phi: &Vector4<f64>, s: f64) -> Vector4<f64> {
        self.spec.system(self.base, s).rhs(phi, self.regime)
    }
    fn jacobian(&self, phi: &Vector4<f64>, s: f64) -> Matrix4<f64> {
        self.spec.system(self.base, s).jacobian(phi, self.regime)
    }
    fn rate_scale(&self, s: f64) -> f64 {
        self.spec.system(self.base, s).rate_scale()
    }
    fn margins(&self, phi: &Vector4<f64>, s: f64) -> [f64; 2] {
        let sys = self.spec.system(self.base, s);
        [sys.isotropy(phi) - sys.r_bar, sys.c_ext - sys.c_thr]
    }
    fn self_consistent(&self, phi: &Vector4<f64>, s: f64) -> bool {
        self.spec.system(self.base, s).implied_regime(phi) == self.regime
    }
    fn value(&self, s: f64) -> f64 {
        self.spec.value(s)
    }
}

/// Pseudo-arclength continuation of the branches of one family.
struct Tracer<F> {
    family: F,
    /// Residual scale: f is divided by it so that the scaled system is O(φ).
    scale: f64,
    /// Whether the branch traced is the trivial one (else reaching φ = 0 ends it).
    trivial: bool,
}

/// A corrected point and the tangent there.
#[derive(Debug, Clone, Copy)]
struct Node {
    y: Vector5,
    t: Vector5,
}

fn phi_of(y: &Vector5) -> Vector4<f64> {
    Vector4::new(y[0], y[1], y[2], y[3])
}

/// Damped Newton iteration on `f` = 0 with Jacobian `jac` from `start`, residuals measured
/// against `scale` (see [`newton`]).
fn newton_with(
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

impl<F: Family> Tracer<F> {
    fn residual(&self, y: &Vector5) -> Vector4<f64> {
        self.family.rhs(&phi_of(y), y[4]) / self.scale
    }

    /// [∂F/∂φ | ∂F/∂s] of the scaled residual; ∂F/∂s by a central difference.
    fn jacobian(&self, y: &Vector5) -> SMatrix<f64, 4, 5> {
        let j = self.family.jacobian(&phi_of(y), y[4]) / self.scale;
        let ds = 1e-6;
        let mut up = *y;
        let mut down = *y;
        up[4] += ds;
        down[4] -= ds;
        let fs = (self.residual(&up) - self.residual(&down)) / (2.0 * ds);
        let mut a = SMatrix::<f64, 4, 5>::zeros();
        a.fixed_view_mut::<4, 4>(0, 0).copy_from(&j);
        a.fixed_view_mut::<4, 1>(0, 4).copy_from(&fs);
        a
    }

    /// The unit tangent at y (the null vector of the Jacobian), oriented along `reference`.
    fn tangent(&self, y: &Vector5, reference: &Vector5) -> Option<Vector5> {
        let a = self.jacobian(y);
        let mut m = SMatrix::<f64, 5, 5>::zeros();
        m.fixed_view_mut::<4, 5>(0, 0).copy_from(&a);
        m.set_row(4, &reference.transpose());
        let mut rhs = Vector5::zeros();
        rhs[4] = 1.0;
        let t = match m.lu().solve(&rhs) {
            Some(t) if t.iter().all(|v| v.is_finite()) && t.norm() > 0.0 => t,
            _ => {
                // The null vector of the 4 × 5 Jacobian: the right singular vector of the
                // smallest singular value of the square matrix with a zero row added.
                let mut sq = SMatrix::<f64, 5, 5>::zeros();
                sq.fixed_view_mut::<4, 5>(0, 0).copy_from(&a);
                let svd = sq.svd(false, true);
                let vt = svd.v_t?;
                let k = svd.singular_values.imin();
                vt.row(k).transpose()
            }
        };
        let t = t.normalize();
        Some(if t.dot(reference) < 0.0 { -t } else { t })
    }

    /// Newton's method on [F(y); t·(y − y_pred)] = 0; the point and its iteration count.
    fn correct(&self, y_pred: &Vector5, t: &Vector5) -> Option<(Vector5, usize)> {
        let mut y = *y_pred;
        for it in 1..=12 {
            let f = self.residual(&y);
            let mut m = SMatrix::<f64, 5, 5>::zeros();
            m.fixed_view_mut::<4, 5>(0, 0).copy_from(&self.jacobian(&y));
            m.set_row(4, &t.transpose());
            let mut g = Vector5::zeros();
            g.fixed_view_mut::<4, 1>(0, 0).copy_from(&f);
            g[4] = t.dot(&(y - y_pred));
            let dy = m.lu().solve(&(-g))?;
            if !dy.iter().all(|v| v.is_finite()) {
                return None;
            }
            y += dy;
            if dy.amax() <= 1e-12 * (1.0 + y.amax()) {
                let f = self.residual(&y);
                return (f.amax() <= 1e-10 * phi_of(&y).amax().max(1e-9)).then_some((y, it));
            }
        }
        None
    }

    /// Newton's method on F(φ, s) = 0 at fixed s.
    fn fixed(&self, phi: Vector4<f64>, s: f64) -> Option<Vector4<f64>> {
        newton_with(
            |p| self.family.rhs(p, s),
            |p| self.family.jacobian(p, s),
            self.family.rate_scale(s),
            phi,
        )
    }

    /// Whether y may be on the branch: admissible, s in [0, 1], and (for a branch that is
    /// not the trivial one) not the trivial state.
    fn acceptable(&self, y: &Vector5) -> bool {
        let phi = phi_of(y);
        let s_ok = (-1e-12..=1.0 + 1e-12).contains(&y[4]);
        s_ok && admissible(&phi) && (self.trivial || phi.amax() > 1e-13)
    }

    /// The eigenvalues at y, largest real part first.
    fn spectrum(&self, y: &Vector5) -> Option<[Complex<f64>; 4]> {
        eigenvalues(&self.family.jacobian(&phi_of(y), y[4]))
    }

    /// The eigenvalue of largest real part at y.
    fn leading(&self, y: &Vector5) -> Complex<f64> {
        self.spectrum(y)
            .map_or(Complex::new(f64::NAN, f64::NAN), |l| l[0])
    }

    fn point(&self, y: &Vector5, event: Option<Event>) -> BranchPoint {
        let phi = phi_of(y).map(|v| v.max(0.0));
        let s = y[4];
        let l = eigenvalues(&self.family.jacobian(&phi, s));
        BranchPoint {
            value: self.family.value(s),
            s,
            phi,
            leading: l.map_or(Complex::new(f64::NAN, f64::NAN), |l| l[0]),
            stability: classify(l.as_ref(), self.family.rate_scale(s)),
            self_consistent: self.family.self_consistent(&phi, s),
            r_margin: self.family.margins(&phi, s)[0],
            event,
        }
    }

    /// The test functions whose sign changes mark events: [t_s, max Re λ − tol, r − r̄,
    /// c_ext − c_thr], tol = [`ZERO_EIGENVALUE_TOL`] · rate scale, so that a zero eigenvalue
    /// held along the branch (a continuum of states) is not taken for a crossing.
    fn tests(&self, n: &Node) -> [f64; 4] {
        let s = n.y[4];
        let [r, c] = self.family.margins(&phi_of(&n.y), s);
        let tol = ZERO_EIGENVALUE_TOL * self.family.rate_scale(s);
        [n.t[4], self.leading(&n.y).re - tol, r, c]
    }

    /// The corrected point at arclength h from `from` along its tangent.
    fn at(&self, from: &Node, h: f64) -> Option<Node> {
        let (y, _) = self.correct(&(from.y + from.t * h), &from.t)?;
        let t = self.tangent(&y, &from.t)?;
        Some(Node { y, t })
    }

    /// Bisection on the arclength in (0, h) for the sign change of test function `i` of
    /// [`Tracer::tests`] (its sign at `from` differs from its sign at h).
    fn locate(&self, from: &Node, h: f64, i: usize) -> Option<Node> {
        let sign0 = self.tests(from)[i] > 0.0;
        let (mut lo, mut hi) = (0.0, h);
        let mut best = None;
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            let n = self.at(from, mid)?;
            if (self.tests(&n)[i] > 0.0) == sign0 {
                lo = mid;
            } else {
                hi = mid;
                best = Some(n);
            }
            if hi - lo <= 1e-12 * h {
                break;
            }
        }
        best.or_else(|| self.at(from, hi))
    }

    /// The last acceptable point in (0, h) by bisection, where the point at h is not.
    fn last_acceptable(&self, from: &Node, h: f64) -> Node {
        let (mut lo, mut hi) = (0.0, h);
        let mut best = *from;
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            match self.at(from, mid) {
                Some(n) if self.acceptable(&n.y) => {
                    lo = mid;
                    best = n;
                }
                _ => hi = mid,
            }
            if hi - lo <= 1e-13 * h {
                break;
            }
        }
        best
    }

    /// The events between `from` and `to` (at arclength h from it), located and ordered
    /// along the branch.
    fn events_between(&self, from: &Node, to: &Node, h: f64) -> Vec<BranchPoint> {
        let (a, b) = (self.tests(from), self.tests(to));
        let changed = |i: usize| a[i] != 0.0 && b[i] != 0.0 && (a[i] > 0.0) != (b[i] > 0.0);
        let mut out: Vec<(f64, BranchPoint)> = Vec::new();
        let mut mark = |i: usize, event: &dyn Fn(&Node) -> Event| {
            if let Some(n) = self.locate(from, h, i) {
                let along = (n.y - from.y).dot(&from.t);
                out.push((along, self.point(&n.y, Some(event(&n)))));
            }
        };
        let fold = changed(0);
        if fold {
            mark(0, &|_| Event::Fold);
        }
        // A fold's stability change is the fold's own.
        if changed(1) && !fold {
            mark(1, &|n| {
                let complex = self.leading(&n.y).im.abs() > 1e-6 * self.family.rate_scale(n.y[4]);
                if complex { Event::Hopf } else { Event::Branch }
            });
        }
        if changed(2) {
            mark(2, &|_| Event::SwitchAnisotropy);
        }
        if changed(3) {
            mark(3, &|_| Event::SwitchOxygen);
        }
        out.sort_by(|x, y| x.0.total_cmp(&y.0));
        out.into_iter().map(|(_, p)| p).collect()
    }

    /// Why the branch ends at y (not acceptable just beyond it), when not at the range's end.
    fn boundary_event(&self, y: &Vector5) -> Option<Event> {
        let phi = phi_of(y);
        if phi.amax() < 1e-6 {
            return Some(Event::BoundaryTrivial);
        }
        if 1.0 - phi.sum() < 1e-6 {
            return Some(Event::BoundaryFluid);
        }
        phi.iter()
            .position(|&v| v < 1e-7)
            .map(Event::BoundaryFraction)
    }

    /// Traces from `seed` in the direction of s growing (`forward`) or shrinking; the
    /// points after the seed.
    fn trace(&self, seed: Vector5, forward: bool, tr: &Tracing) -> Vec<BranchPoint> {
        let mut out = Vec::new();
        let mut dir = Vector5::zeros();
        dir[4] = if forward { 1.0 } else { -1.0 };
        let Some(t0) = self.tangent(&seed, &dir) else {
            return out;
        };
        let mut node = Node { y: seed, t: t0 };
        let mut h = tr.max_step * 0.1;
        for _ in 0..tr.max_steps {
            if h < tr.min_step {
                out.push(self.point(&node.y, Some(Event::Stuck)));
                return out;
            }
            let pred = node.y + node.t * h;
            let Some((y, iters)) = self.correct(&pred, &node.t) else {
                h *= 0.5;
                continue;
            };
            let Some(t) = self.tangent(&y, &node.t) else {
                h *= 0.5;
                continue;
            };
            // Step control: the corrector must stay near the predictor and the tangent must
            // turn by less than ~10° (this also keeps the corrector on its own branch where
            // two cross).
            if (y - pred).norm() > 0.2 * h || t.dot(&node.t) < 0.985 {
                h *= 0.5;
                continue;
            }
            let next = Node { y, t };
            if !self.acceptable(&y) {
                let mut end = self.last_acceptable(&node, h);
                let hh = (end.y - node.y).dot(&node.t).max(0.0);
                let bound = if end.y[4] > 0.5 { 1.0 } else { 0.0 };
                let at_range_end = (end.y[4] - bound).abs() < 1e-6;
                if at_range_end && let Some(phi) = self.fixed(phi_of(&end.y), bound) {
                    // The end of the range: land exactly on it.
                    end.y = Vector5::new(phi[0], phi[1], phi[2], phi[3], bound);
                }
                let event = self.boundary_event(&end.y);
                if !at_range_end && event.is_none() {
                    // Not at the boundary yet: near a branch point the corrector can jump to
                    // the other branch before this one leaves the admissible set. Go on from
                    // the last good point with a smaller step.
                    if hh > 0.0 {
                        out.extend(self.events_between(&node, &end, hh));
                        out.push(self.point(&end.y, None));
                        node = end;
                        h = 0.5 * hh;
                    } else {
                        h *= 0.5;
                    }
                    continue;
                }
                out.extend(self.events_between(&node, &end, hh));
                out.push(self.point(&end.y, if at_range_end { None } else { event }));
                return out;
            }
            out.extend(self.events_between(&node, &next, h));
            out.push(self.point(&y, None));
            node = next;
            if iters <= 3 {
                h = (h * 1.5).min(tr.max_step);
            }
        }
        out.push(self.point(&node.y, Some(Event::Stuck)));
        out
    }

    /// The whole branch through `seed`: both directions joined (a direction that starts at
    /// the range's end is empty).
    fn branch(&self, seed: Vector5, tr: &Tracing) -> Vec<BranchPoint> {
        let back = if seed[4] > 0.0 {
            self.trace(seed, false, tr)
        } else {
            Vec::new()
        };
        let fwd = if seed[4] < 1.0 {
            self.trace(seed, true, tr)
        } else {
            Vec::new()
        };
        let mut points: Vec<BranchPoint> = back.into_iter().rev().collect();
        points.push(self.point(&seed, None));
        points.extend(fwd);
        points
    }

    /// The trivial branch φ = 0, known in closed form: `samples` + 1 points evenly spread
    /// in s, with its events (the largest real eigenvalue, r − r̄ and c_ext − c_thr changing
    /// sign) located by bisection in s. Needs no tangent, so it is traced even where the
    /// trivial state is not isolated (k_deg = 0 makes every (0, 0, 0, φ_ECM) steady).
    fn trivial_branch(&self, samples: usize) -> Vec<BranchPoint> {
        let zero = Vector4::zeros();
        let tests = |s: f64| {
            let [r, c] = self.family.margins(&zero, s);
            let lead = eigenvalues(&self.family.jacobian(&zero, s))
                .map_or(Complex::new(f64::NAN, f64::NAN), |l| l[0]);
            let tol = ZERO_EIGENVALUE_TOL * self.family.rate_scale(s);
            ([lead.re - tol, r, c], lead)
        };
        let at =
            |s: f64, event: Option<Event>| self.point(&Vector5::new(0.0, 0.0, 0.0, 0.0, s), event);
        let n = samples.max(1);
        let mut out = vec![at(0.0, None)];
        for k in 1..=n {
            let (s0, s1) = ((k - 1) as f64 / n as f64, k as f64 / n as f64);
            let (a, b) = (tests(s0).0, tests(s1).0);
            let mut found: Vec<(f64, Event)> = Vec::new();
            for i in 0..3 {
                if a[i] == 0.0 || b[i] == 0.0 || (a[i] > 0.0) == (b[i] > 0.0) {
                    continue;
                }
                let (mut lo, mut hi) = (s0, s1);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if (tests(mid).0[i] > 0.0) == (a[i] > 0.0) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let event = match i {
                    0 if tests(hi).1.im.abs() > 1e-6 * self.family.rate_scale(hi) => Event::Hopf,
                    0 => Event::Branch,
                    1 => Event::SwitchAnisotropy,
                    _ => Event::SwitchOxygen,
                };
                found.push((hi, event));
            }
            found.sort_by(|x, y| x.0.total_cmp(&y.0));
            out.extend(found.into_iter().map(|(s, e)| at(s, Some(e))));
            out.push(at(s1, None));
        }
        out
    }

    /// Whether the state φ at s lies on `branch` (its interpolated state at s, or a Newton
    /// solve from there, is φ).
    fn covers(&self, branch: &[BranchPoint], phi: &Vector4<f64>, s: f64) -> bool {
        let same = |a: &Vector4<f64>| (a - phi).amax() <= 1e-7 * phi.amax().max(a.amax()) + 1e-14;
        branch.iter().any(|p| p.s == s && same(&p.phi))
            || branch.windows(2).any(|w| {
                let (lo, hi) = if w[0].s <= w[1].s {
                    (&w[0], &w[1])
                } else {
                    (&w[1], &w[0])
                };
                if !(lo.s <= s && s <= hi.s) || hi.s == lo.s {
                    return false;
                }
                let guess = lo.phi + (hi.phi - lo.phi) * ((s - lo.s) / (hi.s - lo.s));
                same(&guess) || self.fixed(guess, s).is_some_and(|p| same(&p))
            })
    }
}

/// Every branch of steady states of every regime over the parameter range of `spec`:
/// steady states are seeded at `tracing.seeds` parameter values, and each seed not on a
/// branch already traced is followed in both directions until the range ends or the
/// branch leaves the admissible set. The trivial branch φ = 0 is known and sampled
/// instead; states with a zero eigenvalue ([`SteadyState::degenerate`]) are not continued.
/// Branches are ordered by regime ([`Regime::ALL`]), the trivial one first.
pub fn continue_branches(base: &Params, spec: &Continuation, tracing: &Tracing) -> Vec<Branch> {
    let scale = WellMixed::new(base).rate_scale();
    let mut branches: Vec<Branch> = Vec::new();
    for regime in Regime::ALL {
        let trivial = Tracer {
            family: RegimeFamily { base, spec, regime },
            scale,
            trivial: true,
        };
        let mut mine: Vec<Branch> = vec![Branch {
            id: 0,
            regime,
            trivial: true,
            points: trivial.trivial_branch(tracing.trivial_samples),
        }];
        let seeds = tracing.seeds.max(2);
        for k in 0..seeds {
            let s = k as f64 / (seeds - 1) as f64;
            let sys = spec.system(base, s);
            for state in steady_states(&sys, regime).states {
                // The trivial branch is known; a continuum of states has no unique
                // tangent and is not continued.
                if state.is_trivial() || state.degenerate {
                    continue;
                }
                let tracer = Tracer {
                    family: RegimeFamily { base, spec, regime },
                    scale,
                    trivial: false,
                };
                if mine
                    .iter()
                    .filter(|b| !b.trivial)
                    .any(|b| tracer.covers(&b.points, &state.phi, s))
                {
                    continue;
                }
                let p = state.phi;
                let points = tracer.branch(Vector5::new(p[0], p[1], p[2], p[3], s), tracing);
                mine.push(Branch {
                    id: 0,
                    regime,
                    trivial: false,
                    points,
                });
            }
        }
        mine.sort_by(|a, b| {
            b.trivial.cmp(&a.trivial).then(
                a.points[0].phi[N]
                    .total_cmp(&b.points[0].phi[N])
                    .then(a.points[0].s.total_cmp(&b.points[0].s)),
            )
        });
        branches.extend(mine);
    }
    for (i, b) in branches.iter_mut().enumerate() {
        b.id = i + 1;
    }
    branches
}

/// A number for a CSV file: `0` for zero, else Rust's shortest round-trip `{:e}` form.
fn num(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v:e}")
    }
}

/// `branches.csv`: one row per branch point, header
/// `branch,regime,KEY,phi_n,phi_v,phi_q,phi_ecm,max_re_lambda,max_re_lambda_im,stable,self_consistent,event`.
pub fn branches_csv(spec: &Continuation, branches: &[Branch]) -> String {
    let mut out = format!(
        "branch,regime,{},phi_n,phi_v,phi_q,phi_ecm,max_re_lambda,max_re_lambda_im,stable,self_consistent,event\n",
        spec.key
    );
    for b in branches {
        for p in &b.points {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{},{},{}",
                b.id,
                b.regime.tag(),
                num(p.value),
                num(p.phi[0]),
                num(p.phi[1]),
                num(p.phi[2]),
                num(p.phi[3]),
                num(p.leading.re),
                num(p.leading.im),
                p.stability.word(),
                if p.self_consistent { "yes" } else { "no" },
                p.event.map(|e| e.tag()).unwrap_or_default()
            );
        }
    }
    out
}

/// `states.csv`: one row per steady state of [`analyse`], header
/// `regime,phi_n,phi_v,phi_q,phi_ecm,phi_fl,r,r_bar,lambda1_re,lambda1_im,…,lambda4_im,stable,self_consistent`.
pub fn states_csv(a: &Analysis) -> String {
    let mut out = String::from("regime,phi_n,phi_v,phi_q,phi_ecm,phi_fl,r,r_bar");
    for i in 1..=4 {
        let _ = write!(out, ",lambda{i}_re,lambda{i}_im");
    }
    out.push_str(",stable,self_consistent\n");
    for RegimeStates { regime, states, .. } in &a.regimes {
        for s in states {
            let _ = write!(
                out,
                "{},{},{},{},{},{},{},{}",
                regime.tag(),
                num(s.phi[0]),
                num(s.phi[1]),
                num(s.phi[2]),
                num(s.phi[3]),
                num(s.phi_fl()),
                num(s.r),
                num(a.system.r_bar)
            );
            for l in &s.eigenvalues {
                let _ = write!(out, ",{},{}", num(l.re), num(l.im));
            }
            let _ = writeln!(
                out,
                ",{},{}",
                s.stability.word(),
                if s.self_consistent { "yes" } else { "no" }
            );
        }
    }
    out
}

/// A number for the table: `0` for zero, else 4 significant digits with an exponent.
pub fn short(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v:.4e}")
    }
}

/// The eigenvalues as text: real ones as numbers, a complex pair once as `a±bi`.
pub fn eigenvalues_text(l: &[Complex<f64>; 4]) -> String {
    let scale = l.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let mut parts = Vec::new();
    let mut skip = false;
    for (i, z) in l.iter().enumerate() {
        if skip {
            skip = false;
            continue;
        }
        if z.im.abs() <= 1e-12 * scale || !z.im.is_finite() {
            parts.push(short(z.re));
        } else {
            parts.push(format!("{}±{:.4e}i", short(z.re), z.im.abs()));
            // The conjugate is next (same real part).
            skip = l
                .get(i + 1)
                .is_some_and(|w| (w.im + z.im).abs() <= 1e-9 * scale);
        }
    }
    parts.join(", ")
}

/// The printed table of [`analyse`]'s result: every regime's states with their fractions,
/// eigenvalues, stability and self-consistency, then the self-consistent set.
pub fn table(name: &str, a: &Analysis) -> String {
    let sys = &a.system;
    let mut out = String::new();
    let kin = match sys.kinematics {
        Kinematics::Small => "small strain",
        Kinematics::Finite => "finite strain",
    };
    let _ = writeln!(
        out,
        "steady {name}: homogeneous steady states of the well-mixed ODEs (uniform fields, no transport)"
    );
    let _ = writeln!(
        out,
        "  c = c_ext = {:.4e} g/cm³ ({} c_thr = {:.4e}: H_c = {}); T_b = {} dyne/cm², p = 0; {kin}",
        sys.c_ext,
        if sys.implied_oxygenation() { ">" } else { "<=" },
        sys.c_thr,
        u8::from(sys.implied_oxygenation()),
        sys.traction
    );
    let _ = writeln!(
        out,
        "  r = |(T_b + G)/H_A − g_n φ_n| against r̄ = {:.4e}; eigenvalues in 1/s; zero means |Re λ| <= {:.1e}",
        sys.r_bar,
        ZERO_EIGENVALUE_TOL * sys.rate_scale()
    );
    for RegimeStates {
        regime,
        states,
        more_degenerate,
    } in &a.regimes
    {
        let _ = writeln!(out);
        let _ = writeln!(out, "regime {} ({})", regime.label(), regime.words());
        let _ = writeln!(
            out,
            // "r/r̄" has a combining macron: 4 chars, 3 columns wide.
            "  {:>2}  {:<11} {:<11} {:<11} {:<11} {:<11} {:<12} {:<9} self-consistent",
            "#", "phi_n", "phi_v", "phi_q", "phi_ecm", "phi_fl", "r/r̄", "stability"
        );
        for (i, s) in states.iter().enumerate() {
            let _ = writeln!(
                out,
                "  {:>2}  {:<11} {:<11} {:<11} {:<11} {:<11} {:<11} {:<9} {}",
                i + 1,
                short(s.phi[0]),
                short(s.phi[1]),
                short(s.phi[2]),
                short(s.phi[3]),
                short(s.phi_fl()),
                short(s.r / sys.r_bar),
                s.stability.word(),
                if s.self_consistent { "yes" } else { "no" }
            );
            let _ = writeln!(
                out,
                "      λ: {}{}",
                eigenvalues_text(&s.eigenvalues),
                if s.degenerate {
                    "  (a zero eigenvalue: not an isolated state)"
                } else {
                    ""
                }
            );
        }
        if *more_degenerate > 0 {
            let _ = writeln!(
                out,
                "  … and {more_degenerate} more states with a zero eigenvalue: a continuum of steady states (k_deg = 0 or k_apo = 0?); only {MAX_DEGENERATE} shown"
            );
        }
    }
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "self-consistent steady states (the regime their own r and c_ext imply; states on r = r̄ are not searched)"
    );
    let mut any = false;
    for RegimeStates { regime, states, .. } in &a.regimes {
        for (i, s) in states.iter().enumerate().filter(|(_, s)| s.self_consistent) {
            any = true;
            let _ = writeln!(
                out,
                "  {} #{}: φ = ({}, {}, {}, {}), {}, max Re λ = {}",
                regime.label(),
                i + 1,
                short(s.phi[0]),
                short(s.phi[1]),
                short(s.phi[2]),
                short(s.phi[3]),
                s.stability.word(),
                short(s.max_real())
            );
        }
    }
    if !any {
        let _ = writeln!(out, "  none");
    }
    out
}

/// The branches' events as text lines, one per event.
pub fn events_text(spec: &Continuation, branches: &[Branch]) -> String {
    let mut out = String::new();
    for b in branches {
        let first = &b.points[0];
        let last = &b.points[b.points.len() - 1];
        let _ = writeln!(
            out,
            "branch {} ({}{}): {} {} → {}, {} points, {} → {}",
            b.id,
            b.regime.label(),
            if b.trivial { ", trivial" } else { "" },
            spec.key,
            short(first.value),
            short(last.value),
            b.points.len(),
            first.stability.word(),
            last.stability.word()
        );
        for (p, e) in b.events() {
            let _ = writeln!(
                out,
                "    {:<18} at {} = {}: φ_n = {}, max Re λ = {}{}",
                e.tag(),
                spec.key,
                short(p.value),
                short(p.phi[N]),
                short(p.leading.re),
                if p.leading.im.abs() > 0.0 {
                    format!(" ± {:.3e}i", p.leading.im.abs())
                } else {
                    String::new()
                }
            );
        }
    }
    out
}

/// Colours of the regimes, in the order of [`Regime::ALL`].
const COLOURS: [&str; 4] = ["#1f6fb4", "#c62828", "#2e8b3e", "#7e57c2"];

fn colour(r: Regime) -> &'static str {
    let i = Regime::ALL.iter().position(|&x| x == r).unwrap_or(0);
    COLOURS[i]
}

/// The bifurcation diagram: steady φ_n against the parameter (log axis for a log range),
/// stable solid, unstable dashed, marginal dotted; one colour per regime; thick where the
/// state is self-consistent, thin and pale where it is not; folds ○, Hopf ◇, branch points
/// □, switching events ▲. Only the branches that are self-consistent somewhere are drawn
/// (all of them when none is); `branches.csv` holds every branch. `preset_value` marks the
/// preset's own value with a grey line.
pub fn bifurcation_svg(
    name: &str,
    spec: &Continuation,
    branches: &[Branch],
    preset_value: Option<f64>,
) -> String {
    const W: f64 = 720.0;
    const H: f64 = 420.0;
    const LEFT: f64 = 70.0;
    const RIGHT: f64 = 190.0;
    const TOP: f64 = 34.0;
    const BOTTOM: f64 = 48.0;
    let (pw, ph) = (W - LEFT - RIGHT, H - TOP - BOTTOM);
    let shown: Vec<&Branch> = if branches.iter().any(Branch::ever_self_consistent) {
        branches
            .iter()
            .filter(|b| b.ever_self_consistent())
            .collect()
    } else {
        branches.iter().collect()
    };
    let y_max = shown
        .iter()
        .flat_map(|b| b.points.iter().map(|p| p.phi[N]))
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max);
    let y_max = if y_max > 0.0 { y_max * 1.08 } else { 1.0 };
    // A little room below 0, so that the trivial branch stands clear of the frame.
    let y_min = -0.03 * y_max;
    let px = |s: f64| LEFT + s.clamp(0.0, 1.0) * pw;
    let py = |v: f64| TOP + ph - ((v - y_min) / (y_max - y_min)).clamp(0.0, 1.0) * ph;
    let mut out = String::new();
    let _ = write!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" viewBox=\"0 0 {W} {H}\" font-family=\"serif\" font-size=\"12\">\n\
         <rect width=\"{W}\" height=\"{H}\" fill=\"white\"/>\n\
         <text x=\"{:.1}\" y=\"20\" text-anchor=\"middle\" font-size=\"13\">{}</text>\n",
        LEFT + pw / 2.0,
        esc(&format!(
            "{name}: steady φ_n against {} (well-mixed limit)",
            spec.key
        ))
    );
    let _ = writeln!(
        out,
        "<rect x=\"{LEFT}\" y=\"{TOP}\" width=\"{pw}\" height=\"{ph}\" fill=\"none\" stroke=\"black\"/>"
    );
    // x ticks.
    let xt: Vec<f64> = match spec.scale {
        Scale::Log if spec.hi / spec.lo >= 10.0 => {
            let (a, b) = (
                spec.lo.log10().ceil() as i32,
                spec.hi.log10().floor() as i32,
            );
            let every = ((b - a) / 8 + 1).max(1);
            (a..=b)
                .filter(|d| (d - a) % every == 0)
                .map(|d| 10f64.powi(d))
                .collect()
        }
        _ => crate::study::report::ticks(spec.lo, spec.hi, 6),
    };
    for v in xt {
        let x = px(spec.coordinate(v));
        let _ = writeln!(
            out,
            "<line x1=\"{x:.1}\" y1=\"{:.1}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"black\"/><text x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            TOP + ph,
            TOP + ph - 5.0,
            TOP + ph + 15.0,
            crate::study::report::fmt_tick(v)
        );
    }
    for v in crate::study::report::ticks(0.0, y_max, 5) {
        let y = py(v);
        let _ = writeln!(
            out,
            "<line x1=\"{LEFT}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"black\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            LEFT + 5.0,
            LEFT - 4.0,
            y + 4.0,
            crate::study::report::fmt_tick(v)
        );
    }
    let scale_word = match spec.scale {
        Scale::Log => " (log scale)",
        Scale::Linear => "",
    };
    let _ = writeln!(
        out,
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>\n\
         <text x=\"16\" y=\"{:.1}\" text-anchor=\"middle\" transform=\"rotate(-90 16 {:.1})\">steady φ_n</text>",
        LEFT + pw / 2.0,
        H - 10.0,
        esc(&format!("{}{scale_word}", spec.key)),
        TOP + ph / 2.0,
        TOP + ph / 2.0
    );
    if let Some(v) = preset_value.filter(|v| (spec.lo..=spec.hi).contains(v)) {
        let x = px(spec.coordinate(v));
        let _ = writeln!(
            out,
            "<line x1=\"{x:.1}\" y1=\"{TOP}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#999\" stroke-dasharray=\"2,3\"/><text x=\"{:.1}\" y=\"{:.1}\" fill=\"#777\" font-size=\"10\">preset</text>",
            TOP + ph,
            x + 3.0,
            TOP + 11.0
        );
    }
    // Curves: runs of segments of equal style.
    let style = |p: &BranchPoint| (p.stability, p.self_consistent);
    for b in &shown {
        let pts = &b.points;
        let mut i = 0;
        while i + 1 < pts.len() {
            // A segment takes the style of its end that is not an event point.
            let seg = |k: usize| {
                if pts[k].event.is_some() && k + 1 < pts.len() {
                    style(&pts[k + 1])
                } else {
                    style(&pts[k])
                }
            };
            let st = seg(i);
            let mut j = i + 1;
            while j + 1 < pts.len() && seg(j) == st {
                j += 1;
            }
            let line: Vec<String> = pts[i..=j]
                .iter()
                .map(|p| format!("{:.1},{:.1}", px(p.s), py(p.phi[N])))
                .collect();
            let dash = match st.0 {
                Stability::Stable => "",
                Stability::Unstable => " stroke-dasharray=\"7,4\"",
                _ => " stroke-dasharray=\"1.5,3\"",
            };
            let (width, opacity) = if st.1 { (2.2, 1.0) } else { (1.0, 0.4) };
            let _ = writeln!(
                out,
                "<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"{width}\" stroke-opacity=\"{opacity}\"{dash} points=\"{}\"/>",
                colour(b.regime),
                line.join(" ")
            );
            i = j;
        }
        for (p, e) in b.events() {
            let (x, y) = (px(p.s), py(p.phi[N]));
            let c = colour(b.regime);
            let mark = match e {
                Event::Fold => format!(
                    "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"4.5\" fill=\"white\" stroke=\"{c}\" stroke-width=\"1.5\"/>"
                ),
                Event::Hopf => format!(
                    "<polygon points=\"{x:.1},{:.1} {:.1},{y:.1} {x:.1},{:.1} {:.1},{y:.1}\" fill=\"white\" stroke=\"{c}\" stroke-width=\"1.5\"/>",
                    y - 5.0,
                    x + 5.0,
                    y + 5.0,
                    x - 5.0
                ),
                Event::Branch => format!(
                    "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"8\" height=\"8\" fill=\"white\" stroke=\"{c}\" stroke-width=\"1.5\"/>",
                    x - 4.0,
                    y - 4.0
                ),
                Event::SwitchAnisotropy | Event::SwitchOxygen => format!(
                    "<polygon points=\"{x:.1},{:.1} {:.1},{:.1} {:.1},{:.1}\" fill=\"{c}\"/>",
                    y - 5.0,
                    x + 4.5,
                    y + 3.5,
                    x - 4.5,
                    y + 3.5
                ),
                _ => String::new(),
            };
            if !mark.is_empty() {
                let _ = writeln!(out, "{mark}");
            }
        }
    }
    // Legend: one row per regime shown, then the line styles and the markers.
    let lx = W - RIGHT + 14.0;
    let cx = lx + 13.0;
    let mut rows: Vec<(String, String)> = Vec::new();
    let mut regimes: Vec<Regime> = Vec::new();
    for b in &shown {
        if !regimes.contains(&b.regime) {
            regimes.push(b.regime);
        }
    }
    let line = |colour: &str, dash: &str, w: f64, o: f64| {
        format!(
            "<line x1=\"{lx}\" y1=\"0\" x2=\"{}\" y2=\"0\" stroke=\"{colour}\" stroke-width=\"{w}\" stroke-opacity=\"{o}\"{dash}/>",
            lx + 26.0
        )
    };
    for r in regimes {
        rows.push((line(colour(r), "", 2.2, 1.0), r.label()));
    }
    rows.push((line("black", "", 2.2, 1.0), "stable".into()));
    rows.push((
        line("black", " stroke-dasharray=\"7,4\"", 2.2, 1.0),
        "unstable".into(),
    ));
    rows.push((line("black", "", 1.0, 0.4), "not self-consistent".into()));
    rows.push((
        format!("<circle cx=\"{cx}\" cy=\"0\" r=\"4.5\" fill=\"white\" stroke=\"black\" stroke-width=\"1.5\"/>"),
        "fold".into(),
    ));
    rows.push((
        format!(
            "<rect x=\"{}\" y=\"-4\" width=\"8\" height=\"8\" fill=\"white\" stroke=\"black\" stroke-width=\"1.5\"/>",
            cx - 4.0
        ),
        "branch point".into(),
    ));
    rows.push((
        format!(
            "<polygon points=\"{cx},-5 {},0 {cx},5 {},0\" fill=\"white\" stroke=\"black\" stroke-width=\"1.5\"/>",
            cx + 5.0,
            cx - 5.0
        ),
        "Hopf".into(),
    ));
    rows.push((
        format!(
            "<polygon points=\"{cx},-5 {},3.5 {},3.5\" fill=\"black\"/>",
            cx + 4.5,
            cx - 4.5
        ),
        "switch: r = r̄, c = c_thr".into(),
    ));
    for (k, (svg, text)) in rows.iter().enumerate() {
        let y = TOP + 8.0 + 17.0 * k as f64;
        let _ = writeln!(
            out,
            "<g transform=\"translate(0 {y:.1})\">{svg}<text x=\"{:.1}\" y=\"4\" font-size=\"11\">{}</text></g>",
            lx + 32.0,
            esc(text)
        );
    }
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn default_system() -> WellMixed {
        WellMixed::new(&Params::default())
    }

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

    #[test]
    fn continuation_finds_the_transcritical_points_in_k_g() {
        let p = Params::default();
        let spec = Continuation {
            key: "cells.k_g".into(),
            lo: 1e-8,
            hi: 1e-4,
            scale: Scale::Log,
        };
        let branches = continue_branches(&p, &spec, &Tracing::default());
        let sys = default_system();
        let k = &sys.cells;
        let m = sys.c_ext / (k.k_sat + sys.c_ext);
        let c0 = laws::consumption_diagonal(k, false, true);
        let c1 = laws::consumption_diagonal(k, true, true);
        let k_iso = c0[N] / m;
        let k_aniso = (c1[N] - k.beta / (k.tau_m * c1[Q])) / m;
        let near = |v: f64, w: f64| (v / w - 1.0).abs() < 1e-6;
        for (regime, k_star) in [(Regime::ALL[0], k_iso), (Regime::ALL[1], k_aniso)] {
            let mine: Vec<&Branch> = branches.iter().filter(|b| b.regime == regime).collect();
            assert_eq!(mine.len(), 2, "{regime:?}: {mine:?}");
            let trivial = mine.iter().find(|b| b.trivial).unwrap();
            let first = &trivial.points[0];
            let last = trivial.points.last().unwrap();
            assert!(near(first.value, 1e-8) && near(last.value, 1e-4));
            let bp: Vec<_> = trivial
                .events()
                .filter(|(_, e)| *e == Event::Branch)
                .collect();
            assert_eq!(bp.len(), 1, "{:?}", trivial.events().collect::<Vec<_>>());
            assert!(near(bp[0].0.value, k_star), "{} vs {k_star}", bp[0].0.value);
            assert_eq!(first.stability, Stability::Stable);
            assert_eq!(last.stability, Stability::Unstable);
            let other = mine.iter().find(|b| !b.trivial).unwrap();
            let ends: Vec<_> = other
                .events()
                .filter(|(_, e)| *e == Event::BoundaryTrivial)
                .collect();
            assert_eq!(ends.len(), 1);
            assert!(
                near(ends[0].0.value, k_star),
                "{} vs {k_star}",
                ends[0].0.value
            );
            assert!(near(other.points.last().unwrap().value, 1e-4));
            assert!(
                other
                    .points
                    .iter()
                    .all(|p| p.event.is_some() || p.stability == Stability::Stable)
            );
            assert!(
                other
                    .events()
                    .all(|(_, e)| e != Event::Fold && e != Event::Hopf)
            );
        }
        let csv = branches_csv(&spec, &branches);
        assert!(csv.starts_with("branch,regime,cells.k_g,phi_n"));
        assert!(csv.contains(",branch\n") && csv.contains("boundary(trivial)"));
        let svg = bifurcation_svg("default", &spec, &branches, Some(1e-5));
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("stroke-dasharray=\"7,4\""));
    }

    #[test]
    fn continuation_marks_the_oxygen_switch() {
        // Continuing in c_ext across c_thr: every branch that spans it marks H_c switching
        // there (the regime is held along a branch, so its self-consistency changes).
        let p = Params::default();
        let spec = Continuation {
            key: "culture.c_ext".into(),
            lo: 1e-6,
            hi: 6.4e-6,
            scale: Scale::Linear,
        };
        let branches = continue_branches(&p, &spec, &Tracing::default());
        let switches: Vec<f64> = branches
            .iter()
            .flat_map(|b| b.events().map(|(p, e)| (p.value, e)))
            .filter(|(_, e)| *e == Event::SwitchOxygen)
            .map(|(v, _)| v)
            .collect();
        assert!(switches.len() >= 4, "{switches:?}");
        for v in switches {
            assert!((v / 1.6e-6 - 1.0).abs() < 1e-6, "{v}");
        }
    }

    /// f_n = k (s − 1/2 − 4 (φ_n − 0.3)²), f_v = k (0.1 − φ_v), f_q = −k φ_q, f_ECM = −k φ_ECM:
    /// a fold at s = 1/2, φ_n = 0.3; the upper branch stable, the lower one unstable and
    /// leaving the admissible set where φ_n = 0 (s = 0.86).
    struct Toy;

    const TOY_K: f64 = 1e-5;

    impl Family for Toy {
        fn rhs(&self, phi: &Vector4<f64>, s: f64) -> Vector4<f64> {
            let d = phi[N] - 0.3;
            Vector4::new(s - 0.5 - 4.0 * d * d, 0.1 - phi[V], -phi[Q], -phi[ECM]) * TOY_K
        }
        fn jacobian(&self, phi: &Vector4<f64>, _s: f64) -> Matrix4<f64> {
            let mut j =
                Matrix4::from_diagonal(&Vector4::new(-8.0 * (phi[N] - 0.3), -1.0, -1.0, -1.0));
            j *= TOY_K;
            j
        }
        fn rate_scale(&self, _s: f64) -> f64 {
            TOY_K
        }
        fn margins(&self, _phi: &Vector4<f64>, _s: f64) -> [f64; 2] {
            [1.0, 1.0]
        }
        fn self_consistent(&self, _phi: &Vector4<f64>, _s: f64) -> bool {
            true
        }
        fn value(&self, s: f64) -> f64 {
            s
        }
    }

    #[test]
    fn continuation_turns_at_a_fold_and_marks_it() {
        let tracer = Tracer {
            family: Toy,
            scale: TOY_K,
            trivial: false,
        };
        let top = 0.3 + (0.5f64 / 4.0).sqrt();
        let seed = Vector5::new(top, 0.1, 0.0, 0.0, 1.0);
        let points = tracer.branch(seed, &Tracing::default());
        let events: Vec<(Event, f64, f64)> = points
            .iter()
            .filter_map(|p| p.event.map(|e| (e, p.s, p.phi[N])))
            .collect();
        // In order of arclength: from the lower branch's end through the fold to the seed.
        assert_eq!(events.len(), 2, "{events:?}");
        assert_eq!(events[0].0, Event::BoundaryFraction(N));
        assert!((events[0].1 - 0.86).abs() < 1e-8, "{events:?}");
        assert_eq!(events[1].0, Event::Fold);
        assert!((events[1].1 - 0.5).abs() < 1e-9 && (events[1].2 - 0.3).abs() < 1e-6);
        assert_eq!(points[0].stability, Stability::Unstable);
        assert_eq!(points.last().unwrap().stability, Stability::Stable);
        assert_eq!(points.last().unwrap().s, 1.0);
        // Every point solves the toy.
        for p in &points {
            assert!(Toy.rhs(&p.phi, p.s).amax() <= 1e-9 * TOY_K, "{p:?}");
        }
    }
}
