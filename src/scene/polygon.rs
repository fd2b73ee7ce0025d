//! Shapes from closed polygons (2D): a flume's bathymetry as it is surveyed, a
//! breakwater's or a reef's cross-section.
//!
//! The signed distance is the distance to the nearest edge, found with a bounding volume
//! hierarchy, with the sign of the pseudo-normal of the nearest feature: the edge's
//! outward normal, or at a corner the sum of its two edges' normals (the 2D case of
//! Bærentzen & Aanæs 2005), which gives the right sign at convex and reflex corners
//! alike. The polygon must be simple (no two edges meet but neighbours, at their shared
//! corner); either orientation is accepted. [`Extruded`] sweeps a polygon drawn in the
//! (x, z) plane across a span of y: a 3D flume's bathymetry from its surveyed profile.

use crate::scene::geometry::{Aabb, Shape, ShapeError};
use crate::scene::hierarchy::Hierarchy;
use glam::{DVec2, DVec3};
use std::path::Path;

/// Why a polygon cannot be a shape.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PolygonError {
    /// Fewer than three corners.
    #[error("a polygon needs at least 3 corners, got {points}")]
    TooFewPoints {
        /// Corners given (a last one equal to the first is not counted).
        points: usize,
    },
    /// A corner is not finite.
    #[error("corner {point} is not finite: {position:?}")]
    NonFinite {
        /// The corner's index.
        point: usize,
        /// Its coordinates.
        position: [f64; 2],
    },
    /// A corner repeats the one before it: the edge between them has no length.
    #[error("corner {point} repeats the one before it, at {position:?}")]
    RepeatedPoint {
        /// The corner's index.
        point: usize,
        /// Its coordinates.
        position: [f64; 2],
    },
    /// The polygon encloses (next to) no area.
    #[error("the polygon encloses no area ({area} m²)")]
    Degenerate {
        /// Its area (m²).
        area: f64,
    },
    /// Two edges cross or touch (edge i runs from corner i to corner i + 1): the
    /// polygon is not simple, so it has no single inside.
    #[error(
        "edges {first} and {second} of the polygon cross or touch (edge {first} starts at {at:?})"
    )]
    SelfIntersecting {
        /// The first edge.
        first: usize,
        /// The second edge.
        second: usize,
        /// The first edge's first corner.
        at: [f64; 2],
    },
    /// A profile's abscissae do not increase strictly.
    #[error("profile point {point}: x = {x} m does not follow {previous} m")]
    ProfileNotIncreasing {
        /// The point's index.
        point: usize,
        /// Its abscissa (m).
        x: f64,
        /// The previous point's (m).
        previous: f64,
    },
    /// A profile file could not be read.
    #[error("cannot read profile file {path}: {reason}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        reason: String,
    },
    /// A line of a profile file is not two numbers.
    #[error("profile file line {line}: {reason}")]
    Parse {
        /// Line number (1 for the first).
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A profile's bottom is not below its points.
    #[error(
        "the profile's bottom {bottom} m is not below point {point} at {height} m (the ends may lie on it)"
    )]
    BottomNotBelow {
        /// The bottom given (m).
        bottom: f64,
        /// The first point not above it.
        point: usize,
        /// That point's height (m).
        height: f64,
    },
}

/// The feature of an edge nearest to a point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
enum Feature {
    #[default]
    Edge,
    /// The edge's first (0) or second (1) corner.
    Corner(usize),
}

