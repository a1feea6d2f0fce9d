//! Homogeneous steady states of the model and their stability (see [`continuation`]).

pub mod continuation;

pub use continuation::*;
