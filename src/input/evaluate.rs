//! Numbers from variables: the bridge between the expression language
//! (`crate::input::expr`) and the simulation's state. Equal-style values
//! substitute as "%.15g", immediate `$()` values as "%.20g" (LAMMPS).

use super::diagnostics::{ChainFrame, Diagnostic, Result};
use super::expr::{self, ExprError, Mode, Value};
use super::format;
use super::source::{Location, SrcText};
use super::suggest::did_you_mean;
use super::variables::Variable;
use crate::simulation::Simulation;

/// Deepest nesting of variables referring to variables (each level may
/// itself be a deep formula, so this stays well inside the stack).
const MAX_DEPTH: usize = 24;

fn expr_diagnostic(src: &SrcText, e: ExprError) -> Diagnostic {
    let end = (e.offset + e.len.max(1)).min(src.text.len().max(e.offset + 1));
    let mut d = Diagnostic::at(src.location(e.offset..end), e.message);
    d.expected = e.expected;
    d.hint = e.hint;
    d
}

/// Fails with a located diagnostic if `formula` does not parse.
pub fn check_formula(formula: &SrcText) -> Result<()> {
    expr::parse(&formula.text)
        .map(|_| ())
        .map_err(|e| expr_diagnostic(formula, e))
}

/// Evaluates `formula` to a value (scalar or per-atom).
pub fn value(sim: &mut Simulation, formula: &SrcText) -> Result<Value> {
    evaluate_in(sim, formula, Mode::Equal)
}

/// Evaluates an atom-style `formula`: one value per local atom.
pub fn atom_values(sim: &mut Simulation, formula: &SrcText) -> Result<Vec<f64>> {
    let n = sim.system.atoms.nlocal;
    Ok(evaluate_in(sim, formula, Mode::Atom)?.into_per_atom(n))
}

fn evaluate_in(sim: &mut Simulation, formula: &SrcText, mode: Mode) -> Result<Value> {
    let parsed = expr::parse(&formula.text).map_err(|e| expr_diagnostic(formula, e))?;
    if sim.eval_depth >= MAX_DEPTH {
        return Err(Diagnostic::at(
            formula.whole_location(),
            "variables refer to each other in a circle (or nest more than 24 deep)",
        )
        .hint("an equal-style variable must not use itself through v_ references"));
    }
    sim.eval_depth += 1;
    let (result, nested) = {
        let nlocal = sim.system.atoms.nlocal;
        let mut ctx = crate::input::context::SimContext::new(sim);
        let result = expr::evaluate(&parsed, &mut ctx, mode, nlocal);
        (result, ctx.nested_error.take())
    };
    sim.eval_depth -= 1;
    result.map_err(|e| {
        // An error inside a variable this formula uses is reported where it
        // happened, with the use in this formula as part of the chain.
        let here = expr_diagnostic(formula, e.clone());
        match nested {
            Some(inner) => used_at(
                inner,
                &here.location.unwrap_or_else(|| formula.whole_location()),
            ),
            None => here,
        }
    })
}

/// Evaluates `formula`, which must give one number.
pub fn scalar(sim: &mut Simulation, formula: &SrcText) -> Result<f64> {
    match value(sim, formula)? {
        Value::Scalar(v) => Ok(v),
        Value::PerAtom(_) => Err(Diagnostic::at(
            formula.whole_location(),
            "this formula gives one value per atom where one number is needed",
        )
        .hint("reduce it first, e.g. with compute reduce, or use an equal-style variable")),
    }
}

fn undefined(sim: &Simulation, name: &str, at: Location) -> Diagnostic {
    let mut e = Diagnostic::at(at, format!("variable '{name}' is not defined"))
        .expected("a variable defined earlier with the variable command (or -var)");
    if let Some(h) = did_you_mean(name, sim.vars.names()) {
        e = e.hint(h);
    }
    e
}

/// Marks an error raised while evaluating a variable defined elsewhere with
/// the place where it was used.
fn used_at(mut e: Diagnostic, at: &Location) -> Diagnostic {
    e.chain.push(ChainFrame {
        how: "while evaluating the variable used at".into(),
        at: at.clone(),
    });
    e
}

/// The numeric value of variable `name` (for `v_name` and `format`).
pub fn variable_number(sim: &mut Simulation, name: &str, at: Location) -> Result<f64> {
    match sim.vars.get(name).cloned() {
        None => Err(undefined(sim, name, at)),
        Some(Variable::Equal(f)) => scalar(sim, &f).map_err(|e| used_at(e, &at)),
        Some(Variable::Internal(v)) => Ok(v),
        Some(Variable::Format { source, .. }) => match sim.vars.get(&source) {
            Some(Variable::Equal(_) | Variable::Internal(_)) => variable_number(sim, &source, at),
            Some(other) => Err(Diagnostic::at(
                at,
                format!(
                    "format variable '{name}' formats '{source}', which is {}-style",
                    other.style()
                ),
            )
            .expected("an equal-style or internal-style variable")),
            None => Err(undefined(sim, &source, at)),
        },
        Some(Variable::Atom(_)) => Err(Diagnostic::at(
            at,
            format!("variable '{name}' is atom-style: it has one value per atom, not one number"),
        )),
        Some(_) => {
            // String-like variables are evaluated as formulas, as in LAMMPS.
            let text = sim.vars.plain_text(name).unwrap_or_default();
            let mut src = SrcText::empty(at.file.clone());
            src.push_str_at(&text, at.pos);
            scalar(sim, &src).map_err(|e| {
                e.hint(format!(
                    "variable '{name}' holds '{text}', which is not a number"
                ))
            })
        }
    }
}

/// The text that `$name` / `${name}` substitutes.
pub fn variable_text(sim: &mut Simulation, name: &str, at: Location) -> Result<String> {
    if let Some(text) = sim.vars.plain_text(name) {
        return Ok(text);
    }
    match sim.vars.get(name).cloned() {
        None => Err(undefined(sim, name, at)),
        Some(Variable::Format {
            source,
            format: fmt,
        }) => {
            let v = variable_number(sim, &source, at.clone())?;
            format::format_number(&fmt, v)
                .map_err(|e| Diagnostic::at(at, format!("format variable '{name}': {e}")))
        }
        Some(Variable::Atom(_)) => Err(Diagnostic::at(
            at,
            format!("atom-style variable '{name}' cannot be substituted as text"),
        )
        .hint("use it in a compute, fix or dump as v_name, or reduce it to one number")),
        Some(_) => Ok(format::format_g15(variable_number(sim, name, at)?)),
    }
}

/// The text of an immediate `$(expression[:format])`.
pub fn immediate_text(
    sim: &mut Simulation,
    expr_text: &SrcText,
    fmt: Option<&str>,
) -> Result<String> {
    let v = scalar(sim, expr_text)?;
    match fmt {
        None => Ok(format::format_g20(v)),
        Some(f) => format::format_number(f, v).map_err(|e| {
            Diagnostic::at(expr_text.whole_location(), format!("bad format '{f}': {e}"))
                .expected("one numeric conversion such as %g, %.10f, %12.4e")
        }),
    }
}
