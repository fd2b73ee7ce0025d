//! Filling a scene's shapes with particles on the lattice o + (i + ½) l₀.
//!
//! Boundary solids get wall particles (the layer nearest the wetted surface, in the
//! pressure system) backed by dummy particles (number density only), as many layers as
//! the largest support radius needs. Fluid shapes get fluid particles; fluid that would
//! overlap a solid is removed or rejected, as the user chooses.
//!
//! Every lattice point has one owner. A solid owns the points inside it and those less
//! than half a spacing outside it (sd < l₀/2), the fluid the points inside a fluid shape
//! that no solid owns. So the last fluid particle and the first wall particle are always
//! one spacing apart, wherever a wall's surface falls between lattice points; the fluid
//! fills exactly the region the wall layer bounds; and a fluid particle at rest stands at
//! least l₀/2 clear of the solid's surface, so the no-penetration guard leaves still water
//! alone. The price is a bias to the fluid side: the wall layer's effective surface (l₀/2
//! in front of it) lies between the shape's surface (when that falls half-way between
//! lattice planes) and up to one spacing in front of it (when it falls just beyond a
//! plane). [`SimulationBuilder::lattice_origin`](crate::SimulationBuilder::lattice_origin)
//! moves the lattice, and the scene report says where each surface landed.
//! Fluid points owned by a solid only for being within l₀/2 of it (water filled up to a
//! wall that lies off the lattice) are not an overlap; fluid inside a solid is.

use crate::dynamics::motion::SharedMotion;
use crate::dynamics::{Floating, Kinematics};
use crate::error::BuildError;
use crate::scene::geometry::{Aabb, FillFrame, Lattice, Shape, ShapeError};
use crate::space::{Vector, stencil};
use std::collections::HashSet;

/// What to do with fluid particles that would overlap a solid.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum FluidOverlap {
    /// Reject the scene with an error naming the solid.
    #[default]
    Reject,
    /// Remove the overlapping fluid particles; the count is reported by
    /// [`Simulation::removed_fluid`](crate::Simulation::removed_fluid).
    Remove,
}

/// How a solid of the scene moves.
pub(crate) enum Movement<V: Vector> {
    /// It stands still.
    Fixed,
    /// Its motion is prescribed; `start` is where the motion puts it at t = 0, where the
    /// scene is filled.
    Prescribed {
        motion: SharedMotion<V>,
        start: Kinematics<V>,
    },
    /// It floats, weighing what this says; it starts at rest where it is built.
    Floating(Floating<V>),
}

/// A solid of the scene: an unnamed boundary or a named obstacle, fixed or moving.
pub(crate) struct Solid<V: Vector> {
    pub name: String,
    /// The shape as built (for a moving solid: before its motion places it).
    pub shape: Box<dyn Shape<V>>,
    pub obstacle: bool,
    pub movement: Movement<V>,
}

impl<V: Vector> Solid<V> {
    /// The solid where it is at t = 0, where the scene is filled.
    pub fn placed(&self) -> Placed<'_, V> {
        Placed {
            shape: self.shape.as_ref(),
            pose: match &self.movement {
                Movement::Prescribed { start, .. } => Some(*start),
                Movement::Fixed | Movement::Floating(_) => None,
            },
        }
    }
}

/// A shape where a rigid pose puts it (the shape itself when there is none).
pub(crate) struct Placed<'a, V: Vector> {
    shape: &'a dyn Shape<V>,
    pose: Option<Kinematics<V>>,
}

impl<V: Vector> Placed<'_, V> {
    fn local(&self, p: V) -> V {
        self.pose.as_ref().map_or(p, |k| k.locate(p))
    }

    /// The scene point of the shape's point `q` (its own frame, as built).
    fn place(&self, q: V) -> V {
        self.pose.as_ref().map_or(q, |k| k.place(q))
    }
}

/// A shape seen from a fill frame: sd(q) is the shape's at the frame's point q.
struct Framed<'a, V: Vector> {
    shape: &'a dyn Shape<V>,
    frame: FillFrame<V>,
}

impl<V: Vector> Shape<V> for Framed<'_, V> {
    fn signed_distance(&self, q: V) -> f64 {
        self.shape.signed_distance(self.frame.to_scene(q))
    }
    fn bounds(&self) -> Aabb<V> {
        self.shape.bounds().mapped(|p| self.frame.to_frame(p))
    }
}

