//! `fix ID GROUP viscous GAMMA [scale TYPE RATIO ...]`: a damping force
//! `f = -gamma v` on every atom of the group (LAMMPS `fix viscous`; `gamma`
//! in force/velocity units, `scale` multiplies it for one atom type). Not
//! Galilean invariant: meant for settling a system at rest, e.g. a layer
//! before gravity is tilted (`inputs/paper/in.inclined_plane`, `settle`).

use super::registry::{FixArgs, FixStyleEntry, FIRST};
use crate::input::diagnostics::Result;
use crate::run::{Fix, FixContext, Hooks};
use crate::system::atoms::Atoms;
use rayon::prelude::*;

/// The registry entry.
pub const ENTRY: FixStyleEntry = FixStyleEntry {
    name: "viscous",
    usage: "fix ID GROUP viscous GAMMA [scale TYPE RATIO ...]",
    summary: "damping force -gamma v (LAMMPS semantics), e.g. to settle a layer",
    create,
};

fn create(fa: &FixArgs) -> Result<Box<dyn Fix>> {
    let a = fa.args;
    a.count(FIRST + 1, usize::MAX)?;
    let gamma = a.f64(FIRST, "the damping coefficient gamma (force/velocity)")?;
    if !(gamma.is_finite() && gamma >= 0.0) {
        return Err(a
            .error_at(
                FIRST,
                format!("gamma must be a finite number >= 0, got {gamma}"),
            )
            .expected("a damping coefficient >= 0 in force/velocity units"));
    }
    let ntypes = fa.system.ntypes;
    let mut gamma_of_type = vec![gamma; ntypes + 1];
    let mut i = FIRST + 1;
    while i < a.len() {
        a.choice(i, "fix viscous keyword", &["scale"])?;
        if i + 2 >= a.len() {
            return Err(a
                .error_at(i, "scale needs an atom type and a ratio")
                .expected("scale TYPE RATIO"));
        }
        let t = a.int(i + 1, "an atom type")?;
        if t < 1 || t as usize > ntypes {
            return Err(a
                .error_at(i + 1, format!("atom type {t} does not exist"))
                .expected(format!("a type from 1 to {ntypes}")));
        }
        let ratio = a.f64(i + 2, "the scale ratio")?;
        if !ratio.is_finite() {
            return Err(a
                .error_at(i + 2, format!("the ratio must be finite, got {ratio}"))
                .expected("a number"));
        }
        gamma_of_type[t as usize] = gamma * ratio;
        i += 3;
    }
    Ok(Box::new(Viscous {
        id: fa.id.clone(),
        groupbit: fa.groupbit,
        gamma_of_type,
    }))
}

/// The fix.
#[derive(Clone, Debug)]
pub struct Viscous {
    id: String,
    groupbit: u32,
    /// `gamma` by atom type (index 0 unused).
    gamma_of_type: Vec<f64>,
}

impl Fix for Viscous {
    fn id(&self) -> &str {
        &self.id
    }

    fn style(&self) -> &'static str {
        "viscous"
    }

    fn groupbit(&self) -> u32 {
        self.groupbit
    }

    fn hooks(&self) -> Hooks {
        Hooks::POST_FORCE
    }

    fn post_force(&mut self, ctx: &mut FixContext) {
        let (gamma, bit) = (&self.gamma_of_type[..], self.groupbit);
        let Atoms {
            nlocal,
            f,
            v,
            mask,
            kind,
            ..
        } = &mut ctx.system.atoms;
        let n = *nlocal;
        f[..n]
            .par_iter_mut()
            .zip(v[..n].par_iter())
            .zip(mask[..n].par_iter().zip(kind[..n].par_iter()))
            .for_each(|((f, v), (mk, t))| {
                if mk & bit != 0 {
                    *f -= v * gamma[*t as usize];
                }
            });
    }
}
