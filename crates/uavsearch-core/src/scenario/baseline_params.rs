//! Parameters of the optimizers the paper compares IGAFA with (Section 6.4).
//!
//! Every optimizer shares `igafa.n_p` (population) and `igafa.n_it`
//! (iterations), so that all run on the same budget of evaluations.

use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BaselineParams {
    /// PE-GA and ME-GA: crossover probability P_c (Section 6.4).
    pub ga_pc: f64,
    /// PE-GA and ME-GA: mutation probability P_m (Section 6.4).
    pub ga_pm: f64,
    /// ME-GA: parents of each multi-parent crossover (Alanezi et al.).
    pub ga_parents: i64,
    /// PSO (ME-PSO, PE-PSO): inertia, its damping per iteration, and the
    /// personal and global learning coefficients (Phung and Ha's MPSO).
    pub pso_w: f64,
    pub pso_w_damp: f64,
    pub pso_c1: f64,
    pub pso_c2: f64,
    /// PSO: the velocity bound as a multiple of each variable's range.
    pub pso_vmax: f64,
    /// PE-DE (DE/rand/1/bin): scale factor F and crossover rate CR.
    pub de_f: f64,
    pub de_cr: f64,
    /// PE-ABC: trials without improvement before a food source is abandoned.
    pub abc_limit: i64,
    /// ME-GA and ME-PSO: also give the worst fitness to a plan in which a UAV
    /// revisits a cell within the horizon, as Phung and Ha's MPSO rejects such
    /// paths. Off by default (revisits have value: the maps decay).
    pub me_reject_revisits: bool,
}

impl Default for BaselineParams {
    fn default() -> Self {
        BaselineParams {
            ga_pc: 0.7,
            ga_pm: 0.3,
            ga_parents: 3,
            pso_w: 1.0,
            pso_w_damp: 0.98,
            pso_c1: 2.5,
            pso_c2: 2.5,
            pso_vmax: 2.0,
            de_f: 0.5,
            de_cr: 0.9,
            abc_limit: 10,
            me_reject_revisits: false,
        }
    }
}
