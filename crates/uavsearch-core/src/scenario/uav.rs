//! One entry of a scenario's `uavs`: a plain `[x, y]` start position (a UAV
//! with the scenario's sensor that flies the whole mission), or a table with
//! the UAV's own sensor (Eq 6, p^F) and its time in the mission. Not in the
//! paper, whose UAVs are identical (Section 2.3); docs/assumptions.md, "UAVs
//! that differ".
//!
//! A table's unset fields take the scenario's values; this file is the one
//! place that merges them ([`super::Scenario::uav_sensing`]).

use super::SensingParams;
use serde::de::{self, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// One UAV of `uavs`.
#[derive(Clone, Debug, PartialEq)]
pub enum UavSpec {
    /// `[x, y]`, metres: the scenario's sensor, in the mission from step 0 to the end.
    At([f64; 2]),
    /// `{ position = [x, y], gamma_d = 7, ... }`.
    Table(UavParams),
}

/// A UAV's own values; each unset field is the scenario's.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UavParams {
    /// The start position, metres (required).
    pub position: [f64; 2],
    /// gamma_D of this UAV's window (odd); unset: `sensing.gamma_d`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma_d: Option<i64>,
    /// p^D_max of Eq 6; unset: `sensing.p_max`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p_max: Option<f64>,
    /// p^D_min of Eq 6; unset: `sensing.p_min`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p_min: Option<f64>,
    /// delta_Dmin of Eq 6, metres; unset: `sensing.d_min`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d_min: Option<f64>,
    /// delta_Dmax of Eq 6, metres; unset: `sensing.d_max`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d_max: Option<f64>,
    /// p^F of this UAV's sensor (as `sensing.p_false`); unset: `sensing.p_false`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p_false: Option<f64>,
    /// The first step the UAV flies in (0-based); unset: 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_step: Option<i64>,
    /// Steps the UAV flies from `start_step`; then it leaves the mission. Unset: to the end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub endurance: Option<i64>,
}

impl From<[f64; 2]> for UavSpec {
    fn from(p: [f64; 2]) -> Self {
        UavSpec::At(p)
    }
}

impl UavSpec {
    /// The start position, metres.
    pub fn position(&self) -> [f64; 2] {
        match self {
            UavSpec::At(p) => *p,
            UavSpec::Table(t) => t.position,
        }
    }

    /// The table's values (all unset for a plain position).
    pub fn params(&self) -> UavParams {
        match self {
            UavSpec::At(p) => UavParams { position: *p, ..UavParams::default() },
            UavSpec::Table(t) => t.clone(),
        }
    }

    /// This UAV's sensing: the scenario's `sensing` with the table's values put in.
    /// `p_filter` and the lock threshold stay the scenario's (docs/assumptions.md).
    pub fn sensing(&self, base: &SensingParams) -> SensingParams {
        let UavSpec::Table(t) = self else { return base.clone() };
        SensingParams {
            gamma_d: t.gamma_d.unwrap_or(base.gamma_d),
            p_max: t.p_max.unwrap_or(base.p_max),
            p_min: t.p_min.unwrap_or(base.p_min),
            d_min: t.d_min.unwrap_or(base.d_min),
            d_max: t.d_max.unwrap_or(base.d_max),
            p_false: t.p_false.unwrap_or(base.p_false),
            ..base.clone()
        }
    }

    /// The first step (0-based) in which the UAV flies.
    pub fn start_step(&self) -> usize {
        match self {
            UavSpec::Table(UavParams { start_step: Some(k), .. }) => (*k).max(0) as usize,
            _ => 0,
        }
    }

    /// The steps it flies; None: to the mission's end.
    pub fn endurance(&self) -> Option<usize> {
        match self {
            UavSpec::Table(UavParams { endurance: Some(n), .. }) => Some((*n).max(0) as usize),
            _ => None,
        }
    }

    /// Whether the UAV flies in step `k` (the move from t_k to t_{k+1} and the
    /// reading at t_{k+1}): start_step <= k < start_step + endurance.
    pub fn active_in(&self, k: usize) -> bool {
        let s = self.start_step();
        k >= s && self.endurance().is_none_or(|n| k - s < n)
    }

    /// Whether the UAV has left for good before step `k` (its endurance is spent).
    pub fn gone_by(&self, k: usize) -> bool {
        self.endurance().is_some_and(|n| k >= self.start_step() + n)
    }
}

impl Serialize for UavSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            // A plain position stays `[x, y]`: scenarios without tables keep their JSON and hash.
            UavSpec::At(p) => p.serialize(s),
            UavSpec::Table(t) => t.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for UavSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = UavSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a start position [x, y] or a table { position = [x, y], gamma_d, p_max, p_min, d_min, d_max, p_false, start_step, endurance }")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<UavSpec, A::Error> {
                <[f64; 2]>::deserialize(de::value::SeqAccessDeserializer::new(seq)).map(UavSpec::At)
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<UavSpec, A::Error> {
                UavParams::deserialize(de::value::MapAccessDeserializer::new(map)).map(UavSpec::Table)
            }
        }
        d.deserialize_any(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_positions_keep_their_json() {
        let u = UavSpec::At([850.0, 850.0]);
        assert_eq!(serde_json::to_string(&u).unwrap(), "[850.0,850.0]");
        let t: UavSpec = serde_json::from_str(r#"{"position": [1.0, 2.0], "gamma_d": 7}"#).unwrap();
        assert_eq!(serde_json::to_string(&t).unwrap(), r#"{"position":[1.0,2.0],"gamma_d":7}"#);
        assert_eq!(t.sensing(&SensingParams::default()).gamma_d, 7);
        assert_eq!(t.sensing(&SensingParams::default()).p_max, SensingParams::default().p_max);
        assert!(serde_json::from_str::<UavSpec>(r#"{"position": [1.0, 2.0], "gamma": 7}"#).is_err());
        assert!(serde_json::from_str::<UavSpec>(r#"{"gamma_d": 7}"#).is_err());
    }

    #[test]
    fn activity_follows_start_and_endurance() {
        let t = UavSpec::Table(UavParams { start_step: Some(3), endurance: Some(2), ..UavParams::default() });
        let active: Vec<bool> = (0..7).map(|k| t.active_in(k)).collect();
        assert_eq!(active, [false, false, false, true, true, false, false]);
        assert!(!t.gone_by(4) && t.gone_by(5));
        let plain = UavSpec::At([0.0, 0.0]);
        assert!((0..1000).all(|k| plain.active_in(k) && !plain.gone_by(k)));
    }
}
