//! Dump styles by name.

use super::{custom, h5md};
use crate::commands::args::Args;
use crate::input::diagnostics::Result;
use crate::run::monitor::Defined;
use crate::run::Dump;
use crate::system::System;

/// What a dump constructor gets: `dump ID GROUP STYLE N FILE ARGS...`.
pub struct DumpArgs<'a> {
    /// The words of the `dump` command (argument 0 is the ID, 1 the group,
    /// 2 the style, 3 N, 4 the file, style arguments from 5).
    pub args: &'a Args,
    /// The dump ID.
    pub id: String,
    /// The group name.
    pub group: String,
    /// The group's mask bit.
    pub groupbit: u32,
    /// Steps between snapshots.
    pub every: u64,
    /// The file name.
    pub file: String,
    /// The system when the dump is defined.
    pub system: &'a System,
    /// Computes, fixes and variables defined so far; whether this process
    /// writes files.
    pub defined: &'a dyn Defined,
}

/// Index of the file name in [`DumpArgs::args`].
pub const FILE: usize = 4;
/// Index of the first style argument in [`DumpArgs::args`].
pub const FIRST: usize = 5;

/// A dump style as the `dump` command knows it.
#[derive(Clone, Copy)]
pub struct DumpStyleEntry {
    /// Name in scripts.
    pub name: &'static str,
    /// Syntax after `dump ID GROUP`.
    pub usage: &'static str,
    /// One line.
    pub summary: &'static str,
    /// The constructor.
    pub create: fn(&DumpArgs) -> Result<Box<dyn Dump>>,
}

/// All dump styles.
pub const DUMP_STYLES: &[DumpStyleEntry] = &[custom::ENTRY, h5md::ENTRY];

/// The style called `name`.
pub fn find(name: &str) -> Option<&'static DumpStyleEntry> {
    DUMP_STYLES.iter().find(|s| s.name == name)
}

/// All style names.
pub fn names() -> impl Iterator<Item = &'static str> {
    DUMP_STYLES.iter().map(|s| s.name)
}
