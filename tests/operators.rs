//! Validation rung 1 (docs/validation.md): the kernel's lattice constants and the operators on a
//! perfect lattice, and the two pressure solvers against each other.

use approx::{assert_abs_diff_eq, assert_relative_eq};
use glam::{DVec2, DVec3};
use mps::operators::OperatorContext;
use mps::operators::divergence::{number_density_rate, velocity_divergence};
use mps::operators::free_surface::{self, Asymmetry, FreeSurfaceCriterion};
use mps::operators::gradient::{
    GradientForm, corrected_pressure_gradient, minimum_neighbor_pressure,
    piezometric_pressure_gradient, pressure_gradient,
};
use mps::operators::kernel::{Kernel, StandardKernel};
use mps::operators::laplacian::{HigherOrderLaplacian, laplacian_scalar};
use mps::operators::neighbors::{CellGrid, NeighborList};
use mps::operators::number_density::number_density;
use mps::operators::shifting::{ShiftInput, concentration_gradient, shift, shifting_speed};
use mps::pressure::incompressibility::{PoissonCoefficients, PressureSystem};
use mps::pressure::solver::{
    CgParams, Cholesky, ConjugateGradient, Identity, Jacobi, LinearSolver, Multigrid,
};
use mps::pressure::source::{PressureSource, SourceInput};
use mps::{ShiftingSpeed, Vector};

#[test]
fn lattice_constants_match_spec_table() {
    // The square lattice: (dimension, rₑ/l₀, neighbours, n⁰, λ/l₀²).
    let cases: [(usize, f64, usize, f64, f64); 4] = [
        (2, 2.1, 12, 6.5397, 1.3884),
        (2, 3.1, 28, 18.9764, 2.4485),
        (3, 2.1, 32, 14.4186, 1.7017),
        (3, 3.1, 122, 54.3212, 3.2434),
    ];
    for (dim, re, count, n0, lambda) in cases {
        for l0 in [1.0, 0.01] {
            let c = if dim == 2 {
                StandardKernel.lattice_constants::<DVec2>(l0, re * l0)
            } else {
                StandardKernel.lattice_constants::<DVec3>(l0, re * l0)
            };
            assert_eq!(c.neighbors, count, "{dim}D re = {re}");
            assert_abs_diff_eq!(c.n0, n0, epsilon = 1e-4);
            assert_abs_diff_eq!(c.lambda / (l0 * l0), lambda, epsilon = 1e-4);
        }
    }
}

/// A perfect lattice of (2m+1)ᵈ points of spacing l₀ centred on the origin, with its
/// neighbour lists for radius `re` (both radii), rows for every particle.
fn lattice<V: Vector>(m: i64, l0: f64, re: f64) -> (Vec<V>, NeighborList) {
    let mut pts = Vec::new();
    let r = |k: usize| if k < V::DIM { -m..=m } else { 0..=0 };
    for a in r(0) {
        for b in r(1) {
            for c in r(2) {
                let idx = [a, b, c];
                pts.push(V::from_fn(|k| idx[k] as f64 * l0));
            }
        }
    }
    let list = neighbor_list(&pts, m, l0, re);
    (pts, list)
}

/// Neighbour lists (both radii `re`) of points within the lattice's box, rows for all.
fn neighbor_list<V: Vector>(pts: &[V], m: i64, l0: f64, re: f64) -> NeighborList {
    let half = (m as f64 + 1.0) * l0;
    let mut grid = CellGrid::new(V::splat(-half), V::splat(half), re).expect("small grid");
    grid.bin(pts).expect("inside");
    let mut list = NeighborList::default();
    list.rebuild(&grid, pts, pts.len(), &StandardKernel, re, re);
    list
}

/// The operator context of a lattice of spacing `l0` with every particle carrying a
/// pressure.
fn context<'a, V: Vector>(
    pts: &'a [V],
    list: &'a NeighborList,
    l0: f64,
    re: f64,
) -> OperatorContext<'a, V> {
    let c = StandardKernel.lattice_constants::<V>(l0, re);
    OperatorContext::new(pts, list, c, c, pts.len()).expect("consistent context")
}

/// A deterministic generator of numbers uniform in [−0.5, 0.5) (a 64-bit LCG).
fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

/// `pts`, each moved by up to ±`amplitude`/2 along every axis, drawn from `rnd`.
fn jitter<V: Vector>(pts: &[V], amplitude: f64, rnd: &mut impl FnMut() -> f64) -> Vec<V> {
    pts.iter()
        .map(|p| *p + V::from_fn(|_| rnd()) * amplitude)
        .collect()
}

/// Interior points: at least `re` away from the lattice's edge.
fn interior<V: Vector>(p: V, m: i64, l0: f64, re: f64) -> bool {
    (0..V::DIM).all(|k| p.get(k).abs() <= m as f64 * l0 - re)
}

/// On a perfect lattice the MPS Laplacian of φ = x² + 2y² (+ 3z²) is exact: the odd
/// moments of the stencil vanish by symmetry and λ is defined so that the even ones give
/// ∇²φ. Only round-off remains: tolerance 1e-9 relative.
fn check_laplacian_and_gradient<V: Vector>(re_ratio: f64) {
    let (l0, m) = (0.01, 6);
    let re = re_ratio * l0;
    let (pts, list) = lattice::<V>(m, l0, re);
    let ctx = context(&pts, &list, l0, re);
    let quad: Vec<f64> = pts
        .iter()
        .map(|p| (0..V::DIM).map(|a| (a + 1) as f64 * p.get(a).powi(2)).sum())
        .collect();
    let exact_lap: f64 = (0..V::DIM).map(|a| 2.0 * (a + 1) as f64).sum();
    let slope = V::from_fn(|a| 1.0 + a as f64);
    let linear: Vec<f64> = pts.iter().map(|p| 100.0 + p.dot(slope)).collect();
    let mut checked = 0;
    for (i, p) in pts.iter().enumerate() {
        if !interior(*p, m, l0, re) {
            continue;
        }
        checked += 1;
        assert_abs_diff_eq!(
            laplacian_scalar(&ctx, &quad, i),
            exact_lap,
            epsilon = 1e-9 * exact_lap
        );
        // The gradient of a linear field is exact with P̂ᵢ = Pᵢ (eq. 5 as written); the
        // minimum-pressure form shifts it by design and is not expected to be exact.
        let g = pressure_gradient(&ctx, &linear, GradientForm::Plain, i);
        for a in 0..V::DIM {
            assert_abs_diff_eq!(g.get(a), slope.get(a), epsilon = 1e-9 * slope.get(a));
        }
    }
    assert!(checked > 0);
}

