//! The reports: what the studies' results become as Markdown pages, SVG figures and
//! tables. [`reproduce`]: `poromix reproduce`'s REPORT.md with its probe curves and
//! kymographs; [`viscosity`]: its visco-elastic comparison; [`reproduction`]: the runs and
//! the set that `reproduce` writes; [`steady`]: what `poromix
//! steady` prints and writes; [`sensitivity`]: a sensitivity study's charts and
//! SENSITIVITY.md.

pub mod figures;
pub mod fit;
pub mod reproduce;
pub mod reproduction;
pub mod sensitivity;
pub mod steady;
pub mod viscosity;
