//! Numerics of MODEL.md §6: the uniform mesh, the Bernoulli function and the
//! Scharfetter–Gummel finite volumes, tridiagonal solves, the P1–P1 (u, p) system and
//! the Runge–Kutta integration of ODEs.

pub mod anderson;
pub mod bernoulli;
pub mod mesh;
pub mod ode;
pub mod poro;
pub mod sg;
pub mod tridiag;

pub use bernoulli::bernoulli;
pub use mesh::Mesh;
