//! The `group` command.

use super::args::Args;
use super::atom_util::{count_local, group_bit, region, require_box};
use super::CommandEntry;
use crate::input::diagnostics::Result;
use crate::input::evaluate;
use crate::input::suggest::did_you_mean;
use crate::input::variables::{valid_name, Variable};
use crate::simulation::Simulation;

/// `group ID STYLE ARGS`.
pub const GROUP: CommandEntry = CommandEntry {
    name: "group",
    usage: "group ID delete|clear|empty|region REGION-ID|type|id LIST|< N|<> N1 N2 ...|variable NAME|union G1 G2 ...|subtract G1 G2 ...|intersect G1 G2 ...",
    summary: "add atoms to a named group, or delete/clear a group",
    run: group,
};

const STYLES: &[&str] = &[
    "delete",
    "clear",
    "empty",
    "region",
    "type",
    "id",
    "union",
    "subtract",
    "intersect",
    "variable",
    "molecule",
    "include",
    "dynamic",
    "static",
];

/// A comparison of the `type`/`id` styles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Condition {
    /// `< N`.
    Lt(i64),
    /// `<= N`.
    Le(i64),
    /// `> N`.
    Gt(i64),
    /// `>= N`.
    Ge(i64),
    /// `== N`.
    Eq(i64),
    /// `!= N`.
    Ne(i64),
    /// `<> N1 N2`: between, both included.
    Between(i64, i64),
    /// `A`, `A:B` or `A:B:C`: from A to B in steps of C.
    Range(i64, i64, i64),
}

impl Condition {
    /// Whether `v` satisfies the condition.
    pub fn matches(&self, v: i64) -> bool {
        match *self {
            Condition::Lt(n) => v < n,
            Condition::Le(n) => v <= n,
            Condition::Gt(n) => v > n,
            Condition::Ge(n) => v >= n,
            Condition::Eq(n) => v == n,
            Condition::Ne(n) => v != n,
            Condition::Between(a, b) => v >= a && v <= b,
            Condition::Range(a, b, c) => v >= a && v <= b && (v - a) % c == 0,
        }
    }
}

/// Parses a list entry `A`, `A:B` or `A:B:C` (LAMMPS group ranges).
pub fn parse_range(text: &str) -> std::result::Result<Condition, String> {
    let parts: Vec<&str> = text.split(':').collect();
    let num = |s: &str| {
        s.parse::<i64>()
            .map_err(|_| format!("'{text}' is not a number or a range such as 1:10 or 1:10:2"))
    };
    match parts.as_slice() {
        [a] => {
            let a = num(a)?;
            Ok(Condition::Range(a, a, 1))
        }
        [a, b] => Ok(Condition::Range(num(a)?, num(b)?, 1)),
        [a, b, c] => {
            let c = num(c)?;
            if c < 1 {
                return Err(format!("the step of range '{text}' must be at least 1"));
            }
            Ok(Condition::Range(num(a)?, num(b)?, c))
        }
        _ => Err(format!(
            "'{text}' is not a number or a range such as 1:10 or 1:10:2"
        )),
    }
}

fn group(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(2, usize::MAX)?;
    require_box(sim, args)?;
    let name = args.str(0, "a group ID")?.to_string();
    let style = STYLES[args.choice(1, "group style", STYLES)?];
    match style {
        "delete" | "clear" => {
            args.count(2, 2)?;
            if name == "all" {
                return Err(args
                    .error_at(0, format!("cannot {style} group all"))
                    .expected("the ID of a group other than all"));
            }
            let Some(index) = sim.system.groups.find(&name) else {
                let mut e = args
                    .error_at(0, format!("group '{name}' does not exist"))
                    .expected("the ID of a defined group");
                if let Some(h) = did_you_mean(&name, sim.system.groups.names()) {
                    e = e.hint(h);
                }
                return Err(e);
            };
            let keep = !(1u32 << index);
            let atoms = &mut sim.system.atoms;
            for m in &mut atoms.mask[..atoms.nlocal] {
                *m &= keep;
            }
            if style == "delete" {
                sim.system.groups.delete(&name);
            }
            return Ok(());
        }
        "molecule" | "include" => {
            return Err(args
                .error_at(
                    1,
                    format!(
                        "group style {style} needs molecule IDs, which talus atoms do not have"
                    ),
                )
                .expected("delete, clear, empty, region, type, id, union, subtract or intersect"))
        }
        "dynamic" | "static" => {
            return Err(args
                .error_at(1, format!("group style {style} is not supported by talus"))
                .hint(
                    "groups are static; redefine them with group ... clear and group ... region",
                ))
        }
        _ => {}
    }
    if !valid_name(&name) {
        return Err(args
            .error_at(0, format!("'{name}' is not a valid group ID"))
            .expected("letters, digits and underscores"));
    }
    // Validate the arguments before the group is created.
    let select = if style == "variable" {
        args.count(3, 3)?;
        let var = args.str(2, "the name of an atom-style variable")?;
        let formula = match sim.vars.get(var) {
            Some(Variable::Atom(f)) => f.clone(),
            other => {
                let what = other.map_or("not defined".to_string(), |v| {
                    format!("{}-style", v.style())
                });
                let mut e = args
                    .error_at(2, format!("variable '{var}' is {what}"))
                    .expected("the name (without v_) of an atom-style variable");
                if other.is_none() {
                    if let Some(h) = did_you_mean(var, sim.vars.names()) {
                        e = e.hint(h);
                    }
                }
                return Err(e);
            }
        };
        let values = evaluate::atom_values(sim, &formula)?;
        values.iter().map(|&v| v != 0.0).collect()
    } else {
        selection(sim, args, style)?
    };
    let Some(index) = sim.system.groups.find_or_create(&name) else {
        return Err(args
            .error_at(0, "too many groups: talus allows 32, all included")
            .hint("delete a group that is no longer needed with group ID delete"));
    };
    let bit = 1u32 << index;
    let atoms = &mut sim.system.atoms;
    for (i, add) in select.into_iter().enumerate() {
        if add {
            atoms.mask[i] |= bit;
        }
    }
    if style == "subtract" {
        // Atoms of the other groups leave the group (LAMMPS clears them
        // whatever the group held before).
        let others = other_bits(sim, args, 3)?;
        let atoms = &mut sim.system.atoms;
        for m in &mut atoms.mask[..atoms.nlocal] {
            if *m & others != 0 {
                *m &= !bit;
            }
        }
    }
    let n = count_local(sim, bit);
    sim.console.line(&format!("{n} atoms in group {name}"));
    Ok(())
}

