//! Output: screen and log.

pub mod console;
#[cfg(feature = "hdf5")]
pub mod h5md;
pub mod xdmf;
