//! The fluid's memory order (`Parameters::sort_fluid_every`): re-sorting the particles by
//! cell renumbers them and changes nothing else. The flow stays the same particle by
//! particle, up to the round-off of summing the neighbours in another order. (A resumed
//! sorted run keeps the order and the ids bit for bit: `tests/checkpoint.rs`.)

use glam::DVec2;
use mps::{Parameters, Simulation, SimulationBuilder};

fn dam_break(sort: Option<u32>) -> SimulationBuilder<DVec2> {
    let l0 = mps::cases::KO_COLUMN / 16.0;
    mps::cases::dam_break_2d(l0).parameters(Parameters {
        l0,
        sort_fluid_every: sort,
        ..Parameters::default()
    })
}

/// The fluid state indexed by build id: `(position, velocity, pressure)` of id k at k.
fn by_id(sim: &Simulation<DVec2>) -> Vec<(DVec2, DVec2, f64)> {
    let nf = sim.fluid_count();
    let mut out = vec![(DVec2::ZERO, DVec2::ZERO, 0.0); nf];
    for (i, &id) in sim.fluid_ids().iter().enumerate() {
        out[id as usize] = (sim.positions()[i], sim.velocities()[i], sim.pressures()[i]);
    }
    out
}

/// 40 steps of the Koshizuka–Oka dam break (the collapse under way: its front has moved
/// more than 5 mm, asserted), sorted every step against never: every particle, found by its id, is
/// where the unsorted run has it. Sorting changes only the order in which each
/// particle's neighbours are summed, so the runs differ by round-off: relative ε = 1e-16
/// per sum, which the pressure solve amplifies by at most the system's condition number
/// (an estimate, not measured: it grows as (L/l₀)², here 16², times a lattice factor,
/// so below 1e5 for the system's 514 unknowns, which the test prints). Relative 1e-11
/// of ρ g H ≈ 1.4 kPa is 1.4e-8 Pa, so the bounds are 1e-6 Pa for the pressure, and for
/// the motion it drives over 40 steps of Δt ≤ 1e-3 s, (Δt/ρ) δP/l₀ × 40 ≈ 1e-11 m/s,
/// 1e-10 m/s and 1e-12 m; measured:
/// 8.5e-11 Pa, 1.3e-14 m/s, 1.2e-16 m. A real change of the flow fails them by orders
/// of magnitude: a particle given another's state is l₀ = 9 mm and 0.1 m/s away.
#[test]
fn sorting_renumbers_the_particles_and_changes_nothing_else() {
    let mut plain = dam_break(None).build().expect("valid");
    let mut sorted = dam_break(Some(1)).build().expect("valid");
    let mut unknowns = 0;
    for _ in 0..40 {
        unknowns = plain.step().expect("step").unknowns;
        sorted.step().expect("step");
    }
    println!("{unknowns} unknowns in the pressure system");
    let nf = plain.fluid_count();
    assert_eq!(sorted.fluid_count(), nf);
    // The ids are a permutation of 0..nf, and not the identity: the fluid was re-sorted.
    let mut ids = sorted.fluid_ids().to_vec();
    assert!(ids.iter().enumerate().any(|(i, &id)| id as usize != i));
    ids.sort_unstable();
    assert!(ids.iter().enumerate().all(|(i, &id)| id as usize == i));
    assert!(
        plain
            .fluid_ids()
            .iter()
            .enumerate()
            .all(|(i, &id)| id as usize == i)
    );
    let (a, b) = (by_id(&plain), by_id(&sorted));
    let (mut dr, mut du, mut dp) = (0.0f64, 0.0f64, 0.0f64);
    for ((ra, ua, pa), (rb, ub, pb)) in a.iter().zip(&b) {
        dr = dr.max((*ra - *rb).length());
        du = du.max((*ua - *ub).length());
        dp = dp.max((pa - pb).abs());
    }
    println!(
        "largest difference after 40 steps: position {dr:.2e} m, velocity {du:.2e} m/s, pressure {dp:.2e} Pa"
    );
    assert!(dr < 1e-12, "position differs by {dr} m");
    assert!(du < 1e-10, "velocity differs by {du} m/s");
    assert!(dp < 1e-6, "pressure differs by {dp} Pa");
    // The front moved: the comparison is of a flow, not of water at rest.
    let front = |s: &Simulation<DVec2>| {
        s.positions()[..nf]
            .iter()
            .map(|p| p.x)
            .fold(f64::MIN, f64::max)
    };
    assert!(front(&plain) > mps::cases::KO_COLUMN + 0.005);
}
