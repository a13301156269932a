//! The plant: assembles body, tires, powertrain and brake, owns the state vector, and
//! integrates it inside a communication step with fixed-step classical Runge-Kutta.
//!
//! The physics is written once, in [`Plant::rhs`] (the derivative of the continuous state for
//! the present inputs and discrete state). The Co-Simulation step below is one client of it;
//! Model Exchange (`fmi2GetDerivatives`, with the switches as event indicators, see
//! [`Plant::event_indicators`] and [`Plant::event_update`]) is the other. `docs/model-exchange.md`
//! lists every switch and what it is in each interface.
//!
//! Integrator: RK4 with equal substeps of at most `integrator_step` (5 ms by default) per
//! communication step. The fastest modes are the wheel-spin/tire-relaxation oscillation
//! (about 120 rad/s), the driveshaft/turbine mode (up to about 270 rad/s in fourth gear),
//! the wheel hop (real eigenvalues down to about -150 1/s) and a wheel the brake holds near
//! standstill (-1 / `brake::HOLD_TIME`, -50 1/s). At 5 ms their |lambda h| is 0.6, 1.35, 0.75
//! and 0.25, inside RK4's stability region (2.78 on the real axis, 2.83 on the
//! imaginary); the slip-relaxation lengths spare the tire the stiffness of quasi-static slip
//! at low speed. Going from 5 ms to 2 ms changes a 50 s slalom's final position by less than 1e-8
//! relative (measured with `cargo run --release -p fmu-plant --example slalom -- 0.002`). A fixed step
//! makes the result a pure function of the
//! inputs: the same inputs give the same outputs bit for bit.

use crate::body::{self, BodyState, CornerForces, Geometry, CORNERS};
use crate::params::Params;
use crate::powertrain::{self, PowertrainState};
use crate::{brake, tire};

/// Number of continuous states.
pub const NS: usize = 37;
/// Number of event indicators (Model Exchange).
pub const NZ: usize = 16;
/// The most RK4 substeps one [`Plant::step`] takes (50 000 s of simulated time at the
/// default 5 ms): a longer step is refused.
pub const MAX_SUBSTEPS: f64 = 1e7;

/// Names of the continuous states, in state-vector order; the model description declares
/// each as `state_<name>` with its derivative `der_state_<name>`.
pub const STATE_NAMES: [&str; NS] = [
    "u",
    "v",
    "w",
    "p",
    "q",
    "r",
    "phi",
    "theta",
    "psi",
    "X",
    "Y",
    "Z",
    "x_susp_fl",
    "x_susp_fr",
    "x_susp_rl",
    "x_susp_rr",
    "w_u_fl",
    "w_u_fr",
    "w_u_rl",
    "w_u_rr",
    "omega_fl",
    "omega_fr",
    "omega_rl",
    "omega_rr",
    "kappa_t_fl",
    "kappa_t_fr",
    "kappa_t_rl",
    "kappa_t_rr",
    "tan_alpha_t_fl",
    "tan_alpha_t_fr",
    "tan_alpha_t_rl",
    "tan_alpha_t_rr",
    "omega_engine",
    "omega_turbine",
    "fuel",
    "shaft_twist",
    "V_brake",
];

/// What each event indicator watches (docs/model-exchange.md has the full list).
pub const INDICATOR_NAMES: [&str; NZ] = [
    "upshift: shaft speed - upshift speed of the present gear",
    "downshift: shaft speed - (upshift speed of the gear below - hysteresis)",
    "idle controller starts (engine speed = idle + band / 2)",
    "idle controller saturates (engine speed = idle - band / 2)",
    "throttle = idle fuel demand",
    "governor starts (engine speed = omega_gov_start)",
    "governor cuts all fuel (engine speed = omega_gov_end)",
    "wheel fl: spin = +brake_omega_eps",
    "wheel fr: spin = +brake_omega_eps",
    "wheel rl: spin = +brake_omega_eps",
    "wheel rr: spin = +brake_omega_eps",
    "wheel fl: spin = -brake_omega_eps",
    "wheel fr: spin = -brake_omega_eps",
    "wheel rl: spin = -brake_omega_eps",
    "wheel rr: spin = -brake_omega_eps",
    "brake pressure = push-out pressure",
];
const I_XS: usize = 12;
const I_WU: usize = 16;
const I_OM: usize = 20;
const I_KT: usize = 24;
const I_TA: usize = 28;
const I_PT: usize = 32;
const I_VB: usize = 36;

