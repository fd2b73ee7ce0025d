//! The simulation builder: parameters, shapes, obstacles, probes and output, validated
//! and filled with particles by `build()`.

use crate::dynamics::body::{PlaceError, RIGID};
use crate::dynamics::floating::{FloatingState, mass_properties};
use crate::dynamics::motion::RigidAcceleration;
use crate::dynamics::{Bodies, Drive, Floating, Motion, MovingBody};
use crate::error::{BuildError, StepError};
use crate::measure::checkpoint::{self, CheckpointError};
use crate::measure::output::{Output, OutputConfig};
use crate::measure::probe::{Probe, ProbeKind};
use crate::operators::free_surface;
use crate::operators::kernel::{Kernel, LatticeConstants, StandardKernel};
use crate::operators::laplacian::{HigherOrderLaplacian, PressureLaplacian};
use crate::operators::neighbors::{CellGrid, NeighborList, StandingSolids};
use crate::pressure::incompressibility::PressureSystem;
use crate::pressure::solver::{ConjugateGradient, LinearSolver};
use crate::scene::geometry::{Aabb, Lattice, Shape, ShapeError};
use crate::scene::obstacle::{Obstacle, Patch};
use crate::scene::penetration::Solids;
use crate::scene::{FluidOverlap, Movement, Solid, fill, owned, solid_distance};
use crate::simulation::hooks::StepHooks;
use crate::simulation::params::{Parameters, SpeedLimit};
use crate::simulation::state::{Config, Particles, Scene, Simulation, Workspace};
use crate::space::Vector;

/// A checkpoint to resume from.
struct Resume {
    path: std::path::PathBuf,
    /// Resume even when the checkpoint's fingerprint differs from the scene's.
    accept_changes: bool,
}

/// Builds a [`Simulation`]: parameters, shapes, obstacles and probes; `build()` validates
/// everything and fills the shapes with particles.
#[must_use]
pub struct SimulationBuilder<V: Vector, K: Kernel = StandardKernel> {
    params: Parameters<V>,
    kernel: K,
    fluids: Vec<(Box<dyn Shape<V>>, V)>,
    solids: Vec<Solid<V>>,
    probes: Vec<Probe<V>>,
    overlap: FluidOverlap,
    domain: Option<Aabb<V>>,
    output: Option<OutputConfig>,
    resume: Option<Resume>,
    solver: Box<dyn LinearSolver>,
    lattice_origin: V,
    hooks: Box<dyn StepHooks<V>>,
    /// Surface patches: (obstacle, patch name, region).
    patches: Vec<(String, String, Aabb<V>)>,
    /// Coulomb friction coefficient μ of the floating bodies' contacts.
    contact_friction: f64,
}

