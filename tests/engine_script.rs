//! A whole script through the setup commands and the run commands: a
//! miniature of the paper's Example 1 (a layer on an inclined plane,
//! periodic in x and y, wall particles below).

use talus::input::source::SourceFile;
use talus::output::console::{Capture, Console};
use talus::simulation::{Options, Simulation};

mod common;

/// The layer of `common::LAYER`, longer (6 spacings), deeper (7 layers,
/// box to 20) and steeper (24 deg), run for 400 steps.
fn script() -> String {
    format!(
        "variable lx index 6\nvariable zhi index 20\nvariable ltop index 7\n\
         variable chute index 24\n{}thermo 100\nrun 400 post no\n",
        common::LAYER
    )
}

#[test]
fn inclined_layer_script_runs_and_shears_downslope() {
    let cap = Capture::default();
    let options = Options {
        threads: 2,
        ..Options::default()
    };
    let mut sim = Simulation::new(Console::new(Some(Box::new(cap.clone()))), options);
    sim.run_file(SourceFile::new("ex1.in", &script()))
        .unwrap_or_else(|e| panic!("{e}\n{}", cap.text()));
    let out = cap.text();
    assert!(
        out.contains("Step           Time             Dt          Atoms         KinEng"),
        "{out}"
    );
    let a = &sim.system.atoms;
    assert_eq!(a.nlocal, 72 + 192);
    // After 0.12 s at 24 deg (above atan(mu_s) = 15 deg) the layer flows
    // down +x, faster at the top than at the base: the mean velocity of the
    // top two layers exceeds that of the bottom two (measured 2.0x).
    let mean_vx = |lo: f64, hi: f64| {
        let sel: Vec<usize> = (0..a.nlocal)
            .filter(|&i| a.kind[i] == 1 && (lo..hi).contains(&a.x[i].z))
            .collect();
        sel.iter().map(|&i| a.v[i].x).sum::<f64>() / sel.len() as f64
    };
    let (base, top) = (mean_vx(-0.01, 0.015), mean_vx(0.055, 0.2));
    eprintln!("t = {}: base {base} top {top} m/s", sim.system.time);
    assert!(base > 0.0 && top > 1.2 * base, "base {base}, top {top}");
    assert!(sim.system.time > 0.1);
}
