//! Geometric aggregation multigrid, a symmetric positive definite preconditioner for the
//! pressure equation.
//!
//! The aggregates are boxes of the particles' own positions: on the first coarse level a
//! box of edge 2 l₀ (about 2ᵈ particles), on each further level a box of twice the edge,
//! which groups 2ᵈ boxes of the level below (geometric multigrid on the particles' own
//! cells, with no grid of its own to build). The rows are ordered along a
//! Morton (Z-order) curve of their first-level box, so that every aggregate on every level
//! is a run of consecutive rows and the coarse levels are stored in space-filling order.
//!
//! * Prolongation P is piecewise constant (unsmoothed aggregation); the coarse matrix is
//!   the Galerkin product A꜀ = Pᵀ A P, a sum of entries, stored in f32 or f64 and summed
//!   in f64. Each level keeps A P itself (about a third of A's entries in 3D): the first
//!   post-smoothing sweep reads the residual after the coarse correction as
//!   t − α (A P) x꜀, so a level visit makes one product with A instead of two.
//! * The smoother is damped Jacobi, the same before and after the coarse correction, so
//!   that the cycle is symmetric; with ω ρ(D⁻¹A) < 2 (here ρ(D⁻¹A) ≤ 2 by Gershgorin, for
//!   the diagonally dominant M-matrix of the pressure equation, on every level) it is
//!   positive definite (Vaněk, Mandel & Brezina 1996; Trottenberg, Oosterlee & Schüller
//!   2001).
//! * Every coarse correction may be scaled by α (`coarse_scaling`, 1 by default): the
//!   piecewise-constant P makes the correction too small, and over-correcting it cuts
//!   the cycles (Blaheta 1988). With an A-contracting smoother the cycle stays positive
//!   definite for any α > 0 in a V-cycle, and for 0 < α < 2 in a W-cycle, whose second
//!   coarse cycle needs the coarse operator's eigenvalues below 2 (each W-cycle keeps
//!   them in (0, 1]).
//! * The cycle is a V- or W-cycle (W by default: with unsmoothed aggregation the V-cycle's
//!   rate degrades with the number of levels, Notay 2010; measured in
//!   docs/performance.md); the coarsest level is solved by dense Cholesky (faer).
//!
//! Every product and sum runs in a fixed order, so that the result does not depend on the
//! number of threads.

use super::interface::{Preconditioner, SolveFailure};
use super::reduction::{BLOCK, PARALLEL, update};
use crate::error::BuildError;
use crate::pressure::incompressibility::PressureSystem;
use faer::linalg::solvers::Llt;
use faer::prelude::Solve;
use faer::{Mat, MatMut, Side};
use rayon::prelude::*;

/// The multigrid cycle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum Cycle {
    /// One coarse correction per level.
    V,
    /// Two coarse corrections per level.
    #[default]
    W,
}

/// The settings of [`Multigrid`], validated in one place.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MultigridParams {
    /// The cycle (W by default).
    pub cycle: Cycle,
    /// Jacobi sweeps before and after each coarse correction (ν, 1 by default).
    pub smoothing_steps: usize,
    /// The Jacobi damping ω (0 < ω < 1; 0.8 by default).
    pub damping: f64,
    /// The coarsest level is solved directly once it has at most this many rows.
    pub coarse_rows: usize,
    /// Store the level matrices in f32 (accumulating in f64): fewer bytes per sweep, but
    /// on the finest level a conversion every set-up. Measured a few per cent faster than
    /// f64 at 80–110k unknowns, within the machine's noise (docs/performance.md); off by
    /// default, as another rounding of the preconditioner moves every run's trajectory
    /// by round-off.
    pub single_precision: bool,
    /// The over-correction α of every coarse correction, x ← x + α P x꜀ (0 < α < 2;
    /// 1 by default: none). A piecewise-constant prolongation gives a correction too
    /// small in energy, so scaling it up speeds convergence (Blaheta 1988,
    /// "overcorrection by aggregation"): with α = 1.4, 18 → 13 cycles on a 2D system of
    /// 78k rows and 17 → 15 on a 3D one of 108k. It is off by default because two hard
    /// cases of `tests/stability.rs` failed with α = 1.4 (docs/performance.md).
    pub coarse_scaling: f64,
}