impl<V: Vector, K: Kernel> SimulationBuilder<V, K> {
    /// The linear solver of the pressure equation (default: [`ConjugateGradient`] to a
    /// relative residual of 1e-8 with the [`Multigrid`](crate::Multigrid) preconditioner).
    /// Any [`LinearSolver`] will do, a user's own included; its settings are checked by
    /// `build()`.
    pub fn solver(mut self, solver: impl LinearSolver + 'static) -> Self {
        self.solver = Box::new(solver);
        self
    }
    /// Resumes the state saved by [`Simulation::save_checkpoint`] after building the same
    /// scene; the run then continues bit for bit as if never interrupted, and its output
    /// continues the files in the output folder: the time series keeps its rows up to the
    /// checkpoint and appends after them, the frames keep their numbering and collection.
    /// `build()` fails with [`CheckpointError::Changed`]
    /// when the checkpoint was made with other parameters, another kernel, solver, domain,
    /// obstacles or probes, another weight of a floating body, or another motion of a
    /// prescribed one (its particles in the checkpoint are not where the scene's motion
    /// puts them at the checkpoint's time).
    pub fn resume_from(mut self, path: impl Into<std::path::PathBuf>) -> Self {
        self.resume = Some(Resume {
            path: path.into(),
            accept_changes: false,
        });
        self
    }
    /// Like [`SimulationBuilder::resume_from`], but accepts a checkpoint made with other
    /// parameters or settings (to go on with a smaller Δt, or another solver, from a saved
    /// state). The particle counts must still match.
    pub fn resume_from_changed(mut self, path: impl Into<std::path::PathBuf>) -> Self {
        self.resume = Some(Resume {
            path: path.into(),
            accept_changes: true,
        });
        self
    }
    /// User hooks into the step: a body force per particle, a callback after each stage
    /// (see [`StepHooks`]). The default, `()`, has none.
    pub fn hooks(mut self, hooks: impl StepHooks<V> + 'static) -> Self {
        self.hooks = Box::new(hooks);
        self
    }
    /// Shifts the lattice the shapes are filled on: particles start at o + (i + ½) l₀
    /// (default o = 0). Use it to put a wall's surface, or the water depth, half-way
    /// between lattice planes, where the filling represents it exactly (see
    /// [`Simulation::scene_report`]).
    pub fn lattice_origin(mut self, origin: V) -> Self {
        self.lattice_origin = origin;
        self
    }
    /// Writes a CSV time series and/or ParaView frames (see [`OutputConfig`]).
    pub fn output(mut self, config: OutputConfig) -> Self {
        self.output = Some(config);
        self
    }
    /// Sets every numeric parameter.
    pub fn parameters(mut self, params: Parameters<V>) -> Self {
        self.params = params;
        self
    }
    /// The parameters set so far (to change a few of a ready-made case's).
    pub fn parameters_ref(&self) -> &Parameters<V> {
        &self.params
    }
    /// Uses another weight function.
    pub fn kernel<K2: Kernel>(self, kernel: K2) -> SimulationBuilder<V, K2> {
        SimulationBuilder {
            params: self.params,
            kernel,
            fluids: self.fluids,
            solids: self.solids,
            probes: self.probes,
            overlap: self.overlap,
            domain: self.domain,
            output: self.output,
            resume: self.resume,
            solver: self.solver,
            lattice_origin: self.lattice_origin,
            hooks: self.hooks,
            patches: self.patches,
            contact_friction: self.contact_friction,
        }
    }
    /// Adds fluid filling `shape`, at rest.
    pub fn fluid(self, shape: impl Shape<V> + 'static) -> Self {
        self.fluid_moving(shape, V::ZERO)
    }
    /// Adds fluid filling `shape` with initial velocity `velocity`.
    pub fn fluid_moving(mut self, shape: impl Shape<V> + 'static, velocity: V) -> Self {
        self.fluids.push((Box::new(shape), velocity));
        self
    }
    /// Adds a fixed boundary solid (walls, floor, tank).
    pub fn boundary(self, shape: impl Shape<V> + 'static) -> Self {
        self.solid(None, Box::new(shape), Movement::Fixed)
    }
    /// Adds a named obstacle: a fixed solid whose pressure force is measured every step.
    pub fn obstacle(self, name: impl Into<String>, shape: impl Shape<V> + 'static) -> Self {
        self.solid(Some(name.into()), Box::new(shape), Movement::Fixed)
    }
    /// Adds a boundary solid that moves as `motion` prescribes (a piston wave maker, a
    /// gate). `shape` is the solid as built; at time t its particles are where
    /// [`Motion::kinematics`] puts them, and they carry its velocity into the viscous
    /// wall, the collision correction, the source term and the no-penetration guard.
    /// The scene is filled with the solid at its place at t = 0. Give the builder a
    /// [`domain`](Self::domain) that holds the solid's whole path: a solid particle that
    /// leaves the domain is [`StepError::BodyLeftDomain`]. The body's speed enters the
    /// Courant limit of Δt; a body that would move more than l₀ in one step, by its
    /// speed or by a jump of its motion's position, is [`StepError::BodyTooFast`].
    pub fn moving_boundary(
        self,
        shape: impl Shape<V> + 'static,
        motion: impl Motion<V> + 'static,
    ) -> Self {
        self.solid(None, Box::new(shape), prescribed(motion))
    }
    /// Adds a named floating body: an obstacle that moves under gravity and the fluid's
    /// pressure force and torque (3 degrees of freedom in 2D, 6 in 3D), weighing what
    /// `floating` says, starting at rest where `shape` is. Where it meets another solid
    /// or another floating body, impulses at the contact points stop the surfaces'
    /// approach (turning the body where they act off its centre) and the deepest overlap
    /// is moved out along the other solid's normal (see [`dynamics`](crate::dynamics)
    /// for the scheme); each named obstacle reports the impulse its contacts took
    /// ([`Obstacle::contact_impulse`](crate::Obstacle::contact_impulse)). Give the
    /// builder a [`domain`](Self::domain) that holds its path.
    /// Its faces are its own: a face it turns to another solid when the scene is built
    /// (a box resting on a dry floor) reads the water that gets in front of it, so the
    /// water that reaches such a body lifts it (`tests/floating.rs`,
    /// `a_box_on_a_dry_floor_is_lifted_by_the_water_that_reaches_it`). A body built
    /// into another solid (a lattice point inside both) is
    /// [`BuildError::BodyOverlapsSolid`].
    pub fn floating(
        self,
        name: impl Into<String>,
        shape: impl Shape<V> + 'static,
        floating: Floating<V>,
    ) -> Self {
        self.solid(
            Some(name.into()),
            Box::new(shape),
            Movement::Floating(floating),
        )
    }
    /// The Coulomb friction coefficient μ of the floating bodies' contacts with the other
    /// solids and with each other (default 0: frictionless). A contact's tangential
    /// impulse stops its sliding while it needs at most μ times the normal impulse, and
    /// is μ times it while the contact slides (`dynamics::contact`). `build()` rejects a
    /// value that is negative or not finite.
    pub fn contact_friction(mut self, mu: f64) -> Self {
        self.contact_friction = mu;
        self
    }
    /// Adds a named patch of obstacle `obstacle`'s surface: the wetted faces of its wall
    /// particles inside `region` (a face of a column, a band of a wall), whose force
    /// [`Obstacle::patch_force`] reports beside the net force. `build()` rejects a patch
    /// of an unknown obstacle, a repeated patch name, or a region holding none of the
    /// obstacle's wetted faces ([`BuildError::InvalidPatch`]).
    pub fn patch(
        mut self,
        obstacle: impl Into<String>,
        name: impl Into<String>,
        region: Aabb<V>,
    ) -> Self {
        self.patches.push((obstacle.into(), name.into(), region));
        self
    }

