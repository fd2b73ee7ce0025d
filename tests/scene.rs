//! Scenes built from shapes: a user-defined shape from outside the crate, and the
//! hydrostatic force on an obstacle against ½ ρ g H² W.

use approx::assert_relative_eq;
use glam::{DVec2, DVec3};
use mps::scene::geometry::{Aabb, BoxShape, Shape, Tank};
use mps::{Parameters, ParticleKind, Simulation, Vector};

/// A user's shape: the half-space under an inclined plane z < z0 + x tan θ, clipped to a
/// box. Implemented here, outside the crate, with the public trait only.
struct InclinedFloor {
    z0: f64,
    slope: f64,
    bounds: Aabb<DVec3>,
}

impl Shape<DVec3> for InclinedFloor {
    fn signed_distance(&self, p: DVec3) -> f64 {
        let n = DVec3::new(-self.slope, 0.0, 1.0).normalize();
        let plane = (p - DVec3::new(0.0, 0.0, self.z0)).dot(n);
        let b = mps::scene::geometry::BoxShape::new(self.bounds.min, self.bounds.max);
        plane.max(b.signed_distance(p))
    }
    fn bounds(&self) -> Aabb<DVec3> {
        self.bounds
    }
    /// Only the inclined face is wetted: no particles along the clipping box's sides.
    fn wet_distance(&self, p: DVec3) -> f64 {
        let n = DVec3::new(-self.slope, 0.0, 1.0).normalize();
        (p - DVec3::new(0.0, 0.0, self.z0)).dot(n)
    }
}

#[test]
fn user_shape_from_another_crate_fills_walls_and_keeps_fluid_above() {
    let l0 = 0.02;
    let floor = InclinedFloor {
        z0: 0.0,
        slope: 0.25,
        bounds: Aabb::new(DVec3::new(-0.1, -0.1, -0.2), DVec3::new(0.5, 0.3, 0.2)),
    };
    let water = BoxShape::new(DVec3::new(0.0, 0.0, 0.05), DVec3::new(0.2, 0.2, 0.2));
    let mut sim = Simulation::<DVec3>::builder()
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .fluid(water)
        .boundary(floor)
        .fluid_overlap(mps::FluidOverlap::Remove)
        .build()
        .expect("valid scene");
    assert!(sim.wall_count() > 0);
    // Every fluid particle is at least l0/2 above the plane; every wall particle is within
    // one spacing below it or less than l0/2 above it (the solid owns those lattice
    // points).
    let n = DVec3::new(-0.25, 0.0, 1.0).normalize();
    for (i, p) in sim.positions().iter().enumerate() {
        let d = p.dot(n);
        match sim.kind(i) {
            ParticleKind::Fluid => assert!(
                d >= 0.5 * l0 * (1.0 - 1e-6),
                "fluid at {p} is {d} from the plane"
            ),
            ParticleKind::Wall => {
                assert!(d > -l0 && d < 0.5 * l0, "wall at {p} is {d} from the plane")
            }
            // Behind the wall layer, down to the three layers rₑ = 2.1 l₀ needs (a point
            // within l₀ of the plane is a dummy when no open lattice point is next to it).
            ParticleKind::Dummy => {
                assert!(d < -0.5 * l0 && d > -3.0 * l0 - 1e-12, "dummy at {d}")
            }
            other => panic!("a scene without bodies has no {other:?} particle"),
        }
    }
    sim.run_until(0.02).expect("runs");
}

/// Still water of depth H against a plate obstacle spanning the tank: the time-averaged
/// horizontal force on the plate is ½ ρ g H² (per metre in 2D; × W in 3D). The tolerance is
/// 5%: the free surface of the particle model sits about l₀/2 below H, which alone makes
/// an error of about l₀/H = 5% at the coarsest resolution used; finer is within 2–3%.
fn plate_force<V: Vector>(
    l0: f64,
    h: f64,
    length: f64,
    width: f64,
    t_settle: f64,
    t_end: f64,
) -> (f64, f64) {
    let up = V::DIM - 1;
    let at = |x: f64, z: f64, y: f64| {
        V::from_fn(|k| {
            if k == 0 {
                x
            } else if k == up {
                z
            } else {
                y
            }
        })
    };
    let thickness = 3.0 * l0;
    let mut sim = Simulation::<V>::builder()
        .parameters(Parameters::<V> {
            l0,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(V::ZERO, at(length, h, width)))
        .boundary(Tank::new(
            V::ZERO,
            at(length + thickness, 2.0 * h, width),
            thickness,
        ))
        .obstacle(
            "plate",
            BoxShape::new(at(length, 0.0, 0.0), at(length + thickness, 2.0 * h, width)),
        )
        .build()
        .expect("valid scene");
    let (mut sum, mut n) = (0.0, 0);
    while sim.time() < t_end {
        sim.step().expect("step");
        if sim.time() > t_settle {
            sum += sim.obstacle("plate").expect("plate").force().get(0);
            n += 1;
        }
    }
    let w = if V::DIM == 3 { width } else { 1.0 };
    (sum / n as f64, 0.5 * 1000.0 * 9.81 * h * h * w)
}

#[test]
fn hydrostatic_force_on_plate_2d() {
    let (f, expected) = plate_force::<DVec2>(0.01, 0.2, 0.3, 0.0, 0.5, 1.5);
    eprintln!("2D plate force {f:.2} N/m, expected {expected:.2} N/m");
    assert_relative_eq!(f, expected, max_relative = 0.05);
}

#[test]
fn hydrostatic_force_on_plate_3d() {
    let (f, expected) = plate_force::<DVec3>(0.01, 0.15, 0.1, 0.1, 0.4, 0.8);
    eprintln!("3D plate force {f:.3} N, expected {expected:.3} N");
    assert_relative_eq!(f, expected, max_relative = 0.05);
}

/// Still water filling a 2D tank whose inner width is 0.3 m + `offset` l₀, so that its
/// right wall lies anywhere between two lattice planes.
fn offset_tank(offset: f64) -> mps::SimulationBuilder<DVec2> {
    let l0 = 0.01;
    let w = 0.3 + offset * l0;
    Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(w, 0.2)))
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(w, 0.4), 4.0 * l0))
        .probe(mps::Probe::pressure("bottom", DVec2::new(0.15, 0.005)))
}

