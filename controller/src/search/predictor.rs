//! The prediction models behind one interface: a [`Rollout`] advances a predicted vehicle
//! step by step under a steering angle, and remembers and restores states by slot, which is
//! all the depth-first tree needs. The four 2-DoF variants of Sec. 2.3 are [`TwoDofRollout`];
//! the 14-DoF one is the plant FMU ([`super::fmu_predictor::FmuRollout`]).

use crate::control::VehicleState;
use crate::models::{ConstantSpeed2Dof, LateralTire};
use crate::sim::plant::PlantState;
use anyhow::Result;
use serde::{Deserialize, Serialize};

/// The five prediction models of Ch. 3, in the order of Tables 3.1-3.3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
pub enum ModelKind {
    /// 2-DoF, linear tire (2.41)-(2.42), constant axle loads (2.43)-(2.44).
    #[value(name = "2dof-linear")]
    #[serde(rename = "2dof-linear")]
    Linear,
    /// 2-DoF, linear tire, longitudinal load transfer (2.47)-(2.48).
    #[value(name = "2dof-linear-lt")]
    #[serde(rename = "2dof-linear-lt")]
    LinearLoadTransfer,
    /// 2-DoF, pure-slip Magic Formula (2.35)-(2.38), constant axle loads.
    #[value(name = "2dof-mf")]
    #[serde(rename = "2dof-mf")]
    MagicFormula,
    /// 2-DoF, pure-slip Magic Formula, longitudinal load transfer.
    #[value(name = "2dof-mf-lt")]
    #[serde(rename = "2dof-mf-lt")]
    MagicFormulaLoadTransfer,
    /// 14-DoF with combined-slip Magic Formula: the plant FMU itself.
    #[value(name = "14dof")]
    #[serde(rename = "14dof")]
    FourteenDof,
}

impl ModelKind {
    pub const ALL: [ModelKind; 5] = [
        ModelKind::Linear,
        ModelKind::LinearLoadTransfer,
        ModelKind::MagicFormula,
        ModelKind::MagicFormulaLoadTransfer,
        ModelKind::FourteenDof,
    ];

    /// The name used on the command line and in the result files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Linear => "2dof-linear",
            Self::LinearLoadTransfer => "2dof-linear-lt",
            Self::MagicFormula => "2dof-mf",
            Self::MagicFormulaLoadTransfer => "2dof-mf-lt",
            Self::FourteenDof => "14dof",
        }
    }

    /// The columns of Tables 3.1-3.3: (vehicle model, tire model, load transfer).
    pub fn columns(self) -> (&'static str, &'static str, &'static str) {
        match self {
            Self::Linear => ("2 DoF", "Linear", "No"),
            Self::LinearLoadTransfer => ("2 DoF", "Linear", "Yes"),
            Self::MagicFormula => ("2 DoF", "Nonlinear", "No"),
            Self::MagicFormulaLoadTransfer => ("2 DoF", "Nonlinear", "Yes"),
            Self::FourteenDof => ("14 DoF", "Nonlinear", "Yes"),
        }
    }

    /// The single-track model of a 2-DoF variant at speed `u0` (`None` for the 14-DoF one).
    /// `drag_load_transfer` adds the drag's pitch couple to the transferred loads
    /// ([`crate::models::VehicleParams::aero_transfer`]).
    pub fn two_dof(self, u0: f64, drag_load_transfer: bool) -> Option<ConstantSpeed2Dof> {
        let (tire, lt) = match self {
            Self::Linear => (LateralTire::Linear, false),
            Self::LinearLoadTransfer => (LateralTire::Linear, true),
            Self::MagicFormula => (LateralTire::Pacejka, false),
            Self::MagicFormulaLoadTransfer => (LateralTire::Pacejka, true),
            Self::FourteenDof => return None,
        };
        Some(ConstantSpeed2Dof {
            tire,
            load_transfer: lt,
            aero_load_transfer: lt && drag_load_transfer,
            ..ConstantSpeed2Dof::new(u0)
        })
    }
}

/// One predicted step: the front-centre position and, for models that predict wheel loads,
/// the least of the four [N].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Predicted {
    pub x: f64,
    pub y: f64,
    pub min_load: Option<f64>,
}

/// A prediction model as the search uses it. Each search thread owns one.
pub trait Rollout: Send {
    /// Start from the measured state; `plant` is the plant's own state, for the predictors
    /// that need it (the 14-DoF one), `None` when the closed loop gives none.
    fn begin(&mut self, state: &VehicleState, plant: Option<&PlantState>) -> Result<()>;
    /// Remember the present state in `slot` (the tree's depth).
    fn save(&mut self, slot: usize) -> Result<()>;
    /// Go back to the state of `slot`.
    fn restore(&mut self, slot: usize) -> Result<()>;
    /// Advance by `dt` with the road-wheel steering angle `delta` held [rad].
    fn step(&mut self, delta: f64, dt: f64) -> Result<Predicted>;
}

