//! The particle system: atoms, box and boundaries, groups, regions,
//! lattices, and the clock of the run.

pub mod atoms;
pub mod domain;
pub mod groups;
pub mod lattice;
pub mod region;

use atoms::Atoms;
use domain::{Boundary, Domain};
use groups::Groups;
use lattice::{Lattice, Units};
use region::Region;
use std::collections::BTreeMap;

/// Settings of `atom_modify`, with the LAMMPS defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct AtomModify {
    /// `id yes|no`: whether atoms have IDs (talus atoms always have them).
    pub id: bool,
    /// `map array|hash|yes`: how tags are looked up (`None`: not requested).
    pub map: Option<String>,
    /// `sort Nfreq binsize`: sort every `Nfreq` steps (0 = never).
    pub sort_every: u64,
    /// Bin size of the spatial sort (0 = half the neighbour cutoff).
    pub sort_binsize: f64,
}

impl Default for AtomModify {
    fn default() -> Self {
        AtomModify {
            id: true,
            map: None,
            sort_every: 1000,
            sort_binsize: 0.0,
        }
    }
}

/// Everything that describes the particles and their box.
#[derive(Debug)]
pub struct System {
    /// `units` (default lj, as in LAMMPS).
    pub units: Units,
    /// `dimension` (default 3).
    pub dimension: usize,
    /// `boundary` per dimension and face (default p p p).
    pub boundary: [[Boundary; 2]; 3],
    /// The box, once `create_box` has run.
    pub domain: Option<Domain>,
    /// The atoms of this rank.
    pub atoms: Atoms,
    /// Number of atom types (set by `create_box`).
    pub ntypes: usize,
    /// `mass` per type (index type - 1).
    pub type_mass: Vec<Option<f64>>,
    /// Groups.
    pub groups: Groups,
    /// Regions by ID.
    pub regions: BTreeMap<String, Box<dyn Region>>,
    /// The current lattice (`lattice`, default none 1.0).
    pub lattice: Lattice,
    /// Current step.
    pub step: u64,
    /// Simulated time at the current step (exact also when dt changes).
    pub time: f64,
    /// Time step size.
    pub dt: f64,
    /// Whether `atom_style` chose the SPH fields (it must, for SPH pair styles).
    pub atom_style: String,
    /// `atom_modify` settings.
    pub atom_modify: AtomModify,
}

impl Default for System {
    fn default() -> Self {
        Self {
            units: Units::Lj,
            dimension: 3,
            boundary: [[Boundary::Periodic; 2]; 3],
            domain: None,
            atoms: Atoms::default(),
            ntypes: 0,
            type_mass: Vec::new(),
            groups: Groups::default(),
            regions: BTreeMap::new(),
            lattice: Lattice::default(),
            step: 0,
            time: 0.0,
            dt: default_timestep(Units::Lj),
            atom_style: "atomic".to_string(),
            atom_modify: AtomModify::default(),
        }
    }
}

/// LAMMPS's default time step for each unit system.
pub fn default_timestep(units: Units) -> f64 {
    match units {
        Units::Lj => 0.005,
        Units::Real => 1.0,
        Units::Metal => 0.001,
        Units::Si | Units::Cgs => 1e-8,
        Units::Electron => 0.001,
        Units::Micro => 2.0,
        Units::Nano => 0.00045,
    }
}
