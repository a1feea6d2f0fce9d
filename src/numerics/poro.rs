//! The P1–P1 Galerkin (u, p) system of MODEL.md §6 step 1:
//!
//! ∫ H_A φ_s u' w' − ∫ p w' = ∫ G w' + T_b w(L)
//! −∫ u' q − Δt ∫ K p' q' = −∫ (uⁿ)' q + Δt V(L) q(L)      (V(L) = −V_b by default)
//!
//! for all P1 w, q vanishing at x = 0 (u(0) = 0, p(0) = 0). Interleaving (u_i, p_i),
//! i = 1..=N, gives a symmetric block-tridiagonal matrix with 2×2 quasi-definite blocks
//! ([[a, b], [b, −c]] with a, c > 0), [`BlockSystem`]. [`SparseLu`] solves it with faer's
//! general sparse LU. [`Condensed`] (the default) eliminates u exactly, element by
//! element, and solves the remaining positive definite tridiagonal system for p; the
//! sparse LU is its oracle.

use super::mesh::Mesh;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{Argsort, Pair, SparseColMat, SymbolicSparseColMat};
use faer::{Mat, MatMut};
use nalgebra::{Matrix2, Vector2};
use std::fmt;

/// Element-wise coefficients of the (u, p) system, each from the element means of φ.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PoroCoefficients {
    /// H_A φ_s,e, dyne/cm².
    pub stiffness: Vec<f64>,
    /// K_e = K(φ_fl,e), cm³ s/g.
    pub permeability: Vec<f64>,
    /// G_e, growth stress, dyne/cm².
    pub growth_stress: Vec<f64>,
}

impl PoroCoefficients {
    /// Storage for `elements` elements.
    pub fn zeros(elements: usize) -> Self {
        Self {
            stiffness: vec![0.0; elements],
            permeability: vec![0.0; elements],
            growth_stress: vec![0.0; elements],
        }
    }
}

/// Loads and the previous displacement: everything of the (u, p) system besides the coefficients.
#[derive(Debug, Clone, Copy)]
pub struct PoroLoads<'a> {
    /// Δt, s.
    pub dt: f64,
    /// T_b, traction at x = L, dyne/cm².
    pub traction: f64,
    /// V(L), Darcy flux at x = L, cm/s.
    pub darcy_flux_at_l: f64,
    /// uⁿ at every node, cm.
    pub u_old: &'a [f64],
}

/// The assembled system: block row j couples (u_{j+1}, p_{j+1}) to its neighbours.
/// The lower blocks are the transposes of `upper`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BlockSystem {
    /// `diag[j]` couples block row j to itself.
    pub diag: Vec<Matrix2<f64>>,
    /// `upper[j]` couples block row j to block column j + 1.
    pub upper: Vec<Matrix2<f64>>,
    /// Right-hand side of each block row (u row, p row).
    pub rhs: Vec<Vector2<f64>>,
}

/// The block rows of the (u, p) system, computed one at a time from the element
/// coefficients: the single definition behind [`BlockSystem::assemble`] and
/// the element terms of [`Condensed`].
struct Rows<'a> {
    n: usize,
    inv_h: f64,
    stiff: &'a [f64],
    perm: &'a [f64],
    growth: &'a [f64],
    u_old: &'a [f64],
    dt: f64,
    traction: f64,
    darcy_flux_at_l: f64,
}

impl<'a> Rows<'a> {
    fn new(mesh: &Mesh, coef: &'a PoroCoefficients, loads: &PoroLoads<'a>) -> Self {
        let n = mesh.elements;
        Self {
            n,
            inv_h: 1.0 / mesh.h,
            stiff: &coef.stiffness[..n],
            perm: &coef.permeability[..n],
            growth: &coef.growth_stress[..n],
            u_old: &loads.u_old[..=n],
            dt: loads.dt,
            traction: loads.traction,
            darcy_flux_at_l: loads.darcy_flux_at_l,
        }
    }

