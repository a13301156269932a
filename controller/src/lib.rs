//! agv
