//! A run's headline outcomes, computed in memory while it runs ([`OutcomeObserver`]), for
//! the sensitivity study and the visco-elastic comparison: what a bio-scientist asks of a
//! culture (how many cells of each kind at the end, when the construct turns anisotropic,
//! how much of it, for what share of the time, the pressure it bears, how dense it gets)
//! and whether the run completed at all.
//!
//! One list names them: the fields of [`Outcomes`] and the table [`OUTCOMES`] (the columns
//! of `samples.csv`, the rows of `indices.csv`, the charts and `SENSITIVITY.md` all read it)
//! are made from it.

use crate::model::units::Unit;
use crate::sim::{Observer, RunEnd, Snapshot};

/// One outcome: its column name, units and meaning.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutcomeDoc {
    /// Column name in `samples.csv` and `indices.csv`.
    pub name: &'static str,
    /// Units ("–" dimensionless).
    pub units: &'static str,
    /// What it is.
    pub meaning: &'static str,
}

impl OutcomeDoc {
    /// Its column in a table's schema (`datapackage.json`): a number, its unit in plain
    /// text ([`crate::artifacts::schema::unit_text`]).
    pub fn field(&self) -> crate::artifacts::schema::Field {
        use crate::artifacts::schema::{Field, Kind, unit_text};
        let mut chars = self.meaning.chars();
        let first = chars.next().map(|c| c.to_uppercase().to_string());
        let meaning = format!("{}{}.", first.unwrap_or_default(), chars.as_str());
        Field::new(self.name, Kind::Number, unit_text(self.units), &meaning)
    }
}

