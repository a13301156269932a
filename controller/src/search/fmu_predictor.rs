//! The 14-DoF prediction model: a second instance of the plant FMU, started from the
//! plant's own serialised state (fmi2SerializeFMUstate / fmi2DeSerializeFMUstate) and
//! branched with fmi2GetFMUstate / fmi2SetFMUstate, in torque mode with the speed hold the
//! closed loop uses (same gains, started afresh at each MPC step).

use super::predictor::{Predicted, Rollout};
use crate::control::speed_hold::SpeedHold;
use crate::control::VehicleState;
use crate::fmu::{Fmu, FmuState};
use crate::sim::plant::{PlantConfig, PlantFmu, PlantInputs, PlantState};
use anyhow::{anyhow, Context, Result};

/// The plant FMU as a prediction model.
pub struct FmuRollout {
    plant: PlantFmu,
    set_speed: f64,
    hold: SpeedHold,
    slots: Vec<(Option<(FmuState, f64)>, SpeedHold)>,
}

impl FmuRollout {
    /// A predictor instance of `fmu` (named `name`) holding `set_speed` [m/s].
    pub fn new(fmu: &Fmu, name: &str, set_speed: f64) -> Result<Self> {
        let cfg = PlantConfig { use_powertrain: false, initial_speed: set_speed, ..Default::default() };
        let plant = PlantFmu::start(fmu, name, &cfg).context("cannot start the 14-DoF predictor instance")?;
        Ok(Self { plant, set_speed, hold: SpeedHold::torque_mode(set_speed), slots: Vec::new() })
    }

    /// The predictor's plant instance (its outputs after the last step).
    pub fn plant(&self) -> &PlantFmu {
        &self.plant
    }
}

impl Rollout for FmuRollout {
    fn begin(&mut self, _state: &VehicleState, plant: Option<&PlantState>) -> Result<()> {
        let p = plant.ok_or_else(|| anyhow!("the 14-DoF predictor needs the plant's state, and the loop gave none"))?;
        self.plant.restore_serialized(p)?;
        self.hold = SpeedHold::torque_mode(self.set_speed);
        Ok(())
    }

    fn save(&mut self, slot: usize) -> Result<()> {
        while self.slots.len() <= slot {
            self.slots.push((None, self.hold.clone()));
        }
        let (snap, hold) = &mut self.slots[slot];
        self.plant.save_into(snap)?;
        *hold = self.hold.clone();
        Ok(())
    }

    fn restore(&mut self, slot: usize) -> Result<()> {
        let (snap, hold) = self.slots.get(slot).ok_or_else(|| anyhow!("14-DoF predictor: no slot {slot}"))?;
        let snap = snap.as_ref().ok_or_else(|| anyhow!("14-DoF predictor: slot {slot} is empty"))?;
        self.hold = hold.clone();
        self.plant.restore(snap)
    }

    fn step(&mut self, delta: f64, dt: f64) -> Result<Predicted> {
        let o = *self.plant.outputs();
        let torque = self.hold.update_cornering(self.set_speed, o.u, o.v, o.yaw_rate, dt);
        let inputs = PlantInputs { steering_angle: delta, drive_torque: torque, ..Default::default() };
        let o = self.plant.step(&inputs, dt)?;
        Ok(Predicted { x: o.x, y: o.y, min_load: Some(o.fz.iter().copied().fold(f64::INFINITY, f64::min)) })
    }
}
