//! The motion encoding: one of the nine controls per UAV per step. Its
//! offspring can be illegal (a move out of the grid or into a cell another UAV
//! holds): the planner gives such a plan the worst fitness.

use crate::grid::{Grid, STAY};

/// Whether every move of a motion genome is legal ([`Grid::legal`]: inside
/// the grid, off masked cells and off the cells the other UAVs hold), UAV
/// after UAV, step after step.
pub fn is_legal(grid: &Grid, cells: &[usize], searching: &[usize], horizon: usize, genes: &[u8]) -> bool {
    let mut cells = cells.to_vec();
    for q in 0..horizon {
        for (s, &uav) in searching.iter().enumerate() {
            let u = genes[s * horizon + q] as usize;
            if u > STAY || !grid.legal(&cells, uav, u) {
                return false;
            }
            cells[uav] = grid.apply(cells[uav], u).expect("a legal move");
        }
    }
    true
}

/// Whether a motion genome makes some UAV revisit a cell within the horizon
/// (its start cell included). Phung and Ha's MPSO rejects such paths; here
/// that is an option (`baselines.me_reject_revisits`). The genome must be legal.
pub fn revisits(grid: &Grid, cells: &[usize], searching: &[usize], horizon: usize, genes: &[u8]) -> bool {
    for (s, &uav) in searching.iter().enumerate() {
        let mut path = Vec::with_capacity(horizon + 1);
        let mut at = cells[uav];
        path.push(at);
        for q in 0..horizon {
            at = grid.apply(at, genes[s * horizon + q] as usize).unwrap_or(at);
            if path.contains(&at) {
                return true;
            }
            path.push(at);
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_back_or_a_stay_revisits() {
        let g = Grid::new(&crate::scenario::AreaParams::default());
        let start = [g.index(5, 5)];
        assert!(!revisits(&g, &start, &[0], 3, &[0, 0, 2]));
        assert!(revisits(&g, &start, &[0], 2, &[0, 4])); // east then west
        assert!(revisits(&g, &start, &[0], 2, &[0, STAY as u8]));
    }
}
