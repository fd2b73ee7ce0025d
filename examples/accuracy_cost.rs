//! What accuracy costs in time: a matrix of operator and solver options on three cases
//! with known answers, each at three resolutions, priced in error and wall time.
//!
//! `cargo run --release --example accuracy_cost -- --help` lists the options. Writes
//! `accuracy_cost.csv` (one row per case, configuration and resolution), `orders.csv`
//! (observed convergence order per case and configuration), `tables.md` (the result
//! tables of docs/accuracy-vs-cost.md), `recommendation.md` (the
//! cheapest run for each target error) and one Pareto plot per case (error against wall
//! time, log scales) into the output folder.

#[path = "common/failure.rs"]
mod failure;
#[path = "common/plot.rs"]
mod plot;

use glam::DVec2;
#[path = "common/series.rs"]
mod series;
use mps::cases::{KO_COLUMN, dam_break_2d, tsunami_column};
use mps::operators::free_surface::Asymmetry;
use mps::operators::gradient::GradientForm;
use mps::pressure::solver::{
    CgParams, Cholesky, ConjugateGradient, Identity, Jacobi, LinearSolver, Multigrid,
    MultigridParams, Preconditioner,
};
use mps::scene::geometry::{BoxShape, Tank};
use mps::{
    Collision, CourantLimits, Parameters, PressureLaplacian, PressureSource, Shifting, Simulation,
    TimeStep, Vector,
};
use plot::Series;
use series::{first_crossing, moving_average, observed_order, peak, read_table, rms_difference};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// Error against wall time for MPS options: each case at several resolutions, one knob
/// at a time from its defaults.
#[derive(clap::Parser)]
#[command(name = "accuracy_cost")]
struct Options {
    /// Output folder.
    #[arg(long, default_value = "docs/results/accuracy_cost")]
    out: PathBuf,
    /// Comma-separated subset of hydrostatic,dam_break,column (default: all).
    #[arg(long, value_delimiter = ',')]
    cases: Option<Vec<String>>,
    /// One coarse resolution per case and three configurations (a smoke test).
    #[arg(long)]
    quick: bool,
    /// Do not run: redo the orders, plots and recommendation from a table this example
    /// wrote.
    #[arg(long)]
    from: Option<PathBuf>,
    /// Comma-separated subset of the configurations (default: all).
    #[arg(long)]
    configs: Option<String>,
    /// Add the new rows to the output folder's table instead of replacing it.
    #[arg(long)]
    append: bool,
    /// Comma-separated resolutions l0 (m) of the column case, coarse to fine.
    #[arg(long, value_delimiter = ',', default_values_t = [0.02, 0.015, 0.0125])]
    column_l0: Vec<f64>,
}

/// The knobs the study turns, one at a time from each case's defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Knob {
    Standard,
    Laplacian31,
    Cmps,
    Mixed,
    HigherOrder,
    NeighbourCount,
    Collision,
    Cg4,
    Cg6,
    Mg4,
    Mg6,
    CgJacobi,
    CgIdentity,
    MultigridF32,
    Cholesky,
    Courant01,
    Courant04,
    Shifting,
    Asymmetry,
    ShiftingAsymmetry,
    HigherOrderLaplacian,
    ErrorCompensating,
    HlEcs,
    Piezometric,
}

const KNOBS: [Knob; 24] = [
    Knob::Standard,
    Knob::Laplacian31,
    Knob::Cmps,
    Knob::Mixed,
    Knob::HigherOrder,
    Knob::NeighbourCount,
    Knob::Collision,
    Knob::Cg4,
    Knob::Cg6,
    Knob::Mg4,
    Knob::Mg6,
    Knob::CgJacobi,
    Knob::CgIdentity,
    Knob::MultigridF32,
    Knob::Cholesky,
    Knob::Courant01,
    Knob::Courant04,
    Knob::Shifting,
    Knob::Asymmetry,
    Knob::ShiftingAsymmetry,
    Knob::HigherOrderLaplacian,
    Knob::ErrorCompensating,
    Knob::HlEcs,
    Knob::Piezometric,
];

