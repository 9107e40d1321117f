//! XDMF 3 sidecar of an H5MD dump: a small XML file that tells ParaView
//! and meshio (`meshio.xdmf.TimeSeriesReader`) how to read the particle
//! datasets of the `.h5` file as a time series of point clouds.
//!
//! The file holds one temporal collection; each frame is a `Uniform` grid
//! with `Polyvertex` topology (one vertex per atom of the frame). Every
//! data item is a whole HDF5 dataset, as meshio reads them (it reads no
//! hyperslabs): the *views* of a frame, virtual datasets (HDF5 1.10) in
//! `/xdmf/frame_<k>` that map the frame's rows of the `[frames, atoms,
//! ...]` H5MD datasets, so nothing is copied ([`frame_views`]; the H5MD
//! writer creates them). A frame with fewer atoms than rows (atoms deleted)
//! maps only its atoms, so the padding rows are invisible. Presentation of
//! a per-atom field:
//! - no component axis: `Scalar`;
//! - 3 components: `Vector`;
//! - 3 x 3 components: `Tensor` (row-major, as H5MD stores it);
//! - any other shape (2-D vectors of a 2-D run): one `Scalar` per component,
//!   named `<field>_x`, `<field>_y`, ... (ParaView does not read 2-component
//!   XDMF vectors reliably).
//!
//! The positions are also a `Vector` attribute `position`: meshio takes the
//! geometry of the first grid only and reads the attributes frame by frame.
//!
//! The sidecar is rewritten after every frame through a temporary file and a
//! rename ([`write_atomic`]), so a reader never sees a half-written file.
//! This module is pure text generation and does not need HDF5.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Group of the HDF5 file that holds the vertex list and the views.
pub const XDMF_GROUP: &str = "/xdmf";

/// Number type of a dataset, in XDMF's terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum XdmfNumber {
    /// 64-bit float.
    Float64,
    /// 32-bit signed integer.
    Int32,
    /// 64-bit signed integer.
    Int64,
}

impl XdmfNumber {
    /// The `DataType` and `Precision` attributes of a data item (XDMF 3).
    fn attributes(self) -> &'static str {
        match self {
            XdmfNumber::Float64 => r#"DataType="Float" Precision="8""#,
            XdmfNumber::Int32 => r#"DataType="Int" Precision="4""#,
            XdmfNumber::Int64 => r#"DataType="Int" Precision="8""#,
        }
    }
}

/// A per-atom field stored in the HDF5 file as a dataset of shape
/// `[frames, atoms, per_atom...]`.
#[derive(Debug, Clone, PartialEq)]
pub struct XdmfField {
    /// Attribute name shown in ParaView.
    pub name: String,
    /// Absolute path of the dataset inside the HDF5 file.
    pub dataset: String,
    /// Shape of one atom's value: `[]` scalar, `[3]` vector, `[3, 3]` tensor.
    pub per_atom: Vec<usize>,
    /// Number type of the dataset.
    pub number: XdmfNumber,
}

/// Everything the sidecar describes: the file, the atoms and the frames.
#[derive(Debug, Clone, PartialEq)]
pub struct XdmfSeries {
    /// The HDF5 file as the `.xmf` refers to it (a path relative to the
    /// directory of the `.xmf`; normally just the file name).
    pub h5_name: String,
    /// Rows of the datasets (constant over the series).
    pub n_atoms: usize,
    /// Atoms of each frame (at most `n_atoms`): a frame with fewer atoms
    /// has padding rows after them, which its views leave out.
    pub counts: Vec<usize>,
    /// Dimension of the positions (2 or 3).
    pub dimension: usize,
    /// Dataset of the positions, shape `[frames, atoms, dimension]`.
    pub position: String,
    /// Per-atom fields shown as attributes.
    pub fields: Vec<XdmfField>,
    /// Simulated time of each frame.
    pub times: Vec<f64>,
    /// Time step number of each frame (used in the grid names).
    pub steps: Vec<i64>,
}

impl XdmfSeries {
    /// Atoms of `frame` (all rows when its count is not known).
    fn atoms_of(&self, frame: usize) -> usize {
        self.counts
            .get(frame)
            .map_or(self.n_atoms, |&c| c.min(self.n_atoms))
    }
}

