//! Restart files (LAMMPS `write_restart`, `read_restart`, `restart`):
//! the state of the simulation in an HDF5 file (feature `hdf5`; see
//! `output::restart_file` for the layout) from which a new process
//! continues bitwise as if the run had not stopped.
//!
//! Stored: units, dimension, boundary, the box, atom style and
//! `atom_modify` settings, types and masses, groups, every per-atom field,
//! step, time, time step, the pair style with its coefficients, the random
//! generators of formulas, and the state of fixes that keep one (restored
//! when the script defines a fix of the same ID and style, as in LAMMPS).
//! Not stored (as in LAMMPS): fixes themselves, computes, variables,
//! regions, lattices, neighbour settings, thermo and output settings.

use super::args::Args;
use super::setup::{unit_name, UNIT_NAMES, UNIT_STYLES};
use super::CommandEntry;
use crate::input::diagnostics::{Diagnostic, Result};
use crate::input::expr::FormulaRngs;
use crate::input::lexer::Word;
use crate::input::source::{Pos, SourceFile, SrcText};
use crate::output::restart::{gather_atoms, scatter_atoms, RestartData, SavedFix};
use crate::run::Fix;
use crate::simulation::Simulation;
use crate::system::domain::Domain;
use crate::system::groups::Groups;
use crate::system::System;
use std::path::{Path, PathBuf};

/// `write_restart FILE`.
pub const WRITE_RESTART: CommandEntry = CommandEntry {
    name: "write_restart",
    usage: "write_restart FILE",
    summary: "write the state of the simulation to an HDF5 restart file",
    run: write_restart,
};

/// `read_restart FILE`.
pub const READ_RESTART: CommandEntry = CommandEntry {
    name: "read_restart",
    usage: "read_restart FILE",
    summary: "continue a simulation from a restart file",
    run: read_restart,
};

/// `restart 0 | N ROOT | N FILE1 FILE2`.
pub const RESTART: CommandEntry = CommandEntry {
    name: "restart",
    usage: "restart 0 | restart N ROOT | restart N FILE1 FILE2",
    summary: "write restart files every N steps during runs",
    run: restart,
};

/// The `restart` settings, the pair commands to store, and the fix states
/// read from a file that wait for their fix.
#[derive(Debug, Default)]
pub struct RestartSettings {
    /// `restart N ROOT`: a series of files named by step.
    pub series: Option<(u64, String)>,
    /// `restart N FILE1 FILE2`: the two names and the one written next.
    pub toggle: Option<(u64, [String; 2], usize)>,
    /// The `pair_style` words, then each `pair_coeff`'s.
    pub pair_commands: Vec<Vec<String>>,
    /// Fix states of the last `read_restart` not claimed yet.
    pub pending: Vec<SavedFix>,
}

impl RestartSettings {
    /// The intervals of the `restart` settings in use.
    pub fn intervals(&self) -> Vec<u64> {
        let series = self.series.as_ref().map(|s| s.0);
        series
            .into_iter()
            .chain(self.toggle.as_ref().map(|t| t.0))
            .collect()
    }

    /// Whether a restart file is due at the end of `step`.
    pub fn due(&self, step: u64) -> bool {
        let hit = |n: u64| n > 0 && step.is_multiple_of(n);
        self.series.as_ref().is_some_and(|(n, _)| hit(*n))
            || self.toggle.as_ref().is_some_and(|(n, _, _)| hit(*n))
    }
}

/// Records a `pair_style` (`style` true: forget earlier words) or
/// `pair_coeff` command for restart files.
pub fn record_pair(sim: &mut Simulation, args: &Args, style: bool) {
    let mut words = vec![args.name().to_string()];
    words.extend(
        (0..args.len())
            .filter_map(|i| args.text(i))
            .map(str::to_string),
    );
    if style {
        sim.restart.pair_commands.clear();
    }
    sim.restart.pair_commands.push(words);
}

