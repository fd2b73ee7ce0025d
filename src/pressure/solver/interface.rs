//! The two traits of the pressure solve, and what a solve reports.

use crate::error::BuildError;
use crate::pressure::incompressibility::PressureSystem;

/// What a successful solve reports.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveReport {
    /// Iterations taken (0 for a direct solver).
    pub iterations: usize,
    /// Final relative residual ‖b − A P‖ / ‖b‖, recomputed from P.
    pub residual: f64,
    /// Seconds spent setting up the preconditioner or the factorisation (part of the
    /// solve's time).
    pub setup_seconds: f64,
}

/// Why a solve failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SolveFailure {
    /// The iteration cap was reached.
    #[error("no convergence after {iterations} iterations (relative residual {residual:e})")]
    NoConvergence {
        /// Iterations taken.
        iterations: usize,
        /// Final relative residual ‖b − A P‖ / ‖b‖.
        residual: f64,
    },
    /// The matrix or the preconditioner was found not positive definite.
    #[error("the matrix or the preconditioner is not positive definite")]
    NotPositiveDefinite,
    /// A factorisation failed.
    #[error("factorisation failed: {0}")]
    Factorization(String),
    /// The solver reported convergence, but its solution's relative residual, which the
    /// step recomputed, is more than ten times what it reported and above 10⁻⁶ (see
    /// [`LinearSolver::verifies_residual`]).
    #[error(
        "the solver reported a relative residual of {reported:e}, but its solution's is {actual:e}"
    )]
    MisreportedResidual {
        /// The relative residual the solver reported.
        reported: f64,
        /// ‖b − A P‖ / ‖b‖ of its solution.
        actual: f64,
    },
}

/// A linear solver of the pressure equation A P = b: the one required method takes the
/// assembled system and the previous pressure as the initial guess, and leaves the
/// solution in `x`. The solver owns its working memory and reuses it from step to step.
///
/// A solver that a downstream crate provides (a GPU or a distributed one) is given to
/// [`SimulationBuilder::solver`](crate::SimulationBuilder::solver).
///
/// ```
/// use mps::pressure::incompressibility::PressureSystem;
/// use mps::pressure::solver::{Cholesky, LinearSolver, SolveFailure, SolveReport};
///
/// /// Counts the solves and hands them to faer's sparse Cholesky.
/// #[derive(Default)]
/// struct Counting {
///     inner: Cholesky,
///     solves: usize,
/// }
///
/// impl LinearSolver for Counting {
///     fn solve(&mut self, a: &PressureSystem, x: &mut [f64]) -> Result<SolveReport, SolveFailure> {
///         self.solves += 1;
///         self.inner.solve(a, x)
///     }
/// }
/// let solver = Counting::default();
/// assert_eq!(solver.solves, 0);
/// assert!(solver.validate().is_ok());
/// ```
pub trait LinearSolver: Send {
    /// Solves A x = b, with `x` the initial guess on entry (the previous pressure) and
    /// the solution on exit.
    fn solve(
        &mut self,
        system: &PressureSystem,
        x: &mut [f64],
    ) -> Result<SolveReport, SolveFailure>;

    /// Checks the solver's settings; called by `build()`. The error names the field.
    ///
    /// # Errors
    ///
    /// [`BuildError::InvalidParameter`] naming the setting that is out of range.
    fn validate(&self) -> Result<(), BuildError> {
        Ok(())
    }

    /// The solver and its settings, in words, for a checkpoint's fingerprint: resuming
    /// with a solver that describes itself otherwise needs the caller's consent. The
    /// default is the type's name; override it to add settings that change the result.
    fn describe(&self) -> String {
        std::any::type_name::<Self>().to_string()
    }

    /// Whether the reported [`SolveReport::residual`] is recomputed from the solution, as
    /// the built-in solvers' is. Where it is not (the default), each step recomputes
    /// ‖b − A P‖ / ‖b‖ itself (one product with A), reports that, and refuses a solution
    /// whose residual is more than ten times the reported one and above 10⁻⁶
    /// ([`SolveFailure::MisreportedResidual`]): a solver that returns a wrong solution
    /// as converged would otherwise give wrong pressures unreported. Override it to
    /// return true only where the report is computed so.
    fn verifies_residual(&self) -> bool {
        false
    }
}

/// A preconditioner M ≈ A of the conjugate gradient: set up once per matrix (every step),
/// then applied as z = M⁻¹ r once per iteration. M⁻¹ must be symmetric positive definite,
/// and a linear map (the same for every r), for the conjugate gradient to stay valid.
///
/// ```
/// use mps::pressure::incompressibility::PressureSystem;
/// use mps::pressure::solver::{Preconditioner, SolveFailure};
///
/// /// M = 2 I: half of the residual.
/// struct Half;
///
/// impl Preconditioner for Half {
///     fn setup(&mut self, _: &PressureSystem) -> Result<(), SolveFailure> {
///         Ok(())
///     }
///     fn apply(&mut self, _: &PressureSystem, r: &[f64], z: &mut [f64]) {
///         z.iter_mut().zip(r).for_each(|(z, r)| *z = 0.5 * r);
///     }
/// }
/// let mut z = [0.0; 2];
/// Half.apply(&PressureSystem::default(), &[2.0, 4.0], &mut z);
/// assert_eq!(z, [1.0, 2.0]);
/// ```
pub trait Preconditioner: Send {
    /// Prepares M for the matrix of `system`.
    fn setup(&mut self, system: &PressureSystem) -> Result<(), SolveFailure>;

    /// z = M⁻¹ r for the `system` set up last (`r` and `z` have one entry per row).
    fn apply(&mut self, system: &PressureSystem, r: &[f64], z: &mut [f64]);

    /// Checks the preconditioner's settings; called by `build()` through the solver.
    ///
    /// # Errors
    ///
    /// [`BuildError::InvalidParameter`] naming the setting that is out of range.
    fn validate(&self) -> Result<(), BuildError> {
        Ok(())
    }

    /// The preconditioner and its settings, in words (see [`LinearSolver::describe`]).
    fn describe(&self) -> String {
        std::any::type_name::<Self>().to_string()
    }
}

impl<P: Preconditioner + ?Sized> Preconditioner for Box<P> {
    fn setup(&mut self, system: &PressureSystem) -> Result<(), SolveFailure> {
        (**self).setup(system)
    }
    fn apply(&mut self, system: &PressureSystem, r: &[f64], z: &mut [f64]) {
        (**self).apply(system, r, z)
    }
    fn validate(&self) -> Result<(), BuildError> {
        (**self).validate()
    }
    fn describe(&self) -> String {
        (**self).describe()
    }
}

impl<S: LinearSolver + ?Sized> LinearSolver for Box<S> {
    fn solve(
        &mut self,
        system: &PressureSystem,
        x: &mut [f64],
    ) -> Result<SolveReport, SolveFailure> {
        (**self).solve(system, x)
    }
    fn validate(&self) -> Result<(), BuildError> {
        (**self).validate()
    }
    fn describe(&self) -> String {
        (**self).describe()
    }
    fn verifies_residual(&self) -> bool {
        (**self).verifies_residual()
    }
}
