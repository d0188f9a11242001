//! # Minimum-entropy autofocus (`+me`)
//!
//! A focused image concentrates its energy; a defocused one spreads it. The image entropy
//! `E = −Σ p ln p`, `p = |I|² / Σ|I|²` (MODEL.md §8, "Image") is lowest when the phase error is
//! removed (Kragh 2006; Wang & Liu 2006). Here `I` is the image of the selected range bins
//! ([`super::selection`]; their neighbours too), compressed from their slow-time series `y`
//! with the candidate correction: `I = A(y ⊙ e^{−jφ})`, `A` the range-Doppler azimuth
//! compression (`autofocus/slow_time.rs`), in f64.
//!
//! - **Parameters.** `φ(t) = Σ_m c_m β₃((t − t_m)/Δ)`, cubic B-splines on knots `Δ` apart over
//!   the whole slow time: first `Δ = T/2` (a few parameters per aperture: the low orders, so
//!   that a large error is taken from afar), then `Δ = T/12` on top of it (four knots per
//!   period of a sinusoid of three cycles per aperture: the spline leaves about 2 % of it).
//!   `T` is the main-lobe synthetic aperture at the reference range. A cubic spline reproduces
//!   any cubic polynomial, so the quadratic and cubic errors are exactly representable.
//! - **Gradient, exact.** With `w = ∂E/∂|I|² = −(ln p + E)/Σ|I|²` and `z = A^H(w ⊙ I)`, where
//!   `A^H` is the compression with the conjugate filter (`A = (1/n) F^H D F`, so
//!   `A^H = (1/n) F^H D* F`), `∂E/∂φ_k = 2 Σ_bins Im(y_k e^{−jφ_k} conj(z_k))`; then
//!   `∂E/∂c_m = Σ_k β₃(·) ∂E/∂φ_k`. Tested against central differences.
//! - **Optimiser.** L-BFGS (memory 7) with the Moré–Thuente line search, from the `argmin`
//!   crate, at most [`MAX_ITERS_COARSE`] then [`MAX_ITERS_FINE`] iterations; the cost and the
//!   gradient share one evaluation (cached).
//! - **Cost.** One evaluation is four FFTs of `n_az` points per selected bin (compression and
//!   its adjoint), `O(n_bins n_az log n_az)`: on the point scenes a few dozen bins instead of
//!   the whole swath PGA recompresses each iteration. The corrected image is compressed once.
//! - **Unobservable.** A constant does not change `E`, a linear phase hardly (it moves the
//!   image); the estimate has both removed per covered stretch and gaps filled, as PGA.
//!
//! ## References
//! - T. J. Kragh, "Monotonic iterative algorithm for minimum-entropy autofocus", ASAP 2006.
//! - J. Wang, X. Liu, "SAR minimum-entropy autofocus using an adaptive-order polynomial
//!   model", IEEE GRSL 3(4), 2006.
//! - J. Nocedal, S. Wright, *Numerical Optimization*, 2nd ed., ch. 7 (L-BFGS).

use super::selection;
use super::slow_time::{Geometry, Rows, range_of};
use super::{AutofocusEstimate, Slc};
use crate::numerics::fft::{FftPair, bin_frequency_hz};
use crate::numerics::series::{detrend, fill_gaps, stretches};
use crate::scene::{Autofocus, Scene};
use argmin::core::{CostFunction, Error, Executor, Gradient, State};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;
use num_complex::Complex64;
use rayon::prelude::*;
use rustfft::{Fft, FftPlanner};
use std::sync::{Arc, Mutex};

/// L-BFGS iterations at most, per stage.
pub const MAX_ITERS_COARSE: u64 = 30;
pub const MAX_ITERS_FINE: u64 = 150;
/// Knot spacings of the two stages, in apertures.
pub const KNOTS_PER_APERTURE: [f64; 2] = [2.0, 12.0];
/// Range bins at most (the most energetic).
pub const MAX_BINS: usize = 256;
const COVERAGE_FRACTION: f64 = 0.75;

/// The centred cubic B-spline `β₃(x)`, support `|x| < 2`.
pub fn bspline3(x: f64) -> f64 {
    let a = x.abs();
    if a < 1.0 {
        2.0 / 3.0 - a * a + 0.5 * a * a * a
    } else if a < 2.0 {
        (2.0 - a).powi(3) / 6.0
    } else {
        0.0
    }
}

