//! The rayon thread pool: built once per process from `-nt N` when the
//! first run starts (0: rayon's default, one thread per core).

use std::sync::OnceLock;

static POOL_THREADS: OnceLock<usize> = OnceLock::new();

/// Builds the global pool with `threads` workers (0: all cores) if no run
/// has built it yet; returns the number of threads of the pool that runs the
/// caller. If another part of the process (a test harness, a library user)
/// already built the global pool, that pool is kept.
pub fn ensure_global_pool(threads: usize) -> usize {
    POOL_THREADS.get_or_init(|| {
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build_global();
        rayon::current_num_threads()
    });
    rayon::current_num_threads()
}
