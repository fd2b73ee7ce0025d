//! Particle number density nᵢ = Σ_{j≠i} w(|rⱼ − rᵢ|) (paper eq. 4).

use crate::operators::neighbors::NeighborList;
use rayon::prelude::*;

/// Writes nᵢ for every row of the neighbour list into `out` (resized to fit). Every
/// neighbour counts, dummy particles included.
pub fn number_density(neighbors: &NeighborList, out: &mut Vec<f64>) {
    out.resize(neighbors.rows(), 0.0);
    out.par_iter_mut()
        .enumerate()
        .for_each(|(i, n)| *n = neighbors.of(i).iter().map(|nb| nb.w).sum());
}

/// The number of neighbours of particle `i` inside the support rₑ (w ≠ 0).
#[inline]
pub fn neighbor_count(neighbors: &NeighborList, i: usize) -> usize {
    neighbors.of(i).iter().filter(|nb| nb.w != 0.0).count()
}
