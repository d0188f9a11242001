//! Relative L2 differences between sample sets, as the fast-against-reference tests take
//! them: `‖a − b‖ / ‖b‖`, with `b` the reference.
#![allow(dead_code)]

use num_complex::{Complex, Complex32};

/// `‖a − b‖ / ‖b‖` of f32 samples, summed in f64.
pub fn relative_l2(a: &[Complex32], b: &[Complex32]) -> f64 {
    let num: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm_sqr() as f64)
        .sum();
    let den: f64 = b.iter().map(|y| y.norm_sqr() as f64).sum();
    (num / den).sqrt()
}

/// `‖a − b‖ / ‖b‖` over rows of f64 samples.
pub fn relative_l2_rows(a: &[Vec<Complex<f64>>], b: &[Vec<Complex<f64>>]) -> f64 {
    let mut num = 0.0;
    let mut den = 0.0;
    for (ra, rb) in a.iter().zip(b) {
        for (x, y) in ra.iter().zip(rb) {
            num += (x - y).norm_sqr();
            den += y.norm_sqr();
        }
    }
    (num / den).sqrt()
}
