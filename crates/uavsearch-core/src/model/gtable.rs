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
/// Eight points at a time where the CPU has AVX-512, else four (AVX2): the same bits.
#[inline]
pub fn g_rows_in_place(z: &mut [f64], cols: usize) {
    let t = table();
    #[cfg(target_arch = "x86_64")]
    {
        if crate::isa::available(crate::isa::Isa::Avx512) {
            // SAFETY: the features were just detected.
            unsafe { simd::g_rows_avx512(t, z, cols) };
            return;
        }
        if crate::isa::available(crate::isa::Isa::Avx2) {
            // SAFETY: the features were just detected.
            unsafe { simd::g_rows_avx2(t, z, cols) };
            return;
        }
    }
    let _ = cols; // the portable path needs no rows
    for v in z.iter_mut() {
        *v = g_with(t, *v);
    }
}

/// G at the columns `a..b` of each of the five rows of `z` (as
/// [`g_rows_in_place`] lays them out), the others left as they are: each
/// value by the vector evaluation (where the CPU has AVX2; eight lanes at a
/// time where it has AVX-512, the same bits), so as
/// [`g_rows_in_place`] gives it but for the scalar tail of a row of
/// 5 `cols` values that is not a multiple of four (there the two differ by
/// rounding). For the fast physics of Eq 10 (`maps::prediction`).
#[inline]
pub fn g_rows_span(z: &mut [f64], cols: usize, a: usize, b: usize) {
    let t = table();
    assert!(a <= b && b <= cols && z.len() >= 5 * cols);
    #[cfg(target_arch = "x86_64")]
    {
        if crate::isa::available(crate::isa::Isa::Avx512) {
            // SAFETY: the features were just detected.
            unsafe { simd::g_span_avx512(t, z, cols, a, b) };
            return;
        }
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
#[path = "gtable_simd.rs"]
mod simd;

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
    fn the_avx2_and_avx512_spans_give_the_same_bits() {
        #[cfg(target_arch = "x86_64")]
        {
            use crate::isa::{available, Isa};
            if !(available(Isa::Avx2) && available(Isa::Avx512)) {
                return;
            }
            let mut rng = crate::rng::from_seed(7);
            use rand::RngExt;
            let t = table();
            for cols in 1..70 {
                // Points inside and outside the table, at both of its ends and at 0.
                let mut z: Vec<f64> = (0..5 * cols).map(|_| (rng.random::<f64>() - 0.5) * 2.4 * Z_MAX).collect();
                for (k, v) in [Z_MAX, -Z_MAX, 0.0, -0.0].into_iter().enumerate() {
                    z[(k * 7) % (5 * cols)] = v;
                }
                for (a, b) in [(0, cols), (cols / 3, cols), (0, cols / 2), (cols / 4, cols / 4 + cols / 2)] {
                    let (mut x, mut y) = (z.clone(), z.clone());
                    // SAFETY: the features were just checked.
                    unsafe { simd::g_span_avx2(t, &mut x, cols, a, b) };
                    unsafe { simd::g_span_avx512(t, &mut y, cols, a, b) };
                    let bits = |v: &[f64]| v.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&x), bits(&y), "cols = {cols}, {a}..{b}");
                    assert!(x != z || a == b, "the span was evaluated");
                }
            }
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
                    unsafe { simd::g_rows_avx2(t, &mut a, cols) };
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
