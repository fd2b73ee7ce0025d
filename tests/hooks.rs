//! The extension points, used as a downstream crate would: a body force per particle, a
//! callback after each stage, fluid state set by hand, probes read by name.

use approx::assert_relative_eq;
use mps::glam::DVec2;
use mps::scene::geometry::{BoxShape, Tank};
use mps::{Parameters, Probe, Simulation, Stage, StageView, StepHooks, TimeStep};
use std::sync::{Arc, Mutex};

/// One fluid particle far from anything: no neighbour, so it is free surface (P = 0) and
/// moves under the body forces alone.
fn lone_particle(gravity: DVec2) -> mps::SimulationBuilder<DVec2> {
    let l0 = 0.01;
    Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            gravity,
            time_step: TimeStep::Fixed(1e-3),
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::splat(l0)))
        .domain(mps::scene::geometry::Aabb::new(
            DVec2::splat(-1.0),
            DVec2::splat(1.0),
        ))
}

/// A force that grows in time, f = (c t, 0), and a record of the stages seen.
struct Ramp {
    c: f64,
    stages: Arc<Mutex<Vec<(u64, Stage)>>>,
}

impl StepHooks<DVec2> for Ramp {
    fn has_body_force(&self) -> bool {
        true
    }
    fn body_force(&self, t: f64, _i: usize, _r: DVec2) -> DVec2 {
        DVec2::new(self.c * t, 0.0)
    }
    fn after_stage(&mut self, view: &StageView<'_, DVec2>) {
        self.stages
            .lock()
            .expect("not poisoned")
            .push((view.step, view.stage));
    }
}

#[test]
fn a_body_force_hook_accelerates_the_fluid_and_stages_are_reported_in_order() {
    let stages = Arc::new(Mutex::new(Vec::new()));
    let mut sim = lone_particle(DVec2::ZERO)
        .hooks(Ramp {
            c: 2.0,
            stages: stages.clone(),
        })
        .build()
        .expect("valid");
    let n = 200;
    for _ in 0..n {
        sim.step().expect("step");
    }
    // The explicit stage adds f(tₙ) Δt with tₙ the time at the start of step n: the
    // velocity is the left Riemann sum of c t, c Δt² n(n − 1)/2, and the position the
    // sum of the velocities after each step times Δt (semi-implicit Euler).
    let (dt, c) = (1e-3, 2.0);
    let u = c * dt * dt * (n * (n - 1)) as f64 / 2.0;
    let x: f64 = (1..=n)
        .map(|k| c * dt * dt * (k * (k - 1)) as f64 / 2.0 * dt)
        .sum();
    let p = sim.positions()[0];
    assert_relative_eq!(sim.velocities()[0].x, u, max_relative = 1e-12);
    assert_relative_eq!(p.x - 0.005, x, max_relative = 1e-9);
    assert_eq!(sim.velocities()[0].y, 0.0);
    // Five stages per step, in the order of the algorithm.
    let seen = stages.lock().expect("not poisoned");
    assert_eq!(seen.len(), 5 * n);
    let order = [
        Stage::Explicit,
        Stage::NumberDensity,
        Stage::Pressure,
        Stage::Correction,
        Stage::Committed,
    ];
    for (k, &(step, stage)) in seen.iter().enumerate() {
        assert_eq!(step, (k / 5 + 1) as u64);
        assert_eq!(stage, order[k % 5]);
    }
}

#[test]
fn fluid_velocities_set_by_hand_move_the_fluid_and_set_the_time_step() {
    let mut sim = lone_particle(DVec2::ZERO)
        .parameters(Parameters {
            l0: 0.01,
            gravity: DVec2::ZERO,
            ..Parameters::default()
        })
        .build()
        .expect("valid");
    sim.fluid_velocities_mut()[0] = DVec2::new(0.0, 4.0);
    let info = sim.step().expect("step");
    // Courant: Δt = C l0 / |u| = 0.2 × 0.01 / 4.
    assert_relative_eq!(info.dt, 0.2 * 0.01 / 4.0, max_relative = 1e-12);
    assert_relative_eq!(
        sim.positions()[0].y - 0.005,
        4.0 * info.dt,
        max_relative = 1e-12
    );
    // A non-finite value set by hand is refused by the next step, before it runs.
    sim.fluid_positions_mut()[0].x = f64::NAN;
    let steps = sim.steps();
    let e = sim.step().expect_err("NaN position");
    assert!(
        matches!(
            e,
            mps::StepError::NonFinite {
                particle: 0,
                quantity: "position",
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(sim.steps(), steps);
}

#[test]
fn probes_are_read_by_name() {
    let l0 = 0.02;
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(0.2, 0.1)))
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(0.4, 0.3), 3.0 * l0))
        .probe(Probe::pressure("bottom", DVec2::new(0.1, 0.5 * l0)))
        .probe(Probe::velocity("u", DVec2::new(0.1, 0.05), 0.03))
        .build()
        .expect("valid");
    sim.run_until(0.02).expect("runs");
    let all = sim.probe_values().to_vec();
    assert_eq!(sim.probe("bottom"), Some(&all[..1]));
    assert_eq!(sim.probe("u"), Some(&all[1..3]));
    assert_eq!(sim.probe("missing"), None);
    assert!(sim.probe("bottom").expect("probe")[0] > 0.0);
}
