//! # Multiply-add, fused or separate, chosen at compile time
//!
//! Rust never contracts `a·b + c` into one fused multiply-add (FMA): it would change the
//! rounding. A polynomial written with separate operations costs twice the instructions and
//! twice the latency of its fused form. [`madd`] lets one source serve both: hot loops compiled
//! with the `fma` target feature (chosen at run time, as `numerics::phasor` does) take
//! `FUSED = true`, where `f64::mul_add` is one `vfmadd` instruction; every other caller takes
//! `false`, where `mul_add` would be a libm call, and keeps today's bits.
//!
//! The fused form rounds once where the separate one rounds twice, so results differ in the
//! last bits (never by more than the separate form's own rounding); one machine always takes
//! the same path, so its results are reproducible.

/// `a·b + c`: one rounding with `FUSED`, two without.
#[inline(always)]
pub fn madd<const FUSED: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FUSED { a.mul_add(b, c) } else { a * b + c }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fused_rounds_once() {
        // (1 + 2⁻²⁷)² − 1 − 2⁻²⁶ = 2⁻⁵⁴: lost by the separate product's rounding, kept by FMA.
        let a = 1.0 + 2f64.powi(-27);
        let c = -(1.0 + 2f64.powi(-26));
        assert_eq!(madd::<true>(a, a, c), 2f64.powi(-54));
        assert_eq!(madd::<false>(a, a, c), 0.0);
    }
}
