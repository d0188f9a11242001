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
//! - **Band-limited spectra** ([`Upsampler::band_limited`]): the range filter leaves every bin
//!   outside `|f| ≤ B/2` zero (`RangeSpectrum::in_band`), and at the default `fs/B = 1.2` the
//!   band fills only `P = B/(2 fs) = 0.417` of the sample rate. The window is then formed from
//!   the pulse at its own rate, one `n`-point inverse FFT, by an FIR interpolator per phase: the
//!   Kaiser-windowed sinc `h_a(i) = sinc(a − i) I₀(β sqrt(1 − ((a − i)/(T/2))²)) / I₀(β)` of
//!   `T` taps `i = −T/2 + 1 … T/2` at the fractions `a = k/U`, each phase normalised to unit DC
//!   gain, the samples taken periodically (the long transform's output is periodic in `n`).
//!   The ideal low-pass is the sinc's (cut-off at half the sample rate); the transition band
//!   `P … 1 − P` holds no signal and no image, so the only error is the window's passband
//!   ripple and stop-band leakage, which Kaiser's design formula (Oppenheim and Schafer,
//!   eq. 7.63) puts at `A = 14.36 (1 − 2P)(T − 1) + 7.95` dB below the signal, with
//!   `β = 0.1102 (A − 8.7)`. [`Upsampler::band_limited`] takes the smallest `T`, a multiple of
//!   4, with `A ≥` [`FIR_ATTENUATION_DB`] (36 taps at the default band), and keeps the
//!   transforms where `P` exceeds [`FIR_MAX_BAND`]. Cost: one transform of `n` and `(U − 1) T`
//!   multiply-adds per window sample, against `U` transforms; at the default chip's window
//!   (about a tenth of the pulse) a fifth of the time. Test
//!   `the_fir_window_matches_the_long_transform_within_the_design_error` measures the error on
//!   band-limited noise against the long transform.

use crate::numerics::window::bessel_i0;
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

/// The attenuation the FIR interpolator is designed for (module doc), dB.
pub const FIR_ATTENUATION_DB: f64 = 90.0;
/// The widest band `P = max|f| / fs` the FIR interpolator is used for: above it the
/// transition band narrows and the taps grow past the transforms' cost.
pub const FIR_MAX_BAND: f64 = 0.45;
/// The most taps per phase (module doc).
const FIR_MAX_TAPS: usize = 64;

/// The window `s_lo..s_lo + len` of [`upsample_pulse`]'s output, by `factor` transforms of
/// `n` points, or for band-limited spectra by one transform and an FIR interpolator (module
/// doc).
pub struct Upsampler {
    n: usize,
    factor: usize,
    ifft: Arc<dyn Fft<f32>>,
    /// `[k][f]`: `e^{j2π f_s k / (U n)}`, `k = 1..U` (phase 0 needs none).
    ramps: Vec<Complex32>,
    /// The FIR interpolator of a band-limited spectrum, if any.
    fir: Option<Fir>,
}

/// `T` taps per phase `k = 1..U`: `taps[(k − 1) T + t] = h_{k/U}(t − T/2 + 1)` (module doc).
struct Fir {
    taps_per_phase: usize,
    taps: Vec<f32>,
}

