//! Every `BuildError` and `StepError` variant, provoked.

use glam::DVec2;
use mps::operators::kernel::Kernel;
use mps::pressure::solver::{
    CgParams, Cholesky, ConjugateGradient, Identity, Jacobi, LinearSolver, Multigrid,
    MultigridParams,
};
use mps::scene::geometry::{Aabb, BoxShape, Shape, Tank};
use mps::{
    BuildError, CourantLimits, FluidOverlap, Parameters, PressureSource, Probe, Simulation,
    StepError, TimeStep,
};

const L0: f64 = 0.02;

fn params() -> Parameters<DVec2> {
    Parameters {
        l0: L0,
        ..Parameters::default()
    }
}

fn water() -> BoxShape<DVec2> {
    BoxShape::new(DVec2::ZERO, DVec2::new(0.2, 0.1))
}

fn tank() -> Tank<DVec2> {
    Tank::new(DVec2::ZERO, DVec2::new(0.4, 0.3), 3.0 * L0)
}

/// A scene with default parameters, the given fluid and the given boundary.
fn scene(
    fluid: impl Shape<DVec2> + 'static,
    boundary: impl Shape<DVec2> + 'static,
) -> mps::SimulationBuilder<DVec2> {
    Simulation::<DVec2>::builder()
        .parameters(params())
        .fluid(fluid)
        .boundary(boundary)
}

fn build_with(p: Parameters<DVec2>) -> Result<Simulation<DVec2>, BuildError> {
    build_solved_with(p, ConjugateGradient::multigrid())
}

fn build_solved_with(
    p: Parameters<DVec2>,
    solver: impl LinearSolver + 'static,
) -> Result<Simulation<DVec2>, BuildError> {
    Simulation::<DVec2>::builder()
        .parameters(p)
        .solver(solver)
        .fluid(water())
        .boundary(tank())
        .build()
}

fn invalid_field(p: Parameters<DVec2>) -> (&'static str, f64) {
    match build_with(p) {
        Err(BuildError::InvalidParameter { field, value, .. }) => (field, value),
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("accepted invalid parameters {p:?}"),
    }
}

