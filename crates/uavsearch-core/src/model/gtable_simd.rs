//! The AVX2 and AVX-512 evaluations of G ([`super`]): the same polynomial
//! on the same coefficients, four or eight lanes at a time.

use super::{g_with, Table, STEPS_PER_UNIT, Z_MAX};
use std::arch::x86_64::*;

/// Where four lanes fall in the table: u in [0, 1) within the interval,
/// and the index 6 i of the interval's first coefficient (the low bits of
/// 6 i + 2^52, exact: 6 i < 2^52). The clamp keeps x < N_INTERVALS, so
/// 0 <= i < N_INTERVALS for every lane, inside the table or not.
#[inline(always)]
unsafe fn locate(v: __m256d) -> (__m256d, __m256i) {
    let lo = _mm256_set1_pd(-Z_MAX);
    let hi = _mm256_set1_pd(Z_MAX);
    let top = _mm256_set1_pd(Z_MAX - 1e-9);
    let c = _mm256_min_pd(_mm256_max_pd(v, lo), top);
    let x = _mm256_mul_pd(_mm256_add_pd(c, hi), _mm256_set1_pd(STEPS_PER_UNIT));
    let fl = _mm256_floor_pd(x);
    let u = _mm256_sub_pd(x, fl);
    let magic = _mm256_set1_pd(4_503_599_627_370_496.0);
    let six_i = _mm256_castpd_si256(_mm256_fmadd_pd(fl, _mm256_set1_pd(6.0), magic));
    (u, _mm256_sub_epi64(six_i, _mm256_set1_epi64x(0x4330_0000_0000_0000)))
}

/// G of four lanes from [`locate`]'s u and indices: load the six
/// coefficients, evaluate by Estrin's scheme, then take 0 or z outside.
///
/// The coefficients of the four lanes' intervals are loaded as pairs
/// (a0 a1, a2 a3, a4 a5), two lanes to a register, and interleaved: on
/// this kind of CPU twelve 16-byte loads and six shuffles cost well under
/// the six gathers they replace, and give the same values.
#[inline(always)]
unsafe fn evaluate(base: *const f64, v: __m256d, u: __m256d, at: &[u64]) -> __m256d {
    let below = _mm256_cmp_pd::<_CMP_LE_OQ>(v, _mm256_set1_pd(-Z_MAX));
    let above = _mm256_cmp_pd::<_CMP_GE_OQ>(v, _mm256_set1_pd(Z_MAX));
    // SAFETY: each lane's six coefficients lie inside the table (locate).
    let (c0, c1, c2, c3) = (base.add(at[0] as usize), base.add(at[1] as usize), base.add(at[2] as usize), base.add(at[3] as usize));
    // (a_j a_j+1) of lanes 0 and 2 in one register, of lanes 1 and 3 in another.
    let pair = |j: usize| {
        let l02 = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(_mm_loadu_pd(c0.add(j))), _mm_loadu_pd(c2.add(j)));
        let l13 = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(_mm_loadu_pd(c1.add(j))), _mm_loadu_pd(c3.add(j)));
        (_mm256_unpacklo_pd(l02, l13), _mm256_unpackhi_pd(l02, l13))
    };
    let (a0, a1) = pair(0);
    let (a2, a3) = pair(2);
    let (a4, a5) = pair(4);
    let u2 = _mm256_mul_pd(u, u);
    let p01 = _mm256_fmadd_pd(u, a1, a0);
    let p23 = _mm256_fmadd_pd(u, a3, a2);
    let p45 = _mm256_fmadd_pd(u, a5, a4);
    let g = _mm256_fmadd_pd(u2, _mm256_fmadd_pd(u2, p45, p23), p01);
    _mm256_blendv_pd(_mm256_blendv_pd(g, _mm256_setzero_pd(), below), v, above)
}

/// G of four lanes ([`locate`], then [`evaluate`]).
#[inline(always)]
unsafe fn four(base: *const f64, v: __m256d) -> __m256d {
    let (u, i) = locate(v);
    let at: [u64; 4] = std::mem::transmute(i);
    evaluate(base, v, u, &at)
}

