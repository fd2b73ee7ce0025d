//! Output: the CSV time series, ParaView frames, and output errors.

use glam::DVec2;
use mps::scene::geometry::{BoxShape, Tank};
use mps::{BuildError, OutputConfig, Parameters, Probe, Simulation, StepError};
use std::path::PathBuf;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mps-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn builder(l0: f64) -> mps::SimulationBuilder<DVec2> {
    Simulation::<DVec2>::builder()
        .parameters(Parameters {
            l0,
            ..Parameters::default()
        })
        .fluid(BoxShape::new(DVec2::ZERO, DVec2::new(0.2, 0.1)))
        .boundary(Tank::new(DVec2::ZERO, DVec2::new(0.4, 0.3), 3.0 * l0))
        .obstacle(
            "end",
            BoxShape::new(DVec2::new(0.34, 0.0), DVec2::new(0.4, 0.3)),
        )
        .probe(Probe::velocity("u", DVec2::new(0.1, 0.05), 0.03))
}

#[test]
fn csv_and_frames_are_written_and_complete() {
    let dir = scratch("series");
    let config = OutputConfig {
        dir: dir.clone(),
        time_series: true,
        frame_interval: Some(0.01),
    };
    // The fluid re-sorted by cell every step, so that the frames' ids are not the indices.
    let mut sim = builder(0.02)
        .parameters(Parameters {
            l0: 0.02,
            sort_fluid_every: Some(1),
            ..Parameters::default()
        })
        .output(config)
        .build()
        .expect("valid");
    sim.run_until(0.05).expect("runs");
    let csv = std::fs::read_to_string(dir.join("series.csv")).expect("csv");
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("time [s],end_Fx [N],end_Fy [N],u_ux [m/s],u_uy [m/s]")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().expect("number")).collect())
        .collect();
    // A row for the initial state (t = 0, before any solve: zero force, the probes of
    // the initial state at rest) and one per step.
    assert_eq!(rows.len() as u64, sim.steps() + 1);
    assert_eq!(rows[0], [0.0, 0.0, 0.0, 0.0, 0.0]);
    assert!(rows.iter().all(|r| r.len() == 5));
    assert!((rows.last().expect("rows")[0] - sim.time()).abs() < 1e-12);
    let pvd = std::fs::read_to_string(dir.join("frames.pvd")).expect("pvd");
    let frames = pvd.matches("<DataSet").count();
    // t = 0 and every 0.01 s up to 0.05 s.
    assert!((5..=7).contains(&frames), "{frames} frames");
    for k in 0..frames {
        let vtu = std::fs::read_to_string(dir.join(format!("frame_{k:06}.vtu"))).expect("frame");
        assert!(vtu.trim_end().ends_with("</VTKFile>"));
        assert!(vtu.contains(&format!("NumberOfPoints=\"{}\"", sim.particle_count())));
        for field in [
            "velocity",
            "pressure",
            "number_density",
            "kind",
            "free_surface",
            "id",
        ] {
            assert!(vtu.contains(&format!("Name=\"{field}\"")), "{field}");
        }
    }
    // The last frame reads back through an independent reader (vtkio's parser) with the
    // state's exact positions, velocities, pressures and particle kinds.
    let last = dir.join(format!("frame_{:06}.vtu", frames - 1));
    let vtk = vtkio::Vtk::import(&last).expect("readable frame");
    let vtkio::model::DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
        panic!("not an unstructured grid");
    };
    let vtkio::model::Piece::Inline(piece) = &pieces[0] else {
        panic!("piece not inline");
    };
    assert_eq!(piece.num_points(), sim.particle_count());
    let array = |name: &str| {
        piece
            .data
            .point
            .iter()
            .find_map(|a| match a {
                vtkio::model::Attribute::DataArray(d) if d.name == name => Some(d.data.clone()),
                _ => None,
            })
            .unwrap_or_else(|| panic!("array {name}"))
    };
    let pressure = array("pressure").into_vec::<f64>().expect("f64");
    assert_eq!(pressure.as_slice(), sim.pressures());
    let xyz = |v: &[DVec2]| -> Vec<f64> { v.iter().flat_map(|p| [p.x, p.y, 0.0]).collect() };
    let points = piece.points.clone().into_vec::<f64>().expect("f64 points");
    assert_eq!(points, xyz(sim.positions()));
    let velocity = array("velocity").into_vec::<f64>().expect("f64");
    assert_eq!(velocity, xyz(sim.velocities()));
    let kind = array("kind").into_vec::<i32>().expect("i32");
    let expected: Vec<i32> = (0..sim.particle_count())
        .map(|i| match sim.kind(i) {
            mps::ParticleKind::Fluid => 0,
            mps::ParticleKind::Wall => 1,
            mps::ParticleKind::Dummy => 2,
            other => panic!("no {other:?} particle in this scene"),
        })
        .collect();
    assert_eq!(kind, expected);
    // Each particle's index at build: the fluid's ids, then the boundary's indices.
    let ids = array("id").into_vec::<u32>().expect("u32");
    let nf = sim.fluid_count();
    assert_eq!(&ids[..nf], sim.fluid_ids());
    assert!(
        ids[..nf]
            .iter()
            .enumerate()
            .any(|(i, &id)| id as usize != i)
    );
    assert!((nf..ids.len()).all(|i| ids[i] as usize == i));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unwritable_output_is_a_build_error() {
    let dir = scratch("blocked");
    std::fs::create_dir_all(&dir).expect("dir");
    let file = dir.join("not-a-folder");
    std::fs::write(&file, "x").expect("file");
    let r = builder(0.02)
        .output(OutputConfig::time_series(file.join("out")))
        .build();
    assert!(matches!(r, Err(BuildError::Output { .. })), "{r:?}");
    let _ = std::fs::remove_dir_all(&dir);
    // An empty path would have written `series.csv` into the working folder.
    let r = builder(0.02).output(OutputConfig::time_series("")).build();
    match r {
        Err(e @ BuildError::Output { .. }) => {
            assert!(e.to_string().contains("path is empty"), "{e}")
        }
        other => panic!("{:?}", other.err()),
    }
}