impl Default for MultigridParams {
    fn default() -> Self {
        Self {
            cycle: Cycle::W,
            smoothing_steps: 1,
            damping: 0.8,
            coarse_rows: 256,
            single_precision: false,
            coarse_scaling: 1.0,
        }
    }
}

impl MultigridParams {
    /// Checks the settings; the error names the field and the value.
    pub fn validate(&self) -> Result<(), BuildError> {
        let fail = |field, value: f64, expected| {
            Err(BuildError::InvalidParameter {
                field,
                value,
                expected,
            })
        };
        let w = self.damping;
        if !(w.is_finite() && w > 0.0 && w < 1.0) {
            return fail("solver.multigrid.damping", w, "in (0, 1)");
        }
        if self.smoothing_steps == 0 {
            return fail("solver.multigrid.smoothing_steps", 0.0, ">= 1");
        }
        if self.coarse_rows == 0 || self.coarse_rows > 4096 {
            return fail(
                "solver.multigrid.coarse_rows",
                self.coarse_rows as f64,
                "in 1..=4096 (a dense factorisation)",
            );
        }
        let a = self.coarse_scaling;
        if !(a.is_finite() && a > 0.0 && a < 2.0) {
            return fail("solver.multigrid.coarse_scaling", a, "in (0, 2)");
        }
        Ok(())
    }
}

/// The largest number of levels (boxes of 2⁴⁰ l₀ cover any domain).
const MAX_LEVELS: usize = 40;
/// Coarse rows per parallel task of the Galerkin product.
const COARSE_BLOCK: usize = 256;

/// A level's matrix in compressed rows, diagonal apart; values in f32 or f64.
#[derive(Clone, Debug, Default)]
struct LevelMatrix {
    diag: Vec<f64>,
    offsets: Vec<usize>,
    cols: Vec<u32>,
    vals32: Vec<f32>,
    vals64: Vec<f64>,
}

impl LevelMatrix {
    fn view(&self) -> View<'_> {
        View {
            diag: &self.diag,
            offsets: &self.offsets,
            cols: &self.cols,
            vals32: &self.vals32,
            vals64: &self.vals64,
        }
    }
}

/// A borrowed level matrix: a coarse level's own, or the system's structure with either
/// its f64 values or their f32 copy on the finest level.
#[derive(Clone, Copy)]
struct View<'a> {
    diag: &'a [f64],
    offsets: &'a [usize],
    cols: &'a [u32],
    /// The values in f32, or empty when `vals64` holds them.
    vals32: &'a [f32],
    vals64: &'a [f64],
}

impl View<'_> {
    #[inline]
    fn row_product(&self, r: usize, x: &[f64]) -> f64 {
        let range = self.offsets[r]..self.offsets[r + 1];
        let cols = &self.cols[range.clone()];
        self.diag[r] * x[r]
            + if self.vals32.is_empty() {
                super::sparse_dot(&self.vals64[range], cols, x)
            } else {
                super::sparse_dot(&self.vals32[range], cols, x)
            }
    }

    #[inline]
    fn value(&self, e: usize) -> f64 {
        if self.vals32.is_empty() {
            self.vals64[e]
        } else {
            f64::from(self.vals32[e])
        }
    }
}

/// The finest level's view: the system's matrix, with the f32 copy of its values when
/// there is one.
fn finest<'a>(system: &'a PressureSystem, copy: &'a [f32]) -> View<'a> {
    View {
        diag: system.diagonal(),
        offsets: system.offsets(),
        cols: system.columns(),
        vals32: copy,
        vals64: system.values(),
    }
}

/// One level above the coarsest: its matrix (none on the finest level, whose matrix is
/// the system's own unless it is stored in f32), its Jacobi scaling, the map to the next
/// coarser level and its work vectors.
#[derive(Clone, Debug, Default)]
struct Level {
    matrix: LevelMatrix,
    /// ω / Aᵢᵢ.
    scaled_inv_diag: Vec<f64>,
    /// Coarse row I aggregates the rows `members[start[I]..start[I + 1]]`.
    start: Vec<usize>,
    members: Vec<u32>,
    /// The coarse row of each row.
    aggregate: Vec<u32>,
    /// A P, the level's matrix times its prolongation.
    coarse_columns: CoarseColumns,
    r: Vec<f64>,
    x: Vec<f64>,
    t: Vec<f64>,
    saved: Vec<f64>,
}

