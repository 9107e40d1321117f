//! The one neighbour loop of LAMMPS's SPH fluid pair styles (not a style):
//! `sph/taitwater`, `sph/taitwater/morris`, `sph/idealgas` and
//! `sph/heatconduction` differ only in their equation of state, viscosity
//! and which rates they produce ([`Law`]); each style file holds its
//! registry entry and coefficient names.
//!
//! One pass, a gather over the full neighbour list of each local atom: for
//! every neighbour `j` with `r^2 < h_ij^2` (the pair cutoff `h` is the
//! Lucy kernel support), with `F = (dW/dr)/r`, `dx = x_i - x_j`, `dv =
//! vest_i - vest_j`, `vr = dx.dv` (terms of [`crate::sph::lammps_sph`]):
//!
//! - pressure styles: `f_i += -m_i m_j (P_i + P_j + Pi_ij) F dx` with
//!   `P = p/rho^2` and Monaghan's `Pi_ij` (taitwater, idealgas) or
//!   `-m_i m_j (P_i + P_j) F dx + 2 nu m_i m_j F/(rho_i rho_j) dv` (Morris);
//!   `drho_i += m_j vr F`; `de_i += -1/2 (pressure part of f) . dv`
//!   (Morris: minus its viscous part `1/2 factor |dv|^2`, too);
//! - heat conduction: `de_i += 2 m_i m_j/(m_i + m_j) (rho_i + rho_j)/(rho_i
//!   rho_j) D (e_i - e_j) F`.
//!
//! Rates are added to `f`, `drho`, `desph`, which the engine clears before
//! the passes, so that sub-styles of `pair_style hybrid/overlay` add up.

use super::sph_table::{parse_numbers, TypeTable};
use crate::comm::Fields;
use crate::run::{ArgError, PairContext, RunError, TypeMask};
use crate::sph::lammps_sph::{
    ideal_gas_p_over_rho2, ideal_gas_sound_speed, lucy_dw_over_r, monaghan_viscosity,
    morris_factor, tait_b, tait_p_over_rho2,
};
use crate::system::System;
use nalgebra::Vector3;
use rayon::prelude::*;

/// What a style computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Law {
    /// Tait water with Monaghan's artificial viscosity
    /// (`rho0 c0 alpha h`).
    Tait,
    /// Tait water with the Morris viscosity (`rho0 c0 nu h`).
    TaitMorris,
    /// Ideal gas with Monaghan's artificial viscosity (`nu h`).
    IdealGas,
    /// Heat conduction (`D h`).
    HeatConduction,
}

impl Law {
    /// The coefficient names of `pair_coeff`, each flagged when it must be
    /// positive.
    fn names(self) -> &'static [(&'static str, bool)] {
        match self {
            Law::Tait => &[("rho0", true), ("c0", true), ("alpha", false), ("h", true)],
            Law::TaitMorris => &[("rho0", true), ("c0", true), ("nu", false), ("h", true)],
            Law::IdealGas => &[("nu", false), ("h", true)],
            Law::HeatConduction => &[("D", false), ("h", true)],
        }
    }

    /// Whether the style has a per-type Tait equation of state.
    fn tait(self) -> bool {
        matches!(self, Law::Tait | Law::TaitMorris)
    }
}

/// Per-pair coefficients: the viscosity (or diffusion) coefficient and the
/// cutoff `h` with its square.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairCoeff {
    /// `alpha`, `nu` or `D`.
    pub k: f64,
    /// Cutoff (kernel support).
    pub h: f64,
    /// `h^2`.
    pub hsq: f64,
}

/// Per-type Tait parameters.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct TaitType {
    rho0: f64,
    c0: f64,
    b: f64,
}

/// A fluid pair style.
#[derive(Clone, Debug)]
pub struct SphFluid {
    style: &'static str,
    law: Law,
    pairs: TypeTable<PairCoeff>,
    /// Tait parameters by type (index = type), set by every `pair_coeff`
    /// whose I range holds the type (LAMMPS keeps them per type).
    tait: Vec<Option<TaitType>>,
    dimension: usize,
}

