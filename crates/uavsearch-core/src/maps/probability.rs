//! The probability map's point updates (Section 3.1, Eq 7, 11-13).

/// Eq 7: P(T_rc) = 1 - prod over the fine cells of the mission cell of (1 - p_mn).
pub fn cell_existence(p: &[f64], fine_rows: usize, fine_cols: usize, gamma_t: usize) -> Vec<f64> {
    let (ny, nx) = (fine_rows / gamma_t, fine_cols / gamma_t);
    let mut out = vec![1.0; ny * nx];
    // Row by row of fine cells, gamma_t of them into each mission cell (the
    // same order of products per cell as existence_of, without divisions).
    for (r, row) in p.chunks_exact(fine_cols).take(ny * gamma_t).enumerate() {
        let cells = &mut out[(r / gamma_t) * nx..(r / gamma_t + 1) * nx];
        if gamma_t == 2 {
            // The paper's gamma_T, with the inner loop unrolled.
            for (o, fine) in cells.iter_mut().zip(row.chunks_exact(2)) {
                *o = *o * (1.0 - fine[0]) * (1.0 - fine[1]);
            }
            continue;
        }
        for (o, fine) in cells.iter_mut().zip(row.chunks_exact(gamma_t)) {
            for &v in fine {
                *o *= 1.0 - v;
            }
        }
    }
    for v in &mut out {
        *v = 1.0 - *v;
    }
    out
}

/// The uncertainty of a map of existence probabilities P(T_rc) (Eq 7): the
/// sum over its cells of the binary entropy
/// `h(p) = -p ln p - (1 - p) ln(1 - p)`, in nats (0 for a cell known empty
/// or known to hold a target). The envs' `reward = "information"` is its drop
/// over a step (docs/assumptions.md).
pub fn existence_entropy(existence: &[f64]) -> f64 {
    let plogp = |p: f64| if p > 0.0 { p * p.ln() } else { 0.0 };
    existence.iter().map(|&p| -plogp(p) - plogp(1.0 - p)).sum()
}

/// P(T_rc) of one mission cell (row, col) (Eq 7).
#[inline]
pub fn existence_of(p: &[f64], fine_cols: usize, gamma_t: usize, row: usize, col: usize) -> f64 {
    let mut miss = 1.0;
    for fr in row * gamma_t..(row + 1) * gamma_t {
        for fc in col * gamma_t..(col + 1) * gamma_t {
            miss *= 1.0 - p[fr * fine_cols + fc];
        }
    }
    1.0 - miss
}

/// Eq 11 (alarm) and Eq 12 (no alarm): the Bayes update of one fine cell.
///
/// The denominators are written as sums of non-negative terms, which equal
/// the paper's `(p^D - p^F) p + p^F` and `1 + (p^F - p^D) p - p^F` exactly in
/// algebra but cannot cancel below zero in floating point. Where a denominator
/// is zero (an observation the model gives zero probability), the prior is kept.
#[inline]
pub fn bayes_update(prior: f64, p_d: f64, p_f: f64, alarm: bool) -> f64 {
    let (num, den) = if alarm {
        // Eq 11
        (p_d * prior, p_d * prior + p_f * (1.0 - prior))
    } else {
        // Eq 12
        ((1.0 - p_d) * prior, (1.0 - p_d) * prior + (1.0 - p_f) * (1.0 - prior))
    };
    if den > 0.0 {
        (num / den).clamp(0.0, 1.0)
    } else {
        prior
    }
}
