//! Exponentially fitted (Scharfetter–Gummel) finite volumes for
//! ∂w/∂t + ∂J/∂x + σ w = f, J = v w − D ∂w/∂x (MODEL.md §6, steps 2 and 3), and for the
//! material form ∂(M w)/∂t + ∂J/∂X + σ M w = M f of MODEL.md §9, whose lumped mass M_i(J)
//! changes in time ([`LumpedMass`]). [`CompleteFlux`] turns the Scharfetter–Gummel flux into
//! the complete flux of MODEL.md §6.8, second order in h at every Péclet number.

use super::bernoulli::{SERIES_LIMIT, bernoulli, bernoulli_series, half_minus_w};
use super::mesh::Mesh;
use super::tridiag::Tridiagonal;

/// Per-element Scharfetter–Gummel flux coefficients:
/// J_e = `left[e]` w_i − `right[e]` w_{i+1}, with
/// `left[e]` = (D_e/h) B(−Pe_e), `right[e]` = (D_e/h) B(Pe_e), Pe_e = v_e h / D_e.
///
/// Both are positive for every Pe, which is what makes the assembled matrix an M-matrix.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ElementFluxes {
    /// (D_e/h) B(−Pe_e), multiplies the left node's value.
    pub left: Vec<f64>,
    /// (D_e/h) B(Pe_e), multiplies the right node's value.
    pub right: Vec<f64>,
    /// Pe_e = v_e h / D_e, –.
    pub peclet: Vec<f64>,
}

impl ElementFluxes {
    /// Storage for `elements` elements.
    pub fn zeros(elements: usize) -> Self {
        Self {
            left: vec![0.0; elements],
            right: vec![0.0; elements],
            peclet: vec![0.0; elements],
        }
    }

    /// Sets element `e` from its velocity v (cm/s) and diffusivity D (cm²/s) on a mesh of
    /// size h, given as 1/h. One division (none in a loop where D is constant: it is then
    /// hoisted) and at most one exponential per element: B(−Pe) = B(Pe) + Pe.
    #[inline]
    pub fn set(&mut self, e: usize, v: f64, d: f64, inv_h: f64) {
        let d_over_h = d * inv_h;
        let pe = v * (1.0 / d_over_h);
        self.peclet[e] = pe;
        self.right[e] = d_over_h * bernoulli(pe);
        // (D/h) B(−Pe) = (D/h) B(Pe) + v; for strong negative Pe that sum cancels, so
        // evaluate it directly there.
        self.left[e] = if pe < -1.0 {
            d_over_h * bernoulli(-pe)
        } else {
            self.right[e] + v
        };
    }

    /// Sets every element from `velocity_and_diffusivity(e)` = (v_e, D_e), with the
    /// result of [`Self::set`]. The common case of weak advection everywhere
    /// (|Pe| < [`SERIES_LIMIT`]) takes one branch-free pass that vectorises; otherwise
    /// every element is set again by [`Self::set`].
    #[inline]
    pub fn set_all(&mut self, inv_h: f64, velocity_and_diffusivity: impl Fn(usize) -> (f64, f64)) {
        let n = self.left.len();
        let (left, right) = (&mut self.left[..n], &mut self.right[..n]);
        let peclet = &mut self.peclet[..n];
        let mut weak = true;
        for e in 0..n {
            let (v, d) = velocity_and_diffusivity(e);
            let d_over_h = d * inv_h;
            let pe = v * (1.0 / d_over_h);
            weak &= pe.abs() < SERIES_LIMIT;
            peclet[e] = pe;
            // As in `set` for |Pe| < 1: B(−Pe) = B(Pe) + Pe.
            right[e] = d_over_h * bernoulli_series(pe);
            left[e] = right[e] + v;
        }
        if !weak {
            for e in 0..n {
                let (v, d) = velocity_and_diffusivity(e);
                self.set(e, v, d, inv_h);
            }
        }
    }

    /// The largest cell Péclet number |Pe_e| = |v_e| h/D_e of the last [`Self::set`] or
    /// [`Self::set_all`] (NaN if one is).
    pub fn largest_peclet(&self) -> f64 {
        // Four lanes so that the loop vectorises; a NaN is carried by `nan`.
        let (mut lanes, mut nan) = ([0.0f64; 4], false);
        let (chunks, rest) = self.peclet.as_chunks::<4>();
        for c in chunks {
            for l in 0..4 {
                let a = c[l].abs();
                nan |= a.is_nan();
                lanes[l] = if a > lanes[l] { a } else { lanes[l] };
            }
        }
        for &pe in rest {
            nan |= pe.is_nan();
            lanes[0] = lanes[0].max(pe.abs());
        }
        if nan {
            f64::NAN
        } else {
            lanes[0].max(lanes[1]).max(lanes[2].max(lanes[3]))
        }
    }

    /// The flux J_e (per unit area, units of w · cm/s) for nodal values `w`.
    pub fn flux(&self, e: usize, w: &[f64]) -> f64 {
        self.left[e] * w[e] - self.right[e] * w[e + 1]
    }
}

/// Boundary condition at one end of the interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Boundary {
    /// w = value.
    Dirichlet(f64),
    /// Zero diffusive flux: the boundary flux is purely advective, J = v_e w, with v_e of the
    /// adjacent element (MODEL.md §3 for c at x = 0 and φ at both ends).
    Advective,
    /// Zero total flux, J = 0.
    Closed,
    /// J = v w with the given *nodal* speed v (cm/s, positive towards +x): the continuum
    /// flux φ v_s of a boundary that moves with the solid (MODEL.md §6.3, φ at x = L).
    Moving(f64),
}

/// The lumped mass of a mesh whose control volumes change in time (MODEL.md §9):
/// `now[i]` = M_i(J) at the new time level, `old_over_now[i]` = M_i(Jⁿ)/M_i(J), so that the
/// mass term M_i(J) w_i − M_i(Jⁿ) w_iⁿ is M_i(J) (w_i − ρ_i w_iⁿ). Without one, the mass is
/// the fixed |M_i| = h (h/2 at the ends) and ρ_i = 1.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LumpedMass {
    /// M_i(J) at the new time, cm.
    pub now: Vec<f64>,
    /// M_i(Jⁿ)/M_i(J), –.
    pub old_over_now: Vec<f64>,
}

impl LumpedMass {
    /// Storage for `nodes` nodes.
    pub fn zeros(nodes: usize) -> Self {
        Self {
            now: vec![0.0; nodes],
            old_over_now: vec![0.0; nodes],
        }
    }

    /// M_i = Σ_{e ∋ i} (h/2) J_e from element stretches `j` (new) and `j_old` (previous
    /// time level): MODEL.md §9, "lumped current mass".
    pub fn set_from_stretches(&mut self, h: f64, j: &[f64], j_old: &[f64]) {
        let n = j.len();
        let (now, ratio) = (&mut self.now[..=n], &mut self.old_over_now[..=n]);
        let (j, j_old) = (&j[..n], &j_old[..n]);
        let half = 0.5 * h;
        // The ends have one element, the interior nodes two (a loop without branches).
        let mut node = |i: usize, m: f64, m_old: f64| {
            now[i] = half * m;
            ratio[i] = m_old / m;
        };
        node(0, j[0], j_old[0]);
        for i in 1..n {
            node(i, j[i - 1] + j[i], j_old[i - 1] + j_old[i]);
        }
        node(n, j[n - 1], j_old[n - 1]);
    }
}

/// The complete-flux scheme's share of the local source (MODEL.md §6.8; ten Thije
/// Boonkkamp & Anthonissen, J. Sci. Comput. 46 (2011) 47–70): each element's flux
/// F_e = (D_e/h)[B(−Pe_e) w_i − B(Pe_e) w_{i+1}] + ω_e (f_u − κ_u w_u), with
/// ω_e = h (½ − W(Pe_e)), u the upwind node (i if Pe_e ≥ 0, else i + 1), and the local
/// source f − κ w of the conservation law at node u: f_u the node's right-hand side and
/// κ_u its diagonal (mass and reaction) per unit control volume, plus the compression
/// v′_u = ∂v/∂x. The matrix stays tridiagonal.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CompleteFlux {
    /// ω_e = h (½ − W(Pe_e)) per element, cm; the sign of Pe_e.
    pub weight: Vec<f64>,
    /// v′_i per node, 1/s: (v_e,i − v_e,i−1)/h inside, one-sided over h/2 at the ends
    /// from the nodal end velocities.
    pub divergence: Vec<f64>,
    /// The nodal velocity at x = 0, cm/s: an advective end's flux is v w_0 with it.
    pub left_velocity: f64,
    /// The nodal velocity at x = L, cm/s.
    pub right_velocity: f64,
    /// The work of [`Transport::solve_one`]: the complete fluxes' coefficients as element
    /// fluxes, and the nodal sources that carry their source terms.
    work: std::cell::RefCell<(ElementFluxes, Vec<f64>)>,
}

