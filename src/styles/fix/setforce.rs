//! `fix ID GROUP setforce FX FY FZ`: sets force components of the group's
//! atoms after the pair passes (LAMMPS `fix setforce`); `NULL` leaves a
//! component alone.

use super::registry::{FixArgs, FixStyleEntry, FIRST};
use crate::input::diagnostics::Result;
use crate::run::{Fix, FixContext, Hooks};
use crate::system::atoms::Atoms;
use rayon::prelude::*;

/// The registry entry.
pub const ENTRY: FixStyleEntry = FixStyleEntry {
    name: "setforce",
    usage: "fix ID GROUP setforce FX|NULL FY|NULL FZ|NULL",
    summary: "set force components (NULL: unchanged)",
    create,
};

fn create(fa: &FixArgs) -> Result<Box<dyn Fix>> {
    let a = fa.args;
    a.count(FIRST + 3, FIRST + 3)?;
    let mut value = [None; 3];
    for (d, v) in value.iter_mut().enumerate() {
        let what = ["FX", "FY", "FZ"][d];
        if a.str(FIRST + d, what)? != "NULL" {
            *v = Some(a.f64(FIRST + d, &format!("{what} (a number or NULL)"))?);
        }
    }
    Ok(Box::new(SetForce {
        id: fa.id.clone(),
        groupbit: fa.groupbit,
        value,
    }))
}

/// The fix.
#[derive(Clone, Debug)]
pub struct SetForce {
    id: String,
    groupbit: u32,
    value: [Option<f64>; 3],
}

impl SetForce {
    /// Sets the given components on the atoms of `groupbit`.
    pub fn new(id: &str, groupbit: u32, value: [Option<f64>; 3]) -> Self {
        Self {
            id: id.to_string(),
            groupbit,
            value,
        }
    }
}

impl Fix for SetForce {
    fn id(&self) -> &str {
        &self.id
    }

    fn style(&self) -> &'static str {
        "setforce"
    }

    fn groupbit(&self) -> u32 {
        self.groupbit
    }

    fn hooks(&self) -> Hooks {
        Hooks::POST_FORCE
    }

    /// Sets forces only.
    fn moves_atoms(&self) -> bool {
        false
    }

    /// Overwrites forces without reading them.
    fn forces_read(&self) -> u32 {
        0
    }

    fn post_force(&mut self, ctx: &mut FixContext) {
        let (value, bit) = (self.value, self.groupbit);
        let Atoms {
            nlocal, f, mask, ..
        } = &mut ctx.system.atoms;
        let n = *nlocal;
        f[..n]
            .par_iter_mut()
            .zip(mask[..n].par_iter())
            .for_each(|(f, mk)| {
                if mk & bit != 0 {
                    for d in 0..3 {
                        if let Some(v) = value[d] {
                            f[d] = v;
                        }
                    }
                }
            });
    }
}
