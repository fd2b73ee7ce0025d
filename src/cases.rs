//! Ready-made validation scenes (the validation ladder of the repository's docs/validation.md), as builders the caller can extend.

use crate::dynamics::SolitaryTheory;
use crate::measure::probe::Probe;
use crate::operators::gradient::GradientForm;
use crate::pressure::solver::ConjugateGradient;
use crate::scene::FluidOverlap;
use crate::scene::geometry::{Aabb, BoxShape, Tank};
use crate::simulation::params::{Collision, Outflow, Parameters};
use crate::simulation::{Simulation, SimulationBuilder};
use glam::{DVec2, DVec3};

/// Column width L of the Koshizuka & Oka (1996) dam break (m).
pub const KO_COLUMN: f64 = 0.146;

/// The 2D dam break of Koshizuka & Oka (1996): water L × 2L against the left wall of a
/// tank 4L long and 3L high, with a surge-front probe named `front`. Standard MPS,
/// without the collision correction, as the validation runs of the dam break
/// (docs/validation.md) were made; set one in the builder's parameters for long runs
/// (the stability suite's 5 s run has it).
pub fn dam_break_2d(l0: f64) -> SimulationBuilder<DVec2> {
    let l = KO_COLUMN;
    Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            collision: None,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(l, 2.0 * l)))
        .boundary(Tank::new(
            DVec2::ZERO,
            DVec2::new(4.0 * l, 3.0 * l),
            4.0 * l0,
        ))
        .probe(Probe::surge_front("front", 0, 3.0 * l))
}

/// The velocity probe of the tsunami case: 0.146 m upstream of the column centre, on its
/// centreline, 0.026 m above the floor (m).
pub const TSUNAMI_PROBE: DVec3 = DVec3::new(0.814, 0.30, 0.026);

/// The relative residual ‖b − A P‖/‖b‖ to which [`tsunami_column`] solves the pressure
/// equation: 1e-6, two orders of magnitude below the library's default (1e-8). The
/// equation's source, the number-density deviation (n⁰ − n*)/n⁰, is itself known to
/// about 1e-3 from step to step, so a residual a thousand times smaller changes no
/// measured quantity of the case: at l₀ = 0.015 m to 2.5 s, with 1e-8 and 1e-6, the peak
/// force −16.4% and −15.3%, the RMS force error 4.30 and 4.29 N, the RMS velocity error
/// 0.424 m/s both (docs/performance.md), with 9.1 CG iterations a step instead of 12.5.
pub const TSUNAMI_TOLERANCE: f64 = 1e-6;

/// How often the column case re-sorts its fluid in memory by cell
/// ([`Parameters::sort_fluid_every`]), in steps. At the Courant number 0.2 no particle
/// moves more than 0.2 l₀ a step, so in 10 steps at most 2 l₀, about one cell (2.1 l₀):
/// the order never drifts by more than a cell, and the sort (a stable parallel sort of
/// the fluid's cell keys) runs once for every 10 steps it serves. At
/// l₀ = 0.015 m to 2.5 s the run takes 213 and 227 s sorted against 240 and 275 s
/// unsorted (one after the other on the 2-core development machine), with the same peak
/// force and RMS errors within 0.06 N; at l₀ = 0.01 m 905.8 s against 1 113.5 s
/// (docs/performance.md).
pub const TSUNAMI_SORT_EVERY: u32 = 10;

