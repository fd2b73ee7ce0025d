//! Robustness: random parameters and scenes give either a working simulation or a typed
//! error — never a panic, never a non-finite state behind an `Ok` — and runs are
//! bit-identical whatever the number of threads.

use glam::DVec2;
use mps::pressure::solver::{
    CgParams, Cholesky, ConjugateGradient, Identity, LinearSolver, Multigrid,
};
use mps::scene::geometry::{Ball, BoxShape, Tank};
use mps::{
    Collision, CollisionStage, CourantLimits, Parameters, PressureSource, Simulation, TimeStep,
};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// A small deterministic generator (64-bit LCG, Knuth's constants), so that a failing
/// case is reproducible from its index.
struct Lcg(u64, f64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    /// A sensible value in [lo, hi), or with the case's hostility rate a hostile one
    /// (zero, negative, NaN, infinite, huge).
    fn hostile(&mut self, lo: f64, hi: f64) -> f64 {
        if self.next() >= self.1 {
            return self.range(lo, hi);
        }
        match (self.next() * 5.0) as u32 {
            0 => 0.0,
            1 => -self.range(lo, hi),
            2 => f64::NAN,
            3 => f64::INFINITY,
            _ => 1e6 * hi,
        }
    }
}

fn random_case(rng: &mut Lcg) -> Result<Simulation<DVec2>, mps::BuildError> {
    let l0 = rng.hostile(0.008, 0.03);
    let mut p = Parameters::<DVec2> {
        l0,
        density: rng.hostile(500.0, 2000.0),
        gravity: DVec2::new(rng.hostile(-1.0, 1.0), -rng.hostile(5.0, 15.0)),
        viscosity: if rng.next() < 0.3 {
            rng.hostile(1e-6, 1e-2)
        } else {
            0.0
        },
        radius_over_l0: rng.hostile(1.5, 3.5),
        laplacian_radius_over_l0: rng.hostile(1.5, 4.0),
        compressibility: if rng.next() < 0.2 {
            0.0
        } else {
            rng.hostile(1e-10, 1e-8)
        },
        ..Parameters::default()
    };
    p.free_surface.beta = rng.hostile(0.8, 0.99);
    if rng.next() < 0.3 {
        p.free_surface.neighbor_ratio = Some(rng.hostile(0.5, 0.95));
    }
    p.source = match (rng.next() * 3.0) as u32 {
        0 => PressureSource::NumberDensity {
            relaxation: rng.hostile(0.01, 1.0),
        },
        1 => PressureSource::HigherOrder,
        _ => PressureSource::Mixed {
            relaxation: rng.hostile(0.001, 0.2),
        },
    };
    p.time_step = if rng.next() < 0.5 {
        TimeStep::Fixed(rng.hostile(1e-5, 5e-3))
    } else {
        TimeStep::Courant(CourantLimits {
            courant: rng.hostile(0.05, 0.5),
            wave_courant: if rng.next() < 0.25 {
                0.0
            } else {
                rng.hostile(0.05, 1.0)
            },
            max: rng.hostile(1e-4, 2e-3),
        })
    };
    let cg = CgParams {
        tolerance: rng.hostile(1e-10, 1e-3),
        max_iterations: (rng.range(0.0, 300.0)) as usize,
    };
    let solver: Box<dyn LinearSolver> = match (rng.next() * 4.0) as u32 {
        0 => Box::new(Cholesky::default()),
        1 => Box::new(ConjugateGradient::new(cg, Identity)),
        2 => Box::new(ConjugateGradient::new(cg, Multigrid::default())),
        _ => Box::new(ConjugateGradient::multigrid()),
    };
    if rng.next() < 0.5 {
        p.collision = Some(Collision {
            distance_over_l0: rng.hostile(0.2, 0.9),
            restitution: rng.hostile(0.0, 1.0),
            stage: if rng.next() < 0.5 {
                CollisionStage::Corrected
            } else {
                CollisionStage::Predicted
            },
        });
    }
    // The water box lies in the tank when its corners are sensible.
    let (w, h) = (rng.hostile(0.1, 0.4), rng.range(0.1, 0.4));
    let fluid_lo = DVec2::new(rng.range(0.0, 0.4) * w, rng.range(0.0, 0.3) * h);
    let fluid_hi = fluid_lo
        + DVec2::new(
            rng.hostile(0.1, 0.6) * w.abs().min(1.0),
            rng.range(0.1, 0.6) * h,
        );
    let speed = DVec2::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0)) * rng.range(0.0, 2.0);
    // Thick enough for the kernel in most cases, too thin in some.
    let layers = if rng.next() < 0.85 {
        p.max_radius_over_l0().floor() + 1.5
    } else {
        rng.range(0.5, 3.0)
    };
    let thickness = layers * l0.abs().min(0.05);
    let mut b = Simulation::<DVec2>::builder()
        .parameters(p)
        .solver(solver)
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(w, h), thickness))
        .fluid_moving(BoxShape::new(fluid_lo, fluid_hi), speed);
    if rng.next() < 0.3 {
        b = b.fluid(Ball {
            center: DVec2::new(rng.range(0.0, 0.3), rng.range(0.1, 0.5)),
            radius: rng.hostile(0.01, 0.05),
        });
    }
    if rng.next() < 0.5 {
        b = b.fluid_overlap(mps::FluidOverlap::Remove);
    }
    b.build()
}