#[test]
fn failing_frame_write_is_a_step_error_and_keeps_earlier_files() {
    let dir = scratch("vanish");
    let config = OutputConfig {
        dir: dir.clone(),
        time_series: false,
        frame_interval: Some(1e-9),
    };
    let mut sim = builder(0.02).output(config).build().expect("valid");
    sim.step().expect("first frame written");
    let first = std::fs::read_to_string(dir.join("frame_000001.vtu")).expect("frame");
    // Make the folder unusable: replace it with a file.
    std::fs::remove_dir_all(&dir).expect("remove");
    std::fs::write(&dir, "x").expect("block");
    match sim.step() {
        Err(StepError::Output { step: 2, .. }) => {}
        other => panic!("{other:?}"),
    }
    assert!(first.trim_end().ends_with("</VTKFile>"));
    let _ = std::fs::remove_file(&dir);
}

#[test]
fn csv_header_fields_are_quoted_when_they_hold_commas_or_quotes() {
    let dir = scratch("quoted");
    let mut sim = builder(0.02)
        .probe(Probe::velocity("a,\"b\"", DVec2::new(0.1, 0.05), 0.03))
        .output(OutputConfig::time_series(&dir))
        .build()
        .expect("valid");
    sim.step().expect("step");
    let csv = std::fs::read_to_string(dir.join("series.csv")).expect("csv");
    let header = csv.lines().next().expect("header");
    assert_eq!(
        header,
        "time [s],end_Fx [N],end_Fy [N],u_ux [m/s],u_uy [m/s],\"a,\"\"b\"\"_ux [m/s]\",\"a,\"\"b\"\"_uy [m/s]\""
    );
    // Read back by an RFC 4180 reader: seven fields, the probe's name intact.
    let fields = split_csv(header);
    assert_eq!(fields.len(), 7);
    assert_eq!(fields[5], "a,\"b\"_ux [m/s]");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The fields of one CSV line (RFC 4180 quoting).
fn split_csv(line: &str) -> Vec<String> {
    let (mut fields, mut field, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(std::mem::take(&mut field)),
            (c, _) => field.push(c),
        }
    }
    fields.push(field);
    fields
}

/// A frame interval far below the time's rounding writes one frame a step and does not
/// stall: the next frame's time was counted up in steps of the interval, which at 1e-300
/// s never passed t = 1e-3 s (the step hung in its first frame after t = 0).
#[test]
fn a_frame_interval_below_the_times_rounding_writes_one_frame_a_step() {
    let dir = scratch("tiny-interval");
    let config = OutputConfig {
        dir: dir.clone(),
        time_series: false,
        frame_interval: Some(1e-300),
    };
    let mut sim = builder(0.02).output(config).build().expect("valid");
    for _ in 0..3 {
        sim.step().expect("step");
    }
    let frames = (0..5)
        .filter(|k| dir.join(format!("frame_{k:06}.vtu")).exists())
        .count();
    assert_eq!(frames, 4, "the frame at t = 0 and one a step");
    let _ = std::fs::remove_dir_all(&dir);
}
