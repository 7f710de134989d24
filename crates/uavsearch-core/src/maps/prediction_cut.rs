//! The opt-in fast physics of Eq 10 (`maps.force_cutoff`, docs/assumptions.md
//! "Fast physics"): the cells whose force is below the cut-off take the
//! stencil of no force, and only the others are computed: the forces of every
//! row first, the cells not cut gathered from all rows into one run, Eq 5, 8
//! and 9 for that run at once, and then the rows summed as the exact path
//! sums them, each with the weights of no force but at its kept cells.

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
        row_g(s, cols, cell, l_tmax);
        row_weights_span::<true>(&zeros, s, cols, r, rows, &[], 0, cols);
        let (wx, wy) = (s.ring[r % 3].wx.clone(), s.wy.clone());
        s.still[class] = (wx, wy);
        s.ring[r % 3].live = false;
    }
}

/// What the fast physics reads of [`Forces::Field`].
pub(super) struct CutForces<'a> {
    pub field: &'a ForceField,
    pub poses: &'a [(usize, usize, usize)],
    pub mask: Option<&'a Mask>,
    pub cutoff: f64,
}

/// How a source row is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum RowKind {
    /// No mass: skipped.
    Zero,
    /// No cell cut: the exact path's row.
    Whole,
    /// The weights of no force, but at the kept cells.
    Cut,
}

/// The cells of the map not cut (of the rows with a cell cut), in row-major
/// order: their forces, then Eq 5's and Eq 8's values and their weights.
#[derive(Clone, Debug, Default)]
pub(super) struct KeptCells {
    fx: Vec<f64>,
    fy: Vec<f64>,
    row: Vec<u32>,
    col: Vec<u32>,
    sx: Vec<f64>,
    sy: Vec<f64>,
    inv: Vec<f64>,
    /// The five z values, then G, of each axis: `[j * n + k]` for kept cell k.
    gx: Vec<f64>,
    gy: Vec<f64>,
    /// The x weights, then the y weights, of each kept cell.
    w: [Vec<f64>; 6],
    /// Where each row of the block's kept cells start (one more value than
    /// rows), and each row's kind.
    start: Vec<usize>,
    kind: Vec<RowKind>,
}

/// Fast physics: mark the cells of the row whose |F| is below the cut-off,
/// and list the others in `kept` (ascending, `n_kept` of them); whether any
/// cell is cut.
#[inline(always)]
pub(super) fn mark_cut(s: &mut RowScratch, cols: usize, cutoff: f64) -> bool {
    let c2 = cutoff * cutoff;
    let RowScratch { fx, fy, cut, kept, .. } = s;
    let (fx, fy, cut, kept) = (&fx[..cols], &fy[..cols], &mut cut[..cols], &mut kept[..cols]);
    for c in 0..cols {
        cut[c] = fx[c] * fx[c] + fy[c] * fy[c] < c2;
    }
    // The list, skipping eight columns all cut at a time (most of a row far
    // from the UAVs).
    let mut n = 0;
    for (i, eight) in cut.chunks(8).enumerate() {
        if eight.len() == 8 && eight.iter().all(|&x| x) {
            continue;
        }
        for (j, &x) in eight.iter().enumerate() {
            // Written at every column, kept (n moves on) where not cut: n <= c.
            kept[n] = (8 * i + j) as u32;
            n += !x as usize;
        }
    }
    s.n_kept = n;
    n < cols
}

