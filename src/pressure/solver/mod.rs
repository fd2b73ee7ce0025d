//! Solving the pressure system A P = b.
//!
//! Two small traits make the solve open to other crates: a [`LinearSolver`] takes the
//! assembled [`PressureSystem`](crate::pressure::incompressibility::PressureSystem) and returns P; a
//! [`Preconditioner`] is the M⁻¹ that the built-in [`ConjugateGradient`] applies. Built in:
//! the deterministic parallel [`ConjugateGradient`] with the [`Multigrid`] (default),
//! [`Jacobi`] or [`Identity`] preconditioner, and the exact sparse [`Cholesky`] of faer.

mod cholesky;
mod interface;
mod multigrid;
mod pcg;
mod preconditioner;
mod reduction;

pub use cholesky::Cholesky;
pub use interface::{LinearSolver, Preconditioner, SolveFailure, SolveReport};
pub use multigrid::{Cycle, Multigrid, MultigridParams};
pub use pcg::{CgParams, ConjugateGradient};
pub use preconditioner::{Identity, Jacobi};

pub(crate) use reduction::{sparse_dot, update_sum};