/// A simple closed polygon as a [`Shape`] (2D).
///
/// ```
/// use mps::glam::DVec2;
/// use mps::scene::geometry::Shape;
/// use mps::scene::polygon::Polygon;
///
/// // A beach: a flat floor 0.1 m below the still water, then a 1:20 slope.
/// let beach = Polygon::profile(
///     vec![DVec2::new(0.0, 0.0), DVec2::new(1.0, 0.0), DVec2::new(3.0, 0.1)],
///     -0.05,
/// )?;
/// assert!(beach.signed_distance(DVec2::new(0.5, -0.01)) < 0.0);
/// assert!((beach.signed_distance(DVec2::new(0.5, 0.02)) - 0.02).abs() < 1e-12);
/// # Ok::<(), mps::scene::polygon::PolygonError>(())
/// ```
#[derive(Clone, Debug)]
pub struct Polygon {
    /// Corners, in the order given.
    points: Vec<DVec2>,
    /// Outward unit normal of edge i (corner i to corner i + 1).
    edge_normals: Vec<DVec2>,
    /// Pseudo-normal of corner i: the sum of its two edges' normals.
    corner_normals: Vec<DVec2>,
    hierarchy: Hierarchy<DVec2>,
    area: f64,
}

impl Polygon {
    /// A polygon from its corners, in either order (a last corner equal to the first is
    /// dropped).
    ///
    /// # Errors
    ///
    /// A [`PolygonError`] naming the problem: fewer than three corners, one that is not
    /// finite or repeats the one before it, no area, or two edges that cross or touch.
    pub fn new(mut points: Vec<DVec2>) -> Result<Self, PolygonError> {
        if points.len() > 1 && points.first() == points.last() {
            points.pop();
        }
        if points.len() < 3 {
            return Err(PolygonError::TooFewPoints {
                points: points.len(),
            });
        }
        if let Some((point, p)) = points.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            return Err(PolygonError::NonFinite {
                point,
                position: p.to_array(),
            });
        }
        let n = points.len();
        if let Some(point) = (0..n).find(|&i| points[i] == points[(i + n - 1) % n]) {
            return Err(PolygonError::RepeatedPoint {
                point,
                position: points[point].to_array(),
            });
        }
        // Shoelace area, positive counter-clockwise.
        let signed: f64 = (0..n)
            .map(|i| points[i].perp_dot(points[(i + 1) % n]))
            .sum::<f64>()
            / 2.0;
        let (lo, hi) = points
            .iter()
            .fold((points[0], points[0]), |(a, b), &p| (a.min(p), b.max(p)));
        if signed.abs() <= 1e-12 * (hi - lo).length_squared() {
            return Err(PolygonError::Degenerate { area: signed.abs() });
        }
        let edge = |i: usize| (points[i], points[(i + 1) % n]);
        let boxes: Vec<Aabb<DVec2>> = (0..n)
            .map(|i| {
                let (a, b) = edge(i);
                Aabb::new(a.min(b), a.max(b))
            })
            .collect();
        let centroids: Vec<DVec2> = (0..n)
            .map(|i| {
                let (a, b) = edge(i);
                0.5 * (a + b)
            })
            .collect();
        let hierarchy = Hierarchy::new(&boxes, &centroids);
        // Simple: no two edges meet but neighbours, at their shared corner.
        for i in 0..n {
            let mut crossing = None;
            hierarchy.for_each_overlapping(&boxes[i], &boxes, |j| {
                if j > i && crossing.is_none() && edges_meet(n, i, j, edge(i), edge(j)) {
                    crossing = Some(j);
                }
            });
            if let Some(second) = crossing {
                return Err(PolygonError::SelfIntersecting {
                    first: i,
                    second,
                    at: points[i].to_array(),
                });
            }
        }
        // Outward: right of the edge's direction counter-clockwise, left of it clockwise.
        let turn = signed.signum();
        let edge_normals: Vec<DVec2> = (0..n)
            .map(|i| {
                let (a, b) = edge(i);
                let d = (b - a).normalize();
                DVec2::new(d.y, -d.x) * turn
            })
            .collect();
        let corner_normals = (0..n)
            .map(|i| edge_normals[i] + edge_normals[(i + n - 1) % n])
            .collect();
        Ok(Self {
            points,
            edge_normals,
            corner_normals,
            hierarchy,
            area: signed.abs(),
        })
    }

    /// The ground below a surveyed profile (x, z) (abscissae increasing), down to
    /// `bottom`: the polygon of the profile's points closed by two vertical sides and
    /// the bottom. The profile's ends may lie on the bottom; its other points must lie
    /// above it.
    ///
    /// # Errors
    ///
    /// [`PolygonError::ProfileNotIncreasing`], [`PolygonError::BottomNotBelow`] (also for
    /// a bottom that is not finite), else as [`Polygon::new`].
    pub fn profile(points: Vec<DVec2>, bottom: f64) -> Result<Self, PolygonError> {
        for (point, w) in points.windows(2).enumerate() {
            if w[1].x.partial_cmp(&w[0].x) != Some(std::cmp::Ordering::Greater) {
                return Err(PolygonError::ProfileNotIncreasing {
                    point: point + 1,
                    x: w[1].x,
                    previous: w[0].x,
                });
            }
        }
        let last = points.len().saturating_sub(1);
        if let Some((point, p)) = points.iter().enumerate().find(|&(i, p)| {
            let end = i == 0 || i == last;
            !bottom.is_finite() || p.y < bottom || (!end && p.y == bottom)
        }) {
            return Err(PolygonError::BottomNotBelow {
                bottom,
                point,
                height: p.y,
            });
        }
        let (Some(first), Some(end)) = (points.first().copied(), points.last().copied()) else {
            return Err(PolygonError::TooFewPoints { points: 0 });
        };
        let mut ring = points;
        if end.y > bottom {
            ring.push(DVec2::new(end.x, bottom));
        }
        if first.y > bottom {
            ring.push(DVec2::new(first.x, bottom));
        }
        Self::new(ring)
    }

    /// [`Polygon::profile`] from a text file of (x, z) points, one per line, the two
    /// numbers separated by spaces, tabs or a comma; blank lines and lines beginning with
    /// `#` are skipped, and so is one line before the first point that is not numbers (a
    /// header); a UTF-8 byte-order mark at the start is ignored.
    ///
    /// # Errors
    ///
    /// [`PolygonError::Read`] when the file cannot be read, [`PolygonError::Parse`] for a
    /// line that is not two numbers, else as [`Polygon::profile`].
    pub fn read_profile(path: impl AsRef<Path>, bottom: f64) -> Result<Self, PolygonError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| PolygonError::Read {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        let points = crate::text::number_rows(&text, 2, "(x, z)")
            .map_err(|(line, reason)| PolygonError::Parse { line, reason })?
            .into_iter()
            .map(|xz| DVec2::new(xz[0], xz[1]))
            .collect();
        Self::profile(points, bottom)
    }

    /// The corners, in the order given (a closing repeat of the first dropped).
    pub fn points(&self) -> &[DVec2] {
        &self.points
    }

    /// The enclosed area (m²).
    pub fn area(&self) -> f64 {
        self.area
    }
}