impl SphFluid {
    /// A style without coefficients.
    pub fn new(style: &'static str, law: Law) -> Self {
        SphFluid {
            style,
            law,
            pairs: TypeTable::new(),
            tait: Vec::new(),
            dimension: 3,
        }
    }

    /// The style name.
    pub fn style(&self) -> &'static str {
        self.style
    }

    /// The largest cutoff given.
    pub fn cutoff(&self) -> f64 {
        self.pairs.max_of(|c| c.h)
    }

    /// `pair_coeff I J` with the style's coefficients.
    pub fn coeff(
        &mut self,
        itypes: (u32, u32),
        jtypes: (u32, u32),
        args: &[&str],
    ) -> Result<(), ArgError> {
        let v = parse_numbers(args, self.law.names())?;
        let (k, h) = (v[v.len() - 2], v[v.len() - 1]);
        self.pairs
            .set(itypes, jtypes, PairCoeff { k, h, hsq: h * h })?;
        if self.law.tait() {
            let t = TaitType {
                rho0: v[0],
                c0: v[1],
                b: tait_b(v[0], v[1]),
            };
            let (lo, hi) = if itypes.0 == itypes.1 && jtypes.0 == jtypes.1 {
                (itypes.0.min(jtypes.0), itypes.0.min(jtypes.0))
            } else {
                itypes
            };
            if self.tait.len() <= hi as usize {
                self.tait.resize(hi as usize + 1, None);
            }
            for t_i in lo..=hi {
                self.tait[t_i as usize] = Some(t);
            }
        }
        Ok(())
    }

    /// Restricts the style to the pairs of `mask`.
    pub fn restrict(&mut self, mask: &TypeMask) {
        self.pairs.restrict(mask);
    }

    /// Builds the tables for the run.
    pub fn init(&mut self, system: &System) -> Result<(), RunError> {
        self.pairs.build(system.ntypes, self.style)?;
        self.dimension = system.dimension;
        if self.law.tait() {
            self.tait.resize(system.ntypes + 1, None);
            for t in 1..=system.ntypes as u32 {
                if self.pairs.type_active(t) && self.tait[t as usize].is_none() {
                    return Err(RunError::Setup(format!(
                        "pair style {}: type {t} has no rho0 and c0 (give pair_coeff {t} J ...)",
                        self.style
                    )));
                }
            }
        }
        Ok(())
    }

    /// Per-atom `p/rho^2` and sound speed of every atom (local and halo).
    fn states(&self, ctx: &PairContext) -> Vec<(f64, f64)> {
        let a = &*ctx.atoms;
        (0..a.len())
            .into_par_iter()
            .map(|i| match self.law {
                Law::Tait | Law::TaitMorris => match self.tait.get(a.kind[i] as usize) {
                    Some(Some(t)) => (tait_p_over_rho2(a.rho[i], t.rho0, t.b), t.c0),
                    _ => (0.0, 0.0),
                },
                Law::IdealGas => (
                    ideal_gas_p_over_rho2(a.esph[i], a.mass[i], a.rho[i]),
                    ideal_gas_sound_speed(a.esph[i], a.mass[i]),
                ),
                Law::HeatConduction => (0.0, 0.0),
            })
            .collect()
    }

    /// The sums of local atom `i`: force, density rate, energy rate.
    fn gather(&self, ctx: &PairContext, st: &[(f64, f64)], i: usize) -> (Vector3<f64>, f64, f64) {
        let a = &*ctx.atoms;
        let (ti, mi, rho_i, (pi, ci)) = (a.kind[i], a.mass[i], a.rho[i], st[i]);
        let mut f = Vector3::zeros();
        let (mut drho, mut de) = (0.0, 0.0);
        for &j in ctx.neighbors.iter(i) {
            let j = j as usize;
            let Some(c) = self.pairs.get(ti, a.kind[j]) else {
                continue;
            };
            let dx = a.x[i] - a.x[j];
            let rsq = dx.norm_squared();
            if rsq >= c.hsq {
                continue;
            }
            let wfd = lucy_dw_over_r(rsq.sqrt(), c.h, self.dimension);
            let (mj, rho_j, (pj, cj)) = (a.mass[j], a.rho[j], st[j]);
            if self.law == Law::HeatConduction {
                let mut d = 2.0 * mi * mj / (mi + mj);
                d *= (rho_i + rho_j) / (rho_i * rho_j);
                de += d * c.k * (a.esph[i] - a.esph[j]) * wfd;
                continue;
            }
            let dv = a.vest[i] - a.vest[j];
            let vr = dx.x * dv.x + dx.y * dv.y + dx.z * dv.z;
            let visc = match self.law {
                Law::TaitMorris => 0.0,
                _ => monaghan_viscosity(c.k, ci, cj, c.h, vr, rsq, rho_i, rho_j),
            };
            let fpair = -mi * mj * (pi + pj + visc) * wfd;
            f += dx * fpair;
            drho += mj * vr * wfd;
            if self.law == Law::TaitMorris {
                let fv = morris_factor(c.k, mi, mj, rho_i, rho_j, wfd);
                f += dv * fv;
                de += -0.5 * (fpair * vr + fv * dv.norm_squared());
            } else {
                de += -0.5 * fpair * vr;
            }
        }
        (f, drho, de)
    }

    /// The pass: adds every local atom's sums to `f`, `drho`, `desph`.
    pub fn compute(&self, ctx: &mut PairContext) {
        let st = self.states(ctx);
        let n = ctx.atoms.nlocal;
        let sums: Vec<_> = (0..n)
            .into_par_iter()
            .map(|i| self.gather(ctx, &st, i))
            .collect();
        let a = &mut *ctx.atoms;
        for (i, (f, drho, de)) in sums.into_iter().enumerate() {
            a.f[i] += f;
            a.drho[i] += drho;
            a.desph[i] += de;
        }
    }

    /// Nothing to forward: the rates are only read by the integrators.
    pub fn forward_after(&self) -> Fields {
        Fields::NONE
    }

    /// A line for the log.
    pub fn describe(&self) -> String {
        format!("{} (cutoff {})", self.style, self.cutoff())
    }
}

