//! # ω-K (wavenumber-domain) algorithm
//!
//! Cumming & Wong ch. 8 (C&W eqs. 8.3–8.5, the "full" ω-K with Stolt interpolation), on the
//! range-compressed spectra that every strategy shares, through the range-Doppler focuser's
//! three passes, workspace, MoCo and grid (`focus::frequency_domain`).
//!
//! After first-order MoCo and the azimuth FFT (pass 1), a target at `R0`, azimuth `x_n`, has the
//! 2-D spectrum `W exp(−j (4π R0 / c) sqrt((f0 + f_τ)² − (c f_η / 2v)²)) exp(+j2π f_τ τ0)
//! exp(−j2π f_η x_n / v)` (the stationary-phase constant aside; `τ0` the record's start).
//! Pass 2, per Doppler row:
//!
//! 1. **reference function multiply** (C&W eq. 8.3): `exp(+j (4π R_ref / c) sqrt((f0 + f_τ)² −
//!    (c f_η / 2v)²) − j2π f_τ τ0)`, exact at `R_ref`: the remaining phase is
//!    `−(4π (R0 − R_ref) / c) sqrt(…)`, whose conjugate (fast-time) support is centred on zero,
//!    as the frequency-domain interpolation below needs;
//! 2. **Stolt mapping** (C&W eq. 8.5): `sqrt((f0 + f_τ)² − (c f_η / 2v)²) = f0 + f_τ'`, so the
//!    output at `f_τ'` takes the input at `f_τ = sqrt((f0 + f_τ')² + (c f_η / 2v)²) − f0`,
//!    by the windowed-sinc interpolator of the RDA's RCMC ([`SincInterpolator`]: 16 taps by
//!    default, `processing.rcmc_taps`, Kaiser β = 4, 1/1024-sample table; MODEL.md §7: at
//!    least 16). The mapping is evaluated exactly at every [`STOLT_SEGMENT`]-th output bin and
//!    linearly between them (its curvature leaves under 10⁻⁴ bin). The Jacobian
//!    `df_τ / df_τ' ≈ D` is not applied: it scales the spectrum by under 4·10⁻⁴;
//! 3. `exp(−j2π f_τ' (2 R_ref / c − τ0))` places every target at its own slant range on the
//!    grid; range IFFT (scaled `1/n_rg`).
//!
//! The data are then focused in range, and in azimuth but for the phase
//! `exp(−j4π (r − R_ref) f0 / c)` that pass 3 removes (with the RDA's `π/4` and azimuth
//! window). For second-order MoCo, pass 3 first turns the data into the RDA's range-Doppler
//! data (the azimuth compression undone, `exp(−j4π r f0 D / c)` put back), corrects in azimuth
//! time and compresses with the RDA's matched filter, as the residual MoCo after range
//! compression and RCMC is applied in the wavenumber domain literature (C&W §8.4; Reigber et
//! al., IEEE TGRS 44(11), 2006): it leaves the same two-step residual as the RDA.
//!
//! **Squint** (`radar.squint_deg`): the Doppler bins are unwrapped about the centroid
//! (`focus::unwrapped_dopplers_hz`), so every expression above holds at the absolute `f_η`.
//! The Stolt-mapped band of a row is then centred near `f0 (D − 1)` (−146 MHz at 10°, X
//! band), beyond `fs/2`: each row's output frequencies are taken as `f_τ' = f0 (D − 1) + g`,
//! `g` the FFT bins (`OmegaK::stolt_shift_hz`), and step 3's placement acts on `g` alone.
//! After the range IFFT over `g`, a target at `R0` carries `exp(−j4π (r − R_ref)(f0 + f0 (D
//! − 1)) / c)` at its own bin on a baseband envelope; pass 3's phase turns that into the RDA's
//! `exp(−j4π r f0 D / c)` as before (`α = 4π (f0 + shift − f0 D) / c`, zero to rounding, and
//! `β = −4π R_ref (f0 + shift) / c`). No approximation is added. The mapped band is `B/D`
//! wide, so the zero-Doppler range IRW is `D` times the broadside one, as for every
//! focuser (docs/focusers.md).
//!
//! **Approximation**: none in the focusing of a straight track but the interpolation's own
//! error (the mapping is exact for every range and Doppler); the stop-and-go model.
//!
//! Assumptions: the Doppler band inside the PRF about the centroid.