#[test]
fn laplacian_of_quadratic_and_gradient_of_linear_are_exact_2d() {
    check_laplacian_and_gradient::<DVec2>(2.1);
    check_laplacian_and_gradient::<DVec2>(3.1);
}

#[test]
fn laplacian_of_quadratic_and_gradient_of_linear_are_exact_3d() {
    check_laplacian_and_gradient::<DVec3>(2.1);
    check_laplacian_and_gradient::<DVec3>(3.1);
}

/// The higher-order Laplacian (Khayyer & Gotoh 2010) on a perfect lattice: its constant
/// is fixed there, so ⟨∇²φ⟩ of φ = x² + 2y² (+ 3z²) is exact to round-off (1e-9
/// relative; the stencil's symmetry gives each axis the same share), and a linear field
/// has zero Laplacian (1e-9 of its scale).
fn check_higher_order_laplacian<V: Vector>(re_ratio: f64) {
    let (l0, m) = (0.01, 6);
    let re = re_ratio * l0;
    let (pts, list) = lattice::<V>(m, l0, re);
    let ctx = context(&pts, &list, l0, re);
    let hl = HigherOrderLaplacian::new::<V, _>(&StandardKernel, l0, re).expect("positive");
    let quad: Vec<f64> = pts
        .iter()
        .map(|p| (0..V::DIM).map(|a| (a + 1) as f64 * p.get(a).powi(2)).sum())
        .collect();
    let exact: f64 = (0..V::DIM).map(|a| 2.0 * (a + 1) as f64).sum();
    let linear: Vec<f64> = pts
        .iter()
        .map(|p| 1.0 + p.get(0) - 2.0 * p.get(1))
        .collect();
    let mut checked = 0;
    for (i, p) in pts.iter().enumerate() {
        if !interior(*p, m, l0, re) {
            continue;
        }
        checked += 1;
        let lap = hl.laplacian_scalar(&ctx, &StandardKernel, &quad, i);
        assert_abs_diff_eq!(lap, exact, epsilon = 1e-9 * exact);
        let flat = hl.laplacian_scalar(&ctx, &StandardKernel, &linear, i);
        assert_abs_diff_eq!(flat, 0.0, epsilon = 1e-9 / (l0 * l0));
    }
    assert!(checked > 0);
}

#[test]
fn higher_order_laplacian_is_exact_for_a_quadratic_on_the_lattice() {
    check_higher_order_laplacian::<DVec2>(2.1);
    check_higher_order_laplacian::<DVec2>(3.1);
    check_higher_order_laplacian::<DVec3>(2.1);
    check_higher_order_laplacian::<DVec3>(3.1);
}

/// The HL's pair function for the standard kernel is Khayyer & Gotoh's 3 rₑ/r³ in 2D
/// and 2 rₑ/r³ in 3D (h = w″ + (d − 3) w′/r); the provided `Kernel::second_derivative`
/// of a kernel that gives only its weight agrees with the exact 2 rₑ/r³ (two nested
/// central differences, steps 1e-6 and 1e-5 rₑ: tolerance 1e-4 relative); two pairs'
/// weights stand in the ratio of the cubes of their distances.
#[test]
fn higher_order_pair_function_for_a_pair_of_particles() {
    struct Plain;
    impl Kernel for Plain {
        fn weight(&self, r: f64, re: f64) -> f64 {
            StandardKernel.weight(r, re)
        }
    }
    let re = 2.1;
    for r in [0.5f64, 1.0, 1.7] {
        let exact = 2.0 * re / r.powi(3);
        assert_abs_diff_eq!(
            StandardKernel.second_derivative(r, re),
            exact,
            epsilon = 1e-12
        );
        assert_abs_diff_eq!(
            Plain.second_derivative(r, re),
            exact,
            epsilon = 1e-4 * exact
        );
        let h2 = HigherOrderLaplacian::pair_function(&StandardKernel, r, re, 2.0);
        assert_abs_diff_eq!(h2, 3.0 * re / r.powi(3), epsilon = 1e-12 * h2);
        let h3 = HigherOrderLaplacian::pair_function(&StandardKernel, r, re, 3.0);
        assert_abs_diff_eq!(h3, exact, epsilon = 1e-12 * h3);
    }
    assert_eq!(
        HigherOrderLaplacian::pair_function(&StandardKernel, 2.2, re, 2.0),
        0.0
    );
    let hl = HigherOrderLaplacian::new::<DVec2, _>(&StandardKernel, 1.0, re).expect("positive");
    let (near, far) = (
        hl.weight(&StandardKernel, 1.0),
        hl.weight(&StandardKernel, 2.0),
    );
    assert_abs_diff_eq!(near / far, 8.0, epsilon = 1e-12);
}

#[test]
fn number_density_of_interior_particle_is_n0() {
    let (l0, m, re) = (0.01, 5, 0.021);
    let (pts, list) = lattice::<DVec3>(m, l0, re);
    let mut n = Vec::new();
    number_density(&list, &mut n);
    let n0 = StandardKernel.lattice_constants::<DVec3>(l0, re).n0;
    for (i, p) in pts.iter().enumerate() {
        if interior(*p, m, l0, re) {
            assert_abs_diff_eq!(n[i], n0, epsilon = 1e-12 * n0);
        }
    }
}

