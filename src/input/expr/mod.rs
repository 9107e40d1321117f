//! The LAMMPS formula language of equal-style and atom-style variables and
//! of `$(...)` immediate substitution: parse once into a tree with byte
//! spans, evaluate many times through an [`EvalContext`].

pub mod ast;
pub mod eval;
pub mod functions;
pub mod parse;
pub mod random;

pub use ast::{Expr, ExprError, ExprKind, GroupCall, Span, VectorKind, VectorSource};
pub use eval::{
    eval, eval_atom, eval_equal, eval_equal_str, evaluate, DataQuery, EvalContext, Mode,
    NullContext, TimeInfo, Value,
};
pub use functions::{Component, GroupFn};
pub use parse::parse;
pub use random::{FormulaRngs, Rng};
