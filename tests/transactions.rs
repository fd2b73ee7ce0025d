//! A step is a transaction: a failed step leaves the state as it was, a numerical failure
//! can be retried with a smaller Δt, water leaving an open scene can be removed, and a
//! runaway flow is stopped with an error that says what to change.

use glam::DVec2;
use mps::pressure::incompressibility::PressureSystem;
use mps::pressure::solver::{LinearSolver, SolveFailure, SolveReport};
use mps::scene::geometry::{BoxShape, Tank};
use mps::{
    ConjugateGradient, Outflow, Parameters, Retry, Simulation, SimulationBuilder, StepError,
    TimeStep,
};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The default solver, made to fail on chosen solves (numbered from 1).
struct Flaky {
    inner: ConjugateGradient,
    calls: Arc<AtomicUsize>,
    fail: fn(usize) -> bool,
}

impl LinearSolver for Flaky {
    fn solve(
        &mut self,
        system: &PressureSystem,
        x: &mut [f64],
    ) -> Result<SolveReport, SolveFailure> {
        let call = self.calls.fetch_add(1, Ordering::SeqCst) + 1;
        if (self.fail)(call) {
            // Leave garbage behind, as a diverging solver would.
            x.iter_mut().for_each(|v| *v = 1e30);
            return Err(SolveFailure::NoConvergence {
                iterations: 1000,
                residual: 1.0,
            });
        }
        self.inner.solve(system, x)
    }
}

fn scene(params: Parameters<DVec2>) -> SimulationBuilder<DVec2> {
    mps::cases::dam_break_2d(0.146 / 12.0).parameters(Parameters {
        l0: 0.146 / 12.0,
        ..params
    })
}

fn flaky(
    params: Parameters<DVec2>,
    fail: fn(usize) -> bool,
) -> (Simulation<DVec2>, Arc<AtomicUsize>) {
    let calls = Arc::new(AtomicUsize::new(0));
    let sim = scene(params)
        .solver(Flaky {
            inner: ConjugateGradient::multigrid(),
            calls: calls.clone(),
            fail,
        })
        .build()
        .expect("valid");
    (sim, calls)
}

/// Every bit of the state a step reads and a user sees.
fn bits(s: &Simulation<DVec2>) -> Vec<u64> {
    s.positions()
        .iter()
        .chain(s.velocities())
        .flat_map(|v| [v.x.to_bits(), v.y.to_bits()])
        .chain(s.pressures().iter().map(|p| p.to_bits()))
        .chain(s.number_densities().iter().map(|n| n.to_bits()))
        .chain(s.free_surface().iter().map(|&f| u64::from(f)))
        .chain([s.time().to_bits(), s.steps()])
        .collect()
}

#[test]
fn a_failed_step_restores_the_state_and_the_run_continues_bit_for_bit() {
    let mut straight = scene(Parameters::default()).build().expect("valid");
    let mut at_10 = Vec::new();
    for k in 1..=20 {
        straight.step().expect("step");
        if k == 10 {
            at_10 = bits(&straight);
        }
    }
    let (mut sim, calls) = flaky(Parameters::default(), |call| call == 11);
    for _ in 0..10 {
        sim.step().expect("step");
    }
    let e = sim.step().expect_err("solve 11 fails");
    assert!(
        matches!(e, StepError::PressureNotConverged { step: 11, .. }),
        "{e}"
    );
    assert!(e.is_numerical());
    assert_eq!(calls.load(Ordering::SeqCst), 11);
    assert!(
        bits(&sim) == at_10,
        "the failed step left the state changed"
    );
    // Stepping again takes step 11 once, not twice: the run joins the uninterrupted one.
    for _ in 0..10 {
        sim.step().expect("step");
    }
    assert!(
        bits(&sim) == bits(&straight),
        "the run diverged after the failure"
    );
}

#[test]
fn a_numerical_failure_is_retried_with_half_the_step_when_asked() {
    let mut straight = scene(Parameters::default()).build().expect("valid");
    for _ in 0..10 {
        straight.step().expect("step");
    }
    let dt = straight.next_dt();
    let retry = Parameters {
        retry: Some(Retry {
            attempts: 2,
            factor: 0.5,
        }),
        ..Parameters::default()
    };
    // Fails once: the retry succeeds with Δt / 2 and says so.
    let (mut sim, calls) = flaky(retry, |call| call == 11);
    for _ in 0..10 {
        assert_eq!(sim.step().expect("step").retries, 0);
    }
    let info = sim.step().expect("the retry succeeds");
    assert_eq!(info.retries, 1);
    assert_eq!(info.dt.to_bits(), (0.5 * dt).to_bits());
    assert_eq!(info.step, 11);
    assert_eq!(calls.load(Ordering::SeqCst), 12);
    assert_eq!(sim.time().to_bits(), (straight.time() + 0.5 * dt).to_bits());

    // Fails from then on: the retries are bounded, the error is the last one, and the
    // state is the one before the step.
    let (mut sim, calls) = flaky(retry, |call| call > 10);
    for _ in 0..10 {
        sim.step().expect("step");
    }
    let before = bits(&sim);
    let e = sim.step().expect_err("every retry fails");
    assert!(
        matches!(e, StepError::PressureNotConverged { step: 11, .. }),
        "{e}"
    );
    assert_eq!(calls.load(Ordering::SeqCst), 10 + 1 + 2);
    assert!(bits(&sim) == before);
}