#[test]
fn invalid_parameters_name_field_and_value() {
    let p = params();
    let retry = |attempts, factor| Parameters {
        retry: Some(mps::Retry { attempts, factor }),
        ..p
    };
    assert_eq!(invalid_field(retry(0, 0.5)), ("retry.attempts", 0.0));
    assert_eq!(invalid_field(retry(2, 1.0)), ("retry.factor", 1.0));
    assert_eq!(invalid_field(retry(2, 0.0)), ("retry.factor", 0.0));
    assert_eq!(
        invalid_field(Parameters {
            sort_fluid_every: Some(0),
            ..p
        }),
        ("sort_fluid_every", 0.0)
    );
    let limit = |speed_limit| Parameters { speed_limit, ..p };
    assert_eq!(
        invalid_field(limit(mps::SpeedLimit::Scene { factor: 0.5 })),
        ("speed_limit.factor", 0.5)
    );
    assert_eq!(
        invalid_field(limit(mps::SpeedLimit::Fixed(-1.0))),
        ("speed_limit", -1.0)
    );
    assert_eq!(invalid_field(Parameters { l0: 0.0, ..p }), ("l0", 0.0));
    assert_eq!(invalid_field(Parameters { l0: -0.01, ..p }), ("l0", -0.01));
    assert_eq!(invalid_field(Parameters { l0: f64::NAN, ..p }).0, "l0");
    assert_eq!(
        invalid_field(Parameters {
            l0: f64::INFINITY,
            ..p
        })
        .0,
        "l0"
    );
    assert_eq!(
        invalid_field(Parameters { density: -1.0, ..p }),
        ("density", -1.0)
    );
    assert_eq!(
        invalid_field(Parameters {
            density: f64::NAN,
            ..p
        })
        .0,
        "density"
    );
    assert_eq!(
        invalid_field(Parameters {
            gravity: DVec2::new(0.0, f64::NAN),
            ..p
        })
        .0,
        "gravity"
    );
    assert_eq!(
        invalid_field(Parameters {
            viscosity: -1e-6,
            ..p
        }),
        ("viscosity", -1e-6)
    );
    assert_eq!(
        invalid_field(Parameters {
            radius_over_l0: 0.5,
            ..p
        }),
        ("radius_over_l0", 0.5)
    );
    // At rₑ = l₀ the kernel w = rₑ/r − 1 is zero at the nearest neighbour: n⁰ = 0.
    assert_eq!(
        invalid_field(Parameters {
            radius_over_l0: 1.0,
            ..p
        }),
        ("radius_over_l0", 1.0)
    );
    assert_eq!(
        invalid_field(Parameters {
            laplacian_radius_over_l0: 0.9,
            ..p
        }),
        ("laplacian_radius_over_l0", 0.9)
    );
    let mut fs = p.free_surface;
    fs.beta = 1.0;
    assert_eq!(
        invalid_field(Parameters {
            free_surface: fs,
            ..p
        }),
        ("free_surface.beta", 1.0)
    );
    fs.beta = 0.0;
    assert_eq!(
        invalid_field(Parameters {
            free_surface: fs,
            ..p
        }),
        ("free_surface.beta", 0.0)
    );
    assert_eq!(
        invalid_field(Parameters {
            source: PressureSource::Mixed { relaxation: 0.0 },
            ..p
        }),
        ("source.relaxation", 0.0)
    );
    assert_eq!(
        invalid_field(Parameters {
            source: PressureSource::Mixed { relaxation: 1.5 },
            ..p
        }),
        ("source.relaxation", 1.5)
    );
    assert_eq!(
        invalid_field(Parameters {
            compressibility: -1.0,
            ..p
        }),
        ("compressibility", -1.0)
    );
    assert_eq!(
        invalid_field(Parameters {
            time_step: TimeStep::Fixed(0.0),
            ..p
        }),
        ("time_step", 0.0)
    );
    assert_eq!(
        invalid_field(Parameters {
            time_step: TimeStep::Fixed(f64::INFINITY),
            ..p
        })
        .0,
        "time_step"
    );
    assert_eq!(
        invalid_field(Parameters {
            time_step: TimeStep::Courant(CourantLimits::new(0.0, 1e-3)),
            ..p
        }),
        ("time_step.courant", 0.0)
    );
    assert_eq!(
        invalid_field(Parameters {
            time_step: TimeStep::Courant(CourantLimits::new(-0.2, 1e-3)),
            ..p
        }),
        ("time_step.courant", -0.2)
    );
    assert_eq!(
        invalid_field(Parameters {
            time_step: TimeStep::Courant(CourantLimits::new(0.2, 0.0)),
            ..p
        }),
        ("time_step.max", 0.0)
    );
    assert_eq!(
        invalid_field(Parameters {
            time_step: TimeStep::Courant(CourantLimits {
                wave_courant: 1.5,
                ..CourantLimits::default()
            }),
            ..p
        }),
        ("time_step.wave_courant", 1.5)
    );
    assert_eq!(
        invalid_field(Parameters {
            time_step: TimeStep::Courant(CourantLimits {
                wave_courant: f64::NAN,
                ..CourantLimits::default()
            }),
            ..p
        })
        .0,
        "time_step.wave_courant"
    );
    let solver_field = |tolerance, max_iterations| {
        let cg = CgParams {
            tolerance,
            max_iterations,
        };
        match build_solved_with(p, ConjugateGradient::new(cg, Jacobi::default())) {
            Err(BuildError::InvalidParameter { field, value, .. }) => (field, value),
            Err(e) => panic!("unexpected error {e}"),
            Ok(_) => panic!("accepted solver settings {cg:?}"),
        }
    };
    assert_eq!(solver_field(0.0, 10), ("solver.tolerance", 0.0));
    assert_eq!(solver_field(f64::NAN, 10).0, "solver.tolerance");
    assert_eq!(solver_field(1.5, 10), ("solver.tolerance", 1.5));
    assert_eq!(solver_field(1e-8, 0), ("solver.max_iterations", 0.0));
    let multigrid_field = |params: MultigridParams| {
        let cg = ConjugateGradient::new(CgParams::default(), Multigrid::new(params));
        match build_solved_with(p, cg) {
            Err(BuildError::InvalidParameter { field, value, .. }) => (field, value),
            Err(e) => panic!("unexpected error {e}"),
            Ok(_) => panic!("accepted multigrid settings {params:?}"),
        }
    };
    let mg = MultigridParams::default();
    assert_eq!(
        multigrid_field(MultigridParams { damping: 1.5, ..mg }),
        ("solver.multigrid.damping", 1.5)
    );
    assert_eq!(
        multigrid_field(MultigridParams {
            smoothing_steps: 0,
            ..mg
        }),
        ("solver.multigrid.smoothing_steps", 0.0)
    );
    assert_eq!(
        multigrid_field(MultigridParams {
            coarse_rows: 0,
            ..mg
        }),
        ("solver.multigrid.coarse_rows", 0.0)
    );
    assert_eq!(
        multigrid_field(MultigridParams {
            coarse_scaling: 2.0,
            ..mg
        }),
        ("solver.multigrid.coarse_scaling", 2.0)
    );
}

