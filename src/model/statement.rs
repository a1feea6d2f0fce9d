//! Checked statements about a run: what a lesson's caption says, in a form a test can
//! check. A statement names a quantity ([`Quantity`], `what`), a place ([`Place`],
//! `where`), a window of days and a claim ([`Claim`], `is`):
//!
//! ```toml
//! [[scene.expect]]
//! what = "phi_ecm"
//! where = "probe"
//! from_day = 10
//! to_day = 12
//! is = "rising"
//! ```
//!
//! Places are reference (material) positions X: the probe is X = L/2, the wall X = 0, the
//! fluid X = L; `max`, `min` and `mean` are taken over X at each output time. The
//! vocabulary and its one parser are here, in the model layer, so that lessons and (later)
//! measured data share them; [`Statement::judge`] decides a claim on a series of (time,
//! value) points, and `crate::study::statements` records those series from a run.

use crate::model::units::Unit;
use std::fmt;

/// What a statement is about: a quantity at a place.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Proliferating cells φ_n, volume fraction.
    PhiN,
    /// Synthesising cells φ_v, volume fraction.
    PhiV,
    /// Quiescent cells φ_q, volume fraction.
    PhiQ,
    /// Extracellular matrix φ_ECM, volume fraction.
    PhiEcm,
    /// Fluid φ_fl = 1 − φ_s, volume fraction.
    PhiFl,
    /// Dissolved O₂ c, g/cm³.
    C,
    /// Fluid pressure p, dyne/cm².
    P,
    /// Solid displacement u, cm.
    U,
    /// The isotropy indicator over its threshold, r/r̄ (the switch is anisotropic above 1).
    RRatio,
    /// The anisotropic time share, the mean of 1 − ξ over the interval that ends at each
    /// output time (MODEL.md §6.5): 0 isotropic throughout, 1 anisotropic throughout.
    AnisoShare,
    /// g_v φ_v + g_q φ_q + g_ECM φ_ECM over r̄: the growth strain of the cells that do not
    /// divide and of the matrix, on the scale of r/r̄
    /// ([`crate::model::laws::non_dividing_growth_strain`]).
    Growth,
    /// r / (g_v φ_v + g_q φ_q + g_ECM φ_ECM): the isotropy indicator per unit growth strain
    /// of the non-dividing solid; H_B/H_A ≈ 2.17 wherever nothing loads the construct.
    RPerGrowth,
}

/// Every quantity with its name in a statement (`what = "…"`), in the order the lesson
/// format page lists them.
pub(crate) const QUANTITIES: [(&str, Quantity); 12] = [
    ("phi_n", Quantity::PhiN),
    ("phi_v", Quantity::PhiV),
    ("phi_q", Quantity::PhiQ),
    ("phi_ecm", Quantity::PhiEcm),
    ("phi_fl", Quantity::PhiFl),
    ("c", Quantity::C),
    ("p", Quantity::P),
    ("u", Quantity::U),
    ("r_ratio", Quantity::RRatio),
    ("aniso_share", Quantity::AnisoShare),
    ("growth", Quantity::Growth),
    ("r_per_growth", Quantity::RPerGrowth),
];

impl Quantity {
    /// Its name in a statement.
    pub fn name(self) -> &'static str {
        QUANTITIES
            .iter()
            .find(|(_, q)| *q == self)
            .map_or("?", |(n, _)| n)
    }

    /// The quantity named `name`.
    pub fn parse(name: &str) -> Result<Self, StatementError> {
        QUANTITIES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, q)| *q)
            .ok_or_else(|| StatementError::Quantity(name.to_string()))
    }

    /// Its symbol, for the verdict lines.
    pub fn symbol(self) -> &'static str {
        match self {
            Quantity::PhiN => "φ_n",
            Quantity::PhiV => "φ_v",
            Quantity::PhiQ => "φ_q",
            Quantity::PhiEcm => "φ_ECM",
            Quantity::PhiFl => "φ_fl",
            Quantity::C => "c",
            Quantity::P => "p",
            Quantity::U => "u",
            Quantity::RRatio => "r/r̄",
            Quantity::AnisoShare => "the anisotropic share",
            Quantity::Growth => "g*(φ_v + φ_q + φ_ECM)/r̄",
            Quantity::RPerGrowth => "r/(g*(φ_v + φ_q + φ_ECM))",
        }
    }

    /// Its unit (CGS; empty for a fraction or a ratio).
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::C => Unit::Oxygen.cgs(),
            Quantity::P => Unit::DynePerSquareCentimetre.cgs(),
            Quantity::U => Unit::Centimetre.cgs(),
            _ => "",
        }
    }
}

