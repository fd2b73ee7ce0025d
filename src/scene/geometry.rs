//! Trait-based geometry: shapes answer a signed distance and a bounding box.
//!
//! Fluid, walls and obstacles are all made by filling shapes on the particle lattice
//! (points (i + ½) l₀ along every axis). Users implement [`Shape`] for their own geometry
//! in their own crates; the crate ships boxes, an open-top tank, a vertical cylinder, a
//! ball and the combinators union, difference and translation.

use crate::space::Vector;
use rayon::prelude::*;

/// An axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb<V: Vector> {
    /// Lower corner.
    pub min: V,
    /// Upper corner.
    pub max: V,
}

/// `value` of `field` must be finite and positive.
fn positive(field: &'static str, value: f64) -> Result<(), ShapeError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ShapeError::InvalidField {
            field,
            value,
            expected: "finite and > 0",
        })
    }
}

impl<V: Vector> Aabb<V> {
    /// The box around the images of this box's 2ᵈ corners under `f` (for a rigid map,
    /// a box that holds the mapped box).
    pub(crate) fn mapped(&self, f: impl Fn(V) -> V) -> Self {
        let corner = |bits: usize| {
            f(V::from_fn(|k| {
                if bits >> k & 1 == 1 {
                    self.max.get(k)
                } else {
                    self.min.get(k)
                }
            }))
        };
        let first = corner(0);
        (1..1usize << V::DIM).fold(Aabb::new(first, first), |acc, bits| {
            let q = corner(bits);
            Aabb::new(acc.min.min(q), acc.max.max(q))
        })
    }

    /// The box `[min, max]`.
    pub fn new(min: V, max: V) -> Self {
        Self { min, max }
    }
    /// The smallest box holding both.
    pub fn union(&self, o: &Self) -> Self {
        Self::new(self.min.min(o.min), self.max.max(o.max))
    }
    /// The box grown by `margin` on every side.
    pub fn grown(&self, margin: f64) -> Self {
        Self::new(self.min - V::splat(margin), self.max + V::splat(margin))
    }
    /// Whether `p` lies inside or on the box.
    pub fn contains(&self, p: V) -> bool {
        (0..V::DIM).all(|k| p.get(k) >= self.min.get(k) && p.get(k) <= self.max.get(k))
    }
    /// The box's extent max − min.
    pub fn size(&self) -> V {
        self.max - self.min
    }
}

/// A region of space: negative signed distance inside, positive outside.
///
/// Required: [`signed_distance`](Shape::signed_distance) and [`bounds`](Shape::bounds).
/// The signed distance need only be exact near the surface (within a few l₀); far from it
/// a bound of the right sign suffices. The scene is filled only within the bounds (a
/// half-space clipped to a box is a shape, as below); `build()` rejects a shape whose
/// signed distance is NaN at a lattice point there ([`ShapeError::NanDistance`]).
///
/// ```
/// use mps::scene::geometry::{Aabb, Shape};
/// use glam::DVec2;
///
/// /// A half-plane below an inclined line through the origin, clipped to a box.
/// struct Slope { angle: f64 }
/// impl Shape<DVec2> for Slope {
///     fn signed_distance(&self, p: DVec2) -> f64 {
///         let n = DVec2::new(-self.angle.sin(), self.angle.cos());
///         p.dot(n)
///     }
///     fn bounds(&self) -> Aabb<DVec2> {
///         Aabb::new(DVec2::new(-1.0, -1.0), DVec2::new(1.0, 1.0))
///     }
/// }
/// let s = Slope { angle: 0.3 };
/// assert!(s.contains(DVec2::new(0.5, -0.5)));
/// assert!(!s.contains(DVec2::new(0.0, 0.5)));
/// ```
pub trait Shape<V: Vector>: Send + Sync {
    /// Signed distance from `p` to the surface: negative inside.
    fn signed_distance(&self, p: V) -> f64;
    /// A box that holds the whole shape.
    fn bounds(&self) -> Aabb<V>;

    /// Whether `p` is strictly inside.
    fn contains(&self, p: V) -> bool {
        self.signed_distance(p) < 0.0
    }

    /// Signed distance to the part of the surface that fluid can wet. Boundary particles
    /// are laid in layers below this surface (the first layer is the wall, the others
    /// dummy). Defaults to [`signed_distance`](Shape::signed_distance); a tank overrides
    /// it so that the outside of its walls carries no particles.
    fn wet_distance(&self, p: V) -> f64 {
        self.signed_distance(p)
    }

