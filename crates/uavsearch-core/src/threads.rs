//! The process's thread pools, built again in a child process after `fork`.
//!
//! rayon's global pool does not survive `fork()`: the child inherits the
//! pool's queues but none of its threads, so its first parallel pass waits
//! forever (Python's multiprocessing with the "fork" start method, Linux's
//! default, after the parent stepped a batch: `tests/test_env_fork.py`).
//! Every parallel pass of the core therefore runs on a pool of this module,
//! which remembers the process that built it and builds a new one in a child.
//! The parent's pools are forgotten there, never dropped (their threads live
//! in the parent only).

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use rayon::ThreadPool;

/// The pools of this process by thread count, and the process they belong to.
static POOLS: Mutex<Option<(u32, HashMap<usize, Arc<ThreadPool>>)>> = Mutex::new(None);

/// The pool of `threads` threads of this process (0: rayon's default,
/// `RAYON_NUM_THREADS` or one per core), built on first use.
pub fn pool(threads: usize) -> Arc<ThreadPool> {
    let pid = std::process::id();
    let mut guard = POOLS.lock().unwrap_or_else(|e| e.into_inner());
    if guard.as_ref().is_some_and(|(owner, _)| *owner != pid) {
        if let Some((_, inherited)) = guard.take() {
            std::mem::forget(inherited);
        }
    }
    let (_, pools) = guard.get_or_insert_with(|| (pid, HashMap::new()));
    pools
        .entry(threads)
        .or_insert_with(|| Arc::new(rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a thread pool")))
        .clone()
}

/// `f` on this process's default pool (`pool(0)`): its parallel iterators run there.
pub fn install<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    pool(0).install(f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_pool_per_thread_count_and_the_default_follows_rayon() {
        assert!(Arc::ptr_eq(&pool(2), &pool(2)));
        assert!(!Arc::ptr_eq(&pool(2), &pool(3)));
        assert_eq!(pool(3).current_num_threads(), 3);
        assert_eq!(pool(0).current_num_threads(), rayon::ThreadPoolBuilder::new().build().unwrap().current_num_threads());
        assert_eq!(install(rayon::current_num_threads), pool(0).current_num_threads());
    }
}
