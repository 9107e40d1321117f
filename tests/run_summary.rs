//! The LAMMPS-style lines around a run (LAMMPS manual, "Screen and logfile
//! output"), the `cpu`/`cpuremain` thermo keywords, `-progress`, and the
//! command-line conveniences (`--version`, hints, `OMP_NUM_THREADS`), run
//! through the `talus` binary.

mod common;
use common::{run_talus, workdir, LAYER, MOVING};
use std::path::Path;
use std::process::Output;
use talus::run::summary::without_clock;

/// The `run_inclined_layer` corpus script: a layer of grains on a wall on
/// an inclined plane, with a thermo line every 10 steps.
fn layer() -> String {
    format!("{LAYER}neigh_modify    every 1 delay 0 check yes\nthermo          10\n")
}

fn talus(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Output {
    run_talus(dir, "", args, env)
}

/// Writes `script` as `in.test` in `dir` and runs it with `args`; returns
/// the log and the screen output.
fn run_script(dir: &Path, script: &str, args: &[&str]) -> (String, String) {
    let mut all = vec!["-log", "log.test"];
    all.extend_from_slice(args);
    let out = run_talus(dir, script, &all, &[]);
    let screen = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{screen}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (
        std::fs::read_to_string(dir.join("log.test")).unwrap(),
        screen,
    )
}

/// The value after `key` on the first line that starts with it.
fn value_after(text: &str, key: &str) -> String {
    let line = text
        .lines()
        .find(|l| l.starts_with(key))
        .unwrap_or_else(|| panic!("no line '{key}' in\n{text}"));
    line[key.len()..].trim().to_string()
}

#[test]
fn the_summary_has_lammps_lines_in_lammps_order_for_any_thread_count() {
    let dir = workdir("run_summary_order");
    let script = format!("{}run 20\nrun 10 post no\n", layer());
    let (one, _) = run_script(&dir, &script, &["-nt", "1"]);
    let (two, screen) = run_script(&dir, &script, &["-nt", "2", "-echo", "both"]);
    // The log and the screen say the same (with the echo on both); without
    // the clock the logs of one and two threads are the same too.
    assert_eq!(without_clock(&screen), without_clock(&two));
    assert_eq!(without_clock(&one), without_clock(&two));
    let order = [
        "Per MPI rank memory allocation (min/avg/max) = ",
        "      Step ",
        "Loop time of ",
        "Performance: ",
        "CPU use with 1 MPI tasks x 2 OpenMP threads",
        "MPI task timing breakdown:",
        "Section |  min time  |  avg time  |  max time  |%varavg| %total",
        "Pair    | ",
        "Other   |            | ",
        "Nlocal:",
        "Histogram: 1 0 0 0 0 0 0 0 0 0",
        "Nghost:",
        "Neighs:",
        "Total # of neighbors = ",
        "Ave neighs/atom = ",
        "Neighbor list builds = ",
        "Dangerous builds = ",
        "Loop time of ",
        "Total wall time: ",
    ];
    let mut from = 0;
    for want in order {
        let at = two[from..]
            .find(want)
            .unwrap_or_else(|| panic!("'{want}' missing after byte {from}:\n{two}"));
        from += at + want.len();
    }
    // Ranks x threads, as LAMMPS counts procs.
    assert!(two.contains("Loop time of "), "{two}");
    assert!(
        two.contains(" on 2 procs for 20 steps with 180 atoms\n"),
        "{two}"
    );
    // `post no`: the loop time and nothing else of the summary.
    assert_eq!(two.matches("Loop time of ").count(), 2, "{two}");
    assert_eq!(two.matches("Performance: ").count(), 1, "{two}");
    // 180 atoms, one rank: Nlocal is 180 everywhere; the neighbours per
    // atom are the total over the atom count.
    assert_eq!(
        value_after(&two, "Nlocal:"),
        "180 ave         180 max         180 min"
    );
    let total: f64 = value_after(&two, "Total # of neighbors =").parse().unwrap();
    let ave: f64 = value_after(&two, "Ave neighs/atom =").parse().unwrap();
    assert!(total > 180.0, "{two}");
    assert!((ave - total / 180.0).abs() < 1e-6 * ave, "{ave} {total}");
    // One layer falling 20 steps of ~3e-4 s under gravity moves ~2e-6 m:
    // far less than half the skin (1.5 mm), so no rebuild.
    assert_eq!(value_after(&two, "Neighbor list builds ="), "0");
    let mem: Vec<f64> = value_after(&two, "Per MPI rank memory allocation (min/avg/max) =")
        .trim_end_matches("Mbytes")
        .split('|')
        .map(|v| v.trim().parse().unwrap())
        .collect();
    // 180 atoms and 450 halo atoms at some hundreds of bytes each, and the
    // list: between 0.1 and 1 Mbyte, the same min, avg and max on one rank.
    assert!(mem[0] > 0.1 && mem[0] < 1.0, "{mem:?}");
    assert!(mem[0] == mem[1] && mem[1] == mem[2], "{mem:?}");
}

#[test]
fn dangerous_builds_are_those_on_the_first_checked_step() {
    let dir = workdir("run_summary_dangerous");
    let run = |v: &str, extra: &str| {
        let script = format!("{MOVING}{extra}run 20\n");
        run_script(&dir, &script, &["-var", "v", v, "-nt", "1"]).0
    };
    // 1 m/s for 1 ms moves 1 mm a step, more than half the skin: every
    // step rebuilds, each on the first step the check is asked.
    let fast = run("1", "");
    assert_eq!(value_after(&fast, "Neighbor list builds ="), "20", "{fast}");
    assert_eq!(value_after(&fast, "Dangerous builds ="), "20", "{fast}");
    // 0.1 m/s: 0.1 mm a step; a rebuild after the 6th step past 0.5 mm,
    // never on the first step after a build.
    let slow = run("0.1", "");
    assert_eq!(value_after(&slow, "Neighbor list builds ="), "3", "{slow}");
    assert_eq!(value_after(&slow, "Dangerous builds ="), "0", "{slow}");
    // every 2: the check is first asked 2 steps after a build; moving 2 mm
    // in them, every rebuild is dangerous.
    let every2 = run("1", "neigh_modify every 2 delay 0 check yes\n");
    assert_eq!(value_after(&every2, "Neighbor list builds ="), "10");
    assert_eq!(value_after(&every2, "Dangerous builds ="), "10");
    let unchecked = run("0.1", "neigh_modify every 5 delay 0 check no\n");
    assert_eq!(value_after(&unchecked, "Neighbor list builds ="), "4");
    assert!(unchecked.contains("\nDangerous builds not checked\n"));
}

#[test]
fn cpu_and_cpuremain_count_the_wall_time_of_the_run() {
    let dir = workdir("run_summary_cpu");
    let script = format!("{MOVING}thermo 5\nthermo_style custom step cpu cpuremain\nrun 20\n");
    let (log, _) = run_script(&dir, &script, &["-var", "v", "0.1", "-nt", "1"]);
    let rows: Vec<Vec<f64>> = log
        .lines()
        .skip_while(|l| !l.trim_start().starts_with("Step"))
        .skip(1)
        .take_while(|l| !l.starts_with("Loop time"))
        .map(|l| l.split_whitespace().map(|w| w.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 5, "{log}");
    // The set-up line has no clock yet; afterwards cpu grows, the time left
    // is the time per step so far times the steps left, 0 at the end.
    assert_eq!(rows[0][1..], [0.0, 0.0]);
    for k in 1..5 {
        assert!(rows[k][1] > 0.0 && rows[k][1] >= rows[k - 1][1], "{log}");
    }
    assert!(rows[1][2] > 0.0, "{log}");
    assert_eq!(rows[4][2], 0.0, "{log}");
}

#[test]
fn progress_prints_the_time_left_on_the_screen_only() {
    let dir = workdir("run_summary_progress");
    let script = format!("{MOVING}thermo 10\nrun 30\n");
    let (log, screen) = run_script(&dir, &script, &["-var", "v", "0.1", "-progress"]);
    let lines: Vec<&str> = screen
        .lines()
        .filter(|l| l.starts_with("Progress: "))
        .collect();
    assert_eq!(lines.len(), 3, "{screen}");
    assert!(lines[0].starts_with("Progress: step 10 of 30 (33.3%), elapsed "));
    assert!(lines[2].starts_with("Progress: step 30 of 30 (100.0%), elapsed "));
    assert!(lines[2].ends_with(", remaining 0:00:00"), "{}", lines[2]);
    assert!(!log.contains("Progress"), "{log}");
}

#[test]
fn version_and_hints_for_lammps_habits() {
    let dir = workdir("run_summary_cli");
    let version = talus(&dir, &["--version"], &[]);
    assert!(version.status.success());
    assert_eq!(
        String::from_utf8_lossy(&version.stdout),
        format!("talus {}\n", env!("CARGO_PKG_VERSION"))
    );
    let stderr = |o: &Output| String::from_utf8_lossy(&o.stderr).into_owned();
    let suffix = talus(&dir, &["-sf", "omp", "-in", "in.x"], &[]);
    assert_eq!(suffix.status.code(), Some(1));
    let text = stderr(&suffix);
    assert!(text.starts_with("ERROR: command-line option '-sf' is not needed in talus"));
    assert!(text.contains("hint: threads are set by -nt N"), "{text}");
    let package = talus(&dir, &["-pk", "omp", "4"], &[]);
    assert!(stderr(&package).contains("'-pk' is not needed in talus"));
    std::fs::write(dir.join("in.collapse"), "print hello\n").unwrap();
    let bare = talus(&dir, &["in.collapse"], &[]);
    assert_eq!(bare.status.code(), Some(1));
    assert!(
        stderr(&bare).contains("hint: did you mean -in in.collapse?"),
        "{}",
        stderr(&bare)
    );
    // A name that is no file keeps the "did you mean" of the switches.
    let typo = talus(&dir, &["-lg", "x"], &[]);
    assert!(stderr(&typo).contains("did you mean '-log'?"));
}

#[test]
fn omp_num_threads_counts_when_nt_is_absent() {
    let dir = workdir("run_summary_omp");
    let script = format!("{MOVING}run 5\n").replace("${v}", "0.1");
    let threads = |args: &[&str], omp: &str| {
        let mut all = vec!["-log", "none"];
        all.extend_from_slice(args);
        let out = run_talus(&dir, &script, &all, &[("OMP_NUM_THREADS", omp)]);
        assert!(out.status.success());
        let screen = String::from_utf8_lossy(&out.stdout).into_owned();
        let line = screen
            .lines()
            .find(|l| l.contains("CPU use with"))
            .unwrap_or_else(|| panic!("{screen}"))
            .to_string();
        (line, screen)
    };
    assert!(threads(&[], "3")
        .0
        .ends_with("1 MPI tasks x 3 OpenMP threads"));
    // -nt wins; a list gives its first number (as OpenMP reads it).
    assert!(threads(&["-nt", "2"], "3")
        .0
        .ends_with("x 2 OpenMP threads"));
    assert!(threads(&[], "2,1").0.ends_with("x 2 OpenMP threads"));
    let (_, screen) = threads(&["-nt", "1"], "many");
    assert!(!screen.contains("WARNING"), "{screen}");
    let (_, screen) = threads(&[], "many");
    assert!(
        screen.contains("WARNING: OMP_NUM_THREADS='many' is not a thread count"),
        "{screen}"
    );
}
