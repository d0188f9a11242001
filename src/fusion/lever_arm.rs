//! # From the reference point to the APC: each strategy's attitude turns the lever arm
//!
//! Every fusion estimates the navigation reference point (the IMU), carried shifted by the
//! lever arm `+L` (the APC at zero attitude, [`crate::scene::attitude`]). The APC a strategy
//! believes is that point plus `(R̂ − I) L`, with `R̂` the rotation of the strategy's own
//! attitude estimate ([`crate::trajectory::attitude::lever_arm_offset_m`]):
//!
//! | strategy | attitude |
//! |---|---|
//! | `imu`, `imu+geostar`, `imu+geostar-rts` | the IMU's (`NavLog::imu_attitude_rad`: the truth turned by the inertial model's `δψ`; the true attitude with the polynomial model, which has no attitude error) |
//! | `none`, `geostar` | zero: no attitude sensor, so the arm is taken unrotated (level flight) |
//! | `truth` | the true attitude (the pipeline hands it the true APC track) |
//!
//! With `fusion.lever_arm_attitude = "level"` (the test hook) every strategy but `truth` takes
//! zero. The IMU's attitude is cubic-interpolated to the pulse times, axis by axis, as its
//! positions are (MODEL.md §4, "Interpolation"). Without `[attitude]` nothing is added and
//! no attitude is reported: the track is the fusion's, bit for bit.

use super::{EstimatedTrack, FusionError, interp};
use crate::scene::{LeverArmAttitude, Navigation};
use crate::sensors::NavLog;
use crate::trajectory::attitude::lever_arm_offset_m;

/// The attitude `strategy` believes at `t_s` (module table), or `None` when the log has no
/// attitude (no `[attitude]`).
pub fn strategy_attitude(
    strategy: Navigation,
    nav: Option<&NavLog>,
    t_s: &[f64],
    mode: LeverArmAttitude,
) -> Result<Option<Vec<[f64; 3]>>, FusionError> {
    let Some(att) = nav.and_then(|n| n.imu_attitude_rad.as_ref().map(|a| (n, a))) else {
        return Ok(None);
    };
    let from_imu = matches!(
        strategy,
        Navigation::Imu | Navigation::ImuGeostar | Navigation::ImuGeostarRts
    );
    if !from_imu || mode == LeverArmAttitude::Level {
        return Ok(Some(vec![[0.0; 3]; t_s.len()]));
    }
    let (log, angles) = att;
    let axes: Vec<Vec<f64>> = (0..3)
        .map(|a| {
            let y: Vec<f64> = angles.iter().map(|v| v[a]).collect();
            interp("IMU attitude", &log.imu.t_s, &y, t_s)
        })
        .collect::<Result<_, _>>()?;
    Ok(Some(
        (0..t_s.len())
            .map(|i| [axes[0][i], axes[1][i], axes[2][i]])
            .collect(),
    ))
}

/// Turns the estimate's reference-point track into its APC track with `attitude_rad` (one
/// attitude per track sample) and records the attitude in the estimate. A zero attitude adds
/// exactly nothing.
pub fn apply(estimate: &mut EstimatedTrack, attitude_rad: Vec<[f64; 3]>, lever_arm_m: [f64; 3]) {
    for (p, &a) in estimate.track.position_m.iter_mut().zip(&attitude_rad) {
        if a != [0.0; 3] {
            let o = lever_arm_offset_m(a, lever_arm_m);
            *p = [p[0] + o[0], p[1] + o[1], p[2] + o[2]];
        }
    }
    estimate.attitude_rad = Some(attitude_rad);
}
