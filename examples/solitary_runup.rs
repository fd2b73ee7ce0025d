//! A piston solitary wave running up a plane beach (2D), against the run-up law of
//! Synolakis (1987) for non-breaking waves, R/h = 2.831 √(cot β) (A/h)^{5/4}. Uses only the
//! public API.
//!
//! The flume of `cases::solitary_wave_2d` (still water of depth h, Goring's piston at
//! x = 0) with a plane slope of 1 : cot β from the toe at `--toe` h to the end wall, where
//! it has risen 2h. The beach is `geometry::Conforming` (its particles in layers parallel
//! to the slope); `--staircase` fills it on the scene's lattice instead. A gauge at `--gauge` h (before the toe) records the wave that arrives,
//! so the run-up can be set against the law both for the nominal amplitude A and for the
//! crest that reached the gauge. The run-up is the largest height above still water of a
//! fluid particle that touches the beach (within 1.5 l₀ of its surface) and has another
//! fluid particle within 1.5 l₀ (a lone splash particle does not count); the tip, the
//! highest of any particle touching the beach, is reported beside it.
//!
//! Synolakis's law holds for waves that do not break on the way up:
//! A/h < 0.818 (cot β)^{−10/9} (0.030 on his 1 : 19.85 beach; 0.137 on 1 : 5).
//!
//! `cargo run --release --example solitary_runup -- --help` lists the options.

#[path = "common/failure.rs"]
mod failure;
#[path = "common/options.rs"]
mod options;
#[path = "common/plot.rs"]
mod plot;
#[path = "common/series.rs"]
mod series;

use glam::DVec2;
use mps::cases::{SolitaryFlume, solitary_wave_2d};
use mps::operators::free_surface::Asymmetry;
use mps::operators::gradient::GradientForm;
use mps::pressure::solver::{CgParams, ConjugateGradient, Multigrid, MultigridParams};
use mps::scene::geometry::{BoxShape, Conforming, Intersection, Rotated, Shape};
use mps::{Collision, CourantLimits, FluidOverlap, TimeStep};
use options::Theory;
use series::column_level;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// Solitary-wave run-up on a plane beach. Writes runup_A<A/h>.csv (time, the level at the
/// gauge, the shoreline's height) and summary.txt into the output folder.
#[derive(clap::Parser)]
#[command(name = "solitary_runup")]
struct Options {
    /// Still-water depth h (m).
    #[arg(long, default_value_t = 0.1)]
    depth: f64,
    /// Amplitudes A/h to run, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "0.05,0.1")]
    ratios: Vec<f64>,
    /// The beach's slope as cot β (horizontal over vertical).
    #[arg(long, default_value_t = 5.0, value_parser = options::positive)]
    cot: f64,
    /// Particle spacing as a fraction of h (l0 = h / layers).
    #[arg(long, default_value_t = 40.0)]
    layers: f64,
    /// The beach's toe, in units of h from the paddle.
    #[arg(long, default_value_t = 12.0)]
    toe: f64,
    /// The gauge, in units of h from the paddle (before the toe).
    #[arg(long, default_value_t = 10.0)]
    gauge: f64,
    /// Switch on the collision correction at this distance (a fraction of l0).
    #[arg(long)]
    collision: Option<f64>,
    /// The solitary wave the paddle follows: Boussinesq's (Goring 1978, the case's) or
    /// Rayleigh's (Guizien & Barthélemy 2002).
    #[arg(long, value_enum, default_value_t = Theory::Boussinesq)]
    theory: Theory,
    /// Switch on particle shifting with the free-surface asymmetry test.
    #[arg(long)]
    shifting: bool,
    /// With `--shifting`: scale the shift by each particle's speed relative to its
    /// neighbours (`ShiftingSpeed::Relative`) instead of its own speed.
    #[arg(long, requires = "shifting")]
    relative_shifting: bool,
    /// Use the minimum-pressure gradient (`GradientForm::MinimumPressure`, the flume's
    /// before this release) in place of the case's piezometric form.
    #[arg(long)]
    minimum_pressure_gradient: bool,
    /// Fill the beach on the scene's lattice (a staircase of one-spacing steps) instead
    /// of conforming to the slope (`geometry::Conforming`).
    #[arg(long)]
    staircase: bool,
    /// Do not run: plot the shoreline height of the runs in these folders (their
    /// `runup_A<A/h>.csv` for the first of `--ratios`) into `--out`/shoreline.png, with
    /// the law's run-up for that A/h and `--cot`.
    #[arg(long, num_args = 1..)]
    plot_from: Option<Vec<PathBuf>>,
    /// The multigrid's over-correction α (`MultigridParams::coarse_scaling`; 1: none,
    /// the default).
    #[arg(long, default_value_t = 1.0)]
    coarse_scaling: f64,
    /// Save a checkpoint every this many steps (0: never): the run's state in
    /// `checkpoint_A<A/h>.ckpt` and the example's own running values (the crest, the
    /// run-up, the wall time so far) in `progress_A<A/h>.txt`, beside the shoreline's
    /// series up to that step; removed when the amplitude's run ends.
    #[arg(long, default_value_t = 0)]
    checkpoint_every: u64,
    /// Go on from the checkpoint in `--out` of each amplitude that has one (the same
    /// options as the run that saved it; the run then continues bit for bit).
    #[arg(long)]
    resume: bool,
    /// Output folder.
    #[arg(long, default_value = "out/solitary_runup")]
    out: PathBuf,
}

