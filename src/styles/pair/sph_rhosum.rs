//! `pair_style sph/rhosum Nstep`, `pair_coeff I J h`: LAMMPS's SPH-package
//! summation density, every `Nstep` steps (0: never).
//!
//! On a step `n` with `n % Nstep == 0` (the set-up of a run included), one
//! pass sets, for every local atom `i` of a type the style computes,
//! `rho_i = m_i W(0; h_ii) + sum_j m_j W(r_ij; h_ij)` over the neighbours
//! with `r^2 < h_ij^2` (read from the engine's
//! [`crate::neighbor::NearList`], in tag order), `W` the quartic kernel of
//! [`crate::sph::lammps_sph::quartic_w`] (`QuarticW`); then the densities are forwarded
//! to the halo atoms. On other steps the densities are left as they are.
//!
//! When the engine leaves the pairs of frozen atoms out of its lists
//! ([`crate::run::frozen`]), a frozen atom's sum goes on with the terms of
//! its frozen partners (`j` frozen, `vest_j == vest_i`), which never
//! change during a run: they are summed in tag order (from a list of those
//! pairs alone, [`Pairs::Within`]) at a run's start and for atoms new to
//! the rank, kept by tag for the run, and added after the near-list sum.

use super::registry::PairStyleEntry;
use super::scratch::Scratch;
use super::sph_table::{parse_numbers, ByTypePair, Table, TypeTable, Uniform};
use crate::comm::Fields;
use crate::commands::args::Args;
use crate::input::diagnostics::Result;
use crate::neighbor::{NearList, NeighborError, NeighborList, Pairs};
use crate::run::frozen::FrozenAtoms;
use crate::run::{ArgError, Pair, PairContext, RunError, TypeMask, WallTable};
use crate::sph::lammps_sph::QuarticW;
use crate::system::atoms::Atoms;
use crate::system::System;
use rayon::prelude::*;
use std::collections::HashMap;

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
        kernels: Vec::new(),
        uniform: None,
        stride: 1,
        active: Vec::new(),
        self_w: Vec::new(),
        frozen: Scratch::default(),
    }))
}

/// The style.
#[derive(Clone, Debug)]
pub struct SphRhosum {
    nstep: u64,
    cut: TypeTable<f64>,
    dimension: usize,
    /// The kernel of every type pair, flat (`ti * stride + tj`; `hsq =
    /// -inf` for pairs not computed), and the one kernel when every pair
    /// has it; set by `init`.
    kernels: Vec<QuarticW>,
    uniform: Option<QuarticW>,
    stride: usize,
    /// By type: whether the style computes some pair of it, and `W(0)` of
    /// its own pair (the self term), if computed; set by `init`.
    active: Vec<bool>,
    self_w: Vec<Option<f64>>,
    /// The density terms of the pairs of frozen atoms left out of the near
    /// list.
    frozen: Scratch<FrozenSums>,
}

/// The density terms of the frozen pairs of the local atoms at one marking
/// of the frozen atoms ([`FrozenAtoms`]).
#[derive(Debug, Default)]
struct FrozenSums {
    /// The run and the marking they are for.
    run: Option<u64>,
    marking: Option<u64>,
    /// By local atom: its tag and its terms (0 for an atom not frozen).
    tags: Vec<i64>,
    sums: Vec<f64>,
}

/// Local atoms per parallel task.
const CHUNK: usize = 256;

/// A kernel that no distance reaches.
const NONE: QuarticW = QuarticW::NEVER;

impl SphRhosum {
    /// The density of local atom `i` from its neighbours within the cutoff
    /// (`near`, with their squared distances), branch-free: a pair beyond
    /// its types' cutoff adds an exact zero, so the sum is that of the
    /// pairs within it, in list order.
    #[inline(always)]
    fn density<K: ByTypePair<QuarticW>>(
        &self,
        atoms: AtomsRead,
        near: &NearList,
        kernels: &K,
        i: usize,
    ) -> f64 {
        let ti = atoms.kind[i];
        let mut rho = match self.self_w.get(ti as usize) {
            Some(Some(w0)) => atoms.mass[i] * w0,
            _ => 0.0,
        };
        let (js, rsqs) = near.iter(i);
        for (&j, &rsq) in js.iter().zip(rsqs) {
            let j = j as usize;
            let w = kernels.of(ti, kernels.kind(atoms.kind, j));
            let term = atoms.mass[j] * w.at(rsq);
            rho += if rsq < w.hsq { term } else { 0.0 };
        }
        rho
    }

    /// The density terms of local atom `i` from its frozen partners
    /// (`pairs`: the pairs within the classes of
    /// [`crate::run::frozen::FrozenAtoms::class`], sorted by tag), within
    /// the types' cutoff, in list order; 0 for an atom that is not frozen.
    fn frozen_sum<K: ByTypePair<QuarticW>>(
        a: &Atoms,
        pairs: &NeighborList,
        kernels: &K,
        class: &[u32],
        i: usize,
    ) -> f64 {
        let ci = class[i];
        if ci == 0 {
            return 0.0;
        }
        let (ti, xi) = (a.kind[i], a.x[i]);
        let mut rho = 0.0;
        for &j in pairs.iter(i) {
            let j = j as usize;
            if class[j] == ci {
                let rsq = (xi - a.x[j]).norm_squared();
                let w = kernels.of(ti, kernels.kind(&a.kind, j));
                if rsq < w.hsq {
                    rho += a.mass[j] * w.at(rsq);
                }
            }
        }
        rho
    }