fn cg<P: Preconditioner + 'static>(tolerance: f64, preconditioner: P) -> Box<dyn LinearSolver> {
    let params = CgParams {
        tolerance,
        max_iterations: 5000,
    };
    Box::new(ConjugateGradient::new(params, preconditioner))
}

impl Knob {
    fn name(self) -> &'static str {
        match self {
            Knob::Standard => "standard",
            Knob::Laplacian31 => "laplacian_3.1",
            Knob::Cmps => "cmps",
            Knob::Mixed => "mixed_0.05",
            Knob::HigherOrder => "hs",
            Knob::NeighbourCount => "neighbour_count",
            Knob::Collision => "collision",
            Knob::Cg4 => "cg_1e-4",
            Knob::Cg6 => "cg_1e-6",
            Knob::Mg4 => "mg_1e-4",
            Knob::Mg6 => "mg_1e-6",
            Knob::CgJacobi => "cg_jacobi",
            Knob::CgIdentity => "cg_no_preconditioner",
            Knob::MultigridF32 => "mg_f32",
            Knob::Cholesky => "cholesky",
            Knob::Courant01 => "courant_0.1",
            Knob::Courant04 => "courant_0.4",
            Knob::Shifting => "shifting",
            Knob::Asymmetry => "asymmetry",
            Knob::ShiftingAsymmetry => "shifting_asymmetry",
            Knob::HigherOrderLaplacian => "hl",
            Knob::ErrorCompensating => "ecs",
            Knob::HlEcs => "hl_ecs",
            Knob::Piezometric => "piezometric",
        }
    }

    /// What the knob changes (for the docs' table).
    fn what(self) -> &'static str {
        match self {
            Knob::Standard => "the case's defaults (paper eqs. 3–12)",
            Knob::Laplacian31 => "Laplacian radius 3.1 l0",
            Knob::Cmps => "CMPS gradient (Khayyer & Gotoh 2008)",
            Knob::Mixed => "mixed source, γ = 0.05 (Tanaka & Masunaga 2010)",
            Knob::HigherOrder => "higher-order source HS (Khayyer & Gotoh 2009)",
            Knob::NeighbourCount => "free surface also when N < 0.85 N0",
            Knob::Collision => "collision δ = 0.5, e = 0.2 (the column: 0.5 instead of 0.8)",
            Knob::Cg4 => "CG with Jacobi, tolerance 1e-4",
            Knob::Cg6 => "CG with Jacobi, tolerance 1e-6",
            Knob::Mg4 => "multigrid CG tolerance 1e-4",
            Knob::Mg6 => "multigrid CG tolerance 1e-6",
            Knob::CgJacobi => {
                "CG with Jacobi, tolerance 1e-8 (the default solver before the multigrid)"
            }
            Knob::CgIdentity => "CG without preconditioner (tolerance 1e-8)",
            Knob::MultigridF32 => "multigrid levels stored in f32 instead of f64",
            Knob::Cholesky => "sparse Cholesky",
            Knob::Courant01 => "Courant number 0.1",
            Knob::Courant04 => "Courant number 0.4",
            Knob::Shifting => "particle shifting, A = 2, at most 0.1 l0 a step (Lind et al. 2012)",
            Knob::Asymmetry => {
                "free surface only where the neighbours are uneven, α = 0.5, β_c = 0.9 (Khayyer et al. 2009)"
            }
            Knob::ShiftingAsymmetry => "shifting and the asymmetry test together",
            Knob::HigherOrderLaplacian => {
                "higher-order Laplacian HL in the pressure equation (Khayyer & Gotoh 2010)"
            }
            Knob::ErrorCompensating => {
                "higher-order source with the error-compensating source ECS (Khayyer & Gotoh 2011)"
            }
            Knob::HlEcs => "HL and ECS together",
            Knob::Piezometric => {
                "minimum-pressure gradient of the piezometric pressure (GradientForm::MinimumPiezometric)"
            }
        }
    }

    /// Whether the knob is run in 3D (a 3.1 l0 Laplacian quadruples the 3D matrix;
    /// Cholesky is meant for small or 2D systems).
    fn in_3d(self) -> bool {
        !matches!(self, Knob::Laplacian31 | Knob::Cholesky)
    }

    /// The pressure solver of the configuration.
    fn solver(self) -> Box<dyn LinearSolver> {
        match self {
            Knob::Cg4 => cg(1e-4, Jacobi::default()),
            Knob::Cg6 => cg(1e-6, Jacobi::default()),
            Knob::Mg4 => cg(1e-4, Multigrid::default()),
            Knob::Mg6 => cg(1e-6, Multigrid::default()),
            Knob::CgJacobi => cg(1e-8, Jacobi::default()),
            Knob::CgIdentity => cg(1e-8, Identity),
            Knob::MultigridF32 => cg(
                1e-8,
                Multigrid::new(MultigridParams {
                    single_precision: true,
                    ..MultigridParams::default()
                }),
            ),
            Knob::Cholesky => Box::new(Cholesky::default()),
            _ => cg(1e-8, Multigrid::default()),
        }
    }

    fn apply<V: Vector>(self, p: &mut Parameters<V>) {
        match self {
            Knob::Standard => {}
            Knob::Laplacian31 => p.laplacian_radius_over_l0 = 3.1,
            Knob::Cmps => p.gradient = GradientForm::Corrected,
            Knob::Mixed => p.source = PressureSource::Mixed { relaxation: 0.05 },
            Knob::HigherOrder => p.source = PressureSource::HigherOrder,
            Knob::NeighbourCount => p.free_surface.neighbor_ratio = Some(0.85),
            Knob::Collision => p.collision = Some(Collision::at(mps::CollisionStage::Corrected)),
            Knob::Cg4
            | Knob::Cg6
            | Knob::Mg4
            | Knob::Mg6
            | Knob::CgJacobi
            | Knob::CgIdentity
            | Knob::MultigridF32
            | Knob::Cholesky => {}
            Knob::Shifting => p.shifting = Some(Shifting::default()),
            Knob::Asymmetry => p.free_surface.asymmetry = Some(Asymmetry::default()),
            Knob::ShiftingAsymmetry => {
                p.shifting = Some(Shifting::default());
                p.free_surface.asymmetry = Some(Asymmetry::default());
            }
            Knob::HigherOrderLaplacian => p.pressure_laplacian = PressureLaplacian::HigherOrder,
            Knob::ErrorCompensating => p.source = PressureSource::ErrorCompensating,
            Knob::HlEcs => {
                p.pressure_laplacian = PressureLaplacian::HigherOrder;
                p.source = PressureSource::ErrorCompensating;
            }
            Knob::Piezometric => p.gradient = GradientForm::MinimumPiezometric,
            Knob::Courant01 => p.time_step = TimeStep::Courant(CourantLimits::new(0.1, 1e-3)),
            Knob::Courant04 => p.time_step = TimeStep::Courant(CourantLimits::new(0.4, 1e-3)),
        }
    }
}

