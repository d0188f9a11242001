//! # The IMU's position log (MODEL.md §4; the seed paper's eq. 7)
//!
//! `p_imu = P(t) + e_sys(t) + e_rand(t)` at `imu.rate_hz`: the true track, the polynomial
//! systematic error `c0 + c1 t + c2 t²` and the random error of the configured kind, on each
//! axis with its own stream (see [`super`]). With `imu.model = "inertial"`,
//! `p_imu = P(t) + δr(t)` from [`super::inertial`] instead, and the attitude error is logged.

use super::inertial::{Mechanisation, propagate, specific_force_of};
use super::{STREAM_IMU_RANDOM, rng_for};
use crate::numerics::gauss_markov::{gauss_markov_series, gauss_markov2_series};
use crate::numerics::sampling::sample_times_s;
use crate::scene::{ImuConfig, RandomKind};
use crate::trajectory::attitude::with_attitude_error;
use crate::trajectory::{Track, TrueTrajectory};
use rand_distr::{Distribution, StandardNormal};

/// The IMU's positions over the flight, with the inertial model its attitude errors, and
/// with a true attitude (`[attitude]`) the attitude it reports (roll, pitch, yaw, rad).
pub(super) struct ImuLog {
    pub track: Track,
    pub attitude_error_rad: Option<Vec<[f64; 3]>>,
    pub attitude_rad: Option<Vec<[f64; 3]>>,
}

/// The IMU's log (module doc). Its attitude is the truth's turned by the inertial model's
/// error `δψ` ([`with_attitude_error`]); the polynomial model has no attitude error and
/// reports the true attitude (an assumption: a position-only error model says nothing of
/// the gyros, so the lever arm is turned exactly and only the position error remains).
pub(super) fn simulate(
    truth: &TrueTrajectory,
    duration_s: f64,
    imu: &ImuConfig,
    seed: u64,
) -> ImuLog {
    let (track, attitude_error_rad) = positions(truth, duration_s, imu, seed);
    let attitude_rad = truth.attitude().map(|a| {
        let angles = a.sample(&track.t_s);
        match &attitude_error_rad {
            None => angles,
            Some(err) => angles
                .iter()
                .zip(err)
                .map(|(&angle, &e)| with_attitude_error(angle, e))
                .collect(),
        }
    });
    ImuLog {
        track,
        attitude_error_rad,
        attitude_rad,
    }
}

fn positions(
    truth: &TrueTrajectory,
    duration_s: f64,
    imu: &ImuConfig,
    seed: u64,
) -> (Track, Option<Vec<[f64; 3]>>) {
    if let Some(errors) = &imu.inertial {
        let mech = Mechanisation::earth();
        let f = specific_force_of(|t| truth.deviation_m(t), mech.gravity_mps2);
        let log = propagate(errors, &mech, duration_s, imu.rate_hz, &f, seed);
        let position_m = log
            .t_s
            .iter()
            .zip(&log.position_error_m)
            .map(|(&t, e)| {
                let p = truth.position_m(t);
                [p[0] + e[0], p[1] + e[1], p[2] + e[2]]
            })
            .collect();
        let track = Track {
            t_s: log.t_s,
            position_m,
        };
        return (track, Some(log.attitude_error_rad));
    }
    (polynomial(truth, duration_s, imu, seed), None)
}

/// The seed paper's eq. 7: truth, polynomial and random error.
fn polynomial(truth: &TrueTrajectory, duration_s: f64, imu: &ImuConfig, seed: u64) -> Track {
    let imu_t_s = sample_times_s(duration_s, imu.rate_hz);
    let n_imu = imu_t_s.len();
    let dt_imu_s = 1.0 / imu.rate_hz;
    let random: Vec<Vec<f64>> = (0..3)
        .map(|axis| {
            let mut rng = rng_for(seed, STREAM_IMU_RANDOM[axis]);
            match imu.random_kind {
                RandomKind::GaussMarkov => gauss_markov2_series(
                    n_imu,
                    dt_imu_s,
                    imu.random_std_m,
                    imu.random_correlation_s,
                    &mut rng,
                ),
                RandomKind::GaussMarkov1 => gauss_markov_series(
                    n_imu,
                    dt_imu_s,
                    imu.random_std_m,
                    imu.random_correlation_s,
                    &mut rng,
                ),
                RandomKind::White => (0..n_imu)
                    .map(|_| {
                        let w: f64 = StandardNormal.sample(&mut rng);
                        imu.random_std_m * w
                    })
                    .collect(),
            }
        })
        .collect();
    let imu_position_m = imu_t_s
        .iter()
        .enumerate()
        .map(|(i, &t)| {
            let p = truth.position_m(t);
            let mut out = [0.0; 3];
            for axis in 0..3 {
                let [c0, c1, c2] = imu.systematic_m[axis];
                out[axis] = p[axis] + c0 + t * (c1 + t * c2) + random[axis][i];
            }
            out
        })
        .collect();
    Track {
        t_s: imu_t_s,
        position_m: imu_position_m,
    }
}
