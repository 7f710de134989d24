//! One helper thread that takes a share of one call's work, for work too
//! short to hand to a thread pool (Eq 10 of one step on `maps.threads = 2`:
//! about 50 µs a side on the paper's grid).
//!
//! Waking a sleeping thread took about 100 µs here (docs/user-guide.md,
//! Throughput), longer than the work it would share. So the helper, once
//! started, spins for [`SPIN`] after each share of work, waiting for the
//! next, and only then sleeps (as OpenMP's threads spin before they block).
//! The caller never waits for a helper that has not started: [`share`]
//! offers the helper's part, runs the caller's own part, and withdraws the
//! offer if the helper has not taken it by then. Both parts must therefore
//! claim their work from one shared counter, so that the caller's part alone
//! does all of it when the helper takes none; the result may not depend on
//! which thread did which part (the callers here are exact on any split).
//!
//! One helper per process, used by one caller at a time: a caller that finds
//! it busy runs its part alone, and so does a thread that is one of several
//! working at once ([`Alone`]: the lanes of `threads::map_on_lanes`, such as
//! a batch of envs, which keep the cores busy already). A child process after `fork` starts its own
//! helper (the parent's thread does not exist in the child).

use std::cell::UnsafeCell;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering::SeqCst};
use std::sync::{Arc, Mutex};
use std::thread::Thread;
use std::time::{Duration, Instant};

/// How long the helper spins for the next share of work before it sleeps.
pub const SPIN: Duration = Duration::from_micros(200);

const IDLE: u8 = 0;
const POSTED: u8 = 1;
const TAKEN: u8 = 2;
const DONE: u8 = 3;

/// The helper's part of the current call, lifetime erased: [`share`] does
/// not return before the helper has finished it or can no longer take it.
#[derive(Clone, Copy)]
struct Job(*const (dyn Fn() + Sync));

struct Slot {
    state: AtomicU8,
    sleeping: AtomicBool,
    panicked: AtomicBool,
    /// Written by the caller before POSTED; read by the helper after it took it.
    job: UnsafeCell<Option<Job>>,
}

// SAFETY: `job` is written only while the state is IDLE (by the one caller
// holding `Helper::busy`) and read only by the helper after its
// POSTED -> TAKEN exchange; the job itself is `Sync`.
unsafe impl Sync for Slot {}
unsafe impl Send for Slot {}

struct Helper {
    slot: Arc<Slot>,
    thread: Thread,
    busy: Mutex<()>,
}

