//! H5MD 1.1 trajectory writer, with the layout of LAMMPS's `dump h5md`,
//! plus an XDMF sidecar so that ParaView opens the series directly.
//!
//! Layout of a file (`N` atoms, `D` = 2 or 3, `F` frames; `<g>` is the
//! particle group name given to [`H5mdWriter::create`]):
//! ```text
//! /h5md                        +version = [1, 1]
//!      /author                 +name
//!      /creator                +name = "talus", +version
//! /particles/<g>/box           +dimension = D, +boundary = ["periodic"|"none"; D]
//!                /edges        step, time, value [F][D]   (a [D] dataset if the box is fixed)
//!                /offset       step, time, value [F][D]   (box origin `lo`; talus extension)
//!               /position      step int64 [F], time float64 [F], value float64 [F][N][D]
//!               /velocity      step, time, value float64 [F][N][D]      (optional)
//!               /force         step, time, value float64 [F][N][D]      (optional)
//!               /image         step, time, value int32 [F][N][D]        (optional)
//!               /species       step, time, value int32 [F][N]
//!               /id            step, time, value int64 [F][N]
//!               /<extra>       step, time, value float64 [F][N], [F][N][D] or [F][N][3][3]
//! /xdmf/vertices               int64 [N][1]  (with the XDMF sidecar)
//!      /frame_<k>/...          virtual datasets of frame k's atoms
//! ```
//! Atoms are stored in the order given (the engine sorts them by tag).
//! `value` datasets carry a `unit` attribute where a unit applies, and so
//! does `position/time`. Every element shares the one `step` and `time`
//! dataset of `position` through hard links, as H5MD requires for `box` and
//! `image`. All time-dependent datasets are chunked and extendible along
//! the frame axis (chunks of one frame and at most [`CHUNK_ATOMS`] atoms).
//!
//! # Crash safety and the valid frame count
//! [`H5mdWriter::append_frame`] extends and writes every `value` dataset
//! first, then `time`, then `step`, and only then flushes the file
//! (`H5Fflush`). After that flush it sets the particle group's attribute
//! [`FLUSHED_FRAMES`] to the number of frames on disk and flushes again.
//! The number of valid frames is the smallest of that attribute (when the
//! file has it) and the lengths of `position/step` and the `value` datasets
//! ([`H5mdReader::frame_count`]). HDF5 keeps a frame's
//! metadata in memory until the flush, so a kill between two flushes leaves
//! the file as the last flush wrote it; should metadata reach the disk
//! early (cache eviction, or a kill during the flush), the datasets of the
//! unflushed frame can be on disk in any order: some `value` one frame
//! longer than `step`, or `step` one frame longer than some `value`. The
//! reader counts only the frames that `step` and every `value` hold. The
//! extents alone do not prove that a frame's data chunks reached the disk
//! (an unflushed chunk reads as fill values); the attribute does, since it
//! is written only once the flush of the frame's data has returned. The file is created with HDF5's "no free-space reuse"
//! strategy, so the allocations of later frames never overwrite what a
//! flush wrote. Not covered: a kill in the middle of `H5Fflush` itself
//! (HDF5 1.10 has no journal) and a power loss (there is no `fsync`).
//!
//! While the writer has the file open, HDF5's file locking keeps other
//! processes (ParaView, h5py) from opening it unless they run with
//! `HDF5_USE_FILE_LOCKING=FALSE`; the frames they then see are the flushed
//! ones listed in the sidecar.
//!
//! The XDMF sidecar (see [`super::xdmf`]) holds about 0.3 kB per field and
//! frame and is rewritten after every frame; it reads the views of
//! `/xdmf/frame_<k>`, virtual datasets of each frame's atoms written with
//! the frame (a few kB of metadata each): for series of many thousands of
//! frames, set [`H5mdOptions::xdmf`] to false.
//!
//! # Restrictions
//! The number of atoms `N`, the dimension, the optional elements and the
//! extra fields are fixed by the first frame; a later frame with other
//! elements or more atoms is refused with an error (LAMMPS's `dump h5md`
//! refuses any change of the number of atoms). A later frame with fewer
//! atoms (atoms deleted) is padded to `N` rows, as H5MD marks particles
//! that do not exist: `id` -1, `species` 0, NaN in every float element,
//! image 0 ([`PAD_ID`]); readers skip the rows whose id is negative.
//! Steps and times must not decrease. An existing file is overwritten.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use hdf5::types::{FixedAscii, FixedUnicode, TypeDescriptor};
use hdf5::{Attribute, Dataset, Extent, File, Group, H5Type, Hyperslab, Location, SliceOrIndex};
use nalgebra::{Matrix3, Vector3};

use super::xdmf::{self, XdmfField, XdmfNumber, XdmfSeries};

/// H5MD version written to `/h5md/version`.
pub const H5MD_VERSION: [i32; 2] = [1, 1];

/// Version of H5MD's units module written to `/h5md/modules/units`.
pub const UNITS_MODULE_VERSION: [i32; 2] = [1, 0];

/// Largest number of atoms in one chunk of a `value` dataset.
pub const CHUNK_ATOMS: usize = 1 << 16;

/// Chunk length of the `step` and `time` datasets (frames).
const CHUNK_FRAMES: usize = 1024;

/// Raw-data chunk cache of each dataset opened by [`H5mdReader`] (bytes).
const READ_CACHE_BYTES: usize = 16 << 20;

/// Longest string attribute accepted (bytes).
const MAX_STRING: usize = 1024;

/// Attribute of `/particles/<group>`: the frames whose data a completed
/// `H5Fflush` wrote (u64). Readers count no frame beyond it; a file
/// without it (another writer) is counted by its extents alone.
pub const FLUSHED_FRAMES: &str = "talus_flushed_frames";

/// The `id` of a padding row: a particle that does not exist in a frame.
pub const PAD_ID: i64 = -1;

/// Element names that H5MD defines; extra fields may not use them.
const RESERVED: [&str; 9] = [
    "box", "position", "velocity", "force", "species", "image", "id", "mass", "charge",
];

/// Boundary condition of one box dimension, as H5MD names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Boundary {
    /// `periodic`.
    Periodic,
    /// `none`: open or walled.
    NonPeriodic,
}

impl Boundary {
    /// The H5MD string: `"periodic"` or `"none"`.
    pub fn h5md_name(self) -> &'static str {
        match self {
            Boundary::Periodic => "periodic",
            Boundary::NonPeriodic => "none",
        }
    }
}

/// The orthogonal box of one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameBox {
    /// Lower corner.
    pub lo: [f64; 3],
    /// Edge lengths (`hi - lo`).
    pub edges: [f64; 3],
    /// Boundary condition per dimension.
    pub boundary: [Boundary; 3],
}

/// Values of an extra per-atom field.
#[derive(Debug, Clone, Copy)]
pub enum ExtraData<'a> {
    /// One number per atom.
    Scalar(&'a [f64]),
    /// A vector per atom (stored with `dimension` components).
    Vector(&'a [Vector3<f64>]),
    /// A 3 x 3 tensor per atom (stored row-major as `[3][3]`).
    Tensor(&'a [Matrix3<f64>]),
}

impl ExtraData<'_> {
    fn len(&self) -> usize {
        match self {
            ExtraData::Scalar(v) => v.len(),
            ExtraData::Vector(v) => v.len(),
            ExtraData::Tensor(v) => v.len(),
        }
    }

    fn kind(&self) -> ExtraKind {
        match self {
            ExtraData::Scalar(_) => ExtraKind::Scalar,
            ExtraData::Vector(_) => ExtraKind::Vector,
            ExtraData::Tensor(_) => ExtraKind::Tensor,
        }
    }
}

/// A named extra per-atom field (rho, pressure, mu, stress ...).
#[derive(Debug, Clone, Copy)]
pub struct ExtraField<'a> {
    /// Element name under `/particles/<group>/`; must not contain `/`.
    pub name: &'a str,
    /// Unit string (`"kg m-3"`, `"Pa"`, `"s-1"`); empty for none.
    pub unit: &'a str,
    /// The values, one per atom.
    pub data: ExtraData<'a>,
}

/// One snapshot handed to [`H5mdWriter::append_frame`]; every per-atom
/// slice has one entry per atom, in the same order (sorted by tag).
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    /// Time step number.
    pub step: i64,
    /// Simulated time (the time step may vary, so it is not `step * dt`).
    pub time: f64,
    /// Spatial dimension, 2 or 3; vectors are stored with this many components.
    pub dimension: usize,
    /// The simulation box.
    pub sim_box: FrameBox,
    /// Atom tags.
    pub id: &'a [i64],
    /// Atom types.
    pub species: &'a [u32],
    /// Positions.
    pub position: &'a [Vector3<f64>],
    /// Velocities, if dumped.
    pub velocity: Option<&'a [Vector3<f64>]>,
    /// Forces, if dumped.
    pub force: Option<&'a [Vector3<f64>]>,
    /// Periodic image counts, if dumped.
    pub image: Option<&'a [[i32; 3]]>,
    /// Extra per-atom fields.
    pub extras: &'a [ExtraField<'a>],
}

/// Unit strings of the standard elements, and the unit system they belong
/// to (H5MD's units module).
#[derive(Debug, Clone, PartialEq)]
pub struct Units {
    /// `system` of `/h5md/modules/units` (`"SI"`); empty: no units module
    /// (and, by the callers' convention, no unit strings).
    pub system: String,
    /// Length (positions, box).
    pub length: String,
    /// Time.
    pub time: String,
    /// Velocity.
    pub velocity: String,
    /// Force.
    pub force: String,
}

impl Default for Units {
    /// SI: `m`, `s`, `m s-1`, `N`.
    fn default() -> Self {
        Units {
            system: "SI".to_string(),
            length: "m".to_string(),
            time: "s".to_string(),
            velocity: "m s-1".to_string(),
            force: "N".to_string(),
        }
    }
}

/// Settings of a writer.
#[derive(Debug, Clone, PartialEq)]
pub struct H5mdOptions {
    /// Written to `/h5md/author/name`.
    pub author: String,
    /// Units of the standard elements.
    pub units: Units,
    /// Store the box once (`edges` as a `[D]` dataset) and refuse frames
    /// whose box differs; otherwise `edges` is time-dependent.
    pub fixed_box: bool,
    /// Rewrite the XDMF sidecar (`<file>.xmf`) after every frame.
    pub xdmf: bool,
}

