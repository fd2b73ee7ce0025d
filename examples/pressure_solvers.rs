//! The pressure solvers side by side on the same systems: set-up time, iterations, solve
//! time and the residual reached, for the preconditioners and multigrid settings.
//!
//! `cargo run --release --example pressure_solvers [-- --sizes 3d:47,2d:280 --repeat 3]`
//!
//! Each system is the one solved in the 20th step of a block of water n particles on a
//! side collapsing in a tank twice as long (l₀ = 0.01 m, rₑ = 2.1 l₀)
//! ([`Simulation::pressure_system`]). Every solver solves it `--repeat` times from a zero
//! start and from the 19th step's pressure (a warm start, as in a run), the solvers in
//! turn round after round; the table gives the median wall time of each, and of the warm
//! solves' set-up. `--only default,f32` keeps the configurations whose names contain
//! one of the words.
//!
//! The incomplete Cholesky factorisation IC(0) comes from the faer-precond crate, plugged
//! in through the [`Preconditioner`] trait as any user's own preconditioner would be.

#[path = "common/failure.rs"]
mod failure;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::matrix_free::LinOp;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{MatMut, MatRef, Par};
use glam::{DVec2, DVec3};
use mps::pressure::incompressibility::PressureSystem;
use mps::pressure::solver::{
    CgParams, Cholesky, ConjugateGradient, Cycle, Jacobi, LinearSolver, Multigrid, MultigridParams,
};
use mps::pressure::solver::{Preconditioner, SolveFailure, SolveReport};
use mps::scene::geometry::{BoxShape, Tank};
use mps::{Parameters, Simulation, Vector};
use std::time::Instant;

