//! Bad `[attitude]`, `platform.lever_arm_m` and `fusion.lever_arm_attitude` input (issue 19):
//! every case exits 2 with one line that names the key and the fix, and writes no report.

mod support {
    pub mod cli;
}
use support::cli::input_error;

const ROLL: &str = "attitude.roll";

fn roll(amplitude: &str, frequency: &str) -> String {
    format!("{ROLL}=[{{amplitude_rad = {amplitude}, frequency_hz = {frequency}}}]")
}

#[test]
fn bad_attitude_sinusoids_name_their_key() {
    for (name, set, needles) in [
        ("att-nan", roll("nan", "0.5"), &["attitude.roll[0].amplitude_rad", "finite"][..]),
        ("att-inf-f", roll("0.01", "inf"), &["attitude.roll[0].frequency_hz", "finite"][..]),
        ("att-neg-f", roll("0.01", "-0.5"), &["attitude.roll[0].frequency_hz", "negative"][..]),
        // 0.6 rad = 34.4°, beyond the 30° bound.
        ("att-big", roll("0.6", "0.5"), &["attitude.roll", "30°", "radians"][..]),
        (
            "att-yaw",
            "attitude.yaw=[{amplitude_rad = 0.3, frequency_hz = 0.1}, {amplitude_rad = -0.3, frequency_hz = 0.2}]".into(),
            &["attitude.yaw", "30°"][..],
        ),
        (
            "att-unknown",
            "attitude.roll=[{amplitude_deg = 1, frequency_hz = 0.5}]".into(),
            &["amplitude_deg"][..],
        ),
        ("att-key", "attitude.rol=[]".into(), &["rol"][..]),
    ] {
        input_error(name, &["run", "ideal", "--set", &set], needles);
    }
}

#[test]
fn bad_attitude_turbulence_names_its_key() {
    for (name, set, needles) in [
        (
            "att-tstd",
            "attitude.turbulence_std_rad=[0.0, -0.001, 0.0]",
            &["attitude.turbulence_std_rad[1]", "negative"][..],
        ),
        (
            "att-tcorr",
            "attitude.turbulence_correlation_s=0",
            &["attitude.turbulence_correlation_s", "greater than zero"][..],
        ),
        // 4σ of 0.15 rad is 34°.
        (
            "att-tbig",
            "attitude.turbulence_std_rad=[0.15, 0.0, 0.0]",
            &["attitude.roll", "30°"][..],
        ),
    ] {
        input_error(name, &["run", "ideal", "--set", set], needles);
    }
}

#[test]
fn bad_lever_arms_and_hooks_name_their_key() {
    for (name, set, needles) in [
        (
            "arm-len",
            "platform.lever_arm_m=[0.0, 1.0]",
            &["platform.lever_arm_m", "2 components", "[x, y, z]"][..],
        ),
        (
            "arm-nan",
            "platform.lever_arm_m=[0.0, nan, 0.0]",
            &["platform.lever_arm_m[1]", "finite"][..],
        ),
        (
            "arm-big",
            "platform.lever_arm_m=[0.0, 0.0, -150.0]",
            &["platform.lever_arm_m[2]", "100 m"][..],
        ),
        (
            "arm-hook",
            "fusion.lever_arm_attitude=\"ignore\"",
            &["fusion.lever_arm_attitude", "\"level\""][..],
        ),
    ] {
        input_error(name, &["run", "ideal", "--set", set], needles);
    }
}
