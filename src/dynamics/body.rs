//! The moving bodies of a run: which particles each one carries, and where they are at
//! a given time.

use crate::dynamics::contact;
use crate::dynamics::floating::{FloatingState, VALUES};
use crate::dynamics::motion::{Kinematics, RigidAcceleration, SharedMotion};
use crate::scene::obstacle::Obstacle;
use crate::scene::penetration::Solids;
use crate::space::Vector;

/// One solid with a prescribed motion: its wall and dummy particles move rigidly with it.
pub(crate) struct MovingBody<V: Vector> {
    pub name: String,
    /// Its index among the scene's solids (for the guard's signed distance).
    pub solid: usize,
    /// Its index among the obstacles, when its force is measured.
    pub obstacle: Option<usize>,
    pub drive: Drive<V>,
    /// Its particles' indices (wall and dummy particles; they follow the fluid).
    pub particles: Vec<u32>,
    /// Where each of them is on the body as built.
    pub reference: Vec<V>,
    /// Each obstacle face's area vector on the body as built (turned with the body).
    pub faces: Vec<V>,
    /// The time, the centre's velocity and the angular velocity of the last placement (a
    /// prescribed body's acceleration over a step is the change of its velocities since
    /// then).
    pub last: Option<(f64, V, [f64; 3])>,
}

/// What moves a body: a prescribed motion, or the fluid and gravity.
pub(crate) enum Drive<V: Vector> {
    Prescribed(SharedMotion<V>),
    Floating(Box<FloatingState<V>>),
}

impl<V: Vector> Drive<V> {
    /// Where the body is at `t` (a floating body: where its state says, whatever `t`).
    pub fn kinematics(&self, t: f64) -> Kinematics<V> {
        match self {
            Self::Prescribed(m) => m.kinematics(t),
            Self::Floating(s) => s.kinematics(),
        }
    }
}

/// How far from orthonormal a motion's rotation may be (|RᵀR − I|, entry by entry):
/// round-off and a rotation integrated over many steps stay far below it, a scaling by
/// 1.001 does not.
pub(crate) const RIGID: f64 = 1e-6;

/// Why the bodies could not be placed at a time: the body's name and what went wrong.
pub(crate) enum PlaceError {
    /// The motion gave a value that is not finite.
    NonFinite { body: String },
    /// The motion's rotation is not orthonormal (to [`RIGID`]): it would scale or shear
    /// the body; `error` is the largest entry of |RᵀR − I|.
    NotRigid { body: String, error: f64 },
    /// A particle of the body left the domain.
    LeftDomain { body: String, position: Vec<f64> },
}

/// The moving bodies of a scene (empty when every solid stands still).
#[derive(Default)]
pub(crate) struct Bodies<V: Vector> {
    pub list: Vec<MovingBody<V>>,
    /// The fastest body particle at the last placement (m/s), for the Courant limit.
    pub max_speed: f64,
    /// Which body that was.
    pub fastest: usize,
    /// The farthest a body particle moved from where the placement before put it (m): a
    /// motion that jumps between two placements moves its particles farther than its
    /// velocity says.
    pub max_jump: f64,
    /// Which body that was.
    pub farthest: usize,
    /// How many of the bodies float.
    pub floating: usize,
    /// The Coulomb friction coefficient μ of the floating bodies' contacts.
    pub friction: f64,
    /// The obstacle index of each solid that is a named obstacle (`None` for a boundary).
    pub obstacle_of: Vec<Option<usize>>,
}

