//! Validation rung 3 (SPEC §8): the 2D dam break of Koshizuka & Oka (1996). A water column
//! L = 0.146 m wide and 2L high collapses in a tank 4L long; the surge front Z = x/L is
//! compared with the experiment at T = t √(2g/L).

use glam::DVec2;
use mps::geometry::{BoxShape, Tank};
use mps::{Parameters, Probe, Simulation};

const L: f64 = 0.146;

fn table(text: &str) -> Vec<(f64, f64)> {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let mut it = l
                .split_whitespace()
                .map(|v| v.parse::<f64>().expect("number"));
            (it.next().expect("T"), it.next().expect("Z"))
        })
        .collect()
}

/// Linear interpolation in a table sorted by T.
fn interpolate(table: &[(f64, f64)], t: f64) -> f64 {
    let k = table.partition_point(|h| h.0 < t).clamp(1, table.len() - 1);
    let ((t0, z0), (t1, z1)) = (table[k - 1], table[k]);
    z0 + (z1 - z0) * (t - t0) / (t1 - t0)
}

/// Relative RMS error of `model` against the experiment's points with T in [0.4, 2.75].
fn rms_error(model: &[(f64, f64)], experiment: &[(f64, f64)]) -> f64 {
    let points: Vec<_> = experiment
        .iter()
        .filter(|(t, _)| (0.4..=2.75).contains(t))
        .collect();
    let sum: f64 = points
        .iter()
        .map(|(t, z)| ((interpolate(model, *t) - z) / z).powi(2))
        .sum();
    (sum / points.len() as f64).sqrt()
}

/// The inviscid MPS front runs ahead of the measured one (the experiment has a finite gate
/// opening time and floor friction); Koshizuka & Oka's own MPS computation is 15–17% ahead
/// in relative RMS over T ∈ [0.4, 2.75]. The test therefore asserts (a) agreement with
/// their MPS computation within 5% RMS — the method is reproduced — and (b) an error
/// against the experiment no worse than theirs plus 2 points.
#[test]
fn surge_front_matches_koshizuka_oka() {
    let l0 = L / 40.0;
    let mut sim = Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(L, 2.0 * L)))
        .boundary(Tank::new(
            DVec2::ZERO,
            DVec2::new(4.0 * L, 3.0 * L),
            3.0 * l0,
        ))
        .probe(Probe::surge_front("front", 0, 3.0 * L))
        .build()
        .expect("valid scene");
    let t_scale = (2.0 * 9.81 / L).sqrt();
    let mut history = vec![(0.0, 1.0)];
    while sim.time() * t_scale < 2.8 {
        sim.step().expect("step");
        history.push((sim.time() * t_scale, sim.probe_values()[0] / L));
    }
    let experiment = table(include_str!("data/koshizuka_oka_1996_exp_front.txt"));
    let their_mps = table(include_str!("data/koshizuka_oka_1996_mps_front.txt"));
    let ours_vs_mps = rms_error(&history, &their_mps);
    let ours_vs_exp = rms_error(&history, &experiment);
    let theirs_vs_exp = rms_error(&their_mps, &experiment);
    eprintln!(
        "relative RMS front error: vs K&O MPS {ours_vs_mps:.4}, vs experiment {ours_vs_exp:.4} \
         (K&O MPS vs experiment {theirs_vs_exp:.4})"
    );
    assert!(
        ours_vs_mps < 0.05,
        "front differs from K&O's MPS by {ours_vs_mps} RMS"
    );
    assert!(
        ours_vs_exp < theirs_vs_exp + 0.02,
        "front error vs experiment {ours_vs_exp} exceeds K&O MPS's {theirs_vs_exp} + 0.02"
    );
}
