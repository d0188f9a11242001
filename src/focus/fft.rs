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
    fft_rows_then(data, fft, |_| {});
}

/// [`fft_rows`], then `after(rows)` on each batch of transformed rows while they are still in
/// cache, instead of a second pass over the whole array.
pub fn fft_rows_then(
    data: &mut [Complex32],
    fft: &Arc<dyn Fft<f32>>,
    after: impl Fn(&mut [Complex32]) + Sync + Send,
) {
    let len = fft.len();
    debug_assert_eq!(data.len() % len, 0);
    let scratch_len = fft.get_inplace_scratch_len();
    // Batches of rows amortise the dispatch; rustfft processes a multiple of `len` in one call.
    let rows_per_task = (64 * 1024 / len).max(1);
    data.par_chunks_mut(len * rows_per_task).for_each_init(
        || vec![Complex32::new(0.0, 0.0); scratch_len],
        |scratch, chunk| {
            fft.process_with_scratch(chunk, scratch);
            after(chunk);
        },
    );
}

/// Rows of a transposed array that one task gathers and processes at a time: 32 rows of 4096
/// samples are 1 MiB, so a block, its FFT scratch and its output stay in a core's 2 MiB L2,
/// and each source row contributes four whole cache lines to a block.
pub const BLOCK_ROWS: usize = 32;

/// Out-of-place transpose of a row-major `[rows][cols]` array into `[cols][rows]`,
/// cache-blocked and parallel over blocks of output rows.
pub fn transpose(src: &[Complex32], dst: &mut [Complex32], rows: usize, cols: usize) {
    transpose_then(src, dst, rows, cols, 0..cols, None, || (), |_, _, _| {});
}

/// A transpose of the source columns `keep` of a `[rows][cols]` array into
/// `[keep.len()][rows]`, fused with the work that follows it: each block of
/// [`BLOCK_ROWS`] output rows, as soon as it is gathered and while it is in cache, goes to
/// `process(state, first_row, block)` (`first_row` counts from `keep.start`), with one `state`
/// per worker from `init`. A transpose and a row pass then cost one trip through memory.
/// Output rows marked in `zero_rows` (indexed like `first_row`) are known to be zero: they are
/// filled with zeros instead of gathered.
#[allow(clippy::too_many_arguments)]
pub fn transpose_then<S>(
    src: &[Complex32],
    dst: &mut [Complex32],
    rows: usize,
    cols: usize,
    keep: std::ops::Range<usize>,
    zero_rows: Option<&[bool]>,
    init: impl Fn() -> S + Sync + Send,
    process: impl Fn(&mut S, usize, &mut [Complex32]) + Sync + Send,
) {
    check_shapes(src, rows, cols, &keep);
    assert_eq!(
        dst.len(),
        rows * keep.len(),
        "transpose: destination is not kept columns × rows"
    );
    assert!(
        zero_rows.is_none_or(|z| z.len() == keep.len()),
        "transpose: zero_rows is not one flag per output row"
    );
    if rows == 0 {
        return;
    }
    dst.par_chunks_mut(rows * BLOCK_ROWS)
        .enumerate()
        .for_each_init(init, |state, (bc, out)| {
            let first = bc * BLOCK_ROWS;
            let n = out.len() / rows;
            let zero = |c: usize| zero_rows.is_some_and(|z| z[first + c]);
            // Runs of rows to gather, between the rows known to be zero.
            let mut c = 0;
            while c < n {
                if zero(c) {
                    out[c * rows..(c + 1) * rows].fill(Complex32::new(0.0, 0.0));
                    c += 1;
                    continue;
                }
                let end = (c..n).find(|&e| zero(e)).unwrap_or(n);
                gather_columns(
                    src,
                    &mut out[c * rows..end * rows],
                    rows,
                    cols,
                    keep.start + first + c,
                );
                c = end;
            }
            process(state, first, out);
        });
}