#[test]
fn too_few_boundary_layers() {
    let p = Parameters {
        boundary_layers: Some(2),
        ..params()
    };
    assert!(matches!(
        build_with(p),
        Err(BuildError::TooFewBoundaryLayers {
            layers: 2,
            required: 3,
            ..
        })
    ));
    // A tank two particles thick is too thin for rₑ = 2.1 l₀.
    let thin = Tank::new(DVec2::ZERO, DVec2::new(0.4, 0.3), 2.0 * L0);
    let r = scene(water(), thin).build();
    assert!(
        matches!(
            r,
            Err(BuildError::TooFewBoundaryLayers {
                layers: 2,
                required: 3,
                ..
            })
        ),
        "{r:?}"
    );
    // rₑ,lap = 3.1 l₀ needs four.
    let p = Parameters {
        laplacian_radius_over_l0: 3.1,
        ..params()
    };
    assert!(matches!(
        build_with(p),
        Err(BuildError::TooFewBoundaryLayers {
            layers: 3,
            required: 4,
            ..
        })
    ));
}

#[test]
fn boundary_layers_asked_for_must_fit_in_the_walls() {
    // A 3 l0 tank holds the 3 layers rₑ = 2.1 l₀ needs, not the 4 asked for.
    let p = Parameters {
        boundary_layers: Some(4),
        ..params()
    };
    let r = scene(water(), tank()).parameters(p).build();
    match r {
        Err(BuildError::TooFewBoundaryLayers {
            field,
            layers: 3,
            required: 4,
            ..
        }) => assert!(field.contains("boundary_layers = 4"), "{field}"),
        other => panic!("{other:?}"),
    }
    // With 4 l0 walls it builds.
    let thick = Tank::new(DVec2::ZERO, DVec2::new(0.4, 0.3), 4.0 * L0);
    assert!(scene(water(), thick).parameters(p).build().is_ok());
}

#[test]
fn combined_shapes_keep_their_wall_thickness() {
    use mps::scene::geometry::{Ball, Difference, Union};
    let thin = Tank::new(DVec2::ZERO, DVec2::new(0.4, 0.3), 2.0 * L0);
    let post = BoxShape::new(DVec2::new(0.3, 0.0), DVec2::new(0.34, 0.3));
    assert_eq!(Union(thin, post).thickness(), Some(2.0 * L0));
    assert_eq!(Union(post, thin).thickness(), Some(2.0 * L0));
    let ball = Ball {
        center: DVec2::new(0.3, 0.5),
        radius: 0.05,
    };
    assert_eq!(Difference(thin, ball).thickness(), Some(2.0 * L0));
    for r in [
        scene(water(), Union(thin, post)).build(),
        scene(water(), Difference(thin, ball)).build(),
    ] {
        assert!(
            matches!(
                r,
                Err(BuildError::TooFewBoundaryLayers {
                    layers: 2,
                    required: 3,
                    ..
                })
            ),
            "{r:?}"
        );
    }
}

