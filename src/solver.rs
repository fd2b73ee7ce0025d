//! Solving the pressure system with faer (SPEC §6): preconditioned conjugate gradient, or
//! supernodal sparse Cholesky as an exact reference for small systems.

use crate::incompressibility::{PARALLEL_ROWS, PressureSystem};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::matrix_free::conjugate_gradient::{
    CgError, CgParams, conjugate_gradient, conjugate_gradient_scratch,
};
use faer::matrix_free::{InitialGuessStatus, LinOp, Precond};
use faer::prelude::Solve;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{MatMut, MatRef, Par, Side};
use rayon::prelude::*;

/// Which linear solver the pressure equation uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PressureSolver {
    /// Preconditioned conjugate gradient (faer), warm-started from the previous pressure.
    ConjugateGradient {
        /// Relative residual ‖b − A P‖ / ‖b‖ at which the iteration stops.
        tolerance: f64,
        /// Iteration cap; reaching it is an error.
        max_iterations: usize,
        /// The preconditioner.
        preconditioner: Preconditioner,
    },
    /// Supernodal sparse Cholesky factorisation (faer), exact; its cost grows quickly
    /// with the system size (a reference for up to about 20k unknowns).
    Cholesky,
}

impl Default for PressureSolver {
    fn default() -> Self {
        PressureSolver::ConjugateGradient {
            tolerance: 1e-8,
            max_iterations: 2000,
            preconditioner: Preconditioner::Jacobi,
        }
    }
}

/// Preconditioner for the conjugate gradient.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Preconditioner {
    /// Diagonal (Jacobi) scaling M = diag(A).
    #[default]
    Jacobi,
    /// No preconditioning.
    Identity,
}

/// What a successful solve reports.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveReport {
    /// Iterations taken (0 for Cholesky).
    pub iterations: usize,
    /// Final relative residual ‖b − A P‖ / ‖b‖.
    pub residual: f64,
}

/// Why a solve failed.
#[derive(Clone, Debug, PartialEq)]
pub enum SolveFailure {
    /// The iteration cap was reached.
    NoConvergence {
        /// Iterations taken.
        iterations: usize,
        /// Final relative residual.
        residual: f64,
    },
    /// The matrix or preconditioner was found not positive definite.
    NotPositiveDefinite,
    /// The sparse factorisation failed.
    Factorization(String),
}

/// Reused memory of the solver.
#[derive(Default)]
pub struct SolverWorkspace {
    buffer: Option<MemBuffer>,
    capacity: usize,
    inv_diag: Vec<f64>,
    residual: Vec<f64>,
}

/// A: the pressure matrix as faer's linear operator; its product runs rows in parallel
/// with rayon (faer's own sparse product ignores `Par`).
#[derive(Debug)]
struct MatrixOperator<'a>(&'a PressureSystem);

/// M⁻¹ = diag(A)⁻¹, or the identity.
#[derive(Debug)]
struct DiagonalPreconditioner<'a>(&'a [f64]);

fn column(m: MatRef<'_, f64>) -> &[f64] {
    m.col(0)
        .try_as_col_major()
        .expect("contiguous column")
        .as_slice()
}

fn column_mut(m: MatMut<'_, f64>) -> &mut [f64] {
    m.col_mut(0)
        .try_as_col_major_mut()
        .expect("contiguous column")
        .as_slice_mut()
}

impl LinOp<f64> for MatrixOperator<'_> {
    fn apply_scratch(&self, _: usize, _: Par) -> StackReq {
        StackReq::EMPTY
    }
    fn nrows(&self) -> usize {
        self.0.unknowns()
    }
    fn ncols(&self) -> usize {
        self.0.unknowns()
    }
    fn apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, _: Par, _: &mut MemStack) {
        self.0.apply(column(rhs), column_mut(out));
    }
    fn conj_apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, par: Par, s: &mut MemStack) {
        self.apply(out, rhs, par, s);
    }
}