/// The driver's and the controller's commands.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inputs {
    /// Road-wheel steering angle, both front wheels [rad].
    pub steering_angle: f64,
    /// Throttle [0, 1] (powertrain mode).
    pub throttle: f64,
    /// Brake pedal [0, 1].
    pub brake: f64,
    /// Total wheel torque, split evenly to the four wheels (torque mode) [N m]; negative
    /// values brake.
    pub drive_torque: f64,
}

/// Start conditions, settable before initialisation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StartConditions {
    /// Throttle and brake through powertrain and brake (true), or direct wheel torque.
    pub use_powertrain: bool,
    /// Initial longitudinal speed [m/s].
    pub initial_speed: f64,
    /// Initial front-centre position (the point of eqs 2.31-2.32) [m].
    pub initial_x: f64,
    pub initial_y: f64,
    /// Initial yaw [rad].
    pub initial_yaw: f64,
}

impl Default for StartConditions {
    fn default() -> Self {
        Self { use_powertrain: true, initial_speed: 0.0, initial_x: 0.0, initial_y: 0.0, initial_yaw: 0.0 }
    }
}

/// Everything the plant reports, computed at the state it describes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outputs {
    pub x: f64,
    pub y: f64,
    pub X: f64,
    pub Y: f64,
    pub Z: f64,
    pub psi: f64,
    pub phi: f64,
    pub theta: f64,
    pub U: f64,
    pub V: f64,
    pub W: f64,
    pub yaw_rate: f64,
    pub roll_rate: f64,
    pub pitch_rate: f64,
    pub a_x: f64,
    pub a_y: f64,
    pub Fz: [f64; 4],
    pub Fx: [f64; 4],
    pub Fy: [f64; 4],
    pub alpha: [f64; 4],
    pub kappa: [f64; 4],
    pub omega: [f64; 4],
    pub engine_speed: f64,
    pub gear: i32,
    pub brake_pressure: f64,
    pub brake_torque: f64,
    pub wheel_torque: f64,
}

/// The fourteen-DoF truck.
#[derive(Clone, Debug, PartialEq)]
pub struct Plant {
    pub params: Params,
    pub start: StartConditions,
    pub inputs: Inputs,
    geometry: Geometry,
    state: [f64; NS],
    gear: i32,
    since_shift: f64,
    /// Model Exchange only: the time set by the host and the time of the last gear shift
    /// (the CS step counts `since_shift` instead).
    me_time: f64,
    shift_time: f64,
    initialized: bool,
    outputs: Outputs,
}

impl Default for Plant {
    fn default() -> Self {
        Self::new()
    }
}

fn unpack_body(s: &[f64; NS]) -> BodyState {
    let mut b = BodyState {
        u: s[0],
        v: s[1],
        w: s[2],
        p: s[3],
        q: s[4],
        r: s[5],
        phi: s[6],
        theta: s[7],
        psi: s[8],
        x: s[9],
        y: s[10],
        z: s[11],
        ..Default::default()
    };
    b.x_susp.copy_from_slice(&s[I_XS..I_XS + 4]);
    b.w_u.copy_from_slice(&s[I_WU..I_WU + 4]);
    b.omega.copy_from_slice(&s[I_OM..I_OM + 4]);
    b
}

fn pack_body(b: &BodyState, s: &mut [f64; NS]) {
    s[..12].copy_from_slice(&[b.u, b.v, b.w, b.p, b.q, b.r, b.phi, b.theta, b.psi, b.x, b.y, b.z]);
    s[I_XS..I_XS + 4].copy_from_slice(&b.x_susp);
    s[I_WU..I_WU + 4].copy_from_slice(&b.w_u);
    s[I_OM..I_OM + 4].copy_from_slice(&b.omega);
}

fn unpack_pt(s: &[f64; NS]) -> PowertrainState {
    PowertrainState { omega_engine: s[I_PT], omega_turbine: s[I_PT + 1], fuel: s[I_PT + 2], shaft_twist: s[I_PT + 3] }
}

impl Plant {
    /// A plant with default parameters and start values, not yet initialised.
    pub fn new() -> Self {
        let params = Params::default();
        let geometry = Geometry::new(&params);
        let mut p = Self {
            params,
            start: StartConditions::default(),
            inputs: Inputs::default(),
            geometry,
            state: [0.0; NS],
            gear: 1,
            since_shift: 0.0,
            me_time: 0.0,
            shift_time: 0.0,
            initialized: false,
            outputs: Outputs::default(),
        };
        // Outputs before initialisation describe the start state.
        p.build_initial_state();
        p
    }

