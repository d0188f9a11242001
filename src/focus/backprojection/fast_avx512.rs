//! # Backprojection's per-pixel loop, written for AVX-512F
//!
//! [`super::fast_avx2`]'s loop (its module doc gives what differs from the portable loop, and
//! [`super::fast`]'s the formulas and error bounds) at sixteen pixels per iteration in 512-bit
//! registers. Only the tap transpose and the lane masks change:
//!
//! - **Taps.** Pixel `l`'s four taps (32 bytes) go to the low half of row `l` and pixel
//!   `l + 8`'s to its high half. The AVX2 transpose's unpacks and in-lane shuffles act on each
//!   128-bit lane alike, so they run unchanged on the 512-bit rows; its cross-lane step becomes
//!   one two-source permute per tap vector, which puts pixels 0–7 in lanes 0–7 and 8–15 in
//!   lanes 8–15. Per sixteen pixels that is 8 inserts, 16 unpacks and shuffles and 8 permutes,
//!   against 48 shuffles for two AVX2 iterations.
//! - **Masks.** The main-lobe test and the quadrant's odd bit are `__mmask16` registers, and
//!   the blends and the masked weight use them; the quadrant signs are integer XORs (AVX-512F
//!   has no float XOR without DQ).
//!
//! - **Groups outside the lobe.** The second pass (taps and sums) skips any sixteen pixels of
//!   which none is in the main lobe: their weights are zero, so the sums are unchanged, bit
//!   for bit. FFBP's stage-0 tiles (`ffbp/stage0.rs`) span some 150 m along track, and the
//!   pulses near either end of a subimage's footprint see only part of them.
//!
//! Every FMA, rounding trick, clamp and polynomial is the AVX2 loop's, so the two give the
//! same sums up to the order of FMA contraction (test `every_simd_path_gives_the_portable_sums`
//! bounds both against the portable loop). [`super::fast::SimdPath::best`] says which runs.

#[cfg(target_arch = "x86_64")]
use super::fast::{PulseConsts, TilePixels};
#[cfg(target_arch = "x86_64")]
use num_complex::Complex32;
#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;
#[cfg(target_arch = "x86_64")]
use std::mem::MaybeUninit;

/// Pixels per pass (as in [`super::fast_avx2`]): a 16 × 16 tile in one.
#[cfg(target_arch = "x86_64")]
const CHUNK: usize = 256;
/// `1.5 · 2²³` (see [`super::fast`]).
#[cfg(target_arch = "x86_64")]
const ROUNDER: f32 = 12_582_912.0;

/// Row `l` of sixteen pixels' taps: pixel `l`'s 8 floats low, pixel `l + 8`'s high.
///
/// # Safety
/// `lo` and `hi` must each point at 8 readable f32.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn two_pixels(lo: *const f32, hi: *const f32) -> __m512 {
    // SAFETY: as this function's contract.
    unsafe {
        let lo = _mm512_castps256_ps512(_mm256_loadu_ps(lo));
        let hi = _mm256_castps_pd(_mm256_loadu_ps(hi));
        _mm512_castpd_ps(_mm512_insertf64x4::<1>(_mm512_castps_pd(lo), hi))
    }
}

