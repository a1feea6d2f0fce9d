//! What a run will cost before it starts: memory and compute estimates, and the limits
//! above which `poromix check` and the explorer refuse a parameter set
//! (docs/src/commands/check.md).
//!
//! The estimates are upper-end figures measured on the reference machine (2 cores), not
//! promises: a static preset at N = 100 runs some 200 times faster than
//! [`SECONDS_PER_NODE_STEP`].

use crate::Params;
use std::fmt;

/// Resident memory of the solver per node, bytes: `poromix run static-ic1-kg1-csat --set
/// domain.elements=1000000 --set time.end_days=0.125` peaks at 2.57–2.70 GB (state, the
/// last three accepted states of the cubic start, work arrays, output buffers, and the
/// deeper Anderson history of the persistent mixing its third step needs; 1.58 GB for
/// the engine of issue 20, which did not need it there), measured on 2026-12-17.
pub const SOLVER_BYTES_PER_NODE: f64 = 2700.0;

/// Compute per node and step, seconds: the slowest measured, rounded up. Measured on
/// 2026-12-17 (release build, the 2-core development machine): the second and third steps
/// at N = 10⁶ take 16.4 µs per node-step (up to 134 iterations, one step retried with the
/// persistent mixing; 9.7 µs with the engine of issue 20), its first step 2.8 µs;
/// `perfused-ic2-kg2-csat` at N = 100–400 0.8–0.9 µs, `static-ic1-kg1-csat` at N = 100
/// 0.08 µs.
pub const SECONDS_PER_NODE_STEP: f64 = 18e-6;

/// Compute per node and step of a typical run, seconds: what a run takes about. Measured on
/// 2026-12-25 (release build, the 2-core development machine, another build running):
/// 30-day runs of `static-ic1-kg1-csat`, `static-ic2-kg2-csat`, `perfused-ic1-kg2-csat` and
/// `perfused-ic2-kg1-cthr` at N = 1000 and 10 000 took 0.60–1.02 µs per node-step (0.43 to
/// 7.4 s). The limits hold [`SECONDS_PER_NODE_STEP`], the slowest.
pub const TYPICAL_SECONDS_PER_NODE_STEP: f64 = 1.0e-6;

/// The memory above which `check` and the explorer refuse a parameter set, bytes (1 GiB).
pub const MEMORY_LIMIT_BYTES: f64 = 1024.0 * 1024.0 * 1024.0;

/// The estimated compute above which `check` refuses a run, seconds (24 h).
pub const RUN_TIME_LIMIT_S: f64 = 24.0 * 3600.0;

/// The estimated time of one step above which the explorer refuses a parameter set,
/// seconds: its keys act between steps, so a step must stay short.
pub const STEP_TIME_LIMIT_S: f64 = 1.0;

/// The estimated cost of a run of some parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostEstimate {
    /// Mesh nodes, N + 1.
    pub nodes: usize,
    /// Output steps to `time.end_days`, each Δt of the protocol counted from where it
    /// starts ([`crate::model::protocol::steps`]).
    pub steps: u64,
    /// Solver memory, bytes.
    pub memory_bytes: f64,
    /// One step at most, seconds.
    pub step_seconds: f64,
    /// The whole run at most, seconds (what the limits hold).
    pub run_seconds: f64,
    /// The whole run, about, seconds ([`TYPICAL_SECONDS_PER_NODE_STEP`]).
    pub typical_run_seconds: f64,
}

/// What exceeds a limit, with the estimate and the limit.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum OverLimit {
    /// Memory, bytes: (estimate, limit).
    #[error("needs about {} of memory (limit {}); lower domain.elements", bytes(*.0), bytes(*.1))]
    Memory(f64, f64),
    /// The whole run, seconds: (estimate, limit).
    #[error(
        "needs up to {} of compute (limit {}); lower domain.elements or time.end_days, or raise time.dt_hours",
        duration(*.0),
        duration(*.1)
    )]
    RunTime(f64, f64),
    /// One step, seconds: (estimate, limit).
    #[error(
        "each step needs up to {} (limit {} for the explorer); lower domain.elements",
        duration(*.0),
        duration(*.1)
    )]
    StepTime(f64, f64),
}

/// The estimate for valid `p`.
pub fn estimate(p: &Params) -> CostEstimate {
    let nodes = p.domain.elements + 1;
    let steps = crate::model::protocol::steps(p);
    let step_seconds = nodes as f64 * SECONDS_PER_NODE_STEP;
    CostEstimate {
        nodes,
        steps,
        memory_bytes: nodes as f64 * SOLVER_BYTES_PER_NODE,
        step_seconds,
        run_seconds: step_seconds * steps as f64,
        typical_run_seconds: nodes as f64 * TYPICAL_SECONDS_PER_NODE_STEP * steps as f64,
    }
}

