//! # Loosely coupled Kalman filter and Rauch-Tung-Striebel smoother (`imu+geostar-rts`)
//!
//! The IMU track is the reference; the filter estimates the IMU's **position error** `e(t)` on
//! each axis from the aid − IMU differences, and the corrected track is `IMU(t) − ê(t)`. Axes
//! are independent (the sensor model has no cross-axis terms), so each runs its own filter.
//!
//! ## State model, per axis
//! `e(t) = e_sys(t) + e_rand(t)` (MODEL.md §4, [`crate::sensors`]):
//! - **Systematic part**: three states, position, rate and acceleration of `e_sys`, with
//!   `Φ = [[1, h, h²/2], [0, 1, h], [0, 0, 1]]` and **no process noise**. The scene declares
//!   `e_sys = c0 + c1 t + c2 t²` exactly, and that is a constant-acceleration trajectory: a
//!   jerk noise would only model an error the scene does not have, and would cost accuracy
//!   (the filter would forget old epochs). With zero noise and a diffuse prior the filter is
//!   the weighted least-squares quadratic fit, so `imu+geostar-rts` reduces to the seed
//!   paper's `imu+geostar` when the IMU has no random part (the test
//!   `rts_equals_the_ls_fit_for_a_polynomial_imu_error` checks it seed by seed). The
//!   inertial IMU (`imu.model = "inertial"`), whose random walks do need process noise, has
//!   its own error-state filter ([`super::inertial_rts`]).
//!   Prior: zero mean, standard deviations 10³ m, 10² m/s, 10 m/s², far above any drift over
//!   a flight, so the prior weighs ≲ 10⁻⁶ against the data (diffuse).
//! - **Random part**, matching the kind the scene declares (`imu.random_kind`):
//!   - `gauss-markov` (second order): two states, position and velocity, with the exact
//!     discretisation of [`crate::numerics::gauss_markov::gauss_markov2_discrete`] (the simulator's own
//!     formulas), prior the stationary `P∞ = σ² diag(1, 1/τc²)`;
//!   - `gauss-markov-1`: one state, `Φ = e^{−h/τ}`, `Q = σ²(1 − Φ²)`, prior σ²;
//!   - `white`: no state. White IMU noise at an epoch is measurement-like: it adds σ² to the
//!     measurement variance. (Aid epochs fall on IMU samples here, so the interpolated IMU
//!     value at an epoch is one sample.) It stays in the corrected track at the pulse times,
//!     where the reported σ adds it back.
//!   - A zero `random_std_m` drops the random states.
//! - **Measurements**: at each aid epoch, `z = aid − IMU(t_epoch) = −(e_sys + e_rand) + n`,
//!   so `H = −[1, 0, 0, 1, 0]` (the random position, when there is one). `n` is white with the
//!   scene's GEOSTAR variance on x and y, the altimeter's std² on z, floored at (1 mm)² so that
//!   noise-free aids keep the covariances positive definite.
//!
//! ## Numerics
//! - Forward: predict `P⁻ = Φ P Φᵀ + Q`, update in **Joseph form**
//!   `P = (I − KH) P⁻ (I − KH)ᵀ + K R Kᵀ`, every covariance symmetrised after each step.
//! - Backward (RTS): `C_k = P_k Φᵀ (P⁻_{k+1})⁻¹` by a Cholesky solve (no explicit inverse),
//!   `x̂ˢ_k = x̂_k + C_k (x̂ˢ_{k+1} − x̂⁻_{k+1})`, and the covariance in its sum-of-squares form
//!   `Pˢ_k = (I − C_k Φ) P_k (I − C_k Φ)ᵀ + C_k Q Cᵀ_k + C_k Pˢ_{k+1} Cᵀ_k`, algebraically
//!   equal to the textbook `P_k + C_k (Pˢ_{k+1} − P⁻_{k+1}) Cᵀ_k` but a sum of positive
//!   semi-definite terms.
//! - **Pulse times**: a pulse at `t ∈ [t_k, t_{k+1})` is a node without a measurement. Adding
//!   such a node to the smoother changes no other node (the exact discretisation composes:
//!   `Φ(h₁ + h₂) = Φ(h₂) Φ(h₁)`, `Q(h₁ + h₂) = Φ(h₂) Q(h₁) Φ(h₂)ᵀ + Q(h₂)`), so its smoothed
//!   state is one RTS step from node `k + 1` with the filtered state predicted from `t_k`:
//!   the exact smoother on the union of epochs and pulse times, with the state's own dynamics
//!   (no cubic or linear interpolation of the estimate). Before the first epoch the filter
//!   starts with its prior at the earliest pulse; after the last one the smoothed state is
//!   predicted forward.
//! - The reported 1σ of the corrected track is `sqrt(H Pˢ(t) Hᵀ)` (plus σ² for white IMU
//!   noise): the posterior std of `e(t)`, which is what is left in `IMU(t) − ê(t)`.
//!
//! ## References
//! - Rauch, Tung & Striebel, "Maximum likelihood estimates of linear dynamic systems",
//!   AIAA J. 3(8), 1965.
//! - Gelb (ed.), *Applied Optimal Estimation*, MIT Press 1974, §4.2 (Kalman filter), §5.3
//!   (fixed-interval smoother), §3.8 (Gauss-Markov models).
//! - Bucy & Joseph, *Filtering for Stochastic Processes*, 1968 (the Joseph form).
//! - Särkkä, *Bayesian Filtering and Smoothing*, CUP 2013, §8.2 (RTS smoother).

