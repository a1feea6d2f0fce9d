//! Observed orders of convergence: a run at N, 2N, 4N elements and at Δt, Δt/2, Δt/4
//! ([`converge`]), and for each refinement sequence the orders log2(‖s_1 − s_2‖ /
//! ‖s_2 − s_4‖) of φ_n and c, at the probe (max norm over the coarse time grid) and as
//! fields (max over the coarse nodes at daily output times), and of the O₂ end fluxes J(0)
//! and J(L) (max over the coarse time grid), in a typed
//! [`ConvergeReport`]. A sequence with a run that stopped gets no order: its report lists
//! the runs that stopped.

use crate::Params;
use crate::study::plan::Plan;
use crate::study::runner::{self, RunOptions, StudyError};
use crate::study::series::Series;

/// log2(e1/e2), the observed order of a refinement by 2.
pub fn order(e1: f64, e2: f64) -> f64 {
    (e1 / e2).log2()
}

/// Max difference of `b` and `c` at the first `n` coarse times (rows k·sb of `b`, k·sc of `c`).
pub(crate) fn diff_coarse(b: &[f64], c: &[f64], sb: usize, sc: usize, n: usize) -> f64 {
    (0..n)
        .filter_map(|k| Some((b.get(k * sb)? - c.get(k * sc)?).abs()))
        .fold(0.0, f64::max)
}

/// Coarse times present in all three series.
fn common_rows(s: &[Vec<f64>], strides: [usize; 3]) -> usize {
    s.iter()
        .zip(strides)
        .map(|(v, st)| v.len().saturating_sub(1) / st.max(1) + usize::from(!v.is_empty()))
        .min()
        .unwrap_or(0)
}

/// Max over the common frames and the common nodes of |a − b| (nodes i·sa of `a` and
/// i·sb of `b`, i = 0..=`coarse`).
fn diff_fields(a: &[Vec<f64>], b: &[Vec<f64>], sa: usize, sb: usize, coarse: usize) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(fa, fb)| {
            (0..=coarse).filter_map(move |i| Some((fa.get(i * sa)? - fb.get(i * sb)?).abs()))
        })
        .fold(0.0, f64::max)
}

/// Hours between the compared field profiles: daily, or the whole run when shorter.
pub fn frame_hours(days: f64) -> f64 {
    (24.0 * days).min(24.0)
}

/// A compared variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variable {
    /// The cell fraction φ_n.
    PhiN,
    /// The oxygen concentration c.
    Oxygen,
    /// The O₂ flux J(0) at the wall, from the O₂ solve (MODEL.md §6.8).
    WallFlux,
    /// The O₂ flux J(L) at the supply, from the O₂ solve (MODEL.md §6.8).
    SupplyFlux,
}

impl Variable {
    /// Its symbol.
    pub fn label(self) -> &'static str {
        match self {
            Self::PhiN => "φ_n",
            Self::Oxygen => "c",
            Self::WallFlux => "J(0)",
            Self::SupplyFlux => "J(L)",
        }
    }
}

/// Where a difference is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Norm {
    /// At the probe, max over the coarse time grid.
    Probe,
    /// Over the coarsest mesh's nodes at the common field times.
    Field,
    /// An end flux, max over the coarse time grid.
    Flux,
}

impl Norm {
    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Probe => "probe",
            Self::Field => "field",
            Self::Flux => "flux",
        }
    }
}

/// One variable compared over the three runs of a sequence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// The variable.
    pub variable: Variable,
    /// Where.
    pub norm: Norm,
    /// ‖s1 − s2‖ and ‖s2 − s4‖; `None` when the runs have too few common times (probe)
    /// or output times (field) to compare.
    pub differences: Option<[f64; 2]>,
}

impl Comparison {
    /// The observed order; `None` without differences or when one is exactly 0.
    pub fn order(&self) -> Option<f64> {
        let [e1, e2] = self.differences?;
        (e1 > 0.0 && e2 > 0.0).then(|| order(e1, e2))
    }
}

/// A run of a sequence that stopped before the end.
#[derive(Debug, Clone, PartialEq)]
pub struct StoppedRun {
    /// Its elements.
    pub elements: usize,
    /// Its step, hours.
    pub dt_hours: f64,
    /// Why it stopped, in words.
    pub error: String,
}

/// A refinement sequence: three runs refined in space or in time.
#[derive(Debug, Clone, PartialEq)]
pub struct SequenceReport {
    /// What is refined, in words ("space: N = 10, 20, 40 (Δt = 1 h)").
    pub label: String,
    /// A refinement in h (the one the O₂ cell Péclet number speaks to).
    pub in_space: bool,
    /// The runs that stopped (then there is no comparison).
    pub stopped: Vec<StoppedRun>,
    /// φ_n and c at the probe, φ_n and c as fields, then the O₂ end fluxes J(0) and J(L)
    /// over time (empty when a run stopped).
    pub comparisons: Vec<Comparison>,
    /// In space, each run's largest O₂ cell Péclet number |v| h/D over the run.
    pub peclet: Option<[f64; 3]>,
}

