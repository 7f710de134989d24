//! Eq 10 on two threads (`maps.threads = 2`): the calling thread sums the
//! output rows from the top down, the process's helper thread
//! (`crate::helper`) from the bottom up, each claiming [`CHUNK`] rows at a
//! time from one counter until the two meet. Each side computes the source
//! rows its output rows read (a row next to where they meet may be computed
//! by both) and sums each output row as the one-thread path does
//! ([`super::emit_row`]), so the map is the same bits whichever side summed a
//! row, and if the helper takes no part the caller sums every row.

use std::cell::RefCell;
use std::sync::atomic::{AtomicU64, Ordering::SeqCst};

use super::{emit_row, source_row, FineShape, Forces, RowScratch};

/// Output rows a side claims at a time (1 ran Eq 10 on two threads 1.056x
/// [1.022, 1.092] as fast as 4, and 2 1.009x: 12 alternated runs, Dec 25).
const CHUNK: usize = 1;

/// The output rows not claimed yet, `top..bottom`, in one word (top in the high half).
struct Claims(AtomicU64);

impl Claims {
    fn new(rows: usize) -> Self {
        Claims(AtomicU64::new(rows as u64))
    }

    /// The next `CHUNK` rows from the top (`down`) or the bottom, if any are left.
    fn take(&self, down: bool) -> Option<(usize, usize)> {
        let mut cur = self.0.load(SeqCst);
        loop {
            let (top, bottom) = ((cur >> 32) as usize, (cur & 0xffff_ffff) as usize);
            if top >= bottom {
                return None;
            }
            let (a, b) = if down { (top, (top + CHUNK).min(bottom)) } else { (bottom.saturating_sub(CHUNK).max(top), bottom) };
            let (t, bt) = if down { (b, bottom) } else { (top, a) };
            match self.0.compare_exchange_weak(cur, ((t as u64) << 32) | bt as u64, SeqCst, SeqCst) {
                Ok(_) => return Some((a, b)),
                Err(now) => cur = now,
            }
        }
    }
}

/// The output map as both sides write it: each row by one side only.
#[derive(Clone, Copy)]
struct OutRows {
    ptr: *mut f64,
    cols: usize,
}

// SAFETY: the sides write disjoint rows (each claimed once) and the caller
// reads the map only after both are done (`helper::share`).
unsafe impl Send for OutRows {}
unsafe impl Sync for OutRows {}

impl OutRows {
    /// Output row `rr`, which the calling side has claimed.
    ///
    /// SAFETY: `rr` is below the map's rows and claimed by the caller only.
    #[allow(clippy::mut_from_ref)]
    unsafe fn row(&self, rr: usize) -> &mut [f64] {
        std::slice::from_raw_parts_mut(self.ptr.add(rr * self.cols), self.cols)
    }
}

/// The inputs of one side, shared by both.
struct Side<'a> {
    p: &'a [f64],
    shape: FineShape,
    l_tmax: f64,
    forces: &'a Forces<'a>,
    claims: &'a Claims,
    out: OutRows,
}

/// One side's loop: claim rows from its end (at most `limit` claims: a
/// test's), compute the source rows they read in its direction, sum them.
#[inline(always)]
fn side_body(x: &Side<'_>, down: bool, s: &mut RowScratch, limit: usize) {
    let FineShape { rows, cols, .. } = x.shape;
    s.reset(cols);
    // The next source row to compute, in this side's direction.
    let mut next: i64 = if down { 0 } else { rows as i64 - 1 };
    for (a, b) in std::iter::from_fn(|| x.claims.take(down)).take(limit) {
        for k in 0..b - a {
            let rr = if down { a + k } else { b - 1 - k };
            if down {
                let need = (rr + 1).min(rows - 1) as i64;
                while next <= need {
                    let r = next as usize;
                    source_row(x.p, x.shape, x.l_tmax, x.forces, 0.0, s, r, Some(r + 1));
                    next += 1;
                }
            } else {
                let need = rr.saturating_sub(1) as i64;
                while next >= need {
                    let r = next as usize;
                    source_row(x.p, x.shape, x.l_tmax, x.forces, 0.0, s, r, r.checked_sub(1));
                    next -= 1;
                }
            }
            // SAFETY: rr < rows, claimed by this side alone.
            emit_row(s, rr, rows, cols, unsafe { x.out.row(rr) });
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn side_avx2(x: &Side<'_>, down: bool, s: &mut RowScratch, limit: usize) {
    side_body(x, down, s, limit)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
unsafe fn side_avx512(x: &Side<'_>, down: bool, s: &mut RowScratch, limit: usize) {
    side_body(x, down, s, limit)
}

/// One side on the widest vector build the CPU has (as `predict_rows_on`).
fn side(isa: crate::isa::Isa, x: &Side<'_>, down: bool, s: &mut RowScratch, limit: usize) {
    use crate::isa::Isa;
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `isa::available` has checked the features of each build.
        Isa::Avx512 if crate::isa::available(isa) => unsafe { side_avx512(x, down, s, limit) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above.
        Isa::Avx2 if crate::isa::available(isa) => unsafe { side_avx2(x, down, s, limit) },
        _ => side_body(x, down, s, limit),
    }
}

thread_local! {
    /// The helper thread's scratch rows (the caller brings its own).
    static SCRATCH: RefCell<RowScratch> = RefCell::new(RowScratch::default());
}

/// Eq 10 of the exact field path (no cut-off) on the calling thread and
/// the helper; returns whether the helper took part.
pub(super) fn predict_split(isa: crate::isa::Isa, p: &[f64], shape: FineShape, l_tmax: f64, forces: &Forces<'_>, s: &mut RowScratch, out: &mut [f64]) -> bool {
    assert_eq!(out.len(), shape.rows * shape.cols);
    let claims = Claims::new(shape.rows);
    let x = Side { p, shape, l_tmax, forces, claims: &claims, out: OutRows { ptr: out.as_mut_ptr(), cols: shape.cols } };
    let theirs = || SCRATCH.with(|t| side(isa, &x, false, &mut t.borrow_mut(), usize::MAX));
    crate::helper::share(|| side(isa, &x, true, s, usize::MAX), &theirs)
}

#[cfg(test)]
#[path = "prediction_split_tests.rs"]
mod tests;
