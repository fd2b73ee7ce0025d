//! The exact solve: supernodal sparse Cholesky factorisation of faer.

use super::interface::{LinearSolver, SolveFailure, SolveReport};
use crate::pressure::incompressibility::PressureSystem;
use faer::prelude::Solve;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{MatMut, Side};

/// Supernodal sparse Cholesky factorisation (faer), refactorised every step; exact, and a
/// reference for up to about 20k unknowns (its cost grows quickly with the size).
#[derive(Clone, Debug, Default)]
pub struct Cholesky {
    residual: Vec<f64>,
}

impl LinearSolver for Cholesky {
    fn solve(
        &mut self,
        system: &PressureSystem,
        x: &mut [f64],
    ) -> Result<SolveReport, SolveFailure> {
        let n = system.unknowns();
        if n == 0 {
            return Ok(SolveReport::default());
        }
        let start = std::time::Instant::now();
        let (ptr, idx, val) = system.lower_csc();
        let symbolic = SymbolicSparseColMatRef::new_checked(n, n, &ptr, None, &idx);
        let a = SparseColMatRef::new(symbolic, &val);
        let llt = a
            .sp_cholesky(Side::Lower)
            .map_err(|e| SolveFailure::Factorization(format!("{e:?}")))?;
        let setup_seconds = start.elapsed().as_secs_f64();
        x.copy_from_slice(system.rhs());
        llt.solve_in_place(MatMut::from_column_major_slice_mut(x, n, 1));
        Ok(SolveReport {
            iterations: 0,
            residual: system.relative_residual(x, &mut self.residual),
            setup_seconds,
        })
    }

    fn verifies_residual(&self) -> bool {
        true
    }
}
