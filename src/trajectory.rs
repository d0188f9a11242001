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
//! ## Coloured random motion: second-order Gauss-Markov
//!
//! MODEL.md §4 asks for a Gauss-Markov error that "is smooth, as the residual errors of an
//! integrated inertial solution are". A **first-order** Gauss-Markov *position*
//! ([`gauss_markov_series`], autocorrelation `e^{−|s|/τ}`) is not: it is an Ornstein-Uhlenbeck
//! process, nowhere differentiable, and at lags `s ≪ τ` its increments have variance
//! `2σ² s/τ`, a random walk. With σ = 0.1 m, τ = 10 s, one 20 ms IMU step moves it by
//! `σ sqrt(2 dt/τ)` ≈ 6.3 mm ≈ 0.2 λ at λ = 3.125 cm, and over a 3.5 s aperture by ≈ 8 cm, so it
//! defocuses an image that the fusion should have focused. The default is therefore the
//! **critically damped second-order** process
//!
//! ```text
//! x″ + (2/τc) x′ + x/τc² = w(t),   w white with spectral density q = 4σ²/τc³,
//! R(s) = σ² (1 + |s|/τc) e^{−|s|/τc},   var x = σ²,   var x′ = σ²/τc²,   cov(x, x′) = 0,
//! ```
//!
//! whose position is differentiable (its velocity is an OU-like process), hence smooth at
//! pulse scales. So that the user's correlation time `τ` keeps its 1/e meaning, `τc = τ / x₀`
//! with `(1 + x₀) e^{−x₀} = e^{−1}`, x₀ ≈ 2.1462, found numerically
//! ([`gauss_markov2_lag_ratio`]).
//!
//! Exact discretisation at step `h`, with `a = 1/τc` and state `s = (x, x′)`:
//!
//! ```text
//! s_{k+1} = Φ s_k + L w_k,   w_k ~ N(0, I₂),   L Lᵀ = Q,
//! Φ = e^{−ah} [[1 + ah, h], [−a²h, 1 − ah]],
//! Q = P∞ − Φ P∞ Φᵀ,   P∞ = σ² diag(1, a²),   y = 2ah:
//!   Q₁₁ = σ² [1 − e^{−y}(1 + y + y²/2)],   Q₁₂ = σ² a e^{−y} y²/2,
//!   Q₂₂ = σ² a² [1 − e^{−y}(1 − y + y²/2)],
//! ```
//!
//! started from `s₀ ~ N(0, P∞)`, so every sample has the stationary law (for a stationary
//! linear system the exact discrete noise is `P∞ − Φ P∞ Φᵀ`; `Q₁₁ ~ q h³/3` is evaluated by its
//! series at small `y` to avoid cancellation). Each sample draws exactly two standard normals,
//! whatever σ, τ and `h`, so sweeps keep common random numbers.
//!
//! ## Cubic interpolation: why a not-a-knot cubic spline
//!
//! Navigation samples are taken to the pulse times with [`interpolate_cubic`] (MODEL.md §4).
//! The brief allowed a natural spline or Catmull-Rom; this is a third, better-suited cubic:
//! - Catmull-Rom is local but only `O(h³)`: its central-difference slopes err by `h² f‴/6`,
//!   which gives an error `≈ 0.016 h³ max|f‴|` (≈ 4 µm for the seed motion at 50 Hz).
//! - A cubic spline is `O(h⁴)`: `≤ (5/384) h⁴ max|f⁗|` in the interior (Hall & Meyer 1976),
//!   ≈ 0.17 µm here. Linear interpolation leaves `h²/8 max|f″|` ≈ 0.6 mm.
//! - The *natural* end condition `s″ = 0` is wrong wherever `f″(end) ≠ 0`, and the IMU's
//!   systematic drift `c2 t²` has `f″ = 2 c2` everywhere: the natural spline then errs by
//!   `O(h² c2)` near the ends, which spoils the exact recovery of a polynomial drift. The
//!   **not-a-knot** condition (continuous third derivative at the second and second-last knots,
//!   de Boor ch. IV) needs no end derivatives, keeps `O(h⁴)` up to the ends and reproduces any
//!   cubic exactly, so the polynomial drift passes through interpolation untouched.
//! - The cost is one O(n) tridiagonal solve per series; it is global, but navigation series are
//!   short (1501 IMU samples for the seed flight).
//! - Outside the sampled span the end segment's cubic continues (exact for cubics); pulse times
//!   lie within the span up to one sensor interval, so this is a short extrapolation.
//!
//! ## References
//! - C. A. Hall, W. W. Meyer, "Optimal error bounds for cubic spline interpolation",
//!   J. Approx. Theory 16, 1976.
//! - de Boor, *A Practical Guide to Splines*, ch. IV.
//! - Gelb (ed.), *Applied Optimal Estimation*, MIT Press 1974, §3.8 and Table 3.8-1
//!   (first- and second-order Gauss-Markov processes).
//! - Van Loan, "Computing integrals involving the matrix exponential", IEEE TAC 23, 1978
//!   (exact discrete process noise).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use std::f64::consts::PI;

