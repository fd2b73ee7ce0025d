//! Debris (a demonstration): the tsunami column case with a floating box on the wet bed
//! in the bore's path, one spacing of the bed's water under it. The bore lifts the box
//! and carries it into the column. Records the column's force from the water and from
//! the box's contacts, and the box's trajectory, and plots them. Uses only the public
//! API.
//!
//! A box standing on the floor itself (`--clearance 0`) has no water under it when the
//! bore reaches it; the bore's water runs in under it and lifts it too.
//!
//! `cargo run --release --example debris_impact -- --help` lists the options.

#[path = "common/failure.rs"]
mod failure;
#[path = "common/options.rs"]
mod options;
#[path = "common/plot.rs"]
mod plot;

use mps::cases::{tsunami_column, tsunami_column_box};
use mps::dynamics::Floating;
use mps::glam::DVec3;
use mps::scene::geometry::{BoxShape, Shape};
use plot::Series;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// A floating box carried by the dam-break bore into the column. Writes debris.csv (t,
/// the column's pressure force and the box's contact force on it, the box's centre and
/// velocity), summary.txt, force.png and trajectory.png in the output folder.
#[derive(clap::Parser)]
#[command(name = "debris_impact")]
struct Options {
    /// Particle spacing l0 (m).
    #[arg(long, default_value_t = 0.015)]
    l0: f64,
    /// Simulated end time (s).
    #[arg(long, default_value_t = 1.2, value_parser = options::positive)]
    end: f64,
    /// The box's side (m).
    #[arg(long, default_value_t = 0.06)]
    side: f64,
    /// The box's density (kg/m³).
    #[arg(long, default_value_t = 500.0)]
    density: f64,
    /// The box's upstream face (m from the reservoir's back wall), moved to the nearest
    /// lattice plane (a multiple of l0), so that the box's faces lie between lattice
    /// points and its particles represent it exactly (as its other faces do for a side
    /// and a clearance of whole spacings).
    #[arg(long, default_value_t = 0.55)]
    x: f64,
    /// The box's bottom above the floor, in spacings l0: water of the wet bed lies
    /// under a box raised by one (0: the box stands on the floor, with no water under
    /// it at the start).
    #[arg(long, default_value_t = 1.0)]
    clearance: f64,
    /// Output folder.
    #[arg(long, default_value = "out/debris_impact")]
    out: PathBuf,
}

/// The (time, value) sample of `series` with the largest value (the first of equals).
fn highest(series: &[(f64, f64)]) -> (f64, f64) {
    series.iter().fold(
        (0.0, f64::NEG_INFINITY),
        |a, &b| if b.1 > a.1 { b } else { a },
    )
}

