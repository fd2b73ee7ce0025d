//! Still water in a deep tank at a fine spacing: how long each pressure treatment holds
//! it still. A 2D tank `--width` wide (0.6 m), water `--depth` deep at spacing `--l0`,
//! no initial motion, the step capped at `--dt-max` and held to the wave limit
//! Δt ≤ C_g l₀ / √(gH) (`--wave-courant`, 0 leaves it out); each configuration runs to
//! `--end` or until a step fails, and prints the largest speed over the run and how it
//! ended.
//!
//! `cargo run --release --example deep_still_water [-- --l0 0.0025 --width 0.6 --depth
//! 0.15 --dt-max 1e-3 --wave-courant 0.3 --end 1.0 --only defaults]`

#[path = "common/failure.rs"]
mod failure;
#[path = "common/options.rs"]
mod options;

use glam::DVec2;
use mps::operators::gradient::GradientForm;
use mps::scene::geometry::{BoxShape, Tank};
use mps::{
    Collision, CollisionStage, CourantLimits, Parameters, PressureSource, Simulation, TimeStep,
};

/// The tank and the run.
#[derive(clap::Parser)]
#[command(name = "deep_still_water")]
struct Options {
    /// Particle spacing l0 (m).
    #[arg(long, default_value_t = 0.0025)]
    l0: f64,
    /// Tank width (m).
    #[arg(long, default_value_t = 0.6)]
    width: f64,
    /// Water depth (m).
    #[arg(long, default_value_t = 0.15)]
    depth: f64,
    /// Largest time step (s).
    #[arg(long, default_value_t = 1e-3)]
    dt_max: f64,
    /// Wave Courant number C_g of the step (0 leaves the wave limit out).
    #[arg(long, default_value_t = 0.3)]
    wave_courant: f64,
    /// Simulated time of each run (s).
    #[arg(long, default_value_t = 1.0, value_parser = options::positive)]
    end: f64,
    /// Run only the configurations whose name contains this text.
    #[arg(long)]
    only: Option<String>,
}

fn main() -> Result<(), failure::Failure> {
    let o = <Options as clap::Parser>::parse();
    let width = o.width;
    println!(
        "deep_still_water: tank {width} m wide, water {} m deep ({} layers) at l0 = {} m, dt <= {} s, wave Courant number {}, to {} s",
        o.depth,
        (o.depth / o.l0).round(),
        o.l0,
        o.dt_max,
        o.wave_courant,
        o.end
    );
    let base = Parameters::<DVec2> {
        l0: o.l0,
        time_step: TimeStep::Courant(CourantLimits {
            courant: 0.2,
            wave_courant: o.wave_courant,
            max: o.dt_max,
        }),
        // Standard MPS, the row each remedy changes.
        collision: None,
        ..Parameters::default()
    };
    let configs: Vec<(&str, Parameters<DVec2>)> = vec![
        ("no collision correction", base),
        (
            "collision correction (corrected stage)",
            Parameters {
                collision: Some(Collision::at(CollisionStage::Corrected)),
                ..base
            },
        ),
        (
            "collision correction (predicted stage)",
            Parameters {
                collision: Some(Collision::at(CollisionStage::Predicted)),
                ..base
            },
        ),
        (
            "piezometric gradient",
            Parameters {
                gradient: GradientForm::MinimumPiezometric,
                ..base
            },
        ),
        (
            "source relaxation 0.05",
            Parameters {
                source: PressureSource::NumberDensity { relaxation: 0.05 },
                ..base
            },
        ),
        (
            "source relaxation 1",
            Parameters {
                source: PressureSource::NumberDensity { relaxation: 1.0 },
                ..base
            },
        ),
        (
            "compressibility, c = 30 m/s",
            Parameters {
                compressibility: 1.0 / (1000.0 * 30.0f64.powi(2)),
                ..base
            },
        ),
    ];
    for (name, params) in configs {
        if o.only
            .as_ref()
            .is_some_and(|only| !name.contains(only.as_str()))
        {
            continue;
        }
        let mut sim = Simulation::<DVec2>::builder()
            .parameters(params)
            .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(width, o.depth)))
            .boundary(Tank::new(
                DVec2::ZERO,
                DVec2::new(width, 2.0 * o.depth),
                4.0 * o.l0,
            ))
            .build()?;
        let (mut vmax, mut end) = (0.0f64, None);
        let mut at_half = 0.0f64;
        while sim.time() < o.end {
            match sim.step() {
                Ok(info) => {
                    vmax = vmax.max(info.max_speed);
                    if sim.time() <= 0.5 * o.end {
                        at_half = vmax;
                    }
                }
                Err(e) => {
                    end = Some(e.to_string());
                    break;
                }
            }
        }
        let nf = sim.fluid_count();
        let rms = (sim.velocities()[..nf]
            .iter()
            .map(|u| u.length_squared())
            .sum::<f64>()
            / nf as f64)
            .sqrt();
        println!(
            "{name:<40} steps {:>6}  t {:.3} s  largest speed by t/2 {:.3} m/s, over the run {:.3} m/s, RMS at the end {:.3} m/s  {}",
            sim.steps(),
            sim.time(),
            at_half,
            vmax,
            rms,
            end.map_or("held".to_string(), |e| format!("failed: {e}"))
        );
    }
    Ok(())
}
