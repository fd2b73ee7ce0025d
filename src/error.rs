//! Typed errors: what `build()` rejects and how a step can fail.

use std::sync::Arc;
use thiserror::Error;

/// A scene or parameter rejected by [`SimulationBuilder::build`](crate::SimulationBuilder::build).
#[derive(Debug, Clone, Error)]
#[non_exhaustive]
pub enum BuildError {
    /// A numeric parameter is out of its valid range.
    #[error("invalid parameter `{field}` = {value}: {expected}")]
    InvalidParameter {
        /// The parameter's name (as the field of [`Parameters`](crate::Parameters)).
        field: &'static str,
        /// The value given.
        value: f64,
        /// The valid range.
        expected: &'static str,
    },
    /// The scene has no fluid particle (no fluid shape, or shapes too small for l₀).
    #[error("the scene has no fluid particle (fluid shapes: {shapes}, l0 = {l0})")]
    EmptyFluid {
        /// Number of fluid shapes given.
        shapes: usize,
        /// The particle spacing.
        l0: f64,
    },
    /// A shape is degenerate or non-finite.
    #[error("invalid shape `{name}`: {reason}")]
    InvalidShape {
        /// Which shape ("fluid 0", "boundary 1", an obstacle's name, or "domain").
        name: String,
        /// What is wrong.
        #[source]
        reason: crate::scene::geometry::ShapeError,
    },
    /// Fluid particles overlap a solid and the overlap policy is `Reject`.
    #[error(
        "{count} fluid particles overlap solid `{solid}` (first at {first:?}); remove them with `FluidOverlap::Remove` or move the fluid"
    )]
    FluidOverlapsSolid {
        /// Number of overlapping fluid particles.
        count: usize,
        /// The solid that the first overlapping particle hits.
        solid: String,
        /// Position of the first overlapping particle.
        first: Vec<f64>,
    },
    /// A fluid particle lies outside every boundary's bounding box.
    #[error(
        "fluid particle at {position:?} lies outside the walls (boundary box {lower:?}..{upper:?})"
    )]
    FluidOutsideWalls {
        /// Position of the first such particle.
        position: Vec<f64>,
        /// Lower corner of the walls' bounding box.
        lower: Vec<f64>,
        /// Upper corner of the walls' bounding box.
        upper: Vec<f64>,
    },
    /// The boundary has fewer particle layers than the kernel support needs.
    #[error(
        "`{field}` gives {layers} boundary layers, {required} are needed (radius {radius_over_l0} l0 needs floor(radius) + 1; `boundary_layers` may ask for more)"
    )]
    TooFewBoundaryLayers {
        /// The parameter or shape that set the thickness.
        field: String,
        /// Layers available.
        layers: usize,
        /// Layers needed: floor(rₑ,max / l₀) + 1, or `boundary_layers` when set.
        required: usize,
        /// The largest support radius rₑ,max / l₀.
        radius_over_l0: f64,
    },
    /// A particle of the scene lies outside the domain given to the builder.
    #[error("particle at {position:?} lies outside the domain {lower:?}..{upper:?}")]
    ParticleOutsideDomain {
        /// Its position.
        position: Vec<f64>,
        /// Lower corner of the domain.
        lower: Vec<f64>,
        /// Upper corner of the domain.
        upper: Vec<f64>,
    },
    /// The domain needs more neighbour-search cells than a 32-bit cell index can count.
    #[error(
        "domain {lower:?}..{upper:?} needs more than {max_cells} search cells of edge {cell} m; set a smaller domain"
    )]
    DomainTooLarge {
        /// Lower corner of the domain.
        lower: Vec<f64>,
        /// Upper corner of the domain.
        upper: Vec<f64>,
        /// The cell edge, rₑ,max (m).
        cell: f64,
        /// The most cells a grid may have.
        max_cells: usize,
    },
    /// The scene has more particles than a 32-bit neighbour index can address.
    #[error("the scene has {count} particles, more than the {max} a neighbour index can address")]
    TooManyParticles {
        /// Particles in the scene.
        count: usize,
        /// The most particles allowed.
        max: usize,
    },
    /// Two obstacles or probes share a name.
    #[error("duplicate name `{name}`")]
    DuplicateName {
        /// The repeated name.
        name: String,
    },
    /// A surface patch names no obstacle of the scene, or its region holds none of the
    /// obstacle's wetted faces.
    #[error("patch `{name}` of obstacle `{obstacle}`: {reason}")]
    InvalidPatch {
        /// The patch's name.
        name: String,
        /// The obstacle it was given for.
        obstacle: String,
        /// What is wrong.
        reason: &'static str,
    },
    /// A probe's settings are invalid.
    #[error("invalid probe `{name}`: {reason}")]
    InvalidProbe {
        /// The probe's name.
        name: String,
        /// What is wrong.
        reason: &'static str,
    },
    /// A probe is carried by a body the scene has not: no moving or floating obstacle
    /// of that name ([`Probe::carried_by`](crate::Probe::carried_by)).
    #[error(
        "probe `{probe}` is carried by `{carrier}`, which is not a moving or floating obstacle of the scene"
    )]
    UnknownCarrier {
        /// The probe's name.
        probe: String,
        /// The carrier's name as the probe gives it.
        carrier: String,
    },
    /// A probe lies outside the domain.
    #[error("probe `{name}` at {position:?} lies outside the domain {lower:?}..{upper:?}")]
    ProbeOutsideDomain {
        /// The probe's name.
        name: String,
        /// Its position.
        position: Vec<f64>,
        /// Lower corner of the domain.
        lower: Vec<f64>,
        /// Upper corner of the domain.
        upper: Vec<f64>,
    },
    /// An obstacle contains fluid particles and the overlap policy is `Reject`.
    #[error("obstacle `{name}` contains {count} fluid particles")]
    ObstacleContainsFluid {
        /// The obstacle's name.
        name: String,
        /// Number of fluid particles inside.
        count: usize,
    },
    /// A named obstacle, or a moving or floating body, received no boundary particle, so
    /// it would read no force, move nothing and touch nothing: it lies outside the
    /// domain, inside another solid added before it (the first solid keeps the lattice
    /// points they share: add the obstacle first to measure the force on that wall), or
    /// outside the cavity of a [`Tank`](crate::scene::geometry::Tank), whose outside is
    /// dry (carries no particles for any solid).
    #[error(
        "body `{name}` has no boundary particle: it lies outside the domain, inside another solid added before it (which keeps the particles they share: add this one first), or outside a tank's cavity (a tank's outside carries no particles)"
    )]
    BodyWithoutParticles {
        /// The body's name.
        name: String,
    },
    /// A floating body overlaps another solid (or another floating body) where the scene
    /// is built: a lattice point lies inside both. Its contacts would throw it out in the
    /// first steps; place it clear of the solid (resting on it, face on face, is fine).
    #[error(
        "floating body `{body}` overlaps solid `{solid}` by {depth} m where it is built (the lattice point {position:?} lies inside both); place it clear of it (touching is fine)"
    )]
    BodyOverlapsSolid {
        /// The floating body's name.
        body: String,
        /// The solid it overlaps.
        solid: String,
        /// How deep the deepest such lattice point lies inside the shallower of the two
        /// (m).
        depth: f64,
        /// That lattice point.
        position: Vec<f64>,
    },
    /// An output file or folder cannot be written (or, when resuming, the existing output
    /// does not belong to the checkpoint).
    #[error("cannot write output `{path}`: {source}")]
    Output {
        /// The path.
        path: String,
        /// The operating system's error.
        #[source]
        source: Arc<std::io::Error>,
    },
    /// The checkpoint to resume from cannot be used.
    #[error(transparent)]
    Checkpoint(#[from] crate::measure::checkpoint::CheckpointError),
}

