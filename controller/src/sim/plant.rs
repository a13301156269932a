//! The plant as the controller sees it: the FMU through the importer, with typed inputs
//! and outputs resolved once to value references, a checked set of required variables,
//! and state save/restore to branch runs.

use crate::fmu::{Fmu, FmuInstance, FmuState, Value, VarType};
use anyhow::{bail, Context, Result};

/// Commands to the plant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlantInputs {
    /// Road-wheel steering angle [rad].
    pub steering_angle: f64,
    /// Throttle [0, 1] (powertrain mode).
    pub throttle: f64,
    /// Brake [0, 1].
    pub brake: f64,
    /// Total wheel torque [N m] (torque mode).
    pub drive_torque: f64,
}

/// The plant outputs the controller uses.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlantOutputs {
    /// Front-centre position [m] (eqs 2.31-2.32).
    pub x: f64,
    pub y: f64,
    /// CoG position [m].
    pub cog_x: f64,
    pub cog_y: f64,
    /// Yaw [rad].
    pub psi: f64,
    /// Body-frame velocities [m/s] and yaw rate [rad/s].
    pub u: f64,
    pub v: f64,
    pub yaw_rate: f64,
    /// Body-frame accelerations of the CoG [m/s^2].
    pub a_x: f64,
    pub a_y: f64,
    /// Tire vertical loads fl, fr, rl, rr [N].
    pub fz: [f64; 4],
    /// Slip angles fl, fr, rl, rr [rad].
    pub alpha: [f64; 4],
    /// Wheel-cylinder pressure [Pa].
    pub brake_pressure: f64,
    /// Engine speed [rad/s].
    pub engine_speed: f64,
    /// Engaged gear (1-4).
    pub gear: i32,
}

const OUTPUT_NAMES: [&str; 20] = [
    "x",
    "y",
    "X",
    "Y",
    "psi",
    "U",
    "V",
    "yaw_rate",
    "a_x",
    "a_y",
    "Fz_fl",
    "Fz_fr",
    "Fz_rl",
    "Fz_rr",
    "alpha_fl",
    "alpha_fr",
    "alpha_rl",
    "alpha_rr",
    "brake_pressure",
    "engine_speed",
];
const INPUT_NAMES: [&str; 4] = ["steering_angle", "throttle", "brake", "drive_torque"];

/// How to start the plant.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantConfig {
    /// Throttle/brake through powertrain and brake (true) or direct wheel torque (false).
    pub use_powertrain: bool,
    /// Initial speed [m/s].
    pub initial_speed: f64,
    /// Initial front-centre position [m] and yaw [rad].
    pub initial_x: f64,
    pub initial_y: f64,
    pub initial_yaw: f64,
    /// Further parameters by FMI name (a sampled vehicle, for example).
    pub params: Vec<(String, f64)>,
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self {
            use_powertrain: false,
            initial_speed: 0.0,
            initial_x: 0.0,
            initial_y: 0.0,
            initial_yaw: 0.0,
            params: Vec::new(),
        }
    }
}

/// Every variable the controller needs from a plant FMU; a missing one is an error that
/// names it.
pub fn check_required(fmu: &Fmu) -> Result<()> {
    let md = fmu.description();
    for name in INPUT_NAMES
        .iter()
        .chain(OUTPUT_NAMES.iter())
        .chain(["gear", "use_powertrain", "initial_speed", "initial_x", "initial_y", "initial_yaw"].iter())
    {
        if md.variable(name).is_none() {
            bail!("the FMU {} lacks the required variable '{name}'", fmu.path().display());
        }
    }
    Ok(())
}

/// A plant state serialised by [`PlantFmu::serialize`] and the time it was taken at.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantState {
    pub bytes: Vec<u8>,
    pub time: f64,
}

/// A running plant instance.
pub struct PlantFmu {
    inst: FmuInstance,
    input_vrs: [u32; 4],
    output_vrs: [u32; 20],
    buf: [f64; 20],
    gear_vr: u32,
    outputs: PlantOutputs,
    time: f64,
}

