//! Output a user asked for: a CSV time series and ParaView particle frames.
//!
//! * `series.csv`: one row per step, a header naming every column with its unit (time,
//!   each obstacle's force components, those of its patches and, in a scene with floating
//!   bodies, of its contact force `<name>_contact_Fx [N]`, then each probe's values). Each
//!   row is written whole and flushed, so an interrupted run leaves a valid file of
//!   complete rows.
//! * `frame_NNNNNN.vtu` (VTK XML unstructured grid, one vertex per particle, binary
//!   base64-encoded arrays, full precision; written here, about a hundred lines, and read
//!   back in the tests by the independent `vtkio` reader) every `frame_interval`
//!   seconds, and `frames.pvd`, the collection ParaView opens. Each file is written to a
//!   temporary name and renamed, so every file present is complete.

use crate::measure::checkpoint::OutputProgress;
use crate::space::Vector;
use std::fmt::Write as _;
use std::fs::{self, File};
use std::io::{self, BufWriter, Seek, Write};
use std::path::{Path, PathBuf};

/// What to write, and where.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputConfig {
    /// Folder for every output file (created if missing).
    pub dir: PathBuf,
    /// Write `series.csv` (time, obstacle forces, probes) every step.
    pub time_series: bool,
    /// Write a particle frame every this many seconds of simulated time (and at t = 0);
    /// `None` writes no frame.
    pub frame_interval: Option<f64>,
}

impl OutputConfig {
    /// Time series only, into `dir`.
    pub fn time_series(dir: impl Into<PathBuf>) -> Self {
        Self {
            dir: dir.into(),
            time_series: true,
            frame_interval: None,
        }
    }

    /// Checks the settings; the error names the field and the value.
    ///
    /// # Errors
    ///
    /// [`BuildError::InvalidParameter`](crate::BuildError::InvalidParameter) for a frame
    /// interval that is not finite and positive.
    pub fn validate(&self) -> Result<(), crate::BuildError> {
        match self.frame_interval {
            Some(value) if !(value.is_finite() && value > 0.0) => {
                Err(crate::BuildError::InvalidParameter {
                    field: "output.frame_interval",
                    value,
                    expected: "finite and > 0 (s)",
                })
            }
            _ => Ok(()),
        }
    }
}

/// A particle snapshot handed to the frame writer.
pub(crate) struct Frame<'a, V: Vector> {
    pub time: f64,
    pub positions: &'a [V],
    pub velocities: &'a [V],
    pub pressure: &'a [f64],
    pub density: &'a [f64],
    pub surface: &'a [bool],
    /// The fluid particles' indices at build.
    pub ids: &'a [u32],
    /// How many fluid particles the run was built with (the wall and dummy particles'
    /// ids follow them).
    pub fluid_at_build: usize,
    pub fluid: usize,
    pub wall: usize,
}

/// Open output files of a run.
pub(crate) struct Output {
    config: OutputConfig,
    csv: Option<BufWriter<File>>,
    rows: u64,
    frames: Vec<(f64, String)>,
    frame_index: usize,
    next_frame: f64,
}

/// Writes `contents` to `path` through a temporary file and a rename.
fn write_atomic(path: &Path, contents: &[u8]) -> io::Result<()> {
    let tmp = path.with_extension("tmp");
    {
        let mut f = BufWriter::new(File::create(&tmp)?);
        f.write_all(contents)?;
        f.flush()?;
    }
    fs::rename(tmp, path)
}

