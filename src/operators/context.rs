//! What every particle operator reads: positions, the neighbour list and the lattice
//! constants, passed as one context.

use crate::operators::kernel::LatticeConstants;
use crate::operators::neighbors::NeighborList;
use crate::space::Vector;

/// The read-only inputs of the particle operators (paper eqs. 3–7), checked to be
/// consistent by [`OperatorContext::new`]: every operator can then index the positions
/// and neighbour rows it reads without panicking.
#[derive(Clone, Copy, Debug)]
pub struct OperatorContext<'a, V: Vector> {
    pub(crate) positions: &'a [V],
    pub(crate) neighbors: &'a NeighborList,
    pub(crate) lattice: LatticeConstants,
    pub(crate) lattice_lap: LatticeConstants,
    pub(crate) pressure_particles: usize,
}

/// Why an [`OperatorContext`] is inconsistent.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ContextError {
    /// More pressure particles than positions.
    #[error("{pressure_particles} pressure particles, but only {positions} positions")]
    PressureParticles {
        /// Pressure particles asked for.
        pressure_particles: usize,
        /// Positions given.
        positions: usize,
    },
    /// The neighbour list has fewer rows than there are pressure particles (every
    /// pressure particle's row is read), or more rows than positions.
    #[error(
        "the neighbour list has {rows} rows for {pressure_particles} pressure particles and {positions} positions"
    )]
    Rows {
        /// Rows of the neighbour list.
        rows: usize,
        /// Pressure particles.
        pressure_particles: usize,
        /// Positions.
        positions: usize,
    },
    /// A neighbour index beyond the positions (a list built for other particles).
    #[error("row {row} lists neighbour {j}, beyond the {positions} positions")]
    Neighbor {
        /// The row.
        row: usize,
        /// The neighbour's index.
        j: usize,
        /// Positions.
        positions: usize,
    },
    /// A lattice constant is not finite and positive.
    #[error("lattice constant {name} = {value} must be finite and > 0")]
    Lattice {
        /// Which constant.
        name: &'static str,
        /// Its value.
        value: f64,
    },
}

impl<'a, V: Vector> OperatorContext<'a, V> {
    /// A context over `positions` (all particles: fluid, wall, dummy) and their neighbour
    /// lists, with the lattice constants of the number-density radius rₑ (`lattice`) and
    /// of the Laplacian radius (`lattice_lap`); particles `0..pressure_particles` carry a
    /// pressure (fluid and wall), the rest are dummy particles.
    ///
    /// # Errors
    ///
    /// A [`ContextError`] when the pieces do not fit together: more pressure particles
    /// than positions, a neighbour list with fewer rows than pressure particles or more
    /// than positions, a neighbour index beyond the positions, or a lattice constant that
    /// is not finite and positive.
    pub fn new(
        positions: &'a [V],
        neighbors: &'a NeighborList,
        lattice: LatticeConstants,
        lattice_lap: LatticeConstants,
        pressure_particles: usize,
    ) -> Result<Self, ContextError> {
        let n = positions.len();
        if pressure_particles > n {
            return Err(ContextError::PressureParticles {
                pressure_particles,
                positions: n,
            });
        }
        if neighbors.rows() < pressure_particles || neighbors.rows() > n {
            return Err(ContextError::Rows {
                rows: neighbors.rows(),
                pressure_particles,
                positions: n,
            });
        }
        for row in 0..neighbors.rows() {
            if let Some(nb) = neighbors.of(row).iter().find(|nb| nb.j as usize >= n) {
                return Err(ContextError::Neighbor {
                    row,
                    j: nb.j as usize,
                    positions: n,
                });
            }
        }
        if let Some((name, value)) = LatticeConstants::first_invalid(&lattice, &lattice_lap) {
            return Err(ContextError::Lattice { name, value });
        }
        Ok(Self {
            positions,
            neighbors,
            lattice,
            lattice_lap,
            pressure_particles,
        })
    }

    /// Particle positions rᵢ (all particles, fluid, wall and dummy).
    #[inline]
    pub fn positions(&self) -> &'a [V] {
        self.positions
    }

    /// Neighbour lists of the particles that own a row.
    #[inline]
    pub fn neighbors(&self) -> &'a NeighborList {
        self.neighbors
    }

    /// Lattice constants for the number-density and gradient radius rₑ.
    #[inline]
    pub fn lattice(&self) -> LatticeConstants {
        self.lattice
    }

    /// Lattice constants for the Laplacian radius rₑ,ₗₐₚ.
    #[inline]
    pub fn lattice_laplacian(&self) -> LatticeConstants {
        self.lattice_lap
    }

    /// Particles `0..pressure_particles` carry a pressure (fluid and wall).
    #[inline]
    pub fn pressure_particles(&self) -> usize {
        self.pressure_particles
    }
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