/// The dam-break bore on a tall square column (Yeh & Petroff; Arnason 2005; the paper's §4):
/// tank 1.6 × 0.61 × 0.75 m; water 0.4 × 0.61 × 0.3 m at the upstream end (the gate at
/// x = 0.4 m is gone at t = 0); a 0.01 m wet bed downstream (where the lattice has a point
/// below 0.01 m, i.e. for l₀ < 0.02 m); the column 0.12 × 0.12 m at x = 0.90–1.02 m,
/// y = 0.24–0.36 m, full height, as the obstacle `column`; inviscid. The velocity probe
/// `ldv` averages the fluid within `probe_radius` of [`TSUNAMI_PROBE`]. Bed water that
/// the column displaces is removed. The domain reaches 5 m up, so that a splash particle
/// thrown above the tank falls back instead of stopping the run (at l₀ = 0.01 m one left
/// a 1.15 m domain at t = 0.57 s). Water thrown over the top of the tank's 0.75 m walls
/// leaves the experiment: it falls outside the tank, leaves the domain and is removed
/// ([`Outflow::Remove`], counted by [`Simulation::left_domain`]). The collision correction is on the corrected velocities ([`CollisionStage::Corrected`](crate::CollisionStage::Corrected), which keeps the impact's peak; δ = 0.8, e = 0.2; δ above √2/2 also stops particles slipping between wall particles): the
/// impact on the column throws particles at the walls faster than the pressure alone
/// stops them at coarse resolutions. The pressure is solved by CG with the multigrid
/// preconditioner to the relative residual [`TSUNAMI_TOLERANCE`]. The fluid is re-sorted
/// in memory by cell every [`TSUNAMI_SORT_EVERY`] steps, so its particles' indices change
/// during the run (each one's build index is [`Simulation::fluid_ids`]).
pub fn tsunami_column(l0: f64, probe_radius: f64) -> SimulationBuilder<DVec3> {
    tsunami_column_around(l0, probe_radius, tsunami_column_box())
}

/// The square column of [`tsunami_column`]: 0.12 × 0.12 m at x = 0.90–1.02 m,
/// y = 0.24–0.36 m, the tank's full height (0.75 m).
pub fn tsunami_column_box() -> BoxShape<DVec3> {
    BoxShape::new(DVec3::new(0.90, 0.24, 0.0), DVec3::new(1.02, 0.36, 0.75))
}

/// The [`tsunami_column`] case with another obstacle `column` in place of the square
/// column (a column from a mesh file, another section): the same tank, water, probe and
/// parameters, the obstacle named `column`.
pub fn tsunami_column_around(
    l0: f64,
    probe_radius: f64,
    column: impl crate::scene::geometry::Shape<DVec3> + 'static,
) -> SimulationBuilder<DVec3> {
    let (length, width, height) = (1.6, 0.61, 0.75);
    Simulation::<DVec3>::builder()
        .parameters(Parameters {
            l0,
            collision: Some(Collision {
                distance_over_l0: 0.8,
                ..Collision::at(crate::CollisionStage::Corrected)
            }),
            outflow: Outflow::Remove,
            sort_fluid_every: Some(TSUNAMI_SORT_EVERY),
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec3::ZERO, DVec3::new(0.4, width, 0.3)))
        .fluid(BoxShape::new(
            DVec3::new(0.4, 0.0, 0.0),
            DVec3::new(length, width, 0.01),
        ))
        .boundary(Tank::new(
            DVec3::ZERO,
            DVec3::new(length, width, height),
            4.0 * l0,
        ))
        .obstacle("column", column)
        .fluid_overlap(FluidOverlap::Remove)
        .domain({
            // 0.5 m around the tank, more where its walls (4 l₀) and a spacing need it.
            let margin = 0.5f64.max(5.0 * l0);
            Aabb::new(
                DVec3::splat(-margin),
                DVec3::new(length + margin, width + margin, 5.0f64.max(height + margin)),
            )
        })
        .probe(Probe::velocity("ldv", TSUNAMI_PROBE, probe_radius))
        .solver(ConjugateGradient::multigrid().tolerance(TSUNAMI_TOLERANCE))
}

/// The tank of [`dam_break_on_a_box_3d`]: 3.22 × 1 × 1 m inside (m).
pub const KLEEFSMAN_TANK: DVec3 = DVec3::new(3.22, 1.0, 1.0);

/// The box of [`dam_break_on_a_box_3d`]: 0.161 × 0.403 × 0.161 m on the floor at
/// x = 0.6635–0.8245 m, centred across the tank.
pub fn kleefsman_box() -> BoxShape<DVec3> {
    BoxShape::new(
        DVec3::new(0.6635, 0.2955, 0.0),
        DVec3::new(0.8245, 0.7045, 0.161),
    )
}

