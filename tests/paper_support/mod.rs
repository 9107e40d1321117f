//! Helpers of the paper tests (tests/paper_*.rs): run a script of
//! inputs/paper/ with index-variable overrides, as `talus -in FILE -var
//! NAME VALUE ...` does, and pick atoms out of the result.

#![allow(dead_code)]

use std::path::PathBuf;
use talus::input::source::SourceFile;
use talus::input::variables::Variable;
use talus::output::console::{Capture, Console};
use talus::simulation::{Options, Simulation};

/// Path of a file of the repository.
pub fn repo_path(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// A fresh simulation with `threads` workers, screen output captured.
pub fn new_simulation(threads: usize) -> (Simulation, Capture) {
    let cap = Capture::default();
    let options = Options {
        threads,
        ..Options::default()
    };
    (
        Simulation::new(Console::new(Some(Box::new(cap.clone()))), options),
        cap,
    )
}

/// Defines the index variables of `vars` as `-var NAME VALUE` does.
pub fn define_vars(sim: &mut Simulation, vars: &[(&str, &str)]) {
    for (name, value) in vars {
        let var = Variable::Index {
            values: value.split_whitespace().map(str::to_string).collect(),
            current: 0,
        };
        sim.vars.define(name, var).expect("new variable");
    }
}

/// Runs the script `rel` (a path under the repository root) with the
/// `-var` overrides `vars`; panics with the screen output on an error.
/// The paper scripts' default h5md dump is off (`dump none`) unless `vars`
/// names a dump file.
pub fn run_script(rel: &str, vars: &[(&str, &str)], threads: usize) -> (Simulation, Capture) {
    let (mut sim, cap) = new_simulation(threads);
    define_vars(&mut sim, vars);
    if !vars.iter().any(|(name, _)| *name == "dump") {
        define_vars(&mut sim, &[("dump", "none")]);
    }
    let path = repo_path(rel);
    let text = std::fs::read_to_string(&path).expect("script readable");
    sim.run_file(SourceFile::new(path.to_string_lossy(), &text))
        .unwrap_or_else(|e| panic!("{rel} failed: {e}\n--- screen ---\n{}", cap.text()));
    (sim, cap)
}

/// Runs script text.
pub fn run_text(sim: &mut Simulation, cap: &Capture, text: &str) {
    sim.run_file(SourceFile::new("paper-test.in", text))
        .unwrap_or_else(|e| panic!("script failed: {e}\n--- screen ---\n{}", cap.text()));
}

/// Local atoms of type `kind`.
pub fn of_type(sim: &Simulation, kind: u32) -> Vec<usize> {
    let a = &sim.system.atoms;
    (0..a.nlocal).filter(|&i| a.kind[i] == kind).collect()
}

/// Mean of `f` over the atoms `sel`.
pub fn mean(sel: &[usize], f: impl Fn(usize) -> f64) -> f64 {
    sel.iter().map(|&i| f(i)).sum::<f64>() / sel.len() as f64
}

/// Largest speed among the atoms `sel`.
pub fn max_speed(sim: &Simulation, sel: &[usize]) -> f64 {
    let a = &sim.system.atoms;
    sel.iter().map(|&i| a.v[i].norm()).fold(0.0, f64::max)
}