    /// The state after [`Plant::init`]: static equilibrium at the initial pose,
    /// rolling freely at the initial speed.
    fn build_initial_state(&mut self) {
        let p = &self.params;
        let g = Geometry::new(p);
        let st = self.start;
        let u0 = st.initial_speed;
        let (s, c) = st.initial_yaw.sin_cos();
        let mut b = BodyState {
            u: u0,
            psi: st.initial_yaw,
            x: st.initial_x - p.L_f * c,
            y: st.initial_y - p.L_f * s,
            z: g.z0,
            ..Default::default()
        };
        b.x_susp = g.x_susp0;
        b.omega = [u0 / p.R_t; 4];
        let mut x = [0.0; NS];
        pack_body(&b, &mut x);
        let omega_shaft = powertrain::shaft_speed(p, u0 / p.R_t);
        let gear = powertrain::settled_gear(p, omega_shaft, self.inputs.throttle);
        let omega_t = omega_shaft * p.gear_ratio(gear);
        let omega_e = omega_t.max(p.omega_idle);
        x[I_PT] = omega_e;
        x[I_PT + 1] = omega_t;
        x[I_PT + 2] = powertrain::fuel_command(p, self.inputs.throttle, omega_e);
        self.geometry = g;
        self.state = x;
        self.gear = gear;
        self.since_shift = p.shift_min_interval;
        self.outputs = self.evaluate(&self.state, true).1;
    }

    /// Validate the parameters and build the initial state.
    pub fn init(&mut self) -> Result<(), String> {
        self.params.validate()?;
        for (n, v) in [
            ("initial_speed", self.start.initial_speed),
            ("initial_x", self.start.initial_x),
            ("initial_y", self.start.initial_y),
            ("initial_yaw", self.start.initial_yaw),
        ] {
            if !v.is_finite() {
                return Err(format!("{n} must be finite"));
            }
        }
        if self.start.initial_speed < 0.0 || self.start.initial_speed > 40.0 {
            return Err(format!("initial_speed {} m/s is outside [0, 40]", self.start.initial_speed));
        }
        self.build_initial_state();
        self.initialized = true;
        Ok(())
    }

    /// Whether [`Plant::init`] has run.
    pub fn is_initialized(&self) -> bool {
        self.initialized
    }

    /// The present outputs.
    pub fn outputs(&self) -> &Outputs {
        &self.outputs
    }

    /// The present gear (1..4), 0 in torque mode.
    pub fn gear(&self) -> i32 {
        if self.start.use_powertrain {
            self.gear
        } else {
            0
        }
    }

    /// The right-hand side: dx/dt at state `x` for the present inputs, gear and parameters.
    /// Both the CS step and Model Exchange's `fmi2GetDerivatives` call this and nothing else.
    pub fn rhs(&self, x: &[f64; NS]) -> [f64; NS] {
        self.evaluate(x, false).0
    }