    /// The wall thickness, for shapes that have one (checked against the boundary layers
    /// the kernel needs).
    fn thickness(&self) -> Option<f64> {
        None
    }

    /// Checks that the shape is well formed (finite, non-degenerate bounds). Shapes with
    /// parameters of their own extend this.
    ///
    /// # Errors
    ///
    /// A [`ShapeError`] saying what is wrong; `build()` wraps it in
    /// [`BuildError::InvalidShape`](crate::BuildError::InvalidShape) with the shape's name.
    fn validate(&self) -> Result<(), ShapeError> {
        let b = self.bounds();
        if !b.min.is_finite() || !b.max.is_finite() {
            return Err(ShapeError::NonFiniteBounds {
                min: b.min.to_vec(),
                max: b.max.to_vec(),
            });
        }
        if (0..V::DIM).any(|k| b.max.get(k) <= b.min.get(k)) {
            return Err(ShapeError::EmptyBounds {
                min: b.min.to_vec(),
                max: b.max.to_vec(),
            });
        }
        Ok(())
    }

    /// The rigid frame whose turned copy of the scene's lattice this shape's boundary
    /// particles sit on, or `None` (the provided answer) for the scene's lattice itself.
    /// A wall at an angle to the lattice axes is a staircase of lattice points, steps of
    /// one spacing, which a thin layer of water running along it feels as friction;
    /// [`Conforming`] fills a [`Rotated`] shape on its own turned lattice instead, so that
    /// its particles lie in layers parallel to its faces.
    fn fill_frame(&self) -> Option<FillFrame<V>> {
        None
    }

    /// The points of the lattice (i + ½) l₀ inside the shape, in a fixed order.
    fn lattice_points(&self, l0: f64) -> Vec<V>
    where
        Self: Sized,
    {
        Lattice {
            spacing: l0,
            origin: V::ZERO,
        }
        .points_where(self, 0.0, 0.0)
    }
}

/// What is wrong with a shape.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ShapeError {
    /// The bounds are NaN or infinite.
    #[error("non-finite bounds {min:?}..{max:?}")]
    NonFiniteBounds {
        /// Lower corner.
        min: Vec<f64>,
        /// Upper corner.
        max: Vec<f64>,
    },
    /// The bounds enclose no volume (a side of zero or negative length).
    #[error("empty or inverted bounds {min:?}..{max:?}")]
    EmptyBounds {
        /// Lower corner.
        min: Vec<f64>,
        /// Upper corner.
        max: Vec<f64>,
    },
    /// The signed distance is NaN at a point of the shape's bounds (a lattice point the
    /// filling visited).
    #[error("the signed distance is NaN at {position:?}")]
    NanDistance {
        /// The point.
        position: Vec<f64>,
    },
    /// A parameter of the shape is out of range.
    #[error("`{field}` = {value}: {expected}")]
    InvalidField {
        /// The field ("radius", "thickness", "offset", ...).
        field: &'static str,
        /// The value given (the first bad component of a vector).
        value: f64,
        /// The valid range.
        expected: &'static str,
    },
}

/// The lattice o + (i + ½) l₀ of spacing l₀ and origin o on which shapes are filled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lattice<V: Vector> {
    /// The spacing l₀ (m).
    pub spacing: f64,
    /// The origin o: the lattice points are o + (i + ½) l₀ along every axis.
    pub origin: V,
}

impl<V: Vector> Lattice<V> {
    /// The integer coordinates i of the lattice point nearest `p`.
    pub fn index(&self, p: V) -> [i64; 3] {
        let mut k = [0i64; 3];
        for (a, ka) in k.iter_mut().enumerate().take(V::DIM) {
            *ka = ((p.get(a) - self.origin.get(a)) / self.spacing - 0.5).round() as i64;
        }
        k
    }

    /// The point o + (i + ½) l₀.
    pub fn point(&self, i: [i64; 3]) -> V {
        V::from_fn(|k| self.origin.get(k) + (i[k] as f64 + 0.5) * self.spacing)
    }

    /// Every lattice point p within `shape`'s bounds (grown by `margin`) with
    /// sd(p) < `below`, in a fixed order. A point where the signed distance is NaN is
    /// left out (`build()` rejects such a shape).
    pub fn points_where(&self, shape: &dyn Shape<V>, margin: f64, below: f64) -> Vec<V> {
        self.scan(shape, margin, below).0
    }

