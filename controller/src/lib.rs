//! agv: NLMPC obstacle avoidance at the dynamic limits for a HMMWV-class truck.
//!
//! Modules: [`fmu`] imports the plant FMU (FMI 2.0 Co-Simulation); [`report`] draws the
//! figures of a run; [`cli`] is the `agv` command line.

pub mod characterize;
pub mod cli;
pub mod control;
pub mod fmu;
pub mod report;
pub mod sim;
