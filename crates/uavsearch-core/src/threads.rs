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
//!
//! Opt-in pinning ([`pin`], or `UAVSEARCH_PIN_THREADS=1` before the first
//! pool is built): worker i of every pool runs on the i-th CPU of the
//! process's affinity only (Linux). On this 2-core virtual machine a batch of
//! 16 envs stepped after the caller's one-threaded work sometimes kept both
//! workers on one CPU for a whole round (1.35 cores busy instead of 1.9);
//! pinned, no round fell below 1.89 (docs/user-guide.md, Throughput). Off by
//! default, as OpenMP's `OMP_PROC_BIND`: a pinned worker cannot move away
//! from a CPU that another process holds.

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
        .or_insert_with(|| {
            let builder = rayon::ThreadPoolBuilder::new().num_threads(threads).start_handler(|i| {
                if let Some(cpus) = pinned_cpus() {
                    // A failure leaves this worker free, as if unpinned (pin reports failures).
                    let _ = affinity::set(&[cpus[i % cpus.len()]]);
                }
            });
            Arc::new(builder.build().expect("a thread pool"))
        })
        .clone()
}

/// The name of the environment variable that pins the workers from the start (`1` or `true`).
pub const PIN_VAR: &str = "UAVSEARCH_PIN_THREADS";

/// The CPUs the workers are pinned to (worker i to `cpus[i % len]`), or None
/// when they are free; first set from [`PIN_VAR`].
static PINNED: Mutex<Option<Option<Vec<usize>>>> = Mutex::new(None);

fn pinned_cpus() -> Option<Vec<usize>> {
    let mut guard = PINNED.lock().unwrap_or_else(|e| e.into_inner());
    guard
        .get_or_insert_with(|| {
            let on = std::env::var(PIN_VAR).is_ok_and(|v| matches!(v.trim().to_ascii_lowercase().as_str(), "1" | "true" | "yes" | "on"));
            if on { affinity::get().ok().filter(|c| !c.is_empty()) } else { None }
        })
        .clone()
}

/// Whether the pools' workers are pinned now.
pub fn is_pinned() -> bool {
    pinned_cpus().is_some()
}

/// Pin every pool's worker i (those built and those built later) to the
/// i-th CPU of the calling thread's affinity, or with `on = false` let them
/// run on any of those CPUs again. Returns whether they are pinned now:
/// always false where threads have no affinity (not Linux). The results of
/// every parallel pass are the same either way (only where threads run
/// changes). On an error of the OS nothing stays pinned.
pub fn pin(on: bool) -> std::io::Result<bool> {
    let cpus = match pinned_cpus() {
        // The calling thread is never pinned by this module, so its affinity
        // is the process's; when pinned already, keep the CPUs chosen then.
        _ if !affinity::SUPPORTED => return Ok(false),
        Some(c) => c,
        None => affinity::get()?,
    };
    let set = |target: Option<Vec<usize>>| -> std::io::Result<()> {
        *PINNED.lock().unwrap_or_else(|e| e.into_inner()) = Some(target.clone());
        let pools: Vec<Arc<ThreadPool>> = {
            let guard = POOLS.lock().unwrap_or_else(|e| e.into_inner());
            guard.as_ref().filter(|(owner, _)| *owner == std::process::id()).map(|(_, p)| p.values().cloned().collect()).unwrap_or_default()
        };
        for p in pools {
            let results = p.broadcast(|ctx| match &target {
                Some(c) => affinity::set(&[c[ctx.index() % c.len()]]),
                None => affinity::set(&cpus),
            });
            results.into_iter().collect::<std::io::Result<Vec<()>>>()?;
        }
        Ok(())
    };
    if on {
        if let Err(e) = set(Some(cpus.clone())) {
            set(None)?;
            return Err(e);
        }
    } else {
        set(None)?;
    }
    Ok(on)
}

