//! One backward-Euler step by the fixed-point map of MODEL.md §6 (or a BDF2 step written as
//! one, §11), for either kinematics:
//! the small-strain model on the fixed mesh x (§2, §6) or its finite-strain material form
//! on the mesh X (§9). Both share the map's structure, the condensed (u, p) solver and the
//! Scharfetter–Gummel transport; the finite form changes the element coefficients of
//! (u, p) (a Newton linearisation of each element's stretch) and gives the transport a
//! lumped mass that moves with the solid.

use super::error::Cause;
use super::extrapolation::extrapolation_weights;
use super::state::State;
use crate::model::laws::{self, GrowthLaw};
use crate::model::params::{
    Acceleration, InitialIterate, Kinematics, LinearSolver, Oxygen, OxygenScheme, OxygenWallFlux,
    Params, TimeScheme,
};
use crate::numerics::Mesh;
use crate::numerics::anderson::Anderson;
use crate::numerics::poro::{
    BlockSystem, Condensed, PoroCoefficients, PoroLoads, PoroSolver, SparseLu,
};
use crate::numerics::sg::{Boundary, CompleteFlux, ElementFluxes, LumpedMass, Transport};
use nalgebra::Vector4;

/// Anderson mixing starts within a step once the plain map contracts the increment by
/// less than this factor in one iteration (fast steps stay plain: mixing costs more than
/// it saves there).
pub(crate) const ANDERSON_ENGAGE_RATIO: f64 = 0.3;

/// Below this element solid fraction the construct is taken to be empty: K ∝ 1/φ_s and
/// the stiffness H_A φ_s leave the range where the (u, p) system can be solved in double
/// precision.
pub(crate) const SOLID_FRACTION_FLOOR: f64 = 1e-12;

/// How Anderson mixing is run for one attempt at a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Mixing {
    /// Past differences kept.
    pub depth: usize,
    /// The history is dropped when the increment grows by more than this factor in one
    /// iteration.
    pub restart_growth: f64,
}

impl Mixing {
    /// The persistent variant a failed step is retried with before Δt is halved: a deeper
    /// history that survives moderate growth of the increment. It rescues some steps near
    /// the collapse of the permeability (MODEL.md §8) that the cautious default gives up on.
    pub(crate) const PERSISTENT: Mixing = Mixing {
        depth: 12,
        restart_growth: 10.0,
    };

    /// The default: `solver.anderson_depth`, restart as soon as the increment grows.
    pub(crate) fn cautious(depth: usize) -> Self {
        Mixing {
            depth,
            restart_growth: 1.0,
        }
    }
}

/// Where an iterate's switches H_r, H_c come from (MODEL.md §6.4 and §6.5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Switches {
    /// Evaluated from this iterate's r and c (implicit timing, before the freeze).
    Evaluated,
    /// The previous iterate's, after `solver.freeze_after` iterations (implicit timing).
    Frozen,
    /// The step start's, for every iterate (lagged timing).
    Held,
}

/// The outcome of one converged fixed point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Converged {
    /// Iterations it took.
    pub iterations: usize,
    /// Relative increment of the last iteration.
    pub increment: f64,
}

/// A failed attempt at one step: what went wrong and at which node.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// Iterations before it failed.
    pub iterations: usize,
    /// Node where the problem is largest.
    pub node: usize,
    /// Why it failed.
    pub cause: Cause,
}

/// Everything the fixed point needs besides the states, allocated once.
#[derive(Debug)]
pub(crate) struct Stepper {
    mesh: Mesh,
    params: Params,
    growth: GrowthLaw,
    h_a: f64,
    h_b: f64,
    r_bar: f64,
    darcy_flux_at_l: f64,
    wall: Boundary,
    /// `mechanics.kinematics = "finite"` (MODEL.md §9).
    finite: bool,
    // Element quantities (length N).
    phi_e: Vec<Vector4<f64>>,
    g_n_e: Vec<f64>,
    phi_fl_e: Vec<f64>,
    coef: PoroCoefficients,
    darcy_e: Vec<f64>,
    r_e: Vec<f64>,
    // Finite strain only (MODEL.md §9): the stretch J_e of the previous time level and of
    // the new iterate, H_A ψ_s,e, and G_e (the coefficients' growth stress is replaced by
    // the linearisation's).
    stretch_old: Vec<f64>,
    stretch: Vec<f64>,
    solid_stiffness: Vec<f64>,
    growth_e: Vec<f64>,
    mass: LumpedMass,
    // Nodal work arrays (length N + 1).
    v_s: Vec<f64>,
    sigma: Vec<f64>,
    sigma_phi: [Vec<f64>; 4],
    source_phi: [Vec<f64>; 4],
    no_source: Vec<f64>,
    scratch_c: Vec<[f64; 1]>,
    scratch_phi: Vec<[f64; 4]>,
    // Linear systems.
    poro: BlockSystem,
    poro_solver: PoroSolver,
    flux_c: ElementFluxes,
    flux_phi: ElementFluxes,
    /// The complete flux of O₂ (`oxygen.scheme = "complete-flux"`, MODEL.md §6.8).
    complete_c: CompleteFlux,
    /// J(0) and J(L) of the last O₂ solve, g/(cm² s), positive towards +x (MODEL.md §6.8).
    oxygen_end_fluxes: [f64; 2],
    /// The iterate U⁽ᵐ⁾ and the next one U⁽ᵐ⁺¹⁾.
    iterate: State,
    next: State,
    /// Anderson mixing of the map's inputs (c, φ), packed as [c, φ_n, φ_v, φ_q, φ_ECM],
    /// and with finite strain the element stretches J after them (ψ_s = J φ_s couples J
    /// and φ, so mixing one without the other breaks the coupling).
    anderson: Option<Anderson>,
    packed_x: Vec<f64>,
    packed_gx: Vec<f64>,
    packed_out: Vec<f64>,
    weights: Vec<f64>,
    /// The starts of the last accepted substeps, most recent first: Uⁿ⁻¹, Uⁿ⁻², …, at most
    /// `solver.extrapolation_order` of them (for `solver.initial_iterate`).
    history: Vec<State>,
    /// Their lengths, s: `history_dt[j]` = tⁿ⁻ʲ − tⁿ⁻ʲ⁻¹.
    history_dt: Vec<f64>,
    /// How many of `history` are usable: 0 on the first step and after a failed attempt
    /// (a retry starts at Uⁿ), then one more per accepted substep.
    history_len: usize,
    /// `time.scheme = "bdf2"` (MODEL.md §11): the previous time level is kept.
    bdf2: bool,
    /// Uⁿ⁻¹, the start of the last accepted substep (BDF2 only; kept here only without an
    /// extrapolation history, whose newest entry is that state otherwise), and that substep's
    /// length Δtₙ₋₁, s; `previous_valid` is false until a substep is accepted and after
    /// [`Self::restart_scheme`] (the next substep is then backward Euler).
    previous: State,
    previous_dt: f64,
    previous_valid: bool,
    /// The BDF2 step as a backward-Euler one: the state Y* = wₙ Yⁿ + wₙ₋₁ Yⁿ⁻¹ whose
    /// difference quotient (Y − Y*)/(Δt/a₀) is BDF2's derivative (the mass-weighted
    /// contents under finite strain), with Uⁿ's switches (MODEL.md §11).
    derivative_old: State,
    /// Per element, the old Green strain of the viscous rate η ∂E/∂t under finite strain:
    /// Eⁿ (Euler) or wₙ Eⁿ + wₙ₋₁ Eⁿ⁻¹ (BDF2).
    strain_old: Vec<f64>,
    /// Whether the last solved step was BDF2.
    last_bdf2: bool,
}

