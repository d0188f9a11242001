//! # Navigation error of a track against the truth
//!
//! RMS per axis and of the line-of-sight error at the reference range (MODEL.md §6): what
//! reports and sweeps print as `nav_rms_error_m`. Scoring only; no estimate reads it.

use super::FusionError;
use crate::trajectory::Track;

/// RMS navigation errors of a track against the truth at the same times, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavRms {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    /// RMS of the exact LOS error `|P̂ − T| − |P − T|` to a broadside ground target at the
    /// reference range (MODEL.md §6).
    pub los: f64,
}

/// RMS of `estimate − truth` per axis, and of the LOS error at `r_ref_m` for the broadside
/// target `T = (v t, sqrt(r_ref² − H²), 0)` (MODEL.md §6).
///
/// Takes `speed_mps` as well as the brief's arguments because `T` follows the nominal track.
pub fn nav_rms(
    estimate: &Track,
    truth: &Track,
    r_ref_m: f64,
    speed_mps: f64,
    altitude_m: f64,
) -> Result<NavRms, FusionError> {
    let n = estimate.position_m.len();
    if n != truth.position_m.len() || n != truth.t_s.len() {
        return Err(FusionError::TrackMismatch {
            n_est: n,
            n_truth: truth.position_m.len(),
        });
    }
    if n == 0 {
        return Err(FusionError::NoSamples {
            what: "estimated track",
        });
    }
    if r_ref_m.is_nan() || r_ref_m <= altitude_m.abs() {
        return Err(FusionError::RangeBelowAltitude {
            r_ref_m,
            altitude_m,
        });
    }
    let ground_y_m = (r_ref_m * r_ref_m - altitude_m * altitude_m).sqrt();
    let mut ss = [0.0; 4];
    for i in 0..n {
        let (e, p) = (estimate.position_m[i], truth.position_m[i]);
        let target = [speed_mps * truth.t_s[i], ground_y_m, 0.0];
        let dist = |q: [f64; 3]| {
            ((q[0] - target[0]).powi(2) + (q[1] - target[1]).powi(2) + (q[2] - target[2]).powi(2))
                .sqrt()
        };
        for axis in 0..3 {
            ss[axis] += (e[axis] - p[axis]).powi(2);
        }
        ss[3] += (dist(e) - dist(p)).powi(2);
    }
    let rms = |s: f64| (s / n as f64).sqrt();
    Ok(NavRms {
        x: rms(ss[0]),
        y: rms(ss[1]),
        z: rms(ss[2]),
        los: rms(ss[3]),
    })
}

/// A strategy's attitude error against the truth and what it does through the lever arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeError {
    /// RMS of the estimated minus the true roll, pitch and yaw over the track's samples, rad.
    pub rms_rad: [f64; 3],
    /// RMS of the LOS error at the reference range that the lever arm alone contributes, m:
    /// [`nav_rms`]'s LOS of the track against itself with the true lever-arm offset
    /// `(R − I) L` in place of the strategy's `(R̂ − I) L` (the pulses of the flight).
    pub lever_arm_los_rms_m: f64,
}

/// [`AttitudeError`] of an estimate whose track carries `(R̂ − I) L` for its attitude
/// `estimate_rad`, against the true attitude `truth_rad` at the same samples.
pub fn attitude_error(
    estimate: &Track,
    estimate_rad: &[[f64; 3]],
    truth_rad: &[[f64; 3]],
    lever_arm_m: [f64; 3],
    r_ref_m: f64,
    speed_mps: f64,
    altitude_m: f64,
) -> Result<AttitudeError, FusionError> {
    use crate::trajectory::attitude::lever_arm_offset_m;
    let n = estimate.position_m.len();
    if estimate_rad.len() != n || truth_rad.len() != n {
        return Err(FusionError::TrackMismatch {
            n_est: estimate_rad.len(),
            n_truth: truth_rad.len(),
        });
    }
    let mut ss = [0.0; 3];
    let mut with_true_arm = estimate.clone();
    for i in 0..n {
        for (axis, s) in ss.iter_mut().enumerate() {
            *s += (estimate_rad[i][axis] - truth_rad[i][axis]).powi(2);
        }
        let (e, t) = (
            lever_arm_offset_m(estimate_rad[i], lever_arm_m),
            lever_arm_offset_m(truth_rad[i], lever_arm_m),
        );
        let p = &mut with_true_arm.position_m[i];
        *p = std::array::from_fn(|a| p[a] - e[a] + t[a]);
    }
    let los = nav_rms(estimate, &with_true_arm, r_ref_m, speed_mps, altitude_m)?.los;
    Ok(AttitudeError {
        rms_rad: ss.map(|s| (s / n.max(1) as f64).sqrt()),
        lever_arm_los_rms_m: los,
    })
}