impl CompleteFlux {
    /// Storage for `elements` elements.
    pub fn zeros(elements: usize) -> Self {
        Self {
            weight: vec![0.0; elements],
            divergence: vec![0.0; elements + 1],
            left_velocity: 0.0,
            right_velocity: 0.0,
            work: std::cell::RefCell::new((
                ElementFluxes::zeros(elements),
                vec![0.0; elements + 1],
            )),
        }
    }

    /// Sets the weights from the Péclet numbers of `fluxes` (set first) on a mesh of size
    /// `h`, and v′ from the element velocities `velocity(e)` and the nodal velocities at
    /// the ends, `left` (x = 0) and `right` (x = L), cm/s.
    pub fn set(
        &mut self,
        fluxes: &ElementFluxes,
        h: f64,
        velocity: impl Fn(usize) -> f64,
        left: f64,
        right: f64,
    ) {
        let n = self.weight.len();
        let (weight, dv) = (&mut self.weight[..n], &mut self.divergence[..=n]);
        let (peclet, b_right) = (&fluxes.peclet[..n], &fluxes.right[..n]);
        let inv_h = 1.0 / h;
        let mut before = 0.0;
        for e in 0..n {
            let (pe, v) = (peclet[e], velocity(e));
            // ½ − W(Pe) = ½ − (1 − B(Pe))/Pe with the B(Pe) = right·Pe/v the fluxes hold
            // (no second exponential); its series where |Pe| is small.
            weight[e] = h * if pe.abs() < SERIES_LIMIT {
                half_minus_w(pe)
            } else {
                0.5 - (1.0 - b_right[e] * pe / v) / pe
            };
            if e > 0 {
                dv[e] = (v - before) * inv_h;
            } else {
                dv[0] = 2.0 * (v - left) * inv_h;
            }
            before = v;
        }
        dv[n] = 2.0 * (right - before) * inv_h;
        self.left_velocity = left;
        self.right_velocity = right;
    }
}

/// Where the mass of node i comes from: (mass, old/new mass ratio) given its fixed control
/// volume. Monomorphised, so that the fixed mass of the small-strain scheme costs nothing
/// in the elimination's inner loop.
trait NodeMass: Copy {
    fn at(self, i: usize, control_volume: f64) -> (f64, f64);
}

/// The fixed |M_i| = h (h/2 at the ends), ρ_i = 1.
#[derive(Clone, Copy)]
struct FixedMass;

impl NodeMass for FixedMass {
    #[inline(always)]
    fn at(self, _: usize, control_volume: f64) -> (f64, f64) {
        (control_volume, 1.0)
    }
}

impl NodeMass for &LumpedMass {
    #[inline(always)]
    fn at(self, i: usize, _: f64) -> (f64, f64) {
        (self.now[i], self.old_over_now[i])
    }
}

/// The transport part of a Scharfetter–Gummel system — the element fluxes (borrowed, not
/// copied) with the boundary conditions — shared by every species that moves with the
/// same velocity and diffusivity. [`Transport::solve`] adds lumped mass and reaction and solves
/// the backward-Euler system
///
/// |M_i| [ (w_i − w_iⁿ) Δt⁻¹ + σ_i w_i − f_i ] + J_{e right of i} − J_{e left of i} = 0
///
/// with |M_i| = h (h/2 at the ends) (MODEL.md §6, steps 2 and 3). `inv_dt` = 0 gives the
/// stationary problem; `source` = `None` means f = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transport<'a> {
    fluxes: &'a ElementFluxes,
    left: Boundary,
    right: Boundary,
    mass: Option<&'a LumpedMass>,
    complete: Option<&'a CompleteFlux>,
}

impl<'a> Transport<'a> {
    /// The operator of `fluxes` (one per element) with these boundary conditions.
    pub fn new(fluxes: &'a ElementFluxes, left: Boundary, right: Boundary) -> Self {
        Self {
            fluxes,
            left,
            right,
            mass: None,
            complete: None,
        }
    }

    /// The same operator with the complete flux of MODEL.md §6.8: `complete` set from the
    /// same element fluxes. An advective end's flux then uses the nodal end velocity.
    pub fn with_complete_flux(self, complete: &'a CompleteFlux) -> Self {
        Self {
            complete: Some(complete),
            ..self
        }
    }

    /// The same operator with a time-dependent lumped mass in place of |M_i|.
    pub fn with_mass(self, mass: &'a LumpedMass) -> Self {
        Self {
            mass: Some(mass),
            ..self
        }
    }

    /// (mass, old/new mass ratio) of node i, given its fixed control volume.
    #[inline(always)]
    fn mass(&self, i: usize, control_volume: f64) -> (f64, f64) {
        match self.mass {
            Some(m) => m.at(i, control_volume),
            None => FixedMass.at(i, control_volume),
        }
    }

    /// Number of nodes.
    fn nodes(&self) -> usize {
        self.fluxes.left.len() + 1
    }

    /// The transport part of row i, + J_{e right of i} − J_{e left of i}:
    /// (lower, diag, upper), boundary fluxes included.
    #[inline(always)]
    fn coefficients(&self, i: usize) -> (f64, f64, f64) {
        let (fl, fr) = (&self.fluxes.left, &self.fluxes.right);
        let n = fl.len();
        if i == 0 {
            // + J_0 − J(0).
            let diag = match self.left {
                // J(0) = v_0 w_0: (D/h)B(−Pe) − v = (D/h)B(Pe), taken exactly.
                Boundary::Advective => fr[0],
                Boundary::Closed | Boundary::Dirichlet(_) => fl[0],
                Boundary::Moving(v) => fl[0] - v,
            };
            (0.0, diag, -fr[0])
        } else if i == n {
            // + J(L) − J_{N−1}.
            let diag = match self.right {
                // J(L) = v w_N: v + (D/h)B(Pe) = (D/h)B(−Pe), taken exactly.
                Boundary::Advective => fl[n - 1],
                Boundary::Closed | Boundary::Dirichlet(_) => fr[n - 1],
                Boundary::Moving(v) => fr[n - 1] + v,
            };
            (-fl[n - 1], diag, 0.0)
        } else {
            // + J_i − J_{i−1}.
            (-fl[i - 1], fl[i] + fr[i - 1], -fr[i])
        }
    }

