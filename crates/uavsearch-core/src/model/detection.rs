//! The detection model of a UAV (Section 2.3, Eq 6).

use crate::scenario::SensingParams;

/// Eq 6: the detection probability at distance `d` (metres).
#[inline]
pub fn detection_probability(d: f64, s: &SensingParams) -> f64 {
    if d < s.d_min {
        s.p_max
    } else if d < s.d_max {
        s.p_min + (s.p_max - s.p_min) * (s.d_max - d) / (s.d_max - s.d_min)
    } else {
        s.p_min
    }
}

/// One cell of a detection window: its offset from the UAV's cell and its p^D.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowCell {
    pub d_row: i32,
    pub d_col: i32,
    pub p_d: f64,
}

/// The gamma_D x gamma_D detection window centred on a UAV (Fig 5).
///
/// The paper's 1-based window index m has offset `m - ceil(gamma_D / 2)`; here
/// cells are listed row by row with 0-based offsets in [-h, h], h = gamma_D / 2.
#[derive(Clone, Debug, PartialEq)]
pub struct DetectionWindow {
    pub half: i32,
    pub cells: Vec<WindowCell>,
}

impl DetectionWindow {
    pub fn new(s: &SensingParams, l_u: f64) -> Self {
        let half = (s.gamma_d / 2) as i32;
        let mut cells = Vec::with_capacity((s.gamma_d * s.gamma_d) as usize);
        for d_row in -half..=half {
            for d_col in -half..=half {
                // Eq 6: d_mn = L_U * sqrt((m - ceil(gamma_D/2))^2 + (n - ceil(gamma_D/2))^2).
                let d = l_u * ((d_row * d_row + d_col * d_col) as f64).sqrt();
                cells.push(WindowCell {
                    d_row,
                    d_col,
                    p_d: detection_probability(d, s),
                });
            }
        }
        DetectionWindow { half, cells }
    }

    pub fn side(&self) -> usize {
        (2 * self.half + 1) as usize
    }

    /// Like [`Self::cells_around`], with each cell's row and column too:
    /// `(place, cell, row, col, p_d)`.
    pub fn cells_around_rc<'a>(
        &'a self,
        grid: &'a crate::grid::Grid,
        cell: usize,
    ) -> impl Iterator<Item = (usize, usize, usize, usize, f64)> + 'a {
        let (r, c) = grid.row_col(cell);
        self.cells.iter().enumerate().filter_map(move |(k, w)| {
            let nr = r as i64 + w.d_row as i64;
            let nc = c as i64 + w.d_col as i64;
            if nr < 0 || nc < 0 || nr >= grid.ny as i64 || nc >= grid.nx as i64 {
                None
            } else {
                let (nr, nc) = (nr as usize, nc as usize);
                let cell = nr * grid.nx + nc;
                grid.is_free(cell).then_some((k, cell, nr, nc, w.p_d))
            }
        })
    }

    /// The mission cells of the window around `cell` that lie inside the grid
    /// and are free (a masked cell holds no target and is not read), with
    /// their position in the window (row-major) and their p^D.
    pub fn cells_around<'a>(
        &'a self,
        grid: &'a crate::grid::Grid,
        cell: usize,
    ) -> impl Iterator<Item = (usize, usize, f64)> + 'a {
        let (r, c) = grid.row_col(cell);
        self.cells.iter().enumerate().filter_map(move |(k, w)| {
            let nr = r as i64 + w.d_row as i64;
            let nc = c as i64 + w.d_col as i64;
            if nr < 0 || nc < 0 || nr >= grid.ny as i64 || nc >= grid.nx as i64 {
                None
            } else {
                let cell = grid.index(nr as usize, nc as usize);
                grid.is_free(cell).then_some((k, cell, w.p_d))
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq6_paper_values() {
        let s = SensingParams::default();
        assert_eq!(detection_probability(0.0, &s), 0.95);
        assert!((detection_probability(100.0, &s) - 0.95).abs() < 1e-15);
        assert!((detection_probability(200.0, &s) - 0.7).abs() < 1e-15);
        assert_eq!(detection_probability(400.0, &s), 0.2);
        assert_eq!(detection_probability(1e9, &s), 0.2);
    }

    #[test]
    fn window_is_centred() {
        let w = DetectionWindow::new(&SensingParams::default(), 100.0);
        assert_eq!(w.side(), 5);
        assert_eq!(w.cells.len(), 25);
        assert_eq!(w.cells[12].d_row, 0);
        assert_eq!(w.cells[12].p_d, 0.95);
        let g = crate::grid::Grid::new(&crate::scenario::AreaParams::default());
        assert_eq!(w.cells_around(&g, 0).count(), 9);
    }
}
