//! The pressure solvers on the systems of real runs: the multigrid-preconditioned CG
//! against sparse Cholesky, the symmetry and definiteness of the multigrid cycle, a
//! user-defined preconditioner, and bit-identical results on 1 and 2 threads.
//!
//! The systems are captured through the public API: a [`LinearSolver`] of the test's own
//! records every system the simulation hands it and solves it with Cholesky.

use approx::assert_abs_diff_eq;
use glam::{DVec2, DVec3};
use mps::cases::KO_COLUMN;
use mps::pressure::incompressibility::PressureSystem;
use mps::pressure::solver::{
    CgParams, Cholesky, ConjugateGradient, Cycle, LinearSolver, Multigrid, MultigridParams,
    Preconditioner, SolveFailure, SolveReport,
};
use mps::scene::geometry::{Ball, BoxShape, Difference, Tank};
use mps::{Collision, CollisionStage, Parameters, PressureSource, Simulation, Vector};
use std::sync::{Arc, Mutex};

/// Recorded systems with their Cholesky solution.
type Recorded = Vec<(PressureSystem, Vec<f64>)>;

/// Solves with Cholesky and keeps a copy of every `every`-th system and its solution.
struct Recorder {
    inner: Cholesky,
    every: usize,
    calls: usize,
    systems: Arc<Mutex<Recorded>>,
}

impl LinearSolver for Recorder {
    fn solve(&mut self, a: &PressureSystem, x: &mut [f64]) -> Result<SolveReport, SolveFailure> {
        let report = self.inner.solve(a, x)?;
        self.calls += 1;
        if self.calls.is_multiple_of(self.every) {
            self.systems.lock().unwrap().push((a.clone(), x.to_vec()));
        }
        Ok(report)
    }
}

/// Runs `builder` to `t_end` with the recorder and returns the recorded systems.
fn record<V: Vector>(builder: mps::SimulationBuilder<V>, t_end: f64, every: usize) -> Recorded {
    let systems = Arc::new(Mutex::new(Vec::new()));
    let mut sim = builder
        .solver(Recorder {
            inner: Cholesky::default(),
            every,
            calls: 0,
            systems: systems.clone(),
        })
        .build()
        .expect("valid scene");
    sim.run_until(t_end).expect("run");
    let out = systems.lock().unwrap().clone();
    assert!(!out.is_empty());
    out
}

/// The 2D dam break of Koshizuka & Oka at l₀ = L/20 to 0.35 s: the collapse, the run-up
/// on the far wall and its thin, broken jet (a fragmented free surface) at the end.
fn dam_break() -> Recorded {
    record(mps::cases::dam_break_2d(KO_COLUMN / 20.0), 0.35, 100)
}

/// Drops and a block falling apart in a 3D tank: many disconnected fluid pieces.
fn fragments_3d() -> Recorded {
    let l0 = 0.02;
    let mut builder = Simulation::<DVec3>::builder()
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec3::ZERO, DVec3::new(0.4, 0.3, 0.1)))
        .boundary(Tank::new(DVec3::ZERO, DVec3::new(0.4, 0.3, 0.6), 3.0 * l0));
    for k in 0..4 {
        builder = builder.fluid(Ball {
            center: DVec3::new(0.08 + 0.08 * k as f64, 0.15, 0.3 + 0.05 * k as f64),
            radius: 0.03,
        });
    }
    record(builder, 0.2, 50)
}

/// A box filled to the brim and sealed (no free surface: the matrix is definite only
/// through the compressibility α).
fn sealed_box() -> Recorded {
    let (w, h, l0) = (0.2, 0.2, 0.01);
    let inner = BoxShape::new(DVec2::ZERO, DVec2::new(w, h));
    let shell = Difference(
        BoxShape::new(
            DVec2::splat(-4.0 * l0),
            DVec2::new(w + 4.0 * l0, h + 4.0 * l0),
        ),
        inner,
    );
    let builder = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            collision: Some(Collision::at(CollisionStage::Corrected)),
            source: PressureSource::Mixed { relaxation: 0.01 },
            ..Parameters::default()
        })
        .boundary(shell)
        .fluid(inner);
    record(builder, 0.05, 10)
}

