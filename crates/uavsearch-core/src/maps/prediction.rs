//! Eq 10: the prediction of the probability map from the targets' motion model.
//!
//! Both entry points work row by row: the force on each source cell of a row
//! (Eq 1-3) is gathered first, then Eq 5 and the axis weights of Eq 8-9 are
//! computed for the whole row, which is kept in a ring of the last three
//! source rows. Each output row is then summed once from the source rows
//! above, at and below it, in the order in which scattering every source row
//! into the map in turn adds them (source row by row; within one, the offsets
//! dx = -1, 0, +1), so the sums are bit for bit those of that scatter, without
//! reading and writing the map nine times per cell.
//!
//! On an area with a mask (`grid::mask`), a masked cell takes no mass, as a
//! place outside the map does (Eq 9 at the border): the stencil of a source
//! cell with a masked neighbour is renormalised over its free neighbours. Such
//! a stencil is no longer a product of two axes, so those sources (the mask's
//! edge cells) are spread one by one ([`edge_terms`]), after the separable
//! terms of their source row; the others keep the separable path. Mass is
//! conserved and masked cells stay at 0.

use super::force_field::ForceField;
use crate::grid::mask::Mask;
use crate::grid::Grid;
use crate::model::diffusion::NOISE;
use crate::model::evasion::add_force_row;
use crate::model::fastmath::{tanh_pos, tanh_pos_lanes, LANES};
use crate::model::gtable::{g_rows_except, g_rows_span};
use crate::scenario::MotionParams;

/// A probability map's shape and cell size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FineShape {
    pub rows: usize,
    pub cols: usize,
    /// L_T, metres.
    pub cell: f64,
}

/// A UAV as the fast prediction sees it: its mission cell and its last control.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UavPose {
    pub cell: usize,
    pub control: usize,
}

/// A masked-edge source's share of Eq 10 ([`edge_terms`]).
#[derive(Clone, Copy, Debug)]
enum EdgeTerm {
    /// Its mass `p Phi` on the stencil cells, `[dy * 3 + dx]`, and which
    /// cells take any (bit dy * 3 + dx).
    Spread { col: usize, mass: [f64; 9], takes: u16 },
    /// Every stencil cell is masked: the mass stays in place.
    Keep { col: usize, p: f64 },
}

/// One source row's part of Eq 10, ready to be summed into the output rows
/// around it: the x weights, and the mass times each y weight, padded by a
/// zero on either side (index c + 1 holds column c).
#[derive(Clone, Debug, Default)]
struct SourceRow {
    /// Whether the row is in the sum (a row of zeros adds nothing and is skipped).
    live: bool,
    wx: [Vec<f64>; 3],
    /// `p[c] wy[dy][c]`, the first product of `p wy wx`; 0 for masked-edge sources.
    sw: [Vec<f64>; 3],
    edges: Vec<EdgeTerm>,
}

/// Scratch space of the rows, reused across rows and calls (structure of arrays).
#[derive(Clone, Debug, Default)]
pub struct RowScratch {
    fx: Vec<f64>,
    fy: Vec<f64>,
    /// Shift and 1 / sigma of each cell (Eq 5).
    sx: Vec<f64>,
    sy: Vec<f64>,
    inv: Vec<f64>,
    /// The five z values of each axis, `z[j * cols + c]`, then G of them (Eq 8).
    gx: Vec<f64>,
    gy: Vec<f64>,
    /// The y weights of the current source row (the masked edges read them).
    wy: [Vec<f64>; 3],
    /// The last three source rows, row r at `ring[r % 3]`.
    ring: [SourceRow; 3],
    /// Fast physics (`maps.force_cutoff`): which cells of the row are cut to
    /// no force, and the weights of no force of the top, a middle and the
    /// bottom row (`(wx padded, wy)`; they differ at the map's border).
    cut: Vec<bool>,
    still: [([Vec<f64>; 3], [Vec<f64>; 3]); 3],
    /// What `still` was computed for: (rows, cols, L_T bits, L_Tmax bits).
    still_for: Option<(usize, usize, u64, u64)>,
    /// Fast physics: the columns of a chunk of [`LANES`] columns that are all
    /// cut (nothing of Eq 5-9 is computed for them).
    dead: Vec<bool>,
    /// Fast physics: the spans of columns computed.
    spans: Vec<(usize, usize)>,
    /// The row length the vectors are sized for.
    sized_for: Option<usize>,
}