    /// State derivative and the outputs at state `x`.
    fn evaluate(&self, x: &[f64; NS], want_outputs: bool) -> ([f64; NS], Outputs) {
        let p = &self.params;
        let g = &self.geometry;
        let inp = &self.inputs;
        let b = unpack_body(x);

        // Tire deflections and their rates (states only).
        let h = body::wheel_centre_heights(g, &b);
        let x_susp_rate = body::suspension_rates(g, &b);
        let h_rate = body::wheel_centre_rates(g, &b, &x_susp_rate);
        let fz = body::tire_loads(p, &h, &h_rate);

        // Brake (eqs 2.27-2.28) and drive torques.
        let v_brake = x[I_VB];
        let brake_cap = brake::brake_torque(p, v_brake);
        let pt = unpack_pt(x);
        let omega_mean = b.omega.iter().sum::<f64>() / 4.0;
        // Per wheel: the driving torque and, in torque mode, a negative command as brake torque.
        let (dpt, drive_per_wheel, torque_brake_cmd) = if self.start.use_powertrain {
            let (d, out) = powertrain::derivatives(p, &pt, inp.throttle, omega_mean, self.gear);
            (d, out.tau_driving / 4.0, 0.0)
        } else {
            (PowertrainState::default(), inp.drive_torque.max(0.0) / 4.0, (-inp.drive_torque).max(0.0) / 4.0)
        };

        let mut f = CornerForces { fz, ..Default::default() };
        let mut dx = [0.0; NS];
        let mut out = Outputs::default();
        for i in 0..4 {
            let delta = if i < 2 { inp.steering_angle } else { 0.0 };
            let (sd, cd) = delta.sin_cos();
            let u_t = b.u - b.r * g.y[i];
            let v_t = b.v + b.r * g.x[i];
            let v_cx = u_t * cd + v_t * sd; // eq. 2.18 denominator
            let v_cy = -u_t * sd + v_t * cd; // eq. 2.18 numerator
            let r_omega = p.R_t * b.omega[i];
            let (kt, ta) = (x[I_KT + i], x[I_TA + i]);
            let (dk, da) = tire::slip_rates(p, kt, ta, v_cx, v_cy, r_omega);
            dx[I_KT + i] = dk;
            dx[I_TA + i] = da;
            let (k_eff, ta_eff) = tire::effective_slip(p, kt, ta, v_cx, v_cy, r_omega, fz[i]);
            let tf = tire::combined(p, k_eff, ta_eff, fz[i]); // eqs 2.16-2.17
            f.fx_wheel[i] = tf.fx;
            f.fx[i] = tf.fx * cd - tf.fy * sd;
            f.fy[i] = tf.fx * sd + tf.fy * cd;
            // The brake against the wheel's other torques (eq. 2.15): it holds a wheel at rest.
            f.rolling[i] = body::rolling_resistance(p, fz[i], b.omega[i]);
            let other = drive_per_wheel - tf.fx * p.R_t - f.rolling[i];
            f.torque[i] = drive_per_wheel + brake::opposing(brake_cap + torque_brake_cmd, b.omega[i], other, p.I_w);
            if want_outputs {
                out.Fx[i] = tf.fx;
                out.Fy[i] = tf.fy;
                out.alpha[i] = ta_eff.atan();
                out.kappa[i] = k_eff;
            }
        }
        let (db, acc) = body::rates(p, g, &b, &f, &x_susp_rate);
        pack_body(&db, &mut dx);
        dx[I_PT] = dpt.omega_engine;
        dx[I_PT + 1] = dpt.omega_turbine;
        dx[I_PT + 2] = dpt.fuel;
        dx[I_PT + 3] = dpt.shaft_twist;
        dx[I_VB] = brake::volume_rate(p, inp.brake, v_brake);
        if !want_outputs {
            return (dx, out);
        }

        let (ss, cs) = b.psi.sin_cos();
        out.x = b.x + p.L_f * cs;
        out.y = b.y + p.L_f * ss;
        out.X = b.x;
        out.Y = b.y;
        out.Z = b.z;
        out.psi = b.psi;
        out.phi = b.phi;
        out.theta = b.theta;
        out.U = b.u;
        out.V = b.v;
        out.W = b.w;
        out.yaw_rate = b.r;
        out.roll_rate = b.p;
        out.pitch_rate = b.q;
        out.a_x = acc[0];
        out.a_y = acc[1];
        out.Fz = fz;
        out.omega = b.omega;
        out.engine_speed = if self.start.use_powertrain { pt.omega_engine } else { 0.0 };
        out.gear = self.gear();
        out.brake_pressure = brake::wheel_cylinder_pressure(p, v_brake);
        out.brake_torque = brake_cap;
        out.wheel_torque = 4.0 * drive_per_wheel;
        (dx, out)
    }

