//! The recorded history of one run, as the claims and the report need it: the probe
//! and a few domain-wide numbers at every step, plus full ξ, p and c profiles on a
//! coarser time grid (for kymographs). Plain data: built from snapshots, or by hand
//! in tests.

use crate::sim::{Observer, OutsideModel, RunEnd, Snapshot, SolverError};
use crate::study::output::FieldGrid;

/// Where and why a run stopped early.
#[derive(Debug, Clone, PartialEq)]
pub struct Stop {
    /// Last accepted time, days.
    pub t_days: f64,
    /// Where, cm.
    pub x_cm: f64,
    /// Node index.
    pub node: usize,
    /// Why (the solver's message).
    pub cause: String,
}

impl From<&SolverError> for Stop {
    fn from(e: &SolverError) -> Self {
        Self {
            t_days: e.t_days,
            x_cm: e.x_cm,
            node: e.node,
            cause: e.cause.to_string(),
        }
    }
}

/// Full profiles of ξ, p, c and φ_n at the times of the coarse grid, on the nodes of the
/// mesh (`x`: their positions at t = 0, the material coordinates).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Frames {
    /// Times of the frames, days.
    pub t: Vec<f64>,
    /// Node positions at t = 0, cm.
    pub x: Vec<f64>,
    /// ξ per frame and node.
    pub xi: Vec<Vec<u8>>,
    /// p per frame and node, dyne/cm².
    pub p: Vec<Vec<f64>>,
    /// c per frame and node, g/cm³.
    pub c: Vec<Vec<f64>>,
    /// φ_n per frame and node.
    pub phi_n: Vec<Vec<f64>>,
}

/// One run's history.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Preset name.
    pub name: String,
    /// `time.end_days` the run aimed for.
    pub end_days: f64,
    /// c_ext of the run (for O₂ relative to the supply).
    pub c_ext: f64,
    /// Number of nodes.
    pub nodes: usize,
    /// Time of each row, days (row 0 is t = 0).
    pub t: Vec<f64>,
    /// Probe (φ_n, φ_v, φ_q, φ_ECM).
    pub phi: Vec<[f64; 4]>,
    /// Probe O₂.
    pub c: Vec<f64>,
    /// Probe pressure.
    pub p: Vec<f64>,
    /// Probe ξ (1 isotropic).
    pub xi: Vec<u8>,
    /// Nodes with ξ = 0 (anisotropic).
    pub aniso_nodes: Vec<usize>,
    /// Time the probe has spent anisotropic since t = 0, days (differences over a window
    /// give its anisotropic time share, MODEL.md §6.5).
    pub probe_aniso_days: Vec<f64>,
    /// Pressure at x = L.
    pub p_l: Vec<f64>,
    /// max |p| over the domain.
    pub p_peak: Vec<f64>,
    /// min and max of c over the domain.
    pub c_min: Vec<f64>,
    /// See [`Self::c_min`].
    pub c_max: Vec<f64>,
    /// Largest |∂u/∂x| over the domain, and where (cm).
    pub strain_max: Vec<f64>,
    /// See [`Self::strain_max`].
    pub strain_x: Vec<f64>,
    /// The O₂ flux J(0) at the wall, g/(cm² s), positive towards +x (0 at t = 0).
    pub j0: Vec<f64>,
    /// The O₂ flux J(L) at the supply, g/(cm² s), positive towards +x (0 at t = 0).
    pub jl: Vec<f64>,
    /// Profiles on `frame_grid`.
    pub frames: Frames,
    /// The steps at which `frames` are kept.
    pub frame_grid: FieldGrid,
    /// Set when the solver stopped before `end_days`.
    pub stop: Option<Stop>,
    /// Set once a small-strain run left its model (MODEL.md §8).
    pub outside_model: Option<OutsideModel>,
    /// Keep only the latest row and no frames ([`Series::bounded`]): memory independent
    /// of the run's length, for runs whose history nobody reads.
    pub bounded: bool,
    /// First time the probe was anisotropic, and the largest |p| so far, kept as they go.
    probe_onset: Option<f64>,
    peak_abs_pressure: f64,
}

/// A series records every step it is shown, and the solver's stop at the end.
impl Observer for Series {
    fn observe(&mut self, s: &Snapshot) -> std::io::Result<()> {
        self.record(s);
        Ok(())
    }

    fn finish(&mut self, end: &RunEnd) -> std::io::Result<()> {
        self.stop = end.stop.as_ref().map(Stop::from);
        Ok(())
    }
}