/// Where a statement looks: a reference (material) position X, or a reduction over X.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Place {
    /// The probe, X = L/2: the solver's probe rows, every step.
    Probe,
    /// The scaffold's wall, X = 0.
    Wall,
    /// The interface with the fluid, X = L.
    Fluid,
    /// The largest value over X at each output time.
    Max,
    /// The smallest value over X at each output time.
    Min,
    /// The mean over X at each output time (trapezoids on the reference positions, over L).
    Mean,
    /// A reference position X, cm (linear between the two nodes around it).
    At(f64),
}

/// The words a place takes (`where = "…"`), besides a position X in cm.
pub const PLACE_NAMES: [(&str, Place); 6] = [
    ("probe", Place::Probe),
    ("wall", Place::Wall),
    ("fluid", Place::Fluid),
    ("max", Place::Max),
    ("min", Place::Min),
    ("mean", Place::Mean),
];

impl Place {
    /// The place `value` names on a construct of length `length_cm`: one of
    /// [`PLACE_NAMES`], or a number, a reference position X in 0 ..= L cm.
    pub fn parse(value: &toml::Value, length_cm: f64) -> Result<Self, StatementError> {
        let at = |x: f64| {
            if x.is_finite() && (0.0..=length_cm).contains(&x) {
                Ok(Place::At(x))
            } else {
                Err(StatementError::Place(format!("{x}"), length_cm))
            }
        };
        match value {
            toml::Value::String(s) => PLACE_NAMES
                .iter()
                .find(|(n, _)| n == s)
                .map(|(_, p)| *p)
                .ok_or_else(|| StatementError::Place(format!("\"{s}\""), length_cm)),
            toml::Value::Float(x) => at(*x),
            toml::Value::Integer(x) => at(*x as f64),
            other => Err(StatementError::Place(other.to_string(), length_cm)),
        }
    }

    /// The place `text` names (a data file's `where`): one of [`PLACE_NAMES`], or a
    /// number, a reference position X in 0 ..= L cm; `None` for anything else.
    pub fn from_text(text: &str, length_cm: f64) -> Option<Self> {
        if let Some((_, p)) = PLACE_NAMES.iter().find(|(n, _)| *n == text) {
            return Some(*p);
        }
        text.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite() && (0.0..=length_cm).contains(x))
            .map(Place::At)
    }

    /// Its name in a statement: a word, or the position in cm.
    pub fn name(&self) -> String {
        match self {
            Place::At(x) => format!("{x}"),
            p => PLACE_NAMES
                .iter()
                .find(|(_, q)| q == p)
                .map_or("?", |(n, _)| n)
                .to_string(),
        }
    }

    /// The place in words, for the verdict lines.
    pub fn words(&self) -> String {
        match self {
            Place::Probe => "at the probe (X = L/2)".into(),
            Place::Wall => "at the wall (X = 0)".into(),
            Place::Fluid => "at the fluid (X = L)".into(),
            Place::Max => "at its largest over X".into(),
            Place::Min => "at its smallest over X".into(),
            Place::Mean => "on average over X".into(),
            Place::At(x) => format!("at X = {x} cm"),
        }
    }

    /// The value of the nodal values `v` at reference positions `x` (ascending, from 0 to
    /// L) this place takes; [`Place::Probe`] is the node nearest the middle (the solver's
    /// own probe is recorded apart, every step). NaN for no nodes.
    pub fn reduce(&self, x: &[f64], v: &[f64]) -> f64 {
        let n = x.len().min(v.len());
        if n == 0 {
            return f64::NAN;
        }
        match *self {
            Place::Wall => v[0],
            Place::Fluid => v[n - 1],
            Place::Probe => v[n / 2],
            Place::Max => v[..n].iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Place::Min => v[..n].iter().copied().fold(f64::INFINITY, f64::min),
            Place::Mean => {
                let length = x[n - 1] - x[0];
                if n == 1 || length <= 0.0 {
                    return v[..n].iter().sum::<f64>() / n as f64;
                }
                let area: f64 = (1..n)
                    .map(|i| 0.5 * (v[i] + v[i - 1]) * (x[i] - x[i - 1]))
                    .sum();
                area / length
            }
            Place::At(at) => {
                let i = x[..n].partition_point(|&xi| xi < at);
                if i == 0 {
                    v[0]
                } else if i >= n {
                    v[n - 1]
                } else {
                    let w = (at - x[i - 1]) / (x[i] - x[i - 1]);
                    if w.is_finite() {
                        v[i - 1] + w * (v[i] - v[i - 1])
                    } else {
                        v[i]
                    }
                }
            }
        }
    }
}

