//! Validation rung 2 (docs/validation.md): still water in a tank keeps the hydrostatic pressure
//! p = ρ g (H − z), stays in the tank and stays finite.

use approx::assert_relative_eq;
use glam::{DVec2, DVec3};
use mps::scene::geometry::{BoxShape, Tank};
use mps::{Parameters, PressureLaplacian, Probe, Shifting, Simulation, Vector};

/// The defaults with particle shifting on or off.
fn with_shifting<V: Vector>(shifting: Option<Shifting>) -> Parameters<V> {
    Parameters {
        shifting,
        ..Parameters::default()
    }
}

/// Runs still water of depth `h` in a tank (with `params`, at spacing `l0`) and returns the time-averaged pressure of a
/// probe at height `z_probe` over [t_settle, t_end], with the expected value.
fn settle<V: Vector>(
    width: V,
    h: f64,
    l0: f64,
    t_settle: f64,
    t_end: f64,
    params: Parameters<V>,
) -> (f64, f64) {
    let up = V::DIM - 1;
    let top = V::from_fn(|k| if k == up { h } else { width.get(k) });
    let tank_top = V::from_fn(|k| if k == up { 2.0 * h } else { width.get(k) });
    let z_probe = 2.5 * l0;
    let probe_at = V::from_fn(|k| if k == up { z_probe } else { 0.5 * width.get(k) });
    let params = Parameters::<V> { l0, ..params };
    let mut sim = Simulation::<V>::builder()
        .parameters(params)
        .fluid(BoxShape::new(V::ZERO, top))
        .boundary(Tank::new(V::ZERO, tank_top, 3.0 * l0))
        .probe(Probe::pressure("bottom", probe_at))
        .build()
        .expect("valid scene");
    let n_fluid = sim.fluid_count();
    let (mut sum, mut samples) = (0.0, 0usize);
    while sim.time() < t_end {
        let info = sim.step().expect("step");
        if sim.time() >= t_settle {
            sum += sim.probe_values()[0];
            samples += 1;
        }
        // Energy bound: no particle of still water can move faster than a fall through
        // the whole depth, √(2 g H) (the jitter stays near a third of it).
        assert!(
            info.max_speed < (2.0 * 9.81 * h).sqrt(),
            "speed {} m/s in still water",
            info.max_speed
        );
    }
    // No particle lost, and none crosses the centre line of the wall layer (½ l0 behind
    // the tank's inner face).
    assert_eq!(sim.fluid_count(), n_fluid);
    for p in &sim.positions()[..n_fluid] {
        for k in 0..V::DIM {
            let (lo, hi) = (-0.5 * l0, tank_top.get(k) + 0.5 * l0);
            assert!(
                p.get(k) > lo && p.get(k) < hi,
                "particle outside the tank: {p:?}"
            );
        }
    }
    let expected = 1000.0 * 9.81 * (h - z_probe);
    (sum / samples as f64, expected)
}

#[test]
fn hydrostatic_2d_pressure_near_bottom_within_3_percent() {
    let (p, expected) = settle(
        DVec2::new(0.4, 0.0),
        0.2,
        0.01,
        1.0,
        2.0,
        with_shifting(None),
    );
    eprintln!("2D mean bottom pressure {p:.1} Pa, expected {expected:.1} Pa");
    assert_relative_eq!(p, expected, max_relative = 0.03);
}

#[test]
fn hydrostatic_3d_pressure_near_bottom_within_3_percent() {
    let (p, expected) = settle(
        DVec3::new(0.1, 0.1, 0.0),
        0.2,
        0.01,
        0.5,
        1.0,
        with_shifting(None),
    );
    eprintln!("3D mean bottom pressure {p:.1} Pa, expected {expected:.1} Pa");
    assert_relative_eq!(p, expected, max_relative = 0.03);
}

/// With particle shifting the packing stays even and the pressure near the bottom is
/// hydrostatic within 1% in 2D and 3D (issue 12's target; standard MPS reads +2.1% and
/// −1.0%, the tests above). The same scenes, both averaged over t ∈ [1, 2] s: shifting
/// rearranges the initial lattice during the first second, and the 3D reading over
/// [0.5, 1] s is still −1.8% (measured +0.65% in 2D and −0.62% in 3D over [1, 2] s).
/// The two tanks are two tests, so that each stays well under a minute.
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn hydrostatic_with_shifting_within_1_percent_in_2d() {
    let s = Some(Shifting::default());
    let (p, e) = settle(DVec2::new(0.4, 0.0), 0.2, 0.01, 1.0, 2.0, with_shifting(s));
    eprintln!(
        "with shifting: 2D {p:.1} Pa ({:+.2}%), expected {e:.1} Pa",
        100.0 * (p / e - 1.0)
    );
    assert_relative_eq!(p, e, max_relative = 0.01);
}

/// The 3D tank of [`hydrostatic_with_shifting_within_1_percent_in_2d`].
#[test]
#[cfg_attr(debug_assertions, ignore = "release tier: cargo test --release")]
fn hydrostatic_with_shifting_within_1_percent_in_3d() {
    let s = Some(Shifting::default());
    let (p, e) = settle(
        DVec3::new(0.1, 0.1, 0.0),
        0.2,
        0.01,
        1.0,
        2.0,
        with_shifting(s),
    );
    eprintln!(
        "with shifting: 3D {p:.1} Pa ({:+.2}%), expected {e:.1} Pa",
        100.0 * (p / e - 1.0)
    );
    assert_relative_eq!(p, e, max_relative = 0.01);
}

/// The higher-order Laplacian (Khayyer & Gotoh 2010) in the pressure equation holds the
/// same tanks within the same 3% as the standard one: it changes the weights of the
/// pressure differences, not the hydrostatic balance the lattice constant fixes
/// (measured +2.71% in 2D and −0.35% in 3D, against +2.13% and −0.97% standard).
#[test]
fn hydrostatic_with_the_higher_order_laplacian_within_3_percent() {
    let p2d = Parameters::<DVec2> {
        pressure_laplacian: PressureLaplacian::HigherOrder,
        ..Parameters::default()
    };
    let p3d = Parameters::<DVec3> {
        pressure_laplacian: PressureLaplacian::HigherOrder,
        ..Parameters::default()
    };
    let (p2, e2) = settle(DVec2::new(0.4, 0.0), 0.2, 0.01, 1.0, 2.0, p2d);
    let (p3, e3) = settle(DVec3::new(0.1, 0.1, 0.0), 0.2, 0.01, 0.5, 1.0, p3d);
    eprintln!(
        "HL: 2D {p2:.1} Pa ({:+.2}%), 3D {p3:.1} Pa ({:+.2}%)",
        100.0 * (p2 / e2 - 1.0),
        100.0 * (p3 / e3 - 1.0)
    );
    assert_relative_eq!(p2, e2, max_relative = 0.03);
    assert_relative_eq!(p3, e3, max_relative = 0.03);
}
