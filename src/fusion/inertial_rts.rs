//! # Inertial error-state Kalman filter and RTS smoother (`imu+geostar-rts` with `imu.model = "inertial"`)
//!
//! With an inertial IMU the position error is not a polynomial plus a Gauss-Markov part
//! ([`super::rts`]) but the output of the strapdown error equations
//! ([`crate::sensors::inertial`]). This filter carries those equations as its state model, so
//! the gyro bias's cubic, the tilt's quadratic and the random walks are in the model rather
//! than left in the residual as in the paper's degree-2 fit. Loosely coupled, like
//! [`super::rts`]: the IMU track is the reference, the measurements are the aid − IMU
//! differences, the corrected track is `IMU(t) − δr̂(t)`.
//!
//! ## State model (18 states, coupled across axes)
//! `x = (δr, δv, δψ, b, ε, s)`, each per axis x, y, z of the local-level frame: position,
//! velocity and attitude error (roll, pitch, heading), accelerometer bias, gyro bias and
//! accelerometer scale-factor error. The continuous model is the simulator's (Groves §14.2):
//!
//! ```text
//! δṙ = δv
//! δv̇ = −[f×] δψ + b + diag(f) s + K δr + w_v      K = diag(−ω_s², −ω_s², 2ω_s²)
//! δψ̇ = ε + w_ψ
//! ḃ = ε̇ = ṡ = 0                                    (random constants)
//! ```
//!
//! with `w_v` white of PSD `VRW²`, `w_ψ` white of PSD `ARW²` per axis, and `−[f×] δψ = δψ × f`.
//!
//! ## What the filter knows, and what it does not
//! - The **structure** above and the **grade's specification**: the noise densities (VRW, ARW)
//!   and the magnitudes of the biases, scale factors and initial attitude errors, each used as
//!   the 1σ of a zero-mean random constant (a data sheet's "bias ≤ 1 mg" read as σ = 1 mg).
//!   Never their signs or values as means, never the truth.
//! - The **specific force** `f(t)` from the IMU's own log (what a real INS measures): the
//!   second difference of the logged positions plus `(0, 0, g)`, linearly interpolated and
//!   held constant over cells of at most [`CELL_S`]. The log is the truth plus `δr`, whose
//!   acceleration (≲ 0.01 m/s² for a tactical unit) is a second-order term in `δψ × f`.
//! - **Initial position and velocity errors**: diffuse (10³ m, 10² m/s), as the polynomial
//!   smoother's `c0`, `c1`. The simulator initialises the INS from the truth, but a filter that
//!   were told so would be told the truth at t = 0.
//! - The levelling structure of the presets (initial tilt = the tilt that cancels the
//!   horizontal accelerometer bias) is **not** given to the filter: tilt and bias have
//!   independent priors, so its prior on the horizontal acceleration error is √2 wider than
//!   the levelled truth. This makes it slightly pessimistic where the prior matters.
//! - Magnitudes configured as 0 are floored ([`PRIOR_FLOOR`]) so that every state keeps a
//!   positive variance; the floors are far below anything the aids resolve.
//!
//! ## Discretisation
//! Over a step `h` within one cell `F` is constant, and the transition and process noise are
//! the exact `Φ = e^{F h}` and `Q = ∫₀ʰ e^{Fτ} Q_c e^{Fᵀτ} dτ`, both as Taylor series:
//! `Q = Σ_n M_n h^{n+1}/(n+1)!` with `M_0 = Q_c`, `M_{n+1} = F M_n + M_n Fᵀ` (the derivatives
//! of the integrand at 0). `F` is nilpotent but for the Schuler terms (`ε → δψ → δv → δr` is
//! a chain of three; `ω_s² h²` ≈ 6e-10 at 20 ms), so [`SERIES_ORDER`] = 8 terms are exact to
//! rounding; the ARW's `g² q h⁵/20` position share is the `n = 4` term. Exact discretisation
//! composes, `Φ(h₁+h₂) = Φ(h₂)Φ(h₁)` and `Q(h₁+h₂) = Φ(h₂)Q(h₁)Φ(h₂)ᵀ + Q(h₂)`, so a node
//! added inside a cell changes no other node's estimate.
//!
//! ## Filter, smoother and the pulse times
//! Nodes are the cell boundaries and the aid epochs. Forward: predict, then one scalar Joseph
//! update per aid on the node (GEOSTAR x, y and the altimeter z are independent). Backward:
//! the RTS step of [`super::rts`], `C = P Φᵀ (P⁻)⁻¹` by Cholesky on `P⁻` scaled to unit
//! diagonal (the states span 10³ m to 10⁻¹⁰ rad/s), the smoothed covariance in its
//! sum-of-squares form.
//!
//! **Fast path (the pipeline's):** the pulse times, 30 per 20 ms cell at 600 Hz, are evaluated
//! from the bracketing nodes: `δr̂` by cubic Hermite interpolation of the smoothed `δr̂, δv̂`,
//! the 1σ linearly. The smoothed error is smooth at this scale: its fourth derivative is
//! `(δψ × f)''` ≈ `δψ f (2π f_m)²` ≲ 1 m/s⁴, so the Hermite error `h⁴/384 · δr⁗` is below
//! 1e-9 m at `h` = 20 ms; the random walks' share of the smoother's correction inside a cell
//! is of order `VRW h^{3/2}` ≈ 1e-6 m. **Exact reference:** [`smooth`] with
//! `exact = true` makes every evaluation time a node, the exact smoother on the union with
//! the same piecewise-constant model; `src/fusion/tests/inertial.rs` compares the two.
//!
//! ## References
//! - P. D. Groves, *Principles of GNSS, Inertial, and Multisensor Integrated Navigation
//!   Systems*, 2nd ed., Artech House 2013, §14.2 (INS error-state system model), §3.2.3 and
//!   §14.2.5 (exact discretisation; the series for `Q`), ch. 16 (loosely coupled integration).
//! - C. F. Van Loan, "Computing integrals involving the matrix exponential", *IEEE Trans.
//!   Autom. Control* 23(3), 1978 (the process-noise integral).
//! - Rauch, Tung & Striebel, *AIAA J.* 3(8), 1965; Särkkä, *Bayesian Filtering and Smoothing*,
//!   CUP 2013, §8.2.

