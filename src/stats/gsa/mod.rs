//! Global sensitivity analysis: sample designs and estimators on the unit hypercube
//! `[0, 1]^d`, pure and dependency-free (no simulator involved: the caller maps each
//! coordinate to its parameter's range, runs the model on every design row and hands the
//! outputs back).
//!
//! # Sobol indices
//!
//! [`saltelli_design`] draws two independent uniform (pseudo-random, not quasi-random)
//! samples `A` and `B` of `n` points and, for each input `i`, the matrix `AB^(i)`: `A` with its
//! `i`-th column taken from `B` (Saltelli et al. 2010, §3). That costs `n (d + 2)` model runs;
//! with the second order, the matrices `BA^(i)` (`B` with its `i`-th column from `A`) add `n d`
//! more (Saltelli 2002). [`sobol_indices`] estimates, over the `N` blocks whose outputs are
//! all finite, with every output centred on the mean of all the used blocks' outputs and `V`
//! the variance of the `2N` values `f(A)_j`, `f(B)_j` (divisor `2N`):
//!
//! - the first-order index `S_i = (1/N) Σ_j f(B)_j (f(AB^(i))_j − f(A)_j) / V` — Saltelli
//!   et al. (2010), Table 2 (b), for `Var(E[Y | X_i])`;
//! - the total effect `S_T,i = (1/2N) Σ_j (f(A)_j − f(AB^(i))_j)² / V` — Jansen's (1999)
//!   estimator of `E[Var(Y | X_~i)]`, Saltelli et al. (2010), Table 2 (f);
//! - the second-order index `S_ij = (1/N) Σ (f(BA^(i)) f(AB^(j)) − f(A) f(B)) / V − S_i − S_j`
//!   (Saltelli 2002, Theorem 1): the closed index of `{x_i, x_j}` less the two main effects.
//!
//! Why these: the first-order form is a product, not a difference of two `≈ V` terms, so it
//! is far tighter than Jansen's `V − (1/2N) Σ (f(B) − f(AB^(i)))²` and exactly 0 for an
//! input the output ignores (`f(AB^(i)) = f(A)` bit for bit), where Jansen's form is pure
//! noise and can exceed `S_T`. Jansen's total is a difference of squares: never negative,
//! and exactly 0 for an ignored input. A product form depends on the output's mean (it is
//! biased for an uncentred output), hence the centring. The centring, the divisor and the
//! layout conversions are SALib's (`SALib.analyze.sobol`, which standardises the output
//! over all its rows and uses `numpy.var`), so the point estimates equal SALib's on the same
//! outputs (tested on SALib 1.6.0 fixtures to 10⁻¹⁶, `tests/fixtures/salib`).
//!
//! Confidence intervals are percentile bootstrap intervals (Efron & Tibshirani 1993,
//! ch. 13) over the blocks: a block (`A_j`, `B_j` and its mixed rows) is the unit of
//! resampling, so the correlation between `V` and the numerators is kept; as in SALib the
//! centring is that of the whole sample and `V` that of the resample. SALib reports 1.96
//! bootstrap standard deviations instead; the two agree where the replicates are near
//! normal. The Monte Carlo error decreases as `N^(−1/2)`.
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
//! - Saltelli, A. (2002). Making best use of model evaluations to compute sensitivity
//!   indices. *Computer Physics Communications* 145(2), 280–297.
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

mod morris;
mod sobol;

pub use morris::{MorrisIndex, morris_design, morris_indices};
pub use sobol::{
    SecondOrderIndex, SobolIndex, SobolResult, saltelli_block, saltelli_design, sobol_indices,
};

#[cfg(test)]
mod tests {
    use super::*;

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
}
