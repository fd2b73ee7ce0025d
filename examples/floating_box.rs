//! Buoyancy: a box of density 500 kg/m³ floats at its Archimedes draft, in 2D and 3D,
//! and one of 2000 kg/m³ sinks and rests on the floor. Prints the mean draft against
//! Archimedes, the heave's RMS early and late, and the lowest bottom height. Uses only
//! the public API.
//!
//! `cargo run --release --example floating_box -- --help` lists the options.

#[path = "common/buoyancy.rs"]
mod buoyancy;
#[path = "common/failure.rs"]
mod failure;
#[path = "common/options.rs"]
mod options;

use buoyancy::{mean, record, represented};
use mps::cases::{BuoyancyTank, floating_box};
use mps::glam::{DVec2, DVec3};
use mps::space::Vector;
use mps::{Collision, Parameters, Simulation};
use std::time::Instant;

/// Floating and sinking boxes in still water, 2D and 3D.
#[derive(clap::Parser)]
#[command(name = "floating_box")]
struct Options {
    /// 2D spacings l0 (m), comma-separated (`--l0-2d` alone: no 2D runs).
    #[arg(long, value_delimiter = ',', num_args = 0.., default_value = "0.01,0.005")]
    l0_2d: Vec<f64>,
    /// 3D spacings l0 (m), comma-separated (`--l0-3d` alone: no 3D runs).
    #[arg(long, value_delimiter = ',', num_args = 0.., default_value = "0.02,0.0125")]
    l0_3d: Vec<f64>,
    /// Simulated time of each run (s).
    #[arg(long, default_value_t = 3.0, value_parser = options::positive)]
    end: f64,
    /// Switch on the free-surface asymmetry test (`FreeSurfaceCriterion::asymmetry`).
    #[arg(long)]
    asymmetry: bool,
    /// Switch on particle shifting (`Parameters::shifting`, its defaults).
    #[arg(long)]
    shifting: bool,
    /// Densities of the floating box (kg/m³), comma-separated, each a run (in 2D at
    /// l0 = 0.01 m it floats from 500 down to 20; at 10 and below the coupling's
    /// added-mass limit throws it out: docs/validation.md, Buoyancy).
    #[arg(long, value_delimiter = ',', default_value = "500", value_parser = options::positive)]
    densities: Vec<f64>,
    /// Leave out the sinking (2000 kg/m³) box.
    #[arg(long)]
    no_sinking: bool,
    /// The side of the sinking (2000 kg/m³) box, a square (cube in 3D) (m).
    #[arg(long, default_value_t = 0.1)]
    heavy_side: f64,
    /// Use the minimum-pressure gradient of the piezometric pressure
    /// (`GradientForm::MinimumPiezometric`).
    #[arg(long)]
    piezometric_gradient: bool,
    /// Run the floating (500 kg/m³) box with the collision correction too (δ = 0.5 l0,
    /// e = 0.2), as the sinking one always runs.
    #[arg(long)]
    collision: bool,
    /// Instead of the runs' summaries, print each floating box's first STEPS steps: the
    /// heave, its velocity and acceleration (the change of the velocity over the step),
    /// and the pressure force on the box against its weight (stops early at an error).
    #[arg(long, value_name = "STEPS")]
    trace: Option<u64>,
}

