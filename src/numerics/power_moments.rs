//! # Power moments of complex samples, in one vectorised pass
//!
//! `n`, `Σp`, `Σp²` and `Σ p ln p` over `p = |s|²` of the finite samples: everything an
//! image's entropy and contrast need (MODEL.md §8, "Image"), in one read of the image. A
//! paper-scene image is 10⁷ pixels, and it is scored once per strategy and run, so the pass
//! matters to a sweep.
//!
//! - **Lanes.** The sums run in [`LANES`] independent partial sums, combined in a fixed order at
//!   the end, so that the compiler can keep each in a vector lane. The result is
//!   deterministic, and independent of the CPU path taken (AVX2 or portable: the same
//!   operations, no fused multiply-add), but it is not the bits of one sequential sum: it
//!   differs from one by rounding, about `1e-16 · √n` relative.
//! - **The logarithm** is [`ln_normal`], fdlibm's `__ieee754_log` (as in musl's `log.c`) without
//!   its branches for zero, negative, subnormal and non-finite arguments, which a power of
//!   `f32` parts never is: `|s|² ≥ (1.4·10⁻⁴⁵)² ≈ 2·10⁻⁹⁰`, a normal f64, or exactly zero
//!   (where `p ln p = 0` is taken). It is within one ulp of `f64::ln` (tested), and branch-free,
//!   so it vectorises where the library's `ln` is a call per sample.

use num_complex::Complex32;

/// Partial sums kept side by side.
pub const LANES: usize = 8;

/// The moments of the powers of the finite samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerMoments {
    /// Finite samples (zeros included).
    pub count: usize,
    /// `Σ p`.
    pub sum: f64,
    /// `Σ p²`.
    pub sum_sq: f64,
    /// `Σ p ln p`, with `0 ln 0 = 0`.
    pub sum_p_ln_p: f64,
}

/// [`PowerMoments`] of `samples`; samples with a non-finite part are skipped.
pub fn power_moments(samples: &[Complex32]) -> PowerMoments {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above).
        return unsafe { power_moments_avx2(samples) };
    }
    power_moments_portable(samples)
}

/// [`power_moments`] compiled for AVX2: the same operations, four f64 lanes per register.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub unsafe fn power_moments_avx2(samples: &[Complex32]) -> PowerMoments {
    moments(samples)
}

/// [`power_moments`] without CPU-specific code.
pub fn power_moments_portable(samples: &[Complex32]) -> PowerMoments {
    moments(samples)
}

#[inline(always)]
fn moments(samples: &[Complex32]) -> PowerMoments {
    let mut count = [0u64; LANES];
    let mut sum = [0.0f64; LANES];
    let mut sum_sq = [0.0f64; LANES];
    let mut sum_plnp = [0.0f64; LANES];
    let mut add = |lane: usize, s: &Complex32| {
        let (re, im) = (s.re as f64, s.im as f64);
        let p = re * re + im * im;
        // Finite f32 parts give a finite p (at most 1.2·10⁷⁷): p is finite exactly when the
        // sample is.
        let finite = p.is_finite();
        let p = if finite { p } else { 0.0 };
        count[lane] += u64::from(finite);
        sum[lane] += p;
        sum_sq[lane] += p * p;
        // ln 1 = 0 stands in for the zeros, whose term is 0.
        sum_plnp[lane] += p * ln_normal(if p > 0.0 { p } else { 1.0 });
    };
    let mut chunks = samples.chunks_exact(LANES);
    for chunk in &mut chunks {
        for (lane, s) in chunk.iter().enumerate() {
            add(lane, s);
        }
    }
    for (lane, s) in chunks.remainder().iter().enumerate() {
        add(lane, s);
    }
    PowerMoments {
        count: count.iter().sum::<u64>() as usize,
        sum: sum.iter().sum(),
        sum_sq: sum_sq.iter().sum(),
        sum_p_ln_p: sum_plnp.iter().sum(),
    }
}

