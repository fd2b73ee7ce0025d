//! The stability suite (issue: hard cases stay numerically stable). Each case runs a real
//! duration and checks, after every step: no NaN or infinity (a failed step is a test
//! failure), no fluid particle outside the tank's cavity, the fluid count conserved, the
//! largest fluid pressure below a stated physical bound, and the kinetic energy bounded
//! by the potential energy released. Each prints its margins (largest pressure, smallest
//! distance to a wall, largest energy ratio) for docs/stability.md:
//! `cargo test --release --test stability -- --nocapture --test-threads 1`.
//!
//! These cases are the release tier: a debug `cargo test` (the fast tier) skips them.

use approx::assert_abs_diff_eq;
use glam::{DVec2, DVec3};
use mps::cases::tsunami_column;
use mps::operators::free_surface::Asymmetry;
use mps::operators::gradient::GradientForm;
use mps::scene::geometry::{Aabb, Ball, BoxShape, Difference, Shape, Tank};
use mps::{
    Collision, CollisionStage, Parameters, PressureSource, Shifting, Simulation, StepError,
    TimeStep, Vector,
};

const G: f64 = 9.81;
const RHO: f64 = 1000.0;

/// The cavity a case's fluid must stay in: per axis [min, max]; the last (vertical) axis
/// has only a floor when the tank is open.
struct Cavity<V: Vector> {
    min: V,
    max: V,
    open_top: bool,
    /// A solid inside the cavity the fluid must not enter (the column), if any.
    obstacle: Option<BoxShape<V>>,
}

/// What a case measured over its run.
#[derive(Debug)]
struct Margins {
    steps: u64,
    max_pressure: f64,
    min_wall_distance: f64,
    max_energy_ratio: f64,
    max_energy_gain: f64,
    max_speed: f64,
    guarded: usize,
}

fn potential<V: Vector>(sim: &Simulation<V>) -> f64 {
    let up = V::DIM - 1;
    sim.positions()[..sim.fluid_count()]
        .iter()
        .map(|p| G * p.get(up))
        .sum()
}

fn kinetic<V: Vector>(sim: &Simulation<V>) -> f64 {
    sim.velocities()[..sim.fluid_count()]
        .iter()
        .map(|u| 0.5 * u.length_squared())
        .sum()
}

/// Runs `sim` to `t_end` checking every step; `pressure_bound` in Pa. Energies are per
/// unit particle mass. The energy check is E_k ≤ 1.05 E_released + (1 − β) E_p0: the
/// scheme is not exactly conservative, and in nearly still water the released energy is
/// ~0 while the initial lattice relaxes. The relaxation is bounded by the free-surface
/// criterion: a particle whose number density falls more than 1 − β below n⁰ is taken for
/// free surface, so the water can settle by at most that fraction before the pressure
/// holds it, which releases at most (1 − β) E_p0 (E_p0 the potential energy above the
/// floor; β = 0.97: 3%, measured at most 2.5%). The margin reports the largest gain of
/// total energy, (E_k + E_p − E_k0 − E_p0)/E_p0.
fn run_checked<V: Vector>(
    name: &str,
    sim: &mut Simulation<V>,
    t_end: f64,
    cavity: &Cavity<V>,
    pressure_bound: f64,
) -> Margins {
    run_checked_with(name, sim, t_end, cavity, pressure_bound, |_| {})
}

/// [`run_checked`], calling `after_step` with the simulation after every step.
fn run_checked_with<V: Vector>(
    name: &str,
    sim: &mut Simulation<V>,
    t_end: f64,
    cavity: &Cavity<V>,
    pressure_bound: f64,
    mut after_step: impl FnMut(&Simulation<V>),
) -> Margins {
    let nf = sim.fluid_count();
    let e_p0 = potential(sim);
    let e_k0 = kinetic(sim);
    let slack = (1.0 - sim.parameters().free_surface.beta) * e_p0;
    let mut m = Margins {
        steps: 0,
        max_pressure: 0.0,
        min_wall_distance: f64::INFINITY,
        max_energy_ratio: 0.0,
        max_energy_gain: f64::NEG_INFINITY,
        max_speed: 0.0,
        guarded: 0,
    };
    while sim.time() < t_end {
        let info = sim
            .step()
            .unwrap_or_else(|e| panic!("{name}: step failed: {e}"));
        m.steps = info.step;
        m.guarded += info.guarded;
        m.max_speed = m.max_speed.max(info.max_speed);
        assert_eq!(sim.fluid_count(), nf, "{name}: fluid count changed");
        for (i, p) in sim.positions()[..nf].iter().enumerate() {
            assert!(p.is_finite() && sim.velocities()[i].is_finite());
            for a in 0..V::DIM {
                let below = p.get(a) - cavity.min.get(a);
                let above = cavity.max.get(a) - p.get(a);
                let d = if a == V::DIM - 1 && cavity.open_top {
                    below
                } else {
                    below.min(above)
                };
                m.min_wall_distance = m.min_wall_distance.min(d);
                assert!(
                    d >= 0.0,
                    "{name}: particle {i} outside the cavity at {:?}, t = {}",
                    p.to_vec(),
                    sim.time()
                );
            }
            if let Some(o) = &cavity.obstacle {
                let d = o.signed_distance(*p);
                m.min_wall_distance = m.min_wall_distance.min(d);
                assert!(
                    d >= 0.0,
                    "{name}: particle {i} inside the obstacle at {:?}",
                    p.to_vec()
                );
            }
        }
        let pmax = sim.pressures()[..nf].iter().fold(0.0f64, |a, &b| a.max(b));
        assert!(pmax.is_finite());
        m.max_pressure = m.max_pressure.max(pmax);
        assert!(
            pmax <= pressure_bound,
            "{name}: pressure {pmax} Pa above the bound {pressure_bound} Pa at t = {}",
            sim.time()
        );
        let released = e_p0 - potential(sim) + e_k0;
        let ek = kinetic(sim);
        if released > 0.05 * e_p0 {
            m.max_energy_ratio = m.max_energy_ratio.max(ek / released);
        }
        m.max_energy_gain = m.max_energy_gain.max((ek - released) / e_p0);
        assert!(
            ek <= 1.05 * released + slack,
            "{name}: kinetic energy {ek} above the released {released} at t = {}",
            sim.time()
        );
        after_step(sim);
    }
    println!(
        "{name}: {} steps, max pressure {:.0} Pa (bound {:.0}), min wall distance {:.4} m, max E_k/E_released {:.3}, max energy gain {:+.4} E_p0, max speed {:.2} m/s, guarded {}",
        m.steps,
        m.max_pressure,
        pressure_bound,
        m.min_wall_distance,
        m.max_energy_ratio,
        m.max_energy_gain,
        m.max_speed,
        m.guarded
    );
    m
}

