//! Moving solids through the public API: their particles follow the prescribed motion,
//! carry its velocity, a body at rest changes nothing, a body that leaves the domain or
//! crosses more than l₀ in a step is a typed error, and a piston makes a solitary wave
//! with the right celerity.

use approx::assert_relative_eq;
use mps::cases::{SolitaryFlume, solitary_wave_2d};
use mps::dynamics::SolitaryTheory;
use mps::dynamics::{Kinematics, Table};
use mps::glam::DVec2;
use mps::scene::geometry::{Aabb, BoxShape, Tank};
use mps::{
    CourantLimits, Parameters, Shifting, ShiftingSpeed, Simulation, SimulationBuilder, StepError,
    TimeStep,
};

#[path = "common/restart.rs"]
mod restart;
#[path = "../examples/common/series.rs"]
mod series;
use series::{column_level, travel_time};

const L0: f64 = 0.02;

/// Still water 0.4 × 0.2 m in a tank 0.8 m long, and a plate 0.08 m wide standing in the
/// dry part, which `with_plate` adds.
fn tank(
    with_plate: impl FnOnce(SimulationBuilder<DVec2>, BoxShape<DVec2>) -> SimulationBuilder<DVec2>,
) -> SimulationBuilder<DVec2> {
    let b = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0: L0,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(0.4, 0.2)))
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(0.8, 0.4), 4.0 * L0))
        .domain(Aabb::new(DVec2::new(-0.2, -0.2), DVec2::new(1.0, 0.8)));
    with_plate(
        b,
        BoxShape::new(DVec2::new(0.6, 0.1), DVec2::new(0.68, 0.3)),
    )
}

#[test]
fn a_moving_plate_carries_its_particles_and_their_velocity() {
    let v = DVec2::new(0.0, 0.2);
    let mut sim = tank(|b, plate| {
        b.moving_obstacle("plate", plate, move |t: f64| {
            Kinematics::translation(v * t, v)
        })
    })
    .build()
    .unwrap();
    let ids: Vec<usize> = sim
        .body_particles("plate")
        .unwrap()
        .iter()
        .map(|&i| i as usize)
        .collect();
    assert!(!ids.is_empty());
    let start: Vec<DVec2> = ids.iter().map(|&i| sim.positions()[i]).collect();
    sim.run_until(0.1).unwrap();
    let t = sim.time();
    for (k, &i) in ids.iter().enumerate() {
        let moved = sim.positions()[i] - start[k];
        assert_relative_eq!(moved.x, 0.0, epsilon = 1e-12);
        assert_relative_eq!(moved.y, v.y * t, epsilon = 1e-12);
        assert_eq!(sim.velocities()[i], v);
    }
    assert!(sim.body_particles("nothing").is_none());
}

#[test]
fn a_body_at_rest_changes_no_bit() {
    let mut fixed = tank(|b, plate| b.obstacle("plate", plate)).build().unwrap();
    let mut moving =
        tank(|b, plate| b.moving_obstacle("plate", plate, |_: f64| Kinematics::<DVec2>::at_rest()))
            .build()
            .unwrap();
    for _ in 0..20 {
        let (a, b) = (fixed.step().unwrap(), moving.step().unwrap());
        assert_eq!(a.dt, b.dt);
    }
    assert_eq!(fixed.positions(), moving.positions());
    assert_eq!(fixed.pressures(), moving.pressures());
}

