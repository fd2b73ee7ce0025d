//! Probes: opt-in measurements sampled after every step.
//!
//! A scene with no probe does no probe work. Each probe yields a fixed number of values
//! (its columns), named with their units for output.

use crate::dynamics::Kinematics;
use crate::dynamics::motion::RigidAcceleration;
use crate::space::Vector;

/// What a probe measures.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum ProbeKind<V: Vector> {
    /// Mean velocity of the fluid particles within `radius` of `point` (m/s), one column
    /// per component; zero when no particle is there.
    Velocity {
        /// Where.
        point: V,
        /// Averaging radius (m).
        radius: f64,
    },
    /// The weighted mean pressure of the fluid and wall particles within `radius` of
    /// `point` (Pa): Σ wⱼ Pⱼ / Σ wⱼ with the bounded weight wⱼ = (1 − |rⱼ − point| / R)²,
    /// R the radius (1 at the point, 0 at the radius). Free-surface particles count
    /// with their P = 0, so a probe within R of the surface reads lower than the
    /// hydrostatic pressure at its point. 0 when no particle is within R.
    Pressure {
        /// Where.
        point: V,
        /// The averaging radius R (m); `None` takes rₑ, the gradient's support radius.
        radius: Option<f64>,
    },
    /// The fluid velocity at `point` (m/s), as a laser-Doppler velocimeter reads it: the
    /// interpolation Σⱼ wⱼ uⱼ / Σⱼ wⱼ over the fluid particles within R of the point, with
    /// the bounded weight wⱼ = (1 − |rⱼ − point| / R)². Wall particles do not count
    /// (the LDV sees the water, not the bed). Zero when no fluid particle is within R.
    PointVelocity {
        /// Where.
        point: V,
        /// The support R (m); `None` takes rₑ.
        radius: Option<f64>,
    },
    /// A wall pressure transducer (Pa): a disc of `diameter` on a solid's surface at
    /// `point`, facing the fluid along `normal`. At each of a set of points yₖ spread
    /// evenly over the disc (5 across the diameter in 2D, 24 in equal-area rings in 3D)
    /// the wall pressure is extrapolated from the fluid in front of the face, as the
    /// obstacle force does (Adami, Hu & Adams 2012, eq. 27):
    /// P(yₖ) = Σⱼ wⱼ (Pⱼ + ρ g·(yₖ − rⱼ)) / Σⱼ wⱼ over the fluid particles with
    /// (rⱼ − yₖ)·n > 0 within rₑ of yₖ, wⱼ = (1 − |rⱼ − yₖ| / rₑ)², cut at zero; the
    /// sensor reads the mean over the disc (a dry point reads 0). `build()` refuses a
    /// point farther than l₀ from every solid's surface and a normal that points into
    /// the solid.
    WallPressure {
        /// The sensor's centre, on the solid's surface.
        point: V,
        /// The surface's normal, pointing into the fluid (any non-zero length).
        normal: V,
        /// The sensor's diameter (m) (its length across, in 2D).
        diameter: f64,
    },
    /// Height of the highest fluid particle within l₀ (horizontally) of `point`, plus
    /// l₀/2 (m); the bottom of the search column is `point`'s height.
    WaterLevel {
        /// The horizontal position (its vertical component is the floor's height).
        point: V,
    },
    /// The surge front: the largest distance along `direction` (rⱼ · n̂, n̂ the unit
    /// vector of `direction`) among fluid particles lower than `max_height`, plus l₀/2
    /// (m); −∞ when no fluid particle is lower (`-inf` in `series.csv`).
    SurgeFront {
        /// The direction the front runs in (any non-zero length).
        direction: V,
        /// Only particles below this height count (m).
        max_height: f64,
    },
}

/// A named probe.
#[derive(Clone, Debug, PartialEq)]
pub struct Probe<V: Vector> {
    /// Name (unique in a scene), used in output column headers.
    pub name: String,
    /// What it measures.
    pub kind: ProbeKind<V>,
    /// The moving or floating obstacle the probe is fixed to, by name (`None`: it stands
    /// still). See [`Probe::carried_by`].
    pub carrier: Option<String>,
}

