//! Free-surface detection (stage 3 of the step, paper §2.3).
//!
//! A particle whose number density n*ᵢ falls below β n⁰ has lost part of its kernel
//! support to empty space: it is on the free surface and gets the Dirichlet condition
//! P = 0. Optionally, a particle with fewer than a fraction of the lattice neighbour count
//! N⁰ is also a surface particle (catches particles that n* alone misses in splashes).
//!
//! n* alone also flags interior particles whose neighbours have drifted apart (a
//! disordered packing, a closed box of water as its lattice relaxes), and anchors the
//! pressure at zero inside the fluid. The optional [`Asymmetry`] test keeps such a
//! particle interior when its neighbours surround it evenly: the neighbour-distribution
//! vector (Khayyer, Gotoh & Shao 2009; the auxiliary criterion of Tanaka & Masunaga 2010
//! plays the same role)
//!
//! Fᵢ = (d / n⁰) Σⱼ (rⱼ − rᵢ)/|rⱼ − rᵢ| w(|rⱼ − rᵢ|)
//!
//! vanishes for a full, symmetric support and points into the fluid at a surface.

use crate::operators::OperatorContext;
use crate::operators::kernel::Kernel;
use crate::operators::neighbors::NeighborList;
use crate::operators::number_density::neighbor_count;
use crate::space::{Vector, stencil};
use rayon::prelude::*;

/// The surface criterion: n*ᵢ < β n⁰, or (optionally) Nᵢ < β_N N⁰; optionally narrowed
/// by the neighbour-distribution asymmetry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeSurfaceCriterion {
    /// β: the number-density threshold as a fraction of n⁰ (0 < β < 1, usually 0.97).
    pub beta: f64,
    /// β_N: if set, a particle with fewer than β_N N⁰ neighbours is also on the surface
    /// (0 < β_N < 1, e.g. 0.85).
    pub neighbor_ratio: Option<f64>,
    /// If set, a particle that the n* or neighbour-count test flags stays interior when
    /// its neighbours surround it evenly (see [`Asymmetry`]).
    pub asymmetry: Option<Asymmetry>,
}

impl Default for FreeSurfaceCriterion {
    fn default() -> Self {
        Self {
            beta: 0.97,
            neighbor_ratio: None,
            asymmetry: None,
        }
    }
}

/// The neighbour-distribution test of Khayyer, Gotoh & Shao (2009): a particle flagged by
/// n*ᵢ < β n⁰ is on the surface only if n*ᵢ < β_c n⁰ (so few neighbours that it is
/// surface whatever their arrangement) or |Fᵢ| ≥ α |F⁰|, where F⁰ is the vector of a
/// particle in the top layer of a flat surface of the initial lattice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Asymmetry {
    /// α: the fraction of the flat surface's |F⁰| from which a particle is on the surface
    /// (0 < α < 1).
    pub threshold: f64,
    /// β_c: below β_c n⁰ a particle is on the surface whatever |Fᵢ| (0 < β_c ≤ β).
    pub certain: f64,
}

impl Default for Asymmetry {
    /// α = 0.5: on the lattice the top layer of a flat surface has |F| = |F⁰| and the
    /// second layer (one spacing down) 0.027 |F⁰| (2D) and 0.017 |F⁰| (3D) at
    /// rₑ = 2.1 l₀, 0.25 and 0.27 |F⁰| at rₑ = 3.1 l₀ (the crate's operator tests check
    /// them), so 0.5 separates the two at the usual radii with room for disorder;
    /// β_c = 0.9: the test is meant for interior particles whose n* dips a few per cent
    /// below β n⁰ in a disordered packing, not for splashes. In the Koshizuka & Oka dam
    /// break at l₀ = L/20 (`cargo run --release --example impact_pressure_2d -- --l0
    /// 0.0073`) the shifting-and-asymmetry run reaches 0.6 s with 0.9; with `certain:
    /// 0.8` in that example's configuration (the value tried first) a jet particle
    /// running into the corner was taken for interior and the run ran away at the impact
    /// (t = 0.26 s). The closed box stays hydrostatic to 0.8% of ρ g H with 0.9
    /// (`quiet_water`).
    fn default() -> Self {
        Self {
            threshold: 0.5,
            certain: 0.9,
        }
    }
}

/// |F⁰|: the neighbour-distribution vector's length for a particle in the top layer of a
/// flat free surface of the square (cubic) lattice of spacing `l0` (its neighbours are the
/// lattice points at its height and below), normalised by the full lattice's n⁰ as in the
/// module's formula.
pub fn flat_surface_asymmetry<V: Vector, K: Kernel>(kernel: &K, l0: f64, re: f64) -> f64 {
    let k = (re / l0).ceil() as i64;
    let up = V::DIM - 1;
    let (mut n0, mut f) = (0.0, 0.0);
    for o in stencil::<V>(k) {
        let r = ((o[0] * o[0] + o[1] * o[1] + o[2] * o[2]) as f64).sqrt() * l0;
        if r == 0.0 || r >= re {
            continue;
        }
        let w = kernel.weight(r, re);
        n0 += w;
        if o[up] <= 0 {
            f += o[up] as f64 * l0 / r * w;
        }
    }
    if n0 > 0.0 {
        V::DIM as f64 * f.abs() / n0
    } else {
        0.0
    }
}

/// The neighbour-distribution vector Fᵢ of particle `i` (see the module docs), over all
/// its neighbours within rₑ (fluid, wall and dummy).
pub fn asymmetry_vector<V: Vector>(ctx: &OperatorContext<'_, V>, i: usize) -> V {
    let ri = ctx.positions[i];
    let mut f = V::ZERO;
    for nb in ctx.neighbors.of(i) {
        if nb.w == 0.0 {
            continue;
        }
        let d = ctx.positions[nb.j as usize] - ri;
        let r = d.length();
        if r > 0.0 {
            f += d * (nb.w / r);
        }
    }
    f * (V::DIM as f64 / ctx.lattice.n0)
}

/// Marks surface particles in `out` (resized to the rows of the list). `n0` and
/// `neighbors0` are the lattice n⁰ and N⁰ of the number-density radius. The
/// [`Asymmetry`] test, if the criterion has one, is applied by [`narrow_by_asymmetry`].
pub fn detect(
    criterion: &FreeSurfaceCriterion,
    density: &[f64],
    neighbors: &NeighborList,
    n0: f64,
    neighbors0: usize,
    out: &mut Vec<bool>,
) {
    out.resize(neighbors.rows(), false);
    let threshold = criterion.beta * n0;
    let count_threshold = criterion.neighbor_ratio.map(|r| r * neighbors0 as f64);
    out.par_iter_mut().enumerate().for_each(|(i, s)| {
        *s = density[i] < threshold
            || count_threshold.is_some_and(|t| (neighbor_count(neighbors, i) as f64) < t);
    });
}

/// Clears the flag of every flagged particle in `surface` whose n* is at least β_c n⁰
/// and whose neighbour-distribution vector is shorter than α |F⁰| (`flat` = |F⁰|, from
/// [`flat_surface_asymmetry`]): its neighbours surround it, so it is interior.
pub fn narrow_by_asymmetry<V: Vector>(
    test: &Asymmetry,
    ctx: &OperatorContext<'_, V>,
    density: &[f64],
    flat: f64,
    surface: &mut [bool],
) {
    let certain = test.certain * ctx.lattice.n0;
    let limit = test.threshold * flat;
    surface.par_iter_mut().enumerate().for_each(|(i, s)| {
        if *s && density[i] >= certain && asymmetry_vector(ctx, i).length() < limit {
            *s = false;
        }
    });
}
