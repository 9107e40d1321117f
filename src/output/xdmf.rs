//! XDMF sidecar of an H5MD dump: a small XML file that tells ParaView (and
//! any XDMF 2 reader) how to read the particle datasets of the `.h5` file as
//! a time series of point clouds.
//!
//! The file holds one temporal collection; each frame is a `Uniform` grid
//! with `Polyvertex` topology (one vertex per atom) whose geometry and
//! attributes are hyperslabs of the `[frames, atoms, ...]` datasets of the
//! H5MD file, so nothing is copied. Presentation of a per-atom field:
//! - no component axis: `Scalar`;
//! - 3 components: `Vector`;
//! - 3 x 3 components: `Tensor` (row-major, as H5MD stores it);
//! - any other shape (2-D vectors of a 2-D run): one `Scalar` per component,
//!   named `<field>_x`, `<field>_y`, ... (ParaView does not read 2-component
//!   XDMF vectors reliably).
//!
//! The sidecar is rewritten after every frame through a temporary file and a
//! rename ([`write_atomic`]), so a reader never sees a half-written file.
//! This module is pure text generation and does not need HDF5.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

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
    /// The `NumberType` and `Precision` attributes of a data item.
    fn attributes(self) -> &'static str {
        match self {
            XdmfNumber::Float64 => r#"NumberType="Float" Precision="8""#,
            XdmfNumber::Int32 => r#"NumberType="Int" Precision="4""#,
            XdmfNumber::Int64 => r#"NumberType="Int" Precision="8""#,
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
    /// has padding rows after them, which its grid leaves out.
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
    out.push_str("<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n");
    out.push_str("<Xdmf Version=\"2.0\">\n <Domain>\n");
    out.push_str("  <Grid Name=\"talus\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
    let n_frames = series.times.len().min(series.steps.len());
    for frame in 0..n_frames {
        render_frame(&mut out, series, frame, n_frames);
    }
    out.push_str("  </Grid>\n </Domain>\n</Xdmf>\n");
    out
}

/// One `Uniform` grid: time, topology, geometry and attributes of `frame`,
/// over the frame's own atoms (the first `counts[frame]` rows).
fn render_frame(out: &mut String, series: &XdmfSeries, frame: usize, n_frames: usize) {
    let n = series.atoms_of(frame);
    // `write!` into a String cannot fail.
    let _ = writeln!(
        out,
        "   <Grid Name=\"frame {frame} step {}\" GridType=\"Uniform\">",
        series.steps[frame]
    );
    let _ = writeln!(out, "    <Time Value=\"{:e}\"/>", series.times[frame]);
    let _ = writeln!(
        out,
        "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{n}\" NodesPerElement=\"1\"/>"
    );
    let geometry = if series.dimension == 2 { "XY" } else { "XYZ" };
    let _ = writeln!(out, "    <Geometry GeometryType=\"{geometry}\">");
    let slab = Slab {
        h5_name: &series.h5_name,
        dataset: &series.position,
        number: XdmfNumber::Float64,
        frame,
        n_frames,
        rows: series.n_atoms,
        n_atoms: n,
        per_atom: &[series.dimension],
        component: None,
    };
    slab.render(out);
    out.push_str("    </Geometry>\n");
    for field in &series.fields {
        render_field(out, series, field, frame, n_frames);
    }
    out.push_str("   </Grid>\n");
}

/// The attribute(s) of one field at one frame.
fn render_field(
    out: &mut String,
    series: &XdmfSeries,
    field: &XdmfField,
    frame: usize,
    n_frames: usize,
) {
    let slab = |component| Slab {
        h5_name: &series.h5_name,
        dataset: &field.dataset,
        number: field.number,
        frame,
        n_frames,
        rows: series.n_atoms,
        n_atoms: series.atoms_of(frame),
        per_atom: &field.per_atom,
        component,
    };
    let whole = match field.per_atom.as_slice() {
        [] => Some("Scalar"),
        [3] => Some("Vector"),
        [3, 3] => Some("Tensor"),
        _ => None,
    };
    if let Some(kind) = whole {
        open_attribute(out, &field.name, kind);
        slab(None).render(out);
        out.push_str("    </Attribute>\n");
        return;
    }
    for component in components(&field.per_atom) {
        let name = format!("{}_{}", field.name, component_suffix(&component));
        open_attribute(out, &name, "Scalar");
        slab(Some(component)).render(out);
        out.push_str("    </Attribute>\n");
    }
}

fn open_attribute(out: &mut String, name: &str, kind: &str) {
    let _ = writeln!(
        out,
        "    <Attribute Name=\"{}\" AttributeType=\"{kind}\" Center=\"Node\">",
        escape(name)
    );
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

/// A hyperslab of a `[frames, rows, per_atom...]` dataset: one frame, its
/// first `n_atoms` rows, and either every component or a single one.
struct Slab<'a> {
    h5_name: &'a str,
    dataset: &'a str,
    number: XdmfNumber,
    frame: usize,
    n_frames: usize,
    rows: usize,
    n_atoms: usize,
    per_atom: &'a [usize],
    component: Option<Vec<usize>>,
}

impl Slab<'_> {
    fn render(&self, out: &mut String) {
        let rank = 2 + self.per_atom.len();
        let mut start = vec![self.frame, 0];
        let mut count = vec![1, self.n_atoms];
        match &self.component {
            Some(index) => {
                start.extend_from_slice(index);
                count.extend(std::iter::repeat_n(1, self.per_atom.len()));
            }
            None => {
                start.extend(std::iter::repeat_n(0, self.per_atom.len()));
                count.extend_from_slice(self.per_atom);
            }
        }
        let mut full = vec![self.n_frames, self.rows];
        full.extend_from_slice(self.per_atom);
        let _ = writeln!(
            out,
            "     <DataItem ItemType=\"HyperSlab\" Dimensions=\"{}\" Type=\"HyperSlab\">",
            join(&count)
        );
        let _ = writeln!(
            out,
            "      <DataItem Dimensions=\"3 {rank}\" Format=\"XML\" NumberType=\"Int\">{} {} {}</DataItem>",
            join(&start),
            join(&vec![1; rank]),
            join(&count)
        );
        let _ = writeln!(
            out,
            "      <DataItem Dimensions=\"{}\" {} Format=\"HDF\">{}:{}</DataItem>",
            join(&full),
            self.number.attributes(),
            escape(self.h5_name),
            escape(self.dataset)
        );
        out.push_str("     </DataItem>\n");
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

    /// One `Format="HDF"` data item: its text (`file:/path`) and dimensions.
    #[derive(Debug, Clone, PartialEq)]
    pub struct HdfItem {
        pub target: String,
        pub dims: Vec<usize>,
    }

    /// One hyperslab: start, stride and count (from the XML item) and the
    /// `Dimensions` attribute of the hyperslab item itself.
    #[derive(Debug, Clone, PartialEq)]
    pub struct HyperSlab {
        pub outer_dims: Vec<usize>,
        pub start: Vec<usize>,
        pub stride: Vec<usize>,
        pub count: Vec<usize>,
        pub source: HdfItem,
    }

    /// What python3's XML parser saw in the text.
    #[derive(Debug, Clone, PartialEq)]
    pub struct Parsed {
        /// Number of frame grids in the temporal collection.
        pub frames: usize,
        /// `Time Value` of each frame grid.
        pub times: Vec<f64>,
        /// Every hyperslab, in document order.
        pub slabs: Vec<HyperSlab>,
        /// `(grid index, attribute name, attribute type)` of every attribute.
        pub attributes: Vec<(usize, String, String)>,
        /// Geometry type of each frame grid.
        pub geometry: Vec<String>,
    }

    const SCRIPT: &str = r#"
import sys, xml.etree.ElementTree as ET
root = ET.fromstring(sys.stdin.read())
coll = root.find('Domain/Grid')
assert coll.get('CollectionType') == 'Temporal'
grids = coll.findall('Grid')
print('frames', len(grids))
for g, grid in enumerate(grids):
    print('time', grid.find('Time').get('Value'))
    print('geometry', grid.find('Geometry').get('GeometryType'))
    for a in grid.findall('Attribute'):
        print('attribute', g, a.get('Name'), a.get('AttributeType'))
    for slab in grid.iter('DataItem'):
        if slab.get('ItemType') != 'HyperSlab':
            continue
        sel, src = slab.findall('DataItem')
        v = sel.text.split()
        r = len(v) // 3
        print('slab', slab.get('Dimensions').replace(' ', ','), ','.join(v[:r]),
              ','.join(v[r:2 * r]), ','.join(v[2 * r:]),
              src.get('Dimensions').replace(' ', ','), src.get('Format'), src.text.strip())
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
            frames: 0,
            times: Vec::new(),
            slabs: Vec::new(),
            attributes: Vec::new(),
            geometry: Vec::new(),
        };
        for line in String::from_utf8_lossy(&output.stdout).lines() {
            let words: Vec<&str> = line.split(' ').collect();
            match words[0] {
                "frames" => parsed.frames = words[1].parse().expect("count"),
                "time" => parsed.times.push(words[1].parse().expect("time")),
                "geometry" => parsed.geometry.push(words[1].to_string()),
                "attribute" => parsed.attributes.push((
                    words[1].parse().expect("grid index"),
                    words[2].to_string(),
                    words[3].to_string(),
                )),
                "slab" => {
                    assert_eq!(words[6], "HDF", "heavy data must be in the HDF5 file");
                    parsed.slabs.push(HyperSlab {
                        outer_dims: dims(words[1]),
                        start: dims(words[2]),
                        stride: dims(words[3]),
                        count: dims(words[4]),
                        source: HdfItem {
                            target: words[7..].join(" "),
                            dims: dims(words[5]),
                        },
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
                ("velocity".into(), "Vector".into()),
                ("stress".into(), "Tensor".into()),
                ("species".into(), "Scalar".into()),
            ]
        );
        // 4 slabs per frame: geometry + 3 attributes.
        assert_eq!(parsed.slabs.len(), 12);
        let tensor = &parsed.slabs[4 + 2];
        assert_eq!(tensor.start, vec![1, 0, 0, 0]);
        assert_eq!(tensor.stride, vec![1, 1, 1, 1]);
        assert_eq!(tensor.count, vec![1, 4, 3, 3]);
        assert_eq!(tensor.outer_dims, tensor.count);
        assert_eq!(tensor.source.dims, vec![3, 4, 3, 3]);
        // The '&' of the file name was escaped and comes back intact.
        assert_eq!(
            tensor.source.target,
            "dump&1.h5:/particles/all/stress/value"
        );
    }

    #[test]
    fn two_d_vectors_become_component_scalars() {
        let _serial = serial();
        let text = render(&series(2, 2));
        let Some(parsed) = parse_with_python(&text) else {
            return;
        };
        assert!(parsed.geometry.iter().all(|g| g == "XY"));
        let names: Vec<&str> = parsed
            .attributes
            .iter()
            .filter(|a| a.0 == 0)
            .map(|a| a.1.as_str())
            .collect();
        assert_eq!(names, ["velocity_x", "velocity_y", "stress", "species"]);
        // Frame 1, velocity_y: start at component 1, one component counted.
        let vy = &parsed.slabs[5 + 2];
        assert_eq!(vy.start, vec![1, 0, 1]);
        assert_eq!(vy.count, vec![1, 4, 1]);
        assert_eq!(vy.source.dims, vec![2, 4, 2]);
        let geometry = &parsed.slabs[5];
        assert_eq!(geometry.count, vec![1, 4, 2]);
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
