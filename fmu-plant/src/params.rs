//! Every physical parameter of the plant, with its value and where the value comes from.
//!
//! Sources, abbreviated in the comments:
//! - T6.1 / T7.1: thesis Table 6.1 / Table 7.1 (and docs/thesis-numbers.md).
//! - TIR: Project Chrono `data/vehicle/hmmwv/tire/HMMWV_Pac02Tire.tir` (PAC2002), whose
//!   lateral coefficients are exactly the thesis's (Table 7.1).
//! - CHR: Project Chrono HMMWV vehicle data (engine map, torque converter, brake, tire
//!   stiffness, wheel inertia).
//! - GM: the real vehicle (GM 4L80-E ratios, differential 2.73, geared hubs 1.92).
//! - UWS: uwsbel low-fidelity 18/24-DoF HMMWV data (roll centres, suspension).
//! - GH: Gerdes and Hedrick brake model, PATH report UCB-ITS-PRR-97-21.
//! - CAL: chosen here so that the plant reproduces a derived figure of the thesis; the
//!   comment names the figure and the derivation.
//!
//! Every field is an FMI parameter under the same name (see
//! `modelDescription/modelDescription.xml`); [`Params::NAMES`] is the list this module
//! serves, and [`Params::get`]/[`Params::set`] access a field by that name.

