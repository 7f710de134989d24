//! The fast evaluation: one prediction of the probability map over the horizon
//! per planning step, shared by all candidates. A candidate applies its own
//! no-detection factor (Eq 12) to the cells its windows revisit.
//!
//! Eq 12 is a likelihood ratio on the odds: with o = p / (1 - p), a visit
//! without detection maps o to o (1 - P(alarm | target)) / (1 - P(alarm | no
//! target)): (1 - p^D) / (1 - p^F) with the paper's likelihood, 1 - p^D with
//! the consistent one (maps::likelihood). A candidate keeps the
//! product of these factors per mission cell and applies it to the shared map's
//! odds; so its evidence is exact Bayes on the shared prediction, but does not
//! move with the targets (the rollout mode moves it). Certainty and response,
//! which Eq 10 does not move, are tracked exactly, with lazy decay (Eq 15, 18).

use super::problem::{EvalScratch, PlanProblem};
use crate::grid::STAY;
use crate::maps::{cap_at_one, certainty_visit, predict_with_field_cut, RowScratch};

/// The shared maps p^-(t_{k+q}), q = 1..=N_K, driven by `driving` (the
/// previous plan shifted by one step) or by UAVs holding their cells.
pub(super) fn base_sequence(pb: &PlanProblem, driving: Option<&[u8]>) -> Vec<Vec<f64>> {
    let g = &pb.grid;
    let nk = pb.horizon;
    let mut poses = pb.uavs.clone();
    for (i, p) in poses.iter_mut().enumerate() {
        if !pb.searching.contains(&i) {
            p.control = STAY;
        }
    }
    let mut p = pb.maps.prob.clone();
    let mut p2 = vec![0.0; p.len()];
    let mut rows = RowScratch::default();
    let mut out = Vec::with_capacity(nk);
    for q in 0..nk {
        for (si, &uav) in pb.searching.iter().enumerate() {
            let u = driving.map_or(STAY, |d| d[si * nk + q] as usize);
            let next = g.apply(poses[uav].cell, u).filter(|&c| poses.iter().all(|o| o.cell != c) || c == poses[uav].cell);
            match next {
                Some(c) => {
                    poses[uav].cell = c;
                    poses[uav].control = u;
                }
                None => poses[uav].control = STAY,
            }
        }
        if pb.predict {
            predict_with_field_cut(&p, g, &pb.field, &pb.visible(&poses), pb.l_tmax, pb.force_cutoff, &mut p2, &mut rows);
            cap_at_one(&mut p2);
            std::mem::swap(&mut p, &mut p2);
        }
        out.push(p.clone());
    }
    out
}

/// A candidate's own state of one mission cell, once its windows have covered it.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct CellState {
    /// chi and psi after the step `stamp` (0: never covered; then unused).
    chi: f64,
    psi: f64,
    /// The product of Eq 12's odds factors of the candidate's visits.
    factor: f64,
    stamp: u32,
}

/// The shared maps of every step packed by mission cell, the steps of one
/// cell side by side (a UAV's window covers mostly the same cells from one
/// step to the next, so its reads stay close): for cell c and step q
/// (0-based), at `b = 2 g (c N_K + q)`, its g = gamma_T^2 fine values at
/// `[b, b + g)` and their odds at `[b + g, b + 2 g)`.
pub(super) fn pack(grid: &crate::grid::Grid, base: &[Vec<f64>]) -> Vec<f64> {
    let (gt, mx) = (grid.gamma_t, grid.mx);
    let (g, nk) = (gt * gt, base.len());
    let mut out = vec![0.0; 2 * g * nk * grid.n_cells()];
    for c in 0..grid.n_cells() {
        let (row, col) = grid.row_col(c);
        for (q, b) in base.iter().enumerate() {
            let at = 2 * g * (c * nk + q);
            for i in 0..gt {
                for j in 0..gt {
                    let p = b[(row * gt + i) * mx + col * gt + j];
                    out[at + i * gt + j] = p;
                    out[at + g + i * gt + j] = p / (1.0 - p);
                }
            }
        }
    }
    out
}