impl Fir {
    /// The design for spectra whose largest `|f| / fs` is `band` (module doc); `None` where the
    /// band is too wide.
    fn design(band: f64, factor: usize) -> Option<Self> {
        if !(band.is_finite() && band > 0.0 && band <= FIR_MAX_BAND) {
            return None;
        }
        let per_tap_db = 14.36 * (1.0 - 2.0 * band);
        let needed = ((FIR_ATTENUATION_DB - 7.95) / per_tap_db + 1.0).ceil() as usize;
        let taps_per_phase = needed.div_ceil(4) * 4;
        if taps_per_phase > FIR_MAX_TAPS {
            return None;
        }
        let attenuation_db = per_tap_db * (taps_per_phase - 1) as f64 + 7.95;
        let beta = 0.1102 * (attenuation_db - 8.7);
        let half = (taps_per_phase / 2) as f64;
        let mut taps = Vec::with_capacity((factor - 1) * taps_per_phase);
        for k in 1..factor {
            let a = k as f64 / factor as f64;
            let phase: Vec<f64> = (0..taps_per_phase)
                .map(|t| {
                    let x = a - (t as f64 - half + 1.0);
                    let arg = (1.0 - (x / half).powi(2)).max(0.0).sqrt();
                    crate::numerics::sinc::sinc(x) * bessel_i0(beta * arg) / bessel_i0(beta)
                })
                .collect();
            let dc: f64 = phase.iter().sum();
            taps.extend(phase.iter().map(|h| (h / dc) as f32));
        }
        Some(Self {
            taps_per_phase,
            taps,
        })
    }
}

