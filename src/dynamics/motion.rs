//! Prescribed rigid motion of a solid: where it is and how fast it moves at time t.
//!
//! A [`Motion`] answers one question, [`Motion::kinematics`]: the rigid transform of the
//! body at time t and its velocity. Closures `Fn(f64) -> Kinematics<V>` are motions;
//! [`Table`] interpolates a (time, displacement) record, as a wave maker's drive signal
//! comes; [`SolitaryPiston`] is the piston path of Goring (1978) that makes a solitary
//! wave, of Boussinesq's form or of Rayleigh's ([`SolitaryTheory`]).

use crate::space::{Vector, cross, to3};
use std::fmt;
use std::path::Path;

/// The rigid transform of a body at one instant, and its velocity.
///
/// A point p of the body as it was built goes to c + d + R (p − c), where c is the
/// [`center`](Self::center) of rotation as built, d the [`displacement`](Self::displacement)
/// and R the [`rotation`](Self::rotation). The body's velocity at a point q (where it is
/// now) is v + ω × (q − c − d).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinematics<V: Vector> {
    /// The centre of rotation c, as built (m).
    pub center: V,
    /// The displacement d of the centre from where it was built (m).
    pub displacement: V,
    /// The rotation R, row-major, acting on the first d components (the identity for a
    /// translation).
    pub rotation: [[f64; 3]; 3],
    /// The velocity v of the centre (m/s).
    pub velocity: V,
    /// The angular velocity ω (rad/s); in 2D only its third component, the rate of turn
    /// in the plane, is read.
    pub angular_velocity: [f64; 3],
}

const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

impl<V: Vector> Kinematics<V> {
    /// A body where it was built, at rest.
    pub fn at_rest() -> Self {
        Self::translation(V::ZERO, V::ZERO)
    }

    /// A translation by `displacement` with velocity `velocity`, no rotation.
    pub fn translation(displacement: V, velocity: V) -> Self {
        Self {
            center: V::ZERO,
            displacement,
            rotation: IDENTITY,
            velocity,
            angular_velocity: [0.0; 3],
        }
    }

    /// R v: the vector `v` of the body as built, turned with the body.
    pub fn rotate(&self, v: V) -> V {
        let m = &self.rotation;
        V::from_fn(|i| (0..V::DIM).map(|j| m[i][j] * v.get(j)).sum::<f64>())
    }

    /// Rᵀ v: the inverse turn.
    pub(crate) fn rotate_back(&self, v: V) -> V {
        let m = &self.rotation;
        V::from_fn(|i| (0..V::DIM).map(|j| m[j][i] * v.get(j)).sum::<f64>())
    }

    /// Where the point `p` of the body as built is now: c + d + R (p − c).
    pub fn place(&self, p: V) -> V {
        self.center + self.displacement + self.rotate(p - self.center)
    }

    /// The point of the body as built that is now at `q` (the inverse of [`place`](Self::place)).
    pub fn locate(&self, q: V) -> V {
        self.center + self.rotate_back(q - self.center - self.displacement)
    }

    /// The body's velocity at the point `q` where it is now: v + ω × (q − c − d) (in 2D
    /// with ω about the plane's normal).
    pub fn velocity_at(&self, q: V) -> V {
        let turn = cross(
            self.angular_velocity,
            to3(q - self.center - self.displacement),
        );
        let turn = V::from_fn(|k| turn[k]);
        self.velocity + turn
    }

    /// Whether the body turns at all (R ≠ identity).
    pub fn rotates(&self) -> bool {
        self.rotation != IDENTITY
    }

    /// The largest entry of |RᵀR − I| over the first d axes: zero, to round-off, for a
    /// rotation; a motion that scales or shears its body (an unnormalised quaternion
    /// turned into R) has more.
    pub(crate) fn rotation_error(&self) -> f64 {
        crate::space::orthonormality_error(&self.rotation, V::DIM)
    }

    /// The first non-finite value, if any, for error messages.
    pub(crate) fn first_non_finite(&self) -> Option<f64> {
        self.center
            .to_vec()
            .into_iter()
            .chain(self.displacement.to_vec())
            .chain(self.velocity.to_vec())
            .chain(self.rotation.iter().flatten().copied())
            .chain(self.angular_velocity)
            .find(|x| !x.is_finite())
    }
}

