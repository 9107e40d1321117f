//! Errors of the neighbour module.

use std::fmt;

/// Everything that can go wrong while binning, listing or sorting atoms.
///
/// Each variant is reachable from a user script (a bad `neighbor` command, an
/// exploding simulation that produces NaN positions, a system too large for
/// 32-bit indices), so none of them panics.
#[derive(Clone, Debug, PartialEq)]
pub enum NeighborError {
    /// The kernel support must be finite and > 0, the skin finite and >= 0.
    InvalidCutoff {
        /// Kernel support (interaction cutoff) that was given.
        cutoff: f64,
        /// Skin that was given.
        skin: f64,
    },
    /// A bin (cell) size must be finite and > 0.
    InvalidBinSize(f64),
    /// A position has a NaN or infinite coordinate.
    NonFinitePosition {
        /// Index of the first such atom in the positions slice.
        index: usize,
    },
    /// Two inputs that must have matching lengths do not.
    LengthMismatch {
        /// Which input is inconsistent.
        what: &'static str,
        /// The length that was needed.
        expected: usize,
        /// The length that was found.
        found: usize,
    },
    /// More atoms than 32-bit neighbour indices can address.
    TooManyAtoms(usize),
    /// More neighbour pairs than 32-bit CSR offsets can address.
    TooManyPairs(u64),
    /// Invalid `neigh_modify every/delay` values.
    InvalidPolicy(String),
    /// A permutation that is not a bijection of `0..n`.
    InvalidPermutation(String),
}

impl fmt::Display for NeighborError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidCutoff { cutoff, skin } => write!(
                f,
                "neighbor: cutoff must be finite and > 0 and skin finite and >= 0 \
                 (got cutoff {cutoff}, skin {skin})"
            ),
            Self::InvalidBinSize(s) => {
                write!(f, "neighbor: bin size must be finite and > 0 (got {s})")
            }
            Self::NonFinitePosition { index } => write!(
                f,
                "neighbor: atom at index {index} has a non-finite position \
                 (the simulation probably became unstable; try a smaller timestep)"
            ),
            Self::LengthMismatch {
                what,
                expected,
                found,
            } => write!(
                f,
                "neighbor: {what}: expected length {expected}, found {found}"
            ),
            Self::TooManyAtoms(n) => write!(
                f,
                "neighbor: {n} atoms (local + halo) exceed the 32-bit index limit on one rank; \
                 use more MPI ranks"
            ),
            Self::TooManyPairs(n) => write!(
                f,
                "neighbor: {n} neighbour pairs exceed the 32-bit list limit on one rank; \
                 use more MPI ranks or a smaller cutoff/skin"
            ),
            Self::InvalidPolicy(msg) => write!(f, "neigh_modify: {msg}"),
            Self::InvalidPermutation(msg) => write!(f, "neighbor: invalid permutation: {msg}"),
        }
    }
}

impl std::error::Error for NeighborError {}
