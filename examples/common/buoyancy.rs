//! The floating-box record shared by the buoyancy test and the floating_box example
//! (through `#[path]`, not library API).

use mps::space::Vector;
use mps::{Simulation, StepError};

/// What a floating-box run recorded.
pub struct Record {
    /// Water level (far from the box) less the box's bottom, every step after settling (m).
    pub drafts: Vec<f64>,
    /// The pressure field's level far from the box less the box's bottom, every step after
    /// settling (m): the level is the mean piezometric head z + P/(ρ g) of the fluid
    /// in the same strip more than 3 l₀ below the water level, where hydrostatic pressure
    /// would put it at the water level itself.
    pub head_drafts: Vec<f64>,
    /// The water's surface far from the box less the box's bottom, every step after
    /// settling (m): the surface is the mean, over the strip's lattice columns, of the
    /// highest particle in the column plus l₀/2 (the top of the cell it represents), as a
    /// wave gauge would read the water's edge.
    pub surface_drafts: Vec<f64>,
    /// The packing of the water in the strip, every step after settling: its particles
    /// between 3 l₀ above the floor and 5 l₀ below the volume gauge's level, times l₀ᵈ,
    /// over that slab's volume (1 for the lattice as filled; below 1 where the settled
    /// particles take more room than l₀ᵈ each, which lowers the volume gauge's level);
    /// empty where the water is too shallow for the slab.
    pub packing: Vec<f64>,
    /// The probe `bottom`'s reading every step after settling, when the scene has one (a
    /// wall pressure sensor carried by the box on its bottom face, Pa); empty otherwise.
    /// The buoyancy test reads it; the example's scenes have no such probe.
    #[allow(dead_code)]
    pub bottom_pressures: Vec<f64>,
    /// RMS of the heave about its mean over 0.5–1.5 s (m).
    pub early_rms: f64,
    /// RMS of the heave about its mean over the last second (m).
    pub late_rms: f64,
    /// The lowest the box's bottom went (m).
    pub lowest: f64,
    /// The largest angle the box turned through from its pose as built (degrees), its
    /// turn about the vertical included.
    pub max_tilt: f64,
    /// The largest heel (degrees): the angle of the box's vertical axis from the
    /// vertical, which a turn about the vertical (free in 3D) leaves unchanged.
    pub max_heel: f64,
}

/// The mean of `v`.
pub fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// The floating body `name` as its particles represent it when built: the bottom and the
/// height of the lattice cells (l₀ᵈ each) it owns. A face that lies between lattice planes
/// stays where the shape put it; any other moves out to the next half-way plane (l₀/2
/// beyond the outer particle), and the body's mass, which `Floating::Density` takes from
/// the same cells, follows it.
pub fn represented<V: Vector>(sim: &Simulation<V>, name: &str) -> (f64, f64) {
    let up = V::DIM - 1;
    let l0 = sim.parameters().l0;
    let (lo, hi) = sim
        .body_particles(name)
        .expect("the body")
        .iter()
        .map(|&i| sim.positions()[i as usize].get(up))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), z| {
            (lo.min(z), hi.max(z))
        });
    (lo - 0.5 * l0, hi - lo + l0)
}

