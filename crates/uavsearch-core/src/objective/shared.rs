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
use crate::maps::{cap_at_one, certainty_visit, FieldPrediction, RowScratch};
use crate::model::fastmath::pick;

/// The shared maps p^-(t_{k+q}), q = 1..=N_K, driven by `driving` (the
/// previous plan shifted by one step) or by UAVs holding their cells: each
/// put into `packed` (when given) as soon as it is predicted, while it is in
/// cache; returns the last, p^-(t_{k+N_K}).
pub(super) fn base_sequence(pb: &PlanProblem, driving: Option<&[u8]>, mut packed: Option<&mut Packed>) -> Vec<f64> {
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
            let visible = pb.visible(&poses);
            let eq10 = FieldPrediction { grid: g, field: &pb.field, uavs: &visible, l_tmax: pb.l_tmax, cutoff: pb.force_cutoff };
            eq10.run_on(pb.prediction_threads, &p, &mut p2, &mut rows);
            cap_at_one(&mut p2);
            std::mem::swap(&mut p, &mut p2);
        }
        if let Some(pk) = packed.as_deref_mut() {
            pk.put_step(g, q, &p);
        }
    }
    p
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

/// 64 bytes on a cache line's boundary (the unit of [`Packed`]'s storage).
#[repr(C, align(64))]
#[derive(Clone, Copy, Debug, Default)]
struct Line([f64; 8]);

/// The shared maps of the horizon packed by mission cell, then step: for
/// cell c and step q (0-based), its g = gamma_T^2 fine values of `base[q]`
/// and then their odds p / (1 - p), at `[(c N_K + q) 2 g, (c N_K + q + 1) 2 g)`.
/// A window reads a cell at step after step, so its next read is the next
/// 2 g values (one cache line for gamma_T = 2, the storage aligned to lines).
#[derive(Clone, Debug, Default)]
pub struct Packed {
    lines: Vec<Line>,
    len: usize,
    nk: usize,
}

impl Packed {
    /// Room for `nk` steps of the grid's maps, each filled by [`Packed::put_step`].
    pub(super) fn with_steps(grid: &crate::grid::Grid, nk: usize) -> Self {
        let g = grid.gamma_t * grid.gamma_t;
        let len = 2 * g * grid.n_cells() * nk;
        Packed { lines: vec![Line::default(); len.div_ceil(8)], len, nk }
    }

    /// The map `b` (fine cells, row-major) of step q (0-based): read row by
    /// row, each fine value and its odds put in its mission cell's place.
    pub(super) fn put_step(&mut self, grid: &crate::grid::Grid, q: usize, b: &[f64]) {
        let (gt, mx, nx, nk) = (grid.gamma_t, grid.mx, grid.nx, self.nk);
        let g = gt * gt;
        assert!(q < nk && b.len() == mx * grid.my && mx == nx * gt);
        let flat = self.flat_mut();
        for (fr, line) in b.chunks_exact(mx).enumerate() {
            let (row, i) = (fr / gt, fr % gt);
            for (col, fine) in line.chunks_exact(gt).enumerate() {
                // The cell's place for step q, then fine row i of its values and of their odds.
                let at = ((row * nx + col) * nk + q) * 2 * g + i * gt;
                for (j, &p) in fine.iter().enumerate() {
                    flat[at + j] = p;
                    flat[at + g + j] = p / (1.0 - p);
                }
            }
        }
    }

    /// The values, as one slice.
    #[inline(always)]
    pub(super) fn flat(&self) -> &[f64] {
        // SAFETY: `lines` holds 8 len.div_ceil(8) >= len f64 values, contiguous (repr(C)).
        unsafe { std::slice::from_raw_parts(self.lines.as_ptr() as *const f64, self.len) }
    }

    fn flat_mut(&mut self) -> &mut [f64] {
        // SAFETY: as in `flat`.
        unsafe { std::slice::from_raw_parts_mut(self.lines.as_mut_ptr() as *mut f64, self.len) }
    }

    /// Steps held (N_K).
    pub(super) fn steps(&self) -> usize {
        self.nk
    }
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

/// Where an evaluation starts ([`super::prefix`]): after step `from` (0: at
/// t_k) of another candidate whose controls of steps 1..=from are this one's,
/// with that candidate's running sums of J_E, J_H and J_R after step `from`.
/// Those steps' reads (Eq 20-23) are not repeated: only the updates of the
/// cell states they leave (Eq 12, 14, 17) are replayed ([`super::prefix::replay`]). The
/// sums are accumulated in the same order either way, so J is the same bits.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Resume {
    pub from: usize,
    pub sums: [f64; 3],
}

