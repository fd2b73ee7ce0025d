//! Water on a frictionless slope: the wall exerts only normal forces, so the mean velocity
//! of any body of water on it grows down the slope at exactly g sin β.

use glam::DVec2;
use mps::scene::geometry::{Aabb, BoxShape, Conforming, Rotated, Shape};
use mps::{Parameters, Simulation};

/// Releases a block of water on a 1 : `cot` slope (a conforming wall, or the scene
/// lattice's staircase) and returns the acceleration of its mean velocity down the slope
/// between t = 0.1 and 0.3 s (after the block has settled onto the wall), with g sin β.
fn slide(cot: f64, conforming: bool) -> (f64, f64) {
    let l0 = 0.01;
    let beta = (1.0 / cot).atan();
    let down = -DVec2::new(beta.cos(), beta.sin());
    let slab = BoxShape::new(DVec2::new(0.0, -4.0 * l0), DVec2::new(1.5, 0.0));
    let beach: Box<dyn Shape<DVec2>> = if conforming {
        Box::new(Conforming(Rotated::planar(slab, DVec2::ZERO, beta)))
    } else {
        Box::new(Rotated::planar(slab, DVec2::ZERO, beta))
    };
    // The block: 0.2 m along the slope, 0.05 m thick, its lower end 0.8 m up the slope.
    let block = Rotated::planar(
        BoxShape::new(DVec2::new(0.8, 0.0), DVec2::new(1.0, 0.05)),
        DVec2::ZERO,
        beta,
    );
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .boundary(beach)
        .fluid(block)
        .domain(Aabb::new(DVec2::new(-0.2, -0.3), DVec2::new(1.6, 0.6)))
        .build()
        .expect("slope scene");
    let nf = sim.fluid_count();
    let mean_speed = |sim: &mut Simulation<DVec2>, t: f64| {
        while sim.time() < t {
            sim.step().expect("step");
        }
        let u = sim.velocities()[..nf].iter().copied().sum::<DVec2>() / nf as f64;
        (sim.time(), u.dot(down))
    };
    let (t1, u1) = mean_speed(&mut sim, 0.1);
    let (t2, u2) = mean_speed(&mut sim, 0.3);
    assert_eq!(sim.fluid_count(), nf);
    ((u2 - u1) / (t2 - t1), 9.81 * beta.sin())
}

/// On a conforming wall (particles in layers parallel to the slope) the block
/// accelerates at g sin β within 3% (measured +0.7% on a 1:5 slope at l₀ = 0.01 m): the
/// pressure pushes along the normal, and what is left tangentially is the roughness of
/// the meeting of the fluid's lattice and the wall's turned one. On the scene lattice's
/// staircase (steps of l₀ every 5 l₀) it is printed, not asserted: about half of
/// g sin β, the friction that keeps a run-up low (docs/validation.md).
#[test]
fn water_slides_down_a_frictionless_slope_at_g_sin_beta() {
    let (conforming, exact) = slide(5.0, true);
    let (staircase, _) = slide(5.0, false);
    eprintln!(
        "acceleration down a 1:5 slope: {conforming:.3} m/s² on a conforming wall, {staircase:.3} m/s² on the lattice's staircase, g sin β = {exact:.3} m/s²"
    );
    approx::assert_relative_eq!(conforming, exact, max_relative = 0.03);
}

/// A conforming beach in a tank: its boundary particles lie in layers parallel to the
/// slope (every wall particle of the beach l₀/2 below its surface, to round-off), and no
/// two boundary particles of the scene, the tank's lattice ones and the beach's turned
/// ones, are closer than l₀ (less the 1e-6 l₀ margin of the ownership rule).
#[test]
fn conforming_beach_particles_lie_parallel_to_the_slope_and_keep_l0_apart() {
    let l0 = 0.01;
    let beta = (1.0f64 / 5.0).atan();
    let slab = BoxShape::new(
        DVec2::new(0.3, -4.0 * l0),
        DVec2::new(0.3 + 0.2 / beta.sin(), 0.0),
    );
    let beach = Conforming(Rotated::planar(slab, DVec2::new(0.3, 0.0), beta));
    let sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .boundary(mps::scene::geometry::Tank::new(
            DVec2::ZERO,
            DVec2::new(1.3, 0.3),
            4.0 * l0,
        ))
        .boundary(beach)
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(1.3, 0.1)))
        .fluid_overlap(mps::FluidOverlap::Remove)
        .build()
        .expect("beach scene");
    let (nf, nw) = (sim.fluid_count(), sim.wall_count());
    let boundary = &sim.positions()[nf..];
    // The beach's wall particles: those off the scene's lattice (i + ½) l₀.
    let on_lattice = |x: f64| ((x / l0).fract().abs() - 0.5).abs() < 1e-6;
    let on_beach: Vec<f64> = sim.positions()[nf..nf + nw]
        .iter()
        .filter(|p| !(on_lattice(p.x) && on_lattice(p.y)))
        .map(|&p| beach.signed_distance(p))
        .collect();
    assert!(
        on_beach.len() > 50,
        "{} beach wall particles",
        on_beach.len()
    );
    for d in &on_beach {
        approx::assert_abs_diff_eq!(*d, -0.5 * l0, epsilon = 1e-9);
    }
    let mut closest = f64::INFINITY;
    for (k, p) in boundary.iter().enumerate() {
        for q in &boundary[k + 1..] {
            closest = closest.min(p.distance(*q));
        }
    }
    assert!(
        closest >= l0 * (1.0 - 1e-6),
        "closest boundary pair {closest} m"
    );
}

/// A turned shape whose frame is not a rotation (here a stretch) is rejected at `build()`
/// with the shape's error, naming the field, conforming or not, and so is a user's shape
/// whose fill frame stretches: its signed distance would not be a distance, its lattice
/// not of spacing l₀ (a plain `Rotated` and a user's frame were accepted before).
#[test]
fn a_turned_shape_with_a_stretched_frame_is_rejected() {
    let mut turned = Rotated::planar(
        BoxShape::new(DVec2::new(0.0, -0.04), DVec2::new(1.0, 0.0)),
        DVec2::ZERO,
        0.2,
    );
    turned.rotation[0][0] *= 1.5;
    let build = |solid: Box<dyn Shape<DVec2>>| {
        Simulation::<DVec2>::builder()
            .boundary(solid)
            .fluid(BoxShape::new(DVec2::new(0.2, 0.1), DVec2::new(0.4, 0.2)))
            .domain(Aabb::new(DVec2::new(-0.5, -0.5), DVec2::new(1.5, 1.0)))
            .build()
            .map(|_| ())
            .expect_err("a stretched frame is not a rotation")
    };
    // A user's shape that names a fill frame of its own, the same stretch.
    struct Stretched(Rotated<BoxShape<DVec2>, DVec2>);
    impl Shape<DVec2> for Stretched {
        fn signed_distance(&self, p: DVec2) -> f64 {
            self.0.shape.signed_distance(p)
        }
        fn bounds(&self) -> Aabb<DVec2> {
            self.0.shape.bounds()
        }
        fn fill_frame(&self) -> Option<mps::scene::geometry::FillFrame<DVec2>> {
            Some(mps::scene::geometry::FillFrame {
                center: self.0.center,
                rotation: self.0.rotation,
            })
        }
    }
    for err in [
        build(Box::new(Conforming(turned))),
        build(Box::new(turned)),
        build(Box::new(Stretched(turned))),
    ] {
        let text = err.to_string();
        assert!(
            matches!(err, mps::BuildError::InvalidShape { .. }) && text.contains("rotation"),
            "{text}"
        );
    }
}