/// The variable-step BDF2 coefficients of MODEL.md §11 for ω = Δtₙ/Δtₙ₋₁: a₀ = (1 + 2ω)/(1 + ω),
/// a₁ = −(1 + ω), a₂ = ω²/(1 + ω), so that (a₀ yⁿ⁺¹ + a₁ yⁿ + a₂ yⁿ⁻¹)/Δtₙ approximates
/// y′(tⁿ⁺¹) to second order.
pub fn bdf2_coefficients(omega: f64) -> [f64; 3] {
    let w1 = 1.0 + omega;
    [(1.0 + 2.0 * omega) / w1, -w1, omega * omega / w1]
}

/// BDF2 as backward Euler: (a₀ y + a₁ yⁿ + a₂ yⁿ⁻¹)/Δt = (y − y*)/(Δt/a₀) with
/// y* = wₙ yⁿ + wₙ₋₁ yⁿ⁻¹, wₙ = −a₁/a₀ = (1 + ω)²/(1 + 2ω), wₙ₋₁ = −a₂/a₀ = −ω²/(1 + 2ω)
/// (wₙ + wₙ₋₁ = 1). Returns (Δt/a₀, wₙ, wₙ₋₁).
pub fn bdf2_as_euler(dt: f64, omega: f64) -> (f64, f64, f64) {
    let [a0, a1, a2] = bdf2_coefficients(omega);
    (dt / a0, -a1 / a0, -a2 / a0)
}

/// The largest step ratio ω = Δtₙ/Δtₙ₋₁ BDF2 takes (variable-step BDF2 is zero-stable for
/// ω < 1 + √2); the adaptive substeps at most double (ω = 2), so it never binds in practice.
pub const BDF2_MAX_RATIO: f64 = 2.4;

/// max(m, v) as a compare-and-select, which maps onto one `maxpd`: for an accumulator m
/// that is never NaN it equals `m.max(v)` (a NaN v is skipped by both), so the loops below
/// vectorise with results identical to `f64::max`.
#[inline(always)]
fn max_acc(m: f64, v: f64) -> f64 {
    if v > m { v } else { m }
}

/// (‖new − old‖∞, ‖new‖∞), in four independent lanes so the loop vectorises.
fn inf_norms(new: &[f64], old: &[f64]) -> (f64, f64) {
    let mut d = [0.0f64; 4];
    let mut x = [0.0f64; 4];
    let (a4, a_rest) = new.as_chunks::<4>();
    let (b4, b_rest) = old[..new.len()].as_chunks::<4>();
    for (a, b) in a4.iter().zip(b4) {
        for l in 0..4 {
            d[l] = max_acc(d[l], (a[l] - b[l]).abs());
            x[l] = max_acc(x[l], a[l].abs());
        }
    }
    for (a, b) in a_rest.iter().zip(b_rest) {
        d[0] = max_acc(d[0], (a - b).abs());
        x[0] = max_acc(x[0], a.abs());
    }
    (
        d[0].max(d[1]).max(d[2].max(d[3])),
        x[0].max(x[1]).max(x[2].max(x[3])),
    )
}

/// Index of the largest |new − old|.
fn argmax_change(new: &[f64], old: &[f64]) -> usize {
    new.iter()
        .zip(old)
        .map(|(a, b)| (a - b).abs())
        .enumerate()
        .fold(
            (0, -1.0),
            |best, (i, d)| if d > best.1 { (i, d) } else { best },
        )
        .0
}

/// J_e = 1 + (u_{e+1} − u_e)/h per element (MODEL.md §9).
pub fn stretches(u: &[f64], h: f64, out: &mut [f64]) {
    let inv_h = 1.0 / h;
    for (j, w) in out.iter_mut().zip(u.windows(2)) {
        *j = 1.0 + (w[1] - w[0]) * inv_h;
    }
}

/// ‖ΔJ‖∞/‖J‖∞ between two displacements (MODEL.md §9: the convergence norm with ΔJ).
fn stretch_increment(new: &[f64], old: &[f64], h: f64) -> f64 {
    let inv_h = 1.0 / h;
    let ne = new.len() - 1;
    let (new, old) = (&new[..=ne], &old[..=ne]);
    // Four independent lanes, as in `inf_norms`, so that the loop vectorises.
    let (mut d, mut x) = ([0.0f64; 4], [0.0f64; 4]);
    let mut e = 0;
    while e + 4 <= ne {
        for l in 0..4 {
            let i = e + l;
            d[l] = max_acc(
                d[l],
                ((new[i + 1] - old[i + 1]) - (new[i] - old[i])).abs() * inv_h,
            );
            x[l] = max_acc(x[l], (1.0 + (new[i + 1] - new[i]) * inv_h).abs());
        }
        e += 4;
    }
    for i in e..ne {
        d[0] = max_acc(
            d[0],
            ((new[i + 1] - old[i + 1]) - (new[i] - old[i])).abs() * inv_h,
        );
        x[0] = max_acc(x[0], (1.0 + (new[i + 1] - new[i]) * inv_h).abs());
    }
    let (d, x) = (
        d[0].max(d[1]).max(d[2].max(d[3])),
        x[0].max(x[1]).max(x[2].max(x[3])),
    );
    if x > 0.0 { d / x } else { 0.0 }
}

impl Stepper {
    /// Allocates every work array for `params` (assumed valid) on `mesh`.
    pub fn new(params: &Params, mesh: &Mesh, initial: &State) -> Result<Self, Cause> {
        let ne = mesh.elements;
        let nn = mesh.nodes();
        let m = &params.mechanics;
        let finite = m.kinematics == Kinematics::Finite;
        let packed = 5 * nn + if finite { ne } else { 0 };
        let history = match params.solver.initial_iterate {
            InitialIterate::Previous => 0,
            InitialIterate::Extrapolated => params.solver.extrapolation_order,
        };
        let poro_solver = match params.solver.linear {
            LinearSolver::Condensed => PoroSolver::Condensed(Condensed::new(ne)),
            LinearSolver::SparseLu => {
                PoroSolver::SparseLu(Box::new(SparseLu::new(ne).map_err(|e| {
                    Cause::Singular {
                        detail: e.to_string(),
                    }
                })?))
            }
        };
        Ok(Self {
            mesh: mesh.clone(),
            // The constants, not the protocol (the simulation applies its steps).
            params: params.without_protocol(),
            growth: GrowthLaw::from_mechanics(m),
            h_a: laws::oedometric_modulus(m),
            h_b: laws::growth_modulus(m),
            r_bar: params.isotropy_threshold_strain(),
            darcy_flux_at_l: params.darcy_flux_at_interface(),
            wall: match params.oxygen.wall_flux {
                OxygenWallFlux::Advective => Boundary::Advective,
                OxygenWallFlux::Closed => Boundary::Closed,
            },
            finite,
            phi_e: vec![Vector4::zeros(); ne],
            g_n_e: vec![0.0; ne],
            phi_fl_e: vec![0.0; ne],
            coef: PoroCoefficients::zeros(ne),
            darcy_e: vec![0.0; ne],
            r_e: vec![0.0; ne],
            stretch_old: vec![1.0; ne],
            stretch: vec![1.0; ne],
            solid_stiffness: vec![0.0; ne],
            growth_e: vec![0.0; ne],
            mass: LumpedMass::zeros(nn),
            v_s: vec![0.0; nn],
            sigma: vec![0.0; nn],
            sigma_phi: std::array::from_fn(|_| vec![0.0; nn]),
            source_phi: std::array::from_fn(|_| vec![0.0; nn]),
            no_source: vec![0.0; nn],
            scratch_c: vec![[0.0]; nn],
            scratch_phi: vec![[0.0; 4]; nn],
            poro: BlockSystem::zeros(ne),
            poro_solver,
            flux_c: ElementFluxes::zeros(ne),
            flux_phi: ElementFluxes::zeros(ne),
            complete_c: CompleteFlux::zeros(ne),
            oxygen_end_fluxes: [0.0; 2],
            iterate: initial.clone(),
            next: initial.clone(),
            anderson: match params.solver.acceleration {
                Acceleration::None => None,
                Acceleration::Anderson => Some(Anderson::new(params.solver.anderson_depth, packed)),
            },
            packed_x: vec![0.0; packed],
            packed_gx: vec![0.0; packed],
            packed_out: vec![0.0; packed],
            weights: vec![0.0; packed],
            history: vec![initial.clone(); history],
            history_dt: vec![0.0; history],
            history_len: 0,
            bdf2: params.time.scheme == TimeScheme::Bdf2,
            previous: State::default(),
            previous_dt: 0.0,
            previous_valid: false,
            derivative_old: State::default(),
            strain_old: vec![0.0; ne],
            last_bdf2: false,
        })
    }

