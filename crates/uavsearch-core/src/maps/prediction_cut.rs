//! The opt-in fast physics of Eq 10 (`maps.force_cutoff`, docs/assumptions.md
//! "Fast physics"): the cells of a row whose force is below the cut-off take
//! the stencil of no force; chunks of [`LANES`] cells all cut are not computed.

use super::*;

/// The class of row r for the weights of no force: top, middle or bottom.
#[inline(always)]
pub(super) fn row_class(r: usize, rows: usize) -> usize {
    if r == 0 {
        0
    } else if r + 1 == rows {
        2
    } else {
        1
    }
}

/// The weights of no force of each row class, by the same code as every row
/// (so a cut cell gets the very weights of F = 0).
#[inline(always)]
pub(super) fn still_weights(shape: FineShape, l_tmax: f64, s: &mut RowScratch) {
    let FineShape { rows, cols, cell } = shape;
    let key = (rows, cols, cell.to_bits(), l_tmax.to_bits());
    if s.still_for == Some(key) {
        return;
    }
    s.still_for = Some(key);
    let zeros = vec![0.0; cols];
    for (class, r) in [(0, 0), (1, 1.min(rows - 1)), (2, rows - 1)] {
        s.clear_force();
        row_z(s, cols, cell, l_tmax);
        g_rows_in_place(&mut s.gx, cols);
        g_rows_in_place(&mut s.gy, cols);
        row_weights_span::<true>(&zeros, s, cols, r, rows, &[], 0, cols);
        let (wx, wy) = (s.ring[r % 3].wx.clone(), s.wy.clone());
        s.still[class] = (wx, wy);
        s.ring[r % 3].live = false;
    }
}

/// Fast physics: mark the cells of the row whose |F| is below the cut-off,
/// and the chunks of [`LANES`] columns whose cells are all cut; whether any
/// cell is cut.
#[inline(always)]
pub(super) fn mark_cut(s: &mut RowScratch, cols: usize, cutoff: f64) -> bool {
    let c2 = cutoff * cutoff;
    let RowScratch { fx, fy, cut, dead, .. } = s;
    let mut any = false;
    for c in 0..cols {
        cut[c] = fx[c] * fx[c] + fy[c] * fy[c] < c2;
        any |= cut[c];
    }
    if any {
        for (flags, d) in cut[..cols].chunks(LANES).zip(dead[..cols].chunks_mut(LANES)) {
            let all = flags.iter().all(|&x| x) && !super::tests::every_chunk_computed();
            d.iter_mut().for_each(|v| *v = all);
        }
    }
    any
}


/// The spans of columns `[a, b)` of the row's chunks with a cell not cut, into `spans`.
#[inline(always)]
pub(super) fn live_spans(dead: &[bool], cols: usize, spans: &mut Vec<(usize, usize)>) {
    spans.clear();
    let mut a = 0;
    while a < cols {
        if dead[a] {
            a += LANES;
            continue;
        }
        let mut b = a;
        while b < cols && !dead[b] {
            b = (b + LANES).min(cols);
        }
        spans.push((a, b));
        a = b;
    }
}

/// Fast physics: Eq 5, 8 and 9 for the chunks of the row with a cell not
/// cut (every cell of them, as the exact path computes it; [`apply_cut`]
/// then gives the cut ones the weights of no force). The chunks all cut cost
/// nothing here: each step runs span by span. (Plain
/// loops, no closures: a closure is not compiled with the caller's vector
/// instructions.)
#[inline(always)]
pub(super) fn compute_live(p_row: &[f64], s: &mut RowScratch, shape: FineShape, r: usize, l_tmax: f64) {
    let FineShape { rows, cols, cell } = shape;
    let mut spans = std::mem::take(&mut s.spans);
    live_spans(&s.dead, cols, &mut spans);
    for &(a, b) in &spans {
        row_z_span(s, cols, a, b, cell, l_tmax);
        g_rows_span(&mut s.gx, cols, a, b);
        g_rows_span(&mut s.gy, cols, a, b);
        row_weights_span::<true>(p_row, s, cols, r, rows, &[], a, b);
    }
    s.spans = spans;
}

/// Fast physics: the cut cells of row r take the weights of no force.
#[inline(always)]
pub(super) fn apply_cut(p_row: &[f64], s: &mut RowScratch, cols: usize, r: usize, rows: usize, edges: &[usize]) {
    let RowScratch { cut, still, ring, wy, .. } = s;
    let (swx, swy) = &still[row_class(r, rows)];
    let src = &mut ring[r % 3];
    src.live = true;
    let (cut, p_row) = (&cut[..cols], &p_row[..cols]);
    for k in 0..3 {
        let (wx, sw, wy) = (&mut src.wx[k][1..cols + 1], &mut src.sw[k][1..cols + 1], &mut wy[k][..cols]);
        let (sx, sy) = (&swx[k][1..cols + 1], &swy[k][..cols]);
        for c in 0..cols {
            if cut[c] {
                wx[c] = sx[c];
                wy[c] = sy[c];
                sw[c] = p_row[c] * sy[c];
            }
        }
    }
    for &c in edges {
        for sw in src.sw.iter_mut() {
            sw[c + 1] = 0.0;
        }
    }
}