use crate::numerics::gauss_markov::{gauss_markov2_discrete_tc, gauss_markov2_time_constant_s};
use crate::scene::{AltimeterConfig, GeostarConfig, ImuConfig, InertialErrors, RandomKind};
use nalgebra::{SMatrix, SVector};

/// What the Kalman/RTS fusion assumes about the sensors: the error models the scene declares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorModel {
    pub imu_random_kind: RandomKind,
    pub imu_random_std_m: f64,
    pub imu_random_correlation_s: f64,
    pub geostar_variance_m2: f64,
    pub altimeter_std_m: f64,
    /// With `imu.model = "inertial"`: the IMU's specification, which `imu+geostar-rts` filters
    /// with instead of the polynomial model ([`super::inertial_rts`]).
    pub inertial: Option<InertialErrors>,
}

impl SensorModel {
    /// The model of the scene's sensors (the filter shares the simulator's model).
    pub fn new(imu: &ImuConfig, geostar: &GeostarConfig, altimeter: &AltimeterConfig) -> Self {
        Self {
            imu_random_kind: imu.random_kind,
            imu_random_std_m: imu.random_std_m,
            imu_random_correlation_s: imu.random_correlation_s,
            geostar_variance_m2: geostar.variance_m2,
            altimeter_std_m: altimeter.std_m,
            inertial: imu.inertial,
        }
    }
}

/// Prior standard deviations of the systematic part (position, rate, acceleration): diffuse.
const PRIOR_STD: [f64; 3] = [1e3, 1e2, 10.0];
/// Floor of the measurement variance, m² (1 mm): keeps covariances positive definite.
const MIN_MEASUREMENT_VARIANCE_M2: f64 = 1e-6;

/// The random part of the IMU error as the filter models it.
#[derive(Debug, Clone, Copy)]
enum Coloured {
    None,
    First {
        std_m: f64,
        correlation_s: f64,
    },
    /// `time_constant_s` is `τc = τ / x₀` (see [`crate::numerics::gauss_markov`]).
    Second {
        std_m: f64,
        time_constant_s: f64,
    },
}

/// The smoothed IMU position error of one axis at the evaluation times.
pub(crate) struct AxisSmooth {
    pub error_m: Vec<f64>,
    pub sigma_m: Vec<f64>,
}