/// The transpose of [`super::fast_avx2`] on rows of two pixels ([`two_pixels`]): output `j`
/// holds element `j` (`re₀ im₀ re₁ im₁ re₂ im₂ re₃ im₃`) of pixels 0–15 in lanes 0–15.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
fn transpose16(r: [__m512; 8]) -> [__m512; 8] {
    let t0 = _mm512_unpacklo_ps(r[0], r[1]);
    let t1 = _mm512_unpackhi_ps(r[0], r[1]);
    let t2 = _mm512_unpacklo_ps(r[2], r[3]);
    let t3 = _mm512_unpackhi_ps(r[2], r[3]);
    let t4 = _mm512_unpacklo_ps(r[4], r[5]);
    let t5 = _mm512_unpackhi_ps(r[4], r[5]);
    let t6 = _mm512_unpacklo_ps(r[6], r[7]);
    let t7 = _mm512_unpackhi_ps(r[6], r[7]);
    let s0 = _mm512_shuffle_ps::<0x44>(t0, t2);
    let s1 = _mm512_shuffle_ps::<0xEE>(t0, t2);
    let s2 = _mm512_shuffle_ps::<0x44>(t1, t3);
    let s3 = _mm512_shuffle_ps::<0xEE>(t1, t3);
    let s4 = _mm512_shuffle_ps::<0x44>(t4, t6);
    let s5 = _mm512_shuffle_ps::<0xEE>(t4, t6);
    let s6 = _mm512_shuffle_ps::<0x44>(t5, t7);
    let s7 = _mm512_shuffle_ps::<0xEE>(t5, t7);
    // The AVX2 transpose's `permute2f128` 0x20 / 0x31, in each 256-bit half: 128-bit lanes
    // (a₀, b₀ | a₂, b₂) and (a₁, b₁ | a₃, b₃), indices 16–31 taken from `b`.
    let even = _mm512_setr_epi32(0, 1, 2, 3, 16, 17, 18, 19, 8, 9, 10, 11, 24, 25, 26, 27);
    let odd = _mm512_setr_epi32(4, 5, 6, 7, 20, 21, 22, 23, 12, 13, 14, 15, 28, 29, 30, 31);
    [
        _mm512_permutex2var_ps(s0, even, s4),
        _mm512_permutex2var_ps(s1, even, s5),
        _mm512_permutex2var_ps(s2, even, s6),
        _mm512_permutex2var_ps(s3, even, s7),
        _mm512_permutex2var_ps(s0, odd, s4),
        _mm512_permutex2var_ps(s1, odd, s5),
        _mm512_permutex2var_ps(s2, odd, s6),
        _mm512_permutex2var_ps(s3, odd, s7),
    ]
}

/// The loop of [`super::fast::accumulate_on`] on AVX-512F (module doc).
///
/// # Safety
/// The CPU must have AVX-512F. The caller has checked what `accumulate_on` checks: every
/// pixel array and sum of one length `n`, a multiple of 16; `consts.last_tap ≥ 0` and
/// `consts.last_tap + 3 < data.len()`; `table` not empty.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
pub(crate) unsafe fn accumulate(
    px: &TilePixels,
    c: &PulseConsts,
    data: &[Complex32],
    table: &[f32],
    acc_re: &mut [f32],
    acc_im: &mut [f32],
    count: &mut [f32],
) {
    // SAFETY: as this function's own contract.
    unsafe {
        match (c.range_series, c.weight_quadratic.is_some()) {
            (true, true) => {
                accumulate_with::<true, true>(px, c, data, table, acc_re, acc_im, count)
            }
            (true, false) => {
                accumulate_with::<true, false>(px, c, data, table, acc_re, acc_im, count)
            }
            (false, true) => {
                accumulate_with::<false, true>(px, c, data, table, acc_re, acc_im, count)
            }
            (false, false) => {
                accumulate_with::<false, false>(px, c, data, table, acc_re, acc_im, count)
            }
        }
    }
}