    /// Adds a named obstacle that moves as `motion` prescribes, its pressure force
    /// measured every step (see [`moving_boundary`](Self::moving_boundary) for how a
    /// solid moves). Its face pressure is extrapolated from the fluid with g less the
    /// acceleration of the obstacle's point at each face: the centre's and the angular
    /// acceleration are the changes of the motion's velocities over each step, the
    /// centripetal part follows from its angular velocity.
    pub fn moving_obstacle(
        self,
        name: impl Into<String>,
        shape: impl Shape<V> + 'static,
        motion: impl Motion<V> + 'static,
    ) -> Self {
        self.solid(Some(name.into()), Box::new(shape), prescribed(motion))
    }
    /// Adds a solid: a named obstacle, or (without a name) the next boundary, named
    /// `boundary k` in the order boundaries were added.
    fn solid(
        mut self,
        name: Option<String>,
        shape: Box<dyn Shape<V>>,
        movement: Movement<V>,
    ) -> Self {
        let obstacle = name.is_some();
        let name = name.unwrap_or_else(|| {
            format!(
                "boundary {}",
                self.solids.iter().filter(|s| !s.obstacle).count()
            )
        });
        self.solids.push(Solid {
            name,
            shape,
            obstacle,
            movement,
        });
        self
    }
    /// Adds a probe, sampled after every step.
    pub fn probe(mut self, probe: Probe<V>) -> Self {
        self.probes.push(probe);
        self
    }
    /// What to do with fluid that overlaps a solid (default: reject).
    pub fn fluid_overlap(mut self, policy: FluidOverlap) -> Self {
        self.overlap = policy;
        self
    }
    /// The simulation domain; a particle leaving it is an error. Default: the bounding box
    /// of all particles grown by a quarter of its largest extent (at least 4 rₑ).
    pub fn domain(mut self, domain: Aabb<V>) -> Self {
        self.domain = Some(domain);
        self
    }

    /// Checks the parameters, the solver, every shape and probe, and the walls' thickness
    /// against the boundary layers; returns the number of layers.
    fn validate_scene(&self) -> Result<usize, BuildError> {
        let p = self.params;
        p.validate()?;
        self.solver.validate()?;
        if let Some(output) = &self.output {
            output.validate()?;
        }
        if let Some(d) = &self.domain {
            let mut corners = d.min.to_vec().into_iter().chain(d.max.to_vec());
            if let Some(value) = corners.find(|x| !x.is_finite()) {
                return Err(BuildError::InvalidParameter {
                    field: "domain",
                    value,
                    expected: "finite corners",
                });
            }
            if let Some(k) = (0..V::DIM).find(|&k| d.max.get(k) <= d.min.get(k)) {
                return Err(BuildError::InvalidParameter {
                    field: "domain (max - min)",
                    value: d.max.get(k) - d.min.get(k),
                    expected: "> 0 along every axis",
                });
            }
        }
        if !(self.contact_friction.is_finite() && self.contact_friction >= 0.0) {
            return Err(BuildError::InvalidParameter {
                field: "contact_friction",
                value: self.contact_friction,
                expected: "finite and >= 0",
            });
        }
        let l0 = p.l0;
        for (k, (f, _)) in self.fluids.iter().enumerate() {
            f.validate().map_err(|reason| BuildError::InvalidShape {
                name: format!("fluid {k}"),
                reason,
            })?;
        }
        for (k, v) in self.fluids.iter().map(|f| f.1).enumerate() {
            if let Some(&value) = v.to_vec().iter().find(|x| !x.is_finite()) {
                return Err(BuildError::InvalidShape {
                    name: format!("fluid {k}"),
                    reason: ShapeError::InvalidField {
                        field: "velocity",
                        value,
                        expected: "finite",
                    },
                });
            }
        }
        let layers = p.boundary_layers.unwrap_or(p.required_layers());
        let mut names = std::collections::HashSet::new();
        for s in &self.solids {
            // A user's shape may name any fill frame; only a rigid one keeps the spacing.
            s.shape
                .validate()
                .and_then(|()| s.shape.fill_frame().map_or(Ok(()), |f| f.validate()))
                .map_err(|reason| BuildError::InvalidShape {
                    name: s.name.clone(),
                    reason,
                })?;
            if let Movement::Prescribed { start, .. } = &s.movement
                && let Some(value) = start.first_non_finite()
            {
                return Err(BuildError::InvalidShape {
                    name: s.name.clone(),
                    reason: ShapeError::InvalidField {
                        field: "motion at t = 0",
                        value,
                        expected: "finite",
                    },
                });
            }
            if let Movement::Prescribed { start, .. } = &s.movement
                && let error = start.rotation_error()
                && error > RIGID
            {
                return Err(BuildError::InvalidShape {
                    name: s.name.clone(),
                    reason: ShapeError::InvalidField {
                        field: "motion at t = 0: the largest entry of |R^T R - I|",
                        value: error,
                        expected: "at most 1e-6 (rigid: a rotation, not a scaling or shear)",
                    },
                });
            }
            if s.obstacle && !names.insert(s.name.clone()) {
                return Err(BuildError::DuplicateName {
                    name: s.name.clone(),
                });
            }
            // The wall must hold the layers asked for: the kernel's minimum, or more
            // with `boundary_layers`.
            if let Some(t) = s.shape.thickness() {
                let have = (t / l0 + 1e-6).floor() as usize;
                if have < layers {
                    let asked = match p.boundary_layers {
                        Some(n) => format!(", boundary_layers = {n}"),
                        None => String::new(),
                    };
                    return Err(BuildError::TooFewBoundaryLayers {
                        field: format!("{} thickness ({t} m){asked}", s.name),
                        layers: have,
                        required: layers,
                        radius_over_l0: p.max_radius_over_l0(),
                    });
                }
            }
        }
        for pr in &self.probes {
            pr.validate()?;
            if let Some(carrier) = &pr.carrier
                && !self.solids.iter().any(|s| {
                    s.obstacle && s.name == *carrier && !matches!(s.movement, Movement::Fixed)
                })
            {
                return Err(BuildError::UnknownCarrier {
                    probe: pr.name.clone(),
                    carrier: carrier.clone(),
                });
            }
            if !names.insert(pr.name.clone()) {
                return Err(BuildError::DuplicateName {
                    name: pr.name.clone(),
                });
            }
        }
        Ok(layers)
    }

