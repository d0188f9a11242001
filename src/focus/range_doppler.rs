//! # Range-Doppler algorithm
//!
//! Cumming & Wong ch. 6, with the steps of MODEL.md §7, on data that are already range
//! compressed and first-order motion compensated (in the range-frequency domain):
//!
//! 1. azimuth FFT → 2-D frequency domain;
//! 2. in the 2-D frequency domain, where both cost no extra FFT pair:
//!    - SRC (C&W eq. 6.22, MODEL.md §7 step 4) at the reference range: multiply by
//!      `exp(−jπ f_τ² / K_src)`, `K_src = 2 v² f0³ D³ / (c R_ref f_η²)`;
//!    - the **bulk** of RCMC, exact at `R_ref`: a target at `R0` sits at `R0 / D(f_η)`,
//!      `D = sqrt(1 − c² f_η² / (4 v² f0²))` (C&W eq. 6.25), so every Doppler row is advanced by
//!      the delay `2 R_ref (1/D − 1) / c` with the phase ramp `exp(+j2π f_τ · delay)`;
//! 3. range IFFT (scaled by `1/n_rg`) → range-Doppler domain;
//! 4. the **differential** RCMC left after the bulk, `(r − R_ref)(1/D − 1)`: output bin `r` takes
//!    the input at `r + (r − R_ref)(1/D − 1)` by windowed-sinc interpolation. It is a small
//!    fraction of a cell across a few-hundred-metre swath, where the interpolator is most
//!    accurate (its error grows with the fractional shift);
//! 5. second-order MoCo (optional): per range bin, back to azimuth time (scaled `1/n_az`),
//!    multiply, forward again (MODEL.md §6, the accurate order);
//! 6. azimuth matched filter `W_a(f_η / B_a) exp(+j4π r f0 D(f_η) / c + jπ/4)` over the
//!    processed band `|f_η| ≤ B_a/2 = 2v/La` (C&W eq. 6.26), zero outside it; the `π/4`
//!    removes the stationary-phase constant of the azimuth spectrum, so that a target's peak
//!    phase is that of its σ, as in the exact backprojection image;
//! 7. azimuth IFFT, scaled by `1/n_az`.
//!
//! Only the range bins inside `[near_range_m, far_range_m]` are carried from step 5 on, and they
//! form the image: the zero-Doppler grid of MODEL.md §2, row `k` at `x = v t_k`.
//!
//! Assumptions: broadside geometry (zero Doppler centroid), Doppler band within the PRF, the
//! stop-and-go model, SRC range-invariant (its QPE is about 0.02 rad at 150 MHz broadside).

use super::fft::{FftPair, bin_frequency_hz, fft_rows, transpose, transpose_columns};
use super::phasor::cis;
use super::range_compression::RangeSpectrum;
use super::rcmc::SincInterpolator;
use super::{ImageGrid, Slc};
use crate::moco::{MocoGeometry, SecondOrder};
use crate::scene::{C_MPS, Scene};
use num_complex::Complex32;
use rayon::prelude::*;
use rustfft::FftPlanner;
use std::f64::consts::{FRAC_PI_4, PI};

/// Migration factor `D(f_η) = sqrt(1 − (λ f_η / 2v)²)` (C&W eq. 6.17); `None` beyond the
/// physical Doppler limit.
#[inline]
pub fn migration_factor(doppler_hz: f64, wavelength_m: f64, speed_mps: f64) -> Option<f64> {
    let s = wavelength_m * doppler_hz / (2.0 * speed_mps);
    let d2 = 1.0 - s * s;
    (d2 > 0.0).then(|| d2.sqrt())
}

/// The range columns `[first, last]` that the image keeps: those inside the swath.
pub fn swath_columns(scene: &Scene, n_rg: usize, tau0_s: f64, fs_hz: f64) -> (usize, usize) {
    let to_col = |r: f64| (2.0 * r / C_MPS - tau0_s) * fs_hz;
    let first = to_col(scene.swath.near_range_m).floor().max(0.0) as usize;
    let last = (to_col(scene.swath.far_range_m).ceil() as usize).min(n_rg - 1);
    (first, last)
}