impl<V: Vector> Probe<V> {
    fn new(name: impl Into<String>, kind: ProbeKind<V>) -> Self {
        Self {
            name: name.into(),
            kind,
            carrier: None,
        }
    }

    /// The same probe fixed to the moving or floating obstacle named `body`, as a gauge is
    /// fixed to a sloshing tank or a sensor to a floating box: its point (given where the
    /// body was built) moves and turns with the body, and it reads what an instrument on
    /// the body reads.
    /// - A velocity probe reads the fluid's velocity relative to the body,
    ///   uⱼ − (V + ω × (rⱼ − x)), in the body's axes as built.
    /// - A wall pressure sensor's normal turns with the body, and its extrapolation takes
    ///   the acceleration a of the body's point at each sample, g − a (Adami, Hu &
    ///   Adams 2012, eq. 27 for a moving wall), as the obstacle's own face force does.
    /// - A water level is searched along the body's vertical (its last axis as built,
    ///   turned with it), within l₀ of that line, and read as a height in the body's frame
    ///   as built: the point's own height plus the distance along that axis to the
    ///   highest fluid particle, plus l₀/2.
    /// - A pressure probe reads at its moving point.
    ///
    /// `build()` refuses a carrier that is not a moving or floating obstacle of the scene
    /// ([`BuildError::UnknownCarrier`](crate::BuildError::UnknownCarrier)) and a surge
    /// front, which has no point to carry.
    ///
    /// ```
    /// use mps::glam::DVec2;
    /// use mps::Probe;
    ///
    /// // A wave gauge 1 cm inside the left wall of a tank built from x = 0.
    /// let gauge = Probe::water_level("left", DVec2::new(0.01, 0.0)).carried_by("tank");
    /// assert_eq!(gauge.carrier.as_deref(), Some("tank"));
    /// ```
    #[must_use]
    pub fn carried_by(mut self, body: impl Into<String>) -> Self {
        self.carrier = Some(body.into());
        self
    }

    /// A velocity probe.
    pub fn velocity(name: impl Into<String>, point: V, radius: f64) -> Self {
        Self::new(name, ProbeKind::Velocity { point, radius })
    }
    /// A pressure probe averaging over rₑ around `point` (see [`ProbeKind::Pressure`]).
    pub fn pressure(name: impl Into<String>, point: V) -> Self {
        Self::new(
            name,
            ProbeKind::Pressure {
                point,
                radius: None,
            },
        )
    }
    /// A pressure probe averaging over `radius` (m) around `point`.
    pub fn pressure_within(name: impl Into<String>, point: V, radius: f64) -> Self {
        Self::new(
            name,
            ProbeKind::Pressure {
                point,
                radius: Some(radius),
            },
        )
    }
    /// A point-velocity (LDV) probe with the support rₑ (see [`ProbeKind::PointVelocity`]).
    pub fn point_velocity(name: impl Into<String>, point: V) -> Self {
        Self::new(
            name,
            ProbeKind::PointVelocity {
                point,
                radius: None,
            },
        )
    }
    /// A wall pressure sensor of `diameter` (m) at `point` on a solid's surface, facing
    /// the fluid along `normal` (see [`ProbeKind::WallPressure`]).
    pub fn wall_pressure(name: impl Into<String>, point: V, normal: V, diameter: f64) -> Self {
        Self::new(
            name,
            ProbeKind::WallPressure {
                point,
                normal,
                diameter,
            },
        )
    }
    /// A water-level probe.
    pub fn water_level(name: impl Into<String>, point: V) -> Self {
        Self::new(name, ProbeKind::WaterLevel { point })
    }
    /// A surge-front probe along the coordinate axis `axis` (0 = x) counting particles
    /// below `max_height`. `build()` rejects an axis beyond the dimension.
    pub fn surge_front(name: impl Into<String>, axis: usize, max_height: f64) -> Self {
        let direction = if axis < V::DIM {
            V::unit(axis)
        } else {
            V::ZERO
        };
        Self::surge_front_along(name, direction, max_height)
    }
    /// A surge-front probe along `direction` (a bore running down a diagonal flume, or
    /// towards −x), counting particles below `max_height`.
    pub fn surge_front_along(name: impl Into<String>, direction: V, max_height: f64) -> Self {
        Self::new(
            name,
            ProbeKind::SurgeFront {
                direction,
                max_height,
            },
        )
    }

