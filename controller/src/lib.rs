//! agv: NLMPC obstacle avoidance at the dynamic limits (controller side).

pub mod cli;
pub mod perception;
pub mod scenario;
