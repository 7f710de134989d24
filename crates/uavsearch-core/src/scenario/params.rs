//! Scenario parameters and their paper defaults (Section 6 of Wang et al. 2023).
//!
//! This file is the single place where each parameter and its default is defined.
//! The Python package reads these defaults through the binding
//! (`uavsearch._core.default_scenario_json`) instead of repeating them.

use serde::{Deserialize, Serialize};

/// The mission area and its two grids (Section 2.1 and 3.1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AreaParams {
    /// L_x: width of the area along x, metres.
    pub width: f64,
    /// L_y: height of the area along y, metres.
    pub height: f64,
    /// L_U: side of a mission (UAV motion) cell, metres.
    pub l_u: f64,
    /// L_T: side of a probability-map cell, metres. gamma_T = L_U / L_T.
    pub l_t: f64,
    /// An optional boundary polygon, metres (vertices in order, either way
    /// round; a closing copy of the first vertex is allowed): mission cells
    /// whose centre lies outside it are masked. Empty: the whole rectangle.
    /// Not in the paper; see docs/assumptions.md ("Areas of any shape").
    pub boundary: Vec<[f64; 2]>,
    /// Where the area lies on the Earth, for an area made from GeoJSON; none
    /// for a plain area (and then left out of the scenario's JSON, so plain
    /// scenarios keep their hash). Not in the paper; the mission never reads
    /// it: replays use it to show longitude and latitude (docs/areas.md).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub geo: Option<GeoRef>,
}

impl Default for AreaParams {
    fn default() -> Self {
        AreaParams {
            width: 4000.0,
            height: 4000.0,
            l_u: 100.0,
            l_t: 50.0,
            boundary: Vec::new(),
            geo: None,
        }
    }
}

/// The geographic reference of an area's metres: x east and y north are the
/// azimuthal equidistant projection (WGS 84) centred on `centre`, shifted so
/// that the point (0, 0) is `origin`. Both are [longitude, latitude], degrees.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeoRef {
    /// [longitude, latitude] of the projection's centre, degrees.
    pub centre: [f64; 2],
    /// [longitude, latitude] of the area's point (0, 0), degrees.
    pub origin: [f64; 2],
}

/// A no-fly zone: mission cells whose centre lies inside the polygon are
/// masked (no UAV enters them, no target stands in them). Not in the paper.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoFlyZone {
    /// The polygon, metres (as [`AreaParams::boundary`]).
    pub polygon: Vec<[f64; 2]>,
}

/// Target motion and evasion (Eq 1-5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MotionParams {
    /// L_Tmax: maximum move of a target in one step, metres.
    pub l_tmax: f64,
    /// A_a: amplitude of evasive force A (Eq 1).
    pub a_a: f64,
    /// delta_a: response distance of force A, metres (Eq 1).
    pub delta_a: f64,
    /// A_b: amplitude of evasive force B (Eq 2).
    pub a_b: f64,
    /// delta_b1: straight response distance of force B, metres (Eq 2).
    pub delta_b1: f64,
    /// delta_b2: vertical response distance of force B, metres (Eq 2).
    pub delta_b2: f64,
    /// Draws of a target's move before it stays put, when each draw lands in a
    /// mission cell another target holds (convention iii). Not in the paper.
    pub max_resample: i64,
}

impl Default for MotionParams {
    fn default() -> Self {
        MotionParams {
            l_tmax: 40.0,
            a_a: 1.0,
            delta_a: 600.0,
            a_b: 0.8,
            delta_b1: 500.0,
            delta_b2: 300.0,
            max_resample: 100,
        }
    }
}

/// UAV sensing (Eq 6) and the lock threshold (Table 2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensingParams {
    /// gamma_D: side of the detection window in mission cells (odd).
    pub gamma_d: i64,
    /// p^D_max.
    pub p_max: f64,
    /// p^D_min.
    pub p_min: f64,
    /// delta_Dmin, metres.
    pub d_min: f64,
    /// delta_Dmax, metres.
    pub d_max: f64,
    /// p^F: the false-alarm probability (Section 2.3). With `false_alarm =
    /// "per_uav"` (the default) it is the probability that a UAV raises a false
    /// alarm somewhere in its window in one step; with "per_cell", that one window
    /// cell does. The value is not in the paper: 0.15 is fitted to Table 4 with
    /// the paper's filter (`uavsearch reproduce calibrate-pf`; docs/assumptions.md).
    pub p_false: f64,
    /// How false alarms arise; see [`FalseAlarmModel`].
    pub false_alarm: FalseAlarmModel,
    /// Per-UAV false alarms at the area's edge: where the cell of a false alarm
    /// is drawn from; see [`FalseAlarmEdge`].
    pub false_alarm_edge: FalseAlarmEdge,
    /// p^D_thold: a UAV locks on a cell of its window whose P(T_rc) reaches this.
    pub p_thold: f64,
    /// The filter's likelihood of a reading (Eq 11-12); see [`LikelihoodModel`].
    pub likelihood: LikelihoodModel,
    /// p^F as the filter of Eq 11-12 takes it with `likelihood = "paper"`:
    /// P(alarm | no target) of every window cell. Unset (the default): equal
    /// to `p_false`, the paper's one p^F. Unused with "consistent".
    pub p_filter: Option<f64>,
}

impl SensingParams {
    /// The filter's p^F (`p_filter`, or `p_false` when unset).
    pub fn p_filter(&self) -> f64 {
        self.p_filter.unwrap_or(self.p_false)
    }
}

