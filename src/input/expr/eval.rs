//! Evaluation of a parsed formula, in f64 like LAMMPS, through a context the
//! caller implements. Equal-style formulas give one number; atom-style ones
//! give one number per local atom, element by element, with scalars
//! broadcast.

use super::ast::{
    suggestion, DataRef, DataSource, Expr, ExprError, ExprKind, GroupCall, Index, IndexRef, Span,
    UnaryOp, VectorSource,
};
use super::functions::{self, binary, truth, MathFn};
use super::random::{FormulaRngs, Rng};

/// The value of a formula or of one of its parts.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// One number.
    Scalar(f64),
    /// One number per local atom.
    PerAtom(Vec<f64>),
}

impl Value {
    /// One number per atom: a scalar repeated `n` times, a vector as is.
    pub fn into_per_atom(self, n: usize) -> Vec<f64> {
        match self {
            Value::Scalar(x) => vec![x; n],
            Value::PerAtom(v) => v,
        }
    }
}

/// Which kind of formula is being evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Equal-style (and `$(...)`): every part must be a scalar.
    Equal,
    /// Atom-style: parts may be per-atom vectors.
    Atom,
}

/// Where the run stands, for `ramp`, `stagger`, `vdisplace`, `swiggle` ...
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TimeInfo {
    /// Current step.
    pub step: i64,
    /// First step of the current (or last) run, its `start` keyword if given.
    pub run_start: i64,
    /// Last step of the current (or last) run, its `stop` keyword if given.
    pub run_stop: i64,
    /// Current timestep size.
    pub dt: f64,
    /// Simulated time since `run_start` (0 before any run). With a constant
    /// dt this is LAMMPS's `(step - startstep) * dt`; with talus's adaptive
    /// dt it is the accumulated time, which is what `vdisplace`, `swiggle`
    /// and `cwiggle` mean.
    pub run_time: f64,
    /// Whether a run is in progress (`ramp` returns x otherwise).
    pub in_run: bool,
}

/// What a formula asks of a compute or fix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DataQuery<'a> {
    /// Its ID.
    pub id: &'a str,
    /// `C_`/`F_` form: `i` is an atom ID into per-atom data.
    pub per_atom: bool,
    /// First index (from 1), if any.
    pub i: Option<usize>,
    /// Second index (from 1), if any.
    pub j: Option<usize>,
    /// The kind of formula: a bare `c_ID` is a global scalar in an
    /// equal-style formula and a per-atom vector in an atom-style one.
    pub mode: Mode,
}

/// What evaluation needs from the simulation. Errors are plain messages;
/// the evaluator attaches them to the offending part of the formula. Every
/// method has a default that refuses (through [`EvalContext::unavailable`]),
/// so a context implements only what it can answer.
pub trait EvalContext {
    /// The message for something this context cannot provide.
    fn unavailable(&self, what: &str) -> String {
        format!("{what} cannot be used in this formula")
    }
    /// `v_name` (`index` None) or `v_name[i]`. In [`Mode::Equal`] the answer
    /// must be a scalar. The context converts string-valued variables to
    /// numbers and detects circular references.
    fn variable(&mut self, name: &str, index: Option<usize>, mode: Mode) -> Result<Value, String> {
        let _ = (index, mode);
        Err(self.unavailable(&format!("variable v_{name}")))
    }
    /// A thermo keyword's value; `None` if `name` is not a thermo keyword.
    fn thermo_keyword(&mut self, name: &str) -> Option<Result<f64, String>> {
        let _ = name;
        None
    }
    /// Whether `name` is a per-atom vector (`x`, `vx`, `mass`, `rho` ...);
    /// such names are looked up before thermo keywords.
    fn is_atom_vector(&self, name: &str) -> bool {
        let _ = name;
        false
    }
    /// The values of atom vector `name` for the local atoms.
    fn atom_vector(&mut self, name: &str) -> Result<Vec<f64>, String> {
        Err(self.unavailable(&format!("atom vector '{name}'")))
    }
    /// `name[tag]`: one atom's value (LAMMPS gives 0 for an absent ID).
    fn atom_value(&mut self, name: &str, tag: i64) -> Result<f64, String> {
        Err(self.unavailable(&format!("atom value {name}[{tag}]")))
    }
    /// A compute reference.
    fn compute(&mut self, query: &DataQuery<'_>) -> Result<Value, String> {
        Err(self.unavailable(&format!("compute c_{}", query.id)))
    }
    /// A fix reference.
    fn fix(&mut self, query: &DataQuery<'_>) -> Result<Value, String> {
        Err(self.unavailable(&format!("fix f_{}", query.id)))
    }
    /// The global vector (or array column) a reduction reads.
    fn global_vector(&mut self, source: &VectorSource) -> Result<Vec<f64>, String> {
        Err(self.unavailable(&format!("vector '{}'", source.id)))
    }
    /// A group function's value.
    fn group_function(&mut self, call: &GroupCall) -> Result<f64, String> {
        Err(self.unavailable(&format!("group function {}()", call.func.name())))
    }
    /// 1 for local atoms in the group (all if `None`) and region (anywhere
    /// if `None`), else 0.
    fn mask(&mut self, group: Option<&str>, region: Option<&str>) -> Result<Vec<f64>, String> {
        let _ = (group, region);
        Err(self.unavailable("a group or region mask"))
    }
    /// Other special functions (`next`, `is_file`, `is_os`, `is_defined`,
    /// `is_available`, `is_active`, `is_timeout`, `extract_setting`).
    fn special_function(
        &mut self,
        name: &str,
        args: &[String],
        mode: Mode,
    ) -> Result<Value, String> {
        let _ = (args, mode);
        Err(self.unavailable(&format!("{name}()")))
    }
    /// Where the run stands (default: step 0, no run yet).
    fn time_info(&self) -> TimeInfo {
        TimeInfo::default()
    }
    /// The generator for `mode` (see [`FormulaRngs::get`]).
    fn rng(&mut self, mode: Mode, seed: i64) -> Result<&mut Rng, String> {
        let _ = (mode, seed);
        Err(self.unavailable("random()/normal()"))
    }
    /// Known thermo keywords and atom vectors, for "did you mean" hints.
    fn known_names(&self) -> Vec<String> {
        Vec::new()
    }
}

