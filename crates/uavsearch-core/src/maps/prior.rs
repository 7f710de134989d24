//! The initial probability map from the target priors (Table 2, line 1).
//!
//! p(cell) = 1 - prod_j (1 - P_j(cell)), where P_j is the mass of target j's
//! prior in the cell, with the prior truncated to the free cells of the area
//! (renormalised over them; masked cells hold 0).

use crate::error::ScenarioError;
use crate::grid::Grid;
use crate::model::normal::{cdf, pdf};
use crate::scenario::Prior;

/// 8-point Gauss-Legendre nodes and weights on [-1, 1] (positive half).
const GL_X: [f64; 4] = [0.183_434_642_495_649_8, 0.525_532_409_916_329, 0.796_666_477_413_626_7, 0.960_289_856_497_536_3];
const GL_W: [f64; 4] = [0.362_683_783_378_362, 0.313_706_645_877_887_3, 0.222_381_034_453_374_5, 0.101_228_536_290_376_3];

/// The mass of a 2-D normal in each fine cell of the grid, row-major, not yet normalised.
///
/// Along y the marginal density is integrated by Gauss-Legendre (8 nodes per
/// cell); along x the conditional normal is integrated exactly through its CDF.
fn normal_cell_masses(g: &Grid, mean: [f64; 2], cov: [[f64; 2]; 2]) -> Vec<f64> {
    let (sxx, sxy, syy) = (cov[0][0], cov[0][1], cov[1][1]);
    let sy = syy.sqrt();
    let slope = sxy / syy;
    let s_cond = (sxx - sxy * sxy / syy).sqrt();
    let mut out = vec![0.0; g.n_fine()];
    let mut cdfs = vec![0.0; g.mx + 1];
    for r in 0..g.my {
        let (y0, y1) = (r as f64 * g.l_t, (r + 1) as f64 * g.l_t);
        let (mid, half) = (0.5 * (y0 + y1), 0.5 * (y1 - y0));
        for k in 0..8 {
            let (node, w) = if k < 4 { (-GL_X[k], GL_W[k]) } else { (GL_X[k - 4], GL_W[k - 4]) };
            let y = mid + half * node;
            let dens = pdf((y - mean[1]) / sy) / sy * w * half;
            if dens == 0.0 {
                continue;
            }
            let m = mean[0] + slope * (y - mean[1]);
            for (c, v) in cdfs.iter_mut().enumerate() {
                *v = cdf((c as f64 * g.l_t - m) / s_cond);
            }
            let row = &mut out[r * g.mx..(r + 1) * g.mx];
            for c in 0..g.mx {
                row[c] += dens * (cdfs[c + 1] - cdfs[c]);
            }
        }
    }
    out
}

/// Zero the fine cells of masked mission cells.
fn zero_masked(g: &Grid, m: &mut [f64]) {
    for (fr, row) in m.chunks_exact_mut(g.mx).enumerate() {
        for (fc, v) in row.iter_mut().enumerate() {
            if !g.is_free((fr / g.gamma_t) * g.nx + fc / g.gamma_t) {
                *v = 0.0;
            }
        }
    }
}

/// P_j of every fine cell for one prior, truncated to the free cells of the
/// area (sums to 1; 0 in masked cells).
pub fn prior_masses(g: &Grid, prior: &Prior, j: usize) -> Result<Vec<f64>, ScenarioError> {
    match prior {
        Prior::Uniform if g.mask.is_none() => Ok(vec![1.0 / g.n_fine() as f64; g.n_fine()]),
        Prior::Uniform => {
            let mut m = vec![1.0 / (g.n_free() * g.gamma_t * g.gamma_t) as f64; g.n_fine()];
            zero_masked(g, &mut m);
            Ok(m)
        }
        Prior::Normal { mean, cov } => {
            let mut m = normal_cell_masses(g, *mean, *cov);
            if g.mask.is_some() {
                zero_masked(g, &mut m);
                let total: f64 = m.iter().sum();
                if !(total > 1e-12) {
                    return Err(ScenarioError::inconsistent(
                        format!("targets[{j}]"),
                        format!("the prior puts no mass in the free cells of the area (mass {total:e} inside area.boundary and outside the no_fly zones); move its mean into the free area"),
                    ));
                }
            }
            let total: f64 = m.iter().sum();
            if !(total > 1e-12) {
                return Err(ScenarioError::inconsistent(
                    format!("targets[{j}]"),
                    format!("the prior puts no mass inside the area (mass {total:e}); move its mean inside"),
                ));
            }
            m.iter_mut().for_each(|v| *v /= total);
            Ok(m)
        }
    }
}