use super::rts::RtsError;
use crate::scene::InertialErrors;
use crate::sensors::inertial::Mechanisation;
use crate::trajectory::Track;
use nalgebra::{SMatrix, SVector};

/// The state size: δr, δv, δψ, accelerometer bias, gyro bias, scale factor (3 each).
pub const STATES: usize = 18;
type Mat = SMatrix<f64, STATES, STATES>;
type Vector = SVector<f64, STATES>;

const R: usize = 0;
const V: usize = 3;
const PSI: usize = 6;
const BA: usize = 9;
const BG: usize = 12;
const SF: usize = 15;

/// The longest cell of constant specific force, s (the IMU interval of the paper's 50 Hz).
pub const CELL_S: f64 = 0.02;
/// Terms of the transition and process-noise series (module docs, "Discretisation").
pub const SERIES_ORDER: usize = 8;
/// Diffuse prior of the initial position and velocity errors (as [`super::rts`]).
const PRIOR_POSITION_STD_M: f64 = 1e3;
const PRIOR_VELOCITY_STD_MPS: f64 = 1e2;
/// Floors of the prior 1σ: tilt/heading (rad), accelerometer bias (m/s², 1 ng), gyro bias
/// (rad/s, 2e-5 °/h), scale factor (1e-3 ppm).
pub const PRIOR_FLOOR: [f64; 4] = [1e-9, 1e-8, 1e-10, 1e-9];
/// Times closer than this are one node, s.
const MERGE_S: f64 = 1e-9;
/// Floor of the measurement variance, m² (as [`super::rts`]).
const MIN_MEASUREMENT_VARIANCE_M2: f64 = 1e-6;

