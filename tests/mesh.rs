//! Shapes from triangle meshes: the signed distance against closed forms, the particle
//! filling against the built-in shapes, STL and OBJ reading, and typed errors for meshes
//! that have no inside.

use approx::assert_relative_eq;
use mps::glam::DVec3;
use mps::scene::geometry::{Ball, BoxShape, Shape};
use mps::scene::mesh::{MeshError, TriangleMesh};
use std::collections::HashSet;

#[path = "common/cloud.rs"]
mod cloud;
use cloud::points;

#[path = "../examples/common/shapes.rs"]
mod shapes;
use shapes::{cube, icosphere};

#[test]
fn cube_mesh_distance_is_the_box_distance_at_faces_edges_and_corners() {
    let (lo, hi) = (DVec3::new(0.1, -0.2, 0.0), DVec3::new(0.4, 0.1, 0.5));
    let (v, t) = cube(lo, hi);
    let mesh = TriangleMesh::new(v, t).unwrap();
    let boxed = BoxShape::new(lo, hi);
    // Points inside, beyond faces, beyond edges and beyond corners: the box's signed
    // distance is exact there, and so is the mesh's up to round-off.
    for p in points(lo - DVec3::splat(0.3), hi + DVec3::splat(0.3), 20_000) {
        assert_relative_eq!(
            mesh.signed_distance(p),
            boxed.signed_distance(p),
            epsilon = 1e-12
        );
    }
    assert_relative_eq!(mesh.volume(), 0.3 * 0.3 * 0.5, max_relative = 1e-12);
    assert_eq!(mesh.bounds(), boxed.bounds());
}

#[test]
fn cube_mesh_fills_the_same_lattice_points_as_the_box() {
    let (lo, hi) = (DVec3::new(0.0, 0.0, 0.0), DVec3::new(0.12, 0.12, 0.3));
    let (v, t) = cube(lo, hi);
    let mesh = TriangleMesh::new(v, t).unwrap();
    let l0 = 0.01;
    assert_eq!(
        mesh.lattice_points(l0),
        BoxShape::new(lo, hi).lattice_points(l0)
    );
}

#[test]
fn sphere_mesh_fills_the_ball_to_within_one_lattice_layer() {
    let (c, r) = (DVec3::new(0.2, 0.2, 0.2), 0.1);
    let (v, t) = icosphere(c, r, 4);
    let mesh = TriangleMesh::new(v, t).unwrap();
    let ball = Ball {
        center: c,
        radius: r,
    };
    let l0 = 0.01;
    let a: HashSet<[u64; 3]> = mesh
        .lattice_points(l0)
        .iter()
        .map(|p| p.to_array().map(f64::to_bits))
        .collect();
    let b: HashSet<[u64; 3]> = ball
        .lattice_points(l0)
        .iter()
        .map(|p| p.to_array().map(f64::to_bits))
        .collect();
    // The inscribed polyhedron lies within R (1 − cos θ) of the sphere, θ the angle of
    // half an edge: well under l₀ at 5 120 triangles; the points that differ are all
    // within l₀ of the sphere.
    for p in a.symmetric_difference(&b) {
        let q = DVec3::from_array(p.map(f64::from_bits));
        assert!(
            ball.signed_distance(q).abs() < l0,
            "{q} differs, off the surface"
        );
    }
    assert!(a.symmetric_difference(&b).count() < a.len() / 20);
    // The volume of the inscribed polyhedron is just below the ball's.
    let exact = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    assert!(mesh.volume() < exact && mesh.volume() > 0.99 * exact);
}

/// A binary STL of the triangles `t` on the vertices `v` (its header blank).
fn binary_stl(v: &[DVec3], t: &[[u32; 3]]) -> Vec<u8> {
    let f32v = |p: DVec3| stl_io::Vector::new([p.x as f32, p.y as f32, p.z as f32]);
    let triangles: Vec<stl_io::Triangle> = t
        .iter()
        .map(|tri| stl_io::Triangle {
            normal: stl_io::Vector::new([0.0, 0.0, 0.0]),
            vertices: tri.map(|k| f32v(v[k as usize])),
        })
        .collect();
    let mut bytes = Vec::new();
    stl_io::write_stl(&mut bytes, triangles.iter()).unwrap();
    bytes
}

