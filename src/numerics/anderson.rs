//! Anderson mixing (type II, undamped) for a fixed-point map x ↦ G(x).
//!
//! With residuals f_k = W (G(x_k) − x_k) in a diagonal weighting W, differences
//! ΔF_j = f_{j+1} − f_j and ΔG_j = G(x_{j+1}) − G(x_j) over the last `depth` iterations,
//! the next iterate is x_{k+1} = G(x_k) − ΔG γ with γ = argmin ‖f_k − ΔF γ‖₂.
//! A fixed point of the mixed iteration (f = 0) is a fixed point of G, so acceleration
//! changes the path, not the answer.

use nalgebra::{DMatrix, DVector};
use std::collections::VecDeque;

/// History and workspace of Anderson mixing for vectors of one length.
#[derive(Debug, Clone)]
pub struct Anderson {
    depth: usize,
    d_f: VecDeque<Vec<f64>>,
    d_g: VecDeque<Vec<f64>>,
    last_f: Vec<f64>,
    last_g: Vec<f64>,
    has_last: bool,
    spare: Vec<Vec<f64>>,
}

impl Anderson {
    /// Mixing over the last `depth` (≥ 1) differences of vectors of length `len`.
    pub fn new(depth: usize, len: usize) -> Self {
        Self {
            depth: depth.max(1),
            d_f: VecDeque::with_capacity(depth + 1),
            d_g: VecDeque::with_capacity(depth + 1),
            last_f: vec![0.0; len],
            last_g: vec![0.0; len],
            has_last: false,
            spare: Vec::new(),
        }
    }

    /// Changes how many differences are kept (from the next [`Self::mix`] on).
    pub fn set_depth(&mut self, depth: usize) {
        self.depth = depth.max(1);
        while self.d_f.len() > self.depth {
            if let (Some(a), Some(b)) = (self.d_f.pop_front(), self.d_g.pop_front()) {
                self.spare.push(a);
                self.spare.push(b);
            }
        }
    }

    /// Forgets the history (at the start of every time step, or after a restart).
    pub fn reset(&mut self) {
        while let Some(v) = self.d_f.pop_front() {
            self.spare.push(v);
        }
        while let Some(v) = self.d_g.pop_front() {
            self.spare.push(v);
        }
        self.has_last = false;
    }

    fn take(&mut self, len: usize) -> Vec<f64> {
        let mut v = self.spare.pop().unwrap_or_default();
        v.resize(len, 0.0);
        v
    }

    /// Given the iterate `x`, its image `gx` = G(x) and the residual weights `w`, writes the
    /// next iterate into `out`. The first call after [`Self::reset`] returns G(x).
    pub fn mix(&mut self, x: &[f64], gx: &[f64], w: &[f64], out: &mut [f64]) {
        let n = x.len();
        if self.has_last {
            let mut df = self.take(n);
            let mut dg = self.take(n);
            for i in 0..n {
                let f = w[i] * (gx[i] - x[i]);
                df[i] = f - self.last_f[i];
                dg[i] = gx[i] - self.last_g[i];
            }
            self.d_f.push_back(df);
            self.d_g.push_back(dg);
            if self.d_f.len() > self.depth {
                let a = self.d_f.pop_front().expect("non-empty");
                let b = self.d_g.pop_front().expect("non-empty");
                self.spare.push(a);
                self.spare.push(b);
            }
        }
        for i in 0..n {
            self.last_f[i] = w[i] * (gx[i] - x[i]);
            self.last_g[i] = gx[i];
        }
        self.has_last = true;
        out.copy_from_slice(gx);
        let m = self.d_f.len();
        if m == 0 {
            return;
        }
        // Normal equations (ΔFᵀΔF) γ = ΔFᵀ f: m ≤ depth is small, and a relative
        // Tikhonov term keeps nearly dependent differences from blowing γ up.
        let mut gram = DMatrix::<f64>::zeros(m, m);
        let mut rhs = DVector::<f64>::zeros(m);
        for j in 0..m {
            for k in 0..=j {
                let d: f64 = self.d_f[j]
                    .iter()
                    .zip(&self.d_f[k])
                    .map(|(a, b)| a * b)
                    .sum();
                gram[(j, k)] = d;
                gram[(k, j)] = d;
            }
            rhs[j] = self.d_f[j]
                .iter()
                .zip(&self.last_f)
                .map(|(a, b)| a * b)
                .sum();
        }
        let scale = (0..m).map(|j| gram[(j, j)]).fold(0.0, f64::max);
        if !(scale > 0.0 && scale.is_finite()) {
            return;
        }
        for j in 0..m {
            gram[(j, j)] += 1e-12 * scale;
        }
        let Some(chol) = gram.cholesky() else {
            return;
        };
        let gamma = chol.solve(&rhs);
        if gamma.iter().any(|g| !g.is_finite()) {
            return;
        }
        for (j, g) in gamma.iter().enumerate() {
            for (o, d) in out.iter_mut().zip(&self.d_g[j]) {
                *o -= g * d;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// G(x) = A x + b with a slowly contracting, rotating A: plain iteration converges
    /// like 0.95^k; Anderson must converge to the same fixed point much faster.
    #[test]
    fn accelerates_a_slow_linear_map_to_the_same_fixed_point() {
        let n = 6;
        let g = |x: &[f64]| -> Vec<f64> {
            (0..n)
                .map(|i| {
                    let j = (i + 1) % n;
                    0.6 * x[i] + 0.35 * x[j] + 0.1 * (i as f64 + 1.0)
                })
                .collect()
        };
        let w = vec![1.0; n];
        let run = |accelerate: bool| -> (Vec<f64>, usize) {
            let mut x = vec![0.0; n];
            let mut aa = Anderson::new(5, n);
            let mut out = vec![0.0; n];
            for k in 1..10_000 {
                let gx = g(&x);
                let res = gx
                    .iter()
                    .zip(&x)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                if res < 1e-12 {
                    return (gx, k);
                }
                if accelerate {
                    aa.mix(&x, &gx, &w, &mut out);
                    x.copy_from_slice(&out);
                } else {
                    x = gx;
                }
            }
            panic!("no convergence");
        };
        let (plain, k_plain) = run(false);
        let (fast, k_fast) = run(true);
        for i in 0..n {
            assert!((plain[i] - fast[i]).abs() < 1e-10);
        }
        assert!(k_fast * 5 < k_plain, "{k_fast} vs {k_plain}");
    }
}
