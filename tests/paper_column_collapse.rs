//! Example 2 of Hurley & Andrade (2017): a grit column of aspect a = 2
//! collapses on a flat floor, run as users run it,
//! `talus -in inputs/paper/in.column_collapse` (nsteps auto: it stops itself
//! when the column is at rest), and measured with `talus::analysis::deposit`.
//!
//! Shortened: the periodic width is 4 particles (0.04 m) instead of the
//! paper's 0.1 m (the collapse is quasi-two-dimensional; a narrower slot
//! only averages over fewer particles, which makes the front noisier), and
//! the stop is checked every 100 steps. Everything else is Table 2: dx =
//! 0.01 m, L0 = 0.09 m, H0 = 0.18 m, rho0 = 1404, mu = 0.74, mu_b = 0.335,
//! kappa = 1e5 Pa. One collapse costs about 15 s in release on 2 cores.
//!
//! The reference values are in tests/reference/column_collapse_grit_a2.txt;
//! `TALUS_UPDATE_REFERENCE=1 cargo test --release --test
//! paper_column_collapse` rewrites them from a fresh run.

mod paper_support;
use paper_support::*;
use std::sync::OnceLock;
use talus::analysis::deposit::{deposit, Deposit, DepositParams};

const SCRIPT: &str = "inputs/paper/in.column_collapse";
const REFERENCE: &str = "tests/reference/column_collapse_grit_a2.txt";
const DX: f64 = 0.01;
const L0: f64 = 0.09;
const H0: f64 = 0.18;
const N_GRAINS: usize = 9 * 4 * 18;
/// The script's default stop speed (rms speed of the loaded grains,
/// `vstop auto` = 0.08 sqrt(g dx)), m/s.
const VSTOP: f64 = 0.0248;

/// One collapse: the deposit when the script stopped, measured along the
/// flow direction (x for the plain setup, -x for the mirrored one).
struct Collapse {
    stop_time: f64,
    at_rest: bool,
    deposit: Deposit,
    grains: usize,
    /// The deposit 0.3 s after the stop.
    later: Deposit,
    later_rms: f64,
}

fn measure(sim: &talus::simulation::Simulation, sign: f64) -> (Deposit, f64, usize) {
    let g = of_type(sim, 1);
    let a = &sim.system.atoms;
    let x: Vec<f64> = g.iter().map(|&i| sign * a.x[i].x).collect();
    let z: Vec<f64> = g.iter().map(|&i| a.x[i].z).collect();
    // Back wall at x = 0, floor at z = 0; default rules (docs/analysis.md).
    let d = deposit(&x, &z, &DepositParams::from_dx(DX, 0.0, 0.0)).expect("a deposit");
    // rms speed of the loaded grains (p > 0), as the script's stop rule.
    let loaded: Vec<usize> = g.iter().copied().filter(|&i| a.pressure[i] > 0.0).collect();
    let v2: f64 = loaded.iter().map(|&i| a.v[i].norm_squared()).sum();
    (d, (v2 / loaded.len() as f64).sqrt(), g.len())
}

fn collapse(mirror: bool) -> Collapse {
    let (mut sim, cap) = run_script(
        SCRIPT,
        &[
            ("width", "0.04"),
            ("chunk", "100"),
            ("tend", "3"),
            ("thermo", "0"),
            ("mirror", if mirror { "yes" } else { "no" }),
        ],
        2,
    );
    let sign = if mirror { -1.0 } else { 1.0 };
    let stop_time = sim.system.time;
    let at_rest = cap.text().contains("the column is at rest");
    let (deposit, _, grains) = measure(&sim, sign);
    while sim.system.time < stop_time + 0.3 {
        run_text(
            &mut sim,
            &cap,
            "run 100 post no\ndelete_atoms region lost\n",
        );
    }
    let (later, later_rms, _) = measure(&sim, sign);
    Collapse {
        stop_time,
        at_rest,
        deposit,
        grains,
        later,
        later_rms,
    }
}

fn plain() -> &'static Collapse {
    static C: OnceLock<Collapse> = OnceLock::new();
    C.get_or_init(|| collapse(false))
}

