//! Output: screen and log, H5MD dumps with their XDMF sidecar, restart
//! files, figures.

pub mod console;
#[cfg(feature = "hdf5")]
pub mod h5md;
#[cfg(feature = "hdf5")]
pub mod h5md_groups;
pub mod plot;
pub mod restart;
#[cfg(feature = "hdf5")]
pub mod restart_file;
pub mod xdmf;
