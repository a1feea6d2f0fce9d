//! The P1–P1 Galerkin (u, p) system of MODEL.md §6 step 1:
//!
//! ∫ H_A φ_s u' w' − ∫ p w' = ∫ G w' + T_b w(L)
//! −∫ u' q − Δt ∫ K p' q' = −∫ (uⁿ)' q + Δt V(L) q(L)      (V(L) = −V_b by default)
//!
//! for all P1 w, q vanishing at x = 0 (u(0) = 0, p(0) = 0). Interleaving (u_i, p_i),
//! i = 1..=N, gives a symmetric block-tridiagonal matrix with 2×2 blocks. Its blocks are
//! quasi-definite ([[a, b], [b, −c]] with a, c > 0), so block elimination in this order
//! needs no pivoting. [`SparseLu`] solves the same system with faer's general sparse LU
//! and is the oracle of [`BlockTridiagonal`].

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
    pub diag: Vec<Matrix2<f64>>,
    /// `upper[j]` couples block row j to block column j + 1.
    pub upper: Vec<Matrix2<f64>>,
    pub rhs: Vec<Vector2<f64>>,
}

/// The block rows of the (u, p) system, computed one at a time from the element
/// coefficients: the single definition behind [`BlockSystem::assemble`] and
/// [`BlockTridiagonal::assemble_and_solve`].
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
#[derive(Debug, Clone, PartialEq)]
pub struct SingularSystem {
    /// Node index (1..=N) where elimination broke down, if known.
    pub node: Option<usize>,
    pub detail: String,
}

impl fmt::Display for SingularSystem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.node {
            Some(i) => write!(f, "singular (u, p) system at node {i}: {}", self.detail),
            None => write!(f, "singular (u, p) system: {}", self.detail),
        }
    }
}

/// Block-tridiagonal elimination (block Thomas algorithm), O(N) with no allocation after setup.
#[derive(Debug, Clone, Default)]
pub struct BlockTridiagonal {
    factor: Vec<Matrix2<f64>>,
    y: Vec<Vector2<f64>>,
}

impl BlockTridiagonal {
    /// Workspace for `elements` unknown nodes.
    pub fn new(elements: usize) -> Self {
        Self {
            factor: vec![Matrix2::zeros(); elements],
            y: vec![Vector2::zeros(); elements],
        }
    }

    /// Solves `sys`, writing nodal u and p (length N + 1, with u_0 = p_0 = 0).
    ///
    /// Forward: D'_j = D_j − U_{j−1}ᵀ F_{j−1}, F_j = D'_j⁻¹ U_j, y_j = D'_j⁻¹ (b_j − U_{j−1}ᵀ y_{j−1});
    /// back: x_j = y_j − F_j x_{j+1}.
    pub fn solve(
        &mut self,
        sys: &BlockSystem,
        u: &mut [f64],
        p: &mut [f64],
    ) -> Result<(), SingularSystem> {
        let n = sys.diag.len();
        let (diag, upper, rhs) = (&sys.diag[..n], &sys.upper[..n], &sys.rhs[..n]);
        self.eliminate(n, |j| (diag[j], upper[j], rhs[j]), u, p)
    }

    /// Assembles the system of [`BlockSystem::assemble`] row by row inside the forward
    /// sweep of [`Self::solve`] (same operations, same result) without storing it, so
    /// that the assembly overlaps the elimination's dependency chain.
    pub fn assemble_and_solve(
        &mut self,
        mesh: &Mesh,
        coef: &PoroCoefficients,
        loads: &PoroLoads<'_>,
        u: &mut [f64],
        p: &mut [f64],
    ) -> Result<(), SingularSystem> {
        let rows = Rows::new(mesh, coef, loads);
        self.eliminate(mesh.elements, |j| rows.row(j), u, p)
    }

