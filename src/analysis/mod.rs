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
//! with P and C evaluated by [`crate::model::laws::production_rates`] and [`crate::model::laws::consumption_diagonal`]
//! (the solver's own physics, not a copy). The mechanics is the drained steady state of the
//! poroelastic system: with uniform fields the Darcy flux vanishes, so p = p(0) = 0, and the
//! stress balance T = T_b gives H_A φ_s ε = T_b + G ([`crate::model::laws::growth_stress`] with the growth
//! law's strains). The small-strain solver's ε = ∂u/∂x and the finite-strain solver's
//! E = (J² − 1)/2 with J = [`crate::model::laws::finite_stretch`]`(T_b + G, H_A ψ_s)`, ψ_s = J φ_s, obey the
//! same relation, φ_s ε = (T_b + G)/H_A (the finite stress law is H_A φ_s E), so the isotropy
//! indicator of [`crate::model::laws::isotropy_indicator`] is the same for both kinematics:
//!
//! ```text
//! r = |(T_b + G)/H_A − g_n φ_n|,   with the constant law and T_b = 0:  r = g* (H_B/H_A)(φ_v + φ_q + φ_ECM)
//! ```
//!
//! and H_r = [`crate::model::laws::anisotropy_switch`]`(r, r̄)` with r̄ = [`crate::Params::isotropy_threshold_strain`]
//! (= `mechanics.isotropy_threshold`/μ, as in the solver), H_c = [`crate::model::laws::oxygen_switch`]`(c_ext,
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
//! [`states::steady_states`] runs a damped Newton iteration with the analytic Jacobian
//! ([`WellMixed::jacobian`]) from many starts, keeps the admissible roots (every fraction
//! in [0, 1), Σφ < 1), deduplicated, and always includes the trivial state φ = 0. Stability
//! is linear: the eigenvalues of the Jacobian (nalgebra's real Schur form), [`Stability`].
//! A state is stable when every real part is below −[`states::ZERO_EIGENVALUE_TOL`] times the
//! rate scale [`WellMixed::rate_scale`], unstable when one is above +that, and marginal in
//! between (a zero eigenvalue: the linearisation cannot decide).
//!
//! # Continuation
//!
//! [`continuation::continue_branches`] traces every branch over one parameter with pseudo-arclength
//! continuation (tangent predictor, Newton corrector on the system bordered by the
//! arclength condition), marking folds, stability changes (Hopf when a complex pair
//! crosses), switching events and the end of a branch at the admissible boundary.
//! [`crate::report::steady::branches_csv`] and [`crate::report::steady::bifurcation_svg`]
//! write the result; [`crate::report::steady`] also holds the printed table and `states.csv`.

pub mod continuation;
pub mod states;

pub use states::{
    Analysis, Flow, Regime, RegimeStates, Stability, SteadyState, WellMixed, analyse, integrate,
};
