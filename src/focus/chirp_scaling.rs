//! # Chirp scaling algorithm (CSA)
//!
//! Cumming & Wong ch. 7 (C&W eqs. 7.17–7.34), on the range-compressed spectra that every
//! strategy shares, through the range-Doppler focuser's three passes, workspace, MoCo and
//! grid (`focus::frequency_domain`); **no interpolation**: range cell migration is corrected
//! by phase multiplies alone.
//!
//! The data are already range-compressed, and the CSA needs a range chirp to scale, so pass 1
//! puts one back: in the 2-D frequency domain, after first-order MoCo and the azimuth FFT,
//! every range frequency is multiplied by `exp(−jπ f_τ² / K)` with `K = Kr`, the transmitted
//! chirp rate. The data are then the raw data's 2-D spectrum (up to the range filter's window
//! and equalisation), occupying the same `Tp` of fast time, which the raw record holds. Then:
//!
//! 1. (pass 2) range IFFT → range-Doppler domain. A target at `R0` is a chirp of rate
//!    `K_m = K / (1 − K / K_src)`, `1/K_src = c R f_η² / (2 v² f0³ D³)` (C&W eq. 7.18), centred
//!    at its migrated delay `2 R0 / (c D)`, `D = D(f_η)` as in the RDA;
//! 2. chirp scaling: multiply by `exp(jπ K_m C_s (τ − τ_ref)²)`, `C_s = 1/D − 1`,
//!    `τ_ref = 2 R_ref / (c D)` (C&W eq. 7.30, broadside `D_ref = 1`): every target's chirp
//!    is moved to `2 R0 / c + 2 R_ref (1/D − 1) / c`, the reference range's migration, and its
//!    rate becomes `K_m (1 + C_s) = K_m / D`; a phase `Δθ = (4π K_m / c²)(1 − D)(R0 − R_ref)² /
//!    D²` is left (the completing-the-square remainder, C&W eq. 7.33);
//! 3. range FFT; range compression, SRC and bulk RCMC together: multiply by
//!    `exp(+jπ D f_τ² / K_m) exp(+j2π f_τ · 2 R_ref (1/D − 1) / c)` (C&W eq. 7.32); range IFFT
//!    (the three range transforms are scaled `1/n_rg²` in all);
//! 4. (pass 3) the residual phase `exp(−jΔθ(r))` and the RDA's azimuth matched filter
//!    (C&W eq. 7.34), second-order MoCo between the two when it runs (after range compression
//!    and RCMC, back in azimuth time, as the RDA does it, MODEL.md §6).
//!
//! **Approximations** (C&W §7.3.4, §7.6): `K_m` (the SRC) is evaluated at `R_ref` for every
//! range; the range-Doppler signal is taken as linear FM (the cubic and higher terms of
//! `sqrt((f0 + f_τ)² − (c f_η / 2v)²)` in `f_τ` are ignored, as by the RDA's SRC); the scaled
//! chirp's band is `B / D` (a stretch below 4·10⁻⁴ at the default band edge). On the default
//! broadside geometry each is a small fraction of a radian; the stress scene shows where they
//! are not (docs/focusers.md).
//!
//! **Squint**: the Doppler bins are unwrapped about the centroid (`focus` module doc), and
//! every step above holds at the absolute Doppler. `D_ref = 1` is kept under squint: the
//! targets are registered at their zero-Doppler ranges, as by the other focusers (C&W's
//! `D_ref = D(f_dc)` would register them at `R0 / D_ref`); the scaled band is then `B / D`,
//! the zero-Doppler band of the exact mapping.
//!
//! Assumptions: the Doppler band within the PRF about the centroid, the stop-and-go model, the raw
//! record holding every target's chirp (it was sized for the raw echoes, which have the same
//! extent).

use super::Slc;
use super::frequency_domain::{RangePhase, RowScratch, Shared, Variant};
use super::range_compression::RangeSpectrum;
use super::range_doppler::{FocusWorkspace, focus_variant};
use crate::moco::MocoGeometry;
use crate::numerics::fft::bin_frequency_hz;
use crate::scene::{C_MPS, Scene};
use num_complex::Complex32;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// The CSA's parameters.
pub struct ChirpScaling {
    /// The range chirp rate `K` that pass 1 restores, Hz/s.
    pub chirp_rate_hz_per_s: f64,
}