    /// Runs with `params` from the next substep on, keeping every work array (a protocol
    /// step, [`crate::model::protocol`]: `params` differs from the current ones only in
    /// keys that may change during a run, none of which sizes anything here). The next
    /// substep starts from the state it is given, not from an extrapolation across the
    /// change (the history is forgotten, as after a failed attempt).
    pub(crate) fn set_params(&mut self, params: &Params) {
        let m = &params.mechanics;
        self.growth = GrowthLaw::from_mechanics(m);
        self.h_a = laws::oedometric_modulus(m);
        self.h_b = laws::growth_modulus(m);
        self.r_bar = params.isotropy_threshold_strain();
        self.darcy_flux_at_l = params.darcy_flux_at_interface();
        self.wall = match params.oxygen.wall_flux {
            OxygenWallFlux::Advective => Boundary::Advective,
            OxygenWallFlux::Closed => Boundary::Closed,
        };
        // The constants, not the protocol: a run of many steps sets them at each.
        self.params = params.without_protocol();
        self.history_len = 0;
    }

    /// Forgets the previous time level: the next substep is backward Euler, and BDF2
    /// resumes after it (MODEL.md §11: after a halved substep, at a protocol step that
    /// changes Δt, at the shortened last step).
    pub(crate) fn restart_scheme(&mut self) {
        self.previous_valid = false;
    }

    /// True when the next substep of `dt` s would be BDF2: `time.scheme = "bdf2"`, a
    /// previous level kept, and ω = Δt/Δtₙ₋₁ at most [`BDF2_MAX_RATIO`].
    pub(crate) fn next_is_bdf2(&self, dt: f64) -> bool {
        self.bdf2
            && self.previous_valid
            && self.previous_dt > 0.0
            && dt <= BDF2_MAX_RATIO * self.previous_dt
    }

    /// Whether the last [`Self::solve_step`] was a BDF2 step (false: backward Euler).
    pub(crate) fn last_was_bdf2(&self) -> bool {
        self.last_bdf2
    }

    /// For a BDF2 substep of `dt` s from `old` = Uⁿ: writes Y* into `derivative_old`, and
    /// under finite strain with viscosity E* into `strain_old`; returns Δt/a₀, or `None`
    /// when the step must be backward Euler (no previous level, or under finite strain a
    /// combined stretch J* = wₙ Jⁿ + wₙ₋₁ Jⁿ⁻¹ that is not positive). Small strain: every
    /// derivative is of a linear function of u, c, φ, so Y* = wₙ Yⁿ + wₙ₋₁ Yⁿ⁻¹. Finite
    /// strain: the contents M_i(J) c_i and M_i(J) φ_i are what is differentiated, and
    /// M_i(J*) = wₙ M_i(Jⁿ) + wₙ₋₁ M_i(Jⁿ⁻¹) (M is linear in J), so c*_i and φ*_i are the
    /// combined contents over M_i(J*).
    fn prepare_bdf2(&mut self, old: &State, dt: f64) -> Option<f64> {
        if !self.next_is_bdf2(dt) {
            return None;
        }
        let (dt_eff, wn, wp) = bdf2_as_euler(dt, dt / self.previous_dt);
        // Uⁿ⁻¹: the newest entry of the extrapolation's history when there is one (it holds
        // the start of the last accepted substep whether or not the extrapolation may use
        // it: a failure or a protocol step only stops it from using it), else our own copy.
        let prev = self.history.first().unwrap_or(&self.previous);
        let d = &mut self.derivative_old;
        // Only what the map reads of its old state: u, c, φ (combined below) and the
        // switches (Uⁿ's); p and r of the old state enter no derivative.
        d.anisotropic.clone_from(&old.anisotropic);
        d.oxygenated.clone_from(&old.oxygenated);
        let combine = |out: &mut Vec<f64>, now: &[f64], before: &[f64]| {
            out.resize(now.len(), 0.0);
            for ((o, &a), &b) in out.iter_mut().zip(now).zip(before) {
                *o = wn * a + wp * b;
            }
        };
        combine(&mut d.u, &old.u, &prev.u);
        let ne = self.mesh.elements;
        let inv_h = 1.0 / self.mesh.h;
        if !self.finite {
            combine(&mut d.c, &old.c, &prev.c);
            for k in 0..4 {
                combine(&mut d.phi[k], &old.phi[k], &prev.phi[k]);
            }
            return Some(dt_eff);
        }
        // Node masses up to the factor h/2: Σ_{e ∋ i} J_e.
        let stretch = |u: &[f64], e: usize| 1.0 + (u[e + 1] - u[e]) * inv_h;
        let node_mass = |u: &[f64], i: usize| match i {
            0 => stretch(u, 0),
            i if i == ne => stretch(u, ne - 1),
            i => stretch(u, i - 1) + stretch(u, i),
        };
        for e in 0..ne {
            if stretch(&d.u, e) <= 0.0 {
                return None;
            }
        }
        d.c.resize(ne + 1, 0.0);
        for k in 0..4 {
            d.phi[k].resize(ne + 1, 0.0);
        }
        for i in 0..=ne {
            let (mn, mp) = (wn * node_mass(&old.u, i), wp * node_mass(&prev.u, i));
            // One division per node: the weights of Yⁿ and Yⁿ⁻¹ in the combined contents.
            let inv_m = 1.0 / (mn + mp);
            let (an, ap) = (mn * inv_m, mp * inv_m);
            d.c[i] = an * old.c[i] + ap * prev.c[i];
            for k in 0..4 {
                d.phi[k][i] = an * old.phi[k][i] + ap * prev.phi[k][i];
            }
        }
        if self.params.mechanics.viscosity > 0.0 {
            for e in 0..ne {
                self.strain_old[e] = wn * laws::green_strain(stretch(&old.u, e))
                    + wp * laws::green_strain(stretch(&prev.u, e));
            }
        }
        Some(dt_eff)
    }