/// What the filter is configured with: the model structure's constants and the grade's
/// specification (module docs, "What the filter knows").
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorStateModel {
    prior_std: [f64; STATES],
    /// Diagonal of the white-noise PSD `Q_c` (VRW² on δv, ARW² on δψ).
    noise_psd: [f64; STATES],
    /// `K` of `δv̇ = K δr`: `(−ω_s², −ω_s², 2ω_s²)`.
    gravity_gradient: [f64; 3],
    gravity_mps2: f64,
}

impl ErrorStateModel {
    /// The model of an IMU of specification `spec` mechanised in `mech`.
    pub fn new(spec: &InertialErrors, mech: &Mechanisation) -> Self {
        let mut prior_std = [0.0; STATES];
        let mut noise_psd = [0.0; STATES];
        for i in 0..3 {
            prior_std[R + i] = PRIOR_POSITION_STD_M;
            prior_std[V + i] = PRIOR_VELOCITY_STD_MPS;
            prior_std[PSI + i] = spec.initial_attitude_error_rad[i].abs().max(PRIOR_FLOOR[0]);
            prior_std[BA + i] = spec.accel_bias_mps2[i].abs().max(PRIOR_FLOOR[1]);
            prior_std[BG + i] = spec.gyro_bias_rad_s[i].abs().max(PRIOR_FLOOR[2]);
            prior_std[SF + i] = spec.accel_scale_factor[i].abs().max(PRIOR_FLOOR[3]);
            noise_psd[V + i] = spec.accel_vrw_mps_per_sqrt_s[i].powi(2);
            noise_psd[PSI + i] = spec.gyro_arw_rad_per_sqrt_s[i].powi(2);
        }
        let w2 = mech.schuler_rad_s * mech.schuler_rad_s;
        Self {
            prior_std,
            noise_psd,
            gravity_gradient: [-w2, -w2, 2.0 * w2],
            gravity_mps2: mech.gravity_mps2,
        }
    }

    /// The dynamics matrix at specific force `f` (module docs, "State model").
    pub fn dynamics(&self, f: [f64; 3]) -> Mat {
        let mut a = Mat::zeros();
        for i in 0..3 {
            a[(R + i, V + i)] = 1.0;
            a[(V + i, R + i)] = self.gravity_gradient[i];
            a[(V + i, BA + i)] = 1.0;
            a[(V + i, SF + i)] = f[i];
            a[(PSI + i, BG + i)] = 1.0;
        }
        // δψ × f = −[f×] δψ.
        a[(V, PSI + 1)] = f[2];
        a[(V, PSI + 2)] = -f[1];
        a[(V + 1, PSI)] = -f[2];
        a[(V + 1, PSI + 2)] = f[0];
        a[(V + 2, PSI)] = f[1];
        a[(V + 2, PSI + 1)] = -f[0];
        a
    }

    /// `(Φ, Q)` over `h_s` at constant specific force `f`, by the series of the module docs.
    pub fn transition(&self, f: [f64; 3], h_s: f64) -> (Mat, Mat) {
        let a = self.dynamics(f);
        let ah = a * h_s;
        let mut phi = Mat::identity();
        let mut term = Mat::identity();
        let mut m = Mat::from_diagonal(&Vector::from(self.noise_psd));
        let mut q = m * h_s;
        let mut h_pow = h_s;
        let mut factorial = 1.0;
        for n in 1..=SERIES_ORDER {
            term = term * ah / n as f64;
            phi += term;
            let am = a * m;
            m = am + am.transpose();
            h_pow *= h_s;
            factorial *= (n + 1) as f64;
            q += m * (h_pow / factorial);
        }
        (phi, symmetrise(&q))
    }

    fn prior(&self) -> Mat {
        Mat::from_diagonal(&Vector::from(self.prior_std.map(|s| s * s)))
    }
}

fn symmetrise(p: &Mat) -> Mat {
    (p + p.transpose()) * 0.5
}

/// The aid − IMU differences of one axis: `z = aid − IMU = −δr + n` at `t_s`, noise variance
/// `variance_m2`.
#[derive(Debug, Clone, Copy)]
pub struct AxisAid<'a> {
    pub t_s: &'a [f64],
    pub z_m: &'a [f64],
    pub variance_m2: f64,
}

