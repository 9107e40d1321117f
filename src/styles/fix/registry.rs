//! Fix styles by name.

use super::{
    ave_chunk, ave_time, balance, dt_reset, dt_sph, enforce2d, gravity, halt, r#move, setforce,
    sph, sph_granular, sph_stationary, sph_wall,
};
use crate::commands::args::Args;
use crate::input::diagnostics::Result;
use crate::run::monitor::Defined;
use crate::run::Fix;
use crate::system::System;

/// What a fix constructor gets: `fix ID GROUP STYLE ARGS...`.
pub struct FixArgs<'a> {
    /// The words of the `fix` command (argument 0 is the ID, 1 the group,
    /// 2 the style, style arguments from 3).
    pub args: &'a Args,
    /// The fix ID.
    pub id: String,
    /// The group name.
    pub group: String,
    /// The group's mask bit.
    pub groupbit: u32,
    /// The system when the fix is defined.
    pub system: &'a System,
    /// Computes, fixes and variables defined so far (for styles that read
    /// them).
    pub defined: &'a dyn Defined,
}

/// Index of the first style argument in [`FixArgs::args`].
pub const FIRST: usize = 3;

/// A fix style as the `fix` command knows it.
#[derive(Clone, Copy)]
pub struct FixStyleEntry {
    /// Name in scripts.
    pub name: &'static str,
    /// Syntax after `fix ID GROUP`.
    pub usage: &'static str,
    /// One line.
    pub summary: &'static str,
    /// The constructor.
    pub create: fn(&FixArgs) -> Result<Box<dyn Fix>>,
}

/// All fix styles.
pub const FIX_STYLES: &[FixStyleEntry] = &[
    ave_chunk::ENTRY,
    ave_time::ENTRY,
    balance::ENTRY,
    dt_reset::ENTRY,
    dt_sph::ENTRY,
    enforce2d::ENTRY,
    gravity::ENTRY,
    halt::ENTRY,
    r#move::ENTRY,
    setforce::ENTRY,
    sph::ENTRY,
    sph_granular::ENTRY,
    sph_stationary::ENTRY,
    sph_wall::ENTRY,
];

/// The style called `name`.
pub fn find(name: &str) -> Option<&'static FixStyleEntry> {
    FIX_STYLES.iter().find(|s| s.name == name)
}

/// All style names.
pub fn names() -> impl Iterator<Item = &'static str> {
    FIX_STYLES.iter().map(|s| s.name)
}
