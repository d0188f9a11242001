//! # Navigation strategies: the track motion compensation believes
//!
//! Each strategy turns the sensor log into an estimated APC track at the pulse times
//! (MODEL.md §5). Focusing never sees the truth, except in the `truth` strategy.
//!
//! | name | estimated track |
//! |---|---|
//! | `none` | the nominal straight track `(v t, 0, H)` |
//! | `imu` | the IMU positions, cubic-interpolated to the pulse times |
//! | `geostar` | GEOSTAR x and y and the altimeter z, each cubic-interpolated |
//! | `imu+geostar` | the seed paper's eqs. 9–10: IMU plus a least-squares polynomial fit of the aid − IMU differences |
//! | `imu+geostar-rts` | IMU minus the IMU error a Kalman filter and RTS smoother estimate from the same differences, with the scene's sensor error models ([`rts`]; with `imu.model = "inertial"` the strapdown error state, [`inertial_rts`]); reports its 1σ |
//! | `truth` | the true track |
//!
//! ## The least-squares fusion (seed paper eqs. 9–10, MODEL.md §1)
//! At every GEOSTAR epoch the difference `GEOSTAR − IMU` (IMU interpolated to the epoch) is
//! `−e_sys − e_rand + n_g` on x and y; the altimeter gives the same on z. Each axis is fitted by
//! a polynomial of `degree`, which estimates `−e_sys`; adding it to the IMU track removes the
//! drift. What is left is `e_rand` minus its polynomial projection plus the fit's own noise,
//! whose variance at time `t` is `σ² x(t)ᵀ (XᵀX)⁻¹ x(t)` ([`ls_leverage`]).
//!
//! Numerics: time is mapped to `u ∈ [−1, 1]` over the epoch span and the basis is Legendre
//! polynomials in `u`, solved by Householder QR (nalgebra). Raw monomials in `t` up to 30 s would
//! make `XᵀX` span ~10⁶ per degree and square the condition number.
//!
//! ## Kalman/RTS fusion
//! `imu+geostar-rts` replaces the polynomial fit by the minimum-variance linear estimate of the
//! IMU error given every aid epoch: a Kalman filter over the epochs, an RTS smoother back, the
//! smoothed error at the pulse times. Its state model, numerics and references are in [`rts`],
//! and for an inertial IMU, whose error is the strapdown error state (position, velocity and
//! attitude errors and the sensor biases, coupled across axes), in [`inertial_rts`].
//!
//! ## References
//! - Seed paper (MODEL.md §1), eqs. 7–10.
//! - Golub & Van Loan, *Matrix Computations*, §5.3 (least squares by QR).

pub mod inertial_rts;
mod least_squares;
pub mod lever_arm;
mod metrics;
pub mod rts;

use crate::numerics::spline::{SplineError, interpolate_cubic_scalar};
use crate::scene::Navigation;
use crate::sensors::NavLog;
use crate::sensors::inertial::Mechanisation;
use crate::trajectory::{Track, TrajectoryError, interpolate_cubic, nominal_position_m};
use least_squares::imu_geostar;
pub use least_squares::{gm_residual_variance, ls_leverage, ls_theory_rms_m};
pub use metrics::{AttitudeError, NavRms, attitude_error, nav_rms};
pub use rts::{RtsError, SensorModel};

/// The least-squares estimate of the IMU's systematic error, per axis.
#[derive(Debug, Clone, PartialEq)]
pub struct FitReport {
    pub degree: usize,
    /// Estimated IMU systematic error `ê_sys(t) = Σ_k c_k t^k` per axis x, y, z, with `t` in
    /// seconds and `c_k` in m/s^k (lowest power first). For the seed scenario the y row should
    /// come out near `[0, 0.1, 0.01]`. Reporting only: the track uses the Legendre form below.
    pub coefficients_m: [Vec<f64>; 3],
    /// Centre and half-span of the epoch times per axis, s: `u = (t − centre) / half_span`.
    pub time_centre_s: [f64; 3],
    pub time_half_span_s: [f64; 3],
    /// Legendre coefficients in `u` of the fitted *correction* (aid − IMU) per axis, m.
    pub legendre_m: [Vec<f64>; 3],
    /// Number of epochs fitted per axis.
    pub epochs: [usize; 3],
    /// RMS of the fit residuals per axis, m (≈ the aid's noise σ when the model holds).
    pub residual_rms_m: [f64; 3],
}

/// A strategy's track at the pulse times.
#[derive(Debug, Clone, PartialEq)]
pub struct EstimatedTrack {
    pub strategy: String,
    pub track: Track,
    pub fit: Option<FitReport>,
    /// The estimator's own 1σ of the track error per axis x, y, z at the track's times, m
    /// (`imu+geostar-rts`: the smoother's posterior std; `None` where a strategy has none).
    pub sigma_m: Option<Vec<[f64; 3]>>,
    /// The attitude (roll, pitch, yaw) the strategy turned the lever arm with at the track's
    /// times, rad ([`lever_arm`]); `None` without `[attitude]`.
    pub attitude_rad: Option<Vec<[f64; 3]>>,
}

