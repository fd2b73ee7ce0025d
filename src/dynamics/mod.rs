//! Bodies that move: prescribed [`Motion`] of boundaries and obstacles (a piston wave
//! maker, a gate that opens), and the moving bodies of a run, placed at each step's
//! time before the fluid moves (stage 0 of [`Simulation::step`](crate::Simulation::step)).

pub(crate) mod body;
pub mod motion;

pub(crate) use body::{Bodies, MovingBody};
pub use motion::{Kinematics, Motion, MotionError, SolitaryPiston, Table};