/// Points located at once before any is evaluated.
const CHUNK: usize = 64;

/// G of each point of `z`, four at a time: first every point of a chunk
/// is located, then evaluated, so that the loads of one group do not wait
/// on the arithmetic that locates it. With `skip_outside`, four points
/// all outside the table take 0 or z without the loads. The last (fewer
/// than four) points go through [`four`] one by one: each lane's value
/// depends on that lane alone, so the grouping does not matter.
#[inline(always)]
unsafe fn points(base: *const f64, z: &mut [f64], skip_outside: bool) {
    let lo = _mm256_set1_pd(-Z_MAX);
    let hi = _mm256_set1_pd(Z_MAX);
    let n4 = z.len() / 4 * 4;
    let p = z.as_mut_ptr();
    // Written before they are read (pass one fills what pass two reads);
    // left uninitialised, so that each call does not clear 1 KB.
    let mut us = std::mem::MaybeUninit::<[f64; CHUNK]>::uninit();
    let mut at = std::mem::MaybeUninit::<[u64; CHUNK]>::uninit();
    let (us, at) = (us.as_mut_ptr() as *mut f64, at.as_mut_ptr() as *mut u64);
    let mut k = 0;
    while k < n4 {
        let m = (n4 - k).min(CHUNK);
        for g in (0..m).step_by(4) {
            let (u, i) = locate(_mm256_loadu_pd(p.add(k + g)));
            _mm256_storeu_pd(us.add(g), u);
            _mm256_storeu_si256(at.add(g) as *mut __m256i, i);
        }
        for g in (0..m).step_by(4) {
            let v = _mm256_loadu_pd(p.add(k + g));
            if skip_outside {
                let below = _mm256_cmp_pd::<_CMP_LE_OQ>(v, lo);
                let above = _mm256_cmp_pd::<_CMP_GE_OQ>(v, hi);
                if _mm256_movemask_pd(_mm256_or_pd(below, above)) == 0b1111 {
                    _mm256_storeu_pd(p.add(k + g), _mm256_blendv_pd(_mm256_setzero_pd(), v, above));
                    continue;
                }
            }
            let u = _mm256_loadu_pd(us.add(g));
            // SAFETY: lanes g..g + 4 of the chunk were written by the first pass.
            _mm256_storeu_pd(p.add(k + g), evaluate(base, v, u, std::slice::from_raw_parts(at.add(g), 4)));
        }
        k += m;
    }
    for v in &mut z[n4..] {
        *v = _mm256_cvtsd_f64(four(base, _mm256_set1_pd(*v)));
    }
}

/// Every point of `z`: the vector evaluation up to the last multiple of
/// four, the scalar one ([`g_with`]) after it.
#[target_feature(enable = "avx2,fma")]
pub(super) unsafe fn g_in_place_avx2(t: &Table, z: &mut [f64]) {
    let n4 = z.len() / 4 * 4;
    let (head, tail) = z.split_at_mut(n4);
    points(t.coef.as_ptr() as *const f64, head, true);
    for v in tail {
        *v = g_with(t, *v);
    }
}

/// (a_j a_j+1) of eight lanes' intervals (`c`: each lane's first
/// coefficient), as two vectors of a_j and a_j+1 in lane order: pairs
/// of lanes 0, 2, 4, 6 and of 1, 3, 5, 7 loaded 16 bytes at a time, then
/// interleaved (the AVX2 [`evaluate`]'s loads, twice as wide).
#[inline(always)]
unsafe fn pair8(c: &[*const f64; 8], j: usize) -> (__m512d, __m512d) {
    let even = _mm512_insertf64x2::<3>(
        _mm512_insertf64x2::<2>(
            _mm512_insertf64x2::<1>(_mm512_castpd128_pd512(_mm_loadu_pd(c[0].add(j))), _mm_loadu_pd(c[2].add(j))),
            _mm_loadu_pd(c[4].add(j)),
        ),
        _mm_loadu_pd(c[6].add(j)),
    );
    let odd = _mm512_insertf64x2::<3>(
        _mm512_insertf64x2::<2>(
            _mm512_insertf64x2::<1>(_mm512_castpd128_pd512(_mm_loadu_pd(c[1].add(j))), _mm_loadu_pd(c[3].add(j))),
            _mm_loadu_pd(c[5].add(j)),
        ),
        _mm_loadu_pd(c[7].add(j)),
    );
    (_mm512_unpacklo_pd(even, odd), _mm512_unpackhi_pd(even, odd))
}

