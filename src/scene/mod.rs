//! The scene: shapes and their signed distances, filling them with fluid, wall and dummy
//! particles on the lattice, named obstacles, and the no-penetration guard at solid walls.

mod filling;
pub mod geometry;
pub mod mesh;
pub mod obstacle;
pub(crate) mod penetration;

pub use filling::{FluidOverlap, FluidReport, SceneReport, SolidReport};
pub(crate) use filling::{Movement, ObstacleParticles, Solid, fill, owned, solid_distance};