fn mirrored() -> &'static Collapse {
    static C: OnceLock<Collapse> = OnceLock::new();
    C.get_or_init(|| collapse(true))
}

/// `key value` lines of the reference file (`#` starts a comment).
fn reference() -> std::collections::BTreeMap<String, f64> {
    let text = std::fs::read_to_string(repo_path(REFERENCE)).expect("reference file");
    text.lines()
        .map(|l| l.split('#').next().unwrap().trim())
        .filter(|l| !l.is_empty())
        .map(|l| {
            let mut w = l.split_whitespace();
            let k = w.next().unwrap().to_string();
            let v: f64 = w.next().expect("a value").parse().expect("a number");
            (k, v)
        })
        .collect()
}

fn write_reference(c: &Collapse) {
    let d = &c.deposit;
    let text = format!(
        "# Grit column collapse, a = 2 (Hurley & Andrade 2017, Example 2, Table 2), from\n\
         # inputs/paper/in.column_collapse -var width 0.04 -var chunk 100 -var tend 3\n\
         # (dx = 0.01, L0 = 0.09, H0 = 0.18, 4 particles across the periodic width),\n\
         # measured by talus::analysis::deposit (DepositParams::from_dx(0.01, 0, 0)) when\n\
         # the script stopped (rms speed of the loaded grains < 0.08 sqrt(g dx)). Written by\n\
         # TALUS_UPDATE_REFERENCE=1 cargo test --release --test paper_column_collapse.\n\
         # Tolerances are in the test (tests/paper_column_collapse.rs).\n\
         runout {:.4}      # L, m (front particle centre - back wall)\n\
         height {:.4}      # H, m (top particle centre - floor)\n\
         stop_time {:.3}   # s\n\
         n_body {}         # grains in the deposit (of {})\n\
         # derived: (L - L0)/L0 = {:.3}, H0/H = {:.3}\n",
        d.runout,
        d.height,
        c.stop_time,
        d.n_body,
        c.grains,
        (d.runout - L0) / L0,
        H0 / d.height,
    );
    std::fs::create_dir_all(repo_path("tests/reference")).unwrap();
    std::fs::write(repo_path(REFERENCE), text).unwrap();
}

fn report(name: &str, c: &Collapse) {
    let d = &c.deposit;
    eprintln!(
        "{name}: stop at {:.3} s (at rest: {}), runout {:.4} m, height {:.4} m, body {} of {} grains \
         ({} lost of {N_GRAINS}); 0.3 s later: runout {:.4}, height {:.4}, rms {:.4} m/s",
        c.stop_time,
        c.at_rest,
        d.runout,
        d.height,
        d.n_body,
        c.grains,
        N_GRAINS - c.grains,
        c.later.runout,
        c.later.height,
        c.later_rms
    );
}

