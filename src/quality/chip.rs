//! # FFT upsampling of an image chip
//!
//! Band-limited interpolation of a complex chip by zero-padding its 2-D spectrum (MODEL.md §8,
//! step 3). The zeros go in at the spectral minimum of each axis: a focused SAR spectrum is
//! one contiguous band that need not be centred on zero frequency (the Doppler centroid, a
//! range offset), and the gap between its ends is where the circular spectrum may be cut
//! without splitting the band. Cutting anywhere else would interpolate with a spectrum that
//! has a hole in the middle and ripple the main lobe.

use num_complex::Complex;
use rustfft::FftPlanner;

/// Upsamples the row-major `[n_az][n_rg]` complex `chip` by `factor` on both axes.
///
/// Scale: the result is divided by `n_az · n_rg`, so that every `factor`-th sample equals the
/// chip sample it lies on. The retained band occupies frequencies `[m − n, m)` cycles per
/// chip on each axis, `m` being the minimum of that axis's spectral energy profile; this
/// choice fixes the phase ramp of the interpolated samples (the magnitude does not depend on
/// it) and keeps the band as close to zero frequency as the cut allows.
pub(crate) fn upsample_chip(
    chip: &[Complex<f64>],
    n_az: usize,
    n_rg: usize,
    factor: usize,
    planner: &mut FftPlanner<f64>,
) -> Vec<Complex<f64>> {
    debug_assert_eq!(chip.len(), n_az * n_rg);
    let (up_az, up_rg) = (n_az * factor, n_rg * factor);

    let mut spectrum = chip.to_vec();
    let fft_rg = planner.plan_fft_forward(n_rg);
    for row in spectrum.chunks_exact_mut(n_rg) {
        fft_rg.process(row);
    }
    let fft_az = planner.plan_fft_forward(n_az);
    let mut column = vec![Complex::new(0.0, 0.0); n_az];
    for j in 0..n_rg {
        for k in 0..n_az {
            column[k] = spectrum[k * n_rg + j];
        }
        fft_az.process(&mut column);
        for k in 0..n_az {
            spectrum[k * n_rg + j] = column[k];
        }
    }

    let mut energy_az = vec![0.0; n_az];
    let mut energy_rg = vec![0.0; n_rg];
    for k in 0..n_az {
        for j in 0..n_rg {
            let e = spectrum[k * n_rg + j].norm_sqr();
            energy_az[k] += e;
            energy_rg[j] += e;
        }
    }
    let cut_az = argmin(&energy_az);
    let cut_rg = argmin(&energy_rg);
    let place = |bin: usize, cut: usize, n: usize, up: usize| -> usize {
        let f = if bin < cut {
            bin as isize
        } else {
            bin as isize - n as isize
        };
        f.rem_euclid(up as isize) as usize
    };

    let scale = 1.0 / (n_az * n_rg) as f64;
    // Azimuth first, on the n_rg spectral columns that hold data, each into its own contiguous
    // buffer; then range on every output row in place. Both passes run on contiguous memory,
    // which at 1024² is three times faster than transforming strided columns of the output.
    let ifft_az = planner.plan_fft_inverse(up_az);
    let ifft_rg = planner.plan_fft_inverse(up_rg);
    let mut scratch = vec![
        Complex::new(0.0, 0.0);
        ifft_az
            .get_inplace_scratch_len()
            .max(ifft_rg.get_inplace_scratch_len())
    ];
    let mut columns = vec![Complex::new(0.0, 0.0); n_rg * up_az];
    for (j, column) in columns.chunks_exact_mut(up_az).enumerate() {
        for k in 0..n_az {
            column[place(k, cut_az, n_az, up_az)] = spectrum[k * n_rg + j] * scale;
        }
        ifft_az.process_with_scratch(column, &mut scratch);
    }
    let slots: Vec<usize> = (0..n_rg).map(|j| place(j, cut_rg, n_rg, up_rg)).collect();
    let mut out = vec![Complex::new(0.0, 0.0); up_az * up_rg];
    for (q, row) in out.chunks_exact_mut(up_rg).enumerate() {
        for (j, &slot) in slots.iter().enumerate() {
            row[slot] = columns[j * up_az + q];
        }
        ifft_rg.process_with_scratch(row, &mut scratch);
    }
    out
}

/// Index of the smallest value. On a flat floor (a synthetic band gap of exact zeros), the
/// middle of the longest circular run of minima, so that the gap is cut in its centre.
fn argmin(v: &[f64]) -> usize {
    let n = v.len();
    let min = v.iter().copied().fold(f64::INFINITY, f64::min);
    let Some(start) = v.iter().position(|&x| x != min) else {
        return 0;
    };
    let (mut best_start, mut best_len) = (0, 0);
    let mut run_len = 0;
    for step in 1..=n {
        let i = (start + step) % n;
        if v[i] == min {
            run_len += 1;
            if run_len > best_len {
                best_len = run_len;
                best_start = (i + n + 1 - run_len) % n;
            }
        } else {
            run_len = 0;
        }
    }
    (best_start + best_len.saturating_sub(1) / 2) % n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn upsampling_keeps_the_original_samples_and_interpolates_a_tone() {
        // A tone at 5 cycles per chip on range and −3 on azimuth is band-limited, so the
        // interpolation must be exact to rounding everywhere.
        let (n_az, n_rg, factor) = (16, 32, 4);
        let tone = |a: f64, r: f64| {
            Complex::from_polar(
                1.0,
                2.0 * std::f64::consts::PI * (-3.0 * a / 16.0 + 5.0 * r / 32.0),
            )
        };
        let chip: Vec<_> = (0..n_az * n_rg)
            .map(|i| tone((i / n_rg) as f64, (i % n_rg) as f64))
            .collect();
        let up = upsample_chip(&chip, n_az, n_rg, factor, &mut FftPlanner::new());
        let mut worst: f64 = 0.0;
        for q in 0..n_az * factor {
            for r in 0..n_rg * factor {
                let expect = tone(q as f64 / factor as f64, r as f64 / factor as f64);
                worst = worst.max((up[q * n_rg * factor + r] - expect).norm());
            }
        }
        assert!(
            worst < 1e-9,
            "largest interpolation error {worst:e}, expected < 1e-9"
        );
    }
}