#[test]
fn a_domain_too_large_for_32_bit_cells_is_rejected() {
    use glam::DVec3;
    let l0 = 0.01;
    let r = Simulation::<DVec3>::builder()
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec3::ZERO, DVec3::splat(0.1)))
        .boundary(Tank::new(DVec3::ZERO, DVec3::splat(0.2), 4.0 * l0))
        // 1 km on a side, in cells of 0.021 m: 1.1e14 cells.
        .domain(Aabb::new(DVec3::splat(-500.0), DVec3::splat(500.0)))
        .build();
    assert!(
        matches!(r, Err(BuildError::DomainTooLarge { cell, .. }) if cell == 2.1 * l0),
        "{r:?}"
    );
}

/// The same error for a spacing so small that the shapes' own boxes need more cells than
/// the grid can count, with no domain given: it comes before the filling (which would
/// visit 1.2e13 lattice points of the tank's box here), so the build returns at once.
#[test]
fn a_spacing_too_small_for_the_scene_is_rejected_before_filling() {
    let l0 = 1e-7;
    let r = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .fluid(water())
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(0.4, 0.3), 3.0 * l0))
        .build();
    assert!(
        matches!(r, Err(BuildError::DomainTooLarge { cell, .. }) if cell == 2.1 * l0),
        "{r:?}"
    );
}

/// A domain given with a non-finite or an inverted corner names the field.
#[test]
fn an_invalid_domain_is_rejected() {
    let cases = [
        (Aabb::new(DVec2::new(f64::NAN, 0.0), DVec2::ONE), "domain"),
        (Aabb::new(DVec2::ONE, DVec2::ZERO), "domain (max - min)"),
        (
            Aabb::new(DVec2::ZERO, DVec2::new(1.0, 0.0)),
            "domain (max - min)",
        ),
    ];
    for (domain, name) in cases {
        let r = scene(water(), tank()).domain(domain).build();
        assert!(
            matches!(r, Err(BuildError::InvalidParameter { field, .. }) if field == name),
            "{domain:?}: {r:?}"
        );
    }
}

/// A frame interval that is zero, negative or not finite is rejected at `build()` (it
/// would never move the next frame's time on).
#[test]
fn an_invalid_frame_interval_is_rejected() {
    let dir = std::env::temp_dir().join("mps_errors_frame_interval");
    for interval in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        let r = scene(water(), tank())
            .output(mps::OutputConfig {
                dir: dir.clone(),
                time_series: true,
                frame_interval: Some(interval),
            })
            .build();
        assert!(
            matches!(
                r,
                Err(BuildError::InvalidParameter {
                    field: "output.frame_interval",
                    ..
                })
            ),
            "{interval}: {r:?}"
        );
    }
    assert!(!dir.exists(), "nothing written for a rejected scene");
}

/// `run_until` with an end time that is not finite returns a typed error and takes no
/// step.
#[test]
fn run_until_a_time_that_is_not_finite_is_an_error() {
    let mut sim = scene(water(), tank()).build().unwrap();
    sim.step().unwrap();
    let (t, steps) = (sim.time(), sim.steps());
    for t_end in [f64::NAN, f64::INFINITY] {
        let r = sim.run_until(t_end);
        assert!(
            matches!(r, Err(StepError::InvalidEndTime { step: 2, time, .. }) if time == t),
            "{t_end}: {r:?}"
        );
        assert_eq!((sim.time(), sim.steps()), (t, steps));
    }
}