/// Eq 20 and 22's products over a mission cell's fine cells (`cell`: the
/// packed values, then their odds): the shared map, with the candidate's
/// no-detection evidence (a likelihood ratio K on the odds O) where it looked
/// before. With evidence, 1 - p^D p = (1 + K O (1 - p^D)) / (1 + K O) and
/// 1 - (1 - chi) p = (1 + K O chi) / (1 + K O).
#[inline(always)]
fn cell_products<const G: usize>(cell: &[f64], k: f64, p_d: f64, x: f64) -> (f64, f64) {
    // G fine cells per mission cell, known at compile time (0: read from the slice).
    let g = if G > 0 { G } else { cell.len() / 2 };
    let (values, odds) = (&cell[..g], &cell[g..2 * g]);
    let (mut e, mut h) = (1.0, 1.0);
    if k == 1.0 {
        for &v in values {
            e *= 1.0 - v * p_d; // Eq 20
            h *= 1.0 - v * (1.0 - x); // Eq 22
        }
        return (e, h);
    }
    let (mut num_e, mut num_h, mut den) = (1.0, 1.0, 1.0);
    for &o in odds {
        let ko = k * o;
        num_e *= 1.0 + ko * (1.0 - p_d);
        num_h *= 1.0 + ko * x;
        den *= 1.0 + ko;
    }
    if den.is_finite() {
        let inv = 1.0 / den;
        return (num_e * inv, num_h * inv);
    }
    // A fine cell at p = 1 (infinite odds): use the values themselves.
    for &o in odds {
        let ko = k * o;
        let v = if ko.is_finite() { ko / (1.0 + ko) } else { 1.0 };
        e *= 1.0 - v * p_d;
        h *= 1.0 - v * (1.0 - x);
    }
    (e, h)
}

/// J of one candidate (a batch of one: [`evaluate_sorted`]).
pub(super) fn evaluate(pb: &PlanProblem, controls: &[u8], s: &mut EvalScratch) -> f64 {
    let mut out = Vec::with_capacity(1);
    evaluate_sorted(pb, &[controls], s, &mut out);
    out[0]
}

/// How many first steps two candidates share (every searching UAV's control the same).
#[inline]
fn common_steps(a: &[u8], b: &[u8], nk: usize, ns: usize) -> usize {
    (0..nk).take_while(|&q| (0..ns).all(|si| a[si * nk + q] == b[si * nk + q])).count()
}

/// Candidates in the order of their steps: all UAVs' first controls, then
/// their second ones, ...; so that those sharing first steps are neighbours.
pub(crate) fn cmp_steps(a: &[u8], b: &[u8], nk: usize, ns: usize) -> std::cmp::Ordering {
    for q in 0..nk {
        for si in 0..ns {
            let o = a[si * nk + q].cmp(&b[si * nk + q]);
            if o.is_ne() {
                return o;
            }
        }
    }
    a.len().cmp(&b.len())
}

/// J of each candidate of `plans` (appended to `out`, in order). Candidates
/// that share their first steps share those steps' work: the walk keeps the
/// state after each step of the current candidate (UAV cells, the sums of
/// Eq 20, 22, 23, and an undo log of the cells' states), and the next one
/// resumes after the steps it shares. Each candidate's J is computed by the
/// very same operations, in the same order, as alone, so the values are the
/// same to the bit in any order; sorted with [`cmp_steps`], most is shared.
pub(super) fn evaluate_sorted(pb: &PlanProblem, plans: &[&[u8]], s: &mut EvalScratch, out: &mut Vec<f64>) {
    // Specialised for the common gamma_T, so that the fine-cell loops unroll.
    match pb.grid.gamma_t {
        1 => walk::<1>(pb, plans, s, out),
        2 => walk::<4>(pb, plans, s, out),
        3 => walk::<9>(pb, plans, s, out),
        _ => walk::<0>(pb, plans, s, out),
    }
}

/// Undo the cells' changes logged after `mark` (the log: cells and their states before).
#[inline]
fn rewind(cells: &mut [CellState], undo: &mut (Vec<u32>, Vec<CellState>), mark: usize) {
    let (at, old) = undo;
    debug_assert_eq!(at.len(), old.len());
    for (&c, st) in at[mark..].iter().zip(&old[mark..]).rev() {
        cells[c as usize] = *st;
    }
    at.truncate(mark);
    old.truncate(mark);
}

