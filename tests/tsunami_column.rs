//! A coarse run of the flagship case (Yeh & Petroff; Arnason 2005) at l₀ = 0.03 m: 10 particles over the
//! water depth, so the bore is one to three particles thick. What such a run can honestly
//! promise:
//!
//! * the force onset within [0.25, 0.45] s — the experiment's is 0.34 s; the inviscid
//!   bore runs ahead of the measured one (as in the 2D dam break), and a coarse front is
//!   timed to about ±l₀ / 3 m/s ≈ ±0.01 s;
//! * a positive peak of the right order, 15–60 N (experiment 33 N): at this resolution the
//!   thin bore under-resolves the impact, so only the order is checked;
//! * no particle lost, none through the walls or the floor, no NaN.

#[path = "../examples/common/series.rs"]
mod series;
use mps::cases::tsunami_column;
use series::{first_crossing, moving_average, peak};

#[test]
fn coarse_bore_hits_column_on_time_with_force_of_right_order() {
    let l0 = 0.03;
    let mut sim = tsunami_column(l0, 1.5 * l0).build().expect("valid scene");
    let n_fluid = sim.fluid_count();
    let (mut t, mut fx) = (Vec::new(), Vec::new());
    while sim.time() < 0.6 {
        sim.step().expect("stable step");
        t.push(sim.time());
        fx.push(sim.obstacle("column").expect("column").force().x);
        for p in &sim.positions()[..n_fluid] {
            assert!(p.is_finite());
            assert!(
                p.x > -0.5 * l0
                    && p.x < 1.6 + 0.5 * l0
                    && p.y > -0.5 * l0
                    && p.y < 0.61 + 0.5 * l0
                    && p.z > -0.5 * l0,
                "fluid particle through a wall at {p} (t = {})",
                sim.time()
            );
        }
    }
    assert_eq!(sim.fluid_count(), n_fluid);
    let smooth = moving_average(&t, &fx, 0.02);
    let onset = first_crossing(&t, &smooth, 3.0).expect("the bore reaches the column");
    let (f_peak, t_peak) = peak(&t, &smooth);
    eprintln!("onset {onset:.3} s, peak {f_peak:.2} N at {t_peak:.3} s");
    assert!((0.25..=0.45).contains(&onset), "onset {onset}");
    assert!((15.0..=60.0).contains(&f_peak), "peak {f_peak}");
}