/// Evaluates `expr` as a `mode` formula (`nlocal` local atoms for
/// [`Mode::Atom`], ignored for [`Mode::Equal`]): a scalar for equal-style,
/// a scalar (to broadcast) or `nlocal` values for atom-style.
pub fn evaluate(
    expr: &Expr,
    ctx: &mut dyn EvalContext,
    mode: Mode,
    nlocal: usize,
) -> Result<Value, ExprError> {
    let n = if mode == Mode::Atom { nlocal } else { 0 };
    let v = Evaluator::new(ctx, mode, n).eval(expr).map_err(|b| *b)?;
    match (mode, v) {
        (Mode::Equal, Value::PerAtom(_)) => Err(per_atom_in_equal(expr.span, "the formula")),
        (_, v) => Ok(v),
    }
}

/// Evaluates an equal-style formula (the result is a [`Value::Scalar`]).
pub fn eval(expr: &Expr, ctx: &mut dyn EvalContext) -> Result<Value, ExprError> {
    evaluate(expr, ctx, Mode::Equal, 0)
}

/// Evaluates an equal-style formula to its number.
pub fn eval_equal(expr: &Expr, ctx: &mut dyn EvalContext) -> Result<f64, ExprError> {
    match eval(expr, ctx)? {
        Value::Scalar(x) => Ok(x),
        Value::PerAtom(_) => Err(per_atom_in_equal(expr.span, "the formula")),
    }
}

/// Evaluates an atom-style formula for `nlocal` atoms.
pub fn eval_atom(
    expr: &Expr,
    ctx: &mut dyn EvalContext,
    nlocal: usize,
) -> Result<Vec<f64>, ExprError> {
    Ok(evaluate(expr, ctx, Mode::Atom, nlocal)?.into_per_atom(nlocal))
}

/// Parses and evaluates an equal-style formula (for `$(...)` and `if`).
pub fn eval_equal_str(text: &str, ctx: &mut dyn EvalContext) -> Result<f64, ExprError> {
    eval_equal(&super::parse::parse(text)?, ctx)
}

/// A context with nothing in it, for formulas evaluated before the
/// simulation box exists: numbers, constants and math functions work
/// (including `random`), every reference is an error.
#[derive(Clone, Debug, Default)]
pub struct NullContext {
    /// The formula generators.
    pub rngs: FormulaRngs,
}

impl EvalContext for NullContext {
    fn unavailable(&self, what: &str) -> String {
        format!("Variable evaluation before simulation box is defined: {what} needs create_box or read_restart first")
    }
    fn thermo_keyword(&mut self, name: &str) -> Option<Result<f64, String>> {
        Some(Err(self.unavailable(&format!("thermo keyword '{name}'"))))
    }
    fn rng(&mut self, mode: Mode, seed: i64) -> Result<&mut Rng, String> {
        self.rngs.get(mode, seed)
    }
}

fn per_atom_in_equal(span: Span, what: &str) -> ExprError {
    ExprError::new(
        span,
        format!("per-atom value in an equal-style formula: {what}"),
    )
    .hint("index it by atom ID, e.g. x[1] or C_ID[1], or reduce it with a compute".to_string())
}

struct Evaluator<'c> {
    ctx: &'c mut dyn EvalContext,
    mode: Mode,
    n: usize,
    time: Option<TimeInfo>,
}

type R = Result<Value, ExprError>;

impl<'c> Evaluator<'c> {
    fn new(ctx: &'c mut dyn EvalContext, mode: Mode, n: usize) -> Self {
        Self {
            ctx,
            mode,
            n,
            time: None,
        }
    }

    /// Checks a value the context gave for the node at `span`.
    fn checked(&self, v: Value, span: Span, what: &str) -> R {
        match (&v, self.mode) {
            (Value::PerAtom(_), Mode::Equal) => Err(per_atom_in_equal(span, what)),
            (Value::PerAtom(x), Mode::Atom) if x.len() != self.n => Err(ExprError::new(
                span,
                format!(
                    "{what} has {} values but there are {} local atoms",
                    x.len(),
                    self.n
                ),
            )),
            _ => Ok(v),
        }
    }

    fn index(&mut self, i: &IndexRef) -> Result<usize, ExprError> {
        match &i.index {
            Index::Literal(n) => Ok(*n),
            Index::Variable(name) => {
                let v = self
                    .ctx
                    .variable(name, None, Mode::Equal)
                    .map_err(|m| ExprError::new(i.span, m))?;
                let Value::Scalar(x) = v else {
                    return Err(ExprError::new(
                        i.span,
                        format!("index v_{name} is not a scalar"),
                    ));
                };
                let k = x.trunc();
                if k >= 1.0 && k <= usize::MAX as f64 {
                    Ok(k as usize)
                } else {
                    Err(ExprError::new(
                        i.span,
                        format!("Index between variable brackets must be positive: v_{name} = {x}"),
                    ))
                }
            }
        }
    }

    /// Evaluates `e`. Only operators and math functions recurse; this frame
    /// is kept small (a boxed error) so that the deepest trees fit on a
    /// thread's stack.
    fn eval(&mut self, e: &Expr) -> Result<Value, Box<ExprError>> {
        match &e.kind {
            ExprKind::Number(v) => Ok(Value::Scalar(*v)),
            ExprKind::Unary(op, a) => {
                let a = self.eval(a)?;
                Ok(map1(a, |x| match op {
                    UnaryOp::Neg => -x,
                    UnaryOp::Not => truth(x == 0.0),
                }))
            }
            ExprKind::Binary(op, a, b) => {
                let a = self.eval(a)?;
                let b = self.eval(b)?;
                map2(a, b, |x, y| binary(*op, x, y))
                    .map_err(|m| Box::new(ExprError::new(e.span, m)))
            }
            ExprKind::Math { func, args } => self.math(*func, args, e.span).map_err(Box::new),
            _ => self.leaf(e).map_err(Box::new),
        }
    }

