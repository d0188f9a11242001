//! # The true motion and its checks, and navigation scored against it
//!
//! The true trajectory drawn from the scene (MODEL.md §4), the motion bound that the swath
//! and the beam window rely on, and the navigation errors that the report gives (scoring,
//! never read by a strategy).

use super::*;
use crate::trajectory::attitude::TrueAttitude;

/// GEOSTAR's fixes scored against the truth, for the report (no strategy reads it).
pub fn geostar_summary(
    scene: &Scene,
    nav: Option<&NavLog>,
    truth: &TrueTrajectory,
) -> Option<sensors::GeostarSummary> {
    let (log, s) = nav.zip(scene.nav.as_ref())?;
    Some(sensors::GeostarSummary::new(log, &s.geostar, truth))
}

/// RMS error of an estimate against the true track, with the LOS at the reference range.
pub fn navigation_error(
    scene: &Scene,
    estimate: &EstimatedTrack,
    true_track: &Track,
) -> Result<NavRms, fusion::FusionError> {
    fusion::nav_rms(
        &estimate.track,
        true_track,
        scene.swath.reference_range_m(),
        scene.platform.speed_mps,
        scene.platform.altitude_m,
    )
}

/// The estimate's attitude error and the lever arm's LOS contribution against the true
/// attitude ([`fusion::attitude_error`]), when the scene has `[attitude]`. Scoring only.
pub fn attitude_error(
    scene: &Scene,
    estimate: &EstimatedTrack,
    truth: &TrueTrajectory,
) -> Result<Option<fusion::AttitudeError>, fusion::FusionError> {
    let (Some(est), Some(true_attitude)) = (&estimate.attitude_rad, truth.attitude()) else {
        return Ok(None);
    };
    fusion::attitude_error(
        &estimate.track,
        est,
        &true_attitude.sample(&estimate.track.t_s),
        scene.platform.lever_arm_m,
        scene.swath.reference_range_m(),
        scene.platform.speed_mps,
        scene.platform.altitude_m,
    )
    .map(Some)
}

/// The true trajectory, the pulse times and the true APC at each pulse: what the echo is
/// synthesised along, and what every estimate is scored against. A drawn track that leaves
/// the motion bound the raw window was sized for is refused ([`check_motion_bound`]).
pub fn true_motion(scene: &Scene) -> Result<(TrueTrajectory, Vec<f64>, Track), PipelineError> {
    let drawn = draw_true_motion(scene)?;
    check_motion_bound(scene, &drawn.2)?;
    Ok(drawn)
}

/// [`true_motion`] without the motion-bound check, for navigation alone (`sarmoco nav`): no
/// echo is recorded, so no window can clip, and a Monte Carlo over many seeds must not stop
/// at the rare turbulence draw beyond 4σ.
pub fn draw_true_motion(scene: &Scene) -> Result<(TrueTrajectory, Vec<f64>, Track), PipelineError> {
    let grid = scene.data_grid();
    let pulse_t_s = pulse_times_s(grid.n_az, grid.prf_hz);
    let truth = TrueTrajectory::new(
        &scene.motion,
        scene.platform.speed_mps,
        scene.platform.altitude_m,
        scene.platform.duration_s,
        scene.seed,
    )
    .map_err(|e| PipelineError::Runtime(e.to_string()))?;
    // The body's attitude turns the lever arm (scene::attitude); without `[attitude]` the
    // APC is the reference point, as before attitude was modelled.
    let truth = if scene.attitude.is_present() {
        let attitude = TrueAttitude::new(&scene.attitude, scene.platform.duration_s, scene.seed)
            .map_err(|e| PipelineError::Runtime(e.to_string()))?;
        truth.with_attitude(attitude, scene.platform.lever_arm_m)
    } else {
        truth
    };
    let true_track = truth.sample_apc(&pulse_t_s);
    Ok((truth, pulse_t_s, true_track))
}

/// The antenna's length axis at each of `t_s` for the echo (echo.rs, "Body-fixed antenna"):
/// `None` with the zero-Doppler antenna; with `radar.antenna_steering = "body"` the body's x
/// axis turned by the **true** attitude (zero attitude without `[attitude]`). The attitude is
/// the one [`true_motion`] draws: the same model, duration and seed give the same angles.
pub fn true_antenna_axes(scene: &Scene, t_s: &[f64]) -> Option<Vec<[f64; 3]>> {
    use crate::scene::AntennaSteering;
    use crate::trajectory::attitude::body_x_axis;
    if scene.radar.antenna_steering == AntennaSteering::ZeroDoppler {
        return None;
    }
    if !scene.attitude.is_present() {
        return Some(vec![body_x_axis([0.0; 3]); t_s.len()]);
    }
    let attitude = TrueAttitude::new(&scene.attitude, scene.platform.duration_s, scene.seed)
        .expect("the attitude was checked when the true motion was drawn");
    Some(
        t_s.iter()
            .map(|&t| body_x_axis(attitude.angles_rad(t)))
            .collect(),
    )
}

/// The safety net behind the raw window's margin: the window was widened by the motion bound
/// `D` (4σ for turbulence, [`crate::scene::MotionModel::deviation_bound_m`]), which a drawn
/// turbulence can still exceed. The largest `|d(t_k)|` over the pulses must not, or echoes
/// near the swath edges could be clipped; such a draw is refused as input (exit 2), naming the
/// turbulence. One pass over the drawn track: a subtraction and a norm per pulse.
pub fn check_motion_bound(scene: &Scene, true_track: &Track) -> Result<(), PipelineError> {
    let bound_m = scene.motion_bound_m();
    let (v, h) = (scene.platform.speed_mps, scene.platform.altitude_m);
    let (worst_m, at_s) = true_track
        .t_s
        .iter()
        .zip(&true_track.position_m)
        .map(|(&t, p)| {
            let nominal = nominal_position_m(t, v, h);
            let d: f64 = (0..3).map(|a| (p[a] - nominal[a]).powi(2)).sum();
            (d.sqrt(), t)
        })
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
    // A nanometre for the f64 rounding of `P − P_nom` (about 10⁻¹² m at kilometres); no sum
    // of sinusoids alone exceeds `D`.
    if worst_m <= bound_m + 1e-9 {
        return Ok(());
    }
    let message = format!(
        "the drawn true track deviates {worst_m:.3} m from the nominal track at t = {at_s:.3} s, \
         beyond the motion bound {bound_m:.3} m (Σ|A| + 4σ per axis) that sized the raw window, \
         so echoes near the swath edges could be clipped: lower motion.turbulence_std_m or \
         change seed"
    );
    if scene.motion.turbulence.iter().any(Option::is_some) {
        Err(PipelineError::Input(format!(
            "motion.turbulence_std_m: {message}"
        )))
    } else {
        Err(PipelineError::Runtime(format!(
            "internal error: without turbulence {message}"
        )))
    }
}
