//! The column case's convergence page: reads the `summary.txt` that `tsunami_column`
//! wrote for each resolution, tabulates each error against l₀ with its observed order,
//! and plots them on one page.
//!
//! `cargo run --release --example convergence -- --out DIR RUN_DIR...` (each RUN_DIR
//! holds one run's summary.txt; the committed page: `docs/results/convergence/`).
//!
//! Errors, as the summary states them against the experiment: the smoothed peak force
//! (%), the raw peak (the series' largest force against the record's, %), the RMS force
//! error over [onset, onset + 1.6 s] (N), the RMS velocity error over the record (m/s;
//! the averaging-sphere probe and the point probe where the run has it), the force
//! onset (s), and the negative peak's depth (N) and time on the experiment's clock (s).
//! The observed order p is the least-squares slope of log |error| against log l₀ over
//! the runs that state the error, at least three (error ∝ l₀ᵖ; p > 0 means the error
//! falls with l₀, p ≤ 0 that it does not converge over the range).

#[path = "common/failure.rs"]
mod failure;
#[path = "common/plot.rs"]
mod plot;
#[path = "common/series.rs"]
mod series;

use plot::Series;
use series::{observed_order, read_table};
use std::fmt::Write as _;
use std::path::PathBuf;

/// The convergence page of the column case.
#[derive(clap::Parser)]
struct Options {
    /// Output folder (convergence.csv, convergence.md, convergence.png).
    #[arg(long, default_value = "out/convergence")]
    out: PathBuf,
    /// The runs' output folders.
    runs: Vec<PathBuf>,
}

/// One run's errors (NaN where the summary does not state one).
struct Run {
    l0: f64,
    name: String,
    peak: f64,
    raw_peak: f64,
    rms_force: f64,
    rms_velocity: f64,
    rms_point: f64,
    onset: f64,
    negative: f64,
    negative_force: f64,
}

/// The number after `key` in `text` (up to the next space or unit), or NaN.
fn after(text: &str, key: &str) -> f64 {
    text.find(key)
        .and_then(|i| {
            text[i + key.len()..]
                .trim_start()
                .split(|c: char| !(c.is_ascii_digit() || "+-.e".contains(c)))
                .next()
                .and_then(|v| v.parse().ok())
        })
        .unwrap_or(f64::NAN)
}

fn parse(dir: &std::path::Path) -> Result<Run, Box<dyn std::error::Error>> {
    let text = std::fs::read_to_string(dir.join("summary.txt"))?;
    let line = |start: &str| text.lines().find(|l| l.starts_with(start)).unwrap_or("");
    // "negative peak: F N at t s (aligned t' s); experiment Fe N at te s"
    let l = line("negative peak:");
    let (sim, exp) = l.split_once("; experiment").unwrap_or(("", ""));
    let negative = after(sim, "(aligned") - after(exp, "N at");
    let negative_force = after(sim, "negative peak:") - after(exp, "");
    // The raw (unsmoothed) peak from the run's series against the measured raw peak.
    let raw_peak = match std::fs::read_to_string(dir.join("series.csv")) {
        Ok(series) => {
            let sim = series
                .lines()
                .skip(1)
                .filter_map(|l| l.split(',').nth(1)?.parse::<f64>().ok())
                .fold(f64::NEG_INFINITY, f64::max);
            let (_, fe) = read_table(include_str!("../tests/data/yeh_petroff_force.txt"));
            let exp = fe.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            100.0 * (sim - exp) / exp
        }
        Err(_) => f64::NAN,
    };
    Ok(Run {
        raw_peak,
        l0: after(line("tsunami_column"), "l0 ="),
        name: dir
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into()),
        peak: after(line("peak force:"), "error"),
        rms_force: after(line("RMS force error"), "1.6 s]:"),
        rms_velocity: after(line("velocity at the probe"), "aligned RMS velocity error"),
        rms_point: after(line("point velocity"), "aligned RMS velocity error"),
        onset: after(line("force onset"), "difference"),
        negative,
        negative_force,
    })
}

fn main() -> Result<(), failure::Failure> {
    let o = <Options as clap::Parser>::parse();
    std::fs::create_dir_all(&o.out)?;
    let mut runs = o
        .runs
        .iter()
        .map(|d| parse(d))
        .collect::<Result<Vec<_>, _>>()?;
    runs.sort_by(|a, b| b.l0.total_cmp(&a.l0));
    type Field = fn(&Run) -> f64;
    let fields: [(&str, Field); 8] = [
        ("peak force error (0.02 s average) [%]", |r| r.peak),
        ("raw peak force error [%]", |r| r.raw_peak),
        ("RMS force error [N]", |r| r.rms_force),
        ("RMS velocity error, sphere probe [m/s]", |r| r.rms_velocity),
        ("RMS velocity error, point probe [m/s]", |r| r.rms_point),
        ("onset error [s]", |r| r.onset),
        ("negative peak error [N]", |r| r.negative_force),
        ("negative peak time error [s]", |r| r.negative),
    ];
    let mut csv = String::from("run,l0 [m]");
    for (name, _) in &fields {
        let _ = write!(csv, ",{name}");
    }
    csv.push('\n');
    let mut md = String::from("| run | l₀ (m) |");
    for (name, _) in &fields {
        let _ = write!(md, " {name} |");
    }
    md.push_str("\n|---|---|");
    md.push_str(&"---|".repeat(fields.len()));
    md.push('\n');
    for r in &runs {
        let _ = write!(csv, "{},{}", r.name, r.l0);
        let _ = write!(md, "| {} | {} |", r.name, r.l0);
        for (_, f) in &fields {
            let _ = write!(csv, ",{}", f(r));
            let _ = write!(md, " {:.3} |", f(r));
        }
        csv.push('\n');
        md.push('\n');
    }
    let _ = write!(md, "| observed order p (error ∝ l₀ᵖ) | |");
    for (_, f) in &fields {
        let points: Vec<(f64, f64)> = runs.iter().map(|r| (r.l0, f(r))).collect();
        // Two points give a slope but no sign of whether it is an order.
        let p = observed_order(&points, 3).unwrap_or(f64::NAN);
        let _ = write!(md, " {p:.2} |");
    }
    md.push('\n');
    std::fs::write(o.out.join("convergence.csv"), csv)?;
    std::fs::write(o.out.join("convergence.md"), &md)?;
    print!("{md}");
    // Each error relative to its value at the coarsest run, on log–log axes.
    let labels: Vec<String> = fields.iter().map(|(n, _)| n.to_string()).collect();
    let series: Vec<Series<'_>> = fields
        .iter()
        .zip(&labels)
        .map(|((_, f), label)| {
            let first = runs.iter().map(f).find(|e| e.is_finite() && *e != 0.0);
            Series {
                label,
                points: runs
                    .iter()
                    .filter_map(|r| first.map(|e0| (r.l0, (f(r) / e0).abs())))
                    .collect(),
                line: true,
            }
        })
        .collect();
    plot::log_log(
        &o.out.join("convergence.png"),
        "Column case: |error| relative to the coarsest run, against l0",
        "l0 [m]",
        "|error| / |error at the coarsest l0|",
        &series,
    )?;
    println!("wrote {}", o.out.display());
    Ok(())
}
