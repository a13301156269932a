//! Simulation with the plant FMU: the typed plant interface ([`plant`]), the closed loop
//! ([`closed_loop`]) with its geometry checks ([`geometry`]) and result files ([`results`]).

pub mod closed_loop;
pub mod geometry;
pub mod plant;
pub mod results;