/// The error for a shape named `name` whose signed distance is NaN at `position`.
fn nan_distance<V: Vector>(name: &str, position: V) -> BuildError {
    BuildError::InvalidShape {
        name: name.to_string(),
        reason: ShapeError::NanDistance {
            position: position.to_vec(),
        },
    }
}

/// Where a solid's boundary particles may sit (lattice points with sd < `below`, in
/// the scene at t = 0), and the scene directions of the lattice's axes eₐ: the scene's
/// lattice, or the lattice turned with the solid's fill `frame`. An error where the
/// solid's signed distance is NaN at a lattice point of its bounds.
fn boundary_candidates<V: Vector>(
    solid: &Solid<V>,
    frame: Option<FillFrame<V>>,
    lattice: &Lattice<V>,
    below: f64,
) -> Result<(Vec<V>, [V; 3]), BuildError> {
    let l0 = lattice.spacing;
    let placed = solid.placed();
    match frame {
        None => Ok((
            lattice
                .points_where_finite(&placed, l0, below)
                .map_err(|p| nan_distance(&solid.name, p))?,
            [0, 1, 2].map(|a| if a < V::DIM { V::unit(a) } else { V::ZERO }),
        )),
        Some(frame) => {
            let to_scene = |q: V| placed.place(frame.to_scene(q));
            let local = Framed {
                shape: solid.shape.as_ref(),
                frame,
            };
            let points = lattice
                .points_where_finite(&local, l0, below)
                .map_err(|q| nan_distance(&solid.name, to_scene(q)))?
                .into_iter()
                .map(to_scene)
                .collect();
            let origin = to_scene(V::ZERO);
            let axes = [0, 1, 2].map(|a| {
                if a < V::DIM {
                    to_scene(V::unit(a)) - origin
                } else {
                    V::ZERO
                }
            });
            Ok((points, axes))
        }
    }
}

impl<V: Vector> Shape<V> for Placed<'_, V> {
    fn signed_distance(&self, p: V) -> f64 {
        self.shape.signed_distance(self.local(p))
    }
    fn wet_distance(&self, p: V) -> f64 {
        self.shape.wet_distance(self.local(p))
    }
    /// The box around the placed corners of the shape's bounds.
    fn bounds(&self) -> Aabb<V> {
        let b = self.shape.bounds();
        match &self.pose {
            None => b,
            Some(k) => b.mapped(|q| k.place(q)),
        }
    }
}

/// The wall particles of one obstacle and the outward lattice faces they carry.
#[derive(Clone, Debug, Default)]
pub(crate) struct ObstacleParticles<V: Vector> {
    /// (particle index, area vector): the force of pressure P on the obstacle through the
    /// particle is P · area; the area vector sums −s eₐ l₀^(d−1) over the lattice
    /// directions s eₐ in which the next lattice point is outside every solid.
    pub faces: Vec<(u32, V)>,
}

impl<V: Vector> ObstacleParticles<V> {
    /// Renumbers the faces after `removed` fluid particles (which precede every wall
    /// particle) left the run.
    pub fn shift(&mut self, removed: usize) {
        for (i, _) in &mut self.faces {
            *i -= removed as u32;
        }
    }
}

/// Particles ordered fluid, wall, dummy.
pub(crate) struct Filled<V: Vector> {
    pub positions: Vec<V>,
    pub fluid: usize,
    pub wall: usize,
    pub obstacles: Vec<ObstacleParticles<V>>,
    pub removed_fluid: usize,
    /// The solid each boundary particle belongs to (index `fluid + k` owned by
    /// `owners[k]`).
    pub owners: Vec<usize>,
    /// The report of where the shapes landed on the lattice.
    pub report: SceneReport<V>,
}

/// Where a scene's shapes landed on the lattice, from
/// [`Simulation::scene_report`](crate::Simulation::scene_report): the volume each fluid's
/// particles represent, and how far each solid's wall layer puts its effective surface
/// from the shape's surface. Use it to place probes and sensors where the simulated water
/// and walls are, not only where the shapes say. Its `Display` prints one line per shape.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct SceneReport<V: Vector> {
    /// The lattice the shapes were filled on.
    pub lattice: Lattice<V>,
    /// One entry per fluid shape, in the order they were added.
    pub fluids: Vec<FluidReport<V>>,
    /// One entry per solid (boundaries and obstacles), in the order they were added.
    pub solids: Vec<SolidReport>,
}

