//! The syntax tree of a formula, byte spans into its text, and the error type
//! shared by parsing and evaluation.

use super::functions::{Component, GroupFn, MaskFn, MathFn, ReduceFn};
use crate::input::suggest::did_you_mean;
use std::fmt;

/// "did you mean 'x'?" for a misspelt `name`: a candidate equal to it but
/// for letter case first, else the closest by edit distance.
pub fn suggestion<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<String> {
    let all: Vec<&str> = candidates.into_iter().collect();
    match all.iter().find(|c| c.eq_ignore_ascii_case(name)) {
        Some(c) => Some(format!("did you mean '{c}'?")),
        None => did_you_mean(name, all),
    }
}

/// A byte range inside the formula text. `len == 0` marks the end of the text.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Span {
    /// First byte.
    pub offset: usize,
    /// Number of bytes.
    pub len: usize,
}

impl Span {
    /// The span `offset..offset+len`.
    pub fn new(offset: usize, len: usize) -> Self {
        Self { offset, len }
    }

    /// One past the last byte.
    pub fn end(self) -> usize {
        self.offset + self.len
    }

    /// The smallest span covering `self` and `other`.
    pub fn to(self, other: Span) -> Span {
        let start = self.offset.min(other.offset);
        Span::new(start, self.end().max(other.end()) - start)
    }
}

/// A parse or evaluation error, located inside the formula text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExprError {
    /// First byte of the offending part of the formula.
    pub offset: usize,
    /// Its length in bytes (0: the end of the formula).
    pub len: usize,
    /// What went wrong.
    pub message: String,
    /// What would have been accepted there.
    pub expected: Option<String>,
    /// How to fix it.
    pub hint: Option<String>,
}

impl ExprError {
    /// An error at `span`.
    pub fn new(span: Span, message: impl Into<String>) -> Self {
        Self {
            offset: span.offset,
            len: span.len,
            message: message.into(),
            expected: None,
            hint: None,
        }
    }

    /// Sets what was expected.
    pub fn expected(mut self, expected: impl Into<String>) -> Self {
        self.expected = Some(expected.into());
        self
    }

    /// Sets the hint (`None` leaves it unset).
    pub fn hint(mut self, hint: impl Into<Option<String>>) -> Self {
        self.hint = hint.into();
        self
    }

    /// Where it is.
    pub fn span(&self) -> Span {
        Span::new(self.offset, self.len)
    }
}

impl fmt::Display for ExprError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.message)?;
        if let Some(e) = &self.expected {
            write!(f, " (expected {e})")?;
        }
        if let Some(h) = &self.hint {
            write!(f, "; {h}")?;
        }
        Ok(())
    }
}

impl std::error::Error for ExprError {}

/// `-x` and `!x`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnaryOp {
    /// arithmetic negation
    Neg,
    /// logical not: 1 if the operand is 0, else 0
    Not,
}

/// Binary operators, LAMMPS precedence (higher binds tighter), all
/// left-associative: `2^3^2` is `(2^3)^2`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    /// `^`
    Pow,
    /// `*`
    Mul,
    /// `/`
    Div,
    /// `%` (C `fmod`)
    Mod,
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
    /// `==`
    Eq,
    /// `!=`
    Ne,
    /// `&&`
    And,
    /// `||`
    Or,
    /// `|^` (exclusive or)
    Xor,
}

impl BinOp {
    /// Binding strength: `|| |^` 1, `&&` 2, `== !=` 3, `< <= > >=` 4,
    /// `+ -` 5, `* / %` 6, `^` 7 (unary `-` and `!` bind tighter still).
    pub fn precedence(self) -> u8 {
        use BinOp::*;
        match self {
            Or | Xor => 1,
            And => 2,
            Eq | Ne => 3,
            Lt | Le | Gt | Ge => 4,
            Add | Sub => 5,
            Mul | Div | Mod => 6,
            Pow => 7,
        }
    }

    /// How it is written.
    pub fn symbol(self) -> &'static str {
        use BinOp::*;
        match self {
            Pow => "^",
            Mul => "*",
            Div => "/",
            Mod => "%",
            Add => "+",
            Sub => "-",
            Lt => "<",
            Le => "<=",
            Gt => ">",
            Ge => ">=",
            Eq => "==",
            Ne => "!=",
            And => "&&",
            Or => "||",
            Xor => "|^",
        }
    }
}

