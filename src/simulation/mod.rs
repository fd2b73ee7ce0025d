//! The simulation at the top of the crate: its parameters, its builder, its state and the
//! semi-implicit time step (paper eqs. 8–12), and the hooks a user can run inside a step.

pub mod builder;
pub mod hooks;
mod info;
mod memory_order;
pub mod params;
mod state;
mod step;

pub use builder::SimulationBuilder;
pub use info::{ParticleKind, StageTimes, StepInfo};
pub use state::Simulation;
