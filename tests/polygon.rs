//! Shapes from polygons (2D): the signed distance against closed forms (a rectangle, an
//! L-shaped union of two boxes, a regular polygon against its circle, a sloping
//! profile), the particle filling against the built-in box, and typed errors for
//! polygons that have no single inside.

use approx::assert_relative_eq;
use mps::glam::DVec2;
use mps::scene::geometry::{Ball, BoxShape, Shape};
use mps::scene::polygon::{Polygon, PolygonError};

#[path = "common/cloud.rs"]
mod cloud;
use cloud::points;

/// A flat floor at 0 to x = 1 m, then a 1:20 slope to x = 3 m, ground down to -0.1 m.
fn beach() -> Polygon {
    Polygon::profile(
        vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(3.0, 0.1),
        ],
        -0.1,
    )
    .unwrap()
}

#[test]
fn rectangle_polygon_is_the_box_in_either_order_and_fills_its_lattice_points() {
    let (lo, hi) = (DVec2::new(0.1, -0.2), DVec2::new(0.4, 0.1));
    let boxed = BoxShape::new(lo, hi);
    let corners = vec![lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)];
    let mut clockwise = corners.clone();
    clockwise.reverse();
    // The first corner repeated at the end, as surveyed outlines often are.
    let mut closed = corners.clone();
    closed.push(lo);
    for ring in [corners, clockwise, closed] {
        let polygon = Polygon::new(ring).unwrap();
        assert_eq!(polygon.points().len(), 4);
        assert_relative_eq!(polygon.area(), 0.09, max_relative = 1e-12);
        assert_eq!(polygon.bounds(), boxed.bounds());
        // Inside, beyond edges and beyond corners: exact for the box, and for the
        // polygon up to round-off.
        for p in points(lo - DVec2::splat(0.3), hi + DVec2::splat(0.3), 20_000) {
            assert_relative_eq!(
                polygon.signed_distance(p),
                boxed.signed_distance(p),
                epsilon = 1e-12
            );
        }
        assert_eq!(polygon.lattice_points(0.01), boxed.lattice_points(0.01));
    }
}

#[test]
fn concave_polygon_has_the_sign_of_its_union_of_boxes_and_its_distance_outside() {
    // An L: [0, 1] × [0, 0.3] and [0, 0.3] × [0, 1]. Its reflex corner at (0.3, 0.3)
    // is where a face normal alone gives the wrong sign.
    let polygon = Polygon::new(vec![
        DVec2::ZERO,
        DVec2::new(1.0, 0.0),
        DVec2::new(1.0, 0.3),
        DVec2::new(0.3, 0.3),
        DVec2::new(0.3, 1.0),
        DVec2::new(0.0, 1.0),
    ])
    .unwrap();
    let (a, b) = (
        BoxShape::new(DVec2::ZERO, DVec2::new(1.0, 0.3)),
        BoxShape::new(DVec2::ZERO, DVec2::new(0.3, 1.0)),
    );
    assert_relative_eq!(polygon.area(), 0.3 + 0.3 - 0.09, max_relative = 1e-12);
    for p in points(DVec2::splat(-0.3), DVec2::splat(1.3), 40_000) {
        let union = a.signed_distance(p).min(b.signed_distance(p));
        let d = polygon.signed_distance(p);
        assert_eq!(d < 0.0, union < 0.0, "{p}: {d} against {union}");
        if union > 0.0 {
            // Outside a union the smaller distance is exact.
            assert_relative_eq!(d, union, epsilon = 1e-12);
        }
    }
    // Inside, off the reflex corner diagonally: the distance to the corner.
    let p = DVec2::new(0.29, 0.29);
    assert_relative_eq!(
        polygon.signed_distance(p),
        -0.01 * 2f64.sqrt(),
        epsilon = 1e-12
    );
}

