//! Allocator setting of the `talus` executable (`docs/performance.md`,
//! "Granular pair style", memory).
//!
//! glibc's `malloc` raises its mmap threshold each time a large block is
//! freed (up to 32 MiB), after which blocks of that size come from the heap
//! and, once freed, stay resident. A run frees and allocates many large
//! per-atom buffers (sort keys, neighbour-build scratch, halo exchange
//! records), so with the adaptive threshold the peak resident memory of the
//! 100,000-particle block was ~20 % above what is ever in use at once.
//! Fixing the threshold at glibc's own default (128 KiB) keeps every large
//! block in its own mapping, returned to the system when freed.

/// `M_MMAP_THRESHOLD` of glibc's `<malloc.h>`.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const M_MMAP_THRESHOLD: std::ffi::c_int = -3;

/// glibc's default mmap threshold, 128 KiB.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const THRESHOLD: std::ffi::c_int = 128 * 1024;

#[cfg(all(target_os = "linux", target_env = "gnu"))]
extern "C" {
    fn mallopt(param: std::ffi::c_int, value: std::ffi::c_int) -> std::ffi::c_int;
}

/// Fixes glibc's mmap threshold at 128 KiB (no effect elsewhere). Call
/// once, before the first large allocation; returns whether the setting
/// took (always `false` off glibc).
pub fn fix_mmap_threshold() -> bool {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        // SAFETY: mallopt only changes allocator parameters; it is
        // thread-safe and valid at any time.
        unsafe { mallopt(M_MMAP_THRESHOLD, THRESHOLD) == 1 }
    }
    #[cfg(not(all(target_os = "linux", target_env = "gnu")))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_setting_takes_on_glibc() {
        assert_eq!(
            fix_mmap_threshold(),
            cfg!(all(target_os = "linux", target_env = "gnu"))
        );
    }
}