/// The geometric aggregation multigrid preconditioner (see the module documentation).
#[derive(Clone, Debug, Default)]
pub struct Multigrid {
    /// The settings.
    pub params: MultigridParams,
    levels: Vec<Level>,
    coarsest: LevelMatrix,
    coarse_r: Vec<f64>,
    coarse_x: Vec<f64>,
    coarse_inv_diag: Vec<f64>,
    coarse_factor: Option<Llt<f64>>,
    keys: Vec<(u64, u32)>,
    scratch_keys: Vec<(u64, u32)>,
    codes: Vec<u64>,
    next_codes: Vec<u64>,
    level_rows: Vec<usize>,
}

/// Spreads the low 21 bits of `v` to every third bit (Morton interleaving).
fn spread(v: u64) -> u64 {
    let mut x = v & 0x1f_ffff;
    x = (x | x << 32) & 0x1f00000000ffff;
    x = (x | x << 16) & 0x1f0000ff0000ff;
    x = (x | x << 8) & 0x100f00f00f00f00f;
    x = (x | x << 4) & 0x10c30c30c30c30c3;
    x = (x | x << 2) & 0x1249249249249249;
    x
}

/// The Morton code of the first-level box of every row, relative to the lowest corner,
/// sorted by code and then by row; `scratch` is the radix sort's second buffer.
fn first_level_keys(
    system: &PressureSystem,
    keys: &mut Vec<(u64, u32)>,
    scratch: &mut Vec<(u64, u32)>,
) {
    let points = system.points();
    let lower = points.par_iter().copied().reduce(
        || [f64::INFINITY; 3],
        |a, b| [a[0].min(b[0]), a[1].min(b[1]), a[2].min(b[2])],
    );
    let edge = 2.0 * system.spacing();
    keys.resize(points.len(), (0, 0));
    keys.par_iter_mut()
        .zip(points.par_iter())
        .enumerate()
        .for_each(|(r, (key, p))| {
            let cell = |k: usize| (((p[k] - lower[k]) / edge) as u64).min(0x1f_ffff);
            key.0 = spread(cell(0)) | spread(cell(1)) << 1 | spread(cell(2)) << 2;
            key.1 = r as u32;
        });
    radix_sort(keys, scratch);
}

/// Bits of the code sorted per pass of [`radix_sort`].
const RADIX_BITS: u32 = 11;

/// Sorts `keys`, given in increasing order of their rows, by code and then by row: a
/// least-significant-digit radix sort of the codes, [`RADIX_BITS`] bits a pass and only
/// as many passes as the largest code needs (two for a domain of up to 128 first-level
/// boxes a side), each pass stable, so rows of one code keep their increasing order.
/// The keys are distinct, so the order is the one any sort gives.
fn radix_sort(keys: &mut Vec<(u64, u32)>, scratch: &mut Vec<(u64, u32)>) {
    let largest = keys.iter().map(|k| k.0).max().unwrap_or(0);
    let bits = u64::BITS - largest.leading_zeros();
    let mut count = [0usize; 1 << RADIX_BITS];
    scratch.resize(keys.len(), (0, 0));
    let mask = (1u64 << RADIX_BITS) - 1;
    let mut shift = 0;
    while shift < bits {
        let digit = |k: &(u64, u32)| ((k.0 >> shift) & mask) as usize;
        count.fill(0);
        for k in keys.iter() {
            count[digit(k)] += 1;
        }
        let mut total = 0;
        for c in count.iter_mut() {
            let n = *c;
            *c = total;
            total += n;
        }
        for k in keys.iter() {
            let d = digit(k);
            scratch[count[d]] = *k;
            count[d] += 1;
        }
        std::mem::swap(keys, scratch);
        shift += RADIX_BITS;
    }
}

/// t = r − A x, rows in fixed chunks.
fn residual(a: View<'_>, r: &[f64], x: &[f64], t: &mut [f64]) {
    update(t, |first, chunk| {
        for (k, t) in chunk.iter_mut().enumerate() {
            *t = r[first + k] - a.row_product(first + k, x);
        }
    });
}

