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

/// `n` complex zeros from the allocator's zeroed memory (`calloc`: fresh pages are zero
/// already), not by writing them one by one as `vec![Complex32::new(0.0, 0.0); n]` does. For
/// the full-strip arrays that single-threaded fill, and its page faults, cost as much as a
/// parallel pass over the data; here the first touch happens in the parallel stage that writes.
pub fn zeroed(n: usize) -> Vec<Complex32> {
    let parts = vec![0.0f32; 2 * n];
    if parts.capacity() != 2 * n {
        // Not the exact allocation the reinterpretation below needs; never seen in practice.
        return vec![Complex32::new(0.0, 0.0); n];
    }
    let mut parts = std::mem::ManuallyDrop::new(parts);
    // SAFETY: `Complex<f32>` is `#[repr(C)] { re: f32, im: f32 }`: size 8, alignment 4, the
    // same alignment as `f32`, and all-zero bits are `0 + 0j`. The allocation holds exactly
    // `2n` f32 (checked above), i.e. `n` complex values of the same byte size and alignment it
    // was allocated with, so it is freed with the same layout; the f32 Vec is never dropped.
    unsafe { Vec::from_raw_parts(parts.as_mut_ptr().cast::<Complex32>(), n, n) }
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
    fn zeroed_is_zeros() {
        for n in [0usize, 1, 7, 1 << 16] {
            let z = zeroed(n);
            assert_eq!(z.len(), n);
            assert!(z.iter().all(|s| *s == Complex32::new(0.0, 0.0)), "n = {n}");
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