/// Path of the vertex list `0, 1, ..., N - 1` (int64 `[N, 1]`), which the
/// H5MD writer stores once.
pub fn vertices_dataset() -> String {
    format!("{XDMF_GROUP}/vertices")
}

/// Group of the views of `frame`.
pub fn frame_group(frame: usize) -> String {
    format!("{XDMF_GROUP}/frame_{frame}")
}

/// What a view shows in its frame's grid.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Role {
    /// The vertex list of the `Polyvertex` topology.
    Topology,
    /// The positions.
    Geometry,
    /// A point attribute: its name and `Scalar`, `Vector` or `Tensor`.
    Attribute(String, &'static str),
}

/// A virtual dataset of one frame: the rows `start .. start + count` (per
/// axis) of `source`, `[frames, atoms, ...]`, stored with shape `shape`.
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    /// What the grid uses it for.
    pub role: Role,
    /// Its name in [`frame_group`].
    pub name: String,
    /// The H5MD dataset it maps.
    pub source: String,
    /// First index of the selection, per axis of `source`.
    pub start: Vec<usize>,
    /// Extent of the selection, per axis of `source`.
    pub count: Vec<usize>,
    /// Shape of the view: `count` without the frame axis and without a
    /// selected single component.
    pub shape: Vec<usize>,
    /// Number type.
    pub number: XdmfNumber,
}

/// The views of `frame`: topology, geometry, the positions again as an
/// attribute, then the fields (split into components where needed).
pub fn frame_views(series: &XdmfSeries, frame: usize) -> Vec<View> {
    let n = series.atoms_of(frame);
    let d = series.dimension;
    let mut views = vec![
        View {
            role: Role::Topology,
            name: "vertices".into(),
            source: vertices_dataset(),
            start: vec![0, 0],
            count: vec![n, 1],
            shape: vec![n, 1],
            number: XdmfNumber::Int64,
        },
        View {
            role: Role::Geometry,
            name: "position".into(),
            source: series.position.clone(),
            start: vec![frame, 0, 0],
            count: vec![1, n, d],
            shape: vec![n, d],
            number: XdmfNumber::Float64,
        },
    ];
    let whole = |per_atom: &[usize]| match per_atom {
        [] => Some("Scalar"),
        [3] => Some("Vector"),
        [3, 3] => Some("Tensor"),
        _ => None,
    };
    let position = XdmfField {
        name: "position".into(),
        dataset: series.position.clone(),
        per_atom: vec![d],
        number: XdmfNumber::Float64,
    };
    for (k, field) in std::iter::once(&position).chain(&series.fields).enumerate() {
        let mut start = vec![frame, 0];
        start.extend(std::iter::repeat_n(0, field.per_atom.len()));
        let mut count = vec![1, n];
        if let Some(kind) = whole(&field.per_atom) {
            count.extend_from_slice(&field.per_atom);
            let mut shape = vec![n];
            shape.extend_from_slice(&field.per_atom);
            views.push(View {
                role: Role::Attribute(field.name.clone(), kind),
                name: format!("field_{k}"),
                source: field.dataset.clone(),
                start,
                count,
                shape,
                number: field.number,
            });
            continue;
        }
        for component in components(&field.per_atom) {
            let suffix = component_suffix(&component);
            let mut start = vec![frame, 0];
            start.extend_from_slice(&component);
            let mut count = vec![1, n];
            count.extend(std::iter::repeat_n(1, component.len()));
            views.push(View {
                role: Role::Attribute(format!("{}_{suffix}", field.name), "Scalar"),
                name: format!("field_{k}_{suffix}"),
                source: field.dataset.clone(),
                start,
                count,
                shape: vec![n],
                number: field.number,
            });
        }
    }
    views
}

/// The sidecar of an HDF5 file: the same path with extension `.xmf`
/// (`dump.h5` -> `dump.xmf`).
pub fn sidecar_path(h5: &Path) -> PathBuf {
    h5.with_extension("xmf")
}

