//! Neighbour search on a uniform cell grid, and the neighbour list shared by all operators.
//!
//! The grid's cell edge is the largest support radius, so the neighbours of a particle lie
//! in its own and the 3ᵈ − 1 adjacent cells. The list is stored in compressed rows (one row
//! per particle that needs one: fluid and wall particles), and each entry carries the weight
//! of the pair for both support radii, computed once and read by every operator.
//! The order of the neighbours of a particle is deterministic (by cell, then by particle
//! index), whatever the number of threads.
//!
//! A simulation searches two grids (`NeighborList::rebuild_split`): the fluid's, binned
//! every step, and the solids'. Walls that stand still keep their positions, so their
//! grid is binned once and each wall particle's solid neighbours, with their weights, are
//! found once and copied into its row every step (`StandingSolids`); only the fluid is
//! searched. A row lists its fluid neighbours first, then its solid ones.

use crate::operators::kernel::Kernel;
use crate::space::Vector;
use rayon::prelude::*;
use std::ops::Range;

/// The cell of a particle outside the domain.
const OUTSIDE: u32 = u32::MAX;

/// Rows per parallel task when filling compressed rows.
pub(crate) const ROW_BLOCK: usize = 512;

/// One neighbour j of a particle i, with the weight of the pair: w(|rᵢⱼ|) for the
/// number-density and gradient radius rₑ in [`NeighborList::of`], for the Laplacian
/// radius rₑ,ₗₐₚ in [`NeighborList::laplacian_of`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Neighbor {
    /// Index of the neighbour particle j.
    pub j: u32,
    /// The kernel weight w(|rᵢⱼ|) of the pair for the list's radius.
    pub w: f64,
}

/// A uniform grid of cubic cells of edge h over an axis-aligned domain.
#[derive(Clone, Debug)]
pub struct CellGrid<V: Vector> {
    origin: V,
    cell: f64,
    dims: [usize; 3],
    /// `start[c]..start[c + 1]` indexes `sorted` for the particles of cell c.
    start: Vec<u32>,
    /// Particle indices sorted by cell (stable: by index inside a cell).
    sorted: Vec<u32>,
    /// The binned positions in the order of `sorted`, so that a search reads the
    /// candidates of adjacent cells from contiguous memory.
    sorted_positions: Vec<V>,
    /// The cell of each particle.
    cell_of: Vec<u32>,
    /// Insertion cursor per cell for the counting sort (kept to reuse its allocation).
    cursor: Vec<u32>,
}

impl<V: Vector> CellGrid<V> {
    /// A grid with cell edge `cell` covering the box `[lo, hi]`, or `None` when it would
    /// have more than [`CellGrid::MAX_CELLS`] cells (cell indices are stored in 32 bits).
    pub fn new(lo: V, hi: V, cell: f64) -> Option<Self> {
        let mut dims = [1usize; 3];
        let mut cells = 1.0f64;
        for (k, d) in dims.iter_mut().enumerate().take(V::DIM) {
            let count = ((hi.get(k) - lo.get(k)) / cell).ceil().max(1.0);
            cells *= count;
            // NaN (a non-finite domain) fails too.
            if cells.is_nan() || cells > Self::MAX_CELLS as f64 {
                return None;
            }
            *d = count as usize;
        }
        let cells = dims[0] * dims[1] * dims[2];
        Some(Self {
            origin: lo,
            cell,
            dims,
            start: vec![0; cells + 1],
            sorted: Vec::new(),
            sorted_positions: Vec::new(),
            cell_of: Vec::new(),
            cursor: Vec::new(),
        })
    }

    /// The most cells a grid may have: cell indices and counts are 32-bit, and one value
    /// marks a particle outside the domain.
    pub const MAX_CELLS: usize = u32::MAX as usize - 1;

    /// The number of cells along each axis (1 beyond the dimension).
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// The lower corner of the domain.
    pub fn lower(&self) -> V {
        self.origin
    }

