//! Impact pressure on the far wall of the 2D dam break of Koshizuka & Oka (1996) (water
//! L × 2L, L = 0.146 m, in a tank 4L long), read by wall pressure sensors 1 cm across on
//! the right wall at 1, 2, 4 and 8 cm above the floor, as experiments measure impacts.
//!
//! For each configuration of the remedies (standard MPS, particle shifting, shifting
//! with the free-surface asymmetry test, the same with the shift scaled by the relative
//! speed (`ShiftingSpeed::Relative`), and an artificial compressibility
//! α = 1/(ρ c²) with c = 30 m/s, ten times the front's speed, in place of water's
//! 4.5e-10 1/Pa; all with the collision correction, which the standard scheme needs to
//! survive the run-up) it runs to 0.6 s and writes the raw
//! sensor histories to `<out>/<config>.csv`, and prints, per sensor, the first time the
//! reading passes 1 kPa and the peak of the raw history and of the history averaged over
//! the sampling windows of 1, 5 and 20 kHz acquisition (a window's mean, as an ideal
//! anti-aliased transducer reports it). `sensor_0.01.png` plots the lowest sensor's raw
//! history for every configuration.
//!
//! `cargo run --release --example impact_pressure_2d -- [--l0 M] [--out DIR]`
//! (default l₀ = L/40 = 0.00365 m, out = out/impact_pressure_2d)

#[path = "common/failure.rs"]
mod failure;
#[path = "common/options.rs"]
mod options;
#[path = "common/plot.rs"]
mod plot;

use mps::cases::{KO_COLUMN as L, dam_break_2d};
use mps::glam::DVec2;
use mps::operators::free_surface::Asymmetry;
use mps::{Collision, Outflow, Probe, Shifting, ShiftingSpeed};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Impact pressure on the dam break's far wall.
#[derive(clap::Parser)]
struct Options {
    /// Particle spacing l0 (m) (default L/40).
    #[arg(long, default_value_t = L / 40.0)]
    l0: f64,
    /// Output folder.
    #[arg(long, default_value = "out/impact_pressure_2d")]
    out: PathBuf,
    /// End time (s).
    #[arg(long, default_value_t = 0.6, value_parser = options::positive)]
    end: f64,
}

/// The sensors' heights above the floor (m).
const HEIGHTS: [f64; 4] = [0.01, 0.02, 0.04, 0.08];

/// The peak of `p` averaged over consecutive windows of `1/rate` s (the last partial
/// window left out).
fn windowed_peak(t: &[f64], p: &[f64], rate: f64) -> f64 {
    let width = 1.0 / rate;
    let (mut best, mut sum, mut n, mut end) = (0.0f64, 0.0, 0usize, width);
    for (&ti, &pi) in t.iter().zip(p) {
        while ti > end {
            if n > 0 {
                best = best.max(sum / n as f64);
            }
            (sum, n, end) = (0.0, 0, end + width);
        }
        sum += pi;
        n += 1;
    }
    best
}

