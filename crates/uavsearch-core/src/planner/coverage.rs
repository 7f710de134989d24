//! Parallel (coverage) search (Section 6.5): the area is split into N_U strips
//! of columns; each UAV flies to its strip and sweeps it boustrophedon, with
//! lanes gamma_D cells apart so that the windows cover every cell, then sweeps
//! it again in reverse. It ignores the search information maps. On an area
//! with a mask the strips and lanes follow the free cells
//! ([`super::coverage_masked`]).

use super::{PlanOutput, PlanRequest, Planner};
use crate::encoding::step_towards;
use crate::grid::Grid;

pub struct Coverage {
    /// Waypoint cells of each UAV's sweep, by UAV index; built at the first step.
    routes: Vec<Vec<usize>>,
    next: Vec<usize>,
}

impl Coverage {
    pub fn new() -> Self {
        Coverage { routes: Vec::new(), next: Vec::new() }
    }

    /// The boustrophedon waypoints of the strip of columns [c0, c1), lanes
    /// `gamma_d` apart, starting from the end nearest to `start`.
    pub fn sweep(grid: &Grid, c0: usize, c1: usize, gamma_d: usize, start: usize) -> Vec<usize> {
        let half = gamma_d / 2;
        // Lane columns gamma_D apart; a window of half-width h around each lane
        // covers [lane - h, lane + h], and the last lane is pulled inside the strip.
        let mut lanes = Vec::new();
        let mut c = c0 + half;
        loop {
            lanes.push(c.min(c1 - 1));
            if c + half >= c1 - 1 {
                break;
            }
            c += gamma_d;
        }
        let r_lo = half.min(grid.ny - 1);
        let r_hi = (grid.ny - 1).saturating_sub(half).max(r_lo);
        let (sr, sc) = grid.row_col(start);
        // Start at the lane end nearest to the UAV; sweep towards the far side.
        if sc.abs_diff(lanes[0]) > sc.abs_diff(*lanes.last().expect("a lane")) {
            lanes.reverse();
        }
        let mut up = sr.abs_diff(r_lo) <= sr.abs_diff(r_hi);
        let mut out = Vec::with_capacity(2 * lanes.len());
        for &lane in &lanes {
            let (a, b) = if up { (r_lo, r_hi) } else { (r_hi, r_lo) };
            out.push(grid.index(a, lane));
            out.push(grid.index(b, lane));
            up = !up;
        }
        out
    }

    fn build(&mut self, req: &PlanRequest<'_>) {
        let w = req.world;
        let g = &w.grid;
        let n = w.n_uavs();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&i| (g.row_col(w.uav_cells[i]).1, i));
        self.routes = vec![Vec::new(); n];
        self.next = vec![0; n];
        // Each UAV's lanes are its own gamma_D apart (`uavs` tables).
        let gamma_d = |uav: usize| w.sensing[uav].gamma_d as usize;
        if g.mask.is_some() {
            for (&uav, (c0, c1)) in order.iter().zip(super::coverage_masked::strips(g, n)) {
                self.routes[uav] = super::coverage_masked::route(g, c0, c1, gamma_d(uav), w.uav_cells[uav]);
            }
            return;
        }
        for (k, &uav) in order.iter().enumerate() {
            let (c0, c1) = (k * g.nx / n, ((k + 1) * g.nx / n).max(k * g.nx / n + 1));
            self.routes[uav] = Coverage::sweep(g, c0, c1, gamma_d(uav), w.uav_cells[uav]);
        }
    }
}

impl Default for Coverage {
    fn default() -> Self {
        Self::new()
    }
}

impl Planner for Coverage {
    fn name(&self) -> &str {
        "parallel"
    }

    fn plan(&mut self, req: &PlanRequest<'_>) -> PlanOutput {
        if self.routes.is_empty() {
            self.build(req);
        }
        let w = req.world;
        let mut cells = w.uav_cells.clone();
        let mut out = PlanOutput { horizon: 1, ..PlanOutput::default() };
        for &uav in req.searching {
            let route = &self.routes[uav];
            let target = route[self.next[uav]];
            // With a mask the waypoints are dense: one held by another UAV is skipped.
            let held = w.grid.mask.is_some() && cells.iter().enumerate().any(|(j, &c)| j != uav && c == target);
            if cells[uav] == target || held {
                // Waypoint reached: on to the next; after the last, sweep back.
                self.next[uav] += 1;
                if self.next[uav] == route.len() {
                    self.routes[uav].reverse();
                    self.next[uav] = 1.min(self.routes[uav].len() - 1);
                }
            }
            let u = step_towards(&w.grid, &cells, uav, self.routes[uav][self.next[uav]]);
            cells[uav] = w.grid.apply(cells[uav], u).expect("a legal move");
            out.controls.push(u);
            out.plan.push(u as u8);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::AreaParams;

    #[test]
    fn a_sweep_covers_every_cell_of_its_strip() {
        let g = Grid::new(&AreaParams::default());
        for (c0, c1) in [(0, 13), (13, 26), (26, 40), (0, 40), (5, 7)] {
            let route = Coverage::sweep(&g, c0, c1, 5, g.index(8, 8));
            let mut seen = vec![false; g.n_cells()];
            // Consecutive waypoints share a column (a lane) or a row (a turn):
            // mark every window cell along each leg.
            for pair in route.windows(2) {
                let (a, b) = (g.row_col(pair[0]), g.row_col(pair[1]));
                let (ra, rb) = (a.0.min(b.0), a.0.max(b.0));
                let (ca, cb) = (a.1.min(b.1), a.1.max(b.1));
                for r in ra..=rb {
                    for c in ca..=cb {
                        for rr in r.saturating_sub(2)..=(r + 2).min(g.ny - 1) {
                            for cc in c.saturating_sub(2)..=(c + 2).min(g.nx - 1) {
                                seen[g.index(rr, cc)] = true;
                            }
                        }
                    }
                }
            }
            for r in 0..g.ny {
                for c in c0..c1 {
                    assert!(seen[g.index(r, c)], "strip {c0}..{c1}: cell ({r}, {c}) not covered");
                }
            }
        }
    }
}
