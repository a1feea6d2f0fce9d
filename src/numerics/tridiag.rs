//! Tridiagonal systems and their O(n) solve (the Thomas algorithm).

/// A tridiagonal system: row i reads `lower[i] x[i−1] + diag[i] x[i] + upper[i] x[i+1] = rhs[i]`
/// (`lower[0]` and `upper[n−1]` are ignored).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tridiagonal {
    /// Sub-diagonal: `lower[i]` multiplies x[i − 1].
    pub lower: Vec<f64>,
    /// Diagonal.
    pub diag: Vec<f64>,
    /// Super-diagonal: `upper[i]` multiplies x[i + 1].
    pub upper: Vec<f64>,
    /// Right-hand side.
    pub rhs: Vec<f64>,
}

impl Tridiagonal {
    /// An all-zero system of `n` rows.
    pub fn zeros(n: usize) -> Self {
        Self {
            lower: vec![0.0; n],
            diag: vec![0.0; n],
            upper: vec![0.0; n],
            rhs: vec![0.0; n],
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.diag.len()
    }

    /// True for a system of no rows.
    pub fn is_empty(&self) -> bool {
        self.diag.is_empty()
    }

    /// Solves into `x` by Gaussian elimination without pivoting, using `scratch` (length n)
    /// for the modified upper diagonal. Stable for the M-matrices of the
    /// Scharfetter–Gummel scheme (and any diagonally dominant matrix).
    pub fn solve_into(&self, x: &mut [f64], scratch: &mut [f64]) {
        let n = self.len();
        debug_assert!(x.len() == n && scratch.len() == n);
        if n == 0 {
            return;
        }
        let inv = 1.0 / self.diag[0];
        scratch[0] = self.upper[0] * inv;
        x[0] = self.rhs[0] * inv;
        for i in 1..n {
            let inv = 1.0 / (self.diag[i] - self.lower[i] * scratch[i - 1]);
            scratch[i] = self.upper[i] * inv;
            x[i] = (self.rhs[i] - self.lower[i] * x[i - 1]) * inv;
        }
        for i in (0..n - 1).rev() {
            x[i] -= scratch[i] * x[i + 1];
        }
    }

    /// y = A x, for tests and residual checks.
    pub fn apply(&self, x: &[f64]) -> Vec<f64> {
        let n = self.len();
        (0..n)
            .map(|i| {
                let mut y = self.diag[i] * x[i];
                if i > 0 {
                    y += self.lower[i] * x[i - 1];
                }
                if i + 1 < n {
                    y += self.upper[i] * x[i + 1];
                }
                y
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_diagonally_dominant_system() {
        let n = 7;
        let mut t = Tridiagonal::zeros(n);
        for i in 0..n {
            t.lower[i] = -1.0 - 0.1 * i as f64;
            t.upper[i] = -0.5;
            t.diag[i] = 3.0 + i as f64;
        }
        let exact: Vec<f64> = (0..n).map(|i| (i as f64).sin() + 2.0).collect();
        t.rhs = t.apply(&exact);
        let mut x = vec![0.0; n];
        let mut s = vec![0.0; n];
        t.solve_into(&mut x, &mut s);
        for i in 0..n {
            assert!((x[i] - exact[i]).abs() < 1e-13);
        }
    }
}
