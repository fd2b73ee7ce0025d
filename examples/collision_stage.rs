//! Where the collision correction acts, against the round-off of the pressure solve: the
//! Koshizuka & Oka dam break of the stability suite (column L × 2L, tank 4L × 8L,
//! l₀ = L/16, collision δ = 0.5 l₀, e = 0.2) run for 5 s with each
//! [`CollisionStage`], under small changes that only move the solution's last digits:
//! the multigrid's over-correction α (1, 1.2, 1.3, 1.4, 1.5) and the solver's tolerance
//! (1e-8, 5e-9), with the minimum-pressure and the piezometric gradient.
//!
//! `cargo run --release --example collision_stage [-- --out DIR]`
//!
//! Each run prints the largest fluid pressure and its time, the largest speed, the
//! number of steps above 30 kPa, and how the run ended; the summary counts the runs per
//! stage that failed or exceeded the stability suite's bound, 20 ρ g (2L).
//!
//! `cargo run --release --example collision_stage -- --open-tank [--out DIR]` runs
//! instead the open-tank dam break whose runaway `StepError::Runaway` was made for
//! (water 0.6 × 0.3 m in a tank 1.61 × 0.6 m, water thrown over the walls removed) for
//! 3 s at l₀ = 0.02, 0.01, 0.0075 and 0.005 m, without the collision correction and with
//! it (δ = 0.5 l₀, e = 0.2) at each stage, and at l₀ = 0.01 m each stage again under the
//! solve's round-off perturbations (α = 1.2, 1.4; tolerance 5e-9); it writes
//! `open_tank.txt`.
//!
//! `cargo run --release --example collision_stage -- --box-3d [--out DIR]` runs the 3D
//! dam break on a box in the geometry of Kleefsman et al. (2005) (tank 3.22 × 1 × 1 m,
//! water 1.228 × 1 × 0.55 m at its far end, a box 0.161 × 0.403 × 0.161 m on the floor
//! at x = 0.6635–0.8245 m, centred across; water thrown over the walls removed) for 3 s
//! at l₀ = 0.05 and 0.04 m, without the collision correction and with it at each stage;
//! it writes `box_3d.txt`.

use glam::DVec2;
use mps::operators::gradient::GradientForm;
use mps::pressure::solver::{CgParams, ConjugateGradient, Multigrid, MultigridParams};
use mps::scene::geometry::{BoxShape, Tank};
use mps::{Collision, CollisionStage, Parameters, Simulation};
use std::fmt::Write as _;

/// What one run measured.
struct Outcome {
    steps: u64,
    max_pressure: f64,
    at: f64,
    max_speed: f64,
    above_30_kpa: usize,
    error: Option<String>,
}

fn run(stage: CollisionStage, gradient: GradientForm, alpha: f64, tol: f64) -> Outcome {
    let l = mps::cases::KO_COLUMN;
    let l0 = l / 16.0;
    let (w, h) = (4.0 * l, 8.0 * l);
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            gradient,
            collision: Some(Collision::at(stage)),
            ..Parameters::default()
        })
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(w, h), 4.0 * l0))
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(l, 2.0 * l)))
        .solver(solver(alpha, tol))
        .build()
        .expect("the dam break is a valid scene");
    let nf = sim.fluid_count();
    let mut o = Outcome {
        steps: 0,
        max_pressure: 0.0,
        at: 0.0,
        max_speed: 0.0,
        above_30_kpa: 0,
        error: None,
    };
    while sim.time() < 5.0 {
        match sim.step() {
            Ok(info) => o.max_speed = o.max_speed.max(info.max_speed),
            Err(e) => {
                o.error = Some(e.to_string());
                break;
            }
        }
        o.steps = sim.steps();
        let p = sim.pressures()[..nf].iter().fold(0.0f64, |a, &b| a.max(b));
        if p > 30e3 {
            o.above_30_kpa += 1;
        }
        if p > o.max_pressure {
            o.max_pressure = p;
            o.at = sim.time();
        }
    }
    o
}

/// The multigrid CG with over-correction `alpha` and tolerance `tol`.
fn solver(alpha: f64, tol: f64) -> ConjugateGradient<Multigrid> {
    ConjugateGradient::new(
        CgParams {
            tolerance: tol,
            ..CgParams::default()
        },
        Multigrid::new(MultigridParams {
            coarse_scaling: alpha,
            ..MultigridParams::default()
        }),
    )
}

