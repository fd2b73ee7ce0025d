//! The no-penetration condition at solid walls.
//!
//! Wall particles repel the fluid through the pressure gradient, and the collision
//! correction stops pairs that approach too fast; both act through wall particles that
//! carry a pressure. Where the wall particles near a splash are on the free surface
//! (P = 0) a fast particle can slip between them and leave through the dummy layers
//! (seen in the tsunami column at l₀ = 0.015–0.02 m after 1–2 s). The guard closes that
//! gap with the geometry itself: a fluid particle found inside a solid (signed distance
//! < 0) is moved back onto the solid's wetted surface (10⁻³ l₀ on the fluid side) along
//! the surface normal — or, for a particle that came from beyond the wetted surface (water
//! spilt over a tank's wall, landing on its rim), out through the nearest face of the
//! solid — and the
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

use crate::dynamics::Kinematics;
use crate::scene::geometry::{Aabb, Shape};
use crate::space::Vector;
use rayon::prelude::*;

/// The solids of a scene, for the no-penetration guard.
pub(crate) struct Solids<V: Vector> {
    pub shapes: Vec<Box<dyn Shape<V>>>,
    /// Where each moving solid is now (`None` for a fixed one): its shape is evaluated at
    /// the point of the body as built that is now at p.
    pub poses: Vec<Option<Kinematics<V>>>,
    /// The scene's domain, when known: a path longer than its diagonal (a particle thrown
    /// out at an absurd speed) is sampled only where it crosses the domain.
    pub domain: Option<Aabb<V>>,
}

impl<V: Vector> Solids<V> {
    /// Fixed solids.
    pub fn fixed(shapes: Vec<Box<dyn Shape<V>>>) -> Self {
        let poses = vec![None; shapes.len()];
        Self {
            shapes,
            poses,
            domain: None,
        }
    }

    /// The point of solid `k` as built that is now at `p`.
    #[inline]
    fn local(&self, k: usize, p: V) -> V {
        match &self.poses[k] {
            None => p,
            Some(kin) => kin.locate(p),
        }
    }

    /// How many solids.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// The outward unit normal of solid `k` at `p` (central differences of its wet
    /// distance, step `h`); zero where it has none.
    pub fn normal(&self, k: usize, p: V, h: f64) -> V {
        let g = V::from_fn(|a| {
            let e = V::unit(a) * h;
            self.wet_distance_to(k, p + e) - self.wet_distance_to(k, p - e)
        });
        let len = g.length();
        if len > 0.0 && len.is_finite() {
            g * (1.0 / len)
        } else {
            V::ZERO
        }
    }

    /// Signed distance from `p` to solid `k`, where it is now.
    pub fn signed_distance_to(&self, k: usize, p: V) -> f64 {
        self.shapes[k].signed_distance(self.local(k, p))
    }

    /// Wet distance from `p` to solid `k`, where it is now.
    fn wet_distance_to(&self, k: usize, p: V) -> f64 {
        self.shapes[k].wet_distance(self.local(k, p))
    }

    /// The signed distance from `p` to the nearest wetted surface (positive on the fluid
    /// side); infinite when the scene has no solid.
    pub fn wet_distance(&self, p: V) -> f64 {
        (0..self.shapes.len())
            .map(|k| self.wet_distance_to(k, p))
            .fold(f64::INFINITY, f64::min)
    }

    /// The first point every l₀/2 along the path from `from` to `to` that lies inside a
    /// solid, if the path is longer than l₀ and has one. A path longer than the domain's
    /// diagonal is first cut to the part inside the domain (beyond it the particle has
    /// left anyway), so that a particle thrown out at an absurd speed costs at most a
    /// domain's length of samples.
    fn first_hit(&self, from: V, to: V, l0: f64) -> Option<V> {
        let (mut from, mut d) = (from, to - from);
        let mut length = d.length();
        if length.is_nan() || length <= l0 {
            return None;
        }
        if let Some(domain) = &self.domain
            && length > (domain.max - domain.min).length()
        {
            let (lo, hi) = clip(domain, from, d)?;
            (from, d) = (from + d * lo, d * (hi - lo));
            length = d.length();
        }
        let samples = (length / (0.5 * l0)).ceil().max(1.0) as usize;
        (1..=samples)
            .map(|k| from + d * (k as f64 / samples as f64))
            .find(|&p| (0..self.shapes.len()).any(|k| self.signed_distance_to(k, p) < 0.0))
    }