    /// Validates the parameters and the scene and fills the shapes with particles.
    ///
    /// # Errors
    ///
    /// A [`BuildError`] naming the parameter, shape, probe or file that is wrong.
    pub fn build(self) -> Result<Simulation<V, K>, BuildError> {
        // 1. Every setting checked before any work.
        let layers = self.validate_scene()?;
        let p = self.params;
        let l0 = p.l0;
        // 2. The shapes filled on the lattice.
        let shapes: Vec<&dyn Shape<V>> = self.fluids.iter().map(|(s, _)| s.as_ref()).collect();
        let lattice = Lattice {
            spacing: l0,
            origin: self.lattice_origin,
        };
        if let Some(&value) = lattice.origin.to_vec().iter().find(|x| !x.is_finite()) {
            return Err(BuildError::InvalidParameter {
                field: "lattice_origin",
                value,
                expected: "finite",
            });
        }
        // The neighbour grid the shapes will need (cells of rₑ,max), checked before the
        // filling visits every lattice point of their boxes: a scene too large for the
        // grid fails here in no time, not after filling billions of points.
        let rmax = p.max_radius_over_l0() * l0;
        let early = self.domain.unwrap_or_else(|| {
            let reach = shapes
                .iter()
                .map(|s| s.bounds())
                .chain(self.solids.iter().map(|s| s.placed().bounds()))
                .reduce(|a, b| a.union(&b))
                .map_or(Aabb::new(V::ZERO, V::ZERO), |b| b.grown(owned(l0)));
            default_domain(&reach, rmax)
        });
        if CellGrid::<V>::new(early.min, early.max, rmax).is_none() {
            return Err(too_large(&early, rmax));
        }
        let filled = fill(&shapes, &self.solids, lattice, layers, self.overlap)?;
        // A named obstacle (standing, moving or floating) with no boundary particle of its
        // own would read a force of zero for ever (one inside a wall added before it,
        // which keeps the particles they share); moving boundaries are checked with
        // their particles below.
        let mut owns = vec![false; self.solids.len()];
        for &k in &filled.owners {
            owns[k] = true;
        }
        if let Some((s, _)) = self
            .solids
            .iter()
            .zip(&owns)
            .find(|(s, owns)| s.obstacle && !**owns)
        {
            return Err(BuildError::BodyWithoutParticles {
                name: s.name.clone(),
            });
        }
        if filled.fluid == 0 {
            return Err(BuildError::EmptyFluid {
                shapes: self.fluids.len(),
                l0,
            });
        }
        let fluid_pos = &filled.positions[..filled.fluid];
        let boundaries: Vec<&Solid<V>> = self.solids.iter().filter(|s| !s.obstacle).collect();
        if !boundaries.is_empty() {
            let walls = boundaries
                .iter()
                .map(|s| s.placed().bounds())
                .reduce(|a, b| a.union(&b))
                .expect("non-empty");
            if let Some(q) = fluid_pos.iter().find(|q| !walls.contains(**q)) {
                return Err(BuildError::FluidOutsideWalls {
                    position: q.to_vec(),
                    lower: walls.min.to_vec(),
                    upper: walls.max.to_vec(),
                });
            }
        }
        let mut velocities = vec![V::ZERO; filled.positions.len()];
        for (i, q) in fluid_pos.iter().enumerate() {
            if let Some((_, v)) = self.fluids.iter().find(|(s, _)| s.contains(*q)) {
                velocities[i] = *v;
            }
        }

        // 3. The domain, the neighbour grid and the lattice constants.
        let re = p.radius_over_l0 * l0;
        let re_lap = p.laplacian_radius_over_l0 * l0;
        let bounds = filled.positions.iter().fold(
            Aabb::new(filled.positions[0], filled.positions[0]),
            |b, q| Aabb::new(b.min.min(*q), b.max.max(*q)),
        );
        let domain = self.domain.unwrap_or_else(|| default_domain(&bounds, rmax));
        for pr in &self.probes {
            if let Some(pt) = pr.point()
                && !(pt.is_finite() && domain.contains(pt))
            {
                return Err(BuildError::ProbeOutsideDomain {
                    name: pr.name.clone(),
                    position: pt.to_vec(),
                    lower: domain.min.to_vec(),
                    upper: domain.max.to_vec(),
                });
            }
        }
        // A wall sensor sits on a solid's surface and faces the fluid: one off every
        // surface, or facing into its solid, would read zero or other water unasked.
        let sd = |q: V| solid_distance(&self.solids, q);
        for pr in &self.probes {
            if let ProbeKind::WallPressure { point, normal, .. } = pr.kind {
                let n = normal * (1.0 / normal.length());
                let off = sd(point).abs();
                let reason = if off.is_nan() || off > l0 {
                    Some(
                        "the sensor's point is not on a solid's surface (farther than l0 from every one)",
                    )
                } else if sd(point + n * l0) <= sd(point - n * l0) {
                    Some(
                        "the normal points into the solid; it must point out of it, into the fluid",
                    )
                } else {
                    None
                };
                if let Some(reason) = reason {
                    return Err(BuildError::InvalidProbe {
                        name: pr.name.clone(),
                        reason,
                    });
                }
            }
        }
        if filled.positions.len() >= u32::MAX as usize {
            return Err(BuildError::TooManyParticles {
                count: filled.positions.len(),
                max: u32::MAX as usize - 1,
            });
        }
        let mut grid =
            CellGrid::new(domain.min, domain.max, rmax).ok_or_else(|| too_large(&domain, rmax))?;
        if let Err(i) = grid.bin(&filled.positions) {
            return Err(BuildError::ParticleOutsideDomain {
                position: filled.positions[i].to_vec(),
                lower: domain.min.to_vec(),
                upper: domain.max.to_vec(),
            });
        }
        let mut obstacles: Vec<Obstacle<V>> = self
            .solids
            .iter()
            .filter(|s| s.obstacle)
            .zip(filled.obstacles)
            .map(|(s, particles)| Obstacle {
                name: s.name.clone(),
                particles,
                force: V::ZERO,
                torque: [0.0; 3],
                pivot: None,
                acceleration: RigidAcceleration::NONE,
                patches: Vec::new(),
                contact: (V::ZERO, 0.0),
            })
            .collect();
        add_patches(&self.patches, &mut obstacles, &filled.positions)?;
        let mut bodies = moving_bodies(
            &self.solids,
            &filled.owners,
            filled.fluid,
            &filled.positions,
            &obstacles,
            lattice,
        )?;
        bodies.friction = self.contact_friction;
        bodies.sync_obstacles(&mut obstacles);
        let lattice = self.kernel.lattice_constants::<V>(l0, re);
        let lattice_lap = self.kernel.lattice_constants::<V>(l0, re_lap);
        let flat_asymmetry = free_surface::flat_surface_asymmetry::<V, K>(&self.kernel, l0, re);
        if let Some((field, value)) = LatticeConstants::first_invalid(&lattice, &lattice_lap) {
            return Err(BuildError::InvalidParameter {
                field,
                value,
                expected: "finite and > 0 on the initial lattice",
            });
        }
        let higher_order_laplacian = match p.pressure_laplacian {
            PressureLaplacian::Standard => None,
            PressureLaplacian::HigherOrder => Some(
                HigherOrderLaplacian::new::<V, K>(&self.kernel, l0, re_lap).ok_or(
                    BuildError::InvalidParameter {
                        field: "pressure_laplacian",
                        value: f64::NAN,
                        expected: "a kernel whose pair function w'' + (d - 3) w'/r has a \
                                   positive sum of h r^2 on the initial lattice",
                    },
                )?,
            ),
        };
        // 4. The fingerprint, and the checkpoint's state when resuming.
        let n = filled.positions.len();
        let initial_speed = velocities.iter().map(|v| v.length()).fold(0.0, f64::max);
        let mut header = vec!["time [s]".to_string()];
        const AXES: [&str; 3] = ["x", "y", "z"];
        // With floating bodies, each obstacle's contact force (`Obstacle::contact_force`).
        let contacts = self
            .solids
            .iter()
            .any(|s| matches!(s.movement, Movement::Floating(_)));
        for s in self.solids.iter().filter(|s| s.obstacle) {
            header.extend((0..V::DIM).map(|k| format!("{}_F{} [N]", s.name, AXES[k])));
            for (_, patch, _) in self.patches.iter().filter(|p| p.0 == s.name) {
                header.extend((0..V::DIM).map(|k| format!("{}.{patch}_F{} [N]", s.name, AXES[k])));
            }
            if contacts {
                header.extend((0..V::DIM).map(|k| format!("{}_contact_F{} [N]", s.name, AXES[k])));
            }
        }
        for pr in &self.probes {
            header.extend(pr.columns());
        }
        let fingerprint = [
            format!("dimension = {}", V::DIM),
            format!(
                "particles = {} fluid, {} wall, {} dummy",
                filled.fluid,
                filled.wall,
                n - filled.fluid - filled.wall
            ),
            format!("parameters = {p:?}"),
            format!("kernel = {}", std::any::type_name::<K>()),
            format!("solver = {}", self.solver.describe()),
            format!(
                "domain = {:?}..{:?}",
                domain.min.to_vec(),
                domain.max.to_vec()
            ),
            format!("lattice origin = {:?}", self.lattice_origin.to_vec()),
            format!(
                "moving solids = {:?}",
                self.solids
                    .iter()
                    .filter(|s| !matches!(s.movement, Movement::Fixed))
                    .map(|s| &s.name)
                    .collect::<Vec<_>>()
            ),
            format!("columns = {}", header.join(", ")),
        ]
        .join("\n");
        // Only when set, so that the fingerprints of frictionless scenes are as before.
        let fingerprint = if self.contact_friction != 0.0 {
            format!(
                "{fingerprint}\ncontact friction = {:?}",
                self.contact_friction
            )
        } else {
            fingerprint
        };
        // What each floating body weighs (only in scenes with one, so that the others'
        // fingerprints are as before): a checkpoint resumed with another density or mass
        // is a change.
        let weights: Vec<String> = bodies
            .list
            .iter()
            .filter_map(|b| match &b.drive {
                Drive::Floating(f) => Some(format!(
                    "{}: mass {:?}, centre {:?}, inertia {:?}",
                    b.name,
                    f.mass,
                    f.center.to_vec(),
                    f.inertia
                )),
                Drive::Prescribed(_) => None,
            })
            .collect();
        let fingerprint = if weights.is_empty() {
            fingerprint
        } else {
            format!("{fingerprint}\nfloating bodies = {}", weights.join("; "))
        };
        let (mut positions, mut pressure, mut time, mut steps) =
            (filled.positions, vec![0.0; n], 0.0, 0);
        let mut max_speed = initial_speed;
        let mut ids: Vec<u32> = (0..filled.fluid as u32).collect();
        let (mut fluid, mut obstacles, mut progress) = (filled.fluid, obstacles, None);
        let resuming = self.resume.is_some();
        if let Some(resume) = &self.resume {
            let s = checkpoint::load::<V>(&resume.path, filled.fluid, filled.wall, n)?;
            let gone = fluid - s.fluid;
            if !resume.accept_changes {
                checkpoint::compare(&s.fingerprint, &fingerprint)?;
                if let Some((body, off)) = bodies.misplaced(&s.positions, gone, s.time, l0) {
                    return Err(CheckpointError::Changed {
                        item: format!("the motion of body `{body}`"),
                        checkpoint: format!(
                            "the body where the checkpoint has it at t = {} s",
                            s.time
                        ),
                        scene: format!("a motion that places it up to {off} m away at that time"),
                    }
                    .into());
                }
            }
            (positions, velocities, pressure) = (
                s.positions.into_owned(),
                s.velocities.into_owned(),
                s.pressure.into_owned(),
            );
            (time, steps, max_speed) = (s.time, s.steps, s.max_speed);
            ids = s.ids.into_owned();
            fluid = s.fluid;
            for o in &mut obstacles {
                o.particles.shift(gone);
            }
            bodies.shift(gone);
            bodies.set_floating_values(&s.bodies).map_err(|found| {
                CheckpointError::Incompatible {
                    found: format!("{found} floating-body values"),
                    expected: format!("{} floating bodies", bodies.floating),
                }
            })?;
            bodies.sync_obstacles(&mut obstacles);
            progress = Some(s.output);
        }
        let left_domain = filled.fluid - fluid;
        let speed_limit = speed_limit(&p, &domain, initial_speed);
        // 5. The output files (continued when resuming), then the simulation.
        let output = match self.output {
            None => None,
            Some(config) => Some(Output::open(config, &header, progress.as_ref()).map_err(
                |(path, e)| BuildError::Output {
                    path: path.display().to_string(),
                    source: std::sync::Arc::new(e),
                },
            )?),
        };
        let probe_carriers = self
            .probes
            .iter()
            .map(|pr| {
                pr.carrier
                    .as_ref()
                    .and_then(|c| bodies.list.iter().position(|b| b.name == *c))
            })
            .collect();
        let mut solids = Solids::fixed(self.solids.into_iter().map(|s| s.shape).collect());
        solids.domain = Some(domain);
        let boundary_depth = positions[fluid..]
            .iter()
            .map(|&q| -solids.wet_distance(q))
            .collect();
        let mut sim = Simulation {
            config: Config {
                params: p,
                kernel: self.kernel,
                re,
                re_lap,
                lattice,
                lattice_lap,
                higher_order_laplacian,
                flat_asymmetry,
                speed_limit,
                fingerprint,
            },
            state: Particles {
                positions,
                velocities,
                pressure,
                density: Vec::new(),
                surface: Vec::new(),
                ids,
                fluid,
                wall: filled.wall,
                time,
                steps,
                max_speed,
                removed_fluid: filled.removed_fluid,
                left_domain,
                refresh: false,
            },
            scene: Scene {
                domain,
                obstacles,
                solids,
                boundary_depth,
                probes: self.probes,
                probe_carriers,
                probe_values: Vec::new(),
                report: filled.report,
                bodies,
            },
            work: Workspace {
                solids: StandingSolids::new(&grid),
                grid,
                neighbors: NeighborList::default(),
                neighbors_current: false,
                system: PressureSystem::default(),
                solution: Vec::new(),
                residual_scratch: Vec::new(),
                sealed: Vec::new(),
                p_hat: Vec::new(),
                scratch: Vec::new(),
                shift: Vec::new(),
                start: Default::default(),
                row: Vec::new(),
                sort: Default::default(),
            },
            solver: self.solver,
            hooks: self.hooks,
            output,
        };
        if !sim.scene.bodies.is_empty() {
            // The bodies where they are at the start (at the checkpoint's time when
            // resuming), with their velocities.
            // (At t = 0 both hold by construction; a resumed run's time is checked.)
            sim.place_bodies(time).map_err(|e| {
                let (name, expected) = match e {
                    PlaceError::LeftDomain { body, .. } => (body, "inside the domain"),
                    PlaceError::NonFinite { body } => (body, "finite"),
                    PlaceError::NotRigid { body, .. } => {
                        (body, "rigid: a rotation orthonormal to 1e-6")
                    }
                };
                BuildError::InvalidShape {
                    name,
                    reason: ShapeError::InvalidField {
                        field: "motion at the start time",
                        value: time,
                        expected,
                    },
                }
            })?;
        }
        if !sim.scene.probes.is_empty() {
            sim.sample_probes();
        }
        sim.write_output(0, !resuming).map_err(|e| match e {
            StepError::Output { path, source, .. } => BuildError::Output { path, source },
            other => unreachable!("writing output fails only with StepError::Output: {other}"),
        })?;
        Ok(sim)
    }
}

