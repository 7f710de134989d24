//! The true targets: initial placement from the priors and the evasive
//! Gauss-Markov motion of each step (Eq 1-5, convention iii).

use crate::error::WorldError;
use crate::grid::Grid;
use crate::model::evasion::{evasive_force, step_distribution};
use crate::rng::normal_pair;
use crate::scenario::{MotionParams, Prior};
use rand::RngExt;

/// Plain rejection draws per target before the exact envelope sampler takes over.
const PLACEMENT_TRIES: usize = 100_000;

fn occupied_by_other(grid: &Grid, targets: &[[f64; 2]], skip: usize, cell: (usize, usize)) -> bool {
    targets
        .iter()
        .enumerate()
        .any(|(k, t)| k != skip && grid.cell_of(*t) == cell)
}

/// Draw one point from a prior (not yet truncated).
fn draw<R: RngExt + ?Sized>(grid: &Grid, prior: &Prior, rng: &mut R) -> [f64; 2] {
    match prior {
        Prior::Uniform => [rng.random::<f64>() * grid.width, rng.random::<f64>() * grid.height],
        Prior::Normal { mean, cov } => {
            // Cholesky factor of the 2 x 2 covariance.
            let l00 = cov[0][0].sqrt();
            let l10 = cov[1][0] / l00;
            let l11 = (cov[1][1] - l10 * l10).sqrt();
            let (z0, z1) = normal_pair(rng);
            [mean[0] + l00 * z0, mean[1] + l10 * z0 + l11 * z1]
        }
    }
}

/// Initial positions: target j from prior j truncated to the free cells of
/// the area less the mission cells earlier targets hold (exact). The first draws are plain
/// rejection (draw, redraw until inside and free); a prior with little mass
/// inside goes on to the exact envelope sampler of [`super::placement`], so
/// that every prior validation accepts is placed for every seed.
pub fn place_targets<R: RngExt + ?Sized>(grid: &Grid, priors: &[Prior], rng: &mut R) -> Result<Vec<[f64; 2]>, WorldError> {
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(priors.len());
    for (j, prior) in priors.iter().enumerate() {
        let mut placed = false;
        for _ in 0..PLACEMENT_TRIES {
            let p = draw(grid, prior, rng);
            if grid.free_point(p) && !occupied_by_other(grid, &out, usize::MAX, grid.cell_of(p)) {
                out.push(p);
                placed = true;
                break;
            }
        }
        if !placed {
            let occupied: Vec<(usize, usize)> = out.iter().map(|t| grid.cell_of(*t)).collect();
            let p = super::placement::sample_truncated(grid, prior, &occupied, rng)
                .ok_or(WorldError::Placement { target: j, tries: PLACEMENT_TRIES })?;
            out.push(p);
        }
    }
    Ok(out)
}

/// Reflect a coordinate into [0, len).
fn reflect(v: f64, len: f64) -> f64 {
    let r = if v < 0.0 {
        -v
    } else if v >= len {
        2.0 * len - v
    } else {
        v
    };
    r.clamp(0.0, len * (1.0 - 1e-15))
}

/// Reflect the end `p` of a move from `x` (a point of a free cell) off the
/// masked mission cells, as the area's edge reflects it: the mask is made of
/// whole cells, so a move that ends in a masked cell crosses the line between
/// x's cell and that cell, and is mirrored in it. A move crosses at most one
/// column line and one row line (|step| <= L_Tmax <= L_T <= L_U); it is
/// mirrored in the column line if the cell across it (same row as x) is
/// masked, in the row line if the cell across that is, and in both if only
/// the diagonal cell is. The result lies in a free cell: x's, or the free
/// side neighbour the move reached.
fn reflect_off_mask(grid: &Grid, x: [f64; 2], p: [f64; 2]) -> [f64; 2] {
    let (r1, c1) = grid.cell_of(p);
    if grid.is_free(grid.index(r1, c1)) {
        return p;
    }
    let (r0, c0) = grid.cell_of(x);
    // The line between cells k0 and k1 (|k1 - k0| <= 1), and the mirror of v in it, kept on k0's side.
    let mirror = |v: f64, k0: usize, k1: usize| {
        let line = k0.max(k1) as f64 * grid.l_u;
        let (lo, hi) = (k0 as f64 * grid.l_u, (k0 + 1) as f64 * grid.l_u);
        (2.0 * line - v).clamp(lo, hi.next_down())
    };
    let across_col = c1 != c0 && !grid.is_free(grid.index(r0, c1));
    let across_row = r1 != r0 && !grid.is_free(grid.index(r1, c0));
    let (flip_x, flip_y) = match (across_col, across_row) {
        (false, false) => (true, true), // only the diagonal cell is masked
        other => other,
    };
    [if flip_x { mirror(p[0], c0, c1) } else { p[0] }, if flip_y { mirror(p[1], r0, r1) } else { p[1] }]
}

/// One step of every target, in target order (Eq 4, 5).
///
/// The move is drawn from N(mu, sigma^2 I) with the force of all UAVs, capped
/// at L_Tmax in length and reflected at the border and at masked cells
/// ([`reflect_off_mask`]). A move into a mission cell that another target
/// holds is redrawn, up to `max_resample` times; after that the target stays
/// where it is.
pub fn move_targets<R: RngExt + ?Sized>(
    grid: &Grid,
    targets: &mut [[f64; 2]],
    uavs: &[[f64; 2]],
    headings: &[[f64; 2]],
    m: &MotionParams,
    rng: &mut R,
) {
    for j in 0..targets.len() {
        let x = targets[j];
        let force = evasive_force(x, uavs, headings, m);
        let (shift, sigma) = step_distribution(force, m.l_tmax);
        for _ in 0..m.max_resample.max(1) as usize {
            let (z0, z1) = normal_pair(rng);
            let mut d = [shift[0] + sigma * z0, shift[1] + sigma * z1];
            let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
            if len > m.l_tmax {
                let k = m.l_tmax / len;
                d = [d[0] * k, d[1] * k];
            }
            let mut p = [reflect(x[0] + d[0], grid.width), reflect(x[1] + d[1], grid.height)];
            if grid.mask.is_some() {
                p = reflect_off_mask(grid, x, p);
            }
            if !occupied_by_other(grid, targets, j, grid.cell_of(p)) {
                targets[j] = p;
                break;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{paper_targets, AreaParams};

    #[test]
    fn moves_are_capped_and_inside() {
        let g = Grid::new(&AreaParams::default());
        let m = MotionParams::default();
        let mut rng = crate::rng::from_seed(3);
        let mut t = place_targets(&g, &paper_targets(), &mut rng).unwrap();
        for _ in 0..500 {
            let before = t.clone();
            move_targets(&g, &mut t, &[[2500.0, 1500.0]], &[[1.0, 0.0]], &m, &mut rng);
            for (a, b) in before.iter().zip(&t) {
                let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
                assert!(d <= m.l_tmax + 1e-9);
                assert!(g.contains(*b));
            }
            assert_ne!(g.cell_of(t[0]), g.cell_of(t[1]));
        }
    }

    #[test]
    fn reflect_stays_inside() {
        assert_eq!(reflect(-3.0, 10.0), 3.0);
        assert_eq!(reflect(12.0, 10.0), 8.0);
        assert!(reflect(10.0, 10.0) < 10.0);
    }
}
