//! agv
pub mod report;
