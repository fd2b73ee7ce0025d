//! The shipped shapes' signed distances at points whose distance is known in closed form,
//! their bounds and their validation, 2D and 3D. Tolerance 1e-12 (exact arithmetic up
//! to round-off).

use approx::assert_abs_diff_eq;
use glam::{DVec2, DVec3};
use mps::scene::geometry::{
    Ball, BoxShape, Cylinder, Difference, Scaled, Shape, Tank, Translated, Union,
};

const EPS: f64 = 1e-12;

#[test]
fn box_signed_distance_inside_on_faces_and_at_corners() {
    let b = BoxShape::new(DVec3::ZERO, DVec3::new(2.0, 1.0, 4.0));
    // Inside: minus the distance to the nearest face.
    assert_abs_diff_eq!(
        b.signed_distance(DVec3::new(1.0, 0.5, 2.0)),
        -0.5,
        epsilon = EPS
    );
    assert_abs_diff_eq!(
        b.signed_distance(DVec3::new(0.2, 0.5, 2.0)),
        -0.2,
        epsilon = EPS
    );
    // On a face and straight outside it.
    assert_abs_diff_eq!(
        b.signed_distance(DVec3::new(2.0, 0.5, 1.0)),
        0.0,
        epsilon = EPS
    );
    assert_abs_diff_eq!(
        b.signed_distance(DVec3::new(2.5, 0.5, 1.0)),
        0.5,
        epsilon = EPS
    );
    // Outside a corner: the Euclidean distance to it.
    assert_abs_diff_eq!(
        b.signed_distance(DVec3::new(3.0, 2.0, 6.0)),
        (1.0f64 + 1.0 + 4.0).sqrt(),
        epsilon = EPS
    );
    assert!(b.contains(DVec3::new(1.0, 0.5, 2.0)) && !b.contains(DVec3::new(-0.1, 0.5, 2.0)));
    let bounds = b.bounds();
    assert_eq!(
        (bounds.min, bounds.max),
        (DVec3::ZERO, DVec3::new(2.0, 1.0, 4.0))
    );
    let b2 = BoxShape::new(DVec2::ZERO, DVec2::new(1.0, 1.0));
    assert_abs_diff_eq!(
        b2.signed_distance(DVec2::new(2.0, 2.0)),
        2f64.sqrt(),
        epsilon = EPS
    );
}

#[test]
fn tank_walls_and_wetted_cavity() {
    // Cavity 1 × 0.5 (2D), walls 0.1 thick, open at the top.
    let t = Tank::new(DVec2::ZERO, DVec2::new(1.0, 0.5), 0.1);
    // In the cavity the solid is 0.2 away (nearest: the floor) and the wetted surface too.
    let p = DVec2::new(0.5, 0.2);
    assert_abs_diff_eq!(t.signed_distance(p), 0.2, epsilon = EPS);
    assert_abs_diff_eq!(t.wet_distance(p), 0.2, epsilon = EPS);
    // Inside the floor, 0.04 below the wetted surface and 0.06 above the outer face.
    let q = DVec2::new(0.5, -0.04);
    assert_abs_diff_eq!(t.signed_distance(q), -0.04, epsilon = EPS);
    assert_abs_diff_eq!(t.wet_distance(q), -0.04, epsilon = EPS);
    // Inside the left wall, 0.03 from the cavity.
    assert_abs_diff_eq!(t.wet_distance(DVec2::new(-0.03, 0.3)), -0.03, epsilon = EPS);
    // Outside below the tank: not solid, and not wettable.
    assert!(t.signed_distance(DVec2::new(0.5, -0.3)) > 0.0);
    assert!(t.wet_distance(DVec2::new(0.5, -0.3)) < 0.0);
    // Above the open top the cavity continues without end: no solid there, and at any
    // height the wetted surface is the nearest wall's (or the floor's) distance.
    assert!(t.signed_distance(DVec2::new(0.5, 0.8)) > 0.0);
    for z in [0.8, 1.6, 2.0, 50.0] {
        assert_abs_diff_eq!(t.wet_distance(DVec2::new(0.3, z)), 0.3, epsilon = EPS);
        assert_abs_diff_eq!(t.wet_distance(DVec2::new(-0.05, z)), -0.05, epsilon = EPS);
    }
    assert_eq!(t.thickness(), Some(0.1));
    let b = t.bounds();
    assert_abs_diff_eq!(b.min.x, -0.1, epsilon = EPS);
    assert_abs_diff_eq!(b.min.y, -0.1, epsilon = EPS);
    assert_abs_diff_eq!(b.max.x, 1.1, epsilon = EPS);
}