/// Where eight lanes fall in the table ([`locate`]'s operations, lane by lane).
#[inline(always)]
unsafe fn locate8(v: __m512d) -> (__m512d, __m512i) {
    let c = _mm512_min_pd(_mm512_max_pd(v, _mm512_set1_pd(-Z_MAX)), _mm512_set1_pd(Z_MAX - 1e-9));
    let x = _mm512_mul_pd(_mm512_add_pd(c, _mm512_set1_pd(Z_MAX)), _mm512_set1_pd(STEPS_PER_UNIT));
    let fl = _mm512_roundscale_pd::<{ _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC }>(x);
    let u = _mm512_sub_pd(x, fl);
    let magic = _mm512_set1_pd(4_503_599_627_370_496.0);
    let six_i = _mm512_castpd_si512(_mm512_fmadd_pd(fl, _mm512_set1_pd(6.0), magic));
    (u, _mm512_sub_epi64(six_i, _mm512_set1_epi64(0x4330_0000_0000_0000)))
}

/// G of eight lanes from [`locate8`]'s u and indices ([`evaluate`]'s
/// operations, lane by lane the same, so the same bits).
#[inline(always)]
unsafe fn evaluate8(base: *const f64, v: __m512d, u: __m512d, at: *const u64) -> __m512d {
    // Eight lanes in one interval (common: cells with a weak force have
    // the same z's intervals side by side): its coefficients broadcast,
    // the same values as the loads below.
    let first = _mm512_set1_epi64(*at as i64);
    let (a0, a1, a2, a3, a4, a5) = if _mm512_cmpeq_epi64_mask(_mm512_loadu_si512(at as *const __m512i), first) == 0xff {
        let c = base.add(*at as usize);
        (
            _mm512_set1_pd(*c),
            _mm512_set1_pd(*c.add(1)),
            _mm512_set1_pd(*c.add(2)),
            _mm512_set1_pd(*c.add(3)),
            _mm512_set1_pd(*c.add(4)),
            _mm512_set1_pd(*c.add(5)),
        )
    } else {
        let c = [
            base.add(*at as usize),
            base.add(*at.add(1) as usize),
            base.add(*at.add(2) as usize),
            base.add(*at.add(3) as usize),
            base.add(*at.add(4) as usize),
            base.add(*at.add(5) as usize),
            base.add(*at.add(6) as usize),
            base.add(*at.add(7) as usize),
        ];
        let (a0, a1) = pair8(&c, 0);
        let (a2, a3) = pair8(&c, 2);
        let (a4, a5) = pair8(&c, 4);
        (a0, a1, a2, a3, a4, a5)
    };
    let u2 = _mm512_mul_pd(u, u);
    let p01 = _mm512_fmadd_pd(u, a1, a0);
    let p23 = _mm512_fmadd_pd(u, a3, a2);
    let p45 = _mm512_fmadd_pd(u, a5, a4);
    let g = _mm512_fmadd_pd(u2, _mm512_fmadd_pd(u2, p45, p23), p01);
    let below = _mm512_cmp_pd_mask::<_CMP_LE_OQ>(v, _mm512_set1_pd(-Z_MAX));
    let above = _mm512_cmp_pd_mask::<_CMP_GE_OQ>(v, _mm512_set1_pd(Z_MAX));
    _mm512_mask_blend_pd(above, _mm512_mask_blend_pd(below, g, _mm512_setzero_pd()), v)
}