    /// Checks the probe's settings; the error says what is wrong.
    ///
    /// # Errors
    ///
    /// [`BuildError::InvalidProbe`](crate::BuildError::InvalidProbe) for a non-positive or
    /// non-finite radius or diameter, a zero or non-finite direction or normal, a
    /// NaN height, or a surge front carried by a body.
    pub fn validate(&self) -> Result<(), crate::BuildError> {
        let bad = |reason: &'static str| crate::BuildError::InvalidProbe {
            name: self.name.clone(),
            reason,
        };
        if self.carrier.is_some() && matches!(self.kind, ProbeKind::SurgeFront { .. }) {
            return Err(bad(
                "a surge front has no point to carry: it cannot be carried by a body",
            ));
        }
        match self.kind {
            ProbeKind::Velocity { radius, .. }
            | ProbeKind::Pressure {
                radius: Some(radius),
                ..
            }
            | ProbeKind::PointVelocity {
                radius: Some(radius),
                ..
            } if !(radius.is_finite() && radius > 0.0) => {
                Err(bad("the averaging radius must be finite and > 0"))
            }
            ProbeKind::WallPressure {
                normal, diameter, ..
            } => {
                if !(normal.is_finite() && normal.length() > 0.0) {
                    Err(bad("the normal must be finite and non-zero"))
                } else if !(diameter.is_finite() && diameter > 0.0) {
                    Err(bad("the diameter must be finite and > 0"))
                } else {
                    Ok(())
                }
            }
            ProbeKind::SurgeFront {
                direction,
                max_height,
            } => {
                if !(direction.is_finite() && direction.length() > 0.0) {
                    Err(bad(
                        "the direction must be finite and non-zero (an axis below the dimension)",
                    ))
                } else if max_height.is_nan() {
                    Err(bad("the height must not be NaN"))
                } else {
                    Ok(())
                }
            }
            _ => Ok(()),
        }
    }

    /// The probe's anchor point, if it has one (checked to lie in the domain).
    pub fn point(&self) -> Option<V> {
        match self.kind {
            ProbeKind::Velocity { point, .. }
            | ProbeKind::Pressure { point, .. }
            | ProbeKind::PointVelocity { point, .. }
            | ProbeKind::WallPressure { point, .. }
            | ProbeKind::WaterLevel { point } => Some(point),
            ProbeKind::SurgeFront { .. } => None,
        }
    }

    /// The number of values the probe yields (its columns).
    pub fn column_count(&self) -> usize {
        match self.kind {
            ProbeKind::Velocity { .. } | ProbeKind::PointVelocity { .. } => V::DIM,
            ProbeKind::Pressure { .. }
            | ProbeKind::WallPressure { .. }
            | ProbeKind::WaterLevel { .. }
            | ProbeKind::SurgeFront { .. } => 1,
        }
    }

    /// Column names with units, e.g. `ldv_ux [m/s]`.
    pub fn columns(&self) -> Vec<String> {
        const AXES: [&str; 3] = ["x", "y", "z"];
        match self.kind {
            ProbeKind::Velocity { .. } | ProbeKind::PointVelocity { .. } => (0..V::DIM)
                .map(|k| format!("{}_u{} [m/s]", self.name, AXES[k]))
                .collect(),
            ProbeKind::Pressure { .. } | ProbeKind::WallPressure { .. } => {
                vec![format!("{}_p [Pa]", self.name)]
            }
            ProbeKind::WaterLevel { .. } => vec![format!("{}_level [m]", self.name)],
            ProbeKind::SurgeFront { .. } => vec![format!("{}_front [m]", self.name)],
        }
    }
}

/// Where the body that carries a probe is now, and how its points accelerate.
pub(crate) struct Carrier<V: Vector> {
    pub kinematics: Kinematics<V>,
    pub acceleration: RigidAcceleration<V>,
}

