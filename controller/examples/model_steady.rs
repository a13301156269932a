//! Developer aid: steady-state yaw rate of the 2-DoF MPC model at constant steering.
//! `model_steady U0 DELTA_DEG`
use agv::models::ConstantSpeed2Dof;
fn main() {
    let a: Vec<f64> = std::env::args().skip(1).filter_map(|s| s.parse().ok()).collect();
    let (u0, d) = (a.first().copied().unwrap_or(25.0), a.get(1).copied().unwrap_or(2.25).to_radians());
    let x = ConstantSpeed2Dof::new(u0).steady_turn(d);
    println!("U0 {u0} delta {:.3} deg: r {:.5} rad/s, a_y {:.3} m/s^2, V {:.4}", d.to_degrees(), x[4], x[4] * u0, x[3]);
}
