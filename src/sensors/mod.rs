//! # Navigation sensors: IMU, GEOSTAR and altimeter
//!
//! What each on-board sensor reports about the true track (MODEL.md §1, §4).
//!
//! - **IMU**, at `imu.rate_hz`: `p_imu = P(t) + e_sys(t) + e_rand(t)` (the seed paper's eq. 7).
//!   `e_sys` is the polynomial `c0 + c1 t + c2 t²` per axis. `e_rand` (the paper's `Δp1`) is
//!   applied independently on all three axes with the same standard deviation σ, as one of
//!   the [`crate::scene::RandomKind`]s:
//!   - `gauss-markov` (default): a stationary **critically damped second-order** Gauss-Markov
//!     process, `x″ + 2x′/τc + x/τc² = w`, autocorrelation `(1 + |s|/τc) e^{−|s|/τc}`, with
//!     `τc = τ / x₀`, `(1 + x₀) e^{−x₀} = e^{−1}` (x₀ ≈ 2.1462), so that the autocorrelation
//!     is `e⁻¹` at the configured lag `τ = random_correlation_s`. Its position is
//!     differentiable, so it is smooth at pulse scales, "as the residual errors of an integrated
//!     inertial solution are" (MODEL.md §4). Exact discretisation and formulas:
//!     [`crate::trajectory`] module docs.
//!   - `gauss-markov-1`: the stationary **first-order** Gauss-Markov process, autocorrelation
//!     `e^{−|s|/τ}`. Kept to show what a rough error does: it is not differentiable, and at
//!     lags `s ≪ τ` it is a random walk with increment variance `2σ² s/τ`, so at σ = 0.1 m,
//!     τ = 10 s it moves ≈ 6.3 mm (0.2 λ at λ = 3.125 cm) per 20 ms IMU step and ≈ 8 cm over a
//!     3.5 s aperture, which defocuses even the fused track.
//!   - `white`: independent samples at the IMU rate (rough, and the kind MODEL.md expects to
//!     leave `imu+geostar` unfocused).
//! - **Inertial IMU** (`imu.model = "inertial"`, [`inertial`]): `p_imu = P(t) + δr(t)`, the
//!   position error of a strapdown INS mechanised in the local-level frame from accelerometer
//!   and gyro biases, scale factors, random walks and the initial attitude error, with gravity
//!   and Schuler coupling. It replaces `e_sys` and `e_rand` (their keys are then unused); the
//!   attitude error `δψ(t)` is logged beside the positions.
//! - **Attitude.** All three sensors measure the navigation reference point (the IMU;
//!   GEOSTAR's and the altimeter's own lever arms are taken as known and removed), carried as
//!   [`TrueTrajectory::position_m`]. With `[attitude]` the IMU also reports the body's
//!   attitude, which the strategies turn the lever arm to the APC with
//!   ([`crate::scene::attitude`]).
//! - **GEOSTAR** (Beidou-1 RDSS), at `geostar.rate_hz`, in one of two models
//!   (`geostar.model`):
//!   - `position` (default, the paper's simulation): true x and y plus white Gaussian noise of
//!     the given variance per axis (eq. 8). It measures no height.
//!   - `rdss`: the real system of the paper's §2 ([`rdss`]): two round-trip ranges through two
//!     geostationary satellites, solved by the ground station with the altimeter's height;
//!     the log holds the good fixes' local x, y and an [`rdss::RdssLog`] (predicted
//!     covariance, dropped fixes).
//! - **Altimeter**, at `altimeter.rate_hz`: true z plus white Gaussian noise.
//! - Samples are at `t = i / rate_hz`, i = 0, 1, … while `t ≤ duration_s`.
//!
//! ## Random numbers
//! Every random part has its own ChaCha8 stream of the same seed (`set_stream`), and always
//! draws a fixed number of standard normals per sample (one; two for the second-order
//! Gauss-Markov state), whatever its standard deviation. So changing, say,
//! the GEOSTAR variance rescales GEOSTAR's noise but leaves the IMU's and altimeter's draws
//! unchanged: sweeps use common random numbers.
//!
//! ## References
//! - Seed paper (MODEL.md §1), eqs. 7–8.
//! - Gelb (ed.), *Applied Optimal Estimation*, MIT Press 1974, §3.8 (first- and second-order
//!   Gauss-Markov processes).

mod altimeter;
mod geostar;
mod imu;
pub mod inertial;
pub mod rdss;
mod summary;

pub use summary::GeostarSummary;

use crate::scene::{AltimeterConfig, GeostarConfig, ImuConfig, RdssConfig};
use crate::trajectory::{Track, TrueTrajectory};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Everything the navigation sensors recorded during the flight.
#[derive(Debug, Clone, PartialEq)]
pub struct NavLog {
    pub imu: Track,
    /// With `imu.model = "inertial"`: the IMU's attitude error (roll, pitch, heading) at the
    /// times of `imu`, rad ([`inertial`]). `None` for the polynomial model, and for a log read
    /// back from files (only the positions are written).
    pub imu_attitude_error_rad: Option<Vec<[f64; 3]>>,
    /// With `[attitude]`: the attitude the IMU reports (roll, pitch, yaw) at the times of
    /// `imu`, rad: the truth's, turned by `imu_attitude_error_rad` with the inertial model
    /// (the `sensors::imu` module doc). `None` without attitude; `imu.csv` carries it when present.
    pub imu_attitude_rad: Option<Vec<[f64; 3]>>,
    pub geostar_t_s: Vec<f64>,
    pub geostar_xy_m: Vec<[f64; 2]>,
    pub altimeter_t_s: Vec<f64>,
    pub altimeter_z_m: Vec<f64>,
    /// With `geostar.model = "rdss"`: the predicted covariance of each fix in
    /// `geostar_xy_m` and the fixes that were dropped.
    pub rdss: Option<rdss::RdssLog>,
}