/// An ASCII STL of the triangles `t` on the vertices `v`: plain (`solid cube`, lower
/// case, `\n`), or as some CAD tools write it (`cad`: a UTF-8 byte-order mark, white
/// space before a nameless `SOLID`, upper-case keywords and exponents, `\r\n`).
fn ascii_stl(v: &[DVec3], t: &[[u32; 3]], cad: bool) -> String {
    let mut text = String::from(if cad {
        "\u{feff}  SOLID\n"
    } else {
        "solid cube\n"
    });
    for tri in t {
        text.push_str("  facet normal 0 0 0\n    outer loop\n");
        for &k in tri {
            let p = v[k as usize];
            let line = if cad {
                format!("      vertex {:E} {:E} {:E}\n", p.x, p.y, p.z)
            } else {
                format!("      vertex {} {} {}\n", p.x, p.y, p.z)
            };
            text.push_str(&line);
        }
        text.push_str("    endloop\n  endfacet\n");
    }
    text.push_str("endsolid\n");
    if cad {
        text.to_uppercase().replace('\n', "\r\n")
    } else {
        text
    }
}

/// `mesh` is the box from `lo` to `hi` (corners exact in f32): its 12 triangles, its
/// volume, and its signed distance to round-off around it.
fn assert_is_the_box(mesh: &TriangleMesh, lo: DVec3, hi: DVec3) {
    let boxed = BoxShape::new(lo, hi);
    assert_eq!(mesh.triangle_count(), 12);
    let size = hi - lo;
    assert_relative_eq!(
        mesh.volume(),
        size.x * size.y * size.z,
        max_relative = 1e-12
    );
    for p in points(lo - DVec3::splat(0.2), hi + DVec3::splat(0.2), 2_000) {
        assert_relative_eq!(
            mesh.signed_distance(p),
            boxed.signed_distance(p),
            epsilon = 1e-12
        );
    }
}

