//! # Image-wide measures: noise floor, entropy and contrast
//!
//! What scoring says of a whole image rather than of one target (MODEL.md §8, "Image"; the
//! noise floor of README, "Noise, peak loss and image SNR").

use super::{ImageGrid, QualityConfig, finite};
use crate::numerics::power_moments::power_moments;
use crate::numerics::stats::RankSelector;
use crate::scene::ExpectedTarget;
use num_complex::Complex;

/// The image's noise floor, 10·log10 of its mean noise power per pixel (its own scale), or
/// `None` for an image with no formed pixel.
///
/// Measured on the rows farther than `search_azimuth_m` from every target, where neither a
/// target's main lobe nor its range sidelobes (which run along its rows) lie; if fewer than
/// [`NOISE_MIN_PIXELS`] such pixels exist, on the whole image. Pixels that are exactly zero
/// (backprojection forms only chips) are not part of the image. The estimate is the median of
/// `|s|²` over `ln 2`: for receiver noise, complex Gaussian, `|s|²` is exponential and its
/// median is `ln 2` times its mean, and the median ignores what few target pixels remain.
pub fn noise_floor_db(
    image: &[Complex<f32>],
    grid: &ImageGrid,
    targets: &[ExpectedTarget],
    config: &QualityConfig,
) -> Option<f64> {
    if grid.n_az.checked_mul(grid.n_rg) != Some(image.len()) || grid.n_rg == 0 {
        return None;
    }
    let power = |s: &Complex<f32>| (s.re as f64).powi(2) + (s.im as f64).powi(2);
    let formed = |p: &f64| p.is_finite() && *p > 0.0;
    let far_from_targets = |k: usize| {
        let x = grid.azimuth_origin_m + k as f64 * grid.azimuth_spacing_m;
        targets
            .iter()
            .all(|t| (x - t.azimuth_m).abs() > config.search_azimuth_m)
    };
    // The rows are read twice (to count, then to select: `RankSelector`) rather than copied,
    // which on a 10⁷-pixel image is a fresh 80 MB array per strategy.
    let quiet = || {
        image
            .chunks_exact(grid.n_rg)
            .enumerate()
            .filter(|(k, _)| far_from_targets(*k))
            .flat_map(|(_, row)| row.iter().map(power))
            .filter(formed)
    };
    let whole = || image.iter().map(power).filter(formed);
    let selector = RankSelector::count(quiet());
    let median = if selector.count >= NOISE_MIN_PIXELS {
        selector.nth(quiet(), selector.count / 2)
    } else {
        let selector = RankSelector::count(whole());
        selector.nth(whole(), selector.count / 2)
    }?;
    finite(10.0 * (median / std::f64::consts::LN_2).log10())
}

/// Fewest target-free pixels for [`noise_floor_db`] to measure on them alone.
pub const NOISE_MIN_PIXELS: usize = 1000;

/// Image entropy `−Σ p ln p`, `p = |s|²/Σ|s|²` (nats). Lower is sharper. Non-finite samples
/// are skipped; an image without energy has entropy 0.
pub fn image_entropy(image: &[Complex<f32>]) -> f64 {
    entropy_and_contrast(image).0
}

/// Image contrast `std(|s|²)/mean(|s|²)` (population std). Higher is sharper. Non-finite
/// samples are skipped; an image without energy has contrast 0.
pub fn image_contrast(image: &[Complex<f32>]) -> f64 {
    entropy_and_contrast(image).1
}

/// [`image_entropy`] and [`image_contrast`] together, from one pass over the image
/// ([`power_moments`]):
///
/// - entropy `H = ln T − (Σ p ln p)/T`, `T = Σ p`, which is `−Σ (p/T) ln(p/T)` with no division
///   per pixel; its rounding error is about `1e-16 · |ln p|`, a few `1e-14` nats at most;
/// - contrast `sqrt(Σp²/n − mean²)/mean`. The difference loses `log10(1 + 1/c²)` digits to
///   cancellation at contrast `c`: under 4 digits of 16 for any `c ≥ 0.01`.
pub fn entropy_and_contrast(image: &[Complex<f32>]) -> (f64, f64) {
    let m = power_moments(image);
    let total = m.sum;
    let entropy = if total > 0.0 && total.is_finite() {
        (total.ln() - m.sum_p_ln_p / total).max(0.0)
    } else {
        0.0
    };
    let mean = total / m.count.max(1) as f64;
    let contrast = if m.count > 0 && mean > 0.0 && mean.is_finite() {
        let var = (m.sum_sq / m.count as f64 - mean * mean).max(0.0);
        let c = var.sqrt() / mean;
        if c.is_finite() { c } else { 0.0 }
    } else {
        0.0
    };
    (entropy, contrast)
}