/// The acceleration of every point of a rigid solid: at the point q where it is now,
/// a(q) = a꜀ + ω̇ × (q − x) + ω × (ω × (q − x)), the acceleration of its centre x, the
/// tangential part and the centripetal part (in 2D with ω and ω̇ about the plane's
/// normal). The face pressure of an obstacle extrapolates the fluid's pressure with
/// g − a(q) (Adami, Hu & Adams 2012, eq. 27 for a moving wall).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct RigidAcceleration<V: Vector> {
    /// The centre's acceleration a꜀ (m/s²).
    pub linear: V,
    /// The angular acceleration ω̇ (rad/s²).
    pub angular: [f64; 3],
    /// The angular velocity ω (rad/s).
    pub angular_velocity: [f64; 3],
    /// The centre x where it is now (m).
    pub center: V,
}

impl<V: Vector> RigidAcceleration<V> {
    /// A solid that does not accelerate.
    pub const NONE: Self = Self {
        linear: V::ZERO,
        angular: [0.0; 3],
        angular_velocity: [0.0; 3],
        center: V::ZERO,
    };

    /// The acceleration of the body's point now at `q`; a body that does not turn has its
    /// centre's at every point, to the bit.
    pub fn at(&self, q: V) -> V {
        let w = self.angular_velocity;
        if self.angular == [0.0; 3] && w == [0.0; 3] {
            return self.linear;
        }
        let r = to3(q - self.center);
        let tangential = cross(self.angular, r);
        let centripetal = cross(w, cross(w, r));
        self.linear + V::from_fn(|k| tangential[k] + centripetal[k])
    }
}

impl Kinematics<glam::DVec2> {
    /// A 2D body turned by `angle` (radians, counter-clockwise) about `center` (as built),
    /// its centre displaced by `displacement`, moving with `velocity` and turning at
    /// `rate` (rad/s).
    pub fn planar(
        center: glam::DVec2,
        displacement: glam::DVec2,
        angle: f64,
        velocity: glam::DVec2,
        rate: f64,
    ) -> Self {
        let (s, c) = angle.sin_cos();
        Self {
            center,
            displacement,
            rotation: [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
            velocity,
            angular_velocity: [0.0, 0.0, rate],
        }
    }
}

impl Kinematics<glam::DVec3> {
    /// A 3D body turned by `angle` (radians, right-handed) about `axis` through `center`
    /// (as built), its centre displaced by `displacement`, moving with `velocity` and
    /// turning with angular velocity `omega` (rad/s).
    pub fn about_axis(
        center: glam::DVec3,
        displacement: glam::DVec3,
        axis: glam::DVec3,
        angle: f64,
        velocity: glam::DVec3,
        omega: glam::DVec3,
    ) -> Self {
        let m = glam::DMat3::from_axis_angle(axis.normalize(), angle);
        let r = |i: usize| [m.x_axis[i], m.y_axis[i], m.z_axis[i]];
        Self {
            center,
            displacement,
            rotation: [r(0), r(1), r(2)],
            velocity,
            angular_velocity: omega.to_array(),
        }
    }
}

/// A prescribed rigid motion: the body's transform and velocity at each time.
///
/// One method is required. Any `Fn(f64) -> Kinematics<V>` closure is a motion, so a
/// gate lifted at 0.5 m/s after t = 0.1 s is
///
/// ```
/// use mps::dynamics::{Kinematics, Motion};
/// use mps::glam::DVec2;
///
/// let lift = |t: f64| {
///     let s = (t - 0.1).max(0.0);
///     let v = if t > 0.1 { 0.5 } else { 0.0 };
///     Kinematics::translation(DVec2::new(0.0, 0.5 * s), DVec2::new(0.0, v))
/// };
/// assert!((lift.kinematics(0.3).displacement.y - 0.1).abs() < 1e-15);
/// assert_eq!(lift.velocity_at(0.3, DVec2::ZERO), DVec2::new(0.0, 0.5));
/// ```
pub trait Motion<V: Vector>: Send + Sync {
    /// The body's transform and velocity at time `t` (s).
    fn kinematics(&self, t: f64) -> Kinematics<V>;

