//! The pressure gradient model (SPEC §3, paper eq. 5).
//!
//! ⟨∇P⟩ᵢ = (d/n⁰) Σ_{j≠i} (Pⱼ − P̂ᵢ)(rⱼ − rᵢ) wᵢⱼ / |rⱼ − rᵢ|², summed over the neighbours
//! that carry a pressure (fluid and wall particles).

use crate::operators::OperatorContext;
use crate::space::Vector;

/// Which reference pressure P̂ᵢ the gradient subtracts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GradientForm {
    /// P̂ᵢ = min(Pᵢ, minⱼ Pⱼ) over the neighbours (Koshizuka & Oka 1996): every pair term
    /// is repulsive, which keeps particles from clustering. The standard choice.
    #[default]
    MinimumPressure,
    /// P̂ᵢ = Pᵢ, as the seed paper writes eq. 5. Exact for linear fields but allows
    /// attractive pair forces (tensile instability).
    Plain,
}

/// ⟨∇P⟩ᵢ for particle `i` (a row of the neighbour list).
#[inline]
pub fn pressure_gradient<V: Vector>(
    ctx: &OperatorContext<'_, V>,
    pressure: &[f64],
    form: GradientForm,
    i: usize,
) -> V {
    let nbs = ctx.neighbors.of(i);
    let pi = pressure[i];
    let p_hat = match form {
        GradientForm::Plain => pi,
        GradientForm::MinimumPressure => nbs
            .iter()
            .filter(|nb| nb.w != 0.0 && ctx.has_pressure(nb.j as usize))
            .map(|nb| pressure[nb.j as usize])
            .fold(pi, f64::min),
    };
    let ri = ctx.positions[i];
    let mut g = V::ZERO;
    for nb in nbs {
        let j = nb.j as usize;
        if nb.w != 0.0 && ctx.has_pressure(j) {
            let d = ctx.positions[j] - ri;
            g += d * ((pressure[j] - p_hat) * nb.w / d.length_squared());
        }
    }
    g * (ctx.dim() / ctx.lattice.n0)
}