/// A P, a level's matrix times its piecewise-constant prolongation: row i holds, for
/// each aggregate J that row i of A reaches, Σ_{j ∈ J} Aᵢⱼ (the diagonal counted in its
/// own aggregate's entry, which comes first). In 3D a row of A reaches some 30
/// neighbours in about a third as many aggregates (boxes of 2ᵈ rows), so A P x꜀, the
/// change a coarse correction makes to the residual, costs a product with about a third
/// of the entries of one with A; and the Galerkin product Pᵀ (A P) sums these rows
/// instead of A's.
///
/// Rows are stored in chunks of [`BLOCK`] rows (the chunks of every vector update),
/// each chunk's rows packed from the chunk's first entry, at most its rows' entries of A
/// plus one each.
#[derive(Clone, Debug, Default)]
struct CoarseColumns {
    /// The first entry of each row.
    start: Vec<usize>,
    /// The number of entries of each row.
    len: Vec<u32>,
    cols: Vec<u32>,
    vals: Vec<f64>,
}

impl CoarseColumns {
    /// Row i's aggregates and values.
    #[inline]
    fn row(&self, i: usize) -> (&[u32], &[f64]) {
        let range = self.start[i]..self.start[i] + self.len[i] as usize;
        (&self.cols[range.clone()], &self.vals[range])
    }

    /// Rebuilds A P for the level matrix `fine` and its rows' aggregates (`coarse` of
    /// them), reusing the storage.
    fn build(&mut self, fine: View<'_>, aggregate: &[u32], coarse: usize) {
        let rows = fine.diag.len();
        let bound = |i: usize| fine.offsets[i] + i;
        self.start.resize(rows, 0);
        self.len.resize(rows, 0);
        self.cols.resize(bound(rows), 0);
        self.vals.resize(bound(rows), 0.0);
        let mut pieces = Vec::with_capacity(rows.div_ceil(BLOCK));
        let (mut cols, mut vals) = (&mut self.cols[..], &mut self.vals[..]);
        let (mut start, mut len) = (&mut self.start[..], &mut self.len[..]);
        for first in (0..rows).step_by(BLOCK) {
            let last = (first + BLOCK).min(rows);
            let entries = bound(last) - bound(first);
            let (c, rest) = std::mem::take(&mut cols).split_at_mut(entries);
            cols = rest;
            let (v, rest) = std::mem::take(&mut vals).split_at_mut(entries);
            vals = rest;
            let (s, rest) = std::mem::take(&mut start).split_at_mut(last - first);
            start = rest;
            let (l, rest) = std::mem::take(&mut len).split_at_mut(last - first);
            len = rest;
            pieces.push((first, c, v, s, l));
        }
        let (offsets, fine_cols) = (fine.offsets, fine.cols);
        pieces.into_par_iter().for_each_init(
            || vec![u32::MAX; coarse],
            |slot, (first, c, v, s, l)| {
                let base = bound(first);
                let mut pos = 0;
                for (k, (s, l)) in s.iter_mut().zip(l.iter_mut()).enumerate() {
                    let i = first + k;
                    let row_first = pos;
                    *s = base + pos;
                    let mut add = |j: u32, value: f64| {
                        let at = &mut slot[j as usize];
                        if *at == u32::MAX {
                            *at = pos as u32;
                            c[pos] = j;
                            v[pos] = value;
                            pos += 1;
                        } else {
                            v[*at as usize] += value;
                        }
                    };
                    add(aggregate[i], fine.diag[i]);
                    for e in offsets[i]..offsets[i + 1] {
                        add(aggregate[fine_cols[e] as usize], fine.value(e));
                    }
                    *l = (pos - row_first) as u32;
                    for &j in &c[row_first..pos] {
                        slot[j as usize] = u32::MAX;
                    }
                }
            },
        );
    }
}

