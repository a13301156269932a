//! The OCPs of Ch. 7 (MPC0-MPC4): the variable-speed OCP of Ch. 6 with the steering
//! acceleration eta_f as the control (7.1)-(7.4), and, for the double-worst-case formulations,
//! a second set of lateral and yaw states (7.5)-(7.12).
//!
//! States: [x, y, psi, U, V, omega_z, delta_f, a_x, gamma_f] (9, MPC0-MPC2), and for MPC3/MPC4
//! also [V_load, omega_z,load] (11); the first eight mean what they mean in the Ch. 6 model,
//! with V, omega_z those of the trajectory set p_traj. Controls: [eta_f, J_x].
//!
//! Path constraints: the rear wheel loads of the load set >= the floor (7.16)-(7.21), the
//! acceleration limits (6.15), for MPC4 the rear wheel loads of the trajectory set >= the floor
//! (7.22)-(7.27), then the region rows (6.19) on the trajectory set's position (7.13)-(7.15).

use super::formulations::{line_term, region, VariableSpeedOcp};
use super::OcpModel;
use crate::models::bicycle::RearLoads;
use crate::models::{Scalar, VariableSpeed3Dof};
use serde::{Deserialize, Serialize};

/// Which of the Ch. 7 formulations an OCP is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum RobustKind {
    /// The nominal parameters everywhere (Sec. 7.5.1).
    Mpc0,
    /// The "stiffest"-trajectory worst case S1 everywhere.
    Mpc1,
    /// The smallest-load worst case S2 everywhere.
    Mpc2,
    /// Double worst case: S1 for the position, heading and cost, S2 for the wheel loads
    /// (7.1)-(7.21).
    Mpc3,
    /// MPC3 with the wheel-load constraints also on the S1 set (7.22)-(7.27).
    Mpc4,
}

impl RobustKind {
    pub const ALL: [RobustKind; 5] = [Self::Mpc0, Self::Mpc1, Self::Mpc2, Self::Mpc3, Self::Mpc4];

    pub fn name(self) -> &'static str {
        match self {
            Self::Mpc0 => "mpc0",
            Self::Mpc1 => "mpc1",
            Self::Mpc2 => "mpc2",
            Self::Mpc3 => "mpc3",
            Self::Mpc4 => "mpc4",
        }
    }

    /// Whether the formulation carries the second (load) set of lateral and yaw states.
    pub fn double(self) -> bool {
        matches!(self, Self::Mpc3 | Self::Mpc4)
    }
}

/// A Ch. 7 OCP: the Ch. 6 OCP's target, weights, events and Mayer term (`base`, whose
/// `vehicle` is the trajectory set), the load set's model for MPC3/MPC4, and the steering
/// acceleration's weight.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobustOcp {
    pub base: VariableSpeedOcp,
    pub kind: RobustKind,
    /// The prediction model with p_load (MPC3, MPC4); `None` for MPC0-MPC2.
    pub load: Option<VariableSpeed3Dof>,
    /// Weight of eta_f^2 inside the w_cf bracket of (6.33) [1/(rad/s^2)^2]. The thesis gives
    /// none (docs/robustness.md).
    pub w_eta: f64,
}

/// Number of states of the single-set formulations (Table 7.5: 9).
pub const NX_SINGLE: usize = 9;
/// Number of states of the double-worst-case formulations (9 + 2).
pub const NX_DOUBLE: usize = 11;

/// A phase's parameters: [floor of (7.16)-(7.17), floor of (7.22)-(7.23) (MPC4), A_1, B_1,
/// C_1, ...], the floors in kN ([`RobustOcp::phase_params`]).
pub const PARAMS_BEFORE_ROWS: usize = 2;

/// The wheel-load rows and the acceleration limits before the region rows.
fn n_model_rows(kind: RobustKind) -> usize {
    if kind == RobustKind::Mpc4 {
        6
    } else {
        4
    }
}

