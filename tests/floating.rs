//! Floating bodies through the public API: a box lighter than water floats at its
//! Archimedes draft and its heave dies down; a heavier one sinks and rests on the floor
//! without entering it; a checkpoint carries a floating body's state; a body's contacts
//! load the obstacle it rests on with its weight.

use mps::cases::{BuoyancyTank, floating_box};
use mps::glam::{DVec2, DVec3};
use mps::space::Vector;
use mps::{Collision, CollisionStage, Parameters, Probe, SimulationBuilder};

#[path = "../examples/common/buoyancy.rs"]
mod buoyancy;
#[path = "common/restart.rs"]
mod restart;
use buoyancy::{mean, record, represented};
use mps::scene::geometry::{BoxShape, Conforming, Rotated, Shape};

/// The box's horizontal side (m).
const SIDE: f64 = 0.2;
/// The box's height (m); Archimedes puts the 500 kg/m³ box's draft at half of it.
const HEIGHT: f64 = 0.1;

/// The floating box of [`floating_box`], 0.2 m wide (and long) and 0.1 m tall: at
/// 500 kg/m³ its metacentric height is GM = 0.042 m, so it floats upright (a cube at that
/// density has GM < 0 and capsizes).
fn scene<V: Vector>(l0: f64, width: f64, depth: f64, rho: f64) -> SimulationBuilder<V> {
    floating_box(BuoyancyTank {
        l0,
        width,
        depth,
        side: SIDE,
        height: HEIGHT,
        density: rho,
    })
}

/// A box of half-extents `half` about `center`, turned by `turn` (radians) about its
/// centre, its particles in layers along its turned faces.
fn turned_box(center: DVec2, half: DVec2, turn: f64) -> impl Shape<DVec2> {
    Conforming(Rotated::planar(
        BoxShape::new(center - half, center + half),
        center,
        turn,
    ))
}

/// A 2D box 0.2 m wide and 0.1 m tall, density 500 kg/m³, in water 0.3 m deep,
/// l₀ = 0.01 m: Archimedes puts its draft at h ρ_b/ρ = 0.05 m (its faces lie between
/// lattice planes, so the particles represent the box itself). Its mean draft over 1–3 s
/// below the water's surface (each column's highest particle plus l₀/2) is within 3% of
/// that. Below the pressure field's own level far from the box (the deep water's
/// piezometric head) it is within l₀/2: the force reads the field at the box's faces, so
/// the box floats where the field holds it (it floated 0.63 l₀ deep while the force read
/// the field at the wall particles, l₀/2 inside the faces). Below the volume gauge's level
/// it is within l₀: the top layers of a 2D column spread apart, so that gauge stands
/// about half a spacing below the particles' surface (docs/validation.md, Buoyancy). The
/// box starts with its centre at the still-water level, which the removed water raises;
/// the heave that the release starts dies down: the RMS of the last second is below that
/// of 0.5–1.5 s; and it floats upright (GM > 0: it never turns by 10°, where a box that
/// capsizes turns to 45°, the test below).
#[test]
#[cfg_attr(debug_assertions, ignore = "a 3 s run: release tier")]
fn a_light_box_floats_at_its_archimedes_draft_in_2d() {
    let (l0, width, depth) = (0.01, 0.6, 0.3);
    let bottom_centre = DVec2::new(0.5 * width, depth - 0.5 * HEIGHT);
    let sim = scene::<DVec2>(l0, width, depth, 500.0)
        .probe(
            Probe::wall_pressure("bottom", bottom_centre, DVec2::NEG_Y, 0.5 * SIDE)
                .carried_by("box"),
        )
        .build()
        .unwrap();
    let (bottom, height) = represented(&sim, "box");
    approx::assert_abs_diff_eq!(bottom, depth - 0.5 * HEIGHT, epsilon = 1e-9);
    approx::assert_abs_diff_eq!(height, HEIGHT, epsilon = 1e-9);
    let r = record(sim, bottom, width, 0.1, 1.0, 3.0).unwrap();
    let (draft, head_draft) = (mean(&r.drafts), mean(&r.head_drafts));
    println!(
        "2D draft below the water {draft:.4} m, below the pressure's level {head_draft:.4} m, below the particles' surface {:.4} m; the water's packing {:.4} (particles × l₀² per area)",
        mean(&r.surface_drafts),
        mean(&r.packing)
    );
    approx::assert_relative_eq!(mean(&r.surface_drafts), 0.05, max_relative = 0.03);
    assert!((head_draft - 0.05).abs() < 0.5 * l0);
    // The sensor carried on the middle half of its bottom holds the box up: at rest the
    // pressure under a box with vertical sides is its weight over its width,
    // ρ_b g H = 490.5 Pa (a heave that has died down adds nothing on the mean).
    let bottom = mean(&r.bottom_pressures);
    println!(
        "bottom sensor {bottom:.1} Pa, the weight over the width {:.1} Pa",
        500.0 * 9.81 * HEIGHT
    );
    approx::assert_relative_eq!(bottom, 500.0 * 9.81 * HEIGHT, max_relative = 0.05);
    assert!((draft - 0.05).abs() < l0);
    assert!(
        r.late_rms < r.early_rms,
        "heave RMS {} then {}",
        r.early_rms,
        r.late_rms
    );
    // In 2D the heel is the whole turn.
    assert!(r.max_heel < 10.0, "the box heeled by {}°", r.max_heel);
}

