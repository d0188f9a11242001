//! # Range-Doppler algorithm
//!
//! Cumming & Wong ch. 6, with the steps of MODEL.md §7, on range-compressed spectra (shared by
//! every strategy and only read here):
//!
//! 1. on the spectra's `[f_τ][t]` rows (range compression writes them in that layout),
//!    first-order MoCo along each range-frequency row (MODEL.md §6,
//!    [`crate::moco::FirstOrder`]), azimuth FFT → 2-D frequency domain;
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
//!    multiply, forward again (MODEL.md §6, the accurate order); with
//!    `processing.moco = "sata"`, then the aperture-dependent residual, per range bin in
//!    azimuth-frequency subapertures ([`crate::moco::aperture`]);
//! 6. azimuth matched filter `W_a(f_η / B_a) exp(+j4π r f0 D(f_η) / c + jπ/4)` over the
//!    processed band `|f_η| ≤ B_a/2 = 2v/La` (C&W eq. 6.26), zero outside it; the `π/4`
//!    removes the stationary-phase constant of the azimuth spectrum, so that a target's peak
//!    phase is that of its σ, as in the exact backprojection image. With
//!    `processing.azimuth_qpe_rad = φ_e` the filter also carries `exp(+j φ_e (2 f_η / B_a)²)`:
//!    a quadratic phase error of `φ_e` at the band's edges, a known defocus for testing the
//!    scorer (MODEL.md §8–9);
//! 7. azimuth IFFT, scaled by `1/n_az`.
//!
//! Only the range bins inside `[near_range_m, far_range_m]` are carried from step 5 on, and they
//! form the image: the zero-Doppler grid of MODEL.md §2, row `k` at `x = v t_k`.
//!
//! **Three passes through memory.** The steps run as three fused passes over one workspace
//! buffer, each over blocks of at most [`crate::numerics::fft::BLOCK_ROWS`] rows processed while they are
//! in cache:
//! - pass 1, the spectra's `[f_τ][t]` rows, copied into the buffer: step 1 and step 2
//!   (range-frequency rows outside the range filter's band are zero and are skipped);
//! - pass 2, the buffer's `[f_η][f_τ]` columns, gathered by a transposing copy
//!   ([`crate::numerics::fft::columns_into`]): steps 3 and 4; only the swath's bins are kept, written back
//!   into the same columns as `[r][f_η]` rows;
//! - pass 3, those `[r][f_η]` rows ([`crate::numerics::fft::rows_then_transpose`]): steps 5 to 7; each
//!   block is written as columns of the image, `[t][r]`.
//!
//! The two transposing writes use non-temporal stores on cache-line-aligned blocks (the swath
//! is widened to a multiple of 8 bins for that), and the image's pages are faulted in before
//! its scatter ([`crate::numerics::fft::zeroed_touched`]).
//!
//! Without second-order MoCo every step before the azimuth matched filter acts on each Doppler
//! row alone, so the rows the filter zeroes are not computed at all.
//!
//! **Phases.** First-order MoCo is affine in `f_τ`, the matched filter's phase affine in `r`,
//! the SRC and bulk-RCMC phase quadratic in `f_τ`: within a block each is formed by
//! recurrence from row to row ([`crate::numerics::phasor::Phasors`], f64, restarted exactly at every
//! block), and only second-order MoCo evaluates its phase per sample
//! ([`crate::numerics::phasor::rotate`]).

//! **Other algorithms.** Chirp scaling and ω-K run through these same passes and workspace
//! (`focus_variant`, `focus::frequency_domain`): they replace pass 1's phase, pass 2's range
//! step and add a phase in pass 3, and keep every MoCo step, the matched filter and the grid.
//! The RDA's own path is untouched by them.
//!
//! **Squint** (`radar.squint_deg`, docs/focusers.md): the azimuth FFT's bins are unwrapped
//! about the Doppler centroid ([`super::unwrapped_dopplers_hz`]); SRC, both RCMC steps and the
//! matched filter are evaluated at the absolute Doppler, and the processed band, the window
//! and the injected QPE are centred on the centroid. Targets stay at their zero-Doppler
//! positions.
//!
//! Assumptions: Doppler band within the PRF about the centroid, the stop-and-go model, SRC
//! range-invariant (its QPE is about 0.02 rad at 150 MHz broadside; at 10° squint SRC is
//! about 4 rad, and its range variation across a 400 m swath about 0.08 rad).

