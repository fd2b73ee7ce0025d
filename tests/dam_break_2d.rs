//! Validation rung 3 (docs/validation.md): the 2D dam break of Koshizuka & Oka (1996). A water column
//! L = 0.146 m wide and 2L high collapses in a tank 4L long; the surge front Z = x/L is
//! compared with the experiment at T = t √(2g/L).

#[path = "../examples/common/series.rs"]
mod series;
use mps::cases::{KO_COLUMN as L, dam_break_2d};
use series::{read_table, rms_difference};

/// Relative RMS error of the model series against the experiment's points with T in
/// [0.4, 2.75].
fn rms_error(model: (&[f64], &[f64]), experiment: (&[f64], &[f64])) -> f64 {
    rms_difference(model, experiment, 0.0, (0.4, 2.75), true).0
}

/// The inviscid MPS front runs ahead of the measured one (the experiment has a finite gate
/// opening time and floor friction); Koshizuka & Oka's own MPS computation is about 15% ahead
/// in relative RMS over T ∈ [0.4, 2.75]. The test asserts (a) agreement with their MPS
/// computation within 5% RMS — the method is reproduced — and (b) the physics of the
/// discrepancy: the front is ahead of the experiment at every measured time from
/// T = 0.4 on. A separate tolerance against the experiment would add nothing: by
/// Minkowski's inequality our RMS error against it is at most (a) plus theirs.
#[test]
fn surge_front_matches_koshizuka_oka() {
    let l0 = L / 40.0;
    let mut sim = dam_break_2d(l0).build().expect("valid scene");
    let t_scale = (2.0 * 9.81 / L).sqrt();
    let (mut ts, mut zs) = (vec![0.0], vec![1.0]);
    while sim.time() * t_scale < 2.8 {
        sim.step().expect("step");
        ts.push(sim.time() * t_scale);
        zs.push(sim.probe_values()[0] / L);
    }
    let (te, ze) = read_table(include_str!("data/koshizuka_oka_1996_exp_front.txt"));
    let (tk, zk) = read_table(include_str!("data/koshizuka_oka_1996_mps_front.txt"));
    let ours = (ts.as_slice(), zs.as_slice());
    let (experiment, their_mps) = (
        (te.as_slice(), ze.as_slice()),
        (tk.as_slice(), zk.as_slice()),
    );
    let ours_vs_mps = rms_error(ours, their_mps);
    let ours_vs_exp = rms_error(ours, experiment);
    let theirs_vs_exp = rms_error(their_mps, experiment);
    eprintln!(
        "relative RMS front error: vs K&O MPS {ours_vs_mps:.4}, vs experiment {ours_vs_exp:.4} \
         (K&O MPS vs experiment {theirs_vs_exp:.4})"
    );
    assert!(
        ours_vs_mps < 0.05,
        "front differs from K&O's MPS by {ours_vs_mps} RMS"
    );
    for (&t, &z) in te.iter().zip(&ze) {
        if (0.4..=2.75).contains(&t) {
            let model = series::interpolate(&ts, &zs, t);
            assert!(
                model > z,
                "at T = {t} the front is at Z = {model}, behind the experiment's {z}"
            );
        }
    }
}