pub(super) fn evaluate(pb: &PlanProblem, controls: &[u8], s: &mut EvalScratch) -> f64 {
    evaluate_on(crate::isa::best(), pb, controls, s, Resume::default())
}

/// [`evaluate`] resumed after a shared prefix (`at`); the running sums after
/// each step computed are left in `s.sums[q]`.
pub(super) fn evaluate_resumed(pb: &PlanProblem, controls: &[u8], s: &mut EvalScratch, at: Resume) -> f64 {
    evaluate_on(crate::isa::best(), pb, controls, s, at)
}

/// [`evaluate_resumed`] by the build of `isa` (the tests run each; all give the same bits).
pub(super) fn evaluate_on(isa: crate::isa::Isa, pb: &PlanProblem, controls: &[u8], s: &mut EvalScratch, at: Resume) -> f64 {
    use crate::isa::Isa;
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `isa::available` has checked the features of each build.
        Isa::Avx512 if crate::isa::available(isa) => unsafe { evaluate_avx512(pb, controls, s, at) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above.
        Isa::Avx2 if crate::isa::available(isa) => unsafe { evaluate_avx2(pb, controls, s, at) },
        _ => evaluate_portable(pb, controls, s, at),
    }
}

/// The evaluation without vector instructions (and, in the tests, the
/// reference the vector builds are checked against bit for bit).
pub(super) fn evaluate_portable(pb: &PlanProblem, controls: &[u8], s: &mut EvalScratch, at: Resume) -> f64 {
    // Specialised for the common gamma_T, so that the fine-cell loops unroll.
    match pb.grid.gamma_t {
        1 => evaluate_with::<1, false>(pb, controls, s, at),
        2 => evaluate_with::<4, false>(pb, controls, s, at),
        3 => evaluate_with::<9, false>(pb, controls, s, at),
        _ => evaluate_with::<0, false>(pb, controls, s, at),
    }
}

/// The SIMD evaluation (a window cell's products in vector lanes, [`lanes`]).
#[inline(always)]
fn evaluate_simd(pb: &PlanProblem, controls: &[u8], s: &mut EvalScratch, at: Resume) -> f64 {
    match pb.grid.gamma_t {
        1 => evaluate_with::<1, true>(pb, controls, s, at),
        2 => evaluate_with::<4, true>(pb, controls, s, at),
        3 => evaluate_with::<9, true>(pb, controls, s, at),
        _ => evaluate_with::<0, true>(pb, controls, s, at),
    }
}

/// The same evaluation, compiled for AVX2 with the products of a window
/// cell in vector lanes ([`lanes`]): the same operations on the same values
/// in the same order, so bit for bit the same J.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn evaluate_avx2(pb: &PlanProblem, controls: &[u8], s: &mut EvalScratch, at: Resume) -> f64 {
    evaluate_simd(pb, controls, s, at)
}

/// [`evaluate_avx2`] compiled for AVX-512 (the compiler's own loops and
/// registers are wider; the lanes and every float operation are the same).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
unsafe fn evaluate_avx512(pb: &PlanProblem, controls: &[u8], s: &mut EvalScratch, at: Resume) -> f64 {
    evaluate_simd(pb, controls, s, at)
}

/// chi^- and psi^- of a cell at step q, and whether no window covered it
/// before: the state after step q - 1 (or already updated this step by
/// another UAV, pass 2), decayed since: by eta^(q - 1 - t) after step t, by 1
/// if t = q, and from t_k (eta^(q - 1)) if never covered (t = 0). Selected
/// without a branch (exactly those values).
#[inline(always)]
pub(super) fn before_visit(st: &CellState, chi_0: f64, psi_0: f64, decay_h: &[f64], decay_r: &[f64], q: usize) -> (f64, f64, bool) {
    let t = st.stamp as usize;
    debug_assert!(t <= q && q < decay_h.len() && q < decay_r.len());
    let fresh = t == 0;
    // SAFETY: t <= q < the decays' lengths (checked by the callers: N_K + 1 values).
    let (kh, kr) = unsafe { (*decay_h.get_unchecked(q - t), *decay_r.get_unchecked(q - t)) };
    (pick(fresh, chi_0, st.chi) * kh, pick(fresh, psi_0, st.psi) * kr, fresh)
}