/// A step Δt that t + Δt rounds to t (here a fixed step of 1e-30 s resumed at t = 1e-3 s)
/// is a typed error, not a `run_until` that never ends; no step is taken.
#[test]
fn a_time_step_that_does_not_advance_the_time_is_an_error() {
    let dir = std::env::temp_dir().join(format!("mps-test-tiny-dt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("state.mpsc");
    let mut sim = scene(water(), tank()).build().unwrap();
    sim.step().unwrap();
    sim.save_checkpoint(&file).unwrap();
    let t = sim.time();
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            time_step: TimeStep::Fixed(1e-30),
            ..params()
        })
        .fluid(water())
        .boundary(tank())
        .resume_from_changed(&file)
        .build()
        .unwrap();
    let r = sim.run_until(2.0 * t);
    assert!(
        matches!(r, Err(StepError::TimeStepTooSmall { step: 2, time, dt }) if time == t && dt == 1e-30),
        "{r:?}"
    );
    assert_eq!((sim.time(), sim.steps()), (t, 1));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Retries that halve Δt until it no longer advances the time (here a solver that always
/// fails, 5000 retries allowed) stop there, well before the attempts run out, and report
/// the failure they were retrying, not `TimeStepTooSmall`; before, they went on at
/// Δt = 0 until the 5000 were spent. Prints how many solves were tried.
#[test]
fn retries_stop_where_the_step_would_not_advance_the_time() {
    use mps::pressure::incompressibility::PressureSystem;
    use mps::pressure::solver::{SolveFailure, SolveReport};
    use std::sync::Arc;
    use std::sync::atomic::{AtomicUsize, Ordering};
    struct Failing(Arc<AtomicUsize>);
    impl LinearSolver for Failing {
        fn solve(
            &mut self,
            _: &PressureSystem,
            _: &mut [f64],
        ) -> Result<SolveReport, SolveFailure> {
            self.0.fetch_add(1, Ordering::Relaxed);
            Err(SolveFailure::NotPositiveDefinite)
        }
    }
    let p = Parameters {
        retry: Some(mps::Retry {
            attempts: 5000,
            factor: 0.5,
        }),
        ..params()
    };
    let calls = Arc::new(AtomicUsize::new(0));
    let mut sim = build_solved_with(p, Failing(calls.clone())).expect("valid");
    let err = sim.step().expect_err("the solver always fails");
    assert!(
        matches!(err, StepError::PressureSolveFailed { step: 1, .. }),
        "{err}"
    );
    assert_eq!((sim.time(), sim.steps()), (0.0, 0));
    let tried = calls.load(Ordering::Relaxed);
    println!("solves tried: {tried} (the first and its retries)");
    assert!(tried < 5001, "{tried} solves: the retries ran out");
}

/// A named obstacle that owns no boundary particle (the tank's left wall named as an
/// obstacle after the tank, which keeps the particles they share) would read a force of
/// zero for ever: `build()` refuses it; named before the tank, the same obstacle owns
/// the wall and carries its wetted faces.
#[test]
fn an_obstacle_without_particles_of_its_own_is_rejected() {
    let wall = || BoxShape::new(DVec2::new(-3.0 * L0, 0.0), DVec2::new(0.0, 0.3));
    let after = scene(water(), tank()).obstacle("left", wall()).build();
    match after {
        Err(e @ BuildError::BodyWithoutParticles { .. }) => {
            let text = e.to_string();
            assert!(
                text.contains("`left`") && text.contains("add this one first"),
                "{text}"
            );
        }
        other => panic!("expected BodyWithoutParticles, got {:?}", other.err()),
    }
    let before = Simulation::<DVec2>::builder()
        .parameters(params())
        .fluid(water())
        .obstacle("left", wall())
        .boundary(tank())
        .build()
        .expect("the obstacle owns the wall");
    assert!(before.obstacle("left").unwrap().face_particles() > 0);
}

#[test]
fn empty_fluid() {
    let r = Simulation::<DVec2>::builder()
        .parameters(params())
        .boundary(tank())
        .build();
    assert!(matches!(r, Err(BuildError::EmptyFluid { shapes: 0, .. })));
    // A box thinner than l0 between lattice points holds no particle.
    let sliver = BoxShape::new(DVec2::new(0.1, 0.1), DVec2::new(0.1 + 0.1 * L0, 0.2));
    let r = scene(sliver, tank()).build();
    assert!(
        matches!(r, Err(BuildError::EmptyFluid { shapes: 1, .. })),
        "{r:?}"
    );
}

#[test]
fn degenerate_shapes() {
    use mps::scene::geometry::ShapeError;
    let inverted = BoxShape::new(DVec2::new(0.2, 0.2), DVec2::new(0.1, 0.3));
    let r = scene(inverted, tank()).build();
    assert!(
        matches!(r, Err(BuildError::InvalidShape { ref name, reason: ShapeError::EmptyBounds { .. } }) if name == "fluid 0"),
        "{r:?}"
    );
    let nan = Tank::new(DVec2::ZERO, DVec2::new(f64::NAN, 0.3), 3.0 * L0);
    let r = scene(water(), nan).build();
    assert!(
        matches!(r, Err(BuildError::InvalidShape { ref name, reason: ShapeError::NonFiniteBounds { .. } }) if name == "boundary 0"),
        "{r:?}"
    );
    let flat = Tank::new(DVec2::ZERO, DVec2::new(0.4, 0.3), -L0);
    let r = scene(water(), flat).build();
    assert!(
        matches!(
            r,
            Err(BuildError::InvalidShape {
                reason: ShapeError::InvalidField {
                    field: "thickness",
                    ..
                },
                ..
            })
        ),
        "{r:?}"
    );
    // The cause is kept for error reporters.
    let e = scene(water(), flat).build().expect_err("invalid");
    let source = std::error::Error::source(&e).expect("a source");
    assert!(source.to_string().contains("thickness"), "{source}");
}

/// A user's shape whose signed distance is NaN somewhere in its bounds (here in the
/// upper half of a block) would lose those points silently; `build()` names the shape
/// and the first such point instead, for an obstacle, a fluid and a floating body alike.
#[test]
fn a_shape_whose_signed_distance_is_nan_is_rejected() {
    use mps::dynamics::Floating;
    use mps::scene::geometry::ShapeError;
    struct HalfNan(BoxShape<DVec2>);
    impl Shape<DVec2> for HalfNan {
        fn signed_distance(&self, p: DVec2) -> f64 {
            if p.y > 0.05 {
                f64::NAN
            } else {
                self.0.signed_distance(p)
            }
        }
        fn bounds(&self) -> Aabb<DVec2> {
            self.0.bounds()
        }
    }
    let block = || HalfNan(BoxShape::new(DVec2::new(0.3, 0.0), DVec2::new(0.36, 0.1)));
    let expect = |r: Result<Simulation<DVec2>, BuildError>, who: &str| match r {
        Err(BuildError::InvalidShape {
            name,
            reason: ShapeError::NanDistance { position },
        }) => {
            assert_eq!(name, who);
            assert!(position[1] > 0.05, "{position:?}");
        }
        other => panic!("{who}: expected NanDistance, got {:?}", other.err()),
    };
    expect(
        scene(water(), tank()).obstacle("block", block()).build(),
        "block",
    );
    expect(scene(water(), tank()).fluid(block()).build(), "fluid 1");
    let floating = scene(water(), tank())
        .floating("box", block(), Floating::Density(500.0))
        .domain(Aabb::new(DVec2::splat(-0.5), DVec2::splat(1.5)));
    expect(floating.build(), "box");
}

#[test]
fn fluid_overlapping_walls_is_rejected_or_removed() {
    let through_wall = BoxShape::new(DVec2::new(-0.06, 0.0), DVec2::new(0.2, 0.1));
    let r = scene(through_wall, tank()).build();
    match r {
        Err(BuildError::FluidOverlapsSolid { count, solid, .. }) => {
            assert_eq!(solid, "boundary 0");
            // x in (−0.06, 0): 3 columns × 5 rows inside the wall layers, and the column
            // at x = 0.01, half a spacing from the wall face, is the first allowed.
            assert_eq!(count, 15);
        }
        other => panic!("{:?}", other.err()),
    }
    let sim = scene(through_wall, tank())
        .fluid_overlap(FluidOverlap::Remove)
        .build()
        .expect("overlap removed");
    assert_eq!(sim.fluid_count(), 10 * 5);
    assert_eq!(sim.removed_fluid(), 15);
}

#[test]
fn fluid_outside_walls() {
    let outside = BoxShape::new(DVec2::new(1.0, 0.0), DVec2::new(1.2, 0.1));
    let r = scene(outside, tank()).build();
    assert!(
        matches!(r, Err(BuildError::FluidOutsideWalls { .. })),
        "{r:?}"
    );
}

#[test]
fn duplicate_names_probes_outside_and_obstacle_with_fluid() {
    let post = BoxShape::new(DVec2::new(0.3, 0.0), DVec2::new(0.34, 0.3));
    let r = scene(water(), tank())
        .obstacle("post", post)
        .obstacle(
            "post",
            BoxShape::new(DVec2::new(0.36, 0.0), DVec2::new(0.38, 0.3)),
        )
        .build();
    assert!(
        matches!(r, Err(BuildError::DuplicateName { ref name }) if name == "post"),
        "{r:?}"
    );
    let r = scene(water(), tank())
        .probe(Probe::pressure("p", DVec2::new(0.1, 0.01)))
        .probe(Probe::velocity("p", DVec2::new(0.1, 0.01), 0.02))
        .build();
    assert!(matches!(r, Err(BuildError::DuplicateName { .. })), "{r:?}");
    let r = scene(water(), tank())
        .probe(Probe::pressure("far", DVec2::new(50.0, 0.0)))
        .build();
    assert!(
        matches!(r, Err(BuildError::ProbeOutsideDomain { ref name, .. }) if name == "far"),
        "{r:?}"
    );
    let r = scene(water(), tank())
        .obstacle(
            "block",
            BoxShape::new(DVec2::new(0.1, 0.0), DVec2::new(0.14, 0.3)),
        )
        .build();
    assert!(
        matches!(r, Err(BuildError::ObstacleContainsFluid { ref name, count: 10 }) if name == "block"),
        "{r:?}"
    );
}

#[test]
fn non_finite_state_is_reported() {
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            time_step: TimeStep::Fixed(10.0),
            ..params()
        })
        .fluid_moving(water(), DVec2::new(1e308, 0.0))
        .boundary(tank())
        .build()
        .expect("valid scene");
    match sim.step() {
        Err(StepError::NonFinite {
            step: 1, particle, ..
        }) => assert!(particle < sim.fluid_count()),
        other => panic!("{other:?}"),
    }
}

