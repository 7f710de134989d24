//! The AVX2 form of a window cell's factors: the lanes of one vector hold
//! Eq 20's, Eq 22's and (k != 1) the odds' denominator product, each formed
//! with the operations of [`super::cell_products`] in the same order (a product
//! starts at its first factor: 1 x f is f exactly; `o k` is `k o`, `1 + a`
//! is `a + 1`, and `a 1` is `a`, exactly), so the values are its bit for bit.

use std::arch::x86_64::*;

/// Prefetch the cache line at `p` into every level.
#[inline(always)]
pub(super) unsafe fn prefetch(p: *const f64) {
    _mm_prefetch::<_MM_HINT_T0>(p as *const i8);
}

/// The running products (e, h, r) of Eq 20, 22 and 23 over a window, in lanes 0-2.
#[derive(Clone, Copy)]
pub(super) struct Acc(__m256d);

impl Acc {
    #[inline(always)]
    pub(super) unsafe fn ones() -> Self {
        Acc(_mm256_set1_pd(1.0))
    }

    #[inline(always)]
    pub(super) unsafe fn mul(&mut self, f: __m256d) {
        self.0 = _mm256_mul_pd(self.0, f);
    }

    #[inline(always)]
    pub(super) unsafe fn get(self) -> (f64, f64, f64) {
        let mut out = [0.0; 4];
        _mm256_storeu_pd(out.as_mut_ptr(), self.0);
        (out[0], out[1], out[2])
    }
}

/// [ce, ch, rf, 1] for a window cell: [`super::cell_products`] of its
/// packed values (odds factor `k`, p^D, chi^-) and Eq 23's factor `rf`.
#[inline(always)]
pub(super) unsafe fn window_cell<const G: usize>(cell: &[f64], k: f64, p_d: f64, x: f64, rf: f64) -> __m256d {
    let g = if G > 0 { G } else { cell.len() / 2 };
    let (values, odds) = (&cell[..g], &cell[g..2 * g]);
    let one = _mm256_set1_pd(1.0);
    let tail = _mm256_set_pd(1.0, rf, 0.0, 0.0);
    if k == 1.0 {
        // 1 - v p^D (Eq 20) and 1 - v (1 - chi) (Eq 22).
        let m = _mm256_set_pd(0.0, 0.0, 1.0 - x, p_d);
        let f = |v: &f64| _mm256_sub_pd(one, _mm256_mul_pd(_mm256_broadcast_sd(v), m));
        let mut p = f(&values[0]);
        for v in &values[1..] {
            p = _mm256_mul_pd(p, f(v));
        }
        return _mm256_blend_pd::<0b1100>(p, tail);
    }
    // 1 + K O (1 - p^D), 1 + K O chi and 1 + K O.
    let (kv, m) = (_mm256_set1_pd(k), _mm256_set_pd(1.0, 1.0, x, 1.0 - p_d));
    let f = |o: &f64| _mm256_add_pd(one, _mm256_mul_pd(_mm256_mul_pd(_mm256_broadcast_sd(o), kv), m));
    let mut p = f(&odds[0]);
    for o in &odds[1..] {
        p = _mm256_mul_pd(p, f(o));
    }
    let den = _mm_cvtsd_f64(_mm256_extractf128_pd::<1>(p));
    if den.is_finite() {
        let inv = 1.0 / den;
        return _mm256_blend_pd::<0b1100>(_mm256_mul_pd(p, _mm256_set1_pd(inv)), tail);
    }
    let (ce, ch) = super::cell_products::<G>(cell, k, p_d, x);
    _mm256_set_pd(1.0, rf, ch, ce)
}