use super::frequency_domain::{RecurrentPhase, RecurrentState, RowScratch, Shared, Variant};
use super::range_compression::RangeSpectrum;
use super::rcmc::SincInterpolator;
use super::{ImageGrid, Slc};
use crate::moco::aperture::{self, Sata};
use crate::moco::{FirstOrder, MocoGeometry, SecondOrder};
use crate::numerics::fft::{
    BLOCK_ROWS, FftPair, bin_frequency_hz, columns_into, rows_then_transpose, zeroed_touched,
};
use crate::numerics::phasor::{Phasors, rotate_affine};
use crate::scene::{C_MPS, MocoOrder, Scene};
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

/// The range columns `[first, last]` that the image keeps: those inside the swath, widened at
/// the far edge (or, at the end of the record, the near edge) by at most 7 bins to a multiple
/// of 8 columns where the record allows, so that every image row is a whole number of 64-byte
/// cache lines and the focuser's last pass writes whole lines.
pub fn swath_columns(scene: &Scene, n_rg: usize, tau0_s: f64, fs_hz: f64) -> (usize, usize) {
    let to_col = |r: f64| (2.0 * r / C_MPS - tau0_s) * fs_hz;
    let first = to_col(scene.swath.near_range_m).floor().max(0.0) as usize;
    let last = (to_col(scene.swath.far_range_m).ceil() as usize).min(n_rg - 1);
    let width = (last + 1 - first).next_multiple_of(8);
    let last = (first + width - 1).min(n_rg - 1);
    let first = (last + 1).saturating_sub(width).min(first);
    (first, last)
}

/// Range bins between exact restarts of the matched filter's phase recurrence (pass 3), fixed
/// along the swath so that the image does not depend on where pass 3's blocks fall; one
/// block's length, so that the recurrence runs no longer than it did with a restart per block.
const MF_PERIOD: usize = BLOCK_ROWS;

/// Buffers the focuser reuses from one call to the next: with several strategies (or a sweep)
/// only the first call pays for touching fresh memory. The image is the caller's; a caller
/// done with one may hand it back ([`FocusWorkspace::recycle`]) for a later image.
#[derive(Debug, Default)]
pub struct FocusWorkspace {
    /// `n_rg · n_az` samples: pass 1's `[f_τ][f_η]` rows, then pass 2's `[r][f_η]` rows in
    /// the first `n_keep`.
    spectra: Vec<Complex32>,
    /// Images handed back, at most [`SPARE_IMAGES`].
    spare_images: Vec<Vec<Complex32>>,
}

/// Most images a [`FocusWorkspace`] keeps for reuse: a run's strategies' images, in a sweep.
const SPARE_IMAGES: usize = 8;

impl FocusWorkspace {
    /// Keeps `image`, the samples of an SLC the caller is done with, for a later image of the
    /// same size: its pages are then written, not faulted in and zeroed by the kernel again
    /// (a paper-scene image is 70 MB).
    pub fn recycle(&mut self, image: Vec<Complex32>) {
        if self.spare_images.len() < SPARE_IMAGES && !image.is_empty() {
            self.spare_images.push(image);
        }
    }

    /// Takes `buffer` (any contents: pass 1 writes or zeroes every row) as the spectra
    /// workspace, if there is none yet.
    pub fn adopt(&mut self, buffer: Vec<Complex32>) {
        if self.spectra.is_empty() {
            self.spectra = buffer;
        }
    }

    /// An image of `n` samples: a spare one of that size if there is one, else
    /// [`zeroed_touched`]. A spare one is not zeroed: the azimuth pass's scatter writes every
    /// sample of the image (`tests/focusing.rs` focuses into a spare full of NaN).
    fn image(&mut self, n: usize) -> Vec<Complex32> {
        match self.spare_images.iter().position(|v| v.len() == n) {
            Some(i) => self.spare_images.swap_remove(i),
            None => zeroed_touched(n),
        }
    }
}

/// Focuses the shared range spectra along an estimated track (MODEL.md §6–7): first-order
/// MoCo (unless `processing.moco = "none"`), then, for `"second"` and `"sata"`, second-order
/// MoCo inside the focuser, and for `"sata"` the aperture-dependent residual after it
/// ([`crate::moco::aperture`]). `None`, or a track equal to the nominal one, focuses with no MoCo. The spectra are
/// only read, so every strategy can focus the same range compression.
pub fn focus_estimated(
    spectrum: &RangeSpectrum,
    scene: &Scene,
    estimate: Option<&MocoGeometry>,
    workspace: &mut FocusWorkspace,
    planner: &mut FftPlanner<f32>,
) -> Slc {
    let (geometry, second, sata) = moco_steps(scene, estimate);
    focus_core(
        spectrum, scene, geometry, second, sata, None, workspace, planner,
    )
}

