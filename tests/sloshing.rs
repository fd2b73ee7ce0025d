//! Sloshing in a swayed or rolled tank against linear potential theory: a moving tank
//! carries its water and its gauges (docs/validation.md, "Sloshing in a swayed or rolled
//! tank").

#[path = "../examples/common/series.rs"]
mod series;

use approx::assert_relative_eq;
use mps::cases::{SloshingDrive, SloshingTank, sloshing_tank_2d};

/// A run of a sloshing tank, sampled after every step: the antisymmetric part of its two
/// carried gauges, (η_left − η_right)/2, smoothed over T₁/20 (the jitter of one
/// particle's height), and the linear theory's at the same points.
struct Run {
    times: Vec<f64>,
    smooth: Vec<f64>,
    theory: Vec<f64>,
    /// T₁ (s).
    t1: f64,
    /// When the drive stopped (s).
    after: f64,
}

/// Runs `tank`'s case until `periods` of T₁ (and 0.1 s) after its drive stopped; no
/// particle may leave the tank, no level be other than finite.
fn run(tank: SloshingTank, periods: f64) -> Run {
    let t1 = std::f64::consts::TAU / tank.natural_frequency(1);
    let mut sim = sloshing_tank_2d(tank).unwrap().build().unwrap();
    let (x_left, x_right) = (tank.l0, tank.length - tank.l0);
    let (mut times, mut odd, mut theory) = (vec![], vec![], vec![]);
    while sim.time() < tank.drive_end() + periods * t1 + 0.1 {
        sim.step().unwrap();
        let t = sim.time();
        let level = |name: &str| sim.probe(name).unwrap()[0] - tank.depth;
        times.push(t);
        odd.push(0.5 * (level("left") - level("right")));
        theory.push(0.5 * (tank.linear_elevation(x_left, t) - tank.linear_elevation(x_right, t)));
    }
    assert_eq!(sim.left_domain(), 0);
    assert!(odd.iter().all(|v| v.is_finite()));
    let smooth = series::moving_average(&times, &odd, t1 / 20.0);
    Run {
        times,
        smooth,
        theory,
        t1,
        after: tank.drive_end(),
    }
}

impl Run {
    /// Asserts the free sloshing's first `half_waves`: their period within 2% of the
    /// theory's (from its own zero crossings) and each one's height within `tolerance`
    /// of the theory's.
    fn assert_free_sloshing(&self, half_waves: usize, tolerance: f64) {
        let model = series::zero_crossings(&self.times, &self.smooth, self.after, 0.25 * self.t1);
        let exact = series::zero_crossings(&self.times, &self.theory, self.after, 0.25 * self.t1);
        let n = half_waves;
        assert!(model.len() > n && exact.len() > n, "{model:?} / {exact:?}");
        let period = |x: &[f64]| 2.0 * (x[n] - x[0]) / n as f64;
        println!(
            "period {:.4} s, linear theory {:.4} s",
            period(&model),
            period(&exact)
        );
        assert_relative_eq!(period(&model), period(&exact), max_relative = 0.02);
        let heights = series::half_wave_heights(&self.times, &self.smooth, &model[..=n]);
        let expected = series::half_wave_heights(&self.times, &self.theory, &exact[..=n]);
        for (k, (h, e)) in heights.iter().zip(&expected).enumerate() {
            println!("half-wave {}: {h:.5} m, linear theory {e:.5} m", k + 1);
            assert_relative_eq!(*h, *e, max_relative = tolerance);
        }
    }
}

/// The case's tank (L = 0.6 m, h = 0.15 m, l₀ = h/30) swayed for one period at its first
/// natural frequency with a = 5 mm, then held: the free sloshing that follows, read from
/// the antisymmetric part of the two carried gauges (smoothed over T₁/20, the jitter of
/// one particle's height), has the period of linear theory within 2% (measured −0.6%;
/// the weakly nonlinear correction at k₁η = 0.07 is of the order of (k₁η)² ≈ 0.5%), and
/// each of its first five half-waves the theory's height within 25% (measured 5–18% low:
/// standard MPS damps the wave numerically, by about a sixth in two periods at this
/// spacing). No particle leaves the tank.
#[test]
#[cfg_attr(debug_assertions, ignore = "a 4.3 s run: release tier")]
fn a_swayed_tank_sloshes_at_the_period_and_height_of_linear_theory() {
    run(SloshingTank::default(), 3.0).assert_free_sloshing(5, 0.25);
}

/// The linear theory itself: before the drive starts nothing moves; at resonance the
/// closed form has no 0/0 (its value is the limit of the frequencies either side); the
/// surface is antisymmetric about the tank's middle (sway excites odd modes only); and
/// while the tank accelerates towards +x the water rises at the left wall.
#[test]
fn the_sloshing_theory_is_finite_at_resonance_and_antisymmetric() {
    let tank = SloshingTank::default();
    let w1 = tank.natural_frequency(1);
    assert_eq!(tank.linear_elevation(0.0, 0.0), 0.0);
    let near = |r: f64| {
        SloshingTank {
            frequency: Some(w1 * r),
            ..tank
        }
        .linear_elevation(0.0, 0.9)
    };
    let at = tank.linear_elevation(0.0, 0.9);
    assert!(at.is_finite());
    assert_relative_eq!(
        at,
        0.5 * (near(1.0 + 1e-6) + near(1.0 - 1e-6)),
        max_relative = 1e-6
    );
    for t in [0.1, 0.5, 1.0, 2.5] {
        let (l, r) = (tank.linear_elevation(0.1, t), tank.linear_elevation(0.5, t));
        approx::assert_abs_diff_eq!(l, -r, epsilon = 1e-12);
    }
    assert!(tank.linear_elevation(0.0, 0.1) > 0.0);
    // Linear theory at the natural frequency: ω₁² = g k tanh(k h), k = π/L.
    let k = std::f64::consts::PI / 0.6;
    assert_relative_eq!(w1 * w1, 9.81 * k * (k * 0.15).tanh(), max_relative = 1e-12);
}

