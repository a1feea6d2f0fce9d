//! The physics: parameters (MODEL.md §4) and constitutive laws (MODEL.md §2).

pub mod laws;
pub mod measurements;
pub mod overrides;
pub mod params;
pub mod protocol;
pub mod schema;
pub mod statement;
pub mod units;

pub use laws::GrowthLaw;
pub use params::Params;
