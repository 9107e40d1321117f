//! Helpers shared by the commands that set up and change the system
//! (`create_box`, `create_atoms`, `group`, `set`, `velocity`, ...): state
//! checks, look-ups of groups and regions with suggestions, LAMMPS index
//! ranges, lattice scaling, `%g` formatting of numbers in messages, and the
//! rule that atoms stay wrapped in periodic dimensions and inside fixed faces.

use super::args::Args;
use crate::input::diagnostics::{ChainFrame, Diagnostic, Result};
use crate::input::evaluate;
use crate::input::suggest::did_you_mean;
use crate::input::variables::Variable;
use crate::simulation::Simulation;
use crate::system::domain::{Boundary, Domain};
use crate::system::region::Region;
use nalgebra::Vector3;

/// Formats `v` as C's `%.{prec}g` does (LAMMPS prints box bounds and
/// spacings with `{:.8}`, which is `%.8g`).
pub fn fmt_g(v: f64, prec: usize) -> String {
    if !v.is_finite() {
        return if v.is_nan() {
            "nan".into()
        } else if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        };
    }
    if v == 0.0 {
        return if v.is_sign_negative() { "-0" } else { "0" }.into();
    }
    let prec = prec.max(1);
    let sci = format!("{:.*e}", prec - 1, v);
    let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    if exp < -4 || exp >= prec as i32 {
        let m = strip_zeros(mantissa);
        let sign = if exp < 0 { '-' } else { '+' };
        format!("{m}e{sign}{:02}", exp.abs())
    } else {
        let decimals = (prec as i32 - 1 - exp).max(0) as usize;
        strip_zeros(&format!("{v:.decimals$}")).to_string()
    }
}

fn strip_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// The three components of `v`, `%.8g` each, separated by spaces.
pub fn fmt_vec(v: &Vector3<f64>) -> String {
    format!("{} {} {}", fmt_g(v.x, 8), fmt_g(v.y, 8), fmt_g(v.z, 8))
}

/// The box, failing with "`name` command before the simulation box is
/// defined" when there is none yet.
pub fn require_box<'a>(sim: &'a Simulation, args: &Args) -> Result<&'a Domain> {
    sim.system.domain.as_ref().ok_or_else(|| {
        args.error(format!(
            "{} command before the simulation box is defined",
            args.name()
        ))
        .expected("a simulation box")
        .hint(
            "define a region and create the box first: region box block ... then create_box N box",
        )
    })
}

/// Fails when the box exists already (commands that must come before
/// `create_box`).
pub fn require_no_box(sim: &Simulation, args: &Args) -> Result<()> {
    if sim.system.domain.is_some() {
        return Err(args
            .error(format!(
                "{} command after the simulation box is defined",
                args.name()
            ))
            .hint("put it before create_box, or start over with clear"));
    }
    Ok(())
}

/// The error for an unknown style name at argument `i` (`kind`: fix,
/// compute, ...), listing the known ones and the closest.
pub fn unknown_style<'a>(
    args: &Args,
    i: usize,
    kind: &str,
    names: impl Iterator<Item = &'a str>,
) -> Diagnostic {
    let names: Vec<&str> = names.collect();
    let style = args.text(i).unwrap_or("");
    let mut e = args
        .error_at(i, format!("unknown {kind} style '{style}'"))
        .expected(format!("one of {}", names.join(", ")));
    if let Some(h) = did_you_mean(style, names.iter().copied()) {
        e = e.hint(h);
    }
    e
}

/// The mask bit of the group named by argument `i`.
pub fn group_bit(sim: &Simulation, args: &Args, i: usize) -> Result<u32> {
    let name = args.str(i, "a group ID")?;
    sim.system.groups.bit(name).ok_or_else(|| {
        let mut e = args
            .error_at(i, format!("group '{name}' does not exist"))
            .expected("the ID of a group defined with the group command, or all");
        if let Some(h) = did_you_mean(name, sim.system.groups.names()) {
            e = e.hint(h);
        }
        e
    })
}

