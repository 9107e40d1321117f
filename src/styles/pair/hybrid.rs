//! `pair_style hybrid STYLE1 ARGS1 STYLE2 ARGS2 ...` and
//! `pair_style hybrid/overlay ...` (LAMMPS semantics): several pair styles
//! at once, each computing the type pairs assigned to it by
//! `pair_coeff I J STYLE [K] ARGS...` (`K` picks one of several instances
//! of the same style; `pair_coeff I J none`: no interaction).
//!
//! With `hybrid` a type pair belongs to the style of its last `pair_coeff`;
//! with `hybrid/overlay` every style given for it computes it, in the order
//! of the `pair_style` line, and their forces and rates add up. The passes
//! of the sub-styles run one after the other, in that order, each with its
//! own halo forward (so `hybrid/overlay sph/rhosum 1 sph/taitwater`
//! computes the densities, forwards them, then the forces).

use super::registry::{self, PairStyleEntry};
use super::sph_table::TypeTable;
use crate::comm::Fields;
use crate::commands::args::Args;
use crate::input::diagnostics::Result;
use crate::run::{ArgError, Pair, PairContext, RunError, TypeMask, WallTable};
use crate::sph::TimestepLimits;
use crate::system::atoms::Atoms;
use crate::system::System;
use std::collections::BTreeMap;

/// The entry of `pair_style hybrid`.
pub const ENTRY: PairStyleEntry = PairStyleEntry {
    name: "hybrid",
    usage: "pair_style hybrid STYLE1 ARGS1 STYLE2 ARGS2 ...",
    summary: "several pair styles, one per type pair (pair_coeff I J STYLE ARGS)",
    create: create_hybrid,
};

/// The entry of `pair_style hybrid/overlay`.
pub const ENTRY_OVERLAY: PairStyleEntry = PairStyleEntry {
    name: "hybrid/overlay",
    usage: "pair_style hybrid/overlay STYLE1 ARGS1 STYLE2 ARGS2 ...",
    summary: "several pair styles whose interactions add up (pair_coeff I J STYLE ARGS)",
    create: create_overlay,
};

fn create_hybrid(args: &Args) -> Result<Box<dyn Pair>> {
    create(args, false)
}

fn create_overlay(args: &Args) -> Result<Box<dyn Pair>> {
    create(args, true)
}

fn is_hybrid(name: &str) -> bool {
    name == ENTRY.name || name == ENTRY_OVERLAY.name
}