    /// The upper corner of the domain.
    pub fn upper(&self) -> V {
        V::from_fn(|k| self.origin.get(k) + self.dims[k] as f64 * self.cell)
    }

    #[inline]
    fn coords(&self, p: V) -> Option<[usize; 3]> {
        let mut c = [0usize; 3];
        for (k, ck) in c.iter_mut().enumerate().take(V::DIM) {
            let x = (p.get(k) - self.origin.get(k)) / self.cell;
            // `!(x >= 0)` also rejects NaN.
            if x.is_nan() || x < 0.0 || x >= self.dims[k] as f64 {
                return None;
            }
            *ck = x as usize;
        }
        Some(c)
    }

    #[inline]
    fn linear(&self, c: [usize; 3]) -> usize {
        (c[0] * self.dims[1] + c[1]) * self.dims[2] + c[2]
    }

    /// Sorts the particles into cells. Returns the index of the first particle (lowest
    /// index) found outside the domain, if any.
    pub fn bin(&mut self, positions: &[V]) -> Result<(), usize> {
        self.bin_range(positions, 0..positions.len())
    }

    /// Sorts the particles inside the domain into cells and leaves out the others (they
    /// then have no neighbours and are nobody's neighbour). Returns how many were left out.
    pub fn bin_inside(&mut self, positions: &[V]) -> usize {
        self.bin_range_inside(positions, 0..positions.len())
    }

    /// Sorts the particles `range` into cells (they keep their indices into `positions`);
    /// the others are not in the grid. Returns the index of the first particle of the
    /// range (lowest index) found outside the domain, if any.
    pub fn bin_range(&mut self, positions: &[V], range: Range<usize>) -> Result<(), usize> {
        match self.bin_range_inside(positions, range.clone()) {
            0 => Ok(()),
            _ => Err(range.start + self.first_outside(&positions[range])),
        }
    }