impl RowScratch {
    /// Ready for rows of `cols` cells. Of a scratch already sized for them,
    /// only the ring's flags and edges are reset: every other value is
    /// written before it is read, and the padding of `wx` and `sw` (their
    /// first and last place) is never written, so stays 0.
    fn reset(&mut self, cols: usize) {
        for row in &mut self.ring {
            row.live = false;
            row.edges.clear();
        }
        if self.sized_for == Some(cols) {
            return;
        }
        self.sized_for = Some(cols);
        for v in [&mut self.cut, &mut self.dead] {
            v.clear();
            v.resize(cols, false);
        }
        let singles = [&mut self.fx, &mut self.fy, &mut self.sx, &mut self.sy, &mut self.inv];
        for v in singles.into_iter().chain(self.wy.iter_mut()) {
            v.clear();
            v.resize(cols, 0.0);
        }
        for v in [&mut self.gx, &mut self.gy] {
            v.clear();
            v.resize(5 * cols, 0.0);
        }
        for row in &mut self.ring {
            row.live = false;
            row.edges.clear();
            for v in row.wx.iter_mut().chain(row.sw.iter_mut()) {
                v.clear();
                v.resize(cols + 2, 0.0);
            }
        }
    }

    fn clear_force(&mut self) {
        self.fx.iter_mut().for_each(|v| *v = 0.0);
        self.fy.iter_mut().for_each(|v| *v = 0.0);
    }
}

/// Eq 5 and the z values of Eq 8 for a row (vectorisable loops).
#[inline(always)]
fn row_z(s: &mut RowScratch, cols: usize, cell: f64, l_tmax: f64) {
    row_z_span(s, cols, 0, cols, cell, l_tmax)
}

/// [`row_z`] for the columns `a..b` of the row only.
#[inline(always)]
fn row_z_span(s: &mut RowScratch, cols: usize, a: usize, b: usize, cell: f64, l_tmax: f64) {
    let third = l_tmax / 3.0;
    // sigma's floor keeps 1 / sigma <= 1e100 / L_T, so that the z values and
    // the raw weights (of order L_T / sigma) stay finite; the stencil at
    // sigma = 1e-100 L_T equals the sigma = 0 overlap to 1e-100. (With a floor
    // of 1e-200 and p / (sx sy) the product overflowed once tanh |F| rounded
    // to 1, |F| >= 19, and the cell's mass was lost.)
    let floor = cell * 1e-100;
    let (fx, fy) = (&s.fx[..b], &s.fy[..b]);
    let (sxv, syv, invv) = (&mut s.sx[..b], &mut s.sy[..b], &mut s.inv[..b]);
    // In three passes (norm, tanh, the rest), so that each loop's body is
    // short and the CPU overlaps many cells' long chains (exp's polynomial,
    // the divisions); each value is computed exactly as in one pass.
    for c in a..b {
        invv[c] = (fx[c] * fx[c] + fy[c] * fy[c]).sqrt();
    }
    let n16 = a + (b - a) / LANES * LANES;
    for c in (a..n16).step_by(LANES) {
        let x: &[f64; LANES] = invv[c..c + LANES].try_into().expect("LANES values");
        sxv[c..c + LANES].copy_from_slice(&tanh_pos_lanes(x));
    }
    for c in n16..b {
        sxv[c] = tanh_pos(invv[c]);
    }
    for c in a..b {
        // Eq 5: omega_sat = tanh |F|, mu - x = L_Tmax omega_sat F / |F|, 3 sigma = (1 - omega_sat) L_Tmax.
        let (norm, w) = (invv[c], sxv[c]);
        let k = if norm > 0.0 { l_tmax * w / norm } else { 0.0 };
        sxv[c] = k * fx[c];
        syv[c] = k * fy[c];
        // sigma = 0 (a saturated force) is the limit of a vanishing sigma: G(z)
        // then equals max(z, 0) far outside the table, as the limit requires.
        invv[c] = 1.0 / ((1.0 - w) * third).max(floor);
    }
    // The five points of Eq 8 along each axis: z_j = (j L_T - shift) / sigma, j = -2..2.
    for j in 0..5 {
        let o = (j as f64 - 2.0) * cell;
        let zx = &mut s.gx[j * cols..(j + 1) * cols];
        let zy = &mut s.gy[j * cols..(j + 1) * cols];
        for c in a..b {
            zx[c] = (o - sxv[c]) * invv[c];
            zy[c] = (o - syv[c]) * invv[c];
        }
    }
}

/// The five rows of G of one axis.
#[inline(always)]
fn five(v: &[f64], cols: usize) -> [&[f64]; 5] {
    [&v[..cols], &v[cols..2 * cols], &v[2 * cols..3 * cols], &v[3 * cols..4 * cols], &v[4 * cols..5 * cols]]
}

/// Eq 8's second differences and Eq 9's renormalisation for source row `r`,
/// into its ring slot: the x weights, and the mass `p` times each y weight
/// (0 for the masked-edge sources, which [`edge_terms`] spreads).
#[inline(always)]
fn row_weights(p_row: &[f64], s: &mut RowScratch, cols: usize, r: usize, rows: usize, edges: &[usize]) {
    // The y weights are kept only where masked edges read them.
    if edges.is_empty() {
        row_weights_span::<false>(p_row, s, cols, r, rows, edges, 0, cols)
    } else {
        row_weights_span::<true>(p_row, s, cols, r, rows, edges, 0, cols)
    }
}

