//! A fast evaluation of G(z) = z Phi(z) + phi(z), the antiderivative of the
//! normal CDF, for the diffusion stencil (Eq 8).
//!
//! G is tabulated on [-Z, Z] with quintic Hermite interpolation, which uses the
//! exact G, G' = Phi and G'' = phi at the nodes. With spacing h = 1/32 the
//! interpolation error is below |G^(6)| h^6 / 46080 < 3e-14; outside the range
//! G is 0 (z < -Z) or z (z > Z) to within phi(Z) / Z^2 < 3e-14 for Z = 7.25.
//!
//! Z = 7.25 is chosen so that, with no force, the outer two of the five points
//! of each axis (|z| = 6 L_T / L_Tmax >= 7.5) fall outside the table and cost
//! nothing: most cells then need six table look-ups instead of ten.

use super::normal::{cdf, pdf};
use std::sync::OnceLock;

const Z_MAX: f64 = 7.25;
const STEPS_PER_UNIT: f64 = 32.0;
const N_INTERVALS: usize = (2.0 * Z_MAX * STEPS_PER_UNIT) as usize;

/// Polynomial coefficients a0..a5 in u in [0, 1) of each interval.
struct Table {
    coef: Vec<[f64; 6]>,
}

fn exact(z: f64) -> (f64, f64, f64) {
    (z * cdf(z) + pdf(z), cdf(z), pdf(z))
}

fn build() -> Table {
    let h = 1.0 / STEPS_PER_UNIT;
    let coef = (0..N_INTERVALS)
        .map(|i| {
            let z0 = -Z_MAX + i as f64 * h;
            let (f0, d0, s0) = exact(z0);
            let (f1, d1, s1) = exact(z0 + h);
            let df = f1 - f0;
            let (hd0, hd1, hs0, hs1) = (h * d0, h * d1, h * h * s0, h * h * s1);
            [
                f0,
                hd0,
                0.5 * hs0,
                10.0 * df - 6.0 * hd0 - 4.0 * hd1 - 1.5 * hs0 + 0.5 * hs1,
                -15.0 * df + 8.0 * hd0 + 7.0 * hd1 + 1.5 * hs0 - hs1,
                6.0 * df - 3.0 * hd0 - 3.0 * hd1 - 0.5 * hs0 + 0.5 * hs1,
            ]
        })
        .collect();
    Table { coef }
}

fn table() -> &'static Table {
    static T: OnceLock<Table> = OnceLock::new();
    T.get_or_init(build)
}

/// G(z) = z Phi(z) + phi(z), to within 3e-14.
#[inline]
pub fn g_fast(z: f64) -> f64 {
    g_with(table(), z)
}

#[inline(always)]
fn g_with(t: &Table, z: f64) -> f64 {
    if z <= -Z_MAX {
        return 0.0;
    }
    if z >= Z_MAX {
        return z;
    }
    let x = (z + Z_MAX) * STEPS_PER_UNIT;
    // SAFETY: -Z_MAX < z < Z_MAX, so 0 <= x < N_INTERVALS and the cast is exact.
    let i = unsafe { x.to_int_unchecked::<usize>() }.min(N_INTERVALS - 1);
    let u = x - i as f64;
    // SAFETY: i < N_INTERVALS = t.coef.len().
    let a = unsafe { t.coef.get_unchecked(i) };
    // Estrin's scheme: shorter dependency chains than Horner.
    let u2 = u * u;
    (a[0] + u * a[1]) + u2 * ((a[2] + u * a[3]) + u2 * (a[4] + u * a[5]))
}

/// G at every z of a slice, in place. Uses AVX2 gathers where the CPU has them;
/// both paths evaluate the same polynomial and agree to rounding.
#[inline]
pub fn g_in_place(z: &mut [f64]) {
    let t = table();
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the features were just detected.
            unsafe { simd::g_in_place_avx2(t, z) };
            return;
        }
    }
    for v in z.iter_mut() {
        *v = g_with(t, *v);
    }
}