fn main() -> Result<(), failure::Failure> {
    let o = <Options as clap::Parser>::parse();
    if !(o.clearance.is_finite() && o.clearance >= 0.0) {
        return Err(format!(
            "--clearance {}: the box's height above the floor must be finite and >= 0",
            o.clearance
        )
        .into());
    }
    std::fs::create_dir_all(&o.out)?;
    // On the floor or above it, centred on the column's centreline (y = 0.30 m).
    let x = (o.x / o.l0).round() * o.l0;
    let lo = DVec3::new(x, 0.30 - 0.5 * o.side, o.clearance * o.l0);
    let debris = BoxShape::new(lo, lo + DVec3::splat(o.side));
    let mut sim = tsunami_column(o.l0, 1.5 * o.l0)
        .floating("debris", debris, Floating::Density(o.density))
        .build()?;
    println!(
        "l0 = {} m: {} fluid, {} total particles; debris {} m, {} kg/m³",
        o.l0,
        sim.fluid_count(),
        sim.particle_count(),
        o.side,
        o.density
    );
    let clock = Instant::now();
    let mut csv = String::from(
        "time [s],column_Fx [N],column_contact_Fx [N],debris_x [m],debris_y [m],debris_z [m],debris_ux [m/s],debris_uz [m/s]\n",
    );
    let (mut force, mut contact, mut path) = (Vec::new(), Vec::new(), Vec::new());
    // The box's contact impulse on the column: the largest of one step, and the sum.
    let (mut blow, mut impulse) = ((0.0, 0.0), 0.0);
    // The box's mass, and its momentum along x at the start of the step of that blow.
    let mass = sim.body_mass("debris").expect("the debris floats");
    let (mut ux_before, mut momentum) = (0.0, 0.0);
    let center = lo + DVec3::splat(0.5 * o.side);
    let mut hit: Option<f64> = None;
    let mut closest = (f64::INFINITY, 0.0);
    // The column of `cases::tsunami_column`, and the nearest of the box's particles to it
    // over the run (turns included): the box's surface lies l0/2 beyond its outer
    // particles, so the two surfaces overlap where this distance falls below l0/2.
    let column = tsunami_column_box();
    let mut nearest = (f64::INFINITY, 0.0);
    while sim.time() < o.end {
        sim.step()?;
        let on_column = sim.obstacle("column").expect("the case's column");
        let f = on_column.force().x;
        let (j, fc) = (on_column.contact_impulse().x, on_column.contact_force().x);
        impulse += j;
        let k = sim.body("debris").expect("the debris");
        if j > blow.0 {
            blow = (j, sim.time());
            momentum = mass * ux_before;
        }
        ux_before = k.velocity.x;
        let c = center + k.displacement;
        writeln!(
            csv,
            "{},{f},{fc},{},{},{},{},{}",
            sim.time(),
            c.x,
            c.y,
            c.z,
            k.velocity.x,
            k.velocity.z
        )?;
        // In front of the column (the box's y-range overlaps the column's, 0.24–0.36 m):
        // the gap from the box's downstream face to the column's upstream face (x = 0.90
        // m); a contact where it closes to within a spacing.
        let half = 0.5 * o.side;
        if (c.y - half) < 0.36 && (c.y + half) > 0.24 && c.x < 0.90 {
            let gap = 0.90 - (c.x + half);
            if gap < closest.0 {
                closest = (gap, sim.time());
            }
            if hit.is_none() && gap <= o.l0 {
                hit = Some(sim.time());
            }
        }
        let ids = sim.body_particles("debris").expect("the debris");
        let d = ids
            .iter()
            .map(|&i| column.signed_distance(sim.positions()[i as usize]))
            .fold(f64::INFINITY, f64::min);
        if d < nearest.0 {
            nearest = (d, sim.time());
        }
        force.push((sim.time(), f));
        contact.push((sim.time(), fc));
        path.push((c.x, c.z));
    }
    let wall = clock.elapsed().as_secs_f64();
    std::fs::write(o.out.join("debris.csv"), csv)?;
    let (t_peak, f_peak) = highest(&force);
    let (t_contact, f_contact) = highest(&contact);
    let summary = format!(
        "debris_impact: l0 = {} m, box {} m of {} kg/m³ at x = {:.3} m, {} l0 above the floor, to {} s ({} steps, wall {wall:.0} s on {} threads)\n\
         box in contact with the column's upstream face (gap within l0) at {}; closest gap in front of it {:.4} m at {:.3} s (centre and half side, turns ignored)\n\
         nearest box particle to the column's surface: {:.5} m at {:.3} s (the surfaces touch at l0/2 = {:.5} m)\n\
         highest column force {f_peak:.1} N at {t_peak:.3} s (the water's pressure); box's farthest x {:.3} m, highest centre z {:.3} m\n\
         the box's contacts on the column: largest impulse of a step {:.4} N s at {:.3} s (the box's momentum along x before that step: {momentum:.4} N s, its mass {mass:.4} kg), {:.4} N s in all along x; largest contact force (impulse over the step) {f_contact:.1} N at {t_contact:.3} s\n",
        o.l0,
        o.side,
        o.density,
        x,
        o.clearance,
        o.end,
        sim.steps(),
        rayon::current_num_threads(),
        hit.map_or("no time (it did not)".to_string(), |t| format!(
            "t = {t:.3} s"
        )),
        closest.0,
        closest.1,
        nearest.0,
        nearest.1,
        0.5 * o.l0,
        path.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max),
        path.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max),
        blow.0,
        blow.1,
        impulse,
    );
    print!("{summary}");
    std::fs::write(o.out.join("summary.txt"), &summary)?;
    let every = (force.len() / 3000).max(1);
    plot::lines(
        &o.out.join("force.png"),
        &format!(
            "Column force with a floating box in the bore, l0 = {} m",
            o.l0
        ),
        "t [s]",
        "Fx [N]",
        &[
            Series {
                label: "column force, the water's pressure (raw)",
                points: force.iter().copied().step_by(every).collect(),
                line: true,
            },
            Series {
                label: "the box's contact force on the column (impulse over the step)",
                points: contact.iter().copied().step_by(every).collect(),
                line: true,
            },
        ],
    )?;
    // A side view from the floor: the centre's height against the box's own size.
    let top = path.iter().map(|p| p.1).fold(0.0, f64::max);
    plot::lines_within(
        &o.out.join("trajectory.png"),
        "The box's centre (side view)",
        "x [m]",
        "z [m]",
        (0.0, (1.5 * top).max(2.0 * o.side)),
        &[Series {
            label: "debris centre",
            points: path.iter().copied().step_by(every).collect(),
            line: true,
        }],
    )?;
    Ok(())
}
