//! The exhaustive-search MPC of the model-fidelity study (Ch. 3, Appendix B) and its five
//! prediction models.
//!
//! One step: the LIDAR scan becomes the safe polygon with the safety margin ([`safe`]); the
//! prediction horizon T_p is cut into n_p equal intervals, each holding one of n_s steering
//! levels of the pool (B.14) reached by a ramp at the steering-rate limit ([`tree`]); a
//! depth-first tree over the n_s^n_p sequences drops every branch that leaves the safe
//! polygon or lifts a predicted wheel, and the complete leaf with the least
//! J = s_f + w_cf d (B.8, B.9, B.15) is executed for T_e ([`controller`]). The prediction
//! models sit behind [`predictor::Rollout`]: the four 2-DoF variants ([`predictor`]) and the
//! 14-DoF plant FMU itself, branched from a copy of the plant's state ([`fmu_predictor`]).
//! [`openloop`] holds the open-loop comparison of Sec. 3.2 and the timing of Table 3.1.

pub mod config;
pub mod controller;
pub mod fmu_predictor;
pub mod openloop;
pub mod predictor;
pub mod safe;
pub mod study;
pub mod tree;

pub use config::SearchConfig;
pub use controller::ExhaustiveSearch;
pub use predictor::{ModelKind, Rollout};