    /// Advance by `h` seconds with the present inputs (equal RK4 substeps of at most
    /// `integrator_step`). Fails, leaving a finite but unspecified state, if the state stops
    /// being finite.
    pub fn step(&mut self, h: f64) -> Result<(), String> {
        if !(h > 0.0) || !h.is_finite() {
            return Err(format!("step size {h} must be positive and finite"));
        }
        let substeps = (h / self.params.integrator_step - 1e-9).ceil().max(1.0);
        // A bound instead of a loop that never ends (a huge step, a zero integrator_step).
        if !(substeps <= MAX_SUBSTEPS) {
            return Err(format!(
                "a step of {h} s needs {substeps:e} substeps of integrator_step = {} s, more than {MAX_SUBSTEPS:e}",
                self.params.integrator_step
            ));
        }
        let n = substeps as usize;
        let dt = h / n as f64;
        for _ in 0..n {
            let x = self.state;
            let k1 = self.rhs(&x);
            let k2 = self.rhs(&axpy(&x, 0.5 * dt, &k1));
            let k3 = self.rhs(&axpy(&x, 0.5 * dt, &k2));
            let k4 = self.rhs(&axpy(&x, dt, &k3));
            let mut next = x;
            for j in 0..NS {
                next[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
            next[I_VB] = next[I_VB].max(0.0);
            if next.iter().any(|v| !v.is_finite()) {
                return Err("the plant state became non-finite".into());
            }
            self.state = next;
            self.discrete_update(dt);
        }
        self.outputs = self.evaluate(&self.state, true).1;
        Ok(())
    }

    /// Shift logic between substeps: a gear change keeps the transmission output speed and
    /// re-synchronises the turbine (the shift clutch absorbs the difference).
    fn discrete_update(&mut self, dt: f64) {
        self.since_shift += dt;
        if !self.start.use_powertrain || self.since_shift < self.params.shift_min_interval {
            return;
        }
        let p = &self.params;
        let omega_mean = self.state[I_OM..I_OM + 4].iter().sum::<f64>() / 4.0;
        let next = powertrain::shift_logic(p, self.gear, powertrain::shaft_speed(p, omega_mean), self.inputs.throttle);
        if next != self.gear {
            self.state[I_PT + 1] *= p.gear_ratio(next) / p.gear_ratio(self.gear);
            self.gear = next;
            self.since_shift = 0.0;
        }
    }

    // ---- Model Exchange ---------------------------------------------------------------

    /// The continuous state vector (order of [`STATE_NAMES`]).
    pub fn continuous_states(&self) -> &[f64; NS] {
        &self.state
    }

    /// Replace the continuous state (Model Exchange); refuses non-finite values and a wrong
    /// length, changing nothing. The outputs are stale until [`Plant::refresh_outputs`].
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), String> {
        if x.len() != NS {
            return Err(format!("{} continuous states given, the plant has {NS}", x.len()));
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(format!("state {} = {} is not finite; nothing was set", STATE_NAMES[i], x[i]));
        }
        self.state.copy_from_slice(x);
        Ok(())
    }

    /// Recompute the outputs at the present state and inputs.
    pub fn refresh_outputs(&mut self) {
        self.outputs = self.evaluate(&self.state, true).1;
    }

    /// The Model Exchange time (the shift timer's clock).
    pub fn set_time(&mut self, t: f64) {
        self.me_time = t;
    }

    /// Start the Model Exchange clock at `t0`: a shift is allowed at once, as in the CS step
    /// (whose `since_shift` starts at the minimum interval).
    pub fn start_clock(&mut self, t0: f64) {
        self.me_time = t0;
        self.shift_time = t0 - self.params.shift_min_interval;
    }

    /// Nominal magnitudes of the continuous states (the scale of `fmi2GetNominalsOfContinuousStates`,
    /// which hosts multiply by the relative tolerance for the absolute one).
    pub fn nominals(&self) -> [f64; NS] {
        let mut n = [1.0; NS];
        n[9] = 100.0; // X
        n[10] = 100.0; // Y
        n[..3].copy_from_slice(&[10.0, 1.0, 0.1]); // u, v, w
        n[3..6].copy_from_slice(&[0.1, 0.1, 0.1]); // p, q, r
        n[6..9].copy_from_slice(&[0.01, 0.01, 1.0]); // phi, theta, psi
        n[I_XS..I_XS + 4].fill(0.1);
        n[I_WU..I_WU + 4].fill(0.1);
        n[I_OM..I_OM + 4].fill(10.0);
        n[I_KT..I_KT + 4].fill(0.01);
        n[I_TA..I_TA + 4].fill(0.01);
        n[I_PT] = 100.0;
        n[I_PT + 1] = 100.0;
        n[I_PT + 3] = 0.01;
        n[I_VB] = 1e-6;
        n
    }

    /// The event indicators at the present state and inputs, one per switch of the model
    /// (order and meaning in [`INDICATOR_NAMES`]); each changes sign exactly where its switch
    /// does. Indicators of a switch that cannot act (powertrain ones in torque mode, the shift
    /// that does not exist from 1st down or 4th up) hold 1.
    pub fn event_indicators(&self) -> [f64; NZ] {
        let p = &self.params;
        let x = &self.state;
        let mut z = [1.0; NZ];
        if self.start.use_powertrain {
            let omega_mean = x[I_OM..I_OM + 4].iter().sum::<f64>() / 4.0;
            let shaft = powertrain::shaft_speed(p, omega_mean);
            let th = self.inputs.throttle;
            if self.gear < 4 {
                z[0] = shaft - powertrain::upshift_speed(p, self.gear, th);
            }
            if self.gear > 1 {
                z[1] = shaft - (powertrain::upshift_speed(p, self.gear - 1, th) - p.shift_hysteresis);
            }
            let w = x[I_PT];
            let a = powertrain::idle_argument(p, w);
            z[2] = a; // idle controller starts
            z[3] = 1.0 - a; // idle controller saturates
            z[4] = th - 0.25 * a.min(1.0); // throttle against the idle demand
            z[5] = p.omega_gov_start - w; // governor starts cutting
            z[6] = p.omega_gov_end - w; // governor has cut all fuel
        }
        for i in 0..4 {
            let om = x[I_OM + i];
            z[7 + i] = om - p.brake_omega_eps; // brake/rolling resistance leave saturation
            z[11 + i] = om + p.brake_omega_eps;
        }
        if p.brake_P_po > 0.0 {
            z[15] = brake::wheel_cylinder_pressure(p, x[I_VB]) - p.brake_P_po;
        }
        z
    }

    /// `fmi2NewDiscreteStates`: the shift logic at the present state, time and inputs (the
    /// same logic as the CS step's, with the minimum interval measured on the Model Exchange
    /// clock). Returns whether the continuous states changed (the turbine re-synchronised)
    /// and the next time event (the end of the minimum interval after a shift).
    pub fn event_update(&mut self) -> (bool, Option<f64>) {
        let p = &self.params;
        if !self.start.use_powertrain {
            return (false, None);
        }
        let ready = self.shift_time + p.shift_min_interval;
        // The host's clock may land a rounding error short of the announced time event.
        if self.me_time < ready - 1e-9 * ready.abs().max(1.0) {
            return (false, Some(ready));
        }
        let omega_mean = self.state[I_OM..I_OM + 4].iter().sum::<f64>() / 4.0;
        let shaft = powertrain::shaft_speed(p, omega_mean);
        // At a located crossing the state lies on the shift surface only to within the root
        // finder's tolerance, on either side; a shift missed there would not be seen again
        // (the indicator starts the next interval at zero), so the comparison allows that much.
        let tol = 1e-7 * shaft.abs().max(1.0);
        let th = self.inputs.throttle;
        let up = powertrain::shift_logic(p, self.gear, shaft + tol, th);
        let next =
            if up > self.gear { up } else { powertrain::shift_logic(p, self.gear, shaft - tol, th).min(self.gear) };
        if next == self.gear {
            return (false, None);
        }
        self.state[I_PT + 1] *= p.gear_ratio(next) / p.gear_ratio(self.gear);
        self.gear = next;
        self.shift_time = self.me_time;
        (true, Some(self.me_time + p.shift_min_interval))
    }

    /// Complete state as bytes (no pointers): magic, version, then little-endian f64s.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut v: Vec<f64> = Vec::with_capacity(200);
        v.extend(self.params.to_vec());
        let s = &self.start;
        v.extend([s.use_powertrain as u8 as f64, s.initial_speed, s.initial_x, s.initial_y, s.initial_yaw]);
        let i = &self.inputs;
        v.extend([i.steering_angle, i.throttle, i.brake, i.drive_torque]);
        v.extend(self.state);
        v.extend([self.gear as f64, self.since_shift, self.initialized as u8 as f64, self.me_time, self.shift_time]);
        let mut out = Vec::with_capacity(12 + 8 * v.len());
        out.extend_from_slice(b"AGVP");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(v.len() as u32).to_le_bytes());
        for x in v {
            out.extend_from_slice(&x.to_le_bytes());
        }
        out
    }

    /// Restore from [`Plant::to_bytes`]; `Err` leaves `self` unchanged.
    pub fn from_bytes(&mut self, bytes: &[u8]) -> Result<(), String> {
        let n_p = Params::NAMES.len();
        let expect = n_p + 5 + 4 + NS + 5;
        if bytes.len() < 12 || &bytes[..4] != b"AGVP" {
            return Err("not a serialised agv_plant state (bad magic)".into());
        }
        let ver = u32::from_le_bytes(bytes[4..8].try_into().unwrap());
        let len = u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize;
        if ver != 2 || len != expect || bytes.len() != 12 + 8 * len {
            return Err(format!(
                "serialised state has version {ver} and {len} values; expected version 2 and {expect}"
            ));
        }
        let v: Vec<f64> = bytes[12..].chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect();
        let params = Params::from_slice(&v[..n_p]).ok_or("parameter block of the wrong length")?;
        let mut k = n_p;
        let start = StartConditions {
            use_powertrain: v[k] != 0.0,
            initial_speed: v[k + 1],
            initial_x: v[k + 2],
            initial_y: v[k + 3],
            initial_yaw: v[k + 4],
        };
        k += 5;
        let inputs = Inputs { steering_angle: v[k], throttle: v[k + 1], brake: v[k + 2], drive_torque: v[k + 3] };
        k += 4;
        let mut state = [0.0; NS];
        state.copy_from_slice(&v[k..k + NS]);
        k += NS;
        let gear = v[k];
        if !(1.0..=4.0).contains(&gear) || gear.fract() != 0.0 {
            return Err(format!("serialised gear {gear} is not 1..4"));
        }
        let mut restored = Self {
            geometry: Geometry::new(&params),
            params,
            start,
            inputs,
            state,
            gear: gear as i32,
            since_shift: v[k + 1],
            initialized: v[k + 2] != 0.0,
            me_time: v[k + 3],
            shift_time: v[k + 4],
            outputs: Outputs::default(),
        };
        restored.outputs = restored.evaluate(&restored.state, true).1;
        *self = restored;
        Ok(())
    }

    /// The value of a real variable.
    pub fn get(&self, var: RealVar) -> f64 {
        let o = &self.outputs;
        match var {
            RealVar::Param(i) => self.params.get_at(i).unwrap_or(f64::NAN),
            RealVar::InitialSpeed => self.start.initial_speed,
            RealVar::InitialX => self.start.initial_x,
            RealVar::InitialY => self.start.initial_y,
            RealVar::InitialYaw => self.start.initial_yaw,
            RealVar::SteeringAngle => self.inputs.steering_angle,
            RealVar::Throttle => self.inputs.throttle,
            RealVar::Brake => self.inputs.brake,
            RealVar::DriveTorque => self.inputs.drive_torque,
            RealVar::State(i) => self.state[i as usize],
            RealVar::Derivative(i) => self.rhs(&self.state)[i as usize],
            RealVar::Out(v) => match v {
                OutVar::x => o.x,
                OutVar::y => o.y,
                OutVar::X => o.X,
                OutVar::Y => o.Y,
                OutVar::Z => o.Z,
                OutVar::psi => o.psi,
                OutVar::phi => o.phi,
                OutVar::theta => o.theta,
                OutVar::U => o.U,
                OutVar::V => o.V,
                OutVar::W => o.W,
                OutVar::yaw_rate => o.yaw_rate,
                OutVar::roll_rate => o.roll_rate,
                OutVar::pitch_rate => o.pitch_rate,
                OutVar::a_x => o.a_x,
                OutVar::a_y => o.a_y,
                OutVar::engine_speed => o.engine_speed,
                OutVar::brake_pressure => o.brake_pressure,
                OutVar::brake_torque => o.brake_torque,
                OutVar::wheel_torque => o.wheel_torque,
                OutVar::Fz(i) => o.Fz[i as usize],
                OutVar::Fx(i) => o.Fx[i as usize],
                OutVar::Fy(i) => o.Fy[i as usize],
                OutVar::alpha(i) => o.alpha[i as usize],
                OutVar::kappa(i) => o.kappa[i as usize],
                OutVar::omega(i) => o.omega[i as usize],
            },
        }
    }

    /// Set a real parameter, start condition or input. Parameters and start conditions
    /// take effect at [`Plant::init`]; inputs at the next step. Outputs are refused.
    pub fn set(&mut self, var: RealVar, value: f64) -> Result<(), String> {
        if !value.is_finite() {
            return Err(format!("value {value} is not finite"));
        }
        let slot = match var {
            RealVar::Param(i) => self.params.get_at_mut(i).ok_or("no such parameter")?,
            RealVar::InitialSpeed => &mut self.start.initial_speed,
            RealVar::InitialX => &mut self.start.initial_x,
            RealVar::InitialY => &mut self.start.initial_y,
            RealVar::InitialYaw => &mut self.start.initial_yaw,
            RealVar::SteeringAngle => &mut self.inputs.steering_angle,
            RealVar::Throttle | RealVar::Brake if !(0.0..=1.0).contains(&value) => {
                return Err(format!("{value} is outside [0, 1]"));
            }
            RealVar::Throttle => &mut self.inputs.throttle,
            RealVar::Brake => &mut self.inputs.brake,
            RealVar::DriveTorque => &mut self.inputs.drive_torque,
            RealVar::Out(_) => return Err("outputs cannot be set".into()),
            RealVar::State(_) | RealVar::Derivative(_) => {
                return Err("continuous states are set with fmi2SetContinuousStates".into())
            }
        };
        *slot = value;
        Ok(())
    }

    /// The value of a real variable by its FMI name.
    pub fn get_named(&self, name: &str) -> Option<f64> {
        RealVar::by_name(name).map(|v| self.get(v))
    }

    /// Set a real variable by its FMI name (see [`Plant::set`]).
    pub fn set_named(&mut self, name: &str, value: f64) -> Result<(), String> {
        let var = RealVar::by_name(name).ok_or_else(|| format!("{name} is not a real variable of the plant"))?;
        self.set(var, value).map_err(|e| format!("{name}: {e}"))
    }
}

