//! Eq 9-10 at the edge of a mask (`grid::mask`): the sources whose stencil
//! reaches a masked cell, renormalised over their free neighbours and spread
//! one by one after the separable terms of their row (see `maps::prediction`).

use super::{Mask, RowScratch, SourceRow};

/// A masked-edge source's share of Eq 10 ([`edge_terms`]).
#[derive(Clone, Copy, Debug)]
pub(super) enum EdgeTerm {
    /// Its mass `p Phi` on the stencil cells, `[dy * 3 + dx]`, and which
    /// cells take any (bit dy * 3 + dx).
    Spread { col: usize, mass: [f64; 9], takes: u16 },
    /// Every stencil cell is masked: the mass stays in place.
    Keep { col: usize, p: f64 },
}

/// Eq 9-10 for the sources of row `r` whose stencil reaches a masked cell:
/// the axis weights of [`super::row_weights`] (already 0 outside the map), times 0
/// on masked cells, renormalised to 1 over the free cells; a source whose
/// every stencil cell is masked keeps its mass in place.
pub(super) fn edge_terms(p_row: &[f64], r: usize, s: &mut RowScratch, mask: &Mask, edges: &[usize]) {
    let RowScratch { wy, ring, .. } = s;
    let src = &mut ring[r % 3];
    src.edges.clear();
    for &c in edges {
        let p = p_row[c];
        if p == 0.0 {
            continue;
        }
        let mut w = [[0.0; 3]; 3];
        let mut total = 0.0;
        for (dy, wr) in w.iter_mut().enumerate() {
            for (dx, v) in wr.iter_mut().enumerate() {
                if mask.fine_free(r as i64 + dy as i64 - 1, c as i64 + dx as i64 - 1) {
                    *v = wy[dy][c] * src.wx[dx][c + 1];
                    total += *v;
                }
            }
        }
        if !(total > 0.0) {
            src.edges.push(EdgeTerm::Keep { col: c, p });
            continue;
        }
        let k = p / total;
        let (mut mass, mut takes) = ([0.0; 9], 0u16);
        for (dy, wr) in w.iter().enumerate() {
            for (dx, &v) in wr.iter().enumerate() {
                if v > 0.0 {
                    mass[dy * 3 + dx] = k * v;
                    takes |= 1 << (dy * 3 + dx);
                }
            }
        }
        src.edges.push(EdgeTerm::Spread { col: c, mass, takes });
    }
}

/// Add one source row's terms of offset `dy` into an output row, in Eq 10's
/// order: dx = -1, 0, +1 (source columns m + 1, m, m - 1), then the
/// masked-edge sources in their order.
#[inline(always)]
pub(super) fn add_source(src: &SourceRow, dy: usize, cols: usize, out: &mut [f64]) {
    let sw = &src.sw[dy];
    let (a, b, c) = (&sw[2..cols + 2], &sw[1..cols + 1], &sw[..cols]);
    let (x0, x1, x2) = (&src.wx[0][2..cols + 2], &src.wx[1][1..cols + 1], &src.wx[2][..cols]);
    let out = &mut out[..cols];
    for m in 0..cols {
        out[m] = ((out[m] + a[m] * x0[m]) + b[m] * x1[m]) + c[m] * x2[m];
    }
    for e in &src.edges {
        match *e {
            EdgeTerm::Keep { col, p } => {
                if dy == 1 {
                    out[col] += p;
                }
            }
            EdgeTerm::Spread { col, mass, takes } => {
                for dx in 0..3 {
                    if takes & (1 << (dy * 3 + dx)) != 0 {
                        out[col + dx - 1] += mass[dy * 3 + dx];
                    }
                }
            }
        }
    }
}

