//! Problems with known solutions and thesis-style vehicle problems, shared by the tests, the
//! CasADi cross-check and the benchmark.

use super::formulations::{region_rows, vertex_mean, ConstantSpeedOcp, Target, VariableSpeedOcp};
use super::{Guess, Ocp, OcpModel, Phase};
use crate::models::{c, Scalar};
use serde::{Deserialize, Serialize};

/// x'' = u with optional running cost w u^2 / 2, Mayer cost w_t T_p, and fixed final-state
/// components as events.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DoubleIntegrator {
    pub w_u: f64,
    pub w_time: f64,
    pub final_state: Vec<Option<f64>>,
}

impl DoubleIntegrator {
    fn fixed(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.final_state.iter().enumerate().filter_map(|(i, v)| v.map(|v| (i, v)))
    }
}

impl OcpModel for DoubleIntegrator {
    fn nx(&self) -> usize {
        2
    }
    fn nu(&self) -> usize {
        1
    }
    fn n_event(&self) -> usize {
        self.fixed().count()
    }
    fn dynamics<S: Scalar>(&self, x: &[S], u: &[S], _p: &[f64], dx: &mut [S]) {
        dx[0] = x[1];
        dx[1] = u[0];
    }
    fn lagrange<S: Scalar>(&self, _x: &[S], u: &[S], _p: &[f64]) -> S {
        u[0] * u[0] * (0.5 * self.w_u)
    }
    fn mayer<S: Scalar>(&self, _x0: &[S], _xf: &[S], tp: S) -> S {
        tp * self.w_time
    }
    fn events<S: Scalar>(&self, _x0: &[S], xf: &[S], _tp: S, e: &mut [S]) {
        for (k, (i, _)) in self.fixed().enumerate() {
            e[k] = xf[i] + c::<S>(0.0);
        }
    }
    fn event_bounds(&self, lo: &mut [f64], hi: &mut [f64]) {
        for (k, (_, v)) in self.fixed().enumerate() {
            lo[k] = v;
            hi[k] = v;
        }
    }
}

/// An OCP with its initial guess and, where known, the analytic optimum.
#[derive(Clone, Debug)]
pub struct Problem<M> {
    pub name: String,
    pub ocp: Ocp<M>,
    pub guess: Guess,
    /// Analytic optimal objective, if known.
    pub objective: Option<f64>,
}

/// Bryson-Denham (Bryson & Ho, Sec. 3.11) with l = 1/9: x(0) = 0, v(0) = 1, x(1) = 0,
/// v(1) = -1, x <= l, min 1/2 int u^2: J* = 4 / (9 l) = 4. The guess is all zeros.
pub fn bryson_denham(intervals: usize, degree: usize) -> Problem<DoubleIntegrator> {
    let l = 1.0 / 9.0;
    let model = DoubleIntegrator { w_u: 1.0, w_time: 0.0, final_state: vec![Some(0.0), Some(-1.0)] };
    let phase = Phase::new(2, 1, degree)
        .mesh(intervals, degree)
        .state_bounds(vec![f64::NEG_INFINITY, f64::NEG_INFINITY], vec![l, f64::INFINITY])
        .duration(1.0, 1.0);
    let ocp = Ocp::new(model, vec![phase]).initial_state(&[0.0, 1.0]).horizon(1.0, 1.0);
    let guess = Guess::StraightLine { from: vec![0.0, 0.0], to: vec![0.0, 0.0], u: vec![0.0], durations: vec![1.0] };
    Problem { name: "bryson_denham".into(), ocp, guess, objective: Some(4.0 / (9.0 * l)) }
}