/// A compressed patch of the lattice: CG (every preconditioner) and sparse Cholesky must
/// give the same pressure.
#[test]
fn conjugate_gradient_and_cholesky_agree() {
    let (l0, m, re) = (0.01, 8, 0.031);
    let (mut pts, _) = lattice::<DVec2>(m, l0, re);
    // Squeeze the lattice towards the centre so that n* > n0 inside.
    for p in &mut pts {
        *p *= 1.0 - 0.01 * (-p.length_squared() / (0.05f64).powi(2)).exp();
    }
    let list = neighbor_list(&pts, m, l0, re);
    let ctx = context(&pts, &list, l0, re);
    let mut n = Vec::new();
    number_density(&list, &mut n);
    let mut surface = Vec::new();
    let crit = FreeSurfaceCriterion::default();
    free_surface::detect(
        &crit,
        &n,
        &list,
        ctx.lattice().n0,
        ctx.lattice().neighbors,
        &mut surface,
    );
    let coeffs = PoissonCoefficients {
        density: 1000.0,
        dt: 1e-3,
        compressibility: 0.0,
        spacing: l0,
    };
    let source = PressureSource::NumberDensity { relaxation: 1.0 };
    let input = SourceInput {
        ctx,
        kernel: &StandardKernel,
        re,
        velocities: &vec![DVec2::ZERO; pts.len()],
        n_star: &n,
        density: 1000.0,
        dt: 1e-3,
    };
    let mut system = PressureSystem::default();
    system.assemble(
        &ctx,
        &surface,
        |i| source.evaluate(&input, i),
        |_, nb| nb.w,
        &coeffs,
    );
    assert!(system.unknowns() > 100);
    assert!(system.find_floating_cluster().is_none());

    let mut exact = vec![0.0; system.unknowns()];
    let chol = Cholesky::default()
        .solve(&system, &mut exact)
        .expect("cholesky");
    assert!(chol.residual < 1e-12, "Cholesky residual {}", chol.residual);
    let scale = exact.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    assert!(scale > 0.0);
    let cg = CgParams {
        tolerance: 1e-10,
        max_iterations: 5000,
    };
    let solvers: [(&str, Box<dyn LinearSolver>); 3] = [
        (
            "jacobi",
            Box::new(ConjugateGradient::new(cg, Jacobi::default())),
        ),
        ("identity", Box::new(ConjugateGradient::new(cg, Identity))),
        (
            "multigrid",
            Box::new(ConjugateGradient::new(cg, Multigrid::default())),
        ),
    ];
    for (name, mut solver) in solvers {
        let mut x = vec![0.0; system.unknowns()];
        let report = solver.solve(&system, &mut x).expect("cg");
        assert!(
            report.residual <= 1e-10 * 1.01,
            "{name} residual {}",
            report.residual
        );
        for (a, b) in x.iter().zip(&exact) {
            assert_abs_diff_eq!(*a, *b, epsilon = 1e-7 * scale);
        }
    }
}

/// u = A r with A = diag(1, 2, 3): the divergence model is exact for a linear field on
/// the lattice (as the gradient is): ⟨∇·u⟩ = tr A, to round-off.
#[test]
fn velocity_divergence_of_linear_field_is_exact() {
    fn check<V: Vector>() {
        let (l0, m, re) = (0.01, 5, 0.021);
        let (pts, list) = lattice::<V>(m, l0, re);
        let ctx = context(&pts, &list, l0, re);
        let u: Vec<V> = pts
            .iter()
            .map(|p| V::from_fn(|a| (a + 1) as f64 * p.get(a)))
            .collect();
        let trace: f64 = (1..=V::DIM).map(|a| a as f64).sum();
        let mut checked = 0;
        for (i, p) in pts.iter().enumerate() {
            if interior(*p, m, l0, re) {
                checked += 1;
                assert_abs_diff_eq!(
                    velocity_divergence(&ctx, &u, i),
                    trace,
                    epsilon = 1e-9 * trace
                );
            }
        }
        assert!(checked > 0);
    }
    check::<DVec2>();
    check::<DVec3>();
}

/// Under a uniform expansion u = c r the lattice scales as (1 + c t), so Dn/Dt must equal
/// the derivative of the number density of the scaled lattice, here by a central
/// difference (step 1e-5, truncation error ≈ 1e-10 relative): tolerance 1e-7 relative.
#[test]
fn number_density_rate_matches_derivative_of_scaled_lattice() {
    let (l0, m, re, c) = (0.01, 4, 0.021, 0.7);
    let (pts, list) = lattice::<DVec3>(m, l0, re);
    let ctx = context(&pts, &list, l0, re);
    let u: Vec<DVec3> = pts.iter().map(|p| *p * c).collect();
    let centre = pts.iter().position(|p| *p == DVec3::ZERO).unwrap();
    let rate = number_density_rate(&ctx, &StandardKernel, re, &u, centre);
    let n_at = |s: f64| -> f64 {
        pts.iter()
            .map(|p| StandardKernel.weight((*p * s).length(), re))
            .sum()
    };
    let h = 1e-5;
    let fd = c * (n_at(1.0 + h) - n_at(1.0 - h)) / (2.0 * h);
    assert!(rate < 0.0, "an expansion lowers n: {rate}");
    assert_abs_diff_eq!(rate, fd, epsilon = 1e-7 * fd.abs());
}

/// The provided `Kernel::derivative` (central difference of a user's kernel) and the
/// standard kernel's own derivative both agree with a finite difference of the weight
/// taken here, step 1e-6 (truncation error ~1e-12 r⁻⁴, tolerance 1e-6 relative), and are
/// zero outside the support.
#[test]
fn provided_kernel_derivative_matches_exact_slope() {
    struct Plain;
    impl Kernel for Plain {
        fn weight(&self, r: f64, re: f64) -> f64 {
            StandardKernel.weight(r, re)
        }
    }
    let re = 2.1;
    for r in [0.3, 1.0, 1.5, 2.0] {
        let h = 1e-6;
        let slope =
            (StandardKernel.weight(r + h, re) - StandardKernel.weight(r - h, re)) / (2.0 * h);
        let exact = StandardKernel.derivative(r, re);
        assert_abs_diff_eq!(exact, slope, epsilon = 1e-6 * slope.abs());
        assert_abs_diff_eq!(Plain.derivative(r, re), slope, epsilon = 1e-6 * slope.abs());
    }
    assert_eq!(Plain.derivative(2.5, re), 0.0);
    assert_eq!(StandardKernel.derivative(0.0, re), 0.0);
}

