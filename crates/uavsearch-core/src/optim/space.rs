//! What an optimizer knows of a planning problem, and the genomes it proposes.

use crate::grid::Grid;
use rand::RngExt;
use rand_pcg::Pcg64;

/// Redraws of a random gene that falls on a masked cell.
pub const GENE_REDRAWS: usize = 16;

/// A candidate as an optimizer sees it. The planner turns each kind into the
/// searching UAVs' controls over the horizon.
#[derive(Clone, Debug, PartialEq)]
pub enum Genome {
    /// The priority encoding: N_L destination cells (Section 5.1.1).
    Priority(Vec<u32>),
    /// The motion encoding: one control (0..9) per searching UAV per step,
    /// laid out `[s * N_K + q]`; moves may be illegal.
    Motion(Vec<u8>),
    /// A continuous relaxation of the priority encoding: for each of N_L genes,
    /// a (column, row) position in cell units, rounded to the cell that holds it.
    Real(Vec<f64>),
    /// Phung and Ha's motion encoding: a 2-D vector per searching UAV per step
    /// (`[2 (s * N_K + q)]`, `[... + 1]`), decoded to the move of its octant.
    MotionReal(Vec<f64>),
}

/// The shape of the search space of one planning step.
#[derive(Clone, Debug)]
pub struct SearchSpace {
    pub nx: usize,
    pub ny: usize,
    /// N_K.
    pub horizon: usize,
    /// The cells of the searching UAVs.
    pub uav_cells: Vec<usize>,
    /// N_L: genes of a priority chromosome.
    pub n_l: usize,
    /// Cells a searching UAV can reach within the horizon (sorted).
    pub reachable: Vec<u32>,
    /// Cells held by UAVs that do not plan (trackers): obstacles.
    pub obstacles: Vec<usize>,
    /// The bounding box of `reachable`, in cell units: [col_lo, col_hi) x [row_lo, row_hi).
    pub bounds: [f64; 4],
    /// Random motion genomes avoid revisiting their own cells where they can
    /// (set with `baselines.me_reject_revisits`, whose plans must not revisit).
    pub self_avoiding: bool,
    /// The grid (for its legality rule and mask).
    pub grid: Grid,
}

impl SearchSpace {
    pub fn new(grid: &Grid, uav_cells: Vec<usize>, horizon: usize, n_l: usize) -> Self {
        Self::with_obstacles(grid, uav_cells, Vec::new(), horizon, n_l)
    }

    pub fn with_obstacles(grid: &Grid, uav_cells: Vec<usize>, obstacles: Vec<usize>, horizon: usize, n_l: usize) -> Self {
        let reachable = crate::encoding::reachable_cells(grid, &uav_cells, horizon);
        let (mut b0, mut b1, mut b2, mut b3) = (f64::INFINITY, 0.0f64, f64::INFINITY, 0.0f64);
        for &c in &reachable {
            let (col, row) = ((c as usize % grid.nx) as f64, (c as usize / grid.nx) as f64);
            b0 = b0.min(col);
            b1 = b1.max(col + 1.0);
            b2 = b2.min(row);
            b3 = b3.max(row + 1.0);
        }
        if reachable.is_empty() {
            (b0, b1, b2, b3) = (0.0, grid.nx as f64, 0.0, grid.ny as f64);
        }
        SearchSpace {
            nx: grid.nx,
            ny: grid.ny,
            horizon,
            uav_cells,
            n_l,
            reachable,
            obstacles,
            bounds: [b0, b1, b2, b3],
            self_avoiding: false,
            grid: grid.clone(),
        }
    }

    pub fn n_searching(&self) -> usize {
        self.uav_cells.len()
    }

    /// Controls of a motion genome: N_S * N_K.
    pub fn n_controls(&self) -> usize {
        self.uav_cells.len() * self.horizon
    }

    /// A random destination: a cell within reach of a random searching UAV.
    /// With a mask, a masked draw is redrawn (up to [`GENE_REDRAWS`] times;
    /// the decoder skips a masked gene that remains).
    pub fn random_gene(&self, rng: &mut Pcg64) -> u32 {
        let mut g = self.draw_gene(rng);
        if self.grid.mask.is_some() {
            for _ in 0..GENE_REDRAWS {
                if self.grid.is_free(g as usize) {
                    break;
                }
                g = self.draw_gene(rng);
            }
        }
        g
    }

    fn draw_gene(&self, rng: &mut Pcg64) -> u32 {
        if self.uav_cells.is_empty() {
            return rng.random_range(0..(self.nx * self.ny) as u32);
        }
        let cell = self.uav_cells[rng.random_range(0..self.uav_cells.len())];
        let (r, c) = (cell / self.nx, cell % self.nx);
        let h = self.horizon;
        let rr = rng.random_range(r.saturating_sub(h)..=(r + h).min(self.ny - 1));
        let cc = rng.random_range(c.saturating_sub(h)..=(c + h).min(self.nx - 1));
        (rr * self.nx + cc) as u32
    }