/// What goes between brackets: a positive integer or `v_name`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Index {
    /// a literal, at least 1
    Literal(usize),
    /// `v_name`: the variable's value, truncated to an integer
    Variable(String),
}

/// An index with its place in the text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IndexRef {
    /// What it is.
    pub index: Index,
    /// Where it is (inside the brackets).
    pub span: Span,
}

/// Whether a data reference names a compute or a fix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DataSource {
    /// `c_ID`, `C_ID`
    Compute,
    /// `f_ID`, `F_ID`
    Fix,
}

/// `c_ID`, `c_ID[i]`, `c_ID[i][j]`, `C_ID[i]`, `C_ID[i][j]` and the `f_` forms.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DataRef {
    /// Compute or fix.
    pub source: DataSource,
    /// The ID after the prefix.
    pub id: String,
    /// Capital prefix: the first index is an atom ID into per-atom data.
    pub per_atom: bool,
    /// Zero, one or two indices.
    pub indices: Vec<IndexRef>,
}

/// What a reduction (`sum(...)` ...) reads a global vector from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VectorKind {
    /// `c_ID` or `c_ID[N]`
    Compute,
    /// `f_ID` or `f_ID[N]`
    Fix,
    /// `v_name` (a vector-style variable)
    Variable,
}

/// The argument of a reduction: a global vector, or column `column` of a
/// global array.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VectorSource {
    /// Compute, fix or variable.
    pub kind: VectorKind,
    /// Its ID or name.
    pub id: String,
    /// Column (from 1) of a global array.
    pub column: Option<usize>,
}

/// A checked group function call: `xcm(all,x)`, `count(top,box)` ...
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GroupCall {
    /// Which function.
    pub func: GroupFn,
    /// Group ID.
    pub group: String,
    /// Component, for the functions that take one.
    pub component: Option<Component>,
    /// Region ID, for the region form.
    pub region: Option<String>,
}

/// One node kind of the tree.
#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A number or named constant.
    Number(f64),
    /// A bare name: an atom vector (`x`, `vx`, `rho` ...) if the context says
    /// so, else a thermo keyword (`step`, `ke` ...).
    Name(String),
    /// `x[ID]`: one atom's value.
    AtomValue {
        /// Atom vector name.
        name: String,
        /// Atom ID.
        index: IndexRef,
    },
    /// `v_name` or `v_name[i]`.
    Variable {
        /// Variable name.
        name: String,
        /// Element (vector) or atom ID (atom-style).
        index: Option<IndexRef>,
    },
    /// A compute or fix reference.
    Data(DataRef),
    /// `-x`, `!x`.
    Unary(UnaryOp, Box<Expr>),
    /// `a op b`.
    Binary(BinOp, Box<Expr>, Box<Expr>),
    /// A math function of formulas.
    Math {
        /// Which function.
        func: MathFn,
        /// Exactly `func.arity()` arguments.
        args: Vec<Expr>,
    },
    /// A group function.
    Group(GroupCall),
    /// `sum(c_ID)` and the other reductions.
    Reduce {
        /// Which reduction.
        func: ReduceFn,
        /// Of what.
        source: VectorSource,
    },
    /// `gmask(g)`, `rmask(r)`, `grmask(g,r)`.
    Mask {
        /// Which mask function.
        func: MaskFn,
        /// Group ID (gmask, grmask).
        group: Option<String>,
        /// Region ID (rmask, grmask).
        region: Option<String>,
    },
    /// Another special function (`next`, `is_file`, `is_defined` ...), with
    /// its raw, trimmed arguments.
    Special {
        /// Function name.
        name: String,
        /// Its words.
        args: Vec<String>,
    },
}

/// A node and the text it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    /// What it is.
    pub kind: ExprKind,
    /// Where it is.
    pub span: Span,
}

impl Expr {
    /// A node.
    pub fn new(kind: ExprKind, span: Span) -> Self {
        Self { kind, span }
    }

    /// Calls `f` on this node and every node below it, parents first (for
    /// dependency checks: which variables, computes, fixes a formula uses).
    pub fn walk(&self, f: &mut dyn FnMut(&Expr)) {
        f(self);
        match &self.kind {
            ExprKind::Unary(_, a) => a.walk(f),
            ExprKind::Binary(_, a, b) => {
                a.walk(f);
                b.walk(f);
            }
            ExprKind::Math { args, .. } => args.iter().for_each(|a| a.walk(f)),
            _ => {}
        }
    }
}
