//! The state of a simulation, in four parts a reader can tell apart: the configuration
//! fixed at build, the particles, the scene around them and the reusable workspace of
//! the step (see [`step`](super::step) for the stages that change them).

use crate::dynamics::Bodies;
use crate::measure::checkpoint::{self, CheckpointError};
use crate::measure::output::Output;
use crate::measure::probe::Probe;
use crate::operators::OperatorContext;
use crate::operators::kernel::{Kernel, LatticeConstants, StandardKernel};
use crate::operators::laplacian::HigherOrderLaplacian;
use crate::operators::neighbors::{CellGrid, NeighborList, StandingSolids};
use crate::pressure::incompressibility::PressureSystem;
use crate::pressure::solver::LinearSolver;
use crate::scene::SceneReport;
use crate::scene::geometry::Aabb;
use crate::scene::obstacle::Obstacle;
use crate::scene::penetration::Solids;
use crate::simulation::hooks::StepHooks;
use crate::simulation::info::ParticleKind;
use crate::simulation::memory_order::FluidSort;
use crate::simulation::params::Parameters;
use crate::space::Vector;

/// What a step overwrites before it can fail: restored on failure, so that a failed step
/// leaves the simulation as it was (rⁿ also starts the guard's path test).
#[derive(Clone, Debug, Default)]
pub(crate) struct Snapshot<V: Vector> {
    pub(crate) positions: Vec<V>,
    pub(crate) velocities: Vec<V>,
    pub(crate) pressure: Vec<f64>,
    pub(crate) density: Vec<f64>,
    pub(crate) surface: Vec<bool>,
}

/// What the run was built with and does not change: the parameters, the kernel and its
/// radii and lattice constants, the runaway limit, and the fingerprint for checkpoints.
pub(crate) struct Config<V: Vector, K: Kernel> {
    pub(crate) params: Parameters<V>,
    pub(crate) kernel: K,
    /// The number-density and gradient radius rₑ (m).
    pub(crate) re: f64,
    /// The Laplacian radius rₑ,ₗₐₚ (m).
    pub(crate) re_lap: f64,
    pub(crate) lattice: LatticeConstants,
    pub(crate) lattice_lap: LatticeConstants,
    /// The pair weights of the higher-order Laplacian, when the pressure equation uses it.
    pub(crate) higher_order_laplacian: Option<HigherOrderLaplacian>,
    /// |F⁰|, the neighbour-distribution vector of a flat surface of the lattice (for the
    /// free-surface asymmetry test and shifting).
    pub(crate) flat_asymmetry: f64,
    /// |u| above which the flow is taken to run away (m/s) (see [`Parameters::speed_limit`]).
    pub(crate) speed_limit: f64,
    /// What the run was made with, for checkpoints (see `checkpoint`).
    pub(crate) fingerprint: String,
}

/// The particles, struct of arrays, fluid first, then wall, then dummy; and the clock.
pub(crate) struct Particles<V: Vector> {
    pub(crate) positions: Vec<V>,
    pub(crate) velocities: Vec<V>,
    /// P of every particle (Pa), zero for dummies.
    pub(crate) pressure: Vec<f64>,
    /// n* of the fluid and wall particles at the last step.
    pub(crate) density: Vec<f64>,
    /// Free-surface flags of the fluid and wall particles at the last step.
    pub(crate) surface: Vec<bool>,
    /// The index each fluid particle had at build (they change order when the fluid is
    /// sorted by cell, and shift when particles leave the domain).
    pub(crate) ids: Vec<u32>,
    pub(crate) fluid: usize,
    pub(crate) wall: usize,
    pub(crate) time: f64,
    pub(crate) steps: u64,
    /// |u|max at the end of the last step, which sets the next Δt.
    pub(crate) max_speed: f64,
    /// Fluid particles removed at build for overlapping a solid.
    pub(crate) removed_fluid: usize,
    /// Fluid particles removed for leaving the domain ([`Outflow::Remove`](crate::Outflow::Remove)).
    pub(crate) left_domain: usize,
    /// Set when the user changed the fluid state: the next step recomputes |u|max.
    pub(crate) refresh: bool,
}

impl<V: Vector> Particles<V> {
    /// Particles that carry a pressure (fluid and wall): they own neighbour lists.
    pub(crate) fn pressure_particles(&self) -> usize {
        self.fluid + self.wall
    }
}

