//! Weighted least squares by Levenberg–Marquardt, within bounds: the engine of `poromix
//! fit`, and generic (a model is any function from parameters to residuals).
//!
//! - **Bounds.** Each parameter θ lies in (lo, hi), or, for a logarithmic one, log₁₀ θ in
//!   (log₁₀ lo, log₁₀ hi). The search runs on an unbounded u with θ = lo + (hi − lo)/(1 +
//!   e^(−u)) (a smooth transform: every u is inside the bounds), in log₁₀ θ for a
//!   logarithmic parameter.
//! - **Steps.** The Jacobian in u by forward differences; the step δ solves (JᵀJ + λ
//!   diag(JᵀJ)) δ = −Jᵀr (Marquardt's scaling), λ divided by 3 on a step that lowers χ² and
//!   multiplied by 4 on one that does not; converged when χ² changes by less than
//!   `1e-10 (1 + χ²)` over a step, or the step is below 1e-10 in u.
//! - **Statistics** at the optimum, in the reported coordinates (θ, or log₁₀ θ for a
//!   logarithmic parameter), from a Jacobian by central differences there: the covariance
//!   (JᵀJ)⁻¹ (σ are the measurements' standard deviations, so it is not scaled by χ²/dof),
//!   standard errors, 95 % intervals (± 1.96 SE; back-transformed for a logarithmic
//!   parameter, so asymmetric in θ), the correlation matrix, χ²/dof, and the rank of J (its
//!   singular values over 1e-8 of the largest).
//!
//! [`profile`] gives profile-likelihood intervals: along each parameter, the others refit,
//! where χ² rises 3.84 (the 95 % point of χ² with one degree of freedom) over its minimum.

use nalgebra::{DMatrix, DVector};

/// One free parameter.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Free {
    /// Its name (a preset key).
    pub name: String,
    /// The lower bound.
    pub lo: f64,
    /// The upper bound (> lo).
    pub hi: f64,
    /// Searched and reported in log₁₀ (lo > 0).
    pub log: bool,
    /// Where the search starts (clamped strictly inside the bounds).
    pub start: f64,
}

impl Free {
    /// The bounds in the search's coordinates.
    fn span(&self) -> (f64, f64) {
        if self.log {
            (self.lo.log10(), self.hi.log10())
        } else {
            (self.lo, self.hi)
        }
    }

    /// θ of the unbounded `u`.
    pub fn value(&self, u: f64) -> f64 {
        let (a, b) = self.span();
        let s = a + (b - a) / (1.0 + (-u).exp());
        if self.log { 10f64.powf(s) } else { s }
    }

    /// The unbounded u of θ (θ clamped to 1e-9 of the span inside the bounds).
    pub fn unbounded(&self, theta: f64) -> f64 {
        let (a, b) = self.span();
        let s = if self.log { theta.log10() } else { theta };
        let eps = 1e-9 * (b - a);
        let f = ((s.clamp(a + eps, b - eps)) - a) / (b - a);
        (f / (1.0 - f)).ln()
    }

    /// θ in the reported coordinates (log₁₀ θ for a logarithmic parameter).
    fn reported(&self, theta: f64) -> f64 {
        if self.log { theta.log10() } else { theta }
    }

    /// θ of a reported coordinate.
    fn of_reported(&self, s: f64) -> f64 {
        if self.log { 10f64.powf(s) } else { s }
    }
}

/// Why a fit gave no result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// The model could not be evaluated at a point (a run that stopped, say): no result.
    #[error("the model failed at {at}: {why}")]
    Model {
        /// The parameters, `name=value, …`.
        at: String,
        /// What the model said.
        why: String,
    },
    /// Fewer residuals than free parameters.
    #[error("{residuals} measurements for {free} free parameters: a fit needs at least as many")]
    TooFew {
        /// Residuals.
        residuals: usize,
        /// Free parameters.
        free: usize,
    },
}

