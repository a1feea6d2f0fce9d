//! poromix: a poroelastic mixture model of engineered cartilage growth in a bioreactor
//! (Lelli, Sacco, Causin, Raimondi, Part II), solved in 1D as specified in MODEL.md.
//!
//! MODEL.md is the book's model page, `docs/src/MODEL.md`: the doc comments' "MODEL.md §n"
//! and "§n" name its sections (a test checks that each one cited exists). The rest of the
//! book (`docs/src/SUMMARY.md`) has a page per command, the parameters and every output.
//!
//! - [`model`]: parameters (CGS) and constitutive laws;
//! - [`numerics`]: mesh, Bernoulli/Scharfetter–Gummel, linear solvers;
//! - [`sim`]: the fixed-point stepper, snapshots, and the run driver with its observers;
//! - [`artifacts`]: every file poromix reads or writes: names, the typed summary, the
//!   atomic commit of a set, the folder locks;
//! - [`plot`]: the SVG figures' toolkit: the document writer, frame, axes and ticks, colour
//!   map, number formats;
//! - [`study`]: whole runs headless: the recorders, the series, the outcomes, the paper's
//!   claims, sweeps and orders of convergence;
//! - [`stats`]: global sensitivity of the outcomes (Morris and Sobol designs and indices);
//! - [`analysis`]: the homogeneous steady states, their stability and continuation;
//! - [`report`]: the reports: REPORT.md, SENSITIVITY.md, the steady states' tables and
//!   every report figure;
//! - [`presets`] and [`model::schema`]: the embedded scenarios and every parameter's declaration;
//! - [`explorer`]: the live terminal UI over a running simulation (feature `tui`);
//! - [`cli`]: the command line (feature `cli`).
//!
//! The core knows nothing of terminals or threads and is deterministic. Both features are
//! on by default; `poromix = { version = "0.1", default-features = false }` gives the model,
//! the numerics, the simulation and the study layer without clap, ratatui or crossterm:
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

pub mod analysis;
pub mod artifacts;
#[cfg(feature = "cli")]
pub mod cli;
#[cfg(feature = "tui")]
pub mod explorer;
pub mod lesson;
pub mod model;
pub mod numerics;
pub mod plot;
pub mod presets;
pub mod report;
pub mod sim;
pub mod stats;
pub mod study;

pub use model::Params;
pub use sim::{Simulation, Snapshot, SolverError, StepReport};
