//! # Windowed-sinc interpolation for RCMC
//!
//! Range cell migration correction resamples each range-Doppler row at non-integer positions
//! (MODEL.md §7 step 3; Cumming & Wong §6.3.3, §2.4). The kernel is a sinc of `taps` points
//! under a Kaiser window (β = [`KAISER_BETA`]), normalised to unit DC gain, and tabulated at
//! `1/FRACTIONS` of a sample so that no trigonometry runs in the inner loop. MODEL.md §7: an
//! 8-tap kernel leaves about −27 dB of error and 1/16-sample quantisation about −22 dB, hence at
//! least 16 taps and a fine table here (1/1024 sample: the quantisation error is far below the
//! kernel's own).

use crate::echo::sinc;
use crate::window::bessel_i0;
use num_complex::Complex32;

/// Fractional positions tabulated per sample.
pub const FRACTIONS: usize = 1024;
/// Kaiser shape of the interpolation window. For 16 taps, β = 4 keeps the worst error over
/// all fractional offsets near −37 dB up to 0.4 of the sample rate (the default scene's band
/// edge is at 75/180 = 0.417); β = 6 is better below 0.3 but falls to −33 dB at 0.4.
pub const KAISER_BETA: f64 = 4.0;

/// A tabulated windowed-sinc interpolator.
#[derive(Debug, Clone)]
pub struct SincInterpolator {
    taps: usize,
    /// `(FRACTIONS + 1) × taps` weights; row `f` is for fractional offset `f / FRACTIONS`.
    table: Vec<f32>,
    /// The same weights with each one twice, `(w0, w0, w1, w1, …)`, to multiply interleaved
    /// `(re, im)` samples lane by lane.
    paired: Vec<f32>,
}

impl SincInterpolator {
    /// `taps` must be even and at least 2.
    pub fn new(taps: usize) -> Self {
        assert!(
            taps >= 2 && taps % 2 == 0,
            "rcmc: taps must be even and ≥ 2, got {taps}"
        );
        let half = (taps / 2) as f64;
        let i0_beta = bessel_i0(KAISER_BETA);
        let mut table = Vec::with_capacity((FRACTIONS + 1) * taps);
        for f in 0..=FRACTIONS {
            let frac = f as f64 / FRACTIONS as f64;
            let mut row: Vec<f64> = (0..taps)
                .map(|t| {
                    // Distance from the interpolation point to tap t, which sits at
                    // floor(pos) + t − (taps/2 − 1).
                    let d = frac + (half - 1.0) - t as f64;
                    let x = d / half;
                    let w = if x.abs() <= 1.0 {
                        bessel_i0(KAISER_BETA * (1.0 - x * x).sqrt()) / i0_beta
                    } else {
                        0.0
                    };
                    sinc(d) * w
                })
                .collect();
            let sum: f64 = row.iter().sum();
            row.iter_mut().for_each(|w| *w /= sum);
            table.extend(row.iter().map(|&w| w as f32));
        }
        let paired = table.iter().flat_map(|&w| [w, w]).collect();
        Self {
            taps,
            table,
            paired,
        }
    }

    pub fn taps(&self) -> usize {
        self.taps
    }

    /// For fractional index `pos`: the row index of the kernel's first tap, and the table row
    /// of the nearest tabulated fractional offset.
    #[inline(always)]
    fn locate(&self, pos: f64) -> (isize, usize) {
        // floor without the libm call that `f64::floor` is on the x86-64 baseline.
        let truncated = pos as i64;
        let base = truncated - ((truncated as f64) > pos) as i64;
        let frac = pos - base as f64;
        // frac ∈ [0, 1): adding ½ and truncating rounds to the nearest tabulated offset.
        let f = ((frac * FRACTIONS as f64 + 0.5) as usize).min(FRACTIONS);
        (base as isize - (self.taps as isize / 2 - 1), f)
    }

    /// The value of `row` at fractional index `pos`; samples beyond the row count as zero.
    #[inline(always)]
    pub fn interpolate(&self, row: &[Complex32], pos: f64) -> Complex32 {
        let (first, f) = self.locate(pos);
        if first >= 0 && (first as usize + self.taps) <= row.len() {
            let window = &row[first as usize..first as usize + self.taps];
            if self.taps % 4 == 0 {
                return self.dot_by_four(window, f);
            }
            let weights = &self.table[f * self.taps..(f + 1) * self.taps];
            let mut acc = Complex32::new(0.0, 0.0);
            for (s, w) in window.iter().zip(weights) {
                acc += s * w;
            }
            acc
        } else {
            self.interpolate_at_edge(row, first, f)
        }
    }