/// Bryson-Denham as three phases with free durations and the known arc structure:
/// unconstrained, on the constraint (x = l, v = 0), unconstrained; total fixed at 1. Each arc
/// is a cubic, so the LGR solution is exact: T^1 = 3l, T^2 = 1 - 6l, T^3 = 3l (all 1/3).
pub fn bryson_denham_three_phase(degree: usize) -> Problem<DoubleIntegrator> {
    let l = 1.0 / 9.0;
    let mut p = bryson_denham(1, degree);
    let ph = p.ocp.phases[0].clone().duration(0.05, 0.9);
    let arc = ph.clone().state_bounds(vec![l, 0.0], vec![l, 0.0]);
    p.ocp.phases = vec![ph.clone(), arc, ph];
    p.guess =
        Guess::StraightLine { from: vec![0.0, 0.0], to: vec![0.0, 0.0], u: vec![0.0], durations: vec![0.2, 0.5, 0.3] };
    p.name = "bryson_denham_3phase".into();
    p
}

/// Minimum-time double integrator from (1, 0) to (0, 0) with |u| <= 1: bang-bang, switch at
/// t = 1, T* = 2. Guess: T = 5, states zero.
pub fn min_time_double_integrator(intervals: usize, degree: usize) -> Problem<DoubleIntegrator> {
    let model = DoubleIntegrator { w_u: 0.0, w_time: 1.0, final_state: vec![Some(0.0), Some(0.0)] };
    let phase =
        Phase::new(2, 1, degree).mesh(intervals, degree).control_bounds(vec![-1.0], vec![1.0]).duration(0.1, 10.0);
    let ocp = Ocp::new(model, vec![phase]).initial_state(&[1.0, 0.0]).horizon(0.1, 10.0);
    let guess = Guess::StraightLine { from: vec![1.0, 0.0], to: vec![0.0, 0.0], u: vec![0.0], durations: vec![5.0] };
    Problem { name: "min_time_double_integrator".into(), ocp, guess, objective: Some(2.0) }
}

/// The same as two phases with free durations (T^1 = T^2 = 1 in the continuous problem). Only
/// the nodes bound u, so the transcribed optimum is slightly below T* = 2 (transcription error).
pub fn min_time_two_phase(degree: usize) -> Problem<DoubleIntegrator> {
    let mut p = min_time_double_integrator(1, degree);
    let ph = p.ocp.phases[0].clone().duration(0.05, 10.0);
    p.ocp.phases = vec![ph.clone(), ph];
    p.guess = Guess::StraightLine { from: vec![1.0, 0.0], to: vec![0.0, 0.0], u: vec![0.0], durations: vec![3.0, 0.5] };
    p.name = "min_time_2phase".into();
    p
}

/// Infeasible: from rest, reach x = 10 within T <= 2 with |u| <= 1 (at most 2 reachable).
pub fn infeasible_double_integrator() -> Problem<DoubleIntegrator> {
    let model = DoubleIntegrator { w_u: 0.0, w_time: 1.0, final_state: vec![Some(10.0), None] };
    let phase = Phase::new(2, 1, 10).control_bounds(vec![-1.0], vec![1.0]).duration(0.1, 2.0);
    let ocp = Ocp::new(model, vec![phase]).initial_state(&[0.0, 0.0]).horizon(0.1, 2.0);
    let guess = Guess::StraightLine { from: vec![0.0, 0.0], to: vec![10.0, 0.0], u: vec![0.0], durations: vec![1.0] };
    Problem { name: "infeasible".into(), ocp, guess, objective: None }
}

/// The Ch. 5 test corridor: three convex regions (counter-clockwise vertices) bending left.
pub fn ch5_regions() -> Vec<Vec<(f64, f64)>> {
    vec![
        vec![(-1.0, -4.0), (40.0, -4.0), (40.0, 4.0), (-1.0, 4.0)],
        vec![(30.0, -4.0), (70.0, 2.0), (70.0, 10.0), (30.0, 4.0)],
        vec![(60.0, 0.0), (115.0, 0.0), (115.0, 14.0), (60.0, 14.0)],
    ]
}

