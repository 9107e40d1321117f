//! Restart files (`write_restart`, `read_restart`, `restart N`): a run
//! continued from a file in a new process ends bitwise where the
//! uninterrupted run ends, for a small granular column collapse with
//! adaptive time steps (fix dt/sph), gravity, a shaking floor of SPH wall
//! particles (fix move with its wall region) and a periodic x boundary
//! that atoms cross (image flags), with a running time average.
//!
//! As in LAMMPS, a run re-neighbours (wraps atoms into the periodic box)
//! on the steps where `restart` writes a file, and the set-up of every run
//! wraps them: the uninterrupted reference run is therefore the one that
//! writes restart files at the step where the other run stops.
//!
//! The final states are compared through the restart files the runs write
//! at their end: every per-atom field (positions, velocities, densities,
//! stresses, strain rates, friction, forces ...), step, time and time
//! step, bit for bit.

#![cfg(feature = "hdf5")]

use std::path::{Path, PathBuf};
use std::process::Command;
use talus::output::restart::RestartData;
use talus::output::restart_file;
use talus::system::atoms::Column;

/// The box, atoms and pair style (what a restart file stores).
const SYSTEM: &str = "\
units           si
dimension       2
boundary        p f p
atom_style      sph
lattice         sq 0.01
region          box block 0 20 -4 14 -0.5 0.5
create_box      2 box
region          wallr block INF INF -3.5 -0.5 INF INF
region          col block 13.5 19.5 -0.1 8 INF INF
create_atoms    2 region wallr
create_atoms    1 region col
mass            * $(1550*0.01^2)
set             type * sph/rho 1550
group           wall type 2
group           grain type 1
pair_style      sph/granular 0.012
pair_coeff      * * rho0 1550 kappa 1e5 mu_s 0.268 mu_p 0.557 dstar 15
pair_coeff      2 2 wall yes
";

/// What the script gives again after `read_restart` (LAMMPS: regions,
/// neighbour settings, fixes and thermo are not stored).
const SETTINGS: &str = "\
region          surface block INF INF INF -0.005 INF INF units box
neighbor        0.003 bin
neigh_modify    every 1 delay 0 check yes
fix             w wall sph/wall surface
fix             g grain gravity 9.81 vector 0 -1 0
fix             i grain sph/granular
fix             dt all dt/sph
fix             e all enforce2d
fix             m wall move wiggle 0.0005 0 0 0.04 units box region surface
variable        t equal time
fix             av all ave/time 10 2 100 v_t ave running
thermo          100
";

/// Serializes the tests: HDF5 opens files without `O_CLOEXEC`, so a talus
/// child spawned by one test while another test holds an HDF5 file would
/// keep that file's lock until it exits.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|p| p.into_inner())
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("talus-restart-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Runs `script` with talus in `dir` (a new process); returns the exit
/// status and the screen output.
fn talus(dir: &Path, name: &str, script: &str) -> (i32, String) {
    std::fs::write(dir.join(name), script).expect("write script");
    let out = Command::new(env!("CARGO_BIN_EXE_talus"))
        .current_dir(dir)
        .args(["-in", name, "-log", "none"])
        .output()
        .expect("talus runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.code().unwrap_or(-1), text)
}

fn talus_ok(dir: &Path, name: &str, script: &str) -> String {
    let (code, text) = talus(dir, name, script);
    assert_eq!(code, 0, "{name} failed:\n{text}");
    text
}

fn read(dir: &Path, file: &str) -> RestartData {
    restart_file::read(&dir.join(file)).unwrap_or_else(|e| panic!("{e}"))
}

fn column<'a>(d: &'a RestartData, name: &str) -> &'a Column {
    &d.atoms.iter().find(|(n, _)| n == name).expect(name).1
}

fn reals<'a>(d: &'a RestartData, name: &str) -> &'a [f64] {
    match column(d, name) {
        Column::Real { data, .. } => data,
        Column::Int { .. } => panic!("{name} is not real"),
    }
}

