//! Every outcome's indices from the study's rows (Sobol or Morris, with bootstrap
//! intervals), and `indices.csv`/`indices2.csv`.

use super::design::{
    BOOTSTRAP_RESAMPLES, CONFIDENCE, Design, MORRIS_MATTERS, MORRIS_NONLINEAR, Method,
    SOBOL_MATTERS, SOBOL_WIDE,
};
use super::samples::Samples;
use crate::artifacts::rows;
use crate::stats::gsa;
use crate::study::outcomes::OUTCOMES;

/// One factor's indices for one outcome.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FactorIndex {
    /// Sobol first-order and total indices with intervals.
    Sobol(gsa::SobolIndex),
    /// Morris μ*, μ, σ.
    Morris(gsa::MorrisIndex),
}

/// One outcome's indices over every factor.
#[derive(Debug, Clone, PartialEq)]
pub struct OutcomeIndices {
    /// The outcome's name ([`OUTCOMES`], or a per-day one, [`Design::day_outcomes`]).
    pub outcome: String,
    /// One per factor, in factor order; empty when the outcome is undefined in too many runs.
    pub factors: Vec<FactorIndex>,
    /// The second-order indices of every pair of factors (Sobol with
    /// [`Design::second_order`]; empty otherwise).
    pub second: Vec<gsa::SecondOrderIndex>,
    /// Runs in which the outcome is defined.
    pub defined_runs: usize,
    /// Blocks (Sobol) or effects (Morris, the fewest of any factor) the estimate used.
    pub used: usize,
    /// The outcome's variance over the runs (0: constant, no parameter changes it).
    pub variance: f64,
}

impl OutcomeIndices {
    /// The widest S_T interval when it is wider than [`SOBOL_WIDE`] (Sobol only): the
    /// estimates have not converged at this sample count.
    pub(crate) fn too_wide(&self) -> Option<f64> {
        let widest = self
            .factors
            .iter()
            .filter_map(|f| match f {
                FactorIndex::Sobol(i) => Some(i.total_hi - i.total_lo),
                FactorIndex::Morris(_) => None,
            })
            .fold(0.0_f64, f64::max);
        (widest > SOBOL_WIDE).then_some(widest)
    }

    /// The widest S_ij interval when it is wider than [`SOBOL_WIDE`]: the second-order
    /// estimates have not converged at this sample count.
    pub(crate) fn too_wide_second(&self) -> Option<f64> {
        let widest = self
            .second
            .iter()
            .map(|p| p.hi - p.lo)
            .fold(0.0_f64, f64::max);
        (widest > SOBOL_WIDE).then_some(widest)
    }

    /// The pairs that interact, most first ("cells.k_g × cells.tau_m (S_ij 0.12 [0.07,
    /// 0.18])"): the whole S_ij interval above [`SOBOL_MATTERS`]; the second list holds the
    /// pairs whose S_ij is above it but whose interval reaches below.
    pub(crate) fn interactions(&self, design: &Design) -> (Vec<Ranked>, Vec<Ranked>) {
        let mut strong: Vec<(f64, Ranked)> = Vec::new();
        let mut weak: Vec<(f64, Ranked)> = Vec::new();
        for p in &self.second {
            let text = Ranked {
                name: format!("{} × {}", design.factors[p.i].key, design.factors[p.j].key),
                why: format!("S_ij {:.2} [{:.2}, {:.2}]", p.value, p.lo, p.hi),
            };
            if p.lo > SOBOL_MATTERS {
                strong.push((p.value, text));
            } else if p.value > SOBOL_MATTERS {
                weak.push((p.value, text));
            }
        }
        (most_first(strong), most_first(weak))
    }

    /// The factors that matter, most first, with the reason in words ("S_T 0.81
    /// [0.77, 0.85]"); the second list holds those that may matter (Sobol only).
    pub(crate) fn ranking(&self, design: &Design) -> (Vec<Ranked>, Vec<Ranked>) {
        let mut strong: Vec<(f64, Ranked)> = Vec::new();
        let mut weak: Vec<(f64, Ranked)> = Vec::new();
        let max_mu_star = self
            .factors
            .iter()
            .filter_map(|f| match f {
                FactorIndex::Morris(m) => Some(m.mu_star),
                FactorIndex::Sobol(_) => None,
            })
            .fold(0.0_f64, f64::max);
        for (f, ix) in design.factors.iter().zip(&self.factors) {
            match ix {
                FactorIndex::Sobol(s) => {
                    let text = Ranked {
                        name: f.key.clone(),
                        why: format!(
                            "S_T {:.2} [{:.2}, {:.2}], S_1 {:.2}",
                            s.total, s.total_lo, s.total_hi, s.first
                        ),
                    };
                    if s.total_lo > SOBOL_MATTERS {
                        strong.push((s.total, text));
                    } else if s.total > SOBOL_MATTERS {
                        weak.push((s.total, text));
                    }
                }
                FactorIndex::Morris(m) => {
                    if max_mu_star > 0.0 && m.mu_star >= MORRIS_MATTERS * max_mu_star {
                        let shape = if m.sigma > MORRIS_NONLINEAR * m.mu_star {
                            ", non-linear or interacting"
                        } else {
                            ""
                        };
                        strong.push((
                            m.mu_star,
                            Ranked {
                                name: f.key.clone(),
                                why: format!(
                                    "μ* {:.3e}, μ {:.3e}, σ {:.3e}{shape}",
                                    m.mu_star, m.mu, m.sigma
                                ),
                            },
                        ));
                    }
                }
            }
        }
        (most_first(strong), most_first(weak))
    }
}