#[test]
fn regular_polygon_is_its_circle_to_within_the_sagitta() {
    let (center, radius, n) = (DVec2::new(0.5, 0.4), 0.3, 64);
    let ring: Vec<DVec2> = (0..n)
        .map(|k| {
            let angle = std::f64::consts::TAU * k as f64 / n as f64;
            center + radius * DVec2::new(angle.cos(), angle.sin())
        })
        .collect();
    let polygon = Polygon::new(ring).unwrap();
    let ball = Ball { center, radius };
    // The polygon lies between the circle and the circle shrunk by its sagitta.
    let sagitta = radius * (1.0 - (std::f64::consts::PI / n as f64).cos());
    for p in points(
        center - DVec2::splat(0.5),
        center + DVec2::splat(0.5),
        20_000,
    ) {
        let (d, exact) = (polygon.signed_distance(p), ball.signed_distance(p));
        assert!(
            d >= exact - 1e-12 && d <= exact + sagitta + 1e-12,
            "{p}: {d} {exact}"
        );
    }
    let area = 0.5 * n as f64 * radius * radius * (std::f64::consts::TAU / n as f64).sin();
    assert_relative_eq!(polygon.area(), area, max_relative = 1e-12);
}

#[test]
fn profile_is_the_ground_below_a_surveyed_bed() {
    let beach = beach();
    assert_eq!(beach.points().len(), 5);
    assert_relative_eq!(
        beach.area(),
        3.0 * 0.1 + 2.0 * 0.1 / 2.0,
        max_relative = 1e-12
    );
    // Above the slope, away from its ends: the distance to the line z = (x − 1) / 20.
    let slope = DVec2::new(-1.0, 20.0).normalize();
    for p in points(DVec2::new(1.5, 0.03), DVec2::new(2.5, 0.2), 2_000) {
        let height = p.y - (p.x - 1.0) / 20.0;
        if height < 0.0 {
            assert!(beach.signed_distance(p) < 0.0);
            continue;
        }
        let along_normal = (p - DVec2::new(1.0, 0.0)).dot(slope);
        assert_relative_eq!(beach.signed_distance(p), along_normal, epsilon = 1e-12);
    }
    // A profile whose ends lie above the bottom gets vertical sides.
    let raised = Polygon::profile(vec![DVec2::new(0.0, 0.05), DVec2::new(1.0, 0.05)], 0.0).unwrap();
    assert_eq!(
        raised.lattice_points(0.01),
        BoxShape::new(DVec2::ZERO, DVec2::new(1.0, 0.05)).lattice_points(0.01)
    );
}

#[test]
fn polygons_without_a_single_inside_are_typed_errors() {
    let square = || {
        vec![
            DVec2::ZERO,
            DVec2::new(1.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.0, 1.0),
        ]
    };
    // A bow tie: edges 1 and 3 cross, named as given in either order.
    let bow = vec![
        DVec2::ZERO,
        DVec2::new(1.0, 0.0),
        DVec2::new(0.0, 1.0),
        DVec2::new(2.0, 1.0),
    ];
    let mut reversed = bow.clone();
    reversed.reverse();
    for (ring, at) in [(bow, [1.0, 0.0]), (reversed, [0.0, 1.0])] {
        let error = Polygon::new(ring).unwrap_err();
        assert_eq!(
            error,
            PolygonError::SelfIntersecting {
                first: 1,
                second: 3,
                at,
            }
        );
    }
    // A corner on another edge (touching).
    let mut touching = square();
    touching.push(DVec2::new(0.5, 0.0));
    touching.push(DVec2::new(0.2, 0.5));
    assert!(matches!(
        Polygon::new(touching),
        Err(PolygonError::SelfIntersecting { .. })
    ));
    // A spike folding back along its own edge.
    let spike = vec![
        DVec2::ZERO,
        DVec2::new(1.0, 0.0),
        DVec2::new(1.0, 1.0),
        DVec2::new(1.0, 0.5),
    ];
    assert!(matches!(
        Polygon::new(spike),
        Err(PolygonError::SelfIntersecting { .. })
    ));
    let mut repeated = square();
    repeated.insert(2, DVec2::new(1.0, 0.0));
    assert!(matches!(
        Polygon::new(repeated),
        Err(PolygonError::RepeatedPoint { point: 2, .. })
    ));
    assert!(matches!(
        Polygon::new(vec![DVec2::ZERO, DVec2::X, DVec2::new(2.0, 0.0)]),
        Err(PolygonError::Degenerate { .. })
    ));
    assert!(matches!(
        Polygon::new(vec![DVec2::ZERO, DVec2::X, DVec2::ZERO]),
        Err(PolygonError::TooFewPoints { points: 2 })
    ));
    let mut nan = square();
    nan[1].y = f64::NAN;
    assert!(matches!(
        Polygon::new(nan),
        Err(PolygonError::NonFinite { point: 1, .. })
    ));
    let bed = vec![DVec2::ZERO, DVec2::new(2.0, 0.1), DVec2::new(1.0, 0.2)];
    assert!(matches!(
        Polygon::profile(bed, -1.0),
        Err(PolygonError::ProfileNotIncreasing { point: 2, .. })
    ));
    let bed = vec![DVec2::ZERO, DVec2::new(1.0, 0.0), DVec2::new(2.0, 0.1)];
    assert!(matches!(
        Polygon::profile(bed.clone(), 0.0),
        Err(PolygonError::BottomNotBelow { point: 1, .. })
    ));
    assert!(matches!(
        Polygon::profile(bed, f64::NAN),
        Err(PolygonError::BottomNotBelow { .. })
    ));
}