/// A finite number: a TOML float or integer.
pub fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) if x.is_finite() => Some(*x),
        toml::Value::Integer(x) => Some(*x as f64),
        _ => None,
    }
}

/// `[lo, hi]`: two numbers with lo < hi.
pub fn interval(v: &toml::Value) -> Option<(f64, f64)> {
    match v.as_array()?.as_slice() {
        [lo, hi] => Some((number(lo)?, number(hi)?)).filter(|(lo, hi)| lo < hi),
        _ => None,
    }
}

/// What a statement claims of its quantity over its window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Claim {
    /// v(to) > v(from), and at every output time t the value is at least its running
    /// maximum since `from_day` less 1 % of the rise v(to) − v(from).
    Rising,
    /// The mirror image of [`Claim::Rising`].
    Falling,
    /// Above the value at every output time.
    Above(f64),
    /// Below the value at every output time.
    Below(f64),
    /// In [lo, hi] at every output time.
    Between(f64, f64),
}

/// The words `is` takes.
pub(crate) const CLAIM_NAMES: [&str; 5] = ["rising", "falling", "above", "below", "between"];

/// The share of the rise (fall) a rising (falling) series may dip back at any time.
pub(crate) const MONOTONE_TOLERANCE: f64 = 0.01;

impl Claim {
    /// The claim `is` names, with its `value`: a number for `above` and `below`, `[lo, hi]`
    /// for `between`, none for `rising` and `falling`.
    pub fn parse(is: &str, value: Option<&toml::Value>) -> Result<Self, StatementError> {
        match (is, value) {
            ("rising", None) => Ok(Claim::Rising),
            ("falling", None) => Ok(Claim::Falling),
            ("rising" | "falling", Some(_)) => Err(StatementError::ValueNotTaken(is.into())),
            ("above" | "below", Some(v)) => {
                let x = number(v)
                    .ok_or_else(|| StatementError::Value(is.into(), v.to_string(), "a number"))?;
                Ok(if is == "above" {
                    Claim::Above(x)
                } else {
                    Claim::Below(x)
                })
            }
            ("between", Some(v)) => match interval(v) {
                Some((lo, hi)) => Ok(Claim::Between(lo, hi)),
                None => Err(StatementError::Value(
                    is.into(),
                    v.to_string(),
                    "[lo, hi], two numbers with lo < hi",
                )),
            },
            ("above" | "below" | "between", None) => Err(StatementError::ValueMissing(is.into())),
            _ => Err(StatementError::Claim(is.to_string())),
        }
    }

    /// Its name in a statement.
    pub fn name(&self) -> &'static str {
        match self {
            Claim::Rising => "rising",
            Claim::Falling => "falling",
            Claim::Above(_) => "above",
            Claim::Below(_) => "below",
            Claim::Between(..) => "between",
        }
    }
}

/// Which run of a scene a statement is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RunOf {
    /// The scene's own run (heatmap A).
    #[default]
    Main,
    /// The run it is compared with (`compare`, heatmap B).
    Compare,
}

