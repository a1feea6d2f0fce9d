//! Why the solver stopped: a typed error naming the time, the place and the cause.

use std::fmt;

/// The physical or numerical cause of a stop.
#[derive(Debug, Clone, PartialEq)]
pub enum Cause {
    /// The fixed point did not reach `solver.tol` within `solver.max_iter` iterations,
    /// even with Δt halved `solver.max_halvings` times.
    NotConverged {
        iterations: usize,
        increment: f64,
        dt_s: f64,
    },
    /// A field became NaN or infinite.
    NonFinite { field: &'static str },
    /// A concentration or volume fraction became negative.
    Negative { field: &'static str, value: f64 },
    /// The solid fills the pore space: φ_s ≥ 1, so φ_fl ≤ 0 and K(φ_fl) is meaningless.
    PoresClosed { phi_fl: f64 },
    /// The (u, p) linear system is singular.
    Singular { detail: String },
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
            Cause::Singular { detail } => write!(f, "{detail}"),
        }
    }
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
    pub cause: Cause,
}

impl fmt::Display for SolverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "solver stopped at t = {:.4} days, x = {:.4} cm (node {}): {}",
            self.t_days, self.x_cm, self.node, self.cause
        )
    }
}

impl std::error::Error for SolverError {}