/// A square 0.1 m on a side at density 2000 kg/m³ sinks and rests on the floor: its
/// bottom never goes below the floor (y = 0), and it ends within l₀ of it. The run has
/// the collision correction (δ = 0.5 l₀, e = 0.2), as the `floating_box` example's
/// sinking box does: the cavity in its wake is flagged free surface and its particles
/// fall freely into each other (without it, a development variant of this release's
/// obstacle force ran away here at t = 0.34 s).
#[test]
#[cfg_attr(debug_assertions, ignore = "a 2 s run: release tier")]
fn a_heavy_box_sinks_and_rests_on_the_floor() {
    let (l0, width, depth, side) = (0.01, 0.6, 0.3, 0.1);
    let builder = floating_box::<DVec2>(BuoyancyTank {
        l0,
        width,
        depth,
        side,
        height: side,
        density: 2000.0,
    });
    let params = Parameters {
        collision: Some(Collision::at(CollisionStage::Corrected)),
        ..*builder.parameters_ref()
    };
    let mut sim = builder.parameters(params).build().unwrap();
    let bottom = depth - 0.5 * side;
    let mut lowest = f64::INFINITY;
    while sim.time() < 2.0 {
        sim.step().unwrap();
        lowest = lowest.min(bottom + sim.body("box").unwrap().displacement.y);
    }
    let end = bottom + sim.body("box").unwrap().displacement.y;
    assert!(
        lowest >= 0.0,
        "the box entered the floor: bottom at {lowest} m"
    );
    assert!(
        end < l0,
        "the box did not reach the floor: bottom at {end} m"
    );
    assert!(sim.body("box").unwrap().velocity.y.abs() < 0.05);
}

/// The 3D box 0.2 × 0.2 × 0.1 m, density 500 kg/m³, in water 0.15 m deep at the coarse
/// l₀ = 0.02 m (five particles tall; its faces lie between lattice planes, so the
/// particles represent the box itself): it floats upright (its vertical axis never leans
/// by 10° from the vertical; a turn about the vertical, which nothing restores, does not
/// count, and the test prints the whole turn beside the heel), its
/// mean draft over 0.6–1.2 s below the pressure field's level far from the box is within
/// l₀/2 of Archimedes' 0.05 m (the force reads the field at the box's faces), and below
/// the water's level (the volume gauge) within one spacing: at five particles tall MPS
/// holds P = 0 on the free-surface particles, which stand up to l₀/2 below the surface
/// they represent. (The 3% of the 2D test would need a finer run than a test can afford:
/// docs/validation.md, Buoyancy.)
#[test]
#[cfg_attr(debug_assertions, ignore = "a 1.2 s 3D run: release tier")]
fn a_light_box_floats_within_a_spacing_of_its_archimedes_draft_in_3d() {
    let (l0, width, depth) = (0.02, 0.4, 0.15);
    let sim = scene::<DVec3>(l0, width, depth, 500.0).build().unwrap();
    let (bottom, height) = represented(&sim, "box");
    approx::assert_abs_diff_eq!(bottom, depth - 0.5 * HEIGHT, epsilon = 1e-9);
    approx::assert_abs_diff_eq!(height, HEIGHT, epsilon = 1e-9);
    let r = record(sim, bottom, width, 0.06, 0.6, 1.2).unwrap();
    let (draft, head_draft) = (mean(&r.drafts), mean(&r.head_drafts));
    println!(
        "3D draft below the water {draft:.4} m, below the pressure's level {head_draft:.4} m, below the particles' surface {:.4} m; largest heel {:.2}°, largest turn {:.2}°",
        mean(&r.surface_drafts),
        r.max_heel,
        r.max_tilt
    );
    assert!((draft - 0.05).abs() < l0, "mean draft {draft} m");
    assert!(
        (head_draft - 0.05).abs() < 0.5 * l0,
        "mean draft below the pressure's level {head_draft} m"
    );
    assert!(r.lowest > 0.0);
    assert!(r.max_heel < 10.0, "the box heeled by {}°", r.max_heel);
}

/// A checkpoint carries the floating body's state: a run resumed at T joins the straight
/// run bit for bit at 2T.
#[test]
fn a_resumed_run_keeps_the_floating_body_bit_for_bit() {
    let (l0, width, depth) = (0.02, 0.6, 0.3);
    let build = || scene::<DVec2>(l0, width, depth, 700.0);
    let (straight, mut resumed) = restart::straight_and_resumed(build, "floating", 0.05);
    assert_eq!(resumed.body("box"), {
        let mut again = build().build().unwrap();
        again.run_until(0.05).unwrap();
        again.body("box")
    });
    resumed.run_until(0.1).unwrap();
    assert_eq!(resumed.body("box"), straight.body("box"));
    assert_eq!(resumed.positions(), straight.positions());
}