/// A drive record read from a file is the table of its rows: (t, s) along a direction,
/// or (t, x, y[, z]); unreadable files, bad lines and a direction that is not a unit
/// vector are typed errors.
#[test]
fn a_drive_record_file_is_the_table_of_its_rows() {
    use mps::dynamics::{Motion, MotionError};
    use mps::glam::DVec3;
    let dir = std::env::temp_dir().join(format!("mps-drive-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("paddle.csv");
    std::fs::write(&path, "# paddle\nt [s], x [m]\n0, 0\n0.4, 0.08\n1.0, 0.1\n").unwrap();
    let direction = DVec2::new(0.6, 0.8);
    let read = Table::read_along(&path, direction).unwrap();
    let given = Table::new([
        (0.0, DVec2::ZERO),
        (0.4, 0.08 * direction),
        (1.0, 0.1 * direction),
    ])
    .unwrap();
    assert_eq!(read, given);
    for t in [-0.1, 0.0, 0.2, 0.4, 0.7, 1.0, 2.0] {
        assert_eq!(read.kinematics(t), given.kinematics(t));
    }
    // (t, x, y, z) rows in 3D, tab-separated.
    std::fs::write(&path, "0\t0\t0\t0\n2\t0\t0\t0.5\n").unwrap();
    let lift = Table::<DVec3>::read(&path).unwrap();
    let k = lift.kinematics(1.0);
    assert_relative_eq!(k.displacement.z, 0.25, epsilon = 1e-15);
    assert_relative_eq!(k.velocity.z, 0.25, epsilon = 1e-15);
    // Errors: a row of the wrong length (with its line), a missing file, a direction
    // that is not a unit vector, too few rows, times that go back.
    std::fs::write(&path, "0 0\n1 0 0\n").unwrap();
    assert!(matches!(
        Table::read_along(&path, DVec2::X),
        Err(MotionError::Parse { line: 2, .. })
    ));
    assert!(matches!(
        Table::<DVec2>::read(dir.join("missing.csv")),
        Err(MotionError::Read { .. })
    ));
    assert!(matches!(
        Table::read_along(&path, DVec2::new(1.0, 1.0)),
        Err(MotionError::InvalidField { .. })
    ));
    std::fs::write(&path, "t s\n0 0\n").unwrap();
    assert!(matches!(
        Table::read_along(&path, DVec2::X),
        Err(MotionError::TooFewRows { rows: 1 })
    ));
    std::fs::write(&path, "0 0\n1 0.1\n0.5 0.2\n").unwrap();
    assert!(matches!(
        Table::read_along(&path, DVec2::X),
        Err(MotionError::TimesNotIncreasing { row: 2, .. })
    ));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_body_that_leaves_the_domain_is_a_typed_error() {
    // Up at 4 m/s: the plate's top (0.3 m) reaches the domain's top (0.8 m) at 0.125 s.
    let table = Table::new([(0.0, DVec2::ZERO), (1.0, DVec2::new(0.0, 4.0))]).unwrap();
    let mut sim = tank(|b, plate| b.moving_obstacle("lift", plate, table))
        .build()
        .unwrap();
    let err = sim.run_until(0.5).unwrap_err();
    match &err {
        StepError::BodyLeftDomain { body, time, .. } => {
            assert_eq!(body, "lift");
            assert!((0.1..0.2).contains(time), "{err}");
        }
        other => panic!("expected BodyLeftDomain, got {other}"),
    }
    // The failed step left the state as it was: stepping again fails the same way.
    assert!(matches!(sim.step(), Err(StepError::BodyLeftDomain { .. })));
}

#[test]
fn a_body_faster_than_a_spacing_per_fixed_step_is_a_typed_error() {
    let v = DVec2::new(-30.0, 0.0);
    let mut sim = tank(|b, plate| {
        b.moving_boundary(plate, move |t: f64| {
            Kinematics::translation(v * t.min(1e-3), v)
        })
    })
    .parameters(Parameters {
        l0: L0,
        time_step: TimeStep::Fixed(1e-3),
        ..Parameters::default()
    })
    .build()
    .unwrap();
    match sim.step() {
        Err(StepError::BodyTooFast { body, distance, .. }) => {
            assert_eq!(body, "boundary 1");
            assert!(distance > L0);
        }
        other => panic!("expected BodyTooFast, got {other:?}"),
    }
}

#[test]
fn the_courant_step_follows_a_fast_body() {
    // A plate rising at 8 m/s in the dry part: C l₀ / 8 m/s = 5e-4 s at C = 0.2, below
    // the cap of 1e-3 s and the still water's limit, so the body's speed sets Δt.
    let v = DVec2::new(0.0, 8.0);
    let mut sim = tank(|b, plate| {
        b.moving_obstacle("plate", plate, move |t: f64| {
            Kinematics::translation(v * t, v)
        })
    })
    .build()
    .unwrap();
    sim.step().unwrap();
    let TimeStep::Courant(CourantLimits { courant, .. }) = sim.parameters().time_step else {
        panic!("the default time step is Courant");
    };
    let info = sim.step().unwrap();
    assert_relative_eq!(info.dt, courant * L0 / v.y, max_relative = 1e-12);
}

/// A solitary wave of A/h = 0.2 in water h = 0.1 m at the coarse l₀ = h/10, in a flume
/// long enough (1.5 m beyond the last gauge) that the far wall's reflection arrives after
/// the crest has passed: its crest runs between the gauges at 10 h and 15 h at
/// c = √(g (h + A)) within 5%. The travel time is the lag of the largest
/// cross-correlation of the two water levels; the level is the fluid area in a column
/// h/2 wide. Its crest, the highest level of a column h wide (which moves in steps of
/// l₀²/h, 5% of A here), is within 20% of A (four steps) at both gauges: at h/10 the
/// wave is two particles high (measured: 1.15 A and 1.10 A), and the flume's
/// piezometric gradient keeps its height (with the minimum-pressure form the crest lost
/// a third by 20 h at h/20, docs/validation.md, rung 5).
#[test]
#[cfg_attr(debug_assertions, ignore = "a 3 s run: release tier")]
fn a_piston_makes_a_solitary_wave_at_its_celerity() {
    let (h, a) = (0.1, 0.02);
    let l0 = h / 10.0;
    let flume = SolitaryFlume {
        depth: h,
        amplitude: a,
        length: 3.0,
        l0,
        theory: SolitaryTheory::Boussinesq,
    };
    let piston = flume.piston().unwrap();
    let c = piston.celerity();
    let mut sim = solitary_wave_2d(flume).unwrap().build().unwrap();
    let gauges = [1.0, 1.5];
    let t_end = piston.peak_time() + 1.5 / c + 3.0 / (piston.wave_number() * c);
    let mut rows: Vec<(f64, [f64; 2])> = Vec::new();
    let mut crest = [f64::MIN; 2];
    while sim.time() < t_end {
        sim.step().unwrap();
        let fluid = &sim.positions()[..sim.fluid_count()];
        let level = |x: f64, w: f64| column_level(fluid.iter().map(|p| p.x), x, w, l0 * l0);
        rows.push((
            sim.time(),
            [level(gauges[0], 0.5 * h), level(gauges[1], 0.5 * h)],
        ));
        for (c, &x) in crest.iter_mut().zip(&gauges) {
            *c = c.max(level(x, h) - h);
        }
    }
    println!(
        "crest at 10 h and 15 h: {:.3} A, {:.3} A",
        crest[0] / a,
        crest[1] / a
    );
    for c in crest {
        assert_relative_eq!(c, a, max_relative = 0.2);
    }
    // The travel time between the gauges from the whole wave (the level moves in steps
    // of l₀²/(h/2), a tenth of A here, so one sample is noisy; the whole wave is not).
    let times: Vec<f64> = rows.iter().map(|r| r.0).collect();
    // The elevations η = level − h.
    let gauge = |k: usize| -> Vec<f64> { rows.iter().map(|r| r.1[k] - h).collect() };
    let measured = (gauges[1] - gauges[0]) / travel_time(&times, &gauge(0), &gauge(1), false);
    assert_relative_eq!(measured, c, max_relative = 0.05);
}

/// Stokes' first problem through a moving wall's velocity: a floor that starts to slide
/// at U in its own plane (a belt: its velocity is U, its place unchanged) drags still
/// fluid of viscosity ν as u(y, t) = U erfc(y / (2√(νt))), y above the wetted surface.
/// 2D, a slab 0.6 × 0.2 m with free ends (so no pressure builds up against a wall), l₀ =
/// 0.01 m, ν = 10⁻³ m²/s, no gravity, t = 0.5 s (√(νt) = 2.2 l₀). The mean velocity of
/// the fluid in the middle third, in bins one spacing high, is within 0.03 U of the
/// solution at every height: the Laplacian model at rₑ,ₗₐₚ = 2.1 l₀ misses the plane
/// Poiseuille profile by 2.4% (tests/viscosity.rs), and the mirrored wall velocity is a
/// linear extrapolation. The same run seen from the belt (the wall at rest, the fluid
/// moving at −U) gives the same profile to 0.1% of U: the moving wall enters the viscous
/// term as Galilean invariance says it must.
#[test]
#[cfg_attr(debug_assertions, ignore = "two 0.5 s runs: release tier")]
fn a_sliding_floor_drags_the_fluid_as_in_stokes_first_problem() {
    let (l0, nu, u) = (0.01, 1e-3, 0.1);
    let (width, depth) = (0.6, 0.2);
    let profile = |moving: bool| -> Vec<f64> {
        let floor = BoxShape::new(
            DVec2::new(-4.0 * l0, -4.0 * l0),
            DVec2::new(width + 4.0 * l0, 0.0),
        );
        let slab = BoxShape::new(DVec2::ZERO, DVec2::new(width, depth));
        let b = Simulation::<DVec2>::builder().parameters(Parameters {
            l0,
            viscosity: nu,
            gravity: DVec2::ZERO,
            ..Parameters::default()
        });
        let b = if moving {
            let belt = move |_: f64| Kinematics::translation(DVec2::ZERO, DVec2::new(u, 0.0));
            b.fluid(slab).moving_obstacle("belt", floor, belt)
        } else {
            b.fluid_moving(slab, DVec2::new(-u, 0.0))
                .obstacle("belt", floor)
        };
        let mut sim = b.build().unwrap();
        sim.run_until(0.5).unwrap();
        let nf = sim.fluid_count();
        let (p, v) = (&sim.positions()[..nf], &sim.velocities()[..nf]);
        let frame = if moving { 0.0 } else { u };
        (0..8)
            .map(|bin| {
                let (lo, hi) = (bin as f64 * l0, (bin + 1) as f64 * l0);
                let picked: Vec<f64> = p
                    .iter()
                    .zip(v)
                    .filter(|(q, _)| {
                        q.x > width / 3.0 && q.x < 2.0 * width / 3.0 && q.y >= lo && q.y < hi
                    })
                    .map(|(_, w)| w.x + frame)
                    .collect();
                picked.iter().sum::<f64>() / picked.len() as f64
            })
            .collect()
    };
    let (belt, still) = (profile(true), profile(false));
    let delta = 2.0 * (nu * 0.5f64).sqrt();
    for (bin, (&a, &b)) in belt.iter().zip(&still).enumerate() {
        let y = (bin as f64 + 0.5) * l0;
        let exact = u * erfc(y / delta);
        assert!(
            (a - exact).abs() < 0.03 * u,
            "y = {y}: u = {a}, Stokes {exact}"
        );
        assert!(
            (a - b).abs() < 1e-3 * u,
            "y = {y}: belt {a}, wall frame {b}"
        );
    }
}

/// erfc by the Abramowitz & Stegun 7.1.26 fit (|error| < 1.5e-7).
fn erfc(x: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.327_591_1 * x);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    poly * (-x * x).exp()
}

/// The mean load on the floor of a 0.2 m wide tank of water 0.1 m deep (per metre, 2D,
/// l₀ = 0.01 m, a fixed step of 1e-3 s) over 0.1 s ≤ t ≤ `end`: the tank rising with a
/// constant acceleration a = g from rest (z = ½ a t², a moving obstacle) when `moving`,
/// else at rest under a gravity of g + a; with the given particle shifting, if any.
/// A step's error is returned with the time it happened.
fn elevator_floor_load(moving: bool, shifting: Option<Shifting>, end: f64) -> Result<f64, String> {
    let (w, h, l0, g) = (0.2, 0.1, 0.01, 9.81);
    let a = g;
    let tank = Tank::new(DVec2::ZERO, DVec2::new(w, 2.0 * h), 4.0 * l0);
    let builder = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            time_step: TimeStep::Fixed(1e-3),
            gravity: DVec2::new(0.0, if moving { -g } else { -(g + a) }),
            shifting,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(w, h)));
    let builder = if moving {
        builder.moving_obstacle("tank", tank, move |t: f64| {
            Kinematics::translation(DVec2::new(0.0, 0.5 * a * t * t), DVec2::new(0.0, a * t))
        })
    } else {
        builder.obstacle("tank", tank)
    };
    let top = 0.5 * a * end * end + 3.0 * h;
    let mut sim = builder
        .domain(Aabb::new(DVec2::new(-0.1, -0.1), DVec2::new(0.3, top)))
        .build()
        .unwrap();
    let (mut sum, mut n) = (0.0, 0);
    while sim.time() < end - 1e-9 {
        sim.step()
            .map_err(|e| format!("t = {:.3} s: {e}", sim.time()))?;
        if sim.time() > 0.1 {
            sum -= sim.obstacle("tank").unwrap().force().y;
            n += 1;
        }
    }
    Ok(sum / n as f64)
}