/// Why the smoother could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RtsError {
    #[error("no aid epochs to filter")]
    NoEpochs,
    #[error(
        "aid epochs must be finite and strictly increasing, but t[{index}] = {t1} follows {t0}"
    )]
    NotIncreasing { index: usize, t0: f64, t1: f64 },
    #[error("evaluation times must be finite and increasing")]
    BadEvalTimes,
    #[error("the predicted covariance at t = {t_s} s is not positive definite")]
    NotPositiveDefinite { t_s: f64 },
}

/// Smooths one axis: `z[k] = aid − IMU` at `epochs_t_s[k]`, aid noise variance
/// `aid_variance_m2`, evaluated at the increasing times `eval_t_s`.
pub(crate) fn smooth_axis(
    model: &SensorModel,
    epochs_t_s: &[f64],
    z_m: &[f64],
    aid_variance_m2: f64,
    eval_t_s: &[f64],
) -> Result<AxisSmooth, RtsError> {
    let std_m = model.imu_random_std_m;
    let (coloured, white_m2) = match model.imu_random_kind {
        _ if std_m == 0.0 => (Coloured::None, 0.0),
        RandomKind::White => (Coloured::None, std_m * std_m),
        RandomKind::GaussMarkov1 => (
            Coloured::First {
                std_m,
                correlation_s: model.imu_random_correlation_s,
            },
            0.0,
        ),
        RandomKind::GaussMarkov => (
            Coloured::Second {
                std_m,
                time_constant_s: gauss_markov2_time_constant_s(model.imu_random_correlation_s),
            },
            0.0,
        ),
    };
    let r_m2 = (aid_variance_m2 + white_m2).max(MIN_MEASUREMENT_VARIANCE_M2);
    let mut out = match coloured {
        Coloured::None => Smoother::<3>::new(coloured).run(epochs_t_s, z_m, r_m2, eval_t_s),
        Coloured::First { .. } => Smoother::<4>::new(coloured).run(epochs_t_s, z_m, r_m2, eval_t_s),
        Coloured::Second { .. } => {
            Smoother::<5>::new(coloured).run(epochs_t_s, z_m, r_m2, eval_t_s)
        }
    }?;
    if white_m2 > 0.0 {
        for s in &mut out.sigma_m {
            *s = (*s * *s + white_m2).sqrt();
        }
    }
    Ok(out)
}

type Mat<const N: usize> = SMatrix<f64, N, N>;
type Vector<const N: usize> = SVector<f64, N>;

/// The filter and smoother for a state of size `N` (3 systematic + 0, 1 or 2 random states).
struct Smoother<const N: usize> {
    coloured: Coloured,
    /// `H = −[1, 0, 0, 1, 0]` (truncated to `N`): the measurement is minus the total error.
    h: Vector<N>,
}

fn symmetrise<const N: usize>(p: &Mat<N>) -> Mat<N> {
    (p + p.transpose()) * 0.5
}

impl<const N: usize> Smoother<N> {
    fn new(coloured: Coloured) -> Self {
        let extra = match coloured {
            Coloured::None => 0,
            Coloured::First { .. } => 1,
            Coloured::Second { .. } => 2,
        };
        assert_eq!(
            N,
            3 + extra,
            "state size {N} does not match the random model {coloured:?}"
        );
        let mut h = Vector::<N>::zeros();
        h[0] = -1.0;
        if N > 3 {
            h[3] = -1.0;
        }
        Self { coloured, h }
    }

    /// Exact transition and process noise over `h_s` (block diagonal).
    fn transition(&self, h_s: f64) -> (Mat<N>, Mat<N>) {
        let mut phi = Mat::<N>::identity();
        let mut q = Mat::<N>::zeros();
        phi[(0, 1)] = h_s;
        phi[(0, 2)] = 0.5 * h_s * h_s;
        phi[(1, 2)] = h_s;
        match self.coloured {
            Coloured::None => {}
            Coloured::First {
                std_m,
                correlation_s,
            } => {
                let a = (-h_s / correlation_s).exp();
                phi[(3, 3)] = a;
                q[(3, 3)] = std_m * std_m * (1.0 - a * a).max(0.0);
            }
            Coloured::Second {
                std_m,
                time_constant_s,
            } => {
                let (p2, q2) = gauss_markov2_discrete_tc(h_s, std_m, time_constant_s);
                for i in 0..2 {
                    for j in 0..2 {
                        phi[(3 + i, 3 + j)] = p2[i][j];
                        q[(3 + i, 3 + j)] = q2[i][j];
                    }
                }
            }
        }
        (phi, q)
    }

