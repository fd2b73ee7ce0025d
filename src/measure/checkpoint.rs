//! Checkpoints: the full particle state of a run, saved and resumed bit for bit.
//!
//! The file holds the state that the next step reads — positions, velocities, pressures
//! (the warm start of the solver), the fluid particles' build indices, time, step count
//! and |u|max — after a header naming the format, the dimension and the particle counts.
//! It also records what the run was made with (a fingerprint: the dimension, the particle
//! counts as built, every parameter, the kernel, the solver, the obstacles and probes) and
//! how far its output had got (the rows of the time series and the frames written), so
//! that a resumed run refuses another scene and continues its output instead of
//! overwriting it. It ends with an FNV-1a checksum of everything before it. The scene
//! itself is rebuilt by the same builder.

use crate::space::Vector;
use std::borrow::Cow;
use std::path::Path;
use std::sync::Arc;
use thiserror::Error;

const MAGIC: &[u8; 8] = b"MPSCKPT\0";
const VERSION: u32 = 5;

/// Why a checkpoint could not be written or read.
#[derive(Debug, Clone, Error)]
#[non_exhaustive]
pub enum CheckpointError {
    /// The file could not be read or written.
    #[error("checkpoint `{path}`: {source}")]
    Io {
        /// The path.
        path: String,
        /// The operating system's error.
        #[source]
        source: Arc<std::io::Error>,
    },
    /// The file is not an mps checkpoint.
    #[error("`{path}` is not an mps checkpoint")]
    NotACheckpoint {
        /// The path.
        path: String,
    },
    /// The checkpoint was written by another format version.
    #[error("checkpoint format version {found}, this build reads {expected}")]
    Version {
        /// Version in the file.
        found: u32,
        /// Version this build reads.
        expected: u32,
    },
    /// The checkpoint's dimension or particle counts differ from the scene's.
    #[error("checkpoint holds {found}, the scene has {expected}")]
    Incompatible {
        /// What the file holds (dimension and counts).
        found: String,
        /// What the scene has.
        expected: String,
    },
    /// The checkpoint was made with other parameters or another scene description; resume
    /// anyway with [`SimulationBuilder::resume_from_changed`](crate::SimulationBuilder::resume_from_changed).
    #[error(
        "checkpoint was made with {item} = {checkpoint}, the scene has {scene}; resume with `resume_from_changed` to accept the change"
    )]
    Changed {
        /// What differs (for example "parameters" or "solver").
        item: String,
        /// The checkpoint's value.
        checkpoint: String,
        /// The scene's value.
        scene: String,
    },
    /// The file is truncated or its checksum does not match.
    #[error("checkpoint `{path}` is corrupt: {reason}")]
    Corrupt {
        /// The path.
        path: String,
        /// What failed.
        reason: String,
    },
}

/// How far the run's output had got when the checkpoint was made.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct OutputProgress {
    /// Rows of `series.csv` after its header.
    pub rows: u64,
    /// The frames written: simulated time and file name.
    pub frames: Vec<(f64, String)>,
    /// The simulated time the next frame is due.
    pub next_frame: f64,
}

/// The state a checkpoint carries.
pub(crate) struct State<'a, V: Vector> {
    pub fluid: usize,
    pub wall: usize,
    pub time: f64,
    pub steps: u64,
    pub max_speed: f64,
    /// `key = value` lines describing what the run was made with.
    pub fingerprint: String,
    pub output: OutputProgress,
    /// The floating bodies' states (`Bodies::floating_values`).
    pub bodies: Vec<f64>,
    pub positions: Cow<'a, [V]>,
    pub velocities: Cow<'a, [V]>,
    pub pressure: Cow<'a, [f64]>,
    /// The fluid particles' indices at build, in their current order.
    pub ids: Cow<'a, [u32]>,
}