/// A 2D open tank `width` × `height` at spacing `l0`, with the collision correction
/// (δ = 0.5, e = 0.2, Koshizuka et al. 1998): without it the standard scheme blows up
/// at the first wall impact of the dam break (measured: particles leave the tank at
/// t = 0.48 s at l₀ = L/16), as in the original MPS papers, which used it too.
fn tank_2d(l0: f64, width: f64, height: f64) -> mps::SimulationBuilder<DVec2> {
    Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            collision: Some(Collision::at(CollisionStage::Corrected)),
            ..Parameters::default()
        })
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(width, height), 4.0 * l0))
}

fn cavity_2d(width: f64, height: f64) -> Cavity<DVec2> {
    Cavity {
        min: DVec2::ZERO,
        max: DVec2::new(width, height),
        open_top: true,
        obstacle: None,
    }
}

/// Koshizuka & Oka's dam break (column L × 2L, tank 4L) run for 5 s in a tank 8L high
/// (the 3L tank of the experiment is overtopped by the run-up): the surge hits the right
/// wall, runs up, falls back, hits the left wall and sloshes. Pressure bound: 20 ρ g (2L),
/// twenty times the initial hydrostatic bottom pressure (impact peaks in MPS reach several
/// times it).
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn dam_break_2d_long_run_stays_in_the_tank() {
    dam_break_2d_checked("dam break 2D, 5 s", GradientForm::MinimumPressure);
}

/// The dam break of `dam_break_2d_long_run_stays_in_the_tank` with the collision
/// correction on the predicted state (`CollisionStage::Predicted`), under the same checks
/// and bounds.
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn dam_break_2d_with_collisions_before_the_pressure() {
    dam_break_2d_at(
        "dam break 2D, 5 s, collisions on the predicted state",
        GradientForm::MinimumPressure,
        CollisionStage::Predicted,
    );
}

/// The dam break of `dam_break_2d_long_run_stays_in_the_tank` with the pressure gradient
/// `gradient`, under its checks.
fn dam_break_2d_checked(name: &str, gradient: GradientForm) {
    dam_break_2d_at(name, gradient, CollisionStage::Corrected);
}

/// The dam break with the pressure gradient `gradient` and the collision correction at
/// `stage`, under the checks of `dam_break_2d_long_run_stays_in_the_tank`.
fn dam_break_2d_at(name: &str, gradient: GradientForm, stage: CollisionStage) {
    let l = mps::cases::KO_COLUMN;
    let (w, h) = (4.0 * l, 8.0 * l);
    let builder = with_gradient(tank_2d(l / 16.0, w, h), gradient);
    let p = *builder.parameters_ref();
    let mut sim = builder
        .parameters(Parameters {
            collision: p.collision.map(|c| Collision { stage, ..c }),
            ..p
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(l, 2.0 * l)))
        .build()
        .unwrap();
    run_checked(
        name,
        &mut sim,
        5.0,
        &cavity_2d(w, h),
        20.0 * RHO * G * 2.0 * l,
    );
}

/// The open-tank dam break whose runaway `StepError::Runaway` was made for: water
/// 0.6 × 0.3 m in a tank 1.61 m long and only 0.6 m high, l₀ = 0.01 m, with the default
/// parameters, whose collision correction acts on the predicted state
/// (`CollisionStage::Predicted`, δ = 0.5 l₀, e = 0.2), run for 3 s through the impact on
/// the far wall, the run-up and the wave's return, under the suite's checks; pressure
/// bound 20 ρ g (0.3 m), twenty times the initial bottom pressure. Without the collision
/// correction it runs away at 0.57 s, with it on the corrected velocities at 1.36 s
/// (`cargo run --release --example collision_stage -- --open-tank`, docs/stability.md).
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn open_tank_dam_break_holds_with_the_defaults() {
    let (l0, w, h) = (0.01, 1.61, 0.6);
    assert_eq!(
        Parameters::<DVec2>::default().collision,
        Some(Collision::at(CollisionStage::Predicted))
    );
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(0.6, 0.3)))
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(w, h), 4.0 * l0))
        .build()
        .unwrap();
    run_checked(
        "open-tank dam break, 3 s, the defaults (collisions on the predicted state)",
        &mut sim,
        3.0,
        &cavity_2d(w, h),
        20.0 * RHO * G * 0.3,
    );
}

