//! # Validating `[attitude]`, `platform.lever_arm_m` and `fusion.lever_arm_attitude`
//!
//! The attitude's sinusoids and turbulence ([`crate::scene::attitude`]), each angle bounded by
//! [`MAX_ATTITUDE_DEG`] (`Σ|A| + 4σ`), the lever arm's three components, and the test hook.

use super::{finite, non_negative, positive};
use crate::scene::attitude::MAX_ATTITUDE_DEG;
use crate::scene::raw::*;
use crate::scene::{AngleSinusoid, AngleTurbulence, AttitudeModel, LeverArmAttitude, SceneError};

/// The longest lever arm accepted, m: larger than any aircraft, so a bigger one is a unit slip.
pub const MAX_LEVER_ARM_M: f64 = 100.0;

fn sinusoids(key: &str, list: &[RawAngleSinusoid]) -> Result<Vec<AngleSinusoid>, SceneError> {
    list.iter()
        .enumerate()
        .map(|(i, s)| {
            Ok(AngleSinusoid {
                amplitude_rad: finite(&format!("{key}[{i}].amplitude_rad"), s.amplitude_rad)?,
                frequency_hz: non_negative(&format!("{key}[{i}].frequency_hz"), s.frequency_hz)?,
                phase_rad: finite(&format!("{key}[{i}].phase_rad"), s.phase_rad)?,
            })
        })
        .collect()
}

pub(super) fn validate_attitude(raw: Option<&RawAttitude>) -> Result<AttitudeModel, SceneError> {
    let Some(a) = raw else {
        return Ok(AttitudeModel::default());
    };
    // Checked even without turbulence: a key that is set is a key that is read.
    let corr = positive(
        "attitude.turbulence_correlation_s",
        a.turbulence_correlation_s.unwrap_or(1.0),
    )?;
    let mut turbulence = [None, None, None];
    if let Some(std) = a.turbulence_std_rad {
        for (axis, s) in std.iter().enumerate() {
            let s = non_negative(&format!("attitude.turbulence_std_rad[{axis}]"), *s)?;
            if s > 0.0 {
                turbulence[axis] = Some(AngleTurbulence {
                    std_rad: s,
                    correlation_s: corr,
                });
            }
        }
    }
    let model = AttitudeModel {
        roll: sinusoids("attitude.roll", &a.roll)?,
        pitch: sinusoids("attitude.pitch", &a.pitch)?,
        yaw: sinusoids("attitude.yaw", &a.yaw)?,
        turbulence,
    };
    let max_rad = MAX_ATTITUDE_DEG.to_radians();
    for (axis, bound) in ["roll", "pitch", "yaw"].iter().zip(model.axis_bounds_rad()) {
        if bound >= max_rad {
            return Err(SceneError::new(
                format!("attitude.{axis}"),
                format!(
                    "reaches {:.2}° (Σ|amplitude_rad| + 4 turbulence_std_rad = {bound:.4} rad), \
                     not below {MAX_ATTITUDE_DEG}°: a SAR leg flies level, give amplitudes in \
                     radians (1° = 0.01745 rad)",
                    bound.to_degrees()
                ),
            ));
        }
    }
    Ok(model)
}

pub(super) fn validate_lever_arm(raw: Option<&[f64]>) -> Result<[f64; 3], SceneError> {
    let Some(arm) = raw else {
        return Ok([0.0; 3]);
    };
    if arm.len() != 3 {
        return Err(SceneError::new(
            "platform.lever_arm_m",
            format!(
                "has {} components: give [x, y, z] in metres in the body frame (x forward, y \
                 toward the scene, z up), e.g. [0.0, 0.0, -1.0]",
                arm.len()
            ),
        ));
    }
    let mut out = [0.0; 3];
    for (i, c) in arm.iter().enumerate() {
        let key = format!("platform.lever_arm_m[{i}]");
        out[i] = finite(&key, *c)?;
        if c.abs() > MAX_LEVER_ARM_M {
            return Err(SceneError::new(
                key,
                format!(
                    "is {c} m: beyond ±{MAX_LEVER_ARM_M} m, longer than any aircraft; give the \
                     APC's offset from the IMU in metres"
                ),
            ));
        }
    }
    Ok(out)
}

pub(super) fn validate_lever_arm_attitude(
    raw: Option<&str>,
) -> Result<LeverArmAttitude, SceneError> {
    match raw.unwrap_or("estimated") {
        "estimated" => Ok(LeverArmAttitude::Estimated),
        "level" => Ok(LeverArmAttitude::Level),
        other => Err(SceneError::new(
            "fusion.lever_arm_attitude",
            format!(
                "is {other:?}: use \"estimated\" (each strategy's own attitude, the default) or \
                 \"level\" (the test hook: ignore the attitude)"
            ),
        )),
    }
}