/// A real variable of the plant, resolved once from its FMI name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RealVar {
    /// Position in [`Params::NAMES`].
    Param(usize),
    InitialSpeed,
    InitialX,
    InitialY,
    InitialYaw,
    SteeringAngle,
    Throttle,
    Brake,
    DriveTorque,
    Out(OutVar),
    /// Continuous state and its derivative, by position in [`STATE_NAMES`].
    State(u8),
    Derivative(u8),
}

/// An output of the plant; per-corner ones carry the corner index of [`CORNERS`].
#[allow(non_camel_case_types)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutVar {
    x,
    y,
    X,
    Y,
    Z,
    psi,
    phi,
    theta,
    U,
    V,
    W,
    yaw_rate,
    roll_rate,
    pitch_rate,
    a_x,
    a_y,
    engine_speed,
    brake_pressure,
    brake_torque,
    wheel_torque,
    Fz(u8),
    Fx(u8),
    Fy(u8),
    alpha(u8),
    kappa(u8),
    omega(u8),
}

impl RealVar {
    /// The variable called `name` (the flat names of the model description).
    pub fn by_name(name: &str) -> Option<Self> {
        if let Some(i) = Params::NAMES.iter().position(|n| *n == name) {
            return Some(RealVar::Param(i));
        }
        let corner = |prefix: &str| -> Option<u8> {
            let suffix = name.strip_prefix(prefix)?.strip_prefix('_')?;
            CORNERS.iter().position(|c| *c == suffix).map(|i| i as u8)
        };
        if let Some(st) = name.strip_prefix("state_") {
            return STATE_NAMES.iter().position(|n| *n == st).map(|i| RealVar::State(i as u8));
        }
        if let Some(st) = name.strip_prefix("der_state_") {
            return STATE_NAMES.iter().position(|n| *n == st).map(|i| RealVar::Derivative(i as u8));
        }
        use OutVar as O;
        Some(match name {
            "initial_speed" => RealVar::InitialSpeed,
            "initial_x" => RealVar::InitialX,
            "initial_y" => RealVar::InitialY,
            "initial_yaw" => RealVar::InitialYaw,
            "steering_angle" => RealVar::SteeringAngle,
            "throttle" => RealVar::Throttle,
            "brake" => RealVar::Brake,
            "drive_torque" => RealVar::DriveTorque,
            "x" => RealVar::Out(O::x),
            "y" => RealVar::Out(O::y),
            "X" => RealVar::Out(O::X),
            "Y" => RealVar::Out(O::Y),
            "Z" => RealVar::Out(O::Z),
            "psi" => RealVar::Out(O::psi),
            "phi" => RealVar::Out(O::phi),
            "theta" => RealVar::Out(O::theta),
            "U" => RealVar::Out(O::U),
            "V" => RealVar::Out(O::V),
            "W" => RealVar::Out(O::W),
            "yaw_rate" => RealVar::Out(O::yaw_rate),
            "roll_rate" => RealVar::Out(O::roll_rate),
            "pitch_rate" => RealVar::Out(O::pitch_rate),
            "a_x" => RealVar::Out(O::a_x),
            "a_y" => RealVar::Out(O::a_y),
            "engine_speed" => RealVar::Out(O::engine_speed),
            "brake_pressure" => RealVar::Out(O::brake_pressure),
            "brake_torque" => RealVar::Out(O::brake_torque),
            "wheel_torque" => RealVar::Out(O::wheel_torque),
            _ => {
                let out = corner("Fz")
                    .map(O::Fz)
                    .or_else(|| corner("Fx").map(O::Fx))
                    .or_else(|| corner("Fy").map(O::Fy))
                    .or_else(|| corner("alpha").map(O::alpha))
                    .or_else(|| corner("kappa").map(O::kappa))
                    .or_else(|| corner("omega").map(O::omega))?;
                RealVar::Out(out)
            }
        })
    }
}

#[inline]
fn axpy(x: &[f64; NS], a: f64, k: &[f64; NS]) -> [f64; NS] {
    let mut y = *x;
    for j in 0..NS {
        y[j] += a * k[j];
    }
    y
}
