//! Runs a script of `inputs/lammps-sph/` with talus (library) and with stock
//! LAMMPS (the venv of `scripts/lib/lammps-venv.sh`), and compares the
//! particles (matched by id) and the thermo columns.

#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use talus::input::source::SourceFile;
use talus::input::variables::Variable;
use talus::output::console::{Capture, Console};
use talus::simulation::{Options, Simulation};

/// One particle: type, position, velocity, density, internal energy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Particle {
    /// Type.
    pub kind: u32,
    /// Position.
    pub x: [f64; 3],
    /// Velocity.
    pub v: [f64; 3],
    /// Density.
    pub rho: f64,
    /// Internal energy.
    pub e: f64,
}

/// The particles of one step by id.
pub type Frame = BTreeMap<i64, Particle>;

/// The end state and thermo table of a run.
pub struct Outcome {
    /// Final particles (talus) or the last dumped frame (LAMMPS).
    pub frame: Frame,
    /// Thermo rows: header and values.
    pub thermo: (Vec<String>, Vec<Vec<f64>>),
    /// Box lengths.
    pub box_len: [f64; 3],
}

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The stock LAMMPS binary, installing the venv if needed; `None` (with
/// the reason) when it cannot be installed.
pub fn lammps() -> Result<PathBuf, String> {
    let out = Command::new("bash")
        .arg(root().join("scripts/lib/lammps-venv.sh"))
        .output()
        .map_err(|e| format!("cannot run scripts/lib/lammps-venv.sh: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "the LAMMPS venv cannot be installed: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    let bin = String::from_utf8_lossy(&out.stdout).trim().to_string();
    Ok(PathBuf::from(bin))
}

/// Parses the thermo table of a LAMMPS-style log: the last header line
/// starting with `Step` before `Loop time`, and the rows of numbers after it.
pub fn thermo_table(log: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut header = Vec::new();
    let mut rows = Vec::new();
    let mut inside = false;
    for line in log.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        if words.first() == Some(&"Step") {
            header = words.iter().map(|w| w.to_string()).collect();
            rows.clear();
            inside = true;
        } else if inside {
            let nums: Option<Vec<f64>> = words.iter().map(|w| w.parse::<f64>().ok()).collect();
            match nums {
                Some(n) if n.len() == header.len() && !n.is_empty() => rows.push(n),
                _ => inside = false,
            }
        }
    }
    (header, rows)
}

/// Parses a LAMMPS text dump with columns `id type x y z vx vy vz c_rho
/// c_e`: frames by step.
pub fn read_dump(text: &str) -> BTreeMap<u64, Frame> {
    let mut frames = BTreeMap::new();
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        if line.starts_with("ITEM: TIMESTEP") {
            let step: u64 = lines.next().unwrap().trim().parse().unwrap();
            lines.next();
            let n: usize = lines.next().unwrap().trim().parse().unwrap();
            for _ in 0..4 {
                lines.next();
            }
            let head: Vec<&str> = lines.next().unwrap().split_whitespace().skip(2).collect();
            let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
            let c = [
                col("id"),
                col("type"),
                col("x"),
                col("y"),
                col("z"),
                col("vx"),
                col("vy"),
                col("vz"),
                col("c_rho"),
                col("c_e"),
            ];
            let mut frame = Frame::new();
            for _ in 0..n {
                let w: Vec<f64> = lines
                    .next()
                    .unwrap()
                    .split_whitespace()
                    .map(|s| s.parse().unwrap())
                    .collect();
                frame.insert(
                    w[c[0]] as i64,
                    Particle {
                        kind: w[c[1]] as u32,
                        x: [w[c[2]], w[c[3]], w[c[4]]],
                        v: [w[c[5]], w[c[6]], w[c[7]]],
                        rho: w[c[8]],
                        e: w[c[9]],
                    },
                );
            }
            frames.insert(step, frame);
        }
    }
    frames
}

/// Runs `script` (a path under the repository) with stock LAMMPS and
/// `vars`, dumping every `every` steps into `dir`.
pub fn run_lammps(
    lmp: &Path,
    script: &str,
    vars: &[(&str, &str)],
    every: u64,
    dir: &Path,
) -> Outcome {
    std::fs::create_dir_all(dir).unwrap();
    let dump = dir.join("lammps.dump");
    let log = dir.join("log.lammps");
    let mut cmd = Command::new(lmp);
    cmd.current_dir(dir)
        .arg("-in")
        .arg(root().join(script))
        .arg("-log")
        .arg(&log)
        .arg("-screen")
        .arg("none")
        .arg("-var")
        .arg("dumpevery")
        .arg(every.to_string())
        .arg("-var")
        .arg("dumpfile")
        .arg(&dump);
    for (k, v) in vars {
        cmd.arg("-var").arg(k).arg(v);
    }
    if let Some(libdir) = lmp.parent().and_then(|b| b.parent()).map(|v| v.join("lib")) {
        cmd.env("LD_LIBRARY_PATH", libdir);
    }
    cmd.env("OMP_NUM_THREADS", "1");
    let status = cmd.status().expect("run lmp");
    let log_text = std::fs::read_to_string(&log).unwrap_or_default();
    assert!(status.success(), "LAMMPS failed on {script}:\n{log_text}");
    let frames = read_dump(&std::fs::read_to_string(&dump).unwrap());
    let (_, frame) = frames.into_iter().next_back().unwrap();
    Outcome {
        frame,
        thermo: thermo_table(&log_text),
        box_len: box_lengths(&std::fs::read_to_string(&dump).unwrap()),
    }
}

fn box_lengths(dump: &str) -> [f64; 3] {
    let lines: Vec<&str> = dump.lines().collect();
    let k = lines
        .iter()
        .position(|l| l.starts_with("ITEM: BOX"))
        .unwrap();
    let mut len = [0.0; 3];
    for (d, l) in len.iter_mut().enumerate() {
        let w: Vec<f64> = lines[k + 1 + d]
            .split_whitespace()
            .map(|s| s.parse().unwrap())
            .collect();
        *l = w[1] - w[0];
    }
    len
}

/// Runs `text` (the script at `path`, for messages) with talus (library)
/// and the index variables `vars`; the simulation and its screen output.
/// Panics with that output if the script fails.
pub fn simulate(path: &Path, text: &str, vars: &[(&str, &str)]) -> (Simulation, Capture) {
    let cap = Capture::default();
    let console = Console::new(Some(Box::new(cap.clone())));
    let mut sim = Simulation::new(console, Options::default());
    for (k, v) in vars {
        let var = Variable::Index {
            values: vec![v.to_string()],
            current: 0,
        };
        sim.vars
            .define(k, var)
            .expect("a fresh simulation defines it");
    }
    let file = SourceFile::new(path.display().to_string(), text);
    if let Err(e) = sim.run_file(file) {
        panic!("talus failed on {}: {e}\n{}", path.display(), cap.text());
    }
    (sim, cap)
}

/// Runs `script` with talus (library, one thread pool as configured) and
/// `vars`; the final particles and the thermo table.
pub fn run_talus(script: &str, vars: &[(&str, &str)]) -> Outcome {
    let path = root().join(script);
    let text = std::fs::read_to_string(&path).unwrap();
    let (sim, cap) = simulate(&path, &text, vars);
    let a = &sim.system.atoms;
    let mut frame = Frame::new();
    for i in 0..a.nlocal {
        frame.insert(
            a.tag[i],
            Particle {
                kind: a.kind[i],
                x: a.x[i].into(),
                v: a.v[i].into(),
                rho: a.rho[i],
                e: a.esph[i],
            },
        );
    }
    let d = sim.system.domain.as_ref().unwrap();
    let len = d.lengths();
    Outcome {
        frame,
        thermo: thermo_table(&cap.text()),
        box_len: [len.x, len.y, len.z],
    }
}

/// Largest deviations between two frames: positions relative to the box
/// length, velocities, densities and energies relative to the largest
/// magnitude of the field; and the id with the largest position deviation.
#[derive(Debug, Default, Clone, Copy)]
pub struct Deviation {
    /// max |dx| / L.
    pub x: f64,
    /// max |dv| / max |v|.
    pub v: f64,
    /// max |drho| / |rho|.
    pub rho: f64,
    /// max |de| / max |e| (0 if e vanishes).
    pub e: f64,
    /// The id of the largest position deviation.
    pub worst: i64,
}

/// Compares two frames (same ids required).
pub fn compare(a: &Frame, b: &Frame, len: [f64; 3]) -> Deviation {
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "the two programs have different atom ids"
    );
    let vmax = b
        .values()
        .flat_map(|p| p.v)
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    let emax = b.values().fold(0.0f64, |m, p| m.max(p.e.abs()));
    let mut d = Deviation::default();
    for (id, p) in a {
        let q = &b[id];
        assert_eq!(p.kind, q.kind, "atom {id} has different types");
        for (k, l) in len.iter().enumerate() {
            // Minimum image: an atom near a periodic face may be wrapped by
            // one program and not yet by the other.
            let raw = (p.x[k] - q.x[k]).abs();
            let dx = raw.min((raw - l).abs()) / l.max(1.0);
            if dx > d.x {
                d.x = dx;
                d.worst = *id;
            }
            d.v = d.v.max((p.v[k] - q.v[k]).abs() / vmax);
        }
        d.rho = d.rho.max((p.rho - q.rho).abs() / q.rho.abs());
        if emax > 0.0 {
            d.e = d.e.max((p.e - q.e).abs() / emax);
        }
    }
    d
}

/// Largest relative deviation of the thermo columns (same header and rows
/// required); relative to the largest magnitude of each column.
pub fn thermo_deviation(a: &(Vec<String>, Vec<Vec<f64>>), b: &(Vec<String>, Vec<Vec<f64>>)) -> f64 {
    assert_eq!(a.0, b.0, "thermo headers differ");
    assert_eq!(a.1.len(), b.1.len(), "thermo row counts differ");
    let mut worst = 0.0f64;
    for c in 0..a.0.len() {
        let scale = b.1.iter().fold(0.0f64, |m, r| m.max(r[c].abs()));
        if scale == 0.0 {
            continue;
        }
        for (ra, rb) in a.1.iter().zip(&b.1) {
            worst = worst.max((ra[c] - rb[c]).abs() / scale);
        }
    }
    worst
}