/// A model: the weighted residuals (model − data)/σ at parameters θ, or why it failed.
pub trait Model: Sync {
    /// The residuals at `theta` (one per measurement).
    fn residuals(&self, theta: &[f64]) -> Result<Vec<f64>, String>;
}

impl<F: Fn(&[f64]) -> Result<Vec<f64>, String> + Sync> Model for F {
    fn residuals(&self, theta: &[f64]) -> Result<Vec<f64>, String> {
        self(theta)
    }
}

/// A fit's result.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Fit {
    /// The parameters' names.
    pub names: Vec<String>,
    /// The estimates, θ.
    pub estimate: Vec<f64>,
    /// Standard errors in the reported coordinates (θ, or log₁₀ θ for a logarithmic
    /// parameter); `None` where the Jacobian is rank deficient.
    pub standard_error: Vec<Option<f64>>,
    /// Whether each is reported in log₁₀.
    pub log: Vec<bool>,
    /// The 95 % intervals from the Jacobian, in θ.
    pub interval: Vec<Option<(f64, f64)>>,
    /// The correlation matrix (row-major), `None` entries where undefined.
    pub correlation: Vec<Vec<Option<f64>>>,
    /// χ² = Σ r², at the optimum.
    pub chi2: f64,
    /// Degrees of freedom: measurements − free parameters.
    pub dof: usize,
    /// The residuals (model − data)/σ at the optimum.
    pub residuals: Vec<f64>,
    /// The rank of the Jacobian.
    pub rank: usize,
    /// Levenberg–Marquardt iterations.
    pub iterations: usize,
    /// Model evaluations.
    pub evaluations: usize,
    /// Whether the search converged (else it stopped at its iteration limit).
    pub converged: bool,
    /// Which estimates lie at (within 1e-6 of the span of) a bound.
    pub at_bound: Vec<bool>,
}

impl Fit {
    /// The pairs whose |correlation| exceeds 0.95, by index.
    pub fn correlated_pairs(&self) -> Vec<(usize, usize, f64)> {
        let mut out = Vec::new();
        for i in 0..self.names.len() {
            for j in i + 1..self.names.len() {
                if let Some(r) = self.correlation[i][j]
                    && r.abs() > 0.95
                {
                    out.push((i, j, r));
                }
            }
        }
        out
    }
}