/// [`g_in_place`] on the five rows of Eq 8's points of a row of cells
/// (`z[j * cols + c]`, j = 0..5), bit for bit: the same value at every index
/// (the vector evaluation below the last multiple of four, the scalar one
/// above it), but the middle rows (j = 1, 2, 3), whose points lie inside the
/// table almost always, without the branch that skips four points outside it.
#[inline]
pub fn g_rows_in_place(z: &mut [f64], cols: usize) {
    g_rows_except(z, cols, None)
}

/// [`g_rows_in_place`], except that with `skip`, four columns in a row all
/// marked in it may be left as they are. Eight points at a time where the
/// CPU has AVX-512 (without `skip`), else four (AVX2): the same bits.
#[inline]
pub fn g_rows_except(z: &mut [f64], cols: usize, skip: Option<&[bool]>) {
    let t = table();
    #[cfg(target_arch = "x86_64")]
    {
        if skip.is_none() && crate::isa::available(crate::isa::Isa::Avx512) {
            // SAFETY: the features were just detected.
            unsafe { simd::g_rows_avx512(t, z, cols) };
            return;
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the features were just detected.
            unsafe { simd::g_rows_avx2(t, z, cols, skip) };
            return;
        }
    }
    let _ = (cols, skip); // skipping is only a saving
    for v in z.iter_mut() {
        *v = g_with(t, *v);
    }
}