/// What one thread needs to run an [`Upsampler`]: a transform buffer and its scratch, and
/// the FIR interpolator's real and imaginary samples and sums.
pub struct UpsampleScratch {
    buf: Vec<Complex32>,
    scratch: Vec<Complex32>,
    x_re: Vec<f32>,
    x_im: Vec<f32>,
    acc_re: Vec<f32>,
    acc_im: Vec<f32>,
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
            fir: None,
        }
    }

    /// For spectra of `n` bins every one of whose non-zero bins has `|f_s| / n ≤ band`: the FIR
    /// interpolator where the band allows it (module doc), else [`Self::new`]'s transforms.
    pub fn band_limited(n: usize, factor: usize, band: f64, planner: &mut FftPlanner<f32>) -> Self {
        let mut up = Self::new(n, factor, planner);
        up.fir = Fir::design(band, factor);
        up
    }

    /// The FIR interpolator's taps per phase, if it is used (module doc).
    pub fn fir_taps(&self) -> Option<usize> {
        self.fir.as_ref().map(|f| f.taps_per_phase)
    }

    /// A buffer set for [`Self::window`].
    pub fn scratch(&self) -> UpsampleScratch {
        UpsampleScratch {
            buf: vec![Complex32::new(0.0, 0.0); self.n],
            scratch: vec![Complex32::new(0.0, 0.0); self.ifft.get_inplace_scratch_len()],
            x_re: Vec::new(),
            x_im: Vec::new(),
            acc_re: Vec::new(),
            acc_im: Vec::new(),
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
        if let Some(fir) = &self.fir {
            self.window_fir(fir, spectrum_row, s_lo, dst, work);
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

impl Upsampler {
    /// [`Self::window`] by the FIR interpolator (module doc).
    fn window_fir(
        &self,
        fir: &Fir,
        spectrum_row: &[Complex32],
        s_lo: usize,
        dst: &mut [Complex32],
        work: &mut UpsampleScratch,
    ) {
        let (n, u, taps) = (self.n, self.factor, fir.taps_per_phase);
        work.buf.copy_from_slice(spectrum_row);
        self.ifft
            .process_with_scratch(&mut work.buf, &mut work.scratch);
        let scale = 1.0 / n as f32;
        let s_hi = s_lo + dst.len();
        // Output j = U m + k reads samples m − T/2 + 1 … m + T/2: the window's base samples
        // m_lo..=m_hi and T − 1 more, taken periodically.
        let (m_lo, m_hi) = (s_lo / u, (s_hi - 1) / u);
        let count = m_hi - m_lo + 1;
        let len = count + taps - 1;
        let first = m_lo as isize - (taps / 2) as isize + 1;
        work.x_re.clear();
        work.x_im.clear();
        for q in 0..len as isize {
            let s = work.buf[(first + q).rem_euclid(n as isize) as usize] * scale;
            work.x_re.push(s.re);
            work.x_im.push(s.im);
        }
        let centre = taps / 2 - 1;
        scatter_phase(
            dst,
            (u * m_lo, u, s_lo),
            &work.x_re[centre..centre + count],
            &work.x_im[centre..centre + count],
        );
        work.acc_re.resize(count, 0.0);
        work.acc_im.resize(count, 0.0);
        for k in 1..u {
            let h = &fir.taps[(k - 1) * taps..k * taps];
            work.acc_re.iter_mut().for_each(|a| *a = 0.0);
            work.acc_im.iter_mut().for_each(|a| *a = 0.0);
            fir_sums(
                h,
                &work.x_re,
                &work.x_im,
                &mut work.acc_re,
                &mut work.acc_im,
            );
            scatter_phase(dst, (u * m_lo + k, u, s_lo), &work.acc_re, &work.acc_im);
        }
    }
}

/// Writes output phase samples `(re[q], im[q])`, upsampled index `j = first + step q`, into
/// `dst` (the window from `s_lo`) where `j` falls in it: the `q` range is found once, so the
/// copy has no test per sample (a test per sample made this copy a third of the window's time
/// in a profile of FFBP on the whole `paper` grid).
fn scatter_phase(
    dst: &mut [Complex32],
    (first, step, s_lo): (usize, usize, usize),
    re: &[f32],
    im: &[f32],
) {
    let s_hi = s_lo + dst.len();
    let count = re.len().min(im.len());
    // j ≥ s_lo from q_lo on, j < s_hi below q_hi.
    let q_lo = s_lo.saturating_sub(first).div_ceil(step);
    let q_hi = s_hi.saturating_sub(first).div_ceil(step).min(count);
    if q_lo >= q_hi {
        return;
    }
    let start = first + step * q_lo - s_lo;
    for ((d, &a), &b) in dst[start..]
        .iter_mut()
        .step_by(step)
        .zip(&re[q_lo..q_hi])
        .zip(&im[q_lo..q_hi])
    {
        *d = Complex32::new(a, b);
    }
}

/// `acc[q] += Σ_t h[t] x[q + t]` for the real and imaginary parts: on AVX-512F or AVX2 where
/// the CPU has it, else portable; the same operations in the same order either way (per lane,
/// no FMA), so the same bits.
fn fir_sums(h: &[f32], x_re: &[f32], x_im: &[f32], acc_re: &mut [f32], acc_im: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f") {
        // SAFETY: the CPU has AVX-512F, checked just above.
        unsafe { fir_sums_avx512(h, x_re, x_im, acc_re, acc_im) };
        return;
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        unsafe { fir_sums_avx2(h, x_re, x_im, acc_re, acc_im) };
        return;
    }
    fir_sums_portable(h, x_re, x_im, acc_re, acc_im);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn fir_sums_avx512(h: &[f32], x_re: &[f32], x_im: &[f32], acc_re: &mut [f32], acc_im: &mut [f32]) {
    fir_sums_portable(h, x_re, x_im, acc_re, acc_im);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn fir_sums_avx2(h: &[f32], x_re: &[f32], x_im: &[f32], acc_re: &mut [f32], acc_im: &mut [f32]) {
    fir_sums_portable(h, x_re, x_im, acc_re, acc_im);
}

/// Four taps per sweep over the sums, so that each sum is loaded and stored once per four
/// taps; the loops over `q` have no bounds check, so LLVM vectorises them.
#[inline(always)]
fn fir_sums_portable(
    h: &[f32],
    x_re: &[f32],
    x_im: &[f32],
    acc_re: &mut [f32],
    acc_im: &mut [f32],
) {
    let count = acc_re.len();
    assert!(h.len().is_multiple_of(4) && x_re.len() >= count + h.len() - 1);
    assert!(x_im.len() == x_re.len() && acc_im.len() == count);
    for (t, w) in h.chunks_exact(4).enumerate() {
        let w = [w[0], w[1], w[2], w[3]];
        fir_sweep(&w, &x_re[4 * t..], acc_re);
        fir_sweep(&w, &x_im[4 * t..], acc_im);
    }
}

/// `acc[q] += Σ_{i<4} w[i] x[q + i]`. A function, not a closure: a closure is compiled on its
/// own where LLVM does not inline it, without the target features of the caller it was
/// inlined into (perf of the whole `paper` FFBP run showed this sweep at 7 % as a baseline
/// x86-64 closure beside the AVX2 caller).
#[inline(always)]
fn fir_sweep(w: &[f32; 4], x: &[f32], acc: &mut [f32]) {
    let count = acc.len();
    let (x0, x1, x2, x3) = (
        &x[..count],
        &x[1..1 + count],
        &x[2..2 + count],
        &x[3..3 + count],
    );
    let [w0, w1, w2, w3] = *w;
    for ((((a, &a0), &a1), &a2), &a3) in acc.iter_mut().zip(x0).zip(x1).zip(x2).zip(x3) {
        *a += (w0 * a0 + w1 * a1) + (w2 * a2 + w3 * a3);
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

    /// The FIR window against the long transform on band-limited noise (every bin with
    /// `|f_s| > P n` zero, `P = 150/360` as at the default `B` and `fs`, the rest
    /// pseudo-random), windows at the start (wrapping), the middle and the end: the RMS error
    /// within Kaiser's design ripple `10^(−A/20)` of the RMS sample (module doc), the worst
    /// within four times it.
    #[test]
    fn the_fir_window_matches_the_long_transform_within_the_design_error() {
        let mut planner = FftPlanner::new();
        let band = 150.0 / 360.0;
        for n in [1440usize, 1001] {
            let mut state = 0x2545_f491_4f6c_dd1du64;
            let mut next = || {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 40) as f32 / (1u64 << 24) as f32 - 0.5
            };
            let row: Vec<Complex32> = (0..n)
                .map(|f| {
                    let fs = if f < n / 2 {
                        f as f64
                    } else {
                        f as f64 - n as f64
                    };
                    let (re, im) = (next(), next());
                    if fs.abs() <= band * n as f64 {
                        Complex32::new(re, im)
                    } else {
                        Complex32::new(0.0, 0.0)
                    }
                })
                .collect();
            let full = upsample_pulse(&row, 8, &mut planner);
            let rms =
                (full.iter().map(|s| s.norm_sqr() as f64).sum::<f64>() / full.len() as f64).sqrt();
            let up = Upsampler::band_limited(n, 8, band, &mut planner);
            let taps = up
                .fir_taps()
                .expect("the default band takes the FIR interpolator");
            let attenuation_db = 14.36 * (1.0 - 2.0 * band) * (taps - 1) as f64 + 7.95;
            let ripple = 10f64.powf(-attenuation_db / 20.0);
            let mut work = up.scratch();
            for (s_lo, len) in [(0, 797), (3 * n + 5, 1203), (8 * n - 333, 333), (17, 1)] {
                let mut dst = vec![Complex32::new(f32::NAN, 0.0); len];
                up.window(&row, s_lo, &mut dst, &mut work);
                let errors: Vec<f64> = dst
                    .iter()
                    .zip(&full[s_lo..s_lo + len])
                    .map(|(a, b)| (a - b).norm() as f64)
                    .collect();
                let err_rms = (errors.iter().map(|e| e * e).sum::<f64>() / len as f64).sqrt() / rms;
                let worst = errors.iter().copied().fold(0.0, f64::max) / rms;
                eprintln!(
                    "n {n}, {taps} taps, window {s_lo}+{len}: RMS error {err_rms:.2e}, worst \
                     {worst:.2e} of the RMS sample (design ripple {ripple:.2e})"
                );
                assert!(
                    err_rms <= ripple && worst <= 4.0 * ripple,
                    "n {n}, window {s_lo}+{len}: RMS error {err_rms:.3e}, worst {worst:.3e}, \
                     design ripple {ripple:.3e}"
                );
            }
        }
        // Too wide a band keeps the transforms.
        assert_eq!(
            Upsampler::band_limited(1440, 8, 0.49, &mut planner).fir_taps(),
            None
        );
    }
}