/// [`transpose_then`] with a worker-local block: the gathered rows (each `rows` long) are
/// processed into a chunk of `dst`, whose rows are `dst_row_len` long, by
/// `process(state, first_row, block, out)`. For a pass whose output rows are shorter than its
/// input rows, such as the RCMC's, which keeps only the swath.
#[allow(clippy::too_many_arguments)]
pub fn transpose_into<S>(
    src: &[Complex32],
    rows: usize,
    cols: usize,
    keep: std::ops::Range<usize>,
    dst: &mut [Complex32],
    dst_row_len: usize,
    init: impl Fn() -> S + Sync + Send,
    process: impl Fn(&mut S, usize, &mut [Complex32], &mut [Complex32]) + Sync + Send,
) {
    check_shapes(src, rows, cols, &keep);
    assert_eq!(
        dst.len(),
        dst_row_len * keep.len(),
        "transpose: destination is not kept columns × its row length"
    );
    if rows == 0 || dst_row_len == 0 {
        return;
    }
    dst.par_chunks_mut(dst_row_len * BLOCK_ROWS)
        .enumerate()
        .for_each_init(
            || (vec![Complex32::new(0.0, 0.0); rows * BLOCK_ROWS], init()),
            |(block, state), (bc, out)| {
                let n = out.len() / dst_row_len;
                let block = &mut block[..n * rows];
                let c0 = keep.start + bc * BLOCK_ROWS;
                gather_columns(src, block, rows, cols, c0);
                process(state, bc * BLOCK_ROWS, block, out);
            },
        );
}

/// A pass over the columns of a `[rows][cols]` array in place: each block of
/// [`BLOCK_ROWS`] columns is gathered into a worker-local `[n][rows]` block, processed by
/// `process(state, first_column, block)`, and written back into the same columns. The
/// range-Doppler focuser's last pass, whose output is the image itself: no transpose before
/// or after it touches the whole array.
pub fn columns_in_place<S>(
    data: &mut [Complex32],
    rows: usize,
    cols: usize,
    init: impl Fn() -> S + Sync + Send,
    process: impl Fn(&mut S, usize, &mut [Complex32]) + Sync + Send,
) {
    assert_eq!(data.len(), rows * cols, "columns: data is not rows × cols");
    if rows == 0 || cols == 0 {
        return;
    }
    let shared = SharedColumns(data.as_mut_ptr());
    let shared = &shared;
    (0..cols.div_ceil(BLOCK_ROWS))
        .into_par_iter()
        .for_each_init(
            || (vec![Complex32::new(0.0, 0.0); rows * BLOCK_ROWS], init()),
            |(block, state), bc| {
                let c0 = bc * BLOCK_ROWS;
                let n = BLOCK_ROWS.min(cols - c0);
                let block = &mut block[..n * rows];
                // SAFETY: `data` is borrowed mutably for this whole call, and task `bc` alone
                // reads and writes columns c0..c0 + n (the tasks' column ranges are disjoint), each
                // element through the raw pointer at `r·cols + c < rows·cols`; no reference into
                // `data` exists meanwhile. `block` is `n × rows` long.
                unsafe {
                    copy_transposed(shared.at(c0), cols, block.as_mut_ptr(), rows, rows, n);
                }
                process(state, c0, block);
                // SAFETY: as above.
                unsafe {
                    copy_transposed(block.as_ptr(), rows, shared.at(c0), cols, n, rows);
                }
            },
        );
}

/// The raw pointer that [`columns_in_place`]'s tasks share, each touching its own columns.
struct SharedColumns(*mut Complex32);
// SAFETY: the tasks that share it access disjoint elements (see `columns_in_place`).
unsafe impl Sync for SharedColumns {}

impl SharedColumns {
    /// Element `i` (a method, so that closures capture the wrapper, not its raw pointer).
    ///
    /// # Safety
    /// `i` is inside the array, and no other task accesses element `i` meanwhile.
    #[inline(always)]
    unsafe fn at(&self, i: usize) -> *mut Complex32 {
        // SAFETY: the caller's promise.
        unsafe { self.0.add(i) }
    }
}

fn check_shapes(src: &[Complex32], rows: usize, cols: usize, keep: &std::ops::Range<usize>) {
    assert_eq!(
        src.len(),
        rows * cols,
        "transpose: source is not rows × cols"
    );
    assert!(
        keep.end <= cols,
        "transpose: columns {keep:?} beyond {cols}"
    );
}

/// Gathers source columns `c0..c0 + out.len() / rows` of `[rows][cols]` into `out` as rows.
fn gather_columns(src: &[Complex32], out: &mut [Complex32], rows: usize, cols: usize, c0: usize) {
    let n = out.len() / rows;
    assert!(
        n * rows == out.len() && c0 + n <= cols && src.len() == rows * cols,
        "gather: columns {c0}..{} of {rows} × {cols} into {}",
        c0 + n,
        out.len()
    );
    // SAFETY: the source elements read are `r·cols + c0 + c` with `r < rows`, `c < n`, inside
    // `src` by the assertion; the destination elements `c·rows + r` are inside `out`.
    unsafe { copy_transposed(src.as_ptr().add(c0), cols, out.as_mut_ptr(), rows, rows, n) };
}