    /// (diagonal block, upper block, right-hand side) of block row j (node j+1).
    #[inline(always)]
    fn row(&self, j: usize) -> (Matrix2<f64>, Matrix2<f64>, Vector2<f64>) {
        let (stiff, perm, growth, u_old, inv_h) =
            (self.stiff, self.perm, self.growth, self.u_old, self.inv_h);
        // Block row j is node j+1: elements j (on its left) and j+1 (on its right).
        let (a_l, k_l) = (stiff[j] * inv_h, self.dt * perm[j] * inv_h);
        let du_l = u_old[j + 1] - u_old[j];
        let mut d = Matrix2::new(a_l, -0.5, -0.5, -k_l);
        let mut b = Vector2::new(growth[j], -0.5 * du_l);
        let upper;
        if j + 1 < self.n {
            let e = j + 1;
            let (a_r, k_r) = (stiff[e] * inv_h, self.dt * perm[e] * inv_h);
            let du_r = u_old[e + 1] - u_old[e];
            d += Matrix2::new(a_r, 0.5, 0.5, -k_r);
            b += Vector2::new(-growth[e], -0.5 * du_r);
            upper = Matrix2::new(-a_r, 0.5, -0.5, k_r);
        } else {
            upper = Matrix2::zeros();
            b += Vector2::new(self.traction, self.dt * self.darcy_flux_at_l);
        }
        (d, upper, b)
    }
}

impl BlockSystem {
    /// Storage for a mesh of `elements` elements (N unknown nodes).
    pub fn zeros(elements: usize) -> Self {
        Self {
            diag: vec![Matrix2::zeros(); elements],
            upper: vec![Matrix2::zeros(); elements],
            rhs: vec![Vector2::zeros(); elements],
        }
    }

    /// Assembles the system of MODEL.md §6 step 1 (see the module documentation).
    ///
    /// Element e joins nodes e and e+1 (block rows e−1 and e) with the local matrix on
    /// (u_e, p_e, u_{e+1}, p_{e+1})
    /// `[a, 1/2, −a, 1/2; 1/2, −k, −1/2, k; −a, −1/2, a, −1/2; 1/2, k, −1/2, −k]`,
    /// a = H_A φ_s,e / h, k = Δt K_e / h, and load vector (−G_e, −Δuⁿ_e/2, G_e, −Δuⁿ_e/2).
    pub fn assemble(&mut self, mesh: &Mesh, coef: &PoroCoefficients, loads: &PoroLoads<'_>) {
        let n = mesh.elements;
        let (diag, upper, rhs) = (
            &mut self.diag[..n],
            &mut self.upper[..n],
            &mut self.rhs[..n],
        );
        let rows = Rows::new(mesh, coef, loads);
        for j in 0..n {
            (diag[j], upper[j], rhs[j]) = rows.row(j);
        }
    }

    /// y = A x on interleaved block vectors, for residual checks.
    pub fn apply(&self, x: &[Vector2<f64>]) -> Vec<Vector2<f64>> {
        let n = self.diag.len();
        (0..n)
            .map(|j| {
                let mut y = self.diag[j] * x[j];
                if j + 1 < n {
                    y += self.upper[j] * x[j + 1];
                }
                if j > 0 {
                    y += self.upper[j - 1].transpose() * x[j - 1];
                }
                y
            })
            .collect()
    }
}

/// A (u, p) solve failed: the system is singular (a zero or non-finite pivot).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("singular (u, p) system{}: {detail}", node.map_or(String::new(), |i| format!(" at node {i}")))]
pub struct SingularSystem {
    /// Node index (1..=N) where elimination broke down, if known.
    pub node: Option<usize>,
    /// What broke down.
    pub detail: String,
}

/// The (u, p) system condensed onto p alone and solved by a twisted elimination.
///
/// The u rows of the Galerkin system say that the element stress is the same in every
/// element, H_A φ_s,e u'_e − p̄_e − G_e = T_b (p̄_e the element mean of p), so
/// δu_e = u_{e+1} − u_e = m_e (β_e + p̄_e) with m_e = h / (H_A φ_s,e), β_e = T_b + G_e.
/// Putting this into the p rows leaves a symmetric positive definite tridiagonal system
/// for p_1..p_N, the sum of the element matrices `[α_e, γ_e; γ_e, α_e]`,
/// α_e = k_e + m_e/4, γ_e = m_e/4 − k_e, k_e = Δt K_e / h (eigenvalues 2 k_e and m_e/2),
/// with the element load c_e = (δuⁿ_e − m_e β_e)/2 on both nodes and −Δt V(L) on node N.
/// It is the block system of [`BlockSystem::assemble`] with u eliminated exactly, so
/// [`SparseLu`] on that system is its oracle.
///
/// The elimination runs from both ends at once and meets in the middle (a twisted
/// factorisation): two independent dependency chains of N/2 rows instead of one of N.
/// The carried pivots use α_e² − γ_e² = k_e m_e, so that no pivot is formed as a
/// difference of nearly equal numbers. Then u follows from the strains by a running sum
/// from u_0 = 0.
#[derive(Debug, Clone, Default)]
pub struct Condensed {
    /// Back substitution p_i = `offset[i]` − `coupling[i]` p_j, with j = i + 1 above the
    /// meeting node and j = i − 1 below it.
    offset: Vec<f64>,
    coupling: Vec<f64>,
    /// The elements' terms, one array each (a structure of arrays: computed in one pass
    /// that vectorises, before the eliminations read them).
    alpha: Vec<f64>,
    gamma: Vec<f64>,
    km: Vec<f64>,
    load: Vec<f64>,
    /// m_e = h / (H_A φ_s,e) per element, cm³/dyne.
    compliance: Vec<f64>,
}