/// χ² of residuals.
fn chi2(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// The model at u, or the error naming θ.
fn evaluate(model: &dyn Model, free: &[Free], u: &[f64]) -> Result<Vec<f64>, FitError> {
    let theta: Vec<f64> = free.iter().zip(u).map(|(f, &u)| f.value(u)).collect();
    model.residuals(&theta).map_err(|why| FitError::Model {
        at: free
            .iter()
            .zip(&theta)
            .map(|(f, t)| format!("{}={t:e}", f.name))
            .collect::<Vec<_>>()
            .join(", "),
        why,
    })
}

/// Evaluates the model at each of `points` (in u), in parallel.
fn evaluate_all(
    model: &dyn Model,
    free: &[Free],
    points: &[Vec<f64>],
) -> Result<Vec<Vec<f64>>, FitError> {
    use rayon::prelude::*;
    points
        .par_iter()
        .map(|u| evaluate(model, free, u))
        .collect()
}

/// The iteration limit of the search.
const MAX_ITERATIONS: usize = 100;

/// The difference step of the Jacobians, in u (and, times the span, in the reported
/// coordinates): 1e-3, not smaller. A simulation's output is smooth in its parameters only
/// on scales above the solver's tolerance and the lagged switches' step-by-step timing (a
/// switch that flips one step later moves the probe by a jump): a step of 1e-6 measured
/// those jumps, and the search stopped at χ² = 45 where χ² = 1.4 lay 1 % away.
const FD_STEP: f64 = 1e-3;

/// Fits `free` to the model's residuals by Levenberg–Marquardt within the bounds.
pub fn fit(model: &dyn Model, free: &[Free]) -> Result<Fit, FitError> {
    let p = free.len();
    let mut u: Vec<f64> = free.iter().map(|f| f.unbounded(f.start)).collect();
    let mut r = evaluate(model, free, &u)?;
    let mut evaluations = 1;
    if r.len() < p {
        return Err(FitError::TooFew {
            residuals: r.len(),
            free: p,
        });
    }
    let mut c2 = chi2(&r);
    let mut lambda = 1e-2;
    let mut iterations = 0;
    let mut converged = false;
    while iterations < MAX_ITERATIONS {
        iterations += 1;
        // The Jacobian in u by central differences of FD_STEP.
        let points: Vec<Vec<f64>> = (0..2 * p)
            .map(|m| {
                let mut v = u.clone();
                v[m / 2] += if m % 2 == 0 { FD_STEP } else { -FD_STEP };
                v
            })
            .collect();
        let shifted = evaluate_all(model, free, &points)?;
        evaluations += 2 * p;
        let n = r.len();
        let jac = DMatrix::from_fn(n, p, |i, j| {
            (shifted[2 * j][i] - shifted[2 * j + 1][i]) / (2.0 * FD_STEP)
        });
        let jtj = jac.transpose() * &jac;
        let g = jac.transpose() * DVector::from_vec(r.clone());
        let mut accepted = false;
        for _ in 0..30 {
            let mut a = jtj.clone();
            for k in 0..p {
                a[(k, k)] += lambda * jtj[(k, k)].max(1e-12);
            }
            let Some(delta) = a.lu().solve(&(-&g)) else {
                lambda *= 4.0;
                continue;
            };
            let trial: Vec<f64> = u.iter().zip(delta.iter()).map(|(a, d)| a + d).collect();
            let rt = evaluate(model, free, &trial)?;
            evaluations += 1;
            let ct = chi2(&rt);
            if ct < c2 {
                let small_step = delta.amax() < 1e-10;
                let small_change = c2 - ct < 1e-10 * (1.0 + c2);
                u = trial;
                r = rt;
                c2 = ct;
                lambda = (lambda / 3.0).max(1e-12);
                accepted = true;
                converged = small_step || small_change;
                break;
            }
            lambda *= 4.0;
            if delta.amax() < 1e-12 {
                break;
            }
        }
        if !accepted {
            // No step lowers χ²: a minimum within the step sizes.
            converged = true;
        }
        if converged {
            break;
        }
    }
    let theta: Vec<f64> = free.iter().zip(&u).map(|(f, &u)| f.value(u)).collect();
    let (stats, n_eval) = statistics(model, free, &theta, &r)?;
    evaluations += n_eval;
    let at_bound = free
        .iter()
        .zip(&theta)
        .map(|(f, &t)| {
            let (a, b) = f.span();
            let s = f.reported(t);
            (s - a).abs() < 1e-6 * (b - a) || (b - s).abs() < 1e-6 * (b - a)
        })
        .collect();
    Ok(Fit {
        names: free.iter().map(|f| f.name.clone()).collect(),
        estimate: theta,
        log: free.iter().map(|f| f.log).collect(),
        chi2: c2,
        dof: r.len() - p,
        residuals: r,
        iterations,
        evaluations,
        converged,
        at_bound,
        ..stats
    })
}

/// The standard errors, intervals, correlations and rank at `theta` (residuals `r`), from
/// a central-difference Jacobian in the reported coordinates; and its evaluations.
fn statistics(
    model: &dyn Model,
    free: &[Free],
    theta: &[f64],
    r: &[f64],
) -> Result<(Fit, usize), FitError> {
    let p = free.len();
    let s: Vec<f64> = free
        .iter()
        .zip(theta)
        .map(|(f, &t)| f.reported(t))
        .collect();
    let steps: Vec<f64> = free
        .iter()
        .map(|f| {
            let (a, b) = f.span();
            FD_STEP * 0.25 * (b - a)
        })
        .collect();
    // Points in u of θ(s ± step).
    let mut points = Vec::new();
    for j in 0..p {
        for sign in [1.0, -1.0] {
            let mut v: Vec<f64> = s.clone();
            v[j] += sign * steps[j];
            points.push(
                free.iter()
                    .zip(&v)
                    .map(|(f, &x)| f.unbounded(f.of_reported(x)))
                    .collect::<Vec<_>>(),
            );
        }
    }
    // Central differences need both sides inside the bounds; at a bound the transform
    // clamps, which a one-sided difference would hide: the points are evaluated as they
    // are (θ clamped 1e-9 of the span inside).
    let values = evaluate_all(model, free, &points)?;
    let n = r.len();
    let jac = DMatrix::from_fn(n, p, |i, j| {
        (values[2 * j][i] - values[2 * j + 1][i]) / (2.0 * steps[j])
    });
    let svd = jac.clone().svd(false, false);
    let smax = svd.singular_values.max();
    let rank = svd
        .singular_values
        .iter()
        .filter(|&&v| v > 1e-8 * smax)
        .count();
    let cov = if rank == p {
        (jac.transpose() * &jac).try_inverse()
    } else {
        None
    };
    let se: Vec<Option<f64>> = (0..p)
        .map(|k| {
            cov.as_ref()
                .map(|c| c[(k, k)])
                .filter(|v| v.is_finite() && *v >= 0.0)
                .map(f64::sqrt)
        })
        .collect();
    let interval = free
        .iter()
        .zip(&s)
        .zip(&se)
        .map(|((f, &x), e)| e.map(|e| (f.of_reported(x - 1.96 * e), f.of_reported(x + 1.96 * e))))
        .collect();
    let correlation = (0..p)
        .map(|i| {
            (0..p)
                .map(|j| {
                    let c = cov.as_ref()?;
                    let v = c[(i, j)] / (c[(i, i)] * c[(j, j)]).sqrt();
                    v.is_finite().then_some(v)
                })
                .collect()
        })
        .collect();
    Ok((
        Fit {
            names: Vec::new(),
            estimate: Vec::new(),
            standard_error: se,
            log: Vec::new(),
            interval,
            correlation,
            chi2: 0.0,
            dof: 0,
            residuals: Vec::new(),
            rank,
            iterations: 0,
            evaluations: 0,
            converged: false,
            at_bound: Vec::new(),
        },
        2 * p,
    ))
}

/// A profile-likelihood interval of one parameter.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Profile {
    /// The parameter.
    pub name: String,
    /// Where χ² (the others refit) rises 3.84 over the minimum below and above the
    /// estimate, θ; `None` where it does not within the bound.
    pub interval: (Option<f64>, Option<f64>),
    /// The points walked: (θ, χ² with the others refit).
    pub points: Vec<(f64, f64)>,
}

