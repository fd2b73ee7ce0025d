//! The simplest preconditioners: the identity and diagonal (Jacobi) scaling.

use super::interface::{Preconditioner, SolveFailure};
use super::reduction::update;
use crate::pressure::incompressibility::PressureSystem;

/// No preconditioning, M = I.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Identity;

impl Preconditioner for Identity {
    fn setup(&mut self, _: &PressureSystem) -> Result<(), SolveFailure> {
        Ok(())
    }
    fn apply(&mut self, _: &PressureSystem, r: &[f64], z: &mut [f64]) {
        z.copy_from_slice(r);
    }
}

/// Diagonal scaling, M = diag(A).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Jacobi {
    inv_diag: Vec<f64>,
}

impl Preconditioner for Jacobi {
    fn setup(&mut self, system: &PressureSystem) -> Result<(), SolveFailure> {
        let diag = system.diagonal();
        if diag.iter().any(|&d| !d.is_finite() || d <= 0.0) {
            return Err(SolveFailure::NotPositiveDefinite);
        }
        self.inv_diag.resize(diag.len(), 0.0);
        update(&mut self.inv_diag, |first, chunk| {
            for (k, m) in chunk.iter_mut().enumerate() {
                *m = 1.0 / diag[first + k];
            }
        });
        Ok(())
    }
    fn apply(&mut self, _: &PressureSystem, r: &[f64], z: &mut [f64]) {
        let inv = &self.inv_diag;
        update(z, |first, chunk| {
            for (k, z) in chunk.iter_mut().enumerate() {
                *z = r[first + k] * inv[first + k];
            }
        });
    }
}