/// The 3D dam break on a box in the geometry of Kleefsman et al. (2005): water
/// 1.228 × 1 × 0.55 m at the far end of the tank [`KLEEFSMAN_TANK`] (walls 3 l₀ thick)
/// released onto [`kleefsman_box`], the obstacle `box`, with the default parameters at
/// l₀; water thrown over the 1 m walls leaves the experiment ([`Outflow::Remove`]).
/// Without the collision correction standard MPS runs away here at l₀ = 0.05 and
/// 0.04 m (docs/stability.md).
pub fn dam_break_on_a_box_3d(l0: f64) -> SimulationBuilder<DVec3> {
    let tank = KLEEFSMAN_TANK;
    Simulation::<DVec3>::builder()
        .parameters(Parameters {
            l0,
            outflow: Outflow::Remove,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(
            DVec3::new(tank.x - 1.228, 0.0, 0.0),
            DVec3::new(tank.x, tank.y, 0.55),
        ))
        .boundary(Tank::new(DVec3::ZERO, tank, 3.0 * l0))
        .obstacle("box", kleefsman_box())
}

/// The collision correction of [`solitary_wave_2d`]: δ = 0.5 l₀, e = 0.2. Without it the
/// flume ran away at A/h = 0.1, h/20 (t = 2.9 s, 61 m/s) and at h/40 (t = 2.82 s), and
/// the run-up's bore needed it at h/40 (docs/validation.md, rung 5); 0.5 l₀ is the
/// smallest distance the validation runs used, so that it acts only on particles that
/// close in on each other, not on the lattice's spacing.
pub const SOLITARY_COLLISION: Collision = Collision {
    distance_over_l0: 0.5,
    restitution: 0.2,
    stage: crate::CollisionStage::Corrected,
};

/// The piston wave flume of [`solitary_wave_2d`]: still water of depth `depth` from the
/// paddle's face at x = 0 to the far wall at x = `length`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolitaryFlume {
    /// Still-water depth h (m).
    pub depth: f64,
    /// Wave amplitude A (m).
    pub amplitude: f64,
    /// Water length from the paddle to the far wall (m).
    pub length: f64,
    /// Particle spacing l₀ (m).
    pub l0: f64,
    /// The solitary wave the paddle's path follows: Boussinesq's (Goring 1978, the
    /// default) or Rayleigh's (Guizien & Barthélemy 2002).
    pub theory: SolitaryTheory,
}

impl Default for SolitaryFlume {
    /// The rung-5 flume: h = 0.1 m, A/h = 0.2, 4 m of water (40 h), l₀ = h/20,
    /// Boussinesq's wave.
    fn default() -> Self {
        Self {
            depth: 0.1,
            amplitude: 0.02,
            length: 4.0,
            l0: 0.005,
            theory: SolitaryTheory::Boussinesq,
        }
    }
}

impl SolitaryFlume {
    /// The paddle's path: the piston for amplitude A in depth h after the flume's
    /// [`SolitaryTheory`], g = 9.81 m/s² (with the wave's celerity, wave number and peak
    /// time).
    ///
    /// # Errors
    ///
    /// [`MotionError`](crate::dynamics::MotionError) for a depth that is not positive or
    /// an amplitude outside (0, 0.78 h].
    pub fn piston(&self) -> Result<crate::dynamics::SolitaryPiston, crate::dynamics::MotionError> {
        crate::dynamics::SolitaryPiston::with_theory(self.amplitude, self.depth, 9.81, self.theory)
    }
}

