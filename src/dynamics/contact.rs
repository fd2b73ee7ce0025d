//! Contact of floating bodies with the other solids and with each other.
//!
//! A floating body's surface lies l₀/2 outside its wall particles, so a wall particle
//! closer than l₀/2 to another solid puts the two surfaces through each other: that
//! particle is a contact point, with the other solid's outward normal n. Contacts are
//! perfectly inelastic, resolved in two passes after the body's free motion (Catto 2005, sequential impulses; Erleben 2004, ch. 6):
//!
//! 1. **Velocity.** At each contact point q, the normal impulse λ ≥ 0 that stops the
//!    approach of the two surfaces, (v_a(q) − v_b(q))·n ≥ 0, with
//!    v(q) = V + ω × (q − x) and the effective mass 1/K, K = Σ 1/m + n·((I⁻¹ (r × n)) × r)
//!    over the two bodies (a fixed or prescribed solid has no K term). The impulses of all
//!    the contacts of a body are accumulated and clamped at zero, sweep after sweep
//!    (projected Gauss–Seidel), so that a box resting on a face is held by all the points
//!    of that face and does not rock, and a body landing on a corner turns. With a
//!    friction coefficient μ > 0 each contact also takes a tangential impulse J_t that
//!    stops its sliding, accumulated the same way and clamped to |J_t| ≤ μ λ (Coulomb's
//!    cone): a contact sticks while that suffices and slides with friction μ λ otherwise.
//!    (Contacts are frictionless and perfectly inelastic by default.)
//! 2. **Position.** The pose, which the free motion moved with the velocity before the
//!    contacts, is moved on by the contacts' change of velocity times Δt (as if it had
//!    moved with the velocity after them). Then the deepest contact is moved out along n,
//!    by translation, split between two floating bodies in proportion to their inverse
//!    masses; a few times, as a contact resolved may reveal another.

use crate::dynamics::body::{Drive, MovingBody};
use crate::dynamics::floating::FloatingState;
use crate::scene::penetration::Solids;
use crate::space::Vector;

/// Sweeps of the velocity pass.
const VELOCITY_SWEEPS: usize = 8;
/// Corrections of the position pass, per body.
const POSITION_PASSES: usize = 4;

/// One contact point of a floating body `a` with solid `other`.
struct Contact<V: Vector> {
    point: V,
    /// Outward unit normal of the other solid at the point (towards `a`).
    normal: V,
    other: usize,
    /// How far the two surfaces overlap (m).
    depth: f64,
}

/// Resolves the contacts of every floating body of `list`, whose free motion over the
/// step `dt` is done and whose poses are in `solids`; the poses follow the corrections.
/// Particles `..wall_end` are wall particles (the bodies' outer layers); `friction` is
/// the Coulomb coefficient μ. Returns the impulse each solid received from the contacts
/// (pass 1's; the position pass moves without an impulse).
pub(crate) fn resolve<V: Vector>(
    list: &mut [MovingBody<V>],
    solids: &mut Solids<V>,
    wall_end: usize,
    l0: f64,
    friction: f64,
    dt: f64,
) -> Vec<V> {
    let mut received = vec![V::ZERO; solids.len()];
    let floating: Vec<usize> = (0..list.len())
        .filter(|&a| matches!(list[a].drive, Drive::Floating(_)))
        .collect();
    // The velocities of the free motion, whose drift the contacts' changes correct.
    let free: Vec<Option<(V, [f64; 3])>> = list
        .iter()
        .map(|b| match &b.drive {
            Drive::Floating(s) => Some((s.velocity, s.omega)),
            Drive::Prescribed(_) => None,
        })
        .collect();
    for &a in &floating {
        let contacts = contacts_of(&list[a], solids, wall_end, l0);
        if !contacts.is_empty() {
            stop_approach(list, a, &contacts, solids, friction, &mut received);
        }
    }
    // The pose moves with the velocity the contacts left, not with the free one: a body
    // held by friction does not creep by g Δt² a step.
    for (body, free) in list.iter_mut().zip(free) {
        if let (Some((v, w)), Drive::Floating(s)) = (free, &mut body.drive) {
            s.redrift(v, w, dt);
            solids.poses[body.solid] = Some(s.kinematics());
        }
    }
    for &a in &floating {
        push_out(list, a, solids, wall_end, l0);
    }
    received
}

