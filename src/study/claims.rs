//! The checkable claims of MODEL.md §7, evaluated from recorded runs.
//!
//! Every claim is a pure function of [`Series`] (the probe at x = L/2 and ξ(x, t)); the
//! thresholds that turn the paper's words into numbers are the named constants below,
//! fixed from the wording ("more than 10×", "about two orders of magnitude", "~0"), not
//! from the results. A claim whose presets did not run to `time.end_days` fails with
//! the reason the solver gave.

use crate::study::series::{Series, half_crossings};
use std::collections::BTreeMap;

/// Recorded runs by preset name.
pub type Runs = BTreeMap<String, Series>;

/// "decays to ~0" / "vanishes": the final value is below this fraction of the run's maximum.
pub(crate) const NEAR_ZERO: f64 = 0.05;
/// "rises by more than 10×".
pub(crate) const RISE_FACTOR: f64 = 10.0;
/// "levels off": relative change over the last [`LEVEL_WINDOW_DAYS`] below this.
pub(crate) const LEVEL_TOL: f64 = 0.10;
/// Window of the "levels off" / "plateau" / "finally" tests, days.
pub(crate) const LEVEL_WINDOW_DAYS: f64 = 5.0;
/// "ECM stays small relative to φ_n": final φ_ECM / φ_n below this.
pub(crate) const SMALL_RATIO: f64 = 0.25;
/// "much larger": ratio above this.
pub(crate) const MUCH_LARGER: f64 = 10.0;
/// "nearly uniform" O₂: (max c − min c)/c_ext over the domain stays below this (after day 1).
pub(crate) const UNIFORM_TOL: f64 = 0.05;
/// "visibly depleted" O₂: (max c − min c)/c_ext exceeds this at some time (after day 1).
pub(crate) const DEPLETED: f64 = 0.20;
/// Time after which O₂ and pressure are judged, days: the initial state is not in
/// equilibrium (c₀ ≠ c_ext at x = L, u = 0 while the growth strain G ≠ 0), and its first
/// step carries a transient that is the same for every k_g (it relaxes within hours).
pub(crate) const SETTLE_DAYS: f64 = 1.0;
/// "clearly lower": below this fraction of the reference.
pub(crate) const CLEARLY_LOWER: f64 = 0.8;
/// A population "decays" when it falls below this fraction of its peak, after the peak.
pub(crate) const DECAYED: f64 = 0.5;
/// "about the φ_n peak": the ratio of the peaks within [1/ABOUT, ABOUT].
pub(crate) const ABOUT: f64 = 2.0;
/// Relative dip/rise that separates two peaks of a series.
pub(crate) const PEAK_PROMINENCE: f64 = 0.05;
/// "dies out quickly": below [`DIES_OUT`] × its initial value before this day.
pub(crate) const QUICKLY_DAYS: f64 = 10.0;
/// "dies out" / "nearly vanish": below this fraction of the initial (or peak) value.
pub(crate) const DIES_OUT: f64 = 0.10;
/// "survives": final cell fraction at least this fraction of the initial one.
pub(crate) const SURVIVES: f64 = 0.10;
/// "after ~20 days".
pub(crate) const VANISH_DAY: f64 = 20.0;
/// "about two orders of magnitude": log10 of the ratio within 2 ± this.
pub(crate) const ORDERS_TOL: f64 = 1.0;

/// The verdict of one claim.
#[derive(Debug, Clone, PartialEq)]
pub struct ClaimResult {
    /// Number of the claim in MODEL.md §7.
    pub id: u8,
    /// The paper's figure it is about.
    pub figure: &'static str,
    /// What the paper says.
    pub statement: &'static str,
    /// Every check passed.
    pub pass: bool,
    /// The numbers behind the verdict, or why it could not be evaluated.
    pub measured: String,
    /// The runs the claim rests on that left their model (small strain past its limit,
    /// MODEL.md §8): its verdict is not about converged results.
    pub outside_model: Vec<String>,
}

impl ClaimResult {
    /// [`Self::measured`], with the runs outside their model named after it.
    pub(crate) fn measured_with_validity(&self) -> String {
        if self.outside_model.is_empty() {
            self.measured.clone()
        } else {
            format!(
                "{} [rests on runs outside the small-strain model: {}]",
                self.measured,
                self.outside_model.join(", ")
            )
        }
    }
}

/// A claim: what it says, which figure, and its evaluation.
pub struct Claim {
    /// Number of the claim in MODEL.md §7.
    pub id: u8,
    /// The paper's figure it is about.
    pub figure: &'static str,
    /// What the paper says.
    pub statement: &'static str,
    /// `Ok((pass, measured))`, or why a needed run cannot be used.
    pub eval: fn(&Runs) -> Result<(bool, String), ClaimError>,
}

const PERFUSED: [&str; 8] = [
    "perfused-ic1-kg1-csat",
    "perfused-ic1-kg1-cthr",
    "perfused-ic1-kg2-csat",
    "perfused-ic1-kg2-cthr",
    "perfused-ic2-kg1-csat",
    "perfused-ic2-kg1-cthr",
    "perfused-ic2-kg2-csat",
    "perfused-ic2-kg2-cthr",
];