impl Default for H5mdOptions {
    fn default() -> Self {
        H5mdOptions {
            author: "unknown".to_string(),
            units: Units::default(),
            fixed_box: false,
            xdmf: true,
        }
    }
}

/// Kind of an extra field, part of the layout fixed by the first frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ExtraKind {
    Scalar,
    Vector,
    Tensor,
}

impl ExtraKind {
    /// Shape of one atom's value in a `dimension`-D run.
    fn per_atom(self, dimension: usize) -> Vec<usize> {
        match self {
            ExtraKind::Scalar => vec![],
            ExtraKind::Vector => vec![dimension],
            ExtraKind::Tensor => vec![3, 3],
        }
    }
}

/// The XDMF number type of the Rust type stored in a dataset.
fn xdmf_number<T: H5Type>() -> XdmfNumber {
    use hdf5::types::IntSize;
    match T::type_descriptor() {
        TypeDescriptor::Integer(IntSize::U4) => XdmfNumber::Int32,
        TypeDescriptor::Integer(_) => XdmfNumber::Int64,
        _ => XdmfNumber::Float64,
    }
}

/// What the first frame fixes and every later frame must repeat.
#[derive(Debug, Clone, PartialEq)]
struct Signature {
    n_atoms: usize,
    dimension: usize,
    velocity: bool,
    force: bool,
    image: bool,
    extras: Vec<(String, String, ExtraKind)>,
}

impl Signature {
    fn of(frame: &Frame) -> Self {
        Signature {
            n_atoms: frame.id.len(),
            dimension: frame.dimension,
            velocity: frame.velocity.is_some(),
            force: frame.force.is_some(),
            image: frame.image.is_some(),
            extras: frame
                .extras
                .iter()
                .map(|e| (e.name.to_string(), e.unit.to_string(), e.data.kind()))
                .collect(),
        }
    }
}

/// Datasets created by the first frame.
struct Layout {
    signature: Signature,
    /// The box of the first frame, when the box is stored once.
    fixed_box: Option<FrameBox>,
    step: Dataset,
    time: Dataset,
    position: Dataset,
    velocity: Option<Dataset>,
    force: Option<Dataset>,
    image: Option<Dataset>,
    species: Dataset,
    id: Dataset,
    /// `box/edges/value` and `box/offset/value` of a time-dependent box.
    box_values: Option<(Dataset, Dataset)>,
    extras: Vec<Dataset>,
    /// The group's [`FLUSHED_FRAMES`] attribute.
    flushed: Attribute,
    series: XdmfSeries,
}

/// Writes frames to an H5MD file (see the module documentation).
pub struct H5mdWriter {
    file: File,
    path: PathBuf,
    /// File name of `path`, as the XDMF sidecar refers to it.
    h5_name: String,
    group_name: String,
    options: H5mdOptions,
    layout: Option<Layout>,
    frames: usize,
    last: Option<(i64, f64)>,
    /// Set when an HDF5 call failed in the middle of a frame.
    failed: Option<String>,
}

impl H5mdWriter {
    /// Creates (or overwrites) `path` with the `/h5md` metadata and an empty
    /// `/particles/<group_name>`; datasets are created by the first frame.
    pub fn create(
        path: impl AsRef<Path>,
        group_name: &str,
        options: H5mdOptions,
    ) -> Result<Self, String> {
        let path = path.as_ref().to_path_buf();
        let ctx = |e: hdf5::Error| format!("H5MD dump '{}': {e}", path.display());
        check_name("particle group", group_name)?;
        let units = &options.units;
        let unit_texts = [
            ("the length unit", &units.length),
            ("the time unit", &units.time),
            ("the velocity unit", &units.velocity),
            ("the force unit", &units.force),
            ("the unit system", &units.system),
        ];
        let checked = check_text("the author", &options.author)
            .and_then(|()| (unit_texts.iter()).try_for_each(|(what, text)| check_unit(what, text)));
        checked.map_err(|e| format!("H5MD dump '{}': {e}", path.display()))?;
        let h5_name = h5_file_name(&path)?;
        if options.xdmf {
            let xmf = xdmf::sidecar_path(&path);
            if xmf == path {
                return Err(format!(
                    "H5MD dump '{}': the file name must not end in .xmf (the XDMF sidecar uses it)",
                    path.display()
                ));
            }
            if h5_name.contains(':') {
                return Err(format!(
                    "H5MD dump '{}': XDMF cannot refer to a file name containing ':'",
                    path.display()
                ));
            }
            remove_stale(&xmf)?;
        }
        let file = File::with_options()
            .with_fcpl(|p| p.file_space_strategy(hdf5::file::FileSpaceStrategy::None))
            .create(&path)
            .map_err(ctx)?;
        let h5md = file.create_group("h5md").map_err(ctx)?;
        h5md.new_attr::<i32>()
            .shape(2)
            .create("version")
            .and_then(|a| a.write(&H5MD_VERSION[..]))
            .map_err(ctx)?;
        let author = h5md.create_group("author").map_err(ctx)?;
        str_attr(&author, "name", &options.author).map_err(ctx)?;
        let creator = h5md.create_group("creator").map_err(ctx)?;
        str_attr(&creator, "name", "talus").map_err(ctx)?;
        str_attr(&creator, "version", env!("CARGO_PKG_VERSION")).map_err(ctx)?;
        if !units.system.is_empty() {
            // H5MD 1.1 units module 1.0: the unit attributes below are
            // strings of this system.
            let module = h5md
                .create_group("modules")
                .and_then(|m| m.create_group("units"))
                .map_err(ctx)?;
            module
                .new_attr::<i32>()
                .shape(2)
                .create("version")
                .and_then(|a| a.write(&UNITS_MODULE_VERSION[..]))
                .map_err(ctx)?;
            unit_attr(&module, "system", &units.system).map_err(ctx)?;
        }
        file.create_group("particles")
            .and_then(|p| p.create_group(group_name))
            .map_err(ctx)?;
        file.flush().map_err(ctx)?;
        Ok(H5mdWriter {
            file,
            path,
            h5_name,
            group_name: group_name.to_string(),
            options,
            layout: None,
            frames: 0,
            last: None,
            failed: None,
        })
    }

    /// Path of the HDF5 file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Path of the XDMF sidecar, if one is written.
    pub fn xdmf_path(&self) -> Option<PathBuf> {
        self.options.xdmf.then(|| xdmf::sidecar_path(&self.path))
    }

    /// Number of frames written and flushed.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Appends one frame, flushes the file, then rewrites the XDMF sidecar.
    /// The frame is checked completely before anything is written; an HDF5
    /// failure in the middle of a frame makes every later call fail too.
    pub fn append_frame(&mut self, frame: &Frame) -> Result<(), String> {
        if let Some(reason) = &self.failed {
            return Err(format!(
                "H5MD dump '{}': an earlier frame failed ({reason}); no more frames are written",
                self.path.display()
            ));
        }
        self.check_frame(frame)?;
        let n_file = self
            .layout
            .as_ref()
            .map_or(frame.id.len(), |l| l.signature.n_atoms);
        if frame.id.len() < n_file {
            let padded = Padded::new(frame, n_file);
            let extras = padded.extras(frame);
            return self.append_checked(&padded.frame(frame, &extras));
        }
        self.append_checked(frame)
    }

    /// [`Self::append_frame`] after the checks, with `N` atoms.
    fn append_checked(&mut self, frame: &Frame) -> Result<(), String> {
        let species = frame
            .species
            .iter()
            .map(|&s| i32::try_from(s))
            .collect::<Result<Vec<i32>, _>>()
            .map_err(|_| self.err("an atom type does not fit in a 32-bit integer"))?;
        if self.layout.is_none() {
            match self.create_layout(frame) {
                Ok(layout) => self.layout = Some(layout),
                Err(e) => return Err(self.fail(format!("cannot create the datasets: {e}"))),
            }
        }
        let n = self.frames;
        let written = self.layout.as_ref().map_or(Ok(()), |layout| {
            // The count goes out in a second flush, so that it never names
            // a frame whose data the first one has not written.
            write_frame(layout, frame, &species, n)
                .and_then(|()| self.write_views(layout, frame, n))
                .and_then(|()| self.file.flush())
                .and_then(|()| layout.flushed.write_scalar(&(n as u64 + 1)))
                .and_then(|()| self.file.flush())
        });
        if let Err(e) = written {
            let step = frame.step;
            return Err(self.fail(format!(
                "HDF5 error while writing frame {n} (step {step}): {e}"
            )));
        }
        self.frames += 1;
        self.last = Some((frame.step, frame.time));
        self.write_xdmf(frame)
    }

    /// Flushes and closes the file.
    pub fn close(self) -> Result<(), String> {
        let H5mdWriter {
            file, path, layout, ..
        } = self;
        drop(layout);
        file.flush()
            .and_then(|()| file.close())
            .map_err(|e| format!("H5MD dump '{}': {e}", path.display()))
    }

    fn err(&self, message: &str) -> String {
        format!("H5MD dump '{}': {message}", self.path.display())
    }

    /// Marks the writer as failed (the file may hold a partial frame) and
    /// returns the error message.
    fn fail(&mut self, reason: String) -> String {
        let message = self.err(&reason);
        self.failed = Some(reason);
        message
    }

    /// Every check that can refuse a frame, before any write.
    fn check_frame(&self, frame: &Frame) -> Result<(), String> {
        if frame.dimension != 2 && frame.dimension != 3 {
            return Err(self.err(&format!(
                "dimension must be 2 or 3, got {}",
                frame.dimension
            )));
        }
        if !frame.time.is_finite() {
            return Err(self.err(&format!("time {} is not finite", frame.time)));
        }
        let n = frame.id.len();
        if n == 0 && self.layout.is_none() {
            return Err(self.err("the dumped group has no atoms"));
        }
        let mut lengths = vec![
            ("species", frame.species.len()),
            ("position", frame.position.len()),
        ];
        lengths.extend(frame.velocity.map(|v| ("velocity", v.len())));
        lengths.extend(frame.force.map(|v| ("force", v.len())));
        lengths.extend(frame.image.map(|v| ("image", v.len())));
        lengths.extend(frame.extras.iter().map(|e| (e.name, e.data.len())));
        for (name, len) in lengths {
            if len != n {
                return Err(self.err(&format!("'{name}' has {len} values for {n} atoms")));
            }
        }
        for (i, extra) in frame.extras.iter().enumerate() {
            check_name("extra field", extra.name).map_err(|e| self.err(&e))?;
            check_unit(&format!("the unit of '{}'", extra.name), extra.unit)
                .map_err(|e| self.err(&e))?;
            if RESERVED.contains(&extra.name) {
                return Err(self.err(&format!(
                    "extra field '{}' clashes with the H5MD element of that name",
                    extra.name
                )));
            }
            if frame.extras[..i].iter().any(|o| o.name == extra.name) {
                return Err(self.err(&format!("extra field '{}' is given twice", extra.name)));
            }
        }
        if frame
            .sim_box
            .lo
            .iter()
            .chain(&frame.sim_box.edges)
            .any(|v| !v.is_finite())
        {
            return Err(self.err("the box is not finite"));
        }
        if let Some((step, time)) = self.last {
            if frame.step < step || frame.time < time {
                return Err(self.err(&format!(
                    "frames must not go back in time: step {} time {} follows step {step} time {time}",
                    frame.step, frame.time
                )));
            }
        }
        if let Some(layout) = &self.layout {
            check_same_layout(layout, frame).map_err(|e| self.err(&e))?;
        }
        Ok(())
    }

