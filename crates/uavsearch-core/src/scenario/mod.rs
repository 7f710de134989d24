//! A scenario: the area, the UAVs, the targets and every model parameter.

mod baseline_params;
mod comms_params;
pub mod limits;
mod optimizer_params;
mod params;
mod planner_params;
mod uav;
mod validate;

pub use baseline_params::BaselineParams;
pub use comms_params::{CommsParams, Topology};
pub use optimizer_params::IgafaParams;
pub use planner_params::{Coordination, EvalMode, PlannerParams, WarmStart, DEFAULT_HORIZON, DEFAULT_HORIZON_FLAT, PAPER_HORIZON};
pub use uav::{UavParams, UavSpec};
pub use params::{
    paper_targets, paper_uavs, AreaParams, FalseAlarmEdge, FalseAlarmModel, FalseLock, GeoRef, LikelihoodModel, MapParams, MapPrior,
    MissionParams, MotionParams, NoFlyZone, Prior, SensingParams,
};

use crate::error::ScenarioError;
use serde::{Deserialize, Serialize};

/// Everything that defines a search world. The defaults are the paper's
/// (Section 6), with the extensions beyond the paper at their recommended
/// values (two of them change the planner: `planner.lambda_g` and the
/// horizon, [`Scenario::horizon`]); [`Scenario::paper`] is the paper's method exactly.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// A name for the scenario, used in reports.
    pub name: String,
    pub area: AreaParams,
    /// No-fly zones (`[[no_fly]]` tables); none by default. Not in the paper.
    pub no_fly: Vec<NoFlyZone>,
    pub motion: MotionParams,
    pub sensing: SensingParams,
    pub maps: MapParams,
    /// The UAVs: each a start position `[x, y]`, metres (a UAV sits in the
    /// mission cell that holds it), or a table with its own sensor and
    /// endurance ([`UavSpec`]; not in the paper).
    pub uavs: Vec<UavSpec>,
    /// One prior per target; the number of targets is the length of this list.
    pub targets: Vec<Prior>,
    /// The step limit of a mission.
    pub steps: i64,
    /// The search process's conventions (Table 2, Section 2.3).
    pub mission: MissionParams,
    /// The MPC objective and its evaluation (Eq 19-25).
    pub planner: PlannerParams,
    /// IGAFA's parameters (Table 1); N_P, N_IT and N_L are shared by every optimizer.
    pub igafa: IgafaParams,
    /// The other optimizers' parameters (Section 6.4).
    pub baselines: BaselineParams,
    /// The communication model (`[comms]`; not in the paper). None, the
    /// default: ideal links (convention ii), and left out of the JSON, so
    /// scenarios without it keep their hash.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub comms: Option<CommsParams>,
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            name: "default".to_string(),
            area: AreaParams::default(),
            no_fly: Vec::new(),
            motion: MotionParams::default(),
            sensing: SensingParams::default(),
            maps: MapParams::default(),
            uavs: paper_uavs(),
            targets: paper_targets(),
            steps: 100,
            mission: MissionParams::default(),
            planner: PlannerParams::default(),
            igafa: IgafaParams::default(),
            baselines: BaselineParams::default(),
            comms: None,
        }
    }
}

impl Scenario {
    /// The paper's scenario and method: 3 UAVs, 2 targets (Section 6.1,
    /// 6.2), the whole square area, J without the guidance term
    /// (lambda_G = 0) and the paper's horizon N_K = 20. The presets `paper`,
    /// `3v1` ... `6v4` set the same.
    pub fn paper() -> Self {
        let mut s = Scenario { name: "paper".to_string(), ..Scenario::default() };
        s.planner.lambda_g = 0.0;
        s.planner.horizon = Some(PAPER_HORIZON);
        s.planner.warm_start = WarmStart::Off;
        s
    }

    /// Read a scenario from JSON; missing fields take their defaults. The result is validated.
    pub fn from_json(text: &str) -> Result<Self, ScenarioError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let s: Scenario = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            let msg = inner.to_string();
            // serde's position ("at line 1 column 40") means nothing to a user: the path names the field.
            let msg = msg.split(" at line ").next().unwrap_or(&msg).to_string();
            // An integer beyond 64 bits reaches serde as a float.
            if let Some(num) = msg.strip_prefix("invalid type: floating point `").and_then(|m| m.strip_suffix("`, expected i64")) {
                return ScenarioError::range(path, num, "an integer (at most 64 bits)");
            }
            if path.is_empty() || path == "." {
                ScenarioError::Parse(msg)
            } else {
                ScenarioError::Parse(format!("{path}: {msg}"))
            }
        })?;
        s.validate()?;
        Ok(s)
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a scenario always serialises")
    }

    /// The start position of UAV `i`, metres.
    pub fn uav_position(&self, i: usize) -> [f64; 2] {
        self.uavs[i].position()
    }

    /// The sensing of UAV `i`: `sensing` with the UAV's own values (Eq 6, p^F).
    pub fn uav_sensing(&self, i: usize) -> SensingParams {
        self.uavs[i].sensing(&self.sensing)
    }

    /// Whether each UAV keeps its own maps (`[comms]`, or decentralised planning).
    pub fn beliefs_per_uav(&self) -> bool {
        self.comms.is_some() || self.coordination() == Coordination::Decentralised
    }

    /// `planner.coordination`, unset resolved: decentralised with `[comms]`
    /// (each UAV has its own maps to plan on), central without.
    pub fn coordination(&self) -> Coordination {
        self.planner.coordination.unwrap_or(if self.comms.is_some() { Coordination::Decentralised } else { Coordination::Central })
    }

    /// N_K, the horizon every planner plans over: `planner.horizon` if the
    /// scenario sets it (the paper's scenario and presets set 20), else
    /// `planner.horizon_flat` if the initial map is flat
    /// ([`Scenario::map_is_flat`]), else [`DEFAULT_HORIZON`] (issue 20;
    /// docs/assumptions.md, "The horizon of a user scenario"). The one place
    /// N_K is decided: the planners, the mission, the API and the Python
    /// records read it here.
    pub fn horizon(&self) -> i64 {
        self.planner.horizon.unwrap_or(if self.map_is_flat() { self.planner.horizon_flat } else { DEFAULT_HORIZON })
    }

    /// The warm start the planner uses (`planner.warm_start`, beyond the
    /// paper): `auto`, the default, is `hold` where the initial map has a
    /// prior and `off` where it is flat ([`Self::map_is_flat`]; issue 20,
    /// docs/assumptions.md "Warm start"); any other value as set. The one
    /// place `auto` is resolved.
    pub fn warm_start(&self) -> WarmStart {
        match self.planner.warm_start {
            WarmStart::Auto if self.map_is_flat() => WarmStart::Off,
            WarmStart::Auto => WarmStart::Hold,
            w => w,
        }
    }

    /// Whether the probability map the UAVs start from (Table 2, line 1) is
    /// flat, uniform over the free cells: no prior information, either
    /// because `maps.prior` is "uniform" or because every target's prior is
    /// uniform (`kind = "uniform"`). Decided by the scenario, once: a map
    /// that the search has made uneven does not change it.
    pub fn map_is_flat(&self) -> bool {
        self.maps.prior == MapPrior::Uniform || self.targets.iter().all(|t| matches!(t, Prior::Uniform))
    }

    /// Whether every UAV is a plain position (the paper's identical UAVs).
    pub fn uavs_identical(&self) -> bool {
        self.uavs.iter().all(|u| matches!(u, UavSpec::At(_)))
    }

    /// Check every value; the error names the field and its allowed range.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        validate::validate(self)
    }
}
