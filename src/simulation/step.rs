//! The semi-implicit time step (Koshizuka & Oka 1996; paper eqs. 8–12): one method per
//! stage, called in order by [`Simulation::step`].

use crate::dynamics::body::PlaceError;
use crate::dynamics::motion::RigidAcceleration;
use crate::error::StepError;
use crate::measure::output::Frame;
use crate::measure::probe::{Carrier, ProbeInput};
use crate::operators::free_surface;
use crate::operators::gradient::{
    GradientForm, corrected_pressure_gradient, minimum_neighbor_pressure,
    piezometric_pressure_gradient, pressure_gradient,
};
use crate::operators::kernel::Kernel;
use crate::operators::neighbors::PairWeights;
use crate::operators::number_density::number_density;
use crate::operators::shifting::{ShiftInput, shift};
use crate::operators::viscosity::{ViscousInput, viscous_acceleration};
use crate::pressure::incompressibility::{NO_ROW, PoissonCoefficients};
use crate::pressure::solver::{SolveFailure, SolveReport};
use crate::pressure::source::SourceInput;
use crate::simulation::hooks::{Stage, StageView};
use crate::simulation::info::{StageTimes, StepInfo};
use crate::simulation::params::{CollisionStage, CourantLimits, Outflow, Shifting, TimeStep};
use crate::simulation::state::{Simulation, context};
use crate::space::Vector;
use rayon::prelude::*;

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
        *slot(&mut self.times) += (now - self.last).as_secs_f64();
        self.last = now;
    }
}

impl<V: Vector, K: Kernel> Simulation<V, K> {
    /// Bins the particles and rebuilds the neighbour lists at the current positions: the
    /// fluid's grid every step, the solids' only when they move or the counts changed
    /// (then the wall particles' solid neighbours are found again, `StandingSolids`).
    fn search_neighbors(&mut self, step: u64) -> Result<(), StepError> {
        let nf = self.state.fluid;
        let positions = &self.state.positions;
        let pair = PairWeights::new(&self.config.kernel, self.config.re, self.config.re_lap);
        let result = match self.config.params.outflow {
            Outflow::Error => self.work.grid.bin_range(positions, 0..nf),
            // Particles outside are left out of the grid; non-finite ones still fail.
            Outflow::Remove => match self.work.grid.bin_range_inside(positions, 0..nf) {
                0 => Ok(()),
                _ => match positions[..nf].iter().position(|p| !p.is_finite()) {
                    Some(i) => Err(i),
                    None => Ok(()),
                },
            },
        }
        .and_then(|()| {
            self.work.solids.prepare(
                positions,
                nf,
                self.state.wall,
                !self.scene.bodies.is_empty(),
                &pair,
            )
        });
        if let Err(i) = result {
            let position = self.state.positions[i];
            return Err(if position.is_finite() {
                StepError::ParticleLeftDomain {
                    step,
                    time: self.state.time,
                    particle: i,
                    position: position.to_vec(),
                }
            } else {
                StepError::NonFinite {
                    step,
                    time: self.state.time,
                    particle: i,
                    quantity: "position",
                }
            });
        }
        let rows = self.state.pressure_particles();
        self.work.neighbors_current = true;
        self.work.neighbors.rebuild_split(
            &self.work.grid,
            self.work.solids.search(),
            &self.state.positions,
            rows,
            &pair,
        );
        Ok(())
    }

    /// The step size for the next step: [`TimeStep::Fixed`]'s, or the limits of
    /// [`CourantLimits`]: the Courant limit C l₀ / |u|max, the wave limit
    /// C_g l₀ / √(|g| H) with H the water's depth along g, the cap Δt_max, and the
    /// viscous limit 0.2 l₀²/ν when ν > 0.
    pub fn next_dt(&self) -> f64 {
        match self.config.params.time_step {
            TimeStep::Fixed(dt) => dt,
            TimeStep::Courant(CourantLimits {
                courant,
                wave_courant,
                max,
            }) => {
                let p = &self.config.params;
                let mut dt = max;
                // The fluid's and the moving bodies' fastest particle.
                let speed = self.state.max_speed.max(self.scene.bodies.max_speed);
                if speed > 0.0 {
                    dt = dt.min(courant * p.l0 / speed);
                }
                let g = p.gravity.length();
                if wave_courant > 0.0 && g > 0.0 {
                    let wave = (g * self.water_depth(p.gravity * (-1.0 / g))).sqrt();
                    if wave > 0.0 {
                        dt = dt.min(wave_courant * p.l0 / wave);
                    }
                }
                if p.viscosity > 0.0 {
                    dt = dt.min(0.2 * p.l0 * p.l0 / p.viscosity);
                }
                dt
            }
        }
    }