/// [`row_weights`] for the columns `a..b` of the row only; with `WY`, the
/// y weights are also kept in `s.wy` (for [`edge_terms`] and the weights of
/// no force).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn row_weights_span<const WY: bool>(p_row: &[f64], s: &mut RowScratch, cols: usize, r: usize, rows: usize, edges: &[usize], a: usize, b: usize) {
    let (top, bottom) = (r > 0, r + 1 < rows);
    let RowScratch { gx, gy, wy, ring, .. } = s;
    let src = &mut ring[r % 3];
    src.live = true;
    let [g0, g1, g2, g3, g4] = five(gx, cols);
    let [h0, h1, h2, h3, h4] = five(gy, cols);
    let [wx0, wx1, wx2] = &mut src.wx;
    let (wx0, wx1, wx2) = (&mut wx0[1..cols + 1], &mut wx1[1..cols + 1], &mut wx2[1..cols + 1]);
    let [sw0, sw1, sw2] = &mut src.sw;
    let (sw0, sw1, sw2) = (&mut sw0[1..cols + 1], &mut sw1[1..cols + 1], &mut sw2[1..cols + 1]);
    let [wy0, wy1, wy2] = wy;
    let (wy0, wy1, wy2) = (&mut wy0[..cols], &mut wy1[..cols], &mut wy2[..cols]);
    let p_row = &p_row[..cols];
    let (ty, by) = (if top { 1.0 } else { 0.0 }, if bottom { 1.0 } else { 0.0 });
    for c in a..b {
        // Offsets outside the map take no mass (Eq 9 at the border).
        let lx = if c > 0 { 1.0 } else { 0.0 };
        let rx = if c + 1 < cols { 1.0 } else { 0.0 };
        let x0 = (g2[c] - 2.0 * g1[c] + g0[c]).max(0.0);
        let x1 = (g3[c] - 2.0 * g2[c] + g1[c]).max(0.0);
        let x2 = (g4[c] - 2.0 * g3[c] + g2[c]).max(0.0);
        let y0 = (h2[c] - 2.0 * h1[c] + h0[c]).max(0.0);
        let y1 = (h3[c] - 2.0 * h2[c] + h1[c]).max(0.0);
        let y2 = (h4[c] - 2.0 * h3[c] + h2[c]).max(0.0);
        // A weight below NOISE of its axis's total is the rounding of the
        // second difference, not mass (see diffusion::NOISE).
        let (cx, cy) = (NOISE * (x0 + x1 + x2), NOISE * (y0 + y1 + y2));
        let keep = |w: f64, cut: f64| if w > cut { w } else { 0.0 };
        let (x0, x1, x2) = (lx * keep(x0, cx), keep(x1, cx), rx * keep(x2, cx));
        let (y0, y1, y2) = (ty * keep(y0, cy), keep(y1, cy), by * keep(y2, cy));
        let (sx, sy) = (x0 + x1 + x2, y0 + y1 + y2);
        // All of an axis's weight outside the map (a one-cell-wide map, or a
        // saturated step of exactly L_Tmax = L_T outwards): keep it in place,
        // the limit of shorter steps.
        let (x1, sx) = if sx > 0.0 { (x1, sx) } else { (1.0, 1.0) };
        let (y1, sy) = if sy > 0.0 { (y1, sy) } else { (1.0, 1.0) };
        // Eq 9: renormalise the stencil to 1, each axis on its own: the raw
        // weights are of order L_T / sigma (up to 1e100 where the force
        // saturates), so neither their product nor p / product may be formed.
        let (ix, iy) = (1.0 / sx, 1.0 / sy);
        (wx0[c], wx1[c], wx2[c]) = (x0 * ix, x1 * ix, x2 * ix);
        let (v0, v1, v2) = (y0 * iy, y1 * iy, y2 * iy);
        if WY {
            (wy0[c], wy1[c], wy2[c]) = (v0, v1, v2);
        }
        let p = p_row[c];
        (sw0[c], sw1[c], sw2[c]) = (p * v0, p * v1, p * v2);
    }
    for &c in edges {
        for sw in src.sw.iter_mut() {
            sw[c + 1] = 0.0;
        }
    }
}