/// The rise of χ² over its minimum that bounds a 95 % profile interval (χ²₁ at 0.95).
pub const PROFILE_RISE: f64 = 3.841_458_820_694_124;

/// Profile-likelihood intervals of every parameter of `best` (a fit of `free` to `model`):
/// along each, in steps of its standard error (in the reported coordinates; a twentieth
/// of the span without one), the others refit from the best estimate, until χ² rises
/// [`PROFILE_RISE`] or the bound is reached (at most 24 steps a side); the crossing
/// linear in √(χ² − χ²min) between the two points around it.
pub fn profile(model: &dyn Model, free: &[Free], best: &Fit) -> Result<Vec<Profile>, FitError> {
    let mut out = Vec::new();
    for k in 0..free.len() {
        let f = &free[k];
        let (a, b) = f.span();
        let s0 = f.reported(best.estimate[k]);
        let step = best.standard_error[k]
            .unwrap_or((b - a) / 20.0)
            .max(1e-6 * (b - a));
        let mut points = vec![(best.estimate[k], best.chi2)];
        let mut ends = [None, None];
        for (side, sign) in [(0usize, -1.0), (1, 1.0)] {
            let mut prev = (s0, best.chi2);
            for m in 1..=24 {
                let s = s0 + sign * step * m as f64;
                if s <= a || s >= b {
                    break;
                }
                let theta = f.of_reported(s);
                let c2 = refit_without(model, free, best, k, theta)?;
                points.push((theta, c2));
                if c2 - best.chi2 >= PROFILE_RISE {
                    // √(χ² − χ²min) is linear in the parameter where χ² is quadratic:
                    // interpolated in it, the crossing of a linear model is exact.
                    let root = |c: f64| (c - best.chi2).max(0.0).sqrt();
                    let w = (PROFILE_RISE.sqrt() - root(prev.1)) / (root(c2) - root(prev.1));
                    ends[side] = Some(f.of_reported(prev.0 + w * (s - prev.0)));
                    break;
                }
                prev = (s, c2);
            }
        }
        points.sort_by(|x, y| x.0.total_cmp(&y.0));
        out.push(Profile {
            name: f.name.clone(),
            interval: (ends[0], ends[1]),
            points,
        });
    }
    Ok(out)
}