fn create(args: &Args, overlay: bool) -> Result<Box<dyn Pair>> {
    args.count(2, usize::MAX)?;
    let style_at = |i: usize| {
        args.text(i)
            .filter(|w| !is_hybrid(w))
            .and_then(registry::find)
    };
    if style_at(1).is_none() {
        let w = args.text(1).unwrap_or_default();
        return Err(args
            .error_at(1, format!("'{w}' is not a pair style that hybrid can hold"))
            .expected(format!(
                "one of {}",
                registry::names()
                    .filter(|n| !is_hybrid(n))
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
    }
    let mut subs: Vec<Box<dyn Pair>> = Vec::new();
    let mut i = 1;
    while i < args.len() {
        let entry = style_at(i).expect("checked: a style starts here");
        let mut end = i + 1;
        while end < args.len() && style_at(end).is_none() {
            end += 1;
        }
        let mut words = vec![args.words[0].clone()];
        words.extend_from_slice(&args.words[i + 1..end + 1]);
        let sub_args = Args::new(words, entry.usage);
        let pair = (entry.create)(&sub_args)
            .map_err(|e| e.hint_if_none(format!("usage: {}", entry.usage)))?;
        subs.push(pair);
        i = end;
    }
    Ok(Box::new(Hybrid {
        overlay,
        subs,
        assign: BTreeMap::new(),
    }))
}

/// The style.
pub struct Hybrid {
    overlay: bool,
    subs: Vec<Box<dyn Pair>>,
    /// The sub-styles of each type pair `(i, j)`, `i <= j` (empty: `none`).
    assign: BTreeMap<(u32, u32), Vec<usize>>,
}

impl Hybrid {
    /// The sub-style and its pass for pass `k`.
    fn locate(&self, mut k: usize) -> (usize, usize) {
        for (s, sub) in self.subs.iter().enumerate() {
            if k < sub.passes() {
                return (s, k);
            }
            k -= sub.passes();
        }
        panic!("pass {k} beyond the passes of pair_style hybrid")
    }

    /// The sub-style named by `args[0]` (and `args[1]` when the style occurs
    /// more than once) and the number of words that named it.
    fn pick(&self, args: &[&str]) -> std::result::Result<(usize, usize), ArgError> {
        let name = args.first().copied().unwrap_or("");
        let names: Vec<&str> = self.subs.iter().map(|s| s.style()).collect();
        let hits: Vec<usize> = (0..names.len()).filter(|&k| names[k] == name).collect();
        match hits.len() {
            0 => Err(ArgError::new(
                0,
                format!("'{name}' is not a sub-style of this pair_style hybrid"),
            )
            .expected(format!("none or one of {}", names.join(", ")))),
            1 => Ok((hits[0], 1)),
            n => {
                let k = args
                    .get(1)
                    .and_then(|w| w.parse::<usize>().ok())
                    .filter(|k| (1..=n).contains(k))
                    .ok_or_else(|| {
                        ArgError::new(1, format!("{name} occurs {n} times in pair_style hybrid"))
                            .expected(format!("an instance number 1..{n}"))
                    })?;
                Ok((hits[k - 1], 2))
            }
        }
    }
}

impl Pair for Hybrid {
    fn style(&self) -> &'static str {
        if self.overlay {
            ENTRY_OVERLAY.name
        } else {
            ENTRY.name
        }
    }

    fn cutoff(&self) -> f64 {
        self.subs.iter().map(|s| s.cutoff()).fold(0.0, f64::max)
    }

    fn coeff(
        &mut self,
        itypes: (u32, u32),
        jtypes: (u32, u32),
        args: &[&str],
    ) -> std::result::Result<(), ArgError> {
        let pairs = TypeTable::<f64>::pairs(itypes, jtypes);
        if args.first() == Some(&"none") {
            if args.len() > 1 {
                return Err(ArgError::new(
                    1,
                    "pair_coeff I J none takes no coefficients",
                ));
            }
            for p in pairs {
                self.assign.insert(p, Vec::new());
            }
            return Ok(());
        }
        let (s, skip) = self.pick(args)?;
        self.subs[s]
            .coeff(itypes, jtypes, &args[skip..])
            .map_err(|mut e| {
                e.index += skip;
                e
            })?;
        for p in pairs {
            let list = self.assign.entry(p).or_default();
            if !self.overlay {
                list.clear();
            }
            if !list.contains(&s) {
                list.push(s);
            }
        }
        Ok(())
    }

    fn init(&mut self, system: &System, walls: &WallTable) -> std::result::Result<(), RunError> {
        let n = system.ntypes;
        let mut masks = vec![TypeMask::new(n); self.subs.len()];
        for i in 1..=n as u32 {
            for j in i..=n as u32 {
                let Some(list) = self.assign.get(&(i, j)) else {
                    return Err(RunError::Setup(format!(
                        "pair style {}: no sub-style for types {i} {j} \
                         (give pair_coeff {i} {j} STYLE ... or pair_coeff {i} {j} none)",
                        self.style()
                    )));
                };
                for &s in list {
                    masks[s].set(i, j, true);
                }
            }
        }
        for (sub, mask) in self.subs.iter_mut().zip(&masks) {
            sub.restrict(mask);
            sub.init(system, walls)?;
        }
        Ok(())
    }

    fn passes(&self) -> usize {
        self.subs.iter().map(|s| s.passes()).sum()
    }

    /// The largest of the sub-styles' (a longer list covers a shorter one).
    fn near_cutoff(&self) -> Option<f64> {
        self.subs
            .iter()
            .filter_map(|s| s.near_cutoff())
            .reduce(f64::max)
    }

    /// When every sub-style can.
    fn can_skip_frozen_pairs(&self) -> bool {
        self.subs.iter().all(|s| s.can_skip_frozen_pairs())
    }

    /// When every sub-style does (each adds its own pairs' part).
    fn tallies_virial(&self) -> bool {
        self.subs.iter().all(|s| s.tallies_virial())
    }

    fn compute(&self, k: usize, ctx: &mut PairContext) -> std::result::Result<(), RunError> {
        let (s, k) = self.locate(k);
        self.subs[s].compute(k, ctx)
    }

    fn forward_after(&self, k: usize) -> Fields {
        let (s, k) = self.locate(k);
        self.subs[s].forward_after(k)
    }

    fn timestep_limits(&self, atoms: &Atoms, groupbit: u32) -> TimestepLimits {
        self.subs
            .iter()
            .map(|s| s.timestep_limits(atoms, groupbit))
            .fold(TimestepLimits::UNLIMITED, TimestepLimits::min_with)
    }

    fn summation_rho0(&self) -> Vec<Option<f64>> {
        (self.subs.iter())
            .map(|s| s.summation_rho0())
            .find(|r| r.iter().any(Option::is_some))
            .unwrap_or_default()
    }

    fn describe(&self) -> String {
        let subs: Vec<String> = self.subs.iter().map(|s| s.describe()).collect();
        format!("{}: {}", self.style(), subs.join("; "))
    }
}
