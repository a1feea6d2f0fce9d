//! Exponentially fitted (Scharfetter–Gummel) finite volumes for
//! ∂w/∂t + ∂J/∂x + σ w = f, J = v w − D ∂w/∂x (MODEL.md §6, steps 2 and 3).

use super::bernoulli::bernoulli;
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
}

impl ElementFluxes {
    /// Storage for `elements` elements.
    pub fn zeros(elements: usize) -> Self {
        Self {
            left: vec![0.0; elements],
            right: vec![0.0; elements],
        }
    }

    /// Sets element `e` from its velocity v (cm/s) and diffusivity D (cm²/s) on a mesh of size h.
    /// One exponential per element: B(−Pe) = B(Pe) + Pe.
    #[inline]
    pub fn set(&mut self, e: usize, v: f64, d: f64, h: f64) {
        let d_over_h = d / h;
        let pe = v * h / d;
        let b = bernoulli(pe);
        self.right[e] = d_over_h * b;
        // B(−Pe) = B(Pe) + Pe, so (D/h) B(−Pe) = (D/h) B(Pe) + v.
        self.left[e] = self.right[e] + v;
        if pe < -1.0 {
            // For strong negative Pe, B(Pe) + Pe loses digits; evaluate directly.
            self.left[e] = d_over_h * bernoulli(-pe);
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
}

/// Assembles the backward-Euler Scharfetter–Gummel system with lumped mass and reaction:
///
/// |M_i| [ (w_i − w_iⁿ) Δt⁻¹ + σ_i w_i − f_i ] + J_{e right of i} − J_{e left of i} = 0
///
/// with |M_i| = h (h/2 at the ends). `inv_dt` = 0 gives the stationary problem.
/// `source` = `None` means f = 0.
#[allow(clippy::too_many_arguments)]
pub fn assemble(
    sys: &mut Tridiagonal,
    mesh: &Mesh,
    fluxes: &ElementFluxes,
    inv_dt: f64,
    old: &[f64],
    sigma: &[f64],
    source: Option<&[f64]>,
    left: Boundary,
    right: Boundary,
) {
    let n = mesh.elements;
    for i in 0..=n {
        let m = mesh.control_volume(i);
        let f = source.map_or(0.0, |s| s[i]);
        sys.diag[i] = m * (inv_dt + sigma[i]);
        sys.rhs[i] = m * (inv_dt * old[i] + f);
        sys.lower[i] = 0.0;
        sys.upper[i] = 0.0;
        if i < n {
            // + J_e, e = i (right of node i); at i = 0 together with − J(0) below.
            sys.upper[i] = -fluxes.right[i];
            if i > 0 {
                sys.diag[i] += fluxes.left[i];
            }
        }
        if i > 0 {
            // − J_e, e = i − 1 (left of node i); at i = N together with + J(L) below.
            sys.lower[i] = -fluxes.left[i - 1];
            if i < n {
                sys.diag[i] += fluxes.right[i - 1];
            }
        }
    }
    // Node 0: + J_0 − J(0). J_0 contributes left[0] on w_0.
    match left {
        Boundary::Dirichlet(value) => dirichlet(sys, 0, value),
        // J(0) = v_0 w_0: (D/h)B(−Pe) − v = (D/h)B(Pe), taken exactly.
        Boundary::Advective => sys.diag[0] += fluxes.right[0],
        Boundary::Closed => sys.diag[0] += fluxes.left[0],
    }
    // Node N: + J(L) − J_{N−1}. J_{N−1} contributes right[N−1] on w_N.
    match right {
        Boundary::Dirichlet(value) => dirichlet(sys, n, value),
        // J(L) = v w_N: v + (D/h)B(Pe) = (D/h)B(−Pe), taken exactly.
        Boundary::Advective => sys.diag[n] += fluxes.left[n - 1],
        Boundary::Closed => sys.diag[n] += fluxes.right[n - 1],
    }
}

fn dirichlet(sys: &mut Tridiagonal, i: usize, value: f64) {
    sys.diag[i] = 1.0;
    sys.lower[i] = 0.0;
    sys.upper[i] = 0.0;
    sys.rhs[i] = value;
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
            fl.set(e, v, d, mesh.h);
        }
        let zeros = vec![0.0; n + 1];
        let mut sys = Tridiagonal::zeros(n + 1);
        assemble(
            &mut sys,
            &mesh,
            &fl,
            0.0,
            &zeros,
            &zeros,
            None,
            Boundary::Dirichlet(0.0),
            Boundary::Dirichlet(1.0),
        );
        let mut w = vec![0.0; n + 1];
        let mut s = vec![0.0; n + 1];
        sys.solve_into(&mut w, &mut s);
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

    #[test]
    fn strong_advection_stays_positive_and_conservative() {
        // Transient pulse advected towards a closed-advective outflow boundary at Pe_h = 1e3.
        let n = 50;
        let mesh = Mesh::uniform(1.0, n);
        let d = 1e-6;
        let v = 1e3 * d / mesh.h;
        let mut fl = ElementFluxes::zeros(n);
        for e in 0..n {
            fl.set(e, v, d, mesh.h);
        }
        let mut w: Vec<f64> = (0..=n).map(|i| if i == 5 { 1.0 } else { 0.0 }).collect();
        let zeros = vec![0.0; n + 1];
        let mut sys = Tridiagonal::zeros(n + 1);
        let mut next = vec![0.0; n + 1];
        let mut s = vec![0.0; n + 1];
        let dt = 0.5 * mesh.h / v;
        let mass0: f64 = (0..=n).map(|i| mesh.control_volume(i) * w[i]).sum();
        for _ in 0..40 {
            assemble(
                &mut sys,
                &mesh,
                &fl,
                1.0 / dt,
                &w,
                &zeros,
                None,
                Boundary::Closed,
                Boundary::Closed,
            );
            sys.solve_into(&mut next, &mut s);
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
                fl.set(e, v, d, mesh.h);
            }
            let w: Vec<f64> = (0..=n).map(|i| 1.0 + (i as f64 * 0.7).sin()).collect();
            let zeros = vec![0.0; n + 1];
            let mut sys = Tridiagonal::zeros(n + 1);
            assemble(
                &mut sys,
                &mesh,
                &fl,
                0.0,
                &zeros,
                &zeros,
                None,
                Boundary::Advective,
                Boundary::Advective,
            );
            let total: f64 = sys.apply(&w).iter().sum();
            let expected = v * (w[n] - w[0]);
            assert!(
                (total - expected).abs() < 1e-12,
                "{v}: {total} vs {expected}"
            );
        }
    }
}
