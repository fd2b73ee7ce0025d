//! The scene: shapes and their signed distances (built-in, from triangle meshes in 3D and
//! polygons in 2D), filling them with fluid, wall and dummy
//! particles on the lattice, named obstacles, and the no-penetration guard at solid walls.

mod filling;
pub mod geometry;
mod hierarchy;
pub mod mesh;
pub mod obstacle;
pub(crate) mod penetration;
pub mod polygon;
mod terrain;

pub use filling::{FluidOverlap, FluidReport, SceneReport, SolidReport};
pub(crate) use filling::{Movement, ObstacleParticles, Solid, fill, owned, solid_distance};