/// The three sources on one uniformly compressing lattice, u = −c r over a step Δt: the
/// lattice at r* = (1 − cΔt) r has n* − n⁰ ≈ Δt Dn/Dt, so the standard source with γ = 1,
/// and the higher-order source (KG 2009) agree to first order in cΔt = 1e-4 (tolerance
/// 1e-3 relative), the mixed source (TM 2010) is close, and each follows its formula.
#[test]
fn pressure_sources_agree_for_a_uniform_compression() {
    let (l0, m, re, c, dt, rho) = (0.01, 4, 0.021, 0.1, 1e-3, 1000.0);
    let (pts, _) = lattice::<DVec3>(m, l0, re);
    let squeezed: Vec<DVec3> = pts.iter().map(|p| *p * (1.0 - c * dt)).collect();
    let list = neighbor_list(&squeezed, m, l0, re);
    let ctx = context(&squeezed, &list, l0, re);
    let u: Vec<DVec3> = squeezed.iter().map(|p| *p * -c).collect();
    let mut n = Vec::new();
    number_density(&list, &mut n);
    let input = SourceInput {
        ctx,
        kernel: &StandardKernel,
        re,
        velocities: &u,
        n_star: &n,
        density: rho,
        dt,
    };
    let i = squeezed.iter().position(|p| *p == DVec3::ZERO).unwrap();
    let n0 = ctx.lattice().n0;
    let deviation = (n[i] - n0) / n0;
    assert!(deviation > 0.0);
    let standard = PressureSource::NumberDensity { relaxation: 1.0 }.evaluate(&input, i);
    assert_abs_diff_eq!(standard, -rho / (dt * dt) * deviation, epsilon = 1e-9);
    let hs = PressureSource::HigherOrder.evaluate(&input, i);
    let rate = number_density_rate(&ctx, &StandardKernel, re, &u, i);
    assert_abs_diff_eq!(hs, -rho / (n0 * dt) * rate, epsilon = 1e-9 * hs.abs());
    // ECS (Khayyer & Gotoh 2011): the HS scaled by 1 + |ε| plus a density term whose
    // relaxation is |Δt Dn/Dt / n⁰|; for this compression both parts push the same way
    // as the HS (a larger repulsion), by a relative amount of order ε = 3e-4.
    let ecs = PressureSource::ErrorCompensating.evaluate(&input, i);
    let adaptive = (dt * rate / n0).abs();
    let expected = hs * (1.0 + deviation) - adaptive * rho / (dt * dt) * deviation;
    assert_abs_diff_eq!(ecs, expected, epsilon = 1e-12 * ecs.abs());
    assert!(ecs < hs && ecs > hs * (1.0 + 3.0 * deviation));
    let gamma = 0.01;
    let mixed = PressureSource::Mixed { relaxation: gamma }.evaluate(&input, i);
    // Its divergence part, (ρ/Δt) ∇·u, against the exact ∇·u = −d c of u = −c r: the
    // MPS divergence model is exact for a linear field on a full lattice up to the factor
    // n*/n⁰ = 1 + O(d c Δt) = 1 + 3e-4 (tolerance 1e-3); the relaxation part is γ times
    // the standard source.
    let relaxation = gamma * standard;
    assert_abs_diff_eq!(
        mixed - relaxation,
        rho / dt * (-3.0 * c),
        epsilon = 1e-3 * (rho / dt * 3.0 * c)
    );
    assert!(
        hs < 0.0,
        "compression gives a negative source (positive pressure)"
    );
    assert_abs_diff_eq!(hs, standard, epsilon = 1e-3 * standard.abs());
    // The divergence model and −(1/n⁰) Dn/Dt are different discretisations of ∇·u that
    // agree only as rₑ/l₀ grows (here they differ by 6%): same sign, within 10%.
    assert!(mixed < 0.0);
    assert_abs_diff_eq!(mixed, standard, epsilon = 0.1 * standard.abs());
}

/// CMPS (Khayyer & Gotoh 2008): on a jittered lattice with an arbitrary pressure field
/// the pair terms cancel, so Σᵢ ⟨∇P⟩ᵢ = 0 to round-off (1e-12 of Σᵢ |⟨∇P⟩ᵢ|), while the
/// minimum-pressure form leaves a net force of the order of the terms themselves.
#[test]
fn corrected_gradient_conserves_momentum() {
    let (l0, m, re) = (0.01, 6, 0.021);
    let (pts, _) = lattice::<DVec2>(m, l0, re);
    let mut rnd = uniform(12345);
    let jittered = jitter(&pts, 0.2 * l0, &mut rnd);
    let list = neighbor_list(&jittered, m, l0, re);
    let ctx = context(&jittered, &list, l0, re);
    let pressure: Vec<f64> = (0..jittered.len())
        .map(|_| 1000.0 * (rnd() + 0.5))
        .collect();
    let p_hat: Vec<f64> = (0..jittered.len())
        .map(|i| minimum_neighbor_pressure(&ctx, &pressure, i))
        .collect();
    let (mut net, mut scale) = (DVec2::ZERO, 0.0);
    let mut net_min = DVec2::ZERO;
    for i in 0..jittered.len() {
        let g = corrected_pressure_gradient(&ctx, &pressure, &p_hat, i);
        net += g;
        scale += g.length();
        net_min += pressure_gradient(&ctx, &pressure, GradientForm::MinimumPressure, i);
    }
    assert!(scale > 0.0);
    assert!(net.length() <= 1e-12 * scale, "net {net:?} of {scale}");
    assert!(net_min.length() > 1e-3 * scale, "P̂ form net {net_min:?}");
}

/// Hydrostatic pressure P = P₀ + ρ g·r on a packing jittered by ±0.1 l₀: the
/// piezometric form returns ⟨∇P⟩ = ρ g at every interior particle to round-off (its
/// piezometric pressure is uniform, so no pair term is left), where the
/// minimum-pressure form is off by up to 84% (2D) and 63% (3D) of ρ g at some particle
/// (printed with `--nocapture`; asserted: over 20%), its repulsion (Pᵢ − P̂ᵢ) Σ rᵢⱼ w/r² being ~ ρ g rₑ times the
/// packing's asymmetry: on such a packing the minimum-pressure form cannot hold water at
/// rest, the piezometric one can.
fn check_piezometric_gradient<V: Vector>() {
    let (l0, m, re) = (0.01, 5, 0.021);
    let (pts, _) = lattice::<V>(m, l0, re);
    let jittered = jitter(&pts, 0.2 * l0, &mut uniform(987654321));
    let list = neighbor_list(&jittered, m, l0, re);
    let ctx = context(&jittered, &list, l0, re);
    let rho_g = V::unit(V::DIM - 1) * (-1000.0 * 9.81);
    let pressure: Vec<f64> = jittered.iter().map(|r| 2000.0 + rho_g.dot(*r)).collect();
    let (mut checked, mut worst_min) = (0, 0.0f64);
    for (i, p) in pts.iter().enumerate() {
        if !interior(*p, m, l0, re) {
            continue;
        }
        checked += 1;
        let g = piezometric_pressure_gradient(&ctx, &pressure, rho_g, false, i);
        for a in 0..V::DIM {
            assert_abs_diff_eq!(g.get(a), rho_g.get(a), epsilon = 1e-9 * rho_g.length());
        }
        let g_min = pressure_gradient(&ctx, &pressure, GradientForm::MinimumPressure, i);
        worst_min = worst_min.max((g_min - rho_g).length() / rho_g.length());
    }
    assert!(checked > 0);
    println!(
        "{}D: the minimum-pressure form's largest error {:.0}% of rho g",
        V::DIM,
        100.0 * worst_min
    );
    assert!(
        worst_min > 0.2,
        "minimum-pressure form's worst error {worst_min}"
    );
}