    /// Sorts the particles `range` that lie inside the domain into cells, like
    /// [`CellGrid::bin_inside`] over that range only; returns how many were left out.
    pub fn bin_range_inside(&mut self, positions: &[V], range: Range<usize>) -> usize {
        let first = range.start;
        let positions_in = &positions[range];
        let n = positions_in.len();
        self.cell_of.resize(n, 0);
        let mut cell_of = std::mem::take(&mut self.cell_of);
        let outside = cell_of
            .par_iter_mut()
            .zip(positions_in.par_iter())
            .map(|(c, &p)| match self.cell_index(p) {
                Some(lin) => {
                    *c = lin as u32;
                    0usize
                }
                None => {
                    *c = OUTSIDE;
                    1
                }
            })
            .sum();
        self.cell_of = cell_of;
        // Counting sort, stable in the particle index.
        self.start.iter_mut().for_each(|s| *s = 0);
        for &c in self.cell_of.iter().filter(|&&c| c != OUTSIDE) {
            self.start[c as usize + 1] += 1;
        }
        for c in 1..self.start.len() {
            self.start[c] += self.start[c - 1];
        }
        self.sorted.resize(n - outside, 0);
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.start);
        for (i, &c) in self.cell_of.iter().enumerate() {
            if c != OUTSIDE {
                self.sorted[self.cursor[c as usize] as usize] = (first + i) as u32;
                self.cursor[c as usize] += 1;
            }
        }
        self.sorted_positions.resize(n - outside, V::ZERO);
        self.sorted_positions
            .par_iter_mut()
            .zip(self.sorted.par_iter())
            .for_each(|(q, &j)| *q = positions[j as usize]);
        outside
    }

    /// The lowest index of a particle outside the domain (or `positions.len()`).
    pub fn first_outside(&self, positions: &[V]) -> usize {
        positions
            .par_iter()
            .position_first(|&p| self.cell_index(p).is_none())
            .unwrap_or(positions.len())
    }

    /// Whether `p` lies inside the gridded domain.
    pub fn contains(&self, p: V) -> bool {
        self.cell_index(p).is_some()
    }

    #[inline]
    fn cell_index(&self, p: V) -> Option<usize> {
        self.coords(p).map(|c| self.linear(c))
    }

    /// The linear index of the cell holding `p` (the order in which the grid stores its
    /// cells), or `u32::MAX` outside the domain.
    #[inline]
    pub fn cell_key(&self, p: V) -> u32 {
        self.cell_index(p).map_or(OUTSIDE, |c| c as u32)
    }

    /// Calls `f(j, rⱼ − rᵢ, |rⱼ − rᵢ|²)` for every binned particle j ≠ i closer than
    /// `radius` (at most the cell edge) to `p`, the position of particle `i`, in
    /// deterministic order (by cell, then by particle index), with the positions as they
    /// were binned. Pass `i = usize::MAX` to query an arbitrary point.
    ///
    /// The cells along the last axis are adjacent in memory, so the 3ᵈ cells around `p`
    /// are read as 3ᵈ⁻¹ contiguous runs of candidates.
    #[inline]
    pub fn for_each_near(&self, i: usize, p: V, radius: f64, mut f: impl FnMut(usize, V, f64)) {
        let r2max = radius * radius;
        let Some(c) = self.coords(p) else { return };
        let last = V::DIM - 1;
        // The run of cells c[last] − 1 ..= c[last] + 1 along the last axis, clipped.
        let (lo, hi) = (
            c[last].saturating_sub(1),
            (c[last] + 1).min(self.dims[last] - 1),
        );
        let runs: &[[i64; 3]] = if V::DIM == 2 { &RUNS_2D } else { &RUNS_3D };
        for o in runs {
            let mut cc = c;
            let mut inside = true;
            for k in 0..last {
                let v = c[k] as i64 + o[k];
                if v < 0 || v >= self.dims[k] as i64 {
                    inside = false;
                    break;
                }
                cc[k] = v as usize;
            }
            if !inside {
                continue;
            }
            cc[last] = lo;
            let first = self.linear(cc);
            let (a, b) = (
                self.start[first] as usize,
                self.start[first + hi - lo + 1] as usize,
            );
            for (&j, &q) in self.sorted[a..b].iter().zip(&self.sorted_positions[a..b]) {
                let j = j as usize;
                if j == i {
                    continue;
                }
                let d = q - p;
                let r2 = d.length_squared();
                if r2 < r2max {
                    f(j, d, r2);
                }
            }
        }
    }

    /// The particle indices in cell order (particles of one cell are adjacent).
    pub fn cell_order(&self) -> &[u32] {
        &self.sorted
    }
}

/// The offsets of the 3ᵈ⁻¹ runs of cells along the last axis (the other axes' offsets),
/// in a fixed order.
const RUNS_2D: [[i64; 3]; 3] = [[-1, 0, 0], [0, 0, 0], [1, 0, 0]];
const RUNS_3D: [[i64; 3]; 9] = [
    [-1, -1, 0],
    [-1, 0, 0],
    [-1, 1, 0],
    [0, -1, 0],
    [0, 0, 0],
    [0, 1, 0],
    [1, -1, 0],
    [1, 0, 0],
    [1, 1, 0],
];

/// The neighbours of the first `rows` particles, in compressed rows, stored in blocks of
/// 512 rows so that each block is searched and written in one pass by one task
/// (no counting pass: every distance is computed once).
#[derive(Clone, Debug, Default)]
pub struct NeighborList {
    rows: usize,
    /// Whether rₑ = rₑ,ₗₐₚ, so that one set of entries serves both radii.
    same_radii: bool,
    blocks: Vec<RowBlock>,
}

