//! # Motion compensation, two-step
//!
//! The reference track is the nominal straight track `P_nom(t) = (v t, 0, H)`. For a target at
//! broadside the line-of-sight error of the **estimated** track `P̂` is (MODEL.md §6)
//!
//! `Δr(t; r) = |P̂(t) − T(r)| − |P_nom(t) − T(r)|`, with `T(r) = (v t, sqrt(r² − H²), 0)`,
//!
//! evaluated exactly (its linear form is `−dy sin θ + dz cos θ`).
//!
//! - **First order** ([`first_order`]): range-invariant, at the reference range `r_ref` (swath
//!   centre). Per pulse, after range compression, the range spectrum is multiplied by
//!   `exp(+j4π (f0 + f_τ) Δr_ref(t) / c)`, which removes the phase error and the envelope shift
//!   at `r_ref` together. It must be pulse by pulse: the seed's motion moves the LOS by up to
//!   0.3 λ between pulses, so its raw azimuth phase is aliased.
//! - **Second order** ([`SecondOrder`]): the range-dependent rest,
//!   `exp(+j4π [Δr(t; r) − Δr_ref(t)] / λ)` per range bin `r`. The range-Doppler focuser applies it
//!   after RCMC, back in azimuth time (the accurate order of MODEL.md §6), so that the
//!   correction meets each target in the range bin it has been migrated to.
//!
//! Assumptions: targets on the ground plane `z = 0` for the second-order geometry; the
//! correction uses the LOS at beam centre, so an aperture-dependent residual of about
//! `dy sin θ · φ²/2` is left (MODEL.md §6); along-track errors enter only through `Δr`, they are
//! not resampled out.

use crate::focus::fft::bin_frequency_hz;
use crate::focus::range_compression::RangeSpectrum;
use crate::scene::{C_MPS, Scene};
use num_complex::{Complex, Complex32};
use rayon::prelude::*;
use std::f64::consts::PI;

/// Exact LOS error `|P̂ − T(r)| − |P_nom − T(r)|` for a broadside ground target at slant
/// range `r_m` (MODEL.md §6).
#[inline]
pub fn los_error_m(estimated_m: &[f64; 3], nominal_m: &[f64; 3], r_m: f64) -> f64 {
    let h = nominal_m[2];
    let ground_m = (r_m * r_m - h * h).max(0.0).sqrt();
    let target = [nominal_m[0], ground_m, 0.0];
    let dist = |p: &[f64; 3]| {
        let d = [p[0] - target[0], p[1] - target[1], p[2] - target[2]];
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    };
    dist(estimated_m) - dist(nominal_m)
}

/// The estimated track's geometry, as the two MoCo steps need it.
#[derive(Debug, Clone)]
pub struct MocoGeometry {
    /// Estimated APC at each pulse.
    pub estimated_m: Vec<[f64; 3]>,
    pub speed_mps: f64,
    pub altitude_m: f64,
    pub prf_hz: f64,
    pub reference_range_m: f64,
    pub carrier_hz: f64,
    /// `Δr_ref(t_k)`, cached: both steps need it for every pulse.
    reference_los_m: Vec<f64>,
}

impl MocoGeometry {
    pub fn new(scene: &Scene, estimated_m: Vec<[f64; 3]>) -> Self {
        let mut g = Self {
            estimated_m,
            speed_mps: scene.platform.speed_mps,
            altitude_m: scene.platform.altitude_m,
            prf_hz: scene.radar.prf_hz,
            reference_range_m: scene.swath.reference_range_m(),
            carrier_hz: scene.radar.carrier_hz,
            reference_los_m: Vec::new(),
        };
        g.reference_los_m = (0..g.estimated_m.len())
            .map(|k| g.los_error_m(k, g.reference_range_m))
            .collect();
        g
    }

    pub fn nominal_m(&self, k: usize) -> [f64; 3] {
        [
            self.speed_mps * k as f64 / self.prf_hz,
            0.0,
            self.altitude_m,
        ]
    }

    /// `Δr(t_k; r)`.
    pub fn los_error_m(&self, k: usize, r_m: f64) -> f64 {
        los_error_m(&self.estimated_m[k], &self.nominal_m(k), r_m)
    }

    /// `Δr_ref(t_k)` at the reference range.
    pub fn reference_los_error_m(&self, k: usize) -> f64 {
        self.reference_los_m[k]
    }

    /// True when the estimated track is the nominal one, so MoCo has nothing to do.
    pub fn is_nominal(&self) -> bool {
        (0..self.estimated_m.len()).all(|k| self.estimated_m[k] == self.nominal_m(k))
    }
}

/// First-order MoCo on range-compressed spectra, in place: row `k` times
/// `exp(+j4π (f0 + f_τ) Δr_ref(t_k) / c)`.
pub fn first_order(spectrum: &mut RangeSpectrum, geometry: &MocoGeometry) {
    let grid = spectrum.grid;
    let n_rg = grid.n_rg;
    assert_eq!(
        geometry.estimated_m.len(),
        grid.n_az,
        "moco: the estimated track has {} positions, the data {} pulses",
        geometry.estimated_m.len(),
        grid.n_az
    );
    let freqs: Vec<f64> = (0..n_rg)
        .map(|j| geometry.carrier_hz + bin_frequency_hz(j, n_rg, grid.sample_rate_hz))
        .collect();
    spectrum
        .data
        .par_chunks_mut(n_rg)
        .enumerate()
        .for_each(|(k, row)| {
            let dr = geometry.reference_los_error_m(k);
            if dr == 0.0 {
                return;
            }
            let k_rad_per_hz = 4.0 * PI * dr / C_MPS;
            for (s, f) in row.iter_mut().zip(&freqs) {
                let z = Complex::<f64>::from_polar(1.0, k_rad_per_hz * f);
                *s *= Complex32::new(z.re as f32, z.im as f32);
            }
        });
}

/// Second-order MoCo phase: `+4π [Δr(t_k; r) − Δr_ref(t_k)] / λ` for a range bin at `r_m`.
pub struct SecondOrder<'a> {
    pub geometry: &'a MocoGeometry,
}

impl SecondOrder<'_> {
    /// Multiplies one range bin's azimuth-time series (`series[k]` for pulse `k`) by the
    /// second-order correction for slant range `r_m`.
    pub fn apply(&self, series: &mut [Complex32], r_m: f64) {
        let g = self.geometry;
        let scale = 4.0 * PI * g.carrier_hz / C_MPS;
        for (k, s) in series.iter_mut().enumerate() {
            let residual_m = g.los_error_m(k, r_m) - g.reference_los_error_m(k);
            if residual_m == 0.0 {
                continue;
            }
            let z = Complex::<f64>::from_polar(1.0, scale * residual_m);
            *s *= Complex32::new(z.re as f32, z.im as f32);
        }
    }
}