/// Every claim of MODEL.md §7, in order.
pub(crate) const CLAIMS: &[Claim] = &[
    Claim {
        id: 1,
        figure: "Figs. 2 top, 3 left",
        statement: "static-ic1-kg1-csat: ξ = 1 everywhere at all times; φ_n decays to ~0; φ_v peaks between day 5 and 15",
        eval: claim1,
    },
    Claim {
        id: 2,
        figure: "Figs. 2 bottom, 3 right",
        statement: "static-ic1-kg2-csat: anisotropy appears between day 5 and 20, then φ_n rises > 10× and levels off by day 30; ECM small relative to φ_n",
        eval: claim2,
    },
    Claim {
        id: 3,
        figure: "Figs. 4, 5",
        statement: "static-ic1-csat: pressure drop much larger with k_g2 than k_g1; O₂ nearly uniform with k_g1, visibly depleted with k_g2",
        eval: claim3,
    },
    Claim {
        id: 4,
        figure: "Fig. 6 left",
        statement: "static-ic1-kg1-cthr: ECM clearly lower than with c_sat",
        eval: claim4,
    },
    Claim {
        id: 5,
        figure: "Fig. 6 right",
        statement: "static-ic1-kg2-cthr: φ_n decays later than with k_g1; φ_v rises to about the φ_n peak",
        eval: claim5,
    },
    Claim {
        id: 6,
        figure: "Figs. 7-9",
        statement: "static-ic2-kg1-csat: ξ switches on and off; φ_n shows a second peak; populations finally decrease",
        eval: claim6,
    },
    Claim {
        id: 7,
        figure: "Fig. 8 right",
        statement: "static-ic2-kg2-csat: anisotropy starts earlier than in static-ic1-kg2-csat",
        eval: claim7,
    },
    Claim {
        id: 8,
        figure: "Fig. 11 left",
        statement: "static-ic2-kg1-cthr: ξ = 1 throughout and φ_n dies out quickly",
        eval: claim8,
    },
    Claim {
        id: 9,
        figure: "Fig. 11 right",
        statement: "static-ic2-kg2-cthr: anisotropy and φ_n growth like c_sat, with a smaller final φ_n",
        eval: claim9,
    },
    Claim {
        id: 10,
        figure: "Fig. 15",
        statement: "perfused, every preset: ξ = 0 everywhere from the first step",
        eval: claim10,
    },
    Claim {
        id: 11,
        figure: "Fig. 12 left",
        statement: "perfused-ic1-kg1-csat: φ_n forms a plateau instead of dying out; φ_v vanishes",
        eval: claim11,
    },
    Claim {
        id: 12,
        figure: "Fig. 16 left",
        statement: "perfused-ic1-kg1-cthr: all populations decline and nearly vanish after ~20 days",
        eval: claim12,
    },
    Claim {
        id: 13,
        figure: "Fig. 18",
        statement: "perfused-ic2-kg1-cthr: the biomass survives to day 30",
        eval: claim13,
    },
    Claim {
        id: 14,
        figure: "Fig. 13",
        statement: "perfused, k_g2: pressure at x = L ends about two orders of magnitude above the k_g1 maximum",
        eval: claim14,
    },
];

/// Evaluates every claim on `runs`. A claim rests on a run when it cannot be evaluated
/// without it; every run outside its model that a claim rests on is named in
/// [`ClaimResult::outside_model`].
pub fn evaluate(runs: &Runs) -> Vec<ClaimResult> {
    let mut results: Vec<ClaimResult> = CLAIMS
        .iter()
        .map(|c| {
            let (pass, measured) = match (c.eval)(runs) {
                Ok(v) => v,
                Err(reason) => (false, reason.to_string()),
            };
            ClaimResult {
                id: c.id,
                figure: c.figure,
                statement: c.statement,
                pass,
                measured,
                outside_model: Vec::new(),
            }
        })
        .collect();
    for (name, _) in runs.iter().filter(|(_, s)| s.outside_model.is_some()) {
        let mut without = runs.clone();
        without.remove(name);
        for (c, r) in CLAIMS.iter().zip(&mut results) {
            if (c.eval)(&without).is_err_and(|e| e == ClaimError::NotRun(name.clone())) {
                r.outside_model.push(name.clone());
            }
        }
    }
    results
}

// ---------------------------------------------------------------- helpers

/// Why a claim could not be evaluated: a run it needs cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClaimError {
    /// The run was not among those recorded.
    #[error("{0} was not run")]
    NotRun(String),
    /// The run stopped.
    #[error("{name} stopped at day {t_days:.2} (x = {x_cm:.4} cm): {cause}")]
    Stopped {
        /// The run.
        name: String,
        /// When, days.
        t_days: f64,
        /// Where, cm.
        x_cm: f64,
        /// Why.
        cause: String,
    },
    /// The run ended before its end time.
    #[error("{name} ended at day {last:.2}, before day {end:.2}")]
    EndedEarly {
        /// The run.
        name: String,
        /// Its last time, days.
        last: f64,
        /// Its end time, days.
        end: f64,
    },
    /// The run has fewer than two recorded times.
    #[error("{0} has no steps")]
    NoSteps(String),
}