/// The pressure of CG with `preconditioner` to 1e-12 agrees with Cholesky's to 1e-7 of
/// the largest pressure, on every recorded system.
fn agrees_with_cholesky(
    name: &str,
    systems: &[(PressureSystem, Vec<f64>)],
    preconditioner: Multigrid,
) {
    let mut cg = ConjugateGradient::new(
        CgParams {
            tolerance: 1e-12,
            max_iterations: 500,
        },
        preconditioner,
    );
    for (system, exact) in systems {
        let scale = exact.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let mut x = vec![0.0; system.unknowns()];
        let report = cg.solve(system, &mut x).expect("converges");
        println!(
            "{name}: {} unknowns, levels {:?}, {} iterations, residual {:.1e}",
            system.unknowns(),
            cg.preconditioner.level_rows(),
            report.iterations,
            report.residual
        );
        assert!(report.residual <= 1e-12 * 1.01);
        for (a, b) in x.iter().zip(exact) {
            assert_abs_diff_eq!(*a, *b, epsilon = 1e-7 * scale);
        }
    }
}

#[test]
fn multigrid_cg_matches_cholesky_2d_dam_break() {
    let systems = dam_break();
    agrees_with_cholesky("dam break", &systems, Multigrid::default());
    // A deep hierarchy (coarsest level at most 8 rows), V-cycle, f32 levels.
    let v = Multigrid::new(MultigridParams {
        cycle: Cycle::V,
        single_precision: true,
        coarse_rows: 8,
        ..MultigridParams::default()
    });
    agrees_with_cholesky("dam break, V-cycle, f32, deep", &systems, v);
}

#[test]
fn multigrid_cg_matches_cholesky_on_3d_fragments() {
    agrees_with_cholesky("3D fragments", &fragments_3d(), Multigrid::default());
}

#[test]
fn multigrid_cg_converges_on_a_sealed_box() {
    let systems = sealed_box();
    agrees_with_cholesky("sealed box", &systems, Multigrid::default());
    // Still few iterations to the default 1e-8, with α the only definite part.
    let mut cg = ConjugateGradient::multigrid();
    for (system, _) in &systems {
        let mut x = vec![0.0; system.unknowns()];
        let report = cg.solve(system, &mut x).expect("converges");
        assert!(report.iterations <= 40, "{} iterations", report.iterations);
    }
}

/// ⟨M⁻¹x, y⟩ = ⟨x, M⁻¹y⟩ to round-off, and ⟨M⁻¹x, x⟩ > 0, for pseudo-random x and y,
/// with and without over-correction (any α > 0 in a V-cycle, α < 2 in a W-cycle).
#[test]
fn multigrid_cycle_is_symmetric_and_positive() {
    let mut systems = dam_break();
    systems.extend(fragments_3d());
    let mut seed = 12345u64;
    let mut random = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for (cycle, single_precision, coarse_scaling) in [
        (Cycle::V, false, 1.0),
        (Cycle::V, true, 1.4),
        (Cycle::V, false, 3.0),
        (Cycle::W, false, 1.0),
        (Cycle::W, true, 1.4),
        (Cycle::W, false, 1.9),
    ] {
        let mut m = Multigrid::new(MultigridParams {
            cycle,
            single_precision,
            coarse_rows: 8,
            coarse_scaling,
            ..MultigridParams::default()
        });
        for (system, _) in &systems {
            let n = system.unknowns();
            m.setup(system).expect("set-up");
            let x: Vec<f64> = (0..n).map(|_| random()).collect();
            let y: Vec<f64> = (0..n).map(|_| random()).collect();
            let (mut mx, mut my) = (vec![0.0; n], vec![0.0; n]);
            m.apply(system, &x, &mut mx);
            m.apply(system, &y, &mut my);
            let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| a * b).sum::<f64>();
            let norm = |a: &[f64]| dot(a, a).sqrt();
            let (a, b) = (dot(&mx, &y), dot(&x, &my));
            let scale = norm(&mx) * norm(&y);
            assert!(
                (a - b).abs() <= 1e-12 * scale,
                "{cycle:?}, alpha {coarse_scaling}: <Mx,y> = {a}, <x,My> = {b}"
            );
            assert!(
                dot(&mx, &x) > 0.0,
                "{cycle:?}, alpha {coarse_scaling}: <Mx,x> <= 0"
            );
        }
    }
}

