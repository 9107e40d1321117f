//! A small granular column collapse (Hurley & Andrade 2017, Example 2, grit)
//! built and run through the library API, without a script: the system, its
//! atoms, the pair style, the fixes and the engine are constructed directly,
//! then stepped until the column is at rest, and the deposit is measured
//! with `talus::analysis::deposit`.
//!
//!     cargo run --release --example column_collapse [ASPECT [DUMP.h5]]
//!
//! With DUMP.h5 the grains are also written to an H5MD dump (group
//! `grain`, positions and velocities every 100 steps), for `talus analyze`
//! (docs/analysis.md makes its figures from one).
//!
//! The column is 9 cm long (x), ASPECT x 9 cm high (default 1) and 4
//! particles (4 cm) wide, periodic in y, against a back wall at x = 0 on a
//! floor of wall particles; dx = 1 cm. The same collapse as a script:
//! `talus -in inputs/paper/in.column_collapse -var aspect 1 -var width 0.04`.

use nalgebra::Vector3;
use talus::analysis::deposit::{deposit, DepositParams};
use talus::run::{Engine, Pair};
use talus::styles::fix::dt_sph::DtSph;
use talus::styles::fix::gravity::Gravity;
use talus::styles::fix::sph_granular::SphGranularIntegrator;
use talus::styles::fix::sph_wall::SphWall;
use talus::styles::pair::SphGranular;
use talus::system::atoms::NewAtom;
use talus::system::domain::{Boundary, Domain};
use talus::system::lattice::Units;
use talus::system::region::{Block, Region, ShapeRegion, Side};
use talus::system::System;

const DX: f64 = 0.01;
const RHO0: f64 = 1404.0; // grit, Table 2
const L0: f64 = 0.09;
const WIDTH: f64 = 0.04;
const NWALL: usize = 3;
const FLOOR: f64 = 0.5; // floor length, m
/// At rest: rms speed of the loaded grains below 0.08 sqrt(g dx), the rule
/// of inputs/paper/in.column_collapse (inputs/paper/README.md).
fn vstop() -> f64 {
    0.08 * (9.81 * DX).sqrt()
}

/// Adds a simple cubic lattice of `kind` atoms at the cell centres of the
/// box `[lo, hi)` to group bit `bit`; returns how many.
fn fill(system: &mut System, lo: [f64; 3], hi: [f64; 3], kind: u32, bit: usize) -> usize {
    let n = |d: usize| ((hi[d] - lo[d]) / DX).round() as usize;
    let mass = RHO0 * DX.powi(3);
    let mut added = 0;
    for k in 0..n(2) {
        for j in 0..n(1) {
            for i in 0..n(0) {
                let x = Vector3::new(
                    lo[0] + (i as f64 + 0.5) * DX,
                    lo[1] + (j as f64 + 0.5) * DX,
                    lo[2] + (k as f64 + 0.5) * DX,
                );
                let atoms = &mut system.atoms;
                let tag = atoms.max_tag() + 1;
                atoms.push_local(NewAtom {
                    tag,
                    kind,
                    x,
                    mass,
                    rho: RHO0,
                });
                let last = atoms.nlocal - 1;
                atoms.mask[last] |= 1 << bit;
                added += 1;
            }
        }
    }
    added
}

fn half_space(system: &mut System, id: &str, lo: [f64; 3], hi: [f64; 3]) {
    let block = Block::new(Vector3::from(lo), Vector3::from(hi)).expect("a block");
    let r: Box<dyn Region> = Box::new(ShapeRegion::new(block, Side::In));
    system.regions.insert(id.to_string(), r);
}