/// A heavy square (0.1 m, 2000 kg/m³) released in air turned by 30°, its lowest corner
/// 2.5 l₀ above a dry floor (the scene's water, l₀ = 0.01 m, stands in a cup of its own
/// at the far end): it lands on that corner at about 0.7 m/s and tips over onto the face
/// on the side of its centre (0.018 m beside the corner). A rigid square landing so on a
/// frictionless floor: the inelastic impulse at the corner, j = v / (1/m + r²/I) with
/// r ≈ 0.017 m the corner's lever and I = m s²/6, spins it at j r / I ≈ 6 rad/s, so it
/// turns its 30° (0.52 rad) in under 0.1 s and lies flat about 0.15 s after release
/// (gravity's torque adds). Asserted: flat (within 2°) before 0.3 s, still flat and at
/// rest at 1 s (its lowest corner within l₀ of the floor, slower than 0.05 m/s), never
/// below the floor. A contact that only moves the body, and does not turn it, holds it
/// on its corner at its 30°.
#[test]
#[cfg_attr(debug_assertions, ignore = "a 1 s run: release tier")]
fn a_heavy_box_landing_on_a_corner_tips_over_onto_a_face() {
    use mps::dynamics::Floating;
    use mps::scene::geometry::Tank;
    use mps::{FluidOverlap, Parameters, Simulation};
    let (l0, width, side, turn) = (0.01, 0.6, 0.1, 30f64.to_radians());
    // The lowest corner lies (side/2)(sin θ + cos θ) below the centre.
    let reach = 0.5 * side * (turn.sin() + turn.cos());
    let center = DVec2::new(0.2, reach + 2.5 * l0);
    let half = DVec2::splat(0.5 * side);
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::new(0.45, 0.0), DVec2::new(0.53, 0.04)))
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(width, 0.4), 4.0 * l0))
        .boundary(BoxShape::new(DVec2::new(0.41, 0.0), DVec2::new(0.45, 0.1)))
        .boundary(BoxShape::new(DVec2::new(0.53, 0.0), DVec2::new(0.57, 0.1)))
        .floating(
            "box",
            turned_box(center, half, turn),
            Floating::Density(2000.0),
        )
        .fluid_overlap(FluidOverlap::Remove)
        .build()
        .unwrap();
    let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .map(|(a, b)| DVec2::new(a, b) * (0.5 * side));
    let lowest_corner = |sim: &Simulation<DVec2>| {
        let body = sim.body("box").unwrap();
        corners
            .iter()
            .map(|&c| body.place(center + DVec2::from_angle(turn).rotate(c)).y)
            .fold(f64::INFINITY, f64::min)
    };
    let angle = |sim: &Simulation<DVec2>| {
        let r = sim.body("box").unwrap().rotation;
        (turn + r[1][0].atan2(r[0][0])).to_degrees()
    };
    let (mut lowest, mut spin) = (f64::INFINITY, 0.0f64);
    let mut flat_at = None;
    while sim.time() < 1.0 {
        sim.step().unwrap();
        lowest = lowest.min(lowest_corner(&sim));
        spin = spin.max(sim.body("box").unwrap().angular_velocity[2].abs());
        if flat_at.is_none() && angle(&sim).abs() < 2.0 {
            flat_at = Some(sim.time());
        }
    }
    let flat_at = flat_at.expect("the box never lay flat");
    println!("corner landing: flat at {flat_at:.3} s, largest spin {spin:.2} rad/s");
    assert!(flat_at < 0.3, "the box lay flat only at {flat_at} s");
    let body = sim.body("box").unwrap();
    let end_angle = angle(&sim);
    assert!(
        end_angle.abs() < 2.0,
        "the box lies at {end_angle}° to the floor"
    );
    assert!(lowest >= 0.0, "a corner entered the floor: {lowest} m");
    let end = lowest_corner(&sim);
    assert!(
        end < l0,
        "the box does not rest on the floor: lowest corner at {end} m"
    );
    let speed = body.velocity.length();
    assert!(speed < 0.05, "still moving at {speed} m/s");
}