/// A B-spline basis on the pulse grid: centres `(m − 1) Δ`, `m = 0..M`.
#[derive(Clone)]
pub struct Basis {
    pub spacing: f64,
    pub n: usize,
    pub n_az: usize,
}

impl Basis {
    pub fn new(spacing: f64, n_az: usize) -> Self {
        let n = ((n_az.saturating_sub(1)) as f64 / spacing).floor() as usize + 4;
        Self { spacing, n, n_az }
    }

    fn range(&self, m: usize) -> (f64, usize, usize) {
        let c = (m as f64 - 1.0) * self.spacing;
        let k0 = (c - 2.0 * self.spacing).ceil().max(0.0) as usize;
        let k1 = ((c + 2.0 * self.spacing).floor().max(-1.0) + 1.0) as usize;
        (c, k0, k1.min(self.n_az))
    }

    /// `Σ_m c_m β₃` on the pulses.
    pub fn phase(&self, coef: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.n_az];
        for (m, &cm) in coef.iter().enumerate() {
            let (c, k0, k1) = self.range(m);
            for (k, o) in out.iter_mut().enumerate().take(k1).skip(k0) {
                *o += cm * bspline3((k as f64 - c) / self.spacing);
            }
        }
        out
    }

    /// `Σ_k β₃(·) g_k` per coefficient: the chain rule from pulses to coefficients.
    pub fn project(&self, g: &[f64]) -> Vec<f64> {
        (0..self.n)
            .map(|m| {
                let (c, k0, k1) = self.range(m);
                (k0..k1)
                    .map(|k| g[k] * bspline3((k as f64 - c) / self.spacing))
                    .sum()
            })
            .collect()
    }
}

/// The selected bins' slow-time series and filters, in f64: the entropy and its gradient.
pub struct EntropyProblem {
    pub n_az: usize,
    /// `[bins][n_az]` slow-time series.
    pub series: Vec<Complex64>,
    /// `[bins][n_az]` azimuth filter per Doppler bin (0 out of band).
    pub filter: Vec<Complex64>,
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
}

impl EntropyProblem {
    pub fn new(series: Vec<Complex64>, filter: Vec<Complex64>, n_az: usize) -> Self {
        let mut planner = FftPlanner::<f64>::new();
        Self {
            n_az,
            series,
            filter,
            forward: planner.plan_fft_forward(n_az),
            inverse: planner.plan_fft_inverse(n_az),
        }
    }

    /// `A` (or `A^H` with `conjugate`) on one row in place: FFT, × filter, IFFT, `1/n`.
    fn apply(&self, i: usize, row: &mut [Complex64], conjugate: bool) {
        let n = self.n_az;
        self.forward.process(row);
        for (s, h) in row.iter_mut().zip(&self.filter[i * n..(i + 1) * n]) {
            *s *= if conjugate { h.conj() } else { *h };
        }
        self.inverse.process(row);
        let scale = 1.0 / n as f64;
        row.iter_mut().for_each(|s| *s *= scale);
    }

    /// The image of the bins with the correction `exp(−jφ)`, rows `[bins][n_az]`.
    pub fn image(&self, phase_rad: &[f64]) -> Vec<Complex64> {
        let n = self.n_az;
        let rot: Vec<Complex64> = phase_rad
            .iter()
            .map(|&p| Complex64::from_polar(1.0, -p))
            .collect();
        let mut img: Vec<Complex64> = self
            .series
            .par_chunks(n)
            .flat_map_iter(|r| r.iter().zip(&rot).map(|(s, z)| s * z).collect::<Vec<_>>())
            .collect();
        img.par_chunks_mut(n)
            .enumerate()
            .for_each(|(i, row)| self.apply(i, row, false));
        img
    }