/// The particles of one fluid shape.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct FluidReport<V: Vector> {
    /// "fluid 0", "fluid 1", … in the order the shapes were added.
    pub name: String,
    /// Particles filled (a point inside two fluid shapes counts for the first).
    pub particles: usize,
    /// The particles' bounds grown by l₀/2: the volume they represent. Its vertical size
    /// is the water depth as filled (`None` for a shape that got no particle).
    pub extent: Option<Aabb<V>>,
}

/// The boundary particles of one solid.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct SolidReport {
    /// "boundary 0", … or the obstacle's name.
    pub name: String,
    /// Wall particles (the layer nearest the wetted surface).
    pub wall_particles: usize,
    /// Dummy particles behind them.
    pub dummy_particles: usize,
    /// The least and the largest distance (m) by which the wall layer's effective surface
    /// (l₀/2 in front of each wall particle) stands in front of the shape's surface, on
    /// the fluid side: 0 where the surface lies half-way between lattice planes, less
    /// than l₀ elsewhere; a wall particle at a convex corner lies farther from the surface
    /// and gives down to −(√d − 1) l₀/2 (`None` for a solid without wall particles).
    pub surface_shift: Option<(f64, f64)>,
}

impl<V: Vector> std::fmt::Display for SceneReport<V> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "lattice: spacing {} m, origin {:?}",
            self.lattice.spacing,
            self.lattice.origin.to_vec()
        )?;
        for r in &self.fluids {
            match r.extent {
                Some(e) => writeln!(
                    f,
                    "{}: {} particles over {:?}..{:?} (depth {:.6} m)",
                    r.name,
                    r.particles,
                    e.min.to_vec(),
                    e.max.to_vec(),
                    e.size().vertical()
                )?,
                None => writeln!(f, "{}: no particle", r.name)?,
            }
        }
        for r in &self.solids {
            write!(
                f,
                "{}: {} wall and {} dummy particles",
                r.name, r.wall_particles, r.dummy_particles
            )?;
            match r.surface_shift {
                Some((lo, hi)) => writeln!(
                    f,
                    "; effective surface {lo:.6}..{hi:.6} m in front of the shape's"
                )?,
                None => writeln!(f)?,
            }
        }
        Ok(())
    }
}

/// The signed distance from `p` to the nearest solid, each where it stands at t = 0
/// (negative inside one).
pub(crate) fn solid_distance<V: Vector>(solids: &[Solid<V>], p: V) -> f64 {
    solids
        .iter()
        .map(|s| s.placed().signed_distance(p))
        .fold(f64::INFINITY, f64::min)
}

/// Half a spacing, less a round-off margin: a lattice point with sd < `owned(l0)` belongs
/// to the solid (see the module documentation). A surface exactly half-way between two
/// lattice planes leaves the outer point to the fluid.
pub(crate) fn owned(l0: f64) -> f64 {
    0.5 * l0 * (1.0 - 1e-6)
}

/// An error when a floating solid overlaps another solid where the scene is built: a
/// lattice point (of the floating solid's fill frame) inside both, deeper than round-off;
/// the deepest such point is reported. Prescribed solids may overlap standing ones (a
/// gate sliding in a slot of the walls).
fn reject_floating_overlaps<V: Vector>(
    solids: &[Solid<V>],
    lattice: &Lattice<V>,
) -> Result<(), BuildError> {
    let inside = -1e-6 * lattice.spacing;
    let mut deepest: Option<(f64, usize, usize, V)> = None;
    for (k, s) in solids.iter().enumerate() {
        if !matches!(s.movement, Movement::Floating(_)) {
            continue;
        }
        let placed = s.placed();
        let (points, _) = boundary_candidates(s, s.shape.fill_frame(), lattice, inside)?;
        for p in points {
            let own = placed.signed_distance(p);
            for (j, o) in solids.iter().enumerate().filter(|&(j, _)| j != k) {
                let depth = own.max(o.placed().signed_distance(p));
                if depth < inside && deepest.is_none_or(|d| -depth > d.0) {
                    deepest = Some((-depth, k, j, p));
                }
            }
        }
    }
    match deepest {
        None => Ok(()),
        Some((depth, k, j, p)) => Err(BuildError::BodyOverlapsSolid {
            body: solids[k].name.clone(),
            solid: solids[j].name.clone(),
            depth,
            position: p.to_vec(),
        }),
    }
}