impl<V: Vector> Bodies<V> {
    /// Whether the scene has no moving body (then nothing here runs).
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// Puts every body's particles where its motion says at time `t`, with the body's
    /// velocity at each; updates the guard's pose of each body and the obstacle faces of
    /// turning bodies. `inside` tells whether a point is in the domain.
    pub fn place(
        &mut self,
        t: f64,
        positions: &mut [V],
        velocities: &mut [V],
        solids: &mut Solids<V>,
        obstacles: &mut [Obstacle<V>],
        inside: impl Fn(V) -> bool,
    ) -> Result<(), PlaceError> {
        let (mut vmax, mut jump): (f64, f64) = (0.0, 0.0);
        (self.fastest, self.farthest) = (0, 0);
        for (k, b) in self.list.iter_mut().enumerate() {
            let kin: Kinematics<V> = b.drive.kinematics(t);
            if kin.first_non_finite().is_some() {
                return Err(PlaceError::NonFinite {
                    body: b.name.clone(),
                });
            }
            let error = kin.rotation_error();
            if error > RIGID {
                return Err(PlaceError::NotRigid {
                    body: b.name.clone(),
                    error,
                });
            }
            let (mut speed, mut moved): (f64, f64) = (0.0, 0.0);
            for (&i, &p) in b.particles.iter().zip(&b.reference) {
                let q = kin.place(p);
                if !inside(q) {
                    return Err(PlaceError::LeftDomain {
                        body: b.name.clone(),
                        position: q.to_vec(),
                    });
                }
                let u = kin.velocity_at(q);
                speed = speed.max(u.length());
                moved = moved.max((q - positions[i as usize]).length());
                positions[i as usize] = q;
                velocities[i as usize] = u;
            }
            if speed > vmax {
                vmax = speed;
                self.fastest = k;
            }
            if moved > jump {
                jump = moved;
                self.farthest = k;
            }
            solids.poses[b.solid] = Some(kin);
            // Its faces turn with it (unchanged, to the bit, by a pure translation).
            if let Some(o) = b.obstacle {
                for (face, &area) in obstacles[o].particles.faces.iter_mut().zip(&b.faces) {
                    face.1 = kin.rotate(area);
                }
                // A prescribed obstacle's face pressure subtracts the acceleration of
                // each face's point (Adami et al. 2012, eq. 27 for a moving wall): the
                // centre's and the angular acceleration are the means over the step,
                // (v(t) − v(t₀))/(t − t₀) and (ω(t) − ω(t₀))/(t − t₀), the centripetal
                // part from ω(t); placing it back in time (a failed step undone) keeps
                // the acceleration and only moves the reference.
                if matches!(b.drive, Drive::Prescribed(_)) {
                    let w = kin.angular_velocity;
                    if let Some((t0, v0, w0)) = b.last
                        && t > t0
                    {
                        let rate = 1.0 / (t - t0);
                        obstacles[o].acceleration = RigidAcceleration {
                            linear: (kin.velocity - v0) * rate,
                            angular: std::array::from_fn(|k| (w[k] - w0[k]) * rate),
                            angular_velocity: w,
                            center: kin.center + kin.displacement,
                        };
                    }
                    b.last = Some((t, kin.velocity, w));
                }
            }
        }
        (self.max_speed, self.max_jump) = (vmax, jump);
        Ok(())
    }

    /// The first prescribed body whose particles in a checkpoint (`positions`, made at
    /// `time` with `gone` fluid particles fewer than the scene built) are not where its
    /// motion puts them then, with how far off the farthest is: the checkpoint was made
    /// with another motion. A motion is a function, so this is how a resumed run sees
    /// that it changed; the same motion places them to the bit, and l₀ × 1e-9 is
    /// allowed.
    pub fn misplaced(
        &self,
        positions: &[V],
        gone: usize,
        time: f64,
        l0: f64,
    ) -> Option<(String, f64)> {
        self.list.iter().find_map(|b| {
            let Drive::Prescribed(motion) = &b.drive else {
                return None;
            };
            let kin = motion.kinematics(time);
            let off = b
                .particles
                .iter()
                .zip(&b.reference)
                .map(|(&i, &p)| (kin.place(p) - positions[i as usize - gone]).length())
                .fold(0.0, f64::max);
            (off > 1e-9 * l0).then(|| (b.name.clone(), off))
        })
    }

    /// The floating bodies' states, one after the other (for checkpoints).
    pub fn floating_values(&self) -> Vec<f64> {
        self.list
            .iter()
            .filter_map(|b| match &b.drive {
                Drive::Floating(s) => Some(s.to_values()),
                Drive::Prescribed(_) => None,
            })
            .flatten()
            .collect()
    }

    /// Restores the floating bodies' states from [`floating_values`](Self::floating_values);
    /// on a count that does not match, returns the count found.
    pub fn set_floating_values(&mut self, values: &[f64]) -> Result<(), usize> {
        if values.len() != VALUES * self.floating {
            return Err(values.len());
        }
        let mut chunks = values.chunks(VALUES);
        for b in &mut self.list {
            if let Drive::Floating(s) = &mut b.drive {
                let chunk = chunks.next().ok_or(values.len())?;
                if !s.set_values(chunk) {
                    return Err(values.len());
                }
            }
        }
        Ok(())
    }