/// Eq 10 with the fast physics: see the module's note. The same bits as
/// computing each row in turn with the cut cells given the weights of no
/// force (every G of a kept cell by the vector evaluation, [`g_rows_span`]).
#[inline(always)]
pub(super) fn predict_cut(p: &[f64], shape: FineShape, l_tmax: f64, f: &CutForces<'_>, s: &mut RowScratch, out: &mut [f64]) {
    let FineShape { rows, cols, cell } = shape;
    s.reset(cols);
    still_weights(shape, l_tmax, s);
    let mut k = std::mem::take(&mut s.cells);
    // Block by block of rows, each of about BLOCK kept cells (so that the
    // run's vectors stay in the cache); the ring of source rows carries over.
    let mut r0 = 0;
    while r0 < rows {
        let r1 = kept_forces(p, shape, f, s, &mut k, r0);
        // 2. Eq 5, 8 and 9 for all the block's kept cells at once.
        let n = k.fx.len();
        if n > 0 {
            for v in [&mut k.sx, &mut k.sy, &mut k.inv] {
                v.resize(n, 0.0);
            }
            for v in [&mut k.gx, &mut k.gy] {
                v.resize(5 * n, 0.0);
            }
            let KeptCells { fx, fy, sx, sy, inv, gx, gy, .. } = &mut k;
            z_run(ZRun { fx, fy, sx, sy, inv, gx, gy, stride: n }, 0, n, cell, l_tmax);
            g_rows_span(&mut k.gx, n, 0, n);
            g_rows_span(&mut k.gy, n, 0, n);
            kept_weights(&mut k, rows, cols);
        }
        // 3. The block's rows, summed as the exact path sums them.
        for r in r0..r1 {
            let p_row = &p[r * cols..(r + 1) * cols];
            let src = r % 3;
            s.ring[src].live = false;
            s.ring[src].edges.clear();
            let edges = f.mask.map_or(&[][..], |m| m.edge_cols(r));
            match k.kind[r - r0] {
                RowKind::Zero => {
                    if r >= 1 {
                        emit_row(s, r - 1, rows, cols, &mut out[(r - 1) * cols..r * cols]);
                    }
                    continue;
                }
                RowKind::Whole => {
                    force_row(f.field, f.poses, r, s);
                    row_g(s, cols, cell, l_tmax);
                    row_weights(p_row, s, cols, r, rows, edges);
                }
                RowKind::Cut => {
                    // The y weights are kept only where masked edges read them.
                    let wy = !edges.is_empty();
                    still_row(p_row, s, cols, r, rows, wy);
                    put_kept(p_row, s, &k, r, r - r0, cols, wy);
                    let src = &mut s.ring[r % 3];
                    src.live = true;
                    src.clear_edges(edges);
                }
            }
            if let (Some(m), false) = (f.mask, edges.is_empty()) {
                edge_terms(p_row, r, s, m, edges);
            }
            if r >= 1 {
                emit_row(s, r - 1, rows, cols, &mut out[(r - 1) * cols..r * cols]);
            }
        }
        r0 = r1;
    }
    if rows >= 1 {
        emit_row(s, rows - 1, rows, cols, &mut out[(rows - 1) * cols..rows * cols]);
    }
    s.cells = k;
}

/// Kept cells per block of rows: about this many (a block ends after the row that reaches it).
const BLOCK: usize = 2048;

/// Phase 1 of [`predict_cut`] for the block of rows from `r0`: the forces of
/// each row with mass and its cells not cut, into `k`, until BLOCK cells
/// are kept; the end of the block.
#[inline(always)]
fn kept_forces(p: &[f64], shape: FineShape, f: &CutForces<'_>, s: &mut RowScratch, k: &mut KeptCells, r0: usize) -> usize {
    let FineShape { rows, cols, .. } = shape;
    for v in [&mut k.fx, &mut k.fy] {
        v.clear();
    }
    for v in [&mut k.row, &mut k.col] {
        v.clear();
    }
    k.start.clear();
    k.kind.clear();
    let mut r = r0;
    while r < rows && k.fx.len() < BLOCK {
        k.start.push(k.fx.len());
        if p[r * cols..(r + 1) * cols].iter().all(|&v| v == 0.0) {
            k.kind.push(RowKind::Zero);
        } else {
            force_row(f.field, f.poses, r, s);
            // Two rows ahead: little is computed between two rows' forces here.
            f.field.prefetch_row(f.poses, r + 2, cols);
            if !mark_cut(s, cols, f.cutoff) {
                k.kind.push(RowKind::Whole);
            } else {
                k.kind.push(RowKind::Cut);
                // Grown once, then written in place (no push per cell).
                let (at, kept) = (k.fx.len(), &s.kept[..s.n_kept]);
                let end = at + kept.len();
                k.fx.resize(end, 0.0);
                k.fy.resize(end, 0.0);
                k.row.resize(end, r as u32);
                k.col.resize(end, 0);
                let (fx, fy, col) = (&mut k.fx[at..end], &mut k.fy[at..end], &mut k.col[at..end]);
                for (i, &c) in kept.iter().enumerate() {
                    fx[i] = s.fx[c as usize];
                    fy[i] = s.fy[c as usize];
                    col[i] = c;
                }
            }
        }
        r += 1;
    }
    k.start.push(k.fx.len());
    r
}