/// A tank of water in an elevator: the whole tank, a moving obstacle, rises with a
/// constant acceleration a = g from rest (z = ½ a t²). In the tank's frame the water
/// feels g + a, so its floor must carry what the floor of the same tank at rest under a
/// gravity of g + a carries (W = 0.2 m wide, H = 0.1 m deep, per metre in 2D; the side
/// walls' loads cancel). The face pressure's extrapolation from the fluid to the wall
/// must use g less the tank's acceleration: with g alone the floor loses ρ a Δz W over
/// the distance Δz from the fluid to its faces (a development edit that left the
/// acceleration out failed this test at −4.8%). The two runs are the same computation in
/// two frames, so they part only by round-off, which the flow amplifies over time: with
/// the fixed step of 1e-3 s (the body moves at most 0.4 l₀ a step) and the mean over
/// 0.1–0.4 s they must agree within 1% (the test prints the difference). Against
/// ρ (g + a) H W both are within 3%, the bound `tests/hydrostatic.rs` puts on the
/// field's hydrostatic error (measured +0.32%; they stood some 5% above it while the
/// obstacle force read each face at its wall particle, l₀/2 below the floor's face).
/// Particle shifting is the next test's.
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn an_accelerating_tank_loads_its_floor_as_a_tank_at_rest_under_g_plus_a() {
    let (w, h, rho, g) = (0.2, 0.1, 1000.0, 9.81);
    let a = g;
    let moving = elevator_floor_load(true, None, 0.4).unwrap();
    let resting = elevator_floor_load(false, None, 0.4).unwrap();
    let exact = rho * (g + a) * h * w;
    println!(
        "floor force {moving:.1} N/m rising at a, {resting:.1} N/m at rest under g + a \
         ({:+.2}%); ρ (g + a) H W = {exact:.1} N/m ({:+.2}%)",
        100.0 * (moving / resting - 1.0),
        100.0 * (resting / exact - 1.0)
    );
    assert_relative_eq!(moving, resting, max_relative = 0.01);
    assert_relative_eq!(resting, exact, max_relative = 0.03);
}

