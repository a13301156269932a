//! Uncertain plants of Ch. 7 (issue 22, item 1): a parameter set reaches the plant FMU
//! through its FMI parameters, and the plant's static wheel loads and load-transfer
//! coefficients under a set are checked against what `ParamSet::prediction_params` derives.

use agv::characterize::fit::slope_through_origin;
use agv::control::speed_hold::SpeedHold;
use agv::fmu::Fmu;
use agv::models::VehicleParams;
use agv::robust::{params::FMI_NAMES, thesis_worst_case, ParamSet, TABLE_7_1};
use agv::sim::plant::{PlantConfig, PlantFmu, PlantInputs};
use std::path::PathBuf;

const DT: f64 = 0.01;

fn plant_fmu() -> Fmu {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    assert!(p.is_file(), "{} is missing: build it with scripts/build-fmu.sh (the test script does this)", p.display());
    Fmu::open(&p).unwrap()
}

fn start(fmu: &Fmu, set: &ParamSet, cfg: PlantConfig) -> PlantFmu {
    PlantFmu::start(fmu, "robust", &PlantConfig { params: set.fmi_params(), ..cfg }).unwrap()
}

/// The wheel loads after 1 s at rest (torque mode, no input), fl, fr, rl, rr.
fn loads_at_rest(fmu: &Fmu, set: &ParamSet) -> [f64; 4] {
    let mut p = start(fmu, set, PlantConfig::default());
    for _ in 0..100 {
        p.step(&PlantInputs::default(), DT).unwrap();
    }
    p.outputs().fz
}

#[test]
fn a_parameter_set_reaches_the_plant_fmu() {
    let fmu = plant_fmu();
    // The nominal plant's defaults are Table 7.1's values.
    let mut p = start(&fmu, &ParamSet::NOMINAL, PlantConfig::default());
    for (name, u) in FMI_NAMES.iter().zip(&TABLE_7_1) {
        let v = p.get_real(name).unwrap();
        assert!((v - u.nominal).abs() <= 1e-12 * u.nominal.abs(), "{name}: default {v}, Table 7.1 {}", u.nominal);
    }
    for name in ["S1", "S2", "S6"] {
        let set = thesis_worst_case(name).unwrap();
        let mut p = start(&fmu, &set, PlantConfig { initial_speed: 10.0, ..Default::default() });
        for (((n, want), f), u) in set.fmi_params().iter().zip(set.factors).zip(&TABLE_7_1) {
            let v = p.get_real(n).unwrap();
            assert_eq!(v, *want, "{name}: {n} read back");
            assert!((v - f * u.nominal).abs() <= 1e-12 * u.nominal.abs() && f != 1.0, "{name}: {n} = {v}");
        }
        // The plant runs with them.
        for _ in 0..50 {
            p.step(&PlantInputs::default(), DT).unwrap();
        }
        assert!(p.outputs().u > 9.0 && p.outputs().fz.iter().all(|f| *f > 0.0), "{name}: {:?}", p.outputs());
    }
}

#[test]
fn static_wheel_loads_under_s2_against_the_prediction_model() {
    let fmu = plant_fmu();
    let nominal = VehicleParams::default();
    for name in ["S0", "S2"] {
        let set = thesis_worst_case(name).unwrap();
        let p = set.prediction_params(&nominal);
        let fz = loads_at_rest(&fmu, &set);
        let (front, rear) = (fz[0] + fz[1], fz[2] + fz[3]);
        let (mt, lv) = (p.sprung_mass + 4.0 * p.unsprung_mass, p.wheelbase());
        // Left and right alike at rest, and the axles carry the whole weight M_t g.
        assert!((fz[0] - fz[1]).abs() < 1.0 && (fz[2] - fz[3]).abs() < 1.0, "{name}: {fz:?}");
        assert!((front + rear - mt * p.g).abs() < 1e-6 * mt * p.g, "{name}: {front} + {rear} against {}", mt * p.g);
        // The plant's L_f places the whole vehicle's CoG, so its statics are M_t g L_r / L_v.
        assert!((front - mt * p.g * p.lr / lv).abs() < 1.0, "{name}: front {front}");
        // Eq. (2.43) puts the sprung mass at L_f instead: it differs by 2 M_u g (L_r - L_f) / L_v.
        let gap = 2.0 * p.unsprung_mass * p.g * (p.lr - p.lf) / lv;
        assert!((p.fz_f0() + gap - front).abs() < 1.0, "{name}: model {} + {gap} against the plant {front}", p.fz_f0());
        assert!((p.fz_r0() - gap - rear).abs() < 1.0, "{name}: model {} - {gap} against the plant {rear}", p.fz_r0());
        println!(
            "{name}: plant F_zf0 {front:.0} N, F_zr0 {rear:.0} N; prediction model (2.43)-(2.44) {:.0} / {:.0} N (gap {gap:.0} N, {:.1} %)",
            p.fz_f0(),
            p.fz_r0(),
            100.0 * gap / front
        );
    }
}