/// The domain of a scene whose particles span `bounds` and whose widest radius is `rmax`:
/// the bounds grown by a quarter of their largest extent, and by at least 4 rmax.
fn default_domain<V: Vector>(bounds: &Aabb<V>, rmax: f64) -> Aabb<V> {
    let extent = bounds.size().max_element();
    bounds.grown((0.25 * extent).max(4.0 * rmax))
}

/// The error of a `domain` that needs more search cells of edge `cell` than the grid can
/// count.
fn too_large<V: Vector>(domain: &Aabb<V>, cell: f64) -> BuildError {
    BuildError::DomainTooLarge {
        lower: domain.min.to_vec(),
        upper: domain.max.to_vec(),
        cell,
        max_cells: CellGrid::<V>::MAX_CELLS,
    }
}

/// A prescribed movement, with where it puts the solid at t = 0.
fn prescribed<V: Vector>(motion: impl Motion<V> + 'static) -> Movement<V> {
    let start = motion.kinematics(0.0);
    Movement::Prescribed {
        motion: std::sync::Arc::new(motion),
        start,
    }
}

/// The moving bodies of the scene: each moving solid's particles (by `owners`, the
/// solid of each boundary particle, which follow `fluid` fluid particles in
/// `positions`), where they are on the body as built, and its obstacle faces.
fn moving_bodies<V: Vector>(
    solids: &[Solid<V>],
    owners: &[usize],
    fluid: usize,
    positions: &[V],
    obstacles: &[Obstacle<V>],
    lattice: Lattice<V>,
) -> Result<Bodies<V>, BuildError> {
    let mut list = Vec::new();
    let mut slot = 0;
    let obstacle_of: Vec<Option<usize>> = solids
        .iter()
        .map(|s| {
            s.obstacle.then(|| {
                slot += 1;
                slot - 1
            })
        })
        .collect();
    for (k, s) in solids.iter().enumerate() {
        let obstacle = obstacle_of[k];
        let drive = match &s.movement {
            Movement::Prescribed { motion, .. } => Drive::Prescribed(motion.clone()),
            Movement::Floating(f) => Drive::Floating(Box::new(floating_state(s, f, lattice)?)),
            Movement::Fixed => continue,
        };
        let start = drive.kinematics(0.0);
        let particles: Vec<u32> = (0..owners.len())
            .filter(|&b| owners[b] == k)
            .map(|b| (fluid + b) as u32)
            .collect();
        // A body without particles would move nothing and touch nothing.
        if particles.is_empty() {
            return Err(BuildError::BodyWithoutParticles {
                name: s.name.clone(),
            });
        }
        let reference = particles
            .iter()
            .map(|&i| start.locate(positions[i as usize]))
            .collect();
        let faces = obstacle.map_or_else(Vec::new, |o| {
            obstacles[o]
                .particles
                .faces
                .iter()
                .map(|f| start.rotate_back(f.1))
                .collect()
        });
        list.push(MovingBody {
            name: s.name.clone(),
            solid: k,
            obstacle,
            drive,
            particles,
            reference,
            faces,
            last: None,
        });
    }
    let floating = list
        .iter()
        .filter(|b| matches!(b.drive, Drive::Floating(_)))
        .count();
    Ok(Bodies {
        list,
        max_speed: 0.0,
        fastest: 0,
        max_jump: 0.0,
        farthest: 0,
        floating,
        friction: 0.0,
        obstacle_of,
    })
}

