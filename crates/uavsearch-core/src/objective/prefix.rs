//! Shared prefixes of the candidates of one planning step (shared mode).
//!
//! The candidates an optimizer proposes in one planning step often agree on
//! every UAV's controls over the first steps of the horizon: with the priority
//! encoding (Section 5.1.1) the first genes fix the first moves, and a gene
//! changed later in the list changes only later moves. J_E, J_H and J_R (Eq
//! 20-23) are sums over the steps, accumulated step after step, and what a
//! step adds depends only on the controls up to it. So the running sums after
//! step q are the same for every candidate with the same controls of steps
//! 1..=q, and a candidate need only compute the steps after the longest such
//! prefix it shares with one computed before ([`super::shared::Resume`]).
//!
//! The prefixes are kept in a tree: a node is a prefix of q steps, its child
//! one more step (the controls of every searching UAV at that step), and it
//! holds the running sums after its step. A resumed candidate replays the
//! updates of the cell states of its shared steps (Eq 12, 14, 17) that later
//! steps read, without their reads. A result does not depend on which
//! candidates were computed before it, only the work does.

use super::problem::{EvalScratch, PlanProblem};
use super::shared::{before_visit, evaluate_resumed, visit, window_bounds, Resume};
use crate::scenario::EvalMode;
use crate::fasthash::FastMap;

/// Controls a step's key holds (4 bits each, N_CONTROLS = 9 < 16).
const PER_KEY: usize = 16;

/// The prefix tree of one planning step's candidates.
#[derive(Clone, Debug, Default)]
pub struct Prefixes {
    /// (parent node, the step's controls, packed) -> child node; node 0 is the empty prefix.
    children: FastMap<(u32, u64), u32>,
    /// The running sums of J_E, J_H and J_R after each node's step.
    sums: Vec<[f64; 3]>,
    /// The last candidate's controls and the nodes of its steps (`path[q]`:
    /// its prefix of q steps): a sorted batch's next candidate shares its
    /// first steps, found by comparing controls instead of looking them up.
    last: Vec<u8>,
    path: Vec<u32>,
    /// Steps replayed and steps computed (for the tests and the bench).
    pub steps_shared: usize,
    pub steps_computed: usize,
}

impl Prefixes {
    /// Forget every prefix (a new planning step).
    pub fn clear(&mut self) {
        self.children.clear();
        self.sums.clear();
        self.last.clear();
        self.path.clear();
        self.steps_shared = 0;
        self.steps_computed = 0;
    }

    /// The packed controls of every searching UAV at step q (0-based).
    #[inline]
    fn key(controls: &[u8], ns: usize, nk: usize, q: usize) -> u64 {
        (0..ns).fold(0u64, |k, s| (k << 4) | controls[s * nk + q] as u64)
    }

    /// J of `controls` (as [`PlanProblem::evaluate`], the same bits), resumed
    /// after the longest prefix computed before; its prefixes are kept. Between
    /// two [`Prefixes::clear`], every call must pass the same problem.
    pub fn evaluate(&mut self, pb: &PlanProblem, controls: &[u8], s: &mut EvalScratch) -> f64 {
        let (ns, nk) = (pb.n_searching(), pb.horizon);
        if pb.mode != EvalMode::Shared || ns > PER_KEY || ns == 0 {
            return pb.evaluate(controls, s);
        }
        if self.sums.is_empty() {
            self.sums.push([0.0; 3]);
        }
        let (mut node, mut from) = (0u32, 0usize);
        // The steps shared with the last candidate are its nodes (the tree
        // would give the same ones, step by step).
        if self.last.len() == controls.len() && self.path.len() == nk + 1 {
            while from < nk && (0..ns).all(|si| self.last[si * nk + from] == controls[si * nk + from]) {
                from += 1;
            }
            node = self.path[from];
        } else {
            self.path.clear();
            self.path.resize(nk + 1, 0);
        }
        while from < nk {
            match self.children.get(&(node, Self::key(controls, ns, nk, from))) {
                Some(&child) => {
                    node = child;
                    from += 1;
                    self.path[from] = child;
                }
                None => break,
            }
        }
        let j = evaluate_resumed(pb, controls, s, Resume { from, sums: self.sums[node as usize] });
        self.steps_shared += from;
        self.steps_computed += nk - from;
        for q in from..nk {
            let child = self.sums.len() as u32;
            self.sums.push(s.sums[q + 1]);
            self.children.insert((node, Self::key(controls, ns, nk, q)), child);
            node = child;
            self.path[q + 1] = child;
        }
        self.last.clear();
        self.last.extend_from_slice(controls);
        j
    }
}