    /// [`points_where`](Self::points_where), or the first lattice point (in the same
    /// order) where the signed distance is NaN.
    pub(crate) fn points_where_finite(
        &self,
        shape: &dyn Shape<V>,
        margin: f64,
        below: f64,
    ) -> Result<Vec<V>, V> {
        match self.scan(shape, margin, below) {
            (_, Some(p)) => Err(p),
            (points, None) => Ok(points),
        }
    }

    /// The points of [`points_where`](Self::points_where) and the first point whose
    /// signed distance is NaN.
    fn scan(&self, shape: &dyn Shape<V>, margin: f64, below: f64) -> (Vec<V>, Option<V>) {
        let b = shape.bounds();
        let l0 = self.spacing;
        let range = |k: usize| -> (i64, i64) {
            if k >= V::DIM {
                return (0, 0);
            }
            let o = self.origin.get(k);
            (
                ((b.min.get(k) - margin - o) / l0 - 0.5).floor() as i64,
                ((b.max.get(k) + margin - o) / l0 - 0.5).ceil() as i64,
            )
        };
        let (r0, r1, r2) = (range(0), range(1), range(2));
        // Slabs of constant first index in parallel, joined in order: the same points in
        // the same order for any thread count.
        let slabs: Vec<(Vec<V>, Option<V>)> = (r0.0..=r0.1)
            .into_par_iter()
            .map(|a| {
                let (mut slab, mut nan) = (Vec::new(), None);
                for c in r1.0..=r1.1 {
                    for e in r2.0..=r2.1 {
                        let p = self.point([a, c, e]);
                        let sd = shape.signed_distance(p);
                        if sd < below {
                            slab.push(p);
                        } else if sd.is_nan() && nan.is_none() {
                            nan = Some(p);
                        }
                    }
                }
                (slab, nan)
            })
            .collect();
        let nan = slabs.iter().find_map(|s| s.1);
        (slabs.into_iter().flat_map(|s| s.0).collect(), nan)
    }
}

impl<V: Vector> Shape<V> for Box<dyn Shape<V>> {
    fn signed_distance(&self, p: V) -> f64 {
        (**self).signed_distance(p)
    }
    fn bounds(&self) -> Aabb<V> {
        (**self).bounds()
    }
    fn validate(&self) -> Result<(), ShapeError> {
        (**self).validate()
    }
    fn wet_distance(&self, p: V) -> f64 {
        (**self).wet_distance(p)
    }
    fn thickness(&self) -> Option<f64> {
        (**self).thickness()
    }
    fn fill_frame(&self) -> Option<FillFrame<V>> {
        (**self).fill_frame()
    }
}

/// A solid axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxShape<V: Vector> {
    /// Lower corner.
    pub min: V,
    /// Upper corner.
    pub max: V,
}

impl<V: Vector> BoxShape<V> {
    /// The box `[min, max]`.
    pub fn new(min: V, max: V) -> Self {
        Self { min, max }
    }
}

fn box_sd<V: Vector>(min: V, max: V, p: V) -> f64 {
    let c = (min + max) * 0.5;
    let h = (max - min) * 0.5;
    let q = (p - c).abs() - h;
    let outside = q.max(V::ZERO).length();
    let inside = q.max_element().min(0.0);
    outside + inside
}

impl<V: Vector> Shape<V> for BoxShape<V> {
    fn signed_distance(&self, p: V) -> f64 {
        box_sd(self.min, self.max, p)
    }
    fn bounds(&self) -> Aabb<V> {
        Aabb::new(self.min, self.max)
    }
}

/// An open-top tank: the solid walls and floor of thickness `thickness` around the inner
/// cavity `[inner_min, inner_max]`; the walls end at the cavity's top.
///
/// A tank is the container of a scene: its outside is dry ([`Shape::wet_distance`] is
/// negative everywhere outside the cavity), so no solid gets boundary particles there.
/// A second tank beside or inside the first leaves everything outside its own cavity
/// without boundary particles; build a cup inside a tank from boxes instead.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tank<V: Vector> {
    /// Lower corner of the cavity (the inside of the floor and walls).
    pub inner_min: V,
    /// Upper corner of the cavity (its vertical component is the walls' height).
    pub inner_max: V,
    /// Wall and floor thickness.
    pub thickness: f64,
}

