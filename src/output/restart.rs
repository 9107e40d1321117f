//! The content of a restart file (LAMMPS `write_restart`): everything a
//! run needs to continue bitwise as if it had not stopped, as plain data.
//! [`super::restart_file`] stores it in HDF5; `commands::restart` gathers
//! it from the simulation and puts it back.
//!
//! Atoms are stored sorted by tag through [`gather_atoms`] and handed out
//! by [`scatter_atoms`], the two places where a parallel run gathers the
//! atoms of every rank (to rank 0, which writes the file) and scatters them
//! again (each rank keeps those in its sub-box, whatever the number of
//! ranks that wrote the file).

use crate::comm::pack::{pack_atom, unpack_atom, Reader};
use crate::comm::Comm;
use crate::run::FixState;
use crate::system::atoms::{Atoms, Column};
use crate::system::domain::{Boundary, BoxState};
use crate::system::AtomModify;
use nalgebra::Vector3;

/// Format name stored in every restart file.
pub const FORMAT: &str = "talus restart";

/// Version of the layout; a file of another version is refused.
pub const FORMAT_VERSION: i64 = 1;

/// The state of one fix, kept by ID and style.
#[derive(Clone, Debug, PartialEq)]
pub struct SavedFix {
    /// Fix ID.
    pub id: String,
    /// Fix style.
    pub style: String,
    /// What the fix stored.
    pub state: FixState,
}

/// Everything a restart file holds.
#[derive(Clone, Debug, PartialEq)]
pub struct RestartData {
    /// The talus version that wrote the file.
    pub writer: String,
    /// `units` style name.
    pub units: String,
    /// `atom_style`.
    pub atom_style: String,
    /// `atom_modify` settings.
    pub atom_modify: AtomModify,
    /// The box, its boundary styles and dimension.
    pub domain: BoxState,
    /// Number of atom types.
    pub ntypes: usize,
    /// `mass` per type.
    pub type_mass: Vec<Option<f64>>,
    /// Group names by bit.
    pub groups: Vec<Option<String>>,
    /// Current step.
    pub step: u64,
    /// Simulated time.
    pub time: f64,
    /// Time step size for the next step.
    pub dt: f64,
    /// The `pair_style` command words, then those of each `pair_coeff`
    /// (after substitution), replayed by `read_restart`.
    pub pair: Vec<Vec<String>>,
    /// States of the random generators of formulas.
    pub rng: Vec<f64>,
    /// Fix states, in fix order.
    pub fixes: Vec<SavedFix>,
    /// Per-atom fields by name, atoms sorted by tag.
    pub atoms: Vec<(String, Column)>,
}

impl RestartData {
    /// Number of atoms stored.
    pub fn natoms(&self) -> usize {
        self.atoms.first().map_or(0, |(_, c)| c.atoms())
    }
}

/// Every per-atom field of all local atoms, sorted by tag. Serial: the
/// local atoms are all atoms. With several ranks this is where rank 0
/// gathers the columns of every rank before sorting (one file for any
/// number of ranks).
pub fn gather_atoms(atoms: &Atoms, comm: &dyn Comm) -> Result<Vec<(String, Column)>, String> {
    if comm.size() > 1 {
        // Every field of every atom through the communicator's packing,
        // then the serial path over the gathered atoms.
        let mut mine = Vec::new();
        for i in 0..atoms.nlocal {
            pack_atom(atoms, i, &Vector3::zeros(), &mut mine);
        }
        let all = comm.allgather(&mine);
        let mut gathered = Atoms::default();
        let mut r = Reader::new(&all);
        while !r.done() {
            unpack_atom(&mut gathered, &mut r);
            gathered.nlocal += 1;
        }
        return gather_atoms(&gathered, &crate::comm::SerialComm::new());
    }
    let mut order: Vec<usize> = (0..atoms.nlocal).collect();
    order.sort_unstable_by_key(|&i| atoms.tag[i]);
    if let Some(w) = order
        .windows(2)
        .find(|w| atoms.tag[w[0]] == atoms.tag[w[1]])
    {
        return Err(format!("atom ID {} is used twice", atoms.tag[w[0]]));
    }
    Ok(atoms
        .columns(&order)
        .into_iter()
        .map(|(n, c)| (n.to_string(), c))
        .collect())
}

/// The atoms of a restart file as this rank's local atoms. Serial: all of
/// them. With several ranks, each rank keeps the atoms whose tag modulo the
/// rank count is its rank (each atom on one rank); the caller then
/// redistributes them to the owners of their positions.
pub fn scatter_atoms(columns: Vec<(String, Column)>, comm: &dyn Comm) -> Result<Atoms, String> {
    let mut columns = columns;
    let atoms = Atoms::from_columns(|name| {
        let k = columns.iter().position(|(n, _)| n == name)?;
        Some(columns.swap_remove(k).1)
    })?;
    if let Some((name, _)) = columns.first() {
        return Err(format!(
            "the per-atom field '{name}' is not one this talus knows"
        ));
    }
    let mut tags = atoms.tag.clone();
    tags.sort_unstable();
    if let Some(w) = tags.windows(2).find(|w| w[0] == w[1]) {
        return Err(format!("atom ID {} is stored twice", w[0]));
    }
    let mut atoms = atoms;
    if comm.size() > 1 {
        let (rank, size) = (comm.rank() as i64, comm.size() as i64);
        let others: Vec<bool> = atoms.tag[..atoms.nlocal]
            .iter()
            .map(|t| t.rem_euclid(size) != rank)
            .collect();
        atoms.retain_local(&others);
    }
    Ok(atoms)
}

/// The letter of a face style (`boundary` command).
pub fn boundary_letter(b: Boundary) -> char {
    match b {
        Boundary::Periodic => 'p',
        Boundary::Fixed => 'f',
        Boundary::Shrink => 's',
        Boundary::ShrinkMin => 'm',
    }
}

/// The face style of a letter.
pub fn boundary_of(c: char) -> Option<Boundary> {
    Some(match c {
        'p' => Boundary::Periodic,
        'f' => Boundary::Fixed,
        's' => Boundary::Shrink,
        'm' => Boundary::ShrinkMin,
        _ => return None,
    })
}
