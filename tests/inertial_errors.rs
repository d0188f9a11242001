//! Bad input to the inertial IMU keys (issue 19): every case is refused with one line naming
//! the key, exit 2. The library cases cover the whole class (each per-axis key: not finite,
//! wrong sign, out of range, wrong length); the binary cases check the exit code and the line.

use sarmoco::scene::{self, ImuGrade, SceneError};

mod support {
    pub mod cli;
}
use support::cli::input_error;

const INERTIAL: &str = "imu.model=inertial";

fn load(sets: &[&str]) -> Result<scene::Scene, SceneError> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    scene::load("paper", &sets)
}

fn refused(sets: &[&str], key: &str, needle: &str) -> SceneError {
    match load(sets) {
        Ok(_) => panic!("{sets:?} was accepted"),
        Err(e) => {
            let text = e.to_string();
            assert!(
                text.contains(key),
                "{sets:?}: the error does not name {key}: {text}"
            );
            assert!(
                text.contains(needle),
                "{sets:?}: the error does not say {needle:?}: {text}"
            );
            assert_eq!(text.lines().count(), 1, "{sets:?}: not one line: {text}");
            e
        }
    }
}

/// (key, signed, bound in the key's units).
const AXIS_KEYS: [(&str, bool, f64); 6] = [
    ("imu.accel_bias_ug", true, 1e5),
    ("imu.accel_scale_factor_ppm", true, 1e5),
    ("imu.accel_vrw_mps_per_rth", false, 100.0),
    ("imu.gyro_bias_deg_per_h", true, 3600.0),
    ("imu.gyro_arw_deg_per_rth", false, 100.0),
    ("imu.initial_attitude_error_deg", true, 5.0),
];

#[test]
fn every_inertial_key_is_checked_per_axis() {
    for (key, signed, bound) in AXIS_KEYS {
        let set = |v: &str| format!("{key}={v}");
        refused(&[INERTIAL, &set("[0.0, 0.0]")], key, "one per axis");
        refused(
            &[INERTIAL, &set("[0.0, 0.0, 0.0, 0.0]")],
            key,
            "one per axis",
        );
        refused(
            &[INERTIAL, &set("[0.0, nan, 0.0]")],
            &format!("{key}[1]"),
            "finite",
        );
        refused(
            &[INERTIAL, &set("[inf, 0.0, 0.0]")],
            &format!("{key}[0]"),
            "finite",
        );
        let over = format!("[0.0, 0.0, {}]", bound * 1.5);
        refused(
            &[INERTIAL, &set(&over)],
            &format!("{key}[2]"),
            "physical value",
        );
        let negative = format!("[0.0, {}, 0.0]", -bound * 0.01);
        if signed {
            load(&[INERTIAL, &set(&negative)]).unwrap_or_else(|e| panic!("{key} {negative}: {e}"));
        } else {
            refused(
                &[INERTIAL, &set(&negative)],
                &format!("{key}[1]"),
                "negative",
            );
        }
        // With the polynomial model the key would do nothing: refused.
        refused(&[&set("[0.0, 0.0, 0.0]")], key, "imu.model = \"inertial\"");
    }
}

#[test]
fn model_and_grade_names_are_checked() {
    refused(&["imu.model=kalman"], "imu.model", "polynomial");
    refused(
        &[INERTIAL, "imu.grade=military"],
        "imu.grade",
        "navigation, tactical or consumer",
    );
    refused(
        &["imu.grade=tactical"],
        "imu.grade",
        "imu.model = \"inertial\"",
    );
}

/// The attitude error must stay a small angle over the flight (the linear model).
#[test]
fn a_large_attitude_drift_is_refused() {
    // 3000 °/h over 30 s is 25° of roll.
    refused(
        &[INERTIAL, "imu.gyro_bias_deg_per_h=[3000.0, 0.0, 0.0]"],
        "imu.gyro_bias_deg_per_h",
        "small",
    );
    refused(
        &[INERTIAL, "imu.gyro_arw_deg_per_rth=[0.0, 90.0, 0.0]"],
        "imu.gyro_arw_deg_per_rth",
        "axis 1",
    );
}

/// A grade is its preset; a key beside it overrides all three axes of that key only.
#[test]
fn keys_override_the_grade() {
    let s = load(&[
        INERTIAL,
        "imu.grade=tactical",
        "imu.gyro_bias_deg_per_h=[2.0, 0.0, 0.0]",
    ])
    .unwrap();
    let e = s.nav.unwrap().imu.inertial.unwrap();
    let tactical = ImuGrade::Tactical.preset().to_si();
    assert_eq!(e.accel_bias_mps2, tactical.accel_bias_mps2);
    assert_eq!(e.gyro_arw_rad_per_sqrt_s, tactical.gyro_arw_rad_per_sqrt_s);
    let two = 2.0_f64.to_radians() / 3600.0;
    assert!(
        (e.gyro_bias_rad_s[0] - two).abs() < 1e-20,
        "{:?}",
        e.gyro_bias_rad_s
    );
    assert_eq!(e.gyro_bias_rad_s[1], 0.0);
    // The example values: 0.01, 1 and 10 °/h.
    for (g, deg_h) in [
        (ImuGrade::Navigation, 0.01),
        (ImuGrade::Tactical, 1.0),
        (ImuGrade::Consumer, 10.0),
    ] {
        assert_eq!(g.preset().gyro_bias_deg_per_h, [deg_h; 3], "{}", g.name());
    }
    // No grade and no keys: an error-free inertial IMU.
    let zero = load(&[INERTIAL])
        .unwrap()
        .nav
        .unwrap()
        .imu
        .inertial
        .unwrap();
    assert_eq!(zero, sarmoco::scene::InertialErrors::ZERO);
}

#[test]
fn the_binary_exits_2_naming_the_key() {
    input_error(
        "inertial-model",
        &["run", "paper", "--set", "imu.model=kalman"],
        &["imu.model", "inertial"],
    );
    input_error(
        "inertial-arw",
        &[
            "run",
            "paper",
            "--set",
            INERTIAL,
            "--set",
            "imu.gyro_arw_deg_per_rth=[-1.0, 0.0, 0.0]",
        ],
        &["imu.gyro_arw_deg_per_rth[0]", "negative"],
    );
    input_error(
        "inertial-grade",
        &["run", "paper", "--set", "imu.grade=tactical"],
        &["imu.grade", "imu.model"],
    );
}

/// `imu+geostar-rts` filters with the inertial error state when `imu.model = "inertial"`
/// (`fusion::inertial_rts`): the strategy is accepted, and a scene without a strategy list
/// runs it by default, as with the polynomial IMU.
#[test]
fn rts_is_accepted_with_the_inertial_imu() {
    let s = scene::load(
        "paper",
        &[
            INERTIAL.to_string(),
            "strategies=[\"imu+geostar-rts\"]".to_string(),
        ],
    )
    .unwrap();
    assert_eq!(s.strategies, ["imu+geostar-rts"]);
    let mut text = include_str!("../scenes/paper.toml").to_string();
    text = text.replace(
        "strategies = [\"none\", \"imu\", \"geostar\", \"imu+geostar\", \"truth\"]\n",
        "",
    );
    let s = scene::from_str(&text, &[INERTIAL.to_string()]).unwrap();
    for name in ["imu+geostar", "imu+geostar-rts"] {
        assert!(
            s.strategies.iter().any(|n| n == name),
            "{name} missing from the default list {:?}",
            s.strategies
        );
    }
}
