//! `fix ID GROUP sph/stationary` (old name `meso/stationary`): LAMMPS's
//! SPH-package integrator of internal energy and density only, for
//! particles that do not move (walls): `e += dt/2 de` and `rho += dt/2
//! drho` in both half steps (see [`super::sph`]).

use super::registry::{FixArgs, FixStyleEntry, FIRST};
use super::sph::SphIntegrator;
use crate::input::diagnostics::Result;
use crate::run::Fix;

/// The registry entry.
pub const ENTRY: FixStyleEntry = FixStyleEntry {
    name: "sph/stationary",
    usage: "fix ID GROUP sph/stationary",
    summary: "LAMMPS SPH integrator of internal energy and density of fixed particles",
    create,
};

fn create(fa: &FixArgs) -> Result<Box<dyn Fix>> {
    fa.args.count(FIRST, FIRST)?;
    Ok(Box::new(SphIntegrator {
        id: fa.id.clone(),
        groupbit: fa.groupbit,
        stationary: true,
    }))
}