#[test]
fn particle_leaving_the_domain_is_reported() {
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            time_step: TimeStep::Fixed(1e-3),
            ..params()
        })
        .fluid_moving(
            BoxShape::new(DVec2::new(0.1, 0.1), DVec2::new(0.14, 0.14)),
            DVec2::new(50.0, 0.0),
        )
        .domain(Aabb::new(DVec2::splat(-0.1), DVec2::splat(0.5)))
        .build()
        .expect("valid scene");
    let err = sim.run_until(1.0).expect_err("must leave");
    match err {
        StepError::ParticleLeftDomain {
            step,
            time,
            particle,
            position,
        } => {
            assert!(step >= 2 && time > 0.0 && particle < sim.fluid_count());
            assert!(position[0] > 0.5);
        }
        other => panic!("{other}"),
    }
}

#[test]
fn pressure_solve_not_converging_is_reported() {
    let cg = CgParams {
        tolerance: 1e-12,
        max_iterations: 1,
    };
    let mut sim = build_solved_with(params(), ConjugateGradient::new(cg, Identity)).expect("valid");
    let err = sim
        .run_until(0.1)
        .expect_err("cannot converge in one iteration");
    match err {
        StepError::PressureNotConverged {
            iterations,
            residual,
            ..
        } => {
            assert_eq!(iterations, 1);
            assert!(residual > 1e-12 && residual.is_finite());
        }
        other => panic!("{other}"),
    }
}

