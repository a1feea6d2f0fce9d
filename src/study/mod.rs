//! Studies of whole runs, headless: the run driver with its recorders ([`runner`]), the
//! probe series and field frames of a run ([`series`]), the paper's claims checked on the
//! sixteen scenarios ([`claims`]), the report and its figures ([`report`]), and the run's
//! files, written atomically ([`output`]). Needs no terminal and no command line.

pub mod claims;
pub mod output;
pub mod report;
pub mod runner;
pub mod series;
