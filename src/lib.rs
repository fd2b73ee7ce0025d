//! # mps — Moving Particle Semi-implicit simulation of violent free-surface flow
//!
//! `mps` simulates incompressible free-surface flow — dam breaks, bores, wave impact on
//! structures — with the MPS method of Koshizuka & Oka (1996), following the formulation of
//! Kim, Jung, Lee, Hwang & Park (2007). One code path serves 2D (`glam::DVec2`) and 3D
//! (`glam::DVec3`).
//!
//! "Paper eq. n" in these docs is equation n of Kim et al. (2007), the MPS formulation
//! the crate follows (the standard one of Koshizuka & Oka 1996: number density eq. 4,
//! gradient eq. 5, Laplacian eq. 6, explicit stage eq. 8, pressure Poisson equation
//! eq. 11, correction eq. 12); other methods are cited by author and year where they are
//! used.
//!
//! ## A tour, from the ground up
//!
//! The modules are layered; each uses only those above it in this list.
//!
//! * [`space`]: the [`Vector`] trait over `DVec2` and `DVec3`, one code path for 2D and 3D.
//! * [`operators`]: the particle interaction models.
//!   [`kernel`] (w(r) = rₑ/r − 1 and the lattice constants n⁰, λ),
//!   [`neighbors`] (the cell grid and the neighbour list shared by
//!   every operator), [`number_density`],
//!   [`gradient`] (minimum-pressure, plain or CMPS form),
//!   [`laplacian`], [`divergence`],
//!   [`free_surface`] (n* < β n⁰ marks the Dirichlet particles) and
//!   [`viscosity`] (ν∇²u with a mirrored no-slip wall).
//! * [`pressure`]: the pressure Poisson equation
//!   ([`incompressibility`]), its
//!   [`source`] term (standard, higher-order or mixed), and its
//!   [`solver`]: a deterministic parallel conjugate gradient with a
//!   geometric multigrid preconditioner, behind two traits that other crates can implement.
//! * [`scene`]: [`geometry`] (shapes as signed distances), filling them
//!   with fluid, wall and dummy particles, named [`obstacle`]s and the
//!   pressure force on them.
//! * [`dynamics`]: solids that move, by a prescribed [`Motion`](dynamics::Motion) (a
//!   piston wave maker, a gate) or floating under the fluid's force and gravity.
//! * [`measure`]: opt-in [`probe`]s, the [`output`] a user
//!   asks for (CSV time series and ParaView frames, VTK XML) and
//!   [`checkpoint`]s.
//! * [`simulation`]: the [`Parameters`], the [`SimulationBuilder`], the [`Simulation`] and
//!   its semi-implicit step, and the [`StepHooks`] a user can run inside it.
//! * [`error`]: what `build()` and `step()` return when they fail.
//! * [`cases`]: the validation scenes (Koshizuka & Oka dam break, the tsunami column).
//!
//! ## Example: a 2D dam break on an obstacle, with probes
//!
//! ```
//! use glam::DVec2;
//! use mps::scene::geometry::{BoxShape, Cylinder, Tank};
//! use mps::{Parameters, Probe, Simulation};
//!
//! let l0 = 0.02;
//! let mut sim = Simulation::<DVec2>::builder()
//!     .parameters(Parameters { l0, ..Parameters::default() })
//!     // Water 0.2 m wide and 0.3 m deep against the left wall of an open tank.
//!     .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(0.2, 0.3)))
//!     .boundary(Tank::new(DVec2::ZERO, DVec2::new(0.8, 0.5), 3.0 * l0))
//!     // A post (a vertical strip in 2D) whose pressure force is measured each step.
//!     .obstacle("post", Cylinder { center: DVec2::new(0.5, 0.0), radius: 0.03, bottom: 0.0, top: 0.5 })
//!     .probe(Probe::pressure("bottom", DVec2::new(0.1, 0.5 * l0)))
//!     .probe(Probe::velocity("gauge", DVec2::new(0.3, 0.02), 1.5 * l0))
//!     .probe(Probe::surge_front("front", 0, 0.5))
//!     .build()?;
//! let info = sim.run_until(0.05)?;
//! assert!(info.max_speed < 2.0);
//! let values = sim.probe_values(); // [p, ux, uy, front]
//! assert!(values[0] > 0.0 && values[3] > 0.2);
//! let force = sim.obstacle("post").unwrap().force(); // N per metre in 2D
//! assert!(force.x.is_finite());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

/// The vector types of the public API (`DVec2`, `DVec3`), re-exported so that users take
/// them from the same glam version as this crate.
pub use glam;

pub mod cases;
pub mod dynamics;
pub mod error;
pub mod measure;
pub mod operators;
pub mod pressure;
pub mod scene;
pub mod simulation;
pub mod space;
mod text;

pub use error::{BuildError, StepError};
pub use measure::checkpoint::CheckpointError;
pub use measure::output::OutputConfig;
pub use measure::probe::Probe;
pub use operators::laplacian::PressureLaplacian;
pub use operators::shifting::ShiftingSpeed;
pub use pressure::solver::{ConjugateGradient, LinearSolver, Multigrid, Preconditioner};
pub use pressure::source::PressureSource;
pub use scene::FluidOverlap;
pub use scene::obstacle::Obstacle;
pub use simulation::hooks::{Stage, StageView, StepHooks};
pub use simulation::params::{
    Collision, CollisionStage, CourantLimits, NonExhaustive, Outflow, Parameters, Retry, Shifting,
    SpeedLimit, TimeStep,
};
pub use simulation::{ParticleKind, Simulation, SimulationBuilder, StageTimes, StepInfo};
pub use space::Vector;

/// The module paths of 0.1, before the modules were grouped by layer; they resolve to
/// the same items and will be removed in a later 0.x release.
#[doc(hidden)]
pub use {
    measure::{checkpoint, output, probe},
    operators::{
        divergence, free_surface, gradient, kernel, laplacian, neighbors, number_density, viscosity,
    },
    pressure::{incompressibility, solver, source},
    scene::{geometry, obstacle},
    simulation::{builder, hooks, params},
};
