//! Filling a scene's shapes with particles on the l₀ lattice (SPEC §5).
//!
//! Boundary solids get wall particles (the layer nearest the wetted surface, in the
//! pressure system) backed by dummy particles (number density only), as many layers as
//! the largest support radius needs. Fluid shapes get fluid particles; fluid that would
//! overlap a solid is removed or rejected, as the user chooses.

use crate::error::BuildError;
use crate::geometry::{Shape, lattice_points_in};
use crate::space::Vector;
use std::collections::HashSet;

/// What to do with fluid particles that would overlap a solid.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FluidOverlap {
    /// Reject the scene with an error naming the solid.
    #[default]
    Reject,
    /// Remove the overlapping fluid particles; the count is reported by
    /// [`Simulation::removed_fluid`](crate::Simulation::removed_fluid).
    Remove,
}

/// A solid of the scene: an unnamed boundary or a named obstacle.
pub(crate) struct Solid<V: Vector> {
    pub name: String,
    pub shape: Box<dyn Shape<V>>,
    pub obstacle: bool,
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
}

fn key<V: Vector>(p: V, l0: f64) -> [i64; 3] {
    let mut k = [0i64; 3];
    for (a, ka) in k.iter_mut().enumerate().take(V::DIM) {
        *ka = (p.get(a) / l0 - 0.5).round() as i64;
    }
    k
}

pub(crate) fn fill<V: Vector>(
    fluids: &[&dyn Shape<V>],
    solids: &[Solid<V>],
    l0: f64,
    layers: usize,
    overlap: FluidOverlap,
) -> Result<Filled<V>, BuildError> {
    let depth = layers as f64 * l0;
    let sd_union = |p: V| {
        solids
            .iter()
            .map(|s| s.shape.signed_distance(p))
            .fold(f64::INFINITY, f64::min)
    };
    let wet_union = |p: V| {
        solids
            .iter()
            .map(|s| s.shape.wet_distance(p))
            .fold(f64::INFINITY, f64::min)
    };

    // Boundary particles: each lattice point goes to the first solid that holds it.
    let mut seen = HashSet::new();
    let (mut walls, mut dummies) = (Vec::new(), Vec::new());
    for (owner, s) in solids.iter().enumerate() {
        for p in lattice_points_in(s.shape.as_ref(), l0, 0.0) {
            let wet = wet_union(p);
            if wet <= -depth || !seen.insert(key(p, l0)) {
                continue;
            }
            if wet > -l0 {
                walls.push((p, owner));
            } else {
                dummies.push(p);
            }
        }
    }

    // Fluid particles.
    let mut fluid = Vec::new();
    let mut fluid_keys = HashSet::new();
    let mut removed = 0;
    let mut first_overlap: Option<(V, usize)> = None;
    let touch = 0.5 * l0 * (1.0 - 1e-6);
    for f in fluids {
        for p in lattice_points_in(*f, l0, 0.0) {
            if !fluid_keys.insert(key(p, l0)) {
                continue;
            }
            if sd_union(p) < touch {
                removed += 1;
                if first_overlap.is_none() {
                    let hit = solids
                        .iter()
                        .position(|s| s.shape.signed_distance(p) < touch)
                        .unwrap_or(0);
                    first_overlap = Some((p, hit));
                }
                continue;
            }
            fluid.push(p);
        }
    }
    if let (FluidOverlap::Reject, Some((p, hit))) = (overlap, first_overlap) {
        let s = &solids[hit];
        if s.obstacle {
            let count = fluids
                .iter()
                .flat_map(|f| lattice_points_in(*f, l0, 0.0))
                .filter(|q| s.shape.signed_distance(*q) < touch)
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
    for (w, &(p, owner)) in walls.iter().enumerate() {
        let Some(slot) = obstacle_slot[owner] else {
            continue;
        };
        let mut area = V::ZERO;
        for a in 0..V::DIM {
            for s in [-1.0, 1.0] {
                if sd_union(p + V::unit(a) * (s * l0)) >= 0.0 {
                    area -= V::unit(a) * (s * face);
                }
            }
        }
        if area != V::ZERO {
            obstacles[slot].faces.push(((fluid.len() + w) as u32, area));
        }
    }

    let (nf, nw) = (fluid.len(), walls.len());
    let mut positions = fluid;
    positions.extend(walls.into_iter().map(|(p, _)| p));
    positions.extend(dummies);
    Ok(Filled {
        positions,
        fluid: nf,
        wall: nw,
        obstacles,
        removed_fluid: removed,
    })
}