/// A 2D piston wave flume: still water of depth h in a tank, its left end a paddle (the
/// moving obstacle `paddle`, 4 l₀ thick and 2h high, its face at x = 0) driven by the
/// [`SolitaryPiston`](crate::dynamics::SolitaryPiston) path of Goring (1978) for
/// amplitude A (of the flume's [`SolitaryTheory`]). The tank reaches from behind the paddle's stroke to x = `length`, its
/// walls 2h high; the domain holds the paddle's path and reaches 4h up. Standard MPS's
/// pressure noise can drive two particles together and the flow away, or throw a surface
/// particle up: the case has the collision correction [`SOLITARY_COLLISION`], and a
/// particle thrown out of the domain is removed and counted by
/// [`Simulation::left_domain`] ([`Outflow::Remove`]), as in the column case. Its pressure
/// gradient is the piezometric form ([`GradientForm::MinimumPiezometric`]): with the
/// minimum-pressure form the crest lost 35–45% of its height by 30 h; with this one it
/// is 7–17% below A at 10, 20 and 30 h for A/h = 0.1–0.3 at h/20, read from the smoothed
/// level (docs/validation.md, rung 5). Add gauges
/// with [`Probe::water_level`] at `(x, 0)`.
///
/// # Errors
///
/// [`MotionError`](crate::dynamics::MotionError) when the piston cannot be made (a depth
/// that is not positive, an amplitude outside (0, 0.78 h]).
pub fn solitary_wave_2d(
    flume: SolitaryFlume,
) -> Result<SimulationBuilder<DVec2>, crate::dynamics::MotionError> {
    let SolitaryFlume {
        depth: h,
        length,
        l0,
        ..
    } = flume;
    let piston = flume.piston()?;
    let wall = 4.0 * l0;
    let behind = wall + 2.0 * l0;
    Ok(Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            collision: Some(SOLITARY_COLLISION),
            outflow: Outflow::Remove,
            gradient: GradientForm::MinimumPiezometric,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(length, h)))
        .boundary(Tank::new(
            DVec2::new(-behind, 0.0),
            DVec2::new(length, 2.0 * h),
            wall,
        ))
        .moving_obstacle(
            "paddle",
            BoxShape::new(DVec2::new(-wall, 0.0), DVec2::new(0.0, 2.0 * h)),
            piston,
        )
        .domain(Aabb::new(
            DVec2::new(-behind - 2.0 * wall, -2.0 * wall),
            DVec2::new(length + 2.0 * wall, 4.0 * h),
        )))
}

/// The buoyancy tank of [`floating_box`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuoyancyTank {
    /// Particle spacing l₀ (m).
    pub l0: f64,
    /// Tank width (and length, in 3D) (m).
    pub width: f64,
    /// Still-water depth before the box displaces any (m).
    pub depth: f64,
    /// The box's horizontal side b (its width, and its length in 3D) (m).
    pub side: f64,
    /// The box's height h (m).
    pub height: f64,
    /// The box's density ρ_b (kg/m³).
    pub density: f64,
}

impl BuoyancyTank {
    /// The height of the box's bottom as built (m): its centre at the still-water level.
    pub fn bottom(&self) -> f64 {
        self.depth - 0.5 * self.height
    }

    /// Archimedes' draft d = h ρ_b / ρ of the box floating upright in water of 1000 kg/m³
    /// (m).
    pub fn draft(&self) -> f64 {
        self.height * self.density / 1000.0
    }

    /// The metacentric height GM = BM − BG of the box floating upright (m): the metacentre
    /// above the centre of buoyancy BM = I/V = b²/(12 d) (the waterplane's second moment
    /// over the displaced volume; the same about either horizontal axis of a square box in
    /// 3D), less the centre of gravity above the centre of buoyancy BG = (h − d)/2. The
    /// upright box is stable only where GM > 0, b² > 6 (ρ_b/ρ)(1 − ρ_b/ρ) h² (a cube of
    /// half the water's density has GM = −b/12 and capsizes).
    pub fn metacentric_height(&self) -> f64 {
        let d = self.draft();
        self.side * self.side / (12.0 * d) - 0.5 * (self.height - d)
    }
}