#[test]
fn vertical_cylinder_radial_axial_and_rim_distances() {
    let c = Cylinder {
        center: DVec3::new(1.0, 1.0, 123.0),
        radius: 0.5,
        bottom: 0.0,
        top: 2.0,
    };
    // On the axis at mid-height: the side is 0.5 away, the caps 1.0.
    assert_abs_diff_eq!(
        c.signed_distance(DVec3::new(1.0, 1.0, 1.0)),
        -0.5,
        epsilon = EPS
    );
    // Radially outside at mid-height.
    assert_abs_diff_eq!(
        c.signed_distance(DVec3::new(2.0, 1.0, 1.0)),
        0.5,
        epsilon = EPS
    );
    // Above the top cap on the axis.
    assert_abs_diff_eq!(
        c.signed_distance(DVec3::new(1.0, 1.0, 2.3)),
        0.3,
        epsilon = EPS
    );
    // Outside the rim: 0.3 radially and 0.4 above → 0.5.
    assert_abs_diff_eq!(
        c.signed_distance(DVec3::new(1.8, 1.0, 2.4)),
        0.5,
        epsilon = EPS
    );
    // In 2D a vertical strip of half-width 0.5.
    let s = Cylinder {
        center: DVec2::new(1.0, 0.0),
        radius: 0.5,
        bottom: 0.0,
        top: 1.0,
    };
    assert_abs_diff_eq!(s.signed_distance(DVec2::new(1.2, 0.5)), -0.3, epsilon = EPS);
    assert_abs_diff_eq!(s.signed_distance(DVec2::new(0.2, 0.5)), 0.3, epsilon = EPS);
    let b = c.bounds();
    assert_eq!(b.min, DVec3::new(0.5, 0.5, 0.0));
    assert_eq!(b.max, DVec3::new(1.5, 1.5, 2.0));
}

#[test]
fn ball_union_difference_translation() {
    let ball = Ball {
        center: DVec3::new(0.0, 0.0, 1.0),
        radius: 0.5,
    };
    assert_abs_diff_eq!(
        ball.signed_distance(DVec3::new(0.0, 0.0, 1.0)),
        -0.5,
        epsilon = EPS
    );
    assert_abs_diff_eq!(
        ball.signed_distance(DVec3::new(0.0, 2.0, 1.0)),
        1.5,
        epsilon = EPS
    );
    let a = BoxShape::new(DVec2::ZERO, DVec2::new(1.0, 1.0));
    let b = BoxShape::new(DVec2::new(2.0, 0.0), DVec2::new(3.0, 1.0));
    let u = Union(a, b);
    // Between the two boxes: 0.5 from each.
    assert_abs_diff_eq!(u.signed_distance(DVec2::new(1.5, 0.5)), 0.5, epsilon = EPS);
    assert_abs_diff_eq!(u.signed_distance(DVec2::new(2.5, 0.5)), -0.5, epsilon = EPS);
    assert_eq!(u.bounds().max, DVec2::new(3.0, 1.0));
    // A box with a round hole of radius 0.25 at its centre.
    let hole = Ball {
        center: DVec2::new(0.5, 0.5),
        radius: 0.25,
    };
    let d = Difference(a, hole);
    assert_abs_diff_eq!(d.signed_distance(DVec2::new(0.5, 0.5)), 0.25, epsilon = EPS);
    assert_abs_diff_eq!(
        d.signed_distance(DVec2::new(0.5, 0.85)),
        -0.1,
        epsilon = EPS
    );
    let t = Translated(a, DVec2::new(10.0, -1.0));
    assert_abs_diff_eq!(
        t.signed_distance(DVec2::new(10.5, -0.5)),
        -0.5,
        epsilon = EPS
    );
    assert_eq!(t.bounds().min, DVec2::new(10.0, -1.0));
}

#[test]
fn scaled_shapes_are_the_shapes_drawn_at_the_scale() {
    // A tank drawn in millimetres is the tank in metres: distances, wetted side (in and
    // near its walls, where the filling reads it), thickness and bounds.
    let drawn = Tank::new(DVec3::ZERO, DVec3::new(600.0, 300.0, 400.0), 40.0);
    let scaled = Scaled(drawn, 1e-3);
    let metres = Tank::new(DVec3::ZERO, DVec3::new(0.6, 0.3, 0.4), 0.04);
    for p in [
        DVec3::new(0.3, 0.15, 0.2),
        DVec3::new(-0.02, 0.1, 0.1),
        DVec3::new(0.61, 0.31, -0.05),
        DVec3::new(0.62, 0.1, 0.38),
        // High above the walls, where a column taller than the tank stands: the cavity
        // has no top in either unit.
        DVec3::new(0.3, 0.15, 0.5),
        DVec3::new(0.3, 0.12, 2.0),
        DVec3::new(0.64, 0.1, 3.0),
    ] {
        assert_abs_diff_eq!(
            scaled.signed_distance(p),
            metres.signed_distance(p),
            epsilon = EPS
        );
        assert_abs_diff_eq!(
            scaled.wet_distance(p),
            metres.wet_distance(p),
            epsilon = EPS
        );
    }
    assert_abs_diff_eq!(scaled.thickness().unwrap(), 0.04, epsilon = EPS);
    let (a, b) = (scaled.bounds(), metres.bounds());
    assert_abs_diff_eq!((a.min - b.min).length(), 0.0, epsilon = EPS);
    assert_abs_diff_eq!((a.max - b.max).length(), 0.0, epsilon = EPS);
    assert!(scaled.validate().is_ok());
    for factor in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(Scaled(drawn, factor).validate().is_err(), "{factor}");
    }
}