use super::Slc;
use super::frequency_domain::{RangePhase, RowScratch, Shared, Variant};
use super::range_compression::RangeSpectrum;
use super::range_doppler::{FocusWorkspace, focus_variant};
use super::rcmc::SincInterpolator;
use crate::moco::MocoGeometry;
use crate::numerics::fft::bin_frequency_hz;
use crate::numerics::phasor::{cis, rotate};
use crate::scene::{C_MPS, Scene};
use num_complex::Complex32;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// Output bins between exact evaluations of the Stolt mapping.
pub const STOLT_SEGMENT: usize = 64;

/// The ω-K algorithm's state for one call.
pub struct OmegaK {
    interpolator: SincInterpolator,
    /// `exp(−j2π f_τ' (2 R_ref / c − τ0)) / n_rg` per range-frequency bin.
    placement: Vec<Complex32>,
    /// Half the range filter's band, Hz: outputs whose mapped input lies beyond it (and the
    /// kernel) are zero.
    band_half_hz: f64,
}

impl OmegaK {
    pub fn new(scene: &Scene, spectrum: &RangeSpectrum) -> Self {
        let grid = spectrum.grid;
        let n = grid.n_rg;
        let delay_s = 2.0 * scene.swath.reference_range_m() / C_MPS - grid.fast_time_start_s;
        let placement = (0..n)
            .map(|j| {
                let f = bin_frequency_hz(j, n, grid.sample_rate_hz);
                cis(-2.0 * PI * f * delay_s) / n as f32
            })
            .collect();
        Self {
            interpolator: SincInterpolator::new(scene.processing.rcmc_taps),
            placement,
            band_half_hz: 0.5 * scene.radar.bandwidth_hz,
        }
    }

    /// The output range frequency the Stolt-mapped band of Doppler bin `d` is centred on,
    /// Hz: `f0 (D − 1)` under squint (−146 MHz at 10°, X band: beyond `fs/2`, so each row's
    /// output frequencies are unwrapped about it), 0 at broadside, where the band stays
    /// within a few MHz of zero and the rows are not shifted.
    #[inline]
    pub(crate) fn stolt_shift_hz(shared: &Shared, d: f64) -> f64 {
        if shared.doppler_centroid_hz == 0.0 {
            0.0
        } else {
            shared.carrier_hz * (d - 1.0)
        }
    }

    /// The Stolt mapping: the input range frequency for output `f_τ'` at Doppler `f_η`.
    #[inline]
    pub(crate) fn stolt_input_hz(shared: &Shared, output_hz: f64, doppler_hz: f64) -> f64 {
        let a = C_MPS * doppler_hz / (2.0 * shared.speed_mps);
        let f = shared.carrier_hz + output_hz;
        (f * f + a * a).sqrt() - shared.carrier_hz
    }
}

/// Focuses the shared range spectra by ω-K along an estimated track, with the same two-step
/// MoCo as [`super::range_doppler::focus_estimated`].
pub fn focus_estimated(
    spectrum: &RangeSpectrum,
    scene: &Scene,
    estimate: Option<&MocoGeometry>,
    workspace: &mut FocusWorkspace,
    planner: &mut FftPlanner<f32>,
) -> Slc {
    let wk = OmegaK::new(scene, spectrum);
    focus_variant(spectrum, scene, estimate, &wk, workspace, planner)
}