/// The rows r0..=r1 and columns c0..=c1 of a window of half-width `half`
/// at the mission cell (row, col), cut by the grid's edges.
#[inline(always)]
pub(super) fn window_bounds(g: &crate::grid::Grid, (row, col): (i64, i64), half: i64) -> (usize, usize, usize, usize) {
    let (r0, r1) = ((row - half).max(0) as usize, ((row + half) as usize).min(g.ny - 1));
    let (c0, c1) = ((col - half).max(0) as usize, ((col + half) as usize).min(g.nx - 1));
    (r0, r1, c0, c1)
}

/// A window's visit without detection at step q: Eq 12 as an odds factor, Eq 14, Eq 17.
#[inline(always)]
pub(super) fn visit(st: &mut CellState, x: f64, y: f64, p_d: f64, miss_odds: f64, miss_psi: f64, q: usize) {
    st.factor *= miss_odds;
    st.chi = certainty_visit(x, p_d);
    st.psi = y * miss_psi;
    st.stamp = q as u32;
}

/// The shared evaluation with G = gamma_T^2 fine cells per mission cell (0:
/// any); with `SIMD` (only inside [`evaluate_avx2`] and [`evaluate_avx512`]) a window cell's three
/// factors are formed in the lanes of one vector ([`lanes::window_cell`]).
#[inline(always)]
fn evaluate_with<const G: usize, const SIMD: bool>(pb: &PlanProblem, controls: &[u8], s: &mut EvalScratch, at: Resume) -> f64 {
    let g = &pb.grid;
    let nk = pb.horizon;
    assert!(at.from <= nk);
    s.sums.clear();
    s.sums.resize(nk + 1, [0.0; 3]);
    s.sums[at.from] = at.sums;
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
    s.overlaps.clear();
    s.overlaps.resize(rc.len(), false);
    if s.touched.len() != n_cells + 1 {
        s.touched = vec![0; n_cells + 1];
    }
    let mut n_touched = 0;
    // decay[j]: 1 for j = 0, eta^(j - 1) for j = 1..=N_K (Eq 15, 18 lazily).
    let decay_h: Vec<f64> = std::iter::once(1.0).chain(pb.pow_h[..nk].iter().copied()).collect();
    let decay_r: Vec<f64> = std::iter::once(1.0).chain(pb.pow_r2[..nk].iter().copied()).collect();
    assert!(decay_h.len() == nk + 1 && decay_r.len() == nk + 1);
    let packed = pb.packed.flat();
    assert!(pb.packed.steps() == nk && packed.len() == n_cells * nk * if G > 0 { 2 * G } else { 2 * gt * gt });
    if at.from > 0 {
        n_touched = super::prefix::replay(pb, controls, s, at.from, &decay_h, &decay_r, &mut rc);
    }
    let [mut j_e, mut j_h, mut j_r] = at.sums;
    for q in at.from + 1..=nk {
        for (si, p) in rc.iter_mut().enumerate() {
            let (dc, dr) = crate::grid::CONTROL_STEPS[controls[si * nk + q - 1] as usize];
            *p = (p.0 + dr as i64, p.1 + dc as i64);
            debug_assert!(p.0 >= 0 && p.1 >= 0 && p.0 < g.ny as i64 && p.1 < g.nx as i64, "candidate controls are legal");
        }
        let g2 = if G > 0 { 2 * G } else { 2 * gt * gt };
        let w = pb.omega[q];
        // Windows of different UAVs that overlap this step must all read the
        // maps before any of this step's updates: they read in a first pass
        // and update in a second. A window that overlaps no other shares no
        // cell, so it reads and updates in the first pass (the reads, and so
        // the sums, stay in UAV order).
        for (a, p) in rc.iter().enumerate() {
            s.overlaps[a] = rc.iter().enumerate().any(|(b, o)| b != a && (p.0 - o.0).abs().max((p.1 - o.1).abs()) <= halves[a] + halves[b]);
        }
        let overlap = s.overlaps[..rc.len()].iter().any(|&o| o);
        for pass in 0..if overlap { 2 } else { 1 } {
            for (si, &(ur, uc)) in rc.iter().enumerate() {
                let (read, write) = if s.overlaps[si] { (pass == 0, pass == 1) } else { (pass == 0, pass == 0) };
                if !read && !write {
                    continue;
                }
                let (ur, uc) = (ur as usize, uc as usize);
                let sn = sensors[si];
                let (half, side, p_ds) = (halves[si], sn.window.side(), &sn.window_p_d);
                let (mut e, mut h, mut r) = (1.0, 1.0, 1.0);
                // SAFETY (here and below): lanes is only used with SIMD, inside evaluate_avx2 or evaluate_avx512.
                #[cfg(target_arch = "x86_64")]
                let mut acc = unsafe { lanes::Acc::ones() };
                // The window's rows and columns inside the grid.
                let (r0, r1, c0, c1) = window_bounds(g, (ur as i64, uc as i64), half);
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
                        let (x, y, fresh) = before_visit(st, chi_0, psi_0, &decay_h, &decay_r, q);
                        if read {
                            // SAFETY: packed holds g2 values per cell and step for n_cells cells and nk steps.
                            let at = (c * nk + q - 1) * g2;
                            let cell = unsafe { packed.get_unchecked(at..at + g2) };
                            #[cfg(target_arch = "x86_64")]
                            if SIMD {
                                // The same cell's values of the next step: a window
                                // that moves one cell keeps most of its cells.
                                // SAFETY: a prefetch reads nothing and cannot fault.
                                unsafe { lanes::prefetch(packed.as_ptr().wrapping_add(at + g2)) };
                            }
                            #[cfg(target_arch = "x86_64")]
                            if SIMD {
                                // SAFETY: SIMD is only set inside evaluate_avx2 or evaluate_avx512 (AVX2 detected).
                                unsafe { acc.mul(lanes::window_cell::<G>(cell, st.factor, p_d, x, 1.0 - y * p_d)) };
                            }
                            if !SIMD {
                                let (ce, ch) = cell_products::<G>(cell, st.factor, p_d, x);
                                e *= ce;
                                h *= ch;
                                r *= 1.0 - y * p_d; // Eq 23
                            }
                        }
                        if write {
                            // No detection: Eq 12 as an odds factor, Eq 14, Eq 17.
                            // SAFETY: touched holds n_cells + 1 places, and each cell is
                            // fresh once per candidate (its stamp is then q >= 1).
                            unsafe { *s.touched.get_unchecked_mut(n_touched) = c };
                            n_touched += fresh as usize;
                            visit(st, x, y, p_d, miss_odds, miss_psi, q);
                        }
                    }
                }
                #[cfg(target_arch = "x86_64")]
                if SIMD {
                    (e, h, r) = unsafe { acc.get() };
                }
                if read {
                    j_e += w * e;
                    j_h += w * h;
                    j_r += w * r;
                }
            }
        }
        s.sums[q] = [j_e, j_h, j_r];
    }
    for &c in &s.touched[..n_touched] {
        s.cells[c] = CellState { factor: 1.0, ..CellState::default() };
    }
    let j_g = pb.guidance_term(&rc);
    pb.combine(j_e, j_h, j_r, j_g, controls)
}