/// Element e of the condensed system.
#[derive(Debug, Clone, Copy)]
struct CondensedElement {
    /// α_e = k_e + m_e/4.
    alpha: f64,
    /// γ_e = m_e/4 − k_e.
    gamma: f64,
    /// k_e m_e = α_e² − γ_e².
    km: f64,
    /// c_e = (δuⁿ_e − m_e β_e)/2.
    load: f64,
}

impl CondensedElement {
    /// Eliminates a node whose other elements are condensed into `carry` = (pivot part,
    /// right-hand side part), with this element joining it to the next node: returns its
    /// back-substitution row (offset, coupling) and updates `carry` for the next node.
    /// `pivots` turns false on a pivot that is not positive and finite.
    #[inline(always)]
    fn eliminate(&self, carry: &mut (f64, f64), pivots: &mut bool) -> (f64, f64) {
        let d = carry.0 + self.alpha;
        *pivots &= d > 0.0 && d < f64::INFINITY;
        let inv = 1.0 / d;
        let offset = (carry.1 + self.load) * inv;
        *carry = (
            (self.alpha * carry.0 + self.km) * inv,
            self.load - self.gamma * offset,
        );
        (offset, self.gamma * inv)
    }
}

impl Rows<'_> {
    /// Element e of [`Condensed`], from the same coefficients as the block rows, with its
    /// compliance m_e.
    #[inline(always)]
    fn condensed(&self, h: f64, e: usize) -> (CondensedElement, f64) {
        let m = h / self.stiff[e];
        let k = self.dt * self.perm[e] * self.inv_h;
        let beta = self.traction + self.growth[e];
        let element = CondensedElement {
            alpha: k + 0.25 * m,
            gamma: 0.25 * m - k,
            km: k * m,
            load: 0.5 * ((self.u_old[e + 1] - self.u_old[e]) - m * beta),
        };
        (element, m)
    }
}

impl Condensed {
    /// Workspace for `elements` elements.
    pub fn new(elements: usize) -> Self {
        Self {
            offset: vec![0.0; elements + 1],
            coupling: vec![0.0; elements + 1],
            alpha: vec![0.0; elements],
            gamma: vec![0.0; elements],
            km: vec![0.0; elements],
            load: vec![0.0; elements],
            compliance: vec![0.0; elements],
        }
    }

    /// Solves the system of MODEL.md §6 step 1 (see [`Condensed`]) for nodal u and p
    /// (length N + 1, with u_0 = p_0 = 0).
    pub fn solve(
        &mut self,
        mesh: &Mesh,
        coef: &PoroCoefficients,
        loads: &PoroLoads<'_>,
        u: &mut [f64],
        p: &mut [f64],
    ) -> Result<(), SingularSystem> {
        self.solve_pressure(mesh, coef, loads, p)?;
        // u from the strains: δu_e = m_e (T_b + G_e + p̄_e).
        let n = mesh.elements;
        let (u, p) = (&mut u[..=n], &p[..=n]);
        let (compliance, growth) = (&self.compliance[..n], &coef.growth_stress[..n]);
        u[0] = 0.0;
        let mut ue = 0.0;
        for e in 0..n {
            ue += compliance[e] * (loads.traction + growth[e] + 0.5 * (p[e] + p[e + 1]));
            u[e + 1] = ue;
        }
        Ok(())
    }

