//! The XDMF sidecar of an H5MD dump read by meshio's time-series reader
//! (`meshio.xdmf.TimeSeriesReader`, PyPI; `scripts/lib/meshio-venv.sh`):
//! every frame's points are its atoms, with no padding rows after atoms
//! leave, and the positions equal those of the H5MD file.

mod common;
use common::{run_talus, workdir, MOVING};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The two atoms of [`MOVING`] at 1 m/s towards the fixed face at
/// x = 0.7 m (atom 2 leaves at step 100, atom 1 at step 200), dumped every
/// 50 steps.
fn script() -> String {
    let dump = "thermo_modify lost ignore\ndump d all h5md 50 d.h5 velocity rho\nrun 200\n";
    format!("{MOVING}{dump}").replace("${v}", "1")
}

const READER: &str = r#"
import sys, meshio
with meshio.xdmf.TimeSeriesReader(sys.argv[1]) as r:
    points, cells = r.read_points_cells()
    print("cells", cells[0].type, len(cells[0].data))
    for k in range(r.num_steps):
        t, point_data, _ = r.read_data(k)
        x = point_data["position"][:, 0]
        print("frame", k, t, len(x), ",".join(repr(float(v)) for v in x) or "-",
              point_data["rho"].shape[0], point_data["velocity"].shape[0])
"#;

fn meshio_python() -> Result<PathBuf, String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new("bash")
        .arg(root.join("scripts/lib/meshio-venv.sh"))
        .output()
        .map_err(|e| format!("cannot run scripts/lib/meshio-venv.sh: {e}"))?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).trim().to_string());
    }
    Ok(PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()))
}

#[test]
fn meshio_reads_every_frame_with_only_its_atoms() {
    if cfg!(not(feature = "hdf5")) {
        talus::test_skip::skip(
            talus::test_skip::Requirement::Hdf5Feature,
            "the meshio reading of a dump",
            "talus was built without HDF5",
        );
        return;
    }
    let python = match meshio_python() {
        Ok(p) => p,
        Err(why) => {
            talus::test_skip::skip(
                talus::test_skip::Requirement::Meshio,
                "the meshio reading of a dump",
                &why,
            );
            return;
        }
    };
    let dir = workdir("xdmf_readers");
    let run = run_talus(&dir, &script(), &["-log", "none", "-nt", "1"], &[]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stdout)
    );
    let out = Command::new(&python)
        .current_dir(&dir)
        .args(["-c", READER, "d.xmf"])
        .output()
        .expect("python runs");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "meshio failed: {}\n{text}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "cells vertex 2", "{text}");
    // Frames at steps 0, 50, ..., 200: 2, 2, 1, 1, 0 atoms, x = x0 + t.
    let expect = [
        (2, vec![0.5, 0.6]),
        (2, vec![0.55, 0.65]),
        (1, vec![0.6]),
        (1, vec![0.65]),
        (0, vec![]),
    ];
    assert_eq!(lines.len(), 1 + expect.len(), "{text}");
    for (k, (line, (n, xs))) in lines[1..].iter().zip(&expect).enumerate() {
        let w: Vec<&str> = line.split(' ').collect();
        assert_eq!(w[0..2], ["frame", &k.to_string()[..]], "{line}");
        let t: f64 = w[2].parse().unwrap();
        assert!((t - 0.05 * k as f64).abs() < 1e-12, "{line}");
        assert_eq!(w[3], n.to_string(), "{line}");
        let got: Vec<f64> = w[4].split(',').filter_map(|v| v.parse().ok()).collect();
        assert_eq!(got.len(), *n, "{line}");
        for (got, want) in got.iter().zip(xs) {
            assert!((got - want).abs() < 1e-12, "{line}");
        }
        assert_eq!(w[5..], [n.to_string(), n.to_string()], "{line}");
    }
}