/// The particle state a probe reads.
pub(crate) struct ProbeInput<'a, V: Vector> {
    /// Positions of all particles.
    pub positions: &'a [V],
    /// Velocities of all particles.
    pub velocities: &'a [V],
    /// Pressures of all particles.
    pub pressure: &'a [f64],
    /// Particles `0..fluid` are fluid.
    pub fluid: usize,
    /// Particles `0..pressure_particles` carry a pressure.
    pub pressure_particles: usize,
    /// l₀.
    pub l0: f64,
    /// rₑ (m).
    pub re: f64,
    /// ρ (kg/m³).
    pub density: f64,
    /// g (m/s²).
    pub gravity: V,
}

impl<V: Vector> Probe<V> {
    /// Samples the probe, appending its values to `out`; `carrier` is the body it is
    /// fixed to, where it is now (see [`Probe::carried_by`]).
    pub(crate) fn sample(
        &self,
        s: &ProbeInput<'_, V>,
        carrier: Option<&Carrier<V>>,
        out: &mut Vec<f64>,
    ) {
        if let Some(c) = carrier {
            return self.sample_carried(s, c, out);
        }
        let fluid = &s.positions[..s.fluid];
        match self.kind {
            ProbeKind::Velocity { point, radius } => {
                let mean = mean_within(fluid, point, radius, |j| s.velocities[j]);
                out.extend((0..V::DIM).map(|k| mean.get(k)));
            }
            ProbeKind::Pressure { point, radius } => {
                out.push(mean_pressure(s, point, radius.unwrap_or(s.re)));
            }
            ProbeKind::PointVelocity { point, radius } => {
                let r_max = radius.unwrap_or(s.re);
                let u = weighted_within(fluid, point, r_max, |j| s.velocities[j]);
                out.extend((0..V::DIM).map(|k| u.get(k)));
            }
            ProbeKind::WallPressure {
                point,
                normal,
                diameter,
            } => out.push(wall_pressure(s, point, normal, diameter, |_| s.gravity)),
            ProbeKind::WaterLevel { point } => {
                let up = V::DIM - 1;
                let mut level = point.vertical();
                for p in fluid {
                    let horizontal = (0..up)
                        .map(|k| (p.get(k) - point.get(k)).powi(2))
                        .sum::<f64>();
                    if horizontal < s.l0 * s.l0 && p.vertical() >= point.vertical() {
                        level = level.max(p.vertical() + 0.5 * s.l0);
                    }
                }
                out.push(level);
            }
            ProbeKind::SurgeFront {
                direction,
                max_height,
            } => {
                let n = direction * (1.0 / direction.length());
                let front = fluid
                    .iter()
                    .filter(|p| p.vertical() < max_height)
                    .map(|p| p.dot(n) + 0.5 * s.l0)
                    .fold(f64::NEG_INFINITY, f64::max);
                out.push(front);
            }
        }
    }

    /// [`Probe::sample`] for a probe fixed to a body.
    fn sample_carried(&self, s: &ProbeInput<'_, V>, c: &Carrier<V>, out: &mut Vec<f64>) {
        let kin = &c.kinematics;
        let fluid = &s.positions[..s.fluid];
        // The fluid's velocity relative to the body, in the body's axes as built.
        let relative = |j: usize| kin.rotate_back(s.velocities[j] - kin.velocity_at(fluid[j]));
        match self.kind {
            ProbeKind::Velocity { point, radius } => {
                let mean = mean_within(fluid, kin.place(point), radius, relative);
                out.extend((0..V::DIM).map(|k| mean.get(k)));
            }
            ProbeKind::PointVelocity { point, radius } => {
                let r_max = radius.unwrap_or(s.re);
                let u = weighted_within(fluid, kin.place(point), r_max, relative);
                out.extend((0..V::DIM).map(|k| u.get(k)));
            }
            ProbeKind::Pressure { point, radius } => {
                out.push(mean_pressure(s, kin.place(point), radius.unwrap_or(s.re)));
            }
            ProbeKind::WallPressure {
                point,
                normal,
                diameter,
            } => out.push(wall_pressure(
                s,
                kin.place(point),
                kin.rotate(normal),
                diameter,
                |y| s.gravity - c.acceleration.at(y),
            )),
            ProbeKind::WaterLevel { point } => {
                let (at, up) = (kin.place(point), kin.rotate(V::unit(V::DIM - 1)));
                let mut level = point.vertical();
                for p in fluid {
                    let d = *p - at;
                    let along = d.dot(up);
                    if along >= 0.0 && d.length_squared() - along * along < s.l0 * s.l0 {
                        level = level.max(point.vertical() + along + 0.5 * s.l0);
                    }
                }
                out.push(level);
            }
            ProbeKind::SurgeFront { .. } => {
                unreachable!("build() refuses a carried surge front")
            }
        }
    }
}