/// The smoothed IMU position error and its 1σ per axis at the evaluation times.
#[derive(Debug, Clone, PartialEq)]
pub struct InertialSmooth {
    pub error_m: Vec<[f64; 3]>,
    pub sigma_m: Vec<[f64; 3]>,
}

/// The specific force the IMU's own log implies: second differences of its positions plus
/// gravity, linear between samples, held at the ends.
struct SpecificForce<'a> {
    t_s: &'a [f64],
    accel_mps2: Vec<[f64; 3]>,
    gravity_mps2: f64,
}

impl<'a> SpecificForce<'a> {
    fn new(imu: &'a Track, gravity_mps2: f64) -> Self {
        let (t, p) = (&imu.t_s, &imu.position_m);
        let n = t.len();
        let mut accel_mps2 = vec![[0.0; 3]; n];
        if n >= 3 {
            for i in 1..n - 1 {
                let (h0, h1) = (t[i] - t[i - 1], t[i + 1] - t[i]);
                accel_mps2[i] = std::array::from_fn(|a| {
                    2.0 * ((p[i + 1][a] - p[i][a]) / h1 - (p[i][a] - p[i - 1][a]) / h0) / (h0 + h1)
                });
            }
            accel_mps2[0] = accel_mps2[1];
            accel_mps2[n - 1] = accel_mps2[n - 2];
        }
        Self {
            t_s: t,
            accel_mps2,
            gravity_mps2,
        }
    }

    fn at(&self, t: f64) -> [f64; 3] {
        let a = match self.t_s.len() {
            0 => [0.0; 3],
            1 => self.accel_mps2[0],
            n => {
                let k = self.t_s.partition_point(|&x| x <= t).clamp(1, n - 1) - 1;
                let s = ((t - self.t_s[k]) / (self.t_s[k + 1] - self.t_s[k])).clamp(0.0, 1.0);
                let (a0, a1) = (self.accel_mps2[k], self.accel_mps2[k + 1]);
                std::array::from_fn(|i| a0[i] + s * (a1[i] - a0[i]))
            }
        };
        [a[0], a[1], a[2] + self.gravity_mps2]
    }
}

/// One node: its time, the cell whose force acts on the step that ends here, and its aids.
struct Node {
    t_s: f64,
    aids: [Option<(f64, f64)>; 3],
}

/// The nodes (cell boundaries, epochs and, for the exact reference, the evaluation times),
/// merged within [`MERGE_S`], and each evaluation time's node (exact) or `None`.
fn build_nodes(
    t_lo: f64,
    t_hi: f64,
    n_cells: usize,
    aids: &[AxisAid; 3],
    eval_t_s: &[f64],
    exact: bool,
) -> (Vec<Node>, Vec<usize>) {
    enum Kind {
        Boundary,
        Aid(usize, f64, f64),
        Eval(usize),
    }
    let cell_s = (t_hi - t_lo) / n_cells as f64;
    let mut items: Vec<(f64, Kind)> = (0..=n_cells)
        .map(|c| {
            let t = if c == n_cells {
                t_hi
            } else {
                t_lo + c as f64 * cell_s
            };
            (t, Kind::Boundary)
        })
        .collect();
    for (axis, aid) in aids.iter().enumerate() {
        let r = aid.variance_m2.max(MIN_MEASUREMENT_VARIANCE_M2);
        items.extend(
            aid.t_s
                .iter()
                .zip(aid.z_m)
                .map(|(&t, &z)| (t, Kind::Aid(axis, z, r))),
        );
    }
    if exact {
        items.extend(
            eval_t_s
                .iter()
                .enumerate()
                .map(|(j, &t)| (t, Kind::Eval(j))),
        );
    }
    items.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut nodes: Vec<Node> = Vec::with_capacity(items.len());
    let mut eval_node = vec![0; if exact { eval_t_s.len() } else { 0 }];
    for (t, kind) in items {
        if nodes.last().is_none_or(|n| t - n.t_s > MERGE_S) {
            nodes.push(Node {
                t_s: t,
                aids: [None; 3],
            });
        }
        let k = nodes.len() - 1;
        match kind {
            Kind::Boundary => {}
            Kind::Aid(axis, z, r) => nodes[k].aids[axis] = Some((z, r)),
            Kind::Eval(j) => eval_node[j] = k,
        }
    }
    (nodes, eval_node)
}