/// The first line that differs between two fingerprints, as a `Changed` error.
pub(crate) fn compare(checkpoint: &str, scene: &str) -> Result<(), CheckpointError> {
    let split = |l: &str| -> (String, String) {
        match l.split_once(" = ") {
            Some((k, v)) => (k.to_string(), v.to_string()),
            None => (String::new(), l.to_string()),
        }
    };
    let (mut a, mut b) = (checkpoint.lines(), scene.lines());
    loop {
        match (a.next(), b.next()) {
            (None, None) => return Ok(()),
            (x, y) if x == y => continue,
            (x, y) => {
                let (ka, va) = x.map(split).unwrap_or_default();
                let (kb, vb) = y.map(split).unwrap_or_default();
                return Err(CheckpointError::Changed {
                    item: if ka.is_empty() { kb } else { ka },
                    checkpoint: va,
                    scene: vb,
                });
            }
        }
    }
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn put_text(b: &mut Vec<u8>, text: &str) {
    b.extend_from_slice(&(text.len() as u64).to_le_bytes());
    b.extend_from_slice(text.as_bytes());
}

pub(crate) fn save<V: Vector>(path: &Path, s: &State<'_, V>) -> Result<(), CheckpointError> {
    let n = s.positions.len();
    let mut b = Vec::with_capacity(256 + s.fingerprint.len() + n * (2 * V::DIM + 1) * 8);
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&VERSION.to_le_bytes());
    b.extend_from_slice(&(V::DIM as u32).to_le_bytes());
    for c in [n as u64, s.fluid as u64, s.wall as u64, s.steps] {
        b.extend_from_slice(&c.to_le_bytes());
    }
    for x in [s.time, s.max_speed] {
        b.extend_from_slice(&x.to_le_bytes());
    }
    put_text(&mut b, &s.fingerprint);
    b.extend_from_slice(&s.output.rows.to_le_bytes());
    b.extend_from_slice(&s.output.next_frame.to_le_bytes());
    b.extend_from_slice(&(s.output.frames.len() as u64).to_le_bytes());
    for (t, name) in &s.output.frames {
        b.extend_from_slice(&t.to_le_bytes());
        put_text(&mut b, name);
    }
    b.extend_from_slice(&(s.bodies.len() as u64).to_le_bytes());
    for x in &s.bodies {
        b.extend_from_slice(&x.to_le_bytes());
    }
    for v in s.positions.iter().chain(s.velocities.iter()) {
        for k in 0..V::DIM {
            b.extend_from_slice(&v.get(k).to_le_bytes());
        }
    }
    for p in s.pressure.iter() {
        b.extend_from_slice(&p.to_le_bytes());
    }
    for id in s.ids.iter() {
        b.extend_from_slice(&id.to_le_bytes());
    }
    let sum = fnv1a(&b);
    b.extend_from_slice(&sum.to_le_bytes());
    let io = |e: std::io::Error| CheckpointError::Io {
        path: path.display().to_string(),
        source: Arc::new(e),
    };
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, &b).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// Reads little-endian words and length-prefixed texts from a checkpoint's body.
struct Reader<'a> {
    body: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn bytes(&mut self, n: usize) -> Option<&[u8]> {
        let end = self.at.checked_add(n)?;
        let out = self.body.get(self.at..end)?;
        self.at = end;
        Some(out)
    }
    fn u32(&mut self) -> Option<u32> {
        self.bytes(4)
            .map(|b| u32::from_le_bytes(b.try_into().expect("4 bytes")))
    }
    fn u64(&mut self) -> Option<u64> {
        self.bytes(8)
            .map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")))
    }
    fn f64(&mut self) -> Option<f64> {
        self.u64().map(f64::from_bits)
    }
    fn text(&mut self) -> Option<String> {
        let n = usize::try_from(self.u64()?).ok()?;
        String::from_utf8(self.bytes(n)?.to_vec()).ok()
    }
}