/// The body that floats as solid `k`, if any.
fn floating_body<V: Vector>(list: &[MovingBody<V>], k: usize) -> Option<usize> {
    list.iter()
        .position(|b| b.solid == k && matches!(b.drive, Drive::Floating(_)))
}

/// Pass 1 for body `a`: the sweeps of normal (and, with `friction`, tangential) impulses
/// over its `contacts`; each contact's accumulated impulse is added to `received` for
/// `a`'s solid and taken from the other solid's.
fn stop_approach<V: Vector>(
    list: &mut [MovingBody<V>],
    a: usize,
    contacts: &[Contact<V>],
    solids: &Solids<V>,
    friction: f64,
    received: &mut [V],
) {
    let others: Vec<Option<usize>> = contacts
        .iter()
        .map(|c| floating_body(list, c.other))
        .collect();
    // Accumulated normal and tangential impulses of each contact.
    let mut lambda = vec![0.0; contacts.len()];
    let mut tangential = vec![V::ZERO; contacts.len()];
    for _ in 0..VELOCITY_SWEEPS {
        for (((c, &other), total), shear) in contacts
            .iter()
            .zip(&others)
            .zip(&mut lambda)
            .zip(&mut tangential)
        {
            let (sa, mut sb) = pair(list, a, other);
            // The velocity of a's point q relative to the other solid's point there.
            let relative = |sa: &FloatingState<V>, sb: &Option<&mut FloatingState<V>>| {
                let v_other = match sb {
                    Some(sb) => sb.velocity_at(c.point),
                    None => solids.poses[c.other].map_or(V::ZERO, |kin| kin.velocity_at(c.point)),
                };
                sa.velocity_at(c.point) - v_other
            };
            // K along the direction n, both bodies' terms.
            let k = |sa: &FloatingState<V>, sb: &Option<&mut FloatingState<V>>, n: V| {
                sa.inverse_effective_mass(c.point, n)
                    + sb.as_ref()
                        .map_or(0.0, |sb| sb.inverse_effective_mass(c.point, n))
            };
            let approach = relative(sa, &sb).dot(c.normal);
            let next = (*total - approach / k(sa, &sb, c.normal)).max(0.0);
            apply(sa, &mut sb, c.point, c.normal * (next - *total));
            *total = next;
            if friction > 0.0 {
                let v = relative(sa, &sb);
                let slip = v - c.normal * v.dot(c.normal);
                let speed = slip.length();
                if speed > 0.0 {
                    let t = slip * (1.0 / speed);
                    let mut next = *shear - t * (speed / k(sa, &sb, t));
                    // Coulomb's cone: |J_t| ≤ μ λ.
                    let (size, bound) = (next.length(), friction * *total);
                    if size > bound {
                        next = next * (bound / size);
                    }
                    apply(sa, &mut sb, c.point, next - *shear);
                    *shear = next;
                }
            }
        }
    }
    for ((c, l), t) in contacts.iter().zip(lambda).zip(tangential) {
        let j = c.normal * l + t;
        received[list[a].solid] += j;
        received[c.other] -= j;
    }
}

/// Pass 2 for body `a`: moves its deepest contact out along the normal (sharing the move
/// with a floating other body by inverse mass), a few times.
fn push_out<V: Vector>(
    list: &mut [MovingBody<V>],
    a: usize,
    solids: &mut Solids<V>,
    wall_end: usize,
    l0: f64,
) {
    for _ in 0..POSITION_PASSES {
        let Some((point, other, depth)) = deepest(&list[a], solids, wall_end, l0) else {
            return;
        };
        let normal = solids.normal(other, point, 1e-3 * l0);
        if normal == V::ZERO {
            return;
        }
        let c = Contact {
            point,
            normal,
            other,
            depth,
        };
        let other = floating_body(list, c.other);
        {
            let (sa, sb) = pair(list, a, other);
            let share = sb.as_ref().map_or(1.0, |sb| {
                let (ia, ib) = (1.0 / sa.mass, 1.0 / sb.mass);
                ia / (ia + ib)
            });
            sa.displacement += c.normal * (c.depth * share);
            if let Some(sb) = sb {
                sb.displacement -= c.normal * (c.depth * (1.0 - share));
            }
        }
        for body in std::iter::once(a).chain(other) {
            solids.poses[list[body].solid] = Some(state(&list[body]).kinematics());
        }
    }
}