/// Writes `text` to `path` through `<path>.tmp` and a rename, so that the
/// file at `path` is always either the old or the new complete text. When
/// either fails (a full disk) the temporary file is removed.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), String> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let result = std::fs::write(&tmp, text)
        .map_err(|e| format!("cannot write XDMF file '{}': {e}", tmp.display()))
        .and_then(|()| {
            std::fs::rename(&tmp, path).map_err(|e| {
                format!(
                    "cannot rename '{}' to '{}': {e}",
                    tmp.display(),
                    path.display()
                )
            })
        });
    if result.is_err() {
        std::fs::remove_file(&tmp).ok();
    }
    result
}

/// Renders the whole sidecar: one grid per frame of `series`.
pub fn render(series: &XdmfSeries) -> String {
    let mut out = String::new();
    out.push_str("<?xml version=\"1.0\" ?>\n");
    out.push_str("<Xdmf Version=\"3.0\">\n <Domain>\n");
    out.push_str("  <Grid Name=\"talus\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
    let n_frames = series.times.len().min(series.steps.len());
    for frame in 0..n_frames {
        render_frame(&mut out, series, frame);
    }
    out.push_str("  </Grid>\n </Domain>\n</Xdmf>\n");
    out
}

/// One `Uniform` grid: time, topology, geometry and attributes of `frame`.
fn render_frame(out: &mut String, series: &XdmfSeries, frame: usize) {
    let n = series.atoms_of(frame);
    // `write!` into a String cannot fail.
    let _ = writeln!(
        out,
        "   <Grid Name=\"frame {frame} step {}\" GridType=\"Uniform\">",
        series.steps[frame]
    );
    let _ = writeln!(out, "    <Time Value=\"{:e}\"/>", series.times[frame]);
    let geometry = if series.dimension == 2 { "XY" } else { "XYZ" };
    for view in frame_views(series, frame) {
        let (open, close) = match &view.role {
            Role::Topology => (
                format!(
                    "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{n}\" NodesPerElement=\"1\">"
                ),
                "</Topology>",
            ),
            Role::Geometry => (
                format!("<Geometry GeometryType=\"{geometry}\">"),
                "</Geometry>",
            ),
            Role::Attribute(name, kind) => (
                format!(
                    "<Attribute Name=\"{}\" AttributeType=\"{kind}\" Center=\"Node\">",
                    escape(name)
                ),
                "</Attribute>",
            ),
        };
        let _ = writeln!(out, "    {open}");
        let _ = writeln!(
            out,
            "     <DataItem Dimensions=\"{}\" {} Format=\"HDF\">{}:{}/{}</DataItem>",
            join(&view.shape),
            view.number.attributes(),
            escape(&series.h5_name),
            frame_group(frame),
            view.name
        );
        let _ = writeln!(out, "    {close}");
    }
    out.push_str("   </Grid>\n");
}

/// Every index tuple of a per-atom shape, in row-major order.
fn components(shape: &[usize]) -> Vec<Vec<usize>> {
    let mut all = vec![Vec::new()];
    for &len in shape {
        all = all
            .into_iter()
            .flat_map(|prefix| {
                (0..len).map(move |i| {
                    let mut next = prefix.clone();
                    next.push(i);
                    next
                })
            })
            .collect();
    }
    all
}

/// `x`, `y`, `z` for a vector component, digits (`01`) otherwise.
fn component_suffix(index: &[usize]) -> String {
    match index {
        [i] if *i < 3 => ["x", "y", "z"][*i].to_string(),
        _ => index.iter().map(|i| i.to_string()).collect(),
    }
}

fn join(values: &[usize]) -> String {
    values
        .iter()
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

/// Escapes the five XML special characters.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            _ => out.push(c),
        }
    }
    out
}

/// Checks of XDMF text shared by the tests of this module and of the H5MD
/// writer.
#[cfg(test)]
pub(crate) mod checks {
    use std::io::Write as _;
    use std::process::{Command, Stdio};
    use std::sync::{Mutex, MutexGuard};

    static SERIAL: Mutex<()> = Mutex::new(());

