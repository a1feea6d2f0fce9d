//! The Bernoulli function of the Scharfetter–Gummel flux.

/// B(z) = z / (eᶻ − 1), with B(0) = 1, accurate for every finite z (MODEL.md §6).
///
/// For |z| < 1e-2 the Taylor series 1 − z/2 + z²/12 − z⁴/720 + z⁶/30240 (truncation error
/// below 1e-17 there, and no transcendental call: the common case of weak advection);
/// elsewhere z/expm1(z), which keeps full relative accuracy. For z → +∞ the quotient
/// underflows to 0 (the true value z e^{−z} is below the smallest normal double there);
/// for z → −∞ it tends to −z. Never NaN for finite input. B(−z) = B(z) + z.
pub fn bernoulli(z: f64) -> f64 {
    if z.abs() < SERIES_LIMIT {
        bernoulli_series(z)
    } else if z > 745.0 {
        0.0
    } else {
        z / z.exp_m1()
    }
}

/// Below this |z| [`bernoulli`] is its Taylor series, [`bernoulli_series`].
pub const SERIES_LIMIT: f64 = 1e-2;

/// The Taylor series of B(z) to z⁶, the value of [`bernoulli`] for |z| < [`SERIES_LIMIT`]:
/// no branch, no division, so loops over it vectorise.
#[inline(always)]
pub fn bernoulli_series(z: f64) -> f64 {
    let z2 = z * z;
    1.0 - 0.5 * z + z2 * (1.0 / 12.0 - z2 * (1.0 / 720.0 - z2 * (1.0 / 30240.0)))
}

/// ½ − W(z), W(z) = (1 − B(z))/z: the share of an element's local source that the
/// complete flux adds to the Scharfetter–Gummel flux (MODEL.md §6.8), times 1/h. It has the
/// sign of z, tends to ±½ for z → ±∞ (the upwind node carries half the element's source)
/// and to z/12 for z → 0; for |z| < [`SERIES_LIMIT`] it is the series z/12 − z³/720.
/// Odd: ½ − W(−z) = −(½ − W(z)).
pub fn half_minus_w(z: f64) -> f64 {
    if z.abs() < SERIES_LIMIT {
        z * (1.0 / 12.0 - z * z * (1.0 / 720.0))
    } else {
        0.5 - (1.0 - bernoulli(z)) / z
    }
}

#[cfg(test)]
mod tests {
    use super::{bernoulli, half_minus_w};

    #[test]
    fn half_minus_w_limits_symmetry_and_series_switch() {
        assert_eq!(half_minus_w(0.0), 0.0);
        for z in [1e-6, 1e-3, 0.5, 3.0, 40.0, 900.0] {
            assert!((half_minus_w(-z) + half_minus_w(z)).abs() < 1e-14, "{z}");
            let direct = 0.5 - (1.0 - z / z.exp_m1()) / z;
            if z >= 1e-3 {
                assert!((half_minus_w(z) - direct).abs() < 1e-10, "{z}");
            }
        }
        assert!((half_minus_w(1e4) - 0.5).abs() < 1e-3);
        assert!((half_minus_w(-1e4) + 0.5).abs() < 1e-3);
        // Continuous at the switch: the slope across it is (½ − W)′ ≈ 1/12.
        let (a, b) = (
            half_minus_w(1e-2 * (1.0 - 1e-6)),
            half_minus_w(1e-2 * (1.0 + 1e-6)),
        );
        let slope = (b - a) / 2e-8;
        assert!((slope - 1.0 / 12.0).abs() < 1e-3, "{a} {b} {slope}");
    }

    #[test]
    fn values_across_the_range() {
        assert_eq!(bernoulli(0.0), 1.0);
        // Reference values from the definition evaluated where it is well conditioned.
        for z in [
            1e-12f64, -1e-12, 1e-7, -1e-7, 1e-3, -1e-3, 0.5, -0.5, 3.0, -3.0, 30.0,
        ] {
            let exact = if z.abs() < 1e-4 {
                // series to O(z⁴): 1 − z/2 + z²/12 − z⁴/720
                1.0 - z / 2.0 + z * z / 12.0 - z.powi(4) / 720.0
            } else {
                z / (z.exp() - 1.0)
            };
            let rel = (bernoulli(z) - exact).abs() / exact;
            assert!(rel < 1e-12, "z = {z}: {} vs {exact}", bernoulli(z));
        }
        // Large positive: z e^{−z}.
        let z = 600.0f64;
        assert!((bernoulli(z) - z * (-z).exp()).abs() / (z * (-z).exp()) < 1e-12);
        assert_eq!(bernoulli(1e6), 0.0);
        // Large negative: −z (1 + e^{z}) ≈ −z.
        assert_eq!(bernoulli(-800.0), 800.0);
        assert_eq!(bernoulli(-1e300), 1e300);
    }

    #[test]
    fn reflection_identity() {
        for z in [-50.0, -2.0, -1e-5, 1e-8, 0.3, 7.0, 40.0] {
            let lhs = bernoulli(-z);
            let rhs = bernoulli(z) + z;
            assert!((lhs - rhs).abs() <= 1e-13 * lhs.abs().max(1.0), "{z}");
        }
    }

    #[test]
    fn continuous_at_the_series_switch() {
        for z0 in [1e-2, -1e-2] {
            let a = bernoulli(z0 * (1.0 - 1e-12));
            let b = bernoulli(z0 * (1.0 + 1e-12));
            // B' ≈ −1/2 there, so the values differ by ≈ 1e-14 over this 2e-14 step.
            let slope = (a - b) / (z0 * -2e-12);
            assert!((slope + 0.5).abs() < 0.01, "{z0}: {a} vs {b}");
        }
    }
}