/// One measured run.
#[derive(serde::Serialize, serde::Deserialize)]
struct Row {
    case: String,
    config: String,
    #[serde(rename = "l0 [m]")]
    l0: f64,
    #[serde(rename = "fluid particles")]
    particles: usize,
    /// Primary error (the Pareto plot's), and a secondary one.
    error: f64,
    error2: f64,
    #[serde(rename = "wall time [s]")]
    wall: f64,
    steps: u64,
    #[serde(rename = "mean CG iterations")]
    iterations: f64,
    status: String,
}

/// Steps `sim` until `t_end` or an error; returns (wall seconds, mean CG iterations,
/// status) and calls `each` after every step.
fn drive<V: Vector>(
    sim: &mut Simulation<V>,
    t_end: f64,
    mut each: impl FnMut(&Simulation<V>),
) -> (f64, f64, String) {
    let start = Instant::now();
    let mut iterations = 0usize;
    let mut status = "ok".to_string();
    while sim.time() < t_end {
        match sim.step() {
            Ok(info) => iterations += info.iterations,
            Err(e) => {
                status = format!("failed: {e}");
                break;
            }
        }
        each(sim);
    }
    let wall = start.elapsed().as_secs_f64();
    (wall, iterations as f64 / sim.steps().max(1) as f64, status)
}