/// The mean of `value(j)` over the fluid particles j within `radius` of `at` (see
/// [`ProbeKind::Velocity`]); zero when none is there.
fn mean_within<V: Vector>(fluid: &[V], at: V, radius: f64, value: impl Fn(usize) -> V) -> V {
    let (mut sum, mut n) = (V::ZERO, 0usize);
    for (j, p) in fluid.iter().enumerate() {
        if (*p - at).length_squared() < radius * radius {
            sum += value(j);
            n += 1;
        }
    }
    if n > 0 {
        sum * (1.0 / n as f64)
    } else {
        V::ZERO
    }
}

/// The mean of `value(j)` over the fluid particles j within R = `r_max` of `at`,
/// weighted by (1 − r/R)² (see [`ProbeKind::PointVelocity`]); zero when none is there.
fn weighted_within<V: Vector>(fluid: &[V], at: V, r_max: f64, value: impl Fn(usize) -> V) -> V {
    let (mut wu, mut ws) = (V::ZERO, 0.0);
    for (j, p) in fluid.iter().enumerate() {
        let r = (*p - at).length();
        if r < r_max {
            let w = (1.0 - r / r_max).powi(2);
            wu += value(j) * w;
            ws += w;
        }
    }
    if ws > 0.0 { wu * (1.0 / ws) } else { V::ZERO }
}

/// The weighted mean pressure of the particles within `r_max` of `point` (see
/// [`ProbeKind::Pressure`]).
fn mean_pressure<V: Vector>(s: &ProbeInput<'_, V>, point: V, r_max: f64) -> f64 {
    let (mut wp, mut ws) = (0.0, 0.0);
    for (i, p) in s.positions[..s.pressure_particles].iter().enumerate() {
        let r = (*p - point).length();
        if r < r_max {
            let w = (1.0 - r / r_max).powi(2);
            wp += w * s.pressure[i];
            ws += w;
        }
    }
    if ws > 0.0 { wp / ws } else { 0.0 }
}

/// The most points a sensor's disc is sampled at (3D).
const DISC_POINTS: usize = 24;

/// Points spread evenly over a disc of `diameter` centred at `point` with normal `n`
/// (unit): 5 at the centres of equal parts of the diameter in 2D; in 3D 24, 8 angles on
/// each of 3 rings of equal area. Returns the points (in a fixed array, so that sampling
/// a sensor allocates nothing) and how many there are.
fn disc_points<V: Vector>(point: V, n: V, diameter: f64) -> ([V; DISC_POINTS], usize) {
    let radius = 0.5 * diameter;
    let mut pts = [V::ZERO; DISC_POINTS];
    if V::DIM == 2 {
        let t = V::from_fn(|k| if k == 0 { -n.get(1) } else { n.get(0) });
        for (k, p) in pts.iter_mut().take(5).enumerate() {
            *p = point + t * ((k as f64 + 0.5) / 5.0 * diameter - radius);
        }
        (pts, 5)
    } else {
        // Two tangents: the axis least aligned with n, made orthogonal to it, and n × t1.
        let axis = (0..3)
            .min_by(|&a, &b| n.get(a).abs().total_cmp(&n.get(b).abs()))
            .unwrap_or(0);
        let e = V::unit(axis);
        let t1 = e - n * e.dot(n);
        let t1 = t1 * (1.0 / t1.length());
        let c = crate::space::cross(crate::space::to3(n), crate::space::to3(t1));
        let t2 = V::from_fn(|k| c[k]);
        for ring in 0..3 {
            let rho = radius * ((ring as f64 + 0.5) / 3.0).sqrt();
            for a in 0..8 {
                let phi = std::f64::consts::TAU * (a as f64 + 0.5 * ring as f64) / 8.0;
                pts[8 * ring + a] = point + t1 * (rho * phi.cos()) + t2 * (rho * phi.sin());
            }
        }
        (pts, DISC_POINTS)
    }
}

