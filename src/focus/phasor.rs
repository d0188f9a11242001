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
    let q = (phase_rad * (1.0 / FRAC_PI_2)).round();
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
    let (sin, cos) = match (q as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    };
    Complex32::new(cos as f32, sin as f32)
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
}
