//! Filling a mesh shape: the lattice points inside an icosphere of 5 120 triangles,
//! about 10⁶ of them (radius 0.5 m, l₀ = 0.008 m; 1.95·10⁶ signed distances over its
//! bounding box), through the bounding volume hierarchy; and 10⁶ points in a unit cube
//! as a 12-triangle mesh beside the built-in box; a mesh of 1000 bodies (a rubble
//! mound's armour units: icospheres of 80 triangles, radius 0.055 m, 0.1 m apart on a
//! 10³ grid), its 6.5·10⁵ lattice points at l₀ = 0.01 m; and in 2D the ground below a
//! surveyed profile of 10⁴ points (`Polygon::profile`, 10 m long, 0.2-0.4 m high), its
//! 1.2·10⁵ lattice points at l₀ = 0.005 m.
//!
//! `cargo bench --bench mesh`

use criterion::{Criterion, criterion_group, criterion_main};
use mps::glam::{DVec2, DVec3};
use mps::scene::geometry::{BoxShape, Shape};
use mps::scene::mesh::TriangleMesh;
use mps::scene::polygon::Polygon;
use std::time::Duration;

#[path = "../examples/common/shapes.rs"]
mod shapes;

fn benches(c: &mut Criterion) {
    let (v, t) = shapes::icosphere(DVec3::ZERO, 0.5, 4);
    let mesh = TriangleMesh::new(v, t).expect("closed icosphere");
    let points = mesh.lattice_points(0.008).len();
    println!(
        "icosphere: {} triangles, {points} lattice points inside",
        mesh.triangle_count()
    );
    let mut group = c.benchmark_group("mesh_fill");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    group.bench_function("icosphere_5120_1e6_points", |b| {
        b.iter(|| mesh.lattice_points(0.008).len())
    });
    // The same count of points in a unit cube, as a 12-triangle mesh and as the
    // built-in box, for the price of the mesh query itself.
    let (v, t) = shapes::cube(DVec3::ZERO, DVec3::ONE);
    let cube = TriangleMesh::new(v, t).expect("closed cube");
    let boxed = BoxShape::new(DVec3::ZERO, DVec3::ONE);
    group.bench_function("cube_mesh_1e6_points", |b| {
        b.iter(|| cube.lattice_points(0.01).len())
    });
    group.bench_function("cube_box_1e6_points", |b| {
        b.iter(|| boxed.lattice_points(0.01).len())
    });
    let (mut v, mut t) = (Vec::new(), Vec::new());
    for i in 0..1000 {
        let at = DVec3::new((i % 10) as f64, (i / 10 % 10) as f64, (i / 100) as f64) * 0.1;
        let (pv, pt) = shapes::icosphere(at, 0.055, 1);
        let base = v.len() as u32;
        v.extend(pv);
        t.extend(pt.into_iter().map(|c: [u32; 3]| c.map(|k| k + base)));
    }
    let mound = TriangleMesh::new(v, t).expect("closed icospheres");
    group.bench_function("mound_1000_bodies_6.5e5_points", |b| {
        b.iter(|| mound.lattice_points(0.01).len())
    });
    let n = 10_000;
    let bed: Vec<DVec2> = (0..n)
        .map(|i| {
            let x = 10.0 * i as f64 / (n - 1) as f64;
            DVec2::new(x, 0.3 + 0.1 * (3.0 * x).sin() + 0.02 * (37.0 * x).sin())
        })
        .collect();
    group.bench_function("profile_1e4_points_build", |b| {
        b.iter(|| {
            Polygon::profile(bed.clone(), 0.0)
                .expect("a profile")
                .area()
        })
    });
    let profile = Polygon::profile(bed, 0.0).expect("a profile");
    group.bench_function("profile_1e4_fill_1.2e5_points", |b| {
        b.iter(|| profile.lattice_points(0.005).len())
    });
    group.finish();
}

criterion_group!(mesh, benches);
criterion_main!(mesh);