    /// Serializes the tests of the output module that spawn processes or
    /// hold HDF5 files: HDF5 opens files without `O_CLOEXEC`, so a child
    /// spawned while another test holds a file keeps that file (and its
    /// HDF5 lock) open until the child exits, and the other test's next
    /// open of it fails with "unable to lock file".
    pub fn serial() -> MutexGuard<'static, ()> {
        SERIAL
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// One `Format="HDF"` data item: its text (`file:/path`), dimensions
    /// and `DataType`, and the grid it belongs to.
    #[derive(Debug, Clone, PartialEq)]
    pub struct HdfItem {
        pub grid: usize,
        pub target: String,
        pub dims: Vec<usize>,
        pub data_type: String,
    }

    /// What python3's XML parser saw in the text.
    #[derive(Debug, Clone, PartialEq)]
    pub struct Parsed {
        /// The `Version` of the root.
        pub version: String,
        /// Number of frame grids in the temporal collection.
        pub frames: usize,
        /// `Time Value` of each frame grid.
        pub times: Vec<f64>,
        /// Every data item, in document order.
        pub items: Vec<HdfItem>,
        /// `NumberOfElements` of each grid's topology.
        pub points: Vec<usize>,
        /// `(grid index, attribute name, attribute type)` of every attribute.
        pub attributes: Vec<(usize, String, String)>,
        /// Geometry type of each frame grid.
        pub geometry: Vec<String>,
    }

    impl Parsed {
        /// The attribute names of grid `grid`, in order.
        pub fn attribute_names(&self, grid: usize) -> Vec<&str> {
            (self.attributes.iter())
                .filter(|a| a.0 == grid)
                .map(|a| a.1.as_str())
                .collect()
        }
    }

    const SCRIPT: &str = r#"
import sys, xml.etree.ElementTree as ET
root = ET.fromstring(sys.stdin.read())
print('version', root.get('Version'))
coll = root.find('Domain/Grid')
assert coll.get('CollectionType') == 'Temporal'
grids = coll.findall('Grid')
print('frames', len(grids))
for g, grid in enumerate(grids):
    print('time', grid.find('Time').get('Value'))
    print('geometry', grid.find('Geometry').get('GeometryType'))
    print('points', grid.find('Topology').get('NumberOfElements'))
    for a in grid.findall('Attribute'):
        print('attribute', g, a.get('Name'), a.get('AttributeType'))
    for item in grid.iter('DataItem'):
        assert item.get('NumberType') is None, 'XDMF 3 items say DataType'
        print('item', g, item.get('Dimensions').replace(' ', ',') or '-', item.get('Format'),
              item.get('DataType'), item.text.strip())
"#;

    fn dims(text: &str) -> Vec<usize> {
        text.split(',')
            .map(|v| v.parse().expect("integer dimension"))
            .collect()
    }

    /// Parses `text` with python3's `xml.etree` (a real, strict XML parser).
    /// Returns `None`, after a `SKIPPED` line (`talus::test_skip`; a
    /// failure where `TALUS_REQUIRE` lists python3), when python3 is not
    /// available.
    pub fn parse_with_python(text: &str) -> Option<Parsed> {
        let child = Command::new("python3")
            .arg("-c")
            .arg(SCRIPT)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn();
        let Ok(mut child) = child else {
            crate::test_skip::skip(
                crate::test_skip::Requirement::Python3,
                "the XDMF well-formedness check",
                "python3 is not installed",
            );
            return None;
        };
        child
            .stdin
            .take()
            .expect("piped stdin")
            .write_all(text.as_bytes())
            .expect("write to python3");
        let output = child.wait_with_output().expect("python3 runs");
        assert!(
            output.status.success(),
            "python3 rejected the XDMF text: {}\n{text}",
            String::from_utf8_lossy(&output.stderr)
        );
        let mut parsed = Parsed {
            version: String::new(),
            frames: 0,
            times: Vec::new(),
            items: Vec::new(),
            points: Vec::new(),
            attributes: Vec::new(),
            geometry: Vec::new(),
        };
        for line in String::from_utf8_lossy(&output.stdout).lines() {
            let words: Vec<&str> = line.split(' ').collect();
            match words[0] {
                "version" => parsed.version = words[1].to_string(),
                "frames" => parsed.frames = words[1].parse().expect("count"),
                "time" => parsed.times.push(words[1].parse().expect("time")),
                "geometry" => parsed.geometry.push(words[1].to_string()),
                "points" => parsed.points.push(words[1].parse().expect("points")),
                "attribute" => parsed.attributes.push((
                    words[1].parse().expect("grid index"),
                    words[2].to_string(),
                    words[3].to_string(),
                )),
                "item" => {
                    assert_eq!(words[3], "HDF", "heavy data must be in the HDF5 file");
                    parsed.items.push(HdfItem {
                        grid: words[1].parse().expect("grid index"),
                        dims: dims(words[2]),
                        data_type: words[4].to_string(),
                        target: words[5..].join(" "),
                    });
                }
                other => panic!("unexpected line from the parser script: {other}"),
            }
        }
        Some(parsed)
    }
}