/// What the fusion strategies need beyond the log: the polynomial degree of `imu+geostar` and
/// the sensor error models `imu+geostar-rts` filters with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FusionConfig {
    pub degree: usize,
    pub sensors: SensorModel,
}

/// Why an estimate could not be formed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FusionError {
    #[error(
        "the {axis} fit has {epochs} {sensor} epochs, but fusion.degree = {degree} needs at \
         least {needed}: lower fusion.degree or raise {rate_key} (or fly longer)"
    )]
    TooFewEpochs {
        axis: &'static str,
        sensor: &'static str,
        rate_key: &'static str,
        epochs: usize,
        degree: usize,
        needed: usize,
    },
    #[error("inconsistent navigation log: {0}")]
    InconsistentLog(String),
    #[error(
        "strategy \"truth\" is not a fusion of the sensor logs: only the pipeline hands the true \
         track to it"
    )]
    MissingTruth,
    #[error("the {what} has no samples: check its rate and the flight duration")]
    NoSamples { what: &'static str },
    #[error("inertial error-state Kalman/RTS fusion: {0}")]
    InertialSmoother(RtsError),
    #[error("Kalman/RTS fusion on the {axis} axis: {source}")]
    Smoother {
        axis: &'static str,
        source: RtsError,
    },
    #[error("interpolating the {what}: {source}")]
    Interpolation {
        what: &'static str,
        source: TrajectoryError,
    },
    #[error(
        "tracks differ: estimate has {n_est} samples, truth {n_truth}; sample both at the pulse times"
    )]
    TrackMismatch { n_est: usize, n_truth: usize },
    #[error(
        "reference range r_ref = {r_ref_m} m must exceed the altitude {altitude_m} m for a \
         broadside target on the ground"
    )]
    RangeBelowAltitude { r_ref_m: f64, altitude_m: f64 },
}

fn interp(
    what: &'static str,
    t: &[f64],
    y: &[f64],
    t_eval: &[f64],
) -> Result<Vec<f64>, FusionError> {
    if t.is_empty() {
        return Err(FusionError::NoSamples { what });
    }
    interpolate_cubic_scalar(t, y, t_eval).map_err(|e: SplineError| FusionError::Interpolation {
        what,
        source: e.into(),
    })
}

/// The `none` strategy's track: the nominal straight track `(v t, 0, H)` at `pulse_t_s`.
pub fn nominal_track(pulse_t_s: &[f64], speed_mps: f64, altitude_m: f64) -> EstimatedTrack {
    EstimatedTrack {
        strategy: Navigation::None.name().to_string(),
        track: Track {
            t_s: pulse_t_s.to_vec(),
            position_m: pulse_t_s
                .iter()
                .map(|&t| nominal_position_m(t, speed_mps, altitude_m))
                .collect(),
        },
        fit: None,
        sigma_m: None,
        attitude_rad: None,
    }
}

/// Estimates the track a strategy believes from the sensor log, at `pulse_t_s` (MODEL.md §5).
///
/// Fusion never sees the true track: [`Navigation::Truth`] is refused here (the pipeline
/// hands the true track to that strategy alone). `config.degree` is read only by
/// [`Navigation::ImuGeostar`], `config.sensors` only by [`Navigation::ImuGeostarRts`].
pub fn estimate(
    strategy: Navigation,
    nav: &NavLog,
    pulse_t_s: &[f64],
    speed_mps: f64,
    altitude_m: f64,
    config: &FusionConfig,
) -> Result<EstimatedTrack, FusionError> {
    let mut fit = None;
    let mut sigma_m = None;
    let track = match strategy {
        Navigation::None => return Ok(nominal_track(pulse_t_s, speed_mps, altitude_m)),
        Navigation::Truth => return Err(FusionError::MissingTruth),
        Navigation::Imu => imu_at(nav, pulse_t_s)?,
        Navigation::Geostar => {
            let gx: Vec<f64> = nav.geostar_xy_m.iter().map(|p| p[0]).collect();
            let gy: Vec<f64> = nav.geostar_xy_m.iter().map(|p| p[1]).collect();
            let x = interp("GEOSTAR x", &nav.geostar_t_s, &gx, pulse_t_s)?;
            let y = interp("GEOSTAR y", &nav.geostar_t_s, &gy, pulse_t_s)?;
            let z = interp(
                "altimeter",
                &nav.altimeter_t_s,
                &nav.altimeter_z_m,
                pulse_t_s,
            )?;
            Track {
                t_s: pulse_t_s.to_vec(),
                position_m: (0..pulse_t_s.len()).map(|i| [x[i], y[i], z[i]]).collect(),
            }
        }
        Navigation::ImuGeostar => {
            let (corrected, report) = imu_geostar(nav, pulse_t_s, config.degree)?;
            fit = Some(report);
            corrected
        }
        Navigation::ImuGeostarRts => {
            let (corrected, sigma) = imu_geostar_rts(nav, pulse_t_s, &config.sensors)?;
            sigma_m = Some(sigma);
            corrected
        }
    };
    Ok(EstimatedTrack {
        strategy: strategy.name().to_string(),
        track,
        fit,
        sigma_m,
        attitude_rad: None,
    })
}