/// The multigrid solve gives the same bits on 1 and on 2 threads.
#[test]
fn multigrid_cg_is_bit_identical_on_one_and_two_threads() {
    let systems = fragments_3d();
    let (system, _) = systems.last().expect("one system");
    let solve = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(|| {
            let mut cg = ConjugateGradient::multigrid();
            let mut x = vec![0.0; system.unknowns()];
            let report = cg.solve(system, &mut x).expect("converges");
            (x, report.iterations, report.residual)
        })
    };
    let (one, two) = (solve(1), solve(2));
    assert_eq!(one.1, two.1);
    assert_eq!(one.2.to_bits(), two.2.to_bits());
    assert!(
        one.0
            .iter()
            .zip(&two.0)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
}

/// A preconditioner written outside the crate: symmetric Gauss–Seidel (forward then
/// backward sweep, M = (D + L) D⁻¹ (D + U)), from the system's public compressed rows.
#[derive(Default)]
struct SymmetricGaussSeidel {
    diag: Vec<f64>,
}

impl Preconditioner for SymmetricGaussSeidel {
    fn setup(&mut self, system: &PressureSystem) -> Result<(), SolveFailure> {
        self.diag = system.diagonal().to_vec();
        Ok(())
    }
    fn apply(&mut self, a: &PressureSystem, r: &[f64], z: &mut [f64]) {
        let (offsets, cols, vals) = (a.offsets(), a.columns(), a.values());
        let n = r.len();
        z.iter_mut().for_each(|v| *v = 0.0);
        // (D + L) y = r
        for i in 0..n {
            let mut s = r[i];
            for e in offsets[i]..offsets[i + 1] {
                let j = cols[e] as usize;
                if j < i {
                    s -= vals[e] * z[j];
                }
            }
            z[i] = s / self.diag[i];
        }
        // (D + U) z = D y
        for i in (0..n).rev() {
            let mut s = self.diag[i] * z[i];
            for e in offsets[i]..offsets[i + 1] {
                let j = cols[e] as usize;
                if j > i {
                    s -= vals[e] * z[j];
                }
            }
            z[i] = s / self.diag[i];
        }
    }
}

/// A user's preconditioner drives a whole run through the builder, and the run follows
/// the default solver's to the solver tolerance.
#[test]
fn user_defined_preconditioner_runs_a_simulation() {
    let l0 = 0.02;
    let scene = || {
        Simulation::<DVec2>::builder()
            .parameters(Parameters {
                l0,
                ..Parameters::default()
            })
            .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(0.2, 0.4)))
            .boundary(Tank::new(DVec2::ZERO, DVec2::new(0.6, 0.5), 4.0 * l0))
    };
    let cg = CgParams {
        tolerance: 1e-10,
        max_iterations: 2000,
    };
    let mut user = scene()
        .solver(ConjugateGradient::new(cg, SymmetricGaussSeidel::default()))
        .build()
        .expect("valid");
    let mut default = scene()
        .solver(ConjugateGradient::new(cg, Multigrid::default()))
        .build()
        .expect("valid");
    let mut iterations = 0;
    for _ in 0..20 {
        iterations += user.step().expect("step").iterations;
        default.step().expect("step");
    }
    assert!(iterations > 0);
    let scale = default
        .pressures()
        .iter()
        .fold(0.0f64, |a, b| a.max(b.abs()));
    assert!(scale > 100.0);
    for (a, b) in user.pressures().iter().zip(default.pressures()) {
        assert_abs_diff_eq!(*a, *b, epsilon = 1e-5 * scale);
    }
}

