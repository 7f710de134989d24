//! The free-cell mask of an area of any shape (not in the paper; see
//! docs/assumptions.md, "Areas of any shape").
//!
//! A mission cell is free when its centre lies inside the boundary polygon
//! (the whole rectangle when there is none) and outside every no-fly polygon;
//! a probability (fine) cell is free when its mission cell is. The mask is the
//! one place that says which cells a UAV may enter and a target may stand in:
//! [`super::Grid::apply`] refuses a move into a masked cell, and every
//! legality check goes through it ([`super::Grid::legal_controls`]).
//!
//! Rows are rasterised as spans: the polygon's crossings with the line
//! through the row's cell centres ([`super::polygon::crossings`]), so a mask
//! costs O(rows x edges + cells) and validation can count free cells without
//! building it.

use super::polygon::{contains, crossings, ring};
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// Bytes of cached geodesic distance fields per mask.
const DIST_CACHE_BYTES: usize = 64 << 20;

/// The first column whose centre lies at or right of `x`.
fn first_centre_from(x: f64, l_u: f64, nx: usize) -> usize {
    let centre = |c: usize| (c as f64 + 0.5) * l_u;
    let est = (x / l_u - 0.5).ceil();
    let mut c = if est.is_nan() || est <= 0.0 { 0 } else { (est as usize).min(nx) };
    while c > 0 && centre(c - 1) >= x {
        c -= 1;
    }
    while c < nx && centre(c) < x {
        c += 1;
    }
    c
}

/// The columns [c0, c1) of `row` whose centres a ring holds, ascending.
fn ring_spans(ring: &[[f64; 2]], nx: usize, l_u: f64, row: usize, xs: &mut Vec<f64>, out: &mut Vec<(usize, usize)>) {
    out.clear();
    crossings(ring, (row as f64 + 0.5) * l_u, xs);
    for pair in xs.chunks_exact(2) {
        let (c0, c1) = (first_centre_from(pair[0], l_u, nx), first_centre_from(pair[1], l_u, nx));
        if c1 > c0 {
            out.push((c0, c1));
        }
    }
}

/// The polygons of an area: the boundary (empty: none) and the no-fly zones.
#[derive(Clone, Copy, Debug)]
pub struct Shapes<'a> {
    pub boundary: &'a [[f64; 2]],
    pub no_fly: &'a [&'a [[f64; 2]]],
}

impl Shapes<'_> {
    pub fn is_empty(&self) -> bool {
        self.boundary.is_empty() && self.no_fly.is_empty()
    }

    /// The free columns of `row` of an `nx`-column grid of `l_u`-metre cells,
    /// as ascending disjoint spans [c0, c1).
    pub fn row_spans(&self, nx: usize, l_u: f64, row: usize, out: &mut Vec<(usize, usize)>) {
        let mut xs = Vec::new();
        let mut part = Vec::new();
        out.clear();
        if self.boundary.is_empty() {
            out.push((0, nx));
        } else {
            ring_spans(ring(self.boundary), nx, l_u, row, &mut xs, out);
        }
        if self.no_fly.is_empty() || out.is_empty() {
            return;
        }
        let mut blocked: Vec<(usize, usize)> = Vec::new();
        for zone in self.no_fly {
            ring_spans(ring(zone), nx, l_u, row, &mut xs, &mut part);
            blocked.extend_from_slice(&part);
        }
        blocked.sort_unstable();
        let mut free = Vec::with_capacity(out.len() + blocked.len());
        for &(b0, b1) in out.iter() {
            let mut start = b0;
            for &(z0, z1) in &blocked {
                if z1 <= start || z0 >= b1 {
                    continue;
                }
                if z0 > start {
                    free.push((start, z0));
                }
                start = start.max(z1);
            }
            if start < b1 {
                free.push((start, b1));
            }
        }
        *out = free;
    }

    /// Why the mission cell (row, col) is masked, or None if it is free (the
    /// point test of the same rule as [`Self::row_spans`]).
    pub fn masked_by(&self, l_u: f64, row: usize, col: usize) -> Option<String> {
        let p = [(col as f64 + 0.5) * l_u, (row as f64 + 0.5) * l_u];
        if !self.boundary.is_empty() && !contains(ring(self.boundary), p) {
            return Some("outside area.boundary".into());
        }
        self.no_fly.iter().position(|z| contains(ring(z), p)).map(|k| format!("inside no_fly[{k}]"))
    }

    /// Free mission cells of an nx x ny grid.
    pub fn count_free(&self, nx: usize, ny: usize, l_u: f64) -> usize {
        let mut spans = Vec::new();
        (0..ny)
            .map(|r| {
                self.row_spans(nx, l_u, r, &mut spans);
                spans.iter().map(|s| s.1 - s.0).sum::<usize>()
            })
            .sum()
    }
}