/// Runs `sim` (whose floating body `box` has its bottom at `bottom` as built, in a tank
/// `width` wide) to `t_end`; records the draft, the water level far from the box (the
/// fluid volume within `margin` of the walls over that strip's area, a volume gauge) less
/// the box's bottom, at every step after `t_settle`, and the heave's RMS. The strip is
/// cut to whole lattice columns (`margin` rounded down to a multiple of l₀: the fluid's
/// lattice starts l₀/2 from the walls), so that its particles fill its area exactly.
pub fn record<V: Vector>(
    mut sim: Simulation<V>,
    bottom: f64,
    width: f64,
    margin: f64,
    t_settle: f64,
    t_end: f64,
) -> Result<Record, StepError> {
    let up = V::DIM - 1;
    let l0 = sim.parameters().l0;
    let rho_g = sim.parameters().density * sim.parameters().gravity.length();
    let margin = (margin / l0 + 1e-9).floor() * l0;
    let (mut drafts, mut head_drafts, mut heave) = (Vec::new(), Vec::new(), Vec::new());
    let mut surface_drafts = Vec::new();
    let mut packing = Vec::new();
    let mut bottom_pressures = Vec::new();
    let floor = sim
        .positions()
        .iter()
        .take(sim.fluid_count())
        .map(|p| p.get(up))
        .fold(f64::INFINITY, f64::min)
        - 0.5 * l0;
    let columns = (width / l0).round() as usize;
    let mut top = vec![f64::NEG_INFINITY; columns.pow(V::DIM as u32 - 1)];
    let (mut lowest, mut max_tilt, mut max_heel) = (f64::INFINITY, 0.0f64, 0.0f64);
    while sim.time() < t_end {
        sim.step()?;
        let body = sim.body("box").unwrap();
        let m = body.rotation;
        let cos = (0.5 * (m[0][0] + m[1][1] + m[2][2] - 1.0)).clamp(-1.0, 1.0);
        max_tilt = max_tilt.max(cos.acos().to_degrees());
        max_heel = max_heel.max(m[up][up].clamp(-1.0, 1.0).acos().to_degrees());
        let dy = body.displacement.get(up);
        let box_bottom = bottom + dy;
        lowest = lowest.min(box_bottom);
        heave.push((sim.time(), dy));
        if sim.time() > t_settle {
            if let Some(p) = sim.probe("bottom") {
                bottom_pressures.push(p[0]);
            }
            let fluid = &sim.positions()[..sim.fluid_count()];
            let near_wall = |p: &V| p.get(0) < margin || p.get(0) > width - margin;
            let count = fluid.iter().filter(|p| near_wall(p)).count() as f64;
            // The strip's area: 2 margin (× the width in 3D).
            let area = 2.0 * margin * if V::DIM == 3 { width } else { 1.0 };
            let level = count * l0.powi(V::DIM as i32) / area;
            drafts.push(level - box_bottom);
            let (low, high) = (floor + 3.0 * l0, level - 5.0 * l0);
            if high > low {
                let inside = fluid
                    .iter()
                    .filter(|p| near_wall(p) && p.get(up) >= low && p.get(up) < high)
                    .count() as f64;
                packing.push(inside * l0.powi(V::DIM as i32) / (area * (high - low)));
            }
            let (mut head, mut n) = (0.0, 0usize);
            for (p, pressure) in fluid.iter().zip(sim.pressures()) {
                if near_wall(p) && p.get(up) < level - 3.0 * l0 {
                    head += p.get(up) + pressure / rho_g;
                    n += 1;
                }
            }
            head_drafts.push(head / n.max(1) as f64 - box_bottom);
            top.fill(f64::NEG_INFINITY);
            for p in fluid.iter().filter(|p| near_wall(p)) {
                let cell = |k: usize| ((p.get(k) / l0).max(0.0) as usize).min(columns - 1);
                let c = if V::DIM == 3 {
                    cell(0) + columns * cell(1)
                } else {
                    cell(0)
                };
                top[c] = top[c].max(p.get(up));
            }
            let (sum, count) = top
                .iter()
                .filter(|t| t.is_finite())
                .fold((0.0, 0usize), |(s, n), t| (s + t, n + 1));
            surface_drafts.push(sum / count.max(1) as f64 + 0.5 * l0 - box_bottom);
        }
    }
    let rms = |from: f64, to: f64| {
        let v: Vec<f64> = heave
            .iter()
            .filter(|h| h.0 >= from && h.0 < to)
            .map(|h| h.1)
            .collect();
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
    };
    Ok(Record {
        drafts,
        head_drafts,
        surface_drafts,
        packing,
        bottom_pressures,
        early_rms: rms(0.5, 1.5),
        late_rms: rms(t_end - 1.0, t_end),
        lowest,
        max_tilt,
        max_heel,
    })
}
