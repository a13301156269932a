#![allow(non_snake_case)]
//! Fourteen-DoF HMMWV-class plant (thesis Ch. 2.2) exported as an FMI 2.0 Co-Simulation FMU.
//!
//! Model code (`params`, `tire`, `body`, `powertrain`, `brake`, `plant`) knows nothing
//! about FMI; `fmi/` is the export layer, talking to the model through [`model_api::CoSimModel`].

pub mod model_api;
pub mod body;
pub mod brake;
pub mod params;
pub mod plant;
pub mod powertrain;
pub mod tire;