    /// Evaluates a node without sub-formulas.
    #[inline(never)]
    fn leaf(&mut self, e: &Expr) -> R {
        let span = e.span;
        let fail = |m: String| ExprError::new(span, m);
        match &e.kind {
            ExprKind::Name(name) => self.name(name, span),
            ExprKind::AtomValue { name, index } => {
                if !self.ctx.is_atom_vector(name) {
                    return Err(fail(format!(
                        "'{name}' is not an atom vector, so '{name}[ID]' is invalid"
                    ))
                    .hint(self.suggest(name)));
                }
                let tag = self.index(index)?;
                let tag = i64::try_from(tag)
                    .map_err(|_| ExprError::new(index.span, "atom ID too large"))?;
                let v = self.ctx.atom_value(name, tag).map_err(fail)?;
                Ok(Value::Scalar(v))
            }
            ExprKind::Variable { name, index } => {
                let i = index.as_ref().map(|i| self.index(i)).transpose()?;
                let v = self.ctx.variable(name, i, self.mode).map_err(fail)?;
                self.checked(v, span, &format!("v_{name}"))
            }
            ExprKind::Data(d) => self.data(d, span),
            ExprKind::Group(call) => {
                Ok(Value::Scalar(self.ctx.group_function(call).map_err(fail)?))
            }
            ExprKind::Reduce { func, source } => {
                let v = self.ctx.global_vector(source).map_err(fail)?;
                Ok(Value::Scalar(func.apply(&v).map_err(fail)?))
            }
            ExprKind::Mask {
                func,
                group,
                region,
            } => {
                let name = functions::name_of(functions::FunctionKind::Mask(*func));
                if self.mode == Mode::Equal {
                    return Err(fail(format!(
                        "{name}() can only be used in atom-style variables"
                    )));
                }
                let v = self
                    .ctx
                    .mask(group.as_deref(), region.as_deref())
                    .map_err(fail)?;
                self.checked(Value::PerAtom(v), span, &format!("{name}()"))
            }
            ExprKind::Special { name, args } => {
                let v = self
                    .ctx
                    .special_function(name, args, self.mode)
                    .map_err(fail)?;
                self.checked(v, span, &format!("{name}()"))
            }
            ExprKind::Number(_)
            | ExprKind::Unary(..)
            | ExprKind::Binary(..)
            | ExprKind::Math { .. } => self.eval(e).map_err(|b| *b),
        }
    }

    fn name(&mut self, name: &str, span: Span) -> R {
        if self.ctx.is_atom_vector(name) {
            if self.mode == Mode::Equal {
                return Err(per_atom_in_equal(span, &format!("atom vector '{name}'")));
            }
            let v = self
                .ctx
                .atom_vector(name)
                .map_err(|m| ExprError::new(span, m))?;
            return self.checked(Value::PerAtom(v), span, &format!("atom vector '{name}'"));
        }
        match self.ctx.thermo_keyword(name) {
            Some(Ok(v)) => Ok(Value::Scalar(v)),
            Some(Err(m)) => Err(ExprError::new(span, m)),
            None => {
                let hint = if functions::lookup(name).is_some() {
                    Some(format!("{name} is a function: write {name}(...)"))
                } else {
                    self.suggest(name)
                };
                Err(ExprError::new(
                    span,
                    format!("Invalid thermo keyword '{name}' in variable formula"),
                )
                .hint(hint))
            }
        }
    }

    fn suggest(&self, name: &str) -> Option<String> {
        let known = self.ctx.known_names();
        let constants = functions::CONSTANTS.iter().map(|&(n, _)| n);
        suggestion(name, known.iter().map(String::as_str).chain(constants))
    }

    fn data(&mut self, d: &DataRef, span: Span) -> R {
        let i = d.indices.first().map(|x| self.index(x)).transpose()?;
        let j = d.indices.get(1).map(|x| self.index(x)).transpose()?;
        let q = DataQuery {
            id: &d.id,
            per_atom: d.per_atom,
            i,
            j,
            mode: self.mode,
        };
        let (v, prefix) = match d.source {
            DataSource::Compute => (self.ctx.compute(&q), "c_"),
            DataSource::Fix => (self.ctx.fix(&q), "f_"),
        };
        let v = v.map_err(|m| ExprError::new(span, m))?;
        self.checked(v, span, &format!("{prefix}{}", d.id))
    }

    #[inline(never)]
    fn math(&mut self, f: MathFn, args: &[Expr], span: Span) -> R {
        if f == MathFn::Ternary {
            if let [c, a, b] = args {
                let cond = self.eval(c).map_err(|b| *b)?;
                if let Value::Scalar(x) = cond {
                    // only the chosen branch is evaluated
                    return self.eval(if x != 0.0 { a } else { b }).map_err(|b| *b);
                }
                let a = self.eval(a).map_err(|b| *b)?;
                let b = self.eval(b).map_err(|b| *b)?;
                return map_n(&[cond, a, b], self.n, |v| {
                    Ok(if v[0] != 0.0 { v[1] } else { v[2] })
                })
                .map_err(|m| ExprError::new(span, m));
            }
        }
        let mut values = Vec::with_capacity(args.len());
        for a in args {
            values.push(self.eval(a).map_err(|b| *b)?);
        }
        if matches!(f, MathFn::Random | MathFn::Normal) {
            return self.random(f, &values, args, span);
        }
        let t = *self.time.get_or_insert_with(|| self.ctx.time_info());
        map_n(&values, self.n, |v| functions::apply_math(f, v, &t))
            .map_err(|m| ExprError::new(span, m))
    }

