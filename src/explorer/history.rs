//! What the explorer remembers of a run: the probe series for the curves and the nodal
//! rows for the heatmap, thinned by two whenever they grow past [`HISTORY_ROWS`](crate::sim::cost::HISTORY_ROWS) so memory stays
//! bounded however long the run.
//!
//! ξ is remembered as the anisotropic time share of each kept interval (the mean of
//! 1 − ξ since the previous kept time, from the snapshots' cumulative anisotropic time),
//! so that a node whose switch flips from step to step shows as the share it is, and no
//! step between two kept ones is lost; thinning merges the shares weighted by time.

use crate::sim::cost::{HISTORY_ROW_NODES as ROW_NODES, HISTORY_ROWS as CAP};
use crate::sim::{Field, Observer, Snapshot, aniso_share};
use std::ops::Range;

// The explorer's memory budget counts the probe curves and the heatmap's fields.
const _: () = assert!(Series::ALL.len() + 2 == crate::sim::cost::HISTORY_CURVES);
const _: () = assert!(Field::ALL.len() == crate::sim::cost::HISTORY_FIELDS);

/// `v` with at most [`ROW_NODES`] entries: node round(j N/(R − 1)) for j = 0..R.
fn spread_nodes<T: Copy>(v: Vec<T>) -> Vec<T> {
    if v.len() <= ROW_NODES {
        return v;
    }
    let (n, r) = (v.len() - 1, ROW_NODES - 1);
    (0..=r).map(|j| v[(j * n + r / 2) / r]).collect()
}

/// The probe quantities drawn as curves, in display order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Series {
    /// Proliferating cells φ_n.
    PhiN,
    /// Synthesising cells φ_v.
    PhiV,
    /// Quiescent cells φ_q.
    PhiQ,
    /// Extracellular matrix φ_ECM.
    PhiEcm,
    /// O₂ concentration c, g/cm³.
    C,
    /// Pressure p, dyne/cm².
    P,
    /// The isotropy indicator r (shown as r/r̄: the switch turns anisotropic above 1).
    R,
}

impl Series {
    /// Every series, in display order.
    pub const ALL: [Series; 7] = [
        Series::PhiN,
        Series::PhiV,
        Series::PhiQ,
        Series::PhiEcm,
        Series::C,
        Series::P,
        Series::R,
    ];

    /// Short name.
    pub fn label(self) -> &'static str {
        match self {
            Series::PhiN => "φ_n",
            Series::PhiV => "φ_v",
            Series::PhiQ => "φ_q",
            Series::PhiEcm => "φ_ECM",
            Series::C => "c",
            Series::P => "p",
            Series::R => "r/r̄",
        }
    }

    /// The name on screen: [`Series::label`], or with `ascii` its ASCII form (r/r̄ is
    /// `r/rbar`; the Greek of the others is one Latin letter, drawn so by `--ascii`).
    pub fn name(self, ascii: bool) -> &'static str {
        match (self, ascii) {
            (Series::R, true) => "r/rbar",
            (s, _) => s.label(),
        }
    }

    /// The heatmap field of the same quantity (its nodal values in a [`Row`]).
    pub fn field(self) -> Field {
        match self {
            Series::PhiN => Field::PhiN,
            Series::PhiV => Field::PhiV,
            Series::PhiQ => Field::PhiQ,
            Series::PhiEcm => Field::PhiEcm,
            Series::C => Field::C,
            Series::P => Field::P,
            Series::R => Field::R,
        }
    }

    /// The value at the probe of `s`.
    pub fn probe(self, s: &Snapshot) -> f64 {
        let p = &s.probe;
        match self {
            Series::PhiN => p.phi[0],
            Series::PhiV => p.phi[1],
            Series::PhiQ => p.phi[2],
            Series::PhiEcm => p.phi[3],
            Series::C => p.c,
            Series::P => p.p,
            Series::R => p.r,
        }
    }
}

/// One remembered time: every heatmap field at every node (at most [`ROW_NODES`] of them).
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Simulated time, days.
    pub t_days: f64,
    /// Each field's nodal values, in [`Field::ALL`] order.
    pub fields: [Vec<f32>; 9],
}