/// The MoCo steps `processing.moco` asks for along `estimate`: first order, second order and
/// SATA (`"sata"` runs both steps before it). A track equal to the nominal one needs none.
pub(crate) fn moco_steps<'a>(
    scene: &Scene,
    estimate: Option<&'a MocoGeometry>,
) -> (
    Option<&'a MocoGeometry>,
    Option<&'a MocoGeometry>,
    Option<&'a MocoGeometry>,
) {
    let order = scene.processing.moco;
    let geometry = estimate.filter(|g| order != MocoOrder::None && !g.is_nominal());
    let second = geometry.filter(|_| matches!(order, MocoOrder::Second | MocoOrder::Sata));
    let sata = geometry.filter(|_| order == MocoOrder::Sata);
    (geometry, second, sata)
}

/// [`focus_estimated`] with another frequency-domain algorithm's steps in place of the RDA's
/// SRC, RCMC and azimuth phase (see [`super::frequency_domain`]): the same MoCo, passes,
/// workspace and grid.
pub(crate) fn focus_variant(
    spectrum: &RangeSpectrum,
    scene: &Scene,
    estimate: Option<&MocoGeometry>,
    variant: &dyn Variant,
    workspace: &mut FocusWorkspace,
    planner: &mut FftPlanner<f32>,
) -> Slc {
    let (geometry, second, sata) = moco_steps(scene, estimate);
    focus_core(
        spectrum,
        scene,
        geometry,
        second,
        sata,
        Some(variant),
        workspace,
        planner,
    )
}