/// The one list of the outcomes: each field of [`Outcomes`] (its doc comment, its name, the
/// column's units and meaning), in column order. It makes the struct, [`OUTCOMES`] and the
/// conversions to and from the values in column order ([`Outcomes::values`],
/// [`Outcomes::from_values`]): an outcome is added here, once.
macro_rules! outcomes {
    ($($(#[doc = $doc:literal])* $field:ident: $units:expr, $meaning:literal;)*) => {
        /// The outcomes of one run. A stopped run has `completed = 0` and every other
        /// outcome undefined (NaN, an empty CSV field): its "final" values are not the end
        /// of a culture.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Outcomes {
            $($(#[doc = $doc])* pub $field: f64,)*
            /// Simulated time reached, days (not an outcome column).
            pub t_days: f64,
        }

        /// Every outcome, in column order (the order of [`Outcomes::values`]).
        pub const OUTCOMES: [OutcomeDoc; [$(stringify!($field)),*].len()] = [
            $(OutcomeDoc {
                name: stringify!($field),
                units: $units,
                meaning: $meaning,
            },)*
        ];

        impl Outcomes {
            /// The values, in [`OUTCOMES`] order.
            pub fn values(&self) -> [f64; OUTCOMES.len()] {
                [$(self.$field),*]
            }

            /// The outcomes of `values` (in [`OUTCOMES`] order) at `t_days`.
            pub(crate) fn from_values(values: [f64; OUTCOMES.len()], t_days: f64) -> Self {
                let [$($field),*] = values;
                Self { $($field,)* t_days }
            }
        }
    };
}

outcomes! {
    /// Final φ_n at the probe (x = L/2), dimensionless.
    phi_n: "–", "final φ_n at the probe (x = L/2)";
    /// Final φ_v at the probe, dimensionless.
    phi_v: "–", "final φ_v at the probe";
    /// Final φ_q at the probe, dimensionless.
    phi_q: "–", "final φ_q at the probe";
    /// Final φ_ECM at the probe, dimensionless.
    phi_ecm: "–", "final φ_ECM at the probe";
    /// Final O₂ concentration at the probe, g/cm³.
    c: Unit::Oxygen.cgs(), "final O₂ at the probe";
    /// First time any node is anisotropic (ξ = 0), days; `time.end_days` when none ever is.
    anisotropy_onset_days: Unit::Day.cgs(), "first time any node is anisotropic (ξ = 0); time.end_days when none ever is (censored)";
    /// Fraction of (x, t) that is anisotropic, dimensionless (MODEL.md §6.5).
    anisotropic_fraction: "–", "fraction of (x, t) that is anisotropic: the anisotropic time share over the run, averaged over the nodes (MODEL.md §6.5)";
    /// Anisotropic time share at the probe over the run, dimensionless (MODEL.md §6.5).
    aniso_share: "–", "anisotropic time share at the probe over the run: the time-weighted mean of 1 − ξ (MODEL.md §6.5)";
    /// Largest |p| anywhere at any time, dyne/cm².
    peak_pressure: Unit::DynePerSquareCentimetre.cgs(), "largest |p| anywhere at any time";
    /// Smallest fluid fraction φ_fl anywhere at any time, dimensionless.
    min_phi_fl: "–", "smallest fluid fraction φ_fl anywhere at any time";
    /// 1 when the run reached `time.end_days`, 0 when it stopped (or could not start).
    completed: "–", "1 when the run reached time.end_days, 0 when the solver stopped (or the parameters were invalid)";
}

impl Outcomes {
    /// The outcomes of a run that could not be carried out (invalid parameters): not
    /// completed, nothing else defined.
    pub fn not_run() -> Self {
        Self {
            completed: 0.0,
            ..Self::from_values([f64::NAN; OUTCOMES.len()], 0.0)
        }
    }

    /// True when the run completed.
    pub fn completed(&self) -> bool {
        self.completed == 1.0
    }

    /// The value of the outcome called `name`.
    pub fn get(&self, name: &str) -> Option<f64> {
        OUTCOMES
            .iter()
            .position(|o| o.name == name)
            .map(|i| self.values()[i])
    }
}

/// Watches every step of a run and keeps only running extremes and counts: memory does
/// not grow with the run. Its [`OutcomeObserver::outcomes`] are final once the run ends.
#[derive(Debug, Clone)]
pub struct OutcomeObserver {
    end_days: f64,
    last_probe: Option<([f64; 4], f64)>,
    /// The probe's cumulative anisotropic time at the last step, days.
    probe_aniso_days: f64,
    /// The start of the current whole day (time, cumulative anisotropic time at the probe).
    day_start: (f64, f64),
    /// Whether the last whole day's probe share was above ½, once there is one.
    last_day_above_half: Option<bool>,
    half_crossings: u64,
    onset: Option<f64>,
    /// The cumulative anisotropic time of every node at the last step, days (its node
    /// mean is an outcome: kept, not summed at every step).
    aniso_days: Vec<f64>,
    peak_p: f64,
    min_phi_fl: f64,
    t_days: f64,
    completed: Option<bool>,
    /// Local maxima of φ_n at the probe over time (a three-point test on the steps).
    probe_phi_n: [f64; 2],
    probe_phi_n_peaks: u64,
    probe_phi_n_largest_peak: Option<f64>,
}

impl OutcomeObserver {
    /// An observer for a run that ends at `end_days`.
    pub fn new(end_days: f64) -> Self {
        Self {
            end_days,
            last_probe: None,
            probe_aniso_days: 0.0,
            day_start: (0.0, 0.0),
            last_day_above_half: None,
            half_crossings: 0,
            onset: None,
            aniso_days: Vec::new(),
            peak_p: 0.0,
            min_phi_fl: f64::INFINITY,
            t_days: 0.0,
            completed: None,
            probe_phi_n: [f64::NAN; 2],
            probe_phi_n_peaks: 0,
            probe_phi_n_largest_peak: None,
        }
    }

    /// The outcomes so far (final after [`Observer::finish`]).
    pub fn outcomes(&self) -> Outcomes {
        let Some((phi, c)) = self.last_probe.filter(|_| self.completed == Some(true)) else {
            let mut o = Outcomes::not_run();
            o.t_days = self.t_days;
            return o;
        };
        let share = |days: f64| {
            if self.t_days > 0.0 {
                (days / self.t_days).clamp(0.0, 1.0)
            } else {
                f64::NAN
            }
        };
        Outcomes {
            phi_n: phi[0],
            phi_v: phi[1],
            phi_q: phi[2],
            phi_ecm: phi[3],
            c,
            anisotropy_onset_days: self.onset.unwrap_or(self.end_days),
            anisotropic_fraction: share(
                self.aniso_days.iter().sum::<f64>() / self.aniso_days.len().max(1) as f64,
            ),
            aniso_share: share(self.probe_aniso_days),
            peak_pressure: self.peak_p,
            min_phi_fl: self.min_phi_fl,
            completed: 1.0,
            t_days: self.t_days,
        }
    }

    /// Switching episodes at the probe: how often its anisotropic share of a whole day
    /// crossed ½ from one day to the next (MODEL.md §6.5: a per-step switch count would
    /// measure the time step in a sliding region). Days end at the first step at or after
    /// each whole day.
    pub fn probe_switching_episodes(&self) -> u64 {
        self.half_crossings
    }

    /// How many local maxima φ_n at the probe had over time (its peaks).
    pub(crate) fn probe_phi_n_peaks(&self) -> u64 {
        self.probe_phi_n_peaks
    }

    /// The highest of those peaks (`None` without a peak).
    pub(crate) fn probe_phi_n_largest_peak(&self) -> Option<f64> {
        self.probe_phi_n_largest_peak
    }
}

/// `values` folded by `keep` (a maximum or minimum that skips NaN, as `f64::max` does)
/// from `start`, in four independent lanes so that the loop vectorises: an extreme does
/// not depend on the order, so the result is that of one sequential fold.
fn extreme(values: &[f64], start: f64, keep: impl Fn(f64, f64) -> f64) -> f64 {
    let mut lanes = [start; 4];
    let (chunks, rest) = values.as_chunks::<4>();
    for c in chunks {
        for l in 0..4 {
            lanes[l] = keep(lanes[l], c[l]);
        }
    }
    for &v in rest {
        lanes[0] = keep(lanes[0], v);
    }
    lanes.into_iter().fold(start, &keep)
}

/// Every step: the probe's last values and anisotropic time, ξ's onset, the anisotropic
/// share of (x, t), the probe's daily shares,
/// the extremes of |p| and φ_fl.
impl Observer for OutcomeObserver {
    fn observe(&mut self, s: &Snapshot) -> std::io::Result<()> {
        self.t_days = s.t_days;
        self.last_probe = Some((s.probe.phi, s.probe.c));
        self.probe_aniso_days = s.probe.anisotropic_days;
        let (t0, a0) = self.day_start;
        if s.t_days >= t0 + 1.0 - 1e-9 {
            let share = crate::sim::aniso_share(t0, a0, s.t_days, s.probe.anisotropic_days, 0.0);
            let above = share > 0.5;
            if self.last_day_above_half.is_some_and(|was| was != above) {
                self.half_crossings += 1;
            }
            self.last_day_above_half = Some(above);
            self.day_start = (s.t_days, s.probe.anisotropic_days);
        }
        if self.onset.is_none() && s.xi.contains(&0) {
            self.onset = Some(s.t_days);
        }
        self.aniso_days.clone_from(&s.anisotropic_days);
        self.peak_p = extreme(
            &s.p,
            self.peak_p,
            |m, v| if v.abs() > m { v.abs() } else { m },
        );
        self.min_phi_fl = extreme(&s.phi_fl, self.min_phi_fl, |m, v| if v < m { v } else { m });
        let phi_n = s.probe.phi[0];
        let [before, mid] = self.probe_phi_n;
        if mid > before && mid > phi_n {
            self.probe_phi_n_peaks += 1;
            self.probe_phi_n_largest_peak =
                Some(self.probe_phi_n_largest_peak.map_or(mid, |p| p.max(mid)));
        }
        self.probe_phi_n = [mid, phi_n];
        Ok(())
    }

    fn finish(&mut self, end: &RunEnd) -> std::io::Result<()> {
        self.completed = Some(end.completed());
        Ok(())
    }
}

/// The quantities at the probe that have a value at a time, each given on the chosen
/// days of `--outcome-days` as a column `NAME@DAY` ([`OutcomeDays`], [`AtDays`]): the
/// fractions, c, p, u, r and the anisotropic share. The other outcomes (the onset,
/// the extremes, `completed`) belong to the whole run and keep one column.
pub const TIMED: [OutcomeDoc; 9] = [
    OutcomeDoc {
        name: "phi_n",
        units: "–",
        meaning: "φ_n at the probe",
    },
    OutcomeDoc {
        name: "phi_v",
        units: "–",
        meaning: "φ_v at the probe",
    },
    OutcomeDoc {
        name: "phi_q",
        units: "–",
        meaning: "φ_q at the probe",
    },
    OutcomeDoc {
        name: "phi_ecm",
        units: "–",
        meaning: "φ_ECM at the probe",
    },
    OutcomeDoc {
        name: "c",
        units: Unit::Oxygen.cgs(),
        meaning: "O₂ at the probe",
    },
    OutcomeDoc {
        name: "p",
        units: Unit::DynePerSquareCentimetre.cgs(),
        meaning: "pressure p at the probe",
    },
    OutcomeDoc {
        name: "u",
        units: Unit::Centimetre.cgs(),
        meaning: "displacement u at the probe",
    },
    OutcomeDoc {
        name: "r",
        units: "–",
        meaning: "isotropy indicator r at the probe",
    },
    OutcomeDoc {
        name: "aniso_share",
        units: "–",
        meaning: "anisotropic time share at the probe since t = 0",
    },
];

/// The chosen days of `--outcome-days`, ascending, each with its text as given (the
/// `DAY` of a column `NAME@DAY`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OutcomeDays {
    days: Vec<(f64, String)>,
}

impl OutcomeDays {
    /// Parses `5,10,20`: finite days ≥ 0, sorted, a day given twice (`10,10.0`) refused.
    pub fn parse(raw: &str) -> Result<Self, String> {
        let mut days: Vec<(f64, String)> = Vec::new();
        for text in raw.split(',').map(str::trim) {
            let day = text
                .parse::<f64>()
                .ok()
                .filter(|d| d.is_finite() && *d >= 0.0)
                .ok_or_else(|| {
                    format!(
                        "--outcome-days {raw}: `{text}` is not a day (a finite number of days ≥ 0, e.g. 5,10,20)"
                    )
                })?;
            if let Some((_, first)) = days.iter().find(|(d, _)| *d == day) {
                return Err(format!(
                    "--outcome-days {raw}: day {text} is given twice (as {first} and {text})"
                ));
            }
            days.push((day, text.to_string()));
        }
        days.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(Self { days })
    }

    /// The days as saved in a plan (their texts, ascending).
    pub fn texts(&self) -> Vec<String> {
        self.days.iter().map(|(_, t)| t.clone()).collect()
    }

    /// The days, ascending.
    pub fn days(&self) -> Vec<f64> {
        self.days.iter().map(|(d, _)| *d).collect()
    }

    /// No day chosen.
    pub fn is_empty(&self) -> bool {
        self.days.is_empty()
    }

    /// Refuses a day past `end_days` (a run has no value there), naming the day and the end.
    pub fn check_end(&self, end_days: f64) -> Result<(), String> {
        match self.days.iter().find(|(d, _)| *d > end_days) {
            Some((_, text)) => Err(format!(
                "--outcome-days: day {text} is past time.end_days = {end_days}: a run has no value there"
            )),
            None => Ok(()),
        }
    }

    /// The per-day columns of `outcomes` (names of [`TIMED`]): `NAME@DAY`, day by day,
    /// each day's in the order of `outcomes`.
    pub fn columns(&self, outcomes: &[&str]) -> Vec<String> {
        self.days
            .iter()
            .flat_map(|(_, day)| outcomes.iter().map(move |name| format!("{name}@{day}")))
            .collect()
    }

    /// The declared fields of [`OutcomeDays::columns`] of `outcomes`: a number, its unit,
    /// its meaning on the day ("φ_n at the probe on day 10").
    pub fn fields(&self, outcomes: &[&str]) -> Vec<crate::artifacts::schema::Field> {
        use crate::artifacts::schema::{Field, Kind, unit_text};
        self.days
            .iter()
            .flat_map(|(_, day)| {
                outcomes.iter().filter_map(move |name| {
                    let doc = TIMED.iter().find(|d| d.name == *name)?;
                    let meaning = format!(
                        "{} on day {day}; empty when the run did not reach the day.",
                        doc.meaning
                    );
                    Some(Field::new(
                        &format!("{name}@{day}"),
                        Kind::Number,
                        unit_text(doc.units),
                        &meaning,
                    ))
                })
            })
            .collect()
    }
}

/// The [`TIMED`] quantities at the probe on chosen days, from the steps of a run: each
/// linear between the two steps around the day, the share from the cumulative anisotropic
/// time so interpolated. A day the run did not reach (it ended, or stopped, before) has
/// none (NaN): nothing is extrapolated.
#[derive(Debug, Clone)]
pub struct AtDays {
    days: Vec<f64>,
    /// Per day: the [`TIMED`] values, the share's slot holding the anisotropic days.
    values: Vec<Option<[f64; TIMED.len()]>>,
    last: Option<(f64, [f64; TIMED.len()])>,
}

/// A day within this of a step's time is at the step, days.
const AT_STEP: f64 = 1e-9;

impl AtDays {
    /// Nothing seen yet, for `days` (ascending).
    pub fn new(days: &[f64]) -> Self {
        Self {
            days: days.to_vec(),
            values: vec![None; days.len()],
            last: None,
        }
    }

    /// One step: the time and the [`TIMED`] values (the share's slot: the probe's
    /// anisotropic days since t = 0).
    pub fn push(&mut self, t: f64, v: [f64; TIMED.len()]) {
        for (day, slot) in self.days.iter().zip(&mut self.values) {
            if slot.is_some() {
                continue;
            }
            if (t - day).abs() <= AT_STEP {
                *slot = Some(v);
            } else if let Some((t0, v0)) = self.last
                && t0 < *day
                && *day < t
            {
                let w = (day - t0) / (t - t0);
                *slot = Some(std::array::from_fn(|k| v0[k] + w * (v[k] - v0[k])));
            }
        }
        self.last = Some((t, v));
    }

    /// The values, day by day, each day's in [`TIMED`] order (NaN: the day was not reached).
    pub fn values(&self) -> Vec<f64> {
        self.days
            .iter()
            .zip(&self.values)
            .flat_map(|(day, v)| {
                let mut v = v.unwrap_or([f64::NAN; TIMED.len()]);
                let share = TIMED.len() - 1;
                v[share] = if *day > 0.0 {
                    (v[share] / day).clamp(0.0, 1.0)
                } else {
                    f64::NAN
                };
                v
            })
            .collect()
    }
}

impl Observer for AtDays {
    fn observe(&mut self, s: &Snapshot) -> std::io::Result<()> {
        let p = &s.probe;
        self.push(
            s.t_days,
            [
                p.phi[0],
                p.phi[1],
                p.phi[2],
                p.phi[3],
                p.c,
                p.p,
                p.u,
                p.r,
                p.anisotropic_days,
            ],
        );
        Ok(())
    }

    fn finish(&mut self, _end: &RunEnd) -> std::io::Result<()> {
        Ok(())
    }
}

/// Runs `params` to its end (or the solver's stop) with only an [`OutcomeObserver`]
/// watching: the cheapest complete run. Invalid parameters give [`Outcomes::not_run`]
/// and the reason.
pub fn run(params: crate::Params) -> (OutcomeObserver, Option<String>) {
    run_with(params, &mut AtDays::new(&[]))
}

/// [`run`] with `at` watching too (the per-day values of `--outcome-days`).
pub fn run_with(params: crate::Params, at: &mut AtDays) -> (OutcomeObserver, Option<String>) {
    let mut obs = OutcomeObserver::new(params.time.end_days);
    let mut sim = match crate::Simulation::new(params) {
        Ok(sim) => sim,
        Err(e) => return (obs, Some(e.to_string())),
    };
    match crate::sim::observe::run(&mut sim, &mut [&mut obs, at]) {
        Ok(end) => {
            let why = end.stop.map(|e| e.to_string());
            (obs, why)
        }
        // The observer never fails.
        Err(e) => (obs, Some(e.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Params;

    #[test]
    fn the_columns_are_the_fields_in_order() {
        let o = Outcomes::from_values(std::array::from_fn(|k| k as f64), 3.0);
        assert_eq!(o.values(), std::array::from_fn(|k| k as f64));
        assert_eq!(
            (o.phi_n, o.aniso_share, o.completed, o.t_days),
            (0.0, 7.0, 10.0, 3.0)
        );
        for (k, doc) in OUTCOMES.iter().enumerate() {
            assert_eq!(o.get(doc.name), Some(k as f64), "{}", doc.name);
        }
    }

    #[test]
    fn outcomes_agree_with_the_recorded_series() {
        let mut p = crate::presets::load("static-ic2-kg1-csat").unwrap().params;
        p.time.end_days = 16.0;
        let (obs, why) = run(p.clone());
        assert!(why.is_none());
        let o = obs.outcomes();
        let full = crate::study::runner::execute("x", p.clone(), &Default::default()).unwrap();
        let s = &full.series;
        let last = *s.phi.last().unwrap();
        assert_eq!([o.phi_n, o.phi_v, o.phi_q, o.phi_ecm], last);
        assert_eq!(o.get("c"), s.c.last().copied());
        assert_eq!(o.get("peak_pressure"), Some(full.peak_pressure()));
        let probe_share = o.get("aniso_share").unwrap();
        assert_eq!(probe_share, s.probe_aniso_share());
        assert!(
            probe_share > 0.0 && probe_share < 1.0,
            "this preset's probe is anisotropic part of the time within 16 days: {probe_share}"
        );
        // The share of (x, t): the in-force switches of every step, weighted by its length.
        // With lagged timing the switch over a step is the ξ written at its start.
        let mut sim = crate::Simulation::new(p).unwrap();
        let (mut aniso_node_days, mut before) = (0.0, sim.snapshot());
        sim.run_to_end_with(|sim| {
            let now = sim.snapshot();
            let dt = now.t_days - before.t_days;
            let held = if before.step == 0 {
                &now.xi
            } else {
                &before.xi
            };
            aniso_node_days += dt * held.iter().filter(|&&x| x == 0).count() as f64;
            before = now;
        })
        .unwrap();
        let share = aniso_node_days / (s.nodes as f64 * 16.0);
        let fraction = o.get("anisotropic_fraction").unwrap();
        assert!((fraction - share).abs() < 1e-12, "{fraction} vs {share}");
        assert_eq!(
            o.get("anisotropy_onset_days"),
            Some(s.anisotropy_onset().unwrap_or(16.0))
        );
        assert!(o.completed());
        let peaks = s
            .phi
            .windows(3)
            .filter(|w| w[1][0] > w[0][0] && w[1][0] > w[2][0])
            .count() as u64;
        assert_eq!(obs.probe_phi_n_peaks(), peaks);
        let highest = s
            .phi
            .windows(3)
            .filter(|w| w[1][0] > w[0][0] && w[1][0] > w[2][0])
            .map(|w| w[1][0])
            .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
        assert_eq!(obs.probe_phi_n_largest_peak(), highest);
    }

    #[test]
    fn outcome_days_are_sorted_checked_and_named_as_given() {
        let d = OutcomeDays::parse("10, 2.5,0").unwrap();
        assert_eq!(d.texts(), ["0", "2.5", "10"]);
        assert_eq!(
            d.columns(&["phi_n", "c"])[..3],
            ["phi_n@0", "c@0", "phi_n@2.5"]
        );
        for bad in ["", "x", "-1", "inf", "NaN", "5,,6"] {
            assert!(OutcomeDays::parse(bad).is_err(), "{bad}");
        }
        let e = OutcomeDays::parse("10,10.0").unwrap_err();
        assert!(e.contains("twice"), "{e}");
        let e = d.check_end(5.0).unwrap_err();
        assert!(
            e.contains("day 10") && e.contains("time.end_days = 5"),
            "{e}"
        );
        assert!(d.check_end(10.0).is_ok());
    }

    #[test]
    fn a_day_is_linear_between_its_steps_and_none_past_the_last() {
        let mut a = AtDays::new(&[0.0, 0.25, 1.0, 3.0]);
        a.push(0.0, [0.0; TIMED.len()]);
        a.push(0.5, [1.0; TIMED.len()]);
        a.push(1.0, [3.0; TIMED.len()]);
        let v = a.values();
        let n = TIMED.len();
        assert_eq!(v.len(), 4 * n);
        assert_eq!(v[0], 0.0);
        assert!(v[n - 1].is_nan(), "no share over no time");
        assert_eq!(v[n], 0.5);
        // The share on day 0.25: 0.5 anisotropic days interpolated over 0.25 days, at most 1.
        assert_eq!(v[2 * n - 1], 1.0);
        assert_eq!(v[2 * n], 3.0);
        assert!(v[3 * n..].iter().all(|x| x.is_nan()), "never extrapolated");
    }

    #[test]
    fn a_stopped_or_invalid_run_defines_only_completed() {
        let mut p = Params::default();
        p.time.dt_hours = -1.0;
        let (obs, why) = run(p);
        assert!(why.unwrap().contains("time.dt_hours"));
        let o = obs.outcomes();
        assert_eq!(o.completed, 0.0);
        let values = o.values();
        assert!(values[..values.len() - 1].iter().all(|v| v.is_nan()));
        // The perfused IC1 runs stop in small strain (MODEL.md §8).
        let mut p = crate::presets::load("perfused-ic1-kg2-csat")
            .unwrap()
            .params;
        p.mechanics.kinematics = crate::model::params::Kinematics::Small;
        p.time.end_days = 2.0;
        let (obs, why) = run(p);
        assert!(why.is_some());
        assert!(!obs.outcomes().completed());
        assert!(obs.outcomes().t_days < 2.0);
    }
}
