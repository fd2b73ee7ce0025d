//! What a step reports: the kind of each particle, the stage times and the step's info.

/// What kind of particle an index is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ParticleKind {
    /// A fluid particle: moves, carries pressure.
    Fluid,
    /// A wall particle: fixed, in the pressure equation.
    Wall,
    /// A dummy particle: fixed, counts in the number density only (P = 0).
    Dummy,
}

/// Wall-clock seconds spent in each stage of one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct StageTimes {
    /// Explicit stage (gravity, viscosity and its neighbour search).
    pub explicit: f64,
    /// Neighbour search at r*, and the fluid's sort by cell when one is due
    /// ([`Parameters::sort_fluid_every`](crate::Parameters::sort_fluid_every)).
    pub neighbors: f64,
    /// Number density and free-surface detection.
    pub density: f64,
    /// Pressure-system assembly (and the singularity check when α = 0).
    pub assembly: f64,
    /// Pressure solve, its preconditioner's set-up included.
    pub solve: f64,
    /// The part of `solve` spent setting up the preconditioner or factorisation.
    pub solver_setup: f64,
    /// Pressure gradient, correction, collision and health check.
    pub correction: f64,
    /// Obstacle forces and probes.
    pub measurement: f64,
}

impl std::ops::AddAssign for StageTimes {
    /// Adds another step's times, stage by stage (totals over a run).
    fn add_assign(&mut self, o: Self) {
        self.explicit += o.explicit;
        self.neighbors += o.neighbors;
        self.density += o.density;
        self.assembly += o.assembly;
        self.solve += o.solve;
        self.solver_setup += o.solver_setup;
        self.correction += o.correction;
        self.measurement += o.measurement;
    }
}

/// What one step did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct StepInfo {
    /// Step number (1 for the first).
    pub step: u64,
    /// Simulated time at the end of the step (s).
    pub time: f64,
    /// The step size Δt (s).
    pub dt: f64,
    /// Pressure-solver iterations (0 for a direct solver).
    pub iterations: usize,
    /// Final relative residual of the pressure solve.
    pub residual: f64,
    /// Unknowns of the pressure system.
    pub unknowns: usize,
    /// Stored off-diagonal non-zeros of the pressure matrix.
    pub nonzeros: usize,
    /// Fluid and wall particles detected on the free surface.
    pub free_surface: usize,
    /// Fluid particles the no-penetration guard put back on a wall surface.
    pub guarded: usize,
    /// Fluid particles removed this step for leaving the domain ([`Outflow::Remove`](crate::Outflow::Remove)).
    pub left_domain: usize,
    /// Retries this step needed ([`Parameters::retry`](crate::Parameters::retry)); Δt above is the one that
    /// succeeded.
    pub retries: u32,
    /// Largest fluid speed |u|max at the end of the step (m/s).
    pub max_speed: f64,
    /// Time spent per stage.
    pub stages: StageTimes,
}