/// One physical parameter set of the truck. SI units throughout.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    // --- Mass and geometry -------------------------------------------------------
    /// Sprung mass [kg]. T7.1 (2251.5 kg).
    pub M_s: f64,
    /// Unsprung mass per corner [kg]. T7.1 (109.3 kg; 4 M_u + M_s = 2689 kg, T6.1).
    pub M_u: f64,
    /// Yaw inertia [kg m^2]. T7.1 (4110.1). Used as the whole-vehicle yaw inertia, as the
    /// bicycle models of the MPC use it: the unsprung masses follow the body horizontally.
    pub I_zz: f64,
    /// Roll inertia of the sprung mass [kg m^2]. UWS 1289 kg m^2 for a 2098 kg sprung
    /// mass, scaled by mass to 2251.5 kg.
    pub I_xx: f64,
    /// Pitch inertia of the sprung mass [kg m^2]. UWS 3718 kg m^2 for 2098 kg, scaled by mass.
    pub I_yy: f64,
    /// CoG to front axle [m]. T7.1 (1.58 m).
    pub L_f: f64,
    /// Wheelbase L_v = L_f + L_r [m]. T6.1 (3.30 m); L_r = L_v - L_f.
    pub L_v: f64,
    /// Track width [m]. CAL: the steady-state lateral load transfer of any rigid-roll
    /// vehicle sums to M_t h_CG / L_t per unit a_y, so K_zyf + K_zyr = 675 + 1076 N/(m/s^2)
    /// (Fig. 6.4) with M_t = 2689 kg and h_CG = 0.99 m (the same pair that gives
    /// K_zx = M_t h_CG / L_v = 806, Fig. 6.3) gives L_t = 1.52 m. (The real HMMWV: 1.82 m.)
    pub L_t: f64,
    /// Height of the whole-vehicle CoG above the ground at rest [m]. T7.1 (0.99 m).
    pub h_CG: f64,
    /// Front roll-centre height [m]. UWS (0.379 m).
    pub h_rc_f: f64,
    /// Rear roll-centre height [m]. UWS (0.327 m).
    pub h_rc_r: f64,

    // --- Suspension and tire vertical ------------------------------------------------
    /// Front suspension spring stiffness per corner [N/m]. CAL: with springs as the only
    /// roll stiffness (no stabiliser bar, Sec. 2.2), the share of the elastic roll moment
    /// on the front axle is k_f/(k_f + k_r); 0.284 reproduces K_zyf/K_zyr = 675/1076
    /// (Fig. 6.4) with the UWS roll centres. Rear stiffness from UWS (about 150 kN/m).
    pub k_susp_f: f64,
    /// Rear suspension spring stiffness per corner [N/m]. UWS (about 150 kN/m).
    pub k_susp_r: f64,
    /// Front suspension damping per corner [N s/m]. Damping ratio 0.4 of the front corner
    /// sprung mode: 2 * 0.4 * sqrt(k_f * M_s L_r / (2 L_v)).
    pub b_susp_f: f64,
    /// Rear suspension damping per corner [N s/m]. Damping ratio 0.4 of the rear corner mode.
    pub b_susp_r: f64,
    /// Tire vertical stiffness [N/m]. CHR (411-442 kN/m).
    pub k_tire: f64,
    /// Tire vertical damping [N s/m]. Small structural damping of a truck tire (about 1 %
    /// critical of the wheel hop mode); the thesis's model has none stated.
    pub b_tire: f64,

    // --- Wheels and tires ----------------------------------------------------------
    /// Tire radius, used as rolling and loaded radius [m]. T6.1 (0.55 m; TIR unloaded 0.548 m).
    pub R_t: f64,
    /// Wheel spin inertia per wheel [kg m^2]. CHR wheel 0.62 + tire 6.69 kg m^2.
    pub I_w: f64,
    /// Nominal load FNOMIN [N]. TIR (35 000 N).
    pub FNOMIN: f64,
    /// Nominal load scaling LFZO [-]. TIR (0.5809: effective nominal load 20 330 N).
    pub LFZO: f64,
    /// Lateral shape factor [-]. T7.1 / TIR.
    pub pCy1: f64,
    /// Lateral friction at nominal load [-]. T7.1 / TIR.
    pub pDy1: f64,
    /// Variation of lateral friction with load [-]. T7.1 / TIR.
    pub pDy2: f64,
    /// Lateral curvature at nominal load [-]. T7.1 / TIR.
    pub pEy1: f64,
    /// Variation of lateral curvature with load [-]. T7.1 / TIR.
    pub pEy2: f64,
    /// Maximum cornering stiffness / nominal load [-]. T7.1 / TIR.
    pub pKy1: f64,
    /// Load at which the cornering stiffness peaks / nominal load [-]. T7.1 / TIR.
    pub pKy2: f64,
    /// Horizontal shift of the lateral curve [-]. TIR has 0.0056509; 0 here because the
    /// thesis's model and its bicycle-model derivations assume a symmetric tire, and a
    /// left and a right steer must mirror each other.
    pub pHy1: f64,
    /// Vertical shift of the lateral curve / load [-]. TIR has 0.015216; 0 for symmetry
    /// (see `pHy1`).
    pub pVy1: f64,
    /// Longitudinal shape factor [-]. TIR.
    pub pCx1: f64,
    /// Longitudinal friction at nominal load [-]. TIR.
    pub pDx1: f64,
    /// Variation of longitudinal friction with load [-]. TIR.
    pub pDx2: f64,
    /// Longitudinal curvature at nominal load [-]. TIR.
    pub pEx1: f64,
    /// Variation of longitudinal curvature with load [-]. TIR.
    pub pEx2: f64,
    /// Variation of longitudinal curvature with load squared [-]. TIR.
    pub pEx3: f64,
    /// Longitudinal curvature asymmetry (drive vs brake) [-]. TIR.
    pub pEx4: f64,
    /// Longitudinal slip stiffness / load [-]. TIR.
    pub pKx1: f64,
    /// Variation of slip stiffness with load [-]. TIR.
    pub pKx2: f64,
    /// Exponent of slip stiffness with load [-]. TIR.
    pub pKx3: f64,
    /// Combined slip, Fx: slope factor [-]. TIR.
    pub rBx1: f64,
    /// Combined slip, Fx: variation of slope with kappa [-]. TIR.
    pub rBx2: f64,
    /// Combined slip, Fx: shape factor [-]. TIR.
    pub rCx1: f64,
    /// Combined slip, Fx: curvature [-]. TIR.
    pub rEx1: f64,
    /// Combined slip, Fx: curvature with load [-]. TIR.
    pub rEx2: f64,
    /// Combined slip, Fy: slope factor [-]. TIR.
    pub rBy1: f64,
    /// Combined slip, Fy: variation of slope with alpha [-]. TIR.
    pub rBy2: f64,
    /// Combined slip, Fy: alpha shift of the slope [-]. TIR.
    pub rBy3: f64,
    /// Combined slip, Fy: shape factor [-]. TIR.
    pub rCy1: f64,
    /// Combined slip, Fy: curvature [-]. TIR.
    pub rEy1: f64,
    /// Combined slip, Fy: curvature with load [-]. TIR.
    pub rEy2: f64,
    /// Combined slip, Fy: kappa shift [-]. TIR.
    pub rHy1: f64,
    /// Combined slip, Fy: kappa shift with load [-]. TIR.
    pub rHy2: f64,
    /// Longitudinal relaxation length [m]. Pacejka (Tire and Vehicle Dynamics, ch. 7):
    /// sigma_kappa = C_Fkappa / C_Fx, about 0.3 m for a truck tire at nominal load.
    pub sigma_kappa: f64,
    /// Lateral relaxation length [m]. Pacejka ch. 7: about one tire radius for a truck tire.
    pub sigma_alpha: f64,
    /// Speed below which low-speed slip damping fades in [m/s]. Pacejka sec. 8.2.2 (MF-Tyre
    /// VXLOW about 1 m/s).
    pub v_low: f64,
    /// Low-speed slip damping [N/(m/s)]: damps the tire-spring/wheel mode at standstill,
    /// Pacejka sec. 8.2.2; chosen for about 0.5 damping of that mode.
    pub k_v_low: f64,
    /// Rolling resistance coefficient [-]: 0.015, radial truck tire on paved road
    /// (Gillespie, Fundamentals of Vehicle Dynamics, Fig. 4.4).
    pub f_roll: f64,
    /// Drag area C_d A [m^2]: C_d 0.7 times 3.6 m^2 frontal area of a HMMWV (2.16 m wide,
    /// 1.83 m high).
    pub CdA: f64,
    /// Air density [kg/m^3]. ISA sea level.
    pub rho_air: f64,
    /// Gravity [m/s^2].
    pub g: f64,

    // --- Powertrain (eqs 2.20-2.26) --------------------------------------------------
    /// Engine + flywheel inertia [kg m^2]. 6.5 L V8 diesel, Chrono HMMWV powertrain
    /// data (motor block inertia about 0.5 kg m^2 plus flywheel).
    pub I_engine: f64,
    /// Turbine + transmission inertia seen at the turbine [kg m^2]. CHR order of magnitude.
    pub I_turbine: f64,
    /// Scaling of the full-load engine torque map [-]. 1 = CHR map; a calibration knob of
    /// the acceleration limit (eq. 6.17).
    pub engine_torque_scale: f64,
    /// Torque-converter capacity factor K(w_r) at speed ratios 0, 0.25, 0.5, 0.75, 0.9 and
    /// 1.0 [rad/s / sqrt(N m)] (eq. 2.21; pump torque (w_pump / K)^2). CHR: 15, 15, 15, 16,
    /// 18, 35. CAL: 28, 25.2, 18.3, 16.25, 16.7, 35 (looser at stall, slightly tighter near
    /// coupling), found with the full-throttle upshift speeds by the coordinate search of
    /// `fmu-plant/examples/calib_accel.rs` so that the full-throttle acceleration follows
    /// eq. 6.17 (within 0.25 m/s^2 over 5-25 m/s, band 0.4) with a top speed of 28.9 m/s.
    pub tc_K_0: f64,
    pub tc_K_025: f64,
    pub tc_K_05: f64,
    pub tc_K_075: f64,
    pub tc_K_09: f64,
    pub tc_K_1: f64,
    /// Engine idle speed [rad/s]: 750 rpm (6.5 L diesel).
    pub omega_idle: f64,
    /// Start of the governor fuel cut [rad/s]: 2800 rpm. CAL: puts the governed top speed in third gear near 29 m/s (Fig. 6.1); CHR cuts above about 2700 rpm.
    pub omega_gov_start: f64,
    /// End of the governor fuel cut (no fuel) [rad/s]: 2950 rpm.
    pub omega_gov_end: f64,
    /// Width of the idle fuel controller's linear cut-off band [rad/s]: 100 rpm.
    pub omega_idle_band: f64,
    /// Turbo lag time constant of the fuel path [s]: first-order delay of Sec. 2.2.3;
    /// 0.3 s, typical of a turbo diesel of this size.
    pub tau_turbo: f64,
    /// Engine friction torque at zero speed [N m] (motoring torque model T_f = a + b w).
    pub engine_friction_0: f64,
    /// Engine friction torque per rad/s [N m s]. Motoring torque of about 90 N m at 2500 rpm.
    pub engine_friction_1: f64,
    /// Gear ratios 1..4 [-]. GM 4L80-E.
    pub gear_ratio_1: f64,
    pub gear_ratio_2: f64,
    pub gear_ratio_3: f64,
    pub gear_ratio_4: f64,
    /// Gear efficiency of the transmission [-]. 0.95 typical of a planetary automatic.
    pub gear_efficiency: f64,
    /// Churning loss at the turbine [N m s/rad]: 0.05 N m per rad/s, a few per cent at
    /// highway speed.
    pub churning_loss: f64,
    /// Driveshaft torsional stiffness at the transmission output [N m/rad].
    pub k_shaft: f64,
    /// Driveshaft torsional damping [N m s/rad].
    pub b_shaft: f64,
    /// Differential speed ratio including the geared hubs [-] (eq. 2.25-2.26): GM 2.73 x 1.92.
    pub r_differential: f64,
    /// Differential efficiency [-] (eq. 2.25). 0.95 typical of a hypoid + hub reduction.
    pub e_differential: f64,
    /// Upshift shaft speeds 1->2, 2->3, 3->4 at zero throttle [rad/s] (transmission
    /// output). Equivalent to 4, 8, 12 m/s road speed: w = U / R_t * r_differential.
    pub shift_up_1_lo: f64,
    pub shift_up_2_lo: f64,
    pub shift_up_3_lo: f64,
    /// Upshift shaft speeds at full throttle [rad/s]: 1->2 at 7.7 m/s and 2->3 at 19.4 m/s
    /// road speed (CAL, with the converter curve, see `tc_K_0`); 3->4 above the governed
    /// speed in third (31 m/s), so that full throttle holds third and the top speed is
    /// governor-limited near 29 m/s (Fig. 6.1).
    pub shift_up_1_hi: f64,
    pub shift_up_2_hi: f64,
    pub shift_up_3_hi: f64,
    /// Downshift hysteresis on the shaft speed [rad/s]: 2 m/s road speed equivalent.
    pub shift_hysteresis: f64,
    /// Minimum time between two shifts [s].
    pub shift_min_interval: f64,

    // --- Brake (eqs 2.27-2.28) -------------------------------------------------------
    /// Pedal force at full brake command [N].
    pub brake_pedal_force_max: f64,
    /// Vacuum booster gain [-].
    pub brake_booster_gain: f64,
    /// Master cylinder area [m^2]. GH (4.91e-4 m^2).
    pub brake_mc_area: f64,
    /// Master cylinder preload force [N].
    pub brake_mc_preload: f64,
    /// Master cylinder seal friction [N]. GH (80 N).
    pub brake_seal_friction: f64,
    /// Effective flow coefficient C_q [m^3/(s sqrt(Pa))] (eq. 2.27). GH 1.4 cm^3/(s sqrt(kPa)).
    pub brake_Cq: f64,
    /// Cubic wheel-cylinder pressure P_w(V) = c1 V + c2 V^2 + c3 V^3 [Pa/m^3, Pa/m^6, Pa/m^9]:
    /// 180 kPa/cm^3 linear and 6 kPa/cm^9 cubic, full pressure (7.8 MPa) at 10 cm^3.
    pub brake_pw_c1: f64,
    pub brake_pw_c2: f64,
    pub brake_pw_c3: f64,
    /// Push-out pressure P_po [Pa] (eq. 2.28). GH (10.7 kPa).
    pub brake_P_po: f64,
    /// Brake gain K_b [N m/Pa] per wheel (eq. 2.28). CAL: full pedal (7.8 MPa) gives
    /// 1530 N m per wheel, which reproduces the full-brake deceleration of eq. 6.18
    /// (4.0 m/s^2 at 5 m/s, more at speed with the drag).
    pub brake_K_b: f64,
    /// Pressure-difference regularisation of the square root in eq. 2.27 [Pa]: below it the
    /// flow is linear in the pressure difference, which keeps the ODE Lipschitz at
    /// equilibrium.
    pub brake_dp_reg: f64,
    /// Wheel speed below which the rolling-resistance torque fades linearly to zero [rad/s],
    /// so that it never drives a wheel backwards. (The brake holds a wheel at rest instead:
    /// static friction up to its capacity, `brake::opposing`.)
    pub brake_omega_eps: f64,

    // --- Numerics -------------------------------------------------------------------
    /// Maximum internal integration step [s]: classical RK4 substeps of at most this size
    /// (5 ms: see the stability argument in `plant.rs`).
    pub integrator_step: f64,
}