/// The 3D dam break on a box in the geometry of Kleefsman et al. (2005): water
/// 1.228 × 1 × 0.55 m released at the far end of a tank 3.22 × 1 × 1 m onto a box
/// 0.161 × 0.403 × 0.161 m on its floor (`cases::dam_break_on_a_box_3d`), l₀ = 0.04 m,
/// with `Parameters::default()`, for 0.8 s: the bore's impact on the box and its run-up
/// on the near wall (a splash goes over the 1 m walls at 0.84 s, which the table's runs
/// remove). No particle may enter the box or leave the tank; pressure bound
/// 20 ρ g (0.55 m).
/// Without the collision correction it runs away at 0.63 s (`cargo run --release
/// --example collision_stage -- --box-3d`, docs/stability.md).
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn dam_break_on_a_box_in_3d_holds_with_the_defaults() {
    let mut sim = mps::cases::dam_break_on_a_box_3d(0.04).build().unwrap();
    let cavity = Cavity {
        min: DVec3::ZERO,
        max: mps::cases::KLEEFSMAN_TANK,
        open_top: true,
        obstacle: Some(mps::cases::kleefsman_box()),
    };
    run_checked(
        "3D dam break on a box, 0.8 s, the defaults",
        &mut sim,
        0.8,
        &cavity,
        20.0 * RHO * G * 0.55,
    );
}

/// `builder` with the pressure gradient `gradient`.
fn with_gradient(
    builder: mps::SimulationBuilder<DVec2>,
    gradient: GradientForm,
) -> mps::SimulationBuilder<DVec2> {
    let p = Parameters {
        gradient,
        ..*builder.parameters_ref()
    };
    builder.parameters(p)
}

/// The dam break and the drop into a pool of the two tests above and below with the
/// piezometric gradient (`GradientForm::MinimumPiezometric`), under the same checks and
/// bounds: the form's repulsion no longer carries the hydrostatic ρ g rₑ, so what keeps
/// these violent flows apart is the dynamic pressure and the collision correction; the
/// drop's splash and fragments exercise its free-surface rule (the minimum-pressure form
/// at flagged particles).
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn piezometric_gradient_dam_break_and_drop_stay_stable() {
    let form = GradientForm::MinimumPiezometric;
    dam_break_2d_checked("dam break 2D, 5 s, piezometric gradient", form);
    drop_into_pool_checked("drop into a pool, piezometric gradient", form);
}

/// The water-hammer pressure ρ c U of an impact at speed U, with the speed of sound
/// c = 1/√(ρ α) of the default compressibility α (water: c ≈ 1490 m/s): the largest
/// pressure any impact of water at U can produce.
fn water_hammer(u: f64) -> f64 {
    let alpha = Parameters::<DVec2>::default().compressibility;
    RHO * u / (RHO * alpha).sqrt()
}

/// A block of water 0.1 × 0.1 m dropped from 0.55 m onto the floor of a dry tank: it
/// hits at √(2 g 0.55) = 3.3 m/s. Pressure bound: the water-hammer pressure ρ c U.
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn block_dropped_on_the_floor_at_3_m_per_s() {
    // The side jets of the impact run up the walls past 1 m: a 2 m tank holds them.
    let (w, h, l0) = (0.4, 2.0, 0.005);
    let mut sim = tank_2d(l0, w, h)
        .domain(Aabb::new(DVec2::new(-0.1, -0.1), DVec2::new(0.5, 20.0)))
        .fluid(BoxShape::new(
            DVec2::new(0.15, 0.55),
            DVec2::new(0.25, 0.65),
        ))
        .build()
        .unwrap();
    let u = (2.0 * G * 0.55f64).sqrt();
    assert!(u >= 3.0);
    let m = run_checked(
        "block dropped at 3.3 m/s",
        &mut sim,
        0.8,
        &cavity_2d(w, h),
        water_hammer(u),
    );
    assert!(m.max_speed >= 3.0, "the block reached {} m/s", m.max_speed);
    // The edge jets of a flat impact outrun the impact speed (without bound for a flat
    // plate in Wagner's theory): 5 U is a check against blow-up, not a prediction.
    assert!(m.max_speed <= 5.0 * u, "speed {} m/s", m.max_speed);
    let top = sim.positions()[..sim.fluid_count()]
        .iter()
        .fold(0.0f64, |a, p| a.max(p.y));
    println!("block: highest particle at {top:.2} m");
}

/// A drop (radius 0.03 m) falls 0.27 m into a 0.1 m pool: splash, fragments, re-merging.
/// Pressure bound: the water-hammer pressure ρ c U at the impact speed √(2 g 0.27).
/// Re-merging: what the impact throws up (the crown's droplets, the central Worthington
/// jet of the crater's collapse) flies above the pool's surface under gravity alone, so
/// no particle may stay above 0.15 m (5 cm above the pool) for longer than a ballistic
/// flight at the run's largest speed U allows, 2 U / g; a particle that hovers above the
/// water or clings to a wall fails.
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn drop_into_pool_splashes_and_merges() {
    drop_into_pool_checked("drop into a pool", GradientForm::MinimumPressure);
}

