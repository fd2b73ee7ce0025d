//! The pressure gradient model (paper eq. 5).
//!
//! ⟨∇P⟩ᵢ = (d/n⁰) Σ_{j≠i} (Pⱼ − P̂ᵢ)(rⱼ − rᵢ) wᵢⱼ / |rⱼ − rᵢ|², summed over the neighbours
//! that carry a pressure (fluid and wall particles), or its corrected, momentum-conserving
//! form CMPS.

use crate::operators::OperatorContext;
use crate::space::Vector;

/// Which form of the gradient model the correction stage uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum GradientForm {
    /// P̂ᵢ = min(Pᵢ, minⱼ Pⱼ) over the neighbours (Koshizuka & Oka 1996): every pair term
    /// is repulsive, which keeps particles from clustering. The standard choice.
    #[default]
    MinimumPressure,
    /// P̂ᵢ = Pᵢ, as the seed paper writes eq. 5. Exact for linear fields but allows
    /// attractive pair forces (tensile instability).
    Plain,
    /// CMPS (Khayyer & Gotoh 2008, eq. 10):
    /// ⟨∇P⟩ᵢ = (d/n⁰) Σⱼ [(Pᵢ + Pⱼ) − (P̂ᵢ + P̂ⱼ)] rᵢⱼ wᵢⱼ / |rᵢⱼ|². The pair term is
    /// symmetric in i and j, so the pressure forces between fluid particles cancel in
    /// pairs and the total momentum is conserved; it stays repulsive like the
    /// minimum-pressure form.
    Corrected,
}

/// P̂ᵢ = min(Pᵢ, minⱼ Pⱼ) over the neighbours of `i` that carry a pressure.
#[inline]
pub fn minimum_neighbor_pressure<V: Vector>(
    ctx: &OperatorContext<'_, V>,
    pressure: &[f64],
    i: usize,
) -> f64 {
    ctx.neighbors
        .of(i)
        .iter()
        .filter(|nb| nb.w != 0.0 && ctx.has_pressure(nb.j as usize))
        .map(|nb| pressure[nb.j as usize])
        .fold(pressure[i], f64::min)
}

/// ⟨∇P⟩ᵢ for particle `i` (a row of the neighbour list) in the minimum-pressure or plain
/// form. For [`GradientForm::Corrected`] use [`corrected_pressure_gradient`], which needs
/// every particle's P̂.
#[inline]
pub fn pressure_gradient<V: Vector>(
    ctx: &OperatorContext<'_, V>,
    pressure: &[f64],
    form: GradientForm,
    i: usize,
) -> V {
    let p_hat = match form {
        GradientForm::Plain => pressure[i],
        GradientForm::MinimumPressure | GradientForm::Corrected => {
            minimum_neighbor_pressure(ctx, pressure, i)
        }
    };
    let ri = ctx.positions[i];
    let mut g = V::ZERO;
    for nb in ctx.neighbors.of(i) {
        let j = nb.j as usize;
        if nb.w != 0.0 && ctx.has_pressure(j) {
            let d = ctx.positions[j] - ri;
            g += d * ((pressure[j] - p_hat) * nb.w / d.length_squared());
        }
    }
    g * (ctx.dim() / ctx.lattice.n0)
}

/// The CMPS gradient of particle `i`, given P̂ of every pressure particle in `p_hat`
/// (from [`minimum_neighbor_pressure`]).
#[inline]
pub fn corrected_pressure_gradient<V: Vector>(
    ctx: &OperatorContext<'_, V>,
    pressure: &[f64],
    p_hat: &[f64],
    i: usize,
) -> V {
    let ri = ctx.positions[i];
    let (pi, hi) = (pressure[i], p_hat[i]);
    let mut g = V::ZERO;
    for nb in ctx.neighbors.of(i) {
        let j = nb.j as usize;
        if nb.w != 0.0 && ctx.has_pressure(j) {
            let d = ctx.positions[j] - ri;
            let pair = (pi + pressure[j]) - (hi + p_hat[j]);
            g += d * (pair * nb.w / d.length_squared());
        }
    }
    g * (ctx.dim() / ctx.lattice.n0)
}
