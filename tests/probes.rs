//! Probes against still water, where every reading has a known value: a tank 0.3 m wide
//! filled to H = 0.2 m at l₀ = 0.01 m.

use approx::assert_abs_diff_eq;
use glam::DVec2;
use mps::scene::geometry::{BoxShape, Tank};
use mps::{Parameters, Probe, Simulation};

/// Readings averaged over 0.2–0.5 s (the pressure field of standard MPS jitters from step
/// to step): the water level at x = 0.1 m is H within l₀/2 (the probe resolves one
/// particle); the pressure at 0.05 m above the floor is ρ g (H − 0.05) within 5%; the
/// surge front is the tank's width within l₀/2; the mean velocity in a 0.03 m circle is
/// below 0.1 m/s.
#[test]
fn probes_read_still_water() {
    let (w, h, l0) = (0.3, 0.2, 0.01);
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(w, 0.4), 4.0 * l0))
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(w, h)))
        .probe(Probe::water_level("level", DVec2::new(0.1, 0.0)))
        .probe(Probe::pressure("p", DVec2::new(0.15, 0.05)))
        .probe(Probe::surge_front("front", 0, 1.0))
        .probe(Probe::velocity("u", DVec2::new(0.15, 0.1), 0.03))
        .build()
        .unwrap();
    let columns: Vec<String> = sim.probes().iter().flat_map(|p| p.columns()).collect();
    assert_eq!(
        columns,
        [
            "level_level [m]",
            "p_p [Pa]",
            "front_front [m]",
            "u_ux [m/s]",
            "u_uy [m/s]"
        ]
    );
    let mut sums = [0.0; 5];
    let mut n = 0;
    while sim.time() < 0.5 {
        sim.step().unwrap();
        if sim.time() >= 0.2 {
            for (s, v) in sums.iter_mut().zip(sim.probe_values()) {
                *s += v;
            }
            n += 1;
        }
    }
    let mean: Vec<f64> = sums.iter().map(|s| s / n as f64).collect();
    println!("probes in still water: {mean:?}");
    assert_abs_diff_eq!(mean[0], h, epsilon = 0.5 * l0);
    let p = 1000.0 * 9.81 * (h - 0.05);
    assert_abs_diff_eq!(mean[1], p, epsilon = 0.05 * p);
    assert_abs_diff_eq!(mean[2], w, epsilon = 0.5 * l0);
    assert!(mean[3].hypot(mean[4]) < 0.1);
}

/// The surge front along any direction: along +x it is the x-probe's reading, along −x
/// the water's left edge (negated), along the diagonal the largest (x + y)/√2, each plus
/// l₀/2; below the floor, where no particle is, it reads −∞; a zero direction or an
/// axis beyond the dimension is refused at `build()`.
#[test]
fn surge_front_runs_along_any_direction() {
    let l0 = 0.02;
    let scene = || {
        Simulation::<DVec2>::builder()
            .parameters(Parameters {
                l0,
                ..Parameters::default()
            })
            .boundary(Tank::new(DVec2::ZERO, DVec2::new(0.6, 0.4), 3.0 * l0))
            .fluid(BoxShape::new(DVec2::new(0.2, 0.0), DVec2::new(0.4, 0.2)))
    };
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let mut sim = scene()
        .probe(Probe::surge_front("x", 0, 1.0))
        .probe(Probe::surge_front_along("east", DVec2::X, 1.0))
        .probe(Probe::surge_front_along("west", DVec2::new(-2.0, 0.0), 1.0))
        .probe(Probe::surge_front_along(
            "diagonal",
            DVec2::new(1.0, 1.0),
            1.0,
        ))
        .probe(Probe::surge_front("dry", 0, -0.1))
        .build()
        .expect("valid");
    sim.run_until(0.05).expect("runs");
    let fluid = &sim.positions()[..sim.fluid_count()];
    let max = |f: &dyn Fn(DVec2) -> f64| fluid.iter().map(|&p| f(p)).fold(f64::MIN, f64::max);
    let v = sim.probe_values();
    assert_eq!(v[0], v[1]);
    assert_abs_diff_eq!(v[0], max(&|p| p.x) + 0.5 * l0, epsilon = 1e-12);
    assert_abs_diff_eq!(v[2], max(&|p| -p.x) + 0.5 * l0, epsilon = 1e-12);
    assert_abs_diff_eq!(v[3], max(&|p| s * (p.x + p.y)) + 0.5 * l0, epsilon = 1e-12);
    assert_eq!(v[4], f64::NEG_INFINITY);
    for bad in [
        Probe::surge_front("z", 2, 1.0),
        Probe::surge_front_along("still", DVec2::ZERO, 1.0),
        Probe::velocity("u", DVec2::new(0.3, 0.1), 0.0),
    ] {
        let r = scene().probe(bad).build();
        assert!(
            matches!(r, Err(mps::BuildError::InvalidProbe { .. })),
            "{r:?}"
        );
    }
}

