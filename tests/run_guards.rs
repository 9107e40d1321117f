//! Warnings that do not stop a run (a fixed time step above the stability
//! limit, an initial summation density far from rho0, atoms lost through a
//! fixed face under `thermo_modify lost warn`), their summary at the end of
//! the output, and the log file: an unwritable one is an error, and it is
//! flushed at every thermo line.

mod common;
use common::{run_talus, workdir, LAYER, MOVING};
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The two atoms of [`MOVING`] at 1 m/s towards the fixed face at
/// x = 0.7 m: atom 2 crosses it at step 100, atom 1 at step 200.
fn leaving() -> String {
    format!("{MOVING}thermo          50\n").replace("${v}", "1")
}

fn talus(dir: &Path, script: &str, log: &str) -> Output {
    run_talus(dir, script, &["-log", log, "-nt", "1"], &[])
}

/// Runs `script`, which must succeed; returns the log.
fn log_of(dir: &Path, script: &str) -> String {
    let out = talus(dir, script, "log.test");
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read_to_string(dir.join("log.test")).unwrap()
}

/// The layer of [`LAYER`] with the grains' mass `mass` and, instead of
/// `fix dt/sph`, the time-step command `step`, for 10 steps.
fn layer(mass: &str, step: &str) -> String {
    format!("{LAYER}set type 1 mass {mass}\nunfix dt\n{step}\nthermo 10\nrun 10\n")
}

fn warnings(log: &str) -> Vec<&str> {
    log.lines().filter(|l| l.starts_with("WARNING: ")).collect()
}

#[test]
fn a_fixed_timestep_above_the_limit_of_dt_sph_warns() {
    let dir = workdir("run_guards_dt");
    let mass = "$(1550*v_dx^3)";
    // fix dt/sph's first step is the limit the warning names.
    let adaptive = log_of(&dir, &layer(mass, "fix dt all dt/sph"));
    assert!(warnings(&adaptive).is_empty(), "{adaptive}");
    let first_dt: f64 = adaptive
        .lines()
        .find(|l| l.trim_start().starts_with("0 "))
        .and_then(|l| l.split_whitespace().nth(2))
        .unwrap()
        .parse()
        .unwrap();
    let limit = talus::run::thermo::format_g(first_dt, 6);
    let fast = log_of(&dir, &layer(mass, "timestep 0.001"));
    let w = warnings(&fast);
    assert_eq!(w.len(), 1, "{fast}");
    assert!(
        w[0].starts_with(&format!(
            "WARNING: timestep 0.001 is above the stability limit {limit} of pair sph/granular"
        )),
        "{} vs {limit}",
        w[0]
    );
    // Repeated at the end, before the wall time.
    let tail: Vec<&str> = fast.lines().rev().take(3).collect();
    assert!(tail[0].starts_with("Total wall time"), "{fast}");
    assert_eq!(tail[1], format!("  {}", w[0]));
    assert_eq!(tail[2], "1 warning:");
    // Below the limit: silent.
    let slow = log_of(&dir, &layer(mass, "timestep 0.0002"));
    assert!(warnings(&slow).is_empty(), "{slow}");
    assert!(!slow.contains("warning"), "{slow}");
}

#[test]
fn an_initial_density_far_from_rho0_warns() {
    let dir = workdir("run_guards_density");
    let step = "fix dt all dt/sph";
    // A mass 1000 times too large: the sum is 1000 rho0 in the interior.
    let heavy = log_of(&dir, &layer("$(1550000*v_dx^3)", step));
    let w = warnings(&heavy);
    assert_eq!(w.len(), 1, "{heavy}");
    assert!(
        w[0].starts_with("WARNING: atoms of type 1: initial summation density up to 1.55"),
        "{}",
        w[0]
    );
    assert!(
        w[0].contains("% above rho0 1550 of pair sph/granular"),
        "{}",
        w[0]
    );
    // 10 % light: the grains' own sum (1.0008 rho0 on this lattice) is
    // 9.9 % low; next to the floor the walls' share (their mass unchanged)
    // raises the largest sum, but not to within 5 %.
    let light = log_of(&dir, &layer("$(0.9*1550*v_dx^3)", step));
    let w = warnings(&light);
    assert_eq!(w.len(), 1, "{light}");
    let percent: f64 = w[0]
        .split(" is ")
        .nth(1)
        .and_then(|r| r.split('%').next())
        .unwrap()
        .parse()
        .unwrap();
    assert!(percent > 5.0 && percent <= 9.9, "{}", w[0]);
    assert!(w[0].contains("% below rho0 1550 "), "{}", w[0]);
    // 4 % heavy is within the 5 % tolerance.
    let close = log_of(&dir, &layer("$(1.04*1550*v_dx^3)", step));
    assert!(warnings(&close).is_empty(), "{close}");
}