/// Two heavy squares (0.08 m, 2000 kg/m³), one above the other with 3 l₀ of water
/// between, l₀ = 0.01 m: both sink, the lower one onto the floor and the upper one onto
/// the lower one, where it has landed at 0.8 s (the two within l₀ of each other, and the
/// upper one's vertical speed relative to the lower one, averaged over 0.7–0.9 s, under
/// 0.05 m/s: the water's jitter shakes it at an RMS of the bound's size, which the test
/// prints, so one sample can exceed that bound either way, and the mean over 0.2 s, some
/// 200 steps, is the approach). It rests on the water between them, which the pressure holds about l₀/2
/// thick and which has no friction (contact friction acts only where the surfaces
/// touch), so the jitter slides it sideways (the test prints its speed relative to the
/// lower one at 0.8 s) and later off, and it tips over the lower one's edge. Through all of it, to 2.5 s, every particle of either body stays at
/// least 0.45 l₀ outside the other body and above the floor (the contact keeps the
/// surfaces, l₀/2 outside the particles, apart: l₀/2, less the slack of its
/// finite-difference normal). The water between the bodies is squeezed as the upper one
/// slides and tips, and the scene uses the collision correction (δ = 0.5 l₀, e = 0.2),
/// as the hard cases of docs/stability.md do: without it, once the solver's sums were
/// ordered as in this release, a fluid particle ran away at 1.05 s (72 m/s). No particle
/// may leave the tank (the default `Outflow::Error`).
#[test]
#[cfg_attr(debug_assertions, ignore = "a 2.5 s run: release tier")]
fn a_heavy_box_lands_on_another_without_entering_it() {
    use mps::dynamics::Floating;
    use mps::scene::geometry::Tank;
    use mps::{Collision, FluidOverlap, Parameters, Simulation};
    let (l0, width, depth, side) = (0.01, 0.6, 0.35, 0.08);
    let square = |bottom: f64| {
        BoxShape::new(
            DVec2::new(0.5 * (width - side), bottom),
            DVec2::new(0.5 * (width + side), bottom + side),
        )
    };
    let (low, high) = (2.0 * l0, 2.0 * l0 + side + 3.0 * l0);
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            collision: Some(Collision::at(CollisionStage::Corrected)),
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(width, depth)))
        .boundary(Tank::new(
            DVec2::ZERO,
            DVec2::new(width, 2.0 * depth),
            4.0 * l0,
        ))
        .floating("lower", square(low), Floating::Density(2000.0))
        .floating("upper", square(high), Floating::Density(2000.0))
        .fluid_overlap(FluidOverlap::Remove)
        .build()
        .unwrap();
    let shapes = [("lower", square(low)), ("upper", square(high))];
    // The least signed distance of one body's particles to the other body, and the
    // lowest particle of the two.
    let separation = |sim: &Simulation<DVec2>| {
        let mut least = f64::INFINITY;
        let mut lowest = f64::INFINITY;
        for (k, (name, _)) in shapes.iter().enumerate() {
            let (other, shape) = &shapes[1 - k];
            let pose = sim.body(other).unwrap();
            for &i in sim.body_particles(name).unwrap() {
                let q = sim.positions()[i as usize];
                least = least.min(shape.signed_distance(pose.locate(q)));
                lowest = lowest.min(q.y);
            }
        }
        (least, lowest)
    };
    let gap = |sim: &Simulation<DVec2>| {
        let (a, b) = (sim.body("lower").unwrap(), sim.body("upper").unwrap());
        (high + b.displacement.y) - (low + side + a.displacement.y)
    };
    let (mut least, mut lowest) = (f64::INFINITY, f64::INFINITY);
    let mut resting = None;
    // The relative vertical speed over 0.7–0.9 s: sum, sum of squares, samples.
    let (mut sum, mut squares, mut samples) = (0.0, 0.0, 0);
    while sim.time() < 2.5 {
        sim.step().unwrap();
        let (s, z) = separation(&sim);
        least = least.min(s);
        lowest = lowest.min(z);
        let (a, b) = (sim.body("lower").unwrap(), sim.body("upper").unwrap());
        let relative = b.velocity - a.velocity;
        if (0.7..=0.9).contains(&sim.time()) {
            sum += relative.y;
            squares += relative.y * relative.y;
            samples += 1;
        }
        if resting.is_none() && sim.time() >= 0.8 {
            resting = Some((gap(&sim), relative.length()));
        }
    }
    let (g, speed) = resting.unwrap();
    let approach = (sum / samples as f64).abs();
    let jitter = (squares / samples as f64).sqrt();
    println!(
        "stack: at 0.8 s gap {:.3} l0, relative speed {speed:.3} m/s; over 0.7-0.9 s mean approach {approach:.3} m/s, RMS {jitter:.3} m/s ({samples} steps); closest {:.3} l0 to the other, {:.3} l0 to the floor",
        g / l0,
        least / l0,
        lowest / l0
    );
    assert!((0.0..l0).contains(&g), "the gap at 0.8 s is {g} m");
    assert!(
        approach < 0.05,
        "the upper box approaches the lower one at {approach} m/s"
    );
    assert!(
        least > 0.45 * l0,
        "a body's particle came within {least} m of the other's surface"
    );
    assert!(
        lowest > 0.45 * l0,
        "a body's particle came within {lowest} m of the floor"
    );
}