/// Hydrostatic 2D tank 0.2 × 0.2 m, 1 s: error = |mean bottom-row pressure over 0.5–1 s
/// − ρ g (H − l₀/2)| relative (%); error2 = its RMS fluctuation in time, relative (%).
fn hydrostatic(config: Knob, l0: f64) -> Row {
    let (w, h) = (0.2, 0.2);
    let mut p = Parameters::<DVec2> {
        l0,
        // The study's rows are standard MPS: a collision correction only where the
        // row asks for one.
        collision: None,
        ..Parameters::default()
    };
    config.apply(&mut p);
    let built = Simulation::<DVec2>::builder()
        .parameters(p)
        .solver(config.solver())
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(w, 0.4), 4.0 * l0))
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(w, h)))
        .build();
    let mut sim = match built {
        Ok(sim) => sim,
        Err(e) => return failed("hydrostatic", config, l0, e.to_string()),
    };
    let nf = sim.fluid_count();
    let bottom: Vec<usize> = (0..nf).filter(|&i| sim.positions()[i].y < l0).collect();
    let mut samples = Vec::new();
    let (wall, iterations, status) = drive(&mut sim, 1.0, |s| {
        if s.time() >= 0.5 {
            let sum: f64 = bottom.iter().map(|&i| s.pressures()[i]).sum();
            samples.push(sum / bottom.len() as f64);
        }
    });
    let exact = 1000.0 * 9.81 * (h - 0.5 * l0);
    let mean = samples.iter().sum::<f64>() / samples.len().max(1) as f64;
    let var = samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / samples.len().max(1) as f64;
    let ok = status == "ok";
    Row {
        case: "hydrostatic".into(),
        config: config.name().into(),
        l0,
        particles: nf,
        error: if ok {
            100.0 * (mean - exact).abs() / exact
        } else {
            f64::NAN
        },
        error2: if ok {
            100.0 * var.sqrt() / exact
        } else {
            f64::NAN
        },
        wall,
        steps: sim.steps(),
        iterations,
        status,
    }
}

/// Koshizuka & Oka's dam break: error = relative RMS of the surge front against the
/// experiment over T ∈ [0.4, 2.75] (%); error2 = the same against K&O's MPS (%).
fn dam_break(config: Knob, l0: f64) -> Row {
    let l = KO_COLUMN;
    let builder = dam_break_2d(l0);
    let mut p = *builder.parameters_ref();
    config.apply(&mut p);
    let mut sim = match builder.parameters(p).solver(config.solver()).build() {
        Ok(sim) => sim,
        Err(e) => return failed("dam_break", config, l0, e.to_string()),
    };
    let t_scale = (2.0 * 9.81 / l).sqrt();
    let (mut ts, mut zs) = (vec![0.0], vec![1.0]);
    let (wall, iterations, status) = drive(&mut sim, 2.8 / t_scale, |s| {
        ts.push(s.time() * t_scale);
        zs.push(s.probe_values()[0] / l);
    });
    let rms = |(te, ze): (Vec<f64>, Vec<f64>)| {
        100.0 * rms_difference((&ts, &zs), (&te, &ze), 0.0, (0.4, 2.75), true).0
    };
    let ok = status == "ok";
    Row {
        case: "dam_break".into(),
        config: config.name().into(),
        l0,
        particles: sim.fluid_count(),
        error: if ok {
            rms(read_table(include_str!(
                "../tests/data/koshizuka_oka_1996_exp_front.txt"
            )))
        } else {
            f64::NAN
        },
        error2: if ok {
            rms(read_table(include_str!(
                "../tests/data/koshizuka_oka_1996_mps_front.txt"
            )))
        } else {
            f64::NAN
        },
        wall,
        steps: sim.steps(),
        iterations,
        status,
    }
}

