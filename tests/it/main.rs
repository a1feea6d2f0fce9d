//! The integration tests, as one binary: each module is one former `tests/*.rs` file, so
//! the crate is linked into a test executable once instead of once per file. The explorer on
//! a pseudo-terminal stays apart (`tests/terminal.rs`): its descriptors must not leak into the
//! commands the other tests spawn in parallel.

mod architecture;
mod cli;
mod common;
mod datapackage;
mod docs;
mod engine_verification;
mod explorer;
mod figures;
mod finite_strain;
mod fit;
mod golden;
mod outcome_days;
mod paper_claims;
mod protocol;
mod robustness;
mod steady;
mod studies;
mod time_scheme;
mod unchanged;
mod viscoelastic;