impl RobustOcp {
    /// The phase parameters: the rear-load floors [N] of the constrained set and of the
    /// trajectory set (MPC4), then the region's rows.
    pub fn phase_params(floor_load: f64, floor_traj: f64, rows: &[f64]) -> Vec<f64> {
        let mut p = vec![floor_load * 1e-3, floor_traj * 1e-3];
        p.extend_from_slice(rows);
        p
    }

    /// The load set's Ch. 6 state [x, y, psi, U, V_load, omega_z,load, delta_f, a_x].
    fn load_state<S: Scalar>(x: &[S]) -> [S; 8] {
        [x[0], x[1], x[2], x[3], x[9], x[10], x[6], x[7]]
    }

    /// Dynamics into `dx` and the rear loads of the trajectory set and of the load set
    /// (the same for MPC0-MPC2).
    fn evaluate<S: Scalar>(&self, x: &[S], u: &[S], dx: &mut [S]) -> (RearLoads<S>, Option<RearLoads<S>>) {
        let v = &self.base.vehicle;
        let p = &v.params;
        let (psi, uu, vt, rt, ax, gamma) = (x[2], x[3], x[4], x[5], x[7], x[8]);
        let ft = v.forces(x);
        let (s, co) = psi.sin_cos();
        let lat = vt + rt * p.lf;
        dx[0] = uu * co - lat * s; // (7.14)
        dx[1] = uu * s + lat * co; // (7.15)
        dx[2] = rt; // (7.13)
        dx[3] = ax; // (7.1)
        dx[4] = (ft.fyf + ft.fyr) / p.mass - uu * rt; // (7.5)
        dx[5] = (ft.fyf * p.lf - ft.fyr * p.lr) / p.izz; // (7.6)
        dx[6] = gamma; // (7.3)
        dx[7] = u[1]; // (7.2)
        dx[8] = u[0]; // (7.4)
        let traj = v.rear_loads_from(x, &ft);
        let load = self.load.as_ref().map(|lv| {
            let pl = &lv.params;
            let xl = Self::load_state(x);
            let fl = lv.forces(&xl);
            let rl = x[10];
            dx[9] = (fl.fyf + fl.fyr) / pl.mass - uu * rl; // (7.9)
            dx[10] = (fl.fyf * pl.lf - fl.fyr * pl.lr) / pl.izz; // (7.10)
            lv.rear_loads_from(&xl, &fl) // (7.18)-(7.21)
        });
        (traj, load)
    }

    /// The least rear load [N] at the state `x` of the trajectory set and of the set
    /// (7.16)-(7.17) constrains (the same for MPC0-MPC2).
    pub fn start_loads(&self, x: &[f64]) -> (f64, f64) {
        let mut dx = vec![0.0; self.nx()];
        let (traj, load) = self.evaluate(x, &[0.0, 0.0], &mut dx);
        let l = Self::constrained(&traj, &load);
        (traj.rl.min(traj.rr), l.rl.min(l.rr))
    }

    /// The rear loads that (7.16)-(7.17) constrain: the load set's, or the only set's.
    fn constrained<'a, S>(traj: &'a RearLoads<S>, load: &'a Option<RearLoads<S>>) -> &'a RearLoads<S> {
        load.as_ref().unwrap_or(traj)
    }

    fn path_from<S: Scalar>(&self, x: &[S], p: &[f64], traj: &RearLoads<S>, load: &Option<RearLoads<S>>, g: &mut [S]) {
        let l = Self::constrained(traj, load);
        g[0] = l.rl * 1e-3; // (7.16)-(7.17), in kN
        g[1] = l.rr * 1e-3;
        let pv = &self.base.vehicle.params;
        g[2] = x[7] - pv.ax_max(x[3]); // (6.15)
        g[3] = pv.ax_min(x[3]) - x[7];
        let mut k = 4;
        if self.kind == RobustKind::Mpc4 {
            g[4] = traj.rl * 1e-3; // (7.22)-(7.23)
            g[5] = traj.rr * 1e-3;
            k = 6;
        }
        region(x[0], x[1], &p[PARAMS_BEFORE_ROWS..], &mut g[k..]); // (6.19) on the trajectory set's position
    }