/// The free cells of one grid, and what the prediction and the planners need of them.
pub struct Mask {
    /// Per mission cell (row-major): free.
    pub free: Vec<bool>,
    pub n_free: usize,
    nx: usize,
    ny: usize,
    gamma_t: usize,
    /// Fine cells that are free and have a masked fine cell among their eight
    /// neighbours, row by row: the columns of fine row r are
    /// `edge_col[edge_start[r]..edge_start[r + 1]]` (Eq 10 renormalises them).
    edge_start: Vec<usize>,
    edge_col: Vec<usize>,
    /// Geodesic distance fields by source cell (lazily filled, bounded).
    dist: Mutex<HashMap<usize, Arc<Vec<u32>>>>,
}

impl std::fmt::Debug for Mask {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Mask {{ {} of {} cells free }}", self.n_free, self.free.len())
    }
}

impl PartialEq for Mask {
    fn eq(&self, o: &Self) -> bool {
        self.free == o.free && self.nx == o.nx && self.gamma_t == o.gamma_t
    }
}

/// Distance value of a cell no free path reaches.
pub const UNREACHABLE: u32 = u32::MAX;

impl Mask {
    /// The mask of an nx x ny grid of `l_u`-metre cells (gamma_T fine cells a
    /// side each); None when the shapes mask no cell.
    pub fn build(nx: usize, ny: usize, l_u: f64, gamma_t: usize, shapes: Shapes<'_>) -> Option<Mask> {
        if shapes.is_empty() {
            return None;
        }
        let mut free = vec![false; nx * ny];
        let mut spans = Vec::new();
        for r in 0..ny {
            shapes.row_spans(nx, l_u, r, &mut spans);
            for &(c0, c1) in &spans {
                free[r * nx + c0..r * nx + c1].iter_mut().for_each(|f| *f = true);
            }
        }
        let n_free = free.iter().filter(|&&f| f).count();
        if n_free == nx * ny {
            return None;
        }
        let (mx, my) = (nx * gamma_t, ny * gamma_t);
        let fine_free = |fr: i64, fc: i64| -> bool {
            fr < 0 || fc < 0 || fr >= my as i64 || fc >= mx as i64 || free[(fr as usize / gamma_t) * nx + fc as usize / gamma_t]
        };
        let mut edge_start = Vec::with_capacity(my + 1);
        let mut edge_col = Vec::new();
        for fr in 0..my as i64 {
            edge_start.push(edge_col.len());
            for fc in 0..mx as i64 {
                if !fine_free(fr, fc) {
                    continue;
                }
                let near_masked = (-1..=1).any(|dr| (-1..=1).any(|dc| !fine_free(fr + dr, fc + dc)));
                if near_masked {
                    edge_col.push(fc as usize);
                }
            }
        }
        edge_start.push(edge_col.len());
        Some(Mask { free, n_free, nx, ny, gamma_t, edge_start, edge_col, dist: Mutex::new(HashMap::new()) })
    }

    /// [`Mask::build`], once per process for each grid and set of shapes (a
    /// world is made per mission and per env episode; the distance fields
    /// cached in the mask then serve them all).
    pub fn shared(nx: usize, ny: usize, l_u: f64, gamma_t: usize, shapes: Shapes<'_>) -> Option<Arc<Mask>> {
        type Key = (usize, usize, u64, usize, Vec<[f64; 2]>, Vec<Vec<[f64; 2]>>);
        type Cache = Mutex<Vec<(Key, Option<Arc<Mask>>)>>;
        static CACHE: OnceLock<Cache> = OnceLock::new();
        if shapes.is_empty() {
            return None;
        }
        let key: Key = (nx, ny, l_u.to_bits(), gamma_t, shapes.boundary.to_vec(), shapes.no_fly.iter().map(|z| z.to_vec()).collect());
        let cache = CACHE.get_or_init(|| Mutex::new(Vec::new()));
        if let Some((_, m)) = cache.lock().unwrap_or_else(|e| e.into_inner()).iter().find(|(k, _)| *k == key) {
            return m.clone();
        }
        let m = Mask::build(nx, ny, l_u, gamma_t, shapes).map(Arc::new);
        let mut c = cache.lock().unwrap_or_else(|e| e.into_inner());
        if c.len() >= 8 {
            c.remove(0);
        }
        c.push((key, m.clone()));
        m
    }

    /// The columns of fine row `fr` whose Eq 10 stencil reaches a masked cell.
    #[inline]
    pub fn edge_cols(&self, fr: usize) -> &[usize] {
        &self.edge_col[self.edge_start[fr]..self.edge_start[fr + 1]]
    }

