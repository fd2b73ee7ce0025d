//! The Laplacian model (paper eq. 6).
//!
//! ⟨∇²φ⟩ᵢ = (2d / (λ n⁰)) Σ_{j≠i} (φⱼ − φᵢ) wᵢⱼ, with the weights, n⁰ and λ of the
//! Laplacian radius rₑ,ₗₐₚ. λ makes the increase of variance match the analytic solution
//! of the diffusion equation (Koshizuka & Oka 1996).

use crate::operators::OperatorContext;
use crate::space::Vector;

/// ⟨∇²φ⟩ᵢ of a scalar field over every neighbour of particle `i`.
#[inline]
pub fn laplacian_scalar<V: Vector>(ctx: &OperatorContext<'_, V>, phi: &[f64], i: usize) -> f64 {
    let s: f64 = ctx
        .neighbors
        .of(i)
        .iter()
        .map(|nb| (phi[nb.j as usize] - phi[i]) * nb.w_lap)
        .sum();
    s * laplacian_factor(ctx)
}

/// ⟨∇²u⟩ᵢ of a vector field (component-wise) over every neighbour of particle `i`; used
/// for the viscous term ν∇²u.
#[inline]
pub fn laplacian_vector<V: Vector>(ctx: &OperatorContext<'_, V>, u: &[V], i: usize) -> V {
    let mut s = V::ZERO;
    for nb in ctx.neighbors.of(i) {
        s += (u[nb.j as usize] - u[i]) * nb.w_lap;
    }
    s * laplacian_factor(ctx)
}

/// The factor 2d / (λ n⁰) of the Laplacian radius.
#[inline]
pub fn laplacian_factor<V: Vector>(ctx: &OperatorContext<'_, V>) -> f64 {
    2.0 * ctx.dim() / (ctx.lattice_lap.lambda * ctx.lattice_lap.n0)
}