    /// Creates every dataset, shaped by the first frame.
    fn create_layout(&self, frame: &Frame) -> hdf5::Result<Layout> {
        let signature = Signature::of(frame);
        let (n, d) = (signature.n_atoms, signature.dimension);
        let units = &self.options.units;
        let base = format!("/particles/{}", self.group_name);
        let group = self.file.group(&base)?;
        let (step, time) = create_clock(&group, &units.time)?;
        let mut el = Elements {
            group: &group,
            base: &base,
            n_atoms: n,
            fields: Vec::new(),
        };
        let position = el.value::<f64>("position", &[d], &units.length)?;
        let velocity = signature
            .velocity
            .then(|| el.element::<f64>("velocity", &[d], &units.velocity))
            .transpose()?;
        let force = signature
            .force
            .then(|| el.element::<f64>("force", &[d], &units.force))
            .transpose()?;
        let image = signature
            .image
            .then(|| el.element::<i32>("image", &[d], ""))
            .transpose()?;
        let species = el.element::<i32>("species", &[], "")?;
        let id = el.element::<i64>("id", &[], "")?;
        let extras = frame
            .extras
            .iter()
            .map(|e| el.element::<f64>(e.name, &e.data.kind().per_atom(d), e.unit))
            .collect::<hdf5::Result<Vec<_>>>()?;
        let box_values = self.create_box(&el, frame, &units.length)?;
        if self.options.xdmf {
            let vertices: Vec<i64> = (0..n as i64).collect();
            (self.file.create_group(xdmf::XDMF_GROUP)?)
                .new_dataset::<i64>()
                .shape([n, 1])
                .create("vertices")?
                .write_raw(&vertices)?;
        }
        let flushed = group.new_attr::<u64>().create(FLUSHED_FRAMES)?;
        flushed.write_scalar(&0u64)?;
        Ok(Layout {
            fixed_box: self.options.fixed_box.then_some(frame.sim_box),
            step,
            time,
            position,
            velocity,
            force,
            image,
            species,
            id,
            box_values,
            extras,
            flushed,
            series: XdmfSeries {
                h5_name: self.h5_name.clone(),
                n_atoms: n,
                counts: Vec::new(),
                dimension: d,
                position: format!("{base}/position/value"),
                fields: el.fields,
                times: Vec::new(),
                steps: Vec::new(),
            },
            signature,
        })
    }

    /// The `box` group; returns the time-dependent `edges` and `offset`
    /// value datasets, or `None` when the box is stored once.
    fn create_box(
        &self,
        elements: &Elements,
        frame: &Frame,
        length: &str,
    ) -> hdf5::Result<Option<(Dataset, Dataset)>> {
        let d = frame.dimension;
        let sim_box = elements.group.create_group("box")?;
        sim_box
            .new_attr::<i32>()
            .create("dimension")?
            .write_scalar(&(d as i32))?;
        let names: Vec<&str> = frame.sim_box.boundary[..d]
            .iter()
            .map(|b| b.h5md_name())
            .collect();
        str_array_attr(&sim_box, "boundary", &names)?;
        if self.options.fixed_box {
            for (name, values) in [
                ("edges", &frame.sim_box.edges),
                ("offset", &frame.sim_box.lo),
            ] {
                let ds = sim_box.new_dataset::<f64>().shape(d).create(name)?;
                ds.write(&values[..d])?;
                unit_attr(&ds, "unit", length)?;
            }
            return Ok(None);
        }
        let edges = elements.box_element("edges", d, length)?;
        let offset = elements.box_element("offset", d, length)?;
        Ok(Some((edges, offset)))
    }

    /// The virtual datasets of frame `k` that the sidecar's grid reads
    /// ([`xdmf::frame_views`]): the frame's rows of the H5MD datasets, up
    /// to the first padding row.
    fn write_views(&self, layout: &Layout, frame: &Frame, k: usize) -> hdf5::Result<()> {
        if !self.options.xdmf {
            return Ok(());
        }
        let mut series = layout.series.clone();
        series.counts.truncate(k);
        series
            .counts
            .push(frame.id.iter().take_while(|&&id| id != PAD_ID).count());
        let group = self.file.create_group(&xdmf::frame_group(k))?;
        for view in xdmf::frame_views(&series, k) {
            let source = self.file.dataset(&view.source)?;
            let mut extents = source.shape();
            if view.role != xdmf::Role::Topology {
                // One frame more than written, so that the selection of
                // frame 0 of 1 is not taken for the whole growing dataset.
                extents[0] += 1;
            }
            let slab: Vec<SliceOrIndex> = (view.start.iter().zip(&view.count))
                .map(|(&start, &count)| SliceOrIndex::SliceCount {
                    start,
                    step: 1,
                    count,
                    block: 1,
                })
                .collect();
            (group.new_dataset_builder())
                .empty_as(&source.dtype()?.to_descriptor()?)
                .shape(view.shape.clone())
                .virtual_map(
                    ".",
                    &view.source,
                    extents,
                    Hyperslab::from(slab),
                    view.shape.clone(),
                    ..,
                )
                .create(view.name.as_str())?;
        }
        Ok(())
    }

    fn write_xdmf(&mut self, frame: &Frame) -> Result<(), String> {
        if !self.options.xdmf {
            return Ok(());
        }
        let xmf = xdmf::sidecar_path(&self.path);
        let Some(layout) = self.layout.as_mut() else {
            return Ok(());
        };
        layout.series.times.push(frame.time);
        layout.series.steps.push(frame.step);
        // Padding rows come after the frame's atoms: its views stop there.
        let atoms = frame.id.iter().take_while(|&&id| id != PAD_ID).count();
        layout.series.counts.push(atoms);
        xdmf::write_atomic(&xmf, &xdmf::render(&layout.series))
            .map_err(|e| format!("H5MD dump '{}': {e}", self.path.display()))
    }
}

/// Owned copies of a frame's per-atom data, padded to `n` rows (see the
/// module documentation, "Restrictions").
struct Padded {
    id: Vec<i64>,
    species: Vec<u32>,
    position: Vec<Vector3<f64>>,
    velocity: Option<Vec<Vector3<f64>>>,
    force: Option<Vec<Vector3<f64>>>,
    image: Option<Vec<[i32; 3]>>,
    extras: Vec<PaddedExtra>,
}

enum PaddedExtra {
    Scalar(Vec<f64>),
    Vector(Vec<Vector3<f64>>),
    Tensor(Vec<Matrix3<f64>>),
}

/// `values` followed by copies of `fill` up to `n` items.
fn pad<T: Copy>(values: &[T], n: usize, fill: T) -> Vec<T> {
    let mut out = values.to_vec();
    out.resize(n, fill);
    out
}

impl Padded {
    fn new(frame: &Frame, n: usize) -> Self {
        let nan = Vector3::repeat(f64::NAN);
        Padded {
            id: pad(frame.id, n, PAD_ID),
            species: pad(frame.species, n, 0),
            position: pad(frame.position, n, nan),
            velocity: frame.velocity.map(|v| pad(v, n, nan)),
            force: frame.force.map(|v| pad(v, n, nan)),
            image: frame.image.map(|v| pad(v, n, [0; 3])),
            extras: frame
                .extras
                .iter()
                .map(|e| match e.data {
                    ExtraData::Scalar(v) => PaddedExtra::Scalar(pad(v, n, f64::NAN)),
                    ExtraData::Vector(v) => PaddedExtra::Vector(pad(v, n, nan)),
                    ExtraData::Tensor(v) => {
                        PaddedExtra::Tensor(pad(v, n, Matrix3::repeat(f64::NAN)))
                    }
                })
                .collect(),
        }
    }

    /// The extra fields of `frame` over the padded data.
    fn extras<'a>(&'a self, frame: &Frame<'a>) -> Vec<ExtraField<'a>> {
        frame
            .extras
            .iter()
            .zip(&self.extras)
            .map(|(e, p)| ExtraField {
                data: match p {
                    PaddedExtra::Scalar(v) => ExtraData::Scalar(v),
                    PaddedExtra::Vector(v) => ExtraData::Vector(v),
                    PaddedExtra::Tensor(v) => ExtraData::Tensor(v),
                },
                ..*e
            })
            .collect()
    }

    /// `frame` with the padded data.
    fn frame<'a>(&'a self, frame: &Frame<'a>, extras: &'a [ExtraField<'a>]) -> Frame<'a> {
        Frame {
            id: &self.id,
            species: &self.species,
            position: &self.position,
            velocity: self.velocity.as_deref(),
            force: self.force.as_deref(),
            image: self.image.as_deref(),
            extras,
            ..*frame
        }
    }
}

/// `position/step` and `position/time`: the one clock of every element.
fn create_clock(group: &Group, time_unit: &str) -> hdf5::Result<(Dataset, Dataset)> {
    let position = group.create_group("position")?;
    let step = position
        .new_dataset::<i64>()
        .chunk(vec![CHUNK_FRAMES])
        .shape(vec![Extent::resizable(0)])
        .create("step")?;
    let time = position
        .new_dataset::<f64>()
        .chunk(vec![CHUNK_FRAMES])
        .shape(vec![Extent::resizable(0)])
        .create("time")?;
    if !time_unit.is_empty() {
        unit_attr(&time, "unit", time_unit)?;
    }
    Ok((step, time))
}

/// Creates the elements of one particle group, all sharing the `step` and
/// `time` datasets of `position`, and lists them for the XDMF sidecar.
struct Elements<'a> {
    group: &'a Group,
    base: &'a str,
    n_atoms: usize,
    fields: Vec<XdmfField>,
}

