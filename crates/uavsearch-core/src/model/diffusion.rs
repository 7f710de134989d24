//! The probability diffusion coefficients Phi of one source cell (Eq 8, 9).
//!
//! The source cell's mass is spread uniformly over the cell and moved by the
//! Gauss-Markov step N(shift, sigma^2 I) (Eq 4, 5). Because the two axes are
//! independent, the 3 x 3 stencil is the outer product of two 1-D weight
//! vectors, each integrated in closed form:
//!
//! P(dx) = [g((dx+1)L - s) - 2 g(dx L - s) + g((dx-1)L - s)] / L,
//!
//! with `g = normal::cdf_integral`, so the three offsets of one axis need five
//! evaluations of `g`. Eq 9 then renormalises over the neighbourhood.

use super::normal::cdf_integral;

/// The unnormalised 1-D weights of offsets -1, 0, +1 (Eq 8 along one axis).
#[inline]
pub fn axis_weights(shift: f64, sigma: f64, cell: f64) -> [f64; 3] {
    let g: [f64; 5] = std::array::from_fn(|j| cdf_integral((j as f64 - 2.0) * cell - shift, sigma));
    let inv = 1.0 / cell;
    [
        (g[2] - 2.0 * g[1] + g[0]) * inv,
        (g[3] - 2.0 * g[2] + g[1]) * inv,
        (g[4] - 2.0 * g[3] + g[2]) * inv,
    ]
}

/// Relative size below which an axis weight is the rounding of the second
/// difference of `g`, not mass: the three g values of a weight reach 3 L_T
/// (times 1 / sigma in the fast path), so a weight that is zero in exact
/// arithmetic comes out as up to about 1e-15 of the axis's total. Such noise
/// must not be renormalised into mass (Eq 9) where every true weight inside
/// the map is zero (a saturated step of exactly L_T out of the map). Weights
/// are cut below 1e-14 of the total, within the documented 1e-13 error.
pub const NOISE: f64 = 1e-14;

/// Normalise weights over the offsets whose flag is set (Eq 9, and the border rule).
#[inline]
pub fn normalise(w: [f64; 3], inside: [bool; 3]) -> [f64; 3] {
    let mut out = [0.0; 3];
    let mut sum = 0.0;
    let cut = NOISE * w.iter().map(|v| v.max(0.0)).sum::<f64>();
    for k in 0..3 {
        if inside[k] && w[k] > cut {
            out[k] = w[k];
            sum += out[k];
        }
    }
    if sum > 0.0 {
        for v in &mut out {
            *v /= sum;
        }
    } else {
        // All weight fell outside: keep the mass in place. Reachable on a
        // one-cell-wide grid, or at the border when a saturated step of exactly
        // L_Tmax = L_T points out of the map; keeping the mass is the limit of
        // shorter steps (and what reflection at the border gives).
        out = [0.0, 1.0, 0.0];
    }
    out
}

/// Eq 8-9: the full 3 x 3 stencil, entry [dy + 1][dx + 1], renormalised to 1.
pub fn stencil(shift: [f64; 2], sigma: f64, cell: f64) -> [[f64; 3]; 3] {
    let wx = normalise(axis_weights(shift[0], sigma, cell), [true; 3]);
    let wy = normalise(axis_weights(shift[1], sigma, cell), [true; 3]);
    std::array::from_fn(|r| std::array::from_fn(|c| wy[r] * wx[c]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_shift_is_symmetric_and_sums_to_one() {
        let s = stencil([0.0, 0.0], 40.0 / 3.0, 50.0);
        let sum: f64 = s.iter().flatten().sum();
        assert!((sum - 1.0).abs() < 1e-15);
        assert!((s[0][0] - s[2][2]).abs() < 1e-15);
        assert!(s[1][1] > 0.5);
    }

    #[test]
    fn zero_sigma_is_overlap() {
        // Uniform cell shifted by a quarter cell: 3/4 stays, 1/4 moves right.
        let w = axis_weights(12.5, 0.0, 50.0);
        assert!((w[0]).abs() < 1e-15 && (w[1] - 0.75).abs() < 1e-15 && (w[2] - 0.25).abs() < 1e-15);
        let v = axis_weights(12.5, 1e-9, 50.0);
        assert!((v[1] - 0.75).abs() < 1e-9);
    }
}