/// One run; the level gauge reads the water within `margin` of the walls.
fn run<V: Vector>(tank: BuoyancyTank, margin: f64, o: &Options) -> Result<(), failure::Failure> {
    let mut builder = floating_box::<V>(tank);
    let mut p = *builder.parameters_ref();
    if o.asymmetry {
        p.free_surface.asymmetry = Some(mps::operators::free_surface::Asymmetry::default());
    }
    if o.shifting {
        p.shifting = Some(mps::Shifting::default());
    }
    if o.piezometric_gradient {
        p.gradient = mps::operators::gradient::GradientForm::MinimumPiezometric;
    }
    builder = builder.parameters(p);
    if tank.density > 1000.0 || o.collision {
        // A sinking box leaves a cavity in its wake whose particles are flagged free
        // surface (P = 0) and fall freely into each other: at l0 = 0.005 m two of them met
        // at 0.14 l0 and the next step ran away. The collision correction stops them.
        let p = Parameters {
            collision: Some(Collision::at(mps::CollisionStage::Corrected)),
            ..*builder.parameters_ref()
        };
        builder = builder.parameters(p);
    }
    let sim: Simulation<V> = builder.build()?;
    if let Some(steps) = o.trace {
        trace(sim, steps);
        return Ok(());
    }
    // The body as filled: at some spacings a face does not lie half-way between lattice
    // planes and moves out (a 0.1 m box at l0 = 0.0125 m is 9 cells tall, not 8), and
    // its mass with it; Archimedes' draft is that of the body as filled, measured from
    // its bottom as filled.
    let (bottom, height) = represented(&sim, "box");
    let archimedes = BuoyancyTank { height, ..tank }.draft();
    let clock = Instant::now();
    let r = match record(sim, bottom, tank.width, margin, 1.0, o.end) {
        Ok(r) => r,
        Err(e) => {
            println!(
                "{}D l0 {:7.4} rho_b {:6.0} | failed: {e} | wall {:.0} s",
                V::DIM,
                tank.l0,
                tank.density,
                clock.elapsed().as_secs_f64()
            );
            return Ok(());
        }
    };
    let (draft, head_draft, surface_draft) = (
        mean(&r.drafts),
        mean(&r.head_drafts),
        mean(&r.surface_drafts),
    );
    println!(
        "{}D l0 {:7.4} rho_b {:6.0} | box as filled {:.4} m tall, bottom {:+.4} m from the shape's | mean draft {:.4} m, Archimedes {:.4} m, {:+6.1}% | below the pressure's level {:.4} m, {:+6.1}% | below the particles' surface {:.4} m, {:+6.1}% | heave rms {:.4} -> {:.4} m | largest tilt {:.2} deg (heel {:.2} deg) | lowest bottom {:+.4} m | water's packing {} | wall {:.0} s",
        V::DIM,
        tank.l0,
        tank.density,
        height,
        bottom - tank.bottom(),
        draft,
        archimedes,
        100.0 * (draft - archimedes) / archimedes,
        head_draft,
        100.0 * (head_draft - archimedes) / archimedes,
        surface_draft,
        100.0 * (surface_draft - archimedes) / archimedes,
        r.early_rms,
        r.late_rms,
        r.max_tilt,
        r.max_heel,
        r.lowest,
        if r.packing.is_empty() {
            "none (too shallow for the slab)".to_string()
        } else {
            format!("{:.4}", mean(&r.packing))
        },
        clock.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Prints the box's heave, vertical velocity and acceleration and the vertical pressure
/// force on it at each of the first `steps` steps of `sim`, or until a step fails.
fn trace<V: Vector>(mut sim: Simulation<V>, steps: u64) {
    let up = V::DIM - 1;
    let weight = sim.body_mass("box").expect("the box") * sim.parameters().gravity.length();
    println!(
        "step, t (s), dt (s), heave (m), heave velocity (m/s), acceleration (m/s2), pressure force (N{}), weight {weight:.4} N{}",
        if V::DIM == 2 { "/m" } else { "" },
        if V::DIM == 2 { "/m" } else { "" }
    );
    let mut last = 0.0;
    while sim.steps() < steps {
        let info = match sim.step() {
            Ok(info) => info,
            Err(e) => {
                println!("failed: {e}");
                return;
            }
        };
        let body = sim.body("box").expect("the box");
        let (heave, speed) = (body.displacement.get(up), body.velocity.get(up));
        let force = sim.obstacle("box").expect("the box").force().get(up);
        println!(
            "{}, {:.4}, {:.2e}, {:+.5}, {:+.4}, {:+.2}, {:+.3}",
            info.step,
            info.time,
            info.dt,
            heave,
            speed,
            (speed - last) / info.dt,
            force
        );
        last = speed;
    }
}

/// The densities' values, each formatted by `f`, comma-separated.
fn list(densities: &[f64], f: impl Fn(f64) -> String) -> String {
    densities
        .iter()
        .map(|&d| f(d))
        .collect::<Vec<_>>()
        .join(", ")
}

/// "on" or "off", for the heading.
fn on_off(on: bool) -> &'static str {
    if on { "on" } else { "off" }
}

/// The floating box, 0.2 m wide (and long in 3D), 0.1 m tall, 500 kg/m³, in a tank
/// `width` wide with water `depth` deep.
fn light_box(l0: f64, width: f64, depth: f64) -> BuoyancyTank {
    BuoyancyTank {
        l0,
        width,
        depth,
        side: 0.2,
        height: 0.1,
        density: 500.0,
    }
}

fn main() -> Result<(), failure::Failure> {
    let o = <Options as clap::Parser>::parse();
    println!(
        "floating_box: the {} kg/m3 box 0.2 m wide (and long in 3D), 0.1 m tall, its centre at the still-water level (metacentric height GM = {} m > 0: it floats upright); the 2000 kg/m3 box a square (2D) {} m on a side; draft = level far from the box (volume gauge) less its bottom, also below the pressure field's level and below the particles' surface (highest particle of each column + l0/2), mean over 1 s to the end ({} s); heave rms about its mean over 0.5-1.5 s and over the last second; the 2000 kg/m3 box sinks to the floor (its 'draft' is the water above its bottom) and runs with the collision correction (delta 0.5 l0, e 0.2); water's packing = the strip's particles x l0^d over the volume of its slab from 3 l0 above the floor to 5 l0 below the volume gauge's level (1: the lattice as filled), mean over the same second(s); largest tilt = the largest angle the box turned through, its turn about the vertical included, heel = the largest angle of its vertical axis from the vertical",
        list(&o.densities, |d| format!("{d}")),
        list(&o.densities, |density| format!(
            "{:.4}",
            BuoyancyTank {
                density,
                ..light_box(0.01, 0.6, 0.3)
            }
            .metacentric_height()
        )),
        o.heavy_side,
        o.end
    );
    println!(
        "asymmetry test: {}; shifting: {}; collision correction for the floating box: {}; pressure gradient: {}",
        on_off(o.asymmetry),
        on_off(o.shifting),
        on_off(o.collision),
        if o.piezometric_gradient {
            "piezometric"
        } else {
            "minimum pressure"
        }
    );
    for &l0 in &o.l0_2d {
        let light = light_box(l0, 0.6, 0.3);
        for &density in &o.densities {
            run::<DVec2>(BuoyancyTank { density, ..light }, 0.08, &o)?;
        }
        if o.no_sinking {
            continue;
        }
        let heavy = BuoyancyTank {
            side: o.heavy_side,
            height: o.heavy_side,
            density: 2000.0,
            ..light
        };
        run::<DVec2>(heavy, 0.08, &o)?;
    }
    for &l0 in &o.l0_3d {
        for &density in &o.densities {
            run::<DVec3>(
                BuoyancyTank {
                    density,
                    ..light_box(l0, 0.4, 0.15)
                },
                0.06,
                &o,
            )?;
        }
    }
    Ok(())
}