    pub fn random_priority(&self, rng: &mut Pcg64) -> Vec<u32> {
        (0..self.n_l).map(|_| self.random_gene(rng)).collect()
    }

    /// A cell's (column, row) in cell units, the centre of the cell.
    pub fn cell_xy(&self, cell: u32) -> (f64, f64) {
        let c = cell as usize;
        ((c % self.nx) as f64 + 0.5, (c / self.nx) as f64 + 0.5)
    }

    /// The cell holding a continuous position, clamped into the grid.
    pub fn cell_at(&self, x: f64, y: f64) -> u32 {
        let c = (x.floor().max(0.0) as usize).min(self.nx - 1);
        let r = (y.floor().max(0.0) as usize).min(self.ny - 1);
        (r * self.nx + c) as u32
    }

    /// A random real genome: the cell centre of a random gene, jittered inside the cell.
    pub fn random_real(&self, rng: &mut Pcg64) -> Vec<f64> {
        let mut x = Vec::with_capacity(2 * self.n_l);
        for _ in 0..self.n_l {
            let g = self.random_gene(rng) as usize;
            x.push((g % self.nx) as f64 + rng.random::<f64>());
            x.push((g / self.nx) as f64 + rng.random::<f64>());
        }
        x
    }

    /// A random motion genome whose moves are all legal: each step, each UAV
    /// picks uniformly among the moves (without stay when `with_stay` is false)
    /// that [`Grid::legal`] allows among the other searching UAVs and the
    /// obstacles; a UAV boxed in stays. With `self_avoiding`, it picks among
    /// those that do not return to a cell of its own path, when there are any.
    pub fn random_legal_motion(&self, rng: &mut Pcg64, with_stay: bool) -> Vec<u8> {
        use crate::grid::STAY;
        let (nk, ns) = (self.horizon, self.uav_cells.len());
        // The searching UAVs' cells, then the obstacles': one list for the legality rule.
        let mut cells: Vec<usize> = self.uav_cells.iter().chain(&self.obstacles).copied().collect();
        let mut paths: Vec<Vec<usize>> = self.uav_cells.iter().map(|&c| vec![c]).collect();
        let mut out = vec![STAY as u8; ns * nk];
        let n_moves = if with_stay { STAY + 1 } else { STAY };
        for q in 0..nk {
            for s in 0..ns {
                let legal: Vec<usize> = (0..n_moves).filter(|&u| self.grid.legal(&cells, s, u)).collect();
                let to = |u: usize| self.grid.apply(cells[s], u).expect("a legal move");
                let fresh: Vec<usize> = if self.self_avoiding {
                    legal.iter().copied().filter(|&u| !paths[s].contains(&to(u))).collect()
                } else {
                    Vec::new()
                };
                let pick = if fresh.is_empty() { &legal } else { &fresh };
                let u = if pick.is_empty() { STAY } else { pick[rng.random_range(0..pick.len())] };
                cells[s] = to(u);
                paths[s].push(cells[s]);
                out[s * nk + q] = u as u8;
            }
        }
        out
    }

    /// The priority list a real genome stands for.
    pub fn real_to_priority(&self, x: &[f64]) -> Vec<u32> {
        x.chunks_exact(2).map(|p| self.cell_at(p[0], p[1])).collect()
    }

    /// The controls a motion-vector genome stands for: each vector's octant
    /// (0 = east, counter-clockwise), as Phung and Ha's `MotionDecode`.
    pub fn motion_vectors_to_controls(x: &[f64]) -> Vec<u8> {
        x.chunks_exact(2)
            .map(|v| {
                let angle = v[1].atan2(v[0]);
                ((8.0 * angle / std::f64::consts::TAU + 8.0).round() as i64).rem_euclid(8) as u8
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::encoding::motion::{is_legal, revisits};

    #[test]
    fn self_avoiding_random_walks_do_not_revisit() {
        let g = Grid::new(&crate::scenario::AreaParams::default());
        let cells = vec![g.index(20, 20), g.index(20, 23)];
        let mut space = SearchSpace::new(&g, cells.clone(), 20, 12);
        let mut rng = crate::rng::from_seed(5);
        let (mut plain, mut avoiding) = (0, 0);
        for _ in 0..50 {
            let u = space.random_legal_motion(&mut rng, false);
            assert!(is_legal(&g, &cells, &[0, 1], 20, &u));
            plain += revisits(&g, &cells, &[0, 1], 20, &u) as usize;
        }
        space.self_avoiding = true;
        for _ in 0..50 {
            let u = space.random_legal_motion(&mut rng, false);
            assert!(is_legal(&g, &cells, &[0, 1], 20, &u));
            avoiding += revisits(&g, &cells, &[0, 1], 20, &u) as usize;
        }
        // A plain random walk of 20 moves almost always crosses itself; a
        // self-avoiding one only when it boxes itself in.
        assert!(plain >= 40, "{plain}");
        assert!(avoiding <= 5, "{avoiding}");
    }
}