/// The 3D column to 1 s: error = |peak force − experiment's| relative (%), both smoothed
/// over 0.02 s; error2 = RMS force error (N) over [onset, 1 s] after aligning onsets.
fn column(config: Knob, l0: f64) -> Row {
    let builder = tsunami_column(l0, 1.5 * l0);
    let mut p = *builder.parameters_ref();
    config.apply(&mut p);
    let mut sim = match builder.parameters(p).solver(config.solver()).build() {
        Ok(sim) => sim,
        Err(e) => return failed("column", config, l0, e.to_string()),
    };
    let (mut t, mut f) = (Vec::new(), Vec::new());
    let (wall, iterations, status) = drive(&mut sim, 1.0, |s| {
        t.push(s.time());
        f.push(s.obstacle("column").map_or(0.0, |o| o.force().x));
    });
    let (te, fe) = read_table(include_str!("../tests/data/yeh_petroff_force.txt"));
    let fe_s = moving_average(&te, &fe, 0.02);
    let (mut error, mut error2) = (f64::NAN, f64::NAN);
    if status == "ok" {
        let fs = moving_average(&t, &f, 0.02);
        let (peak_exp, _) = peak(&te, &fe_s);
        let (peak_sim, _) = peak(&t, &fs);
        error = 100.0 * (peak_sim - peak_exp).abs() / peak_exp;
        if let (Some(on_exp), Some(on)) = (
            first_crossing(&te, &fe_s, 3.0),
            first_crossing(&t, &fs, 3.0),
        ) {
            let shift = on_exp - on;
            error2 = rms_difference((&t, &fs), (&te, &fe), shift, (on_exp, 1.0 + shift), false).0;
        }
    }
    Row {
        case: "column".into(),
        config: config.name().into(),
        l0,
        particles: sim.fluid_count(),
        error,
        error2,
        wall,
        steps: sim.steps(),
        iterations,
        status,
    }
}

fn failed(case: &'static str, config: Knob, l0: f64, why: String) -> Row {
    Row {
        case: case.into(),
        config: config.name().into(),
        l0,
        particles: 0,
        error: f64::NAN,
        error2: f64::NAN,
        wall: 0.0,
        steps: 0,
        iterations: 0.0,
        status: format!("failed: {why}"),
    }
}

/// The per-case result tables of docs/accuracy-vs-cost.md, as Markdown.
fn result_tables(cases: &[&str], configs: &[Knob], rows: &[Row]) -> String {
    let mut md = String::new();
    for &case in cases {
        let (title, e1, e2) = match case {
            "hydrostatic" => (
                "Hydrostatic tank",
                "bottom-pressure error %",
                "RMS fluctuation %",
            ),
            "dam_break" => (
                "Koshizuka & Oka dam break",
                "front error vs experiment %",
                "front error vs K&O MPS %",
            ),
            _ => ("3D column", "peak-force error %", "RMS force error N"),
        };
        let _ = writeln!(
            md,
            "### {title}\n\n![{title}: error against wall time](results/accuracy_cost/pareto_{case}.png)\n"
        );
        let _ = writeln!(
            md,
            "| configuration | l₀ [m] | fluid particles | {e1} | {e2} | wall time [s] | steps | CG iterations per step | observed order |"
        );
        let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
        let value = |v: f64| {
            if v.is_finite() {
                format!("{v:.2}")
            } else {
                "—".to_string()
            }
        };
        for config in configs {
            let mine: Vec<&Row> = rows
                .iter()
                .filter(|r| r.case == case && r.config == config.name())
                .collect();
            let slope = order(&mine).map_or("—".to_string(), |o| format!("{o:.2}"));
            for (k, r) in mine.iter().enumerate() {
                let stopped = match r.status.strip_prefix("failed: ") {
                    Some(why) => format!(" (stopped: {})", why.split(',').next().unwrap_or(why)),
                    None => String::new(),
                };
                let (name, o) = if k == 0 {
                    (config.name(), slope.as_str())
                } else {
                    ("", "")
                };
                let _ = writeln!(
                    md,
                    "| {name} | {:.4} | {} | {}{stopped} | {} | {:.1} | {} | {:.0} | {o} |",
                    r.l0,
                    r.particles,
                    value(r.error),
                    value(r.error2),
                    r.wall,
                    r.steps,
                    r.iterations
                );
            }
        }
        md.push('\n');
    }
    md
}