/// [`accumulate`] with the range offset from the series (`SERIES`) or the exact quotient, and
/// the weight from the pulse's quadratic (`QUADRATIC`) or the table.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn accumulate_with<const SERIES: bool, const QUADRATIC: bool>(
    px: &TilePixels,
    c: &PulseConsts,
    data: &[Complex32],
    table: &[f32],
    acc_re: &mut [f32],
    acc_im: &mut [f32],
    count: &mut [f32],
) {
    let n = px.dx.len();
    debug_assert!(n.is_multiple_of(16));
    let set = _mm512_set1_ps;
    let (two_ax, two_ay, two_az) = (set(2.0 * c.ax), set(2.0 * c.ay), set(2.0 * c.az));
    let (rc, rc2, inv_rc) = (set(c.rc), set(c.rc2), set(c.inv_rc));
    let ax = set(c.ax);
    let (inv_rc2, half_inv_rc) = (set(c.inv_rc * c.inv_rc), set(0.5 * c.inv_rc));
    let (p1, p2, p3) = (set(-0.25), set(0.125), set(-5.0 / 64.0));
    let u_per_r = set(c.u_per_sin * c.inv_rc);
    let u_centre = set(c.u_centre);
    let one = set(1.0);
    let table_scale = set(c.table_scale);
    let rounder = set(ROUNDER);
    let rounder_bits = _mm512_set1_epi32(ROUNDER.to_bits() as i32);
    let last_entry = _mm512_set1_epi32(table.len() as i32 - 1);
    let zero_i = _mm512_setzero_si512();
    let one_i = _mm512_set1_epi32(1);
    let pos_frac = set(c.pos_frac);
    let samples_per_m = set(c.samples_per_m);
    let half = set(0.5);
    let base_m1 = _mm512_set1_epi32(c.base - 1);
    let last_tap = _mm512_set1_epi32(c.last_tap);
    let cycles_frac = set(c.cycles_frac);
    let cycles_per_m = set(c.cycles_per_m);
    let four = set(4.0);
    let quarter = set(0.25);
    let tau = set(std::f32::consts::TAU);
    let (s3, s5, s7, s9) = (
        set(-1.0 / 6.0),
        set(1.0 / 120.0),
        set(-1.0 / 5040.0),
        set(1.0 / 362_880.0),
    );
    let (c2, c4, c6, c8) = (
        set(-0.5),
        set(1.0 / 24.0),
        set(-1.0 / 720.0),
        set(1.0 / 40_320.0),
    );
    let (sixth, neg_sixth, neg_half) = (set(1.0 / 6.0), set(-1.0 / 6.0), set(-0.5));
    let two = set(2.0);
    let [u_expand, w0, w1, w2] = c.weight_quadratic.unwrap_or([0.0; 4]);
    let (u_expand, w0, w1, w2) = (set(u_expand), set(w0), set(w1), set(w2));
    let words = data.as_ptr() as *const f32;
    // Two passes per chunk, as in the AVX2 loop: geometry first, then taps and sums.
    let mut first = MaybeUninit::<[i32; CHUNK]>::uninit();
    let mut frac = MaybeUninit::<[f32; CHUNK]>::uninit();
    let mut w_re = MaybeUninit::<[f32; CHUNK]>::uninit();
    let mut w_im = MaybeUninit::<[f32; CHUNK]>::uninit();
    let (first, frac) = (
        first.as_mut_ptr() as *mut i32,
        frac.as_mut_ptr() as *mut f32,
    );
    let (w_re, w_im) = (w_re.as_mut_ptr() as *mut f32, w_im.as_mut_ptr() as *mut f32);
    // Per sixteen pixels, whether any is in the main lobe: the second pass skips the others,
    // whose weights are zero, so that their sums are unchanged (they would add ±0 to sums
    // that start at +0). A stage-0 tile of FFBP (`ffbp/stage0.rs`) spans some 150 m along
    // track, and for the pulses at either end of a subimage's footprint its far rows lie
    // outside the beam.
    let mut live = [0u16; CHUNK / 16];
    let mut start = 0;
    while start < n {
        let len = CHUNK.min(n - start);
        let mut k = 0;
        while k < len {
            let i = start + k;
            // SAFETY (every access to the pixel arrays and sums below): `i + 16 ≤ n`, the
            // length of each, checked by the caller; `k + 16 ≤ len ≤ CHUNK` for the chunk's.
            let (dx, dy, dz, d2, valid) = unsafe {
                (
                    _mm512_loadu_ps(px.dx.as_ptr().add(i)),
                    _mm512_loadu_ps(px.dy.as_ptr().add(i)),
                    _mm512_loadu_ps(px.dz.as_ptr().add(i)),
                    _mm512_loadu_ps(px.d2.as_ptr().add(i)),
                    _mm512_loadu_ps(px.valid.as_ptr().add(i)),
                )
            };
            let num = _mm512_fmadd_ps(
                two_ax,
                dx,
                _mm512_fmadd_ps(two_ay, dy, _mm512_fmadd_ps(two_az, dz, d2)),
            );
            let dr = if SERIES {
                let x = _mm512_mul_ps(num, inv_rc2);
                let p = _mm512_fmadd_ps(x, _mm512_fmadd_ps(x, _mm512_fmadd_ps(x, p3, p2), p1), one);
                _mm512_mul_ps(_mm512_mul_ps(num, half_inv_rc), p)
            } else {
                _mm512_div_ps(
                    num,
                    _mm512_add_ps(rc, _mm512_sqrt_ps(_mm512_add_ps(rc2, num))),
                )
            };
            let u = _mm512_fmsub_ps(
                _mm512_mul_ps(u_per_r, _mm512_add_ps(ax, dx)),
                _mm512_fnmadd_ps(dr, inv_rc, one),
                u_centre,
            );
            let inside = _mm512_cmp_ps_mask::<_CMP_LE_OQ>(_mm512_abs_ps(u), one);
            live[k / 16] = inside;
            let mask = _mm512_maskz_mov_ps(inside, valid);
            let w = if QUADRATIC {
                let d = _mm512_sub_ps(u, u_expand);
                _mm512_mul_ps(_mm512_fmadd_ps(_mm512_fmadd_ps(w2, d, w1), d, w0), mask)
            } else {
                let entry_f = _mm512_fmadd_ps(_mm512_add_ps(u, one), table_scale, rounder);
                let entry = _mm512_min_epi32(
                    _mm512_max_epi32(
                        _mm512_sub_epi32(_mm512_castps_si512(entry_f), rounder_bits),
                        zero_i,
                    ),
                    last_entry,
                );
                // SAFETY: `entry` is clamped to `0..table.len()`.
                _mm512_mul_ps(
                    unsafe { _mm512_i32gather_ps::<4>(entry, table.as_ptr()) },
                    mask,
                )
            };
            let pos = _mm512_fmadd_ps(dr, samples_per_m, pos_frac);
            let shifted = _mm512_add_ps(_mm512_sub_ps(pos, half), rounder);
            let a = _mm512_sub_ps(pos, _mm512_sub_ps(shifted, rounder));
            let below = _mm512_sub_epi32(_mm512_castps_si512(shifted), rounder_bits);
            let tap = _mm512_min_epi32(
                _mm512_max_epi32(_mm512_add_epi32(base_m1, below), zero_i),
                last_tap,
            );
            let t = _mm512_fmadd_ps(dr, cycles_per_m, cycles_frac);
            let q_shifted = _mm512_fmadd_ps(four, t, rounder);
            let y = _mm512_mul_ps(
                _mm512_fnmadd_ps(quarter, _mm512_sub_ps(q_shifted, rounder), t),
                tau,
            );
            let y2 = _mm512_mul_ps(y, y);
            let sin_y = _mm512_mul_ps(
                y,
                _mm512_fmadd_ps(
                    y2,
                    _mm512_fmadd_ps(y2, _mm512_fmadd_ps(y2, _mm512_fmadd_ps(y2, s9, s7), s5), s3),
                    one,
                ),
            );
            let cos_y = _mm512_fmadd_ps(
                y2,
                _mm512_fmadd_ps(y2, _mm512_fmadd_ps(y2, _mm512_fmadd_ps(y2, c8, c6), c4), c2),
                one,
            );
            // Quadrant 0: (c, s); 1: (−s, c); 2: (−c, −s); 3: (s, −c).
            let q = _mm512_castps_si512(q_shifted);
            let odd = _mm512_test_epi32_mask(q, one_i);
            let cos0 = _mm512_mask_blend_ps(odd, cos_y, sin_y);
            let sin0 = _mm512_mask_blend_ps(odd, sin_y, cos_y);
            let cos_sign = _mm512_slli_epi32::<31>(_mm512_xor_si512(q, _mm512_srli_epi32::<1>(q)));
            let sin_sign = _mm512_slli_epi32::<31>(_mm512_srli_epi32::<1>(q));
            let cos_t = _mm512_castsi512_ps(_mm512_xor_si512(_mm512_castps_si512(cos0), cos_sign));
            let sin_t = _mm512_castsi512_ps(_mm512_xor_si512(_mm512_castps_si512(sin0), sin_sign));
            unsafe {
                _mm512_storeu_si512(first.add(k) as *mut __m512i, tap);
                _mm512_storeu_ps(frac.add(k), a);
                _mm512_storeu_ps(w_re.add(k), _mm512_mul_ps(w, cos_t));
                _mm512_storeu_ps(w_im.add(k), _mm512_mul_ps(w, sin_t));
                let p_n = count.as_mut_ptr().add(i);
                _mm512_storeu_ps(p_n, _mm512_add_ps(_mm512_loadu_ps(p_n), mask));
            }
            k += 16;
        }
        let mut k = 0;
        while k < len {
            if live[k / 16] == 0 {
                k += 16;
                continue;
            }
            let i = start + k;
            // SAFETY: each `first[k + l]` is in `0..=last_tap`, and `last_tap + 3 <
            // data.len()`, so the 32 bytes from `Complex32` index `first[k + l]` are inside
            // `data`; the chunk's and the sums' indices as in the first pass.
            let (rows, a, wc, ws) = unsafe {
                let f = first.add(k);
                let at = |l: usize| words.add(2 * *f.add(l) as usize);
                (
                    [
                        two_pixels(at(0), at(8)),
                        two_pixels(at(1), at(9)),
                        two_pixels(at(2), at(10)),
                        two_pixels(at(3), at(11)),
                        two_pixels(at(4), at(12)),
                        two_pixels(at(5), at(13)),
                        two_pixels(at(6), at(14)),
                        two_pixels(at(7), at(15)),
                    ],
                    _mm512_loadu_ps(frac.add(k)),
                    _mm512_loadu_ps(w_re.add(k)),
                    _mm512_loadu_ps(w_im.add(k)),
                )
            };
            let [re0, im0, re1, im1, re2, im2, re3, im3] = transpose16(rows);
            // Cubic Lagrange weights at `a` (taps at −1, 0, 1, 2).
            let am1 = _mm512_sub_ps(a, one);
            let am2 = _mm512_sub_ps(a, two);
            let ap1 = _mm512_add_ps(a, one);
            let a_am1 = _mm512_mul_ps(a, am1);
            let ap1_am2 = _mm512_mul_ps(ap1, am2);
            let l0 = _mm512_mul_ps(_mm512_mul_ps(a_am1, am2), neg_sixth);
            let l1 = _mm512_mul_ps(_mm512_mul_ps(ap1_am2, am1), half);
            let l2 = _mm512_mul_ps(_mm512_mul_ps(ap1_am2, a), neg_half);
            let l3 = _mm512_mul_ps(_mm512_mul_ps(a_am1, ap1), sixth);
            let s_re = _mm512_fmadd_ps(
                l0,
                re0,
                _mm512_fmadd_ps(l1, re1, _mm512_fmadd_ps(l2, re2, _mm512_mul_ps(l3, re3))),
            );
            let s_im = _mm512_fmadd_ps(
                l0,
                im0,
                _mm512_fmadd_ps(l1, im1, _mm512_fmadd_ps(l2, im2, _mm512_mul_ps(l3, im3))),
            );
            unsafe {
                let p_re = acc_re.as_mut_ptr().add(i);
                let p_im = acc_im.as_mut_ptr().add(i);
                let out_re = _mm512_fmsub_ps(s_re, wc, _mm512_mul_ps(s_im, ws));
                let out_im = _mm512_fmadd_ps(s_re, ws, _mm512_mul_ps(s_im, wc));
                _mm512_storeu_ps(p_re, _mm512_add_ps(_mm512_loadu_ps(p_re), out_re));
                _mm512_storeu_ps(p_im, _mm512_add_ps(_mm512_loadu_ps(p_im), out_im));
            }
            k += 16;
        }
        start += len;
    }
}