/// Eq 9-10 for the sources of row `r` whose stencil reaches a masked cell:
/// the axis weights of [`row_weights`] (already 0 outside the map), times 0
/// on masked cells, renormalised to 1 over the free cells; a source whose
/// every stencil cell is masked keeps its mass in place.
fn edge_terms(p_row: &[f64], r: usize, s: &mut RowScratch, mask: &Mask, edges: &[usize]) {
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
fn add_source(src: &SourceRow, dy: usize, cols: usize, out: &mut [f64]) {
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

/// An output row summed in one pass from N source rows without masked edges
/// (`(source, dy)` in Eq 10's order), the sums kept in registers.
#[inline(always)]
fn sum_fused<const N: usize>(srcs: [(&SourceRow, usize); N], cols: usize, out: &mut [f64]) {
    let parts: [[&[f64]; 6]; N] = srcs.map(|(src, dy)| {
        let sw = &src.sw[dy];
        [&sw[2..cols + 2], &src.wx[0][2..cols + 2], &sw[1..cols + 1], &src.wx[1][1..cols + 1], &sw[..cols], &src.wx[2][..cols]]
    });
    let out = &mut out[..cols];
    for m in 0..cols {
        let mut v = 0.0;
        for p in &parts {
            v = ((v + p[0][m] * p[1][m]) + p[2][m] * p[3][m]) + p[4][m] * p[5][m];
        }
        out[m] = v;
    }
}

/// Eq 10 for output row `rr`, once the source rows rr - 1, rr and rr + 1
/// (those inside the map) are in the ring: they add in that order, with
/// offsets dy = +1, 0, -1 (the scatter's order, source row by source row).
#[inline(always)]
fn emit_row(s: &RowScratch, rr: usize, rows: usize, cols: usize, out: &mut [f64]) {
    let out_row = &mut out[rr * cols..(rr + 1) * cols];
    let mut srcs: [(usize, usize); 3] = [(0, 0); 3];
    let mut n = 0;
    for (src, dy) in [(rr as i64 - 1, 2), (rr as i64, 1), (rr as i64 + 1, 0)] {
        if src >= 0 && (src as usize) < rows && s.ring[src as usize % 3].live {
            srcs[n] = (src as usize % 3, dy);
            n += 1;
        }
    }
    let ring = &s.ring;
    if srcs[..n].iter().all(|&(k, _)| ring[k].edges.is_empty()) {
        let at = |i: usize| (&ring[srcs[i].0], srcs[i].1);
        match n {
            0 => out_row.fill(0.0),
            1 => sum_fused([at(0)], cols, out_row),
            2 => sum_fused([at(0), at(1)], cols, out_row),
            _ => sum_fused([at(0), at(1), at(2)], cols, out_row),
        }
        return;
    }
    out_row.fill(0.0);
    for &(k, dy) in &srcs[..n] {
        add_source(&ring[k], dy, cols, out_row);
    }
}

/// What a source row's force comes from.
enum Forces<'a> {
    /// UAVs anywhere (Eq 1-3 per cell).
    Generic { xs: &'a [f64], uavs: &'a [[f64; 2]], headings: &'a [[f64; 2]], motion: &'a MotionParams },
    /// UAVs at mission-cell centres: (row, col, control) of each, read from the tables.
    /// `cutoff` > 0: the fast physics of `maps.force_cutoff`.
    Field { field: &'a ForceField, poses: &'a [(usize, usize, usize)], mask: Option<&'a Mask>, cutoff: f64 },
}

/// The class of row r for the weights of no force: top, middle or bottom.
#[inline(always)]
fn row_class(r: usize, rows: usize) -> usize {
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
fn still_weights(shape: FineShape, l_tmax: f64, s: &mut RowScratch) {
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
        g_rows_except(&mut s.gx, cols, None);
        g_rows_except(&mut s.gy, cols, None);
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
fn mark_cut(s: &mut RowScratch, cols: usize, cutoff: f64) -> bool {
    let c2 = cutoff * cutoff;
    let RowScratch { fx, fy, cut, dead, .. } = s;
    let mut any = false;
    for c in 0..cols {
        cut[c] = fx[c] * fx[c] + fy[c] * fy[c] < c2;
        any |= cut[c];
    }
    if any {
        for (flags, d) in cut[..cols].chunks(LANES).zip(dead[..cols].chunks_mut(LANES)) {
            let all = flags.iter().all(|&x| x) && !tests::every_chunk_computed();
            d.iter_mut().for_each(|v| *v = all);
        }
    }
    any
}

#[cfg(not(test))]
mod tests {
    /// Chunks all cut are skipped (the tests can turn it off).
    #[inline(always)]
    pub(super) fn every_chunk_computed() -> bool {
        false
    }
}

/// The spans of columns `[a, b)` of the row's chunks with a cell not cut, into `spans`.
#[inline(always)]
fn live_spans(dead: &[bool], cols: usize, spans: &mut Vec<(usize, usize)>) {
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
fn compute_live(p_row: &[f64], s: &mut RowScratch, shape: FineShape, r: usize, l_tmax: f64) {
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
fn apply_cut(p_row: &[f64], s: &mut RowScratch, cols: usize, r: usize, rows: usize, edges: &[usize]) {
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

/// Eq 10 over the whole map (the loop of both entry points). Rows of zeros
/// are skipped by the field path (as before; the generic path computes every row).
#[inline(always)]
fn predict_body(p: &[f64], shape: FineShape, l_tmax: f64, forces: &Forces<'_>, s: &mut RowScratch, out: &mut [f64]) {
    let FineShape { rows, cols, cell } = shape;
    s.reset(cols);
    let cutoff = match forces {
        Forces::Field { cutoff, .. } if *cutoff > 0.0 && rows > 0 => {
            still_weights(shape, l_tmax, s);
            *cutoff
        }
        _ => 0.0,
    };
    for r in 0..rows {
        let p_row = &p[r * cols..(r + 1) * cols];
        let src = r % 3;
        s.ring[src].live = false;
        s.ring[src].edges.clear();
        let edges = match forces {
            Forces::Generic { xs, uavs, headings, motion } => {
                s.clear_force();
                let y = (r as f64 + 0.5) * cell;
                for (u, h) in uavs.iter().zip(headings.iter()) {
                    add_force_row(xs, y, *u, *h, motion, &mut s.fx, &mut s.fy);
                }
                &[][..]
            }
            Forces::Field { field, poses, mask, .. } => {
                if p_row.iter().all(|&v| v == 0.0) {
                    if r >= 1 {
                        emit_row(s, r - 1, rows, cols, out);
                    }
                    continue;
                }
                s.clear_force();
                for &(ur, uc, u) in poses.iter() {
                    field.add_row(u, ur, uc, r, &mut s.fx, &mut s.fy);
                }
                mask.map_or(&[][..], |m| m.edge_cols(r))
            }
        };
        let any_cut = cutoff > 0.0 && mark_cut(s, cols, cutoff);
        if any_cut {
            compute_live(p_row, s, shape, r, l_tmax);
            apply_cut(p_row, s, cols, r, rows, edges);
        } else {
            row_z(s, cols, cell, l_tmax);
            g_rows_except(&mut s.gx, cols, None);
            g_rows_except(&mut s.gy, cols, None);
            row_weights(p_row, s, cols, r, rows, edges);
        }
        if let (Forces::Field { mask: Some(m), .. }, false) = (forces, edges.is_empty()) {
            edge_terms(p_row, r, s, m, edges);
        }
        if r >= 1 {
            emit_row(s, r - 1, rows, cols, out);
        }
    }
    if rows >= 1 {
        emit_row(s, rows - 1, rows, cols, out);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn predict_avx2(p: &[f64], shape: FineShape, l_tmax: f64, forces: &Forces<'_>, s: &mut RowScratch, out: &mut [f64]) {
    predict_body(p, shape, l_tmax, forces, s, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
unsafe fn predict_avx512(p: &[f64], shape: FineShape, l_tmax: f64, forces: &Forces<'_>, s: &mut RowScratch, out: &mut [f64]) {
    predict_body(p, shape, l_tmax, forces, s, out)
}

/// The same code compiled three times: for any x86-64 CPU, for AVX2 and for
/// AVX-512 (eight lanes a vector). Every operation is per element and Rust
/// never contracts or reorders float operations, so all three give the same
/// bits (tested); the widest the CPU has runs.
fn predict_rows(p: &[f64], shape: FineShape, l_tmax: f64, forces: &Forces<'_>, s: &mut RowScratch, out: &mut [f64]) {
    predict_rows_on(crate::isa::best(), p, shape, l_tmax, forces, s, out)
}

fn predict_rows_on(isa: crate::isa::Isa, p: &[f64], shape: FineShape, l_tmax: f64, forces: &Forces<'_>, s: &mut RowScratch, out: &mut [f64]) {
    use crate::isa::Isa;
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `isa::available` has checked the features of each build.
        Isa::Avx512 if crate::isa::available(isa) => unsafe { predict_avx512(p, shape, l_tmax, forces, s, out) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above.
        Isa::Avx2 if crate::isa::available(isa) => unsafe { predict_avx2(p, shape, l_tmax, forces, s, out) },
        _ => predict_body(p, shape, l_tmax, forces, s, out),
    }
}

/// Eq 10: `out[m, n] = sum over the 3 x 3 sources (r, c) of Phi_rc^mn * p[r, c]`,
/// for UAVs anywhere, flying along any headings.
///
/// The force of Eq 1-3 is evaluated at the centre of each source cell. At the
/// border each source's stencil is renormalised over the cells inside the map,
/// so that total mass is conserved.
pub fn predict(
    p: &[f64],
    shape: FineShape,
    uavs: &[[f64; 2]],
    headings: &[[f64; 2]],
    motion: &MotionParams,
    out: &mut [f64],
) {
    let FineShape { rows, cols, cell } = shape;
    assert_eq!(p.len(), rows * cols);
    assert_eq!(out.len(), rows * cols);
    let mut s = RowScratch::default();
    let xs: Vec<f64> = (0..cols).map(|c| (c as f64 + 0.5) * cell).collect();
    let n = uavs.len().min(headings.len());
    let forces = Forces::Generic { xs: &xs, uavs: &uavs[..n], headings: &headings[..n], motion };
    predict_rows(p, shape, motion.l_tmax, &forces, &mut s, out);
}

/// Eq 10 for UAVs at mission-cell centres, with the forces read from the
/// precomputed tables of [`ForceField`] (exact, not approximated), on the
/// grid's free cells (see the module's note on masks).
pub fn predict_with_field(
    p: &[f64],
    grid: &Grid,
    field: &ForceField,
    uavs: &[UavPose],
    l_tmax: f64,
    out: &mut [f64],
    scratch: &mut RowScratch,
) {
    predict_with_field_cut(p, grid, field, uavs, l_tmax, 0.0, out, scratch)
}

/// [`predict_with_field`] with the opt-in fast physics of `maps.force_cutoff`
/// (`cutoff` > 0; 0 is the exact prediction): source cells where |F| is
/// below `cutoff` take the stencil of no force.
#[allow(clippy::too_many_arguments)]
pub fn predict_with_field_cut(
    p: &[f64],
    grid: &Grid,
    field: &ForceField,
    uavs: &[UavPose],
    l_tmax: f64,
    cutoff: f64,
    out: &mut [f64],
    scratch: &mut RowScratch,
) {
    let shape = FineShape { rows: grid.my, cols: grid.mx, cell: grid.l_t };
    assert_eq!(p.len(), shape.rows * shape.cols);
    assert_eq!(out.len(), p.len());
    let poses: Vec<(usize, usize, usize)> = uavs
        .iter()
        .map(|u| {
            let (r, c) = grid.row_col(u.cell);
            (r, c, u.control)
        })
        .collect();
    let forces = Forces::Field { field, poses: &poses, mask: grid.mask.as_deref(), cutoff };
    predict_rows(p, shape, l_tmax, &forces, scratch, out);
}

#[cfg(test)]
mod tests {
    //! Bit-for-bit identity with the implementation this one replaced (the
    //! frozen copy in `prediction_reference`), over maps of every shape the
    //! validation accepts, with and without masks, zero rows and saturated forces.
    use super::*;
    use crate::maps::prediction_reference as reference;
    use crate::scenario::{AreaParams, NoFlyZone, Scenario};
    use proptest::prelude::*;

    thread_local! {
        static EVERY_CHUNK: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    }

    /// In a test that asks for it, no chunk is skipped as all cut.
    pub(super) fn every_chunk_computed() -> bool {
        EVERY_CHUNK.with(|c| c.get())
    }

    /// The fast map with every chunk computed and the cut cells then given
    /// the weights of no force (what chunk skipping must not change).
    fn predict_cells_cut_one_by_one(w: &crate::World, poses: &[UavPose], cutoff: f64, out: &mut [f64]) {
        EVERY_CHUNK.with(|c| c.set(true));
        predict_with_field_cut(&w.maps.prob, &w.grid, &w.field, poses, 40.0, cutoff, out, &mut RowScratch::default());
        EVERY_CHUNK.with(|c| c.set(false));
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    fn map(n: usize, seed: u64, zero_rows: usize, cols: usize) -> Vec<f64> {
        let mut rng = crate::rng::from_seed(seed);
        use rand::RngExt;
        let mut p: Vec<f64> = (0..n).map(|_| if rng.random::<f64>() < 0.1 { 0.0 } else { rng.random::<f64>().powi(3) }).collect();
        for r in 0..zero_rows.min(n / cols.max(1)) {
            let row = (r * 7) % (n / cols);
            p[row * cols..(row + 1) * cols].fill(0.0);
        }
        p
    }

    fn motion(strength: f64) -> MotionParams {
        MotionParams { a_a: strength, a_b: 0.8 * strength, ..MotionParams::default() }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        #[test]
        fn the_field_path_is_the_old_one_bit_for_bit(
            nx in 1usize..14, ny in 1usize..14, gt in 1usize..4, seed in 0u64..1000, zero_rows in 0usize..4,
            strength in prop::sample::select(vec![0.0, 0.3, 1.0, 5.0, 40.0]),
            masked in any::<bool>(), n_uavs in 0usize..4,
        ) {
            let l_u = 100.0;
            let area = AreaParams { width: nx as f64 * l_u, height: ny as f64 * l_u, l_u, l_t: l_u / gt as f64, boundary: Vec::new(), geo: None };
            let mut sc = Scenario { area, ..Scenario::paper() };
            sc.motion = motion(strength);
            if masked && nx > 2 && ny > 2 {
                let (w, h) = (sc.area.width, sc.area.height);
                sc.no_fly = vec![NoFlyZone { polygon: vec![[0.3 * w, 0.3 * h], [0.7 * w, 0.35 * h], [0.5 * w, 0.8 * h]] }];
            }
            let grid = Grid::of(&sc);
            let field = ForceField::new(&grid, &sc.motion);
            let free: Vec<usize> = (0..grid.n_cells()).filter(|&c| grid.is_free(c)).collect();
            prop_assume!(!free.is_empty());
            let mut p = map(grid.n_fine(), seed, zero_rows, grid.mx);
            if let Some(m) = grid.mask.as_deref() {
                for fr in 0..grid.my {
                    for fc in 0..grid.mx {
                        if !m.fine_free(fr as i64, fc as i64) {
                            p[fr * grid.mx + fc] = 0.0;
                        }
                    }
                }
            }
            let poses: Vec<UavPose> = (0..n_uavs).map(|i| UavPose { cell: free[(seed as usize * 31 + i * 17) % free.len()], control: (seed as usize + 5 * i) % 9 }).collect();
            let (mut a, mut b) = (vec![0.0; p.len()], vec![0.0; p.len()]);
            let mut s = RowScratch::default();
            predict_with_field(&p, &grid, &field, &poses, sc.motion.l_tmax, &mut a, &mut s);
            let mut rs = reference::RowScratch::default();
            reference::predict_with_field(&p, &grid, &field, &poses, sc.motion.l_tmax, &mut b, &mut rs);
            prop_assert_eq!(bits(&a), bits(&b));
            // The scratch is reused across calls and shapes.
            predict_with_field(&b, &grid, &field, &poses, sc.motion.l_tmax, &mut a, &mut s);
            let b2 = b.clone();
            reference::predict_with_field(&b2, &grid, &field, &poses, sc.motion.l_tmax, &mut b, &mut rs);
            prop_assert_eq!(bits(&a), bits(&b));
        }

        #[test]
        fn the_generic_path_is_the_old_one_bit_for_bit(
            rows in 1usize..30, cols in 1usize..30, seed in 0u64..1000,
            strength in prop::sample::select(vec![0.0, 1.0, 8.0, 60.0]), n_uavs in 0usize..4,
        ) {
            let cell = 50.0;
            let p = map(rows * cols, seed, 1, cols);
            let mut rng = crate::rng::from_seed(seed + 1);
            use rand::RngExt;
            let uavs: Vec<[f64; 2]> = (0..n_uavs).map(|_| [rng.random::<f64>() * cols as f64 * cell, rng.random::<f64>() * rows as f64 * cell]).collect();
            let headings: Vec<[f64; 2]> = (0..n_uavs).map(|i| if i == 0 { [0.0, 0.0] } else { [rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5] }).collect();
            let shape = FineShape { rows, cols, cell };
            let m = motion(strength);
            let (mut a, mut b) = (vec![0.0; p.len()], vec![0.0; p.len()]);
            predict(&p, shape, &uavs, &headings, &m, &mut a);
            reference::predict(&p, shape, &uavs, &headings, &m, &mut b);
            prop_assert_eq!(bits(&a), bits(&b));
        }
    }

    #[test]
    fn every_build_gives_the_same_bits() {
        // The portable, AVX2 and AVX-512 builds of the body (those this CPU
        // runs), on the field path with and without a mask and on the generic path.
        let mut sc = Scenario::paper();
        sc.no_fly = vec![NoFlyZone { polygon: vec![[1200.0, 1200.0], [2800.0, 1400.0], [2000.0, 3100.0]] }];
        for sc in [Scenario::paper(), sc] {
            let w = crate::World::new(sc, 3).unwrap();
            let poses: Vec<UavPose> = w.uav_cells.iter().zip([0usize, 1, 6]).map(|(&cell, control)| UavPose { cell, control }).collect();
            let tuples: Vec<(usize, usize, usize)> = poses.iter().map(|u| (w.grid.row_col(u.cell).0, w.grid.row_col(u.cell).1, u.control)).collect();
            let shape = FineShape { rows: w.grid.my, cols: w.grid.mx, cell: w.grid.l_t };
            let xs: Vec<f64> = (0..shape.cols).map(|c| (c as f64 + 0.5) * shape.cell).collect();
            let (uavs, headings) = (w.uav_positions(), [[1.0, 0.0], [0.6, 0.8], [0.0, -1.0]]);
            let field = Forces::Field { field: &w.field, poses: &tuples, mask: w.grid.mask.as_deref(), cutoff: 0.0 };
            let generic = Forces::Generic { xs: &xs, uavs: &uavs, headings: &headings, motion: &w.scenario.motion };
            for forces in [&field, &generic] {
                let run = |isa| {
                    let (mut out, mut s) = (vec![0.0; w.maps.prob.len()], RowScratch::default());
                    predict_rows_on(isa, &w.maps.prob, shape, 40.0, forces, &mut s, &mut out);
                    bits(&out)
                };
                let portable = run(crate::isa::Isa::Portable);
                for isa in crate::isa::all_available() {
                    assert!(run(isa) == portable, "{isa:?}");
                }
            }
        }
    }

    #[test]
    fn fast_physics_cuts_weak_forces_to_the_stencil_of_no_force() {
        let w = crate::World::new(Scenario::paper(), 3).unwrap();
        let poses: Vec<UavPose> = w.uav_cells.iter().zip([0usize, 1, 6]).map(|(&cell, control)| UavPose { cell, control }).collect();
        let n = w.maps.prob.len();
        let (mut exact, mut cut, mut none) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut s = RowScratch::default();
        predict_with_field(&w.maps.prob, &w.grid, &w.field, &poses, 40.0, &mut exact, &mut s);
        // A cut-off no force reaches changes nothing.
        predict_with_field_cut(&w.maps.prob, &w.grid, &w.field, &poses, 40.0, 1e-300, &mut cut, &mut s);
        assert_eq!(bits(&cut), bits(&exact));
        // A cut-off above every force is the prediction with no UAV, bit for
        // bit, border cells included (they take the border's weights of no force).
        predict_with_field_cut(&w.maps.prob, &w.grid, &w.field, &poses, 40.0, 10.0, &mut cut, &mut s);
        let shape = FineShape { rows: w.grid.my, cols: w.grid.mx, cell: w.grid.l_t };
        predict(&w.maps.prob, shape, &[], &[], &w.scenario.motion, &mut none);
        assert!(bits(&cut) == bits(&none), "the cut map differs from the map of no UAV");
        // Each cell cut or not, whatever its chunk: a chunk of sixteen columns
        // with one cell above the cut-off is computed, and its cut cells still
        // take the weights of no force. So the fast map is that of the cells
        // cut one by one (here: against the map with every chunk computed, by
        // a cut-off no chunk is all below).
        let mid = 2e-3;
        predict_with_field_cut(&w.maps.prob, &w.grid, &w.field, &poses, 40.0, mid, &mut cut, &mut s);
        assert!(s.dead.iter().any(|&d| d), "the last row has a chunk all cut");
        let mut one_by_one = vec![0.0; n];
        predict_cells_cut_one_by_one(&w, &poses, mid, &mut one_by_one);
        assert!(bits(&cut) == bits(&one_by_one), "chunking changed the fast map");
        // In between: close to the exact map, mass kept, and not the same.
        predict_with_field_cut(&w.maps.prob, &w.grid, &w.field, &poses, 40.0, 1e-3, &mut cut, &mut s);
        let worst = cut.iter().zip(&exact).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let top = exact.iter().copied().fold(0.0, f64::max);
        assert!(worst > 0.0 && worst < 1e-3 * top, "worst {worst:e} of {top:e}");
        let (ma, mb): (f64, f64) = (cut.iter().sum(), exact.iter().sum());
        assert!((ma - mb).abs() < 1e-9 * mb);
    }

    #[test]
    fn the_cells_cut_on_the_paper_map() {
        // How much of the paper map the fast physics cuts at the start (the
        // three UAVs, controls E, NE, S), and the chunks all cut (nothing of
        // Eq 5-9 computed): docs/assumptions.md, "Fast physics". Run with
        // --nocapture to see the counts.
        let w = crate::World::new(Scenario::paper(), 0).unwrap();
        let g = &w.grid;
        let mut last = (0, 0);
        for cutoff in [1e-3, 1e-2, 0.1] {
            let (mut cut, mut dead) = (0, 0);
            let mut s = RowScratch::default();
            s.reset(g.mx);
            for r in 0..g.my {
                s.clear_force();
                for (&cell, u) in w.uav_cells.iter().zip([0usize, 1, 6]) {
                    let (ur, uc) = g.row_col(cell);
                    w.field.add_row(u, ur, uc, r, &mut s.fx, &mut s.fy);
                }
                if mark_cut(&mut s, g.mx, cutoff) {
                    cut += s.cut.iter().filter(|&&x| x).count();
                    dead += s.dead.iter().filter(|&&x| x).count();
                }
            }
            eprintln!("cut-off {cutoff}: {cut} cells cut, {dead} in chunks all cut, of {}", g.n_fine());
            assert!(dead <= cut && cut > last.0 && dead > last.1, "{cutoff}: {cut} {dead} after {last:?}");
            last = (cut, dead);
        }
    }

    #[test]
    fn the_paper_map_is_the_old_one_bit_for_bit() {
        let w = crate::World::new(Scenario::paper(), 3).unwrap();
        let poses: Vec<UavPose> = w.uav_cells.iter().zip([0usize, 1, 6]).map(|(&cell, control)| UavPose { cell, control }).collect();
        let (mut a, mut b) = (vec![0.0; w.maps.prob.len()], vec![0.0; w.maps.prob.len()]);
        let mut p = w.maps.prob.clone();
        let (mut s, mut rs) = (RowScratch::default(), reference::RowScratch::default());
        for _ in 0..5 {
            predict_with_field(&p, &w.grid, &w.field, &poses, 40.0, &mut a, &mut s);
            reference::predict_with_field(&p, &w.grid, &w.field, &poses, 40.0, &mut b, &mut rs);
            assert_eq!(bits(&a), bits(&b));
            p = a.clone();
        }
    }
}
