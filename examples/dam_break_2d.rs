//! The 2D dam break of Koshizuka & Oka (1996): a water column L = 0.146 m wide and 2L high
//! collapses in a tank 4L long. Prints the surge front Z = x/L against T = t √(2g/L) beside
//! the experiment and Koshizuka & Oka's own MPS computation.
//!
//! `cargo run --release --example dam_break_2d [-- --l0 <m>] [--piezometric-gradient]`
//! (default l0 = L/40).

#[path = "common/failure.rs"]
mod failure;
#[path = "common/series.rs"]
mod series;
use mps::cases::{KO_COLUMN as L, dam_break_2d};
use series::{interpolate, read_table};
use std::time::Instant;

/// The 2D dam break of Koshizuka & Oka (1996) against their experiment and computation.
#[derive(clap::Parser)]
struct Options {
    /// Particle spacing l0 (m) (default L/40 = 0.00365 m).
    #[arg(long, default_value_t = L / 40.0)]
    l0: f64,
    /// Use the minimum-pressure gradient of the piezometric pressure
    /// (`GradientForm::MinimumPiezometric`).
    #[arg(long)]
    piezometric_gradient: bool,
}

fn main() -> Result<(), failure::Failure> {
    let o = <Options as clap::Parser>::parse();
    let mut builder = dam_break_2d(o.l0);
    if o.piezometric_gradient {
        let mut p = *builder.parameters_ref();
        p.gradient = mps::operators::gradient::GradientForm::MinimumPiezometric;
        builder = builder.parameters(p);
    }
    let mut sim = builder.build()?;
    println!(
        "fluid particles {}, total {}",
        sim.fluid_count(),
        sim.particle_count()
    );
    let t_scale = (2.0 * 9.81 / L).sqrt();
    let start = Instant::now();
    let (mut ts, mut zs) = (vec![0.0], vec![1.0]);
    let mut iterations = 0;
    while sim.time() * t_scale < 2.8 {
        let info = sim.step()?;
        iterations += info.iterations;
        ts.push(sim.time() * t_scale);
        zs.push(sim.probe_values()[0] / L);
    }
    let wall = start.elapsed().as_secs_f64();
    let (te, ze) = read_table(include_str!(
        "../tests/data/koshizuka_oka_1996_exp_front.txt"
    ));
    let (tk, zk) = read_table(include_str!(
        "../tests/data/koshizuka_oka_1996_mps_front.txt"
    ));
    println!("{:>6} {:>8} {:>8} {:>8}", "T", "Z mps", "Z exp", "Z K&O");
    let mut sum = 0.0;
    let mut n = 0;
    for (&t, &z) in te
        .iter()
        .zip(&ze)
        .filter(|(t, _)| (0.4..=2.75).contains(*t))
    {
        let z_sim = interpolate(&ts, &zs, t);
        println!(
            "{t:6.3} {z_sim:8.3} {z:8.3} {:8.3}",
            interpolate(&tk, &zk, t)
        );
        sum += ((z_sim - z) / z).powi(2);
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