impl Output {
    /// Creates the folder and the CSV with its header; when resuming (`progress` from a
    /// checkpoint), keeps the header and the rows written up to the checkpoint, the frames
    /// written until then and their numbering, and drops what a run beyond the checkpoint
    /// wrote to the collection. Errors name the path.
    pub fn open(
        config: OutputConfig,
        header: &[String],
        progress: Option<&OutputProgress>,
    ) -> Result<Self, (PathBuf, io::Error)> {
        if config.dir.as_os_str().is_empty() {
            // An empty path would write into the working folder unasked (an unset
            // variable, a missing argument).
            let e = io::Error::new(
                io::ErrorKind::InvalidInput,
                "the output folder's path is empty (\".\" names the working folder)",
            );
            return Err((config.dir.clone(), e));
        }
        fs::create_dir_all(&config.dir).map_err(|e| (config.dir.clone(), e))?;
        // Probe that the folder is writable even when only frames are asked for.
        let probe = config.dir.join(".mps-write-test");
        File::create(&probe).map_err(|e| (config.dir.clone(), e))?;
        let _ = fs::remove_file(&probe);
        let header = csv_line(header.iter().map(|h| quote(h)));
        let csv = if config.time_series {
            let path = config.dir.join("series.csv");
            let w = match progress {
                Some(p) if path.exists() => {
                    resume_csv(&path, &header, p.rows).map_err(|e| (path.clone(), e))?
                }
                _ => {
                    let mut w = BufWriter::new(File::create(&path).map_err(|e| (path.clone(), e))?);
                    w.write_all(header.as_bytes())
                        .and_then(|()| w.flush())
                        .map_err(|e| (path.clone(), e))?;
                    w
                }
            };
            Some(w)
        } else {
            None
        };
        let (rows, frames, frame_index, next_frame) = match progress {
            None => (0, Vec::new(), 0, 0.0),
            Some(p) => {
                let kept: Vec<(f64, String)> = p
                    .frames
                    .iter()
                    .filter(|(_, name)| config.dir.join(name).exists())
                    .cloned()
                    .collect();
                (p.rows, kept, p.frames.len(), p.next_frame)
            }
        };
        let out = Self {
            config,
            csv,
            rows,
            frames,
            frame_index,
            next_frame,
        };
        if progress.is_some() && out.config.frame_interval.is_some() {
            out.write_collection()?;
        }
        Ok(out)
    }

    /// How far the output has got, for a checkpoint.
    pub fn progress(&self) -> OutputProgress {
        OutputProgress {
            rows: self.rows,
            frames: self.frames.clone(),
            next_frame: self.next_frame,
        }
    }

    /// Appends one CSV row.
    pub fn row(&mut self, values: &[f64]) -> Result<(), (PathBuf, io::Error)> {
        let Some(w) = self.csv.as_mut() else {
            return Ok(());
        };
        let line = csv_line(values.iter().map(|v| format!("{v:.9e}")));
        let path = || self.config.dir.join("series.csv");
        w.write_all(line.as_bytes()).map_err(|e| (path(), e))?;
        w.flush().map_err(|e| (path(), e))?;
        self.rows += 1;
        Ok(())
    }

    /// Whether a frame is due at simulated time `t`.
    pub fn frame_due(&self, t: f64) -> bool {
        self.config.frame_interval.is_some() && t >= self.next_frame - 1e-12
    }

    /// Writes a frame and rewrites the collection.
    pub fn frame<V: Vector>(&mut self, f: &Frame<'_, V>) -> Result<(), (PathBuf, io::Error)> {
        let Some(interval) = self.config.frame_interval else {
            return Ok(());
        };
        let name = format!("frame_{:06}.vtu", self.frame_index);
        let path = self.config.dir.join(&name);
        vtu(f)
            .and_then(|bytes| write_atomic(&path, &bytes))
            .map_err(|e| (path.clone(), e))?;
        self.frames.push((f.time, name));
        self.frame_index += 1;
        // The first multiple of the interval after this frame, computed rather than
        // counted up to: an interval below the time's rounding would never get there.
        let now = f.time + 1e-12;
        let next = ((now / interval).floor() + 1.0) * interval;
        self.next_frame = if next > now { next } else { now.next_up() };
        self.write_collection()
    }

    /// Rewrites `frames.pvd` with the frames written so far.
    fn write_collection(&self) -> Result<(), (PathBuf, io::Error)> {
        let mut pvd = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
        );
        for (t, n) in &self.frames {
            let _ = writeln!(
                pvd,
                "<DataSet timestep=\"{t:.9e}\" part=\"0\" file=\"{n}\"/>"
            );
        }
        pvd.push_str("</Collection>\n</VTKFile>\n");
        let path = self.config.dir.join("frames.pvd");
        write_atomic(&path, pvd.as_bytes()).map_err(|e| (path, e))
    }
}

/// A CSV field, quoted when it holds a comma, a quote or a line break (RFC 4180).
fn quote(field: &str) -> String {
    if field.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_string()
    }
}

/// Fields joined by commas, ending in a line break.
fn csv_line(fields: impl Iterator<Item = String>) -> String {
    let mut line = fields.collect::<Vec<_>>().join(",");
    line.push('\n');
    line
}