impl LinOp<f64> for DiagonalPreconditioner<'_> {
    fn apply_scratch(&self, _: usize, _: Par) -> StackReq {
        StackReq::EMPTY
    }
    fn nrows(&self) -> usize {
        self.0.len()
    }
    fn ncols(&self) -> usize {
        self.0.len()
    }
    fn apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, _: Par, _: &mut MemStack) {
        let (out, rhs) = (column_mut(out), column(rhs));
        if out.len() < PARALLEL_ROWS {
            for ((o, r), d) in out.iter_mut().zip(rhs).zip(self.0) {
                *o = r * d;
            }
        } else {
            out.par_iter_mut()
                .zip(rhs.par_iter().zip(self.0.par_iter()))
                .for_each(|(o, (r, d))| *o = r * d);
        }
    }
    fn conj_apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, par: Par, s: &mut MemStack) {
        self.apply(out, rhs, par, s);
    }
}

impl Precond<f64> for DiagonalPreconditioner<'_> {}

impl PressureSolver {
    /// Solves A x = b in place; `x` holds the initial guess on entry (warm start) and the
    /// solution on exit.
    pub fn solve(
        &self,
        system: &PressureSystem,
        x: &mut [f64],
        ws: &mut SolverWorkspace,
    ) -> Result<SolveReport, SolveFailure> {
        let n = system.unknowns();
        if n == 0 {
            return Ok(SolveReport::default());
        }
        match *self {
            PressureSolver::ConjugateGradient {
                tolerance,
                max_iterations,
                preconditioner,
            } => {
                ws.inv_diag.resize(n, 1.0);
                match preconditioner {
                    Preconditioner::Jacobi => ws
                        .inv_diag
                        .par_iter_mut()
                        .zip(system.diag.par_iter())
                        .for_each(|(m, d)| *m = 1.0 / d),
                    Preconditioner::Identity => ws.inv_diag.iter_mut().for_each(|m| *m = 1.0),
                }
                let op = MatrixOperator(system);
                let pre = DiagonalPreconditioner(&ws.inv_diag);
                // faer's reductions run sequentially so that results do not depend on the
                // number of threads; the matrix product is parallel.
                let par = Par::Seq;
                if ws.buffer.is_none() || ws.capacity < n {
                    let req = conjugate_gradient_scratch(&pre, &op, 1, par);
                    ws.buffer = Some(MemBuffer::new(req));
                    ws.capacity = n;
                }
                let stack = MemStack::new(ws.buffer.as_mut().expect("allocated above"));
                // `InitialGuessStatus::Zero` is unreliable in faer 0.24: always pass the
                // guess as possibly non-zero.
                let params = CgParams::<f64> {
                    initial_guess: InitialGuessStatus::MaybeNonZero,
                    rel_tolerance: tolerance,
                    abs_tolerance: 0.0,
                    max_iters: max_iterations,
                    ..Default::default()
                };
                let mut iterations = 0usize;
                let result = conjugate_gradient(
                    MatMut::from_column_major_slice_mut(x, n, 1),
                    &pre,
                    &op,
                    MatRef::from_column_major_slice(&system.rhs, n, 1),
                    params,
                    |_| iterations += 1,
                    par,
                    stack,
                );
                match result {
                    Ok(info) => Ok(SolveReport {
                        iterations: info.iter_count,
                        residual: info.rel_residual,
                    }),
                    // faer reports the starting residual here: compute the final one.
                    Err(CgError::NoConvergence { .. }) => Err(SolveFailure::NoConvergence {
                        iterations,
                        residual: system.relative_residual(x, &mut ws.residual),
                    }),
                    Err(_) => Err(SolveFailure::NotPositiveDefinite),
                }
            }
            PressureSolver::Cholesky => {
                let (ptr, idx, val) = system.lower_csc();
                let symbolic = SymbolicSparseColMatRef::new_checked(n, n, &ptr, None, &idx);
                let a = SparseColMatRef::new(symbolic, &val);
                let llt = a
                    .sp_cholesky(Side::Lower)
                    .map_err(|e| SolveFailure::Factorization(format!("{e:?}")))?;
                x.copy_from_slice(&system.rhs);
                llt.solve_in_place(MatMut::from_column_major_slice_mut(x, n, 1));
                let residual = system.relative_residual(x, &mut ws.residual);
                Ok(SolveReport {
                    iterations: 0,
                    residual,
                })
            }
        }
    }
}
