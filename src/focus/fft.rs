//! FFT and transpose kernels shared by the focusers.
//!
//! FFTs are rustfft's, unnormalised, forward `exp(−j2πft)` (MODEL.md §2). Where a focuser
//! scales, it says so at the call. Rows are transformed in parallel (rayon), each worker with
//! its own scratch buffer; plans come from one planner and are reused for every row.

use num_complex::Complex32;
use rayon::prelude::*;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// Forward and inverse plans for one length.
#[derive(Clone)]
pub struct FftPair {
    pub len: usize,
    pub forward: Arc<dyn Fft<f32>>,
    pub inverse: Arc<dyn Fft<f32>>,
}

impl FftPair {
    pub fn new(planner: &mut FftPlanner<f32>, len: usize) -> Self {
        Self {
            len,
            forward: planner.plan_fft_forward(len),
            inverse: planner.plan_fft_inverse(len),
        }
    }
}

/// Transforms every row of a row-major `[rows][fft.len()]` array in place.
pub fn fft_rows(data: &mut [Complex32], fft: &Arc<dyn Fft<f32>>) {
    let len = fft.len();
    debug_assert_eq!(data.len() % len, 0);
    let scratch_len = fft.get_inplace_scratch_len();
    // Batches of rows amortise the dispatch; rustfft processes a multiple of `len` in one call.
    let rows_per_task = (64 * 1024 / len).max(1);
    data.par_chunks_mut(len * rows_per_task).for_each_init(
        || vec![Complex32::new(0.0, 0.0); scratch_len],
        |scratch, chunk| fft.process_with_scratch(chunk, scratch),
    );
}

/// Out-of-place transpose of a row-major `[rows][cols]` array into `[cols][rows]`,
/// cache-blocked and parallel over blocks of output rows.
pub fn transpose(src: &[Complex32], dst: &mut [Complex32], rows: usize, cols: usize) {
    transpose_columns(src, dst, rows, cols, 0..cols);
}

/// Transposes only the source columns `keep` of a `[rows][cols]` array into
/// `[keep.len()][rows]`: the range-Doppler focuser needs only the swath's range bins.
pub fn transpose_columns(
    src: &[Complex32],
    dst: &mut [Complex32],
    rows: usize,
    cols: usize,
    keep: std::ops::Range<usize>,
) {
    assert_eq!(
        src.len(),
        rows * cols,
        "transpose: source is not rows × cols"
    );
    assert!(
        keep.end <= cols,
        "transpose: columns {keep:?} beyond {cols}"
    );
    assert_eq!(
        dst.len(),
        rows * keep.len(),
        "transpose: destination is not kept columns × rows"
    );
    const BLOCK: usize = 32;
    dst.par_chunks_mut(rows * BLOCK)
        .enumerate()
        .for_each(|(bc, out)| {
            let c0 = keep.start + bc * BLOCK;
            let c1 = (c0 + BLOCK).min(keep.end);
            for r0 in (0..rows).step_by(BLOCK) {
                let r1 = (r0 + BLOCK).min(rows);
                for c in c0..c1 {
                    let out_row = &mut out[(c - c0) * rows..(c - c0 + 1) * rows];
                    for r in r0..r1 {
                        out_row[r] = src[r * cols + c];
                    }
                }
            }
        });
}

/// Frequency of FFT bin `k` of an `n`-point transform sampled at `rate_hz`, in
/// `[−rate/2, rate/2)`.
#[inline]
pub fn bin_frequency_hz(k: usize, n: usize, rate_hz: f64) -> f64 {
    let k = k as f64;
    let n_f = n as f64;
    if k < n_f / 2.0 {
        k * rate_hz / n_f
    } else {
        (k - n_f) * rate_hz / n_f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transpose_round_trips_odd_shapes() {
        for (rows, cols) in [(1, 1), (3, 70), (65, 33), (100, 1)] {
            let src: Vec<Complex32> = (0..rows * cols)
                .map(|i| Complex32::new(i as f32, -(i as f32)))
                .collect();
            let mut t = vec![Complex32::new(0.0, 0.0); rows * cols];
            let mut back = t.clone();
            transpose(&src, &mut t, rows, cols);
            transpose(&t, &mut back, cols, rows);
            assert_eq!(src, back, "{rows}×{cols}");
            let (r, c) = (rows - 1, cols / 2);
            assert_eq!(
                t[c * rows + r],
                src[r * cols + c],
                "{rows}×{cols} at ({r}, {c})"
            );
        }
    }

    #[test]
    fn bin_frequencies_wrap_at_nyquist() {
        assert_eq!(bin_frequency_hz(0, 8, 8.0), 0.0);
        assert_eq!(bin_frequency_hz(3, 8, 8.0), 3.0);
        assert_eq!(bin_frequency_hz(4, 8, 8.0), -4.0);
        assert_eq!(bin_frequency_hz(7, 8, 8.0), -1.0);
    }
}
