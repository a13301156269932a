//! DEVELOPMENT PLANT of the fmi branch: replaced by the physics plant on merge
//!
//! A kinematic bicycle over the variables of the model description, only so that the FMI
//! layer builds, runs and can be tested. It is not the vehicle model: no tire, body,
//! powertrain or brake physics. The FMI layer needs nothing from this file but the
//! `CoSimModel` implementation of a type called `Plant`.

use crate::model_api::CoSimModel;
use crate::vr;

const G: f64 = 9.81;
/// Development-only constants (not parameters of the real plant).
const L_R: f64 = 1.6;
const WHEEL_RADIUS: f64 = 0.47;
const SUBSTEP: f64 = 1e-3;

#[derive(Clone, Debug, PartialEq)]
pub struct Plant {
    // inputs
    steering_angle: f64,
    throttle: f64,
    brake: f64,
    drive_torque: f64,
    // parameters
    use_powertrain: bool,
    initial_speed: f64,
    initial_x: f64,
    initial_y: f64,
    initial_yaw: f64,
    p: [f64; 12],
    // state
    x_cg: f64,
    y_cg: f64,
    psi: f64,
    u: f64,
    a_x: f64,
}

/// Value references of the twelve Table 7.1 parameters, in the order of `Plant::p`.
const TABLE_7_1: [u32; 12] = [
    vr::M_s, vr::M_u, vr::I_zz, vr::L_f, vr::h_CG, vr::pCy1, vr::pDy1, vr::pDy2, vr::pEy1, vr::pEy2, vr::pKy1, vr::pKy2,
];
const NUM_F64: usize = 4 + 1 + 4 + 12 + 5;

impl Plant {
    fn mass(&self) -> f64 {
        self.p[0] + self.p[1]
    }
    fn l_f(&self) -> f64 {
        self.p[3]
    }
    fn wheelbase(&self) -> f64 {
        self.l_f() + L_R
    }
    fn yaw_rate(&self) -> f64 {
        self.u * self.steering_angle.tan() / self.wheelbase()
    }
    fn accel(&self) -> f64 {
        let a = if self.use_powertrain {
            3.0 * self.throttle - 8.0 * self.brake
        } else {
            self.drive_torque / (WHEEL_RADIUS * self.mass())
        };
        a - 0.0005 * self.u * self.u
    }
    fn substep(&mut self, dt: f64) {
        let r = self.yaw_rate();
        self.a_x = self.accel();
        self.x_cg += dt * self.u * self.psi.cos();
        self.y_cg += dt * self.u * self.psi.sin();
        self.psi += dt * r;
        self.u = (self.u + dt * self.a_x).max(0.0);
    }
    fn fz(&self, front: bool) -> f64 {
        let share = if front { L_R } else { self.l_f() } / self.wheelbase();
        0.5 * self.mass() * G * share
    }
    fn fields(&self) -> [f64; NUM_F64] {
        let mut f = [0.0; NUM_F64];
        let head = [
            self.steering_angle,
            self.throttle,
            self.brake,
            self.drive_torque,
            if self.use_powertrain { 1.0 } else { 0.0 },
            self.initial_speed,
            self.initial_x,
            self.initial_y,
            self.initial_yaw,
        ];
        f[..9].copy_from_slice(&head);
        f[9..21].copy_from_slice(&self.p);
        f[21..].copy_from_slice(&[self.x_cg, self.y_cg, self.psi, self.u, self.a_x]);
        f
    }
}

impl CoSimModel for Plant {
    fn new() -> Self {
        Plant {
            steering_angle: 0.0,
            throttle: 0.0,
            brake: 0.0,
            drive_torque: 0.0,
            use_powertrain: true,
            initial_speed: 0.0,
            initial_x: 0.0,
            initial_y: 0.0,
            initial_yaw: 0.0,
            p: [2272.0, 417.0, 4600.0, 1.7, 0.99, 1.3, 0.9, -0.1, -0.7, 0.1, -12.0, 2.0],
            x_cg: 0.0,
            y_cg: 0.0,
            psi: 0.0,
            u: 0.0,
            a_x: 0.0,
        }
    }

