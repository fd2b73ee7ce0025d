//! Simulation parameters, with their defaults and their validation in one place.

use crate::error::BuildError;
use crate::operators::free_surface::FreeSurfaceCriterion;
use crate::operators::gradient::GradientForm;
use crate::operators::laplacian::PressureLaplacian;
use crate::operators::shifting::ShiftingSpeed;
use crate::pressure::source::PressureSource;
use crate::space::Vector;

/// How the time step Δt is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum TimeStep {
    /// A constant Δt (s).
    Fixed(f64),
    /// Δt from the flow at each step: the Courant conditions of [`CourantLimits`].
    Courant(CourantLimits),
}

/// The limits of an adaptive step:
/// Δt = min(Δt_max, C l₀ / |u|max, C_g l₀ / √(|g| H)), and Δt ≤ 0.2 l₀²/ν when ν > 0.
///
/// The wave limit C_g bounds the step by the speed √(|g| H) of long gravity waves in
/// water of depth H: the longest run of the fluid's heights along g without a gap of l₀
/// (a droplet thrown clear of the water does not count). It is the speed of the
/// pressure's hydrostatic part, √(p/ρ) at the bottom. The pressure gradient's error at
/// a disordered particle grows with p/l₀ and moves the particle by that error times
/// Δt²: relative to l₀ it scales with (Δt √(|g| H) / l₀)², so a cap that is safe at one
/// depth and spacing lets still water run away at a finer spacing or a greater depth:
/// 60 and 120 layers of still water both run away within 0.7 s at the 1e-3 s cap, that
/// is at Δt √(gH)/l₀ = 0.49. The limit reads the fluid's geometry, not its pressure: a
/// step cut by a pressure spike raises the next source term −γ(ρ/Δt²)(n* − n⁰)/n⁰ and
/// with it the spike. Nor is a smaller C_g safer without end: the same source turns the
/// number-density jitter into a pressure 1/Δt² larger, and at C_g = 0.2 the free surface
/// of 120 layers boils over within about 2 s in two runs of three, where C_g = 0.3 and
/// 0.4 held all three for 4 s (docs/stability.md, Deep still water).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CourantLimits {
    /// Courant number C on the fastest fluid or body particle (0 < C ≤ 1; 0.1–0.2
    /// usual).
    pub courant: f64,
    /// C_g on the long-wave speed √(|g| H) (0 < C_g ≤ 1, or 0 to leave it out; 0.3 by
    /// default).
    pub wave_courant: f64,
    /// Largest allowed Δt_max (s).
    pub max: f64,
}

impl Default for CourantLimits {
    fn default() -> Self {
        Self {
            courant: 0.2,
            wave_courant: 0.3,
            max: 1e-3,
        }
    }
}

impl CourantLimits {
    /// The limits with Courant number `courant` and cap `max`, the wave limit at its
    /// default.
    #[must_use]
    pub fn new(courant: f64, max: f64) -> Self {
        Self {
            courant,
            max,
            ..Self::default()
        }
    }
}

/// The collision (anti-clustering) correction of Koshizuka et al. (1998): fluid pairs
/// closer than δ l₀ that approach each other exchange momentum as in an inelastic
/// collision with restitution e.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Collision {
    /// δ: the collision distance as a fraction of l₀ (0 < δ < 1; 0.5 usual).
    pub distance_over_l0: f64,
    /// e: the coefficient of restitution (0 ≤ e ≤ 1; 0.2 usual).
    pub restitution: f64,
    /// Which state of the step the correction acts on.
    pub stage: CollisionStage,
}

impl Default for Collision {
    /// δ = 0.5, e = 0.2, on the predicted state ([`CollisionStage::Predicted`]).
    fn default() -> Self {
        Self::at(CollisionStage::default())
    }
}

impl Collision {
    /// δ = 0.5, e = 0.2 (the usual values), acting at `stage`.
    #[must_use]
    pub fn at(stage: CollisionStage) -> Self {
        Self {
            distance_over_l0: 0.5,
            restitution: 0.2,
            stage,
        }
    }
}