#[test]
fn a_wall_anywhere_between_lattice_planes_leaves_no_gap_and_no_guarding() {
    // Reported: with the wall on a lattice plane (offset 0.5 l0) the lattice point on it
    // went to neither side, the fluid stood 2 l0 from the wall particles, and the guard
    // fired 10 168 times in 1 000 steps of still water. Every lattice point now has one
    // owner (solids own the points within l0/2 of them).
    let l0 = 0.01;
    let mut pressures = Vec::new();
    for k in 0..10 {
        let offset = f64::from(k) / 10.0;
        // Water filled up to an off-lattice wall is accepted by the default policy.
        let mut sim = offset_tank(offset).build().expect("water up to the wall");
        assert_eq!(sim.removed_fluid(), 0);
        // 30 × 20 particles: the fluid lattice does not depend on the offset.
        assert_eq!(sim.fluid_count(), 600, "offset {offset}");
        // The first wall particle right of the last fluid particle of the bottom row is
        // one spacing away.
        let row = |kind: ParticleKind| -> Vec<f64> {
            (0..sim.particle_count())
                .filter(|&i| sim.kind(i) == kind && (sim.positions()[i].y - 0.5 * l0).abs() < 1e-9)
                .map(|i| sim.positions()[i].x)
                .collect()
        };
        let last = row(ParticleKind::Fluid)
            .into_iter()
            .fold(f64::MIN, f64::max);
        let wall = row(ParticleKind::Wall)
            .into_iter()
            .filter(|&x| x > last)
            .fold(f64::MAX, f64::min);
        assert_relative_eq!(wall - last, l0, max_relative = 1e-9);
        // The wall layer's effective surface stands 0 to l0 in front of the tank's: the
        // offset itself at the right wall, 0 at the left wall and the floor (half-way
        // between lattice planes); a corner particle lies farther from the surface, by up
        // to (√2 − 1) l0/2.
        let report = sim.scene_report();
        let (lo, hi) = report.solids[0].surface_shift.expect("wall particles");
        let corner = (2f64.sqrt() - 1.0) * 0.5 * l0;
        assert!(lo >= -corner - 1e-12 && hi < l0, "{lo}..{hi}");
        assert_relative_eq!(hi, offset * l0, epsilon = 1e-12);
        assert_relative_eq!(
            report.fluids[0].extent.expect("filled").size().y,
            0.2,
            max_relative = 1e-9
        );
        let mut guarded = 0;
        let mut mean = 0.0;
        for step in 0..300 {
            guarded += sim.step().expect("still water").guarded;
            if step >= 150 {
                mean += sim.probe_values()[0] / 150.0;
            }
        }
        assert_eq!(guarded, 0, "offset {offset}");
        pressures.push(mean);
    }
    // The same particles give the same bottom pressure; what differs is round-off in the
    // solver's aggregates, which the jitter of still water amplifies (measured spread
    // 0.5% over 1 000 steps). 1% allows for it.
    let (lo, hi) = pressures
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &p| (a.min(p), b.max(p)));
    assert!(hi / lo - 1.0 < 0.01, "{pressures:?}");
}