/// A statement's form that is wrong: what, and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StatementError {
    /// An unknown `what`.
    #[error("`{}` is not a quantity (allowed: {})", .0, names(&QUANTITIES.map(|(n, _)| n)))]
    Quantity(String),
    /// An unknown or out-of-range `where`.
    #[error("{} is not a place (allowed: {}, or a reference position X in cm, 0 ..= L = {})", .0, names(&PLACE_NAMES.map(|(n, _)| n)), .1)]
    Place(String, f64),
    /// An unknown `is`.
    #[error("`{}` is not a claim (allowed: {})", .0, names(&CLAIM_NAMES))]
    Claim(String),
    /// A `value` of the wrong form for its claim.
    #[error("{1} is not a value for `is = \"{0}\"` (expected {2})")]
    Value(String, String, &'static str),
    /// A claim that needs a `value` without one.
    #[error("`is = \"{0}\"` needs a `value`")]
    ValueMissing(String),
    /// A claim that takes no `value` with one.
    #[error("`is = \"{0}\"` takes no `value` (it compares the window's ends)")]
    ValueNotTaken(String),
    /// A window that is empty, reversed or outside the scene.
    #[error("{0}")]
    Window(String),
    /// An unknown `run`.
    #[error("`{0}` is not a run (allowed: \"main\", \"compare\")")]
    Run(String),
}

/// `"a", "b", "c"`: the allowed words of an error.
fn names(list: &[&str]) -> String {
    list.iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

impl RunOf {
    /// `"main"` or `"compare"`.
    pub fn parse(name: &str) -> Result<Self, StatementError> {
        match name {
            "main" => Ok(RunOf::Main),
            "compare" => Ok(RunOf::Compare),
            other => Err(StatementError::Run(other.to_string())),
        }
    }
}

/// A checked statement: `what` `where` from `from_day` to `to_day` `is` ….
#[derive(Debug, Clone, PartialEq)]
pub struct Statement {
    /// The quantity.
    pub what: Quantity,
    /// The place.
    pub place: Place,
    /// The window's first day.
    pub from_day: f64,
    /// The window's last day (≥ `from_day`; > it for rising and falling).
    pub to_day: f64,
    /// The claim.
    pub claim: Claim,
    /// The run it is about.
    pub run: RunOf,
}

/// Checks a window: `from` ≤ `to`, both finite, in 0 ..= `last_day` (the scene's day:
/// a statement says what the scene shows), and from < to for a claim about change.
pub(crate) fn check_window(
    from: f64,
    to: f64,
    claim: &Claim,
    last_day: f64,
) -> Result<(), StatementError> {
    let bad = |m: String| Err(StatementError::Window(m));
    if !(from.is_finite() && to.is_finite()) {
        return bad(format!(
            "from_day = {from}, to_day = {to}: not numbers of days"
        ));
    }
    if from < 0.0 || to > last_day + 1e-9 {
        return bad(format!(
            "days {from} to {to} are outside the scene (allowed: 0 ..= {last_day}, the scene's day: a statement says what its screen shows)"
        ));
    }
    if from > to {
        return bad(format!("from_day = {from} is after to_day = {to}"));
    }
    if matches!(claim, Claim::Rising | Claim::Falling) && from >= to {
        return bad(format!(
            "is = \"{}\" compares two days: from_day = {from} must be before to_day = {to}",
            claim.name()
        ));
    }
    Ok(())
}

/// A statement's verdict on a series, with the numbers that decided it.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// Whether the statement holds.
    pub holds: bool,
    /// (day, value) of the window's first output time.
    pub first: Option<(f64, f64)>,
    /// (day, value) of the window's last output time.
    pub last: Option<(f64, f64)>,
    /// (day, value) of the worst point: the largest dip against the trend (rising,
    /// falling), the lowest value (above), the highest (below), the farthest out or the
    /// nearest an edge (between).
    pub worst: Option<(f64, f64)>,
    /// What decided it, in words with numbers.
    pub detail: String,
}