/// The drop of `drop_into_pool_splashes_and_merges` with the pressure gradient
/// `gradient`, under its checks.
fn drop_into_pool_checked(name: &str, gradient: GradientForm) {
    let (w, h, l0) = (0.4, 0.8, 0.005);
    let mut sim = with_gradient(tank_2d(l0, w, h), gradient)
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(w, 0.1)))
        .fluid(Ball {
            center: DVec2::new(0.2, 0.4),
            radius: 0.03,
        })
        .build()
        .unwrap();
    let u = (2.0 * G * 0.27f64).sqrt();
    let splash_line = 0.15;
    // The time each particle (by id) last was below the splash line, and the longest
    // time any particle spent above it in one stay, with the particle.
    let mut last_below = vec![0.0; sim.fluid_count()];
    let mut longest = (0.0f64, 0u32);
    let m = run_checked_with(
        name,
        &mut sim,
        1.2,
        &cavity_2d(w, h),
        water_hammer(u),
        |sim| {
            let positions = &sim.positions()[..sim.fluid_count()];
            for (p, &id) in positions.iter().zip(sim.fluid_ids()) {
                let t = &mut last_below[id as usize];
                if p.y < splash_line {
                    *t = sim.time();
                } else if sim.time() - *t > longest.0 {
                    longest = (sim.time() - *t, id);
                }
            }
        },
    );
    let nf = sim.fluid_count();
    let back = sim.positions()[..nf]
        .iter()
        .filter(|p| p.y < splash_line)
        .count();
    let flight = 2.0 * m.max_speed / G;
    println!(
        "{name}: {back} of {nf} particles below {splash_line} m at t = 1.2 s; the longest stay above it {:.3} s (particle {}), a ballistic flight at most {flight:.3} s",
        longest.0, longest.1
    );
    assert!(
        longest.0 <= flight,
        "{name}: particle {} stayed {:.3} s above {splash_line} m, longer than a flight at {:.2} m/s",
        longest.1,
        longest.0,
        m.max_speed
    );
}

/// The 3D dam break on the column at a coarse l₀ = 0.04 m, through the reflected wave's
/// return (2.5 s). No particle may enter the column or leave the tank. Pressure bound:
/// 10 ρ g 0.3 (ten times the reservoir's hydrostatic bottom pressure).
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn tsunami_column_coarse_through_reflected_wave() {
    let l0 = 0.04;
    let mut sim = tsunami_column(l0, 1.5 * l0).build().unwrap();
    let cavity = Cavity {
        min: DVec3::ZERO,
        max: DVec3::new(1.6, 0.61, 0.75),
        open_top: true,
        obstacle: Some(mps::cases::tsunami_column_box()),
    };
    run_checked(
        "3D column, 2.5 s",
        &mut sim,
        2.5,
        &cavity,
        10.0 * RHO * G * 0.3,
    );
}

/// Side of the closed box (m) and its spacing l₀ (m).
const CLOSED_BOX: f64 = 0.2;
const CLOSED_L0: f64 = 0.01;

/// The closed box's parameters: collision correction and the mixed source (γ = 0.01).
fn closed_box_parameters() -> Parameters<DVec2> {
    Parameters {
        l0: CLOSED_L0,
        collision: Some(Collision::at(CollisionStage::Corrected)),
        source: PressureSource::Mixed { relaxation: 0.01 },
        ..Parameters::default()
    }
}

/// A square box of side `CLOSED_BOX` completely full of water, walled 4 l₀ thick.
fn closed_box(params: Parameters<DVec2>) -> Simulation<DVec2> {
    let (a, l0) = (CLOSED_BOX, params.l0);
    let inner = BoxShape::new(DVec2::ZERO, DVec2::splat(a));
    let shell = Difference(
        BoxShape::new(DVec2::splat(-4.0 * l0), DVec2::splat(a + 4.0 * l0)),
        inner,
    );
    Simulation::<DVec2>::builder()
        .parameters(params)
        .boundary(shell)
        .fluid(inner)
        .build()
        .unwrap()
}

/// The cavity of the closed box.
fn closed_box_cavity() -> Cavity<DVec2> {
    Cavity {
        min: DVec2::ZERO,
        max: DVec2::splat(CLOSED_BOX),
        open_top: false,
        obstacle: None,
    }
}

/// A closed box completely full of water: no free surface, so the pressure equation has
/// no Dirichlet particle and its matrix (without compressibility) is singular. The
/// treatment (`Simulation::step`, stage 4): every cluster of rows with no free-surface
/// particle in reach is found each step; its source is balanced to zero mean (the
/// compatibility condition of the pure Neumann problem) and, after the solve, its pressure
/// is shifted so that its minimum is zero (a box filled to the brim and sealed at
/// atmospheric pressure); α > 0 keeps the matrix definite for the solver. The case runs
/// with the mixed source (γ = 0.01), whose divergence term does not turn the slow rise of
/// the number density as the initial lattice relaxes (about 1.5% in 1 s) into pressure.
/// Checks over 2 s: the suite's checks, pressure below 25 ρ g H, speeds below √(2 g H)
/// (no particle of a box full of water can move faster than a fall through the whole
/// box; the relaxation jitter measured is 0.78 m/s against 1.98 m/s). Not checked here:
/// the hydrostatic profile, which the standard n* criterion does not keep (interior
/// particles whose n* dips below β n⁰ as the lattice relaxes are taken for free surface
/// and anchor the pressure at zero inside the water); the next test checks it with the
/// remedies that do.
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn closed_box_full_of_water_runs() {
    let h = CLOSED_BOX;
    let mut sim = closed_box(closed_box_parameters());
    let cavity = closed_box_cavity();
    let m = run_checked(
        "closed box full of water",
        &mut sim,
        2.0,
        &cavity,
        25.0 * RHO * G * h,
    );
    assert!(m.max_speed <= (2.0 * G * h).sqrt());
}