/// Water poured off the end of a floor into open space, in a domain that ends below it.
fn waterfall(outflow: Outflow) -> SimulationBuilder<DVec2> {
    let l0 = 0.02;
    Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            outflow,
            ..Parameters::default()
        })
        // A shelf 0.6 m long with water 0.2 m deep running off its open right end.
        .fluid_moving(
            BoxShape::new(DVec2::new(0.0, 0.0), DVec2::new(0.3, 0.2)),
            DVec2::new(1.0, 0.0),
        )
        .boundary(BoxShape::new(
            DVec2::new(-4.0 * l0, -4.0 * l0),
            DVec2::new(0.6, 0.0),
        ))
        .boundary(BoxShape::new(
            DVec2::new(-4.0 * l0, 0.0),
            DVec2::new(0.0, 0.4),
        ))
        .domain(mps::scene::geometry::Aabb::new(
            DVec2::new(-0.2, -0.3),
            DVec2::new(1.2, 0.6),
        ))
}

#[test]
fn water_leaving_an_open_scene_is_removed_and_counted() {
    let mut sim = waterfall(Outflow::Remove).build().expect("valid");
    let (fluid, wall) = (sim.fluid_count(), sim.wall_count());
    let mut removed = 0;
    while sim.time() < 0.6 {
        let info = sim.step().expect("outflow is not an error");
        removed += info.left_domain;
    }
    assert!(removed > 0, "no water left the domain");
    assert_eq!(removed, sim.left_domain());
    assert_eq!(sim.fluid_count() + removed, fluid, "particles lost or made");
    assert_eq!(sim.wall_count(), wall);
    let domain = sim.domain();
    assert!(
        sim.positions()[..sim.fluid_count()]
            .iter()
            .all(|p| domain.contains(*p)),
        "a particle outside the domain was kept"
    );

    // The same scene with the default policy fails, and names the particle.
    let mut sim = waterfall(Outflow::Error).build().expect("valid");
    let e = sim.run_until(0.6).expect_err("a particle leaves");
    assert!(matches!(e, StepError::ParticleLeftDomain { .. }), "{e}");
    assert!(e.to_string().contains("Outflow::Remove"), "{e}");
}

/// The dam break of the issue that reported the runaway: water 0.6 × 0.3 m in a tank
/// 1.61 m long and 0.6 m high, l0 = 0.01 m.
fn long_dam_break(params: Parameters<DVec2>) -> SimulationBuilder<DVec2> {
    let l0 = 0.01;
    Simulation::<DVec2>::builder()
        .parameters(Parameters { l0, ..params })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(0.6, 0.3)))
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(1.61, 0.6), 4.0 * l0))
}

#[test]
fn a_blow_up_is_stopped_as_a_runaway_with_advice() {
    // A fixed Δt of 4e-3 s, four times the default cap, and no collision correction:
    // the explicit stage overshoots and the speed grows without bound. Left alone (no
    // speed limit), a particle is thrown through the end wall and leaves the domain (at
    // t = 0.172 s).
    let fixed = Parameters {
        time_step: TimeStep::Fixed(4e-3),
        collision: None,
        ..Parameters::default()
    };
    let mut free = long_dam_break(Parameters {
        speed_limit: mps::SpeedLimit::Off,
        ..fixed
    })
    .build()
    .expect("valid");
    let StepError::ParticleLeftDomain { time: lost, .. } =
        free.run_until(1.0).expect_err("the run blows up")
    else {
        panic!("without a limit the blow-up ends with a particle out of the domain");
    };
    let mut sim = long_dam_break(fixed).build().expect("valid");
    let e = sim.run_until(1.0).expect_err("the run blows up");
    let message = e.to_string();
    let StepError::Runaway {
        time, speed, limit, ..
    } = e
    else {
        panic!("expected a runaway, got {e}");
    };
    // The limit is 4 √(2 g H) for the domain's height H: a fall through the whole domain
    // gives √(2 g H); impact jets exceed the falling water's speed by a small factor.
    let height = sim.domain().size().y;
    approx::assert_relative_eq!(
        limit,
        4.0 * (2.0 * 9.81 * height).sqrt(),
        max_relative = 1e-12
    );
    assert!(speed > limit);
    assert!(time < 0.172, "caught only at t = {time} s");
    assert!(
        time < lost,
        "caught at t = {time} s, after the particle left at {lost} s"
    );
    // The state is the one before the failed step, and the message says what to change.
    assert_eq!(sim.time(), time);
    assert!(message.contains("Parameters::collision"), "{message}");
}

#[test]
fn the_reported_dam_break_runaway_is_caught_in_the_run_up() {
    // Without the collision correction (the defaults of the release that reported it),
    // water thrown over the 0.6 m walls removed. The run-up on the far wall blows up:
    // |u| grows without bound while Δt collapses. With the defaults it holds
    // (tests/stability.rs).
    let mut sim = long_dam_break(Parameters {
        outflow: Outflow::Remove,
        collision: None,
        ..Parameters::default()
    })
    .build()
    .expect("valid");
    let fluid = sim.fluid_count();
    let e = sim.run_until(1.0).expect_err("the run-up blows up");
    let StepError::Runaway { time, .. } = e else {
        panic!("expected a runaway, got {e}");
    };
    // The bore reaches the far wall at about t = 0.35 s; the run-up and its fall last to
    // about 1 s. Every particle is still accounted for when the run is stopped.
    assert!((0.35..1.0).contains(&time), "t = {time} s");
    assert_eq!(sim.fluid_count() + sim.left_domain(), fluid);
}