/// Every per-atom field, the clock and the fix states, bit for bit.
fn assert_same_state(a: &RestartData, b: &RestartData) {
    assert_eq!(a.step, b.step, "step");
    assert_eq!(
        a.time.to_bits(),
        b.time.to_bits(),
        "time {} {}",
        a.time,
        b.time
    );
    assert_eq!(a.dt.to_bits(), b.dt.to_bits(), "dt {} {}", a.dt, b.dt);
    assert_eq!(a.atoms.len(), b.atoms.len(), "fields");
    for ((na, ca), (nb, cb)) in a.atoms.iter().zip(&b.atoms) {
        assert_eq!(na, nb);
        match (ca, cb) {
            (
                Column::Real {
                    width: wa,
                    data: da,
                },
                Column::Real {
                    width: wb,
                    data: db,
                },
            ) => {
                assert_eq!(wa, wb, "{na}");
                let bits = |d: &[f64]| d.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                let first = da
                    .iter()
                    .zip(db)
                    .position(|(x, y)| x.to_bits() != y.to_bits());
                assert!(
                    bits(da) == bits(db),
                    "field {na} differs first at value {first:?}: {:?} vs {:?}",
                    first.map(|k| da[k]),
                    first.map(|k| db[k])
                );
            }
            _ => assert_eq!(ca, cb, "field {na}"),
        }
    }
    assert_eq!(a.fixes, b.fixes, "fix states");
    assert_eq!(a.groups, b.groups);
    assert_eq!(a.domain, b.domain);
}