    /// `out[i] = scale · row(start + i·slope)`: one RCMC output row, whose positions are affine
    /// in the output index. On x86-64 with AVX2 the same code runs compiled for 256-bit vectors
    /// (one register holds the eight lanes of [`Self::dot_by_four`]); the arithmetic, and so the
    /// result, is the same on both paths.
    pub fn resample_affine(
        &self,
        row: &[Complex32],
        start: f64,
        slope: f64,
        scale: f32,
        out: &mut [Complex32],
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe { self.resample_affine_avx2(row, start, slope, scale, out) };
            return;
        }
        self.resample_affine_portable(row, start, slope, scale, out);
    }

    /// The AVX path: the interior inner products with 256-bit intrinsics, lane for lane the
    /// same products, sums and final fold as [`dot_lanes`], so the result is bit-identical.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn resample_affine_avx2(
        &self,
        row: &[Complex32],
        start: f64,
        slope: f64,
        scale: f32,
        out: &mut [Complex32],
    ) {
        use std::arch::x86_64::*;
        if self.taps % 4 != 0 {
            self.resample_affine_portable(row, start, slope, scale, out);
            return;
        }
        let taps = self.taps;
        let x = interleaved(row);
        for (i, o) in out.iter_mut().enumerate() {
            let (first, f) = self.locate(start + i as f64 * slope);
            if first < 0 || first as usize + taps > row.len() {
                *o = self.interpolate_at_edge(row, first, f) * scale;
                continue;
            }
            let xs = &x[2 * first as usize..2 * (first as usize + taps)];
            let ws = &self.paired[2 * f * taps..2 * (f + 1) * taps];
            // SAFETY: AVX is enabled for this function; every load reads 8 f32 inside `xs` or
            // `ws`, both `2·taps` long with `taps` a multiple of 4.
            unsafe {
                let mut acc = _mm256_setzero_ps();
                for g in 0..taps / 4 {
                    let xv = _mm256_loadu_ps(xs.as_ptr().add(8 * g));
                    let wv = _mm256_loadu_ps(ws.as_ptr().add(8 * g));
                    acc = _mm256_add_ps(acc, _mm256_mul_ps(xv, wv));
                }
                // [a0+a4, a1+a5, a2+a6, a3+a7], then (a0+a4)+(a2+a6) and (a1+a5)+(a3+a7).
                let half = _mm_add_ps(_mm256_castps256_ps128(acc), _mm256_extractf128_ps(acc, 1));
                let folded = _mm_add_ps(half, _mm_movehl_ps(half, half));
                let mut pair = [0.0f32; 4];
                _mm_storeu_ps(pair.as_mut_ptr(), folded);
                *o = Complex32::new(pair[0], pair[1]) * scale;
            }
        }
    }

    #[inline(always)]
    fn resample_affine_portable(
        &self,
        row: &[Complex32],
        start: f64,
        slope: f64,
        scale: f32,
        out: &mut [Complex32],
    ) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.interpolate(row, start + i as f64 * slope) * scale;
        }
    }

    /// The inner product of `window` with weight row `f`, four taps at a time in eight
    /// independent `(re, im)` lanes: a lane-wise loop that the compiler vectorises, and eight
    /// short dependency chains instead of one long one. The common tap counts get a loop of
    /// constant length, which unrolls into whole-register loads.
    #[inline(always)]
    fn dot_by_four(&self, window: &[Complex32], f: usize) -> Complex32 {
        let weights = &self.paired[2 * f * self.taps..2 * (f + 1) * self.taps];
        match self.taps {
            8 => dot_lanes::<2>(window, weights),
            16 => dot_lanes::<4>(window, weights),
            32 => dot_lanes::<8>(window, weights),
            _ => {
                let mut acc = [0.0f32; 8];
                for (s, w) in window.chunks_exact(4).zip(weights.chunks_exact(8)) {
                    accumulate_four(&mut acc, s, w);
                }
                fold_lanes(&acc)
            }
        }
    }

    /// [`Self::interpolate`] where the kernel overhangs the row: missing samples are zero.
    #[cold]
    fn interpolate_at_edge(&self, row: &[Complex32], first: isize, f: usize) -> Complex32 {
        let weights = &self.table[f * self.taps..(f + 1) * self.taps];
        let mut acc = Complex32::new(0.0, 0.0);
        for (t, w) in weights.iter().enumerate() {
            let i = first + t as isize;
            if i >= 0 && (i as usize) < row.len() {
                acc += row[i as usize] * w;
            }
        }
        acc
    }
}

/// The `(re, im)` pairs of a complex slice as one `f32` slice, `2·len` long.
#[inline(always)]
fn interleaved(samples: &[Complex32]) -> &[f32] {
    // SAFETY: `Complex<f32>` is `#[repr(C)]` with fields `re, im`, so a slice of `n` of them
    // is `2n` contiguous, aligned `f32`s, borrowed for the same lifetime.
    unsafe { std::slice::from_raw_parts(samples.as_ptr().cast::<f32>(), 2 * samples.len()) }
}

