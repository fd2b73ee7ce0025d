//! The velocity divergence and the rate of change of the number density, the two
//! kinematic quantities the pressure-equation sources of [`crate::pressure::source`] are built from.

use crate::operators::OperatorContext;
use crate::operators::kernel::Kernel;
use crate::space::Vector;

/// ⟨∇·u⟩ᵢ = (d/n⁰) Σ_{j≠i} (uⱼ − uᵢ)·(rⱼ − rᵢ) wᵢⱼ / |rⱼ − rᵢ|² (the divergence model of
/// Koshizuka & Oka 1996, the gradient model applied to a vector field), over every
/// neighbour: wall and dummy particles carry their solid's velocity (zero for a standing
/// one).
#[inline]
pub fn velocity_divergence<V: Vector>(ctx: &OperatorContext<'_, V>, u: &[V], i: usize) -> f64 {
    let (ri, ui) = (ctx.positions[i], u[i]);
    let mut s = 0.0;
    for nb in ctx.neighbors.of(i) {
        if nb.w != 0.0 {
            let j = nb.j as usize;
            let d = ctx.positions[j] - ri;
            s += (u[j] - ui).dot(d) * nb.w / d.length_squared();
        }
    }
    s * ctx.dim() / ctx.lattice.n0
}

/// Dnᵢ/Dt = Σ_{j≠i} w′(|rᵢⱼ|) (rᵢⱼ·uᵢⱼ)/|rᵢⱼ|, with rᵢⱼ = rⱼ − rᵢ and uᵢⱼ = uⱼ − uᵢ: the
/// exact time derivative of the number density nᵢ along the particle velocities
/// (Khayyer & Gotoh 2009). For the standard kernel w′ = −rₑ/r², so
/// Dnᵢ/Dt = −Σ rₑ (rᵢⱼ·uᵢⱼ)/|rᵢⱼ|³.
#[inline]
pub fn number_density_rate<V: Vector, K: Kernel>(
    ctx: &OperatorContext<'_, V>,
    kernel: &K,
    re: f64,
    u: &[V],
    i: usize,
) -> f64 {
    let (ri, ui) = (ctx.positions[i], u[i]);
    let mut s = 0.0;
    for nb in ctx.neighbors.of(i) {
        if nb.w != 0.0 {
            let j = nb.j as usize;
            let d = ctx.positions[j] - ri;
            let r = d.length();
            s += kernel.derivative(r, re) * (u[j] - ui).dot(d) / r;
        }
    }
    s
}