/// The row of `rows` (oldest first) nearest before `t_days`, or the first.
pub(crate) fn row_at(rows: &[Row], t_days: f64) -> Option<&Row> {
    let n = rows.partition_point(|r| r.t_days <= t_days + 1e-9);
    rows.get(n.saturating_sub(1))
}

/// The mean of two consecutive intervals' shares weighted by their lengths `w0`, `w1`
/// (days): the share of the two together. Two empty intervals: the later share.
pub(crate) fn merge_shares(s0: f64, w0: f64, s1: f64, w1: f64) -> f64 {
    if w0 + w1 > 0.0 {
        (s0 * w0 + s1 * w1) / (w0 + w1)
    } else {
        s1
    }
}

/// The kept times (of `times`, ascending) whose intervals make up the span (`t_lo`,
/// `t_hi`] of a column: those inside it (the one at 0 too when `t_lo` ≤ 0), or, when none
/// is, the first one after it, whose interval covers the span (the last one past the end).
pub fn times_in(times: &[f64], t_lo: f64, t_hi: f64) -> Range<usize> {
    let end = times.partition_point(|&t| t <= t_hi + 1e-9);
    let start = if t_lo <= 0.0 {
        0
    } else {
        times.partition_point(|&t| t <= t_lo + 1e-9)
    };
    if start < end {
        start..end
    } else if end < times.len() {
        end..end + 1
    } else {
        end.saturating_sub(1)..end
    }
}

/// The time-weighted mean of the shares `share(i)` of the kept times `span` of `times`:
/// each weighs its interval's length t_i − t_{i−1} (the one at t = 0 nothing). All of zero
/// length (the t = 0 row alone): their plain mean. `None` for an empty span.
pub fn mean_share(times: &[f64], span: Range<usize>, share: impl Fn(usize) -> f64) -> Option<f64> {
    if span.is_empty() {
        return None;
    }
    let (mut sum, mut weight) = (0.0, 0.0);
    for i in span.clone() {
        let w = if i == 0 {
            0.0
        } else {
            (times[i] - times[i - 1]).max(0.0)
        };
        sum += w * share(i);
        weight += w;
    }
    Some(if weight > 0.0 {
        sum / weight
    } else {
        let n = span.len() as f64;
        span.map(share).sum::<f64>() / n
    })
}

/// Merges the shares of every odd entry into the next one before [`thin`] drops the odd
/// entries: the kept entry's interval then spans both ([`merge_shares`]). `shares[i]` are
/// the nodal shares at `times[i]`.
fn merge_dropped(times: &[f64], shares: &mut [Vec<f32>]) {
    let n = times.len().min(shares.len());
    for j in (1..n.saturating_sub(1)).step_by(2) {
        let (w0, w1) = (times[j] - times[j - 1], times[j + 1] - times[j]);
        let (head, tail) = shares.split_at_mut(j + 1);
        for (kept, &d) in tail[0].iter_mut().zip(&head[j]) {
            *kept = merge_shares(f64::from(d), w0, f64::from(*kept), w1) as f32;
        }
    }
}

/// Probe series over time (also what a baseline keeps).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Curves {
    /// Simulated times, days.
    pub t_days: Vec<f64>,
    /// Each series' probe values at those times, in [`Series::ALL`] order.
    pub values: [Vec<f64>; 7],
    /// The probe's anisotropic time share of the interval ending at each time (since the
    /// time before it; at t = 0 the instantaneous 1 − ξ).
    pub share: Vec<f64>,
}

impl Curves {
    /// (t, value) points of `series`.
    pub fn points(&self, series: Series) -> Vec<(f64, f64)> {
        let i = Series::ALL.iter().position(|s| *s == series).unwrap_or(0);
        self.t_days
            .iter()
            .zip(&self.values[i])
            .map(|(&t, &v)| (t, v))
            .collect()
    }

