//! Floating rigid bodies: moved by gravity and by the fluid's pressure force and torque.
//!
//! A floating body is an obstacle whose motion is not prescribed but integrated: 3
//! degrees of freedom in 2D (x, y, the turn in the plane), 6 in 3D. Its mass and inertia
//! come from a density and its shape (filled on the scene's lattice: the body the
//! particles represent) or are given.
//!
//! The scheme is symplectic Euler, staggered with the fluid's step as the fluid's own
//! correction is: after step n + 1 has solved Pⁿ⁺¹, the force F and torque τ of that
//! pressure on the body's faces (the obstacle force, Adami et al. 2012, with the body's
//! acceleration in the extrapolation) update its velocity first,
//! Vⁿ⁺¹ = Vⁿ + Δt (F/m + g), ωⁿ⁺¹ = ωⁿ + Δt I⁻¹ (τ − ω × I ω), and then its pose,
//! xⁿ⁺¹ = xⁿ + Δt Vⁿ⁺¹, Rⁿ⁺¹ = exp(Δt ωⁿ⁺¹) Rⁿ. It is explicit in the coupling (the body
//! moves with the pressure of the step just solved, the fluid sees the body where it has
//! moved at the next step); it needs no second pressure solve. Such a partitioned
//! scheme is unstable for bodies much lighter than the water they push (the added-mass
//! limit): the buoyancy case's 2D box, released half submerged, floated upright from 500
//! down to 20 kg/m³ and was thrown out, as a typed error, at 10 kg/m³ and below
//! (docs/validation.md, Buoyancy, "Lighter bodies").
//!
//! Contact: after each update the body's wall particles must stay l₀/2 or more outside
//! every other solid (its surface on or outside theirs). Where they do not, impulses at
//! the contact points stop the approach, turning the body as well as moving it, and the
//! body is moved out (see [`contact`](crate::dynamics::contact)), so a heavy body comes
//! to rest on the floor instead of passing through it, and one that lands on a corner
//! tips over onto a face.

use crate::dynamics::motion::Kinematics;
use crate::space::{Vector, cross, to3};

/// What a floating body weighs.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Floating<V: Vector> {
    /// A uniform body of this density (kg/m³); its mass, centre of mass and inertia are
    /// those of the body its particles represent: the lattice points the solid owns
    /// (inside it, or within l₀/2 outside it), a cell of l₀ᵈ each. For a shape whose
    /// faces lie between lattice planes that is the shape itself; a face on a lattice
    /// plane moves out by l₀/2 (see [`Simulation::scene_report`](crate::Simulation::scene_report)).
    Density(f64),
    /// A body of `mass` (kg; per metre of depth in 2D), centre of mass `center` (where it
    /// is as built) and inertia tensor `inertia` about that centre (kg m², row-major; in
    /// 2D only the third diagonal entry, about the plane's normal, is read). `build()`
    /// rejects what no body weighs: a centre outside the shape's box (grown by l₀/2), and
    /// in 3D a tensor that is not symmetric, not positive definite, or whose principal
    /// moments break the triangle inequality.
    Given {
        /// Mass (kg).
        mass: f64,
        /// Centre of mass, as built (m).
        center: V,
        /// Inertia tensor about the centre of mass (kg m²).
        inertia: [[f64; 3]; 3],
    },
}

type M3 = [[f64; 3]; 3];

fn mat_vec(m: &M3, v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| (0..3).map(|j| m[i][j] * v[j]).sum())
}

fn mat_mul(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

fn transpose(m: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| m[j][i]))
}

/// The inverse of a symmetric positive definite 3 × 3 matrix (by its adjugate).
fn inverse(m: &M3) -> Option<M3> {
    let c = |i: usize, j: usize| {
        let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
        let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
        m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]
    };
    let det: f64 = (0..3).map(|j| m[0][j] * c(0, j)).sum();
    if !(det.is_finite() && det > 0.0) {
        return None;
    }
    Some(std::array::from_fn(|i| {
        std::array::from_fn(|j| c(j, i) / det)
    }))
}

/// The rotation by the vector `w` (its length is the angle, in radians), by Rodrigues'
/// formula.
fn rotation(w: [f64; 3]) -> M3 {
    let angle = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    let mut r = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    if angle == 0.0 {
        return r;
    }
    let k = w.map(|x| x / angle);
    let (s, c) = angle.sin_cos();
    let kx = [[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] += s * kx[i][j] + (1.0 - c) * (k[i] * k[j] - if i == j { 1.0 } else { 0.0 });
        }
    }
    r
}

/// The number of values of one floating body's state in a checkpoint.
pub(crate) const VALUES: usize = 24;

