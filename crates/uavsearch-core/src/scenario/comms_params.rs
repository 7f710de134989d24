//! The communication model's parameters (`[comms]`; not in the paper, whose
//! convention (ii) of Section 2.3 is ideal links with no delay). Absent, the
//! links are ideal and nothing changes. docs/assumptions.md, "Communication".

use serde::{Deserialize, Serialize};

/// Which pairs of UAVs may talk directly.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Topology {
    /// UAVs within `range` metres of each other (cell centres).
    Range,
    /// Every pair, whatever the distance.
    Full,
    /// UAV i with UAVs i - 1 and i + 1 (mod N_U), whatever the distance.
    Ring,
}

/// `[comms]`: links between UAVs, drawn each step from the run's RNG.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CommsParams {
    /// The largest distance of a direct link, metres (`topology = "range"` only).
    pub range: f64,
    /// The probability that one message (one UAV to one neighbour, one step) is lost.
    pub p_loss: f64,
    /// Steps from sending to receiving a message, whatever its hops.
    pub delay: i64,
    pub topology: Topology,
    /// The most hops a message is relayed over (1: direct links only); unset: any number.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hops: Option<i64>,
}

impl Default for CommsParams {
    fn default() -> Self {
        CommsParams { range: 1000.0, p_loss: 0.0, delay: 0, topology: Topology::Range, hops: None }
    }
}
