//! The price of each opt-in effect (issue: a scene pays only for what it asks for): the
//! whole-step time of one 3D scene — a block of about 20k fluid particles collapsing in a
//! tank past a plate — with nothing extra, with the time step's wave limit left out, then
//! with each effect switched on alone:
//! viscosity (ν = 1e-6 m²/s), the collision correction (on the corrected velocities, and
//! on the predicted state, the default that `Parameters::default()` switches on; the
//! baseline has none), four probes, the plate as a
//! measured obstacle (rather than a plain boundary), a moving plate, particle shifting,
//! the free-surface asymmetry test, the CSV time series, and the CSV with a ParaView
//! frame every step. `cargo bench --bench effects`.

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use mps::dynamics::Kinematics;
use mps::operators::free_surface::Asymmetry;
use mps::scene::geometry::{BoxShape, Tank};
use mps::{
    Collision, CourantLimits, OutputConfig, Parameters, Probe, Shifting, Simulation,
    SimulationBuilder, TimeStep,
};
use std::time::Duration;

const L0: f64 = 0.01;
const SIDE: f64 = 0.27;

fn plate() -> BoxShape<DVec3> {
    BoxShape::new(
        DVec3::new(1.5 * SIDE, 0.3 * SIDE, 0.0),
        DVec3::new(1.5 * SIDE + 3.0 * L0, 0.7 * SIDE, 0.5 * SIDE),
    )
}

fn scene(params: Parameters<DVec3>) -> SimulationBuilder<DVec3> {
    Simulation::<DVec3>::builder()
        .parameters(params)
        .fluid(BoxShape::new(DVec3::ZERO, DVec3::splat(SIDE)))
        .boundary(Tank::new(
            DVec3::ZERO,
            DVec3::new(2.0 * SIDE, SIDE, 1.5 * SIDE),
            3.0 * L0,
        ))
}

fn warmed(builder: SimulationBuilder<DVec3>) -> Simulation<DVec3> {
    let mut sim = builder.build().expect("valid scene");
    for _ in 0..20 {
        sim.step().expect("warm-up step");
    }
    sim
}

fn benches(c: &mut Criterion) {
    let base = Parameters {
        l0: L0,
        // The baseline runs no optional pass: no collision correction either.
        collision: None,
        ..Parameters::default()
    };
    let out = std::env::temp_dir().join("mps-bench-effects");
    let probes = |b: SimulationBuilder<DVec3>| {
        b.probe(Probe::velocity("u", DVec3::new(0.4, 0.13, 0.05), 0.02))
            .probe(Probe::pressure("p", DVec3::new(0.1, 0.13, 0.01)))
            .probe(Probe::water_level("h", DVec3::new(0.3, 0.13, 0.0)))
            .probe(Probe::surge_front("front", 0, 0.5))
    };
    let cases: Vec<(&str, SimulationBuilder<DVec3>)> = vec![
        ("baseline", scene(base).boundary(plate())),
        (
            // The wave limit of the step left out: what finding the water's depth H
            // costs every step (the scene is below the limit, so the steps are alike).
            "no_wave_limit",
            scene(Parameters {
                time_step: TimeStep::Courant(CourantLimits {
                    wave_courant: 0.0,
                    ..CourantLimits::default()
                }),
                ..base
            })
            .boundary(plate()),
        ),
        (
            "viscosity",
            scene(Parameters {
                viscosity: 1e-6,
                ..base
            })
            .boundary(plate()),
        ),
        (
            "collision",
            scene(Parameters {
                collision: Some(Collision::at(mps::CollisionStage::Corrected)),
                ..base
            })
            .boundary(plate()),
        ),
        (
            // The default collision correction, on the predicted state.
            "collision_predicted",
            scene(Parameters {
                collision: Some(Collision::default()),
                ..base
            })
            .boundary(plate()),
        ),
        ("probes", probes(scene(base).boundary(plate()))),
        ("obstacle_force", scene(base).obstacle("plate", plate())),
        (
            // The plate as a moving boundary, swaying ±l₀ along x at 1 Hz: what one
            // moving body costs (placing its particles every step).
            "moving_plate",
            scene(base).moving_boundary(plate(), |t: f64| {
                let w = std::f64::consts::TAU;
                Kinematics::translation(
                    DVec3::new(L0 * (w * t).sin(), 0.0, 0.0),
                    DVec3::new(L0 * w * (w * t).cos(), 0.0, 0.0),
                )
            }),
        ),
        (
            "shifting",
            scene(Parameters {
                shifting: Some(Shifting::default()),
                ..base
            })
            .boundary(plate()),
        ),
        ("asymmetry", {
            let mut p = base;
            p.free_surface.asymmetry = Some(Asymmetry::default());
            scene(p).boundary(plate())
        }),
        (
            "csv_output",
            scene(base).boundary(plate()).output(OutputConfig {
                dir: out.join("csv"),
                time_series: true,
                frame_interval: None,
            }),
        ),
        (
            "csv_and_frames",
            scene(base).boundary(plate()).output(OutputConfig {
                dir: out.join("frames"),
                time_series: true,
                frame_interval: Some(1e-9),
            }),
        ),
    ];
    let mut group = c.benchmark_group("effects_3d_20k");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(6));
    for (name, builder) in cases {
        let mut sim = warmed(builder);
        group.bench_function(name, |b| b.iter(|| sim.step().expect("step")));
    }
    group.finish();
    let _ = std::fs::remove_dir_all(&out);
}

criterion_group!(effects, benches);
criterion_main!(effects);