/// Wall pressure sensors (1 cm across) on the left wall of a still tank, at 2, 5, 10 and
/// 15 cm above the floor, facing +x, averaged over 0.5–2 s (the face extrapolation adds
/// ρ g Δz from each fluid particle to the sensor's point, so the reading is the pressure
/// at the wall itself): each reads the hydrostatic ρ g (H − z) within 2% of the full
/// scale ρ g H (39 Pa), and the readings' least-squares slope in z is −ρ g within 2%.
/// The full scale, as transducers are specified, because a 1 cm sensor reads the few
/// particles beside it: with only the order of the solver's sums changed, the top
/// sensor's mean moved by 6 Pa, 1.3% of its 490 Pa (measured +0.3–0.9% at the four
/// sensors, then +0.3–2.2%: a level about 1 mm high). The run uses particle shifting,
/// whose even packing carries the hydrostatic pressure to within 1% at the floor; a
/// second run of standard MPS is printed, not asserted: it reads
/// about 3% high at every sensor, the excess its disordered packing asks of the pressure
/// (docs/validation.md). A point-velocity (LDV)
/// probe in the middle of the water reads |uₓ| + |u_z| below 0.05 m/s on average.
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn wall_pressure_sensors_read_hydrostatic_pressure() {
    let (w, h, l0, rho, g) = (0.3, 0.2, 0.01, 1000.0, 9.81);
    let heights = [0.02, 0.05, 0.1, 0.15];
    // With shifting (asserted), then standard MPS (printed only: its excess is the
    // scheme's, not the sensor's).
    for shifting in [Some(mps::Shifting::default()), None] {
        let mut builder = Simulation::<DVec2>::builder()
            .parameters(Parameters {
                l0,
                shifting,
                ..Parameters::default()
            })
            .boundary(Tank::new(DVec2::ZERO, DVec2::new(w, 0.4), 4.0 * l0))
            .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(w, h)));
        for (k, z) in heights.iter().enumerate() {
            builder = builder.probe(Probe::wall_pressure(
                format!("s{k}"),
                DVec2::new(0.0, *z),
                DVec2::X,
                0.01,
            ));
        }
        let mut sim = builder
            .probe(Probe::point_velocity("ldv", DVec2::new(0.15, 0.1)))
            .build()
            .unwrap();
        let means = mean_abs_readings(&mut sim, 0.5, 2.0);
        for (k, z) in heights.iter().enumerate() {
            let read = means[k];
            let exact = rho * g * (h - z);
            println!(
                "shifting {}: sensor at z = {z}: {read:.1} Pa, ρ g (H − z) = {exact:.1} Pa ({:+.2}%)",
                shifting.is_some(),
                100.0 * (read / exact - 1.0)
            );
        }
        if shifting.is_none() {
            continue;
        }
        for (k, z) in heights.iter().enumerate() {
            let exact = rho * g * (h - z);
            assert_abs_diff_eq!(means[k], exact, epsilon = 0.02 * rho * g * h);
        }
        let n = heights.len() as f64;
        let (zm, pm) = (
            heights.iter().sum::<f64>() / n,
            means[..heights.len()].iter().sum::<f64>() / n,
        );
        let (sxp, sxx) = heights
            .iter()
            .zip(&means)
            .fold((0.0, 0.0), |(a, b), (z, p)| {
                (a + (z - zm) * (p - pm), b + (z - zm).powi(2))
            });
        let slope = sxp / sxx;
        println!(
            "slope of the readings: {slope:.1} Pa/m (−ρ g = {:.1})",
            -rho * g
        );
        assert_abs_diff_eq!(slope, -rho * g, epsilon = 0.02 * rho * g);
        let u = means[4] + means[5];
        println!("LDV: mean |ux| + |uy| = {u:.4} m/s");
        assert!(u < 0.05);
    }
}

