//! The characterisation of the plant FMU (issue 3): a reduced run inside the thesis's
//! bands, the committed limits file equal to a fresh full characterisation, and a clear
//! error for an FMU that lacks a required variable.

use agv::characterize::{self, Limits, Settings};
use agv::fmu::Fmu;
use std::io::{Read, Write};
use std::path::PathBuf;

fn plant_fmu() -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    assert!(p.is_file(), "{} is missing: build it with scripts/build-fmu.sh (the test script does this)", p.display());
    p
}

#[test]
fn reduced_characterisation_is_inside_every_band() {
    let fmu = Fmu::open(&plant_fmu()).unwrap();
    let ch = characterize::run(&fmu, &Settings::quick(), "agv characterize --quick", &|_, _| {}).unwrap();
    println!("{}", characterize::checks_markdown(&ch.checks));
    assert!(ch.checks.len() >= 14);
    for c in &ch.checks {
        assert!(c.inside, "outside the band: {} (thesis {}, ours {}, band {})", c.figure, c.thesis, c.ours, c.band);
    }
    // The outputs are written: limits, CSVs, figures, report.
    let dir = tempfile::tempdir().unwrap();
    let files = characterize::write_outputs(&ch, dir.path()).unwrap();
    for name in
        ["limits.toml", "liftoff_map.csv", "fig5_1_min_tire_load.svg", "fig6_5_load_prediction.svg", "report.md"]
    {
        assert!(files.iter().any(|f| f.ends_with(name)), "{name} not written");
    }
    let back = Limits::read(&dir.path().join("limits.toml")).unwrap();
    assert_eq!(back, ch.limits);
}

#[test]
fn committed_limits_equal_a_fresh_characterisation() {
    let fmu = Fmu::open(&plant_fmu()).unwrap();
    let ch = characterize::run(&fmu, &Settings::full(), "agv characterize", &|_, _| {}).unwrap();
    let committed = Limits::default_hmmwv();
    let fresh = &ch.limits;
    assert_eq!(
        committed.source, fresh.source,
        "regenerate with: agv characterize --write-limits controller/limits/hmmwv.toml"
    );
    let close = |a: &[f64], b: &[f64], what: &str| {
        assert_eq!(a.len(), b.len(), "{what}");
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= 1e-9 * (1.0 + y.abs()), "{what}: committed {x} vs fresh {y}; regenerate with: agv characterize --write-limits controller/limits/hmmwv.toml");
        }
    };
    close(&committed.steering_limit.speeds, &fresh.steering_limit.speeds, "speeds");
    close(&committed.steering_limit.delta_max_deg, &fresh.steering_limit.delta_max_deg, "delta_max");
    let pedal = |l: &Limits| l.steering_limit.pedal_delta_max_deg.clone().expect("a pedal-mode steering limit");
    close(&pedal(&committed), &pedal(fresh), "delta_max in pedal mode");
    close(&committed.acceleration.a_max_coeffs, &fresh.acceleration.a_max_coeffs, "a_max");
    close(&committed.acceleration.a_min_coeffs, &fresh.acceleration.a_min_coeffs, "a_min");
    close(&[committed.acceleration.top_speed], &[fresh.acceleration.top_speed], "top speed");
    let lt = |l: &Limits| {
        vec![
            l.load_transfer.fz_f0,
            l.load_transfer.fz_r0,
            l.load_transfer.k_zx,
            l.load_transfer.k_zyf,
            l.load_transfer.k_zyr,
        ]
    };
    close(&lt(&committed), &lt(fresh), "load transfer");
    close(&committed.prediction.t_min, &fresh.prediction.t_min, "t_min");
    assert!(ch.checks.iter().all(|c| c.inside), "{}", characterize::checks_markdown(&ch.checks));
}

/// The pedal-mode steering limit: the PI speed controller into the powertrain holds the speed
/// in the turn less tightly than the wheel-torque hold, so the truck lifts a wheel at a smaller
/// angle at every speed; a pedal-mode run takes that table, a torque-mode run the other.
#[test]
fn the_pedal_mode_steering_limit_is_below_the_torque_mode_one_and_pedal_runs_use_it() {
    use agv::sim::closed_loop::LowLevel;
    let l = Limits::default_hmmwv();
    let pedal = l.steering_limit.pedal_delta_max_deg.clone().expect("the committed file has the pedal table");
    for ((u, t), p) in l.steering_limit.speeds.iter().zip(&l.steering_limit.delta_max_deg).zip(&pedal) {
        assert!(p < t && *p > 0.8 * t, "{u} m/s: pedal {p} deg, torque {t} deg");
    }
    assert_eq!(l.for_low_level(LowLevel::Torque).delta_max(20.0), l.delta_max(20.0));
    let p20 = l.for_low_level(LowLevel::Pedal).delta_max(20.0).to_degrees();
    assert!((p20 - pedal[4]).abs() < 1e-9 && l.steering_limit.speeds[4] == 20.0, "{p20}");
}

#[test]
fn an_fmu_without_a_required_variable_is_refused_by_name() {
    // Copy the plant FMU with the output Fz_rr renamed in its model description.
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("renamed.fmu");
    let mut src = zip::ZipArchive::new(std::fs::File::open(plant_fmu()).unwrap()).unwrap();
    let mut dst = zip::ZipWriter::new(std::fs::File::create(&bad).unwrap());
    for i in 0..src.len() {
        let mut entry = src.by_index(i).unwrap();
        let name = entry.name().unwrap().to_string();
        let mut data = Vec::new();
        entry.read_to_end(&mut data).unwrap();
        if name == "modelDescription.xml" {
            data = String::from_utf8(data).unwrap().replace("name=\"Fz_rr\"", "name=\"Fz_rear_right\"").into_bytes();
        }
        dst.start_file(name, zip::write::SimpleFileOptions::default()).unwrap();
        dst.write_all(&data).unwrap();
    }
    dst.finish().unwrap();
    let fmu = Fmu::open(&bad).unwrap();
    let err = characterize::run(&fmu, &Settings::quick(), "test", &|_, _| {}).unwrap_err();
    let msg = format!("{err:#}");
    assert!(msg.contains("lacks the required variable 'Fz_rr'"), "{msg}");
}