/// A block of water `n` particles on a side against the end wall of a tank twice as long:
/// the pressure system of its 20th step, the pressure of its 19th on the system's rows
/// (the warm start a run gives the solver), and the fluid count.
fn system<V: Vector>(n: usize) -> (PressureSystem, Vec<f64>, usize) {
    let l0 = 0.01;
    let side = n as f64 * l0;
    let up = V::DIM - 1;
    let tank = V::from_fn(|a| match a {
        0 => 2.0 * side,
        a if a == up => 1.5 * side,
        _ => side,
    });
    let mut sim = Simulation::<V>::builder()
        .parameters(Parameters {
            l0,
            // The systems of docs/performance.md: no collision correction.
            collision: None,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(V::ZERO, V::splat(side)))
        .boundary(Tank::new(V::ZERO, tank, 3.0 * l0))
        .build()
        .expect("valid scene");
    for _ in 0..19 {
        sim.step().expect("warm-up step");
    }
    let before = sim.pressures().to_vec();
    sim.step().expect("20th step");
    let system = sim.pressure_system().clone();
    let warm = (0..system.unknowns())
        .map(|r| before[system.particle(r)])
        .collect();
    (system, warm, sim.fluid_count())
}

/// IC(0) of faer-precond, refactorised every step: M = L Lᵀ with L on the pattern of A's
/// lower triangle.
#[derive(Default)]
struct IncompleteCholesky {
    factor: Option<faer_precond::Ic0<usize, f64>>,
    buffer: Option<MemBuffer>,
    ptr: Vec<usize>,
    idx: Vec<usize>,
    val: Vec<f64>,
}

impl Preconditioner for IncompleteCholesky {
    fn setup(&mut self, a: &PressureSystem) -> Result<(), SolveFailure> {
        // The lower triangle in compressed columns: by symmetry, column j holds row j's
        // entries with column >= j, sorted, diagonal first.
        let n = a.unknowns();
        let (offsets, cols, vals, diag) = (a.offsets(), a.columns(), a.values(), a.diagonal());
        self.ptr.clear();
        self.idx.clear();
        self.val.clear();
        self.ptr.push(0);
        let mut row: Vec<(usize, f64)> = Vec::new();
        for j in 0..n {
            row.clear();
            row.push((j, diag[j]));
            row.extend(
                (offsets[j]..offsets[j + 1])
                    .filter(|&e| cols[e] as usize > j)
                    .map(|e| (cols[e] as usize, vals[e])),
            );
            row.sort_unstable_by_key(|e| e.0);
            self.idx.extend(row.iter().map(|e| e.0));
            self.val.extend(row.iter().map(|e| e.1));
            self.ptr.push(self.idx.len());
        }
        let symbolic = SymbolicSparseColMatRef::new_checked(n, n, &self.ptr, None, &self.idx);
        let factor = faer_precond::Ic0::try_new(SparseColMatRef::new(symbolic, &self.val))
            .map_err(|_| SolveFailure::NotPositiveDefinite)?;
        self.buffer = Some(MemBuffer::new(factor.apply_scratch(1, Par::Seq)));
        self.factor = Some(factor);
        Ok(())
    }

    fn apply(&mut self, _: &PressureSystem, r: &[f64], z: &mut [f64]) {
        let (factor, buffer) = (
            self.factor.as_ref().expect("set up"),
            self.buffer.as_mut().expect("set up"),
        );
        let n = r.len();
        factor.apply(
            MatMut::from_column_major_slice_mut(z, n, 1),
            MatRef::from_column_major_slice(r, n, 1),
            Par::Seq,
            MemStack::new(buffer),
        );
    }
}

fn mg(f: impl FnOnce(&mut MultigridParams)) -> Multigrid {
    let mut p = MultigridParams::default();
    f(&mut p);
    Multigrid::new(p)
}

fn configurations() -> Vec<(&'static str, Box<dyn LinearSolver>)> {
    let cg = CgParams::default();
    vec![
        (
            "cg + jacobi",
            Box::new(ConjugateGradient::new(cg, Jacobi::default())),
        ),
        (
            "cg + IC(0) (faer-precond)",
            Box::new(ConjugateGradient::new(cg, IncompleteCholesky::default())),
        ),
        (
            "cg + multigrid (default: W, nu = 1, omega = 0.8, alpha = 1, f64)",
            Box::new(ConjugateGradient::new(cg, Multigrid::default())),
        ),
        (
            "cg + multigrid, f32 levels",
            Box::new(ConjugateGradient::new(
                cg,
                mg(|p| p.single_precision = true),
            )),
        ),
        (
            "cg + multigrid, V-cycle",
            Box::new(ConjugateGradient::new(cg, mg(|p| p.cycle = Cycle::V))),
        ),
        (
            "cg + multigrid, nu = 2",
            Box::new(ConjugateGradient::new(cg, mg(|p| p.smoothing_steps = 2))),
        ),
        (
            "cg + multigrid, omega = 2/3",
            Box::new(ConjugateGradient::new(cg, mg(|p| p.damping = 2.0 / 3.0))),
        ),
        (
            "cg + multigrid, alpha = 1.2",
            Box::new(ConjugateGradient::new(cg, mg(|p| p.coarse_scaling = 1.2))),
        ),
        (
            "cg + multigrid, alpha = 1.4",
            Box::new(ConjugateGradient::new(cg, mg(|p| p.coarse_scaling = 1.4))),
        ),
        (
            "cg + multigrid, alpha = 1.6",
            Box::new(ConjugateGradient::new(cg, mg(|p| p.coarse_scaling = 1.6))),
        ),
        (
            "cg + multigrid, V-cycle, alpha = 1.4",
            Box::new(ConjugateGradient::new(
                cg,
                mg(|p| {
                    p.cycle = Cycle::V;
                    p.coarse_scaling = 1.4;
                }),
            )),
        ),
        ("cholesky", Box::new(Cholesky::default())),
    ]
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// One solve from `start`: its wall time and report.
fn timed(
    solver: &mut dyn LinearSolver,
    system: &PressureSystem,
    start: &[f64],
) -> (f64, Result<SolveReport, SolveFailure>) {
    let mut x = start.to_vec();
    let t = Instant::now();
    let report = solver.solve(system, &mut x);
    (t.elapsed().as_secs_f64(), report)
}

/// The table of one system. The configurations run in turn, round after round (`repeat`
/// rounds, each solving cold and then warm with every configuration), so that a drift of
/// the machine's speed reaches every configuration alike.
fn study(
    label: &str,
    system: &PressureSystem,
    warm: &[f64],
    fluid: usize,
    repeat: usize,
    only: &[String],
) {
    println!(
        "\n{label}: {fluid} fluid particles, {} unknowns, {} off-diagonal non-zeros",
        system.unknowns(),
        system.off_diagonals()
    );
    println!(
        "| solver | set-up (ms) | cold: iterations | cold: solve (ms) | warm: iterations | warm: solve (ms) | residual |"
    );
    println!("|---|---|---|---|---|---|---|");
    let mut solvers: Vec<_> = configurations()
        .into_iter()
        .filter(|(name, _)| !(*name == "cholesky" && system.unknowns() > 40_000))
        .filter(|(name, _)| only.is_empty() || only.iter().any(|o| name.contains(o.as_str())))
        .collect();
    let zero = vec![0.0; system.unknowns()];
    let mut times = vec![(Vec::new(), Vec::new(), Vec::new()); solvers.len()];
    let mut last = Vec::new();
    for _ in 0..repeat {
        last.clear();
        for ((_, solver), (cold_t, warm_t, setup_t)) in solvers.iter_mut().zip(&mut times) {
            let (t, cold) = timed(solver.as_mut(), system, &zero);
            cold_t.push(t);
            let (t, warm) = timed(solver.as_mut(), system, warm);
            warm_t.push(t);
            setup_t.push(warm.as_ref().map_or(0.0, |w| w.setup_seconds));
            last.push((cold, warm));
        }
    }
    for (((name, _), (cold_t, warm_t, setup_t)), (cold, warm)) in
        solvers.iter().zip(times).zip(last)
    {
        match (cold, warm) {
            (Ok(c), Ok(w)) => println!(
                "| {name} | {:.1} | {} | {:.1} | {} | {:.1} | {:.1e} |",
                median(setup_t) * 1e3,
                c.iterations,
                median(cold_t) * 1e3,
                w.iterations,
                median(warm_t) * 1e3,
                w.residual
            ),
            (c, w) => println!("| {name} | failed: {c:?} / {w:?} |"),
        }
    }
}

/// The pressure solvers on the systems of growing scenes: set-up, iterations and time.
#[derive(clap::Parser)]
struct Options {
    /// Scenes as dim:n, comma-separated (n particles along an edge).
    #[arg(long, value_delimiter = ',', default_values_t = ["3d:22".to_string(), "3d:47".into(), "2d:140".into(), "2d:280".into()])]
    sizes: Vec<String>,
    /// Timed repetitions of each solve (rounds over all the configurations).
    #[arg(long, default_value_t = 3)]
    repeat: usize,
    /// Only the configurations whose names contain one of these, comma-separated (all by
    /// default).
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
}

fn main() -> Result<(), failure::Failure> {
    let Options {
        sizes,
        repeat,
        only,
    } = <Options as clap::Parser>::parse();
    println!("threads: {}", rayon::current_num_threads());
    for s in sizes {
        let (dim, n) = s.split_once(':').ok_or("sizes are dim:n")?;
        let n: usize = n.parse()?;
        let (system, warm, fluid) = match dim {
            "2d" => system::<DVec2>(n),
            "3d" => system::<DVec3>(n),
            other => return Err(format!("unknown dimension {other}").into()),
        };
        study(
            &format!("{dim} block n = {n}"),
            &system,
            &warm,
            fluid,
            repeat,
            &only,
        );
    }
    Ok(())
}