impl ChirpScaling {
    pub fn new(scene: &Scene) -> Self {
        Self {
            chirp_rate_hz_per_s: scene.radar.chirp_rate_hz_per_s(),
        }
    }

    /// The range-Doppler chirp rate `K_m` at the reference range (C&W eq. 7.18), with SRC
    /// unless `processing.src = false`.
    pub(crate) fn modified_rate_hz_per_s(&self, shared: &Shared, doppler_hz: f64, d: f64) -> f64 {
        let inv_ksrc = if shared.src {
            C_MPS * shared.reference_range_m * doppler_hz * doppler_hz
                / (2.0 * shared.speed_mps.powi(2) * shared.carrier_hz.powi(3) * d.powi(3))
        } else {
            0.0
        };
        1.0 / (1.0 / self.chirp_rate_hz_per_s - inv_ksrc)
    }
}

/// Focuses the shared range spectra by chirp scaling along an estimated track, with the same
/// two-step MoCo as [`super::range_doppler::focus_estimated`].
pub fn focus_estimated(
    spectrum: &RangeSpectrum,
    scene: &Scene,
    estimate: Option<&MocoGeometry>,
    workspace: &mut FocusWorkspace,
    planner: &mut FftPlanner<f32>,
) -> Slc {
    let csa = ChirpScaling::new(scene);
    focus_variant(spectrum, scene, estimate, &csa, workspace, planner)
}

impl Variant for ChirpScaling {
    fn pass1(&self, _shared: &Shared, migration: &[Option<f64>]) -> Option<Vec<(f64, f64)>> {
        // exp(−jπ f_τ² / K) on every carried Doppler row: the range chirp back.
        let q = PI / self.chirp_rate_hz_per_s;
        Some(
            migration
                .iter()
                .map(|d| (0.0, d.map_or(0.0, |_| q)))
                .collect(),
        )
    }

    fn range_row(
        &self,
        shared: &Shared,
        b: usize,
        d: f64,
        row: &mut [Complex32],
        out: &mut [Complex32],
        scratch: &mut RowScratch,
    ) {
        let n = shared.n_rg;
        let fs = shared.fs_hz;
        let r_ref = shared.reference_range_m;
        let km = self.modified_rate_hz_per_s(shared, shared.dopplers_hz[b], d);
        let cs = 1.0 / d - 1.0;
        shared
            .range
            .inverse
            .process_with_scratch(row, &mut scratch.fft);
        // Chirp scaling, in fast time: sample i is at τ0 + i/fs, its phase
        // A (i/fs − τ_ref)² with τ_ref from the record's start.
        let tau_ref = 2.0 * r_ref / (C_MPS * d) - shared.fast_time_start_s;
        let a = PI * km * cs;
        rotate_quadratic(
            row,
            a / (fs * fs),
            -2.0 * a * tau_ref / fs,
            a * tau_ref * tau_ref,
        );
        shared
            .range
            .forward
            .process_with_scratch(row, &mut scratch.fft);
        // Range compression with SRC (rate K_m / D) and the bulk RCMC to R_ref's migration:
        // q f² + l f, over the two runs of the FFT order (non-negative, then negative
        // frequencies), each quadratic in the bin index.
        let quadratic = PI * d / km;
        let linear = 2.0 * PI * 2.0 * r_ref * cs / C_MPS;
        let df = fs / n as f64;
        let positive = n.div_ceil(2);
        let (low, high) = row.split_at_mut(positive);
        for (run, f_start) in [(low, 0.0), (high, bin_frequency_hz(positive, n, fs))] {
            rotate_quadratic(
                run,
                quadratic * df * df,
                (2.0 * quadratic * f_start + linear) * df,
                quadratic * f_start * f_start + linear * f_start,
            );
        }
        shared
            .range
            .inverse
            .process_with_scratch(row, &mut scratch.fft);
        let scale = 1.0 / (n as f32 * n as f32);
        for (o, s) in out.iter_mut().zip(&row[shared.first..]) {
            *o = s * scale;
        }
    }

