//! The opt-in fast physics of Eq 10 (`maps.force_cutoff`, docs/assumptions.md
//! "Fast physics"): the cells of a row whose force is below the cut-off take
//! the stencil of no force; chunks of [`CHUNK`] cells all cut are not computed.

use super::*;
use crate::model::fastmath::pick;

/// Columns per chunk that is skipped when all its cells are cut.
const CHUNK: usize = 8;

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
/// and the chunks of [`CHUNK`] columns whose cells are all cut; whether any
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
        for (flags, d) in cut[..cols].chunks(CHUNK).zip(dead[..cols].chunks_mut(CHUNK)) {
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
            a += CHUNK;
            continue;
        }
        let mut b = a;
        while b < cols && !dead[b] {
            b = (b + CHUNK).min(cols);
        }
        spans.push((a, b));
        a = b;
    }
}

/// Fast physics, source row `r`: Eq 5, 8 and 9 for the chunks of the row
/// with a cell not cut (every cell of them, as the exact path computes it,
/// but that a cut one then takes the weights of no force of its row), and
/// those weights for the chunks all cut, which cost nothing else: each step
/// runs span by span. (Plain loops, no closures: a closure is not compiled
/// with the caller's vector instructions.)
#[inline(always)]
pub(super) fn compute_cut(p_row: &[f64], s: &mut RowScratch, shape: FineShape, r: usize, l_tmax: f64, edges: &[usize]) {
    let FineShape { rows, cols, cell } = shape;
    let mut spans = std::mem::take(&mut s.spans);
    live_spans(&s.dead, cols, &mut spans);
    // The y weights are kept only where masked edges read them.
    let wy = !edges.is_empty();
    let mut done = 0;
    for &(a, b) in &spans {
        still_span(p_row, s, cols, r, rows, wy, done, a);
        row_z_span(s, cols, a, b, cell, l_tmax);
        g_rows_span(&mut s.gx, cols, a, b);
        g_rows_span(&mut s.gy, cols, a, b);
        if wy {
            row_weights_bare::<true>(p_row, s, cols, r, rows, a, b);
        } else {
            row_weights_bare::<false>(p_row, s, cols, r, rows, a, b);
        }
        cut_span(p_row, s, r, rows, wy, a, b);
        done = b;
    }
    still_span(p_row, s, cols, r, rows, wy, done, cols);
    s.spans = spans;
    let src = &mut s.ring[r % 3];
    src.live = true;
    src.clear_edges(edges);
}

/// Fast physics: the columns `a..b` of row r (all cut) take the weights of no force.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn still_span(p_row: &[f64], s: &mut RowScratch, cols: usize, r: usize, rows: usize, keep_wy: bool, a: usize, b: usize) {
    if a >= b {
        return;
    }
    let RowScratch { still, ring, wy, .. } = s;
    let (swx, swy) = &still[row_class(r, rows)];
    let src = &mut ring[r % 3];
    let p_row = &p_row[..cols];
    for k in 0..3 {
        let (wx, sw) = (&mut src.wx[k][1..cols + 1], &mut src.sw[k][1..cols + 1]);
        let (sx, sy) = (&swx[k][1..cols + 1], &swy[k][..cols]);
        wx[a..b].copy_from_slice(&sx[a..b]);
        for c in a..b {
            sw[c] = p_row[c] * sy[c];
        }
        if keep_wy {
            wy[k][a..b].copy_from_slice(&sy[a..b]);
        }
    }
}

/// Fast physics: the cut cells of the columns `a..b` of row r (computed as
/// if not cut) take the weights of no force. Selects, not stores under a
/// condition: the masked stores those compile to are slow on this kind of CPU.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn cut_span(p_row: &[f64], s: &mut RowScratch, r: usize, rows: usize, keep_wy: bool, a: usize, b: usize) {
    let RowScratch { cut, still, ring, wy, .. } = s;
    let (swx, swy) = &still[row_class(r, rows)];
    let src = &mut ring[r % 3];
    let (cut, p_row) = (&cut[a..b], &p_row[a..b]);
    for k in 0..3 {
        let (wx, sw) = (&mut src.wx[k][1 + a..1 + b], &mut src.sw[k][1 + a..1 + b]);
        let (sx, sy) = (&swx[k][1 + a..1 + b], &swy[k][a..b]);
        for ((((wx, sw), (&sx, &sy)), &m), &p) in wx.iter_mut().zip(sw.iter_mut()).zip(sx.iter().zip(sy)).zip(cut).zip(p_row) {
            *wx = pick(m, sx, *wx);
            *sw = pick(m, p * sy, *sw);
        }
        if keep_wy {
            for ((wy, &sy), &m) in wy[k][a..b].iter_mut().zip(sy).zip(cut) {
                *wy = pick(m, sy, *wy);
            }
        }
    }
}