/// What surrounds the fluid: the domain, the solids and obstacles, and the probes with
/// their last values.
pub(crate) struct Scene<V: Vector> {
    pub(crate) domain: Aabb<V>,
    pub(crate) obstacles: Vec<Obstacle<V>>,
    pub(crate) solids: Solids<V>,
    /// Depth of each boundary particle below the wetted surface (m), for the no-slip
    /// viscous wall.
    pub(crate) boundary_depth: Vec<f64>,
    pub(crate) probes: Vec<Probe<V>>,
    /// The index among `bodies` of the body each probe is carried by, if any.
    pub(crate) probe_carriers: Vec<Option<usize>>,
    pub(crate) probe_values: Vec<f64>,
    pub(crate) report: SceneReport<V>,
    /// The solids that move (none in most scenes: then no stage touches them).
    pub(crate) bodies: Bodies<V>,
}

/// Buffers the step reuses from one step to the next, so that a step allocates nothing
/// once the run has settled.
pub(crate) struct Workspace<V: Vector> {
    /// The fluid particles' grid (binned every step).
    pub(crate) grid: CellGrid<V>,
    /// The solids' grid and, when they stand still, their wall particles' solid pairs.
    pub(crate) solids: StandingSolids<V>,
    pub(crate) neighbors: NeighborList,
    /// Whether `neighbors` holds the pairs of the particles under their present indices
    /// (false at build, and after a sort, a removal or a change of the fluid by the user).
    pub(crate) neighbors_current: bool,
    pub(crate) system: PressureSystem,
    pub(crate) solution: Vec<f64>,
    /// A · P, for the residual of a solver that does not verify its own.
    pub(crate) residual_scratch: Vec<f64>,
    /// Sealed-cluster labels of the pressure rows (see `PressureSystem::sealed_clusters`).
    pub(crate) sealed: Vec<u32>,
    /// P̂ per pressure particle, for the CMPS gradient.
    pub(crate) p_hat: Vec<f64>,
    pub(crate) scratch: Vec<V>,
    /// Particle shifts δr of the fluid (when shifting is on).
    pub(crate) shift: Vec<V>,
    /// The state at the start of the step, restored when the step fails.
    pub(crate) start: Snapshot<V>,
    /// One CSV row.
    pub(crate) row: Vec<f64>,
    /// The buffers of the fluid's sort by cell.
    pub(crate) sort: FluidSort<V>,
}

/// A running MPS simulation, generic over the dimension (`DVec2` or `DVec3`) and the
/// kernel.
pub struct Simulation<V: Vector, K: Kernel = StandardKernel> {
    pub(crate) config: Config<V, K>,
    pub(crate) state: Particles<V>,
    pub(crate) scene: Scene<V>,
    pub(crate) work: Workspace<V>,
    /// The linear solver of the pressure equation, with its set-up.
    pub(crate) solver: Box<dyn LinearSolver>,
    pub(crate) hooks: Box<dyn StepHooks<V>>,
    pub(crate) output: Option<Output>,
}

/// The operator context of the particles at their current neighbour lists.
pub(crate) fn context<'a, V: Vector, K: Kernel>(
    config: &Config<V, K>,
    state: &'a Particles<V>,
    neighbors: &'a NeighborList,
) -> OperatorContext<'a, V> {
    OperatorContext {
        positions: &state.positions,
        neighbors,
        lattice: config.lattice,
        lattice_lap: config.lattice_lap,
        pressure_particles: state.pressure_particles(),
    }
}

impl<V: Vector, K: Kernel> Simulation<V, K> {
    /// Saves the state of the run (written to a temporary name, then renamed), with the
    /// fingerprint of its scene and the progress of its output. Resume with
    /// [`SimulationBuilder::resume_from`](crate::SimulationBuilder::resume_from) on the same scene.
    ///
    /// # Errors
    ///
    /// [`CheckpointError::Io`] when the file cannot be written.
    pub fn save_checkpoint(
        &self,
        path: impl AsRef<std::path::Path>,
    ) -> Result<(), CheckpointError> {
        checkpoint::save(
            path.as_ref(),
            &checkpoint::State {
                fluid: self.state.fluid,
                wall: self.state.wall,
                time: self.state.time,
                steps: self.state.steps,
                max_speed: self.state.max_speed,
                fingerprint: self.config.fingerprint.clone(),
                output: self
                    .output
                    .as_ref()
                    .map(Output::progress)
                    .unwrap_or_default(),
                bodies: self.scene.bodies.floating_values(),
                positions: std::borrow::Cow::Borrowed(&self.state.positions),
                velocities: std::borrow::Cow::Borrowed(&self.state.velocities),
                pressure: std::borrow::Cow::Borrowed(&self.state.pressure),
                ids: std::borrow::Cow::Borrowed(&self.state.ids),
            },
        )
    }

