//! `fix ID GROUP enforce2d`: zeroes the z components of force, velocity and
//! velocity estimate (LAMMPS `fix enforce2d`), at the set-up and after the
//! other post-force fixes defined before it.

use super::registry::{FixArgs, FixStyleEntry, FIRST};
use crate::input::diagnostics::Result;
use crate::run::{Fix, FixContext, Hooks, RunError};
use crate::system::atoms::Atoms;
use rayon::prelude::*;

/// The registry entry.
pub const ENTRY: FixStyleEntry = FixStyleEntry {
    name: "enforce2d",
    usage: "fix ID GROUP enforce2d",
    summary: "keep a 2d simulation in the xy plane (zero z force and velocity)",
    create,
};

fn create(fa: &FixArgs) -> Result<Box<dyn Fix>> {
    fa.args.count(FIRST, FIRST)?;
    Ok(Box::new(Enforce2d {
        id: fa.id.clone(),
        groupbit: fa.groupbit,
    }))
}

/// The fix.
#[derive(Clone, Debug)]
pub struct Enforce2d {
    id: String,
    groupbit: u32,
}

impl Fix for Enforce2d {
    fn id(&self) -> &str {
        &self.id
    }

    fn style(&self) -> &'static str {
        "enforce2d"
    }

    fn groupbit(&self) -> u32 {
        self.groupbit
    }

    fn hooks(&self) -> Hooks {
        Hooks::POST_FORCE
    }

    fn init(&mut self, ctx: &mut FixContext) -> std::result::Result<(), RunError> {
        if ctx.system.dimension != 2 {
            return Err(RunError::Setup(format!(
                "fix {} enforce2d needs a 2d simulation (dimension 2)",
                self.id
            )));
        }
        Ok(())
    }

    fn post_force(&mut self, ctx: &mut FixContext) {
        let bit = self.groupbit;
        let Atoms {
            nlocal,
            f,
            v,
            vest,
            mask,
            ..
        } = &mut ctx.system.atoms;
        let n = *nlocal;
        f[..n]
            .par_iter_mut()
            .zip(v[..n].par_iter_mut())
            .zip(vest[..n].par_iter_mut())
            .zip(mask[..n].par_iter())
            .for_each(|(((f, v), ve), mk)| {
                if mk & bit != 0 {
                    f.z = 0.0;
                    v.z = 0.0;
                    ve.z = 0.0;
                }
            });
    }
}