/// `Simulation::pressure_system` is the system the step solved: solving a copy of it with
/// Cholesky gives the run's pressures on every row (negative values cut at zero, as the
/// step does for water that reaches a free surface).
#[test]
fn pressure_system_is_the_system_the_step_solved() {
    let mut sim = mps::cases::dam_break_2d(KO_COLUMN / 10.0)
        .solver(Cholesky::default())
        .build()
        .expect("valid scene");
    assert_eq!(sim.pressure_system().unknowns(), 0, "empty before a step");
    for _ in 0..30 {
        sim.step().expect("step");
    }
    let system = sim.pressure_system().clone();
    assert!(system.unknowns() > sim.fluid_count());
    let mut x = vec![0.0; system.unknowns()];
    Cholesky::default().solve(&system, &mut x).expect("solves");
    let scale = x.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    assert!(scale > 0.0);
    for (r, p) in x.iter().enumerate() {
        assert_abs_diff_eq!(
            p.max(0.0),
            sim.pressures()[system.particle(r)],
            epsilon = 1e-9 * scale
        );
    }
}

/// A user's solver that returns a solution it did not reach as converged is caught: the
/// step recomputes the residual of a solver that does not verify its own, refuses one
/// more than ten times the reported residual (and above 10⁻⁶), and reports the
/// recomputed one for a solver that tells the truth but leaves the residual at 0.
#[test]
fn a_solver_that_misreports_its_residual_is_caught() {
    /// Solves with Cholesky, then spoils the solution by `spoil` (relative), and reports
    /// a residual of 0.
    struct Spoiling {
        inner: Cholesky,
        spoil: f64,
    }
    impl LinearSolver for Spoiling {
        fn solve(
            &mut self,
            a: &PressureSystem,
            x: &mut [f64],
        ) -> Result<SolveReport, SolveFailure> {
            self.inner.solve(a, x)?;
            x.iter_mut().for_each(|p| *p *= 1.0 - self.spoil);
            Ok(SolveReport::default())
        }
    }
    let scene = |spoil: f64| {
        mps::cases::dam_break_2d(KO_COLUMN / 10.0)
            .solver(Spoiling {
                inner: Cholesky::default(),
                spoil,
            })
            .build()
            .expect("valid scene")
    };
    // Zeros returned as converged (spoiled by 100%): the step fails before any pressure
    // is set, naming the two residuals.
    let mut liar = scene(1.0);
    match liar.step() {
        Err(mps::StepError::PressureSolveFailed {
            step: 1,
            source: SolveFailure::MisreportedResidual { reported, actual },
            ..
        }) => {
            assert_eq!(reported, 0.0);
            assert_abs_diff_eq!(actual, 1.0, epsilon = 1e-9);
        }
        other => panic!("expected a misreported residual, got {other:?}"),
    }
    assert!(liar.pressures().iter().all(|&p| p == 0.0));
    // Off by 1e-3 relative: refused too.
    assert!(matches!(
        scene(1e-3).step(),
        Err(mps::StepError::PressureSolveFailed {
            source: SolveFailure::MisreportedResidual { .. },
            ..
        })
    ));
    // Exact but reported as 0: runs, and the step reports the recomputed residual.
    let mut honest = scene(0.0);
    for _ in 0..5 {
        let info = honest.step().expect("step");
        assert!(info.residual < 1e-10, "{}", info.residual);
    }
}
