//! Vector instructions chosen at run time.
//!
//! Some particle loops have a second form written with AVX2 intrinsics
//! (`std::arch::x86_64`), taken when the processor has AVX2 ([`avx2`]).
//! Such a form performs, lane by lane, the same IEEE operations in the
//! same order as the scalar form (no fused multiply-add, correctly rounded
//! division and square root), so the results are bit for bit those of the
//! scalar form: the choice changes speed only.
//!
//! `TALUS_SIMD=off` in the environment (read once per process) or
//! [`set_enabled`]`(false)` keeps every loop scalar, to compare the two.

use std::sync::atomic::{AtomicU8, Ordering};

/// 0: not decided yet; 1: AVX2 forms on; 2: off.
static STATE: AtomicU8 = AtomicU8::new(0);

/// Whether loops take their AVX2 form: the processor has AVX2, and
/// neither `TALUS_SIMD=off` nor [`set_enabled`]`(false)` turned it off.
#[inline]
pub fn avx2() -> bool {
    match STATE.load(Ordering::Relaxed) {
        1 => true,
        2 => false,
        _ => {
            let on = detected() && std::env::var("TALUS_SIMD").map_or(true, |v| v != "off");
            STATE.store(if on { 1 } else { 2 }, Ordering::Relaxed);
            on
        }
    }
}

/// Turns the AVX2 forms on (where the processor has AVX2) or off for the
/// rest of the process.
pub fn set_enabled(on: bool) {
    STATE.store(if on && detected() { 1 } else { 2 }, Ordering::Relaxed);
}

/// Whether the processor has AVX2.
fn detected() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn off_stays_off_and_on_needs_the_processor() {
        set_enabled(false);
        assert!(!avx2());
        set_enabled(true);
        assert_eq!(avx2(), detected());
    }
}