/// The region named by argument `i`.
pub fn region<'a>(sim: &'a Simulation, args: &Args, i: usize) -> Result<&'a dyn Region> {
    let name = args.str(i, "a region ID")?;
    match sim.system.regions.get(name) {
        Some(r) => Ok(r.as_ref()),
        None => {
            let mut e = args
                .error_at(i, format!("region '{name}' does not exist"))
                .expected("the ID of a region defined with the region command");
            if let Some(h) = did_you_mean(name, sim.system.regions.keys().map(String::as_str)) {
                e = e.hint(h);
            }
            Err(e)
        }
    }
}

/// Argument `i` as `box` or `lattice`; true for `lattice`.
pub fn lattice_units(args: &Args, i: usize) -> Result<bool> {
    Ok(args.choice(i, "units", &["box", "lattice"])? == 1)
}

/// The factors that turn numbers given in `units lattice` into distances
/// (the lattice spacings), or ones for `units box`.
pub fn scale(sim: &Simulation, lattice: bool) -> Vector3<f64> {
    if lattice {
        sim.system.lattice.spacings()
    } else {
        Vector3::repeat(1.0)
    }
}

/// Parses a LAMMPS index range (`utils::bounds`): `N`, `*`, `*N`, `N*` or
/// `M*N`, within `[min, max]`.
pub fn parse_bounds(text: &str, min: i64, max: i64) -> std::result::Result<(i64, i64), String> {
    let num = |s: &str| -> std::result::Result<i64, String> {
        s.parse::<i64>()
            .map_err(|_| format!("'{text}' is not an index or a range such as 2*5"))
    };
    let (lo, hi) = match text.split_once('*') {
        None => {
            let n = num(text)?;
            (n, n)
        }
        Some((a, b)) => (
            if a.is_empty() { min } else { num(a)? },
            if b.is_empty() { max } else { num(b)? },
        ),
    };
    if lo < min || hi > max || lo > hi {
        let allowed = if max == i64::MAX {
            format!("{min} or more")
        } else {
            format!("{min}..{max}")
        };
        return Err(format!("range '{text}' is empty or outside {allowed}"));
    }
    Ok((lo, hi))
}

/// Argument `i` as a range of atom types `1..=ntypes`.
pub fn type_range(sim: &Simulation, args: &Args, i: usize) -> Result<(u32, u32)> {
    let text = args.str(i, "an atom type or a range of types")?;
    let n = sim.system.ntypes as i64;
    let (lo, hi) = parse_bounds(text, 1, n).map_err(|m| {
        args.error_at(i, m)
            .expected(format!(
                "an atom type between 1 and {n}, or a range such as 1*{n} or *"
            ))
            .hint("the number of atom types is set by create_box")
    })?;
    Ok((lo as u32, hi as u32))
}

/// Argument `i` as an atom type in `1..=ntypes`.
pub fn atom_type(sim: &Simulation, args: &Args, i: usize) -> Result<u32> {
    let t = args.int(i, "an atom type")?;
    let n = sim.system.ntypes as i64;
    if t < 1 || t > n {
        return Err(args
            .error_at(i, format!("atom type {t} is out of range"))
            .expected(format!("an atom type between 1 and {n}"))
            .hint("the number of atom types is set by create_box"));
    }
    Ok(t as u32)
}

/// A numeric argument that may name a variable.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number written in the script (lattice scaling applies to it).
    Number(f64),
    /// The current value of an equal-style (or other one-number) variable.
    Equal(f64),
    /// An atom-style variable: one value per local atom.
    PerAtom(Vec<f64>),
}

impl Value {
    /// The value for local atom `i`, with `scale` applied to a literal number.
    pub fn at(&self, i: usize, scale: f64) -> f64 {
        match self {
            Value::Number(v) => v * scale,
            Value::Equal(v) => *v,
            Value::PerAtom(v) => v.get(i).copied().unwrap_or(0.0),
        }
    }
}