    /// Where the point `p` of the body as built is at time `t`.
    fn place(&self, t: f64, p: V) -> V {
        self.kinematics(t).place(p)
    }

    /// The body's velocity at time `t` at the point `q` where it is then.
    fn velocity_at(&self, t: f64, q: V) -> V {
        self.kinematics(t).velocity_at(q)
    }
}

impl<V: Vector, F: Fn(f64) -> Kinematics<V> + Send + Sync> Motion<V> for F {
    fn kinematics(&self, t: f64) -> Kinematics<V> {
        self(t)
    }
}

/// Why a motion's definition is invalid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MotionError {
    /// A table needs at least two rows.
    #[error("a motion table needs at least 2 rows, got {rows}")]
    TooFewRows {
        /// Rows given.
        rows: usize,
    },
    /// The times of a table must increase strictly.
    #[error("motion table row {row}: time {time} s does not follow {previous} s")]
    TimesNotIncreasing {
        /// The row.
        row: usize,
        /// Its time (s).
        time: f64,
        /// The previous row's time (s).
        previous: f64,
    },
    /// A drive record's file cannot be read.
    #[error("cannot read the motion table {path}: {reason}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        reason: String,
    },
    /// A line of a drive record's file is not a row of the table.
    #[error("motion table file line {line}: {reason}")]
    Parse {
        /// Line number (1 for the first).
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A value is not finite, or out of its range.
    #[error("{field} = {value} is invalid: expected {expected}")]
    InvalidField {
        /// Which field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
}

/// A translation interpolated linearly between (time, displacement) rows, as a wave
/// maker's or a gate's drive record comes. Before the first row the body holds the first
/// displacement, after the last one the last, at rest; between rows it moves at the
/// rows' constant velocity.
///
/// A record of another quantity drives a motion through a closure: a flap wave maker
/// hinged at its foot, from a table of its angle,
///
/// ```
/// use mps::dynamics::{Kinematics, Motion, Table};
/// use mps::glam::DVec2;
///
/// // The angle (rad) as the first component: 0 at rest, 0.1 rad forward after 0.5 s.
/// let angle = Table::new([(0.0, DVec2::ZERO), (0.5, DVec2::new(-0.1, 0.0))])?;
/// let hinge = DVec2::new(0.0, 0.0);
/// let flap = move |t: f64| {
///     let a = angle.kinematics(t);
///     Kinematics::planar(hinge, DVec2::ZERO, a.displacement.x, DVec2::ZERO, a.velocity.x)
/// };
/// // At 0.25 s the flap's tip, 0.5 m above the hinge, has turned 0.05 rad clockwise
/// // and moves forward at 0.5 m × 0.2 rad/s.
/// let tip = flap.place(0.25, DVec2::new(0.0, 0.5));
/// assert!((tip.x - 0.5 * 0.05f64.sin()).abs() < 1e-15);
/// assert!((flap.velocity_at(0.25, tip).x - 0.5 * 0.2 * 0.05f64.cos()).abs() < 1e-15);
/// # Ok::<(), mps::dynamics::MotionError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Table<V: Vector> {
    times: Vec<f64>,
    displacements: Vec<V>,
}

impl<V: Vector> Table<V> {
    /// A table of `(time, displacement)` rows.
    ///
    /// # Errors
    ///
    /// [`MotionError`] for fewer than two rows, times that do not increase strictly, or a
    /// value that is not finite.
    pub fn new(rows: impl IntoIterator<Item = (f64, V)>) -> Result<Self, MotionError> {
        let (times, displacements): (Vec<f64>, Vec<V>) = rows.into_iter().unzip();
        if times.len() < 2 {
            return Err(MotionError::TooFewRows { rows: times.len() });
        }
        for (row, (&t, d)) in times.iter().zip(&displacements).enumerate() {
            if let Some(&value) = std::iter::once(&t)
                .chain(&d.to_vec())
                .find(|x| !x.is_finite())
            {
                return Err(MotionError::InvalidField {
                    field: "table row",
                    value,
                    expected: "finite",
                });
            }
            if row > 0 && t <= times[row - 1] {
                return Err(MotionError::TimesNotIncreasing {
                    row,
                    time: t,
                    previous: times[row - 1],
                });
            }
        }
        Ok(Self {
            times,
            displacements,
        })
    }