/// Where in the step the collision correction acts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CollisionStage {
    /// On the corrected velocities uⁿ⁺¹, after the pressure correction (stage 6); the
    /// positions are left as they are, so the next step's explicit stage moves the pair
    /// with the reduced approach. A pair just outside δ l₀ can still close in to a
    /// fraction of it in the next explicit stage, before the pressure sees it. The
    /// column case ([`tsunami_column`](crate::cases::tsunami_column)) and the solitary
    /// flume use this stage: it keeps the column's impact peak, which the predicted
    /// stage lowers by 3.6 points at l₀ = 0.015 m (docs/validation.md).
    Corrected,
    /// On the predicted state u*, r* of the explicit stage, before the neighbour search
    /// and the pressure (stage 1½), as in Koshizuka et al. (1998) and the reference MPS
    /// code: the velocity change Δuᵢ of a colliding pair also moves it, r* += Δuᵢ Δt, so
    /// the pressure Poisson equation never sees the pair closer than the collision
    /// allowed. The pairs are the previous step's (found again first when the fluid was
    /// re-sorted, lost particles, or was changed by the user), and each particle's
    /// impulses are summed in the order of the partners' indices, so that the result
    /// does not depend on the list's order: restarts stay bit-identical.
    ///
    /// The default: it held every hard case of docs/stability.md, among them the
    /// open-tank dam break at four spacings and still water 240 layers deep, which run
    /// away without a collision correction and, the dam break at l₀ = 0.01 m, with it on
    /// the corrected velocities.
    #[default]
    Predicted,
}

/// Particle shifting (Lind, Xu, Stansby & Rogers 2012, in MPS form): after the
/// correction each fluid particle moves down the gradient of its concentration
/// C = n/n⁰, δrᵢ = −D ∇Cᵢ with D = A l₀ Uᵢ Δt (Uᵢ = |uᵢ|, or its speed relative to its
/// neighbours, [`ShiftingSpeed`]) and
/// ∇Cᵢ = (1/n⁰) Σⱼ w′(rᵢⱼ) (rᵢ − rⱼ)/rᵢⱼ, capped at `max_over_l0` l₀. It evens out the
/// particle distribution without moving the fluid. At the free surface (a flagged
/// particle, or one with a flagged neighbour) only the shift along the surface is kept,
/// the normal taken from the neighbour-distribution vector
/// ([`free_surface::asymmetry_vector`](crate::operators::free_surface::asymmetry_vector)),
/// so the surface does not swell. The particle count is unchanged and the
/// no-penetration guard runs after it, so no shift crosses a wall. The velocity is not
/// re-interpolated to the shifted position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shifting {
    /// A: the dimensionless diffusion coefficient (Lind et al. use 1–6; 2 here).
    pub coefficient: f64,
    /// The largest shift of one step, as a fraction of l₀ (in (0, 0.5]; 0.1 here).
    pub max_over_l0: f64,
    /// The speed Uᵢ in D = A l₀ Uᵢ Δt (the particle's own by default).
    pub speed: ShiftingSpeed,
}

impl Default for Shifting {
    fn default() -> Self {
        Self {
            coefficient: 2.0,
            max_over_l0: 0.1,
            speed: ShiftingSpeed::Absolute,
        }
    }
}

/// What happens to a fluid particle that leaves the simulation domain.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum Outflow {
    /// The step fails with [`StepError::ParticleLeftDomain`](crate::StepError::ParticleLeftDomain)
    /// (the state is restored to the start of the step). Right for closed scenes, where a
    /// particle outside the domain means the flow went wrong.
    #[default]
    Error,
    /// The particle is removed from the run at the end of the step and counted in
    /// [`StepInfo::left_domain`](crate::StepInfo::left_domain). Right for open scenes: water
    /// thrown over the top of a flume's walls leaves the experiment too. Removal keeps the
    /// order of the remaining particles, so fluid indices above a removed one shift down.
    Remove,
}