/// Argument `i` as a number, or `v_name` of a variable: one-number styles
/// (equal, internal, ...) when `equal` is allowed, atom-style when `atom`
/// is; evaluated now.
pub fn value_arg(
    sim: &mut Simulation,
    args: &Args,
    i: usize,
    what: &str,
    equal: bool,
    atom: bool,
) -> Result<Value> {
    let text = args.str(i, what)?;
    let Some(name) = text.strip_prefix("v_") else {
        return Ok(Value::Number(args.f64(i, what)?));
    };
    let name = name.to_string();
    let styles = match (equal, atom) {
        (true, true) => "an equal- or atom-style variable",
        (true, false) => "an equal-style variable",
        _ => "an atom-style variable",
    };
    match sim.vars.get(&name).cloned() {
        None => {
            let mut e = args
                .error_at(i, format!("variable '{name}' is not defined"))
                .expected(format!("{what}, or v_NAME of {styles}"));
            if let Some(h) = did_you_mean(&name, sim.vars.names()) {
                e = e.hint(h);
            }
            Err(e)
        }
        Some(Variable::Atom(formula)) if atom => evaluate::atom_values(sim, &formula)
            .map(Value::PerAtom)
            .map_err(|e| used_at(e, args, i)),
        Some(Variable::Atom(_)) => Err(args
            .error_at(i, format!("variable '{name}' is atom-style"))
            .expected(format!("{what}, or v_NAME of {styles}"))),
        Some(v) if !equal => Err(args
            .error_at(i, format!("variable '{name}' is {}-style", v.style()))
            .expected(format!("{what}, or v_NAME of {styles}"))
            .hint(format!("use ${{{name}}} to substitute its current value"))),
        Some(_) => evaluate::variable_number(sim, &name, args.location(i)).map(Value::Equal),
    }
}

/// Argument `i` as a number, or `v_name` of a one-number variable.
pub fn number_or_variable(sim: &mut Simulation, args: &Args, i: usize, what: &str) -> Result<f64> {
    Ok(value_arg(sim, args, i, what, true, false)?.at(0, 1.0))
}

/// Marks an error raised inside a variable's formula with the argument
/// that used the variable.
fn used_at(mut e: Diagnostic, args: &Args, i: usize) -> Diagnostic {
    e.chain.push(ChainFrame {
        how: "while evaluating the variable used at".into(),
        at: args.location(i),
    });
    e
}

/// Which fixed face, if any, `x` is outside of: `(dimension, upper)`.
pub fn outside_fixed_face(domain: &Domain, x: &Vector3<f64>) -> Option<(usize, bool)> {
    let (lo, hi) = (domain.lo(), domain.hi());
    (0..3).find_map(|d| {
        let [b_lo, b_hi] = domain.boundary(d);
        if b_lo == Boundary::Fixed && (x[d] < lo[d] || x[d].is_nan()) {
            Some((d, false))
        } else if b_hi == Boundary::Fixed && (x[d] >= hi[d] || x[d].is_nan()) {
            Some((d, true))
        } else {
            None
        }
    })
}

