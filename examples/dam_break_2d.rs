//! The 2D dam break of Koshizuka & Oka (1996): a water column L = 0.146 m wide and 2L high
//! collapses in a tank 4L long. Prints the surge front Z = x/L against T = t √(2g/L) beside
//! the experiment and Koshizuka & Oka's own MPS computation.
//!
//! `cargo run --release --example dam_break_2d [-- --l0 <m>]` (default l0 = L/40).

use glam::DVec2;
use mps::geometry::{BoxShape, Tank};
use mps::{Parameters, Probe, Simulation};
use std::time::Instant;

const L: f64 = 0.146;

fn table(text: &str) -> Vec<(f64, f64)> {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .filter_map(|l| {
            let mut it = l.split_whitespace().map(|v| v.parse::<f64>().ok());
            Some((it.next()??, it.next()??))
        })
        .collect()
}

fn interpolate(table: &[(f64, f64)], t: f64) -> f64 {
    let k = table.partition_point(|h| h.0 < t).clamp(1, table.len() - 1);
    let ((t0, z0), (t1, z1)) = (table[k - 1], table[k]);
    z0 + (z1 - z0) * (t - t0) / (t1 - t0)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut l0 = L / 40.0;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--l0" => l0 = args.next().ok_or("--l0 needs a value")?.parse()?,
            "-h" | "--help" => {
                println!("dam_break_2d [--l0 <particle spacing in m, default L/40 = 0.00365>]");
                return Ok(());
            }
            other => return Err(format!("unknown option {other}").into()),
        }
    }
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(L, 2.0 * L)))
        .boundary(Tank::new(
            DVec2::ZERO,
            DVec2::new(4.0 * L, 3.0 * L),
            3.0 * l0,
        ))
        .probe(Probe::surge_front("front", 0, 3.0 * L))
        .build()?;
    println!(
        "fluid particles {}, total {}",
        sim.fluid_count(),
        sim.particle_count()
    );
    let t_scale = (2.0 * 9.81 / L).sqrt();
    let start = Instant::now();
    let mut history = vec![(0.0, 1.0)];
    let mut iterations = 0;
    while sim.time() * t_scale < 2.8 {
        let info = sim.step()?;
        iterations += info.iterations;
        history.push((sim.time() * t_scale, sim.probe_values()[0] / L));
    }
    let wall = start.elapsed().as_secs_f64();
    let experiment = table(include_str!(
        "../tests/data/koshizuka_oka_1996_exp_front.txt"
    ));
    let their_mps = table(include_str!(
        "../tests/data/koshizuka_oka_1996_mps_front.txt"
    ));
    println!("{:>6} {:>8} {:>8} {:>8}", "T", "Z mps", "Z exp", "Z K&O");
    let mut sum = 0.0;
    let mut n = 0;
    for &(t, z) in experiment.iter().filter(|(t, _)| (0.4..=2.75).contains(t)) {
        let zs = interpolate(&history, t);
        println!(
            "{t:6.3} {zs:8.3} {z:8.3} {:8.3}",
            interpolate(&their_mps, t)
        );
        sum += ((zs - z) / z).powi(2);
        n += 1;
    }
    println!(
        "relative RMS front error vs experiment over T in [0.4, 2.75]: {:.3}",
        (sum / n as f64).sqrt()
    );
    println!(
        "{} steps, {wall:.1} s wall time, mean CG iterations {:.1}, {} rayon threads",
        sim.steps(),
        iterations as f64 / sim.steps() as f64,
        rayon::current_num_threads()
    );
    Ok(())
}