/// The run `name`, if it was recorded and reached its end time.
fn need<'a>(runs: &'a Runs, name: &str) -> Result<&'a Series, ClaimError> {
    let s = runs
        .get(name)
        .ok_or_else(|| ClaimError::NotRun(name.to_string()))?;
    if let Some(stop) = &s.stop {
        return Err(ClaimError::Stopped {
            name: name.to_string(),
            t_days: stop.t_days,
            x_cm: stop.x_cm,
            cause: stop.cause.clone(),
        });
    }
    if !s.completed() {
        return Err(ClaimError::EndedEarly {
            name: name.to_string(),
            last: s.last_t(),
            end: s.end_days,
        });
    }
    if s.t.len() < 2 {
        return Err(ClaimError::NoSteps(name.to_string()));
    }
    Ok(s)
}

/// (index, value) of the maximum of `v` (first one on ties); (0, NaN) when empty.
pub(crate) fn argmax(v: &[f64]) -> (usize, f64) {
    v.iter()
        .copied()
        .enumerate()
        .fold((0, f64::NAN), |(bi, bv), (i, x)| {
            if bv.is_nan() || x > bv {
                (i, x)
            } else {
                (bi, bv)
            }
        })
}

fn last(v: &[f64]) -> f64 {
    v.last().copied().unwrap_or(f64::NAN)
}

/// First time after the maximum of `v` at which it falls below `frac` × max.
pub(crate) fn decay_time(t: &[f64], v: &[f64], frac: f64) -> Option<f64> {
    let (i, m) = argmax(v);
    (i..v.len()).find(|&j| v[j] < frac * m).map(|j| t[j])
}

/// Relative change of `v` over the last `window_days`: |v(end) − v(end − w)| / |v(end)|.
pub(crate) fn relative_change_over(s: &Series, v: &[f64], window_days: f64) -> f64 {
    let j = s.index_at(s.last_t() - window_days);
    let end = last(v);
    ((end - v[j]) / end).abs()
}

/// Peaks of `v`: maxima (t = 0 included) followed by a relative fall of at least
/// `prominence`, with a relative rise of at least `prominence` between two of them.
pub(crate) fn peaks(v: &[f64], prominence: f64) -> usize {
    let Some(&first) = v.first() else { return 0 };
    let (mut count, mut hi, mut lo, mut rising) = (0, first, first, true);
    for &x in &v[1..] {
        if rising {
            if x > hi {
                hi = x;
            } else if x < hi * (1.0 - prominence) {
                count += 1;
                lo = x;
                rising = false;
            }
        } else if x < lo {
            lo = x;
        } else if x > lo * (1.0 + prominence) {
            hi = x;
            rising = true;
        }
    }
    count
}

/// Largest |p| anywhere after day `from`.
pub fn peak_pressure(s: &Series, from: f64) -> f64 {
    s.t.iter()
        .zip(&s.p_peak)
        .filter(|(t, _)| **t >= from)
        .map(|(_, p)| *p)
        .fold(0.0, f64::max)
}

/// Largest relative spread of O₂ over the domain, (max c − min c)/c_ext, after day `from`.
pub(crate) fn o2_spread(s: &Series, from: f64) -> f64 {
    s.t.iter()
        .zip(s.c_max.iter().zip(&s.c_min))
        .filter(|(t, _)| **t >= from)
        .map(|(_, (hi, lo))| (hi - lo) / s.c_ext)
        .fold(0.0, f64::max)
}

fn days(t: Option<f64>) -> String {
    t.map_or("never".into(), |t| format!("day {t:.2}"))
}

/// The checks of one claim, each with the numbers behind it. The claim passes when every
/// check passes, by construction: the verdict and its text come from the same list.
#[derive(Debug, Default)]
struct Verdict {
    checks: Vec<(bool, String)>,
}

impl Verdict {
    /// Adds a check: whether it holds, and what was measured (with the bound it is held to).
    fn check(mut self, holds: bool, measured: String) -> Self {
        self.checks.push((holds, measured));
        self
    }

    /// "levels off": `level`, the relative change over the last [`LEVEL_WINDOW_DAYS`],
    /// below [`LEVEL_TOL`].
    fn levels_off(self, level: f64) -> Self {
        self.check(
            level < LEVEL_TOL,
            format!(
                "last {LEVEL_WINDOW_DAYS} d change {:.1}% (< {}%)",
                100.0 * level,
                100.0 * LEVEL_TOL
            ),
        )
    }

    /// `(every check holds, the measurements each marked [ok] or [NO])`.
    fn done(self) -> Result<(bool, String), ClaimError> {
        let pass = !self.checks.is_empty() && self.checks.iter().all(|(h, _)| *h);
        let text: Vec<String> = self
            .checks
            .into_iter()
            .map(|(h, m)| format!("{m} [{}]", if h { "ok" } else { "NO" }))
            .collect();
        Ok((pass, text.join("; ")))
    }
}

