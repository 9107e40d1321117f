//! The pair-style hook: passes over the neighbour lists.

use super::frozen::FrozenAtoms;
use super::{ArgError, RunError, WallTable};
use crate::comm::Fields;
use crate::neighbor::{NearList, NeighborList};
use crate::sph::TimestepLimits;
use crate::system::atoms::Atoms;
use crate::system::region::Region;
use crate::system::System;
use std::collections::BTreeMap;

/// What a pass sees: the atoms (local first, then halos whose fields were
/// forwarded after the previous pass), the full neighbour lists of the
/// local atoms (sorted by tag), the regions (wall surfaces) and the walls.
pub struct PairContext<'a> {
    /// All atoms, local then halo.
    pub atoms: &'a mut Atoms,
    /// Neighbours of each local atom (indices into `atoms`), sorted by tag;
    /// without the pairs of frozen atoms while the engine leaves them out
    /// ([`PairContext::frozen`]).
    pub neighbors: &'a NeighborList,
    /// The neighbours within [`Pair::near_cutoff`] for the current
    /// positions (built only for styles that ask for it).
    pub near: &'a NearList,
    /// When the engine leaves out the pairs of frozen atoms (see
    /// [`crate::run::frozen`]): which atoms are frozen.
    /// [`PairContext::neighbors`] and [`PairContext::near`] then lack the
    /// entries `j` of a frozen atom `i` with `j` of its class (frozen,
    /// `vest_j == vest_i`).
    pub frozen: Option<FrozenAtoms<'a>>,
    /// The regions by ID, in their current motion.
    pub regions: &'a BTreeMap<String, Box<dyn Region>>,
    /// Wall surfaces by index (`atoms.wall - 1`).
    pub walls: &'a WallTable,
    /// Dimension of the run (2 or 3).
    pub dimension: usize,
    /// The step being computed (for messages).
    pub step: u64,
    /// The step whose forces this evaluation computes (LAMMPS
    /// `update->ntimestep`): the current step at the set-up of a run, the
    /// new step during a step.
    pub force_step: u64,
    /// Time since the previous force evaluation: the step's `dt`, 0 for
    /// the evaluation of a run's set-up (state with memory, such as the
    /// `stress_law elastoplastic` stress, is not advanced then).
    pub dt: f64,
    /// On evaluations that tally the virial ([`crate::run::virial`]): this
    /// rank's sum, to which styles that [`Pair::tallies_virial`] add the
    /// terms of their local atoms.
    pub virial: Option<[f64; 6]>,
    /// `newton` pair setting: with `on` the virial holds the whole pair
    /// force, with `off` only the radial factor of each style (LAMMPS's
    /// two ways of tallying it).
    pub newton_pair: bool,
}

/// A set of type pairs `(i, j)`, symmetric, types from 1: the pairs a
/// sub-style of `pair_style hybrid` computes.
#[derive(Clone, Debug, PartialEq)]
pub struct TypeMask {
    ntypes: usize,
    on: Vec<bool>,
}

impl TypeMask {
    /// No pair of `ntypes` types.
    pub fn new(ntypes: usize) -> Self {
        TypeMask {
            ntypes,
            on: vec![false; (ntypes + 1) * (ntypes + 1)],
        }
    }

    /// Number of types.
    pub fn ntypes(&self) -> usize {
        self.ntypes
    }

    /// Adds or removes the pair `(i, j)` (and `(j, i)`).
    pub fn set(&mut self, i: u32, j: u32, on: bool) {
        let n = self.ntypes + 1;
        let (i, j) = (i as usize, j as usize);
        self.on[i * n + j] = on;
        self.on[j * n + i] = on;
    }

    /// Whether `(i, j)` is in the set (false for types beyond `ntypes`).
    pub fn get(&self, i: u32, j: u32) -> bool {
        let n = self.ntypes + 1;
        let (i, j) = (i as usize, j as usize);
        i < n && j < n && self.on[i * n + j]
    }
}

/// A pair style. Its passes are gathers: each local atom sums over its
/// neighbours and writes only its own entries, so the result does not
/// depend on the thread count. Between passes the engine forwards the
/// fields named by [`Pair::forward_after`] to the halo atoms.
pub trait Pair: Send + Sync {
    /// The script name (`sph/granular`).
    fn style(&self) -> &'static str;

    /// Interaction cutoff (kernel support); the neighbour lists add the skin.
    fn cutoff(&self) -> f64;

    /// `pair_coeff` for the types `itypes` x `jtypes` (inclusive ranges,
    /// from 1, already clipped to the number of types) with the words after
    /// the two type fields.
    fn coeff(
        &mut self,
        itypes: (u32, u32),
        jtypes: (u32, u32),
        args: &[&str],
    ) -> Result<(), ArgError>;

    /// Checks that every type in use has its coefficients and prepares the
    /// per-type tables; called at the start of each run, after the fixes'
    /// `init` (so wall surfaces are registered and assigned).
    fn init(&mut self, system: &System, walls: &WallTable) -> Result<(), RunError>;

    /// Number of passes per force evaluation.
    fn passes(&self) -> usize;

    /// Runs pass `k` over the local atoms.
    fn compute(&self, k: usize, ctx: &mut PairContext) -> Result<(), RunError>;

    /// Fields written by pass `k` that the next passes read on halo atoms.
    fn forward_after(&self, k: usize) -> Fields;

    /// Time-step limits (Eq. 22 terms) of the local atoms whose mask has any
    /// bit of `groupbit`, from the fields of the last force evaluation.
    fn timestep_limits(&self, _atoms: &Atoms, _groupbit: u32) -> TimestepLimits {
        TimestepLimits::UNLIMITED
    }

    /// For styles whose density is a kernel sum over neighbours written to
    /// `Atoms::rho_sum` (Eq. 13): the reference density `rho0` of each
    /// type (index `type - 1`; `None` for types it does not check, such as
    /// walls), which the sum should give for the initial packing. The run
    /// warns at its set-up when it does not (default: no such types).
    fn summation_rho0(&self) -> Vec<Option<f64>> {
        Vec::new()
    }

    /// The cutoff of the [`PairContext::near`] list the passes read, if
    /// any: the engine builds it once per force evaluation (default: none).
    fn near_cutoff(&self) -> Option<f64> {
        None
    }

    /// Whether the style's results stay right when the engine leaves the
    /// pairs of two frozen atoms with equal `vest` out of
    /// [`PairContext::neighbors`] and [`PairContext::near`]
    /// ([`crate::run::frozen`]): either their terms
    /// only add to the forces of those atoms (which nothing then reads),
    /// or the style adds them itself from [`PairContext::frozen`].
    /// Default: no, the style needs them.
    fn can_skip_frozen_pairs(&self) -> bool {
        false
    }

    /// Whether the style adds its pairs' virial to [`PairContext::virial`]
    /// (LAMMPS's SPH styles; a style without forces adds nothing). Default:
    /// no (`sph/granular`: thermo `press` is its mean stress).
    fn tallies_virial(&self) -> bool {
        false
    }

    /// As a sub-style of `pair_style hybrid`: compute only the type pairs
    /// of `mask` and check only their coefficients in `init`. Called before
    /// every `init`. The default ignores it (the style computes every pair).
    fn restrict(&mut self, _mask: &TypeMask) {}

    /// One line describing the coefficients of the styles, for the log.
    fn describe(&self) -> String {
        self.style().to_string()
    }
}