/// A tank of no length, or a drive of no amplitude, is refused, naming the field.
#[test]
fn a_sloshing_tank_without_a_length_is_refused() {
    for (tank, field) in [
        (
            SloshingTank {
                length: 0.0,
                ..SloshingTank::default()
            },
            "SloshingTank::length",
        ),
        (
            SloshingTank {
                amplitude: f64::NAN,
                ..SloshingTank::default()
            },
            "SloshingTank::amplitude",
        ),
    ] {
        match sloshing_tank_2d(tank) {
            Err(mps::BuildError::InvalidParameter { field: f, .. }) => assert_eq!(f, field),
            other => panic!("expected InvalidParameter, got {:?}", other.err()),
        }
    }
}

/// The case's tank at h/15 tilted slowly (over 3 s, 2.8 periods of its first mode, by
/// θ(t) = θ₀ (1 − cos(πt/3 s))/2) to θ₀ = 5° about the middle of its floor, then held:
/// the water's surface stays level in the world, so in the tank's frame the gauges it
/// carries, which read along its turned vertical, differ by (x_r − x_l) tan θ₀ =
/// 0.0507 m. Their mean difference over the last second (the slow tilt leaves a
/// sloshing of a few millimetres, which the mean over about one period takes out) is
/// that within l₀/2, the resolution of two gauges that each read one particle's
/// height.
#[test]
#[cfg_attr(debug_assertions, ignore = "a 5 s run: release tier")]
fn a_tilted_tank_keeps_its_water_level_in_the_world() {
    // Half a cycle of roll, θ = (θ₀/2)(1 − cos ωt) with ω = π/3 s, is the slow tilt to θ₀.
    let (tilt, ramp) = (5f64.to_radians(), 3.0);
    let tank = SloshingTank {
        drive: SloshingDrive::Roll { axis_height: 0.0 },
        amplitude: 0.5 * tilt,
        frequency: Some(std::f64::consts::PI / ramp),
        cycles: 0.5,
        l0: 0.01,
        ..SloshingTank::default()
    };
    let (l0, len) = (tank.l0, tank.length);
    let mut sim = sloshing_tank_2d(tank).unwrap().build().unwrap();
    let mut differences = Vec::new();
    while sim.time() < ramp + 2.0 {
        sim.step().unwrap();
        if sim.time() > ramp + 1.0 {
            differences.push(sim.probe("left").unwrap()[0] - sim.probe("right").unwrap()[0]);
        }
    }
    let mean = differences.iter().sum::<f64>() / differences.len() as f64;
    let expected = (len - 2.0 * l0) * tilt.tan();
    println!("gauges' difference {mean:.4} m, level water {expected:.4} m");
    approx::assert_abs_diff_eq!(mean, expected, epsilon = 0.5 * l0);
    assert_eq!(sim.left_domain(), 0);
}

/// The case's tank at h/15 rolled instead of swayed: θ = a (1 − cos ω₁t), a = 1°, for
/// one period about the middle of its floor, then held. Its tilt and its turning walls
/// (the theory's g θ + Sₙ θ̈) drive the water as a 5 mm sway does; while driven, the
/// carried gauges' antisymmetric level (smoothed over T₁/20) follows the linear theory to
/// an RMS difference of 15% of the theory's (measured 9.1%), and the free sloshing after
/// it has the theory's period within 2% (measured −1.5%) and the theory's height in each
/// of its first four half-waves within 20% (measured +1.5 to −12.2%).
#[test]
#[cfg_attr(debug_assertions, ignore = "a 3.9 s run: release tier")]
fn a_rolled_tank_sloshes_as_linear_theory_says() {
    let run = run(
        SloshingTank {
            drive: SloshingDrive::Roll { axis_height: 0.0 },
            amplitude: 1f64.to_radians(),
            l0: 0.01,
            ..SloshingTank::default()
        },
        2.5,
    );
    let driven = series::relative_rms(&run.times, &run.smooth, &run.theory, (0.0, run.after));
    println!("driven: RMS difference {driven:.3} of the theory's");
    assert!(driven < 0.15, "{driven}");
    run.assert_free_sloshing(4, 0.2);
}

/// The roll theory in its quasi-static limit: a tank tilted slowly (ω = ω₁/20) keeps its
/// water level in the world, so in its frame the surface is the line η = θ (L/2 − x)
/// (up at the left wall when the right end rises). Half a cycle tilts it to 2a and holds
/// it there, and the surface stays tilted (its sloshing after so slow a drive is below
/// 1% of the tilt). The odd modes to n = 99 sum the line to within 1% of θ L/2.
#[test]
fn the_roll_theory_keeps_the_water_level_under_a_slow_tilt() {
    let tank = SloshingTank {
        drive: SloshingDrive::Roll { axis_height: 0.0 },
        amplitude: 0.01,
        cycles: 0.5,
        ..SloshingTank::default()
    };
    let tank = SloshingTank {
        frequency: Some(tank.natural_frequency(1) / 20.0),
        ..tank
    };
    let scale = tank.amplitude * tank.length;
    for t in [0.25, 0.5, 1.0, 2.0].map(|f| f * tank.drive_end()) {
        let theta = tank.drive_at(t).0;
        for x in [0.0, 0.1, 0.2] {
            let level = theta * (0.5 * tank.length - x);
            approx::assert_abs_diff_eq!(tank.linear_elevation(x, t), level, epsilon = 0.01 * scale);
        }
    }
}
