//! poromix: a poroelastic mixture model of engineered cartilage growth in a bioreactor
//! (Lelli, Sacco, Causin, Raimondi, Part II), solved in 1D as specified in MODEL.md.
//!
//! - [`model`]: parameters (CGS) and constitutive laws;
//! - [`numerics`]: mesh, Bernoulli/Scharfetter–Gummel, linear solvers;
//! - [`sim`]: the fixed-point stepper and snapshots;
//! - [`explorer`]: the live terminal UI over a running simulation.
//!
//! The core knows nothing of terminals or threads and is deterministic.

// Stencil loops read several arrays at i, i − 1 and i + 1; index loops say that best.
#![allow(clippy::needless_range_loop)]

pub mod claims;
pub mod cli;
pub mod explorer;
pub mod model;
pub mod numerics;
pub mod output;
pub mod presets;
pub mod report;
pub mod schema;
pub mod series;
pub mod sim;

pub use model::Params;
pub use sim::{Simulation, Snapshot, SolverError, StepReport};