/// 60 random cases (seeded; a failure names its case index), each built and, when the
/// build succeeds, stepped up to 40 times: every outcome must be `Ok` with a finite state
/// or a typed error, and nothing may panic.
#[test]
fn random_parameters_and_scenes_never_panic() {
    let (mut built, mut stepped_ok, mut step_errors) = (0, 0, 0);
    for case in 0..60u64 {
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            // Even cases are clean (sensible values only), odd ones hostile: each value is
            // hostile with probability 1/10.
            let rate = if case % 2 == 0 { 0.0 } else { 0.1 };
            let mut rng = Lcg(0x9E37_79B9_7F4A_7C15 ^ case, rate);
            let mut sim = match random_case(&mut rng) {
                Ok(sim) => sim,
                Err(e) => {
                    // The message names what was rejected.
                    let message = e.to_string();
                    match &e {
                        mps::BuildError::InvalidParameter { field, .. } => {
                            assert!(message.contains(field), "{message}")
                        }
                        mps::BuildError::InvalidShape { name, .. } => {
                            assert!(message.contains(name.as_str()), "{message}")
                        }
                        _ => {}
                    }
                    if std::env::var("MPS_SHOW_ERRORS").is_ok() {
                        println!("case {case}: {e}");
                    }
                    return (false, 0, false);
                }
            };
            let mut ok_steps = 0;
            for _ in 0..40 {
                match sim.step() {
                    Ok(info) => {
                        ok_steps += 1;
                        assert!(info.dt.is_finite() && info.dt > 0.0);
                        let nf = sim.fluid_count();
                        assert!(sim.positions()[..nf].iter().all(|p| p.is_finite()));
                        assert!(sim.velocities()[..nf].iter().all(|u| u.is_finite()));
                        assert!(sim.pressures().iter().all(|p| p.is_finite()));
                    }
                    Err(e) => {
                        // The error names the step that failed, and the failed step left
                        // the state as it was: still the last good step, still finite.
                        assert_eq!(e.step(), sim.steps() + 1, "{e}");
                        assert!(e.to_string().contains(&format!("step {}", e.step())), "{e}");
                        assert_eq!(sim.steps(), ok_steps as u64);
                        let nf = sim.fluid_count();
                        assert!(sim.positions()[..nf].iter().all(|p| p.is_finite()));
                        assert!(sim.velocities()[..nf].iter().all(|u| u.is_finite()));
                        return (true, ok_steps, true);
                    }
                }
            }
            (true, ok_steps, false)
        }));
        match outcome {
            Ok((b, s, e)) => {
                built += b as usize;
                stepped_ok += s;
                step_errors += e as usize;
            }
            Err(_) => panic!("random case {case} panicked"),
        }
    }
    println!(
        "random cases: {built} of 60 built, {stepped_ok} steps ok, {step_errors} runs stopped by a typed step error"
    );
    // The generator must exercise both outcomes, or the test proves nothing.
    assert!((10..=55).contains(&built), "built {built}");
    assert!(stepped_ok > 100);
}