/// What the example accumulates over a run, saved beside a checkpoint: the crest at the
/// gauge, the run-up, the tip's height, the wall time so far, and the step they are at.
#[derive(Clone, Copy)]
struct Progress {
    steps: u64,
    crest: f64,
    runup: f64,
    tip: f64,
    wall: f64,
}

impl Progress {
    const START: Self = Self {
        steps: 0,
        crest: f64::NEG_INFINITY,
        runup: f64::NEG_INFINITY,
        tip: f64::NEG_INFINITY,
        wall: 0.0,
    };

    /// One value a line (Rust's shortest form of an f64 reads back to the same bits).
    fn to_text(self) -> String {
        format!(
            "steps {}\ncrest {}\nrunup {}\ntip {}\nwall {}\n",
            self.steps, self.crest, self.runup, self.tip, self.wall
        )
    }

    fn from_text(text: &str) -> Result<Self, String> {
        let value = |key: &str| -> Result<&str, String> {
            text.lines()
                .find_map(|l| l.strip_prefix(key).and_then(|v| v.strip_prefix(' ')))
                .ok_or_else(|| format!("no `{key}` in the progress file"))
        };
        let number = |key: &str| -> Result<f64, String> {
            value(key)?
                .parse()
                .map_err(|e| format!("`{key}` in the progress file: {e}"))
        };
        Ok(Self {
            steps: value("steps")?
                .parse()
                .map_err(|e| format!("`steps` in the progress file: {e}"))?,
            crest: number("crest")?,
            runup: number("runup")?,
            tip: number("tip")?,
            wall: number("wall")?,
        })
    }
}

/// The numbers of each data row of a series written by this example (its header skipped).
fn rows(csv: &str) -> impl Iterator<Item = Vec<f64>> + '_ {
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').filter_map(|x| x.parse().ok()).collect())
}

/// The still water's level at the gauge before the wave: the mean and the RMS scatter of
/// η (the series' second column, sampled every 10 steps) over `from..=to` seconds, and
/// the number of samples; `None` without a sample there.
fn still_level(csv: &str, from: f64, to: f64) -> Option<(f64, f64, usize)> {
    let etas: Vec<f64> = rows(csv)
        .filter_map(|v| (v.len() >= 2 && (from..=to).contains(&v[0])).then(|| v[1]))
        .collect();
    if etas.is_empty() {
        return None;
    }
    let n = etas.len() as f64;
    let mean = etas.iter().sum::<f64>() / n;
    let rms = (etas.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / n).sqrt();
    Some((mean, rms, etas.len()))
}

/// Writes `text` to `path` through a temporary name, so that a run stopped while writing
/// leaves the file as it was.
fn write_atomically(path: &std::path::Path, text: &str) -> std::io::Result<()> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text)?;
    std::fs::rename(tmp, path)
}