/// The calling thread's CPU affinity (Linux's sched_getaffinity / sched_setaffinity).
mod affinity {
    #[cfg(target_os = "linux")]
    pub const SUPPORTED: bool = true;
    #[cfg(not(target_os = "linux"))]
    pub const SUPPORTED: bool = false;

    /// The CPUs the calling thread may run on, in increasing order.
    #[cfg(target_os = "linux")]
    pub fn get() -> std::io::Result<Vec<usize>> {
        // SAFETY: a zeroed cpu_set_t is a valid empty set; the call writes at most its size.
        unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            if libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut set) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok((0..libc::CPU_SETSIZE as usize).filter(|&c| libc::CPU_ISSET(c, &set)).collect())
        }
    }

    /// Let the calling thread run on `cpus` only.
    #[cfg(target_os = "linux")]
    pub fn set(cpus: &[usize]) -> std::io::Result<()> {
        // SAFETY: as in get; CPU_SET is given indices below CPU_SETSIZE only.
        unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            for &c in cpus.iter().filter(|&&c| c < libc::CPU_SETSIZE as usize) {
                libc::CPU_SET(c, &mut set);
            }
            if libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) != 0 {
                return Err(std::io::Error::last_os_error());
            }
        }
        Ok(())
    }

    #[cfg(not(target_os = "linux"))]
    pub fn get() -> std::io::Result<Vec<usize>> {
        Ok(Vec::new())
    }

    #[cfg(not(target_os = "linux"))]
    pub fn set(_: &[usize]) -> std::io::Result<()> {
        Ok(())
    }
}

/// `f` of each item, on the calling thread and on the `threads - 1` workers of
/// this process's pool of that many (`threads` 0: as many as the default pool
/// has), each item taken by whichever thread is free next; the results in the
/// items' order. The caller works instead of waiting for a worker to wake up
/// (on this 2-core virtual machine, handing a batch to a sleeping worker and
/// back cost about 100 us, measured on a batch of one env); with one thread or
/// one item, everything runs on the calling thread.
pub fn map_with_caller<T: Send, R: Send>(threads: usize, items: Vec<T>, f: impl Fn(T) -> R + Sync) -> Vec<R> {
    map_on_lanes(threads, items, |_, x| f(x))
}

/// The lanes [`map_on_lanes`] runs on for `threads` threads and `n` items: the
/// calling thread (lane 0) and at most `threads - 1` workers, no more than items.
pub fn lanes(threads: usize, n: usize) -> usize {
    if threads == 0 { pool(0).current_num_threads() } else { threads }.min(n).max(1)
}