    /// H: the depth of the water along the unit vector `up` (against g): the longest run
    /// of fluid heights without a gap of l₀ (heights binned at l₀, the number of
    /// occupied bins in a row, times l₀). In still water it is the depth; a jet or a
    /// run-up that hangs together counts with its water, a droplet thrown clear of it
    /// does not (0 without fluid).
    fn water_depth(&self, up: V) -> f64 {
        let heights = &self.state.positions[..self.state.fluid];
        if heights.is_empty() {
            return 0.0;
        }
        let (lo, hi) = heights
            .par_iter()
            .map(|r| {
                let z = r.dot(up);
                (z, z)
            })
            .reduce(
                || (f64::INFINITY, f64::NEG_INFINITY),
                |a, b| (a.0.min(b.0), a.1.max(b.1)),
            );
        // Bins l₀ wide centred on lo + k l₀, so that the layers of a lattice fall into
        // bins of their own; the domain bounds their number, a cap keeps a
        // pathological one in memory.
        const MAX_BINS: f64 = (1 << 20) as f64;
        let width = self.config.params.l0.max((hi - lo) / MAX_BINS);
        let bins = ((hi - lo) / width).round() as usize + 1;
        let bin = |z: f64| (((z - lo) / width).round() as usize).min(bins - 1);
        let occupied = heights
            .par_chunks(4096)
            .fold(
                || vec![false; bins],
                |mut seen, chunk| {
                    for r in chunk {
                        seen[bin(r.dot(up))] = true;
                    }
                    seen
                },
            )
            .reduce(
                || vec![false; bins],
                |mut a, b| {
                    a.iter_mut().zip(b).for_each(|(x, y)| *x |= y);
                    a
                },
            );
        let (mut run, mut longest) = (0usize, 0usize);
        for &o in &occupied {
            run = if o { run + 1 } else { 0 };
            longest = longest.max(run);
        }
        longest as f64 * width
    }