/// The cell states after steps 1..=from of `controls`, for an evaluation
/// resumed there ([`Resume`]), into `s.cells` (clean before); `rc` moves to
/// the UAVs' cells at step `from`; returns the cells recorded in `s.touched`.
///
/// A cell's state changes only at the visits to it, and depends only on them
/// (in step order, and within a step in UAV order, as in the evaluation's
/// second pass), so each cell can be replayed alone. Only the cells some
/// window covers after step `from` are: no later read or update sees the
/// others. They are marked row by row in a bitset (`s.later`).
#[inline(never)]
pub(super) fn replay(pb: &PlanProblem, controls: &[u8], s: &mut EvalScratch, from: usize, decay_h: &[f64], decay_r: &[f64], rc: &mut [(i64, i64)]) -> usize {
    let g = &pb.grid;
    let nk = pb.horizon;
    let (nx, ny) = (g.nx, g.ny);
    let words = nx.div_ceil(64);
    let ns = rc.len();
    assert!(s.cells.len() == nx * ny && decay_h.len() == nk + 1 && decay_r.len() == nk + 1 && from <= nk);
    assert!(s.touched.len() == nx * ny + 1 && pb.maps.certainty.len() == nx * ny && pb.maps.response.len() == nx * ny);
    // Every UAV's cell at each step 0..=nk.
    s.path.clear();
    s.path.extend_from_slice(rc);
    for q in 1..=nk {
        for si in 0..ns {
            let (r, c) = s.path[(q - 1) * ns + si];
            let (dc, dr) = crate::grid::CONTROL_STEPS[controls[si * nk + q - 1] as usize];
            s.path.push((r + dr as i64, c + dc as i64));
        }
    }
    let window = |si: usize, (r, c): (i64, i64)| {
        let half = pb.sensors[pb.searching[si]].window.half as i64;
        let (r0, r1, c0, c1) = window_bounds(g, (r, c), half);
        (half, r0, r1, c0, c1)
    };
    // The cells covered after step `from`.
    s.later.clear();
    s.later.resize(ny * words, 0);
    for q in from + 1..=nk {
        for si in 0..ns {
            let (_, r0, r1, c0, c1) = window(si, s.path[q * ns + si]);
            for row in r0..=r1 {
                for w in c0 / 64..=c1 / 64 {
                    s.later[row * words + w] |= span_bits(w, c0, c1);
                }
            }
        }
    }
    let mut n_touched = 0;
    let (chi0, psi0) = (&pb.maps.certainty[..], &pb.maps.response[..]);
    for q in 1..=from {
        for si in 0..ns {
            let (ur, uc) = s.path[q * ns + si];
            let sn = &pb.sensors[pb.searching[si]];
            let (half, r0, r1, c0, c1) = window(si, (ur, uc));
            let side = sn.window.side();
            let (p_ds, miss_odds, miss_psi) = (&sn.window_p_d[..side * side], &sn.miss_odds[..side * side], &sn.miss_response[..side * side]);
            for row in r0..=r1 {
                let krow = (row as i64 + half - ur) as usize * side;
                for w in c0 / 64..=c1 / 64 {
                    let mut bits = s.later[row * words + w] & span_bits(w, c0, c1);
                    while bits != 0 {
                        let col = w * 64 + bits.trailing_zeros() as usize;
                        bits &= bits - 1;
                        let k = krow + (col as i64 + half - uc) as usize;
                        let c = row * nx + col;
                        debug_assert!(k < side * side && c < nx * ny && n_touched <= nx * ny);
                        // SAFETY: k is a place of the window (row and col in its
                        // rows and columns) and c a cell of the grid (row <= r1 < ny,
                        // col <= c1 < nx); the lengths were checked above; a cell is
                        // fresh once (its stamp is then q >= 1), so n_touched <= nx ny.
                        unsafe {
                            let st = s.cells.get_unchecked_mut(c);
                            let (x, y, fresh) = before_visit(st, *chi0.get_unchecked(c), *psi0.get_unchecked(c), decay_h, decay_r, q);
                            *s.touched.get_unchecked_mut(n_touched) = c;
                            n_touched += fresh as usize;
                            visit(st, x, y, *p_ds.get_unchecked(k), *miss_odds.get_unchecked(k), *miss_psi.get_unchecked(k), q);
                        }
                    }
                }
            }
        }
    }
    rc.copy_from_slice(&s.path[from * ns..(from + 1) * ns]);
    n_touched
}

/// The bits of columns c0..=c1 that fall in word w of a row (64 columns a word).
#[inline(always)]
fn span_bits(w: usize, c0: usize, c1: usize) -> u64 {
    let (lo, hi) = (c0.max(w * 64) - w * 64, c1.min(w * 64 + 63) - w * 64);
    (u64::MAX >> (63 - hi)) & (u64::MAX << lo)
}


#[cfg(test)]
mod tests {
    //! Resumed evaluations against whole ones, bit for bit: candidates that
    //! share first steps (genes changed late in the priority list), in any
    //! order, with overlapping windows, several gamma_T, and grids wider than
    //! one word of the bitset (64 columns).
    use super::*;
    use crate::encoding::decode_priority;
    use crate::scenario::{AreaParams, Scenario};
    use crate::World;
    use proptest::prelude::*;
    use rand::seq::SliceRandom;
    use rand::RngExt;