/// The state of one floating body: what it weighs and where it is.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct FloatingState<V: Vector> {
    pub mass: f64,
    /// Inertia about the centre of mass, in the body's frame as built.
    pub inverse_inertia: M3,
    pub inertia: M3,
    /// The centre of mass as built.
    pub center: V,
    pub displacement: V,
    pub rotation: M3,
    pub velocity: V,
    pub omega: [f64; 3],
    /// The acceleration of the last update (for the face pressure's extrapolation).
    pub acceleration: V,
    /// The angular acceleration ω̇ of the last update (the same).
    pub angular_acceleration: [f64; 3],
}

impl<V: Vector> FloatingState<V> {
    /// A body at rest where it was built. `None` when the inertia is not positive definite.
    pub fn new(mass: f64, center: V, inertia: M3) -> Option<Self> {
        let inertia = if V::DIM == 2 {
            // Only the turn in the plane moves; the other axes are inert placeholders.
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, inertia[2][2]]]
        } else {
            inertia
        };
        Some(Self {
            mass,
            inverse_inertia: inverse(&inertia)?,
            inertia,
            center,
            displacement: V::ZERO,
            rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            velocity: V::ZERO,
            omega: [0.0; 3],
            acceleration: V::ZERO,
            angular_acceleration: [0.0; 3],
        })
    }

    /// Where it is and how it moves now.
    pub fn kinematics(&self) -> Kinematics<V> {
        Kinematics {
            center: self.center,
            displacement: self.displacement,
            rotation: self.rotation,
            velocity: self.velocity,
            angular_velocity: self.omega,
        }
    }

    /// The centre of mass where it is now.
    pub fn position(&self) -> V {
        self.center + self.displacement
    }

    /// One symplectic Euler step of `dt` under the force `force` and torque `torque`
    /// (about the centre of mass) and gravity `gravity`.
    pub fn advance(&mut self, dt: f64, force: V, torque: [f64; 3], gravity: V) {
        let a = force * (1.0 / self.mass) + gravity;
        self.acceleration = a;
        self.velocity += a * dt;
        let r = &self.rotation;
        let world_inertia = mat_mul(&mat_mul(r, &self.inertia), &transpose(r));
        let gyro = cross(self.omega, mat_vec(&world_inertia, self.omega));
        let alpha = mat_vec(
            &self.world_inverse_inertia(),
            std::array::from_fn(|k| torque[k] - gyro[k]),
        );
        for (w, a) in self.omega.iter_mut().zip(alpha) {
            *w += dt * a;
        }
        self.angular_acceleration = alpha;
        self.keep_in_plane();
        self.displacement += self.velocity * dt;
        self.rotation = mat_mul(&rotation(self.omega.map(|w| w * dt)), &self.rotation);
    }

    /// The inverse inertia about the centre of mass in the world frame, R I⁻¹ Rᵀ.
    fn world_inverse_inertia(&self) -> M3 {
        let r = &self.rotation;
        mat_mul(&mat_mul(r, &self.inverse_inertia), &transpose(r))
    }

    /// The velocity of the body's point now at `q`, V + ω × (q − x).
    pub fn velocity_at(&self, q: V) -> V {
        self.kinematics().velocity_at(q)
    }

    /// In 2D only the turn in the plane moves (ω and ω̇ about the plane's normal).
    fn keep_in_plane(&mut self) {
        if V::DIM == 2 {
            for w in [&mut self.omega, &mut self.angular_acceleration] {
                w[0] = 0.0;
                w[1] = 0.0;
            }
        }
    }

    /// K = 1/m + n·((I⁻¹ (r × n)) × r), r = q − x: the change of the normal velocity at
    /// `q` per unit impulse along the unit normal `n` there.
    pub fn inverse_effective_mass(&self, q: V, n: V) -> f64 {
        let (r, n3) = (to3(q - self.position()), to3(n));
        let turn = cross(mat_vec(&self.world_inverse_inertia(), cross(r, n3)), r);
        1.0 / self.mass + (0..3).map(|k| n3[k] * turn[k]).sum::<f64>()
    }

    /// Moves the pose on by what the velocity gained since it was `velocity` and `omega`,
    /// over `dt`: as if the last [`advance`](Self::advance) had moved it with the velocity
    /// it has now.
    pub fn redrift(&mut self, velocity: V, omega: [f64; 3], dt: f64) {
        let dv = self.velocity - velocity;
        let dw: [f64; 3] = std::array::from_fn(|k| (self.omega[k] - omega[k]) * dt);
        if dv == V::ZERO && dw == [0.0; 3] {
            return;
        }
        self.displacement += dv * dt;
        // The turn about the centre of mass: R ← exp(Δω Δt) R (exact in the plane).
        self.rotation = mat_mul(&rotation(dw), &self.rotation);
    }

    /// Applies the impulse `j` (N s) at the point now at `q`: V += j/m, ω += I⁻¹ (r × j).
    pub fn apply_impulse(&mut self, q: V, j: V) {
        self.velocity += j * (1.0 / self.mass);
        let spin = mat_vec(
            &self.world_inverse_inertia(),
            cross(to3(q - self.position()), to3(j)),
        );
        for (w, dw) in self.omega.iter_mut().zip(spin) {
            *w += dw;
        }
        self.keep_in_plane();
    }

    /// The state as numbers, for checkpoints: displacement, rotation, velocity, ω,
    /// acceleration and ω̇ ([`VALUES`] = 3 + 9 + 3 + 3 + 3 + 3 values).
    pub fn to_values(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(VALUES);
        out.extend(to3(self.displacement));
        out.extend(self.rotation.iter().flatten());
        out.extend(to3(self.velocity));
        out.extend(self.omega);
        out.extend(to3(self.acceleration));
        out.extend(self.angular_acceleration);
        out
    }

    /// Restores the state from [`to_values`](Self::to_values); `false` if the count is
    /// wrong.
    pub fn set_values(&mut self, values: &[f64]) -> bool {
        if values.len() != VALUES {
            return false;
        }
        let v = |at: usize| V::from_fn(|k| values[at + k]);
        self.displacement = v(0);
        self.rotation = std::array::from_fn(|i| std::array::from_fn(|j| values[3 + 3 * i + j]));
        self.velocity = v(12);
        self.omega = [values[15], values[16], values[17]];
        self.acceleration = v(18);
        self.angular_acceleration = [values[21], values[22], values[23]];
        true
    }
}