/// A floating box (the floating body `box`) in still water in a tank, 2D or 3D: the box
/// of horizontal side `side`, height `height` and density `density` in the middle, its
/// centre at the still-water level `depth`; the water it displaces is removed (the level
/// rises by its submerged volume over the tank's area). Archimedes' draft is
/// [`BuoyancyTank::draft`]; the box floats upright only where
/// [`BuoyancyTank::metacentric_height`] is positive. Without the collision correction,
/// as the buoyancy runs of docs/validation.md were made (a sinking box needs one: its
/// wake's free-surface particles can collide).
pub fn floating_box<V: crate::Vector>(tank: BuoyancyTank) -> SimulationBuilder<V> {
    let BuoyancyTank {
        l0,
        width,
        depth,
        side,
        height,
        density,
    } = tank;
    let up = V::DIM - 1;
    let corner = |horizontal: f64, vertical: f64| {
        V::from_fn(|k| if k == up { vertical } else { horizontal })
    };
    let bottom = tank.bottom();
    let lo = 0.5 * (width - side);
    Simulation::<V>::builder()
        .parameters(Parameters {
            l0,
            collision: None,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(V::ZERO, corner(width, depth)))
        .boundary(Tank::new(V::ZERO, corner(width, 2.0 * depth), 4.0 * l0))
        .floating(
            "box",
            BoxShape::new(corner(lo, bottom), corner(lo + side, bottom + height)),
            crate::dynamics::Floating::Density(density),
        )
        .fluid_overlap(FluidOverlap::Remove)
        .domain({
            // 0.2 m around the tank, more where its walls (4 l₀) and a spacing need it.
            let margin = 0.2f64.max(5.0 * l0);
            Aabb::new(
                V::splat(-margin),
                corner(width + margin, (3.0 * depth).max(2.0 * depth + 5.0 * l0)),
            )
        })
}

/// How the tank of a [`SloshingTank`] is driven.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SloshingDrive {
    /// Sway along x: the tank's displacement x_T(t) = a (1 − cos ωt) (m).
    Sway,
    /// Roll about the horizontal axis through the middle of the tank at `axis_height`
    /// above its floor: the tank's angle θ(t) = a (1 − cos ωt) (radians,
    /// counter-clockwise, so that its right end rises first).
    Roll {
        /// The axis's height above the tank's floor (m; 0 turns it about the middle of
        /// its floor).
        axis_height: f64,
    },
}

/// The sloshing tank of [`sloshing_tank_2d`]: a rectangular tank `length` long, filled to
/// `depth`, driven by a (1 − cos ωt), swayed or rolled ([`SloshingDrive`]), for `cycles`
/// periods of the drive and then held still where the drive left it (as it started after
/// whole cycles), so that the water first follows the drive and then sloshes freely.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SloshingTank {
    /// The tank's inner length L (m).
    pub length: f64,
    /// The still water's depth h (m).
    pub depth: f64,
    /// How the tank is driven.
    pub drive: SloshingDrive,
    /// The drive's amplitude a: metres for sway (the tank moves between x = 0 and 2a),
    /// radians for roll (it turns between 0 and 2a).
    pub amplitude: f64,
    /// The drive's angular frequency ω (rad/s); `None` drives at the first natural
    /// frequency ω₁ ([`SloshingTank::natural_frequency`]).
    pub frequency: Option<f64>,
    /// How many periods 2π/ω the drive lasts.
    pub cycles: f64,
    /// Particle spacing l₀ (m).
    pub l0: f64,
}

impl Default for SloshingTank {
    /// The repository's sloshing rung: L = 0.6 m, h = 0.15 m (h/L = 0.25), swayed for one
    /// period at ω₁ with a = 5 mm, l₀ = 5 mm (h/30).
    fn default() -> Self {
        Self {
            length: 0.6,
            depth: 0.15,
            drive: SloshingDrive::Sway,
            amplitude: 0.005,
            frequency: None,
            cycles: 1.0,
            l0: 0.005,
        }
    }
}

/// g of the sloshing case's theory (m/s²), the library's default gravity.
const SLOSHING_G: f64 = 9.81;

impl SloshingTank {
    /// The n-th natural frequency of linear sloshing, ωₙ² = g kₙ tanh(kₙ h), kₙ = nπ/L
    /// (rad/s; g = 9.81 m/s²). Sway and roll excite the odd modes only.
    pub fn natural_frequency(&self, n: u32) -> f64 {
        let k = f64::from(n) * std::f64::consts::PI / self.length;
        (SLOSHING_G * k * (k * self.depth).tanh()).sqrt()
    }

    /// The drive's angular frequency ω (rad/s).
    pub fn drive_frequency(&self) -> f64 {
        self.frequency.unwrap_or_else(|| self.natural_frequency(1))
    }

    /// When the drive stops (s): `cycles` periods of 2π/ω.
    pub fn drive_end(&self) -> f64 {
        self.cycles * std::f64::consts::TAU / self.drive_frequency()
    }