/// The closed box with the asymmetry free-surface test and particle shifting: no interior
/// particle is taken for free surface, so the sealed cluster's pressure is hydrostatic,
/// P(z) = ρ g (z_top − z) with z_top the top layer's mean height (its gauge sets that
/// layer's mean to zero). Each layer of particles (binned by floor(z/l₀)) is compared at
/// its own mean height over the last 0.5 s of 2 s, below the top layer: within 3% of
/// ρ g H at every layer, the bound. Measured 0.9% (`cargo run --release
/// --example quiet_water`); what remains is the pressure noise of a disordered packing
/// averaged over 500 steps and about 20 particles a layer. Plus the suite's checks.
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn closed_box_is_hydrostatic_with_asymmetry_and_shifting() {
    let (h, l0) = (CLOSED_BOX, CLOSED_L0);
    let mut params = closed_box_parameters();
    params.shifting = Some(Shifting::default());
    params.free_surface.asymmetry = Some(Asymmetry::default());
    let mut sim = closed_box(params);
    let cavity = closed_box_cavity();
    run_checked(
        "closed box, asymmetry and shifting",
        &mut sim,
        1.5,
        &cavity,
        25.0 * RHO * G * h,
    );
    let layers = (h / l0).round() as usize;
    let (mut p, mut z, mut n) = (vec![0.0; layers], vec![0.0; layers], vec![0usize; layers]);
    let nf = sim.fluid_count();
    while sim.time() < 2.0 {
        sim.step().unwrap();
        for i in 0..nf {
            let y = sim.positions()[i].y;
            let k = ((y / l0).floor().max(0.0) as usize).min(layers - 1);
            p[k] += sim.pressures()[i];
            z[k] += y;
            n[k] += 1;
        }
    }
    let mean = |v: &[f64], k: usize| v[k] / n[k] as f64;
    let top = layers - 1;
    let z_top = mean(&z, top);
    for k in (0..top).filter(|&k| n[k] > 0) {
        let exact = RHO * G * (z_top - mean(&z, k));
        println!(
            "layer {k}: {:.1} Pa, ρ g (z_top − z) = {exact:.1} Pa",
            mean(&p, k)
        );
        assert_abs_diff_eq!(mean(&p, k), exact, epsilon = 0.03 * RHO * G * h);
    }
}

/// Where the explicit stage alone takes a particle from r₀ at u₀ in n steps of Δt under
/// g (symplectic Euler: the velocity first): rₙ = r₀ + n Δt u₀ + n(n+1)/2 Δt² g.
fn ballistic(r0: DVec2, u0: DVec2, g: DVec2, dt: f64, n: f64) -> DVec2 {
    r0 + u0 * (n * dt) + g * (0.5 * n * (n + 1.0) * dt * dt)
}

/// A single particle and a 2 × 2 fragment thrown through the air: no neighbours (or
/// only surface neighbours), so P = 0 and the motion is the explicit stage's exactly:
/// with a fixed Δt, uₙ = u₀ + n Δt g and rₙ = r₀ + n Δt u₀ + n(n+1)/2 Δt² g. Tolerance
/// 1e-9 m (round-off over 300 steps).
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn isolated_particle_and_fragment_fly_ballistically() {
    let (l0, dt) = (0.01, 1e-3);
    let u0 = DVec2::new(1.0, 2.0);
    let single = BoxShape::new(DVec2::new(0.5, 1.0), DVec2::new(0.5 + l0, 1.0 + l0));
    let fragment = BoxShape::new(
        DVec2::new(1.0, 1.0),
        DVec2::new(1.0 + 2.0 * l0, 1.0 + 2.0 * l0),
    );
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            time_step: TimeStep::Fixed(dt),
            collision: Some(Collision::at(CollisionStage::Corrected)),
            ..Parameters::default()
        })
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(2.0, 2.0), 4.0 * l0))
        .fluid_moving(single, u0)
        .fluid_moving(fragment, u0)
        .build()
        .unwrap();
    assert_eq!(sim.fluid_count(), 5);
    let start: Vec<DVec2> = sim.positions()[..5].to_vec();
    let g = DVec2::new(0.0, -G);
    let steps = 300;
    for _ in 0..steps {
        let info = sim.step().unwrap();
        assert_eq!(info.unknowns, 0, "no particle has a pressure row");
    }
    let n = steps as f64;
    for (i, r0) in start.iter().enumerate() {
        let expected = ballistic(*r0, u0, g, dt, n);
        approx::assert_abs_diff_eq!(sim.positions()[i].x, expected.x, epsilon = 1e-9);
        approx::assert_abs_diff_eq!(sim.positions()[i].y, expected.y, epsilon = 1e-9);
        let u = u0 + g * (n * dt);
        approx::assert_abs_diff_eq!(sim.velocities()[i].y, u.y, epsilon = 1e-9);
    }
}