/// The speed above which a step reports the flow as running away
/// ([`StepError::Runaway`](crate::StepError::Runaway)) instead of shrinking Δt until a
/// particle leaves the domain.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum SpeedLimit {
    /// `factor` × max(√(2 |g| H), |u₀|max): H is the domain's extent along g, so √(2|g|H)
    /// is the speed of a fall through the whole domain, and |u₀|max the fastest initial
    /// velocity. Impact jets outrun the falling water by a small factor (run-up jets of a
    /// dam break reach about 2 √(gH_water)); a numerical blow-up grows without bound.
    Scene {
        /// The factor on the scene's speed scale (> 1; 4 by default).
        factor: f64,
    },
    /// A fixed speed (m/s).
    Fixed(f64),
    /// No limit.
    Off,
}

impl Default for SpeedLimit {
    fn default() -> Self {
        Self::Scene { factor: 4.0 }
    }
}

/// A bounded retry of a step that failed numerically (the pressure solve did not converge,
/// a value became non-finite, the flow ran away): the state is restored and the step is
/// taken again with Δt multiplied by `factor`, at most `attempts` times, and never with a
/// Δt too small to advance the time (the failure is returned instead). The step's
/// [`StepInfo::retries`](crate::StepInfo::retries) reports how many were needed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Retry {
    /// The most retries of one step (≥ 1).
    pub attempts: u32,
    /// The factor on Δt for each retry (in (0, 1); 0.5 usual).
    pub factor: f64,
}

impl Default for Retry {
    fn default() -> Self {
        Self {
            attempts: 3,
            factor: 0.5,
        }
    }
}

/// A field that only `Default` can fill: structs that carry it gain fields without
/// breaking the code that builds them with `..Default::default()` (faer's idiom).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NonExhaustive(());

/// Every numeric parameter of a run. `Default` gives the standard MPS of the
/// seed paper for water at l₀ = 0.01 m, with the collision correction of Koshizuka et
/// al. (1998) on the predicted state ([`Collision::default`]; `collision: None` for the
/// seed paper's scheme alone).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameters<V: Vector> {
    /// Initial particle spacing l₀ (m).
    pub l0: f64,
    /// Fluid density ρ (kg/m³).
    pub density: f64,
    /// Body force per unit mass g (m/s²); zero switches the stage off.
    pub gravity: V,
    /// Kinematic viscosity ν (m²/s); the explicit ν∇²u stage runs only when ν > 0.
    pub viscosity: f64,
    /// Support radius of the number density and gradient, rₑ / l₀ (2.1 usual).
    pub radius_over_l0: f64,
    /// Support radius of the Laplacian, rₑ,ₗₐₚ / l₀ (2.1 in 3D, 3.1 common in 2D). The
    /// standard Laplacian is exact on the lattice only; in a shear flow, where layers
    /// slide past each other, 2.1 l₀ leaves a viscous error that does not fall with l₀
    /// (2.5% in plane Poiseuille flow, `tests/viscosity.rs`), 3.1 l₀ a smaller one.
    pub laplacian_radius_over_l0: f64,
    /// The Laplacian of the pressure equation (standard by default; the viscous term
    /// always uses the standard one).
    pub pressure_laplacian: PressureLaplacian,
    /// Free-surface criterion (β and the optional neighbour-count ratio).
    pub free_surface: FreeSurfaceCriterion,
    /// The source term of the pressure equation (standard: the number-density deviation
    /// with relaxation γ = 0.2).
    pub source: PressureSource,
    /// Compressibility α (1/Pa) of the pressure equation (α ≥ 0). With α > 0 every
    /// cluster of particles gives a solvable system, even one that has no free-surface
    /// particle (a trapped pocket, a closed box full of water). The default is water's
    /// isothermal compressibility, 4.5e-10 1/Pa, whose effect on the pressure is of the
    /// order α P ≈ 1e-6 of the source; α = 0 is the seed paper's incompressible equation,
    /// and a cluster without a free-surface particle is then an error.
    pub compressibility: f64,
    /// How Δt is chosen.
    pub time_step: TimeStep,
    /// The gradient's reference pressure P̂ᵢ.
    pub gradient: GradientForm,
    /// The collision correction, if any (by default [`Collision::default`]: δ = 0.5 l₀,
    /// e = 0.2 on the predicted state). `None` switches it off, which standard MPS
    /// survives in gentle flows but not in a violent one (an open-tank dam break runs
    /// away in the run-up at every spacing tried, docs/stability.md).
    pub collision: Option<Collision>,
    /// Particle shifting, if any (off by default).
    pub shifting: Option<Shifting>,
    /// Boundary particle layers (wall + dummy); `None` uses the minimum,
    /// floor(rₑ,max / l₀) + 1.
    pub boundary_layers: Option<usize>,
    /// What happens to a fluid particle that leaves the domain.
    pub outflow: Outflow,
    /// The speed taken as a runaway of the flow.
    pub speed_limit: SpeedLimit,
    /// The retry of a step that failed numerically, if any (off by default: a failed step
    /// is an error).
    pub retry: Option<Retry>,
    /// Re-sort the fluid particles in memory by neighbour-search cell every this many
    /// steps (`None`: never, the default). Particles that are close in space then lie
    /// close in memory, so the neighbour search, the assembly and the solver's matrix
    /// product read memory in order. Sorting renumbers the fluid particles: each
    /// particle's index at build is [`Simulation::fluid_ids`](crate::Simulation::fluid_ids).
    pub sort_fluid_every: Option<u32>,
    /// Build `Parameters` with `..Parameters::default()`: fields will be added.
    pub non_exhaustive: NonExhaustive,
}