    /// The value of `series` at the time nearest before `t_days` (the first one before
    /// they begin), if any.
    pub fn value_at(&self, series: Series, t_days: f64) -> Option<f64> {
        let i = Series::ALL.iter().position(|s| *s == series).unwrap_or(0);
        let n = self.t_days.partition_point(|&t| t <= t_days + 1e-9);
        self.values[i].get(n.saturating_sub(1)).copied()
    }

    /// The probe's anisotropic share of the interval ending at the time nearest before
    /// `t_days` (the first one before they begin), if any.
    pub fn share_at(&self, t_days: f64) -> Option<f64> {
        let n = self.t_days.partition_point(|&t| t <= t_days + 1e-9);
        self.share.get(n.saturating_sub(1)).copied()
    }

    /// The probe's time-weighted anisotropic share over (`t_lo`, `t_hi`] ([`times_in`],
    /// [`mean_share`]), if anything is kept.
    pub fn share_over(&self, t_lo: f64, t_hi: f64) -> Option<f64> {
        let span = times_in(&self.t_days, t_lo, t_hi);
        mean_share(&self.t_days, span, |i| self.share[i])
    }

    /// Number of times.
    pub fn len(&self) -> usize {
        self.t_days.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.t_days.is_empty()
    }

    fn thin(&mut self) {
        let n = self.t_days.len().min(self.share.len());
        for j in (1..n.saturating_sub(1)).step_by(2) {
            let (w0, w1) = (
                self.t_days[j] - self.t_days[j - 1],
                self.t_days[j + 1] - self.t_days[j],
            );
            self.share[j + 1] = merge_shares(self.share[j], w0, self.share[j + 1], w1);
        }
        thin(&mut self.t_days);
        thin(&mut self.share);
        for v in &mut self.values {
            thin(v);
        }
    }
}

fn thin<T>(v: &mut Vec<T>) {
    let mut i = 0;
    v.retain(|_| {
        i += 1;
        i % 2 == 1
    });
}

/// The remembered run.
#[derive(Debug, Clone, PartialEq)]
pub struct History {
    /// Only steps that are multiples of this are kept (doubles on each thinning).
    pub stride: u64,
    /// The probe series.
    pub curves: Curves,
    /// The heatmap rows, oldest first.
    pub rows: Vec<Row>,
    /// (min, max) of every field over the kept rows.
    pub ranges: [(f32, f32); 9],
    /// The last kept time's cumulative anisotropic times, where the next share starts.
    last: Option<Cumulative>,
    /// The protocol steps the run applied, in order ([`Snapshot::changes`]; every one,
    /// whatever the stride).
    pub changes: Vec<crate::sim::AppliedChange>,
}

/// The cumulative anisotropic times of a kept time ([`Snapshot::anisotropic_days`]).
#[derive(Debug, Clone, PartialEq)]
struct Cumulative {
    /// The time, days.
    t_days: f64,
    /// At the probe, days.
    probe: f64,
    /// At the row's nodes ([`ROW_NODES`] at most), days.
    nodes: Vec<f64>,
}

impl Default for History {
    fn default() -> Self {
        Self {
            stride: 1,
            curves: Curves::default(),
            rows: Vec::new(),
            ranges: [(f32::INFINITY, f32::NEG_INFINITY); 9],
            last: None,
            changes: Vec::new(),
        }
    }
}

/// The history watches a run at its own interval: the steps on its current stride.
impl Observer for History {
    fn wants(&self, step: u64) -> bool {
        step.is_multiple_of(self.stride)
    }

    fn observe(&mut self, s: &Snapshot) -> std::io::Result<()> {
        self.push(s);
        Ok(())
    }
}

