//! How a test says that it could not run a check because the machine lacks
//! something it needs (`mpirun`, `h5dump`, stock LAMMPS, python3, AVX2, a
//! cargo feature): never by passing silently.
//!
//! [`skip`] prints `SKIPPED what: why` and appends that line (with the
//! test's name) to the file named by `TALUS_SKIP_LOG`, which `scripts/test`
//! sets and counts. Where `TALUS_REQUIRE` lists the requirement (a comma
//! list of [`Requirement::name`]s, or `all`), the skip is a failure
//! instead: `scripts/test` in CI requires what the CI hosts have.

use std::io::Write;

/// The variable naming the skip log.
pub const LOG_VAR: &str = "TALUS_SKIP_LOG";

/// The variable listing the requirements whose absence is a failure.
pub const REQUIRE_VAR: &str = "TALUS_REQUIRE";

/// What a check needs from the machine or the build.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Requirement {
    /// `mpirun` on the PATH (package openmpi-bin).
    Mpi,
    /// `h5dump` on the PATH (package hdf5-tools).
    Hdf5Tools,
    /// Stock LAMMPS (`scripts/lib/lammps-venv.sh`).
    Lammps,
    /// `python3` on the PATH.
    Python3,
    /// A processor with AVX2 (the vector forms of `talus::simd`).
    Avx2,
    /// The build's `hdf5` feature.
    Hdf5Feature,
    /// meshio from PyPI (`scripts/lib/meshio-venv.sh`).
    Meshio,
}

impl Requirement {
    /// The name used in `TALUS_REQUIRE`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Mpi => "mpi",
            Self::Hdf5Tools => "hdf5-tools",
            Self::Lammps => "lammps",
            Self::Python3 => "python3",
            Self::Avx2 => "avx2",
            Self::Hdf5Feature => "hdf5-feature",
            Self::Meshio => "meshio",
        }
    }

    /// Whether the comma list `list` (the value of `TALUS_REQUIRE`) names
    /// this requirement or is `all`.
    pub fn listed_in(self, list: &str) -> bool {
        list.split(',')
            .map(str::trim)
            .any(|n| n == self.name() || n == "all")
    }
}

/// Reports that `what` did not run because `why`: a panic (a test failure)
/// where `TALUS_REQUIRE` lists `need`, else a `SKIPPED what: why` line on
/// standard error and in the `TALUS_SKIP_LOG` file. The caller then
/// returns without asserting anything more.
pub fn skip(need: Requirement, what: &str, why: &str) {
    if let Ok(list) = std::env::var(REQUIRE_VAR) {
        if need.listed_in(&list) {
            panic!(
                "{what} needs {}: {why} ({REQUIRE_VAR}={list} makes this a failure)",
                need.name()
            );
        }
    }
    let line = format!("SKIPPED {what}: {why}");
    eprintln!("{line}");
    if let Some(path) = std::env::var_os(LOG_VAR) {
        // libtest names each test's thread after the test.
        let thread = std::thread::current();
        let test = thread.name().unwrap_or("?");
        let binary = std::env::current_exe()
            .ok()
            .and_then(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
            .map(|s| s.rsplit_once('-').map_or(s.clone(), |(b, _)| b.to_string()))
            .unwrap_or_default();
        // One write of one line in append mode: lines of tests running
        // side by side do not interleave.
        let written = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .and_then(|mut f| f.write_all(format!("{binary}::{test}\t{line}\n").as_bytes()));
        if let Err(e) = written {
            panic!("cannot append to {LOG_VAR}={}: {e}", path.to_string_lossy());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn listed_names_and_all() {
        assert!(Requirement::Mpi.listed_in("mpi,lammps"));
        assert!(Requirement::Lammps.listed_in("mpi, lammps"));
        assert!(!Requirement::Hdf5Tools.listed_in("mpi,lammps"));
        assert!(!Requirement::Hdf5Tools.listed_in("hdf5"));
        assert!(Requirement::Avx2.listed_in("all"));
        assert!(!Requirement::Avx2.listed_in(""));
    }
}