    /// Stage 10: advances every floating body by `dt` under `gravity` and its obstacle's
    /// force and torque, then resolves its contacts with the other solids and bodies
    /// (`dynamics::contact`); the solids' poses, and the obstacles' pivots and
    /// accelerations, follow. Particles `..wall_end` are fluid and wall particles (a
    /// body's wall layer).
    pub fn advance_floating(
        &mut self,
        dt: f64,
        gravity: V,
        l0: f64,
        wall_end: usize,
        solids: &mut Solids<V>,
        obstacles: &mut [Obstacle<V>],
    ) {
        for b in &mut self.list {
            let (Drive::Floating(s), Some(o)) = (&mut b.drive, b.obstacle) else {
                continue;
            };
            s.advance(dt, obstacles[o].force, obstacles[o].torque, gravity);
            solids.poses[b.solid] = Some(s.kinematics());
        }
        let received = contact::resolve(&mut self.list, solids, wall_end, l0, self.friction, dt);
        for (&o, impulse) in self.obstacle_of.iter().zip(received) {
            if let Some(o) = o {
                obstacles[o].contact = (impulse, dt);
            }
        }
        self.sync_obstacles(obstacles);
    }

    /// Each floating body's obstacle takes its torque about the body's centre of mass
    /// and subtracts the acceleration of each face's point in the face pressure.
    pub fn sync_obstacles(&self, obstacles: &mut [Obstacle<V>]) {
        for b in &self.list {
            if let (Drive::Floating(s), Some(o)) = (&b.drive, b.obstacle) {
                obstacles[o].pivot = Some(s.position());
                obstacles[o].acceleration = RigidAcceleration {
                    linear: s.acceleration,
                    angular: s.angular_acceleration,
                    angular_velocity: s.omega,
                    center: s.position(),
                };
            }
        }
    }

    /// Renumbers the particles after `removed` fluid particles (which precede every wall
    /// particle) left the run.
    pub fn shift(&mut self, removed: usize) {
        for b in &mut self.list {
            for i in &mut b.particles {
                *i -= removed as u32;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::dynamics::Kinematics;
    use crate::geometry::{Aabb, BoxShape};
    use crate::{Parameters, Simulation, TimeStep};
    use approx::assert_relative_eq;
    use glam::DVec2;

    /// A plate that turns with a constant angular acceleration ω̇ about its centre while
    /// the centre accelerates at a: after each step its obstacle's acceleration field is
    /// a + ω̇ × r − ω(t)² r about the centre where it is now (the step's means of a and
    /// ω̇ are exact for velocities linear in t).
    #[test]
    fn a_turning_obstacle_reads_the_acceleration_of_each_point() {
        let (a, w0, dw) = (DVec2::new(0.3, -0.2), 0.5, 2.0);
        let c = DVec2::new(0.6, 0.2);
        let motion = move |t: f64| {
            Kinematics::planar(
                c,
                a * (0.5 * t * t),
                w0 * t + 0.5 * dw * t * t,
                a * t,
                w0 + dw * t,
            )
        };
        let mut sim = Simulation::<DVec2>::builder()
            .parameters(Parameters {
                l0: 0.02,
                time_step: TimeStep::Fixed(2e-3),
                ..Parameters::default()
            })
            .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(0.2, 0.2)))
            .moving_obstacle(
                "plate",
                BoxShape::new(DVec2::new(0.5, 0.18), DVec2::new(0.7, 0.22)),
                motion,
            )
            .domain(Aabb::new(DVec2::new(-0.2, -0.2), DVec2::new(1.0, 0.8)))
            .build()
            .unwrap();
        for _ in 0..5 {
            sim.step().unwrap();
            let t = sim.time();
            let field = sim.obstacle("plate").unwrap().acceleration;
            let (centre, w) = (c + a * (0.5 * t * t), w0 + dw * t);
            for q in [DVec2::new(0.7, 0.25), DVec2::new(0.45, 0.1)] {
                let r = q - centre;
                let expected = a + DVec2::new(-r.y, r.x) * dw - r * (w * w);
                let got = field.at(q);
                assert_relative_eq!(got.x, expected.x, epsilon = 1e-9);
                assert_relative_eq!(got.y, expected.y, epsilon = 1e-9);
            }
        }
    }
}
