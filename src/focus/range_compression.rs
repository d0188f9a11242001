//! # Range compression
//!
//! Matched filtering in the range-frequency domain, `H(f_τ) = W_r(f_τ / B) · conj(FFT(replica))`
//! (MODEL.md §7 step 1; Cumming & Wong §3.4, "option 2": the filter is the conjugate spectrum of
//! the time-reversed replica's conjugate, i.e. of the replica itself).
//!
//! **Equalisation.** A finite chirp's spectrum `S(f)` is not flat: its Fresnel ripple, a few
//! tenths of a dB across the band and −6 dB in `|S|²` at the band edges for `B·Tp = 750`,
//! multiplies the window in the plain matched filter's output `W |S|²`. That widens the uniform
//! IRW by 0.9 % and lifts a −35 dB Taylor's PSLR to −33.9 dB. The default
//! [`RangeFilter::Equalised`] therefore divides by `|S(f)|²` (normalised to its in-band mean)
//! inside the band, so the compressed spectrum is `W` and the response is the window's own;
//! [`RangeFilter::Matched`] is MODEL.md's plain form, kept for comparison (it maximises SNR).
//!
//! The replica is the transmitted chirp `exp(jπ Kr τ²)`, `|τ| ≤ Tp/2`, sampled on the echo's
//! own sample clock and centred on index 0 (negative times wrapped to the end), so a target at
//! delay `τd` compresses to fast time `τd` with no bulk shift.
//!
//! The output stays in the range-frequency domain, as range-frequency rows `[n_rg][n_az]`
//! ([`RangeSpectrum`]): the first-order MoCo and the range-Doppler focuser both work there, and
//! it is computed once and shared by every strategy.
//! No scale is applied here; the range IFFT that follows divides by `n_rg`.

use crate::echo::RawEcho;
use crate::numerics::fft::{
    bin_frequency_hz, fft_rows, rows_then_transpose, transpose_columns, zeroed_touched,
};
use crate::numerics::window::Window;
use crate::scene::{DataGrid, Radar};
use num_complex::{Complex, Complex32};
use rayon::prelude::*;
use rustfft::FftPlanner;
use std::f64::consts::PI;

pub use crate::scene::RangeFilter;

/// Range-compressed data in the range-frequency domain, one row per range-frequency bin:
/// `data[j·n_az + k]` is bin `j` (at `bin_frequency_hz(j, n_rg, fs)`) of pulse `k`,
/// `[n_rg][n_az]`, the transpose of the echo's layout. Every azimuth pass that follows wants
/// those rows, so compression writes them, in the same pass as its range FFTs, once per run,
/// instead of each strategy's focus transposing the shared spectra again.
#[derive(Debug, Clone)]
pub struct RangeSpectrum {
    pub grid: DataGrid,
    pub data: Vec<Complex32>,
    /// `in_band[j]`: range-frequency bin `j` lies inside the range filter's band. The other
    /// bins are zero in every pulse, and the focuser skips them.
    pub in_band: Vec<bool>,
}

impl RangeSpectrum {
    /// The range spectra of pulses `pulses`, as rows: `[pulses.len()][n_rg]`.
    pub fn pulses(&self, pulses: std::ops::Range<usize>) -> Vec<Complex32> {
        let mut out = vec![Complex32::new(0.0, 0.0); pulses.len() * self.grid.n_rg];
        transpose_columns(&self.data, &mut out, self.grid.n_rg, self.grid.n_az, pulses);
        out
    }
}

/// The samples of the transmitted chirp `exp(jπ Kr τ²)`, `|τ| ≤ Tp/2`, on the echo's clock,
/// each with its index on an `n_rg`-point grid centred on index 0 (negative times wrapped to
/// the end), in f64: the range filter's replica and the CPHD's reference waveform
/// (`output::cphd::signal`) are both built from these.
pub fn replica_taps(radar: &Radar, grid: &DataGrid) -> impl Iterator<Item = (usize, Complex<f64>)> {
    let n = grid.n_rg;
    let fs = grid.sample_rate_hz;
    let kr = radar.chirp_rate_hz_per_s();
    let half_tp = 0.5 * radar.pulse_len_s;
    let half_len = (half_tp * fs).floor() as isize;
    (-half_len..=half_len).filter_map(move |m| {
        let tau = m as f64 / fs;
        (tau.abs() <= half_tp).then(|| {
            (
                m.rem_euclid(n as isize) as usize,
                Complex::<f64>::from_polar(1.0, PI * kr * tau * tau),
            )
        })
    })
}

/// The spectrum of the transmitted chirp ([`replica_taps`]) on an `n_rg`-point grid.
fn replica_spectrum(
    radar: &Radar,
    grid: &DataGrid,
    planner: &mut FftPlanner<f32>,
) -> Vec<Complex32> {
    let mut replica = vec![Complex32::new(0.0, 0.0); grid.n_rg];
    for (idx, z) in replica_taps(radar, grid) {
        replica[idx] += Complex32::new(z.re as f32, z.im as f32);
    }
    let fft = planner.plan_fft_forward(grid.n_rg);
    fft.process(&mut replica);
    replica
}

/// The range reference filter on an `n_rg`-point grid: `W_r(f/B) · conj(S(f))`, and for
/// [`RangeFilter::Equalised`] divided by `|S(f)|² / mean |S|²` as well, so that the compressed
/// spectrum is exactly the window over the band.
pub fn matched_filter(
    radar: &Radar,
    window: &Window,
    filter: RangeFilter,
    grid: &DataGrid,
    planner: &mut FftPlanner<f32>,
) -> Vec<Complex32> {
    filter_of(
        &replica_spectrum(radar, grid, planner),
        radar,
        window,
        filter,
        grid,
    )
}