/// Reads back the table `main` writes (`accuracy_cost.csv`).
fn read_rows(text: &str) -> Result<Vec<Row>, Box<dyn std::error::Error>> {
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let rows = reader.deserialize().collect::<Result<Vec<Row>, _>>()?;
    Ok(rows)
}

/// The observed order over a configuration's runs (the error is positive where it is
/// finite, so |e| is e).
fn order(rows: &[&Row]) -> Option<f64> {
    let points: Vec<(f64, f64)> = rows.iter().map(|r| (r.l0, r.error)).collect();
    observed_order(&points, 2)
}

fn main() -> Result<(), failure::Failure> {
    let o = <Options as clap::Parser>::parse();
    let (out, quick, from, only, append) = (o.out, o.quick, o.from, o.configs, o.append);
    if let Some(bad) = o.column_l0.iter().find(|&&l0| !(l0 > 0.0 && l0 <= 0.05)) {
        return Err(format!(
            "--column-l0: {bad} m is not a resolution of the column case (0 < l0 <= 0.05 m)"
        )
        .into());
    }
    let cases: Vec<&str> = ["hydrostatic", "dam_break", "column"]
        .into_iter()
        .filter(|c| {
            o.cases
                .as_ref()
                .is_none_or(|list| list.iter().any(|x| x == c))
        })
        .collect();
    std::fs::create_dir_all(&out)?;
    let resolutions = |case: &str| -> Vec<f64> {
        let all = match case {
            "hydrostatic" => vec![0.02, 0.01, 0.005],
            "dam_break" => vec![KO_COLUMN / 10.0, KO_COLUMN / 20.0, KO_COLUMN / 40.0],
            _ => o.column_l0.clone(),
        };
        if quick { all[..1].to_vec() } else { all }
    };
    let mut configs: Vec<Knob> = if quick {
        KNOBS[..3].to_vec()
    } else {
        KNOBS.to_vec()
    };
    if let Some(list) = &only {
        configs.retain(|k| list.split(',').any(|x| x == k.name()));
    }
    let threads = rayon::current_num_threads();
    println!(
        "accuracy_cost: {} cases, {} configurations, {threads} threads",
        cases.len(),
        configs.len()
    );
    let mut rows: Vec<Row> = Vec::new();
    if let Some(path) = &from {
        rows = read_rows(&std::fs::read_to_string(path)?)?;
        rows.retain(|r| cases.contains(&r.case.as_str()));
    } else {
        for &case in &cases {
            for config in &configs {
                if case == "column" && !config.in_3d() {
                    continue;
                }
                for l0 in resolutions(case) {
                    let row = match case {
                        "hydrostatic" => hydrostatic(*config, l0),
                        "dam_break" => dam_break(*config, l0),
                        _ => column(*config, l0),
                    };
                    println!(
                        "{case:12} {:16} l0 {:.4}: error {:8.3} ({:8.3}), {:7.1} s, {} steps, {:.1} CG it/step, {}",
                        row.config,
                        row.l0,
                        row.error,
                        row.error2,
                        row.wall,
                        row.steps,
                        row.iterations,
                        row.status
                    );
                    rows.push(row);
                }
            }
        }
    }

    if from.is_none() {
        if append {
            let mut old = read_rows(&std::fs::read_to_string(out.join("accuracy_cost.csv"))?)?;
            old.retain(|r| {
                !rows
                    .iter()
                    .any(|n| n.case == r.case && n.config == r.config && n.l0 == r.l0)
            });
            old.append(&mut rows);
            rows = old;
        }
        write_table(&out, &rows)?;
    }
    // Analyse every configuration present in the table, in the study's order.
    let present: Vec<Knob> = KNOBS
        .iter()
        .copied()
        .filter(|k| rows.iter().any(|r| r.config == k.name()))
        .collect();
    Ok(analyse(&out, &cases, &present, &rows, threads)?)
}