/// A step that failed. The simulation is left as it was before the step (see
/// [`Simulation::step`](crate::Simulation::step)), except after [`StepError::Output`].
#[derive(Debug, Clone, Error)]
#[non_exhaustive]
pub enum StepError {
    /// [`Simulation::run_until`](crate::Simulation::run_until) was asked for an end time
    /// that is NaN or infinite; no step was taken.
    #[error("run_until at step {step}, t = {time} s: the end time {t_end} s is not finite")]
    InvalidEndTime {
        /// The number the next step would have had (no step was taken).
        step: u64,
        /// Simulated time (s).
        time: f64,
        /// The end time asked for (s).
        t_end: f64,
    },
    /// The step Δt is too small to advance the simulated time: t + Δt rounds to t, so no
    /// end time could be reached. It comes from a fixed step this small, or from the
    /// Courant limits (the viscous limit 0.2 l₀²/ν of a very large viscosity). No step
    /// was taken. (A retry that would not advance the time is not taken: the failure it
    /// would have retried is returned.)
    #[error(
        "the time step {dt} s at step {step}, t = {time} s does not advance the time (t + dt rounds to t); check the fixed time step and the viscosity (the viscous limit 0.2 l0^2/nu)"
    )]
    TimeStepTooSmall {
        /// The number the step would have had.
        step: u64,
        /// Simulated time (s).
        time: f64,
        /// The step Δt (s).
        dt: f64,
    },
    /// A particle's position, velocity or pressure became NaN or infinite.
    #[error("non-finite {quantity} of particle {particle} at step {step}, t = {time} s")]
    NonFinite {
        /// Step number (1 for the first step).
        step: u64,
        /// Simulated time at the start of the failed step (s).
        time: f64,
        /// Index of the first offending particle.
        particle: usize,
        /// "position", "velocity" or "pressure".
        quantity: &'static str,
    },
    /// A moving body's particle left the domain: give the builder a domain that holds
    /// the body's whole path.
    #[error(
        "moving body '{body}' left the domain at step {step}, t = {time} s: a particle at {position:?}; give the builder a domain that holds the body's path"
    )]
    BodyLeftDomain {
        /// Step number.
        step: u64,
        /// The time the body was placed at (s).
        time: f64,
        /// The body's name.
        body: String,
        /// Where its particle would be.
        position: Vec<f64>,
    },
    /// A moving body moved more than l₀ in one step: it could pass through fluid
    /// particles between two neighbour searches. Use a smaller (or a Courant) time step,
    /// or a motion that does not jump. The distance is the larger of the fastest body
    /// particle's speed times Δt and the farthest any body particle moved between the
    /// step's two placements (a motion whose position jumps while its velocity says
    /// little, a drive table with a step in it). A floating body much lighter than water
    /// ends here too: the explicit coupling's added-mass limit (docs/validation.md,
    /// Buoyancy, "Lighter bodies").
    #[error(
        "moving body '{body}' moves {speed} m/s at step {step}, t = {time} s: {distance} m in one step of {dt} s, more than l0; use a smaller or a Courant time step, or, for a floating body, a heavier one (the coupling throws out bodies much lighter than water: 10 kg/m3 and below in the buoyancy case)"
    )]
    BodyTooFast {
        /// Step number.
        step: u64,
        /// Simulated time at the start of the step (s).
        time: f64,
        /// The body's name.
        body: String,
        /// The speed that distance means over the step, distance / Δt (m/s).
        speed: f64,
        /// The step Δt (s).
        dt: f64,
        /// How far the body would move in the step (m).
        distance: f64,
    },
    /// A moving body's motion gave a position, rotation or velocity that is not finite,
    /// or a rotation that is not orthonormal (one that would scale or shear the body).
    #[error("the motion of body '{body}' is invalid at t = {time} s (step {step}): {reason}")]
    InvalidMotion {
        /// Step number.
        step: u64,
        /// The time the motion was asked for (s).
        time: f64,
        /// The body's name.
        body: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The conjugate gradient reached its iteration cap.
    #[error(
        "pressure solve did not converge at step {step}, t = {time} s: {iterations} iterations, relative residual {residual:e}"
    )]
    PressureNotConverged {
        /// Step number.
        step: u64,
        /// Simulated time (s).
        time: f64,
        /// Iterations taken.
        iterations: usize,
        /// Final relative residual ‖b − A P‖ / ‖b‖.
        residual: f64,
    },
    /// The pressure matrix is not positive definite, or its factorisation failed.
    #[error("pressure solve failed at step {step}, t = {time} s: {source}")]
    PressureSolveFailed {
        /// Step number.
        step: u64,
        /// Simulated time (s).
        time: f64,
        /// The solver's reason.
        #[source]
        source: crate::pressure::solver::SolveFailure,
    },
    /// A cluster of particles without any free-surface particle makes the pressure system
    /// singular; set a compressibility α > 0 (see [`Parameters::compressibility`](crate::Parameters::compressibility)).
    #[error(
        "singular pressure system at step {step}, t = {time} s: the cluster of particle {particle} has no free-surface particle and compressibility is 0"
    )]
    SingularPressureSystem {
        /// Step number.
        step: u64,
        /// Simulated time (s).
        time: f64,
        /// A particle of the floating cluster.
        particle: usize,
    },
    /// The flow ran away: a fluid particle moves faster than the scene's speed limit
    /// ([`Parameters::speed_limit`](crate::Parameters::speed_limit)), the signature of a
    /// numerical blow-up (in a dam break, particles squeezed against a wall in the run-up;
    /// in still water deeper than about 120 layers, the pressure source's jitter,
    /// docs/stability.md).
    #[error(
        "the flow ran away at step {step}, t = {time} s: particle {particle} moves at {speed} m/s, above the limit {limit} m/s; use the collision correction on the predicted state (Parameters::collision, by default Collision::default() with CollisionStage::Predicted, which held the open-tank dam break where the corrected stage and no correction did not, and still water 240 layers deep), or lower the source's relaxation, lower the Courant number, or raise Parameters::speed_limit if such speeds are physical"
    )]
    Runaway {
        /// Step number.
        step: u64,
        /// Simulated time (s).
        time: f64,
        /// The fastest particle.
        particle: usize,
        /// Its speed (m/s).
        speed: f64,
        /// The limit (m/s).
        limit: f64,
    },
    /// A particle left the simulation domain (with [`Outflow::Error`](crate::Outflow::Error)).
    #[error(
        "particle {particle} left the domain at step {step}, t = {time} s, position {position:?}; for a scene open to the air (water thrown over a wall) set Parameters::outflow to Outflow::Remove, or give the builder a larger domain"
    )]
    ParticleLeftDomain {
        /// Step number.
        step: u64,
        /// Simulated time (s).
        time: f64,
        /// The particle.
        particle: usize,
        /// Its position.
        position: Vec<f64>,
    },
    /// Writing output failed; every file written before stays valid. The step itself
    /// succeeded: the state has advanced, only this step's output is missing.
    #[error("cannot write output `{path}` at step {step}: {source}")]
    Output {
        /// Step number.
        step: u64,
        /// The path.
        path: String,
        /// The operating system's error.
        #[source]
        source: Arc<std::io::Error>,
    },
}

impl StepError {
    /// Whether the failure is numerical, one that a smaller Δt can cure: a non-finite
    /// value, a pressure solve that did not converge or failed, a runaway. These are the
    /// failures [`Parameters::retry`](crate::Parameters::retry) retries.
    pub fn is_numerical(&self) -> bool {
        matches!(
            self,
            Self::NonFinite { .. }
                | Self::PressureNotConverged { .. }
                | Self::PressureSolveFailed { .. }
                | Self::Runaway { .. }
        )
    }

    /// The step number of the failure.
    pub fn step(&self) -> u64 {
        match self {
            Self::NonFinite { step, .. }
            | Self::PressureNotConverged { step, .. }
            | Self::PressureSolveFailed { step, .. }
            | Self::SingularPressureSystem { step, .. }
            | Self::Runaway { step, .. }
            | Self::ParticleLeftDomain { step, .. }
            | Self::BodyLeftDomain { step, .. }
            | Self::InvalidMotion { step, .. }
            | Self::BodyTooFast { step, .. }
            | Self::InvalidEndTime { step, .. }
            | Self::TimeStepTooSmall { step, .. }
            | Self::Output { step, .. } => *step,
        }
    }
}