    /// Residual weights 1/‖cⁿ‖∞ on c and 1/‖φⁿ‖∞ on φ: the scales of the convergence norm.
    fn set_weights(&mut self, old: &State) {
        let nn = self.mesh.nodes();
        let inf = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let wc = 1.0 / inf(&old.c).max(f64::MIN_POSITIVE);
        let wp = 1.0
            / old
                .phi
                .iter()
                .map(|v| inf(v))
                .fold(0.0, f64::max)
                .max(f64::MIN_POSITIVE);
        self.weights[..nn].fill(wc);
        self.weights[nn..5 * nn].fill(wp);
        if self.finite {
            let ne = self.mesh.elements;
            let wj = 1.0 / self.stretch_old[..ne].iter().fold(0.0f64, |m, &j| m.max(j));
            self.weights[5 * nn..].fill(wj);
        }
    }

    /// Replaces the inputs (c, φ) of `next` = G(`iterate`) by the Anderson-mixed iterate,
    /// each component kept within [g/2, 2g] of its plain image g = G(x)_i > 0 (and g itself
    /// where g ≤ 0, which the admissibility check then rejects): c and φ stay
    /// positive and no element's solid fraction collapses (which would send K(φ_fl) to ∞).
    /// Near convergence the corrections are small and the bounds inactive.
    fn accelerate(&mut self) {
        let Some(aa) = self.anderson.as_mut() else {
            return;
        };
        let nn = self.mesh.nodes();
        let (finite, h) = (self.finite, self.mesh.h);
        let pack = |st: &State, out: &mut [f64]| {
            out[..nn].copy_from_slice(&st.c);
            for k in 0..4 {
                out[(k + 1) * nn..(k + 2) * nn].copy_from_slice(&st.phi[k]);
            }
            if finite {
                stretches(&st.u, h, &mut out[5 * nn..]);
            }
        };
        pack(&self.iterate, &mut self.packed_x);
        pack(&self.next, &mut self.packed_gx);
        aa.mix(
            &self.packed_x,
            &self.packed_gx,
            &self.weights,
            &mut self.packed_out,
        );
        let out = &self.packed_out;
        let bounded = |mixed: f64, plain: f64| {
            if plain > 0.0 {
                mixed.clamp(0.5 * plain, 2.0 * plain)
            } else {
                plain
            }
        };
        for i in 0..nn {
            self.next.c[i] = bounded(out[i], self.next.c[i]);
        }
        for k in 0..4 {
            for i in 0..nn {
                self.next.phi[k][i] = bounded(out[(k + 1) * nn + i], self.next.phi[k][i]);
            }
        }
        if finite {
            // The mixed stretches, each within [J/2, 2J] of the plain one (so J > 0), and
            // the displacement they integrate to.
            let (plain, mixed) = (&self.packed_gx[5 * nn..], &out[5 * nn..]);
            let u = &mut self.next.u;
            u[0] = 0.0;
            for (e, (&m, &g)) in mixed.iter().zip(plain).enumerate() {
                u[e + 1] = u[e] + h * (bounded(m, g) - 1.0);
            }
        }
    }

    /// The largest O₂ cell Péclet number |v_e| h / D_e of the last O₂ solve (in X with D/J
    /// under finite strain). Above ~1 the exponentially fitted flux of MODEL.md §6.2 tends to
    /// the upwind one, and c converges at first order in h until refinement brings it below.
    pub fn oxygen_cell_peclet(&self) -> f64 {
        self.flux_c.largest_peclet()
    }

    /// The O₂ fluxes J(0) at the wall and J(L) at the supply of the last O₂ solve,
    /// g/(cm² s), positive towards +x, each from its end node's balance
    /// (`Transport::end_fluxes`, MODEL.md §6.8); under finite strain per unit reference area.
    pub fn oxygen_end_fluxes(&self) -> [f64; 2] {
        self.oxygen_end_fluxes
    }

    /// Runs the fixed point of MODEL.md §6 for one step of `dt` seconds from `old`, with
    /// Anderson mixing (if enabled) run as `mixing_mode` says. With `hold_switches` (the
    /// lagged timing of MODEL.md §6.5) every iterate uses the switches of `old` (its
    /// `anisotropic` and `oxygenated`, which the caller sets to those of the step's start);
    /// otherwise they are evaluated at every iterate and frozen after
    /// `solver.freeze_after` iterations (§6.4). Either way the result's switches are
    /// the ones its last iterate used.
    /// With `time.scheme = "bdf2"` and a previous level kept, the step is BDF2 (MODEL.md
    /// §11): the map runs as backward Euler of Δt/a₀ from Y* (see `prepare_bdf2`), while
    /// the start, the weights of the norm and the held switches are Uⁿ's as with Euler.
    /// On success [`Self::accept`] takes the new state.
    pub(crate) fn solve_step(
        &mut self,
        old: &State,
        dt: f64,
        mixing_mode: Mixing,
        hold_switches: bool,
    ) -> Result<Converged, Failure> {
        self.start_iterate(old, dt);
        let bdf2 = self.prepare_bdf2(old, dt);
        self.last_bdf2 = bdf2.is_some();
        match bdf2 {
            None => {
                if self.finite && self.params.mechanics.viscosity > 0.0 {
                    let inv_h = 1.0 / self.mesh.h;
                    for (e, w) in old.u.windows(2).enumerate() {
                        self.strain_old[e] = laws::green_strain(1.0 + (w[1] - w[0]) * inv_h);
                    }
                }
                self.fixed_point(old, old, dt, dt, mixing_mode, hold_switches)
            }
            Some(dt_eff) => {
                let derivative_old = std::mem::take(&mut self.derivative_old);
                let result =
                    self.fixed_point(old, &derivative_old, dt, dt_eff, mixing_mode, hold_switches);
                self.derivative_old = derivative_old;
                result
            }
        }
    }

    /// The fixed point of [`Self::solve_step`]: started from `old` (Uⁿ), with every time
    /// derivative (y − yᵒ)/`dt_eff` taken from `derivative_old` (Uⁿ and Δt for Euler), whose
    /// switches are Uⁿ's.
    fn fixed_point(
        &mut self,
        old: &State,
        derivative_old: &State,
        dt: f64,
        dt_eff: f64,
        mixing_mode: Mixing,
        hold_switches: bool,
    ) -> Result<Converged, Failure> {
        if self.finite {
            stretches(&derivative_old.u, self.mesh.h, &mut self.stretch_old);
        }
        if let Some(aa) = self.anderson.as_mut() {
            aa.reset();
            aa.set_depth(mixing_mode.depth);
        }
        let mut mixing = false;
        let s = self.params.solver.clone();
        let mut last = f64::INFINITY;
        let mut worst_node = 0;
        for m in 0..s.max_iter {
            let switches = if hold_switches {
                Switches::Held
            } else if m >= s.freeze_after {
                Switches::Frozen
            } else {
                Switches::Evaluated
            };
            if let Err((node, cause)) = self.iterate_once(derivative_old, dt_eff, switches) {
                self.history_len = 0;
                return Err(Failure {
                    iterations: m + 1,
                    node,
                    cause,
                });
            }
            let inc = self.increment();
            if m + 1 == s.max_iter {
                worst_node = self.increment_node();
            }
            if !mixing && self.anderson.is_some() && inc > ANDERSON_ENGAGE_RATIO * last {
                mixing = true;
                self.set_weights(old);
            }
            let grew = inc > mixing_mode.restart_growth * last;
            last = inc;
            if mixing && inc >= s.tol {
                if grew {
                    // Safeguard: the mixed iterate made things worse; restart from the
                    // plain image with a fresh history.
                    if let Some(aa) = self.anderson.as_mut() {
                        aa.reset();
                    }
                } else {
                    self.accelerate();
                }
            }
            std::mem::swap(&mut self.iterate, &mut self.next);
            if inc < s.tol {
                if let Err((node, cause)) = self.check_admissible() {
                    self.history_len = 0;
                    return Err(Failure {
                        iterations: m + 1,
                        node,
                        cause,
                    });
                }
                return Ok(Converged {
                    iterations: m + 1,
                    increment: inc,
                });
            }
        }
        self.history_len = 0;
        Err(Failure {
            iterations: s.max_iter,
            node: worst_node,
            cause: Cause::NotConverged {
                iterations: s.max_iter,
                increment: last,
                dt_s: dt,
            },
        })
    }

