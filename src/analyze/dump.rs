//! Reading what `talus analyze` needs from an H5MD dump: the frames'
//! clocks, positions split into the flow coordinate x and the up
//! coordinate (z in 3-D, y in 2-D), velocities, and the particle spacing.
//! Every failure is a diagnostic naming the file, the group or the frame.

use std::path::Path;

use nalgebra::{Matrix3, Vector3};

use super::options::{verb_error, FrameSel, Options, Verb};
use crate::analysis::spacing::median_nn_distance;
use crate::input::diagnostics::Diagnostic;

#[cfg(feature = "hdf5")]
type Reader = crate::output::h5md::H5mdReader;

/// Without HDF5 support no reader exists.
#[cfg(not(feature = "hdf5"))]
enum Reader {}

/// An open dump, positioned at one particle group.
pub struct Dump {
    reader: Reader,
    /// File name as given.
    pub path: String,
    /// The particle group read.
    pub group: String,
    /// Time of every complete frame.
    pub times: Vec<f64>,
    /// Step of every complete frame.
    pub steps: Vec<i64>,
    /// Components of the stored vectors (2 or 3).
    pub dimension: usize,
    verb: Verb,
}

/// Positions of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Coordinates {
    /// Along the flow (the first component).
    pub x: Vec<f64>,
    /// Up: the last component (z in 3-D, y in 2-D).
    pub up: Vec<f64>,
    /// The full positions (z = 0 in 2-D).
    pub points: Vec<Vector3<f64>>,
}

#[cfg(feature = "hdf5")]
fn groups_of(path: &Path) -> Result<Vec<String>, String> {
    crate::output::h5md_groups::particle_groups(path)
}

#[cfg(not(feature = "hdf5"))]
fn groups_of(_: &Path) -> Result<Vec<String>, String> {
    Err("this talus was built without HDF5 support (cargo feature hdf5)".to_string())
}

#[cfg(feature = "hdf5")]
fn open_reader(path: &str, group: &str) -> Result<(Reader, Vec<f64>, Vec<i64>), String> {
    let reader = Reader::open(path, group)?;
    let (times, steps) = (reader.times()?, reader.steps()?);
    Ok((reader, times, steps))
}

#[cfg(not(feature = "hdf5"))]
fn open_reader(_: &str, _: &str) -> Result<(Reader, Vec<f64>, Vec<i64>), String> {
    Err("this talus was built without HDF5 support (cargo feature hdf5)".to_string())
}

#[cfg(feature = "hdf5")]
fn read_values(r: &Reader, element: &str, frame: usize) -> Result<(Vec<usize>, Vec<f64>), String> {
    r.read_f64(element, frame)
}

#[cfg(not(feature = "hdf5"))]
fn read_values(r: &Reader, _: &str, _: usize) -> Result<(Vec<usize>, Vec<f64>), String> {
    match *r {}
}

/// The ids of `frame`, `None` when the dump has no `id` element.
#[cfg(feature = "hdf5")]
fn read_ids(r: &Reader, frame: usize) -> Option<Vec<i64>> {
    r.read_i64("id", frame).ok().map(|(_, ids)| ids)
}

#[cfg(not(feature = "hdf5"))]
fn read_ids(r: &Reader, _: usize) -> Option<Vec<i64>> {
    match *r {}
}

impl Dump {
    /// Opens `o.file` at group `o.group` (default: the only group of the
    /// file, else `all`).
    pub fn open(o: &Options) -> Result<Dump, Diagnostic> {
        let path = Path::new(&o.file);
        let e = |m: String| o.error(m);
        if !path.exists() {
            return Err(e(format!("cannot read '{}': no such file", o.file))
                .hint("give the path of an H5MD dump (written by dump ID GROUP h5md N FILE.h5)"));
        }
        if path.is_dir() {
            return Err(e(format!("'{}' is a directory, not a dump file", o.file)));
        }
        let groups = groups_of(path).map_err(e)?;
        let group = match &o.group {
            Some(g) if groups.contains(g) => g.clone(),
            Some(g) => {
                return Err(e(format!("'{}' has no particle group '{g}'", o.file))
                    .expected(format!("one of: {}", groups.join(", "))))
            }
            None if groups.len() == 1 => groups[0].clone(),
            None if groups.iter().any(|g| g == "all") => "all".to_string(),
            None => {
                return Err(e(format!(
                    "'{}' holds several particle groups and none is 'all'",
                    o.file
                ))
                .expected(format!("--group with one of: {}", groups.join(", "))))
            }
        };
        let (reader, times, steps) = open_reader(&o.file, &group).map_err(e)?;
        if times.is_empty() {
            return Err(e(format!("'{}' has no complete frame", o.file))
                .hint("the run may have been stopped before its first dump"));
        }
        let (shape, _) = read_values(&reader, "position", 0).map_err(e)?;
        let dimension = shape.get(1).copied().unwrap_or(0);
        if dimension != 2 && dimension != 3 {
            return Err(e(format!(
                "'{}': positions have {dimension} components, not 2 or 3",
                o.file
            )));
        }
        Ok(Dump {
            reader,
            path: o.file.clone(),
            group,
            times,
            steps,
            dimension,
            verb: o.verb,
        })
    }