    /// A table from a text file of rows `t d₁ … d_d` (time in s, then the displacement's
    /// d components in m), the numbers separated by spaces, tabs or commas; blank lines,
    /// lines beginning with `#`, one header line before the first row and a UTF-8
    /// byte-order mark are skipped.
    ///
    /// # Errors
    ///
    /// [`MotionError::Read`] when the file cannot be read, [`MotionError::Parse`] for a
    /// line that is not 1 + d numbers, else as [`Table::new`].
    pub fn read(path: impl AsRef<Path>) -> Result<Self, MotionError> {
        let rows = read_rows(path.as_ref(), 1 + V::DIM, "(t and the displacement)")?;
        Self::new(rows.iter().map(|r| (r[0], V::from_fn(|k| r[1 + k]))))
    }

    /// A table from a text file of rows `t s`, as a wave maker's drive record is written:
    /// the displacement s (m) along `direction` (a unit vector: the paddle's stroke, a
    /// gate's lift) at time t (s). The file is read as by [`Table::read`].
    ///
    /// ```
    /// use mps::dynamics::{Motion, Table};
    /// use mps::glam::DVec2;
    ///
    /// let path = std::env::temp_dir().join(format!("mps-paddle-{}.csv", std::process::id()));
    /// std::fs::write(&path, "t [s], stroke [m]\n0, 0\n0.5, 0.1\n1.0, 0.1\n")?;
    /// let paddle = Table::read_along(&path, DVec2::X)?;
    /// // Halfway through the first row's interval: 0.05 m along x, at 0.2 m/s.
    /// let k = paddle.kinematics(0.25);
    /// assert!((k.displacement.x - 0.05).abs() < 1e-15 && (k.velocity.x - 0.2).abs() < 1e-15);
    /// # std::fs::remove_file(&path)?;
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    ///
    /// As [`Table::read`], for rows of 2 numbers; [`MotionError::InvalidField`] for a
    /// direction that is not a finite unit vector.
    pub fn read_along(path: impl AsRef<Path>, direction: V) -> Result<Self, MotionError> {
        let length = direction.length();
        if !(length.is_finite() && (length - 1.0).abs() <= 1e-9) {
            return Err(MotionError::InvalidField {
                field: "direction (its length)",
                value: length,
                expected: "a unit vector",
            });
        }
        let rows = read_rows(path.as_ref(), 2, "(t, s)")?;
        Self::new(rows.iter().map(|r| (r[0], direction * r[1])))
    }
}

