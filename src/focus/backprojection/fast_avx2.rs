//! # Backprojection's per-pixel loop, written for AVX2 + FMA
//!
//! The same sum as [`super::fast`]'s portable loop (its module doc gives the range, phase,
//! interpolation and weight formulas and their error bounds), eight pixels per iteration in
//! explicit AVX2 intrinsics. What differs, and why:
//!
//! - **Taps by load and transpose, not by gather.** A pixel's four cubic taps are four
//!   consecutive `Complex32`, 32 bytes: one unaligned 256-bit load. Eight pixels' loads form an
//!   8 × 8 f32 matrix (`re₀ im₀ re₁ im₁ re₂ im₂ re₃ im₃` per row) whose transpose (24 in-lane
//!   and cross-lane shuffles) gives each tap's real and imaginary parts over the eight pixels.
//!   LLVM's vectorisation of the portable loop gathers each tap as 64-bit words four lanes at a
//!   time instead, and Zen 3's gathers cost about a cycle per element.
//! - **Fused multiply-adds.** Every `a·b + c` is one FMA, rounded once. The sums therefore
//!   differ from the portable path's in the last bits (each product's rounding, `2⁻²⁴`
//!   relative), far below the loop's own error bound against f64 (6·10⁻⁴ of a unit sample:
//!   test `the_avx2_loop_matches_the_portable_one_within_rounding`).
//! - **The beam position** `u = (La/λ)(a_x + δx)/R − u_c` with `1/R` from `(1 − δr/R_c)/R_c` as
//!   in the portable loop; `(La/λ)/R_c` is formed once per pulse.
//!
//! Everything else (the rounding of positions and quadrants by adding `1.5·2²³`, the clamps
//! that make any index safe, even from a NaN, the quarter-turn Taylor polynomials, and the
//! weight table read by one 32-bit gather) is the portable loop's, lane for lane.

#[cfg(target_arch = "x86_64")]
use super::fast::{PulseConsts, TilePixels};
#[cfg(target_arch = "x86_64")]
use num_complex::Complex32;
#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;
#[cfg(target_arch = "x86_64")]
use std::mem::MaybeUninit;

/// Pixels per pass (module doc): a 16 × 16 tile in one.
#[cfg(target_arch = "x86_64")]
const CHUNK: usize = 256;
/// `1.5 · 2²³` (see [`super::fast`]).
#[cfg(target_arch = "x86_64")]
const ROUNDER: f32 = 12_582_912.0;

/// Transposes eight rows of eight f32 (row `k` = lane `k`'s four taps as `re, im` pairs) into
/// eight columns: column `j` holds element `j` of every row.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
fn transpose8(r: [__m256; 8]) -> [__m256; 8] {
    let t0 = _mm256_unpacklo_ps(r[0], r[1]);
    let t1 = _mm256_unpackhi_ps(r[0], r[1]);
    let t2 = _mm256_unpacklo_ps(r[2], r[3]);
    let t3 = _mm256_unpackhi_ps(r[2], r[3]);
    let t4 = _mm256_unpacklo_ps(r[4], r[5]);
    let t5 = _mm256_unpackhi_ps(r[4], r[5]);
    let t6 = _mm256_unpacklo_ps(r[6], r[7]);
    let t7 = _mm256_unpackhi_ps(r[6], r[7]);
    let s0 = _mm256_shuffle_ps::<0x44>(t0, t2);
    let s1 = _mm256_shuffle_ps::<0xEE>(t0, t2);
    let s2 = _mm256_shuffle_ps::<0x44>(t1, t3);
    let s3 = _mm256_shuffle_ps::<0xEE>(t1, t3);
    let s4 = _mm256_shuffle_ps::<0x44>(t4, t6);
    let s5 = _mm256_shuffle_ps::<0xEE>(t4, t6);
    let s6 = _mm256_shuffle_ps::<0x44>(t5, t7);
    let s7 = _mm256_shuffle_ps::<0xEE>(t5, t7);
    [
        _mm256_permute2f128_ps::<0x20>(s0, s4),
        _mm256_permute2f128_ps::<0x20>(s1, s5),
        _mm256_permute2f128_ps::<0x20>(s2, s6),
        _mm256_permute2f128_ps::<0x20>(s3, s7),
        _mm256_permute2f128_ps::<0x31>(s0, s4),
        _mm256_permute2f128_ps::<0x31>(s1, s5),
        _mm256_permute2f128_ps::<0x31>(s2, s6),
        _mm256_permute2f128_ps::<0x31>(s3, s7),
    ]
}

