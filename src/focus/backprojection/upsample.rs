//! # Range upsampling of the compressed pulses
//!
//! Parent module doc, "Range data": each pulse's `n`-bin range spectrum `X` is zero-padded at
//! Nyquist to `U n` bins and inverse transformed, scaled `1 / n`:
//! `y[j] = (1/n) Σ_f X[f] e^{j2π f_s j / (U n)}`, `f_s` the bin's signed frequency (bins below
//! `n/2` positive, the rest `f − n`).
//!
//! - [`upsample_pulse`] is that formula as written: one inverse FFT of `U n` points. It is the
//!   slow exact reference.
//! - [`Upsampler`] is the fast path. Backprojection needs only a window of the output, a few
//!   hundred of the `U n` samples, and the zero padding is 7/8 of the long transform. With
//!   `j = U m + k`, `e^{j2π f_s j/(U n)} = e^{j2π f m / n} · e^{j2π f_s k / (U n)}`, so the
//!   output's phase `k` is the `n`-point inverse FFT of `X` times the ramp `e^{j2π f_s k/(U n)}`:
//!   `U` transforms of `n` points (`U n log₂ n` butterflies for `U n log₂(U n)`). They run
//!   in the first cache level, need no zeros, and write only the window's samples. The ramps
//!   are formed once, in f64. Test `the_polyphase_window_matches_the_long_transform` compares the
//!   two.

use num_complex::Complex32;
use rustfft::{Fft, FftPlanner};
use std::f64::consts::TAU;
use std::sync::Arc;

/// Upsamples one compressed pulse by `factor` from its range spectrum (`n` bins, FFT order):
/// zeros inserted at Nyquist (the spectral minimum of baseband data), inverse FFT of length
/// `n · factor`, scaled `1 / n` so that sample `factor · i` equals fast-time sample `i`.
pub fn upsample_pulse(
    spectrum_row: &[Complex32],
    factor: usize,
    planner: &mut FftPlanner<f32>,
) -> Vec<Complex32> {
    let n = spectrum_row.len();
    let mut padded = vec![Complex32::new(0.0, 0.0); n * factor];
    pad_spectrum(spectrum_row, &mut padded);
    planner.plan_fft_inverse(n * factor).process(&mut padded);
    let scale = 1.0 / n as f32;
    padded.iter_mut().for_each(|s| *s *= scale);
    padded
}

/// Copies an `n`-bin spectrum into the longer `padded`, the zeros at Nyquist: bins below
/// `n/2` stay at the start, the rest (negative frequencies) go to the end.
fn pad_spectrum(row: &[Complex32], padded: &mut [Complex32]) {
    let (n, m) = (row.len(), padded.len());
    let half = n / 2;
    padded
        .iter_mut()
        .for_each(|s| *s = Complex32::new(0.0, 0.0));
    padded[..half].copy_from_slice(&row[..half]);
    padded[m - (n - half)..].copy_from_slice(&row[half..]);
}

/// The window `s_lo..s_lo + len` of [`upsample_pulse`]'s output, by `factor` transforms of
/// `n` points (module doc).
pub struct Upsampler {
    n: usize,
    factor: usize,
    ifft: Arc<dyn Fft<f32>>,
    /// `[k][f]`: `e^{j2π f_s k / (U n)}`, `k = 1..U` (phase 0 needs none).
    ramps: Vec<Complex32>,
}

/// What one thread needs to run an [`Upsampler`]: a transform buffer and its scratch.
pub struct UpsampleScratch {
    buf: Vec<Complex32>,
    scratch: Vec<Complex32>,
}

impl Upsampler {
    /// For spectra of `n` bins, upsampled `factor` times.
    pub fn new(n: usize, factor: usize, planner: &mut FftPlanner<f32>) -> Self {
        let half = n / 2;
        let ramps = (1..factor)
            .flat_map(|k| {
                (0..n).map(move |f| {
                    let fs = if f < half {
                        f as f64
                    } else {
                        f as f64 - n as f64
                    };
                    let (s, c) = (TAU * fs * k as f64 / (factor * n) as f64).sin_cos();
                    Complex32::new(c as f32, s as f32)
                })
            })
            .collect();
        Self {
            n,
            factor,
            ifft: planner.plan_fft_inverse(n),
            ramps,
        }
    }