impl Default for Params {
    fn default() -> Self {
        let m_s = 2251.5;
        let l_v = 3.30;
        let l_f = 1.58;
        let k_f = 59_500.0;
        let k_r = 150_000.0;
        let corner_f = m_s * (l_v - l_f) / (2.0 * l_v);
        let corner_r = m_s * l_f / (2.0 * l_v);
        let rpm = std::f64::consts::PI / 30.0;
        let shaft = |u: f64| u / 0.55 * 2.73 * 1.92;
        Self {
            M_s: m_s,
            M_u: 109.3,
            I_zz: 4110.1,
            I_xx: 1289.0 * m_s / 2098.0,
            I_yy: 3718.0 * m_s / 2098.0,
            L_f: l_f,
            L_v: l_v,
            L_t: 1.52,
            h_CG: 0.99,
            h_rc_f: 0.379,
            h_rc_r: 0.327,
            k_susp_f: k_f,
            k_susp_r: k_r,
            b_susp_f: 2.0 * 0.4 * (k_f * corner_f).sqrt(),
            b_susp_r: 2.0 * 0.4 * (k_r * corner_r).sqrt(),
            k_tire: 420_000.0,
            b_tire: 250.0,
            R_t: 0.55,
            I_w: 0.62 + 6.69,
            FNOMIN: 35_000.0,
            LFZO: 0.5809,
            pCy1: 1.5874,
            pDy1: 0.73957,
            pDy2: -0.075004,
            pEy1: 0.37562,
            pEy2: -0.069325,
            pKy1: -10.289,
            pKy2: 3.3343,
            pHy1: 0.0,
            pVy1: 0.0,
            pCx1: 1.7204,
            pDx1: 0.77751,
            pDx2: -0.24431,
            pEx1: 0.46659,
            pEx2: 0.393,
            pEx3: 0.076024,
            pEx4: 2.65e-6,
            pKx1: 14.848,
            pKx2: -9.8161,
            pKx3: 0.15818,
            rBx1: 11.13,
            rBx2: -12.494,
            rCx1: 0.97505,
            rEx1: -0.37196,
            rEx2: 0.0017379,
            rBy1: 13.271,
            rBy2: 5.2405,
            rBy3: 1.15e-5,
            rCy1: 1.01,
            rEy1: 0.010513,
            rEy2: 5.98e-5,
            rHy1: 0.028005,
            rHy2: -4.88e-5,
            sigma_kappa: 0.3,
            sigma_alpha: 0.55,
            v_low: 1.0,
            k_v_low: 1500.0,
            f_roll: 0.015,
            CdA: 0.7 * 3.6,
            rho_air: 1.225,
            g: 9.81,
            I_engine: 0.8,
            I_turbine: 0.25,
            engine_torque_scale: 1.0,
            tc_K_0: 28.0,
            tc_K_025: 25.2,
            tc_K_05: 18.3,
            tc_K_075: 16.25,
            tc_K_09: 16.7,
            tc_K_1: 35.0,
            omega_idle: 750.0 * rpm,
            omega_gov_start: 2800.0 * rpm,
            omega_gov_end: 2950.0 * rpm,
            omega_idle_band: 100.0 * rpm,
            tau_turbo: 0.3,
            engine_friction_0: 30.0,
            engine_friction_1: 0.23,
            gear_ratio_1: 2.48,
            gear_ratio_2: 1.48,
            gear_ratio_3: 1.00,
            gear_ratio_4: 0.75,
            gear_efficiency: 0.95,
            churning_loss: 0.05,
            k_shaft: 10_000.0,
            b_shaft: 25.0,
            r_differential: 2.73 * 1.92,
            e_differential: 0.95,
            shift_up_1_lo: shaft(4.0),
            shift_up_2_lo: shaft(8.0),
            shift_up_3_lo: shaft(12.0),
            shift_up_1_hi: shaft(7.7),
            shift_up_2_hi: shaft(19.4),
            shift_up_3_hi: shaft(31.0),
            shift_hysteresis: shaft(2.0),
            shift_min_interval: 1.0,
            brake_pedal_force_max: 400.0,
            brake_booster_gain: 10.0,
            brake_mc_area: 4.91e-4,
            brake_mc_preload: 80.0,
            brake_seal_friction: 80.0,
            brake_Cq: 1.4e-6 / 1000f64.sqrt(),
            brake_pw_c1: 180e3 / 1e-6,
            brake_pw_c2: 0.0,
            brake_pw_c3: 6e3 / 1e-18,
            brake_P_po: 10.7e3,
            brake_K_b: 1530.0 / 7.8e6,
            brake_dp_reg: 10e3,
            brake_omega_eps: 0.5,
            integrator_step: 0.005,
        }
    }
}

