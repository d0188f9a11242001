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
        Self { taps, table }
    }

    pub fn taps(&self) -> usize {
        self.taps
    }

    /// The value of `row` at fractional index `pos`; samples beyond the row count as zero.
    #[inline]
    pub fn interpolate(&self, row: &[Complex32], pos: f64) -> Complex32 {
        let base = pos.floor();
        let frac = pos - base;
        // frac ∈ [0, 1): adding ½ and truncating rounds to the nearest tabulated offset.
        let f = (frac * FRACTIONS as f64 + 0.5) as usize;
        let weights = &self.table[f * self.taps..(f + 1) * self.taps];
        let first = base as isize - (self.taps as isize / 2 - 1);
        let mut acc = Complex32::new(0.0, 0.0);
        if first >= 0 && (first as usize + self.taps) <= row.len() {
            let window = &row[first as usize..first as usize + self.taps];
            for (s, w) in window.iter().zip(weights) {
                acc += s * w;
            }
        } else {
            for (t, w) in weights.iter().enumerate() {
                let i = first + t as isize;
                if i >= 0 && (i as usize) < row.len() {
                    acc += row[i as usize] * w;
                }
            }
        }
        acc
    }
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

    #[test]
    fn integer_positions_return_the_sample() {
        let interp = SincInterpolator::new(16);
        let row: Vec<Complex32> = (0..64).map(|n| Complex32::new(n as f32, 1.0)).collect();
        let got = interp.interpolate(&row, 20.0);
        assert!((got - row[20]).norm() < 1e-5, "got {got}");
    }
}