impl<V: Vector> Tank<V> {
    /// A tank around the cavity `[inner_min, inner_max]` with walls `thickness` thick.
    pub fn new(inner_min: V, inner_max: V, thickness: f64) -> Self {
        Self {
            inner_min,
            inner_max,
            thickness,
        }
    }
    /// Signed distance to the cavity, open upwards: the prism over the floor and between
    /// the walls, without a top.
    ///
    /// Below the middle of a box that reaches 2 t + 1 length unit above the walls, the
    /// floor is measured as that box measures it, |z − c| − h with its centre c and
    /// half-height h: the rounding of every result computed before the cavity lost its
    /// top, which the no-penetration guard reads near the floor every step. Above it the
    /// floor is z_min − z, so that no face caps the cavity in any unit (a column rising
    /// far above the walls of a tank drawn in millimetres keeps its boundary particles);
    /// there the floor is never the nearest face, so only where that box's top face
    /// would have been the nearest does the value change.
    fn cavity_distance(&self, p: V) -> f64 {
        let up = V::DIM - 1;
        let (bottom, z) = (self.inner_min.get(up), p.get(up));
        let top = self.inner_max.get(up) + (2.0 * self.thickness + 1.0);
        let (centre, half) = ((bottom + top) * 0.5, (top - bottom) * 0.5);
        let floor = if z <= centre {
            (z - centre).abs() - half
        } else {
            bottom - z
        };
        let c = (self.inner_min + self.inner_max) * 0.5;
        let h = (self.inner_max - self.inner_min) * 0.5;
        let q = V::from_fn(|k| {
            if k == up {
                floor
            } else {
                (p.get(k) - c.get(k)).abs() - h.get(k)
            }
        });
        q.max(V::ZERO).length() + q.max_element().min(0.0)
    }
    fn outer_max(&self) -> V {
        let up = V::DIM - 1;
        V::from_fn(|k| self.inner_max.get(k) + if k == up { 0.0 } else { self.thickness })
    }
}

impl<V: Vector> Shape<V> for Tank<V> {
    fn signed_distance(&self, p: V) -> f64 {
        let outer = box_sd(
            self.inner_min - V::splat(self.thickness),
            self.outer_max(),
            p,
        );
        outer.max(-self.cavity_distance(p))
    }
    fn bounds(&self) -> Aabb<V> {
        Aabb::new(self.inner_min - V::splat(self.thickness), self.outer_max())
    }
    fn wet_distance(&self, p: V) -> f64 {
        -self.cavity_distance(p)
    }
    fn thickness(&self) -> Option<f64> {
        Some(self.thickness)
    }
    fn validate(&self) -> Result<(), ShapeError> {
        positive("thickness", self.thickness)?;
        BoxShape::new(self.inner_min, self.inner_max).validate()
    }
}

/// A vertical cylinder (axis along the vertical direction) of radius `radius` between the
/// heights `bottom` and `top`; in 2D a vertical strip of half-width `radius`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder<V: Vector> {
    /// A point on the axis; its vertical component is ignored.
    pub center: V,
    /// Radius.
    pub radius: f64,
    /// Height of the base.
    pub bottom: f64,
    /// Height of the top.
    pub top: f64,
}

impl<V: Vector> Shape<V> for Cylinder<V> {
    fn signed_distance(&self, p: V) -> f64 {
        let up = V::DIM - 1;
        let mut d = p - self.center;
        d = V::from_fn(|k| if k == up { 0.0 } else { d.get(k) });
        let radial = d.length() - self.radius;
        let mid = 0.5 * (self.top + self.bottom);
        let axial = (p.vertical() - mid).abs() - 0.5 * (self.top - self.bottom);
        let outside = (radial.max(0.0).powi(2) + axial.max(0.0).powi(2)).sqrt();
        outside + radial.max(axial).min(0.0)
    }
    fn bounds(&self) -> Aabb<V> {
        let up = V::DIM - 1;
        let lo = V::from_fn(|k| {
            if k == up {
                self.bottom
            } else {
                self.center.get(k) - self.radius
            }
        });
        let hi = V::from_fn(|k| {
            if k == up {
                self.top
            } else {
                self.center.get(k) + self.radius
            }
        });
        Aabb::new(lo, hi)
    }
    fn validate(&self) -> Result<(), ShapeError> {
        positive("radius", self.radius)?;
        let b = self.bounds();
        BoxShape::new(b.min, b.max).validate()
    }
}

