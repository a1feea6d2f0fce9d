//! Global sensitivity of a run's outcomes to its parameters (see [`report`]).

pub mod report;

pub use report::*;
