//! A run's headline outcomes, computed in memory while it runs ([`OutcomeObserver`]), for
//! the sensitivity study and the visco-elastic comparison: what a bio-scientist asks of a
//! culture (how many cells of each kind at the end, when the construct turns anisotropic,
//! how much of it, how often the switch flips, the pressure it bears, how dense it gets)
//! and whether the run completed at all.
//!
//! One table, [`OUTCOMES`], names them: the columns of `samples.csv`, the rows of
//! `indices.csv`, the charts and `SENSITIVITY.md` all read it.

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
        units: "g/cm³",
        meaning: "final O₂ at the probe",
    },
    OutcomeDoc {
        name: "anisotropy_onset_days",
        units: "days",
        meaning: "first time any node is anisotropic (ξ = 0); time.end_days when none ever is (censored)",
    },
    OutcomeDoc {
        name: "anisotropic_fraction",
        units: "–",
        meaning: "fraction of (x, t) that is anisotropic: the mean over the steps of the share of nodes with ξ = 0",
    },
    OutcomeDoc {
        name: "xi_switches",
        units: "–",
        meaning: "number of times ξ at the probe changes from one step to the next",
    },
    OutcomeDoc {
        name: "peak_pressure",
        units: "dyne/cm²",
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

/// Index of `xi_switches` in [`OUTCOMES`].
pub const XI_SWITCHES: usize = 7;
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
    last_probe_xi: Option<u8>,
    onset: Option<f64>,
    aniso_share_sum: f64,
    observed_steps: u64,
    switches: u64,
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
            last_probe_xi: None,
            onset: None,
            aniso_share_sum: 0.0,
            observed_steps: 0,
            switches: 0,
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
        let steps = self.observed_steps.max(1) as f64;
        Outcomes {
            values: [
                phi[0],
                phi[1],
                phi[2],
                phi[3],
                c,
                self.onset.unwrap_or(self.end_days),
                self.aniso_share_sum / steps,
                self.switches as f64,
                self.peak_p,
                self.min_phi_fl,
                1.0,
            ],
            t_days: self.t_days,
        }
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

/// Every step: the probe's last values, ξ's switches and onset, the anisotropic share,
/// the extremes of |p| and φ_fl.
impl Observer for OutcomeObserver {
    fn observe(&mut self, s: &Snapshot) -> std::io::Result<()> {
        self.t_days = s.t_days;
        self.last_probe = Some((s.probe.phi, s.probe.c));
        if let Some(prev) = self.last_probe_xi
            && prev != s.probe.xi
        {
            self.switches += 1;
        }
        self.last_probe_xi = Some(s.probe.xi);
        let aniso = s.xi.iter().filter(|&&v| v == 0).count();
        if aniso > 0 && self.onset.is_none() {
            self.onset = Some(s.t_days);
        }
        if s.step > 0 {
            self.aniso_share_sum += aniso as f64 / s.xi.len().max(1) as f64;
            self.observed_steps += 1;
        }
        self.peak_p = s.p.iter().fold(self.peak_p, |m, v| m.max(v.abs()));
        self.min_phi_fl = s.phi_fl.iter().fold(self.min_phi_fl, |m, &v| m.min(v));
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
        assert_eq!(OUTCOMES[XI_SWITCHES].name, "xi_switches");
        assert_eq!(OUTCOMES[COMPLETED].name, "completed");
    }

    #[test]
    fn outcomes_agree_with_the_recorded_series() {
        let mut p = crate::presets::load("static-ic2-kg1-csat").unwrap().params;
        p.time.end_days = 16.0;
        let (obs, why) = run(p.clone());
        assert!(why.is_none());
        let o = obs.outcomes();
        let full = crate::study::runner::execute("x", p, &Default::default()).unwrap();
        let s = &full.series;
        let last = *s.phi.last().unwrap();
        for k in 0..4 {
            assert_eq!(o.values[k], last[k]);
        }
        assert_eq!(o.get("c"), s.c.last().copied());
        assert_eq!(o.get("peak_pressure"), Some(full.peak_pressure()));
        let switches = s.xi.windows(2).filter(|w| w[0] != w[1]).count() as f64;
        assert_eq!(o.get("xi_switches"), Some(switches));
        assert!(
            switches > 0.0,
            "this preset's probe switches within 16 days"
        );
        let share: f64 = s.aniso_nodes[1..]
            .iter()
            .map(|&a| a as f64 / s.nodes as f64)
            .sum::<f64>()
            / (s.t.len() - 1) as f64;
        assert!((o.get("anisotropic_fraction").unwrap() - share).abs() < 1e-12);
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
        p.time.end_days = 2.0;
        let (obs, why) = run(p);
        assert!(why.is_some());
        assert!(!obs.outcomes().completed());
        assert!(obs.outcomes().t_days < 2.0);
    }
}