/// The initial probability map: p = 1 - prod_j (1 - P_j).
pub fn initial_probability(g: &Grid, priors: &[Prior]) -> Result<Vec<f64>, ScenarioError> {
    let mut miss = vec![1.0; g.n_fine()];
    for (j, prior) in priors.iter().enumerate() {
        for (m, p) in miss.iter_mut().zip(prior_masses(g, prior, j)?) {
            *m *= 1.0 - p;
        }
    }
    Ok(miss.into_iter().map(|m| 1.0 - m).collect())
}

/// The map the UAVs start from (Table 2, line 1), for `maps.prior`: from the
/// targets' priors, or from as many uniform priors (Table 8's "without prior
/// information" while the true targets start from `targets`).
pub fn initial_map(g: &Grid, priors: &[Prior], belief: crate::scenario::MapPrior) -> Result<Vec<f64>, ScenarioError> {
    match belief {
        crate::scenario::MapPrior::Targets => initial_probability_shared(g, priors),
        crate::scenario::MapPrior::Uniform => initial_probability_shared(g, &vec![Prior::Uniform; priors.len()]),
    }
}

/// [`initial_probability`], computed once per process for each grid and set
/// of priors (envs reset a world per episode; the prior does not depend on the seed).
pub fn initial_probability_shared(g: &Grid, priors: &[Prior]) -> Result<Vec<f64>, ScenarioError> {
    use std::sync::{Arc, Mutex, OnceLock};
    type Cache = Mutex<Vec<(Grid, Vec<Prior>, Arc<Vec<f64>>)>>;
    static CACHE: OnceLock<Cache> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(Vec::new()));
    if let Some((_, _, p)) = cache.lock().unwrap_or_else(|e| e.into_inner()).iter().find(|(gg, pp, _)| gg == g && pp == priors) {
        return Ok(p.as_ref().clone());
    }
    let p = initial_probability(g, priors)?;
    let mut c = cache.lock().unwrap_or_else(|e| e.into_inner());
    if c.len() >= 8 {
        c.remove(0);
    }
    c.push((g.clone(), priors.to_vec(), Arc::new(p.clone())));
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{paper_targets, AreaParams};

    #[test]
    fn masses_sum_to_one_and_peak_at_mean() {
        let g = Grid::new(&AreaParams::default());
        let m = prior_masses(&g, &paper_targets()[0], 0).unwrap();
        let total: f64 = m.iter().sum();
        assert!((total - 1.0).abs() < 1e-12);
        let (imax, _) = m.iter().enumerate().fold((0, 0.0), |a, (i, &v)| if v > a.1 { (i, v) } else { a });
        // Mean [2500, 1500] lies on the corner of fine cells (row 29/30, col 49/50).
        let (r, c) = (imax / g.mx, imax % g.mx);
        assert!((29..=30).contains(&r) && (49..=50).contains(&c));
    }

    #[test]
    fn the_shared_prior_is_the_prior() {
        let g = Grid::new(&AreaParams::default());
        let t = paper_targets();
        let direct = initial_probability(&g, &t).unwrap();
        assert_eq!(initial_probability_shared(&g, &t).unwrap(), direct);
        assert_eq!(initial_probability_shared(&g, &t).unwrap(), direct);
        assert_ne!(initial_probability_shared(&g, &t[..1]).unwrap(), direct);
    }

    #[test]
    fn a_uniform_belief_is_the_uniform_prior_whatever_the_targets() {
        use crate::scenario::MapPrior;
        let g = Grid::new(&AreaParams::default());
        let t = paper_targets();
        let uniform = initial_probability(&g, &[Prior::Uniform, Prior::Uniform]).unwrap();
        assert_eq!(initial_map(&g, &t, MapPrior::Uniform).unwrap(), uniform);
        assert_eq!(initial_map(&g, &t, MapPrior::Targets).unwrap(), initial_probability(&g, &t).unwrap());
    }

    #[test]
    fn far_prior_is_refused() {
        let g = Grid::new(&AreaParams::default());
        let p = Prior::Normal { mean: [1e6, 1e6], cov: [[1.0, 0.0], [0.0, 1.0]] };
        assert!(prior_masses(&g, &p, 0).is_err());
    }
}