    /// Puts every fluid particle that is inside a solid, or whose path from `previous`
    /// (rⁿ) crossed one, back on the wetted surface and removes its velocity into the
    /// solid (relative to the solid's own velocity where it moves); returns how many were
    /// moved.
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
                for k in 0..self.shapes.len() {
                    let inside = self.signed_distance_to(k, *r);
                    if inside >= 0.0 {
                        continue;
                    }
                    let wet = self.wet_distance_to(k, *r);
                    // Back the way it came: a particle that was on the wetted side
                    // goes back onto the wetted surface; one that came from beyond it
                    // (water spilt over a tank's wall that sinks into its rim, or hits
                    // the wall's outside, neither of which carries wall particles)
                    // goes out through the nearer of the solid's own faces, not through
                    // the wall into the tank.
                    let rim = inside > wet && self.wet_distance_to(k, start) < 0.0;
                    let depth = if rim { inside } else { wet };
                    let distance = |q: V| {
                        if rim {
                            self.signed_distance_to(k, q)
                        } else {
                            self.wet_distance_to(k, q)
                        }
                    };
                    let normal = V::from_fn(|a| {
                        let e = V::unit(a) * h;
                        distance(*r + e) - distance(*r - e)
                    });
                    let len = normal.length();
                    if depth >= 0.0 || len.is_nan() || len == 0.0 {
                        continue;
                    }
                    let n = normal * (1.0 / len);
                    *r -= n * (depth - margin);
                    let wall = match &self.poses[k] {
                        None => V::ZERO,
                        Some(kin) => kin.velocity_at(*r),
                    };
                    let un = (*u - wall).dot(n);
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

/// The parameters [lo, hi] ⊂ [0, 1] of the part of the segment `from` + s `d` inside
/// `domain` (slab by slab), or `None` when it misses the domain.
fn clip<V: Vector>(domain: &Aabb<V>, from: V, d: V) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    for a in 0..V::DIM {
        let (p, v) = (from.get(a), d.get(a));
        let (min, max) = (domain.min.get(a), domain.max.get(a));
        if v == 0.0 {
            if p < min || p > max {
                return None;
            }
            continue;
        }
        let (t1, t2) = ((min - p) / v, (max - p) / v);
        lo = lo.max(t1.min(t2));
        hi = hi.min(t1.max(t2));
    }
    (lo <= hi).then_some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::Solids;
    use crate::scene::geometry::{Aabb, BoxShape, Tank};
    use glam::DVec2;

    /// A floor y < 0 (a box below the line), l₀ = 0.01 m.
    fn floor() -> Solids<DVec2> {
        Solids::fixed(vec![Box::new(BoxShape::new(
            DVec2::new(-1.0, -0.1),
            DVec2::new(1.0, 0.0),
        ))])
    }

    #[test]
    fn a_particle_inside_goes_back_to_the_surface_without_its_inward_velocity() {
        let (solids, l0) = (floor(), 0.01);
        let start = [DVec2::new(0.3, 0.002), DVec2::new(0.5, 0.02)];
        let mut r = [DVec2::new(0.3, -0.004), DVec2::new(0.5, 0.015)];
        let mut u = [DVec2::new(1.0, -2.0), DVec2::new(0.5, -0.5)];
        let moved = solids.guard(&mut r, &mut u, &start, l0);
        assert_eq!(moved, 1);
        // Put back 1e-3 l₀ above the floor, straight up (along the surface normal).
        assert!(
            (r[0] - DVec2::new(0.3, 1e-3 * l0)).length() < 1e-12,
            "{:?}",
            r[0]
        );
        // The velocity into the floor is gone, the tangential part is kept.
        assert!((u[0] - DVec2::new(1.0, 0.0)).length() < 1e-9, "{:?}", u[0]);
        // A particle above the floor is left alone.
        assert_eq!(
            (r[1], u[1]),
            (DVec2::new(0.5, 0.015), DVec2::new(0.5, -0.5))
        );
    }

    #[test]
    fn a_particle_moving_away_keeps_its_velocity() {
        let (solids, l0) = (floor(), 0.01);
        let mut r = [DVec2::new(0.3, -0.001)];
        let mut u = [DVec2::new(0.0, 1.0)];
        solids.guard(&mut r, &mut u, &[DVec2::new(0.3, -0.001)], l0);
        assert!(r[0].y > 0.0);
        assert_eq!(u[0], DVec2::new(0.0, 1.0));
    }

    #[test]
    fn a_particle_that_crossed_a_wall_in_one_step_stops_at_its_first_hit() {
        // A tank wall 0.04 m thick on the right (x from 0.3 to 0.34); a particle that
        // moved from x = 0.29 to x = 0.36 in one step ended beyond the wall, in the open.
        let l0 = 0.01;
        let solids = Solids::<DVec2>::fixed(vec![Box::new(Tank::new(
            DVec2::ZERO,
            DVec2::new(0.3, 0.4),
            0.04,
        ))]);
        let start = [DVec2::new(0.29, 0.2)];
        let mut r = [DVec2::new(0.36, 0.2)];
        let mut u = [DVec2::new(7.0, 0.0)];
        assert_eq!(solids.guard(&mut r, &mut u, &start, l0), 1);
        // Back on the wetted side of the wall, the velocity into it removed.
        assert!(r[0].x < 0.3 && r[0].x > 0.3 - l0, "{:?}", r[0]);
        assert!(u[0].length() < 1e-9, "{:?}", u[0]);
    }

    #[test]
    fn a_particle_sunk_into_a_tank_rim_goes_back_out_of_the_rim() {
        // The right wall of a tank 0.3 m high, 0.04 m thick (x from 0.3 to 0.34): water
        // spilt over it lands on its top at y = 0.3 and sinks 1e-4 m into it. It came from
        // above the rim, beyond the wetted surface, and the rim is the wall's nearest face
        // (the tank's inside is 0.02 m away), so it goes back up, without its velocity
        // into the rim; a particle that came from inside the tank goes back there, even
        // beside the rim.
        let l0 = 0.01;
        let solids = Solids::<DVec2>::fixed(vec![Box::new(Tank::new(
            DVec2::ZERO,
            DVec2::new(0.3, 0.3),
            0.04,
        ))]);
        let start = [DVec2::new(0.32, 0.301), DVec2::new(0.299, 0.2995)];
        let mut r = [DVec2::new(0.32, 0.2999), DVec2::new(0.301, 0.2995)];
        let mut u = [DVec2::new(0.1, -0.5), DVec2::new(0.5, 0.0)];
        assert_eq!(solids.guard(&mut r, &mut u, &start, l0), 2);
        assert!(
            (r[0] - DVec2::new(0.32, 0.3 + 1e-3 * l0)).length() < 1e-9,
            "{:?}",
            r[0]
        );
        assert!((u[0] - DVec2::new(0.1, 0.0)).length() < 1e-9, "{:?}", u[0]);
        assert!(
            (r[1] - DVec2::new(0.3 - 1e-3 * l0, 0.2995)).length() < 1e-9,
            "{:?}",
            r[1]
        );
        assert!(u[1].length() < 1e-9, "{:?}", u[1]);
    }

    #[test]
    fn a_path_far_beyond_the_domain_is_sampled_only_inside_it() {
        // A particle thrown down through the floor at an absurd speed: 1e300 m in one
        // step. Its path is cut to the domain (2 m across, some 400 samples of l₀/2; the
        // whole path would be 2e302), so it stops on the floor at its first hit.
        let l0 = 0.01;
        let mut solids = floor();
        solids.domain = Some(Aabb::new(DVec2::splat(-1.0), DVec2::splat(1.0)));
        let start = [DVec2::new(0.3, 0.05)];
        let mut r = [DVec2::new(0.3, -1e300)];
        let mut u = [DVec2::new(0.0, -1e303)];
        assert_eq!(solids.guard(&mut r, &mut u, &start, l0), 1);
        assert!(
            (r[0] - DVec2::new(0.3, 1e-3 * l0)).length() < 1e-12,
            "{:?}",
            r[0]
        );
        assert_eq!(u[0], DVec2::ZERO);
        // A path that misses the domain altogether has no hit to stop at.
        let (from, d) = (DVec2::new(5.0, 5.0), DVec2::new(1e300, 0.0));
        assert_eq!(super::clip(solids.domain.as_ref().unwrap(), from, d), None);
    }
}
