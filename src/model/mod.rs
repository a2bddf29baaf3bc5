//! The golden model: the RTL's specification, one module per hardware stage,
//! integer arithmetic only. See docs/fixed-point.md for every width and rounding rule.

pub mod dwt;
pub mod frame;