impl<V: Vector> Default for Parameters<V> {
    fn default() -> Self {
        Self {
            l0: 0.01,
            density: 1000.0,
            gravity: V::unit(V::DIM - 1) * -9.81,
            viscosity: 0.0,
            radius_over_l0: 2.1,
            laplacian_radius_over_l0: 2.1,
            pressure_laplacian: PressureLaplacian::Standard,
            free_surface: FreeSurfaceCriterion::default(),
            source: PressureSource::default(),
            compressibility: 4.5e-10,
            time_step: TimeStep::Courant(CourantLimits::default()),
            gradient: GradientForm::default(),
            collision: Some(Collision::default()),
            shifting: None,
            boundary_layers: None,
            outflow: Outflow::Error,
            speed_limit: SpeedLimit::default(),
            retry: None,
            sort_fluid_every: None,
            non_exhaustive: NonExhaustive(()),
        }
    }
}

fn check(
    ok: bool,
    field: &'static str,
    value: f64,
    expected: &'static str,
) -> Result<(), BuildError> {
    if ok {
        Ok(())
    } else {
        Err(BuildError::InvalidParameter {
            field,
            value,
            expected,
        })
    }
}

impl<V: Vector> Parameters<V> {
    /// The largest support radius rₑ,max / l₀.
    pub fn max_radius_over_l0(&self) -> f64 {
        self.radius_over_l0.max(self.laplacian_radius_over_l0)
    }

    /// The least number of boundary layers for the support radius: floor(rₑ,max/l₀) + 1.
    pub fn required_layers(&self) -> usize {
        self.max_radius_over_l0().floor() as usize + 1
    }