    /// Row i of the system: (lower, diag, upper, rhs).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn row(
        &self,
        i: usize,
        mass: f64,
        inv_dt: f64,
        old: &[f64],
        sigma: &[f64],
        source: Option<&[f64]>,
    ) -> (f64, f64, f64, f64) {
        let n = self.nodes() - 1;
        let end = if i == 0 {
            Some(self.left)
        } else if i == n {
            Some(self.right)
        } else {
            None
        };
        if let Some(Boundary::Dirichlet(v)) = end {
            return (0.0, 1.0, 0.0, v);
        }
        let f = source.map_or(0.0, |s| s[i]);
        let (lower, diag, upper) = self.coefficients(i);
        let (mass, rho) = self.mass(i, mass);
        (
            lower,
            mass * (inv_dt + sigma[i]) + diag,
            upper,
            mass * (inv_dt * (rho * old[i]) + f),
        )
    }

    /// Diagonal and right-hand side of interior row i for each species (no branches).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn interior_row<const K: usize, M: NodeMass>(
        masses: M,
        h: f64,
        inv_dt: f64,
        transport_diag: f64,
        i: usize,
        old: [&[f64]; K],
        sigma: [&[f64]; K],
        source: [&[f64]; K],
    ) -> ([f64; K], [f64; K]) {
        let mut d = [0.0; K];
        let mut b = [0.0; K];
        let (m, rho) = masses.at(i, h);
        for k in 0..K {
            d[k] = m * (inv_dt + sigma[k][i]) + transport_diag;
            b[k] = m * (inv_dt * (rho * old[k][i]) + source[k][i]);
        }
        (d, b)
    }

    /// End row i (0 or N) for each species: (diagonals, right-hand sides, lower, upper).
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn end_row<const K: usize>(
        &self,
        h: f64,
        inv_dt: f64,
        i: usize,
        old: [&[f64]; K],
        sigma: [&[f64]; K],
        source: [&[f64]; K],
    ) -> ([f64; K], [f64; K], f64, f64) {
        let mut d = [0.0; K];
        let mut b = [0.0; K];
        let (mut l, mut u) = (0.0, 0.0);
        for k in 0..K {
            (l, d[k], u, b[k]) = self.row(i, 0.5 * h, inv_dt, old[k], sigma[k], Some(source[k]));
        }
        (d, b, l, u)
    }

    /// Node i's local source f_i − κ_i w_i per unit control volume (MODEL.md §6.8):
    /// (κ_i without v′, κ_i, f_i) = ((M_i/|M_i|)(Δt⁻¹ + σ_i), that + v′_i,
    /// (M_i/|M_i|)(Δt⁻¹ ρ_i w_iⁿ + f_i)), M_i the node's mass and |M_i| its fixed control volume.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn local_source(
        &self,
        complete: &CompleteFlux,
        i: usize,
        control_volume: f64,
        inv_dt: f64,
        old: &[f64],
        sigma: &[f64],
        source: Option<&[f64]>,
    ) -> (f64, f64, f64) {
        let (m, rho) = self.mass(i, control_volume);
        let share = m / control_volume;
        let f = source.map_or(0.0, |s| s[i]);
        let k0 = share * (inv_dt + sigma[i]);
        (
            k0,
            k0 + complete.divergence[i],
            share * (inv_dt * (rho * old[i]) + f),
        )
    }

    /// Element e's complete flux F_e = a w_e − b w_{e+1} + g: (a, b, g). Where the source
    /// term would turn the upwind node's coefficient negative (ω κ_u above it: a step
    /// much shorter than h/|v|), the whole source term is scaled by the θ < 1 that makes
    /// it 0, so the matrix stays an M-matrix and a constant stays a solution wherever it
    /// is one (no new extrema).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn complete_element(
        &self,
        complete: &CompleteFlux,
        h: f64,
        e: usize,
        inv_dt: f64,
        old: &[f64],
        sigma: &[f64],
        source: Option<&[f64]>,
    ) -> (f64, f64, f64) {
        let n = self.nodes() - 1;
        let cv = |i: usize| if i == 0 || i == n { 0.5 * h } else { h };
        let (a, b) = (self.fluxes.left[e], self.fluxes.right[e]);
        let (inflow_left, inflow_right) = self.inflow(complete);
        if (e == 0 && inflow_left) || (e == n - 1 && inflow_right) {
            return (a, b, 0.0);
        }
        let omega = complete.weight[e];
        // θ ω (f_u − κ_u w_u) with θ = 1, or the θ < 1 that leaves the upwind coefficient 0.
        let limited = |coefficient: f64, t: f64, f: f64| {
            if t > coefficient {
                let theta = coefficient / t;
                (0.0, theta * f)
            } else {
                (coefficient - t, f)
            }
        };
        if omega >= 0.0 {
            let (_, kappa, f) = self.local_source(complete, e, cv(e), inv_dt, old, sigma, source);
            let (a, g) = limited(a, omega * kappa, omega * f);
            (a, b, g)
        } else {
            let (_, kappa, f) =
                self.local_source(complete, e + 1, cv(e + 1), inv_dt, old, sigma, source);
            let (b, g) = limited(b, -omega * kappa, omega * f);
            (a, b, g)
        }
    }

    /// Row i of the complete-flux system: (lower, diag, upper, rhs), from the fluxes of
    /// the elements on either side, F_{i+½} − F_{i−½} + M_i (Δt⁻¹ + σ_i) w_i = M_i (…)
    /// (the balance without v′: compression is in the flux difference).
    #[allow(clippy::too_many_arguments)]
    fn complete_row(
        &self,
        complete: &CompleteFlux,
        h: f64,
        i: usize,
        inv_dt: f64,
        old: &[f64],
        sigma: &[f64],
        source: Option<&[f64]>,
    ) -> (f64, f64, f64, f64) {
        let n = self.nodes() - 1;
        let end = match i {
            0 => Some(self.left),
            _ if i == n => Some(self.right),
            _ => None,
        };
        if let Some(Boundary::Dirichlet(v)) = end {
            return (0.0, 1.0, 0.0, v);
        }
        let cv = if end.is_some() { 0.5 * h } else { h };
        let (m, rho) = self.mass(i, cv);
        let f = source.map_or(0.0, |s| s[i]);
        let (mut l, mut d, mut u, mut b) = (
            0.0,
            m * (inv_dt + sigma[i]),
            0.0,
            m * (inv_dt * (rho * old[i]) + f),
        );
        if i < n {
            let (a, bb, g) = self.complete_element(complete, h, i, inv_dt, old, sigma, source);
            d += a;
            u = -bb;
            b -= g;
        }
        if i > 0 {
            let (a, bb, g) = self.complete_element(complete, h, i - 1, inv_dt, old, sigma, source);
            l = -a;
            d += bb;
            b += g;
        }
        if i == 0 {
            d = self.left_end(complete, d);
        }
        if i == n {
            d = self.right_end(complete, d);
        }
        (l, d, u, b)
    }

    /// Whether an end takes fluid in through an advective or moving end (nodal velocity
    /// into the domain): (x = 0, x = L). There the zero-diffusive-flux condition leaves
    /// the end value to diffusion alone, and the complete flux's source term would take
    /// the end node's whole half cell (at large Pe its row degenerates to 0 = 0), so that
    /// end keeps the Scharfetter–Gummel flux and the element velocity (MODEL.md §6.8).
    #[inline(always)]
    fn inflow(&self, complete: &CompleteFlux) -> (bool, bool) {
        let left = match self.left {
            Boundary::Advective => complete.left_velocity > 0.0,
            Boundary::Moving(v) => v > 0.0,
            Boundary::Closed | Boundary::Dirichlet(_) => false,
        };
        let right = match self.right {
            Boundary::Advective => complete.right_velocity < 0.0,
            Boundary::Moving(v) => v < 0.0,
            Boundary::Closed | Boundary::Dirichlet(_) => false,
        };
        (left, right)
    }

    /// Row 0's diagonal `rest` (fluxes and mass) with the end flux − J(0) added: − v w_0
    /// with the nodal velocity of an advective or moving end, or at an inflow end
    /// ([`Self::inflow`]) Scharfetter–Gummel's − v_e0 w_0 (element 0 then has no source
    /// term, so `rest` holds its a_0 = (D/h) B(−Pe) and the row its b_0 = (D/h) B(Pe)).
    #[inline(always)]
    fn left_end(&self, complete: &CompleteFlux, rest: f64) -> f64 {
        if self.inflow(complete).0 {
            let (a, b) = (self.fluxes.left[0], self.fluxes.right[0]);
            return rest - a + b;
        }
        match self.left {
            Boundary::Advective => rest - complete.left_velocity,
            Boundary::Moving(v) => rest - v,
            Boundary::Closed | Boundary::Dirichlet(_) => rest,
        }
    }

    /// Row N's diagonal with + J(L) added, as [`Self::left_end`] mirrored.
    #[inline(always)]
    fn right_end(&self, complete: &CompleteFlux, rest: f64) -> f64 {
        if self.inflow(complete).1 {
            let n = self.nodes() - 1;
            let (a, b) = (self.fluxes.left[n - 1], self.fluxes.right[n - 1]);
            return rest - b + a;
        }
        match self.right {
            Boundary::Advective => rest + complete.right_velocity,
            Boundary::Moving(v) => rest + v,
            Boundary::Closed | Boundary::Dirichlet(_) => rest,
        }
    }

    /// The flux of element e for the solution `w` of a system with these `inv_dt`, `old`,
    /// `sigma` and `source` (the complete flux includes the local source).
    #[allow(clippy::too_many_arguments)]
    fn element_flux(
        &self,
        h: f64,
        e: usize,
        inv_dt: f64,
        old: &[f64],
        sigma: &[f64],
        source: Option<&[f64]>,
        w: &[f64],
    ) -> f64 {
        match self.complete {
            None => self.fluxes.flux(e, w),
            Some(cf) => {
                let (a, b, g) = self.complete_element(cf, h, e, inv_dt, old, sigma, source);
                a * w[e] - b * w[e + 1] + g
            }
        }
    }

    /// The end fluxes J(0) and J(L) (positive towards +x, units of w · cm/s) of a solution
    /// `w` of [`Self::solve`] with the same `inv_dt`, `old`, `sigma` and `source`, each from
    /// its end node's balance: J(0) = F_{½} + M_0 [(Δt⁻¹ + σ_0) w_0 − Δt⁻¹ ρ_0 w_0ⁿ − f_0] and
    /// J(L) = F_{N−½} − M_N [(Δt⁻¹ + σ_N) w_N − Δt⁻¹ ρ_N w_Nⁿ − f_N]. At an advective or
    /// closed end this is the boundary flux itself; at a Dirichlet end it is the flux the
    /// discrete balance implies (MODEL.md §6.8).
    #[allow(clippy::too_many_arguments)]
    pub fn end_fluxes(
        &self,
        mesh: &Mesh,
        inv_dt: f64,
        old: &[f64],
        sigma: &[f64],
        source: Option<&[f64]>,
        w: &[f64],
    ) -> [f64; 2] {
        let n = self.nodes() - 1;
        let h = mesh.h;
        let storage = |i: usize| {
            let (m, rho) = self.mass(i, 0.5 * h);
            let f = source.map_or(0.0, |s| s[i]);
            m * ((inv_dt + sigma[i]) * w[i] - inv_dt * (rho * old[i]) - f)
        };
        [
            self.element_flux(h, 0, inv_dt, old, sigma, source, w) + storage(0),
            self.element_flux(h, n - 1, inv_dt, old, sigma, source, w) - storage(n),
        ]
    }

    /// The assembled system, for inspection and tests ([`Self::solve`] never forms it).
    pub fn system(
        &self,
        mesh: &Mesh,
        inv_dt: f64,
        old: &[f64],
        sigma: &[f64],
        source: Option<&[f64]>,
    ) -> Tridiagonal {
        let nn = self.nodes();
        let mut t = Tridiagonal::zeros(nn);
        for i in 0..nn {
            let (l, d, u, b) = match self.complete {
                None => self.row(i, mesh.control_volume(i), inv_dt, old, sigma, source),
                Some(cf) => self.complete_row(cf, mesh.h, i, inv_dt, old, sigma, source),
            };
            t.lower[i] = l;
            t.diag[i] = d;
            t.upper[i] = u;
            t.rhs[i] = b;
        }
        t
    }

    /// Assembles and solves in one pass for `K` species that share this operator but
    /// have their own old values, reaction σ and source f (a Dirichlet value applies to
    /// all of them). The elimination is twisted: rows 0, 1, … are eliminated downwards and
    /// rows N, N − 1, … upwards, side by side, until they meet at row N/2, which is solved
    /// first; the two back substitutions then run outwards side by side. The species are
    /// eliminated side by side too, so 2K dependency chains of N/2 rows overlap instead of
    /// forming one chain of N rows per species. `scratch` has one entry per node (the
    /// eliminated off-diagonal). Non-negative `old`, `source` and boundary values give a
    /// non-negative `w`: the matrix is an M-matrix for every Péclet number, so every
    /// pivot is positive and every term of the elimination has one sign. Needs at least
    /// 2 elements (it panics otherwise; valid parameters always have them).
    #[allow(clippy::too_many_arguments)]
    pub fn solve<const K: usize>(
        &self,
        mesh: &Mesh,
        inv_dt: f64,
        old: [&[f64]; K],
        sigma: [&[f64]; K],
        source: [&[f64]; K],
        w: [&mut [f64]; K],
        scratch: &mut [[f64; K]],
    ) {
        if let Some(cf) = self.complete {
            return self.solve_complete(cf, mesh, inv_dt, old, sigma, source, w, scratch);
        }
        match self.mass {
            None => self.solve_with(FixedMass, mesh, inv_dt, old, sigma, source, w, scratch),
            Some(m) => self.solve_with(m, mesh, inv_dt, old, sigma, source, w, scratch),
        }
    }

    /// [`Self::solve`] for one species, the same system (to rounding); with the complete
    /// flux by §6.2's fused twisted elimination: each element's complete flux
    /// a w_i − b w_{i+1} + g becomes an element flux (a, b), its g a nodal source
    /// (g_{i−1} − g_i)/M_i, and an advective end the moving end of its nodal velocity.
    #[allow(clippy::too_many_arguments)]
    pub fn solve_one(
        &self,
        mesh: &Mesh,
        inv_dt: f64,
        old: &[f64],
        sigma: &[f64],
        source: &[f64],
        w: &mut [f64],
        scratch: &mut [[f64; 1]],
    ) {
        let Some(cf) = self.complete else {
            return self.solve(mesh, inv_dt, [old], [sigma], [source], [w], scratch);
        };
        let mut work = cf.work.borrow_mut();
        let (fluxes, nodal) = &mut *work;
        let n = self.nodes() - 1;
        let h = mesh.h;
        let (old, sigma, source) = (&old[..=n], &sigma[..=n], &source[..=n]);
        let nodal = &mut nodal[..=n];
        nodal.copy_from_slice(source);
        for e in 0..n {
            let (a, b, g) = self.complete_element(cf, h, e, inv_dt, old, sigma, Some(source));
            fluxes.left[e] = a;
            fluxes.right[e] = b;
            let (m_left, _) = self.mass(e, if e == 0 { 0.5 * h } else { h });
            let (m_right, _) = self.mass(e + 1, if e + 1 == n { 0.5 * h } else { h });
            nodal[e] -= g / m_left;
            nodal[e + 1] += g / m_right;
        }
        let (inflow_left, inflow_right) = self.inflow(cf);
        let left = match self.left {
            Boundary::Advective if !inflow_left => Boundary::Moving(cf.left_velocity),
            Boundary::Moving(_) if inflow_left => Boundary::Advective,
            b => b,
        };
        let right = match self.right {
            Boundary::Advective if !inflow_right => Boundary::Moving(cf.right_velocity),
            Boundary::Moving(_) if inflow_right => Boundary::Advective,
            b => b,
        };
        let fused = Transport {
            fluxes,
            left,
            right,
            mass: self.mass,
            complete: None,
        };
        fused.solve(mesh, inv_dt, [old], [sigma], [&*nodal], [w], scratch);
    }

    /// [`Self::solve`] with the complete flux: the rows of [`Self::complete_row`], each
    /// element's flux evaluated once, eliminated downwards and substituted back per
    /// species.
    #[allow(clippy::too_many_arguments)]
    fn solve_complete<const K: usize>(
        &self,
        complete: &CompleteFlux,
        mesh: &Mesh,
        inv_dt: f64,
        old: [&[f64]; K],
        sigma: [&[f64]; K],
        source: [&[f64]; K],
        w: [&mut [f64]; K],
        scratch: &mut [[f64; K]],
    ) {
        let nn = self.nodes();
        let n = nn - 1;
        let h = mesh.h;
        for (k, w) in w.into_iter().enumerate() {
            let (old, sigma, source) = (&old[k][..nn], &sigma[k][..nn], Some(&source[k][..nn]));
            let w = &mut w[..nn];
            // Row by row: the element left of row i is the one right of row i − 1.
            let mut left_element = (0.0, 0.0, 0.0);
            let (mut s, mut y) = (0.0, 0.0);
            for i in 0..nn {
                let dirichlet = match (i, self.left, self.right) {
                    (0, Boundary::Dirichlet(v), _) => Some(v),
                    (_, _, Boundary::Dirichlet(v)) if i == n => Some(v),
                    _ => None,
                };
                let right_element = if i < n {
                    self.complete_element(complete, h, i, inv_dt, old, sigma, source)
                } else {
                    (0.0, 0.0, 0.0)
                };
                let (l, d, u, b) = if let Some(v) = dirichlet {
                    (0.0, 1.0, 0.0, v)
                } else {
                    let end = i == 0 || i == n;
                    let (m, rho) = self.mass(i, if end { 0.5 * h } else { h });
                    let f = source.map_or(0.0, |s| s[i]);
                    let mut d = m * (inv_dt + sigma[i]) + right_element.0 + left_element.1;
                    let b = m * (inv_dt * (rho * old[i]) + f) - right_element.2 + left_element.2;
                    if i == 0 {
                        d = self.left_end(complete, d);
                    }
                    if i == n {
                        d = self.right_end(complete, d);
                    }
                    (-left_element.0, d, -right_element.1, b)
                };
                let (l, u) = if i == 0 { (0.0, u) } else { (l, u) };
                let inv = 1.0 / (d - l * s);
                s = u * inv;
                y = (b - l * y) * inv;
                scratch[i][k] = s;
                w[i] = y;
                left_element = right_element;
            }
            let mut x = w[n];
            for i in (0..n).rev() {
                x = w[i] - scratch[i][k] * x;
                w[i] = x;
            }
        }
    }

    /// [`Self::solve`] for one kind of node mass.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn solve_with<const K: usize, M: NodeMass>(
        &self,
        masses: M,
        mesh: &Mesh,
        inv_dt: f64,
        old: [&[f64]; K],
        sigma: [&[f64]; K],
        source: [&[f64]; K],
        w: [&mut [f64]; K],
        scratch: &mut [[f64; K]],
    ) {
        let nn = self.nodes();
        let n = nn - 1;
        assert!(n >= 2, "the twisted elimination needs at least 2 elements");
        let h = mesh.h;
        let old = old.map(|v| &v[..nn]);
        let sigma = sigma.map(|v| &v[..nn]);
        let source = source.map(|v| &v[..nn]);
        let scratch = &mut scratch[..nn];
        let w = w.map(|v| &mut v[..nn]);
        let (fl, fr) = (&self.fluxes.left[..n], &self.fluxes.right[..n]);
        // Interior row i (helpers, not closures: closures called from several places
        // are not always inlined). Its transport part is
        // (lower, diagonal, upper) = (−fl[i−1], fl[i] + fr[i−1], −fr[i]).
        macro_rules! interior {
            ($i:expr) => {
                Self::interior_row(
                    masses,
                    h,
                    inv_dt,
                    fl[$i] + fr[$i - 1],
                    $i,
                    old,
                    sigma,
                    source,
                )
            };
        }
        let meet = n / 2;
        // Downwards: scratch[i] = upper_i / pivot_i, w[i] = the eliminated right-hand side.
        // Upwards: scratch[i] = lower_i / pivot_i, w[i] likewise. The carried values stay
        // in registers, off a store-to-load round trip.
        let (d0, b0, _, u0) = self.end_row(h, inv_dt, 0, old, sigma, source);
        let (dn, bn, ln, _) = self.end_row(h, inv_dt, n, old, sigma, source);
        let (mut down_s, mut down_y) = ([0.0; K], [0.0; K]);
        let (mut up_s, mut up_y) = ([0.0; K], [0.0; K]);
        for k in 0..K {
            let inv = 1.0 / d0[k];
            (down_s[k], down_y[k]) = (u0 * inv, b0[k] * inv);
            let inv = 1.0 / dn[k];
            (up_s[k], up_y[k]) = (ln * inv, bn[k] * inv);
        }
        scratch[0] = down_s;
        scratch[n] = up_s;
        for k in 0..K {
            w[k][0] = down_y[k];
            w[k][n] = up_y[k];
        }
        let top_steps = meet - 1;
        let bottom_steps = n - 1 - meet;
        for j in 0..bottom_steps {
            if j < top_steps {
                // Row i = j + 1: lower couples it to the eliminated row above.
                let i = j + 1;
                let (d, b) = interior!(i);
                eliminate_row(d, b, -fl[i - 1], -fr[i], &mut down_s, &mut down_y);
                scratch[i] = down_s;
                for k in 0..K {
                    w[k][i] = down_y[k];
                }
            }
            // Row i = N − 1 − j: upper couples it to the eliminated row below.
            let i = n - 1 - j;
            let (d, b) = interior!(i);
            eliminate_row(d, b, -fr[i], -fl[i - 1], &mut up_s, &mut up_y);
            scratch[i] = up_s;
            for k in 0..K {
                w[k][i] = up_y[k];
            }
        }
        // The meeting row, then both back substitutions outwards.
        let (d, b) = interior!(meet);
        let (l, u) = (-fl[meet - 1], -fr[meet]);
        let mut above = [0.0; K];
        for k in 0..K {
            above[k] = (b[k] - l * down_y[k] - u * up_y[k]) / (d[k] - l * down_s[k] - u * up_s[k]);
            w[k][meet] = above[k];
        }
        let mut below = above;
        let mut substitute = |i: usize, x: &mut [f64; K]| {
            for k in 0..K {
                x[k] = w[k][i] - scratch[i][k] * x[k];
                w[k][i] = x[k];
            }
        };
        for j in 1..=meet.max(n - meet) {
            if j <= meet {
                substitute(meet - j, &mut above);
            }
            if meet + j <= n {
                substitute(meet + j, &mut below);
            }
        }
    }
}