/// Whether edges i and j (> i) of an n-gon meet where a simple polygon's would not:
/// anywhere for edges that are not neighbours, and beyond their shared corner (folding
/// back along each other) for neighbours.
fn edges_meet(
    n: usize,
    i: usize,
    j: usize,
    (a, b): (DVec2, DVec2),
    (c, d): (DVec2, DVec2),
) -> bool {
    let orient = |p: DVec2, q: DVec2, r: DVec2| (q - p).perp_dot(r - p);
    if j == i + 1 || (i == 0 && j == n - 1) {
        // Neighbours share one corner: they meet elsewhere only if they fold back on
        // each other along one line.
        let (shared, u, v) = if j == i + 1 { (b, a, d) } else { (a, b, c) };
        return orient(u, shared, v) == 0.0 && (u - shared).dot(v - shared) > 0.0;
    }
    let on = |p: DVec2, q: DVec2, r: DVec2| {
        orient(p, q, r) == 0.0 && r.cmpge(p.min(q)).all() && r.cmple(p.max(q)).all()
    };
    let (o1, o2, o3, o4) = (
        orient(a, b, c),
        orient(a, b, d),
        orient(c, d, a),
        orient(c, d, b),
    );
    (o1 * o2 < 0.0 && o3 * o4 < 0.0) || on(a, b, c) || on(a, b, d) || on(c, d, a) || on(c, d, b)
}

