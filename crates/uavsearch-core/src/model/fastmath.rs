//! Branch-free elementary functions that the compiler can vectorise, for the
//! hot loop of Eq 5 (tanh of the force). Accurate to a few ulp in the ranges used.

const LN2_HI: f64 = 6.931_471_803_691_238_2e-1;
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
const INV_LN2: f64 = std::f64::consts::LOG2_E;

/// exp(x) for x in [-700, 700], relative error below 1e-15.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    let x = x.clamp(-700.0, 700.0);
    // x = k ln2 + r with |r| <= ln2 / 2 (Cody-Waite, two-part ln2).
    let k = (x * INV_LN2).round();
    let r = (x - k * LN2_HI) - k * LN2_LO;
    // e^r by its Taylor series to degree 12 (remainder below 2e-16).
    let mut p = 1.0 / 479_001_600.0;
    p = p * r + 1.0 / 39_916_800.0;
    p = p * r + 1.0 / 3_628_800.0;
    p = p * r + 1.0 / 362_880.0;
    p = p * r + 1.0 / 40_320.0;
    p = p * r + 1.0 / 5_040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    // 2^k by building the exponent bits. k + 1023 is an integer in [13, 2033]
    // (|x| <= 700), so k + 1023 + 2^52 holds it exactly in its low mantissa
    // bits, and shifting them into the exponent gives the same bits as the
    // integer cast (which AVX2 cannot do four at a time: that cast kept the
    // loops of Eq 5 scalar).
    let biased = (k + 1023.0) + 4_503_599_627_370_496.0;
    let two_k = f64::from_bits(biased.to_bits() << 52);
    p * two_k
}

/// tanh(x) for x >= 0, relative error below 1e-14.
#[inline(always)]
pub fn tanh_pos(x: f64) -> f64 {
    let x2 = x * x;
    let small = x * (1.0 + x2 * (-1.0 / 3.0 + x2 * (2.0 / 15.0 - x2 * (17.0 / 315.0))));
    let e = exp(-2.0 * x.min(19.0));
    let large = (1.0 - e) / (1.0 + e);
    let t = if x < 0.01 { small } else { large };
    if x > 19.0 {
        1.0
    } else {
        t
    }
}

#[inline(always)]
fn lanes(f: impl Fn(usize) -> f64) -> [f64; LANES] {
    let mut out = [0.0; LANES];
    for (i, o) in out.iter_mut().enumerate() {
        *o = f(i);
    }
    out
}

/// Points evaluated together by [`tanh_pos_lanes`].
pub const LANES: usize = 16;

/// [`tanh_pos`] of `LANES` points at once, bit for bit the same values: each
/// step is done for every point before the next, so that four vector chains
/// of the long polynomial run side by side (one point's chain at a time
/// leaves the CPU waiting on each step's latency).
#[inline(always)]
pub fn tanh_pos_lanes(x: &[f64; LANES]) -> [f64; LANES] {
    let small = |x: f64| {
        let x2 = x * x;
        x * (1.0 + x2 * (-1.0 / 3.0 + x2 * (2.0 / 15.0 - x2 * (17.0 / 315.0))))
    };
    if x.iter().all(|&x| x < 0.01) {
        // Far from every UAV the force is weak: tanh_pos takes the series.
        return lanes(|i| small(x[i]));
    }
    // exp(-2 min(x, 19)), as exp().
    let a = lanes(|i| (-2.0 * x[i].min(19.0)).clamp(-700.0, 700.0));
    let k = lanes(|i| (a[i] * INV_LN2).round());
    let r = lanes(|i| (a[i] - k[i] * LN2_HI) - k[i] * LN2_LO);
    let mut p = [1.0 / 479_001_600.0; LANES];
    for c in [
        1.0 / 39_916_800.0,
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
        1.0,
    ] {
        p = lanes(|i| p[i] * r[i] + c);
    }
    let e = lanes(|i| p[i] * f64::from_bits(((k[i] + 1023.0) + 4_503_599_627_370_496.0).to_bits() << 52));
    lanes(|i| {
        let x = x[i];
        let large = (1.0 - e[i]) / (1.0 + e[i]);
        let t = if x < 0.01 { small(x) } else { large };
        if x > 19.0 {
            1.0
        } else {
            t
        }
    })
}

/// `a` if `c`, else `b`, by their bits: no branch, so that a loop of it
/// stays a vector loop (the objective's and the fast physics' selects).
#[inline(always)]
pub fn pick(c: bool, a: f64, b: f64) -> f64 {
    let m = (c as u64).wrapping_neg();
    f64::from_bits((a.to_bits() & m) | (b.to_bits() & !m))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_is_accurate() {
        let mut x = -60.0;
        while x < 40.0 {
            let (a, b) = (exp(x), x.exp());
            assert!((a - b).abs() <= 2e-15 * b, "x = {x}: {a} vs {b}");
            x += 0.0137;
        }
    }

    #[test]
    fn two_to_the_k_is_the_cast_bit_for_bit() {
        // The exponent trick against the integer cast it replaced, over every k |x| <= 700 gives.
        for k in -1010..=1010 {
            let k = k as f64;
            let cast = f64::from_bits(((k as i64 + 1023) as u64) << 52);
            let trick = f64::from_bits(((k + 1023.0) + 4_503_599_627_370_496.0).to_bits() << 52);
            assert_eq!(cast.to_bits(), trick.to_bits(), "k = {k}");
        }
        let mut x = -710.0;
        while x < 710.0 {
            assert!(exp(x) > 0.0 && exp(x).is_finite());
            x += 0.37;
        }
    }

    #[test]
    fn the_lanes_are_tanh_pos_bit_for_bit() {
        let mut xs: Vec<f64> = (0..20000).map(|k| k as f64 * 0.00137).collect();
        xs.extend([0.0, 0.01, 0.01f64.next_down(), 19.0, 19.0f64.next_up(), 1e-300, 1e300, f64::INFINITY, 5e-324]);
        // Whole chunks of weak forces (the series alone).
        xs.extend((0..64).map(|k| k as f64 * 1.5e-4));
        while xs.len() % LANES != 0 {
            xs.push(0.5);
        }
        for chunk in xs.chunks_exact(LANES) {
            let x: [f64; LANES] = chunk.try_into().unwrap();
            let t = tanh_pos_lanes(&x);
            for i in 0..LANES {
                assert_eq!(t[i].to_bits(), tanh_pos(x[i]).to_bits(), "x = {}", x[i]);
            }
        }
    }

    #[test]
    fn tanh_is_accurate() {
        for k in 0..5000 {
            let x = k as f64 * 0.005;
            let (a, b) = (tanh_pos(x), x.tanh());
            assert!((a - b).abs() <= 1e-14 * b.max(1e-300), "x = {x}: {a} vs {b}");
        }
    }
}