    /// Whether fine cell (fr, fc) is free; cells outside the grid are not.
    #[inline]
    pub fn fine_free(&self, fr: i64, fc: i64) -> bool {
        let (my, mx) = ((self.ny * self.gamma_t) as i64, (self.nx * self.gamma_t) as i64);
        fr >= 0 && fc >= 0 && fr < my && fc < mx && self.free[(fr as usize / self.gamma_t) * self.nx + fc as usize / self.gamma_t]
    }

    /// Moves from `from` to every mission cell along free cells (eight
    /// neighbours, as the UAVs move), [`UNREACHABLE`] where no path leads.
    /// Computed once per source cell (breadth-first) and cached.
    pub fn distances(&self, from: usize) -> Arc<Vec<u32>> {
        if let Some(d) = self.dist.lock().unwrap_or_else(|e| e.into_inner()).get(&from) {
            return d.clone();
        }
        let d = Arc::new(self.bfs(from));
        let mut cache = self.dist.lock().unwrap_or_else(|e| e.into_inner());
        if (cache.len() + 1) * 4 * self.free.len() > DIST_CACHE_BYTES {
            cache.clear();
        }
        cache.insert(from, d.clone());
        d
    }

    fn bfs(&self, from: usize) -> Vec<u32> {
        let (nx, ny) = (self.nx as i64, self.ny as i64);
        let mut d = vec![UNREACHABLE; self.free.len()];
        d[from] = 0;
        let mut frontier = vec![from];
        let mut next = Vec::new();
        let mut level = 0;
        while !frontier.is_empty() {
            level += 1;
            for &c in &frontier {
                let (r, col) = ((c / self.nx) as i64, (c % self.nx) as i64);
                for dr in -1..=1 {
                    for dc in -1..=1 {
                        let (nr, nc) = (r + dr, col + dc);
                        if nr < 0 || nc < 0 || nr >= ny || nc >= nx {
                            continue;
                        }
                        let n = (nr * nx + nc) as usize;
                        if self.free[n] && d[n] == UNREACHABLE {
                            d[n] = level;
                            next.push(n);
                        }
                    }
                }
            }
            std::mem::swap(&mut frontier, &mut next);
            next.clear();
        }
        d
    }
}

/// Bytes a mask of a grid needs at most (the memory estimate of a world).
pub fn bytes_needed(n_cells: usize, n_fine: usize) -> f64 {
    let fields = DIST_CACHE_BYTES.min(4 * n_cells * n_cells);
    (2 * n_cells + 9 * n_fine / 8) as f64 + fields as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spans_and_point_test_agree() {
        let boundary = [[0.0, 0.0], [1000.0, 0.0], [1000.0, 420.0], [630.0, 1000.0], [0.0, 1000.0]];
        let hole = [[200.0, 200.0], [520.0, 200.0], [520.0, 555.0], [200.0, 555.0]];
        let zones = [&hole[..]];
        let shapes = Shapes { boundary: &boundary, no_fly: &zones };
        let m = Mask::build(10, 10, 100.0, 2, shapes).unwrap();
        for r in 0..10 {
            for c in 0..10 {
                assert_eq!(m.free[r * 10 + c], shapes.masked_by(100.0, r, c).is_none(), "({r}, {c})");
            }
        }
        assert_eq!(shapes.masked_by(100.0, 3, 3).as_deref(), Some("inside no_fly[0]"));
        assert_eq!(shapes.masked_by(100.0, 9, 9).as_deref(), Some("outside area.boundary"));
        assert_eq!(shapes.count_free(10, 10, 100.0), m.n_free);
        // The hole holds centres 250..450 in x and 250..550 in y: 3 x 3 cells.
        assert_eq!((2..5).flat_map(|r| (2..5).map(move |c| (r, c))).filter(|&(r, c)| !m.free[r * 10 + c]).count(), 9);
    }

    #[test]
    fn distances_go_around_the_mask() {
        // A wall in column 5, open at row 9.
        let wall = [[500.0, 0.0], [600.0, 0.0], [600.0, 900.0], [500.0, 900.0]];
        let zones = [&wall[..]];
        let m = Mask::build(10, 10, 100.0, 1, Shapes { boundary: &[], no_fly: &zones }).unwrap();
        let d = m.distances(0);
        assert_eq!(d[4], 4);
        // (0, 4) -> (8, 4) -> (9, 5) -> (8, 6) -> (0, 6): 8 + 1 + 1 + 8.
        assert_eq!(d[6], 18);
        assert_eq!(d[5], UNREACHABLE);
        assert!(Arc::ptr_eq(&d, &m.distances(0)));
        // A mask that masks nothing is no mask.
        assert!(Mask::build(10, 10, 100.0, 1, Shapes { boundary: &[[0.0, 0.0], [1000.0, 0.0], [1000.0, 1000.0], [0.0, 1000.0]], no_fly: &[] }).is_none());
    }
}