/// Fast physics: the whole of row r takes the weights of no force.
#[inline(always)]
fn still_row(p_row: &[f64], s: &mut RowScratch, cols: usize, r: usize, rows: usize, keep_wy: bool) {
    let RowScratch { still, ring, wy, .. } = s;
    let (swx, swy) = &still[row_class(r, rows)];
    let src = &mut ring[r % 3];
    let p_row = &p_row[..cols];
    for k in 0..3 {
        let (wx, sw) = (&mut src.wx[k][1..cols + 1], &mut src.sw[k][1..cols + 1]);
        let (sx, sy) = (&swx[k][1..cols + 1], &swy[k][..cols]);
        wx.copy_from_slice(sx);
        for c in 0..cols {
            sw[c] = p_row[c] * sy[c];
        }
        if keep_wy {
            wy[k][..cols].copy_from_slice(sy);
        }
    }
}

/// Fast physics: Eq 8-9 for every kept cell (its G values in `k.gx`, `k.gy`).
#[inline(always)]
fn kept_weights(k: &mut KeptCells, rows: usize, cols: usize) {
    let n = k.fx.len();
    let [g0, g1, g2, g3, g4] = five(&k.gx, n);
    let [h0, h1, h2, h3, h4] = five(&k.gy, n);
    let (row, col) = (&k.row[..n], &k.col[..n]);
    for v in k.w.iter_mut() {
        v.resize(n, 0.0);
    }
    let [w0, w1, w2, v0, v1, v2] = &mut k.w;
    let (w0, w1, w2, v0, v1, v2) = (&mut w0[..n], &mut w1[..n], &mut w2[..n], &mut v0[..n], &mut v1[..n], &mut v2[..n]);
    let (last_row, last_col) = (rows as u32 - 1, cols as u32 - 1);
    for i in 0..n {
        // Offsets outside the map take no mass (Eq 9 at the border).
        let lx = if col[i] > 0 { 1.0 } else { 0.0 };
        let rx = if col[i] < last_col { 1.0 } else { 0.0 };
        let ty = if row[i] > 0 { 1.0 } else { 0.0 };
        let by = if row[i] < last_row { 1.0 } else { 0.0 };
        let (x, v) = cell_weights([g0[i], g1[i], g2[i], g3[i], g4[i]], [h0[i], h1[i], h2[i], h3[i], h4[i]], [lx, rx, ty, by]);
        (w0[i], w1[i], w2[i]) = (x[0], x[1], x[2]);
        (v0[i], v1[i], v2[i]) = (v[0], v[1], v[2]);
    }
}

/// Fast physics: row r's kept cells take their weights (and mass times the
/// y weights); `i`: the row's place in the block.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn put_kept(p_row: &[f64], s: &mut RowScratch, k: &KeptCells, r: usize, i: usize, cols: usize, keep_wy: bool) {
    let (a, b) = (k.start[i], k.start[i + 1]);
    let col = &k.col[a..b];
    let RowScratch { ring, wy, .. } = s;
    let src = &mut ring[r % 3];
    let p_row = &p_row[..cols];
    for j in 0..3 {
        let (w, v) = (&k.w[j][a..b], &k.w[3 + j][a..b]);
        let (wx, sw) = (&mut src.wx[j][1..cols + 1], &mut src.sw[j][1..cols + 1]);
        for (i, &c) in col.iter().enumerate() {
            let c = c as usize;
            wx[c] = w[i];
            sw[c] = p_row[c] * v[i];
        }
        if keep_wy {
            let wy = &mut wy[j][..cols];
            for (i, &c) in col.iter().enumerate() {
                wy[c as usize] = v[i];
            }
        }
    }
}

/// The fast physics (`maps.force_cutoff` > 0) as its own functions, so that
/// its code does not share one function with the exact path's.
pub(super) fn fast_forces<'a>(forces: &Forces<'a>, shape: FineShape) -> Option<CutForces<'a>> {
    match forces {
        Forces::Field { field, poses, mask, cutoff } if *cutoff > 0.0 && shape.rows > 0 && !super::tests::cut_by_zero_force() => {
            Some(CutForces { field, poses, mask: *mask, cutoff: *cutoff })
        }
        _ => None,
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
pub(super) unsafe fn predict_cut_avx2(p: &[f64], shape: FineShape, l_tmax: f64, f: &CutForces<'_>, s: &mut RowScratch, out: &mut [f64]) {
    predict_cut(p, shape, l_tmax, f, s, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
pub(super) unsafe fn predict_cut_avx512(p: &[f64], shape: FineShape, l_tmax: f64, f: &CutForces<'_>, s: &mut RowScratch, out: &mut [f64]) {
    predict_cut(p, shape, l_tmax, f, s, out)
}