/// One sinusoidal motion term `A sin(2π f t + φ)`, metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Sinusoid {
    pub amplitude_m: f64,
    pub frequency_hz: f64,
    pub phase_rad: f64,
}

impl Sinusoid {
    pub fn value_m(&self, t_s: f64) -> f64 {
        self.amplitude_m * (2.0 * PI * self.frequency_hz * t_s + self.phase_rad).sin()
    }
}

/// A coloured random motion term: stationary critically damped second-order Gauss-Markov with
/// standard deviation `std_m` and autocorrelation `e⁻¹` at lag `correlation_s` (MODEL.md §4;
/// see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Turbulence {
    pub std_m: f64,
    pub correlation_s: f64,
}

/// The true deviation model `d(t)` per axis (MODEL.md §4).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MotionModel {
    pub cross_track: Vec<Sinusoid>,
    pub along_track: Vec<Sinusoid>,
    pub vertical: Vec<Sinusoid>,
    /// Optional turbulence on x, y, z.
    pub turbulence: [Option<Turbulence>; 3],
}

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
    #[error("cannot interpolate an empty series: give at least one sample")]
    EmptySeries,
    #[error("series has {n_t} times but {n_y} values: give one value per time")]
    LengthMismatch { n_t: usize, n_y: usize },
    #[error(
        "sample times must be finite and strictly increasing, but t[{index}] = {t1} follows {t0}"
    )]
    NotIncreasing { index: usize, t0: f64, t1: f64 },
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

/// Not-a-knot cubic spline through `(t_i, y_i)`, evaluated anywhere.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    t_s: Vec<f64>,
    y: Vec<f64>,
    /// Second derivatives at the knots.
    m: Vec<f64>,
}

impl CubicSpline {
    /// Builds the spline; times must be finite and strictly increasing.
    pub fn new(t_s: &[f64], y: &[f64]) -> Result<Self, TrajectoryError> {
        if t_s.len() != y.len() {
            return Err(TrajectoryError::LengthMismatch {
                n_t: t_s.len(),
                n_y: y.len(),
            });
        }
        if t_s.is_empty() {
            return Err(TrajectoryError::EmptySeries);
        }
        if let Some(i) = t_s.iter().position(|t| !t.is_finite()) {
            return Err(TrajectoryError::NotIncreasing {
                index: i,
                t0: if i > 0 { t_s[i - 1] } else { f64::NAN },
                t1: t_s[i],
            });
        }
        for i in 1..t_s.len() {
            if t_s[i] <= t_s[i - 1] {
                return Err(TrajectoryError::NotIncreasing {
                    index: i,
                    t0: t_s[i - 1],
                    t1: t_s[i],
                });
            }
        }
        let m = not_a_knot_second_derivatives(t_s, y);
        Ok(Self {
            t_s: t_s.to_vec(),
            y: y.to_vec(),
            m,
        })
    }

    /// The spline value at `t_s`; beyond the ends, the end segment's cubic continues.
    pub fn eval(&self, t_s: f64) -> f64 {
        let n = self.t_s.len();
        if n == 1 {
            return self.y[0];
        }
        // Segment [i − 1, i], with i the first knot strictly above t, clamped to the end
        // segments so that extrapolation uses their cubics.
        let i = self.t_s.partition_point(|&x| x <= t_s).clamp(1, n - 1);
        let (ta, tb) = (self.t_s[i - 1], self.t_s[i]);
        let h = tb - ta;
        let a = (tb - t_s) / h;
        let b = (t_s - ta) / h;
        a * self.y[i - 1]
            + b * self.y[i]
            + ((a * a * a - a) * self.m[i - 1] + (b * b * b - b) * self.m[i]) * h * h / 6.0
    }
}

