//! Output: screen and log.

pub mod console;
#[cfg(feature = "hdf5")]
pub mod h5md;
pub mod restart;
#[cfg(feature = "hdf5")]
pub mod restart_file;
pub mod xdmf;
