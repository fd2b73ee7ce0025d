//! Named obstacles and the pressure force the fluid exerts on them.
//!
//! The force is F = Σ_faces P_face A_face over the obstacle's wetted lattice faces: each
//! wall particle carries, per axis, the area vector of the faces whose next lattice point
//! is outside every solid that keeps its place relative to the obstacle (for a standing
//! obstacle the standing solids, for a moving or floating one itself: a face it turns to
//! another solid at t = 0 may be wetted once it moves). The face lies l₀/2 out from its
//! wall particle along its outward normal n (half-way to that next lattice point). Its
//! pressure is read from the fluid on its side, extrapolated to the wall particle as
//! Adami, Hu & Adams (2012, eq. 27) do, with the acceleration a of the solid's point
//! there (its centre's, and for a turning solid the tangential and centripetal parts),
//! and from there hydrostatically over the half spacing to the face:
//!
//! P_face = Σⱼ wᵢⱼ (Pⱼ + ρ (g − a)·(rᵢ − rⱼ)) / Σⱼ wᵢⱼ + ρ (g − a)·n l₀/2,
//!
//! over the fluid neighbours j in front of the face ((rⱼ − rᵢ)·n > 0). Without the last
//! term every face that is not vertical was read l₀/2 inside itself: a floating box sat
//! about l₀/2 deeper than the fluid's pressure field holds it (docs/validation.md,
//! Buoyancy). The half spacing takes g − a as the extrapolation to the particle does, so
//! that a tank accelerating at a loads its floor as a tank at rest under g − a does
//! (`tests/bodies.rs`). On a face whose normal is at right angles to g − a (the column's
//! sides) the term is zero and the force is what it was. Reading the fluid rather than the wall
//! particle's own pressure keeps the load of the faces at a convex edge: a wall particle
//! there sees the flow separate along the side face, is often flagged free surface
//! (P = 0) and would drop the load of the front face it also carries.
//!
//! A named patch of the obstacle's surface (a face, or a box region of it) gets its own
//! force: the same sum over the faces whose wall particle lay inside the patch's region
//! when the scene was built (the patch moves with a moving obstacle).

use crate::dynamics::motion::RigidAcceleration;
use crate::operators::OperatorContext;
use crate::scene::ObstacleParticles;
use crate::space::{Vector, cross, to3};

/// A named solid whose net pressure force is measured every step.
#[derive(Clone, Debug)]
pub struct Obstacle<V: Vector> {
    pub(crate) name: String,
    pub(crate) particles: ObstacleParticles<V>,
    pub(crate) force: V,
    /// Torque of the force about `pivot` (N m), when it has one.
    pub(crate) torque: [f64; 3],
    /// The point the torque is taken about (a floating body's centre of mass).
    pub(crate) pivot: Option<V>,
    /// The acceleration of the solid's points (m/s²), which the face pressure's
    /// extrapolation subtracts from g at each face (Adami et al. 2012, eq. 27 for a
    /// moving wall).
    pub(crate) acceleration: RigidAcceleration<V>,
    /// Named surface patches and their forces.
    pub(crate) patches: Vec<Patch<V>>,
    /// The impulse the floating bodies' contacts gave the obstacle in the last step
    /// (N s), and that step's Δt.
    pub(crate) contact: (V, f64),
}

/// A named part of an obstacle's surface: the wetted faces of the wall particles that lay
/// inside a region at build.
#[derive(Clone, Debug)]
pub(crate) struct Patch<V: Vector> {
    pub(crate) name: String,
    /// `in_patch[k]` for the obstacle's k-th face particle.
    pub(crate) faces: Vec<bool>,
    pub(crate) force: V,
}

impl<V: Vector> Obstacle<V> {
    /// The obstacle's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Net pressure force on the obstacle after the last step (N) (per metre of depth in
    /// 2D), F = Σ P_face A_face over its wetted faces (see the module docs).
    pub fn force(&self) -> V {
        self.force
    }

    /// The impulse that contacts with floating bodies gave the obstacle in the last step
    /// (N s; per metre of depth in 2D): the sum, over the contacts, of the normal and
    /// friction impulses of `dynamics::contact` that stopped the solids' approach, with
    /// the sign of the push on this obstacle. Zero in a scene without floating bodies and
    /// in a step without contact. A rigid contact is inelastic and instantaneous, so this
    /// impulse is the momentum a body gave up at impact; spread over a real impact's
    /// duration it gives the impact force (the step's Δt is the shortest the model
    /// resolves: see [`Obstacle::contact_force`]).
    pub fn contact_impulse(&self) -> V {
        self.contact.0
    }

