//! Every command talus knows: one line each.

use super::{flow, output, variable, CommandEntry};

/// All commands, in the order `talus -h` lists them.
pub const COMMANDS: &[CommandEntry] = &[
    flow::CLEAR,
    output::ECHO,
    flow::IF,
    flow::INCLUDE,
    flow::JUMP,
    flow::LABEL,
    output::LOG,
    flow::NEXT,
    output::PRINT,
    flow::QUIT,
    variable::VARIABLE,
];

/// The command called `name`.
pub fn find(name: &str) -> Option<&'static CommandEntry> {
    COMMANDS.iter().find(|c| c.name == name)
}

/// All command names.
pub fn names() -> impl Iterator<Item = &'static str> {
    COMMANDS.iter().map(|c| c.name)
}