    /// The drive's value and rate at `t`: the tank's displacement x_T (m) and velocity
    /// (m/s) for sway, its angle θ (rad) and angular velocity (rad/s) for roll; at rest
    /// before t = 0 and after the drive's end, where the drive left it.
    pub fn drive_at(&self, t: f64) -> (f64, f64) {
        let w = self.drive_frequency();
        let driven = (0.0..=self.drive_end()).contains(&t);
        let (s, c) = (w * t.clamp(0.0, self.drive_end())).sin_cos();
        let rate = if driven { self.amplitude * w * s } else { 0.0 };
        (self.amplitude * (1.0 - c), rate)
    }

    /// The tank's motion at `t`: its [`drive_at`](Self::drive_at) as a rigid motion of
    /// the tank as built (roll about its axis at the tank's middle).
    pub fn kinematics(&self, t: f64) -> crate::dynamics::Kinematics<DVec2> {
        let (value, rate) = self.drive_at(t);
        match self.drive {
            SloshingDrive::Sway => crate::dynamics::Kinematics::translation(
                DVec2::new(value, 0.0),
                DVec2::new(rate, 0.0),
            ),
            SloshingDrive::Roll { axis_height } => crate::dynamics::Kinematics::planar(
                DVec2::new(0.5 * self.length, axis_height),
                DVec2::ZERO,
                value,
                DVec2::ZERO,
                rate,
            ),
        }
    }

    /// The free-surface elevation η (m) of linear potential theory at `x` (m from the
    /// tank's left wall, in the tank's frame, along its vertical) at time `t` (s), the
    /// water at rest at t = 0: η = Σₙ ηₙ(t) cos(kₙ x) over the odd modes n ≤ 99, where
    /// η̈ₙ + ωₙ² ηₙ = (ωₙ²/g) (4L/(n²π²)) fₙ(t). For sway fₙ = ẍ_T. For roll about an
    /// axis at height z_O above the still surface (z_O = axis height − h), the tilted
    /// gravity and the turning walls give fₙ = g θ + Sₙ θ̈, Sₙ = z_O + (2/kₙ) tanh(kₙh/2)
    /// (the Stokes–Joukowski potential of the turning rectangle projected on mode n,
    /// derived here for this crate; the linear modal equations after Faltinsen 1978 and
    /// Faltinsen & Timokha 2009, ch. 5). Each is solved in closed form by Duhamel's
    /// integral (exact at resonance, ω = ωₙ, too), the stop of the drive included:
    /// after it the tank holds its last displacement or angle, and a drive stopped
    /// part-way through a cycle stops with a jump of its rate. Positive η at the left
    /// wall while the tank accelerates towards +x or tilts its right end up.
    pub fn linear_elevation(&self, x: f64, t: f64) -> f64 {
        use std::f64::consts::PI;
        let (a, w, end) = (self.amplitude, self.drive_frequency(), self.drive_end());
        let s = t.clamp(0.0, end);
        let theta_end = self.drive_at(end).0;
        // The rate the drive had when it stopped (it jumps to zero then).
        let rate_end = a * w * (w * end).sin();
        // s sin(A − e s/2) sinc(e s/2) = ∫₀ˢ sin(A − e τ) dτ, without a 0/0 at e = 0.
        let integral = |phase: f64, e: f64| {
            let half = 0.5 * e * s;
            let sinc = if half.abs() < 1e-8 {
                1.0
            } else {
                half.sin() / half
            };
            s * (phase - half).sin() * sinc
        };
        (1..100)
            .step_by(2)
            .map(|n| {
                let wn = self.natural_frequency(n);
                let k = f64::from(n) * PI / self.length;
                let weight =
                    wn * wn / SLOSHING_G * 4.0 * self.length / (f64::from(n * n) * PI.powi(2));
                // Duhamel's integrals ∫ f(τ) sin(ωₙ(t − τ)) dτ of the drive's parts: cos ωτ
                // and 1 over the drive (0 ≤ τ ≤ s), 1 after it (s ≤ τ ≤ t), and the stop,
                // −rate δ(τ − end).
                let cosine = 0.5 * (integral(wn * t, wn - w) + integral(wn * t, wn + w));
                let during = ((wn * (t - s)).cos() - (wn * t).cos()) / wn;
                let after = (1.0 - (wn * (t - s)).cos()) / wn;
                let stop = if t > end {
                    -rate_end * (wn * (t - end)).sin()
                } else {
                    0.0
                };
                // The response to the drive's second derivative, a ω² cos ωτ and the stop.
                let accelerated = a * w * w * cosine + stop;
                let response = match self.drive {
                    SloshingDrive::Sway => accelerated,
                    SloshingDrive::Roll { axis_height } => {
                        let z_o = axis_height - self.depth;
                        let s_n = z_o + 2.0 / k * (0.5 * k * self.depth).tanh();
                        // g θ with θ = a (1 − cos ωτ) while driven and θ_end after.
                        SLOSHING_G * (a * (during - cosine) + theta_end * after) + s_n * accelerated
                    }
                };
                weight * response / wn * (k * x).cos()
            })
            .sum()
    }
}