/// The column comes to rest and its deposit matches the reference values.
#[test]
fn grit_a2_comes_to_rest_at_the_reference_deposit() {
    let c = plain();
    report("grit a = 2", c);
    if std::env::var_os("TALUS_UPDATE_REFERENCE").is_some() {
        write_reference(c);
    }
    // At rest before the script's 3 s limit (the collapse itself is over in
    // about 3 sqrt(H0/g) = 0.4 s; measured stop 0.62-0.67 s over six
    // realizations, see below).
    assert!(
        c.at_rest && c.stop_time < 2.0,
        "no rest by {} s",
        c.stop_time
    );
    // Grains lost through or off the floor: a grain that detaches from the
    // thin front has p = 0 (no friction) and slides off, or sinks through
    // the floor's wall particles. Measured 0-2 %; bound 5 %.
    assert!(
        N_GRAINS - c.grains <= N_GRAINS / 20,
        "{} grains lost",
        N_GRAINS - c.grains
    );
    // Rest, up to the creep of the explicit scheme (docs/theory.md, 3.5):
    // 0.3 s after the stop the rms speed of the loaded grains is still below
    // the stop speed (measured 0.013 m/s), the deposit has not spread further
    // (the runout may shrink: single front grains keep detaching and sliding
    // away, up to 5.8 cm in 0.3 s), and the top has sunk by less than 8 mm
    // (measured 6.8 mm: the deposit creeps at about 1-2 cm/s at cfl 0.25,
    // 0.7 cm/s at cfl 0.125, a numerical creep, not a collapse).
    assert!(
        c.later_rms < VSTOP,
        "rms {} m/s after the stop",
        c.later_rms
    );
    assert!(
        c.later.runout <= c.deposit.runout + DX,
        "the front advanced from {} to {}",
        c.deposit.runout,
        c.later.runout
    );
    let sink = c.deposit.height - c.later.height;
    assert!((-DX / 2.0..0.008).contains(&sink), "top sank by {sink} m");
    // A collapse: the column spread and lowered.
    let d = &c.deposit;
    assert!(d.runout > 2.0 * L0 && d.height < 0.7 * H0, "{d:?}");

    let r = reference();
    // Tolerances. Runout: 4 dx. The front is one or two particles thick
    // and single front grains detach and slide away, so the front moves by
    // whole particle spacings between realizations. Any change of the
    // round-off (summation order in the pair style, the mirrored numbering,
    // kappa changed by 1e-4) gives another realization: six of them
    // (plain/mirrored x width 0.04/0.05 x kappa 1e5/1.0001e5) stopped at
    // 0.62-0.67 s with runouts of 0.362-0.409 m (mean 0.390). Height: 8 mm
    // (the same six: 0.085-0.089 m; the top creeps down by 1-2 cm/s, so the
    // stop time matters too).
    let (l_ref, h_ref) = (r["runout"], r["height"]);
    assert!(
        (d.runout - l_ref).abs() <= 4.0 * DX + 1e-9,
        "runout {} vs reference {l_ref}",
        d.runout
    );
    assert!(
        (d.height - h_ref).abs() <= 0.008,
        "height {} vs reference {h_ref}",
        d.height
    );
}

/// The same collapse mirrored (back wall on the +x side, flow toward -x)
/// gives the same deposit: the engine has no preferred direction.
#[test]
fn grit_a2_deposit_is_symmetric_under_mirroring() {
    let (p, m) = (plain(), mirrored());
    report("plain", p);
    report("mirrored", m);
    // The mirrored lattice is exactly the mirror image, but the atoms are
    // numbered in the opposite x order, so neighbour sums run in another
    // order and round-off differences grow chaotically through the
    // collapse: the two are two realizations. Same tolerances as against
    // the reference (see above): runout 4 dx (the three mirrored pairs of
    // the six realizations differed by 1.3-2.4 dx), height 8 mm (measured
    // 0.2-2.3 mm).
    assert!(m.at_rest, "mirrored run did not come to rest");
    assert!(
        (p.deposit.runout - m.deposit.runout).abs() <= 4.0 * DX + 1e-9,
        "runout {} vs mirrored {}",
        p.deposit.runout,
        m.deposit.runout
    );
    assert!(
        (p.deposit.height - m.deposit.height).abs() <= 0.008,
        "height {} vs mirrored {}",
        p.deposit.height,
        m.deposit.height
    );
    // The whole profile h(x): over the columns both deposits cover, the mean
    // absolute difference is within dx/2 (measured 1.8 mm over 36 columns;
    // single columns differ by up to a particle).
    let hp: Vec<(f64, f64)> = p
        .deposit
        .profile
        .iter()
        .filter_map(|c| c.height.map(|h| (c.x, h)))
        .collect();
    let mut diffs = Vec::new();
    for c in &m.deposit.profile {
        if let (Some(h), Some(&(_, h2))) = (
            c.height,
            hp.iter().find(|(x, _)| (x - c.x).abs() < 0.25 * DX),
        ) {
            diffs.push((h - h2).abs());
        }
    }
    let mean_diff = diffs.iter().sum::<f64>() / diffs.len() as f64;
    eprintln!(
        "profile: {} common columns, mean |dh| = {mean_diff:.4} m",
        diffs.len()
    );
    assert!(diffs.len() >= 20, "only {} common columns", diffs.len());
    assert!(
        mean_diff < DX / 2.0,
        "profiles differ by {mean_diff} m on average"
    );
}
