//! Why a simulation could not start ([`SetupError`]) or stopped ([`SolverError`]: a typed
//! error naming the time, the place and the cause).

use crate::model::params::LinearSolver;
use crate::model::schema::ParamError;
use std::fmt;

/// Why [`crate::Simulation::new`] refused to start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetupError {
    /// A parameter is out of range.
    #[error(transparent)]
    Invalid(#[from] ParamError),
    /// The chosen (u, p) solver cannot factor the initial system.
    #[error("the {solver:?} (u, p) solver cannot be set up: {cause}")]
    LinearSolver {
        /// The solver chosen.
        solver: LinearSolver,
        /// Why it failed.
        cause: Cause,
    },
}

/// Why a running simulation cannot take another protocol
/// ([`crate::Simulation::adopt_protocol`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProtocolError {
    /// The parameters with the new protocol are not valid.
    #[error(transparent)]
    Invalid(#[from] ParamError),
    /// Something besides the protocol differs from the running parameters.
    #[error("only the protocol may differ from the running parameters")]
    NotOnlyTheProtocol,
    /// A step already applied was changed or removed.
    #[error("the {0} protocol steps already applied must stay as they were")]
    PastChanged(usize),
    /// The first step not yet applied is due before the current time.
    #[error("protocol step {step} (day {day}) is before the current time, day {now}")]
    BeforeNow {
        /// The step, from 1.
        step: usize,
        /// Its day.
        day: f64,
        /// The current time, days.
        now: f64,
    },
}

/// The physical or numerical cause of a stop.
#[derive(Debug, Clone, PartialEq)]
pub enum Cause {
    /// The fixed point did not reach `solver.tol` within `solver.max_iter` iterations,
    /// even with Δt halved `solver.max_halvings` times.
    NotConverged {
        /// Iterations of the last attempt.
        iterations: usize,
        /// Relative increment of its last iteration.
        increment: f64,
        /// The substep it ended with, s.
        dt_s: f64,
    },
    /// A field became NaN or infinite.
    NonFinite {
        /// Which field.
        field: &'static str,
    },
    /// A concentration or volume fraction became negative.
    Negative {
        /// Which field.
        field: &'static str,
        /// Its most negative value.
        value: f64,
    },
    /// A converged state whose solid fills the pore space: φ_s ≥ 1, so φ_fl ≤ 0 and
    /// K(φ_fl) is meaningless.
    PoresClosed {
        /// The fluid fraction there.
        phi_fl: f64,
    },
    /// An iterate of the fixed point (not a converged state) left the admissible set:
    /// φ_fl ≤ 0 in an element, so the iteration diverged.
    IterateLeftPores {
        /// The fluid fraction of the iterate there.
        phi_fl: f64,
    },
    /// No solid is left in an element (φ_s below 1e-12: every cell died and the matrix
    /// degraded), so K(φ_fl → 1) diverges and the mechanics are undefined.
    SolidVanished,
    /// The (u, p) linear system is singular.
    Singular {
        /// What broke down, and where.
        detail: String,
    },
}

impl fmt::Display for Cause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Cause::NotConverged {
                iterations,
                increment,
                dt_s,
            } => write!(
                f,
                "fixed point did not converge ({iterations} iterations, last relative increment {increment:.3e}, smallest Δt {:.3} h)",
                dt_s / 3600.0
            ),
            Cause::NonFinite { field } => write!(f, "{field} became non-finite"),
            Cause::Negative { field, value } => write!(f, "{field} became negative ({value:.3e})"),
            Cause::PoresClosed { phi_fl } => write!(
                f,
                "the pores closed: fluid fraction φ_fl = {phi_fl:.3e} ≤ 0 (solid fills the construct)"
            ),
            Cause::IterateLeftPores { phi_fl } => write!(
                f,
                "the fixed point diverged: an iterate reached φ_fl = {phi_fl:.3e} ≤ 0"
            ),
            Cause::SolidVanished => write!(
                f,
                "the solid vanished: no cells or matrix are left (φ_s < 1e-12), so the permeability diverges"
            ),
            Cause::Singular { detail } => write!(f, "{detail}"),
        }
    }
}