/// The rows `b * ROW_BLOCK ..` of a [`NeighborList`]: row k is
/// `entries[offsets[k]..offsets[k + 1]]`, and the same range of `lap_entries` when the
/// two radii differ (empty otherwise).
#[derive(Clone, Debug, Default)]
struct RowBlock {
    offsets: Vec<u32>,
    entries: Vec<Neighbor>,
    lap_entries: Vec<Neighbor>,
}

/// The kernel and the two support radii a search weighs its pairs with.
pub(crate) struct PairWeights<'a, K> {
    kernel: &'a K,
    re: f64,
    re_lap: f64,
    /// The larger radius: the search's reach.
    reach: f64,
    /// Whether rₑ = rₑ,ₗₐₚ (the default): then one weight per pair serves both.
    same: bool,
}

impl<'a, K: Kernel> PairWeights<'a, K> {
    /// The weights of `kernel` for the radii rₑ = `re` and rₑ,ₗₐₚ = `re_lap` (m).
    pub(crate) fn new(kernel: &'a K, re: f64, re_lap: f64) -> Self {
        Self {
            kernel,
            re,
            re_lap,
            reach: re.max(re_lap),
            same: re == re_lap,
        }
    }
}

impl RowBlock {
    /// Pushes the neighbours of particle `i` at `p` among the particles of `grid`.
    #[inline]
    fn search<V: Vector, K: Kernel>(
        &mut self,
        grid: &CellGrid<V>,
        i: usize,
        p: V,
        pair: &PairWeights<'_, K>,
    ) {
        grid.for_each_near(i, p, pair.reach, |j, _, r2| {
            let (r, j) = (r2.sqrt(), j as u32);
            self.entries.push(Neighbor {
                j,
                w: pair.kernel.weight(r, pair.re),
            });
            if !pair.same {
                self.lap_entries.push(Neighbor {
                    j,
                    w: pair.kernel.weight(r, pair.re_lap),
                });
            }
        });
    }

    /// Pushes row `k` of `list`.
    #[inline]
    fn copy_row(&mut self, list: &NeighborList, k: usize) {
        self.entries.extend_from_slice(list.of(k));
        if !list.same_radii {
            self.lap_entries.extend_from_slice(list.laplacian_of(k));
        }
    }
}

/// The solids' side of [`NeighborList::rebuild_split`].
#[derive(Clone, Copy)]
pub(crate) struct SolidSearch<'a, V: Vector> {
    /// The solid particles, `first..`, binned.
    pub grid: &'a CellGrid<V>,
    /// The index of the first solid particle (the fluid count).
    pub first: usize,
    /// Row k: the solid neighbours of particle `first + k`, for solids that stand still.
    pub pairs: Option<&'a NeighborList>,
}

/// The solids' half of the neighbour search of a simulation (particles `fluid..`, walls
/// then dummies): their grid, and, when no solid moves, the solid neighbours of every wall
/// particle, which then do not change from step to step. Built again when the particle
/// count or the fluid count changes (a fluid particle left the domain).
#[derive(Clone, Debug)]
pub(crate) struct StandingSolids<V: Vector> {
    grid: CellGrid<V>,
    pairs: NeighborList,
    /// The index of the first solid particle (the fluid count) at the last binning.
    first: usize,
    /// The (fluid, wall, total) counts the grid and the pairs hold; `None`: not built,
    /// or the solids move.
    built_for: Option<(usize, usize, usize)>,
}

impl<V: Vector> StandingSolids<V> {
    /// A search on a grid of the fluid grid's geometry (nothing is kept until
    /// [`StandingSolids::prepare`]).
    pub(crate) fn new(grid: &CellGrid<V>) -> Self {
        Self {
            grid: grid.clone(),
            pairs: NeighborList::default(),
            first: 0,
            built_for: None,
        }
    }