impl History {
    /// Remembers `s` if its step is on the current stride: the probe values, every field
    /// at the row's nodes, and for ξ the anisotropic share of the interval since the last
    /// kept time (from the cumulative times, so the steps between count exactly).
    pub fn push(&mut self, s: &Snapshot) {
        self.changes.extend(s.changes.iter().cloned());
        if !s.step.is_multiple_of(self.stride) {
            return;
        }
        let now = Cumulative {
            t_days: s.t_days,
            probe: s.probe.anisotropic_days,
            nodes: spread_nodes(s.anisotropic_days.clone()),
        };
        let mut fields = Field::ALL.map(|f| f.values(s));
        let xi = Field::Xi.index();
        fields[xi] = spread_nodes(std::mem::take(&mut fields[xi]));
        let mut probe_share = 1.0 - f64::from(s.probe.xi);
        if let Some(last) = &self.last {
            probe_share = aniso_share(last.t_days, last.probe, now.t_days, now.probe, probe_share);
            let nodes = last.nodes.iter().zip(&now.nodes);
            for (v, (&a0, &a1)) in fields[xi].iter_mut().zip(nodes) {
                let fallback = f64::from(*v);
                *v = aniso_share(last.t_days, a0, now.t_days, a1, fallback) as f32;
            }
        }
        self.last = Some(now);
        self.curves.t_days.push(s.t_days);
        for (i, series) in Series::ALL.iter().enumerate() {
            self.curves.values[i].push(series.probe(s));
        }
        self.curves.share.push(probe_share);
        for (range, vals) in self.ranges.iter_mut().zip(&fields) {
            for &v in vals {
                if v.is_finite() {
                    range.0 = range.0.min(v);
                    range.1 = range.1.max(v);
                }
            }
        }
        self.rows.push(Row {
            t_days: s.t_days,
            fields: fields.map(spread_nodes),
        });
        if self.rows.len() > CAP {
            self.thin();
        }
    }

    /// Keeps every other time (the first and, with an odd count as at [`CAP`] + 1, the
    /// last included), each dropped interval's shares merged into the next kept one, and
    /// doubles the stride.
    fn thin(&mut self) {
        self.curves.thin();
        let times: Vec<f64> = self.rows.iter().map(|r| r.t_days).collect();
        let xi = Field::Xi.index();
        let mut shares: Vec<Vec<f32>> = self
            .rows
            .iter_mut()
            .map(|r| std::mem::take(&mut r.fields[xi]))
            .collect();
        merge_dropped(&times, &mut shares);
        for (r, v) in self.rows.iter_mut().zip(shares) {
            r.fields[xi] = v;
        }
        thin(&mut self.rows);
        self.stride *= 2;
    }

    /// The range of `field` over the run so far (`None` before any data).
    pub fn range(&self, field: Field) -> Option<(f32, f32)> {
        let r = self.ranges[field.index()];
        (r.0 <= r.1).then_some(r)
    }
}

/// Which steps a [`History`] keeps, followed without keeping them: the worker sends the
/// UI only those ([`super::worker`]). It counts the kept steps and doubles its stride
/// where the history thins (past [`CAP`] rows, to every other one).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Stride {
    /// Only steps that are multiples of this are kept ([`History::stride`]).
    every: u64,
    /// Steps kept since the last thinning ([`History::rows`]).
    kept: usize,
}

impl Default for Stride {
    fn default() -> Self {
        Self { every: 1, kept: 0 }
    }
}

impl Stride {
    /// True when a history would keep `step`.
    pub(crate) fn keeps(&self, step: u64) -> bool {
        step.is_multiple_of(self.every)
    }

