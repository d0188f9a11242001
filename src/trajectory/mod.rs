//! # True platform motion
//!
//! The track the antenna phase centre (APC) really flies, and the sampled-track utilities the
//! navigation stages share (MODEL.md §2, §4).
//!
//! - Frame (MODEL.md §2): `x` along the nominal track, `y` horizontal cross-track toward the
//!   scene, `z` up, metres. Nominal track `P_nom(t) = (v t, 0, H)`; true track
//!   `P(t) = P_nom(t) + d(t)`.
//! - The deviation `d(t)` is, per axis, a sum of sinusoids `A sin(2π f t + φ)` (evaluated
//!   exactly at any time) plus an optional turbulence term: a stationary second-order
//!   (critically damped) Gauss-Markov process with a given standard deviation and correlation
//!   time (MODEL.md §4; see below).
//! - Turbulence is drawn once, on a uniform grid over `[0, duration]` at
//!   `max(200 Hz, 10 / τc)` (capped at 10 kHz) so that the time constant is resolved, and is
//!   *defined* as the cubic spline through those samples. Outside `[0, duration]` it holds its
//!   end values.
//! - Each axis' turbulence has its own ChaCha8 stream (`set_stream`), so changing one axis'
//!   settings never changes another's draws.
//!
//! The Gauss-Markov process and the cubic spline the turbulence is built from are in
//! [`crate::numerics::gauss_markov`] and [`crate::numerics::spline`].
//!
//! ## References
//! - Gelb (ed.), *Applied Optimal Estimation*, MIT Press 1974, §3.8 (Gauss-Markov processes).

pub mod attitude;

use crate::numerics::gauss_markov::{gauss_markov2_series, gauss_markov2_time_constant_s};
use crate::numerics::spline::{CubicSpline, SplineError, interpolate_cubic_scalar};
use crate::scene::MotionModel;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A sampled track: positions in the local frame at strictly increasing times.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    pub t_s: Vec<f64>,
    pub position_m: Vec<[f64; 3]>,
}

impl Track {
    /// One axis (0 = x, 1 = y, 2 = z) as its own series.
    pub fn axis(&self, axis: usize) -> Vec<f64> {
        self.position_m.iter().map(|p| p[axis]).collect()
    }
}

/// Why a trajectory or interpolation could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    #[error("{name} = {value} is invalid: {why}")]
    InvalidParameter {
        name: String,
        value: f64,
        why: &'static str,
    },
    #[error(transparent)]
    Spline(#[from] SplineError),
}

fn check_finite(name: &str, value: f64) -> Result<(), TrajectoryError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(TrajectoryError::InvalidParameter {
            name: name.to_string(),
            value,
            why: "must be finite",
        })
    }
}

/// A turbulence's 1σ must be finite and non-negative, its correlation time finite and
/// positive; each is given with the key it came from.
fn check_turbulence(std: (String, f64), correlation: (String, f64)) -> Result<(), TrajectoryError> {
    if !(std.1.is_finite() && std.1 >= 0.0) {
        return Err(TrajectoryError::InvalidParameter {
            name: std.0,
            value: std.1,
            why: "must be finite and non-negative",
        });
    }
    if !(correlation.1.is_finite() && correlation.1 > 0.0) {
        return Err(TrajectoryError::InvalidParameter {
            name: correlation.0,
            value: correlation.1,
            why: "must be finite and positive",
        });
    }
    Ok(())
}

/// Cubic interpolation of a sampled track at arbitrary times, axis by axis (a
/// not-a-knot spline; [`crate::numerics::spline`] gives the error bounds behind the choice).
pub fn interpolate_cubic(track: &Track, t_s: &[f64]) -> Result<Track, TrajectoryError> {
    let mut position_m = vec![[0.0; 3]; t_s.len()];
    for axis in 0..3 {
        let values = interpolate_cubic_scalar(&track.t_s, &track.axis(axis), t_s)?;
        for (p, v) in position_m.iter_mut().zip(values) {
            p[axis] = v;
        }
    }
    Ok(Track {
        t_s: t_s.to_vec(),
        position_m,
    })
}

