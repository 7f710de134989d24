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
use crate::model::diffusion::NOISE;
use crate::model::evasion::add_force_row;
use crate::model::fastmath::{tanh_pos, tanh_pos_lanes, LANES};
use crate::model::gtable::{g_rows_in_place, g_rows_span};
use crate::scenario::MotionParams;

#[path = "prediction_edges.rs"]
mod edges;
use edges::{add_source, edge_terms, EdgeTerm};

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

impl SourceRow {
    /// The masked-edge sources (columns `edges`) out of the plain sum: their
    /// terms are scattered on their own ([`EdgeTerm`]).
    #[inline(always)]
    fn clear_edges(&mut self, edges: &[usize]) {
        for &c in edges {
            for sw in self.sw.iter_mut() {
                sw[c + 1] = 0.0;
            }
        }
    }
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
    /// Fast physics: the columns of the row not cut, ascending (the first `n_kept`).
    kept: Vec<u32>,
    n_kept: usize,
    /// Fast physics: the cells of the whole map not cut, computed together.
    cells: cut::KeptCells,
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
        self.cut.clear();
        self.cut.resize(cols, false);
        self.kept.clear();
        self.kept.resize(cols, 0);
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

/// Eq 5 and G of Eq 8 at the five points of each axis, for a whole row.
#[inline(always)]
fn row_g(s: &mut RowScratch, cols: usize, cell: f64, l_tmax: f64) {
    row_z(s, cols, cell, l_tmax);
    g_rows_in_place(&mut s.gx, cols);
    g_rows_in_place(&mut s.gy, cols);
}

/// [`row_z`] for the columns `a..b` of the row only.
#[inline(always)]
fn row_z_span(s: &mut RowScratch, cols: usize, a: usize, b: usize, cell: f64, l_tmax: f64) {
    let RowScratch { fx, fy, sx, sy, inv, gx, gy, .. } = s;
    z_run(ZRun { fx, fy, sx, sy, inv, gx, gy, stride: cols }, a, b, cell, l_tmax)
}

/// The vectors that Eq 5 and Eq 8 read (the forces) and write for a run of
/// cells; the five rows of z values of each axis are `stride` long.
pub(super) struct ZRun<'a> {
    pub fx: &'a [f64],
    pub fy: &'a [f64],
    pub sx: &'a mut [f64],
    pub sy: &'a mut [f64],
    pub inv: &'a mut [f64],
    pub gx: &'a mut [f64],
    pub gy: &'a mut [f64],
    pub stride: usize,
}

/// Eq 5 and the z values of Eq 8 for the cells `a..b` of a run.
#[inline(always)]
pub(super) fn z_run(z: ZRun<'_>, a: usize, b: usize, cell: f64, l_tmax: f64) {
    let third = l_tmax / 3.0;
    // sigma's floor keeps 1 / sigma <= 1e100 / L_T, so that the z values and
    // the raw weights (of order L_T / sigma) stay finite; the stencil at
    // sigma = 1e-100 L_T equals the sigma = 0 overlap to 1e-100. (With a floor
    // of 1e-200 and p / (sx sy) the product overflowed once tanh |F| rounded
    // to 1, |F| >= 19, and the cell's mass was lost.)
    let floor = cell * 1e-100;
    let stride = z.stride;
    let (fx, fy) = (&z.fx[..b], &z.fy[..b]);
    let (sxv, syv, invv) = (&mut z.sx[..b], &mut z.sy[..b], &mut z.inv[..b]);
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
        let zx = &mut z.gx[j * stride..(j + 1) * stride];
        let zy = &mut z.gy[j * stride..(j + 1) * stride];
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
    row_weights_bare::<WY>(p_row, s, cols, r, rows, a, b);
    s.ring[r % 3].clear_edges(edges);
}

/// [`row_weights_span`] without the masked edges.
#[inline(always)]
fn row_weights_bare<const WY: bool>(p_row: &[f64], s: &mut RowScratch, cols: usize, r: usize, rows: usize, a: usize, b: usize) {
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
        let ([x0, x1, x2], [v0, v1, v2]) = cell_weights([g0[c], g1[c], g2[c], g3[c], g4[c]], [h0[c], h1[c], h2[c], h3[c], h4[c]], [lx, rx, ty, by]);
        (wx0[c], wx1[c], wx2[c]) = (x0, x1, x2);
        if WY {
            (wy0[c], wy1[c], wy2[c]) = (v0, v1, v2);
        }
        let p = p_row[c];
        (sw0[c], sw1[c], sw2[c]) = (p * v0, p * v1, p * v2);
    }
}

