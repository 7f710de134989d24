//! A frozen copy of Eq 10's implementation as it was on main at 8f46c54 (before
//! issue 23's rewrite), compiled for tests only: the oracle that the fast
//! prediction must match bit for bit (`prediction::tests`).

use super::force_field::ForceField;
use super::prediction::{FineShape, UavPose};
use crate::grid::Grid;
use crate::model::diffusion::NOISE;
use crate::model::gtable::reference::g_in_place;
use crate::scenario::MotionParams;

/// Scratch space of one row, reused across rows and calls (structure of arrays).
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
    wx: [Vec<f64>; 3],
    wy: [Vec<f64>; 3],
    scale: Vec<f64>,
}

impl RowScratch {
    fn reset(&mut self, cols: usize) {
        let singles = [&mut self.fx, &mut self.fy, &mut self.sx, &mut self.sy, &mut self.inv, &mut self.scale];
        for v in singles.into_iter().chain(self.wx.iter_mut()).chain(self.wy.iter_mut()) {
            v.clear();
            v.resize(cols, 0.0);
        }
        for v in [&mut self.gx, &mut self.gy] {
            v.clear();
            v.resize(5 * cols, 0.0);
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
    let third = l_tmax / 3.0;
    // sigma's floor keeps 1 / sigma <= 1e100 / L_T, so that the z values and
    // the raw weights (of order L_T / sigma) stay finite; the stencil at
    // sigma = 1e-100 L_T equals the sigma = 0 overlap to 1e-100. (With a floor
    // of 1e-200 and p / (sx sy) the product overflowed once tanh |F| rounded
    // to 1, |F| >= 19, and the cell's mass was lost.)
    let floor = cell * 1e-100;
    let (fx, fy) = (&s.fx[..cols], &s.fy[..cols]);
    let (sxv, syv, invv) = (&mut s.sx[..cols], &mut s.sy[..cols], &mut s.inv[..cols]);
    for c in 0..cols {
        // Eq 5: omega_sat = tanh |F|, mu - x = L_Tmax omega_sat F / |F|, 3 sigma = (1 - omega_sat) L_Tmax.
        let norm = (fx[c] * fx[c] + fy[c] * fy[c]).sqrt();
        let w = tanh_pos(norm);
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
        for c in 0..cols {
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

/// Eq 8's second differences and Eq 9's renormalisation for a row.
#[inline(always)]
fn row_weights(p_row: &[f64], s: &mut RowScratch, cols: usize, top: bool, bottom: bool) {
    let [g0, g1, g2, g3, g4] = five(&s.gx, cols);
    let [h0, h1, h2, h3, h4] = five(&s.gy, cols);
    let [wx0, wx1, wx2] = &mut s.wx;
    let [wy0, wy1, wy2] = &mut s.wy;
    let (wx0, wx1, wx2) = (&mut wx0[..cols], &mut wx1[..cols], &mut wx2[..cols]);
    let (wy0, wy1, wy2) = (&mut wy0[..cols], &mut wy1[..cols], &mut wy2[..cols]);
    let scale = &mut s.scale[..cols];
    let (ty, by) = (if top { 1.0 } else { 0.0 }, if bottom { 1.0 } else { 0.0 });
    for c in 0..cols {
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
        (wy0[c], wy1[c], wy2[c]) = (y0 * iy, y1 * iy, y2 * iy);
        scale[c] = p_row[c];
    }
}

/// Eq 10 for one row of sources: each source's mass times Phi goes to its 3 x 3 neighbours.
#[inline(always)]
fn row_scatter(s: &RowScratch, cols: usize, r: usize, top: bool, bottom: bool, out: &mut [f64]) {
    let scale = &s.scale[..cols];
    let (wx0, wx1, wx2) = (&s.wx[0][..cols], &s.wx[1][..cols], &s.wx[2][..cols]);
    for dy in 0..3 {
        if (dy == 0 && !top) || (dy == 2 && !bottom) {
            continue;
        }
        let row_out = &mut out[(r + dy - 1) * cols..(r + dy) * cols];
        let wy = &s.wy[dy][..cols];
        // dx = 0: source c feeds c - 1; dx = 1: c; dx = 2: c + 1.
        for c in 1..cols {
            row_out[c - 1] += scale[c] * wy[c] * wx0[c];
        }
        for c in 0..cols {
            row_out[c] += scale[c] * wy[c] * wx1[c];
        }
        for c in 0..cols - 1 {
            row_out[c + 1] += scale[c] * wy[c] * wx2[c];
        }
    }
}

/// The separable path for a row; the sources in `edges` (columns) are left
/// out of the scatter (their weights stay in the scratch for [`scatter_edges`]).
#[inline(always)]
fn scatter_row_body(p_row: &[f64], shape: FineShape, r: usize, l_tmax: f64, s: &mut RowScratch, out: &mut [f64], edges: &[usize]) {
    let (rows, cols, cell) = (shape.rows, shape.cols, shape.cell);
    let (top, bottom) = (r > 0, r + 1 < rows);
    row_z(s, cols, cell, l_tmax);
    g_in_place(&mut s.gx);
    g_in_place(&mut s.gy);
    row_weights(p_row, s, cols, top, bottom);
    for &c in edges {
        s.scale[c] = 0.0;
    }
    row_scatter(s, cols, r, top, bottom, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn scatter_row_avx2(p_row: &[f64], shape: FineShape, r: usize, l_tmax: f64, s: &mut RowScratch, out: &mut [f64], edges: &[usize]) {
    scatter_row_body(p_row, shape, r, l_tmax, s, out, edges)
}

/// Eq 9-10 for the sources of row `r` whose stencil reaches a masked cell:
/// the axis weights of [`row_weights`] (already 0 outside the map), times 0
/// on masked cells, renormalised to 1 over the free cells; a source whose
/// every stencil cell is masked keeps its mass in place.
fn scatter_edges(p_row: &[f64], cols: usize, r: usize, s: &RowScratch, mask: &crate::grid::mask::Mask, edges: &[usize], out: &mut [f64]) {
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
                    *v = s.wy[dy][c] * s.wx[dx][c];
                    total += *v;
                }
            }
        }
        if !(total > 0.0) {
            out[r * cols + c] += p;
            continue;
        }
        let k = p / total;
        for (dy, wr) in w.iter().enumerate() {
            for (dx, &v) in wr.iter().enumerate() {
                if v > 0.0 {
                    out[(r + dy - 1) * cols + c + dx - 1] += k * v;
                }
            }
        }
    }
}

#[inline(always)]
fn force_row_body(xs: &[f64], y: f64, uavs: &[[f64; 2]], headings: &[[f64; 2]], m: &MotionParams, s: &mut RowScratch) {
    for (u, h) in uavs.iter().zip(headings) {
        add_force_row(xs, y, *u, *h, m, &mut s.fx, &mut s.fy);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn force_row_avx2(xs: &[f64], y: f64, uavs: &[[f64; 2]], headings: &[[f64; 2]], m: &MotionParams, s: &mut RowScratch) {
    force_row_body(xs, y, uavs, headings, m, s)
}

/// Eq 1-3 on every cell of a row, for UAVs anywhere (AVX2 build where available).
fn force_row(xs: &[f64], y: f64, uavs: &[[f64; 2]], headings: &[[f64; 2]], m: &MotionParams, s: &mut RowScratch) {
    #[cfg(target_arch = "x86_64")]
    {
        if has_avx2() {
            // SAFETY: the features were detected.
            return unsafe { force_row_avx2(xs, y, uavs, headings, m, s) };
        }
    }
    force_row_body(xs, y, uavs, headings, m, s)
}

#[cfg(target_arch = "x86_64")]
#[inline]
fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// Eq 5, 8 and 9 for every source cell of row `r`, then the scatter of Eq 10
/// (of the sources not in `edges`). The same code is compiled twice; the AVX2
/// build runs where the CPU has it.
fn scatter_row(p_row: &[f64], shape: FineShape, r: usize, l_tmax: f64, s: &mut RowScratch, out: &mut [f64], edges: &[usize]) {
    #[cfg(target_arch = "x86_64")]
    {
        if has_avx2() {
            // SAFETY: the features were just detected.
            return unsafe { scatter_row_avx2(p_row, shape, r, l_tmax, s, out, edges) };
        }
    }
    scatter_row_body(p_row, shape, r, l_tmax, s, out, edges)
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
    out.fill(0.0);
    let mut s = RowScratch::default();
    s.reset(cols);
    let xs: Vec<f64> = (0..cols).map(|c| (c as f64 + 0.5) * cell).collect();
    for r in 0..rows {
        let p_row = &p[r * cols..(r + 1) * cols];
        let y = (r as f64 + 0.5) * cell;
        s.clear_force();
        force_row(&xs, y, uavs, headings, motion, &mut s);
        scatter_row(p_row, shape, r, motion.l_tmax, &mut s, out, &[]);
    }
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
    let shape = FineShape { rows: grid.my, cols: grid.mx, cell: grid.l_t };
    assert_eq!(p.len(), shape.rows * shape.cols);
    assert_eq!(out.len(), p.len());
    out.fill(0.0);
    scratch.reset(shape.cols);
    let poses: Vec<(usize, usize, usize)> = uavs
        .iter()
        .map(|u| {
            let (r, c) = grid.row_col(u.cell);
            (r, c, u.control)
        })
        .collect();
    for r in 0..shape.rows {
        let p_row = &p[r * shape.cols..(r + 1) * shape.cols];
        if p_row.iter().all(|&v| v == 0.0) {
            continue;
        }
        scratch.clear_force();
        for &(ur, uc, u) in &poses {
            field.add_row_reference(u, ur, uc, r, &mut scratch.fx, &mut scratch.fy);
        }
        let edges = grid.mask.as_deref().map_or(&[][..], |m| m.edge_cols(r));
        scatter_row(p_row, shape, r, l_tmax, scratch, out, edges);
        if let Some(m) = grid.mask.as_deref().filter(|_| !edges.is_empty()) {
            scatter_edges(p_row, shape.cols, r, scratch, m, edges, out);
        }
    }
}

// Frozen copies of model::fastmath::{exp, tanh_pos} and model::evasion::add_force_row at 8f46c54.

const LN2_HI: f64 = 6.931_471_803_691_238_2e-1;
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
const INV_LN2: f64 = std::f64::consts::LOG2_E;
const ON_PATH_TOL: f64 = 1e-12;

#[inline(always)]
fn exp(x: f64) -> f64 {
    let x = x.clamp(-700.0, 700.0);
    let k = (x * INV_LN2).round();
    let r = (x - k * LN2_HI) - k * LN2_LO;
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
    let two_k = f64::from_bits(((k as i64 + 1023) as u64) << 52);
    p * two_k
}

#[inline(always)]
fn tanh_pos(x: f64) -> f64 {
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
fn add_force_row(xs: &[f64], y: f64, uav: [f64; 2], heading: [f64; 2], m: &MotionParams, fx: &mut [f64], fy: &mut [f64]) {
    let n = xs.len();
    let (fx, fy) = (&mut fx[..n], &mut fy[..n]);
    let hn = (heading[0] * heading[0] + heading[1] * heading[1]).sqrt();
    let with_b = hn > 0.0 && m.a_b != 0.0;
    let (hx, hy) = if hn > 0.0 { (heading[0] / hn, heading[1] / hn) } else { (0.0, 0.0) };
    let ry = y - uav[1];
    let (ka, kb1, kb2) = (-3.0 / m.delta_a, -3.0 / m.delta_b1, -3.0 / m.delta_b2);
    for c in 0..n {
        let rx = xs[c] - uav[0];
        let d_ia = (rx * rx + ry * ry).sqrt();
        let present = d_ia > 0.0;
        let inv_d = 1.0 / if present { d_ia } else { 1.0 };
        let fa = if present { m.a_a * exp(ka * d_ia) } else { 0.0 };
        let mut gx = fa * rx * inv_d;
        let mut gy = fa * ry * inv_d;
        if with_b {
            let along = rx * hx + ry * hy;
            let (px, py) = (rx - along * hx, ry - along * hy);
            let d_ib = (px * px + py * py).sqrt();
            let off_path = d_ib > ON_PATH_TOL * d_ia;
            let inv_b = 1.0 / if off_path { d_ib } else { 1.0 };
            let (bx, by) = if off_path { (px * inv_b, py * inv_b) } else { (-hy, hx) };
            let d_ib = if off_path { d_ib } else { 0.0 };
            let fb = if present && along > ON_PATH_TOL * d_ia { m.a_b * exp(kb1 * d_ia + kb2 * d_ib) } else { 0.0 };
            gx += fb * bx;
            gy += fb * by;
        }
        fx[c] += gx;
        fy[c] += gy;
    }
}