/// The state of floating solid `s` at rest where it is built: its mass and inertia from
/// `floating` (a density over its shape filled on `lattice`, or given).
fn floating_state<V: Vector>(
    s: &Solid<V>,
    floating: &Floating<V>,
    lattice: Lattice<V>,
) -> Result<FloatingState<V>, BuildError> {
    let invalid =
        |field: &'static str, value: f64, expected: &'static str| BuildError::InvalidShape {
            name: s.name.clone(),
            reason: ShapeError::InvalidField {
                field,
                value,
                expected,
            },
        };
    let (mass, center, inertia) = match *floating {
        Floating::Density(rho) => {
            if !(rho.is_finite() && rho > 0.0) {
                return Err(invalid("density", rho, "finite and > 0"));
            }
            let l0 = lattice.spacing;
            // The body its particles represent: the lattice points the solid owns (inside
            // it or within l₀/2 outside), a cell l₀ᵈ each, as the fluid's pressure acts
            // on the effective surface l₀/2 outside the wall particles.
            let points = lattice.points_where(s.shape.as_ref(), l0, owned(l0));
            if points.is_empty() {
                return Err(invalid("volume", 0.0, "a shape that holds a lattice point"));
            }
            mass_properties(&points, l0.powi(V::DIM as i32), l0, rho)
        }
        Floating::Given {
            mass,
            center,
            inertia,
        } => {
            if !(mass.is_finite() && mass > 0.0) {
                return Err(invalid("mass", mass, "finite and > 0"));
            }
            if let Some(&v) = center.to_vec().iter().find(|x| !x.is_finite()) {
                return Err(invalid("center of mass", v, "finite"));
            }
            // The mass lies in the body, a cell of l₀ᵈ around each of its lattice points,
            // so its centre lies in the shape's box grown by l₀/2.
            let cells = s.shape.bounds().grown(0.5 * lattice.spacing);
            if !cells.contains(center) {
                let k = (0..V::DIM)
                    .find(|&k| !(cells.min.get(k)..=cells.max.get(k)).contains(&center.get(k)))
                    .unwrap_or(0);
                return Err(invalid(
                    "center of mass",
                    center.get(k),
                    "inside the body's bounding box (grown by l0/2)",
                ));
            }
            if let Some((value, expected)) =
                crate::dynamics::floating::invalid_inertia(&inertia, V::DIM)
            {
                return Err(invalid("inertia", value, expected));
            }
            (mass, center, inertia)
        }
    };
    FloatingState::new(mass, center, inertia)
        .ok_or_else(|| invalid("inertia", inertia[2][2], "a positive definite tensor"))
}