/// The floating state of `body` (which floats).
fn state<V: Vector>(body: &MovingBody<V>) -> &FloatingState<V> {
    match &body.drive {
        Drive::Floating(s) => s,
        Drive::Prescribed(_) => unreachable!("contacts are resolved for floating bodies"),
    }
}

/// Applies the impulse `j` at `q` to body `sa`, and −`j` to `sb` when it floats.
fn apply<V: Vector>(sa: &mut FloatingState<V>, sb: &mut Option<&mut FloatingState<V>>, q: V, j: V) {
    if j == V::ZERO {
        return;
    }
    sa.apply_impulse(q, j);
    if let Some(sb) = sb {
        sb.apply_impulse(q, j * -1.0);
    }
}

/// The floating state of `body` (which floats), mutable.
fn floating<V: Vector>(body: &mut MovingBody<V>) -> &mut FloatingState<V> {
    match &mut body.drive {
        Drive::Floating(s) => s,
        Drive::Prescribed(_) => unreachable!("contacts are resolved for floating bodies"),
    }
}

/// The floating states of bodies `a` and, when given, `b` ≠ `a`, both mutable.
fn pair<V: Vector>(
    list: &mut [MovingBody<V>],
    a: usize,
    b: Option<usize>,
) -> (&mut FloatingState<V>, Option<&mut FloatingState<V>>) {
    match b {
        Some(b) if b != a => {
            let (lo, hi) = list.split_at_mut(a.max(b));
            let (first, second) = (&mut lo[a.min(b)], &mut hi[0]);
            let (body_a, body_b) = if a < b {
                (first, second)
            } else {
                (second, first)
            };
            (floating(body_a), Some(floating(body_b)))
        }
        _ => (floating(&mut list[a]), None),
    }
}

/// Calls `f(q, k, depth)` for every wall particle of floating body `body`, now at `q`,
/// within l₀/2 of another solid `k` (by `depth` > 0), where the body now is.
fn for_each_overlap<V: Vector>(
    body: &MovingBody<V>,
    solids: &Solids<V>,
    wall_end: usize,
    l0: f64,
    mut f: impl FnMut(V, usize, f64),
) {
    let kin = state(body).kinematics();
    for (&i, &p) in body.particles.iter().zip(&body.reference) {
        if i as usize >= wall_end {
            continue;
        }
        let q = kin.place(p);
        for k in (0..solids.len()).filter(|&k| k != body.solid) {
            let depth = 0.5 * l0 - solids.signed_distance_to(k, q);
            if depth > 0.0 {
                f(q, k, depth);
            }
        }
    }
}

/// The contact point, other solid and depth of `body`'s deepest overlap, if any.
fn deepest<V: Vector>(
    body: &MovingBody<V>,
    solids: &Solids<V>,
    wall_end: usize,
    l0: f64,
) -> Option<(V, usize, f64)> {
    let mut out: Option<(V, usize, f64)> = None;
    for_each_overlap(body, solids, wall_end, l0, |q, k, depth| {
        if out.is_none_or(|o| depth > o.2) {
            out = Some((q, k, depth));
        }
    });
    out
}

/// The contacts of floating body `body`: its overlaps with the other solids' normals
/// (an overlap where a solid has no normal is left out).
fn contacts_of<V: Vector>(
    body: &MovingBody<V>,
    solids: &Solids<V>,
    wall_end: usize,
    l0: f64,
) -> Vec<Contact<V>> {
    let mut out = Vec::new();
    for_each_overlap(body, solids, wall_end, l0, |point, other, depth| {
        let normal = solids.normal(other, point, 1e-3 * l0);
        if normal != V::ZERO {
            out.push(Contact {
                point,
                normal,
                other,
                depth,
            });
        }
    });
    out
}