    fn lagrange_from<S: Scalar>(&self, x: &[S], u: &[S], traj: &RearLoads<S>, load: &Option<RearLoads<S>>) -> S {
        let b = &self.base;
        // The soft term of (6.33)-(6.34) (with the 1 + tanh reading of the Ch. 6 model) on the
        // loads the constraints see: the load set (MPC3), both sets (MPC4).
        let soft = |l: &RearLoads<S>| ((l.rl - b.fz_a) / (-b.fz_b)).tanh() + ((l.rr - b.fz_a) / (-b.fz_b)).tanh() + 2.0;
        let constrained = soft(Self::constrained(traj, load));
        let soft_sum = if self.kind == RobustKind::Mpc4 { constrained + soft(traj) } else { constrained };
        let cf = x[6] * x[6] * b.w_delta + x[8] * x[8] * b.w_gamma + u[1] * u[1] * b.w_j + u[0] * u[0] * self.w_eta;
        line_term(&b.target, x[0], x[1]) * b.w_dt + soft_sum * b.w_fz + cf * b.w_cf
    }
}

impl OcpModel for RobustOcp {
    fn nx(&self) -> usize {
        if self.kind.double() {
            NX_DOUBLE
        } else {
            NX_SINGLE
        }
    }
    fn nu(&self) -> usize {
        2
    }
    fn n_path(&self, p: &[f64]) -> usize {
        n_model_rows(self.kind) + p.len().saturating_sub(PARAMS_BEFORE_ROWS) / 3
    }
    fn n_event(&self) -> usize {
        self.base.n_event()
    }
    fn dynamics<S: Scalar>(&self, x: &[S], u: &[S], _p: &[f64], dx: &mut [S]) {
        self.evaluate(x, u, dx);
    }
    fn path<S: Scalar>(&self, x: &[S], u: &[S], p: &[f64], g: &mut [S]) {
        let mut dx = vec![S::from(0.0); self.nx()];
        let (traj, load) = self.evaluate(x, u, &mut dx);
        self.path_from(x, p, &traj, &load, g);
    }
    fn path_bounds(&self, p: &[f64], lo: &mut [f64], hi: &mut [f64]) {
        lo.fill(f64::NEG_INFINITY);
        hi.fill(0.0);
        let floor = |k: usize| p.get(k).copied().unwrap_or(self.base.fz_threshold * 1e-3);
        let mut rows = vec![(0, floor(0)), (1, floor(0))];
        if self.kind == RobustKind::Mpc4 {
            rows.extend([(4, floor(1)), (5, floor(1))]);
        }
        for (k, f) in rows {
            lo[k] = f;
            hi[k] = f64::INFINITY;
        }
    }
    fn lagrange<S: Scalar>(&self, x: &[S], u: &[S], _p: &[f64]) -> S {
        let mut dx = vec![S::from(0.0); self.nx()];
        let (traj, load) = self.evaluate(x, u, &mut dx);
        self.lagrange_from(x, u, &traj, &load)
    }
    fn node<S: Scalar>(&self, x: &[S], u: &[S], p: &[f64], dx: &mut [S], g: &mut [S]) -> S {
        let (traj, load) = self.evaluate(x, u, dx);
        self.path_from(x, p, &traj, &load, g);
        self.lagrange_from(x, u, &traj, &load)
    }
    fn mayer<S: Scalar>(&self, x0: &[S], xf: &[S], tp: S) -> S {
        self.base.mayer(x0, xf, tp)
    }
    fn events<S: Scalar>(&self, x0: &[S], xf: &[S], tp: S, e: &mut [S]) {
        self.base.events(x0, xf, tp, e)
    }
    fn event_bounds(&self, lo: &mut [f64], hi: &mut [f64]) {
        self.base.event_bounds(lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nlp::Nlp;
    use crate::ocp::formulations::Target;
    use crate::ocp::{Ocp, Phase, Transcription};
    use crate::robust::thesis_worst_case;

    fn model(kind: RobustKind) -> RobustOcp {
        let target =
            Target { x: 0.0, y: 500.0, heading: Some(std::f64::consts::FRAC_PI_2), in_range: false, sigma: 2.5 };
        let base = VariableSpeedOcp::new(target, (0.0, 0.0));
        let mut load = base.vehicle.clone();
        load.params = thesis_worst_case("S2").unwrap().prediction_params(&load.params);
        RobustOcp { base, kind, load: kind.double().then_some(load), w_eta: 0.01 }
    }

    /// A state in a left turn, braking: [x, y, psi, U, V, r, delta, a_x, gamma, (V_l, r_l)].
    fn state(kind: RobustKind) -> Vec<f64> {
        let mut x = vec![1.0, 2.0, 1.5, 18.0, 0.3, 0.12, 0.03, -1.5, 0.01];
        if kind.double() {
            x.extend([0.25, 0.13]);
        }
        x
    }

    #[test]
    fn the_single_set_model_is_the_chapter_6_model_with_the_steering_rate_as_a_state() {
        let m = model(RobustKind::Mpc0);
        let x = state(RobustKind::Mpc0);
        let (eta, jerk) = (0.2, 0.7);
        let mut dx = vec![0.0; 9];
        m.dynamics(&x, &[eta, jerk], &[], &mut dx);
        let mut dx6 = vec![0.0; 8];
        m.base.vehicle.dynamics(&x[..8], &[x[8], jerk], &mut dx6); // gamma as the Ch. 6 control
        assert_eq!(&dx[..8], &dx6[..]);
        assert_eq!(dx[8], eta); // (7.4)
    }

    #[test]
    fn the_double_set_model_runs_the_load_set_on_its_own_lateral_states() {
        let m = model(RobustKind::Mpc3);
        let x = state(RobustKind::Mpc3);
        let mut dx = vec![0.0; 11];
        m.dynamics(&x, &[0.0, 0.0], &[], &mut dx);
        // The trajectory set's derivatives are MPC0's at the same state.
        let m0 = model(RobustKind::Mpc0);
        let mut dx0 = vec![0.0; 9];
        m0.dynamics(&x[..9], &[0.0, 0.0], &[], &mut dx0);
        assert_eq!(&dx[..9], &dx0[..]);
        // The load set's are the Ch. 6 model's with p_load at [.., U, V_l, r_l, delta, a_x].
        let lv = m.load.as_ref().unwrap();
        let xl = [x[0], x[1], x[2], x[3], x[9], x[10], x[6], x[7]];
        let mut dxl = vec![0.0; 8];
        lv.dynamics(&xl, &[0.0, 0.0], &mut dxl);
        assert!((dx[9] - dxl[4]).abs() < 1e-12 && (dx[10] - dxl[5]).abs() < 1e-12);
        // (7.16)-(7.17) see the load set's rear loads, (7.22)-(7.23) the trajectory set's.
        let rows = [0.0, 1.0, -1.0, 50.0]; // y <= 50 with the floors first
        let p = RobustOcp::phase_params(1000.0, 1200.0, &rows[1..]);
        let m4 = model(RobustKind::Mpc4);
        let mut g = vec![0.0; m4.n_path(&p)];
        m4.path(&x, &[0.0, 0.0], &p, &mut g);
        let l = lv.rear_loads(&xl);
        let t = m4.base.vehicle.rear_loads(&x[..8]);
        assert!((g[0] - l.rl * 1e-3).abs() < 1e-12 && (g[1] - l.rr * 1e-3).abs() < 1e-12);
        assert!((g[4] - t.rl * 1e-3).abs() < 1e-12 && (g[5] - t.rr * 1e-3).abs() < 1e-12);
        assert!((l.rl - t.rl).abs() > 10.0, "the two sets predict different loads");
        let (mut lo, mut hi) = (vec![0.0; g.len()], vec![0.0; g.len()]);
        m4.path_bounds(&p, &mut lo, &mut hi);
        assert_eq!((lo[0], lo[1], lo[4], lo[5]), (1.0, 1.0, 1.2, 1.2));
        assert!(lo[2].is_infinite() && hi[6] == 0.0);
    }

    /// Variables, equality and inequality rows of the transcribed NLP of `kind` over `n_ph`
    /// phases of `n_no` collocation points each.
    fn sizes(kind: RobustKind, n_ph: usize, n_no: usize, constrain_end: bool) -> (usize, usize, usize) {
        let m = model(kind);
        let nx = m.nx();
        let rows = vec![0.0, 1.0, 50.0 + n_ph as f64, 1.0, 0.0, 20.0]; // y <= .., x <= 20
        let phases: Vec<Phase> = (0..n_ph)
            .map(|_| {
                Phase::new(nx, 2, n_no)
                    .params(RobustOcp::phase_params(1000.0, 1000.0, &rows))
                    .duration(0.05, 20.0)
                    .constrain_end(constrain_end)
            })
            .collect();
        let mut x0 = state(kind);
        x0[0] = 0.0;
        let ocp = Ocp::new(m, phases).initial_state(&x0).horizon(1.0, 20.0);
        let tr = Transcription::new(ocp).unwrap();
        let (mut lo, mut hi) = (vec![0.0; tr.m()], vec![0.0; tr.m()]);
        tr.con_bounds(&mut lo, &mut hi);
        let eq = lo.iter().zip(&hi).filter(|(l, h)| l == h).count();
        (tr.n(), eq, tr.m() - eq)
    }

    #[test]
    fn nlp_sizes_grow_from_mpc0_to_mpc3_and_mpc4_as_table_7_5_counts() {
        for (n_ph, n_no) in [(1, 5), (3, 10)] {
            let (v0, e0, i0) = sizes(RobustKind::Mpc0, n_ph, n_no, false);
            let (v1, e1, i1) = sizes(RobustKind::Mpc1, n_ph, n_no, false);
            let (v3, e3, i3) = sizes(RobustKind::Mpc3, n_ph, n_no, false);
            let (v4, e4, i4) = sizes(RobustKind::Mpc4, n_ph, n_no, false);
            // MPC0/1/2: 9 states at N_no + 1 points and 2 controls at N_no points per phase,
            // with one duration per phase where Table 7.5 counts 3 (docs/robustness.md).
            assert_eq!(v0, n_ph * (9 * (n_no + 1) + 2 * n_no + 3) - 2 * n_ph);
            assert_eq!((v1, e1, i1), (v0, e0, i0), "MPC1 only changes parameter values");
            // MPC3: + 2 N_ph (N_no + 1) variables, + 2 N_ph N_no defects (and our continuity
            // rows of the two states at the N_ph - 1 phase boundaries), no inequality.
            assert_eq!(v3 - v0, 2 * n_ph * (n_no + 1));
            assert_eq!(e3 - e0, 2 * n_ph * n_no + 2 * (n_ph - 1));
            assert_eq!(i3, i0);
            // MPC4: MPC3 + sum over the phases of 2 N_no load rows.
            assert_eq!((v4, e4), (v3, e3));
            assert_eq!(i4 - i3, 2 * n_ph * n_no);
            // With the path constraints also at each phase's end point, two more per phase.
            let (_, _, i3e) = sizes(RobustKind::Mpc3, n_ph, n_no, true);
            let (_, _, i4e) = sizes(RobustKind::Mpc4, n_ph, n_no, true);
            assert_eq!(i4e - i3e, 2 * n_ph * (n_no + 1));
        }
    }
}
