//! talus against stock LAMMPS on the scripts of `inputs/lammps-sph/`: after
//! 100 steps the positions agree to 1e-9 of the box length, the densities
//! and the internal energies to 1e-9 relative, and the thermo columns to 1e-8 of each column's
//! largest magnitude. The two programs sum the same pair terms in a
//! different order (LAMMPS: half lists with newton on; talus: full lists,
//! gathers), so they differ by round-off that the dynamics amplifies; the
//! measured deviations at 100 steps are far below these tolerances
//! (docs/lammps-comparison.md has the table). Skipped, with the reason,
//! only where the LAMMPS venv cannot be installed.

mod lammps_support;

use lammps_support::*;

/// Tolerances: positions (of the box length), densities (relative),
/// internal energies (of the largest |e|), thermo columns (of each
/// column's largest magnitude).
struct Tolerance {
    x: f64,
    rho: f64,
    e: f64,
    thermo: f64,
}

/// The acceptance tolerances of issue 7.
const STRICT: Tolerance = Tolerance {
    x: 1e-9,
    rho: 1e-9,
    e: 1e-9,
    thermo: 1e-8,
};

fn check(script: &str, name: &str, tol: Tolerance) {
    let lmp = match lammps() {
        Ok(l) => l,
        Err(why) => {
            eprintln!("SKIPPED {name}: {why}");
            return;
        }
    };
    let vars = [("nsteps", "100"), ("thermoevery", "10")];
    let dir = root().join("target/lammps-compare").join(name);
    let ours = run_talus(script, &vars);
    let theirs = run_lammps(&lmp, script, &vars, 100, &dir);
    let d = compare(&ours.frame, &theirs.frame, theirs.box_len);
    let t = thermo_deviation(&ours.thermo, &theirs.thermo);
    eprintln!(
        "{name}: x {:.2e} (atom {}), v {:.2e}, rho {:.2e}, e {:.2e}, thermo {:.2e}",
        d.x, d.worst, d.v, d.rho, d.e, t
    );
    assert!(
        d.x < tol.x,
        "{name}: positions differ by {:e} of the box",
        d.x
    );
    assert!(d.rho < tol.rho, "{name}: densities differ by {:e}", d.rho);
    assert!(d.e < tol.e, "{name}: internal energies differ by {:e}", d.e);
    assert!(t < tol.thermo, "{name}: thermo columns differ by {t:e}");
}

#[test]
fn water_collapse_3d_matches_lammps() {
    check(
        "inputs/lammps-sph/water_collapse_3d.in",
        "water_collapse_3d",
        STRICT,
    );
}

#[test]
fn dam_break_2d_matches_lammps() {
    check("inputs/lammps-sph/dam_break_2d.in", "dam_break_2d", STRICT);
}

#[test]
fn shear_flow_2d_matches_lammps() {
    check(
        "inputs/lammps-sph/shear_flow_2d.in",
        "shear_flow_2d",
        STRICT,
    );
}

#[test]
fn shock_tube_matches_lammps() {
    // One particle type for both gases: stock LAMMPS's sph/idealgas leaves
    // the viscosity of type pair J I (I < J) unset, which breaks a two-type
    // tube's mirror symmetry (docs/lammps-comparison.md).
    check("inputs/lammps-sph/shock_tube.in", "shock_tube", STRICT);
}

#[test]
fn lj_fluid_3d_matches_lammps() {
    check("inputs/lammps-sph/lj_fluid_3d.in", "lj_fluid_3d", STRICT);
}

#[test]
fn heat_conduction_3d_matches_lammps() {
    // Particles at rest exchanging energy only: e is the field that moves.
    check(
        "inputs/lammps-sph/heat_conduction_3d.in",
        "heat_conduction_3d",
        STRICT,
    );
}
