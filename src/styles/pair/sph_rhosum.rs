//! `pair_style sph/rhosum Nstep`, `pair_coeff I J h`: LAMMPS's SPH-package
//! summation density, every `Nstep` steps (0: never).
//!
//! On a step `n` with `n % Nstep == 0` (the set-up of a run included), one
//! pass sets, for every local atom `i` of a type the style computes,
//! `rho_i = m_i W(0; h_ii) + sum_j m_j W(r_ij; h_ij)` over the neighbours
//! with `r^2 < h_ij^2`, `W` the quartic kernel of
//! [`crate::sph::lammps_sph::quartic_w`]; then the densities are forwarded
//! to the halo atoms. On other steps the densities are left as they are.

use super::registry::PairStyleEntry;
use super::sph_table::{parse_numbers, TypeTable};
use crate::comm::Fields;
use crate::commands::args::Args;
use crate::input::diagnostics::Result;
use crate::run::{ArgError, Pair, PairContext, RunError, TypeMask, WallTable};
use crate::sph::lammps_sph::quartic_w;
use crate::system::System;
use rayon::prelude::*;

/// The registry entry.
pub const ENTRY: PairStyleEntry = PairStyleEntry {
    name: "sph/rhosum",
    usage: "pair_style sph/rhosum Nstep",
    summary: "SPH summation density every Nstep steps (pair_coeff I J h)",
    create,
};

fn create(args: &Args) -> Result<Box<dyn Pair>> {
    args.count(2, 2)?;
    let nstep = args.count_arg(1, "the step interval Nstep")?;
    Ok(Box::new(SphRhosum {
        nstep,
        cut: TypeTable::new(),
        dimension: 3,
    }))
}

/// The style.
#[derive(Clone, Debug)]
pub struct SphRhosum {
    nstep: u64,
    cut: TypeTable<f64>,
    dimension: usize,
}

impl SphRhosum {
    /// The density of local atom `i`.
    fn density(&self, ctx: &PairContext, i: usize) -> f64 {
        let a = &*ctx.atoms;
        let ti = a.kind[i];
        let mut rho = match self.cut.get(ti, ti) {
            Some(&h) => a.mass[i] * quartic_w(0.0, h, self.dimension),
            None => 0.0,
        };
        for &j in ctx.neighbors.iter(i) {
            let j = j as usize;
            let Some(&h) = self.cut.get(ti, a.kind[j]) else {
                continue;
            };
            let rsq = (a.x[i] - a.x[j]).norm_squared();
            if rsq < h * h {
                rho += a.mass[j] * quartic_w(rsq, h, self.dimension);
            }
        }
        rho
    }
}

impl Pair for SphRhosum {
    fn style(&self) -> &'static str {
        "sph/rhosum"
    }

    fn cutoff(&self) -> f64 {
        self.cut.max_of(|h| *h)
    }

    fn coeff(
        &mut self,
        itypes: (u32, u32),
        jtypes: (u32, u32),
        args: &[&str],
    ) -> std::result::Result<(), ArgError> {
        let v = parse_numbers(args, &[("h", true)])?;
        self.cut.set(itypes, jtypes, v[0])
    }

    fn init(&mut self, system: &System, _walls: &WallTable) -> std::result::Result<(), RunError> {
        self.dimension = system.dimension;
        self.cut.build(system.ntypes, "sph/rhosum")
    }

    fn passes(&self) -> usize {
        1
    }

    fn compute(&self, _k: usize, ctx: &mut PairContext) -> std::result::Result<(), RunError> {
        if self.nstep == 0 || !ctx.force_step.is_multiple_of(self.nstep) {
            return Ok(());
        }
        let n = ctx.atoms.nlocal;
        let rho: Vec<Option<f64>> = (0..n)
            .into_par_iter()
            .map(|i| {
                self.cut
                    .type_active(ctx.atoms.kind[i])
                    .then(|| self.density(ctx, i))
            })
            .collect();
        for (i, r) in rho.into_iter().enumerate() {
            if let Some(r) = r {
                ctx.atoms.rho[i] = r;
            }
        }
        Ok(())
    }

    fn forward_after(&self, _k: usize) -> Fields {
        Fields::RHO
    }

    fn restrict(&mut self, mask: &TypeMask) {
        self.cut.restrict(mask);
    }

    fn describe(&self) -> String {
        format!("sph/rhosum every {} (cutoff {})", self.nstep, self.cutoff())
    }
}
