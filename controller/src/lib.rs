//! agv

pub mod models;
pub mod nlp;
pub mod ocp;
