//! Under MPI, `fix ave/chunk` profiles (the velocity profiles of the
//! paper's Example 1) and the per-step variable paths (`fix move variable`,
//! a dynamic region used as a wall surface) give what one rank gives: the
//! state bitwise (the state hash), the chunk averages to the last digits
//! of their global sums (the sums over ranks are added in rank order, so
//! only their rounding may differ, ~1e-15 relative).

mod mpi_support;

use mpi_support::{mpirun, scratch, skip, talus};
use std::time::Duration;

const SCRIPT: &str = "\
units si
boundary p p f
atom_style sph
lattice sc 0.01 origin 0.5 0.5 0.5
region box block 0 8 0 6 -3 12 units lattice
create_box 3 box
region low block INF INF INF INF -3 0 units lattice
region high block INF INF INF INF 0 8 units lattice
region lidbox block INF INF INF INF 10 11 units lattice
create_atoms 2 region low
create_atoms 1 region high
create_atoms 3 region lidbox
mass * 1.55e-3
set type * sph/rho 1550
group grain type 1
group wall type 2
group lid type 3
pair_style sph/granular 0.012
pair_coeff * * rho0 1550 kappa 1e5 mu_s 0.268 mu_p 0.557 dstar 15
pair_coeff 2 2 wall yes
pair_coeff 3 3 wall yes mode noslip
region floor block INF INF INF INF INF -0.005 units box
variable zlid equal -0.002*time
region lidsurf block INF INF INF INF 0.0995 INF units box move NULL NULL v_zlid
neighbor 0.003 bin
fix w wall sph/wall floor
fix wl lid sph/wall lidsurf
variable dz equal -0.002*time
variable vz equal -0.002
fix press lid move variable NULL NULL v_dz NULL NULL v_vz
fix g grain gravity 9.81 chute 24
fix i grain sph/granular
fix dt all dt/sph
compute layers grain chunk/atom bin/1d z lower 0.01 units box
fix prof grain ave/chunk 10 5 50 layers vx density/mass file prof.txt format \" %.17g\"
thermo 50
run 150
write_state none
";

/// The numbers of the chunk rows of an ave/chunk file.
fn profile(text: &str) -> Vec<f64> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .flat_map(|l| l.split_whitespace().map(|w| w.parse::<f64>().unwrap()))
        .collect()
}

#[test]
fn chunk_profiles_and_variable_motion_do_not_depend_on_the_rank_count() {
    if mpirun().is_none() {
        return skip("mpi_chunks");
    }
    let dir = scratch("mpi-chunks");
    std::fs::write(dir.join("in.chunks"), SCRIPT).unwrap();
    let args = ["-in", "in.chunks", "-log", "none", "-nt", "1"];
    let limit = Duration::from_secs(120);
    let serial = talus(&dir, None, &args, limit);
    assert_eq!(serial.status, Some(0), "{}", serial.output);
    let reference = profile(&std::fs::read_to_string(dir.join("prof.txt")).unwrap());
    // 3 blocks (steps 50, 100, 150) of a header line (step, chunks,
    // atoms) and 15 bins of 1 cm over the box (chunk, coord, count, vx,
    // density/mass); the 8 bins of the layer hold 48 grains each.
    assert_eq!(reference.len(), 3 * (3 + 15 * 5), "{reference:?}");
    assert_eq!(reference[3 + 3 * 5 + 2], 48.0);
    assert!(reference[3 + 3 * 5 + 3] > 0.0, "the layer flows down +x");
    for ranks in [2, 4] {
        let run = talus(&dir, Some(ranks), &args, limit);
        assert_eq!(run.status, Some(0), "{ranks} ranks:\n{}", run.output);
        assert_eq!(run.hash(), serial.hash(), "{ranks} ranks:\n{}", run.output);
        let got = profile(&std::fs::read_to_string(dir.join("prof.txt")).unwrap());
        assert_eq!(got.len(), reference.len());
        for (k, (a, b)) in got.iter().zip(&reference).enumerate() {
            let scale = a.abs().max(b.abs()).max(1e-300);
            assert!(
                (a - b).abs() <= 1e-12 * scale,
                "{ranks} ranks, value {k}: {a} vs {b}"
            );
        }
    }
}
