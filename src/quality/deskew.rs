//! # Deskewing the chip of a squinted image before its cuts
//!
//! A squinted image on the zero-Doppler grid (`radar.squint_deg`, docs/focusers.md) is
//! skewed: in a target's range-Doppler response the off-peak phase is `exp(+j4π (r − R0) f0
//! D(f_η) / c)` (the azimuth matched filter's, C&W eq. 6.26; backprojection's image carries
//! the same), so each Doppler bin's range spectrum is centred at `2 f0 D(f_η) / c` cycles per
//! metre. Across the processed band that centre moves by `(2/c) f0 ΔD ≈ B_a tan θ_sq / v`
//! (88 MHz of range frequency at 10°, X band, against B = 150 MHz): the 2-D spectrum is a
//! sheared parallelogram and the response's sidelobes lie on lines tilted from the grid's
//! axes. A cut along the grid's range axis then misses them (the range PSLR of an exact
//! image reads about −15.4 dB against the window's −13.26 dB at 10°).
//!
//! The scorer measures the response in its own frame instead: per Doppler bin `f_η` of the
//! chip (the chip's azimuth FFT, bins unwrapped about the centroid as the focusers do,
//! [`crate::focus::unwrapped_dopplers_hz`]), the range samples are multiplied by
//! `exp(−j4π (r − r_c) f0 (D(f_η) − D(f_dc)) / c)`, `r_c` the peak's range, which removes the
//! shear and leaves every Doppler bin's range spectrum at the centroid's. The cuts are then
//! the principal ones, and the window theory of MODEL.md §8 applies to them, with the range
//! band `B / D(f_dc) = B / cos θ_sq` that the exact mapping gives (docs/focusers.md): the
//! range IRW is `cos θ_sq` (0.985 at 10°) times the broadside one, and
//! `quality::theory::ResponseModel::of` takes that band.
//!
//! `r_c` is the peak's range from a first upsampling of the skewed chip (the peak of the
//! sheared response is the target's); the chip is deskewed about it and upsampled again. The
//! phase at `r_c` is untouched, so the peak phase is the image's.
//!
//! At zero centroid nothing is done ([`crate::quality::QualityConfig::deskew`] is `None`), so
//! broadside scores are the same bits as before.

use super::ImageGrid;
use super::chip::upsample_chip;
use crate::scene::C_MPS;
use num_complex::Complex;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// What the deskew needs of the radar: the image's Doppler band about its centroid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Deskew {
    pub carrier_hz: f64,
    pub speed_mps: f64,
    /// The Doppler centroid the image was focused about, Hz.
    pub doppler_centroid_hz: f64,
}

/// `D(f) = sqrt(1 − (λ f / 2v)²)`, 0 beyond the physical limit.
fn migration(deskew: &Deskew, f_hz: f64) -> f64 {
    let s = C_MPS * f_hz / (2.0 * deskew.speed_mps * deskew.carrier_hz);
    (1.0 - s * s).max(0.0).sqrt()
}

/// Multiplies the row-major `[n][n]` chip, in place, by the deskew phase about range column
/// `centre_col` (fractional, in chip samples).
pub fn deskew_chip(
    chip: &mut [Complex<f64>],
    n: usize,
    grid: &ImageGrid,
    deskew: &Deskew,
    centre_col: f64,
    planner: &mut FftPlanner<f64>,
) {
    let prf_hz = deskew.speed_mps / grid.azimuth_spacing_m;
    let dopplers = crate::focus::unwrapped_dopplers_hz(n, prf_hz, deskew.doppler_centroid_hz);
    let d_c = migration(deskew, deskew.doppler_centroid_hz);
    let forward = planner.plan_fft_forward(n);
    let inverse = planner.plan_fft_inverse(n);
    let mut column = vec![Complex::new(0.0, 0.0); n];
    let k = 4.0 * PI * deskew.carrier_hz * grid.range_spacing_m / C_MPS;
    for j in 0..n {
        for (q, c) in column.iter_mut().enumerate() {
            *c = chip[q * n + j];
        }
        forward.process(&mut column);
        let offset = j as f64 - centre_col;
        for (c, &f) in column.iter_mut().zip(&dopplers) {
            *c *= Complex::from_polar(1.0 / n as f64, -k * offset * (migration(deskew, f) - d_c));
        }
        inverse.process(&mut column);
        for (q, c) in column.iter().enumerate() {
            chip[q * n + j] = *c;
        }
    }
}

/// [`upsample_chip`] of the deskewed chip (module doc): a first upsampling finds the peak's
/// range, the chip is deskewed about it and upsampled again.
pub(crate) fn upsample_deskewed(
    chip: &[Complex<f64>],
    n: usize,
    factor: usize,
    grid: &ImageGrid,
    deskew: &Deskew,
    planner: &mut FftPlanner<f64>,
) -> Vec<Complex<f64>> {
    let skewed = upsample_chip(chip, n, n, factor, planner);
    let peak = skewed
        .iter()
        .enumerate()
        .fold((0, 0.0), |best, (i, s)| {
            let p = s.norm_sqr();
            if p > best.1 { (i, p) } else { best }
        })
        .0;
    let centre_col = (peak % (n * factor)) as f64 / factor as f64;
    let mut straight = chip.to_vec();
    deskew_chip(&mut straight, n, grid, deskew, centre_col, planner);
    upsample_chip(&straight, n, n, factor, planner)
}
