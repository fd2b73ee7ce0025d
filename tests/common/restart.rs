//! A run straight through beside the same run resumed from a checkpoint (shared by the
//! test files through `#[path]`).

use mps::space::Vector;
use mps::{Simulation, SimulationBuilder};

/// Runs the scene of `build` to `t`, saves a checkpoint, runs on to `2 t`; returns that
/// run and a run of the same scene resumed from the checkpoint (still at `t`). `tag`
/// names the temporary file.
pub fn straight_and_resumed<V: Vector>(
    build: impl Fn() -> SimulationBuilder<V>,
    tag: &str,
    t: f64,
) -> (Simulation<V>, Simulation<V>) {
    let dir = std::env::temp_dir().join(format!("mps-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.ckpt");
    let mut straight = build().build().unwrap();
    straight.run_until(t).unwrap();
    straight.save_checkpoint(&path).unwrap();
    straight.run_until(2.0 * t).unwrap();
    let resumed = build().resume_from(&path).build().unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    (straight, resumed)
}
