//! Typed errors: what `build()` rejects and how a step can fail.

use thiserror::Error;

/// A scene or parameter rejected by [`SimulationBuilder::build`](crate::SimulationBuilder::build).
#[derive(Debug, Clone, PartialEq, Error)]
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
        /// Which shape ("fluid 0", "boundary 1", or an obstacle's name).
        name: String,
        /// What is wrong.
        reason: String,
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
        "`{field}` gives {layers} boundary layers, but radius {radius} l0 needs at least {required}"
    )]
    TooFewBoundaryLayers {
        /// The parameter or shape that set the thickness.
        field: String,
        /// Layers available.
        layers: usize,
        /// Layers needed: floor(rₑ,max / l₀) + 1.
        required: usize,
        /// The largest support radius in units of l₀.
        radius: f64,
    },
    /// Two obstacles or probes share a name.
    #[error("duplicate name `{name}`")]
    DuplicateName {
        /// The repeated name.
        name: String,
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
    /// An output file or folder cannot be written.
    #[error("cannot write output `{path}`: {reason}")]
    Output {
        /// The path.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
    /// The checkpoint to resume from cannot be used.
    #[error(transparent)]
    Checkpoint(#[from] crate::checkpoint::CheckpointError),
}

/// A step that failed. The state is then partly advanced: stop the run (output already
/// written stays valid), or resume from a checkpoint.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StepError {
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
    #[error("pressure solve failed at step {step}, t = {time} s: {reason}")]
    PressureSolveFailed {
        /// Step number.
        step: u64,
        /// Simulated time (s).
        time: f64,
        /// faer's reason.
        reason: String,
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
    /// A particle left the simulation domain.
    #[error(
        "particle {particle} left the domain at step {step}, t = {time} s, position {position:?}"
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
    /// Writing output failed; every file written before stays valid.
    #[error("cannot write output `{path}` at step {step}: {reason}")]
    Output {
        /// Step number.
        step: u64,
        /// The path.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
}
