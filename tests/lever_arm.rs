//! Lever arm under attitude (issue 19): the `ideal` geometry with a 1° roll sinusoid at
//! 0.5 Hz and a 1 m vertical lever arm (`platform.lever_arm_m = [0, 0, −1]`: the APC 1 m
//! below the IMU), which moves the true APC across track by `L sin φ(t)` and up by
//! `L (1 − cos φ)` (`scene::attitude`). The IMU is perfect (no position error), so the only
//! navigation error a strategy can make is in how it turns the lever arm.
//!
//! - `imu` with the test hook `fusion.lever_arm_attitude = "level"` ignores the attitude: its
//!   APC is off by `−(R − I) L`, a cross-track sinusoid of 17.45 mm amplitude. Its LOS RMS at
//!   the reference range is `L φ₀ sin θ / √2` (θ the off-nadir angle), and each target loses
//!   the peak level that the residual phase along its aperture predicts
//!   (`quality::moco_residual`), within 0.5 dB.
//! - `truth` (and `imu` turning the arm with the IMU's attitude) stay at theory: IRW within
//!   2 %, PSLR within 0.5 dB.
//!
//! Each test prints its measured and predicted figures.

use sarmoco::pipeline::RunResult;
use sarmoco::scene::{self, Scene};

mod support {
    pub mod runs;
}
use support::runs::{assert_deviations_within, focused_deviations, run, targets};

const ROLL_RAD: f64 = 0.017453292519943295;
const ARM_M: f64 = 1.0;

/// `ideal` with a perfect IMU, GEOSTAR and altimeter, the roll and the lever arm.
fn lever_arm_scene(extra: &[&str]) -> Scene {
    let mut set: Vec<String> = [
        "imu.rate_hz=50",
        "imu.random_std_m=0",
        "geostar.rate_hz=5",
        "geostar.variance_m2=10",
        "altimeter.rate_hz=5",
        "altimeter.std_m=1",
        "processing.moco=\"second\"",
        "platform.lever_arm_m=[0.0, 0.0, -1.0]",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    set.push(format!(
        "attitude.roll=[{{amplitude_rad = {ROLL_RAD}, frequency_hz = 0.5}}]"
    ));
    set.extend(extra.iter().map(|s| s.to_string()));
    scene::load("ideal", &set).expect("the lever-arm scene validates")
}

fn outcome<'a>(r: &'a RunResult, name: &str) -> &'a sarmoco::pipeline::StrategyOutcome {
    r.strategies.iter().find(|s| s.name == name).unwrap()
}

