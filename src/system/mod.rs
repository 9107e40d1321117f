//! The particle system: box and boundaries, regions, lattices.

pub mod domain;
pub mod lattice;
pub mod region;
