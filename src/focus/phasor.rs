//! # Unit phasors `exp(jφ)` for the hot loops
//!
//! The focusers multiply every sample by a phase factor several times (first-order MoCo, SRC
//! and bulk RCMC, second-order MoCo, the azimuth matched filter). The phase itself is formed in
//! f64 (it reaches 10⁶–10⁷ rad, MODEL.md §2); libm's f64 `sin_cos` on it cost a third of the
//! focus time. [`cis`] reduces the f64 phase exactly enough to `[−π/4, π/4]` plus a quadrant and
//! evaluates Taylor polynomials there (degree 9 for sin, 10 for cos: truncation below 3·10⁻⁹),
//! then rounds to `Complex<f32>`, the sample precision. The f64 reduction `φ − k·π/2` loses
//! about `|φ|·2⁻⁵³` of absolute phase: 10⁻⁹ rad at 10⁷ rad.

use num_complex::Complex32;
use std::f64::consts::FRAC_PI_2;

/// `exp(jφ)` as `Complex<f32>`, error below 10⁻⁷ for `|φ| ≤ 10⁸` (tested against f64).
#[inline(always)]
pub fn cis(phase_rad: f64) -> Complex32 {
    let (cos, sin) = cos_sin(phase_rad);
    Complex32::new(cos as f32, sin as f32)
}

/// `(cos φ, sin φ)` in f64 to about 3·10⁻⁹, branch-free and without libm calls so that loops of
/// it vectorise: the quadrant `q = round(φ·2/π)` comes from adding and subtracting `1.5·2⁵²`
/// (exact round-to-nearest for `|φ·2/π| < 2⁵¹`; `f64::round` is a library call on the x86-64
/// baseline), and the low two bits of that sum, which hold `q mod 4`, swap and sign the
/// polynomials by bit masks.
#[inline(always)]
fn cos_sin(phase_rad: f64) -> (f64, f64) {
    const ROUNDER: f64 = 6_755_399_441_055_744.0; // 1.5 · 2⁵²
    let shifted = phase_rad * (1.0 / FRAC_PI_2) + ROUNDER;
    let q = shifted - ROUNDER;
    let quadrant = shifted.to_bits();
    // Two-part π/2 (Cody–Waite) so that the reduction stays exact for large phases.
    const PI_2_HI: f64 = FRAC_PI_2;
    const PI_2_LO: f64 = 6.123_233_995_736_766e-17;
    let y = (phase_rad - q * PI_2_HI) - q * PI_2_LO;
    let y2 = y * y;
    let s = y
        * (1.0
            + y2 * (-1.0 / 6.0
                + y2 * (1.0 / 120.0 + y2 * (-1.0 / 5040.0 + y2 * (1.0 / 362_880.0)))));
    let c = 1.0
        + y2 * (-0.5
            + y2 * (1.0 / 24.0
                + y2 * (-1.0 / 720.0 + y2 * (1.0 / 40_320.0 + y2 * (-1.0 / 3_628_800.0)))));
    // Quadrant 0: (c, s); 1: (−s, c); 2: (−c, −s); 3: (s, −c).
    let odd = 0u64.wrapping_sub(quadrant & 1);
    let (s_bits, c_bits) = (s.to_bits(), c.to_bits());
    let sin_bits = (s_bits & !odd) | (c_bits & odd);
    let cos_bits = (c_bits & !odd) | (s_bits & odd);
    // The sign bit: sin flips in quadrants 2 and 3, cos in 1 and 2.
    let sin_flip = (quadrant & 2) << 62;
    let cos_flip = ((quadrant ^ (quadrant >> 1)) & 1) << 63;
    (
        f64::from_bits(cos_bits ^ cos_flip),
        f64::from_bits(sin_bits ^ sin_flip),
    )
}

/// Multiplies `samples[i]` by `exp(j phases_rad[i])`, in place.
///
/// The phasors are formed a block at a time into a small buffer, then applied, so that both
/// loops vectorise. On x86-64 with AVX2 the same code runs compiled for 256-bit vectors; there
/// is no FMA contraction in Rust, so both paths give bit-identical results.
pub fn rotate(samples: &mut [Complex32], phases_rad: &[f64]) {
    assert_eq!(
        samples.len(),
        phases_rad.len(),
        "rotate: {} samples but {} phases",
        samples.len(),
        phases_rad.len()
    );
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        unsafe { rotate_avx2(samples, phases_rad) };
        return;
    }
    rotate_portable(samples, phases_rad);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn rotate_avx2(samples: &mut [Complex32], phases_rad: &[f64]) {
    rotate_portable(samples, phases_rad);
}

#[inline(always)]
fn rotate_portable(samples: &mut [Complex32], phases_rad: &[f64]) {
    const BLOCK: usize = 64;
    let mut cos = [0.0f32; BLOCK];
    let mut sin = [0.0f32; BLOCK];
    for (s, p) in samples.chunks_mut(BLOCK).zip(phases_rad.chunks(BLOCK)) {
        for ((c, sn), &phase) in cos.iter_mut().zip(sin.iter_mut()).zip(p) {
            let (a, b) = cos_sin(phase);
            *c = a as f32;
            *sn = b as f32;
        }
        for ((z, &c), &sn) in s.iter_mut().zip(&cos).zip(&sin) {
            *z = Complex32::new(z.re * c - z.im * sn, z.re * sn + z.im * c);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cis_matches_f64_sin_cos_to_sample_precision() {
        let mut worst = 0.0f64;
        let mut x = -3.0e7f64;
        // Irregular steps so the quadrants and reductions are all visited.
        while x < 3.0e7 {
            let z = cis(x);
            let (s, c) = x.sin_cos();
            let err = ((z.re as f64 - c).powi(2) + (z.im as f64 - s).powi(2)).sqrt();
            worst = worst.max(err);
            x += 12_345.678_9;
        }
        for i in 0..10_000 {
            let x = -7.0 + i as f64 * 1.4e-3;
            let z = cis(x);
            let (s, c) = x.sin_cos();
            worst = worst.max(((z.re as f64 - c).powi(2) + (z.im as f64 - s).powi(2)).sqrt());
        }
        assert!(
            worst < 1e-7,
            "cis error {worst:.2e}, bound 1e-7 (f32 rounding is 6e-8)"
        );
    }

    /// `rotate` is the sample times `cis`, bit for bit, on every path and at every block edge.
    #[test]
    fn rotate_equals_multiplying_by_cis() {
        for n in [1usize, 63, 64, 65, 300] {
            let phases: Vec<f64> = (0..n).map(|i| -2.0e6 + i as f64 * 7_654.321).collect();
            let samples: Vec<Complex32> = (0..n)
                .map(|i| Complex32::new(1.0 + i as f32 * 0.25, 0.5 - i as f32))
                .collect();
            let mut rotated = samples.clone();
            rotate(&mut rotated, &phases);
            let mut portable = samples.clone();
            rotate_portable(&mut portable, &phases);
            for i in 0..n {
                let want = samples[i] * cis(phases[i]);
                assert_eq!(rotated[i], want, "n = {n}, sample {i}");
                assert_eq!(portable[i], want, "n = {n}, sample {i} (portable path)");
            }
        }
    }
}