/// Why a given inertia tensor I (about the centre of mass) is not that of a body, with
/// the entry or quantity that shows it; `None` when it is. In 2D only I₃₃, the moment
/// about the plane's normal, is read: it must be positive. In 3D I must be finite,
/// symmetric, positive definite, and each principal moment at most the sum of the other
/// two: the second moment of the mass, S = ½ tr(I) 1 − I = Σ m r rᵀ, is positive
/// semi-definite (a body's moments obey the triangle inequality).
pub(crate) fn invalid_inertia(inertia: &[[f64; 3]; 3], dim: usize) -> Option<(f64, &'static str)> {
    if dim == 2 {
        let i = inertia[2][2];
        return (!(i.is_finite() && i > 0.0)).then_some((i, "inertia[2][2] finite and > 0"));
    }
    let entries = inertia.iter().flatten();
    if let Some(&v) = entries.clone().find(|v| !v.is_finite()) {
        return Some((v, "finite"));
    }
    let scale = entries.fold(0.0_f64, |m, v| m.max(v.abs()));
    let tolerance = 1e-9 * scale;
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        if (inertia[i][j] - inertia[j][i]).abs() > tolerance {
            return Some((inertia[i][j], "a symmetric tensor"));
        }
    }
    let m = |i: usize, j: usize| inertia[i][j];
    let minor2 = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
    let det = m(0, 0) * (m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1))
        - m(0, 1) * (m(1, 0) * m(2, 2) - m(1, 2) * m(2, 0))
        + m(0, 2) * (m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0));
    if let Some(&v) = [m(0, 0), minor2, det].iter().find(|&&v| v <= 0.0) {
        return Some((v, "a positive definite tensor (its leading minors > 0)"));
    }
    // S = ½ tr(I) 1 − I must be positive semi-definite: its principal minors ≥ 0, to
    // round-off.
    let half = 0.5 * (m(0, 0) + m(1, 1) + m(2, 2));
    let s = |i: usize, j: usize| if i == j { half - m(i, j) } else { -m(i, j) };
    let minor = |i: usize, j: usize| s(i, i) * s(j, j) - s(i, j) * s(j, i);
    let det_s = s(0, 0) * minor(1, 2) - s(0, 1) * (s(1, 0) * s(2, 2) - s(1, 2) * s(2, 0))
        + s(0, 2) * (s(1, 0) * s(2, 1) - s(1, 1) * s(2, 0));
    let checks = [
        (s(0, 0), tolerance),
        (s(1, 1), tolerance),
        (s(2, 2), tolerance),
        (minor(0, 1), tolerance * scale),
        (minor(0, 2), tolerance * scale),
        (minor(1, 2), tolerance * scale),
        (det_s, tolerance * scale * scale),
    ];
    checks.iter().find(|(v, tol)| *v < -tol).map(|&(v, _)| {
        (
            v,
            "the inertia of a mass distribution: each principal moment at most the sum \
             of the other two",
        )
    })
}

