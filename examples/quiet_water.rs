//! Still water and a sealed box, with each of the quiet-water remedies (issue: fidelity).
//!
//! Two 2D scenes at l₀ = 0.01 m: a 0.2 × 0.2 m tank of still water, run for `--time`
//! seconds (10 by default), and a closed box 0.2 × 0.2 m full of water, run for 2 s. For
//! each configuration it prints, and writes to `--out` (a CSV file):
//!
//! - the largest fluid speed over the run and the RMS speed over the last second;
//! - the bottom row's mean pressure over the second half against ρ g (H − l₀/2) (the row
//!   sits l₀/2 above the floor; the row is the fluid below z = l₀ at each sample, as
//!   particles wander);
//! - the hydrostatic error of the closed box: the largest |P̄(z) − ρ g (z_top − z)| over
//!   the layers below the top one, P̄ the layer's mean over the last 0.5 s, as a fraction
//!   of ρ g H; z_top is the top layer's height (where the sealed pressure is anchored).
//!
//! `cargo run --release --example quiet_water -- [--time T] [--out FILE] [--only NAME]
//! [--profile]` (`--profile` prints the still tank's RMS speed and mean pressure, and the
//! closed box's mean pressure, layer by layer).

#[path = "common/failure.rs"]
mod failure;
#[path = "common/options.rs"]
mod options;

use glam::DVec2;
use mps::operators::free_surface::Asymmetry;
use mps::operators::gradient::GradientForm;
use mps::scene::geometry::{BoxShape, Difference, Tank};
use mps::{Collision, Parameters, PressureLaplacian, PressureSource, Simulation};
use std::io::Write;

const G: f64 = 9.81;
const RHO: f64 = 1000.0;
const L0: f64 = 0.01;
const H: f64 = 0.2;

/// One configuration of the remedies.
struct Config {
    name: &'static str,
    asymmetry: bool,
    shifting: bool,
    /// Shifting scaled by the speed relative to the neighbours (`ShiftingSpeed::Relative`).
    relative_shifting: bool,
    mixed: bool,
    /// An artificial compressibility α = 1/(ρc²) in place of water's.
    compressible: bool,
    /// The pressure gradient's form.
    gradient: GradientForm,
    /// The higher-order Laplacian of Khayyer & Gotoh (2010) in the pressure equation.
    higher_order_laplacian: bool,
    /// The higher-order source with the error-compensating parts (Khayyer & Gotoh 2011).
    ecs: bool,
}

/// Standard MPS: every remedy off, the minimum-pressure gradient.
const STANDARD: Config = Config {
    name: "standard",
    asymmetry: false,
    shifting: false,
    relative_shifting: false,
    mixed: false,
    compressible: false,
    gradient: GradientForm::MinimumPressure,
    higher_order_laplacian: false,
    ecs: false,
};

fn parameters(c: &Config) -> Parameters<DVec2> {
    let mut p = Parameters {
        l0: L0,
        // Each remedy on standard MPS: the collision correction only where a row asks.
        collision: None,
        ..Parameters::default()
    };
    if c.asymmetry {
        p.free_surface.asymmetry = Some(Asymmetry::default());
    }
    if c.shifting {
        p.shifting = Some(options::shifting(c.relative_shifting));
    }
    if c.mixed {
        p.source = PressureSource::Mixed { relaxation: 0.01 };
    }
    if c.compressible {
        p.compressibility = 1.0 / (RHO * 30.0f64.powi(2));
    }
    if c.higher_order_laplacian {
        p.pressure_laplacian = PressureLaplacian::HigherOrder;
    }
    if c.ecs {
        p.source = PressureSource::ErrorCompensating;
    }
    p.gradient = c.gradient;
    p
}