#[test]
fn stl_binary_and_ascii_and_obj_read_the_same_cube() {
    let (lo, hi) = (DVec3::new(0.0, 0.0, 0.0), DVec3::new(0.25, 0.5, 1.0));
    let (v, t) = cube(lo, hi);
    let dir = std::env::temp_dir().join(format!("mps-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let binary = dir.join("cube.stl");
    std::fs::write(&binary, binary_stl(&v, &t)).unwrap();
    std::fs::write(dir.join("cube_ascii.stl"), ascii_stl(&v, &t, false)).unwrap();
    let mut obj = String::new();
    for p in &v {
        obj.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
    }
    for tri in &t {
        obj.push_str(&format!(
            "f {} {}/1 {}/1/1\n",
            tri[0] + 1,
            tri[1] + 1,
            tri[2] + 1
        ));
    }
    std::fs::write(dir.join("cube.obj"), obj).unwrap();
    for mesh in [
        TriangleMesh::from_stl(&binary).unwrap(),
        TriangleMesh::from_stl(dir.join("cube_ascii.stl")).unwrap(),
        TriangleMesh::from_obj(dir.join("cube.obj")).unwrap(),
    ] {
        assert_is_the_box(&mesh, lo, hi);
    }
    assert!(matches!(
        TriangleMesh::from_stl(dir.join("missing.stl")),
        Err(MeshError::Read { .. })
    ));
    // A binary file cut short, and a file that is not STL at all, say so.
    let bytes = std::fs::read(&binary).unwrap();
    let cut = dir.join("cut.stl");
    std::fs::write(&cut, &bytes[..bytes.len() - 20]).unwrap();
    let message = TriangleMesh::from_stl(&cut).unwrap_err().to_string();
    assert!(
        message.contains("a binary STL of 12 triangles has 684 bytes, this file has 664"),
        "{message}"
    );
    std::fs::write(&cut, b"not a mesh").unwrap();
    let message = TriangleMesh::from_stl(&cut).unwrap_err().to_string();
    assert!(message.contains("not an STL file: 10 bytes"), "{message}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// STL files as CAD tools write them: a binary file whose free-text header begins with
/// `solid` (SolidWorks and others do this), one whose triangle count a streaming writer
/// left at 0, and an ASCII file with a UTF-8 byte-order mark, Windows line ends, white
/// space before a nameless `solid`, upper-case keywords and exponents. Each reads as
/// the cube it holds.
#[test]
fn stl_files_as_cad_tools_write_them_read_the_same_cube() {
    let (lo, hi) = (DVec3::new(-0.5, 0.0, 0.25), DVec3::new(0.5, 0.75, 1.0));
    let (v, t) = cube(lo, hi);
    let dir = std::env::temp_dir().join(format!("mps-mesh-cad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut binary = binary_stl(&v, &t);
    let header = b"solid part1 exported as binary STL";
    binary[..header.len()].copy_from_slice(header);
    let binary_path = dir.join("binary_solid_header.stl");
    std::fs::write(&binary_path, &binary).unwrap();
    // A streaming writer leaves the triangle count at 0.
    binary[80..84].fill(0);
    let streamed_path = dir.join("binary_count_0.stl");
    std::fs::write(&streamed_path, &binary).unwrap();
    let ascii_path = dir.join("ascii_cad.stl");
    std::fs::write(&ascii_path, ascii_stl(&v, &t, true)).unwrap();
    for path in [&binary_path, &streamed_path, &ascii_path] {
        let mesh =
            TriangleMesh::from_stl(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_is_the_box(&mesh, lo, hi);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// An ASCII STL of several solids, as a CAD assembly writes its parts: every solid is
/// read, not only the first.
#[test]
fn an_ascii_stl_of_several_solids_reads_them_all() {
    let (v, t) = cube(DVec3::ZERO, DVec3::splat(0.5));
    let (w, u) = cube(DVec3::splat(1.0), DVec3::new(1.5, 1.25, 2.0));
    let text = ascii_stl(&v, &t, false) + &ascii_stl(&w, &u, false);
    let dir = std::env::temp_dir().join(format!("mps-mesh-parts-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("assembly.stl");
    std::fs::write(&path, text).unwrap();
    let mesh = TriangleMesh::from_stl(&path).unwrap();
    assert_eq!((mesh.triangle_count(), mesh.surface_count()), (24, 2));
    assert_relative_eq!(mesh.volume(), 0.125 + 0.125, max_relative = 1e-12);
    assert!(mesh.signed_distance(DVec3::new(1.25, 1.1, 1.5)) < 0.0);
    let _ = std::fs::remove_dir_all(&dir);
}

/// An OBJ file of separate triangles, each with its own three vertices (as converters
/// from STL write them), with comments after the data: the closed cube it is, as STL's
/// repeated vertices are.
#[test]
fn an_obj_of_separate_triangles_reads_as_the_closed_cube() {
    let (lo, hi) = (DVec3::new(-0.1, 0.0, 0.0), DVec3::new(0.2, 0.3, 0.4));
    let (v, t) = cube(lo, hi);
    // With a UTF-8 byte-order mark, as some editors save text.
    let mut obj = String::from("\u{feff}# a triangle soup\no cube\n");
    for (k, tri) in t.iter().enumerate() {
        for &c in tri {
            // −0 where the corner is at 0: the same point.
            let p = v[c as usize];
            let z = if p.z == 0.0 && k % 2 == 0 { -0.0 } else { p.z };
            obj.push_str(&format!("v {} {} {} # corner {c}\n", p.x, p.y, z));
        }
        obj.push_str("f -3 -2 -1 # face\n");
    }
    let mesh = TriangleMesh::from_obj_str(&obj).unwrap();
    assert_eq!(mesh.surface_count(), 1);
    assert_is_the_box(&mesh, lo, hi);
}

#[test]
fn meshes_without_an_inside_are_typed_errors() {
    let (v, mut t) = cube(DVec3::ZERO, DVec3::ONE);
    // Inside-out: turned, the same shape.
    let flipped: Vec<[u32; 3]> = t.iter().map(|&[a, b, c]| [a, c, b]).collect();
    let inside_out = TriangleMesh::new(v.clone(), flipped).unwrap();
    assert_relative_eq!(inside_out.signed_distance(DVec3::splat(0.5)), -0.5);
    // One triangle turned: two edges run the same way twice.
    let mut one = t.clone();
    one[3].swap(1, 2);
    assert!(matches!(
        TriangleMesh::new(v.clone(), one),
        Err(MeshError::NotManifold { count: 2, .. })
    ));
    // A hole.
    t.pop();
    assert!(matches!(
        TriangleMesh::new(v.clone(), t.clone()),
        Err(MeshError::Open { open: 3, .. })
    ));
    // A degenerate triangle (three corners on a line).
    let mut line = v.clone();
    line.push(DVec3::new(2.0, 0.0, 0.0));
    assert!(matches!(
        TriangleMesh::new(line, vec![[0, 1, 8]]),
        Err(MeshError::Degenerate { triangle: 0, .. })
    ));
    assert!(matches!(
        TriangleMesh::new(v.clone(), vec![[0, 1, 9]]),
        Err(MeshError::MissingVertex { vertex: 9, .. })
    ));
    assert!(matches!(
        TriangleMesh::new(v.clone(), vec![]),
        Err(MeshError::Empty)
    ));
    // A two-sided triangle (one face run both ways) encloses nothing.
    assert!(matches!(
        TriangleMesh::new(v, vec![[0, 1, 2], [0, 2, 1]]),
        Err(MeshError::Empty)
    ));
    // Nor does a flat pillow: a square's two sides, split along different diagonals.
    let square = vec![DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
    let pillow = vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]];
    assert!(matches!(
        TriangleMesh::new(square, pillow),
        Err(MeshError::NoVolume { surface: 0, .. })
    ));
    assert!(matches!(
        TriangleMesh::from_obj_str("v 0 0 0\nv 1 0 0\nv 0 one 0\n"),
        Err(MeshError::Parse { line: 3, .. })
    ));
}

/// The surfaces joined into one mesh, the second and later ones' corners renumbered;
/// `turned[k]` reverses surface k's triangles.
fn joined(parts: &[(DVec3, DVec3)], turned: &[bool]) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let (mut v, mut t) = (Vec::new(), Vec::new());
    for (k, &(lo, hi)) in parts.iter().enumerate() {
        let (pv, pt) = cube(lo, hi);
        let base = v.len() as u32;
        v.extend(pv);
        t.extend(pt.into_iter().map(|[a, b, c]| {
            let [a, b, c] = [a + base, b + base, c + base];
            if turned[k] { [a, c, b] } else { [a, b, c] }
        }));
    }
    (v, t)
}

#[test]
fn surfaces_that_overlap_unite_and_nested_ones_alternate_solid_and_cavity() {
    let cloud =
        |lo: DVec3, hi: DVec3| points(lo - DVec3::splat(0.2), hi + DVec3::splat(0.2), 20_000);
    let boxed = |lo: DVec3, hi: DVec3| BoxShape::new(lo, hi);
    // Two overlapping boxes (a CAD export of two bodies), one of them inside out: the
    // union, exact outside it, of the right sign everywhere. The nearest triangle alone
    // put points of either box beside the other's hidden face outside.
    let (a, b) = (
        (DVec3::ZERO, DVec3::ONE),
        (DVec3::new(0.5, 0.25, 0.0), DVec3::new(1.5, 0.75, 0.5)),
    );
    for turned in [[false, false], [false, true], [true, false]] {
        let (v, t) = joined(&[a, b], &turned);
        let mesh = TriangleMesh::new(v, t).unwrap();
        assert_eq!(mesh.surface_count(), 2);
        for p in cloud(a.0, b.1) {
            let union = boxed(a.0, a.1)
                .signed_distance(p)
                .min(boxed(b.0, b.1).signed_distance(p));
            let d = mesh.signed_distance(p);
            assert_eq!(d < 0.0, union < 0.0, "{p} {turned:?}: {d} against {union}");
            if union > 0.0 {
                assert_relative_eq!(d, union, epsilon = 1e-12);
            }
        }
        let point = DVec3::new(1.05, 0.5, 0.25);
        assert_relative_eq!(mesh.signed_distance(point), -0.25, epsilon = 1e-12);
    }
    // A hollow box, its cavity's surface either way round, and a box in the cavity: the
    // solid is the outer box less the cavity, plus the island, to round-off everywhere.
    let (outer, cavity, island) = (
        (DVec3::ZERO, DVec3::ONE),
        (DVec3::splat(0.2), DVec3::splat(0.8)),
        (DVec3::splat(0.4), DVec3::splat(0.6)),
    );
    for turned in [
        [false, true, false],
        [false, false, false],
        [true, true, true],
    ] {
        let (v, t) = joined(&[cavity, island, outer], &turned);
        let mesh = TriangleMesh::new(v, t).unwrap();
        assert_eq!(mesh.surface_count(), 3);
        assert_relative_eq!(
            mesh.volume(),
            1.0 - 0.6f64.powi(3) + 0.2f64.powi(3),
            max_relative = 1e-12
        );
        assert_eq!(mesh.bounds(), boxed(outer.0, outer.1).bounds());
        for p in cloud(outer.0, outer.1) {
            let hollow = boxed(outer.0, outer.1)
                .signed_distance(p)
                .max(-boxed(cavity.0, cavity.1).signed_distance(p));
            let exact = hollow.min(boxed(island.0, island.1).signed_distance(p));
            assert_relative_eq!(mesh.signed_distance(p), exact, epsilon = 1e-12);
        }
    }
    // Two boxes apart, the smaller inside out: both solid.
    let apart = (DVec3::new(2.0, 0.0, 0.0), DVec3::new(2.5, 0.5, 0.5));
    let (v, t) = joined(&[a, apart], &[false, true]);
    let mesh = TriangleMesh::new(v, t).unwrap();
    assert_relative_eq!(mesh.volume(), 1.125, max_relative = 1e-12);
    assert_relative_eq!(
        mesh.signed_distance(DVec3::new(2.25, 0.25, 0.25)),
        -0.25,
        epsilon = 1e-12
    );
    assert_relative_eq!(
        mesh.signed_distance(DVec3::new(3.0, 0.25, 0.25)),
        0.5,
        epsilon = 1e-12
    );
    // A millimetre block beside a kilometre of ground: its triangles are small for the
    // mesh, not degenerate (the old test against the whole mesh's box refused them).
    let (ground, pebble) = (
        (
            DVec3::new(-1000.0, -1000.0, -10.0),
            DVec3::new(1000.0, 1000.0, 0.0),
        ),
        (DVec3::new(0.0, 0.0, 1.0), DVec3::new(0.001, 0.001, 1.001)),
    );
    let (v, t) = joined(&[ground, pebble], &[false, false]);
    let mesh = TriangleMesh::new(v, t).unwrap();
    assert_relative_eq!(
        mesh.signed_distance(DVec3::new(0.0005, 0.0005, 1.0005)),
        -0.0005,
        epsilon = 1e-12
    );
}

#[test]
fn two_bodies_sharing_a_face_are_one_solid() {
    // Two unit boxes stacked, their corners merged as an STL reader merges them (an
    // assembly exported as one file): the face between them is run both ways, and
    // goes. The union is the 1 × 1 × 2 box, exactly.
    let (lower, upper) = (
        cube(DVec3::ZERO, DVec3::ONE),
        cube(DVec3::new(0.0, 0.0, 1.0), DVec3::new(1.0, 1.0, 2.0)),
    );
    let mut corners: Vec<DVec3> = Vec::new();
    let mut triangles = Vec::new();
    for (v, t) in [lower, upper] {
        for tri in t {
            triangles.push(tri.map(|k| {
                let p = v[k as usize];
                let at = corners.iter().position(|&q| q == p).unwrap_or_else(|| {
                    corners.push(p);
                    corners.len() - 1
                });
                at as u32
            }));
        }
    }
    assert_eq!(corners.len(), 12);
    let mesh = TriangleMesh::new(corners, triangles).unwrap();
    assert_eq!((mesh.surface_count(), mesh.triangle_count()), (1, 20));
    assert_relative_eq!(mesh.volume(), 2.0, max_relative = 1e-12);
    let boxed = BoxShape::new(DVec3::ZERO, DVec3::new(1.0, 1.0, 2.0));
    for p in points(DVec3::splat(-0.3), DVec3::new(1.3, 1.3, 2.3), 20_000) {
        assert_relative_eq!(
            mesh.signed_distance(p),
            boxed.signed_distance(p),
            epsilon = 1e-12
        );
    }
}

/// The tsunami column case at a coarse l₀ = 0.04 m with its column as `column`.
fn column_case(column: impl Shape<DVec3> + 'static) -> mps::Simulation<DVec3> {
    mps::cases::tsunami_column_around(0.04, 0.06, column)
        .build()
        .unwrap()
}

/// The column as a 12-triangle mesh gives the column case the same particles and the
/// same force series as the built-in box: the filling is the same set, and the distances
/// the guard reads agree to round-off, so the forces agree to far below the solver's
/// tolerance (1e-8 relative) over the bore's impact (0.4 s).
#[test]
#[cfg_attr(debug_assertions, ignore = "a 0.4 s 3D run: release tier")]
fn column_from_a_mesh_gives_the_built_in_column_force() {
    let (lo, hi) = (DVec3::new(0.90, 0.24, 0.0), DVec3::new(1.02, 0.36, 0.75));
    let (v, t) = cube(lo, hi);
    let mut from_mesh = column_case(TriangleMesh::new(v, t).unwrap());
    let mut built_in = column_case(BoxShape::new(lo, hi));
    assert_eq!(from_mesh.positions(), built_in.positions());
    let mut peak: f64 = 0.0;
    while built_in.time() < 0.4 {
        built_in.step().unwrap();
        from_mesh.step().unwrap();
        let (a, b) = (
            built_in.obstacle("column").unwrap().force(),
            from_mesh.obstacle("column").unwrap().force(),
        );
        peak = peak.max(a.x);
        assert_relative_eq!(a.x, b.x, epsilon = 1e-6 * peak.max(1.0));
    }
    assert!(peak > 1.0, "the bore reached the column: peak {peak} N");
}

/// A sheet over [0, 1] × [0, 0.5] of `nx` × `ny` cells, two triangles each (counter-
/// clockwise seen from above), at height `z(x, y)`, without the cells `skip(i, j)`.
fn sheet(
    nx: u32,
    ny: u32,
    z: impl Fn(f64, f64) -> f64,
    skip: impl Fn(u32, u32) -> bool,
) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let mut v = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let (x, y) = (
                f64::from(i) / f64::from(nx),
                0.5 * f64::from(j) / f64::from(ny),
            );
            v.push(DVec3::new(x, y, z(x, y)));
        }
    }
    let at = |i: u32, j: u32| j * (nx + 1) + i;
    let mut t = Vec::new();
    for j in 0..ny {
        for i in (0..nx).filter(|&i| !skip(i, j)) {
            t.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            t.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    (v, t)
}

/// An open terrain sheet closed down to a bottom: a flat one is the box below it (to
/// round-off everywhere, either way its triangles run, and read from an STL file); a
/// plane slope has the closed form inside (the depth below the nearest face plane) and
/// its volume.
#[test]
fn a_terrain_sheet_is_the_solid_below_it() {
    // Every coordinate exact in f32, so that the STL file holds the same sheet.
    let (v, t) = sheet(16, 8, |_, _| 0.125, |_, _| false);
    let boxed = BoxShape::new(DVec3::new(0.0, 0.0, -0.0625), DVec3::new(1.0, 0.5, 0.125));
    let turned: Vec<[u32; 3]> = t.iter().map(|&[a, b, c]| [a, c, b]).collect();
    let dir = std::env::temp_dir().join(format!("mps-terrain-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bed.stl");
    std::fs::write(&path, binary_stl(&v, &t)).unwrap();
    let (read_v, read_t) = mps::scene::mesh::read_stl(&path).unwrap();
    for mesh in [
        TriangleMesh::terrain(v.clone(), t.clone(), -0.0625).unwrap(),
        TriangleMesh::terrain(v.clone(), turned, -0.0625).unwrap(),
        TriangleMesh::terrain(read_v, read_t, -0.0625).unwrap(),
    ] {
        assert_eq!(mesh.surface_count(), 1);
        assert_relative_eq!(mesh.volume(), 0.1875 * 0.5, max_relative = 1e-12);
        for p in points(
            DVec3::new(-0.2, -0.2, -0.25),
            DVec3::new(1.2, 0.7, 0.3),
            4_000,
        ) {
            assert_relative_eq!(
                mesh.signed_distance(p),
                boxed.signed_distance(p),
                epsilon = 1e-12
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    // A beach rising 1 in 10 along x from z = 0, on a bottom at z = -0.1.
    let (v, t) = sheet(20, 10, |x, _| 0.1 * x, |_, _| false);
    let beach = TriangleMesh::terrain(v, t, -0.1).unwrap();
    assert_relative_eq!(beach.volume(), 0.5 * 0.15, max_relative = 1e-12);
    let n = DVec3::new(-0.1, 0.0, 1.0).normalize();
    for p in points(DVec3::new(0.0, 0.0, -0.1), DVec3::new(1.0, 0.5, 0.1), 4_000) {
        let slope = (p - DVec3::ZERO).dot(n);
        if slope >= 0.0 {
            assert!(beach.signed_distance(p) > -1e-12, "{p}");
            continue;
        }
        // Inside a convex solid: the least distance to its faces' planes.
        let depth = [-slope, p.x, 1.0 - p.x, p.y, 0.5 - p.y, p.z + 0.1]
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        assert_relative_eq!(beach.signed_distance(p), -depth, epsilon = 1e-12);
    }
}

/// What cannot be a terrain is a typed error naming the problem.
#[test]
fn a_terrain_that_cannot_be_closed_is_a_typed_error() {
    let flat = |_: f64, _: f64| 0.1;
    let (v, t) = sheet(4, 4, flat, |_, _| false);
    assert!(matches!(
        TriangleMesh::terrain(v.clone(), t.clone(), 0.1),
        Err(MeshError::TerrainBottom { bottom: 0.1, .. })
    ));
    assert!(matches!(
        TriangleMesh::terrain(v, t, f64::NAN),
        Err(MeshError::TerrainBottom { .. })
    ));
    // A hole in the middle: two outlines.
    let (v, t) = sheet(4, 4, flat, |i, j| (i, j) == (1, 1));
    assert!(matches!(
        TriangleMesh::terrain(v, t, 0.0),
        Err(MeshError::TerrainOutline { loops: 2, .. })
    ));
    // A closed mesh has no outline.
    let (v, t) = cube(DVec3::ZERO, DVec3::ONE);
    assert!(matches!(
        TriangleMesh::terrain(v, t, -1.0),
        Err(MeshError::TerrainOutline { loops: 0, .. })
    ));
    // A U seen from above: its centroid lies between the arms, where the bottom's fan
    // would fold.
    let (v, t) = sheet(6, 6, flat, |i, j| (1..5).contains(&i) && j >= 1);
    assert!(matches!(
        TriangleMesh::terrain(v, t, 0.0),
        Err(MeshError::TerrainNotStar { .. })
    ));
}

/// A grid of heights is the terrain of the sheet through them (the same triangles), and
/// an ESRI ASCII grid file, its rows from the north, is that grid; a grid with a
/// missing value, or a file whose header or count is wrong, is a typed error.
#[test]
fn a_height_grid_and_an_esri_grid_file_are_the_terrain_through_their_heights() {
    use mps::glam::DVec2;
    let z = |x: f64, y: f64| 0.1 + 0.1 * x + 0.05 * y;
    let (v, t) = sheet(16, 8, z, |_, _| false);
    let heights: Vec<f64> = v.iter().map(|p| p.z).collect();
    let spacing = DVec2::new(1.0 / 16.0, 0.5 / 8.0);
    let grid = TriangleMesh::height_grid(DVec2::ZERO, spacing, 17, &heights, -0.1).unwrap();
    let sheet_terrain = TriangleMesh::terrain(v, t, -0.1).unwrap();
    // The bed's volume above the bottom: 0.5 × ∫ (z + 0.1) dx, z linear.
    assert_relative_eq!(
        grid.volume(),
        0.5 * (0.2 + 0.05 + 0.0125),
        max_relative = 1e-12
    );
    let probes = points(
        DVec3::new(-0.1, -0.1, -0.2),
        DVec3::new(1.1, 0.6, 0.4),
        2_000,
    );
    for &p in &probes {
        assert_eq!(grid.signed_distance(p), sheet_terrain.signed_distance(p));
    }
    // The same heights as an ESRI ASCII grid of square cells 1/16 m, its lower-left
    // corner half a cell below and left of the first height.
    let cell = 1.0 / 16.0;
    let square = DVec2::splat(cell);
    let (columns, rows) = (17, 9);
    let on_squares: Vec<f64> = (0..columns * rows)
        .map(|k| z((k % columns) as f64 * cell, (k / columns) as f64 * cell))
        .collect();
    let expected =
        TriangleMesh::height_grid(DVec2::ZERO, square, columns, &on_squares, -0.1).unwrap();
    let mut text = format!(
        "NCOLS {columns}\nNROWS {rows}\nXLLCORNER {}\nYLLCORNER {}\nCELLSIZE {cell}\nNODATA_VALUE -9999\n",
        -0.5 * cell,
        -0.5 * cell
    );
    for row in on_squares.chunks(columns).rev() {
        let line: Vec<String> = row.iter().map(|h| h.to_string()).collect();
        text.push_str(&line.join(" "));
        text.push('\n');
    }
    let dir = std::env::temp_dir().join(format!("mps-grid-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bed.asc");
    std::fs::write(&path, &text).unwrap();
    let read = TriangleMesh::from_esri_grid(&path, -0.1).unwrap();
    for &p in &probes {
        assert_relative_eq!(
            read.signed_distance(p),
            expected.signed_distance(p),
            epsilon = 1e-12
        );
    }
    // Cell centres given instead of corners: the same grid.
    let centred = text
        .replace(&format!("XLLCORNER {}", -0.5 * cell), "xllcenter 0")
        .replace(&format!("YLLCORNER {}", -0.5 * cell), "yllcenter 0");
    std::fs::write(&path, &centred).unwrap();
    let read = TriangleMesh::from_esri_grid(&path, -0.1).unwrap();
    assert_relative_eq!(read.volume(), expected.volume(), max_relative = 1e-12);
    // Cells `dx` by `dy` (GDAL's header for cells that are not square), here half as
    // long in y: the same heights on a grid squeezed in y, its first height a quarter
    // cell above the corner.
    let rectangular = text.replace(
        &format!("CELLSIZE {cell}\n"),
        &format!("dx {cell}\ndy {}\n", 0.5 * cell),
    );
    std::fs::write(&path, &rectangular).unwrap();
    let read = TriangleMesh::from_esri_grid(&path, -0.1).unwrap();
    let squeezed = TriangleMesh::height_grid(
        DVec2::new(0.0, -0.25 * cell),
        DVec2::new(cell, 0.5 * cell),
        columns,
        &on_squares,
        -0.1,
    )
    .unwrap();
    for &p in &probes {
        assert_relative_eq!(
            read.signed_distance(p),
            squeezed.signed_distance(p),
            epsilon = 1e-12
        );
    }
    // A missing value, named by its row in the file and its column.
    let lines: Vec<&str> = text.lines().collect();
    let mut gap = lines.clone();
    let second = lines[7].replacen(&on_squares[7 * columns].to_string(), "-9999", 1);
    gap[7] = second.as_str();
    std::fs::write(&path, gap.join("\n")).unwrap();
    let message = TriangleMesh::from_esri_grid(&path, -0.1)
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("row 2 of the file (from the top), column 1"),
        "{message}"
    );
    // Too few heights, a header without its cell size.
    std::fs::write(&path, lines[..lines.len() - 1].join("\n")).unwrap();
    assert!(matches!(
        TriangleMesh::from_esri_grid(&path, -0.1),
        Err(MeshError::TerrainGrid { .. })
    ));
    std::fs::write(&path, text.replace(&format!("CELLSIZE {cell}\n"), "")).unwrap();
    let message = TriangleMesh::from_esri_grid(&path, -0.1)
        .unwrap_err()
        .to_string();
    assert!(message.contains("`cellsize`"), "{message}");
    let _ = std::fs::remove_dir_all(&dir);
    // A grid with a value that is not finite, or too few rows.
    let mut holed = heights.clone();
    holed[1] = f64::NAN;
    let message = TriangleMesh::height_grid(DVec2::ZERO, spacing, 17, &holed, -0.1)
        .unwrap_err()
        .to_string();
    assert!(message.contains("column 1, row 0"), "{message}");
    assert!(matches!(
        TriangleMesh::height_grid(DVec2::ZERO, spacing, 17, &heights[..17], -0.1),
        Err(MeshError::TerrainGrid { .. })
    ));
}
