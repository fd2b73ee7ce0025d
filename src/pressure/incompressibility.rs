//! The pressure Poisson equation (stage 4 of the step, paper eq. 11).
//!
//! ⟨∇²P⟩ᵢⁿ⁺¹ − (α ρ / Δt²) Pᵢⁿ⁺¹ = sᵢ
//!
//! is written for every fluid and wall particle not on the free surface, with the source
//! sᵢ of [`crate::pressure::source`] (standard: sᵢ = −γ (ρ / Δt²) (n*ᵢ − n⁰) / n⁰). Multiplying by
//! −λ n⁰ / (2d) (Laplacian radius) gives the symmetric positive definite system A P = b with
//!
//! * Aᵢᵢ = Σⱼ wᵢⱼ + α ρ λ n⁰ / (2d Δt²), the sum over the fluid and wall neighbours,
//!   free-surface ones included (their P = 0 is the Dirichlet condition);
//! * Aᵢⱼ = −wᵢⱼ for a neighbour j that is itself a row;
//! * bᵢ = −λ n⁰ sᵢ / (2d).
//!
//! Dummy particles are not in the system. The matrix is built straight from the neighbour
//! lists into compressed rows (diagonal kept apart), in parallel.

use crate::operators::OperatorContext;
use crate::operators::neighbors::{Neighbor, ROW_BLOCK, par_fill_rows};
use crate::space::Vector;
use rayon::prelude::*;

/// Systems smaller than this are multiplied on one thread.
pub(crate) const PARALLEL_ROWS: usize = 16_384;

/// Marks a particle that owns no row of the system.
pub(crate) const NO_ROW: u32 = u32::MAX;

/// The coefficients of the pressure equation's diagonal term.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoissonCoefficients {
    /// Fluid density ρ (kg/m³).
    pub density: f64,
    /// Time step Δt (s).
    pub dt: f64,
    /// Compressibility α (1/Pa) on the diagonal (α ≥ 0).
    pub compressibility: f64,
    /// Initial particle spacing l₀ (m), which the geometric multigrid's aggregates are
    /// measured in.
    pub spacing: f64,
}

/// The assembled pressure system A P = b in compressed rows, with the map between rows
/// and particles. Allocations are reused from one step to the next.
#[derive(Clone, Debug, Default)]
pub struct PressureSystem {
    pub(crate) row_of: Vec<u32>,
    pub(crate) particle_of: Vec<u32>,
    pub(crate) diag: Vec<f64>,
    pub(crate) offsets: Vec<usize>,
    pub(crate) cols: Vec<u32>,
    pub(crate) vals: Vec<f64>,
    pub(crate) rhs: Vec<f64>,
    /// The position of each row's particle (x, y, z; z = 0 in 2D).
    pub(crate) points: Vec<[f64; 3]>,
    /// l₀ of the assembly.
    pub(crate) spacing: f64,
    /// The compressibility part α ρ λ n⁰ / (2d Δt²) of every diagonal entry.
    pub(crate) diag_alpha: f64,
    /// Union–find parents and per-cluster flags of [`PressureSystem::sealed_clusters`].
    parent: Vec<u32>,
    grounded: Vec<bool>,
    /// Per sealed cluster (indexed by its label): a sum and a count (the source balance;
    /// the gauge's top-layer pressure and size), the number of fluid rows and the top
    /// height (the gauge's).
    cluster_sum: Vec<f64>,
    cluster_count: Vec<usize>,
    cluster_fluid: Vec<usize>,
    cluster_top: Vec<f64>,
}

impl PressureSystem {
    /// Number of unknowns (rows).
    pub fn unknowns(&self) -> usize {
        self.particle_of.len()
    }

    /// Number of stored off-diagonal entries.
    pub fn off_diagonals(&self) -> usize {
        self.cols.len()
    }

    /// The particle that owns `row`.
    pub fn particle(&self, row: usize) -> usize {
        self.particle_of[row] as usize
    }

    /// The right-hand side b.
    pub fn rhs(&self) -> &[f64] {
        &self.rhs
    }

    /// The diagonal Aᵢᵢ, one entry per row.
    pub fn diagonal(&self) -> &[f64] {
        &self.diag
    }

    /// Row r's off-diagonal entries are `columns()[offsets()[r]..offsets()[r + 1]]`
    /// (compressed rows, `rows + 1` offsets).
    pub fn offsets(&self) -> &[usize] {
        &self.offsets
    }

    /// The column (row index) of every off-diagonal entry.
    pub fn columns(&self) -> &[u32] {
        &self.cols
    }

    /// The value Aᵢⱼ = −wᵢⱼ of every off-diagonal entry.
    pub fn values(&self) -> &[f64] {
        &self.vals
    }

