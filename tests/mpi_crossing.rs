//! Atoms crossing rank and periodic boundaries many times: a fully periodic
//! block of grains translating at ~20 m/s for 250 steps of 2e-4 s (about 10
//! box lengths in x, 7.5 in y, 6 in z; every step migrates atoms) keeps its
//! atom count, its tags 1..N and its momentum, and ends in bitwise the same
//! state on 1, 2 and 4 ranks (grids 2x1x1, 1x2x1, 2x2x1, 1x2x2 and automatic)
//! and with 1 or 2 threads per rank.

mod mpi_support;

use mpi_support::{mpirun, scratch, skip, talus, Outcome};
use std::time::Duration;

const SCRIPT: &str = "\
units si
dimension 3
boundary p p p
atom_style sph
${grid}
lattice sc 0.01 origin 0.5 0.5 0.5
region box block 0 10 0 8 0 6 units lattice
create_box 1 box
create_atoms 1 box
mass 1 1.55e-3
set type 1 sph/rho 1550
variable vx atom 20+0.5*sin(id)
variable vy atom 12+0.5*cos(3*id)
variable vz atom 7+0.5*sin(7*id)
set group all vx v_vx vy v_vy vz v_vz
pair_style sph/granular 0.012
pair_coeff * * rho0 1550 kappa 1e5 mu_s 0.3
neighbor 0.003 bin
fix i all sph/granular
timestep 2e-4
variable px equal vcm(all,x)*mass(all)
variable py equal vcm(all,y)*mass(all)
variable pz equal vcm(all,z)*mass(all)
print \"momentum before $(v_px:%.15e) $(v_py:%.15e) $(v_pz:%.15e)\"
thermo 100
thermo_style custom step atoms v_px
run 250
print \"momentum after $(v_px:%.15e) $(v_py:%.15e) $(v_pz:%.15e) atoms $(atoms)\"
write_state state.txt
";

fn momentum(out: &Outcome, when: &str) -> [f64; 3] {
    let line = out
        .output
        .lines()
        .find(|l| l.starts_with(&format!("momentum {when}")))
        .unwrap_or_else(|| panic!("no momentum line in\n{}", out.output));
    let v: Vec<f64> = line
        .split_whitespace()
        .skip(2)
        .take(3)
        .map(|w| w.parse().unwrap())
        .collect();
    [v[0], v[1], v[2]]
}

#[test]
fn atoms_crossing_ranks_and_periodic_faces_keep_count_tags_and_momentum() {
    if mpirun().is_none() {
        return skip("mpi_crossing");
    }
    let dir = scratch("mpi-crossing");
    std::fs::write(dir.join("in.cross"), SCRIPT).unwrap();
    let limit = Duration::from_secs(120);
    let mut hashes = Vec::new();
    // Hybrid runs too: 1 rank x 2 threads and 2 ranks x 2 threads.
    for (ranks, grid, threads) in [
        (None, "*", "1"),
        (Some(1), "*", "2"),
        (Some(2), "2 1 1", "1"),
        (Some(2), "1 2 1", "2"),
        (Some(4), "2 2 1", "1"),
        (Some(4), "1 2 2", "1"),
        (Some(4), "*", "1"),
    ] {
        let line = if grid == "*" {
            String::new()
        } else {
            format!("processors {grid}")
        };
        let out = talus(
            &dir,
            ranks,
            &[
                "-in", "in.cross", "-log", "none", "-nt", threads, "-var", "grid", &line,
            ],
            limit,
        );
        assert_eq!(out.status, Some(0), "{ranks:?} {grid}:\n{}", out.output);
        assert!(
            out.output.contains(" atoms 480"),
            "{ranks:?} {grid}: atom count\n{}",
            out.output
        );
        // Tags 1..480, each once.
        let state = std::fs::read_to_string(dir.join("state.txt")).unwrap();
        let tags: Vec<i64> = state
            .lines()
            .skip(1)
            .map(|l| l.split_whitespace().next().unwrap().parse().unwrap())
            .collect();
        assert_eq!(tags, (1..=480).collect::<Vec<_>>(), "{ranks:?} {grid}");
        // Momentum: forces are pairwise antisymmetric (Eq. 15), so it is
        // conserved to round-off; |p| ~ 0.74 kg m/s, sums of 480 terms of
        // ~1.5e-3: allow 1e-12 relative.
        let (before, after) = (momentum(&out, "before"), momentum(&out, "after"));
        for d in 0..3 {
            assert!(
                (after[d] - before[d]).abs() <= 1e-12 * before[d].abs(),
                "{ranks:?} {grid}: p[{d}] {} -> {}",
                before[d],
                after[d]
            );
        }
        hashes.push(out.hash());
    }
    assert!(hashes.iter().all(|h| *h == hashes[0]), "{hashes:#?}");
}