#[test]
fn ignoring_the_attitude_loses_the_peak_the_lever_arm_residual_predicts() {
    let scene = lever_arm_scene(&["fusion.lever_arm_attitude=\"level\""]);
    let r = run(&scene, &["imu", "truth"]);
    // The LOS error at the reference range: the cross-track offset L sin φ(t) seen at
    // off-nadir angle θ, sin θ = y/r, RMS over whole cycles L φ₀ sin θ / √2 (the vertical
    // term L(1 − cos φ) ≈ 0.15 mm and the small-angle remainder are below 0.1 %).
    let r_ref = scene.swath.reference_range_m();
    let h = scene.platform.altitude_m;
    let sin_theta = (r_ref * r_ref - h * h).sqrt() / r_ref;
    let predicted_los_m = ARM_M * ROLL_RAD.sin() * sin_theta / 2f64.sqrt();
    let imu = outcome(&r, "imu");
    let a = imu.attitude_error.expect("the scene has [attitude]");
    eprintln!(
        "imu (attitude ignored): roll RMS error {:.4} mrad (φ₀/√2 = {:.4}), lever arm's LOS \
         RMS {:.3} mm, predicted L φ₀ sin θ / √2 = {:.3} mm; navigation LOS RMS {:.3} mm",
        1e3 * a.rms_rad[0],
        1e3 * ROLL_RAD / 2f64.sqrt(),
        1e3 * a.lever_arm_los_rms_m,
        1e3 * predicted_los_m,
        1e3 * imu.nav_rms.los
    );
    assert!(
        (a.lever_arm_los_rms_m / predicted_los_m - 1.0).abs() < 0.01,
        "lever arm LOS RMS {} m, predicted {predicted_los_m} m",
        a.lever_arm_los_rms_m
    );
    assert!(
        (a.rms_rad[0] / (ROLL_RAD / 2f64.sqrt()) - 1.0).abs() < 0.01,
        "roll RMS error {} rad, expected {} rad",
        a.rms_rad[0],
        ROLL_RAD / 2f64.sqrt()
    );
    for q in targets(&r, "imu") {
        let measured = q.peak_loss_db.expect("a measured peak loss");
        let predicted = q.predicted_peak_loss_db.expect("a predicted peak loss");
        let psi = q.predicted_moco_residual_rad.expect("a residual");
        eprintln!(
            "imu (attitude ignored) {}: peak loss {measured:.3} dB, predicted {predicted:.3} dB \
             from the residual (RMS {:.2} rad, peak {:.2} rad)",
            q.name, psi.rms, psi.peak
        );
        // A loss the test can see: several dB, not a rounding of a focused target.
        assert!(
            predicted > 3.0,
            "{}: predicted loss only {predicted} dB",
            q.name
        );
        assert!(
            (measured - predicted).abs() < 0.5,
            "{}: peak loss {measured} dB, predicted {predicted} dB",
            q.name
        );
    }
    assert_at_theory(&r, "truth");
}

/// Every target of `strategy` within 2 % of theory's IRW and 0.5 dB of its PSLR.
fn assert_at_theory(r: &RunResult, strategy: &str) {
    for q in targets(r, strategy) {
        let label = format!("{strategy} {}", q.name);
        let ([irw_rg, irw_az], [pslr_rg, pslr_az]) = focused_deviations(&label, q, &r.theory);
        eprintln!(
            "{label}: IRW rg {:+.3} % az {:+.3} % of theory, PSLR rg {pslr_rg:+.3} dB az \
             {pslr_az:+.3} dB from theory, peak loss {:.3} dB",
            100.0 * irw_rg,
            100.0 * irw_az,
            q.peak_loss_db.unwrap()
        );
        assert_deviations_within(&label, ([irw_rg, irw_az], [pslr_rg, pslr_az]), 0.02, 0.5);
    }
}

#[test]
fn turning_the_arm_with_the_imu_attitude_focuses_at_theory() {
    let scene = lever_arm_scene(&[]);
    let r = run(&scene, &["imu"]);
    let imu = outcome(&r, "imu");
    let a = imu.attitude_error.expect("the scene has [attitude]");
    // The polynomial IMU reports the true attitude; only the cubic interpolation from 50 Hz
    // to the pulses remains: (2π·0.5 Hz · 20 ms)⁴/384 ≈ 1.0e-7 of φ₀ (spline error bound).
    eprintln!(
        "imu (IMU attitude): roll RMS error {:.3e} rad, lever arm's LOS RMS {:.3e} m",
        a.rms_rad[0], a.lever_arm_los_rms_m
    );
    assert!(
        a.rms_rad[0] < 1e-7 * ROLL_RAD,
        "roll RMS error {} rad",
        a.rms_rad[0]
    );
    assert_at_theory(&r, "imu");
}

#[test]
fn without_attitude_the_lever_arm_moves_nothing() {
    // The arm alone, level flight: the APC is the reference point, bit for bit.
    let with_arm = scene::load("ideal", &["platform.lever_arm_m=[0.3, -2.0, 1.5]".into()]).unwrap();
    let plain = scene::load("ideal", &[]).unwrap();
    let (_, _, a) = sarmoco::pipeline::true_motion(&with_arm).unwrap();
    let (_, _, b) = sarmoco::pipeline::true_motion(&plain).unwrap();
    assert_eq!(a, b, "a lever arm without attitude moved the true APC");
    assert_eq!(with_arm.motion_bound_m(), plain.motion_bound_m());
}