/// The physical state the solver stopped in: the smallest fluid fraction of the last
/// accepted state and what it does to the permeability (MODEL.md §8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoreState {
    /// min φ_fl over the nodes.
    pub min_phi_fl: f64,
    /// Where that minimum is, cm.
    pub x_cm: f64,
    /// K(min φ_fl) / K(initial φ_fl there): how far the permeability has collapsed.
    pub permeability_ratio: f64,
}

/// The solver stopped: when (simulated time at the start of the failed step), where and why.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverError {
    /// Simulated time of the last accepted state, days.
    pub t_days: f64,
    /// Node where the problem is largest.
    pub node: usize,
    /// Its position, cm.
    pub x_cm: f64,
    /// Why.
    pub cause: Cause,
    /// The pores of the last accepted state.
    pub pores: PoreState,
    /// The setting that would help, when one is known: what to change, as a sentence
    /// that names the key and its value.
    pub hint: Option<&'static str>,
}

/// A small-strain run that stopped after reaching strains of order 1 (MODEL.md §8).
pub const HINT_FINITE_STRAIN: &str = "the small-strain model has no equilibrium at strains of order 1 (MODEL.md §8); mechanics.kinematics = \"finite\" (`--set mechanics.kinematics=finite`) is valid there";
/// A fixed point with implicit switches that did not converge (MODEL.md §6.5).
pub(crate) const HINT_LAGGED_SWITCHES: &str = "with solver.switch_timing = \"implicit\" a step may have no or several fixed points where the isotropy switch sits at its threshold; solver.switch_timing = \"lagged\" (`--set solver.switch_timing=lagged`) gives every step one (MODEL.md §6.5)";
/// The plain fixed point that did not converge.
pub(crate) const HINT_ANDERSON: &str = "the plain fixed point converges slowly where the permeability collapses (MODEL.md §8); solver.acceleration = \"anderson\" (`--set solver.acceleration=anderson`) often carries it";

impl fmt::Display for SolverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "solver stopped at t = {:.4} days, x = {:.4} cm (node {}): {}",
            self.t_days, self.x_cm, self.node, self.cause
        )?;
        let p = &self.pores;
        if p.min_phi_fl < 0.2 {
            write!(
                f,
                "; the pores are nearly closed: φ_fl = {:.3} at x = {:.4} cm, permeability down to {:.1e} of its initial value there (MODEL.md §8)",
                p.min_phi_fl, p.x_cm, p.permeability_ratio
            )?;
        }
        if let Some(hint) = self.hint {
            write!(f, "; what may help: {hint}")?;
        }
        Ok(())
    }
}

impl std::error::Error for SolverError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_message_names_time_place_cause_and_the_pores() {
        let mut e = SolverError {
            t_days: 28.3,
            node: 43,
            x_cm: 0.043,
            cause: Cause::IterateLeftPores { phi_fl: -2e-3 },
            pores: PoreState {
                min_phi_fl: 0.06,
                x_cm: 0.0,
                permeability_ratio: 3e-5,
            },
            hint: None,
        };
        let text = e.to_string();
        for needle in [
            "t = 28.3000 days",
            "x = 0.0430 cm",
            "diverged",
            "nearly closed",
            "3.0e-5",
        ] {
            assert!(text.contains(needle), "{needle}: {text}");
        }
        e.pores.min_phi_fl = 0.9;
        assert!(!e.to_string().contains("nearly closed"));
        assert!(!e.to_string().contains("what may help"));
        e.hint = Some(HINT_FINITE_STRAIN);
        assert!(
            e.to_string()
                .ends_with("what may help: the small-strain model has no equilibrium at strains of order 1 (MODEL.md §8); mechanics.kinematics = \"finite\" (`--set mechanics.kinematics=finite`) is valid there")
        );
    }
}