/// `(P⁻)⁻¹ M` by Cholesky of `P⁻` scaled to unit diagonal.
fn solve_scaled(p_pred: &Mat, m: &Mat, t_s: f64) -> Result<Mat, RtsError> {
    let d = Vector::from_fn(|i, _| {
        let v = p_pred[(i, i)];
        if v > 0.0 { 1.0 / v.sqrt() } else { 0.0 }
    });
    if d.iter().any(|&x| x == 0.0 || !x.is_finite()) {
        return Err(RtsError::NotPositiveDefinite { t_s });
    }
    let dm = Mat::from_diagonal(&d);
    let chol = (dm * p_pred * dm)
        .cholesky()
        .ok_or(RtsError::NotPositiveDefinite { t_s })?;
    Ok(dm * chol.solve(&(dm * m)))
}

fn check_times(aids: &[AxisAid; 3], eval_t_s: &[f64]) -> Result<(), RtsError> {
    for aid in aids {
        if aid.t_s.is_empty() || aid.z_m.len() != aid.t_s.len() {
            return Err(RtsError::NoEpochs);
        }
        if !aid.t_s[0].is_finite() {
            return Err(RtsError::NotIncreasing {
                index: 0,
                t0: aid.t_s[0],
                t1: aid.t_s[0],
            });
        }
        for (i, w) in aid.t_s.windows(2).enumerate() {
            if w[1] <= w[0] || !w[1].is_finite() {
                return Err(RtsError::NotIncreasing {
                    index: i + 1,
                    t0: w[0],
                    t1: w[1],
                });
            }
        }
    }
    if eval_t_s.is_empty()
        || eval_t_s.iter().any(|t| !t.is_finite())
        || eval_t_s.windows(2).any(|w| w[1] < w[0])
    {
        return Err(RtsError::BadEvalTimes);
    }
    Ok(())
}