/// The mean extrapolated wall pressure over a sensor's disc (see
/// [`ProbeKind::WallPressure`]); `g` is the body force per unit mass the extrapolation
/// takes at a sample point (g − a on an accelerating wall).
fn wall_pressure<V: Vector>(
    s: &ProbeInput<'_, V>,
    point: V,
    normal: V,
    diameter: f64,
    g: impl Fn(V) -> V,
) -> f64 {
    let n = normal * (1.0 / normal.length());
    let (points, count) = disc_points(point, n, diameter);
    let samples = &points[..count];
    let reach = 0.5 * diameter + s.re;
    let (mut sum, mut weight) = ([0.0; DISC_POINTS], [0.0; DISC_POINTS]);
    for (j, r) in s.positions[..s.fluid].iter().enumerate() {
        if (*r - point).length_squared() >= reach * reach {
            continue;
        }
        for (k, y) in samples.iter().enumerate() {
            let d = *r - *y;
            let dist = d.length();
            if dist < s.re && d.dot(n) > 0.0 {
                let w = (1.0 - dist / s.re).powi(2);
                sum[k] += w * (s.pressure[j] + s.density * g(*y).dot(-d));
                weight[k] += w;
            }
        }
    }
    let total: f64 = sum[..count]
        .iter()
        .zip(&weight[..count])
        .map(|(p, w)| if *w > 0.0 { (p / w).max(0.0) } else { 0.0 })
        .sum();
    total / count as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;
    use std::f64::consts::FRAC_PI_2;

    /// A body turned by 90° (its vertical now along −x), moving at (1, 0) m/s and turning
    /// at 2 rad/s: a carried water level searches along −x from where its point went, and
    /// a carried velocity probe reads the velocity relative to the body in its axes.
    #[test]
    fn a_carried_probe_reads_in_the_frame_of_its_turned_body() {
        let kin = Kinematics::planar(DVec2::ZERO, DVec2::ZERO, FRAC_PI_2, DVec2::X, 2.0);
        let carrier = Carrier {
            kinematics: kin,
            acceleration: RigidAcceleration::NONE,
        };
        let positions = [
            DVec2::new(-0.15, 0.0),
            DVec2::new(-0.3, 0.004),
            DVec2::new(-0.5, 0.05),
            DVec2::new(0.0, 0.0),
            DVec2::new(-0.1, 0.005),
        ];
        let mut velocities = positions.map(|q| kin.velocity_at(q));
        velocities[4] += DVec2::Y;
        let input = ProbeInput {
            positions: &positions,
            velocities: &velocities,
            pressure: &[0.0; 5],
            fluid: 5,
            pressure_particles: 5,
            l0: 0.01,
            re: 0.021,
            density: 1000.0,
            gravity: DVec2::new(0.0, -9.81),
        };
        let mut out = Vec::new();
        let level = Probe::water_level("level", DVec2::new(0.0, 0.1));
        level.sample(&input, Some(&carrier), &mut out);
        // The point went to (−0.1, 0); the farthest particle within l₀ of the line is
        // 0.2 m along it, so the level is 0.1 + 0.2 + l₀/2 in the body's frame.
        approx::assert_relative_eq!(out[0], 0.305, max_relative = 1e-12);
        out.clear();
        let u = Probe::velocity("u", DVec2::new(0.0, 0.1), 0.02);
        u.sample(&input, Some(&carrier), &mut out);
        // Only the last particle is within 0.02 m of (−0.1, 0): +y in the world is +x on
        // the body turned by 90°.
        approx::assert_abs_diff_eq!(out[0], 1.0, epsilon = 1e-12);
        approx::assert_abs_diff_eq!(out[1], 0.0, epsilon = 1e-12);
    }
}
