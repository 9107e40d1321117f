//! One h5md dump file for any number of ranks: the column collapse input,
//! shortened, dumps its grains serially and under `mpirun -np 2` and
//! `-np 4`; every frame's steps, times, ids, positions, velocities and
//! densities are bitwise the same (frames are gathered to rank 0 and
//! sorted by tag, `run::dump::assemble`).

#![cfg(feature = "hdf5")]

mod mpi_support;

use mpi_support::{mpirun, root, scratch, skip, talus};
use std::time::Duration;
use talus::output::h5md::H5mdReader;

/// What a dump holds of the grain group, frame by frame.
#[derive(Debug, PartialEq)]
struct Contents {
    steps: Vec<i64>,
    times: Vec<f64>,
    /// Atom ids of each frame.
    ids: Vec<Vec<i64>>,
    /// Positions, velocities and densities of each frame, in file order.
    values: Vec<Vec<f64>>,
}

/// Every number of every frame of the grain group, in file order.
fn contents(path: &std::path::Path) -> Contents {
    let r = H5mdReader::open(path, "grain").unwrap_or_else(|e| panic!("{e}"));
    assert!(r.frame_count() >= 3, "{} frames", r.frame_count());
    let mut ids = Vec::new();
    let mut values = Vec::new();
    for f in 0..r.frame_count() {
        ids.push(r.read_i64("id", f).unwrap().1);
        let mut v = Vec::new();
        for element in ["position", "velocity", "rho"] {
            v.extend(r.read_f64(element, f).unwrap().1);
        }
        values.push(v);
    }
    Contents {
        steps: r.steps().unwrap(),
        times: r.times().unwrap(),
        ids,
        values,
    }
}

#[test]
fn dump_is_one_file_bitwise_the_same_on_1_2_4_ranks() {
    if mpirun().is_none() {
        return skip("mpi-dump");
    }
    let dir = scratch("mpi-dump");
    let script = root().join("inputs/paper/in.column_collapse");
    let script = script.to_str().unwrap();
    let run = |ranks: Option<usize>, file: &str| {
        let args = [
            "-in",
            script,
            "-log",
            "none",
            "-nt",
            "1",
            "-var",
            "nsteps",
            "200",
            "-var",
            "aspect",
            "1",
            "-var",
            "width",
            "0.04",
            "-var",
            "length",
            "0.06",
            "-var",
            "dumpevery",
            "50",
            "-var",
            "dump",
            file,
        ];
        let out = talus(&dir, ranks, &args, Duration::from_secs(240));
        assert_eq!(out.status, Some(0), "{ranks:?} ranks:\n{}", out.output);
        contents(&dir.join(file))
    };
    let serial = run(None, "serial.h5");
    // Ids sorted, one row per grain, and the grains moved.
    assert!(serial.ids[0].windows(2).all(|w| w[0] < w[1]));
    assert_ne!(serial.values[0], serial.values[serial.values.len() - 1]);
    for ranks in [2, 4] {
        let parallel = run(Some(ranks), &format!("np{ranks}.h5"));
        assert_eq!(parallel, serial, "{ranks} ranks");
    }
}
