//! Developer aid: the steering limit for a minimum tire load of 500 N from a reversal
//! (0 -> +delta, hold, +delta -> -delta at 10 deg/s, hold) beside the ramp of the
//! characterisation. `liftoff_reversal U ...`
use agv::characterize::manoeuvres::{torque_mode_start, DT};
use agv::control::speed_hold::SpeedHold;
use agv::fmu::Fmu;
use agv::sim::plant::PlantInputs;

fn main() -> anyhow::Result<()> {
    let speeds: Vec<f64> = std::env::args().skip(1).filter_map(|s| s.parse().ok()).collect();
    let fmu = Fmu::open(std::path::Path::new("target/fmu/agv_plant.fmu"))?;
    let rate = 10f64.to_radians();
    for u in speeds {
        let (mut plant, start) = torque_mode_start(&fmu, u)?;
        let mut run = |d: f64| -> anyhow::Result<f64> {
            plant.restore(&start.state)?;
            let mut hold = SpeedHold::torque_mode(u);
            let (t1, t2) = (d / rate + 2.0, d / rate + 2.0 + 2.0 * d / rate);
            let n = ((t2 + 4.0) / DT).ceil() as usize;
            let mut min = f64::INFINITY;
            for k in 0..n {
                let t = k as f64 * DT;
                let s = if t < t1 { (rate * t).min(d) } else { (d - rate * (t - t1)).max(-d) };
                let o = *plant.outputs();
                let o = *plant.step(
                    &PlantInputs { steering_angle: s, drive_torque: hold.update(u, o.u, DT), ..Default::default() },
                    DT,
                )?;
                if t > 0.0 {
                    min = min.min(o.fz.iter().copied().fold(f64::INFINITY, f64::min));
                }
            }
            Ok(min)
        };
        let (mut lo, mut hi) = (0.2f64.to_radians(), 12f64.to_radians());
        while hi - lo > 0.005f64.to_radians() {
            let mid = 0.5 * (lo + hi);
            if run(mid)? >= 500.0 {
                lo = mid
            } else {
                hi = mid
            }
        }
        println!("U {u}: reversal limit {:.3} deg", lo.to_degrees());
    }
    Ok(())
}
