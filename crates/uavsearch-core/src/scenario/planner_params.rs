//! Parameters of the MPC objective (Eq 19-25) and of its evaluation.

use serde::{Deserialize, Serialize};

/// How a candidate plan's future maps are estimated (Section 4.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EvalMode {
    /// Faithful: each candidate's own UAV path drives Eq 10 and the
    /// no-detection updates, step by step.
    Rollout,
    /// Fast: one prediction of the map over the horizon per planning step,
    /// shared by all candidates; each candidate applies its own no-detection
    /// factors to the cells its windows revisit.
    Shared,
}

/// Who plans whose controls (`planner.coordination`; beyond the paper, whose
/// planner is central). docs/assumptions.md, "Communication".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Coordination {
    /// One planner for every searching UAV, on the shared maps (the paper's).
    Central,
    /// Each searching UAV plans its own controls on its own maps, the others'
    /// last plans heard held fixed (planner/coordination.rs).
    Decentralised,
}

/// Which candidates seed the optimizer's first batch (`planner.warm_start`;
/// not in the paper, receding-horizon practice; docs/assumptions.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WarmStart {
    /// None: the first batch is random (the paper's Table 1, line 3).
    Off,
    /// The previous step's best candidate: decoded from the new state, the
    /// previous best plan shifted by one step.
    Shifted,
    /// The greedy plan: each UAV's first destination is the cell the greedy
    /// method (Section 6.5) would move it to, then the previous best's genes.
    Greedy,
    /// Both seeds.
    Both,
    /// The course held: each searching UAV's destination is the last cell
    /// of a straight run of N_K moves along its last control (shorter where
    /// the run meets the border or a masked cell). No seed while a searching
    /// UAV stays or cannot move on. The straight run a guided approach to a
    /// far prior needs is one cell line among the ~(2 N_K + 1)^2 reachable
    /// destinations per UAV, which random candidates rarely hit
    /// (docs/benchmark.md, "The course held").
    Hold,
    /// The default of a user scenario: `hold` where the initial probability
    /// map has a prior, `off` where it is flat ([`crate::Scenario::map_is_flat`]),
    /// as measured on the benchmark suite (issue 20: docs/benchmark.md,
    /// docs/assumptions.md "Warm start"). Read it only through
    /// [`crate::Scenario::warm_start`]. [`crate::Scenario::paper`] and the
    /// paper's presets set `off`.
    Auto,
}

/// N_K of a scenario that does not set `planner.horizon` and whose initial
/// probability map has a prior: the paper's 20. (The second round of issue 20
/// made it 10; at 30 paired seeds on the benchmark suite, with the course
/// held, 10 was worse than 20 on two of the ten suite scenarios with a prior
/// and better on none: docs/benchmark.md, "Each default taken away".)
/// [`crate::Scenario::horizon`] applies it.
pub const DEFAULT_HORIZON: i64 = PAPER_HORIZON;

/// The default of `planner.horizon_flat`: N_K of a scenario that does not set
/// `planner.horizon` and whose initial map is flat (beyond the paper; issue
/// 20, docs/assumptions.md "The horizon of a user scenario").
pub const DEFAULT_HORIZON_FLAT: i64 = 5;

/// N_K of the paper (Section 6.2): [`crate::Scenario::paper`] and the paper's presets.
pub const PAPER_HORIZON: i64 = 20;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerParams {
    /// N_K: the horizon, in steps. Section 6.2 uses 20, which
    /// [`crate::Scenario::paper`] and the paper's presets set. Unset (the
    /// default): `horizon_flat` if the initial map is flat, else
    /// [`DEFAULT_HORIZON`], measured on the benchmark suite (issue 20:
    /// docs/benchmark.md, docs/assumptions.md "The horizon of a user
    /// scenario"). Read it only through [`crate::Scenario::horizon`]. Left
    /// out of the JSON when unset.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub horizon: Option<i64>,
    /// N_K of a scenario that leaves `horizon` unset and whose initial
    /// probability map is flat: no target prior, [`crate::Scenario::map_is_flat`]
    /// (beyond the paper). Ignored when `horizon` is set.
    pub horizon_flat: i64,
    /// lambda_E, lambda_H, lambda_R, lambda_C (Eq 25, Section 6.2).
    pub lambda_e: f64,
    pub lambda_h: f64,
    pub lambda_r: f64,
    pub lambda_c: f64,
    /// lambda_G: the weight of the guidance term J_G (beyond the paper; see
    /// `objective::guidance` and docs/assumptions.md). 0 is the paper's J.
    /// The default is the recommended value; [`crate::Scenario::paper`] and
    /// the paper's presets set 0.
    pub lambda_g: f64,
    pub mode: EvalMode,
    /// The 9 x 9 motion-cost matrix C of Eq 24, rows = previous control,
    /// columns = next control (0-based controls). Empty: the default, which
    /// grows linearly with the turn angle (see `turn_cost_matrix`).
    pub motion_cost: Vec<Vec<f64>>,
    /// In the default C, the cost of a step spent in place (a stay after a
    /// move, or after a stay), in the units of a 180-degree turn: by default
    /// that of the smallest turn (45 degrees). Staying is never free.
    pub stay_cost: f64,
    /// In the default C, the cost of moving off after a stay (any direction).
    pub start_cost: f64,
    /// Worker threads for evaluating candidates (0: all cores). Results do
    /// not depend on it.
    pub threads: i64,
    /// Central or decentralised planning; unset: decentralised with
    /// `[comms]`, central without ([`crate::Scenario::coordination`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coordination: Option<Coordination>,
    /// Warm start: candidates put in the optimizer's first batch in place of
    /// as many random ones (the budget is unchanged); see [`WarmStart`].
    /// `auto` by default (hold with a prior, off on a flat map); only
    /// optimizers that take seeds use it (IGAFA, `Optimizer::seed`).
    pub warm_start: WarmStart,
}

impl Default for PlannerParams {
    fn default() -> Self {
        PlannerParams {
            horizon: None,
            horizon_flat: DEFAULT_HORIZON_FLAT,
            lambda_e: 1.0,
            lambda_h: 0.5,
            lambda_r: 0.8,
            lambda_c: 0.1,
            lambda_g: 1.0,
            mode: EvalMode::Shared,
            motion_cost: Vec::new(),
            stay_cost: 0.25,
            start_cost: 0.0,
            threads: 1,
            coordination: None,
            warm_start: WarmStart::Auto,
        }
    }
}
