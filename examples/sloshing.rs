//! Sloshing in a swayed or rolled tank against linear potential theory
//! (docs/validation.md, "Sloshing in a swayed or rolled tank"). The tank of
//! `mps::cases::sloshing_tank_2d` (L = 0.6 m, h = 0.15 m by default) is swayed by
//! x_T = a (1 − cos ωt) (or rolled, `--roll`) for `--cycles` periods at `--ratio` × ω₁
//! and then held; its two carried gauges read the water level l₀ inside each end wall. The antisymmetric part of the two, (η_left − η_right)/2, holds the odd
//! modes (the ones sway and roll excite) and none of the second-order even part; it is
//! compared with the linear modal solution (`SloshingTank::linear_elevation`) at the
//! gauges' points.
//!
//! `cargo run --release --example sloshing [-- --l0 0.005 --amplitude 0.005 --ratio 1
//! --cycles 1 --end 6 --gradient piezometric --out out/sloshing]`; `--roll H --angle A`
//! rolls the tank by A (1 − cos ωt) degrees about the axis H metres above the middle of
//! its floor instead of swaying it.
//!
//! Writes `series.csv` (time, both gauges, their antisymmetric part and the theory's),
//! `summary.txt` and `sloshing.png`.

#[path = "common/failure.rs"]
mod failure;
#[path = "common/options.rs"]
mod options;
#[path = "common/plot.rs"]
mod plot;
#[path = "common/series.rs"]
mod series;

use mps::Parameters;
use mps::cases::{SloshingDrive, SloshingTank, sloshing_tank_2d};
use mps::operators::gradient::GradientForm;
use std::fmt::Write as _;
use std::path::PathBuf;

/// The tank and the run.
#[derive(clap::Parser)]
#[command(name = "sloshing")]
struct Options {
    /// Particle spacing l0 (m).
    #[arg(long, default_value_t = 0.005, value_parser = options::positive)]
    l0: f64,
    /// Tank length L (m).
    #[arg(long, default_value_t = 0.6, value_parser = options::positive)]
    length: f64,
    /// Water depth h (m).
    #[arg(long, default_value_t = 0.15, value_parser = options::positive)]
    depth: f64,
    /// Sway amplitude a (m).
    #[arg(long, default_value_t = 0.005, value_parser = options::positive)]
    amplitude: f64,
    /// Roll instead of sway, about the axis at this height above the floor (m).
    #[arg(long)]
    roll: Option<f64>,
    /// Roll amplitude a (degrees; with --roll): the tank turns between 0 and 2a.
    #[arg(long, default_value_t = 1.0, value_parser = options::positive)]
    angle: f64,
    /// Drive frequency over the first natural frequency, ω/ω₁.
    #[arg(long, default_value_t = 1.0, value_parser = options::positive)]
    ratio: f64,
    /// Periods of the drive before the tank is held.
    #[arg(long, default_value_t = 1.0, value_parser = options::positive)]
    cycles: f64,
    /// Simulated time (s).
    #[arg(long, default_value_t = 6.0, value_parser = options::positive)]
    end: f64,
    /// Pressure gradient: `piezometric` (the case's) or `minimum-pressure`.
    #[arg(long, default_value = "piezometric")]
    gradient: String,
    /// Output directory.
    #[arg(long, default_value = "out/sloshing")]
    out: PathBuf,
}

