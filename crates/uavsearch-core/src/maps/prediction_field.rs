//! Eq 10 on the field path: UAVs at mission-cell centres, their forces read
//! from the precomputed tables of [`ForceField`] (exact, not approximated),
//! on the grid's free cells (see [`super`]'s note on masks). One set of
//! inputs ([`FieldPrediction`]), and three ways to run it: the whole map
//! ([`FieldPrediction::run`]), the whole map on `maps.threads` threads
//! ([`FieldPrediction::run_on`], `prediction_split`) and some output rows
//! only ([`FieldPrediction::run_rows`], `prediction_rows`).

use super::rows::predict_ranges_on;
use super::split::predict_split;
use super::{predict_rows, FineShape, Forces, RowScratch, UavPose};
use crate::grid::Grid;
use crate::maps::ForceField;

/// The inputs of Eq 10 on the field path.
#[derive(Clone, Copy)]
pub struct FieldPrediction<'a> {
    pub grid: &'a Grid,
    pub field: &'a ForceField,
    /// The UAVs whose forces move the targets (cell and last control).
    pub uavs: &'a [UavPose],
    /// L_Tmax, metres.
    pub l_tmax: f64,
    /// `maps.force_cutoff`: 0, the exact prediction; above 0, the opt-in fast
    /// physics (source cells where |F| is below it take the stencil of no force).
    pub cutoff: f64,
}

impl<'a> FieldPrediction<'a> {
    /// The exact prediction (no cut-off).
    pub fn exact(grid: &'a Grid, field: &'a ForceField, uavs: &'a [UavPose], l_tmax: f64) -> Self {
        FieldPrediction { grid, field, uavs, l_tmax, cutoff: 0.0 }
    }

    /// Eq 10 of the map `p` into `out`, on the calling thread.
    pub fn run(&self, p: &[f64], out: &mut [f64], scratch: &mut RowScratch) {
        self.run_on(1, p, out, scratch)
    }

    /// [`FieldPrediction::run`] on `threads` threads (`maps.threads`): with 2,
    /// the exact prediction (no cut-off) shares its rows with the process's
    /// helper thread (`prediction_split`), the same bits as on one.
    pub fn run_on(&self, threads: usize, p: &[f64], out: &mut [f64], scratch: &mut RowScratch) {
        let (shape, poses) = self.inputs(p, out);
        let forces = self.forces(&poses);
        if threads >= 2 && self.cutoff == 0.0 && shape.rows >= 2 {
            predict_split(crate::isa::best(), p, shape, self.l_tmax, &forces, scratch, out);
        } else {
            predict_rows(p, shape, self.l_tmax, &forces, scratch, out);
        }
    }

    /// [`FieldPrediction::run`] for the output rows `ranges` only (half-open,
    /// ascending, disjoint), the same bits there as in the whole map; the
    /// other rows of `out` are left as they were. With the fast physics
    /// (`cutoff` > 0) the whole map is predicted.
    pub fn run_rows(&self, ranges: &[(usize, usize)], p: &[f64], out: &mut [f64], scratch: &mut RowScratch) {
        if self.cutoff > 0.0 {
            return self.run(p, out, scratch);
        }
        let (shape, poses) = self.inputs(p, out);
        assert!(ranges.windows(2).all(|w| w[0].1 <= w[1].0), "ranges ascending and disjoint");
        predict_ranges_on(crate::isa::best(), p, shape, self.l_tmax, &self.forces(&poses), ranges, scratch, out);
    }

    /// The UAVs as the field path reads them: (row, column, control).
    pub(super) fn poses(&self) -> Vec<(usize, usize, usize)> {
        self.uavs
            .iter()
            .map(|u| {
                let (r, c) = self.grid.row_col(u.cell);
                (r, c, u.control)
            })
            .collect()
    }

    /// The map's shape and [`FieldPrediction::poses`], the maps `p` and `out`
    /// checked against the grid.
    fn inputs(&self, p: &[f64], out: &[f64]) -> (FineShape, Vec<(usize, usize, usize)>) {
        let g = self.grid;
        let shape = FineShape { rows: g.my, cols: g.mx, cell: g.l_t };
        assert_eq!(p.len(), shape.rows * shape.cols);
        assert_eq!(out.len(), p.len());
        (shape, self.poses())
    }

    fn forces<'b>(&'b self, poses: &'b [(usize, usize, usize)]) -> Forces<'b> {
        Forces::Field { field: self.field, poses, mask: self.grid.mask.as_deref(), cutoff: self.cutoff }
    }
}