/// Ch. 5 constant-speed 2-DoF problem at 20 m/s over [`ch5_regions`], target (150, 8) out of
/// range, T_p in [3, 5] s (T_p,max = R_LIDAR / U_0 with R_LIDAR = 100 m, Table 5.2).
pub fn ch5_three_region(intervals: usize, degree: usize) -> Problem<ConstantSpeedOcp> {
    let u0 = 20.0;
    let target = Target { x: 150.0, y: 8.0, heading: None, in_range: false, sigma: 1.0 };
    let model = ConstantSpeedOcp::new(u0, target, (0.0, 0.0));
    let (xl, xh) = model.state_bounds(crate::characterize::Limits::hmmwv().delta_max(u0));
    let (ul, uh) = model.control_bounds();
    let regions = ch5_regions();
    let phases = regions
        .iter()
        .map(|r| {
            Phase::new(6, 1, degree)
                .mesh(intervals, degree)
                .params(region_rows(r))
                .state_bounds(xl.clone(), xh.clone())
                .control_bounds(ul.clone(), uh.clone())
                .duration(0.05, 5.0)
        })
        .collect();
    let x0 = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let ocp = Ocp::new(model, phases).initial_state(&x0).horizon(3.0, 5.0);
    let way: Vec<(f64, f64)> = regions.iter().skip(1).map(|r| vertex_mean(r)).chain([(100.0, 7.0)]).collect();
    let guess = ocp.model.polyline_guess(&x0, &way, vec![5.0 / 3.0; 3]);
    Problem { name: "ch5_2dof_3region".into(), ocp, guess, objective: None }
}

/// The Ch. 6 test corridor: four convex regions (counter-clockwise vertices).
pub fn ch6_regions() -> Vec<Vec<(f64, f64)>> {
    vec![
        vec![(-1.0, -5.0), (30.0, -5.0), (30.0, 5.0), (-1.0, 5.0)],
        vec![(25.0, -5.0), (55.0, -12.0), (55.0, 0.0), (25.0, 5.0)],
        vec![(50.0, -14.0), (80.0, -14.0), (80.0, -2.0), (50.0, -2.0)],
        vec![(75.0, -12.0), (110.0, -6.0), (110.0, 6.0), (75.0, 0.0)],
    ]
}

/// Ch. 6 variable-speed 3-DoF problem from 15 m/s over [`ch6_regions`], target (200, 0) out
/// of range, end of the plan 95-100 m from the start (6.32), U(T_p) <= 20 m/s (6.31),
/// T_p in [100/29, 100/5] s (6.10).
pub fn ch6_four_region(intervals: usize, degree: usize) -> Problem<VariableSpeedOcp> {
    let target = Target { x: 200.0, y: 0.0, heading: None, in_range: false, sigma: 1.0 };
    let mut model = VariableSpeedOcp::new(target, (0.0, 0.0));
    model.u_threshold = 20.0;
    let (xl, xh) = model.state_bounds();
    let (ul, uh) = model.control_bounds();
    let regions = ch6_regions();
    let phases = regions
        .iter()
        .map(|r| {
            Phase::new(8, 2, degree)
                .mesh(intervals, degree)
                .params(VariableSpeedOcp::phase_params(1000.0, &region_rows(r)))
                .state_bounds(xl.clone(), xh.clone())
                .control_bounds(ul.clone(), uh.clone())
                .duration(0.05, 20.0)
        })
        .collect();
    let x0 = [0.0, 0.0, 0.0, 15.0, 0.0, 0.0, 0.0, 0.0];
    let ocp = Ocp::new(model, phases).initial_state(&x0).horizon(100.0 / 29.0, 20.0);
    let way: Vec<(f64, f64)> = regions.iter().skip(1).map(|r| vertex_mean(r)).chain([(97.0, -3.0)]).collect();
    let guess = ocp.model.polyline_guess(&x0, &way, vec![100.0 / 15.0 / 4.0; 4]);
    Problem { name: "ch6_3dof_4region".into(), ocp, guess, objective: None }
}