/// One row of an elimination for each species: the row's diagonal `d` and right-hand
/// side `b`, its coupling `towards` the row eliminated before it and `onwards` to the next
/// one; (`s`, `y`) = (onwards coupling, right-hand side) of the previous row over its pivot
/// on entry, of this row on return.
#[inline(always)]
fn eliminate_row<const K: usize>(
    d: [f64; K],
    b: [f64; K],
    towards: f64,
    onwards: f64,
    s: &mut [f64; K],
    y: &mut [f64; K],
) {
    for k in 0..K {
        let inv = 1.0 / (d[k] - towards * s[k]);
        s[k] = onwards * inv;
        y[k] = (b[k] - towards * y[k]) * inv;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn steady_dirichlet(pe_global: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
        let mesh = Mesh::uniform(1.0, n);
        let d = 1e-3;
        let v = pe_global * d / mesh.length;
        let mut fl = ElementFluxes::zeros(n);
        for e in 0..n {
            fl.set(e, v, d, 1.0 / mesh.h);
        }
        let zeros = vec![0.0; n + 1];
        let op = Transport::new(&fl, Boundary::Dirichlet(0.0), Boundary::Dirichlet(1.0));
        let mut w = vec![0.0; n + 1];
        let mut s = vec![0.0; n + 1];
        let mut scratch = vec![[0.0]; n + 1];
        op.solve(
            &mesh,
            0.0,
            [&zeros],
            [&zeros],
            [&zeros],
            [&mut w],
            &mut scratch,
        );
        // The fused twisted solve agrees with plain elimination of the assembled system to
        // rounding (an M-matrix: no cancellation, componentwise errors of order N ε).
        let sys = op.system(&mesh, 0.0, &zeros, &zeros, None);
        let mut w2 = vec![0.0; n + 1];
        sys.solve_into(&mut w2, &mut s);
        let tol = 4.0 * n as f64 * f64::EPSILON;
        for (a, b) in w.iter().zip(&w2) {
            assert!((a - b).abs() <= tol * a.abs().max(1e-300), "{a} vs {b}");
        }
        // Exact: (e^{Pe x/L} − 1)/(e^{Pe} − 1), written stably as e^{Pe(x/L−1)}·(1−e^{−Pe x/L})/(1−e^{−Pe}).
        let exact = (0..=n)
            .map(|i| {
                let s = mesh.x(i) / mesh.length;
                if pe_global > 0.0 {
                    (pe_global * (s - 1.0)).exp() * (-(pe_global * s)).exp_m1()
                        / (-pe_global).exp_m1()
                } else {
                    (pe_global * s).exp_m1() / pe_global.exp_m1()
                }
            })
            .collect();
        (w, exact)
    }

    #[test]
    fn nodally_exact_for_constant_coefficients_over_peclet_range() {
        for pe_cell in [1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0, 1e3] {
            for sign in [1.0, -1.0] {
                let n = 20;
                let (w, exact) = steady_dirichlet(sign * pe_cell * n as f64, n);
                for (i, (a, b)) in w.iter().zip(&exact).enumerate() {
                    // Relative to the solution's scale 1 plus a relative bound for tiny values.
                    let err = (a - b).abs();
                    assert!(
                        err <= 1e-12 + 1e-9 * b.abs(),
                        "Pe_h = {}, node {i}: {a} vs {b}",
                        sign * pe_cell
                    );
                    assert!(*a >= 0.0);
                }
            }
        }
    }

    /// Largest nodal error of the stationary advection–diffusion–uptake problem
    /// (v c − D c')' + σ c = 0 on [0, 1] with the smooth exact solution c = e^{λx},
    /// D λ² − v λ − σ = 0 (the root without a layer), Dirichlet data from it at both ends.
    fn uptake_error(v: f64, d: f64, sigma: f64, n: usize) -> f64 {
        let lambda = (v + (v * v + 4.0 * d * sigma).sqrt()) / (2.0 * d);
        let mesh = Mesh::uniform(1.0, n);
        let mut fl = ElementFluxes::zeros(n);
        fl.set_all(1.0 / mesh.h, |_| (v, d));
        let op = Transport::new(
            &fl,
            Boundary::Dirichlet(1.0),
            Boundary::Dirichlet(lambda.exp()),
        );
        let (zeros, uptake) = (vec![0.0; n + 1], vec![sigma; n + 1]);
        let mut w = vec![0.0; n + 1];
        let mut scratch = vec![[0.0]; n + 1];
        op.solve(
            &mesh,
            0.0,
            [&zeros],
            [&uptake],
            [&zeros],
            [&mut w],
            &mut scratch,
        );
        (0..=n).fold(0.0f64, |m, i| {
            m.max((w[i] - (lambda * mesh.x(i)).exp()).abs())
        })
    }

    /// With uptake the exponential fitting is second order in h only while the cell Péclet
    /// number |v| h/D is small; where it is large the flux is the upwind one and the scheme
    /// is first order (uniformly in Pe, never worse). This is why O₂ converges at first order
    /// in h on the perfused k_g2 c_sat presets, whose closed pores give Pe_h ≈ 90 at N = 100.
    #[test]
    fn with_uptake_second_order_at_small_peclet_and_first_order_at_large() {
        let order = |v: f64, d: f64, n: usize| {
            (uptake_error(v, d, 1.0, n) / uptake_error(v, d, 1.0, 2 * n)).log2()
        };
        // Pe_h = 0.02 … 0.005.
        let low = order(-2.0, 1.0, 100);
        assert!((low - 2.0).abs() < 0.02, "{low}");
        // Pe_h = 200 … 50 (flow towards x = 0, as in the perfused cultures).
        let high = order(-2.0, 1e-4, 100);
        assert!((high - 1.0).abs() < 0.05, "{high}");
        // Second order again once the mesh resolves the diffusion: Pe_h = 0.78 … 0.39.
        let resolved = order(-2.0, 1e-4, 25_600);
        assert!((resolved - 2.0).abs() < 0.05, "{resolved}");
    }

    /// [`uptake_error`] under either scheme (`complete`: MODEL.md §6.8's complete flux).
    fn uptake_error_with(v: f64, d: f64, sigma: f64, n: usize, complete: bool) -> f64 {
        // The root of D λ² − v λ − σ = 0 without a layer, for either sign of v.
        let lambda = -2.0 * sigma / (v + v.signum() * (v * v + 4.0 * d * sigma).sqrt());
        let mesh = Mesh::uniform(1.0, n);
        let mut fl = ElementFluxes::zeros(n);
        fl.set_all(1.0 / mesh.h, |_| (v, d));
        let mut cf = CompleteFlux::zeros(n);
        cf.set(&fl, mesh.h, |_| v, v, v);
        let mut op = Transport::new(
            &fl,
            Boundary::Dirichlet(1.0),
            Boundary::Dirichlet(lambda.exp()),
        );
        if complete {
            op = op.with_complete_flux(&cf);
        }
        let (zeros, uptake) = (vec![0.0; n + 1], vec![sigma; n + 1]);
        let mut w = vec![0.0; n + 1];
        let mut scratch = vec![[0.0]; n + 1];
        op.solve(
            &mesh,
            0.0,
            [&zeros],
            [&uptake],
            [&zeros],
            [&mut w],
            &mut scratch,
        );
        (0..=n).fold(0.0f64, |m, i| {
            m.max((w[i] - (lambda * mesh.x(i)).exp()).abs() / lambda.exp().max(1.0))
        })
    }

    /// The exact solution e^{λx} of the constant-coefficient problem, flow either way.
    /// Where one refinement stays in one regime (Pe_h ≤ 0.1: central; Pe_h ≥ 100: the
    /// upwind limit) the observed order of the complete flux is 2 (Scharfetter–Gummel's is 1
    /// at large Pe_h, the test above). In between the error constant grows from the
    /// central one to the upwind one as Pe_h grows, so the observed order of a refinement
    /// at fixed coefficients dips below 2 there, while the error stays below the limits'
    /// C h²: the scheme is uniformly second order (MODEL.md §6.8).
    #[test]
    fn complete_flux_is_second_order_with_uptake_at_every_peclet() {
        let n = 100;
        let h2 = |m: usize| 1.0 / (m * m) as f64;
        for v in [-2.0, 2.0] {
            let error =
                |pe_h: f64, m: usize| uptake_error_with(v, 2.0 / (n as f64 * pe_h), 1.0, m, true);
            let mut bound = 0.0f64;
            for pe_h in [0.01, 0.1, 100.0, 1000.0] {
                let (e1, e2) = (error(pe_h, n), error(pe_h, 2 * n));
                let order = (e1 / e2).log2();
                assert!(
                    order >= 1.9,
                    "Pe_h = {pe_h}, v = {v}: order {order} ({e1:e} {e2:e})"
                );
                bound = bound.max(e1 / h2(n));
                let sg = uptake_error_with(v, 2.0 / (n as f64 * pe_h), 1.0, n, false);
                assert!(
                    pe_h < 1.0 || e1 < sg / 20.0,
                    "Pe_h = {pe_h}: {e1:e} vs SG {sg:e}"
                );
            }
            for pe_h in [0.3, 1.0, 3.0, 10.0, 30.0] {
                for m in [n, 2 * n, 4 * n] {
                    let e = error(pe_h, m);
                    assert!(e <= bound * h2(m), "Pe_h = {pe_h}, N = {m}: {e:e}");
                }
            }
        }
    }

    /// A manufactured steady problem with the velocity varying 15-fold across the domain
    /// towards an advective wall at x = 0 (as in the perfused cultures): v(x) =
    /// −V (1 + 14 x²), σ(x) = 1 + x, c(x) = 1 + cos(πx)/2 (c′(0) = 0, so the wall flux is
    /// v(0) c(0)); the source is (v c − D c′)′ + σ c. Returns the largest nodal error of c
    /// and the errors of J(0) and J(L), each relative to its exact value's scale.
    fn manufactured(d: f64, n: usize, complete: bool, inv_dt: f64) -> [f64; 3] {
        use std::f64::consts::PI;
        let big_v = 1.0;
        let v = |x: f64| -big_v * (1.0 + 14.0 * x * x);
        let dv = |x: f64| -big_v * 28.0 * x;
        let c = |x: f64| 1.0 + 0.5 * (PI * x).cos();
        let dc = |x: f64| -0.5 * PI * (PI * x).sin();
        let ddc = |x: f64| -0.5 * PI * PI * (PI * x).cos();
        let sig = |x: f64| 1.0 + x;
        let src = |x: f64| dv(x) * c(x) + v(x) * dc(x) - d * ddc(x) + sig(x) * c(x);
        let mesh = Mesh::uniform(1.0, n);
        let mut fl = ElementFluxes::zeros(n);
        let ve = |e: usize| v(mesh.x(e) + 0.5 * mesh.h);
        fl.set_all(1.0 / mesh.h, |e| (ve(e), d));
        let mut cf = CompleteFlux::zeros(n);
        cf.set(&fl, mesh.h, ve, v(0.0), v(1.0));
        let mut op = Transport::new(&fl, Boundary::Advective, Boundary::Dirichlet(c(1.0)));
        if complete {
            op = op.with_complete_flux(&cf);
        }
        // The old values are the exact ones: the steady solution is the step's too.
        let old: Vec<f64> = (0..=n).map(|i| c(mesh.x(i))).collect();
        let sigma: Vec<f64> = (0..=n).map(|i| sig(mesh.x(i))).collect();
        let source: Vec<f64> = (0..=n).map(|i| src(mesh.x(i))).collect();
        let mut w = vec![0.0; n + 1];
        let mut scratch = vec![[0.0]; n + 1];
        op.solve(
            &mesh,
            inv_dt,
            [&old],
            [&sigma],
            [&source],
            [&mut w],
            &mut scratch,
        );
        let err = (0..=n).fold(0.0f64, |m, i| m.max((w[i] - old[i]).abs()));
        let [j0, jl] = op.end_fluxes(&mesh, inv_dt, &old, &sigma, Some(&source), &w);
        let exact = |x: f64| v(x) * c(x) - d * dc(x);
        [
            err,
            (j0 - exact(0.0)).abs() / exact(0.0).abs(),
            (jl - exact(1.0)).abs() / exact(1.0).abs(),
        ]
    }

    /// The manufactured problem at Pe_h = |v(0)| h/D of 0.01, 100 and 1 000 (the velocity
    /// is up to 15 times that elsewhere, so Pe_h = 0.1 … 1 is the transition of the test
    /// above), steady and with a step of 1/50: the
    /// complete flux is second order in c and in the wall flux J(0) (with the step, once
    /// h κ/|v| is small: N = 200 → 400), Scharfetter–Gummel first order in c once
    /// Pe_h ≫ 1. J(L), at the Dirichlet inflow under steep compression (v′(L) = −28 V),
    /// is first order at large Pe_h but 1e-7 of J(L) or less: the known limit of MODEL.md §6.8.
    #[test]
    fn complete_flux_is_second_order_with_varying_velocity_and_source() {
        let n = 100;
        for pe_h in [0.01, 100.0, 1000.0] {
            let d = 1.0 / (n as f64 * pe_h);
            for (inv_dt, m) in [(0.0, n), (50.0, 2 * n)] {
                let (a, b) = (
                    manufactured(d, m, true, inv_dt),
                    manufactured(d, 2 * m, true, inv_dt),
                );
                for (k, what) in ["c", "J(0)"].iter().enumerate() {
                    let order = (a[k] / b[k]).log2();
                    assert!(
                        order >= 1.9,
                        "Pe_h = {pe_h}, 1/Δt = {inv_dt}: {what} order {order} ({:e} {:e})",
                        a[k],
                        b[k]
                    );
                }
                assert!(pe_h < 1.0 || a[2] < 1e-7, "J(L) {:e}", a[2]);
            }
            let sg =
                (manufactured(d, n, false, 0.0)[0] / manufactured(d, 2 * n, false, 0.0)[0]).log2();
            assert!(pe_h < 1.0 || sg < 1.3, "SG order {sg}");
        }
    }

    /// The complete flux's fused solve is the elimination of its assembled system, and
    /// every advective or closed end flux is the boundary flux itself.
    #[test]
    fn complete_flux_solve_matches_its_system_and_its_end_fluxes() {
        let n = 13;
        let mesh = Mesh::uniform(0.1, n);
        let mut fl = ElementFluxes::zeros(n);
        let ve = |e: usize| 1e-3 * ((e as f64) - 6.5);
        fl.set_all(1.0 / mesh.h, |e| (ve(e), 1e-6 * (1.0 + 0.1 * e as f64)));
        let mut cf = CompleteFlux::zeros(n);
        cf.set(&fl, mesh.h, ve, -7e-3, 7e-3);
        let old: Vec<f64> = (0..=n).map(|i| 1.0 + 0.3 * (i as f64).sin()).collect();
        let sigma: Vec<f64> = (0..=n).map(|i| 1e-3 * i as f64).collect();
        let source = vec![1e-4; n + 1];
        let stretch: Vec<f64> = (0..n).map(|e| 1.0 + 0.05 * (e as f64).cos()).collect();
        let mut mass = LumpedMass::zeros(n + 1);
        mass.set_from_stretches(mesh.h, &stretch, &vec![1.0; n]);
        for (left, right) in [
            (Boundary::Advective, Boundary::Dirichlet(2.0)),
            (Boundary::Closed, Boundary::Advective),
            (Boundary::Dirichlet(0.5), Boundary::Moving(3e-3)),
        ] {
            for lumped in [false, true] {
                let mut op = Transport::new(&fl, left, right).with_complete_flux(&cf);
                if lumped {
                    op = op.with_mass(&mass);
                }
                let mut w = vec![0.0; n + 1];
                let mut scratch = vec![[0.0]; n + 1];
                op.solve(
                    &mesh,
                    0.1,
                    [&old],
                    [&sigma],
                    [&source],
                    [&mut w],
                    &mut scratch,
                );
                let sys = op.system(&mesh, 0.1, &old, &sigma, Some(&source));
                let (mut plain, mut s) = (vec![0.0; n + 1], vec![0.0; n + 1]);
                sys.solve_into(&mut plain, &mut s);
                // The fused path of `solve_one` solves the same system.
                let mut fused = vec![0.0; n + 1];
                op.solve_one(&mesh, 0.1, &old, &sigma, &source, &mut fused, &mut scratch);
                for i in 0..=n {
                    assert!(
                        (w[i] - plain[i]).abs() <= 1e-13 * plain[i].abs(),
                        "{left:?} {i}: {} vs {}",
                        w[i],
                        plain[i]
                    );
                    assert!(
                        (fused[i] - plain[i]).abs() <= 1e-12 * plain[i].abs(),
                        "{left:?} {right:?} lumped {lumped} {i}: fused {} vs {}",
                        fused[i],
                        plain[i]
                    );
                    assert!(w[i] > 0.0);
                }
                let [j0, jl] = op.end_fluxes(&mesh, 0.1, &old, &sigma, Some(&source), &w);
                let expect0 = match left {
                    Boundary::Advective => Some(cf.left_velocity * w[0]),
                    Boundary::Closed => Some(0.0),
                    _ => None,
                };
                let expect_l = match right {
                    Boundary::Advective => Some(cf.right_velocity * w[n]),
                    Boundary::Moving(v) => Some(v * w[n]),
                    _ => None,
                };
                for (j, e) in [(j0, expect0), (jl, expect_l)] {
                    if let Some(e) = e {
                        assert!((j - e).abs() < 1e-14, "{left:?} {right:?}: {j} vs {e}");
                    }
                }
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(400))]

        /// Over random meshes, velocities (cell Péclet numbers up to 1e4 either way, nodal
        /// end velocities that differ from the adjacent element's), diffusivities, uptake,
        /// steps, lumped masses and old values, the complete-flux solve is non-negative for
        /// non-negative data; with a uniform velocity, an advective wall, no uptake and no
        /// source it makes no new extrema: every value lies within the old values and the
        /// boundary value.
        #[test]
        fn complete_flux_is_positive_and_makes_no_new_extrema(
            n in 2usize..40,
            log_d in -9.0f64..-2.0,
            pe in proptest::collection::vec(-1e4f64..1e4, 40),
            wall in -3.0f64..3.0,
            log_inv_dt in -7.0f64..2.0,
            steady in proptest::bool::ANY,
            sigma in proptest::collection::vec(0.0f64..1e-2, 41),
            old in proptest::collection::vec(0.0f64..1.0, 41),
            stretch in proptest::collection::vec(0.5f64..2.0, 40),
            lumped in proptest::bool::ANY,
            closed in proptest::bool::ANY,
            c_ext in 0.0f64..1.0,
        ) {
            let mesh = Mesh::uniform(0.1, n);
            let d = 10f64.powf(log_d);
            let inv_dt = if steady { 0.0 } else { 10f64.powf(log_inv_dt) };
            let sigma: Vec<f64> = sigma[..=n].iter().map(|s| if steady { s + 1e-6 } else { *s }).collect();
            let old = &old[..=n];
            let left = if closed { Boundary::Closed } else { Boundary::Advective };
            let mut mass = LumpedMass::zeros(n + 1);
            mass.set_from_stretches(mesh.h, &stretch[..n], &vec![1.0; n]);
            let zeros = vec![0.0; n + 1];
            for uniform in [false, true] {
                let ve = |e: usize| if uniform { pe[0] } else { pe[e] } * d / mesh.h;
                let mut fl = ElementFluxes::zeros(n);
                fl.set_all(1.0 / mesh.h, |e| (ve(e), d));
                let mut cf = CompleteFlux::zeros(n);
                let (v_left, v_right) = if uniform {
                    (ve(0), ve(0))
                } else {
                    (ve(0) * wall, ve(n - 1) * (1.0 + 0.3 * wall))
                };
                cf.set(&fl, mesh.h, ve, v_left, v_right);
                let mut op = Transport::new(&fl, left, Boundary::Dirichlet(c_ext))
                    .with_complete_flux(&cf);
                if lumped && !uniform {
                    op = op.with_mass(&mass);
                }
                let sig = if uniform && !steady { &zeros } else { &sigma };
                let mut w = vec![0.0; n + 1];
                let mut scratch = vec![[0.0]; n + 1];
                op.solve(&mesh, inv_dt, [old], [sig], [&zeros], [&mut w], &mut scratch);
                for (i, &x) in w.iter().enumerate() {
                    proptest::prop_assert!(x >= 0.0 && x.is_finite(), "node {i}: {x} ({w:?})");
                }
                let mut fused = vec![0.0; n + 1];
                op.solve_one(&mesh, inv_dt, old, sig, &zeros, &mut fused, &mut scratch);
                for (i, &x) in fused.iter().enumerate() {
                    proptest::prop_assert!(x >= 0.0 && x.is_finite(), "fused node {i}: {x}");
                }
                if uniform && !steady {
                    let lo = old.iter().copied().fold(c_ext, f64::min);
                    let hi = old.iter().copied().fold(c_ext, f64::max);
                    // An advective wall keeps a constant a solution (a closed one with
                    // flow piles the solute up against it, MODEL.md §3).
                    if !closed {
                        for (i, &x) in w.iter().enumerate() {
                            // Rounding, amplified by the flux-to-mass ratio |v| Δt/h.
                            let ratio = 1.0 + ve(0).abs() / (mesh.h * inv_dt);
                            let tol = 1e-14 * ratio * hi.max(1e-300);
                            proptest::prop_assert!(
                                x >= lo - tol && x <= hi + tol,
                                "node {i}: {x} outside [{lo}, {hi}]"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn strong_advection_stays_positive_and_conservative() {
        // Transient pulse advected towards a closed-advective outflow boundary at Pe_h = 1e3.
        let n = 50;
        let mesh = Mesh::uniform(1.0, n);
        let d = 1e-6;
        let v = 1e3 * d / mesh.h;
        let mut fl = ElementFluxes::zeros(n);
        for e in 0..n {
            fl.set(e, v, d, 1.0 / mesh.h);
        }
        let mut w: Vec<f64> = (0..=n).map(|i| if i == 5 { 1.0 } else { 0.0 }).collect();
        let zeros = vec![0.0; n + 1];
        let op = Transport::new(&fl, Boundary::Closed, Boundary::Closed);
        let mut next = vec![0.0; n + 1];
        let mut s = vec![[0.0]; n + 1];
        let dt = 0.5 * mesh.h / v;
        let mass0: f64 = (0..=n).map(|i| mesh.control_volume(i) * w[i]).sum();
        for _ in 0..40 {
            op.solve(
                &mesh,
                1.0 / dt,
                [&w],
                [&zeros],
                [&zeros],
                [&mut next],
                &mut s,
            );
            std::mem::swap(&mut w, &mut next);
            assert!(w.iter().all(|&x| x >= 0.0), "{w:?}");
        }
        let mass: f64 = (0..=n).map(|i| mesh.control_volume(i) * w[i]).sum();
        assert!((mass - mass0).abs() < 1e-12 * mass0, "{mass} vs {mass0}");
    }

    #[test]
    fn advective_boundaries_are_conservative() {
        // Summing the rows telescopes the interior fluxes: Σ_i (A w)_i = J(L) − J(0)
        // = v (w_N − w_0) for advective ends, for every w and every Péclet number.
        let n = 10;
        let mesh = Mesh::uniform(1.0, n);
        for (v, d) in [(-0.3, 0.05), (0.3, 0.05), (-30.0, 1e-4), (30.0, 1e-4)] {
            let mut fl = ElementFluxes::zeros(n);
            for e in 0..n {
                fl.set(e, v, d, 1.0 / mesh.h);
            }
            let w: Vec<f64> = (0..=n).map(|i| 1.0 + (i as f64 * 0.7).sin()).collect();
            let zeros = vec![0.0; n + 1];
            let op = Transport::new(&fl, Boundary::Advective, Boundary::Advective);
            let sys = op.system(&mesh, 0.0, &zeros, &zeros, None);
            let total: f64 = sys.apply(&w).iter().sum();
            let expected = v * (w[n] - w[0]);
            assert!(
                (total - expected).abs() < 1e-12,
                "{v}: {total} vs {expected}"
            );
        }
    }

    #[test]
    fn twisted_elimination_on_small_and_odd_meshes() {
        // The meeting row and the uneven halves: N = 2 (no interior sweep), 3, 4, 5, 7.
        for n in [2, 3, 4, 5, 7] {
            let mesh = Mesh::uniform(0.1, n);
            let mut fl = ElementFluxes::zeros(n);
            for e in 0..n {
                fl.set(e, 2e-3 * (e as f64 - 1.5), 1e-4, 1.0 / mesh.h);
            }
            let old: Vec<f64> = (0..=n).map(|i| 1.0 + 0.3 * (i as f64).sin()).collect();
            let sigma: Vec<f64> = (0..=n).map(|i| 1e-3 * i as f64).collect();
            let source = vec![1e-4; n + 1];
            for (left, right) in [
                (Boundary::Advective, Boundary::Dirichlet(2.0)),
                (Boundary::Closed, Boundary::Advective),
            ] {
                let op = Transport::new(&fl, left, right);
                let mut w = vec![0.0; n + 1];
                let mut scratch = vec![[0.0]; n + 1];
                op.solve(
                    &mesh,
                    0.1,
                    [&old],
                    [&sigma],
                    [&source],
                    [&mut w],
                    &mut scratch,
                );
                let sys = op.system(&mesh, 0.1, &old, &sigma, Some(&source));
                let (mut plain, mut s) = (vec![0.0; n + 1], vec![0.0; n + 1]);
                sys.solve_into(&mut plain, &mut s);
                for i in 0..=n {
                    assert!(
                        (w[i] - plain[i]).abs() <= 1e-14 * plain[i].abs(),
                        "n={n} {i}"
                    );
                }
            }
        }
    }

    #[test]
    fn set_all_is_set_per_element_bit_for_bit() {
        let n = 40;
        let inv_h = 1.0 / 2.5e-3;
        // Weak advection everywhere (the vectorised pass alone), then one element with a
        // strong Péclet number (the exact pass), then a NaN velocity.
        for (v_strong, at) in [(0.0, 0), (3e-5, 17), (f64::NAN, 3)] {
            let vd = |e: usize| {
                let v = if e == at && v_strong != 0.0 {
                    v_strong
                } else {
                    1e-9 * (e as f64 - 20.0)
                };
                (v, 1e-8 * (1.0 + 0.1 * e as f64))
            };
            let mut all = ElementFluxes::zeros(n);
            all.set_all(inv_h, vd);
            let mut one = ElementFluxes::zeros(n);
            for e in 0..n {
                let (v, d) = vd(e);
                one.set(e, v, d, inv_h);
            }
            for e in 0..n {
                assert_eq!(
                    all.left[e].to_bits(),
                    one.left[e].to_bits(),
                    "{v_strong} {e}"
                );
                assert_eq!(
                    all.right[e].to_bits(),
                    one.right[e].to_bits(),
                    "{v_strong} {e}"
                );
            }
        }
    }

    #[test]
    fn batched_species_match_one_at_a_time_and_the_assembled_system() {
        let n = 30;
        let mesh = Mesh::uniform(0.1, n);
        let mut fl = ElementFluxes::zeros(n);
        for e in 0..n {
            fl.set(
                e,
                1e-6 * ((e as f64) - 12.0),
                1e-9 * (1.0 + e as f64),
                mesh.h,
            );
        }
        let op = Transport::new(&fl, Boundary::Advective, Boundary::Advective);
        let old: [Vec<f64>; 3] = std::array::from_fn(|k| {
            (0..=n)
                .map(|i| (k + 1) as f64 * 1e-3 * (1.0 + (i as f64).cos()))
                .collect()
        });
        let sigma: [Vec<f64>; 3] = std::array::from_fn(|k| vec![1e-6 * k as f64; n + 1]);
        let source: [Vec<f64>; 3] = std::array::from_fn(|k| vec![1e-9 * (2 - k) as f64; n + 1]);
        let mut batch: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; n + 1]);
        let mut scratch = vec![[0.0; 3]; n + 1];
        let [b0, b1, b2] = &mut batch;
        op.solve(
            &mesh,
            1.0 / 3600.0,
            [&old[0], &old[1], &old[2]],
            [&sigma[0], &sigma[1], &sigma[2]],
            [&source[0], &source[1], &source[2]],
            [b0, b1, b2],
            &mut scratch,
        );
        for k in 0..3 {
            let sys = op.system(&mesh, 1.0 / 3600.0, &old[k], &sigma[k], Some(&source[k]));
            let mut single = vec![0.0; n + 1];
            let mut s = vec![0.0; n + 1];
            sys.solve_into(&mut single, &mut s);
            for i in 0..=n {
                assert!(
                    (batch[k][i] - single[i]).abs() <= 1e-14 * single[i].abs(),
                    "{k} {i}"
                );
                assert!(batch[k][i] > 0.0);
            }
        }
    }
}