    /// The contact impulse over the last step's Δt (N; per metre of depth in 2D): the
    /// mean force of [`Obstacle::contact_impulse`] over the step. It is not part of
    /// [`Obstacle::force`], which is the fluid's pressure alone. A rigid impact delivers
    /// its impulse within one step, so its peak grows as Δt shrinks: report the impulse
    /// beside it.
    pub fn contact_force(&self) -> V {
        let (impulse, dt) = self.contact;
        if dt > 0.0 {
            impulse * (1.0 / dt)
        } else {
            V::ZERO
        }
    }

    /// Torque of the pressure force after the last step (N m; in 2D only the third
    /// component, about the plane's normal, is non-zero), about a floating body's centre
    /// of mass; zero for an obstacle that does not float.
    pub fn torque(&self) -> [f64; 3] {
        self.torque
    }

    /// The pressure force on the named surface patch after the last step (N), like
    /// [`Obstacle::force`] over the patch's faces only; `None` for an unknown name (see
    /// [`SimulationBuilder::patch`](crate::SimulationBuilder::patch)).
    pub fn patch_force(&self, name: &str) -> Option<V> {
        self.patches
            .iter()
            .find(|p| p.name == name)
            .map(|p| p.force)
    }

    /// The names of the obstacle's surface patches, in the order they were added.
    pub fn patch_names(&self) -> impl Iterator<Item = &str> {
        self.patches.iter().map(|p| p.name.as_str())
    }

    /// Number of wall particles carrying a wetted face.
    pub fn face_particles(&self) -> usize {
        self.particles.faces.len()
    }

    /// Recomputes [`Obstacle::force`] from the fluid pressure `pressure`, the fluid density
    /// `density` and the body force `gravity`, with the faces `l0`/2 out from the wall
    /// particles; the fluid is particles `0..fluid`.
    pub(crate) fn measure(
        &mut self,
        ctx: &OperatorContext<'_, V>,
        pressure: &[f64],
        fluid: usize,
        density: f64,
        gravity: V,
        l0: f64,
    ) {
        let mut force = V::ZERO;
        let mut torque = [0.0; 3];
        for p in &mut self.patches {
            p.force = V::ZERO;
        }
        for (k, &(i, area)) in self.particles.faces.iter().enumerate() {
            let i = i as usize;
            let body_force = gravity - self.acceleration.at(ctx.positions[i]);
            let mut f = V::ZERO;
            for a in 0..V::DIM {
                let component = area.get(a);
                if component != 0.0 {
                    let normal = V::unit(a) * -component.signum();
                    // At the wall particle, then over the half spacing to the face.
                    let to_face = normal * (0.5 * l0);
                    let p = wall_pressure(ctx, pressure, fluid, density, body_force, i, normal)
                        .map_or(0.0, |p| (p + density * body_force.dot(to_face)).max(0.0));
                    f += V::unit(a) * (component * p);
                }
            }
            force += f;
            for p in &mut self.patches {
                if p.faces[k] {
                    p.force += f;
                }
            }
            if let Some(c) = self.pivot {
                let t = cross(to3(ctx.positions[i] - c), to3(f));
                for (sum, t) in torque.iter_mut().zip(t) {
                    *sum += t;
                }
            }
        }
        self.force = force;
        self.torque = torque;
    }
}

/// The pressure at wall particle `i` read from the fluid neighbours in front of its face
/// with outward normal `normal` and extrapolated to the particle under the body force
/// `gravity` (Adami et al. 2012, eq. 27), clamped at zero; zero when there are none (a dry
/// face). [`Obstacle::force`] carries it on over the half spacing to the face itself.
pub fn face_pressure<V: Vector>(
    ctx: &OperatorContext<'_, V>,
    pressure: &[f64],
    fluid: usize,
    density: f64,
    gravity: V,
    i: usize,
    normal: V,
) -> f64 {
    wall_pressure(ctx, pressure, fluid, density, gravity, i, normal).map_or(0.0, |p| p.max(0.0))
}

/// [`face_pressure`] before its clamp, `None` for a dry face.
fn wall_pressure<V: Vector>(
    ctx: &OperatorContext<'_, V>,
    pressure: &[f64],
    fluid: usize,
    density: f64,
    gravity: V,
    i: usize,
    normal: V,
) -> Option<f64> {
    let ri = ctx.positions[i];
    let (mut sum, mut weight) = (0.0, 0.0);
    for nb in ctx.neighbors.of(i) {
        let j = nb.j as usize;
        if j >= fluid || nb.w == 0.0 {
            continue;
        }
        let d = ctx.positions[j] - ri;
        if d.dot(normal) > 0.0 {
            sum += nb.w * (pressure[j] + density * gravity.dot(-d));
            weight += nb.w;
        }
    }
    (weight > 0.0).then(|| sum / weight)
}