/// Particle shifting in the elevator of the test above. With the shift scaled by the
/// particle's speed relative to its neighbours (`ShiftingSpeed::Relative`), the water
/// carried up by the tank is shifted as the water of the tank at rest under g + a, so
/// the two floor loads agree within the 1% of the unshifted test, over 0.1–0.4 s. The
/// shift scaled by the absolute speed (`ShiftingSpeed::Absolute`, the default) grows
/// with the tank's speed, a t; the test prints what it gives too.
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn relative_speed_shifting_is_the_same_in_an_accelerating_tank() {
    let relative = Some(Shifting {
        speed: ShiftingSpeed::Relative,
        ..Shifting::default()
    });
    let moving = elevator_floor_load(true, relative, 0.4).unwrap();
    let resting = elevator_floor_load(false, relative, 0.4).unwrap();
    let absolute = Some(Shifting::default());
    let report = |r: Result<f64, String>| match r {
        Ok(f) => format!("{f:.1} N/m ({:+.2}%)", 100.0 * (f / resting - 1.0)),
        Err(e) => format!("failed at {e}"),
    };
    println!(
        "relative-speed shifting: floor force {moving:.1} N/m rising at a, {resting:.1} N/m \
         at rest under g + a ({:+.2}%); absolute-speed shifting, rising: {}",
        100.0 * (moving / resting - 1.0),
        report(elevator_floor_load(true, absolute, 0.4))
    );
    assert_relative_eq!(moving, resting, max_relative = 0.01);
}