    /// `random(lo,hi,seed)` and `normal(mu,sigma,seed)`: one draw, or one
    /// per atom in atom-style formulas.
    fn random(&mut self, f: MathFn, values: &[Value], args: &[Expr], span: Span) -> R {
        let seed = match values.get(2) {
            Some(Value::Scalar(s)) => *s as i64,
            _ => {
                let at = args.get(2).map_or(span, |a| a.span);
                return Err(ExprError::new(
                    at,
                    format!("{}() needs a scalar seed", f.name()),
                ));
            }
        };
        if seed <= 0 {
            return Err(ExprError::new(
                span,
                format!(
                    "Invalid math function in variable formula: {}() needs a seed > 0",
                    f.name()
                ),
            ));
        }
        let count = match self.mode {
            Mode::Equal => 1,
            Mode::Atom => self.n,
        };
        let rng = self
            .ctx
            .rng(self.mode, seed)
            .map_err(|m| ExprError::new(span, m))?;
        let mut draws = Vec::with_capacity(count);
        for i in 0..count {
            let arg = |k: usize| match &values[k] {
                Value::Scalar(x) => *x,
                Value::PerAtom(v) => v.get(i).copied().unwrap_or(0.0),
            };
            let (a, b) = (arg(0), arg(1));
            draws.push(if f == MathFn::Random {
                rng.uniform() * (b - a) + a
            } else {
                if b < 0.0 {
                    return Err(ExprError::new(
                        span,
                        format!("Invalid math function in variable formula: normal() needs sigma >= 0, not {b}"),
                    ));
                }
                a + b * rng.gaussian()
            });
        }
        Ok(match self.mode {
            Mode::Equal => Value::Scalar(draws.first().copied().unwrap_or(0.0)),
            Mode::Atom => Value::PerAtom(draws),
        })
    }
}

fn map1(a: Value, f: impl Fn(f64) -> f64) -> Value {
    match a {
        Value::Scalar(x) => Value::Scalar(f(x)),
        Value::PerAtom(v) => Value::PerAtom(v.into_iter().map(f).collect()),
    }
}

fn map2(a: Value, b: Value, f: impl Fn(f64, f64) -> Result<f64, String>) -> Result<Value, String> {
    Ok(match (a, b) {
        (Value::Scalar(x), Value::Scalar(y)) => Value::Scalar(f(x, y)?),
        (Value::PerAtom(v), Value::Scalar(y)) => {
            Value::PerAtom(v.into_iter().map(|x| f(x, y)).collect::<Result<_, _>>()?)
        }
        (Value::Scalar(x), Value::PerAtom(w)) => {
            Value::PerAtom(w.into_iter().map(|y| f(x, y)).collect::<Result<_, _>>()?)
        }
        (Value::PerAtom(v), Value::PerAtom(w)) => {
            if v.len() != w.len() {
                return Err(format!(
                    "per-atom vectors of lengths {} and {}",
                    v.len(),
                    w.len()
                ));
            }
            Value::PerAtom(
                v.into_iter()
                    .zip(w)
                    .map(|(x, y)| f(x, y))
                    .collect::<Result<_, _>>()?,
            )
        }
    })
}

