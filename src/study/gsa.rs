//! Global sensitivity analysis: sample designs and estimators on the unit hypercube
//! `[0, 1]^d`, pure and dependency-free (no simulator involved: the caller maps each
//! coordinate to its parameter's range, runs the model on every design row and hands the
//! outputs back).
//!
//! # Sobol indices
//!
//! [`saltelli_design`] draws two independent uniform (pseudo-random, not quasi-random)
//! samples `A` and `B` of `n` points and, for each input `i`, the matrix `AB^(i)`: `A` with its
//! `i`-th column taken from `B` (Saltelli et al. 2010, §3). That costs `n (d + 2)` model runs.
//! [`sobol_indices`] estimates, over the `N` blocks whose outputs are all finite,
//!
//! - `V`, the sample variance (divisor `2N − 1`) of the `2N` values `f(A)_j`, `f(B)_j`;
//! - the total effect `S_T,i = (1/2N) Σ_j (f(A)_j − f(AB^(i))_j)² / V` — Jansen's (1999)
//!   estimator of `E[Var(Y | X_~i)]`, Saltelli et al. (2010), Table 2 (f);
//! - the first-order index `S_i = (V − (1/2N) Σ_j (f(B)_j − f(AB^(i))_j)²) / V` — the same
//!   Jansen difference form for `V − E[Var(Y | X_i)] = Var(E[Y | X_i])` (`B` and `AB^(i)`
//!   share only `x_i`).
//!
//! Both are differences of squares, so they never lose precision to a large mean, and the
//! total index of an input the output does not depend on is exactly 0. Confidence intervals
//! are percentile bootstrap intervals (Efron & Tibshirani 1993, ch. 13) over the blocks:
//! a block (`A_j`, `B_j` and its `d` mixed rows) is the unit of resampling, so the
//! correlation between `V` and the numerators is kept. The Monte Carlo error decreases as
//! `N^(−1/2)`.
//!
//! # Morris elementary effects
//!
//! [`morris_design`] builds `r` one-at-a-time trajectories on a `p`-level grid with step
//! `Δ = p / (2 (p − 1))` (Morris 1991). With `p` even, from every grid level exactly one of
//! `±Δ` stays in `[0, 1]`, so a uniform start on the whole grid with that forced direction is
//! Morris's random orientation `B*` (start in the lower half, random sign) in other words.
//! [`morris_indices`] computes, per input, the mean `μ` of the elementary effects, the
//! mean `μ*` of their absolute values (Campolongo et al. 2007), their standard deviation
//! `σ` (Morris 1991), and a percentile bootstrap interval for `μ*` over the trajectories.
//!
//! # Random numbers
//!
//! [`Rng`] is xoshiro256** (Blackman & Vigna 2021) with its state filled by SplitMix64
//! (Steele, Lea & Flood 2014) from a 64-bit seed, as the xoshiro authors recommend; bounded
//! integers use Lemire's (2019) multiply-and-reject method, so they are exactly uniform.
//! Everything is deterministic: the same arguments give the same bits on every platform.
//! Designs take draws row by row, so a design with more base samples (or trajectories)
//! starts with the smaller one of the same seed; the bootstraps draw from their own streams
//! derived from their seed, so reusing the design's seed for them is harmless.
//!
//! # References
//!
//! - Saltelli, A., Annoni, P., Azzini, I., Campolongo, F., Ratto, M., Tarantola, S. (2010).
//!   Variance based sensitivity analysis of model output. Design and estimator for the total
//!   sensitivity index. *Computer Physics Communications* 181(2), 259–270.
//! - Jansen, M. J. W. (1999). Analysis of variance designs for model output.
//!   *Computer Physics Communications* 117(1–2), 35–43.
//! - Morris, M. D. (1991). Factorial sampling plans for preliminary computational
//!   experiments. *Technometrics* 33(2), 161–174.
//! - Campolongo, F., Cariboni, J., Saltelli, A. (2007). An effective screening design for
//!   sensitivity analysis of large models. *Environmental Modelling & Software* 22(10),
//!   1509–1518.
//! - Efron, B., Tibshirani, R. J. (1993). *An Introduction to the Bootstrap*. Chapman & Hall.
//! - Blackman, D., Vigna, S. (2021). Scrambled linear pseudorandom number generators.
//!   *ACM Transactions on Mathematical Software* 47(4), 36.
//! - Steele, G. L., Lea, D., Flood, C. H. (2014). Fast splittable pseudorandom number
//!   generators. *OOPSLA 2014*, 453–472.
//! - Lemire, D. (2019). Fast random integer generation in an interval.
//!   *ACM Transactions on Modeling and Computer Simulation* 29(1), 3.

/// SplitMix64's increment (the golden ratio in 64-bit fixed point).
const SPLITMIX_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// Seed offsets of the bootstrap streams, so they differ from a design drawn with the
/// same seed.
const SOBOL_BOOTSTRAP_STREAM: u64 = 0x50B0_1B00_7C0F_FEE5;
const MORRIS_BOOTSTRAP_STREAM: u64 = 0x3022_1500_E1E3_E575;

/// One SplitMix64 step: advances `state` and returns the next output.
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(SPLITMIX_GAMMA);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Deterministic PRNG: xoshiro256** (Blackman & Vigna 2021), its 256-bit state filled from
/// the seed by four SplitMix64 outputs (never all zero, since SplitMix64's output function
/// is a bijection of its counter). Not cryptographic; period 2^256 − 1.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rng {
    s: [u64; 4],
}