/// Surface patches of a block standing on the floor of a still tank (2D, 0.1 × 0.1 m in
/// water 0.2 m deep, with particle shifting): the left face's patch carries the
/// hydrostatic load ρ g (H − h/2) h = 147.2 N/m along +x within 2% (measured 0.14%; averaged over
/// 0.5–1.5 s), the right face's the same along −x; two patches that split the block in
/// halves add up to the net force exactly (each face counted once). A patch of an unknown
/// obstacle, a repeated patch name, and a region with no face are build errors.
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn patch_forces_split_the_obstacle_force() {
    use mps::BuildError;
    use mps::scene::geometry::Aabb;
    let (w, h, l0, rho, g) = (0.4, 0.2, 0.01, 1000.0, 9.81);
    let block = BoxShape::new(DVec2::new(0.15, 0.0), DVec2::new(0.25, 0.1));
    let builder = || {
        Simulation::<DVec2>::builder()
            .parameters(Parameters {
                l0,
                shifting: Some(mps::Shifting::default()),
                ..Parameters::default()
            })
            .boundary(Tank::new(DVec2::ZERO, DVec2::new(w, 0.4), 4.0 * l0))
            .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(w, h)))
            .obstacle("block", block)
            .fluid_overlap(mps::FluidOverlap::Remove)
    };
    let region = |x0: f64, x1: f64| Aabb::new(DVec2::new(x0, -0.1), DVec2::new(x1, 0.2));
    let mut sim = builder()
        .patch("block", "left", region(0.14, 0.16))
        .patch("block", "right", region(0.24, 0.26))
        .patch("block", "west half", region(0.0, 0.2))
        .patch("block", "east half", region(0.2, 0.4))
        .build()
        .unwrap();
    let (mut left, mut right, mut n) = (0.0, 0.0, 0);
    while sim.time() < 1.5 {
        sim.step().unwrap();
        let o = sim.obstacle("block").unwrap();
        let halves = o.patch_force("west half").unwrap() + o.patch_force("east half").unwrap();
        assert_abs_diff_eq!(
            halves.x,
            o.force().x,
            epsilon = 1e-9 * o.force().length().max(1.0)
        );
        assert_abs_diff_eq!(
            halves.y,
            o.force().y,
            epsilon = 1e-9 * o.force().length().max(1.0)
        );
        if sim.time() >= 0.5 {
            left += o.patch_force("left").unwrap().x;
            right += o.patch_force("right").unwrap().x;
            n += 1;
        }
    }
    let exact = rho * g * (h - 0.05) * 0.1;
    let (left, right) = (left / n as f64, right / n as f64);
    println!(
        "left face {left:.1} N/m, right face {right:.1} N/m, ρ g (H − h/2) h = {exact:.1} N/m"
    );
    assert_abs_diff_eq!(left, exact, epsilon = 0.02 * exact);
    assert_abs_diff_eq!(right, -exact, epsilon = 0.02 * exact);
    assert_eq!(
        sim.obstacle("block")
            .unwrap()
            .patch_names()
            .collect::<Vec<_>>(),
        ["left", "right", "west half", "east half"]
    );
    for (b, what) in [
        (
            builder().patch("column", "p", region(0.0, 1.0)),
            "no obstacle of that name",
        ),
        (
            builder()
                .patch("block", "p", region(0.0, 1.0))
                .patch("block", "p", region(0.0, 1.0)),
            "already has a patch of that name",
        ),
        (
            builder().patch("block", "p", region(0.3, 0.4)),
            "none of the obstacle's wetted faces",
        ),
        (
            builder().patch("block", "p", region(f64::NAN, 0.4)),
            "corners are not finite",
        ),
    ] {
        match b.build() {
            Err(BuildError::InvalidPatch { reason, .. }) => {
                assert!(reason.contains(what), "expected {what}, got {reason}")
            }
            other => panic!("{what}: expected InvalidPatch, got {:?}", other.err()),
        }
    }
}