/// The shoreline heights over h of the runs in `dirs`, against time, and the law's R/h.
fn plot_runs(o: &Options, dirs: &[PathBuf]) -> Result<(), Box<dyn std::error::Error>> {
    let ratio = o.ratios[0];
    let names: Vec<String> = dirs
        .iter()
        .map(|d| {
            d.file_name()
                .map_or(String::new(), |n| n.to_string_lossy().into_owned())
        })
        .collect();
    let mut series = Vec::new();
    let (mut t0, mut t1) = (f64::INFINITY, f64::NEG_INFINITY);
    for (dir, name) in dirs.iter().zip(&names) {
        let text = std::fs::read_to_string(dir.join(format!("runup_A{ratio}.csv")))?;
        let points: Vec<(f64, f64)> = rows(&text)
            .filter_map(|v| (v.len() >= 3).then(|| (v[0], v[2] / o.depth)))
            .collect();
        for p in &points {
            t0 = t0.min(p.0);
            t1 = t1.max(p.0);
        }
        series.push(plot::Series {
            label: name,
            points,
            line: true,
        });
    }
    let law = synolakis(ratio, o.cot);
    let label = format!("Synolakis (1987), R/h = {law:.3}");
    series.push(plot::Series {
        label: &label,
        points: vec![(t0, law), (t1, law)],
        line: true,
    });
    std::fs::create_dir_all(&o.out)?;
    plot::lines(
        &o.out.join("shoreline.png"),
        &format!(
            "Solitary wave A/h = {ratio} on a 1:{} beach: the shoreline",
            o.cot
        ),
        "t [s]",
        "shoreline height above still water / h",
        &series,
    )
}

/// The run-up law of Synolakis (1987): R/h = 2.831 √(cot β) (A/h)^{5/4}.
fn synolakis(ratio: f64, cot: f64) -> f64 {
    2.831 * cot.sqrt() * ratio.powf(1.25)
}