    /// Accepts the step of `dt` s from `start` that [`Self::solve_step`] has just solved:
    /// `start` becomes its result, and the old `start` is kept as Uⁿ⁻¹ for the next
    /// start, the older ones moved down. Storage is exchanged, not copied.
    pub(crate) fn accept(&mut self, start: &mut State, dt: f64) {
        if self.bdf2 {
            // With an extrapolation history, `history[0]` becomes this start below.
            if self.history.is_empty() {
                self.previous.clone_from(start);
            }
            self.previous_dt = dt;
            self.previous_valid = true;
        }
        let kept = self.history.len();
        if kept > 0 {
            self.history.rotate_right(1);
            self.history_dt.rotate_right(1);
            std::mem::swap(&mut self.history[0], start);
            self.history_dt[0] = dt;
            self.history_len = (self.history_len + 1).min(kept);
        }
        // `iterate` takes the storage of the dropped history entry (or of the old start):
        // the next `start_iterate` overwrites all of it.
        std::mem::swap(start, &mut self.iterate);
    }

    /// U⁽⁰⁾ into `iterate` (`solver.initial_iterate`): Uⁿ = `old`, or with
    /// [`InitialIterate::Extrapolated`] the polynomial through Uⁿ and the k last accepted
    /// substep starts Uⁿ⁻¹ … Uⁿ⁻ᵏ (of which `old` is the result: [`crate::Simulation::step`]
    /// calls in that order, and a failure forgets them), evaluated at tⁿ + Δt:
    /// U⁽⁰⁾ = Σⱼ ℓⱼ(tⁿ + Δt) Uⁿ⁻ʲ with the Lagrange weights ℓⱼ of the (uneven) times, on u,
    /// p, c and φ; k = `solver.extrapolation_order`, or fewer while fewer substeps have been
    /// accepted. k = 1 is Uⁿ + θ (Uⁿ − Uⁿ⁻¹), θ = Δt/Δtⁿ⁻¹. c and φ are kept within
    /// [½, 2] of Uⁿ (so they stay positive, and 0 where Uⁿ is 0). The switches are Uⁿ's.
    fn start_iterate(&mut self, old: &State, dt: f64) {
        let k = self.history_len;
        if k == 0 {
            self.iterate.clone_from(old);
            return;
        }
        // u, p, c and φ are all written below; the rest is Uⁿ's.
        let it = &mut self.iterate;
        it.r.clone_from(&old.r);
        it.anisotropic.clone_from(&old.anisotropic);
        it.oxygenated.clone_from(&old.oxygenated);
        let weights = extrapolation_weights(dt, &self.history_dt[..k]);
        let history = &self.history[..k];
        // One pass per field over Uⁿ and its k predecessors, in a fixed order (so the same
        // bits whatever the field), then the bounds.
        let combine =
            |out: &mut Vec<f64>, now: &[f64], field: fn(&State) -> &[f64], bounded: bool| {
                let n = now.len();
                out.resize(n, 0.0);
                let out = &mut out[..n];
                let past: [&[f64]; 3] = std::array::from_fn(|j| match history.get(j) {
                    Some(state) => &field(state)[..n],
                    None => now,
                });
                let [w0, w1, w2, w3] = weights;
                let [b1, b2, b3] = past;
                let extrapolated = |i: usize| w0 * now[i] + w1 * b1[i] + w2 * b2[i] + w3 * b3[i];
                if bounded {
                    for i in 0..n {
                        let (x, lo, hi) = (extrapolated(i), 0.5 * now[i], 2.0 * now[i]);
                        out[i] = if x < lo {
                            lo
                        } else if x > hi {
                            hi
                        } else {
                            x
                        };
                    }
                } else {
                    for i in 0..n {
                        out[i] = extrapolated(i);
                    }
                }
            };
        let it = &mut self.iterate;
        combine(&mut it.u, &old.u, |s| &s.u, false);
        combine(&mut it.p, &old.p, |s| &s.p, false);
        combine(&mut it.c, &old.c, |s| &s.c, true);
        combine(&mut it.phi[0], &old.phi[0], |s| &s.phi[0], true);
        combine(&mut it.phi[1], &old.phi[1], |s| &s.phi[1], true);
        combine(&mut it.phi[2], &old.phi[2], |s| &s.phi[2], true);
        combine(&mut it.phi[3], &old.phi[3], |s| &s.phi[3], true);
    }

    /// max(‖Δc‖∞/‖c‖∞, ‖Δφ‖∞/‖φ‖∞, ‖Δu‖∞/‖u‖∞) between `next` and `iterate`, skipping a
    /// zero norm (MODEL.md §6 step 4); φ is the one vector of all four species.
    fn increment(&self) -> f64 {
        let (new, old) = (&self.next, &self.iterate);
        let mut phi = (0.0f64, 0.0f64);
        for k in 0..4 {
            let (d, x) = inf_norms(&new.phi[k], &old.phi[k]);
            phi = (phi.0.max(d), phi.1.max(x));
        }
        let parts = [inf_norms(&new.c, &old.c), inf_norms(&new.u, &old.u), phi];
        let inc = parts
            .iter()
            .filter(|(_, x)| *x > 0.0)
            .map(|(d, x)| d / x)
            .fold(0.0, f64::max);
        if self.finite {
            inc.max(stretch_increment(&new.u, &old.u, self.mesh.h))
        } else {
            inc
        }
    }

    /// The node where the relative increment of [`Self::increment`] is largest.
    fn increment_node(&self) -> usize {
        let (new, old) = (&self.next, &self.iterate);
        let rel = |a: &[f64], b: &[f64]| {
            let (d, x) = inf_norms(a, b);
            if x > 0.0 { d / x } else { 0.0 }
        };
        let mut best = (rel(&new.c, &old.c), argmax_change(&new.c, &old.c));
        let ru = rel(&new.u, &old.u);
        if ru > best.0 {
            best = (ru, argmax_change(&new.u, &old.u));
        }
        let phi_scale = (0..4)
            .map(|k| inf_norms(&new.phi[k], &old.phi[k]).1)
            .fold(0.0, f64::max);
        for k in 0..4 {
            let (d, _) = inf_norms(&new.phi[k], &old.phi[k]);
            let rk = if phi_scale > 0.0 { d / phi_scale } else { 0.0 };
            if rk > best.0 {
                best = (rk, argmax_change(&new.phi[k], &old.phi[k]));
            }
        }
        best.1
    }

