//! Global sensitivity of a run's [outcomes](crate::study::outcomes) to its parameters
//! (the paper's "Future perspectives": which parameters decide the culture's fate).
//!
//! A [`Design`] is the whole study: the base parameters, the varied [`Factor`]s with
//! their ranges, the method ([`Method::Sobol`]: Saltelli sampling, Saltelli's first-order
//! and Jansen's total estimators, optionally the second-order indices; [`Method::Morris`]:
//! elementary effects), the sample count and the seed. Its points
//! ([`Design::points`], from [`gsa`]) are deterministic, so a design saved
//! as `design.json` is the same study on any machine: slices of its rows can run
//! elsewhere and be merged ([`Samples`]).
//!
//! `samples.csv` has one row per run (its row number, the parameter values, the
//! [outcomes](crate::study::outcomes::OUTCOMES), the time reached and the stop), appended
//! as runs finish; [`Samples::read`] keeps the complete rows of a killed study. From the
//! rows, [`indices::indices`] computes every outcome's indices, [`indices::indices_csv`],
//! [`crate::report::sensitivity::chart_svg`] and [`crate::report::sensitivity::markdown`]
//! write them.
//!
//! The parts: [`design`] (factors, method, design), [`runs`] (the plan of its rows),
//! [`samples`] (the rows), [`indices`] and [`gsa`] (the sampling plans and estimators).

pub mod design;
pub mod fit;
pub mod gsa;
pub mod indices;
pub mod runs;
pub mod samples;
#[cfg(test)]
mod tests;

pub use design::{DESIGN_VERSION, Design, Factor, Method, parse_factor};
pub use samples::Samples;
