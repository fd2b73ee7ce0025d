//! Criterion benches of one 3D step and its hot parts: a water block collapsing in a tank
//! at about 10k and 100k fluid particles, rₑ = 2.1 l₀, CG to 1e-8 with the default
//! (multigrid) preconditioner.
//!
//! `cargo bench --bench step` (all), or `cargo bench --bench step -- 10k` for the small
//! size only. Each size runs three times: with the default solver (`whole_step`), with
//! its multigrid's coarse corrections over-corrected (α = 1.4, `MultigridParams::
//! coarse_scaling`: `whole_step_overcorrected`), and with CG and Jacobi, the default
//! before the multigrid (`whole_step_jacobi`). Each case first runs 20 steps so that the flow, the warm start and the
//! free surface are realistic.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::DVec3;
use mps::pressure::solver::{
    CgParams, ConjugateGradient, LinearSolver, Multigrid, MultigridParams,
};
use mps::scene::geometry::{BoxShape, Tank};
use mps::{Parameters, Simulation, StageTimes};
use std::time::Duration;

/// A cube of water of `n`³ particles against the end wall of a tank twice as long.
fn block(n: usize, solver: Box<dyn LinearSolver>) -> Simulation<DVec3> {
    let l0 = 0.01;
    let side = n as f64 * l0;
    let mut sim = Simulation::<DVec3>::builder()
        .parameters(Parameters {
            l0,
            // The configuration of docs/performance.md's figures: no collision
            // correction (its price is the effects bench's).
            collision: None,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec3::ZERO, DVec3::splat(side)))
        .boundary(Tank::new(
            DVec3::ZERO,
            DVec3::new(2.0 * side, side, 1.5 * side),
            3.0 * l0,
        ))
        .solver(solver)
        .build()
        .expect("valid scene");
    for _ in 0..20 {
        sim.step().expect("warm-up step");
    }
    sim
}

fn benches(c: &mut Criterion) {
    let solvers = || -> [(&str, Box<dyn LinearSolver>); 3] {
        [
            ("", Box::new(ConjugateGradient::multigrid())),
            (
                "_overcorrected",
                Box::new(ConjugateGradient::new(
                    CgParams::default(),
                    Multigrid::new(MultigridParams {
                        coarse_scaling: 1.4,
                        ..MultigridParams::default()
                    }),
                )),
            ),
            ("_jacobi", Box::new(ConjugateGradient::jacobi())),
        ]
    };
    for (label, n) in [("10k", 22usize), ("100k", 47)] {
        for (suffix, solver) in solvers() {
            one(c, label, suffix, block(n, solver));
        }
    }
}

/// Times the whole step of `sim`, then prints its stage breakdown over 10 more steps.
fn one(c: &mut Criterion, label: &str, suffix: &str, mut sim: Simulation<DVec3>) {
    let n = sim.fluid_count();
    let mut group = c.benchmark_group(format!("step_3d_{label}"));
    group.sample_size(10).warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(if n > 30_000 { 20 } else { 5 }));
    let id = format!("whole_step{suffix}");
    group.bench_function(BenchmarkId::new(id, sim.fluid_count()), |b| {
        b.iter(|| sim.step().expect("step"))
    });
    // Per-stage figures from the step's own clock, averaged over 10 steps (sums × 1e3 / 10
    // for milliseconds).
    let mut totals = StageTimes::default();
    let (mut iterations, mut unknowns, mut nonzeros) = (0, 0, 0);
    for _ in 0..10 {
        let info = sim.step().expect("step");
        totals += info.stages;
        iterations += info.iterations;
        unknowns = info.unknowns;
        nonzeros = info.nonzeros;
    }
    println!(
        "{label}{suffix}: fluid {}, total particles {}, stages [ms] explicit {:.2} neighbours {:.2} \
         density+surface {:.2} assembly {:.2} solve {:.2} (set-up {:.2}) correction {:.2} measurement {:.3}; \
         mean CG iterations {:.1}; pressure unknowns {unknowns}, off-diagonal non-zeros {nonzeros}",
        sim.fluid_count(),
        sim.particle_count(),
        totals.explicit * 1e2,
        totals.neighbors * 1e2,
        totals.density * 1e2,
        totals.assembly * 1e2,
        totals.solve * 1e2,
        totals.solver_setup * 1e2,
        totals.correction * 1e2,
        totals.measurement * 1e2,
        iterations as f64 / 10.0
    );
    group.finish();
}

criterion_group!(step, benches);
criterion_main!(step);