/// What [`converge`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvergeReport {
    /// The coarsest mesh's elements, N.
    pub elements: usize,
    /// The largest step, hours.
    pub dt_hours: f64,
    /// Hours between the compared field profiles ([`frame_hours`]).
    pub frame_hours: f64,
    /// The space sequence, then the time sequence.
    pub sequences: Vec<SequenceReport>,
    /// Runs made.
    pub runs: usize,
    /// Their compute time, added up, seconds.
    pub wall_s: f64,
}

impl ConvergeReport {
    /// A sequence had a run that stopped.
    pub fn stopped(&self) -> bool {
        self.sequences.iter().any(|s| !s.stopped.is_empty())
    }
}

/// One refinement sequence: three runs (indices into the five), the stride between
/// their probe rows at the common times and between their nodes at the common nodes.
struct Sequence {
    label: String,
    runs: [usize; 3],
    time_strides: [usize; 3],
    node_strides: [usize; 3],
    in_space: bool,
}

/// The probe comparison of `v` over three runs.
fn probe(variable: Variable, s: [&Series; 3], strides: [usize; 3]) -> Comparison {
    let v: Vec<Vec<f64>> = s
        .iter()
        .map(|r| match variable {
            Variable::PhiN => r.fraction(0),
            Variable::Oxygen => r.c.clone(),
            Variable::WallFlux => r.j0.clone(),
            Variable::SupplyFlux => r.jl.clone(),
        })
        .collect();
    let n = common_rows(&v, strides);
    let differences = (n >= 2).then(|| {
        [
            diff_coarse(&v[0], &v[1], strides[0], strides[1], n),
            diff_coarse(&v[1], &v[2], strides[1], strides[2], n),
        ]
    });
    let norm = match variable {
        Variable::WallFlux | Variable::SupplyFlux => Norm::Flux,
        Variable::PhiN | Variable::Oxygen => Norm::Probe,
    };
    Comparison {
        variable,
        norm,
        differences,
    }
}

/// The field comparison of `v` over three runs: max over the nodes of the coarsest mesh
/// at the common frame times (MODEL.md's field error).
fn field(variable: Variable, s: [&Series; 3], nodes: [usize; 3]) -> Comparison {
    fn frames(variable: Variable, r: &Series) -> &[Vec<f64>] {
        match variable {
            Variable::PhiN => &r.frames.phi_n,
            Variable::Oxygen | Variable::WallFlux | Variable::SupplyFlux => &r.frames.c,
        }
    }
    let [a, b, c] = s.map(|r| frames(variable, r));
    let frames = a.len().min(b.len()).min(c.len());
    let differences = (frames >= 2).then(|| {
        let coarse = (s[0].nodes.max(1) - 1) / nodes[0];
        let (a, b, c) = (&a[..frames], &b[..frames], &c[..frames]);
        [
            diff_fields(a, b, nodes[0], nodes[1], coarse),
            diff_fields(b, c, nodes[1], nodes[2], coarse),
        ]
    });
    Comparison {
        variable,
        norm: Norm::Field,
        differences,
    }
}

