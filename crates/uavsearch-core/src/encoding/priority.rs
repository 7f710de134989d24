//! The priority encoding of Section 5.1.1: one chromosome for the whole swarm,
//! a list of N_L destination cells taken in order by the UAVs.

use crate::grid::mask::UNREACHABLE;
use crate::grid::{control_of_step, Grid, CONTROL_STEPS, STAY};
use std::sync::Arc;

/// Decode a priority list into the controls of the searching UAVs over the
/// horizon, laid out `out[s * horizon + q]`.
///
/// Each step, UAV after UAV: a UAV with no destination, or at its destination,
/// takes the next unused gene (skipping genes equal to its own cell, and
/// masked cells, which no UAV can reach); it then moves one cell towards its
/// destination ([`step_towards`]). With no gene left, it stays.
/// `cells` holds every UAV's cell; `searching` indexes the planning UAVs.
pub fn decode(grid: &Grid, cells: &[usize], searching: &[usize], horizon: usize, genes: &[u32], out: &mut Vec<u8>) {
    let ns = searching.len();
    out.clear();
    out.resize(ns * horizon, STAY as u8);
    let mut cells = cells.to_vec();
    let mut dest: Vec<Option<usize>> = vec![None; ns];
    // (row, col) of each searching UAV and of its destination (no divisions per step).
    let nx = grid.nx as i64;
    let mut at: Vec<(i64, i64)> = searching.iter().map(|&u| ((cells[u] as i64) / nx, (cells[u] as i64) % nx)).collect();
    let mut to = vec![(0i64, 0i64); ns];
    // With a mask: each destination's field of moves along free cells.
    let mut fields: Vec<Option<Arc<Vec<u32>>>> = vec![None; ns];
    let mut next = 0;
    for q in 0..horizon {
        for (s, &uav) in searching.iter().enumerate() {
            while dest[s].is_none_or(|d| d == cells[uav]) {
                match genes.get(next) {
                    Some(&g) => {
                        next += 1;
                        dest[s] = Some(g as usize).filter(|&d| d != cells[uav] && grid.is_free(d));
                        fields[s] = dest[s].and_then(|d| grid.distances_from(d));
                        to[s] = ((g as i64) / nx, (g as i64) % nx);
                    }
                    None => {
                        dest[s] = None;
                        break;
                    }
                }
            }
            let u = match dest[s] {
                Some(_) => step_towards_at(grid, &cells, uav, at[s], to[s], fields[s].as_deref().map(Vec::as_slice)),
                None => STAY,
            };
            let (dc, dr) = CONTROL_STEPS[u];
            at[s] = (at[s].0 + dr as i64, at[s].1 + dc as i64);
            let next = (at[s].0 * nx + at[s].1) as usize;
            debug_assert_eq!(grid.apply(cells[uav], u), Some(next), "decoded moves are legal");
            cells[uav] = next;
            out[s * horizon + q] = u as u8;
        }
    }
}

/// The control that moves UAV `uav` one cell towards `dest` ([`step_towards_with`]).
pub fn step_towards(grid: &Grid, cells: &[usize], uav: usize, dest: usize) -> usize {
    let field = grid.distances_from(dest);
    step_towards_with(grid, cells, uav, dest, field.as_deref().map(Vec::as_slice))
}

/// The control that moves UAV `uav` one cell towards `dest`, among its legal
/// moves ([`Grid::legal`]).
///
/// On a grid without a mask (`moves_to_dest` None): the neighbour with the
/// smallest turn from the direction of `dest`, then the nearest to it; stay
/// if every neighbour within 90 degrees is taken. With a mask,
/// `moves_to_dest[c]` is the number of moves from c to `dest` along free
/// cells ([`Grid::distances_from`]): the UAV takes the neighbour fewest moves
/// away, no farther than its own cell (ties: the smaller turn, then the
/// nearer), so it goes around the masked cells; if no free path leads to
/// `dest`, it follows the rule without a mask.
pub fn step_towards_with(grid: &Grid, cells: &[usize], uav: usize, dest: usize, moves_to_dest: Option<&[u32]>) -> usize {
    let nx = grid.nx as i64;
    let here = cells[uav] as i64;
    step_towards_at(grid, cells, uav, (here / nx, here % nx), (dest as i64 / nx, dest as i64 % nx), moves_to_dest)
}

