//! The floating-box record shared by the buoyancy test and the floating_box example
//! (through `#[path]`, not library API).

use mps::Simulation;
use mps::space::Vector;

/// What a floating-box run recorded.
pub struct Record {
    /// Water level (far from the box) less the box's bottom, every step after settling (m).
    pub drafts: Vec<f64>,
    /// The pressure field's level far from the box less the box's bottom, every step after
    /// settling (m): the level is the mean piezometric head z + P/(ρ g) of the fluid
    /// in the same strip more than 3 l₀ below the water level, where hydrostatic pressure
    /// would put it at the water level itself.
    pub head_drafts: Vec<f64>,
    /// RMS of the heave about its mean over 0.5–1.5 s (m).
    pub early_rms: f64,
    /// RMS of the heave about its mean over the last second (m).
    pub late_rms: f64,
    /// The lowest the box's bottom went (m).
    pub lowest: f64,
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
) -> Record {
    let up = V::DIM - 1;
    let l0 = sim.parameters().l0;
    let rho_g = sim.parameters().density * sim.parameters().gravity.length();
    let margin = (margin / l0 + 1e-9).floor() * l0;
    let (mut drafts, mut head_drafts, mut heave) = (Vec::new(), Vec::new(), Vec::new());
    let mut lowest = f64::INFINITY;
    while sim.time() < t_end {
        sim.step().unwrap();
        let dy = sim.body("box").unwrap().displacement.get(up);
        let box_bottom = bottom + dy;
        lowest = lowest.min(box_bottom);
        heave.push((sim.time(), dy));
        if sim.time() > t_settle {
            let fluid = &sim.positions()[..sim.fluid_count()];
            let near_wall = |p: &V| p.get(0) < margin || p.get(0) > width - margin;
            let count = fluid.iter().filter(|p| near_wall(p)).count() as f64;
            // The strip's area: 2 margin (× the width in 3D).
            let area = 2.0 * margin * if V::DIM == 3 { width } else { 1.0 };
            let level = count * l0.powi(V::DIM as i32) / area;
            drafts.push(level - box_bottom);
            let (mut head, mut n) = (0.0, 0usize);
            for (p, pressure) in fluid.iter().zip(sim.pressures()) {
                if near_wall(p) && p.get(up) < level - 3.0 * l0 {
                    head += p.get(up) + pressure / rho_g;
                    n += 1;
                }
            }
            head_drafts.push(head / n.max(1) as f64 - box_bottom);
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
    Record {
        drafts,
        head_drafts,
        early_rms: rms(0.5, 1.5),
        late_rms: rms(t_end - 1.0, t_end),
        lowest,
    }
}