/// Gives a new fix the state stored for its ID and style by the last
/// `read_restart`, if any; returns the message to print.
pub fn restore_fix(
    sim: &mut Simulation,
    fix: &mut dyn Fix,
) -> std::result::Result<Option<String>, String> {
    let Some(k) = sim
        .restart
        .pending
        .iter()
        .position(|s| s.id == fix.id() && s.style == fix.style())
    else {
        return Ok(None);
    };
    let saved = sim.restart.pending.remove(k);
    fix.read_state(&saved.state, &mut sim.system).map_err(|e| {
        format!(
            "fix {} ({}): the state in the restart file does not fit: {e}",
            saved.id, saved.style
        )
    })?;
    Ok(Some(format!(
        "Restored the state of fix {} (style {}) from the restart file",
        saved.id, saved.style
    )))
}

/// At the start of a run: fix states nobody claimed are dropped (LAMMPS).
pub fn discard_unclaimed(sim: &mut Simulation) {
    for s in std::mem::take(&mut sim.restart.pending) {
        sim.console.line(&format!(
            "Unused restart file fix state discarded: fix {} (style {})",
            s.id, s.style
        ));
    }
}

/// Writes the restart file due at the end of the current step (called by
/// the run monitor when [`RestartSettings::due`] says so).
pub fn write_periodic(sim: &mut Simulation) -> std::result::Result<(), String> {
    let step = sim.system.step;
    let mut names = Vec::new();
    if let Some((n, root)) = &sim.restart.series {
        if step.is_multiple_of(*n) {
            names.push(series_name(root, step));
        }
    }
    if let Some((n, files, next)) = &mut sim.restart.toggle {
        if step.is_multiple_of(*n) {
            names.push(files[*next].clone());
            *next = 1 - *next;
        }
    }
    for name in names {
        write_file(sim, Path::new(&name))?;
    }
    Ok(())
}

/// The file of a `restart N ROOT` series at `step`: `*` replaced by the
/// step, else the step appended after a dot (LAMMPS).
fn series_name(root: &str, step: u64) -> String {
    if root.contains('*') {
        root.replace('*', &step.to_string())
    } else {
        format!("{root}.{step}")
    }
}

fn file_word(args: &Args, i: usize) -> Result<String> {
    let name = args.str(i, "a file name")?;
    if name.contains('%') {
        return Err(args
            .error_at(
                i,
                format!("'{name}': per-rank restart files (%) are not supported"),
            )
            .hint("talus writes one file for any number of ranks: drop the %"));
    }
    Ok(name.to_string())
}

fn write_restart(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(1, 1)?;
    let name = file_word(args, 0)?.replace('*', &sim.system.step.to_string());
    wrap_atoms(sim);
    write_file(sim, Path::new(&name)).map_err(|m| args.error_at(0, m))
}

/// Wraps the local atoms into the periodic box (LAMMPS `write_restart`
/// does `pbc()`), as the re-neighbouring of a run does on the steps where
/// `restart` writes, so that a run continued in this process and one
/// continued from the file start from the same positions. A run set up
/// before must set up again.
fn wrap_atoms(sim: &mut Simulation) {
    let Some(domain) = sim.system.domain.as_ref() else {
        return;
    };
    let atoms = &mut sim.system.atoms;
    let mut moved = false;
    for i in 0..atoms.nlocal {
        let before = atoms.image[i];
        domain.wrap(&mut atoms.x[i], &mut atoms.image[i]);
        moved |= atoms.image[i] != before;
    }
    if moved {
        sim.engine.invalidate();
    }
}