/// [`map_with_caller`], with `f` told the lane it runs on (0: the calling
/// thread; 1.. [`lanes`] - 1: a worker each), so that it can keep state per
/// lane that two threads never use at once.
pub fn map_on_lanes<T: Send, R: Send>(threads: usize, items: Vec<T>, f: impl Fn(usize, T) -> R + Sync) -> Vec<R> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let n = items.len();
    let t = lanes(threads, n);
    if t <= 1 {
        return items.into_iter().map(|x| f(0, x)).collect();
    }
    let slots: Vec<Mutex<Option<T>>> = items.into_iter().map(|x| Mutex::new(Some(x))).collect();
    let out: Vec<Mutex<Option<R>>> = (0..n).map(|_| Mutex::new(None)).collect();
    let (next, done) = (AtomicUsize::new(0), AtomicUsize::new(0));
    /// Counts an item done when dropped, also when `f` panicked on it (the
    /// caller then stops waiting, and the scope passes the panic on).
    struct Done<'a>(&'a AtomicUsize);
    impl Drop for Done<'_> {
        fn drop(&mut self) {
            self.0.fetch_add(1, Ordering::Release);
        }
    }
    let lane = |l: usize| loop {
        // The cores are busy with the lanes: no helper thread beside them (`helper`).
        let _alone = crate::helper::Alone::enter();
        let i = next.fetch_add(1, Ordering::Relaxed);
        if i >= n {
            break;
        }
        let _done = Done(&done);
        let x = slots[i].lock().unwrap_or_else(|e| e.into_inner()).take().expect("each item is taken once");
        let r = f(l, x);
        *out[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
    };
    let lane = &lane;
    pool(t - 1).in_place_scope(|s| {
        for l in 1..t {
            s.spawn(move |_| lane(l));
        }
        lane(0);
        // The items the workers still hold: wait for them awake (a short
        // while, at most one item each) rather than asleep; after a while,
        // yielding, in case a worker waits for this thread's CPU.
        let mut spins = 0u32;
        while done.load(Ordering::Acquire) < n {
            if spins < 4096 {
                spins += 1;
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
    });
    out.into_iter().map(|m| m.into_inner().unwrap_or_else(|e| e.into_inner()).expect("every item is done")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;

    #[test]
    fn one_pool_per_thread_count_and_the_default_follows_rayon() {
        assert!(Arc::ptr_eq(&pool(2), &pool(2)));
        assert!(!Arc::ptr_eq(&pool(2), &pool(3)));
        assert_eq!(pool(3).current_num_threads(), 3);
        assert_eq!(pool(0).current_num_threads(), rayon::ThreadPoolBuilder::new().build().unwrap().current_num_threads());
        assert_eq!(pool(0).install(rayon::current_num_threads), pool(0).current_num_threads());
    }

    #[test]
    fn the_caller_and_the_workers_map_every_item_once_in_order() {
        let caller = std::thread::current().id();
        for threads in [0, 1, 2, 3, 5] {
            for n in [0, 1, 2, 7, 64] {
                let items: Vec<(usize, Vec<u64>)> = (0..n).map(|i| (i, vec![i as u64; 3])).collect();
                let seen = Mutex::new(Vec::new());
                let out = map_with_caller(threads, items, |(i, v)| {
                    seen.lock().unwrap().push((i, std::thread::current().id()));
                    // Some items take longer, so that threads overtake each other.
                    std::hint::black_box((0..(i % 3) * 20_000).map(|k| k as u64 % 7).sum::<u64>());
                    (i, v.iter().sum::<u64>())
                });
                assert_eq!(out, (0..n).map(|i| (i, 3 * i as u64)).collect::<Vec<_>>(), "threads {threads}, n {n}");
                let mut seen = seen.into_inner().unwrap();
                seen.sort_by_key(|s| s.0);
                assert_eq!(seen.iter().map(|s| s.0).collect::<Vec<_>>(), (0..n).collect::<Vec<_>>(), "each item once");
                if threads == 1 || n == 1 {
                    assert!(seen.iter().all(|s| s.1 == caller), "one thread or one item: all on the calling thread");
                }
            }
        }
    }

    #[test]
    fn a_lane_is_used_by_one_thread_at_a_time() {
        for threads in [1, 2, 3] {
            let busy: Vec<std::sync::atomic::AtomicBool> = (0..lanes(threads, 50)).map(|_| Default::default()).collect();
            let out = map_on_lanes(threads, (0..50).collect(), |l, i: u64| {
                assert!(!busy[l].swap(true, std::sync::atomic::Ordering::SeqCst), "lane {l} used twice at once");
                std::hint::black_box((0..20_000).sum::<u64>());
                busy[l].store(false, std::sync::atomic::Ordering::SeqCst);
                (l, i * i)
            });
            assert!(out.iter().all(|&(l, _)| l < lanes(threads, 50)));
            assert_eq!(out.iter().map(|o| o.1).collect::<Vec<_>>(), (0..50).map(|i| i * i).collect::<Vec<_>>());
        }
        assert_eq!((lanes(2, 1), lanes(3, 2), lanes(1, 9), lanes(4, 0)), (1, 2, 1, 1));
    }

    #[test]
    fn a_panic_on_any_thread_reaches_the_caller_and_hangs_nothing() {
        use std::sync::atomic::{AtomicBool, Ordering};
        use std::time::{Duration, Instant};
        for on_worker in [true, false] {
            // In a thread of its own, so that a hang fails the test instead of hanging it.
            let (tx, rx) = std::sync::mpsc::channel();
            std::thread::spawn(move || {
                let caller = std::thread::current().id();
                let (joined, took) = (AtomicBool::new(false), AtomicBool::new(false));
                let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    map_with_caller(2, (0..40).collect(), |i: usize| {
                        let here = std::thread::current().id() == caller;
                        // Each thread waits for the other to take an item (10 s at
                        // most), so that both take one: a worker already awake
                        // could otherwise take every item before the caller does.
                        let (mine, other) = if here { (&took, &joined) } else { (&joined, &took) };
                        mine.store(true, Ordering::SeqCst);
                        let t = Instant::now();
                        while !other.load(Ordering::SeqCst) && t.elapsed() < Duration::from_secs(10) {
                            std::hint::spin_loop();
                        }
                        assert!(here == on_worker, "item {i} fails on the {}", if here { "caller" } else { "worker" });
                        i
                    })
                }));
                let _ = tx.send((r.is_err(), joined.load(Ordering::SeqCst)));
            });
            let got = rx.recv_timeout(Duration::from_secs(60));
            assert_eq!(got, Ok((true, true)), "a panic on the {} is passed on, without a hang", if on_worker { "worker" } else { "caller" });
        }
        // The pool still works afterwards.
        assert_eq!(map_with_caller(2, vec![1, 2, 3], |i: i32| i * 2), vec![2, 4, 6]);
    }

    #[test]
    fn a_mutable_item_is_changed_by_the_thread_that_takes_it() {
        let mut data: Vec<Vec<f64>> = (0..40).map(|i| vec![i as f64; 100]).collect();
        let work: Vec<(usize, &mut Vec<f64>)> = data.iter_mut().enumerate().collect();
        let sums = map_with_caller(2, work, |(i, v)| {
            v.iter_mut().for_each(|x| *x = x.sqrt());
            (i, v.iter().sum::<f64>())
        });
        for (i, (j, s)) in sums.into_iter().enumerate() {
            let expected: f64 = (0..100).map(|_| (i as f64).sqrt()).sum();
            assert_eq!((j, s.to_bits()), (i, expected.to_bits()));
            assert!(data[i].iter().all(|&x| x == (i as f64).sqrt()));
        }
    }

    /// Each worker's CPUs, by worker index.
    fn workers_cpus(p: &ThreadPool) -> Vec<Vec<usize>> {
        p.broadcast(|_| affinity::get().unwrap())
    }

    #[test]
    #[cfg(target_os = "linux")]
    fn pinned_workers_run_on_one_cpu_each_and_unpinned_on_all_again() {
        let all = affinity::get().unwrap();
        let p = pool(3);
        assert!(pin(true).unwrap());
        assert!(is_pinned());
        let later = pool(5); // built while pinned: its start handler pins it
        for (q, n) in [(&p, 3), (&later, 5)] {
            let got = workers_cpus(q);
            assert_eq!(got.len(), n);
            for (i, c) in got.iter().enumerate() {
                assert_eq!(c, &vec![all[i % all.len()]], "worker {i} of {n}");
            }
        }
        assert_eq!(affinity::get().unwrap(), all, "the calling thread stays free");
        // The same sums on pinned and free workers.
        let sum = || p.install(|| (0..10_000u64).into_par_iter().map(|x| (x as f64).sqrt()).collect::<Vec<_>>());
        let pinned_sums = sum();
        assert!(!pin(false).unwrap());
        assert!(!is_pinned());
        for c in workers_cpus(&p).into_iter().chain(workers_cpus(&later)) {
            assert_eq!(c, all);
        }
        assert_eq!(sum(), pinned_sums);
    }
}
