//! Low-level controllers on the controller side of the FMU boundary.

pub mod speed_hold;