/// The nominal APC position `(v t, 0, H)` (MODEL.md §2).
pub fn nominal_position_m(t_s: f64, speed_mps: f64, altitude_m: f64) -> [f64; 3] {
    [speed_mps * t_s, 0.0, altitude_m]
}

/// A turbulence series over `[0, duration_s]` (module doc): the second-order Gauss-Markov
/// process drawn from `seed` on its own `stream`, on a grid of `max(200 Hz, 10 / τc)` (capped
/// at 10 kHz) so that the time constant is resolved, and the cubic spline through it.
pub(crate) fn turbulence_spline(
    std: f64,
    correlation_s: f64,
    duration_s: f64,
    seed: u64,
    stream: u64,
) -> Result<CubicSpline, TrajectoryError> {
    // At least 200 Hz, and ten samples per time constant τc so the process is resolved;
    // the cap bounds memory for pathological correlation times.
    let tau_c_s = gauss_markov2_time_constant_s(correlation_s);
    let grid_rate_hz = (10.0 / tau_c_s).clamp(200.0, 10_000.0);
    let n = (duration_s * grid_rate_hz).ceil() as usize + 1;
    let dt_s = duration_s / (n - 1) as f64;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    let values = gauss_markov2_series(n, dt_s, std, correlation_s, &mut rng);
    let t: Vec<f64> = (0..n).map(|i| i as f64 * dt_s).collect();
    Ok(CubicSpline::new(&t, &values)?)
}

/// ChaCha8 streams of the true trajectory's random parts, one per axis.
const STREAM_TURBULENCE: [u64; 3] = [0x7401, 0x7402, 0x7403];

/// The true APC track `P(t) = P_nom(t) + d(t)` (MODEL.md §2, §4).
#[derive(Debug, Clone, PartialEq)]
pub struct TrueTrajectory {
    model: MotionModel,
    speed_mps: f64,
    altitude_m: f64,
    duration_s: f64,
    turbulence: [Option<CubicSpline>; 3],
    /// The body's attitude and the lever arm it turns, when the scene has `[attitude]`
    /// ([`Self::with_attitude`]).
    attitude: Option<(attitude::TrueAttitude, [f64; 3])>,
}

impl TrueTrajectory {
    /// Validates the model and draws the turbulence (if any) from `seed`.
    pub fn new(
        model: &MotionModel,
        speed_mps: f64,
        altitude_m: f64,
        duration_s: f64,
        seed: u64,
    ) -> Result<Self, TrajectoryError> {
        check_finite("platform.speed_mps", speed_mps)?;
        check_finite("platform.altitude_m", altitude_m)?;
        if !(duration_s.is_finite() && duration_s > 0.0) {
            return Err(TrajectoryError::InvalidParameter {
                name: "platform.duration_s".into(),
                value: duration_s,
                why: "must be finite and positive",
            });
        }
        for (axis, terms) in [
            ("along_track", &model.along_track),
            ("cross_track", &model.cross_track),
            ("vertical", &model.vertical),
        ] {
            for (i, s) in terms.iter().enumerate() {
                check_finite(&format!("motion.{axis}[{i}].amplitude_m"), s.amplitude_m)?;
                check_finite(&format!("motion.{axis}[{i}].frequency_hz"), s.frequency_hz)?;
                check_finite(&format!("motion.{axis}[{i}].phase_rad"), s.phase_rad)?;
            }
        }
        let mut turbulence: [Option<CubicSpline>; 3] = [None, None, None];
        for axis in 0..3 {
            let Some(turb) = &model.turbulence[axis] else {
                continue;
            };
            let name = ["x", "y", "z"][axis];
            check_turbulence(
                (format!("motion.turbulence.{name}.std_m"), turb.std_m),
                (
                    format!("motion.turbulence.{name}.correlation_s"),
                    turb.correlation_s,
                ),
            )?;
            turbulence[axis] = Some(turbulence_spline(
                turb.std_m,
                turb.correlation_s,
                duration_s,
                seed,
                STREAM_TURBULENCE[axis],
            )?);
        }
        Ok(Self {
            model: model.clone(),
            speed_mps,
            altitude_m,
            duration_s,
            turbulence,
            attitude: None,
        })
    }

