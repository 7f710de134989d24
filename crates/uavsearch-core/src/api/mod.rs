//! Validated, array-shaped entry points for the bindings.
//!
//! Each function checks its arguments (naming the field and its allowed range)
//! and forwards to the equation-level code, so that a binding only converts types.

pub mod bench;
pub mod bridge;
pub mod model;
pub mod plan;