/// The Galerkin product A꜀ = Pᵀ A P for piecewise-constant P: coarse row I sums the rows
/// `members[start[I]..start[I + 1]]` of A P, the entries in aggregate I on the diagonal.
fn galerkin(ap: &CoarseColumns, start: &[usize], members: &[u32], single: bool) -> LevelMatrix {
    let coarse = start.len() - 1;
    struct Block {
        diag: Vec<f64>,
        lengths: Vec<usize>,
        cols: Vec<u32>,
        vals: Vec<f64>,
    }
    let blocks: Vec<Block> = (0..coarse.div_ceil(COARSE_BLOCK))
        .into_par_iter()
        .map_init(
            || (vec![u32::MAX; coarse], Vec::<u32>::new(), Vec::<f64>::new()),
            |(slot, touched, acc), b| {
                let rows = b * COARSE_BLOCK..((b + 1) * COARSE_BLOCK).min(coarse);
                let mut block = Block {
                    diag: Vec::with_capacity(rows.len()),
                    lengths: Vec::with_capacity(rows.len()),
                    cols: Vec::new(),
                    vals: Vec::new(),
                };
                for big in rows {
                    let mut d = 0.0;
                    touched.clear();
                    acc.clear();
                    for &i in &members[start[big]..start[big + 1]] {
                        let (cols, vals) = ap.row(i as usize);
                        for (&j, &v) in cols.iter().zip(vals) {
                            if j as usize == big {
                                d += v;
                            } else if slot[j as usize] == u32::MAX {
                                slot[j as usize] = touched.len() as u32;
                                touched.push(j);
                                acc.push(v);
                            } else {
                                acc[slot[j as usize] as usize] += v;
                            }
                        }
                    }
                    block.diag.push(d);
                    block.lengths.push(touched.len());
                    for (&j, &v) in touched.iter().zip(acc.iter()) {
                        slot[j as usize] = u32::MAX;
                        block.cols.push(j);
                        block.vals.push(v);
                    }
                }
                block
            },
        )
        .collect();
    let mut m = LevelMatrix {
        diag: Vec::with_capacity(coarse),
        offsets: Vec::with_capacity(coarse + 1),
        ..LevelMatrix::default()
    };
    m.offsets.push(0);
    for b in blocks {
        m.diag.extend_from_slice(&b.diag);
        for l in b.lengths {
            let last = *m.offsets.last().expect("one offset");
            m.offsets.push(last + l);
        }
        m.cols.extend_from_slice(&b.cols);
        if single {
            m.vals32.extend(b.vals.iter().map(|&v| v as f32));
        } else {
            m.vals64.extend_from_slice(&b.vals);
        }
    }
    m
}

/// ω / Aᵢᵢ for every row; an error where a diagonal is not positive.
fn scaled_inverse(diag: &[f64], damping: f64, out: &mut Vec<f64>) -> Result<(), SolveFailure> {
    if diag.iter().any(|&d| !d.is_finite() || d <= 0.0) {
        return Err(SolveFailure::NotPositiveDefinite);
    }
    out.resize(diag.len(), 0.0);
    update(out, |first, chunk| {
        for (k, m) in chunk.iter_mut().enumerate() {
            *m = damping / diag[first + k];
        }
    });
    Ok(())
}

impl Multigrid {
    /// A multigrid preconditioner with the given settings.
    pub fn new(params: MultigridParams) -> Self {
        Self {
            params,
            ..Self::default()
        }
    }

    /// The number of rows on each level, finest first, of the last set-up.
    pub fn level_rows(&self) -> &[usize] {
        &self.level_rows
    }