    /// The entropy of the corrected image, and its gradient per pulse (module docs).
    pub fn entropy_and_gradient(&self, phase_rad: &[f64]) -> (f64, Vec<f64>) {
        let n = self.n_az;
        let mut img = self.image(phase_rad);
        // Sums per row, then in order: rayon's `sum` groups the terms as the threads happened
        // to share the work, and L-BFGS turns those last-bit differences into different
        // iterates (same scene and seed, same numbers).
        let row_sums = |f: &(dyn Fn(&Complex64) -> f64 + Sync)| -> f64 {
            let rows: Vec<f64> = img
                .par_chunks(n)
                .map(|r| r.iter().map(f).sum::<f64>())
                .collect();
            rows.iter().sum()
        };
        let total = row_sums(&|s| s.norm_sqr());
        if total <= 0.0 || total.is_nan() {
            return (0.0, vec![0.0; n]);
        }
        let plogp = |x: f64| {
            let p = x / total;
            if p > 0.0 { p * p.ln() } else { 0.0 }
        };
        let entropy = -row_sums(&|s| plogp(s.norm_sqr()));
        // w ⊙ I in place, then A^H per row.
        img.par_iter_mut().for_each(|s| {
            let x = s.norm_sqr();
            let w = if x > 0.0 {
                -((x / total).ln() + entropy) / total
            } else {
                0.0
            };
            *s *= w;
        });
        img.par_chunks_mut(n)
            .enumerate()
            .for_each(|(i, row)| self.apply(i, row, true));
        let rot: Vec<Complex64> = phase_rad
            .iter()
            .map(|&p| Complex64::from_polar(1.0, -p))
            .collect();
        let mut grad = vec![0.0; n];
        for (z_row, y_row) in img.chunks(n).zip(self.series.chunks(n)) {
            for k in 0..n {
                grad[k] += 2.0 * (y_row[k] * rot[k] * z_row[k].conj()).im;
            }
        }
        (entropy, grad)
    }
}

/// The last evaluation: coefficients, entropy, gradient.
type Evaluation = (Vec<f64>, f64, Vec<f64>);

/// One stage for argmin: the coefficients of `basis` on top of `base`.
struct Stage<'a> {
    problem: &'a EntropyProblem,
    basis: &'a Basis,
    base: &'a [f64],
    cache: Mutex<Option<Evaluation>>,
}

impl Stage<'_> {
    fn eval(&self, coef: &[f64]) -> (f64, Vec<f64>) {
        let mut cache = self.cache.lock().expect("no panic holds the cache");
        if let Some((c, e, g)) = cache.as_ref()
            && c.as_slice() == coef
        {
            return (*e, g.clone());
        }
        let mut phase = self.basis.phase(coef);
        phase.iter_mut().zip(self.base).for_each(|(p, b)| *p += b);
        let (e, g) = self.problem.entropy_and_gradient(&phase);
        let gc = self.basis.project(&g);
        *cache = Some((coef.to_vec(), e, gc.clone()));
        (e, gc)
    }
}

impl CostFunction for Stage<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Self::Param) -> Result<f64, Error> {
        Ok(self.eval(p).0)
    }
}

impl Gradient for Stage<'_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, p: &Self::Param) -> Result<Vec<f64>, Error> {
        Ok(self.eval(p).1)
    }
}

/// Minimises the entropy of `problem` over the stages' bases, from zero: the phase per pulse
/// the L-BFGS iterations run, and whether every stage stopped before its cap.
pub fn optimise(
    problem: &EntropyProblem,
    spacings: &[f64],
    max_iters: &[u64],
) -> Result<(Vec<f64>, u64, bool), String> {
    let n_az = problem.n_az;
    let mut phase = vec![0.0; n_az];
    let (mut iterations, mut converged) = (0, true);
    for (&spacing, &iters) in spacings.iter().zip(max_iters) {
        let basis = Basis::new(spacing.max(2.0), n_az);
        let stage = Stage {
            problem,
            basis: &basis,
            base: &phase,
            cache: Mutex::new(None),
        };
        let solver = LBFGS::new(MoreThuenteLineSearch::new(), 7)
            .with_tolerance_grad(1e-12)
            .and_then(|s| s.with_tolerance_cost(1e-10))
            .map_err(|e| format!("autofocus: minimum entropy: {e}"))?;
        let result = Executor::new(stage, solver)
            .configure(|s| s.param(vec![0.0; basis.n]).max_iters(iters))
            .run()
            .map_err(|e| format!("autofocus: minimum entropy: {e}"))?;
        let state = result.state();
        iterations += state.get_iter();
        // Stopped by a tolerance, not by the iteration cap.
        converged &= state.get_iter() < iters;
        let best = state
            .get_best_param()
            .cloned()
            .unwrap_or_else(|| vec![0.0; basis.n]);
        let add = basis.phase(&best);
        phase.iter_mut().zip(&add).for_each(|(p, a)| *p += a);
    }
    Ok((phase, iterations, converged))
}