/// The rows of `columns` numbers of the text file at `path` (see [`Table::read`]).
fn read_rows(path: &Path, columns: usize, meaning: &str) -> Result<Vec<Vec<f64>>, MotionError> {
    let text = std::fs::read_to_string(path).map_err(|e| MotionError::Read {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    crate::text::number_rows(&text, columns, meaning)
        .map_err(|(line, reason)| MotionError::Parse { line, reason })
}

impl<V: Vector> Motion<V> for Table<V> {
    fn kinematics(&self, t: f64) -> Kinematics<V> {
        let n = self.times.len();
        if t <= self.times[0] {
            return Kinematics::translation(self.displacements[0], V::ZERO);
        }
        if t >= self.times[n - 1] {
            return Kinematics::translation(self.displacements[n - 1], V::ZERO);
        }
        // The row k with times[k] <= t < times[k + 1].
        let k = self.times.partition_point(|&s| s <= t) - 1;
        let (t0, t1) = (self.times[k], self.times[k + 1]);
        let (d0, d1) = (self.displacements[k], self.displacements[k + 1]);
        let velocity = (d1 - d0) * (1.0 / (t1 - t0));
        Kinematics::translation(d0 + velocity * (t - t0), velocity)
    }
}

/// The solitary wave whose passage a [`SolitaryPiston`] follows: both have
/// η = A sech²(k (x − c t)) and c = √(g (h + A)), and differ in the wave number k.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum SolitaryTheory {
    /// Boussinesq's (1871) wave, k = √(3A / (4h³)): Goring's (1978) procedure, the
    /// laboratories' usual one.
    #[default]
    Boussinesq,
    /// Rayleigh's (1876) wave, k = √(3A / (4h² (h + A))), longer by √(1 + A/h): the
    /// procedure of Guizien & Barthélemy (2002, J. Hydraulic Res. 40(3)), whose waves
    /// lose less of their amplitude while they form in front of the paddle than
    /// Goring's. Measured in the rung-5 flume at h/60 with particle shifting
    /// (docs/validation.md, rung 5): its crest within 5% of A at every gauge from 10 h to
    /// 30 h for A/h = 0.1, 0.2 and 0.3, where Boussinesq's wave comes 6.0% low at 30 h
    /// for A/h = 0.2 and 4.0–6.6% low for 0.3. Prefer it where the wave's height matters
    /// at A/h ≥ 0.2.
    Rayleigh,
}

/// The piston path that makes a solitary wave of amplitude A in still water of depth h
/// (Goring 1978): the paddle moves with the water under the wave's crest as it passes,
/// dX/dt = c η(X, t) / (h + η(X, t)), with η = A sech²(k (c (t − t₀) − X)),
/// c = √(g (h + A)) and k the wave number of the [`SolitaryTheory`] (Boussinesq's
/// k = √(3A/4h³) unless [`SolitaryPiston::with_theory`] says otherwise). It starts at
/// rest at X = 0, moves along +x by the stroke S = 2A / (k h) (√(16Ah/3) for
/// Boussinesq's wave; in the limit of a long run); the wave's peak passes the paddle's
/// start x = 0 at t₀ = (3.8 + A/h) / (k c), half of Goring's stroke duration.
#[derive(Clone, Debug, PartialEq)]
pub struct SolitaryPiston {
    /// Wave amplitude A (m).
    pub amplitude: f64,
    /// Still-water depth h (m).
    pub depth: f64,
    /// Gravity |g| (m/s²).
    pub gravity: f64,
    theory: SolitaryTheory,
    table: Vec<(f64, f64)>,
    dt: f64,
}

impl SolitaryPiston {
    /// The piston for amplitude `amplitude` in water of depth `depth` under gravity
    /// `gravity` (its magnitude), its path integrated once with RK4 at 10⁻⁴ of the stroke
    /// time, to 2 t₀.
    ///
    /// # Errors
    ///
    /// [`MotionError::InvalidField`] for a non-positive or non-finite depth or gravity,
    /// or an amplitude outside (0, 0.78 h] (the highest solitary wave).
    pub fn new(amplitude: f64, depth: f64, gravity: f64) -> Result<Self, MotionError> {
        Self::with_theory(amplitude, depth, gravity, SolitaryTheory::Boussinesq)
    }

    /// [`SolitaryPiston::new`] for the wave of `theory`.
    ///
    /// # Errors
    ///
    /// As [`SolitaryPiston::new`].
    pub fn with_theory(
        amplitude: f64,
        depth: f64,
        gravity: f64,
        theory: SolitaryTheory,
    ) -> Result<Self, MotionError> {
        for (field, value) in [("depth", depth), ("gravity", gravity)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(MotionError::InvalidField {
                    field,
                    value,
                    expected: "finite and > 0",
                });
            }
        }
        if !(amplitude > 0.0 && amplitude <= 0.78 * depth) {
            return Err(MotionError::InvalidField {
                field: "amplitude",
                value: amplitude,
                expected: "in (0, 0.78 depth]",
            });
        }
        let mut piston = Self {
            amplitude,
            depth,
            gravity,
            theory,
            table: Vec::new(),
            dt: 0.0,
        };
        let t_end = 2.0 * piston.peak_time();
        let steps = 10_000;
        let dt = t_end / steps as f64;
        let mut x = 0.0;
        piston.table.push((0.0, 0.0));
        for s in 0..steps {
            let t = s as f64 * dt;
            let f = |t: f64, x: f64| piston.speed(t, x);
            let k1 = f(t, x);
            let k2 = f(t + 0.5 * dt, x + 0.5 * dt * k1);
            let k3 = f(t + 0.5 * dt, x + 0.5 * dt * k2);
            let k4 = f(t + dt, x + dt * k3);
            x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            piston.table.push((t + dt, x));
        }
        piston.dt = dt;
        Ok(piston)
    }

    /// The wave's celerity c = √(g (h + A)) (m/s).
    pub fn celerity(&self) -> f64 {
        (self.gravity * (self.depth + self.amplitude)).sqrt()
    }

    /// The solitary wave the paddle follows.
    pub fn theory(&self) -> SolitaryTheory {
        self.theory
    }

    /// The wave number k (1/m): √(3A / (4h³)) for Boussinesq's wave,
    /// √(3A / (4h² (h + A))) for Rayleigh's.
    pub fn wave_number(&self) -> f64 {
        let (a, h) = (self.amplitude, self.depth);
        match self.theory {
            SolitaryTheory::Boussinesq => (3.0 * a / (4.0 * h.powi(3))).sqrt(),
            SolitaryTheory::Rayleigh => (3.0 * a / (4.0 * h * h * (h + a))).sqrt(),
        }
    }

    /// t₀ = (3.8 + A/h) / (k c) (s): when the crest passes x = 0, the paddle's start.
    pub fn peak_time(&self) -> f64 {
        (3.8 + self.amplitude / self.depth) / (self.wave_number() * self.celerity())
    }

    /// The stroke S = 2A / (k h) (m), where the paddle ends: the wave's volume
    /// ∫ η dx = 2A/k over the depth (√(16Ah/3) for Boussinesq's wave).
    pub fn stroke(&self) -> f64 {
        2.0 * self.amplitude / (self.wave_number() * self.depth)
    }

    /// The free-surface elevation η = A sech²(k (c (t − t₀) − x)) of the generated wave
    /// at position `x` measured from the paddle's start, at time `t`.
    pub fn elevation(&self, t: f64, x: f64) -> f64 {
        let arg = self.wave_number() * (self.celerity() * (t - self.peak_time()) - x);
        self.amplitude / arg.cosh().powi(2)
    }

    /// dX/dt = c η / (h + η) at the paddle.
    fn speed(&self, t: f64, x: f64) -> f64 {
        let eta = self.elevation(t, x);
        self.celerity() * eta / (self.depth + eta)
    }

    /// The paddle's position X(t) along x.
    pub fn position(&self, t: f64) -> f64 {
        if t <= 0.0 {
            return 0.0;
        }
        let last = self.table[self.table.len() - 1];
        if t >= last.0 {
            return last.1;
        }
        let k = ((t / self.dt) as usize).min(self.table.len() - 2);
        let (t0, x0) = self.table[k];
        let (t1, x1) = self.table[k + 1];
        x0 + (x1 - x0) * (t - t0) / (t1 - t0)
    }
}

