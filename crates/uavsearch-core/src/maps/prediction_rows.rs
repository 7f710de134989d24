//! Eq 10 for some output rows only: where the caller reads the predicted
//! map in a few rows alone (the last step of a rollout, whose map only the
//! UAVs' windows read; greedy search's one step). Each output row needs the
//! source rows above, at and below it; those are computed by the one-thread
//! code ([`super::source_row`]) and each row is summed by it
//! ([`super::emit_row`]), so the rows are the same bits as in the whole map.

use super::{emit_row, source_row, FineShape, Forces, RowScratch};

/// The output rows `ranges` (half-open, ascending, disjoint) of Eq 10; the
/// map's other rows are left as they were.
pub(super) fn predict_ranges(p: &[f64], shape: FineShape, l_tmax: f64, forces: &Forces<'_>, ranges: &[(usize, usize)], s: &mut RowScratch, out: &mut [f64]) {
    let FineShape { rows, cols, .. } = shape;
    s.reset(cols);
    // The next source row to compute; rows before it are in the ring (the last three).
    let mut next = 0usize;
    for &(a, b) in ranges {
        let (a, b) = (a.min(rows), b.min(rows));
        if a >= b {
            continue;
        }
        // A gap of more than two rows since the last range: start the ring again.
        let first = a.saturating_sub(1);
        if first > next {
            s.reset(cols);
            next = first;
        }
        for rr in a..b {
            let need = (rr + 1).min(rows - 1);
            while next <= need {
                source_row(p, shape, l_tmax, forces, 0.0, s, next, Some(next + 1));
                next += 1;
            }
            emit_row(s, rr, rows, cols, &mut out[rr * cols..(rr + 1) * cols]);
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn ranges_avx2(p: &[f64], shape: FineShape, l_tmax: f64, forces: &Forces<'_>, ranges: &[(usize, usize)], s: &mut RowScratch, out: &mut [f64]) {
    predict_ranges(p, shape, l_tmax, forces, ranges, s, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
unsafe fn ranges_avx512(p: &[f64], shape: FineShape, l_tmax: f64, forces: &Forces<'_>, ranges: &[(usize, usize)], s: &mut RowScratch, out: &mut [f64]) {
    predict_ranges(p, shape, l_tmax, forces, ranges, s, out)
}

/// [`predict_ranges`] on the widest vector build the CPU has.
#[allow(clippy::too_many_arguments)]
pub(super) fn predict_ranges_on(isa: crate::isa::Isa, p: &[f64], shape: FineShape, l_tmax: f64, forces: &Forces<'_>, ranges: &[(usize, usize)], s: &mut RowScratch, out: &mut [f64]) {
    use crate::isa::Isa;
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `isa::available` has checked the features of each build.
        Isa::Avx512 if crate::isa::available(isa) => unsafe { ranges_avx512(p, shape, l_tmax, forces, ranges, s, out) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above.
        Isa::Avx2 if crate::isa::available(isa) => unsafe { ranges_avx2(p, shape, l_tmax, forces, ranges, s, out) },
        _ => predict_ranges(p, shape, l_tmax, forces, ranges, s, out),
    }
}