/// A run resumed at T, while a paddle accelerates into the water, joins the straight run
/// bit for bit at 2T, the paddle's pressure force included (its face pressure reads the
/// paddle's acceleration over the step, (v(tⁿ⁺¹) − v(tⁿ))/Δt, from the placement at the
/// resumed time).
#[test]
fn a_resumed_run_keeps_an_accelerating_paddle_bit_for_bit() {
    let build = || {
        let b = Simulation::<DVec2>::builder()
            .parameters(Parameters {
                l0: L0,
                ..Parameters::default()
            })
            .fluid(BoxShape::new(DVec2::new(0.08, 0.0), DVec2::new(0.6, 0.2)))
            .boundary(Tank::new(DVec2::ZERO, DVec2::new(0.8, 0.4), 4.0 * L0))
            .domain(Aabb::new(DVec2::new(-0.2, -0.2), DVec2::new(1.0, 0.8)));
        let a = 2.0;
        b.moving_obstacle(
            "paddle",
            BoxShape::new(DVec2::new(0.0, 0.0), DVec2::new(0.08, 0.3)),
            move |t: f64| {
                Kinematics::translation(DVec2::new(0.5 * a * t * t, 0.0), DVec2::new(a * t, 0.0))
            },
        )
    };
    let (straight, mut resumed) = restart::straight_and_resumed(build, "paddle", 0.05);
    resumed.run_until(0.1).unwrap();
    assert_eq!(resumed.steps(), straight.steps());
    assert_eq!(resumed.pressures(), straight.pressures());
    assert_eq!(resumed.positions(), straight.positions());
    let force = |s: &Simulation<DVec2>| s.obstacle("paddle").unwrap().force();
    assert!(
        force(&straight).x < 0.0,
        "the water pushes back on the paddle"
    );
    assert_eq!(force(&resumed), force(&straight));
}