/// The load-transfer fit of the characterisation (Figs. 6.3-6.4) on a plant with `set`:
/// constant-pedal straight runs for K_zx and sinusoidal steering with slowly varying speed
/// for K_zyf, K_zyr, each a line through the origin.
fn refit(fmu: &Fmu, set: &ParamSet) -> [f64; 3] {
    let fz0 = loads_at_rest(fmu, set);
    let fzf0 = fz0[0] + fz0[1];
    let (mut ax, mut dfx) = (Vec::new(), Vec::new());
    let mut keep = |o: &agv::sim::plant::PlantOutputs, k: usize| {
        if k.is_multiple_of(10) && o.a_x.abs() > 0.05 && o.u > 2.0 {
            ax.push(o.a_x);
            dfx.push(fzf0 - o.fz[0] - o.fz[1]);
        }
    };
    let powertrain = |u0| PlantConfig { use_powertrain: true, initial_speed: u0, ..Default::default() };
    for level in [0.5, 1.0] {
        let mut p = start(fmu, set, powertrain(0.0));
        for k in 0..2000 {
            keep(p.step(&PlantInputs { throttle: level, ..Default::default() }, DT).unwrap(), k);
        }
        let mut p = start(fmu, set, powertrain(25.0));
        let mut k = 0;
        while p.outputs().u > 2.0 && k < 100_000 {
            keep(p.step(&PlantInputs { brake: level, ..Default::default() }, DT).unwrap(), k);
            k += 1;
        }
    }
    let k_zx = slope_through_origin(&ax, &dfx).unwrap();
    let mut p = start(fmu, set, powertrain(12.0));
    // The characterisation steers 2 deg; S2's light rear lifts its inner wheel at that
    // amplitude, where a line through the origin no longer describes the transfer, so the
    // re-fits steer 1 deg and check that every wheel stays above F_z,threshold.
    let (mut ay, mut dyf, mut dyr) = (Vec::new(), Vec::new(), Vec::new());
    let mut min_fz = f64::INFINITY;
    for k in 0..6000 {
        let t = k as f64 * DT;
        let (throttle, brake) = SpeedHold::pedals(0.35 + 0.45 * (2.0 * std::f64::consts::PI * t / 40.0).sin());
        let steering_angle = 1f64.to_radians() * (2.0 * std::f64::consts::PI * 0.25 * t).sin();
        let o = *p.step(&PlantInputs { steering_angle, throttle, brake, drive_torque: 0.0 }, DT).unwrap();
        ay.push(o.a_y);
        dyf.push(0.5 * (o.fz[1] - o.fz[0]));
        dyr.push(0.5 * (o.fz[3] - o.fz[2]));
        min_fz = o.fz.iter().copied().fold(min_fz, f64::min);
    }
    assert!(min_fz >= 1000.0, "a wheel load fell to {min_fz} N in the lateral re-fit run");
    [k_zx, slope_through_origin(&ay, &dyf).unwrap(), slope_through_origin(&ay, &dyr).unwrap()]
}

#[test]
fn load_transfer_refits_scale_with_mt_hcg_as_the_prediction_model_assumes() {
    let fmu = plant_fmu();
    let k0 = refit(&fmu, &ParamSet::NOMINAL);
    println!("S0 re-fit: K_zx {:.0}, K_zyf {:.0}, K_zyr {:.0}", k0[0], k0[1], k0[2]);
    for name in ["S1", "S2"] {
        let set = thesis_worst_case(name).unwrap();
        let f = set.factors;
        // prediction_params: every K times (M_t h_CG) / (M_t h_CG)_nominal.
        let mt = |ms: f64, mu: f64| 2251.5 * ms + 4.0 * 109.3 * mu;
        let assumed = mt(f[0], f[1]) * f[4] / mt(1.0, 1.0);
        let k = refit(&fmu, &set);
        let ratio = [k[0] / k0[0], k[1] / k0[1], k[2] / k0[2]];
        println!(
            "{name} re-fit: K_zx {:.0}, K_zyf {:.0}, K_zyr {:.0}; ratios to S0 {:.3} / {:.3} / {:.3}, assumed {assumed:.3}",
            k[0], k[1], k[2], ratio[0], ratio[1], ratio[2]
        );
        // K_zx = M_t h_CG / L_v (2.45) holds on the plant; the lateral sum follows M_t h_CG.
        assert!((ratio[0] / assumed - 1.0).abs() < 0.1, "{name}: K_zx ratio {} against {assumed}", ratio[0]);
        let sum = (k[1] + k[2]) / (k0[1] + k0[2]);
        assert!((sum / assumed - 1.0).abs() < 0.1, "{name}: K_zyf + K_zyr ratio {sum} against {assumed}");
    }
}
