//! Runs a LAMMPS-style script with talus and writes the final particles as
//! one frame of a LAMMPS text dump (`id type x y z vx vy vz c_rho c_e`,
//! sorted by id, 17 significant digits), for `scripts/compare-lammps` while
//! talus has no `dump custom` of its own.
//!
//!     cargo run --release --example lammps_state -- IN OUT [-var NAME VALUE ...]
//!
//! The screen output of the run goes to standard output as usual.

use std::fmt::Write as _;
use talus::input::source::SourceFile;
use talus::input::variables::Variable;
use talus::output::console::Console;
use talus::simulation::{Options, Simulation};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        eprintln!("usage: lammps_state IN OUT [-var NAME VALUE ...]");
        std::process::exit(2);
    }
    let (input, out) = (&args[0], &args[1]);
    let console = Console::new(Some(Box::new(std::io::stdout())));
    let mut sim = Simulation::new(console, Options::default());
    let mut k = 2;
    while k + 2 < args.len() && args[k] == "-var" {
        let var = Variable::Index {
            values: vec![args[k + 2].clone()],
            current: 0,
        };
        let _ = sim.vars.define(&args[k + 1], var);
        k += 3;
    }
    let text = std::fs::read_to_string(input).unwrap_or_else(|e| {
        eprintln!("ERROR: cannot read {input}: {e}");
        std::process::exit(1);
    });
    if let Err(e) = sim.run_file(SourceFile::new(input.clone(), &text)) {
        print!("{e}");
        std::process::exit(1);
    }
    sim.console.flush();
    let a = &sim.system.atoms;
    let mut order: Vec<usize> = (0..a.nlocal).collect();
    order.sort_by_key(|&i| a.tag[i]);
    let mut s = String::new();
    let _ = writeln!(s, "ITEM: TIMESTEP\n{}", sim.system.step);
    let _ = writeln!(s, "ITEM: NUMBER OF ATOMS\n{}", a.nlocal);
    let _ = writeln!(s, "ITEM: BOX BOUNDS");
    if let Some(d) = sim.system.domain.as_ref() {
        for dim in 0..3 {
            let _ = writeln!(s, "{:.17e} {:.17e}", d.lo()[dim], d.hi()[dim]);
        }
    }
    let _ = writeln!(s, "ITEM: ATOMS id type x y z vx vy vz c_rho c_e");
    for i in order {
        let (x, v) = (a.x[i], a.v[i]);
        let _ = writeln!(
            s,
            "{} {} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e}",
            a.tag[i], a.kind[i], x.x, x.y, x.z, v.x, v.y, v.z, a.rho[i], a.esph[i]
        );
    }
    if let Err(e) = std::fs::write(out, s) {
        eprintln!("ERROR: cannot write {out}: {e}");
        std::process::exit(1);
    }
}