/// Knot second derivatives of the not-a-knot cubic spline (de Boor ch. IV).
///
/// Interior rows are the usual continuity-of-slope equations
/// `h₀ M₀ + 2(h₀+h₁) M₁ + h₁ M₂ = 6 (Δ₁ − Δ₀)`; the not-a-knot end conditions (continuous third
/// derivative at the second and the second-last knot) are eliminated into the first and last
/// rows, which keeps the system tridiagonal. It is solved by the Thomas algorithm: for
/// near-uniform spacing it is diagonally dominant, so no pivoting is needed.
fn not_a_knot_second_derivatives(t: &[f64], y: &[f64]) -> Vec<f64> {
    let n = t.len();
    match n {
        0..=2 => return vec![0.0; n],
        3 => {
            // Not-a-knot with three points is the interpolating parabola: constant s″.
            let d0 = (y[1] - y[0]) / (t[1] - t[0]);
            let d1 = (y[2] - y[1]) / (t[2] - t[1]);
            let m = 2.0 * (d1 - d0) / (t[2] - t[0]);
            return vec![m; 3];
        }
        _ => {}
    }
    let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let k = n - 2; // unknowns M₁ … M_{n−2}
    let mut lower = vec![0.0; k];
    let mut diag = vec![0.0; k];
    let mut upper = vec![0.0; k];
    let mut rhs = vec![0.0; k];
    for j in 0..k {
        let i = j + 1;
        lower[j] = h[i - 1];
        diag[j] = 2.0 * (h[i - 1] + h[i]);
        upper[j] = h[i];
        rhs[j] = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
    }
    // M₀ = ((h₀+h₁) M₁ − h₀ M₂) / h₁ substituted into the first row.
    let (h0, h1) = (h[0], h[1]);
    diag[0] += h0 * (h0 + h1) / h1;
    upper[0] -= h0 * h0 / h1;
    // M_{n−1} = ((h_a+h_b) M_{n−2} − h_b M_{n−3}) / h_a, with h_a = h_{n−3}, h_b = h_{n−2}.
    let (ha, hb) = (h[n - 3], h[n - 2]);
    diag[k - 1] += hb * (ha + hb) / ha;
    lower[k - 1] -= hb * hb / ha;
    for j in 1..k {
        let w = lower[j] / diag[j - 1];
        diag[j] -= w * upper[j - 1];
        rhs[j] -= w * rhs[j - 1];
    }
    let mut m = vec![0.0; n];
    m[k] = rhs[k - 1] / diag[k - 1];
    for j in (0..k - 1).rev() {
        m[j + 1] = (rhs[j] - upper[j] * m[j + 2]) / diag[j];
    }
    m[0] = ((h0 + h1) * m[1] - h0 * m[2]) / h1;
    m[n - 1] = ((ha + hb) * m[n - 2] - hb * m[n - 3]) / ha;
    m
}

/// Not-a-knot cubic-spline interpolation of one axis series at `t_eval_s` (see the module docs).
pub fn interpolate_cubic_scalar(
    t_s: &[f64],
    y: &[f64],
    t_eval_s: &[f64],
) -> Result<Vec<f64>, TrajectoryError> {
    let spline = CubicSpline::new(t_s, y)?;
    Ok(t_eval_s.iter().map(|&t| spline.eval(t)).collect())
}

/// Cubic interpolation of a sampled track at arbitrary times, axis by axis (a
/// not-a-knot spline; the module docs give the error bounds behind the choice).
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

/// Linear interpolation of one series (the baseline MODEL.md §4 compares cubic against).
pub fn interpolate_linear_scalar(
    t_s: &[f64],
    y: &[f64],
    t_eval_s: &[f64],
) -> Result<Vec<f64>, TrajectoryError> {
    // Validation is shared with the spline, whose construction is cheap.
    CubicSpline::new(t_s, y)?;
    let n = t_s.len();
    Ok(t_eval_s
        .iter()
        .map(|&t| {
            if n == 1 {
                return y[0];
            }
            let i = t_s.partition_point(|&x| x <= t).clamp(1, n - 1);
            let s = (t - t_s[i - 1]) / (t_s[i] - t_s[i - 1]);
            y[i - 1] + s * (y[i] - y[i - 1])
        })
        .collect())
}

/// The nominal APC position `(v t, 0, H)` (MODEL.md §2).
pub fn nominal_position_m(t_s: f64, speed_mps: f64, altitude_m: f64) -> [f64; 3] {
    [speed_mps * t_s, 0.0, altitude_m]
}

/// Pulse times `t_k = k / PRF`, k = 0..n_pulses (MODEL.md §2). Empty for a non-positive PRF.
pub fn pulse_times_s(n_pulses: usize, prf_hz: f64) -> Vec<f64> {
    if !(prf_hz.is_finite() && prf_hz > 0.0) {
        return Vec::new();
    }
    (0..n_pulses).map(|k| k as f64 / prf_hz).collect()
}

/// Number of samples at `t = i / rate_hz`, i = 0.., while `t ≤ duration_s`.
///
/// A relative slack of 1e-9 keeps the end sample when `duration · rate` is an integer that
/// floating point lands just below.
pub fn sample_count(duration_s: f64, rate_hz: f64) -> usize {
    ((duration_s * rate_hz) * (1.0 + 1e-12) + 1e-9).floor() as usize + 1
}