#[test]
fn profile_file_reads_as_the_profile_and_extrudes_into_a_3d_bed() {
    use mps::glam::DVec3;
    use mps::scene::polygon::Extruded;
    let dir = std::env::temp_dir().join(format!("mps-polygon-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bed.csv");
    std::fs::write(
        &path,
        "# surveyed 2026\nx [m], z [m]\n0.0, 0.0\n\n1.0,0.0\n3.0\t0.1\n",
    )
    .unwrap();
    let read = Polygon::read_profile(&path, -0.1).unwrap();
    let given = beach();
    assert_eq!(read.points(), given.points());
    // A spreadsheet's UTF-8 byte-order mark, no header: every point is read.
    std::fs::write(&path, "\u{feff}0.0,0.0\r\n1.0,0.0\r\n3.0,0.1\r\n").unwrap();
    let read = Polygon::read_profile(&path, -0.1).unwrap();
    assert_eq!(read.points(), given.points());
    std::fs::write(&path, "x z\n0 0\n1 0 5\n").unwrap();
    assert!(matches!(
        Polygon::read_profile(&path, -0.1),
        Err(PolygonError::Parse { line: 3, .. })
    ));
    std::fs::write(&path, "0 0\n1 O.5\n").unwrap();
    assert!(matches!(
        Polygon::read_profile(&path, -0.1),
        Err(PolygonError::Parse { line: 2, .. })
    ));
    assert!(matches!(
        Polygon::read_profile(dir.join("missing.csv"), -0.1),
        Err(PolygonError::Read { .. })
    ));
    let _ = std::fs::remove_dir_all(&dir);
    // Extruded across y ∈ [0, 0.5]: a rectangle's prism is the box, exactly.
    let rectangle = Polygon::new(vec![
        DVec2::new(0.1, -0.2),
        DVec2::new(0.4, -0.2),
        DVec2::new(0.4, 0.1),
        DVec2::new(0.1, 0.1),
    ])
    .unwrap();
    let prism = Extruded {
        section: rectangle,
        y_min: 0.0,
        y_max: 0.5,
    };
    let boxed = BoxShape::new(DVec3::new(0.1, 0.0, -0.2), DVec3::new(0.4, 0.5, 0.1));
    assert_eq!(prism.bounds(), boxed.bounds());
    for p in points(DVec3::splat(-0.4), DVec3::splat(0.9), 20_000) {
        assert_relative_eq!(
            prism.signed_distance(p),
            boxed.signed_distance(p),
            epsilon = 1e-12
        );
    }
    assert!(prism.validate().is_ok());
    let flat = Extruded {
        y_max: 0.0,
        ..prism
    };
    assert!(flat.validate().is_err());
}
