//! Fix styles, one file each.

pub mod ave_chunk;
pub mod ave_common;
pub mod ave_time;
pub mod balance;
pub mod dt_reset;
pub mod dt_sph;
pub mod enforce2d;
pub mod gravity;
pub mod halt;
pub mod r#move;
pub mod move_pattern;
pub mod registry;
pub mod setforce;
pub mod sph;
pub mod sph_granular;
pub mod sph_stationary;
pub mod sph_wall;
