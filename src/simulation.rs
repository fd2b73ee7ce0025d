//! The simulation: its builder, its state and the semi-implicit time step (Koshizuka &
//! Oka 1996; paper eqs. 8–12).

use crate::checkpoint::{self, CheckpointError};
use crate::error::StepError;
use crate::free_surface;
use crate::geometry::Aabb;
use crate::gradient::{
    GradientForm, corrected_pressure_gradient, minimum_neighbor_pressure, pressure_gradient,
};
use crate::hooks::{Stage, StageView, StepHooks};
use crate::incompressibility::{NO_ROW, PoissonCoefficients, PressureSystem};
use crate::kernel::{Kernel, LatticeConstants, StandardKernel};
use crate::neighbors::{CellGrid, NeighborList};
use crate::number_density::number_density;
use crate::obstacle::Obstacle;
use crate::operators::OperatorContext;
use crate::output::{Frame, Output};
use crate::params::{Outflow, Parameters, TimeStep};
use crate::penetration::Solids;
use crate::probe::{Probe, ProbeInput};
use crate::scene::SceneReport;
use crate::solver::{LinearSolver, SolveFailure};
use crate::source::SourceInput;
use crate::space::Vector;
use crate::viscosity::{ViscousInput, viscous_acceleration};
use rayon::prelude::*;

pub use crate::builder::SimulationBuilder;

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
    /// Neighbour search at r*.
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
    /// Fluid particles removed this step for leaving the domain ([`Outflow::Remove`]).
    pub left_domain: usize,
    /// Retries this step needed ([`Parameters::retry`]); Δt above is the one that
    /// succeeded.
    pub retries: u32,
    /// Largest fluid speed |u|max at the end of the step (m/s).
    pub max_speed: f64,
    /// Time spent per stage.
    pub stages: StageTimes,
}

/// Wall-clock laps of the stages of one step.
struct StageClock {
    times: StageTimes,
    last: std::time::Instant,
}

impl StageClock {
    fn start() -> Self {
        Self {
            times: StageTimes::default(),
            last: std::time::Instant::now(),
        }
    }

    /// Adds the time since the last lap to the slot `slot` picks.
    fn lap(&mut self, slot: impl FnOnce(&mut StageTimes) -> &mut f64) {
        let now = std::time::Instant::now();
        *slot(&mut self.times) = (now - self.last).as_secs_f64();
        self.last = now;
    }
}

/// What a step overwrites before it can fail: restored on failure, so that a failed step
/// leaves the simulation as it was (rⁿ also starts the guard's path test).
#[derive(Clone, Debug, Default)]
pub(crate) struct Snapshot<V: Vector> {
    positions: Vec<V>,
    velocities: Vec<V>,
    pressure: Vec<f64>,
    density: Vec<f64>,
    surface: Vec<bool>,
}

/// A running MPS simulation, generic over the dimension (`DVec2` or `DVec3`) and the
/// kernel.
pub struct Simulation<V: Vector, K: Kernel = StandardKernel> {
    pub(crate) params: Parameters<V>,
    pub(crate) kernel: K,
    pub(crate) re: f64,
    pub(crate) re_lap: f64,
    pub(crate) lattice: LatticeConstants,
    pub(crate) lattice_lap: LatticeConstants,
    pub(crate) positions: Vec<V>,
    pub(crate) velocities: Vec<V>,
    pub(crate) pressure: Vec<f64>,
    pub(crate) density: Vec<f64>,
    pub(crate) surface: Vec<bool>,
    pub(crate) fluid: usize,
    pub(crate) wall: usize,
    pub(crate) removed_fluid: usize,
    pub(crate) domain: Aabb<V>,
    pub(crate) grid: CellGrid<V>,
    pub(crate) neighbors: NeighborList,
    pub(crate) system: PressureSystem,
    pub(crate) solver: Box<dyn LinearSolver>,
    pub(crate) solution: Vec<f64>,
    /// Sealed-cluster labels of the pressure rows (see `PressureSystem::sealed_clusters`).
    pub(crate) sealed: Vec<u32>,
    /// P̂ per pressure particle, for the CMPS gradient.
    pub(crate) p_hat: Vec<f64>,
    pub(crate) scratch: Vec<V>,
    /// The state at the start of the step, restored when the step fails.
    pub(crate) start: Snapshot<V>,
    /// Fluid particles removed for leaving the domain ([`Outflow::Remove`]).
    pub(crate) left_domain: usize,
    /// |u| above which the flow is taken to run away (m/s) (see [`Parameters::speed_limit`]).
    pub(crate) speed_limit: f64,
    /// What the run was made with, for checkpoints (see `checkpoint`).
    pub(crate) fingerprint: String,
    pub(crate) report: SceneReport<V>,
    pub(crate) hooks: Box<dyn StepHooks<V>>,
    /// Set when the user changed the fluid state: the next step recomputes |u|max.
    pub(crate) refresh: bool,
    pub(crate) obstacles: Vec<Obstacle<V>>,
    pub(crate) solids: Solids<V>,
    /// Depth of each boundary particle below the wetted surface (m), for the no-slip
    /// viscous wall.
    pub(crate) boundary_depth: Vec<f64>,
    pub(crate) probes: Vec<Probe<V>>,
    pub(crate) probe_values: Vec<f64>,
    pub(crate) time: f64,
    pub(crate) steps: u64,
    pub(crate) max_speed: f64,
    pub(crate) output: Option<Output>,
    pub(crate) row: Vec<f64>,
}

