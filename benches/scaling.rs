//! Scaling of the hot parts with the particle count N, 2D and 3D: neighbour search
//! (binning + lists), number density, pressure assembly, pressure solve and the whole
//! step, each at three sizes spanning 16× in N (about 5k, 20k and 80k fluid particles).
//!
//! The scene is a block of water collapsing in a tank (l₀ = 0.01 m, rₑ = 2.1 l₀, CG to
//! 1e-8 with the multigrid preconditioner); each size first runs 20 steps so that the state is a flowing one.
//! The solve starts from zero every time (a cold solve; in a run the warm start saves
//! part of it). `cargo bench --bench scaling`; the growth exponents in
//! docs/performance.md are least-squares slopes of log t against log N over the three
//! sizes, read from Criterion's estimates.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::{DVec2, DVec3};
use mps::operators::OperatorContext;
use mps::operators::free_surface;
use mps::operators::kernel::StandardKernel;
use mps::operators::neighbors::{CellGrid, NeighborList};
use mps::operators::number_density::number_density;
use mps::pressure::incompressibility::{PoissonCoefficients, PressureSystem};
use mps::pressure::solver::{ConjugateGradient, LinearSolver};
use mps::pressure::source::SourceInput;
use mps::scene::geometry::{BoxShape, Tank};
use mps::{Parameters, Simulation, Vector};
use std::time::Duration;

/// A block of water `n` particles on a side against the end wall of a tank twice as long.
fn block<V: Vector>(n: usize) -> Simulation<V> {
    let l0 = 0.01;
    let side = n as f64 * l0;
    let up = V::DIM - 1;
    let tank = V::from_fn(|a| {
        if a == 0 {
            2.0 * side
        } else if a == up {
            1.5 * side
        } else {
            side
        }
    });
    let mut sim = Simulation::<V>::builder()
        .parameters(Parameters {
            l0,
            // The configuration of docs/performance.md's figures: no collision
            // correction (its price is the effects bench's).
            collision: None,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(V::ZERO, V::splat(side)))
        .boundary(Tank::new(V::ZERO, tank, 3.0 * l0))
        .build()
        .expect("valid scene");
    for _ in 0..20 {
        sim.step().expect("warm-up step");
    }
    sim
}

fn parts<V: Vector>(c: &mut Criterion, dim: &str, sides: [usize; 3]) {
    let mut group = c.benchmark_group(format!("scaling_{dim}"));
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    for n in sides {
        let mut sim = block::<V>(n);
        let nf = sim.fluid_count();
        let rows = nf + sim.wall_count();
        let params = *sim.parameters();
        let (re, re_lap) = sim.radii();
        let positions = sim.positions().to_vec();
        let domain = sim.domain();
        let mut grid = CellGrid::new(domain.min, domain.max, re.max(re_lap)).expect("small grid");
        let mut list = NeighborList::default();
        // Each part runs once outside its bench too, so that a filtered run (`cargo bench
        // --bench scaling -- solve_cold`) finds the inputs of the parts it runs.
        let search = |grid: &mut CellGrid<V>, list: &mut NeighborList| {
            grid.bin(&positions).expect("inside");
            list.rebuild(grid, &positions, rows, &StandardKernel, re, re_lap);
        };
        search(&mut grid, &mut list);
        group.bench_function(BenchmarkId::new("neighbours", nf), |b| {
            b.iter(|| search(&mut grid, &mut list))
        });
        let mut density = Vec::new();
        number_density(&list, &mut density);
        group.bench_function(BenchmarkId::new("number_density", nf), |b| {
            b.iter(|| number_density(&list, &mut density))
        });
        let ctx = OperatorContext::new(
            &positions,
            &list,
            sim.lattice(),
            sim.lattice_laplacian(),
            rows,
        )
        .expect("consistent context");
        let mut surface = Vec::new();
        free_surface::detect(
            &params.free_surface,
            &density,
            &list,
            ctx.lattice().n0,
            ctx.lattice().neighbors,
            &mut surface,
        );
        let dt = sim.next_dt();
        let coeffs = PoissonCoefficients {
            density: params.density,
            dt,
            compressibility: params.compressibility,
            spacing: params.l0,
        };
        let input = SourceInput {
            ctx,
            kernel: &StandardKernel,
            re,
            velocities: sim.velocities(),
            n_star: &density,
            density: params.density,
            dt,
        };
        let assemble = |system: &mut PressureSystem| {
            system.assemble(
                &ctx,
                &surface,
                |i| params.source.evaluate(&input, i),
                |_, nb| nb.w,
                &coeffs,
            )
        };
        let mut system = PressureSystem::default();
        assemble(&mut system);
        group.bench_function(BenchmarkId::new("assembly", nf), |b| {
            b.iter(|| assemble(&mut system))
        });
        let mut solver = ConjugateGradient::multigrid();
        let mut x = vec![0.0; system.unknowns()];
        group.bench_function(BenchmarkId::new("solve_cold", nf), |b| {
            b.iter(|| {
                x.iter_mut().for_each(|v| *v = 0.0);
                solver.solve(&system, &mut x).expect("solve")
            })
        });
        x.iter_mut().for_each(|v| *v = 0.0);
        let report = solver.solve(&system, &mut x).expect("solve");
        println!(
            "{dim} N = {nf}: cold solve {} iterations, residual {:.2e}, levels {:?}",
            report.iterations,
            report.residual,
            solver.preconditioner.level_rows()
        );
        group.bench_function(BenchmarkId::new("whole_step", nf), |b| {
            b.iter(|| sim.step().expect("step"))
        });
    }
    group.finish();
}

fn benches(c: &mut Criterion) {
    parts::<DVec2>(c, "2d", [70, 140, 280]);
    parts::<DVec3>(c, "3d", [17, 27, 43]);
}

criterion_group!(scaling, benches);
criterion_main!(scaling);
