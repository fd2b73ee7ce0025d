//! A solitary wave made by a piston wave maker (Goring 1978) in a 2D flume: the crest
//! amplitude and celerity at three gauges against A and c = √(g (h + A)), and the
//! free-surface profile at one gauge against A sech²(k (x − c t)). Uses only the public API.
//!
//! `cargo run --release --example solitary_wave -- --help` lists the options.

#[path = "common/failure.rs"]
mod failure;
#[path = "common/options.rs"]
mod options;
#[path = "common/series.rs"]
mod series;

use mps::cases::{SOLITARY_COLLISION, SolitaryFlume, solitary_wave_2d};
use mps::operators::free_surface::Asymmetry;
use mps::operators::gradient::GradientForm;
use mps::pressure::solver::{CgParams, ConjugateGradient, Multigrid, MultigridParams};
use mps::{Collision, PressureLaplacian, PressureSource, TimeStep};
use options::Theory;
use series::{column_level, moving_average, peak, travel_time};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// Piston-generated solitary wave in a 2D flume. Writes gauges.csv (t and the water level
/// at each gauge) and summary.txt in the output folder.
#[derive(clap::Parser)]
#[command(name = "solitary_wave")]
struct Options {
    /// Still-water depth h (m).
    #[arg(long, default_value_t = 0.1)]
    depth: f64,
    /// The solitary wave the paddle follows: Boussinesq's (Goring 1978, the case's) or
    /// Rayleigh's (Guizien & Barthélemy 2002). The profile is compared with the same
    /// wave's.
    #[arg(long, value_enum, default_value_t = Theory::Boussinesq)]
    theory: Theory,
    /// Amplitudes A/h to run, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "0.1,0.2,0.3")]
    ratios: Vec<f64>,
    /// Particle spacing as a fraction of h (l0 = h / layers).
    #[arg(long, default_value_t = 20.0)]
    layers: f64,
    /// Gauge positions from the paddle, in units of h, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "10,20,30")]
    gauges: Vec<f64>,
    /// Largest time step (s) (default: the flume's, 1e-3).
    #[arg(long)]
    dt_max: Option<f64>,
    /// Switch on particle shifting with the free-surface asymmetry test.
    #[arg(long)]
    shifting: bool,
    /// With `--shifting`: scale the shift by each particle's speed relative to its
    /// neighbours (`ShiftingSpeed::Relative`) instead of its own speed.
    #[arg(long, requires = "shifting")]
    relative_shifting: bool,
    /// Use the higher-order Laplacian in the pressure equation
    /// (`PressureLaplacian::HigherOrder`).
    #[arg(long)]
    higher_order_laplacian: bool,
    /// The pressure equation's source.
    #[arg(long, value_enum, default_value_t = Source::Standard)]
    source: Source,
    /// With `--source standard` or `mixed`: the relaxation factor γ of the density term
    /// −γ (ρ/Δt²)(n* − n⁰)/n⁰ (default: the case's 0.2 for the standard source, 0.01 for
    /// the mixed one).
    #[arg(long)]
    relaxation: Option<f64>,
    /// The pressure gradient (default: the case's, the piezometric form).
    #[arg(long, value_enum)]
    gradient: Option<Gradient>,
    /// The collision correction's distance as a fraction of l0, 0 for none (default: the
    /// case's, `cases::SOLITARY_COLLISION`).
    #[arg(long)]
    collision: Option<f64>,
    /// The collision correction's coefficient of restitution e, 0 to 1 (default: the
    /// case's, 0.2).
    #[arg(long)]
    restitution: Option<f64>,
    /// Run the collision correction on the predicted state, before the pressure
    /// (`CollisionStage::Predicted`), instead of on the corrected velocities.
    #[arg(long)]
    collision_predicted: bool,
    /// The multigrid's over-correction α (`MultigridParams::coarse_scaling`; 1: none,
    /// the default).
    #[arg(long, default_value_t = 1.0)]
    coarse_scaling: f64,
    /// Output folder.
    #[arg(long, default_value = "out/solitary_wave")]
    out: PathBuf,
}