    /// Bins the solids, particles `fluid..`, and finds the solid neighbours of the wall
    /// particles `fluid..fluid + wall`: every call when `moving` (some solid moves; then no
    /// pairs are kept), otherwise only when the counts changed. Returns the index of the
    /// first solid particle outside the domain, if any.
    pub(crate) fn prepare<K: Kernel>(
        &mut self,
        positions: &[V],
        fluid: usize,
        wall: usize,
        moving: bool,
        pair: &PairWeights<'_, K>,
    ) -> Result<(), usize> {
        let counts = (fluid, wall, positions.len());
        if !moving && self.built_for == Some(counts) {
            return Ok(());
        }
        self.built_for = None;
        self.first = fluid;
        self.grid.bin_range(positions, fluid..positions.len())?;
        if !moving {
            let grid = &self.grid;
            self.pairs.fill(fluid..fluid + wall, pair.same, |i, block| {
                block.search(grid, i, positions[i], pair);
            });
            self.built_for = Some(counts);
        }
        Ok(())
    }

    /// The solids' side of a search after [`StandingSolids::prepare`].
    pub(crate) fn search(&self) -> SolidSearch<'_, V> {
        SolidSearch {
            grid: &self.grid,
            first: self.first,
            pairs: self.built_for.map(|_| &self.pairs),
        }
    }
}

impl NeighborList {
    /// Rebuilds the list for particles `0..rows` from a binned grid: every j within the
    /// larger of `re` and `re_lap`, with the weight for each radius (one weight when the
    /// radii are equal). The blocks' memory is reused.
    pub fn rebuild<V: Vector, K: Kernel>(
        &mut self,
        grid: &CellGrid<V>,
        positions: &[V],
        rows: usize,
        kernel: &K,
        re: f64,
        re_lap: f64,
    ) {
        let pair = PairWeights::new(kernel, re, re_lap);
        self.fill(0..rows, pair.same, |i, block| {
            block.search(grid, i, positions[i], &pair);
        });
    }

    /// Rebuilds the list for particles `0..rows` from two grids: the fluid's (particles
    /// `0..solids.first`) and the solids' (the rest). A row's neighbours are its fluid
    /// ones, then its solid ones, each by cell and then by index. The solid neighbours of
    /// a solid row come from `solids.pairs` when the solids stand still (they are found
    /// once, not every step).
    pub(crate) fn rebuild_split<V: Vector, K: Kernel>(
        &mut self,
        fluid: &CellGrid<V>,
        solids: SolidSearch<'_, V>,
        positions: &[V],
        rows: usize,
        pair: &PairWeights<'_, K>,
    ) {
        self.fill(0..rows, pair.same, |i, block| {
            let p = positions[i];
            block.search(fluid, i, p, pair);
            match solids.pairs {
                Some(cached) if i >= solids.first => {
                    block.copy_row(cached, i - solids.first);
                }
                _ => block.search(solids.grid, i, p, pair),
            }
        });
    }

    /// Fills row k with `row(rows.start + k, block)`, which pushes the row's entries, in
    /// parallel over blocks of [`ROW_BLOCK`] rows (the blocks' memory is reused).
    fn fill(
        &mut self,
        rows: Range<usize>,
        same_radii: bool,
        row: impl Fn(usize, &mut RowBlock) + Sync,
    ) {
        let first = rows.start;
        let count = rows.len();
        self.same_radii = same_radii;
        self.rows = count;
        self.blocks
            .resize_with(count.div_ceil(ROW_BLOCK), RowBlock::default);
        self.blocks
            .par_iter_mut()
            .enumerate()
            .for_each(|(b, block)| {
                block.offsets.clear();
                block.entries.clear();
                block.lap_entries.clear();
                block.offsets.push(0);
                let lo = b * ROW_BLOCK;
                let hi = (lo + ROW_BLOCK).min(count);
                for k in lo..hi {
                    row(first + k, block);
                    block.offsets.push(block.entries.len() as u32);
                }
            });
    }