macro_rules! param_names {
    ($($f:ident),* $(,)?) => {
        impl Params {
            /// The FMI names of every parameter, in declaration order.
            pub const NAMES: &'static [&'static str] = &[$(stringify!($f)),*];
            /// The value of the parameter called `name`.
            pub fn get(&self, name: &str) -> Option<f64> {
                match name { $(stringify!($f) => Some(self.$f),)* _ => None }
            }
            /// A mutable reference to the parameter called `name`.
            pub fn get_mut(&mut self, name: &str) -> Option<&mut f64> {
                match name { $(stringify!($f) => Some(&mut self.$f),)* _ => None }
            }
            /// The parameter at position `i` of [`Params::NAMES`].
            pub fn get_at(&self, i: usize) -> Option<f64> {
                let mut k = 0usize;
                $( if i == k { return Some(self.$f); } k += 1; )*
                let _ = k;
                None
            }
            /// A mutable reference to the parameter at position `i` of [`Params::NAMES`].
            pub fn get_at_mut(&mut self, i: usize) -> Option<&mut f64> {
                let mut k = 0usize;
                $( if i == k { return Some(&mut self.$f); } k += 1; )*
                let _ = k;
                None
            }
            /// All values in [`Params::NAMES`] order (for serialisation).
            pub fn to_vec(&self) -> Vec<f64> { vec![$(self.$f),*] }
            /// Restore from [`Params::to_vec`] output; `None` on a length mismatch.
            pub fn from_slice(v: &[f64]) -> Option<Self> {
                if v.len() != Self::NAMES.len() { return None; }
                let mut it = v.iter().copied();
                Some(Self { $($f: it.next()?),* })
            }
        }
    };
}