impl Variant for OmegaK {
    fn pass1(&self, _shared: &Shared, _migration: &[Option<f64>]) -> Option<Vec<(f64, f64)>> {
        None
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
        let df = fs / n as f64;
        let doppler = shared.dopplers_hz[b];
        let a = C_MPS * doppler / (2.0 * shared.speed_mps);
        let a2 = a * a;
        let f0 = shared.carrier_hz;
        let k_ref = 4.0 * PI * shared.reference_range_m / C_MPS;
        let tau0 = shared.fast_time_start_s;
        // 1. Reference function.
        let phases = &mut scratch.phases[..n];
        for (j, p) in phases.iter_mut().enumerate() {
            let f_tau = bin_frequency_hz(j, n, fs);
            let f = f0 + f_tau;
            *p = k_ref * (f * f - a2).max(0.0).sqrt() - 2.0 * PI * f_tau * tau0;
        }
        rotate(row, phases);
        // 2. Stolt: the row in centred order (the negative frequencies first), so that
        //    frequencies are contiguous; index m is at (m − half)·df, `half` the number of
        //    negative-frequency bins (`bin_frequency_hz`'s split, for even and odd n).
        let positive = n.div_ceil(2);
        let half = n - positive;
        let (centred, mapped) = scratch.buf.split_at_mut(n);
        centred[..half].copy_from_slice(&row[positive..]);
        centred[half..].copy_from_slice(&row[..positive]);
        let mapped = &mut mapped[..n];
        let reach_hz = self.band_half_hz + (self.interpolator.taps() as f64) * df;
        // Output index m is at f_τ' = shift + (m − half)·df (squint: the module doc).
        let shift = Self::stolt_shift_hz(shared, d);
        let f_out = |m: usize| {
            let g = (m as f64 - half as f64) * df;
            if shift == 0.0 { g } else { shift + g }
        };
        let position =
            |m: usize| Self::stolt_input_hz(shared, f_out(m), doppler) / df + half as f64;
        let mut m = 0;
        while m < n {
            let end = (m + STOLT_SEGMENT).min(n);
            let f_lo = Self::stolt_input_hz(shared, f_out(m), doppler);
            let f_hi = Self::stolt_input_hz(shared, f_out(end), doppler);
            let seg = &mut mapped[m..end];
            if f_hi < -reach_hz || f_lo > reach_hz {
                seg.fill(Complex32::new(0.0, 0.0));
            } else {
                let start = position(m);
                let slope = (position(end) - start) / (end - m) as f64;
                self.interpolator
                    .resample_affine(centred, start, slope, 1.0, seg);
            }
            m = end;
        }
        // 3. Back to FFT order with the placement phase and 1/n; range IFFT.
        for (j, r) in row.iter_mut().enumerate() {
            let m = if j < positive { j + half } else { j - positive };
            *r = mapped[m] * self.placement[j];
        }
        shared
            .range
            .inverse
            .process_with_scratch(row, &mut scratch.fft);
        out.copy_from_slice(&row[shared.first..shared.first + out.len()]);
    }

    fn pre_azimuth(&self, shared: &Shared, _b: usize, d: f64) -> RangePhase {
        // ω-K's data carry exp(−j4π (r − R_ref) f0 / c); the RDA's exp(−j4π r f0 D / c).
        let k = 4.0 * PI * shared.carrier_hz / C_MPS;
        let shift = Self::stolt_shift_hz(shared, d);
        if shift != 0.0 {
            // Unwrapped about the shift, the data carry exp(−j4π (r − R_ref)(f0 + shift) / c)
            // (module doc, "Squint").
            let k_shifted = 4.0 * PI * (shared.carrier_hz + shift) / C_MPS;
            return RangePhase {
                alpha_rad_per_m: k_shifted - k * d,
                beta_rad: -k_shifted * shared.reference_range_m,
                gamma_rad_per_m2: 0.0,
            };
        }
        RangePhase {
            alpha_rad_per_m: k * (1.0 - d),
            beta_rad: -k * shared.reference_range_m,
            gamma_rad_per_m2: 0.0,
        }
    }

    fn scratch_len(&self, shared: &Shared) -> (usize, usize) {
        (shared.n_rg, 2 * shared.n_rg)
    }
}
