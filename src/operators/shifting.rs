//! Particle shifting (Lind, Xu, Stansby & Rogers 2012), in MPS form: a step's particles
//! move down the gradient of their concentration C = n/n⁰, which evens out clustering
//! and voids without moving the fluid as a whole.
//!
//! δrᵢ = −D ∇Cᵢ,  D = A l₀ Uᵢ Δt,  ∇Cᵢ = (1/n⁰) Σⱼ w′(rᵢⱼ) (rᵢ − rⱼ)/rᵢⱼ,
//!
//! with Uᵢ = |uᵢ| or, Galilean invariant, |uᵢ − ūᵢ| ([`ShiftingSpeed`]),
//! w′ the kernel's slope (∇Cᵢ is the exact gradient of the particle's own number
//! density n(rᵢ)/n⁰ with respect to its position), |δrᵢ| capped at a fraction of l₀. At the
//! free surface the concentration falls for want of neighbours, not because of a void:
//! there only the shift along the surface is kept, δr ← δr − (δr·n̂)n̂ with n̂ the unit
//! vector of the neighbour-distribution vector Fᵢ
//! ([`asymmetry_vector`]).

use crate::operators::OperatorContext;
use crate::operators::free_surface::asymmetry_vector;
use crate::operators::kernel::Kernel;
use crate::space::Vector;

/// The speed Uᵢ that scales particle shifting's diffusion coefficient D = A l₀ Uᵢ Δt: how
/// far a particle's neighbourhood is rearranged in one step, against which the shift
/// restores the packing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum ShiftingSpeed {
    /// Uᵢ = |uᵢ|, the particle's own speed (Skillen, Lind, Stansby & Rogers 2013). Not
    /// Galilean invariant: water carried along as a whole, by a moving or accelerating
    /// tank, is shifted in proportion to the tank's speed, up to the cap every step.
    #[default]
    Absolute,
    /// Uᵢ = |uᵢ − ūᵢ|, the speed relative to ūᵢ = Σⱼ wᵢⱼ uⱼ / Σⱼ wᵢⱼ, the kernel-weighted
    /// mean velocity of its fluid neighbours: the velocity differences across the kernel,
    /// which are what disorders a packing. A uniform motion of the whole fluid does not
    /// change it, so the shift is the same in every frame that moves without rotating.
    /// A particle without fluid neighbours is not shifted.
    Relative,
}

/// ∇Cᵢ of particle `i`: the gradient of n(rᵢ)/n⁰ over its neighbours within rₑ (fluid,
/// wall and dummy), for the kernel `kernel` of radius `re` (m).
pub fn concentration_gradient<V: Vector, K: Kernel>(
    ctx: &OperatorContext<'_, V>,
    kernel: &K,
    re: f64,
    i: usize,
) -> V {
    let ri = ctx.positions[i];
    let mut g = V::ZERO;
    for nb in ctx.neighbors.of(i) {
        if nb.w == 0.0 {
            continue;
        }
        let d = ri - ctx.positions[nb.j as usize];
        let r = d.length();
        if r > 0.0 {
            g += d * (kernel.derivative(r, re) / r);
        }
    }
    g * (1.0 / ctx.lattice.n0)
}

/// What the shift of one particle needs besides the operator context.
pub struct ShiftInput<'a, V: Vector, K: Kernel> {
    /// Positions, neighbour lists and lattice constants.
    pub ctx: OperatorContext<'a, V>,
    /// The kernel and its radius rₑ (m).
    pub kernel: &'a K,
    /// rₑ (m).
    pub re: f64,
    /// Velocities of the fluid particles.
    pub velocities: &'a [V],
    /// Free-surface flags of the pressure particles.
    pub surface: &'a [bool],
    /// Particles `0..fluid` are fluid.
    pub fluid: usize,
    /// A, the diffusion coefficient.
    pub coefficient: f64,
    /// The speed Uᵢ that scales the shift.
    pub speed: ShiftingSpeed,
    /// The largest shift (m).
    pub max: f64,
    /// l₀ (m).
    pub l0: f64,
    /// Δt (s).
    pub dt: f64,
}

/// The speed Uᵢ of fluid particle `i` in the shift's D = A l₀ Uᵢ Δt: |uᵢ|, or |uᵢ − ūᵢ|
/// with ūᵢ the mean velocity of its fluid neighbours weighted by w(rᵢⱼ); the relative
/// speed of a particle without fluid neighbours is 0.
pub fn shifting_speed<V: Vector, K: Kernel>(s: &ShiftInput<'_, V, K>, i: usize) -> f64 {
    let u = s.velocities[i];
    match s.speed {
        ShiftingSpeed::Absolute => u.length(),
        ShiftingSpeed::Relative => {
            let (mut sum, mut weight) = (V::ZERO, 0.0);
            for nb in s.ctx.neighbors.of(i) {
                let j = nb.j as usize;
                if nb.w != 0.0 && j < s.fluid {
                    sum += s.velocities[j] * nb.w;
                    weight += nb.w;
                }
            }
            if weight > 0.0 {
                (u - sum * (1.0 / weight)).length()
            } else {
                0.0
            }
        }
    }
}

/// The shift δrᵢ of fluid particle `i` (see the module docs).
pub fn shift<V: Vector, K: Kernel>(s: &ShiftInput<'_, V, K>, i: usize) -> V {
    let speed = shifting_speed(s, i);
    if speed == 0.0 {
        return V::ZERO;
    }
    let diffusion = s.coefficient * s.l0 * speed * s.dt;
    let mut d = concentration_gradient(&s.ctx, s.kernel, s.re, i) * -diffusion;
    let near_surface = s.surface[i]
        || s.ctx
            .neighbors
            .of(i)
            .iter()
            .any(|nb| nb.w != 0.0 && (nb.j as usize) < s.fluid && s.surface[nb.j as usize]);
    if near_surface {
        let f = asymmetry_vector(&s.ctx, i);
        let len = f.length();
        if len > 0.0 {
            let n = f * (1.0 / len);
            d -= n * d.dot(n);
        }
    }
    let len = d.length();
    if len > s.max { d * (s.max / len) } else { d }
}