/// A motion whose position jumps while its velocity says the body stands still (a drive
/// record with a step in it) moves its particles farther in one step than the Courant
/// limit sees: the step that would carry the plate 0.3 m up fails with `BodyTooFast`
/// naming the distance, and leaves the state as it was.
#[test]
fn a_motion_that_jumps_is_a_typed_error() {
    let jump = |t: f64| {
        let up = if t > 0.01 { 0.3 } else { 0.0 };
        Kinematics::translation(DVec2::new(0.0, up), DVec2::ZERO)
    };
    let mut sim = tank(|b, plate| b.moving_obstacle("plate", plate, jump))
        .build()
        .unwrap();
    let err = sim.run_until(0.05).unwrap_err();
    match &err {
        StepError::BodyTooFast {
            body,
            time,
            distance,
            speed,
            dt,
            ..
        } => {
            assert_eq!(body, "plate");
            assert!(*time <= 0.01 && *time + dt > 0.01, "{err}");
            assert_relative_eq!(*distance, 0.3, max_relative = 1e-9);
            assert_relative_eq!(*speed, distance / dt, max_relative = 1e-12);
        }
        other => panic!("expected BodyTooFast, got {other}"),
    }
    let before = sim.positions().to_vec();
    assert!(matches!(sim.step(), Err(StepError::BodyTooFast { .. })));
    assert_eq!(sim.positions(), &before[..]);
}

