//! poromix: a poroelastic mixture model of engineered cartilage growth in a bioreactor
//! (Lelli, Sacco, Causin, Raimondi, Part II), solved in 1D as specified in MODEL.md.
//!
//! - [`model`]: parameters (CGS) and constitutive laws;
//! - [`numerics`]: mesh, Bernoulli/Scharfetter–Gummel, linear solvers;
//! - [`sim`]: the fixed-point stepper and snapshots;
//! - [`explorer`]: the live terminal UI over a running simulation (feature `tui`);
//! - [`cli`]: the command line and its run driver (feature `cli`).
//!
//! The core knows nothing of terminals or threads and is deterministic. Both features are
//! on by default; `poromix = { version = "0.1", default-features = false }` gives the model,
//! the numerics, the simulation, presets, claims and reports without clap, ratatui or
//! crossterm:
//!
//! ```no_run
//! use poromix::{presets, Simulation};
//!
//! let params = presets::builtin("static-ic1-kg2-csat").unwrap().params;
//! let mut sim = Simulation::new(params)?;
//! sim.run_to_end()?;
//! println!("φ_n at x = L/2 on day 30: {}", sim.probe().phi[0]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

// Stencil loops read several arrays at i, i − 1 and i + 1; index loops say that best.
#![allow(clippy::needless_range_loop)]

pub mod claims;
#[cfg(feature = "cli")]
pub mod cli;
#[cfg(feature = "tui")]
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