/// Focuses first-order-compensated range spectra into a zero-Doppler SLC.
/// `second_order` carries the estimated track when second-order MoCo is wanted.
pub fn focus(
    spectrum: RangeSpectrum,
    scene: &Scene,
    second_order: Option<&MocoGeometry>,
    planner: &mut FftPlanner<f32>,
) -> Slc {
    let grid = spectrum.grid;
    let (n_az, n_rg) = (grid.n_az, grid.n_rg);
    let fs = grid.sample_rate_hz;
    let prf = grid.prf_hz;
    let v = scene.platform.speed_mps;
    let f0 = scene.radar.carrier_hz;
    let lambda = scene.radar.wavelength_m();
    let r_ref = scene.swath.reference_range_m();
    let az = FftPair::new(planner, n_az);
    let rg = FftPair::new(planner, n_rg);
    let dopplers: Vec<f64> = (0..n_az).map(|b| bin_frequency_hz(b, n_az, prf)).collect();
    let d_of: Vec<Option<f64>> = dopplers
        .iter()
        .map(|&f| migration_factor(f, lambda, v))
        .collect();

    // 1. Azimuth FFT, on [f_τ][t] rows.
    let mut data = spectrum.data;
    let mut buf = vec![Complex32::new(0.0, 0.0); n_az * n_rg];
    transpose(&data, &mut buf, n_az, n_rg);
    fft_rows(&mut buf, &az.forward);

    // 2. SRC, 1/K_src = c R_ref f_η² / (2 v² f0³ D³), and the bulk RCMC at R_ref, together:
    //    phase(f_τ, f_η) = 2π f_τ τ_bulk(f_η) − π f_τ² / K_src(f_η), coefficients per column.
    let src = scene.processing.src;
    let coefficients: Vec<(f64, f64)> = (0..n_az)
        .map(|b| match d_of[b] {
            Some(d) => {
                let bulk_delay_s = 2.0 * r_ref * (1.0 / d - 1.0) / C_MPS;
                let inv_ksrc = if src {
                    C_MPS * r_ref * dopplers[b].powi(2) / (2.0 * v * v * f0.powi(3) * d.powi(3))
                } else {
                    0.0
                };
                (2.0 * PI * bulk_delay_s, PI * inv_ksrc)
            }
            None => (0.0, 0.0),
        })
        .collect();
    buf.par_chunks_mut(n_az).enumerate().for_each(|(j, row)| {
        let f_tau = bin_frequency_hz(j, n_rg, fs);
        let f_tau2 = f_tau * f_tau;
        for (s, &(linear, quadratic)) in row.iter_mut().zip(&coefficients) {
            *s *= cis(linear * f_tau - quadratic * f_tau2);
        }
    });

    // 3. Range IFFT, on [f_η][f_τ] rows, scaled 1/n_rg.
    transpose(&buf, &mut data, n_rg, n_az);
    fft_rows(&mut data, &rg.inverse);
    let rg_scale = 1.0 / n_rg as f32;

    // 4. Differential RCMC: output bin j takes the input at j + (r_j − R_ref)(1/D − 1) / Δr.
    let interp = SincInterpolator::new(scene.processing.rcmc_taps);
    let dr = C_MPS / (2.0 * fs);
    let r_of = |j: usize| 0.5 * C_MPS * (grid.fast_time_start_s + j as f64 / fs);
    buf.par_chunks_mut(n_rg)
        .zip(data.par_chunks(n_rg))
        .enumerate()
        .for_each(|(b, (out, row))| {
            let Some(d) = d_of[b] else {
                out.iter_mut().for_each(|s| *s = Complex32::new(0.0, 0.0));
                return;
            };
            // pos(j) = j + (r_j − R_ref)(1/D − 1)/Δr is affine in j.
            let stretch = 1.0 / d - 1.0;
            let slope = 1.0 + stretch;
            let offset = (r_of(0) - r_ref) * stretch / dr;
            for (j, o) in out.iter_mut().enumerate() {
                let pos = j as f64 * slope + offset;
                *o = interp.interpolate(row, pos) * rg_scale;
            }
        });

    // 5–7 on the swath's range bins only, as [r][f_η] rows.
    let (first, last) = swath_columns(scene, n_rg, grid.fast_time_start_s, fs);
    let n_keep = last - first + 1;
    drop(data);
    let mut kept = vec![Complex32::new(0.0, 0.0); n_keep * n_az];
    transpose_columns(&buf, &mut kept, n_az, n_rg, first..last + 1);
    drop(buf);

    let band_half_hz = 0.5 * scene.azimuth_band_hz();
    let az_scale = 1.0 / n_az as f32;
    let window = &scene.processing.azimuth_window;
    let weights: Vec<f32> = dopplers
        .iter()
        .map(|&f| {
            if f.abs() <= band_half_hz {
                window.weight(f / scene.azimuth_band_hz()) as f32
            } else {
                0.0
            }
        })
        .collect();
    let second = second_order.map(|g| SecondOrder { geometry: g });
    let scratch_len = az
        .forward
        .get_inplace_scratch_len()
        .max(az.inverse.get_inplace_scratch_len());
    kept.par_chunks_mut(n_az).enumerate().for_each_init(
        || vec![Complex32::new(0.0, 0.0); scratch_len],
        |scratch, (i, row)| {
            let r = r_of(first + i);
            if let Some(second) = &second {
                az.inverse.process_with_scratch(row, scratch);
                row.iter_mut().for_each(|s| *s *= az_scale);
                second.apply(row, r);
                az.forward.process_with_scratch(row, scratch);
            }
            let k = 4.0 * PI * r * f0 / C_MPS;
            for (b, s) in row.iter_mut().enumerate() {
                let w = weights[b];
                if w == 0.0 {
                    *s = Complex32::new(0.0, 0.0);
                    continue;
                }
                let d = d_of[b].expect("inside the processed band D exists");
                // + π/4: the stationary-phase constant of the azimuth spectrum. The azimuth
                // phase −4π R(t)/λ has a negative second derivative −(4π/λ) v² cos³φ / R0, so
                // ∫ e^{jφ(t)} dt ≈ sqrt(2π/|φ''|) e^{jφ(t*)} e^{−jπ/4} (C&W §3.3, the principle
                // of stationary phase): without it a target's peak phase would be −π/4, not the
                // phase of its σ, and would differ by π/4 from the exact backprojection image.
                *s *= cis(k * d + FRAC_PI_4) * (w * az_scale);
            }
            az.inverse.process_with_scratch(row, scratch);
        },
    );

    let mut image = vec![Complex32::new(0.0, 0.0); n_keep * n_az];
    transpose(&kept, &mut image, n_keep, n_az);
    Slc {
        grid: ImageGrid {
            n_az,
            n_rg: n_keep,
            azimuth_origin_m: 0.0,
            azimuth_spacing_m: v / prf,
            range_origin_m: r_of(first),
            range_spacing_m: dr,
        },
        data: image,
    }
}
