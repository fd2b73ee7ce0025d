//! Free-surface detection (stage 3 of the step, paper §2.3).
//!
//! A particle whose number density n*ᵢ falls below β n⁰ has lost part of its kernel
//! support to empty space: it is on the free surface and gets the Dirichlet condition
//! P = 0. Optionally, a particle with fewer than a fraction of the lattice neighbour count
//! N⁰ is also a surface particle (catches particles that n* alone misses in splashes).

use crate::operators::neighbors::NeighborList;
use crate::operators::number_density::neighbor_count;
use rayon::prelude::*;

/// The surface criterion: n*ᵢ < β n⁰, or (optionally) Nᵢ < β_N N⁰.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeSurfaceCriterion {
    /// β: the number-density threshold as a fraction of n⁰ (0 < β < 1, usually 0.97).
    pub beta: f64,
    /// β_N: if set, a particle with fewer than β_N N⁰ neighbours is also on the surface
    /// (0 < β_N < 1, e.g. 0.85).
    pub neighbor_ratio: Option<f64>,
}

impl Default for FreeSurfaceCriterion {
    fn default() -> Self {
        Self {
            beta: 0.97,
            neighbor_ratio: None,
        }
    }
}

/// Marks surface particles in `out` (resized to the rows of the list). `n0` and
/// `neighbors0` are the lattice n⁰ and N⁰ of the number-density radius.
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
