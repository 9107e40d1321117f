//! A buffer that the `&self` passes of a pair style can write: behind a
//! lock that is never contended (passes run one at a time). Cloning gives
//! an empty buffer, so a cloned style starts without stale contents.

use std::sync::{Mutex, MutexGuard};

/// The buffer.
#[derive(Default)]
pub struct Scratch<T>(Mutex<T>);

impl<T> Scratch<T> {
    /// The contents, to read or write.
    pub fn lock(&self) -> MutexGuard<'_, T> {
        self.0.lock().unwrap_or_else(|p| p.into_inner())
    }
}

impl<T: Default> Clone for Scratch<T> {
    fn clone(&self) -> Self {
        Scratch::default()
    }
}

impl<T> std::fmt::Debug for Scratch<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Scratch")
    }
}