/// Reads a checkpoint for a scene of `fluid` fluid, `wall` wall and `total` particles in
/// all. The checkpoint may hold fewer fluid particles than the scene (the others left the
/// domain under `Outflow::Remove`); the wall and dummy particles must match.
pub(crate) fn load<V: Vector>(
    path: &Path,
    fluid: usize,
    wall: usize,
    total: usize,
) -> Result<State<'static, V>, CheckpointError> {
    let name = path.display().to_string();
    let b = std::fs::read(path).map_err(|e| CheckpointError::Io {
        path: name.clone(),
        source: Arc::new(e),
    })?;
    if b.len() < 8 || &b[..8] != MAGIC {
        return Err(CheckpointError::NotACheckpoint { path: name });
    }
    let corrupt = |reason: &str| CheckpointError::Corrupt {
        path: name.clone(),
        reason: reason.into(),
    };
    if b.len() < 8 + 8 + 8 {
        return Err(corrupt("truncated header"));
    }
    let (body, tail) = b.split_at(b.len() - 8);
    let stored = u64::from_le_bytes(tail.try_into().expect("8 bytes"));
    let mut r = Reader { body, at: 8 };
    let version = r.u32().ok_or_else(|| corrupt("truncated header"))?;
    if version != VERSION {
        return Err(CheckpointError::Version {
            found: version,
            expected: VERSION,
        });
    }
    if fnv1a(body) != stored {
        return Err(corrupt("checksum mismatch"));
    }
    let truncated = || corrupt("truncated");
    let dim = r.u32().ok_or_else(truncated)? as usize;
    let count = |r: &mut Reader<'_>| -> Result<usize, CheckpointError> {
        r.u64()
            .and_then(|c| usize::try_from(c).ok())
            .ok_or_else(truncated)
    };
    let (n, nf, nw) = (count(&mut r)?, count(&mut r)?, count(&mut r)?);
    let steps = r.u64().ok_or_else(truncated)?;
    let time = r.f64().ok_or_else(truncated)?;
    let max_speed = r.f64().ok_or_else(truncated)?;
    let scene_boundary = total - fluid;
    if dim != V::DIM || nw != wall || nf > n || n - nf != scene_boundary || nf > fluid {
        return Err(CheckpointError::Incompatible {
            found: format!("{dim}D, {n} particles ({nf} fluid, {nw} wall)"),
            expected: format!(
                "{}D, {total} particles ({fluid} fluid, {wall} wall)",
                V::DIM
            ),
        });
    }
    let fingerprint = r.text().ok_or_else(truncated)?;
    let rows = r.u64().ok_or_else(truncated)?;
    let next_frame = r.f64().ok_or_else(truncated)?;
    let frames_n = count(&mut r)?;
    let mut frames = Vec::with_capacity(frames_n.min(1 << 20));
    for _ in 0..frames_n {
        let t = r.f64().ok_or_else(truncated)?;
        frames.push((t, r.text().ok_or_else(truncated)?));
    }
    let bodies_n = count(&mut r)?;
    let mut bodies = Vec::with_capacity(bodies_n.min(1 << 20));
    for _ in 0..bodies_n {
        bodies.push(r.f64().ok_or_else(truncated)?);
    }
    if body.len() - r.at != 8 * n * (2 * dim + 1) + 4 * nf {
        return Err(corrupt("length does not match the particle count"));
    }
    let mut vector = || -> V {
        let mut c = [0.0; 3];
        for ck in c.iter_mut().take(dim) {
            *ck = r.f64().expect("length checked");
        }
        V::from_fn(|k| c[k])
    };
    let positions: Vec<V> = (0..n).map(|_| vector()).collect();
    let velocities: Vec<V> = (0..n).map(|_| vector()).collect();
    let pressure: Vec<f64> = (0..n).map(|_| r.f64().expect("length checked")).collect();
    let ids: Vec<u32> = (0..nf).map(|_| r.u32().expect("length checked")).collect();
    if ids.iter().any(|&id| id as usize >= fluid) {
        return Err(corrupt("a fluid particle's id is out of range"));
    }
    Ok(State {
        fluid: nf,
        wall,
        time,
        steps,
        max_speed,
        fingerprint,
        output: OutputProgress {
            rows,
            frames,
            next_frame,
        },
        bodies,
        positions: Cow::Owned(positions),
        velocities: Cow::Owned(velocities),
        pressure: Cow::Owned(pressure),
        ids: Cow::Owned(ids),
    })
}