fn imu_at(nav: &NavLog, t_s: &[f64]) -> Result<Track, FusionError> {
    if nav.imu.t_s.is_empty() {
        return Err(FusionError::NoSamples { what: "IMU" });
    }
    interpolate_cubic(&nav.imu, t_s).map_err(|source| FusionError::Interpolation {
        what: "IMU",
        source,
    })
}

fn check_log(nav: &NavLog) -> Result<(), FusionError> {
    if nav.geostar_xy_m.len() != nav.geostar_t_s.len()
        || nav.altimeter_z_m.len() != nav.altimeter_t_s.len()
    {
        return Err(FusionError::InconsistentLog(format!(
            "{} GEOSTAR times for {} fixes, {} altimeter times for {} heights",
            nav.geostar_t_s.len(),
            nav.geostar_xy_m.len(),
            nav.altimeter_t_s.len(),
            nav.altimeter_z_m.len()
        )));
    }
    Ok(())
}

/// Per axis: the aid − IMU differences and their epoch times.
type AidDifferences<'a> = [(Vec<f64>, &'a [f64]); 3];

/// The aid − IMU differences at the aid epochs per axis: GEOSTAR x and y, altimeter z.
fn aid_differences(nav: &NavLog) -> Result<AidDifferences<'_>, FusionError> {
    let imu_g = imu_at(nav, &nav.geostar_t_s)?;
    let imu_a = imu_at(nav, &nav.altimeter_t_s)?;
    Ok([
        (
            (0..nav.geostar_t_s.len())
                .map(|i| nav.geostar_xy_m[i][0] - imu_g.position_m[i][0])
                .collect(),
            &nav.geostar_t_s,
        ),
        (
            (0..nav.geostar_t_s.len())
                .map(|i| nav.geostar_xy_m[i][1] - imu_g.position_m[i][1])
                .collect(),
            &nav.geostar_t_s,
        ),
        (
            (0..nav.altimeter_t_s.len())
                .map(|i| nav.altimeter_z_m[i] - imu_a.position_m[i][2])
                .collect(),
            &nav.altimeter_t_s,
        ),
    ])
}

/// Kalman filter + RTS smoother of the IMU error, axis by axis ([`rts`]): the corrected track
/// `IMU(t) − ê(t)` at the pulse times and its 1σ per axis.
fn imu_geostar_rts(
    nav: &NavLog,
    pulse_t_s: &[f64],
    sensors: &SensorModel,
) -> Result<(Track, Vec<[f64; 3]>), FusionError> {
    check_log(nav)?;
    for (what, n) in [
        ("GEOSTAR log", nav.geostar_t_s.len()),
        ("altimeter log", nav.altimeter_t_s.len()),
    ] {
        if n == 0 {
            return Err(FusionError::NoSamples { what });
        }
    }
    let diffs = aid_differences(nav)?;
    let mut corrected = imu_at(nav, pulse_t_s)?;
    let mut sigma = vec![[0.0; 3]; pulse_t_s.len()];
    // With the RDSS model the per-axis variance is the flight's mean predicted one.
    let [var_x_m2, var_y_m2] = nav.geostar_variance_xy_m2(sensors.geostar_variance_m2);
    let variances = [var_x_m2, var_y_m2, sensors.altimeter_std_m.powi(2)];
    if let Some(spec) = &sensors.inertial {
        let model = inertial_rts::ErrorStateModel::new(spec, &Mechanisation::earth());
        let aids: [inertial_rts::AxisAid; 3] = std::array::from_fn(|a| inertial_rts::AxisAid {
            t_s: diffs[a].1,
            z_m: &diffs[a].0,
            variance_m2: variances[a],
        });
        let s = inertial_rts::smooth(&model, &nav.imu, &aids, pulse_t_s, false)
            .map_err(FusionError::InertialSmoother)?;
        for (p, e) in corrected.position_m.iter_mut().zip(&s.error_m) {
            for axis in 0..3 {
                p[axis] -= e[axis];
            }
        }
        return Ok((corrected, s.sigma_m));
    }
    for (axis, (diff, t_epochs)) in diffs.iter().enumerate() {
        let s = rts::smooth_axis(sensors, t_epochs, diff, variances[axis], pulse_t_s).map_err(
            |source| FusionError::Smoother {
                axis: ["x", "y", "z"][axis],
                source,
            },
        )?;
        for (i, p) in corrected.position_m.iter_mut().enumerate() {
            p[axis] -= s.error_m[i];
            sigma[i][axis] = s.sigma_m[i];
        }
    }
    Ok((corrected, sigma))
}

#[cfg(test)]
mod tests;