/// [`step_towards_with`] given the (row, col) of the UAV's cell and of `dest`.
#[inline]
fn step_towards_at(grid: &Grid, cells: &[usize], uav: usize, (r, c): (i64, i64), (dr, dc): (i64, i64), moves_to_dest: Option<&[u32]>) -> usize {
    let (nx, ny) = (grid.nx as i64, grid.ny as i64);
    debug_assert!(cells[uav] as i64 == r * nx + c);
    let (ddr, ddc) = (dr - r, dc - c);
    if ddr == 0 && ddc == 0 {
        return STAY;
    }
    let want = control_of_step(ddc.signum() as i32, ddr.signum() as i32) as i64;
    let field = moves_to_dest.filter(|d| d[cells[uav]] != UNREACHABLE);
    if field.is_none() {
        // Without a field the move straight towards `dest` (turn 0) beats
        // every other when it is legal: the loop below would pick it.
        let (sc, sr) = CONTROL_STEPS[want as usize];
        let (tr, tc) = (r + sr as i64, c + sc as i64);
        if tr >= 0 && tc >= 0 && tr < ny && tc < nx {
            let to = (tr * nx + tc) as usize;
            if grid.is_free(to) && cells.iter().enumerate().all(|(j, &o)| j == uav || o != to) {
                return want as usize;
            }
        }
    }
    let mut best: Option<(u32, i64, i64, usize)> = None;
    for u in 0..STAY {
        // Turn from the wanted direction, in 45-degree units (0..=4).
        let turn = (u as i64 - want).rem_euclid(8);
        let turn = turn.min(8 - turn);
        if field.is_none() && turn > 2 {
            continue;
        }
        let (sc, sr) = CONTROL_STEPS[u];
        let (tr, tc) = (r + sr as i64, c + sc as i64);
        if tr < 0 || tc < 0 || tr >= ny || tc >= nx {
            continue;
        }
        let to = (tr * nx + tc) as usize;
        // Grid::legal for a move already inside the grid: a free cell no other UAV holds.
        if !grid.is_free(to) || cells.iter().enumerate().any(|(j, &o)| j != uav && o == to) {
            continue;
        }
        let moves = match field {
            Some(d) if d[to] > d[cells[uav]] => continue,
            Some(d) => d[to],
            None => 0,
        };
        // Squared distance to the destination after the move.
        let dist = (dr - tr) * (dr - tr) + (dc - tc) * (dc - tc);
        if best.is_none_or(|b| (moves, turn, dist) < (b.0, b.1, b.2)) {
            best = Some((moves, turn, dist, u));
        }
    }
    best.map_or(STAY, |b| b.3)
}

/// The cells UAVs at `cells` can reach within `horizon` moves (Chebyshev
/// distance; with a mask, free cells within `horizon` moves along free
/// cells), as a sorted list without repeats.
pub fn reachable_cells(grid: &Grid, cells: &[usize], horizon: usize) -> Vec<u32> {
    let mut mark = vec![false; grid.n_cells()];
    for &cell in cells {
        let (r, c) = grid.row_col(cell);
        let (r0, r1) = (r.saturating_sub(horizon), (r + horizon).min(grid.ny - 1));
        let (c0, c1) = (c.saturating_sub(horizon), (c + horizon).min(grid.nx - 1));
        let field = grid.distances_from(cell);
        for rr in r0..=r1 {
            for cc in c0..=c1 {
                let i = grid.index(rr, cc);
                if field.as_ref().is_none_or(|d| d[i] as usize <= horizon) {
                    mark[i] = true;
                }
            }
        }
    }
    mark.iter().enumerate().filter(|(_, &m)| m).map(|(i, _)| i as u32).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::AreaParams;

    #[test]
    fn decode_walks_to_destinations_in_order() {
        let g = Grid::new(&AreaParams::default());
        let start = g.index(5, 5);
        let mut out = Vec::new();
        // Destination 1: (5, 8), then (2, 8).
        decode(&g, &[start], &[0], 6, &[g.index(5, 8) as u32, g.index(2, 8) as u32], &mut out);
        assert_eq!(out, vec![0, 0, 0, 6, 6, 6]);
        // No genes: stay.
        decode(&g, &[start], &[0], 3, &[], &mut out);
        assert_eq!(out, vec![8, 8, 8]);
    }

    #[test]
    fn blocked_moves_turn_aside() {
        let g = Grid::new(&AreaParams::default());
        let (a, b) = (g.index(5, 5), g.index(5, 6));
        // UAV 0 wants east, where UAV 1 sits: it goes north-east or south-east.
        let u = step_towards(&g, &[a, b], 0, g.index(5, 9));
        assert!(u == 1 || u == 7);
    }
}

#[cfg(test)]
mod step_tests {
    use super::*;
    use crate::scenario::AreaParams;
    use proptest::prelude::*;