/// χ² with parameter `k` held at `theta` and the others refit from `best`.
fn refit_without(
    model: &dyn Model,
    free: &[Free],
    best: &Fit,
    k: usize,
    theta: f64,
) -> Result<f64, FitError> {
    if free.len() == 1 {
        return Ok(chi2(&model.residuals(&[theta]).map_err(|why| {
            FitError::Model {
                at: format!("{}={theta:e}", free[0].name),
                why,
            }
        })?));
    }
    let others: Vec<Free> = free
        .iter()
        .enumerate()
        .filter(|(j, _)| *j != k)
        .map(|(j, f)| Free {
            start: best.estimate[j],
            ..f.clone()
        })
        .collect();
    let held = |sub: &[f64]| -> Result<Vec<f64>, String> {
        let mut full = Vec::with_capacity(free.len());
        let mut it = sub.iter();
        for j in 0..free.len() {
            full.push(if j == k {
                theta
            } else {
                *it.next().expect("one per other")
            });
        }
        model.residuals(&full)
    };
    Ok(fit(&held, &others)?.chi2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// NIST StRD, nonlinear regression, "Misra1a" (lower difficulty): y = b1 (1 − e^(−b2 x)).
    const MISRA1A: [(f64, f64); 14] = [
        (77.6, 10.07),
        (114.9, 14.73),
        (141.1, 17.94),
        (190.8, 23.93),
        (239.9, 29.61),
        (289.0, 35.18),
        (332.8, 40.02),
        (378.4, 44.82),
        (434.8, 50.76),
        (477.3, 55.05),
        (536.8, 61.01),
        (593.1, 66.40),
        (689.1, 75.47),
        (760.0, 81.78),
    ];

    fn misra(start: [f64; 2]) -> (Fit, Vec<Free>) {
        let model = |b: &[f64]| -> Result<Vec<f64>, String> {
            Ok(MISRA1A
                .iter()
                .map(|(x, y)| b[0] * (1.0 - (-b[1] * x).exp()) - y)
                .collect())
        };
        let free = vec![
            Free {
                name: "b1".into(),
                lo: 1.0,
                hi: 1e4,
                log: true,
                start: start[0],
            },
            Free {
                name: "b2".into(),
                lo: 1e-6,
                hi: 1e-2,
                log: true,
                start: start[1],
            },
        ];
        (fit(&model, &free).unwrap(), free)
    }

    /// The certified values of Misra1a from both of NIST's starts, to 6 digits, and the
    /// certified residual sum of squares.
    #[test]
    fn misra1a_gives_the_certified_values_from_both_starts() {
        for start in [[500.0, 1e-4], [250.0, 5e-4]] {
            let (f, _) = misra(start);
            assert!(f.converged, "{f:?}");
            let rel = |a: f64, b: f64| ((a - b) / b).abs();
            assert!(
                rel(f.estimate[0], 2.389_421_291_8e2) < 1e-6,
                "{:?}",
                f.estimate
            );
            assert!(
                rel(f.estimate[1], 5.501_564_318_1e-4) < 1e-6,
                "{:?}",
                f.estimate
            );
            assert!(rel(f.chi2, 1.245_513_889_4e-1) < 1e-6, "{}", f.chi2);
            assert_eq!((f.rank, f.dof), (2, 12));
            // b1 and b2 are strongly anticorrelated in this problem.
            let r = f.correlation[0][1].unwrap();
            assert!(r < -0.95, "{r}");
            assert_eq!(f.correlated_pairs().len(), 1);
        }
    }

    /// With σ = 1 the unscaled covariance's standard errors are the certified ones over
    /// the residual standard deviation √(χ²/dof); in log₁₀, SE(b)/(b ln 10).
    #[test]
    fn standard_errors_match_the_certified_ones() {
        let (f, _) = misra([250.0, 5e-4]);
        let s = (f.chi2 / f.dof as f64).sqrt();
        let ln10 = std::f64::consts::LN_10;
        let se1 = f.standard_error[0].unwrap() * s * f.estimate[0] * ln10;
        let se2 = f.standard_error[1].unwrap() * s * f.estimate[1] * ln10;
        assert!(
            ((se1 - 2.707_007_524_1) / 2.707_007_524_1).abs() < 1e-3,
            "{se1}"
        );
        assert!(
            ((se2 - 7.266_868_843_6e-6) / 7.266_868_843_6e-6).abs() < 1e-3,
            "{se2}"
        );
        let (lo, hi) = f.interval[0].unwrap();
        assert!(lo < f.estimate[0] && f.estimate[0] < hi);
    }

    /// A linear model's profile interval is its Jacobian interval; a bound is respected; a
    /// parameter the data do not see makes the Jacobian rank deficient.
    #[test]
    fn profiles_bounds_and_rank() {
        let data = [(0.0, 1.0), (1.0, 3.1), (2.0, 4.9), (3.0, 7.2)];
        let model = |b: &[f64]| -> Result<Vec<f64>, String> {
            Ok(data
                .iter()
                .map(|(x, y)| (b[0] + b[1] * x - y) / 0.2)
                .collect())
        };
        let free = vec![
            Free {
                name: "a".into(),
                lo: -10.0,
                hi: 10.0,
                log: false,
                start: 0.0,
            },
            Free {
                name: "b".into(),
                lo: -10.0,
                hi: 10.0,
                log: false,
                start: 0.0,
            },
        ];
        let f = fit(&model, &free).unwrap();
        let prof = profile(&model, &free, &f).unwrap();
        for k in 0..2 {
            let (lo, hi) = f.interval[k].unwrap();
            let (plo, phi) = prof[k].interval;
            assert!(
                ((plo.unwrap() - lo) / (hi - lo)).abs() < 1e-3,
                "{prof:?} {lo}"
            );
            assert!(
                ((phi.unwrap() - hi) / (hi - lo)).abs() < 1e-3,
                "{prof:?} {hi}"
            );
        }
        // The slope bounded below its best value 2: the estimate sits at the bound.
        let bounded = vec![
            free[0].clone(),
            Free {
                hi: 1.5,
                start: 1.0,
                ..free[1].clone()
            },
        ];
        let f = fit(&model, &bounded).unwrap();
        assert!(f.estimate[1] <= 1.5 && f.at_bound[1], "{f:?}");
        // A parameter that changes nothing.
        let blind = |b: &[f64]| -> Result<Vec<f64>, String> {
            Ok(data
                .iter()
                .map(|(x, y)| (b[0] * x - y) / 0.2 + 0.0 * b[1])
                .collect())
        };
        let f = fit(&blind, &free).unwrap();
        assert_eq!(f.rank, 1);
        assert!(f.standard_error.iter().all(Option::is_none));
        // A model that fails is an error, not a result.
        let failing = |_: &[f64]| -> Result<Vec<f64>, String> { Err("stopped".into()) };
        assert!(matches!(fit(&failing, &free), Err(FitError::Model { .. })));
    }
}
