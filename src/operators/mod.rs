//! The particle interaction models, at the ground of the crate: the kernel and its
//! lattice constants, the neighbour search, and the operators built on them (number
//! density, gradient, Laplacian, divergence, free surface, viscosity, shifting). Each reads one
//! [`OperatorContext`].

pub mod context;
pub mod divergence;
pub mod free_surface;
pub mod gradient;
pub mod kernel;
pub mod laplacian;
pub mod neighbors;
pub mod number_density;
pub mod shifting;
pub mod viscosity;

pub use context::{ContextError, OperatorContext};
