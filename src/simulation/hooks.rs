//! Extension points of the step, in the style of rapier's physics hooks: a user's body
//! force per particle, and a callback after each stage. `()` implements [`StepHooks`] with
//! every hook off, and a hook that is off costs nothing per particle.

use crate::space::Vector;

/// The stages of [`Simulation::step`](crate::Simulation::step) after which
/// [`StepHooks::after_stage`] is called, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Stage {
    /// 1. The explicit stage: u* and r* (paper eq. 8), after the collision correction
    ///    when it acts on the predicted state (stage 1½, `CollisionStage::Predicted`).
    Explicit,
    /// 2–3. The number density n* and the free-surface flags at r* (paper eq. 4, §2.3).
    NumberDensity,
    /// 4. The pressure Pⁿ⁺¹ of the pressure Poisson equation (paper eq. 11).
    Pressure,
    /// 5–7. The correction (paper eq. 12), the collision correction and the guard: uⁿ⁺¹
    /// and rⁿ⁺¹.
    Correction,
    /// 8–11. The step has committed: time and step count advanced, measurements taken,
    /// the fluid re-sorted when due.
    Committed,
}

/// What a hook sees after a stage: the particle state as the stage left it.
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub struct StageView<'a, V: Vector> {
    /// The stage just finished.
    pub stage: Stage,
    /// The step number (1 for the first).
    pub step: u64,
    /// Simulated time at the start of the step (s); at [`Stage::Committed`], at its end.
    pub time: f64,
    /// The step size Δt (s).
    pub dt: f64,
    /// Every particle's position (fluid first, then wall, then dummy).
    pub positions: &'a [V],
    /// Every particle's velocity.
    pub velocities: &'a [V],
    /// Every particle's pressure (Pa); Pⁿ until [`Stage::Pressure`].
    pub pressures: &'a [f64],
    /// The number of fluid particles (indices `0..fluid`).
    pub fluid: usize,
    /// Each fluid particle's index at build ([`Simulation::fluid_ids`](crate::Simulation::fluid_ids)).
    pub fluid_ids: &'a [u32],
}

/// User hooks into the step. Every method has a default that does nothing; implement
/// the ones you need. A failed step is retried or restored (see
/// [`Simulation::step`](crate::Simulation::step)), so hooks may see the stages of a step
/// that is then undone: keep measurements for [`Stage::Committed`].
///
/// ```
/// use mps::glam::DVec2;
/// use mps::simulation::hooks::{Stage, StageView, StepHooks};
///
/// /// A horizontal body force that ramps up (a tilting tank, seen from the tank), and a
/// /// count of committed steps.
/// struct Tilt {
///     steps: usize,
/// }
///
/// impl StepHooks<DVec2> for Tilt {
///     fn has_body_force(&self) -> bool {
///         true
///     }
///     fn body_force(&self, t: f64, _i: usize, _r: DVec2) -> DVec2 {
///         DVec2::new(-0.5 * t.min(1.0), 0.0)
///     }
///     fn after_stage(&mut self, view: &StageView<'_, DVec2>) {
///         if view.stage == Stage::Committed {
///             self.steps += 1;
///         }
///     }
/// }
/// let tilt = Tilt { steps: 0 };
/// assert_eq!(tilt.body_force(2.0, 0, DVec2::ZERO), DVec2::new(-0.5, 0.0));
/// ```
pub trait StepHooks<V: Vector>: Send + Sync {
    /// Whether [`StepHooks::body_force`] is to be called. `false` (the default) skips it:
    /// no call per particle.
    fn has_body_force(&self) -> bool {
        false
    }

    /// An extra body force per unit mass (m/s²) on fluid particle `i` at rⁿᵢ = `r`, added
    /// to g in the explicit stage; `t` is the time at the start of the step. Called in
    /// parallel, for every fluid particle, when [`StepHooks::has_body_force`] is `true`.
    /// `i` is the particle's current index, which changes when the fluid is re-sorted
    /// ([`Parameters::sort_fluid_every`](crate::Parameters::sort_fluid_every)) or loses
    /// particles ([`Outflow::Remove`](crate::Outflow::Remove)): a force that belongs to
    /// particular particles looks them up by [`StageView::fluid_ids`] (kept from the last
    /// [`Stage::Committed`]).
    fn body_force(&self, t: f64, i: usize, r: V) -> V {
        let _ = (t, i, r);
        V::ZERO
    }

    /// Called after each [`Stage`] of every step, retried attempts included.
    fn after_stage(&mut self, view: &StageView<'_, V>) {
        let _ = view;
    }
}

impl<V: Vector> StepHooks<V> for () {}