    /// Checks every parameter; the error names the field and the value.
    pub fn validate(&self) -> Result<(), BuildError> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        check(pos(self.l0), "l0", self.l0, "finite and > 0")?;
        check(pos(self.density), "density", self.density, "finite and > 0")?;
        for k in 0..V::DIM {
            let g = self.gravity.get(k);
            check(g.is_finite(), "gravity", g, "finite")?;
        }
        check(
            self.viscosity.is_finite() && self.viscosity >= 0.0,
            "viscosity",
            self.viscosity,
            "finite and >= 0",
        )?;
        check(
            self.radius_over_l0.is_finite() && self.radius_over_l0 > 1.0,
            "radius_over_l0",
            self.radius_over_l0,
            "finite and > 1 (in units of l0; at 1 the kernel reaches no neighbour)",
        )?;
        check(
            self.laplacian_radius_over_l0.is_finite() && self.laplacian_radius_over_l0 > 1.0,
            "laplacian_radius_over_l0",
            self.laplacian_radius_over_l0,
            "finite and > 1 (in units of l0; at 1 the kernel reaches no neighbour)",
        )?;
        let beta = self.free_surface.beta;
        check(
            beta > 0.0 && beta < 1.0,
            "free_surface.beta",
            beta,
            "in (0, 1)",
        )?;
        if let Some(r) = self.free_surface.neighbor_ratio {
            check(
                r > 0.0 && r < 1.0,
                "free_surface.neighbor_ratio",
                r,
                "in (0, 1)",
            )?;
        }
        if let Some(a) = self.free_surface.asymmetry {
            check(
                a.threshold > 0.0 && a.threshold < 1.0,
                "free_surface.asymmetry.threshold",
                a.threshold,
                "in (0, 1)",
            )?;
            check(
                a.certain > 0.0 && a.certain <= beta,
                "free_surface.asymmetry.certain",
                a.certain,
                "in (0, free_surface.beta]",
            )?;
        }
        if let Some(g) = self.source.relaxation() {
            check(g > 0.0 && g <= 1.0, "source.relaxation", g, "in (0, 1]")?;
        }
        let a = self.compressibility;
        check(
            a.is_finite() && a >= 0.0,
            "compressibility",
            a,
            "finite and >= 0",
        )?;
        match self.time_step {
            TimeStep::Fixed(dt) => check(pos(dt), "time_step", dt, "finite and > 0")?,
            TimeStep::Courant(CourantLimits {
                courant,
                wave_courant,
                max,
            }) => {
                check(
                    courant.is_finite() && courant > 0.0 && courant <= 1.0,
                    "time_step.courant",
                    courant,
                    "in (0, 1]",
                )?;
                check(
                    (0.0..=1.0).contains(&wave_courant),
                    "time_step.wave_courant",
                    wave_courant,
                    "in [0, 1]",
                )?;
                check(pos(max), "time_step.max", max, "finite and > 0")?;
            }
        }
        if let Some(c) = self.collision {
            check(
                c.distance_over_l0 > 0.0 && c.distance_over_l0 < 1.0,
                "collision.distance_over_l0",
                c.distance_over_l0,
                "in (0, 1)",
            )?;
            check(
                (0.0..=1.0).contains(&c.restitution),
                "collision.restitution",
                c.restitution,
                "in [0, 1]",
            )?;
        }
        if let Some(s) = self.shifting {
            check(
                s.coefficient.is_finite() && s.coefficient > 0.0,
                "shifting.coefficient",
                s.coefficient,
                "finite and > 0",
            )?;
            check(
                s.max_over_l0 > 0.0 && s.max_over_l0 <= 0.5,
                "shifting.max_over_l0",
                s.max_over_l0,
                "in (0, 0.5] (a fraction of l0)",
            )?;
        }
        match self.speed_limit {
            SpeedLimit::Scene { factor } => check(
                factor.is_finite() && factor > 1.0,
                "speed_limit.factor",
                factor,
                "finite and > 1",
            )?,
            SpeedLimit::Fixed(v) => check(pos(v), "speed_limit", v, "finite and > 0")?,
            SpeedLimit::Off => {}
        }
        if let Some(r) = self.retry {
            check(
                r.attempts >= 1,
                "retry.attempts",
                f64::from(r.attempts),
                ">= 1",
            )?;
            check(
                r.factor > 0.0 && r.factor < 1.0,
                "retry.factor",
                r.factor,
                "in (0, 1)",
            )?;
        }
        if let Some(k) = self.sort_fluid_every {
            check(k >= 1, "sort_fluid_every", f64::from(k), ">= 1")?;
        }
        if let Some(layers) = self.boundary_layers {
            let required = self.required_layers();
            if layers < required {
                return Err(BuildError::TooFewBoundaryLayers {
                    field: "boundary_layers".into(),
                    layers,
                    required,
                    radius_over_l0: self.max_radius_over_l0(),
                });
            }
        }
        Ok(())
    }
}