/// A 5 × 5 block of water in free fall with the piezometric gradient. Nothing
/// compresses it, so P = 0 everywhere, and its 16 free-surface particles (the
/// minimum-pressure form at P = 0) move as the explicit stage alone moves them:
/// rₙ = r₀ + n Δt u₀ + n(n+1)/2 Δt² g over 200 steps, to 1e-9 m (round-off). The inner
/// 3 × 3 is off the free surface and takes the piezometric form, whose ρ g cancels the
/// discrete gradient of the field's hydrostatic rise −ρ g·(rⱼ − rᵢ) only on a complete
/// neighbourhood: the centre's is, but the eight around it lack the block's outside, and
/// get a residual force (a known limitation of the form, docs/validation.md; measured:
/// up to 9.4e-5 m = 0.009 l₀ off the path after 0.2 s). Asserted for them: the block
/// keeps its shape, each within 0.1 l₀ of its path.
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn piezometric_gradient_block_in_free_fall() {
    let (l0, dt) = (0.01, 1e-3);
    let u0 = DVec2::new(0.5, 0.0);
    let block = BoxShape::new(
        DVec2::new(0.5, 1.0),
        DVec2::new(0.5 + 5.0 * l0, 1.0 + 5.0 * l0),
    );
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            time_step: TimeStep::Fixed(dt),
            gradient: GradientForm::MinimumPiezometric,
            ..Parameters::default()
        })
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(2.0, 2.0), 4.0 * l0))
        .fluid_moving(block, u0)
        .build()
        .unwrap();
    assert_eq!(sim.fluid_count(), 25);
    let start: Vec<DVec2> = sim.positions()[..25].to_vec();
    let g = DVec2::new(0.0, -G);
    let steps = 200;
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let n = steps as f64;
    let (mut surface, mut inner_worst) = (0, 0.0f64);
    for (i, r0) in start.iter().enumerate() {
        let expected = ballistic(*r0, u0, g, dt, n);
        let off = (sim.positions()[i] - expected).length();
        if sim.free_surface()[i] {
            surface += 1;
            assert_abs_diff_eq!(off, 0.0, epsilon = 1e-9);
        } else {
            inner_worst = inner_worst.max(off);
        }
    }
    println!(
        "block in free fall: {surface} surface particles on the ballistic path; the inner ones up to {inner_worst:.2e} m off it"
    );
    assert_eq!(surface, 16);
    assert!(
        inner_worst < 0.1 * l0,
        "inner particle {inner_worst} m off its path"
    );
}

/// A particle fired at a wall so fast that it moves 7 l₀ per step, farther than the wall
/// and dummy layers are thick (4 l₀): checking only where a step ends, it would land
/// beyond the wall and fall out of the tank. The guard tests its path and stops it at
/// the wall: over 100 steps (0.1 s) it stays in the tank's cavity and the run reports no
/// error.
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn particle_faster_than_a_wall_per_step_stays_in_the_tank() {
    let (l0, dt) = (0.01, 1e-3);
    let u0 = DVec2::new(70.0, 0.0);
    let single = BoxShape::new(DVec2::new(1.0, 0.5), DVec2::new(1.0 + l0, 0.5 + l0));
    let (w, h) = (2.0, 2.0);
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            time_step: TimeStep::Fixed(dt),
            ..Parameters::default()
        })
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(w, h), 4.0 * l0))
        .fluid_moving(single, u0)
        .build()
        .unwrap();
    assert_eq!(sim.fluid_count(), 1);
    let mut guarded = 0;
    for _ in 0..100 {
        guarded += sim
            .step()
            .expect("the particle stays in the domain")
            .guarded;
        let r = sim.positions()[0];
        assert!(
            r.x > 0.0 && r.x < w && r.y > 0.0,
            "particle at {r:?} left the cavity"
        );
    }
    assert!(guarded >= 1, "the wall stopped the particle");
    assert!(
        sim.velocities()[0].x <= 0.0,
        "no velocity left into the wall"
    );
}

/// Fluid initialised touching the walls and corners: the water fills the tank's whole
/// width, so its first lattice layer sits l₀/2 from the floor and both side walls.
/// It must settle without leaving, with speeds below √(2 g H) (no particle of water at
/// rest can move faster than a fall through its depth; the initial lattice's relaxation
/// jitter stays well below) and pressures below 3 ρ g H.
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn fluid_touching_walls_and_corners() {
    let (w, h, l0) = (0.3, 0.15, 0.01);
    let mut sim = tank_2d(l0, w, 0.4)
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(w, h)))
        .build()
        .unwrap();
    let m = run_checked(
        "fluid touching walls and corners",
        &mut sim,
        2.0,
        &cavity_2d(w, 0.4),
        3.0 * RHO * G * h,
    );
    assert!(m.max_speed <= (2.0 * G * h).sqrt());
}

/// What a still tank measured.
struct StillTank {
    /// Largest speed over the run (m/s).
    vmax: f64,
    /// RMS speed of the fluid at the end (m/s).
    rms: f64,
    /// Bottom-row mean pressure over the second half of the run, and its standard
    /// deviation in time (Pa).
    mean: f64,
    sd: f64,
    /// Mean over the last quarter minus mean over the third quarter (Pa).
    drift: f64,
}