#[cfg(test)]
mod tests {
    use super::checks::{parse_with_python, serial};
    use super::*;

    fn series(dimension: usize, n_frames: usize) -> XdmfSeries {
        XdmfSeries {
            h5_name: "dump&1.h5".to_string(),
            n_atoms: 4,
            counts: vec![4; n_frames],
            dimension,
            position: "/particles/all/position/value".to_string(),
            fields: vec![
                XdmfField {
                    name: "velocity".to_string(),
                    dataset: "/particles/all/velocity/value".to_string(),
                    per_atom: vec![dimension],
                    number: XdmfNumber::Float64,
                },
                XdmfField {
                    name: "stress".to_string(),
                    dataset: "/particles/all/stress/value".to_string(),
                    per_atom: vec![3, 3],
                    number: XdmfNumber::Float64,
                },
                XdmfField {
                    name: "species".to_string(),
                    dataset: "/particles/all/species/value".to_string(),
                    per_atom: vec![],
                    number: XdmfNumber::Int32,
                },
            ],
            times: (0..n_frames).map(|i| 1.0e-7 * i as f64 + 0.125).collect(),
            steps: (0..n_frames).map(|i| 100 * i as i64).collect(),
        }
    }

    #[test]
    fn sidecar_replaces_the_extension() {
        assert_eq!(
            sidecar_path(Path::new("out/dump.h5")),
            PathBuf::from("out/dump.xmf")
        );
        assert_eq!(sidecar_path(Path::new("dump")), PathBuf::from("dump.xmf"));
    }

    #[test]
    fn three_d_series_has_one_grid_per_frame_with_whole_attributes() {
        let _serial = serial();
        let text = render(&series(3, 3));
        let Some(parsed) = parse_with_python(&text) else {
            return;
        };
        assert_eq!(parsed.frames, 3);
        // Times are printed with `{:e}`, the shortest text that reads back
        // to the same f64, so they compare exactly.
        let expected: Vec<f64> = (0..3).map(|i| 1.0e-7 * i as f64 + 0.125).collect();
        assert_eq!(parsed.times, expected);
        assert!(parsed.geometry.iter().all(|g| g == "XYZ"));
        let frame1: Vec<(String, String)> = parsed
            .attributes
            .iter()
            .filter(|a| a.0 == 1)
            .map(|a| (a.1.clone(), a.2.clone()))
            .collect();
        assert_eq!(
            frame1,
            vec![
                ("position".into(), "Vector".into()),
                ("velocity".into(), "Vector".into()),
                ("stress".into(), "Tensor".into()),
                ("species".into(), "Scalar".into()),
            ]
        );
        // Per frame: topology, geometry, position, then the 3 fields.
        assert_eq!(parsed.version, "3.0");
        assert_eq!(parsed.items.len(), 18);
        assert_eq!(parsed.points, [4, 4, 4]);
        let frame1: Vec<&str> = parsed.items[6..12]
            .iter()
            .map(|i| i.target.as_str())
            .collect();
        // The '&' of the file name was escaped and comes back intact.
        assert_eq!(
            frame1,
            [
                "dump&1.h5:/xdmf/frame_1/vertices",
                "dump&1.h5:/xdmf/frame_1/position",
                "dump&1.h5:/xdmf/frame_1/field_0",
                "dump&1.h5:/xdmf/frame_1/field_1",
                "dump&1.h5:/xdmf/frame_1/field_2",
                "dump&1.h5:/xdmf/frame_1/field_3",
            ]
        );
        let dims: Vec<&[usize]> = parsed.items[6..12].iter().map(|i| &i.dims[..]).collect();
        assert_eq!(
            dims,
            [&[4, 1][..], &[4, 3], &[4, 3], &[4, 3], &[4, 3, 3], &[4]]
        );
        assert_eq!(parsed.items[11].data_type, "Int");
        // The views those items name: frame 1's rows of each dataset.
        let views = frame_views(&series(3, 3), 1);
        let tensor = &views[4];
        assert_eq!(tensor.source, "/particles/all/stress/value");
        assert_eq!(
            (&tensor.start[..], &tensor.count[..]),
            (&[1, 0, 0, 0][..], &[1, 4, 3, 3][..])
        );
    }