#[test]
fn a_run_continued_from_a_restart_file_is_bitwise_the_uninterrupted_run() {
    let _serial = serial();
    let dir = scratch("continue");
    talus_ok(
        &dir,
        "whole.in",
        &format!("{SYSTEM}{SETTINGS}restart 200 snap.*.h5\nrun 400\n"),
    );
    talus_ok(
        &dir,
        "first.in",
        &format!("{SYSTEM}{SETTINGS}restart 200 part.*.h5\nrun 200\n"),
    );
    let out = talus_ok(
        &dir,
        "second.in",
        &format!("read_restart part.200.h5\n{SETTINGS}restart 200 part.*.h5\nrun 200\n"),
    );
    for fix in ["dt (style dt/sph)", "m (style move)", "av (style ave/time)"] {
        assert!(
            out.contains(&format!("Restored the state of fix {fix}")),
            "{fix}: {out}"
        );
    }
    let (half, end) = (read(&dir, "part.200.h5"), read(&dir, "part.400.h5"));
    assert_same_state(&read(&dir, "snap.200.h5"), &half);
    assert_same_state(&read(&dir, "snap.400.h5"), &end);

    // The case is not trivial: 114 atoms, the grains moved by more than a
    // particle spacing, some atoms crossed the periodic x boundary, the
    // time step adapted, the friction state and the average are non-zero.
    assert_eq!((end.step, end.natoms()), (400, 114));
    let moved = reals(&half, "x")
        .iter()
        .zip(reals(&end, "x"))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(moved > 0.01, "largest move {moved}");
    let Column::Int { data: image, .. } = column(&end, "image") else {
        panic!("image flags are integers");
    };
    assert!(image.iter().any(|&i| i != 0), "no atom crossed x");
    assert_ne!(half.dt.to_bits(), end.dt.to_bits(), "dt did not adapt");
    assert!(reals(&end, "mu").iter().any(|&m| m > 0.0));
    let average = end
        .fixes
        .iter()
        .find(|f| f.id == "av")
        .expect("ave/time state");
    assert!(average.state.reals.iter().any(|&v| v > 0.0));

    // `*` reads the file with the largest step.
    let out = talus_ok(
        &dir,
        "latest.in",
        "read_restart snap.*.h5\nprint \"at step $(step)\"\n",
    );
    assert!(out.contains("at step 400"), "{out}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn write_restart_between_runs_continues_as_the_same_process_would() {
    let _serial = serial();
    let dir = scratch("between");
    talus_ok(
        &dir,
        "same.in",
        &format!(
            "{SYSTEM}{SETTINGS}run 200\nwrite_restart mid.h5\nrun 200\nwrite_restart same.h5\n"
        ),
    );
    talus_ok(
        &dir,
        "new.in",
        &format!("read_restart mid.h5\n{SETTINGS}run 200\nwrite_restart new.h5\n"),
    );
    let (same, new) = (read(&dir, "same.h5"), read(&dir, "new.h5"));
    assert_eq!(same.step, 400);
    assert_same_state(&same, &new);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn restart_with_two_files_alternates_and_each_file_continues_bitwise() {
    let _serial = serial();
    let dir = scratch("toggle");
    talus_ok(
        &dir,
        "whole.in",
        &format!("{SYSTEM}{SETTINGS}restart 100 a.h5 b.h5\nrun 400\n"),
    );
    // a.h5 got steps 100 and 300, b.h5 steps 200 and 400.
    let (a, b) = (read(&dir, "a.h5"), read(&dir, "b.h5"));
    assert_eq!((a.step, b.step), (300, 400));
    talus_ok(
        &dir,
        "rest.in",
        &format!("read_restart a.h5\n{SETTINGS}restart 100 c.h5 d.h5\nrun 100\n"),
    );
    assert_same_state(&b, &read(&dir, "c.h5"));
    assert!(!dir.join("d.h5").exists());
    // Each file was replaced by a rename: no temporary file is left.
    let names: Vec<String> = std::fs::read_dir(&dir)
        .expect("list")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .collect();
    assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn damaged_restart_files_are_refused_with_a_diagnostic() {
    let _serial = serial();
    let dir = scratch("damaged");
    talus_ok(
        &dir,
        "write.in",
        &format!("{SYSTEM}{SETTINGS}run 5\nwrite_restart good.h5\n"),
    );
    let good = std::fs::read(dir.join("good.h5")).expect("read");
    std::fs::write(dir.join("cut.h5"), &good[..good.len() / 2]).expect("write");
    let (code, out) = talus(&dir, "cut.in", "read_restart cut.h5\n");
    assert_eq!(code, 1, "{out}");
    assert!(out.starts_with("ERROR: read_restart:") || out.contains("\nERROR: read_restart:"));
    assert!(out.contains("restart file 'cut.h5'"), "{out}");
    assert!(!out.contains("panicked"), "{out}");

    std::fs::copy(dir.join("good.h5"), dir.join("no_rho.h5")).expect("copy");
    hdf5::File::open_rw(dir.join("no_rho.h5"))
        .and_then(|f| f.unlink("atoms/rho"))
        .expect("unlink");
    let (code, out) = talus(&dir, "no_rho.in", "read_restart no_rho.h5\n");
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("the per-atom field 'rho' is missing"), "{out}");

    // A fix state that does not fit the fix defined again is an error at
    // the fix command; an unclaimed state is dropped at the next run.
    let two = SETTINGS.replace("ave/time 10 2 100 v_t", "ave/time 10 2 100 v_t v_t");
    let (code, out) = talus(&dir, "misfit.in", &format!("read_restart good.h5\n{two}"));
    assert_eq!(code, 1, "{out}");
    assert!(
        out.contains("fix av (ave/time): the state in the restart file does not fit: 1 values were averaged, the fix now averages 2"),
        "{out}"
    );
    let no_dt = SETTINGS.replace("fix             dt all dt/sph\n", "");
    let out = talus_ok(
        &dir,
        "unclaimed.in",
        &format!("read_restart good.h5\n{no_dt}run 0\n"),
    );
    assert!(
        out.contains("Unused restart file fix state discarded: fix dt (style dt/sph)"),
        "{out}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