/// Stationary first-order Gauss-Markov samples at spacing `dt_s` (MODEL.md §4).
///
/// Exact discretisation `x_{k+1} = a x_k + σ sqrt(1 − a²) w_k`, `a = exp(−dt/τ)`, started from
/// the stationary distribution `x_0 ~ N(0, σ²)`, so the variance is σ² at every sample and the
/// autocorrelation at lag `τ` is `e⁻¹`. Draws exactly `n` standard normals from `rng`, whatever
/// σ and τ are, so that sweeps keep common random numbers.
///
/// This process is continuous but nowhere differentiable: over a short lag `s` its increment
/// has variance `2σ² s/τ`, a random walk. Used as a *position* error it is rough at pulse
/// scales; [`gauss_markov2_series`] is the smooth default (see the module docs).
pub fn gauss_markov_series(
    n: usize,
    dt_s: f64,
    std_m: f64,
    correlation_s: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<f64> {
    let a = (-dt_s / correlation_s).exp();
    let drive = std_m * (1.0 - a * a).max(0.0).sqrt();
    let mut out = Vec::with_capacity(n);
    let mut x = 0.0;
    for k in 0..n {
        let w: f64 = StandardNormal.sample(rng);
        x = if k == 0 { std_m * w } else { a * x + drive * w };
        out.push(x);
    }
    out
}

/// Autocorrelation `e^{−|s|/τ}` of the first-order Gauss-Markov process at lag `lag_s`.
pub fn gauss_markov_autocorrelation(lag_s: f64, correlation_s: f64) -> f64 {
    (-lag_s.abs() / correlation_s).exp()
}

/// The root `x₀ > 0` of `(1 + x₀) e^{−x₀} = e^{−1}` (x₀ ≈ 2.1462): the lag, in units of `τc`,
/// at which the critically damped second-order autocorrelation falls to `e⁻¹`.
///
/// Newton on `g(x) = ln(1 + x) − x + 1` (the log of the equation), `g′(x) = −x / (1 + x)`.
/// `g` is concave and decreasing on `x > 0`, so from `x = 2` the iterates overshoot once and
/// then converge monotonically; the loop stops when the step is at rounding level.
pub fn gauss_markov2_lag_ratio() -> f64 {
    let mut x = 2.0f64;
    for _ in 0..60 {
        let step = (x.ln_1p() - x + 1.0) / (-x / (1.0 + x));
        x -= step;
        if step.abs() <= 4.0 * f64::EPSILON * x {
            break;
        }
    }
    x
}

/// The time constant `τc = τ / x₀` of the second-order process whose autocorrelation is `e⁻¹`
/// at lag `τ = correlation_s` (see [`gauss_markov2_lag_ratio`]).
pub fn gauss_markov2_time_constant_s(correlation_s: f64) -> f64 {
    correlation_s / gauss_markov2_lag_ratio()
}

/// Autocorrelation `(1 + |s|/τc) e^{−|s|/τc}` of the critically damped second-order
/// Gauss-Markov process with correlation time `correlation_s` (`e⁻¹` at lag `correlation_s`).
pub fn gauss_markov2_autocorrelation(lag_s: f64, correlation_s: f64) -> f64 {
    let u = lag_s.abs() / gauss_markov2_time_constant_s(correlation_s);
    (1.0 + u) * (-u).exp()
}

/// `1 − e^{−y}(1 + y + y²/2)` (the regularised lower incomplete gamma `P(3, y)`), without the
/// cancellation of the direct form at small `y`: there it is the series `e^{−y} Σ_{k≥3} yᵏ/k!`.
fn one_minus_exp_times_quadratic(y: f64) -> f64 {
    if y < 1.0 {
        // y < 1: the terms fall faster than 1/k!, so ~20 terms reach rounding level.
        let mut term = y * y * y / 6.0;
        let mut sum = 0.0;
        for k in 4..64 {
            sum += term;
            term *= y / k as f64;
            if term <= 1e-17 * sum {
                break;
            }
        }
        (-y).exp() * sum
    } else {
        1.0 - (-y).exp() * (1.0 + y + 0.5 * y * y)
    }
}

/// One exact step `s_{k+1} = Φ s_k + L w_k` of the critically damped second-order process,
/// state `s = (position, velocity)`, with `L Lᵀ = Q` the exact discrete process noise.
#[derive(Debug, Clone, Copy)]
struct GaussMarkov2Step {
    phi: [[f64; 2]; 2],
    /// Lower Cholesky factor of Q: `[[l11, 0], [l21, l22]]`.
    l11: f64,
    l21: f64,
    l22: f64,
    std_m: f64,
    velocity_std_mps: f64,
}

impl GaussMarkov2Step {
    fn new(dt_s: f64, std_m: f64, correlation_s: f64) -> Self {
        let a = 1.0 / gauss_markov2_time_constant_s(correlation_s);
        let (phi, [[q11, q12], [_, q22]]) = gauss_markov2_discrete(dt_s, std_m, correlation_s);
        let l11 = q11.max(0.0).sqrt();
        let l21 = if l11 > 0.0 { q12 / l11 } else { 0.0 };
        let l22 = (q22 - l21 * l21).max(0.0).sqrt();
        Self {
            phi,
            l11,
            l21,
            l22,
            std_m,
            velocity_std_mps: std_m * a,
        }
    }

    /// Two standard normals per sample, the first sample from the stationary distribution.
    fn series(&self, n: usize, rng: &mut ChaCha8Rng) -> Vec<[f64; 2]> {
        let mut out = Vec::with_capacity(n);
        let (mut x, mut v) = (0.0, 0.0);
        for k in 0..n {
            let w1: f64 = StandardNormal.sample(rng);
            let w2: f64 = StandardNormal.sample(rng);
            (x, v) = if k == 0 {
                (self.std_m * w1, self.velocity_std_mps * w2)
            } else {
                let p = &self.phi;
                (
                    p[0][0] * x + p[0][1] * v + self.l11 * w1,
                    p[1][0] * x + p[1][1] * v + self.l21 * w1 + self.l22 * w2,
                )
            };
            out.push([x, v]);
        }
        out
    }
}

/// The exact discretisation `(Φ, Q)` at step `dt_s` of the critically damped second-order
/// Gauss-Markov process, state `(position, velocity)` (formulas in the module docs): the
/// transition and the discrete process noise `Q = P∞ − Φ P∞ Φᵀ`, in m², m²/s, m²/s².
///
/// The simulator draws with it, and the Kalman/RTS fusion (`imu+geostar-rts`) propagates its
/// model with it, so the filter's model and the sensor's are the same formulas.
pub fn gauss_markov2_discrete(
    dt_s: f64,
    std_m: f64,
    correlation_s: f64,
) -> ([[f64; 2]; 2], [[f64; 2]; 2]) {
    gauss_markov2_discrete_tc(dt_s, std_m, gauss_markov2_time_constant_s(correlation_s))
}

/// [`gauss_markov2_discrete`] given the time constant `τc` itself (no root finding), for
/// callers that step many times.
pub fn gauss_markov2_discrete_tc(
    dt_s: f64,
    std_m: f64,
    time_constant_s: f64,
) -> ([[f64; 2]; 2], [[f64; 2]; 2]) {
    let a = 1.0 / time_constant_s;
    let h = dt_s;
    let ah = a * h;
    let e = (-ah).exp();
    let phi = [[e * (1.0 + ah), e * h], [-e * a * a * h, e * (1.0 - ah)]];
    // Q = P∞ − Φ P∞ Φᵀ with P∞ = σ² diag(1, a²), y = 2ah:
    //   Q11 = σ² [1 − e^{−y}(1 + y + y²/2)]
    //   Q12 = σ² a e^{−y} y²/2
    //   Q22 = σ² a² [1 − e^{−y}(1 − y + y²/2)]
    let y = 2.0 * ah;
    let ey = (-y).exp();
    let s2 = std_m * std_m;
    let q11 = s2 * one_minus_exp_times_quadratic(y);
    let q12 = s2 * a * ey * 0.5 * y * y;
    let q22 = s2 * a * a * (-(-y).exp_m1() + ey * y * (1.0 - 0.5 * y));
    (phi, [[q11, q12], [q12, q22]])
}

/// Stationary critically damped second-order Gauss-Markov samples at spacing `dt_s`: the
/// `(position, velocity)` state, in m and m/s (MODEL.md §4; formulas in the module docs).
///
/// Position variance σ², velocity variance `σ²/τc²`, autocorrelation `e⁻¹` at lag
/// `correlation_s`. Exactly discretised and started from the stationary distribution, so every
/// sample has the stationary law. Draws exactly `2n` standard normals from `rng`, whatever σ
/// and τ are (common random numbers across sweeps).
pub fn gauss_markov2_states(
    n: usize,
    dt_s: f64,
    std_m: f64,
    correlation_s: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<[f64; 2]> {
    GaussMarkov2Step::new(dt_s, std_m, correlation_s).series(n, rng)
}

/// The position of [`gauss_markov2_states`]: the smooth default random error (MODEL.md §4).
pub fn gauss_markov2_series(
    n: usize,
    dt_s: f64,
    std_m: f64,
    correlation_s: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<f64> {
    gauss_markov2_states(n, dt_s, std_m, correlation_s, rng)
        .into_iter()
        .map(|s| s[0])
        .collect()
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
            if !(turb.std_m.is_finite() && turb.std_m >= 0.0) {
                return Err(TrajectoryError::InvalidParameter {
                    name: format!("motion.turbulence.{name}.std_m"),
                    value: turb.std_m,
                    why: "must be finite and non-negative",
                });
            }
            if !(turb.correlation_s.is_finite() && turb.correlation_s > 0.0) {
                return Err(TrajectoryError::InvalidParameter {
                    name: format!("motion.turbulence.{name}.correlation_s"),
                    value: turb.correlation_s,
                    why: "must be finite and positive",
                });
            }
            // At least 200 Hz, and ten samples per time constant τc so the process is resolved;
            // the cap bounds memory for pathological correlation times.
            let tau_c_s = gauss_markov2_time_constant_s(turb.correlation_s);
            let grid_rate_hz = (10.0 / tau_c_s).clamp(200.0, 10_000.0);
            let n = (duration_s * grid_rate_hz).ceil() as usize + 1;
            let dt_s = duration_s / (n - 1) as f64;
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(STREAM_TURBULENCE[axis]);
            let values = gauss_markov2_series(n, dt_s, turb.std_m, turb.correlation_s, &mut rng);
            let t: Vec<f64> = (0..n).map(|i| i as f64 * dt_s).collect();
            turbulence[axis] = Some(CubicSpline::new(&t, &values)?);
        }
        Ok(Self {
            model: model.clone(),
            speed_mps,
            altitude_m,
            duration_s,
            turbulence,
        })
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

    /// The true APC position `P(t)`, metres.
    pub fn position_m(&self, t_s: f64) -> [f64; 3] {
        let nom = nominal_position_m(t_s, self.speed_mps, self.altitude_m);
        let d = self.deviation_m(t_s);
        [nom[0] + d[0], nom[1] + d[1], nom[2] + d[2]]
    }

    /// The true track at the given times.
    pub fn sample(&self, t_s: &[f64]) -> Track {
        Track {
            t_s: t_s.to_vec(),
            position_m: t_s.iter().map(|&t| self.position_m(t)).collect(),
        }
    }
}

/// The seed paper's true cross-track motion `3 sin(0.2πt) + 2 sin(0.8πt)` m (MODEL.md §1),
/// shared by the unit tests of the navigation stages.
#[cfg(test)]
pub(crate) fn seed_model() -> MotionModel {
    MotionModel {
        cross_track: vec![
            Sinusoid {
                amplitude_m: 3.0,
                frequency_hz: 0.1,
                phase_rad: 0.0,
            },
            Sinusoid {
                amplitude_m: 2.0,
                frequency_hz: 0.4,
                phase_rad: 0.0,
            },
        ],
        ..MotionModel::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use super::seed_model;

    #[test]
    fn spline_reproduces_cubics_exactly() {
        // Not-a-knot is exact for cubics, on any spacing and beyond the ends.
        let f = |t: f64| 2.0 - 0.5 * t + 0.3 * t * t - 0.07 * t * t * t;
        for n in [2usize, 3, 4, 5, 20] {
            let t: Vec<f64> = (0..n)
                .map(|i| 0.3 * i as f64 + 0.01 * (i * i) as f64)
                .collect();
            let y: Vec<f64> = t.iter().map(|&t| f(t)).collect();
            let sp = CubicSpline::new(&t, &y).unwrap();
            for k in 0..200 {
                let tt = -0.2 + 0.01 * k as f64;
                let exact = if n == 2 {
                    y[0] + (y[1] - y[0]) * (tt - t[0]) / (t[1] - t[0])
                } else if n == 3 {
                    // Three points fix a parabola only: compare against it.
                    let l0 = (tt - t[1]) * (tt - t[2]) / ((t[0] - t[1]) * (t[0] - t[2]));
                    let l1 = (tt - t[0]) * (tt - t[2]) / ((t[1] - t[0]) * (t[1] - t[2]));
                    let l2 = (tt - t[0]) * (tt - t[1]) / ((t[2] - t[0]) * (t[2] - t[1]));
                    l0 * y[0] + l1 * y[1] + l2 * y[2]
                } else {
                    f(tt)
                };
                let err = (sp.eval(tt) - exact).abs();
                assert!(
                    err < 1e-12,
                    "n = {n}, t = {tt}: error {err:e}, expected < 1e-12"
                );
            }
        }
    }

    #[test]
    fn spline_rejects_bad_series() {
        assert_eq!(
            CubicSpline::new(&[], &[]),
            Err(TrajectoryError::EmptySeries)
        );
        assert!(matches!(
            CubicSpline::new(&[0.0, 1.0, 1.0], &[0.0, 1.0, 2.0]),
            Err(TrajectoryError::NotIncreasing { index: 2, .. })
        ));
        assert!(matches!(
            CubicSpline::new(&[0.0, 1.0], &[0.0]),
            Err(TrajectoryError::LengthMismatch { .. })
        ));
        let one = CubicSpline::new(&[1.0], &[4.0]).unwrap();
        assert_eq!(one.eval(-3.0), 4.0);
    }

    /// Test 5: cubic against linear interpolation of the seed motion sampled at 50 Hz.
    ///
    /// Linear: error `≤ h²/8 max|f″|`, reached near the curvature peaks. Cubic spline:
    /// `≤ (5/384) h⁴ max|f⁗|` (Hall & Meyer, for the complete spline; not-a-knot matches it
    /// away from the ends, and at the ends f⁗ of the seed's sines is zero).
    #[test]
    fn cubic_interpolation_of_seed_motion_beats_linear_by_orders_of_magnitude() {
        let truth = TrueTrajectory::new(&seed_model(), 150.0, 5000.0, 30.0, 1).unwrap();
        let h_s = 1.0 / 50.0;
        let n = sample_count(30.0, 50.0);
        let t_imu: Vec<f64> = (0..n).map(|i| i as f64 / 50.0).collect();
        let y_imu: Vec<f64> = t_imu.iter().map(|&t| truth.deviation_m(t)[1]).collect();
        let t_eval = pulse_times_s(18_001, 600.0);
        // Dense evaluation between pulses too, so the maxima are not missed.
        let t_dense: Vec<f64> = (0..300_001).map(|i| i as f64 * 1e-4).collect();
        let cubic = interpolate_cubic_scalar(&t_imu, &y_imu, &t_dense).unwrap();
        let linear = interpolate_linear_scalar(&t_imu, &y_imu, &t_dense).unwrap();
        let (mut max_c, mut max_l, mut max_f2, mut max_f4) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let (w1, w2) = (0.2 * PI, 0.8 * PI);
        for (i, &t) in t_dense.iter().enumerate() {
            let y = truth.deviation_m(t)[1];
            max_c = max_c.max((cubic[i] - y).abs());
            max_l = max_l.max((linear[i] - y).abs());
            let f2 = -3.0 * w1.powi(2) * (w1 * t).sin() - 2.0 * w2.powi(2) * (w2 * t).sin();
            let f4 = 3.0 * w1.powi(4) * (w1 * t).sin() + 2.0 * w2.powi(4) * (w2 * t).sin();
            max_f2 = max_f2.max(f2.abs());
            max_f4 = max_f4.max(f4.abs());
        }
        let linear_bound = h_s * h_s / 8.0 * max_f2;
        let cubic_bound = 5.0 / 384.0 * h_s.powi(4) * max_f4;
        println!(
            "seed motion at 50 Hz: linear max error {:.4} mm (bound h²/8·max|f″| = {:.4} mm), \
             cubic max error {:.4} µm (bound 5/384·h⁴·max|f⁗| = {:.4} µm), {} pulse times",
            max_l * 1e3,
            linear_bound * 1e3,
            max_c * 1e6,
            cubic_bound * 1e6,
            t_eval.len()
        );
        assert!(
            max_l <= linear_bound * 1.000_001 && max_l > 0.8 * linear_bound,
            "linear max error {:.4} mm, expected just below the bound {:.4} mm (MODEL.md: 0.6 mm)",
            max_l * 1e3,
            linear_bound * 1e3
        );
        // MODEL.md §4 quotes 0.6 mm; the bound and the measurement are 0.69 mm.
        assert!(
            (0.5e-3..0.75e-3).contains(&max_l),
            "linear max error {:.4} mm, expected ≈ 0.6–0.7 mm (MODEL.md §4)",
            max_l * 1e3
        );
        assert!(
            max_c <= cubic_bound,
            "cubic max error {:.4} µm, expected ≤ {:.4} µm",
            max_c * 1e6,
            cubic_bound * 1e6
        );
        assert!(
            max_c < max_l / 1000.0,
            "cubic {max_c:e} m is not 1000× below linear {max_l:e} m"
        );
    }

    #[test]
    fn turbulence_is_seeded_per_axis_and_has_its_std() {
        let mut model = seed_model();
        model.turbulence = [
            Some(Turbulence {
                std_m: 0.5,
                correlation_s: 2.0,
            }),
            None,
            Some(Turbulence {
                std_m: 0.2,
                correlation_s: 1.0,
            }),
        ];
        let a = TrueTrajectory::new(&model, 150.0, 5000.0, 2000.0, 7).unwrap();
        let b = TrueTrajectory::new(&model, 150.0, 5000.0, 2000.0, 7).unwrap();
        let c = TrueTrajectory::new(&model, 150.0, 5000.0, 2000.0, 8).unwrap();
        assert_eq!(a.position_m(12.345), b.position_m(12.345));
        assert_ne!(a.position_m(12.345), c.position_m(12.345));
        // Changing z's turbulence must not change x's draws (separate streams).
        let mut model_z = model.clone();
        model_z.turbulence[2] = Some(Turbulence {
            std_m: 3.0,
            correlation_s: 5.0,
        });
        let d = TrueTrajectory::new(&model_z, 150.0, 5000.0, 2000.0, 7).unwrap();
        assert_eq!(a.deviation_m(12.345)[0], d.deviation_m(12.345)[0]);
        // Sample std of x over 1000 correlation times: relative MC error ≈ sqrt(τ/T) ≈ 3 %.
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|i| a.deviation_m(i as f64 * 0.01)[0]).collect();
        let std = (xs.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt();
        assert!(
            (std - 0.5).abs() < 0.5 * 0.12,
            "turbulence std {std:.4} m, expected 0.5 m ± 12 %"
        );
        // Smooth (second-order): the 10 ms difference quotient has variance
        // 2σ²(1 − ρ(h))/h² ≈ σ²/τc², not the first-order 2σ²/(τ h) (≈ (5 m/s)² here). The
        // samples are grid points (200 Hz grid), so this is exact. Relative MC error of that
        // variance ≈ sqrt(2 ∫ρ_v² / T) = sqrt(τc / T) ≈ 2.2 %, i.e. 1.1 % on the std; allow 5 %.
        let h = 0.01;
        let rho_h = gauss_markov2_autocorrelation(h, 2.0);
        let v_expected = 0.5 * (2.0 * (1.0 - rho_h)).sqrt() / h;
        let v_first_order = 0.5 * (2.0 * (1.0 - (-h / 2.0f64).exp())).sqrt() / h;
        let v_std =
            (xs.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt() / h;
        println!(
            "turbulence (σ = 0.5 m, τ = 2 s): std {std:.4} m; 10 ms velocity std {v_std:.4} m/s \
             (second-order theory {v_expected:.4} m/s, σ/τc = {:.4}; first-order would be \
             {v_first_order:.3} m/s)",
            0.5 / gauss_markov2_time_constant_s(2.0)
        );
        assert!(
            (v_std / v_expected - 1.0).abs() < 0.05,
            "turbulence 10 ms velocity std {v_std:.4} m/s, expected {v_expected:.4} m/s ± 5 %"
        );
    }

    /// `P(3, y) = 1 − e^{−y}(1 + y + y²/2)`: the small-y series meets the direct form at the
    /// switch (y = 1) and tends to y³/6; the exact step's noise is then positive definite
    /// with its continuous-time limits `Q ≈ q [[h³/3, h²/2], [h²/2, h]]`, q = 4σ²/τc³.
    #[test]
    fn gauss_markov2_step_noise_is_accurate_at_small_steps() {
        let below = one_minus_exp_times_quadratic(1.0 - 1e-12);
        let direct = 1.0 - (-1.0f64).exp() * 2.5;
        assert!(
            (below / direct - 1.0).abs() < 1e-11,
            "series {below:e} at y → 1⁻, direct {direct:e}"
        );
        let y = 1e-6;
        let p3 = one_minus_exp_times_quadratic(y);
        assert!(
            (p3 / (y * y * y / 6.0 * (1.0 - 0.75 * y)) - 1.0).abs() < 1e-12,
            "P(3, {y}) = {p3:e}, expected ≈ y³/6 (1 − 3y/4) = {:e}",
            y * y * y / 6.0 * (1.0 - 0.75 * y)
        );
        let (sigma, tau) = (0.1, 10.0);
        let a = 1.0 / gauss_markov2_time_constant_s(tau);
        let q = 4.0 * sigma * sigma * a.powi(3);
        let h = 1e-4;
        let st = GaussMarkov2Step::new(h, sigma, tau);
        let (q11, q12, q22) = (
            st.l11 * st.l11,
            st.l11 * st.l21,
            st.l21 * st.l21 + st.l22 * st.l22,
        );
        for (name, got, want) in [
            ("Q11", q11, q * h.powi(3) / 3.0),
            ("Q12", q12, q * h * h / 2.0),
            ("Q22", q22, q * h),
        ] {
            assert!(
                (got / want - 1.0).abs() < 1e-3,
                "{name} = {got:e} at h = {h} s, expected ≈ {want:e} (continuous-time limit)"
            );
        }
        assert!(st.l22 > 0.0, "Q is singular at h = {h} s");
    }

    #[test]
    fn invalid_parameters_are_refused_with_their_names() {
        let err = TrueTrajectory::new(&seed_model(), 150.0, 5000.0, 0.0, 1).unwrap_err();
        assert!(err.to_string().contains("platform.duration_s"), "{err}");
        let mut m = seed_model();
        m.turbulence[1] = Some(Turbulence {
            std_m: 1.0,
            correlation_s: 0.0,
        });
        let err = TrueTrajectory::new(&m, 150.0, 5000.0, 30.0, 1).unwrap_err();
        assert!(
            err.to_string().contains("turbulence.y.correlation_s"),
            "{err}"
        );
    }
}