/// Mass, centre of mass and inertia tensor (about that centre) of particles `points` of
/// volume `cell` each (l₀ᵈ) and density `density`: each particle a small cube (square in
/// 2D) of side l₀, whose own inertia m l₀²/6 about each axis is added.
pub(crate) fn mass_properties<V: Vector>(
    points: &[V],
    cell: f64,
    l0: f64,
    density: f64,
) -> (f64, V, M3) {
    let m = density * cell;
    let mass = m * points.len() as f64;
    let n = points.len().max(1) as f64;
    let center = points.iter().fold(V::ZERO, |a, &p| a + p) * (1.0 / n);
    let mut inertia = [[0.0; 3]; 3];
    for &p in points {
        let r = to3(p - center);
        let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        for i in 0..3 {
            for j in 0..3 {
                inertia[i][j] += m * (if i == j { r2 } else { 0.0 } - r[i] * r[j]);
            }
        }
    }
    for (i, row) in inertia.iter_mut().enumerate() {
        row[i] += mass * l0 * l0 / 6.0;
    }
    (mass, center, inertia)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use glam::{DVec2, DVec3};

    #[test]
    fn free_fall_and_steady_spin() {
        let mut s = FloatingState::<DVec3>::new(
            2.0,
            DVec3::ZERO,
            [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0]],
        )
        .unwrap();
        let g = DVec3::new(0.0, 0.0, -9.81);
        let dt = 1e-3;
        for _ in 0..1000 {
            s.advance(dt, DVec3::ZERO, [0.0; 3], g);
        }
        // Symplectic Euler: v exact, x = ½ g t² + ½ g t Δt.
        assert_relative_eq!(s.velocity.z, -9.81, max_relative = 1e-12);
        assert_relative_eq!(
            s.displacement.z,
            -0.5 * 9.81 * (1.0 + dt),
            max_relative = 1e-9
        );
        // A spin about a principal axis stays, and turns the body by ω t.
        let mut spin =
            FloatingState::<DVec2>::new(1.0, DVec2::ZERO, [[0.0; 3], [0.0; 3], [0.0, 0.0, 0.5]])
                .unwrap();
        spin.omega = [0.0, 0.0, 2.0];
        for _ in 0..500 {
            spin.advance(dt, DVec2::ZERO, [0.0; 3], DVec2::ZERO);
        }
        let (s1, c1) = 1.0f64.sin_cos();
        assert_relative_eq!(spin.rotation[0][0], c1, epsilon = 1e-12);
        assert_relative_eq!(spin.rotation[1][0], s1, epsilon = 1e-12);
        // A torque τ on inertia I gives ω = τ t / I.
        spin.omega = [0.0; 3];
        spin.advance(0.1, DVec2::ZERO, [0.0, 0.0, 1.0], DVec2::ZERO);
        assert_relative_eq!(spin.omega[2], 0.1 / 0.5, max_relative = 1e-12);
        // ... and the angular acceleration τ / I that the face pressure reads.
        assert_eq!(spin.angular_acceleration[..2], [0.0, 0.0]);
        assert_relative_eq!(spin.angular_acceleration[2], 2.0, max_relative = 1e-12);
    }

    #[test]
    fn mass_properties_of_a_lattice_square() {
        // A square of side 1 filled with 10 × 10 cells of side 0.1.
        let l0 = 0.1;
        let points: Vec<DVec2> = (0..100)
            .map(|k| DVec2::new((k % 10) as f64 + 0.5, (k / 10) as f64 + 0.5) * l0)
            .collect();
        let (m, c, i) = mass_properties(&points, l0 * l0, l0, 500.0);
        assert_relative_eq!(m, 500.0, max_relative = 1e-12);
        assert_relative_eq!(c.x, 0.5, epsilon = 1e-12);
        // I_zz of a uniform square about its centre: m (a² + a²)/12.
        assert_relative_eq!(i[2][2], 500.0 * 2.0 / 12.0, max_relative = 1e-12);
    }

    #[test]
    fn state_round_trips_through_values() {
        let mut s = FloatingState::<DVec3>::new(
            1.0,
            DVec3::ONE,
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        )
        .unwrap();
        s.advance(
            0.01,
            DVec3::new(1.0, 2.0, 3.0),
            [0.3, -0.2, 0.1],
            DVec3::ZERO,
        );
        let mut t = FloatingState::<DVec3>::new(
            1.0,
            DVec3::ONE,
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        )
        .unwrap();
        assert!(t.set_values(&s.to_values()));
        assert_eq!(s, t);
    }
}