/// Minimum-entropy autofocus (module docs). Reads only the image and the radar.
pub fn minimum_entropy(slc: Slc, scene: &Scene) -> Result<(Slc, AutofocusEstimate), String> {
    let geo = Geometry::new(scene);
    let (n_az, n_rg) = (slc.grid.n_az, slc.grid.n_rg);
    if n_az < 4 || n_rg < 1 {
        return Err(format!("autofocus: the image is only {n_az}×{n_rg}"));
    }
    let mut planner = FftPlanner::<f32>::new();
    let az = FftPair::new(&mut planner, n_az);
    let rows = Rows::from_image(&slc, &geo, &az);
    drop(slc);
    let r_ref = scene.swath.reference_range_m();
    let half_rows = geo.half_aperture_s(r_ref) * geo.prf_hz;
    let aperture_rows = 2.0 * half_rows;
    let zero = vec![0.0f64; n_az];
    let (picks, mut bins) = {
        let image = rows.compress(&zero, &geo, &az);
        let picks = selection::select(
            &image,
            n_az,
            n_rg,
            (aperture_rows.round() as usize).clamp(16, n_az),
        );
        let mut bins = super::map_drift::bins_of(&picks, n_rg);
        let energy = |j: usize| -> f64 {
            image[j * n_az..(j + 1) * n_az]
                .iter()
                .map(|s| s.norm_sqr() as f64)
                .sum()
        };
        bins.sort_by(|a, b| energy(*b).total_cmp(&energy(*a)));
        bins.truncate(MAX_BINS);
        (picks, bins)
    };
    bins.sort_unstable();
    let covered = selection::coverage(&picks, n_az, half_rows, COVERAGE_FRACTION);
    let mut phase = zero.clone();
    let (mut iterations, mut converged) = (0, false);
    let mut updates = Vec::new();
    if !bins.is_empty() {
        let series: Vec<Complex64> = bins
            .iter()
            .flat_map(|&j| {
                rows.slow_time[j * n_az..(j + 1) * n_az]
                    .iter()
                    .map(|s| Complex64::new(s.re as f64, s.im as f64))
            })
            .collect();
        let filter: Vec<Complex64> = bins
            .iter()
            .flat_map(|&j| {
                let r = range_of(&rows.grid, j);
                (0..n_az).map(move |b| {
                    geo.filter_phase_rad(r, bin_frequency_hz(b, n_az, geo.prf_hz))
                        .map(|p| Complex64::from_polar(1.0, p))
                        .unwrap_or(Complex64::new(0.0, 0.0))
                })
            })
            .collect();
        let problem = EntropyProblem::new(series, filter, n_az);
        let spacings: Vec<f64> = KNOTS_PER_APERTURE
            .iter()
            .map(|k| aperture_rows / k)
            .collect();
        let (estimate, iters, done) =
            optimise(&problem, &spacings, &[MAX_ITERS_COARSE, MAX_ITERS_FINE])?;
        (iterations, converged) = (iters as usize, done);
        phase = estimate;
        let segments = stretches(&covered);
        let (mut ss, mut count) = (0.0, 0usize);
        for &(a, b) in &segments {
            detrend(&mut phase[a..b]);
            ss += phase[a..b].iter().map(|v| v * v).sum::<f64>();
            count += b - a;
        }
        fill_gaps(&mut phase, &segments);
        if count > 0 {
            updates.push((ss / count as f64).sqrt());
        }
    }
    let image = rows.compress(&phase, &geo, &az);
    Ok((
        rows.to_slc(&image),
        AutofocusEstimate {
            method: Autofocus::MinimumEntropy,
            phase_rad: phase,
            covered,
            iterations,
            converged,
            update_rms_rad: updates,
            scatterers: bins.len(),
            seconds: 0.0,
        },
    ))
}