    /// A planning problem on a `cols` x 20 grid with 3 (or 6, close enough
    /// that windows overlap) UAVs, after a few world steps.
    fn problem(cols: usize, gt: usize, six: bool, nk: i64, seed: u64) -> (World, PlanProblem, Vec<usize>) {
        let mut s = Scenario::paper();
        s.area = AreaParams { width: cols as f64 * 100.0, height: 2000.0, l_u: 100.0, l_t: 100.0 / gt as f64, ..AreaParams::default() };
        s.uavs = vec![[250.0, 250.0].into(), [550.0, 350.0].into(), [cols as f64 * 100.0 - 350.0, 1650.0].into()];
        if six {
            for p in [[450.0, 450.0], [cols as f64 * 100.0 - 550.0, 1450.0], [950.0, 1050.0]] {
                s.uavs.push(p.into());
            }
        }
        s.planner.horizon = Some(nk);
        s.motion.l_tmax = s.motion.l_tmax.min(0.8 * s.area.l_t);
        let mut w = World::new(s.clone(), seed).unwrap();
        for k in 0..3 {
            let u: Vec<i64> = (0..w.n_uavs()).map(|i| [0, 1, 2, 7, 8][(k + i) % 5]).collect();
            w.step(&u).unwrap();
        }
        let searching: Vec<usize> = (0..w.n_uavs()).collect();
        let pb = PlanProblem::new(&s, &w.grid, w.field.clone(), &w.maps, w.poses(), searching.clone(), &w.active(), None);
        (w, pb, searching)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(16))]

        #[test]
        fn a_resumed_evaluation_is_the_whole_one_bit_for_bit(
            wide in any::<bool>(), gt in 1usize..4, six in any::<bool>(), nk in 1i64..12, seed in 0u64..1000,
        ) {
            let (w, pb, searching) = problem(if wide { 70 } else { 20 }, gt, six, nk, seed);
            let mut rng = crate::rng::from_seed(seed);
            let n = w.grid.n_cells() as u32;
            // Families of gene lists that differ only from some place on.
            let mut plans = Vec::new();
            for _ in 0..6 {
                let base: Vec<u32> = (0..14).map(|_| rng.random_range(0..n)).collect();
                for _ in 0..5 {
                    let mut genes = base.clone();
                    let from = rng.random_range(0..genes.len());
                    for g in &mut genes[from..] {
                        if rng.random_bool(0.5) {
                            *g = rng.random_range(0..n);
                        }
                    }
                    let mut plan = Vec::new();
                    decode_priority(&w.grid, &w.uav_cells, &searching, nk as usize, &genes, &mut plan);
                    plans.push(plan);
                }
            }
            plans.shuffle(&mut rng);
            let (mut pre, mut sa, mut sb) = (Prefixes::default(), EvalScratch::default(), EvalScratch::default());
            // The same tree found by lookups alone (no last candidate to compare with).
            let mut walked = Prefixes::default();
            for plan in &plans {
                let a = pre.evaluate(&pb, plan, &mut sa);
                let b = pb.evaluate(plan, &mut sb);
                prop_assert_eq!(a.to_bits(), b.to_bits(), "{} vs {}", a, b);
                walked.last.clear();
                let before = walked.steps_shared;
                prop_assert_eq!(walked.evaluate(&pb, plan, &mut sb).to_bits(), b.to_bits());
                // Each candidate resumes after the longest prefix either way.
                prop_assert_eq!(walked.steps_shared, pre.steps_shared, "after {} shared", before);
            }
            prop_assert_eq!(pre.steps_shared + pre.steps_computed, plans.len() * nk as usize);
        }
    }

    #[test]
    fn candidates_with_the_same_first_steps_share_them() {
        let (w, pb, searching) = problem(20, 2, true, 10, 5);
        let genes: Vec<u32> = (0..14).map(|i| (i * 37 % w.grid.n_cells()) as u32).collect();
        let mut other = genes.clone();
        other[13] = (other[13] + 1) % w.grid.n_cells() as u32;
        let mut a = Vec::new();
        let mut b = Vec::new();
        decode_priority(&w.grid, &w.uav_cells, &searching, 10, &genes, &mut a);
        decode_priority(&w.grid, &w.uav_cells, &searching, 10, &other, &mut b);
        let first_difference = (0..10).find(|&q| (0..searching.len()).any(|s| a[s * 10 + q] != b[s * 10 + q])).unwrap_or(10);
        assert!(first_difference > 0, "the plans share a first step");
        let (mut pre, mut s) = (Prefixes::default(), EvalScratch::default());
        pre.evaluate(&pb, &a, &mut s);
        pre.evaluate(&pb, &b, &mut s);
        assert_eq!(pre.steps_shared, first_difference, "the second plan resumes after the steps it shares");
        pre.clear();
        pre.evaluate(&pb, &b, &mut s);
        assert_eq!(pre.steps_shared, 0, "cleared: nothing to share");
    }
}
