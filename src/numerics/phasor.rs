//! # Unit phasors `exp(jφ)` for the hot loops
//!
//! The focusers multiply every sample by a phase factor several times (first-order MoCo, SRC
//! and bulk RCMC, second-order MoCo, the azimuth matched filter). The phase itself is formed in
//! f64 (it reaches 10⁶–10⁷ rad, MODEL.md §2); libm's f64 `sin_cos` on it cost a third of the
//! focus time. [`cis`] reduces the f64 phase exactly enough to `[−π/4, π/4]` plus a quadrant and
//! evaluates Taylor polynomials there (degree 9 for sin, 10 for cos: truncation below 3·10⁻⁹),
//! then rounds to `Complex<f32>`, the sample precision. The f64 reduction `φ − k·π/2` loses
//! about `|φ|·2⁻⁵³` of absolute phase: 10⁻⁹ rad at 10⁷ rad.

use super::fused::madd;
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
pub fn cos_sin(phase_rad: f64) -> (f64, f64) {
    cos_sin_with::<false>(phase_rad)
}

/// [`cos_sin`] with its multiply-adds fused when `FUSED` ([`madd`]): for loops compiled with FMA
/// (the NUFFT echo's AVX2 path). The reduction then rounds once per step of the two-part
/// `π/2`, at least as exact as the separate form.
#[inline(always)]
pub fn cos_sin_with<const FUSED: bool>(phase_rad: f64) -> (f64, f64) {
    let m = madd::<FUSED>;
    const ROUNDER: f64 = 6_755_399_441_055_744.0; // 1.5 · 2⁵²
    let shifted = m(phase_rad, 1.0 / FRAC_PI_2, ROUNDER);
    let q = shifted - ROUNDER;
    let quadrant = shifted.to_bits();
    // Two-part π/2 (Cody–Waite) so that the reduction stays exact for large phases.
    const PI_2_HI: f64 = FRAC_PI_2;
    const PI_2_LO: f64 = 6.123_233_995_736_766e-17;
    let y = m(-q, PI_2_LO, m(-q, PI_2_HI, phase_rad));
    let y2 = y * y;
    let s = y * m(
        y2,
        m(
            y2,
            m(y2, m(y2, 1.0 / 362_880.0, -1.0 / 5040.0), 1.0 / 120.0),
            -1.0 / 6.0,
        ),
        1.0,
    );
    let c = m(
        y2,
        m(
            y2,
            m(
                y2,
                m(y2, m(y2, -1.0 / 3_628_800.0, 1.0 / 40_320.0), -1.0 / 720.0),
                1.0 / 24.0,
            ),
            -0.5,
        ),
        1.0,
    );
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
/// loops vectorise. On x86-64 the same code runs compiled for AVX-512 (512-bit vectors) or
/// AVX2 (256-bit) where the CPU has them; there is no FMA contraction in Rust, so every path
/// gives bit-identical results. The AVX-512 build is the only one in the crate: second-order
/// MoCo's per-sample polynomials are arithmetic-bound, and on this Xeon it cut this
/// function's share of the focus benchmark's profile from 4.9 % to 3.6 %. The recurrences
/// gained almost nothing from it (5.2 % to 4.8 %), so they stay AVX2.
pub fn rotate(samples: &mut [Complex32], phases_rad: &[f64]) {
    assert_eq!(
        samples.len(),
        phases_rad.len(),
        "rotate: {} samples but {} phases",
        samples.len(),
        phases_rad.len()
    );
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f") {
        // SAFETY: the CPU supports AVX-512F, checked just above.
        unsafe { rotate_avx512(samples, phases_rad) };
        return;
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        unsafe { rotate_avx2(samples, phases_rad) };
        return;
    }
    rotate_portable(samples, phases_rad);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn rotate_avx512(samples: &mut [Complex32], phases_rad: &[f64]) {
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

/// Unit phasors `exp(jφ_i)` in f64, real and imaginary parts apart so that the loops over
/// them vectorise: the state of a phase recurrence.
///
/// A phase that is affine in a block's row index, `φ_i(m) = φ_i(0) + m·δ_i`, needs no
/// trigonometry after the block's first row: row `m + 1`'s phasor is row `m`'s times
/// `exp(jδ_i)` ([`rotate_affine`]). A quadratic one is the same with a step that itself
/// advances ([`Phasors::advance`]). The first row comes from the same reduction and
/// polynomials as [`cis`] (3·10⁻⁹), the steps from libm, and each f64 multiplication adds about
/// 10⁻¹⁶: over a block of a few dozen rows the phasors stay within 10⁻⁸ of the exact ones,
/// far below the f32 rounding (6·10⁻⁸) that every sample then takes.
#[derive(Debug, Clone, Default)]
pub struct Phasors {
    re: Vec<f64>,
    im: Vec<f64>,
}

impl Phasors {
    /// `exp(jφ_i)` to f64 precision (libm), for steps formed once per call.
    pub fn exact(phases_rad: &[f64]) -> Self {
        let (im, re) = phases_rad.iter().map(|p| p.sin_cos()).unzip();
        Self { re, im }
    }

    /// `n` phasors `1 + 0j`, to be [`set`](Self::set).
    pub fn ones(n: usize) -> Self {
        Self {
            re: vec![1.0; n],
            im: vec![0.0; n],
        }
    }

    pub fn len(&self) -> usize {
        self.re.len()
    }

    pub fn is_empty(&self) -> bool {
        self.re.is_empty()
    }

    /// Restarts the recurrence: `exp(jφ_i)` by [`cis`]'s reduction and polynomials, in f64.
    pub fn set(&mut self, phases_rad: &[f64]) {
        assert_eq!(self.len(), phases_rad.len(), "phasors: length mismatch");
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe { self.set_avx2(phases_rad) };
            return;
        }
        self.set_portable(phases_rad);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn set_avx2(&mut self, phases_rad: &[f64]) {
        self.set_portable(phases_rad);
    }

    #[inline(always)]
    fn set_portable(&mut self, phases_rad: &[f64]) {
        for ((re, im), &p) in self.re.iter_mut().zip(self.im.iter_mut()).zip(phases_rad) {
            (*re, *im) = cos_sin(p);
        }
    }

    /// `self_i *= step_i`: the step of a quadratic phase's recurrence moves on one row.
    pub fn advance(&mut self, step: &Phasors) {
        assert_eq!(self.len(), step.len(), "phasors: length mismatch");
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe { self.advance_avx2(step) };
            return;
        }
        self.advance_portable(step);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn advance_avx2(&mut self, step: &Phasors) {
        self.advance_portable(step);
    }

    #[inline(always)]
    fn advance_portable(&mut self, step: &Phasors) {
        let n = self.len();
        let (re, im) = (&mut self.re[..n], &mut self.im[..n]);
        let (sr, si) = (&step.re[..n], &step.im[..n]);
        for i in 0..n {
            let (a, b) = (re[i], im[i]);
            re[i] = a * sr[i] - b * si[i];
            im[i] = a * si[i] + b * sr[i];
        }
    }
}

/// `samples_i *= weights_i · phasors_i` (the phasor rounded to f32; no weights means 1), then
/// `phasors_i *= step_i`, ready for the next row of an affine phase.
pub fn rotate_affine(
    samples: &mut [Complex32],
    weights: Option<&[f32]>,
    phasors: &mut Phasors,
    step: &Phasors,
) {
    let n = samples.len();
    assert!(
        phasors.len() == n && step.len() == n && weights.is_none_or(|w| w.len() == n),
        "rotate_affine: {n} samples, {} phasors, {} steps",
        phasors.len(),
        step.len()
    );
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        unsafe { rotate_affine_avx2(samples, weights, phasors, step) };
        return;
    }
    rotate_affine_portable(samples, weights, phasors, step);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn rotate_affine_avx2(
    samples: &mut [Complex32],
    weights: Option<&[f32]>,
    phasors: &mut Phasors,
    step: &Phasors,
) {
    rotate_affine_portable(samples, weights, phasors, step);
}

#[inline(always)]
fn rotate_affine_portable(
    samples: &mut [Complex32],
    weights: Option<&[f32]>,
    phasors: &mut Phasors,
    step: &Phasors,
) {
    // One loop per case, applying and advancing together, so that each phasor is loaded once.
    let n = samples.len();
    let (re, im) = (&mut phasors.re[..n], &mut phasors.im[..n]);
    let (sr, si) = (&step.re[..n], &step.im[..n]);
    #[inline(always)]
    fn one(z: &mut Complex32, re: &mut f64, im: &mut f64, sr: f64, si: f64, w: Option<f32>) {
        let (c, s) = match w {
            Some(w) => (*re as f32 * w, *im as f32 * w),
            None => (*re as f32, *im as f32),
        };
        *z = Complex32::new(z.re * c - z.im * s, z.re * s + z.im * c);
        let (a, b) = (*re, *im);
        *re = a * sr - b * si;
        *im = a * si + b * sr;
    }
    match weights {
        Some(w) => {
            let w = &w[..n];
            for i in 0..n {
                one(
                    &mut samples[i],
                    &mut re[i],
                    &mut im[i],
                    sr[i],
                    si[i],
                    Some(w[i]),
                );
            }
        }
        None => {
            for i in 0..n {
                one(&mut samples[i], &mut re[i], &mut im[i], sr[i], si[i], None);
            }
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

    /// The fused form (the NUFFT echo's AVX2 path) in f64, against libm: the documented
    /// 3·10⁻⁹ of the polynomials, plus the reduction's `|φ|·2⁻⁵³` at the echo's phases
    /// (`4π R / λ` ≈ 1.3·10⁷ rad at 10 km, X band), and equal to the separate form within that.
    #[test]
    fn the_fused_form_keeps_the_precision() {
        let (mut worst, mut apart) = (0.0f64, 0.0f64);
        let mut x = -3.0e7;
        while x < 3.0e7 {
            let (c, s) = cos_sin_with::<true>(x);
            let (c0, s0) = cos_sin(x);
            let (sl, cl) = x.sin_cos();
            worst = worst.max((c - cl).abs().max((s - sl).abs()));
            apart = apart.max((c - c0).abs().max((s - s0).abs()));
            x += 12_345.678_9;
        }
        println!("fused cos_sin: worst error {worst:.2e} against libm, {apart:.2e} from separate");
        let bound = 3e-9 + 3.0e7 * f64::EPSILON;
        assert!(
            worst < bound,
            "fused cos_sin error {worst:.2e}, bound {bound:.2e}"
        );
        assert!(
            apart < bound,
            "fused and separate differ by {apart:.2e}, bound {bound:.2e}"
        );
    }

    /// A block of rows rotated by the affine and quadratic recurrences equals the samples
    /// times `cis` of the exact phases to f32 precision, with phases of 10⁷ rad and steps of
    /// 10⁵ rad per row, over 64 rows (longer than any block the focuser runs).
    #[test]
    fn recurrences_follow_the_exact_phase() {
        let n = 37;
        let base: Vec<f64> = (0..n).map(|i| 1.0e7 - i as f64 * 3_217.77).collect();
        let slope: Vec<f64> = (0..n).map(|i| -1.0e5 + i as f64 * 5_432.1).collect();
        let curve: Vec<f64> = (0..n).map(|i| 3.3 + i as f64 * 17.9).collect();
        let exact = |m: usize, i: usize, quadratic: bool| {
            let m = m as f64;
            base[i] + m * slope[i] + if quadratic { m * m * curve[i] } else { 0.0 }
        };
        let sample = |i: usize| Complex32::new(0.6 - i as f32 * 0.01, 0.8);
        let weights: Vec<f32> = (0..n).map(|i| 0.5 + i as f32 * 0.02).collect();
        for quadratic in [false, true] {
            let mut p = Phasors::ones(n);
            p.set(&base);
            let first_step: Vec<f64> = (0..n)
                .map(|i| exact(1, i, quadratic) - exact(0, i, quadratic))
                .collect();
            let mut step = Phasors::exact(&first_step);
            let curvature = Phasors::exact(&curve.iter().map(|c| 2.0 * c).collect::<Vec<_>>());
            let mut worst = 0.0f64;
            for m in 0..64 {
                let mut row: Vec<Complex32> = (0..n).map(sample).collect();
                rotate_affine(&mut row, Some(&weights), &mut p, &step);
                if quadratic {
                    step.advance(&curvature);
                }
                for i in 0..n {
                    let (s, c) = exact(m, i, quadratic).sin_cos();
                    let z = sample(i);
                    let w = weights[i] as f64;
                    let want = (
                        w * (z.re as f64 * c - z.im as f64 * s),
                        w * (z.re as f64 * s + z.im as f64 * c),
                    );
                    let err = ((row[i].re as f64 - want.0).powi(2)
                        + (row[i].im as f64 - want.1).powi(2))
                    .sqrt();
                    worst = worst.max(err);
                }
            }
            assert!(
                worst < 2e-7,
                "quadratic {quadratic}: worst error {worst:.2e} over 64 rows, bound 2e-7 \
                 (f32 rounding of a product is about 1e-7)"
            );
        }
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
            // The AVX2 build too, which `rotate` skips on a CPU with AVX-512.
            let mut avx2 = portable.clone();
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                avx2.copy_from_slice(&samples);
                // SAFETY: the CPU supports AVX2, checked just above.
                unsafe { rotate_avx2(&mut avx2, &phases) };
            }
            for i in 0..n {
                let want = samples[i] * cis(phases[i]);
                assert_eq!(rotated[i], want, "n = {n}, sample {i}");
                assert_eq!(portable[i], want, "n = {n}, sample {i} (portable path)");
                assert_eq!(avx2[i], want, "n = {n}, sample {i} (AVX2 path)");
            }
        }
    }
}