/// A dry box (0.1 m, 2000 kg/m³, l₀ = 0.01 m) standing on the floor under gravity tilted
/// by β = 20° from the floor's normal (the scene's water stands in a cup of its own), with
/// contact friction μ (`SimulationBuilder::contact_friction`): Coulomb's law says it
/// sticks when μ ≥ tan β = 0.364 and otherwise slides at a = g (sin β − μ cos β), whatever
/// its mass. After 0.35 s: with μ = 0.5 it has moved less than 0.01 l₀; with μ = 0.2 and
/// μ = 0 (frictionless) its speed along the floor is within 2% of a t (0.529 and 1.174
/// m/s), and it stays level (turned less than 1°) and on the floor.
#[test]
#[cfg_attr(debug_assertions, ignore = "three 0.35 s runs: release tier")]
fn friction_holds_a_box_on_a_tilted_floor_or_lets_it_slide_at_coulombs_rate() {
    use mps::dynamics::Floating;
    use mps::scene::geometry::Tank;
    use mps::{FluidOverlap, Parameters, Simulation};
    let (l0, g, beta) = (0.01, 9.81, 20f64.to_radians());
    let gravity = DVec2::new(g * beta.sin(), -g * beta.cos());
    let run = |mu: f64| {
        let mut sim = Simulation::<DVec2>::builder()
            .parameters(Parameters {
                l0,
                gravity,
                ..Parameters::default()
            })
            .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(0.06, 0.04)))
            .boundary(Tank::new(DVec2::ZERO, DVec2::new(0.7, 0.4), 4.0 * l0))
            .boundary(BoxShape::new(DVec2::new(0.06, 0.0), DVec2::new(0.1, 0.1)))
            .floating(
                "box",
                BoxShape::new(DVec2::new(0.15, 0.0), DVec2::new(0.25, 0.1)),
                Floating::Density(2000.0),
            )
            .fluid_overlap(FluidOverlap::Remove)
            .contact_friction(mu)
            .build()
            .unwrap();
        sim.run_until(0.35).unwrap();
        let t = sim.time();
        let b = sim.body("box").unwrap();
        let angle = b.rotation[1][0].atan2(b.rotation[0][0]).to_degrees();
        (t, b.displacement, b.velocity, angle)
    };
    let (t, d, _, angle) = run(0.5);
    println!("friction 0.5: moved {:.2e} m in {t:.3} s", d.x);
    assert!(
        d.x.abs() < 0.01 * l0,
        "with mu = 0.5 the box moved {} m",
        d.x
    );
    assert!(angle.abs() < 1.0, "turned by {angle}°");
    for mu in [0.2, 0.0] {
        let (t, d, v, angle) = run(mu);
        let expected = g * (beta.sin() - mu * beta.cos()) * t;
        println!(
            "friction {mu}: {:.4} m/s at {t:.3} s against {expected:.4}",
            v.x
        );
        approx::assert_relative_eq!(v.x, expected, max_relative = 0.02);
        assert!(angle.abs() < 1.0, "mu = {mu}: turned by {angle}°");
        assert!(
            d.y.abs() < 0.5 * l0,
            "mu = {mu}: the box left the floor by {} m",
            d.y
        );
    }
}

/// A box of side b and height h, density ρ_b = 500 kg/m³, floating in the 2D tank of the
/// tests above (0.6 m wide, water 0.3 m deep, l₀ = 0.01 m), released turned by `turn`
/// about its centre, which stands at the still-water level; returns the box's signed
/// angle (degrees, from upright) at every step to `t_end`.
fn roll_history(side: f64, height: f64, turn: f64, t_end: f64) -> Vec<(f64, f64)> {
    use mps::dynamics::Floating;
    use mps::scene::geometry::{Aabb, Tank};
    use mps::{FluidOverlap, Parameters, Simulation};
    let (l0, width, depth) = (0.01, 0.6, 0.3);
    let center = DVec2::new(0.5 * width, depth);
    let half = DVec2::new(0.5 * side, 0.5 * height);
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(width, depth)))
        .boundary(Tank::new(
            DVec2::ZERO,
            DVec2::new(width, 2.0 * depth),
            4.0 * l0,
        ))
        .floating(
            "box",
            turned_box(center, half, turn),
            Floating::Density(500.0),
        )
        .fluid_overlap(FluidOverlap::Remove)
        .domain(Aabb::new(DVec2::splat(-0.2), DVec2::new(width + 0.2, 0.9)))
        .build()
        .unwrap();
    let mut history = Vec::new();
    while sim.time() < t_end {
        sim.step().unwrap();
        let r = sim.body("box").unwrap().rotation;
        history.push((sim.time(), (turn + r[1][0].atan2(r[0][0])).to_degrees()));
    }
    history
}

