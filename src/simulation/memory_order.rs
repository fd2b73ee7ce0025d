//! The fluid particles' order in memory: re-sorted by neighbour-search cell every few
//! steps when the parameters ask for it ([`Parameters::sort_fluid_every`]), so that
//! particles close in space stay close in memory as the flow mixes them.
//!
//! [`Parameters::sort_fluid_every`]: crate::Parameters::sort_fluid_every

use crate::operators::kernel::Kernel;
use crate::simulation::state::Simulation;
use crate::space::Vector;
use rayon::prelude::*;

/// The sort's buffers, kept from one sort to the next.
#[derive(Clone, Debug, Default)]
pub(crate) struct FluidSort<V: Vector> {
    /// The cell key of each fluid particle.
    keys: Vec<u32>,
    /// The new order: position k holds the old index of the particle that goes there.
    order: Vec<u32>,
    vectors: Vec<V>,
    scalars: Vec<f64>,
    flags: Vec<bool>,
    ids: Vec<u32>,
}

/// `values[k] = old[order[k]]` for the first `order.len()` values, through `buffer`.
fn gather<T: Copy + Send + Sync>(values: &mut [T], order: &[u32], buffer: &mut Vec<T>) {
    let n = order.len();
    buffer.clear();
    buffer.extend(order.iter().map(|&i| values[i as usize]));
    values[..n].copy_from_slice(buffer);
}

impl<V: Vector, K: Kernel> Simulation<V, K> {
    /// Stage 11 (opt-in): the fluid particles sorted by the cell of their position
    /// (stable, so that the order is a function of the positions alone: the same for
    /// any thread count, and after a restart). Positions, velocities, pressures, number
    /// densities, free-surface flags and the particles' build indices move together.
    pub(crate) fn sort_fluid_by_cell(&mut self) {
        let nf = self.state.fluid;
        let grid = &self.work.grid;
        let sort = &mut self.work.sort;
        sort.keys.clear();
        sort.keys.par_extend(
            self.state.positions[..nf]
                .par_iter()
                .map(|&p| grid.cell_key(p)),
        );
        if sort.keys.windows(2).all(|k| k[0] <= k[1]) {
            return;
        }
        self.work.neighbors_current = false;
        sort.order.clear();
        sort.order.extend(0..nf as u32);
        let keys = &sort.keys;
        sort.order.par_sort_by_key(|&i| keys[i as usize]);
        let order = &sort.order;
        gather(&mut self.state.positions, order, &mut sort.vectors);
        gather(&mut self.state.velocities, order, &mut sort.vectors);
        gather(&mut self.state.pressure, order, &mut sort.scalars);
        gather(&mut self.state.density, order, &mut sort.scalars);
        gather(&mut self.state.surface, order, &mut sort.flags);
        gather(&mut self.state.ids, order, &mut sort.ids);
    }
}

#[cfg(test)]
mod tests {
    use super::gather;

    #[test]
    fn gather_permutes_the_leading_values_only() {
        let mut v = [10, 11, 12, 13, 14];
        gather(&mut v, &[2, 0, 1], &mut Vec::new());
        assert_eq!(v, [12, 10, 11, 13, 14]);
    }
}
