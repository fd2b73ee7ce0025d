//! Checkpoints: the full particle state of a run, saved and resumed bit for bit.
//!
//! The file holds the state that the next step reads — positions, velocities, pressures
//! (the warm start of the solver), time, step count and |u|max — after a header naming
//! the format, the dimension and the particle counts, and ends with an FNV-1a checksum of
//! everything before it. The scene itself (shapes, parameters) is rebuilt by the same
//! builder, which must produce the same particles.

use crate::space::Vector;
use std::borrow::Cow;
use std::path::Path;
use thiserror::Error;

const MAGIC: &[u8; 8] = b"MPSCKPT\0";
const VERSION: u32 = 1;

/// Why a checkpoint could not be written or read.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CheckpointError {
    /// The file could not be read or written.
    #[error("checkpoint `{path}`: {reason}")]
    Io {
        /// The path.
        path: String,
        /// The operating system's reason.
        reason: String,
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
    /// The file is truncated or its checksum does not match.
    #[error("checkpoint `{path}` is corrupt: {reason}")]
    Corrupt {
        /// The path.
        path: String,
        /// What failed.
        reason: String,
    },
}

/// The state a checkpoint carries.
pub(crate) struct State<'a, V: Vector> {
    pub fluid: usize,
    pub wall: usize,
    pub time: f64,
    pub steps: u64,
    pub max_speed: f64,
    pub positions: Cow<'a, [V]>,
    pub velocities: Cow<'a, [V]>,
    pub pressure: Cow<'a, [f64]>,
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

pub(crate) fn save<V: Vector>(path: &Path, s: &State<'_, V>) -> Result<(), CheckpointError> {
    let n = s.positions.len();
    let mut b = Vec::with_capacity(64 + n * (2 * V::DIM + 1) * 8);
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&VERSION.to_le_bytes());
    b.extend_from_slice(&(V::DIM as u32).to_le_bytes());
    for c in [n as u64, s.fluid as u64, s.wall as u64, s.steps] {
        b.extend_from_slice(&c.to_le_bytes());
    }
    for x in [s.time, s.max_speed] {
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
    let sum = fnv1a(&b);
    b.extend_from_slice(&sum.to_le_bytes());
    let io = |e: std::io::Error| CheckpointError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    };
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, &b).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

pub(crate) fn load<V: Vector>(
    path: &Path,
    fluid: usize,
    wall: usize,
    total: usize,
) -> Result<State<'static, V>, CheckpointError> {
    let name = path.display().to_string();
    let b = std::fs::read(path).map_err(|e| CheckpointError::Io {
        path: name.clone(),
        reason: e.to_string(),
    })?;
    if b.len() < 8 || &b[..8] != MAGIC {
        return Err(CheckpointError::NotACheckpoint { path: name });
    }
    let corrupt = |reason: &str| CheckpointError::Corrupt {
        path: name.clone(),
        reason: reason.into(),
    };
    if b.len() < 8 + 8 + 32 + 16 + 8 {
        return Err(corrupt("truncated header"));
    }
    let (body, tail) = b.split_at(b.len() - 8);
    let stored = u64::from_le_bytes(tail.try_into().expect("8 bytes"));
    let mut at = 8usize;
    let mut u32_ = || {
        let v = u32::from_le_bytes(b[at..at + 4].try_into().expect("4 bytes"));
        at += 4;
        v
    };
    let version = u32_();
    let dim = u32_() as usize;
    if version != VERSION {
        return Err(CheckpointError::Version {
            found: version,
            expected: VERSION,
        });
    }
    let mut words = body[at..]
        .chunks_exact(8)
        .map(|c| c.try_into().expect("8 bytes"));
    let mut u64_ = || {
        words
            .next()
            .map(u64::from_le_bytes)
            .ok_or_else(|| corrupt("truncated"))
    };
    let (n, nf, nw, steps) = (
        u64_()? as usize,
        u64_()? as usize,
        u64_()? as usize,
        u64_()?,
    );
    let time = f64::from_bits(u64_()?);
    let max_speed = f64::from_bits(u64_()?);
    if dim != V::DIM || n != total || nf != fluid || nw != wall {
        return Err(CheckpointError::Incompatible {
            found: format!("{dim}D, {n} particles ({nf} fluid, {nw} wall)"),
            expected: format!(
                "{}D, {total} particles ({fluid} fluid, {wall} wall)",
                V::DIM
            ),
        });
    }
    if body.len() != at + 8 * (6 + n * (2 * dim + 1)) {
        return Err(corrupt("length does not match the particle count"));
    }
    if fnv1a(body) != stored {
        return Err(corrupt("checksum mismatch"));
    }
    let mut vector = || -> Result<V, CheckpointError> {
        let mut c = [0.0; 3];
        for ck in c.iter_mut().take(dim) {
            *ck = f64::from_bits(u64_()?);
        }
        Ok(V::from_fn(|k| c[k]))
    };
    let positions = (0..n).map(|_| vector()).collect::<Result<Vec<_>, _>>()?;
    let velocities = (0..n).map(|_| vector()).collect::<Result<Vec<_>, _>>()?;
    let pressure = (0..n)
        .map(|_| u64_().map(f64::from_bits))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(State {
        fluid,
        wall,
        time,
        steps,
        max_speed,
        positions: Cow::Owned(positions),
        velocities: Cow::Owned(velocities),
        pressure: Cow::Owned(pressure),
    })
}