    /// Number of complete frames.
    pub fn frames(&self) -> usize {
        self.times.len()
    }

    fn error(&self, message: String) -> Diagnostic {
        verb_error(self.verb, message)
    }

    /// The frame index `sel` names; an index past the end is an error.
    pub fn resolve(&self, sel: FrameSel) -> Result<usize, Diagnostic> {
        let last = self.frames() - 1;
        match sel {
            FrameSel::Last => Ok(last),
            FrameSel::Index(k) if k <= last => Ok(k),
            FrameSel::Index(k) => Err(self
                .error(format!(
                    "frame {k} is out of range: '{}' has {} frames",
                    self.path,
                    self.frames()
                ))
                .expected(format!("a frame from 0 to {last}, or last"))),
        }
    }

    /// The rows of `element` at `frame`, each of `width` values, without
    /// the padding rows; `shape_ok` checks the shape after the row count.
    fn rows(
        &self,
        element: &str,
        frame: usize,
        shape_ok: fn(&[usize]) -> bool,
        what: &str,
    ) -> Result<(usize, Vec<Vec<f64>>), Diagnostic> {
        let (shape, values) =
            read_values(&self.reader, element, frame).map_err(|m| self.error(m))?;
        if shape.len() < 2 || !shape_ok(&shape[1..]) {
            return Err(self.error(format!(
                "'{}': element '{element}' is not a list of {what} (shape {shape:?})",
                self.path
            )));
        }
        let width: usize = shape[1..].iter().product();
        // Rows with a negative id pad a frame written after atoms were
        // deleted (docs/commands/dump_h5md.md): they hold no particle.
        let ids = read_ids(&self.reader, frame);
        let rows = values
            .chunks_exact(width)
            .enumerate()
            .filter(|(k, _)| {
                ids.as_ref()
                    .is_none_or(|ids| ids.get(*k).is_none_or(|&id| id >= 0))
            })
            .map(|(_, c)| c.to_vec())
            .collect();
        Ok((shape[1], rows))
    }

    fn vectors(&self, element: &str, frame: usize) -> Result<Vec<Vector3<f64>>, Diagnostic> {
        let ok = |s: &[usize]| s.len() == 1 && (s[0] == 2 || s[0] == 3);
        let (d, rows) = self.rows(element, frame, ok, "2- or 3-vectors")?;
        Ok(rows
            .iter()
            .map(|c| Vector3::new(c[0], c[1], if d == 3 { c[2] } else { 0.0 }))
            .collect())
    }

    /// The stress tensors of `frame` (element `stress`, 3 x 3 per particle,
    /// row-major); an error names the missing element.
    pub fn tensors(&self, frame: usize) -> Result<Vec<Matrix3<f64>>, Diagnostic> {
        let ok = |s: &[usize]| s == [3, 3];
        let (_, rows) = self
            .rows("stress", frame, ok, "3 x 3 tensors")
            .map_err(|e| {
                e.hint("the dump must hold stresses: dump ... h5md N FILE position stress")
            })?;
        Ok(rows.iter().map(|c| Matrix3::from_row_slice(c)).collect())
    }

    /// Positions of `frame`.
    pub fn coordinates(&self, frame: usize) -> Result<Coordinates, Diagnostic> {
        let points = self.vectors("position", frame)?;
        let up = self.dimension - 1;
        Ok(Coordinates {
            x: points.iter().map(|p| p.x).collect(),
            up: points.iter().map(|p| p[up]).collect(),
            points,
        })
    }

    /// Velocities of `frame`; an error names the missing element.
    pub fn velocities(&self, frame: usize) -> Result<Vec<Vector3<f64>>, Diagnostic> {
        self.vectors("velocity", frame).map_err(|e| {
            e.hint("the dump must hold velocities: dump ... h5md N FILE position velocity")
        })
    }

    /// Rows of particles across the width in frame 0: the number of
    /// occupied bins of width `w` along y in a 3-D dump, 1 in 2-D.
    pub fn rows_across(&self, w: f64) -> Result<usize, Diagnostic> {
        if self.dimension == 2 {
            return Ok(1);
        }
        let first = self.coordinates(0)?;
        let bins = crate::analysis::binning::Bins::new(0.0, w).map_err(|m| self.error(m))?;
        let ys = first.points.iter().map(|p| p.y);
        Ok(crate::analysis::binning::histogram(&bins, ys).len().max(1))
    }

    /// The particle spacing: `o.dx`, or the median nearest-neighbour
    /// distance in frame 0 (the lattice the run started from).
    pub fn spacing(&self, o: &Options) -> Result<f64, Diagnostic> {
        if let Some(dx) = o.dx {
            return Ok(dx);
        }
        let first = self.coordinates(0)?;
        median_nn_distance(&first.points).ok_or_else(|| {
            self.error(format!(
                "cannot estimate the particle spacing from frame 0 of '{}' ({} particles)",
                self.path,
                first.points.len()
            ))
            .hint("give it with --dx D (m)")
        })
    }
}