    fn get_real(&self, r: u32) -> Option<f64> {
        if let Some(i) = TABLE_7_1.iter().position(|&v| v == r) {
            return Some(self.p[i]);
        }
        let front = |s: &Self| if s.u > 0.0 { s.steering_angle } else { 0.0 };
        Some(match r {
            vr::steering_angle => self.steering_angle,
            vr::throttle => self.throttle,
            vr::brake => self.brake,
            vr::drive_torque => self.drive_torque,
            vr::initial_speed => self.initial_speed,
            vr::initial_x => self.initial_x,
            vr::initial_y => self.initial_y,
            vr::initial_yaw => self.initial_yaw,
            vr::x => self.x_cg + self.l_f() * self.psi.cos(),
            vr::y => self.y_cg + self.l_f() * self.psi.sin(),
            vr::X => self.x_cg,
            vr::Y => self.y_cg,
            vr::Z => self.p[4],
            vr::psi => self.psi,
            vr::U => self.u,
            vr::yaw_rate => self.yaw_rate(),
            vr::a_x => self.a_x,
            vr::a_y => self.u * self.yaw_rate(),
            vr::Fz_fl | vr::Fz_fr => self.fz(true),
            vr::Fz_rl | vr::Fz_rr => self.fz(false),
            vr::Fx_fl | vr::Fx_fr | vr::Fx_rl | vr::Fx_rr => 0.25 * self.mass() * self.a_x,
            vr::Fy_fl | vr::Fy_fr => 0.5 * self.mass() * self.u * self.yaw_rate() * L_R / self.wheelbase(),
            vr::Fy_rl | vr::Fy_rr => 0.5 * self.mass() * self.u * self.yaw_rate() * self.l_f() / self.wheelbase(),
            vr::alpha_fl | vr::alpha_fr => 0.0 * front(self),
            vr::omega_fl | vr::omega_fr | vr::omega_rl | vr::omega_rr => self.u / WHEEL_RADIUS,
            vr::engine_speed => (self.u / WHEEL_RADIUS * 4.0).max(80.0),
            vr::brake_pressure => self.brake * 8.0e6,
            vr::phi | vr::theta | vr::V | vr::W | vr::roll_rate | vr::pitch_rate => 0.0,
            vr::alpha_rl | vr::alpha_rr | vr::kappa_fl | vr::kappa_fr | vr::kappa_rl | vr::kappa_rr => 0.0,
            _ => return None,
        })
    }

    fn set_real(&mut self, r: u32, value: f64) -> Result<(), String> {
        if let Some(i) = TABLE_7_1.iter().position(|&v| v == r) {
            if i <= 4 && value <= 0.0 {
                return Err(format!("must be > 0, got {value}"));
            }
            self.p[i] = value;
            return Ok(());
        }
        let slot = match r {
            vr::steering_angle => &mut self.steering_angle,
            vr::throttle => &mut self.throttle,
            vr::brake => &mut self.brake,
            vr::drive_torque => &mut self.drive_torque,
            vr::initial_speed => &mut self.initial_speed,
            vr::initial_x => &mut self.initial_x,
            vr::initial_y => &mut self.initial_y,
            vr::initial_yaw => &mut self.initial_yaw,
            _ => return Err(format!("value reference {r} is not a settable Real")),
        };
        *slot = value;
        Ok(())
    }

    fn get_integer(&self, r: u32) -> Option<i32> {
        (r == vr::gear).then(|| 1 + (self.u / 8.0).min(3.0) as i32)
    }

    fn set_integer(&mut self, r: u32, _value: i32) -> Result<(), String> {
        Err(format!("value reference {r} is not a settable Integer"))
    }

    fn get_boolean(&self, r: u32) -> Option<bool> {
        (r == vr::use_powertrain).then_some(self.use_powertrain)
    }

    fn set_boolean(&mut self, r: u32, value: bool) -> Result<(), String> {
        if r != vr::use_powertrain {
            return Err(format!("value reference {r} is not a settable Boolean"));
        }
        self.use_powertrain = value;
        Ok(())
    }

    fn initialize(&mut self, _start_time: f64) -> Result<(), String> {
        self.x_cg = self.initial_x;
        self.y_cg = self.initial_y;
        self.psi = self.initial_yaw;
        self.u = self.initial_speed.max(0.0);
        self.a_x = 0.0;
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), String> {
        let n = (h / SUBSTEP).ceil().max(1.0);
        if n > 1e7 {
            return Err(format!("step {h} s needs too many substeps"));
        }
        let dt = h / n;
        for _ in 0..n as u64 {
            self.substep(dt);
        }
        Ok(())
    }

    fn serialize(&self) -> Vec<u8> {
        self.fields().iter().flat_map(|x| x.to_le_bytes()).collect()
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), String> {
        if bytes.len() != NUM_F64 * 8 {
            return Err(format!("development plant state is {} bytes, got {}", NUM_F64 * 8, bytes.len()));
        }
        let f: Vec<f64> = bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes"))).collect();
        let mut p = [0.0; 12];
        p.copy_from_slice(&f[9..21]);
        *self = Plant {
            steering_angle: f[0],
            throttle: f[1],
            brake: f[2],
            drive_torque: f[3],
            use_powertrain: f[4] != 0.0,
            initial_speed: f[5],
            initial_x: f[6],
            initial_y: f[7],
            initial_yaw: f[8],
            p,
            x_cg: f[21],
            y_cg: f[22],
            psi: f[23],
            u: f[24],
            a_x: f[25],
        };
        Ok(())
    }
}
