//! Error types of the core, one `thiserror` enum per domain.
//!
//! Every message names the offending field and, where there is one, the allowed
//! range, so that a binding can show it to the user as it is.

use thiserror::Error;

/// A scenario value that is out of range, inconsistent, or cannot be parsed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ScenarioError {
    /// A single value lies outside its allowed range.
    #[error("{field} = {value} is out of range: must be {allowed}")]
    OutOfRange {
        field: String,
        value: String,
        allowed: String,
    },
    /// Several values that are each fine do not fit together.
    #[error("{field}: {reason}")]
    Inconsistent { field: String, reason: String },
    /// The scenario text could not be read.
    #[error("scenario could not be parsed: {0}")]
    Parse(String),
}

impl ScenarioError {
    pub(crate) fn range(field: impl Into<String>, value: impl ToString, allowed: impl Into<String>) -> Self {
        ScenarioError::OutOfRange {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    pub(crate) fn inconsistent(field: impl Into<String>, reason: impl Into<String>) -> Self {
        ScenarioError::Inconsistent {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// A request to the world that cannot be carried out.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WorldError {
    #[error("controls: expected one control per UAV ({expected}), got {got}")]
    ControlCount { expected: usize, got: usize },
    #[error("controls[{uav}] = {control} is out of range: must be an integer in [0, 8]")]
    ControlRange { uav: usize, control: i64 },
    #[error("controls[{uav}] = {control} moves UAV {uav} out of the mission grid")]
    LeavesGrid { uav: usize, control: usize },
    #[error("controls[{uav}] = {control} moves UAV {uav} into mission cell {cell}, which is masked (outside area.boundary or inside a no_fly zone)")]
    Masked { uav: usize, control: usize, cell: usize },
    #[error("controls: UAVs {first} and {second} would share mission cell {cell}")]
    Collision { first: usize, second: usize, cell: usize },
    #[error("targets[{target}]: could not place the target inside the area in a free cell after {tries} draws")]
    Placement { target: usize, tries: usize },
    #[error("{field} = {value} is out of range: must be {allowed}")]
    OutOfRange {
        field: String,
        value: String,
        allowed: String,
    },
}

/// Bad arguments to an equation-level function of [`crate::model`] or [`crate::maps`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelError {
    #[error("{field}: expected {expected}, got {got}")]
    Shape {
        field: String,
        expected: String,
        got: String,
    },
    #[error("{field} = {value} is out of range: must be {allowed}")]
    OutOfRange {
        field: String,
        value: String,
        allowed: String,
    },
}

impl ModelError {
    pub(crate) fn range(field: impl Into<String>, value: impl ToString, allowed: impl Into<String>) -> Self {
        ModelError::OutOfRange {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    pub(crate) fn shape(field: impl Into<String>, expected: impl Into<String>, got: impl ToString) -> Self {
        ModelError::Shape {
            field: field.into(),
            expected: expected.into(),
            got: got.to_string(),
        }
    }
}

/// A planner that cannot be built or run.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlannerError {
    #[error("method = {method:?} is not known: must be one of {known}")]
    UnknownMethod { method: String, known: String },
    /// Controls from outside the core (a Python planner, an env) of the wrong number.
    #[error("step {step}: expected one control per searching UAV ({expected}: UAVs {searching}), got {got}")]
    ControlCount { step: usize, expected: usize, got: usize, searching: String },
    /// A control from outside the core that cannot be applied (the step is not taken).
    #[error("step {step}: control {control} for UAV {uav} {reason}")]
    IllegalControl { step: usize, uav: usize, control: i64, reason: String },
    #[error("{field} = {value} is out of range: must be {allowed}")]
    OutOfRange {
        field: String,
        value: String,
        allowed: String,
    },
}
