//! Sobol indices: the Saltelli design and the estimators (see the [module docs](super)).

use super::{Rng, check_confidence, percentile_interval};

/// Seed offset of the bootstrap stream, so it differs from a design drawn with the same
/// seed.
const SOBOL_BOOTSTRAP_STREAM: u64 = 0x50B0_1B00_7C0F_FEE5;

/// Rows per base sample of a Saltelli design: `d + 2`, or `2d + 2` with the `BA^(i)` rows
/// of the second-order indices.
pub fn saltelli_block(d: usize, second_order: bool) -> usize {
    if second_order { 2 * d + 2 } else { d + 2 }
}

/// Saltelli design: `n` base samples in d dimensions, in blocks of
/// [`saltelli_block`]`(d, second_order)` points (each a `Vec<f64>` of length d) per base
/// sample j: `[A_j, B_j, AB_j^(1), ..., AB_j^(d)]`, followed with `second_order` by
/// `[BA_j^(1), ..., BA_j^(d)]`. A and B are two independent uniform samples, AB^(i) is A
/// with its i-th coordinate taken from B, BA^(i) is B with its i-th coordinate taken from A
/// (Saltelli 2002, §3). (Block layout matters: a run can be resumed or sliced by row, and
/// block j is complete when its rows are.)
///
/// Every coordinate is in [0, 1). Block j draws `A_j` then `B_j` from [`Rng::new`]`(seed)`,
/// coordinate by coordinate, so the design for `n` base samples is the first blocks of the
/// design for any larger `n` with the same seed (a study can be extended), and the
/// second-order design has the same `A` and `B` as the first-order one.
pub fn saltelli_design(d: usize, n: usize, second_order: bool, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = Rng::new(seed);
    let mut rows = Vec::with_capacity(n * saltelli_block(d, second_order));
    for _ in 0..n {
        let a: Vec<f64> = (0..d).map(|_| rng.uniform()).collect();
        let b: Vec<f64> = (0..d).map(|_| rng.uniform()).collect();
        rows.push(a.clone());
        rows.push(b.clone());
        for i in 0..d {
            let mut ab = a.clone();
            ab[i] = b[i];
            rows.push(ab);
        }
        if second_order {
            for i in 0..d {
                let mut ba = b.clone();
                ba[i] = a[i];
                rows.push(ba);
            }
        }
    }
    rows
}

/// One parameter's Sobol indices with bootstrap intervals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SobolIndex {
    /// First-order index `S_i` (Saltelli et al. 2010; 0 up to sampling error for an input
    /// without a main effect, and exactly 0 for an input the output ignores).
    pub first: f64,
    /// Lower end of the bootstrap percentile interval of `first`.
    pub first_lo: f64,
    /// Upper end of the bootstrap percentile interval of `first`.
    pub first_hi: f64,
    /// Total-effect index `S_T,i` (Jansen 1999; never negative).
    pub total: f64,
    /// Lower end of the bootstrap percentile interval of `total`.
    pub total_lo: f64,
    /// Upper end of the bootstrap percentile interval of `total`.
    pub total_hi: f64,
    /// Standard deviation of `first` over the bootstrap replicates (SALib's `S1_conf` is
    /// 1.96 of it at 95 %).
    pub first_sd: f64,
    /// Standard deviation of `total` over the bootstrap replicates (SALib's `ST_conf`).
    pub total_sd: f64,
}

/// The standard deviation of `values` (divisor n, as numpy's default), 0 when empty.
fn standard_deviation(values: &[f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt()
}

impl SobolIndex {
    /// All zero: the indices of a constant output.
    const ZERO: Self = Self {
        first: 0.0,
        first_lo: 0.0,
        first_hi: 0.0,
        total: 0.0,
        total_lo: 0.0,
        total_hi: 0.0,
        first_sd: 0.0,
        total_sd: 0.0,
    };
}

/// The second-order index of one pair of inputs with its bootstrap interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecondOrderIndex {
    /// The first input of the pair (coordinate index).
    pub i: usize,
    /// The second input of the pair, `j > i`.
    pub j: usize,
    /// `S_ij`: the share of the variance due to the interaction of `x_i` and `x_j` alone.
    pub value: f64,
    /// Lower end of the bootstrap percentile interval of `value`.
    pub lo: f64,
    /// Upper end of the bootstrap percentile interval of `value`.
    pub hi: f64,
}