/// The 3D sensor path (a disc of 24 sample points): sensors 2 cm across on the x = 0 wall
/// of a still 3D tank (0.15 × 0.1 m, water H = 0.15 m deep, l₀ = 0.01 m, particle
/// shifting), at 3 and 7.5 cm above the floor and facing +x, read the pressure of the
/// water next to them: the mean over 0.5–2 s is within 1% of ρ g (H − z) of the pressure
/// probe (radius 2.1 l₀) at the same height in the middle of the tank, the bound the 2D
/// sensors meet against the exact value (0.3–0.9%; measured here 0.2% and 0.7%). In still water the pressure does not
/// vary along x, and the sensor's face extrapolation adds ρ g Δz from each fluid particle
/// to its point, so what is left is the field's own scatter. Against hydrostatics the
/// field of this small shifted 3D tank itself reads 1.6–3.2% low (printed; both sensor
/// and probe), which is the scheme's deficit, not the sensor's.
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn wall_pressure_sensors_read_the_pressure_next_to_them_in_3d() {
    use glam::DVec3;
    let (h, l0, rho, g) = (0.15, 0.01, 1000.0, 9.81);
    let heights = [0.03, 0.075];
    let mut builder = Simulation::<DVec3>::builder()
        .parameters(Parameters {
            l0,
            shifting: Some(mps::Shifting::default()),
            ..Parameters::default()
        })
        .boundary(Tank::new(DVec3::ZERO, DVec3::new(0.15, 0.1, 0.3), 4.0 * l0))
        .fluid(BoxShape::new(DVec3::ZERO, DVec3::new(0.15, 0.1, h)));
    for (k, z) in heights.iter().enumerate() {
        builder = builder
            .probe(Probe::wall_pressure(
                format!("sensor{k}"),
                DVec3::new(0.0, 0.05, *z),
                DVec3::X,
                0.02,
            ))
            .probe(Probe::pressure_within(
                format!("centre{k}"),
                DVec3::new(0.075, 0.05, *z),
                2.1 * l0,
            ));
    }
    let mut sim = builder.build().unwrap();
    let means = mean_abs_readings(&mut sim, 0.5, 2.0);
    for (k, z) in heights.iter().enumerate() {
        let (sensor, centre) = (means[2 * k], means[2 * k + 1]);
        let exact = rho * g * (h - z);
        println!(
            "3D, z = {z}: sensor {sensor:.1} Pa ({:+.2}% of ρ g (H − z)), centre probe {centre:.1} Pa ({:+.2}%)",
            100.0 * (sensor / exact - 1.0),
            100.0 * (centre / exact - 1.0)
        );
        assert_abs_diff_eq!(sensor, centre, epsilon = 0.01 * exact);
    }
}

/// Steps `sim` to `until` and returns the mean of each probe value's magnitude over the
/// steps that end at or after `from`.
fn mean_abs_readings<V: mps::Vector>(sim: &mut Simulation<V>, from: f64, until: f64) -> Vec<f64> {
    let mut sums = vec![0.0; sim.probe_values().len()];
    let mut n = 0;
    while sim.time() < until {
        sim.step().unwrap();
        if sim.time() >= from {
            for (s, v) in sums.iter_mut().zip(sim.probe_values()) {
                *s += v.abs();
            }
            n += 1;
        }
    }
    sums.iter().map(|s| s / n as f64).collect()
}

/// A wall sensor must sit on a solid's surface and face the fluid: `build()` refuses one
/// whose normal points into the wall (it read 0 in water 0.2 m deep), one in mid-water
/// and one buried in the wall (more than l₀ from every surface), and takes the same
/// sensor facing the water.
#[test]
fn a_wall_sensor_off_the_wall_or_facing_into_it_is_refused() {
    let l0 = 0.02;
    let scene = |sensor: Probe<DVec2>| {
        Simulation::<DVec2>::builder()
            .parameters(Parameters {
                l0,
                ..Parameters::default()
            })
            .boundary(Tank::new(DVec2::ZERO, DVec2::new(0.6, 0.4), 3.0 * l0))
            .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(0.2, 0.2)))
            .probe(sensor)
            .build()
    };
    let on_wall = DVec2::new(0.0, 0.05);
    assert!(scene(Probe::wall_pressure("s", on_wall, DVec2::X, 0.02)).is_ok());
    for (sensor, says) in [
        (
            Probe::wall_pressure("s", on_wall, -DVec2::X, 0.02),
            "into the solid",
        ),
        (
            Probe::wall_pressure("s", DVec2::new(0.1, 0.05), DVec2::X, 0.02),
            "not on a solid's surface",
        ),
        (
            Probe::wall_pressure("s", DVec2::new(-0.03, 0.05), DVec2::X, 0.02),
            "not on a solid's surface",
        ),
    ] {
        match scene(sensor) {
            Err(mps::BuildError::InvalidProbe { reason, .. }) => {
                assert!(reason.contains(says), "{reason}")
            }
            other => panic!("expected InvalidProbe, got {:?}", other.err()),
        }
    }
}

