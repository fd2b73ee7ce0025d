//! What every particle operator reads: positions, the neighbour list and the lattice
//! constants, passed as one context.

use crate::kernel::LatticeConstants;
use crate::neighbors::NeighborList;
use crate::space::Vector;

/// The read-only inputs of the particle operators (SPEC §3).
#[derive(Clone, Copy, Debug)]
pub struct OperatorContext<'a, V: Vector> {
    /// Particle positions rᵢ (all particles, fluid, wall and dummy).
    pub positions: &'a [V],
    /// Neighbour lists of the particles that own a row.
    pub neighbors: &'a NeighborList,
    /// Lattice constants for the number-density and gradient radius rₑ.
    pub lattice: LatticeConstants,
    /// Lattice constants for the Laplacian radius rₑ,ₗₐₚ.
    pub lattice_lap: LatticeConstants,
    /// Particles `0..pressure_particles` carry a pressure (fluid and wall); the rest are
    /// dummy particles, which count in the number density only.
    pub pressure_particles: usize,
}

impl<V: Vector> OperatorContext<'_, V> {
    /// The number of space dimensions d as a float.
    #[inline]
    pub fn dim(&self) -> f64 {
        V::DIM as f64
    }

    /// Whether particle `j` carries a pressure (is a fluid or wall particle).
    #[inline]
    pub fn has_pressure(&self, j: usize) -> bool {
        j < self.pressure_particles
    }
}
