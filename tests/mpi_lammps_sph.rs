//! The scripts of `inputs/lammps-sph/` give bitwise the same tag-sorted
//! state (positions, velocities, densities; `write_state`) with 1 and 2
//! threads on 1 rank and under `mpirun -np 2, 4` (oversubscribed on small
//! machines). Their pair styles gather over the neighbours within the
//! cutoff in tag order (`neighbor::NearList`) and each pair term uses the
//! owners' bits of both atoms, so per-atom sums are added in the same order
//! for any thread count and decomposition.

mod mpi_support;

use mpi_support::{mpirun, root, scratch, skip, talus};
use std::time::Duration;

fn check(name: &str, script: &str, vars: &[(&str, &str)]) {
    let dir = scratch(name);
    let script = root().join("inputs/lammps-sph").join(script);
    std::fs::write(
        dir.join("in.driver"),
        format!("include {}\nwrite_state none\n", script.display()),
    )
    .unwrap();
    let args_with = |threads: &'static str| {
        let mut args = vec!["-in", "in.driver", "-log", "none", "-nt", threads];
        for (k, v) in vars {
            args.extend_from_slice(&["-var", k, v]);
        }
        args
    };
    let limit = Duration::from_secs(240);
    let serial = talus(&dir, None, &args_with("1"), limit);
    assert_eq!(serial.status, Some(0), "{}", serial.output);
    let reference = serial.hash();
    let threads = talus(&dir, None, &args_with("2"), limit);
    assert_eq!(threads.status, Some(0), "{}", threads.output);
    assert_eq!(threads.hash(), reference, "2 threads:\n{}", threads.output);
    if mpirun().is_none() {
        return skip(name);
    }
    for ranks in [2, 4] {
        let run = talus(&dir, Some(ranks), &args_with("1"), limit);
        assert_eq!(run.status, Some(0), "{ranks} ranks:\n{}", run.output);
        assert_eq!(run.hash(), reference, "{ranks} ranks:\n{}", run.output);
    }
}

#[test]
fn water_collapse_3d_is_bitwise_the_same_for_threads_and_ranks() {
    check(
        "lsph-water",
        "water_collapse_3d.in",
        &[("nsteps", "60"), ("nx", "8"), ("ny", "4"), ("nz", "10")],
    );
}

#[test]
fn dam_break_2d_is_bitwise_the_same_for_threads_and_ranks() {
    check("lsph-dam", "dam_break_2d.in", &[("nsteps", "60")]);
}

#[test]
fn shear_flow_2d_is_bitwise_the_same_for_threads_and_ranks() {
    check("lsph-shear", "shear_flow_2d.in", &[("nsteps", "60")]);
}

#[test]
fn shock_tube_is_bitwise_the_same_for_threads_and_ranks() {
    check("lsph-shock", "shock_tube.in", &[("nsteps", "60")]);
}

#[test]
fn lj_fluid_3d_is_bitwise_the_same_for_threads_and_ranks() {
    check("lsph-lj", "lj_fluid_3d.in", &[("nsteps", "60")]);
}

#[test]
fn heat_conduction_3d_is_bitwise_the_same_for_threads_and_ranks() {
    check("lsph-heat", "heat_conduction_3d.in", &[("nsteps", "60")]);
}