#[test]
fn piezometric_gradient_holds_hydrostatic_pressure_on_a_disordered_packing() {
    check_piezometric_gradient::<DVec2>();
    check_piezometric_gradient::<DVec3>();
}

/// The neighbour-count surface criterion: with the density threshold out of the way
/// (β = 0.01), an interior lattice particle has all N⁰ = 12 neighbours (2D, rₑ = 2.1 l₀)
/// and is not on the surface; a particle on a straight edge has 8 (4 fewer on the
/// missing side) < 0.85 · 12 and is, and so is a corner particle (5).
#[test]
fn neighbour_count_criterion_marks_edges_not_interior() {
    let (l0, m, re) = (0.01, 4, 0.021);
    let (pts, list) = lattice::<DVec2>(m, l0, re);
    let ctx = context(&pts, &list, l0, re);
    let density = vec![ctx.lattice().n0; pts.len()];
    let criterion = FreeSurfaceCriterion {
        beta: 0.01,
        neighbor_ratio: Some(0.85),
        ..FreeSurfaceCriterion::default()
    };
    let mut surface = Vec::new();
    free_surface::detect(
        &criterion,
        &density,
        &list,
        ctx.lattice().n0,
        ctx.lattice().neighbors,
        &mut surface,
    );
    assert_eq!(ctx.lattice().neighbors, 12);
    let find = |x: f64, y: f64| {
        pts.iter()
            .position(|p| (p.x - x).abs() < 1e-12 && (p.y - y).abs() < 1e-12)
            .unwrap()
    };
    let edge = m as f64 * l0;
    assert!(!surface[find(0.0, 0.0)]);
    assert!(surface[find(edge, 0.0)]);
    assert!(surface[find(edge, edge)]);
    let interior = pts
        .iter()
        .enumerate()
        .filter(|(_, p)| interior(**p, m, l0, re))
        .all(|(i, _)| !surface[i]);
    assert!(interior);
}

/// The collision correction (Koshizuka et al. 1998) on two isolated particles flying at
/// each other at 1 m/s without gravity: once closer than δ l₀ they exchange momentum as
/// in an inelastic collision, so afterwards each moves back at e · 1 m/s (e = 0.2),
/// total momentum stays zero, and the kinetic energy falls by e². Tolerance 1e-12. At
/// either stage of the step the pair comes no closer than δ l₀ less one step's approach,
/// 2 u Δt.
fn collision_reverses_approach_with_restitution(stage: mps::CollisionStage) {
    use mps::scene::geometry::{BoxShape, Tank};
    use mps::{Collision, Parameters, Simulation, TimeStep};
    let (l0, e, dt, delta) = (0.01, 0.2, 1e-4, 0.5);
    let a = BoxShape::new(DVec2::new(0.5, 0.5), DVec2::new(0.5 + l0, 0.5 + l0));
    let b = BoxShape::new(DVec2::new(0.52, 0.5), DVec2::new(0.52 + l0, 0.5 + l0));
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            gravity: DVec2::ZERO,
            time_step: TimeStep::Fixed(dt),
            collision: Some(Collision {
                distance_over_l0: delta,
                restitution: e,
                stage,
            }),
            ..Parameters::default()
        })
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(1.0, 1.0), 4.0 * l0))
        .fluid_moving(a, DVec2::new(1.0, 0.0))
        .fluid_moving(b, DVec2::new(-1.0, 0.0))
        .build()
        .unwrap();
    assert_eq!(sim.fluid_count(), 2);
    let mut closest = f64::INFINITY;
    for _ in 0..200 {
        sim.step().unwrap();
        closest = closest.min(sim.positions()[1].x - sim.positions()[0].x);
    }
    let (ua, ub) = (sim.velocities()[0], sim.velocities()[1]);
    assert_abs_diff_eq!(ua.x, -e, epsilon = 1e-12);
    assert_abs_diff_eq!(ub.x, e, epsilon = 1e-12);
    assert_abs_diff_eq!(ua.x + ub.x, 0.0, epsilon = 1e-12);
    assert_abs_diff_eq!(ua.y, 0.0, epsilon = 1e-12);
    assert!(
        closest >= delta * l0 - 2.0 * dt - 1e-12,
        "{stage:?}: the pair closed to {closest} m"
    );
}

#[test]
fn collision_on_the_corrected_velocities_reverses_approach() {
    collision_reverses_approach_with_restitution(mps::CollisionStage::Corrected);
}

#[test]
fn collision_on_the_predicted_state_reverses_approach() {
    collision_reverses_approach_with_restitution(mps::CollisionStage::Predicted);
}

/// A particle at rest with twelve partners on a ring of radius 0.4 l₀ around it, all
/// flying at it at 1 m/s (no gravity; more partners than the predicted stage keeps on
/// the stack): one step of the collision on the predicted state. The impulses of a
/// fluid pair are equal and opposite, so the total momentum stays zero, the centre
/// stays at rest by symmetry, the ring's particles all reverse with one radial speed,
/// and the kinetic energy falls. The pressure, which so dense a cluster would raise to
/// megapascals, is made negligible by a source relaxation γ = 1e-30, so that only the
/// collision acts. Tolerance 1e-12 m/s.
#[test]
fn collision_on_the_predicted_state_with_many_partners() {
    use mps::scene::geometry::{BoxShape, Tank};
    use mps::{Collision, CollisionStage, Parameters, Simulation, TimeStep};
    let (l0, n) = (0.01, 12);
    let block = BoxShape::new(DVec2::new(0.3, 0.3), DVec2::new(0.3 + 13.0 * l0, 0.3 + l0));
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            gravity: DVec2::ZERO,
            time_step: TimeStep::Fixed(1e-5),
            source: mps::PressureSource::NumberDensity { relaxation: 1e-30 },
            collision: Some(Collision::at(CollisionStage::Predicted)),
            ..Parameters::default()
        })
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(1.0, 1.0), 4.0 * l0))
        .fluid(block)
        .build()
        .unwrap();
    assert_eq!(sim.fluid_count(), n + 1);
    let centre = DVec2::new(0.5, 0.5);
    let dirs: Vec<DVec2> = (0..n)
        .map(|k| DVec2::from_angle(std::f64::consts::TAU * k as f64 / n as f64))
        .collect();
    sim.fluid_positions_mut()[0] = centre;
    sim.fluid_velocities_mut()[0] = DVec2::ZERO;
    for (k, d) in dirs.iter().enumerate() {
        sim.fluid_positions_mut()[k + 1] = centre + *d * (0.4 * l0);
        sim.fluid_velocities_mut()[k + 1] = -*d;
    }
    let energy = |s: &Simulation<DVec2>| {
        s.velocities()[..n + 1]
            .iter()
            .map(|u| u.length_squared())
            .sum::<f64>()
    };
    let before = energy(&sim);
    sim.step().unwrap();
    let u = &sim.velocities()[..n + 1];
    let momentum = u.iter().fold(DVec2::ZERO, |a, v| a + *v);
    assert_abs_diff_eq!(momentum.length(), 0.0, epsilon = 1e-12);
    assert_abs_diff_eq!(u[0].length(), 0.0, epsilon = 1e-12);
    let radial: Vec<f64> = dirs.iter().zip(&u[1..]).map(|(d, v)| v.dot(*d)).collect();
    assert!(radial[0] > 0.0, "the ring still closes in: {}", radial[0]);
    for r in &radial {
        assert_abs_diff_eq!(*r, radial[0], epsilon = 1e-12);
    }
    assert!(energy(&sim) < before);
}

