//! # The normalised sinc
//!
//! `sinc(x) = sin(πx)/(πx)`, 1 at 0: the antenna's one-way pattern in `u` (MODEL.md §3), the
//! RCMC interpolator's kernel (MODEL.md §7) and the ideal point-target response.

use super::fused::madd;
use std::f64::consts::PI;

/// `sin(πx)/(πx)`, exactly 1 within 10⁻¹² of 0 (where the quotient would lose digits).
#[inline]
pub fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-12 {
        1.0
    } else {
        (PI * x).sin() / (PI * x)
    }
}

/// Taylor coefficients of `sin(πx)/(πx)` in `y = x²`: `c_k = (−1)^k π^{2k} / (2k+1)!`.
const MAIN_LOBE_COEF: [f64; 14] = {
    let mut c = [1.0f64; 14];
    let mut k = 1;
    while k < 14 {
        c[k] = -c[k - 1] * (PI * PI) / ((2 * k) as f64 * (2 * k + 1) as f64);
        k += 1;
    }
    c
};

/// [`sinc`] on the main lobe `|x| ≤ 1` as one polynomial in `y = x²` (its Taylor series to
/// `x²⁶`), with no division and no branch, so that a loop over lanes vectorises (the NUFFT
/// echo's antenna pattern, `echo::nufft`). It is evaluated as four interleaved Horner chains
/// in `y⁴` (Estrin's split): Rust contracts no multiply-add into an FMA, and one chain of 13
/// dependent multiply-adds was a fifth of the echo's profile, waiting on latency.
///
/// The first term left out is `π²⁸/29! < 10⁻¹⁷` at `|x| = 1`; the rounding is at most a few
/// ulps of the terms' absolute sum `sinh(π)/π ≈ 3.7`, so the value is within about 10⁻¹⁵ of
/// `sinc` (absolute; tested). Outside the main lobe it is finite but meaningless.
#[inline(always)]
pub fn sinc_main_lobe(x: f64) -> f64 {
    sinc_main_lobe_with::<false>(x)
}

/// [`sinc_main_lobe`] with its multiply-adds fused when `FUSED` ([`madd`]): for loops compiled
/// with FMA (the NUFFT echo's AVX2 path). The same polynomial, rounded once per term.
#[inline(always)]
pub fn sinc_main_lobe_with<const FUSED: bool>(x: f64) -> f64 {
    let c = &MAIN_LOBE_COEF;
    let m = madd::<FUSED>;
    let y = x * x;
    let y2 = y * y;
    let y4 = y2 * y2;
    // Σ c_k y^k = A(y⁴) + y B(y⁴) + y² (C(y⁴) + y D(y⁴)), A from c_0, c_4, c_8, c_12, …
    let a = m(m(m(c[12], y4, c[8]), y4, c[4]), y4, c[0]);
    let b = m(m(m(c[13], y4, c[9]), y4, c[5]), y4, c[1]);
    let cc = m(m(c[10], y4, c[6]), y4, c[2]);
    let d = m(m(c[11], y4, c[7]), y4, c[3]);
    m(y2, m(y, d, cc), m(y, b, a))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_main_lobe_polynomial_is_the_sinc() {
        let mut worst = 0.0f64;
        for i in 0..=20_000 {
            let x = -1.0 + i as f64 / 10_000.0;
            worst = worst.max((sinc_main_lobe(x) - sinc(x)).abs());
            worst = worst.max((sinc_main_lobe_with::<true>(x) - sinc(x)).abs());
        }
        println!("main-lobe sinc polynomial: worst absolute error {worst:.2e}");
        assert!(worst < 1e-15, "worst absolute error {worst:.3e} on |x| ≤ 1");
        assert_eq!(sinc_main_lobe(0.0), 1.0);
        assert_eq!(sinc_main_lobe_with::<true>(0.0), 1.0);
    }
}
