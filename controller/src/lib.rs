//! agv: NLMPC obstacle avoidance at the dynamic limits for a HMMWV-class truck.
//!
//! Data flow of a closed-loop step: plant outputs ([`sim`]) -> LIDAR scan -> safe region ->
//! partition -> region sequences ([`perception`], on a [`scenario`]) -> OCPs ([`ocp`] on the
//! vehicle [`models`], solved by the SQP of [`nlp`]) -> plan ->
//! commands -> plant inputs. [`fmu`] imports the plant FMU (FMI 2.0 Co-Simulation);
//! [`characterize`] derives the vehicle limits offline; [`control`] holds the low-level
//! controllers; [`report`] draws the figures; [`cli`] is the `agv` command line.

pub mod ad;
pub mod batch;
pub mod characterize;
pub mod cli;
pub mod control;
pub mod fmu;
pub mod models;
pub mod mpc;
pub mod nlp;
pub mod ocp;
pub mod oracle;
pub mod perception;
pub mod report;
pub mod robust;
pub mod scenario;
pub mod search;
pub mod sim;
