//! `compute ID GROUP reduce MODE INPUT1 INPUT2 ...`: reduces per-atom
//! values of the group's atoms to one number per input (LAMMPS
//! `compute reduce`): a global scalar for one input, a global vector
//! otherwise.
//!
//! - MODE: `sum sumsq sumabs min max ave avesq aveabs` (`ave*` divide by
//!   the number of atoms in the group; `min`/`max` of no atoms are
//!   1e20/-1e20, as LAMMPS);
//! - INPUT: an atom attribute (`x vx fx mass rho ...`, see
//!   `compute property/atom`), `c_ID` (a per-atom vector), `c_ID[N]`
//!   (column N of a per-atom array), `v_name` (an atom-style variable);
//! - the `sum` modes are extensive (divided by the atom count in thermo
//!   output under `thermo_modify norm yes`).
//!
//! Sums are taken in fixed blocks of atoms, so the result does not depend
//! on the number of threads.

use super::registry::{ComputeArgs, ComputeStyleEntry, FIRST};
use crate::comm::ReduceOp;
use crate::input::diagnostics::Result;
use crate::run::compute::{atom_attribute_vector, is_atom_attribute, is_force_attribute};
use crate::run::monitor::{Quantity, Source};
use crate::run::thermo::deterministic_sum;
use crate::run::{Compute, ComputeInfo, Evaluator};

/// The registry entry.
pub const ENTRY: ComputeStyleEntry = ComputeStyleEntry {
    name: "reduce",
    usage: "compute ID GROUP reduce sum|sumsq|sumabs|min|max|ave|avesq|aveabs INPUT1 [INPUT2 ...]  (INPUT: x vx fx mass rho ... | c_ID | c_ID[N] | v_name)",
    summary: "reduce per-atom values to a global scalar or vector",
    create,
};

/// Reduction modes, as typed.
pub const MODES: [&str; 8] = [
    "sum", "sumsq", "sumabs", "min", "max", "ave", "avesq", "aveabs",
];

/// LAMMPS's start value of min/max reductions.
const BIG: f64 = 1.0e20;

/// One input.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Input {
    /// An atom attribute.
    Attribute(String),
    /// A compute's per-atom values or an atom-style variable.
    Data(Quantity),
}

fn create(ca: &ComputeArgs) -> Result<Box<dyn Compute>> {
    let a = ca.args;
    a.count(FIRST + 2, usize::MAX)?;
    let mode = a.choice(FIRST, "reduce mode", &MODES)?;
    let mut inputs = Vec::new();
    for i in FIRST + 1..a.len() {
        let w = a.str(i, "an input")?;
        if matches!(w, "replace" | "inputs") {
            return Err(a
                .error_at(
                    i,
                    format!("compute reduce keyword '{w}' is not supported by talus"),
                )
                .hint("inputs are per-atom values; replace is not implemented"));
        }
        let input = match Quantity::parse(w).map_err(|m| a.error_at(i, m))? {
            None if is_atom_attribute(w) => Input::Attribute(w.to_string()),
            None => {
                return Err(a
                    .error_at(i, format!("invalid input '{w}' for compute reduce"))
                    .expected(
                        "an atom attribute (x, vx, fx, mass, rho ...), c_ID, c_ID[N] or v_name",
                    ))
            }
            Some(q) => {
                check_input(ca, i, &q)?;
                Input::Data(q)
            }
        };
        inputs.push(input);
    }
    Ok(Box::new(Reduce {
        id: ca.id.clone(),
        group: ca.group.clone(),
        groupbit: ca.groupbit,
        mode,
        inputs,
    }))
}

/// LAMMPS's checks of a reduce input at creation.
fn check_input(ca: &ComputeArgs, i: usize, q: &Quantity) -> Result<()> {
    let a = ca.args;
    match q.source {
        Source::Compute => {
            let Some(info) = ca.defined.compute(&q.id) else {
                return Err(a.error_at(
                    i,
                    format!("compute '{}' for compute reduce does not exist", q.id),
                ));
            };
            if q.index2.is_some() {
                return Err(a.error_at(i, format!("{q}: per-atom values take one index")));
            }
            match (info.per_atom, q.index) {
                (None, _) => Err(a
                    .error_at(
                        i,
                        format!("compute {} does not calculate per-atom values", q.id),
                    )
                    .hint(
                        "compute reduce reads per-atom values; global values are already numbers",
                    )),
                (Some(0), Some(_)) => Err(a.error_at(
                    i,
                    format!(
                        "compute {} calculates a per-atom vector, not an array: use c_{}",
                        q.id, q.id
                    ),
                )),
                (Some(n), None) if n > 0 => Err(a.error_at(
                    i,
                    format!(
                        "compute {} calculates a per-atom array of {n} columns: use c_{}[N]",
                        q.id, q.id
                    ),
                )),
                (Some(n), Some(k)) if k > n => {
                    Err(a.error_at(i, format!("{q}: compute {} has {n} columns", q.id)))
                }
                _ => Ok(()),
            }
        }
        Source::Variable => match ca.defined.variable(&q.id) {
            None => Err(a.error_at(
                i,
                format!("variable '{}' for compute reduce is not defined", q.id),
            )),
            Some("atom") => Ok(()),
            Some(style) => Err(a
                .error_at(
                    i,
                    format!("variable '{}' is {style}-style, not atom-style", q.id),
                )
                .expected("an atom-style variable")),
        },
        Source::Fix => Err(a
            .error_at(i, format!("{q}: fixes have no per-atom values in talus"))
            .expected("an atom attribute, c_ID, c_ID[N] or v_name")),
    }
}