    /// [`Self::solve`]'s p alone, for a caller that finds u by other means (the exact
    /// stretches of finite strain, MODEL.md §9).
    pub fn solve_pressure(
        &mut self,
        mesh: &Mesh,
        coef: &PoroCoefficients,
        loads: &PoroLoads<'_>,
        p: &mut [f64],
    ) -> Result<(), SingularSystem> {
        let rows = Rows::new(mesh, coef, loads);
        let n = rows.n;
        let h = mesh.h;
        let (offset, coupling) = (&mut self.offset[..=n], &mut self.coupling[..=n]);
        let (alpha, gamma, km, load, compliance) = (
            &mut self.alpha[..n],
            &mut self.gamma[..n],
            &mut self.km[..n],
            &mut self.load[..n],
            &mut self.compliance[..n],
        );
        for e in 0..n {
            let (el, m) = rows.condensed(h, e);
            (alpha[e], gamma[e], km[e], load[e], compliance[e]) =
                (el.alpha, el.gamma, el.km, el.load, m);
        }
        let element = |e: usize| CondensedElement {
            alpha: alpha[e],
            gamma: gamma[e],
            km: km[e],
            load: load[e],
        };
        let p = &mut p[..=n];
        // Nodes 1, 2, …, meet − 1 are eliminated from the top and N, N − 1, …, meet + 1
        // from the bottom, side by side; node `meet` is solved last.
        let top_steps = (n - 1) / 2;
        let meet = top_steps + 1;
        // The top carry: elements 0..i−1 with nodes 1..i−1 eliminated, as seen by node i
        // (p_0 = 0), starting at node 1.
        let mut top = (alpha[0], load[0]);
        // The bottom carry: elements i..N−1 with nodes i+1..N eliminated, as seen by node
        // i, starting at node N (no element, the Darcy flux at x = L).
        let mut bottom = (0.0, -rows.dt * rows.darcy_flux_at_l);
        let bottom_steps = n - 1 - top_steps;
        let mut pivots = true;
        // Step j eliminates node j + 1 with element j + 1 from the top and node N − j with
        // element N − j − 1 from the bottom.
        for j in 0..top_steps {
            let i = j + 1;
            (offset[i], coupling[i]) = element(i).eliminate(&mut top, &mut pivots);
            let i = n - j;
            (offset[i], coupling[i]) = element(i - 1).eliminate(&mut bottom, &mut pivots);
        }
        if bottom_steps > top_steps {
            (offset[meet + 1], coupling[meet + 1]) =
                element(meet).eliminate(&mut bottom, &mut pivots);
        }
        let ((s, y), (t, z)) = (top, bottom);
        let d = s + t;
        pivots &= d > 0.0 && d < f64::INFINITY;
        if !pivots {
            // Name the first element whose coefficients cannot give a positive pivot.
            let bad = (0..n).find(|&e| {
                let (a, k) = (rows.stiff[e], rows.perm[e]);
                !(a > 0.0 && a.is_finite() && k >= 0.0 && k.is_finite())
            });
            return Err(SingularSystem {
                node: bad.map(|e| e + 1),
                detail: match bad {
                    Some(e) => format!(
                        "a condensed pivot is not positive and finite (element {e}: stiffness {:e}, permeability {:e})",
                        rows.stiff[e], rows.perm[e]
                    ),
                    None => "a condensed pivot is not positive and finite".into(),
                },
            });
        }
        p[0] = 0.0;
        p[meet] = (y + z) / d;
        // Back substitution, both halves side by side.
        let (mut above, mut below) = (p[meet], p[meet]);
        for j in 1..=(n - meet).max(meet - 1) {
            if j < meet {
                let i = meet - j;
                above = offset[i] - coupling[i] * above;
                p[i] = above;
            }
            if meet + j <= n {
                let i = meet + j;
                below = offset[i] - coupling[i] * below;
                p[i] = below;
            }
        }
        Ok(())
    }
}

/// faer's sparse LU on the same system, with the symbolic factorisation (pattern and
/// ordering) computed once and reused for every numeric factorisation.
#[derive(Debug)]
pub struct SparseLu {
    pattern: SymbolicSparseColMat<usize>,
    argsort: Argsort<usize>,
    symbolic: SymbolicLu<usize>,
    values: Vec<f64>,
    rhs: Mat<f64>,
}

impl SparseLu {
    /// The pattern of the block-tridiagonal matrix for `elements` unknown nodes, in the
    /// order [`Self::fill_values`] writes the values.
    fn indices(elements: usize) -> Vec<Pair<usize, usize>> {
        let mut idx = Vec::with_capacity(12 * elements);
        for j in 0..elements {
            let mut block = |bi: usize, bj: usize| {
                for r in 0..2 {
                    for c in 0..2 {
                        idx.push(Pair {
                            row: 2 * bi + r,
                            col: 2 * bj + c,
                        });
                    }
                }
            };
            block(j, j);
            if j + 1 < elements {
                block(j, j + 1);
                block(j + 1, j);
            }
        }
        idx
    }

