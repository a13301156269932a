//! Simulation with the plant FMU: the typed plant interface ([`plant`]).

pub mod plant;