/// [`matched_filter`] from the replica's spectrum.
fn filter_of(
    replica: &[Complex32],
    radar: &Radar,
    window: &Window,
    filter: RangeFilter,
    grid: &DataGrid,
) -> Vec<Complex32> {
    let n = grid.n_rg;
    let fs = grid.sample_rate_hz;
    let in_band: Vec<f64> = (0..n)
        .map(|j| window.weight(bin_frequency_hz(j, n, fs) / radar.bandwidth_hz))
        .collect();
    // Mean in-band energy of the replica spectrum: the scale of the equalised filter, and a
    // floor so that no bin is divided by almost nothing.
    let (sum, count) = replica
        .iter()
        .zip(&in_band)
        .filter(|(_, w)| **w > 0.0)
        .fold((0.0f64, 0usize), |(s, c), (r, _)| {
            (s + r.norm_sqr() as f64, c + 1)
        });
    let mean_energy = if count > 0 { sum / count as f64 } else { 1.0 };
    replica
        .iter()
        .zip(&in_band)
        .map(|(r, &w)| {
            if w == 0.0 {
                return Complex32::new(0.0, 0.0);
            }
            let gain = match filter {
                RangeFilter::Matched => 1.0,
                RangeFilter::Equalised => {
                    mean_energy / (r.norm_sqr() as f64).max(1e-3 * mean_energy)
                }
            };
            r.conj() * (w * gain) as f32
        })
        .collect()
}

/// What range compression does to a unit target and to white noise: the scales that the
/// theoretical peak and the noise floor of an image are built from (MODEL.md §8, peak loss).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeGains {
    /// Peak of a compressed unit-amplitude chirp, `|Σ_k H_k S_k| / N` (with the `1/N` of the
    /// range IFFT that follows): `Tp · fs` samples for the plain matched filter and a uniform
    /// window, the number of samples under the pulse.
    pub peak: f64,
    /// Output noise power per unit input noise power per sample, `Σ_k |H_k|² / N`.
    pub noise_power: f64,
}

impl RangeGains {
    /// The SNR gain `peak² / noise_power` (`Tp · fs` for the matched, uniform filter; the
    /// equalised filter and a window give a little less).
    pub fn snr_gain(&self) -> f64 {
        self.peak * self.peak / self.noise_power
    }
}

/// The [`RangeGains`] of the filter [`matched_filter`] builds, computed from that filter and
/// the replica spectrum it is built from, in f64.
pub fn gains(
    radar: &Radar,
    window: &Window,
    filter: RangeFilter,
    grid: &DataGrid,
    planner: &mut FftPlanner<f32>,
) -> RangeGains {
    let s = replica_spectrum(radar, grid, planner);
    let h = filter_of(&s, radar, window, filter, grid);
    let n = grid.n_rg as f64;
    let to64 = |z: &Complex32| Complex::<f64>::new(z.re as f64, z.im as f64);
    let coherent: Complex<f64> = h.iter().zip(&s).map(|(h, s)| to64(h) * to64(s)).sum();
    let noise: f64 = h.iter().map(|h| to64(h).norm_sqr()).sum();
    RangeGains {
        peak: coherent.norm() / n,
        noise_power: noise / n,
    }
}

/// Range-compresses raw data: range FFT per pulse, times the matched filter, written in the
/// [`RangeSpectrum`] layout, range-frequency rows. The echo is only read.
pub fn compress(
    echo: &RawEcho,
    radar: &Radar,
    window: &Window,
    range_filter: RangeFilter,
    planner: &mut FftPlanner<f32>,
) -> RangeSpectrum {
    let grid = echo.grid;
    let (n_az, n_rg) = (grid.n_az, grid.n_rg);
    let filter = matched_filter(radar, window, range_filter, &grid, planner);
    let in_band: Vec<bool> = filter
        .iter()
        .map(|h| *h != Complex32::new(0.0, 0.0))
        .collect();
    let fft = planner.plan_fft_forward(n_rg);
    let scratch_len = fft.get_immutable_scratch_len();
    // Rows outside the band stay as `zeroed_touched` leaves them: zero, never written.
    let mut data = zeroed_touched(n_az * n_rg);
    rows_then_transpose(
        &echo.data,
        n_az,
        n_rg,
        &mut data,
        &in_band,
        || vec![Complex32::new(0.0, 0.0); scratch_len],
        |scratch, _, echo_rows, pulses| {
            // Straight from the echo into the block: the echo is only read.
            fft.process_immutable_with_scratch(echo_rows, pulses, scratch);
            for pulse in pulses.chunks_exact_mut(n_rg) {
                for (s, h) in pulse.iter_mut().zip(&filter) {
                    *s *= h;
                }
            }
        },
    );
    RangeSpectrum {
        grid,
        data,
        in_band,
    }
}

/// Back to fast time: range IFFT per pulse, scaled by `1 / n_rg` so that the round trip is the
/// identity. Returns `[n_az][n_rg]` compressed pulses.
pub fn to_fast_time(spectrum: &RangeSpectrum, planner: &mut FftPlanner<f32>) -> Vec<Complex32> {
    let n = spectrum.grid.n_rg;
    let fft = planner.plan_fft_inverse(n);
    let mut data = spectrum.pulses(0..spectrum.grid.n_az);
    fft_rows(&mut data, &fft);
    let scale = 1.0 / n as f32;
    data.par_iter_mut().for_each(|s| *s *= scale);
    data
}