/// Random particle clouds (2D and 3D, uniform in a box, some pairs far closer than l₀):
/// the cell-grid neighbour list holds exactly the pairs a brute-force search finds within
/// the larger radius, with the weight of each radius, each row in the same order for any
/// rebuild; with equal radii one set of entries serves both.
fn neighbour_list_matches_brute_force<V: Vector>(seed: u64) {
    let mut state = seed;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let (side, re, re_lap) = (0.2, 0.021, 0.031);
    for count in [1usize, 2, 50, 700] {
        let pts: Vec<V> = (0..count).map(|_| V::from_fn(|_| side * next())).collect();
        let rows = count - count / 5; // the last fifth owns no row, as dummies
        let mut grid = CellGrid::new(V::ZERO, V::splat(side), re_lap).expect("small grid");
        grid.bin(&pts).expect("inside");
        let mut list = NeighborList::default();
        list.rebuild(&grid, &pts, rows, &StandardKernel, re, re_lap);
        assert_eq!(list.rows(), rows);
        let mut pairs = 0;
        for i in 0..rows {
            let mut expected: Vec<usize> = (0..count)
                .filter(|&j| j != i && (pts[j] - pts[i]).length() < re_lap)
                .collect();
            let mut got: Vec<usize> = list.of(i).iter().map(|nb| nb.j as usize).collect();
            assert_eq!(list.laplacian_of(i).len(), list.of(i).len());
            for (nb, lap) in list.of(i).iter().zip(list.laplacian_of(i)) {
                let r = (pts[nb.j as usize] - pts[i]).length();
                assert_eq!(lap.j, nb.j);
                assert_eq!(nb.w, StandardKernel.weight(r, re));
                assert_eq!(lap.w, StandardKernel.weight(r, re_lap));
            }
            expected.sort_unstable();
            got.sort_unstable();
            assert_eq!(got, expected, "row {i} of {count} ({}D)", V::DIM);
            pairs += got.len();
        }
        assert_eq!(list.pairs(), pairs);
        let mut again = NeighborList::default();
        again.rebuild(&grid, &pts, rows, &StandardKernel, re, re_lap);
        for i in 0..rows {
            assert_eq!(again.of(i), list.of(i));
            assert_eq!(again.laplacian_of(i), list.laplacian_of(i));
        }
        // Equal radii: one set of entries serves both.
        let mut single = NeighborList::default();
        single.rebuild(&grid, &pts, rows, &StandardKernel, re_lap, re_lap);
        for i in 0..rows {
            assert_eq!(single.laplacian_of(i), single.of(i));
            assert_eq!(single.of(i), list.laplacian_of(i));
        }
    }
}

#[test]
fn neighbour_list_matches_brute_force_on_random_clouds() {
    for seed in [1, 2, 3] {
        neighbour_list_matches_brute_force::<DVec2>(seed);
        neighbour_list_matches_brute_force::<DVec3>(seed);
    }
}

/// Two blocks of water far apart, one sealed (no free-surface particle in reach) and one
/// with a free surface: the sealed one is labelled, its source balanced to zero sum (the
/// compatibility condition of a pure Neumann problem), and the gauge shifts its pressure
/// so that its minimum is zero without changing its differences; the other is untouched.
#[test]
fn sealed_cluster_is_found_balanced_and_gauged() {
    let (l0, re) = (0.01, 0.021);
    let mut pts: Vec<DVec2> = Vec::new();
    for offset in [0.0, 1.0] {
        for a in 0..6 {
            for b in 0..6 {
                pts.push(DVec2::new(offset + a as f64 * l0, b as f64 * l0));
            }
        }
    }
    let mut grid = CellGrid::new(DVec2::splat(-0.1), DVec2::new(1.2, 0.2), re).expect("small grid");
    grid.bin(&pts).expect("inside");
    let mut list = NeighborList::default();
    list.rebuild(&grid, &pts, pts.len(), &StandardKernel, re, re);
    let c = StandardKernel.lattice_constants::<DVec2>(l0, re);
    let ctx = OperatorContext::new(&pts, &list, c, c, pts.len()).expect("consistent context");
    // The second block's top row is free surface.
    let surface: Vec<bool> = pts.iter().map(|p| p.x > 0.5 && p.y > 0.045).collect();
    let coeffs = PoissonCoefficients {
        density: 1000.0,
        dt: 1e-3,
        compressibility: 4.5e-10,
        spacing: l0,
    };
    let mut system = PressureSystem::default();
    system.assemble(&ctx, &surface, |i| 1.0 + pts[i].y, |_, nb| nb.w, &coeffs);
    let mut label = Vec::new();
    let sealed = system.sealed_clusters(&mut label);
    assert_eq!(sealed, 36, "the whole first block and nothing else");
    let first: Vec<bool> = (0..label.len())
        .map(|r| pts[system.particle(r)].x < 0.5)
        .collect();
    let in_first = |r: usize| first[r];
    for (r, &l) in label.iter().enumerate() {
        assert_eq!(l != u32::MAX, in_first(r), "row {r}");
    }
    let before: Vec<f64> = system.rhs().to_vec();
    system.balance_sealed_sources(&label);
    let sum: f64 = (0..label.len())
        .filter(|&r| in_first(r))
        .map(|r| system.rhs()[r])
        .sum();
    assert_abs_diff_eq!(
        sum,
        0.0,
        epsilon = 1e-12 * before.iter().map(|b| b.abs()).sum::<f64>()
    );
    for r in (0..label.len()).filter(|&r| !in_first(r)) {
        assert_eq!(system.rhs()[r], before[r]);
    }
    let x0: Vec<f64> = (0..label.len()).map(|r| 5.0 + r as f64).collect();
    let mut x = x0.clone();
    // Every row counts as fluid; the top layer is the sealed block's highest row.
    system.gauge_sealed(&label, &mut x, usize::MAX, 0.5 * l0, |i| pts[i].y);
    let sealed_rows: Vec<usize> = (0..label.len()).filter(|&r| in_first(r)).collect();
    let top = sealed_rows
        .iter()
        .map(|&r| pts[system.particle(r)].y)
        .fold(f64::MIN, f64::max);
    let layer: Vec<f64> = sealed_rows
        .iter()
        .filter(|&&r| pts[system.particle(r)].y >= top - 0.5 * l0)
        .map(|&r| x[r])
        .collect();
    assert!(layer.len() > 1);
    assert_abs_diff_eq!(
        layer.iter().sum::<f64>() / layer.len() as f64,
        0.0,
        epsilon = 1e-12
    );
    let shift = x0[sealed_rows[0]] - x[sealed_rows[0]];
    for &r in &sealed_rows {
        assert_abs_diff_eq!(x0[r] - x[r], shift, epsilon = 1e-12);
    }
    for r in (0..label.len()).filter(|&r| !in_first(r)) {
        assert_eq!(x[r], x0[r]);
    }
}