    /// Builds the hierarchy for `system`.
    fn build(&mut self, system: &PressureSystem) -> Result<(), SolveFailure> {
        let n = system.unknowns();
        let params = self.params;
        first_level_keys(system, &mut self.keys, &mut self.scratch_keys);
        self.level_rows.clear();
        self.level_rows.push(n);
        self.codes.clear();
        self.codes.extend(self.keys.iter().map(|k| k.0));
        let mut depth = 0;
        let mut rows = n;
        while rows > params.coarse_rows.max(1) && depth < MAX_LEVELS {
            if self.levels.len() <= depth {
                self.levels.push(Level::default());
            }
            let level = &mut self.levels[depth];
            // Aggregates: runs of equal code; on the finest level runs of the sorted rows,
            // above it runs of consecutive rows (the coarse rows are in Morton order).
            level.start.clear();
            level.members.clear();
            level.aggregate.resize(rows, 0);
            self.next_codes.clear();
            let shift = if depth == 0 { 0 } else { 3 };
            for (pos, &code) in self.codes.iter().enumerate() {
                let big = code >> shift;
                if self.next_codes.last() != Some(&big) {
                    level.start.push(pos);
                    self.next_codes.push(big);
                }
                let row = if depth == 0 {
                    self.keys[pos].1
                } else {
                    pos as u32
                };
                level.members.push(row);
                level.aggregate[row as usize] = (level.start.len() - 1) as u32;
            }
            level.start.push(rows);
            let coarse = level.start.len() - 1;
            if depth == 0 {
                // The finest level keeps only an f32 copy of the system's values.
                let vals = system.values();
                if params.single_precision {
                    level.matrix.vals32.resize(vals.len(), 0.0);
                    level
                        .matrix
                        .vals32
                        .par_iter_mut()
                        .zip(vals.par_iter())
                        .for_each(|(a, &b)| *a = b as f32);
                } else {
                    level.matrix.vals32.clear();
                }
            }
            let view = if depth == 0 {
                finest(system, &level.matrix.vals32)
            } else {
                level.matrix.view()
            };
            scaled_inverse(view.diag, params.damping, &mut level.scaled_inv_diag)?;
            level.coarse_columns.build(view, &level.aggregate, coarse);
            let next = galerkin(
                &level.coarse_columns,
                &level.start,
                &level.members,
                params.single_precision,
            );
            for v in [&mut level.r, &mut level.x, &mut level.t, &mut level.saved] {
                v.resize(rows, 0.0);
            }
            std::mem::swap(&mut self.codes, &mut self.next_codes);
            depth += 1;
            rows = coarse;
            self.level_rows.push(rows);
            if self.levels.len() <= depth {
                self.levels.push(Level::default());
            }
            self.levels[depth].matrix = next;
        }
        // The coarsest level: the last Galerkin product, or the system itself.
        self.levels.truncate(depth + 1);
        let last = self.levels.pop();
        self.coarsest = match last {
            Some(l) if depth > 0 => l.matrix,
            _ => LevelMatrix {
                diag: system.diagonal().to_vec(),
                offsets: system.offsets().to_vec(),
                cols: system.columns().to_vec(),
                vals64: system.values().to_vec(),
                vals32: Vec::new(),
            },
        };
        let m = self.coarsest.view();
        let mut dense = Mat::<f64>::zeros(rows, rows);
        for i in 0..rows {
            dense[(i, i)] += m.diag[i];
            for e in m.offsets[i]..m.offsets[i + 1] {
                dense[(i, m.cols[e] as usize)] += m.value(e);
            }
        }
        self.coarse_factor = dense.llt(Side::Lower).ok();
        if self.coarse_factor.is_none() {
            scaled_inverse(m.diag, 1.0, &mut self.coarse_inv_diag)?;
        }
        for v in [&mut self.coarse_r, &mut self.coarse_x] {
            v.resize(rows, 0.0);
        }
        Ok(())
    }

    /// Solves the coarsest level: coarse_x = A꜀⁻¹ coarse_r.
    fn coarse_solve(&mut self) {
        self.coarse_x.copy_from_slice(&self.coarse_r);
        let n = self.coarse_x.len();
        match &self.coarse_factor {
            Some(llt) => llt.solve_in_place(MatMut::from_column_major_slice_mut(
                &mut self.coarse_x,
                n,
                1,
            )),
            // Not numerically definite: a diagonal solve (still symmetric and definite).
            None => {
                for (x, d) in self.coarse_x.iter_mut().zip(&self.coarse_inv_diag) {
                    *x *= d;
                }
            }
        }
    }