impl Elements<'_> {
    /// A new element group `name` with hard links to position's step and
    /// time, and its `value` dataset; also an attribute of the sidecar.
    fn element<T: H5Type>(
        &mut self,
        name: &str,
        per_atom: &[usize],
        unit: &str,
    ) -> hdf5::Result<Dataset> {
        let element = self.group.create_group(name)?;
        self.link_clock(&element)?;
        let ds = self.value::<T>(name, per_atom, unit)?;
        self.fields.push(XdmfField {
            name: name.to_string(),
            dataset: format!("{}/{name}/value", self.base),
            per_atom: per_atom.to_vec(),
            number: xdmf_number::<T>(),
        });
        Ok(ds)
    }

    fn link_clock(&self, element: &Group) -> hdf5::Result<()> {
        element.link_hard(&format!("{}/position/step", self.base), "step")?;
        element.link_hard(&format!("{}/position/time", self.base), "time")
    }

    /// `<name>/value` of shape `[0, N, per_atom...]`, extendible along
    /// frames. Its chunk cache holds two chunks, so that a tensor chunk,
    /// written one row at a time, is assembled in memory.
    fn value<T: H5Type>(
        &self,
        name: &str,
        per_atom: &[usize],
        unit: &str,
    ) -> hdf5::Result<Dataset> {
        let mut shape = vec![Extent::resizable(0), Extent::fixed(self.n_atoms)];
        shape.extend(per_atom.iter().map(|&c| Extent::fixed(c)));
        let mut chunk = vec![1, self.n_atoms.min(CHUNK_ATOMS)];
        chunk.extend_from_slice(per_atom);
        let chunk_bytes = chunk.iter().product::<usize>() * std::mem::size_of::<T>();
        let ds = self
            .group
            .group(name)?
            .new_dataset::<T>()
            .chunk(chunk)
            .shape(shape)
            .chunk_cache(521, 2 * chunk_bytes, 1.0)
            .create("value")?;
        if !unit.is_empty() {
            unit_attr(&ds, "unit", unit)?;
        }
        Ok(ds)
    }

    /// A time-dependent `box/<name>` element with `value` of shape `[0, D]`.
    fn box_element(&self, name: &str, d: usize, unit: &str) -> hdf5::Result<Dataset> {
        let element = self.group.create_group(&format!("box/{name}"))?;
        self.link_clock(&element)?;
        let ds = element
            .new_dataset::<f64>()
            .chunk(vec![CHUNK_FRAMES, d])
            .shape(vec![Extent::resizable(0), Extent::fixed(d)])
            .create("value")?;
        unit_attr(&ds, "unit", unit)?;
        Ok(ds)
    }
}

/// A later frame must have the first frame's shape (and box, if fixed).
fn check_same_layout(layout: &Layout, frame: &Frame) -> Result<(), String> {
    let first = &layout.signature;
    let now = Signature::of(frame);
    if now.n_atoms > first.n_atoms {
        return Err(format!(
            "the number of atoms grew from {} to {} at step {}; an H5MD dump holds at most \
             the atoms of its first frame (dump a group that does not gain atoms, or start a \
             new file)",
            first.n_atoms, now.n_atoms, frame.step
        ));
    }
    if now
        != (Signature {
            n_atoms: now.n_atoms,
            ..first.clone()
        })
    {
        return Err(format!(
            "the dumped fields changed at step {} (first frame: {}; this frame: {})",
            frame.step,
            describe(first),
            describe(&now)
        ));
    }
    if let Some(fixed) = layout.fixed_box {
        if fixed != frame.sim_box {
            return Err(format!(
                "the box changed at step {} but the dump stores a fixed box",
                frame.step
            ));
        }
    }
    Ok(())
}

fn describe(s: &Signature) -> String {
    let mut parts = vec![format!("{}-D", s.dimension)];
    for (on, name) in [
        (s.velocity, "velocity"),
        (s.force, "force"),
        (s.image, "image"),
    ] {
        if on {
            parts.push(name.to_string());
        }
    }
    parts.extend(s.extras.iter().map(|(n, u, k)| format!("{n} [{u}] {k:?}")));
    parts.join(", ")
}

/// Writes frame `n`: every `value`, then `time`, then `step` (see the
/// module documentation for why `step` comes last).
fn write_frame(layout: &Layout, frame: &Frame, species: &[i32], n: usize) -> hdf5::Result<()> {
    let d = frame.dimension;
    write_vectors(&layout.position, n, frame.position, d)?;
    if let (Some(ds), Some(v)) = (&layout.velocity, frame.velocity) {
        write_vectors(ds, n, v, d)?;
    }
    if let (Some(ds), Some(v)) = (&layout.force, frame.force) {
        write_vectors(ds, n, v, d)?;
    }
    if let (Some(ds), Some(image)) = (&layout.image, frame.image) {
        grow(ds, n)?;
        match d {
            2 => write_rows(ds, n, &rows::<i32, 2>(image.iter().copied()))?,
            _ => write_rows(ds, n, image)?,
        }
    }
    grow(&layout.species, n)?;
    layout.species.write_slice(species, (n, ..))?;
    grow(&layout.id, n)?;
    layout.id.write_slice(frame.id, (n, ..))?;
    for (ds, extra) in layout.extras.iter().zip(frame.extras) {
        match extra.data {
            ExtraData::Scalar(v) => {
                grow(ds, n)?;
                ds.write_slice(v, (n, ..))?;
            }
            ExtraData::Vector(v) => write_vectors(ds, n, v, d)?,
            ExtraData::Tensor(m) => write_tensors(ds, n, m)?,
        }
    }
    if let Some((edges, offset)) = &layout.box_values {
        for (ds, values) in [(edges, &frame.sim_box.edges), (offset, &frame.sim_box.lo)] {
            grow(ds, n)?;
            ds.write_slice(&values[..d], (n, ..))?;
        }
    }
    grow(&layout.time, n)?;
    layout.time.write_slice(&[frame.time][..], n..n + 1)?;
    grow(&layout.step, n)?;
    layout.step.write_slice(&[frame.step][..], n..n + 1)
}

/// Extends a `[frames, ...]` dataset to hold frame `n`.
fn grow(ds: &Dataset, n: usize) -> hdf5::Result<()> {
    let mut shape = ds.shape();
    shape[0] = n + 1;
    ds.resize(shape)
}

/// The first `C` components of each 3-component item.
fn rows<T: Copy + Default, const C: usize>(items: impl Iterator<Item = [T; 3]>) -> Vec<[T; C]> {
    items
        .map(|item| {
            let mut row = [T::default(); C];
            row.copy_from_slice(&item[..C]);
            row
        })
        .collect()
}

/// Writes `[N][C]` rows into frame `n` of a `[frames][N][C]` dataset.
fn write_rows<T: H5Type, const C: usize>(
    ds: &Dataset,
    n: usize,
    rows: &[[T; C]],
) -> hdf5::Result<()> {
    ds.write_slice::<_, T, _, _>(rows, (n, .., ..))
}

fn write_vectors(ds: &Dataset, n: usize, v: &[Vector3<f64>], d: usize) -> hdf5::Result<()> {
    grow(ds, n)?;
    let full = v.iter().map(|x| [x.x, x.y, x.z]);
    match d {
        2 => write_rows(ds, n, &rows::<f64, 2>(full)),
        _ => write_rows(ds, n, &rows::<f64, 3>(full)),
    }
}

/// Writes 3 x 3 tensors row by row into frame `n` of `[frames][N][3][3]`.
fn write_tensors(ds: &Dataset, n: usize, m: &[Matrix3<f64>]) -> hdf5::Result<()> {
    grow(ds, n)?;
    for r in 0..3 {
        let row: Vec<[f64; 3]> = m
            .iter()
            .map(|t| [t[(r, 0)], t[(r, 1)], t[(r, 2)]])
            .collect();
        ds.write_slice::<_, f64, _, _>(&row[..], (n, .., r, ..))?;
    }
    Ok(())
}

/// A scalar fixed-length UTF-8 string attribute of exactly the text's length.
fn str_attr(loc: &Location, name: &str, value: &str) -> hdf5::Result<()> {
    let text = fixed(value)?;
    loc.new_attr_builder()
        .empty_as(&TypeDescriptor::FixedUnicode(value.len().max(1)))
        .shape(())
        .create(name)?
        .write_scalar(&text)
}

/// A scalar fixed-length ASCII string attribute, as H5MD's units module
/// has its `unit` and `system` attributes (the text is ASCII, checked by
/// [`check_unit`]).
fn unit_attr(loc: &Location, name: &str, value: &str) -> hdf5::Result<()> {
    let text = FixedAscii::<MAX_STRING>::from_ascii(value.as_bytes())
        .map_err(|_| hdf5::Error::from(format!("unit '{value}' is not ASCII text")))?;
    loc.new_attr_builder()
        .empty_as(&TypeDescriptor::FixedAscii(value.len().max(1)))
        .shape(())
        .create(name)?
        .write_scalar(&text)
}

/// A unit string: ASCII text (H5MD's units module).
fn check_unit(what: &str, text: &str) -> Result<(), String> {
    check_text(what, text)?;
    if !text.is_ascii() {
        return Err(format!("{what} '{text}' must be ASCII text"));
    }
    Ok(())
}

/// A `[len]` array attribute of fixed-length strings.
fn str_array_attr(loc: &Location, name: &str, values: &[&str]) -> hdf5::Result<()> {
    let texts = values
        .iter()
        .map(|v| fixed(v))
        .collect::<hdf5::Result<Vec<_>>>()?;
    let width = values.iter().map(|v| v.len()).max().unwrap_or(1).max(1);
    loc.new_attr_builder()
        .empty_as(&TypeDescriptor::FixedUnicode(width))
        .shape(values.len())
        .create(name)?
        .write(&texts[..])
}

/// `value` as a fixed-size string (validated beforehand by `check_text`).
fn fixed(value: &str) -> hdf5::Result<FixedUnicode<MAX_STRING>> {
    FixedUnicode::<MAX_STRING>::from_str(value).map_err(|_| {
        hdf5::Error::from(format!(
            "string not storable: {}",
            check_text("string", value).err().unwrap_or_default()
        ))
    })
}