/// An inconsistent context is an error, not a later panic inside an operator.
#[test]
fn inconsistent_operator_contexts_are_rejected() {
    use mps::operators::ContextError;
    let (l0, re) = (0.01, 0.021);
    let (pts, list) = lattice::<DVec2>(3, l0, re);
    let c = StandardKernel.lattice_constants::<DVec2>(l0, re);
    let n = pts.len();
    assert!(OperatorContext::new(&pts, &list, c, c, n).is_ok());
    assert!(matches!(
        OperatorContext::new(&pts, &list, c, c, n + 1),
        Err(ContextError::PressureParticles { .. })
    ));
    // A list with rows for half the particles cannot serve all of them.
    let mut grid = CellGrid::new(DVec2::splat(-0.05), DVec2::splat(0.05), re).expect("grid");
    grid.bin(&pts).expect("inside");
    let mut half = NeighborList::default();
    half.rebuild(&grid, &pts, n / 2, &StandardKernel, re, re);
    assert!(matches!(
        OperatorContext::new(&pts, &half, c, c, n),
        Err(ContextError::Rows { .. })
    ));
    // A list built for these particles, used with fewer positions.
    assert!(matches!(
        OperatorContext::new(&pts[..n / 2], &half, c, c, n / 2),
        Err(ContextError::Neighbor { .. })
    ));
    let mut bad = c;
    bad.lambda = f64::NAN;
    assert!(matches!(
        OperatorContext::new(&pts, &list, bad, c, n),
        Err(ContextError::Lattice { .. })
    ));
}

/// The neighbour-distribution vector on a lattice cut flat at the top (y ≤ 0 kept):
/// it vanishes inside, equals the analytic half-space value |F⁰| of
/// `flat_surface_asymmetry` in the top row (to round-off) and points down, into the fluid;
/// the second row's is the fraction of |F⁰| that `Asymmetry::default`'s α = 0.5 must
/// exceed (computed by hand on the lattice: 0.027 and 0.017 at rₑ = 2.1 l₀ in 2D and 3D,
/// 0.254 and 0.270 at 3.1 l₀; to 0.002). With every top-layer
/// particle's n* set below β n⁰, the asymmetry test keeps the top row on the surface and
/// takes a disordered interior particle (n* < β n⁰ but a full support) off it.
#[test]
fn asymmetry_vector_on_a_flat_surface() {
    fn check<V: Vector>(re_l0: f64, second: f64) {
        let (l0, m) = (0.01, 8);
        let re = re_l0 * l0;
        let (all, _) = lattice::<V>(m, l0, re);
        let up = V::DIM - 1;
        let pts: Vec<V> = all.into_iter().filter(|p| p.get(up) <= 1e-12).collect();
        let list = neighbor_list(&pts, m, l0, re);
        let ctx = context(&pts, &list, l0, re);
        let flat = free_surface::flat_surface_asymmetry::<V, _>(&StandardKernel, l0, re);
        let at = |h: f64| {
            pts.iter()
                .position(|p| {
                    (0..V::DIM).all(|k| (p.get(k) - if k == up { h } else { 0.0 }).abs() < 1e-12)
                })
                .unwrap()
        };
        let top = free_surface::asymmetry_vector(&ctx, at(0.0));
        assert_abs_diff_eq!(top.length(), flat, epsilon = 1e-12 * flat);
        assert!(top.get(up) < 0.0, "F points into the fluid");
        let f2 = free_surface::asymmetry_vector(&ctx, at(-l0)).length();
        assert_abs_diff_eq!(f2 / flat, second, epsilon = 0.002);
        let deep = free_surface::asymmetry_vector(&ctx, at(-3.0 * l0)).length();
        assert_abs_diff_eq!(deep, 0.0, epsilon = 1e-12 * flat);
        // Every particle flagged (n* = 0.93 n⁰ < β n⁰): the test keeps the top row and
        // clears the interior.
        let density = vec![0.93 * ctx.lattice().n0; pts.len()];
        let mut surface = vec![true; pts.len()];
        free_surface::narrow_by_asymmetry(
            &Asymmetry::default(),
            &ctx,
            &density,
            flat,
            &mut surface,
        );
        assert!(surface[at(0.0)]);
        assert!(!surface[at(-l0)]);
        assert!(!surface[at(-3.0 * l0)]);
        // Below β_c n⁰ a particle is on the surface whatever its neighbours.
        let thin = vec![0.7 * ctx.lattice().n0; pts.len()];
        let mut surface = vec![true; pts.len()];
        free_surface::narrow_by_asymmetry(&Asymmetry::default(), &ctx, &thin, flat, &mut surface);
        assert!(surface[at(-3.0 * l0)]);
    }
    check::<DVec2>(2.1, 0.027);
    check::<DVec2>(3.1, 0.254);
    check::<DVec3>(2.1, 0.017);
    check::<DVec3>(3.1, 0.270);
}