/// Applies `f` element-wise to up to six arguments; scalar if all are.
fn map_n(
    args: &[Value],
    n: usize,
    f: impl Fn(&[f64]) -> Result<f64, String>,
) -> Result<Value, String> {
    let mut buf = [0.0; 6];
    let k = args.len().min(buf.len());
    let scalar = |i: usize, buf: &mut [f64; 6]| {
        for (slot, a) in buf.iter_mut().zip(&args[..k]) {
            *slot = match a {
                Value::Scalar(x) => *x,
                Value::PerAtom(v) => v.get(i).copied().unwrap_or(0.0),
            };
        }
    };
    if args.iter().all(|a| matches!(a, Value::Scalar(_))) {
        scalar(0, &mut buf);
        return Ok(Value::Scalar(f(&buf[..k])?));
    }
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        scalar(i, &mut buf);
        out.push(f(&buf[..k])?);
    }
    Ok(Value::PerAtom(out))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::input::expr::ast::VectorKind;
    use crate::input::expr::functions::{Component, GroupFn};
    use crate::input::expr::parse::{parse, MAX_DEPTH, MAX_NESTING};
    use crate::input::expr::random::Rng;
    use proptest::prelude::*;
    use std::collections::HashMap;
    use std::f64::consts::PI;

    /// A small fake simulation: 3 local atoms with tags 1, 2, 3.
    struct Sim {
        vars: HashMap<&'static str, Value>,
        atoms: HashMap<&'static str, Vec<f64>>,
        time: TimeInfo,
        rngs: FormulaRngs,
    }

    impl Sim {
        fn new() -> Self {
            let vars = HashMap::from([
                ("a", Value::Scalar(2.5)),
                ("i", Value::Scalar(3.7)),
                ("zero", Value::Scalar(0.0)),
                ("w", Value::PerAtom(vec![10.0, 20.0, 30.0])),
            ]);
            let atoms = HashMap::from([
                ("x", vec![1.0, 2.0, 3.0]),
                ("vx", vec![0.5, -0.5, 4.0]),
                ("id", vec![1.0, 2.0, 3.0]),
                ("rho", vec![1000.0, 1010.0, 990.0]),
            ]);
            let time = TimeInfo {
                step: 150,
                run_start: 100,
                run_stop: 200,
                dt: 0.5,
                run_time: 25.0,
                in_run: true,
            };
            Self {
                vars,
                atoms,
                time,
                rngs: FormulaRngs::new(0),
            }
        }
    }

    impl EvalContext for Sim {
        fn variable(
            &mut self,
            name: &str,
            index: Option<usize>,
            mode: Mode,
        ) -> Result<Value, String> {
            let v = self
                .vars
                .get(name)
                .ok_or(format!("Invalid variable reference v_{name}"))?;
            match (v, index) {
                (Value::PerAtom(w), Some(i)) => {
                    Ok(Value::Scalar(w.get(i - 1).copied().unwrap_or(0.0)))
                }
                (Value::PerAtom(_), None) if mode == Mode::Equal => {
                    Err("atom-style variable in equal-style".into())
                }
                (v, None) => Ok(v.clone()),
                (Value::Scalar(_), Some(_)) => Err("variable takes no index".into()),
            }
        }
        fn thermo_keyword(&mut self, name: &str) -> Option<Result<f64, String>> {
            match name {
                "step" => Some(Ok(self.time.step as f64)),
                "dt" => Some(Ok(self.time.dt)),
                "atoms" => Some(Ok(3.0)),
                "cpu" => Some(Err("cpu is not available".into())),
                _ => None,
            }
        }
        fn is_atom_vector(&self, name: &str) -> bool {
            self.atoms.contains_key(name) || name == "bad"
        }
        fn atom_vector(&mut self, name: &str) -> Result<Vec<f64>, String> {
            // "bad" has the wrong length
            Ok(self.atoms.get(name).cloned().unwrap_or_else(|| vec![1.0]))
        }
        fn atom_value(&mut self, name: &str, tag: i64) -> Result<f64, String> {
            let v = &self.atoms[name];
            Ok(usize::try_from(tag - 1)
                .ok()
                .and_then(|i| v.get(i))
                .copied()
                .unwrap_or(0.0))
        }
        fn compute(&mut self, q: &DataQuery<'_>) -> Result<Value, String> {
            if q.id != "T" {
                return Err(format!("Invalid compute ID '{}' in variable formula", q.id));
            }
            let (i, j) = (q.i.unwrap_or(0) as f64, q.j.unwrap_or(0) as f64);
            Ok(match (q.per_atom, q.i, q.mode) {
                (true, _, _) => Value::Scalar(100.0 * i + j),
                (false, None, Mode::Atom) => Value::PerAtom(vec![7.0, 8.0, 9.0]),
                (false, None, Mode::Equal) => Value::Scalar(300.0),
                (false, Some(_), _) => Value::Scalar(10.0 * i + j),
            })
        }
        fn fix(&mut self, q: &DataQuery<'_>) -> Result<Value, String> {
            Ok(Value::Scalar(-(q.i.unwrap_or(0) as f64)))
        }
        fn global_vector(&mut self, s: &VectorSource) -> Result<Vec<f64>, String> {
            match (s.kind, s.column) {
                (VectorKind::Compute, None) => Ok(vec![1.0, 2.0, 3.0, 4.0]),
                (_, Some(c)) => Ok(vec![c as f64; 2]),
                _ => Err(format!("no vector {}", s.id)),
            }
        }
        fn group_function(&mut self, c: &GroupCall) -> Result<f64, String> {
            if c.group != "all" {
                return Err(format!(
                    "Group {} in variable formula does not exist",
                    c.group
                ));
            }
            match (c.func, c.component, c.region.as_deref()) {
                (GroupFn::Count, None, None) => Ok(3.0),
                (GroupFn::Count, None, Some("box")) => Ok(2.0),
                (GroupFn::Xcm, Some(Component::Axis(k)), None) => Ok(k as f64 + 0.25),
                _ => Err("unexpected group call".into()),
            }
        }
        fn mask(&mut self, group: Option<&str>, _: Option<&str>) -> Result<Vec<f64>, String> {
            match group {
                Some("long") => Ok(vec![1.0; 5]),
                _ => Ok(vec![1.0, 0.0, 1.0]),
            }
        }
        fn special_function(
            &mut self,
            name: &str,
            args: &[String],
            _: Mode,
        ) -> Result<Value, String> {
            match name {
                "is_file" => Ok(Value::Scalar(f64::from(u8::from(args[0] == "in.flow")))),
                _ => Err(format!("{name}() is not supported")),
            }
        }
        fn time_info(&self) -> TimeInfo {
            self.time
        }
        fn rng(&mut self, mode: Mode, seed: i64) -> Result<&mut Rng, String> {
            self.rngs.get(mode, seed)
        }
        fn known_names(&self) -> Vec<String> {
            ["step", "dt", "atoms", "x", "vx", "rho"]
                .map(String::from)
                .to_vec()
        }
    }

    fn eq(text: &str) -> f64 {
        let e = parse(text).unwrap_or_else(|e| panic!("{text}: {e}"));
        eval_equal(&e, &mut Sim::new()).unwrap_or_else(|e| panic!("{text}: {e}"))
    }

    fn atom(text: &str) -> Vec<f64> {
        let e = parse(text).unwrap_or_else(|e| panic!("{text}: {e}"));
        eval_atom(&e, &mut Sim::new(), 3).unwrap_or_else(|e| panic!("{text}: {e}"))
    }

    fn eq_err(text: &str) -> ExprError {
        let e = parse(text).unwrap_or_else(|e| panic!("{text}: {e}"));
        eval_equal(&e, &mut Sim::new()).expect_err(text)
    }

    #[test]
    fn operators_and_precedence() {
        // Hand-computed; every operand and result is exact in binary.
        let cases = [
            ("2+3*4^2", 50.0),
            ("-2^2", 4.0), // unary minus binds tighter than ^ (LAMMPS doc)
            ("-(2^2)", -4.0),
            ("2^3^2", 64.0), // left-associative
            ("2^-1", 0.5),
            ("0^0", 1.0),
            ("7%3", 1.0),
            ("-7%3", -1.0), // C fmod keeps the dividend's sign
            ("7.5%2", 1.5),
            ("7/2", 3.5),
            ("8/4/2", 1.0),
            ("3-2-1", 0.0),
            ("2*3%4", 2.0),
            ("1<2&&3>4", 0.0),
            ("0||1", 1.0),
            ("0||0", 0.0),
            ("1|^1", 0.0),
            ("1|^0", 1.0),
            ("0|^0", 0.0),
            ("!0", 1.0),
            ("!5", 0.0),
            ("!1+1", 1.0),
            ("2--3", 5.0),
            ("1<=1", 1.0),
            ("2>=3", 0.0),
            ("2>1", 1.0),
            ("1==1.0", 1.0),
            ("1!=1", 0.0),
            ("1+2<3+1", 1.0),
            ("1<2==1", 1.0),
            ("1||0&&0", 1.0),
            ("0&&1||1", 1.0),
            ("2*(3+4)", 14.0),
            ("1e3*2", 2000.0),
            (" 2 *\t3 ", 6.0),
        ];
        for (text, want) in cases {
            assert_eq!(eq(text), want, "{text}");
        }
    }

    #[test]
    fn math_functions() {
        // Exact cases compare with ==; the others are within a few ulps of
        // the libm result (tolerance 1e-15 relative to values of order 1).
        let exact = [
            ("sqrt(16)", 4.0),
            ("exp(0)", 1.0),
            ("abs(-3)", 3.0),
            ("sign(-2)", -1.0),
            ("sign(0)", 0.0),
            ("sign(7)", 1.0),
            ("cos(0)", 1.0),
            ("acos(1)", 0.0),
            ("asin(1)", PI / 2.0),
            ("atan(1)", PI / 4.0),
            ("atan2(1,1)", PI / 4.0),
            ("atan2(0,-1)", PI),
            ("ceil(1.2)", 2.0),
            ("ceil(-1.2)", -1.0),
            ("floor(-1.5)", -2.0),
            ("floor(1.5)", 1.0),
            ("round(2.5)", 3.0),
            ("round(-2.5)", -2.0), // LAMMPS MYROUND rounds halves up
            ("round(-2.6)", -3.0),
            ("round(2.4)", 2.0),
            ("ternary(1,2,3)", 2.0),
            ("ternary(0,2,3)", 3.0),
            ("ternary(v_zero,1/v_zero,7)", 7.0), // only the chosen branch runs
            ("ramp(1,3)", 2.0),                  // step 150 of 100..200
            ("vdisplace(1,2)", 51.0),            // 1 + 2 * 25
            ("stagger(100,10)", 200.0),
            ("logfreq(10,2,10)", 200.0),
            ("stride(0,1000,40)", 160.0),
        ];
        for (text, want) in exact {
            assert_eq!(eq(text), want, "{text}");
        }
        let close = [
            ("ln(exp(2))", 2.0),
            ("log(1000)", 3.0),
            ("sin(PI/2)", 1.0),
            ("tan(PI/4)", 1.0),
            ("2^0.5", std::f64::consts::SQRT_2),
            ("swiggle(0,1,100)", 1.0), // quarter period
            ("cwiggle(0,1,100)", 1.0),
        ];
        for (text, want) in close {
            assert!((eq(text) - want).abs() < 1e-15, "{text} = {}", eq(text));
        }
    }

    #[test]
    fn references_and_keywords() {
        let cases = [
            ("v_a*2", 5.0),
            ("v_w[2]", 20.0),
            ("x[2]", 2.0),
            ("x[v_i]", 3.0), // 3.7 truncates to atom ID 3
            ("x[9]", 0.0),   // absent atom: 0 (context's answer)
            ("c_T", 300.0),
            ("c_T[2]", 20.0),
            ("c_T[2][3]", 23.0),
            ("C_T[2]", 200.0),
            ("C_T[2][1]", 201.0),
            ("f_F[4]", -4.0),
            ("step/dt", 300.0),
            ("atoms", 3.0),
            ("sum(c_T)", 10.0),
            ("ave(c_T)", 2.5),
            ("slope(c_T)", 1.0),
            ("max(f_F[3])", 3.0),
            ("count(all)", 3.0),
            ("count(all,box)", 2.0),
            ("xcm(all,z)", 2.25),
            ("is_file(in.flow)", 1.0),
            ("version > 20200101", 1.0),
            ("yes+on+true-no-off-false", 3.0),
        ];
        for (text, want) in cases {
            assert_eq!(eq(text), want, "{text}");
        }
    }

    #[test]
    fn atom_style() {
        assert_eq!(atom("x*2"), [2.0, 4.0, 6.0]);
        assert_eq!(atom("x+vx"), [1.5, 1.5, 7.0]);
        assert_eq!(atom("x>1"), [0.0, 1.0, 1.0]);
        assert_eq!(atom("gmask(all)*x"), [1.0, 0.0, 3.0]);
        assert_eq!(atom("c_T+v_w"), [17.0, 28.0, 39.0]);
        assert_eq!(atom("ternary(x>1,x,-x)"), [-1.0, 2.0, 3.0]);
        assert_eq!(atom("sqrt(x*x)"), [1.0, 2.0, 3.0]);
        assert_eq!(atom("5"), [5.0, 5.0, 5.0]);
        assert_eq!(atom("atan2(vx,1)")[2], 4.0f64.atan());
        let r = atom("random(2,3,77)");
        // three draws in [2,3), all different (P(equal) ~ 2^-24)
        assert!(r.iter().all(|v| (2.0..3.0).contains(v)), "{r:?}");
        assert!(r[0] != r[1] && r[1] != r[2]);
        let e = parse("sqrt(x-2)").unwrap();
        let err = eval_atom(&e, &mut Sim::new(), 3).unwrap_err();
        assert!(
            err.message.starts_with("Sqrt of negative value"),
            "{}",
            err.message
        );
        assert_eq!((err.offset, err.len), (0, 9));
        let e = parse("1+gmask(long)").unwrap();
        let err = eval_atom(&e, &mut Sim::new(), 3).unwrap_err();
        assert!(
            err.message.contains("5 values but there are 3"),
            "{}",
            err.message
        );
        assert_eq!((err.offset, err.len), (2, 11));
    }

    #[test]
    fn random_functions() {
        // The equal-style generator is seeded once: the same draws as a
        // fresh Rng with that seed, whatever later seeds say.
        let mut sim = Sim::new();
        let e1 = parse("random(0,10,1234)").unwrap();
        let e2 = parse("normal(1,2,999)").unwrap();
        let a = eval_equal(&e1, &mut sim).unwrap();
        let b = eval_equal(&e2, &mut sim).unwrap();
        let mut r = Rng::new(1234).unwrap();
        assert_eq!(a, r.uniform() * 10.0);
        assert_eq!(b, 1.0 + 2.0 * r.gaussian());
        let mut null = NullContext::default();
        assert!(eval_equal(&e1, &mut null).is_ok());
        for bad in [
            "random(0,1,0)",
            "random(0,1,-5)",
            "normal(0,-1,5)",
            "random(0,1,1e12)",
        ] {
            let e = parse(bad).unwrap();
            assert!(eval_equal(&e, &mut Sim::new()).is_err(), "{bad}");
        }
        let e = parse("random(0,1,x)").unwrap();
        assert!(eval_atom(&e, &mut Sim::new(), 3)
            .unwrap_err()
            .message
            .contains("scalar seed"));
    }

    #[test]
    fn runtime_errors_and_offsets() {
        let cases: [(&str, &str, (usize, usize)); 17] = [
            ("1/0", "Divide by 0", (0, 3)),
            ("2*(1%0)", "Modulo 0", (2, 5)),
            ("sqrt(-1)", "Sqrt of negative", (0, 8)),
            ("1+ln(0)", "Log of zero/negative", (2, 5)),
            ("log(-1)", "Log of zero/negative", (0, 7)),
            ("asin(2)", "Arcsin of invalid", (0, 7)),
            ("acos(-1.5)", "Arccos of invalid", (0, 10)),
            ("(-8)^(1/3)", "Invalid power", (0, 10)),
            ("0^-1", "Invalid power", (0, 4)),
            ("1+x", "per-atom value", (2, 1)),
            ("1+nope", "Invalid thermo keyword 'nope'", (2, 4)),
            ("cpu", "cpu is not available", (0, 3)),
            ("v_missing+1", "Invalid variable reference", (0, 9)),
            ("v_w", "atom-style variable", (0, 3)),
            ("gmask(all)", "only be used in atom-style", (0, 10)),
            ("nope[2]", "not an atom vector", (0, 7)),
            ("c_X[1]", "Invalid compute ID", (0, 6)),
        ];
        for (text, msg, at) in cases {
            let e = eq_err(text);
            assert!(e.message.contains(msg), "{text}: {}", e.message);
            assert_eq!((e.offset, e.len), at, "{text}");
        }
        assert_eq!(eq_err("stp").hint.as_deref(), Some("did you mean 'step'?"));
        assert_eq!(eq_err("pi").hint.as_deref(), Some("did you mean 'PI'?"));
        assert!(eq_err("sqrt").hint.unwrap().contains("sqrt(...)"));
        assert!(eq_err("x").hint.unwrap().contains("x[1]"));
        assert!(eq_err("xcm(mobile,x)").message.contains("Group mobile"));
        assert!(eq_err("is_os(Linux)").message.contains("not supported"));
        // an index from a variable must be >= 1 after truncation
        assert!(eq_err("x[v_zero]").message.contains("must be positive"));
    }

    #[test]
    fn deepest_formulas_evaluate() {
        // The deepest trees the parser accepts evaluate without exhausting
        // the 2 MiB stack of a test thread, even unoptimised: a 256-term
        // sum, and 60 nested calls around a 190-term chain.
        let chain = vec!["1"; MAX_DEPTH].join("+");
        assert_eq!(
            eval_equal_str(&chain, &mut NullContext::default()).unwrap(),
            256.0
        );
        let e = parse(&chain).unwrap();
        assert_eq!(eval_atom(&e, &mut Sim::new(), 3).unwrap(), [256.0; 3]);
        let nest = |terms: usize| {
            let inner = vec!["1"; terms].join("-");
            format!("{}{inner}{}", "abs(".repeat(60), ")".repeat(60))
        };
        assert_eq!(
            eval_equal_str(&nest(190), &mut NullContext::default()).unwrap(),
            188.0
        );
        assert!(parse(&nest(200)).unwrap_err().message.contains("too long"));
        let parens = format!("{}1{}", "(".repeat(MAX_NESTING), ")".repeat(MAX_NESTING));
        assert_eq!(
            eval_equal_str(&parens, &mut NullContext::default()).unwrap(),
            1.0
        );
    }

    #[test]
    fn null_context() {
        let mut null = NullContext::default();
        assert_eq!(eval_equal_str("2*PI", &mut null).unwrap(), 2.0 * PI);
        assert_eq!(eval_equal_str("ramp(1,5)", &mut null).unwrap(), 1.0);
        for text in ["step", "x[1]", "c_T", "count(all)", "v_a", "sum(c_T)"] {
            let e = eval_equal_str(text, &mut null).unwrap_err();
            assert!(!e.message.is_empty(), "{text}");
        }
        assert!(eval_equal_str("step", &mut null)
            .unwrap_err()
            .message
            .contains("create_box"));
    }

    pub(crate) fn fuzz_cases() -> u32 {
        std::env::var("TALUS_FUZZ_CASES")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(2000)
    }

    /// Proptest settings: TALUS_FUZZ_CASES cases (default 2000), no
    /// regression files.
    pub(crate) fn config() -> ProptestConfig {
        ProptestConfig {
            cases: fuzz_cases(),
            failure_persistence: None,
            ..ProptestConfig::default()
        }
    }

    /// Answers every question with some value, so that fuzzed formulas
    /// reach every evaluation path.
    struct Anything(FormulaRngs);

    impl EvalContext for Anything {
        fn variable(&mut self, name: &str, _: Option<usize>, mode: Mode) -> Result<Value, String> {
            match (name.len() % 3, mode) {
                (0, Mode::Atom) => Ok(Value::PerAtom(vec![1.0, -2.0, 0.0])),
                (1, _) => Err("no such variable".into()),
                _ => Ok(Value::Scalar(name.len() as f64 + 1.0)),
            }
        }
        fn thermo_keyword(&mut self, name: &str) -> Option<Result<f64, String>> {
            (!name.starts_with('q')).then_some(Ok(name.len() as f64 * 0.5 - 1.0))
        }
        fn is_atom_vector(&self, name: &str) -> bool {
            matches!(name, "x" | "y" | "vx" | "id" | "mass" | "rho" | "qv")
        }
        fn atom_vector(&mut self, name: &str) -> Result<Vec<f64>, String> {
            Ok(if name == "qv" {
                vec![1.0; 2]
            } else {
                vec![0.0, 1.5, -3.0]
            })
        }
        fn atom_value(&mut self, _: &str, tag: i64) -> Result<f64, String> {
            Ok(tag as f64)
        }
        fn compute(&mut self, q: &DataQuery<'_>) -> Result<Value, String> {
            Ok(match (q.i, q.mode) {
                (None, Mode::Atom) => Value::PerAtom(vec![2.0, 0.0, -1.0]),
                (i, _) => Value::Scalar(i.unwrap_or(0) as f64 - 1.0),
            })
        }
        fn fix(&mut self, q: &DataQuery<'_>) -> Result<Value, String> {
            self.compute(q)
        }
        fn global_vector(&mut self, s: &VectorSource) -> Result<Vec<f64>, String> {
            Ok(vec![1.0; s.id.len() % 3])
        }
        fn group_function(&mut self, c: &GroupCall) -> Result<f64, String> {
            Ok(c.group.len() as f64)
        }
        fn mask(&mut self, _: Option<&str>, _: Option<&str>) -> Result<Vec<f64>, String> {
            Ok(vec![1.0, 0.0, 1.0])
        }
        fn special_function(&mut self, _: &str, args: &[String], _: Mode) -> Result<Value, String> {
            Ok(Value::Scalar(args.len() as f64))
        }
        fn time_info(&self) -> TimeInfo {
            TimeInfo {
                step: 12345,
                run_start: 1000,
                run_stop: 1000,
                dt: 1e-4,
                run_time: 1.2345,
                in_run: true,
            }
        }
        fn rng(&mut self, mode: Mode, seed: i64) -> Result<&mut Rng, String> {
            self.0.get(mode, seed)
        }
    }

    /// Seeds for mutation: one of each construct.
    const SEEDS: &[&str] = &[
        "2+3*4^2-(1/3)%2",
        "-2^2 && !0 || 1|^0",
        "sqrt(abs(-4))+exp(1)+ln(2)+log(10)+sign(-1)",
        "sin(1)*cos(2)/tan(0.5)+asin(0.5)+acos(0.1)+atan(2)+atan2(1,2)",
        "random(0,1,42)+normal(0,1,7)+ceil(1.1)+floor(2.2)+round(3.5)",
        "ternary(x>0,x,-x)+ramp(0,1)+stagger(100,10)+vdisplace(0,1)",
        "logfreq(10,2,10)+logfreq2(10,5,10)+logfreq3(10,5,100000)",
        "stride(0,100,5)+stride2(0,100,10,20,30,1)+swiggle(0,1,10)+cwiggle(0,1,10)",
        "count(all)+mass(all,box)+xcm(g,x)+bound(all,xmin,r)+inertia(all,xy)",
        "sum(c_T)+min(f_A[2])+max(v_v)+ave(c_T)+trap(c_T)+slope(f_A)",
        "gmask(all)*rmask(box)*grmask(g,r)+is_file(a)+is_defined(fix,f)+is_timeout()",
        "v_ab+v_abc[2]+c_T+c_T[1]+c_T[1][2]+C_pe[3]+F_f[2][1]+f_f+x[3]+vx[v_ij]",
        "step*dt+atoms/PI+version+yes-no+on-off+true-false",
        "x*y+vx-rho/(mass+9)+id%2",
        "1e308*10-1e-308/1e308+.5+5.+1E+3",
    ];

    /// Parses and evaluates `text` both ways; every error must lie inside
    /// the text on character boundaries.
    fn exercise(text: &str) -> Result<(), TestCaseError> {
        let check = |e: &ExprError| -> Result<(), TestCaseError> {
            prop_assert!(e.offset + e.len <= text.len(), "{text:?}: {e:?}");
            prop_assert!(
                text.is_char_boundary(e.offset) && text.is_char_boundary(e.offset + e.len)
            );
            prop_assert!(!e.message.is_empty());
            Ok(())
        };
        match parse(text) {
            Err(e) => check(&e)?,
            Ok(expr) => {
                let mut ctx = Anything(FormulaRngs::new(1));
                if let Err(e) = eval_equal(&expr, &mut ctx) {
                    check(&e)?;
                }
                match eval_atom(&expr, &mut ctx, 3) {
                    Err(e) => check(&e)?,
                    Ok(v) => prop_assert_eq!(v.len(), 3),
                }
            }
        }
        Ok(())
    }

    fn mutated() -> impl Strategy<Value = String> {
        let edit = (
            any::<prop::sample::Index>(),
            0u8..3,
            prop::sample::select(
                "()[],+-*/%^<>=!&|._ 0123456789exvcfC$é"
                    .chars()
                    .collect::<Vec<_>>(),
            ),
        );
        (
            prop::sample::select(SEEDS.to_vec()),
            prop::collection::vec(edit, 1..6),
        )
            .prop_map(|(seed, edits)| {
                let mut chars: Vec<char> = seed.chars().collect();
                for (at, kind, c) in edits {
                    let i = at.index(chars.len() + 1);
                    match kind {
                        0 => chars.insert(i, c),
                        1 if i < chars.len() => {
                            chars.remove(i);
                        }
                        _ if i < chars.len() => chars[i] = c,
                        _ => chars.push(c),
                    }
                }
                chars.into_iter().collect()
            })
    }

    #[test]
    fn mutation_seeds_evaluate() {
        // so that mutations start from formulas that reach every path
        for seed in SEEDS {
            let e = parse(seed).unwrap_or_else(|e| panic!("{seed}: {e}"));
            let mut ctx = Anything(FormulaRngs::new(1));
            eval_atom(&e, &mut ctx, 3).unwrap_or_else(|e| panic!("{seed}: {e}"));
        }
    }

    proptest! {
        #![proptest_config(config())]

        #[test]
        fn no_panic_on_mutated_formulas(text in mutated()) {
            exercise(&text)?;
        }

        #[test]
        fn no_panic_on_random_text(text in "[-+*/%^<>=!&|()\\[\\],._a-zA-Z0-9 $é]{0,40}") {
            exercise(&text)?;
        }
    }
}