    /// The position of each row's particle at the assembly, as (x, y, z) with z = 0 in
    /// 2D: what a geometric preconditioner aggregates by.
    pub fn points(&self) -> &[[f64; 3]] {
        &self.points
    }

    /// The particle spacing l₀ of the assembly (m).
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// Assembles the system from the surface flags (indexed by particle, for the rows of
    /// the neighbour list), the source sᵢ of each particle that owns a row (evaluated
    /// only for those) and the Laplacian's weight of each coupled pair (i, neighbour),
    /// the neighbour taken from [`NeighborList::laplacian_of`](crate::operators::neighbors::NeighborList::laplacian_of): its
    /// [`Neighbor::w`] for the standard Laplacian,
    /// [`HigherOrderLaplacian::weight`](crate::operators::laplacian::HigherOrderLaplacian::weight)
    /// for the higher-order one. A pair couples when its kernel weight is not zero (inside
    /// the Laplacian radius) and the neighbour carries a pressure.
    pub fn assemble<V: Vector>(
        &mut self,
        ctx: &OperatorContext<'_, V>,
        surface: &[bool],
        source: impl Fn(usize) -> f64 + Sync,
        weight: impl Fn(usize, &Neighbor) -> f64 + Sync,
        coeffs: &PoissonCoefficients,
    ) {
        let np = ctx.pressure_particles;
        // Rows: pressure particles off the free surface, in particle order.
        self.row_of.resize(np, NO_ROW);
        self.particle_of.clear();
        for (i, (row, &on_surface)) in self.row_of.iter_mut().zip(&surface[..np]).enumerate() {
            if on_surface {
                *row = NO_ROW;
            } else {
                *row = self.particle_of.len() as u32;
                self.particle_of.push(i as u32);
            }
        }
        let rows = self.particle_of.len();
        let d = ctx.dim();
        let scale = ctx.lattice_lap.lambda * ctx.lattice_lap.n0 / (2.0 * d * coeffs.dt * coeffs.dt);
        let diag_alpha = coeffs.compressibility * coeffs.density * scale;
        self.diag_alpha = diag_alpha;
        let rhs_scale = -ctx.lattice_lap.lambda * ctx.lattice_lap.n0 / (2.0 * d);

        let row_of = &self.row_of;
        let particle_of = &self.particle_of;
        let is_coupled = |nb: &Neighbor| nb.w != 0.0 && ctx.has_pressure(nb.j as usize);
        self.offsets.resize(rows + 1, 0);
        self.offsets[0] = 0;
        self.diag.resize(rows, 0.0);
        self.rhs.resize(rows, 0.0);
        self.offsets[1..]
            .par_iter_mut()
            .zip(self.diag.par_iter_mut())
            .zip(self.rhs.par_iter_mut())
            .enumerate()
            .for_each(|(r, ((count, diag), rhs))| {
                let i = particle_of[r] as usize;
                let (mut c, mut s) = (0, diag_alpha);
                for nb in ctx
                    .neighbors
                    .laplacian_of(i)
                    .iter()
                    .filter(|nb| is_coupled(nb))
                {
                    s += weight(i, nb);
                    if row_of[nb.j as usize] != NO_ROW {
                        c += 1;
                    }
                }
                *count = c;
                *diag = s;
                *rhs = rhs_scale * source(i);
            });
        self.spacing = coeffs.spacing;
        self.points.resize(rows, [0.0; 3]);
        let positions = ctx.positions;
        self.points
            .par_iter_mut()
            .zip(particle_of.par_iter())
            .for_each(|(point, &i)| {
                let p = positions[i as usize];
                for (k, c) in point.iter_mut().enumerate().take(V::DIM) {
                    *c = p.get(k);
                }
            });
        for r in 0..rows {
            self.offsets[r + 1] += self.offsets[r];
        }
        let nnz = self.offsets[rows];
        self.cols.resize(nnz, 0);
        self.vals.resize(nnz, 0.0);
        par_fill_rows(
            &self.offsets,
            &mut self.cols,
            &mut self.vals,
            |r, cols, vals| {
                let i = particle_of[r] as usize;
                let coupled = ctx
                    .neighbors
                    .laplacian_of(i)
                    .iter()
                    .filter(|nb| is_coupled(nb))
                    .filter_map(|nb| {
                        let c = row_of[nb.j as usize];
                        (c != NO_ROW).then(|| (c, weight(i, nb)))
                    });
                for ((col, val), (c, w)) in cols.iter_mut().zip(vals.iter_mut()).zip(coupled) {
                    *col = c;
                    *val = -w;
                }
            },
        );
    }

