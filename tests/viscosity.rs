//! The viscous stage (ν∇²u, explicit, only when ν > 0): plane Poiseuille flow between two
//! plates driven by a body force, against the analytic profile.

use glam::DVec2;
use mps::scene::geometry::BoxShape;
use mps::{Parameters, Simulation};

/// Plates at y = 0 and y = H = 0.02 m (l₀ = H/20), a slab of fluid 0.06 m long between
/// them, driven along x by a body force F = 10 m/s² with ν = 0.01 m²/s (no gravity across
/// the channel). The steady profile is u(y) = F y (H − y) / (2ν), 0.05 m/s on the axis;
/// the slowest transient decays as exp(−π² ν t / H²), 5e-5 of it at t = 0.04 s. The
/// slab's free ends keep the pressure near zero, so the profile is the viscous term's
/// alone. Measured in the middle 0.02 m of the slab, binned by layer: the L2 error
/// relative to the analytic profile must be within 2%. With the Laplacian radius 3.1 l₀
/// (the usual 2D choice) it is 1.5%; with 2.1 l₀, 2.4% (measured on a 0.1 m slab) (the mirrored wall velocities are
/// a linear extrapolation, and the wider stencil averages their error down).
#[test]
fn plane_poiseuille_flow_matches_analytic_profile() {
    let (h, l0, nu, f) = (0.02, 0.001, 0.01, 10.0);
    let length = 0.06;
    let plate =
        |y0: f64, y1: f64| BoxShape::new(DVec2::new(-0.03, y0), DVec2::new(length + 0.03, y1));
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            viscosity: nu,
            laplacian_radius: 3.1,
            gravity: DVec2::new(f, 0.0),
            ..Parameters::default()
        })
        .boundary(plate(-4.0 * l0, 0.0))
        .boundary(plate(h, h + 4.0 * l0))
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(length, h)))
        .build()
        .unwrap();
    sim.run_until(0.04).unwrap();
    let layers = (h / l0).round() as usize;
    let (mut sum, mut count) = (vec![0.0; layers], vec![0usize; layers]);
    let nf = sim.fluid_count();
    let centre = sim.positions()[..nf].iter().map(|p| p.x).sum::<f64>() / nf as f64;
    for (p, u) in sim.positions()[..nf].iter().zip(sim.velocities()) {
        if (p.x - centre).abs() < 0.01 {
            let k = ((p.y / l0) as usize).min(layers - 1);
            sum[k] += u.x;
            count[k] += 1;
        }
    }
    let (mut err2, mut ref2) = (0.0, 0.0);
    for k in 0..layers {
        assert!(count[k] > 0, "layer {k} empty");
        let y = (k as f64 + 0.5) * l0;
        let exact = f * y * (h - y) / (2.0 * nu);
        let u = sum[k] / count[k] as f64;
        err2 += (u - exact).powi(2);
        ref2 += exact * exact;
    }
    let rel = (err2 / ref2).sqrt();
    println!(
        "Poiseuille: L2 error {:.3}% of the analytic profile",
        100.0 * rel
    );
    assert!(rel <= 0.02, "L2 error {rel}");
}
