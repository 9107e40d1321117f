//! Pair styles.

pub mod hybrid;
pub mod registry;
pub mod scratch;
pub mod sph_fluid;
pub mod sph_granular;
pub mod sph_heatconduction;
pub mod sph_idealgas;
pub mod sph_lj;
pub mod sph_rhosum;
pub mod sph_table;
pub mod sph_taitwater;
pub mod sph_taitwater_morris;

pub use sph_granular::SphGranular;