    /// y = A x, rows in parallel (sequential below 16 384 rows, where
    /// spawning tasks costs more than the product).
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        let block = |(b, chunk): (usize, &mut [f64])| {
            let first = b * ROW_BLOCK;
            for (k, yr) in chunk.iter_mut().enumerate() {
                *yr = self.row_product(first + k, x);
            }
        };
        if y.len() < PARALLEL_ROWS {
            y.chunks_mut(ROW_BLOCK).enumerate().for_each(block);
        } else {
            y.par_chunks_mut(ROW_BLOCK).enumerate().for_each(block);
        }
    }

    /// (A x)ᵣ for row r.
    #[inline]
    fn row_product(&self, r: usize, x: &[f64]) -> f64 {
        let range = self.offsets[r]..self.offsets[r + 1];
        self.diag[r] * x[r]
            + crate::pressure::solver::sparse_dot(&self.vals[range.clone()], &self.cols[range], x)
    }

    /// y = A x as [`PressureSystem::apply`], returning ⟨x, y⟩ summed in fixed blocks of
    /// rows, so that the value does not depend on the number of threads.
    pub fn apply_dot(&self, x: &[f64], y: &mut [f64]) -> f64 {
        crate::pressure::solver::update_sum(y, |first, chunk| {
            let mut acc = 0.0;
            for (k, yr) in chunk.iter_mut().enumerate() {
                let r = first + k;
                *yr = self.row_product(r, x);
                acc += x[r] * *yr;
            }
            acc
        })
    }

    /// The row-sum surplus Aᵢᵢ − Σⱼ|Aᵢⱼ| of `row`: positive where the row is coupled to a
    /// Dirichlet (free-surface) particle or carries compressibility.
    fn surplus(&self, row: usize) -> f64 {
        let off: f64 = self.vals[self.offsets[row]..self.offsets[row + 1]]
            .iter()
            .map(|v| v.abs())
            .sum();
        self.diag[row] - off
    }

    /// Labels the connected clusters of rows that have no Dirichlet coupling — no row of
    /// the cluster touches a free-surface particle (sealed water: a closed box full of
    /// water, a pocket trapped under a lid). On return `label[r]` is the cluster's root row
    /// for a sealed row and `u32::MAX` otherwise; returns the number of sealed rows.
    /// Union–find, O(non-zeros); the buffers are reused from step to step.
    pub fn sealed_clusters(&mut self, label: &mut Vec<u32>) -> usize {
        let rows = self.unknowns();
        self.parent.clear();
        self.parent.extend(0..rows as u32);
        fn find(parent: &mut [u32], mut a: u32) -> u32 {
            while parent[a as usize] != a {
                parent[a as usize] = parent[parent[a as usize] as usize];
                a = parent[a as usize];
            }
            a
        }
        // The pattern is symmetric, so each coupling is joined once, from its higher row;
        // a cluster's root is its lowest row whatever the order of the joins.
        for r in 0..rows {
            let mut a = find(&mut self.parent, r as u32);
            for &c in &self.cols[self.offsets[r]..self.offsets[r + 1]] {
                if c >= r as u32 {
                    continue;
                }
                let b = find(&mut self.parent, c);
                if a != b {
                    self.parent[a.max(b) as usize] = a.min(b);
                    a = a.min(b);
                }
            }
        }
        self.grounded.clear();
        self.grounded.resize(rows, false);
        for r in 0..rows {
            let surplus = self.surplus(r) - self.diag_alpha;
            if surplus > 1e-12 * self.diag[r].abs().max(f64::MIN_POSITIVE) {
                let root = find(&mut self.parent, r as u32);
                self.grounded[root as usize] = true;
            }
        }
        label.clear();
        let mut sealed = 0;
        for r in 0..rows {
            let root = find(&mut self.parent, r as u32);
            if self.grounded[root as usize] {
                label.push(NO_ROW);
            } else {
                label.push(root);
                sealed += 1;
            }
        }
        sealed
    }

    /// Finds a connected cluster of rows with no Dirichlet coupling (a singular block of
    /// A when α = 0). Returns a particle of the first such cluster. O(non-zeros).
    pub fn find_floating_cluster(&mut self) -> Option<usize> {
        let mut label = Vec::new();
        self.sealed_clusters(&mut label);
        label
            .iter()
            .position(|&l| l != NO_ROW)
            .map(|r| self.particle(r))
    }

    /// Makes the source of every sealed cluster (labels from
    /// [`PressureSystem::sealed_clusters`]) sum to zero: the compatibility condition of a
    /// pressure equation with no Dirichlet condition, whose solution is then defined up to
    /// a constant.
    pub fn balance_sealed_sources(&mut self, label: &[u32]) {
        let rows = self.unknowns();
        self.cluster_sum.clear();
        self.cluster_sum.resize(rows, 0.0);
        self.cluster_count.clear();
        self.cluster_count.resize(rows, 0);
        for (r, &l) in label.iter().enumerate() {
            if l != NO_ROW {
                self.cluster_sum[l as usize] += self.rhs[r];
                self.cluster_count[l as usize] += 1;
            }
        }
        for (r, &l) in label.iter().enumerate() {
            if l != NO_ROW {
                let l = l as usize;
                self.rhs[r] -= self.cluster_sum[l] / self.cluster_count[l] as f64;
            }
        }
    }

    /// Fixes the free constant of every sealed cluster's pressure `x` (one value per row),
    /// as in a container filled to the brim and sealed at atmospheric pressure: the mean
    /// pressure of the cluster's top layer is zero. The top layer is the cluster's fluid
    /// particles (those below `fluid`; all its particles when it has none) whose height
    /// `height(particle)` (along −g) is within `band` of the cluster's highest. A mean
    /// over the layer, not the lowest value, so that one particle's fluctuation does not
    /// shift the whole cluster; fluid only, because the wall layer over the water carries
    /// the pressure continued one spacing beyond it.
    pub fn gauge_sealed(
        &mut self,
        label: &[u32],
        x: &mut [f64],
        fluid: usize,
        band: f64,
        height: impl Fn(usize) -> f64,
    ) {
        let rows = self.unknowns();
        self.cluster_fluid.clear();
        self.cluster_fluid.resize(rows, 0);
        for (r, &l) in label.iter().enumerate() {
            if l != NO_ROW && (self.particle_of[r] as usize) < fluid {
                self.cluster_fluid[l as usize] += 1;
            }
        }
        // The rows that define the gauge: the fluid ones, or all of a cluster without fluid.
        let gauged = |s: &Self, r: usize, l: usize| {
            s.cluster_fluid[l] == 0 || (s.particle_of[r] as usize) < fluid
        };
        self.cluster_top.clear();
        self.cluster_top.resize(rows, f64::NEG_INFINITY);
        for (r, &l) in label.iter().enumerate() {
            if l != NO_ROW && gauged(self, r, l as usize) {
                let top = &mut self.cluster_top[l as usize];
                *top = top.max(height(self.particle_of[r] as usize));
            }
        }
        self.cluster_sum.clear();
        self.cluster_sum.resize(rows, 0.0);
        self.cluster_count.clear();
        self.cluster_count.resize(rows, 0);
        for (r, &l) in label.iter().enumerate() {
            let l = l as usize;
            if l != NO_ROW as usize
                && gauged(self, r, l)
                && height(self.particle_of[r] as usize) >= self.cluster_top[l] - band
            {
                self.cluster_sum[l] += x[r];
                self.cluster_count[l] += 1;
            }
        }
        for (r, &l) in label.iter().enumerate() {
            if l != NO_ROW {
                let l = l as usize;
                x[r] -= self.cluster_sum[l] / self.cluster_count[l].max(1) as f64;
            }
        }
    }

    /// ‖b − A x‖ / ‖b‖ (or ‖b − A x‖ when b = 0).
    pub fn relative_residual(&self, x: &[f64], scratch: &mut Vec<f64>) -> f64 {
        scratch.resize(self.unknowns(), 0.0);
        self.apply(x, scratch);
        let (mut rr, mut bb) = (0.0, 0.0);
        for (ax, b) in scratch.iter().zip(&self.rhs) {
            rr += (b - ax) * (b - ax);
            bb += b * b;
        }
        if bb > 0.0 {
            (rr / bb).sqrt()
        } else {
            rr.sqrt()
        }
    }

    /// The rows of A as sorted (column, value) lists including the diagonal, upper part
    /// only (column ≥ row): the lower triangle of A in compressed columns.
    pub(crate) fn lower_csc(&self) -> (Vec<usize>, Vec<usize>, Vec<f64>) {
        let rows = self.unknowns();
        let mut ptr = Vec::with_capacity(rows + 1);
        let mut idx = Vec::new();
        let mut val = Vec::new();
        ptr.push(0);
        let mut row: Vec<(usize, f64)> = Vec::new();
        for r in 0..rows {
            row.clear();
            row.push((r, self.diag[r]));
            for e in self.offsets[r]..self.offsets[r + 1] {
                let c = self.cols[e] as usize;
                if c > r {
                    row.push((c, self.vals[e]));
                }
            }
            row.sort_unstable_by_key(|e| e.0);
            for &(c, v) in &row {
                idx.push(c);
                val.push(v);
            }
            ptr.push(idx.len());
        }
        (ptr, idx, val)
    }
}