#[test]
fn cluster_without_free_surface_is_singular_without_compressibility() {
    // β so low that no particle counts as surface: the free blob has no Dirichlet particle.
    let mut fs = params().free_surface;
    fs.beta = 0.01;
    let p = Parameters {
        free_surface: fs,
        gravity: DVec2::ZERO,
        compressibility: 0.0,
        ..params()
    };
    let blob = BoxShape::new(DVec2::new(0.1, 0.1), DVec2::new(0.2, 0.2));
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(p)
        .fluid(blob)
        .build()
        .expect("valid");
    match sim.step() {
        Err(StepError::SingularPressureSystem {
            step: 1, particle, ..
        }) => assert!(particle < sim.fluid_count()),
        other => panic!("{other:?}"),
    }
    // With compressibility the same scene solves.
    let p = Parameters {
        compressibility: 1e-8,
        ..p
    };
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(p)
        .fluid(blob)
        .build()
        .expect("valid");
    sim.step().expect("solvable with α > 0");
}

/// A kernel that is negative for the nearest lattice neighbours keeps n⁰ > 0 and λ > 0
/// but makes the pressure matrix indefinite (its checkerboard mode has a negative
/// eigenvalue); faer's factorisation reports it and the step returns an error.
struct Indefinite;
impl Kernel for Indefinite {
    fn weight(&self, r: f64, re: f64) -> f64 {
        if r > 0.0 && r < re {
            if r < 0.57 * re { -0.3 } else { re / r - 1.0 }
        } else {
            0.0
        }
    }
}

