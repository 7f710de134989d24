//! J_G: guidance towards belief beyond the horizon (not in the paper; the
//! derivation is in docs/assumptions.md, "Guidance beyond the horizon").
//!
//! J_E, J_H and J_R (Eq 20-23) only see the cells the windows cover within
//! the horizon, so a plan cannot tell which way lies belief mass farther
//! away. J_G values where each searching UAV ends its plan by the mass it can
//! reach afterwards, discounted by the moves it takes to get it in its window
//! with the horizon's own discount, Eq 21 continued past N_K:
//! omega(d) = exp(-2 (N_K + d) / N_K).
//!
//! - The mass is the predicted map at t_{k+N_K} (the shared prediction; in
//!   rollout mode, the prediction with the UAVs holding their cells), summed
//!   over blocks of B x B mission cells, each at its most likely cell.
//! - Mass is shared between UAVs in proportion to omega of their distances at
//!   t_k (a UAV counts the share it is likely to collect), so two UAVs are not
//!   both drawn to mass one of them is much nearer.
//! - A UAV's term is the log of its value at the plan's end over its value at
//!   t_k, times -1/2: for one block d moves away this is (d_end - d_start) /
//!   N_K, the progress towards it in horizons (-1 for a straight N_K-move
//!   approach); for many, a mass-weighted soft minimum of the distances. So
//!   the term is bounded by about 1 a UAV whether the mass is near or far, and
//!   it is 0 for plans that end where they start. With a mask the moves are
//!   along free cells.
//!
//! J_G = sum over searching UAVs of their terms; Eq 25 adds lambda_G J_G
//! beside the other terms (divided by N_U as they are).

use crate::grid::mask::UNREACHABLE;
use crate::grid::Grid;
use std::sync::Arc;

/// Blocks a side are at least gamma_D cells, and at most this many blocks in all.
const MAX_BLOCKS: usize = 256;
/// Blocks whose weight is below this share of a UAV's largest are left out.
const PRUNE: f64 = 1e-12;

/// One block a UAV values: its most likely cell, weight and start distance.
#[derive(Clone, Debug)]
struct Target {
    row: i64,
    col: i64,
    /// With a mask: moves from the block's cell to every cell.
    field: Option<Arc<Vec<u32>>>,
    weight: f64,
    d0: i64,
}

/// The guidance of one planning problem, fixed during its planning step.
#[derive(Clone, Debug)]
pub struct Guidance {
    /// Per searching UAV (in `searching` order): the blocks it values and
    /// the sum of their weights (its value at t_k).
    targets: Vec<Vec<Target>>,
    v0: Vec<f64>,
    /// exp(-2 delta / N_K) for delta = -N_K..=N_K at index delta + N_K.
    table: Vec<f64>,
    nk: i64,
    half: i64,
    nx: i64,
}

/// B, the side of a block in mission cells.
pub fn block_side(grid: &Grid, gamma_d: usize) -> usize {
    let mut b = gamma_d.max(1);
    while grid.nx.div_ceil(b) * grid.ny.div_ceil(b) > MAX_BLOCKS {
        b += 1;
    }
    b
}

impl Guidance {
    /// The guidance for UAVs at `start` (mission cells, one per searching UAV)
    /// with a horizon of `nk` steps, a window of half-width `half` and the
    /// predicted map `prob` at t_{k+N_K}.
    pub fn new(grid: &Grid, prob: &[f64], start: &[usize], nk: usize, half: usize, gamma_d: usize) -> Self {
        let nk_f = nk.max(1) as f64;
        let table = (-(nk as i64)..=nk as i64).map(|d| (-2.0 * d as f64 / nk_f).exp()).collect();
        let mut g = Guidance { targets: vec![Vec::new(); start.len()], v0: vec![0.0; start.len()], table, nk: nk as i64, half: half as i64, nx: grid.nx as i64 };
        // Block masses and their most likely cells.
        let b = block_side(grid, gamma_d);
        let (bx, by) = (grid.nx.div_ceil(b), grid.ny.div_ceil(b));
        let mut mass = vec![0.0; bx * by];
        let mut best = vec![(f64::NEG_INFINITY, 0usize); bx * by];
        let gt = grid.gamma_t;
        for r in 0..grid.ny {
            for c in 0..grid.nx {
                let mut m = 0.0;
                for fr in r * gt..(r + 1) * gt {
                    m += prob[fr * grid.mx + c * gt..fr * grid.mx + (c + 1) * gt].iter().sum::<f64>();
                }
                let k = (r / b) * bx + c / b;
                mass[k] += m;
                if m > best[k].0 {
                    best[k] = (m, grid.index(r, c));
                }
            }
        }
        let total: f64 = mass.iter().sum();
        if !(total > 0.0) || start.is_empty() {
            return g;
        }
        let lw = -2.0 / nk_f;
        for (k, &m) in mass.iter().enumerate() {
            if !(m > PRUNE * total) {
                continue;
            }
            let cell = best[k].1;
            let field = grid.distances_from(cell);
            let (row, col) = grid.row_col(cell);
            let (row, col) = (row as i64, col as i64);
            // Each UAV's distance at t_k, its log discount, and the shares.
            let d0: Vec<Option<i64>> = start.iter().map(|&s| g.distance(grid, &field, row, col, s)).collect();
            let logs: Vec<f64> = d0.iter().map(|d| d.map_or(f64::NEG_INFINITY, |d| lw * d as f64)).collect();
            let top = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            if top == f64::NEG_INFINITY {
                continue;
            }
            let norm = top + logs.iter().map(|l| (l - top).exp()).sum::<f64>().ln();
            for (s, d) in d0.iter().enumerate() {
                let Some(d) = *d else { continue };
                // ln(M_b) + ln(share) + ln(omega(d0)), without the constant exp(-2).
                let log_w = m.ln() + (logs[s] - norm) + logs[s];
                g.targets[s].push(Target { row, col, field: field.clone(), weight: log_w, d0: d });
            }
        }
        for (s, ts) in g.targets.iter_mut().enumerate() {
            let top = ts.iter().map(|t| t.weight).fold(f64::NEG_INFINITY, f64::max);
            ts.iter_mut().for_each(|t| t.weight = (t.weight - top).exp());
            ts.retain(|t| t.weight > PRUNE);
            g.v0[s] = ts.iter().map(|t| t.weight).sum();
        }
        g
    }