/// G at the columns `a..b` of each of the five rows of `z` (as
/// [`g_rows_in_place`] lays them out), the others left as they are: each
/// value by the vector evaluation (where the CPU has AVX2), so as
/// [`g_rows_in_place`] gives it but for the scalar tail of a row of
/// 5 `cols` values that is not a multiple of four (there the two differ by
/// rounding). For the fast physics of Eq 10 (`maps::prediction`).
#[inline]
pub fn g_rows_span(z: &mut [f64], cols: usize, a: usize, b: usize) {
    let t = table();
    assert!(a <= b && b <= cols && z.len() >= 5 * cols);
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the features were just detected.
            unsafe { simd::g_span_avx2(t, z, cols, a, b) };
            return;
        }
    }
    for j in 0..5 {
        for v in &mut z[j * cols + a..j * cols + b] {
            *v = g_with(t, *v);
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod simd {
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
    unsafe fn points(base: *const f64, z: &mut [f64], skip_outside: bool, skip: Option<&[bool]>) {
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
                if skip.is_some_and(|s| s[k + g..k + g + 4].iter().all(|&x| x)) {
                    continue;
                }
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
        points(t.coef.as_ptr() as *const f64, head, true, None);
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
        points(base, &mut z[n8..], skip_outside, None);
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
            points(base, &mut z[j * cols + a..j * cols + b], !(1..=3).contains(&j), None);
        }
    }

    /// [`g_in_place_avx2`] with the five rows of `cols` points each taken
    /// apart: the middle three without the skip (their points are inside).
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn g_rows_avx2(t: &Table, z: &mut [f64], cols: usize, skip: Option<&[bool]>) {
        let base = t.coef.as_ptr() as *const f64;
        let n4 = z.len() / 4 * 4;
        let (head, tail) = z.split_at_mut(n4);
        let mut rest = head;
        for j in 0..5 {
            let take = cols.min(rest.len());
            let (row, more) = rest.split_at_mut(take);
            // A row cut short by the scalar tail keeps whole groups of four.
            points(base, row, !(1..=3).contains(&j), skip.map(|s| &s[..take]));
            rest = more;
        }
        points(base, rest, true, None);
        for v in tail {
            *v = g_with(t, *v);
        }
    }
}

/// G as it was computed at 8f46c54 (AVX2 gathers), for the oracle of
/// `maps::prediction_reference`.
#[cfg(test)]
pub(crate) mod reference {
    use super::{build, g_with, Table, N_INTERVALS, STEPS_PER_UNIT, Z_MAX};
    use std::sync::OnceLock;

    fn table() -> &'static Table {
        static T: OnceLock<Table> = OnceLock::new();
        T.get_or_init(build)
    }

    pub fn g_in_place(z: &mut [f64]) {
        let t = table();
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
                // SAFETY: the features were just detected.
                unsafe { g_in_place_avx2(t, z) };
                return;
            }
        }
        for v in z.iter_mut() {
            *v = g_with(t, *v);
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn g_in_place_avx2(t: &Table, z: &mut [f64]) {
        use std::arch::x86_64::*;
        let base = t.coef.as_ptr() as *const f64;
        let lo = _mm256_set1_pd(-Z_MAX);
        let hi = _mm256_set1_pd(Z_MAX);
        let top = _mm256_set1_pd(Z_MAX - 1e-9);
        let steps = _mm256_set1_pd(STEPS_PER_UNIT);
        let six = _mm_set1_epi32(6);
        let last = _mm_set1_epi32((N_INTERVALS - 1) as i32);
        let zero = _mm256_setzero_pd();
        let n4 = z.len() / 4 * 4;
        let p = z.as_mut_ptr();
        let mut k = 0;
        while k < n4 {
            let v = _mm256_loadu_pd(p.add(k));
            let below = _mm256_cmp_pd::<_CMP_LE_OQ>(v, lo);
            let above = _mm256_cmp_pd::<_CMP_GE_OQ>(v, hi);
            if _mm256_movemask_pd(_mm256_or_pd(below, above)) == 0b1111 {
                _mm256_storeu_pd(p.add(k), _mm256_blendv_pd(zero, v, above));
                k += 4;
                continue;
            }
            let c = _mm256_min_pd(_mm256_max_pd(v, lo), top);
            let x = _mm256_mul_pd(_mm256_add_pd(c, hi), steps);
            let fl = _mm256_floor_pd(x);
            let u = _mm256_sub_pd(x, fl);
            let i = _mm_mullo_epi32(_mm_min_epi32(_mm256_cvttpd_epi32(fl), last), six);
            let a0 = _mm256_i32gather_pd::<8>(base, i);
            let a1 = _mm256_i32gather_pd::<8>(base.add(1), i);
            let a2 = _mm256_i32gather_pd::<8>(base.add(2), i);
            let a3 = _mm256_i32gather_pd::<8>(base.add(3), i);
            let a4 = _mm256_i32gather_pd::<8>(base.add(4), i);
            let a5 = _mm256_i32gather_pd::<8>(base.add(5), i);
            let u2 = _mm256_mul_pd(u, u);
            let p01 = _mm256_fmadd_pd(u, a1, a0);
            let p23 = _mm256_fmadd_pd(u, a3, a2);
            let p45 = _mm256_fmadd_pd(u, a5, a4);
            let g = _mm256_fmadd_pd(u2, _mm256_fmadd_pd(u2, p45, p23), p01);
            let r = _mm256_blendv_pd(_mm256_blendv_pd(g, zero, below), v, above);
            _mm256_storeu_pd(p.add(k), r);
            k += 4;
        }
        for v in &mut z[n4..] {
            *v = g_with(t, *v);
        }
    }
}