/// A factor (or a pair of factors, `a × b`) that matters, and why in numbers: shown as
/// `name (why)`, e.g. `cells.k_g (S_T 0.81 [0.77, 0.85], S_1 0.80)`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Ranked {
    /// The factor's key, or the pair's keys joined by ` × `.
    pub name: String,
    /// The indices that rank it.
    pub why: String,
}

impl std::fmt::Display for Ranked {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({})", self.name, self.why)
    }
}

/// The ranked items, largest index first.
fn most_first(mut v: Vec<(f64, Ranked)>) -> Vec<Ranked> {
    v.sort_by(|a, b| b.0.total_cmp(&a.0));
    v.into_iter().map(|(_, r)| r).collect()
}

/// Every outcome's indices from the study's rows (all of them: the caller checks that
/// none is missing). An outcome undefined in a run (a stopped run) drops that run's block
/// (Sobol) or effects (Morris).
pub fn indices(design: &Design, samples: &Samples) -> Vec<OutcomeIndices> {
    let d = design.factors.len();
    let points = design.points();
    let days = design.day_outcomes();
    let names: Vec<String> = OUTCOMES
        .iter()
        .map(|o| o.name.to_string())
        .chain(days)
        .collect();
    (0..names.len())
        .map(|k| {
            let value = |r: usize| match k.checked_sub(OUTCOMES.len()) {
                None => samples.rows.get(&r).map_or(f64::NAN, |o| o.values()[k]),
                Some(j) => samples
                    .at_days
                    .get(&r)
                    .and_then(|v| v.get(j).copied())
                    .unwrap_or(f64::NAN),
            };
            let y: Vec<f64> = (0..design.rows()).map(value).collect();
            let defined: Vec<f64> = y.iter().copied().filter(|v| v.is_finite()).collect();
            let variance = sample_variance(&defined);
            let mut out = OutcomeIndices {
                outcome: names[k].clone(),
                factors: Vec::new(),
                second: Vec::new(),
                defined_runs: defined.len(),
                used: 0,
                variance,
            };
            let seed = design.seed ^ (k as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15);
            match design.method {
                Method::Sobol => {
                    if let Some(r) = gsa::sobol_indices(
                        &y,
                        d,
                        design.samples,
                        design.second_order,
                        BOOTSTRAP_RESAMPLES,
                        CONFIDENCE,
                        seed,
                    ) {
                        out.used = r.blocks_used;
                        out.factors = r.indices.into_iter().map(FactorIndex::Sobol).collect();
                        out.second = r.second;
                    }
                }
                Method::Morris => {
                    let m =
                        gsa::morris_indices(&points, &y, d, BOOTSTRAP_RESAMPLES, CONFIDENCE, seed);
                    out.used = m.iter().map(|m| m.effects).min().unwrap_or(0);
                    if out.used > 0 {
                        out.factors = m.into_iter().map(FactorIndex::Morris).collect();
                    }
                }
            }
            out
        })
        .collect()
}

/// The sample variance, from deviations about the first value (exactly 0 for a constant).
pub(super) fn sample_variance(v: &[f64]) -> f64 {
    if v.len() < 2 {
        return 0.0;
    }
    let shifted: Vec<f64> = v.iter().map(|x| x - v[0]).collect();
    let mean = shifted.iter().sum::<f64>() / v.len() as f64;
    shifted.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (v.len() - 1) as f64
}

/// `indices.csv`: one row per outcome and factor ([`rows::SobolRow`] or
/// [`rows::MorrisRow`], by the design's method).
pub fn indices_csv(design: &Design, all: &[OutcomeIndices]) -> String {
    let (mut sobol, mut morris) = (Vec::new(), Vec::new());
    for o in all {
        for (f, ix) in design.factors.iter().zip(&o.factors) {
            let (outcome, key) = (o.outcome.to_string(), f.key.clone());
            match ix {
                FactorIndex::Sobol(i) => sobol.push(rows::SobolRow {
                    outcome,
                    key,
                    first: i.first,
                    first_lo: i.first_lo,
                    first_hi: i.first_hi,
                    total: i.total,
                    total_lo: i.total_lo,
                    total_hi: i.total_hi,
                    blocks_used: o.used,
                    variance: o.variance,
                    first_sd: i.first_sd,
                    total_sd: i.total_sd,
                }),
                FactorIndex::Morris(m) => morris.push(rows::MorrisRow {
                    outcome,
                    key,
                    mu_star: m.mu_star,
                    mu_star_lo: m.mu_star_lo,
                    mu_star_hi: m.mu_star_hi,
                    mu: m.mu,
                    sigma: m.sigma,
                    effects: m.effects,
                    variance: o.variance,
                }),
            }
        }
    }
    match design.method {
        Method::Sobol => rows::table(&sobol),
        Method::Morris => rows::table(&morris),
    }
}

/// `indices2.csv` (Sobol with [`Design::second_order`]): one row per outcome and pair of
/// factors, `S_ij` with its interval ([`rows::PairRow`]).
pub(crate) fn indices2_csv(design: &Design, all: &[OutcomeIndices]) -> String {
    let pairs: Vec<rows::PairRow> = all
        .iter()
        .flat_map(|o| {
            o.second.iter().map(|p| rows::PairRow {
                outcome: o.outcome.to_string(),
                key_i: design.factors[p.i].key.clone(),
                key_j: design.factors[p.j].key.clone(),
                second: p.value,
                second_lo: p.lo,
                second_hi: p.hi,
                blocks_used: o.used,
            })
        })
        .collect();
    rows::table(&pairs)
}