/// Particle shifting on the lattice: ∇C is zero on the perfect lattice, so nothing moves;
/// a particle displaced by ε = 0.1 l₀ is shifted back towards its lattice point, by
/// exactly −A l₀ |u| Δt ∇C, and ∇C matches a central difference of n(r)/n⁰ in the moved
/// particle's position (to 1e-6 relative: ∇C is the exact gradient of its own number
/// density). With the cap at 1e-4 l₀ the shift is 1e-4 l₀ long.
#[test]
fn shifting_restores_a_displaced_particle() {
    let (l0, m, re) = (0.01, 5, 0.021);
    let (mut pts, _) = lattice::<DVec2>(m, l0, re);
    let centre = pts.iter().position(|p| p.length() < 1e-12).unwrap();
    let list = neighbor_list(&pts, m, l0, re);
    let speed = DVec2::new(0.5, 0.0);
    let (dt, a) = (1e-3, 2.0);
    let velocities = vec![speed; pts.len()];
    let surface = vec![false; pts.len()];
    {
        let ctx = context(&pts, &list, l0, re);
        let g = concentration_gradient(&ctx, &StandardKernel, re, centre);
        assert_abs_diff_eq!(g.length(), 0.0, epsilon = 1e-9);
    }
    let eps = DVec2::new(0.1 * l0, 0.05 * l0);
    pts[centre] += eps;
    let list = neighbor_list(&pts, m, l0, re);
    let ctx = context(&pts, &list, l0, re);
    let g = concentration_gradient(&ctx, &StandardKernel, re, centre);
    let n0 = ctx.lattice().n0;
    let n_at = |q: DVec2| -> f64 {
        pts.iter()
            .enumerate()
            .filter(|(j, _)| *j != centre)
            .map(|(_, p)| StandardKernel.weight((*p - q).length(), re))
            .sum::<f64>()
            / n0
    };
    let h = 1e-7;
    for k in 0..2 {
        let e = DVec2::from_fn(|c| if c == k { h } else { 0.0 });
        let fd = (n_at(pts[centre] + e) - n_at(pts[centre] - e)) / (2.0 * h);
        assert_abs_diff_eq!(g.get(k), fd, epsilon = 1e-6 * g.length());
    }
    let input = |max: f64| ShiftInput {
        ctx,
        kernel: &StandardKernel,
        re,
        velocities: &velocities,
        surface: &surface,
        fluid: pts.len(),
        coefficient: a,
        speed: ShiftingSpeed::Absolute,
        max,
        l0,
        dt,
    };
    let d = shift(&input(l0), centre);
    assert!(
        d.dot(eps) < 0.0,
        "the shift points back to the lattice point"
    );
    let expected = g * -(a * l0 * speed.length() * dt);
    assert_abs_diff_eq!(d.x, expected.x, epsilon = 1e-15);
    assert_abs_diff_eq!(d.y, expected.y, epsilon = 1e-15);
    let capped = shift(&input(1e-4 * l0), centre);
    assert_abs_diff_eq!(capped.length(), 1e-4 * l0, epsilon = 1e-15);
}

/// The relative shifting speed Uᵢ = |uᵢ − ūᵢ|, ūᵢ = Σⱼ wᵢⱼ uⱼ / Σⱼ wᵢⱼ over the fluid
/// neighbours, against the weighted mean computed here from the kernel; a uniform motion
/// U added to every particle changes neither the speed nor the shift (which is then the
/// absolute-speed shift of the field without U), and water moving as a whole is not
/// shifted (to round-off: ū is U to the last bits).
#[test]
fn relative_shifting_speed_ignores_a_uniform_motion() {
    let (l0, m, re) = (0.01, 5, 0.021);
    let (mut pts, _) = lattice::<DVec2>(m, l0, re);
    let centre = pts.iter().position(|p| p.length() < 1e-12).unwrap();
    pts[centre] += DVec2::new(0.1 * l0, 0.05 * l0);
    let list = neighbor_list(&pts, m, l0, re);
    let ctx = context(&pts, &list, l0, re);
    let surface = vec![false; pts.len()];
    // A velocity field that varies across the kernel: u = (x²/l₀, x y/l₀) m/s.
    let field: Vec<DVec2> = pts
        .iter()
        .map(|p| DVec2::new(p.x * p.x / l0, p.x * p.y / l0))
        .collect();
    let uniform = DVec2::new(3.0, -2.0);
    let carried: Vec<DVec2> = field.iter().map(|u| *u + uniform).collect();
    let still = vec![uniform; pts.len()];
    fn input<'a>(
        ctx: OperatorContext<'a, DVec2>,
        velocities: &'a [DVec2],
        surface: &'a [bool],
        speed: ShiftingSpeed,
    ) -> ShiftInput<'a, DVec2, StandardKernel> {
        let (l0, re) = (0.01, 0.021);
        ShiftInput {
            ctx,
            kernel: &StandardKernel,
            re,
            velocities,
            surface,
            fluid: velocities.len(),
            coefficient: 2.0,
            speed,
            max: l0,
            l0,
            dt: 1e-3,
        }
    }
    let (mut sum, mut weight) = (DVec2::ZERO, 0.0);
    for (j, p) in pts.iter().enumerate() {
        let r = (*p - pts[centre]).length();
        if j != centre && r < re {
            let w = StandardKernel.weight(r, re);
            sum += field[j] * w;
            weight += w;
        }
    }
    let expected = (field[centre] - sum / weight).length();
    let relative = ShiftingSpeed::Relative;
    assert_relative_eq!(
        shifting_speed(&input(ctx, &field, &surface, relative), centre),
        expected,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        shifting_speed(&input(ctx, &carried, &surface, relative), centre),
        expected,
        max_relative = 1e-9
    );
    let moved = shift(&input(ctx, &carried, &surface, relative), centre);
    let alone = shift(&input(ctx, &field, &surface, relative), centre);
    assert_abs_diff_eq!(
        (moved - alone).length(),
        0.0,
        epsilon = 1e-9 * alone.length()
    );
    let still_shift = shift(&input(ctx, &still, &surface, relative), centre);
    assert!(still_shift.length() < 1e-12 * l0, "{still_shift}");
    // The absolute speed is the carried particle's own.
    assert_relative_eq!(
        shifting_speed(
            &input(ctx, &carried, &surface, ShiftingSpeed::Absolute),
            centre
        ),
        carried[centre].length(),
        max_relative = 1e-15
    );
}
