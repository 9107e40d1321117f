//! Output: screen and log.

pub mod console;
