//! Pair styles.

pub mod registry;
pub mod sph_granular;

pub use sph_granular::SphGranular;