#[allow(clippy::too_many_arguments)]
fn focus_core(
    spectrum: &RangeSpectrum,
    scene: &Scene,
    first_order: Option<&MocoGeometry>,
    second_order: Option<&MocoGeometry>,
    aperture: Option<&MocoGeometry>,
    variant: Option<&dyn Variant>,
    workspace: &mut FocusWorkspace,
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
    let az_scratch_len = az
        .forward
        .get_inplace_scratch_len()
        .max(az.inverse.get_inplace_scratch_len())
        .max(az.inverse.get_immutable_scratch_len());
    let rg_scratch_len = match variant {
        None => rg.inverse.get_inplace_scratch_len(),
        Some(_) => rg
            .inverse
            .get_inplace_scratch_len()
            .max(rg.forward.get_inplace_scratch_len()),
    };
    // Absolute Doppler per bin, unwrapped about the centroid (squint; `focus` module doc):
    // every step below is written at the absolute Doppler, and the band, window and QPE are
    // centred on the centroid.
    let centroid_hz = super::doppler_centroid_hz(scene);
    let dopplers = super::unwrapped_dopplers_hz(n_az, prf, centroid_hz);
    let d_of: Vec<Option<f64>> = dopplers
        .iter()
        .map(|&f| migration_factor(f, lambda, v))
        .collect();
    let (first, last) = swath_columns(scene, n_rg, grid.fast_time_start_s, fs);
    let n_keep = last - first + 1;
    let dr = C_MPS / (2.0 * fs);
    let r_of = |j: usize| 0.5 * C_MPS * (grid.fast_time_start_s + j as f64 / fs);

    // The azimuth matched filter's weights (step 6), needed first to know which Doppler rows
    // matter. The IFFT back to azimuth time for second-order MoCo and the final IFFT each want
    // 1/n_az; both are linear, so the weights carry the two scales.
    let band_half_hz = 0.5 * scene.azimuth_band_hz();
    let second = second_order.map(SecondOrder::new);
    let scale = match second {
        Some(_) => 1.0 / (n_az as f64 * n_az as f64),
        None => 1.0 / n_az as f64,
    };
    let window = &scene.processing.azimuth_window;
    let weights: Vec<f32> = dopplers
        .iter()
        .map(|&f| {
            if (f - centroid_hz).abs() <= band_half_hz {
                (window.weight((f - centroid_hz) / scene.azimuth_band_hz()) * scale) as f32
            } else {
                0.0
            }
        })
        .collect();
    // Every step before second-order MoCo acts on each Doppler row alone, so without it a row
    // that the matched filter zeroes needs no work at all. Second-order MoCo, in azimuth time,
    // moves energy between Doppler rows, so with it every physical row is carried.
    let needed: Vec<Option<f64>> = (0..n_az)
        .map(|b| d_of[b].filter(|_| second.is_some() || weights[b] != 0.0))
        .collect();

    // Pass 1, on the spectra's [f_τ][t] rows, copied block by block into the buffer:
    //  - first-order MoCo: row j (range frequency f0 + f_τ) times exp(+j4π (f0 + f_τ)
    //    Δr_ref(t_k) / c) along pulses k (MODEL.md §6);
    //  - azimuth FFT;
    //  - SRC, 1/K_src = c R_ref f_η² / (2 v² f0³ D³), and the bulk RCMC at R_ref, together:
    //    phase(f_τ, f_η) = 2π f_τ τ_bulk(f_η) − π f_τ² / K_src(f_η), coefficients per column.
    let src = scene.processing.src;
    let shared = Shared {
        n_rg,
        fs_hz: fs,
        speed_mps: v,
        carrier_hz: f0,
        reference_range_m: r_ref,
        fast_time_start_s: grid.fast_time_start_s,
        dopplers_hz: &dopplers,
        doppler_centroid_hz: centroid_hz,
        first,
        src,
        pre_azimuth_in_pass2: second.is_some()
            && variant.is_some_and(|v: &dyn Variant| v.pre_azimuth_in_pass2()),
        range: &rg,
    };
    let rda_coefficients = || -> Vec<(f64, f64)> {
        (0..n_az)
            .map(|b| match needed[b] {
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
            .collect()
    };
    let coefficients: Option<Vec<(f64, f64)>> = match variant {
        None => Some(rda_coefficients()),
        Some(v) => v.pass1(&shared, &needed),
    };
    // Both phases are formed by recurrence from row to row (rows Δf apart) within a block,
    // restarting exactly at each block's first row and where the bins wrap to negative
    // frequencies: MoCo's is affine in f_τ, the SRC's quadratic, so its step advances by
    // exp(−j2π Δf² / K_src) per row.
    let df = fs / n_rg as f64;
    let moco = first_order.map(|g| FirstOrder::new(g, df));
    let src_curvature = Phasors::exact(
        &coefficients
            .iter()
            .flatten()
            .map(|&(_, quadratic)| -2.0 * quadratic * df * df)
            .collect::<Vec<_>>(),
    );
    // Range frequencies outside the range filter's band are zero in every pulse: their rows
    // stay zero, with no copy, MoCo, FFT or SRC.
    let silent: Vec<bool> = spectrum.in_band.iter().map(|b| !b).collect();
    let mut buf = std::mem::take(&mut workspace.spectra);
    if buf.len() != n_az * n_rg {
        buf = crate::numerics::fft::zeroed(n_az * n_rg);
    }
    buf.par_chunks_mut(n_az * BLOCK_ROWS)
        .zip(spectrum.data.par_chunks(n_az * BLOCK_ROWS))
        .enumerate()
        .for_each_init(
            || {
                (
                    vec![Complex32::new(0.0, 0.0); az_scratch_len],
                    vec![0.0f64; n_az],
                    [
                        Phasors::ones(n_az),
                        Phasors::ones(n_az),
                        Phasors::ones(n_az),
                    ],
                )
            },
            |(scratch, phases, [moco_now, src_now, src_step]), (bj, (block, rows_in))| {
                let j0 = bj * BLOCK_ROWS;
                let mut previous_hz = f64::INFINITY;
                for (dj, (row, row_in)) in block
                    .chunks_exact_mut(n_az)
                    .zip(rows_in.chunks_exact(n_az))
                    .enumerate()
                {
                    if silent[j0 + dj] {
                        // The buffer is reused from call to call: its silent rows are zeroed
                        // each time. The recurrences restart at the next row that carries
                        // signal.
                        row.fill(Complex32::new(0.0, 0.0));
                        previous_hz = f64::INFINITY;
                        continue;
                    }
                    row.copy_from_slice(row_in);
                    let f_tau = bin_frequency_hz(j0 + dj, n_rg, fs);
                    let restart = f_tau < previous_hz;
                    previous_hz = f_tau;
                    if let Some(moco) = &moco {
                        if restart {
                            moco.phases(f_tau, phases);
                            moco_now.set(phases);
                        }
                        rotate_affine(row, None, moco_now, moco.step());
                    }
                    az.forward.process_with_scratch(row, scratch);
                    let Some(coefficients) = &coefficients else {
                        continue;
                    };
                    if restart {
                        let src_phase = |f: f64, (linear, quadratic): (f64, f64)| {
                            linear * f - quadratic * f * f
                        };
                        for (p, &c) in phases.iter_mut().zip(coefficients) {
                            *p = src_phase(f_tau, c);
                        }
                        src_now.set(phases);
                        for (p, &c) in phases.iter_mut().zip(coefficients) {
                            *p = src_phase(f_tau + df, c) - src_phase(f_tau, c);
                        }
                        src_step.set(phases);
                    }
                    rotate_affine(row, None, src_now, src_step);
                    src_step.advance(&src_curvature);
                }
            },
        );
    // Pass 2, on the buffer's [f_η][f_τ] columns, gathered block by block: range IFFT (scaled
    // 1/n_rg), then the differential RCMC: output bin j takes the input at
    // j + (r_j − R_ref)(1/D − 1) / Δr. Only the swath's range bins are kept, written back into
    // the same columns of the buffer's first n_keep rows: [r][f_η].
    let interp = SincInterpolator::new(scene.processing.rcmc_taps);
    let rg_scale = 1.0 / n_rg as f32;
    let (phases_len, buf_len) = variant.map_or((0, 0), |v| v.scratch_len(&shared));
    columns_into(
        &mut buf,
        n_rg,
        n_az,
        n_keep,
        || RowScratch {
            fft: vec![Complex32::new(0.0, 0.0); rg_scratch_len],
            phases: vec![0.0; phases_len],
            buf: vec![Complex32::new(0.0, 0.0); buf_len],
        },
        |scratch, b0, block, out| {
            for (db, (row, out_row)) in block
                .chunks_exact_mut(n_rg)
                .zip(out.chunks_exact_mut(n_keep))
                .enumerate()
            {
                let Some(d) = needed[b0 + db] else {
                    out_row.fill(Complex32::new(0.0, 0.0));
                    continue;
                };
                if let Some(variant) = variant {
                    variant.range_row(&shared, b0 + db, d, row, out_row, scratch);
                    continue;
                }
                rg.inverse.process_with_scratch(row, &mut scratch.fft);
                // pos(j) = j + (r_j − R_ref)(1/D − 1)/Δr is affine in j.
                let stretch = 1.0 / d - 1.0;
                let slope = 1.0 + stretch;
                let offset = (r_of(0) - r_ref) * stretch / dr;
                let start = first as f64 * slope + offset;
                interp.resample_affine(row, start, slope, rg_scale, out_row);
            }
        },
    );

    // Pass 3, on the buffer's [r][f_η] rows, block by block: second-order MoCo (optional),
    // the azimuth matched filter, the azimuth IFFT; each block is written as columns of the
    // image, [t][r].
    // Outside the processed band the weight is zero and the phase does not matter.
    let migration: Vec<f64> = (0..n_az)
        .map(|b| {
            if weights[b] != 0.0 {
                d_of[b].unwrap_or(0.0)
            } else {
                0.0
            }
        })
        .collect();
    // The matched filter's phase at the restart of its recurrence: +π/4 (below), plus the
    // injected quadratic phase error `φ_e (2 f_η / B_a)²` of `processing.azimuth_qpe_rad`
    // (zero unless a test asks for a known defocus; constant along range, so the recurrence's
    // step does not change).
    let qpe_rad = scene.processing.azimuth_qpe_rad;
    let mf_offset: Vec<f64> = dopplers
        .iter()
        .zip(&weights)
        .map(|(&f, &w)| {
            if qpe_rad != 0.0 && w != 0.0 {
                FRAC_PI_4 + qpe_rad * ((f - centroid_hz) / band_half_hz).powi(2)
            } else {
                FRAC_PI_4
            }
        })
        .collect();
    let mf_step = Phasors::exact(
        &migration
            .iter()
            .map(|&d| 4.0 * PI * dr * f0 * d / C_MPS)
            .collect::<Vec<_>>(),
    );
    // Another algorithm's range-Doppler data are turned into the RDA's by a phase per
    // (r, f_η) (`frequency_domain`): before second-order MoCo when it runs, on every physical
    // Doppler row it carries; merged with the matched filter otherwise.
    let variant_phase =
        |b: usize, d: f64| variant.map_or(Default::default(), |v| v.pre_azimuth(&shared, b, d));
    let recurrent = |phase: Vec<super::frequency_domain::RangePhase>| {
        RecurrentPhase::new(phase, r_ref, dr, MF_PERIOD)
    };
    let pre = variant
        .filter(|_| second.is_some() && !shared.pre_azimuth_in_pass2)
        .map(|_| {
            recurrent(
                (0..n_az)
                    .map(|b| needed[b].map_or(Default::default(), |d| variant_phase(b, d)))
                    .collect(),
            )
        });
    let merged = variant.filter(|_| second.is_none()).map(|_| {
        recurrent(
            (0..n_az)
                .map(|b| {
                    if weights[b] == 0.0 {
                        return Default::default();
                    }
                    let p = variant_phase(b, migration[b]);
                    super::frequency_domain::RangePhase {
                        alpha_rad_per_m: 4.0 * PI * f0 * migration[b] / C_MPS + p.alpha_rad_per_m,
                        beta_rad: mf_offset[b] + p.beta_rad,
                        gamma_rad_per_m2: p.gamma_rad_per_m2,
                    }
                })
                .collect(),
        )
    });
    // SATA (`processing.moco = "sata"`, `moco::aperture`): after second-order MoCo, on each
    // range bin's azimuth spectrum, on the flat reference surface (height 0) or the DEM.
    let sata = aperture.map(|g| {
        Sata::new(
            g,
            n_az,
            scene.azimuth_band_hz(),
            aperture::subapertures_for(&g.dem),
            0.0,
            planner,
        )
    });
    let mut image = workspace.image(n_az * n_keep);
    rows_then_transpose(
        &buf[..n_keep * n_az],
        n_keep,
        n_az,
        &mut image,
        &vec![true; n_az],
        || {
            (
                vec![Complex32::new(0.0, 0.0); az_scratch_len],
                vec![0.0f64; n_az],
                Phasors::ones(n_az),
                RecurrentState::new(if variant.is_some() { n_az } else { 0 }),
                sata.as_ref().map(Sata::scratch),
            )
        },
        |(scratch, phases, mf_now, state, sata_scratch), i0, rows_in, block| {
            let r_at = |i: usize| r_of(first + i);
            match &second {
                Some(second) => {
                    match &pre {
                        Some(pre) => {
                            block.copy_from_slice(rows_in);
                            pre.apply(block, i0, r_at, None, state);
                            az.inverse.process_with_scratch(block, scratch);
                        }
                        None => az
                            .inverse
                            .process_immutable_with_scratch(rows_in, block, scratch),
                    }
                    for (di, row) in block.chunks_exact_mut(n_az).enumerate() {
                        second.apply_with(row, r_of(first + i0 + di), phases);
                        az.forward.process_with_scratch(row, scratch);
                        if let (Some(sata), Some(s)) = (&sata, sata_scratch.as_mut()) {
                            sata.apply(row, r_of(first + i0 + di), s);
                        }
                    }
                }
                None => block.copy_from_slice(rows_in),
            }
            if let Some(merged) = &merged {
                merged.apply(block, i0, r_at, Some(&weights), state);
                az.inverse.process_with_scratch(block, scratch);
                return;
            }
            // + π/4: the stationary-phase constant of the azimuth spectrum. The azimuth
            // phase −4π R(t)/λ has a negative second derivative −(4π/λ) v² cos³φ / R0, so
            // ∫ e^{jφ(t)} dt ≈ sqrt(2π/|φ''|) e^{jφ(t*)} e^{−jπ/4} (C&W §3.3, the
            // principle of stationary phase): without it a target's peak phase would be
            // −π/4, not the phase of its σ, and would differ by π/4 from the exact
            // backprojection image. The phase is affine in r: by recurrence along the
            // range bins, restarted exactly at every MF_PERIOD-th bin of the swath whatever
            // the blocks (their boundaries follow the image's address, for whole-line
            // stores). A block that starts between two restarts catches up from the last one
            // with the same multiplications, so every bin's phasor is the same bits for any
            // partition, and the image does not depend on where it was allocated.
            for (di, row) in block.chunks_exact_mut(n_az).enumerate() {
                let i = i0 + di;
                if di == 0 || i % MF_PERIOD == 0 {
                    let restart = i / MF_PERIOD * MF_PERIOD;
                    let k = 4.0 * PI * r_of(first + restart) * f0 / C_MPS;
                    for ((p, &d), &offset) in phases.iter_mut().zip(&migration).zip(&mf_offset) {
                        *p = k * d + offset;
                    }
                    mf_now.set(phases);
                    for _ in restart..i {
                        mf_now.advance(&mf_step);
                    }
                }
                rotate_affine(row, Some(&weights), mf_now, &mf_step);
            }
            az.inverse.process_with_scratch(block, scratch);
        },
    );
    workspace.spectra = buf;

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