    /// Symbolic analysis for `elements` unknown nodes.
    pub fn new(elements: usize) -> Result<Self, SingularSystem> {
        let dim = 2 * elements;
        let fail = |e: &dyn fmt::Debug| SingularSystem {
            node: None,
            detail: format!("symbolic analysis failed: {e:?}"),
        };
        let idx = Self::indices(elements);
        let (pattern, argsort) =
            SymbolicSparseColMat::try_new_from_indices(dim, dim, &idx).map_err(|e| fail(&e))?;
        let symbolic = SymbolicLu::try_new(pattern.as_ref()).map_err(|e| fail(&e))?;
        Ok(Self {
            pattern,
            argsort,
            symbolic,
            values: vec![0.0; idx.len()],
            rhs: Mat::zeros(dim, 1),
        })
    }

    fn fill_values(&mut self, sys: &BlockSystem) {
        let n = sys.diag.len();
        let mut k = 0;
        let mut push = |m: &Matrix2<f64>, values: &mut Vec<f64>| {
            for r in 0..2 {
                for c in 0..2 {
                    values[k] = m[(r, c)];
                    k += 1;
                }
            }
        };
        for j in 0..n {
            push(&sys.diag[j], &mut self.values);
            if j + 1 < n {
                push(&sys.upper[j], &mut self.values);
                push(&sys.upper[j].transpose(), &mut self.values);
            }
        }
    }

    /// Numeric factorisation and solve into nodal u, p (length N + 1, u_0 = p_0 = 0).
    pub fn solve(
        &mut self,
        sys: &BlockSystem,
        u: &mut [f64],
        p: &mut [f64],
    ) -> Result<(), SingularSystem> {
        let n = sys.diag.len();
        self.fill_values(sys);
        let fail = |e: &dyn fmt::Debug| SingularSystem {
            node: None,
            detail: format!("sparse LU failed: {e:?}"),
        };
        let mat = SparseColMat::new_from_argsort(self.pattern.clone(), &self.argsort, &self.values)
            .map_err(|e| fail(&e))?;
        let lu =
            Lu::try_new_with_symbolic(self.symbolic.clone(), mat.as_ref()).map_err(|e| fail(&e))?;
        for j in 0..n {
            self.rhs[(2 * j, 0)] = sys.rhs[j][0];
            self.rhs[(2 * j + 1, 0)] = sys.rhs[j][1];
        }
        let rhs: MatMut<'_, f64> = self.rhs.as_mut();
        lu.solve_in_place(rhs);
        u[0] = 0.0;
        p[0] = 0.0;
        for j in 0..n {
            u[j + 1] = self.rhs[(2 * j, 0)];
            p[j + 1] = self.rhs[(2 * j + 1, 0)];
        }
        if u.iter().chain(p.iter()).all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(fail(&"non-finite solution"))
        }
    }
}

/// The linear solver of the (u, p) system chosen by `solver.linear`.
#[derive(Debug)]
pub enum PoroSolver {
    /// u eliminated exactly, a tridiagonal system for p (the default).
    Condensed(Condensed),
    /// faer's sparse LU of the whole block system (the oracle).
    SparseLu(Box<SparseLu>),
}

impl PoroSolver {
    /// Solves the system of MODEL.md §6 step 1 for nodal u, p (length N + 1). `sys` is
    /// the storage of the assembled block system, used only by the sparse LU.
    pub fn solve(
        &mut self,
        sys: &mut BlockSystem,
        mesh: &Mesh,
        coef: &PoroCoefficients,
        loads: &PoroLoads<'_>,
        u: &mut [f64],
        p: &mut [f64],
    ) -> Result<(), SingularSystem> {
        match self {
            PoroSolver::Condensed(s) => s.solve(mesh, coef, loads, u, p),
            PoroSolver::SparseLu(s) => {
                sys.assemble(mesh, coef, loads);
                s.solve(sys, u, p)
            }
        }
    }