    fn pre_azimuth(&self, shared: &Shared, b: usize, d: f64) -> RangePhase {
        // exp(−jΔθ), Δθ = (4π K_m / c²)(1 − D)(r − R_ref)² / D² (C&W eq. 7.33).
        let km = self.modified_rate_hz_per_s(shared, shared.dopplers_hz[b], d);
        RangePhase {
            alpha_rad_per_m: 0.0,
            beta_rad: 0.0,
            gamma_rad_per_m2: -4.0 * PI * km * (1.0 - d) / (C_MPS * C_MPS * d * d),
        }
    }

    fn scratch_len(&self, _shared: &Shared) -> (usize, usize) {
        (0, 0)
    }
}

/// Independent phasor recurrences in [`rotate_quadratic`]: one per lane, so that the loop
/// vectorises.
pub const LANES: usize = 8;
/// Samples between exact restarts of [`rotate_quadratic`]'s recurrences.
pub const RESTART: usize = 256;

/// `row[i] *= exp(j(a i² + b i + c))`, the phase in f64. The fast form of
/// [`crate::numerics::phasor::rotate`] with the
/// phases `a i² + b i + c` (the slow reference, compared in the tests): eight recurrences, lane
/// `l` over samples `l, l + 8, …`, whose step `exp(j(a(16 i + 64) + 8 b))` advances by
/// `exp(j 128 a)` per group, restarted exactly (libm) every [`RESTART`] samples. Each f64
/// multiplication adds about 10⁻¹⁶, so over 32 steps the phasors stay within 10⁻¹⁴ of exact,
/// far below the f32 rounding that every sample then takes.
pub fn rotate_quadratic(row: &mut [Complex32], a: f64, b: f64, c: f64) {
    let (curv_im, curv_re) = (2.0 * a * (LANES * LANES) as f64).sin_cos();
    for (block, chunk) in row.chunks_mut(RESTART).enumerate() {
        let i0 = block * RESTART;
        let (mut now_re, mut now_im) = ([0.0f64; LANES], [0.0f64; LANES]);
        let (mut step_re, mut step_im) = ([0.0f64; LANES], [0.0f64; LANES]);
        for l in 0..LANES {
            let i = (i0 + l) as f64;
            (now_im[l], now_re[l]) = (a * i * i + b * i + c).sin_cos();
            (step_im[l], step_re[l]) = (a * (16.0 * i + 64.0) + 8.0 * b).sin_cos();
        }
        for group in chunk.chunks_mut(LANES) {
            for (l, z) in group.iter_mut().enumerate() {
                let (re, im) = (now_re[l] as f32, now_im[l] as f32);
                *z = Complex32::new(z.re * re - z.im * im, z.re * im + z.im * re);
            }
            for l in 0..LANES {
                let (x, y) = (now_re[l], now_im[l]);
                now_re[l] = x * step_re[l] - y * step_im[l];
                now_im[l] = x * step_im[l] + y * step_re[l];
                let (x, y) = (step_re[l], step_im[l]);
                step_re[l] = x * curv_re - y * curv_im;
                step_im[l] = x * curv_im + y * curv_re;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::phasor::rotate;

    /// The recurrence against the exact phases, for the CSA's own coefficient sizes (a chirp
    /// scaling phase of a fraction of a radian per sample², a range-compression phase of
    /// hundreds of radians at the band edge) and a row long enough for many restarts.
    #[test]
    fn quadratic_rotation_matches_the_exact_phases() {
        let n = 4099;
        let row: Vec<Complex32> = (0..n)
            .map(|i| Complex32::new((i as f32 * 0.37).sin(), (i as f32 * 0.11).cos()))
            .collect();
        for (a, b, c) in [
            (3.1e-5, -0.27, 812.5),
            (2.2e-4, 1.9, -3.0e4),
            (0.0, 0.5, 0.0),
        ] {
            let mut fast = row.clone();
            rotate_quadratic(&mut fast, a, b, c);
            let mut slow = row.clone();
            let phases: Vec<f64> = (0..n)
                .map(|i| {
                    let i = i as f64;
                    a * i * i + b * i + c
                })
                .collect();
            rotate(&mut slow, &phases);
            let worst = fast
                .iter()
                .zip(&slow)
                .map(|(f, s)| (f - s).norm())
                .fold(0.0f32, f32::max);
            // Both round to f32: a few 10⁻⁷ of a unit sample.
            assert!(
                worst < 1e-6,
                "a {a}, b {b}, c {c}: worst difference {worst:.2e} from the exact phases"
            );
        }
    }
}
