//! Script text to commands: reading, lexing, substitution, variables and
//! expressions, and the diagnostics that point back into the script.

pub mod boolean;
pub mod context;
pub mod diagnostics;
pub mod evaluate;
pub mod expr;
pub mod format;
pub mod formula_refs;
pub mod gnu_args;
pub mod lexer;
pub mod reader;
pub mod script;
pub mod source;
pub mod substitute;
pub mod suggest;
pub mod variables;
