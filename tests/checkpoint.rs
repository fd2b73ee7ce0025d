//! Checkpoint and restart: a resumed run is bit-identical to an uninterrupted one; bad
//! checkpoints are typed errors.

use glam::DVec2;
use mps::{BuildError, CheckpointError, Simulation};

fn scene() -> mps::SimulationBuilder<DVec2> {
    mps::cases::dam_break_2d(0.146 / 12.0)
}

fn file(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("mps-ckpt-{name}-{}.bin", std::process::id()))
}

#[test]
fn resumed_run_is_bit_identical() {
    let path = file("resume");
    let mut straight = scene().build().expect("valid");
    for _ in 0..60 {
        straight.step().expect("step");
    }
    let mut first = scene().build().expect("valid");
    for _ in 0..30 {
        first.step().expect("step");
    }
    first.save_checkpoint(&path).expect("saved");
    drop(first);
    let mut resumed = scene().resume_from(&path).build().expect("resumed");
    assert_eq!(resumed.steps(), 30);
    for _ in 0..30 {
        resumed.step().expect("step");
    }
    assert_eq!(resumed.time().to_bits(), straight.time().to_bits());
    let bits = |s: &Simulation<DVec2>| -> Vec<u64> {
        s.positions()
            .iter()
            .chain(s.velocities())
            .flat_map(|v| [v.x.to_bits(), v.y.to_bits()])
            .chain(s.pressures().iter().map(|p| p.to_bits()))
            .collect()
    };
    assert!(
        bits(&resumed) == bits(&straight),
        "state differs after resume"
    );
    let _ = std::fs::remove_file(&path);
}

#[test]
fn corrupt_or_incompatible_checkpoints_are_rejected() {
    let path = file("bad");
    let sim = scene().build().expect("valid");
    sim.save_checkpoint(&path).expect("saved");
    let mut bytes = std::fs::read(&path).expect("read");
    // Another scene (other particle count).
    let other = mps::cases::dam_break_2d(0.146 / 10.0)
        .resume_from(&path)
        .build();
    assert!(
        matches!(
            other,
            Err(BuildError::Checkpoint(CheckpointError::Incompatible { .. }))
        ),
        "{other:?}"
    );
    // A flipped bit in the body.
    let mid = bytes.len() / 2;
    bytes[mid] ^= 1;
    std::fs::write(&path, &bytes).expect("write");
    let r = scene().resume_from(&path).build();
    assert!(
        matches!(
            r,
            Err(BuildError::Checkpoint(CheckpointError::Corrupt { .. }))
        ),
        "{r:?}"
    );
    // Truncated.
    std::fs::write(&path, &bytes[..bytes.len() - 100]).expect("write");
    let r = scene().resume_from(&path).build();
    assert!(
        matches!(
            r,
            Err(BuildError::Checkpoint(CheckpointError::Corrupt { .. }))
        ),
        "{r:?}"
    );
    // Not a checkpoint, another version, a missing file.
    std::fs::write(&path, b"hello world, not a checkpoint").expect("write");
    let r = scene().resume_from(&path).build();
    assert!(
        matches!(
            r,
            Err(BuildError::Checkpoint(
                CheckpointError::NotACheckpoint { .. }
            ))
        ),
        "{r:?}"
    );
    bytes[8] = 99;
    std::fs::write(&path, &bytes).expect("write");
    let r = scene().resume_from(&path).build();
    assert!(
        matches!(
            r,
            Err(BuildError::Checkpoint(CheckpointError::Version {
                found: 99,
                ..
            }))
        ),
        "{r:?}"
    );
    let _ = std::fs::remove_file(&path);
    let r = scene().resume_from(&path).build();
    assert!(
        matches!(r, Err(BuildError::Checkpoint(CheckpointError::Io { .. }))),
        "{r:?}"
    );
}