    /// A buffer set for [`Self::window`].
    pub fn scratch(&self) -> UpsampleScratch {
        UpsampleScratch {
            buf: vec![Complex32::new(0.0, 0.0); self.n],
            scratch: vec![Complex32::new(0.0, 0.0); self.ifft.get_inplace_scratch_len()],
        }
    }

    /// Writes samples `s_lo..s_lo + dst.len()` of the upsampled pulse of `spectrum_row` into
    /// `dst`. Panics if the row is not `n` bins or the window ends past `factor · n`.
    pub fn window(
        &self,
        spectrum_row: &[Complex32],
        s_lo: usize,
        dst: &mut [Complex32],
        work: &mut UpsampleScratch,
    ) {
        let (n, u) = (self.n, self.factor);
        assert!(
            spectrum_row.len() == n && s_lo + dst.len() <= n * u,
            "upsample: a row of {} bins for {n}, or a window {s_lo}+{} past {}",
            spectrum_row.len(),
            dst.len(),
            n * u
        );
        if dst.is_empty() {
            return;
        }
        let scale = 1.0 / n as f32;
        let s_hi = s_lo + dst.len();
        for k in 0..u {
            // Output phase k holds j = U m + k; the window's m run from the first j ≥ s_lo.
            let m_lo = (s_lo + u - 1 - k) / u;
            if u * m_lo + k >= s_hi {
                continue;
            }
            let m_hi = (s_hi - 1 - k) / u;
            if k == 0 {
                work.buf.copy_from_slice(spectrum_row);
            } else {
                let ramp = &self.ramps[(k - 1) * n..k * n];
                for ((b, x), r) in work.buf.iter_mut().zip(spectrum_row).zip(ramp) {
                    *b = x * r;
                }
            }
            self.ifft
                .process_with_scratch(&mut work.buf, &mut work.scratch);
            for m in m_lo..=m_hi {
                dst[u * m + k - s_lo] = work.buf[m] * scale;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The polyphase window against the long transform, on a noise-like spectrum of an odd and
    /// an even length, for windows at the start, the middle and the end: the difference is f32
    /// rounding of two FFT orders, `~ 2⁻²⁴ log₂(U n)` relative to the RMS sample.
    #[test]
    fn the_polyphase_window_matches_the_long_transform() {
        let mut planner = FftPlanner::new();
        for n in [1440usize, 375] {
            let row: Vec<Complex32> = (0..n)
                .map(|i| {
                    let f = i as f32;
                    Complex32::new((0.37 * f).sin(), (1.1 * f * f / n as f32).cos())
                })
                .collect();
            let full = upsample_pulse(&row, 8, &mut planner);
            let rms =
                (full.iter().map(|s| s.norm_sqr() as f64).sum::<f64>() / full.len() as f64).sqrt();
            let up = Upsampler::new(n, 8, &mut planner);
            let mut work = up.scratch();
            for (s_lo, len) in [(0, 97), (3 * n + 5, 1203), (8 * n - 333, 333), (17, 1)] {
                let mut dst = vec![Complex32::new(f32::NAN, 0.0); len];
                up.window(&row, s_lo, &mut dst, &mut work);
                let worst = dst
                    .iter()
                    .zip(&full[s_lo..s_lo + len])
                    .map(|(a, b)| (a - b).norm() as f64)
                    .fold(0.0, f64::max);
                eprintln!(
                    "n {n}, window {s_lo}+{len}: worst {:.2e} of RMS",
                    worst / rms
                );
                assert!(
                    worst <= 1e-5 * rms,
                    "n {n}, window {s_lo}+{len}: worst difference {worst:.3e}, RMS {rms:.3e}"
                );
            }
        }
    }
}