fn main() -> Result<(), failure::Failure> {
    let o = <Options as clap::Parser>::parse();
    if let Some(dirs) = &o.plot_from {
        return Ok(plot_runs(&o, dirs)?);
    }
    std::fs::create_dir_all(&o.out)?;
    let h = o.depth;
    let l0 = h / o.layers;
    let (x_toe, x_gauge) = (o.toe * h, o.gauge * h);
    let beta = (1.0 / o.cot).atan();
    // The beach rises to 2h, the height of the flume's walls, at the end wall.
    let length = x_toe + 2.0 * h * o.cot;
    // The beach is the whole wedge between the slope and the floor, so that no water is
    // left under it. In the frame turned with the slope (its surface y = 0 from the toe),
    // a slab reaching deep below the surface, cut by the floor's plane turned back.
    let toe = DVec2::new(x_toe, 0.0);
    let run = 2.0 * h / beta.sin();
    let slab = BoxShape::new(DVec2::new(x_toe, -2.0 * h), DVec2::new(x_toe + run, 0.0));
    let above_floor = Rotated::planar(
        BoxShape::new(
            DVec2::new(x_toe - 2.0 * run, 0.0),
            DVec2::new(x_toe + 2.0 * run, 2.0 * run),
        ),
        toe,
        -beta,
    );
    let beach = Rotated::planar(Intersection(slab, above_floor), toe, beta);
    let beach_shape = || -> Box<dyn Shape<DVec2>> {
        if o.staircase {
            Box::new(beach)
        } else {
            Box::new(Conforming(beach))
        }
    };
    let mut summary = String::new();
    writeln!(
        summary,
        "solitary_runup: h = {h} m, l0 = {l0} m (h/{}), beach 1:{} from x = {x_toe} m, gauge at x = {x_gauge} m; breaking limit A/h < {:.3}",
        o.layers,
        o.cot,
        0.818 * o.cot.powf(-10.0 / 9.0)
    )?;
    writeln!(
        summary,
        "beach: {}; paddle: {}; collision correction: {}; shifting with the asymmetry test: {}; gradient: {}",
        if o.staircase {
            "on the scene's lattice (staircase)"
        } else {
            "conforming (particles in layers parallel to the slope)"
        },
        o.theory.describe(),
        o.collision
            .map_or("off".to_string(), |d| format!("{d} l0, e = 0.2")),
        options::shifting_label(o.shifting, o.relative_shifting),
        if o.minimum_pressure_gradient {
            "minimum pressure"
        } else {
            "the case's (piezometric)"
        }
    )?;
    writeln!(
        summary,
        "{:>5} {:>10} {:>9} {:>9} {:>9} {:>10} {:>9} {:>10} {:>8} {:>8}",
        "A/h",
        "gauge A/h",
        "R/h",
        "tip R/h",
        "law(A)",
        "err",
        "law(gauge)",
        "err",
        "steps",
        "wall s"
    )?;
    // The same run-up read from the still water's own level at the gauge.
    let mut zeroed = Vec::new();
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
        let (c, k) = (piston.celerity(), piston.wave_number());
        let builder = solitary_wave_2d(flume)?.solver(ConjugateGradient::new(
            CgParams::default(),
            Multigrid::new(MultigridParams {
                coarse_scaling: o.coarse_scaling,
                ..MultigridParams::default()
            }),
        ));
        let mut params = *builder.parameters_ref();
        // Δt ≤ 0.1 l₀/√(g h): the flume's default cap of 1e-3 s let a particle of the
        // toe, where the fluid's lattice meets the turned beach a spacing apart, fall into
        // the gap and run away at h/40 (t = 0.017 s); 2.5e-4 s, this cap there, holds.
        params.time_step = TimeStep::Courant(CourantLimits::new(0.2, 0.1 * l0 / (9.81 * h).sqrt()));
        params.collision = o.collision.map(|d| Collision {
            distance_over_l0: d,
            ..Collision::at(mps::CollisionStage::Corrected)
        });
        if o.shifting {
            params.shifting = Some(options::shifting(o.relative_shifting));
            params.free_surface.asymmetry = Some(Asymmetry::default());
        }
        if o.minimum_pressure_gradient {
            params.gradient = GradientForm::MinimumPressure;
        }
        let checkpoint = o.out.join(format!("checkpoint_A{ratio}.ckpt"));
        let progress_file = o.out.join(format!("progress_A{ratio}.txt"));
        let csv_file = o.out.join(format!("runup_A{ratio}.csv"));
        let resume = o.resume && checkpoint.exists();
        let builder = builder
            .parameters(params)
            .boundary(beach_shape())
            .fluid_overlap(FluidOverlap::Remove);
        let mut sim = if resume {
            builder.resume_from(&checkpoint).build()?
        } else {
            builder.build()?
        };
        // Up the beach and back: the crest reaches the toe, climbs (h + R) cot β at about
        // √(g h), and the shoreline needs about as long to turn.
        let climb = 2.0 * (h * o.cot) / (9.81 * h).sqrt();
        let t_toe = piston.peak_time() + x_toe / c;
        let t_end = t_toe + 2.0 / (k * c) + climb;
        let clock = Instant::now();
        let (mut csv, mut p) = if resume {
            let p = Progress::from_text(&std::fs::read_to_string(&progress_file)?)?;
            if p.steps != sim.steps() {
                return Err(format!(
                    "{} is at step {}, {} at step {}: they were not saved together",
                    progress_file.display(),
                    p.steps,
                    checkpoint.display(),
                    sim.steps()
                )
                .into());
            }
            println!(
                "A/h = {ratio}: resumed at step {}, t = {} s",
                p.steps,
                sim.time()
            );
            (std::fs::read_to_string(&csv_file)?, p)
        } else {
            (
                String::from(
                    "time [s],eta at gauge [m],shoreline height [m],highest particle on the beach [m]\n",
                ),
                Progress::START,
            )
        };
        let wall_before = p.wall;
        // The fluid near the beach and the part of it touching the beach above still
        // water, refilled every step.
        let (mut near, mut wet): (Vec<DVec2>, Vec<DVec2>) = (Vec::new(), Vec::new());
        while sim.time() < t_end {
            sim.step()?;
            p.steps += 1;
            let fluid = &sim.positions()[..sim.fluid_count()];
            let eta = column_level(fluid.iter().map(|p| p.x), x_gauge, h, l0 * l0) - h;
            // The incident crest: until the crest reaches the toe (the wave's long front
            // reaches the beach earlier, so part of its reflection is in the reading).
            if sim.time() <= t_toe {
                p.crest = p.crest.max(eta);
            }
            // Fluid touching the beach above still water, highest first; the first of
            // those with a fluid neighbour (searched among the fluid near the beach).
            near.clear();
            near.extend(
                fluid
                    .iter()
                    .filter(|p| p.x > x_toe - 2.0 * l0 && p.y > h - 2.0 * l0),
            );
            wet.clear();
            wet.extend(
                near.iter()
                    .filter(|p| p.y > h && beach.signed_distance(**p) < 1.5 * l0),
            );
            wet.sort_by(|a, b| b.y.total_cmp(&a.y));
            let shoreline = wet
                .iter()
                .find(|p| {
                    near.iter()
                        .any(|q| *q != **p && q.distance_squared(**p) < (1.5 * l0).powi(2))
                })
                .map_or(0.0, |p| p.y - h);
            let highest = wet.first().map_or(0.0, |p| p.y - h);
            p.runup = p.runup.max(shoreline);
            p.tip = p.tip.max(highest);
            if p.steps % 10 == 0 {
                writeln!(csv, "{},{eta},{shoreline},{highest}", sim.time())?;
            }
            if o.checkpoint_every > 0 && p.steps % o.checkpoint_every == 0 {
                p.wall = wall_before + clock.elapsed().as_secs_f64();
                sim.save_checkpoint(checkpoint.with_extension("new"))?;
                write_atomically(&csv_file, &csv)?;
                write_atomically(&progress_file, &p.to_text())?;
                std::fs::rename(checkpoint.with_extension("new"), &checkpoint)?;
            }
        }
        let wall = wall_before + clock.elapsed().as_secs_f64();
        let Progress {
            steps,
            crest,
            runup,
            tip,
            ..
        } = p;
        // The still water before the wave: from 0.5 s (after the start's settling) until
        // the theory's wave reaches 1% of A at the gauge (sech² = 0.01 at k c t = acosh 10).
        let t_front = piston.peak_time() + x_gauge / c - 10f64.acosh() / (k * c);
        let still = still_level(&csv, 0.5, t_front);
        std::fs::write(&csv_file, csv)?;
        for done in [&checkpoint, &progress_file] {
            if done.exists() {
                std::fs::remove_file(done)?;
            }
        }
        let law = synolakis(ratio, o.cot);
        let law_gauge = synolakis(crest / h, o.cot);
        let row = format!(
            "{ratio:5.3} {:10.4} {:9.4} {:9.4} {law:9.4} {:+9.1}% {law_gauge:10.4} {:+9.1}% {steps:8} {wall:8.1}",
            crest / h,
            runup / h,
            tip / h,
            100.0 * (runup / h / law - 1.0),
            100.0 * (runup / h / law_gauge - 1.0),
        );
        println!("{row}");
        writeln!(summary, "{row}")?;
        zeroed.push(match still {
            Some((level, scatter, samples)) => {
                let (a0, r0) = ((crest - level) / h, (runup - level) / h);
                let law0 = synolakis(a0, o.cot);
                format!(
                    "{ratio:5.3} {:+9.4} {:8.4} {samples:8} {t_front:8.2} {a0:10.4} {r0:9.4} {:+9.1}% {law0:10.4} {:+9.1}%",
                    level / h,
                    scatter / h,
                    100.0 * (r0 / law - 1.0),
                    100.0 * (r0 / law0 - 1.0),
                )
            }
            None => format!(
                "{ratio:5.3} no sample of the still water before the wave reaches the gauge (at {t_front:.2} s)"
            ),
        });
    }
    writeln!(
        summary,
        "R: the largest height above still water of a fluid particle within 1.5 l0 of the beach with a fluid neighbour within 1.5 l0 (tip R: of any fluid particle within 1.5 l0 of the beach); err: R against the law; gauge A: the crest at the gauge (a volume gauge over h) until the crest's time at the toe (the incident crest, with what the beach has reflected of the wave's front by then); law(A) = 2.831 sqrt(cot b) (A/h)^(5/4) with the nominal A, law(gauge) with the gauge's crest"
    )?;
    writeln!(
        summary,
        "\nRead from the still water's own level at the gauge (zeroed as a laboratory zeroes its gauges):\n{:>5} {:>9} {:>8} {:>8} {:>8} {:>10} {:>9} {:>10} {:>10} {:>10}",
        "A/h",
        "still/h",
        "rms/h",
        "samples",
        "until s",
        "gauge A/h",
        "R/h",
        "err",
        "law(gauge)",
        "err"
    )?;
    for row in &zeroed {
        writeln!(summary, "{row}")?;
    }
    writeln!(
        summary,
        "still: the mean of the level at the gauge less h over the series' samples (every 10 steps) from 0.5 s until the theory's wave reaches 1% of A there, rms its scatter; gauge A and R here are read from that level, err against the law with the nominal A and with that gauge A"
    )?;
    print!("{summary}");
    std::fs::write(o.out.join("summary.txt"), summary)?;
    Ok(())
}