    /// Moves from `from` until the block's cell is in the window: the moves
    /// to it less the window's half-width, at least 0; None if unreachable.
    #[inline]
    fn distance(&self, grid: &Grid, field: &Option<Arc<Vec<u32>>>, row: i64, col: i64, from: usize) -> Option<i64> {
        let moves = match field {
            Some(d) => match d[from] {
                UNREACHABLE => return None,
                m => m as i64,
            },
            None => {
                let (r, c) = grid.row_col(from);
                (r as i64 - row).abs().max((c as i64 - col).abs())
            }
        };
        Some((moves - self.half).max(0))
    }

    /// J_G of a plan whose searching UAVs end in the mission cells (row, col)
    /// of `end` (in `searching` order).
    pub fn term(&self, end: &[(i64, i64)]) -> f64 {
        let mut j = 0.0;
        for ((ts, &v0), &(er, ec)) in self.targets.iter().zip(&self.v0).zip(end) {
            if ts.is_empty() {
                continue;
            }
            let mut v = 0.0;
            for t in ts {
                let moves = match &t.field {
                    Some(d) => d[(er * self.nx + ec) as usize] as i64,
                    None => (er - t.row).abs().max((ec - t.col).abs()),
                };
                let delta = ((moves - self.half).max(0) - t.d0).clamp(-self.nk, self.nk);
                v += t.weight * self.table[(delta + self.nk) as usize];
            }
            j -= 0.5 * (v / v0).ln();
        }
        j
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::AreaParams;

    /// The paper's grid with all predicted mass in one fine cell of mission cell (row, col).
    fn one_mass(row: usize, col: usize) -> (Grid, Vec<f64>) {
        let g = Grid::new(&AreaParams::default());
        let mut p = vec![0.0; g.mx * g.my];
        p[(row * g.gamma_t) * g.mx + col * g.gamma_t] = 1.0;
        (g, p)
    }

    #[test]
    fn one_block_gives_the_progress_in_horizons() {
        // d = max(0, Chebyshev moves - half): from (5, 5), 25 - 2 = 23; from (10, 10), 18.
        let (g, p) = one_mass(30, 30);
        let gd = Guidance::new(&g, &p, &[g.index(5, 5)], 20, 2, 5);
        assert!((gd.term(&[(10, 10)]) - (18.0 - 23.0) / 20.0).abs() < 1e-12);
        assert!(gd.term(&[(5, 5)]).abs() < 1e-12, "a plan that ends where it starts scores 0");
        assert!((gd.term(&[(4, 5)]) - 1.0 / 20.0).abs() < 1e-12, "moving away is penalised");
    }

    #[test]
    fn mass_is_shared_towards_the_nearer_uav() {
        // UAV 0 is 7 moves from the mass, UAV 1 is 19: UAV 1 gets the smaller share, but its
        // term is still its progress towards the only block (a ratio of its own values).
        let (g, p) = one_mass(20, 20);
        let gd = Guidance::new(&g, &p, &[g.index(20, 27), g.index(20, 39)], 20, 2, 5);
        let (w0, w1) = (gd.targets[0][0].weight, gd.targets[1][0].weight);
        assert_eq!(w0, 1.0);
        assert_eq!(w1, 1.0, "weights are relative to each UAV's largest");
        assert!((gd.term(&[(20, 26), (20, 38)]) - (-1.0 / 20.0 - 1.0 / 20.0)).abs() < 1e-12);
    }

    #[test]
    fn no_mass_no_term() {
        let g = Grid::new(&AreaParams::default());
        let gd = Guidance::new(&g, &vec![0.0; g.mx * g.my], &[0], 20, 2, 5);
        assert_eq!(gd.term(&[(3, 3)]), 0.0);
    }
}
