//! Checkpoint and restart: a resumed run is bit-identical to an uninterrupted one; bad
//! checkpoints are typed errors.

use glam::DVec2;
use mps::{BuildError, CheckpointError, Collision, CollisionStage, Parameters, Simulation};

fn scene() -> mps::SimulationBuilder<DVec2> {
    mps::cases::dam_break_2d(0.146 / 12.0)
}

fn file(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("mps-ckpt-{name}-{}.bin", std::process::id()))
}

/// Saved at step 30 and resumed: after 60 steps the state is bit-identical to an
/// uninterrupted run's. Also with the fluid re-sorted by cell every 7 steps
/// (`Parameters::sort_fluid_every`), saved between two sorts: the order and the ids
/// carry over, and the sort's schedule follows the run's step count, not the session's.
/// And with the collision correction on the predicted state, whose pairs come from the
/// previous step's neighbour list in an uninterrupted run and from a fresh search after
/// the restart and after each sort.
#[test]
fn resumed_run_is_bit_identical() {
    let predicted = Some(Collision::at(CollisionStage::Predicted));
    for (sort, collision) in [(None, None), (Some(7), None), (Some(7), predicted)] {
        let sorted_scene = || {
            let p = *scene().parameters_ref();
            scene().parameters(Parameters {
                sort_fluid_every: sort,
                collision: collision.or(p.collision),
                ..p
            })
        };
        let path = file(&format!("resume-{sort:?}-{}", collision.is_some()));
        let mut straight = sorted_scene().build().expect("valid");
        for _ in 0..60 {
            straight.step().expect("step");
        }
        let mut first = sorted_scene().build().expect("valid");
        for _ in 0..30 {
            first.step().expect("step");
        }
        first.save_checkpoint(&path).expect("saved");
        drop(first);
        let mut resumed = sorted_scene().resume_from(&path).build().expect("resumed");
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
            "state differs after resume (sort {sort:?})"
        );
        assert_eq!(resumed.fluid_ids(), straight.fluid_ids());
        if sort.is_some() {
            assert!(
                straight
                    .fluid_ids()
                    .iter()
                    .enumerate()
                    .any(|(i, &id)| id as usize != i)
            );
        }
        let _ = std::fs::remove_file(&path);
    }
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

#[test]
fn resuming_with_other_settings_is_refused_unless_accepted() {
    let path = file("fingerprint");
    let mut sim = scene().build().expect("valid");
    for _ in 0..5 {
        sim.step().expect("step");
    }
    sim.save_checkpoint(&path).expect("saved");
    let slower = |b: mps::SimulationBuilder<DVec2>| {
        let p = *b.parameters_ref();
        b.parameters(mps::Parameters {
            time_step: mps::TimeStep::Courant(mps::CourantLimits::new(0.1, 1e-3)),
            ..p
        })
    };
    let r = slower(scene()).resume_from(&path).build();
    match r {
        Err(BuildError::Checkpoint(CheckpointError::Changed {
            item,
            checkpoint,
            scene,
        })) => {
            assert_eq!(item, "parameters");
            assert!(checkpoint.contains("courant: 0.2"), "{checkpoint}");
            assert!(scene.contains("courant: 0.1"), "{scene}");
        }
        other => panic!("{other:?}"),
    }
    let r = scene()
        .solver(mps::ConjugateGradient::jacobi())
        .resume_from(&path)
        .build();
    assert!(
        matches!(&r, Err(BuildError::Checkpoint(CheckpointError::Changed { item, .. })) if item == "solver"),
        "{r:?}"
    );
    let resumed = slower(scene())
        .resume_from_changed(&path)
        .build()
        .expect("accepted");
    assert_eq!(resumed.steps(), 5);
    let _ = std::fs::remove_file(&path);
}

/// Every file of an output folder, by name.
fn files(dir: &std::path::Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .expect("folder")
        .map(|e| {
            let e = e.expect("entry");
            let name = e.file_name().to_string_lossy().into_owned();
            (name, std::fs::read(e.path()).expect("file"))
        })
        .collect()
}

#[test]
fn a_resumed_run_continues_its_output_byte_for_byte() {
    let base = std::env::temp_dir().join(format!("mps-ckpt-output-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let output = |dir: &str| mps::OutputConfig {
        dir: base.join(dir),
        time_series: true,
        frame_interval: Some(0.01),
    };
    let path = base.join("state.bin");
    let (t1, t2) = (0.03, 0.06);
    // Straight to 2T, with a checkpoint at T.
    let mut sim = scene().output(output("run")).build().expect("valid");
    sim.run_until(t1).expect("runs");
    std::fs::create_dir_all(&base).expect("folder");
    sim.save_checkpoint(&path).expect("saved");
    sim.run_until(t2).expect("runs");
    drop(sim);
    let straight = files(&base.join("run"));
    assert!(
        straight.contains_key("frame_000006.vtu"),
        "{:?}",
        straight.keys()
    );

    // Resumes from the checkpoint into `dir`, runs to 2T and compares every file with
    // the straight run's.
    let resume_into = |dir: &str| {
        let mut sim = scene()
            .output(output(dir))
            .resume_from(&path)
            .build()
            .expect("resumed");
        sim.run_until(t2).expect("runs");
        drop(sim);
        assert!(
            files(&base.join(dir)) == straight,
            "output in {dir} differs after resume"
        );
    };
    // Into the same folder, which holds the output up to 2T: what came after T is
    // rewritten, what came before is kept.
    resume_into("run");
    // Into a folder whose run stopped at T.
    let mut sim = scene().output(output("stopped")).build().expect("valid");
    sim.run_until(t1).expect("runs");
    drop(sim);
    resume_into("stopped");

    // A folder whose series ends before the checkpoint does not belong to it.
    let mut sim = scene().output(output("short")).build().expect("valid");
    sim.step().expect("step");
    drop(sim);
    let r = scene().output(output("short")).resume_from(&path).build();
    assert!(matches!(r, Err(BuildError::Output { .. })), "{r:?}");
    let _ = std::fs::remove_dir_all(&base);
}