/// The compute.
#[derive(Clone, Debug)]
pub struct Reduce {
    id: String,
    group: String,
    groupbit: u32,
    mode: usize,
    inputs: Vec<Input>,
}

impl Reduce {
    fn one(&self, ev: &mut dyn Evaluator, k: usize) -> std::result::Result<f64, String> {
        let values = match &self.inputs[k] {
            Input::Attribute(name) => {
                let sys = ev.system();
                atom_attribute_vector(&sys.atoms, sys.domain.as_ref(), name, u32::MAX)
                    .ok_or_else(|| format!("'{name}' is not an atom attribute"))?
            }
            Input::Data(q) => ev.per_atom(q)?,
        };
        let a = &ev.system().atoms;
        let n = a.nlocal.min(values.len());
        let bit = self.groupbit;
        let member = |i: usize| a.mask[i] & bit != 0;
        let comm = ev.comm();
        let term = |f: fn(f64) -> f64| {
            deterministic_sum(n, |i| if member(i) { f(values[i]) } else { 0.0 })
        };
        let count = || {
            let c = (0..n).filter(|&i| member(i)).count() as f64;
            comm.allreduce_sum(c)
        };
        let ave = |s: f64| {
            let c = count();
            if c > 0.0 {
                s / c
            } else {
                s
            }
        };
        Ok(match MODES[self.mode] {
            "sum" => comm.allreduce_sum(term(|x| x)),
            "sumsq" => comm.allreduce_sum(term(|x| x * x)),
            "sumabs" => comm.allreduce_sum(term(f64::abs)),
            "ave" => ave(comm.allreduce_sum(term(|x| x))),
            "avesq" => ave(comm.allreduce_sum(term(|x| x * x))),
            "aveabs" => ave(comm.allreduce_sum(term(f64::abs))),
            "min" => {
                let m = (0..n)
                    .filter(|&i| member(i))
                    .map(|i| values[i])
                    .fold(BIG, f64::min);
                comm.allreduce(m, ReduceOp::Min)
            }
            _ => {
                let m = (0..n)
                    .filter(|&i| member(i))
                    .map(|i| values[i])
                    .fold(-BIG, f64::max);
                comm.allreduce(m, ReduceOp::Max)
            }
        })
    }
}

impl Compute for Reduce {
    fn id(&self) -> &str {
        &self.id
    }

    fn style(&self) -> &'static str {
        "reduce"
    }

    fn group(&self) -> &str {
        &self.group
    }

    fn info(&self) -> ComputeInfo {
        let one = self.inputs.len() == 1;
        ComputeInfo {
            scalar: one,
            vector: if one { None } else { Some(self.inputs.len()) },
            extensive: self.mode <= 2,
            ..ComputeInfo::default()
        }
    }

    fn reads_forces(&self) -> bool {
        (self.inputs.iter()).any(|i| matches!(i, Input::Attribute(n) if is_force_attribute(n)))
    }

    fn scalar(&self, ev: &mut dyn Evaluator) -> std::result::Result<f64, String> {
        if self.inputs.len() != 1 {
            return Err(format!(
                "compute {} reduces {} inputs to a vector: use c_{}[1] ... c_{}[{}]",
                self.id,
                self.inputs.len(),
                self.id,
                self.id,
                self.inputs.len()
            ));
        }
        self.one(ev, 0)
    }

    fn vector(&self, ev: &mut dyn Evaluator) -> std::result::Result<Vec<f64>, String> {
        if self.inputs.len() == 1 {
            return Err(format!(
                "compute {} reduces one input to a scalar: use c_{}",
                self.id, self.id
            ));
        }
        (0..self.inputs.len()).map(|k| self.one(ev, k)).collect()
    }
}