impl Statement {
    /// The statement in words: "φ_ECM at the probe (X = L/2) rises from day 10 to day 12".
    pub fn words(&self) -> String {
        let window = if self.from_day == self.to_day {
            format!("on day {}", day(self.from_day))
        } else {
            format!(
                "from day {} to day {}",
                day(self.from_day),
                day(self.to_day)
            )
        };
        let unit = |x: f64| {
            let u = self.what.unit();
            if u.is_empty() {
                num(x)
            } else {
                format!("{} {u}", num(x))
            }
        };
        let claim = match self.claim {
            Claim::Rising => "rises".to_string(),
            Claim::Falling => "falls".to_string(),
            Claim::Above(v) => format!("stays above {}", unit(v)),
            Claim::Below(v) => format!("stays below {}", unit(v)),
            Claim::Between(lo, hi) => format!("stays in [{}, {}]", num(lo), unit(hi)),
        };
        let of = match self.run {
            RunOf::Main => "",
            RunOf::Compare => " in the compared run (B)",
        };
        format!(
            "{} {}{of} {claim} {window}",
            self.what.symbol(),
            self.place.words()
        )
    }

    /// The verdict on `points`, (day, value) at the output times (ascending): those in
    /// [`from_day`, `to_day`] (1e-9 day of slack) are the window.
    pub fn judge(&self, points: &[(f64, f64)]) -> Verdict {
        let eps = 1e-9;
        let window: Vec<(f64, f64)> = points
            .iter()
            .copied()
            .filter(|&(t, _)| t >= self.from_day - eps && t <= self.to_day + eps)
            .collect();
        let (Some(&first), Some(&last)) = (window.first(), window.last()) else {
            return Verdict {
                holds: false,
                first: None,
                last: None,
                worst: None,
                detail: "no output time in the window".into(),
            };
        };
        let mut verdict = Verdict {
            holds: false,
            first: Some(first),
            last: Some(last),
            worst: None,
            detail: String::new(),
        };
        if let Some(&(t, _)) = window.iter().find(|(_, v)| !v.is_finite()) {
            verdict.detail = format!("not defined on day {}", day(t));
            return verdict;
        }
        let ends = format!("{} → {}", num(first.1), num(last.1));
        match self.claim {
            Claim::Rising | Claim::Falling => {
                let rising = self.claim == Claim::Rising;
                // Signed so that the trend is upwards in both cases.
                let sign = if rising { 1.0 } else { -1.0 };
                let change = sign * (last.1 - first.1);
                let allowed = MONOTONE_TOLERANCE * change.max(0.0);
                let (mut best, mut dip, mut at) = (f64::NEG_INFINITY, 0.0, first);
                for &(t, v) in &window {
                    best = best.max(sign * v);
                    if best - sign * v > dip {
                        dip = best - sign * v;
                        at = (t, v);
                    }
                }
                verdict.worst = Some(at);
                let against = if rising {
                    "below its running maximum"
                } else {
                    "above its running minimum"
                };
                verdict.holds = change > 0.0 && dip <= allowed;
                verdict.detail = if change <= 0.0 {
                    format!(
                        "{ends}: it does not {}",
                        if rising { "rise" } else { "fall" }
                    )
                } else if dip > 0.0 {
                    format!(
                        "{ends}; largest step back {} {against} on day {} (allowed {})",
                        num(dip),
                        day(at.0),
                        num(allowed)
                    )
                } else {
                    format!("{ends}; never back {against}")
                };
            }
            Claim::Above(x) => {
                let low = window
                    .iter()
                    .copied()
                    .fold(first, |a, b| if b.1 < a.1 { b } else { a });
                verdict.worst = Some(low);
                verdict.holds = low.1 > x;
                verdict.detail = format!("{ends}; lowest {} on day {}", num(low.1), day(low.0));
            }
            Claim::Below(x) => {
                let high = window
                    .iter()
                    .copied()
                    .fold(first, |a, b| if b.1 > a.1 { b } else { a });
                verdict.worst = Some(high);
                verdict.holds = high.1 < x;
                verdict.detail = format!("{ends}; highest {} on day {}", num(high.1), day(high.0));
            }
            Claim::Between(lo, hi) => {
                let low = window
                    .iter()
                    .copied()
                    .fold(first, |a, b| if b.1 < a.1 { b } else { a });
                let high = window
                    .iter()
                    .copied()
                    .fold(first, |a, b| if b.1 > a.1 { b } else { a });
                // The worse end: the one farther out, or nearer its edge.
                let worst = if lo - low.1 > high.1 - hi { low } else { high };
                verdict.worst = Some(worst);
                verdict.holds = low.1 >= lo && high.1 <= hi;
                verdict.detail = format!(
                    "{ends}; lowest {} on day {}, highest {} on day {}",
                    num(low.1),
                    day(low.0),
                    num(high.1),
                    day(high.0)
                );
            }
        }
        verdict
    }
}

