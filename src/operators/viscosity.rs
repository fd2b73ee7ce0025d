//! The viscous term ν⟨∇²u⟩ᵢ (stage 1 of the step, paper eq. 8) with a no-slip wall.
//!
//! Fluid neighbours enter the Laplacian model (paper eq. 6) as they are. Boundary (wall
//! and dummy) particles are fixed, but giving them u = 0 would put the no-slip point at
//! the wall-particle layer, l₀/2 behind the wetted surface (in a development run
//! the plane Poiseuille profile then ran 12% fast, as for a channel l₀ wider). Instead a boundary
//! particle j seen by fluid particle i carries the mirrored velocity of Morris, Fox & Zhu
//! (1997, eq. 29), uⱼ = −(dⱼ/dᵢ) uᵢ, the linear extrapolation of uᵢ through zero at the
//! wetted surface, with dⱼ the boundary particle's depth below the surface and dᵢ the
//! fluid particle's distance above it (at least l₀/2, so that a particle pressed against
//! the wall cannot make the explicit step stiff). A moving wall (see
//! [`dynamics`](crate::dynamics)) mirrors the velocity relative to its own,
//! uⱼ = u_w − (dⱼ/dᵢ)(uᵢ − u_w), with u_w the velocity its particle carries.

use crate::operators::OperatorContext;
use crate::operators::laplacian::laplacian_factor;
use crate::space::Vector;

/// What the viscous term reads besides the operator context.
pub struct ViscousInput<'a, V: Vector> {
    /// The particle operators' context (Laplacian weights).
    pub ctx: OperatorContext<'a, V>,
    /// Velocities of all particles.
    pub velocities: &'a [V],
    /// Number of fluid particles (the boundary particles follow them).
    pub fluid: usize,
    /// Depth dⱼ of each boundary particle below the wetted surface (m), indexed from the
    /// first boundary particle.
    pub boundary_depth: &'a [f64],
    /// Kinematic viscosity ν (m²/s).
    pub viscosity: f64,
    /// Particle spacing l₀ (m), for the floor on dᵢ.
    pub l0: f64,
}

/// ν⟨∇²u⟩ᵢ for fluid particle `i`, whose distance to the nearest wetted surface is given
/// by `distance` (called only when `i` has a boundary neighbour).
pub fn viscous_acceleration<V: Vector>(
    input: &ViscousInput<'_, V>,
    i: usize,
    distance: impl FnOnce() -> f64,
) -> V {
    let u = input.velocities;
    let ui = u[i];
    let mut fluid_sum = V::ZERO;
    let (mut boundary_weight, mut mirror_weight) = (0.0, 0.0);
    // Σ w uⱼ and Σ w dⱼ uⱼ over boundary neighbours: zero for walls at rest.
    let (mut wall_velocity, mut mirror_velocity) = (V::ZERO, V::ZERO);
    for nb in input.ctx.neighbors.laplacian_of(i) {
        let j = nb.j as usize;
        if nb.w == 0.0 {
            continue;
        }
        if j < input.fluid {
            fluid_sum += (u[j] - ui) * nb.w;
        } else {
            // (uⱼ − uᵢ) with the mirrored uⱼ = u_w − (dⱼ/dᵢ)(uᵢ − u_w), u_w the wall's own
            // velocity: −(1 + dⱼ/dᵢ)(uᵢ − u_w), gathered as weights.
            let d = input.boundary_depth[j - input.fluid];
            boundary_weight += nb.w;
            mirror_weight += nb.w * d;
            if u[j] != V::ZERO {
                wall_velocity += u[j] * nb.w;
                mirror_velocity += u[j] * (nb.w * d);
            }
        }
    }
    let mut s = fluid_sum;
    if boundary_weight != 0.0 {
        let di = distance().max(0.5 * input.l0);
        s -= ui * (boundary_weight + mirror_weight / di);
        if wall_velocity != V::ZERO {
            s += wall_velocity + mirror_velocity * (1.0 / di);
        }
    }
    s * (laplacian_factor(&input.ctx) * input.viscosity)
}