/// [`points`] eight at a time (a chunk located before it is evaluated,
/// as there), then the last (fewer than eight) by [`points`].
#[inline(always)]
unsafe fn points8(base: *const f64, z: &mut [f64], skip_outside: bool) {
    let lo = _mm512_set1_pd(-Z_MAX);
    let hi = _mm512_set1_pd(Z_MAX);
    let n8 = z.len() / 8 * 8;
    let p = z.as_mut_ptr();
    // Written before they are read, as in `points`.
    let mut us = std::mem::MaybeUninit::<[f64; CHUNK]>::uninit();
    let mut at = std::mem::MaybeUninit::<[u64; CHUNK]>::uninit();
    let (us, at) = (us.as_mut_ptr() as *mut f64, at.as_mut_ptr() as *mut u64);
    let mut k = 0;
    while k < n8 {
        let m = (n8 - k).min(CHUNK);
        for g in (0..m).step_by(8) {
            let (u, i) = locate8(_mm512_loadu_pd(p.add(k + g)));
            _mm512_storeu_pd(us.add(g), u);
            _mm512_storeu_si512(at.add(g) as *mut __m512i, i);
        }
        for g in (0..m).step_by(8) {
            let v = _mm512_loadu_pd(p.add(k + g));
            if skip_outside {
                let below = _mm512_cmp_pd_mask::<_CMP_LE_OQ>(v, lo);
                let above = _mm512_cmp_pd_mask::<_CMP_GE_OQ>(v, hi);
                if below | above == 0xff {
                    _mm512_storeu_pd(p.add(k + g), _mm512_maskz_mov_pd(above, v));
                    continue;
                }
            }
            // SAFETY: lanes g..g + 8 of the chunk were written by the first pass.
            _mm512_storeu_pd(p.add(k + g), evaluate8(base, v, _mm512_loadu_pd(us.add(g)), at.add(g)));
        }
        k += m;
    }
    points(base, &mut z[n8..], skip_outside);
}

/// [`g_rows_avx2`] eight lanes at a time (AVX-512), bit for bit.
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
pub(super) unsafe fn g_rows_avx512(t: &Table, z: &mut [f64], cols: usize) {
    let base = t.coef.as_ptr() as *const f64;
    let n4 = z.len() / 4 * 4;
    let (head, tail) = z.split_at_mut(n4);
    let mut rest = head;
    for j in 0..5 {
        let take = cols.min(rest.len());
        let (row, more) = rest.split_at_mut(take);
        points8(base, row, !(1..=3).contains(&j));
        rest = more;
    }
    points8(base, rest, true);
    for v in tail {
        *v = g_with(t, *v);
    }
}

/// [`super::g_rows_span`]: the columns `a..b` of each row.
#[target_feature(enable = "avx2,fma")]
pub(super) unsafe fn g_span_avx2(t: &Table, z: &mut [f64], cols: usize, a: usize, b: usize) {
    let base = t.coef.as_ptr() as *const f64;
    for j in 0..5 {
        points(base, &mut z[j * cols + a..j * cols + b], !(1..=3).contains(&j));
    }
}

/// [`g_span_avx2`] eight lanes at a time (AVX-512), bit for bit.
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
pub(super) unsafe fn g_span_avx512(t: &Table, z: &mut [f64], cols: usize, a: usize, b: usize) {
    let base = t.coef.as_ptr() as *const f64;
    for j in 0..5 {
        points8(base, &mut z[j * cols + a..j * cols + b], !(1..=3).contains(&j));
    }
}

/// [`g_in_place_avx2`] with the five rows of `cols` points each taken
/// apart: the middle three without the check for points outside (theirs are inside).
#[target_feature(enable = "avx2,fma")]
pub(super) unsafe fn g_rows_avx2(t: &Table, z: &mut [f64], cols: usize) {
    let base = t.coef.as_ptr() as *const f64;
    let n4 = z.len() / 4 * 4;
    let (head, tail) = z.split_at_mut(n4);
    let mut rest = head;
    for j in 0..5 {
        let take = cols.min(rest.len());
        let (row, more) = rest.split_at_mut(take);
        // A row cut short by the scalar tail keeps whole groups of four.
        points(base, row, !(1..=3).contains(&j));
        rest = more;
    }
    points(base, rest, true);
    for v in tail {
        *v = g_with(t, *v);
    }
}