// ---------------------------------------------------------------- the claims

fn claim1(runs: &Runs) -> Result<(bool, String), ClaimError> {
    let s = need(runs, "static-ic1-kg1-csat")?;
    let aniso = s.aniso_nodes.iter().copied().max().unwrap_or(0);
    let n = s.fraction(0);
    let (_, n_max) = argmax(&n);
    let n_ratio = last(&n) / n_max;
    let (iv, _) = argmax(&s.fraction(1));
    let tv = s.t[iv];
    Verdict::default()
        .check(aniso == 0, format!("max anisotropic nodes {aniso}"))
        .check(
            n_ratio < NEAR_ZERO,
            format!("final/peak φ_n {n_ratio:.3} (< {NEAR_ZERO})"),
        )
        .check(
            (5.0..=15.0).contains(&tv),
            format!("φ_v peaks day {tv:.2} (in [5, 15])"),
        )
        .done()
}

fn claim2(runs: &Runs) -> Result<(bool, String), ClaimError> {
    let s = need(runs, "static-ic1-kg2-csat")?;
    let onset = s.anisotropy_onset();
    let n = s.fraction(0);
    let at_onset = onset.map_or(f64::NAN, |t| n[s.index_at(t)]);
    let rise = last(&n) / at_onset;
    let level = relative_change_over(s, &n, LEVEL_WINDOW_DAYS);
    let ecm = last(&s.fraction(3)) / last(&n);
    Verdict::default()
        .check(
            onset.is_some_and(|t| (5.0..=20.0).contains(&t)),
            format!("anisotropy from {} (in [5, 20])", days(onset)),
        )
        .check(
            rise > RISE_FACTOR,
            format!("φ_n end/onset {rise:.1}× (> {RISE_FACTOR})"),
        )
        .levels_off(level)
        .check(
            ecm < SMALL_RATIO,
            format!("φ_ECM/φ_n {ecm:.3} (< {SMALL_RATIO})"),
        )
        .done()
}

fn claim3(runs: &Runs) -> Result<(bool, String), ClaimError> {
    let k1 = need(runs, "static-ic1-kg1-csat")?;
    let k2 = need(runs, "static-ic1-kg2-csat")?;
    let p1 = peak_pressure(k1, SETTLE_DAYS);
    let p2 = peak_pressure(k2, SETTLE_DAYS);
    let ratio = p2 / p1;
    let s1 = o2_spread(k1, SETTLE_DAYS);
    let s2 = o2_spread(k2, SETTLE_DAYS);
    Verdict::default()
        .check(
            ratio > MUCH_LARGER || (p1 == 0.0 && p2 > 0.0),
            format!(
                "peak |p| after day {SETTLE_DAYS} k_g2/k_g1 = {p2:.3e}/{p1:.3e} = {ratio:.3e} (> {MUCH_LARGER})"
            ),
        )
        .check(
            s1 < UNIFORM_TOL,
            format!(
                "O₂ spread k_g1 {:.1}% (< {}%)",
                100.0 * s1,
                100.0 * UNIFORM_TOL
            ),
        )
        .check(
            s2 > DEPLETED,
            format!("k_g2 {:.1}% (> {}%)", 100.0 * s2, 100.0 * DEPLETED),
        )
        .done()
}

fn claim4(runs: &Runs) -> Result<(bool, String), ClaimError> {
    let thr = need(runs, "static-ic1-kg1-cthr")?;
    let sat = need(runs, "static-ic1-kg1-csat")?;
    let e_thr = last(&thr.fraction(3));
    let e_sat = last(&sat.fraction(3));
    let r = e_thr / e_sat;
    Verdict::default()
        .check(
            r < CLEARLY_LOWER,
            format!(
                "final φ_ECM c_thr/c_sat = {e_thr:.3e}/{e_sat:.3e} = {r:.3} (< {CLEARLY_LOWER})"
            ),
        )
        .done()
}

fn claim5(runs: &Runs) -> Result<(bool, String), ClaimError> {
    let k2 = need(runs, "static-ic1-kg2-cthr")?;
    let k1 = need(runs, "static-ic1-kg1-cthr")?;
    let d2 = decay_time(&k2.t, &k2.fraction(0), DECAYED);
    let d1 = decay_time(&k1.t, &k1.fraction(0), DECAYED);
    let later = match (d1, d2) {
        (Some(a), Some(b)) => b > a,
        (Some(_), None) => true,
        _ => false,
    };
    let (_, n_peak) = argmax(&k2.fraction(0));
    let (_, v_peak) = argmax(&k2.fraction(1));
    let r = v_peak / n_peak;
    Verdict::default()
        .check(
            later,
            format!(
                "φ_n below {DECAYED}× peak: k_g2 {} vs k_g1 {}",
                days(d2),
                days(d1)
            ),
        )
        .check(
            (1.0 / ABOUT..=ABOUT).contains(&r),
            format!("peak φ_v/φ_n {r:.2} (in [{:.1}, {ABOUT}])", 1.0 / ABOUT),
        )
        .done()
}