/// Hydrostatic tank 0.2 × 0.2 m at l₀ = 0.01 m for `t_end` s with the given source and
/// step; a step that fails ends the run with its error.
fn still_tank(
    source: PressureSource,
    time_step: TimeStep,
    t_end: f64,
) -> Result<StillTank, StepError> {
    let (w, h, l0) = (0.2, 0.2, 0.01);
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            source,
            time_step,
            ..Parameters::default()
        })
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(w, 0.4), 4.0 * l0))
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(w, h)))
        .build()
        .unwrap();
    let nf = sim.fluid_count();
    let bottom: Vec<usize> = (0..nf).filter(|&i| sim.positions()[i].y < l0).collect();
    let (mut vmax, mut samples) = (0.0f64, Vec::new());
    while sim.time() < t_end {
        let info = sim.step()?;
        vmax = vmax.max(info.max_speed);
        if sim.time() > 0.5 * t_end {
            let p: f64 = bottom.iter().map(|&i| sim.pressures()[i]).sum();
            samples.push(p / bottom.len() as f64);
        }
    }
    let avg = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let mean = avg(&samples);
    let var = samples.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / samples.len() as f64;
    let half = samples.len() / 2;
    let rms = (sim.velocities()[..nf]
        .iter()
        .map(|u| u.length_squared())
        .sum::<f64>()
        / nf as f64)
        .sqrt();
    Ok(StillTank {
        vmax,
        rms,
        mean,
        sd: var.sqrt(),
        drift: avg(&samples[half..]) - avg(&samples[..half]),
    })
}

/// Δt = 1e-5 s, a hundred times below the usual step. The standard source
/// −γ (ρ/Δt²)(n* − n⁰)/n⁰ turns the same number-density jitter into a pressure 1/Δt²
/// larger, and the tank boils: speeds of several m/s within 0.1 s, or a particle past
/// the runaway limit (`StepError::Runaway`), which the order of the solver's last
/// digits decides; either is the failure, and the test asserts it (the tank is not
/// held still). The remedy is the mixed source of Tanaka & Masunaga (2010), whose
/// velocity-divergence term scales as 1/Δt, with a density weight γ = 2e-4
/// (γ/Δt² = 2e6 1/s², ten times the standard source's 0.2/(1e-3)² at the usual step):
/// it holds the tank still (max speed below 0.02 √(gH)) with the bottom pressure within
/// 2% of ρ g (H − l₀/2).
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn very_small_time_step_mixed_source_holds() {
    let (h, l0, t_end) = (0.2, 0.01, 0.1);
    let dt = TimeStep::Fixed(1e-5);
    let hydro = RHO * G * (h - 0.5 * l0);
    let still = 0.02 * (G * h).sqrt();
    match still_tank(PressureSource::default(), dt, t_end) {
        Ok(std) => {
            println!(
                "Δt = 1e-5 s, {t_end} s: standard source max speed {:.3} m/s, bottom pressure {:.0} ± {:.0} Pa",
                std.vmax, std.mean, std.sd
            );
            assert!(std.vmax > still, "the standard source held the tank still");
        }
        Err(e) => {
            println!("Δt = 1e-5 s, {t_end} s: standard source failed: {e}");
            assert!(e.is_numerical(), "{e}");
        }
    }
    let mix = still_tank(PressureSource::Mixed { relaxation: 2e-4 }, dt, t_end)
        .unwrap_or_else(|e| panic!("mixed source: {e}"));
    println!(
        "Δt = 1e-5 s, {t_end} s: mixed source max speed {:.4} m/s, bottom pressure {:.0} ± {:.0} Pa (ρ g (H − l0/2) = {hydro:.0} Pa)",
        mix.vmax, mix.mean, mix.sd
    );
    assert!(mix.vmax <= still);
    approx::assert_abs_diff_eq!(mix.mean, hydro, epsilon = 0.02 * hydro);
}

/// Still water for 10 s. The initial square lattice is not an equilibrium of the
/// minimum-pressure gradient: it relaxes into a disordered packing within about a second
/// and keeps a jitter (printed: the RMS speed at the end and the largest speed, at the
/// free surface). Bounds: largest speed below 0.5 √(gH) = 0.7 m/s, RMS speed at the end
/// below 0.1 √(gH); the bottom pressure over the last 5 s within 3% of ρ g (H − l₀/2),
/// and no drift beyond that: the means over 5–7.5 s and 7.5–10 s within 3% of each
/// other. (Within 1%, 19 Pa, was inside the jitter: with only the order of the solver's
/// sums changed, the drift went from +6 to −33 Pa: the packing relaxes over seconds, so
/// a quarter's mean is far less certain than its 2 500 samples suggest.)
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn still_water_ten_seconds() {
    let (h, l0) = (0.2, 0.01);
    let hydro = RHO * G * (h - 0.5 * l0);
    let s = still_tank(
        PressureSource::default(),
        Parameters::<DVec2>::default().time_step,
        10.0,
    )
    .unwrap_or_else(|e| panic!("still water: {e}"));
    let c = (G * h).sqrt();
    println!(
        "still water, 10 s: max speed {:.3} m/s, RMS speed at the end {:.3} m/s (√(gH) = {c:.2}), bottom pressure {:.0} ± {:.0} Pa (ρ g (H − l0/2) = {hydro:.0} Pa), drift {:+.1} Pa",
        s.vmax, s.rms, s.mean, s.sd, s.drift
    );
    assert!(s.vmax <= 0.5 * c);
    assert!(s.rms <= 0.1 * c);
    approx::assert_abs_diff_eq!(s.mean, hydro, epsilon = 0.03 * hydro);
    assert!(s.drift.abs() <= 0.03 * hydro);
}

