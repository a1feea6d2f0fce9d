//! A run's headline outcomes, computed in memory while it runs ([`OutcomeObserver`]), for
//! the sensitivity study and the visco-elastic comparison: what a bio-scientist asks of a
//! culture (how many cells of each kind at the end, when the construct turns anisotropic,
//! how much of it, for what share of the time, the pressure it bears, how dense it gets)
//! and whether the run completed at all.
//!
//! One table, [`OUTCOMES`], names them: the columns of `samples.csv`, the rows of
//! `indices.csv`, the charts and `SENSITIVITY.md` all read it.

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

/// Every outcome, in column order (the order of [`Outcomes::values`]).
pub const OUTCOMES: [OutcomeDoc; 11] = [
    OutcomeDoc {
        name: "phi_n",
        units: "–",
        meaning: "final φ_n at the probe (x = L/2)",
    },
    OutcomeDoc {
        name: "phi_v",
        units: "–",
        meaning: "final φ_v at the probe",
    },
    OutcomeDoc {
        name: "phi_q",
        units: "–",
        meaning: "final φ_q at the probe",
    },
    OutcomeDoc {
        name: "phi_ecm",
        units: "–",
        meaning: "final φ_ECM at the probe",
    },
    OutcomeDoc {
        name: "c",
        units: Unit::Oxygen.cgs(),
        meaning: "final O₂ at the probe",
    },
    OutcomeDoc {
        name: "anisotropy_onset_days",
        units: Unit::Day.cgs(),
        meaning: "first time any node is anisotropic (ξ = 0); time.end_days when none ever is (censored)",
    },
    OutcomeDoc {
        name: "anisotropic_fraction",
        units: "–",
        meaning: "fraction of (x, t) that is anisotropic: the anisotropic time share over the run, averaged over the nodes (MODEL.md §6.5)",
    },
    OutcomeDoc {
        name: "aniso_share",
        units: "–",
        meaning: "anisotropic time share at the probe over the run: the time-weighted mean of 1 − ξ (MODEL.md §6.5)",
    },
    OutcomeDoc {
        name: "peak_pressure",
        units: Unit::DynePerSquareCentimetre.cgs(),
        meaning: "largest |p| anywhere at any time",
    },
    OutcomeDoc {
        name: "min_phi_fl",
        units: "–",
        meaning: "smallest fluid fraction φ_fl anywhere at any time",
    },
    OutcomeDoc {
        name: "completed",
        units: "–",
        meaning: "1 when the run reached time.end_days, 0 when the solver stopped (or the parameters were invalid)",
    },
];

/// Index of `aniso_share` in [`OUTCOMES`].
pub const ANISO_SHARE: usize = 7;
/// Index of `completed` in [`OUTCOMES`].
pub const COMPLETED: usize = OUTCOMES.len() - 1;

/// The outcomes of one run. A stopped run has `completed = 0` and every other outcome
/// undefined (NaN, an empty CSV field): its "final" values are not the end of a culture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcomes {
    /// The values, in [`OUTCOMES`] order.
    pub values: [f64; OUTCOMES.len()],
    /// Simulated time reached, days.
    pub t_days: f64,
}

impl Outcomes {
    /// The outcomes of a run that could not be carried out (invalid parameters): not
    /// completed, nothing else defined.
    pub fn not_run() -> Self {
        let mut values = [f64::NAN; OUTCOMES.len()];
        values[COMPLETED] = 0.0;
        Self {
            values,
            t_days: 0.0,
        }
    }

    /// True when the run completed.
    pub fn completed(&self) -> bool {
        self.values[COMPLETED] == 1.0
    }

    /// The value of the outcome called `name`.
    pub fn get(&self, name: &str) -> Option<f64> {
        OUTCOMES
            .iter()
            .position(|o| o.name == name)
            .map(|i| self.values[i])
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
            values: [
                phi[0],
                phi[1],
                phi[2],
                phi[3],
                c,
                self.onset.unwrap_or(self.end_days),
                share(self.aniso_days.iter().sum::<f64>() / self.aniso_days.len().max(1) as f64),
                share(self.probe_aniso_days),
                self.peak_p,
                self.min_phi_fl,
                1.0,
            ],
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
    pub fn probe_phi_n_peaks(&self) -> u64 {
        self.probe_phi_n_peaks
    }

    /// The highest of those peaks (`None` without a peak).
    pub fn probe_phi_n_largest_peak(&self) -> Option<f64> {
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

/// Runs `params` to its end (or the solver's stop) with only an [`OutcomeObserver`]
/// watching: the cheapest complete run. Invalid parameters give [`Outcomes::not_run`]
/// and the reason.
pub fn run(params: crate::Params) -> (OutcomeObserver, Option<String>) {
    let mut obs = OutcomeObserver::new(params.time.end_days);
    let mut sim = match crate::Simulation::new(params) {
        Ok(sim) => sim,
        Err(e) => return (obs, Some(e.to_string())),
    };
    match crate::sim::observe::run(&mut sim, &mut [&mut obs]) {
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
    fn named_indices_name_their_outcomes() {
        assert_eq!(OUTCOMES[ANISO_SHARE].name, "aniso_share");
        assert_eq!(OUTCOMES[COMPLETED].name, "completed");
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
        for k in 0..4 {
            assert_eq!(o.values[k], last[k]);
        }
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
    fn a_stopped_or_invalid_run_defines_only_completed() {
        let mut p = Params::default();
        p.time.dt_hours = -1.0;
        let (obs, why) = run(p);
        assert!(why.unwrap().contains("time.dt_hours"));
        let o = obs.outcomes();
        assert_eq!(o.values[COMPLETED], 0.0);
        assert!(o.values[..COMPLETED].iter().all(|v| v.is_nan()));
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
