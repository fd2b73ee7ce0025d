//! The no-penetration condition at solid walls (SPEC §5).
//!
//! Wall particles repel the fluid through the pressure gradient, and the collision
//! correction stops pairs that approach too fast; both act through wall particles that
//! carry a pressure. Where the wall particles near a splash are on the free surface
//! (P = 0) a fast particle can slip between them and leave through the dummy layers
//! (seen in the tsunami column at l₀ = 0.015–0.02 m after 1–2 s). The guard closes that
//! gap with the geometry itself: a fluid particle found inside a solid (signed distance
//! < 0) is moved back onto the solid's wetted surface (10⁻³ l₀ on the fluid side) along
//! the surface normal, and the
//! part of its velocity that points into the solid is removed (a perfectly inelastic
//! wall impact). A particle that never enters a solid is untouched, so the guard changes
//! nothing in a run that needs no guarding; it costs one signed-distance evaluation per
//! fluid particle and solid each step.
//!
//! A particle that moves more than l₀ in one step could cross a whole wall between two
//! checks, and end the step beyond the wall's dummy layers. For such a particle
//! the path from rⁿ to rⁿ⁺¹ is sampled every l₀/2 — thinner than any wall of at least
//! one particle layer — and the first sample inside a solid is where it is stopped and
//! put back, as above. Particles slower than l₀ per step (all of them in an ordinary
//! run) skip the test.

use crate::geometry::Shape;
use crate::space::Vector;
use rayon::prelude::*;

/// The solids of a scene, for the no-penetration guard.
pub(crate) struct Solids<V: Vector> {
    pub shapes: Vec<Box<dyn Shape<V>>>,
}

impl<V: Vector> Solids<V> {
    /// The signed distance from `p` to the nearest wetted surface (positive on the fluid
    /// side); infinite when the scene has no solid.
    pub fn wet_distance(&self, p: V) -> f64 {
        self.shapes
            .iter()
            .map(|s| s.wet_distance(p))
            .fold(f64::INFINITY, f64::min)
    }

    /// The first point every l₀/2 along the path from `from` to `to` that lies inside a
    /// solid, if the path is longer than l₀ and has one.
    fn first_hit(&self, from: V, to: V, l0: f64) -> Option<V> {
        let d = to - from;
        let length = d.length();
        if length.is_nan() || length <= l0 {
            return None;
        }
        let samples = (length / (0.5 * l0)).ceil() as usize;
        (1..=samples)
            .map(|k| from + d * (k as f64 / samples as f64))
            .find(|&p| self.shapes.iter().any(|s| s.signed_distance(p) < 0.0))
    }

    /// Puts every fluid particle that is inside a solid, or whose path from `previous`
    /// (rⁿ) crossed one, back on the wetted surface and removes its velocity into the
    /// solid; returns how many were moved.
    pub fn guard(
        &self,
        positions: &mut [V],
        velocities: &mut [V],
        previous: &[V],
        l0: f64,
    ) -> usize {
        if self.shapes.is_empty() {
            return 0;
        }
        let h = 1e-3 * l0;
        // Put back just inside the fluid side, clear of round-off on the surface.
        let margin = 1e-3 * l0;
        positions
            .par_iter_mut()
            .zip(velocities.par_iter_mut())
            .zip(previous.par_iter())
            .map(|((r, u), &start)| {
                let mut moved = 0;
                if let Some(hit) = self.first_hit(start, *r, l0) {
                    *r = hit;
                }
                for s in &self.shapes {
                    if s.signed_distance(*r) >= 0.0 {
                        continue;
                    }
                    let wet = s.wet_distance(*r);
                    let normal = V::from_fn(|a| {
                        let e = V::unit(a) * h;
                        s.wet_distance(*r + e) - s.wet_distance(*r - e)
                    });
                    let len = normal.length();
                    if wet >= 0.0 || len.is_nan() || len == 0.0 {
                        continue;
                    }
                    let n = normal * (1.0 / len);
                    *r -= n * (wet - margin);
                    let un = u.dot(n);
                    if un < 0.0 {
                        *u -= n * un;
                    }
                    moved = 1;
                }
                moved
            })
            .sum()
    }
}