/// `ln x` for a positive, normal, finite `x` (fdlibm's `__ieee754_log`, Sun Microsystems
/// 1993, as musl has it; within one ulp). Other arguments give a meaningless value, not a
/// panic.
///
/// `x = 2^k (1 + f)` with `1 + f` in `[√2/2, √2)`; with `s = f / (2 + f)`,
/// `ln(1 + f) = f − f²/2 + s (f²/2 + R(s²))`, `R` a degree-14 minimax polynomial in `s`.
#[inline(always)]
pub fn ln_normal(x: f64) -> f64 {
    // fdlibm's constants, by their bit patterns (as its source gives them).
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    const LG1: f64 = f64::from_bits(0x3fe5_5555_5555_5593);
    const LG2: f64 = f64::from_bits(0x3fd9_9999_9997_fa04);
    const LG3: f64 = f64::from_bits(0x3fd2_4924_9422_9359);
    const LG4: f64 = f64::from_bits(0x3fcc_71c5_1d8e_78af);
    const LG5: f64 = f64::from_bits(0x3fc7_4664_96cb_03de);
    const LG6: f64 = f64::from_bits(0x3fc3_9a09_d078_c69f);
    const LG7: f64 = f64::from_bits(0x3fc2_f112_df3e_5244);
    let bits = x.to_bits();
    // The high word, shifted so that its exponent field is k + 1023 exactly when the
    // mantissa is reduced into [√2/2, √2) (0x3fe6a09e is the high word of √2/2).
    let hx = (bits >> 32) + (0x3ff0_0000 - 0x3fe6_a09e);
    // k + 1023, up to 2048 for x near f64::MAX: no mask.
    let biased_k = hx >> 20;
    let reduced = (((hx & 0x000f_ffff) + 0x3fe6_a09e) << 32) | (bits & 0xffff_ffff);
    // k as f64 through the 2⁵² trick: AVX2 has no vector i64 → f64 conversion.
    let dk = f64::from_bits(0x4330_0000_0000_0000 | biased_k) - (4_503_599_627_370_496.0 + 1023.0);
    let f = f64::from_bits(reduced) - 1.0;
    let hfsq = 0.5 * f * f;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (LG2 + w * (LG4 + w * LG6));
    let t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)));
    let r = t2 + t1;
    s * (hfsq + r) + dk * LN2_LO - hfsq + f + dk * LN2_HI
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// Within one ulp of the library's logarithm over the whole normal range, at the
    /// reduction's edges and at 1.
    #[test]
    fn ln_normal_is_within_one_ulp_of_ln() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let mut worst = 0;
        let edges = [
            1.0,
            std::f64::consts::SQRT_2,
            std::f64::consts::FRAC_1_SQRT_2,
            f64::MIN_POSITIVE,
            f64::MAX,
            2e-90,
            1.2e77,
            1.0 + f64::EPSILON,
            1.0 - f64::EPSILON / 2.0,
        ];
        let random = (0..200_000).map(|_| {
            let e = rng.random_range(-1022..1024);
            rng.random_range(1.0..2.0) * 2f64.powi(e)
        });
        for x in edges.into_iter().chain(random) {
            let (got, want) = (ln_normal(x), x.ln());
            let d = if got == want { 0 } else { ulps(got, want) };
            assert!(d <= 1, "ln({x:e}) = {got:e}, library {want:e}: {d} ulps");
            worst = worst.max(d);
        }
        eprintln!("ln_normal: worst {worst} ulp over 200 009 arguments");
    }

    /// Against the plain sequential sums, and the same bits on both CPU paths.
    #[test]
    fn the_moments_match_sequential_sums_on_both_paths() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        let mut samples: Vec<Complex32> = (0..10_007)
            .map(|_| {
                let scale = 10f32.powi(rng.random_range(-20..20));
                Complex32::new(
                    rng.random_range(-1.0..1.0) * scale,
                    rng.random_range(-1.0..1.0) * scale,
                )
            })
            .collect();
        samples[17] = Complex32::new(f32::NAN, 0.0);
        samples[400] = Complex32::new(0.0, f32::INFINITY);
        samples[401] = Complex32::new(0.0, 0.0);
        samples[402] = Complex32::new(f32::MAX, f32::MAX);
        samples[403] = Complex32::new(1.4e-45, 0.0);
        let finite: Vec<f64> = samples
            .iter()
            .filter(|s| s.re.is_finite() && s.im.is_finite())
            .map(|s| (s.re as f64).powi(2) + (s.im as f64).powi(2))
            .collect();
        let m = power_moments_portable(&samples);
        assert_eq!(m.count, finite.len());
        let close = |what: &str, got: f64, want: f64| {
            let rel = ((got - want) / want).abs();
            assert!(
                rel < 1e-13,
                "{what}: {got:e} against {want:e} ({rel:.1e} relative)"
            );
        };
        close("Σp", m.sum, finite.iter().sum());
        close("Σp²", m.sum_sq, finite.iter().map(|p| p * p).sum());
        close(
            "Σp ln p",
            m.sum_p_ln_p,
            finite
                .iter()
                .filter(|&&p| p > 0.0)
                .map(|p| p * p.ln())
                .sum(),
        );
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: AVX2 is present (checked just above).
            let v = unsafe { power_moments_avx2(&samples) };
            assert_eq!(format!("{v:?}"), format!("{m:?}"), "AVX2 against portable");
        }
        assert_eq!(power_moments(&[]).count, 0);
    }
}