impl Rng {
    /// The generator for `seed`; every seed, including 0, gives a valid state.
    pub fn new(seed: u64) -> Self {
        let mut sm = seed;
        let s = [
            splitmix64(&mut sm),
            splitmix64(&mut sm),
            splitmix64(&mut sm),
            splitmix64(&mut sm),
        ];
        Self { s }
    }

    /// The next 64 random bits (xoshiro256**).
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in [0, 1): the top 53 bits of [`Rng::next_u64`] times 2^−53, so every value
    /// is a multiple of 2^−53 and 1 is never returned.
    pub fn uniform(&mut self) -> f64 {
        const SCALE: f64 = 1.0 / (1u64 << 53) as f64;
        (self.next_u64() >> 11) as f64 * SCALE
    }

    /// Uniform integer in 0..n (n > 0), exactly uniform (Lemire 2019: the high word of a
    /// 64 × 64-bit product, rejecting the few low words that would bias it).
    ///
    /// # Panics
    /// If `n == 0`.
    pub fn below(&mut self, n: usize) -> usize {
        assert!(n > 0, "Rng::below: the range 0..n is empty (n = 0)");
        let n = n as u64;
        let mut m = u128::from(self.next_u64()) * u128::from(n);
        if (m as u64) < n {
            let threshold = n.wrapping_neg() % n;
            while (m as u64) < threshold {
                m = u128::from(self.next_u64()) * u128::from(n);
            }
        }
        (m >> 64) as usize
    }
}

/// Saltelli design: `n` base samples in d dimensions. Returns n*(d+2) points (each a
/// `Vec<f64>` of length d), laid out in blocks of d+2 per base sample j:
/// `[A_j, B_j, AB_j^(1), ..., AB_j^(d)]`, where A and B are two independent uniform samples
/// and AB^(i) is A with its i-th coordinate taken from B.
/// (Block layout matters: a run can be resumed or sliced by row, and block j is complete
/// when its d+2 rows are.)
///
/// Every coordinate is in [0, 1). Block j draws `A_j` then `B_j` from [`Rng::new`]`(seed)`,
/// coordinate by coordinate, so the design for `n` base samples is the first `n (d + 2)`
/// rows of the design for any larger `n` with the same seed: a study can be extended.
pub fn saltelli_design(d: usize, n: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = Rng::new(seed);
    let mut rows = Vec::with_capacity(n * (d + 2));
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
    }
    rows
}

/// One parameter's Sobol indices with bootstrap intervals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SobolIndex {
    /// First-order index `S_i` (Jansen form; can be slightly negative for an unimportant
    /// input, by sampling error).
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
    };
}

/// Result of [`sobol_indices`].
#[derive(Debug, Clone, PartialEq)]
pub struct SobolResult {
    /// One entry per input, in coordinate order.
    pub indices: Vec<SobolIndex>,
    /// blocks used (all d+2 outputs finite)
    pub blocks_used: usize,
    /// variance of the output
    pub variance: f64,
}

/// Panics unless `confidence` is strictly between 0 and 1.
fn check_confidence(confidence: f64) {
    assert!(
        confidence > 0.0 && confidence < 1.0,
        "confidence must be in (0, 1), got {confidence}"
    );
}