/// Still tank: (max speed, RMS speed over the last second, bottom pressure mean, its
/// standard deviation in time).
fn still(c: &Config, t_end: f64, profile: bool) -> Result<(f64, f64, f64, f64), mps::StepError> {
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(parameters(c))
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(H, 2.0 * H), 4.0 * L0))
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(H, H)))
        .build()
        .expect("still tank builds");
    let nf = sim.fluid_count();
    let (mut vmax, mut p, mut rms) = (0.0f64, Vec::new(), Vec::new());
    let layers = (H / L0).round() as usize + 1;
    let (mut p_sum, mut p_count) = (vec![0.0; layers], vec![0usize; layers]);
    while sim.time() < t_end {
        let info = sim.step()?;
        vmax = vmax.max(info.max_speed);
        if profile && sim.time() > t_end - 1.0 {
            for (r, &pr) in sim.positions()[..nf].iter().zip(sim.pressures()) {
                let k = ((r.y / L0).floor().max(0.0) as usize).min(layers - 1);
                p_sum[k] += pr;
                p_count[k] += 1;
            }
        }
        if sim.time() > 0.5 * t_end {
            // The particles in the bottom row now (they wander over 10 s).
            let (s, n) = sim.positions()[..nf]
                .iter()
                .zip(sim.pressures())
                .filter(|(r, _)| r.y < L0)
                .fold((0.0, 0usize), |(s, n), (_, &pr)| (s + pr, n + 1));
            p.push(s / n.max(1) as f64);
        }
        if sim.time() > t_end - 1.0 {
            let e: f64 = sim.velocities()[..nf]
                .iter()
                .map(|u| u.length_squared())
                .sum();
            rms.push(e / nf as f64);
        }
    }
    if profile {
        // The RMS speed of each 1 cm layer at the end: where the jitter is; and each
        // layer's mean pressure over the last second against ρ g (H − z).
        let (mut e, mut n) = (vec![0.0; layers], vec![0usize; layers]);
        for (r, u) in sim.positions()[..nf].iter().zip(sim.velocities()) {
            let k = ((r.y / L0).floor().max(0.0) as usize).min(layers - 1);
            e[k] += u.length_squared();
            n[k] += 1;
        }
        for k in (0..layers).filter(|&k| n[k] > 0) {
            println!(
                "  {} still tank, layer z = {:.3} m: {} particles, RMS speed {:.4} m/s, mean pressure {:.1} Pa (rho g (H - z) {:.1} Pa)",
                c.name,
                (k as f64 + 0.5) * L0,
                n[k],
                (e[k] / n[k] as f64).sqrt(),
                p_sum[k] / p_count[k].max(1) as f64,
                RHO * G * (H - (k as f64 + 0.5) * L0)
            );
        }
    }
    let mean = p.iter().sum::<f64>() / p.len() as f64;
    let sd = (p.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / p.len() as f64).sqrt();
    let rms = (rms.iter().sum::<f64>() / rms.len() as f64).sqrt();
    Ok((vmax, rms, mean, sd))
}

/// Closed box: (max speed, largest hydrostatic error below the top layer / ρ g H).
fn sealed(c: &Config, profile: bool) -> Result<(f64, f64), mps::StepError> {
    let inner = BoxShape::new(DVec2::ZERO, DVec2::new(H, H));
    let shell = Difference(
        BoxShape::new(DVec2::splat(-4.0 * L0), DVec2::splat(H + 4.0 * L0)),
        inner,
    );
    let mut p = parameters(c);
    p.collision = Some(Collision::at(mps::CollisionStage::Corrected));
    // A sealed box needs a source that restores the density: the mixed one, unless the
    // configuration brings ECS, whose density term does.
    if !c.mixed && !c.ecs {
        p.source = PressureSource::Mixed { relaxation: 0.01 };
    }
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(p)
        .boundary(shell)
        .fluid(inner)
        .build()
        .expect("closed box builds");
    let nf = sim.fluid_count();
    let layers = (H / L0).round() as usize;
    let (mut sum, mut count) = (vec![0.0; layers], vec![0usize; layers]);
    let mut vmax = 0.0f64;
    let t_end = 2.0;
    while sim.time() < t_end {
        let info = sim.step()?;
        vmax = vmax.max(info.max_speed);
        if sim.time() > t_end - 0.5 {
            for i in 0..nf {
                let k = ((sim.positions()[i].y / L0).floor() as usize).min(layers - 1);
                sum[k] += sim.pressures()[i];
                count[k] += 1;
            }
        }
    }
    let z_top = H - 0.5 * L0;
    if profile {
        for k in 0..layers {
            let z = (k as f64 + 0.5) * L0;
            println!(
                "  {} z = {z:.3}: {:.1} Pa against {:.1} ({} samples, surface now {})",
                c.name,
                sum[k] / count[k].max(1) as f64,
                RHO * G * (z_top - z),
                count[k],
                (0..nf)
                    .filter(
                        |&i| ((sim.positions()[i].y / L0).floor() as usize).min(layers - 1) == k
                            && sim.free_surface()[i]
                    )
                    .count()
            );
        }
    }
    let worst = (0..layers - 1)
        .filter(|&k| count[k] > 0)
        .map(|k| {
            let z = (k as f64 + 0.5) * L0;
            (sum[k] / count[k] as f64 - RHO * G * (z_top - z)).abs() / (RHO * G * H)
        })
        .fold(0.0, f64::max);
    Ok((vmax, worst))
}

