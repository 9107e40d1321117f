//! Post-processing of granular runs, used by `talus analyze` and by the
//! physics tests: the deposit of a collapse (runout, final height, profile
//! h(x)), binned profiles such as v_x(z), the time the flow stops, the
//! particle spacing of a configuration, and the
//! power-law fits of Eq. 23 of Hurley & Andrade (2017), Table 3.
//!
//! Plain functions over slices, with no I/O; the rules and their
//! parameters are defined in docs/analysis.md.

pub mod binning;
pub mod deposit;
pub mod fit;
pub mod profile;
pub mod spacing;
pub mod stop;

pub use binning::Bins;
pub use deposit::{deposit, Column, Deposit, DepositParams};
pub use fit::{fit_power_law, PowerLawFit};
pub use profile::{binned_mean, velocity_profile, BinMean};
pub use spacing::median_nn_distance;
pub use stop::{
    default_rms_stop_speed, default_stop_speed, max_speed, rms, rms_speed, stop_time,
    trimmed_speeds, Stop, RMS_STOP_FRACTION, STOP_FRACTION,
};