    /// [`Self::solve`] for a caller that finds u by other means (the exact stretches of
    /// finite strain, MODEL.md §9): p always, u only where the solver yields it anyway
    /// (the sparse LU); the condensed solver leaves u as it was.
    pub fn solve_pressure(
        &mut self,
        sys: &mut BlockSystem,
        mesh: &Mesh,
        coef: &PoroCoefficients,
        loads: &PoroLoads<'_>,
        u: &mut [f64],
        p: &mut [f64],
    ) -> Result<(), SingularSystem> {
        match self {
            PoroSolver::Condensed(s) => s.solve_pressure(mesh, coef, loads, p),
            PoroSolver::SparseLu(_) => self.solve(sys, mesh, coef, loads, u, p),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Varying coefficients on `n` elements and a previous displacement.
    fn sample_problem(n: usize) -> (Mesh, PoroCoefficients, Vec<f64>) {
        let mesh = Mesh::uniform(0.1, n);
        let mut coef = PoroCoefficients::zeros(n);
        for e in 0..n {
            let x = (e as f64 + 0.5) / n as f64;
            coef.stiffness[e] = 7e3 * 0.01 * (-5.0 * x).exp();
            coef.permeability[e] = 1.67e-5 * (1.0 + 1e3 * x * x);
            coef.growth_stress[e] = 1e-3 * (3.0 * x).cos();
        }
        let u_old = (0..=n).map(|i| 1e-4 * (i as f64).sin()).collect();
        (mesh, coef, u_old)
    }

    fn loads(u_old: &[f64]) -> PoroLoads<'_> {
        PoroLoads {
            dt: 3600.0,
            traction: 1.0,
            darcy_flux_at_l: -5e-3,
            u_old,
        }
    }

    fn sample_system(n: usize) -> (Mesh, BlockSystem) {
        let (mesh, coef, u_old) = sample_problem(n);
        let mut sys = BlockSystem::zeros(n);
        sys.assemble(&mesh, &coef, &loads(&u_old));
        (mesh, sys)
    }

    #[test]
    fn condensed_agrees_with_faer_sparse_lu() {
        for n in [1, 2, 3, 4, 10, 101, 1000] {
            let (mesh, coef, u_old) = sample_problem(n);
            let loads = loads(&u_old);
            let mut sys = BlockSystem::zeros(n);
            sys.assemble(&mesh, &coef, &loads);
            let (mut u1, mut p1) = (vec![0.0; n + 1], vec![0.0; n + 1]);
            let (mut u2, mut p2) = (vec![0.0; n + 1], vec![0.0; n + 1]);
            Condensed::new(n)
                .solve(&mesh, &coef, &loads, &mut u1, &mut p1)
                .unwrap();
            SparseLu::new(n)
                .unwrap()
                .solve(&sys, &mut u2, &mut p2)
                .unwrap();
            // The condensed solution satisfies the full block system to rounding.
            let scale = sys.rhs.iter().map(|b| b.amax()).fold(0.0, f64::max);
            let x: Vec<Vector2<f64>> = (1..=n).map(|i| Vector2::new(u1[i], p1[i])).collect();
            for (j, (rj, bj)) in sys.apply(&x).iter().zip(&sys.rhs).enumerate() {
                assert!((rj - bj).amax() <= 1e-10 * scale, "n={n} row {j}");
            }
            let umax = u2.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let pmax = p2.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let tol = 1e-13 * (n * n).max(10) as f64;
            for i in 0..=n {
                assert!(
                    (u1[i] - u2[i]).abs() <= tol * umax,
                    "n={n} u[{i}]: {} vs {}",
                    u1[i],
                    u2[i]
                );
                assert!(
                    (p1[i] - p2[i]).abs() <= tol * pmax,
                    "n={n} p[{i}]: {} vs {}",
                    p1[i],
                    p2[i]
                );
            }
        }
    }

    #[test]
    fn condensed_reports_a_singular_system() {
        let (mesh, mut coef, u_old) = sample_problem(10);
        coef.stiffness[4] = 0.0;
        let (mut u, mut p) = (vec![0.0; 11], vec![0.0; 11]);
        let err = Condensed::new(10)
            .solve(&mesh, &coef, &loads(&u_old), &mut u, &mut p)
            .unwrap_err();
        assert_eq!(err.node, Some(5), "{err}");
        assert!(
            err.to_string().contains("element 4: stiffness 0e0"),
            "{err}"
        );
    }

    #[test]
    fn assembled_matrix_is_symmetric_quasi_definite() {
        let (_, sys) = sample_system(5);
        for d in &sys.diag {
            assert!(d[(0, 0)] > 0.0 && d[(1, 1)] < 0.0);
            assert_eq!(d[(0, 1)], d[(1, 0)]);
        }
    }
}