impl<V: Vector> Motion<V> for SolitaryPiston {
    /// A translation along x by X(t), with velocity dX/dt from the path's equation (zero
    /// before t = 0 and after the table's end).
    fn kinematics(&self, t: f64) -> Kinematics<V> {
        let x = self.position(t);
        let end = self.table[self.table.len() - 1].0;
        let u = if t > 0.0 && t < end {
            self.speed(t, x)
        } else {
            0.0
        };
        Kinematics::translation(V::unit(0) * x, V::unit(0) * u)
    }
}

/// A shared handle to a boxed motion, for the builder.
pub(crate) type SharedMotion<V> = std::sync::Arc<dyn Motion<V>>;

impl<V: Vector> fmt::Debug for dyn Motion<V> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("dyn Motion")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use glam::{DVec2, DVec3};

    #[test]
    fn rigid_acceleration_has_centre_tangential_and_centripetal_parts() {
        // 2D: ω = 2, ω̇ = 3 about the plane's normal, at r = (1, 0) from the centre:
        // ω̇ × r = (0, 3), ω × (ω × r) = −ω² r = (−4, 0).
        let field = RigidAcceleration {
            linear: DVec2::new(0.1, 0.2),
            angular: [0.0, 0.0, 3.0],
            angular_velocity: [0.0, 0.0, 2.0],
            center: DVec2::new(0.5, 0.5),
        };
        let a = field.at(DVec2::new(1.5, 0.5));
        assert_relative_eq!(a.x, 0.1 - 4.0, epsilon = 1e-14);
        assert_relative_eq!(a.y, 0.2 + 3.0, epsilon = 1e-14);
        // 3D, a turn about the axis (1, 1, 0)/√2: the centripetal part is −ω² times the
        // distance from the axis, the part of r along the axis gives none.
        let (w, axis) = (1.5, DVec3::new(1.0, 1.0, 0.0).normalize());
        let field = RigidAcceleration {
            linear: DVec3::ZERO,
            angular: [0.0; 3],
            angular_velocity: (axis * w).to_array(),
            center: DVec3::ZERO,
        };
        let r = DVec3::new(2.0, 0.0, 0.5);
        let across = r - axis * r.dot(axis);
        let a = field.at(r);
        for k in 0..3 {
            assert_relative_eq!(a[k], -w * w * across[k], epsilon = 1e-13);
        }
        // A solid that does not turn has its centre's acceleration everywhere, to the bit.
        let still = RigidAcceleration {
            linear: DVec3::new(0.3, -9.81, 1e-17),
            ..RigidAcceleration::NONE
        };
        assert_eq!(still.at(DVec3::new(4.0, 5.0, 6.0)), still.linear);
        assert_eq!(RigidAcceleration::<DVec2>::NONE.at(DVec2::ONE), DVec2::ZERO);
    }

    #[test]
    fn table_interpolates_and_holds_its_ends() {
        let t = Table::new([(1.0, DVec2::ZERO), (3.0, DVec2::new(0.4, -0.2))]).unwrap();
        let k = Motion::<DVec2>::kinematics(&t, 2.0);
        assert_relative_eq!(k.displacement.x, 0.2, epsilon = 1e-15);
        assert_relative_eq!(k.displacement.y, -0.1, epsilon = 1e-15);
        assert_relative_eq!(k.velocity.x, 0.2, epsilon = 1e-15);
        assert_eq!(t.kinematics(0.0).displacement, DVec2::ZERO);
        assert_eq!(t.kinematics(0.0).velocity, DVec2::ZERO);
        assert_eq!(t.kinematics(5.0).displacement, DVec2::new(0.4, -0.2));
        assert_eq!(t.kinematics(5.0).velocity, DVec2::ZERO);
    }

    #[test]
    fn bad_tables_are_typed_errors() {
        assert_eq!(
            Table::new([(0.0, DVec2::ZERO)]),
            Err(MotionError::TooFewRows { rows: 1 })
        );
        assert!(matches!(
            Table::new([(0.0, DVec2::ZERO), (0.0, DVec2::X)]),
            Err(MotionError::TimesNotIncreasing { row: 1, .. })
        ));
        assert!(matches!(
            Table::new([(0.0, DVec2::ZERO), (1.0, DVec2::new(f64::NAN, 0.0))]),
            Err(MotionError::InvalidField { .. })
        ));
    }

    /// place and locate are inverse, and the velocity of a point is the time derivative
    /// of its placed position (central difference, error O(h²)).
    fn check_rigid<V: Vector>(motion: impl Fn(f64) -> Kinematics<V>, p: V) {
        let t = 0.7;
        let k = motion(t);
        let q = k.place(p);
        let back = k.locate(q);
        for a in 0..V::DIM {
            assert_relative_eq!(back.get(a), p.get(a), epsilon = 1e-12);
        }
        let h = 1e-6;
        let dq = (motion(t + h).place(p) - motion(t - h).place(p)) * (0.5 / h);
        let v = k.velocity_at(q);
        for a in 0..V::DIM {
            assert_relative_eq!(v.get(a), dq.get(a), epsilon = 1e-6);
        }
    }

    #[test]
    fn planar_rotation_is_rigid_and_its_velocity_is_omega_cross_r() {
        let c = DVec2::new(0.3, 0.1);
        let motion = |t: f64| {
            Kinematics::planar(
                c,
                DVec2::new(0.5 * t, 0.2 * t * t),
                1.3 * t,
                DVec2::new(0.5, 0.4 * t),
                1.3,
            )
        };
        check_rigid(motion, DVec2::new(0.9, -0.4));
    }

    #[test]
    fn rotation_about_an_axis_is_rigid_and_its_velocity_is_omega_cross_r() {
        let axis = DVec3::new(1.0, 2.0, -0.5).normalize();
        let motion = move |t: f64| {
            Kinematics::about_axis(
                DVec3::new(0.1, 0.2, 0.3),
                DVec3::new(0.0, 0.0, -t),
                axis,
                0.8 * t,
                DVec3::new(0.0, 0.0, -1.0),
                axis * 0.8,
            )
        };
        check_rigid(motion, DVec3::new(-0.2, 0.5, 1.1));
    }

    #[test]
    fn goring_piston_travels_its_stroke_with_the_crest_speed() {
        let (a, h, g) = (0.02, 0.1, 9.81);
        let p = SolitaryPiston::new(a, h, g).unwrap();
        // The stroke S = √(16Ah/3) is ∫ c η/(h + η) dt over the whole wave, the limit
        // of X(t); at 2 t₀ the wave's tail beyond ±(3.8 + A/h)/k carries under 0.2% of
        // its volume.
        let end: DVec2 = p.place(2.5 * p.peak_time(), DVec2::ZERO);
        assert_relative_eq!(end.x, p.stroke(), max_relative = 0.02);
        assert_eq!(end.y, 0.0);
        // The paddle moves with the water under the wave: dX/dt = c η / (h + η) at X.
        let (t0, x0) = (p.peak_time(), p.position(p.peak_time()));
        let eta = p.elevation(t0, x0);
        assert!(eta > 0.9 * a, "η at the paddle at t₀ = {eta}");
        let u: DVec2 = p.velocity_at(t0, DVec2::new(x0, 0.0));
        assert_relative_eq!(u.x, p.celerity() * eta / (h + eta), max_relative = 1e-12);
        // The velocity is the path's derivative.
        let t = 0.6 * p.peak_time();
        let dh = 1e-5;
        let dx = (p.position(t + dh) - p.position(t - dh)) / (2.0 * dh);
        let k: Kinematics<DVec2> = p.kinematics(t);
        assert_relative_eq!(k.velocity.x, dx, max_relative = 1e-4);
        assert!(SolitaryPiston::new(0.1, 0.1, g).is_err());
        assert!(SolitaryPiston::new(0.01, 0.0, g).is_err());
    }

    #[test]
    fn rayleigh_piston_makes_the_longer_wave_with_the_longer_stroke() {
        let (a, h, g) = (0.03, 0.1, 9.81);
        let boussinesq = SolitaryPiston::new(a, h, g).unwrap();
        let p = SolitaryPiston::with_theory(a, h, g, SolitaryTheory::Rayleigh).unwrap();
        assert_eq!(p.theory(), SolitaryTheory::Rayleigh);
        // k = √(3A / (4h²(h + A))): the Boussinesq wave's over √(1 + A/h).
        assert_relative_eq!(
            p.wave_number(),
            boussinesq.wave_number() / (1.0f64 + a / h).sqrt(),
            max_relative = 1e-12
        );
        assert_relative_eq!(
            p.stroke(),
            (16.0 * a * (h + a) / 3.0).sqrt(),
            max_relative = 1e-12
        );
        assert_relative_eq!(p.celerity(), boussinesq.celerity(), max_relative = 1e-15);
        let end: DVec2 = p.place(2.5 * p.peak_time(), DVec2::ZERO);
        assert_relative_eq!(end.x, p.stroke(), max_relative = 0.02);
        let (t0, x0) = (p.peak_time(), p.position(p.peak_time()));
        let u: DVec2 = p.velocity_at(t0, DVec2::new(x0, 0.0));
        let eta = p.elevation(t0, x0);
        assert_relative_eq!(u.x, p.celerity() * eta / (h + eta), max_relative = 1e-12);
        assert!(SolitaryPiston::with_theory(0.1, 0.1, g, SolitaryTheory::Rayleigh).is_err());
    }
}