/// Writes `accuracy_cost.csv` (header from the field names, fields quoted where they
/// need it, RFC 4180).
fn write_table(out: &std::path::Path, rows: &[Row]) -> Result<(), Box<dyn std::error::Error>> {
    let mut writer = csv::Writer::from_path(out.join("accuracy_cost.csv"))?;
    for r in rows {
        writer.serialize(r)?;
    }
    writer.flush()?;
    Ok(())
}

/// Writes `orders.csv`, the Pareto plots and `recommendation.md` from the table.
fn analyse(
    out: &std::path::Path,
    cases: &[&str],
    configs: &[Knob],
    rows: &[Row],
    threads: usize,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut orders = String::from("case,config,observed order (slope of log error vs log l0)\n");
    let mut rec = String::new();
    let units = |case: &str| match case {
        "hydrostatic" => ("bottom-pressure error [%]", vec![5.0, 2.0, 1.0]),
        "dam_break" => (
            "surge-front RMS error vs experiment [%]",
            vec![20.0, 17.0, 16.0],
        ),
        _ => ("peak-force error [%]", vec![40.0, 25.0, 15.0, 10.0, 5.0]),
    };
    for &case in cases {
        let (label, targets) = units(case);
        let (mut series, mut notes): (Vec<Series<'_>>, Vec<Vec<String>>) = (Vec::new(), Vec::new());
        // Configurations that ran at every resolution of the case: only those are
        // recommended (a lucky coarse run of a configuration that fails when refined is
        // no recommendation).
        let mut robust: Vec<&str> = Vec::new();
        for config in configs {
            let mine: Vec<&Row> = rows
                .iter()
                .filter(|r| r.case == case && r.config == config.name())
                .collect();
            if mine.iter().all(|r| r.status == "ok") && !mine.is_empty() {
                robust.push(config.name());
            }
            if mine.is_empty() {
                continue;
            }
            if let Some(o) = order(&mine) {
                let _ = writeln!(orders, "{case},{},{o:.2}", config.name());
            }
            let finite: Vec<&&Row> = mine.iter().filter(|r| r.error.is_finite()).collect();
            series.push(Series {
                label: config.name(),
                points: finite.iter().map(|r| (r.wall, r.error.max(1e-3))).collect(),
                line: true,
            });
            notes.push(
                finite
                    .iter()
                    .map(|r| format!(" {}", (r.l0 * 1e5).round() / 1e5))
                    .collect(),
            );
        }
        plot::pareto(
            &out.join(format!("pareto_{case}.png")),
            &format!("{case}: error against cost ({threads} threads), points labelled with l0 [m]"),
            "wall time [s]",
            label,
            &series,
            &notes,
        )?;
        let _ = writeln!(
            rec,
            "| {case} | target ({label}) | cheapest run (configurations that ran at every resolution) | wall time |"
        );
        let _ = writeln!(rec, "|---|---|---|---|");
        for target in targets {
            let best = rows
                .iter()
                .filter(|r| r.case == case && robust.contains(&r.config.as_str()))
                .filter(|r| r.error.is_finite() && r.error <= target)
                .min_by(|a, b| a.wall.total_cmp(&b.wall));
            let _ = match best {
                Some(r) => writeln!(
                    rec,
                    "| {case} | ≤ {target} | {} at l0 = {:.4} m ({:.2}) | {:.1} s |",
                    r.config, r.l0, r.error, r.wall
                ),
                None => writeln!(rec, "| {case} | ≤ {target} | none reached it | |"),
            };
        }
        rec.push('\n');
    }
    std::fs::write(out.join("orders.csv"), orders)?;
    let mut knobs = String::from("| configuration | what it changes |\n|---|---|\n");
    for k in configs {
        let _ = writeln!(knobs, "| {} | {} |", k.name(), k.what());
    }
    rec.insert_str(0, &format!("{knobs}\n"));
    std::fs::write(out.join("recommendation.md"), &rec)?;
    std::fs::write(out.join("tables.md"), result_tables(cases, configs, rows))?;
    print!("{rec}");
    println!("wrote {}", out.display());
    Ok(())
}