/// Wraps the local atoms `from..nlocal` into the periodic dimensions of the
/// box (updating image flags), then fails at argument `at` (the command
/// name when `None`) naming the first atom outside a fixed face.
pub fn wrap_and_check(
    sim: &mut Simulation,
    args: &Args,
    from: usize,
    at: Option<usize>,
) -> Result<()> {
    let Some(domain) = sim.system.domain.as_ref() else {
        return Ok(());
    };
    let atoms = &mut sim.system.atoms;
    for i in from..atoms.nlocal {
        domain.wrap(&mut atoms.x[i], &mut atoms.image[i]);
    }
    for i in from..atoms.nlocal {
        if let Some((d, upper)) = outside_fixed_face(domain, &atoms.x[i]) {
            let axis = ["x", "y", "z"][d];
            let (face, bound) = if upper {
                (format!("{axis}hi"), domain.hi()[d])
            } else {
                (format!("{axis}lo"), domain.lo()[d])
            };
            let msg = format!(
                "atom {} at ({}) is outside the fixed box face {face} = {}",
                atoms.tag[i],
                fmt_vec(&atoms.x[i]),
                fmt_g(bound, 8)
            );
            let e = match at {
                Some(k) => args.error_at(k, msg),
                None => args.error(msg),
            };
            return Err(e
                .expected(format!(
                    "positions with {axis}lo <= {axis} < {axis}hi along a fixed (f) boundary"
                ))
                .hint("keep atoms inside the box, or make that face shrink-wrapped (s or m) with the boundary command"));
        }
    }
    Ok(())
}

/// Error for a keyword that is not one of `keywords`.
pub fn unknown_keyword(args: &Args, i: usize, keywords: &[&str]) -> Diagnostic {
    let text = args.text(i).unwrap_or("");
    let mut e = args
        .error_at(i, format!("unknown {} keyword '{text}'", args.name()))
        .expected(format!("one of {}", keywords.join(", ")));
    if let Some(h) = did_you_mean(text, keywords.iter().copied()) {
        e = e.hint(h);
    } else {
        e = e.hint(format!("usage: {}", args.usage));
    }
    e
}

/// Number of atoms in `mask`, over all ranks.
pub fn count_local(sim: &Simulation, bit: u32) -> usize {
    let atoms = &sim.system.atoms;
    let local = atoms.mask[..atoms.nlocal]
        .iter()
        .filter(|&&m| m & bit != 0)
        .count();
    sim.engine.comm.allreduce_sum(local as f64) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn g_format_matches_c() {
        assert_eq!(fmt_g(0.0, 8), "0");
        assert_eq!(fmt_g(1.0, 8), "1");
        assert_eq!(fmt_g(0.1, 8), "0.1");
        assert_eq!(fmt_g(3.52, 8), "3.52");
        assert_eq!(fmt_g(-2.5, 8), "-2.5");
        assert_eq!(fmt_g(1.6795962, 8), "1.6795962");
        assert_eq!(fmt_g((4.0f64 / 0.8442).cbrt(), 8), "1.6795962");
        assert_eq!(fmt_g(16.795962, 8), "16.795962");
        assert_eq!(fmt_g(100000000.0, 8), "1e+08");
        assert_eq!(fmt_g(12345678.0, 8), "12345678");
        assert_eq!(fmt_g(0.0001, 8), "0.0001");
        assert_eq!(fmt_g(0.00001, 8), "1e-05");
        assert_eq!(fmt_g(1.5e-23, 8), "1.5e-23");
        assert_eq!(fmt_g(0.15000000000000002, 8), "0.15");
        assert_eq!(fmt_g(99999999.5, 8), "1e+08");
        assert_eq!(fmt_g(2.0 / 3.0, 6), "0.666667");
    }

    #[test]
    fn lammps_bounds() {
        assert_eq!(parse_bounds("3", 1, 5), Ok((3, 3)));
        assert_eq!(parse_bounds("*", 1, 5), Ok((1, 5)));
        assert_eq!(parse_bounds("*2", 1, 5), Ok((1, 2)));
        assert_eq!(parse_bounds("2*", 1, 5), Ok((2, 5)));
        assert_eq!(parse_bounds("2*4", 1, 5), Ok((2, 4)));
        assert!(parse_bounds("0", 1, 5).is_err());
        assert!(parse_bounds("6", 1, 5).is_err());
        assert!(parse_bounds("4*2", 1, 5).is_err());
        assert!(parse_bounds("a", 1, 5).is_err());
        assert!(parse_bounds("1*x", 1, 5).is_err());
    }
}