/// Text stored as an attribute: at most [`MAX_STRING`] bytes, no NUL.
fn check_text(what: &str, text: &str) -> Result<(), String> {
    if text.len() > MAX_STRING || text.contains('\0') {
        return Err(format!(
            "{what} must be at most {MAX_STRING} bytes long and contain no NUL character"
        ));
    }
    Ok(())
}

/// Group and element names: non-empty, no `/`, not `.` or `..`.
fn check_name(what: &str, name: &str) -> Result<(), String> {
    if name.is_empty() || name.contains(['/', '\0']) || name == "." || name == ".." {
        return Err(format!(
            "invalid {what} name '{name}': it must be non-empty and contain no '/'"
        ));
    }
    check_text(&format!("{what} name"), name)
}

/// The file name part of `path`, as the XDMF sidecar refers to it.
fn h5_file_name(path: &Path) -> Result<String, String> {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| format!("H5MD dump '{}': the path names no file", path.display()))
}

/// Removes the sidecar of an earlier run, which would describe other data.
fn remove_stale(xmf: &Path) -> Result<(), String> {
    match std::fs::remove_file(xmf) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(format!(
            "cannot remove the old XDMF file '{}': {e}",
            xmf.display()
        )),
        _ => Ok(()),
    }
}

/// The frames every time-dependent element of `group` holds: the smallest
/// of the length of `position/step` and the frame extent of each element's
/// `value` (also those under `box`). The writer extends `step` last, but a
/// run killed between two flushes can leave the metadata of its last,
/// unflushed frame on disk in any order (HDF5 evicts cached metadata
/// early), so `step` may be a frame longer than some `value`, or shorter.
fn complete_frames(group: &Group) -> hdf5::Result<usize> {
    let mut frames = group.dataset("position/step")?.shape()[0];
    for parent in [Some(group.clone()), group.group("box").ok()]
        .into_iter()
        .flatten()
    {
        for name in parent.member_names()? {
            let Ok(element) = parent.group(&name) else {
                continue;
            };
            if element.link_exists("step") && element.link_exists("value") {
                let shape = element.dataset("value")?.shape();
                frames = frames.min(shape.first().copied().unwrap_or(0));
            }
        }
    }
    Ok(frames)
}

/// The group's [`FLUSHED_FRAMES`] attribute, or no bound where the file
/// has none.
fn flushed_frames(group: &Group) -> hdf5::Result<usize> {
    if !group.attr_names()?.iter().any(|n| n == FLUSHED_FRAMES) {
        return Ok(usize::MAX);
    }
    let frames = group.attr(FLUSHED_FRAMES)?.read_scalar::<u64>()?;
    Ok(usize::try_from(frames).unwrap_or(usize::MAX))
}

/// Reads back files written by [`H5mdWriter`] (or any H5MD file with
/// time-dependent elements sharing `position`'s clock).
pub struct H5mdReader {
    group: Group,
    frames: usize,
    path: String,
}

impl H5mdReader {
    /// Opens `path` read-only at `/particles/<group_name>`.
    pub fn open(path: impl AsRef<Path>, group_name: &str) -> Result<Self, String> {
        let path = path.as_ref().display().to_string();
        let ctx = |e: hdf5::Error| format!("H5MD file '{path}': {e}");
        // A chunk cache large enough for a whole tensor chunk, which is
        // read one row at a time (see `read_frame`).
        let file = File::with_options()
            .with_fapl(|p| p.chunk_cache(521, READ_CACHE_BYTES, 1.0))
            .open(&path)
            .map_err(ctx)?;
        let group = file
            .group(&format!("particles/{group_name}"))
            .map_err(ctx)?;
        let frames = complete_frames(&group)
            .and_then(|frames| Ok(frames.min(flushed_frames(&group)?)))
            .map_err(ctx)?;
        Ok(H5mdReader {
            group,
            frames,
            path,
        })
    }

    /// Number of valid frames: those that `position/step` and every
    /// time-dependent `value` of the group hold (see [`complete_frames`]),
    /// and at most the group's [`FLUSHED_FRAMES`].
    pub fn frame_count(&self) -> usize {
        self.frames
    }

    /// Step of every valid frame.
    pub fn steps(&self) -> Result<Vec<i64>, String> {
        self.clock("position/step")
    }

    /// Time of every valid frame.
    pub fn times(&self) -> Result<Vec<f64>, String> {
        self.clock("position/time")
    }

    fn clock<T: H5Type>(&self, name: &str) -> Result<Vec<T>, String> {
        self.group
            .dataset(name)
            .and_then(|ds| ds.read_slice_1d::<T, _>(0..self.frames))
            .map(|a| a.into_iter().collect())
            .map_err(|e| format!("H5MD file '{}': {name}: {e}", self.path))
    }

    /// The `unit` attribute of `<element>/value`, if any.
    pub fn unit(&self, element: &str) -> Result<Option<String>, String> {
        let ds = self.dataset(element)?;
        if !ds
            .attr_names()
            .map_err(|e| self.error(element, e))?
            .iter()
            .any(|n| n == "unit")
        {
            return Ok(None);
        }
        let attr = ds.attr("unit").map_err(|e| self.error(element, e))?;
        // ASCII as the units module says; UTF-8 as older talus files have.
        (attr.read_scalar::<FixedAscii<MAX_STRING>>())
            .map(|s| s.as_str().to_string())
            .or_else(|_| {
                (attr.read_scalar::<FixedUnicode<MAX_STRING>>()).map(|s| s.as_str().to_string())
            })
            .map(Some)
            .map_err(|e| self.error(element, e))
    }

    /// Frame `frame` of `<element>/value` as floats: the per-frame shape
    /// (`[N]`, `[N, D]`, `[N, 3, 3]`) and the values in row-major order.
    pub fn read_f64(&self, element: &str, frame: usize) -> Result<(Vec<usize>, Vec<f64>), String> {
        self.read_frame(element, frame)
    }

    /// As [`H5mdReader::read_f64`], for integer elements (id, species, image).
    pub fn read_i64(&self, element: &str, frame: usize) -> Result<(Vec<usize>, Vec<i64>), String> {
        self.read_frame(element, frame)
    }

    /// Positions of frame `frame` as 3-vectors (z = 0 in a 2-D file).
    pub fn positions(&self, frame: usize) -> Result<Vec<Vector3<f64>>, String> {
        let (shape, values) = self.read_f64("position", frame)?;
        let d = shape.get(1).copied().unwrap_or(0);
        if d != 2 && d != 3 {
            return Err(format!(
                "H5MD file '{}': positions have {d} components",
                self.path
            ));
        }
        Ok(values
            .chunks_exact(d)
            .map(|c| Vector3::new(c[0], c[1], if d == 3 { c[2] } else { 0.0 }))
            .collect())
    }

    fn dataset(&self, element: &str) -> Result<Dataset, String> {
        self.group
            .dataset(&format!("{element}/value"))
            .map_err(|e| self.error(element, e))
    }

    fn error(&self, element: &str, e: hdf5::Error) -> String {
        format!("H5MD file '{}': element '{element}': {e}", self.path)
    }

