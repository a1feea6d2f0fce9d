//! The start of a step's fixed point from the last accepted states (`solver.initial_iterate =
//! "extrapolated"`, `solver.extrapolation_order`; MODEL.md §6): Lagrange weights for uneven
//! substep lengths.

/// The Lagrange weights ℓ₀ … ℓₖ that extrapolate values at tⁿ, tⁿ⁻¹, …, tⁿ⁻ᵏ to tⁿ + `dt`,
/// the past times given by the substep lengths `past_dt` (most recent first, k of them,
/// k ≤ 3): ℓⱼ = Πᵢ≠ⱼ (τ − τᵢ)/(τⱼ − τᵢ) with τ₀ = 0, τⱼ = −(Δtⁿ⁻¹ + … + Δtⁿ⁻ʲ), τ = `dt`.
/// Equal steps give (2, −1), (3, −3, 1) and (4, −6, 4, −1).
pub(crate) fn extrapolation_weights(dt: f64, past_dt: &[f64]) -> [f64; 4] {
    let k = past_dt.len();
    assert!(k <= 3, "at most third-order extrapolation");
    let mut tau = [0.0f64; 4];
    for j in 0..k {
        tau[j + 1] = tau[j] - past_dt[j];
    }
    let mut w = [0.0f64; 4];
    for j in 0..=k {
        let mut l = 1.0;
        for i in (0..=k).filter(|&i| i != j) {
            l *= (dt - tau[i]) / (tau[j] - tau[i]);
        }
        w[j] = l;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extrapolation_weights_of_equal_steps_are_the_binomial_differences() {
        assert_eq!(extrapolation_weights(1.0, &[1.0]), [2.0, -1.0, 0.0, 0.0]);
        assert_eq!(
            extrapolation_weights(1.0, &[1.0, 1.0]),
            [3.0, -3.0, 1.0, 0.0]
        );
        assert_eq!(
            extrapolation_weights(1.0, &[1.0, 1.0, 1.0]),
            [4.0, -6.0, 4.0, -1.0]
        );
        assert_eq!(extrapolation_weights(2.0, &[]), [1.0, 0.0, 0.0, 0.0]);
    }

    /// Uneven substeps (a halving, then growth back): the weights reproduce every
    /// polynomial of the order exactly, and sum to 1.
    #[test]
    fn extrapolation_weights_are_exact_for_polynomials_of_their_order() {
        let past = [1800.0, 900.0, 3600.0];
        let dt = 3600.0;
        for k in 0..=3 {
            let w = extrapolation_weights(dt, &past[..k]);
            let mut t = 0.0;
            let mut times = vec![0.0];
            for &h in &past[..k] {
                t -= h;
                times.push(t);
            }
            // A polynomial of degree k through the k + 1 points: the cubic's Taylor
            // truncation at degree k.
            let truncated = |t: f64| {
                let c = [2.0, -3e-4, 5e-8, -7e-12];
                (0..=k).map(|d| c[d] * t.powi(d as i32)).sum::<f64>()
            };
            let predicted: f64 = times.iter().zip(&w).map(|(&t, &w)| w * truncated(t)).sum();
            let exact = truncated(dt);
            assert!(
                (predicted - exact).abs() <= 1e-12 * exact.abs().max(1.0),
                "order {k}: {predicted} vs {exact}"
            );
            assert!(
                (w.iter().sum::<f64>() - 1.0).abs() < 1e-12,
                "order {k}: {w:?}"
            );
        }
    }
}
