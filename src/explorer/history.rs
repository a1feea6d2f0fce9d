//! What the explorer remembers of a run: the probe series for the curves and the nodal
//! rows for the heatmap, thinned by two whenever they grow past [`CAP`] so memory stays
//! bounded however long the run.

use crate::sim::{Observer, Snapshot};

/// Most rows kept before thinning.
pub const CAP: usize = 4096;

/// Most nodes a heatmap row keeps: a finer mesh's row keeps nodes evenly spread over it,
/// both ends included, so the history's memory does not grow with N (a terminal shows at
/// most a few hundred pixel rows).
pub const ROW_NODES: usize = 513;

/// Bytes of snapshot data per node (11 `f64` fields and ξ).
const SNAPSHOT_BYTES_PER_NODE: f64 = 11.0 * 8.0 + 1.0;

/// Snapshots alive at once: the bounded channel's 4, the one being sent, the app's latest.
const SNAPSHOTS_IN_FLIGHT: f64 = 6.0;

/// What the explorer keeps beside the solver for a mesh of `nodes` nodes, bytes at most:
/// the snapshots in flight and a full history (rows of [`ROW_NODES`] at most, probe curves).
pub fn explorer_bytes(nodes: usize) -> f64 {
    let rows = (CAP + 1) as f64;
    let heatmap = rows * Field::ALL.len() as f64 * nodes.min(ROW_NODES) as f64 * 4.0;
    let curves = rows * (Series::ALL.len() + 1) as f64 * 8.0;
    SNAPSHOTS_IN_FLIGHT * SNAPSHOT_BYTES_PER_NODE * nodes as f64 + heatmap + curves
}

/// `v` with at most [`ROW_NODES`] entries: node round(j N/(R − 1)) for j = 0..R.
fn spread_nodes(v: Vec<f32>) -> Vec<f32> {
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
}

impl Series {
    /// Every series, in display order.
    pub const ALL: [Series; 6] = [
        Series::PhiN,
        Series::PhiV,
        Series::PhiQ,
        Series::PhiEcm,
        Series::C,
        Series::P,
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
        }
    }
}

/// The fields the heatmap can show; `h` cycles through them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    /// Isotropy ξ: 1 isotropic, 0 anisotropic.
    Xi,
    /// Pressure p, dyne/cm².
    P,
    /// O₂ concentration c, g/cm³.
    C,
    /// Proliferating cells φ_n.
    PhiN,
    /// Synthesising cells φ_v.
    PhiV,
    /// Quiescent cells φ_q.
    PhiQ,
    /// Extracellular matrix φ_ECM.
    PhiEcm,
}

impl Field {
    /// Every field, in the order `h` cycles through them.
    pub const ALL: [Field; 7] = [
        Field::Xi,
        Field::P,
        Field::C,
        Field::PhiN,
        Field::PhiV,
        Field::PhiQ,
        Field::PhiEcm,
    ];

    /// Position in [`Field::ALL`].
    pub fn index(self) -> usize {
        Field::ALL.iter().position(|f| *f == self).unwrap_or(0)
    }

    /// The next field (`forward`) or the previous one.
    pub fn cycle(self, forward: bool) -> Field {
        let n = Field::ALL.len();
        let i = self.index();
        Field::ALL[if forward {
            (i + 1) % n
        } else {
            (i + n - 1) % n
        }]
    }

    /// Short name.
    pub fn label(self) -> &'static str {
        match self {
            Field::Xi => "ξ",
            Field::P => "p",
            Field::C => "c",
            Field::PhiN => "φ_n",
            Field::PhiV => "φ_v",
            Field::PhiQ => "φ_q",
            Field::PhiEcm => "φ_ECM",
        }
    }

    /// Unit, for the legend.
    pub fn unit(self) -> &'static str {
        match self {
            Field::Xi | Field::PhiN | Field::PhiV | Field::PhiQ | Field::PhiEcm => "",
            Field::P => "dyne/cm²",
            Field::C => "g/cm³",
        }
    }

    fn values(self, s: &Snapshot) -> Vec<f32> {
        let f = |v: &Vec<f64>| v.iter().map(|&x| x as f32).collect();
        match self {
            Field::Xi => s.xi.iter().map(|&x| f32::from(x)).collect(),
            Field::P => f(&s.p),
            Field::C => f(&s.c),
            Field::PhiN => f(&s.phi[0]),
            Field::PhiV => f(&s.phi[1]),
            Field::PhiQ => f(&s.phi[2]),
            Field::PhiEcm => f(&s.phi[3]),
        }
    }
}

/// One remembered time: every heatmap field at every node (at most [`ROW_NODES`] of them).
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Simulated time, days.
    pub t_days: f64,
    /// Each field's nodal values, in [`Field::ALL`] order.
    pub fields: [Vec<f32>; 7],
}

/// The row of `rows` (oldest first) nearest before `t_days`, or the first.
pub fn row_at(rows: &[Row], t_days: f64) -> Option<&Row> {
    let n = rows.partition_point(|r| r.t_days <= t_days + 1e-9);
    rows.get(n.saturating_sub(1))
}

/// Probe series over time (also what a baseline keeps).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Curves {
    /// Simulated times, days.
    pub t_days: Vec<f64>,
    /// Each series' probe values at those times, in [`Series::ALL`] order.
    pub values: [Vec<f64>; 6],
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

    /// Number of times.
    pub fn len(&self) -> usize {
        self.t_days.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.t_days.is_empty()
    }

    fn thin(&mut self) {
        thin(&mut self.t_days);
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
    pub ranges: [(f32, f32); 7],
}

impl Default for History {
    fn default() -> Self {
        Self {
            stride: 1,
            curves: Curves::default(),
            rows: Vec::new(),
            ranges: [(f32::INFINITY, f32::NEG_INFINITY); 7],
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
    /// Remembers `s` if its step is on the current stride.
    pub fn push(&mut self, s: &Snapshot) {
        if !s.step.is_multiple_of(self.stride) {
            return;
        }
        self.curves.t_days.push(s.t_days);
        for (i, series) in Series::ALL.iter().enumerate() {
            self.curves.values[i].push(series.probe(s));
        }
        let fields = Field::ALL.map(|f| f.values(s));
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
            self.curves.thin();
            thin(&mut self.rows);
            self.stride *= 2;
        }
    }

    /// The range of `field` over the run so far (`None` before any data).
    pub fn range(&self, field: Field) -> Option<(f32, f32)> {
        let r = self.ranges[field.index()];
        (r.0 <= r.1).then_some(r)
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
        // At most 4097 rows of 513 nodes: ~59 MB beside 6 snapshots, whatever N.
        let full = explorer_bytes(4001);
        assert!(full < 62e6, "{full}");
        assert!(explorer_bytes(1_000_001) - explorer_bytes(1_000_000) < 6.0 * 89.0 + 1e-6);
    }
}
