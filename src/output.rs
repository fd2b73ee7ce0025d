//! Output a user asked for: a CSV time series and ParaView particle frames.
//!
//! * `series.csv`: one row per step, a header naming every column with its unit (time,
//!   each obstacle's force components, each probe's values). Each row is written whole and
//!   flushed, so an interrupted run leaves a valid file of complete rows.
//! * `frame_NNNNNN.vtu` (VTK XML unstructured grid, one vertex per particle, written by
//!   the `vtkio` crate in binary, base64-encoded, full precision) every `frame_interval`
//!   seconds, and `frames.pvd`, the collection ParaView opens. Each file is written to a
//!   temporary name and renamed, so every file present is complete.

use crate::checkpoint::OutputProgress;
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
}

/// A particle snapshot handed to the frame writer.
pub(crate) struct Frame<'a, V: Vector> {
    pub time: f64,
    pub positions: &'a [V],
    pub velocities: &'a [V],
    pub pressure: &'a [f64],
    pub density: &'a [f64],
    pub surface: &'a [bool],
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
        while self.next_frame <= f.time + 1e-12 {
            self.next_frame += interval;
        }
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

/// The frame as a VTK XML unstructured grid of vertex cells, written by vtkio (binary
/// data, base64-encoded inline).
fn vtu<V: Vector>(f: &Frame<'_, V>) -> io::Result<Vec<u8>> {
    use vtkio::model::{
        Attribute, Attributes, ByteOrder, CellType, Cells, DataSet, UnstructuredGridPiece, Version,
        VertexNumbers, Vtk,
    };
    let n = f.positions.len();
    let xyz = |v: &[V]| -> Vec<f64> {
        v.iter()
            .flat_map(|p| (0..3).map(move |k| if k < V::DIM { p.get(k) } else { 0.0 }))
            .collect()
    };
    let kind: Vec<i32> = (0..n)
        .map(|i| {
            if i < f.fluid {
                0
            } else if i < f.fluid + f.wall {
                1
            } else {
                2
            }
        })
        .collect();
    let density: Vec<f64> = (0..n)
        .map(|i| f.density.get(i).copied().unwrap_or(0.0))
        .collect();
    let surface: Vec<u8> = (0..n)
        .map(|i| u8::from(f.surface.get(i).copied().unwrap_or(false)))
        .collect();
    let piece = UnstructuredGridPiece {
        points: xyz(f.positions).into(),
        cells: Cells {
            cell_verts: VertexNumbers::XML {
                connectivity: (0..n as u64).collect(),
                offsets: (1..=n as u64).collect(),
            },
            types: vec![CellType::Vertex; n],
        },
        data: Attributes {
            point: vec![
                Attribute::vectors("velocity").with_data(xyz(f.velocities)),
                Attribute::scalars("pressure", 1).with_data(f.pressure.to_vec()),
                Attribute::scalars("number_density", 1).with_data(density),
                Attribute::scalars("kind", 1).with_data(kind),
                Attribute::scalars("free_surface", 1).with_data(surface),
            ],
            cell: Vec::new(),
        },
    };
    let vtk = Vtk {
        version: Version::new((1, 0)),
        title: format!("mps frame at t = {} s", f.time),
        byte_order: ByteOrder::LittleEndian,
        file_path: None,
        data: DataSet::inline(piece),
    };
    let mut out = Vec::with_capacity(n * 64);
    vtk.write_xml(&mut out)
        .map_err(|e| io::Error::other(e.to_string()))?;
    Ok(out)
}