fn claim6(runs: &Runs) -> Result<(bool, String), ClaimError> {
    let s = need(runs, "static-ic2-kg1-csat")?;
    // Switching episodes of the probe's daily anisotropic share, not per-step switches:
    // in a sliding region those count the time step (MODEL.md §6.5).
    let daily = s.probe_daily_shares();
    let episodes = half_crossings(&daily);
    let peak_day = daily.iter().copied().fold(0.0, f64::max);
    let partly = daily.iter().filter(|&&x| x > 0.0 && x < 1.0).count();
    let pk = peaks(&s.fraction(0), PEAK_PROMINENCE);
    let cells = s.cells();
    let change = {
        let j = s.index_at(s.last_t() - LEVEL_WINDOW_DAYS);
        (last(&cells) - cells[j]) / cells[j]
    };
    Verdict::default()
        .check(
            episodes >= 2,
            format!(
                "probe's daily anisotropic share crosses 1/2 {episodes} times (>= 2; highest day {peak_day:.2}, {partly} days partly anisotropic, share over the run {:.3})",
                s.probe_aniso_share()
            ),
        )
        .check(pk >= 2, format!("φ_n peaks {pk} (>= 2)"))
        .check(
            change < 0.0,
            format!(
                "cells over last {LEVEL_WINDOW_DAYS} d {:+.1}% (< 0)",
                100.0 * change
            ),
        )
        .done()
}

fn claim7(runs: &Runs) -> Result<(bool, String), ClaimError> {
    let ic2 = need(runs, "static-ic2-kg2-csat")?.anisotropy_onset();
    let ic1 = need(runs, "static-ic1-kg2-csat")?.anisotropy_onset();
    Verdict::default()
        .check(
            matches!((ic2, ic1), (Some(a), Some(b)) if a < b) || (ic2.is_some() && ic1.is_none()),
            format!("anisotropy onset IC2 {} vs IC1 {}", days(ic2), days(ic1)),
        )
        .done()
}

fn claim8(runs: &Runs) -> Result<(bool, String), ClaimError> {
    let s = need(runs, "static-ic2-kg1-cthr")?;
    let aniso = s.aniso_nodes.iter().copied().max().unwrap_or(0);
    let n = s.fraction(0);
    let t_die = (0..n.len())
        .find(|&i| n[i] < DIES_OUT * n[0])
        .map(|i| s.t[i]);
    Verdict::default()
        .check(aniso == 0, format!("max anisotropic nodes {aniso}"))
        .check(
            t_die.is_some_and(|t| t < QUICKLY_DAYS),
            format!(
                "φ_n below {DIES_OUT}× initial at {} (< day {QUICKLY_DAYS})",
                days(t_die)
            ),
        )
        .done()
}

fn claim9(runs: &Runs) -> Result<(bool, String), ClaimError> {
    let thr = need(runs, "static-ic2-kg2-cthr")?;
    let sat = need(runs, "static-ic2-kg2-csat")?;
    let onset = thr.anisotropy_onset();
    let n = thr.fraction(0);
    let (_, n_max) = argmax(&n);
    let growth = n_max / n[0];
    let n_sat = last(&sat.fraction(0));
    Verdict::default()
        .check(onset.is_some(), format!("anisotropy from {}", days(onset)))
        .check(growth > 1.0, format!("peak/initial φ_n {growth:.2} (> 1)"))
        .check(
            last(&n) < n_sat,
            format!(
                "final φ_n c_thr {:.3e} vs c_sat {n_sat:.3e} (smaller)",
                last(&n)
            ),
        )
        .done()
}

fn claim10(runs: &Runs) -> Result<(bool, String), ClaimError> {
    let mut verdict = Verdict::default();
    for name in PERFUSED {
        let s = need(runs, name)?;
        let min = s.aniso_nodes[1..].iter().copied().min().unwrap_or(0);
        verdict = verdict.check(
            min >= s.nodes,
            format!(
                "{name}: fewest anisotropic nodes after step 0 {min} of {}",
                s.nodes
            ),
        );
    }
    verdict.done()
}

fn claim11(runs: &Runs) -> Result<(bool, String), ClaimError> {
    let s = need(runs, "perfused-ic1-kg1-csat")?;
    let n = s.fraction(0);
    let (_, n_max) = argmax(&n);
    let alive = last(&n) / n_max;
    let level = relative_change_over(s, &n, LEVEL_WINDOW_DAYS);
    let v = s.fraction(1);
    let (_, v_max) = argmax(&v);
    let v_ratio = last(&v) / v_max;
    Verdict::default()
        .check(
            alive >= NEAR_ZERO,
            format!("final/peak φ_n {alive:.3} (>= {NEAR_ZERO})"),
        )
        .levels_off(level)
        .check(
            v_ratio < NEAR_ZERO,
            format!("final/peak φ_v {v_ratio:.3} (< {NEAR_ZERO})"),
        )
        .done()
}