impl fmt::Display for Statement {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.words())
    }
}

/// A day, to the hour: `12`, `12.25`.
fn day(t: f64) -> String {
    let r = (t * 24.0).round() / 24.0;
    let s = format!("{r:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// A value with four significant digits: `0.04823`, `2.175`, `1.2e-7`.
fn num(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.3e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn st(claim: Claim, from: f64, to: f64) -> Statement {
        Statement {
            what: Quantity::PhiEcm,
            place: Place::Probe,
            from_day: from,
            to_day: to,
            claim,
            run: RunOf::Main,
        }
    }

    #[test]
    fn places_parse_and_reduce_over_reference_positions() {
        let x = [0.0, 0.025, 0.05, 0.075, 0.1];
        let v = [4.0, 3.0, 2.0, 1.0, 0.0];
        let value = |s: &str| Place::parse(&toml::Value::String(s.into()), 0.1);
        assert_eq!(value("wall").unwrap().reduce(&x, &v), 4.0);
        assert_eq!(value("fluid").unwrap().reduce(&x, &v), 0.0);
        assert_eq!(value("max").unwrap().reduce(&x, &v), 4.0);
        assert_eq!(value("min").unwrap().reduce(&x, &v), 0.0);
        assert_eq!(value("mean").unwrap().reduce(&x, &v), 2.0);
        assert_eq!(value("probe").unwrap().reduce(&x, &v), 2.0);
        let at = Place::parse(&toml::Value::Float(0.0375), 0.1).unwrap();
        assert!((at.reduce(&x, &v) - 2.5).abs() < 1e-12);
        assert_eq!(
            Place::parse(&toml::Value::Integer(0), 0.1),
            Ok(Place::At(0.0))
        );
        let e = Place::parse(&toml::Value::Float(0.2), 0.1)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("0.2 is not a place (allowed: \"probe\", \"wall\""),
            "{e}"
        );
        assert!(e.ends_with("0 ..= L = 0.1)"), "{e}");
        let e = value("middle").unwrap_err().to_string();
        assert!(e.starts_with("\"middle\" is not a place"), "{e}");
    }

    #[test]
    fn claims_parse_with_their_values() {
        let f = toml::Value::Float;
        assert_eq!(Claim::parse("rising", None), Ok(Claim::Rising));
        assert_eq!(Claim::parse("above", Some(&f(0.5))), Ok(Claim::Above(0.5)));
        let pair = toml::Value::Array(vec![f(1.0), toml::Value::Integer(2)]);
        assert_eq!(
            Claim::parse("between", Some(&pair)),
            Ok(Claim::Between(1.0, 2.0))
        );
        let e = Claim::parse("between", Some(&f(1.0)))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "1.0 is not a value for `is = \"between\"` (expected [lo, hi], two numbers with lo < hi)"
        );
        let e = Claim::parse("rising", Some(&f(1.0)))
            .unwrap_err()
            .to_string();
        assert!(e.contains("takes no `value`"), "{e}");
        let e = Claim::parse("below", None).unwrap_err().to_string();
        assert!(e.contains("needs a `value`"), "{e}");
        let e = Claim::parse("grows", None).unwrap_err().to_string();
        assert_eq!(
            e,
            "`grows` is not a claim (allowed: \"rising\", \"falling\", \"above\", \"below\", \"between\")"
        );
        let e = Quantity::parse("phi").unwrap_err().to_string();
        assert!(
            e.starts_with("`phi` is not a quantity (allowed: \"phi_n\""),
            "{e}"
        );
        for (name, q) in QUANTITIES {
            assert_eq!(Quantity::parse(name), Ok(q));
            assert_eq!(q.name(), name);
        }
    }

    #[test]
    fn windows_stay_in_the_scene_and_change_needs_two_days() {
        assert!(check_window(0.0, 6.0, &Claim::Rising, 6.0).is_ok());
        assert!(check_window(0.0, 0.0, &Claim::Above(1.0), 6.0).is_ok());
        let e = check_window(3.0, 3.0, &Claim::Rising, 6.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("compares two days"), "{e}");
        let e = check_window(0.0, 7.0, &Claim::Falling, 6.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("outside the scene (allowed: 0 ..= 6"), "{e}");
        let e = check_window(4.0, 2.0, &Claim::Below(1.0), 6.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("after to_day"), "{e}");
    }

    #[test]
    fn rising_tolerates_one_percent_of_the_rise_and_no_more() {
        // Rises by 1.0 with a dip of 0.009 after its maximum: holds.
        let pts = [(0.0, 0.0), (1.0, 0.5), (2.0, 0.491), (3.0, 1.0)];
        let v = st(Claim::Rising, 0.0, 3.0).judge(&pts);
        assert!(v.holds, "{v:?}");
        assert_eq!(v.worst, Some((2.0, 0.491)));
        // A dip of 0.02: false, and the line names the day and the numbers.
        let pts = [(0.0, 0.0), (1.0, 0.5), (2.0, 0.48), (3.0, 1.0)];
        let v = st(Claim::Rising, 0.0, 3.0).judge(&pts);
        assert!(!v.holds);
        assert!(
            v.detail.contains("largest step back 0.02") && v.detail.contains("day 2"),
            "{}",
            v.detail
        );
        // Ends lower than it starts: false.
        let v = st(Claim::Rising, 0.0, 1.0).judge(&[(0.0, 1.0), (1.0, 0.5)]);
        assert!(
            !v.holds && v.detail.contains("does not rise"),
            "{}",
            v.detail
        );
        // Falling is the mirror image; points outside the window do not count.
        let pts = [(0.0, 9.0), (1.0, 1.0), (2.0, 0.6), (3.0, 0.2), (4.0, 5.0)];
        assert!(st(Claim::Falling, 1.0, 3.0).judge(&pts).holds);
        assert!(!st(Claim::Falling, 1.0, 4.0).judge(&pts).holds);
    }

    #[test]
    fn bounds_hold_at_every_output_time() {
        let pts = [(0.0, 2.0), (1.0, 1.5), (2.0, 3.0)];
        let v = st(Claim::Above(1.4), 0.0, 2.0).judge(&pts);
        assert!(v.holds && v.worst == Some((1.0, 1.5)));
        assert!(!st(Claim::Above(1.6), 0.0, 2.0).judge(&pts).holds);
        assert!(st(Claim::Below(3.1), 0.0, 2.0).judge(&pts).holds);
        let v = st(Claim::Below(2.5), 0.0, 2.0).judge(&pts);
        assert!(!v.holds && v.worst == Some((2.0, 3.0)));
        assert!(st(Claim::Between(1.5, 3.0), 0.0, 2.0).judge(&pts).holds);
        let v = st(Claim::Between(1.6, 3.0), 0.0, 2.0).judge(&pts);
        assert!(!v.holds && v.worst == Some((1.0, 1.5)), "{v:?}");
        // No point in the window, or one that is not a number: false, with why.
        let v = st(Claim::Above(0.0), 5.0, 6.0).judge(&pts);
        assert!(!v.holds && v.detail == "no output time in the window");
        let v = st(Claim::Above(0.0), 0.0, 1.0).judge(&[(0.0, 1.0), (1.0, f64::NAN)]);
        assert!(!v.holds && v.detail == "not defined on day 1");
    }

    #[test]
    fn statements_read_as_sentences() {
        let s = Statement {
            what: Quantity::PhiN,
            place: Place::Wall,
            from_day: 0.0,
            to_day: 0.0,
            claim: Claim::Above(4e-3),
            run: RunOf::Compare,
        };
        assert_eq!(
            s.words(),
            "φ_n at the wall (X = 0) in the compared run (B) stays above 0.004 on day 0"
        );
        let s = Statement {
            what: Quantity::C,
            claim: Claim::Between(1e-6, 2e-6),
            run: RunOf::Main,
            to_day: 12.5,
            ..s
        };
        assert_eq!(
            s.words(),
            "c at the wall (X = 0) stays in [1.000e-6, 2.000e-6 g/cm³] from day 0 to day 12.5"
        );
    }
}