/// Reopens a resumed run's `series.csv`: the header must match, the first `rows` rows are
/// kept, and anything written after them (by a run that went on past the checkpoint) is
/// dropped. Returns the file, positioned for appending.
fn resume_csv(path: &Path, header: &str, rows: u64) -> io::Result<BufWriter<File>> {
    let text = fs::read_to_string(path)?;
    if !text.starts_with(header) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            "the existing series.csv has other columns than this scene; resume into another folder",
        ));
    }
    let mut end = header.len();
    for k in 0..rows {
        match text[end..].find('\n') {
            Some(i) => end += i + 1,
            None => {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidData,
                    format!(
                        "the existing series.csv has {k} complete rows, the checkpoint was made after {rows}; resume into another folder"
                    ),
                ));
            }
        }
    }
    let file = fs::OpenOptions::new().write(true).open(path)?;
    file.set_len(end as u64)?;
    let mut w = BufWriter::new(file);
    w.seek(io::SeekFrom::End(0))?;
    Ok(w)
}

/// The frame as a VTK XML unstructured grid of vertex cells (format version 1.0, little
/// endian, 64-bit headers), every array binary and base64-encoded inline, full precision.
fn vtu<V: Vector>(f: &Frame<'_, V>) -> io::Result<Vec<u8>> {
    let n = f.positions.len();
    let xyz = |v: &[V]| -> Vec<u8> {
        v.iter()
            .flat_map(|p| (0..3).map(move |k| if k < V::DIM { p.get(k) } else { 0.0 }))
            .flat_map(f64::to_le_bytes)
            .collect()
    };
    let f64s =
        |v: &mut dyn Iterator<Item = f64>| -> Vec<u8> { v.flat_map(f64::to_le_bytes).collect() };
    let kind: Vec<u8> = (0..n)
        .map(|i| {
            if i < f.fluid {
                0i32
            } else if i < f.fluid + f.wall {
                1
            } else {
                2
            }
        })
        .flat_map(i32::to_le_bytes)
        .collect();
    let density = f64s(&mut (0..n).map(|i| f.density.get(i).copied().unwrap_or(0.0)));
    let surface: Vec<u8> = (0..n)
        .map(|i| u8::from(f.surface.get(i).copied().unwrap_or(false)))
        .collect();
    let pressure = f64s(&mut f.pressure.iter().copied());
    let ids: Vec<u8> = f
        .ids
        .iter()
        .copied()
        .chain((f.fluid..n).map(|i| (i - f.fluid + f.fluid_at_build) as u32))
        .flat_map(u32::to_le_bytes)
        .collect();
    let connectivity: Vec<u8> = (0..n as i64).flat_map(i64::to_le_bytes).collect();
    let offsets: Vec<u8> = (1..=n as i64).flat_map(i64::to_le_bytes).collect();
    // VTK_VERTEX = 1.
    let types = vec![1u8; n];

    let mut out = String::with_capacity(n * 120 + 1024);
    let _ = write!(
        out,
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<!-- mps frame at t = {} s -->\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">\n<PointData>\n",
        f.time
    );
    array(&mut out, "Float64", "velocity", 3, &xyz(f.velocities));
    array(&mut out, "Float64", "pressure", 1, &pressure);
    array(&mut out, "Float64", "number_density", 1, &density);
    array(&mut out, "Int32", "kind", 1, &kind);
    array(&mut out, "UInt8", "free_surface", 1, &surface);
    array(&mut out, "UInt32", "id", 1, &ids);
    out.push_str("</PointData>\n<Points>\n");
    array(&mut out, "Float64", "positions", 3, &xyz(f.positions));
    out.push_str("</Points>\n<Cells>\n");
    array(&mut out, "Int64", "connectivity", 1, &connectivity);
    array(&mut out, "Int64", "offsets", 1, &offsets);
    array(&mut out, "UInt8", "types", 1, &types);
    out.push_str("</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    Ok(out.into_bytes())
}

/// One inline binary `DataArray`: the byte count as a 64-bit little-endian header, then
/// the data, base64-encoded together (VTK's layout for uncompressed inline data).
fn array(out: &mut String, kind: &str, name: &str, components: usize, data: &[u8]) {
    let _ = write!(
        out,
        "<DataArray type=\"{kind}\" Name=\"{name}\" NumberOfComponents=\"{components}\" format=\"binary\">"
    );
    let mut bytes = Vec::with_capacity(8 + data.len());
    bytes.extend_from_slice(&(data.len() as u64).to_le_bytes());
    bytes.extend_from_slice(data);
    base64(&bytes, out);
    out.push_str("</DataArray>\n");
}

/// Standard base64 (RFC 4648, with padding).
fn base64(bytes: &[u8], out: &mut String) {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    out.reserve(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let v = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[((v >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn base64_matches_rfc_4648_vectors() {
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            let mut out = String::new();
            super::base64(plain.as_bytes(), &mut out);
            assert_eq!(out, coded);
        }
    }
}