    /// The same reference-point track, with the body's attitude and the lever arm
    /// `lever_arm_m` (body frame) from the reference point to the APC
    /// ([`crate::scene::attitude`]).
    pub fn with_attitude(
        mut self,
        attitude: attitude::TrueAttitude,
        lever_arm_m: [f64; 3],
    ) -> Self {
        self.attitude = Some((attitude, lever_arm_m));
        self
    }

    /// The true attitude, when the scene has one.
    pub fn attitude(&self) -> Option<&attitude::TrueAttitude> {
        self.attitude.as_ref().map(|(a, _)| a)
    }

    pub fn speed_mps(&self) -> f64 {
        self.speed_mps
    }
    pub fn altitude_m(&self) -> f64 {
        self.altitude_m
    }
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }
    pub fn model(&self) -> &MotionModel {
        &self.model
    }

    /// The deviation `d(t) = P(t) − P_nom(t)`, metres.
    pub fn deviation_m(&self, t_s: f64) -> [f64; 3] {
        let terms = [
            &self.model.along_track,
            &self.model.cross_track,
            &self.model.vertical,
        ];
        // Turbulence holds its end values outside the generated span.
        let t_clamped = t_s.clamp(0.0, self.duration_s);
        let mut d = [0.0; 3];
        for axis in 0..3 {
            d[axis] = terms[axis].iter().map(|s| s.value_m(t_s)).sum::<f64>()
                + self.turbulence[axis]
                    .as_ref()
                    .map_or(0.0, |sp| sp.eval(t_clamped));
        }
        d
    }

    /// The navigation reference point (the IMU) as the sensors see it, `P_nom(t) + d(t)`,
    /// metres: carried shifted by the lever arm `+L`, i.e. the APC it would give at zero
    /// attitude ([`crate::scene::attitude`]). Without attitude it is the APC.
    pub fn position_m(&self, t_s: f64) -> [f64; 3] {
        let nom = nominal_position_m(t_s, self.speed_mps, self.altitude_m);
        let d = self.deviation_m(t_s);
        [nom[0] + d[0], nom[1] + d[1], nom[2] + d[2]]
    }

    /// The reference point at the given times ([`Self::position_m`]): what the sensors
    /// measure.
    pub fn sample(&self, t_s: &[f64]) -> Track {
        Track {
            t_s: t_s.to_vec(),
            position_m: t_s.iter().map(|&t| self.position_m(t)).collect(),
        }
    }

    /// The true APC, `P_nom(t) + d(t) + (R(t) − I) L`, metres: [`Self::position_m`] plus the
    /// lever arm turned by the attitude ([`attitude::lever_arm_offset_m`]).
    pub fn apc_position_m(&self, t_s: f64) -> [f64; 3] {
        let p = self.position_m(t_s);
        match &self.attitude {
            None => p,
            Some((a, arm)) => {
                let o = attitude::lever_arm_offset_m(a.angles_rad(t_s), *arm);
                [p[0] + o[0], p[1] + o[1], p[2] + o[2]]
            }
        }
    }

    /// The true APC track at the given times: what the echo is synthesised along and every
    /// estimate is scored against.
    pub fn sample_apc(&self, t_s: &[f64]) -> Track {
        Track {
            t_s: t_s.to_vec(),
            position_m: t_s.iter().map(|&t| self.apc_position_m(t)).collect(),
        }
    }
}

/// The seed paper's true cross-track motion `3 sin(0.2πt) + 2 sin(0.8πt)` m (MODEL.md §1),
/// shared by the unit tests of the navigation stages.
#[cfg(test)]
mod tests;
