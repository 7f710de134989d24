//! The mission grid, the probability grid and the nine UAV controls (Section 2.1, 3.1),
//! and the free-cell mask of an area of any shape ([`mask`], not in the paper).
//!
//! Conventions (all 0-based, unlike the paper's 1-based indices): x runs along the
//! columns and y along the rows, with row 0 at y = 0. A cell's index is
//! `row * n_cols + col`.

pub mod mask;
pub mod polygon;

use crate::scenario::{AreaParams, Scenario};
use mask::{Mask, Shapes};
use std::sync::Arc;

/// The nine controls. The paper numbers them 1..9 (Fig 2) with 9 = stay; here
/// they are 0-based: 0..7 are the eight neighbours counter-clockwise from east,
/// and 8 ([`STAY`]) is staying in the current cell.
pub const N_CONTROLS: usize = 9;
/// The 0-based index of the control "stay" (the paper's control 9).
pub const STAY: usize = 8;
/// (d_col, d_row) of each control: E, NE, N, NW, W, SW, S, SE, stay.
pub const CONTROL_STEPS: [(i32, i32); N_CONTROLS] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
    (0, 0),
];

/// The control that moves by (d_col, d_row), each in {-1, 0, 1}.
pub fn control_of_step(dc: i32, dr: i32) -> usize {
    CONTROL_STEPS
        .iter()
        .position(|&s| s == (dc.signum(), dr.signum()))
        .expect("every sign pair is a control")
}

/// The unit heading of a control, or zero for stay.
pub fn heading_of(control: usize) -> [f64; 2] {
    let (dc, dr) = CONTROL_STEPS[control];
    let n = ((dc * dc + dr * dr) as f64).sqrt();
    if n == 0.0 {
        [0.0, 0.0]
    } else {
        [dc as f64 / n, dr as f64 / n]
    }
}

/// Geometry of both grids of one area.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub width: f64,
    pub height: f64,
    /// L_U.
    pub l_u: f64,
    /// L_T.
    pub l_t: f64,
    /// N_x, N_y: columns and rows of the mission grid.
    pub nx: usize,
    pub ny: usize,
    /// gamma_T = L_U / L_T.
    pub gamma_t: usize,
    /// M_x, M_y: columns and rows of the probability grid.
    pub mx: usize,
    pub my: usize,
    /// The free cells of an area with a boundary or no-fly zones; None when
    /// every cell is free (the paper's square).
    pub mask: Option<Arc<Mask>>,
}

impl Grid {
    /// The grid of a validated scenario: its area's geometry and the mask of
    /// its boundary and no-fly zones.
    pub fn of(s: &Scenario) -> Self {
        let mut g = Grid::new(&s.area);
        let zones: Vec<&[[f64; 2]]> = s.no_fly.iter().map(|z| z.polygon.as_slice()).collect();
        g.mask = Mask::shared(g.nx, g.ny, g.l_u, g.gamma_t, Shapes { boundary: &s.area.boundary, no_fly: &zones });
        g
    }

    /// The geometry of a validated area, every cell free (the boundary and
    /// the no-fly zones are applied by [`Grid::of`]).
    pub fn new(a: &AreaParams) -> Self {
        let nx = (a.width / a.l_u).round() as usize;
        let ny = (a.height / a.l_u).round() as usize;
        let gamma_t = (a.l_u / a.l_t).round() as usize;
        Grid {
            width: a.width,
            height: a.height,
            l_u: a.l_u,
            l_t: a.l_t,
            nx,
            ny,
            gamma_t,
            mx: nx * gamma_t,
            my: ny * gamma_t,
            mask: None,
        }
    }

    /// Whether a mission cell is free (outside every no-fly zone and inside the boundary).
    #[inline]
    pub fn is_free(&self, cell: usize) -> bool {
        self.mask.as_ref().is_none_or(|m| m.free[cell])
    }

    /// Free mission cells.
    pub fn n_free(&self) -> usize {
        self.mask.as_ref().map_or(self.n_cells(), |m| m.n_free)
    }

    /// Whether a point lies in the area and in a free cell.
    pub fn free_point(&self, p: [f64; 2]) -> bool {
        self.contains(p) && {
            let (r, c) = self.cell_of(p);
            self.is_free(self.index(r, c))
        }
    }

    pub fn n_cells(&self) -> usize {
        self.nx * self.ny
    }

    pub fn n_fine(&self) -> usize {
        self.mx * self.my
    }

    /// The mission cell (row, col) that holds a point, clamped into the grid.
    pub fn cell_of(&self, p: [f64; 2]) -> (usize, usize) {
        let col = ((p[0] / self.l_u).floor().max(0.0) as usize).min(self.nx - 1);
        let row = ((p[1] / self.l_u).floor().max(0.0) as usize).min(self.ny - 1);
        (row, col)
    }

    pub fn index(&self, row: usize, col: usize) -> usize {
        row * self.nx + col
    }