/// A ball (a disc in 2D).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ball<V: Vector> {
    /// Centre.
    pub center: V,
    /// Radius.
    pub radius: f64,
}

impl<V: Vector> Shape<V> for Ball<V> {
    fn signed_distance(&self, p: V) -> f64 {
        (p - self.center).length() - self.radius
    }
    fn bounds(&self) -> Aabb<V> {
        Aabb::new(
            self.center - V::splat(self.radius),
            self.center + V::splat(self.radius),
        )
    }
    fn validate(&self) -> Result<(), ShapeError> {
        positive("radius", self.radius)?;
        BoxShape::new(
            self.center - V::splat(self.radius),
            self.center + V::splat(self.radius),
        )
        .validate()
    }
}

/// The union of two shapes.
#[derive(Clone, Copy, Debug)]
pub struct Union<A, B>(pub A, pub B);

impl<V: Vector, A: Shape<V>, B: Shape<V>> Shape<V> for Union<A, B> {
    fn signed_distance(&self, p: V) -> f64 {
        self.0.signed_distance(p).min(self.1.signed_distance(p))
    }
    fn bounds(&self) -> Aabb<V> {
        self.0.bounds().union(&self.1.bounds())
    }
    fn wet_distance(&self, p: V) -> f64 {
        self.0.wet_distance(p).min(self.1.wet_distance(p))
    }
    /// The thinner of the two walls (a shape without a thickness of its own is as thick
    /// as it is).
    fn thickness(&self) -> Option<f64> {
        match (self.0.thickness(), self.1.thickness()) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }
    fn validate(&self) -> Result<(), ShapeError> {
        self.0.validate().and(self.1.validate())
    }
}

/// The first shape with the second removed.
#[derive(Clone, Copy, Debug)]
pub struct Difference<A, B>(pub A, pub B);

impl<V: Vector, A: Shape<V>, B: Shape<V>> Shape<V> for Difference<A, B> {
    fn signed_distance(&self, p: V) -> f64 {
        self.0.signed_distance(p).max(-self.1.signed_distance(p))
    }
    fn wet_distance(&self, p: V) -> f64 {
        self.0.wet_distance(p).max(-self.1.signed_distance(p))
    }
    fn bounds(&self) -> Aabb<V> {
        self.0.bounds()
    }
    /// The first shape's thickness: removing a part keeps the walls it leaves at most as
    /// thick, so the check against the boundary layers stays on the safe side only where
    /// the removed part does not thin them (check the filling where it does).
    fn thickness(&self) -> Option<f64> {
        self.0.thickness()
    }
    fn validate(&self) -> Result<(), ShapeError> {
        self.0.validate().and(self.1.validate())
    }
}

/// A shape moved by `offset`.
#[derive(Clone, Copy, Debug)]
pub struct Translated<S, V>(pub S, pub V);

impl<V: Vector, S: Shape<V>> Shape<V> for Translated<S, V> {
    fn signed_distance(&self, p: V) -> f64 {
        self.0.signed_distance(p - self.1)
    }
    fn wet_distance(&self, p: V) -> f64 {
        self.0.wet_distance(p - self.1)
    }
    fn thickness(&self) -> Option<f64> {
        self.0.thickness()
    }
    fn bounds(&self) -> Aabb<V> {
        let b = self.0.bounds();
        Aabb::new(b.min + self.1, b.max + self.1)
    }
    fn validate(&self) -> Result<(), ShapeError> {
        if let Some(&value) = self.1.to_vec().iter().find(|x| !x.is_finite()) {
            return Err(ShapeError::InvalidField {
                field: "offset",
                value,
                expected: "finite",
            });
        }
        self.0.validate()
    }
}

/// A shape scaled by `factor` about the origin: a CAD model drawn in millimetres is
/// `Scaled(mesh, 1e-3)` in metres. Its signed distance is the shape's at p / s, times s,
/// exact wherever the shape's is.
///
/// ```
/// use mps::glam::DVec2;
/// use mps::scene::geometry::{BoxShape, Scaled, Shape};
///
/// // A block drawn in millimetres, 200 × 100 mm.
/// let drawn = BoxShape::new(DVec2::ZERO, DVec2::new(200.0, 100.0));
/// let block = Scaled(drawn, 1e-3);
/// assert!((block.signed_distance(DVec2::new(0.1, 0.15)) - 0.05).abs() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Scaled<S>(pub S, pub f64);