/// Result of [`sobol_indices`].
#[derive(Debug, Clone, PartialEq)]
pub struct SobolResult {
    /// One entry per input, in coordinate order.
    pub indices: Vec<SobolIndex>,
    /// The second-order indices, pairs `(i, j)` with `i < j` in lexicographic order; empty
    /// without `second_order`.
    pub second: Vec<SecondOrderIndex>,
    /// blocks used (all their outputs finite)
    pub blocks_used: usize,
    /// Variance of the `f(A)`, `f(B)` values of the used blocks (divisor `2N`).
    pub variance: f64,
}

/// Sobol indices from `y`, one output per design row (same order as [`saltelli_design`]
/// with the same `second_order`, length `n` × [`saltelli_block`]); non-finite values (NaN:
/// run stopped / undefined) exclude their whole block. With N the number of used blocks,
/// every output first centred on the mean `m` of all the used blocks' values (`y ← y − m`),
/// and `V` the variance of the `2N` values `f(A)_j`, `f(B)_j` with divisor `2N`:
///
/// - `S_i = (1/N) Σ_j f(B)_j (f(AB^(i))_j − f(A)_j) / V` (Saltelli et al. 2010, Table 2 (b));
/// - `S_T,i = (1/2N) Σ_j (f(A)_j − f(AB^(i))_j)² / V` (Jansen 1999; Table 2 (f));
/// - with `second_order`, `S_ij = (1/N) Σ_j (f(BA^(i))_j f(AB^(j))_j − f(A)_j f(B)_j) / V
///   − S_i − S_j` (Saltelli 2002, Theorem 1).
///
/// These are SALib's `sobol.analyze` estimators and conventions (its output standardised
/// over all rows, `numpy.var` of `A` and `B`), so the point estimates agree with SALib's on
/// the same outputs to rounding.
///
/// Bootstrap: resample the used blocks with replacement `resamples` times (seeded; the
/// centring `m` is kept, `V` is that of the resample, as SALib does), percentile interval
/// at `confidence` (e.g. 0.95); with `resamples == 0` the intervals have zero width at the
/// estimates. A replicate whose `f(A)`, `f(B)` values are all equal counts as indices 0,
/// like a constant output.
///
/// Zero variance (constant `f(A)`, `f(B)`) → indices are 0 with 0-width intervals (not
/// NaN); fewer than 2 used blocks → `None`.
///
/// # Panics
/// If `y.len()` is not `n` blocks (pass NaN for rows not run) or `confidence` is not in
/// (0, 1).
pub fn sobol_indices(
    y: &[f64],
    d: usize,
    n: usize,
    second_order: bool,
    resamples: usize,
    confidence: f64,
    seed: u64,
) -> Option<SobolResult> {
    let width = saltelli_block(d, second_order);
    assert_eq!(
        y.len(),
        n * width,
        "sobol_indices: {} outputs for a design of {n} blocks of {width} rows (d = {d})",
        y.len(),
    );
    check_confidence(confidence);
    let blocks: Vec<&[f64]> = y
        .chunks_exact(width)
        .filter(|block| block.iter().all(|v| v.is_finite()))
        .collect();
    let used = blocks.len();
    if used < 2 {
        return None;
    }
    let pairs: Vec<(usize, usize)> = if second_order {
        (0..d)
            .flat_map(|i| (i + 1..d).map(move |j| (i, j)))
            .collect()
    } else {
        Vec::new()
    };
    let second_zero = || {
        pairs
            .iter()
            .map(|&(i, j)| SecondOrderIndex {
                i,
                j,
                value: 0.0,
                lo: 0.0,
                hi: 0.0,
            })
            .collect::<Vec<_>>()
    };
    if blocks
        .iter()
        .all(|b| b[0] == blocks[0][0] && b[1] == blocks[0][0])
    {
        return Some(SobolResult {
            indices: vec![SobolIndex::ZERO; d],
            second: second_zero(),
            blocks_used: used,
            variance: 0.0,
        });
    }
    let (nf, count) = (used as f64, 2.0 * used as f64);

    // Centre on the mean of every used value, computed about the first one (no
    // cancellation for a large mean).
    let shift = blocks[0][0];
    let mean = blocks
        .iter()
        .flat_map(|b| b.iter())
        .map(|v| v - shift)
        .sum::<f64>()
        / (used * width) as f64;
    let centred: Vec<Vec<f64>> = blocks
        .iter()
        .map(|b| b.iter().map(|v| (v - shift) - mean).collect())
        .collect();

    // Per block: [a + b, a² + b², f(B)(f(AB^(i)) − f(A)) for i, (f(A) − f(AB^(i)))² for i,
    // f(BA^(i)) f(AB^(j)) − f(A) f(B) for the pairs], centred values.
    let stride = 2 + 2 * d + pairs.len();
    let mut terms = Vec::with_capacity(used * stride);
    for c in &centred {
        let (a, b) = (c[0], c[1]);
        terms.push(a + b);
        terms.push(a * a + b * b);
        terms.extend((0..d).map(|i| b * (c[2 + i] - a)));
        terms.extend((0..d).map(|i| (a - c[2 + i]).powi(2)));
        terms.extend(pairs.iter().map(|&(i, j)| c[2 + d + i] * c[2 + j] - a * b));
    }
    let mut sums = vec![0.0; stride];
    for row in terms.chunks_exact(stride) {
        for (s, t) in sums.iter_mut().zip(row) {
            *s += t;
        }
    }
    // The variance two-pass for the estimate, from the sums for a replicate.
    let mean_ab = sums[0] / count;
    let variance = centred
        .iter()
        .map(|c| (c[0] - mean_ab).powi(2) + (c[1] - mean_ab).powi(2))
        .sum::<f64>()
        / count;
    // (first-order, total, second-order) indices from the sums and the variance.
    let estimate = |acc: &[f64], v: f64| {
        let first: Vec<f64> = (0..d).map(|i| acc[2 + i] / nf / v).collect();
        let total: Vec<f64> = (0..d).map(|i| acc[2 + d + i] / count / v).collect();
        let second: Vec<f64> = pairs
            .iter()
            .enumerate()
            .map(|(p, &(i, j))| acc[2 + 2 * d + p] / nf / v - first[i] - first[j])
            .collect();
        (first, total, second)
    };
    let (first, total, second) = estimate(&sums, variance);

    // Bootstrap over blocks.
    let mut rng = Rng::new(seed ^ SOBOL_BOOTSTRAP_STREAM);
    let mut first_reps = vec![Vec::with_capacity(resamples); d];
    let mut total_reps = vec![Vec::with_capacity(resamples); d];
    let mut second_reps = vec![Vec::with_capacity(resamples); pairs.len()];
    let mut acc = vec![0.0; stride];
    for _ in 0..resamples {
        acc.fill(0.0);
        for _ in 0..used {
            let row = &terms[rng.below(used) * stride..][..stride];
            for (a, t) in acc.iter_mut().zip(row) {
                *a += t;
            }
        }
        let v = (acc[1] - acc[0] * acc[0] / count) / count;
        if v > f64::EPSILON * variance {
            let (f, t, s) = estimate(&acc, v);
            for i in 0..d {
                first_reps[i].push(f[i]);
                total_reps[i].push(t[i]);
            }
            for (reps, s) in second_reps.iter_mut().zip(s) {
                reps.push(s);
            }
        } else {
            first_reps.iter_mut().for_each(|r| r.push(0.0));
            total_reps.iter_mut().for_each(|r| r.push(0.0));
            second_reps.iter_mut().for_each(|r| r.push(0.0));
        }
    }

    let indices = (0..d)
        .map(|i| {
            let (first_sd, total_sd) = (
                standard_deviation(&first_reps[i]),
                standard_deviation(&total_reps[i]),
            );
            let (first_lo, first_hi) =
                percentile_interval(&mut first_reps[i], confidence, first[i]);
            let (total_lo, total_hi) =
                percentile_interval(&mut total_reps[i], confidence, total[i]);
            SobolIndex {
                first: first[i],
                first_lo,
                first_hi,
                total: total[i],
                total_lo,
                total_hi,
                first_sd,
                total_sd,
            }
        })
        .collect();
    let second = pairs
        .iter()
        .enumerate()
        .map(|(p, &(i, j))| {
            let (lo, hi) = percentile_interval(&mut second_reps[p], confidence, second[p]);
            SecondOrderIndex {
                i,
                j,
                value: second[p],
                lo,
                hi,
            }
        })
        .collect();
    Some(SobolResult {
        indices,
        second,
        blocks_used: used,
        variance,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Ishigami & Homma (1990) on [−π, π]³ from unit coordinates, a = 7, b = 0.1.
    fn ishigami(u: &[f64]) -> f64 {
        let x: Vec<f64> = u.iter().map(|u| -PI + 2.0 * PI * u).collect();
        x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()
    }

    /// Exact Ishigami indices ([S1, S2, S3], [ST1, ST2, ST3]) from its variance terms:
    /// V1 = (1 + bπ⁴/5)²/2, V2 = a²/8, V13 = b²π⁸ (1/18 − 1/50), V = V1 + V2 + V13.
    fn ishigami_truth() -> ([f64; 3], [f64; 3]) {
        let (a, b) = (7.0, 0.1);
        let v1 = 0.5 * (1.0 + b * PI.powi(4) / 5.0).powi(2);
        let v2 = a * a / 8.0;
        let v13 = b * b * PI.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
        let v = v1 + v2 + v13;
        ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v])
    }

    fn run_sobol(f: impl Fn(&[f64]) -> f64, d: usize, n: usize, seed: u64) -> Vec<f64> {
        saltelli_design(d, n, false, seed)
            .iter()
            .map(|x| f(x))
            .collect()
    }

    fn bits(points: &[Vec<f64>]) -> Vec<u64> {
        points.iter().flatten().map(|v| v.to_bits()).collect()
    }

    #[test]
    fn saltelli_design_has_the_block_layout() {
        let (d, n) = (4, 50);
        let rows = saltelli_design(d, n, false, 11);
        assert_eq!(rows.len(), n * (d + 2));
        assert!(rows.iter().all(|r| r.len() == d));
        assert!(rows.iter().flatten().all(|&v| (0.0..1.0).contains(&v)));
        for block in rows.chunks_exact(d + 2) {
            let (a, b) = (&block[0], &block[1]);
            for i in 0..d {
                assert_ne!(a[i], b[i], "A and B are independent draws");
                for k in 0..d {
                    let want = if k == i { b[k] } else { a[k] };
                    assert_eq!(block[2 + i][k].to_bits(), want.to_bits());
                }
            }
        }
        // Different blocks are different draws.
        assert_ne!(rows[0], rows[d + 2]);
    }

    #[test]
    fn saltelli_design_is_deterministic_and_extendable() {
        let (d, n) = (3, 40);
        let small = saltelli_design(d, n, false, 5);
        assert_eq!(bits(&small), bits(&saltelli_design(d, n, false, 5)));
        let other = saltelli_design(d, n, false, 6);
        assert!(small.iter().zip(&other).all(|(a, b)| a != b));
        let big = saltelli_design(d, 2 * n, false, 5);
        assert_eq!(bits(&small), bits(&big[..small.len()]));
        assert!(saltelli_design(d, 0, false, 5).is_empty());
    }

    #[test]
    fn sobol_recovers_the_ishigami_indices() {
        // n = 2^16 base samples (327 680 runs, ~0.4 s). Measured over 30 designs at n = 2^14,
        // the standard errors of the Jansen estimates were 0.004–0.010, and 0.015 for S1 of
        // x3 (Jansen's first-order form, a difference of two ≈ V terms, is noisiest for an
        // input with no main effect; Saltelli's product form used now is tighter there); at
        // 2^16 they halve, 0.007 at worst, so the tolerance 0.03 is over 4 standard errors. A wrong estimator (a swapped A/B, a missing ½, the
        // wrong variance) is off by 0.1 or more.
        let (d, n) = (3, 1 << 16);
        let y = run_sobol(ishigami, d, n, 2024);
        let res = sobol_indices(&y, d, n, false, 200, 0.95, 1).expect("enough blocks");
        assert_eq!(res.blocks_used, n);
        let (s1, st) = ishigami_truth();
        for (i, w) in [0.3139, 0.4424, 0.0].iter().enumerate() {
            assert!(
                (s1[i] - w).abs() < 1e-4,
                "published S1 {w} vs exact {}",
                s1[i]
            );
        }
        for (i, w) in [0.5576, 0.4424, 0.2437].iter().enumerate() {
            assert!(
                (st[i] - w).abs() < 1e-4,
                "published ST {w} vs exact {}",
                st[i]
            );
        }
        let v_true = 0.5 * (1.0 + 0.1 * PI.powi(4) / 5.0).powi(2)
            + 49.0 / 8.0
            + 0.01 * PI.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
        assert!(
            (res.variance / v_true - 1.0).abs() < 0.03,
            "V {} vs {v_true}",
            res.variance
        );
        let mut covered = 0;
        for (i, ix) in res.indices.iter().enumerate() {
            eprintln!(
                "x{}: S1 {:.4} [{:.4}, {:.4}] (true {:.4}); ST {:.4} [{:.4}, {:.4}] (true {:.4})",
                i + 1,
                ix.first,
                ix.first_lo,
                ix.first_hi,
                s1[i],
                ix.total,
                ix.total_lo,
                ix.total_hi,
                st[i]
            );
            assert!((ix.first - s1[i]).abs() < 0.03, "S1[{i}] {ix:?}");
            assert!((ix.total - st[i]).abs() < 0.03, "ST[{i}] {ix:?}");
            assert!(ix.first_lo <= ix.first && ix.first <= ix.first_hi, "{ix:?}");
            assert!(ix.total_lo <= ix.total && ix.total <= ix.total_hi, "{ix:?}");
            assert!(
                ix.first_lo < ix.first_hi && ix.total_lo < ix.total_hi,
                "{ix:?}"
            );
            covered += usize::from(ix.first_lo <= s1[i] && s1[i] <= ix.first_hi);
            covered += usize::from(ix.total_lo <= st[i] && st[i] <= ix.total_hi);
        }
        // Six 95 % intervals: at least five cover the truth unless the intervals are too
        // narrow (P(≤ 4 of 6) ≈ 0.2 % if they are right and independent).
        assert!(
            covered >= 5,
            "only {covered} of 6 intervals cover the truth"
        );
    }

    #[test]
    fn sobol_intervals_shrink_with_n() {
        let d = 3;
        let widths = |n: usize| {
            let y = run_sobol(ishigami, d, n, 77);
            let res = sobol_indices(&y, d, n, false, 300, 0.95, 3).unwrap();
            res.indices
                .iter()
                .flat_map(|ix| [ix.first_hi - ix.first_lo, ix.total_hi - ix.total_lo])
                .collect::<Vec<_>>()
        };
        let (coarse, fine) = (widths(1 << 9), widths(1 << 13));
        for (c, f) in coarse.iter().zip(&fine) {
            // 16 times the samples: widths ÷ 4 in theory; ÷ 2 leaves room for the noise.
            assert!(*f < 0.5 * c, "width {f} at n = 2^13 vs {c} at n = 2^9");
        }
    }

    #[test]
    fn sobol_bootstrap_is_calibrated_over_seeds() {
        // Over 40 independent designs at n = 2^9, the 95 % intervals of the six Ishigami
        // indices should cover the truth about 95 % of the time, and the bootstrap standard
        // error (width / 3.92) should match the spread of the estimates across designs.
        let (d, n, seeds) = (3, 1 << 9, 40u64);
        let (s1, st) = ishigami_truth();
        let truth = [s1[0], st[0], s1[1], st[1], s1[2], st[2]];
        let mut covered = 0;
        let mut est = vec![Vec::new(); 6];
        let mut half = [0.0; 6];
        for seed in 0..seeds {
            let y = run_sobol(ishigami, d, n, 1000 + seed);
            let res = sobol_indices(&y, d, n, false, 200, 0.95, seed).unwrap();
            for (i, ix) in res.indices.iter().enumerate() {
                for (k, (v, lo, hi)) in [
                    (ix.first, ix.first_lo, ix.first_hi),
                    (ix.total, ix.total_lo, ix.total_hi),
                ]
                .into_iter()
                .enumerate()
                {
                    let j = 2 * i + k;
                    covered += usize::from(lo <= truth[j] && truth[j] <= hi);
                    est[j].push(v);
                    half[j] += (hi - lo) / 3.92 / seeds as f64;
                }
            }
        }
        let trials = 6 * seeds as usize;
        // Binomial(240, 0.95) has mean 228 and sd 3.4; 204 is 85 %.
        assert!(
            covered >= trials * 85 / 100,
            "coverage {covered} of {trials}"
        );
        for j in 0..6 {
            let m = est[j].iter().sum::<f64>() / seeds as f64;
            let sd =
                (est[j].iter().map(|e| (e - m).powi(2)).sum::<f64>() / (seeds - 1) as f64).sqrt();
            let ratio = half[j] / sd;
            // The sample sd of 40 values is within about ±30 % of the truth with ~99 %
            // probability (more for the heavy-tailed S1 of x3; measured ratios 1.03–1.34).
            // Resampling half as many blocks would give √2.
            assert!(
                (0.7..1.5).contains(&ratio),
                "index {j}: bootstrap se {} vs spread {sd}",
                half[j]
            );
        }
    }

    #[test]
    fn sobol_of_a_linear_model_matches_the_variance_shares() {
        // y = x1 + 2 x2 − 3 x3 + 0 x4 with uniform x: V_i = c_i²/12, S_i = S_T,i = c_i²/14.
        let c = [1.0, 2.0, -3.0, 0.0];
        let f = |x: &[f64]| x.iter().zip(&c).map(|(x, c)| c * x).sum::<f64>();
        let (d, n) = (4, 1 << 13);
        let y = run_sobol(f, d, n, 9);
        let res = sobol_indices(&y, d, n, false, 200, 0.95, 9).unwrap();
        assert!(
            (res.variance - 14.0 / 12.0).abs() < 0.05,
            "{}",
            res.variance
        );
        for (ix, c) in res.indices.iter().zip(&c) {
            let s = c * c / 14.0;
            assert!((ix.first - s).abs() < 0.03, "{ix:?} vs {s}");
            assert!((ix.total - s).abs() < 0.03, "{ix:?} vs {s}");
        }
        // An input the model ignores has f(A) = f(AB^(4)) bit for bit: S_T = 0 exactly.
        let ignored = res.indices[3];
        assert_eq!(
            (ignored.total, ignored.total_lo, ignored.total_hi),
            (0.0, 0.0, 0.0)
        );
    }

    #[test]
    fn sobol_estimators_by_hand() {
        // d = 1, two blocks [f(A), f(B), f(AB)]: [0, 2, 1] and [4, 6, 3]. Centred on the
        // mean 8/3 of all six values: A = (−8/3, 4/3), B = (−2/3, 10/3), AB = (−5/3, 1/3).
        // V is the variance (divisor 2N = 4) of {0, 2, 4, 6}: 5. S_T = (1/4)(1 + 1)/V = 0.1,
        // S_1 = (1/2)((−2/3)(1) + (10/3)(−1))/V = −0.4.
        let y = [0.0, 2.0, 1.0, 4.0, 6.0, 3.0];
        let res = sobol_indices(&y, 1, 2, false, 0, 0.95, 0).unwrap();
        assert_eq!(res.blocks_used, 2);
        assert!((res.variance - 5.0).abs() < 1e-14, "{}", res.variance);
        let ix = res.indices[0];
        assert!((ix.total - 0.1).abs() < 1e-15, "{ix:?}");
        assert!((ix.first + 0.4).abs() < 1e-15, "{ix:?}");
        // Shifting the output changes nothing but rounding (the estimators see it centred);
        // scaling leaves the indices.
        let shifted: Vec<f64> = y.iter().map(|v| 3.0 * v + 1e6).collect();
        let s = sobol_indices(&shifted, 1, 2, false, 0, 0.95, 0)
            .unwrap()
            .indices[0];
        assert!(
            (s.total - 0.1).abs() < 1e-9 && (s.first + 0.4).abs() < 1e-9,
            "{s:?}"
        );
    }

    #[test]
    fn sobol_nan_excludes_its_block() {
        let f = |x: &[f64]| x[0] + 2.0 * x[1] * x[2];
        let (d, n) = (3, 256);
        let mut y = run_sobol(f, d, n, 4);
        let clean = sobol_indices(&y, d, n, false, 100, 0.9, 8).unwrap();
        assert_eq!(clean.blocks_used, n);
        let width = d + 2;
        y[5 * width + 3] = f64::NAN;
        y[9 * width] = f64::INFINITY;
        y[9 * width + 1] = f64::NAN;
        let dirty = sobol_indices(&y, d, n, false, 100, 0.9, 8).unwrap();
        assert_eq!(dirty.blocks_used, n - 2);
        for ix in &dirty.indices {
            let all = [
                ix.first,
                ix.first_lo,
                ix.first_hi,
                ix.total,
                ix.total_lo,
                ix.total_hi,
            ];
            assert!(all.iter().all(|v| v.is_finite()), "{ix:?}");
        }
        assert!(dirty.variance.is_finite());
        // Exactly as if the two blocks had never been run.
        let kept: Vec<f64> = y
            .chunks_exact(width)
            .enumerate()
            .filter(|(j, _)| *j != 5 && *j != 9)
            .flat_map(|(_, b)| b.iter().copied())
            .collect();
        assert_eq!(
            sobol_indices(&kept, d, n - 2, false, 100, 0.9, 8),
            Some(dirty)
        );
    }

    #[test]
    fn sobol_constant_output_gives_zeros() {
        let (d, n) = (3, 64);
        let y = vec![0.1; n * (d + 2)];
        let res = sobol_indices(&y, d, n, false, 50, 0.95, 0).unwrap();
        assert_eq!(res.variance, 0.0);
        assert_eq!(res.blocks_used, n);
        assert_eq!(res.indices, vec![SobolIndex::ZERO; d]);
        // A constant with a NaN block is still constant.
        let mut y = y;
        y[7] = f64::NAN;
        let res = sobol_indices(&y, d, n, false, 50, 0.95, 0).unwrap();
        assert_eq!((res.blocks_used, res.variance), (n - 1, 0.0));
        assert_eq!(res.indices, vec![SobolIndex::ZERO; d]);
    }

    #[test]
    fn sobol_needs_two_blocks() {
        let d = 2;
        assert_eq!(sobol_indices(&[], d, 0, false, 10, 0.95, 0), None);
        let y = run_sobol(|x| x[0] + x[1], d, 1, 0);
        assert_eq!(sobol_indices(&y, d, 1, false, 10, 0.95, 0), None);
        let mut y = run_sobol(|x| x[0] + x[1], d, 3, 0);
        y[0] = f64::NAN;
        y[d + 2 + 1] = f64::NAN;
        assert_eq!(sobol_indices(&y, d, 3, false, 10, 0.95, 0), None);
        y[0] = 0.5;
        assert_eq!(
            sobol_indices(&y, d, 3, false, 10, 0.95, 0)
                .unwrap()
                .blocks_used,
            2
        );
    }

    #[test]
    fn sobol_is_deterministic_and_zero_resamples_give_point_intervals() {
        let (d, n) = (3, 128);
        let y = run_sobol(ishigami, d, n, 1);
        let a = sobol_indices(&y, d, n, false, 50, 0.95, 2).unwrap();
        assert_eq!(a, sobol_indices(&y, d, n, false, 50, 0.95, 2).unwrap());
        assert_ne!(a, sobol_indices(&y, d, n, false, 50, 0.95, 3).unwrap());
        let p = sobol_indices(&y, d, n, false, 0, 0.95, 2).unwrap();
        for (ix, jx) in p.indices.iter().zip(&a.indices) {
            assert_eq!((ix.first, ix.total), (jx.first, jx.total));
            assert_eq!((ix.first_lo, ix.first_hi), (ix.first, ix.first));
            assert_eq!((ix.total_lo, ix.total_hi), (ix.total, ix.total));
        }
    }

    /// SALib's order of a block (A, AB^(1)..AB^(d), [BA^(1)..BA^(d),] B) to poromix's
    /// (A, B, AB^(1)..AB^(d), [BA^(1)..BA^(d)]); `from_second` reads SALib's second-order
    /// layout (dropping its BA rows when `second_order` is false).
    fn from_salib(y: &[f64], d: usize, from_second: bool, second_order: bool) -> Vec<f64> {
        let step = saltelli_block(d, from_second);
        y.chunks_exact(step)
            .flat_map(|b| {
                let mut out = vec![b[0], b[step - 1]];
                out.extend_from_slice(&b[1..=d]);
                if second_order {
                    out.extend_from_slice(&b[d + 1..=2 * d]);
                }
                out
            })
            .collect()
    }

    #[test]
    fn sobol_equals_salib_on_its_fixture() {
        // tests/fixtures/salib: Ishigami plus an ignored x4 on SALib's Sobol' sample
        // (N = 64, d = 4), analysed by SALib 1.6.0 (make_fixtures.py, README.md there).
        let ys: Vec<f64> = include_str!("../../../tests/fixtures/salib/sobol_y.csv")
            .lines()
            .skip(1)
            .map(|l| l.parse().unwrap())
            .collect();
        let want: serde_json::Value = serde_json::from_str(include_str!(
            "../../../tests/fixtures/salib/sobol_indices.json"
        ))
        .unwrap();
        let (d, n) = (4, 64);
        let list = |v: &serde_json::Value| -> Vec<f64> {
            v.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        };
        for (key, second_order) in [("first", false), ("second", true)] {
            let y = from_salib(&ys, d, true, second_order);
            let res = sobol_indices(&y, d, n, second_order, 1000, 0.95, 5).unwrap();
            let w = &want[key];
            let (s1, st) = (list(&w["S1"]), list(&w["ST"]));
            let (s1c, stc) = (list(&w["S1_conf"]), list(&w["ST_conf"]));
            let mut worst = [0.0_f64; 3];
            for (i, ix) in res.indices.iter().enumerate() {
                worst[0] = worst[0].max((ix.first - s1[i]).abs());
                worst[1] = worst[1].max((ix.total - st[i]).abs());
                // SALib's conf is 1.96 bootstrap standard deviations: ours, of the same
                // resampling with other draws, within 10 %; the percentile interval of the
                // same replicates is about as wide.
                for (width, sd, conf) in [
                    (ix.first_hi - ix.first_lo, ix.first_sd, s1c[i]),
                    (ix.total_hi - ix.total_lo, ix.total_sd, stc[i]),
                ] {
                    if conf == 0.0 {
                        assert_eq!((width, sd), (0.0, 0.0), "{key} x{}: {ix:?}", i + 1);
                    } else {
                        let (ratio, half) = (1.96 * sd / conf, width / 2.0 / conf);
                        eprintln!(
                            "{key} x{}: 1.96 sd / SALib conf {ratio:.3}, half-width / conf {half:.3}",
                            i + 1
                        );
                        assert!((0.9..=1.1).contains(&ratio), "{key} x{}: {ratio}", i + 1);
                        assert!((0.75..1.33).contains(&half), "{key} x{}: {half}", i + 1);
                    }
                }
            }
            // x4 is ignored: f(AB^(4)) = f(A) bit for bit, both indices exactly 0.
            assert_eq!((res.indices[3].first, res.indices[3].total), (0.0, 0.0));
            if second_order {
                let s2: Vec<Vec<f64>> = w["S2"].as_array().unwrap().iter().map(list).collect();
                assert_eq!(res.second.len(), d * (d - 1) / 2);
                for p in &res.second {
                    worst[2] = worst[2].max((p.value - s2[p.i][p.j]).abs());
                    assert!(p.lo <= p.value && p.value <= p.hi, "{p:?}");
                }
            }
            eprintln!(
                "{key}: max |poromix − SALib| S1 {:.1e}, ST {:.1e}, S2 {:.1e}",
                worst[0], worst[1], worst[2]
            );
            assert!(worst.iter().all(|&e| e < 1e-6), "{key}: {worst:?}");
        }
    }

    #[test]
    fn second_order_design_and_indices() {
        // BA^(i) is B with A's i-th coordinate; A and B are the first-order design's.
        let (d, n) = (3, 20);
        let rows = saltelli_design(d, n, true, 4);
        assert_eq!(rows.len(), n * saltelli_block(d, true));
        let first = saltelli_design(d, n, false, 4);
        for (block, short) in rows.chunks_exact(2 * d + 2).zip(first.chunks_exact(d + 2)) {
            assert_eq!(bits(&block[..d + 2]), bits(short));
            for i in 0..d {
                for k in 0..d {
                    let want = if k == i { block[0][k] } else { block[1][k] };
                    assert_eq!(block[2 + d + i][k].to_bits(), want.to_bits());
                }
            }
        }
        // y = x1 + x2 x3 on the unit cube: V_1 = 1/12, V_2 = V_3 = Var(x/2) = 1/48,
        // Var(x2 x3) = 1/9 − 1/16 = 7/144, so V_23 = 7/144 − 2/48 = 1/144 and V = 19/144.
        let f = |x: &[f64]| x[0] + x[1] * x[2];
        let n = 1 << 14;
        let y: Vec<f64> = saltelli_design(d, n, true, 8)
            .iter()
            .map(|x| f(x))
            .collect();
        let res = sobol_indices(&y, d, n, true, 100, 0.95, 1).unwrap();
        let v = 1.0 / 12.0 + 2.0 / 48.0 + 1.0 / 144.0;
        let want = [(0, 1, 0.0), (0, 2, 0.0), (1, 2, 1.0 / 144.0 / v)];
        for (p, (i, j, s)) in res.second.iter().zip(want) {
            assert_eq!((p.i, p.j), (i, j));
            assert!((p.value - s).abs() < 0.03, "{p:?} vs {s}");
            assert!(p.lo <= s && s <= p.hi, "{p:?} vs {s}");
        }
        // The first-order and total indices are those of the same A, B, AB rows alone, but
        // for the centring (the BA rows move the mean): close, not equal.
        let short = sobol_indices(&from_poromix_first(&y, d), d, n, false, 0, 0.95, 1).unwrap();
        for (a, b) in res.indices.iter().zip(&short.indices) {
            assert!((a.total - b.total).abs() < 1e-12, "{a:?} {b:?}");
            assert!((a.first - b.first).abs() < 0.01, "{a:?} {b:?}");
        }
    }

    /// The first-order rows (A, B, AB) of a second-order design's outputs.
    fn from_poromix_first(y: &[f64], d: usize) -> Vec<f64> {
        y.chunks_exact(2 * d + 2)
            .flat_map(|b| b[..d + 2].iter().copied())
            .collect()
    }

    #[test]
    #[should_panic(expected = "outputs for a design")]
    fn sobol_rejects_a_short_output() {
        sobol_indices(&[1.0; 9], 2, 2, false, 10, 0.95, 0);
    }
}
