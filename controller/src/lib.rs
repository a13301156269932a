//! agv: NLMPC obstacle avoidance at the dynamic limits for a HMMWV-class truck.
//!
//! Modules: [`fmu`] imports the plant FMU (FMI 2.0 Co-Simulation); [`cli`] is the `agv`
//! command line.

pub mod cli;
pub mod fmu;