impl<V: Vector, S: Shape<V>> Shape<V> for Scaled<S> {
    fn signed_distance(&self, p: V) -> f64 {
        self.0.signed_distance(p * (1.0 / self.1)) * self.1
    }
    fn wet_distance(&self, p: V) -> f64 {
        self.0.wet_distance(p * (1.0 / self.1)) * self.1
    }
    fn thickness(&self) -> Option<f64> {
        self.0.thickness().map(|t| t * self.1)
    }
    fn bounds(&self) -> Aabb<V> {
        let b = self.0.bounds();
        Aabb::new(b.min * self.1, b.max * self.1)
    }
    /// The factor finite and positive, and the shape valid.
    fn validate(&self) -> Result<(), ShapeError> {
        positive("factor", self.1)?;
        self.0.validate()
    }
}

/// The part common to two shapes.
#[derive(Clone, Copy, Debug)]
pub struct Intersection<A, B>(pub A, pub B);

impl<V: Vector, A: Shape<V>, B: Shape<V>> Shape<V> for Intersection<A, B> {
    fn signed_distance(&self, p: V) -> f64 {
        self.0.signed_distance(p).max(self.1.signed_distance(p))
    }
    fn wet_distance(&self, p: V) -> f64 {
        self.0.wet_distance(p).max(self.1.wet_distance(p))
    }
    fn bounds(&self) -> Aabb<V> {
        let (a, b) = (self.0.bounds(), self.1.bounds());
        Aabb::new(a.min.max(b.min), a.max.min(b.max))
    }
    /// The thinner of the two walls, as for [`Union`].
    fn thickness(&self) -> Option<f64> {
        match (self.0.thickness(), self.1.thickness()) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }
    /// Both shapes valid, and their bounds overlapping (an empty intersection is
    /// [`ShapeError::EmptyBounds`]).
    fn validate(&self) -> Result<(), ShapeError> {
        self.0.validate()?;
        self.1.validate()?;
        let b = self.bounds();
        if (0..V::DIM).any(|k| b.max.get(k) <= b.min.get(k)) {
            return Err(ShapeError::EmptyBounds {
                min: b.min.to_vec(),
                max: b.max.to_vec(),
            });
        }
        Ok(())
    }
}

/// A shape turned rigidly about the point `center` by the rotation matrix `rotation`
/// (row-major, acting on the first d components). Build it with [`Rotated::planar`] in
/// 2D or [`Rotated::about_axis`] in 3D.
#[derive(Clone, Copy, Debug)]
pub struct Rotated<S, V> {
    /// The shape before the turn.
    pub shape: S,
    /// The fixed point of the turn.
    pub center: V,
    /// The rotation R: a point p of `shape` goes to c + R (p − c).
    pub rotation: [[f64; 3]; 3],
}

impl<S> Rotated<S, glam::DVec2> {
    /// `shape` turned by `angle` (radians, counter-clockwise) about `center`.
    pub fn planar(shape: S, center: glam::DVec2, angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        Self {
            shape,
            center,
            rotation: [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
        }
    }
}

impl<S> Rotated<S, glam::DVec3> {
    /// `shape` turned by `angle` (radians, right-handed) about the axis through `center`
    /// along `axis` (any non-zero length).
    pub fn about_axis(shape: S, center: glam::DVec3, axis: glam::DVec3, angle: f64) -> Self {
        let m = glam::DMat3::from_axis_angle(axis.normalize(), angle);
        let r = |i: usize| [m.x_axis[i], m.y_axis[i], m.z_axis[i]];
        Self {
            shape,
            center,
            rotation: [r(0), r(1), r(2)],
        }
    }
}

impl<S, V: Vector> Rotated<S, V> {
    /// The turn as a rigid frame: c + R (q − c).
    fn frame(&self) -> FillFrame<V> {
        FillFrame {
            center: self.center,
            rotation: self.rotation,
        }
    }