/// The runaway limit of [`SpeedLimit`] for a scene in `domain` whose fastest initial
/// velocity is `initial_speed` (m/s).
fn speed_limit<V: Vector>(p: &Parameters<V>, domain: &Aabb<V>, initial_speed: f64) -> f64 {
    match p.speed_limit {
        SpeedLimit::Off => f64::INFINITY,
        SpeedLimit::Fixed(v) => v,
        SpeedLimit::Scene { factor } => {
            let g = p.gravity.length();
            let height = if g > 0.0 {
                let down = p.gravity * (1.0 / g);
                // The domain's extent along g: the sum of |ĝₖ| times its sides.
                (0..V::DIM)
                    .map(|k| down.get(k).abs() * domain.size().get(k))
                    .sum::<f64>()
            } else {
                0.0
            };
            let scale = (2.0 * g * height).sqrt().max(initial_speed);
            if scale > 0.0 {
                factor * scale
            } else {
                f64::INFINITY
            }
        }
    }
}

impl<V: Vector> Simulation<V, StandardKernel> {
    /// Starts a builder with default [`Parameters`] and the standard kernel.
    pub fn builder() -> SimulationBuilder<V, StandardKernel> {
        SimulationBuilder {
            params: Parameters::default(),
            kernel: StandardKernel,
            fluids: Vec::new(),
            solids: Vec::new(),
            probes: Vec::new(),
            overlap: FluidOverlap::default(),
            domain: None,
            output: None,
            resume: None,
            solver: Box::new(ConjugateGradient::multigrid()),
            lattice_origin: V::ZERO,
            hooks: Box::new(()),
            patches: Vec::new(),
            contact_friction: 0.0,
        }
    }
}