/// Metacentric stability, the floating body's pressure torque: a box floating upright is
/// stable where its metacentric height GM = b²/(12 d) − (h − d)/2 is positive (d = h ρ_b/ρ
/// its draft; `BuoyancyTank::metacentric_height`). A square of half the water's density
/// has GM = b/6 − b/4 = −b/12 < 0: released turned by 10° it capsizes, and a square at
/// that density floats stably on a corner, turned by 45°. The 2:1 box of the tests above
/// (b = 0.2 m, h = 0.1 m) has GM = +0.042 m: released turned by 10° it rights itself,
/// swinging back through upright within its roll period, 2π √(k²/(g GM)) = 0.63 s with
/// k² = (b² + h²)/12 (without the water's added inertia, which lengthens it). Asserted:
/// the square turns past 30° within 2 s; the box's angle changes sign within 1 s and
/// never exceeds the 10° it started from by more than 2° (its roll neither grows nor
/// capsizes).
#[test]
#[cfg_attr(debug_assertions, ignore = "two 2D runs of 1-2 s: release tier")]
fn a_square_of_half_the_waters_density_capsizes_and_a_wide_box_rights_itself() {
    let tank = |side: f64, height: f64| BuoyancyTank {
        l0: 0.01,
        width: 0.6,
        depth: 0.3,
        side,
        height,
        density: 500.0,
    };
    // GM = b/6 - b/4 for the square; b²/(12 d) - (h - d)/2 = 0.04/0.6 - 0.025 for the box.
    approx::assert_relative_eq!(
        tank(0.1, 0.1).metacentric_height(),
        -0.1 / 12.0,
        max_relative = 1e-12
    );
    approx::assert_relative_eq!(
        tank(SIDE, HEIGHT).metacentric_height(),
        0.04 / 0.6 - 0.025,
        max_relative = 1e-12
    );
    let turn = 10f64.to_radians();
    let square = roll_history(0.1, 0.1, turn, 2.0);
    let capsized = square.iter().find(|(_, a)| a.abs() > 30.0);
    let largest = square.iter().map(|h| h.1.abs()).fold(0.0, f64::max);
    let last: Vec<f64> = square.iter().filter(|h| h.0 > 1.5).map(|h| h.1).collect();
    let settled = last.iter().sum::<f64>() / last.len() as f64;
    println!(
        "square: capsized past 30° at {:?} s, largest angle {largest:.1}°, mean over 1.5-2 s {settled:.1}°",
        capsized.map(|h| h.0)
    );
    assert!(
        (settled - 45.0).abs() < 15.0,
        "the capsized square floats at {settled}°, not near its corner-down 45°"
    );
    assert!(
        capsized.is_some(),
        "the square stayed within {largest}° of upright"
    );
    let wide = roll_history(SIDE, HEIGHT, turn, 1.0);
    let righted = wide.iter().find(|(_, a)| *a < 0.0);
    let largest = wide.iter().map(|h| h.1.abs()).fold(0.0, f64::max);
    println!(
        "wide box: through upright at {:?} s, largest angle {largest:.1}°",
        righted.map(|h| h.0)
    );
    assert!(
        righted.is_some(),
        "the wide box did not swing back through upright"
    );
    assert!(largest < 12.0, "the wide box's roll grew to {largest}°");
}