impl PlantFmu {
    /// Instantiate, set the configuration and initialise at t = 0.
    pub fn start(fmu: &Fmu, name: &str, config: &PlantConfig) -> Result<Self> {
        check_required(fmu)?;
        let mut inst = fmu.instantiate(name).context("cannot instantiate the plant FMU")?;
        inst.set("use_powertrain", &Value::Boolean(config.use_powertrain))?;
        for (n, v) in [
            ("initial_speed", config.initial_speed),
            ("initial_x", config.initial_x),
            ("initial_y", config.initial_y),
            ("initial_yaw", config.initial_yaw),
        ] {
            inst.set_real_by_name(n, v).with_context(|| format!("cannot set {n} = {v}"))?;
        }
        for (n, v) in &config.params {
            inst.set_real_by_name(n, *v).with_context(|| format!("cannot set parameter {n} = {v}"))?;
        }
        inst.initialize(0.0, None).context("the plant FMU refused to initialise")?;
        let mut input_vrs = [0; 4];
        for (slot, n) in input_vrs.iter_mut().zip(INPUT_NAMES) {
            *slot = inst.value_reference(n, VarType::Real)?;
        }
        let mut output_vrs = [0; 20];
        for (slot, n) in output_vrs.iter_mut().zip(OUTPUT_NAMES) {
            *slot = inst.value_reference(n, VarType::Real)?;
        }
        let gear_vr = inst.value_reference("gear", VarType::Integer)?;
        let mut p =
            Self { inst, input_vrs, output_vrs, buf: [0.0; 20], gear_vr, outputs: PlantOutputs::default(), time: 0.0 };
        p.read()?;
        Ok(p)
    }

    fn read(&mut self) -> Result<()> {
        self.inst.get_real_into(&self.output_vrs, &mut self.buf)?;
        let mut gear = [0];
        self.inst.get_integer_into(&[self.gear_vr], &mut gear)?;
        let b = &self.buf;
        self.outputs = PlantOutputs {
            x: b[0],
            y: b[1],
            cog_x: b[2],
            cog_y: b[3],
            psi: b[4],
            u: b[5],
            v: b[6],
            yaw_rate: b[7],
            a_x: b[8],
            a_y: b[9],
            fz: [b[10], b[11], b[12], b[13]],
            alpha: [b[14], b[15], b[16], b[17]],
            brake_pressure: b[18],
            engine_speed: b[19],
            gear: gear[0],
        };
        Ok(())
    }

    /// Apply `inputs` (throttle and brake clamped to [0, 1]) and advance by `h`.
    pub fn step(&mut self, inputs: &PlantInputs, h: f64) -> Result<&PlantOutputs> {
        let v =
            [inputs.steering_angle, inputs.throttle.clamp(0.0, 1.0), inputs.brake.clamp(0.0, 1.0), inputs.drive_torque];
        self.inst.set_real(&self.input_vrs, &v)?;
        self.inst.do_step(self.time, h)?;
        // Rounded to 0.1 ns so that times of fixed steps stay exact decimals (3.35, not
        // 3.3499999999999726); well inside the FMU's 1e-9 tolerance on the communication point.
        self.time = ((self.time + h) * 1e10).round() / 1e10;
        self.read()?;
        Ok(&self.outputs)
    }

    /// The present outputs.
    pub fn outputs(&self) -> &PlantOutputs {
        &self.outputs
    }

    /// The present time [s].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// A snapshot of the complete plant state.
    pub fn save(&mut self) -> Result<(FmuState, f64)> {
        Ok((self.inst.get_state()?, self.time))
    }

    /// Go back to a snapshot of [`PlantFmu::save`].
    pub fn restore(&mut self, snapshot: &(FmuState, f64)) -> Result<()> {
        self.inst.set_state_at(&snapshot.0, snapshot.1)?;
        self.time = snapshot.1;
        self.read()
    }

    /// [`PlantFmu::save`] into an existing snapshot (no new allocation), or a new one.
    pub fn save_into(&mut self, snapshot: &mut Option<(FmuState, f64)>) -> Result<()> {
        match snapshot {
            Some((s, t)) => {
                self.inst.update_state(s)?;
                *t = self.time;
            }
            None => *snapshot = Some(self.save()?),
        }
        Ok(())
    }

    /// The complete plant state as bytes (fmi2SerializeFMUstate), to copy into another
    /// instance of the same FMU ([`PlantFmu::restore_serialized`]).
    pub fn serialize(&mut self) -> Result<PlantState> {
        let (s, time) = self.save()?;
        Ok(PlantState { bytes: self.inst.serialize_state(&s)?, time })
    }

    /// Take over a state that [`PlantFmu::serialize`] wrote from an instance of the same FMU.
    pub fn restore_serialized(&mut self, state: &PlantState) -> Result<()> {
        let s = self.inst.deserialize_state(&state.bytes).context("cannot deserialise the plant state")?;
        self.restore(&(s, state.time))
    }

    /// Any real variable by name (parameters, for example).
    pub fn get_real(&mut self, name: &str) -> Result<f64> {
        Ok(self.inst.get_real_by_name(name)?)
    }
}