/// Gives each obstacle its patches: the faces whose wall particle (at its built position)
/// lies in the patch's region.
fn add_patches<V: Vector>(
    patches: &[(String, String, Aabb<V>)],
    obstacles: &mut [Obstacle<V>],
    positions: &[V],
) -> Result<(), BuildError> {
    for (obstacle, name, region) in patches {
        let bad = |reason: &'static str| BuildError::InvalidPatch {
            name: name.clone(),
            obstacle: obstacle.clone(),
            reason,
        };
        let corners = region.min.to_vec().into_iter().chain(region.max.to_vec());
        if corners.into_iter().any(|c| !c.is_finite()) {
            return Err(bad("the region's corners are not finite"));
        }
        let o = obstacles
            .iter_mut()
            .find(|o| &o.name == obstacle)
            .ok_or_else(|| bad("the scene has no obstacle of that name"))?;
        if o.patches.iter().any(|p| &p.name == name) {
            return Err(bad("the obstacle already has a patch of that name"));
        }
        let faces: Vec<bool> = o
            .particles
            .faces
            .iter()
            .map(|&(i, _)| region.contains(positions[i as usize]))
            .collect();
        if !faces.iter().any(|&f| f) {
            return Err(bad("the region holds none of the obstacle's wetted faces"));
        }
        o.patches.push(Patch {
            name: name.clone(),
            faces,
            force: V::ZERO,
        });
    }
    Ok(())
}