/// The atom counts of the thermo lines.
fn atom_counts(log: &str) -> Vec<u64> {
    log.lines()
        .filter_map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            let numbers = w.iter().all(|t| t.parse::<f64>().is_ok());
            (w.len() == 5 && numbers).then(|| w[3].parse().unwrap())
        })
        .collect()
}

#[test]
fn atoms_lost_through_a_fixed_face_warn_once_with_lost_warn() {
    let dir = workdir("run_guards_lost");
    let warned = log_of(
        &dir,
        &format!("{}thermo_modify lost warn\nrun 200\n", leaving()),
    );
    assert_eq!(atom_counts(&warned), [2, 2, 1, 1, 0], "{warned}");
    // LAMMPS warns once, at the first line with fewer atoms.
    assert_eq!(
        warnings(&warned),
        ["WARNING: Lost atoms: original 2 current 1"],
        "{warned}"
    );
    assert!(warned.contains("\n1 warning:\n  WARNING: Lost atoms: original 2 current 1\n"));
    assert!(warned.contains(" for 200 steps with 0 atoms\n"), "{warned}");
    let ignored = log_of(
        &dir,
        &format!("{}thermo_modify lost ignore\nrun 200\n", leaving()),
    );
    assert_eq!(atom_counts(&ignored), [2, 2, 1, 1, 0]);
    assert!(warnings(&ignored).is_empty(), "{ignored}");
    // The default (lost error) stops at the step the atom leaves.
    let stopped = talus(&dir, &format!("{}run 200\n", leaving()), "none");
    assert_eq!(stopped.status.code(), Some(1));
    let screen = String::from_utf8_lossy(&stopped.stdout);
    assert!(
        screen
            .contains("run unstable at step 100: atom 2 left the box through the fixed x boundary"),
        "{screen}"
    );
}

#[test]
fn a_log_that_cannot_be_written_is_an_error() {
    let dir = workdir("run_guards_full");
    // With a run: the first thermo line cannot be flushed.
    let out = talus(&dir, &format!("{}run 10\n", leaving()), "/dev/full");
    assert_eq!(out.status.code(), Some(1));
    let screen = String::from_utf8_lossy(&out.stdout);
    assert!(
        screen.contains("ERROR: run: cannot write log file '/dev/full': No space left on device"),
        "{screen}"
    );
    // Without a run: at the end, on standard error.
    let out = talus(&dir, "print hello\n", "/dev/full");
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.starts_with("ERROR: cannot write log file '/dev/full'"),
        "{err}"
    );
}

#[test]
fn the_log_holds_each_thermo_line_while_the_run_goes_on() {
    let dir = workdir("run_guards_flush");
    // A run far longer than the test waits; the log is read while it runs.
    let script = format!("{MOVING}thermo          100000\n").replace("${v}", "0");
    std::fs::write(dir.join("in.test"), format!("{script}run 2000000000\n")).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_talus"))
        .current_dir(&dir)
        .args(["-in", "in.test", "-log", "log.test", "-nt", "1"])
        .stdout(Stdio::null())
        .spawn()
        .expect("talus starts");
    // A thermo line every ~0.2 s (2 atoms, ~2 us a step). Flushed at each
    // line, the log shows the second one when it is among the last few; a
    // log buffered until 8 KiB would show it only with some 100 others.
    let deadline = Instant::now() + Duration::from_secs(300);
    let mut lines_when_seen = None;
    while Instant::now() < deadline && lines_when_seen.is_none() {
        std::thread::sleep(Duration::from_millis(20));
        let log = std::fs::read_to_string(dir.join("log.test")).unwrap_or_default();
        let rows = atom_counts(&log).len();
        let seen = log
            .lines()
            .any(|l| l.split_whitespace().next() == Some("100000"));
        lines_when_seen = seen.then_some(rows);
    }
    child.kill().ok();
    child.wait().ok();
    let rows = lines_when_seen.expect("the log never showed the line of step 100000");
    assert!(rows <= 5, "{rows} thermo lines when the second appeared");
}