impl Series {
    /// An empty history for a run of `name` to `end_days`, framing on `frame_grid`.
    pub fn new(name: &str, end_days: f64, c_ext: f64, frame_grid: FieldGrid) -> Self {
        Self {
            name: name.to_string(),
            end_days,
            c_ext,
            frame_grid,
            ..Self::default()
        }
    }

    /// The same history with bounded memory: only the latest row is kept (and t = 0's
    /// frame, none after it); the probe's anisotropy onset, the peak pressure, the stop
    /// and the validity verdict are still tracked over the whole run.
    pub fn bounded(self) -> Self {
        Self {
            bounded: true,
            ..self
        }
    }

    /// Appends one snapshot (replaces the latest row when [`Self::bounded`]).
    pub(crate) fn record(&mut self, s: &Snapshot) {
        if self.probe_onset.is_none() && s.probe.xi == 0 {
            self.probe_onset = Some(s.t_days);
        }
        let peak = s.p.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        self.peak_abs_pressure = self.peak_abs_pressure.max(peak);
        if self.bounded && !self.t.is_empty() {
            self.clear_rows();
        }
        self.nodes = s.x.len();
        self.t.push(s.t_days);
        self.phi.push(s.probe.phi);
        self.c.push(s.probe.c);
        self.p.push(s.probe.p);
        self.xi.push(s.probe.xi);
        self.aniso_nodes
            .push(s.xi.iter().filter(|&&v| v == 0).count());
        self.probe_aniso_days.push(s.probe.anisotropic_days);
        self.p_l.push(s.p.last().copied().unwrap_or(0.0));
        self.p_peak
            .push(s.p.iter().fold(0.0_f64, |m, v| m.max(v.abs())));
        self.c_min
            .push(s.c.iter().copied().fold(f64::INFINITY, f64::min));
        self.c_max
            .push(s.c.iter().copied().fold(f64::NEG_INFINITY, f64::max));
        self.outside_model = self.outside_model.or(s.outside_model);
        self.strain_max.push(s.max_strain);
        self.strain_x.push(s.max_strain_x_cm);
        self.j0.push(s.oxygen_end_fluxes[0]);
        self.jl.push(s.oxygen_end_fluxes[1]);
        if self.frame_grid.contains(s.step) && !(self.bounded && s.step > 0) {
            if self.frames.x.is_empty() {
                self.frames.x.clone_from(&s.x);
            }
            self.frames.t.push(s.t_days);
            self.frames.xi.push(s.xi.clone());
            self.frames.p.push(s.p.clone());
            self.frames.c.push(s.c.clone());
            self.frames.phi_n.push(s.phi[0].clone());
        }
    }

    /// Empties every per-step vector, keeping its capacity.
    fn clear_rows(&mut self) {
        self.t.clear();
        self.phi.clear();
        self.c.clear();
        self.p.clear();
        self.xi.clear();
        self.aniso_nodes.clear();
        self.probe_aniso_days.clear();
        self.p_l.clear();
        self.p_peak.clear();
        self.c_min.clear();
        self.c_max.clear();
        self.strain_max.clear();
        self.strain_x.clear();
        self.j0.clear();
        self.jl.clear();
    }

    /// The largest |p| anywhere over every recorded step.
    pub fn peak_pressure(&self) -> f64 {
        if self.bounded {
            self.peak_abs_pressure
        } else {
            self.p_peak.iter().copied().fold(0.0, f64::max)
        }
    }

    /// Last recorded time, days.
    pub fn last_t(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0)
    }

    /// True when the run reached `end_days` without stopping.
    pub fn completed(&self) -> bool {
        self.stop.is_none() && self.last_t() >= self.end_days * (1.0 - 1e-9)
    }

    /// Index of the last row with t ≤ `t_days` (0 if none).
    pub(crate) fn index_at(&self, t_days: f64) -> usize {
        self.t
            .iter()
            .rposition(|&t| t <= t_days + 1e-9)
            .unwrap_or(0)
    }

    /// First time with an anisotropic node anywhere, days.
    pub(crate) fn anisotropy_onset(&self) -> Option<f64> {
        self.aniso_nodes
            .iter()
            .position(|&n| n > 0)
            .map(|i| self.t[i])
    }

    /// First time the probe is anisotropic (ξ = 0), days.
    pub(crate) fn probe_anisotropy_onset(&self) -> Option<f64> {
        if self.bounded {
            self.probe_onset
        } else {
            self.xi.iter().position(|&x| x == 0).map(|i| self.t[i])
        }
    }

    /// The probe's anisotropic time share of each whole day of the run (day k: the mean
    /// of 1 − ξ over [k, k + 1]), from the rows that fall on whole days (MODEL.md §6.5).
    pub(crate) fn probe_daily_shares(&self) -> Vec<f64> {
        window_shares(&self.t, &self.probe_aniso_days, 1.0)
    }

    /// The probe's anisotropic time share over the whole run so far.
    pub(crate) fn probe_aniso_share(&self) -> f64 {
        match (self.t.last(), self.probe_aniso_days.last()) {
            (Some(&t), Some(&a)) if t > 0.0 => (a / t).clamp(0.0, 1.0),
            _ => f64::NAN,
        }
    }

    /// Probe φ_η series (0 n, 1 v, 2 q, 3 ECM).
    pub(crate) fn fraction(&self, eta: usize) -> Vec<f64> {
        self.phi.iter().map(|p| p[eta]).collect()
    }

    /// Probe cell fraction φ_n + φ_v + φ_q.
    pub fn cells(&self) -> Vec<f64> {
        self.phi.iter().map(|p| p[0] + p[1] + p[2]).collect()
    }
}