impl NavLog {
    /// The GEOSTAR measurement variance per local axis x, y that a filter should assume, m²:
    /// the scene's `variance_m2` for the `position` model, the flight's mean predicted
    /// variance per axis for `rdss` (the x–y correlation is left out: the fusions run per axis).
    pub fn geostar_variance_xy_m2(&self, position_variance_m2: f64) -> [f64; 2] {
        match &self.rdss {
            None => [position_variance_m2; 2],
            Some(r) => r.predicted_std_m().map(|s| s * s),
        }
    }
}

/// Why a sensor configuration was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SensorError {
    #[error("{name} = {value} is invalid: {why}")]
    InvalidParameter {
        name: &'static str,
        value: f64,
        why: &'static str,
    },
    #[error(
        "GEOSTAR (rdss): {failed} of {attempted} fixes failed, leaving {left}, fewer than 2 \
         (first at t = {first_t_s} s: {first_reason}); lower geostar.range_std_m if it is \
         large, move geo.lat_deg away from the equator or check geostar.satellite_lon_deg and \
         the station"
    )]
    TooFewFixes {
        failed: usize,
        attempted: usize,
        left: usize,
        first_t_s: f64,
        first_reason: String,
    },
}

/// ChaCha8 stream numbers, one per random part (common random numbers across sweeps).
const STREAM_IMU_RANDOM: [u64; 3] = [0x1001, 0x1002, 0x1003];
/// GEOSTAR: x and y noise (`position`), or ρ1 and ρ2 noise (`rdss`).
const STREAM_GEOSTAR: [u64; 2] = [0x2001, 0x2002];
/// RDSS satellite ephemeris errors: six normals drawn once.
const STREAM_EPHEMERIS: u64 = 0x2003;
const STREAM_ALTIMETER: u64 = 0x3001;
/// `imu.model = "inertial"`: the gyros' angle random walk, one stream per axis.
const STREAM_INERTIAL_ARW: [u64; 3] = [0x1101, 0x1102, 0x1103];
/// `imu.model = "inertial"`: the accelerometers' velocity random walk, one stream per axis.
const STREAM_INERTIAL_VRW: [u64; 3] = [0x1201, 0x1202, 0x1203];

fn rng_for(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

fn positive(name: &'static str, value: f64) -> Result<(), SensorError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SensorError::InvalidParameter {
            name,
            value,
            why: "must be finite and positive",
        })
    }
}

fn non_negative(name: &'static str, value: f64) -> Result<(), SensorError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(SensorError::InvalidParameter {
            name,
            value,
            why: "must be finite and non-negative",
        })
    }
}

/// Simulates the IMU, GEOSTAR (`position` model) and altimeter along the true track
/// (MODEL.md §4).
///
/// Deterministic in `seed`; see the module docs for the stream layout.
pub fn simulate(
    truth: &TrueTrajectory,
    duration_s: f64,
    imu: &ImuConfig,
    geostar: &GeostarConfig,
    alt: &AltimeterConfig,
    seed: u64,
) -> Result<NavLog, SensorError> {
    simulate_with(truth, duration_s, imu, geostar, alt, None, seed)
}

/// [`simulate`] with the GEOSTAR model chosen: `rdss = None` is the `position` model,
/// `Some(config)` the two-satellite RDSS ([`rdss`]), which ignores `geostar.variance_m2`.
pub fn simulate_with(
    truth: &TrueTrajectory,
    duration_s: f64,
    imu: &ImuConfig,
    geostar: &GeostarConfig,
    alt: &AltimeterConfig,
    rdss_config: Option<&RdssConfig>,
    seed: u64,
) -> Result<NavLog, SensorError> {
    positive("platform.duration_s", duration_s)?;
    positive("imu.rate_hz", imu.rate_hz)?;
    non_negative("imu.random_std_m", imu.random_std_m)?;
    if imu.random_kind.is_correlated() {
        positive("imu.random_correlation_s", imu.random_correlation_s)?;
    }
    if imu.systematic_m.iter().flatten().any(|c| !c.is_finite()) {
        return Err(SensorError::InvalidParameter {
            name: "imu.systematic_m",
            value: f64::NAN,
            why: "every coefficient must be finite",
        });
    }
    positive("geostar.rate_hz", geostar.rate_hz)?;
    non_negative("geostar.variance_m2", geostar.variance_m2)?;
    positive("altimeter.rate_hz", alt.rate_hz)?;
    non_negative("altimeter.std_m", alt.std_m)?;

    let imu_log = imu::simulate(truth, duration_s, imu, seed);
    let altimeter = altimeter::simulate(truth, duration_s, alt, seed);
    let (geostar_t_s, geostar_xy_m, rdss_log) = geostar::simulate(
        truth,
        duration_s,
        geostar,
        alt,
        &altimeter,
        rdss_config,
        seed,
    )?;
    Ok(NavLog {
        imu: imu_log.track,
        imu_attitude_error_rad: imu_log.attitude_error_rad,
        imu_attitude_rad: imu_log.attitude_rad,
        geostar_t_s,
        geostar_xy_m,
        altimeter_t_s: altimeter.t_s,
        altimeter_z_m: altimeter.z_m,
        rdss: rdss_log,
    })
}

#[cfg(test)]
mod tests;