    /// One cycle on level `depth` from a zero guess: levels[depth].x ≈ A⁻¹ levels[depth].r.
    fn cycle(&mut self, system: &PressureSystem, depth: usize) {
        let params = self.params;
        let last = depth + 1 == self.levels.len();
        {
            let (fine, coarse) = self.levels.split_at_mut(depth + 1);
            let level = &mut fine[depth];
            let Level {
                matrix,
                scaled_inv_diag: w,
                r,
                x,
                t,
                ..
            } = level;
            let a = if depth == 0 {
                finest(system, &matrix.vals32)
            } else {
                matrix.view()
            };
            // Pre-smoothing from zero: x = ω D⁻¹ r, then ν − 1 more sweeps.
            update(x, |first, chunk| {
                for (k, x) in chunk.iter_mut().enumerate() {
                    *x = w[first + k] * r[first + k];
                }
            });
            for _ in 1..params.smoothing_steps {
                jacobi_sweep(a, w, r, x, t);
            }
            residual(a, r, x, t);
            // Restriction: the coarse right-hand side sums the residual over each
            // aggregate.
            let target = if last {
                &mut self.coarse_r
            } else {
                &mut coarse[0].r
            };
            restrict(&level.start, &level.members, t, target);
        }
        if last {
            self.coarse_solve();
        } else {
            self.cycle(system, depth + 1);
            if params.cycle == Cycle::W {
                // Second correction: a cycle on the coarse residual left by the first.
                let c = &mut self.levels[depth + 1];
                let Level {
                    matrix,
                    r,
                    x,
                    t,
                    saved,
                    ..
                } = c;
                saved.copy_from_slice(x);
                residual(matrix.view(), r, x, t);
                std::mem::swap(r, t);
                self.cycle(system, depth + 1);
                let c = &mut self.levels[depth + 1];
                let saved = &c.saved;
                update(&mut c.x, |first, chunk| {
                    for (k, x) in chunk.iter_mut().enumerate() {
                        *x += saved[first + k];
                    }
                });
            }
        }
        // Prolongation and the first post-smoothing sweep in one pass: with x' = x + α P x꜀
        // the residual is r − A x' = t − α (A P) x꜀, t the residual left by the
        // pre-smoothing, so the sweep x' + ω D⁻¹ (r − A x') needs no product with A.
        let (fine, coarse) = self.levels.split_at_mut(depth + 1);
        let level = &mut fine[depth];
        let coarse_x = if last { &self.coarse_x } else { &coarse[0].x };
        let Level {
            matrix,
            scaled_inv_diag: w,
            aggregate,
            coarse_columns: ap,
            r,
            x,
            t,
            ..
        } = level;
        let alpha = params.coarse_scaling;
        {
            let t = &*t;
            update(x, |first, chunk| {
                for (k, x) in chunk.iter_mut().enumerate() {
                    let i = first + k;
                    let (cols, vals) = ap.row(i);
                    let residual = t[i] - alpha * super::sparse_dot(vals, cols, coarse_x);
                    *x += alpha * coarse_x[aggregate[i] as usize] + w[i] * residual;
                }
            });
        }
        let a = if depth == 0 {
            finest(system, &matrix.vals32)
        } else {
            matrix.view()
        };
        for _ in 1..params.smoothing_steps {
            jacobi_sweep(a, w, r, x, t);
        }
    }
}

/// One damped Jacobi sweep x ← x + ω D⁻¹ (r − A x), with `t` as scratch.
fn jacobi_sweep(a: View<'_>, w: &[f64], r: &[f64], x: &mut [f64], t: &mut [f64]) {
    residual(a, r, x, t);
    let t = &*t;
    update(x, |first, chunk| {
        for (k, x) in chunk.iter_mut().enumerate() {
            *x += w[first + k] * t[first + k];
        }
    });
}

/// coarse[I] = Σ of t over the rows `members[start[I]..start[I + 1]]` of aggregate I.
fn restrict(start: &[usize], members: &[u32], t: &[f64], coarse: &mut [f64]) {
    let sum = |big: usize| {
        members[start[big]..start[big + 1]]
            .iter()
            .map(|&i| t[i as usize])
            .fold(0.0, |a, v| a + v)
    };
    if coarse.len() < PARALLEL / 4 {
        for (big, c) in coarse.iter_mut().enumerate() {
            *c = sum(big);
        }
    } else {
        coarse
            .par_chunks_mut(BLOCK)
            .enumerate()
            .for_each(|(b, chunk)| {
                for (k, c) in chunk.iter_mut().enumerate() {
                    *c = sum(b * BLOCK + k);
                }
            });
    }
}

impl Preconditioner for Multigrid {
    fn setup(&mut self, system: &PressureSystem) -> Result<(), SolveFailure> {
        self.build(system)
    }

    fn validate(&self) -> Result<(), BuildError> {
        self.params.validate()
    }

    fn describe(&self) -> String {
        format!("Multigrid {:?}", self.params)
    }

    fn apply(&mut self, system: &PressureSystem, r: &[f64], z: &mut [f64]) {
        if self.levels.is_empty() {
            self.coarse_r.copy_from_slice(r);
            self.coarse_solve();
            z.copy_from_slice(&self.coarse_x);
            return;
        }
        self.levels[0].r.copy_from_slice(r);
        self.cycle(system, 0);
        z.copy_from_slice(&self.levels[0].x);
    }
}

