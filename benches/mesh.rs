//! Filling a mesh shape: the lattice points inside an icosphere of 5 120 triangles,
//! about 10⁶ of them (radius 0.5 m, l₀ = 0.008 m; 1.95·10⁶ signed distances over its
//! bounding box), through the bounding volume hierarchy; and 10⁶ points in a unit cube
//! as a 12-triangle mesh beside the built-in box.
//!
//! `cargo bench --bench mesh`

use criterion::{Criterion, criterion_group, criterion_main};
use mps::glam::DVec3;
use mps::scene::geometry::{BoxShape, Shape};
use mps::scene::mesh::TriangleMesh;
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
    group.finish();
}

criterion_group!(mesh, benches);
criterion_main!(mesh);