fn restart(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(1, 3)?;
    if args.text(0).is_some_and(|t| t.starts_with("v_")) {
        return Err(args
            .error_at(0, "restart with a variable interval is not supported")
            .expected("a number of steps"));
    }
    let n = args.count_arg(0, "the steps between restart files")?;
    if n == 0 {
        args.count(1, 1)?;
        sim.restart.series = None;
        sim.restart.toggle = None;
        sim.engine.reneighbor_every.clear();
        return Ok(());
    }
    enum Setting {
        Series(String),
        Toggle([String; 2]),
    }
    let setting = match args.len() {
        1 => {
            return Err(args
                .error("restart N needs a file name")
                .expected("restart N ROOT or restart N FILE1 FILE2"))
        }
        2 => Setting::Series(file_word(args, 1)?),
        _ => {
            let files = [file_word(args, 1)?, file_word(args, 2)?];
            if files[0] == files[1] {
                return Err(args.error_at(2, "the two restart files must differ"));
            }
            Setting::Toggle(files)
        }
    };
    if cfg!(not(feature = "hdf5")) {
        return Err(no_hdf5(args));
    }
    match setting {
        Setting::Series(root) => sim.restart.series = Some((n, root)),
        Setting::Toggle(files) => sim.restart.toggle = Some((n, files, 0)),
    }
    sim.engine.reneighbor_every = sim.restart.intervals();
    Ok(())
}

fn no_hdf5(args: &Args) -> Diagnostic {
    args.error("restart files need HDF5, and this talus was built without it")
        .hint("rebuild with the hdf5 feature (cargo build --features hdf5)")
}

/// Everything of `sim` a restart file holds.
fn capture(sim: &Simulation) -> std::result::Result<RestartData, String> {
    let system = &sim.system;
    let domain = system
        .domain
        .as_ref()
        .ok_or("there is no simulation box yet: use create_box or read_restart first")?;
    let mut fixes: Vec<SavedFix> = sim
        .engine
        .fixes
        .iter()
        .filter_map(|f| {
            f.write_state().map(|state| SavedFix {
                id: f.id().to_string(),
                style: f.style().to_string(),
                state,
            })
        })
        .collect();
    // States read from a file and not claimed yet stay for the next file.
    fixes.extend(
        sim.restart
            .pending
            .iter()
            .filter(|p| sim.engine.fix(&p.id).is_none())
            .cloned(),
    );
    Ok(RestartData {
        writer: format!("talus {}", env!("CARGO_PKG_VERSION")),
        units: unit_name(system.units).to_string(),
        atom_style: system.atom_style.clone(),
        atom_modify: system.atom_modify.clone(),
        domain: domain.state(),
        ntypes: system.ntypes,
        type_mass: system.type_mass.clone(),
        groups: system.groups.by_bit().to_vec(),
        step: system.step,
        time: system.time,
        dt: system.dt,
        pair: sim.restart.pair_commands.clone(),
        rng: sim.rngs.state(),
        fixes,
        atoms: gather_atoms(&system.atoms, sim.engine.comm.as_ref())?,
    })
}

#[cfg(feature = "hdf5")]
fn write_file(sim: &mut Simulation, path: &Path) -> std::result::Result<(), String> {
    // Every rank takes part in the gather; rank 0 writes the one file.
    let data = capture(sim)?;
    if !sim.console.writer {
        return Ok(());
    }
    crate::output::restart_file::write(path, &data)
}

#[cfg(not(feature = "hdf5"))]
fn write_file(sim: &mut Simulation, path: &Path) -> std::result::Result<(), String> {
    capture(sim)?;
    Err(format!(
        "cannot write '{}': restart files need HDF5, and this talus was built without it",
        path.display()
    ))
}

fn read_restart(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(1, 1)?;
    if sim.system.domain.is_some() {
        return Err(args
            .error("read_restart after the simulation box is defined")
            .hint("read the restart file first, or use clear before it"));
    }
    let pattern = file_word(args, 0)?;
    let path = if pattern.contains('*') {
        latest(&pattern).map_err(|m| args.error_at(0, m))?
    } else {
        PathBuf::from(&pattern)
    };
    check_file(&path).map_err(|m| args.error_at(0, m))?;
    let data = read_file(&path).map_err(|m| args.error_at(0, m))?;
    let natoms = data.natoms();
    apply(sim, data, &path)
        .map_err(|m| args.error_at(0, format!("restart file '{}': {m}", path.display())))?;
    let d = sim.system.domain.as_ref().map(Domain::state);
    if let Some(b) = d {
        sim.console.line(&format!(
            "Read restart file '{}': step {}, {natoms} atoms, box ({} {} {}) to ({} {} {})",
            path.display(),
            sim.system.step,
            b.lo.x,
            b.lo.y,
            b.lo.z,
            b.hi.x,
            b.hi.y,
            b.hi.z
        ));
    }
    Ok(())
}

