//! Per-atom values that dump styles write: the dumped atoms of this rank,
//! atom attributes (the names of `compute property/atom`) and `c_ID`,
//! `c_ID[i]`, `v_name`, `f_ID` references, checked when the dump is
//! defined (LAMMPS checks them in the dump's constructor) and evaluated
//! through the run's [`Evaluator`] when a snapshot is written.

use crate::commands::args::Args;
use crate::input::diagnostics::Result;
use crate::run::compute::atom_attribute;
use crate::run::monitor::{Defined, Quantity, Source};
use crate::run::Evaluator;
use crate::system::System;

/// Local indices of the atoms of the group `groupbit`, in storage order.
pub fn selected(system: &System, groupbit: u32) -> Vec<usize> {
    let atoms = &system.atoms;
    (0..atoms.nlocal)
        .filter(|&i| atoms.mask[i] & groupbit != 0)
        .collect()
}

/// Attribute `name` (one of `run::compute::ATOM_ATTRIBUTES`) of the atoms
/// `rows`.
pub fn attribute_values(system: &System, name: &str, rows: &[usize]) -> Vec<f64> {
    rows.iter()
        .map(|&i| atom_attribute(&system.atoms, system.domain.as_ref(), name, i).unwrap_or(0.0))
        .collect()
}

/// The per-atom values `q` of the atoms `rows`.
pub fn quantity_values(
    ev: &mut dyn Evaluator,
    q: &Quantity,
    rows: &[usize],
) -> std::result::Result<Vec<f64>, String> {
    let all = ev.per_atom(q)?;
    rows.iter()
        .map(|&i| {
            all.get(i)
                .copied()
                .ok_or_else(|| format!("{q} has {} values for the local atoms", all.len()))
        })
        .collect()
}

/// Argument `i` as a `c_`/`v_`/`f_` reference to per-atom values that
/// exist now; `Ok(None)` when the word has none of the prefixes.
pub fn per_atom_quantity(
    args: &Args,
    i: usize,
    defined: &dyn Defined,
    style: &str,
) -> Result<Option<Quantity>> {
    let word = args.str(i, "a dump value")?;
    let q = match Quantity::parse(word) {
        Ok(Some(q)) => q,
        Ok(None) => return Ok(None),
        Err(m) => return Err(args.error_at(i, m)),
    };
    let problem = match q.source {
        Source::Compute => match defined.compute(&q.id) {
            None => Some(format!("could not find dump {style} compute ID '{}'", q.id)),
            Some(info) => match (info.per_atom, q.index, q.index2) {
                (_, _, Some(_)) => Some(format!("{word}: per-atom values take one index at most")),
                (Some(0), None, _) => None,
                (Some(n), Some(k), _) if n > 0 && k <= n => None,
                (Some(0), Some(_), _) => Some(format!(
                    "{word}: compute {} has a per-atom vector, not an array; use c_{}",
                    q.id, q.id
                )),
                (Some(n), Some(_), _) => Some(format!(
                    "{word}: compute {} has {n} per-atom columns",
                    q.id
                )),
                (Some(n), None, _) => Some(format!(
                    "{word}: compute {} has a per-atom array of {n} columns; use c_{}[1] ... c_{}[{n}]",
                    q.id, q.id, q.id
                )),
                (None, _, _) => Some(format!(
                    "compute {} does not calculate per-atom values",
                    q.id
                )),
            },
        },
        Source::Variable => match defined.variable(&q.id) {
            None => Some(format!(
                "could not find dump {style} variable name '{}'",
                q.id
            )),
            Some("atom") => None,
            Some(other) => Some(format!(
                "dump {style} variable '{}' is not atom-style (it is {other}-style)",
                q.id
            )),
        },
        Source::Fix => Some(match defined.fix(&q.id) {
            None => format!("could not find dump {style} fix ID '{}'", q.id),
            Some(s) => format!(
                "fix {} ({s}) does not calculate per-atom values (no talus fix does)",
                q.id
            ),
        }),
    };
    match problem {
        None => Ok(Some(q)),
        Some(m) => Err(args
            .error_at(i, m)
            .expected("a per-atom compute (c_ID, c_ID[i]) or an atom-style variable (v_name)")),
    }
}