/// A motion that gives a value that is not finite, or a rotation that is not one (here a
/// plate turned by a matrix scaled by 1.1 from t = 0.01 s, as an unnormalised
/// quaternion gives), fails with `InvalidMotion` naming the body and what is wrong,
/// and leaves the state as it was; from t = 0 the scaled one is refused at `build()`.
/// The scaled rotation was accepted before and grew the plate by 10%.
#[test]
fn a_motion_that_is_not_finite_or_not_rigid_is_a_typed_error() {
    use mps::BuildError;
    let scaled = |from: f64| {
        move |t: f64| {
            let s = if t >= from { 1.1 } else { 1.0 };
            let mut k = Kinematics::translation(DVec2::ZERO, DVec2::ZERO);
            for (i, row) in k.rotation.iter_mut().enumerate().take(2) {
                row[i] = s;
            }
            k
        }
    };
    let nan = |t: f64| {
        let y = if t > 0.01 { f64::NAN } else { 0.0 };
        Kinematics::translation(DVec2::new(0.0, y), DVec2::ZERO)
    };
    for (name, mut sim, says) in [
        (
            "scaled",
            tank(|b, plate| b.moving_obstacle("plate", plate, scaled(0.01)))
                .build()
                .unwrap(),
            "not orthonormal",
        ),
        (
            "nan",
            tank(|b, plate| b.moving_obstacle("plate", plate, nan))
                .build()
                .unwrap(),
            "not finite",
        ),
    ] {
        let err = sim.run_until(0.05).unwrap_err();
        match &err {
            StepError::InvalidMotion {
                body, time, reason, ..
            } => {
                assert_eq!(body, "plate", "{name}");
                assert!(*time > 0.01 && *time < 0.013, "{name}: {err}");
                assert!(reason.contains(says), "{name}: {err}");
            }
            other => panic!("{name}: expected InvalidMotion, got {other}"),
        }
        let before = sim.positions().to_vec();
        assert!(matches!(sim.step(), Err(StepError::InvalidMotion { .. })));
        assert_eq!(sim.positions(), &before[..], "{name}");
    }
    let r = tank(|b, plate| b.moving_obstacle("plate", plate, scaled(0.0))).build();
    match r {
        Err(e @ BuildError::InvalidShape { .. }) => {
            assert!(e.to_string().contains("rigid"), "{e}")
        }
        other => panic!("expected InvalidShape, got {:?}", other.err()),
    }
}

/// A checkpoint made with one motion, resumed into the scene with another, is refused as
/// a change (the body's particles are not where the new motion puts them at the
/// checkpoint's time) and accepted by `resume_from_changed`; the same motion resumes.
#[test]
fn resuming_with_another_motion_is_refused_unless_accepted() {
    use mps::BuildError;
    use mps::measure::checkpoint::CheckpointError;
    let rising = |v: f64| {
        move |b: SimulationBuilder<DVec2>, plate| {
            b.moving_obstacle("plate", plate, move |t: f64| {
                Kinematics::translation(DVec2::new(0.0, v * t), DVec2::new(0.0, v))
            })
        }
    };
    let path = std::env::temp_dir().join(format!("mps-motion-{}.ckpt", std::process::id()));
    let mut sim = tank(rising(0.1)).build().unwrap();
    sim.run_until(0.01).unwrap();
    sim.save_checkpoint(&path).unwrap();
    assert!(tank(rising(0.1)).resume_from(&path).build().is_ok());
    match tank(rising(0.2)).resume_from(&path).build() {
        Err(BuildError::Checkpoint(CheckpointError::Changed { item, .. })) => {
            assert_eq!(item, "the motion of body `plate`")
        }
        other => panic!("expected a changed checkpoint, got {:?}", other.err()),
    }
    assert!(tank(rising(0.2)).resume_from_changed(&path).build().is_ok());
    let _ = std::fs::remove_file(&path);
}