    /// R (p − c) + c, or with `inverse` Rᵀ (p − c) + c.
    fn turn(&self, p: V, inverse: bool) -> V {
        if inverse {
            self.frame().to_frame(p)
        } else {
            self.frame().to_scene(p)
        }
    }
}

impl<V: Vector, S: Shape<V>> Shape<V> for Rotated<S, V> {
    fn signed_distance(&self, p: V) -> f64 {
        self.shape.signed_distance(self.turn(p, true))
    }
    fn wet_distance(&self, p: V) -> f64 {
        self.shape.wet_distance(self.turn(p, true))
    }
    /// The box around the turned corners of the shape's bounds.
    fn bounds(&self) -> Aabb<V> {
        self.shape.bounds().mapped(|q| self.turn(q, false))
    }
    fn thickness(&self) -> Option<f64> {
        self.shape.thickness()
    }
    fn validate(&self) -> Result<(), ShapeError> {
        self.frame().validate()?;
        self.shape.validate()
    }
}

/// A rigid frame: a point q of the frame is c + R (q − c) in the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FillFrame<V: Vector> {
    /// The fixed point c.
    pub center: V,
    /// The rotation R (row-major, acting on the first d components).
    pub rotation: [[f64; 3]; 3],
}

impl<V: Vector> FillFrame<V> {
    /// c + R (q − c): the scene point of the frame's point `q`.
    pub fn to_scene(&self, q: V) -> V {
        let d = q - self.center;
        V::from_fn(|i| {
            (0..V::DIM)
                .map(|j| self.rotation[i][j] * d.get(j))
                .sum::<f64>()
        }) + self.center
    }

    /// Checks that the frame is rigid: c and R finite, and RᵀR = I within round-off
    /// (1e-9), as only a rotation (or a reflection) keeps distances; a matrix that
    /// scales or shears would not.
    ///
    /// # Errors
    ///
    /// [`ShapeError::InvalidField`] with the field `rotation` and the offending value.
    pub fn validate(&self) -> Result<(), ShapeError> {
        if let Some(&value) = self
            .rotation
            .iter()
            .flatten()
            .chain(&self.center.to_vec())
            .find(|x| !x.is_finite())
        {
            return Err(ShapeError::InvalidField {
                field: "rotation",
                value,
                expected: "finite",
            });
        }
        let error = crate::space::orthonormality_error(&self.rotation, V::DIM);
        if error > 1e-9 {
            return Err(ShapeError::InvalidField {
                field: "rotation: the largest entry of |R^T R - I|",
                value: error,
                expected: "at most 1e-9 (an orthonormal matrix, a rotation)",
            });
        }
        Ok(())
    }

    /// c + Rᵀ (p − c): the frame's point of the scene point `p` (R is a rotation).
    pub fn to_frame(&self, p: V) -> V {
        let d = p - self.center;
        V::from_fn(|i| {
            (0..V::DIM)
                .map(|j| self.rotation[j][i] * d.get(j))
                .sum::<f64>()
        }) + self.center
    }
}

/// A [`Rotated`] shape whose boundary particles sit on the scene's lattice turned with
/// it, in layers parallel to its faces, instead of on the scene's lattice (where a face
/// at an angle to the axes is a staircase of one-spacing steps). For beaches, ramps and
/// inclined walls. Its particles keep at least l₀ from those of the other solids: where
/// another solid owns the space (within l₀/2 of it), that solid's lattice particles stay
/// and this one's are left out. The fluid next to it is still filled on the scene's
/// lattice, at least l₀/2 clear of its surface.
///
/// ```
/// use mps::scene::geometry::{BoxShape, Conforming, Rotated, Shape};
/// use glam::DVec2;
///
/// // A 1:5 beach rising from x = 1 m: a slab whose top face is the slope.
/// let beta = (0.2f64).atan();
/// let slab = BoxShape::new(DVec2::new(1.0, -0.04), DVec2::new(2.0, 0.0));
/// let beach = Conforming(Rotated::planar(slab, DVec2::new(1.0, 0.0), beta));
/// let p = DVec2::new(1.5, 0.5 * beta.tan());
/// assert!(beach.signed_distance(p).abs() < 1e-12);
/// assert!(beach.fill_frame().is_some());
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Conforming<S, V>(pub Rotated<S, V>);

impl<V: Vector, S: Shape<V>> Shape<V> for Conforming<S, V> {
    fn signed_distance(&self, p: V) -> f64 {
        self.0.signed_distance(p)
    }
    fn wet_distance(&self, p: V) -> f64 {
        self.0.wet_distance(p)
    }
    fn bounds(&self) -> Aabb<V> {
        self.0.bounds()
    }
    fn thickness(&self) -> Option<f64> {
        self.0.thickness()
    }
    fn validate(&self) -> Result<(), ShapeError> {
        self.0.validate()
    }
    fn fill_frame(&self) -> Option<FillFrame<V>> {
        Some(self.0.frame())
    }
}