fn claim12(runs: &Runs) -> Result<(bool, String), ClaimError> {
    let s = need(runs, "perfused-ic1-kg1-cthr")?;
    let i = s.index_at(VANISH_DAY);
    let mut verdict = Verdict::default();
    for (eta, label) in [(0, "φ_n"), (1, "φ_v"), (2, "φ_q")] {
        let v = s.fraction(eta);
        let (_, m) = argmax(&v);
        let r = if m > 0.0 { v[i] / m } else { 0.0 };
        verdict = verdict.check(
            r < DIES_OUT,
            format!("{label} at day {:.1} / peak {r:.3} (< {DIES_OUT})", s.t[i]),
        );
    }
    verdict.done()
}

fn claim13(runs: &Runs) -> Result<(bool, String), ClaimError> {
    let s = need(runs, "perfused-ic2-kg1-cthr")?;
    let cells = s.cells();
    let r = last(&cells) / cells[0];
    Verdict::default()
        .check(
            r >= SURVIVES,
            format!(
                "cells at day {:.1} / initial = {r:.3} (>= {SURVIVES})",
                s.last_t()
            ),
        )
        .done()
}

fn claim14(runs: &Runs) -> Result<(bool, String), ClaimError> {
    let mut verdict = Verdict::default();
    for (ic, c) in [
        ("ic1", "csat"),
        ("ic1", "cthr"),
        ("ic2", "csat"),
        ("ic2", "cthr"),
    ] {
        let k1 = need(runs, &format!("perfused-{ic}-kg1-{c}"))?;
        let k2 = need(runs, &format!("perfused-{ic}-kg2-{c}"))?;
        let orders = (last(&k2.p_l).abs() / peak_pressure(k1, SETTLE_DAYS)).log10();
        verdict = verdict.check(
            (orders - 2.0).abs() <= ORDERS_TOL,
            format!(
                "{ic}-{c}: log10 of final p(L) with k_g2 over peak |p| with k_g1 after day {SETTLE_DAYS} {orders:.2} (2 ± {ORDERS_TOL})"
            ),
        );
    }
    verdict.done()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::series::Stop;

    const NODES: usize = 11;

    /// A synthetic run to day 30 with steps of 0.25 days. `f(t)` gives the probe
    /// fractions, the anisotropic node count, p(L) and (c_min, c_max) relative to c_ext = 1.
    fn synth(name: &str, f: impl Fn(f64) -> ([f64; 4], usize, f64, (f64, f64))) -> Series {
        let mut s = Series::new(
            name,
            30.0,
            1.0,
            crate::study::output::FieldGrid::new(6.0, 1.0),
        );
        s.nodes = NODES;
        for i in 0..=120 {
            let t = i as f64 * 0.25;
            let (phi, aniso, p, (cmin, cmax)) = f(t);
            s.t.push(t);
            s.phi.push(phi);
            s.c.push(cmin);
            s.p.push(p / 2.0);
            // Lagged timing: the switch in force over a step is the one at its start.
            let before = s.probe_aniso_days.last().copied().unwrap_or(0.0);
            let held = s.aniso_nodes.last().is_some_and(|&n| n > 0);
            s.probe_aniso_days
                .push(before + if held { 0.25 } else { 0.0 });
            s.xi.push(u8::from(aniso == 0));
            s.aniso_nodes.push(aniso);
            s.p_l.push(p);
            s.p_peak.push(p.abs());
            s.c_min.push(cmin);
            s.c_max.push(cmax);
            s.strain_max.push(0.0);
        }
        s
    }

    fn runs(list: Vec<Series>) -> Runs {
        list.into_iter().map(|s| (s.name.clone(), s)).collect()
    }

    fn eval(id: u8, r: &Runs) -> ClaimResult {
        evaluate(r).into_iter().find(|c| c.id == id).unwrap()
    }

    fn bump(t: f64, at: f64, width: f64) -> f64 {
        (-((t - at) / width).powi(2)).exp()
    }

    /// Decaying φ_n, φ_v bump at `v_at`, isotropic.
    fn quiet(name: &str, v_at: f64, ecm: f64) -> Series {
        synth(name, move |t| {
            (
                [
                    0.005 * (-t / 3.0).exp(),
                    0.001 + 0.002 * bump(t, v_at, 3.0),
                    0.001,
                    ecm,
                ],
                0,
                1e-6,
                (0.99, 1.0),
            )
        })
    }

    /// φ_n growing 20× after anisotropy at day `onset`, leveling off.
    fn growing(name: &str, onset: f64, final_n: f64) -> Series {
        synth(name, move |t| {
            let n = if t < onset {
                0.005
            } else {
                0.005 + (final_n - 0.005) * (1.0 - (-(t - onset) / 2.0).exp())
            };
            (
                [n, 0.001, 0.001, 0.01 * n],
                if t >= onset { 5 } else { 0 },
                1e-3,
                (0.5, 1.0),
            )
        })
    }

    #[test]
    fn a_verdict_passes_exactly_when_every_check_does() {
        let v = |checks: &[bool]| {
            checks
                .iter()
                .enumerate()
                .fold(Verdict::default(), |v, (i, &h)| v.check(h, format!("c{i}")))
                .done()
                .unwrap()
        };
        assert_eq!(v(&[true, true]), (true, "c0 [ok]; c1 [ok]".to_string()));
        assert_eq!(v(&[true, false]), (false, "c0 [ok]; c1 [NO]".to_string()));
        assert!(!v(&[false, true]).0);
        // No check is no verdict.
        assert!(!v(&[]).0);
    }

    #[test]
    fn claim1_passes_and_fails() {
        let good = runs(vec![quiet("static-ic1-kg1-csat", 10.0, 0.001)]);
        assert!(eval(1, &good).pass, "{}", eval(1, &good).measured);
        let bad = runs(vec![quiet("static-ic1-kg1-csat", 20.0, 0.001)]);
        let r = eval(1, &bad);
        assert!(!r.pass);
        assert!(r.measured.contains("day 20.00"), "{}", r.measured);
    }

    #[test]
    fn claim2_passes_and_fails() {
        let good = runs(vec![growing("static-ic1-kg2-csat", 10.0, 0.1)]);
        assert!(eval(2, &good).pass, "{}", eval(2, &good).measured);
        let bad = runs(vec![growing("static-ic1-kg2-csat", 10.0, 0.03)]);
        assert!(!eval(2, &bad).pass);
    }

    #[test]
    fn claim3_passes_and_fails() {
        let k1 = quiet("static-ic1-kg1-csat", 10.0, 0.001);
        let good = runs(vec![k1.clone(), growing("static-ic1-kg2-csat", 10.0, 0.1)]);
        assert!(eval(3, &good).pass, "{}", eval(3, &good).measured);
        let mut k2 = growing("static-ic1-kg2-csat", 10.0, 0.1);
        k2.p_peak.iter_mut().for_each(|p| *p = 2e-6);
        assert!(!eval(3, &runs(vec![k1, k2])).pass);
    }

    #[test]
    fn claim4_passes_and_fails() {
        let sat = quiet("static-ic1-kg1-csat", 10.0, 0.01);
        let good = runs(vec![sat.clone(), quiet("static-ic1-kg1-cthr", 10.0, 0.005)]);
        assert!(eval(4, &good).pass);
        let bad = runs(vec![sat, quiet("static-ic1-kg1-cthr", 10.0, 0.009)]);
        assert!(!eval(4, &bad).pass);
    }

    #[test]
    fn claim5_passes_and_fails() {
        let k1 = quiet("static-ic1-kg1-cthr", 10.0, 0.001);
        let k2 = |v_peak: f64| {
            synth("static-ic1-kg2-cthr", move |t| {
                (
                    [
                        0.005 * bump(t, 8.0, 4.0),
                        v_peak * bump(t, 12.0, 4.0),
                        0.0,
                        0.0,
                    ],
                    0,
                    0.0,
                    (1.0, 1.0),
                )
            })
        };
        assert!(eval(5, &runs(vec![k1.clone(), k2(0.004)])).pass);
        assert!(!eval(5, &runs(vec![k1, k2(0.0005)])).pass);
    }

    #[test]
    fn claim6_passes_and_fails() {
        let s = |second: bool| {
            synth("static-ic2-kg1-csat", move |t| {
                let n = 0.05 * bump(t, 0.0, 5.0)
                    + if second {
                        0.03 * bump(t, 15.0, 3.0)
                    } else {
                        0.0
                    };
                let aniso = if second && (8.0..12.0).contains(&t) {
                    3
                } else {
                    0
                };
                ([n, 0.01, 0.01, 0.01], aniso, 0.0, (1.0, 1.0))
            })
        };
        assert!(
            eval(6, &runs(vec![s(true)])).pass,
            "{}",
            eval(6, &runs(vec![s(true)])).measured
        );
        assert!(!eval(6, &runs(vec![s(false)])).pass);
    }

    #[test]
    fn claim7_passes_and_fails() {
        let ic1 = growing("static-ic1-kg2-csat", 10.0, 0.1);
        assert!(
            eval(
                7,
                &runs(vec![ic1.clone(), growing("static-ic2-kg2-csat", 4.0, 0.1)])
            )
            .pass
        );
        assert!(
            !eval(
                7,
                &runs(vec![ic1, growing("static-ic2-kg2-csat", 12.0, 0.1)])
            )
            .pass
        );
    }

    #[test]
    fn claim8_passes_and_fails() {
        let good = runs(vec![quiet("static-ic2-kg1-cthr", 10.0, 0.001)]);
        assert!(eval(8, &good).pass, "{}", eval(8, &good).measured);
        let bad = runs(vec![growing("static-ic2-kg1-cthr", 10.0, 0.1)]);
        assert!(!eval(8, &bad).pass);
    }

    #[test]
    fn claim9_passes_and_fails() {
        let sat = growing("static-ic2-kg2-csat", 5.0, 0.2);
        assert!(
            eval(
                9,
                &runs(vec![sat.clone(), growing("static-ic2-kg2-cthr", 6.0, 0.1)])
            )
            .pass
        );
        assert!(
            !eval(
                9,
                &runs(vec![sat, growing("static-ic2-kg2-cthr", 6.0, 0.3)])
            )
            .pass
        );
    }

    fn perfused(all: bool) -> Vec<Series> {
        PERFUSED
            .iter()
            .map(|name| {
                let kg2 = name.contains("kg2");
                synth(name, move |t| {
                    let aniso = if all || t < 10.0 { NODES } else { NODES - 1 };
                    let p = if kg2 { 100.0 } else { 1.0 };
                    ([0.005, 0.0, 0.001, 0.001], aniso, p, (1.0, 1.0))
                })
            })
            .collect()
    }

    #[test]
    fn claim10_passes_and_fails() {
        assert!(eval(10, &runs(perfused(true))).pass);
        let r = eval(10, &runs(perfused(false)));
        assert!(!r.pass);
        assert!(r.measured.contains("10 of 11"), "{}", r.measured);
    }

    #[test]
    fn claim11_passes_and_fails() {
        let s = |plateau: f64| {
            synth("perfused-ic1-kg1-csat", move |t| {
                let n = plateau + (0.005 - plateau) * (-t / 3.0).exp();
                (
                    [n, 0.001 * (-t).exp(), 0.001, 0.001],
                    NODES,
                    1.0,
                    (1.0, 1.0),
                )
            })
        };
        assert!(eval(11, &runs(vec![s(0.002)])).pass);
        assert!(!eval(11, &runs(vec![s(0.0)])).pass);
    }

    #[test]
    fn claim12_passes_and_fails() {
        let s = |tau: f64| {
            synth("perfused-ic1-kg1-cthr", move |t| {
                let d = (-t / tau).exp();
                (
                    [0.005 * d, 0.001 * d, 0.001 * d, 0.001],
                    NODES,
                    1.0,
                    (1.0, 1.0),
                )
            })
        };
        assert!(eval(12, &runs(vec![s(5.0)])).pass);
        assert!(!eval(12, &runs(vec![s(24.0)])).pass);
    }

    #[test]
    fn claim13_passes_and_fails() {
        let s = |tau: f64| {
            synth("perfused-ic2-kg1-cthr", move |t| {
                let d = (-t / tau).exp();
                ([0.05 * d, 0.01 * d, 0.01 * d, 0.01], NODES, 1.0, (1.0, 1.0))
            })
        };
        assert!(eval(13, &runs(vec![s(24.0)])).pass);
        assert!(!eval(13, &runs(vec![s(3.0)])).pass);
    }

    #[test]
    fn claim14_passes_and_fails() {
        assert!(eval(14, &runs(perfused(true))).pass);
        let mut flat = perfused(true);
        for s in &mut flat {
            s.p_l.iter_mut().for_each(|p| *p = 1.0);
        }
        assert!(!eval(14, &runs(flat)).pass);
    }

    #[test]
    fn a_stopped_run_fails_its_claims_with_the_reason() {
        let mut s = quiet("static-ic1-kg1-csat", 10.0, 0.001);
        s.t.truncate(50);
        s.stop = Some(Stop {
            t_days: 12.25,
            x_cm: 0.1,
            node: 10,
            cause: "fixed point did not converge".into(),
        });
        let r = eval(1, &runs(vec![s]));
        assert!(!r.pass);
        assert!(
            r.measured.contains("stopped at day 12.25"),
            "{}",
            r.measured
        );
        let r = eval(13, &Runs::new());
        assert!(r.measured.contains("was not run"), "{}", r.measured);
        assert_eq!(evaluate(&Runs::new()).len(), 14);
    }

    #[test]
    fn claims_resting_on_runs_outside_the_model_name_them() {
        let mut s = quiet("static-ic1-kg1-csat", 10.0, 0.001);
        let r = eval(1, &runs(vec![s.clone()]));
        assert!(r.outside_model.is_empty());
        assert_eq!(r.measured_with_validity(), r.measured);
        s.outside_model = Some(crate::sim::OutsideModel {
            t_days: 0.04,
            x_cm: 0.0995,
            strain: 2.1,
        });
        let all = evaluate(&runs(vec![s]));
        assert_eq!(all[0].outside_model, ["static-ic1-kg1-csat"]);
        assert!(
            all[0]
                .measured_with_validity()
                .ends_with("[rests on runs outside the small-strain model: static-ic1-kg1-csat]")
        );
        // Claims that do not use the run are not marked.
        assert!(
            all.iter()
                .find(|c| c.id == 13)
                .unwrap()
                .outside_model
                .is_empty()
        );
    }

    #[test]
    fn helpers() {
        assert_eq!(peaks(&[1.0, 0.5, 1.0, 0.5], 0.05), 2);
        assert_eq!(peaks(&[1.0, 0.9, 0.8], 0.05), 1);
        assert_eq!(peaks(&[0.1, 0.2, 0.3], 0.05), 0);
        assert_eq!(argmax(&[1.0, 3.0, 2.0]), (1, 3.0));
        assert_eq!(
            decay_time(&[0.0, 1.0, 2.0], &[1.0, 0.6, 0.4], 0.5),
            Some(2.0)
        );
    }
}