fn main() -> Result<(), failure::Failure> {
    let o = <Options as clap::Parser>::parse();
    let (drive, amplitude, drive_text) = match o.roll {
        None => (
            SloshingDrive::Sway,
            o.amplitude,
            format!("a = {} m", o.amplitude),
        ),
        Some(axis_height) => (
            SloshingDrive::Roll { axis_height },
            o.angle.to_radians(),
            format!(
                "roll a = {} deg about the axis {axis_height} m above the floor",
                o.angle
            ),
        ),
    };
    let mut tank = SloshingTank {
        length: o.length,
        depth: o.depth,
        drive,
        amplitude,
        cycles: o.cycles,
        l0: o.l0,
        ..SloshingTank::default()
    };
    let w1 = tank.natural_frequency(1);
    tank.frequency = Some(o.ratio * w1);
    let gradient = match o.gradient.as_str() {
        "piezometric" => GradientForm::MinimumPiezometric,
        "minimum-pressure" => GradientForm::MinimumPressure,
        other => return Err(format!("--gradient {other}: piezometric or minimum-pressure").into()),
    };
    let builder = sloshing_tank_2d(tank)?;
    let params = Parameters {
        gradient,
        ..*builder.parameters_ref()
    };
    let mut sim = builder.parameters(params).build()?;
    let t1 = std::f64::consts::TAU / w1;
    let head = format!(
        "sloshing: tank {} m long, water {} m deep, l0 = {} m ({} fluid particles), gradient {}\n\
         drive {drive_text} at {} omega1 (omega1 = {:.4} rad/s, T1 = {:.4} s) for {} cycles, until {:.4} s; run to {} s\n",
        o.length,
        o.depth,
        o.l0,
        sim.fluid_count(),
        o.gradient,
        o.ratio,
        w1,
        t1,
        o.cycles,
        tank.drive_end(),
        o.end
    );
    print!("{head}");
    let (x_left, x_right) = (o.l0, o.length - o.l0);
    let (mut times, mut left, mut right, mut theory) = (vec![], vec![], vec![], vec![]);
    let clock = std::time::Instant::now();
    while sim.time() < o.end {
        sim.step()?;
        let t = sim.time();
        times.push(t);
        left.push(sim.probe("left").expect("the case's gauge")[0] - o.depth);
        right.push(sim.probe("right").expect("the case's gauge")[0] - o.depth);
        theory.push(0.5 * (tank.linear_elevation(x_left, t) - tank.linear_elevation(x_right, t)));
    }
    let wall = clock.elapsed().as_secs_f64();
    let odd: Vec<f64> = left
        .iter()
        .zip(&right)
        .map(|(l, r)| 0.5 * (l - r))
        .collect();
    // The gauge reads one particle's height: a window of T1/20 takes out its jitter.
    let smooth = series::moving_average(&times, &odd, t1 / 20.0);
    std::fs::create_dir_all(&o.out)?;
    let mut csv =
        String::from("t [s],left [m],right [m],antisymmetric [m],smoothed [m],linear theory [m]\n");
    for k in 0..times.len() {
        writeln!(
            csv,
            "{:.5},{:.6},{:.6},{:.6},{:.6},{:.6}",
            times[k], left[k], right[k], odd[k], smooth[k], theory[k]
        )?;
    }
    std::fs::write(o.out.join("series.csv"), csv)?;
    // The free sloshing after the drive: its period and its height, half-wave by
    // half-wave, against the theory's (the theory's own crossings, so that the higher
    // modes it holds are compared like for like).
    let after = tank.drive_end();
    let gap = 0.25 * t1;
    let model_x = series::zero_crossings(&times, &smooth, after, gap);
    let theory_x = series::zero_crossings(&times, &theory, after, gap);
    let n = model_x.len().min(theory_x.len());
    let mut s = head.clone();
    writeln!(
        s,
        "steps {}, wall {wall:.1} s ({} threads)",
        sim.steps(),
        rayon::current_num_threads()
    )?;
    if n >= 3 {
        let period = |x: &[f64]| 2.0 * (x[n - 1] - x[0]) / (n - 1) as f64;
        let (pm, pt) = (period(&model_x), period(&theory_x));
        writeln!(
            s,
            "free sloshing, {} half-periods after {after:.3} s: period {pm:.4} s, linear theory {pt:.4} s ({:+.2}%), T1 {t1:.4} s ({:+.2}%)",
            n - 1,
            100.0 * (pm / pt - 1.0),
            100.0 * (pm / t1 - 1.0)
        )?;
        let hm = series::half_wave_heights(&times, &smooth, &model_x[..n]);
        let ht = series::half_wave_heights(&times, &theory, &theory_x[..n]);
        writeln!(
            s,
            "half-wave heights (smoothed antisymmetric level), model / linear theory:"
        )?;
        for (k, (a, b)) in hm.iter().zip(&ht).enumerate() {
            writeln!(
                s,
                "  {}: {:.5} / {:.5} m ({:+.1}%)",
                k + 1,
                a,
                b,
                100.0 * (a / b - 1.0)
            )?;
        }
    } else if after < o.end {
        writeln!(
            s,
            "free sloshing: fewer than three zero crossings after {after:.3} s"
        )?;
    }
    let rms = |from: f64, to: f64| series::relative_rms(&times, &smooth, &theory, (from, to));
    let free = if after < o.end {
        format!("{:.3}", rms(after, f64::INFINITY))
    } else {
        "none (the drive lasts the run)".to_string()
    };
    writeln!(
        s,
        "RMS of (smoothed model - theory) over RMS of theory: driven {:.3}, free {free}",
        rms(0.0, after.min(o.end))
    )?;
    writeln!(s, "fluid particles removed: {}", sim.left_domain())?;
    print!("{}", &s[head.len()..]);
    std::fs::write(o.out.join("summary.txt"), &s)?;
    let points = |v: &[f64]| {
        times
            .iter()
            .copied()
            .zip(v.iter().copied())
            .collect::<Vec<_>>()
    };
    plot::lines(
        &o.out.join("sloshing.png"),
        &format!("Sloshing, l0 = {} m, {} gradient", o.l0, o.gradient),
        "t [s]",
        "(left - right)/2 [m]",
        &[
            plot::Series {
                label: "MPS, raw",
                points: points(&odd),
                line: false,
            },
            plot::Series {
                label: "MPS, smoothed over T1/20",
                points: points(&smooth),
                line: true,
            },
            plot::Series {
                label: "linear theory",
                points: points(&theory),
                line: true,
            },
        ],
    )?;
    Ok(())
}
