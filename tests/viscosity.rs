//! The viscous stage (ν∇²u, explicit, only when ν > 0): plane Poiseuille flow between two
//! plates driven by a body force, against the analytic profile.

use glam::DVec2;
use mps::scene::geometry::BoxShape;
use mps::{Parameters, Simulation};

/// Plates at y = 0 and y = H = 0.02 m, a slab of fluid 0.06 m long between them, driven
/// along x by a body force F = 10 m/s² with ν = 0.01 m²/s (no gravity across the
/// channel). The steady profile is u(y) = F y (H − y) / (2ν), 0.05 m/s on the axis; the
/// slowest transient decays as exp(−π² ν t / H²), 5e-5 of it at t = 0.04 s. The slab's
/// free ends keep the pressure near zero, so the profile is the viscous term's alone.
/// Measured in the middle 0.02 m of the slab, binned by layer: the L2 error relative to
/// the analytic profile, with H/l₀ layers across the channel.
fn poiseuille_error(layers: usize, laplacian_radius_over_l0: f64) -> f64 {
    let (h, nu, f) = (0.02, 0.01, 10.0);
    let l0 = h / layers as f64;
    let length = 0.06;
    let plate =
        |y0: f64, y1: f64| BoxShape::new(DVec2::new(-0.03, y0), DVec2::new(length + 0.03, y1));
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            viscosity: nu,
            laplacian_radius_over_l0,
            gravity: DVec2::new(f, 0.0),
            ..Parameters::default()
        })
        .boundary(plate(-4.0 * l0, 0.0))
        .boundary(plate(h, h + 4.0 * l0))
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(length, h)))
        .build()
        .unwrap();
    sim.run_until(0.04).unwrap();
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
    (err2 / ref2).sqrt()
}

/// The profile converges at first order in l₀/H from H/10 to H/20 with the Laplacian
/// radius 3.1 l₀ (the usual 2D choice). Two errors add up. The no-slip wall is the
/// mirrored velocity, a linear extrapolation through the wetted surface: exact for a
/// linear profile, it leaves an error of order l₀ u″ in a curved one, so it at least
/// halves when l₀ does. And the standard Laplacian is exact only on the lattice: the
/// layers of a shear flow slide past each other, and the stencil feels each layer's
/// offset, an error that does not fall with l₀ and shrinks with a wider stencil. At
/// H/10–H/20 the wall's error dominates, so the test asks for the first-order fall,
/// e(H/20) ≤ e(H/10) / 2 (measured 3.62% and 1.47%, order 1.3). Beyond it the offset
/// error takes over: 0.91% at H/40 (order 0.7).
///
/// With rₑ,ₗₐₚ = 2.1 l₀ (two rows of neighbours) the offset error dominates already:
/// 3.97%, 2.78% and 2.49% at H/10, H/20 and H/40. Both scans:
/// `cargo test --release --test viscosity -- --ignored --nocapture`.
#[test]
fn plane_poiseuille_flow_converges_to_analytic_profile() {
    let coarse = poiseuille_error(10, 3.1);
    let fine = poiseuille_error(20, 3.1);
    println!(
        "Poiseuille, r_lap = 3.1 l0: L2 error {:.3}% (H/10), {:.3}% (H/20)",
        100.0 * coarse,
        100.0 * fine
    );
    assert!(coarse < 0.1, "H/10: L2 error {coarse}");
    assert!(fine <= 0.5 * coarse, "H/20: {fine} against H/10: {coarse}");
}

/// The convergence scan quoted above (minutes in release: not part of the suite).
#[test]
#[ignore]
fn poiseuille_convergence_scan() {
    for r in [2.1, 3.1] {
        for layers in [10, 20, 40] {
            let e = poiseuille_error(layers, r);
            println!("r_lap {r} l0, H/{layers}: L2 error {:.3}%", 100.0 * e);
        }
    }
}