/// Smooths the inertial error state from the aids and evaluates `δr̂` and its 1σ at the
/// increasing times `eval_t_s`: by Hermite interpolation between the nodes (`exact = false`,
/// the fast path) or with every evaluation time a node (`exact = true`, the reference).
pub fn smooth(
    model: &ErrorStateModel,
    imu: &Track,
    aids: &[AxisAid; 3],
    eval_t_s: &[f64],
    exact: bool,
) -> Result<InertialSmooth, RtsError> {
    check_times(aids, eval_t_s)?;
    let firsts = aids.iter().map(|a| a.t_s[0]);
    let lasts = aids.iter().map(|a| a.t_s[a.t_s.len() - 1]);
    let t_lo = firsts.chain([eval_t_s[0]]).fold(f64::INFINITY, f64::min);
    let t_hi = lasts
        .chain([eval_t_s[eval_t_s.len() - 1]])
        .fold(f64::NEG_INFINITY, f64::max);
    let n_cells = (((t_hi - t_lo) / CELL_S).ceil() as usize).max(1);
    let cell_s = (t_hi - t_lo) / n_cells as f64;
    let force = SpecificForce::new(imu, model.gravity_mps2);
    let cell_force: Vec<[f64; 3]> = (0..n_cells)
        .map(|c| force.at(t_lo + (c as f64 + 0.5) * cell_s))
        .collect();
    let (nodes, eval_node) = build_nodes(t_lo, t_hi, n_cells, aids, eval_t_s, exact);
    let n = nodes.len();
    // The step into node k lies in the cell of its midpoint.
    let step = |k: usize| {
        let (t0, t1) = (nodes[k - 1].t_s, nodes[k].t_s);
        let c = if cell_s > 0.0 {
            (((0.5 * (t0 + t1) - t_lo) / cell_s) as usize).min(n_cells - 1)
        } else {
            0
        };
        model.transition(cell_force[c], t1 - t0)
    };

    // Forward Kalman filter, one scalar Joseph update per aid.
    let eye = Mat::identity();
    let mut x_pred = Vec::with_capacity(n);
    let mut p_pred = Vec::with_capacity(n);
    let mut x_filt = Vec::with_capacity(n);
    let mut p_filt = Vec::with_capacity(n);
    let (mut x, mut p) = (Vector::zeros(), model.prior());
    for (k, node) in nodes.iter().enumerate() {
        if k > 0 {
            let (phi, q) = step(k);
            x = phi * x;
            p = symmetrise(&(phi * p * phi.transpose() + q));
        }
        x_pred.push(x);
        p_pred.push(p);
        for (axis, aid) in node.aids.iter().enumerate() {
            let Some((z, r)) = *aid else { continue };
            // z = −δr_axis + n: H = −e_axis.
            let i = R + axis;
            let s = p[(i, i)] + r;
            let gain: Vector = p.column(i) * (-1.0 / s);
            x += gain * (z + x[i]);
            let mut a = eye;
            for row in 0..STATES {
                a[(row, i)] += gain[row];
            }
            p = symmetrise(&(a * p * a.transpose() + gain * gain.transpose() * r));
        }
        x_filt.push(x);
        p_filt.push(p);
    }

    // Backward RTS pass; only δr, δv and δr's variance are kept per node.
    let mut x_s = x_filt.clone();
    let mut p_s = p_filt[n - 1];
    let mut var_r = vec![[0.0; 3]; n];
    var_r[n - 1] = [0, 1, 2].map(|a| p_s[(R + a, R + a)]);
    for k in (0..n - 1).rev() {
        let (phi, q) = step(k + 1);
        let c = solve_scaled(&p_pred[k + 1], &(phi * p_filt[k]), nodes[k + 1].t_s)?.transpose();
        x_s[k] = x_filt[k] + c * (x_s[k + 1] - x_pred[k + 1]);
        let a = eye - c * phi;
        p_s = symmetrise(
            &(a * p_filt[k] * a.transpose() + c * q * c.transpose() + c * p_s * c.transpose()),
        );
        var_r[k] = [0, 1, 2].map(|a| p_s[(R + a, R + a)]);
    }
    let sigma = |k: usize| var_r[k].map(|v| v.max(0.0).sqrt());
    let position = |k: usize| [0, 1, 2].map(|a| x_s[k][R + a]);

    let (mut error_m, mut sigma_m) = (Vec::new(), Vec::new());
    for (j, &t) in eval_t_s.iter().enumerate() {
        if exact {
            error_m.push(position(eval_node[j]));
            sigma_m.push(sigma(eval_node[j]));
            continue;
        }
        let k = nodes
            .partition_point(|nd| nd.t_s <= t)
            .clamp(1, n.max(2) - 1)
            - 1;
        if n == 1 || (t - nodes[k].t_s).abs() <= MERGE_S {
            error_m.push(position(k));
            sigma_m.push(sigma(k));
            continue;
        }
        let h = nodes[k + 1].t_s - nodes[k].t_s;
        let s = ((t - nodes[k].t_s) / h).clamp(0.0, 1.0);
        let (s2, s3) = (s * s, s * s * s);
        let (h00, h10, h01, h11) = (
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            -2.0 * s3 + 3.0 * s2,
            s3 - s2,
        );
        let (a, b) = (&x_s[k], &x_s[k + 1]);
        error_m.push(std::array::from_fn(|i| {
            h00 * a[R + i] + h10 * h * a[V + i] + h01 * b[R + i] + h11 * h * b[V + i]
        }));
        let (sa, sb) = (sigma(k), sigma(k + 1));
        sigma_m.push(std::array::from_fn(|i| (1.0 - s) * sa[i] + s * sb[i]));
    }
    Ok(InertialSmooth { error_m, sigma_m })
}
