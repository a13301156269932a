//! Physical parameters of the HMMWV-class truck used by the MPC prediction models, each with its source.

use serde::{Deserialize, Serialize};

/// Parameters of the single-track prediction models (Ch. 2.3, 5.2, 6.2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VehicleParams {
    /// Total mass M_t [kg] (Table 6.1: 2689 kg).
    pub mass: f64,
    /// Sprung mass M_s [kg] (Table 6.1: 2251.5 kg).
    pub sprung_mass: f64,
    /// Unsprung mass per corner M_u [kg] (Table 6.1: 109.3 kg).
    pub unsprung_mass: f64,
    /// Yaw inertia I_zz [kg m^2] (Table 6.1: 4110.1).
    pub izz: f64,
    /// CoG to front axle L_f [m] (Table 6.1: 1.58).
    pub lf: f64,
    /// CoG to rear axle L_r [m] (Table 6.1: 1.72).
    pub lr: f64,
    /// CoG height h_CG [m] (Table 6.1: 0.99).
    pub h_cg: f64,
    /// Gravity [m/s^2].
    pub g: f64,
    /// Longitudinal load-transfer coefficient K_zx [N/(m/s^2)] (Fig. 6.3 / Table 6.1: 806).
    pub k_zx: f64,
    /// Drag area C_d A [m^2]: C_d 0.7 times the 3.6 m^2 frontal area of a HMMWV (2.16 m wide,
    /// 1.83 m high), the plant's value; the thesis gives none. Only the aerodynamic load
    /// transfer of the axle loads uses it ([`Self::aero_transfer`]).
    #[serde(default = "default_drag_area")]
    pub drag_area: f64,
    /// Air density [kg/m^3] (ISA sea level).
    #[serde(default = "default_air_density")]
    pub air_density: f64,
    /// Tire radius R_t [m] (Table 6.1: 0.55), wheel torque = R_t x tire force.
    #[serde(default = "default_tire_radius")]
    pub tire_radius: f64,
    /// Rolling-resistance coefficient [-]: 0.015, the plant's value (radial truck tire on a
    /// paved road); the thesis gives none.
    #[serde(default = "default_rolling_resistance")]
    pub rolling_resistance: f64,
    /// Front lateral load-transfer coefficient K_zyf [N/(m/s^2)] (Fig. 6.4 / Table 6.1: 675).
    pub k_zyf: f64,
    /// Rear lateral load-transfer coefficient K_zyr [N/(m/s^2)] (Fig. 6.4 / Table 6.1: 1076).
    pub k_zyr: f64,
    /// Acceleration limit polynomial c1..c4 of eq. (6.17) (docs/thesis-numbers.md).
    pub ax_max_poly: [f64; 4],
    /// Deceleration limit polynomial c5..c8 of eq. (6.18) (docs/thesis-numbers.md).
    pub ax_min_poly: [f64; 4],
    /// Lateral Magic Formula coefficients (Sec. 2.3.3, docs/thesis-numbers.md).
    pub tire: crate::models::PacejkaLateral,
}

impl Default for VehicleParams {
    fn default() -> Self {
        Self {
            mass: 2689.0,
            sprung_mass: 2251.5,
            unsprung_mass: 109.3,
            izz: 4110.1,
            lf: 1.58,
            lr: 1.72,
            h_cg: 0.99,
            g: 9.81,
            k_zx: 806.0,
            drag_area: default_drag_area(),
            air_density: default_air_density(),
            tire_radius: default_tire_radius(),
            rolling_resistance: default_rolling_resistance(),
            k_zyf: 675.0,
            k_zyr: 1076.0,
            ax_max_poly: [-1.28e-4, 8.59e-3, -0.2257, 3.0828],
            ax_min_poly: [-1.38e-4, 6.85e-3, -0.1204, -3.5589],
            tire: crate::models::PacejkaLateral::default(),
        }
    }
}

fn default_drag_area() -> f64 {
    2.52
}
fn default_air_density() -> f64 {
    1.225
}
fn default_tire_radius() -> f64 {
    0.55
}
fn default_rolling_resistance() -> f64 {
    0.015
}

impl VehicleParams {
    /// Load the drag moves from the front to the rear axle at speed `u` [N]:
    /// h_CG (rho C_d A U^2 / 2) / L. At constant speed the drive force at the ground balances
    /// the drag at (about) the CoG height, a pitch couple that eq. (2.45), written for
    /// M_t (U' - V omega_z) alone, leaves out (the thesis's Fig. 6.3 shows it as the drift off
    /// the K_zx line at speed). 417 N at 30 m/s, about 3 % of the front axle load: enough to
    /// move the yaw gain of this nearly neutral-steer truck by 10 % (measured against the
    /// plant: `cargo run --release -p controller --example plant_steady`).
    pub fn aero_transfer<S: crate::models::Scalar>(&self, u: S) -> S {
        u * u * (0.5 * self.air_density * self.drag_area * self.h_cg / self.wheelbase())
    }
    /// Resistance at speed `u` [N]: the drag 0.5 rho C_d A U^2 and the rolling resistance
    /// f_r M_t g.
    pub fn resistance(&self, u: f64) -> f64 {
        0.5 * self.air_density * self.drag_area * u * u + self.rolling_resistance * self.mass * self.g
    }
    /// Wheelbase L_f + L_r [m].
    pub fn wheelbase(&self) -> f64 {
        self.lf + self.lr
    }
    /// Static front axle load F_z,f0 = M_s g L_r / L + m_f g, eq. (2.43); m_f = two unsprung corners.
    pub fn fz_f0(&self) -> f64 {
        self.sprung_mass * self.g * self.lr / self.wheelbase() + 2.0 * self.unsprung_mass * self.g
    }
    /// Static rear axle load F_z,r0 = M_s g L_f / L + m_r g, eq. (2.44).
    pub fn fz_r0(&self) -> f64 {
        self.sprung_mass * self.g * self.lf / self.wheelbase() + 2.0 * self.unsprung_mass * self.g
    }
    /// a_x,max(U) = c1 U^3 + c2 U^2 + c3 U + c4, eq. (6.17).
    pub fn ax_max<S: crate::models::Scalar>(&self, u: S) -> S {
        poly3(&self.ax_max_poly, u)
    }
    /// a_x,min(U) = c5 U^3 + c6 U^2 + c7 U + c8, eq. (6.18).
    pub fn ax_min<S: crate::models::Scalar>(&self, u: S) -> S {
        poly3(&self.ax_min_poly, u)
    }
}

fn poly3<S: crate::models::Scalar>(c: &[f64; 4], u: S) -> S {
    ((u * c[0] + c[1]) * u + c[2]) * u + c[3]
}