    pub fn row_col(&self, cell: usize) -> (usize, usize) {
        (cell / self.nx, cell % self.nx)
    }

    /// Centre of a mission cell, metres.
    pub fn center(&self, cell: usize) -> [f64; 2] {
        let (r, c) = self.row_col(cell);
        [(c as f64 + 0.5) * self.l_u, (r as f64 + 0.5) * self.l_u]
    }

    /// Centre of a probability cell (row, col), metres.
    pub fn fine_center(&self, row: usize, col: usize) -> [f64; 2] {
        [(col as f64 + 0.5) * self.l_t, (row as f64 + 0.5) * self.l_t]
    }

    /// The cell reached from `cell` by `control`, or None if the move leaves
    /// the grid or enters a masked cell: the area's one rule of where a UAV may go.
    #[inline]
    pub fn apply(&self, cell: usize, control: usize) -> Option<usize> {
        self.apply_rect(cell, control).filter(|&to| self.is_free(to))
    }

    /// The cell reached from `cell` by `control` in the grid's rectangle,
    /// masked or not; None if it leaves the grid.
    #[inline]
    pub fn apply_rect(&self, cell: usize, control: usize) -> Option<usize> {
        let (r, c) = self.row_col(cell);
        let (dc, dr) = CONTROL_STEPS[control];
        let (nr, nc) = (r as i64 + dr as i64, c as i64 + dc as i64);
        if nr < 0 || nc < 0 || nr >= self.ny as i64 || nc >= self.nx as i64 {
            None
        } else {
            Some(self.index(nr as usize, nc as usize))
        }
    }

    /// The controls UAV `uav` may take given where every UAV stands
    /// (`cells[i]` is UAV i's mission cell): those that keep it inside the
    /// grid, off masked cells ([`Grid::apply`]) and off every other UAV's
    /// cell; stay is always legal. This is the one rule of the decoders, the
    /// planners, the envs' action masks, Python planners and the resolution
    /// of outside controls.
    pub fn legal_controls(&self, cells: &[usize], uav: usize) -> [bool; N_CONTROLS] {
        let mut out = [false; N_CONTROLS];
        for (u, legal) in out.iter_mut().enumerate() {
            *legal = self.legal(cells, uav, u);
        }
        out
    }

    /// One entry of [`Grid::legal_controls`]: whether UAV `uav` may take `control`.
    #[inline]
    pub fn legal(&self, cells: &[usize], uav: usize, control: usize) -> bool {
        self.apply(cells[uav], control)
            .is_some_and(|to| control == STAY || cells.iter().enumerate().all(|(j, &c)| j == uav || c != to))
    }

    /// The moves from `from` to every cell along free cells, for a grid with
    /// a mask (cached per source cell); None without a mask, where
    /// [`Grid::moves_between`] is the Chebyshev distance.
    pub fn distances_from(&self, from: usize) -> Option<Arc<Vec<u32>>> {
        self.mask.as_ref().map(|m| m.distances(from))
    }

    /// Chebyshev distance between two mission cells: the number of moves
    /// between them in the rectangle (ignoring the mask; see [`Grid::distances_from`]).
    pub fn moves_between(&self, a: usize, b: usize) -> usize {
        let (ra, ca) = self.row_col(a);
        let (rb, cb) = self.row_col(b);
        ra.abs_diff(rb).max(ca.abs_diff(cb))
    }

    /// Whether a point lies inside the area (half-open on the far sides).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        p[0] >= 0.0 && p[1] >= 0.0 && p[0] < self.width && p[1] < self.height
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_grid_sizes() {
        let g = Grid::new(&AreaParams::default());
        assert_eq!((g.nx, g.ny, g.gamma_t, g.mx, g.my), (40, 40, 2, 80, 80));
        assert_eq!(g.cell_of([850.0, 850.0]), (8, 8));
        assert_eq!(g.center(g.index(8, 8)), [850.0, 850.0]);
    }

    #[test]
    fn legal_controls_keep_inside_and_off_others() {
        let g = Grid::new(&AreaParams::default());
        // UAV 0 in the corner (0, 0), UAV 1 east of it.
        let cells = [g.index(0, 0), g.index(0, 1)];
        let legal = g.legal_controls(&cells, 0);
        let allowed: Vec<usize> = (0..N_CONTROLS).filter(|&u| legal[u]).collect();
        assert_eq!(allowed, vec![1, 2, STAY]); // NE, N, stay; E is held, the rest leave the grid
        assert!(g.legal_controls(&cells, 1)[4] == false && g.legal_controls(&cells, 1)[STAY]);
    }

    #[test]
    fn controls_round_trip() {
        for u in 0..N_CONTROLS {
            let (dc, dr) = CONTROL_STEPS[u];
            assert_eq!(control_of_step(dc, dr), u);
        }
        let g = Grid::new(&AreaParams::default());
        assert_eq!(g.apply(0, 5), None);
        assert_eq!(g.apply(0, 1), Some(41));
        assert_eq!(g.apply(0, STAY), Some(0));
    }
}