    fn read_frame<T: H5Type + Copy>(
        &self,
        element: &str,
        frame: usize,
    ) -> Result<(Vec<usize>, Vec<T>), String> {
        if frame >= self.frames {
            return Err(format!(
                "H5MD file '{}': frame {frame} requested, the file has {} valid frames",
                self.path, self.frames
            ));
        }
        let ds = self.dataset(element)?;
        let shape = ds.shape();
        let per_frame = shape[1..].to_vec();
        let err = |e| self.error(element, e);
        let values: Vec<T> = match shape.len() {
            2 => ds
                .read_slice_1d::<T, _>((frame, ..))
                .map_err(err)?
                .into_iter()
                .collect(),
            3 => ds
                .read_slice_2d::<T, _>((frame, .., ..))
                .map_err(err)?
                .into_iter()
                .collect(),
            4 => {
                // [F][N][R][C]: read row r of every atom, then interleave.
                let (n, r_len, c_len) = (shape[1], shape[2], shape[3]);
                let mut out = Vec::with_capacity(n * r_len * c_len);
                let rows = (0..r_len)
                    .map(|r| ds.read_slice_2d::<T, _>((frame, .., r, ..)).map_err(err))
                    .collect::<Result<Vec<_>, _>>()?;
                for atom in 0..n {
                    for row in &rows {
                        out.extend((0..c_len).map(|c| row[[atom, c]]));
                    }
                }
                out
            }
            rank => {
                return Err(format!(
                    "H5MD file '{}': element '{element}' has rank {rank}, not 2 to 4",
                    self.path
                ))
            }
        };
        Ok((per_frame, values))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::xdmf::checks::{parse_with_python, serial};
    use std::io::BufRead as _;
    use std::process::{Command, Stdio};
    use std::sync::MutexGuard;

    const N: usize = 4;

    /// Deterministic per-frame data: every value is a small integer
    /// combination of the atom index `i` and frame index `f`, exactly
    /// representable, so read-back values compare with `==`.
    struct Data {
        id: Vec<i64>,
        species: Vec<u32>,
        x: Vec<Vector3<f64>>,
        v: Vec<Vector3<f64>>,
        force: Vec<Vector3<f64>>,
        image: Vec<[i32; 3]>,
        rho: Vec<f64>,
        stress: Vec<Matrix3<f64>>,
        f: usize,
    }

    impl Data {
        fn new(n: usize, f: usize) -> Self {
            let ff = f as f64;
            let idx = || (0..n).map(|i| i as f64);
            Data {
                id: (0..n as i64).map(|i| 3 * i + 1).collect(),
                species: (0..n as u32).map(|i| 1 + i % 2).collect(),
                x: idx()
                    .map(|i| Vector3::new(0.5 * i + 0.25 * ff, 2.0 * i, ff - i))
                    .collect(),
                v: idx().map(|i| Vector3::new(ff, i, -1.0)).collect(),
                force: idx().map(|i| Vector3::new(-i, 0.5, ff * 4.0)).collect(),
                image: (0..n as i32).map(|i| [i % 3 - 1, f as i32, -i]).collect(),
                rho: idx().map(|i| 1400.0 + i + ff).collect(),
                stress: idx()
                    .map(|i| {
                        Matrix3::from_fn(|r, c| {
                            10.0 * r as f64 + c as f64 + 100.0 * ff + 1000.0 * i
                        })
                    })
                    .collect(),
                f,
            }
        }

        fn extras(&self) -> [ExtraField<'_>; 2] {
            [
                ExtraField {
                    name: "rho",
                    unit: "kg m-3",
                    data: ExtraData::Scalar(&self.rho),
                },
                ExtraField {
                    name: "stress",
                    unit: "Pa",
                    data: ExtraData::Tensor(&self.stress),
                },
            ]
        }

        fn frame<'a>(&'a self, extras: &'a [ExtraField<'a>], dimension: usize) -> Frame<'a> {
            Frame {
                step: 10 * self.f as i64,
                time: 0.125 * (self.f * self.f) as f64,
                dimension,
                sim_box: FrameBox {
                    lo: [0.0, 0.0, -0.5],
                    edges: [1.0 + 0.25 * self.f as f64, 2.0, 3.0],
                    boundary: [
                        Boundary::Periodic,
                        Boundary::NonPeriodic,
                        Boundary::NonPeriodic,
                    ],
                },
                id: &self.id,
                species: &self.species,
                position: &self.x,
                velocity: Some(&self.v),
                force: Some(&self.force),
                image: Some(&self.image),
                extras,
            }
        }
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("talus-h5md-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("scratch dir");
        dir
    }

    fn options() -> H5mdOptions {
        H5mdOptions {
            author: "Test Author".to_string(),
            ..H5mdOptions::default()
        }
    }

    /// A dump `file` of `frames` frames in a fresh scratch folder `name`,
    /// with the lock that serialises the HDF5 tests: (lock, folder, file).
    fn written_dump(
        name: &str,
        file: &str,
        frames: usize,
        dimension: usize,
    ) -> (MutexGuard<'static, ()>, PathBuf, PathBuf) {
        let serial = serial();
        let dir = scratch(name);
        let path = dir.join(file);
        write_frames(&path, frames, dimension);
        (serial, dir, path)
    }

    fn write_frames(path: &Path, frames: usize, dimension: usize) {
        let mut w = H5mdWriter::create(path, "all", options()).expect("create");
        for f in 0..frames {
            let data = Data::new(N, f);
            let extras = data.extras();
            w.append_frame(&data.frame(&extras, dimension))
                .expect("append");
        }
        assert_eq!(w.frames(), frames);
        w.close().expect("close");
    }

    fn text_attr(loc: &Location, name: &str) -> String {
        loc.attr(name)
            .and_then(|a| a.read_scalar::<FixedUnicode<MAX_STRING>>())
            .expect("string attribute")
            .as_str()
            .to_string()
    }

    /// A `unit` or `system` attribute: fixed-length ASCII (units module).
    fn ascii_attr(loc: &Location, name: &str) -> String {
        let attr = loc.attr(name).expect("attribute");
        assert!(
            matches!(
                attr.dtype().and_then(|t| t.to_descriptor()),
                Ok(TypeDescriptor::FixedAscii(_))
            ),
            "{name} is not a fixed-length ASCII string"
        );
        (attr.read_scalar::<FixedAscii<MAX_STRING>>())
            .expect("ASCII attribute")
            .as_str()
            .to_string()
    }

    fn dtype(ds: &Dataset) -> String {
        ds.dtype()
            .and_then(|t| t.to_descriptor())
            .expect("dtype")
            .to_string()
    }

    /// Every dataset a sidecar points at exists with the declared shape
    /// (frame axis at least as long), and each hyperslab selects one
    /// frame inside it. Returns the parse, or None when python3 is missing.
    /// Parses the sidecar of `h5` and checks every data item against the
    /// file: it names a dataset of this file (a view) with the item's
    /// dimensions, whose values are the rows of the frame's atoms of the
    /// dataset it maps. `exact`: the sidecar lists every frame of the file.
    fn check_sidecar(h5: &Path, exact: bool) -> Option<crate::output::xdmf::checks::Parsed> {
        let text = std::fs::read_to_string(xdmf::sidecar_path(h5)).expect("sidecar exists");
        let parsed = parse_with_python(&text)?;
        assert_eq!(parsed.version, "3.0");
        let file = File::open(h5).expect("open h5");
        let name = h5.file_name().expect("name").to_string_lossy().into_owned();
        let frames = file
            .dataset("particles/all/position/step")
            .map(|d| d.shape()[0])
            .unwrap_or(parsed.frames);
        if exact {
            assert_eq!(parsed.frames, frames);
        }
        for item in &parsed.items {
            let (file_part, path) = item.target.split_once(":/").expect("file:/path");
            assert_eq!(file_part, name);
            assert!(
                path.starts_with(&format!("xdmf/frame_{}/", item.grid)),
                "{path}"
            );
            let ds = file.dataset(path).expect("referenced dataset exists");
            assert_eq!(ds.shape(), item.dims, "{path}");
            assert_eq!(item.dims[0], parsed.points[item.grid], "{path}");
            if path.ends_with("/position") {
                let (_, all) = read_rows(&file, "particles/all/position/value", item.grid);
                let view: Vec<f64> = ds.read_raw().expect("view reads");
                assert_eq!(view[..], all[..view.len()], "{path}");
            }
        }
        Some(parsed)
    }

    /// Frame `k` of a `[frames, rows, ...]` dataset, row-major.
    fn read_rows(file: &File, path: &str, k: usize) -> (Vec<usize>, Vec<f64>) {
        let ds = file.dataset(path).expect("dataset");
        let shape = ds.shape();
        let per_frame: usize = shape[1..].iter().product();
        let all: Vec<f64> = ds.read_raw().expect("read");
        (shape, all[k * per_frame..(k + 1) * per_frame].to_vec())
    }

    #[test]
    fn three_frames_read_back_with_layout_types_units_and_values() {
        let (_serial, dir, path) = written_dump("three", "dump.h5", 3, 3);
        let file = File::open(&path).expect("open");

        let h5md = file.group("h5md").expect("/h5md");
        let version: Vec<i32> = h5md
            .attr("version")
            .and_then(|a| a.read_raw())
            .expect("version");
        assert_eq!(version, [1, 1]);
        assert_eq!(
            text_attr(&h5md.group("author").expect("author"), "name"),
            "Test Author"
        );
        let creator = h5md.group("creator").expect("creator");
        assert_eq!(text_attr(&creator, "name"), "talus");
        assert_eq!(text_attr(&creator, "version"), env!("CARGO_PKG_VERSION"));
        let module = h5md.group("modules/units").expect("units module");
        let module_version: Vec<i32> = (module.attr("version"))
            .and_then(|a| a.read_raw())
            .expect("module version");
        assert_eq!(module_version, UNITS_MODULE_VERSION);
        assert_eq!(ascii_attr(&module, "system"), "SI");

        let g = file.group("particles/all").expect("group");
        let sim_box = g.group("box").expect("box");
        let dim: i32 = sim_box
            .attr("dimension")
            .and_then(|a| a.read_scalar())
            .expect("dim");
        assert_eq!(dim, 3);
        let boundary: Vec<FixedUnicode<MAX_STRING>> = sim_box
            .attr("boundary")
            .and_then(|a| a.read_raw())
            .expect("boundary");
        let boundary: Vec<&str> = boundary.iter().map(|b| b.as_str()).collect();
        assert_eq!(boundary, ["periodic", "none", "none"]);
        let edges = g.dataset("box/edges/value").expect("edges");
        assert_eq!(edges.shape(), [3, 3]);
        assert_eq!(
            edges.read_raw::<f64>().expect("edges"),
            [1.0, 2.0, 3.0, 1.25, 2.0, 3.0, 1.5, 2.0, 3.0]
        );
        let offset = g.dataset("box/offset/value").expect("offset");
        assert_eq!(
            offset.read_raw::<f64>().expect("offset")[6..],
            [0.0, 0.0, -0.5]
        );

        // Shapes, types and units of every element.
        let expect = [
            ("position", vec![3, N, 3], "float64", Some("m")),
            ("velocity", vec![3, N, 3], "float64", Some("m s-1")),
            ("force", vec![3, N, 3], "float64", Some("N")),
            ("image", vec![3, N, 3], "int32", None),
            ("species", vec![3, N], "int32", None),
            ("id", vec![3, N], "int64", None),
            ("rho", vec![3, N], "float64", Some("kg m-3")),
            ("stress", vec![3, N, 3, 3], "float64", Some("Pa")),
        ];
        for (name, shape, ty, unit) in &expect {
            let ds = g.dataset(&format!("{name}/value")).expect(name);
            assert_eq!(&ds.shape(), shape, "{name}");
            assert_eq!(dtype(&ds), *ty, "{name}");
            assert!(ds.is_chunked() && ds.is_resizable(), "{name}");
            let mut chunk = shape.clone();
            chunk[0] = 1;
            assert_eq!(ds.chunk(), Some(chunk), "{name}");
            let has_unit = ds
                .attr_names()
                .expect("attrs")
                .contains(&"unit".to_string());
            assert_eq!(has_unit, unit.is_some(), "{name}");
            if let Some(unit) = unit {
                assert_eq!(ascii_attr(&ds, "unit"), *unit, "{name}");
            }
            assert_eq!(
                dtype(&g.dataset(&format!("{name}/step")).expect("step")),
                "int64"
            );
            assert_eq!(
                dtype(&g.dataset(&format!("{name}/time")).expect("time")),
                "float64"
            );
        }
        // One clock shared by hard links: position, 7 other elements and
        // box/edges, box/offset = 10 links to the same step dataset.
        let step = g.dataset("position/step").expect("step");
        let info = step.loc_info().expect("info");
        assert_eq!(info.num_links, 10);
        let other = g
            .dataset("stress/step")
            .and_then(|d| d.loc_info())
            .expect("info");
        assert_eq!(other.token, info.token);
        assert_eq!(step.read_raw::<i64>().expect("steps"), [0, 10, 20]);
        let time = g.dataset("position/time").expect("time");
        assert_eq!(time.read_raw::<f64>().expect("times"), [0.0, 0.125, 0.5]);
        assert_eq!(ascii_attr(&time, "unit"), "s");

        // Values, including the row-major order of the (asymmetric) tensor.
        let stress = g
            .dataset("stress/value")
            .and_then(|d| d.read_raw::<f64>())
            .expect("stress");
        let x = g
            .dataset("position/value")
            .and_then(|d| d.read_raw::<f64>())
            .expect("x");
        for f in 0..3 {
            let data = Data::new(N, f);
            for i in 0..N {
                for c in 0..3 {
                    assert_eq!(x[(f * N + i) * 3 + c], data.x[i][c]);
                    for r in 0..3 {
                        let k = ((f * N + i) * 3 + r) * 3 + c;
                        assert_eq!(
                            stress[k],
                            10.0 * r as f64 + c as f64 + 100.0 * f as f64 + 1000.0 * i as f64
                        );
                    }
                }
            }
        }
        let ids = g
            .dataset("id/value")
            .and_then(|d| d.read_raw::<i64>())
            .expect("ids");
        assert_eq!(ids[2 * N..], [1, 4, 7, 10]);

        // The reader sees the same.
        let reader = H5mdReader::open(&path, "all").expect("reader");
        assert_eq!(reader.frame_count(), 3);
        assert_eq!(reader.steps().expect("steps"), [0, 10, 20]);
        assert_eq!(reader.times().expect("times"), [0.0, 0.125, 0.5]);
        assert_eq!(reader.unit("rho").expect("unit").as_deref(), Some("kg m-3"));
        assert_eq!(reader.unit("species").expect("unit"), None);
        let (shape, values) = reader.read_f64("stress", 2).expect("stress");
        assert_eq!(shape, [N, 3, 3]);
        let data = Data::new(N, 2);
        let expected: Vec<f64> = data
            .stress
            .iter()
            .flat_map(|m| (0..9).map(move |k| m[(k / 3, k % 3)]))
            .collect();
        assert_eq!(values, expected);
        let (shape, image) = reader.read_i64("image", 1).expect("image");
        assert_eq!(shape, [N, 3]);
        assert_eq!(image[..6], [-1, 1, 0, 0, 1, -1]);
        assert_eq!(reader.positions(1).expect("x"), Data::new(N, 1).x);
        let err = reader
            .read_f64("rho", 3)
            .expect_err("frame 3 does not exist");
        assert!(err.contains("3 valid frames"), "{err}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn sidecar_is_xml_and_points_into_the_file() {
        let (_serial, dir, path) = written_dump("xmf", "run.h5", 3, 3);
        let Some(parsed) = check_sidecar(&path, true) else {
            return;
        };
        assert_eq!(parsed.frames, 3);
        assert_eq!(parsed.times, [0.0, 0.125, 0.5]);
        let grid0: Vec<(&str, &str)> = parsed
            .attributes
            .iter()
            .filter(|a| a.0 == 0)
            .map(|a| (a.1.as_str(), a.2.as_str()))
            .collect();
        assert_eq!(
            grid0,
            [
                ("position", "Vector"),
                ("velocity", "Vector"),
                ("force", "Vector"),
                ("image", "Vector"),
                ("species", "Scalar"),
                ("id", "Scalar"),
                ("rho", "Scalar"),
                ("stress", "Tensor"),
            ]
        );
        // Topology, geometry, and position plus 7 attributes per frame.
        assert_eq!(parsed.items.len(), 3 * 10);
        assert!(parsed.geometry.iter().all(|g| g == "XYZ"));
        assert!(!dir.join("run.xmf.tmp").exists());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn two_dimensional_run_stores_two_components() {
        let (_serial, dir, path) = written_dump("2d", "flat.h5", 2, 2);
        let file = File::open(&path).expect("open");
        let g = file.group("particles/all").expect("group");
        for name in ["position", "velocity", "force", "image"] {
            assert_eq!(
                g.dataset(&format!("{name}/value")).expect(name).shape(),
                [2, N, 2]
            );
        }
        assert_eq!(
            g.dataset("stress/value").expect("stress").shape(),
            [2, N, 3, 3]
        );
        assert_eq!(g.dataset("box/edges/value").expect("edges").shape(), [2, 2]);
        let sim_box = g.group("box").expect("box");
        let dim: i32 = sim_box
            .attr("dimension")
            .and_then(|a| a.read_scalar())
            .expect("dim");
        assert_eq!(dim, 2);
        let reader = H5mdReader::open(&path, "all").expect("reader");
        let x = reader.positions(1).expect("positions");
        let data = Data::new(N, 1);
        for (got, want) in x.iter().zip(&data.x) {
            assert_eq!(*got, Vector3::new(want.x, want.y, 0.0));
        }
        if let Some(parsed) = check_sidecar(&path, true) {
            assert!(parsed.geometry.iter().all(|g| g == "XY"));
            assert_eq!(
                parsed.attribute_names(1),
                [
                    "position_x",
                    "position_y",
                    "velocity_x",
                    "velocity_y",
                    "force_x",
                    "force_y",
                    "image_x",
                    "image_y",
                    "species",
                    "id",
                    "rho",
                    "stress"
                ]
            );
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn bad_frames_are_refused_without_damaging_the_file() {
        let _serial = serial();
        let dir = scratch("bad");
        let path = dir.join("bad.h5");
        let mut w = H5mdWriter::create(&path, "all", options()).expect("create");
        let d0 = Data::new(N, 0);
        let e0 = d0.extras();
        w.append_frame(&d0.frame(&e0, 3)).expect("first frame");
        let d1 = Data::new(N, 1);
        let e1 = d1.extras();
        let good = d1.frame(&e1, 3);

        let more = Data::new(N + 1, 1);
        let em = more.extras();
        let err = w.append_frame(&more.frame(&em, 3)).expect_err("atom count");
        assert!(err.contains("number of atoms grew from 4 to 5"), "{err}");

        let err = w
            .append_frame(&Frame {
                extras: &e1[..1],
                ..good
            })
            .expect_err("fields");
        assert!(err.contains("dumped fields changed"), "{err}");
        let err = w
            .append_frame(&Frame {
                velocity: None,
                ..good
            })
            .expect_err("fields");
        assert!(err.contains("dumped fields changed"), "{err}");
        let err = w
            .append_frame(&Frame {
                velocity: Some(&d1.v[..2]),
                ..good
            })
            .expect_err("len");
        assert!(err.contains("'velocity' has 2 values for 4 atoms"), "{err}");
        let err = w
            .append_frame(&Frame { step: -1, ..good })
            .expect_err("step back");
        assert!(err.contains("must not go back"), "{err}");
        let err = w
            .append_frame(&Frame {
                time: f64::NAN,
                ..good
            })
            .expect_err("nan time");
        assert!(err.contains("not finite"), "{err}");
        let err = w
            .append_frame(&Frame {
                dimension: 4,
                ..good
            })
            .expect_err("dimension");
        assert!(err.contains("dimension must be 2 or 3"), "{err}");
        let twice = [e1[0], e1[0]];
        let err = w
            .append_frame(&Frame {
                extras: &twice,
                ..good
            })
            .expect_err("twice");
        assert!(err.contains("given twice"), "{err}");
        let reserved = [ExtraField {
            name: "velocity",
            ..e1[0]
        }];
        let err = w
            .append_frame(&Frame {
                extras: &reserved,
                ..good
            })
            .expect_err("reserved");
        assert!(err.contains("clashes"), "{err}");
        let slash = [ExtraField {
            name: "a/b",
            ..e1[0]
        }];
        let err = w
            .append_frame(&Frame {
                extras: &slash,
                ..good
            })
            .expect_err("slash");
        assert!(err.contains("invalid extra field name"), "{err}");
        let big_type = [u32::MAX; N];
        let err = w
            .append_frame(&Frame {
                species: &big_type,
                ..good
            })
            .expect_err("type");
        assert!(err.contains("32-bit"), "{err}");

        let long = "u".repeat(MAX_STRING + 1);
        let bad_unit = [ExtraField {
            unit: &long,
            ..e1[0]
        }];
        let err = w
            .append_frame(&Frame {
                extras: &bad_unit,
                ..good
            })
            .expect_err("unit");
        assert!(
            err.contains("the unit of 'rho' must be at most 1024 bytes"),
            "{err}"
        );
        // None of the refused frames left a trace; the good one goes in.
        assert_eq!(w.frames(), 1);
        w.append_frame(&good).expect("good frame");
        w.close().expect("close");
        let reader = H5mdReader::open(&path, "all").expect("reader");
        assert_eq!(reader.frame_count(), 2);
        let file = File::open(&path).expect("open");
        assert_eq!(
            file.dataset("particles/all/rho/value")
                .expect("rho")
                .shape(),
            [2, N]
        );
        check_sidecar(&path, true);

        let author = H5mdOptions {
            author: long.clone(),
            ..options()
        };
        let err = H5mdWriter::create(dir.join("x.h5"), "all", author)
            .err()
            .expect("author");
        assert!(err.contains("the author must be at most"), "{err}");
        let err = H5mdWriter::create(dir.join("x.h5"), "a/b", options())
            .err()
            .expect("group");
        assert!(err.contains("invalid particle group name"), "{err}");
        let err = H5mdWriter::create(dir.join("x.xmf"), "all", options())
            .err()
            .expect("xmf");
        assert!(err.contains("must not end in .xmf"), "{err}");
        let err = H5mdWriter::create(dir.join("a:b.h5"), "all", options())
            .err()
            .expect(":");
        assert!(err.contains("containing ':'"), "{err}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn fewer_atoms_are_padded_with_absent_particles() {
        let _serial = serial();
        let dir = scratch("pad");
        let path = dir.join("pad.h5");
        let mut w = H5mdWriter::create(&path, "all", options()).expect("create");
        let d0 = Data::new(N, 0);
        let e0 = d0.extras();
        w.append_frame(&d0.frame(&e0, 3)).expect("frame 0");
        let d1 = Data::new(N - 1, 1);
        let e1 = d1.extras();
        w.append_frame(&d1.frame(&e1, 3))
            .expect("frame 1, one atom fewer");
        let d2 = Data::new(0, 2);
        let e2 = d2.extras();
        w.append_frame(&d2.frame(&e2, 3))
            .expect("frame 2, no atoms left");
        w.close().expect("close");
        let reader = H5mdReader::open(&path, "all").expect("reader");
        assert_eq!(reader.frame_count(), 3);
        assert_eq!(reader.read_i64("id", 2).expect("id").1, [PAD_ID; N]);
        let (_, id) = reader.read_i64("id", 1).expect("id");
        assert_eq!(id, [1, 4, 7, PAD_ID]);
        let x = reader.positions(1).expect("positions");
        assert_eq!(x[..N - 1], d1.x[..]);
        assert!(x[N - 1].iter().all(|c| c.is_nan()));
        let (_, rho) = reader.read_f64("rho", 1).expect("rho");
        assert_eq!(rho[..N - 1], d1.rho[..]);
        assert!(rho[N - 1].is_nan());
        let (_, stress) = reader.read_f64("stress", 1).expect("stress");
        assert!(stress[9 * (N - 1)..].iter().all(|c| c.is_nan()));
        let (_, species) = reader.read_i64("species", 1).expect("species");
        assert_eq!(species[N - 1], 0);
        // The sidecar's grids stop before the padding rows: N, N - 1 and 0
        // points, every slab of a grid selecting the frame's atoms only.
        let text = std::fs::read_to_string(xdmf::sidecar_path(&path)).expect("sidecar");
        let points: Vec<&str> = text
            .lines()
            .filter_map(|l| l.split("NumberOfElements=\"").nth(1))
            .map(|r| r.split('"').next().unwrap_or(""))
            .collect();
        assert_eq!(
            points,
            [N.to_string(), (N - 1).to_string(), "0".to_string()]
        );
        if let Some(parsed) = check_sidecar(&path, true) {
            assert_eq!(parsed.points, [N, N - 1, 0]);
            for item in &parsed.items {
                assert_eq!(item.dims[0], [N, N - 1, 0][item.grid], "{item:?}");
            }
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn fixed_box_is_stored_once_and_must_not_change() {
        let _serial = serial();
        let dir = scratch("fixed");
        let path = dir.join("fixed.h5");
        let opts = H5mdOptions {
            fixed_box: true,
            ..options()
        };
        let mut w = H5mdWriter::create(&path, "grains", opts).expect("create");
        let d0 = Data::new(N, 0);
        let e0 = d0.extras();
        let first = d0.frame(&e0, 3);
        w.append_frame(&first).expect("frame 0");
        let d1 = Data::new(N, 1);
        let e1 = d1.extras();
        let err = w.append_frame(&d1.frame(&e1, 3)).expect_err("box moved");
        assert!(err.contains("fixed box"), "{err}");
        w.append_frame(&Frame {
            sim_box: first.sim_box,
            ..d1.frame(&e1, 3)
        })
        .expect("same box");
        w.close().expect("close");
        let file = File::open(&path).expect("open");
        let edges = file
            .dataset("particles/grains/box/edges")
            .expect("edges is a dataset");
        assert_eq!(edges.read_raw::<f64>().expect("edges"), [1.0, 2.0, 3.0]);
        assert_eq!(
            H5mdReader::open(&path, "grains")
                .expect("reader")
                .frame_count(),
            2
        );
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Resizes the datasets `names` of group `all` in `path` to `frames`
    /// frames, as a kill can leave them.
    fn set_frame_count(path: &Path, names: &[&str], frames: usize) {
        let file = File::open_rw(path).expect("open rw");
        for name in names {
            let ds = file.dataset(&format!("particles/all/{name}")).expect(name);
            let mut shape = ds.shape();
            shape[0] = frames;
            ds.resize(shape).expect("resize");
        }
    }

    /// Sets the [`FLUSHED_FRAMES`] attribute of group `all` to `frames`,
    /// or deletes it (`None`), as in a file of another H5MD writer: the
    /// reader then counts by extents.
    fn set_flushed_frames(path: &Path, frames: Option<u64>) {
        let file = File::open_rw(path).expect("open rw");
        let group = file.group("particles/all").expect("group");
        match frames {
            Some(n) => group
                .attr(FLUSHED_FRAMES)
                .and_then(|a| a.write_scalar(&n))
                .expect("write attribute"),
            None => group.delete_attr(FLUSHED_FRAMES).expect("delete attribute"),
        }
    }

    #[test]
    fn flushed_frame_count_bounds_the_valid_frames() {
        let (_serial, dir, path) = written_dump("flushed", "flushed.h5", 3, 3);
        {
            let file = File::open(&path).expect("open");
            let group = file.group("particles/all").expect("group");
            assert_eq!(flushed_frames(&group).expect("attribute"), 3);
        }
        // Simulate a kill after frame 2's extents reached the disk but
        // before the flush of its data returned: every extent says 3
        // frames, the attribute still 2.
        set_flushed_frames(&path, Some(2));
        let reader = H5mdReader::open(&path, "all").expect("reader");
        assert_eq!(reader.frame_count(), 2);
        assert_eq!(reader.steps().expect("steps").len(), 2);
        assert!(reader.read_f64("rho", 2).is_err());
        drop(reader);
        // Without the attribute the same file has its 3 frames.
        set_flushed_frames(&path, None);
        let reader = H5mdReader::open(&path, "all").expect("reader");
        assert_eq!(reader.frame_count(), 3);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn half_written_frame_is_not_counted() {
        let (_serial, dir, path) = written_dump("half", "half.h5", 2, 3);
        set_flushed_frames(&path, None);
        // Simulate a kill after the value datasets of frame 2 were extended
        // and written but before `step`: grow two of them by one frame.
        set_frame_count(&path, &["position/value", "rho/value", "position/time"], 3);
        let reader = H5mdReader::open(&path, "all").expect("reader");
        assert_eq!(reader.frame_count(), 2);
        assert_eq!(reader.times().expect("times"), [0.0, 0.125]);
        assert!(reader.read_f64("position", 2).is_err());
        assert_eq!(reader.positions(1).expect("frame 1"), Data::new(N, 1).x);
        // The sidecar was written for 2 frames and still points inside.
        if let Some(parsed) = check_sidecar(&path, false) {
            assert_eq!(parsed.frames, 2);
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn frame_missing_from_one_value_is_not_counted() {
        let (_serial, dir, path) = written_dump("short", "short.h5", 3, 3);
        set_flushed_frames(&path, None);
        // Simulate a kill after the metadata of `step` for frame 2 reached
        // the disk but that of one `value` did not (HDF5 evicts cached
        // metadata in any order): shrink `rho/value` back to two frames.
        set_frame_count(&path, &["rho/value"], 2);
        let reader = H5mdReader::open(&path, "all").expect("reader");
        assert_eq!(reader.frame_count(), 2);
        assert_eq!(reader.steps().expect("steps").len(), 2);
        assert!(reader.read_f64("rho", 2).is_err());
        assert!(reader.read_f64("position", 2).is_err());
        assert!(reader.read_f64("rho", 1).is_ok());
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Environment variable that turns `crash_writer_child` into a writer.
    const CHILD_VAR: &str = "TALUS_H5MD_CRASH_CHILD";
    /// Atoms in the crash test: large enough that a kill usually lands in
    /// the middle of a frame rather than between frames.
    const CRASH_N: usize = 3000;

    /// Not a test by itself: run by `flushed_frames_survive_sigkill` in a
    /// child process, it writes frames until it is killed, printing the
    /// index of each frame once `append_frame` (and so the flush) returned.
    #[test]
    #[ignore = "helper process of flushed_frames_survive_sigkill"]
    fn crash_writer_child() {
        let Some(path) = std::env::var_os(CHILD_VAR) else {
            return;
        };
        close_inherited_files();
        let mut w = H5mdWriter::create(&path, "all", options()).expect("create");
        for f in 0.. {
            let data = Data::new(CRASH_N, f);
            let extras = data.extras();
            w.append_frame(&data.frame(&extras, 3)).expect("append");
            println!("flushed {f}");
        }
    }

    /// Closes the regular files this process inherited from the parent test
    /// process (other tests' HDF5 files, opened without `O_CLOEXEC`), so
    /// that their HDF5 locks do not live on in this child.
    fn close_inherited_files() {
        let Ok(dir) = std::fs::read_dir("/proc/self/fd") else {
            return;
        };
        let fds: Vec<i32> = dir
            .filter_map(|e| e.ok()?.file_name().to_str()?.parse().ok())
            .filter(|&fd| fd > 2)
            .collect();
        for fd in fds {
            let regular = std::fs::read_link(format!("/proc/self/fd/{fd}"))
                .and_then(std::fs::metadata)
                .is_ok_and(|m| m.is_file());
            if regular {
                // SAFETY: a regular file open at this point was inherited
                // across exec; nothing in this process owns the descriptor.
                drop(unsafe { <std::os::fd::OwnedFd as std::os::fd::FromRawFd>::from_raw_fd(fd) });
            }
        }
    }

    #[test]
    fn flushed_frames_survive_sigkill() {
        let _serial = serial();
        let dir = scratch("crash");
        let exe = std::env::current_exe().expect("test binary");
        let module = module_path!();
        let test = format!(
            "{}::crash_writer_child",
            module.split_once("::").map_or(module, |m| m.1)
        );
        // Kill after different numbers of frames to land at different
        // points of a frame.
        for (run, kill_after) in [3usize, 8, 13].into_iter().enumerate() {
            let path = dir.join(format!("crash{run}.h5"));
            let mut child = Command::new(&exe)
                .args([
                    "--exact",
                    &test,
                    "--ignored",
                    "--nocapture",
                    "--test-threads=1",
                ])
                .env(CHILD_VAR, &path)
                .stdout(Stdio::piped())
                .stderr(Stdio::null())
                .spawn()
                .expect("spawn writer child");
            let stdout = child.stdout.take().expect("stdout");
            let mut flushed = None;
            for line in std::io::BufReader::new(stdout).lines() {
                let line = line.expect("child output");
                if let Some(f) = line.strip_prefix("flushed ") {
                    let f: usize = f.trim().parse().expect("frame index");
                    flushed = Some(f);
                    if f >= kill_after {
                        child.kill().expect("SIGKILL");
                        break;
                    }
                }
            }
            child.wait().expect("reap child");
            let last = flushed.expect("the child reported flushed frames");
            assert!(last >= kill_after);

            let reader = H5mdReader::open(&path, "all").expect("file readable after SIGKILL");
            let count = reader.frame_count();
            // Frames 0..=last were flushed; the kill may have come after
            // later frames were flushed too, never fewer.
            assert!(
                count > last,
                "run {run}: {count} frames, {last} was flushed"
            );
            let steps = reader.steps().expect("steps");
            assert_eq!(steps, (0..count as i64).map(|f| 10 * f).collect::<Vec<_>>());
            for f in 0..count {
                let data = Data::new(CRASH_N, f);
                assert_eq!(reader.positions(f).expect("positions"), data.x, "frame {f}");
                assert_eq!(
                    reader.read_f64("rho", f).expect("rho").1,
                    data.rho,
                    "frame {f}"
                );
                let (_, stress) = reader.read_f64("stress", f).expect("stress");
                assert_eq!(
                    stress[9 * (CRASH_N - 1) + 5],
                    data.stress[CRASH_N - 1][(1, 2)]
                );
            }
            if let Some(parsed) = check_sidecar(&path, false) {
                // The sidecar is rewritten after the flush: it may lag by one.
                assert!(parsed.frames > last && parsed.frames <= count);
            }
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