    /// c ≥ 0, φ ≥ 0, φ_fl > 0, everything finite.
    fn check_admissible(&self) -> Result<(), (usize, Cause)> {
        let st = &self.iterate;
        let fields: [(&'static str, &[f64]); 7] = [
            ("u", &st.u),
            ("p", &st.p),
            ("c", &st.c),
            ("phi_n", &st.phi[0]),
            ("phi_v", &st.phi[1]),
            ("phi_q", &st.phi[2]),
            ("phi_ecm", &st.phi[3]),
        ];
        for (name, v) in fields {
            let signed = name == "u" || name == "p";
            // One branch-free scan (it vectorises) first; the exact search only on failure.
            // (0 ≤ x < ∞ is false for a NaN as for a negative or infinite x.)
            let fine = if signed {
                v.iter().fold(true, |ok, x| ok & (x.abs() < f64::INFINITY))
            } else {
                v.iter()
                    .fold(true, |ok, x| ok & (0.0..f64::INFINITY).contains(x))
            };
            if fine {
                continue;
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err((i, Cause::NonFinite { field: name }));
            }
            if let Some(i) = v.iter().position(|&x| x < 0.0).filter(|_| !signed) {
                return Err((
                    i,
                    Cause::Negative {
                        field: name,
                        value: v[i],
                    },
                ));
            }
        }
        // φ_fl > 0 everywhere, by a branch-free scan first (the exact search on failure).
        let nn = self.mesh.nodes();
        let [p0, p1, p2, p3] = st.phi.each_ref().map(|v| &v[..nn]);
        let open = (0..nn).fold(true, |ok, i| {
            ok & (1.0 - laws::solid_fraction(&Vector4::new(p0[i], p1[i], p2[i], p3[i])) > 0.0)
        });
        if !open {
            for i in 0..nn {
                let f = st.fluid_fraction(i);
                if f <= 0.0 {
                    return Err((i, Cause::PoresClosed { phi_fl: f }));
                }
            }
        }
        Ok(())
    }

    /// One application of the fixed-point map: `iterate` (U⁽ᵐ⁾) → `next` (U⁽ᵐ⁺¹⁾).
    fn iterate_once(
        &mut self,
        old: &State,
        dt: f64,
        switches: Switches,
    ) -> Result<(), (usize, Cause)> {
        let mut nx = std::mem::take(&mut self.next);
        let result = self.mechanics(old, dt, switches, &mut nx);
        if result.is_ok() {
            self.oxygen(old, dt, switches, &mut nx);
            self.populations(old, dt, &mut nx);
        }
        self.next = nx;
        result
    }

    /// Step 1: (u, p) from φ⁽ᵐ⁾, then r and H_r (as `switches` says).
    #[inline(never)]
    fn mechanics(
        &mut self,
        old: &State,
        dt: f64,
        switches: Switches,
        nx: &mut State,
    ) -> Result<(), (usize, Cause)> {
        let mesh = &self.mesh;
        let ne = mesh.elements;
        let nn = mesh.nodes();
        let h = mesh.h;
        let it = &self.iterate;
        let prm = &self.params;
        // (u, p) with element means of φ⁽ᵐ⁾.
        let [p0, p1, p2, p3] = it.phi.each_ref().map(|v| &v[..nn]);
        let phi_e = &mut self.phi_e[..ne];
        let phi_fl_e = &mut self.phi_fl_e[..ne];
        let g_n_e = &mut self.g_n_e[..ne];
        let stiffness = &mut self.coef.stiffness[..ne];
        let permeability = &mut self.coef.permeability[..ne];
        let growth_stress = &mut self.coef.growth_stress[..ne];
        // Branch-free, so that it vectorises; an inadmissible element is searched for
        // only when one exists.
        let mut admissible = true;
        for e in 0..ne {
            let phi = Vector4::new(
                0.5 * (p0[e] + p0[e + 1]),
                0.5 * (p1[e] + p1[e + 1]),
                0.5 * (p2[e] + p2[e + 1]),
                0.5 * (p3[e] + p3[e + 1]),
            );
            phi_e[e] = phi;
            let phi_s = laws::solid_fraction(&phi);
            let phi_fl = 1.0 - phi_s;
            admissible &= phi_fl > 0.0 && phi_s >= SOLID_FRACTION_FLOOR;
            phi_fl_e[e] = phi_fl;
            stiffness[e] = self.h_a * phi_s;
            permeability[e] = laws::permeability(prm.mechanics.k_ref, phi_fl);
            let g = self.growth.strains(&phi);
            g_n_e[e] = g[laws::N];
            growth_stress[e] = laws::growth_stress(self.h_a, self.h_b, &phi, &g);
        }
        if !admissible {
            // The same tests on the same stored values, one element at a time (φ_s is
            // NaN exactly when φ_fl = 1 − φ_s is).
            for (e, (phi, &phi_fl)) in phi_e.iter().zip(&*phi_fl_e).enumerate() {
                let phi_s = laws::solid_fraction(phi);
                if phi_fl.is_nan() {
                    return Err((e, Cause::NonFinite { field: "phi_fl" }));
                }
                if phi_fl <= 0.0 {
                    return Err((e, Cause::IterateLeftPores { phi_fl }));
                }
                if phi_s < SOLID_FRACTION_FLOOR {
                    return Err((e, Cause::SolidVanished));
                }
            }
        }
        // Kelvin–Voigt (`mechanics.viscosity`): b = η/Δt, backward Euler on the strain rate
        // (with BDF2, Δt/a₀ and the combined old strain: MODEL.md §11).
        let viscous = prm.mechanics.viscosity / dt;
        if self.finite {
            self.linearise_finite_stretch(viscous);
        } else if viscous > 0.0 {
            self.add_viscous_stress(old, viscous);
        }
        let (mesh, prm) = (&self.mesh, &self.params);
        let loads = PoroLoads {
            dt,
            traction: prm.culture.traction,
            darcy_flux_at_l: self.darcy_flux_at_l,
            u_old: &old.u,
        };
        let poro = &mut self.poro;
        let (coef, u, p) = (&self.coef, &mut nx.u, &mut nx.p);
        if self.finite {
            self.poro_solver
                .solve_pressure(poro, mesh, coef, &loads, u, p)
        } else {
            self.poro_solver.solve(poro, mesh, coef, &loads, u, p)
        }
        .map_err(|e| {
            (
                e.node.unwrap_or(0),
                Cause::Singular {
                    detail: e.to_string(),
                },
            )
        })?;
        if self.finite {
            self.finite_displacement(nx, viscous);
        }
        let it = &self.iterate;
        let inv_h = 1.0 / h;
        let (u, p) = (&nx.u[..nn], &nx.p[..nn]);
        let (perm, phi_fl_e, g_n_e, phi_e) = (
            &self.coef.permeability[..ne],
            &self.phi_fl_e[..ne],
            &self.g_n_e[..ne],
            &self.phi_e[..ne],
        );
        let (darcy_e, r_e) = (&mut self.darcy_e[..ne], &mut self.r_e[..ne]);
        let stretch = &self.stretch[..ne];
        for e in 0..ne {
            // Small strain: ∂u/∂x; finite strain: E = (J² − 1)/2 (MODEL.md §9).
            let strain = if self.finite {
                laws::green_strain(stretch[e])
            } else {
                (u[e + 1] - u[e]) * inv_h
            };
            darcy_e[e] = -perm[e] * (p[e + 1] - p[e]) * inv_h;
            let phi_s = 1.0 - phi_fl_e[e];
            r_e[e] = laws::isotropy_indicator(phi_s, strain, g_n_e[e], phi_e[e][laws::N]);
        }
        let r = &mut nx.r[..nn];
        r[0] = r_e[0];
        r[ne] = r_e[ne - 1];
        for i in 1..ne {
            r[i] = 0.5 * (r_e[i - 1] + r_e[i]);
        }
        let aniso = &mut nx.anisotropic[..nn];
        match switches {
            Switches::Held => aniso.copy_from_slice(&old.anisotropic[..nn]),
            Switches::Frozen => aniso.copy_from_slice(&it.anisotropic[..nn]),
            Switches::Evaluated => {
                for (a, &ri) in aniso.iter_mut().zip(&*r) {
                    *a = laws::anisotropy_switch(ri, self.r_bar);
                }
            }
        }

        Ok(())
    }

    /// Small strain with `mechanics.viscosity` η: the element stress H_A φ_s ε + η (ε − εⁿ)/Δt
    /// is the elastic law with stiffness H_A φ_s + b and growth stress G + b εⁿ, b = η/Δt
    /// (`viscous`), ε = ∂u/∂x. Only the element coefficients change, so either (u, p)
    /// solver applies unchanged.
    fn add_viscous_stress(&mut self, old: &State, viscous: f64) {
        let ne = self.mesh.elements;
        let inv_h = 1.0 / self.mesh.h;
        let u_old = &old.u[..=ne];
        let coef = &mut self.coef;
        let (stiffness, growth) = (&mut coef.stiffness[..ne], &mut coef.growth_stress[..ne]);
        for e in 0..ne {
            stiffness[e] += viscous;
            growth[e] += viscous * (u_old[e + 1] - u_old[e]) * inv_h;
        }
    }

    /// Finite strain (MODEL.md §9): turns the small-strain element coefficients (from the
    /// element means of φ⁽ᵐ⁾) into those of the Newton-linearised volume balance, so that
    /// either (u, p) solver applies unchanged. With J_e⁽ᵐ⁾ the iterate's stretch,
    /// a_e = H_A ψ_s,e = H_A φ_s,e J_e⁽ᵐ⁾, the stretch J_e(p̄) of [`laws::finite_stretch`] is
    /// linearised about the iterate's p̄*: J_e ≈ J* + m_e (p̄ − p̄*), m_e its compliance.
    /// That is the small-strain element law with stiffness 1/m_e and growth stress
    /// (J* − 1)/m_e − p̄* − T_b; the permeability becomes K_e/J_e⁽ᵐ⁾. With viscosity,
    /// b = η/Δt = `viscous` > 0, the stretch is [`laws::viscous_stretch`] with the old
    /// strain's share b Eⁿ added to the load.
    fn linearise_finite_stretch(&mut self, viscous: f64) {
        let ne = self.mesh.elements;
        let strain_old = &self.strain_old[..ne];
        let inv_h = 1.0 / self.mesh.h;
        let traction = self.params.culture.traction;
        let (u, p) = (&self.iterate.u[..=ne], &self.iterate.p[..=ne]);
        let coef = &mut self.coef;
        let (stiffness, permeability, growth) = (
            &mut coef.stiffness[..ne],
            &mut coef.permeability[..ne],
            &mut coef.growth_stress[..ne],
        );
        let (solid, growth_e) = (&mut self.solid_stiffness[..ne], &mut self.growth_e[..ne]);
        if viscous == 0.0 {
            // The elastic solid, branch-free so that it vectorises: the same laws with
            // b = 0 (`viscous_stretch` is `finite_stretch` then).
            for e in 0..ne {
                let j_it = 1.0 + (u[e + 1] - u[e]) * inv_h;
                let a = stiffness[e] * j_it;
                let p_bar = 0.5 * (p[e] + p[e + 1]);
                let g = growth[e];
                let (j, inv_m) = laws::finite_stretch_and_stiffness(traction + p_bar + g, a);
                (solid[e], growth_e[e]) = (a, g);
                stiffness[e] = inv_m;
                growth[e] = (j - 1.0) * inv_m - p_bar - traction;
                permeability[e] /= j_it;
            }
            return;
        }
        for e in 0..ne {
            let j_it = 1.0 + (u[e + 1] - u[e]) * inv_h;
            let a = stiffness[e] * j_it;
            let p_bar = 0.5 * (p[e] + p[e + 1]);
            let g = growth[e] + viscous * strain_old[e];
            let j = laws::viscous_stretch(traction + p_bar + g, a, viscous);
            let m = laws::viscous_stretch_compliance(j, a, viscous);
            (solid[e], growth_e[e]) = (a, g);
            stiffness[e] = 1.0 / m;
            growth[e] = (j - 1.0) / m - p_bar - traction;
            permeability[e] /= j_it;
        }
    }

    /// Finite strain (MODEL.md §9): the exact stretch J_e(p̄_e) of every element for the
    /// new pressure (always > 0), and u_{i+1} = u_i + h (J_e − 1) from u_0 = 0.
    fn finite_displacement(&mut self, nx: &mut State, viscous: f64) {
        let ne = self.mesh.elements;
        let h = self.mesh.h;
        let traction = self.params.culture.traction;
        let (u, p) = (&mut nx.u[..=ne], &nx.p[..=ne]);
        let (solid, growth_e) = (&self.solid_stiffness[..ne], &self.growth_e[..ne]);
        let stretch = &mut self.stretch[..ne];
        if viscous == 0.0 {
            // Branch-free (it vectorises), as in `linearise_finite_stretch`.
            for e in 0..ne {
                let p_bar = 0.5 * (p[e] + p[e + 1]);
                stretch[e] = laws::finite_stretch(traction + p_bar + growth_e[e], solid[e]);
            }
        } else {
            for e in 0..ne {
                let p_bar = 0.5 * (p[e] + p[e + 1]);
                stretch[e] =
                    laws::viscous_stretch(traction + p_bar + growth_e[e], solid[e], viscous);
            }
        }
        u[0] = 0.0;
        for e in 0..ne {
            u[e + 1] = u[e] + h * (stretch[e] - 1.0);
        }
    }

    /// Step 2: O₂ with σ from φ⁽ᵐ⁾ and c⁽ᵐ⁾, the velocities of step 1; then H_c (as
    /// `switches` says).
    #[inline(never)]
    fn oxygen(&mut self, old: &State, dt: f64, switches: Switches, nx: &mut State) {
        let mesh = &self.mesh;
        let ne = mesh.elements;
        let nn = mesh.nodes();
        let inv_h = 1.0 / mesh.h;
        let it = &self.iterate;
        let prm = &self.params;
        // 2. O₂ with σ from φ⁽ᵐ⁾, c⁽ᵐ⁾.
        let inv_dt = 1.0 / dt;
        let [q0, q1, q2, q3] = it.phi.each_ref().map(|v| &v[..nn]);
        let (u, u_old, c) = (&nx.u[..nn], &old.u[..nn], &it.c[..nn]);
        let (v_s, sigma) = (&mut self.v_s[..nn], &mut self.sigma[..nn]);
        for i in 0..nn {
            v_s[i] = (u[i] - u_old[i]) * inv_dt;
            let phi = Vector4::new(q0[i], q1[i], q2[i], q3[i]);
            sigma[i] = laws::oxygen_uptake_rate(&prm.oxygen, &phi, c[i]);
        }
        let (darcy_e, phi_fl_e) = (&self.darcy_e[..ne], &self.phi_fl_e[..ne]);
        let v_s = &v_s[..=ne];
        // Local copies: the per-step constants inside the laws are then hoisted out of
        // the loop (they cannot alias the flux arrays written in it).
        let (oxygen, d_cells) = (prm.oxygen.clone(), prm.cells.diffusivity);
        if self.finite {
            // In X the solid does not move: O₂ is carried by the relative flux W/φ_fl and
            // diffuses with D/J; the solid phases only diffuse, with D_η/J (MODEL.md §9).
            let stretch = &self.stretch[..ne];
            self.flux_c.set_all(inv_h, |e| {
                oxygen_coefficients(&oxygen, true, darcy_e[e], phi_fl_e[e], stretch[e], 0.0)
            });
            self.flux_phi
                .set_all(inv_h, |e| (0.0, d_cells * (1.0 / stretch[e])));
            self.mass
                .set_from_stretches(mesh.h, stretch, &self.stretch_old[..ne]);
        } else {
            let v_solid = |e: usize| 0.5 * (v_s[e] + v_s[e + 1]);
            self.flux_c.set_all(inv_h, |e| {
                oxygen_coefficients(&oxygen, false, darcy_e[e], phi_fl_e[e], 1.0, v_solid(e))
            });
            self.flux_phi.set_all(inv_h, |e| (v_solid(e), d_cells));
        }
        let complete = oxygen.scheme == OxygenScheme::CompleteFlux;
        if complete {
            // MODEL.md §6.8: the element velocities of the fluxes above, and nodal ones at
            // the ends: at x = L the boundary flux V(L) (W(L) in X), at the wall the Darcy
            // flux extrapolated linearly from the first two elements' midpoints,
            // V_0 = (3 V_e0 − V_e1)/2; each over the node's own φ_fl, plus v_s there under
            // small strain (in X the solid does not move).
            let finite = self.finite;
            let phi_fl_node = |i: usize| {
                let phi = Vector4::new(q0[i], q1[i], q2[i], q3[i]);
                1.0 - laws::solid_fraction(&phi)
            };
            let solid = |i: usize| if finite { 0.0 } else { v_s[i] };
            let velocity = |e: usize| {
                let carried = if finite {
                    0.0
                } else {
                    0.5 * (v_s[e] + v_s[e + 1])
                };
                darcy_e[e] / phi_fl_e[e] + carried
            };
            let darcy_0 = 1.5 * darcy_e[0] - 0.5 * darcy_e[1];
            let wall = darcy_0 / phi_fl_node(0) + solid(0);
            let end = self.darcy_flux_at_l / phi_fl_node(ne) + solid(ne);
            self.complete_c
                .set(&self.flux_c, mesh.h, velocity, wall, end);
        }
        let mut transport = Transport::new(
            &self.flux_c,
            self.wall,
            Boundary::Dirichlet(prm.culture.c_ext),
        );
        if self.finite {
            transport = transport.with_mass(&self.mass);
        }
        if complete {
            transport = transport.with_complete_flux(&self.complete_c);
        }
        transport.solve_one(
            mesh,
            inv_dt,
            &old.c,
            &self.sigma,
            &self.no_source,
            &mut nx.c,
            &mut self.scratch_c,
        );
        self.oxygen_end_fluxes = transport.end_fluxes(
            mesh,
            inv_dt,
            &old.c,
            &self.sigma,
            Some(&self.no_source),
            &nx.c,
        );
        let oxy = &mut nx.oxygenated[..nn];
        match switches {
            Switches::Held => oxy.copy_from_slice(&old.oxygenated[..nn]),
            Switches::Frozen => oxy.copy_from_slice(&it.oxygenated[..nn]),
            Switches::Evaluated => {
                for (o, &ci) in oxy.iter_mut().zip(&nx.c[..nn]) {
                    *o = laws::oxygen_switch(ci, prm.oxygen.c_thr);
                }
            }
        }
    }

    /// Step 3: φ with C from c⁽ᵐ⁺¹⁾ and the switches, source P φ⁽ᵐ⁾ (φ_fl from φ⁽ᵐ⁾).
    #[inline(never)]
    fn populations(&mut self, old: &State, dt: f64, nx: &mut State) {
        let mesh = &self.mesh;
        let nn = mesh.nodes();
        let it = &self.iterate;
        let prm = &self.params;
        let inv_dt = 1.0 / dt;
        // 3. φ: C at c⁽ᵐ⁺¹⁾ and the switches, source (P φ⁽ᵐ⁾) with φ_fl from φ⁽ᵐ⁾.
        let [q0, q1, q2, q3] = it.phi.each_ref().map(|v| &v[..nn]);
        let (c, aniso, oxy) = (&nx.c[..nn], &nx.anisotropic[..nn], &nx.oxygenated[..nn]);
        let [s0, s1, s2, s3] = self.sigma_phi.each_mut().map(|v| &mut v[..nn]);
        let [f0, f1, f2, f3] = self.source_phi.each_mut().map(|v| &mut v[..nn]);
        // A local copy: the per-step constants inside the laws are hoisted out of the loop.
        let cells = prm.cells.clone();
        for i in 0..nn {
            let phi = Vector4::new(q0[i], q1[i], q2[i], q3[i]);
            let phi_fl = 1.0 - laws::solid_fraction(&phi);
            let f = laws::production_rates(&cells, &phi, phi_fl, c[i], aniso[i]);
            let cons = laws::consumption_diagonal(&cells, aniso[i], oxy[i]);
            (s0[i], s1[i], s2[i], s3[i]) = (cons[0], cons[1], cons[2], cons[3]);
            (f0[i], f1[i], f2[i], f3[i]) = (f[0], f[1], f[2], f[3]);
        }
        let [p0, p1, p2, p3] = &mut nx.phi;
        let transport = if self.finite {
            // The ends of the solid are material: nothing crosses them (MODEL.md §9).
            Transport::new(&self.flux_phi, Boundary::Closed, Boundary::Closed).with_mass(&self.mass)
        } else {
            // The continuum fluxes of §6.3: the wall holds the solid (v_s(0) = 0), and
            // x = L moves with the solid's nodal speed.
            let n = mesh.elements;
            Transport::new(
                &self.flux_phi,
                Boundary::Closed,
                Boundary::Moving(self.v_s[n]),
            )
        };
        transport.solve(
            mesh,
            inv_dt,
            [&old.phi[0], &old.phi[1], &old.phi[2], &old.phi[3]],
            [
                &self.sigma_phi[0],
                &self.sigma_phi[1],
                &self.sigma_phi[2],
                &self.sigma_phi[3],
            ],
            [
                &self.source_phi[0],
                &self.source_phi[1],
                &self.source_phi[2],
                &self.source_phi[3],
            ],
            [p0, p1, p2, p3],
            &mut self.scratch_phi,
        );
    }
}

/// O₂ velocity (cm/s) and diffusivity (cm²/s) of one element (MODEL.md §6.2): with small
/// strain v_e = V_e/φ_fl,e + v_s,e and D_c(φ_fl,e); with finite strain (§9, in X) the
/// relative flux W_e/φ_fl,e and D_c(φ_fl,e)/J_e, the solid not moving in X.
#[inline(always)]
fn oxygen_coefficients(
    oxygen: &Oxygen,
    finite: bool,
    darcy: f64,
    phi_fl: f64,
    stretch: f64,
    v_solid: f64,
) -> (f64, f64) {
    let d = laws::oxygen_diffusivity(oxygen, phi_fl);
    if finite {
        (darcy / phi_fl, d / stretch)
    } else {
        (darcy / phi_fl + v_solid, d)
    }
}
