//! docs/tutorial.md, run as a reader runs it: `talus -in
//! inputs/tutorial/in.collapse` in an empty directory, then `talus analyze
//! deposit` and `talus analyze profile --plot` on its dump. Every number
//! the page states is read from the page itself and compared with the run,
//! so the text cannot drift from the program.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

const TALUS: &str = env!("CARGO_BIN_EXE_talus");
const DX: f64 = 0.01;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn page() -> String {
    std::fs::read_to_string(repo("docs/tutorial.md")).expect("docs/tutorial.md")
}

/// Runs talus in `dir`; its stdout, after checking the exit status.
fn talus(dir: &Path, args: &[&str]) -> String {
    let out = Command::new(TALUS)
        .args(args)
        .current_dir(dir)
        .env("OMP_NUM_THREADS", "1")
        .output()
        .expect("run talus");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "talus {args:?} failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The first line of `text` that starts with `prefix`.
fn line_starting<'a>(text: &'a str, prefix: &str) -> &'a str {
    text.lines()
        .map(str::trim)
        .find(|l| l.starts_with(prefix))
        .unwrap_or_else(|| panic!("no line starting with {prefix:?} in:\n{text}"))
}

/// The numbers of a line, in order: its words that parse as numbers once
/// brackets and punctuation around them are stripped (`(108` is 108,
/// `1.14,` is 1.14, `collapse.h5` is no number).
fn numbers(line: &str) -> Vec<f64> {
    line.split_whitespace()
        .map(|w| w.trim_matches(|c: char| "()[],;:=`".contains(c)))
        .map(|w| w.strip_suffix('.').unwrap_or(w))
        .filter_map(|w| w.parse::<f64>().ok())
        .collect()
}

fn assert_close(what: &str, page: f64, run: f64, tol: f64, why: &str) {
    assert!(
        (page - run).abs() <= tol,
        "{what}: the tutorial states {page}, the run gives {run} (tolerance {tol}: {why})"
    );
}

struct Run {
    last_line: String,
    deposit: String,
}

fn run_tutorial() -> Run {
    let dir = common::workdir("tutorial");
    let script = repo("inputs/tutorial/in.collapse");
    let screen = talus(&dir, &["-nt", "1", "-in", script.to_str().expect("path")]);
    let last_line = line_starting(&screen, "tutorial: at rest").to_string();
    // The run summary's neighbour lines, as the page prints them (the
    // builds follow the particles' displacements: the same bits, the same
    // count).
    for line in ["Neighbor list builds = ", "Dangerous builds = "] {
        assert_eq!(
            line_starting(&page(), line),
            line_starting(&screen, line),
            "the tutorial's summary line"
        );
    }
    // The page's "108 grains and 414 wall particles": the grains' group and
    // the two wall bodies, as create_atoms reports them.
    let created: Vec<f64> = screen
        .lines()
        .filter(|l| l.starts_with("Created ") && l.ends_with(" atoms"))
        .flat_map(numbers)
        .collect();
    let stated = numbers(line_starting(&page(), "The run takes about"));
    assert_eq!(created, [351.0, 63.0, 108.0], "floor, back wall, column");
    assert_eq!(
        stated[1..3],
        [created[2], created[0] + created[1]],
        "{stated:?}"
    );
    let deposit = talus(
        &dir,
        &[
            "analyze",
            "deposit",
            "collapse.h5",
            "--group",
            "grain",
            "--dx",
            "0.01",
        ],
    );
    for f in ["log.talus", "collapse.h5", "collapse.xmf"] {
        assert!(
            dir.join(f).is_file(),
            "the tutorial says the run writes {f}"
        );
    }
    talus(
        &dir,
        &[
            "analyze",
            "profile",
            "collapse.h5",
            "--group",
            "grain",
            "--dx",
            "0.01",
            "--frame",
            "0,last",
            "--plot",
            "profile.png",
        ],
    );
    let png = std::fs::read(dir.join("profile.png")).expect("profile.png");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "profile.png is a PNG file");
    Run { last_line, deposit }
}

#[test]
fn the_tutorial_states_what_its_script_and_analysis_give() {
    let text = page();
    let run = run_tutorial();

    // Same binary and input give the same bits; the tolerances let a
    // different compiler or processor move the last digits of a collapse
    // (a fifth of a spacing for positions, 2 % for times and step counts)
    // and still catch any change of the physics, which moves a deposit by
    // a spacing.
    let stated = numbers(line_starting(&text, "tutorial: at rest"));
    let last = numbers(&run.last_line);
    assert_eq!(stated.len(), 4, "{stated:?}");
    assert_eq!(last.len(), 4, "{last:?}");
    let pos = (0.2 * DX, "a fifth of a spacing");
    let time = |x: f64| 0.02 * x;
    assert_close("stop time", stated[0], last[0], time(stated[0]), "2 %");
    assert_close("steps", stated[1], last[1], time(stated[1]), "2 %");
    assert_close("front particle", stated[2], last[2], pos.0, pos.1);
    assert_close("top particle", stated[3], last[3], pos.0, pos.1);

    // talus analyze deposit: the three lines the page prints.
    for prefix in ["runout", "height"] {
        let stated = numbers(line_starting(&text, prefix));
        let got = numbers(line_starting(&run.deposit, prefix));
        assert_close(prefix, stated[0], got[0], pos.0, pos.1);
    }
    let stated = numbers(line_starting(&text, "collapse.h5 (group grain)"));
    let got = numbers(line_starting(&run.deposit, "collapse.h5 (group grain)"));
    // frame, step, t, particles, left out
    assert_eq!(stated.len(), 5, "{stated:?}");
    assert_eq!(stated[3], 108.0, "108 grains");
    assert_eq!(got[3], 108.0, "no grain lost");
    assert_eq!(got[4], 0.0, "no grain left out as flung or detached");
    assert_close(
        "dump frame",
        stated[0],
        got[0],
        1.0,
        "one frame every 500 steps",
    );

    // The normalised runout the page computes from the front particle
    // (initial centre dx/2 short of L0 = 0.06 m).
    let front0 = 0.06 - DX / 2.0;
    let ratio = (last[2] - front0) / front0;
    let stated_ratio = numbers(line_starting(&text, "here (0."))
        .last()
        .copied()
        .expect("the ratio");
    assert_close("(L - L0)/L0", stated_ratio, ratio, 0.01, "two decimals");
    // and it is near Lube et al.'s 1.2 a at a = 1 (their scatter is about
    // 10 %; 6 grains across resolve the front to a sixth of L0).
    assert!((ratio / 1.2 - 1.0).abs() < 0.15, "{ratio}");
}

#[test]
fn the_stated_neighbour_count_is_the_lattice_count() {
    // 2h = 2.4 dx on a simple cubic lattice: the sites within the support,
    // the particle itself left out.
    let mut count = 0;
    for i in -3i32..=3 {
        for j in -3i32..=3 {
            for k in -3i32..=3 {
                let r2 = (i * i + j * j + k * k) as f64;
                if r2 > 0.0 && r2 < 2.4f64 * 2.4 {
                    count += 1;
                }
            }
        }
    }
    let stated = numbers(line_starting(&page(), "| `h` (the `pair_style` argument)"));
    assert!(
        stated.contains(&(count as f64)),
        "{count} not in {stated:?}"
    );
}