/// The contact impulse an obstacle reports is the momentum the floating bodies' contacts
/// took from them: a heavy square (0.06 m, 0.5 kg per metre, in air) dropped from 2 l₀
/// onto a standing block lands and rests on it; over the run the block's contact
/// impulses sum to −(m g T + m v(T)), the box's momentum balance with gravity the only
/// other force (no water reaches it), to 1e-9 of m g T, and once at rest the block
/// carries the box's weight, its contact force −m g within 1%. The pressure force of the
/// dry block is zero throughout, and `series.csv` has its contact force.
#[test]
fn a_resting_box_loads_the_block_under_it_with_its_weight() {
    use mps::dynamics::Floating;
    use mps::scene::geometry::Tank;
    use mps::{FluidOverlap, Simulation};
    let (l0, side, mass) = (0.01, 0.06, 0.5);
    let table = BoxShape::new(DVec2::new(0.1, 0.0), DVec2::new(0.3, 0.05));
    let center = DVec2::new(0.2, 0.05 + 0.5 * side + 2.0 * l0);
    let inertia = mass * side * side / 6.0;
    let dir = std::env::temp_dir().join(format!("mps-contact-{}", std::process::id()));
    let mut sim = Simulation::<DVec2>::builder()
        .output(mps::OutputConfig::time_series(&dir))
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::new(0.45, 0.0), DVec2::new(0.53, 0.04)))
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(0.6, 0.4), 4.0 * l0))
        .boundary(BoxShape::new(DVec2::new(0.41, 0.0), DVec2::new(0.45, 0.1)))
        .boundary(BoxShape::new(DVec2::new(0.53, 0.0), DVec2::new(0.57, 0.1)))
        .obstacle("table", table)
        .floating(
            "box",
            BoxShape::new(
                center - DVec2::splat(0.5 * side),
                center + DVec2::splat(0.5 * side),
            ),
            Floating::Given {
                mass,
                center,
                inertia: [[0.0; 3], [0.0; 3], [0.0, 0.0, inertia]],
            },
        )
        .fluid_overlap(FluidOverlap::Remove)
        .build()
        .unwrap();
    assert_eq!(sim.body_mass("box"), Some(mass));
    assert_eq!(sim.body_mass("table"), None);
    let g = sim.parameters().gravity.y.abs();
    let mut total = DVec2::ZERO;
    let mut first = None;
    while sim.time() < 0.4 {
        sim.step().unwrap();
        let table = sim.obstacle("table").unwrap();
        assert_eq!(table.force(), DVec2::ZERO);
        total += table.contact_impulse();
        if first.is_none() && table.contact_impulse() != DVec2::ZERO {
            first = Some(sim.time());
        }
    }
    let t = sim.time();
    let v = sim.body("box").unwrap().velocity;
    println!(
        "contact from {:?} s; block's impulse {total} N s over {t} s, m g T = {} N s",
        first,
        mass * g * t
    );
    assert!(
        first.is_some_and(|f| f > 0.03 && f < 0.1),
        "landed at {first:?} s"
    );
    approx::assert_relative_eq!(
        total.y,
        -(mass * g * t + mass * v.y),
        epsilon = 1e-9 * mass * g * t
    );
    approx::assert_relative_eq!(total.x, -mass * v.x, epsilon = 1e-9 * mass * g * t);
    let load = sim.obstacle("table").unwrap().contact_force();
    approx::assert_relative_eq!(load.y, -mass * g, max_relative = 0.01);
    assert!(load.x.abs() < 1e-3 * mass * g, "sideways load {load}");
    // series.csv has the block's contact force beside its pressure force.
    let series = std::fs::read_to_string(dir.join("series.csv")).unwrap();
    let header: Vec<&str> = series.lines().next().unwrap().split(',').collect();
    let column = header
        .iter()
        .position(|h| h.contains("table_contact_Fy"))
        .expect("a contact column");
    let last: Vec<f64> = series
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(last[column], load.y);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A box resting on a dry floor, reached by a dam break: the water that reaches it lifts
/// it. A 0.3 m square column of water in a tank 1.6 m long; a box 0.1 × 0.06 m of
/// 500 kg/m³ (draft 0.03 m in still water) standing on the floor at x = 0.8 m
/// (l₀ = 0.01 m). Within 1 s the bore carries it to the far wall, where the water piles
/// up: water runs in under the box (fluid particles below its lowest particle, within
/// its width), the box is lifted by at least three spacings, and no particle of it ever
/// enters the floor. Its bottom face reads the water that gets in front of it because a
/// floating body's faces are its own: the face it turns to the floor at t = 0 is a face
/// (until this release it was not, and such a box was pushed along the floor, never
/// lifted).
#[test]
#[cfg_attr(debug_assertions, ignore = "a 1 s run: release tier")]
fn a_box_on_a_dry_floor_is_lifted_by_the_water_that_reaches_it() {
    let l0 = 0.01;
    let (x, width, height) = (0.8, 0.1, 0.06);
    let mut sim = mps::Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            collision: Some(Collision::at(CollisionStage::Corrected)),
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(0.3, 0.3)))
        .boundary(mps::scene::geometry::Tank::new(
            DVec2::ZERO,
            DVec2::new(1.6, 1.5),
            4.0 * l0,
        ))
        .floating(
            "box",
            BoxShape::new(DVec2::new(x, 0.0), DVec2::new(x + width, height)),
            mps::dynamics::Floating::Density(500.0),
        )
        .build()
        .unwrap();
    let start = DVec2::new(x + 0.5 * width, 0.5 * height);
    let (mut highest, mut lowest_particle, mut most_under) = (start.y, f64::INFINITY, 0);
    while sim.time() < 1.0 {
        sim.step().unwrap();
        let centre = start + sim.body("box").unwrap().displacement;
        highest = highest.max(centre.y);
        let ids = sim.body_particles("box").unwrap();
        let bottom = ids
            .iter()
            .map(|&i| sim.positions()[i as usize].y)
            .fold(f64::INFINITY, f64::min);
        lowest_particle = lowest_particle.min(bottom);
        let under = sim.positions()[..sim.fluid_count()]
            .iter()
            .filter(|q| (q.x - centre.x).abs() < 0.5 * width && q.y < bottom)
            .count();
        most_under = most_under.max(under);
    }
    println!(
        "rested with its centre at {:.4} m, highest {highest:.4} m; at most {most_under} fluid \
         particles under it; its lowest particle at {lowest_particle:.4} m",
        start.y
    );
    assert!(most_under > 0, "no water got under the box");
    assert!(
        highest >= start.y + 3.0 * l0,
        "the box was not lifted: highest centre {highest} m, rested at {} m",
        start.y
    );
    assert!(
        lowest_particle > 0.0,
        "a particle of the box entered the floor: {lowest_particle} m"
    );
}

/// A small 3D tank (l₀ = 0.04 m) with still water and one floating box in the dry part,
/// for the build-time checks below.
fn tank_with_box(
    floating: mps::dynamics::Floating<DVec3>,
    lower: DVec3,
) -> SimulationBuilder<DVec3> {
    use mps::scene::geometry::{Aabb, Tank};
    let l0 = 0.04;
    mps::Simulation::<DVec3>::builder()
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec3::ZERO, DVec3::new(0.2, 0.2, 0.1)))
        .boundary(Tank::new(DVec3::ZERO, DVec3::new(0.4, 0.2, 0.3), 3.0 * l0))
        .floating(
            "box",
            BoxShape::new(lower, lower + DVec3::splat(0.08)),
            floating,
        )
        .domain(Aabb::new(DVec3::splat(-0.5), DVec3::splat(1.5)))
}

