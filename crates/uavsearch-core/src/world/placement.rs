//! Exact sampling of a target's start from its prior truncated to the free
//! part of the area (the free cells of the mask, less the mission cells
//! earlier targets hold).
//!
//! Plain rejection (draw from the prior, redraw until the point is inside and
//! free) is exact but its cost is 1 / (mass inside), unbounded for a prior that
//! puts little mass inside the area. This sampler is exact at any mass: the
//! free area is cut into rectangles, each with an upper bound of the density on
//! it (the minimum of the quadratic form over the rectangle, found exactly);
//! rectangles are split until the bounds are tight, a rectangle is chosen in
//! proportion to its bound, a point uniformly inside it, and the point is kept
//! with probability density / bound (rejection from a piecewise-constant
//! envelope). The refinement keeps the acceptance rate at least 1/2, so the
//! number of draws is geometric with mean below 2, for every prior and seed.

use crate::grid::Grid;
use crate::scenario::Prior;
use rand::RngExt;
use std::collections::BinaryHeap;

/// Splits before the envelope is used as it is (still exact, possibly slower).
const MAX_SPLITS: usize = 200_000;

/// The inverse covariance of a prior; zero for the uniform prior.
#[derive(Clone, Copy, Debug)]
struct Form {
    mean: [f64; 2],
    a: f64,
    b: f64,
    c: f64,
}

impl Form {
    fn of(prior: &Prior) -> Self {
        match prior {
            Prior::Uniform => Form { mean: [0.0, 0.0], a: 0.0, b: 0.0, c: 0.0 },
            Prior::Normal { mean, cov } => {
                let det = cov[0][0] * cov[1][1] - cov[0][1] * cov[1][0];
                Form { mean: *mean, a: cov[1][1] / det, b: -cov[0][1] / det, c: cov[0][0] / det }
            }
        }
    }

    /// (p - mean)^T Sigma^-1 (p - mean).
    fn q(&self, x: f64, y: f64) -> f64 {
        let (dx, dy) = (x - self.mean[0], y - self.mean[1]);
        self.a * dx * dx + 2.0 * self.b * dx * dy + self.c * dy * dy
    }

    /// The minimum of q over the rectangle (a convex quadratic: at the mean if
    /// it lies inside, else on one of the four edges, each a 1-D quadratic).
    fn q_min(&self, r: &Rect) -> f64 {
        let [mx, my] = self.mean;
        if (r.x0..=r.x1).contains(&mx) && (r.y0..=r.y1).contains(&my) {
            return 0.0;
        }
        let mut best = f64::INFINITY;
        for x in [r.x0, r.x1] {
            let dx = x - mx;
            let dy = if self.c > 0.0 { (-self.b * dx / self.c).clamp(r.y0 - my, r.y1 - my) } else { 0.0 };
            best = best.min(self.q(x, my + dy));
        }
        for y in [r.y0, r.y1] {
            let dy = y - my;
            let dx = if self.a > 0.0 { (-self.b * dy / self.a).clamp(r.x0 - mx, r.x1 - mx) } else { 0.0 };
            best = best.min(self.q(mx + dx, y));
        }
        best.max(0.0)
    }

    /// The maximum of q over the rectangle (a convex function: at a corner).
    fn q_max(&self, r: &Rect) -> f64 {
        [(r.x0, r.y0), (r.x0, r.y1), (r.x1, r.y0), (r.x1, r.y1)]
            .iter()
            .map(|&(x, y)| self.q(x, y))
            .fold(0.0, f64::max)
    }
}

#[derive(Clone, Copy, Debug)]
struct Rect {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl Rect {
    fn area(&self) -> f64 {
        (self.x1 - self.x0) * (self.y1 - self.y0)
    }

    fn halves(&self) -> [Rect; 2] {
        if self.x1 - self.x0 >= self.y1 - self.y0 {
            let m = 0.5 * (self.x0 + self.x1);
            [Rect { x1: m, ..*self }, Rect { x0: m, ..*self }]
        } else {
            let m = 0.5 * (self.y0 + self.y1);
            [Rect { y1: m, ..*self }, Rect { y0: m, ..*self }]
        }
    }
}

/// A rectangle with its density bounds relative to the lowest q of the region.
#[derive(Clone, Copy, Debug)]
struct Piece {
    rect: Rect,
    q_min: f64,
    upper: f64,
    lower: f64,
}

impl PartialEq for Piece {
    fn eq(&self, o: &Self) -> bool {
        self.gap() == o.gap()
    }
}
impl Eq for Piece {}
impl PartialOrd for Piece {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Piece {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.gap().total_cmp(&o.gap())
    }
}

impl Piece {
    fn new(rect: Rect, f: &Form, q0: f64) -> Piece {
        let q_min = f.q_min(&rect);
        let area = rect.area();
        Piece { rect, q_min, upper: area * (-(q_min - q0) / 2.0).exp(), lower: area * (-(f.q_max(&rect) - q0) / 2.0).exp() }
    }