param_names!(
    M_s,
    M_u,
    I_zz,
    I_xx,
    I_yy,
    L_f,
    L_v,
    L_t,
    h_CG,
    h_rc_f,
    h_rc_r,
    k_susp_f,
    k_susp_r,
    b_susp_f,
    b_susp_r,
    k_tire,
    b_tire,
    R_t,
    I_w,
    FNOMIN,
    LFZO,
    pCy1,
    pDy1,
    pDy2,
    pEy1,
    pEy2,
    pKy1,
    pKy2,
    pHy1,
    pVy1,
    pCx1,
    pDx1,
    pDx2,
    pEx1,
    pEx2,
    pEx3,
    pEx4,
    pKx1,
    pKx2,
    pKx3,
    rBx1,
    rBx2,
    rCx1,
    rEx1,
    rEx2,
    rBy1,
    rBy2,
    rBy3,
    rCy1,
    rEy1,
    rEy2,
    rHy1,
    rHy2,
    sigma_kappa,
    sigma_alpha,
    v_low,
    k_v_low,
    f_roll,
    CdA,
    rho_air,
    g,
    I_engine,
    I_turbine,
    engine_torque_scale,
    tc_K_0,
    tc_K_025,
    tc_K_05,
    tc_K_075,
    tc_K_09,
    tc_K_1,
    omega_idle,
    omega_gov_start,
    omega_gov_end,
    omega_idle_band,
    tau_turbo,
    engine_friction_0,
    engine_friction_1,
    gear_ratio_1,
    gear_ratio_2,
    gear_ratio_3,
    gear_ratio_4,
    gear_efficiency,
    churning_loss,
    k_shaft,
    b_shaft,
    r_differential,
    e_differential,
    shift_up_1_lo,
    shift_up_2_lo,
    shift_up_3_lo,
    shift_up_1_hi,
    shift_up_2_hi,
    shift_up_3_hi,
    shift_hysteresis,
    shift_min_interval,
    brake_pedal_force_max,
    brake_booster_gain,
    brake_mc_area,
    brake_mc_preload,
    brake_seal_friction,
    brake_Cq,
    brake_pw_c1,
    brake_pw_c2,
    brake_pw_c3,
    brake_P_po,
    brake_K_b,
    brake_dp_reg,
    brake_omega_eps,
    integrator_step,
);