#[cfg(test)]
mod tests {
    use super::{CoarseColumns, LevelMatrix, galerkin, radix_sort};

    /// A symmetric test matrix of 9 rows: a ring with neighbours at distance 1 and 3,
    /// diagonally dominant, and aggregates of 2, 3, 1 and 3 rows (not in row order).
    fn ring() -> (LevelMatrix, Vec<u32>, Vec<usize>, Vec<u32>) {
        let n = 9;
        let mut m = LevelMatrix {
            offsets: vec![0],
            ..LevelMatrix::default()
        };
        for i in 0..n {
            m.diag.push(5.0 + 0.1 * i as f64);
            let mut row: Vec<(u32, f64)> = [1, n - 1, 3, n - 3]
                .iter()
                .map(|&d| {
                    let j = (i + d) % n;
                    let v = -(1.0 + 0.01 * (i.min(j) * 10 + i.max(j)) as f64);
                    (j as u32, v)
                })
                .collect();
            row.sort_by_key(|e| e.0);
            for (j, v) in row {
                m.cols.push(j);
                m.vals64.push(v);
            }
            m.offsets.push(m.cols.len());
        }
        let aggregate = vec![1, 0, 3, 1, 2, 0, 3, 0, 3];
        let (mut start, mut members) = (vec![0], Vec::new());
        for big in 0..4 {
            members.extend((0..n as u32).filter(|&i| aggregate[i as usize] == big));
            start.push(members.len());
        }
        (m, aggregate, start, members)
    }

    /// A P x꜀ read from the kept rows equals A (P x꜀), and Pᵀ (A P) equals the dense
    /// Galerkin product, both to round-off.
    #[test]
    fn coarse_columns_are_a_times_p() {
        let (m, aggregate, start, members) = ring();
        let n = m.diag.len();
        let mut ap = CoarseColumns::default();
        ap.build(m.view(), &aggregate, 4);
        let xc = [0.7, -1.3, 2.1, 0.4];
        let px: Vec<f64> = aggregate.iter().map(|&a| xc[a as usize]).collect();
        for (i, &own) in aggregate.iter().enumerate() {
            let (cols, vals) = ap.row(i);
            assert!(cols.len() <= m.offsets[i + 1] - m.offsets[i] + 1);
            assert_eq!(cols[0], own, "the own aggregate first");
            let kept = super::super::sparse_dot(vals, cols, &xc);
            let direct = m.view().row_product(i, &px);
            approx::assert_relative_eq!(kept, direct, max_relative = 1e-14);
        }
        let coarse = galerkin(&ap, &start, &members, false);
        for big in 0..4 {
            for other in 0..4 {
                let e: Vec<f64> = aggregate
                    .iter()
                    .map(|&a| if a == other { 1.0 } else { 0.0 })
                    .collect();
                let dense: f64 = (0..n)
                    .filter(|&i| aggregate[i] == big)
                    .map(|i| m.view().row_product(i, &e))
                    .sum();
                let got = if big == other {
                    coarse.diag[big as usize]
                } else {
                    let range = coarse.offsets[big as usize]..coarse.offsets[big as usize + 1];
                    range
                        .filter(|&e| coarse.cols[e] == other)
                        .map(|e| coarse.vals64[e])
                        .sum()
                };
                approx::assert_relative_eq!(got, dense, max_relative = 1e-14, epsilon = 1e-15);
            }
        }
    }

    /// The radix sort orders the keys as a comparison sort does, by code and then by row,
    /// for codes of one, two and six passes, with repeated codes and an empty input.
    #[test]
    fn radix_sort_orders_by_code_then_row() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut scratch = Vec::new();
        for (count, bits) in [(0usize, 8u32), (1000, 8), (5000, 20), (5000, 63)] {
            let mut keys: Vec<(u64, u32)> = (0..count)
                .map(|r| (next() >> (64 - bits) >> (next() % 3), r as u32))
                .collect();
            let mut expected = keys.clone();
            expected.sort_unstable();
            radix_sort(&mut keys, &mut scratch);
            assert_eq!(keys, expected, "{count} keys of {bits} bits");
        }
    }
}