    #[test]
    fn a_frame_with_fewer_atoms_shows_only_them() {
        let mut s = series(3, 2);
        s.counts = vec![4, 3];
        let views = frame_views(&s, 1);
        assert!(views.iter().all(|v| v.shape[0] == 3), "{views:?}");
        assert_eq!(views[1].count, [1, 3, 3]);
        assert_eq!(views[0].count, [3, 1]);
        assert!(render(&s).contains("NumberOfElements=\"3\""));
    }

    #[test]
    fn two_d_vectors_become_component_scalars() {
        let _serial = serial();
        let text = render(&series(2, 2));
        let Some(parsed) = parse_with_python(&text) else {
            return;
        };
        assert!(parsed.geometry.iter().all(|g| g == "XY"));
        assert_eq!(
            parsed.attribute_names(0),
            [
                "position_x",
                "position_y",
                "velocity_x",
                "velocity_y",
                "stress",
                "species"
            ]
        );
        // Frame 1, velocity_y: component 1 of the frame's rows.
        let vy = &frame_views(&series(2, 2), 1)[5];
        assert_eq!(vy.name, "field_1_y");
        assert_eq!(vy.start, vec![1, 0, 1]);
        assert_eq!(vy.count, vec![1, 4, 1]);
        assert_eq!(vy.shape, vec![4]);
        assert_eq!(parsed.items[1].dims, vec![4, 2]);
    }

    #[test]
    fn empty_series_is_still_valid_xml() {
        let _serial = serial();
        let text = render(&series(3, 0));
        if let Some(parsed) = parse_with_python(&text) {
            assert_eq!(parsed.frames, 0);
        }
    }

    #[test]
    fn atomic_write_replaces_the_file_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("talus-xdmf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("a.xmf");
        write_atomic(&path, "old").expect("first write");
        write_atomic(&path, "new text").expect("second write");
        assert_eq!(std::fs::read_to_string(&path).expect("read"), "new text");
        assert!(!dir.join("a.xmf.tmp").exists());
        let missing = dir.join("no-such-dir").join("b.xmf");
        let err = write_atomic(&missing, "x").expect_err("missing directory");
        assert!(err.contains("cannot write XDMF file"), "{err}");
        // The rename fails (a non-empty directory is in the way): the
        // temporary file written before goes too.
        let blocked = dir.join("c.xmf");
        std::fs::create_dir_all(blocked.join("inside")).expect("blocking dir");
        let err = write_atomic(&blocked, "x").expect_err("blocked rename");
        assert!(err.contains("cannot rename"), "{err}");
        assert!(!dir.join("c.xmf.tmp").exists());
        std::fs::remove_dir_all(&dir).expect("cleanup");
    }

    #[test]
    fn component_enumeration_is_row_major() {
        assert_eq!(components(&[]), vec![Vec::<usize>::new()]);
        assert_eq!(components(&[2]), vec![vec![0], vec![1]]);
        assert_eq!(
            components(&[2, 2]),
            vec![vec![0, 0], vec![0, 1], vec![1, 0], vec![1, 1]]
        );
        assert_eq!(component_suffix(&[1]), "y");
        assert_eq!(component_suffix(&[1, 2]), "12");
    }
}