impl Params {
    /// Rear axle to CoG, L_r = L_v - L_f [m].
    pub fn l_r(&self) -> f64 {
        self.L_v - self.L_f
    }
    /// Total mass M_t = M_s + 4 M_u [kg].
    pub fn m_total(&self) -> f64 {
        self.M_s + 4.0 * self.M_u
    }
    /// Gear ratio of gear `n` (1..=4).
    pub fn gear_ratio(&self, n: i32) -> f64 {
        match n {
            1 => self.gear_ratio_1,
            2 => self.gear_ratio_2,
            3 => self.gear_ratio_3,
            _ => self.gear_ratio_4,
        }
    }

    /// Physical plausibility of a parameter set; the message names the offending field.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("M_s", self.M_s),
            ("M_u", self.M_u),
            ("I_zz", self.I_zz),
            ("I_xx", self.I_xx),
            ("I_yy", self.I_yy),
            ("L_f", self.L_f),
            ("L_v", self.L_v),
            ("L_t", self.L_t),
            ("h_CG", self.h_CG),
            ("k_susp_f", self.k_susp_f),
            ("k_susp_r", self.k_susp_r),
            ("k_tire", self.k_tire),
            ("R_t", self.R_t),
            ("I_w", self.I_w),
            ("FNOMIN", self.FNOMIN),
            ("LFZO", self.LFZO),
            ("sigma_kappa", self.sigma_kappa),
            ("sigma_alpha", self.sigma_alpha),
            ("I_engine", self.I_engine),
            ("I_turbine", self.I_turbine),
            ("tau_turbo", self.tau_turbo),
            ("tc_K_0", self.tc_K_0),
            ("tc_K_025", self.tc_K_025),
            ("tc_K_05", self.tc_K_05),
            ("tc_K_075", self.tc_K_075),
            ("tc_K_09", self.tc_K_09),
            ("tc_K_1", self.tc_K_1),
            ("k_shaft", self.k_shaft),
            ("r_differential", self.r_differential),
            ("brake_mc_area", self.brake_mc_area),
            ("brake_Cq", self.brake_Cq),
            ("brake_pw_c1", self.brake_pw_c1),
            ("brake_dp_reg", self.brake_dp_reg),
            ("brake_omega_eps", self.brake_omega_eps),
            ("integrator_step", self.integrator_step),
            ("g", self.g),
            ("v_low", self.v_low),
            ("omega_idle", self.omega_idle),
        ];
        for (n, v) in positive {
            if !(v > 0.0) {
                return Err(format!("parameter {n} must be positive, got {v}"));
            }
        }
        if !(self.L_f < self.L_v) {
            return Err(format!("L_f ({}) must be less than the wheelbase L_v ({})", self.L_f, self.L_v));
        }
        if !(self.omega_gov_end > self.omega_gov_start) {
            return Err("omega_gov_end must exceed omega_gov_start".into());
        }
        if self.integrator_step > 0.01 {
            return Err(format!(
                "integrator_step {} s exceeds the 0.01 s stability limit of the wheel and tire modes",
                self.integrator_step
            ));
        }
        let h_s = self.sprung_cog_height();
        if !(h_s > self.R_t) {
            return Err(format!("h_CG {} m puts the sprung CoG ({h_s:.3} m) below the wheel centres", self.h_CG));
        }
        Ok(())
    }

    /// Height of the sprung CoG above ground at static equilibrium, from
    /// M_t h_CG = M_s h_s + 4 M_u R_loaded [m].
    pub fn sprung_cog_height(&self) -> f64 {
        let fz = self.m_total() * self.g / 4.0;
        let r_loaded = self.R_t - fz / self.k_tire;
        (self.m_total() * self.h_CG - 4.0 * self.M_u * r_loaded) / self.M_s
    }
}