fn main() -> Result<(), failure::Failure> {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
    };
    let t_end: f64 = match arg("--time") {
        None => 10.0,
        Some(v) => options::positive(v).map_err(|e| format!("--time: {e}"))?,
    };
    let out = arg("--out").cloned();
    let configs = [
        STANDARD,
        Config {
            name: "asymmetry",
            asymmetry: true,
            ..STANDARD
        },
        Config {
            name: "shifting",
            shifting: true,
            ..STANDARD
        },
        Config {
            name: "asymmetry+shifting",
            asymmetry: true,
            shifting: true,
            ..STANDARD
        },
        Config {
            name: "shifting (relative speed)",
            shifting: true,
            relative_shifting: true,
            ..STANDARD
        },
        Config {
            name: "asymmetry+shifting (relative speed)",
            asymmetry: true,
            shifting: true,
            relative_shifting: true,
            ..STANDARD
        },
        Config {
            name: "mixed source",
            mixed: true,
            ..STANDARD
        },
        Config {
            name: "compressible c=30",
            compressible: true,
            ..STANDARD
        },
        // Shifting in place of the minimum-pressure gradient's anti-clustering: the
        // consistent plain gradient, and the momentum-conserving CMPS.
        Config {
            name: "shifting, plain gradient",
            shifting: true,
            gradient: GradientForm::Plain,
            ..STANDARD
        },
        Config {
            name: "shifting, CMPS gradient",
            shifting: true,
            gradient: GradientForm::Corrected,
            ..STANDARD
        },
        // Khayyer & Gotoh's pressure remedies: the higher-order Laplacian, the
        // error-compensating source, both, and both with the asymmetry test and shifting.
        Config {
            name: "HL",
            higher_order_laplacian: true,
            ..STANDARD
        },
        Config {
            name: "ECS",
            ecs: true,
            ..STANDARD
        },
        Config {
            name: "HL+ECS",
            higher_order_laplacian: true,
            ecs: true,
            ..STANDARD
        },
        Config {
            name: "HL+asym+shift",
            higher_order_laplacian: true,
            asymmetry: true,
            shifting: true,
            ..STANDARD
        },
        Config {
            name: "ECS+asym+shift",
            ecs: true,
            asymmetry: true,
            shifting: true,
            ..STANDARD
        },
        Config {
            name: "HL+ECS+asym+shift",
            higher_order_laplacian: true,
            ecs: true,
            asymmetry: true,
            shifting: true,
            ..STANDARD
        },
        // The minimum-pressure gradient of the piezometric pressure: no hydrostatic
        // background in the pair repulsion.
        Config {
            name: "piezometric gradient",
            gradient: GradientForm::MinimumPiezometric,
            ..STANDARD
        },
        Config {
            name: "piezometric, asym+shift",
            gradient: GradientForm::MinimumPiezometric,
            asymmetry: true,
            shifting: true,
            ..STANDARD
        },
        Config {
            name: "all three",
            asymmetry: true,
            shifting: true,
            mixed: true,
            ..STANDARD
        },
    ];
    let hydro = RHO * G * (H - 0.5 * L0);
    let mut rows = vec![
        "config,still_max_speed [m/s],still_rms_last_s [m/s],bottom_p_mean [Pa],bottom_p_sd [Pa],bottom_p_error [%],wall_s,box_max_speed [m/s],box_hydrostatic_error [% rho g H]".to_string(),
    ];
    let only = arg("--only").cloned();
    let profile = args.iter().any(|a| a == "--profile");
    for c in configs
        .iter()
        .filter(|c| only.as_deref().is_none_or(|o| o == c.name))
    {
        let clock = std::time::Instant::now();
        let (vmax, rms, mean, sd) = match still(c, t_end, profile) {
            Ok(r) => r,
            Err(e) => {
                println!("{:<20} still tank failed: {e}", c.name);
                (f64::NAN, f64::NAN, f64::NAN, f64::NAN)
            }
        };
        let wall = clock.elapsed().as_secs_f64();
        let (bmax, worst) = sealed(c, profile).unwrap_or_else(|e| {
            println!("{:<20} closed box failed: {e}", c.name);
            (f64::NAN, f64::NAN)
        });
        let err = 100.0 * (mean / hydro - 1.0);
        println!(
            "{:<20} still: max {vmax:.3} m/s, RMS {rms:.4} m/s, bottom {mean:.0} ± {sd:.0} Pa ({err:+.2}%), {wall:.1} s | box: max {bmax:.3} m/s, hydrostatic error {:.2}% ρgH",
            c.name,
            100.0 * worst
        );
        rows.push(format!(
            "{},{vmax:.4},{rms:.5},{mean:.1},{sd:.1},{err:.3},{wall:.2},{bmax:.4},{:.3}",
            c.name,
            100.0 * worst
        ));
    }
    if let Some(path) = out {
        let mut f = std::fs::File::create(&path).map_err(|e| format!("--out {path}: {e}"))?;
        for r in rows {
            writeln!(f, "{r}")?;
        }
    }
    Ok(())
}