    /// step_towards_with as it was at 8f46c54 (the full search over the eight moves).
    fn reference(grid: &Grid, cells: &[usize], uav: usize, dest: usize) -> usize {
        let (nx, ny) = (grid.nx as i64, grid.ny as i64);
        let here = cells[uav] as i64;
        let (r, c) = (here / nx, here % nx);
        let (dr, dc) = (dest as i64 / nx, dest as i64 % nx);
        if dr == r && dc == c {
            return STAY;
        }
        let want = control_of_step((dc - c).signum() as i32, (dr - r).signum() as i32) as i64;
        let mut best: Option<(i64, i64, usize)> = None;
        for u in 0..STAY {
            let turn = (u as i64 - want).rem_euclid(8);
            let turn = turn.min(8 - turn);
            if turn > 2 {
                continue;
            }
            let (sc, sr) = CONTROL_STEPS[u];
            let (tr, tc) = (r + sr as i64, c + sc as i64);
            if tr < 0 || tc < 0 || tr >= ny || tc >= nx || !grid.legal(cells, uav, u) {
                continue;
            }
            let dist = (dr - tr) * (dr - tr) + (dc - tc) * (dc - tc);
            if best.is_none_or(|b| (turn, dist) < (b.0, b.1)) {
                best = Some((turn, dist, u));
            }
        }
        best.map_or(STAY, |b| b.2)
    }

    /// decode as it was before it kept rows and columns (cells moved by `Grid::apply`).
    fn decode_reference(grid: &Grid, cells: &[usize], searching: &[usize], horizon: usize, genes: &[u32]) -> Vec<u8> {
        let ns = searching.len();
        let mut out = vec![STAY as u8; ns * horizon];
        let mut cells = cells.to_vec();
        let mut dest: Vec<Option<usize>> = vec![None; ns];
        let mut next = 0;
        for q in 0..horizon {
            for (s, &uav) in searching.iter().enumerate() {
                while dest[s].is_none_or(|d| d == cells[uav]) {
                    match genes.get(next) {
                        Some(&g) => {
                            next += 1;
                            dest[s] = Some(g as usize).filter(|&d| d != cells[uav] && grid.is_free(d));
                        }
                        None => {
                            dest[s] = None;
                            break;
                        }
                    }
                }
                let u = dest[s].map_or(STAY, |d| step_towards(grid, &cells, uav, d));
                cells[uav] = grid.apply(cells[uav], u).expect("decoded moves are legal");
                out[s * horizon + q] = u as u8;
            }
        }
        out
    }

    proptest! {
        #[test]
        fn decode_is_the_walk_of_step_towards(
            nx in 1usize..12, ny in 1usize..12, masked in any::<bool>(), n_uavs in 1usize..5, tracking in any::<bool>(),
            picks in prop::collection::vec(0u32..1000, 4), genes in prop::collection::vec(0u32..1000, 0..12), horizon in 1usize..12,
        ) {
            let mut sc = crate::Scenario::paper();
            sc.area = AreaParams { width: nx as f64 * 100.0, height: ny as f64 * 100.0, ..AreaParams::default() };
            if masked && nx > 2 && ny > 2 {
                let (w, h) = (sc.area.width, sc.area.height);
                sc.no_fly = vec![crate::scenario::NoFlyZone { polygon: vec![[0.3 * w, 0.3 * h], [0.7 * w, 0.35 * h], [0.5 * w, 0.8 * h]] }];
            }
            let g = Grid::of(&sc);
            let mut free: Vec<usize> = (0..g.n_cells()).filter(|&c| g.is_free(c)).collect();
            prop_assume!(free.len() >= n_uavs);
            // Distinct free cells for the UAVs; the last one tracking (not searching) if asked.
            let cells: Vec<usize> = picks[..n_uavs].iter().map(|&p| free.remove(p as usize % free.len())).collect();
            let searching: Vec<usize> = (0..n_uavs).filter(|&i| !(tracking && n_uavs > 1 && i == n_uavs - 1)).collect();
            let genes: Vec<u32> = genes.iter().map(|&x| x % g.n_cells() as u32).collect();
            let mut out = Vec::new();
            decode(&g, &cells, &searching, horizon, &genes, &mut out);
            prop_assert_eq!(out, decode_reference(&g, &cells, &searching, horizon, &genes));
        }

        #[test]
        fn the_straight_move_shortcut_picks_what_the_search_picks(
            side in 1usize..7, cells in prop::collection::vec(0usize..49, 1..6), dest in 0usize..49, uav in 0usize..6,
        ) {
            let g = Grid::new(&AreaParams { width: side as f64 * 100.0, height: side as f64 * 100.0, ..AreaParams::default() });
            let n = g.n_cells();
            let mut cs: Vec<usize> = cells.iter().map(|&c| c % n).collect();
            cs.dedup();
            let uav = uav % cs.len();
            prop_assert_eq!(step_towards(&g, &cs, uav, dest % n), reference(&g, &cs, uav, dest % n));
        }
    }
}