    /// The parameters of the run.
    pub fn parameters(&self) -> &Parameters<V> {
        &self.config.params
    }
    /// Lattice constants (n⁰, λ, N⁰) of the number-density radius rₑ.
    pub fn lattice(&self) -> LatticeConstants {
        self.config.lattice
    }
    /// Lattice constants of the Laplacian radius rₑ,ₗₐₚ.
    pub fn lattice_laplacian(&self) -> LatticeConstants {
        self.config.lattice_lap
    }
    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.state.time
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.state.steps
    }
    /// All particle positions (fluid first, then wall, then dummy).
    pub fn positions(&self) -> &[V] {
        &self.state.positions
    }
    /// All particle velocities.
    pub fn velocities(&self) -> &[V] {
        &self.state.velocities
    }
    /// All particle pressures (Pa) (zero for dummy particles).
    pub fn pressures(&self) -> &[f64] {
        &self.state.pressure
    }
    /// Number density n* of the fluid and wall particles at the last step.
    pub fn number_densities(&self) -> &[f64] {
        &self.state.density
    }
    /// Free-surface flags of the fluid and wall particles at the last step.
    pub fn free_surface(&self) -> &[bool] {
        &self.state.surface
    }
    /// The kind of particle `i`.
    pub fn kind(&self, i: usize) -> ParticleKind {
        if i < self.state.fluid {
            ParticleKind::Fluid
        } else if i < self.state.fluid + self.state.wall {
            ParticleKind::Wall
        } else {
            ParticleKind::Dummy
        }
    }
    /// Total number of particles.
    pub fn particle_count(&self) -> usize {
        self.state.positions.len()
    }
    /// The index each fluid particle had when the simulation was built, in the current
    /// order of the fluid. It is `0, 1, 2, …` until the fluid is re-sorted in memory
    /// ([`Parameters::sort_fluid_every`]) or a particle leaves the domain
    /// ([`Outflow::Remove`](crate::Outflow::Remove)); follow a particle through a run by
    /// its id, not by its index.
    pub fn fluid_ids(&self) -> &[u32] {
        &self.state.ids
    }
    /// Number of fluid particles (indices `0..fluid_count()`).
    pub fn fluid_count(&self) -> usize {
        self.state.fluid
    }
    /// Number of wall particles (they follow the fluid).
    pub fn wall_count(&self) -> usize {
        self.state.wall
    }
    /// Fluid particles removed at build for overlapping a solid ([`FluidOverlap::Remove`](crate::FluidOverlap::Remove)).
    pub fn removed_fluid(&self) -> usize {
        self.state.removed_fluid
    }
    /// Fluid particles removed so far for leaving the domain ([`Outflow::Remove`](crate::Outflow::Remove)).
    pub fn left_domain(&self) -> usize {
        self.state.left_domain
    }
    /// Where the scene's shapes landed on the lattice: the water each fluid shape got, and
    /// how far each wall layer's effective surface stands from its shape's surface.
    pub fn scene_report(&self) -> &SceneReport<V> {
        &self.scene.report
    }
    /// The simulation domain.
    pub fn domain(&self) -> Aabb<V> {
        self.scene.domain
    }
    /// The obstacles, with their last measured force.
    pub fn obstacles(&self) -> &[Obstacle<V>] {
        &self.scene.obstacles
    }
    /// The indices of the particles (wall and dummy) that the moving solid named `name`
    /// carries, or `None` when no moving solid has that name. Moving boundaries are named
    /// `boundary k` like fixed ones, in the order boundaries were added.
    pub fn body_particles(&self, name: &str) -> Option<&[u32]> {
        self.scene
            .bodies
            .list
            .iter()
            .find(|b| b.name == name)
            .map(|b| b.particles.as_slice())
    }
    /// The mass of the floating body named `name` (kg; per metre of depth in 2D): the
    /// one [`Floating::Given`](crate::dynamics::Floating) gave, or, for
    /// [`Floating::Density`](crate::dynamics::Floating), the density times the volume of
    /// the lattice cells its particles represent. `None` when no floating body has that
    /// name.
    pub fn body_mass(&self, name: &str) -> Option<f64> {
        self.scene
            .bodies
            .list
            .iter()
            .find(|b| b.name == name)
            .and_then(|b| match &b.drive {
                crate::dynamics::body::Drive::Floating(s) => Some(s.mass),
                crate::dynamics::body::Drive::Prescribed(_) => None,
            })
    }
    /// Where the moving or floating solid named `name` is now and how it moves: its
    /// transform from where it was built, and its velocity (for a floating body, its
    /// centre of mass as built is [`Kinematics::center`](crate::dynamics::Kinematics)).
    /// `None` when no moving solid has that name.
    pub fn body(&self, name: &str) -> Option<crate::dynamics::Kinematics<V>> {
        self.scene
            .bodies
            .list
            .iter()
            .find(|b| b.name == name)
            .map(|b| b.drive.kinematics(self.state.time))
    }
    /// The obstacle named `name`.
    pub fn obstacle(&self, name: &str) -> Option<&Obstacle<V>> {
        self.scene.obstacles.iter().find(|o| o.name == name)
    }
    /// The fluid particles' velocities, to set initial conditions (a wave's orbital
    /// velocity, a current). Wall and dummy particles stand still and are not included.
    /// The next step checks that every value is finite and takes |u|max from them for
    /// its Δt.
    pub fn fluid_velocities_mut(&mut self) -> &mut [V] {
        self.state.refresh = true;
        &mut self.state.velocities[..self.state.fluid]
    }
    /// The fluid particles' positions, to set initial conditions (a displaced free
    /// surface). Keep the particles inside the domain (or they leave it at the next step,
    /// see [`Parameters::outflow`]), out of the solids (the next step first puts a
    /// particle found inside one back on its wetted surface, without its velocity into
    /// it, as the no-penetration guard does) and about l₀ apart (the number density of
    /// the lattice, n⁰, is the incompressibility target): moving them closer makes
    /// pressure, farther makes free surface. The next step checks that every value is
    /// finite.
    pub fn fluid_positions_mut(&mut self) -> &mut [V] {
        self.state.refresh = true;
        &mut self.state.positions[..self.state.fluid]
    }
    /// The values of the probe named `name` after the last step (its
    /// [`Probe::columns`], in order).
    pub fn probe(&self, name: &str) -> Option<&[f64]> {
        let mut at = 0;
        for p in &self.scene.probes {
            let n = p.column_count();
            if p.name == name {
                return self.scene.probe_values.get(at..at + n);
            }
            at += n;
        }
        None
    }
    /// The probes of the scene.
    pub fn probes(&self) -> &[Probe<V>] {
        &self.scene.probes
    }
    /// The values of every probe after the last step (at build: of the initial state, with
    /// every pressure 0, as no pressure has been solved yet), concatenated in probe order
    /// (see [`Probe::columns`]).
    pub fn probe_values(&self) -> &[f64] {
        &self.scene.probe_values
    }
    /// The pressure Poisson system of the last step (paper eq. 11) as it was handed to
    /// the solver: its rows, matrix and right-hand side (sealed clusters balanced). Empty
    /// before the first step. For studying solvers on the systems of a real run: copy it
    /// and solve it with any [`LinearSolver`](crate::pressure::solver::LinearSolver).
    /// Its solution, row by row, is [`Simulation::pressures`] at
    /// [`PressureSystem::particle`] after the step's two adjustments: negative values are
    /// cut at zero, and a sealed cluster (no free surface in reach) is shifted by its
    /// gauge instead.
    pub fn pressure_system(&self) -> &PressureSystem {
        &self.work.system
    }
    /// The support radii rₑ and rₑ,ₗₐₚ (m).
    pub fn radii(&self) -> (f64, f64) {
        (self.config.re, self.config.re_lap)
    }
}

impl<V: Vector, K: Kernel> std::fmt::Debug for Simulation<V, K> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("dimension", &V::DIM)
            .field("fluid", &self.state.fluid)
            .field("wall", &self.state.wall)
            .field(
                "dummy",
                &(self.state.positions.len() - self.state.fluid - self.state.wall),
            )
            .field("time", &self.state.time)
            .field("steps", &self.state.steps)
            .finish_non_exhaustive()
    }
}
