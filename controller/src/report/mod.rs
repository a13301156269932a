//! Results a person looks at: SVG charts ([`svg`]) and the standard plant figure of a
//! time-series CSV ([`timeseries`]).

pub mod png;
pub mod svg;
pub mod timeseries;