thread_local! {
    /// How many [`Alone`] guards this thread holds.
    static ALONE_HERE: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// While it lives, [`share`] on this thread runs the caller's part alone
/// (the thread is one of several working at once).
pub struct Alone(());

impl Alone {
    pub fn enter() -> Alone {
        ALONE_HERE.with(|c| c.set(c.get() + 1));
        Alone(())
    }
}

impl Drop for Alone {
    fn drop(&mut self) {
        ALONE_HERE.with(|c| c.set(c.get() - 1));
    }
}

/// The process's helper and the process it belongs to.
static HELPER: Mutex<Option<(u32, Arc<Helper>)>> = Mutex::new(None);

fn helper() -> Option<Arc<Helper>> {
    let pid = std::process::id();
    let mut guard = HELPER.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((owner, h)) = guard.as_ref() {
        if *owner == pid {
            return Some(h.clone());
        }
        // A child after fork: the parent's helper thread is not here; forget it.
        if let Some(inherited) = guard.take() {
            std::mem::forget(inherited);
        }
    }
    let slot = Arc::new(Slot { state: AtomicU8::new(IDLE), sleeping: AtomicBool::new(false), panicked: AtomicBool::new(false), job: UnsafeCell::new(None) });
    let theirs = slot.clone();
    let handle = std::thread::Builder::new().name("uavsearch-helper".into()).spawn(move || serve(&theirs)).ok()?;
    let h = Arc::new(Helper { slot, thread: handle.thread().clone(), busy: Mutex::new(()) });
    *guard = Some((pid, h.clone()));
    Some(h)
}

/// The helper's loop: spin for a posted job up to [`SPIN`], then sleep until woken.
fn serve(slot: &Slot) {
    loop {
        let mut since = Instant::now();
        let mut n: u32 = 0;
        while slot.state.load(SeqCst) != POSTED {
            std::hint::spin_loop();
            n = n.wrapping_add(1);
            if n.is_multiple_of(64) && since.elapsed() > SPIN {
                slot.sleeping.store(true, SeqCst);
                // Checked again after saying so: a job posted in between is
                // seen here, or its caller sees `sleeping` and unparks.
                if slot.state.load(SeqCst) != POSTED {
                    std::thread::park();
                }
                slot.sleeping.store(false, SeqCst);
                since = Instant::now();
            }
        }
        if slot.state.compare_exchange(POSTED, TAKEN, SeqCst, SeqCst).is_ok() {
            // SAFETY: the caller wrote the job before POSTED and keeps it alive until DONE.
            let job = unsafe { *slot.job.get() };
            if let Some(Job(f)) = job {
                // SAFETY: as above.
                let f = unsafe { &*f };
                if catch_unwind(AssertUnwindSafe(f)).is_err() {
                    slot.panicked.store(true, SeqCst);
                }
            }
            slot.state.store(DONE, SeqCst);
        }
    }
}

/// Runs `mine` on the calling thread while the helper may run `theirs`;
/// returns when both are done (or `theirs` was never started). Returns
/// whether the helper took part. Panics if `theirs` panicked.
pub fn share(mine: impl FnOnce(), theirs: &(dyn Fn() + Sync)) -> bool {
    if ALONE_HERE.with(|c| c.get()) > 0 {
        mine();
        return false;
    }
    let Some(h) = helper() else {
        mine();
        return false;
    };
    // A panic of an earlier call poisoned the lock, but left the slot IDLE.
    let _busy = match h.busy.try_lock() {
        Ok(g) => g,
        Err(std::sync::TryLockError::Poisoned(e)) => e.into_inner(),
        Err(std::sync::TryLockError::WouldBlock) => {
            mine();
            return false;
        }
    };
    let slot = &*h.slot;
    // SAFETY: the state is IDLE (every call leaves it so), so the helper does not read `job`.
    // The lifetime is erased: this function waits below until the helper is done with it.
    let erased: *const (dyn Fn() + Sync + '_) = theirs;
    unsafe { *slot.job.get() = Some(Job(std::mem::transmute::<*const (dyn Fn() + Sync + '_), *const (dyn Fn() + Sync + 'static)>(erased))) };
    slot.state.store(POSTED, SeqCst);
    if slot.sleeping.load(SeqCst) {
        h.thread.unpark();
    }
    // The helper's part may borrow what `mine` sees: wait for it even if `mine` panics.
    let mine = catch_unwind(AssertUnwindSafe(mine));
    let took = slot.state.compare_exchange(POSTED, IDLE, SeqCst, SeqCst).is_err();
    if took {
        while slot.state.load(SeqCst) != DONE {
            std::hint::spin_loop();
        }
        slot.state.store(IDLE, SeqCst);
    }
    // SAFETY: the state is IDLE again: the helper no longer reads `job`.
    unsafe { *slot.job.get() = None };
    if let Err(e) = mine {
        std::panic::resume_unwind(e);
    }
    if slot.panicked.swap(false, SeqCst) {
        panic!("the helper thread's share of the work panicked");
    }
    took
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use std::sync::atomic::AtomicUsize;

    /// Held by the tests that count on the helper being free (the process
    /// has one, and the tests run on many threads).
    pub(crate) static ALONE: Mutex<()> = Mutex::new(());

    pub(crate) fn alone() -> std::sync::MutexGuard<'static, ()> {
        ALONE.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Work shared as the callers do: both parts claim items from one
    /// counter, so the caller's part alone does all that the helper leaves.
    fn count(n: usize, claimed: &AtomicUsize, by: &[AtomicUsize]) {
        loop {
            let i = claimed.fetch_add(1, SeqCst);
            if i >= n {
                return;
            }
            by[i].fetch_add(1, SeqCst);
        }
    }

    #[test]
    fn every_item_is_done_once_whoever_takes_part() {
        let _alone = alone();
        let mut took = 0;
        for _ in 0..200 {
            let (claimed, by): (AtomicUsize, Vec<AtomicUsize>) = (AtomicUsize::new(0), (0..5000).map(|_| AtomicUsize::new(0)).collect());
            let theirs = || count(5000, &claimed, &by);
            took += share(|| count(5000, &claimed, &by), &theirs) as usize;
            assert!(by.iter().all(|b| b.load(SeqCst) == 1));
        }
        assert!(took > 0, "the helper never took part");
    }

    #[test]
    fn a_panic_in_either_part_reaches_the_caller_and_the_helper_goes_on() {
        let _alone = alone();
        let theirs = || panic!("theirs");
        // The helper may not take its part: then the call returns normally.
        let mut seen = false;
        for _ in 0..100 {
            let r = std::panic::catch_unwind(|| share(|| std::thread::sleep(Duration::from_millis(1)), &theirs));
            seen |= r.is_err();
        }
        assert!(seen, "the helper's panic never reached the caller");
        let ok = || ();
        assert!(std::panic::catch_unwind(|| share(|| panic!("mine"), &ok)).is_err());
        // The helper still serves.
        let claimed = AtomicUsize::new(0);
        let by: Vec<AtomicUsize> = (0..100).map(|_| AtomicUsize::new(0)).collect();
        let theirs = || count(100, &claimed, &by);
        share(|| count(100, &claimed, &by), &theirs);
        assert!(by.iter().all(|b| b.load(SeqCst) == 1));
    }

    #[test]
    fn under_alone_the_caller_does_all_of_it() {
        let _alone = alone();
        let (claimed, by): (AtomicUsize, Vec<AtomicUsize>) = (AtomicUsize::new(0), (0..5000).map(|_| AtomicUsize::new(0)).collect());
        let theirs = || count(5000, &claimed, &by);
        for _ in 0..50 {
            let _here = Alone::enter();
            claimed.store(0, SeqCst);
            by.iter().for_each(|b| b.store(0, SeqCst));
            assert!(!share(|| count(5000, &claimed, &by), &theirs));
            assert!(by.iter().all(|b| b.load(SeqCst) == 1));
        }
        // And the lanes of a parallel map are alone.
        let took = crate::threads::map_with_caller(2, (0..8).collect(), |_: i32| share(|| (), &|| ()));
        assert!(took.iter().all(|&t| !t));
    }

    #[test]
    fn callers_on_many_threads_at_once_each_get_their_work_done() {
        let _alone = alone();
        std::thread::scope(|sc| {
            for _ in 0..4 {
                sc.spawn(|| {
                    for _ in 0..100 {
                        let claimed = AtomicUsize::new(0);
                        let by: Vec<AtomicUsize> = (0..500).map(|_| AtomicUsize::new(0)).collect();
                        let theirs = || count(500, &claimed, &by);
                        share(|| count(500, &claimed, &by), &theirs);
                        assert!(by.iter().all(|b| b.load(SeqCst) == 1));
                    }
                });
            }
        });
    }
}