/// The loop of [`super::fast::accumulate_on`] on AVX2 + FMA (module doc).
///
/// # Safety
/// The CPU must have AVX2 and FMA. The caller has checked what `accumulate_on` checks: every
/// pixel array and sum of one length `n`, a multiple of 8; `consts.last_tap ≥ 0` and
/// `consts.last_tap + 3 < data.len()`; `table` not empty.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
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
#[target_feature(enable = "avx2,fma")]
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
    debug_assert!(n.is_multiple_of(8));
    let set = _mm256_set1_ps;
    let (two_ax, two_ay, two_az) = (set(2.0 * c.ax), set(2.0 * c.ay), set(2.0 * c.az));
    let (rc, rc2, inv_rc) = (set(c.rc), set(c.rc2), set(c.inv_rc));
    let ax = set(c.ax);
    let (inv_rc2, half_inv_rc) = (set(c.inv_rc * c.inv_rc), set(0.5 * c.inv_rc));
    let (p1, p2, p3) = (set(-0.25), set(0.125), set(-5.0 / 64.0));
    let u_per_r = set(c.u_per_sin * c.inv_rc);
    let u_centre = set(c.u_centre);
    let one = set(1.0);
    let abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fff_ffff));
    let table_scale = set(c.table_scale);
    let rounder = set(ROUNDER);
    let rounder_bits = _mm256_set1_epi32(ROUNDER.to_bits() as i32);
    let last_entry = _mm256_set1_epi32(table.len() as i32 - 1);
    let zero_i = _mm256_setzero_si256();
    let pos_frac = set(c.pos_frac);
    let samples_per_m = set(c.samples_per_m);
    let half = set(0.5);
    let base_m1 = _mm256_set1_epi32(c.base - 1);
    let last_tap = _mm256_set1_epi32(c.last_tap);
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
    // Two passes per chunk of pixels: the geometry (range, weight, tap index, phasor) of every
    // pixel first, then the taps' loads and the sums. Each pass's iterations are short and
    // independent, where one pass would chain a square root, a division, a gather, eight
    // dependent loads and a transpose in every iteration.
    // Uninitialised: the second pass reads only what the first wrote, and zeroing 4 kB per
    // pulse and tile cost as much as a tenth of the loop.
    let mut first = MaybeUninit::<[i32; CHUNK]>::uninit();
    let mut frac = MaybeUninit::<[f32; CHUNK]>::uninit();
    let mut w_re = MaybeUninit::<[f32; CHUNK]>::uninit();
    let mut w_im = MaybeUninit::<[f32; CHUNK]>::uninit();
    let (first, frac) = (
        first.as_mut_ptr() as *mut i32,
        frac.as_mut_ptr() as *mut f32,
    );
    let (w_re, w_im) = (w_re.as_mut_ptr() as *mut f32, w_im.as_mut_ptr() as *mut f32);
    let mut start = 0;
    while start < n {
        let len = CHUNK.min(n - start);
        let mut k = 0;
        while k < len {
            let i = start + k;
            // SAFETY (every access to the pixel arrays and sums below): `i + 8 ≤ n`, the length
            // of each, checked by the caller; `k + 8 ≤ len ≤ CHUNK` for the chunk's arrays.
            let (dx, dy, dz, d2, valid) = unsafe {
                (
                    _mm256_loadu_ps(px.dx.as_ptr().add(i)),
                    _mm256_loadu_ps(px.dy.as_ptr().add(i)),
                    _mm256_loadu_ps(px.dz.as_ptr().add(i)),
                    _mm256_loadu_ps(px.d2.as_ptr().add(i)),
                    _mm256_loadu_ps(px.valid.as_ptr().add(i)),
                )
            };
            let num = _mm256_fmadd_ps(
                two_ax,
                dx,
                _mm256_fmadd_ps(two_ay, dy, _mm256_fmadd_ps(two_az, dz, d2)),
            );
            let dr = if SERIES {
                // R − R_c = (n / 2R_c)(1 − x/4 + x²/8 − 5x³/64), x = n / R_c² (module doc).
                let x = _mm256_mul_ps(num, inv_rc2);
                let p = _mm256_fmadd_ps(x, _mm256_fmadd_ps(x, _mm256_fmadd_ps(x, p3, p2), p1), one);
                _mm256_mul_ps(_mm256_mul_ps(num, half_inv_rc), p)
            } else {
                _mm256_div_ps(
                    num,
                    _mm256_add_ps(rc, _mm256_sqrt_ps(_mm256_add_ps(rc2, num))),
                )
            };
            let u = _mm256_fmsub_ps(
                _mm256_mul_ps(u_per_r, _mm256_add_ps(ax, dx)),
                _mm256_fnmadd_ps(dr, inv_rc, one),
                u_centre,
            );
            let inside = _mm256_cmp_ps::<_CMP_LE_OQ>(_mm256_and_ps(u, abs_mask), one);
            let mask = _mm256_and_ps(inside, valid);
            let w = if QUADRATIC {
                let d = _mm256_sub_ps(u, u_expand);
                _mm256_mul_ps(_mm256_fmadd_ps(_mm256_fmadd_ps(w2, d, w1), d, w0), mask)
            } else {
                let entry_f = _mm256_fmadd_ps(_mm256_add_ps(u, one), table_scale, rounder);
                let entry = _mm256_min_epi32(
                    _mm256_max_epi32(
                        _mm256_sub_epi32(_mm256_castps_si256(entry_f), rounder_bits),
                        zero_i,
                    ),
                    last_entry,
                );
                // SAFETY: `entry` is clamped to `0..table.len()`.
                _mm256_mul_ps(
                    unsafe { _mm256_i32gather_ps::<4>(table.as_ptr(), entry) },
                    mask,
                )
            };
            let pos = _mm256_fmadd_ps(dr, samples_per_m, pos_frac);
            let shifted = _mm256_add_ps(_mm256_sub_ps(pos, half), rounder);
            let a = _mm256_sub_ps(pos, _mm256_sub_ps(shifted, rounder));
            let below = _mm256_sub_epi32(_mm256_castps_si256(shifted), rounder_bits);
            let tap = _mm256_min_epi32(
                _mm256_max_epi32(_mm256_add_epi32(base_m1, below), zero_i),
                last_tap,
            );
            // Carrier exp(j2π t): quarter turns q, the rest y in [−π/4, π/4].
            let t = _mm256_fmadd_ps(dr, cycles_per_m, cycles_frac);
            let q_shifted = _mm256_fmadd_ps(four, t, rounder);
            let y = _mm256_mul_ps(
                _mm256_fnmadd_ps(quarter, _mm256_sub_ps(q_shifted, rounder), t),
                tau,
            );
            let y2 = _mm256_mul_ps(y, y);
            let sin_y = _mm256_mul_ps(
                y,
                _mm256_fmadd_ps(
                    y2,
                    _mm256_fmadd_ps(y2, _mm256_fmadd_ps(y2, _mm256_fmadd_ps(y2, s9, s7), s5), s3),
                    one,
                ),
            );
            let cos_y = _mm256_fmadd_ps(
                y2,
                _mm256_fmadd_ps(y2, _mm256_fmadd_ps(y2, _mm256_fmadd_ps(y2, c8, c6), c4), c2),
                one,
            );
            // Quadrant 0: (c, s); 1: (−s, c); 2: (−c, −s); 3: (s, −c).
            let q = _mm256_castps_si256(q_shifted);
            let odd = _mm256_castsi256_ps(_mm256_slli_epi32::<31>(q));
            let cos0 = _mm256_blendv_ps(cos_y, sin_y, odd);
            let sin0 = _mm256_blendv_ps(sin_y, cos_y, odd);
            let cos_sign = _mm256_slli_epi32::<31>(_mm256_xor_si256(q, _mm256_srli_epi32::<1>(q)));
            let sin_sign = _mm256_slli_epi32::<31>(_mm256_srli_epi32::<1>(q));
            let cos_t = _mm256_xor_ps(cos0, _mm256_castsi256_ps(cos_sign));
            let sin_t = _mm256_xor_ps(sin0, _mm256_castsi256_ps(sin_sign));
            unsafe {
                _mm256_storeu_si256(first.add(k) as *mut __m256i, tap);
                _mm256_storeu_ps(frac.add(k), a);
                _mm256_storeu_ps(w_re.add(k), _mm256_mul_ps(w, cos_t));
                _mm256_storeu_ps(w_im.add(k), _mm256_mul_ps(w, sin_t));
                let p_n = count.as_mut_ptr().add(i);
                _mm256_storeu_ps(p_n, _mm256_add_ps(_mm256_loadu_ps(p_n), mask));
            }
            k += 8;
        }
        let mut k = 0;
        while k < len {
            let i = start + k;
            // SAFETY: each `first[k + l]` is in `0..=last_tap`, and `last_tap + 3 <
            // data.len()`, so the 32 bytes from `Complex32` index `first[k + l]` are inside
            // `data`; the chunk's and the sums' indices as in the first pass.
            let (rows, a, wc, ws) = unsafe {
                let f = first.add(k);
                (
                    [
                        _mm256_loadu_ps(words.add(2 * *f as usize)),
                        _mm256_loadu_ps(words.add(2 * *f.add(1) as usize)),
                        _mm256_loadu_ps(words.add(2 * *f.add(2) as usize)),
                        _mm256_loadu_ps(words.add(2 * *f.add(3) as usize)),
                        _mm256_loadu_ps(words.add(2 * *f.add(4) as usize)),
                        _mm256_loadu_ps(words.add(2 * *f.add(5) as usize)),
                        _mm256_loadu_ps(words.add(2 * *f.add(6) as usize)),
                        _mm256_loadu_ps(words.add(2 * *f.add(7) as usize)),
                    ],
                    _mm256_loadu_ps(frac.add(k)),
                    _mm256_loadu_ps(w_re.add(k)),
                    _mm256_loadu_ps(w_im.add(k)),
                )
            };
            let [re0, im0, re1, im1, re2, im2, re3, im3] = transpose8(rows);
            // Cubic Lagrange weights at `a` (taps at −1, 0, 1, 2).
            let am1 = _mm256_sub_ps(a, one);
            let am2 = _mm256_sub_ps(a, two);
            let ap1 = _mm256_add_ps(a, one);
            let a_am1 = _mm256_mul_ps(a, am1);
            let ap1_am2 = _mm256_mul_ps(ap1, am2);
            let l0 = _mm256_mul_ps(_mm256_mul_ps(a_am1, am2), neg_sixth);
            let l1 = _mm256_mul_ps(_mm256_mul_ps(ap1_am2, am1), half);
            let l2 = _mm256_mul_ps(_mm256_mul_ps(ap1_am2, a), neg_half);
            let l3 = _mm256_mul_ps(_mm256_mul_ps(a_am1, ap1), sixth);
            let s_re = _mm256_fmadd_ps(
                l0,
                re0,
                _mm256_fmadd_ps(l1, re1, _mm256_fmadd_ps(l2, re2, _mm256_mul_ps(l3, re3))),
            );
            let s_im = _mm256_fmadd_ps(
                l0,
                im0,
                _mm256_fmadd_ps(l1, im1, _mm256_fmadd_ps(l2, im2, _mm256_mul_ps(l3, im3))),
            );
            unsafe {
                let p_re = acc_re.as_mut_ptr().add(i);
                let p_im = acc_im.as_mut_ptr().add(i);
                let out_re = _mm256_fmsub_ps(s_re, wc, _mm256_mul_ps(s_im, ws));
                let out_im = _mm256_fmadd_ps(s_re, ws, _mm256_mul_ps(s_im, wc));
                _mm256_storeu_ps(p_re, _mm256_add_ps(_mm256_loadu_ps(p_re), out_re));
                _mm256_storeu_ps(p_im, _mm256_add_ps(_mm256_loadu_ps(p_im), out_im));
            }
            k += 8;
        }
        start += len;
    }
}