/// What one gauge saw: the crest's height above still water and when it passed.
struct Crest {
    x: f64,
    height: f64,
    smoothed: f64,
    width: f64,
    time: f64,
}

/// The crest of one gauge's `level` series (sampled at `times`): its height is the
/// highest level seen, less `h`; its smoothed height the highest of the level's centred
/// moving average over `window` seconds; its width how long that average stays above
/// half its highest value; its time the centroid of the level's excess over half the
/// highest level, which is steadier than the time of the highest sample (the level moves
/// in steps of l₀²/h as particles pass).
fn crest(times: &[f64], level: &[f64], x: f64, h: f64, window: f64) -> Crest {
    let eta: Vec<f64> = level.iter().map(|v| v - h).collect();
    let height = peak(times, &eta).0;
    let average = moving_average(times, &eta, window);
    let smoothed = peak(times, &average).0;
    let width = times
        .windows(2)
        .zip(&average)
        .filter(|&(_, &a)| a > 0.5 * smoothed)
        .map(|(t, _)| t[1] - t[0])
        .sum();
    let (mut sw, mut swt) = (0.0, 0.0);
    for (t, e) in times.iter().zip(&eta) {
        let w = e - 0.5 * height;
        if w > 0.0 {
            sw += w;
            swt += w * t;
        }
    }
    Crest {
        x,
        height,
        smoothed,
        width,
        time: swt / sw,
    }
}

/// The gauges' CSV: the time and η = level − h at each gauge.
fn gauge_csv(xs: &[f64], rows: &[(f64, Vec<f64>)], h: f64) -> String {
    let mut csv = String::from("time [s]");
    for x in xs {
        let _ = write!(csv, ",eta at x = {x} m [m]");
    }
    csv.push('\n');
    for (t, v) in rows {
        let _ = write!(csv, "{t}");
        for level in v {
            let _ = write!(csv, ",{}", level - h);
        }
        csv.push('\n');
    }
    csv
}

/// The pressure equation's source term (`--source`).
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum Source {
    /// The case's number-density source.
    Standard,
    /// The higher-order source HS (Khayyer & Gotoh 2009).
    Hs,
    /// HS with the error-compensating source (Khayyer & Gotoh 2011).
    Ecs,
    /// The mixed source of Tanaka & Masunaga (2010), γ = 0.01 unless `--relaxation`.
    Mixed,
}

/// The pressure gradient's form (`--gradient`).
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum Gradient {
    /// The minimum-pressure form (Koshizuka & Oka 1996), the flume's before this release.
    Minimum,
    /// CMPS (Khayyer & Gotoh 2008).
    Cmps,
    /// The minimum-pressure form of the piezometric pressure (the case's).
    Piezometric,
}

/// The command-line name of an option's value, for the summary's heading.
fn value_name(v: impl clap::ValueEnum) -> String {
    v.to_possible_value()
        .map_or_else(String::new, |p| p.get_name().to_string())
}

/// "on" or "off", for the summary's heading.
fn on_off(on: bool) -> &'static str {
    if on { "on" } else { "off" }
}

