//! # Navigation sensors: IMU, GEOSTAR and altimeter
//!
//! What each on-board sensor reports about the true track (MODEL.md §1, §4).
//!
//! - **IMU**, at `imu.rate_hz`: `p_imu = P(t) + e_sys(t) + e_rand(t)` (the seed paper's eq. 7).
//!   `e_sys` is the polynomial `c0 + c1 t + c2 t²` per axis. `e_rand` (the paper's `Δp1`) is
//!   applied independently on all three axes with the same standard deviation: either a
//!   stationary first-order Gauss-Markov process (smooth, as the residual of an integrated
//!   inertial solution is) or white noise at the IMU rate.
//! - **GEOSTAR** (Beidou-1 RDSS), at `geostar.rate_hz`: true x and y plus white Gaussian noise
//!   of the given variance per axis (eq. 8). It measures no height.
//! - **Altimeter**, at `altimeter.rate_hz`: true z plus white Gaussian noise.
//! - Samples are at `t = i / rate_hz`, i = 0, 1, … while `t ≤ duration_s`.
//!
//! ## Random numbers
//! Every random part has its own ChaCha8 stream of the same seed (`set_stream`), and always
//! draws one standard normal per sample, whatever its standard deviation. So changing, say,
//! the GEOSTAR variance rescales GEOSTAR's noise but leaves the IMU's and altimeter's draws
//! unchanged: sweeps use common random numbers.
//!
//! ## References
//! - Seed paper (MODEL.md §1), eqs. 7–8.
//! - Gelb (ed.), *Applied Optimal Estimation*, MIT Press 1974, §3.8 (first-order Gauss-Markov).

use crate::trajectory::{Track, TrueTrajectory, gauss_markov_series, sample_count};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// The kind of the IMU's random error `e_rand` (MODEL.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RandomKind {
    /// Stationary first-order Gauss-Markov with `random_correlation_s` (the default).
    #[default]
    GaussMarkov,
    /// Independent samples at the IMU rate.
    White,
}

/// IMU error model (MODEL.md §4).
#[derive(Debug, Clone, PartialEq)]
pub struct ImuConfig {
    pub rate_hz: f64,
    /// Per axis x, y, z: `[c0, c1, c2]` of `c0 + c1 t + c2 t²`, in m, m/s, m/s².
    pub systematic_m: [[f64; 3]; 3],
    pub random_std_m: f64,
    pub random_kind: RandomKind,
    pub random_correlation_s: f64,
}

/// GEOSTAR horizontal fixes (MODEL.md §4).
#[derive(Debug, Clone, PartialEq)]
pub struct GeostarConfig {
    pub rate_hz: f64,
    /// Variance of the white error on each of x and y, m².
    pub variance_m2: f64,
}

/// Barometric/radar altimeter (MODEL.md §4).
#[derive(Debug, Clone, PartialEq)]
pub struct AltimeterConfig {
    pub rate_hz: f64,
    pub std_m: f64,
}

/// Everything the navigation sensors recorded during the flight.
#[derive(Debug, Clone, PartialEq)]
pub struct NavLog {
    pub imu: Track,
    pub geostar_t_s: Vec<f64>,
    pub geostar_xy_m: Vec<[f64; 2]>,
    pub altimeter_t_s: Vec<f64>,
    pub altimeter_z_m: Vec<f64>,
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
}

/// ChaCha8 stream numbers, one per random part (common random numbers across sweeps).
const STREAM_IMU_RANDOM: [u64; 3] = [0x1001, 0x1002, 0x1003];
const STREAM_GEOSTAR: [u64; 2] = [0x2001, 0x2002];
const STREAM_ALTIMETER: u64 = 0x3001;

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

/// Sample times `i / rate_hz` for `t ≤ duration_s`.
pub fn sample_times_s(duration_s: f64, rate_hz: f64) -> Vec<f64> {
    (0..sample_count(duration_s, rate_hz))
        .map(|i| i as f64 / rate_hz)
        .collect()
}