/// The walk of [`evaluate_sorted`] with G = gamma_T^2 fine cells per mission cell (0: any).
fn walk<const G: usize>(pb: &PlanProblem, plans: &[&[u8]], s: &mut EvalScratch, out: &mut Vec<f64>) {
    let g = &pb.grid;
    let (nk, ns, n_cells) = (pb.horizon, pb.searching.len(), g.n_cells());
    if s.cells.len() != n_cells {
        s.cells = vec![CellState { factor: 1.0, ..CellState::default() }; n_cells];
    }
    assert!(pb.maps.certainty.len() == n_cells && pb.maps.response.len() == n_cells && s.cells.len() == n_cells);
    let g2 = if G > 0 { 2 * G } else { 2 * g.gamma_t * g.gamma_t };
    assert_eq!(pb.packed.len(), g2 * nk * n_cells);
    // Each searching UAV's sensor, in `searching` order.
    let sensors: Vec<&super::Sensor> = pb.searching.iter().map(|&i| &pb.sensors[i]).collect();
    for sn in &sensors {
        let n = sn.window.side() * sn.window.side();
        assert!(sn.window_p_d.len() == n && sn.miss_odds.len() == n && sn.miss_response.len() == n);
    }
    let halves: Vec<i64> = sensors.iter().map(|sn| sn.window.half as i64).collect();
    // (row, col) of each searching UAV after step d at [d * ns, (d + 1) * ns)
    // (no divisions in the loop), the sums of Eq 20, 22, 23 after step d, and
    // the undo log's length after step d, for the steps of the current candidate.
    let mut rcs = vec![(0i64, 0i64); (nk + 1) * ns];
    for (p, &i) in rcs.iter_mut().zip(&pb.searching) {
        let (r, c) = g.row_col(pb.uavs[i].cell);
        *p = (r as i64, c as i64);
    }
    let mut sums = vec![[0.0f64; 3]; nk + 1];
    let mut marks = vec![0usize; nk + 1];
    s.undo.0.clear();
    s.undo.1.clear();
    let mut prev: Option<&[u8]> = None;
    for &controls in plans {
        debug_assert_eq!(controls.len(), nk * ns);
        let shared = prev.map_or(0, |p| common_steps(p, controls, nk, ns));
        rewind(&mut s.cells, &mut s.undo, marks[shared]);
        for q in shared + 1..=nk {
            let (before, after) = rcs.split_at_mut(q * ns);
            let rc = &mut after[..ns];
            rc.copy_from_slice(&before[(q - 1) * ns..]);
            let mut j = sums[q - 1];
            step::<G>(pb, &sensors, &halves, controls, q, rc, s, &mut j);
            sums[q] = j;
            marks[q] = s.undo.0.len();
        }
        let [j_e, j_h, j_r] = sums[nk];
        let j_g = pb.guidance_term(&rcs[nk * ns..]);
        out.push(pb.combine(j_e, j_h, j_r, j_g, controls));
        prev = Some(controls);
    }
    rewind(&mut s.cells, &mut s.undo, 0);
}