#[cfg(feature = "hdf5")]
fn read_file(path: &Path) -> std::result::Result<RestartData, String> {
    crate::output::restart_file::read(path)
}

#[cfg(not(feature = "hdf5"))]
fn read_file(path: &Path) -> std::result::Result<RestartData, String> {
    Err(format!(
        "cannot read '{}': restart files need HDF5, and this talus was built without it",
        path.display()
    ))
}

/// The HDF5 signature, at the start of the file or of a 512, 1024, 2048 ...
/// byte user block.
const HDF5_SIGNATURE: &[u8; 8] = b"\x89HDF\r\n\x1a\n";

/// Checks that `path` exists and is an HDF5 file (also without HDF5
/// support, so that the diagnostic is the same in every build).
fn check_file(path: &Path) -> std::result::Result<(), String> {
    use std::io::{Read, Seek, SeekFrom};
    let name = path.display();
    let mut file = std::fs::File::open(path)
        .map_err(|_| format!("restart file '{name}' does not exist or cannot be opened"))?;
    let len = file.metadata().map(|m| m.len()).unwrap_or(0);
    let mut offset = 0u64;
    while offset + 8 <= len {
        let mut head = [0u8; 8];
        let read = file
            .seek(SeekFrom::Start(offset))
            .and_then(|_| file.read_exact(&mut head));
        if read.is_ok() && &head == HDF5_SIGNATURE {
            return Ok(());
        }
        offset = if offset == 0 { 512 } else { 2 * offset };
    }
    Err(format!(
        "cannot open restart file '{name}': not an HDF5 file (no HDF5 signature)"
    ))
}

/// The file matching `pattern` (one `*`) with the largest step (LAMMPS).
fn latest(pattern: &str) -> std::result::Result<PathBuf, String> {
    let path = Path::new(pattern);
    let file = path
        .file_name()
        .and_then(|f| f.to_str())
        .filter(|f| f.matches('*').count() == 1)
        .ok_or_else(|| format!("'{pattern}': the * must be in the file name, once"))?;
    let (pre, post) = file.split_once('*').unwrap_or((file, ""));
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let entries =
        std::fs::read_dir(&dir).map_err(|e| format!("cannot list {}: {e}", dir.display()))?;
    let best = entries
        .filter_map(|e| {
            let name = e.ok()?.file_name().into_string().ok()?;
            let mid = name.strip_prefix(pre)?.strip_suffix(post)?;
            let step: u64 = (!mid.is_empty() && mid.bytes().all(|b| b.is_ascii_digit()))
                .then(|| mid.parse().ok())??;
            Some((step, name))
        })
        .max();
    best.map(|(_, name)| dir.join(name))
        .ok_or_else(|| format!("no file matches '{pattern}'"))
}

