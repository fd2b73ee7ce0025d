//! The source term of the pressure Poisson equation (stage 4 of the step, paper eq. 11), with the choices
//! the MPS literature offers to buy a smoother, more accurate pressure.
//!
//! Every source is the right-hand side sᵢ of ⟨∇²P⟩ᵢ − (α ρ/Δt²) Pᵢ = sᵢ:
//!
//! * [`PressureSource::NumberDensity`] (Koshizuka & Oka 1996, the seed paper's eq. 11):
//!   sᵢ = −γ (ρ/Δt²) (n*ᵢ − n⁰)/n⁰. Simple and robust; the pressure is noisy because the
//!   number density of a moving, disordered particle set jitters from step to step, and it
//!   grows as 1/Δt² for the same density error.
//! * [`PressureSource::HigherOrder`] (HS; Khayyer & Gotoh 2009, eq. 15):
//!   sᵢ = −(ρ/(n⁰ Δt)) Dnᵢ/Dt, with the exact derivative of the kernel sum
//!   Dnᵢ/Dt = Σⱼ w′(rᵢⱼ)(rᵢⱼ·uᵢⱼ)/rᵢⱼ at r*, u*. It enforces that the number density
//!   stops changing, scales as 1/Δt and gives a much smoother pressure, but a density
//!   error, once made, is never corrected (the fluid slowly compresses or expands).
//! * [`PressureSource::ErrorCompensating`] (HS + ECS; Khayyer & Gotoh 2011):
//!   sᵢ = HSᵢ (1 + |εᵢ|) − (ρ/Δt²) |Δt Dnᵢ/Dt / n⁰| εᵢ with εᵢ = (n*ᵢ − n⁰)/n⁰. The two
//!   error-compensating parts switch on only where the particles err: the first scales the
//!   HS up by the density error, the second is a density-deviation term whose relaxation
//!   is the number density's own relative change over the step, instead of a fixed γ. No
//!   parameter to tune; where the fluid is at n⁰ and steady it is the HS. Khayyer & Gotoh
//!   write εᵢ and Dnᵢ/Dt at step k; here both are at r*, u*, the instant the HS reads.
//! * [`PressureSource::Mixed`] (Tanaka & Masunaga 2010, eq. 17):
//!   sᵢ = (ρ/Δt)⟨∇·u*⟩ᵢ − γ (ρ/Δt²)(n*ᵢ − n⁰)/n⁰ with a small γ (0.01–0.05): the velocity
//!   divergence keeps the pressure smooth, the small density term pulls the number
//!   density back to n⁰.

use crate::operators::OperatorContext;
use crate::operators::divergence::{number_density_rate, velocity_divergence};
use crate::operators::kernel::Kernel;
use crate::space::Vector;

/// The source term sᵢ of the pressure equation.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum PressureSource {
    /// The standard number-density deviation, −γ (ρ/Δt²)(n*ᵢ − n⁰)/n⁰.
    NumberDensity {
        /// Relaxation factor γ (0 < γ ≤ 1; 0.2 is the common choice in 3D).
        relaxation: f64,
    },
    /// The higher-order source HS of Khayyer & Gotoh (2009), −(ρ/(n⁰Δt)) Dnᵢ/Dt.
    HigherOrder,
    /// The higher-order source with the error-compensating source of Khayyer & Gotoh
    /// (2011): HSᵢ (1 + |εᵢ|) − (ρ/Δt²) |Δt Dnᵢ/Dt / n⁰| εᵢ, εᵢ = (n*ᵢ − n⁰)/n⁰.
    ErrorCompensating,
    /// The mixed source of Tanaka & Masunaga (2010),
    /// (ρ/Δt)⟨∇·u*⟩ᵢ − γ (ρ/Δt²)(n*ᵢ − n⁰)/n⁰.
    Mixed {
        /// Weight γ of the density deviation (0 < γ ≤ 1; 0.01–0.05 usual).
        relaxation: f64,
    },
}

impl Default for PressureSource {
    fn default() -> Self {
        Self::NumberDensity { relaxation: 0.2 }
    }
}

/// What a source reads besides the operator context.
pub struct SourceInput<'a, V: Vector, K: Kernel> {
    /// The particle operators' context at r*.
    pub ctx: OperatorContext<'a, V>,
    /// The kernel and the number-density radius rₑ (m), for w′.
    pub kernel: &'a K,
    /// Number-density support radius rₑ (m).
    pub re: f64,
    /// Velocities u* after the explicit stage (a solid particle carries its solid's, zero
    /// for a standing one).
    pub velocities: &'a [V],
    /// Number density n* at r*.
    pub n_star: &'a [f64],
    /// Fluid density ρ (kg/m³).
    pub density: f64,
    /// Time step Δt (s).
    pub dt: f64,
}

impl PressureSource {
    /// The relaxation factor γ of the density term, if the source has one.
    pub fn relaxation(&self) -> Option<f64> {
        match *self {
            Self::NumberDensity { relaxation } | Self::Mixed { relaxation } => Some(relaxation),
            Self::HigherOrder | Self::ErrorCompensating => None,
        }
    }

    /// sᵢ for particle `i` (Pa/m²).
    #[inline]
    pub fn evaluate<V: Vector, K: Kernel>(&self, input: &SourceInput<'_, V, K>, i: usize) -> f64 {
        let (rho, dt) = (input.density, input.dt);
        let n0 = input.ctx.lattice.n0;
        let deviation = (input.n_star[i] - n0) / n0;
        match *self {
            Self::NumberDensity { relaxation } => -relaxation * rho / (dt * dt) * deviation,
            Self::HigherOrder => {
                let rate =
                    number_density_rate(&input.ctx, input.kernel, input.re, input.velocities, i);
                -rho / (n0 * dt) * rate
            }
            Self::ErrorCompensating => {
                let rate =
                    number_density_rate(&input.ctx, input.kernel, input.re, input.velocities, i);
                let hs = -rho / (n0 * dt) * rate;
                let adaptive = (dt * rate / n0).abs();
                hs * (1.0 + deviation.abs()) - adaptive * rho / (dt * dt) * deviation
            }
            Self::Mixed { relaxation } => {
                let div = velocity_divergence(&input.ctx, input.velocities, i);
                rho / dt * div - relaxation * rho / (dt * dt) * deviation
            }
        }
    }
}