/// A tank that moves at a steady 0.5 m/s with its water (given the same velocity) is the
/// still tank seen from a moving frame. Probes carried by the moving tank read what the
/// same probes fixed in the still tank read, step for step with the same Δt: the water
/// level to 1e-9 m, the pressure and the floor's wall pressure to 1e-6 of ρ g H, the
/// fluid's velocity relative to the tank to 1e-6 m/s (the two runs differ by the
/// round-off of positions that are offset by up to 0.05 m, nothing else).
#[test]
fn probes_carried_by_a_moving_tank_read_what_fixed_probes_read_in_a_still_one() {
    let (w, h, l0) = (0.3, 0.2, 0.01);
    let v = DVec2::new(0.5, 0.0);
    let probes = [
        Probe::water_level("level", DVec2::new(0.1, 0.0)),
        Probe::pressure("p", DVec2::new(0.15, 0.05)),
        Probe::wall_pressure("floor", DVec2::new(0.15, 0.0), DVec2::Y, 0.02),
        Probe::velocity("u", DVec2::new(0.15, 0.1), 0.03),
        Probe::point_velocity("ldv", DVec2::new(0.05, 0.15)),
    ];
    let scene = |moving: bool| {
        let tank = Tank::new(DVec2::ZERO, DVec2::new(w, 0.4), 4.0 * l0);
        let water = BoxShape::new(DVec2::ZERO, DVec2::new(w, h));
        let mut b = Simulation::<DVec2>::builder()
            .parameters(Parameters {
                l0,
                time_step: mps::TimeStep::Fixed(1e-3),
                ..Parameters::default()
            })
            .domain(mps::scene::geometry::Aabb::new(
                DVec2::new(-0.1, -0.1),
                DVec2::new(0.5, 0.5),
            ));
        b = if moving {
            b.moving_obstacle("tank", tank, move |t: f64| {
                mps::dynamics::Kinematics::translation(v * t, v)
            })
            .fluid_moving(water, v)
        } else {
            b.obstacle("tank", tank).fluid(water)
        };
        for p in &probes {
            b = b.probe(if moving {
                p.clone().carried_by("tank")
            } else {
                p.clone()
            });
        }
        b.build().unwrap()
    };
    let (mut still, mut moving) = (scene(false), scene(true));
    let full_scale = 1000.0 * 9.81 * h;
    for _ in 0..100 {
        still.step().unwrap();
        moving.step().unwrap();
        let (a, b) = (still.probe_values(), moving.probe_values());
        assert_abs_diff_eq!(a[0], b[0], epsilon = 1e-9);
        for k in 1..3 {
            assert_abs_diff_eq!(a[k], b[k], epsilon = 1e-6 * full_scale);
        }
        for k in 3..7 {
            assert_abs_diff_eq!(a[k], b[k], epsilon = 1e-6);
        }
    }
    // The moving tank did move, and its probes' readings are not trivially zero.
    assert_abs_diff_eq!(
        moving.body("tank").unwrap().displacement.x,
        0.05,
        epsilon = 1e-9
    );
    let readings = moving.probe_values();
    assert_abs_diff_eq!(readings[0], h, epsilon = 0.5 * l0);
    assert!(readings[1] > 0.5 * full_scale && readings[2] > 0.5 * full_scale);
}

/// A probe carried by a fixed solid, or by a name no moving obstacle has, is refused at
/// `build()` with the probe's and the carrier's names; a carried surge front, which has
/// no point, is an invalid probe.
#[test]
fn a_probe_carried_by_no_moving_obstacle_is_refused() {
    let l0 = 0.01;
    let base = || {
        Simulation::<DVec2>::builder()
            .parameters(Parameters {
                l0,
                ..Parameters::default()
            })
            .boundary(Tank::new(DVec2::ZERO, DVec2::new(0.3, 0.4), 4.0 * l0))
            .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(0.3, 0.2)))
            .obstacle(
                "post",
                BoxShape::new(DVec2::new(0.1, 0.0), DVec2::new(0.12, 0.3)),
            )
    };
    for carrier in ["post", "boundary 1", "nothing"] {
        let err = base()
            .probe(Probe::water_level("gauge", DVec2::new(0.05, 0.0)).carried_by(carrier))
            .build()
            .unwrap_err();
        match &err {
            mps::BuildError::UnknownCarrier { probe, carrier: c } => {
                assert_eq!((probe.as_str(), c.as_str()), ("gauge", carrier));
                assert!(err.to_string().contains(carrier), "{err}");
            }
            other => panic!("expected UnknownCarrier, got {other}"),
        }
    }
    let err = base()
        .probe(Probe::surge_front("front", 0, 1.0).carried_by("post"))
        .build()
        .unwrap_err();
    assert!(matches!(err, mps::BuildError::InvalidProbe { .. }), "{err}");
}
