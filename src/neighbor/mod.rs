//! Neighbour search: cell bins, full Verlet lists with a skin, spatial sort.
//!
//! The engine hands this module a slice of positions (local atoms first, then
//! halo atoms already shifted into place by `comm`), their global tags, the
//! number of local atoms, the kernel support `cutoff` and the `skin`.
//!
//! - [`bins`]: counting sort of all atoms into a regular grid of cells
//!   (flat arrays, no per-cell allocation).
//! - [`verlet`]: the full neighbour list of every local atom in CSR form,
//!   each list sorted by tag so that gather loops sum in the same order for any
//!   thread or rank count (see `docs/architecture.md`, "The step"), plus the
//!   skin/2 displacement test that decides a rebuild.
//! - [`pairs`]: which pairs a list holds (all, or by classes of atoms) and
//!   the search of one atom's neighbours.
//! - [`near`]: the entries of a Verlet list closer than the cutoff for the
//!   current positions, picked once per force evaluation.
//! - [`policy`]: the LAMMPS `neigh_modify every/delay/check/once` policy.
//! - [`sort`]: a spatial (Morton) permutation of local atoms for cache
//!   locality, and its in-place application to SoA arrays.
//!
//! Nothing here knows about MPI or scripts; errors are returned as
//! [`NeighborError`].

pub mod bins;
pub mod error;
mod hits;
pub mod near;
pub mod pairs;
pub mod policy;
pub mod sort;
pub mod verlet;

#[cfg(test)]
mod testutil;

pub use bins::{CellBins, Grid, Stencil};
pub use error::NeighborError;
pub use near::NearList;
pub use pairs::Pairs;
pub use policy::RebuildPolicy;
pub use sort::{apply_permutation, SpatialSort};
pub use verlet::NeighborList;
