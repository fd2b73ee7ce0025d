//! A preconditioned conjugate gradient (Hestenes & Stiefel 1952; Saad 2003, Alg. 9.1)
//! whose result is bit-identical for any number of threads: every product and vector
//! update runs in parallel, and every inner product is summed in fixed blocks
//! (see `reduction`).

use super::interface::{LinearSolver, Preconditioner, SolveFailure, SolveReport};
use super::multigrid::Multigrid;
use super::preconditioner::{Identity, Jacobi};
use super::reduction::{BLOCK, PARALLEL, dot, update};
use crate::error::BuildError;
use crate::pressure::incompressibility::PressureSystem;
use rayon::prelude::*;

/// The stopping rule of the conjugate gradient, validated in one place.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CgParams {
    /// Relative residual ‖b − A P‖ / ‖b‖ at which the iteration stops.
    pub tolerance: f64,
    /// Iteration cap; reaching it is an error.
    pub max_iterations: usize,
}

impl Default for CgParams {
    fn default() -> Self {
        Self {
            tolerance: 1e-8,
            max_iterations: 2000,
        }
    }
}

impl CgParams {
    /// Checks the settings; the error names the field and the value.
    pub fn validate(&self) -> Result<(), BuildError> {
        let t = self.tolerance;
        if !(t.is_finite() && t > 0.0 && t < 1.0) {
            return Err(BuildError::InvalidParameter {
                field: "solver.tolerance",
                value: t,
                expected: "in (0, 1)",
            });
        }
        if self.max_iterations == 0 {
            return Err(BuildError::InvalidParameter {
                field: "solver.max_iterations",
                value: 0.0,
                expected: ">= 1",
            });
        }
        Ok(())
    }
}

/// The preconditioned conjugate gradient, warm-started from the previous pressure, with
/// preconditioner `P` ([`Multigrid`] by default). Its vectors are reused from step to step.
#[derive(Clone, Debug, Default)]
pub struct ConjugateGradient<P: Preconditioner = Multigrid> {
    /// The stopping rule.
    pub params: CgParams,
    /// The preconditioner M.
    pub preconditioner: P,
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
}

impl ConjugateGradient<Multigrid> {
    /// CG to 1e-8 with the [`Multigrid`] preconditioner (the default solver).
    pub fn multigrid() -> Self {
        Self::default()
    }
}

impl ConjugateGradient<Jacobi> {
    /// CG to 1e-8 with diagonal (Jacobi) scaling.
    pub fn jacobi() -> Self {
        Self::default()
    }
}

impl ConjugateGradient<Identity> {
    /// CG to 1e-8 without a preconditioner.
    pub fn unpreconditioned() -> Self {
        Self::default()
    }
}

impl<P: Preconditioner> ConjugateGradient<P> {
    /// A conjugate gradient with the given stopping rule and preconditioner.
    pub fn new(params: CgParams, preconditioner: P) -> Self {
        Self {
            params,
            preconditioner,
            r: Vec::new(),
            z: Vec::new(),
            p: Vec::new(),
            q: Vec::new(),
        }
    }

    /// Sets the relative residual at which the iteration stops.
    #[must_use]
    pub fn tolerance(mut self, tolerance: f64) -> Self {
        self.params.tolerance = tolerance;
        self
    }

    /// Sets the iteration cap.
    #[must_use]
    pub fn max_iterations(mut self, max_iterations: usize) -> Self {
        self.params.max_iterations = max_iterations;
        self
    }
}

/// x ← x + α p and r ← r − α q in one pass; returns ‖r‖² summed in fixed blocks.
fn step_and_norm(x: &mut [f64], r: &mut [f64], p: &[f64], q: &[f64], alpha: f64) -> f64 {
    let block = |((b, x), r): ((usize, &mut [f64]), &mut [f64])| {
        let first = b * BLOCK;
        let mut s = 0.0;
        for (k, (x, r)) in x.iter_mut().zip(r.iter_mut()).enumerate() {
            *x += alpha * p[first + k];
            *r -= alpha * q[first + k];
            s += *r * *r;
        }
        s
    };
    let sums: Vec<f64> = if x.len() < PARALLEL {
        x.chunks_mut(BLOCK)
            .enumerate()
            .zip(r.chunks_mut(BLOCK))
            .map(block)
            .collect()
    } else {
        x.par_chunks_mut(BLOCK)
            .enumerate()
            .zip(r.par_chunks_mut(BLOCK))
            .map(block)
            .collect()
    };
    sums.into_iter().fold(0.0, |a, s| a + s)
}

impl<P: Preconditioner> LinearSolver for ConjugateGradient<P> {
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
        self.preconditioner.setup(system)?;
        let setup_seconds = start.elapsed().as_secs_f64();
        let b = system.rhs();
        for v in [&mut self.r, &mut self.z, &mut self.p, &mut self.q] {
            v.resize(n, 0.0);
        }
        let bb = dot(b, b);
        if bb == 0.0 {
            x.iter_mut().for_each(|v| *v = 0.0);
            return Ok(SolveReport {
                setup_seconds,
                ..SolveReport::default()
            });
        }
        let target = self.params.tolerance * self.params.tolerance * bb;
        // r₀ = b − A x₀.
        system.apply(x, &mut self.q);
        let q = &self.q;
        update(&mut self.r, |first, chunk| {
            for (k, r) in chunk.iter_mut().enumerate() {
                *r = b[first + k] - q[first + k];
            }
        });
        let mut rr = dot(&self.r, &self.r);
        let mut iterations = 0;
        if rr > target {
            self.preconditioner.apply(system, &self.r, &mut self.z);
            self.p.copy_from_slice(&self.z);
            let mut rho = dot(&self.r, &self.z);
            loop {
                if iterations == self.params.max_iterations {
                    return Err(SolveFailure::NoConvergence {
                        iterations,
                        residual: system.relative_residual(x, &mut self.q),
                    });
                }
                iterations += 1;
                let pq = system.apply_dot(&self.p, &mut self.q);
                if !(pq.is_finite() && pq > 0.0 && rho.is_finite() && rho > 0.0) {
                    return Err(SolveFailure::NotPositiveDefinite);
                }
                let alpha = rho / pq;
                rr = step_and_norm(x, &mut self.r, &self.p, &self.q, alpha);
                if rr <= target {
                    break;
                }
                self.preconditioner.apply(system, &self.r, &mut self.z);
                let rho_next = dot(&self.r, &self.z);
                let beta = rho_next / rho;
                rho = rho_next;
                let z = &self.z;
                update(&mut self.p, |first, chunk| {
                    for (k, p) in chunk.iter_mut().enumerate() {
                        *p = z[first + k] + beta * *p;
                    }
                });
            }
        }
        Ok(SolveReport {
            iterations,
            residual: system.relative_residual(x, &mut self.q),
            setup_seconds,
        })
    }

    fn verifies_residual(&self) -> bool {
        true
    }

    fn validate(&self) -> Result<(), BuildError> {
        self.params.validate()?;
        self.preconditioner.validate()
    }

    fn describe(&self) -> String {
        format!(
            "ConjugateGradient {:?} with {}",
            self.params,
            self.preconditioner.describe()
        )
    }
}