/// Defines a fluid style: the type `$t` wrapping an [`SphFluid`] of law
/// `$law`, its [`crate::run::Pair`] implementation and its registry
/// `ENTRY`.
macro_rules! fluid_style {
    ($t:ident, $name:literal, $law:ident, $summary:literal) => {
        /// The registry entry.
        pub const ENTRY: $crate::styles::pair::registry::PairStyleEntry =
            $crate::styles::pair::registry::PairStyleEntry {
                name: $name,
                usage: concat!("pair_style ", $name),
                summary: $summary,
                create,
            };

        fn create(
            args: &$crate::commands::args::Args,
        ) -> $crate::input::diagnostics::Result<Box<dyn $crate::run::Pair>> {
            args.count(1, 1)?;
            Ok(Box::new($t(
                $crate::styles::pair::sph_fluid::SphFluid::new(
                    $name,
                    $crate::styles::pair::sph_fluid::Law::$law,
                ),
            )))
        }

        /// The style.
        #[derive(Clone, Debug)]
        pub struct $t(pub $crate::styles::pair::sph_fluid::SphFluid);

        impl $crate::run::Pair for $t {
            fn style(&self) -> &'static str {
                self.0.style()
            }
            fn cutoff(&self) -> f64 {
                self.0.cutoff()
            }
            fn coeff(
                &mut self,
                itypes: (u32, u32),
                jtypes: (u32, u32),
                args: &[&str],
            ) -> Result<(), $crate::run::ArgError> {
                self.0.coeff(itypes, jtypes, args)
            }
            fn init(
                &mut self,
                system: &$crate::system::System,
                _walls: &$crate::run::WallTable,
            ) -> Result<(), $crate::run::RunError> {
                self.0.init(system)
            }
            fn passes(&self) -> usize {
                1
            }
            fn compute(
                &self,
                _k: usize,
                ctx: &mut $crate::run::PairContext,
            ) -> Result<(), $crate::run::RunError> {
                self.0.compute(ctx);
                Ok(())
            }
            fn forward_after(&self, _k: usize) -> $crate::comm::Fields {
                self.0.forward_after()
            }
            fn restrict(&mut self, mask: &$crate::run::TypeMask) {
                self.0.restrict(mask);
            }
            fn describe(&self) -> String {
                self.0.describe()
            }
        }
    };
}
pub(crate) use fluid_style;
