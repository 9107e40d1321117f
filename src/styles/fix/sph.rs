//! `fix ID GROUP sph` (old name `meso`): LAMMPS's SPH-package integrator of
//! position, velocity, internal energy and density.
//!
//! With `dtf = dt/2 ftm2v` and `a = f/m` (the last force evaluation):
//! - set-up: `vest = v` (before the first force evaluation);
//! - `initial_integrate`: `e += dtf de`, `rho += dtf drho`, `vest = v +
//!   2 dtf a`, `v += dtf a`, `x += dt v`;
//! - `final_integrate`: `v += dtf a`, `e += dtf de`, `rho += dtf drho`.
//!
//! The pair styles use `vest`, the velocity estimated at the end of the
//! step, in their viscosities and rates. Densities, energies and `vest`
//! are forwarded to halo atoms before the pair passes.

use super::registry::{FixArgs, FixStyleEntry, FIRST};
use crate::comm::Fields;
use crate::input::diagnostics::Result;
use crate::run::thermo::ftm2v;
use crate::run::{Fix, FixContext, Hooks};
use crate::system::atoms::Atoms;
use rayon::prelude::*;

/// The registry entry.
pub const ENTRY: FixStyleEntry = FixStyleEntry {
    name: "sph",
    usage: "fix ID GROUP sph",
    summary: "LAMMPS SPH integrator: position, velocity, internal energy and density",
    create,
};

fn create(fa: &FixArgs) -> Result<Box<dyn Fix>> {
    fa.args.count(FIRST, FIRST)?;
    Ok(Box::new(SphIntegrator {
        id: fa.id.clone(),
        groupbit: fa.groupbit,
        stationary: false,
    }))
}

/// The integrator of `fix sph` and, with `stationary`, of
/// `fix sph/stationary` (energy and density only).
#[derive(Clone, Debug)]
pub struct SphIntegrator {
    /// Fix ID.
    pub id: String,
    /// Group bit.
    pub groupbit: u32,
    /// Integrate only `e` and `rho` (`fix sph/stationary`).
    pub stationary: bool,
}

/// `e += dtf de`, `rho += dtf drho` for the local atoms of `bit`.
fn half_step_e_rho(atoms: &mut Atoms, bit: u32, dtf: f64) {
    let Atoms {
        nlocal,
        mask,
        esph,
        desph,
        rho,
        drho,
        ..
    } = atoms;
    let n = *nlocal;
    esph[..n]
        .par_iter_mut()
        .zip(rho[..n].par_iter_mut())
        .zip(desph[..n].par_iter().zip(drho[..n].par_iter()))
        .zip(mask[..n].par_iter())
        .for_each(|(((e, r), (de, dr)), m)| {
            if m & bit != 0 {
                *e += dtf * de;
                *r += dtf * dr;
            }
        });
}

impl Fix for SphIntegrator {
    fn id(&self) -> &str {
        &self.id
    }

    fn style(&self) -> &'static str {
        if self.stationary {
            "sph/stationary"
        } else {
            "sph"
        }
    }

    fn groupbit(&self) -> u32 {
        self.groupbit
    }

    fn hooks(&self) -> Hooks {
        Hooks::INITIAL_INTEGRATE | Hooks::FINAL_INTEGRATE
    }

    /// `sph/stationary` keeps its atoms in place.
    fn freezes(&self) -> bool {
        self.stationary
    }

    /// `sph` moves its atoms; `sph/stationary` integrates `e` and `rho`
    /// only.
    fn moves_atoms(&self) -> bool {
        !self.stationary
    }

    /// `sph` reads its group's forces; `sph/stationary` none.
    fn forces_read(&self) -> u32 {
        if self.stationary {
            0
        } else {
            self.groupbit
        }
    }

    fn setup_pre_force(&mut self, ctx: &mut FixContext) {
        if self.stationary {
            return;
        }
        let a = &mut ctx.system.atoms;
        for i in 0..a.nlocal {
            if a.mask[i] & self.groupbit != 0 {
                a.vest[i] = a.v[i];
            }
        }
    }

    fn initial_integrate(&mut self, ctx: &mut FixContext) {
        let dt = ctx.system.dt;
        let dtf = 0.5 * dt * ftm2v(ctx.system.units);
        let bit = self.groupbit;
        half_step_e_rho(&mut ctx.system.atoms, bit, dtf);
        if self.stationary {
            return;
        }
        ctx.system.atoms.drift_group(bit, |x, v, ve, f, m| {
            let dtfm = dtf / m;
            *ve = *v + f * (2.0 * dtfm);
            *v += f * dtfm;
            *x += *v * dt;
        });
    }

    fn final_integrate(&mut self, ctx: &mut FixContext) {
        let dtf = 0.5 * ctx.system.dt * ftm2v(ctx.system.units);
        let bit = self.groupbit;
        if !self.stationary {
            ctx.system
                .atoms
                .kick_group(bit, |v, f, m| *v += f * (dtf / m));
        }
        half_step_e_rho(&mut ctx.system.atoms, bit, dtf);
    }

    fn forward_fields(&self) -> Fields {
        Fields::RHO | Fields::ENERGY | Fields::VEST
    }
}
