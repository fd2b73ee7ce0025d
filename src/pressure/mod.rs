//! The incompressibility condition: the pressure Poisson equation (paper eq. 11), its
//! source term, and the linear solvers and preconditioners that solve it.

pub mod incompressibility;
pub mod solver;
pub mod source;
