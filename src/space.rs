//! The dimension abstraction: one code path for 2D and 3D.
//!
//! Every algorithm in the crate is generic over a [`Vector`], implemented for glam's
//! [`DVec2`] (2D, vertical axis `y`) and [`DVec3`] (3D, vertical axis `z`). The last axis is
//! always the vertical one.

use glam::{DVec2, DVec3};
use std::fmt::Debug;
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

mod sealed {
    /// Only the crate implements [`Vector`](super::Vector): every algorithm relies on
    /// `DIM` being 2 or 3 (a foreign type with `DIM > 3` would be truncated silently).
    pub trait Sealed {}
    impl Sealed for glam::DVec2 {}
    impl Sealed for glam::DVec3 {}
}

/// A position or velocity in the simulation space (`d` = [`Vector::DIM`] components, f64).
///
/// The trait is sealed: it is implemented for [`DVec2`] and [`DVec3`] only, the two
/// dimensions every operator is written and tested for. Another crate cannot reach the
/// seal, so it cannot implement the trait:
///
/// ```compile_fail
/// #[derive(Clone, Copy)]
/// struct V4([f64; 4]);
/// impl mps::space::sealed::Sealed for V4 {}
/// ```
pub trait Vector:
    sealed::Sealed
    + Copy
    + Send
    + Sync
    + Debug
    + PartialEq
    + Default
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<f64, Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + 'static
{
    /// The number of space dimensions d (2 or 3).
    const DIM: usize;
    /// The zero vector.
    const ZERO: Self;

    /// Component `axis` (0 = x, 1 = y, 2 = z).
    fn get(self, axis: usize) -> f64;
    /// Builds a vector from its components.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// Dot product.
    fn dot(self, other: Self) -> f64;

    /// Squared Euclidean length.
    #[inline]
    fn length_squared(self) -> f64 {
        self.dot(self)
    }
    /// Euclidean length.
    #[inline]
    fn length(self) -> f64 {
        self.length_squared().sqrt()
    }
    /// A vector with every component equal to `v`.
    #[inline]
    fn splat(v: f64) -> Self {
        Self::from_fn(|_| v)
    }
    /// Component-wise minimum.
    #[inline]
    fn min(self, other: Self) -> Self {
        Self::from_fn(|k| self.get(k).min(other.get(k)))
    }
    /// Component-wise maximum.
    #[inline]
    fn max(self, other: Self) -> Self {
        Self::from_fn(|k| self.get(k).max(other.get(k)))
    }
    /// Component-wise absolute value.
    #[inline]
    fn abs(self) -> Self {
        Self::from_fn(|k| self.get(k).abs())
    }
    /// Whether every component is finite.
    #[inline]
    fn is_finite(self) -> bool {
        (0..Self::DIM).all(|k| self.get(k).is_finite())
    }
    /// The largest component.
    #[inline]
    fn max_element(self) -> f64 {
        (0..Self::DIM)
            .map(|k| self.get(k))
            .fold(f64::NEG_INFINITY, f64::max)
    }
    /// The vertical component (the last axis: y in 2D, z in 3D).
    #[inline]
    fn vertical(self) -> f64 {
        self.get(Self::DIM - 1)
    }
    /// The unit vector along `axis`.
    #[inline]
    fn unit(axis: usize) -> Self {
        Self::from_fn(|k| if k == axis { 1.0 } else { 0.0 })
    }
    /// The components as a small vector (for error messages and output).
    fn to_vec(self) -> Vec<f64> {
        (0..Self::DIM).map(|k| self.get(k)).collect()
    }
}

impl Vector for DVec2 {
    const DIM: usize = 2;
    const ZERO: Self = DVec2::ZERO;
    #[inline]
    fn get(self, axis: usize) -> f64 {
        self[axis]
    }
    #[inline]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        DVec2::new(f(0), f(1))
    }
    #[inline]
    fn dot(self, other: Self) -> f64 {
        DVec2::dot(self, other)
    }
}

impl Vector for DVec3 {
    const DIM: usize = 3;
    const ZERO: Self = DVec3::ZERO;
    #[inline]
    fn get(self, axis: usize) -> f64 {
        self[axis]
    }
    #[inline]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        DVec3::new(f(0), f(1), f(2))
    }
    #[inline]
    fn dot(self, other: Self) -> f64 {
        DVec3::dot(self, other)
    }
}

/// The components of `v` in three slots, zero beyond its dimension (for the
/// cross products of rigid-body motion, which 2D takes about the plane's normal).
#[inline]
pub(crate) fn to3<V: Vector>(v: V) -> [f64; 3] {
    std::array::from_fn(|k| if k < V::DIM { v.get(k) } else { 0.0 })
}

/// The largest entry of |RᵀR − I| over the first `dim` axes of the row-major `m`: zero,
/// to round-off, for a rotation (or a reflection); more for a matrix that scales or
/// shears.
pub(crate) fn orthonormality_error(m: &[[f64; 3]; 3], dim: usize) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..dim {
        for j in 0..dim {
            let dot: f64 = (0..dim).map(|k| m[k][i] * m[k][j]).sum();
            worst = worst.max((dot - if i == j { 1.0 } else { 0.0 }).abs());
        }
    }
    worst
}

/// The cross product a × b.
#[inline]
pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Every integer offset vector with components in `-k..=k` (the lattice stencil), in a fixed
/// order. Used to compute lattice constants and to visit neighbouring cells.
pub(crate) fn stencil<V: Vector>(k: i64) -> Vec<[i64; 3]> {
    let mut out = Vec::new();
    let range = |axis: usize| if axis < V::DIM { -k..=k } else { 0..=0 };
    for a in range(0) {
        for b in range(1) {
            for c in range(2) {
                out.push([a, b, c]);
            }
        }
    }
    out
}
