//! The Laplacian models: the standard one (paper eq. 6) and the higher-order Laplacian of
//! Khayyer & Gotoh (2010) for the pressure equation.
//!
//! Standard: ⟨∇²φ⟩ᵢ = (2d / (λ n⁰)) Σ_{j≠i} (φⱼ − φᵢ) wᵢⱼ, with the weights, n⁰ and λ of the
//! Laplacian radius rₑ,ₗₐₚ. λ makes the increase of variance match the analytic solution
//! of the diffusion equation (Koshizuka & Oka 1996).
//!
//! Higher order (HL): Khayyer & Gotoh (2010) take the divergence of the kernel-gradient
//! form pair by pair, ∇·(φᵢⱼ ∇wᵢⱼ), and arrive in 2D at the pair function
//! h(r) = w″(r) − w′(r)/r, 3 rₑ/r³ for the standard kernel. That is ∇²w − 2 w′/r, which
//! in d dimensions reads h(r) = w″(r) + (d − 3) w′(r)/r (2 rₑ/r³ in 3D for the standard
//! kernel), and ⟨∇²φ⟩ᵢ = C Σ_{j≠i} (φⱼ − φᵢ) h(rᵢⱼ). Its weight falls as 1/r³ instead of
//! 1/r, so the nearest neighbours, whose pressure differences carry the repulsion,
//! dominate. Khayyer & Gotoh take C = 1/n⁰; here C is set on the initial lattice, as λ
//! is for the standard model, so that ⟨∇²|r|²⟩ = 2d exactly there (their 1/n⁰ misses
//! that by the ratio of Σ h r² to 2d n⁰), and only the shape of h matters.

use crate::operators::OperatorContext;
use crate::operators::kernel::Kernel;
use crate::space::{Vector, stencil};

/// Which Laplacian the pressure Poisson equation uses (the viscous term always uses the
/// standard one).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum PressureLaplacian {
    /// The standard Laplacian (paper eq. 6), weights w(r) of the Laplacian radius.
    #[default]
    Standard,
    /// The higher-order Laplacian of Khayyer & Gotoh (2010): pair function
    /// h = w″ + (d − 3) w′/r over the Laplacian radius, normalised on the lattice.
    HigherOrder,
}

/// The higher-order Laplacian (HL) of Khayyer & Gotoh (2010) for one kernel, radius and
/// dimension: the pair weights that replace wᵢⱼ in the standard Laplacian's sum, so that
/// the factor 2d / (λ n⁰) of the standard model (Laplacian radius) stays in front.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HigherOrderLaplacian {
    /// Laplacian support radius rₑ,ₗₐₚ (m).
    re: f64,
    /// The dimension d.
    dim: f64,
    /// λ n⁰ / Σ_lattice h(r) r²: makes the HL sum exact for a quadratic field on the
    /// lattice.
    scale: f64,
}

impl HigherOrderLaplacian {
    /// The HL of `kernel` with support radius `re` (m) on the lattice of spacing `l0`,
    /// in the dimension of `V`; `None` when the lattice sum Σ h r² is not finite and
    /// positive (a kernel whose pair function is not a positive weight).
    pub fn new<V: Vector, K: Kernel>(kernel: &K, l0: f64, re: f64) -> Option<Self> {
        let dim = V::DIM as f64;
        let k = (re / l0).ceil() as i64;
        let (mut hr2, mut wr2) = (0.0, 0.0);
        for o in stencil::<V>(k) {
            let r2 = (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]) as f64 * l0 * l0;
            let r = r2.sqrt();
            if r == 0.0 || r >= re {
                continue;
            }
            hr2 += Self::pair_function(kernel, r, re, dim) * r2;
            wr2 += kernel.weight(r, re) * r2;
        }
        let scale = wr2 / hr2;
        (hr2.is_finite() && hr2 > 0.0 && scale.is_finite() && scale > 0.0).then_some(Self {
            re,
            dim,
            scale,
        })
    }

    /// The pair function h(r) = w″(r) + (d − 3) w′(r)/r for 0 < r < rₑ, zero outside.
    #[inline]
    pub fn pair_function<K: Kernel>(kernel: &K, r: f64, re: f64, dim: f64) -> f64 {
        if r <= 0.0 || r >= re {
            return 0.0;
        }
        kernel.second_derivative(r, re) + (dim - 3.0) * kernel.derivative(r, re) / r
    }

    /// The weight of a pair at distance `r` in place of w(r): (λ n⁰ / Σ h r²) h(r).
    #[inline]
    pub fn weight<K: Kernel>(&self, kernel: &K, r: f64) -> f64 {
        self.scale * Self::pair_function(kernel, r, self.re, self.dim)
    }

    /// ⟨∇²φ⟩ᵢ of a scalar field with the HL, over every neighbour of particle `i` inside
    /// the Laplacian radius.
    pub fn laplacian_scalar<V: Vector, K: Kernel>(
        &self,
        ctx: &OperatorContext<'_, V>,
        kernel: &K,
        phi: &[f64],
        i: usize,
    ) -> f64 {
        let ri = ctx.positions[i];
        let s: f64 = ctx
            .neighbors
            .laplacian_of(i)
            .iter()
            .filter(|nb| nb.w != 0.0)
            .map(|nb| {
                let j = nb.j as usize;
                (phi[j] - phi[i]) * self.weight(kernel, (ctx.positions[j] - ri).length())
            })
            .sum();
        s * laplacian_factor(ctx)
    }
}

/// ⟨∇²φ⟩ᵢ of a scalar field over every neighbour of particle `i`.
#[inline]
pub fn laplacian_scalar<V: Vector>(ctx: &OperatorContext<'_, V>, phi: &[f64], i: usize) -> f64 {
    let s: f64 = ctx
        .neighbors
        .laplacian_of(i)
        .iter()
        .map(|nb| (phi[nb.j as usize] - phi[i]) * nb.w)
        .sum();
    s * laplacian_factor(ctx)
}

/// ⟨∇²u⟩ᵢ of a vector field (component-wise) over every neighbour of particle `i`; used
/// for the viscous term ν∇²u.
#[inline]
pub fn laplacian_vector<V: Vector>(ctx: &OperatorContext<'_, V>, u: &[V], i: usize) -> V {
    let mut s = V::ZERO;
    for nb in ctx.neighbors.laplacian_of(i) {
        s += (u[nb.j as usize] - u[i]) * nb.w;
    }
    s * laplacian_factor(ctx)
}

/// The factor 2d / (λ n⁰) of the Laplacian radius.
#[inline]
pub fn laplacian_factor<V: Vector>(ctx: &OperatorContext<'_, V>) -> f64 {
    2.0 * ctx.dim() / (ctx.lattice_lap.lambda * ctx.lattice_lap.n0)
}