impl CostEstimate {
    /// `check`'s verdict: memory and the whole run's compute within their limits.
    pub fn check_run(&self) -> Result<(), OverLimit> {
        if self.memory_bytes > MEMORY_LIMIT_BYTES {
            return Err(OverLimit::Memory(self.memory_bytes, MEMORY_LIMIT_BYTES));
        }
        if self.run_seconds > RUN_TIME_LIMIT_S {
            return Err(OverLimit::RunTime(self.run_seconds, RUN_TIME_LIMIT_S));
        }
        Ok(())
    }

    /// The explorer's verdict, given what it keeps beside the solver (bytes): memory and
    /// one step's compute within their limits (its runs go step by step and can be left
    /// at any time, so their length is not limited).
    pub fn check_interactive(&self, extra_bytes: f64) -> Result<(), OverLimit> {
        let memory = self.memory_bytes + extra_bytes;
        if memory > MEMORY_LIMIT_BYTES {
            return Err(OverLimit::Memory(memory, MEMORY_LIMIT_BYTES));
        }
        if self.step_seconds > STEP_TIME_LIMIT_S {
            return Err(OverLimit::StepTime(self.step_seconds, STEP_TIME_LIMIT_S));
        }
        Ok(())
    }
}

impl fmt::Display for CostEstimate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} nodes × {} steps: about {} of memory, about {} of compute (up to {}, {} per step)",
            self.nodes,
            self.steps,
            bytes(self.memory_bytes),
            duration(self.typical_run_seconds),
            duration(self.run_seconds),
            duration(self.step_seconds)
        )
    }
}

/// Bytes in MB or GB, three significant digits.
fn bytes(b: f64) -> String {
    if b >= 1e9 {
        format!("{:.3} GB", b / 1e9)
    } else {
        format!("{:.3} MB", b / 1e6)
    }
}

/// Seconds as ms, s, min, h or days.
fn duration(s: f64) -> String {
    if s < 1.0 {
        format!("{:.3} ms", s * 1e3)
    } else if s < 120.0 {
        format!("{s:.3} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else if s < 172_800.0 {
        format!("{:.1} h", s / 3600.0)
    } else {
        format!("{:.1} days", s / 86_400.0)
    }
}

/// Most rows the explorer's history keeps before thinning them by two.
pub const HISTORY_ROWS: usize = 4096;

/// Most nodes a row of the explorer's heatmap keeps: a finer mesh's row keeps nodes evenly
/// spread over it, both ends included, so the history's memory does not grow with N (a
/// terminal shows at most a few hundred pixel rows).
pub const HISTORY_ROW_NODES: usize = 513;

/// Fields a row of the explorer's history keeps at each of its nodes (`f32` each).
pub const HISTORY_FIELDS: usize = 9;

/// Curves over time the explorer's history keeps (`f64` each): the probe's series, its
/// time and ξ's share at the probe.
pub const HISTORY_CURVES: usize = 9;

/// Bytes of snapshot data per node (12 `f64` fields and ξ).
const SNAPSHOT_BYTES_PER_NODE: f64 = 12.0 * 8.0 + 1.0;

/// Snapshots alive at once in the explorer: the bounded channel's 4, the one being sent,
/// the app's latest.
const SNAPSHOTS_IN_FLIGHT: f64 = 6.0;

/// What the explorer keeps beside the solver for a mesh of `nodes` nodes, bytes at most:
/// the snapshots in flight and a full history (rows of [`HISTORY_ROW_NODES`] at most, the
/// curves, the last kept cumulative anisotropic times).
pub fn explorer_bytes(nodes: usize) -> f64 {
    let rows = (HISTORY_ROWS + 1) as f64;
    let kept_nodes = nodes.min(HISTORY_ROW_NODES) as f64;
    let heatmap = rows * HISTORY_FIELDS as f64 * kept_nodes * 4.0;
    let curves = rows * HISTORY_CURVES as f64 * 8.0;
    let cumulative = kept_nodes * 8.0;
    SNAPSHOTS_IN_FLIGHT * SNAPSHOT_BYTES_PER_NODE * nodes as f64 + heatmap + curves + cumulative
}

/// Why the explorer will not run some parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Refusal {
    /// Out of range ([`Params::validate`]).
    #[error("invalid: {0}")]
    Invalid(crate::model::schema::ParamError),
    /// Valid, but over the explorer's memory or per-step limits.
    #[error("too costly: {0}")]
    TooCostly(OverLimit),
}

