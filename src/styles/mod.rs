//! Styles (floor 3): one file per style, and per kind a `registry.rs` that
//! maps a script name (`sph/granular`) to a constructor.

pub mod compute;
pub mod dump;
pub mod fix;
pub mod pair;