#[test]
fn indefinite_pressure_matrix_is_reported() {
    let mut fs = params().free_surface;
    fs.beta = 0.01;
    let p = Parameters {
        free_surface: fs,
        compressibility: 1e-8,
        ..params()
    };
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(p)
        .solver(Cholesky::default())
        .kernel(Indefinite)
        .fluid(BoxShape::new(DVec2::new(0.1, 0.1), DVec2::new(0.5, 0.5)))
        .build()
        .expect("valid");
    let r = sim.step();
    assert!(
        matches!(r, Err(StepError::PressureSolveFailed { step: 1, .. })),
        "{r:?}"
    );
}

/// A floating body that gets no boundary particle (here: placed outside the tank, whose
/// outside is dry) is rejected at build, with its name.
#[test]
fn body_without_particles() {
    use mps::dynamics::Floating;
    let outside = BoxShape::new(DVec2::new(0.6, 0.1), DVec2::new(0.7, 0.2));
    let r = scene(water(), tank())
        .floating("raft", outside, Floating::Density(500.0))
        .domain(Aabb::new(DVec2::splat(-0.2), DVec2::new(1.0, 0.6)))
        .build();
    assert!(
        matches!(r, Err(BuildError::BodyWithoutParticles { ref name }) if name == "raft"),
        "{r:?}"
    );
}

/// A contact friction coefficient that is negative or not finite is rejected at build.
#[test]
fn invalid_contact_friction() {
    for mu in [-0.1, f64::NAN, f64::INFINITY] {
        let r = scene(water(), tank()).contact_friction(mu).build();
        assert!(
            matches!(
                r,
                Err(BuildError::InvalidParameter {
                    field: "contact_friction",
                    ..
                })
            ),
            "{mu}: {r:?}"
        );
    }
}