/// A 2D sloshing tank: still water h deep in a tank L long and 2h high (the moving
/// obstacle `tank`, walls 4 l₀ thick) that the [`SloshingTank`]'s drive sways along x or
/// rolls ([`SloshingTank::kinematics`]),
/// with two water-level gauges carried by the tank, `left` and `right`, l₀ inside its
/// end walls ([`Probe::carried_by`]; each reads the highest fluid particle within l₀ of
/// its line). The pressure gradient is the piezometric form
/// ([`GradientForm::MinimumPiezometric`]): with the minimum-pressure form the free
/// sloshing's height fell to 38% of linear theory's in four periods at h/30, where the
/// piezometric form kept it within 18% and its period within 0.1% (docs/validation.md,
/// "Sloshing in a swayed or rolled tank"). The domain holds the tank's path and reaches
/// 4h up (more for a roll, by the corners' reach); a particle thrown out of it is removed
/// and counted ([`Outflow::Remove`]).
///
/// # Errors
///
/// [`BuildError::InvalidParameter`](crate::BuildError::InvalidParameter) naming the
/// field for a length, depth, amplitude, frequency, number of cycles or l₀ that is not
/// finite and positive, or a roll axis's height that is not finite.
pub fn sloshing_tank_2d(tank: SloshingTank) -> Result<SimulationBuilder<DVec2>, crate::BuildError> {
    let SloshingTank {
        length,
        depth: h,
        amplitude,
        l0,
        ..
    } = tank;
    for (field, value) in [
        ("SloshingTank::length", length),
        ("SloshingTank::depth", h),
        ("SloshingTank::amplitude", amplitude),
        ("SloshingTank::frequency", tank.drive_frequency()),
        ("SloshingTank::cycles", tank.cycles),
        ("SloshingTank::l0", l0),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(crate::BuildError::InvalidParameter {
                field,
                value,
                expected: "finite and > 0",
            });
        }
    }
    let wall = 4.0 * l0;
    let (margin, low, high) = match tank.drive {
        SloshingDrive::Sway => (wall + 2.0 * amplitude + 2.0 * l0, wall + 2.0 * l0, 4.0 * h),
        SloshingDrive::Roll { axis_height } => {
            if !axis_height.is_finite() {
                return Err(crate::BuildError::InvalidParameter {
                    field: "SloshingDrive::Roll::axis_height",
                    value: axis_height,
                    expected: "finite",
                });
            }
            // The farthest a corner of the tank moves while it turns by up to 2a.
            let lever =
                (0.5 * length + wall).hypot((2.0 * h + wall - axis_height).max(axis_height + wall));
            let reach = 2.0 * amplitude.min(std::f64::consts::FRAC_PI_2) * lever;
            (
                wall + 2.0 * l0 + reach,
                wall + 2.0 * l0 + reach,
                4.0 * h + reach,
            )
        }
    };
    Ok(Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            outflow: Outflow::Remove,
            gradient: GradientForm::MinimumPiezometric,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(length, h)))
        .moving_obstacle(
            "tank",
            Tank::new(DVec2::ZERO, DVec2::new(length, 2.0 * h), wall),
            move |t: f64| tank.kinematics(t),
        )
        .probe(Probe::water_level("left", DVec2::new(l0, 0.0)).carried_by("tank"))
        .probe(Probe::water_level("right", DVec2::new(length - l0, 0.0)).carried_by("tank"))
        .domain(Aabb::new(
            DVec2::new(-margin, -low),
            DVec2::new(length + margin, high),
        )))
}