    fn gap(&self) -> f64 {
        self.upper - self.lower
    }
}

/// The free area as rectangles: in each mission row, the runs of free cells
/// (not masked, not occupied).
fn free_rects(grid: &Grid, occupied: &[(usize, usize)]) -> Vec<Rect> {
    let mut out = Vec::new();
    for r in 0..grid.ny {
        let mut taken: Vec<usize> = occupied.iter().filter(|o| o.0 == r).map(|o| o.1).collect();
        if grid.mask.is_some() {
            taken.extend((0..grid.nx).filter(|&c| !grid.is_free(grid.index(r, c))));
        }
        taken.sort_unstable();
        taken.dedup();
        let mut start = 0;
        for c in taken.into_iter().chain(std::iter::once(grid.nx)) {
            if c > start {
                out.push(Rect {
                    x0: start as f64 * grid.l_u,
                    x1: if c == grid.nx { grid.width } else { c as f64 * grid.l_u },
                    y0: r as f64 * grid.l_u,
                    y1: if r + 1 == grid.ny { grid.height } else { (r + 1) as f64 * grid.l_u },
                });
            }
            start = c + 1;
        }
    }
    out
}

/// One exact draw from `prior` truncated to the free cells. None only if no
/// cell is free (validation allows at most one target per mission cell).
pub fn sample_truncated<R: RngExt + ?Sized>(grid: &Grid, prior: &Prior, occupied: &[(usize, usize)], rng: &mut R) -> Option<[f64; 2]> {
    let f = Form::of(prior);
    let rects = free_rects(grid, occupied);
    if rects.is_empty() {
        return None;
    }
    let q0 = rects.iter().map(|r| f.q_min(r)).fold(f64::INFINITY, f64::min);
    let mut heap: BinaryHeap<Piece> = rects.into_iter().map(|r| Piece::new(r, &f, q0)).collect();
    let (mut up, mut low): (f64, f64) = heap.iter().fold((0.0, 0.0), |(u, l), p| (u + p.upper, l + p.lower));
    let mut splits = 0;
    while up > 2.0 * low && splits < MAX_SPLITS {
        let Some(p) = heap.pop() else { break };
        up -= p.upper;
        low -= p.lower;
        for h in p.rect.halves() {
            let q = Piece::new(h, &f, q0);
            up += q.upper;
            low += q.lower;
            heap.push(q);
        }
        splits += 1;
    }
    // A fixed order, so that the draw depends on the seed alone.
    let mut pieces = heap.into_vec();
    pieces.sort_by(|a, b| (a.rect.y0, a.rect.x0).partial_cmp(&(b.rect.y0, b.rect.x0)).unwrap_or(std::cmp::Ordering::Equal));
    let mut cum = Vec::with_capacity(pieces.len());
    let mut total = 0.0;
    for p in &pieces {
        total += p.upper;
        cum.push(total);
    }
    loop {
        let u: f64 = rng.random::<f64>() * total;
        let k = cum.partition_point(|&c| c <= u).min(pieces.len() - 1);
        let p = &pieces[k];
        let r = p.rect;
        let x = r.x0 + rng.random::<f64>() * (r.x1 - r.x0);
        let y = r.y0 + rng.random::<f64>() * (r.y1 - r.y0);
        let keep: f64 = rng.random();
        if keep < (-(f.q(x, y) - p.q_min) / 2.0).exp() {
            let pt = [x, y];
            // Rounding can put a point on the far edge of its rectangle: redraw it.
            if grid.free_point(pt) && !occupied.contains(&grid.cell_of(pt)) {
                return Some(pt);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::AreaParams;

    #[test]
    fn matches_the_truncated_normal_and_avoids_occupied_cells() {
        let g = Grid::new(&AreaParams { width: 1000.0, height: 1000.0, l_u: 100.0, l_t: 50.0, ..AreaParams::default() });
        let prior = Prior::Normal { mean: [-150.0, 300.0], cov: [[10000.0, 0.0], [0.0, 10000.0]] };
        let mut rng = crate::rng::from_seed(1);
        let occupied = [(3, 0)];
        let n = 20000;
        let mut mean_x = 0.0;
        for _ in 0..n {
            let p = sample_truncated(&g, &prior, &occupied, &mut rng).unwrap();
            assert!(g.contains(p) && g.cell_of(p) != (3, 0));
            mean_x += p[0] / n as f64;
        }
        // x alone is N(-150, 100) truncated to [0, 1000): mean = -150 + 100 phi(1.5) / (1 - Phi(1.5)).
        let z = 1.5f64;
        let phi = (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt();
        let tail = 0.5 * libm::erfc(z / std::f64::consts::SQRT_2);
        let expected = -150.0 + 100.0 * phi / tail;
        // Row 3, column 0 is excluded, which shifts the mean right a little; allow for it.
        assert!((mean_x - expected).abs() < 6.0, "{mean_x} vs {expected}");
    }

    #[test]
    fn a_narrow_prior_far_outside_is_placed() {
        let g = Grid::new(&AreaParams::default());
        let prior = Prior::Normal { mean: [-400.0, -400.0], cov: [[100.0, 0.0], [0.0, 100.0]] };
        let mut rng = crate::rng::from_seed(2);
        let p = sample_truncated(&g, &prior, &[], &mut rng).unwrap();
        assert!(p[0] < 5.0 && p[1] < 5.0, "{p:?}");
        assert!(sample_truncated(&g, &prior, &[(0, 0)], &mut rng).is_some());
    }
}
