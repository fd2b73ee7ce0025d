//! Scenes built from shapes: a user-defined shape from outside the crate, and the
//! hydrostatic force on an obstacle against ½ ρ g H² W.

use approx::assert_relative_eq;
use glam::{DVec2, DVec3};
use mps::geometry::{Aabb, BoxShape, Shape, Tank};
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
        let b = mps::geometry::BoxShape::new(self.bounds.min, self.bounds.max);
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
    // one spacing of it.
    let n = DVec3::new(-0.25, 0.0, 1.0).normalize();
    for (i, p) in sim.positions().iter().enumerate() {
        let d = p.dot(n);
        match sim.kind(i) {
            ParticleKind::Fluid => assert!(
                d >= 0.5 * l0 * (1.0 - 1e-6),
                "fluid at {p} is {d} from the plane"
            ),
            ParticleKind::Wall => assert!(
                (-l0..=0.0).contains(&d),
                "wall at {p} is {d} from the plane"
            ),
            ParticleKind::Dummy => assert!(d < -l0 + 1e-12 && d > -3.0 * l0 - 1e-12),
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