/// The AVX2 form of a window cell's factors: the lanes of one vector hold
/// Eq 20's, Eq 22's and (k != 1) the odds' denominator product, each formed
/// with the operations of [`cell_products`] in the same order (a product
/// starts at its first factor: 1 x f is f exactly; `o k` is `k o`, `1 + a`
/// is `a + 1`, and `a 1` is `a`, exactly), so the values are its bit for bit.
#[cfg(target_arch = "x86_64")]
#[path = "shared_lanes.rs"]
mod lanes;

#[cfg(test)]
mod tests {
    //! The dispatched evaluation (AVX2 where the CPU has it) against the
    //! portable one, bit for bit, over grids of every gamma_T the fast paths
    //! specialise (and one they do not), overlapping windows, maps with
    //! certainty and response after a few steps, and cells at p = 1.
    use super::*;
    use crate::encoding::decode_priority;
    use crate::scenario::{AreaParams, Scenario};
    use crate::World;
    use proptest::prelude::*;
    use rand::RngExt;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        /// The packed maps against the layout as documented: for cell c and
        /// step q, its fine values (row-major in the cell) at
        /// `(c N_K + q) 2 g`, then their odds p / (1 - p).
        #[test]
        fn each_step_is_packed_by_cell_then_step(gt in 1usize..5, cols in 1usize..7, rows in 1usize..6, nk in 1usize..5, seed in 0u64..1000) {
            let mut s = Scenario::paper();
            s.area = AreaParams { width: cols as f64 * 100.0, height: rows as f64 * 100.0, l_u: 100.0, l_t: 100.0 / gt as f64, ..AreaParams::default() };
            let grid = crate::grid::Grid::new(&s.area);
            let mut rng = crate::rng::from_seed(seed);
            let maps: Vec<Vec<f64>> = (0..nk).map(|_| (0..grid.mx * grid.my).map(|_| rng.random_range(0.0..0.999)).collect()).collect();
            let mut packed = Packed::with_steps(&grid, nk);
            for (q, m) in maps.iter().enumerate() {
                packed.put_step(&grid, q, m);
            }
            let (g, flat) = (gt * gt, packed.flat());
            prop_assert_eq!(flat.len(), grid.n_cells() * nk * 2 * g);
            for c in 0..grid.n_cells() {
                let (row, col) = (c / grid.nx, c % grid.nx);
                for (q, m) in maps.iter().enumerate() {
                    for i in 0..gt {
                        for j in 0..gt {
                            let p = m[(row * gt + i) * grid.mx + col * gt + j];
                            let at = (c * nk + q) * 2 * g + i * gt + j;
                            prop_assert_eq!(flat[at].to_bits(), p.to_bits());
                            prop_assert_eq!(flat[at + g].to_bits(), (p / (1.0 - p)).to_bits());
                        }
                    }
                }
            }
        }

