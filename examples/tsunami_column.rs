//! The flagship case (Yeh & Petroff; Arnason 2005): a dam-break bore strikes a tall square column; the force
//! on the column and the velocity in front of it are compared with the Yeh & Petroff /
//! Arnason experiment. Uses only the public API.
//!
//! `cargo run --release --example tsunami_column -- --help` lists the options.

#[path = "common/failure.rs"]
mod failure;
#[path = "common/options.rs"]
mod options;
#[path = "common/plot.rs"]
mod plot;

use indicatif::{ProgressBar, ProgressStyle};
#[path = "common/series.rs"]
mod series;
use mps::cases::{TSUNAMI_PROBE, tsunami_column};
use mps::dynamics::Table;
use mps::glam::DVec3;
use mps::pressure::solver::{
    CgParams, Cholesky, ConjugateGradient, Jacobi, LinearSolver, Multigrid, MultigridParams,
};
use mps::scene::geometry::BoxShape;
use mps::{OutputConfig, Parameters, Probe, StageTimes};
use plot::Series;
use series::{first_crossing, moving_average, peak, read_table, rms_difference};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// Dam-break bore on a square column vs Yeh & Petroff. Writes series.csv (t, column force
/// Fx Fy Fz, probe velocity), summary.txt, force.png and velocity.png (against the
/// experiment) in the output folder, and prints the errors against the experiment.
#[derive(clap::Parser)]
#[command(name = "tsunami_column")]
struct Options {
    /// Particle spacing l0 (m): 0.015 gives about 25k fluid particles (about 3 minutes on
    /// 2 cores); the paper's resolution is 0.01 (about 16 minutes; docs/performance.md).
    #[arg(long, default_value_t = 0.015)]
    l0: f64,
    /// Simulated end time (s): 2.5 covers the impact, the quasi-steady load and the
    /// reflected wave's negative force at about 1.5 s.
    #[arg(long, default_value_t = 2.5, value_parser = options::positive)]
    end: f64,
    /// Output folder.
    #[arg(long, default_value = "out/tsunami_column")]
    out: PathBuf,
    /// Write ParaView frames every this many seconds (default: none).
    #[arg(long)]
    frames: Option<f64>,
    /// The pressure solver.
    #[arg(long, value_enum, default_value_t = SolverName::Multigrid)]
    solver: SolverName,
    /// The conjugate gradient's relative tolerance (default: the case's,
    /// `cases::TSUNAMI_TOLERANCE`, 1e-6).
    #[arg(long, default_value_t = mps::cases::TSUNAMI_TOLERANCE)]
    tol: f64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Moving-average window for the force (s).
    #[arg(long, default_value_t = 0.02)]
    smooth: f64,
    /// Collision distance as a fraction of l0 (default: the case's); 0 switches it off.
    #[arg(long)]
    collision: Option<f64>,
    /// Run the collision correction on the predicted state, before the pressure
    /// (`CollisionStage::Predicted`), instead of on the corrected velocities.
    #[arg(long)]
    collision_predicted: bool,
    /// Courant number of the time step (default: the case's, 0.2).
    #[arg(long)]
    courant: Option<f64>,
    /// Wave Courant number C_g of the time step (default: the case's, 0.3); 0 leaves
    /// the wave limit out.
    #[arg(long)]
    wave_courant: Option<f64>,
    /// Largest time step (s) (default: the case's, 1e-3).
    #[arg(long)]
    dt_max: Option<f64>,
    /// Lift the reservoir's gate at this speed (m/s) instead of removing it at t = 0: a
    /// plate 4 l0 thick across the tank just downstream of the water (x = 0.4 m), raised
    /// from the floor until its bottom clears 0.35 m, then held.
    #[arg(long, value_parser = options::positive)]
    gate_speed: Option<f64>,
    /// Switch on particle shifting (`Parameters::shifting`, its defaults).
    #[arg(long)]
    shifting: bool,
    /// With `--shifting`: scale the shift by each particle's speed relative to its
    /// neighbours (`ShiftingSpeed::Relative`) instead of its own speed.
    #[arg(long, requires = "shifting")]
    relative_shifting: bool,
    /// Switch on the free-surface asymmetry test (`FreeSurfaceCriterion::asymmetry`).
    #[arg(long)]
    asymmetry: bool,
    /// Use the higher-order Laplacian in the pressure equation
    /// (`PressureLaplacian::HigherOrder`, Khayyer & Gotoh 2010).
    #[arg(long)]
    higher_order_laplacian: bool,
    /// Use the error-compensating source (`PressureSource::ErrorCompensating`, Khayyer &
    /// Gotoh 2011) in place of the case's.
    #[arg(long)]
    ecs: bool,
    /// Compressibility α of the pressure equation (1/Pa) (default: the case's, water's
    /// 4.5e-10); 1/(ρ c²) with c a chosen speed of sound.
    #[arg(long)]
    compressibility: Option<f64>,
    /// Use the minimum-pressure gradient of the piezometric pressure
    /// (`GradientForm::MinimumPiezometric`) in place of the case's minimum-pressure form.
    #[arg(long)]
    piezometric_gradient: bool,
    /// Re-sort the fluid in memory by cell every this many steps
    /// (`Parameters::sort_fluid_every`; default: the case's); 0 switches it off.
    #[arg(long)]
    sort_every: Option<u32>,
    /// The multigrid's over-correction α (`MultigridParams::coarse_scaling`; 1: none,
    /// the default).
    #[arg(long, default_value_t = 1.0)]
    coarse_scaling: f64,
}