/// A 2D tank 600 × 300 mm with a column 50 mm wide from its floor to 450 mm, 150 mm
/// above its walls, drawn in the unit `unit` (m): the positions of its particles in
/// metres, the column's as a second list.
fn tall_column_in(unit: f64) -> (Vec<DVec2>, Vec<DVec2>) {
    let mm = |x: f64, y: f64| DVec2::new(x, y) * (1e-3 / unit);
    let l0 = 0.01 / unit;
    let sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            gravity: DVec2::new(0.0, -9.81 / unit),
            ..Parameters::default()
        })
        .fluid(BoxShape::new(mm(0.0, 0.0), mm(200.0, 100.0)))
        .obstacle("column", BoxShape::new(mm(400.0, 0.0), mm(450.0, 450.0)))
        .boundary(Tank::new(mm(0.0, 0.0), mm(600.0, 300.0), 4.0 * l0))
        .build()
        .expect("a column taller than its tank");
    let metres: Vec<DVec2> = sim.positions().iter().map(|&p| p * unit).collect();
    let column = metres
        .iter()
        .enumerate()
        .filter(|&(i, p)| {
            sim.kind(i) != ParticleKind::Fluid && p.x > 0.395 && p.x < 0.455 && p.y > 0.0
        })
        .map(|(_, &p)| p)
        .collect();
    (metres, column)
}

#[test]
fn a_column_above_its_tank_gets_its_boundary_particles_in_any_unit() {
    // Reported: the tank's cavity ended 1 length unit + 2 t above its walls, so that in
    // millimetres the column's boundary particles stopped 1 mm + 2 t above the walls (5
    // above 400 mm where the same scene in metres has 25).
    let (metres, column) = tall_column_in(1.0);
    let (millimetres, column_mm) = tall_column_in(1e-3);
    assert_eq!(metres.len(), millimetres.len());
    for (a, b) in metres.iter().zip(&millimetres) {
        assert!((*a - *b).length() < 1e-9, "{a} against {b}");
    }
    // The column's particles reach its top, 450 mm, in either unit.
    let top = |c: &[DVec2]| c.iter().map(|p| p.y).fold(f64::MIN, f64::max);
    assert_relative_eq!(top(&column), top(&column_mm), max_relative = 1e-9);
    assert!(top(&column) > 0.44, "{}", top(&column));
    let above = |c: &[DVec2]| c.iter().filter(|p| p.y > 0.4).count();
    assert_eq!(above(&column), above(&column_mm));
    assert!(above(&column) >= 25, "{}", above(&column));
}

#[test]
fn a_lattice_origin_moves_the_particles_and_the_report_says_where_the_water_landed() {
    let l0 = 0.01;
    // Water 0.195 m deep: its top lands at 0.19 m on the default lattice, and at 0.195 m
    // with the lattice shifted by half a spacing vertically.
    let scene = || {
        Simulation::<DVec2>::builder()
            .parameters(Parameters {
                l0,
                ..Parameters::default()
            })
            .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(0.3, 0.195)))
            .boundary(Tank::new(DVec2::ZERO, DVec2::new(0.3, 0.4), 4.0 * l0))
    };
    let plain = scene().build().expect("valid");
    let top = |s: &Simulation<DVec2>| s.scene_report().fluids[0].extent.expect("water").max.y;
    assert_relative_eq!(top(&plain), 0.19, max_relative = 1e-9);
    let shifted = scene()
        .lattice_origin(DVec2::new(0.0, 0.5 * l0))
        .build()
        .expect("valid");
    assert_relative_eq!(top(&shifted), 0.195, max_relative = 1e-9);
    assert_relative_eq!(
        shifted.positions()[0].y - plain.positions()[0].y,
        0.5 * l0,
        max_relative = 1e-9
    );
    // The floor now lies on a lattice plane: its wall layer stands l0/2 in front of it,
    // where it stood at the floor's surface before.
    let shift = |s: &Simulation<DVec2>| s.scene_report().solids[0].surface_shift.expect("walls").1;
    assert!(shift(&plain).abs() < 1e-12);
    assert_relative_eq!(shift(&shifted), 0.5 * l0, max_relative = 1e-5);
    let text = shifted.scene_report().to_string();
    assert!(
        text.contains("fluid 0: ") && text.contains("boundary 0: "),
        "{text}"
    );
}

/// The validation cases build and step at spacings too coarse for accuracy (a quick
/// look at a scene): their domains grow with their walls (4 l₀), where a fixed margin
/// left the walls outside the domain at l₀ = 0.15 m (the column) and 0.06 m (the
/// floating box), an error that named a particle and not the spacing.
#[test]
fn the_cases_build_at_coarse_spacings() {
    use mps::cases::{BuoyancyTank, floating_box, tsunami_column};
    for l0 in [0.15, 0.3] {
        let mut sim = tsunami_column(l0, 0.05)
            .build()
            .expect("the column case builds");
        sim.step().expect("and steps");
        assert!(sim.fluid_count() > 0);
    }
    let tank = BuoyancyTank {
        l0: 0.06,
        width: 1.0,
        depth: 0.5,
        side: 0.3,
        height: 0.3,
        density: 500.0,
    };
    let mut sim = floating_box::<DVec2>(tank).build().expect("the box builds");
    sim.step().expect("and steps");
    assert!(sim.fluid_count() > 0);
}