/// Whether the explorer runs `params`: valid, and within the limits with what the explorer
/// keeps beside the solver ([`explorer_bytes`]). A lesson's scenes are held to it too.
pub fn refusal(params: &Params) -> Option<Refusal> {
    if let Err(e) = params.validate() {
        return Some(Refusal::Invalid(e));
    }
    let extra = explorer_bytes(params.domain.elements + 1);
    estimate(params)
        .check_interactive(extra)
        .err()
        .map(Refusal::TooCostly)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(elements: usize, end_days: f64) -> Params {
        let mut p = Params::default();
        p.domain.elements = elements;
        p.time.end_days = end_days;
        p.validate().unwrap();
        p
    }

    #[test]
    fn the_scenarios_are_within_every_limit() {
        let e = estimate(&with(100, 30.0));
        assert_eq!((e.nodes, e.steps), (101, 720));
        assert!(e.check_run().is_ok() && e.check_interactive(0.0).is_ok());
    }

    #[test]
    fn a_large_mesh_is_refused_for_memory_and_its_steps() {
        let e = estimate(&with(1_000_000, 1.0));
        assert!(matches!(e.check_run(), Err(OverLimit::Memory(..))));
        // The 819 200 elements: 2.2 GB.
        let e = estimate(&with(819_200, 1.0));
        let refused = e.check_interactive(0.0).unwrap_err();
        assert!(matches!(refused, OverLimit::Memory(..)), "{refused}");
        assert!(refused.to_string().contains("2.212 GB"), "{refused}");
        // 100 000 fit in memory but a step would take up to 1.8 s; 50 000 are accepted.
        let e = estimate(&with(100_000, 1.0));
        assert!(e.check_run().is_ok());
        assert!(matches!(
            e.check_interactive(0.0),
            Err(OverLimit::StepTime(..))
        ));
        assert!(estimate(&with(50_000, 1.0)).check_interactive(0.0).is_ok());
        // What the explorer keeps beside the solver counts.
        let e = estimate(&with(1000, 1.0));
        assert!(e.check_interactive(0.0).is_ok());
        assert!(e.check_interactive(MEMORY_LIMIT_BYTES).is_err());
    }

    #[test]
    fn long_runs_are_refused_by_check_only() {
        // 10⁷ steps (the most `validate` allows) at N = 1000: 1.8e5 s, 2.1 days > 24 h.
        let e = estimate(&with(1000, 10_000_000.0 / 24.0));
        assert_eq!(e.steps, 10_000_000);
        assert!(matches!(e.check_run(), Err(OverLimit::RunTime(..))));
        assert!(e.check_interactive(0.0).is_ok());
        let text = e.check_run().unwrap_err().to_string();
        assert!(
            text.contains("2.1 days") && text.contains("limit 24.0 h"),
            "{text}"
        );
    }

    /// The steps of a protocol that changes Δt are those the run takes, and its compute is
    /// held to the same limit as the same Δt given for the whole run.
    #[test]
    fn a_protocols_steps_are_counted() {
        use crate::model::protocol::add_step;
        let dt = |day: f64, hours: f64, elements: usize| {
            let mut p = with(elements, 30.0);
            add_step(
                &mut p.protocol,
                day,
                [("time.dt_hours".to_string(), toml::Value::Float(hours))],
            );
            p.validate().unwrap();
            p
        };
        // From day 1 at 0.5 h: 24 steps, then 29 days × 48.
        assert_eq!(estimate(&dt(1.0, 0.5, 100)).steps, 24 + 29 * 48);
        assert_eq!(
            estimate(&dt(1.0, 5.0, 100)).steps,
            24 + (29.0f64 * 24.0 / 5.0).ceil() as u64
        );
        // The count is the run's.
        for hours in [0.5, 5.0] {
            let mut p = dt(1.0, hours, 10);
            p.domain.elements = 10;
            let mut sim = crate::Simulation::new(p.clone()).unwrap();
            sim.run_to_end().unwrap();
            assert_eq!(sim.steps(), estimate(&p).steps, "Δt = {hours} h from day 1");
        }
        // About 72 000 steps of 1.8 s at N = 1e5: over the 24 h limit, as with --set.
        let e = estimate(&dt(0.01, 0.01, 100_000));
        assert!(matches!(e.check_run(), Err(OverLimit::RunTime(..))), "{e}");
    }

    #[test]
    fn estimates_read_in_units() {
        let e = estimate(&with(100, 30.0));
        assert_eq!(
            e.to_string(),
            "101 nodes × 720 steps: about 0.273 MB of memory, about 72.720 ms of compute (up to 1.309 s, 1.818 ms per step)"
        );
    }
}