/// Puts the content of a restart file into `sim`.
fn apply(sim: &mut Simulation, data: RestartData, path: &Path) -> std::result::Result<(), String> {
    let units = UNIT_NAMES
        .iter()
        .position(|n| *n == data.units)
        .map(|k| UNIT_STYLES[k])
        .ok_or_else(|| format!("unknown units '{}'", data.units))?;
    let domain = Domain::from_state(&data.domain)?;
    if data.type_mass.len() != data.ntypes {
        return Err("the masses do not match the atom types".into());
    }
    if !(data.dt.is_finite() && data.dt > 0.0 && data.time.is_finite()) {
        return Err(format!(
            "invalid time {} or time step {}",
            data.time, data.dt
        ));
    }
    let groups = Groups::from_bits(data.groups)?;
    let atoms = scatter_atoms(data.atoms, sim.engine.comm.as_ref())?;
    if let Some(bad) = (0..atoms.nlocal).find(|&i| {
        atoms.kind[i] < 1 || atoms.kind[i] as usize > data.ntypes || atoms.mask[i] & 1 == 0
    }) {
        return Err(format!(
            "atom {} has type {} (of {}) or is not in group all",
            atoms.tag[bad], atoms.kind[bad], data.ntypes
        ));
    }
    let rngs = FormulaRngs::from_state(sim.rngs.rank, &data.rng)?;
    sim.system = System {
        units,
        dimension: data.domain.dimension,
        boundary: data.domain.boundary,
        domain: Some(domain),
        atoms,
        ntypes: data.ntypes,
        type_mass: data.type_mass,
        groups,
        step: data.step,
        time: data.time,
        dt: data.dt,
        atom_style: data.atom_style,
        atom_modify: data.atom_modify,
        ..System::default()
    };
    sim.rngs = rngs;
    if let Some(domain) = sim.system.domain.as_ref() {
        // Under MPI, atoms go to the ranks that own their positions.
        let comm = &mut sim.engine.comm;
        comm.setup(domain).map_err(|e| e.to_string())?;
        comm.redistribute(&mut sim.system.atoms, domain)
            .map_err(|e| e.to_string())?;
    }
    sim.restart.pending = data.fixes;
    sim.restart.pair_commands.clear();
    for (k, words) in data.pair.iter().enumerate() {
        replay(
            sim,
            words,
            &format!("{} (pair command {})", path.display(), k + 1),
        )
        .map_err(|e| format!("replaying '{}': {}", words.join(" "), e.message))?;
    }
    Ok(())
}

/// Executes a stored command given as words.
fn replay(sim: &mut Simulation, words: &[String], origin: &str) -> Result<()> {
    let file = SourceFile::new(origin, &words.join(" "));
    let mut col = 1;
    let words = words
        .iter()
        .map(|w| {
            let mut src = SrcText::empty(file.clone());
            src.push_str_at(w, Pos { line: 1, col });
            col += w.len() as u32 + 1;
            Word { src, quoted: false }
        })
        .collect();
    sim.execute_words(words)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_names_follow_lammps() {
        assert_eq!(series_name("snap.*.h5", 1200), "snap.1200.h5");
        assert_eq!(series_name("poly.restart", 50), "poly.restart.50");
    }

    #[test]
    fn the_latest_file_of_a_pattern_is_the_largest_step() {
        let dir = std::env::temp_dir().join(format!("talus-latest-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for name in [
            "s.90.h5",
            "s.1000.h5",
            "s.200.h5",
            "s.x.h5",
            "s..h5",
            "t.5000.h5",
        ] {
            std::fs::write(dir.join(name), "").unwrap();
        }
        let pattern = dir.join("s.*.h5").display().to_string();
        assert_eq!(latest(&pattern), Ok(dir.join("s.1000.h5")));
        let none = dir.join("u.*.h5").display().to_string();
        assert!(latest(&none).unwrap_err().contains("no file matches"));
        let deep = dir.join("*").join("s.h5").display().to_string();
        assert!(latest(&deep).unwrap_err().contains("in the file name"));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn restart_steps_are_multiples_of_either_interval() {
        let s = RestartSettings {
            series: Some((300, "a".into())),
            toggle: Some((200, ["b".into(), "c".into()], 0)),
            ..RestartSettings::default()
        };
        let due: Vec<u64> = (1..=1200).filter(|&t| s.due(t)).collect();
        assert_eq!(due, [200, 300, 400, 600, 800, 900, 1000, 1200]);
        assert_eq!(s.intervals(), [300, 200]);
    }
}