/// The anisotropic time shares of consecutive windows of `window_days` from t = 0, from
/// rows at times `t` (days, increasing from 0) with cumulative anisotropic times
/// `aniso_days`: window k is [k w, (k + 1) w], read at the last rows at or before its
/// ends (so on a step grid that lands on the window ends, exactly its share). A trailing
/// part window is left out.
pub(crate) fn window_shares(t: &[f64], aniso_days: &[f64], window_days: f64) -> Vec<f64> {
    let Some(&end) = t.last() else {
        return Vec::new();
    };
    let at = |time: f64| {
        let i = t.partition_point(|&x| x <= time + 1e-9).saturating_sub(1);
        (t[i], aniso_days[i])
    };
    let windows = ((end + 1e-9) / window_days).floor() as usize;
    (0..windows)
        .map(|k| {
            let (t0, a0) = at(k as f64 * window_days);
            let (t1, a1) = at((k + 1) as f64 * window_days);
            crate::sim::aniso_share(t0, a0, t1, a1, f64::NAN)
        })
        .collect()
}

/// Switching episodes of a share series: the number of times it crosses ½ (either way),
/// i.e. changes between mostly isotropic and mostly anisotropic windows. Unlike a count of
/// per-step switches it does not grow as 1/Δt in a sliding region (MODEL.md §6.5).
pub(crate) fn half_crossings(shares: &[f64]) -> usize {
    shares
        .windows(2)
        .filter(|w| (w[0] > 0.5) != (w[1] > 0.5))
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Simulation;
    use crate::presets;

    #[test]
    fn a_bounded_series_keeps_one_row_and_the_whole_run_aggregates() {
        let mut p = presets::builtin("static-ic2-kg2-csat").unwrap().params;
        p.domain.elements = 10;
        p.time.end_days = 12.0;
        let grid = FieldGrid::new(6.0, 1.0);
        let mut full = Series::new("x", 12.0, 6.4e-6, grid);
        let mut bounded = Series::new("x", 12.0, 6.4e-6, grid).bounded();
        let mut sim = Simulation::new(p).unwrap();
        let first = sim.snapshot();
        full.record(&first);
        bounded.record(&first);
        sim.run_to_end_with(|s| {
            let snap = s.snapshot();
            full.record(&snap);
            bounded.record(&snap);
        })
        .unwrap();
        assert_eq!(full.t.len(), 289);
        assert_eq!(
            (bounded.t.len(), bounded.phi.len(), bounded.frames.t.len()),
            (1, 1, 1)
        );
        assert_eq!(bounded.last_t(), full.last_t());
        assert_eq!(bounded.phi.last(), full.phi.last());
        assert!(full.probe_anisotropy_onset().is_some());
        assert_eq!(
            bounded.probe_anisotropy_onset(),
            full.probe_anisotropy_onset()
        );
        assert_eq!(bounded.peak_pressure(), full.peak_pressure());
        assert!(bounded.completed());
    }

    #[test]
    fn window_shares_are_the_time_weighted_means_of_each_window() {
        // Anisotropic for the first half of day 0, all of day 1, none of day 2; half-day rows.
        let t = [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.2];
        let a = [0.0, 0.5, 0.5, 1.0, 1.5, 1.5, 1.5, 1.6];
        assert_eq!(window_shares(&t, &a, 1.0), vec![0.5, 1.0, 0.0]);
        assert_eq!(half_crossings(&[0.5, 1.0, 0.0, 0.2, 0.9]), 3);
        assert!(window_shares(&[], &[], 1.0).is_empty());
    }
}