/// A table of its own: the flag that asks for it, what makes it, the file it goes to.
type Mode = (&'static str, fn() -> String, &'static str);

/// Steps `sim` to 3 s or to its first failed step, reading `measure` after each step
/// that succeeded: the largest reading and its time, the largest speed, and how the run
/// ended ("3 s" or the error).
fn three_seconds<V: mps::Vector>(
    sim: &mut Simulation<V>,
    measure: impl Fn(&Simulation<V>) -> f64,
) -> (f64, f64, f64, String) {
    let (mut max, mut at, mut vmax, mut end) = (0.0f64, 0.0, 0.0f64, "3 s".to_string());
    while sim.time() < 3.0 {
        match sim.step() {
            Ok(info) => vmax = vmax.max(info.max_speed),
            Err(e) => {
                end = format!("failed: {e}");
                break;
            }
        }
        let value = measure(sim);
        if value > max {
            (max, at) = (value, sim.time());
        }
    }
    (max, at, vmax, end)
}

/// The open-tank dam break at spacing `l0` for 3 s, with the collision correction at
/// `stage` (none for `None`): one line of the table.
fn open_tank(l0: f64, stage: Option<CollisionStage>, alpha: f64, tol: f64) -> String {
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            collision: stage.map(Collision::at),
            outflow: mps::Outflow::Remove,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(0.6, 0.3)))
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(1.61, 0.6), 4.0 * l0))
        .solver(solver(alpha, tol))
        .build()
        .expect("the open-tank dam break is a valid scene");
    let clock = std::time::Instant::now();
    let (pmax, at, vmax, end) = three_seconds(&mut sim, |sim| {
        sim.pressures()[..sim.fluid_count()]
            .iter()
            .fold(0.0f64, |a, &b| a.max(b))
    });
    let stage = stage.map_or("none".to_string(), |s| format!("{s:?}"));
    format!(
        "{l0:<7} {stage:<10} {alpha:>5} {tol:>7.0e} {:>6} {:>8} {:>10.1} {at:>7.3} {vmax:>8.2} {:>6.0}  {end}\n",
        sim.steps(),
        sim.left_domain(),
        pmax / 1e3,
        clock.elapsed().as_secs_f64()
    )
}

/// The 3D dam break on a box (Kleefsman et al. 2005) at spacing `l0` for 3 s, with the
/// collision correction at `stage` (none for `None`): one line of the table.
fn box_3d(l0: f64, stage: Option<CollisionStage>) -> String {
    let builder = mps::cases::dam_break_on_a_box_3d(l0);
    let p = *builder.parameters_ref();
    let mut sim = builder
        .parameters(Parameters {
            collision: stage.map(Collision::at),
            ..p
        })
        .build()
        .expect("the 3D dam break on a box is a valid scene");
    let clock = std::time::Instant::now();
    let (fmax, at, vmax, end) = three_seconds(&mut sim, |sim| {
        sim.obstacle("box").expect("the box").force().x.abs()
    });
    let stage = stage.map_or("none".to_string(), |s| format!("{s:?}"));
    format!(
        "{l0:<6} {:>6} {stage:<10} {:>6} {:>7} {fmax:>9.1} {at:>7.3} {vmax:>8.2} {:>6.0}  {end}\n",
        sim.fluid_count() + sim.left_domain(),
        sim.steps(),
        sim.left_domain(),
        clock.elapsed().as_secs_f64()
    )
}

/// The `--box-3d` table.
fn box_3d_table() -> String {
    let mut text = format!(
        "collision_stage --box-3d: the dam break on a box of Kleefsman et al. (2005), 3 s, outflow removed; |Fx| the box's largest streamwise force\n{:<6} {:>6} {:<10} {:>6} {:>7} {:>9} {:>7} {:>8} {:>6}  end\n",
        "l0 m", "fluid", "collision", "steps", "thrown", "|Fx| N", "at s", "vmax m/s", "wall s"
    );
    print!("{text}");
    for l0 in [0.05, 0.04] {
        for stage in [
            None,
            Some(CollisionStage::Corrected),
            Some(CollisionStage::Predicted),
        ] {
            let line = box_3d(l0, stage);
            print!("{line}");
            text.push_str(&line);
        }
    }
    text
}