        #[test]
        fn the_vector_evaluation_is_the_portable_one_bit_for_bit(
            gt in 1usize..5, six in any::<bool>(), steps in 0usize..4, nk in 1i64..9, seed in 0u64..1000, ones in any::<bool>(),
        ) {
            let mut s = Scenario::paper();
            s.area = AreaParams { width: 2000.0, height: 2000.0, l_u: 100.0, l_t: 100.0 / gt as f64, ..AreaParams::default() };
            s.uavs = vec![[250.0, 250.0].into(), [550.0, 350.0].into(), [1450.0, 1650.0].into()];
            if six {
                // Close enough that windows overlap (the two-pass path).
                for p in [[450.0, 450.0], [1650.0, 1450.0], [950.0, 1050.0]] {
                    s.uavs.push(p.into());
                }
            }
            s.planner.horizon = Some(nk);
            s.motion.l_tmax = s.motion.l_tmax.min(0.8 * s.area.l_t);
            let mut w = World::new(s.clone(), seed).unwrap();
            for k in 0..steps {
                let u: Vec<i64> = (0..w.n_uavs()).map(|i| [0, 1, 2, 7, 8][(k + i) % 5]).collect();
                w.step(&u).unwrap();
            }
            if ones {
                // A few fine cells at p = 1 (infinite odds: the fallback path).
                for i in (0..w.maps.prob.len()).step_by(37) {
                    w.maps.prob[i] = 1.0;
                }
            }
            let searching: Vec<usize> = (0..w.n_uavs()).collect();
            let pb = PlanProblem::new(&s, &w.grid, w.field.clone(), &w.maps, w.poses(), searching.clone(), &w.active(), None);
            let mut rng = crate::rng::from_seed(seed);
            let (mut sa, mut sb) = (EvalScratch::default(), EvalScratch::default());
            for _ in 0..20 {
                let genes: Vec<u32> = (0..12).map(|_| rng.random_range(0..w.grid.n_cells() as u32)).collect();
                let mut plan = Vec::new();
                decode_priority(&w.grid, &w.uav_cells, &searching, nk as usize, &genes, &mut plan);
                let b = evaluate_portable(&pb, &plan, &mut sb, Resume::default());
                // Every build this CPU runs (AVX2, AVX-512), and the one `evaluate` picks.
                for isa in crate::isa::all_available() {
                    let a = evaluate_on(isa, &pb, &plan, &mut sa, Resume::default());
                    prop_assert_eq!(a.to_bits(), b.to_bits(), "{:?}: {} vs {}", isa, a, b);
                }
                let a = evaluate(&pb, &plan, &mut sa);
                prop_assert_eq!(a.to_bits(), b.to_bits(), "{} vs {}", a, b);
            }
        }
    }
}