/// Eq 8's second differences and Eq 9's renormalisation for one source
/// cell: its x and y weights from the five G values of each axis, `inside`
/// being 1 (else 0) where the offsets left, right, up and down lie in the map.
#[inline(always)]
fn cell_weights(g: [f64; 5], h: [f64; 5], inside: [f64; 4]) -> ([f64; 3], [f64; 3]) {
    let [lx, rx, ty, by] = inside;
    let x0 = (g[2] - 2.0 * g[1] + g[0]).max(0.0);
    let x1 = (g[3] - 2.0 * g[2] + g[1]).max(0.0);
    let x2 = (g[4] - 2.0 * g[3] + g[2]).max(0.0);
    let y0 = (h[2] - 2.0 * h[1] + h[0]).max(0.0);
    let y1 = (h[3] - 2.0 * h[2] + h[1]).max(0.0);
    let y2 = (h[4] - 2.0 * h[3] + h[2]).max(0.0);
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
    ([x0 * ix, x1 * ix, x2 * ix], [y0 * iy, y1 * iy, y2 * iy])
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
fn emit_row(s: &RowScratch, rr: usize, rows: usize, cols: usize, out_row: &mut [f64]) {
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

#[cfg(not(test))]
mod tests {
    /// The fast physics as its own path (the tests can turn it into its
    /// definition: the exact path on the forces with the cut cells' set to 0).
    #[inline(always)]
    pub(super) fn cut_by_zero_force() -> bool {
        false
    }
}

#[path = "prediction_cut.rs"]
mod cut;
use cut::{fast_forces, mark_cut, predict_cut};
#[cfg(target_arch = "x86_64")]
use cut::{predict_cut_avx2, predict_cut_avx512};

/// The cut-off of a test's definition of the fast physics (0: none); see [`source_row`].
#[inline(always)]
fn defined_cutoff(forces: &Forces<'_>, rows: usize) -> f64 {
    // Only the definition of the fast physics (a test's) comes here with a
    // cut-off; the fast physics itself is compiled apart ([`fast_forces`]).
    match forces {
        Forces::Field { cutoff, .. } if *cutoff > 0.0 && rows > 0 => *cutoff,
        _ => 0.0,
    }
}

/// Eq 10 over the whole map (the loop of both entry points). Rows of zeros
/// are skipped by the field path (as before; the generic path computes every row).
#[inline(always)]
fn predict_body(p: &[f64], shape: FineShape, l_tmax: f64, forces: &Forces<'_>, s: &mut RowScratch, out: &mut [f64]) {
    let FineShape { rows, cols, .. } = shape;
    let cutoff = defined_cutoff(forces, rows);
    s.reset(cols);
    for r in 0..rows {
        source_row(p, shape, l_tmax, forces, cutoff, s, r, Some(r + 1));
        if r >= 1 {
            emit_row(s, r - 1, rows, cols, &mut out[(r - 1) * cols..r * cols]);
        }
    }
    if rows >= 1 {
        emit_row(s, rows - 1, rows, cols, &mut out[(rows - 1) * cols..rows * cols]);
    }
}

/// Source row `r` of Eq 10 into its ring slot: its forces (Eq 1-3), Eq 5,
/// G (Eq 8) and the weights (Eq 8-9), or, on the field path, "not live" for
/// a row of zeros. `ahead`: the row whose force tables to fetch meanwhile.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn source_row(p: &[f64], shape: FineShape, l_tmax: f64, forces: &Forces<'_>, cutoff: f64, s: &mut RowScratch, r: usize, ahead: Option<usize>) {
    let FineShape { rows, cols, cell } = shape;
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
                return;
            }
            force_row(field, poses, r, s);
            if let Some(a) = ahead {
                field.prefetch_row(poses, a, cols);
            }
            mask.map_or(&[][..], |m| m.edge_cols(r))
        }
    };
    // The fast physics by its definition (a test's): the exact path with
    // no force on the cut cells.
    if cutoff > 0.0 && mark_cut(s, cols, cutoff) {
        for c in 0..cols {
            if s.cut[c] {
                (s.fx[c], s.fy[c]) = (0.0, 0.0);
            }
        }
    }
    row_g(s, cols, cell, l_tmax);
    row_weights(p_row, s, cols, r, rows, edges);
    if let (Forces::Field { mask: Some(m), .. }, false) = (forces, edges.is_empty()) {
        edge_terms(p_row, r, s, m, edges);
    }
}

/// The force on each cell of fine row `r` from the UAVs at `poses`: the
/// first UAV's written (0 + F, the sum's first term: the same bits as
/// clearing and adding), the others added.
#[inline(always)]
fn force_row(field: &ForceField, poses: &[(usize, usize, usize)], r: usize, s: &mut RowScratch) {
    match poses.split_first() {
        None => s.clear_force(),
        Some((&(ur, uc, u), rest)) => {
            field.set_row(u, ur, uc, r, &mut s.fx, &mut s.fy);
            for &(ur, uc, u) in rest {
                field.add_row(u, ur, uc, r, &mut s.fx, &mut s.fy);
            }
        }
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
    if let Some(f) = fast_forces(forces, shape) {
        return match isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `isa::available` has checked the features of each build.
            Isa::Avx512 if crate::isa::available(isa) => unsafe { predict_cut_avx512(p, shape, l_tmax, &f, s, out) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above.
            Isa::Avx2 if crate::isa::available(isa) => unsafe { predict_cut_avx2(p, shape, l_tmax, &f, s, out) },
            _ => predict_cut(p, shape, l_tmax, &f, s, out),
        };
    }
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

#[path = "prediction_split.rs"]
mod split;

#[path = "prediction_rows.rs"]
mod rows;

#[path = "prediction_field.rs"]
mod field;
pub use field::FieldPrediction;

#[cfg(test)]
#[path = "prediction_tests.rs"]
mod tests;