/// Step q (1-based) of a candidate: move the UAVs (`rc`, their cells after
/// step q - 1), add each window's terms of Eq 20, 22, 23 to `j` and record
/// the no-detection updates in the cells' states (the old states in the undo log).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn step<const G: usize>(
    pb: &PlanProblem,
    sensors: &[&super::Sensor],
    halves: &[i64],
    controls: &[u8],
    q: usize,
    rc: &mut [(i64, i64)],
    s: &mut EvalScratch,
    j: &mut [f64; 3],
) {
    let g = &pb.grid;
    let (nk, n_cells, gt) = (pb.horizon, g.n_cells(), g.gamma_t);
    let (chi0, psi0) = (&pb.maps.certainty, &pb.maps.response);
    let [mut j_e, mut j_h, mut j_r] = *j;
    for (si, p) in rc.iter_mut().enumerate() {
        let (dc, dr) = crate::grid::CONTROL_STEPS[controls[si * nk + q - 1] as usize];
        *p = (p.0 + dr as i64, p.1 + dc as i64);
        debug_assert!(p.0 >= 0 && p.1 >= 0 && p.0 < g.ny as i64 && p.1 < g.nx as i64, "candidate controls are legal");
    }
    let packed = &pb.packed;
    let g2 = if G > 0 { 2 * G } else { 2 * gt * gt };
    let (dh, dr2) = (pb.pow_h[q - 1], pb.pow_r2[q - 1]);
    let w = pb.omega[q];
    // Windows of different UAVs that overlap this step must all read the
    // maps before any of this step's updates: then two passes; else one.
    let overlap = rc.iter().enumerate().any(|(a, p)| {
        rc[a + 1..].iter().enumerate().any(|(b, o)| (p.0 - o.0).abs().max((p.1 - o.1).abs()) <= halves[a] + halves[a + 1 + b])
    });
    for pass in 0..if overlap { 2 } else { 1 } {
        let (read, write) = if overlap { (pass == 0, pass == 1) } else { (true, true) };
        for (si, &(ur, uc)) in rc.iter().enumerate() {
            let (ur, uc) = (ur as usize, uc as usize);
            let sn = sensors[si];
            let (half, side, p_ds) = (halves[si], sn.window.side(), &sn.window_p_d);
            let (mut e, mut h, mut r) = (1.0, 1.0, 1.0);
            // The window's rows and columns inside the grid.
            let (r0, r1) = ((ur as i64 - half).max(0) as usize, ((ur as i64 + half) as usize).min(g.ny - 1));
            let (c0, c1) = ((uc as i64 - half).max(0) as usize, ((uc as i64 + half) as usize).min(g.nx - 1));
            for row in r0..=r1 {
                let krow = (row + half as usize - ur) * side;
                for col in c0..=c1 {
                    let k = krow + col + half as usize - uc;
                    let c = row * g.nx + col;
                    debug_assert!(k < side * side && c < n_cells);
                    // SAFETY: the window place k < side^2 and the cell c < n_cells
                    // (row <= r1 < ny, col <= c1 < nx); every array indexed below
                    // was checked to have those lengths by `walk`.
                    let (p_d, miss_odds, miss_psi, st, chi_0, psi_0) = unsafe {
                        (
                            *p_ds.get_unchecked(k),
                            *sn.miss_odds.get_unchecked(k),
                            *sn.miss_response.get_unchecked(k),
                            s.cells.get_unchecked_mut(c),
                            *chi0.get_unchecked(c),
                            *psi0.get_unchecked(c),
                        )
                    };
                    let t = st.stamp as usize;
                    // chi^- and psi^- of step q: the state after step q - 1
                    // (or already updated this step by another UAV, pass 2).
                    let (x, y) = if t == q {
                        (st.chi, st.psi)
                    } else if t == 0 {
                        (chi_0 * dh, psi_0 * dr2)
                    } else {
                        (st.chi * pb.pow_h[q - 1 - t], st.psi * pb.pow_r2[q - 1 - t])
                    };
                    if read {
                        // SAFETY: packed holds g2 values per cell and step for n_cells cells and nk steps (q <= nk).
                        let at = g2 * (c * nk + q - 1);
                        let cell = unsafe { packed.get_unchecked(at..at + g2) };
                        let (ce, ch) = cell_products::<G>(cell, st.factor, p_d, x);
                        e *= ce;
                        h *= ch;
                        r *= 1.0 - y * p_d; // Eq 23
                    }
                    if write {
                        // No detection: Eq 12 as an odds factor, Eq 14, Eq 17.
                        // The state before this step, once (another UAV may have written it this step).
                        if t != q {
                            s.undo.0.push(c as u32);
                            s.undo.1.push(*st);
                        }
                        st.factor *= miss_odds;
                        st.chi = certainty_visit(x, p_d);
                        st.psi = y * miss_psi;
                        st.stamp = q as u32;
                    }
                }
            }
            if read {
                j_e += w * e;
                j_h += w * h;
                j_r += w * r;
            }
        }
    }
    *j = [j_e, j_h, j_r];
}
