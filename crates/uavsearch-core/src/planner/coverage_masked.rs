//! The parallel sweep on an area with a mask (a boundary or no-fly zones; not
//! in the paper). How the free area is split and swept (docs/assumptions.md):
//!
//! 1. **Strips of equal free area.** The columns are cut into N_U strips that
//!    hold (as nearly as whole columns allow) the same number of free cells,
//!    instead of the same number of columns; UAVs take them in the order of
//!    their start columns, as on the square.
//! 2. **Lanes that follow the mask.** In each strip, lanes lie gamma_D
//!    columns apart, as on the square. A lane's cell in a row is the free cell
//!    of the lane's band (the gamma_D columns its window covers, inside the
//!    strip) nearest to the lane's column; the rows where the band has a free
//!    cell the UAV can reach form runs, and the UAV flies each run end to end
//!    through its lane cells (pulled in by gamma_D / 2 rows at the ends, as
//!    the square's lanes are), lanes in boustrophedon order.
//! 3. **Mop-up.** The route is flown in simulation (the UAV alone, moving
//!    with the planners' step rule along free cells); the free cells of the
//!    strip that no window covered and the UAV can reach are then added as
//!    waypoints, nearest first (moves along free cells), until every one is covered.
//!
//! A strip with no free cell (more UAVs than columns with free cells) gets
//! the route of the whole free area.

use crate::encoding::step_towards;
use crate::grid::mask::UNREACHABLE;
use crate::grid::Grid;

/// The columns [c0, c1) of each of `n` strips holding about equal numbers of free cells.
pub fn strips(grid: &Grid, n: usize) -> Vec<(usize, usize)> {
    let per_col: Vec<usize> = (0..grid.nx).map(|c| (0..grid.ny).filter(|&r| grid.is_free(grid.index(r, c))).count()).collect();
    let total: usize = per_col.iter().sum();
    let mut cuts = vec![0];
    let mut acc = 0;
    for (c, &f) in per_col.iter().enumerate() {
        acc += f;
        // Cut after column c once the strip so far holds its share.
        while cuts.len() < n && acc * n >= cuts.len() * total && c + 1 < grid.nx {
            cuts.push(c + 1);
        }
    }
    while cuts.len() < n {
        cuts.push(grid.nx);
    }
    cuts.push(grid.nx);
    cuts.windows(2).map(|w| (w[0], w[1])).collect()
}

/// Mark the window (half-width `h`) around `cell`.
fn mark(grid: &Grid, seen: &mut [bool], cell: usize, h: usize) {
    let (r, c) = grid.row_col(cell);
    for rr in r.saturating_sub(h)..=(r + h).min(grid.ny - 1) {
        for cc in c.saturating_sub(h)..=(c + h).min(grid.nx - 1) {
            seen[grid.index(rr, cc)] = true;
        }
    }
}

/// Fly from `from` to `to` alone with the planners' step rule, marking the windows; returns the end cell.
fn fly(grid: &Grid, from: usize, to: usize, h: usize, seen: &mut [bool]) -> usize {
    let mut at = from;
    mark(grid, seen, at, h);
    for _ in 0..4 * grid.n_cells() {
        if at == to {
            break;
        }
        let u = step_towards(grid, &[at], 0, to);
        match grid.apply(at, u) {
            Some(next) if next != at => at = next,
            _ => break,
        }
        mark(grid, seen, at, h);
    }
    at
}