    /// Number of rows (particles with a neighbour list).
    #[inline]
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The neighbours of particle `i`, with the weights w(|rᵢⱼ|, rₑ).
    #[inline]
    pub fn of(&self, i: usize) -> &[Neighbor] {
        let block = &self.blocks[i / ROW_BLOCK];
        let k = i % ROW_BLOCK;
        &block.entries[block.offsets[k] as usize..block.offsets[k + 1] as usize]
    }

    /// The neighbours of particle `i` (the same ones, in the same order, as
    /// [`NeighborList::of`]), with the Laplacian's weights w(|rᵢⱼ|, rₑ,ₗₐₚ).
    #[inline]
    pub fn laplacian_of(&self, i: usize) -> &[Neighbor] {
        if self.same_radii {
            return self.of(i);
        }
        let block = &self.blocks[i / ROW_BLOCK];
        let k = i % ROW_BLOCK;
        &block.lap_entries[block.offsets[k] as usize..block.offsets[k + 1] as usize]
    }

    /// Total number of stored pairs.
    pub fn pairs(&self) -> usize {
        self.blocks.iter().map(|b| b.entries.len()).sum()
    }
}

/// Fills two arrays of compressed rows that share their offsets in parallel, in one
/// pass: `f(i, a_i, b_i)` for each row, where row i of each is `[offsets[i]..offsets[i + 1]]`.
/// Rows are handed out in blocks of [`ROW_BLOCK`].
pub(crate) fn par_fill_rows<A: Send, B: Send>(
    offsets: &[usize],
    a: &mut [A],
    b: &mut [B],
    f: impl Fn(usize, &mut [A], &mut [B]) + Sync,
) {
    let rows = offsets.len() - 1;
    let mut blocks = Vec::with_capacity(rows / ROW_BLOCK + 1);
    let (mut rest_a, mut rest_b) = (a, b);
    let mut first = 0;
    while first < rows {
        let last = (first + ROW_BLOCK).min(rows);
        let len = offsets[last] - offsets[first];
        let (head_a, tail_a) = rest_a.split_at_mut(len);
        let (head_b, tail_b) = rest_b.split_at_mut(len);
        blocks.push((first, last, head_a, head_b));
        rest_a = tail_a;
        rest_b = tail_b;
        first = last;
    }
    blocks
        .into_par_iter()
        .for_each(|(first, last, mut block_a, mut block_b)| {
            for i in first..last {
                let len = offsets[i + 1] - offsets[i];
                let (row_a, tail_a) = block_a.split_at_mut(len);
                let (row_b, tail_b) = block_b.split_at_mut(len);
                f(i, row_a, row_b);
                block_a = tail_a;
                block_b = tail_b;
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::operators::kernel::StandardKernel;
    use glam::DVec2;

    /// Fluid particles `0..nf` on a jittered lattice over walls `nf..nf + nw` and dummies.
    fn scene() -> (Vec<DVec2>, usize, usize) {
        let l0 = 0.1;
        let lattice = |lo: i32, hi: i32, y0: i32, y1: i32| {
            (lo..hi).flat_map(move |x| (y0..y1).map(move |y| (x, y)))
        };
        let jitter = |x: i32, y: i32| 0.13 * l0 * (((x * 7 + y * 13) % 5) as f64 - 2.0) / 2.0;
        let mut p: Vec<DVec2> = lattice(0, 20, 0, 8)
            .map(|(x, y)| DVec2::new(x as f64 * l0 + jitter(x, y), y as f64 * l0))
            .collect();
        let nf = p.len();
        p.extend(lattice(-2, 22, -2, 0).map(|(x, y)| DVec2::new(x as f64, y as f64) * l0));
        let nw = p.len() - nf;
        p.extend(lattice(-4, 24, -4, -2).map(|(x, y)| DVec2::new(x as f64, y as f64) * l0));
        (p, nf, nw)
    }

    fn sorted_row(list: &NeighborList, i: usize, lap: bool) -> Vec<(u32, u64)> {
        let row = if lap {
            list.laplacian_of(i)
        } else {
            list.of(i)
        };
        let mut v: Vec<_> = row.iter().map(|n| (n.j, n.w.to_bits())).collect();
        v.sort_unstable();
        v
    }

    #[test]
    fn the_split_search_finds_the_pairs_of_one_grid_fluid_first() {
        let (p, nf, nw) = scene();
        let (re, re_lap) = (0.21, 0.31);
        let lo = DVec2::splat(-1.0);
        let mut all = CellGrid::new(lo, DVec2::splat(3.0), re_lap).unwrap();
        all.bin(&p).unwrap();
        let mut one = NeighborList::default();
        one.rebuild(&all, &p, nf + nw, &StandardKernel, re, re_lap);
        let mut fluid = CellGrid::new(lo, DVec2::splat(3.0), re_lap).unwrap();
        fluid.bin_range(&p, 0..nf).unwrap();
        for moving in [false, true] {
            let mut solids = StandingSolids::new(&fluid);
            solids
                .prepare(
                    &p,
                    nf,
                    nw,
                    moving,
                    &PairWeights::new(&StandardKernel, re, re_lap),
                )
                .unwrap();
            assert_eq!(solids.search().pairs.is_some(), !moving);
            let mut split = NeighborList::default();
            split.rebuild_split(
                &fluid,
                solids.search(),
                &p,
                nf + nw,
                &PairWeights::new(&StandardKernel, re, re_lap),
            );
            assert_eq!(split.pairs(), one.pairs());
            for i in 0..nf + nw {
                for lap in [false, true] {
                    assert_eq!(
                        sorted_row(&split, i, lap),
                        sorted_row(&one, i, lap),
                        "row {i}"
                    );
                }
                // Fluid neighbours first.
                let row = split.of(i);
                let solid_from = row.iter().position(|n| n.j as usize >= nf);
                if let Some(k) = solid_from {
                    assert!(row[k..].iter().all(|n| n.j as usize >= nf), "row {i}");
                }
            }
        }
    }

    #[test]
    fn the_solid_pairs_are_found_again_when_the_fluid_count_changes() {
        let (p, nf, nw) = scene();
        let re = 0.21;
        let pair = PairWeights::new(&StandardKernel, re, re);
        let mut fluid = CellGrid::new(DVec2::splat(-1.0), DVec2::splat(3.0), re).unwrap();
        fluid.bin_range(&p, 0..nf).unwrap();
        let mut solids = StandingSolids::new(&fluid);
        solids.prepare(&p, nf, nw, false, &pair).unwrap();
        // One fluid particle fewer: every solid index shifts down by one.
        let fewer: Vec<DVec2> = p[1..].to_vec();
        solids.prepare(&fewer, nf - 1, nw, false, &pair).unwrap();
        let search = solids.search();
        let pairs = search.pairs.unwrap();
        assert!((0..nw).all(|k| pairs.of(k).iter().all(|n| n.j as usize >= nf - 1)));
        let mut all = CellGrid::new(DVec2::splat(-1.0), DVec2::splat(3.0), re).unwrap();
        all.bin(&fewer).unwrap();
        let mut one = NeighborList::default();
        one.rebuild(&all, &fewer, nf - 1 + nw, &StandardKernel, re, re);
        for k in 0..nw {
            let mut want: Vec<_> = one
                .of(nf - 1 + k)
                .iter()
                .filter(|n| n.j as usize >= nf - 1)
                .map(|n| (n.j, n.w.to_bits()))
                .collect();
            want.sort_unstable();
            let mut got: Vec<_> = pairs.of(k).iter().map(|n| (n.j, n.w.to_bits())).collect();
            got.sort_unstable();
            assert_eq!(got, want, "wall row {k}");
        }
        // A solid outside the domain is reported by its index.
        let mut outside = p.clone();
        outside[nf + 3] = DVec2::splat(9.0);
        assert_eq!(solids.prepare(&outside, nf, nw, true, &pair), Err(nf + 3));
    }
}