    fn prior(&self) -> Mat<N> {
        let mut p = Mat::<N>::zeros();
        for (i, s) in PRIOR_STD.iter().enumerate() {
            p[(i, i)] = s * s;
        }
        match self.coloured {
            Coloured::None => {}
            Coloured::First { std_m, .. } => p[(3, 3)] = std_m * std_m,
            Coloured::Second {
                std_m,
                time_constant_s,
            } => {
                p[(3, 3)] = std_m * std_m;
                p[(4, 4)] = (std_m / time_constant_s).powi(2);
            }
        }
        p
    }

    /// `(P⁻)⁻¹ M` by Cholesky.
    fn solve(p_pred: &Mat<N>, m: &Mat<N>, t_s: f64) -> Result<Mat<N>, RtsError> {
        let chol = p_pred
            .cholesky()
            .ok_or(RtsError::NotPositiveDefinite { t_s })?;
        Ok(chol.solve(m))
    }

    fn run(
        &self,
        epochs_t_s: &[f64],
        z_m: &[f64],
        r_m2: f64,
        eval_t_s: &[f64],
    ) -> Result<AxisSmooth, RtsError> {
        let n_epochs = epochs_t_s.len();
        if n_epochs == 0 || z_m.len() != n_epochs {
            return Err(RtsError::NoEpochs);
        }
        for (i, w) in epochs_t_s.windows(2).enumerate() {
            if w[1] <= w[0] || !w[0].is_finite() || !w[1].is_finite() {
                return Err(RtsError::NotIncreasing {
                    index: i + 1,
                    t0: w[0],
                    t1: w[1],
                });
            }
        }
        if eval_t_s.iter().any(|t| !t.is_finite()) || eval_t_s.windows(2).any(|w| w[1] < w[0]) {
            return Err(RtsError::BadEvalTimes);
        }
        // Nodes: an optional measurement-free start at the first evaluation time, then the
        // epochs with their measurements.
        let mut node_t: Vec<f64> = Vec::with_capacity(n_epochs + 1);
        let mut node_z: Vec<Option<f64>> = Vec::with_capacity(n_epochs + 1);
        if let Some(&t0) = eval_t_s.first()
            && t0 < epochs_t_s[0]
        {
            node_t.push(t0);
            node_z.push(None);
        }
        node_t.extend_from_slice(epochs_t_s);
        node_z.extend(z_m.iter().map(|&z| Some(z)));
        let n = node_t.len();

        // Forward Kalman filter (Joseph form).
        let mut x_pred = vec![Vector::<N>::zeros(); n];
        let mut p_pred = vec![Mat::<N>::zeros(); n];
        let mut x_filt = vec![Vector::<N>::zeros(); n];
        let mut p_filt = vec![Mat::<N>::zeros(); n];
        let (mut x, mut p) = (Vector::<N>::zeros(), self.prior());
        let eye = Mat::<N>::identity();
        for k in 0..n {
            if k > 0 {
                let (phi, q) = self.transition(node_t[k] - node_t[k - 1]);
                x = phi * x;
                p = symmetrise(&(phi * p * phi.transpose() + q));
            }
            x_pred[k] = x;
            p_pred[k] = p;
            if let Some(z) = node_z[k] {
                let ph = p * self.h;
                let s = self.h.dot(&ph) + r_m2;
                let gain = ph / s;
                x += gain * (z - self.h.dot(&x));
                let a = eye - gain * self.h.transpose();
                p = symmetrise(&(a * p * a.transpose() + gain * gain.transpose() * r_m2));
            }
            x_filt[k] = x;
            p_filt[k] = p;
        }

        // Backward RTS pass.
        let mut x_s = x_filt.clone();
        let mut p_s = p_filt.clone();
        let mut gain_s = vec![Mat::<N>::zeros(); n];
        for k in (0..n - 1).rev() {
            let (phi, q) = self.transition(node_t[k + 1] - node_t[k]);
            // C = P Φᵀ (P⁻)⁻¹ = ((P⁻)⁻¹ Φ P)ᵀ, P and P⁻ symmetric.
            let c = Self::solve(&p_pred[k + 1], &(phi * p_filt[k]), node_t[k + 1])?.transpose();
            gain_s[k] = c;
            x_s[k] = x_filt[k] + c * (x_s[k + 1] - x_pred[k + 1]);
            let a = eye - c * phi;
            p_s[k] = symmetrise(
                &(a * p_filt[k] * a.transpose()
                    + c * q * c.transpose()
                    + c * p_s[k + 1] * c.transpose()),
            );
        }

        // The evaluation times as measurement-free nodes (see the module docs), in the
        // Bryson-Frazier form of the same RTS step, which needs only vectors per pulse. For
        // `t_k < t < t_{k+1}`, `Φ₁ = Φ(t − t_k)`, `Q₁ = Q(t − t_k)`, `Φ₂ = Φ(t_{k+1} − t)`:
        //   x̂ˢ(t) = Φ₁ x̂ˢ_k + Q₁ Φ₂ᵀ λ,  λ = (P⁻_{k+1})⁻¹ (x̂ˢ_{k+1} − x̂⁻_{k+1}),
        //   H Pˢ(t) Hᵀ = uᵀ Pˢ_k u + Hᵀ Q₁ H − 2 wᵀ M C_kᵀ u − wᵀ M w,
        // with u = Φ₁ᵀ Hᵀ, w = (P⁻_{k+1})⁻¹ Φ₂ Q₁ Hᵀ, M = P⁻_{k+1} − Pˢ_{k+1}: substituting
        // C(t) = Φ₁ C_k + Q₁ Φ₂ᵀ (P⁻_{k+1})⁻¹ into the RTS step from node k + 1.
        let mut error_m = Vec::with_capacity(eval_t_s.len());
        let mut sigma_m = Vec::with_capacity(eval_t_s.len());
        type Interval<const N: usize> = (
            usize,
            nalgebra::Cholesky<f64, nalgebra::Const<N>>,
            Vector<N>,
            Mat<N>,
        );
        let mut interval: Option<Interval<N>> = None;
        for &t in eval_t_s {
            // Last node at or before t (the first node is at or before every t).
            let k = node_t.partition_point(|&tn| tn <= t).max(1) - 1;
            let (x_t, var_t) = if t == node_t[k] {
                (x_s[k], self.h.dot(&(p_s[k] * self.h)))
            } else if k == n - 1 || t < node_t[k] {
                // Beyond the last node: predict the smoothed state with the dynamics.
                let (phi, q) = self.transition(t - node_t[k]);
                let p = phi * p_s[k] * phi.transpose() + q;
                (phi * x_s[k], self.h.dot(&(p * self.h)))
            } else {
                if interval.as_ref().is_none_or(|iv| iv.0 != k) {
                    let chol = p_pred[k + 1]
                        .cholesky()
                        .ok_or(RtsError::NotPositiveDefinite { t_s: node_t[k + 1] })?;
                    let lambda = chol.solve(&(x_s[k + 1] - x_pred[k + 1]));
                    let m = p_pred[k + 1] - p_s[k + 1];
                    interval = Some((k, chol, lambda, m));
                }
                let (_, chol, lambda, m) = interval.as_ref().expect("set above");
                let (phi1, q1) = self.transition(t - node_t[k]);
                let (phi2, _) = self.transition(node_t[k + 1] - t);
                let x = phi1 * x_s[k] + q1 * (phi2.transpose() * lambda);
                let u = phi1.transpose() * self.h;
                let q1h = q1 * self.h;
                let w = chol.solve(&(phi2 * q1h));
                let var = u.dot(&(p_s[k] * u)) + self.h.dot(&q1h)
                    - 2.0 * w.dot(&(m * (gain_s[k].transpose() * u)))
                    - w.dot(&(m * w));
                (x, var)
            };
            error_m.push(-self.h.dot(&x_t));
            sigma_m.push(var_t.max(0.0).sqrt());
        }
        Ok(AxisSmooth { error_m, sigma_m })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(kind: RandomKind, std_m: f64) -> SensorModel {
        SensorModel {
            imu_random_kind: kind,
            imu_random_std_m: std_m,
            imu_random_correlation_s: 10.0,
            geostar_variance_m2: 10.0,
            altimeter_std_m: 1.0,
            inertial: None,
        }
    }

    /// The exact discretisation composes, `Φ(h₁+h₂) = Φ(h₂)Φ(h₁)` and
    /// `Q(h₁+h₂) = Φ(h₂)Q(h₁)Φ(h₂)ᵀ + Q(h₂)`: what makes a pulse time a free smoother node.
    #[test]
    fn transitions_compose() {
        for kind in [RandomKind::GaussMarkov, RandomKind::GaussMarkov1] {
            let m = model(kind, 0.1);
            let (h1, h2) = (0.0731, 0.1269);
            let check = |err: f64, what: &str| {
                assert!(err < 1e-14, "{kind}: {what} composes with error {err:e}");
            };
            match kind {
                RandomKind::GaussMarkov => {
                    let s = Smoother::<5>::new(Coloured::Second {
                        std_m: m.imu_random_std_m,
                        time_constant_s: gauss_markov2_time_constant_s(m.imu_random_correlation_s),
                    });
                    let (p1, q1) = s.transition(h1);
                    let (p2, q2) = s.transition(h2);
                    let (p, q) = s.transition(h1 + h2);
                    check((p - p2 * p1).abs().max(), "Φ");
                    check((q - (p2 * q1 * p2.transpose() + q2)).abs().max() * 1e2, "Q");
                }
                _ => {
                    let s = Smoother::<4>::new(Coloured::First {
                        std_m: m.imu_random_std_m,
                        correlation_s: m.imu_random_correlation_s,
                    });
                    let (p1, q1) = s.transition(h1);
                    let (p2, q2) = s.transition(h2);
                    let (p, q) = s.transition(h1 + h2);
                    check((p - p2 * p1).abs().max(), "Φ");
                    check((q - (p2 * q1 * p2.transpose() + q2)).abs().max() * 1e2, "Q");
                }
            }
        }
    }

    /// Evaluating at the epochs returns the smoothed epoch states, and the free-node
    /// interpolation is continuous into them from either side.
    #[test]
    fn pulse_nodes_meet_the_epoch_nodes() {
        let m = model(RandomKind::GaussMarkov, 0.1);
        let epochs: Vec<f64> = (0..=20).map(|i| i as f64 * 0.2).collect();
        let z: Vec<f64> = epochs
            .iter()
            .map(|&t| -(0.1 * t + 0.01 * t * t) + (7.0 * t).sin())
            .collect();
        let t_eval = [1.0 - 1e-9, 1.0, 1.0 + 1e-9, 4.0, 4.1];
        let s = smooth_axis(&m, &epochs, &z, 10.0, &t_eval).unwrap();
        for j in [0, 2] {
            assert!(
                (s.error_m[j] - s.error_m[1]).abs() < 1e-7
                    && (s.sigma_m[j] - s.sigma_m[1]).abs() < 1e-7,
                "not continuous at an epoch: {:?} {:?}",
                s.error_m,
                s.sigma_m
            );
        }
        // Beyond the last epoch the uncertainty grows.
        assert!(s.sigma_m[4] > s.sigma_m[3], "{:?}", s.sigma_m);
    }
}