/// The waypoints of one UAV's sweep of the strip [c0, c1), from `start`.
pub fn route(grid: &Grid, c0: usize, c1: usize, gamma_d: usize, start: usize) -> Vec<usize> {
    let h = gamma_d / 2;
    let reach = grid.distances_from(start);
    let reachable = |cell: usize| grid.is_free(cell) && reach.as_ref().is_none_or(|d| d[cell] != UNREACHABLE);
    let in_strip = |cell: usize| {
        let c = cell % grid.nx;
        c >= c0 && c < c1 && reachable(cell)
    };
    if !(0..grid.n_cells()).any(in_strip) {
        return if c0 == 0 && c1 == grid.nx { vec![start] } else { route(grid, 0, grid.nx, gamma_d, start) };
    }
    // Lane columns gamma_D apart, the last pulled inside the strip (as on the square).
    let mut lanes = Vec::new();
    let mut c = c0 + h;
    loop {
        lanes.push(c.min(c1 - 1));
        if c + h >= c1 - 1 {
            break;
        }
        c += gamma_d;
    }
    let (_, sc) = grid.row_col(start);
    if sc.abs_diff(lanes[0]) > sc.abs_diff(*lanes.last().expect("a lane")) {
        lanes.reverse();
    }
    let mut waypoints = Vec::new();
    let mut up = grid.row_col(start).0 < grid.ny / 2;
    for &lane in &lanes {
        let (b0, b1) = (lane.saturating_sub(h).max(c0), (lane + h + 1).min(c1));
        // The lane's cell of each row: the reachable free cell of the band nearest the lane.
        let cell_of_row = |r: usize| {
            (b0..b1).filter(|&cc| reachable(grid.index(r, cc))).min_by_key(|&cc| (cc.abs_diff(lane), cc)).map(|cc| grid.index(r, cc))
        };
        let lane_cells: Vec<Option<usize>> = (0..grid.ny).map(cell_of_row).collect();
        // Runs of rows with a lane cell, each pulled in by h rows at both ends.
        let mut runs: Vec<Vec<usize>> = Vec::new();
        let mut r = 0;
        while r < grid.ny {
            if lane_cells[r].is_none() {
                r += 1;
                continue;
            }
            let a = r;
            while r < grid.ny && lane_cells[r].is_some() {
                r += 1;
            }
            let b = r - 1;
            let (lo, hi) = if b - a >= 2 * h { (a + h, b - h) } else { ((a + b) / 2, (a + b) / 2) };
            runs.push((lo..=hi).filter_map(|rr| lane_cells[rr]).collect());
        }
        if !up {
            runs.reverse();
            runs.iter_mut().for_each(|run| run.reverse());
        }
        waypoints.extend(runs.into_iter().flatten());
        up = !up;
    }
    // Fly it, then add the cells no window covered.
    let mut seen = vec![false; grid.n_cells()];
    let mut at = start;
    for &w in &waypoints {
        at = fly(grid, at, w, h, &mut seen);
    }
    loop {
        let missing: Vec<usize> = (0..grid.n_cells()).filter(|&cell| in_strip(cell) && !seen[cell]).collect();
        let Some(d) = grid.distances_from(at) else { break };
        let Some(&next) = missing.iter().filter(|&&m| d[m] != UNREACHABLE).min_by_key(|&&m| (d[m], m)) else { break };
        let end = fly(grid, at, next, h, &mut seen);
        if !seen[next] {
            break; // cannot get there (should not happen: `next` is reachable)
        }
        waypoints.push(next);
        at = end;
    }
    if waypoints.is_empty() {
        waypoints.push(start);
    }
    waypoints
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{NoFlyZone, Scenario};

    fn coast() -> Scenario {
        let mut s = Scenario::paper();
        s.area.boundary = vec![[0.0, 0.0], [4000.0, 0.0], [4000.0, 1800.0], [2600.0, 4000.0], [0.0, 4000.0]];
        s.no_fly = vec![NoFlyZone { polygon: vec![[1500.0, 1200.0], [2300.0, 1200.0], [2300.0, 2000.0], [1500.0, 2000.0]] }];
        s
    }

    #[test]
    fn strips_share_the_free_cells_and_routes_cover_them() {
        let s = coast();
        let g = Grid::of(&s);
        let st = strips(&g, 3);
        assert_eq!(st.first().unwrap().0, 0);
        assert_eq!(st.last().unwrap().1, g.nx);
        let counts: Vec<usize> =
            st.iter().map(|&(a, b)| (0..g.n_cells()).filter(|&c| g.is_free(c) && (a..b).contains(&(c % g.nx))).count()).collect();
        let share = g.n_free() as f64 / 3.0;
        assert!(counts.iter().all(|&n| (n as f64 - share).abs() <= g.ny as f64), "{counts:?}");
        for &(a, b) in &st {
            let start = (0..g.n_cells()).find(|&c| g.is_free(c) && c % g.nx == a).unwrap();
            let r = route(&g, a, b, 5, start);
            assert!(r.iter().all(|&w| g.is_free(w)));
            let mut seen = vec![false; g.n_cells()];
            let mut at = start;
            for &w in &r {
                at = fly(&g, at, w, 2, &mut seen);
            }
            let missed = (0..g.n_cells()).filter(|&c| g.is_free(c) && (a..b).contains(&(c % g.nx)) && !seen[c]).count();
            assert_eq!(missed, 0, "strip {a}..{b}");
        }
    }
}