/// The pressure solvers the example offers.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum SolverName {
    /// CG with the multigrid preconditioner (the default solver).
    Multigrid,
    /// CG with diagonal scaling.
    Jacobi,
    /// faer's sparse Cholesky factorisation.
    Cholesky,
}

impl Options {
    fn solver(&self) -> Box<dyn LinearSolver> {
        let cg = CgParams {
            tolerance: self.tol,
            max_iterations: 5000,
        };
        match self.solver {
            SolverName::Multigrid => Box::new(ConjugateGradient::new(
                cg,
                Multigrid::new(MultigridParams {
                    coarse_scaling: self.coarse_scaling,
                    ..MultigridParams::default()
                }),
            )),
            SolverName::Jacobi => Box::new(ConjugateGradient::new(cg, Jacobi::default())),
            SolverName::Cholesky => Box::new(Cholesky::default()),
        }
    }

    fn solver_name(&self) -> &'static str {
        match self.solver {
            SolverName::Multigrid => "multigrid",
            SolverName::Jacobi => "jacobi",
            SolverName::Cholesky => "cholesky",
        }
    }
}

fn main() -> Result<(), failure::Failure> {
    let o = <Options as clap::Parser>::parse();
    if let Some(n) = o.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()?;
    }
    let probe_radius = 1.5 * o.l0;
    let case = tsunami_column(o.l0, probe_radius);
    let mut params: Parameters<_> = *case.parameters_ref();
    if let mps::TimeStep::Courant(limits) = &mut params.time_step {
        limits.courant = o.courant.unwrap_or(limits.courant);
        limits.wave_courant = o.wave_courant.unwrap_or(limits.wave_courant);
        limits.max = o.dt_max.unwrap_or(limits.max);
    }
    if let Some(d) = o.collision {
        params.collision = (d > 0.0).then(|| mps::Collision {
            distance_over_l0: d,
            ..params.collision.unwrap_or_default()
        });
    }
    if o.collision_predicted {
        params.collision = params.collision.map(|c| mps::Collision {
            stage: mps::CollisionStage::Predicted,
            ..c
        });
    }
    if let Some(a) = o.compressibility {
        params.compressibility = a;
    }
    if let Some(k) = o.sort_every {
        params.sort_fluid_every = (k > 0).then_some(k);
    }
    if o.shifting {
        params.shifting = Some(options::shifting(o.relative_shifting));
    }
    if o.asymmetry {
        params.free_surface.asymmetry = Some(mps::operators::free_surface::Asymmetry::default());
    }
    if o.piezometric_gradient {
        params.gradient = mps::operators::gradient::GradientForm::MinimumPiezometric;
    }
    if o.higher_order_laplacian {
        params.pressure_laplacian = mps::PressureLaplacian::HigherOrder;
    }
    if o.ecs {
        params.source = mps::PressureSource::ErrorCompensating;
    }
    let case = match o.gate_speed {
        None => case,
        Some(v) => {
            let lift = 0.35;
            let gate = BoxShape::new(
                DVec3::new(0.4, -4.0 * o.l0, 0.0),
                DVec3::new(0.4 + 4.0 * o.l0, 0.61 + 4.0 * o.l0, 0.75),
            );
            let path = Table::new([(0.0, DVec3::ZERO), (lift / v, DVec3::new(0.0, 0.0, lift))])?;
            case.moving_boundary(gate, path)
        }
    };
    let mut sim = case
        .probe(Probe::point_velocity("ldv_point", TSUNAMI_PROBE))
        .parameters(params)
        .solver(o.solver())
        .output(OutputConfig {
            dir: o.out.clone(),
            time_series: true,
            frame_interval: o.frames,
        })
        .build()?;
    println!(
        "l0 = {} m: {} fluid, {} wall, {} total particles ({} fluid lattice points removed where they would overlap a solid); {} threads",
        o.l0,
        sim.fluid_count(),
        sim.wall_count(),
        sim.particle_count(),
        sim.removed_fluid(),
        rayon::current_num_threads()
    );
    let bar = ProgressBar::new(1000);
    bar.set_style(ProgressStyle::with_template(
        "{bar:40} t = {msg} [{elapsed_precise} elapsed, ETA {eta}]",
    )?);
    let start = Instant::now();
    let (mut t, mut fx, mut u, mut u_point) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    // The velocity profile ux(z) in front of the probe, at these times after the bore's
    // arrival (diagnosis of the probe's reading).
    let profile_after = [0.05, 0.1, 0.2, 0.3];
    let (mut arrived, mut next_profile) = (None::<f64>, 0usize);
    let mut profile =
        String::from("time since arrival [s],z bin centre [m],fluid particles,mean ux [m/s]\n");
    let mut iterations = 0usize;
    let mut stages = StageTimes::default();
    let mut failure = None;
    while sim.time() < o.end {
        // On a failed step the series written so far stays valid and the comparison below
        // covers the time reached; the error is reported in the summary.
        let info = match sim.step() {
            Ok(info) => info,
            Err(e) => {
                failure = Some(e);
                break;
            }
        };
        iterations += info.iterations;
        stages += info.stages;
        t.push(sim.time());
        fx.push(sim.obstacle("column").ok_or("no column")?.force().x);
        u.push(sim.probe_values()[0]);
        u_point.push(sim.probe_values()[3]);
        if arrived.is_none() && sim.probe_values()[0] >= 0.5 {
            arrived = Some(sim.time());
        }
        if let Some(a) = arrived
            && next_profile < profile_after.len()
            && sim.time() >= a + profile_after[next_profile]
        {
            velocity_profile(&sim, sim.time() - a, &mut profile);
            next_profile += 1;
        }
        if sim.steps() % 10 == 0 {
            let rate = sim.steps() as f64 / start.elapsed().as_secs_f64();
            bar.set_position((1000.0 * sim.time() / o.end) as u64);
            bar.set_message(format!("{:.3} s, {rate:.1} steps/s", sim.time()));
        }
    }
    bar.finish();
    let wall = start.elapsed().as_secs_f64();

    // Comparison with the experiment: the force is aligned on its onset, the
    // velocity on the bore's arrival at the probe.
    let (te, fe) = read_table(include_str!("../tests/data/yeh_petroff_force.txt"));
    let (tv, ue) = read_table(include_str!("../tests/data/yeh_petroff_velocity.txt"));
    let fe_s = moving_average(&te, &fe, o.smooth);
    let fs = moving_average(&t, &fx, o.smooth);
    let onset_threshold = 3.0;
    let onset_exp = first_crossing(&te, &fe_s, onset_threshold).ok_or("no onset in data")?;
    let onset = first_crossing(&t, &fs, onset_threshold);
    let (peak_exp, t_peak_exp) = peak(&te, &fe_s);
    let (peak_sim, t_peak_sim) = peak(&t, &fs);
    let mut summary = String::new();
    let _ = writeln!(
        summary,
        "tsunami_column, l0 = {} m, end time {} s, solver {}, time step {:?}",
        o.l0,
        o.end,
        o.solver_name(),
        sim.parameters().time_step
    );
    if let Some(s) = sim.parameters().shifting {
        let _ = writeln!(summary, "particle shifting: {s:?}");
    }
    let _ = writeln!(
        summary,
        "pressure gradient: {:?}",
        sim.parameters().gradient
    );
    if let Some(c) = sim.parameters().collision
        && c.stage == mps::CollisionStage::Predicted
    {
        let _ = writeln!(summary, "collision correction: {c:?}");
    }
    if let Some(v) = o.gate_speed {
        let _ = writeln!(
            summary,
            "gate: lifted at {v} m/s from t = 0 (its bottom clears 0.35 m at {:.3} s)",
            0.35 / v
        );
    }
    let _ = writeln!(
        summary,
        "particles: {} fluid, {} wall, {} total; {} steps; wall time {wall:.1} s on {} threads; mean solver iterations {:.1}",
        sim.fluid_count(),
        sim.wall_count(),
        sim.particle_count(),
        sim.steps(),
        rayon::current_num_threads(),
        iterations as f64 / sim.steps().max(1) as f64
    );
    let _ = writeln!(
        summary,
        "fluid particles that left the domain (thrown over the tank's walls, removed): {}",
        sim.left_domain()
    );
    if let Some(e) = &failure {
        let _ = writeln!(summary, "the run stopped at t = {:.3} s: {e}", sim.time());
    }
    let _ = writeln!(
        summary,
        "time in the stages [s]: explicit {:.1}, neighbours {:.1}, density and surface {:.1}, assembly {:.1}, solve {:.1} (of which preconditioner set-up {:.1}), correction {:.1}, measurement {:.1}",
        stages.explicit,
        stages.neighbors,
        stages.density,
        stages.assembly,
        stages.solve,
        stages.solver_setup,
        stages.correction,
        stages.measurement
    );
    let _ = writeln!(
        summary,
        "force smoothed by a {} s centred moving average (experiment alike)",
        o.smooth
    );
    let _ = writeln!(
        summary,
        "peak force: {peak_sim:.2} N at {t_peak_sim:.3} s (experiment {peak_exp:.2} N at {t_peak_exp:.3} s): error {:+.1}%",
        100.0 * (peak_sim - peak_exp) / peak_exp
    );
    match onset {
        Some(onset) => {
            let shift = onset_exp - onset;
            let _ = writeln!(
                summary,
                "force onset (F >= {onset_threshold} N): {onset:.3} s (experiment {onset_exp:.3} s): difference {:+.3} s; simulation shifted by {shift:+.3} s for the RMS",
                onset - onset_exp
            );
            let window = (onset_exp, (onset_exp + 1.6).min(sim.time() + shift));
            let (rms, points) = rms_difference((&t, &fs), (&te, &fe), shift, window, false);
            let _ = writeln!(
                summary,
                "RMS force error over [onset, onset + 1.6 s]: {rms:.2} N ({points} experimental points)"
            );
            let neg = (0..t.len())
                .filter(|&k| t[k] > t_peak_sim + 0.5)
                .min_by(|&a, &b| fs[a].total_cmp(&fs[b]));
            let neg_exp = (0..te.len())
                .filter(|&k| te[k] > 1.0)
                .min_by(|&a, &b| fe_s[a].total_cmp(&fe_s[b]));
            if let (Some(a), Some(b)) = (neg, neg_exp) {
                let _ = writeln!(
                    summary,
                    "negative peak: {:.2} N at {:.3} s (aligned {:.3} s); experiment {:.2} N at {:.3} s",
                    fs[a],
                    t[a],
                    t[a] + shift,
                    fe_s[b],
                    te[b]
                );
            }
        }
        None => {
            let _ = writeln!(
                summary,
                "force onset: the bore did not reach the column by t = {:.3} s",
                sim.time()
            );
        }
    }
    // The velocity record's t = 0 is the bore's arrival at the probe.
    let arrival = first_crossing(&t, &u, 0.5);
    match arrival {
        Some(arrival) => {
            let window = (f64::NEG_INFINITY, sim.time() - arrival);
            let (rms, _) = rms_difference((&t, &u), (&tv, &ue), -arrival, window, false);
            let _ = writeln!(
                summary,
                "velocity at the probe {TSUNAMI_PROBE} (radius {probe_radius:.5} m): bore arrives at {arrival:.3} s (u >= 0.5 m/s); aligned RMS velocity error {rms:.3} m/s over the record"
            );
        }
        None => {
            let _ = writeln!(summary, "velocity: the bore did not reach the probe");
        }
    }
    if let Some(arrival) = first_crossing(&t, &u_point, 0.5) {
        let window = (f64::NEG_INFINITY, sim.time() - arrival);
        let (rms, _) = rms_difference((&t, &u_point), (&tv, &ue), -arrival, window, false);
        let _ = writeln!(
            summary,
            "point velocity (LDV: fluid only, weight (1 - r/re)^2 within re of the probe): bore arrives at {arrival:.3} s; aligned RMS velocity error {rms:.3} m/s over the record"
        );
    }
    print!("{summary}");
    std::fs::write(o.out.join("summary.txt"), &summary)?;
    std::fs::write(o.out.join("profile.csv"), &profile)?;
    let shift = onset.map_or(0.0, |onset| onset_exp - onset);
    let every = (t.len() / 4000).max(1);
    plot::lines(
        &o.out.join("force.png"),
        &format!(
            "Force on the column, l0 = {} m (simulation shifted by {shift:+.3} s)",
            o.l0
        ),
        "t [s] (experiment's clock)",
        "Fx [N]",
        &[
            Series {
                label: "experiment (Yeh & Petroff, Arnason 2005)",
                points: te.iter().copied().zip(fe.iter().copied()).collect(),
                line: false,
            },
            Series {
                label: &format!("mps, {} s moving average", o.smooth),
                points: t
                    .iter()
                    .zip(&fs)
                    .step_by(every)
                    .map(|(a, b)| (a + shift, *b))
                    .collect(),
                line: true,
            },
        ],
    )?;
    let arrival_time = arrival.unwrap_or(0.0);
    // A velocity series on the record's clock (time since the bore's arrival).
    let since_arrival = |v: &[f64]| -> Vec<(f64, f64)> {
        t.iter()
            .zip(v)
            .step_by(every)
            .filter(|(a, _)| **a >= arrival_time - 0.1)
            .map(|(a, b)| (a - arrival_time, *b))
            .collect()
    };
    plot::lines(
        &o.out.join("velocity.png"),
        &format!(
            "Velocity at the probe, l0 = {} m (aligned on the bore's arrival)",
            o.l0
        ),
        "time since arrival [s]",
        "ux [m/s]",
        &[
            Series {
                label: "experiment (Yeh & Petroff, Arnason 2005)",
                points: tv.iter().copied().zip(ue.iter().copied()).collect(),
                line: false,
            },
            Series {
                label: &format!("mps, mean within {probe_radius:.5} m"),
                points: since_arrival(&u),
                line: true,
            },
            Series {
                label: "mps, point probe (fluid only, within re)",
                points: since_arrival(&u_point),
                line: true,
            },
        ],
    )?;
    println!("wrote {}", o.out.display());
    match failure {
        Some(e) => Err(e.into()),
        None => Ok(()),
    }
}

/// Appends the mean ux of the fluid particles within ±1.5 cm in x and ±3 cm in y of the
/// probe, in 1 cm bins of z from the floor to 0.1 m, to `out` (CSV rows).
fn velocity_profile(sim: &mps::Simulation<DVec3>, after: f64, out: &mut String) {
    let bins = 10;
    let (mut sum, mut count) = (vec![0.0; bins], vec![0usize; bins]);
    for (r, v) in sim.positions()[..sim.fluid_count()]
        .iter()
        .zip(sim.velocities())
    {
        let d = *r - TSUNAMI_PROBE;
        if d.x.abs() <= 0.015 && d.y.abs() <= 0.03 && r.z >= 0.0 {
            let k = (r.z / 0.01) as usize;
            if k < bins {
                sum[k] += v.x;
                count[k] += 1;
            }
        }
    }
    for k in 0..bins {
        if count[k] > 0 {
            let _ = writeln!(
                out,
                "{after:.3},{:.3},{},{:.4}",
                (k as f64 + 0.5) * 0.01,
                count[k],
                sum[k] / count[k] as f64
            );
        }
    }
}