    /// Counts a kept step, thinning as the history does.
    pub(crate) fn keep(&mut self) {
        self.kept += 1;
        if self.kept > CAP {
            self.kept = self.kept.div_ceil(2);
            self.every *= 2;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Params, Simulation};

    #[test]
    fn driven_by_the_run_driver_it_keeps_what_it_keeps_when_fed_by_hand() {
        let mut p = crate::presets::builtin("static-ic1-kg1-csat")
            .unwrap()
            .params;
        (p.domain.elements, p.time.end_days, p.time.dt_hours) = (10, 20.0, 0.1);
        let mut by_hand = History::default();
        let mut sim = Simulation::new(p.clone()).unwrap();
        by_hand.push(&sim.snapshot());
        sim.run_to_end_with(|s| by_hand.push(&s.snapshot()))
            .unwrap();
        let mut driven = History::default();
        crate::sim::observe::run(&mut Simulation::new(p).unwrap(), &mut [&mut driven]).unwrap();
        assert!(
            driven.stride > 1,
            "the test should thin: stride {}",
            driven.stride
        );
        assert_eq!(driven, by_hand);
    }

    #[test]
    fn the_stride_follows_the_history_through_its_thinnings() {
        let (mut h, mut stride) = (History::default(), Stride::default());
        for k in 0..(5 * CAP as u64) {
            let keeps = stride.keeps(k);
            if keeps {
                stride.keep();
            }
            let rows = h.rows.len();
            h.push(&synthetic(k, k as f64, &[0.0, 0.0]));
            assert_eq!(keeps, h.rows.len() != rows, "step {k}");
            assert_eq!(
                (stride.every, stride.kept),
                (h.stride, h.rows.len()),
                "step {k}"
            );
        }
        assert_eq!(h.stride, 8);
    }

    /// A snapshot at `step`, `t_days` with cumulative anisotropic times `a` (node 1 is the
    /// probe) and no other fields.
    fn synthetic(step: u64, t_days: f64, a: &[f64]) -> Snapshot {
        Snapshot {
            t_days,
            step,
            xi: vec![1; a.len()],
            anisotropic_days: a.to_vec(),
            probe: crate::sim::Probe {
                anisotropic_days: a[1],
                xi: 1,
                ..Default::default()
            },
            ..Default::default()
        }
    }

    #[test]
    fn thinned_shares_are_those_of_the_kept_intervals_weighted_by_time() {
        // Intervals of 1 h and 3 h in turn; node 0 anisotropic in the short ones only,
        // node 1 in the long ones only, node 2 a third of every interval. A merged pair
        // then has share 1/4, 3/4 and 1/3 (an unweighted mean would say 1/2, 1/2, 1/3).
        let steps = 2 * CAP as u64 + 1;
        let (mut t, mut a) = (vec![0.0], vec![[0.0; 3]]);
        for k in 1..=steps {
            let dt = if k % 2 == 1 { 1.0 } else { 3.0 } / 24.0;
            let last = a[a.len() - 1];
            let short = f64::from(u8::from(k % 2 == 1));
            t.push(t[t.len() - 1] + dt);
            a.push([
                last[0] + short * dt,
                last[1] + (1.0 - short) * dt,
                last[2] + dt / 3.0,
            ]);
        }
        let mut h = History::default();
        for k in 0..=steps {
            h.push(&synthetic(k, t[k as usize], &a[k as usize]));
        }
        // Two thinnings: every fourth step is kept, each row's interval is four steps.
        assert_eq!(h.stride, 4);
        assert_eq!(h.rows.len(), CAP / 2 + 1);
        let xi = Field::Xi.index();
        let at = |t_days: f64| t.iter().position(|&x| x == t_days).unwrap();
        for (j, w) in h.rows.windows(2).enumerate() {
            let (k0, k1) = (at(w[0].t_days), at(w[1].t_days));
            assert_eq!(k1 - k0, 4);
            for node in 0..3 {
                let direct = aniso_share(t[k0], a[k0][node], t[k1], a[k1][node], f64::NAN);
                let kept = f64::from(w[1].fields[xi][node]);
                assert!(
                    (kept - direct).abs() < 1e-5,
                    "row {j} node {node}: {kept} vs {direct}"
                );
            }
            assert!((f64::from(w[1].fields[xi][0]) - 0.25).abs() < 1e-5);
            assert!((f64::from(w[1].fields[xi][1]) - 0.75).abs() < 1e-5);
            let direct = aniso_share(t[k0], a[k0][1], t[k1], a[k1][1], f64::NAN);
            assert!((h.curves.share[j + 1] - direct).abs() < 1e-9);
        }
        // The t = 0 row is the instantaneous 1 − ξ (isotropic: 0).
        assert_eq!(h.rows[0].fields[xi], vec![0.0; 3]);
        assert_eq!(h.curves.share[0], 0.0);
        // A column over several rows is their time-weighted mean: two rows of one and
        // three hours with shares 1 and 0 are 1/4, not 1/2.
        let times = [0.0, 1.0, 4.0];
        let shares = [0.5, 1.0, 0.0];
        assert_eq!(mean_share(&times, 1..3, |i| shares[i]), Some(0.25));
        assert_eq!(mean_share(&times, 0..1, |i| shares[i]), Some(0.5));
        assert_eq!(times_in(&times, 0.0, 2.0), 0..2);
        // Between kept times: the interval that covers the span, the one ending after it.
        assert_eq!(times_in(&times, 2.0, 3.0), 2..3);
        assert_eq!(times_in(&times, 4.0, 5.0), 2..3);
    }

    #[test]
    fn a_run_s_shares_are_those_of_its_cumulative_anisotropic_times() {
        // The default preset to day 20 on a coarse mesh: nodes go anisotropic, and the
        // history thins once, so its rows are two steps apart.
        let mut p = crate::presets::builtin(crate::presets::DEFAULT_PRESET)
            .unwrap()
            .params;
        (p.domain.elements, p.time.end_days, p.time.dt_hours) = (10, 20.0, 0.1);
        let mut sim = Simulation::new(p).unwrap();
        let mut h = History::default();
        let mut all = vec![(0.0, sim.snapshot().anisotropic_days)];
        h.push(&sim.snapshot());
        sim.run_to_end_with(|s| {
            let snap = s.snapshot();
            all.push((snap.t_days, snap.anisotropic_days.clone()));
            h.push(&snap);
        })
        .unwrap();
        assert!(h.stride > 1);
        let xi = Field::Xi.index();
        let at = |t: f64| all.iter().find(|(x, _)| *x == t).unwrap();
        let mut mixed = 0;
        for w in h.rows.windows(2) {
            let ((t0, a0), (t1, a1)) = (at(w[0].t_days), at(w[1].t_days));
            for (node, &kept) in w[1].fields[xi].iter().enumerate() {
                let direct = aniso_share(*t0, a0[node], *t1, a1[node], f64::NAN);
                assert!(
                    (f64::from(kept) - direct).abs() < 1e-5,
                    "{kept} vs {direct}"
                );
                mixed += usize::from(kept > 0.0);
            }
        }
        assert!(mixed > 0, "the run should go anisotropic somewhere");
    }

    #[test]
    fn rows_of_fine_meshes_keep_evenly_spread_nodes_with_both_ends() {
        let v: Vec<f32> = (0..=2000).map(|i| i as f32).collect();
        let kept = spread_nodes(v.clone());
        assert_eq!(kept.len(), ROW_NODES);
        assert_eq!((kept[0], kept[ROW_NODES - 1]), (0.0, 2000.0));
        // Spacing 2000/512 = 3.9: gaps of 3 and 4 nodes only.
        assert!(
            kept.windows(2)
                .all(|w| w[1] - w[0] == 3.0 || w[1] - w[0] == 4.0)
        );
        // Coarse meshes are kept whole.
        assert_eq!(spread_nodes(v[..=100].to_vec()), v[..=100].to_vec());
    }

    #[test]
    fn the_history_of_a_fine_mesh_is_bounded_and_its_ranges_see_every_node() {
        let mut p = Params::default();
        p.domain.elements = 4000;
        let mut snap = Simulation::new(p).unwrap().snapshot();
        // A peak at a node the rows do not keep still sets the colour range.
        snap.c[4001 - 2] = 7.0;
        let mut h = History::default();
        h.push(&snap);
        let row = &h.rows[0];
        assert!(row.fields.iter().all(|f| f.len() == ROW_NODES));
        assert_eq!(h.range(Field::C).unwrap().1, 7.0);
        // At most 4097 rows of 9 fields at 513 nodes: ~78 MB beside 6 snapshots, whatever N.
        let full = crate::sim::cost::explorer_bytes(4001);
        assert!(full < 80e6, "{full}");
        assert!(
            crate::sim::cost::explorer_bytes(1_000_001)
                - crate::sim::cost::explorer_bytes(1_000_000)
                < 6.0 * 97.0 + 1e-6
        );
    }
}