/// Appends the grains (type 1) of `system`, in tag order, to `w`.
#[cfg(feature = "hdf5")]
fn dump_grains(w: &mut talus::output::h5md::H5mdWriter, system: &System) -> Result<(), String> {
    use talus::output::h5md::{Boundary as B, Frame, FrameBox};
    let a = &system.atoms;
    let mut grains: Vec<usize> = (0..a.nlocal).filter(|&i| a.kind[i] == 1).collect();
    grains.sort_by_key(|&i| a.tag[i]);
    let id: Vec<i64> = grains.iter().map(|&i| a.tag[i]).collect();
    let x: Vec<Vector3<f64>> = grains.iter().map(|&i| a.x[i]).collect();
    let v: Vec<Vector3<f64>> = grains.iter().map(|&i| a.v[i]).collect();
    let d = system.domain.as_ref().ok_or("no box")?;
    let periodic = d
        .periodicity()
        .map(|p| if p { B::Periodic } else { B::NonPeriodic });
    w.append_frame(&Frame {
        step: system.step as i64,
        time: system.time,
        dimension: 3,
        sim_box: FrameBox {
            lo: d.lo().into(),
            edges: d.lengths().into(),
            boundary: periodic,
        },
        id: &id,
        species: &vec![1; id.len()],
        position: &x,
        velocity: Some(&v),
        force: None,
        image: None,
        extras: &[],
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let aspect: f64 = match std::env::args().nth(1) {
        Some(a) => a.parse()?,
        None => 1.0,
    };
    let nz = (aspect * L0 / DX).round().max(1.0);
    let h0 = nz * DX;
    let wall = NWALL as f64 * DX;
    let inf = f64::INFINITY;

    // The box: periodic in y, shrink-wrapped elsewhere (never inside its
    // creation bounds), as `boundary m p m`.
    let (m, p) = (Boundary::ShrinkMin, Boundary::Periodic);
    let boundary = [[m, m], [p, p], [m, m]];
    let domain = Domain::new(
        Vector3::new(-wall, 0.0, -wall),
        Vector3::new(L0 + FLOOR, WIDTH, h0 + 2.0 * wall),
        3,
        boundary,
    )?;
    let mut system = System {
        units: Units::Si,
        dimension: 3,
        boundary,
        domain: Some(domain),
        ntypes: 2,
        type_mass: vec![None; 2],
        ..System::default()
    };

    // Type 1: grains; type 2: wall particles of the floor and the back wall.
    let grain = system
        .groups
        .find_or_create("grain")
        .ok_or("no group slot")?;
    let floorwall = system
        .groups
        .find_or_create("floorwall")
        .ok_or("no group slot")?;
    let backwall = system
        .groups
        .find_or_create("backwall")
        .ok_or("no group slot")?;
    let nfloor = fill(
        &mut system,
        [-wall, 0.0, -wall],
        [L0 + FLOOR, WIDTH, 0.0],
        2,
        floorwall,
    );
    let nback = fill(
        &mut system,
        [-wall, 0.0, 0.0],
        [0.0, WIDTH, h0 + 2.0 * DX],
        2,
        backwall,
    );
    let ngrains = fill(&mut system, [0.0, 0.0, 0.0], [L0, WIDTH, h0], 1, grain);
    // The wall bodies: z < 0 and x < 0.
    half_space(&mut system, "floor", [-inf, -inf, -inf], [inf, inf, 0.0]);
    half_space(&mut system, "back", [-inf, -inf, -inf], [0.0, inf, inf]);
    println!(
        "grit column collapse: a = {aspect}, L0 = {L0} m, H0 = {h0:.2} m, {ngrains} grains, \
         {} wall particles",
        nfloor + nback
    );

    // The pair style of Table 2 (grit): kappa = 1e5, mu = 0.74, mu_b = 0.335.
    let mut pair = SphGranular::new(1.2 * DX)?;
    let coeff = |pair: &mut SphGranular, t: (u32, u32), words: &[&str]| {
        pair.coeff(t, t, words)
            .map_err(|e| format!("pair coefficients: {}", e.message))
    };
    coeff(
        &mut pair,
        (1, 2),
        &["rho0", "1404", "kappa", "1e5", "mu_s", "0.74"],
    )?;
    coeff(
        &mut pair,
        (2, 2),
        &["wall", "yes", "mu_b", "0.335", "mode", "slip"],
    )?;

    let bit = |name: &str| system.groups.bit(name).ok_or(format!("no group {name}"));
    let mut engine = Engine::default();
    engine.pair = Some(Box::new(pair));
    engine.neighbor.skin = Some(0.25 * 1.2 * DX);
    engine.fixes.push(Box::new(SphWall::new(
        "wf",
        bit("floorwall")?,
        "floor",
        None,
    )));
    engine
        .fixes
        .push(Box::new(SphWall::new("wb", bit("backwall")?, "back", None)));
    engine.fixes.push(Box::new(Gravity::new(
        "g",
        bit("grain")?,
        Vector3::new(0.0, 0.0, -9.81),
    )));
    engine
        .fixes
        .push(Box::new(SphGranularIntegrator::new("i", bit("grain")?)));
    engine.fixes.push(Box::new(DtSph::new("dt", bit("all")?)));

    // Step until the rms speed of the loaded grains is below the stop speed
    // (checked every 100 steps after the first 0.2 s), or 3 s.
    let started = std::time::Instant::now();
    engine.setup(&mut system)?;
    #[cfg(feature = "hdf5")]
    let mut dump = match std::env::args().nth(2) {
        Some(path) => {
            let options = talus::output::h5md::H5mdOptions::default();
            let mut w = talus::output::h5md::H5mdWriter::create(&path, "grain", options)?;
            dump_grains(&mut w, &system)?;
            Some(w)
        }
        None => None,
    };
    // rms speed of the loaded grains (p > 0): a grain that detached from the
    // front has no pressure, hence no friction, and slides away or falls off
    // the floor; it does not count.
    let rms = |s: &System| {
        let a = &s.atoms;
        let (mut v2, mut n) = (0.0, 0);
        for i in (0..a.nlocal).filter(|&i| a.kind[i] == 1 && a.pressure[i] > 0.0) {
            v2 += a.v[i].norm_squared();
            n += 1;
        }
        if n > 0 {
            (v2 / n as f64).sqrt()
        } else {
            0.0
        }
    };
    loop {
        for _ in 0..100 {
            engine.step(&mut system)?;
        }
        #[cfg(feature = "hdf5")]
        if let Some(w) = dump.as_mut() {
            dump_grains(w, &system)?;
        }
        let v = rms(&system);
        if (system.time > 0.2 && v < vstop()) || system.time > 3.0 {
            println!(
                "stopped at t = {:.3} s after {} steps (rms speed {v:.4} m/s), {:.1} s of wall time",
                system.time,
                system.step,
                started.elapsed().as_secs_f64()
            );
            break;
        }
    }

    #[cfg(feature = "hdf5")]
    if let Some(w) = dump {
        w.close()?;
    }

    // The deposit of the grains still on the floor (default rules of
    // docs/analysis.md; back wall at x = 0, floor at z = 0).
    let a = &system.atoms;
    let grains: Vec<usize> = (0..a.nlocal)
        .filter(|&i| a.kind[i] == 1 && a.x[i].z > -wall)
        .collect();
    let x: Vec<f64> = grains.iter().map(|&i| a.x[i].x).collect();
    let z: Vec<f64> = grains.iter().map(|&i| a.x[i].z).collect();
    let d = deposit(&x, &z, &DepositParams::from_dx(DX, 0.0, 0.0))?;
    println!(
        "runout L = {:.4} m  ((L - L0)/L0 = {:.3})",
        d.runout,
        (d.runout - L0) / L0
    );
    println!(
        "height H = {:.4} m  (H0/H = {:.3})",
        d.height,
        h0 / d.height
    );
    println!(
        "deposit: {} grains, {} left out (flung, detached or fallen off the floor)",
        d.n_body,
        ngrains - d.n_body
    );
    Ok(())
}