impl<V: Vector, K: Kernel> Simulation<V, K> {
    /// Particles that carry a pressure (fluid and wall): they own neighbour lists.
    fn pressure_particles(&self) -> usize {
        self.fluid + self.wall
    }

    fn context(&self) -> OperatorContext<'_, V> {
        OperatorContext {
            positions: &self.positions,
            neighbors: &self.neighbors,
            lattice: self.lattice,
            lattice_lap: self.lattice_lap,
            pressure_particles: self.pressure_particles(),
        }
    }

    /// Bins the particles and rebuilds the neighbour lists at the current positions.
    fn search_neighbors(&mut self, step: u64) -> Result<(), StepError> {
        let result = match self.params.outflow {
            Outflow::Error => self.grid.bin(&self.positions),
            // Particles outside are left out of the grid; non-finite ones still fail.
            Outflow::Remove => match self.grid.bin_inside(&self.positions) {
                0 => Ok(()),
                _ => match self.positions.iter().position(|p| !p.is_finite()) {
                    Some(i) => Err(i),
                    None => Ok(()),
                },
            },
        };
        if let Err(i) = result {
            let position = self.positions[i];
            return Err(if position.is_finite() {
                StepError::ParticleLeftDomain {
                    step,
                    time: self.time,
                    particle: i,
                    position: position.to_vec(),
                }
            } else {
                StepError::NonFinite {
                    step,
                    time: self.time,
                    particle: i,
                    quantity: "position",
                }
            });
        }
        let rows = self.pressure_particles();
        self.neighbors.rebuild(
            &self.grid,
            &self.positions,
            rows,
            &self.kernel,
            self.re,
            self.re_lap,
        );
        Ok(())
    }

    /// The step size for the next step: the Courant limit C l₀ / |u|max capped at Δt_max,
    /// and the viscous limit 0.2 l₀²/ν when ν > 0.
    pub fn next_dt(&self) -> f64 {
        match self.params.time_step {
            TimeStep::Fixed(dt) => dt,
            TimeStep::Courant { courant, max } => {
                let mut dt = max;
                if self.max_speed > 0.0 {
                    dt = dt.min(courant * self.params.l0 / self.max_speed);
                }
                if self.params.viscosity > 0.0 {
                    dt = dt.min(0.2 * self.params.l0 * self.params.l0 / self.params.viscosity);
                }
                dt
            }
        }
    }

    /// Advances one time step: the stages of the semi-implicit algorithm (paper eqs. 8–12).
    ///
    /// The step is a transaction: when it fails, the particles' positions, velocities,
    /// pressures, number densities and free-surface flags are restored to what they were
    /// before it, so the simulation can be saved, changed or stepped again. With
    /// [`Parameters::retry`] a numerical failure ([`StepError::is_numerical`]) is retried with
    /// a smaller Δt, a bounded number of times.
    ///
    /// # Errors
    ///
    /// A [`StepError`] naming the step, the time and, where there is one, the particle.
    /// [`StepError::Output`] comes after the step itself succeeded: the state has advanced
    /// and only this step's output is missing.
    pub fn step(&mut self) -> Result<StepInfo, StepError> {
        if self.refresh {
            self.refresh_fluid_state()?;
        }
        self.save_start();
        let mut dt = self.next_dt();
        let mut retries = 0;
        let mut info = loop {
            match self.advance(dt) {
                Ok(info) => break info,
                Err(e) => {
                    self.restore_start();
                    match self.params.retry {
                        Some(r) if e.is_numerical() && retries < r.attempts => {
                            retries += 1;
                            dt *= r.factor;
                        }
                        _ => return Err(e),
                    }
                }
            }
        };
        info.retries = retries;
        if self.output.is_some() {
            let clock = std::time::Instant::now();
            self.write_output(info.step, true)?;
            info.stages.measurement += clock.elapsed().as_secs_f64();
        }
        Ok(info)
    }

    /// After the user changed the fluid state: every value finite, |u|max recomputed
    /// for the next Δt.
    fn refresh_fluid_state(&mut self) -> Result<(), StepError> {
        let nf = self.fluid;
        for i in 0..nf {
            let (r, u) = (self.positions[i], self.velocities[i]);
            if !(r.is_finite() && u.is_finite()) {
                return Err(StepError::NonFinite {
                    step: self.steps + 1,
                    time: self.time,
                    particle: i,
                    quantity: if r.is_finite() {
                        "velocity"
                    } else {
                        "position"
                    },
                });
            }
        }
        self.max_speed = self.velocities[..nf]
            .iter()
            .map(|u| u.length())
            .fold(0.0, f64::max);
        self.refresh = false;
        Ok(())
    }

    /// Calls the user's [`StepHooks::after_stage`].
    fn notify(&mut self, stage: Stage, step: u64, time: f64, dt: f64) {
        let view = StageView {
            stage,
            step,
            time,
            dt,
            positions: &self.positions,
            velocities: &self.velocities,
            pressures: &self.pressure,
            fluid: self.fluid,
        };
        self.hooks.after_stage(&view);
    }

    /// Copies the state a step overwrites into `self.start`.
    fn save_start(&mut self) {
        let nf = self.fluid;
        let s = &mut self.start;
        s.positions.clear();
        s.positions.extend_from_slice(&self.positions[..nf]);
        s.velocities.clear();
        s.velocities.extend_from_slice(&self.velocities[..nf]);
        s.pressure.clone_from(&self.pressure);
        s.density.clone_from(&self.density);
        s.surface.clone_from(&self.surface);
    }

    /// Puts back the state saved by `save_start` (a failed step removes no particle, so
    /// the counts still match).
    fn restore_start(&mut self) {
        let nf = self.fluid;
        let s = &self.start;
        self.positions[..nf].copy_from_slice(&s.positions);
        self.velocities[..nf].copy_from_slice(&s.velocities);
        self.pressure.clone_from(&s.pressure);
        self.density.clone_from(&s.density);
        self.surface.clone_from(&s.surface);
    }

    /// The stages of one step of size `dt`, numbered as in the paper's algorithm; the
    /// state is committed (time, step count, outflow) only when every stage succeeded.
    fn advance(&mut self, dt: f64) -> Result<StepInfo, StepError> {
        let (step, time) = (self.steps + 1, self.time);
        let mut clock = StageClock::start();
        // 1. Explicit stage (paper eq. 8): u* = uⁿ + Δt (ν∇²uⁿ + g + f), r* = rⁿ + Δt u*.
        self.explicit_stage(step, time, dt)?;
        self.notify(Stage::Explicit, step, time, dt);
        clock.lap(|t| &mut t.explicit);
        // 2. Neighbour lists at r*, then the number density n* (paper eq. 4).
        self.search_neighbors(step)?;
        clock.lap(|t| &mut t.neighbors);
        // 3. Free-surface detection (paper §2.3): n*ᵢ < β n⁰ ⇒ Pᵢ = 0.
        self.density_and_surface();
        self.notify(Stage::NumberDensity, step, time, dt);
        clock.lap(|t| &mut t.density);
        // 4. Pressure Poisson equation (paper eq. 11), by the scene's linear solver.
        let (report, assembly) = self.solve_pressure(step, dt)?;
        self.notify(Stage::Pressure, step, time, dt);
        clock.lap(|t| &mut t.solve);
        clock.times.assembly = assembly;
        clock.times.solve -= assembly;
        clock.times.solver_setup = report.setup_seconds;
        // 5. Correction (paper eq. 12): uⁿ⁺¹ = u* − (Δt/ρ)⟨∇P⟩, rⁿ⁺¹ = r* + Δt u'.
        self.correction_stage(dt);
        // 6. Collision correction (opt-in, Koshizuka et al. 1998).
        if let Some(c) = self.params.collision {
            self.collide(c.distance * self.params.l0, c.restitution);
        }
        // 7. No-penetration guard (`penetration`).
        let guarded = self.guard_stage();
        self.notify(Stage::Correction, step, time, dt);
        // 8. Health check (finite, below the runaway limit), then the step commits.
        let max_speed = self.health_check(step, time)?;
        self.max_speed = max_speed;
        self.time += dt;
        self.steps = step;
        clock.lap(|t| &mut t.correction);
        // 9. Measurements the scene asked for, then the outflow.
        self.measure();
        let left_domain = match self.params.outflow {
            Outflow::Error => 0,
            Outflow::Remove => self.remove_outside(),
        };
        self.notify(Stage::Committed, step, self.time, dt);
        clock.lap(|t| &mut t.measurement);
        Ok(StepInfo {
            step,
            time: self.time,
            dt,
            iterations: report.iterations,
            residual: report.residual,
            unknowns: self.system.unknowns(),
            nonzeros: self.system.off_diagonals(),
            free_surface: self.surface.iter().filter(|s| **s).count(),
            guarded,
            left_domain,
            retries: 0,
            max_speed,
            stages: clock.times,
        })
    }

    /// Stage 1: u* = uⁿ + Δt (ν∇²uⁿ + g + f), r* = rⁿ + Δt u* (paper eq. 8). The viscous
    /// term, and the neighbour search at rⁿ it needs, only when ν > 0; the user's body
    /// force f only when the hooks have one.
    fn explicit_stage(&mut self, step: u64, time: f64, dt: f64) -> Result<(), StepError> {
        let nf = self.fluid;
        let g = self.params.gravity;
        let viscous = self.params.viscosity > 0.0;
        let mut acc = std::mem::take(&mut self.scratch);
        if viscous {
            self.search_neighbors(step)?;
            acc.resize(nf, V::ZERO);
            let input = ViscousInput {
                ctx: self.context(),
                velocities: &self.velocities,
                fluid: nf,
                boundary_depth: &self.boundary_depth,
                viscosity: self.params.viscosity,
                l0: self.params.l0,
            };
            let (solids, positions) = (&self.solids, &self.positions);
            acc.par_iter_mut().enumerate().for_each(|(i, a)| {
                *a = viscous_acceleration(&input, i, || solids.wet_distance(positions[i]));
            });
        }
        let viscous_acc = &acc;
        let hooks = &*self.hooks;
        let body = hooks.has_body_force();
        self.velocities[..nf]
            .par_iter_mut()
            .zip(self.positions[..nf].par_iter_mut())
            .enumerate()
            .for_each(|(i, (u, r))| {
                let mut a = if viscous { viscous_acc[i] + g } else { g };
                if body {
                    a += hooks.body_force(time, i, *r);
                }
                *u += a * dt;
                *r += *u * dt;
            });
        self.scratch = acc;
        Ok(())
    }

    /// Stages 2–3: the number density n* (paper eq. 4) on the fresh neighbour lists, and
    /// the free-surface flags (paper §2.3).
    fn density_and_surface(&mut self) {
        number_density(&self.neighbors, &mut self.density);
        free_surface::detect(
            &self.params.free_surface,
            &self.density,
            &self.neighbors,
            self.lattice.n0,
            self.lattice.neighbors,
            &mut self.surface,
        );
    }

    /// Stage 5: u' = −(Δt/ρ)⟨∇P⟩ᵢ (paper eqs. 5 and 12, in the chosen gradient form),
    /// uⁿ⁺¹ = u* + u', rⁿ⁺¹ = r* + Δt u'.
    fn correction_stage(&mut self, dt: f64) {
        let nf = self.fluid;
        let mut du = std::mem::take(&mut self.scratch);
        du.resize(nf, V::ZERO);
        let mut p_hat = std::mem::take(&mut self.p_hat);
        let ctx = self.context();
        let form = self.params.gradient;
        let scale = -dt / self.params.density;
        if form == GradientForm::Corrected {
            // CMPS needs P̂ of every pressure particle first.
            p_hat.resize(self.fluid + self.wall, 0.0);
            p_hat
                .par_iter_mut()
                .enumerate()
                .for_each(|(i, h)| *h = minimum_neighbor_pressure(&ctx, &self.pressure, i));
            du.par_iter_mut().enumerate().for_each(|(i, d)| {
                *d = corrected_pressure_gradient(&ctx, &self.pressure, &p_hat, i) * scale
            });
        } else {
            du.par_iter_mut()
                .enumerate()
                .for_each(|(i, d)| *d = pressure_gradient(&ctx, &self.pressure, form, i) * scale);
        }
        self.velocities[..nf]
            .par_iter_mut()
            .zip(self.positions[..nf].par_iter_mut())
            .zip(du.par_iter())
            .for_each(|((u, r), d)| {
                *u += *d;
                *r += *d * dt;
            });
        self.p_hat = p_hat;
        self.scratch = du;
    }

    /// Stage 7: a fluid particle inside a solid, or whose path from rⁿ crossed one, goes
    /// back to its wetted surface, its velocity into the solid removed. Returns how many.
    fn guard_stage(&mut self) -> usize {
        let nf = self.fluid;
        self.solids.guard(
            &mut self.positions[..nf],
            &mut self.velocities[..nf],
            &self.start.positions,
            self.params.l0,
        )
    }

    /// Stage 8: every fluid particle finite and slower than the runaway limit. Returns
    /// |u|max, which sets the next Δt.
    fn health_check(&self, step: u64, time: f64) -> Result<f64, StepError> {
        let nf = self.fluid;
        let (bad, (vmax, fastest)) = self.velocities[..nf]
            .par_iter()
            .zip(self.positions[..nf].par_iter())
            .enumerate()
            .map(|(i, (u, r))| {
                let ok = u.is_finite() && r.is_finite();
                (if ok { usize::MAX } else { i }, (u.length(), i))
            })
            .reduce(
                || (usize::MAX, (0.0, 0)),
                |a, b| (a.0.min(b.0), if b.1.0 > a.1.0 { b.1 } else { a.1 }),
            );
        if bad != usize::MAX {
            let quantity = if self.positions[bad].is_finite() {
                "velocity"
            } else {
                "position"
            };
            return Err(StepError::NonFinite {
                step,
                time,
                particle: bad,
                quantity,
            });
        }
        if vmax > self.speed_limit {
            return Err(StepError::Runaway {
                step,
                time,
                particle: fastest,
                speed: vmax,
                limit: self.speed_limit,
            });
        }
        Ok(vmax)
    }

    /// Stage 9: obstacle forces and probes, only those the scene has (they read this
    /// step's neighbour lists, so they come before the outflow).
    fn measure(&mut self) {
        if !self.obstacles.is_empty() {
            // Built from the fields, not `context()`, so that the obstacles can be borrowed
            // mutably beside it.
            let ctx = OperatorContext {
                positions: &self.positions,
                neighbors: &self.neighbors,
                lattice: self.lattice,
                lattice_lap: self.lattice_lap,
                pressure_particles: self.fluid + self.wall,
            };
            for o in &mut self.obstacles {
                o.measure(
                    &ctx,
                    &self.pressure,
                    self.fluid,
                    self.params.density,
                    self.params.gravity,
                );
            }
        }
        if !self.probes.is_empty() {
            self.sample_probes();
        }
    }

    /// Removes the fluid particles outside the domain, keeping the order of the others;
    /// returns how many left.
    fn remove_outside(&mut self) -> usize {
        let nf = self.fluid;
        let grid = &self.grid;
        // Nearly every step removes nothing: test before allocating the mask.
        if self.positions[..nf].par_iter().all(|&p| grid.contains(p)) {
            return 0;
        }
        let keep: Vec<bool> = self.positions[..nf]
            .par_iter()
            .map(|&p| grid.contains(p))
            .collect();
        let gone = keep.iter().filter(|k| !**k).count();
        fn compact<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
            let mut w = 0;
            for r in 0..v.len() {
                if keep.get(r).copied().unwrap_or(true) {
                    v[w] = v[r];
                    w += 1;
                }
            }
            v.truncate(w);
        }
        compact(&mut self.positions, &keep);
        compact(&mut self.velocities, &keep);
        compact(&mut self.pressure, &keep);
        compact(&mut self.density, &keep);
        compact(&mut self.surface, &keep);
        self.fluid -= gone;
        self.left_domain += gone;
        for o in &mut self.obstacles {
            o.particles.shift(gone);
        }
        gone
    }

    /// Stage 4: assembles and solves the pressure system, then sets Pᵢ for every pressure
    /// particle (0 on the free surface, negative values clamped to 0).
    /// Returns the solver's report and the seconds spent assembling.
    fn solve_pressure(
        &mut self,
        step: u64,
        dt: f64,
    ) -> Result<(crate::solver::SolveReport, f64), StepError> {
        let time = self.time;
        let start = std::time::Instant::now();
        let coeffs = PoissonCoefficients {
            density: self.params.density,
            dt,
            compressibility: self.params.compressibility,
            spacing: self.params.l0,
        };
        let mut system = std::mem::take(&mut self.system);
        let input = SourceInput {
            ctx: self.context(),
            kernel: &self.kernel,
            re: self.re,
            velocities: &self.velocities,
            n_star: &self.density,
            density: self.params.density,
            dt,
        };
        let source = self.params.source;
        system.assemble(
            &input.ctx,
            &self.surface,
            |i| source.evaluate(&input, i),
            &coeffs,
        );
        // Sealed water (no free-surface particle in reach): with α = 0 its block of A is
        // singular, an error; with α > 0 its source is balanced to zero mean and its
        // pressure fixed to a minimum of zero after the solve (see `Parameters`).
        let sealed = system.sealed_clusters(&mut self.sealed);
        if sealed > 0 {
            if self.params.compressibility == 0.0 {
                let r = self.sealed.iter().position(|&l| l != NO_ROW).unwrap_or(0);
                let particle = system.particle(r);
                self.system = system;
                return Err(StepError::SingularPressureSystem {
                    step,
                    time,
                    particle,
                });
            }
            system.balance_sealed_sources(&self.sealed);
        }
        let assembly = start.elapsed().as_secs_f64();
        // Warm start from the previous pressure.
        let rows = system.unknowns();
        self.solution.resize(rows, 0.0);
        for (x, &i) in self.solution.iter_mut().zip(&system.particle_of) {
            *x = self.pressure[i as usize];
        }
        let result = self.solver.solve(&system, &mut self.solution);
        let report = match result {
            Ok(r) => r,
            Err(SolveFailure::NoConvergence {
                iterations,
                residual,
            }) => {
                self.system = system;
                return Err(StepError::PressureNotConverged {
                    step,
                    time,
                    iterations,
                    residual,
                });
            }
            Err(e) => {
                self.system = system;
                return Err(StepError::PressureSolveFailed {
                    step,
                    time,
                    source: e,
                });
            }
        };
        if sealed > 0 {
            system.gauge_sealed(&self.sealed, &mut self.solution);
        }
        if let Some(r) = self.solution.iter().position(|x| !x.is_finite()) {
            let particle = system.particle(r);
            self.system = system;
            return Err(StepError::NonFinite {
                step,
                time,
                particle,
                quantity: "pressure",
            });
        }
        let np = self.pressure_particles();
        let solution = &self.solution;
        let row_of = &system.row_of;
        self.pressure[..np]
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, p)| {
                let r = row_of[i];
                *p = if r == NO_ROW {
                    0.0
                } else {
                    solution[r as usize].max(0.0)
                };
            });
        self.system = system;
        Ok((report, assembly))
    }

    /// Stage 6: pairs closer than `dist` that approach each other exchange momentum as
    /// in an inelastic collision with restitution `e`: fluid–fluid pairs with equal
    /// masses, fluid–boundary pairs against a fixed particle of infinite mass.
    fn collide(&mut self, dist: f64, e: f64) {
        let nf = self.fluid;
        let d2 = dist * dist;
        let mut du = std::mem::take(&mut self.scratch);
        du.resize(nf, V::ZERO);
        let (pos, vel, nbs) = (&self.positions, &self.velocities, &self.neighbors);
        du.par_iter_mut().enumerate().for_each(|(i, d)| {
            let mut acc = V::ZERO;
            for nb in nbs.of(i) {
                let j = nb.j as usize;
                let r = pos[j] - pos[i];
                let r2 = r.length_squared();
                if r2 < d2 && r2 > 0.0 {
                    let approach = (vel[j] - vel[i]).dot(r);
                    if approach < 0.0 {
                        let share = if j < nf { 0.5 } else { 1.0 };
                        acc += r * (share * (1.0 + e) * approach / r2);
                    }
                }
            }
            *d = acc;
        });
        self.velocities[..nf]
            .par_iter_mut()
            .zip(du.par_iter())
            .for_each(|(u, d)| *u += *d);
        self.scratch = du;
    }

    /// Writes the CSV row (when `row`) and a frame when one is due, after step `step` (0:
    /// the state at build; a new run writes its t = 0 row, a resumed run, whose rows up
    /// to the checkpoint are kept, none).
    pub(crate) fn write_output(&mut self, step: u64, row: bool) -> Result<(), StepError> {
        let Some(out) = self.output.as_mut() else {
            return Ok(());
        };
        let fail = |(path, e): (std::path::PathBuf, std::io::Error)| StepError::Output {
            step,
            path: path.display().to_string(),
            source: std::sync::Arc::new(e),
        };
        if row {
            self.row.clear();
            self.row.push(self.time);
            for o in &self.obstacles {
                self.row.extend((0..V::DIM).map(|k| o.force.get(k)));
            }
            self.row.extend_from_slice(&self.probe_values);
            out.row(&self.row).map_err(fail)?;
        }
        if out.frame_due(self.time) {
            out.frame(&Frame {
                time: self.time,
                positions: &self.positions,
                velocities: &self.velocities,
                pressure: &self.pressure,
                density: &self.density,
                surface: &self.surface,
                fluid: self.fluid,
                wall: self.wall,
            })
            .map_err(fail)?;
        }
        Ok(())
    }

    pub(crate) fn sample_probes(&mut self) {
        let input = ProbeInput {
            positions: &self.positions,
            velocities: &self.velocities,
            pressure: &self.pressure,
            fluid: self.fluid,
            pressure_particles: self.pressure_particles(),
            l0: self.params.l0,
            re: self.re,
        };
        self.probe_values.clear();
        for p in &self.probes {
            p.sample(&input, &mut self.probe_values);
        }
    }

    /// Steps until the simulated time reaches `t_end`; returns the last step's info (the
    /// default info if no step was needed).
    pub fn run_until(&mut self, t_end: f64) -> Result<StepInfo, StepError> {
        let mut last = StepInfo {
            time: self.time,
            ..StepInfo::default()
        };
        while self.time < t_end {
            last = self.step()?;
        }
        Ok(last)
    }

    /// Saves the state of the run (written to a temporary name, then renamed), with the
    /// fingerprint of its scene and the progress of its output. Resume with
    /// [`SimulationBuilder::resume_from`] on the same scene.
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
                fluid: self.fluid,
                wall: self.wall,
                time: self.time,
                steps: self.steps,
                max_speed: self.max_speed,
                fingerprint: self.fingerprint.clone(),
                output: self
                    .output
                    .as_ref()
                    .map(Output::progress)
                    .unwrap_or_default(),
                positions: std::borrow::Cow::Borrowed(&self.positions),
                velocities: std::borrow::Cow::Borrowed(&self.velocities),
                pressure: std::borrow::Cow::Borrowed(&self.pressure),
            },
        )
    }

    /// The parameters of the run.
    pub fn parameters(&self) -> &Parameters<V> {
        &self.params
    }
    /// Lattice constants (n⁰, λ, N⁰) of the number-density radius rₑ.
    pub fn lattice(&self) -> LatticeConstants {
        self.lattice
    }
    /// Lattice constants of the Laplacian radius rₑ,ₗₐₚ.
    pub fn lattice_laplacian(&self) -> LatticeConstants {
        self.lattice_lap
    }
    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// All particle positions (fluid first, then wall, then dummy).
    pub fn positions(&self) -> &[V] {
        &self.positions
    }
    /// All particle velocities.
    pub fn velocities(&self) -> &[V] {
        &self.velocities
    }
    /// All particle pressures (Pa) (zero for dummy particles).
    pub fn pressures(&self) -> &[f64] {
        &self.pressure
    }
    /// Number density n* of the fluid and wall particles at the last step.
    pub fn number_densities(&self) -> &[f64] {
        &self.density
    }
    /// Free-surface flags of the fluid and wall particles at the last step.
    pub fn free_surface(&self) -> &[bool] {
        &self.surface
    }
    /// The kind of particle `i`.
    pub fn kind(&self, i: usize) -> ParticleKind {
        if i < self.fluid {
            ParticleKind::Fluid
        } else if i < self.fluid + self.wall {
            ParticleKind::Wall
        } else {
            ParticleKind::Dummy
        }
    }
    /// Total number of particles.
    pub fn particle_count(&self) -> usize {
        self.positions.len()
    }
    /// Number of fluid particles (indices `0..fluid_count()`).
    pub fn fluid_count(&self) -> usize {
        self.fluid
    }
    /// Number of wall particles (they follow the fluid).
    pub fn wall_count(&self) -> usize {
        self.wall
    }
    /// Fluid particles removed at build for overlapping a solid ([`FluidOverlap::Remove`](crate::FluidOverlap::Remove)).
    pub fn removed_fluid(&self) -> usize {
        self.removed_fluid
    }
    /// Fluid particles removed so far for leaving the domain ([`Outflow::Remove`]).
    pub fn left_domain(&self) -> usize {
        self.left_domain
    }
    /// Where the scene's shapes landed on the lattice: the water each fluid shape got, and
    /// how far each wall layer's effective surface stands from its shape's surface.
    pub fn scene_report(&self) -> &SceneReport<V> {
        &self.report
    }
    /// The simulation domain.
    pub fn domain(&self) -> Aabb<V> {
        self.domain
    }
    /// The obstacles, with their last measured force.
    pub fn obstacles(&self) -> &[Obstacle<V>] {
        &self.obstacles
    }
    /// The obstacle named `name`.
    pub fn obstacle(&self, name: &str) -> Option<&Obstacle<V>> {
        self.obstacles.iter().find(|o| o.name == name)
    }
    /// The fluid particles' velocities, to set initial conditions (a wave's orbital
    /// velocity, a current). Wall and dummy particles stand still and are not included.
    /// The next step checks that every value is finite and takes |u|max from them for
    /// its Δt.
    pub fn fluid_velocities_mut(&mut self) -> &mut [V] {
        self.refresh = true;
        &mut self.velocities[..self.fluid]
    }
    /// The fluid particles' positions, to set initial conditions (a displaced free
    /// surface). Keep the particles inside the domain (or they leave it at the next step,
    /// see [`Parameters::outflow`]), out of the solids (the no-penetration guard puts them
    /// back) and about l₀ apart (the number density of the lattice, n⁰, is the
    /// incompressibility target): moving them closer makes pressure, farther makes free
    /// surface. The next step checks that every value is finite.
    pub fn fluid_positions_mut(&mut self) -> &mut [V] {
        self.refresh = true;
        &mut self.positions[..self.fluid]
    }
    /// The values of the probe named `name` after the last step (its
    /// [`Probe::columns`], in order).
    pub fn probe(&self, name: &str) -> Option<&[f64]> {
        let mut at = 0;
        for p in &self.probes {
            let n = p.column_count();
            if p.name == name {
                return self.probe_values.get(at..at + n);
            }
            at += n;
        }
        None
    }
    /// The probes of the scene.
    pub fn probes(&self) -> &[Probe<V>] {
        &self.probes
    }
    /// The values of every probe after the last step (at build: of the initial state, with
    /// every pressure 0, as no pressure has been solved yet), concatenated in probe order
    /// (see [`Probe::columns`]).
    pub fn probe_values(&self) -> &[f64] {
        &self.probe_values
    }
    /// The support radii rₑ and rₑ,ₗₐₚ (m).
    pub fn radii(&self) -> (f64, f64) {
        (self.re, self.re_lap)
    }
}

impl<V: Vector, K: Kernel> std::fmt::Debug for Simulation<V, K> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("dimension", &V::DIM)
            .field("fluid", &self.fluid)
            .field("wall", &self.wall)
            .field("dummy", &(self.positions.len() - self.fluid - self.wall))
            .field("time", &self.time)
            .field("steps", &self.steps)
            .finish_non_exhaustive()
    }
}
