//! Pair styles by name.

use super::sph_granular::SphGranular;
use super::{
    hybrid, sph_heatconduction, sph_idealgas, sph_lj, sph_rhosum, sph_taitwater,
    sph_taitwater_morris,
};
use crate::commands::args::Args;
use crate::input::diagnostics::Result;
use crate::run::Pair;

/// A pair style as the `pair_style` command knows it.
#[derive(Clone, Copy)]
pub struct PairStyleEntry {
    /// Name in scripts.
    pub name: &'static str,
    /// Syntax of the style's arguments.
    pub usage: &'static str,
    /// One line.
    pub summary: &'static str,
    /// Builds the style from the `pair_style` words (argument 0 is the
    /// style name).
    pub create: fn(&Args) -> Result<Box<dyn Pair>>,
}

/// All pair styles.
pub const PAIR_STYLES: &[PairStyleEntry] = &[
    hybrid::ENTRY,
    hybrid::ENTRY_OVERLAY,
    PairStyleEntry {
        name: "sph/granular",
        usage: "pair_style sph/granular H",
        summary: "granular SPH of Hurley & Andrade (2017), cubic spline with smoothing length H",
        create: create_sph_granular,
    },
    sph_heatconduction::ENTRY,
    sph_idealgas::ENTRY,
    sph_lj::ENTRY,
    sph_rhosum::ENTRY,
    sph_taitwater::ENTRY,
    sph_taitwater_morris::ENTRY,
];

/// The style called `name`.
pub fn find(name: &str) -> Option<&'static PairStyleEntry> {
    PAIR_STYLES.iter().find(|s| s.name == name)
}

/// All style names.
pub fn names() -> impl Iterator<Item = &'static str> {
    PAIR_STYLES.iter().map(|s| s.name)
}

fn create_sph_granular(args: &Args) -> Result<Box<dyn Pair>> {
    args.count(2, 2)?;
    let h = args.f64(1, "the smoothing length H")?;
    let pair =
        SphGranular::new(h).map_err(|m| args.error_at(1, m).expected("a smoothing length > 0"))?;
    Ok(Box::new(pair))
}
