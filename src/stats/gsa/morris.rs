//! Morris elementary effects: the trajectory design and the measures (see the [module docs](super)).

use super::{Rng, check_confidence, percentile_interval};

const MORRIS_BOOTSTRAP_STREAM: u64 = 0x3022_1500_E1E3_E575;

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

    fn bits(points: &[Vec<f64>]) -> Vec<u64> {
        points.iter().flatten().map(|v| v.to_bits()).collect()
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
    fn morris_equals_salib_on_its_fixture() {
        // tests/fixtures/salib: 20 trajectories of SALib's Morris sampler on the 4-level grid
        // (d = 4), y = x1 x2 + 2 x3 − x4² + sin 3x1, analysed by SALib 1.6.0's
        // morris.analyze (make_fixtures.py, README.md there).
        let rows: Vec<Vec<f64>> = include_str!("../../../tests/fixtures/salib/morris.csv")
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        let x: Vec<Vec<f64>> = rows.iter().map(|r| r[..4].to_vec()).collect();
        let y: Vec<f64> = rows.iter().map(|r| r[4]).collect();
        let want: serde_json::Value = serde_json::from_str(include_str!(
            "../../../tests/fixtures/salib/morris_indices.json"
        ))
        .unwrap();
        let list = |k: &str| -> Vec<f64> {
            want[k]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        };
        let m = morris_indices(&x, &y, 4, 1000, 0.95, 5);
        let (mu, mu_star, sigma, conf) = (
            list("mu"),
            list("mu_star"),
            list("sigma"),
            list("mu_star_conf"),
        );
        let mut worst = 0.0_f64;
        for (i, mi) in m.iter().enumerate() {
            assert_eq!(mi.effects, 20);
            for (got, salib) in [
                (mi.mu, mu[i]),
                (mi.mu_star, mu_star[i]),
                (mi.sigma, sigma[i]),
            ] {
                worst = worst.max((got - salib).abs());
            }
            // SALib's conf is 1.96 bootstrap standard deviations of μ*.
            if conf[i] > 1e-9 {
                let ratio = (mi.mu_star_hi - mi.mu_star_lo) / 2.0 / conf[i];
                eprintln!("x{}: μ* half-width / SALib conf {ratio:.3}", i + 1);
                assert!((0.75..1.33).contains(&ratio), "x{}: {ratio}", i + 1);
            }
        }
        eprintln!("Morris: max |poromix − SALib| over μ, μ*, σ {worst:.1e}");
        assert!(worst < 1e-6, "{worst}");
    }

    #[test]
    #[should_panic(expected = "exactly one coordinate")]
    fn morris_rejects_a_step_in_two_coordinates() {
        let x = vec![vec![0.0, 0.0], vec![0.5, 0.5], vec![0.5, 1.0]];
        morris_indices(&x, &[0.0, 1.0, 2.0], 2, 0, 0.95, 0);
    }
}