/// Quantile `q` of sorted, non-empty `sorted`, interpolating linearly between order
/// statistics (Hyndman & Fan type 7).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let h = q * (sorted.len() - 1) as f64;
    let lo = (h.floor() as usize).min(sorted.len() - 1);
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Percentile interval at `confidence` of the bootstrap replicates `values` (sorted in
/// place); `fallback` at both ends when there are none.
fn percentile_interval(values: &mut [f64], confidence: f64, fallback: f64) -> (f64, f64) {
    if values.is_empty() {
        return (fallback, fallback);
    }
    values.sort_by(f64::total_cmp);
    let tail = 0.5 * (1.0 - confidence);
    (quantile(values, tail), quantile(values, 1.0 - tail))
}

/// `y` holds one output per design row (same order as [`saltelli_design`], length
/// n*(d+2)); non-finite values (NaN: run stopped / undefined) exclude their whole block.
/// Jansen estimators (Saltelli et al. 2010, Table 2 (f) and (b)-variant):
///   V = variance of all f(A) and f(B) values of the used blocks,
///   S_T,i = (1/2N) Σ_j (f(A)_j − f(AB^(i))_j)² / V,
///   S_i = (V − (1/2N) Σ_j (f(B)_j − f(AB^(i))_j)²) / V,
/// with N the number of used blocks and V the sample variance (divisor 2N − 1, computed
/// about the first used value, so a constant output gives exactly 0).
///
/// Bootstrap: resample the used blocks with replacement `resamples` times (seeded),
/// percentile interval at `confidence` (e.g. 0.95); with `resamples == 0` the intervals
/// have zero width at the estimates. A replicate whose `f(A)`, `f(B)` values are all equal
/// counts as indices 0, like a constant output.
///
/// Zero variance (constant output) → indices are 0 with 0-width intervals (not NaN);
/// fewer than 2 used blocks → `None`.
///
/// # Panics
/// If `y.len() != n * (d + 2)` (pass NaN for rows not run) or `confidence` is not in (0, 1).
pub fn sobol_indices(
    y: &[f64],
    d: usize,
    n: usize,
    resamples: usize,
    confidence: f64,
    seed: u64,
) -> Option<SobolResult> {
    let width = d + 2;
    assert_eq!(
        y.len(),
        n * width,
        "sobol_indices: {} outputs for a design of n (d + 2) = {} rows (n = {n}, d = {d})",
        y.len(),
        n * width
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
    let count = 2.0 * used as f64;

    // Variance of the f(A), f(B) values, two-pass about the first value (exact 0 for a
    // constant output, no cancellation for a large mean).
    let shift = blocks[0][0];
    let mean = blocks
        .iter()
        .map(|b| (b[0] - shift) + (b[1] - shift))
        .sum::<f64>()
        / count;
    let deviations = |b: &[f64]| ((b[0] - shift) - mean, (b[1] - shift) - mean);
    let variance = blocks
        .iter()
        .map(|b| {
            let (da, db) = deviations(b);
            da * da + db * db
        })
        .sum::<f64>()
        / (count - 1.0);
    if variance <= 0.0 || variance.is_nan() {
        return Some(SobolResult {
            indices: vec![SobolIndex::ZERO; d],
            blocks_used: used,
            variance: 0.0,
        });
    }

    // Per block: [da + db, da² + db², (f(A) − f(AB^(i)))² for i, (f(B) − f(AB^(i)))² for i].
    let stride = 2 + 2 * d;
    let mut terms = Vec::with_capacity(used * stride);
    for b in &blocks {
        let (da, db) = deviations(b);
        terms.push(da + db);
        terms.push(da * da + db * db);
        terms.extend((0..d).map(|i| (b[0] - b[2 + i]).powi(2)));
        terms.extend((0..d).map(|i| (b[1] - b[2 + i]).powi(2)));
    }
    let mut sums = vec![0.0; d];
    for row in terms.chunks_exact(stride) {
        for (s, t) in sums.iter_mut().zip(&row[2..]) {
            *s += t;
        }
    }
    let mut sums_b = vec![0.0; d];
    for row in terms.chunks_exact(stride) {
        for (s, t) in sums_b.iter_mut().zip(&row[2 + d..]) {
            *s += t;
        }
    }
    // (first, total) from the sums of squared differences and the variance.
    let jansen = |sum_a: f64, sum_b: f64, v: f64| (1.0 - sum_b / count / v, sum_a / count / v);
    let estimates: Vec<(f64, f64)> = (0..d)
        .map(|i| jansen(sums[i], sums_b[i], variance))
        .collect();

    // Bootstrap over blocks.
    let mut rng = Rng::new(seed ^ SOBOL_BOOTSTRAP_STREAM);
    let mut first_reps = vec![Vec::with_capacity(resamples); d];
    let mut total_reps = vec![Vec::with_capacity(resamples); d];
    let mut acc = vec![0.0; stride];
    for _ in 0..resamples {
        acc.fill(0.0);
        for _ in 0..used {
            let row = &terms[rng.below(used) * stride..][..stride];
            for (a, t) in acc.iter_mut().zip(row) {
                *a += t;
            }
        }
        let v = (acc[1] - acc[0] * acc[0] / count) / (count - 1.0);
        for i in 0..d {
            let (first, total) = if v > 0.0 {
                jansen(acc[2 + i], acc[2 + d + i], v)
            } else {
                (0.0, 0.0)
            };
            first_reps[i].push(first);
            total_reps[i].push(total);
        }
    }

    let indices = (0..d)
        .map(|i| {
            let (first, total) = estimates[i];
            let (first_lo, first_hi) = percentile_interval(&mut first_reps[i], confidence, first);
            let (total_lo, total_hi) = percentile_interval(&mut total_reps[i], confidence, total);
            SobolIndex {
                first,
                first_lo,
                first_hi,
                total,
                total_lo,
                total_hi,
            }
        })
        .collect();
    Some(SobolResult {
        indices,
        blocks_used: used,
        variance,
    })
}

/// Morris design: `r` trajectories of d+1 points each on a `levels`-level grid (levels
/// even, e.g. 4), step Δ = levels/(2(levels−1)), random start points on the grid, random
/// coordinate order, each step changes exactly one coordinate by +Δ or −Δ (staying in
/// `[0, 1]`). Returns r*(d+1) points, trajectory by trajectory.
///
/// The grid is `{0, 1/(p−1), ..., 1}` with `p = levels`. The start is uniform on the grid
/// and the order a uniform random permutation ([`Rng::new`]`(seed)`, trajectory by
/// trajectory, so fewer trajectories are a prefix of more with the same seed); the sign of
/// each step is the only one that stays in `[0, 1]` (`+Δ` from the lower half of the levels,
/// `−Δ` from the upper half).
///
/// # Panics
/// If `levels` is odd or less than 2.
pub fn morris_design(d: usize, r: usize, levels: usize, seed: u64) -> Vec<Vec<f64>> {
    assert!(
        levels >= 2 && levels.is_multiple_of(2),
        "morris_design: levels must be even and at least 2, got {levels}"
    );
    let half = levels / 2;
    let top = (levels - 1) as f64;
    let grid = |k: &[usize]| k.iter().map(|&k| k as f64 / top).collect::<Vec<f64>>();
    let mut rng = Rng::new(seed);
    let mut points = Vec::with_capacity(r * (d + 1));
    let mut level = vec![0usize; d];
    let mut order: Vec<usize> = Vec::with_capacity(d);
    for _ in 0..r {
        for k in level.iter_mut() {
            *k = rng.below(levels);
        }
        order.clear();
        order.extend(0..d);
        for i in (1..d).rev() {
            order.swap(i, rng.below(i + 1));
        }
        points.push(grid(&level));
        for &i in &order {
            level[i] = if level[i] < half {
                level[i] + half
            } else {
                level[i] - half
            };
            points.push(grid(&level));
        }
    }
    points
}

/// One parameter's Morris screening measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MorrisIndex {
    /// Mean elementary effect `μ` (effects of opposite signs cancel).
    pub mu: f64,
    /// Mean absolute elementary effect `μ*` (Campolongo et al. 2007).
    pub mu_star: f64,
    /// Sample standard deviation `σ` of the elementary effects (nonlinearity or
    /// interactions); 0 for a single effect.
    pub sigma: f64,
    /// Lower end of the bootstrap percentile interval of `mu_star`.
    pub mu_star_lo: f64,
    /// Upper end of the bootstrap percentile interval of `mu_star`.
    pub mu_star_hi: f64,
    /// effects used
    pub effects: usize,
}

/// Elementary effects from the design points `x` (as from [`morris_design`]) and outputs
/// `y` (one per point): within each trajectory, consecutive points differ in one
/// coordinate i; EE_i = (y_{k+1} − y_k)/(x_{k+1,i} − x_{k,i}). The coordinate is identified
/// from the points themselves (the design's internal order is not assumed). Effects with a
/// non-finite y are skipped.
///
/// mu = mean EE, mu_star = mean |EE|, sigma = sample standard deviation (n−1) of EE (0 for
/// one effect), mu_star interval by bootstrap over the trajectories (resampled with
/// replacement, each bringing its effects; seeded, `resamples`, `confidence`). With
/// `resamples == 0` the interval has zero width at `mu_star`. An input with no usable
/// effect gets NaN measures and `effects == 0`.
///
/// # Panics
/// If `x.len() != y.len()`, `x.len()` is not a multiple of `d + 1`, a point does not have
/// `d` coordinates, two consecutive points of a trajectory do not differ in exactly one
/// coordinate, a coordinate changes twice in one trajectory, or `confidence` is not in
/// (0, 1).
pub fn morris_indices(
    x: &[Vec<f64>],
    y: &[f64],
    d: usize,
    resamples: usize,
    confidence: f64,
    seed: u64,
) -> Vec<MorrisIndex> {
    let len = d + 1;
    assert_eq!(
        x.len(),
        y.len(),
        "morris_indices: {} points but {} outputs",
        x.len(),
        y.len()
    );
    assert!(
        x.len().is_multiple_of(len),
        "morris_indices: {} points are not whole trajectories of d + 1 = {len}",
        x.len()
    );
    check_confidence(confidence);
    let r = x.len() / len;

    // effects[t * d + i]: trajectory t's effect of input i, NaN when skipped.
    let mut effects = vec![f64::NAN; r * d];
    let mut seen = vec![false; d];
    for t in 0..r {
        seen.fill(false);
        for k in t * len..(t + 1) * len - 1 {
            let (p, q) = (&x[k], &x[k + 1]);
            assert!(
                p.len() == d && q.len() == d,
                "morris_indices: point {k} or {} does not have d = {d} coordinates",
                k + 1
            );
            let mut changed = (0..d).filter(|&i| p[i] != q[i]);
            let (Some(i), None) = (changed.next(), changed.next()) else {
                panic!(
                    "morris_indices: points {k} and {} (trajectory {t}) do not differ in exactly one coordinate",
                    k + 1
                );
            };
            assert!(
                !seen[i],
                "morris_indices: coordinate {i} changes twice in trajectory {t}"
            );
            seen[i] = true;
            let ee = (y[k + 1] - y[k]) / (q[i] - p[i]);
            if y[k].is_finite() && y[k + 1].is_finite() && ee.is_finite() {
                effects[t * d + i] = ee;
            }
        }
    }

    let mut rng = Rng::new(seed ^ MORRIS_BOOTSTRAP_STREAM);
    let mut reps = vec![Vec::with_capacity(resamples); d];
    if r > 0 {
        let mut sum = vec![0.0; d];
        let mut cnt = vec![0usize; d];
        for _ in 0..resamples {
            sum.fill(0.0);
            cnt.fill(0);
            for _ in 0..r {
                let t = rng.below(r);
                for (i, &ee) in effects[t * d..(t + 1) * d].iter().enumerate() {
                    if !ee.is_nan() {
                        sum[i] += ee.abs();
                        cnt[i] += 1;
                    }
                }
            }
            for i in 0..d {
                if cnt[i] > 0 {
                    reps[i].push(sum[i] / cnt[i] as f64);
                }
            }
        }
    }

    (0..d)
        .map(|i| {
            let ee: Vec<f64> = (0..r)
                .map(|t| effects[t * d + i])
                .filter(|e| !e.is_nan())
                .collect();
            let k = ee.len();
            if k == 0 {
                return MorrisIndex {
                    mu: f64::NAN,
                    mu_star: f64::NAN,
                    sigma: f64::NAN,
                    mu_star_lo: f64::NAN,
                    mu_star_hi: f64::NAN,
                    effects: 0,
                };
            }
            let mu = ee.iter().sum::<f64>() / k as f64;
            let mu_star = ee.iter().map(|e| e.abs()).sum::<f64>() / k as f64;
            let sigma = if k > 1 {
                (ee.iter().map(|e| (e - mu).powi(2)).sum::<f64>() / (k - 1) as f64).sqrt()
            } else {
                0.0
            };
            let (mu_star_lo, mu_star_hi) = percentile_interval(&mut reps[i], confidence, mu_star);
            MorrisIndex {
                mu,
                mu_star,
                sigma,
                mu_star_lo,
                mu_star_hi,
                effects: k,
            }
        })
        .collect()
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
        saltelli_design(d, n, seed).iter().map(|x| f(x)).collect()
    }

    fn bits(points: &[Vec<f64>]) -> Vec<u64> {
        points.iter().flatten().map(|v| v.to_bits()).collect()
    }

    #[test]
    fn rng_matches_the_published_reference_outputs() {
        // xoshiro256** from the state {1, 2, 3, 4} (reference implementation's outputs,
        // as in rand_xoshiro's test).
        let mut rng = Rng { s: [1, 2, 3, 4] };
        let got: Vec<u64> = (0..10).map(|_| rng.next_u64()).collect();
        assert_eq!(
            got,
            [
                11520,
                0,
                1509978240,
                1215971899390074240,
                1216172134540287360,
                607988272756665600,
                16172922978634559625,
                8476171486693032832,
                10595114339597558777,
                2904607092377533576,
            ]
        );
        // SplitMix64 from 0: the seed-filling outputs, so Rng::new(0) has them as state.
        assert_eq!(
            Rng::new(0).s,
            [
                0xE220_A839_7B1D_CDAF,
                0x6E78_9E6A_A1B9_65F4,
                0x06C4_5D18_8009_454F,
                0xF88B_B8A8_724C_81EC,
            ]
        );
    }

    #[test]
    fn rng_uniform_and_below_are_in_range_and_uniform() {
        let mut rng = Rng::new(7);
        let u: Vec<f64> = (0..100_000).map(|_| rng.uniform()).collect();
        assert!(u.iter().all(|&u| (0.0..1.0).contains(&u)));
        let mean = u.iter().sum::<f64>() / u.len() as f64;
        // Standard error 1/√(12·10⁵) ≈ 0.0009.
        assert!((mean - 0.5).abs() < 0.005, "mean {mean}");

        assert!((0..100).all(|_| rng.below(1) == 0));
        let (bins, draws) = (6usize, 60_000usize);
        let mut hist = vec![0usize; bins];
        for _ in 0..draws {
            hist[rng.below(bins)] += 1;
        }
        let expected = (draws / bins) as f64;
        let chi2: f64 = hist
            .iter()
            .map(|&h| (h as f64 - expected).powi(2) / expected)
            .sum();
        // χ² with 5 degrees of freedom: P(χ² > 20.5) ≈ 0.001.
        assert!(chi2 < 20.5, "χ² = {chi2}, histogram {hist:?}");
        // The rejection path: a range just over half of 2^64 rejects half the draws.
        let big = (1usize << 63) + 1;
        assert!((0..1000).all(|_| rng.below(big) < big));
    }

    #[test]
    fn rng_is_deterministic_and_seed_dependent() {
        let draw = |seed| {
            let mut rng = Rng::new(seed);
            (0..8).map(|_| rng.next_u64()).collect::<Vec<_>>()
        };
        assert_eq!(draw(42), draw(42));
        assert_ne!(draw(42), draw(43));
    }

    #[test]
    #[should_panic(expected = "empty")]
    fn rng_below_zero_panics() {
        Rng::new(1).below(0);
    }

    #[test]
    fn saltelli_design_has_the_block_layout() {
        let (d, n) = (4, 50);
        let rows = saltelli_design(d, n, 11);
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
        let small = saltelli_design(d, n, 5);
        assert_eq!(bits(&small), bits(&saltelli_design(d, n, 5)));
        let other = saltelli_design(d, n, 6);
        assert!(small.iter().zip(&other).all(|(a, b)| a != b));
        let big = saltelli_design(d, 2 * n, 5);
        assert_eq!(bits(&small), bits(&big[..small.len()]));
        assert!(saltelli_design(d, 0, 5).is_empty());
    }

    #[test]
    fn sobol_recovers_the_ishigami_indices() {
        // n = 2^16 base samples (327 680 runs, ~0.4 s). Measured over 30 designs at n = 2^14,
        // the estimates' standard errors are 0.004–0.010, and 0.015 for S1 of x3 (Jansen's
        // first-order form is a difference of two ≈ V terms, noisiest for an input with no
        // main effect); at 2^16 they halve, 0.007 at worst, so the tolerance 0.03 is over 4
        // standard errors of every index. A wrong estimator (a swapped A/B, a missing ½, the
        // wrong variance) is off by 0.1 or more.
        let (d, n) = (3, 1 << 16);
        let y = run_sobol(ishigami, d, n, 2024);
        let res = sobol_indices(&y, d, n, 200, 0.95, 1).expect("enough blocks");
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
            let res = sobol_indices(&y, d, n, 300, 0.95, 3).unwrap();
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
            let res = sobol_indices(&y, d, n, 200, 0.95, seed).unwrap();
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
        let res = sobol_indices(&y, d, n, 200, 0.95, 9).unwrap();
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
        // d = 1, two blocks [f(A), f(B), f(AB)]: [0, 2, 1] and [4, 6, 3]. V is the sample
        // variance of {0, 2, 4, 6}: 20/3. S_T = (1/4)(1 + 1)/V = 0.075,
        // S_1 = 1 − (1/4)(1 + 9)/V = 0.625.
        let y = [0.0, 2.0, 1.0, 4.0, 6.0, 3.0];
        let res = sobol_indices(&y, 1, 2, 0, 0.95, 0).unwrap();
        assert_eq!(res.blocks_used, 2);
        assert!(
            (res.variance - 20.0 / 3.0).abs() < 1e-14,
            "{}",
            res.variance
        );
        let ix = res.indices[0];
        assert!((ix.total - 0.075).abs() < 1e-15, "{ix:?}");
        assert!((ix.first - 0.625).abs() < 1e-15, "{ix:?}");
        // Shifting the output changes nothing but rounding; scaling leaves the indices.
        let shifted: Vec<f64> = y.iter().map(|v| 3.0 * v + 1e6).collect();
        let s = sobol_indices(&shifted, 1, 2, 0, 0.95, 0).unwrap().indices[0];
        assert!(
            (s.total - 0.075).abs() < 1e-9 && (s.first - 0.625).abs() < 1e-9,
            "{s:?}"
        );
    }

    #[test]
    fn sobol_nan_excludes_its_block() {
        let f = |x: &[f64]| x[0] + 2.0 * x[1] * x[2];
        let (d, n) = (3, 256);
        let mut y = run_sobol(f, d, n, 4);
        let clean = sobol_indices(&y, d, n, 100, 0.9, 8).unwrap();
        assert_eq!(clean.blocks_used, n);
        let width = d + 2;
        y[5 * width + 3] = f64::NAN;
        y[9 * width] = f64::INFINITY;
        y[9 * width + 1] = f64::NAN;
        let dirty = sobol_indices(&y, d, n, 100, 0.9, 8).unwrap();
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
        assert_eq!(sobol_indices(&kept, d, n - 2, 100, 0.9, 8), Some(dirty));
    }

    #[test]
    fn sobol_constant_output_gives_zeros() {
        let (d, n) = (3, 64);
        let y = vec![0.1; n * (d + 2)];
        let res = sobol_indices(&y, d, n, 50, 0.95, 0).unwrap();
        assert_eq!(res.variance, 0.0);
        assert_eq!(res.blocks_used, n);
        assert_eq!(res.indices, vec![SobolIndex::ZERO; d]);
        // A constant with a NaN block is still constant.
        let mut y = y;
        y[7] = f64::NAN;
        let res = sobol_indices(&y, d, n, 50, 0.95, 0).unwrap();
        assert_eq!((res.blocks_used, res.variance), (n - 1, 0.0));
        assert_eq!(res.indices, vec![SobolIndex::ZERO; d]);
    }

    #[test]
    fn sobol_needs_two_blocks() {
        let d = 2;
        assert_eq!(sobol_indices(&[], d, 0, 10, 0.95, 0), None);
        let y = run_sobol(|x| x[0] + x[1], d, 1, 0);
        assert_eq!(sobol_indices(&y, d, 1, 10, 0.95, 0), None);
        let mut y = run_sobol(|x| x[0] + x[1], d, 3, 0);
        y[0] = f64::NAN;
        y[d + 2 + 1] = f64::NAN;
        assert_eq!(sobol_indices(&y, d, 3, 10, 0.95, 0), None);
        y[0] = 0.5;
        assert_eq!(sobol_indices(&y, d, 3, 10, 0.95, 0).unwrap().blocks_used, 2);
    }

    #[test]
    fn sobol_is_deterministic_and_zero_resamples_give_point_intervals() {
        let (d, n) = (3, 128);
        let y = run_sobol(ishigami, d, n, 1);
        let a = sobol_indices(&y, d, n, 50, 0.95, 2).unwrap();
        assert_eq!(a, sobol_indices(&y, d, n, 50, 0.95, 2).unwrap());
        assert_ne!(a, sobol_indices(&y, d, n, 50, 0.95, 3).unwrap());
        let p = sobol_indices(&y, d, n, 0, 0.95, 2).unwrap();
        for (ix, jx) in p.indices.iter().zip(&a.indices) {
            assert_eq!((ix.first, ix.total), (jx.first, jx.total));
            assert_eq!((ix.first_lo, ix.first_hi), (ix.first, ix.first));
            assert_eq!((ix.total_lo, ix.total_hi), (ix.total, ix.total));
        }
    }

    #[test]
    #[should_panic(expected = "outputs for a design")]
    fn sobol_rejects_a_short_output() {
        sobol_indices(&[1.0; 9], 2, 2, 10, 0.95, 0);
    }

    #[test]
    fn morris_design_steps_one_coordinate_by_delta() {
        for levels in [2, 4, 6, 8] {
            let (d, r) = (5, 30);
            let delta = levels as f64 / (2.0 * (levels - 1) as f64);
            let pts = morris_design(d, r, levels, 13);
            assert_eq!(pts.len(), r * (d + 1));
            for p in &pts {
                assert_eq!(p.len(), d);
                for &v in p {
                    assert!((0.0..=1.0).contains(&v), "{v}");
                    let k = v * (levels - 1) as f64;
                    assert!((k - k.round()).abs() < 1e-12, "{v} is off the grid");
                }
            }
            for traj in pts.chunks_exact(d + 1) {
                let mut changed = vec![0; d];
                for w in traj.windows(2) {
                    let diff: Vec<usize> = (0..d).filter(|&i| w[0][i] != w[1][i]).collect();
                    assert_eq!(diff.len(), 1, "{:?} → {:?}", w[0], w[1]);
                    let i = diff[0];
                    assert!(((w[1][i] - w[0][i]).abs() - delta).abs() < 1e-12);
                    changed[i] += 1;
                }
                assert_eq!(changed, vec![1; d]);
            }
            // Random orders and starts: not every trajectory changes x1 first or starts alike.
            let first: Vec<usize> = pts
                .chunks_exact(d + 1)
                .map(|t| (0..d).find(|&i| t[0][i] != t[1][i]).unwrap())
                .collect();
            assert!(first.iter().any(|&i| i != first[0]));
            assert!(pts.chunks_exact(d + 1).any(|t| t[0] != pts[0]));
        }
    }

    #[test]
    fn morris_design_is_deterministic_and_extendable() {
        let (d, r) = (4, 10);
        let a = morris_design(d, r, 4, 21);
        assert_eq!(bits(&a), bits(&morris_design(d, r, 4, 21)));
        assert_ne!(a, morris_design(d, r, 4, 22));
        let more = morris_design(d, 2 * r, 4, 21);
        assert_eq!(bits(&a), bits(&more[..a.len()]));
    }

    #[test]
    #[should_panic(expected = "levels must be even")]
    fn morris_design_rejects_odd_levels() {
        morris_design(3, 2, 5, 0);
    }

    fn linear(x: &[f64]) -> f64 {
        const A: [f64; 5] = [2.0, 0.0, -3.5, 1.25, -0.5];
        x.iter().zip(A).map(|(x, a)| a * x).sum()
    }

    #[test]
    fn morris_of_a_linear_model_is_exact() {
        let a = [2.0, 0.0, -3.5, 1.25, -0.5];
        for levels in [2, 4, 6] {
            let (d, r) = (5, 20);
            let x = morris_design(d, r, levels, 3);
            let y: Vec<f64> = x.iter().map(|x| linear(x)).collect();
            let m = morris_indices(&x, &y, d, 100, 0.95, 3);
            assert_eq!(m.len(), d);
            for (mi, a) in m.iter().zip(a) {
                assert_eq!(mi.effects, r);
                assert!((mi.mu - a).abs() < 1e-12, "{mi:?} vs {a}");
                assert!((mi.mu_star - a.abs()).abs() < 1e-12, "{mi:?} vs {a}");
                assert!(mi.sigma < 1e-12, "{mi:?}");
                assert!((mi.mu_star_lo - a.abs()).abs() < 1e-12, "{mi:?}");
                assert!((mi.mu_star_hi - a.abs()).abs() < 1e-12, "{mi:?}");
            }
        }
    }

    #[test]
    fn morris_sigma_flags_interactions_and_nonlinearity() {
        // y = x1 x2 + 2 x3 − x4² on 4 levels (Δ = 2/3): EE_1 = x2 and EE_2 = x1 take the grid
        // values (mean 1/2, sd √5/6 ≈ 0.37); EE_3 = 2; EE_4 = −(2x ± Δ) ∈ {−2/3, −4/3}
        // (mean −1, sd 1/3).
        let f = |x: &[f64]| x[0] * x[1] + 2.0 * x[2] - x[3] * x[3];
        let (d, r) = (4, 200);
        let x = morris_design(d, r, 4, 8);
        let y: Vec<f64> = x.iter().map(|x| f(x)).collect();
        let m = morris_indices(&x, &y, d, 500, 0.95, 8);
        for i in [0, 1, 3] {
            assert!(m[i].sigma > 0.2, "input {i}: {:?}", m[i]);
        }
        assert!(m[2].sigma < 1e-12, "{:?}", m[2]);
        assert!((m[2].mu - 2.0).abs() < 1e-12 && (m[2].mu_star - 2.0).abs() < 1e-12);
        // Statistical checks: 4 standard errors (sd/√200).
        for i in [0, 1] {
            assert!((m[i].mu_star - 0.5).abs() < 4.0 * 0.373 / 200f64.sqrt());
            assert!((m[i].sigma - 5f64.sqrt() / 6.0).abs() < 0.08, "{:?}", m[i]);
        }
        assert!(
            (m[3].mu + 1.0).abs() < 4.0 / 3.0 / 200f64.sqrt(),
            "{:?}",
            m[3]
        );
        assert!((m[3].mu_star - 1.0).abs() < 4.0 / 3.0 / 200f64.sqrt());
        assert!((m[3].sigma - 1.0 / 3.0).abs() < 0.05, "{:?}", m[3]);
        for mi in &m[..2] {
            assert!(
                mi.mu_star_lo < mi.mu_star && mi.mu_star < mi.mu_star_hi,
                "{mi:?}"
            );
            assert!(mi.mu_star_lo <= 0.5 && 0.5 <= mi.mu_star_hi, "{mi:?}");
            // Width ≈ 2 · 1.96 · 0.37/√200 ≈ 0.10.
            assert!(
                (0.05..0.2).contains(&(mi.mu_star_hi - mi.mu_star_lo)),
                "{mi:?}"
            );
        }
    }

    #[test]
    fn morris_measures_by_hand() {
        // d = 1, two trajectories on 4 levels: 0 → 2/3 with y 0 → 2/3 (EE = 1) and
        // 1 → 1/3 with y 0 → 2 (EE = −3). μ = −1, μ* = 2, σ = √(((1+1)² + (−3+1)²)/1) = √8.
        // Bootstrap replicates of μ* are 1, 2, 3 with probabilities ¼, ½, ¼: the 95 %
        // interval is [1, 3].
        let x = vec![vec![0.0], vec![2.0 / 3.0], vec![1.0], vec![1.0 / 3.0]];
        let y = [0.0, 2.0 / 3.0, 0.0, 2.0];
        let m = morris_indices(&x, &y, 1, 1000, 0.95, 4)[0];
        assert_eq!(m.effects, 2);
        assert!((m.mu + 1.0).abs() < 1e-14, "{m:?}");
        assert!((m.mu_star - 2.0).abs() < 1e-14, "{m:?}");
        assert!((m.sigma - 8f64.sqrt()).abs() < 1e-14, "{m:?}");
        assert!((m.mu_star_lo - 1.0).abs() < 1e-14, "{m:?}");
        assert!((m.mu_star_hi - 3.0).abs() < 1e-14, "{m:?}");
    }

    #[test]
    fn morris_reads_the_changed_coordinate_from_the_points() {
        // Reverse every trajectory and reverse their order: the steps change the same
        // coordinates in another order, with the opposite sign, and a linear model's
        // effects are unchanged.
        let (d, r) = (5, 12);
        let x = morris_design(d, r, 4, 30);
        let mut shuffled: Vec<Vec<f64>> = Vec::new();
        for traj in x.chunks_exact(d + 1).rev() {
            shuffled.extend(traj.iter().rev().cloned());
        }
        let y: Vec<f64> = shuffled.iter().map(|x| linear(x)).collect();
        let m = morris_indices(&shuffled, &y, d, 0, 0.95, 0);
        for (mi, a) in m.iter().zip([2.0, 0.0, -3.5, 1.25, -0.5]) {
            assert_eq!(mi.effects, r);
            assert!((mi.mu - a).abs() < 1e-12, "{mi:?} vs {a}");
        }
        // A hand-made trajectory, x3 then x1 then x2, on y = 10 x1 + 100 x2 + 1000 x3.
        let x = vec![
            vec![0.0, 1.0, 0.0],
            vec![0.0, 1.0, 0.5],
            vec![0.25, 1.0, 0.5],
            vec![0.25, 0.0, 0.5],
        ];
        let y: Vec<f64> = x
            .iter()
            .map(|p| 10.0 * p[0] + 100.0 * p[1] + 1000.0 * p[2])
            .collect();
        let m = morris_indices(&x, &y, 3, 0, 0.95, 0);
        let mu: Vec<f64> = m.iter().map(|m| m.mu).collect();
        for (got, want) in mu.iter().zip([10.0, 100.0, 1000.0]) {
            assert!((got - want).abs() < 1e-9, "{mu:?}");
        }
    }

    #[test]
    fn morris_skips_effects_with_nonfinite_outputs() {
        let (d, r) = (5, 10);
        let x = morris_design(d, r, 4, 5);
        let mut y: Vec<f64> = x.iter().map(|x| linear(x)).collect();
        // Point 2 of trajectory 0 is NaN: its two steps (to and from it) are lost.
        y[2] = f64::NAN;
        let coord = |k: usize| (0..d).find(|&i| x[k][i] != x[k + 1][i]).unwrap();
        let lost = [coord(1), coord(2)];
        // The last point of trajectory 3 is infinite: its last step is lost.
        let end = 3 * (d + 1) + d;
        y[end] = f64::INFINITY;
        let lost_end = coord(end - 1);
        let m = morris_indices(&x, &y, d, 50, 0.95, 5);
        for (i, (mi, a)) in m.iter().zip([2.0, 0.0, -3.5, 1.25, -0.5]).enumerate() {
            let missing = lost.iter().filter(|&&l| l == i).count() + usize::from(lost_end == i);
            assert_eq!(mi.effects, r - missing, "input {i}");
            assert!((mi.mu - a).abs() < 1e-12, "{mi:?}");
            assert!(mi.mu_star_lo.is_finite() && mi.mu_star_hi.is_finite());
        }
        // An input whose only effect is lost has NaN measures and no effects.
        let x1 = morris_design(2, 1, 4, 0);
        let mut y1: Vec<f64> = x1.iter().map(|p| p[0] + p[1]).collect();
        y1[2] = f64::NAN;
        let m = morris_indices(&x1, &y1, 2, 10, 0.95, 0);
        let gone = (0..2).find(|&i| x1[1][i] != x1[2][i]).unwrap();
        assert_eq!(m[gone].effects, 0);
        assert!(m[gone].mu.is_nan() && m[gone].mu_star.is_nan());
        assert_eq!(m[1 - gone].effects, 1);
        assert_eq!(m[1 - gone].sigma, 0.0);
    }

    #[test]
    #[should_panic(expected = "exactly one coordinate")]
    fn morris_rejects_a_step_in_two_coordinates() {
        let x = vec![vec![0.0, 0.0], vec![0.5, 0.5], vec![0.5, 1.0]];
        morris_indices(&x, &[0.0, 1.0, 2.0], 2, 0, 0.95, 0);
    }
}