#[test]
fn degenerate_shapes_fail_validation() {
    assert!(
        BoxShape::new(DVec2::ZERO, DVec2::new(0.0, 1.0))
            .validate()
            .is_err()
    );
    assert!(BoxShape::new(DVec2::ONE, DVec2::ZERO).validate().is_err());
    assert!(
        BoxShape::new(DVec2::ZERO, DVec2::new(f64::NAN, 1.0))
            .validate()
            .is_err()
    );
    assert!(
        Ball {
            center: DVec3::ZERO,
            radius: 0.0
        }
        .validate()
        .is_err()
    );
    assert!(
        Cylinder {
            center: DVec3::ZERO,
            radius: -1.0,
            bottom: 0.0,
            top: 1.0
        }
        .validate()
        .is_err()
    );
    assert!(Tank::new(DVec2::ZERO, DVec2::ONE, 0.0).validate().is_err());
    assert!(BoxShape::new(DVec2::ZERO, DVec2::ONE).validate().is_ok());
}

#[test]
fn rotated_and_intersected_shapes_have_exact_distances() {
    use mps::scene::geometry::{Intersection, Rotated};
    use std::f64::consts::FRAC_PI_2;
    // A 0.2 × 0.1 box turned a quarter turn about its centre is the 0.1 × 0.2 box.
    let flat = BoxShape::new(DVec2::new(-0.1, -0.05), DVec2::new(0.1, 0.05));
    let turned = Rotated::planar(flat, DVec2::ZERO, FRAC_PI_2);
    let upright = BoxShape::new(DVec2::new(-0.05, -0.1), DVec2::new(0.05, 0.1));
    let mut seed = 7u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for _ in 0..200 {
        let p = DVec2::new(next(), next()) * 0.6;
        assert_abs_diff_eq!(
            turned.signed_distance(p),
            upright.signed_distance(p),
            epsilon = 1e-12
        );
    }
    let b = turned.bounds();
    assert_abs_diff_eq!(b.min.x, -0.05, epsilon = 1e-12);
    assert_abs_diff_eq!(b.max.y, 0.1, epsilon = 1e-12);
    // In 3D, about the vertical axis through the centre.
    let slab = BoxShape::new(DVec3::new(-0.1, -0.05, 0.0), DVec3::new(0.1, 0.05, 0.3));
    let turned = Rotated::about_axis(slab, DVec3::ZERO, DVec3::Z, FRAC_PI_2);
    let upright = BoxShape::new(DVec3::new(-0.05, -0.1, 0.0), DVec3::new(0.05, 0.1, 0.3));
    for _ in 0..200 {
        let p = DVec3::new(next(), next(), next() + 0.15) * 0.6;
        assert_abs_diff_eq!(
            turned.signed_distance(p),
            upright.signed_distance(p),
            epsilon = 1e-12
        );
    }
    // A square turned by 45° reaches √2 × half its side along the axes.
    let square = BoxShape::new(DVec2::splat(-0.1), DVec2::splat(0.1));
    let diamond = Rotated::planar(square, DVec2::ZERO, std::f64::consts::FRAC_PI_4);
    assert_abs_diff_eq!(
        diamond.signed_distance(DVec2::new(0.1 * 2f64.sqrt(), 0.0)),
        0.0,
        epsilon = 1e-12
    );
    // The lens of two discs: inside both, the larger distance outside.
    let lens = Intersection(
        Ball {
            center: DVec2::new(-0.05, 0.0),
            radius: 0.1,
        },
        Ball {
            center: DVec2::new(0.05, 0.0),
            radius: 0.1,
        },
    );
    assert_abs_diff_eq!(lens.signed_distance(DVec2::ZERO), -0.05, epsilon = 1e-12);
    assert_abs_diff_eq!(
        lens.signed_distance(DVec2::new(0.1, 0.0)),
        0.05,
        epsilon = 1e-12
    );
    assert_abs_diff_eq!(lens.bounds().min.x, -0.05, epsilon = 1e-12);
    assert_abs_diff_eq!(lens.bounds().max.x, 0.05, epsilon = 1e-12);
    // Disjoint shapes intersect in nothing: an error, not an empty scene.
    let apart = Intersection(
        Ball {
            center: DVec2::new(-1.0, 0.0),
            radius: 0.1,
        },
        Ball {
            center: DVec2::new(1.0, 0.0),
            radius: 0.1,
        },
    );
    assert!(matches!(
        apart.validate(),
        Err(mps::scene::geometry::ShapeError::EmptyBounds { .. })
    ));
}