/// The mask bits of the groups named from argument `from` on.
fn other_bits(sim: &Simulation, args: &Args, from: usize) -> Result<u32> {
    let mut bits = 0;
    for i in from..args.len() {
        bits |= group_bit(sim, args, i)?;
    }
    Ok(bits)
}

/// Which local atoms the style selects (before subtraction).
fn selection(sim: &Simulation, args: &Args, style: &str) -> Result<Vec<bool>> {
    let atoms = &sim.system.atoms;
    let n = atoms.nlocal;
    Ok(match style {
        "empty" => {
            args.count(2, 2)?;
            vec![false; n]
        }
        "region" => {
            args.count(3, 3)?;
            let r = region(sim, args, 2)?;
            atoms.x[..n].iter().map(|x| r.contains(x)).collect()
        }
        "type" | "id" => {
            args.count(3, usize::MAX)?;
            let conditions = conditions(args)?;
            let value = |i: usize| {
                if style == "type" {
                    i64::from(atoms.kind[i])
                } else {
                    atoms.tag[i]
                }
            };
            (0..n)
                .map(|i| conditions.iter().any(|c| c.matches(value(i))))
                .collect()
        }
        "union" => {
            args.count(3, usize::MAX)?;
            let bits = other_bits(sim, args, 2)?;
            atoms.mask[..n].iter().map(|m| m & bits != 0).collect()
        }
        "subtract" => {
            args.count(4, usize::MAX)?;
            let first = group_bit(sim, args, 2)?;
            other_bits(sim, args, 3)?;
            atoms.mask[..n].iter().map(|m| m & first != 0).collect()
        }
        _ => {
            // intersect
            args.count(4, usize::MAX)?;
            let mut need = Vec::new();
            for i in 2..args.len() {
                need.push(group_bit(sim, args, i)?);
            }
            atoms.mask[..n]
                .iter()
                .map(|m| need.iter().all(|b| m & b != 0))
                .collect()
        }
    })
}

/// The conditions of the `type`/`id` styles (arguments from index 2).
fn conditions(args: &Args) -> Result<Vec<Condition>> {
    let ops = ["<", "<=", ">", ">=", "==", "!=", "<>"];
    if let Some(op) = args.text(2).filter(|t| ops.contains(t)) {
        let a = args.int(3, "a value to compare with")?;
        if op == "<>" {
            args.count(5, 5)?;
            let b = args.int(4, "the upper value")?;
            return Ok(vec![Condition::Between(a, b)]);
        }
        args.count(4, 4)?;
        return Ok(vec![match op {
            "<" => Condition::Lt(a),
            "<=" => Condition::Le(a),
            ">" => Condition::Gt(a),
            ">=" => Condition::Ge(a),
            "==" => Condition::Eq(a),
            _ => Condition::Ne(a),
        }]);
    }
    (2..args.len())
        .map(|i| {
            let text = args.str(i, "a value or range")?;
            parse_range(text).map_err(|m| {
                args.error_at(i, m)
                    .expected("values such as 3, ranges such as 1:10 or 1:10:2, or a comparison such as <> 1 10")
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_conditions() {
        assert_eq!(parse_range("5"), Ok(Condition::Range(5, 5, 1)));
        assert_eq!(parse_range("1:10"), Ok(Condition::Range(1, 10, 1)));
        let odd = parse_range("1:9:2").unwrap();
        assert!(odd.matches(1) && odd.matches(9) && !odd.matches(4) && !odd.matches(11));
        assert!(parse_range("1:9:0").is_err());
        assert!(parse_range("a").is_err());
        assert!(parse_range("1:2:3:4").is_err());
        assert!(Condition::Between(2, 4).matches(4) && !Condition::Between(2, 4).matches(5));
        assert!(Condition::Ne(3).matches(2) && !Condition::Ne(3).matches(3));
        assert!(Condition::Lt(3).matches(2) && !Condition::Le(3).matches(4));
    }
}