/// A 2-DoF variant: eqs. (2.29)-(2.33) at constant U_0, integrated by RK4 with the steering
/// held over each step (as the plant receives it).
pub struct TwoDofRollout {
    model: ConstantSpeed2Dof,
    x: [f64; 6],
    slots: Vec<[f64; 6]>,
}

impl TwoDofRollout {
    pub fn new(model: ConstantSpeed2Dof) -> Self {
        Self { model, x: [0.0; 6], slots: Vec::new() }
    }

    /// The present state [x, y, psi, V, omega_z, delta].
    pub fn state(&self) -> [f64; 6] {
        self.x
    }

    /// The predicted axle loads (front, rear) [N] at the present state: static (2.43)-(2.44)
    /// or transferred (2.47)-(2.48) with U' = 0.
    pub fn axle_loads(&self) -> (f64, f64) {
        let p = &self.model.params;
        let (f0, r0) = (p.fz_f0(), p.fz_r0());
        if !self.model.load_transfer {
            return (f0, r0);
        }
        let mut d = -self.x[3] * self.x[4] * p.k_zx;
        if self.model.aero_load_transfer {
            d += p.aero_transfer(self.model.u0);
        }
        (f0 - d, r0 + d)
    }

    /// The slip angles (front, rear) [rad] at the present state, eqs. (2.39)-(2.40).
    pub fn slip_angles(&self) -> (f64, f64) {
        let p = &self.model.params;
        let (v, r, d, u) = (self.x[3], self.x[4], self.x[5], self.model.u0);
        (((v + p.lf * r) / u).atan() - d, ((v - p.lr * r) / u).atan())
    }
}

impl Rollout for TwoDofRollout {
    fn begin(&mut self, s: &VehicleState, _plant: Option<&PlantState>) -> Result<()> {
        self.x = [s.x, s.y, s.psi, s.v, s.r, s.delta];
        Ok(())
    }

    fn save(&mut self, slot: usize) -> Result<()> {
        if self.slots.len() <= slot {
            self.slots.resize(slot + 1, [0.0; 6]);
        }
        self.slots[slot] = self.x;
        Ok(())
    }

    fn restore(&mut self, slot: usize) -> Result<()> {
        self.x =
            *self.slots.get(slot).ok_or_else(|| anyhow::anyhow!("2-DoF predictor: no state saved in slot {slot}"))?;
        Ok(())
    }

    fn step(&mut self, delta: f64, dt: f64) -> Result<Predicted> {
        self.x[5] = delta;
        let f = |x: &[f64; 6]| {
            let mut d = [0.0; 6];
            self.model.dynamics(x, &[0.0], &mut d);
            d
        };
        let add = |x: &[f64; 6], k: &[f64; 6], h: f64| std::array::from_fn::<f64, 6, _>(|i| x[i] + h * k[i]);
        let k1 = f(&self.x);
        let k2 = f(&add(&self.x, &k1, 0.5 * dt));
        let k3 = f(&add(&self.x, &k2, 0.5 * dt));
        let k4 = f(&add(&self.x, &k3, dt));
        for i in 0..6 {
            self.x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        Ok(Predicted { x: self.x[0], y: self.x[1], min_load: None })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_four_2dof_variants_switch_tire_and_loads_and_the_14dof_one_is_the_fmu() {
        let v: Vec<_> =
            ModelKind::ALL.iter().map(|m| m.two_dof(20.0, true).map(|x| (x.tire, x.load_transfer))).collect();
        assert_eq!(
            v,
            vec![
                Some((LateralTire::Linear, false)),
                Some((LateralTire::Linear, true)),
                Some((LateralTire::Pacejka, false)),
                Some((LateralTire::Pacejka, true)),
                None
            ]
        );
        // Constant loads carry no drag transfer either.
        assert!(!ModelKind::Linear.two_dof(20.0, true).unwrap().aero_load_transfer);
        assert!(!ModelKind::MagicFormulaLoadTransfer.two_dof(20.0, false).unwrap().aero_load_transfer);
    }

    #[test]
    fn a_2dof_rollout_restores_its_slots_and_turns_left_with_positive_steer() {
        let mut r = TwoDofRollout::new(ModelKind::MagicFormulaLoadTransfer.two_dof(20.0, true).unwrap());
        r.begin(&VehicleState { psi: std::f64::consts::FRAC_PI_2, u: 20.0, ..Default::default() }, None).unwrap();
        r.save(0).unwrap();
        let a: Vec<Predicted> = (0..200).map(|_| r.step(2f64.to_radians(), 0.01).unwrap()).collect();
        r.restore(0).unwrap();
        let b: Vec<Predicted> = (0..200).map(|_| r.step(2f64.to_radians(), 0.01).unwrap()).collect();
        assert_eq!(a, b);
        // Heading +y, positive steer: to the left (-x), 2 s at 20 m/s is about 40 m ahead.
        let end = a.last().unwrap();
        assert!(end.x < -1.0 && (end.y - 40.0).abs() < 2.0, "{end:?}");
        assert!(r.restore(3).is_err());
    }
}