/// `dst[c·dst_stride + r] = src[r·src_stride + c]` for `r < n_rows`, `c < n_cols`: a
/// transposing copy, in 4 × 4 tiles of 256-bit loads and stores where AVX2 is available (a
/// complex f32 moves as one 64-bit lane), element by element elsewhere. The AVX2 path runs its
/// inner loop along the shorter side, so that the strided side is read or written in whole
/// cache lines.
///
/// # Safety
/// Every element named above is inside its allocation, the two regions do not overlap, and
/// no other thread accesses them meanwhile.
unsafe fn copy_transposed(
    src: *const Complex32,
    src_stride: usize,
    dst: *mut Complex32,
    dst_stride: usize,
    n_rows: usize,
    n_cols: usize,
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2; the bounds are the caller's promise.
        unsafe { copy_transposed_avx2(src, src_stride, dst, dst_stride, n_rows, n_cols) };
        return;
    }
    // SAFETY: the caller's promise.
    unsafe { copy_transposed_scalar(src, src_stride, dst, dst_stride, 0, n_rows, 0, n_cols) };
}

/// The element-by-element copy of rows `r0..r1`, columns `c0..c1`.
///
/// # Safety
/// As [`copy_transposed`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
unsafe fn copy_transposed_scalar(
    src: *const Complex32,
    src_stride: usize,
    dst: *mut Complex32,
    dst_stride: usize,
    r0: usize,
    r1: usize,
    c0: usize,
    c1: usize,
) {
    for r in r0..r1 {
        for c in c0..c1 {
            // SAFETY: the caller's promise.
            unsafe {
                dst.add(c * dst_stride + r)
                    .write(src.add(r * src_stride + c).read())
            };
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn copy_transposed_avx2(
    src: *const Complex32,
    src_stride: usize,
    dst: *mut Complex32,
    dst_stride: usize,
    n_rows: usize,
    n_cols: usize,
) {
    use std::arch::x86_64::*;
    let (rows4, cols4) = (n_rows & !3, n_cols & !3);
    // One 4 × 4 tile: source rows r..r + 4 at column c to destination rows c..c + 4 at r.
    let tile = |r: usize, c: usize| {
        // SAFETY: the four loads read four complex values of source rows r..r + 4 from column
        // c, the four stores write four of destination rows c..c + 4 from column r, inside the
        // regions the caller vouches for (r + 4 ≤ n_rows, c + 4 ≤ n_cols at every call).
        unsafe {
            let load = |k: usize| _mm256_loadu_pd(src.add((r + k) * src_stride + c).cast());
            let (a0, a1, a2, a3) = (load(0), load(1), load(2), load(3));
            let t0 = _mm256_unpacklo_pd(a0, a1);
            let t1 = _mm256_unpackhi_pd(a0, a1);
            let t2 = _mm256_unpacklo_pd(a2, a3);
            let t3 = _mm256_unpackhi_pd(a2, a3);
            let store = |k: usize, v| _mm256_storeu_pd(dst.add((c + k) * dst_stride + r).cast(), v);
            store(0, _mm256_permute2f128_pd(t0, t2, 0x20));
            store(1, _mm256_permute2f128_pd(t1, t3, 0x20));
            store(2, _mm256_permute2f128_pd(t0, t2, 0x31));
            store(3, _mm256_permute2f128_pd(t1, t3, 0x31));
        }
    };
    // The inner loop runs along the short side, so that the strided side, the one in main
    // memory, is read (a gather: few long columns) or written (a scatter: few long rows) a
    // whole short run at a time, in whole cache lines.
    // SAFETY (both orders): every tile lies inside the regions, the remainders go element by
    // element inside them too.
    unsafe {
        if n_cols <= n_rows {
            for r in (0..rows4).step_by(4) {
                for c in (0..cols4).step_by(4) {
                    tile(r, c);
                }
                copy_transposed_scalar(src, src_stride, dst, dst_stride, r, r + 4, cols4, n_cols);
            }
            copy_transposed_scalar(src, src_stride, dst, dst_stride, rows4, n_rows, 0, n_cols);
        } else {
            for c in (0..cols4).step_by(4) {
                for r in (0..rows4).step_by(4) {
                    tile(r, c);
                }
                copy_transposed_scalar(src, src_stride, dst, dst_stride, rows4, n_rows, c, c + 4);
            }
            copy_transposed_scalar(src, src_stride, dst, dst_stride, 0, n_rows, cols4, n_cols);
        }
    }
}

/// `n` complex zeros from the allocator's zeroed memory (`calloc`: fresh pages are zero
/// already), not by writing them one by one as `vec![Complex32::new(0.0, 0.0); n]` does. For
/// the full-strip arrays that single-threaded fill, and its page faults, cost as much as a
/// parallel pass over the data; here the first touch happens in the parallel stage that writes.
///
/// On Linux, arrays of several MiB are also advised to use transparent huge pages
/// (`madvise(MADV_HUGEPAGE)`, before any page is touched): the column passes of the focusers
/// stride through them 32 KiB at a time, one 4 KiB page per row, and 2 MiB pages turn those
/// TLB misses and first-touch faults into a few hundred.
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
    let v = unsafe { Vec::from_raw_parts(parts.as_mut_ptr().cast::<Complex32>(), n, n) };
    advise_huge_pages(&v);
    v
}

#[cfg(target_os = "linux")]
fn advise_huge_pages(v: &[Complex32]) {
    const PAGE: usize = 4096;
    const HUGE_PAGE: usize = 2 << 20;
    let bytes = std::mem::size_of_val(v);
    if bytes < 4 * HUGE_PAGE {
        return;
    }
    let start = (v.as_ptr() as usize).next_multiple_of(PAGE);
    let end = (v.as_ptr() as usize + bytes) & !(PAGE - 1);
    // SAFETY: [start, end) lies inside `v`'s allocation and is page-aligned. MADV_HUGEPAGE
    // only advises the kernel how to back the range; it changes no contents, and a refusal
    // (an older kernel, THP disabled) leaves ordinary pages, so the result is ignored.
    unsafe {
        libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
    }
}

#[cfg(not(target_os = "linux"))]
fn advise_huge_pages(_: &[Complex32]) {}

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

    fn numbered(n: usize) -> Vec<Complex32> {
        (0..n)
            .map(|i| Complex32::new(i as f32, -(i as f32) * 0.5))
            .collect()
    }

    /// The fused passes see exactly the transposed rows, in blocks that cover them once, and
    /// rows flagged zero arrive as zeros; shapes that are not multiples of the 4 × 4 tiles or
    /// of a block included.
    #[test]
    fn fused_passes_see_the_transposed_rows() {
        for (rows, cols) in [(5usize, 3usize), (37, 70), (64, 33)] {
            let src = numbered(rows * cols);
            let mut want = vec![Complex32::new(0.0, 0.0); rows * cols];
            transpose(&src, &mut want, rows, cols);

            // transpose_then over columns 1.., every second output row known zero; the
            // process adds each row's index so a block seen twice or not at all shows.
            let keep = 1..cols;
            let zero: Vec<bool> = (0..keep.len()).map(|c| c % 2 == 1).collect();
            let mut got = vec![Complex32::new(9.0, 9.0); rows * keep.len()];
            transpose_then(
                &src,
                &mut got,
                rows,
                cols,
                keep.clone(),
                Some(&zero),
                || (),
                |_, first, block| {
                    for (k, row) in block.chunks_exact_mut(rows).enumerate() {
                        row.iter_mut()
                            .for_each(|s| *s += Complex32::new((first + k) as f32, 0.0));
                    }
                },
            );
            for c in 0..keep.len() {
                for r in 0..rows {
                    let expected = if zero[c] {
                        Complex32::new(c as f32, 0.0)
                    } else {
                        want[(c + 1) * rows + r] + Complex32::new(c as f32, 0.0)
                    };
                    assert_eq!(got[c * rows + r], expected, "{rows}×{cols}: row {c}, {r}");
                }
            }

            // transpose_into: output rows keep the first `rows / 2 + 1` samples, reversed.
            let out_len = rows / 2 + 1;
            let mut into = vec![Complex32::new(0.0, 0.0); out_len * cols];
            transpose_into(
                &src,
                rows,
                cols,
                0..cols,
                &mut into,
                out_len,
                || (),
                |_, _, block, out| {
                    for (row, o) in block.chunks_exact(rows).zip(out.chunks_exact_mut(out_len)) {
                        for (i, s) in o.iter_mut().enumerate() {
                            *s = row[out_len - 1 - i];
                        }
                    }
                },
            );
            for c in 0..cols {
                for i in 0..out_len {
                    assert_eq!(into[c * out_len + i], want[c * rows + out_len - 1 - i]);
                }
            }

            // columns_in_place: each column's series times its column index plus one, back in
            // place.
            let mut data = src.clone();
            columns_in_place(
                &mut data,
                rows,
                cols,
                || (),
                |_, c0, block| {
                    for (k, series) in block.chunks_exact_mut(rows).enumerate() {
                        series.iter_mut().for_each(|s| *s *= (c0 + k + 1) as f32);
                    }
                },
            );
            for r in 0..rows {
                for c in 0..cols {
                    assert_eq!(data[r * cols + c], src[r * cols + c] * (c + 1) as f32);
                }
            }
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