impl Default for SensingParams {
    fn default() -> Self {
        SensingParams {
            gamma_d: 5,
            p_max: 0.95,
            p_min: 0.2,
            d_min: 100.0,
            d_max: 400.0,
            p_false: 0.15,
            false_alarm: FalseAlarmModel::PerUav,
            false_alarm_edge: FalseAlarmEdge::Inside,
            p_thold: 0.75,
            likelihood: LikelihoodModel::Paper,
            p_filter: None,
        }
    }
}

/// The likelihood of one reading that the filter (Eq 11-12) applies; the
/// world's map update, both objective modes' virtual updates and hence the
/// lock rule use it (maps::likelihood; docs/assumptions.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LikelihoodModel {
    /// Eq 11 and Eq 12 exactly as printed: P(alarm | target) = p^D and
    /// P(alarm | no target) = p^F (`sensing.p_filter`) in every window cell.
    Paper,
    /// The likelihood derived from the false-alarm model: P(alarm | no
    /// target) = b, the probability that a false alarm lands on the cell
    /// (p^F / n_i per UAV), and P(alarm | target) = p^D + b - p^D b.
    Consistent,
}

/// How false alarms arise in one step (Section 2.3; docs/assumptions.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FalseAlarmModel {
    /// The paper's "during a motion cycle, UAV may generate a false alarm signal
    /// within the detection range with a probability of p^F": each UAV raises at
    /// most one false alarm a step, with probability p^F, in a uniformly drawn
    /// cell of its window.
    PerUav,
    /// Every window cell raises a false alarm with probability p^F, independently.
    PerCell,
}

/// Where a per-UAV false alarm's cell is drawn from when the window is cut off
/// by the area's edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FalseAlarmEdge {
    /// Uniformly among the window cells inside the area: a UAV raises a false
    /// alarm with probability p^F wherever it is.
    Inside,
    /// Uniformly among all gamma_D^2 window places; one that falls outside the
    /// area is not raised, so near the edge a UAV raises fewer.
    Lost,
}

/// The certainty and detection response maps (Eq 14-18).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MapParams {
    /// eta_H: attenuation of certainty (Eq 15).
    pub eta_h: f64,
    /// eta_R1: sensitivity of detection response (Eq 16, 17).
    pub eta_r1: f64,
    /// eta_R2: attenuation of the response value (Eq 18).
    pub eta_r2: f64,
    /// Whether the probability map is predicted by Eq 10 each step. `false`
    /// reproduces "without motion prediction" of Fig 14.
    pub predict: bool,
    /// Opt-in fast physics for Eq 10 (not in the paper; docs/assumptions.md,
    /// "Fast physics"): source cells where the evasive force |F| (Eq 1-3) is
    /// below this take the stencil of no force, computed once, instead of
    /// their own. 0 (the default) is the exact prediction.
    pub force_cutoff: f64,
    /// Threads of each exact Eq 10 (of a world step and of the planner's
    /// predictions): 1 (the default), or 2, which shares the prediction's
    /// rows with a helper thread that spins for work between calls
    /// (`maps::prediction_split`, `helper`). The same maps on either; not in
    /// the paper (docs/assumptions.md, "Eq 10 on two threads").
    pub threads: i64,
    /// What the probability map starts from (Table 2, line 1); see
    /// [`MapPrior`]. Where the true targets start is `targets`, always.
    pub prior: MapPrior,
}

/// The initial probability map: the UAVs' belief, which may differ from the
/// distributions the true targets start from (Table 8).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MapPrior {
    /// From the targets' priors (`targets`): the UAVs know them.
    Targets,
    /// Uniform over the free cells, one uniform prior per target: the UAVs
    /// know how many targets there are but not where ("without prior information").
    Uniform,
}

impl Default for MapParams {
    fn default() -> Self {
        MapParams {
            eta_h: 0.95,
            eta_r1: 0.67,
            eta_r2: 0.9,
            predict: true,
            force_cutoff: 0.0,
            threads: 1,
            prior: MapPrior::Targets,
        }
    }
}

/// The rules of the search process (Table 2) where the paper's conventions
/// leave a choice.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MissionParams {
    /// What a UAV does after a lock on a cell that holds no target; see [`FalseLock`].
    pub false_lock: FalseLock,
}

impl Default for MissionParams {
    fn default() -> Self {
        MissionParams { false_lock: FalseLock::Detach }
    }
}

/// A UAV's state after a false lock (Table 2, line 9 on an empty cell).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FalseLock {
    /// Convention (iv) of Section 2.3: a UAV that "finds" a target detaches
    /// from the search and tracks it; it cannot tell a false lock from a true
    /// one, so it flies to the locked cell, holds it and searches no more.
    Detach,
    /// The UAV is told the lock was false and goes on searching.
    Resume,
}

/// The prior of one target's initial position.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Prior {
    /// A 2-D normal, truncated to the area.
    Normal { mean: [f64; 2], cov: [[f64; 2]; 2] },
    /// Uniform over the area (the no-prior case of Table 8).
    Uniform,
}

/// The paper's UAV start positions (Section 6.2), metres.
pub fn paper_uavs() -> Vec<super::UavSpec> {
    vec![[850.0, 850.0].into(), [1850.0, 3550.0].into(), [1250.0, 2250.0].into()]
}

/// The paper's two target priors (Section 6.1).
pub fn paper_targets() -> Vec<Prior> {
    vec![
        Prior::Normal {
            mean: [2500.0, 1500.0],
            cov: [[160000.0, 0.0], [0.0, 160000.0]],
        },
        Prior::Normal {
            mean: [2500.0, 2600.0],
            cov: [[160000.0, -128000.0], [-128000.0, 160000.0]],
        },
    ]
}