/// Simulates the IMU, GEOSTAR and altimeter along the true track (MODEL.md §4).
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
    positive("platform.duration_s", duration_s)?;
    positive("imu.rate_hz", imu.rate_hz)?;
    non_negative("imu.random_std_m", imu.random_std_m)?;
    if imu.random_kind == RandomKind::GaussMarkov {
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

    // IMU: truth + polynomial systematic error + random error, per axis.
    let imu_t_s = sample_times_s(duration_s, imu.rate_hz);
    let n_imu = imu_t_s.len();
    let dt_imu_s = 1.0 / imu.rate_hz;
    let random: Vec<Vec<f64>> = (0..3)
        .map(|axis| {
            let mut rng = rng_for(seed, STREAM_IMU_RANDOM[axis]);
            match imu.random_kind {
                RandomKind::GaussMarkov => gauss_markov_series(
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

    // GEOSTAR: truth x, y + white noise, one stream per axis.
    let geostar_t_s = sample_times_s(duration_s, geostar.rate_hz);
    let std_g_m = geostar.variance_m2.sqrt();
    let mut rng_gx = rng_for(seed, STREAM_GEOSTAR[0]);
    let mut rng_gy = rng_for(seed, STREAM_GEOSTAR[1]);
    let geostar_xy_m = geostar_t_s
        .iter()
        .map(|&t| {
            let p = truth.position_m(t);
            let wx: f64 = StandardNormal.sample(&mut rng_gx);
            let wy: f64 = StandardNormal.sample(&mut rng_gy);
            [p[0] + std_g_m * wx, p[1] + std_g_m * wy]
        })
        .collect();

    // Altimeter: truth z + white noise.
    let altimeter_t_s = sample_times_s(duration_s, alt.rate_hz);
    let mut rng_alt = rng_for(seed, STREAM_ALTIMETER);
    let altimeter_z_m = altimeter_t_s
        .iter()
        .map(|&t| {
            let w: f64 = StandardNormal.sample(&mut rng_alt);
            truth.position_m(t)[2] + alt.std_m * w
        })
        .collect();

    Ok(NavLog {
        imu: Track {
            t_s: imu_t_s,
            position_m: imu_position_m,
        },
        geostar_t_s,
        geostar_xy_m,
        altimeter_t_s,
        altimeter_z_m,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::{MotionModel, Sinusoid};

    fn truth() -> TrueTrajectory {
        let model = MotionModel {
            cross_track: vec![Sinusoid {
                amplitude_m: 3.0,
                frequency_hz: 0.1,
                phase_rad: 0.0,
            }],
            ..MotionModel::default()
        };
        TrueTrajectory::new(&model, 150.0, 5000.0, 30.0, 0).unwrap()
    }

    fn configs() -> (ImuConfig, GeostarConfig, AltimeterConfig) {
        (
            ImuConfig {
                rate_hz: 50.0,
                systematic_m: [[0.0; 3], [0.0, 0.1, 0.01], [0.0; 3]],
                random_std_m: 0.1,
                random_kind: RandomKind::GaussMarkov,
                random_correlation_s: 10.0,
            },
            GeostarConfig {
                rate_hz: 5.0,
                variance_m2: 10.0,
            },
            AltimeterConfig {
                rate_hz: 5.0,
                std_m: 1.0,
            },
        )
    }

    #[test]
    fn sample_counts_include_both_ends() {
        let (imu, g, a) = configs();
        let log = simulate(&truth(), 30.0, &imu, &g, &a, 3).unwrap();
        assert_eq!(log.imu.t_s.len(), 1501);
        assert_eq!(log.geostar_t_s.len(), 151);
        assert_eq!(log.altimeter_t_s.len(), 151);
        assert_eq!(*log.imu.t_s.last().unwrap(), 30.0);
    }

    /// Common random numbers: changing GEOSTAR's variance changes only GEOSTAR, and only by scale.
    #[test]
    fn streams_are_independent_per_sensor() {
        let tr = truth();
        let (imu, g, a) = configs();
        let base = simulate(&tr, 30.0, &imu, &g, &a, 11).unwrap();
        let g4 = GeostarConfig {
            variance_m2: 40.0,
            ..g.clone()
        };
        let other = simulate(&tr, 30.0, &imu, &g4, &a, 11).unwrap();
        assert_eq!(base.imu, other.imu);
        assert_eq!(base.altimeter_z_m, other.altimeter_z_m);
        for (i, &t) in base.geostar_t_s.iter().enumerate() {
            let p = tr.position_m(t);
            let n1 = base.geostar_xy_m[i][1] - p[1];
            let n2 = other.geostar_xy_m[i][1] - p[1];
            assert!(
                (n2 - 2.0 * n1).abs() < 1e-9,
                "GEOSTAR noise at variance 40 is {n2}, expected twice {n1}"
            );
        }
        let white = ImuConfig {
            random_kind: RandomKind::White,
            ..imu.clone()
        };
        let w = simulate(&tr, 30.0, &white, &g, &a, 11).unwrap();
        assert_eq!(base.geostar_xy_m, w.geostar_xy_m);
    }

    #[test]
    fn white_imu_noise_has_its_std_and_no_correlation() {
        let tr = truth();
        let (mut imu, g, a) = configs();
        imu.random_kind = RandomKind::White;
        imu.systematic_m = [[0.0; 3]; 3];
        let log = simulate(&tr, 2000.0, &imu, &g, &a, 5).unwrap();
        let e: Vec<f64> = log
            .imu
            .t_s
            .iter()
            .zip(&log.imu.position_m)
            .map(|(&t, p)| p[0] - tr.position_m(t)[0])
            .collect();
        let n = e.len() as f64;
        let var = e.iter().map(|x| x * x).sum::<f64>() / n;
        let lag1 = e.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / (n - 1.0) / var;
        // Sample variance has relative std sqrt(2/n) ≈ 0.3 %; lag-1 correlation has std 1/√n.
        assert!(
            (var.sqrt() - 0.1).abs() < 0.1 * 0.01,
            "white std {:.5} m, expected 0.1 m ± 1 %",
            var.sqrt()
        );
        assert!(
            lag1.abs() < 4.0 / n.sqrt(),
            "white lag-1 correlation {lag1:.4}, expected 0 ± {:.4}",
            4.0 / n.sqrt()
        );
    }

    /// Test 6: the Gauss-Markov process has its std and autocorrelation e⁻¹ at lag τ.
    ///
    /// Monte Carlo errors for an AR(1) with per-step coefficient `a` over `n` samples: the
    /// sample variance has relative variance `(2/n)(1 + a²)/(1 − a²)`, and the lag-L
    /// autocorrelation has variance (Bartlett)
    /// `(1/n)[(1 + a²)(1 − a^{2L})/(1 − a²) − 2 L a^{2L}]`.
    #[test]
    fn gauss_markov_has_its_std_and_correlation_time() {
        let (dt_s, tau_s, std_m, n) = (0.1, 1.0, 0.1, 2_000_000usize);
        let mut rng = rng_for(77, STREAM_IMU_RANDOM[0]);
        let x = gauss_markov_series(n, dt_s, std_m, tau_s, &mut rng);
        let nf = n as f64;
        let m = x.iter().sum::<f64>() / nf;
        let var = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / nf;
        let lag = (tau_s / dt_s).round() as usize;
        let cov = x
            .iter()
            .zip(&x[lag..])
            .map(|(a, b)| (a - m) * (b - m))
            .sum::<f64>()
            / (nf - lag as f64);
        let rho = cov / var;
        let a = (-dt_s / tau_s).exp();
        let a2l = a.powi(2 * lag as i32);
        let std_rel_err = 0.5 * ((2.0 / nf) * (1.0 + a * a) / (1.0 - a * a)).sqrt();
        let rho_err =
            (((1.0 + a * a) * (1.0 - a2l) / (1.0 - a * a) - 2.0 * lag as f64 * a2l) / nf).sqrt();
        let expected_rho = (-1.0f64).exp();
        println!(
            "Gauss-Markov: std {:.5} m (expected {std_m} ± {:.5}), lag-τ autocorrelation {rho:.4} \
             (expected {expected_rho:.4} ± {rho_err:.4})",
            var.sqrt(),
            std_rel_err * std_m
        );
        assert!(
            (var.sqrt() - std_m).abs() < 4.0 * std_rel_err * std_m,
            "GM std {:.5} m, expected {std_m} m ± {:.5} (4σ)",
            var.sqrt(),
            4.0 * std_rel_err * std_m
        );
        assert!(
            (rho - expected_rho).abs() < 4.0 * rho_err,
            "GM lag-τ autocorrelation {rho:.4}, expected {expected_rho:.4} ± {:.4} (4σ)",
            4.0 * rho_err
        );
        // Stationary from the first sample: the std of x₀ over many seeds is σ.
        let x0: Vec<f64> = (0..4000)
            .map(|s| gauss_markov_series(1, dt_s, std_m, tau_s, &mut rng_for(s, 1))[0])
            .collect();
        let s0 = (x0.iter().map(|v| v * v).sum::<f64>() / 4000.0).sqrt();
        assert!(
            (s0 - std_m).abs() < 4.0 * std_m / (2.0f64 * 4000.0).sqrt(),
            "std of the first sample {s0:.5} m, expected {std_m} m (stationary start)"
        );
    }

    #[test]
    fn invalid_rates_are_refused_by_name() {
        let (imu, mut g, a) = configs();
        g.rate_hz = 0.0;
        let err = simulate(&truth(), 30.0, &imu, &g, &a, 1).unwrap_err();
        assert!(err.to_string().contains("geostar.rate_hz"), "{err}");
    }
}
