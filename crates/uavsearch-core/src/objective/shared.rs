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

/// A step's shared map packed by mission cell: for cell c, its g = gamma_T^2
/// fine values at `[2 g c, 2 g c + g)` and their odds at `[2 g c + g, 2 g (c + 1))`.
pub(super) fn pack(grid: &crate::grid::Grid, base: &[f64]) -> Vec<f64> {
    let (gt, mx) = (grid.gamma_t, grid.mx);
    let g = gt * gt;
    let mut out = vec![0.0; 2 * g * grid.n_cells()];
    for c in 0..grid.n_cells() {
        let (row, col) = grid.row_col(c);
        for i in 0..gt {
            for j in 0..gt {
                let p = base[(row * gt + i) * mx + col * gt + j];
                out[2 * g * c + i * gt + j] = p;
                out[2 * g * c + g + i * gt + j] = p / (1.0 - p);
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

pub(super) fn evaluate(pb: &PlanProblem, controls: &[u8], s: &mut EvalScratch) -> f64 {
    // Specialised for the common gamma_T, so that the fine-cell loops unroll.
    match pb.grid.gamma_t {
        1 => evaluate_with::<1>(pb, controls, s),
        2 => evaluate_with::<4>(pb, controls, s),
        3 => evaluate_with::<9>(pb, controls, s),
        _ => evaluate_with::<0>(pb, controls, s),
    }
}

/// The shared evaluation with G = gamma_T^2 fine cells per mission cell (0: any).
fn evaluate_with<const G: usize>(pb: &PlanProblem, controls: &[u8], s: &mut EvalScratch) -> f64 {
    let g = &pb.grid;
    let nk = pb.horizon;
    if s.cells.len() != g.n_cells() {
        s.cells = vec![CellState { factor: 1.0, ..CellState::default() }; g.n_cells()];
    }
    let (chi0, psi0) = (&pb.maps.certainty, &pb.maps.response);
    let gt = g.gamma_t;
    let n_cells = g.n_cells();
    assert!(chi0.len() == n_cells && psi0.len() == n_cells && s.cells.len() == n_cells);
    // Each searching UAV's sensor, in `searching` order.
    let sensors: Vec<&super::Sensor> = pb.searching.iter().map(|&i| &pb.sensors[i]).collect();
    for sn in &sensors {
        let n = sn.window.side() * sn.window.side();
        assert!(sn.window_p_d.len() == n && sn.miss_odds.len() == n && sn.miss_response.len() == n);
    }
    let halves: Vec<i64> = sensors.iter().map(|sn| sn.window.half as i64).collect();
    // (row, col) of each searching UAV, moved by the controls (no divisions in the loop).
    let mut rc: Vec<(i64, i64)> = pb
        .searching
        .iter()
        .map(|&i| {
            let (r, c) = g.row_col(pb.uavs[i].cell);
            (r as i64, c as i64)
        })
        .collect();
    let (mut j_e, mut j_h, mut j_r) = (0.0, 0.0, 0.0);
    for q in 1..=nk {
        for (si, p) in rc.iter_mut().enumerate() {
            let (dc, dr) = crate::grid::CONTROL_STEPS[controls[si * nk + q - 1] as usize];
            *p = (p.0 + dr as i64, p.1 + dc as i64);
            debug_assert!(p.0 >= 0 && p.1 >= 0 && p.0 < g.ny as i64 && p.1 < g.nx as i64, "candidate controls are legal");
        }
        let packed = &pb.packed[q - 1];
        let g2 = if G > 0 { 2 * G } else { 2 * gt * gt };
        assert_eq!(packed.len(), g2 * n_cells);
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
                        // was checked to have those lengths at the top of the function.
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
                            // SAFETY: packed holds g2 values per cell for n_cells cells.
                            let cell = unsafe { packed.get_unchecked(g2 * c..g2 * (c + 1)) };
                            let (ce, ch) = cell_products::<G>(cell, st.factor, p_d, x);
                            e *= ce;
                            h *= ch;
                            r *= 1.0 - y * p_d; // Eq 23
                        }
                        if write {
                            // No detection: Eq 12 as an odds factor, Eq 14, Eq 17.
                            if t == 0 {
                                s.touched.push(c);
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
    }
    for &c in &s.touched {
        s.cells[c] = CellState { factor: 1.0, ..CellState::default() };
    }
    s.touched.clear();
    let j_g = pb.guidance_term(&rc);
    pb.combine(j_e, j_h, j_r, j_g, controls)
}
