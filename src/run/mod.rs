//! The timestep loop (floor 2): the hooks that pair styles and fixes
//! implement, and the velocity-Verlet step that calls them in the order of
//! `docs/architecture.md` ("The step").
//!
//! - [`Pair`]: passes over the neighbour lists, with a halo forward of the
//!   fields a pass wrote before the next pass reads them;
//! - [`Fix`]: hooks named as in LAMMPS (`initial_integrate`, `post_integrate`,
//!   `pre_force`, `post_force`, `final_integrate`, `end_of_step`), declared in
//!   a [`Hooks`] bitset, plus a time-step limit and a stop request;
//! - [`Engine`]: the run state that `Simulation` owns (pair, fixes,
//!   communicator, neighbour lists and settings, thermo) and the loop.

mod check;
pub mod compute;
pub mod dump;
pub mod engine;
pub mod fix;
pub mod fix_state;
pub mod frozen;
pub mod guards;
pub mod monitor;
pub mod pair;
pub mod pressure;
pub mod summary;
pub mod thermo;
pub mod threads;
pub mod virial;

pub use compute::{Chunks, Compute, ComputeInfo};
pub use dump::Dump;
pub use engine::{Engine, NeighborSettings, RunOptions, RunSummary};
pub use fix::{Fix, FixContext, GlobalContext, Hooks};
pub use fix_state::FixState;
pub use monitor::{Evaluator, Quantity, RunMonitor, Stop};
pub use pair::{Pair, PairContext, TypeMask};

use crate::comm::CommError;
use crate::neighbor::NeighborError;
use std::fmt;

/// The wall surfaces of a run: surface `k` is region `regions[k]`, and a
/// wall particle on it has `atoms.wall == k + 1` (set by `fix sph/wall`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WallTable {
    /// Region IDs by surface index.
    pub regions: Vec<String>,
    /// The fix that registered each surface.
    pub owners: Vec<String>,
}

impl WallTable {
    /// Registers the surface of `region` for fix `owner`; returns the value
    /// to store in `atoms.wall` (index + 1).
    pub fn register(&mut self, region: &str, owner: &str) -> u32 {
        self.regions.push(region.to_string());
        self.owners.push(owner.to_string());
        self.regions.len() as u32
    }

    /// Forgets every surface (at the start of each run's setup).
    pub fn clear(&mut self) {
        self.regions.clear();
        self.owners.clear();
    }
}

/// An error in the arguments of a style's coefficient command, pointing at
/// one argument (index into the slice the style was given).
#[derive(Clone, Debug, PartialEq)]
pub struct ArgError {
    /// Index of the offending argument (may equal the length: "missing").
    pub index: usize,
    /// What is wrong.
    pub message: String,
    /// What was expected there, if useful.
    pub expected: Option<String>,
}

impl ArgError {
    /// An error at argument `index`.
    pub fn new(index: usize, message: impl Into<String>) -> Self {
        ArgError {
            index,
            message: message.into(),
            expected: None,
        }
    }

    /// Adds what was expected.
    pub fn expected(mut self, what: impl Into<String>) -> Self {
        self.expected = Some(what.into());
        self
    }
}

/// Why a run could not start or had to stop.
#[derive(Clone, Debug, PartialEq)]
pub enum RunError {
    /// The set-up is incomplete or inconsistent (no pair style, missing
    /// coefficients, ...).
    Setup(String),
    /// The run went unstable: an atom got a non-finite value or left a
    /// fixed box.
    Unstable {
        /// Step at which it was detected.
        step: u64,
        /// The atom (smallest tag among those affected).
        tag: i64,
        /// What happened.
        cause: String,
    },
    /// The communicator failed (e.g. an atom beyond a fixed face).
    Comm {
        /// Step.
        step: u64,
        /// The error.
        error: CommError,
    },
    /// Neighbour lists could not be built.
    Neighbor {
        /// Step.
        step: u64,
        /// The error.
        error: NeighborError,
    },
    /// Output or analysis stopped the run: a thermo value, a compute or a
    /// fix such as `fix halt ... error hard`.
    Output(String),
    /// Another rank failed (its error is the one reported).
    Elsewhere,
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Setup(m) => f.write_str(m),
            RunError::Unstable { step, tag, cause } => {
                write!(f, "run unstable at step {step}: atom {tag} {cause}")
            }
            RunError::Comm { step, error } => write!(f, "at step {step}: {error}"),
            RunError::Neighbor { step, error } => write!(f, "at step {step}: {error}"),
            RunError::Output(m) => f.write_str(m),
            RunError::Elsewhere => f.write_str("stopped: another rank failed"),
        }
    }
}

impl std::error::Error for RunError {}