/// Deep still water at a fine spacing: 120 layers (l₀ = 0.005 m, 0.6 m deep) in a tank
/// 0.15 m wide, 1.5 s, the defaults. With the step held only to its 1e-3 s cap,
/// Δt √(gH)/l₀ = 0.49, this tank runs away at t = 0.56 s (`cargo run --release --example
/// deep_still_water -- --l0 0.005 --depth 0.6 --width 0.15 --wave-courant 0`); the
/// default wave limit C_g = 0.3 holds the step to 0.3 l₀/√(gH), and the water holds:
/// every step's checks (`run_checked`), the pressure below twenty times the hydrostatic
/// bottom pressure ρ g H (the dam break's blow-up bound: a particle that closes in on
/// a neighbour reads a spike of several ρ g H from the source), and
/// no particle faster than a fall through the whole depth, √(2 g H) (the bound of the
/// hydrostatic tests: the surface's jitter throws single particles at up to a few metres
/// a second).
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn deep_still_water_at_a_fine_spacing_holds() {
    let (l0, w, h) = (0.005, 0.15, 0.6);
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(w, 2.0 * h), 4.0 * l0))
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(w, h)))
        .build()
        .unwrap();
    let cavity = cavity_2d(w, 2.0 * h);
    let m = run_checked(
        "deep still water",
        &mut sim,
        1.5,
        &cavity,
        20.0 * RHO * G * h,
    );
    assert!(
        m.max_speed < (2.0 * G * h).sqrt(),
        "largest speed {} m/s",
        m.max_speed
    );
}

/// A tank rolled at its first sloshing frequency, ±6° about the middle of its floor: a
/// 2D tank 0.6 m long, walls 0.3 m high, water 0.15 m deep, l₀ = 0.01 m, the
/// piezometric gradient of the sloshing case. The resonant wave runs up the walls and
/// over their rims from about 1.5 s; the spilt water falls outside the tank and leaves the
/// domain (removed and counted, `Outflow::Remove`). For 2.5 s: no failed step, no fluid
/// particle inside a wall (its signed distance to the moving tank, at the tank's pose,
/// not below −1e-6 l₀ after any step), the fluid count plus the removed particles
/// conserved, and the fluid pressure below 20 ρ g h. Before the guard sent water that sank
/// into a rim back out of it, such a particle was put back through the wall into the tank,
/// next to the water there, and the run ran away at 1.67 s.
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn a_tank_rolled_at_resonance_spills_over_its_rims_and_holds() {
    let (l0, len, h) = (0.01, 0.6, 0.15);
    let k = std::f64::consts::PI / len;
    let w1 = (G * k * (k * h).tanh()).sqrt();
    let amplitude = 6f64.to_radians();
    let pivot = DVec2::new(0.5 * len, 0.0);
    let tank = Tank::new(DVec2::ZERO, DVec2::new(len, 2.0 * h), 4.0 * l0);
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            gradient: GradientForm::MinimumPiezometric,
            outflow: mps::Outflow::Remove,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(len, h)))
        .moving_obstacle("tank", tank, move |t: f64| {
            let (s, c) = (w1 * t).sin_cos();
            mps::dynamics::Kinematics::planar(
                pivot,
                DVec2::ZERO,
                amplitude * s,
                DVec2::ZERO,
                amplitude * w1 * c,
            )
        })
        .domain(Aabb::new(DVec2::new(-0.2, -0.2), DVec2::new(0.8, 0.6)))
        .build()
        .unwrap();
    let fluid = sim.fluid_count();
    let (mut deepest, mut max_pressure) = (f64::INFINITY, 0.0f64);
    while sim.time() < 2.5 {
        sim.step()
            .unwrap_or_else(|e| panic!("the rolled tank failed: {e}"));
        assert_eq!(sim.fluid_count() + sim.left_domain(), fluid);
        let pose = sim.body("tank").unwrap();
        for (i, p) in sim.positions()[..sim.fluid_count()].iter().enumerate() {
            assert!(p.is_finite() && sim.velocities()[i].is_finite());
            deepest = deepest.min(tank.signed_distance(pose.locate(*p)));
        }
        max_pressure = max_pressure.max(
            sim.pressures()[..sim.fluid_count()]
                .iter()
                .fold(0.0f64, |a, &b| a.max(b)),
        );
    }
    println!(
        "rolled tank, 2.5 s: {} steps, {} particles spilt, deepest in a wall {deepest:.2e} m, max pressure {max_pressure:.0} Pa",
        sim.steps(),
        sim.left_domain()
    );
    assert!(sim.left_domain() > 0, "no water went over the rims");
    assert!(
        deepest >= -1e-6 * l0,
        "a fluid particle {deepest} m inside a wall"
    );
    assert!(
        max_pressure < 20.0 * RHO * G * h,
        "pressure {max_pressure} Pa"
    );
}
