//! Floating bodies through the public API: a box lighter than water floats at its
//! Archimedes draft and its heave dies down; a heavier one sinks and rests on the floor
//! without entering it; a checkpoint carries a floating body's state.

use mps::SimulationBuilder;
use mps::cases::{BuoyancyTank, floating_box};
use mps::glam::{DVec2, DVec3};
use mps::space::Vector;

#[path = "../examples/common/buoyancy.rs"]
mod buoyancy;
use buoyancy::record;

fn scene<V: Vector>(l0: f64, width: f64, depth: f64, side: f64, rho: f64) -> SimulationBuilder<V> {
    floating_box(BuoyancyTank {
        l0,
        width,
        depth,
        side,
        density: rho,
    })
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// A 2D box 0.1 m square, density 500 kg/m³, in water 0.3 m deep, l₀ = 0.01 m: Archimedes
/// puts its draft at ρ_b/ρ side = 0.05 m. Its mean draft over 1–3 s is within 3% of that.
/// The box starts with its centre at the still-water level, which the removed water
/// raises; the heave that the release starts dies down: the RMS of the last second is
/// below that of 0.5–1.5 s.
#[test]
#[cfg_attr(debug_assertions, ignore = "a 3 s run: release tier")]
fn a_light_box_floats_at_its_archimedes_draft_in_2d() {
    let (l0, width, depth, side) = (0.01, 0.6, 0.3, 0.1);
    let sim = scene::<DVec2>(l0, width, depth, side, 500.0)
        .build()
        .unwrap();
    let r = record(sim, depth - 0.5 * side, width, 0.1, 1.0, 3.0);
    let draft = mean(&r.drafts);
    approx::assert_relative_eq!(draft, 0.05, max_relative = 0.03);
    assert!(
        r.late_rms < r.early_rms,
        "heave RMS {} then {}",
        r.early_rms,
        r.late_rms
    );
}

/// The same box at density 2000 kg/m³ sinks and rests on the floor: its bottom never
/// goes below the floor (y = 0), and it ends within l₀ of it.
#[test]
#[cfg_attr(debug_assertions, ignore = "a 2 s run: release tier")]
fn a_heavy_box_sinks_and_rests_on_the_floor() {
    let (l0, width, depth, side) = (0.01, 0.6, 0.3, 0.1);
    let mut sim = scene::<DVec2>(l0, width, depth, side, 2000.0)
        .build()
        .unwrap();
    let bottom = depth - 0.5 * side;
    let mut lowest = f64::INFINITY;
    while sim.time() < 2.0 {
        sim.step().unwrap();
        lowest = lowest.min(bottom + sim.body("box").unwrap().displacement.y);
    }
    let end = bottom + sim.body("box").unwrap().displacement.y;
    assert!(
        lowest >= 0.0,
        "the box entered the floor: bottom at {lowest} m"
    );
    assert!(
        end < l0,
        "the box did not reach the floor: bottom at {end} m"
    );
    assert!(sim.body("box").unwrap().velocity.y.abs() < 0.05);
}

/// A 3D cube 0.1 m on a side, density 500 kg/m³, in water 0.21 m deep at the coarse
/// l₀ = 0.02 m (five particles across the cube; its faces lie between lattice planes, so
/// the particles represent the cube itself): it floats, and its mean draft over 0.6–1.2 s
/// is within one spacing l₀ of Archimedes' 0.05 m. At five particles across, the draft
/// is 2.5 l₀, and MPS holds P = 0 on the free-surface particles, which stand up to l₀/2
/// below the surface they represent, and the wall layer's effective surface is known to
/// ±l₀/2: together up to l₀ of draft. (At l₀ = 0.02 m the measured draft is within
/// that, deeper than Archimedes; the 3% of the 2D test would need a finer run than a
/// test can afford.)
#[test]
#[cfg_attr(debug_assertions, ignore = "a 1.2 s 3D run: release tier")]
fn a_light_cube_floats_within_a_spacing_of_its_archimedes_draft_in_3d() {
    let (l0, width, depth, side) = (0.02, 0.3, 0.21, 0.1);
    let sim = scene::<DVec3>(l0, width, depth, side, 500.0)
        .build()
        .unwrap();
    let r = record(sim, depth - 0.5 * side, width, 0.08, 0.6, 1.2);
    let draft = mean(&r.drafts);
    assert!((draft - 0.05).abs() < l0, "mean draft {draft} m");
    assert!(r.lowest > 0.0);
}

/// A checkpoint carries the floating body's state: a run resumed at T joins the straight
/// run bit for bit at 2T.
#[test]
fn a_resumed_run_keeps_the_floating_body_bit_for_bit() {
    let (l0, width, depth, side) = (0.02, 0.6, 0.3, 0.1);
    let build = || scene::<DVec2>(l0, width, depth, side, 700.0);
    let dir = std::env::temp_dir().join(format!("mps-floating-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("float.ckpt");
    let mut straight = build().build().unwrap();
    straight.run_until(0.05).unwrap();
    straight.save_checkpoint(&path).unwrap();
    straight.run_until(0.1).unwrap();
    let mut resumed = build().resume_from(&path).build().unwrap();
    assert_eq!(resumed.body("box"), {
        let mut again = build().build().unwrap();
        again.run_until(0.05).unwrap();
        again.body("box")
    });
    resumed.run_until(0.1).unwrap();
    assert_eq!(resumed.body("box"), straight.body("box"));
    assert_eq!(resumed.positions(), straight.positions());
    let _ = std::fs::remove_dir_all(&dir);
}
