//! The adaptive time step's limits (`CourantLimits`): the wave limit
//! Δt ≤ C_g l₀ / √(g H) reads the water's depth H, not a droplet thrown clear of it.

use approx::assert_relative_eq;
use glam::DVec2;
use mps::scene::geometry::{BoxShape, Tank};
use mps::{CourantLimits, Parameters, Simulation, TimeStep};

const G: f64 = 9.81;

/// Still water `depth` deep in a narrow 2D tank at l₀ = 0.01 m, with `extra` fluid
/// besides it; returns the first step's Δt.
fn first_dt(
    depth: f64,
    limits: CourantLimits,
    gravity: f64,
    extra: Option<BoxShape<DVec2>>,
) -> f64 {
    let l0 = 0.01;
    let mut builder = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            gravity: DVec2::new(0.0, -gravity),
            time_step: TimeStep::Courant(limits),
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(0.1, depth)))
        .boundary(Tank::new(
            DVec2::ZERO,
            DVec2::new(0.1, 3.0 * depth),
            4.0 * l0,
        ));
    if let Some(e) = extra {
        builder = builder.fluid(e);
    }
    let mut sim = builder.build().unwrap();
    sim.step().unwrap().dt
}

/// 120 layers, 1.2 m: the wave limit 0.3 l₀ / √(g H) = 8.7e-4 s is below the 1e-3 s cap
/// and sets the step; without it (C_g = 0) the cap does; without gravity there is no
/// wave limit either.
#[test]
fn the_wave_limit_follows_the_depth() {
    let limits = CourantLimits::default();
    let expected = limits.wave_courant * 0.01 / (G * 1.2).sqrt();
    assert!(expected < limits.max);
    assert_relative_eq!(
        first_dt(1.2, limits, G, None),
        expected,
        max_relative = 1e-12
    );
    let off = CourantLimits {
        wave_courant: 0.0,
        ..limits
    };
    assert_eq!(first_dt(1.2, off, G, None), limits.max);
    assert_eq!(first_dt(1.2, limits, 0.0, None), limits.max);
    // Shallower water, 0.6 m: the limit, 1.24e-3 s, is above the cap.
    assert_eq!(first_dt(0.6, limits, G, None), limits.max);
}

/// A droplet of fluid 0.8 m above the water's surface does not deepen the water: the
/// step is that of the water alone. Deeper water does.
#[test]
fn a_droplet_clear_of_the_water_does_not_count() {
    let limits = CourantLimits::default();
    let alone = first_dt(1.2, limits, G, None);
    let droplet = BoxShape::new(DVec2::new(0.04, 2.0), DVec2::new(0.06, 2.02));
    assert_eq!(first_dt(1.2, limits, G, Some(droplet)), alone);
    let deeper = first_dt(1.6, limits, G, None);
    assert_relative_eq!(
        deeper,
        limits.wave_courant * 0.01 / (G * 1.6).sqrt(),
        max_relative = 1e-12
    );
}