fn main() -> Result<(), failure::Failure> {
    let o = <Options as clap::Parser>::parse();
    std::fs::create_dir_all(&o.out)?;
    let h = o.depth;
    let l0 = h / o.layers;
    let xs: Vec<f64> = o.gauges.iter().map(|g| g * h).collect();
    let length = xs.iter().fold(0.0_f64, |a, &b| a.max(b)) + 10.0 * h;
    if o.collision == Some(0.0) && o.restitution.is_some() {
        return Err("--restitution applies to a collision correction, not --collision 0".into());
    }
    let mut summary = String::new();
    writeln!(
        summary,
        "solitary_wave: h = {h} m, l0 = {l0} m (h/{}), gauges at x = {xs:?} m, flume {length} m; paddle: {}; shifting with the asymmetry test: {}; higher-order Laplacian: {}; source: {}{}; gradient: {}; collision correction: {}; largest time step: {}",
        o.layers,
        o.theory.describe(),
        options::shifting_label(o.shifting, o.relative_shifting),
        on_off(o.higher_order_laplacian),
        value_name(o.source),
        o.relaxation
            .map_or_else(String::new, |g| format!(" (relaxation {g})")),
        o.gradient
            .map_or("the case's (piezometric)".to_string(), value_name),
        match o.collision {
            None => format!(
                "the case's (delta = {} l0), e = {}",
                SOLITARY_COLLISION.distance_over_l0,
                o.restitution.unwrap_or(SOLITARY_COLLISION.restitution)
            ),
            Some(d) if d > 0.0 => format!(
                "delta = {d} l0, e = {}",
                o.restitution.unwrap_or(SOLITARY_COLLISION.restitution)
            ),
            Some(_) => "off".to_string(),
        } + if o.collision_predicted {
            ", on the predicted state"
        } else {
            ""
        },
        o.dt_max
            .map_or("the flume's (1e-3 s)".to_string(), |d| format!("{d} s"))
    )?;
    writeln!(
        summary,
        "{:>5} {:>8} {:>9} {:>9} {:>8} {:>9} {:>8} {:>8} {:>9} {:>9} {:>8} {:>9} {:>8} {:>5}",
        "A/h",
        "gauge x",
        "crest A",
        "theory A",
        "err A",
        "smooth A",
        "err sm",
        "width",
        "c meas",
        "c theory",
        "err c",
        "prof rms",
        "wall s",
        "left"
    )?;
    for &ratio in &o.ratios {
        let amplitude = ratio * h;
        let flume = SolitaryFlume {
            depth: h,
            amplitude,
            length,
            l0,
            theory: o.theory.into(),
        };
        let piston = flume.piston()?;
        let c = piston.celerity();
        let builder = solitary_wave_2d(flume)?.solver(ConjugateGradient::new(
            CgParams::default(),
            Multigrid::new(MultigridParams {
                coarse_scaling: o.coarse_scaling,
                ..MultigridParams::default()
            }),
        ));
        let mut params = *builder.parameters_ref();
        if o.shifting {
            params.shifting = Some(options::shifting(o.relative_shifting));
            params.free_surface.asymmetry = Some(Asymmetry::default());
        }
        if o.higher_order_laplacian {
            params.pressure_laplacian = PressureLaplacian::HigherOrder;
        }
        if let Some(d) = o.collision {
            params.collision = (d > 0.0).then_some(Collision {
                distance_over_l0: d,
                ..SOLITARY_COLLISION
            });
        }
        if let (Some(e), Some(collision)) = (o.restitution, params.collision.as_mut()) {
            collision.restitution = e;
        }
        if let (true, Some(collision)) = (o.collision_predicted, params.collision.as_mut()) {
            collision.stage = mps::CollisionStage::Predicted;
        }
        match o.source {
            Source::Standard => {
                if let Some(relaxation) = o.relaxation {
                    params.source = PressureSource::NumberDensity { relaxation };
                }
            }
            Source::Hs | Source::Ecs if o.relaxation.is_some() => {
                return Err(format!(
                    "--relaxation applies to the standard and mixed sources, not --source {}",
                    value_name(o.source)
                )
                .into());
            }
            Source::Hs => params.source = PressureSource::HigherOrder,
            Source::Ecs => params.source = PressureSource::ErrorCompensating,
            Source::Mixed => {
                params.source = PressureSource::Mixed {
                    relaxation: o.relaxation.unwrap_or(0.01),
                }
            }
        }
        if let Some(g) = o.gradient {
            params.gradient = match g {
                Gradient::Minimum => GradientForm::MinimumPressure,
                Gradient::Cmps => GradientForm::Corrected,
                Gradient::Piezometric => GradientForm::MinimumPiezometric,
            };
        }
        if let (Some(max), TimeStep::Courant(limits)) = (o.dt_max, &mut params.time_step) {
            limits.max = max;
        }
        let mut sim = builder.parameters(params).build()?;
        let last = xs.iter().fold(0.0_f64, |a, &b| a.max(b));
        let t_end = piston.peak_time() + last / c + 4.0 / (piston.wave_number() * c);
        let clock = Instant::now();
        let mut rows: Vec<(f64, Vec<f64>)> = Vec::new();
        while sim.time() < t_end {
            if let Err(e) = sim.step() {
                // Keep what the gauges saw before the run stopped.
                std::fs::write(
                    o.out.join(format!("gauges_A{ratio}.csv")),
                    gauge_csv(&xs, &rows, h),
                )?;
                writeln!(summary, "{ratio:5.2} stopped: {e}")?;
                print!("{summary}");
                std::fs::write(o.out.join("summary.txt"), &summary)?;
                return Err(e.into());
            }
            let fluid = &sim.positions()[..sim.fluid_count()];
            rows.push((
                sim.time(),
                // The volume gauge over h averages the surface over h, which lowers a
                // crest by about (k h)²/12 of A (0.6%, 1.3%, 1.9% at A/h = 0.1, 0.2, 0.3
                // for Boussinesq's wave, less for Rayleigh's longer one).
                xs.iter()
                    .map(|&x| column_level(fluid.iter().map(|p| p.x), x, h, l0 * l0))
                    .collect(),
            ));
        }
        let wall = clock.elapsed().as_secs_f64();
        let left = sim.left_domain();
        std::fs::write(
            o.out.join(format!("gauges_A{ratio}.csv")),
            gauge_csv(&xs, &rows, h),
        )?;
        // The smoothing window 0.2/(k c): a centred mean of A sech²(k c t) over w lowers
        // its peak by (k c w)²/12 of A, 0.33%, and averages out the level's steps.
        let k = piston.wave_number();
        let window = 0.2 / (k * c);
        // The theory's duration above A/2: sech² = 1/2 at k c t = ±acosh √2.
        let width_theory = 2.0 * std::f64::consts::SQRT_2.acosh() / (k * c);
        let times: Vec<f64> = rows.iter().map(|r| r.0).collect();
        let levels: Vec<Vec<f64>> = (0..xs.len())
            .map(|i| rows.iter().map(|r| r.1[i]).collect())
            .collect();
        let crests: Vec<Crest> = xs
            .iter()
            .zip(&levels)
            .map(|(&x, level)| crest(&times, level, x, h, window))
            .collect();
        // The profile at the first gauge, against A sech²(k (x − c (t − t_crest))) about
        // the measured crest time, over the wave's body (η > A/10 in theory).
        let g0 = &crests[0];
        let (mut sum, mut n) = (0.0, 0);
        for (t, v) in &rows {
            let theory = amplitude / (k * c * (t - g0.time)).cosh().powi(2);
            if theory > 0.1 * amplitude {
                sum += (v[0] - h - theory).powi(2);
                n += 1;
            }
        }
        let profile_rms = (sum / n.max(1) as f64).sqrt() / amplitude;
        for (i, cr) in crests.iter().enumerate() {
            let measured_c = if i == 0 {
                f64::NAN
            } else {
                (cr.x - crests[i - 1].x) / travel_time(&times, &levels[i - 1], &levels[i], true)
            };
            writeln!(
                summary,
                "{ratio:5.2} {:8.3} {:9.4} {:9.4} {:+7.1}% {:9.4} {:+7.1}% {:8.3} {:9.3} {:9.3} {:+7.1}% {:9.3} {wall:8.1} {left:5}",
                cr.x,
                cr.height,
                amplitude,
                100.0 * (cr.height - amplitude) / amplitude,
                cr.smoothed,
                100.0 * (cr.smoothed - amplitude) / amplitude,
                cr.width / width_theory,
                measured_c,
                c,
                100.0 * (measured_c - c) / c,
                if i == 0 { profile_rms } else { f64::NAN },
            )?;
        }
    }
    writeln!(
        summary,
        "c meas: gauge distance from the previous gauge over the lag of the two levels' largest cross-correlation; crest A: the highest level less h; smooth A: the highest of the level's centred moving average over 0.2/(k c), less h (the mean lowers A sech² by 0.33%); width: how long that mean stays above half its highest value, over the theory's 2 acosh(√2)/(k c); prof rms: RMS of η − A sech²(k c (t − t_crest)) at the first gauge where the theory exceeds A/10, over A; left: fluid particles thrown out of the domain (removed)"
    )?;
    print!("{summary}");
    std::fs::write(o.out.join("summary.txt"), summary)?;
    Ok(())
}