/// A dam break of 20 000 fluid particles (large enough that the pressure matrix product
/// runs in parallel), 30 steps, with collisions and the fluid re-sorted by cell every 7
/// steps (a parallel sort): the state and the particles' ids must be bit-identical when
/// run twice and when run on 1 and on 2 threads.
#[test]
fn runs_are_bit_identical_across_repeats_and_thread_counts() {
    for stage in [CollisionStage::Corrected, CollisionStage::Predicted] {
        bit_identical_with(stage);
    }
}

/// The runs of `runs_are_bit_identical_across_repeats_and_thread_counts` with the
/// collision correction at `stage`.
fn bit_identical_with(stage: CollisionStage) {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let l = mps::cases::KO_COLUMN;
            let mut sim = mps::cases::dam_break_2d(l / 100.0)
                .parameters(Parameters {
                    l0: l / 100.0,
                    collision: Some(Collision::at(stage)),
                    sort_fluid_every: Some(7),
                    ..Parameters::default()
                })
                .build()
                .unwrap();
            assert!(sim.fluid_count() >= 20_000);
            for _ in 0..30 {
                sim.step().unwrap();
            }
            let bits = |v: &[DVec2]| -> Vec<u64> {
                v.iter()
                    .flat_map(|p| [p.x.to_bits(), p.y.to_bits()])
                    .collect()
            };
            (
                bits(sim.positions()),
                bits(sim.velocities()),
                sim.pressures()
                    .iter()
                    .map(|p| p.to_bits())
                    .collect::<Vec<_>>(),
                sim.fluid_ids().to_vec(),
            )
        })
    };
    let one = run(1);
    let two = run(2);
    let again = run(2);
    assert!(one == two, "1 and 2 threads differ ({stage:?})");
    assert!(two == again, "two runs on 2 threads differ ({stage:?})");
}

/// A fluid particle the user puts inside a wall (`fluid_positions_mut`), at rest, beside
/// the water's second layer, goes back onto the wall's wetted surface before the
/// next step's pressure sees it: the steps run and the particle is in the tank's cavity
/// within a spacing of the wall. Left in the wall until the step's end, where the
/// no-penetration guard runs, its pressure row read the wall's number density, far
/// above n⁰, and the first step ran away (a neighbour at 449 m/s). Put back half a
/// spacing from a fluid particle it makes the pressure that crowding makes (the water
/// around it moves at up to 6.3 m/s in the five steps, which `-- --nocapture` prints;
/// `fluid_positions_mut`).
#[test]
fn a_particle_put_inside_a_wall_goes_back_onto_its_surface() {
    let l0 = 0.02;
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(0.2, 0.2)))
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(0.6, 0.4), 3.0 * l0))
        .build()
        .unwrap();
    // Inside the left wall (x from -0.06 to 0).
    sim.fluid_positions_mut()[3] = DVec2::new(-0.03, 0.05);
    let mut fastest = 0.0f64;
    for _ in 0..5 {
        let info = sim.step().expect("the particle was put back");
        fastest = fastest.max(info.max_speed);
    }
    let p = sim.positions()[3];
    println!("put back at {p:?}; largest speed over the 5 steps {fastest:.2} m/s");
    assert!(p.x >= 0.0 && p.x < l0, "{p:?}");
}