impl Shape<DVec2> for Polygon {
    /// The distance to the nearest edge, negative where the pseudo-normal of its nearest
    /// feature points away from the point.
    fn signed_distance(&self, p: DVec2) -> f64 {
        let n = self.points.len();
        let (d2, (q, i, feature)) = self.hierarchy.nearest(p, |i| {
            let (a, b) = (self.points[i], self.points[(i + 1) % n]);
            let ab = b - a;
            let t = ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
            let (q, feature) = if t <= 0.0 {
                (a, Feature::Corner(0))
            } else if t >= 1.0 {
                (b, Feature::Corner(1))
            } else {
                (a + ab * t, Feature::Edge)
            };
            ((p - q).length_squared(), (q, i, feature))
        });
        let normal = match feature {
            Feature::Edge => self.edge_normals[i],
            Feature::Corner(k) => self.corner_normals[(i + k) % n],
        };
        let d = d2.sqrt();
        if (p - q).dot(normal) < 0.0 { -d } else { d }
    }

    fn bounds(&self) -> Aabb<DVec2> {
        self.hierarchy.bounds()
    }
}

/// A [`Polygon`] drawn in the (x, z) plane (its first coordinate x, its second z) and
/// swept along y from `y_min` to `y_max`: a prism, as a 3D [`Shape`]. Its signed
/// distance is exact: that of the polygon and that of the slab combined as for a box.
///
/// ```
/// use mps::glam::{DVec2, DVec3};
/// use mps::scene::geometry::Shape;
/// use mps::scene::polygon::{Extruded, Polygon};
///
/// // A 1:20 beach across a flume 0.5 m wide.
/// let profile = Polygon::profile(vec![DVec2::new(0.0, 0.0), DVec2::new(2.0, 0.1)], -0.05)?;
/// let beach = Extruded { section: profile, y_min: 0.0, y_max: 0.5 };
/// assert!(beach.signed_distance(DVec3::new(1.0, 0.25, 0.0)) < 0.0);
/// assert!(beach.signed_distance(DVec3::new(1.0, 0.6, 0.0)) > 0.0);
/// # Ok::<(), mps::scene::polygon::PolygonError>(())
/// ```
#[derive(Clone, Debug)]
pub struct Extruded {
    /// The cross-section, in (x, z).
    pub section: Polygon,
    /// The span's lower end along y (m).
    pub y_min: f64,
    /// Its upper end (m).
    pub y_max: f64,
}

impl Shape<DVec3> for Extruded {
    fn signed_distance(&self, p: DVec3) -> f64 {
        let across = self.section.signed_distance(DVec2::new(p.x, p.z));
        let along = (p.y - 0.5 * (self.y_min + self.y_max)).abs() - 0.5 * (self.y_max - self.y_min);
        let outside = DVec2::new(across.max(0.0), along.max(0.0)).length();
        outside + across.max(along).min(0.0)
    }

    fn bounds(&self) -> Aabb<DVec3> {
        let b = self.section.bounds();
        Aabb::new(
            DVec3::new(b.min.x, self.y_min, b.min.y),
            DVec3::new(b.max.x, self.y_max, b.max.y),
        )
    }

    /// The span finite and of positive length.
    fn validate(&self) -> Result<(), ShapeError> {
        for (field, value) in [("y_min", self.y_min), ("y_max", self.y_max)] {
            if !value.is_finite() {
                return Err(ShapeError::InvalidField {
                    field,
                    value,
                    expected: "finite",
                });
            }
        }
        if self.y_max <= self.y_min {
            return Err(ShapeError::InvalidField {
                field: "y_max",
                value: self.y_max,
                expected: "above y_min",
            });
        }
        Ok(())
    }
}
