//! Anderson mixing (type II, undamped) for a fixed-point map x ↦ G(x).
//!
//! With residuals f_k = W (G(x_k) − x_k) in a diagonal weighting W, differences
//! ΔF_j = f_{j+1} − f_j and ΔG_j = G(x_{j+1}) − G(x_j) over the last `depth` iterations,
//! the next iterate is x_{k+1} = G(x_k) − ΔG γ with γ = argmin ‖f_k − ΔF γ‖₂.
//! A fixed point of the mixed iteration (f = 0) is a fixed point of G, so acceleration
//! changes the path, not the answer.

use nalgebra::{DMatrix, DVector};
use std::collections::VecDeque;

/// Σ aᵢ bᵢ in four independent lanes, so that the loop vectorises (the order of the sum
/// differs from a left-to-right one by rounding only).
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut s = [0.0f64; 4];
    let (a4, a_rest) = a.as_chunks::<4>();
    let (b4, b_rest) = b[..a.len()].as_chunks::<4>();
    for (x, y) in a4.iter().zip(b4) {
        for l in 0..4 {
            s[l] += x[l] * y[l];
        }
    }
    for (x, y) in a_rest.iter().zip(b_rest) {
        s[0] += x * y;
    }
    (s[0] + s[1]) + (s[2] + s[3])
}

/// History and workspace of Anderson mixing for vectors of one length.
#[derive(Debug, Clone)]
pub struct Anderson {
    depth: usize,
    d_f: VecDeque<Vec<f64>>,
    d_g: VecDeque<Vec<f64>>,
    /// ΔF_jᵀ ΔF_k of the differences held, in `d_f`'s order: only the newest row is
    /// computed when a difference arrives, the rest carries over.
    gram: VecDeque<VecDeque<f64>>,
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
            gram: VecDeque::with_capacity(depth + 1),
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
            self.forget_oldest();
        }
    }

    /// Forgets the history (at the start of every time step, or after a restart).
    pub fn reset(&mut self) {
        while !self.d_f.is_empty() {
            self.forget_oldest();
        }
        self.has_last = false;
    }

    /// Drops the oldest difference pair and its row and column of the Gram matrix.
    fn forget_oldest(&mut self) {
        if let (Some(a), Some(b)) = (self.d_f.pop_front(), self.d_g.pop_front()) {
            self.spare.push(a);
            self.spare.push(b);
        }
        self.gram.pop_front();
        for row in &mut self.gram {
            row.pop_front();
        }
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
                self.last_f[i] = f;
                dg[i] = gx[i] - self.last_g[i];
            }
            if self.d_f.len() == self.depth {
                self.forget_oldest();
            }
            // The new row (and column) of the Gram matrix.
            let row: VecDeque<f64> = self
                .d_f
                .iter()
                .map(|d| dot(d, &df))
                .chain(std::iter::once(dot(&df, &df)))
                .collect();
            for (old_row, &v) in self.gram.iter_mut().zip(&row) {
                old_row.push_back(v);
            }
            self.gram.push_back(row);
            self.d_f.push_back(df);
            self.d_g.push_back(dg);
        } else {
            for i in 0..n {
                self.last_f[i] = w[i] * (gx[i] - x[i]);
            }
        }
        self.last_g.copy_from_slice(gx);
        self.has_last = true;
        out.copy_from_slice(gx);
        let m = self.d_f.len();
        if m == 0 {
            return;
        }
        // Normal equations (ΔFᵀΔF) γ = ΔFᵀ f: m ≤ depth is small, and a relative
        // Tikhonov term keeps nearly dependent differences from blowing γ up.
        let mut gram = DMatrix::<f64>::from_fn(m, m, |j, k| self.gram[j][k]);
        let rhs = DVector::<f64>::from_iterator(m, self.d_f.iter().map(|d| dot(d, &self.last_f)));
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

    /// The carried Gram matrix is the one recomputed from scratch: the next iterate agrees
    /// with a direct least-squares solve over the same history, through a full history
    /// (oldest differences dropped), a shallower depth and a reset.
    #[test]
    fn carried_gram_matrix_gives_the_directly_computed_iterate() {
        let n = 37;
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut rand = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let w: Vec<f64> = (0..n).map(|_| 1.0 + rand()).collect();
        let mut aa = Anderson::new(4, n);
        // The reference keeps every (x, G(x)) since the last reset and uses the last
        // `depth` + 1 of them.
        let mut pairs: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
        let mut depth = 4;
        let mut out = vec![0.0; n];
        for k in 0..30 {
            if k == 12 {
                depth = 2;
                aa.set_depth(depth);
            }
            if k == 20 {
                aa.reset();
                pairs.clear();
            }
            let x: Vec<f64> = (0..n).map(|_| rand()).collect();
            let gx: Vec<f64> = x.iter().map(|v| 0.7 * v + 0.1 * rand()).collect();
            aa.mix(&x, &gx, &w, &mut out);
            pairs.push((x, gx));
            let used = &pairs[pairs.len().saturating_sub(depth + 1)..];
            let f = |(x, g): &(Vec<f64>, Vec<f64>)| -> Vec<f64> {
                (0..n).map(|i| w[i] * (g[i] - x[i])).collect()
            };
            let m = used.len() - 1;
            let mut expected = used[m].1.clone();
            if m > 0 {
                let d_f = DMatrix::from_fn(n, m, |i, j| f(&used[j + 1])[i] - f(&used[j])[i]);
                let d_g = DMatrix::from_fn(n, m, |i, j| used[j + 1].1[i] - used[j].1[i]);
                let mut gram = d_f.transpose() * &d_f;
                let scale = (0..m).map(|j| gram[(j, j)]).fold(0.0, f64::max);
                for j in 0..m {
                    gram[(j, j)] += 1e-12 * scale;
                }
                let rhs = d_f.transpose() * DVector::from_vec(f(&used[m]));
                let gamma = gram.cholesky().unwrap().solve(&rhs);
                let step = d_g * gamma;
                for i in 0..n {
                    expected[i] -= step[i];
                }
            }
            for i in 0..n {
                assert!(
                    (out[i] - expected[i]).abs() <= 1e-12 * (1.0 + expected[i].abs()),
                    "mix {k}, component {i}: {} vs {}",
                    out[i],
                    expected[i]
                );
            }
        }
    }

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