/// The unnormalised 1-D weights of offsets -1, 0, +1 of Eq 8, scaled by L / sigma
/// (a common factor that the normalisation of Eq 9 removes). `inv_sigma` is
/// 1 / sigma, or 0 when sigma = 0.
#[inline(always)]
pub fn axis_second_differences(shift: f64, inv_sigma: f64, cell: f64) -> [f64; 3] {
    let z = |j: f64| (j * cell - shift) * inv_sigma;
    let g: [f64; 5] = if inv_sigma > 0.0 {
        let t = table();
        [g_with(t, z(-2.0)), g_with(t, z(-1.0)), g_with(t, z(0.0)), g_with(t, z(1.0)), g_with(t, z(2.0))]
    } else {
        let y = |j: f64| (j * cell - shift).max(0.0);
        [y(-2.0), y(-1.0), y(0.0), y(1.0), y(2.0)]
    };
    [g[2] - 2.0 * g[1] + g[0], g[3] - 2.0 * g[2] + g[1], g[4] - 2.0 * g[3] + g[2]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_loads_give_the_gathers_bits() {
        // Every interval, its ends and points between, the outside and the
        // scalar tail (lengths not a multiple of 4), against the gathers of 8f46c54.
        let mut z: Vec<f64> = Vec::new();
        let mut x = -7.6;
        while x < 7.6 {
            z.push(x);
            x += 1.0 / 97.0;
        }
        for i in 0..=N_INTERVALS {
            let z0 = -Z_MAX + i as f64 / STEPS_PER_UNIT;
            z.extend([z0, z0.next_up(), z0.next_down(), z0 + 0.5 / STEPS_PER_UNIT]);
        }
        z.extend([f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0, 1e300, -1e300, Z_MAX, -Z_MAX]);
        for len in [z.len(), z.len() - 1, z.len() - 2, z.len() - 3] {
            let (mut a, mut b) = (z[..len].to_vec(), z[..len].to_vec());
            g_in_place(&mut a);
            reference::g_in_place(&mut b);
            for (k, (x, y)) in a.iter().zip(&b).enumerate() {
                assert_eq!(x.to_bits(), y.to_bits(), "z = {}", z[k]);
            }
        }
    }

    #[test]
    fn the_rows_give_the_gathers_bits() {
        let mut rng = crate::rng::from_seed(5);
        use rand::RngExt;
        for cols in 1..40 {
            let z: Vec<f64> = (0..5 * cols).map(|_| (rng.random::<f64>() - 0.5) * 18.0).collect();
            let (mut a, mut b) = (z.clone(), z.clone());
            g_rows_in_place(&mut a, cols);
            reference::g_in_place(&mut b);
            assert_eq!(a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), b.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), "cols = {cols}");
        }
    }

    #[test]
    fn the_avx2_and_avx512_rows_give_the_same_bits() {
        // Each build this CPU runs, called directly (g_rows_in_place takes the widest).
        #[cfg(target_arch = "x86_64")]
        {
            use crate::isa::{available, Isa};
            let mut rng = crate::rng::from_seed(6);
            use rand::RngExt;
            let t = table();
            for cols in 1..45 {
                // Random points, and (every other case) runs in one interval
                // each, as weak forces give them (the broadcast path).
                let mut z: Vec<f64> = if cols % 2 == 0 {
                    (0..5 * cols).map(|_| (rng.random::<f64>() - 0.5) * 18.0).collect()
                } else {
                    // Runs of 32 points in one interval (so every chunk of eight inside one is).
                    let run = |k: usize| -Z_MAX + ((k / 32 * 37) % N_INTERVALS) as f64 / STEPS_PER_UNIT + (k % 32) as f64 * 3e-4;
                    (0..5 * cols).map(|k| if k % 96 < 64 { run(k) } else { -3.75 - 1e-3 * (k % 32) as f64 / 32.0 }).collect()
                };
                z.extend([Z_MAX, -Z_MAX, 0.0, -0.0]);
                let mut want = z.clone();
                reference::g_in_place(&mut want);
                let want: Vec<u64> = want.iter().map(|v| v.to_bits()).collect();
                if available(Isa::Avx2) {
                    let mut a = z.clone();
                    // SAFETY: the features were just checked.
                    unsafe { simd::g_rows_avx2(t, &mut a, cols, None) };
                    assert_eq!(a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), want, "AVX2, cols = {cols}");
                }
                if available(Isa::Avx512) {
                    let mut a = z.clone();
                    // SAFETY: as above.
                    unsafe { simd::g_rows_avx512(t, &mut a, cols) };
                    assert_eq!(a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), want, "AVX-512, cols = {cols}");
                }
            }
        }
    }

    #[test]
    fn matches_exact_everywhere() {
        let mut worst: f64 = 0.0;
        let mut z = -12.0;
        while z < 12.0 {
            let e = z * cdf(z) + pdf(z);
            worst = worst.max((g_fast(z) - e).abs());
            z += 0.001_37;
        }
        assert!(worst < 5e-14, "worst error {worst:e}");
    }
}