    /// Brings `cache` to the marking of `frozen`: the same local atoms in
    /// the same order keep their terms; within the run, terms move with
    /// their atoms' tags; atoms without terms (a new run, atoms new to the
    /// rank) have them summed from the pairs within the frozen classes.
    fn update_frozen<K: ByTypePair<QuarticW>>(
        &self,
        cache: &mut FrozenSums,
        a: &Atoms,
        frozen: FrozenAtoms,
        kernels: &K,
    ) -> std::result::Result<(), NeighborError> {
        let tags = &a.tag[..a.nlocal];
        let same_run = cache.run == Some(frozen.run);
        if !(same_run && cache.tags == tags) {
            let known: HashMap<i64, f64> = if same_run {
                cache
                    .tags
                    .iter()
                    .copied()
                    .zip(cache.sums.iter().copied())
                    .collect()
            } else {
                HashMap::new()
            };
            let old: Vec<Option<f64>> = tags.iter().map(|t| known.get(t).copied()).collect();
            if old.iter().all(Option::is_some) {
                cache.sums = old.into_iter().flatten().collect();
            } else {
                let (cutoff, within) = (self.cutoff(), Pairs::Within(frozen.class));
                let mut pairs = NeighborList::new();
                pairs.build_pairs(&a.x, &a.tag, a.nlocal, cutoff, 0.0, within)?;
                (0..a.nlocal)
                    .into_par_iter()
                    .with_min_len(CHUNK)
                    .map(|i| Self::frozen_sum(a, &pairs, kernels, frozen.class, i))
                    .collect_into_vec(&mut cache.sums);
            }
            cache.tags.clear();
            cache.tags.extend_from_slice(tags);
        }
        cache.run = Some(frozen.run);
        cache.marking = Some(frozen.marking);
        Ok(())
    }

    /// Sets the density of every local atom of a type the style computes
    /// (in place: the sums read masses, types and the near list only),
    /// with the terms of the frozen pairs when the near list lacks them.
    fn densities<K: ByTypePair<QuarticW>>(
        &self,
        ctx: &mut PairContext,
        kernels: &K,
    ) -> std::result::Result<(), RunError> {
        let mut cache = self.frozen.lock();
        if let Some(frozen) = ctx.frozen {
            if cache.marking != Some(frozen.marking) {
                let step = ctx.step;
                (self.update_frozen(&mut cache, ctx.atoms, frozen, kernels))
                    .map_err(|error| RunError::Neighbor { step, error })?;
            }
        }
        let frozen = ctx.frozen.map(|_| &cache.sums[..]);
        let near = ctx.near;
        let Atoms {
            nlocal,
            kind,
            mass,
            rho,
            ..
        } = &mut *ctx.atoms;
        let atoms = AtomsRead { kind, mass };
        rho[..*nlocal]
            .par_iter_mut()
            .enumerate()
            .with_min_len(CHUNK)
            .for_each(|(i, r)| {
                if self.active.get(atoms.kind[i] as usize) == Some(&true) {
                    *r = self.density(atoms, near, kernels, i);
                    if let Some(sums) = frozen {
                        *r += sums[i];
                    }
                }
            });
        Ok(())
    }
}

/// What the density sums read of the atoms (local and halo).
#[derive(Clone, Copy)]
struct AtomsRead<'a> {
    kind: &'a [u32],
    mass: &'a [f64],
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
        self.cut.build(system.ntypes, "sph/rhosum")?;
        let stride = system.ntypes + 1;
        self.stride = stride;
        self.kernels = (0..stride * stride)
            .map(
                |k| match self.cut.get((k / stride) as u32, (k % stride) as u32) {
                    Some(&h) => QuarticW::new(h, self.dimension),
                    None => NONE,
                },
            )
            .collect();
        let first = self.kernels.get(stride + 1).copied();
        let uniform = (1..stride)
            .flat_map(|ti| (1..stride).map(move |tj| ti * stride + tj))
            .all(|k| Some(self.kernels[k]) == first);
        self.uniform = if uniform { first } else { None };
        self.active = (0..stride as u32)
            .map(|t| self.cut.type_active(t))
            .collect();
        self.self_w = (0..stride)
            .map(|t| {
                let w = self.kernels[t * stride + t];
                (w.hsq > 0.0).then(|| w.at(0.0))
            })
            .collect();
        Ok(())
    }

    fn passes(&self) -> usize {
        1
    }

    fn compute(&self, _k: usize, ctx: &mut PairContext) -> std::result::Result<(), RunError> {
        if self.nstep == 0 || !ctx.force_step.is_multiple_of(self.nstep) {
            return Ok(());
        }
        if !ctx.near.covers(self.cutoff()) {
            return Err(RunError::Setup(
                "sph/rhosum: the engine built no near list".to_string(),
            ));
        }
        match self.uniform {
            Some(w) => self.densities(ctx, &Uniform(w)),
            None => {
                let table = Table {
                    flat: &self.kernels,
                    stride: self.stride,
                    none: NONE,
                };
                self.densities(ctx, &table)
            }
        }
    }

    fn forward_after(&self, _k: usize) -> Fields {
        Fields::RHO
    }

    fn near_cutoff(&self) -> Option<f64> {
        Some(self.cutoff())
    }

    /// It adds the terms of the frozen pairs itself (cached per list
    /// build).
    fn can_skip_frozen_pairs(&self) -> bool {
        true
    }

    fn restrict(&mut self, mask: &TypeMask) {
        self.cut.restrict(mask);
    }

    fn describe(&self) -> String {
        format!("sph/rhosum every {} (cutoff {})", self.nstep, self.cutoff())
    }
}