fn main() -> Result<(), failure::Failure> {
    let o = <Options as clap::Parser>::parse();
    std::fs::create_dir_all(&o.out)?;
    // (name, shifting's speed if shifting, asymmetry test, compressibility α)
    let configs: [(&str, Option<ShiftingSpeed>, bool, Option<f64>); 5] = [
        ("standard", None, false, None),
        ("shifting", Some(ShiftingSpeed::Absolute), false, None),
        (
            "shifting+asymmetry",
            Some(ShiftingSpeed::Absolute),
            true,
            None,
        ),
        (
            "relative shifting+asymmetry",
            Some(ShiftingSpeed::Relative),
            true,
            None,
        ),
        (
            "compressible c=30",
            None,
            false,
            Some(1.0 / (1000.0 * 30.0f64.powi(2))),
        ),
    ];
    let mut report = String::new();
    let mut lowest = Vec::new();
    for (name, shifting, asymmetry, alpha) in configs {
        let mut builder = dam_break_2d(o.l0);
        let mut p = *builder.parameters_ref();
        p.collision = Some(Collision::at(mps::CollisionStage::Corrected));
        // The run-up jet thrown over the tank's 3L walls leaves the experiment.
        p.outflow = Outflow::Remove;
        if let Some(speed) = shifting {
            p.shifting = Some(Shifting {
                speed,
                ..Shifting::default()
            });
        }
        if asymmetry {
            p.free_surface.asymmetry = Some(Asymmetry::default());
        }
        if let Some(a) = alpha {
            p.compressibility = a;
        }
        for (k, z) in HEIGHTS.iter().enumerate() {
            builder = builder.probe(Probe::wall_pressure(
                format!("s{k}"),
                DVec2::new(4.0 * L, *z),
                DVec2::NEG_X,
                0.01,
            ));
        }
        let mut sim = builder.parameters(p).build()?;
        let clock = std::time::Instant::now();
        let (mut t, mut series) = (Vec::new(), vec![Vec::new(); HEIGHTS.len()]);
        let mut failure = None;
        while sim.time() < o.end {
            if let Err(e) = sim.step() {
                failure = Some(e);
                break;
            }
            t.push(sim.time());
            for (k, s) in series.iter_mut().enumerate() {
                // The first probe is the case's surge front.
                s.push(sim.probe_values()[1 + k]);
            }
        }
        let wall = clock.elapsed().as_secs_f64();
        let mut csv = String::from("t [s]");
        for z in HEIGHTS {
            let _ = write!(csv, ",p at z = {z} m [Pa]");
        }
        csv.push('\n');
        for (i, ti) in t.iter().enumerate() {
            let _ = write!(csv, "{ti:.6}");
            for s in &series {
                let _ = write!(csv, ",{:.2}", s[i]);
            }
            csv.push('\n');
        }
        std::fs::write(
            o.out.join(format!("{}.csv", name.replace([' ', '='], "_"))),
            csv,
        )?;
        let _ = writeln!(
            report,
            "{name}: {} fluid particles, {} steps to {:.3} s (mean Δt {:.2e} s; {} left the tank) in {wall:.1} s on {} threads{}",
            sim.fluid_count(),
            sim.steps(),
            sim.time(),
            sim.time() / sim.steps().max(1) as f64,
            sim.left_domain(),
            rayon::current_num_threads(),
            failure.map_or(String::new(), |e| format!("; stopped: {e}"))
        );
        lowest.push((
            name,
            t.iter()
                .zip(&series[0])
                .filter(|(t, _)| (0.2..=0.45).contains(*t))
                .map(|(t, p)| (*t, *p))
                .collect::<Vec<_>>(),
        ));
        for (k, z) in HEIGHTS.iter().enumerate() {
            let s = &series[k];
            let first = t.iter().zip(s).find(|(_, p)| **p > 1000.0).map(|(t, _)| *t);
            let raw = s.iter().copied().fold(0.0, f64::max);
            let _ = writeln!(
                report,
                "  sensor z = {z} m: first > 1 kPa at {}; peak raw {:.0} Pa, at 20 kHz {:.0} Pa, 5 kHz {:.0} Pa, 1 kHz {:.0} Pa",
                first.map_or("never".into(), |t| format!("{t:.4} s")),
                raw,
                windowed_peak(&t, s, 20e3),
                windowed_peak(&t, s, 5e3),
                windowed_peak(&t, s, 1e3)
            );
        }
    }
    print!("{report}");
    std::fs::write(o.out.join("summary.txt"), report)?;
    let curves: Vec<plot::Series<'_>> = lowest
        .iter()
        .map(|(name, points)| plot::Series {
            label: name,
            points: points.clone(),
            line: true,
        })
        .collect();
    plot::lines(
        &o.out.join("sensor_0.01.png"),
        &format!("Far-wall sensor at z = 0.01 m, raw, l0 = {} m", o.l0),
        "t [s]",
        "p [Pa]",
        &curves,
    )?;
    Ok(())
}