/// What no rigid body weighs is rejected by `build()`, naming the field and the value:
/// an inertia tensor that is not symmetric, not positive definite, or whose principal
/// moments break the triangle inequality (I₁ ≤ I₂ + I₃, which every mass distribution
/// obeys), and a centre of mass outside the body's box. A box's own tensor
/// (m s²/6 on the diagonal for a cube) is accepted.
#[test]
fn a_weight_no_rigid_body_has_is_rejected() {
    use mps::dynamics::Floating;
    use mps::{BuildError, scene::geometry::ShapeError};
    let lower = DVec3::new(0.25, 0.06, 0.14);
    let center = lower + DVec3::splat(0.04);
    let (mass, i) = (0.256, 0.256 * 0.08 * 0.08 / 6.0);
    let given = |center: DVec3, inertia: [[f64; 3]; 3]| Floating::Given {
        mass,
        center,
        inertia,
    };
    let diag = |a: f64, b: f64, c: f64| [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]];
    assert!(
        tank_with_box(given(center, diag(i, i, i)), lower)
            .build()
            .is_ok()
    );
    let rejected =
        |floating, expect_field: &str, expect_value: f64| match tank_with_box(floating, lower)
            .build()
        {
            Err(BuildError::InvalidShape {
                name,
                reason: ShapeError::InvalidField { field, value, .. },
            }) => {
                assert_eq!(name, "box");
                assert_eq!(field, expect_field);
                if expect_value.is_nan() {
                    assert!(value.is_nan(), "{field} = {value}");
                } else {
                    approx::assert_relative_eq!(value, expect_value, max_relative = 1e-12);
                }
            }
            Err(e) => panic!("expected an invalid {expect_field}, got {e}"),
            Ok(_) => panic!("expected an invalid {expect_field}, the scene was built"),
        };
    let mut skew = diag(i, i, i);
    skew[0][1] = 0.5 * i;
    rejected(given(center, skew), "inertia", 0.5 * i);
    // Two negative moments: the determinant is positive, the tensor is not definite.
    rejected(given(center, diag(-i, -i, i)), "inertia", -i);
    // 5 I > I + I: no mass distribution has these moments (S = ½ tr I − I has −1.5 I).
    rejected(given(center, diag(i, i, 5.0 * i)), "inertia", -1.5 * i);
    rejected(given(center, diag(f64::NAN, i, i)), "inertia", f64::NAN);
    let far = center + DVec3::new(1.0, 0.0, 0.0);
    rejected(given(far, diag(i, i, i)), "center of mass", far.x);
}

/// A floating body built into another solid is rejected by `build()`, naming both and
/// the depth of the overlap (its contacts would throw it out in the first steps): a box
/// pushed 0.05 m into the tank's end wall, and a second box overlapping the first by
/// half of it. A box resting on the tank's floor, face on face, is accepted.
#[test]
fn a_floating_body_built_into_another_solid_is_rejected() {
    use mps::BuildError;
    use mps::dynamics::Floating;
    let light = Floating::Density(500.0);
    let on_floor = tank_with_box(light, DVec3::new(0.26, 0.06, 0.0));
    assert!(on_floor.build().is_ok());
    match tank_with_box(light, DVec3::new(0.37, 0.06, 0.14)).build() {
        Err(BuildError::BodyOverlapsSolid {
            body, solid, depth, ..
        }) => {
            assert_eq!((body.as_str(), solid.as_str()), ("box", "boundary 0"));
            // The deepest lattice point inside both: 0.02 m inside the wall (its face at
            // x = 0.40) and 0.03 m inside the box (its face at x = 0.45).
            approx::assert_relative_eq!(depth, 0.02, epsilon = 1e-9);
        }
        other => panic!("expected BodyOverlapsSolid, got {:?}", other.err()),
    }
    let two = tank_with_box(light, DVec3::new(0.25, 0.06, 0.14)).floating(
        "second",
        BoxShape::new(DVec3::new(0.29, 0.06, 0.14), DVec3::new(0.37, 0.14, 0.22)),
        light,
    );
    match two.build() {
        Err(BuildError::BodyOverlapsSolid { body, solid, .. }) => {
            let mut pair = [body, solid];
            pair.sort();
            assert_eq!(pair, ["box", "second"]);
        }
        other => panic!("expected BodyOverlapsSolid, got {:?}", other.err()),
    }
}

/// A checkpoint records what each floating body weighs: resuming it into the scene with
/// another density is refused as a change (the body's mass would jump), and accepted by
/// `resume_from_changed`.
#[test]
fn resuming_a_floating_body_with_another_weight_is_refused_unless_accepted() {
    use mps::BuildError;
    use mps::measure::checkpoint::CheckpointError;
    let (l0, width, depth) = (0.02, 0.6, 0.3);
    let path = std::env::temp_dir().join(format!("mps-weight-{}.ckpt", std::process::id()));
    let mut sim = scene::<DVec2>(l0, width, depth, 700.0).build().unwrap();
    for _ in 0..3 {
        sim.step().unwrap();
    }
    sim.save_checkpoint(&path).unwrap();
    assert!(
        scene::<DVec2>(l0, width, depth, 700.0)
            .resume_from(&path)
            .build()
            .is_ok()
    );
    match scene::<DVec2>(l0, width, depth, 800.0)
        .resume_from(&path)
        .build()
    {
        Err(BuildError::Checkpoint(CheckpointError::Changed { item, .. })) => {
            assert_eq!(item, "floating bodies")
        }
        other => panic!("expected a changed checkpoint, got {:?}", other.err()),
    }
    let changed = scene::<DVec2>(l0, width, depth, 800.0)
        .resume_from_changed(&path)
        .build();
    assert!(changed.is_ok());
    let _ = std::fs::remove_file(&path);
}