    /// Advances one time step: the stages of the semi-implicit algorithm (paper eqs. 8–12).
    ///
    /// The step is a transaction: when it fails, the particles' positions, velocities,
    /// pressures, number densities and free-surface flags are restored to what they were
    /// before it, so the simulation can be saved, changed or stepped again. With
    /// [`Parameters::retry`](crate::Parameters::retry) a numerical failure ([`StepError::is_numerical`]) is retried with
    /// a smaller Δt, a bounded number of times.
    ///
    /// # Errors
    ///
    /// A [`StepError`] naming the step, the time and, where there is one, the particle.
    /// [`StepError::Output`] comes after the step itself succeeded: the state has advanced
    /// and only this step's output is missing.
    pub fn step(&mut self) -> Result<StepInfo, StepError> {
        if self.state.refresh {
            self.refresh_fluid_state()?;
        }
        let mut dt = self.next_dt();
        let time = self.state.time;
        if time + dt <= time {
            return Err(StepError::TimeStepTooSmall {
                step: self.state.steps + 1,
                time,
                dt,
            });
        }
        self.save_start();
        let mut retries = 0;
        let mut info = loop {
            match self.advance(dt) {
                Ok(info) => break info,
                Err(e) => {
                    self.restore_start();
                    match self.config.params.retry {
                        // A retry whose step would not advance the time cannot help: the
                        // failure it would retry is the one to report.
                        Some(r)
                            if e.is_numerical()
                                && retries < r.attempts
                                && time + dt * r.factor > time =>
                        {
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

    /// After the user changed the fluid state: every value finite, a particle inside a
    /// solid put back on its surface, |u|max recomputed for the next Δt.
    fn refresh_fluid_state(&mut self) -> Result<(), StepError> {
        let nf = self.state.fluid;
        self.work.neighbors_current = false;
        for i in 0..nf {
            let (r, u) = (self.state.positions[i], self.state.velocities[i]);
            if !(r.is_finite() && u.is_finite()) {
                return Err(StepError::NonFinite {
                    step: self.state.steps + 1,
                    time: self.state.time,
                    particle: i,
                    quantity: if r.is_finite() {
                        "velocity"
                    } else {
                        "position"
                    },
                });
            }
        }
        // A particle put inside a solid goes back onto its wetted surface, without its
        // velocity into it, before the pressure sees it (the no-penetration guard, with
        // no path to follow).
        let start = self.state.positions[..nf].to_vec();
        self.scene.solids.guard(
            &mut self.state.positions[..nf],
            &mut self.state.velocities[..nf],
            &start,
            self.config.params.l0,
        );
        self.state.max_speed = self.state.velocities[..nf]
            .iter()
            .map(|u| u.length())
            .fold(0.0, f64::max);
        self.state.refresh = false;
        Ok(())
    }

    /// Calls the user's [`StepHooks::after_stage`].
    fn notify(&mut self, stage: Stage, step: u64, time: f64, dt: f64) {
        let view = StageView {
            stage,
            step,
            time,
            dt,
            positions: &self.state.positions,
            velocities: &self.state.velocities,
            pressures: &self.state.pressure,
            fluid: self.state.fluid,
            fluid_ids: &self.state.ids,
        };
        self.hooks.after_stage(&view);
    }

    /// Copies the state a step overwrites into `self.work.start`.
    fn save_start(&mut self) {
        let nf = self.state.fluid;
        let s = &mut self.work.start;
        s.positions.clear();
        s.positions.extend_from_slice(&self.state.positions[..nf]);
        s.velocities.clear();
        s.velocities.extend_from_slice(&self.state.velocities[..nf]);
        s.pressure.clone_from(&self.state.pressure);
        s.density.clone_from(&self.state.density);
        s.surface.clone_from(&self.state.surface);
    }

    /// Puts back the state saved by `save_start` (a failed step removes no particle, so
    /// the counts still match).
    fn restore_start(&mut self) {
        let nf = self.state.fluid;
        let s = &self.work.start;
        self.state.positions[..nf].copy_from_slice(&s.positions);
        self.state.velocities[..nf].copy_from_slice(&s.velocities);
        self.state.pressure.clone_from(&s.pressure);
        self.state.density.clone_from(&s.density);
        self.state.surface.clone_from(&s.surface);
        if !self.scene.bodies.is_empty() {
            // Where they were at the start of the step, which succeeded then.
            let _ = self.place_bodies(self.state.time);
        }
    }

    /// Stage 10: advances every floating body by `dt` under gravity and its obstacle's
    /// force and torque, then keeps it out of the other solids: where one of its wall
    /// particles is closer than l₀/2 to another solid (its surface inside theirs),
    /// frictionless, inelastic impulses stop the approach, moving and turning the body,
    /// and the body moves out along that solid's normal (`dynamics::contact`).
    fn float_bodies(&mut self, dt: f64) {
        let p = &self.config.params;
        self.scene.bodies.advance_floating(
            dt,
            p.gravity,
            p.l0,
            self.state.fluid + self.state.wall,
            &mut self.scene.solids,
            &mut self.scene.obstacles,
        );
    }

    /// Stage 0: every moving body's particles where its motion puts them at `t`, with
    /// its velocity (only in scenes with moving bodies).
    pub(crate) fn place_bodies(&mut self, t: f64) -> Result<(), PlaceError> {
        let grid = &self.work.grid;
        self.scene.bodies.place(
            t,
            &mut self.state.positions,
            &mut self.state.velocities,
            &mut self.scene.solids,
            &mut self.scene.obstacles,
            |q| grid.contains(q),
        )
    }

    /// The stages of one step of size `dt`, numbered as in the paper's algorithm; the
    /// state is committed (time, step count, outflow) only when every stage succeeded.
    fn advance(&mut self, dt: f64) -> Result<StepInfo, StepError> {
        let (step, time) = (self.state.steps + 1, self.state.time);
        let mut clock = StageClock::start();
        // 0. Moving bodies to tⁿ⁺¹ (prescribed motion), so that the pressure sees the
        // walls where they will be; none may cross more than l₀ in the step, by its speed
        // times Δt or by the distance its particles moved (a motion that jumps).
        if !self.scene.bodies.is_empty() {
            self.place_bodies(time + dt).map_err(|e| match e {
                PlaceError::NonFinite { body } => StepError::InvalidMotion {
                    step,
                    time: time + dt,
                    body,
                    reason: "a position, rotation or velocity is not finite".into(),
                },
                PlaceError::NotRigid { body, error } => StepError::InvalidMotion {
                    step,
                    time: time + dt,
                    body,
                    reason: format!(
                        "its rotation is not orthonormal (|R^T R - I| reaches {error:e}, above 1e-6): it would scale or shear the body"
                    ),
                },
                PlaceError::LeftDomain { body, position } => StepError::BodyLeftDomain {
                    step,
                    time: time + dt,
                    body,
                    position,
                },
            })?;
            let bodies = &self.scene.bodies;
            let l0 = self.config.params.l0;
            let (speed, jump) = (bodies.max_speed, bodies.max_jump);
            if speed * dt > l0 || jump > l0 {
                let (k, distance) = if speed * dt >= jump {
                    (bodies.fastest, speed * dt)
                } else {
                    (bodies.farthest, jump)
                };
                return Err(StepError::BodyTooFast {
                    step,
                    time,
                    body: bodies.list[k].name.clone(),
                    speed: distance / dt,
                    dt,
                    distance,
                });
            }
        }
        // 1. Explicit stage (paper eq. 8): u* = uⁿ + Δt (ν∇²uⁿ + g + f), r* = rⁿ + Δt u*.
        self.explicit_stage(step, time, dt)?;
        clock.lap(|t| &mut t.explicit);
        // 1½. Collision correction on the predicted state u*, r* (opt-in,
        // `CollisionStage::Predicted`; Koshizuka et al. 1998).
        if let Some(c) = self.config.params.collision
            && c.stage == CollisionStage::Predicted
        {
            self.collide_predicted(
                step,
                c.distance_over_l0 * self.config.params.l0,
                c.restitution,
                dt,
            )?;
            clock.lap(|t| &mut t.correction);
        }
        self.notify(Stage::Explicit, step, time, dt);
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
        // 6. Collision correction on uⁿ⁺¹ (opt-in, Koshizuka et al. 1998;
        // `CollisionStage::Corrected`).
        if let Some(c) = self.config.params.collision
            && c.stage == CollisionStage::Corrected
        {
            self.collide(c.distance_over_l0 * self.config.params.l0, c.restitution);
        }
        // 6½. Particle shifting (opt-in, Lind et al. 2012): δr = −A l₀ U Δt ∇C.
        if let Some(s) = self.config.params.shifting {
            self.shift_particles(s, dt);
        }
        // 7. No-penetration guard (`penetration`).
        let guarded = self.guard_stage();
        self.notify(Stage::Correction, step, time, dt);
        // 8. Health check (finite, below the runaway limit), then the step commits.
        let max_speed = self.health_check(step, time)?;
        self.state.max_speed = max_speed;
        self.state.time += dt;
        self.state.steps = step;
        clock.lap(|t| &mut t.correction);
        // 9. Measurements the scene asked for, then the outflow.
        self.measure();
        // 10. Floating bodies: velocity, then pose, from this step's pressure force and
        // torque (symplectic Euler, `dynamics::floating`); the next step's stage 0 puts
        // their particles there.
        if self.scene.bodies.floating > 0 {
            self.float_bodies(dt);
        }
        let left_domain = match self.config.params.outflow {
            Outflow::Error => 0,
            Outflow::Remove => self.remove_outside(),
        };
        clock.lap(|t| &mut t.measurement);
        // 11. The fluid re-sorted in memory by cell, when due (opt-in, `memory_order`).
        if let Some(k) = self.config.params.sort_fluid_every
            && step % u64::from(k) == 0
        {
            self.sort_fluid_by_cell();
            clock.lap(|t| &mut t.neighbors);
        }
        self.notify(Stage::Committed, step, self.state.time, dt);
        Ok(StepInfo {
            step,
            time: self.state.time,
            dt,
            iterations: report.iterations,
            residual: report.residual,
            unknowns: self.work.system.unknowns(),
            nonzeros: self.work.system.off_diagonals(),
            free_surface: self.state.surface.iter().filter(|s| **s).count(),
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
        let nf = self.state.fluid;
        let g = self.config.params.gravity;
        let viscous = self.config.params.viscosity > 0.0;
        if viscous {
            self.search_neighbors(step)?;
        }
        let acc = &mut self.work.scratch;
        if viscous {
            acc.resize(nf, V::ZERO);
            let input = ViscousInput {
                ctx: context(&self.config, &self.state, &self.work.neighbors),
                velocities: &self.state.velocities,
                fluid: nf,
                boundary_depth: &self.scene.boundary_depth,
                viscosity: self.config.params.viscosity,
                l0: self.config.params.l0,
            };
            let (solids, positions) = (&self.scene.solids, &self.state.positions);
            acc.par_iter_mut().enumerate().for_each(|(i, a)| {
                *a = viscous_acceleration(&input, i, || solids.wet_distance(positions[i]));
            });
        }
        let viscous_acc = &*acc;
        let hooks = &*self.hooks;
        let body = hooks.has_body_force();
        self.state.velocities[..nf]
            .par_iter_mut()
            .zip(self.state.positions[..nf].par_iter_mut())
            .enumerate()
            .for_each(|(i, (u, r))| {
                let mut a = if viscous { viscous_acc[i] + g } else { g };
                if body {
                    a += hooks.body_force(time, i, *r);
                }
                *u += a * dt;
                *r += *u * dt;
            });
        Ok(())
    }

    /// Stages 2–3: the number density n* (paper eq. 4) on the fresh neighbour lists, and
    /// the free-surface flags (paper §2.3).
    fn density_and_surface(&mut self) {
        number_density(&self.work.neighbors, &mut self.state.density);
        let criterion = &self.config.params.free_surface;
        free_surface::detect(
            criterion,
            &self.state.density,
            &self.work.neighbors,
            self.config.lattice.n0,
            self.config.lattice.neighbors,
            &mut self.state.surface,
        );
        if let Some(test) = &criterion.asymmetry {
            let mut surface = std::mem::take(&mut self.state.surface);
            let ctx = context(&self.config, &self.state, &self.work.neighbors);
            free_surface::narrow_by_asymmetry(
                test,
                &ctx,
                &self.state.density,
                self.config.flat_asymmetry,
                &mut surface,
            );
            self.state.surface = surface;
        }
    }

    /// Stage 6½: particle shifting (Lind et al. 2012; `operators::shifting`), δrᵢ from the
    /// concentration gradient at the corrected positions, applied to every fluid particle
    /// at once.
    fn shift_particles(&mut self, shifting: Shifting, dt: f64) {
        let nf = self.state.fluid;
        let l0 = self.config.params.l0;
        let input = ShiftInput {
            ctx: context(&self.config, &self.state, &self.work.neighbors),
            kernel: &self.config.kernel,
            re: self.config.re,
            velocities: &self.state.velocities,
            surface: &self.state.surface,
            fluid: nf,
            coefficient: shifting.coefficient,
            speed: shifting.speed,
            max: shifting.max_over_l0 * l0,
            l0,
            dt,
        };
        let out = &mut self.work.shift;
        out.resize(nf, V::ZERO);
        out.par_iter_mut()
            .enumerate()
            .for_each(|(i, d)| *d = shift(&input, i));
        self.state.positions[..nf]
            .par_iter_mut()
            .zip(out.par_iter())
            .for_each(|(r, d)| *r += *d);
    }

    /// Stage 5: u' = −(Δt/ρ)⟨∇P⟩ᵢ (paper eqs. 5 and 12, in the chosen gradient form),
    /// uⁿ⁺¹ = u* + u', rⁿ⁺¹ = r* + Δt u'.
    fn correction_stage(&mut self, dt: f64) {
        let nf = self.state.fluid;
        let du = &mut self.work.scratch;
        du.resize(nf, V::ZERO);
        let p_hat = &mut self.work.p_hat;
        let ctx = context(&self.config, &self.state, &self.work.neighbors);
        let form = self.config.params.gradient;
        let scale = -dt / self.config.params.density;
        if form == GradientForm::Corrected {
            // CMPS needs P̂ of every pressure particle first.
            p_hat.resize(self.state.fluid + self.state.wall, 0.0);
            p_hat
                .par_iter_mut()
                .enumerate()
                .for_each(|(i, h)| *h = minimum_neighbor_pressure(&ctx, &self.state.pressure, i));
            du.par_iter_mut().enumerate().for_each(|(i, d)| {
                *d = corrected_pressure_gradient(&ctx, &self.state.pressure, p_hat, i) * scale
            });
        } else if form == GradientForm::MinimumPiezometric {
            let rho_g = self.config.params.gravity * self.config.params.density;
            let surface = &self.state.surface;
            du.par_iter_mut().enumerate().for_each(|(i, d)| {
                *d = piezometric_pressure_gradient(&ctx, &self.state.pressure, rho_g, surface[i], i)
                    * scale
            });
        } else {
            du.par_iter_mut().enumerate().for_each(|(i, d)| {
                *d = pressure_gradient(&ctx, &self.state.pressure, form, i) * scale
            });
        }
        self.state.velocities[..nf]
            .par_iter_mut()
            .zip(self.state.positions[..nf].par_iter_mut())
            .zip(du.par_iter())
            .for_each(|((u, r), d)| {
                *u += *d;
                *r += *d * dt;
            });
    }

    /// Stage 7: a fluid particle inside a solid, or whose path from rⁿ crossed one, goes
    /// back to its wetted surface, its velocity into the solid removed. Returns how many.
    fn guard_stage(&mut self) -> usize {
        let nf = self.state.fluid;
        self.scene.solids.guard(
            &mut self.state.positions[..nf],
            &mut self.state.velocities[..nf],
            &self.work.start.positions,
            self.config.params.l0,
        )
    }

    /// Stage 8: every fluid particle finite and slower than the runaway limit. Returns
    /// |u|max, which sets the next Δt.
    fn health_check(&self, step: u64, time: f64) -> Result<f64, StepError> {
        let nf = self.state.fluid;
        let (bad, (vmax, fastest)) = self.state.velocities[..nf]
            .par_iter()
            .zip(self.state.positions[..nf].par_iter())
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
            let quantity = if self.state.positions[bad].is_finite() {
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
        if vmax > self.config.speed_limit {
            return Err(StepError::Runaway {
                step,
                time,
                particle: fastest,
                speed: vmax,
                limit: self.config.speed_limit,
            });
        }
        Ok(vmax)
    }

    /// Stage 9: obstacle forces and probes, only those the scene has (they read this
    /// step's neighbour lists, so they come before the outflow).
    fn measure(&mut self) {
        if !self.scene.obstacles.is_empty() {
            let ctx = context(&self.config, &self.state, &self.work.neighbors);
            for o in &mut self.scene.obstacles {
                o.measure(
                    &ctx,
                    &self.state.pressure,
                    self.state.fluid,
                    self.config.params.density,
                    self.config.params.gravity,
                    self.config.params.l0,
                );
            }
        }
        if !self.scene.probes.is_empty() {
            self.sample_probes();
        }
    }

    /// Removes the fluid particles outside the domain, keeping the order of the others;
    /// returns how many left.
    fn remove_outside(&mut self) -> usize {
        let nf = self.state.fluid;
        let grid = &self.work.grid;
        // Nearly every step removes nothing: test before allocating the mask.
        if self.state.positions[..nf]
            .par_iter()
            .all(|&p| grid.contains(p))
        {
            return 0;
        }
        let keep: Vec<bool> = self.state.positions[..nf]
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
        compact(&mut self.state.positions, &keep);
        compact(&mut self.state.velocities, &keep);
        compact(&mut self.state.pressure, &keep);
        compact(&mut self.state.density, &keep);
        compact(&mut self.state.surface, &keep);
        compact(&mut self.state.ids, &keep);
        self.state.fluid -= gone;
        self.state.left_domain += gone;
        self.work.neighbors_current = false;
        for o in &mut self.scene.obstacles {
            o.particles.shift(gone);
        }
        self.scene.bodies.shift(gone);
        gone
    }

    /// Stage 4: assembles and solves the pressure system, then sets Pᵢ for every pressure
    /// particle (0 on the free surface, negative values clamped to 0).
    /// Returns the solver's report and the seconds spent assembling.
    fn solve_pressure(&mut self, step: u64, dt: f64) -> Result<(SolveReport, f64), StepError> {
        let time = self.state.time;
        let start = std::time::Instant::now();
        let coeffs = PoissonCoefficients {
            density: self.config.params.density,
            dt,
            compressibility: self.config.params.compressibility,
            spacing: self.config.params.l0,
        };
        let system = &mut self.work.system;
        let input = SourceInput {
            ctx: context(&self.config, &self.state, &self.work.neighbors),
            kernel: &self.config.kernel,
            re: self.config.re,
            velocities: &self.state.velocities,
            n_star: &self.state.density,
            density: self.config.params.density,
            dt,
        };
        let source = self.config.params.source;
        let ctx = &input.ctx;
        match &self.config.higher_order_laplacian {
            None => system.assemble(
                ctx,
                &self.state.surface,
                |i| source.evaluate(&input, i),
                |_, nb| nb.w,
                &coeffs,
            ),
            Some(hl) => {
                let (kernel, positions) = (&self.config.kernel, ctx.positions());
                system.assemble(
                    ctx,
                    &self.state.surface,
                    |i| source.evaluate(&input, i),
                    |i, nb| hl.weight(kernel, (positions[nb.j as usize] - positions[i]).length()),
                    &coeffs,
                )
            }
        }
        // Sealed water (no free-surface particle in reach): with α = 0 its block of A is
        // singular, an error; with α > 0 its source is balanced to zero mean and its
        // pressure fixed to a minimum of zero after the solve (see `Parameters`).
        let sealed = system.sealed_clusters(&mut self.work.sealed);
        if sealed > 0 {
            if self.config.params.compressibility == 0.0 {
                let r = self
                    .work
                    .sealed
                    .iter()
                    .position(|&l| l != NO_ROW)
                    .unwrap_or(0);
                let particle = system.particle(r);
                return Err(StepError::SingularPressureSystem {
                    step,
                    time,
                    particle,
                });
            }
            system.balance_sealed_sources(&self.work.sealed);
        }
        let assembly = start.elapsed().as_secs_f64();
        // Warm start from the previous pressure.
        let rows = system.unknowns();
        self.work.solution.resize(rows, 0.0);
        for (x, &i) in self.work.solution.iter_mut().zip(&system.particle_of) {
            *x = self.state.pressure[i as usize];
        }
        let result = self.solver.solve(system, &mut self.work.solution);
        let mut report = match result {
            Ok(r) => r,
            Err(SolveFailure::NoConvergence {
                iterations,
                residual,
            }) => {
                return Err(StepError::PressureNotConverged {
                    step,
                    time,
                    iterations,
                    residual,
                });
            }
            Err(e) => {
                return Err(StepError::PressureSolveFailed {
                    step,
                    time,
                    source: e,
                });
            }
        };
        if !self.solver.verifies_residual() {
            let actual =
                system.relative_residual(&self.work.solution, &mut self.work.residual_scratch);
            // A non-finite solution is reported below, naming the particle.
            if actual.is_finite() && actual > 10.0 * report.residual.max(1e-7) {
                return Err(StepError::PressureSolveFailed {
                    step,
                    time,
                    source: SolveFailure::MisreportedResidual {
                        reported: report.residual,
                        actual,
                    },
                });
            }
            report.residual = actual;
        }
        if sealed > 0 {
            let g = self.config.params.gravity;
            let up = if g.length() > 0.0 {
                g * (-1.0 / g.length())
            } else {
                V::unit(V::DIM - 1)
            };
            let positions = &self.state.positions;
            system.gauge_sealed(
                &self.work.sealed,
                &mut self.work.solution,
                self.state.fluid,
                self.config.params.l0,
                |i| positions[i].dot(up),
            );
        }
        if let Some(r) = self.work.solution.iter().position(|x| !x.is_finite()) {
            let particle = system.particle(r);
            return Err(StepError::NonFinite {
                step,
                time,
                particle,
                quantity: "pressure",
            });
        }
        // Negative pressures are cut to zero (water does not sustain tension at a free
        // surface), except in sealed clusters, whose pressure is relative to its gauge.
        let np = self.state.pressure_particles();
        let solution = &self.work.solution;
        let row_of = &system.row_of;
        let label = &self.work.sealed;
        self.state.pressure[..np]
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, p)| {
                let r = row_of[i];
                *p = if r == NO_ROW {
                    0.0
                } else if sealed > 0 && label[r as usize] != NO_ROW {
                    solution[r as usize]
                } else {
                    solution[r as usize].max(0.0)
                };
            });
        Ok((report, assembly))
    }

    /// Stage 6: pairs closer than `dist` that approach each other exchange momentum as
    /// in an inelastic collision with restitution `e`: fluid–fluid pairs with equal
    /// masses, fluid–boundary pairs against a fixed particle of infinite mass.
    fn collide(&mut self, dist: f64, e: f64) {
        let nf = self.state.fluid;
        self.collision_changes(dist, e, false);
        self.state.velocities[..nf]
            .par_iter_mut()
            .zip(self.work.scratch.par_iter())
            .for_each(|(u, d)| *u += *d);
    }

    /// Stage 1½ (`CollisionStage::Predicted`): the collision of [`Self::collide`] on the
    /// predicted state u*, r*, each particle's impulses summed in the order of its
    /// partners' indices; a particle whose velocity changes by Δu moves by Δu Δt. The
    /// pairs are the previous step's neighbour list (every pair within δ l₀ now was within
    /// rₑ then: no particle crosses more than a fraction of l₀ in a step), searched again
    /// first when that list no longer matches the particles' indices.
    fn collide_predicted(
        &mut self,
        step: u64,
        dist: f64,
        e: f64,
        dt: f64,
    ) -> Result<(), StepError> {
        if !self.work.neighbors_current {
            self.search_neighbors(step)?;
        }
        let nf = self.state.fluid;
        self.collision_changes(dist, e, true);
        self.state.velocities[..nf]
            .par_iter_mut()
            .zip(self.state.positions[..nf].par_iter_mut())
            .zip(self.work.scratch.par_iter())
            .for_each(|((u, r), d)| {
                *u += *d;
                *r += *d * dt;
            });
        Ok(())
    }

    /// The velocity change Δuᵢ of every fluid particle from its collisions with the pairs
    /// of the neighbour list closer than `dist` (`collision_impulse`), into
    /// `work.scratch`. With `by_partner_index` each particle's impulses are summed in the
    /// order of its partners' indices, so that the sum does not depend on the list's
    /// order; otherwise in the list's order.
    fn collision_changes(&mut self, dist: f64, e: f64, by_partner_index: bool) {
        let nf = self.state.fluid;
        let d2 = dist * dist;
        let du = &mut self.work.scratch;
        du.resize(nf, V::ZERO);
        let (pos, vel, nbs) = (
            &self.state.positions,
            &self.state.velocities,
            &self.work.neighbors,
        );
        let impulses = |i: usize| {
            nbs.of(i).iter().filter_map(move |nb| {
                collision_impulse(i, nb.j as usize, pos, vel, nf, d2, e).map(|d| (nb.j, d))
            })
        };
        du.par_iter_mut().enumerate().for_each(|(i, d)| {
            if !by_partner_index {
                *d = impulses(i).fold(V::ZERO, |a, (_, h)| a + h);
                return;
            }
            // The few partners of a collision, in index order: a particle rarely has
            // more than three within δ l₀, so they go to a buffer on the stack, and to
            // the heap beyond it.
            let mut hits = [(u32::MAX, V::ZERO); 8];
            let (mut count, mut more) = (0, Vec::new());
            for hit in impulses(i) {
                if count < hits.len() {
                    hits[count] = hit;
                    count += 1;
                } else {
                    more.push(hit);
                }
            }
            let sum = |h: &mut [(u32, V)]| {
                h.sort_unstable_by_key(|h| h.0);
                h.iter().fold(V::ZERO, |a, h| a + h.1)
            };
            *d = if more.is_empty() {
                sum(&mut hits[..count])
            } else {
                more.extend_from_slice(&hits);
                sum(&mut more)
            };
        });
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
            self.work.row.clear();
            self.work.row.push(self.state.time);
            let contacts = self.scene.bodies.floating > 0;
            for o in &self.scene.obstacles {
                self.work.row.extend((0..V::DIM).map(|k| o.force.get(k)));
                for p in &o.patches {
                    self.work.row.extend((0..V::DIM).map(|k| p.force.get(k)));
                }
                if contacts {
                    let f = o.contact_force();
                    self.work.row.extend((0..V::DIM).map(|k| f.get(k)));
                }
            }
            self.work.row.extend_from_slice(&self.scene.probe_values);
            out.row(&self.work.row).map_err(fail)?;
        }
        if out.frame_due(self.state.time) {
            out.frame(&Frame {
                time: self.state.time,
                positions: &self.state.positions,
                velocities: &self.state.velocities,
                pressure: &self.state.pressure,
                density: &self.state.density,
                surface: &self.state.surface,
                ids: &self.state.ids,
                fluid_at_build: self.state.fluid + self.state.left_domain,
                fluid: self.state.fluid,
                wall: self.state.wall,
            })
            .map_err(fail)?;
        }
        Ok(())
    }

    pub(crate) fn sample_probes(&mut self) {
        let input = ProbeInput {
            positions: &self.state.positions,
            velocities: &self.state.velocities,
            pressure: &self.state.pressure,
            fluid: self.state.fluid,
            pressure_particles: self.state.pressure_particles(),
            l0: self.config.params.l0,
            re: self.config.re,
            density: self.config.params.density,
            gravity: self.config.params.gravity,
        };
        self.scene.probe_values.clear();
        for (p, carrier) in self.scene.probes.iter().zip(&self.scene.probe_carriers) {
            let carrier = carrier.map(|k| {
                let body = &self.scene.bodies.list[k];
                Carrier {
                    // Where the last placement put it (the motion is not asked again).
                    kinematics: self.scene.solids.poses[body.solid]
                        .unwrap_or_else(|| body.drive.kinematics(self.state.time)),
                    acceleration: body.obstacle.map_or(RigidAcceleration::NONE, |o| {
                        self.scene.obstacles[o].acceleration
                    }),
                }
            });
            p.sample(&input, carrier.as_ref(), &mut self.scene.probe_values);
        }
    }

    /// Steps until the simulated time reaches `t_end`; returns the last step's info (the
    /// default info if no step was needed).
    ///
    /// # Errors
    ///
    /// [`StepError::InvalidEndTime`] for a `t_end` that is NaN or infinite, before any
    /// step; otherwise the first failed step's error (see [`Simulation::step`]).
    pub fn run_until(&mut self, t_end: f64) -> Result<StepInfo, StepError> {
        if !t_end.is_finite() {
            return Err(StepError::InvalidEndTime {
                step: self.state.steps + 1,
                time: self.state.time,
                t_end,
            });
        }
        let mut last = StepInfo {
            time: self.state.time,
            ..StepInfo::default()
        };
        while self.state.time < t_end {
            last = self.step()?;
        }
        Ok(last)
    }
}

/// The velocity change of fluid particle `i` from its collision with particle `j`
/// (Koshizuka et al. 1998), `None` unless the pair is closer than √`d2` and approaching:
/// Δuᵢ = share (1 + e) ((uⱼ − uᵢ)·rᵢⱼ) rᵢⱼ / |rᵢⱼ|², with share ½ for a fluid partner of
/// equal mass and 1 for a boundary particle of infinite mass (`j ≥ fluid`).
#[inline]
fn collision_impulse<V: Vector>(
    i: usize,
    j: usize,
    pos: &[V],
    vel: &[V],
    fluid: usize,
    d2: f64,
    e: f64,
) -> Option<V> {
    let r = pos[j] - pos[i];
    let r2 = r.length_squared();
    let approach = (vel[j] - vel[i]).dot(r);
    (r2 < d2 && r2 > 0.0 && approach < 0.0).then(|| {
        let share = if j < fluid { 0.5 } else { 1.0 };
        r * (share * (1.0 + e) * approach / r2)
    })
}