/// `Σ window[t] · weight[t]` over `4·GROUPS` taps, `weights` paired as in
/// [`SincInterpolator`].
#[inline(always)]
fn dot_lanes<const GROUPS: usize>(window: &[Complex32], weights: &[f32]) -> Complex32 {
    let x = &interleaved(window)[..8 * GROUPS];
    let w = &weights[..8 * GROUPS];
    let mut acc = [0.0f32; 8];
    for g in 0..GROUPS {
        for l in 0..8 {
            acc[l] += x[8 * g + l] * w[8 * g + l];
        }
    }
    fold_lanes(&acc)
}

#[inline(always)]
fn accumulate_four(acc: &mut [f32; 8], s: &[Complex32], w: &[f32]) {
    let x = interleaved(s);
    for l in 0..8 {
        acc[l] += x[l] * w[l];
    }
}

#[inline(always)]
fn fold_lanes(acc: &[f32; 8]) -> Complex32 {
    Complex32::new(
        (acc[0] + acc[4]) + (acc[2] + acc[6]),
        (acc[1] + acc[5]) + (acc[3] + acc[7]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Worst error over 200 offsets of a unit tone at `f` cycles/sample, dB.
    fn worst_error_db(interp: &SincInterpolator, f: f64, offsets: impl Fn(usize) -> f64) -> f64 {
        let row: Vec<Complex32> = (0..256)
            .map(|n| {
                let p = 2.0 * PI * f * n as f64;
                Complex32::new(p.cos() as f32, p.sin() as f32)
            })
            .collect();
        let mut worst = 0.0f64;
        for i in 0..200 {
            let pos = offsets(i);
            let p = 2.0 * PI * f * pos;
            let got = interp.interpolate(&row, pos);
            let err =
                ((got.re as f64 - p.cos()).powi(2) + (got.im as f64 - p.sin()).powi(2)).sqrt();
            worst = worst.max(err);
        }
        20.0 * worst.log10()
    }

    /// A tone at 0.4 of the sample rate, near the default scene's band edge (0.417), is
    /// reproduced at arbitrary offsets to −35 dB (the design gives −37 dB), and to −45 dB (design −49 dB) at the small
    /// offsets that the differential RCMC needs (≤ 0.1 sample).
    #[test]
    fn sixteen_taps_interpolate_a_band_edge_tone() {
        let interp = SincInterpolator::new(16);
        let any = worst_error_db(&interp, 0.4, |i| 40.0 + i as f64 * 0.873);
        assert!(
            any < -35.0,
            "worst error at arbitrary offsets {any:.1} dB, bound −35"
        );
        let small = worst_error_db(&interp, 0.4, |i| {
            40.0 + (i % 21) as f64 * 0.005 + (i / 21) as f64
        });
        assert!(
            small < -45.0,
            "worst error at offsets ≤ 0.1 sample {small:.1} dB, bound −45"
        );
    }

    /// The four-lane inner product (taps divisible by 4), the plain one (other even taps) and
    /// the edge path all equal the weighted sum they stand for, and a row resampled at affine
    /// positions equals point-by-point interpolation.
    #[test]
    fn every_path_computes_the_weighted_sum() {
        let row: Vec<Complex32> = (0..80)
            .map(|n| Complex32::new((n as f32 * 0.37).sin(), (n as f32 * 0.11).cos()))
            .collect();
        for taps in [6usize, 8, 12, 16, 32] {
            let interp = SincInterpolator::new(taps);
            for pos in [0.3, 2.0, 17.25, 40.9999, 78.6] {
                let f = ((pos - f64::floor(pos)) * FRACTIONS as f64 + 0.5) as usize;
                let first = pos.floor() as isize - (taps as isize / 2 - 1);
                let mut want = Complex32::new(0.0, 0.0);
                for t in 0..taps {
                    let i = first + t as isize;
                    if i >= 0 && (i as usize) < row.len() {
                        want += row[i as usize] * interp.table[f * taps + t];
                    }
                }
                let got = interp.interpolate(&row, pos);
                assert!(
                    (got - want).norm() < 1e-6,
                    "taps {taps}, pos {pos}: {got} against {want}"
                );
            }
            let mut out = vec![Complex32::new(0.0, 0.0); 70];
            interp.resample_affine(&row, 1.7, 1.003, 0.5, &mut out);
            for (i, o) in out.iter().enumerate() {
                let want = interp.interpolate(&row, 1.7 + i as f64 * 1.003) * 0.5;
                assert_eq!(*o, want, "taps {taps}, output {i}");
            }
        }
    }

    #[test]
    fn integer_positions_return_the_sample() {
        let interp = SincInterpolator::new(16);
        let row: Vec<Complex32> = (0..64).map(|n| Complex32::new(n as f32, 1.0)).collect();
        let got = interp.interpolate(&row, 20.0);
        assert!((got - row[20]).norm() < 1e-5, "got {got}");
    }
}
