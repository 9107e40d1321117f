//! Dump styles, one file each, plus the per-atom values they share.

pub mod custom;
pub mod fields;
pub mod h5md;
pub mod registry;