    /// The block Thomas algorithm on the `n` block rows given by `row(j)`.
    #[inline(always)]
    fn eliminate(
        &mut self,
        n: usize,
        row: impl Fn(usize) -> (Matrix2<f64>, Matrix2<f64>, Vector2<f64>),
        u: &mut [f64],
        p: &mut [f64],
    ) -> Result<(), SingularSystem> {
        let (factor, y) = (&mut self.factor[..n], &mut self.y[..n]);
        let (u, p) = (&mut u[..=n], &mut p[..=n]);
        // The 2×2 products written out entry by entry, in the order nalgebra's
        // matrix products sum them (column 0 term first): the same rounding, no
        // generic-product overhead on the elimination's dependency chain.
        // F_{j−1} as (f00, f01, f10, f11), U_{j−1}ᵀ as (t00, t01, t10, t11), y_{j−1}.
        let (mut f00, mut f01, mut f10, mut f11) = (0.0, 0.0, 0.0, 0.0);
        let (mut t00, mut t01, mut t10, mut t11) = (0.0, 0.0, 0.0, 0.0);
        let (mut y0, mut y1) = (0.0, 0.0);
        for j in 0..n {
            let (d, up, b) = row(j);
            // D'_j = D_j − U_{j−1}ᵀ F_{j−1}.
            let p00 = d[(0, 0)] - (t00 * f00 + t01 * f10);
            let p01 = d[(0, 1)] - (t00 * f01 + t01 * f11);
            let p10 = d[(1, 0)] - (t10 * f00 + t11 * f10);
            let p11 = d[(1, 1)] - (t10 * f01 + t11 * f11);
            let det = p00 * p11 - p01 * p10;
            if det == 0.0 || !det.is_finite() {
                let pivot = Matrix2::new(p00, p01, p10, p11);
                return Err(SingularSystem {
                    node: Some(j + 1),
                    detail: format!("pivot block {pivot:?}"),
                });
            }
            let r = 1.0 / det;
            let (i00, i01, i10, i11) = (p11 * r, -p01 * r, -p10 * r, p00 * r);
            // y_j = D'_j⁻¹ (b_j − U_{j−1}ᵀ y_{j−1}).
            let b0 = b[0] - (t00 * y0 + t01 * y1);
            let b1 = b[1] - (t10 * y0 + t11 * y1);
            (y0, y1) = (i00 * b0 + i01 * b1, i10 * b0 + i11 * b1);
            // F_j = D'_j⁻¹ U_j.
            let (u00, u01, u10, u11) = (up[(0, 0)], up[(0, 1)], up[(1, 0)], up[(1, 1)]);
            f00 = i00 * u00 + i01 * u10;
            f01 = i00 * u01 + i01 * u11;
            f10 = i10 * u00 + i11 * u10;
            f11 = i10 * u01 + i11 * u11;
            (t00, t01, t10, t11) = (u00, u10, u01, u11);
            factor[j] = Matrix2::new(f00, f01, f10, f11);
            y[j] = Vector2::new(y0, y1);
        }
        let (mut x0, mut x1) = (y[n - 1][0], y[n - 1][1]);
        u[n] = x0;
        p[n] = x1;
        for j in (0..n - 1).rev() {
            let f = &factor[j];
            (x0, x1) = (
                y[j][0] - (f[(0, 0)] * x0 + f[(0, 1)] * x1),
                y[j][1] - (f[(1, 0)] * x0 + f[(1, 1)] * x1),
            );
            u[j + 1] = x0;
            p[j + 1] = x1;
        }
        u[0] = 0.0;
        p[0] = 0.0;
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

    /// Numeric factorisation and solve; same output convention as [`BlockTridiagonal::solve`].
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
    BlockTridiagonal(BlockTridiagonal),
    SparseLu(Box<SparseLu>),
}

impl PoroSolver {
    /// Solves `sys` into nodal u, p (length N + 1).
    pub fn solve(
        &mut self,
        sys: &BlockSystem,
        u: &mut [f64],
        p: &mut [f64],
    ) -> Result<(), SingularSystem> {
        match self {
            PoroSolver::BlockTridiagonal(s) => s.solve(sys, u, p),
            PoroSolver::SparseLu(s) => s.solve(sys, u, p),
        }
    }

    /// Assembles into `sys` (only where the solver needs the stored system) and solves
    /// into nodal u, p (length N + 1): the result of [`BlockSystem::assemble`] then
    /// [`Self::solve`].
    pub fn assemble_and_solve(
        &mut self,
        sys: &mut BlockSystem,
        mesh: &Mesh,
        coef: &PoroCoefficients,
        loads: &PoroLoads<'_>,
        u: &mut [f64],
        p: &mut [f64],
    ) -> Result<(), SingularSystem> {
        match self {
            PoroSolver::BlockTridiagonal(s) => s.assemble_and_solve(mesh, coef, loads, u, p),
            PoroSolver::SparseLu(s) => {
                sys.assemble(mesh, coef, loads);
                s.solve(sys, u, p)
            }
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
    fn block_thomas_agrees_with_faer_sparse_lu() {
        for n in [2, 3, 10, 100, 1000] {
            let (_, sys) = sample_system(n);
            let (mut u1, mut p1) = (vec![0.0; n + 1], vec![0.0; n + 1]);
            let (mut u2, mut p2) = (vec![0.0; n + 1], vec![0.0; n + 1]);
            BlockTridiagonal::new(n)
                .solve(&sys, &mut u1, &mut p1)
                .unwrap();
            SparseLu::new(n)
                .unwrap()
                .solve(&sys, &mut u2, &mut p2)
                .unwrap();
            // Both satisfy the system to rounding, relative to the size of its terms.
            let scale = sys.rhs.iter().map(|b| b.amax()).fold(0.0, f64::max);
            for (u, p) in [(&u1, &p1), (&u2, &p2)] {
                let x: Vec<Vector2<f64>> = (1..=n).map(|i| Vector2::new(u[i], p[i])).collect();
                let r = sys.apply(&x);
                for (j, (rj, bj)) in r.iter().zip(&sys.rhs).enumerate() {
                    assert!((rj - bj).amax() <= 1e-10 * scale, "n={n} row {j}");
                }
            }
            // And they agree with each other (the matrix's condition number grows like N²).
            let umax = u2.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let pmax = p2.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let tol = 1e-13 * (n * n) as f64;
            for i in 0..=n {
                assert!((u1[i] - u2[i]).abs() <= tol * umax, "n={n} u[{i}]");
                assert!((p1[i] - p2[i]).abs() <= tol * pmax, "n={n} p[{i}]");
            }
        }
    }

    #[test]
    fn fused_assembly_matches_assemble_then_solve_exactly() {
        let n = 50;
        let (mesh, coef, u_old) = sample_problem(n);
        let loads = loads(&u_old);
        let mut sys = BlockSystem::zeros(n);
        sys.assemble(&mesh, &coef, &loads);
        let (mut u1, mut p1) = (vec![0.0; n + 1], vec![0.0; n + 1]);
        let (mut u2, mut p2) = (vec![0.0; n + 1], vec![0.0; n + 1]);
        let mut solver = BlockTridiagonal::new(n);
        solver.solve(&sys, &mut u1, &mut p1).unwrap();
        solver
            .assemble_and_solve(&mesh, &coef, &loads, &mut u2, &mut p2)
            .unwrap();
        assert_eq!((u1, p1), (u2, p2));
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