/// The `--open-tank` table.
fn open_tank_table() -> String {
    let mut text = format!(
        "collision_stage --open-tank: water 0.6 x 0.3 m in a tank 1.61 x 0.6 m, 3 s, outflow removed\n{:<7} {:<10} {:>5} {:>7} {:>6} {:>8} {:>10} {:>7} {:>8} {:>6}  end\n",
        "l0 m",
        "collision",
        "alpha",
        "tol",
        "steps",
        "thrown",
        "pmax kPa",
        "at s",
        "vmax m/s",
        "wall s"
    );
    let stages = [
        None,
        Some(CollisionStage::Corrected),
        Some(CollisionStage::Predicted),
    ];
    print!("{text}");
    let tol = CgParams::default().tolerance;
    let mut runs: Vec<(f64, Option<CollisionStage>, f64, f64)> = Vec::new();
    for l0 in [0.02, 0.01, 0.0075, 0.005] {
        runs.extend(stages.iter().map(|&s| (l0, s, 1.0, tol)));
    }
    for (alpha, t) in [(1.2, tol), (1.4, tol), (1.0, 5e-9)] {
        runs.extend(stages[1..].iter().map(|&s| (0.01, s, alpha, t)));
    }
    for (l0, stage, alpha, t) in runs {
        let line = open_tank(l0, stage, alpha, t);
        print!("{line}");
        text.push_str(&line);
    }
    text
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let out = args
        .iter()
        .position(|a| a == "--out")
        .and_then(|i| args.get(i + 1))
        .cloned();
    let tables: [Mode; 2] = [
        ("--box-3d", box_3d_table, "box_3d.txt"),
        ("--open-tank", open_tank_table, "open_tank.txt"),
    ];
    for (flag, table, file) in tables {
        if args.iter().any(|a| a == flag) {
            let text = table();
            if let Some(dir) = out {
                std::fs::create_dir_all(&dir).expect("output directory");
                std::fs::write(format!("{dir}/{file}"), text).expect("table written");
            }
            return;
        }
    }
    let bound = 20.0 * 1000.0 * 9.81 * 2.0 * mps::cases::KO_COLUMN;
    let mut text = String::new();
    let _ = writeln!(
        text,
        "collision_stage: K&O dam break, l0 = L/16, 5 s; bound 20 rho g 2L = {:.1} kPa",
        bound / 1e3
    );
    let _ = writeln!(
        text,
        "{:<10} {:<12} {:>5} {:>7} {:>6} {:>10} {:>7} {:>8} {:>6}  end",
        "stage", "gradient", "alpha", "tol", "steps", "pmax kPa", "at s", "vmax m/s", ">30kPa"
    );
    print!("{text}");
    let mut summary = String::new();
    for stage in [CollisionStage::Corrected, CollisionStage::Predicted] {
        let (mut runs, mut failed, mut over, mut worst, mut fastest) = (0, 0, 0, 0.0f64, 0.0f64);
        for (gname, gradient) in [
            ("minimum", GradientForm::MinimumPressure),
            ("piezometric", GradientForm::MinimumPiezometric),
        ] {
            for alpha in [1.0, 1.2, 1.3, 1.4, 1.5] {
                for tol in [1e-8, 5e-9] {
                    let o = run(stage, gradient, alpha, tol);
                    runs += 1;
                    let end = match &o.error {
                        Some(e) => {
                            failed += 1;
                            format!("failed: {e}")
                        }
                        None => "5 s".to_string(),
                    };
                    if o.max_pressure > bound {
                        over += 1;
                    }
                    worst = worst.max(o.max_pressure);
                    fastest = fastest.max(o.max_speed);
                    let line = format!(
                        "{:<10} {:<12} {:>5} {:>7.0e} {:>6} {:>10.1} {:>7.3} {:>8.2} {:>6}  {end}\n",
                        format!("{stage:?}"),
                        gname,
                        alpha,
                        tol,
                        o.steps,
                        o.max_pressure / 1e3,
                        o.at,
                        o.max_speed,
                        o.above_30_kpa
                    );
                    print!("{line}");
                    text.push_str(&line);
                }
            }
        }
        let _ = writeln!(
            summary,
            "{stage:?}: {runs} runs, {failed} failed, {over} above the bound; largest pressure {:.1} kPa, largest speed {:.2} m/s",
            worst / 1e3,
            fastest
        );
    }
    print!("{summary}");
    text.push_str(&summary);
    if let Some(dir) = out {
        std::fs::create_dir_all(&dir).expect("output directory");
        std::fs::write(format!("{dir}/summary.txt"), text).expect("summary written");
    }
}