pub(crate) fn fill<V: Vector>(
    fluids: &[&dyn Shape<V>],
    solids: &[Solid<V>],
    lattice: Lattice<V>,
    layers: usize,
    overlap: FluidOverlap,
) -> Result<Filled<V>, BuildError> {
    let l0 = lattice.spacing;
    let own = owned(l0);
    let depth = layers as f64 * l0;
    let sd_union = |p: V| solid_distance(solids, p);
    let wet_union = |p: V| {
        solids
            .iter()
            .map(|s| s.placed().wet_distance(p))
            .fold(f64::INFINITY, f64::min)
    };

    // Boundary particles: each lattice point the solids own (sd < l₀/2) goes to the first
    // solid that holds it, down to `layers` spacings below the wetted surface. The wall
    // layer is one point thick wherever the surface lies: the points with a wet distance
    // in (l₀/2 − l₀, l₀/2), and the deeper ones within l₀ of the surface (corners, edges,
    // slopes) when one of their 3ᵈ − 1 lattice neighbours on the wetted side (larger wet
    // distance) is owned by no solid.
    let neighbours: Vec<V> = stencil::<V>(1)
        .into_iter()
        .filter(|o| o.iter().any(|&c| c != 0))
        .map(|o| V::from_fn(|k| o[k] as f64 * l0))
        .collect();
    let faces_fluid = |p: V, wet: f64, axes: &[V; 3]| {
        neighbours.iter().any(|&o| {
            let step = (0..V::DIM).fold(V::ZERO, |acc, a| acc + axes[a] * o.get(a));
            sd_union(p + step) >= own && wet_union(p + step) > wet
        })
    };
    reject_floating_overlaps(solids, &lattice)?;
    let mut seen = HashSet::new();
    let (mut walls, mut dummies) = (Vec::new(), Vec::new());
    let mut solid_axes = Vec::with_capacity(solids.len());
    for (owner, s) in solids.iter().enumerate() {
        let frame = s.shape.fill_frame();
        let turned = frame.is_some();
        let (points, axes) = boundary_candidates(s, frame, &lattice, own)?;
        solid_axes.push(axes);
        for p in points {
            let wet = wet_union(p);
            if wet <= -depth {
                continue;
            }
            if turned {
                // Off the scene's lattice: left out where another solid owns the space,
                // so that its lattice particles and these keep l₀ apart.
                let other_owns = solids
                    .iter()
                    .enumerate()
                    .any(|(k, o)| k != owner && o.placed().signed_distance(p) < own);
                if other_owns {
                    continue;
                }
            } else if !seen.insert(lattice.index(p)) {
                continue;
            }
            if wet > own - l0 || (wet > -l0 && faces_fluid(p, wet, &axes)) {
                walls.push((p, owner));
            } else {
                dummies.push((p, owner));
            }
        }
    }

    // Fluid particles.
    let mut fluid = Vec::new();
    let mut fluid_keys = HashSet::new();
    let mut removed = 0;
    let mut first_overlap: Option<(V, usize)> = None;
    let mut fluid_reports = Vec::with_capacity(fluids.len());
    for (k, f) in fluids.iter().enumerate() {
        let first = fluid.len();
        let points = lattice
            .points_where_finite(*f, 0.0, 0.0)
            .map_err(|p| nan_distance(&format!("fluid {k}"), p))?;
        for p in points {
            if !fluid_keys.insert(lattice.index(p)) {
                continue;
            }
            let sd = sd_union(p);
            if sd < 0.0 {
                removed += 1;
                if first_overlap.is_none() {
                    let hit = solids
                        .iter()
                        .position(|s| s.placed().signed_distance(p) < 0.0)
                        .unwrap_or(0);
                    first_overlap = Some((p, hit));
                }
                continue;
            }
            if sd < own {
                // Within half a spacing of a solid: the solid owns the point.
                continue;
            }
            fluid.push(p);
        }
        let mine: &[V] = &fluid[first..];
        let extent = mine.first().map(|&p0| {
            let b = mine.iter().fold(Aabb::new(p0, p0), |b, &q| {
                Aabb::new(b.min.min(q), b.max.max(q))
            });
            b.grown(0.5 * l0)
        });
        fluid_reports.push(FluidReport {
            name: format!("fluid {k}"),
            particles: mine.len(),
            extent,
        });
    }
    if let (FluidOverlap::Reject, Some((p, hit))) = (overlap, first_overlap) {
        let s = &solids[hit];
        if s.obstacle {
            let count = fluids
                .iter()
                .flat_map(|f| lattice.points_where(*f, 0.0, 0.0))
                .filter(|q| s.placed().signed_distance(*q) < 0.0)
                .count();
            return Err(BuildError::ObstacleContainsFluid {
                name: s.name.clone(),
                count,
            });
        }
        return Err(BuildError::FluidOverlapsSolid {
            count: removed,
            solid: s.name.clone(),
            first: p.to_vec(),
        });
    }

    // Obstacle faces.
    let mut obstacles: Vec<ObstacleParticles<V>> = solids
        .iter()
        .filter(|s| s.obstacle)
        .map(|_| ObstacleParticles::default())
        .collect();
    let obstacle_slot: Vec<Option<usize>> = solids
        .iter()
        .scan(0usize, |next, s| {
            Some(s.obstacle.then(|| {
                *next += 1;
                *next - 1
            }))
        })
        .collect();
    let face = l0.powi(V::DIM as i32 - 1);
    // A face opens onto a lattice point that no solid keeping its place relative to the
    // obstacle owns: for a standing obstacle, no standing solid (a moving one may leave
    // the point); for a moving or floating one, not the obstacle itself, so that a face
    // against whatever it touches at t = 0 (a box resting on the floor) reads the water
    // that reaches it once it moves off. A face with no water in front reads nothing.
    let sd_standing = |p: V| {
        solids
            .iter()
            .filter(|s| matches!(s.movement, Movement::Fixed))
            .map(|s| s.placed().signed_distance(p))
            .fold(f64::INFINITY, f64::min)
    };
    for (w, &(p, owner)) in walls.iter().enumerate() {
        let Some(slot) = obstacle_slot[owner] else {
            continue;
        };
        let solid = &solids[owner];
        let open = |q: V| match solid.movement {
            Movement::Fixed => sd_standing(q) >= own,
            _ => solid.placed().signed_distance(q) >= own,
        };
        let axes = &solid_axes[owner];
        let mut area = V::ZERO;
        for axis in axes.iter().take(V::DIM) {
            for s in [-1.0, 1.0] {
                if open(p + *axis * (s * l0)) {
                    area -= *axis * (s * face);
                }
            }
        }
        if area != V::ZERO {
            obstacles[slot].faces.push(((fluid.len() + w) as u32, area));
        }
    }

    let solid_reports = solids
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let shifts = walls
                .iter()
                .filter(|w| w.1 == k)
                .map(|w| s.placed().signed_distance(w.0) + 0.5 * l0);
            let surface_shift = shifts.fold(None, |acc: Option<(f64, f64)>, d| {
                Some(acc.map_or((d, d), |(lo, hi)| (lo.min(d), hi.max(d))))
            });
            SolidReport {
                name: s.name.clone(),
                wall_particles: walls.iter().filter(|w| w.1 == k).count(),
                dummy_particles: dummies.iter().filter(|d| d.1 == k).count(),
                surface_shift,
            }
        })
        .collect();
    let (nf, nw) = (fluid.len(), walls.len());
    let owners = walls.iter().chain(&dummies).map(|w| w.1).collect();
    let mut positions = fluid;
    positions.extend(walls.into_iter().map(|(p, _)| p));
    positions.extend(dummies.into_iter().map(|(p, _)| p));
    Ok(Filled {
        positions,
        fluid: nf,
        wall: nw,
        obstacles,
        removed_fluid: removed,
        owners,
        report: SceneReport {
            lattice,
            fluids: fluid_reports,
            solids: solid_reports,
        },
    })
}