/// Runs `base` (its `time.end_days` the span) at N, 2N, 4N elements and at Δt, Δt/2,
/// Δt/4 on `threads` workers and compares each sequence. A refinement whose parameters are
/// out of range is a [`StudyError::Option`].
pub fn converge(preset: &str, base: &Params, threads: usize) -> Result<ConvergeReport, StudyError> {
    let n = base.domain.elements;
    let dt = base.time.dt_hours;
    let variant = |elements: usize, dt_hours: f64| -> Result<Params, StudyError> {
        let mut p = base.clone();
        p.domain.elements = elements;
        p.time.dt_hours = dt_hours;
        p.validate()
            .map_err(|e| StudyError::Option(format!("refinement: {e}")))?;
        Ok(p)
    };
    let plan = Plan::new(
        vec![
            variant(n, dt)?,
            variant(2 * n, dt)?,
            variant(4 * n, dt)?,
            variant(n, dt / 2.0)?,
            variant(n, dt / 4.0)?,
        ],
        threads,
    );
    let frame = frame_hours(base.time.end_days);
    let opts = RunOptions {
        field_every_hours: frame,
        files: None,
        history: true,
    };
    let runs = plan
        .map(|p| runner::execute(preset, p.clone(), &opts))
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    let sequences = [
        Sequence {
            label: format!("space: N = {n}, {}, {} (Δt = {dt} h)", 2 * n, 4 * n),
            runs: [0, 1, 2],
            time_strides: [1, 1, 1],
            node_strides: [1, 2, 4],
            in_space: true,
        },
        Sequence {
            label: format!("time: Δt = {dt}, {}, {} h (N = {n})", dt / 2.0, dt / 4.0),
            runs: [0, 3, 4],
            time_strides: [1, 2, 4],
            node_strides: [1, 1, 1],
            in_space: false,
        },
    ];
    let sequences = sequences
        .into_iter()
        .map(|seq| {
            let stopped: Vec<StoppedRun> = seq
                .runs
                .iter()
                .map(|&i| &runs[i])
                .filter_map(|r| {
                    Some(StoppedRun {
                        elements: r.params.domain.elements,
                        dt_hours: r.params.time.dt_hours,
                        error: r.error.as_ref()?.to_string(),
                    })
                })
                .collect();
            let (comparisons, peclet) = if stopped.is_empty() {
                let s = seq.runs.map(|i| &runs[i].series);
                let comparisons = vec![
                    probe(Variable::PhiN, s, seq.time_strides),
                    probe(Variable::Oxygen, s, seq.time_strides),
                    field(Variable::PhiN, s, seq.node_strides),
                    field(Variable::Oxygen, s, seq.node_strides),
                    probe(Variable::WallFlux, s, seq.time_strides),
                    probe(Variable::SupplyFlux, s, seq.time_strides),
                ];
                let peclet = seq
                    .in_space
                    .then(|| seq.runs.map(|i| runs[i].max_oxygen_peclet));
                (comparisons, peclet)
            } else {
                (Vec::new(), None)
            };
            SequenceReport {
                label: seq.label,
                in_space: seq.in_space,
                stopped,
                comparisons,
                peclet,
            }
        })
        .collect();
    Ok(ConvergeReport {
        elements: n,
        dt_hours: dt,
        frame_hours: frame,
        sequences,
        runs: runs.len(),
        wall_s: runs.iter().map(|r| r.wall_s).sum(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_of_synthetic_refinements() {
        // s_h = exact + C h^2 at every time: order 2 in both comparisons.
        let exact: Vec<f64> = (0..=10).map(|k| k as f64).collect();
        let with = |h: f64, stride: usize| -> Vec<f64> {
            (0..=10 * stride)
                .map(|k| k as f64 / stride as f64 + h * h)
                .collect()
        };
        let (a, b, c) = (with(1.0, 1), with(0.5, 2), with(0.25, 4));
        let n = common_rows(&[a.clone(), b.clone(), c.clone()], [1, 2, 4]);
        assert_eq!(n, exact.len());
        let e1 = diff_coarse(&a, &b, 1, 2, n);
        let e2 = diff_coarse(&b, &c, 2, 4, n);
        assert!((order(e1, e2) - 2.0).abs() < 1e-12);
        assert_eq!(common_rows(&[a, vec![0.0], c], [1, 2, 4]), 1);
    }

    #[test]
    fn field_differences_compare_the_coarse_nodes() {
        // Profiles x² + C h² on N = 2, 4, 8: node i of the coarse mesh is node 2i, 4i.
        let prof = |n: usize, c: f64| -> Vec<Vec<f64>> {
            (0..3)
                .map(|k| {
                    (0..=n)
                        .map(|i| (i as f64 / n as f64).powi(2) + k as f64 + c / (n * n) as f64)
                        .collect()
                })
                .collect()
        };
        let (a, b, c) = (prof(2, 1.0), prof(4, 1.0), prof(8, 1.0));
        let e1 = diff_fields(&a, &b, 1, 2, 2);
        let e2 = diff_fields(&b, &c, 2, 4, 2);
        assert!((order(e1, e2) - 2.0).abs() < 1e-12, "{e1} {e2}");
        let flat = Comparison {
            variable: Variable::Oxygen,
            norm: Norm::Field,
            differences: Some([0.0, 1.0]),
        };
        assert_eq!(flat.order(), None);
    }

    /// The report of a short static run: both sequences compared, every order defined and
    /// positive, the Péclet numbers in space only.
    #[test]
    fn a_static_preset_reports_orders_in_space_and_time() {
        let mut base = crate::presets::builtin("static-ic1-kg1-csat")
            .unwrap()
            .params;
        base.time.end_days = 0.125;
        let r = converge("static-ic1-kg1-csat", &base, 2).unwrap();
        assert_eq!(r.runs, 5);
        assert!(!r.stopped());
        assert_eq!(r.sequences.len(), 2);
        assert!(r.sequences[0].peclet.is_some() && r.sequences[1].peclet.is_none());
        for s in &r.sequences {
            assert_eq!(s.comparisons.len(), 6, "{}", s.label);
            for c in &s.comparisons[..4] {
                assert!(c.order().is_some_and(|o| o > 0.5), "{}: {c:?}", s.label);
            }
        }
    }
}
